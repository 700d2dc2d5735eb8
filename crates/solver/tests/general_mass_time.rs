//! Time response of systems with a coupled (non-diagonal) mass matrix and an
//! inertial input `Mb u''`, against an independent reference: the absolute
//! equations `M q'' + C q' + K q = Kb u + Cb u' + Mb u''` with the base motion
//! carried in the state, stepped by one matrix exponential of that augmented
//! first-order system per sample (exact for the motions used).

mod common;

use common::*;
use nalgebra::{DMatrix, DVector};
use wbv_mdof::{
    Axis, Base, Body, Coefficients, Dof, Element, Joint, JointFrame, Model, SliderAxis, System,
};
use wbv_solver::{BaseMotion, BaseSeries, Integrator, simulate_with};

/// `sys` with neighbouring DoFs coupled through the mass matrix and an
/// inertial input on every DoF (a fifth of its mass, alternating in sign).
fn coupled_with_input_mass(sys: System) -> System {
    let mut p = sys.into_parts();
    let n = p.mass.nrows();
    for i in 0..n - 1 {
        let m = 0.1 * p.mass[(i, i)].min(p.mass[(i + 1, i + 1)]);
        p.mass[(i, i + 1)] = m;
        p.mass[(i + 1, i)] = m;
    }
    for c in 0..p.input_mass.ncols() {
        for i in 0..n {
            let sign = if (i + c) % 2 == 0 { 1.0 } else { -1.0 };
            p.input_mass[(i, c)] = 0.2 * sign * p.mass[(i, i)];
        }
    }
    System::new(p).unwrap()
}

/// A deck on a spring over the floor carrying a passenger on a slider
/// inclined 30° (the mass matrix couples deck and passenger), and a second
/// passenger on a 45° slider straight on the floor (tied to the floor across
/// its line: an inertial input).
fn sliders_on_a_deck() -> System {
    let mut m = Model::new("sliders on a deck");
    m.bodies.push(Body::new("deck", 400.0, &[Dof::Z]));
    m.bodies.push(Body::new("p1", 70.0, &[Dof::X, Dof::Z]));
    m.bodies.push(Body::new("p2", 60.0, &[Dof::X, Dof::Z]));
    m.bases.push(Base::new("floor"));
    m.elements.push(Element::spring_damper(
        "spring",
        "deck",
        "floor",
        Coefficients { k: 2.0e5, c: 3.0e3 },
    ));
    m.elements.push(
        Element::spring_damper("seat1", "deck", "p1", Coefficients { k: 6.0e4, c: 4.0e2 })
            .tilted(30.0),
    );
    m.elements.push(
        Element::spring_damper("seat2", "floor", "p2", Coefficients { k: 5.0e4, c: 5.0e2 })
            .tilted(45.0),
    );
    let line = |a: f64| SliderAxis {
        axis: Axis::Z,
        angle_deg: a,
        frame: JointFrame::Model,
    };
    m.joints
        .push(Joint::slider("line1", "deck", "p1", line(30.0)));
    m.joints
        .push(Joint::slider("line2", "floor", "p2", line(45.0)));
    m.assemble().unwrap()
}

fn systems() -> Vec<(&'static str, System)> {
    vec![
        ("sliders on a deck", sliders_on_a_deck()),
        (
            "chain(4)",
            coupled_with_input_mass(chain(4).assemble().unwrap()),
        ),
        (
            "wei_2000",
            coupled_with_input_mass(wei_2000().assemble().unwrap()),
        ),
        (
            "half car",
            coupled_with_input_mass(half_car().assemble().unwrap()),
        ),
    ]
}

/// `M⁻¹ X` by a dense LU (independent of the solver's Cholesky route).
fn m_inv(sys: &System, x: &DMatrix<f64>) -> DMatrix<f64> {
    sys.mass().clone().lu().solve(x).unwrap()
}

/// The augmented state matrix over `z = [q, q', w]`, with the base motion
/// `w` obeying `w' = W w` and `u = U w`, `u' = V w`, `u'' = A w`.
fn augmented(sys: &System, w_dyn: &DMatrix<f64>, [u, v, a]: [&DMatrix<f64>; 3]) -> DMatrix<f64> {
    let n = sys.n_dofs();
    let nw = w_dyn.nrows();
    let mut f = DMatrix::zeros(2 * n + nw, 2 * n + nw);
    let mk = m_inv(sys, sys.stiffness());
    let mc = m_inv(sys, sys.damping());
    let drive = m_inv(
        sys,
        &(sys.input_stiffness() * u + sys.input_damping() * v + sys.input_mass() * a),
    );
    for i in 0..n {
        f[(i, n + i)] = 1.0;
    }
    f.view_mut((n, 0), (n, n)).copy_from(&(-mk));
    f.view_mut((n, n), (n, n)).copy_from(&(-mc));
    f.view_mut((n, 2 * n), (n, nw)).copy_from(&drive);
    f.view_mut((2 * n, 2 * n), (nw, nw)).copy_from(w_dyn);
    f
}

/// Reference histories (displacement, velocity, acceleration of every DoF)
/// from `z0`, stepping `exp(F h)`; `jerk` sets, before each step `k`, the
/// state entries that are constant over the step (or does nothing).
fn reference(
    sys: &System,
    f: &DMatrix<f64>,
    z0: DVector<f64>,
    h: f64,
    len: usize,
    mut jerk: impl FnMut(usize, &mut DVector<f64>),
) -> [Vec<Vec<f64>>; 3] {
    let n = sys.n_dofs();
    let phi = (f * h).exp();
    let mut z = z0;
    let mut out: [Vec<Vec<f64>>; 3] = std::array::from_fn(|_| vec![Vec::new(); n]);
    for k in 0..len {
        jerk(k, &mut z);
        let dz = f * &z;
        for i in 0..n {
            out[0][i].push(z[i]);
            out[1][i].push(z[n + i]);
            out[2][i].push(dz[n + i]);
        }
        z = &phi * z;
    }
    out
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |a, x| a.max(x.abs()))
}

/// The largest difference of two histories relative to the peak of `want`.
fn error(got: &[f64], want: &[f64]) -> f64 {
    let d = got
        .iter()
        .zip(want)
        .fold(0.0_f64, |a, (g, w)| a.max((g - w).abs()));
    d / peak(want).max(1e-300)
}

/// Compares every DoF's histories; `tol` per integrator.
fn compare(
    name: &str,
    sys: &System,
    motion: &BaseMotion,
    h: f64,
    want: &[Vec<Vec<f64>>; 3],
    tols: &[(Integrator, f64)],
) {
    let labels: Vec<&str> = sys.dof_labels().iter().map(String::as_str).collect();
    for &(integrator, tol) in tols {
        let got = simulate_with(sys, motion, h, &labels, integrator).unwrap();
        for (i, label) in labels.iter().enumerate() {
            for (what, g, w) in [
                ("displacement", &got.displacement[i], &want[0][i]),
                ("velocity", &got.velocity[i], &want[1][i]),
                ("acceleration", &got.acceleration[i], &want[2][i]),
            ] {
                let e = error(g, w);
                assert!(
                    e < tol,
                    "{name}, {integrator:?}, {label} {what}: {e:e} of its peak"
                );
            }
        }
    }
}

/// A record of `len` samples of a sum of two sines, zero at the start.
fn record(len: usize, h: f64) -> Vec<f64> {
    (0..len)
        .map(|k| {
            let t = k as f64 * h;
            3.0 * (2.0 * std::f64::consts::PI * 2.3 * t).sin()
                + 1.5 * (2.0 * std::f64::consts::PI * 11.0 * t).sin()
        })
        .collect()
}

#[test]
fn base_acceleration_with_a_coupled_mass_matches_the_augmented_exponential() {
    // The solver holds the acceleration first-order (linear between
    // samples); so does the reference: w = [u, u', a, ȧ] with ȧ constant over
    // each step.
    let h = 1.0 / 1000.0;
    let len = 1500;
    let acc = record(len, h);
    for (name, sys) in systems() {
        if name == "half car" {
            continue; // two road inputs: not one base carrying the system
        }
        assert!(!sys.mass_is_diagonal(), "{name}");
        assert!(sys.input_mass().amax() > 0.0, "{name}");
        let b = sys
            .base_index("floor.z")
            .or(sys.base_index("seat"))
            .unwrap();
        let nb = sys.n_bases();
        let col = |e: usize| DMatrix::from_fn(nb, 4, |r, c| f64::from(r == b && c == e));
        let mut w_dyn = DMatrix::zeros(4, 4);
        w_dyn[(0, 1)] = 1.0;
        w_dyn[(1, 2)] = 1.0;
        w_dyn[(2, 3)] = 1.0;
        let f = augmented(&sys, &w_dyn, [&col(0), &col(1), &col(2)]);
        let n = sys.n_dofs();
        let want = reference(&sys, &f, DVector::zeros(2 * n + 4), h, len, |k, z| {
            z[2 * n + 2] = acc[k];
            z[2 * n + 3] = if k + 1 < len {
                (acc[k + 1] - acc[k]) / h
            } else {
                0.0
            };
        });
        let motion = BaseMotion::Acceleration {
            base: &sys.base_labels()[b],
            samples: &acc,
        };
        compare(
            name,
            &sys,
            &motion,
            h,
            &want,
            &[
                (Integrator::Exact, 1e-9),
                (Integrator::Rk4, 1e-4),
                (Integrator::Newmark, 5e-2),
            ],
        );
    }
}

#[test]
fn base_ramps_with_a_coupled_mass_match_the_augmented_exponential() {
    // Each base moves at a constant velocity from 0, which the first-order
    // hold on [u, u'] carries exactly; the system starts at rest.
    let h = 1.0 / 1000.0;
    let len = 1200;
    for (name, sys) in systems() {
        let nb = sys.n_bases();
        let n = sys.n_dofs();
        let speeds: Vec<f64> = (0..nb).map(|c| 0.02 * (1.0 + c as f64)).collect();
        // w = [u (nb), u' (nb)], u'' = 0.
        let mut w_dyn = DMatrix::zeros(2 * nb, 2 * nb);
        for c in 0..nb {
            w_dyn[(c, nb + c)] = 1.0;
        }
        let u = DMatrix::from_fn(nb, 2 * nb, |r, c| f64::from(c == r));
        let v = DMatrix::from_fn(nb, 2 * nb, |r, c| f64::from(c == nb + r));
        let a = DMatrix::zeros(nb, 2 * nb);
        let f = augmented(&sys, &w_dyn, [&u, &v, &a]);
        let mut z0 = DVector::zeros(2 * n + 2 * nb);
        for c in 0..nb {
            z0[2 * n + nb + c] = speeds[c];
        }
        let want = reference(&sys, &f, z0, h, len, |_, _| {});
        let series = (0..nb)
            .map(|c| {
                let t = |k: usize| k as f64 * h;
                BaseSeries::new(
                    &sys.base_labels()[c],
                    (0..len).map(|k| speeds[c] * t(k)).collect(),
                    vec![speeds[c]; len],
                )
            })
            .collect();
        compare(
            name,
            &sys,
            &BaseMotion::Displacement(series),
            h,
            &want,
            &[(Integrator::Exact, 1e-9), (Integrator::Rk4, 1e-4)],
        );
    }
}

#[test]
fn harmonic_base_displacement_includes_the_inertial_input() {
    // u = A_c sin ωt on base c (A_c = 1, 1.5, …: different, so that a slider
    // on the floor feels their difference), w = [u, u'] with u'' = −ω² u: the reference
    // carries Mb u'' exactly. The solver holds u and u' first-order and takes
    // u'' from the velocity series (both second order): errors of order
    // (ω h)² ≈ 1.4e-5 of the peak, halving h quarters them; the same run
    // without Mb is off by far more.
    let omega = 2.0 * std::f64::consts::PI * 6.0;
    let h = 1.0 / 10_000.0;
    let len = 8000;
    for (name, sys) in systems() {
        let nb = sys.n_bases();
        let n = sys.n_dofs();
        let mut w_dyn = DMatrix::zeros(2 * nb, 2 * nb);
        for c in 0..nb {
            w_dyn[(c, nb + c)] = 1.0;
            w_dyn[(nb + c, c)] = -omega * omega;
        }
        let u = DMatrix::from_fn(nb, 2 * nb, |r, c| f64::from(c == r));
        let v = DMatrix::from_fn(nb, 2 * nb, |r, c| f64::from(c == nb + r));
        let a = &u * (-omega * omega);
        let f = augmented(&sys, &w_dyn, [&u, &v, &a]);
        let mut z0 = DVector::zeros(2 * n + 2 * nb);
        let amp = |c: usize| 1.0 + 0.5 * c as f64;
        for c in 0..nb {
            z0[2 * n + nb + c] = amp(c) * omega;
        }
        let want = reference(&sys, &f, z0, h, len, |_, _| {});
        let series: Vec<BaseSeries> = (0..nb)
            .map(|c| {
                let t = |k: usize| k as f64 * h;
                BaseSeries::new(
                    &sys.base_labels()[c],
                    (0..len).map(|k| amp(c) * (omega * t(k)).sin()).collect(),
                    (0..len)
                        .map(|k| amp(c) * omega * (omega * t(k)).cos())
                        .collect(),
                )
            })
            .collect();
        let motion = BaseMotion::Displacement(series);
        compare(name, &sys, &motion, h, &want, &[(Integrator::Exact, 1e-5)]);
        // Without the inertial input the response is visibly different.
        let mut parts = sys.clone().into_parts();
        parts.input_mass.fill(0.0);
        let plain = System::new(parts).unwrap();
        let labels: Vec<&str> = sys.dof_labels().iter().map(String::as_str).collect();
        let got = simulate_with(&plain, &motion, h, &labels, Integrator::Exact).unwrap();
        let worst = (0..n)
            .map(|i| error(&got.acceleration[i], &want[2][i]))
            .fold(0.0, f64::max);
        assert!(worst > 1e-2, "{name}: Mb changes the response by {worst:e}");
    }
}
