//! `System::new` refuses matrices no solver can trust, naming matrix and entry.

use nalgebra::DMatrix;
use wbv_mdof::{Error, System, SystemParts};

/// Two DoFs on one base: a consistent-mass bar (coupled M) on two springs.
fn parts() -> SystemParts {
    let m = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
    let k = DMatrix::from_row_slice(2, 2, &[3.0e4, -1.0e4, -1.0e4, 2.0e4]);
    SystemParts {
        mass: m,
        damping: &k * 1e-3,
        stiffness: k,
        input_stiffness: DMatrix::from_row_slice(2, 1, &[2.0e4, 0.0]),
        input_damping: DMatrix::from_row_slice(2, 1, &[20.0, 0.0]),
        input_mass: DMatrix::zeros(2, 1),
        base_stiffness: DMatrix::from_element(1, 1, 2.0e4),
        base_damping: DMatrix::from_element(1, 1, 20.0),
        base_mass: DMatrix::zeros(1, 1),
        dof_labels: vec!["a.z".into(), "b.z".into()],
        base_labels: vec!["seat.z".into()],
    }
}

#[test]
fn accepts_a_coupled_mass_matrix() {
    let sys = System::new(parts()).unwrap();
    assert!(!sys.mass_is_diagonal());
    assert_eq!((sys.n_dofs(), sys.n_bases()), (2, 1));
    assert_eq!(sys.mass(), &parts().mass);
    assert_eq!(sys.input_mass().shape(), (2, 1));
    assert_eq!(sys.clone().into_parts(), parts());
}

#[test]
fn refuses_wrong_shapes() {
    let mut p = parts();
    p.input_mass = DMatrix::zeros(2, 2);
    let e = System::new(p).unwrap_err();
    assert_eq!(
        e,
        Error::MatrixShape {
            matrix: "Mb",
            expected: (2, 1),
            found: (2, 2)
        }
    );
    let mut p = parts();
    p.dof_labels.push("c.z".into());
    assert!(matches!(
        System::new(p).unwrap_err(),
        Error::MatrixShape { matrix: "M", .. }
    ));
}

#[test]
fn refuses_non_finite_entries() {
    let mut p = parts();
    p.base_damping[(0, 0)] = f64::NAN;
    let e = System::new(p).unwrap_err();
    assert!(
        matches!(
            e,
            Error::BadMatrix {
                matrix: "Cbb",
                row: 0,
                col: 0,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn refuses_asymmetry_beyond_rounding() {
    fn pick(p: &mut SystemParts, field: usize) -> &mut DMatrix<f64> {
        match field {
            0 => &mut p.mass,
            1 => &mut p.damping,
            _ => &mut p.stiffness,
        }
    }
    for (name, field) in [("M", 0), ("C", 1), ("K", 2)] {
        let mut p = parts();
        let m = pick(&mut p, field);
        // Rounding-size asymmetry passes...
        let small = 1e-14 * m.amax();
        m[(1, 0)] += small;
        assert!(System::new(p.clone()).is_ok(), "{name}");
        // ...a real one does not, and the message names the entry.
        let m = pick(&mut p, field);
        m[(1, 0)] += 1e-6 * m.amax();
        let e = System::new(p).unwrap_err();
        assert!(
            matches!(e, Error::BadMatrix { matrix, row: 1, col: 0, .. } if matrix == name),
            "{e}"
        );
        assert!(e.to_string().contains("(1, 0)"), "{e}");
    }
}

#[test]
fn refuses_a_mass_matrix_that_is_not_positive_definite() {
    // Symmetric, positive diagonal, but det = 4 − 9 < 0.
    let mut p = parts();
    p.mass = DMatrix::from_row_slice(2, 2, &[2.0, 3.0, 3.0, 2.0]);
    let e = System::new(p).unwrap_err();
    assert!(
        matches!(
            e,
            Error::BadMatrix {
                matrix: "M",
                row: 1,
                col: 1,
                ..
            }
        ),
        "{e}"
    );
    let mut p = parts();
    p.mass[(0, 0)] = -1.0;
    assert!(matches!(
        System::new(p).unwrap_err(),
        Error::BadMatrix {
            matrix: "M",
            row: 0,
            ..
        }
    ));
}

/// `parts()` with a second base, `back.x`, acting on `b` through a spring.
fn two_bases() -> SystemParts {
    let mut p = parts();
    p.stiffness[(1, 1)] += 5.0e3;
    p.input_stiffness = DMatrix::from_row_slice(2, 2, &[2.0e4, 0.0, 0.0, 5.0e3]);
    p.input_damping = DMatrix::zeros(2, 2);
    p.input_mass = DMatrix::zeros(2, 2);
    p.base_stiffness = DMatrix::from_row_slice(2, 2, &[2.0e4, 0.0, 0.0, 5.0e3]);
    p.base_damping = DMatrix::zeros(2, 2);
    p.base_mass = DMatrix::zeros(2, 2);
    p.base_labels.push("back.x".into());
    p
}

#[test]
fn base_mass_is_symmetric_positive_semi_definite() {
    // Definite (det 500) and semi-definite (det 0) pass.
    for entries in [[30.0, 10.0, 10.0, 20.0], [4.0, 2.0, 2.0, 1.0]] {
        let mut p = two_bases();
        p.base_mass = DMatrix::from_row_slice(2, 2, &entries);
        let sys = System::new(p).unwrap();
        assert_eq!(sys.base_mass(), &DMatrix::from_row_slice(2, 2, &entries));
    }
    let mut p = two_bases();
    p.base_mass = DMatrix::from_row_slice(2, 2, &[4.0, 2.0, 1.0, 1.0]);
    let e = System::new(p).unwrap_err();
    assert!(
        matches!(
            e,
            Error::BadMatrix {
                matrix: "Mbb",
                row: 1,
                col: 0,
                ..
            }
        ),
        "{e}"
    );
    // A negative inertia on the diagonal, or in a direction between the bases
    // (eigenvalues 4 and −2, positive diagonal).
    for (entries, row) in [
        ([1.0, 0.0, 0.0, -2.0], Some(1)),
        ([1.0, 3.0, 3.0, 1.0], None),
    ] {
        let mut p = two_bases();
        p.base_mass = DMatrix::from_row_slice(2, 2, &entries);
        let e = System::new(p).unwrap_err();
        match e {
            Error::BadMatrix {
                matrix: "Mbb",
                row: r,
                col,
                ..
            } => {
                assert_eq!(r, col);
                assert!(row.is_none_or(|want| want == r), "{e}");
                assert!(e.to_string().contains("positive semi-definite"), "{e}");
            }
            _ => panic!("{e}"),
        }
    }
    let mut p = two_bases();
    p.base_mass = DMatrix::zeros(1, 1);
    assert!(matches!(
        System::new(p).unwrap_err(),
        Error::MatrixShape {
            matrix: "Mbb",
            expected: (2, 2),
            ..
        }
    ));
}
