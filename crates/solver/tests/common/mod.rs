//! Models shared by the integration tests, built in code from their sources.
#![allow(dead_code)]

use wbv_mdof::{Base, Body, Coefficients, Dof, Element, Endpoint, Model, System};

/// A mass on a spring-damper over a moving seat.
pub fn sdof(m: f64, k: f64, c: f64) -> Model {
    let mut model = Model::new("SDOF");
    model.bodies.push(Body::new("mass", m, &[Dof::Z]));
    model.bases.push(Base::new("seat"));
    model.elements.push(Element::spring_damper(
        "cushion",
        "mass",
        "seat",
        Coefficients { k, c },
    ));
    model
}

/// Wei et al. (2000) seat-person model with backrest (the front-seat passenger thesis, Table 2.1;
/// kb, cb from Appendix A.2); the backrest moves with the seat, so it is one base.
pub fn wei_2000() -> Model {
    let mut m = Model::new("Wei 2000");
    m.bodies.push(Body::new("upper_body", 33.4, &[Dof::Z]));
    m.bodies.push(Body::new("m2", 10.7, &[Dof::Z]));
    m.bodies.push(Body::new("pelvis", 6.7, &[Dof::Z]));
    m.bases.push(Base::new("seat"));
    m.elements.push(Element::spring_damper(
        "k",
        "pelvis",
        "seat",
        Coefficients {
            k: 81924.0,
            c: 192.0,
        },
    ));
    m.elements.push(Element::spring_damper(
        "k1",
        "upper_body",
        "pelvis",
        Coefficients {
            k: 35776.0,
            c: 761.0,
        },
    ));
    m.elements.push(Element::spring_damper(
        "k2",
        "m2",
        "pelvis",
        Coefficients {
            k: 38372.0,
            c: 458.0,
        },
    ));
    m.elements.push(Element::spring_damper(
        "kb",
        "upper_body",
        "seat",
        Coefficients {
            k: 13000.0,
            c: 100.0,
        },
    ));
    m
}

/// A vertical chain of `n` bodies on a seat, from a simple parameter rule.
pub fn chain(n: usize) -> Model {
    let mut m = Model::new("chain");
    m.bases.push(Base::new("seat"));
    for i in 0..n {
        let name = format!("b{i}");
        m.bodies
            .push(Body::new(&name, 2.0 + (i % 5) as f64, &[Dof::Z]));
        let below = if i == 0 {
            "seat".to_string()
        } else {
            format!("b{}", i - 1)
        };
        let k = 4.0e4 * (1.0 + 0.3 * (i % 3) as f64);
        let c = 150.0 + 40.0 * (i % 4) as f64;
        m.elements.push(Element::spring_damper(
            &format!("k{i}"),
            name.as_str(),
            below.as_str(),
            Coefficients { k, c },
        ));
    }
    m
}

/// A pitch-plane half car on two wheel bases (front at +1.2 m, rear at −1.5 m)
/// with one seated SDOF passenger at x = −0.1 m: two independent inputs.
pub fn half_car() -> Model {
    let mut m = Model::new("half car");
    m.bodies
        .push(Body::new("car", 1200.0, &[Dof::Z]).with_pitch(1800.0));
    m.bodies.push(Body::new("front_axle", 40.0, &[Dof::Z]));
    m.bodies.push(Body::new("rear_axle", 45.0, &[Dof::Z]));
    m.bodies.push(Body::new("passenger", 80.0, &[Dof::Z]));
    m.bases.push(Base::new("front_road"));
    m.bases.push(Base::new("rear_road"));
    m.elements.push(Element::spring_damper(
        "front_tyre",
        "front_axle",
        "front_road",
        Coefficients { k: 2.0e5, c: 50.0 },
    ));
    m.elements.push(Element::spring_damper(
        "rear_tyre",
        "rear_axle",
        "rear_road",
        Coefficients { k: 2.0e5, c: 50.0 },
    ));
    m.elements.push(Element::spring_damper(
        "front_susp",
        "front_axle",
        Endpoint::at("car", 1.2, 0.0),
        Coefficients { k: 3.0e4, c: 1.5e3 },
    ));
    m.elements.push(Element::spring_damper(
        "rear_susp",
        "rear_axle",
        Endpoint::at("car", -1.5, 0.0),
        Coefficients { k: 3.2e4, c: 1.6e3 },
    ));
    m.elements.push(Element::spring_damper(
        "seat",
        "passenger",
        Endpoint::at("car", -0.1, 0.0),
        Coefficients { k: 8.5e3, c: 650.0 },
    ));
    m
}

/// Every model JSON under `fixtures/models` that assembles, with its file name.
pub fn fixtures() -> Vec<(String, System)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/models");
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    let mut paths: Vec<_> = entries.filter_map(|e| e.ok()).map(|e| e.path()).collect();
    paths.sort();
    for p in paths {
        if p.extension().is_some_and(|e| e == "json") {
            let text = std::fs::read_to_string(&p).unwrap();
            if let Ok(model) = Model::from_json(&text)
                && let Ok(sys) = model.assemble()
            {
                out.push((p.file_name().unwrap().to_string_lossy().into_owned(), sys));
            }
        }
    }
    out
}

/// Logarithmic grid of `n` frequencies from `lo` to `hi` (Hz).
pub fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}
