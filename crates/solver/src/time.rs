//! Time response to uniformly sampled base motions.
//!
//! The state `x = [q; q']` obeys `x' = A x + B d(t)` with the drive `d` either
//! the base displacements and velocities (`d = [u; u']`, absolute coordinates)
//! or, for one base given as acceleration `a`, `d = a` in coordinates relative
//! to that base: `q = q_rel + r u` with `r = K⁻¹ Kb[:, b]`, so that
//! `M q_rel'' + C q_rel' + K q_rel = −M r a` (valid when `C r = Cb[:, b]`,
//! which holds for a base that carries the system as a rigid body).
//!
//! A general (coupled) mass matrix enters through `M⁻¹` (a Cholesky solve;
//! for a diagonal `M` the division by each mass as before), and the inertial
//! input `Mb u''` of a body tied to a base by a joint as follows. Given as
//! acceleration, `Mb[:, b] a` joins the drive: `M q_rel'' + … = (Mb[:, b] −
//! M r) a`. Given as displacement and velocity, the state is taken as
//! `q̃ = q − E u` with `M E = Mb`, which removes `u''` from the equations:
//! `M q̃'' + C q̃' + K q̃ = (Kb − K E) u + (Cb − C E) u'`; the outputs add
//! `E u`, `E u'` and `E u''` back, `u''` by central differences of the given
//! velocity series (three-point one-sided at the ends).

use nalgebra::{Cholesky, DMatrix, DVector};
use wbv_mdof::System;

use crate::error::{Error, Result, check_series, input_index, output_index};
use crate::state::{RIGID_TOLERANCE, damping_residual, static_influence};

mod exact;
mod problem;
mod record;
mod stepper;
#[cfg(test)]
mod tests;

use exact::*;
use problem::*;
use record::*;

/// The plain state matrix `[[0, I], [−M⁻¹K, −M⁻¹C]]` of `x = [q; q']`.
pub(crate) fn state_matrix(sys: &System) -> DMatrix<f64> {
    let n = sys.n_dofs();
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    if sys.mass_is_diagonal() {
        let m = sys.mass_diagonal();
        for i in 0..n {
            a[(i, n + i)] = 1.0;
            for j in 0..n {
                a[(n + i, j)] = -sys.stiffness()[(i, j)] / m[i];
                a[(n + i, n + j)] = -sys.damping()[(i, j)] / m[i];
            }
        }
        return a;
    }
    // `System::new` checked that M is symmetric positive definite.
    let chol = Cholesky::new_unchecked(sys.mass().clone());
    let mk = chol.solve(sys.stiffness());
    let mc = chol.solve(sys.damping());
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        for j in 0..n {
            a[(n + i, j)] = -mk[(i, j)];
            a[(n + i, n + j)] = -mc[(i, j)];
        }
    }
    a
}

/// The displacement and velocity series of one base.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseSeries {
    /// The input label (`front_road`, `seat.x`).
    pub base: String,
    /// Base displacement at each sample (m).
    pub displacement: Vec<f64>,
    /// Base velocity at each sample (m/s).
    pub velocity: Vec<f64>,
}

impl BaseSeries {
    /// A base series from its displacement and velocity samples.
    pub fn new(base: &str, displacement: Vec<f64>, velocity: Vec<f64>) -> Self {
        BaseSeries {
            base: base.to_string(),
            displacement,
            velocity,
        }
    }

    /// A base series from displacement alone, the velocity by central
    /// differences (one-sided at the ends) with sample step `dt_s` (s).
    pub fn from_displacement(base: &str, displacement: Vec<f64>, dt_s: f64) -> Self {
        let n = displacement.len();
        let velocity = (0..n)
            .map(|k| {
                if n < 2 {
                    0.0
                } else if k == 0 {
                    (displacement[1] - displacement[0]) / dt_s
                } else if k == n - 1 {
                    (displacement[n - 1] - displacement[n - 2]) / dt_s
                } else {
                    (displacement[k + 1] - displacement[k - 1]) / (2.0 * dt_s)
                }
            })
            .collect();
        BaseSeries::new(base, displacement, velocity)
    }
}

/// Prescribed base motion, uniformly sampled.
#[derive(Debug, Clone, PartialEq)]
pub enum BaseMotion<'a> {
    /// One base moving with the given acceleration (m/s²), starting at rest;
    /// every other base is held. Solved in coordinates relative to that base.
    Acceleration {
        /// The input label (`seat`).
        base: &'a str,
        /// Base acceleration at each sample (m/s²), borrowed.
        samples: &'a [f64],
    },
    /// Displacement and velocity series for some bases (the others are held),
    /// e.g. front and rear wheel road profiles.
    Displacement(Vec<BaseSeries>),
}

/// The time-stepping scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Integrator {
    /// Exact discretization of the state equation with a first-order hold on
    /// the input (matrix exponential), then a dense recursion.
    #[default]
    Exact,
    /// Newmark-β, average acceleration (β = 1/4, γ = 1/2): second order.
    Newmark,
    /// Classical fourth-order Runge–Kutta on the state equation, the input
    /// interpolated linearly between samples.
    Rk4,
}

/// Response histories at the sample instants.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeHistory {
    /// Sample times (s), starting at 0.
    pub time_s: Vec<f64>,
    /// The output DoF labels, in the order of the series below.
    pub outputs: Vec<String>,
    /// Absolute acceleration of each output (m/s², rad/s² for pitch).
    pub acceleration: Vec<Vec<f64>>,
    /// Absolute velocity of each output (m/s, rad/s).
    pub velocity: Vec<Vec<f64>>,
    /// Absolute displacement of each output from static equilibrium (m, rad).
    pub displacement: Vec<Vec<f64>>,
    /// Labels of the bases, in the order of `base_force`.
    pub base_labels: Vec<String>,
    /// Force each base exerts on the system along its motion (N), about static
    /// equilibrium: `F = Kbb u + Cbb u' + Mbb u'' − Kbᵀ q − Cbᵀ q' − Mbᵀ q''`
    /// (`Mb`, `Mbb`: the inertia of bodies tied to the base by joints; for
    /// bases given as displacement and velocity `u''` is taken from the
    /// velocity series as for the accelerations).
    pub base_force: Vec<Vec<f64>>,
}

impl TimeHistory {
    /// The acceleration series of an output label, if requested.
    pub fn acceleration_of(&self, label: &str) -> Option<&[f64]> {
        let i = self.outputs.iter().position(|o| o == label)?;
        Some(&self.acceleration[i])
    }

    /// The base force series of a base label (`seat` or `seat.z`), if present.
    pub fn base_force_of(&self, label: &str) -> Option<&[f64]> {
        let vertical = format!("{label}.z");
        let i = self
            .base_labels
            .iter()
            .position(|l| l == label || *l == vertical)?;
        Some(&self.base_force[i])
    }
}

/// The uniform sample step of a time column (s): the mean step, after checking
/// that every step is within 1 % of it (the rounding of time stamps in text
/// files is tolerated).
///
/// # Errors
/// [`Error::SeriesLength`] for fewer than two samples,
/// [`Error::NonFiniteSample`], [`Error::NonUniformSampling`],
/// [`Error::BadTimeStep`] for a non-increasing column.
pub fn sample_step(times_s: &[f64]) -> Result<f64> {
    check_series("time", times_s)?;
    if times_s.len() < 2 {
        return Err(Error::SeriesLength {
            series: "time".to_string(),
            len: times_s.len(),
            expected: 2,
        });
    }
    let mean = (times_s[times_s.len() - 1] - times_s[0]) / (times_s.len() - 1) as f64;
    if mean.is_nan() || mean <= 0.0 {
        return Err(Error::BadTimeStep { value: mean });
    }
    for (index, w) in times_s.windows(2).enumerate() {
        let step = w[1] - w[0];
        if (step - mean).abs() > 0.01 * mean {
            return Err(Error::NonUniformSampling {
                index,
                step,
                expected: mean,
            });
        }
    }
    Ok(mean)
}

/// Time response by the exact discretization ([`Integrator::Exact`]).
///
/// # Errors
/// As [`simulate_with`].
pub fn simulate<S: AsRef<str>>(
    sys: &System,
    motion: &BaseMotion<'_>,
    dt_s: f64,
    outputs: &[S],
) -> Result<TimeHistory> {
    simulate_with(sys, motion, dt_s, outputs, Integrator::Exact)
}

/// The time step checked and the row index of each output (as [`simulate`]
/// names them).
fn step_and_outputs<S: AsRef<str>>(sys: &System, dt_s: f64, outputs: &[S]) -> Result<Vec<usize>> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(Error::BadTimeStep { value: dt_s });
    }
    outputs
        .iter()
        .map(|o| output_index(sys, o.as_ref()))
        .collect()
}

/// Time response of `sys` to `motion` sampled every `dt_s` seconds, reporting
/// the absolute acceleration, velocity and displacement of each DoF in
/// `outputs` and the force on every base.
///
/// The state `x = [q; q']` obeys `x' = A x + B d(t)`, `A = [[0, I], [−M⁻¹K,
/// −M⁻¹C]]`, for any symmetric positive-definite `M`; the inertial input
/// `Mb u''` enters as the module docs say. For [`BaseMotion::Displacement`] the drive is `d = [u; u']`
/// (absolute coordinates). For [`BaseMotion::Acceleration`] the DoFs are
/// taken relative to the base, `q = q_rel + r u_b` with `r = K⁻¹ Kb[:, b]`,
/// so that `M q_rel'' + C q_rel' + K q_rel = −M r a` — exact when
/// `C r = Cb[:, b]` (checked; it holds for a base carrying the system
/// rigidly). The base velocity and displacement needed for absolute outputs
/// integrate the piecewise-linear acceleration exactly.
///
/// The system starts at rest: for [`BaseMotion::Displacement`] in static
/// equilibrium with the first base displacements (`q = K⁻¹ Kb u(0)`,
/// `q' = 0`); for [`BaseMotion::Acceleration`] with the base at rest at 0.
///
/// # Errors
/// [`Error::BadTimeStep`], unknown labels, [`Error::DuplicateInput`],
/// [`Error::SeriesLength`] when series differ in length or are empty,
/// [`Error::NonFiniteSample`], and [`Error::NotRigidBase`] when a base given as
/// acceleration does not carry the system rigidly in its damping.
pub fn simulate_with<S: AsRef<str>>(
    sys: &System,
    motion: &BaseMotion<'_>,
    dt_s: f64,
    outputs: &[S],
    integrator: Integrator,
) -> Result<TimeHistory> {
    let out_idx = step_and_outputs(sys, dt_s, outputs)?;
    let (problem, win) = Problem::new(sys, motion, dt_s, &out_idx)?;
    let len = win.end;
    let mut rec = Recorder::new(&problem, &problem.out_c, &problem.out_d, len);
    match integrator {
        Integrator::Exact => Exact::new(&problem).advance(&problem, &win, len, &mut rec),
        Integrator::Newmark => problem.run_newmark(&win, &mut rec),
        Integrator::Rk4 => problem.run_rk4(&win, &mut rec),
    }
    let y = rec.finish();
    let no = out_idx.len();
    let mut it = y.into_iter();
    let mut take = |k: usize| (&mut it).take(k).collect::<Vec<_>>();
    let displacement = take(no);
    let velocity = take(no);
    let mut acceleration = take(no);
    let mut base_force = take(sys.n_bases());
    if let BaseMotion::Displacement(series) = motion {
        add_tied_acceleration(
            sys,
            &problem.tied,
            series,
            &out_idx,
            dt_s,
            &mut acceleration,
            &mut base_force,
        )?;
    }
    Ok(TimeHistory {
        time_s: (0..len).map(|k| k as f64 * dt_s).collect(),
        outputs: outputs.iter().map(|s| s.as_ref().to_string()).collect(),
        acceleration,
        velocity,
        displacement,
        base_labels: sys.base_labels().to_vec(),
        base_force,
    })
}

/// A time response computed as the base acceleration arrives: push chunks
/// of any length, read the samples each push completes, finish at the end.
/// Memory is that of the model and a block, whatever the record's length,
/// and the results equal [`simulate`]'s bit for bit (the recursion runs in
/// the same blocks; samples wait, at most a block, until one is full).
///
/// ```
/// use wbv_mdof::{Base, Body, Coefficients, Dof, Element, Model};
/// use wbv_solver::{BaseMotion, Simulation, simulate};
///
/// let mut m = Model::new("sdof");
/// m.bases.push(Base::new("seat"));
/// m.bodies.push(Body::new("mass", 10.0, &[Dof::Z]));
/// m.elements.push(Element::spring_damper(
///     "k", "mass", "seat", Coefficients { k: 4.0e4, c: 120.0 },
/// ));
/// let sys = m.assemble()?;
/// let a: Vec<f64> = (0..5000).map(|k| (0.02 * k as f64).sin()).collect();
/// let mut sim = Simulation::new(&sys, "seat", 1e-3, &["mass.z"])?;
/// let mut streamed = Vec::new();
/// for chunk in a.chunks(777) {
///     streamed.extend_from_slice(sim.push(chunk)?.acceleration(0));
/// }
/// streamed.extend_from_slice(sim.finish()?.acceleration(0));
/// let whole = simulate(&sys, &BaseMotion::Acceleration { base: "seat", samples: &a }, 1e-3, &["mass.z"])?;
/// assert_eq!(streamed, whole.acceleration[0]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct Simulation {
    problem: Problem,
    exact: Exact,
    rec: Recorder,
    outputs: usize,
    /// Samples from `offset` on that the recursion has not passed.
    pending: Vec<f64>,
    offset: usize,
    /// Index of the first sample of the last block handed out.
    first: usize,
}

/// The samples one [`Simulation::push`] (or [`Simulation::finish`])
/// completed, for each output in the order asked.
#[derive(Debug, Clone, Copy)]
pub struct ResponseBlock<'s> {
    first: usize,
    outputs: usize,
    rows: &'s [Vec<f64>],
}

impl ResponseBlock<'_> {
    /// Index of the block's first sample in the record.
    pub fn first_sample(&self) -> usize {
        self.first
    }

    /// Samples in the block.
    pub fn len(&self) -> usize {
        self.rows.first().map_or(0, Vec::len)
    }

    /// Whether the block has no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Absolute displacement of output `o` (m, rad).
    pub fn displacement(&self, o: usize) -> &[f64] {
        &self.rows[o]
    }

    /// Absolute velocity of output `o` (m/s, rad/s).
    pub fn velocity(&self, o: usize) -> &[f64] {
        &self.rows[self.outputs + o]
    }

    /// Absolute acceleration of output `o` (m/s², rad/s²).
    pub fn acceleration(&self, o: usize) -> &[f64] {
        &self.rows[2 * self.outputs + o]
    }

    /// Force of base `c` on the system (N), in the order of the system's bases.
    pub fn base_force(&self, c: usize) -> &[f64] {
        &self.rows[3 * self.outputs + c]
    }
}

impl Simulation {
    /// A simulation of `sys` driven by the acceleration of `base`, sampled
    /// every `dt_s` seconds, reporting `outputs` (as [`simulate`]).
    ///
    /// # Errors
    /// [`Error::BadTimeStep`], unknown labels, [`Error::NotRigidBase`].
    pub fn new<S: AsRef<str>>(
        sys: &System,
        base: &str,
        dt_s: f64,
        outputs: &[S],
    ) -> Result<Simulation> {
        let out_idx = step_and_outputs(sys, dt_s, outputs)?;
        let problem = Problem::accelerated(sys, base, dt_s, &out_idx)?;
        let rec = Recorder::new(&problem, &problem.out_c, &problem.out_d, 2 * BLOCK);
        Ok(Simulation {
            exact: Exact::new(&problem),
            problem,
            rec,
            outputs: out_idx.len(),
            pending: Vec::new(),
            offset: 0,
            first: 0,
        })
    }

    /// Takes the next samples of the base acceleration (m/s²) and returns
    /// the samples of the response now complete (whole blocks).
    ///
    /// # Errors
    /// [`Error::NonFiniteSample`] (then the simulation is spent).
    pub fn push(&mut self, samples: &[f64]) -> Result<ResponseBlock<'_>> {
        check_finite(self.problem.base_label(), samples)?;
        self.pending.extend_from_slice(samples);
        let end = self.offset + self.pending.len();
        let done = self.exact.next.max(1);
        let end = if end > done {
            done + (end - done) / BLOCK * BLOCK
        } else {
            done.min(end)
        };
        Ok(self.run(end))
    }

    /// Completes the record: the samples still waiting.
    ///
    /// # Errors
    /// [`Error::SeriesLength`] when no sample was pushed.
    pub fn finish(&mut self) -> Result<ResponseBlock<'_>> {
        let end = self.offset + self.pending.len();
        if end == 0 {
            return Err(Error::SeriesLength {
                series: self.problem.base_label().to_string(),
                len: 0,
                expected: 1,
            });
        }
        Ok(self.run(end))
    }

    fn run(&mut self, end: usize) -> ResponseBlock<'_> {
        self.rec.clear();
        self.first = self.exact.next;
        if end > self.exact.next && !self.pending.is_empty() {
            let win = Window {
                series: vec![Some(self.pending.as_slice())],
                offset: self.offset,
                end: self.offset + self.pending.len(),
            };
            self.exact.advance(&self.problem, &win, end, &mut self.rec);
            // Keep the last sample passed (the next step starts from it).
            let keep_from = self.exact.next - 1;
            self.pending.drain(..keep_from - self.offset);
            self.offset = keep_from;
        }
        ResponseBlock {
            first: self.first,
            outputs: self.outputs,
            rows: self.rec.outputs(),
        }
    }
}

/// Adds `E u''` to the acceleration of each output (DoF `out_idx[o]`) and
/// `(Mbb − Mbᵀ E) u''` to the base forces for a displacement drive (see the
/// module docs), `u''` by central differences of each base's velocity series
/// (three-point one-sided at the ends).
fn add_tied_acceleration(
    sys: &System,
    tied: &DMatrix<f64>,
    series: &[BaseSeries],
    out_idx: &[usize],
    dt: f64,
    acceleration: &mut [Vec<f64>],
    base_force: &mut [Vec<f64>],
) -> Result<()> {
    for s in series {
        let c = input_index(sys, &s.base)?;
        // Force on base `e` per unit acceleration of base `c`.
        let carried: Vec<f64> = (0..sys.n_bases())
            .map(|e| sys.base_mass()[(e, c)] - sys.input_mass().column(e).dot(&tied.column(c)))
            .collect();
        if out_idx.iter().all(|&j| tied[(j, c)] == 0.0) && carried.iter().all(|&w| w == 0.0) {
            continue;
        }
        let v = &s.velocity;
        let len = v.len();
        // Second order everywhere: central, and the three-point one-sided
        // differences at the ends.
        let acc = |k: usize| match (k, len) {
            (_, 0 | 1) => 0.0,
            (_, 2) => (v[1] - v[0]) / dt,
            (0, _) => (-3.0 * v[0] + 4.0 * v[1] - v[2]) / (2.0 * dt),
            (k, _) if k == len - 1 => {
                (3.0 * v[len - 1] - 4.0 * v[len - 2] + v[len - 3]) / (2.0 * dt)
            }
            (k, _) => (v[k + 1] - v[k - 1]) / (2.0 * dt),
        };
        for (o, &j) in out_idx.iter().enumerate() {
            let e = tied[(j, c)];
            if e != 0.0 {
                for (k, a) in acceleration[o].iter_mut().enumerate() {
                    *a += e * acc(k);
                }
            }
        }
        for (force, &w) in base_force.iter_mut().zip(&carried) {
            if w != 0.0 {
                for (k, f) in force.iter_mut().enumerate() {
                    *f += w * acc(k);
                }
            }
        }
    }
    Ok(())
}

/// `M⁻¹ X` for the system's `M`: the division of each row by its mass for a
/// diagonal `M` (rounding as before), a Cholesky solve otherwise.
fn mass_solve(sys: &System, x: &DMatrix<f64>) -> DMatrix<f64> {
    if sys.mass_is_diagonal() {
        let m = sys.mass_diagonal();
        return DMatrix::from_fn(x.nrows(), x.ncols(), |i, c| x[(i, c)] / m[i]);
    }
    // `System::new` checked that M is symmetric positive definite.
    Cholesky::new_unchecked(sys.mass().clone()).solve(x)
}

/// [`check_series`] for long series: a pass in chunks without an early exit
/// (so it vectorizes), the per-sample check only to name a bad sample.
fn check_finite(series: &str, samples: &[f64]) -> Result<()> {
    let finite = samples
        .chunks(BLOCK)
        .all(|c| c.iter().fold(true, |ok, v| ok & v.is_finite()));
    if finite {
        Ok(())
    } else {
        check_series(series, samples)
    }
}
