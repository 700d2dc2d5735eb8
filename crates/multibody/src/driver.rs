//! The driver of the bus-hump thesis (chapter 4): six segments (head–neck,
//! thorax, upper arm, forearm, upper leg, lower leg), five revolute joints
//! with torsional spring–dampers (neck, shoulder, elbow, hip, knee), the
//! steering-wheel grip as a sixth revolute, in the half car of the same
//! chapter; the description file is `fixtures/multibody/driver_ch4.json`.

use serde::{Deserialize, Serialize};
use serde_json::Value;
use wbv_solver::BaseSeries;
use wbv_vehicle::{BadValue, FRONT_ROAD, REAR_ROAD, Road, Vehicle};

use crate::error::{Error, Result, finite, positive};
use crate::excitation::{BaseMotion, BaseState, Excitation, RoadDrive};
use crate::integrate::{GeneralizedAlpha, History, simulate};
use crate::mechanism::{JointForce, Mechanism};
use crate::model::{
    Attach, Body, Coord, Model, Pose, SpringEnd, Torsional, VerticalSpring, Wheel, at,
};
use crate::statics::{Preload, State};

/// The five human joints, in the order they are reported.
pub const HUMAN_JOINTS: [&str; 5] = ["neck", "shoulder", "elbow", "hip", "knee"];

/// One body segment: mass, length and the mass distribution along it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segment {
    /// Mass (kg).
    pub mass: f64,
    /// Length between its joint centres (m).
    pub length: f64,
    /// Centre of mass from the proximal joint, as a fraction of the length.
    pub com_fraction: f64,
    /// Radius of gyration about the centre of mass, as a fraction of the length.
    pub gyration_fraction: f64,
    /// Where the values come from.
    pub source: String,
}

/// The six segments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segments {
    /// Head and neck, proximal end at C7.
    pub head_neck: Segment,
    /// Thorax with the whole spine and pelvis, proximal end at the hip.
    pub thorax: Segment,
    /// Upper arm, proximal end at the shoulder.
    pub upper_arm: Segment,
    /// Forearm (hand included), proximal end at the elbow.
    pub forearm: Segment,
    /// Upper leg, proximal end at the hip.
    pub upper_leg: Segment,
    /// Lower leg (foot included), proximal end at the knee.
    pub lower_leg: Segment,
}

/// Segment directions (proximal → distal joint) in degrees from the upward
/// vertical, forward positive. The lower leg follows from the ankle height.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Posture {
    /// Thorax line hip → C7 (negative: reclined rearward).
    pub thorax_deg: f64,
    /// Head–neck line C7 → vertex.
    pub head_neck_deg: f64,
    /// Upper arm shoulder → elbow.
    pub upper_arm_deg: f64,
    /// Forearm elbow → wrist.
    pub forearm_deg: f64,
    /// Upper leg hip → knee.
    pub upper_leg_deg: f64,
    /// H-point (hip centre) height above the sprung body's centre of gravity (m).
    pub h_point_height: f64,
    /// H-point height above the floor (m).
    pub h_point_above_floor: f64,
    /// Ankle centre height above the floor (m).
    pub ankle_above_floor: f64,
    /// Shoulder centre below C7 along the thorax line (m).
    pub shoulder_below_c7: f64,
    /// Where the values come from.
    pub source: String,
}

/// A torsional spring–damper of a joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpring {
    /// Stiffness (N·m/rad).
    pub k: f64,
    /// Damping (N·m·s/rad).
    pub c: f64,
    /// Where the values come from.
    pub source: String,
}

/// The torsional spring–dampers of the five joints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSprings {
    /// Head–neck to thorax.
    pub neck: JointSpring,
    /// Upper arm to thorax.
    pub shoulder: JointSpring,
    /// Forearm to upper arm.
    pub elbow: JointSpring,
    /// Upper leg to thorax.
    pub hip: JointSpring,
    /// Lower leg to upper leg.
    pub knee: JointSpring,
}

/// How the driver is attached to the rigid seat and floor (the source does
/// not say).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Attachment {
    /// Thorax (pelvis) welded to the seat; the legs hang from the hip.
    H1,
    /// Upper leg welded to the seat; the thorax turns about the hip; the
    /// lower leg hangs.
    H2,
    /// Thorax pinned to the seat at the hip centre (H-point); ankle pinned
    /// to the floor.
    H3,
}

/// Whether the limb segments carry one side's mass (as printed) or both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Limbs {
    /// One side: the printed masses.
    OneSide,
    /// Both sides lumped in the planar segment: twice the printed limb masses.
    BothSides,
}

/// How the vehicle moves the driver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Drive {
    /// The bus body and axles, suspensions and tyres are bodies and
    /// elements of the same model (the driver loads the bus).
    #[default]
    Coupled,
    /// The seat, floor and wheel points move as the body of the linear ride
    /// without the driver (wbv-vehicle), prescribed.
    Prescribed,
}

/// A named variant: a JSON merge patch (RFC 7386) on the description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    /// Name (`H1`, `damping_7.24`).
    pub name: String,
    /// What it changes and why.
    pub description: String,
    /// The fields it replaces.
    pub patch: Value,
}

/// The driver in the bus: the description file of `wbv multibody`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Driver {
    /// Human-readable name.
    pub name: String,
    /// Where the values come from.
    pub source: String,
    /// The assumptions taken where the source is silent.
    #[serde(default)]
    pub assumptions: Vec<String>,
    /// The vehicle (half car) with the driver's seat.
    pub vehicle: Vehicle,
    /// The seat the H-point is at (its `x`).
    pub seat: String,
    /// The segments.
    pub segments: Segments,
    /// The posture in the assembled state.
    pub posture: Posture,
    /// The joints' torsional spring–dampers.
    pub joints: JointSprings,
    /// Seat and floor attachment.
    pub attachment: Attachment,
    /// One-side or both-sides limb masses.
    pub limbs: Limbs,
    /// Static equilibrium policy.
    pub preload: Preload,
    /// Time the front wheel reaches the hump (s).
    pub hump_start_s: f64,
    /// Record length (s).
    pub duration_s: f64,
    /// The time integrator.
    pub integrator: GeneralizedAlpha,
    /// Named variants for sensitivity runs.
    #[serde(default)]
    pub variants: Vec<Variant>,
}

/// The result of one driver run.
#[derive(Debug, Clone, PartialEq)]
pub struct DriverRun {
    /// The joint-force histories (every enabled joint, attachments included).
    pub history: History,
    /// The static force of every enabled joint, from the equilibrium.
    pub static_forces: Vec<(String, JointForce)>,
    /// Torsional preloads (N·m) by joint.
    pub preloads: Vec<(String, f64)>,
}

impl DriverRun {
    /// The series of joint `name`, if enabled.
    pub fn joint(&self, name: &str) -> Option<&crate::integrate::JointSeries> {
        self.history.joints.iter().find(|j| j.joint == name)
    }

    /// The static force of joint `name`.
    pub fn static_force(&self, name: &str) -> Option<JointForce> {
        self.static_forces
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, f)| *f)
    }
}

fn json_error(e: &serde_json::Error) -> Error {
    Error::Json(e.into())
}

fn merge(target: &mut Value, patch: &Value) {
    match (target, patch) {
        (Value::Object(t), Value::Object(p)) => {
            for (k, v) in p {
                if v.is_null() {
                    t.remove(k);
                } else {
                    merge(t.entry(k.clone()).or_insert(Value::Null), v);
                }
            }
        }
        (t, p) => *t = p.clone(),
    }
}

fn unit(deg: f64) -> [f64; 2] {
    let r = deg.to_radians();
    [r.sin(), r.cos()]
}

fn add(p: [f64; 2], s: f64, u: [f64; 2]) -> [f64; 2] {
    [p[0] + s * u[0], p[1] + s * u[1]]
}

/// Name of the sprung body in the coupled model.
pub const BUS: &str = "body";

impl Driver {
    /// Reads a description from JSON text and validates it.
    ///
    /// # Errors
    /// [`Error::Json`] for malformed text; else as [`Driver::validate`].
    pub fn from_json(text: &str) -> Result<Driver> {
        let d: Driver = serde_json::from_str(text).map_err(|e| json_error(&e))?;
        d.validate()?;
        Ok(d)
    }

    /// The description with variant `name` applied (its own variant list kept).
    ///
    /// # Errors
    /// [`Error::BadName`] for an unknown variant; [`Error::Json`] when the
    /// patched description is not valid; else as [`Driver::validate`].
    pub fn variant(&self, name: &str) -> Result<Driver> {
        let v = self
            .variants
            .iter()
            .find(|v| v.name == name)
            .ok_or_else(|| Error::BadName {
                item: format!("variant `{name}`"),
                message: format!(
                    "no such variant; the description has {}",
                    self.variants
                        .iter()
                        .map(|v| v.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })?;
        let mut value = serde_json::to_value(self).map_err(|e| json_error(&e))?;
        merge(&mut value, &v.patch);
        let d: Driver = serde_json::from_value(value).map_err(|e| json_error(&e))?;
        d.validate()?;
        Ok(d)
    }

    /// Checks ranges: positive masses, lengths, fractions in (0, 1), a
    /// reachable ankle, non-negative joint values, the seat present.
    ///
    /// # Errors
    /// [`Error::BadValue`], [`Error::BadName`], or the vehicle's errors.
    pub fn validate(&self) -> Result<()> {
        self.vehicle.validate()?;
        if self.vehicle.seat(&self.seat).is_none() {
            return Err(Error::BadName {
                item: format!("driver `{}`", self.name),
                message: format!("the vehicle has no seat `{}`", self.seat),
            });
        }
        for (name, s) in self.segment_list() {
            let item = || format!("segment `{name}`");
            positive(item, "mass", s.mass)?;
            positive(item, "length", s.length)?;
            for (field, f) in [
                ("com_fraction", s.com_fraction),
                ("gyration_fraction", s.gyration_fraction),
            ] {
                if !(f.is_finite() && f > 0.0 && f < 1.0) {
                    return Err(BadValue {
                        item: item(),
                        field,
                        expected: "must be between 0 and 1",
                        value: f,
                    }
                    .into());
                }
            }
        }
        let p = &self.posture;
        for (field, v) in [
            ("thorax_deg", p.thorax_deg),
            ("head_neck_deg", p.head_neck_deg),
            ("upper_arm_deg", p.upper_arm_deg),
            ("forearm_deg", p.forearm_deg),
            ("upper_leg_deg", p.upper_leg_deg),
            ("h_point_height", p.h_point_height),
            ("h_point_above_floor", p.h_point_above_floor),
            ("ankle_above_floor", p.ankle_above_floor),
            ("shoulder_below_c7", p.shoulder_below_c7),
        ] {
            finite(|| "posture".into(), field, v)?;
        }
        for (name, j) in self.joint_list() {
            let item = || format!("joint `{name}`");
            crate::error::non_negative(item, "k", j.k)?;
            crate::error::non_negative(item, "c", j.c)?;
        }
        finite(|| "driver".into(), "hump_start_s", self.hump_start_s)?;
        positive(|| "driver".into(), "duration_s", self.duration_s)?;
        let knee = self.geometry().knee;
        let drop = self.ankle_z() - knee[1];
        if drop.abs() >= self.segments.lower_leg.length {
            return Err(BadValue {
                item: "posture".into(),
                field: "ankle_above_floor",
                expected: "must leave the ankle within a lower-leg length of the knee",
                value: p.ankle_above_floor,
            }
            .into());
        }
        Ok(())
    }

    fn segment_list(&self) -> [(&'static str, &Segment); 6] {
        let s = &self.segments;
        [
            ("head_neck", &s.head_neck),
            ("thorax", &s.thorax),
            ("upper_arm", &s.upper_arm),
            ("forearm", &s.forearm),
            ("upper_leg", &s.upper_leg),
            ("lower_leg", &s.lower_leg),
        ]
    }

    fn joint_list(&self) -> [(&'static str, &JointSpring); 5] {
        let j = &self.joints;
        [
            ("neck", &j.neck),
            ("shoulder", &j.shoulder),
            ("elbow", &j.elbow),
            ("hip", &j.hip),
            ("knee", &j.knee),
        ]
    }

    fn seat_x(&self) -> f64 {
        self.vehicle.seat(&self.seat).map_or(0.0, |s| s.x)
    }

    fn ankle_z(&self) -> f64 {
        let p = &self.posture;
        p.h_point_height - p.h_point_above_floor + p.ankle_above_floor
    }

    /// Joint centres in the vehicle frame (from the sprung body's centre of
    /// gravity, m) in the assembled posture.
    pub fn geometry(&self) -> Geometry {
        let p = &self.posture;
        let s = &self.segments;
        let hip = [self.seat_x(), p.h_point_height];
        let c7 = add(hip, s.thorax.length, unit(p.thorax_deg));
        let shoulder = add(
            hip,
            s.thorax.length - p.shoulder_below_c7,
            unit(p.thorax_deg),
        );
        let vertex = add(c7, s.head_neck.length, unit(p.head_neck_deg));
        let elbow = add(shoulder, s.upper_arm.length, unit(p.upper_arm_deg));
        let wrist = add(elbow, s.forearm.length, unit(p.forearm_deg));
        let knee = add(hip, s.upper_leg.length, unit(p.upper_leg_deg));
        let dz = self.ankle_z() - knee[1];
        let l = s.lower_leg.length;
        let dx = (l * l - dz * dz).max(0.0).sqrt();
        let ankle = [knee[0] + dx, knee[1] + dz];
        Geometry {
            hip,
            c7,
            shoulder,
            vertex,
            elbow,
            wrist,
            knee,
            ankle,
        }
    }

    /// The multibody model, the grip enabled or not, driven as `drive`.
    pub fn model(&self, grip: bool, drive: Drive) -> Model {
        let g = self.geometry();
        let s = &self.segments;
        let limb = match self.limbs {
            Limbs::OneSide => 1.0,
            Limbs::BothSides => 2.0,
        };
        let mut m = Model::new(&self.name);
        let mut segment = |name: &str,
                           seg: &Segment,
                           factor: f64,
                           prox: [f64; 2],
                           dist: [f64; 2],
                           markers: &[(&str, [f64; 2])]| {
            let com = [
                prox[0] + seg.com_fraction * (dist[0] - prox[0]),
                prox[1] + seg.com_fraction * (dist[1] - prox[1]),
            ];
            let r = seg.gyration_fraction * seg.length;
            let mass = factor * seg.mass;
            let mut b = Body::new(
                name,
                mass,
                mass * r * r,
                Pose {
                    x: com[0],
                    z: com[1],
                    phi_deg: 0.0,
                },
            );
            for (mk, p) in markers {
                b = b.with_marker(mk, [p[0] - com[0], p[1] - com[1]]);
            }
            m.bodies.push(b);
        };
        segment(
            "head_neck",
            &s.head_neck,
            1.0,
            g.c7,
            g.vertex,
            &[("c7", g.c7)],
        );
        segment(
            "thorax",
            &s.thorax,
            1.0,
            g.hip,
            g.c7,
            &[("hip", g.hip), ("c7", g.c7), ("shoulder", g.shoulder)],
        );
        segment(
            "upper_arm",
            &s.upper_arm,
            limb,
            g.shoulder,
            g.elbow,
            &[("shoulder", g.shoulder), ("elbow", g.elbow)],
        );
        segment(
            "forearm",
            &s.forearm,
            limb,
            g.elbow,
            g.wrist,
            &[("elbow", g.elbow), ("wrist", g.wrist)],
        );
        segment(
            "upper_leg",
            &s.upper_leg,
            limb,
            g.hip,
            g.knee,
            &[("hip", g.hip), ("knee", g.knee)],
        );
        segment(
            "lower_leg",
            &s.lower_leg,
            limb,
            g.knee,
            g.ankle,
            &[("knee", g.knee), ("ankle", g.ankle)],
        );
        let bus_point = |marker: &str, p: [f64; 2]| match drive {
            Drive::Coupled => at(BUS, marker),
            Drive::Prescribed => Attach::Base { base: p },
        };
        if drive == Drive::Coupled {
            let v = &self.vehicle;
            m.bodies.push(
                Body::new(BUS, v.body.mass, v.body.pitch_inertia, Pose::default())
                    .with_free(&[Coord::Z, Coord::Phi])
                    .with_marker("h_point", g.hip)
                    .with_marker("ankle", g.ankle)
                    .with_marker("wheel", g.wrist),
            );
            for (name, axle, wheel) in [
                ("front", &v.front_axle, Wheel::Front),
                ("rear", &v.rear_axle, Wheel::Rear),
            ] {
                let body = format!("{name}_axle");
                m.bodies.push(
                    Body::new(
                        &body,
                        axle.mass,
                        0.0,
                        Pose {
                            x: axle.x,
                            z: 0.0,
                            phi_deg: 0.0,
                        },
                    )
                    .with_free(&[Coord::Z]),
                );
                m.springs.push(VerticalSpring {
                    name: format!("{name}_suspension"),
                    a: SpringEnd::Body {
                        body: BUS.into(),
                        x: axle.x,
                    },
                    b: SpringEnd::Body {
                        body: body.clone(),
                        x: 0.0,
                    },
                    k: axle.suspension.k,
                    c: axle.suspension.c,
                });
                m.springs.push(VerticalSpring {
                    name: format!("{name}_tyre"),
                    a: SpringEnd::Body { body, x: 0.0 },
                    b: SpringEnd::Road { road: wheel },
                    k: axle.tyre.k,
                    c: axle.tyre.c,
                });
            }
        }
        m.revolute("neck", "head_neck", "c7", at("thorax", "c7"));
        m.revolute(
            "shoulder",
            "upper_arm",
            "shoulder",
            at("thorax", "shoulder"),
        );
        m.revolute("elbow", "forearm", "elbow", at("upper_arm", "elbow"));
        m.revolute("hip", "upper_leg", "hip", at("thorax", "hip"));
        m.revolute("knee", "lower_leg", "knee", at("upper_leg", "knee"));
        m.revolute("grip", "forearm", "wrist", bus_point("wheel", g.wrist));
        m.set_enabled("grip", grip);
        match self.attachment {
            Attachment::H1 => m.weld("seat", "thorax", "hip", bus_point("h_point", g.hip)),
            Attachment::H2 => m.weld("seat", "upper_leg", "hip", bus_point("h_point", g.hip)),
            Attachment::H3 => {
                m.revolute("seat", "thorax", "hip", bus_point("h_point", g.hip));
                m.revolute("floor", "lower_leg", "ankle", bus_point("ankle", g.ankle));
            }
        }
        for (name, j) in self.joint_list() {
            m.torsional.push(Torsional {
                joint: name.into(),
                k: j.k,
                c: j.c,
            });
        }
        m
    }

    /// Assembles `model(grip, drive)` and finds its static equilibrium by
    /// the description's preload policy.
    ///
    /// # Errors
    /// As [`Model::assemble`], [`Mechanism::hold_posture`], [`Mechanism::sag`].
    pub fn equilibrium(&self, grip: bool, drive: Drive) -> Result<(Mechanism, State)> {
        let model = self.model(grip, drive);
        // The preloads are found with the grip released, so that both grip
        // cases start from the same static state (the grip carries nothing
        // at rest).
        let mut free = model.clone();
        free.set_enabled("grip", false);
        let mut loose = free.assemble()?;
        let state = match self.preload {
            Preload::HoldPosture => loose.hold_posture()?,
            Preload::Sag => loose.sag()?,
        };
        if !grip {
            return Ok((loose, state));
        }
        let mut tight = model.assemble()?;
        tight.preload.copy_from_slice(&loose.preload);
        let rest = Excitation::at_rest();
        let (a, lambda) = tight.accelerations(&state.q, &state.v, 0.0, &rest)?;
        let state = State {
            time_s: 0.0,
            q: state.q,
            v: state.v,
            a,
            lambda,
        };
        tight.check_stability(&state)?;
        Ok((tight, state))
    }

    /// The excitation of a run over `road` at `speed_kmh`: the road under
    /// the tyres (coupled), or the sprung body's motion from the linear ride
    /// without the driver sampled every `step_s` (prescribed).
    ///
    /// # Errors
    /// Bad road or speed; the linear ride's errors.
    pub fn excitation(
        &self,
        road: &Road,
        speed_kmh: f64,
        drive: Drive,
        duration_s: f64,
        step_s: f64,
    ) -> Result<Excitation> {
        positive(|| "run".into(), "speed_kmh", speed_kmh)?;
        let drive_road = RoadDrive {
            profile: road.profile()?,
            speed: speed_kmh / 3.6,
            wheelbase: self.vehicle.wheelbase(),
            start_s: self.hump_start_s,
        };
        match drive {
            Drive::Coupled => Ok(Excitation {
                base: BaseMotion::Fixed,
                road: Some(drive_road),
            }),
            Drive::Prescribed => {
                let n = (duration_s / step_s).round() as usize + 2;
                let road_only = Excitation {
                    base: BaseMotion::Fixed,
                    road: Some(drive_road),
                };
                let (mut fd, mut fv, mut rd, mut rv) = (
                    Vec::with_capacity(n),
                    Vec::with_capacity(n),
                    Vec::with_capacity(n),
                    Vec::with_capacity(n),
                );
                for i in 0..n {
                    let t = i as f64 * step_s;
                    let (h, v) = road_only.road(Wheel::Front, t);
                    fd.push(h);
                    fv.push(v);
                    let (h, v) = road_only.road(Wheel::Rear, t);
                    rd.push(h);
                    rv.push(v);
                }
                let mut empty = self.vehicle.clone();
                for s in &mut empty.seats {
                    s.occupant = None;
                }
                let sys = empty
                    .model()?
                    .assemble()
                    .map_err(wbv_vehicle::Error::from)?;
                let motion = wbv_solver::BaseMotion::Displacement(vec![
                    BaseSeries::new(FRONT_ROAD, fd, fv),
                    BaseSeries::new(REAR_ROAD, rd, rv),
                ]);
                let th = wbv_solver::simulate(&sys, &motion, step_s, &["body.z", "body.pitch"])?;
                let samples: Vec<BaseState> = (0..n)
                    .map(|i| {
                        [
                            th.displacement[0][i],
                            th.velocity[0][i],
                            th.acceleration[0][i],
                            th.displacement[1][i],
                            th.velocity[1][i],
                            th.acceleration[1][i],
                        ]
                    })
                    .collect();
                Ok(Excitation {
                    base: BaseMotion::Sampled { step_s, samples },
                    road: None,
                })
            }
        }
    }

    /// One run: equilibrium, then `duration_s` over `road` at `speed_kmh`,
    /// joint forces at `sample_rate_hz`.
    ///
    /// # Errors
    /// As [`Driver::equilibrium`], [`Driver::excitation`], [`simulate`].
    pub fn run(
        &self,
        road: &Road,
        speed_kmh: f64,
        grip: bool,
        drive: Drive,
        duration_s: f64,
        sample_rate_hz: f64,
    ) -> Result<DriverRun> {
        positive(|| "run".into(), "duration_s", duration_s)?;
        positive(|| "run".into(), "sample_rate_hz", sample_rate_hz)?;
        let (mech, state) = self.equilibrium(grip, drive)?;
        let dt = 1.0 / sample_rate_hz;
        let step = dt / (dt / self.integrator.step_s).ceil().max(1.0);
        let excitation = self.excitation(road, speed_kmh, drive, duration_s, step)?;
        let history = simulate(
            &mech,
            &excitation,
            &state,
            self.integrator,
            duration_s,
            sample_rate_hz,
        )?;
        let static_forces = mech
            .joint_names()
            .iter()
            .zip(mech.joint_forces(&state))
            .map(|(n, f)| ((*n).to_owned(), f))
            .collect();
        Ok(DriverRun {
            history,
            static_forces,
            preloads: mech.torsional_preloads(),
        })
    }
}

/// Joint centres of the assembled posture (m, vehicle frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Hip centre (H-point).
    pub hip: [f64; 2],
    /// C7 (neck joint).
    pub c7: [f64; 2],
    /// Shoulder centre.
    pub shoulder: [f64; 2],
    /// Head vertex.
    pub vertex: [f64; 2],
    /// Elbow centre.
    pub elbow: [f64; 2],
    /// Wrist (grip point).
    pub wrist: [f64; 2],
    /// Knee centre.
    pub knee: [f64; 2],
    /// Ankle centre.
    pub ankle: [f64; 2],
}
