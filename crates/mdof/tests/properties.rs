//! Invariants over random physical models.

use approx::assert_relative_eq;
use nalgebra::DMatrix;
use proptest::prelude::*;
use wbv_mdof::{Axis, Base, Body, Coefficients, Dof, Element, Endpoint, Model, Mounting};

/// A random tree of bodies with x and z DoFs, each hung on an earlier body or on the
/// seat by a tilted element and a horizontal one, some with pitch and lever arms.
fn arb_model() -> impl Strategy<Value = Model> {
    let body = (
        1.0..80.0f64,                 // mass
        1e3..1e6f64,                  // k
        0.0..3e3f64,                  // c
        -60.0..60.0f64,               // tilt
        any::<bool>(),                // pitch
        -1.0..1.0f64,                 // lever arm
        any::<prop::sample::Index>(), // parent
    );
    prop::collection::vec(body, 1..7).prop_map(|bodies| {
        let mut m = Model::new("random");
        m.bases.push(Base::new("seat"));
        for (i, (mass, k, c, tilt, pitch, arm, parent)) in bodies.into_iter().enumerate() {
            let name = format!("b{i}");
            let mut b = Body::new(&name, mass, &[Dof::X, Dof::Z]);
            if pitch {
                b = b.with_pitch(0.1 * mass);
            }
            m.bodies.push(b);
            let p = parent.index(i + 1);
            let parent_end: Endpoint = if p == 0 {
                "seat".into()
            } else {
                format!("b{}", p - 1).as_str().into()
            };
            let own = if pitch {
                Endpoint::at(&name, arm, 0.0)
            } else {
                Endpoint::Named(name.clone())
            };
            m.elements.push(
                Element::spring_damper(
                    &format!("v{i}"),
                    own,
                    parent_end.clone(),
                    Coefficients { k, c },
                )
                .tilted(tilt),
            );
            m.elements.push(
                Element::spring_damper(
                    &format!("h{i}"),
                    Endpoint::Named(name.clone()),
                    parent_end.clone(),
                    Coefficients {
                        k: 0.5 * k,
                        c: 0.5 * c,
                    },
                )
                .along(Axis::X),
            );
            if pitch {
                // A second vertical element 0.6 m from the first holds the
                // rotation (two attachment points close together would leave
                // a near-mechanism that assembly rightly refuses as floating).
                let other = if arm >= 0.0 { arm - 0.6 } else { arm + 0.6 };
                m.elements.push(Element::spring_damper(
                    &format!("r{i}"),
                    Endpoint::at(&name, other, 0.0),
                    parent_end,
                    Coefficients { k, c },
                ));
            }
        }
        m
    })
}

fn is_symmetric(a: &DMatrix<f64>) -> bool {
    let scale = a.amax().max(1.0);
    (a - a.transpose()).amax() <= 1e-12 * scale
}

fn min_eigen(a: &DMatrix<f64>) -> f64 {
    a.clone().symmetric_eigen().eigenvalues.min()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn matrices_are_symmetric_and_definite(model in arb_model()) {
        let sys = model.assemble().unwrap();
        prop_assert!(is_symmetric(sys.mass()) && is_symmetric(sys.stiffness()) && is_symmetric(sys.damping()));
        prop_assert!(min_eigen(sys.mass()) > 0.0);
        prop_assert!(min_eigen(sys.stiffness()) >= -1e-9 * sys.stiffness().amax());
        prop_assert!(min_eigen(sys.damping()) >= -1e-9 * sys.damping().amax().max(1.0));
        prop_assert!(is_symmetric(sys.base_stiffness()));
    }

    #[test]
    fn rigid_translation_with_the_base_stores_no_energy(model in arb_model()) {
        // Move every body with the seat (no rotation): no element stretches, so
        // K r = Kb e for r the rigid translation and e the matching base motion.
        let sys = model.assemble().unwrap();
        for dir in ["z", "x"] {
            let col = sys.base_index(&format!("seat.{dir}")).unwrap();
            let r = nalgebra::DVector::from_fn(sys.n_dofs(), |i, _| {
                if sys.dof_labels()[i].ends_with(&format!(".{dir}")) { 1.0 } else { 0.0 }
            });
            let lhs = sys.stiffness() * &r;
            let rhs = sys.input_stiffness().column(col);
            prop_assert!((lhs - rhs).amax() <= 1e-9 * sys.stiffness().amax());
        }
    }

    #[test]
    fn json_round_trip_is_identity(model in arb_model()) {
        let back = Model::from_json(&model.to_json()).unwrap();
        prop_assert_eq!(back, model);
    }

    #[test]
    fn mounting_equals_the_hand_merged_model(guest in arb_model(), x in -5.0..5.0f64, incline in -40.0..40.0f64) {
        // Host: a pitching platform on two springs over the ground.
        let mut host = Model::new("platform");
        host.bodies.push(Body::new("deck", 500.0, &[Dof::Z, Dof::X]).with_pitch(800.0));
        host.bases.push(Base::new("ground"));
        host.elements.push(Element::spring_damper("front", Endpoint::at("deck", 2.0, 0.0), "ground", Coefficients { k: 1e5, c: 1e3 }));
        host.elements.push(Element::spring_damper("rear", Endpoint::at("deck", -2.0, 0.0), "ground", Coefficients { k: 1e5, c: 1e3 }));
        host.elements.push(Element::spring_damper("long", "deck", "ground", Coefficients { k: 1e5, c: 1e3 }).along(Axis::X));
        let mounted = host.mount(&guest, &Mounting::new("p.", "seat", Endpoint::at("deck", x, 0.0)).inclined(incline)).unwrap();

        // By hand: rename, rotate directions and body axes by the incline, and send
        // every element that touched `seat` to the deck point.
        let mut merged = host.clone();
        for b in &guest.bodies {
            let mut b = b.clone();
            b.name = format!("p.{}", b.name);
            b.incline_deg = incline;
            merged.bodies.push(b);
        }
        let (s, c) = incline.to_radians().sin_cos();
        for e in &guest.elements {
            let mut e = e.clone();
            e.name = format!("p.{}", e.name);
            e.angle_deg += incline;
            for end in &mut e.between {
                *end = if end.target() == "seat" {
                    Endpoint::at("deck", x, 0.0)
                } else {
                    let (ox, oz) = end.offset();
                    Endpoint::at(&format!("p.{}", end.target()), ox * c + oz * s, -ox * s + oz * c)
                };
            }
            merged.elements.push(e);
        }
        let a = mounted.assemble().unwrap();
        let b = merged.assemble().unwrap();
        prop_assert_eq!(a.dof_labels(), b.dof_labels());
        prop_assert_eq!(a.base_labels(), b.base_labels());
        assert_relative_eq!(a.stiffness(), b.stiffness(), max_relative = 1e-12);
        assert_relative_eq!(a.damping(), b.damping(), max_relative = 1e-12);
        assert_relative_eq!(a.input_stiffness(), b.input_stiffness(), max_relative = 1e-12);
    }
}

/// An occupant on a seat inclined by α moves along the inclined line: a guest whose
/// body has only a z DoF on a vertical spring k, mounted at α on a host base, has
/// K = k and couples to the host base by (sin α, cos α) in (x, z).
#[test]
fn inclined_mount_moves_along_the_inclined_line() {
    let mut guest = Model::new("sdof");
    guest.bodies.push(Body::new("mass", 80.0, &[Dof::Z]));
    guest.bases.push(Base::new("seat"));
    guest.elements.push(Element::spring_damper(
        "cushion",
        "mass",
        "seat",
        Coefficients { k: 1e4, c: 100.0 },
    ));
    let mut host = Model::new("rig");
    host.bodies.push(Body::new("plate", 10.0, &[Dof::Z]));
    host.bases.push(Base::new("shaker"));
    host.elements.push(Element::spring_damper(
        "mount",
        "plate",
        "shaker",
        Coefficients { k: 1e5, c: 0.0 },
    ));
    let alpha: f64 = 20.0;
    let m = host
        .mount(
            &guest,
            &Mounting::new("", "seat", "shaker".into()).inclined(alpha),
        )
        .unwrap();
    let sys = m.assemble().unwrap();
    let i = sys.dof_index("mass.z").unwrap();
    assert_relative_eq!(sys.stiffness()[(i, i)], 1e4, max_relative = 1e-14);
    let (s, c) = alpha.to_radians().sin_cos();
    let bz = sys.base_index("shaker.z").unwrap();
    let bx = sys.base_index("shaker.x").unwrap();
    assert_relative_eq!(
        sys.input_stiffness()[(i, bz)],
        1e4 * c,
        max_relative = 1e-14
    );
    assert_relative_eq!(
        sys.input_stiffness()[(i, bx)],
        1e4 * s,
        max_relative = 1e-14
    );
}

#[test]
fn every_fixture_assembles_and_round_trips() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/models");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let text = std::fs::read_to_string(&path).unwrap();
            let model =
                Model::from_json(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(
                !model.source.is_empty(),
                "{} names no source",
                path.display()
            );
            model
                .assemble()
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert_eq!(Model::from_json(&model.to_json()).unwrap(), model);
            count += 1;
        }
    }
    assert!(
        count >= 6,
        "expected the source-study fixtures, found {count}"
    );
}
