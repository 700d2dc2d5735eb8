//! Each kind of bad model gives its own error variant, and the message names the item.

use wbv_mdof::{Error, Model};

const GOOD: &str = r#"{"name": "two-mass",
  "bodies": [{"name": "lower", "mass": 10, "dofs": ["z"]}, {"name": "upper", "mass": 5, "dofs": ["z"]}],
  "bases": [{"name": "seat"}],
  "elements": [{"name": "ka", "between": ["lower", "seat"], "k": 1000, "c": 10},
               {"name": "kb", "between": ["upper", "lower"], "k": 500, "c": 5}]}"#;

fn good() -> Model {
    Model::from_json(GOOD).unwrap()
}

/// Asserts the model fails, the error matches, and its message contains every needle.
fn fails(model: &Model, check: impl Fn(&Error) -> bool, needles: &[&str]) {
    let err = model.assemble().expect_err("model should be rejected");
    assert!(check(&err), "unexpected variant: {err:?}");
    let msg = err.to_string();
    for n in needles {
        assert!(msg.contains(n), "message `{msg}` does not name `{n}`");
    }
}

#[test]
fn good_model_assembles() {
    let sys = good().assemble().unwrap();
    assert_eq!(sys.dof_labels(), ["lower.z", "upper.z"]);
}

#[test]
fn malformed_json_reports_line_and_column() {
    let err = Model::from_json("{\"name\": \"x\",\n \"bodies\": [ }").unwrap_err();
    match &err {
        Error::Json { line, .. } => assert_eq!(*line, 2),
        other => panic!("{other:?}"),
    }
}

#[test]
fn unknown_field_is_named() {
    let text = GOOD.replace("\"mass\": 5", "\"mas\": 5");
    let msg = Model::from_json(&text).unwrap_err().to_string();
    assert!(msg.contains("mas"), "{msg}");
}

#[test]
fn unknown_endpoint() {
    let mut m = good();
    m.elements[1].between[1] = "lowr".into();
    fails(
        &m,
        |e| matches!(e, Error::UnknownName { .. }),
        &["kb", "lowr"],
    );
}

#[test]
fn duplicate_names() {
    let mut m = good();
    m.bodies[1].name = "lower".into();
    fails(&m, |e| matches!(e, Error::DuplicateName { .. }), &["lower"]);
    let mut m = good();
    m.elements[1].name = "seat".into();
    fails(
        &m,
        |e| matches!(e, Error::DuplicateName { .. }),
        &["seat", "base", "element"],
    );
}

#[test]
fn non_positive_or_nan_mass() {
    for v in [0.0, -3.0, f64::NAN, f64::INFINITY] {
        let mut m = good();
        m.bodies[1].mass = v;
        fails(
            &m,
            |e| matches!(e, Error::NonPositiveMass { .. }),
            &["upper", &v.to_string()],
        );
    }
}

#[test]
fn negative_or_non_finite_coefficients() {
    let mut m = good();
    m.elements[0].k = -1.0;
    fails(
        &m,
        |e| matches!(e, Error::BadCoefficient { field: "k", .. }),
        &["ka", "-1"],
    );
    let mut m = good();
    m.elements[1].c = f64::NAN;
    fails(
        &m,
        |e| matches!(e, Error::BadCoefficient { field: "c", .. }),
        &["kb", "NaN"],
    );
}

#[test]
fn non_finite_angle() {
    let mut m = good();
    m.elements[0].angle_deg = f64::INFINITY;
    fails(
        &m,
        |e| matches!(e, Error::NonFinite { .. }),
        &["ka", "angle_deg"],
    );
}

#[test]
fn body_with_no_element() {
    let mut m = good();
    m.bodies
        .push(wbv_mdof::Body::new("head", 4.0, &[wbv_mdof::Dof::Z]));
    fails(&m, |e| matches!(e, Error::Unconnected { .. }), &["head"]);
}

#[test]
fn pitch_without_inertia() {
    let mut m = good();
    m.bodies[0].dofs.push(wbv_mdof::Dof::Pitch);
    fails(
        &m,
        |e| matches!(e, Error::MissingInertia { .. }),
        &["lower", "inertia"],
    );
    m.bodies[0].inertia = Some(-2.0);
    fails(
        &m,
        |e| matches!(e, Error::NonPositiveInertia { .. }),
        &["lower", "-2"],
    );
}

#[test]
fn floating_body_names_its_dofs() {
    // Cut the only link to the seat: both bodies float together.
    let mut m = good();
    m.elements.remove(0);
    fails(
        &m,
        |e| matches!(e, Error::Floating { free_dofs, .. } if free_dofs.len() == 2),
        &["lower.z", "upper.z"],
    );
}

#[test]
fn mechanism_in_one_direction_names_that_dof() {
    // `upper` gets an x DoF that no element restrains.
    let mut m = good();
    m.bodies[1].dofs.push(wbv_mdof::Dof::X);
    fails(
        &m,
        |e| matches!(e, Error::Floating { free_dofs, .. } if free_dofs == &["upper.x"]),
        &["upper.x"],
    );
}

#[test]
fn empty_model() {
    let m = Model::from_json(r#"{"name": "nothing", "bodies": []}"#).unwrap();
    fails(&m, |e| matches!(e, Error::Empty { .. }), &["nothing"]);
}

#[test]
fn element_to_itself_and_between_bases() {
    let mut m = good();
    m.elements[1].between[0] = "lower".into();
    fails(
        &m,
        |e| matches!(e, Error::BadElement { .. }),
        &["kb", "itself"],
    );
    let mut m = good();
    m.bases.push(wbv_mdof::Base::new("floor"));
    m.elements.push(wbv_mdof::Element::spring_damper(
        "strut",
        "seat",
        "floor",
        wbv_mdof::Coefficients { k: 1.0, c: 0.0 },
    ));
    fails(
        &m,
        |e| matches!(e, Error::BadElement { .. }),
        &["strut", "two bases"],
    );
}

#[test]
fn moves_with_unknown_or_looping() {
    let mut m = good();
    m.bases.push(wbv_mdof::Base::moving_with("backrest", "sat"));
    fails(
        &m,
        |e| matches!(e, Error::UnknownName { .. }),
        &["backrest", "sat"],
    );
    let mut m = good();
    m.bases[0].moves_with = Some("seat".into());
    fails(&m, |e| matches!(e, Error::BaseCycle { .. }), &["seat"]);
}

#[test]
fn duplicate_and_missing_dofs() {
    let mut m = good();
    m.bodies[0].dofs = vec![wbv_mdof::Dof::Z, wbv_mdof::Dof::Z];
    fails(
        &m,
        |e| matches!(e, Error::BadDofs { .. }),
        &["lower", "twice"],
    );
    m.bodies[0].dofs.clear();
    fails(
        &m,
        |e| matches!(e, Error::BadDofs { .. }),
        &["lower", "no DoFs"],
    );
}

#[test]
fn overflowing_stiffness_is_refused() {
    let mut m = good();
    m.elements[0].k = 1e308;
    m.elements[0].angle_deg = 45.0;
    m.bodies[0].dofs.push(wbv_mdof::Dof::X);
    m.elements.push(
        wbv_mdof::Element::spring_damper(
            "kx",
            "lower",
            "seat",
            wbv_mdof::Coefficients { k: 1e308, c: 0.0 },
        )
        .along(wbv_mdof::Axis::X),
    );
    fails(
        &m,
        |e| matches!(e, Error::OutOfRange { field: "k", .. }),
        &["ka", "1e308"],
    );
}

#[test]
fn implausibly_large_or_small_values_are_refused() {
    let mut m = good();
    m.bodies[0].mass = 1e15;
    fails(
        &m,
        |e| matches!(e, Error::OutOfRange { field: "mass", .. }),
        &["lower", "1e15"],
    );
    let mut m = good();
    m.bodies[0].mass = 1e-12;
    fails(
        &m,
        |e| matches!(e, Error::OutOfRange { field: "mass", .. }),
        &["lower"],
    );
    let mut m = good();
    m.elements[1].c = 1.9e166;
    fails(
        &m,
        |e| matches!(e, Error::OutOfRange { field: "c", .. }),
        &["kb", "1.9e166"],
    );
    // A subnormal stiffness (found by fuzzing model_frf): too small to
    // compute with; zero stays accepted.
    let mut m = good();
    m.elements[0].k = 4.2358983593e-314;
    fails(
        &m,
        |e| matches!(e, Error::OutOfRange { field: "k", .. }),
        &["ka", "4.2358983593e-314"],
    );
    let mut m = good();
    m.elements[1].c = 0.0;
    assert!(m.assemble().is_ok());
}

#[test]
fn bad_parameter_paths() {
    let mut m = good();
    assert!(m.parameter("ka.k").is_ok());
    for path in ["ka", "ka.q", "nobody.mass", ".k"] {
        let err = m.set_parameter(path, 1.0).unwrap_err();
        assert!(matches!(err, Error::BadParameter { .. }));
        assert!(err.to_string().contains(path));
    }
}

#[test]
fn element_turned_ninety_degrees_off_its_only_dof_floats() {
    // cos(±90°) ≈ 6e-17 leaves `upper` a stiffness near 1e-31 N/m: free in practice.
    for angle in [90.0, -90.0] {
        let mut m = good();
        m.elements[1].angle_deg = angle;
        fails(&m, |e| matches!(e, Error::Floating { .. }), &["upper.z"]);
    }
}
