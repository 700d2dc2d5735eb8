//! Mechanical models for whole-body vibration: bodies, bases and linear
//! spring-damper elements, assembled into mass, damping and stiffness matrices.
//!
//! Every mechanical system in wbv — a seated human, a seat, a bus, a bus with
//! passengers — is one declarative [`Model`]. [`Model::assemble`] validates it
//! and returns a [`System`] with
//! `M q'' + C q' + K q = Kb u + Cb u' + Mb u''` for base displacements `u`
//! ([`System::new`] builds one from matrices directly and checks them).
//! [`Model::mount`] puts one model on a point of another. A model's
//! [`Joint`]s (sliders, pins, welds) are eliminated by master/slave reduction
//! in [`Model::assembly`], whose [`Assembly`] also maps the reduced
//! coordinates back to full coordinates, points and joint forces.
//!
//! ```
//! use wbv_mdof::{Base, Body, Coefficients, Dof, Element, Model};
//!
//! // A mass on a spring-damper over a moving seat.
//! let mut m = Model::new("SDOF");
//! m.bodies.push(Body::new("mass", 80.0, &[Dof::Z]));
//! m.bases.push(Base::new("seat"));
//! m.elements.push(Element::spring_damper(
//!     "cushion", "mass", "seat", Coefficients { k: 8.0e4, c: 1.0e3 },
//! ));
//! let sys = m.assemble()?;
//! assert_eq!(sys.dof_labels(), ["mass.z"]);
//! assert_eq!(sys.base_labels(), ["seat.z"]);
//! assert_eq!(sys.stiffness()[(0, 0)], 8.0e4);
//! assert_eq!(sys.input_stiffness()[(0, 0)], 8.0e4);
//! # Ok::<(), wbv_mdof::Error>(())
//! ```
//!
//! Sign conventions, the participation-vector rule and the lever-arm kinematics
//! are written out in `docs/models.md` of the workspace.

#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

mod assemble;
mod assembly;
mod check;
mod error;
mod held;
mod joint;
mod model;
mod mount;
mod parameter;
mod system;

pub use assemble::{
    DENSE_HELD_TEST_MAX_DOFS, Labels, MAX_COEFFICIENT, MAX_LEVER_ARM, MAX_MASS, MIN_COEFFICIENT,
    MIN_MASS, invisible,
};
pub use assembly::{Assembly, JointForce};
pub use error::{Error, Result};
pub use joint::{Joint, JointFrame, JointKind, LinearOutput, SliderAxis};
pub use model::{Axis, Base, Body, Coefficients, Dof, Element, Endpoint, Model, PointOnBody};
pub use mount::Mounting;
pub use system::{SYMMETRY_TOLERANCE, System, SystemParts};
