//! Axis combination, daily exposure, and the guidance of ISO 2631-1 Annex B
//! (health), Annex C (comfort) and Directive 2002/44/EC.

use serde::Serialize;

use crate::error::{Error, Result};

/// Reference duration of the daily exposure A(8) (h).
pub const REFERENCE_HOURS: f64 = 8.0;

/// Multiplying factors `k` of the three axes (1), ISO 2631-1 clauses 7–8
/// (values in `fixtures/reference/limits.json`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxisFactors {
    /// Factor of the x (fore-aft) axis (1).
    pub x: f64,
    /// Factor of the y (lateral) axis (1).
    pub y: f64,
    /// Factor of the z (vertical) axis (1).
    pub z: f64,
}

impl AxisFactors {
    /// The factors `k_x, k_y, k_z` (1).
    const fn new(x: f64, y: f64, z: f64) -> AxisFactors {
        AxisFactors { x, y, z }
    }

    /// Seated, health (7.2.3): 1.4, 1.4, 1.0 with Wd, Wd, Wk.
    pub const SEATED_HEALTH: AxisFactors = AxisFactors::new(1.4, 1.4, 1.0);
    /// Seated, comfort, seat surface (8.2.2): 1, 1, 1 with Wd, Wd, Wk.
    pub const SEATED_COMFORT: AxisFactors = AxisFactors::new(1.0, 1.0, 1.0);
    /// Standing, comfort: 1, 1, 1 with Wd, Wd, Wk.
    pub const STANDING_COMFORT: AxisFactors = AxisFactors::new(1.0, 1.0, 1.0);
    /// Recumbent: 1, 1, 1 with Wd, Wd, Wk (pelvis) or Wj (head, vertical).
    pub const RECUMBENT: AxisFactors = AxisFactors::new(1.0, 1.0, 1.0);
    /// Seat back, comfort: 0.8, 0.5, 0.4 with Wc, Wd, Wd.
    pub const SEAT_BACK_COMFORT: AxisFactors = AxisFactors::new(0.8, 0.5, 0.4);
    /// Rotation on the seat, comfort (r_x, r_y, r_z): 0.63, 0.4, 0.2 with We.
    pub const ROTATIONAL_SEAT_COMFORT: AxisFactors = AxisFactors::new(0.63, 0.4, 0.2);
    /// Feet of a seated person, comfort: 0.25, 0.25, 0.4 with Wk.
    pub const FEET_SEATED_COMFORT: AxisFactors = AxisFactors::new(0.25, 0.25, 0.4);

    /// The vibration total value `a_v = √((k_x a_wx)² + (k_y a_wy)² + (k_z a_wz)²)`
    /// (m/s²) of ISO 2631-1 Eq. (10) from the three weighted r.m.s. values (m/s²).
    pub fn vector_sum(&self, a_wx: f64, a_wy: f64, a_wz: f64) -> f64 {
        let (x, y, z) = (self.x * a_wx, self.y * a_wy, self.z * a_wz);
        (x * x + y * y + z * z).sqrt()
    }

    /// The worst axis `max(k_x a_wx, k_y a_wy, k_z a_wz)` (m/s²), the value
    /// Directive 2002/44/EC Annex B takes for A(8) with [`Self::SEATED_HEALTH`].
    pub fn worst_axis(&self, a_wx: f64, a_wy: f64, a_wz: f64) -> f64 {
        (self.x * a_wx).max(self.y * a_wy).max(self.z * a_wz)
    }
}

fn check_nonnegative(parameter: &'static str, value: f64) -> Result<()> {
    check(parameter, value, value >= 0.0, "finite and not negative")
}

fn check_positive(parameter: &'static str, value: f64) -> Result<()> {
    check(parameter, value, value > 0.0, "positive and finite")
}

/// `Ok` for a finite `value` within its range (`in_range`), else an
/// [`Error::InvalidParameter`] saying what is `expected`.
fn check(
    parameter: &'static str,
    value: f64,
    in_range: bool,
    expected: &'static str,
) -> Result<()> {
    if value.is_finite() && in_range {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            parameter,
            value,
            expected,
        })
    }
}

/// Daily exposure `A(8) = a_w √(T / 8 h)` (m/s²) for a weighted r.m.s. `a_w`
/// (m/s², already multiplied by its axis factor k) lasting `hours` (h) a day.
///
/// # Errors
/// [`Error::InvalidParameter`] for a negative or non-finite value.
pub fn daily_exposure_a8(a_w: f64, hours: f64) -> Result<f64> {
    check_nonnegative("a_w", a_w)?;
    check_nonnegative("exposure hours", hours)?;
    Ok(a_w * (hours / REFERENCE_HOURS).sqrt())
}

/// VDV of a daily exposure (m/s^1.75) from a VDV measured over
/// `measured_s` (s), extrapolated to `exposure_s` (s): VDV scales as `T^¼`
/// for a stationary vibration (ISO 2631-1 6.3.2).
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-positive duration or negative VDV.
pub fn vdv_for_exposure(vdv: f64, measured_s: f64, exposure_s: f64) -> Result<f64> {
    check_nonnegative("VDV", vdv)?;
    check_positive("measured duration (s)", measured_s)?;
    check_nonnegative("exposure duration (s)", exposure_s)?;
    Ok(vdv * (exposure_s / measured_s).powf(0.25))
}

/// Where an exposure falls against the health guidance caution zone of
/// ISO 2631-1 Annex B (Figure B.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum HealthZone {
    /// Below the zone: health effects have not been clearly documented.
    Below,
    /// Within the zone: caution with respect to potential health risks.
    Within,
    /// Above the zone: health risks are likely.
    Above,
}

/// Edges of the Annex B caution zone for an 8 h r.m.s. exposure (m/s²).
pub const HEALTH_ZONE_RMS_8H: [f64; 2] = [0.45, 0.9];
/// Edges of the Annex B caution zone for the VDV of a day (m/s^1.75).
pub const HEALTH_ZONE_VDV: [f64; 2] = [8.5, 17.0];

fn zone(value: f64, edges: [f64; 2]) -> HealthZone {
    if value < edges[0] {
        HealthZone::Below
    } else if value <= edges[1] {
        HealthZone::Within
    } else {
        HealthZone::Above
    }
}

/// Annex B health guidance zone for a weighted r.m.s. `a_w` (m/s², with its
/// axis factor) lasting `hours` (h) a day. The zone edges for 8 h,
/// 0.45–0.9 m/s², move with Eq. (B.1), `a_w T^½` constant: the edges at `T` are
/// `edge · √(8 h / T)`.
///
/// # Errors
/// [`Error::InvalidParameter`] for a negative `a_w` or non-positive `hours`.
pub fn health_zone(a_w: f64, hours: f64) -> Result<HealthZone> {
    check_nonnegative("a_w", a_w)?;
    check_positive("exposure hours", hours)?;
    let a8 = a_w * (hours / REFERENCE_HOURS).sqrt();
    Ok(zone(a8, HEALTH_ZONE_RMS_8H))
}

/// Annex B health guidance zone for the VDV of a day (m/s^1.75) against the
/// VDV edges 8.5–17 m/s^1.75 (Eq. B.2).
///
/// # Errors
/// [`Error::InvalidParameter`] for a negative or non-finite VDV.
pub fn health_zone_vdv(vdv: f64) -> Result<HealthZone> {
    check_nonnegative("VDV", vdv)?;
    Ok(zone(vdv, HEALTH_ZONE_VDV))
}

/// Likely comfort reactions in public transport, ISO 2631-1 Annex C (C.2.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ComfortReaction {
    /// a_v below 0.315 m/s².
    NotUncomfortable,
    /// 0.315 to 0.63 m/s².
    ALittleUncomfortable,
    /// 0.5 to 1 m/s².
    FairlyUncomfortable,
    /// 0.8 to 1.6 m/s².
    Uncomfortable,
    /// 1.25 to 2.5 m/s².
    VeryUncomfortable,
    /// Above 2 m/s².
    ExtremelyUncomfortable,
}

impl ComfortReaction {
    /// The range of a_v (m/s²) of each reaction; the ranges overlap by design.
    pub const TABLE: [(ComfortReaction, f64, f64); 6] = [
        (ComfortReaction::NotUncomfortable, 0.0, 0.315),
        (ComfortReaction::ALittleUncomfortable, 0.315, 0.63),
        (ComfortReaction::FairlyUncomfortable, 0.5, 1.0),
        (ComfortReaction::Uncomfortable, 0.8, 1.6),
        (ComfortReaction::VeryUncomfortable, 1.25, 2.5),
        (ComfortReaction::ExtremelyUncomfortable, 2.0, f64::INFINITY),
    ];

    /// The words of Annex C: `"a little uncomfortable"`, ...
    pub fn label(self) -> &'static str {
        match self {
            ComfortReaction::NotUncomfortable => "not uncomfortable",
            ComfortReaction::ALittleUncomfortable => "a little uncomfortable",
            ComfortReaction::FairlyUncomfortable => "fairly uncomfortable",
            ComfortReaction::Uncomfortable => "uncomfortable",
            ComfortReaction::VeryUncomfortable => "very uncomfortable",
            ComfortReaction::ExtremelyUncomfortable => "extremely uncomfortable",
        }
    }
}

/// Every Annex C reaction whose range holds the total value `a_v` (m/s²); two
/// where the ranges overlap (0.5–0.63, 0.8–1, 1.25–1.6, 2–2.5 m/s²). A range
/// includes its lower edge and excludes its upper one.
///
/// # Errors
/// [`Error::InvalidParameter`] for a negative or non-finite `a_v`.
pub fn comfort_reactions(a_v: f64) -> Result<Vec<ComfortReaction>> {
    check_nonnegative("a_v", a_v)?;
    Ok(ComfortReaction::TABLE
        .iter()
        .filter(|(_, lo, hi)| a_v >= *lo && a_v < *hi)
        .map(|(r, _, _)| *r)
        .collect())
}

/// Directive 2002/44/EC, Article 3: whole-body daily exposure action value
/// A(8) (m/s²).
pub const DIRECTIVE_A8_ACTION: f64 = 0.5;
/// Directive 2002/44/EC daily exposure limit value A(8) (m/s²).
pub const DIRECTIVE_A8_LIMIT: f64 = 1.15;
/// Directive 2002/44/EC exposure action value as VDV (m/s^1.75).
pub const DIRECTIVE_VDV_ACTION: f64 = 9.1;
/// Directive 2002/44/EC exposure limit value as VDV (m/s^1.75).
pub const DIRECTIVE_VDV_LIMIT: f64 = 21.0;

/// A daily exposure against Directive 2002/44/EC.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DirectiveAssessment {
    /// Daily exposure A(8) (m/s²): worst axis with the health k factors.
    pub a8: f64,
    /// Daily VDV (m/s^1.75), if given.
    pub vdv: Option<f64>,
    /// A(8) above the action value 0.5 m/s².
    pub a8_action_exceeded: bool,
    /// A(8) above the limit value 1.15 m/s².
    pub a8_limit_exceeded: bool,
    /// VDV above the action value 9.1 m/s^1.75.
    pub vdv_action_exceeded: bool,
    /// VDV above the limit value 21 m/s^1.75.
    pub vdv_limit_exceeded: bool,
}

/// Assesses a daily exposure `a8` (m/s²) and, optionally, a daily VDV
/// (m/s^1.75) against the action and limit values of Directive 2002/44/EC.
///
/// # Errors
/// [`Error::InvalidParameter`] for a negative or non-finite value.
pub fn directive_2002_44(a8: f64, vdv: Option<f64>) -> Result<DirectiveAssessment> {
    check_nonnegative("A(8)", a8)?;
    if let Some(v) = vdv {
        check_nonnegative("VDV", v)?;
    }
    Ok(DirectiveAssessment {
        a8,
        vdv,
        a8_action_exceeded: a8 > DIRECTIVE_A8_ACTION,
        a8_limit_exceeded: a8 > DIRECTIVE_A8_LIMIT,
        vdv_action_exceeded: vdv.is_some_and(|v| v > DIRECTIVE_VDV_ACTION),
        vdv_limit_exceeded: vdv.is_some_and(|v| v > DIRECTIVE_VDV_LIMIT),
    })
}

/// Directive 2002/44/EC Annex B daily exposure: the worst axis of
/// `1.4 a_wx, 1.4 a_wy, a_wz` (m/s²) scaled to 8 h from `hours` (h).
///
/// # Errors
/// [`Error::InvalidParameter`] for a negative or non-finite value.
pub fn directive_a8(a_wx: f64, a_wy: f64, a_wz: f64, hours: f64) -> Result<f64> {
    for (name, v) in [("a_wx", a_wx), ("a_wy", a_wy), ("a_wz", a_wz)] {
        check_nonnegative(name, v)?;
    }
    daily_exposure_a8(
        AxisFactors::SEATED_HEALTH.worst_axis(a_wx, a_wy, a_wz),
        hours,
    )
}
