//! The declarative model: bodies, bases and elements, as stored in a model file.

use serde::{Deserialize, Serialize};
use unicode_normalization::UnicodeNormalization;

use crate::error::{Error, Result};
use crate::joint::Joint;

/// A mechanical model: rigid bodies joined by linear spring-damper elements to
/// each other and to bases (points whose motion is prescribed).
///
/// The JSON form is described field by field in `docs/model-format.md`; units are SI and angles are
/// in degrees. A model is checked and turned into matrices by
/// [`Model::assemble`](crate::Model::assemble).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Model {
    /// Human-readable name.
    pub name: String,
    /// Where the parameters come from (paper, table, equation).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub source: String,
    /// Free-text remarks (assumptions, conventions).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub notes: String,
    /// Rigid bodies.
    pub bodies: Vec<Body>,
    /// Prescribed-motion points.
    #[serde(default)]
    pub bases: Vec<Base>,
    /// Spring-damper elements.
    #[serde(default)]
    pub elements: Vec<Element>,
    /// Joints: kinematic constraints between endpoints (sliders, pins, welds).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub joints: Vec<Joint>,
}

/// A degree of freedom of a body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Dof {
    /// Fore-aft translation (m), along the body's x axis.
    X,
    /// Vertical translation (m), along the body's z axis.
    Z,
    /// Rotation about the lateral axis (rad), positive when the front (+x) rises.
    Pitch,
}

impl Dof {
    /// The label suffix: `x`, `z` or `pitch`.
    pub fn as_str(self) -> &'static str {
        match self {
            Dof::X => "x",
            Dof::Z => "z",
            Dof::Pitch => "pitch",
        }
    }
}

impl std::fmt::Display for Dof {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A rigid body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Unique name; DoF labels are `name.z`, `name.x`, `name.pitch`.
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Pitch moment of inertia about the body's reference point (kg·m²);
    /// required with a `pitch` DoF.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<f64>,
    /// The DoFs the body has, among `x`, `z` and `pitch`.
    pub dofs: Vec<Dof>,
    /// Inclination of the body's translational axes in the x–z plane (degrees).
    ///
    /// With `incline_deg = α` the body's `z` DoF moves along `(sin α, cos α)` and
    /// its `x` DoF along `(cos α, −sin α)` in global (x, z) coordinates: the body
    /// frame turned by α from vertical toward +x. Mounting an occupant on an
    /// inclined seat sets this on each of its bodies.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub incline_deg: f64,
}

/// A base: a point whose motion in x and z is prescribed (a seat, a floor, a
/// road contact).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Base {
    /// Unique name; input labels are `name.z` (or just `name`) and `name.x`.
    pub name: String,
    /// Another base whose rigid frame this one belongs to (the backrest moves
    /// with the seat); it then shares that base's motion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moves_with: Option<String>,
}

/// The axis an element acts along, before any `angle_deg` tilt.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Fore-aft.
    X,
    /// Vertical (the default).
    #[default]
    Z,
}

/// One end of an element.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Endpoint {
    /// A body's reference point or a base, by name.
    Named(String),
    /// A point on a body at an offset from its reference point (m): its
    /// displacement is `(x_b − z_off·θ, z_b + x_off·θ)` for small pitch θ.
    Point(PointOnBody),
}

/// A point on a body at a lever arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointOnBody {
    /// The body.
    pub body: String,
    /// Fore-aft offset from the body's reference point (m), front positive.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub x: f64,
    /// Vertical offset from the body's reference point (m), up positive.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub z: f64,
}

impl Endpoint {
    /// The body or base this endpoint is on.
    pub fn target(&self) -> &str {
        match self {
            Endpoint::Named(n) => n,
            Endpoint::Point(p) => &p.body,
        }
    }

    /// Lever arm (x, z) in metres; zero for a named endpoint.
    pub fn offset(&self) -> (f64, f64) {
        match self {
            Endpoint::Named(_) => (0.0, 0.0),
            Endpoint::Point(p) => (p.x, p.z),
        }
    }

    /// The endpoint at `(x, z)` on `body`; a plain name when the offset is zero.
    pub fn at(body: &str, x: f64, z: f64) -> Endpoint {
        if x == 0.0 && z == 0.0 {
            Endpoint::Named(body.to_owned())
        } else {
            Endpoint::Point(PointOnBody {
                body: body.to_owned(),
                x,
                z,
            })
        }
    }
}

impl From<&str> for Endpoint {
    fn from(name: &str) -> Self {
        Endpoint::Named(name.to_owned())
    }
}

/// A linear spring-damper between two endpoints, acting along one direction.
///
/// Its elongation is `e · (u_b − u_a)` where `u_a`, `u_b` are the (x, z)
/// displacements of the two endpoints and `e` the unit direction: the `axis`
/// turned by `angle_deg` in the x–z plane (z axis: `(sin β, cos β)`; x axis:
/// `(cos β, −sin β)`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Element {
    /// Unique name.
    pub name: String,
    /// The two endpoints.
    pub between: [Endpoint; 2],
    /// Stiffness (N/m).
    pub k: f64,
    /// Viscous damping (N·s/m).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub c: f64,
    /// Axis before tilting; z when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Axis>,
    /// Tilt of the element in the x–z plane from its axis, toward +x for the z
    /// axis (degrees).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub angle_deg: f64,
}

/// The coefficients of a spring–damper element, by name so that they cannot
/// be swapped.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Coefficients {
    /// Stiffness (N/m).
    pub k: f64,
    /// Viscous damping (N·s/m).
    pub c: f64,
}

impl Element {
    /// A vertical element `name` between `a` and `b` with coefficients by name:
    /// `Element::spring_damper("seat", "mass", "floor", Coefficients { k: 9.5e5, c: 200.0 })`.
    pub fn spring_damper(
        name: &str,
        a: impl Into<Endpoint>,
        b: impl Into<Endpoint>,
        coefficients: Coefficients,
    ) -> Self {
        Element {
            name: name.to_owned(),
            between: [a.into(), b.into()],
            k: coefficients.k,
            c: coefficients.c,
            axis: None,
            angle_deg: 0.0,
        }
    }

    /// The same element acting along `axis`.
    pub fn along(mut self, axis: Axis) -> Self {
        self.axis = Some(axis);
        self
    }

    /// The same element tilted by `angle_deg` degrees.
    pub fn tilted(mut self, angle_deg: f64) -> Self {
        self.angle_deg = angle_deg;
        self
    }

    /// Unit direction `(e_x, e_z)` of the element in global coordinates.
    pub fn direction(&self) -> (f64, f64) {
        axis_direction(self.axis.unwrap_or_default(), self.angle_deg)
    }
}

/// Direction `(e_x, e_z)` of `axis` turned by `angle_deg` from vertical toward +x.
pub(crate) fn axis_direction(axis: Axis, angle_deg: f64) -> (f64, f64) {
    let (s, c) = angle_deg.to_radians().sin_cos();
    match axis {
        Axis::Z => (s, c),
        Axis::X => (c, -s),
    }
}

impl Body {
    /// A body with the given DoFs and no inertia.
    pub fn new(name: &str, mass: f64, dofs: &[Dof]) -> Self {
        Body {
            name: name.to_owned(),
            mass,
            inertia: None,
            dofs: dofs.to_vec(),
            incline_deg: 0.0,
        }
    }

    /// The same body with a pitch DoF of inertia `inertia` (kg·m²).
    pub fn with_pitch(mut self, inertia: f64) -> Self {
        self.inertia = Some(inertia);
        if !self.dofs.contains(&Dof::Pitch) {
            self.dofs.push(Dof::Pitch);
        }
        self
    }
}

impl Base {
    /// An independent base.
    pub fn new(name: &str) -> Self {
        Base {
            name: name.to_owned(),
            moves_with: None,
        }
    }

    /// A base that shares the motion of `other`.
    pub fn moving_with(name: &str, other: &str) -> Self {
        Base {
            name: name.to_owned(),
            moves_with: Some(other.to_owned()),
        }
    }
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl Model {
    /// An empty model named `name`.
    pub fn new(name: &str) -> Self {
        Model {
            name: name.to_owned(),
            source: String::new(),
            notes: String::new(),
            bodies: Vec::new(),
            bases: Vec::new(),
            elements: Vec::new(),
            joints: Vec::new(),
        }
    }

    /// Reads a model from JSON text.
    ///
    /// Only the syntax and the field types are checked here; call
    /// [`Model::assemble`](crate::Model::assemble) or
    /// [`Model::validate`](crate::Model::validate) for the physics.
    ///
    /// Every name (of the model, bodies, bases, elements, and the names that
    /// elements and `moves_with` refer to) is put in Unicode normalization
    /// form C, so that names typed with composed or decomposed accents are one
    /// name.
    pub fn from_json(text: &str) -> Result<Model> {
        let mut model: Model = serde_json::from_str(text).map_err(|e| Error::Json {
            line: e.line(),
            column: e.column(),
            message: strip_position(&e.to_string()),
        })?;
        model.normalize_names();
        Ok(model)
    }

    /// Puts every name in Unicode normalization form C (see [`Model::from_json`]).
    pub fn normalize_names(&mut self) {
        fn nfc(s: &mut String) {
            if !unicode_normalization::is_nfc(s) {
                *s = s.nfc().collect();
            }
        }
        nfc(&mut self.name);
        for b in &mut self.bodies {
            nfc(&mut b.name);
        }
        for b in &mut self.bases {
            nfc(&mut b.name);
            if let Some(m) = &mut b.moves_with {
                nfc(m);
            }
        }
        for e in &mut self.elements {
            nfc(&mut e.name);
            for end in &mut e.between {
                match end {
                    Endpoint::Named(n) => nfc(n),
                    Endpoint::Point(p) => nfc(&mut p.body),
                }
            }
        }
    }

    /// The model as pretty-printed JSON (round-trips exactly through
    /// [`Model::from_json`]).
    pub fn to_json(&self) -> String {
        // Serializing plain structs of strings and finite or non-finite f64 cannot
        // fail except for non-finite floats, which serde_json writes as null.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The body named `name`.
    pub fn body(&self, name: &str) -> Option<&Body> {
        self.bodies.iter().find(|b| b.name == name)
    }

    /// The element named `name`.
    pub fn element(&self, name: &str) -> Option<&Element> {
        self.elements.iter().find(|e| e.name == name)
    }

    /// The joint named `name`.
    pub fn joint(&self, name: &str) -> Option<&Joint> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// The base named `name`.
    pub fn base(&self, name: &str) -> Option<&Base> {
        self.bases.iter().find(|b| b.name == name)
    }

    /// Total mass of all bodies (kg).
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }
}

/// serde_json appends " at line L column C"; the variant carries those apart.
fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_owned(),
        None => msg.to_owned(),
    }
}
