//! Models shared by the crate's unit tests.

use nalgebra::{DMatrix, DVector};
use wbv_mdof::{Base, Body, Coefficients, Dof, Element, Model, System};

use crate::state::C64;

/// A chain of `n` bodies on a seat (half-bandwidth 1): body `c{i}` of mass
/// `2 + i mod 3` kg, joined to the one below by `k = 1e4 (1 + 0.3 i)` N/m and
/// `c = 20 + 5 (i mod 4)` N·s/m.
pub(crate) fn chain(n: usize) -> System {
    let mut m = Model::new("chain");
    m.bases.push(Base::new("seat"));
    for i in 0..n {
        m.bodies
            .push(Body::new(&format!("c{i}"), 2.0 + (i % 3) as f64, &[Dof::Z]));
        let to = if i == 0 {
            "seat".to_string()
        } else {
            format!("c{}", i - 1)
        };
        m.elements.push(Element::spring_damper(
            &format!("k{i}"),
            format!("c{i}").as_str(),
            to.as_str(),
            Coefficients {
                k: 1.0e4 * (1.0 + 0.3 * i as f64),
                c: 20.0 + 5.0 * (i % 4) as f64,
            },
        ));
    }
    m.assemble().unwrap()
}

/// One 80 kg body on a seat through a cushion of stiffness `k` (N/m) and
/// damping `c` (N·s/m).
pub(crate) fn sdof(k: f64, c: f64) -> Model {
    let mut m = Model::new("sdof");
    m.bodies.push(Body::new("mass", 80.0, &[Dof::Z]));
    m.bases.push(Base::new("seat"));
    m.elements.push(Element::spring_damper(
        "cushion",
        "mass",
        "seat",
        Coefficients { k, c },
    ));
    m
}

/// `(K − ω² M + iω C)⁻¹ (Kb + iω Cb)` for the first base by nalgebra's
/// dense LU (the band plays no part).
pub(crate) fn dense(sys: &System, w: f64) -> DVector<C64> {
    let n = sys.n_dofs();
    let d = DMatrix::from_fn(n, n, |i, j| {
        C64::new(
            sys.stiffness()[(i, j)] - w * w * sys.mass()[(i, j)],
            w * sys.damping()[(i, j)],
        )
    });
    let f = DVector::from_fn(n, |i, _| {
        C64::new(
            sys.input_stiffness()[(i, 0)],
            w * sys.input_damping()[(i, 0)],
        )
    });
    d.lu().solve(&f).unwrap()
}
