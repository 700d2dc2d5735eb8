//! Numerical edge cases: repeated frequencies, zero damping, very stiff
//! elements, extreme frequencies, energy conservation without damping.

use nalgebra::{DMatrix, DVector};
use wbv_mdof::{Base, Body, Coefficients, Dof, Element, Model, System};
use wbv_solver::{BaseMotion, BaseSeries, Complex, Error, FrequencyResponse, modes, simulate};

/// Two identical mass-spring units on one seat: a symmetric model whose two
/// natural frequencies coincide at √(k/m)/2π.
fn twin_sdofs(c: f64) -> System {
    let mut m = Model::new("twins");
    m.bases.push(Base::new("seat"));
    for name in ["left", "right"] {
        m.bodies.push(Body::new(name, 40.0, &[Dof::Z]));
        m.elements.push(Element::spring_damper(
            &format!("{name}_spring"),
            name,
            "seat",
            Coefficients { k: 4.0e4, c },
        ));
    }
    m.assemble().unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

#[test]
fn repeated_natural_frequencies_give_orthonormal_modes() {
    let sys = twin_sdofs(200.0);
    let md = modes(&sys).unwrap();
    let f_exact = (4.0e4f64 / 40.0).sqrt() / (2.0 * std::f64::consts::PI);
    for f in &md.natural_frequencies_hz {
        assert!(rel(*f, f_exact) < 1e-12, "{f} vs {f_exact}");
    }
    // Any basis of the repeated eigenspace must still be M-orthonormal and
    // satisfy K φ = ω² M φ.
    let phi = &md.shapes;
    let gram = phi.transpose() * sys.mass() * phi;
    assert!((gram - DMatrix::identity(2, 2)).amax() < 1e-12);
    let w2 = (2.0 * std::f64::consts::PI * f_exact).powi(2);
    let resid = sys.stiffness() * phi - w2 * sys.mass() * phi;
    assert!(resid.amax() < 1e-9 * sys.stiffness().amax());
    // The modal-sum response still equals the direct solve.
    let frf = FrequencyResponse::new(&sys).unwrap();
    let freqs: Vec<f64> = (1..200).map(|i| 0.05 * i as f64).collect();
    let modal = frf.transmissibility("seat", "left.z", &freqs).unwrap();
    let direct = FrequencyResponse::direct(&sys)
        .unwrap()
        .transmissibility("seat", "left.z", &freqs)
        .unwrap();
    for (a, b) in modal.iter().zip(&direct) {
        assert!((a - b).norm() <= 1e-9 * b.norm(), "{a} vs {b}");
    }
}

#[test]
fn zero_damping_at_resonance_is_an_error_not_nan() {
    let sys = twin_sdofs(0.0);
    let f_n = (4.0e4f64 / 40.0).sqrt() / (2.0 * std::f64::consts::PI);
    let frf = FrequencyResponse::new(&sys).unwrap();
    match frf.transmissibility("seat", "left.z", &[f_n]) {
        Err(Error::UndampedResonance { .. }) => {}
        Ok(v) => assert!(
            v[0].re.is_infinite() || v[0].norm() > 1e8,
            "expected an unbounded response, got {}",
            v[0]
        ),
        Err(e) => panic!("unexpected error {e}"),
    }
    // Just off resonance the undamped closed form 1/(1 − r²) holds.
    let f = 1.01 * f_n;
    let t = frf.transmissibility("seat", "left.z", &[f]).unwrap()[0];
    let expected = 1.0 / (1.0 - 1.01f64.powi(2));
    assert!(rel(t.re, expected) < 1e-9, "{} vs {expected}", t.re);
    assert!(t.im.abs() < 1e-9 * expected.abs());
}

/// Two 40 kg masses joined by a 1e12 N/m link, on the seat through
/// 8e4 N/m and 800 N·s/m: nearly one rigid 80 kg body.
fn stiff_pair() -> System {
    let mut m = Model::new("stiff");
    m.bases.push(Base::new("seat"));
    m.bodies.push(Body::new("lower", 40.0, &[Dof::Z]));
    m.bodies.push(Body::new("upper", 40.0, &[Dof::Z]));
    m.elements.push(Element::spring_damper(
        "spring",
        "lower",
        "seat",
        Coefficients { k: 8.0e4, c: 800.0 },
    ));
    m.elements.push(Element::spring_damper(
        "link",
        "upper",
        "lower",
        Coefficients { k: 1.0e12, c: 0.0 },
    ));
    m.assemble().unwrap()
}

#[test]
fn very_stiff_element_keeps_the_response() {
    // A 1e12 N/m link makes two masses nearly one rigid body: the response
    // tends to that of a single 80 kg mass on the 8e4 N/m spring.
    let sys = stiff_pair();
    let frf = FrequencyResponse::new(&sys).unwrap();
    let freqs = [0.5, 2.0, 5.0, 10.0, 20.0];
    let t = frf.transmissibility("seat", "upper.z", &freqs).unwrap();
    let d = FrequencyResponse::direct(&sys)
        .unwrap()
        .transmissibility("seat", "upper.z", &freqs)
        .unwrap();
    let (k, c, mass) = (8.0e4, 800.0, 80.0);
    for ((f, a), b) in freqs.iter().zip(&t).zip(&d) {
        assert!((a - b).norm() <= 1e-7 * b.norm(), "modal {a} vs direct {b}");
        let w = 2.0 * std::f64::consts::PI * f;
        let rigid =
            ((k * k + (c * w).powi(2)) / ((k - mass * w * w).powi(2) + (c * w).powi(2))).sqrt();
        // The link deflects by about m ω² / k_link relative: below 1e-6 here.
        assert!(rel(a.norm(), rigid) < 1e-6, "{} vs {rigid}", a.norm());
    }
}

#[test]
fn very_low_and_very_high_frequencies_follow_their_asymptotes() {
    let sys = twin_sdofs(200.0);
    let frf = FrequencyResponse::new(&sys).unwrap();
    let (k, c, m) = (4.0e4f64, 200.0f64, 40.0f64);
    for f in [1e-6, 1e-3, 1e3, 1e4] {
        let w = 2.0 * std::f64::consts::PI * f;
        let exact =
            ((k * k + (c * w).powi(2)) / ((k - m * w * w).powi(2) + (c * w).powi(2))).sqrt();
        let t = frf.transmissibility("seat", "right.z", &[f]).unwrap()[0];
        assert!(
            rel(t.norm(), exact) < 1e-9,
            "{f} Hz: {} vs {exact}",
            t.norm()
        );
    }
}

/// One mass on a spring and damper to the seat.
fn sdof(c: f64) -> System {
    let mut m = Model::new("sdof");
    m.bases.push(Base::new("seat"));
    m.bodies.push(Body::new("mass", 40.0, &[Dof::Z]));
    m.elements.push(Element::spring_damper(
        "spring",
        "mass",
        "seat",
        Coefficients { k: 4.0e4, c },
    ));
    m.assemble().unwrap()
}

/// `n` frequencies spaced evenly in log from `lo` to `hi` Hz.
fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// The edge cases above on long grids: the asymptotes from 1e-6 Hz to
/// 1 MHz (|D| spans ~1e30 there), an undamped resonance on the grid (an
/// error, or an unbounded value, never a finite wrong one; the closed form
/// beside it), and a 1e12 N/m link against the direct solve.
#[test]
fn edge_cases_hold_on_long_grids() {
    let (k, c, m) = (4.0e4f64, 200.0f64, 40.0f64);
    let frf = FrequencyResponse::new(&sdof(c)).unwrap();
    let freqs = log_grid(1e-6, 1e6, 2000);
    let t = frf.transmissibility("seat", "mass.z", &freqs).unwrap();
    for (f, t) in freqs.iter().zip(&t) {
        let w = 2.0 * std::f64::consts::PI * f;
        let exact =
            ((k * k + (c * w).powi(2)) / ((k - m * w * w).powi(2) + (c * w).powi(2))).sqrt();
        assert!(
            rel(t.norm(), exact) < 1e-9,
            "{f} Hz: {} vs {exact}",
            t.norm()
        );
    }

    let undamped = FrequencyResponse::new(&sdof(0.0)).unwrap();
    let f_n = (k / m).sqrt() / (2.0 * std::f64::consts::PI);
    let mut freqs = log_grid(0.5, 50.0, 2000);
    freqs[1000] = f_n;
    match undamped.transmissibility("seat", "mass.z", &freqs) {
        Err(Error::UndampedResonance { frequency_hz }) => {
            assert_eq!(
                frequency_hz.to_bits(),
                f_n.to_bits(),
                "the grid frequency named"
            );
        }
        Ok(v) => assert!(
            v[1000].norm() > 1e8,
            "expected an unbounded response, got {}",
            v[1000]
        ),
        Err(e) => panic!("unexpected error {e}"),
    }
    freqs[1000] = 1.01 * f_n;
    let t = undamped.transmissibility("seat", "mass.z", &freqs).unwrap();
    for (f, t) in freqs.iter().zip(&t) {
        let r2 = (f / f_n).powi(2);
        assert!(rel(t.re, 1.0 / (1.0 - r2)) < 1e-9, "{f} Hz: {t}");
        assert!(t.im.abs() <= 1e-9 * t.re.abs());
    }

    let sys = stiff_pair();
    let freqs = log_grid(0.5, 500.0, 2000);
    let t = FrequencyResponse::new(&sys)
        .unwrap()
        .transmissibility("seat", "upper.z", &freqs)
        .unwrap();
    let d = FrequencyResponse::direct(&sys)
        .unwrap()
        .transmissibility("seat", "upper.z", &freqs)
        .unwrap();
    let kl = 1.0e12;
    for ((f, a), b) in freqs.iter().zip(&t).zip(&d) {
        // The direct solve loses digits to the link (as in the test above);
        // the closed form `(k + iωc) / (a − b − a b / k_link)` with
        // `a = k + iωc − ω² m`, `b = ω² m` (m = 40 kg each) does not. The
        // continuants take each entry once, so they lose only the rounding of
        // the entries `k_link + k − ω² m`, `ε k_link / k ≈ 3e-9` relative (the
        // double-double rational function this test once took held 1e-12).
        assert!((a - b).norm() <= 1e-7 * b.norm(), "{f} Hz: {a} vs {b}");
        let w = 2.0 * std::f64::consts::PI * f;
        let drive = Complex::new(8.0e4, w * 800.0);
        let (a_, b_) = (drive - 40.0 * w * w, 40.0 * w * w);
        let exact = drive / (a_ - b_ - a_ * b_ / kl);
        assert!(
            (a - exact).norm() <= 1e-8 * exact.norm(),
            "{f} Hz: {a} vs {exact}"
        );
    }
}

/// A fuzz finding: 30 mg on 1.8e-9 N/m and 1 N·s/m, eigenvalues −1.8e-9 and
/// −3.4e4 s⁻¹. The small one, found to ε‖A‖ absolutely, was 1.6e-5 off
/// relatively while every residual passed, and so was the modal sum; the
/// planner now solves such a model directly. Against the closed form
/// `(k + iωc) / (k − ω² m + iωc)` by every planner, 40 frequencies.
#[test]
fn an_extremely_overdamped_mass_is_not_summed_over_modes() {
    let (m, k, c) = (2.979_577_756_428_660_4e-5, 1.804_465_911_615_900_7e-9, 1.0);
    let mut model = Model::new("overdamped");
    model.bases.push(Base::new("seat"));
    model.bodies.push(Body::new("b0", m, &[Dof::Z]));
    model.elements.push(Element::spring_damper(
        "v0",
        "b0",
        "seat",
        Coefficients { k, c },
    ));
    let sys = model.assemble().unwrap();
    let freqs: Vec<f64> = (1..=40).map(|i| 0.05 * 1.25f64.powi(i)).collect();
    for frf in [
        FrequencyResponse::new(&sys).unwrap(),
        FrequencyResponse::direct(&sys).unwrap(),
    ] {
        let t = frf.transmissibility("seat", "b0.z", &freqs).unwrap();
        for (f, t) in freqs.iter().zip(&t) {
            let w = 2.0 * std::f64::consts::PI * f;
            let exact = Complex::new(k, w * c) / Complex::new(k - w * w * m, w * c);
            assert!(
                (t - exact).norm() <= 1e-12 * exact.norm(),
                "{f} Hz: {t} vs {exact}"
            );
        }
    }
}

#[test]
fn undamped_free_vibration_conserves_energy() {
    // Ramp the seat up by 1 cm over 50 ms, then hold it: afterwards the
    // undamped system keeps E = ½ v'Mv + ½ (q − q_s)'K(q − q_s) constant, with
    // q_s the static position for the held seat.
    let mut m = Model::new("chain");
    m.bases.push(Base::new("seat"));
    m.bodies.push(Body::new("pelvis", 12.0, &[Dof::Z]));
    m.bodies.push(Body::new("torso", 30.0, &[Dof::Z]));
    m.bodies.push(Body::new("head", 5.0, &[Dof::Z]));
    m.elements.push(Element::spring_damper(
        "k1",
        "pelvis",
        "seat",
        Coefficients { k: 9.0e4, c: 0.0 },
    ));
    m.elements.push(Element::spring_damper(
        "k2",
        "torso",
        "pelvis",
        Coefficients { k: 1.6e5, c: 0.0 },
    ));
    m.elements.push(Element::spring_damper(
        "k3",
        "head",
        "torso",
        Coefficients { k: 3.1e5, c: 0.0 },
    ));
    let sys = m.assemble().unwrap();
    let dt = 1e-3;
    let n = 5000;
    let disp: Vec<f64> = (0..n).map(|i| 0.01 * (i as f64 / 50.0).min(1.0)).collect();
    let vel: Vec<f64> = (0..n)
        .map(|i| if i < 50 { 0.01 / 0.05 } else { 0.0 })
        .collect();
    let motion = BaseMotion::Displacement(vec![BaseSeries::new("seat", disp, vel)]);
    let labels = ["pelvis.z", "torso.z", "head.z"];
    let h = simulate(&sys, &motion, dt, &labels).unwrap();
    let q_s = sys
        .stiffness()
        .clone()
        .lu()
        .solve(&(sys.input_stiffness() * DVector::from_element(1, 0.01)))
        .unwrap();
    let energy = |k: usize| {
        let q = DVector::from_fn(3, |i, _| h.displacement[i][k]) - &q_s;
        let v = DVector::from_fn(3, |i, _| h.velocity[i][k]);
        0.5 * (v.transpose() * sys.mass() * &v)[0] + 0.5 * (q.transpose() * sys.stiffness() * &q)[0]
    };
    let e0 = energy(60);
    assert!(e0 > 0.0);
    for k in (60..n).step_by(97) {
        assert!(rel(energy(k), e0) < 1e-8, "step {k}: {} vs {e0}", energy(k));
    }
}
