//! Fixed-step generalized-α integration of the index-3 equations, with the
//! joint forces from the multipliers at every step.
//!
//! The scheme is Chung & Hulbert (1993, *J. Appl. Mech.* 60:371–375) in the
//! form Arnold & Brüls (2007, *Multibody Syst. Dyn.* 18:185–202) give for
//! constrained mechanical systems: an acceleration-like variable `ā`,
//!
//! ```text
//! (1 − α_m) ā_{n+1} + α_m ā_n = (1 − α_f) a_{n+1} + α_f a_n
//! q_{n+1} = q_n + h v_n + h² (½ − β) ā_n + h² β ā_{n+1}
//! v_{n+1} = v_n + h (1 − γ) ā_n + h γ ā_{n+1}
//! M a_{n+1} + Φ_qᵀ λ_{n+1} = Q(q_{n+1}, v_{n+1}, t_{n+1}),   Φ(q_{n+1}, t_{n+1}) = 0
//! ```
//!
//! solved by Newton's method on `(a_{n+1}, λ_{n+1})` with the iteration matrix
//! `[[β′M + γ′C + K, Φ_qᵀ], [Φ_q, 0]]`, its constraint rows and multipliers
//! scaled by `β′` (Bottasso, Bauchau & Cardona 2007) so that it stays well
//! conditioned for small steps. The matrix is kept between steps and
//! refreshed when the iteration slows.

use nalgebra::{DMatrix, DVector, Dyn, LU};
use wbv_vehicle::BadValue;

use crate::error::{Error, Result, positive};
use crate::excitation::Excitation;
use crate::mechanism::{JointForce, Mechanism};
use crate::statics::State;

/// The parameters of the generalized-α scheme.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeneralizedAlpha {
    /// Step (s); a run uses the largest step not above it that divides the
    /// output sample step.
    pub step_s: f64,
    /// Spectral radius at infinite frequency, 0 ≤ ρ∞ ≤ 1 (1: no numerical
    /// damping; 0: asymptotic annihilation).
    pub rho_inf: f64,
}

impl Default for GeneralizedAlpha {
    /// h = 0.25 ms and ρ∞ = 0.8.
    fn default() -> Self {
        GeneralizedAlpha {
            step_s: 2.5e-4,
            rho_inf: 0.8,
        }
    }
}

impl GeneralizedAlpha {
    /// `(α_m, α_f, γ, β)` from ρ∞ (Chung & Hulbert 1993, Eqs. 25 and 17;
    /// β from Eq. 20 for second order and maximal high-frequency damping).
    pub fn coefficients(&self) -> (f64, f64, f64, f64) {
        let r = self.rho_inf;
        let am = (2.0 * r - 1.0) / (r + 1.0);
        let af = r / (r + 1.0);
        let g = 0.5 + af - am;
        let b = 0.25 * (g + 0.5) * (g + 0.5);
        (am, af, g, b)
    }

    fn validate(&self) -> Result<()> {
        positive(|| "integrator".into(), "step_s", self.step_s)?;
        if !(0.0..=1.0).contains(&self.rho_inf) {
            return Err(BadValue {
                item: "integrator".into(),
                field: "rho_inf",
                expected: "must be between 0 and 1",
                value: self.rho_inf,
            }
            .into());
        }
        Ok(())
    }
}

/// Newton iterations before the step is retried with half the step.
const MAX_ITERATIONS: usize = 12;
/// Iterations after which the iteration matrix is refreshed for the next step.
const REFRESH_AFTER: usize = 3;
/// Constraint tolerance of the Newton iteration (m, rad).
pub const CONSTRAINT_TOLERANCE: f64 = 1e-12;

/// A time integration in progress: the current state and what it needs to
/// take the next step.
#[derive(Debug)]
pub struct Run<'a> {
    mech: &'a Mechanism,
    excitation: &'a Excitation,
    params: GeneralizedAlpha,
    state: State,
    abar: DVector<f64>,
    lu: Option<(f64, LU<f64, Dyn, Dyn>)>,
    refresh: bool,
    // Work arrays.
    q: DVector<f64>,
    v: DVector<f64>,
    forces: DVector<f64>,
    residual: DVector<f64>,
    phi: DVector<f64>,
    jac: DMatrix<f64>,
    rhs: DVector<f64>,
    /// Largest constraint error after any step (m, rad).
    max_constraint_error: f64,
    newton_iterations: usize,
    steps: usize,
}

impl Mechanism {
    /// Accelerations and multipliers at `(q, v, t)` from the index-1 system
    /// `[[M, Φ_qᵀ], [Φ_q, 0]] [a; λ] = [Q; γ]`.
    ///
    /// # Errors
    /// [`Error::Singular`] when the system matrix is singular.
    pub fn accelerations(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        t: f64,
        excitation: &Excitation,
    ) -> Result<(DVector<f64>, DVector<f64>)> {
        self.stabilized_accelerations(q, v, t, excitation, 0.0)
    }

    /// As [`Mechanism::accelerations`] with Baumgarte's stabilization
    /// (1972): the constraint rows ask `Φ̈ + 2α Φ̇ + α² Φ = 0` (α in 1/s), so
    /// that drift decays; the index-1 form for ODE integrators.
    ///
    /// # Errors
    /// [`Error::Singular`] when the system matrix is singular.
    pub fn stabilized_accelerations(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        t: f64,
        excitation: &Excitation,
        alpha: f64,
    ) -> Result<(DVector<f64>, DVector<f64>)> {
        let (n, m) = (self.n_coords(), self.n_rows);
        let base = excitation.base_state(t);
        let mut jac = DMatrix::zeros(m, n);
        self.jacobian(q, &mut jac);
        let mut forces = DVector::zeros(n);
        self.applied_forces(q, v, t, excitation, &base, &mut forces);
        let mut gamma = DVector::zeros(m);
        self.gamma(q, v, &base, &mut gamma);
        if alpha != 0.0 {
            let mut phi = DVector::zeros(m);
            self.constraints(q, &base, &mut phi);
            let mut rate = DVector::zeros(m);
            self.constraint_rate(&base, &mut rate);
            rate += &jac * v;
            gamma -= 2.0 * alpha * rate + alpha * alpha * phi;
        }
        let mut big = DMatrix::zeros(n + m, n + m);
        for i in 0..n {
            big[(i, i)] = self.mass[i];
        }
        big.view_mut((0, n), (n, m)).copy_from(&jac.transpose());
        big.view_mut((n, 0), (m, n)).copy_from(&jac);
        let mut rhs = DVector::zeros(n + m);
        rhs.rows_mut(0, n).copy_from(&forces);
        rhs.rows_mut(n, m).copy_from(&gamma);
        let x = big.lu().solve(&rhs).ok_or(Error::Singular {
            stage: "accelerations",
        })?;
        Ok((x.rows(0, n).clone_owned(), x.rows(n, m).clone_owned()))
    }

    /// The force of every enabled joint on its child body at `state`, in
    /// the order of [`Mechanism::joint_names`].
    pub fn joint_forces(&self, state: &State) -> Vec<JointForce> {
        (0..self.joints.len())
            .map(|j| self.joint_force(j, &state.lambda))
            .collect()
    }

    /// The Newton–Euler residual of every body at `state`, formed anew from
    /// the joint forces, the elements and gravity: `M a + Φ_qᵀ λ − Q`
    /// (N, N·m; zero at an exact solution).
    pub fn residual(&self, state: &State, excitation: &Excitation) -> DVector<f64> {
        let base = excitation.base_state(state.time_s);
        let mut forces = DVector::zeros(self.n_coords());
        self.applied_forces(
            &state.q,
            &state.v,
            state.time_s,
            excitation,
            &base,
            &mut forces,
        );
        let mut r = self.mass.component_mul(&state.a) - forces;
        self.add_constraint_forces(&state.q, &state.lambda, &mut r);
        r
    }

    /// Constraint values at `state` (m, rad).
    pub fn constraint_error(&self, state: &State, excitation: &Excitation) -> f64 {
        let mut phi = DVector::zeros(self.n_rows);
        self.constraints(&state.q, &excitation.base_state(state.time_s), &mut phi);
        phi.amax()
    }
}

impl<'a> Run<'a> {
    /// Starts an integration from `start` (its accelerations and multipliers
    /// are recomputed from the index-1 system, so the start is consistent).
    ///
    /// # Errors
    /// [`Error::BadValue`] for a bad step or ρ∞; [`Error::Singular`].
    pub fn new(
        mech: &'a Mechanism,
        excitation: &'a Excitation,
        start: &State,
        params: GeneralizedAlpha,
    ) -> Result<Run<'a>> {
        params.validate()?;
        let (n, m) = (mech.n_coords(), mech.n_rows);
        let (a, lambda) = mech.accelerations(&start.q, &start.v, start.time_s, excitation)?;
        let state = State {
            time_s: start.time_s,
            q: start.q.clone(),
            v: start.v.clone(),
            a: a.clone(),
            lambda,
        };
        Ok(Run {
            mech,
            excitation,
            params,
            state,
            abar: a,
            lu: None,
            refresh: true,
            q: DVector::zeros(n),
            v: DVector::zeros(n),
            forces: DVector::zeros(n),
            residual: DVector::zeros(n),
            phi: DVector::zeros(m),
            jac: DMatrix::zeros(m, n),
            rhs: DVector::zeros(n + m),
            max_constraint_error: 0.0,
            newton_iterations: 0,
            steps: 0,
        })
    }

    /// The current state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Largest constraint error after any step so far (m, rad).
    pub fn max_constraint_error(&self) -> f64 {
        self.max_constraint_error
    }

    /// Mean Newton iterations per step so far.
    pub fn mean_iterations(&self) -> f64 {
        self.newton_iterations as f64 / self.steps.max(1) as f64
    }

    /// Advances by `h` (s); a step whose Newton iteration fails is retried
    /// as two half steps (down to 1/16 of `h`).
    ///
    /// # Errors
    /// [`Error::NoConvergence`] when even the shortest step fails;
    /// [`Error::Singular`].
    pub fn step(&mut self, h: f64) -> Result<()> {
        self.step_depth(h, 0)
    }

    fn step_depth(&mut self, h: f64, depth: usize) -> Result<()> {
        match self.try_step(h) {
            Ok(()) => Ok(()),
            Err(Error::NoConvergence { .. }) if depth < 4 => {
                self.refresh = true;
                self.step_depth(0.5 * h, depth + 1)?;
                self.step_depth(0.5 * h, depth + 1)?;
                self.refresh = true;
                Ok(())
            }
            Err(e) => Err(e),
        }
    }

    fn try_step(&mut self, h: f64) -> Result<()> {
        let mech = self.mech;
        let (n, m) = (mech.n_coords(), mech.n_rows);
        let (am, af, g, b) = self.params.coefficients();
        let t = self.state.time_s + h;
        let base = self.excitation.base_state(t);
        // q = q_pred + cq a, v = v_pred + cv a (a = a_{n+1}).
        let s = &self.state;
        let abar_known = (af * &s.a - am * &self.abar) / (1.0 - am);
        let q_pred = &s.q + h * &s.v + (h * h * (0.5 - b)) * &self.abar + (h * h * b) * &abar_known;
        let v_pred = &s.v + (h * (1.0 - g)) * &self.abar + (h * g) * &abar_known;
        let cq = h * h * b * (1.0 - af) / (1.0 - am);
        let cv = h * g * (1.0 - af) / (1.0 - am);
        let beta_p = 1.0 / cq;
        let gamma_p = cv / cq;
        let mut a = s.a.clone();
        let mut lambda = s.lambda.clone();
        let refresh_needed = self.refresh
            || self
                .lu
                .as_ref()
                .is_none_or(|(hh, _)| hh.to_bits() != h.to_bits());
        if refresh_needed {
            self.q.copy_from(&q_pred);
            self.q.axpy(cq, &a, 1.0);
            self.factor(h, beta_p, gamma_p, &lambda)?;
            self.refresh = false;
        }
        let tol_f = &mech.force_tolerance;
        for it in 0..MAX_ITERATIONS {
            self.q.copy_from(&q_pred);
            self.q.axpy(cq, &a, 1.0);
            self.v.copy_from(&v_pred);
            self.v.axpy(cv, &a, 1.0);
            mech.applied_forces(
                &self.q,
                &self.v,
                t,
                self.excitation,
                &base,
                &mut self.forces,
            );
            self.residual.copy_from(&mech.mass.component_mul(&a));
            self.residual -= &self.forces;
            mech.add_constraint_forces(&self.q, &lambda, &mut self.residual);
            mech.constraints(&self.q, &base, &mut self.phi);
            let force_ok = self
                .residual
                .iter()
                .zip(tol_f.iter())
                .all(|(r, tol)| r.abs() <= *tol);
            let phi_err = self.phi.amax();
            if it > 0 && force_ok && phi_err <= CONSTRAINT_TOLERANCE {
                self.newton_iterations += it;
                self.steps += 1;
                if it > REFRESH_AFTER {
                    self.refresh = true;
                }
                let abar_new = &abar_known + ((1.0 - af) / (1.0 - am)) * &a;
                self.max_constraint_error = self.max_constraint_error.max(phi_err);
                self.abar = abar_new;
                self.state = State {
                    time_s: t,
                    q: self.q.clone(),
                    v: self.v.clone(),
                    a,
                    lambda,
                };
                return Ok(());
            }
            if !(self.residual.iter().all(|x| x.is_finite()) && phi_err.is_finite()) {
                break;
            }
            for i in 0..n {
                self.rhs[i] = -self.residual[i];
            }
            for i in 0..m {
                self.rhs[n + i] = -beta_p * self.phi[i];
            }
            let Some((_, lu)) = &self.lu else {
                return Err(Error::Singular { stage: "time step" });
            };
            if !lu.solve_mut(&mut self.rhs) {
                return Err(Error::Singular { stage: "time step" });
            }
            for i in 0..n {
                a[i] += beta_p * self.rhs[i];
            }
            for i in 0..m {
                lambda[i] += beta_p * self.rhs[n + i];
            }
        }
        Err(Error::NoConvergence {
            stage: "generalized-alpha step",
            time_s: t,
            residual: self.residual.amax().max(self.phi.amax()),
        })
    }

    fn factor(&mut self, h: f64, beta_p: f64, gamma_p: f64, lambda: &DVector<f64>) -> Result<()> {
        let mech = self.mech;
        let (n, m) = (mech.n_coords(), mech.n_rows);
        mech.jacobian(&self.q, &mut self.jac);
        let mut k = mech.k_elements.clone();
        mech.add_geometric_stiffness(&self.q, lambda, &mut k);
        let mut big = DMatrix::zeros(n + m, n + m);
        {
            let mut s = big.view_mut((0, 0), (n, n));
            s.copy_from(&k);
            s += gamma_p * &mech.c_elements;
            for i in 0..n {
                s[(i, i)] += beta_p * mech.mass[i];
            }
        }
        big.view_mut((0, n), (n, m))
            .copy_from(&(beta_p * self.jac.transpose()));
        big.view_mut((n, 0), (m, n))
            .copy_from(&(beta_p * &self.jac));
        self.lu = Some((h, big.lu()));
        Ok(())
    }
}

/// Joint-force histories of one run, sampled uniformly from t = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    /// Output sample rate (Hz).
    pub sample_rate_hz: f64,
    /// Sample times (s).
    pub time_s: Vec<f64>,
    /// One series per enabled joint, in the order of [`Mechanism::joint_names`].
    pub joints: Vec<JointSeries>,
    /// Largest constraint error of any step (m, rad).
    pub max_constraint_error: f64,
}

/// The force of one joint on its child body over a run.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSeries {
    /// Joint name.
    pub joint: String,
    /// Forward component (N).
    pub fx: Vec<f64>,
    /// Upward component (N).
    pub fz: Vec<f64>,
}

impl JointSeries {
    /// Magnitude at each sample (N).
    pub fn magnitude(&self) -> Vec<f64> {
        self.fx
            .iter()
            .zip(&self.fz)
            .map(|(x, z)| x.hypot(*z))
            .collect()
    }

    /// Largest magnitude (N).
    pub fn peak(&self) -> f64 {
        self.fx
            .iter()
            .zip(&self.fz)
            .map(|(x, z)| x.hypot(*z))
            .fold(0.0, f64::max)
    }

    /// Root mean square of the magnitude (N).
    pub fn rms(&self) -> f64 {
        let n = self.fx.len().max(1) as f64;
        (self
            .fx
            .iter()
            .zip(&self.fz)
            .map(|(x, z)| x * x + z * z)
            .sum::<f64>()
            / n)
            .sqrt()
    }

    /// Magnitude of the first sample (N): the static value when the run
    /// starts at equilibrium.
    pub fn initial(&self) -> f64 {
        match (self.fx.first(), self.fz.first()) {
            (Some(x), Some(z)) => x.hypot(*z),
            _ => 0.0,
        }
    }
}

/// Integrates from `start` for `duration_s`, recording the joint forces at
/// `sample_rate_hz` (the first sample is `start`). Memory is the output
/// arrays: no state history is kept.
///
/// # Errors
/// [`Error::BadValue`] for a non-positive duration or rate (or a record of
/// more than 10⁸ samples); as [`Run::step`].
pub fn simulate(
    mech: &Mechanism,
    excitation: &Excitation,
    start: &State,
    params: GeneralizedAlpha,
    duration_s: f64,
    sample_rate_hz: f64,
) -> Result<History> {
    positive(|| "run".into(), "duration_s", duration_s)?;
    positive(|| "run".into(), "sample_rate_hz", sample_rate_hz)?;
    let samples = (duration_s * sample_rate_hz).round() + 1.0;
    if samples > 1e8 {
        return Err(BadValue {
            item: "run".into(),
            field: "duration_s",
            expected: "times the sample rate must stay below 1e8 samples",
            value: duration_s,
        }
        .into());
    }
    let samples = samples as usize;
    let dt = 1.0 / sample_rate_hz;
    let substeps = (dt / params.step_s).ceil().max(1.0) as usize;
    let h = dt / substeps as f64;
    let mut run = Run::new(mech, excitation, start, params)?;
    let names = mech.joint_names();
    let mut joints: Vec<JointSeries> = names
        .iter()
        .map(|n| JointSeries {
            joint: (*n).to_owned(),
            fx: Vec::with_capacity(samples),
            fz: Vec::with_capacity(samples),
        })
        .collect();
    let mut time_s = Vec::with_capacity(samples);
    let t0 = start.time_s;
    for i in 0..samples {
        if i > 0 {
            for _ in 0..substeps {
                run.step(h)?;
            }
            // Keep the sample instants exact.
            run.state.time_s = t0 + i as f64 * dt;
        }
        time_s.push(run.state.time_s);
        for (j, series) in joints.iter_mut().enumerate() {
            let f = mech.joint_force(j, &run.state.lambda);
            series.fx.push(f.fx);
            series.fz.push(f.fz);
        }
    }
    Ok(History {
        sample_rate_hz,
        time_s,
        joints,
        max_constraint_error: run.max_constraint_error,
    })
}
