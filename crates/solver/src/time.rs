//! Time response to uniformly sampled base motions.
//!
//! The state `x = [q; q']` obeys `x' = A x + B d(t)` with the drive `d` either
//! the base displacements and velocities (`d = [u; u']`, absolute coordinates)
//! or, for one base given as acceleration `a`, `d = a` in coordinates relative
//! to that base: `q = q_rel + r u` with `r = K⁻¹ Kb[:, b]`, so that
//! `M q_rel'' + C q_rel' + K q_rel = −M r a` (valid when `C r = Cb[:, b]`,
//! which holds for a base that carries the system as a rigid body).

use nalgebra::{DMatrix, DVector};
use wbv_mdof::System;

use crate::error::{Error, Result, check_series, input_index, output_index};
use crate::state::{RIGID_TOLERANCE, damping_residual, state_matrix, static_influence};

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
pub enum BaseMotion {
    /// One base moving with the given acceleration (m/s²), starting at rest;
    /// every other base is held. Solved in coordinates relative to that base.
    Acceleration {
        /// The input label (`seat`).
        base: String,
        /// Base acceleration at each sample (m/s²).
        samples: Vec<f64>,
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
    /// equilibrium: `F = Kbb u + Cbb u' − Kbᵀ q − Cbᵀ q'`.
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
pub fn simulate(
    sys: &System,
    motion: &BaseMotion,
    dt_s: f64,
    outputs: &[&str],
) -> Result<TimeHistory> {
    simulate_with(sys, motion, dt_s, outputs, Integrator::Exact)
}

/// Time response of `sys` to `motion` sampled every `dt_s` seconds, reporting
/// the absolute acceleration, velocity and displacement of each DoF in
/// `outputs` and the force on every base.
///
/// The state `x = [q; q']` obeys `x' = A x + B d(t)`, `A = [[0, I], [−M⁻¹K,
/// −M⁻¹C]]`. For [`BaseMotion::Displacement`] the drive is `d = [u; u']`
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
pub fn simulate_with(
    sys: &System,
    motion: &BaseMotion,
    dt_s: f64,
    outputs: &[&str],
    integrator: Integrator,
) -> Result<TimeHistory> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(Error::BadTimeStep { value: dt_s });
    }
    let out_idx = outputs
        .iter()
        .map(|o| output_index(sys, o))
        .collect::<Result<Vec<_>>>()?;
    let problem = Problem::new(sys, motion, dt_s, &out_idx)?;
    let len = problem.len;
    let mut rec = Recorder::new(&problem.out_c, &problem.out_d, len);
    let mut record = |x: &[f64], w: &[f64]| rec.push(x, w);
    match integrator {
        Integrator::Exact => problem.run_exact(&mut record),
        Integrator::Newmark => problem.run_newmark(&mut record),
        Integrator::Rk4 => problem.run_rk4(&mut record),
    }
    let y = rec.finish();
    let no = out_idx.len();
    let mut it = y.into_iter();
    let mut take = |k: usize| (&mut it).take(k).collect::<Vec<_>>();
    let displacement = take(no);
    let velocity = take(no);
    let acceleration = take(no);
    let base_force = take(sys.n_inputs());
    Ok(TimeHistory {
        time_s: (0..len).map(|k| k as f64 * dt_s).collect(),
        outputs: outputs.iter().map(|s| s.to_string()).collect(),
        acceleration,
        velocity,
        displacement,
        base_labels: sys.base_labels.clone(),
        base_force,
    })
}

/// Samples per block of the output computation.
const BLOCK: usize = 256;

/// The outputs `y = C x + D w` of a run, computed for blocks of samples at
/// once (state-major buffers, so the products vectorize across samples).
struct Recorder {
    /// `C` (rows × m) and `D` (rows × pw), row-major.
    oc: Vec<f64>,
    od: Vec<f64>,
    m: usize,
    pw: usize,
    /// States and inputs of the current block: `xb[c·BLOCK + t]`, `wb[e·BLOCK + t]`.
    xb: Vec<f64>,
    wb: Vec<f64>,
    filled: usize,
    start: usize,
    y: Vec<Vec<f64>>,
}

impl Recorder {
    fn new(out_c: &DMatrix<f64>, out_d: &DMatrix<f64>, len: usize) -> Self {
        let (rows, m, pw) = (out_c.nrows(), out_c.ncols(), out_d.ncols());
        Recorder {
            oc: (0..rows * m).map(|t| out_c[(t / m, t % m)]).collect(),
            od: (0..rows * pw).map(|t| out_d[(t / pw, t % pw)]).collect(),
            m,
            pw,
            xb: vec![0.0; m * BLOCK],
            wb: vec![0.0; pw * BLOCK],
            filled: 0,
            start: 0,
            y: vec![vec![0.0; len]; rows],
        }
    }

    fn push(&mut self, x: &[f64], w: &[f64]) {
        let t = self.filled;
        for (c, v) in x.iter().enumerate() {
            self.xb[c * BLOCK + t] = *v;
        }
        for (e, v) in w.iter().enumerate() {
            self.wb[e * BLOCK + t] = *v;
        }
        self.filled += 1;
        if self.filled == BLOCK {
            self.flush();
        }
    }

    fn flush(&mut self) {
        let n = self.filled;
        for (row, series) in self.y.iter_mut().enumerate() {
            let out = &mut series[self.start..self.start + n];
            out.fill(0.0);
            let coef = self.oc[row * self.m..(row + 1) * self.m]
                .iter()
                .zip(self.xb.chunks_exact(BLOCK))
                .chain(
                    self.od[row * self.pw..(row + 1) * self.pw]
                        .iter()
                        .zip(self.wb.chunks_exact(BLOCK)),
                );
            for (&a, col) in coef {
                if a != 0.0 {
                    for (o, v) in out.iter_mut().zip(&col[..n]) {
                        *o += a * v;
                    }
                }
            }
        }
        self.start += n;
        self.filled = 0;
    }

    fn finish(mut self) -> Vec<Vec<f64>> {
        if self.filled > 0 {
            self.flush();
        }
        self.y
    }
}

/// A discretizable problem: `x' = A x + B d(t)`, outputs `y = C x + D w`.
struct Problem {
    dt: f64,
    len: usize,
    /// State matrix (2n × 2n).
    a: DMatrix<f64>,
    /// Drive matrix (2n × p).
    b: DMatrix<f64>,
    /// Drive samples, `p` per sample, flat.
    drive: Vec<f64>,
    p: usize,
    /// Output-input samples, `pw` per sample, flat.
    w: Vec<f64>,
    pw: usize,
    x0: DVector<f64>,
    /// Output rows: displacements, velocities, accelerations, base forces.
    out_c: DMatrix<f64>,
    out_d: DMatrix<f64>,
    mass: DVector<f64>,
    damping: DMatrix<f64>,
    stiffness: DMatrix<f64>,
}

impl Problem {
    fn new(sys: &System, motion: &BaseMotion, dt: f64, out_idx: &[usize]) -> Result<Problem> {
        let n = sys.n_dofs();
        let nb = sys.n_inputs();
        let m = 2 * n;
        let a = state_matrix(sys);
        let mass = sys.mass_diagonal();
        let no = out_idx.len();
        let (len, b, drive, p, w, pw, x0, s_u, s_v, r_col);
        match motion {
            BaseMotion::Acceleration { base, samples } => {
                let bi = input_index(sys, base)?;
                check_series(base, samples)?;
                if samples.is_empty() {
                    return Err(Error::SeriesLength {
                        series: base.clone(),
                        len: 0,
                        expected: 1,
                    });
                }
                let influence = static_influence(sys)?;
                let residual = damping_residual(sys, &influence, bi);
                if residual > RIGID_TOLERANCE {
                    return Err(Error::NotRigidBase {
                        input: base.clone(),
                        residual,
                    });
                }
                let r = influence.column(bi).into_owned();
                len = samples.len();
                // Drive: −r a in the accelerations.
                let mut bm = DMatrix::zeros(m, 1);
                for i in 0..n {
                    bm[(n + i, 0)] = -r[i];
                }
                b = bm;
                drive = samples.clone();
                p = 1;
                // Output inputs [a, v_b, u_b]: the base velocity and displacement
                // integrate the piecewise-linear acceleration exactly.
                let mut wv = Vec::with_capacity(3 * len);
                let (mut v, mut u) = (0.0, 0.0);
                for k in 0..len {
                    if k > 0 {
                        let (a0, a1) = (samples[k - 1], samples[k]);
                        u += dt * v + dt * dt * (2.0 * a0 + a1) / 6.0;
                        v += dt * (a0 + a1) / 2.0;
                    }
                    wv.extend_from_slice(&[samples[k], v, u]);
                }
                w = wv;
                pw = 3;
                x0 = DVector::zeros(m);
                // Base-force coefficients on u_b and v_b: Kbb − Kbᵀ r, Cbb − Cbᵀ r.
                s_u = DVector::from_fn(nb, |c, _| {
                    sys.base_stiffness[(c, bi)] - sys.input_stiffness.column(c).dot(&r)
                });
                s_v = DVector::from_fn(nb, |c, _| {
                    sys.base_damping[(c, bi)] - sys.input_damping.column(c).dot(&r)
                });
                r_col = Some(r);
            }
            BaseMotion::Displacement(series) => {
                let mut which = vec![None; nb];
                let mut len_opt: Option<usize> = None;
                for (si, s) in series.iter().enumerate() {
                    let bi = input_index(sys, &s.base)?;
                    if which[bi].is_some() {
                        return Err(Error::DuplicateInput {
                            input: s.base.clone(),
                        });
                    }
                    which[bi] = Some(si);
                    check_series(&format!("{} displacement", s.base), &s.displacement)?;
                    check_series(&format!("{} velocity", s.base), &s.velocity)?;
                    let expected = len_opt.unwrap_or(s.displacement.len());
                    for (name, l) in [
                        ("displacement", s.displacement.len()),
                        ("velocity", s.velocity.len()),
                    ] {
                        if l != expected || l == 0 {
                            return Err(Error::SeriesLength {
                                series: format!("{} {name}", s.base),
                                len: l,
                                expected: expected.max(1),
                            });
                        }
                    }
                    len_opt = Some(expected);
                }
                len = len_opt.ok_or(Error::SeriesLength {
                    series: "base motion".to_string(),
                    len: 0,
                    expected: 1,
                })?;
                let mut bm = DMatrix::zeros(m, 2 * nb);
                for i in 0..n {
                    for c in 0..nb {
                        bm[(n + i, c)] = sys.input_stiffness[(i, c)] / mass[i];
                        bm[(n + i, nb + c)] = sys.input_damping[(i, c)] / mass[i];
                    }
                }
                b = bm;
                p = 2 * nb;
                let mut dv = vec![0.0; p * len];
                for (c, si) in which.iter().enumerate() {
                    if let Some(si) = si {
                        let s = &series[*si];
                        for k in 0..len {
                            dv[k * p + c] = s.displacement[k];
                            dv[k * p + nb + c] = s.velocity[k];
                        }
                    }
                }
                w = dv.clone();
                drive = dv;
                pw = p;
                let influence = static_influence(sys)?;
                let u0 = DVector::from_column_slice(&drive[..nb]);
                let q0 = influence * u0;
                let mut x = DVector::zeros(m);
                x.rows_mut(0, n).copy_from(&q0);
                x0 = x;
                s_u = DVector::zeros(0);
                s_v = DVector::zeros(0);
                r_col = None;
            }
        }
        // Outputs: displacement, velocity, acceleration of each output, then forces.
        let rows = 3 * no + nb;
        let mut out_c = DMatrix::zeros(rows, m);
        let mut out_d = DMatrix::zeros(rows, pw);
        for (o, &j) in out_idx.iter().enumerate() {
            out_c[(o, j)] = 1.0;
            out_c[(no + o, n + j)] = 1.0;
            for c in 0..m {
                out_c[(2 * no + o, c)] = a[(n + j, c)];
            }
            match &r_col {
                Some(r) => {
                    out_d[(no + o, 1)] = r[j];
                    out_d[(o, 2)] = r[j];
                }
                None => {
                    for c in 0..pw {
                        out_d[(2 * no + o, c)] = b[(n + j, c)];
                    }
                }
            }
        }
        for c in 0..nb {
            let row = 3 * no + c;
            for i in 0..n {
                out_c[(row, i)] = -sys.input_stiffness[(i, c)];
                out_c[(row, n + i)] = -sys.input_damping[(i, c)];
            }
            if r_col.is_some() {
                out_d[(row, 1)] = s_v[c];
                out_d[(row, 2)] = s_u[c];
            } else {
                for e in 0..nb {
                    out_d[(row, e)] = sys.base_stiffness[(c, e)];
                    out_d[(row, nb + e)] = sys.base_damping[(c, e)];
                }
            }
        }
        Ok(Problem {
            dt,
            len,
            a,
            b,
            drive,
            p,
            w,
            pw,
            x0,
            out_c,
            out_d,
            mass,
            damping: sys.damping.clone(),
            stiffness: sys.stiffness.clone(),
        })
    }

    fn d(&self, k: usize) -> &[f64] {
        &self.drive[k * self.p..(k + 1) * self.p]
    }

    fn wk(&self, k: usize) -> &[f64] {
        &self.w[k * self.pw..(k + 1) * self.pw]
    }

    /// `Φ`, `Γ0`, `Γ1` of `x_{k+1} = Φ x_k + Γ0 d_k + Γ1 d_{k+1}` for a
    /// piecewise-linear drive, from one exponential of the augmented matrix
    /// `[[A h, B h, 0], [0, 0, I], [0, 0, 0]]` = `[[Φ, G1, G2], [0, I, I], [0, 0, I]]`
    /// after exponentiation (time scaled by the step), so `Γ0 = G1 − G2`,
    /// `Γ1 = G2`.
    fn discretize(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let m = self.a.nrows();
        let p = self.p;
        let h = self.dt;
        let mut f = DMatrix::zeros(m + 2 * p, m + 2 * p);
        f.view_mut((0, 0), (m, m)).copy_from(&(&self.a * h));
        f.view_mut((0, m), (m, p)).copy_from(&(&self.b * h));
        for i in 0..p {
            f[(m + i, m + p + i)] = 1.0;
        }
        let e = f.exp();
        let phi = e.view((0, 0), (m, m)).into_owned();
        let g1 = e.view((0, m), (m, p)).into_owned();
        let g2 = e.view((0, m + p), (m, p)).into_owned();
        (phi, &g1 - &g2, g2)
    }

    fn run_exact(&self, record: &mut impl FnMut(&[f64], &[f64])) {
        let (phi, g0, g1) = self.discretize();
        pulp::Arch::new().dispatch(ExactRun {
            problem: self,
            phi: &phi,
            g0: &g0,
            g1: &g1,
            record,
        });
    }

    /// The recursion `x_{k+1} = Φ x_k + Γ0 d_k + Γ1 d_{k+1}` one state entry
    /// at a time (the reference for [`ExactRun`], and large models).
    fn run_exact_scalar(
        &self,
        phi: &DMatrix<f64>,
        g0: &DMatrix<f64>,
        g1: &DMatrix<f64>,
        record: &mut impl FnMut(&[f64], &[f64]),
    ) {
        let m = phi.nrows();
        let p = self.p;
        // Column-major (nalgebra's layout): x_new = Σ_j Φ[:, j] x_j is a
        // sequence of contiguous vector updates.
        let (phi_c, g0_c, g1_c) = (phi.as_slice(), g0.as_slice(), g1.as_slice());
        let mut x: Vec<f64> = self.x0.iter().copied().collect();
        let mut xn = vec![0.0; m];
        record(&x, self.wk(0));
        for k in 1..self.len {
            let (d0, d1) = (self.d(k - 1), self.d(k));
            xn.fill(0.0);
            for (col, &xj) in phi_c.chunks_exact(m).zip(&x) {
                for (v, a) in xn.iter_mut().zip(col) {
                    *v += a * xj;
                }
            }
            for l in 0..p {
                let (c0, c1) = (&g0_c[l * m..(l + 1) * m], &g1_c[l * m..(l + 1) * m]);
                let (u0, u1) = (d0[l], d1[l]);
                for ((v, a), b) in xn.iter_mut().zip(c0).zip(c1) {
                    *v += a * u0 + b * u1;
                }
            }
            std::mem::swap(&mut x, &mut xn);
            record(&x, self.wk(k));
        }
    }

    fn run_rk4(&self, record: &mut impl FnMut(&[f64], &[f64])) {
        let h = self.dt;
        let mut x = self.x0.clone();
        record(x.as_slice(), self.wk(0));
        for k in 1..self.len {
            let d0 = DVector::from_column_slice(self.d(k - 1));
            let d1 = DVector::from_column_slice(self.d(k));
            let dm = (&d0 + &d1) * 0.5;
            let f = |x: &DVector<f64>, d: &DVector<f64>| &self.a * x + &self.b * d;
            let k1 = f(&x, &d0);
            let k2 = f(&(&x + &k1 * (h / 2.0)), &dm);
            let k3 = f(&(&x + &k2 * (h / 2.0)), &dm);
            let k4 = f(&(&x + &k3 * h), &d1);
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            record(x.as_slice(), self.wk(k));
        }
    }

    fn run_newmark(&self, record: &mut impl FnMut(&[f64], &[f64])) {
        let (beta, gamma) = (0.25, 0.5);
        let h = self.dt;
        let n = self.mass.len();
        let mm = DMatrix::from_diagonal(&self.mass);
        // Generalized force f = M · (B's acceleration rows) · d.
        let bf = DMatrix::from_fn(n, self.p, |i, c| self.mass[i] * self.b[(n + i, c)]);
        let force = |k: usize| &bf * DVector::from_column_slice(self.d(k));
        let keff =
            &self.stiffness + &self.damping * (gamma / (beta * h)) + &mm * (1.0 / (beta * h * h));
        let lu = keff.lu();
        let mut q = self.x0.rows(0, n).into_owned();
        let mut v = self.x0.rows(n, n).into_owned();
        let mut acc =
            (force(0) - &self.damping * &v - &self.stiffness * &q).component_div(&self.mass);
        let mut x = DVector::zeros(2 * n);
        x.rows_mut(0, n).copy_from(&q);
        x.rows_mut(n, n).copy_from(&v);
        record(x.as_slice(), self.wk(0));
        for k in 1..self.len {
            let rhs = force(k)
                + &mm
                    * (&q * (1.0 / (beta * h * h))
                        + &v * (1.0 / (beta * h))
                        + &acc * (1.0 / (2.0 * beta) - 1.0))
                + &self.damping
                    * (&q * (gamma / (beta * h))
                        + &v * (gamma / beta - 1.0)
                        + &acc * (h * (gamma / (2.0 * beta) - 1.0)));
            // Keff is K + positive multiples of C and M: symmetric positive definite.
            let qn = lu.solve(&rhs).unwrap_or_else(|| q.clone());
            let an = (&qn - &q) * (1.0 / (beta * h * h))
                - &v * (1.0 / (beta * h))
                - &acc * (1.0 / (2.0 * beta) - 1.0);
            let vn = &v + (&acc * (1.0 - gamma) + &an * gamma) * h;
            q = qn;
            v = vn;
            acc = an;
            x.rows_mut(0, n).copy_from(&q);
            x.rows_mut(n, n).copy_from(&v);
            record(x.as_slice(), self.wk(k));
        }
    }
}
/// The widest state (in vectors of the processor's `f64` lanes) kept in
/// registers by [`ExactRun`].
const MAX_STATE_VECTORS: usize = 8;

/// The exact recursion with the state in vector registers: each step is
/// `Σ_j Φ[:, j] x_j` over the columns (two interleaved sums, to halve the
/// chain of dependent multiply-adds) plus the drive columns, compiled for
/// the instruction set chosen at run time. A state wider than
/// [`MAX_STATE_VECTORS`] vectors runs the scalar recursion.
struct ExactRun<'a, F> {
    problem: &'a Problem,
    phi: &'a DMatrix<f64>,
    g0: &'a DMatrix<f64>,
    g1: &'a DMatrix<f64>,
    record: &'a mut F,
}

impl<F: FnMut(&[f64], &[f64])> pulp::WithSimd for ExactRun<'_, F> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let ExactRun {
            problem,
            phi,
            g0,
            g1,
            record,
        } = self;
        let (m, p, lanes) = (phi.nrows(), problem.p, S::F64_LANES);
        let nv = m.div_ceil(lanes);
        if nv > MAX_STATE_VECTORS {
            problem.run_exact_scalar(phi, g0, g1, record);
            return;
        }
        let padded = nv * lanes;
        // Columns padded to whole vectors (zeros below row m).
        let columns = |a: &DMatrix<f64>| -> Vec<f64> {
            let mut out = vec![0.0; padded * a.ncols()];
            for (j, col) in a.column_iter().enumerate() {
                for (i, v) in col.iter().enumerate() {
                    out[j * padded + i] = *v;
                }
            }
            out
        };
        let (phi_p, g0_p, g1_p) = (columns(phi), columns(g0), columns(g1));
        let (phi_v, _) = S::as_simd_f64s(&phi_p);
        let (g0_v, _) = S::as_simd_f64s(&g0_p);
        let (g1_v, _) = S::as_simd_f64s(&g1_p);
        let mut x = vec![0.0; padded];
        x[..m].copy_from_slice(problem.x0.as_slice());
        record(&x[..m], problem.wk(0));
        let zero = simd.splat_f64s(0.0);
        for k in 1..problem.len {
            let (d0, d1) = (problem.d(k - 1), problem.d(k));
            let mut even = [zero; MAX_STATE_VECTORS];
            let mut odd = [zero; MAX_STATE_VECTORS];
            let mut j = 0;
            while j + 1 < m {
                let (xa, xb) = (simd.splat_f64s(x[j]), simd.splat_f64s(x[j + 1]));
                for v in 0..nv {
                    even[v] = simd.mul_add_f64s(phi_v[j * nv + v], xa, even[v]);
                    odd[v] = simd.mul_add_f64s(phi_v[(j + 1) * nv + v], xb, odd[v]);
                }
                j += 2;
            }
            if j < m {
                let xa = simd.splat_f64s(x[j]);
                for v in 0..nv {
                    even[v] = simd.mul_add_f64s(phi_v[j * nv + v], xa, even[v]);
                }
            }
            for l in 0..p {
                let (u0, u1) = (simd.splat_f64s(d0[l]), simd.splat_f64s(d1[l]));
                for v in 0..nv {
                    even[v] = simd.mul_add_f64s(g0_v[l * nv + v], u0, even[v]);
                    odd[v] = simd.mul_add_f64s(g1_v[l * nv + v], u1, odd[v]);
                }
            }
            let (xv, _) = S::as_mut_simd_f64s(&mut x);
            for v in 0..nv {
                xv[v] = simd.add_f64s(even[v], odd[v]);
            }
            record(&x[..m], problem.wk(k));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wbv_mdof::{Base, Body, Dof, Element, Model};

    /// A chain of `n` bodies between two moving bases (state size `2n`).
    fn two_base_chain(n: usize) -> System {
        let mut m = Model::new("chain");
        m.bases.push(Base::new("front"));
        m.bases.push(Base::new("rear"));
        for i in 0..n {
            m.bodies
                .push(Body::new(&format!("b{i}"), 5.0 + i as f64, &[Dof::Z]));
            let to = if i == 0 {
                "front".to_string()
            } else {
                format!("b{}", i - 1)
            };
            m.elements.push(Element::new(
                &format!("e{i}"),
                format!("b{i}").as_str(),
                to.as_str(),
                2.0e4 * (1.0 + 0.2 * i as f64),
                150.0,
            ));
        }
        m.elements.push(Element::new(
            "tail",
            format!("b{}", n - 1).as_str(),
            "rear",
            1.5e4,
            90.0,
        ));
        m.assemble().unwrap()
    }

    /// Runs `problem` exactly with the vector recursion on `simd`, recording
    /// every state.
    fn vector_states<S: pulp::Simd>(simd: S, problem: &Problem) -> Vec<f64> {
        let (phi, g0, g1) = problem.discretize();
        let mut states = Vec::new();
        let mut record = |x: &[f64], _: &[f64]| states.extend_from_slice(x);
        let run = ExactRun {
            problem,
            phi: &phi,
            g0: &g0,
            g1: &g1,
            record: &mut record,
        };
        pulp::WithSimd::with_simd(run, simd);
        states
    }

    /// The vector recursion on every instruction set this processor has
    /// equals the one-entry-at-a-time recursion, for state sizes that fill
    /// vectors partly (6, 10) and for two drive columns.
    #[test]
    fn vector_recursion_equals_scalar_recursion() {
        for n in [3, 5] {
            let sys = two_base_chain(n);
            let len = 3000;
            let series = |phase: f64| {
                let d: Vec<f64> = (0..len)
                    .map(|k| 0.01 * (0.013 * k as f64 + phase).sin())
                    .collect();
                let v: Vec<f64> = (0..len)
                    .map(|k| 0.01 * 0.013e3 * (0.013 * k as f64 + phase).cos())
                    .collect();
                (d, v)
            };
            let ((d0, v0), (d1, v1)) = (series(0.0), series(1.3));
            let motion = BaseMotion::Displacement(vec![
                BaseSeries::new("front", d0, v0),
                BaseSeries::new("rear", d1, v1),
            ]);
            let problem = Problem::new(&sys, &motion, 1e-3, &[n - 1]).unwrap();
            let (phi, g0, g1) = problem.discretize();
            let mut want = Vec::new();
            problem.run_exact_scalar(&phi, &g0, &g1, &mut |x: &[f64], _: &[f64]| {
                want.extend_from_slice(x)
            });
            let scale = want.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
            assert!(scale > 1e-4, "a response to compare: {scale}");
            let mut paths = vec![("scalar", vector_states(pulp::Scalar::new(), &problem))];
            #[cfg(target_arch = "x86_64")]
            {
                if let Some(v3) = pulp::x86::V3::try_new() {
                    paths.push(("avx2", vector_states(v3, &problem)));
                }
                if let Some(v4) = pulp::x86::V4::try_new() {
                    paths.push(("avx-512", vector_states(v4, &problem)));
                }
            }
            for (path, got) in paths {
                assert_eq!(got.len(), want.len(), "{path}");
                let err = got
                    .iter()
                    .zip(&want)
                    .fold(0.0, |m: f64, (a, b)| m.max((a - b).abs()));
                // Rounding only (fused multiply-adds, another summation order).
                assert!(
                    err <= 1e-12 * scale,
                    "n = {n}, {path}: {err:e} of {scale:e}"
                );
            }
        }
    }
}
