//! Frequency-response functions of base-excited systems: transmissibility,
//! relative motion, apparent mass and driving-point impedance.
//!
//! For a harmonic base displacement `u = U e^{iωt}` at one input (others held),
//! the DoF amplitudes solve `(K − ω² M + iω C) X = (Kb + iω Cb − ω² Mb) U`.
//! The transmissibility `X/U` is also the ratio of absolute accelerations. The
//! force the base exerts on the system is
//! `F = (Kbb + iω Cbb − ω² Mbb) U − (Kb + iω Cb)ᵀ X + ω² Mbᵀ X` (`Mb`, `Mbb`:
//! the inertia of bodies tied to the base by joints); apparent mass is
//! `F / (−ω² U)` and impedance `F / (iω U)`.

use std::f64::consts::PI;

use nalgebra::DMatrix;
use rayon::prelude::*;
use wbv_mdof::System;

use crate::band::{BandSystem, BandWork, Chain};
use crate::diagonal::{Diagonal, diagonalize, eigen_residual, norm1, norm1_real};
use crate::error::{Error, Result, check_freqs, input_index, output_index};
use crate::modal_sum::{ModalTerms, Trust};
use crate::state::{
    BalancedState, C64, RIGID_TOLERANCE, base_condensation, damping_residual, static_influence,
};

/// Largest eigenvector condition number (1-norm, unit columns) for which the
/// modal sum is used: its rounding error is about `ε·cond ≈ 1e-10` at the limit.
const CONDITION_LIMIT: f64 = 1e6;

/// Largest relative reconstruction error accepted, in the bound
/// `‖V Λ V⁻¹ − A‖₁ / ‖A‖₁ ≤ ‖A V − V Λ‖₁ ‖V⁻¹‖₁ / ‖A‖₁`.
const RECONSTRUCTION_LIMIT: f64 = 1e-11;

/// Per-frequency guard: when the modal terms cancel so much that the estimated
/// rounding error `ε·cond·Σ|term|` exceeds this fraction of the result, that
/// frequency is solved directly instead (deep roll-off of long chains).
const CANCELLATION_LIMIT: f64 = 1e-11;

/// Grids whose work (frequencies × modal terms, or × 8 n for the other
/// kernels) reaches this are evaluated in parallel, one piece per thread of
/// rayon's pool (handing a piece to a thread costs tens of µs).
const PARALLEL_MIN_WORK: usize = 100_000;

/// Transmissibility, relative motion, apparent mass and impedance of a
/// [`System`] at any frequencies.
///
/// **Kernels.** The kernel is fixed by the shape of the system when the
/// response is built, never by the grid:
///
/// - A **chain driven at one end** (half-bandwidth 1 after a reverse
///   Cuthill–McKee reordering, every base acting on one end DoF only, as the
///   seated chain models and the 24-body chain are) is read out by
///   **continuants**: one division-free recurrence per frequency,
///   componentwise backward stable, no decomposition. The modal sum would
///   cancel deeply in a long chain's roll-off and lose digits to a stiff
///   link. For a displacement of a chain of at most six bodies (the 4-DoF
///   seated models) the continuants are first expanded once into one
///   rational function of `iω`, a third of their work per frequency; a
///   first-order bound of its rounding error is checked at each frequency,
///   and where it exceeds 1e-11 of the value the continuants give it.
/// - Every other system is **diagonalized** once, `A = V Λ V⁻¹` (faer's eigen
///   solver on the mass-normalized, balanced state matrix), and each response
///   is a **modal sum** of `2n` terms `residue / (iω − λ)`, one real
///   second-order term per conjugate pair. Each frequency carries a
///   first-order bound of the sum's rounding error, `ε·cond(V)·Σ|term|`;
///   where it exceeds 1e-11 of the value, that frequency is solved directly.
///   When the eigenvectors are poorly conditioned (`cond₁(V) > 1e6`, or the
///   reconstruction bound `‖A V − V Λ‖₁ ‖V⁻¹‖₁ / ‖A‖₁` exceeds 1e-11) every
///   frequency is solved directly.
/// - The **direct solve** is Gaussian elimination with partial pivoting of
///   `K − ω² M + iω C` in band storage, `O(n b²)` per frequency: the fallback
///   of both kernels, the kernel for the bases a chain's continuants do not
///   take, and the kernel for any base with an inertial input (`Mb ≠ 0`).
///   [`FrequencyResponse::direct`] uses it at every frequency (the
///   reference).
///
/// A value at a frequency, and the choice between a kernel and its
/// fallback there, depend on that frequency only, never on the rest of the
/// grid (the continuants' range and the modal sum's rounding bound are
/// checked frequency by frequency). Large grids are evaluated
/// in one piece per thread of rayon's pool (`RAYON_NUM_THREADS=1` keeps them
/// on one thread).
///
/// ```
/// use wbv_mdof::{Base, Body, Coefficients, Dof, Element, Model};
/// use wbv_solver::FrequencyResponse;
///
/// let mut m = Model::new("SDOF");
/// m.bodies.push(Body::new("mass", 80.0, &[Dof::Z]));
/// m.bases.push(Base::new("seat"));
/// m.elements.push(Element::spring_damper(
///     "cushion", "mass", "seat", Coefficients { k: 8.0e4, c: 1.0e3 },
/// ));
/// let frf = FrequencyResponse::new(&m.assemble()?)?;
/// let t = frf.transmissibility("seat", "mass.z", &[0.0, 1.0, 5.0])?;
/// assert!((t[0].norm() - 1.0).abs() < 1e-12);
/// let am = frf.apparent_mass("seat", &[0.0])?;
/// assert!((am[0].re - 80.0).abs() < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct FrequencyResponse {
    sys: System,
    /// Static influence `K⁻¹ Kb` (n × nb).
    influence: DMatrix<f64>,
    /// The system in band storage (continuants and direct solves).
    band: BandSystem,
    kernel: Kernel,
}

/// The kernel chosen by [`FrequencyResponse::new`] (see there).
#[derive(Debug, Clone)]
enum Kernel {
    /// Continuants where a base drives an end of the chain, direct solves
    /// otherwise.
    Chain,
    /// The modal sum, with direct solves where its rounding bound fails.
    Modal(Box<Plan>),
    /// Direct solves at every frequency.
    Direct,
}

/// The modal decomposition of the state matrix.
#[derive(Debug, Clone)]
struct Plan {
    /// `cond₁(V)`.
    condition: f64,
    lambdas: Vec<C64>,
    /// `q = out · η` (n × 2n).
    out: DMatrix<C64>,
    /// Modal forcing `inp · f` for a generalized force `f` (2n × n).
    inp: DMatrix<C64>,
}

impl Plan {
    /// Diagonalizes the balanced state matrix of `sys`; `None` when the eigen
    /// solver fails or the eigenvectors are poorly conditioned.
    fn new(sys: &System) -> Option<Plan> {
        let n = sys.n_dofs();
        let state = BalancedState::new(sys);
        let Diagonal { lambdas, v, w } = diagonalize(&state.a)?;
        let condition = norm1(&v) * norm1(&w);
        let a_norm = norm1_real(&state.a);
        let reconstruction = eigen_residual(&state.a, &v, &lambdas) * norm1(&w) / a_norm;
        // An eigenvalue is found to about ε cond ‖A‖ absolutely, so the least
        // one is only as good as ε cond ‖A‖ / |λ|min relatively, which the
        // residual above does not see (an overdamped mass with c/m = 3e4 s⁻¹
        // and k/c = 2e-9 s⁻¹ lost 1.6e-5 of its transmissibility that way).
        let least = lambdas
            .iter()
            .map(|l| l.norm())
            .fold(f64::INFINITY, f64::min);
        let eigenvalue = f64::EPSILON * condition * a_norm / least;
        if !(condition <= CONDITION_LIMIT
            && reconstruction <= RECONSTRUCTION_LIMIT
            && eigenvalue <= RECONSTRUCTION_LIMIT)
        {
            return None;
        }
        // q = L⁻ᵀ p = L⁻ᵀ z_top / s, and the input enters as L⁻¹ f.
        let l_inv = state.l_inv.map(|x| C64::new(x, 0.0));
        let out = l_inv.transpose() * v.rows(0, n) / C64::new(state.scale, 0.0);
        let inp = w.columns(n, n) * l_inv;
        Some(Plan {
            condition,
            lambdas,
            out,
            inp,
        })
    }

    /// The numerators of the modal terms of `quantity` at base `b`.
    fn residues(
        &self,
        sys: &System,
        influence: &DMatrix<f64>,
        b: usize,
        quantity: &Quantity,
        rigid: bool,
    ) -> Residues {
        let m2 = self.lambdas.len();
        let kb = sys.input_stiffness().column(b).map(|x| C64::new(x, 0.0));
        let cb = sys.input_damping().column(b).map(|x| C64::new(x, 0.0));
        // Modal forcing per unit base displacement: a + iω b.
        let a = &self.inp * &kb;
        let bb = &self.inp * &cb;
        let zero = vec![C64::new(0.0, 0.0); m2];
        match quantity {
            Quantity::Displacement { output, reference } => {
                let o = |k: usize| {
                    self.out[(*output, k)]
                        - reference.map_or(C64::new(0.0, 0.0), |r| self.out[(r, k)])
                };
                Residues {
                    p0: (0..m2).map(|k| o(k) * a[k]).collect(),
                    p1: (0..m2).map(|k| o(k) * bb[k]).collect(),
                    p2: zero,
                }
            }
            Quantity::ApparentMass | Quantity::Impedance => {
                // c_k + iω d_k: the base force per unit modal coordinate.
                let c = self.out.transpose() * &kb;
                let d = self.out.transpose() * &cb;
                if rigid {
                    let mr = (sys.mass() * influence.column(b)).map(|x| C64::new(x, 0.0));
                    let e = &self.inp * mr;
                    Residues {
                        p0: (0..m2).map(|k| c[k] * e[k]).collect(),
                        p1: (0..m2).map(|k| d[k] * e[k]).collect(),
                        p2: zero,
                    }
                } else {
                    Residues {
                        p0: (0..m2).map(|k| c[k] * a[k]).collect(),
                        p1: (0..m2).map(|k| c[k] * bb[k] + d[k] * a[k]).collect(),
                        p2: (0..m2).map(|k| d[k] * bb[k]).collect(),
                    }
                }
            }
        }
    }
}

/// Numerator `p0 + iω p1 + (iω)² p2` of each modal term.
struct Residues {
    p0: Vec<C64>,
    p1: Vec<C64>,
    p2: Vec<C64>,
}

/// What a response divides the base force by, or which DoFs it reads.
enum Quantity {
    Displacement {
        output: usize,
        reference: Option<usize>,
    },
    ApparentMass,
    Impedance,
}

/// How one evaluation is made.
enum Route {
    /// The continuant readout of the quantity.
    Chain(Chain),
    /// The modal terms of the quantity, and `ε·cond(V)`.
    Modal(ModalTerms, f64),
    /// Direct solves.
    Direct,
}

/// One response request, shared by the pieces of a parallel evaluation.
struct Job<'a> {
    b: usize,
    quantity: &'a Quantity,
    rigid: bool,
    route: &'a Route,
    input: &'a str,
}

impl FrequencyResponse {
    /// The response of `sys`, with its kernel chosen by the system's shape
    /// (see [`FrequencyResponse`]): a long chain is prepared for continuants,
    /// any other system is diagonalized now.
    ///
    /// # Errors
    /// [`Error::Eigen`] when the stiffness matrix is not positive definite.
    /// A failing or poorly conditioned diagonalization does not fail: every
    /// frequency is then solved directly.
    pub fn new(sys: &System) -> Result<FrequencyResponse> {
        let influence = static_influence(sys)?;
        let band = BandSystem::new(sys);
        let driven_at_an_end = (0..sys.n_bases()).all(|b| {
            let column = |m: &DMatrix<f64>| m.column(b).iter().copied().collect::<Vec<_>>();
            let (kb, cb) = (column(sys.input_stiffness()), column(sys.input_damping()));
            band.driven_end(&kb, &cb).is_some()
        });
        let kernel = if driven_at_an_end {
            Kernel::Chain
        } else {
            Plan::new(sys).map_or(Kernel::Direct, |p| Kernel::Modal(Box::new(p)))
        };
        Ok(FrequencyResponse {
            sys: sys.clone(),
            influence,
            band,
            kernel,
        })
    }

    /// The reference: a direct solve at every frequency.
    ///
    /// # Errors
    /// [`Error::Eigen`] when the stiffness matrix is not positive definite.
    pub fn direct(sys: &System) -> Result<FrequencyResponse> {
        Ok(FrequencyResponse {
            sys: sys.clone(),
            influence: static_influence(sys)?,
            band: BandSystem::new(sys),
            kernel: Kernel::Direct,
        })
    }

    /// The system analysed.
    pub fn system(&self) -> &System {
        &self.sys
    }

    /// Transmissibility `X/U` from base input `input` (`seat`, `seat.x`) to the
    /// absolute motion of DoF `output` (`head.z`) at each frequency (Hz):
    /// displacement ratio = acceleration ratio (dimensionless; rad/m for a
    /// pitch output). At 0 Hz it is the static solve `K⁻¹ Kb`.
    ///
    /// # Errors
    /// Unknown labels, negative or non-finite frequencies,
    /// [`Error::UndampedResonance`].
    pub fn transmissibility(
        &self,
        input: &str,
        output: &str,
        freqs_hz: &[f64],
    ) -> Result<Vec<C64>> {
        let b = input_index(&self.sys, input)?;
        let j = output_index(&self.sys, output)?;
        let quantity = Quantity::Displacement {
            output: j,
            reference: None,
        };
        self.evaluate(b, &quantity, freqs_hz, input)
    }

    /// Relative motion `(X_output − X_reference)/U` between two DoFs per unit
    /// base motion (displacement ratio = acceleration ratio).
    ///
    /// # Errors
    /// As [`FrequencyResponse::transmissibility`].
    pub fn relative_transmissibility(
        &self,
        input: &str,
        output: &str,
        reference: &str,
        freqs_hz: &[f64],
    ) -> Result<Vec<C64>> {
        let b = input_index(&self.sys, input)?;
        let j = output_index(&self.sys, output)?;
        let r = output_index(&self.sys, reference)?;
        let quantity = Quantity::Displacement {
            output: j,
            reference: Some(r),
        };
        self.evaluate(b, &quantity, freqs_hz, input)
    }

    /// Apparent mass `F / a_base` (kg) at base input `input`, with the other
    /// bases held; it includes `Mbb`, the mass that joints tie rigidly to the
    /// base. At 0 Hz it is the limit `rᵀ M r − 2 rᵀ Mb + Mbb` (the total
    /// supported mass for a base that carries the system rigidly,
    /// `r = K⁻¹ Kb`).
    ///
    /// # Errors
    /// As [`FrequencyResponse::transmissibility`], and
    /// [`Error::StaticallyHeld`] at 0 Hz when other bases hold the system
    /// statically (the limit is infinite).
    pub fn apparent_mass(&self, input: &str, freqs_hz: &[f64]) -> Result<Vec<C64>> {
        let b = input_index(&self.sys, input)?;
        self.evaluate(b, &Quantity::ApparentMass, freqs_hz, input)
    }

    /// Driving-point mechanical impedance `F / v_base` (N·s/m) at base input
    /// `input`; 0 at 0 Hz for a base that carries the system rigidly.
    ///
    /// # Errors
    /// As [`FrequencyResponse::apparent_mass`].
    pub fn impedance(&self, input: &str, freqs_hz: &[f64]) -> Result<Vec<C64>> {
        let b = input_index(&self.sys, input)?;
        self.evaluate(b, &Quantity::Impedance, freqs_hz, input)
    }

    /// How `quantity` at base `b` is evaluated: by the kernel, except that a
    /// base with an inertial input, a base that does not drive an end of a
    /// chain, and a relative displacement on the modal kernel are solved
    /// directly.
    fn route(&self, b: usize, quantity: &Quantity, rigid: bool) -> Route {
        if self.sys.input_mass().column(b).iter().any(|&x| x != 0.0) {
            return Route::Direct;
        }
        match &self.kernel {
            Kernel::Direct => Route::Direct,
            Kernel::Chain => self.chain(b, quantity).map_or(Route::Direct, Route::Chain),
            // A displacement relative to another DoF sums residues that are
            // differences of two shapes' entries: their rounding error follows
            // the entries, not the (cancelled) difference, which the modal
            // sum's bound does not see (a random tree gave 1.7e-9 against the
            // direct solve). Such a response is solved directly.
            Kernel::Modal(_)
                if matches!(
                    quantity,
                    Quantity::Displacement {
                        reference: Some(_),
                        ..
                    }
                ) =>
            {
                Route::Direct
            }
            Kernel::Modal(plan) => {
                let r = plan.residues(&self.sys, &self.influence, b, quantity, rigid);
                let terms = ModalTerms::new(&plan.lambdas, &r.p0, &r.p1, &r.p2);
                Route::Modal(terms, f64::EPSILON * plan.condition)
            }
        }
    }

    /// The continuant readout of `quantity` at base `b`: the displacement
    /// (relative to a reference DoF), or `(Kb + iω Cb)ᵀ X` for the base
    /// force; `None` unless base `b` drives one end of the chain.
    fn chain(&self, b: usize, quantity: &Quantity) -> Option<Chain> {
        let column = |m: &DMatrix<f64>| m.column(b).iter().copied().collect::<Vec<_>>();
        let (kb, cb) = (
            column(self.sys.input_stiffness()),
            column(self.sys.input_damping()),
        );
        let (p, q) = match quantity {
            Quantity::Displacement { output, reference } => {
                let mut p = vec![0.0; kb.len()];
                p[*output] += 1.0;
                if let Some(r) = reference {
                    p[*r] -= 1.0;
                }
                (p, vec![0.0; kb.len()])
            }
            Quantity::ApparentMass | Quantity::Impedance => (kb.clone(), cb.clone()),
        };
        let chain = self.band.chain(&kb, &cb, &p, &q)?;
        // The base force is subtracted from the base's own stiffness at low
        // frequency, which would magnify the rational function's accepted
        // error; displacements take it.
        Some(match quantity {
            Quantity::Displacement { .. } => chain.expanded(),
            Quantity::ApparentMass | Quantity::Impedance => chain,
        })
    }

    fn evaluate(
        &self,
        b: usize,
        quantity: &Quantity,
        freqs_hz: &[f64],
        input: &str,
    ) -> Result<Vec<C64>> {
        check_freqs(freqs_hz)?;
        // Only the base-force quantities depend on whether the base carries
        // the system rigidly.
        let displacement = matches!(quantity, Quantity::Displacement { .. });
        let rigid = !displacement && is_rigid(&self.sys, &self.influence, b);
        let route = self.route(b, quantity, rigid);
        let job = Job {
            b,
            quantity,
            rigid,
            route: &route,
            input,
        };
        let per_freq = match &route {
            Route::Modal(terms, _) => terms.term_count().max(1),
            Route::Chain(_) | Route::Direct => 8 * self.sys.n_dofs(),
        };
        let threads = rayon::current_num_threads();
        if freqs_hz.len().saturating_mul(per_freq) < PARALLEL_MIN_WORK || threads == 1 {
            let mut result = Vec::with_capacity(freqs_hz.len());
            self.evaluate_into(&job, freqs_hz, &mut result)?;
            return Ok(result);
        }
        // One piece per thread; the first error in frequency order wins, as
        // in the serial loop.
        let piece = freqs_hz.len().div_ceil(threads);
        let pieces: Vec<Result<Vec<C64>>> = freqs_hz
            .par_chunks(piece)
            .map(|freqs| {
                let mut out = Vec::with_capacity(freqs.len());
                self.evaluate_into(&job, freqs, &mut out).map(|()| out)
            })
            .collect();
        let mut result = Vec::with_capacity(freqs_hz.len());
        for piece in pieces {
            result.extend_from_slice(&piece?);
        }
        Ok(result)
    }

    /// The response of `job` at `freqs_hz`, appended to `out`: the
    /// kernel's value where it is trusted, the direct solve where it is not
    /// (whose verdict stands), the static limit at 0 Hz.
    fn evaluate_into(&self, job: &Job<'_>, freqs_hz: &[f64], out: &mut Vec<C64>) -> Result<()> {
        let start = out.len();
        out.resize(start + freqs_hz.len(), C64::new(0.0, 0.0));
        let values = &mut out[start..];
        let mut trust = vec![Trust::Cancelled; freqs_hz.len()];
        match job.route {
            Route::Modal(terms, eps_cond) => {
                let (f, limit) = (freqs_hz, CANCELLATION_LIMIT);
                terms.evaluate(f, 2.0 * PI, *eps_cond, limit, values, &mut trust);
            }
            Route::Chain(chain) => self.band.solve_chain(chain, freqs_hz, values, &mut trust),
            Route::Direct => {}
        }
        let displacement = matches!(job.quantity, Quantity::Displacement { .. });
        // The common case, in two branch-free scans: every value is the
        // kernel's displacement at a frequency above 0 Hz.
        if displacement
            && trust.iter().fold(true, |all, t| all & (*t == Trust::Value))
            && freqs_hz.iter().fold(true, |all, &f| all & (f != 0.0))
        {
            return Ok(());
        }
        let mut work: Option<BandWork> = None;
        for ((v, t), &f) in values.iter_mut().zip(&trust).zip(freqs_hz) {
            if displacement && *t == Trust::Value && f != 0.0 {
                continue;
            }
            let omega = 2.0 * PI * f;
            let kernel = match t {
                _ if f == 0.0 => {
                    *v = self.at_zero(job)?;
                    continue;
                }
                Trust::Value => *v,
                Trust::Resonance => return Err(Error::UndampedResonance { frequency_hz: f }),
                Trust::Cancelled => {
                    let work = work.get_or_insert_with(|| self.band.work());
                    self.direct_value(job.b, job.quantity, work, omega)
                        .ok_or(Error::UndampedResonance { frequency_hz: f })?
                }
            };
            *v = self.quantity_at(job, omega, kernel, *t == Trust::Value);
        }
        Ok(())
    }

    /// The quantity at `ω > 0` from the value `v` a kernel (`from_kernel`)
    /// or the direct solve gave: a displacement as it is; for the base-force
    /// quantities `v = (Kb + iω Cb − ω² Mb)ᵀ X`, and the apparent mass is
    /// `(Kbb + iω Cbb − v) / (−ω²) + Mbb`, except that the modal sum of a
    /// base that carries the system rigidly gives the first term itself.
    fn quantity_at(&self, job: &Job<'_>, omega: f64, v: C64, from_kernel: bool) -> C64 {
        let b = job.b;
        let dofs = match job.quantity {
            Quantity::Displacement { .. } => return v,
            _ if from_kernel && job.rigid && matches!(job.route, Route::Modal(..)) => v,
            Quantity::ApparentMass | Quantity::Impedance => {
                let own = C64::new(
                    self.sys.base_stiffness()[(b, b)],
                    omega * self.sys.base_damping()[(b, b)],
                );
                (own - v) / (-omega * omega)
            }
        };
        let carried = self.sys.base_mass()[(b, b)];
        with_impedance(job.quantity, omega, dofs + carried)
    }

    /// The kernel-free value at `ω > 0` by a band LU of `K − ω² M + iω C`
    /// with the right-hand side `Kb + iω Cb − ω² Mb` (see
    /// [`FrequencyResponse::quantity_at`]); `None` at an undamped resonance.
    fn direct_value(
        &self,
        b: usize,
        quantity: &Quantity,
        work: &mut BandWork,
        omega: f64,
    ) -> Option<C64> {
        let w2 = omega * omega;
        let sys = &self.sys;
        let (kb, cb, mb) = (
            sys.input_stiffness().column(b),
            sys.input_damping().column(b),
            sys.input_mass().column(b),
        );
        let drive = |i: usize| C64::new(kb[i] - w2 * mb[i], omega * cb[i]);
        let x = self.band.solve(omega, drive, work)?;
        Some(match quantity {
            Quantity::Displacement { output, reference } => {
                x[*output] - reference.map_or(C64::new(0.0, 0.0), |r| x[r])
            }
            Quantity::ApparentMass | Quantity::Impedance => {
                x.iter().enumerate().map(|(i, xi)| drive(i) * xi).sum()
            }
        })
    }

    /// The response at 0 Hz: the static solve, or the limit of the apparent
    /// mass (impedance 0) of a base that carries the system rigidly.
    fn at_zero(&self, job: &Job<'_>) -> Result<C64> {
        let b = job.b;
        let r = self.influence.column(b);
        match job.quantity {
            Quantity::Displacement { output, reference } => {
                let v = r[*output] - reference.map_or(0.0, |k| r[k]);
                Ok(C64::new(v, 0.0))
            }
            Quantity::ApparentMass | Quantity::Impedance => {
                if !job.rigid {
                    let (k0, _, _) = base_condensation(&self.sys, &self.influence, b);
                    return Err(Error::StaticallyHeld {
                        input: job.input.to_string(),
                        static_stiffness: k0,
                    });
                }
                if matches!(job.quantity, Quantity::Impedance) {
                    return Ok(C64::new(0.0, 0.0));
                }
                let mb = self.sys.input_mass().column(b);
                let mass =
                    (self.sys.mass() * r).dot(&r) - 2.0 * mb.dot(&r) + self.sys.base_mass()[(b, b)];
                Ok(C64::new(mass, 0.0))
            }
        }
    }
}

/// The impedance `iω · m` from the apparent mass `m`; other quantities as
/// they are.
fn with_impedance(quantity: &Quantity, omega: f64, v: C64) -> C64 {
    if matches!(quantity, Quantity::Impedance) {
        v * C64::new(0.0, omega)
    } else {
        v
    }
}

/// Whether base `b` carries the system rigidly: `K r = Kb`, `C r = Cb`,
/// `Kbb = Kbᵀ r`, `Cbb = Cbᵀ r` for `r = K⁻¹ Kb[:, b]`.
pub(crate) fn is_rigid(sys: &System, influence: &DMatrix<f64>, b: usize) -> bool {
    let (_, k_rel, c_rel) = base_condensation(sys, influence, b);
    k_rel <= RIGID_TOLERANCE
        && c_rel <= RIGID_TOLERANCE
        && damping_residual(sys, influence, b) <= RIGID_TOLERANCE
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_models::chain;

    /// `chain(24)` with the stiffness of the link between c11 and c12
    /// multiplied by `k` and its damping by `c`.
    fn soft_link(k: f64, c: f64) -> System {
        let mut p = chain(24).into_parts();
        for (a, soft) in [(&mut p.stiffness, k), (&mut p.damping, c)] {
            let cut = -a[(11, 12)] * (1.0 - soft);
            a[(11, 12)] += cut;
            a[(12, 11)] += cut;
            a[(11, 11)] -= cut;
            a[(12, 12)] -= cut;
        }
        System::new(p).unwrap()
    }

    /// `chain(4)` driven at both ends (its top body also on the seat): not
    /// a chain driven at one end.
    fn two_ends() -> System {
        let mut p = chain(4).into_parts();
        p.input_stiffness[(3, 0)] = 1.0e3;
        p.stiffness[(3, 3)] += 1.0e3;
        p.base_stiffness[(0, 0)] += 1.0e3;
        System::new(p).unwrap()
    }

    fn grid(count: usize) -> Vec<f64> {
        (0..count)
            .map(|i| 0.1 + 49.9 * i as f64 / count as f64)
            .collect()
    }

    /// The kernel follows the shape: chains driven at one end take
    /// continuants, a chain driven at two DoFs the modal sum, the reference
    /// neither.
    #[test]
    fn the_kernel_follows_the_shape_of_the_system() {
        for n in [1, 4, 24] {
            let frf = FrequencyResponse::new(&chain(n)).unwrap();
            assert!(matches!(frf.kernel, Kernel::Chain), "chain({n})");
        }
        let two_ends = FrequencyResponse::new(&two_ends()).unwrap();
        assert!(matches!(two_ends.kernel, Kernel::Modal(_)));
        let reference = FrequencyResponse::direct(&chain(24)).unwrap();
        assert!(matches!(reference.kernel, Kernel::Direct));
    }

    /// A value, and whether the kernel or the direct solve gives it, depend
    /// on its frequency only: every frequency of a grid gives, to the last
    /// bit, the value it gives asked alone. The grid runs from 0 Hz to
    /// 6.6 kHz over a chain with a link whose stiffness is cut by 1e-9 and
    /// its damping by 1e-6 (the continuants refuse it below about 1 kHz,
    /// where the link's coupling is below their trusted range, and take it
    /// above), over a system summed over its modes, and over a chain of four
    /// bodies, whose rational function's bound is checked for groups of
    /// frequencies before it is checked for each.
    #[test]
    fn values_do_not_depend_on_the_rest_of_the_grid() {
        let mut freqs: Vec<f64> = (0..400).map(|i| 0.05 * 1.03f64.powi(i)).collect();
        freqs.insert(7, 0.0);
        let cases = [
            (soft_link(1e-9, 1e-6), "c0.z"),
            (two_ends(), "c3.z"),
            (chain(4), "c3.z"),
            (chain(6), "c0.z"),
        ];
        for (sys, output) in cases {
            let frf = FrequencyResponse::new(&sys).unwrap();
            let whole = frf.transmissibility("seat", output, &freqs).unwrap();
            for (&f, w) in freqs.iter().zip(&whole) {
                let alone = frf.transmissibility("seat", output, &[f]).unwrap()[0];
                let bits = |v: C64| (v.re.to_bits(), v.im.to_bits());
                assert_eq!(bits(alone), bits(*w), "{output}, f = {f}: {alone} vs {w}");
            }
            if output == "c0.z" && sys.n_dofs() > 6 {
                let quantity = Quantity::Displacement {
                    output: sys.dof_index(output).unwrap(),
                    reference: None,
                };
                let chain = frf.chain(0, &quantity).unwrap();
                let mut out = vec![C64::new(0.0, 0.0); freqs.len()];
                let mut ok = vec![Trust::Cancelled; freqs.len()];
                frf.band.solve_chain(&chain, &freqs, &mut out, &mut ok);
                let taken = ok.iter().filter(|&&ok| ok == Trust::Value).count();
                assert!(taken > 20 && taken < freqs.len() - 20, "{taken} taken");
            }
        }
    }

    /// A chain the continuants refuse (a link 1e-9 as stiff as the rest,
    /// outside their trusted range) is solved by the one-frequency
    /// elimination instead: the planner's answer equals the direct solve's.
    /// The unmodified chain, taken by the continuants, equals it to 1e-9.
    #[test]
    fn refused_continuants_fall_back_to_the_direct_solve() {
        for soft in [1e-9, 1.0] {
            let sys = soft_link(soft, soft);
            let freqs = grid(500);
            let frf = FrequencyResponse::new(&sys).unwrap();
            let got = frf.transmissibility("seat", "c23.z", &freqs).unwrap();
            assert!(matches!(frf.kernel, Kernel::Chain));
            let want = FrequencyResponse::direct(&sys)
                .unwrap()
                .transmissibility("seat", "c23.z", &freqs)
                .unwrap();
            for (g, w) in got.iter().zip(&want) {
                assert!(
                    (g - w).norm() <= 1e-9 * w.norm(),
                    "link ×{soft}: {g} vs {w}"
                );
            }
        }
    }
}
