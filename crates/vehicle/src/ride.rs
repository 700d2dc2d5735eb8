//! The ride: a vehicle with occupants over a road at a speed, giving each
//! seat's acceleration history and its ISO 2631-1 and ISO 2631-5 figures.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use wbv_iso2631::{
    Exposure, RecordExtension, Risk, Sex, Weighting, evaluate, sed_2004, spine_2018,
};
use wbv_mdof::System;
use wbv_solver::{BaseMotion, BaseSeries, simulate};

use crate::error::{BadValue, Error, Result, positive};
use crate::road::{Road, RoadClass, RoadProfile};
use crate::vehicle::{BODY, FRONT_ROAD, Occupant, REAR_ROAD, Vehicle};
use wbv_mdof::Endpoint;

/// The axes a seat's acceleration is reported in.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Frame {
    /// The occupant's own axes, turned with the seat by its inclination:
    /// z' along the inclined seat line, x' perpendicular to it (ISO 2631
    /// basicentric axes of the reclined occupant).
    #[default]
    Occupant,
    /// The vehicle's axes: x fore-aft, z vertical (how the speed-hump thesis splits the
    /// acceleration of an inclined passenger, §3.5).
    Vehicle,
}

/// The edition of ISO 2631-5 a ride's spinal dose follows.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum SpineEdition {
    /// ISO 2631-5:2004: S_e and S_ed from x and z (Annex D models).
    #[default]
    #[serde(rename = "2004")]
    Iso2004,
    /// ISO 2631-5:2018: `s_e = m_z D_z` of the record and `s_ed = S_d`, z only,
    /// male constants; no risk band, an injury probability instead.
    #[serde(rename = "2018")]
    Iso2018,
}

/// What the daily dose `s_ed` assumes about the day.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DailyExposure {
    /// The record's vibration continues for this many hours a day:
    /// `D_d = D (t_d / t_m)^(1/6)`.
    Hours(f64),
    /// This many passages a day, each giving the record's dose:
    /// `D_d = (N D⁶)^(1/6) = D N^(1/6)` (ISO 2631-5 sums the sixth powers).
    PassagesPerDay(f64),
}

impl DailyExposure {
    /// The daily duration `t_d` (h) that gives the same scaling for a record
    /// of `record_s` seconds.
    pub fn daily_hours(self, record_s: f64) -> f64 {
        match self {
            DailyExposure::Hours(h) => h,
            DailyExposure::PassagesPerDay(n) => n * record_s / 3600.0,
        }
    }

    /// What the daily dose assumes, in words.
    pub fn describe(self, record_s: f64) -> String {
        match self {
            DailyExposure::Hours(h) => format!(
                "the {record_s} s record's vibration continued for {h} h a day \
                 (dose x (t_d/t_m)^(1/6))"
            ),
            DailyExposure::PassagesPerDay(n) => format!(
                "{n} passages a day, each the dose of the {record_s} s record \
                 (dose x N^(1/6))"
            ),
        }
    }
}

/// What a ride computes: vehicle (with its occupants), road, record length
/// and rate, axes and the daily exposure for S_ed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ride {
    /// The vehicle with its seats and occupants.
    pub vehicle: Vehicle,
    /// The road.
    pub road: Road,
    /// Record length (s); the speed-hump thesis uses 8 s.
    pub duration_s: f64,
    /// Sample rate (Hz); at least 250 Hz for the Wk weighting.
    pub sample_rate_hz: f64,
    /// Axes of the reported accelerations.
    #[serde(default)]
    pub frame: Frame,
    /// What the daily dose assumes.
    pub exposure: DailyExposure,
    /// ISO 2631-5 edition of the spinal dose.
    #[serde(default)]
    pub edition: SpineEdition,
}

impl Ride {
    /// A ride of `vehicle` over `road`: 8 s at 1000 Hz, occupant axes, 8 h a
    /// day, ISO 2631-5:2004.
    pub fn new(vehicle: Vehicle, road: Road) -> Ride {
        Ride {
            vehicle,
            road,
            duration_s: 8.0,
            sample_rate_hz: 1000.0,
            frame: Frame::Occupant,
            exposure: DailyExposure::Hours(8.0),
            edition: SpineEdition::Iso2004,
        }
    }

    /// Assembles the vehicle with its occupants and prepares the road once,
    /// for runs at many speeds.
    ///
    /// # Errors
    /// Bad vehicle, occupant or road data ([`Error::BadValue`],
    /// [`Error::Occupant`], [`Error::Model`]); a non-positive duration, a
    /// sample rate below 250 Hz, or a non-positive exposure.
    pub fn prepare(&self) -> Result<PreparedRide> {
        positive(|| "ride".into(), "duration_s", self.duration_s)?;
        match self.exposure {
            DailyExposure::Hours(h) => positive(|| "ride".into(), "exposure_hours", h)?,
            DailyExposure::PassagesPerDay(n) => positive(|| "ride".into(), "passages_per_day", n)?,
        };
        let min_fs = Weighting::Wk
            .min_sample_rate_hz()
            .max(Weighting::Wd.min_sample_rate_hz());
        if !(self.sample_rate_hz.is_finite() && self.sample_rate_hz >= min_fs) {
            return Err(BadValue {
                item: "ride".into(),
                field: "sample_rate_hz",
                expected: "must be finite and at least the Wk/Wd minimum (250 Hz)",
                value: self.sample_rate_hz,
            }
            .into());
        }
        let model = self.vehicle.model()?;
        let assembly = model.assembly()?;
        let sys = assembly.system().clone();
        // The time response reports every reduced DoF; each seat's reported
        // point is a map over them (wbv-mdof's endpoint kinematics).
        let outputs: Vec<String> = sys.dof_labels().to_vec();
        let mut seats = Vec::with_capacity(self.vehicle.seats.len());
        for seat in &self.vehicle.seats {
            let point = match &seat.occupant {
                Some(Occupant::Sdof(_)) => {
                    let label = format!("{}mass", seat.prefix());
                    if assembly
                        .full_dof_labels()
                        .iter()
                        .all(|l| *l != format!("{label}.z"))
                    {
                        return Err(Error::MissingOutput {
                            what: "DoF",
                            label: format!("{label}.z"),
                        });
                    }
                    Endpoint::Named(label)
                }
                _ => Endpoint::at(BODY, seat.x, 0.0),
            };
            let [gx, gz] = assembly.point_motion(&point)?;
            if gx.bases[0]
                .iter()
                .chain(gz.bases[0].iter())
                .any(|v| *v != 0.0)
            {
                // Road bases move tyres through springs only; a seat point
                // rigidly tied to the road would need the road acceleration.
                return Err(Error::MissingOutput {
                    what: "elastic path from the road to",
                    label: gx.label,
                });
            }
            seats.push(SeatProbe {
                name: seat.name.clone(),
                incline_deg: seat.incline_deg,
                global_x: gx.dofs[0].iter().copied().collect(),
                global_z: gz.dofs[0].iter().copied().collect(),
            });
        }
        for road in [FRONT_ROAD, REAR_ROAD] {
            sys.base_index(road).ok_or_else(|| Error::MissingOutput {
                what: "input",
                label: format!("{road}.z"),
            })?;
        }
        Ok(PreparedRide {
            road: self.road.profile()?,
            road_name: road_name(&self.road),
            wheelbase: self.vehicle.wheelbase(),
            sys,
            seats,
            outputs,
            duration_s: self.duration_s,
            sample_rate_hz: self.sample_rate_hz,
            frame: self.frame,
            exposure: self.exposure,
            edition: self.edition,
        })
    }
}

fn road_name(road: &Road) -> String {
    match road {
        Road::Flat => "flat".into(),
        Road::Humps { humps } if humps.len() == 1 => match humps[0].hump {
            h if h == crate::road::Hump::seed_rounded() => "rounded-hump".into(),
            h if h == crate::road::Hump::seed_flat_platform() => "flat-platform".into(),
            _ => "hump".into(),
        },
        Road::Humps { humps } => format!("{} humps", humps.len()),
        Road::Iso8608(r) => format!("iso8608:{}:{}", r.class.letter(), r.seed),
        Road::Sampled(_) => "sampled".into(),
    }
}

#[derive(Debug, Clone, PartialEq)]
struct SeatProbe {
    name: String,
    incline_deg: f64,
    /// Model-axes x and z displacement of the reported point per reduced DoF
    /// (the same weights give its acceleration from the DoF accelerations).
    global_x: Vec<f64>,
    global_z: Vec<f64>,
}

/// A ride assembled and ready to run at any speed (see [`Ride::prepare`]).
#[derive(Debug, Clone)]
pub struct PreparedRide {
    sys: System,
    seats: Vec<SeatProbe>,
    road: RoadProfile,
    road_name: String,
    wheelbase: f64,
    outputs: Vec<String>,
    duration_s: f64,
    sample_rate_hz: f64,
    frame: Frame,
    exposure: DailyExposure,
    edition: SpineEdition,
}

/// One seat's acceleration history.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeatHistory {
    /// Seat name.
    pub seat: String,
    /// Seat inclination (degrees).
    pub incline_deg: f64,
    /// The axes of `x` and `z`.
    pub frame: Frame,
    /// Fore-aft acceleration (m/s²): x' in the occupant frame, x in the vehicle frame.
    pub x: Vec<f64>,
    /// Vertical acceleration (m/s²): z' in the occupant frame, z in the vehicle frame.
    pub z: Vec<f64>,
}

/// The histories of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RideHistories {
    /// Vehicle speed (km/h).
    pub speed_kmh: f64,
    /// Sample rate (Hz); sample i is at t = i / rate.
    pub sample_rate_hz: f64,
    /// One history per seat, in the vehicle's seat order.
    pub seats: Vec<SeatHistory>,
}

/// The exposure figures of one seat at one speed: a row of `wbv ride`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RideRow {
    /// Seat name.
    pub seat: String,
    /// Vehicle speed (km/h).
    pub speed_kmh: f64,
    /// ISO 2631-1 weighted r.m.s. of the vertical (z or z') acceleration, Wk (m/s²).
    pub a_w: f64,
    /// ISO 2631-1 vibration dose value of the vertical acceleration, Wk (m/s^1.75).
    pub vdv: f64,
    /// Daily spinal dose for the stated `exposure` (MPa): ISO 2631-5:2004
    /// `S_ed` from x and z, or the 2018 `S_d` from z.
    pub s_ed: f64,
    /// The record's own spinal dose, without the daily scaling (MPa): 2004
    /// `S_e` (`S_ed` for `t_d = t_m`), or 2018 `m_z D_z`.
    pub s_e: f64,
    /// What `s_ed` assumes about the day, in words.
    pub exposure: String,
    /// The ISO 2631-5 edition of `s_e` and `s_ed`.
    pub edition: SpineEdition,
    /// Weighted r.m.s. of the fore-aft acceleration, Wd (m/s²).
    pub a_w_x: f64,
    /// Vibration dose value of the fore-aft acceleration, Wd (m/s^1.75).
    pub vdv_x: f64,
    /// ISO 2631-5 daily acceleration dose, z (m/s²).
    pub d_zd: f64,
    /// ISO 2631-5:2004 daily acceleration dose, x (m/s²); 0 without fore-aft
    /// motion or with the 2018 edition.
    pub d_xd: f64,
    /// ISO 2631-5:2004 risk band of `s_ed`; none with the 2018 edition, which
    /// has no bands.
    pub risk: Option<Risk>,
    /// ISO 2631-5:2018 probability of a lumbar injury (male constants, 20 to
    /// 60 years of age, 240 days a year); 2018 edition only.
    pub injury_probability: Option<f64>,
    /// Seat inclination (degrees).
    pub incline_deg: f64,
    /// The road, by name (`rounded-hump`, `flat-platform`, `iso8608:C:0`, ...).
    pub road: String,
    /// The axes the accelerations were taken in.
    pub frame: Frame,
}

impl PreparedRide {
    /// The assembled system (vehicle with occupants).
    pub fn system(&self) -> &System {
        &self.sys
    }

    /// Number of samples of each record.
    pub fn n_samples(&self) -> usize {
        (self.duration_s * self.sample_rate_hz).round().max(1.0) as usize
    }

    /// Seat acceleration histories at `speed_kmh`.
    ///
    /// The road moves both tyre bases with displacement and velocity (the
    /// rear delayed by wheelbase / V); the response starts from rest at the
    /// static equilibrium.
    ///
    /// # Errors
    /// [`Error::BadValue`] for a non-positive or non-finite speed;
    /// [`Error::Numerics`] when the time response fails.
    pub fn histories(&self, speed_kmh: f64) -> Result<RideHistories> {
        positive(|| "ride".into(), "speed_kmh", speed_kmh)?;
        let v = speed_kmh / 3.6;
        let n = self.n_samples();
        let w = self
            .road
            .wheel_inputs(v, self.wheelbase, n, self.sample_rate_hz);
        let motion = BaseMotion::Displacement(vec![
            BaseSeries::new(FRONT_ROAD, w.front_displacement, w.front_velocity),
            BaseSeries::new(REAR_ROAD, w.rear_displacement, w.rear_velocity),
        ]);
        let outputs: Vec<&str> = self.outputs.iter().map(String::as_str).collect();
        let th = simulate(&self.sys, &motion, 1.0 / self.sample_rate_hz, &outputs)
            .map_err(|source| Error::TimeResponse { speed_kmh, source })?;
        let acc = &th.acceleration;
        let seats = self
            .seats
            .iter()
            .map(|s| {
                let (sa, ca) = s.incline_deg.to_radians().sin_cos();
                let along =
                    |w: &[f64], i: usize| -> f64 { w.iter().zip(acc).map(|(w, a)| w * a[i]).sum() };
                // Model-axes (x, z) acceleration of the reported point.
                let len = acc.first().map_or(0, Vec::len);
                let global: Vec<(f64, f64)> = (0..len)
                    .map(|i| (along(&s.global_x, i), along(&s.global_z, i)))
                    .collect();
                let (hx, hz): (Vec<f64>, Vec<f64>) = global
                    .into_iter()
                    .map(|(gx, gz)| match self.frame {
                        Frame::Vehicle => (gx, gz),
                        // Occupant axes: z' = (sin α, cos α), x' = (cos α, −sin α).
                        Frame::Occupant => (gx * ca - gz * sa, gx * sa + gz * ca),
                    })
                    .unzip();
                SeatHistory {
                    seat: s.name.clone(),
                    incline_deg: s.incline_deg,
                    frame: self.frame,
                    x: hx,
                    z: hz,
                }
            })
            .collect();
        Ok(RideHistories {
            speed_kmh,
            sample_rate_hz: self.sample_rate_hz,
            seats,
        })
    }

    /// One row per seat at `speed_kmh`: ISO 2631-1 a_w and VDV (Wk for z, Wd
    /// for x) and ISO 2631-5:2004 S_ed from the x and z histories.
    ///
    /// # Errors
    /// As [`PreparedRide::histories`]; [`Error::Numerics`] when a metric fails.
    pub fn run(&self, speed_kmh: f64) -> Result<Vec<RideRow>> {
        let h = self.histories(speed_kmh)?;
        h.seats
            .iter()
            .map(|s| self.row(s, speed_kmh, h.sample_rate_hz))
            .collect()
    }

    fn row(&self, s: &SeatHistory, speed_kmh: f64, fs: f64) -> Result<RideRow> {
        let metric = |source: wbv_iso2631::Error| Error::Metric {
            seat: s.seat.clone(),
            speed_kmh,
            source,
        };
        let rz = evaluate(&s.z, fs, Weighting::Wk).map_err(metric)?;
        // An identically zero fore-aft record (a one-DoF occupant in its own
        // axes) has no x figures; its dose is zero.
        let has_x = s.x.iter().any(|v| *v != 0.0);
        let (a_w_x, vdv_x) = if has_x {
            let rx = evaluate(&s.x, fs, Weighting::Wd).map_err(metric)?;
            (rx.a_w, rx.vdv)
        } else {
            (0.0, 0.0)
        };
        let record_s = s.z.len() as f64 / fs;
        let exposure = Exposure::hours(self.exposure.daily_hours(record_s));
        let spine = match self.edition {
            SpineEdition::Iso2004 => {
                let sed = sed_2004(has_x.then_some(s.x.as_slice()), None, &s.z, fs, exposure)
                    .map_err(metric)?;
                Spine {
                    s_e: sed.s_e,
                    s_ed: sed.s_ed,
                    d_zd: sed.d_zd,
                    d_xd: sed.d_xd.unwrap_or(0.0),
                    risk: Some(sed.risk),
                    injury_probability: None,
                }
            }
            SpineEdition::Iso2018 => {
                let r = spine_2018(&s.z, fs, RecordExtension::FromRest, Sex::Male, exposure)
                    .map_err(metric)?;
                // m_z of the male constants: S_d = m_z D_zd.
                let m_z = r.s_d / r.d_zd;
                Spine {
                    s_e: if r.d_zd > 0.0 { m_z * r.d_z } else { 0.0 },
                    s_ed: r.s_d,
                    d_zd: r.d_zd,
                    d_xd: 0.0,
                    risk: None,
                    injury_probability: Some(r.injury_probability),
                }
            }
        };
        Ok(RideRow {
            seat: s.seat.clone(),
            speed_kmh,
            a_w: rz.a_w,
            vdv: rz.vdv,
            s_ed: spine.s_ed,
            s_e: spine.s_e,
            exposure: self.exposure.describe(record_s),
            edition: self.edition,
            a_w_x,
            vdv_x,
            d_zd: spine.d_zd,
            d_xd: spine.d_xd,
            risk: spine.risk,
            injury_probability: spine.injury_probability,
            incline_deg: s.incline_deg,
            road: self.road_name.clone(),
            frame: s.frame,
        })
    }
}

/// The spinal figures of one row.
struct Spine {
    s_e: f64,
    s_ed: f64,
    d_zd: f64,
    d_xd: f64,
    risk: Option<Risk>,
    injury_probability: Option<f64>,
}

/// Runs `prepared` at every speed in parallel (rayon, the current thread
/// pool), calling `progress(done, total)` after each speed; rows come back
/// in speed order, seats within a speed in seat order.
///
/// # Errors
/// The first failing speed's error.
pub fn sweep_speeds<P>(
    prepared: &PreparedRide,
    speeds_kmh: &[f64],
    progress: P,
) -> Result<Vec<RideRow>>
where
    P: Fn(usize, usize) + Sync,
{
    let total = speeds_kmh.len();
    let done = AtomicUsize::new(0);
    let per_speed: Vec<Result<Vec<RideRow>>> = speeds_kmh
        .par_iter()
        .map(|&v| {
            let r = prepared.run(v);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            r
        })
        .collect();
    let mut rows = Vec::new();
    for r in per_speed {
        rows.extend(r?);
    }
    Ok(rows)
}

/// Runs `ride` over an ISO 8608 road of each class (seed `seed`, default
/// generator settings) at `speed_kmh`, in parallel, with `progress(done,
/// total)`; the `road` of each row names the class.
///
/// # Errors
/// The first failing class's error.
pub fn sweep_road_classes<P>(
    ride: &Ride,
    classes: &[RoadClass],
    seed: u64,
    speed_kmh: f64,
    progress: P,
) -> Result<Vec<RideRow>>
where
    P: Fn(usize, usize) + Sync,
{
    let total = classes.len();
    let done = AtomicUsize::new(0);
    let per_class: Vec<Result<Vec<RideRow>>> = classes
        .par_iter()
        .map(|&c| {
            let mut r = ride.clone();
            r.road = Road::Iso8608(crate::road::RandomRoad::new(c, seed));
            let out = r.prepare().and_then(|p| p.run(speed_kmh));
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            out
        })
        .collect();
    let mut rows = Vec::new();
    for r in per_class {
        rows.extend(r?);
    }
    Ok(rows)
}
