//! A symmetric positive-definite mass matrix with off-diagonal terms, built
//! with `System::new`: modes and every frequency-response route agree with a
//! dense complex LU of `(K − ω² M + iω C) X = Kb + iω Cb − ω² Mb` (nalgebra),
//! with and without an inertial input `Mb`.

mod common;

use common::*;
use nalgebra::{DMatrix, DVector};
use wbv_mdof::System;
use wbv_solver::{Complex, FrequencyResponse, modes};

type C64 = Complex<f64>;

/// `sys` with each neighbouring pair of DoFs coupled through the mass matrix
/// (a tenth of the lighter mass, as a consistent mass matrix has).
fn coupled(sys: System) -> System {
    let mut p = sys.into_parts();
    let n = p.mass.nrows();
    for i in 0..n - 1 {
        let m = 0.1 * p.mass[(i, i)].min(p.mass[(i + 1, i + 1)]);
        p.mass[(i, i + 1)] = m;
        p.mass[(i + 1, i)] = m;
    }
    System::new(p).unwrap()
}

fn systems() -> Vec<(&'static str, System)> {
    vec![
        ("wei_2000", coupled(wei_2000().assemble().unwrap())),
        ("chain(4)", coupled(chain(4).assemble().unwrap())),
        ("chain(24)", coupled(chain(24).assemble().unwrap())),
    ]
}

/// Dense solve at `f` Hz of `(K − ω² M + iω C) X = Kb + iω Cb − ω² Mb`: the
/// DoF displacements per unit base motion and the apparent mass `F / (−ω² U)`
/// with `F = Kbb + iω Cbb − ω² Mbb − (Kb + iω Cb − ω² Mb)ᵀ X`.
fn dense(sys: &System, f: f64) -> (DVector<C64>, C64) {
    let w = 2.0 * std::f64::consts::PI * f;
    let n = sys.n_dofs();
    let c = |re: f64, im: f64| C64::new(re, im);
    let a = DMatrix::from_fn(n, n, |i, j| {
        c(
            sys.stiffness()[(i, j)] - w * w * sys.mass()[(i, j)],
            w * sys.damping()[(i, j)],
        )
    });
    let rhs = DVector::from_fn(n, |i, _| {
        c(
            sys.input_stiffness()[(i, 0)] - w * w * sys.input_mass()[(i, 0)],
            w * sys.input_damping()[(i, 0)],
        )
    });
    let x = a.lu().solve(&rhs).unwrap();
    let own = c(
        sys.base_stiffness()[(0, 0)] - w * w * sys.base_mass()[(0, 0)],
        w * sys.base_damping()[(0, 0)],
    );
    let force = own - rhs.dot(&x);
    (x, force / c(-w * w, 0.0))
}

fn rel(a: C64, b: C64) -> f64 {
    (a - b).norm() / b.norm().max(1e-300)
}

#[test]
fn coupled_mass_frf_on_every_route_equals_the_dense_solve() {
    let freqs: Vec<f64> = (0..120).map(|i| 0.2 * 1.06f64.powi(i)).collect();
    for (name, sys) in systems() {
        assert!(!sys.mass_is_diagonal());
        let want: Vec<_> = freqs.iter().map(|&f| dense(&sys, f)).collect();
        let routes = [
            ("new", FrequencyResponse::new(&sys).unwrap()),
            ("direct", FrequencyResponse::direct(&sys).unwrap()),
        ];
        for (route, frf) in &routes {
            for (k, out) in sys.dof_labels().iter().enumerate() {
                let t = frf.transmissibility("seat", out, &freqs).unwrap();
                for (l, (x, _)) in want.iter().enumerate() {
                    let e = rel(t[l], x[k]);
                    assert!(e < 1e-9, "{name} {route} {out} at {} Hz: {e:e}", freqs[l]);
                }
            }
            let am = frf.apparent_mass("seat", &freqs).unwrap();
            for (l, (_, m)) in want.iter().enumerate() {
                let e = rel(am[l], *m);
                assert!(
                    e < 1e-9,
                    "{name} {route} apparent mass at {} Hz: {e:e}",
                    freqs[l]
                );
            }
        }
    }
}

#[test]
fn coupled_mass_modes_solve_the_generalized_problems() {
    for (name, sys) in systems() {
        let modes = modes(&sys).unwrap();
        let (m, k, c) = (sys.mass(), sys.stiffness(), sys.damping());
        let phi = &modes.shapes;
        // Φᵀ M Φ = I and Φᵀ K Φ = diag(ω²).
        let orth = phi.transpose() * m * phi;
        assert!(
            (orth - DMatrix::identity(sys.n_dofs(), sys.n_dofs())).amax() < 1e-9,
            "{name}"
        );
        let kk = phi.transpose() * k * phi;
        for (r, f) in modes.natural_frequencies_hz.iter().enumerate() {
            let w2 = (2.0 * std::f64::consts::PI * f).powi(2);
            assert!((kk[(r, r)] - w2).abs() < 1e-9 * w2, "{name} mode {r}");
            let res = k * phi.column(r) - m * phi.column(r) * w2;
            assert!(
                res.norm() < 1e-9 * k.norm() * phi.column(r).norm(),
                "{name} mode {r}"
            );
        }
        // Each damped mode: (λ² M + λ C + K) φ = 0.
        let cm = |x: &DMatrix<f64>| x.map(|v| C64::new(v, 0.0));
        for d in &modes.damped {
            let l = d.eigenvalue;
            let q = cm(m) * (l * l) + cm(c) * l + cm(k);
            let res = (q * &d.shape).norm();
            let scale = (m.norm() * l.norm_sqr() + c.norm() * l.norm() + k.norm()) * d.shape.norm();
            assert!(
                res < 1e-9 * scale,
                "{name} damped λ = {l}: {:e}",
                res / scale
            );
        }
    }
}

/// `sys` with an inertial input at the seat: `Mb` a twentieth of each
/// seat-connected DoF's mass (as a body rigidly tied to the seat through a
/// coupled mass matrix gives).
fn inertial(sys: System) -> System {
    let mut p = sys.into_parts();
    for i in 0..p.mass.nrows() {
        if p.input_stiffness[(i, 0)] != 0.0 {
            p.input_mass[(i, 0)] = 0.05 * p.mass[(i, i)];
        }
    }
    System::new(p).unwrap()
}

/// With `Mb ≠ 0` every route equals the dense solve of
/// `(K − ω² M + iω C) X = Kb + iω Cb − ω² Mb` to 1e-9 (transmissibility of
/// every DoF and apparent mass), for diagonal and coupled mass matrices, and
/// the 0 Hz apparent mass `rᵀ M r − 2 rᵀ Mb` is the dense solve's limit.
#[test]
fn inertial_input_on_every_route_equals_the_dense_solve() {
    let freqs: Vec<f64> = (0..120).map(|i| 0.2 * 1.06f64.powi(i)).collect();
    let mut all = systems();
    all.push(("wei_2000 diagonal", wei_2000().assemble().unwrap()));
    all.push(("chain(24) diagonal", chain(24).assemble().unwrap()));
    for (name, sys) in all {
        let sys = inertial(sys);
        assert!(sys.input_mass().iter().any(|&x| x != 0.0), "{name}");
        let want: Vec<_> = freqs.iter().map(|&f| dense(&sys, f)).collect();
        for frf in [
            FrequencyResponse::new(&sys).unwrap(),
            FrequencyResponse::direct(&sys).unwrap(),
        ] {
            for (k, out) in sys.dof_labels().iter().enumerate() {
                let t = frf.transmissibility("seat", out, &freqs).unwrap();
                for (l, (x, _)) in want.iter().enumerate() {
                    let e = rel(t[l], x[k]);
                    assert!(e < 1e-9, "{name} {out} at {} Hz: {e:e}", freqs[l]);
                }
            }
            let am = frf.apparent_mass("seat", &freqs).unwrap();
            for (l, (_, m)) in want.iter().enumerate() {
                let e = rel(am[l], *m);
                assert!(e < 1e-9, "{name} apparent mass at {} Hz: {e:e}", freqs[l]);
            }
            let zero = frf.apparent_mass("seat", &[0.0]).unwrap()[0];
            let (_, limit) = dense(&sys, 1e-4);
            // The limit is approached as O(ω c / k): 2.5e-6 relative at 1e-4 Hz.
            assert!(rel(zero, limit) < 1e-5, "{name} 0 Hz: {zero} vs {limit}");
        }
    }
}

/// One mass with an inertial input, `m x'' + c x' + k x = k u + c u' + mb u''`:
/// `X/U = (k + iωc − ω² mb) / (k − ω² m + iωc)` (closed form), to 1e-12.
#[test]
fn inertial_input_of_one_mass_matches_closed_form() {
    let (m, k, c, mb) = (80.0, 8.0e4, 1.2e3, 12.0);
    let mut p = sdof(m, k, c).assemble().unwrap().into_parts();
    p.input_mass[(0, 0)] = mb;
    let sys = System::new(p).unwrap();
    let freqs: Vec<f64> = (0..200).map(|i| 0.1 * 1.04f64.powi(i)).collect();
    let t = FrequencyResponse::new(&sys)
        .unwrap()
        .transmissibility("seat", "mass.z", &freqs)
        .unwrap();
    for (f, t) in freqs.iter().zip(&t) {
        let w = 2.0 * std::f64::consts::PI * f;
        let want = C64::new(k - w * w * mb, w * c) / C64::new(k - w * w * m, w * c);
        assert!(rel(*t, want) < 1e-12, "{f} Hz: {t} vs {want}");
    }
}
