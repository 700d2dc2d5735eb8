//! Unit tests of the exact and lifted recursions and the recorder.

use super::*;
use wbv_mdof::{Base, Body, Coefficients, Dof, Element, Model};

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
        m.elements.push(Element::spring_damper(
            &format!("e{i}"),
            format!("b{i}").as_str(),
            to.as_str(),
            Coefficients {
                k: 2.0e4 * (1.0 + 0.2 * i as f64),
                c: 150.0,
            },
        ));
    }
    m.elements.push(Element::spring_damper(
        "tail",
        format!("b{}", n - 1).as_str(),
        "rear",
        Coefficients { k: 1.5e4, c: 90.0 },
    ));
    m.assemble().unwrap()
}

/// The 4-DoF seated-occupant model of the fixtures (one base, `seat`).
fn boileau() -> System {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/models/boileau_rakheja_1998.json"
    );
    let json = std::fs::read_to_string(path).unwrap();
    Model::from_json(&json).unwrap().assemble().unwrap()
}

/// A recorder whose outputs are the state entries themselves.
fn state_recorder(problem: &Problem) -> Recorder {
    let m = problem.x0.len();
    Recorder::new(problem, &DMatrix::identity(m, m), &DMatrix::zeros(m, 0), 0)
}

/// Runs the lifted recursion on `simd` over the window in one go.
fn run_lifted<S: pulp::Simd>(simd: S, problem: &Problem, win: &Window<'_>, rec: &mut Recorder) {
    let mut exact = Exact::new(problem);
    assert!(exact.phi.nrows() <= MAX_LIFTED_STATES);
    rec.base_in_states = problem.inputs == Inputs::Acceleration;
    rec.record(&exact.x, 1, 1, win);
    exact.next = 1;
    let run = LiftedRun {
        exact: &mut exact,
        problem,
        win,
        end: win.end,
        rec,
    };
    pulp::WithSimd::with_simd(run, simd);
}

/// Every state of the lifted recursion on `simd`, one series per entry.
fn lifted_states<S: pulp::Simd>(simd: S, problem: &Problem, win: &Window<'_>) -> Vec<Vec<f64>> {
    let mut rec = state_recorder(problem);
    run_lifted(simd, problem, win, &mut rec);
    rec.finish()
}

/// Every state of the one-step recursion, one series per entry.
fn scalar_states(problem: &Problem, win: &Window<'_>) -> Vec<Vec<f64>> {
    let mut rec = state_recorder(problem);
    let mut exact = Exact::new(problem);
    exact.x.truncate(problem.x0.len());
    rec.record(&exact.x, 1, 1, win);
    exact.next = 1;
    if win.end > 1 {
        exact.run_scalar(problem, win, win.end, &mut rec);
    }
    rec.finish()
}

/// `Σ_j ‖Φ^j‖_∞` over the steps until the powers have decayed: the most
/// a unit error committed at one step can add up to over all later steps.
fn error_gain(phi: &DMatrix<f64>) -> f64 {
    let norm = |a: &DMatrix<f64>| {
        a.row_iter()
            .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let (mut power, mut sum) = (DMatrix::identity(phi.nrows(), phi.ncols()), 0.0);
    for _ in 0..1_000_000 {
        let p = norm(&power);
        sum += p;
        if p < 1e-9 {
            break;
        }
        power = phi * power;
    }
    sum
}

/// Displacement series of two bases (and their velocities), `len` samples.
fn road(len: usize, phase: f64) -> BaseSeries {
    let d: Vec<f64> = (0..len)
        .map(|k| 0.01 * (0.013 * k as f64 + phase).sin())
        .collect();
    let v: Vec<f64> = (0..len)
        .map(|k| 0.01 * 0.013e3 * (0.013 * k as f64 + phase).cos())
        .collect();
    BaseSeries {
        base: String::new(),
        displacement: d,
        velocity: v,
    }
}

fn named(mut s: BaseSeries, base: &str) -> BaseSeries {
    s.base = base.to_string();
    s
}

/// Runs the lifted recursion on every instruction set this processor has
/// with the recorder `make` gives, returning the path names and outputs.
fn lifted_outputs(
    problem: &Problem,
    win: &Window<'_>,
    make: impl Fn() -> Recorder,
) -> Vec<(&'static str, Vec<Vec<f64>>)> {
    let mut out = Vec::new();
    let mut rec = make();
    run_lifted(pulp::Scalar::new(), problem, win, &mut rec);
    out.push(("scalar", rec.finish()));
    #[cfg(target_arch = "x86_64")]
    {
        if let Some(v3) = pulp::x86::V3::try_new() {
            let mut rec = make();
            run_lifted(v3, problem, win, &mut rec);
            out.push(("avx2", rec.finish()));
        }
        if let Some(v4) = pulp::x86::V4::try_new() {
            let mut rec = make();
            run_lifted(v4, problem, win, &mut rec);
            out.push(("avx-512", rec.finish()));
        }
    }
    out
}

/// The base velocity and displacement the lifted run carries for a base
/// given as acceleration equal the running sums of the exact increments
/// of a piecewise-linear acceleration, `v += h (a0 + a1) / 2`,
/// `u += h v + h² (2 a0 + a1) / 6`, written out here.
#[test]
fn lifted_base_motion_equals_running_sums() {
    let sys = boileau();
    let (h, len) = (1e-3, 5003);
    let samples: Vec<f64> = (0..len)
        .map(|k| (0.021 * k as f64).sin() + 0.3 * (0.17 * k as f64).cos() + 0.05)
        .collect();
    let (mut v, mut u) = (vec![0.0; len], vec![0.0; len]);
    // Bounds on the rounding of either way of summing: each partial sum
    // of k terms is off by at most k ε times the sum of the magnitudes.
    let (mut mag_v, mut mag_u) = (0.0, 0.0);
    for k in 1..len {
        let (a0, a1) = (samples[k - 1], samples[k]);
        let (dv, du) = (h * (a0 + a1) / 2.0, h * h * (2.0 * a0 + a1) / 6.0);
        u[k] = u[k - 1] + h * v[k - 1] + du;
        v[k] = v[k - 1] + dv;
        mag_v += dv.abs();
        mag_u += du.abs() + h * v[k - 1].abs();
    }
    let motion = BaseMotion::Acceleration {
        base: "seat",
        samples: &samples,
    };
    let (problem, win) = Problem::new(&sys, &motion, h, &[]).unwrap();
    let m = problem.x0.len();
    let make = || {
        Recorder::new(
            &problem,
            &DMatrix::zeros(3, m),
            &DMatrix::identity(3, 3),
            len,
        )
    };
    let tol = |mag: f64| 2.0 * len as f64 * f64::EPSILON * mag;
    for (path, w) in lifted_outputs(&problem, &win, make) {
        for (name, got, want, mag) in [("v", &w[1], &v, mag_v), ("u", &w[2], &u, mag_u)] {
            assert_eq!(got.len(), len, "{path} {name}");
            let err = got
                .iter()
                .zip(want)
                .fold(0.0, |e: f64, (a, b)| e.max((a - b).abs()));
            assert!(err <= tol(mag), "{path} {name}: {err:e} > {:e}", tol(mag));
        }
        assert_eq!(w[0], samples, "{path} a");
    }
}

/// The lifted recursion on every instruction set this processor has
/// equals the one-step recursion to rounding, on state sizes that fill
/// vectors partly (6, 8 with AVX-512 lanes 8) or exceed one vector (10),
/// two drive columns or one held base, an acceleration drive, and lengths
/// that end inside a lifted step and a block.
#[test]
fn lifted_recursion_equals_scalar_recursion() {
    let len = 3001;
    let seat: Vec<f64> = (0..len)
        .map(|k| (0.021 * k as f64).sin() + 0.3 * (0.17 * k as f64).cos())
        .collect();
    let cases: Vec<(&str, System, BaseMotion)> = vec![
        (
            "chain 3, two bases",
            two_base_chain(3),
            BaseMotion::Displacement(vec![
                named(road(len, 0.0), "front"),
                named(road(len, 1.3), "rear"),
            ]),
        ),
        (
            "chain 5, two bases",
            two_base_chain(5),
            BaseMotion::Displacement(vec![
                named(road(len, 0.0), "front"),
                named(road(len, 1.3), "rear"),
            ]),
        ),
        (
            "chain 4, rear held",
            two_base_chain(4),
            BaseMotion::Displacement(vec![named(road(len, 0.4), "front")]),
        ),
        (
            "boileau, seat acceleration",
            boileau(),
            BaseMotion::Acceleration {
                base: "seat",
                samples: &seat,
            },
        ),
        (
            "boileau, 2 samples",
            boileau(),
            BaseMotion::Acceleration {
                base: "seat",
                samples: &seat[..2],
            },
        ),
        (
            "boileau, 1 sample",
            boileau(),
            BaseMotion::Acceleration {
                base: "seat",
                samples: &seat[..1],
            },
        ),
    ];
    for (name, sys, motion) in &cases {
        let (problem, win) = Problem::new(sys, motion, 1e-3, &[]).unwrap();
        let want = scalar_states(&problem, &win);
        let scale = want.iter().flatten().fold(0.0, |m: f64, v| m.max(v.abs()));
        let (phi, _, _) = problem.discretize();
        let gain = error_gain(&phi);
        let mut paths = vec![(
            "scalar",
            1,
            lifted_states(pulp::Scalar::new(), &problem, &win),
        )];
        #[cfg(target_arch = "x86_64")]
        {
            if let Some(v3) = pulp::x86::V3::try_new() {
                paths.push(("avx2", 4, lifted_states(v3, &problem, &win)));
            }
            if let Some(v4) = pulp::x86::V4::try_new() {
                paths.push(("avx-512", 8, lifted_states(v4, &problem, &win)));
            }
        }
        for (path, lanes, got) in paths {
            assert_eq!(got.len(), want.len(), "{name}, {path}");
            let mut err: f64 = 0.0;
            for (g, w) in got.iter().zip(&want) {
                assert_eq!(g.len(), w.len(), "{name}, {path}");
                for (a, b) in g.iter().zip(w) {
                    err = err.max((a - b).abs());
                }
            }
            // Rounding only. Each step of either recursion (one lifted
            // step here) commits at most `terms · ε` relative to the
            // state scale, `terms` the products summed per entry, and
            // the lifted coefficients themselves differ from the
            // one-step products by as much per lifted lane; an error
            // committed at one step reaches later states through the
            // powers of Φ, so the sum over steps is bounded by
            // `Σ_j ‖Φ^j‖_∞` (which carries the conditioning of the
            // modes). Twice for the two recursions, and a factor 4 for
            // the coarse norm bounds on the products.
            let (m, p) = (phi.nrows(), problem.p());
            let terms = (m + p * (lanes + 1)) as f64;
            let tol = 8.0 * f64::EPSILON * terms * gain * scale.max(f64::MIN_POSITIVE);
            println!("{name}, {path}: err {err:e}, scale {scale:e}, gain {gain:.1}, tol {tol:e}");
            assert!(
                err <= tol,
                "{name}, {path}: {err:e} > {tol:e} (scale {scale:e})"
            );
        }
    }
}
