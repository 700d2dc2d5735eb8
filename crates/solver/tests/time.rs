//! Time response against the frequency response and between integrators.

mod common;

use std::f64::consts::PI;

use common::*;
use wbv_solver::{
    BaseMotion, BaseSeries, Error, FrequencyResponse, Integrator, modes, sample_step, simulate,
    simulate_with,
};

/// Amplitude and phase (rad) of the `sin(ωt + φ)` component of `y` sampled at
/// `t`, by least squares on sin and cos over the given samples.
fn sine_fit(t: &[f64], y: &[f64], omega: f64) -> (f64, f64) {
    let (mut ss, mut cc, mut sc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (&t, &y) in t.iter().zip(y) {
        let (s, c) = (omega * t).sin_cos();
        ss += s * s;
        cc += c * c;
        sc += s * c;
        ys += y * s;
        yc += y * c;
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    (a.hypot(b), b.atan2(a))
}

/// Time for the slowest mode to decay by e^-30.
fn settle_time(sys: &wbv_mdof::System) -> f64 {
    let slowest = modes(sys)
        .unwrap()
        .damped
        .iter()
        .map(|d| -d.eigenvalue.re)
        .fold(f64::INFINITY, f64::min);
    30.0 / slowest
}

#[test]
fn sine_base_acceleration_settles_to_frf() {
    let sys = wei_2000().assemble().unwrap();
    let frf = FrequencyResponse::new(&sys).unwrap();
    let (f, fs) = (4.0, 2000.0);
    let omega = 2.0 * PI * f;
    let dt = 1.0 / fs;
    let t_end = settle_time(&sys) + 2.0;
    let len = (t_end * fs) as usize;
    let samples: Vec<f64> = (0..len).map(|k| (omega * k as f64 * dt).sin()).collect();
    let motion = BaseMotion::Acceleration {
        base: "seat",
        samples: &samples,
    };
    let outs = ["upper_body.z", "m2.z", "pelvis.z"];
    let h = simulate(&sys, &motion, dt, &outs).unwrap();
    // The exact discretization holds the input first-order: the sampled sine's
    // linear interpolant has fundamental amplitude sinc²(ωh/2) (the triangle
    // kernel's transfer function, zero phase); aliases are below 1e-9 here.
    let foh = ((omega * dt / 2.0).sin() / (omega * dt / 2.0)).powi(2);
    let tail = len - (2.0 * fs) as usize; // last 2 s = 8 periods
    for (i, out) in outs.iter().enumerate() {
        let t = frf.transmissibility("seat", out, &[f]).unwrap()[0] * foh;
        let (amp, phase) = sine_fit(&h.time_s[tail..], &h.acceleration[i][tail..], omega);
        assert!(
            (amp - t.norm()).abs() < 1e-6 * t.norm(),
            "{out}: {amp} vs {}",
            t.norm()
        );
        let dphi = (phase - t.arg() + PI).rem_euclid(2.0 * PI) - PI;
        assert!(dphi.abs() < 1e-6, "{out}: phase {phase} vs {}", t.arg());
    }
    // The seat force per unit seat acceleration is the apparent mass.
    let am = frf.apparent_mass("seat", &[f]).unwrap()[0] * foh;
    let (amp, phase) = sine_fit(
        &h.time_s[tail..],
        h.base_force_of("seat").unwrap()[tail..].as_ref(),
        omega,
    );
    assert!(
        (amp - am.norm()).abs() < 1e-6 * am.norm(),
        "{amp} vs {}",
        am.norm()
    );
    assert!(((phase - am.arg() + PI).rem_euclid(2.0 * PI) - PI).abs() < 1e-6);
}

#[test]
fn sine_road_displacement_on_two_wheels_settles_to_frf() {
    // Front wheel sine displacement with velocity, rear wheel held.
    let sys = half_car().assemble().unwrap();
    let frf = FrequencyResponse::new(&sys).unwrap();
    let (f, fs) = (1.5, 2000.0);
    let omega = 2.0 * PI * f;
    let dt = 1.0 / fs;
    let len = ((settle_time(&sys) + 4.0) * fs) as usize;
    let u: Vec<f64> = (0..len)
        .map(|k| 0.01 * (omega * k as f64 * dt).sin())
        .collect();
    let v: Vec<f64> = (0..len)
        .map(|k| 0.01 * omega * (omega * k as f64 * dt).cos())
        .collect();
    let motion = BaseMotion::Displacement(vec![BaseSeries::new("front_road", u, v)]);
    let h = simulate(&sys, &motion, dt, &["passenger.z", "car.pitch"]).unwrap();
    let foh = ((omega * dt / 2.0).sin() / (omega * dt / 2.0)).powi(2);
    let tail = len - (4.0 * fs) as usize;
    for (i, out) in ["passenger.z", "car.pitch"].iter().enumerate() {
        let t = frf.transmissibility("front_road", out, &[f]).unwrap()[0] * foh;
        let (amp, phase) = sine_fit(&h.time_s[tail..], &h.displacement[i][tail..], omega);
        let want = 0.01 * t.norm();
        assert!((amp - want).abs() < 1e-6 * want, "{out}: {amp} vs {want}");
        assert!(((phase - t.arg() + PI).rem_euclid(2.0 * PI) - PI).abs() < 1e-6);
        let (amp, _) = sine_fit(&h.time_s[tail..], &h.acceleration[i][tail..], omega);
        let want = 0.01 * omega * omega * t.norm();
        assert!(
            (amp - want).abs() < 1e-6 * want,
            "{out} acc: {amp} vs {want}"
        );
    }
}

/// Error at the end of a smooth transient, against the exact discretization at
/// the same step.
fn end_error(integrator: Integrator, fs: f64) -> f64 {
    let sys = wei_2000().assemble().unwrap();
    let dt = 1.0 / fs;
    let len = (1.0 * fs) as usize + 1;
    let samples: Vec<f64> = (0..len)
        .map(|k| {
            let t = k as f64 * dt;
            (2.0 * PI * 3.0 * t).sin() * (-2.0 * t).exp()
        })
        .collect();
    let motion = BaseMotion::Acceleration {
        base: "seat",
        samples: &samples,
    };
    let exact = simulate(&sys, &motion, dt, &["upper_body.z"]).unwrap();
    let other = simulate_with(&sys, &motion, dt, &["upper_body.z"], integrator).unwrap();
    let e = exact.displacement[0].last().unwrap();
    let o = other.displacement[0].last().unwrap();
    (e - o).abs()
}

#[test]
fn newmark_converges_at_second_order() {
    let errs: Vec<f64> = [400.0, 800.0, 1600.0]
        .iter()
        .map(|&fs| end_error(Integrator::Newmark, fs))
        .collect();
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((order - 2.0).abs() < 0.15, "order {order} from {errs:?}");
    }
}

#[test]
fn rk4_converges_at_fourth_order() {
    let errs: Vec<f64> = [200.0, 400.0, 800.0]
        .iter()
        .map(|&fs| end_error(Integrator::Rk4, fs))
        .collect();
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((order - 4.0).abs() < 0.3, "order {order} from {errs:?}");
    }
}

#[test]
fn static_offset_is_held_without_motion() {
    // A constant base displacement from t = 0 starts in equilibrium and stays.
    let sys = half_car().assemble().unwrap();
    let n = 500;
    let motion = BaseMotion::Displacement(vec![
        BaseSeries::new("front_road", vec![0.02; n], vec![0.0; n]),
        BaseSeries::from_displacement("rear_road", vec![0.02; n], 1e-3),
    ]);
    let h = simulate(&sys, &motion, 1e-3, &["passenger.z", "car.z"]).unwrap();
    for i in 0..2 {
        assert!(h.displacement[i].iter().all(|v| (v - 0.02).abs() < 1e-12));
        assert!(h.acceleration[i].iter().all(|v| v.abs() < 1e-9));
    }
    assert!(h.base_force.iter().flatten().all(|v| v.abs() < 1e-6));
}

#[test]
fn bad_series_are_reported() {
    let sys = wei_2000().assemble().unwrap();
    let motion = BaseMotion::Acceleration {
        base: "seat",
        samples: &[0.0, f64::NAN],
    };
    let e = simulate(&sys, &motion, 1e-3, &["pelvis.z"]).unwrap_err();
    assert!(matches!(e, Error::NonFiniteSample { index: 1, .. }), "{e}");
    let motion = BaseMotion::Acceleration {
        base: "seat",
        samples: &[0.0; 4],
    };
    assert!(matches!(
        simulate(&sys, &motion, 0.0, &["pelvis.z"]),
        Err(Error::BadTimeStep { .. })
    ));
    let e = simulate(&sys, &motion, 1e-3, &["head.z"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("head.z") && e.contains("pelvis.z"), "{e}");
    let motion = BaseMotion::Acceleration {
        base: "floor",
        samples: &[0.0; 4],
    };
    assert!(matches!(
        simulate(&sys, &motion, 1e-3, &[] as &[&str]),
        Err(Error::UnknownInput { .. })
    ));
    assert!(matches!(
        sample_step(&[0.0, 0.1, 0.2, 0.3, 0.45, 0.5]),
        Err(Error::NonUniformSampling { index: 3, .. })
    ));
    assert!((sample_step(&[0.0, 0.1, 0.2001, 0.3]).unwrap() - 0.1).abs() < 1e-12);
    // Two wheel series of different lengths.
    let hc = half_car().assemble().unwrap();
    let motion = BaseMotion::Displacement(vec![
        BaseSeries::new("front_road", vec![0.0; 5], vec![0.0; 5]),
        BaseSeries::new("rear_road", vec![0.0; 4], vec![0.0; 4]),
    ]);
    assert!(matches!(
        simulate(&hc, &motion, 1e-3, &[] as &[&str]),
        Err(Error::SeriesLength {
            len: 4,
            expected: 5,
            ..
        })
    ));
}

#[test]
fn acceleration_input_on_a_held_damped_base_is_rejected() {
    // Front wheel of the half car with the rear held: r pitches the car, and the
    // rear tyre damper sees no motion, so C r = Cb holds; a model whose damping
    // is not carried rigidly is a mass between two damped bases.
    let mut m = wbv_mdof::Model::new("held");
    m.bodies
        .push(wbv_mdof::Body::new("mass", 10.0, &[wbv_mdof::Dof::Z]));
    m.bases.push(wbv_mdof::Base::new("floor"));
    m.bases.push(wbv_mdof::Base::new("ceiling"));
    m.elements.push(wbv_mdof::Element::spring_damper(
        "lower",
        "mass",
        "floor",
        wbv_mdof::Coefficients { k: 1.0e4, c: 20.0 },
    ));
    m.elements.push(wbv_mdof::Element::spring_damper(
        "upper",
        "mass",
        "ceiling",
        wbv_mdof::Coefficients { k: 3.0e4, c: 10.0 },
    ));
    let sys = m.assemble().unwrap();
    let motion = BaseMotion::Acceleration {
        base: "floor",
        samples: &[0.0; 4],
    };
    assert!(matches!(
        simulate(&sys, &motion, 1e-3, &["mass.z"]),
        Err(Error::NotRigidBase { .. })
    ));
}
