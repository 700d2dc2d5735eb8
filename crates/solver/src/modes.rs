//! Undamped and damped modes of an assembled system.

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use wbv_mdof::System;

use crate::error::Result;
use crate::state::{BalancedState, C64, congruence, eigen, mass_factor_inverse};

/// Undamped and damped modes of a [`System`] with its bases held.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    /// Undamped natural frequencies (Hz), ascending.
    pub natural_frequencies_hz: Vec<f64>,
    /// Undamped mode shapes, one column per frequency, in the order of
    /// `dof_labels` and M-orthonormal: `Φᵀ M Φ = I`, `Φᵀ K Φ = diag(ω²)`.
    /// Each column's largest entry is positive.
    pub shapes: DMatrix<f64>,
    /// Damped modes from the state matrix (valid for any damping): the
    /// oscillatory ones by ascending damped frequency, each paired with the
    /// undamped mode of the most similar shape ([`DampedMode::undamped`]),
    /// then the overdamped (real-pole) ones by ascending decay rate, each with
    /// its time constant.
    pub damped: Vec<DampedMode>,
    /// DoF labels, the rows of `shapes`.
    pub dof_labels: Vec<String>,
}

/// One damped mode: a complex-conjugate pair of state eigenvalues, or one real
/// (overdamped) eigenvalue.
#[derive(Debug, Clone, PartialEq)]
pub struct DampedMode {
    /// Damped natural frequency `|Im λ| / 2π` (Hz); 0 for an overdamped mode.
    pub frequency_hz: f64,
    /// For an overdamped mode (a real pole `λ`), its time constant `−1/λ`
    /// (s); `None` for an oscillatory one.
    pub time_constant_s: Option<f64>,
    /// The undamped mode (column of [`Modes::shapes`]) this one pairs with,
    /// by the best modal assurance criterion, one-to-one; `None` for an
    /// overdamped mode and for an oscillatory one left without a partner.
    pub undamped: Option<usize>,
    /// The modal assurance criterion of that pairing,
    /// `MAC = |φᵀψ|² / (φᵀφ · ψᴴψ)` (1 for equal shapes; 0 when unpaired).
    pub mac: f64,
    /// Undamped-equivalent natural frequency `|λ| / 2π` (Hz).
    pub natural_frequency_hz: f64,
    /// Modal damping ratio `−Re λ / |λ|` (1 for an overdamped mode).
    pub damping_ratio: f64,
    /// The eigenvalue `λ` with `Im λ ≥ 0` (rad/s).
    pub eigenvalue: C64,
    /// Whether the eigenvalue is real (a non-oscillating, overdamped decay).
    pub overdamped: bool,
    /// Complex displacement shape over the DoFs, scaled so that its largest
    /// entry is 1 (real).
    pub shape: DVector<C64>,
}

/// Relative size of `Im λ` below which an eigenvalue counts as real.
const REAL_TOLERANCE: f64 = 1e-10;

/// Undamped natural frequencies and M-orthonormal shapes of `K φ = ω² M φ`,
/// and the damped modes of the first-order state matrix.
///
/// The undamped problem is solved as the symmetric eigenproblem of
/// `M^{-1/2} K M^{-1/2}` (M is diagonal positive); the damped modes come from
/// the eigenvalues of the `2n × 2n` state matrix, so non-proportional damping
/// is handled exactly.
///
/// # Errors
/// [`crate::Error::Eigen`] when the state eigen solver fails to converge.
pub fn modes(sys: &System) -> Result<Modes> {
    let n = sys.n_dofs();
    let l_inv = mass_factor_inverse(sys);
    let kt = congruence(&l_inv, sys.stiffness());
    let kt = (&kt + kt.transpose()) * 0.5;
    let l_inv_t = l_inv.transpose();
    let eig = SymmetricEigen::new(kt);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let natural_frequencies_hz = order
        .iter()
        .map(|&i| eig.eigenvalues[i].max(0.0).sqrt() / (2.0 * PI))
        .collect();
    let mut shapes = DMatrix::zeros(n, n);
    for (col, &i) in order.iter().enumerate() {
        let mut phi = &l_inv_t * eig.eigenvectors.column(i);
        let big = phi
            .iter()
            .fold(0.0_f64, |acc, &v| if v.abs() > acc.abs() { v } else { acc });
        if big < 0.0 {
            phi = -phi;
        }
        shapes.set_column(col, &phi);
    }

    let state = BalancedState::new(sys);
    let (values, vectors) = eigen(&state.a)?;
    let mut oscillatory = Vec::new();
    let mut overdamped = Vec::new();
    for (k, &lambda) in values.iter().enumerate() {
        let mag = lambda.norm();
        let is_real = lambda.im.abs() <= REAL_TOLERANCE * mag;
        if !is_real && lambda.im < 0.0 {
            continue;
        }
        // Displacement half: q = M^{-1/2} z_top / s.
        let top: DVector<C64> = vectors
            .view((0, k), (n, 1))
            .column(0)
            .map(|x| x / state.scale);
        let mut shape: DVector<C64> = l_inv_t.map(|x| C64::new(x, 0.0)) * top;
        let big = shape.iter().copied().fold(C64::new(0.0, 0.0), |acc, v| {
            if v.norm() > acc.norm() { v } else { acc }
        });
        if big.norm() > 0.0 {
            shape /= big;
        }
        let eigenvalue = if is_real {
            C64::new(lambda.re, 0.0)
        } else {
            lambda
        };
        let mode = DampedMode {
            frequency_hz: if is_real {
                0.0
            } else {
                lambda.im.abs() / (2.0 * PI)
            },
            time_constant_s: is_real.then(|| -1.0 / lambda.re),
            undamped: None,
            mac: 0.0,
            natural_frequency_hz: mag / (2.0 * PI),
            damping_ratio: if mag > 0.0 { -lambda.re / mag } else { 0.0 },
            eigenvalue,
            overdamped: is_real,
            shape,
        };
        if is_real {
            overdamped.push(mode);
        } else {
            oscillatory.push(mode);
        }
    }
    oscillatory.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    overdamped.sort_by(|a, b| b.eigenvalue.re.total_cmp(&a.eigenvalue.re));
    pair_with_undamped(&shapes, &mut oscillatory);
    oscillatory.extend(overdamped);
    Ok(Modes {
        natural_frequencies_hz,
        shapes,
        damped: oscillatory,
        dof_labels: sys.dof_labels().to_vec(),
    })
}

impl Modes {
    /// The damped mode paired with undamped mode `k` (see
    /// [`DampedMode::undamped`]).
    pub fn damped_of(&self, k: usize) -> Option<&DampedMode> {
        self.damped.iter().find(|d| d.undamped == Some(k))
    }
}

/// Pairs each oscillatory damped mode with the undamped mode (column of
/// `shapes`) of the most similar shape: best modal assurance criterion first,
/// one-to-one. Pairing by list position would be wrong where damping
/// reorders the frequencies.
fn pair_with_undamped(shapes: &DMatrix<f64>, damped: &mut [DampedMode]) {
    let mut candidates = Vec::new();
    for (k, phi) in shapes.column_iter().enumerate() {
        let pp = phi.norm_squared();
        for (j, d) in damped.iter().enumerate() {
            let dot = phi
                .iter()
                .zip(d.shape.iter())
                .fold(C64::new(0.0, 0.0), |acc, (a, b)| acc + b * *a);
            let qq: f64 = d.shape.iter().map(|b| b.norm_sqr()).sum();
            let mac = if pp > 0.0 && qq > 0.0 {
                dot.norm_sqr() / (pp * qq)
            } else {
                0.0
            };
            candidates.push((mac, k, j));
        }
    }
    candidates.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut taken = vec![false; shapes.ncols()];
    for (mac, k, j) in candidates {
        if !taken[k] && damped[j].undamped.is_none() {
            damped[j].undamped = Some(k);
            damped[j].mac = mac;
            taken[k] = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wbv_mdof::{Base, Body, Coefficients, Dof, Element, Model};

    fn two_dof(c1: f64, c2: f64) -> System {
        let mut m = Model::new("2dof");
        m.bodies.push(Body::new("a", 10.0, &[Dof::Z]));
        m.bodies.push(Body::new("b", 5.0, &[Dof::Z]));
        m.bases.push(Base::new("seat"));
        m.elements.push(Element::spring_damper(
            "k1",
            "a",
            "seat",
            Coefficients { k: 4.0e4, c: c1 },
        ));
        m.elements.push(Element::spring_damper(
            "k2",
            "b",
            "a",
            Coefficients { k: 1.0e4, c: c2 },
        ));
        m.assemble().unwrap()
    }

    #[test]
    fn sdof_natural_frequency_matches_closed_form() {
        let modes = modes(&crate::test_models::sdof(8.0e4, 2.0e3).assemble().unwrap()).unwrap();
        let wn = (8.0e4_f64 / 80.0).sqrt();
        // Symmetric eigen and state eigen both carry ~1e-15 relative error.
        assert!((modes.natural_frequencies_hz[0] - wn / (2.0 * PI)).abs() < 1e-12 * wn);
        let zeta = 2.0e3 / (2.0 * (8.0e4_f64 * 80.0).sqrt());
        let d = &modes.damped[0];
        assert!((d.damping_ratio - zeta).abs() < 1e-12);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        assert!((d.frequency_hz - wd / (2.0 * PI)).abs() < 1e-12 * wd);
        assert!((d.natural_frequency_hz - wn / (2.0 * PI)).abs() < 1e-12 * wn);
    }

    #[test]
    fn undamped_two_dof_matches_closed_form() {
        let sys = two_dof(0.0, 0.0);
        let modes = modes(&sys).unwrap();
        // det(K − ω² M) = 0: 50 ω⁴ − (10·1e4 + 5·5e4) ω² + 4e4·1e4 = 0.
        let (a, b, c) = (50.0, 10.0 * 1.0e4 + 5.0 * 5.0e4, 4.0e8);
        let disc: f64 = b * b - 4.0 * a * c;
        let w2 = [(b - disc.sqrt()) / (2.0 * a), (b + disc.sqrt()) / (2.0 * a)];
        for (f, w2) in modes.natural_frequencies_hz.iter().zip(w2) {
            assert!((f - w2.sqrt() / (2.0 * PI)).abs() < 1e-12 * f);
        }
        let phi = &modes.shapes;
        let orth = phi.transpose() * sys.mass() * phi;
        assert!((orth - DMatrix::identity(2, 2)).norm() < 1e-12);
    }

    #[test]
    fn proportional_damping_gives_classical_modal_damping() {
        // C = α M + β K: ζ_r = α/(2ω_r) + β ω_r/2, independent of the state eigen.
        let (alpha, beta) = (2.0, 1.0e-3);
        let base = two_dof(0.0, 0.0);
        let mut p = base.clone().into_parts();
        p.damping = base.mass() * alpha + base.stiffness() * beta;
        p.input_damping = base.input_stiffness() * beta;
        let sys = System::new(p).unwrap();
        let modes = modes(&sys).unwrap();
        for (r, d) in modes.damped.iter().enumerate() {
            let w = 2.0 * PI * modes.natural_frequencies_hz[r];
            let zeta = alpha / (2.0 * w) + beta * w / 2.0;
            assert!(
                (d.damping_ratio - zeta).abs() < 1e-12,
                "{r}: {} vs {zeta}",
                d.damping_ratio
            );
            assert!((d.natural_frequency_hz - modes.natural_frequencies_hz[r]).abs() < 1e-10);
        }
    }

    #[test]
    fn non_proportional_damped_modes_solve_the_quadratic_eigenproblem() {
        let sys = two_dof(800.0, 30.0);
        let modes = modes(&sys).unwrap();
        // Independent: nalgebra's Schur eigenvalues of the plain state matrix.
        let a = crate::time::state_matrix(&sys);
        let mut ev: Vec<C64> = a
            .complex_eigenvalues()
            .iter()
            .copied()
            .filter(|l| l.im > 0.0)
            .collect();
        ev.sort_by(|x, y| x.im.total_cmp(&y.im));
        assert_eq!(ev.len(), modes.damped.len());
        for (d, l) in modes.damped.iter().zip(&ev) {
            assert!((d.eigenvalue - l).norm() < 1e-10 * l.norm());
            // (λ² M + λ C + K) φ = 0 for the damped shape.
            let lam = d.eigenvalue;
            let mc = sys.mass().map(|v| C64::new(v, 0.0));
            let cc = sys.damping().map(|v| C64::new(v, 0.0));
            let kc = sys.stiffness().map(|v| C64::new(v, 0.0));
            let res = (mc * lam * lam + cc * lam + kc.clone()) * &d.shape;
            assert!(res.norm() < 1e-9 * kc.norm() * d.shape.norm());
        }
    }

    #[test]
    fn overdamped_sdof_reports_two_real_decays() {
        let mut m = Model::new("sdof");
        m.bodies.push(Body::new("mass", 1.0, &[Dof::Z]));
        m.bases.push(Base::new("seat"));
        m.elements.push(Element::spring_damper(
            "d",
            "mass",
            "seat",
            Coefficients { k: 1.0, c: 5.0 },
        ));
        let modes = modes(&m.assemble().unwrap()).unwrap();
        // λ = (−5 ± √21)/2.
        assert_eq!(modes.damped.len(), 2);
        let expect = [(-5.0 + 21f64.sqrt()) / 2.0, (-5.0 - 21f64.sqrt()) / 2.0];
        for (d, l) in modes.damped.iter().zip(expect) {
            assert!(d.overdamped);
            assert!((d.eigenvalue.re - l).abs() < 1e-12);
            assert!(d.frequency_hz.abs() < 1e-300);
            assert!((d.damping_ratio - 1.0).abs() < 1e-12);
            // Time constant −1/λ, and no undamped partner.
            assert!((d.time_constant_s.unwrap() + 1.0 / l).abs() < 1e-12 / l.abs());
            assert_eq!(d.undamped, None);
        }
    }

    /// Light damping of the upper body only: each damped mode pairs with the
    /// undamped mode of its own shape (MAC near 1), one-to-one, and
    /// `damped_of` finds it.
    #[test]
    fn damped_modes_pair_with_their_undamped_modes() {
        let sys = two_dof(40.0, 5.0);
        let modes = modes(&sys).unwrap();
        for (k, f) in modes.natural_frequencies_hz.iter().enumerate() {
            let d = modes.damped_of(k).unwrap();
            assert_eq!(d.undamped, Some(k));
            assert!(d.mac > 0.999, "mode {k}: MAC {}", d.mac);
            assert!((d.natural_frequency_hz - f).abs() < 1e-3 * f, "mode {k}");
            assert_eq!(d.time_constant_s, None);
        }
    }
}
