//! First-order (state-space) forms of `M q'' + C q' + K q = f` shared by the
//! modal, frequency and time solvers.

use nalgebra::{Cholesky, Complex, DMatrix};
use wbv_mdof::System;

use crate::error::{Error, Result};

/// Complex double, as nalgebra re-exports it.
pub(crate) type C64 = Complex<f64>;

/// The inverse `L⁻¹` of the Cholesky factor of `M = L Lᵀ` (lower triangular):
/// `L⁻¹ M L⁻ᵀ = I`, so `p = Lᵀ q` turns `M q''` into `p''`. For a diagonal `M`
/// it is `diag(1/√m)`, computed as such.
pub(crate) fn mass_factor_inverse(sys: &System) -> DMatrix<f64> {
    let m = sys.mass();
    let n = m.nrows();
    if sys.mass_is_diagonal() {
        return DMatrix::from_fn(
            n,
            n,
            |i, j| if i == j { 1.0 / m[(i, i)].sqrt() } else { 0.0 },
        );
    }
    // `System::new` checked that M is symmetric positive definite.
    let l = Cholesky::new_unchecked(m.clone()).l();
    let mut l_inv = DMatrix::identity(n, n);
    // L is invertible (positive diagonal), so the triangular solve succeeds.
    let _solved = l.solve_lower_triangular_mut(&mut l_inv);
    l_inv
}

/// The balanced state matrix of a system and the scalings that undo it.
///
/// With `p = Lᵀ q` (`M = L Lᵀ`, Cholesky) and the state `z = [s·p; p']`,
/// `z' = A z + [0; L⁻¹ f]` where
/// `A = [[0, s·I], [−K̃/s, −C̃]]`, `K̃ = L⁻¹ K L⁻ᵀ`, `C̃` likewise.
/// The scale `s` (rad/s) is a typical natural frequency, so that the
/// displacement and velocity halves of an eigenvector have similar size.
pub(crate) struct BalancedState {
    /// The `2n × 2n` state matrix.
    pub a: DMatrix<f64>,
    /// `L⁻¹` (see [`mass_factor_inverse`]): `q = L⁻ᵀ p`.
    pub l_inv: DMatrix<f64>,
    /// The scale `s` (rad/s).
    pub scale: f64,
}

impl BalancedState {
    pub(crate) fn new(sys: &System) -> Self {
        let n = sys.n_dofs();
        let l_inv = mass_factor_inverse(sys);
        let kt = congruence(&l_inv, sys.stiffness());
        let ct = congruence(&l_inv, sys.damping());
        let trace = kt.trace();
        let scale = if trace > 0.0 {
            (trace / n as f64).sqrt()
        } else {
            1.0
        };
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = scale;
            for j in 0..n {
                a[(n + i, j)] = -kt[(i, j)] / scale;
                a[(n + i, n + j)] = -ct[(i, j)];
            }
        }
        BalancedState { a, l_inv, scale }
    }
}

/// `L⁻¹ X L⁻ᵀ`, symmetric for a symmetric `X`. For a diagonal `L⁻¹` it is the
/// entry-wise `l_i x_ij l_j`, so diagonal-mass systems round exactly as before.
pub(crate) fn congruence(l_inv: &DMatrix<f64>, x: &DMatrix<f64>) -> DMatrix<f64> {
    let n = x.nrows();
    let diagonal = (0..n).all(|j| (0..n).all(|i| i == j || l_inv[(i, j)] == 0.0));
    if diagonal {
        return DMatrix::from_fn(n, n, |i, j| l_inv[(i, i)] * x[(i, j)] * l_inv[(j, j)]);
    }
    let y = l_inv * x * l_inv.transpose();
    (&y + y.transpose()) * 0.5
}

/// Eigenvalues and right eigenvectors of a real square matrix (faer's general
/// eigen solver), as nalgebra complex values.
pub(crate) fn eigen(a: &DMatrix<f64>) -> Result<(Vec<C64>, DMatrix<C64>)> {
    let m = a.nrows();
    let fa = faer::Mat::<f64>::from_fn(m, m, |i, j| a[(i, j)]);
    let evd = fa.eigen().map_err(|e| Error::Eigen {
        what: format!("state matrix ({m} × {m}): {e:?}"),
    })?;
    let s = evd.S();
    let u = evd.U();
    let values: Vec<C64> = (0..m)
        .map(|i| {
            let v = s.column_vector()[i];
            C64::new(v.re, v.im)
        })
        .collect();
    let vectors = DMatrix::from_fn(m, m, |i, j| {
        let v = u[(i, j)];
        C64::new(v.re, v.im)
    });
    if values
        .iter()
        .any(|v| !v.re.is_finite() || !v.im.is_finite())
    {
        return Err(Error::Eigen {
            what: format!("state matrix ({m} × {m}): non-finite eigenvalue"),
        });
    }
    Ok((values, vectors))
}

/// The static influence matrix `R = K⁻¹ Kb` (n × nb): the DoF displacements per
/// unit static displacement of each base.
pub(crate) fn static_influence(sys: &System) -> Result<DMatrix<f64>> {
    let chol = Cholesky::new(sys.stiffness().clone()).ok_or_else(|| Error::Eigen {
        what: "stiffness matrix is not positive definite".to_string(),
    })?;
    Ok(chol.solve(sys.input_stiffness()))
}

/// How far base `b` is from moving the system as a rigid body in the damping
/// too: the relative residual of `C r − Cb[:, b]` for `r = R[:, b]`.
pub(crate) fn damping_residual(sys: &System, r: &DMatrix<f64>, b: usize) -> f64 {
    let rb = r.column(b);
    let cr = sys.damping() * rb;
    let cb = sys.input_damping().column(b);
    let diff = (&cr - cb).norm();
    let scale = sys.damping().norm() * rb.norm() + cb.norm();
    if scale == 0.0 { 0.0 } else { diff / scale }
}

/// The condensed static stiffness and damping at base `b` against the other
/// (fixed) bases: `Kbb − Kbᵀ r` and `Cbb − Cbᵀ r`, each relative to its scale.
pub(crate) fn base_condensation(sys: &System, r: &DMatrix<f64>, b: usize) -> (f64, f64, f64) {
    let rb = r.column(b);
    let k0 = sys.base_stiffness()[(b, b)] - sys.input_stiffness().column(b).dot(&rb);
    let c0 = sys.base_damping()[(b, b)] - sys.input_damping().column(b).dot(&rb);
    let k_scale = sys.base_stiffness()[(b, b)].abs();
    let c_scale =
        sys.base_damping()[(b, b)].abs() + sys.input_damping().column(b).norm() * rb.norm();
    let k_rel = if k_scale == 0.0 {
        0.0
    } else {
        k0.abs() / k_scale
    };
    let c_rel = if c_scale == 0.0 {
        0.0
    } else {
        c0.abs() / c_scale
    };
    (k0, k_rel, c_rel)
}

/// Relative tolerance for "this base moves the system rigidly": the condensed
/// quantities are differences of O(1) terms rounded at ~1e-16 each, summed over
/// up to a few hundred entries.
pub(crate) const RIGID_TOLERANCE: f64 = 1e-9;
