//! Vehicle descriptions (half car with seats, quarter car) and the
//! `wbv_mdof::Model`s built from them.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use wbv_mdof::{
    Base, Body, Coefficients, Dof, Element, Endpoint, Joint, JointForce, Model, Mounting,
    SliderAxis,
};

use crate::error::{BadValue, Error, Result, finite, non_negative, positive};

/// Name of the sprung body (DoFs `body.z`, `body.pitch`).
pub const BODY: &str = "body";
/// Name of the front axle body (DoF `front_axle.z`).
pub const FRONT_AXLE: &str = "front_axle";
/// Name of the rear axle body (DoF `rear_axle.z`).
pub const REAR_AXLE: &str = "rear_axle";
/// Name of the road base under the front tyre (input `front_road.z`).
pub const FRONT_ROAD: &str = "front_road";
/// Name of the road base under the rear tyre (input `rear_road.z`).
pub const REAR_ROAD: &str = "rear_road";
/// Name of the quarter car's axle body.
pub const AXLE: &str = "axle";
/// Name of the quarter car's road base.
pub const ROAD: &str = "road";
/// Name of the base every occupant model sits on.
pub const SEAT_BASE: &str = "seat";
/// Name of a one-DoF occupant's slider joint along the seat line (prefixed
/// `"<seat>."` in the vehicle model, e.g. `passenger1.seat_line`).
pub const SEAT_LINE: &str = "seat_line";
/// Standard gravity (m/s²), for the static preload.
pub const GRAVITY: f64 = 9.806_65;

/// A linear spring and viscous damper in parallel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringDamper {
    /// Stiffness (N/m).
    pub k: f64,
    /// Damping (N·s/m).
    #[serde(default)]
    pub c: f64,
}

/// The sprung body of a half car.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SprungBody {
    /// Sprung mass (kg).
    pub mass: f64,
    /// Pitch moment of inertia about the centre of gravity (kg·m²).
    pub pitch_inertia: f64,
}

/// An axle: unsprung mass, suspension to the body, tyre to the road.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axle {
    /// Position along the body from its centre of gravity (m), front positive:
    /// `+a` for the front axle, `−b` for the rear.
    pub x: f64,
    /// Unsprung mass (kg).
    pub mass: f64,
    /// Suspension between the body point above the axle and the axle.
    pub suspension: SpringDamper,
    /// Tyre between the axle and the road.
    pub tyre: SpringDamper,
}

/// A seat–passenger unit: a mass on a seat spring and damper, as in the
/// speed-hump thesis (§3.1). The mass slides along the seat line relative to
/// the seat point (a slider joint, the thesis's translational joint "acting as
/// a seat belt"), against the spring–damper along that line, and moves with
/// the vehicle across it; upright, the line is vertical.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeatedMass {
    /// Passenger (and seat) mass (kg).
    pub mass: f64,
    /// Seat stiffness (N/m).
    pub k: f64,
    /// Seat damping (N·s/m).
    #[serde(default)]
    pub c: f64,
}

/// Who sits on a seat.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Occupant {
    /// A one-DoF seat–passenger unit; the ride reports the acceleration of its
    /// mass (what the speed-hump thesis feeds to ISO 2631-5).
    Sdof(SeatedMass),
    /// Any human model with a base named `seat`; every independent base of it
    /// (`seat`, a `floor` for the feet, ...) is fixed to the seat point, and
    /// bases that move with them follow. The ride reports the seat-point
    /// motion, the input at the seat pad.
    Model(Model),
}

impl Occupant {
    /// The occupant as a stand-alone model on a base named `seat`. An
    /// [`Occupant::Sdof`] becomes body `mass` (DoFs `mass.z` along the seat
    /// line and `mass.x` across it) on element `cushion` along the line, with
    /// the slider joint [`SEAT_LINE`] from the seat to the mass; the joint
    /// leaves one DoF, `mass.z`.
    pub fn model(&self) -> Model {
        match self {
            Occupant::Sdof(s) => {
                let mut m = Model::new("seat-passenger unit (1 DoF)");
                m.source = "the speed-hump thesis, Fig. 3.1: mass on seat spring and damper, \
                     translational joint along the seat line"
                    .to_owned();
                m.bodies.push(Body::new("mass", s.mass, &[Dof::X, Dof::Z]));
                m.bases.push(Base::new(SEAT_BASE));
                m.elements.push(Element::spring_damper(
                    "cushion",
                    "mass",
                    SEAT_BASE,
                    Coefficients { k: s.k, c: s.c },
                ));
                m.joints.push(Joint::slider(
                    SEAT_LINE,
                    SEAT_BASE,
                    "mass",
                    SliderAxis::default(),
                ));
                m
            }
            Occupant::Model(m) => m.clone(),
        }
    }
}

/// A seat: a named point on the sprung body, optionally with an occupant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Seat {
    /// Unique name; the occupant's items are prefixed `"<name>."`.
    pub name: String,
    /// Position along the body from its centre of gravity (m), front positive.
    pub x: f64,
    /// Inclination of the seat (and its occupant) from vertical toward +x (degrees).
    #[serde(default)]
    pub incline_deg: f64,
    /// The occupant; none leaves an empty seat whose point motion is reported.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub occupant: Option<Occupant>,
}

impl Seat {
    /// The prefix of the occupant's names: `"<seat>."`.
    pub fn prefix(&self) -> String {
        format!("{}.", self.name)
    }
}

/// A half car (body bounce and pitch, front and rear axle) with seats: the
/// vehicle file of `fixtures/vehicles/`.
///
/// JSON form (SI units, degrees):
/// ```json
/// {"name": "bus", "body": {"mass": 11900, "pitch_inertia": 50000},
///  "front_axle": {"x": 3.12, "mass": 745,
///                 "suspension": {"k": 350000, "c": 800000}, "tyre": {"k": 2000000, "c": 300}},
///  "rear_axle":  {"x": -2.53, "mass": 1355,
///                 "suspension": {"k": 811250, "c": 91265}, "tyre": {"k": 4000000, "c": 600}},
///  "seats": [{"name": "passenger1", "x": -0.10,
///             "occupant": {"sdof": {"mass": 80, "k": 950000, "c": 200}}}]}
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// Human-readable name.
    pub name: String,
    /// Where the parameters come from.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub source: String,
    /// Free-text remarks (assumptions, choices).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub notes: String,
    /// The sprung body.
    pub body: SprungBody,
    /// The front axle (`x > 0`).
    pub front_axle: Axle,
    /// The rear axle (`x <` front axle `x`).
    pub rear_axle: Axle,
    /// The seats.
    #[serde(default)]
    pub seats: Vec<Seat>,
}

impl Vehicle {
    /// Reads a vehicle from JSON text and validates it.
    ///
    /// # Errors
    /// [`Error::Json`] for malformed text, else as [`Vehicle::validate`].
    pub fn from_json(text: &str) -> Result<Vehicle> {
        let v: Vehicle = serde_json::from_str(text).map_err(|e| Error::Json((&e).into()))?;
        v.validate()?;
        Ok(v)
    }

    /// The vehicle as pretty-printed JSON.
    pub fn to_json(&self) -> String {
        // Plain structs of strings and numbers always serialize.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Checks ranges: positive masses, inertia and stiffnesses, non-negative
    /// damping, finite positions with the front axle ahead of the rear, unique
    /// seat names.
    ///
    /// # Errors
    /// [`Error::BadValue`] naming the item and field, [`Error::DuplicateSeat`].
    pub fn validate(&self) -> Result<()> {
        positive(|| "body".into(), "mass", self.body.mass)?;
        positive(|| "body".into(), "pitch_inertia", self.body.pitch_inertia)?;
        for (name, a) in [
            ("front_axle", &self.front_axle),
            ("rear_axle", &self.rear_axle),
        ] {
            finite(|| name.into(), "x", a.x)?;
            positive(|| name.into(), "mass", a.mass)?;
            positive(|| format!("{name} suspension"), "k", a.suspension.k)?;
            non_negative(|| format!("{name} suspension"), "c", a.suspension.c)?;
            positive(|| format!("{name} tyre"), "k", a.tyre.k)?;
            non_negative(|| format!("{name} tyre"), "c", a.tyre.c)?;
        }
        if self.front_axle.x <= self.rear_axle.x {
            return Err(BadValue {
                item: "front_axle".into(),
                field: "x",
                expected: "must be ahead of (greater than) the rear axle x",
                value: self.front_axle.x,
            }
            .into());
        }
        for (i, s) in self.seats.iter().enumerate() {
            if self.seats[..i].iter().any(|o| o.name == s.name) {
                return Err(Error::DuplicateSeat {
                    vehicle: self.name.clone(),
                    name: s.name.clone(),
                });
            }
            let item = || format!("seat `{}`", s.name);
            finite(item, "x", s.x)?;
            finite(item, "incline_deg", s.incline_deg)?;
            if let Some(Occupant::Sdof(m)) = &s.occupant {
                positive(item, "occupant mass", m.mass)?;
                positive(item, "occupant k", m.k)?;
                non_negative(item, "occupant c", m.c)?;
            }
        }
        Ok(())
    }

    /// Distance between the axles (m).
    pub fn wheelbase(&self) -> f64 {
        self.front_axle.x - self.rear_axle.x
    }

    /// The seat named `name`.
    pub fn seat(&self, name: &str) -> Option<&Seat> {
        self.seats.iter().find(|s| s.name == name)
    }

    /// The same vehicle with `occupant` on every seat.
    pub fn with_occupant_on_every_seat(&self, occupant: &Occupant) -> Vehicle {
        let mut v = self.clone();
        for s in &mut v.seats {
            s.occupant = Some(occupant.clone());
        }
        v
    }

    /// The same vehicle with every seat inclined by `incline_deg` degrees.
    pub fn with_seat_incline(&self, incline_deg: f64) -> Vehicle {
        let mut v = self.clone();
        for s in &mut v.seats {
            s.incline_deg = incline_deg;
        }
        v
    }

    /// The bare half car (4 DoF: `body.z`, `body.pitch`, `front_axle.z`,
    /// `rear_axle.z`; inputs `front_road.z`, `rear_road.z`), without occupants.
    ///
    /// Suspension elements join the body point above each axle (lever arm
    /// `x`, so it moves by `z + x·θ`) to the axle; tyres join the axle to its
    /// road base.
    ///
    /// # Errors
    /// As [`Vehicle::validate`].
    pub fn half_car_model(&self) -> Result<Model> {
        self.validate()?;
        let mut m = Model::new(&self.name);
        m.source.clone_from(&self.source);
        m.notes = "half car; x from the body's centre of gravity, front positive; pitch \
                   positive when the front rises; linearized about static equilibrium"
            .to_owned();
        m.bodies
            .push(Body::new(BODY, self.body.mass, &[Dof::Z]).with_pitch(self.body.pitch_inertia));
        for (axle, road, a, tag) in [
            (FRONT_AXLE, FRONT_ROAD, &self.front_axle, "front"),
            (REAR_AXLE, REAR_ROAD, &self.rear_axle, "rear"),
        ] {
            m.bodies.push(Body::new(axle, a.mass, &[Dof::Z]));
            m.bases.push(Base::new(road));
            m.elements.push(Element::spring_damper(
                &format!("{tag}_suspension"),
                axle,
                Endpoint::at(BODY, a.x, 0.0),
                Coefficients {
                    k: a.suspension.k,
                    c: a.suspension.c,
                },
            ));
            m.elements.push(Element::spring_damper(
                &format!("{tag}_tyre"),
                road,
                axle,
                Coefficients {
                    k: a.tyre.k,
                    c: a.tyre.c,
                },
            ));
        }
        Ok(m)
    }

    /// The half car with every seat's occupant mounted on its seat point
    /// (`Endpoint::at("body", x, 0)`, inclined by the seat's `incline_deg`),
    /// names prefixed `"<seat>."`.
    ///
    /// # Errors
    /// As [`Vehicle::validate`]; [`Error::Occupant`] when an occupant has no
    /// `seat` base or cannot be mounted.
    pub fn model(&self) -> Result<Model> {
        let mut m = self.half_car_model()?;
        for seat in &self.seats {
            if let Some(occ) = &seat.occupant {
                m = mount_occupant(&m, seat, occ)?;
            }
        }
        m.name = format!("{} with occupants", self.name);
        Ok(m)
    }
}

/// Mounts `occ` on `seat` of the half car `host`.
fn mount_occupant(host: &Model, seat: &Seat, occ: &Occupant) -> Result<Model> {
    let guest = occ.model();
    if guest.base(SEAT_BASE).is_none() {
        return Err(Error::NoSeatBase {
            seat: seat.name.clone(),
            model: guest.name.clone(),
        });
    }
    let point = Endpoint::at(BODY, seat.x, 0.0);
    // Every independent base of the occupant (seat, floor, footrest) rides on
    // the vehicle at the seat point; bases that move with them follow.
    let attach = guest
        .bases
        .iter()
        .filter(|b| b.moves_with.is_none())
        .map(|b| (b.name.clone(), point.clone()))
        .collect();
    let mounting = Mounting {
        prefix: seat.prefix(),
        attach,
        incline_deg: seat.incline_deg,
    };
    host.mount(&guest, &mounting)
        .map_err(|source| Error::Occupant {
            seat: seat.name.clone(),
            source,
        })
}

/// A quarter car: sprung mass on a suspension over an unsprung mass on a tyre.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuarterCar {
    /// Sprung mass (kg).
    pub sprung_mass: f64,
    /// Unsprung (wheel and axle) mass (kg).
    pub unsprung_mass: f64,
    /// Suspension between sprung and unsprung mass.
    pub suspension: SpringDamper,
    /// Tyre between unsprung mass and road.
    pub tyre: SpringDamper,
}

impl QuarterCar {
    /// The quarter car as a model: bodies `body` (DoF `body.z`) and `axle`
    /// (`axle.z`), base `road`, elements `suspension` and `tyre`.
    ///
    /// # Errors
    /// [`Error::BadValue`] for non-positive masses or stiffnesses, negative damping.
    pub fn model(&self) -> Result<Model> {
        positive(|| "quarter car".into(), "sprung_mass", self.sprung_mass)?;
        positive(|| "quarter car".into(), "unsprung_mass", self.unsprung_mass)?;
        for (n, sd) in [("suspension", self.suspension), ("tyre", self.tyre)] {
            positive(|| format!("quarter car {n}"), "k", sd.k)?;
            non_negative(|| format!("quarter car {n}"), "c", sd.c)?;
        }
        let mut m = Model::new("quarter car");
        m.bodies.push(Body::new(BODY, self.sprung_mass, &[Dof::Z]));
        m.bodies
            .push(Body::new(AXLE, self.unsprung_mass, &[Dof::Z]));
        m.bases.push(Base::new(ROAD));
        m.elements.push(Element::spring_damper(
            "suspension",
            BODY,
            AXLE,
            Coefficients {
                k: self.suspension.k,
                c: self.suspension.c,
            },
        ));
        m.elements.push(Element::spring_damper(
            "tyre",
            AXLE,
            ROAD,
            Coefficients {
                k: self.tyre.k,
                c: self.tyre.c,
            },
        ));
        Ok(m)
    }
}

/// The static state of a model under gravity with its bases at rest.
///
/// The assembled systems are linear about this state: gravity preloads the
/// springs by a constant amount, which drops out of the equations of motion
/// for displacements measured from it. Ride results are therefore independent
/// of gravity; this state gives the preload (sag, spring and joint forces) on
/// demand.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticState {
    /// DoF labels (full coordinates, joint slaves included), in the order of
    /// `deflection`.
    pub dof_labels: Vec<String>,
    /// Static displacement of each DoF from the unloaded geometry (m or rad).
    pub deflection: DVector<f64>,
    /// Force each base exerts on the system along its motion with the DoFs at
    /// `deflection` (N): `−Kbᵀ q` (the tyre loads of a vehicle).
    pub base_forces: Vec<(String, f64)>,
    /// Each joint's static force on its follower (its share of the weight).
    pub joint_forces: Vec<(String, JointForce)>,
}

/// The static state of `model` under gravity [`GRAVITY`]: each body's weight
/// projected on its DoF axes (`−m g cos α` on z, `m g sin α` on x for a body
/// inclined by α; none on pitch, the reference point being the centre of
/// gravity), solved with the joints held.
///
/// # Errors
/// [`Error::Model`] when the model does not assemble.
pub fn static_state(model: &Model) -> Result<StaticState> {
    let asm = model.assembly()?;
    let (q, forces) = asm.static_state(GRAVITY)?;
    let fb = -(asm.full_input_stiffness().transpose() * &q);
    Ok(StaticState {
        dof_labels: asm.full_dof_labels().to_vec(),
        deflection: q,
        base_forces: asm
            .system()
            .base_labels()
            .iter()
            .cloned()
            .zip(fb.iter().copied())
            .collect(),
        joint_forces: asm.joint_names().iter().cloned().zip(forces).collect(),
    })
}
