//! Models built from fuzzed numbers (any f64 bit pattern: zero, negative, NaN,
//! huge, tiny) are either refused by `assemble` with an error, or give a
//! frequency response that is an error or finite — never a panic, never NaN.
#![no_main]

use libfuzzer_sys::fuzz_target;
use wbv_mdof::{Axis, Base, Body, Coefficients, Dof, Element, Endpoint, Model};

fn take(data: &mut &[u8]) -> f64 {
    if data.len() < 8 {
        return 1.0;
    }
    let (head, rest) = data.split_at(8);
    *data = rest;
    f64::from_le_bytes(head.try_into().unwrap_or([0; 8]))
}

fuzz_target!(|bytes: &[u8]| {
    let mut data = bytes;
    let head = data.first().copied().unwrap_or(0);
    let n = 1 + (head % 5) as usize;
    data = data.get(1..).unwrap_or(&[]);
    let mut m = Model::new("fuzz");
    m.bases.push(Base::new("seat"));
    if head >= 128 {
        // A vertical chain of up to 24 bodies on the seat: the continuant
        // readout of a chain driven at one end.
        let n = 1 + (head % 24) as usize;
        for i in 0..n {
            let name = format!("b{i}");
            m.bodies.push(Body::new(&name, take(&mut data), &[Dof::Z]));
            let parent: Endpoint = if i == 0 { "seat".into() } else { format!("b{}", i - 1).as_str().into() };
            m.elements.push(Element::spring_damper(&format!("v{i}"), Endpoint::Named(name), parent, Coefficients { k: take(&mut data), c: take(&mut data) }));
        }
        check(&m, n);
        agree(&m, n);
        return;
    }
    for i in 0..n {
        let name = format!("b{i}");
        let pitch = i % 2 == 1;
        let mut b = Body::new(&name, take(&mut data), &[Dof::Z, Dof::X]);
        if pitch {
            b = b.with_pitch(take(&mut data));
        }
        m.bodies.push(b);
        let parent: Endpoint = if i == 0 { "seat".into() } else { format!("b{}", i - 1).as_str().into() };
        let arm = take(&mut data);
        let own = if pitch { Endpoint::at(&name, arm, 0.0) } else { Endpoint::Named(name.clone()) };
        m.elements.push(
            Element::spring_damper(&format!("v{i}"), own, parent.clone(), Coefficients { k: take(&mut data), c: take(&mut data) })
                .tilted(take(&mut data)),
        );
        m.elements.push(
            Element::spring_damper(&format!("h{i}"), Endpoint::Named(name.clone()), parent.clone(), Coefficients { k: take(&mut data), c: take(&mut data) })
                .along(Axis::X),
        );
        if pitch {
            m.elements.push(Element::spring_damper(&format!("r{i}"), Endpoint::at(&name, -1.0, 0.0), parent, Coefficients { k: take(&mut data), c: 0.0 }));
        }
    }
    check(&m, n);
});

/// `m` assembled, or refused; its transmissibility to the top body and its
/// apparent mass by both planners an error or never NaN.
fn check(m: &Model, n: usize) {
    let Ok(sys) = m.assemble() else { return };
    // Five frequencies: by the kernel of `new` (continuants or the modal sum,
    // with their fallbacks) and by the direct solve.
    let freqs = [0.0, 0.1, 1.0, 5.0, 50.0];
    let out = format!("b{}.z", n - 1);
    for planner in [wbv_solver::FrequencyResponse::new, wbv_solver::FrequencyResponse::direct] {
        let Ok(frf) = planner(&sys) else { return };
        if let Ok(t) = frf.transmissibility("seat", &out, &freqs) {
            for v in t {
                assert!(!v.re.is_nan() && !v.im.is_nan(), "NaN transmissibility for {}", m.to_json());
            }
        }
        if let Ok(a) = frf.apparent_mass("seat", &freqs) {
            for v in a {
                assert!(!v.re.is_nan() && !v.im.is_nan(), "NaN apparent mass for {}", m.to_json());
            }
        }
    }
}

/// The chain's transmissibility by the planner of `new` equals the
/// one-frequency elimination's to 1e-6 wherever both are finite: on 40
/// frequencies (the continuants) and on 600 (for up to 8 bodies, the
/// chain's rational function with its fallbacks).
fn agree(m: &Model, n: usize) {
    let Ok(sys) = m.assemble() else { return };
    let few: Vec<f64> = (1..=40).map(|i| 0.05 * 1.25f64.powi(i)).collect();
    let many: Vec<f64> = (0..600).map(|i| 0.05 * 1.017f64.powi(i)).collect();
    let out = format!("b{}.z", n - 1);
    agree_on(m, &sys, &out, &few);
    agree_on(m, &sys, &out, &many);
}

fn agree_on(m: &Model, sys: &wbv_mdof::System, out: &str, freqs: &[f64]) {
    let sys = sys.clone();
    let (Ok(new), Ok(direct)) = (
        wbv_solver::FrequencyResponse::new(&sys).and_then(|f| f.transmissibility("seat", out, freqs)),
        wbv_solver::FrequencyResponse::direct(&sys).and_then(|f| f.transmissibility("seat", out, freqs)),
    ) else {
        return;
    };
    for ((a, b), f) in new.iter().zip(&direct).zip(freqs) {
        if a.is_finite() && b.is_finite() {
            assert!((a - b).norm() <= 1e-6 * b.norm(), "{f} Hz: {a} vs {b} for {}", m.to_json());
        }
    }
}
