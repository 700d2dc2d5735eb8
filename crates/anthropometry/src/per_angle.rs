//! The per-angle calibration of [`seated_9dof`]: body parameters shared by
//! every configuration, backrest parameters fitted for each backrest angle.
//!
//! Bhardawaj et al. state that they used different parameters at 15° and 30°
//! without giving them. The shared calibration ([`Seated9Params::CALIBRATED`],
//! one set for every angle) stays the default: it is the physically
//! consistent reading, a body whose only change is the backrest's angle. The
//! per-angle calibration keeps that body (its stiffness scales and damping
//! ratios, so the no-backrest target is the shared one) and fits, for each of
//! 0°, 15° and 30°, the four backrest parameters to that angle's peak (the
//! frequency above which |T| < 1, 8.5 and 7.5 Hz in the study, is reported but
//! not reached: see `docs/validation.md`). Between
//! the fitted angles the backrest parameters are interpolated linearly;
//! outside 0–30° the nearest fitted set is used.
//!
//! The fit, its residuals and the command that made it are in
//! `fixtures/calibration/seated_9dof_per_angle.json`; the fit itself is
//! `cargo run --release -p wbv-anthropometry --example calibrate_seated_9dof -- --per-angle`.

use serde::{Deserialize, Serialize};

use crate::calibration::{
    FREQUENCY_TOLERANCE_HZ, MAGNITUDE_TOLERANCE, PeakCheck, RESIDUAL_POWER, STHT_BAND_HZ,
    StthtTarget, bounded_fit,
};
use crate::error::{Error, Result};
use crate::response::DirectResponse;
use crate::subject::Subject;
use crate::templates::{Backrest, Seated9Params, seated_9dof};

/// Grid step of the scan for the attenuation frequency (Hz).
const ATTENUATION_GRID_STEP_HZ: f64 = 0.02;

/// Which calibration [`seated_9dof`] takes its parameters from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Seated9Calibration {
    /// One parameter set for every backrest angle ([`Seated9Params::CALIBRATED`]).
    #[default]
    Shared,
    /// The shared body with backrest parameters per angle ([`PER_ANGLE_BACKRESTS`]).
    PerAngle,
}

impl Seated9Calibration {
    /// Parses `shared` or `per-angle`, as given to
    /// `wbv template seated_9dof --calibration …`.
    ///
    /// # Errors
    /// [`Error::InvalidCalibration`] for other text.
    pub fn parse(text: &str) -> Result<Seated9Calibration> {
        match text.trim() {
            "shared" => Ok(Seated9Calibration::Shared),
            "per-angle" => Ok(Seated9Calibration::PerAngle),
            _ => Err(Error::InvalidCalibration {
                text: text.to_owned(),
            }),
        }
    }
}

/// The backrest parameters of one backrest angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BackrestSet {
    /// Backrest angle from vertical (degrees).
    pub angle_deg: f64,
    /// Stiffness along the backrest's z axis (N/m).
    pub vertical_stiffness: f64,
    /// Stiffness along the backrest's x axis (N/m).
    pub horizontal_stiffness: f64,
    /// Damping ratio along the backrest's z axis (on the torso mass).
    pub vertical_damping_ratio: f64,
    /// Damping ratio along the backrest's x axis (on the torso mass).
    pub horizontal_damping_ratio: f64,
}

impl BackrestSet {
    fn to_vec(self) -> [f64; 4] {
        [
            self.vertical_stiffness,
            self.horizontal_stiffness,
            self.vertical_damping_ratio,
            self.horizontal_damping_ratio,
        ]
    }

    fn from_slice(angle_deg: f64, v: &[f64]) -> BackrestSet {
        BackrestSet {
            angle_deg,
            vertical_stiffness: v[0],
            horizontal_stiffness: v[1],
            vertical_damping_ratio: v[2],
            horizontal_damping_ratio: v[3],
        }
    }

    /// `params` with these backrest parameters.
    pub fn apply(&self, params: &Seated9Params) -> Seated9Params {
        let mut p = *params;
        p.backrest_vertical_stiffness = self.vertical_stiffness;
        p.backrest_horizontal_stiffness = self.horizontal_stiffness;
        p.backrest_vertical_damping_ratio = self.vertical_damping_ratio;
        p.backrest_horizontal_damping_ratio = self.horizontal_damping_ratio;
        p
    }
}

/// Backrest parameters of the per-angle calibration, with the body of
/// [`Seated9Params::CALIBRATED`] (see the module docs).
pub const PER_ANGLE_BACKRESTS: [BackrestSet; 3] = [
    BackrestSet {
        angle_deg: 0.0,
        vertical_stiffness: 2565.199251921622,
        horizontal_stiffness: 43904.80542864369,
        vertical_damping_ratio: 0.48872593952116206,
        horizontal_damping_ratio: 0.5401317463661799,
    },
    BackrestSet {
        angle_deg: 15.0,
        vertical_stiffness: 1342.336563382431,
        horizontal_stiffness: 62960.791440469264,
        vertical_damping_ratio: 1.216808667281024,
        horizontal_damping_ratio: 0.02,
    },
    BackrestSet {
        angle_deg: 30.0,
        vertical_stiffness: 10188.828974998258,
        horizontal_stiffness: 13307.06777706907,
        vertical_damping_ratio: 1.25,
        horizontal_damping_ratio: 0.14315856747216527,
    },
];

/// The backrest set of `sets` (sorted by angle) for `angle_deg`: linear
/// between fitted angles, the nearest set outside them.
pub fn backrest_set_at(sets: &[BackrestSet], angle_deg: f64) -> BackrestSet {
    let (first, last) = (sets[0], sets[sets.len() - 1]);
    if angle_deg <= first.angle_deg {
        return BackrestSet { angle_deg, ..first };
    }
    if angle_deg >= last.angle_deg {
        return BackrestSet { angle_deg, ..last };
    }
    let i = sets
        .windows(2)
        .position(|w| angle_deg <= w[1].angle_deg)
        .unwrap_or(0);
    let (a, b) = (sets[i], sets[i + 1]);
    let t = (angle_deg - a.angle_deg) / (b.angle_deg - a.angle_deg);
    let (va, vb) = (a.to_vec(), b.to_vec());
    let v: Vec<f64> = va.iter().zip(vb).map(|(x, y)| x + t * (y - x)).collect();
    BackrestSet::from_slice(angle_deg, &v)
}

impl Seated9Params {
    /// The parameters of `calibration` for `backrest`: the shared set, or the
    /// shared body with the per-angle backrest parameters for its angle.
    pub fn calibrated_for(backrest: Backrest, calibration: Seated9Calibration) -> Seated9Params {
        match (calibration, backrest) {
            (Seated9Calibration::Shared, _) | (_, Backrest::None) => Seated9Params::CALIBRATED,
            (Seated9Calibration::PerAngle, Backrest::Angle(beta)) => {
                backrest_set_at(&PER_ANGLE_BACKRESTS, beta).apply(&Seated9Params::CALIBRATED)
            }
        }
    }
}

/// Bhardawaj et al.'s "attenuation beyond" frequencies: |T| < 1 above 8.5 Hz
/// at 15° and above 7.5 Hz at 30° (backrest angle °, Hz).
pub const BHARDAWAJ_ATTENUATION: [(f64, f64); 2] = [(15.0, 8.5), (30.0, 7.5)];

/// The frequency (Hz) above which the STHT of `model` stays below 1 in the
/// band 1–20 Hz: the last downward crossing of |T| = 1, found on a 0.02 Hz
/// grid and refined by bisection to 1e-6 Hz. `None` when |T| ≥ 1 at 20 Hz or
/// never reaches 1.
///
/// # Errors
/// Response errors.
pub fn attenuation_frequency(response: &DirectResponse) -> Result<Option<f64>> {
    let (lo, hi) = STHT_BAND_HZ;
    let steps = ((hi - lo) / ATTENUATION_GRID_STEP_HZ).ceil() as usize;
    let h = (hi - lo) / steps as f64;
    let grid: Vec<f64> = (0..=steps).map(|k| lo + h * k as f64).collect();
    let mag =
        |f: f64| -> Result<f64> { Ok(response.transmissibility("seat", "head.z", f)?.norm()) };
    let values: Vec<f64> = grid.iter().map(|f| mag(*f)).collect::<Result<_>>()?;
    if values[steps] >= 1.0 {
        return Ok(None);
    }
    let Some(k) = (0..steps).rev().find(|&k| values[k] >= 1.0) else {
        return Ok(None);
    };
    let (mut a, mut b) = (grid[k], grid[k + 1]);
    while b - a > 1e-6 {
        let m = 0.5 * (a + b);
        if mag(m)? >= 1.0 {
            a = m;
        } else {
            b = m;
        }
    }
    Ok(Some(0.5 * (a + b)))
}

/// One backrest angle of the per-angle calibration against its targets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AngleFit {
    /// The fitted backrest parameters.
    pub backrest: BackrestSet,
    /// The peak against the study's.
    pub peak: PeakCheck,
    /// The study's attenuation frequency (Hz), where it gives one.
    pub source_attenuation_hz: Option<f64>,
    /// The model's attenuation frequency (Hz).
    pub attenuation_hz: Option<f64>,
    /// Final cost `½ Σ r²`.
    pub cost: f64,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
    /// Whether the iteration converged.
    pub converged: bool,
}

/// Peak and attenuation frequency of `seated_9dof(subject, β, params)`.
fn angle_response(
    subject: &Subject,
    params: &Seated9Params,
    target: &StthtTarget,
) -> Result<(PeakCheck, Option<f64>)> {
    let model = seated_9dof(subject, target.backrest, params)?;
    let r = DirectResponse::new(&model)?;
    let p = r.peak("seat", "head.z", STHT_BAND_HZ.0, STHT_BAND_HZ.1)?;
    Ok((
        PeakCheck {
            target: *target,
            magnitude: p.magnitude,
            frequency_hz: p.frequency_hz,
        },
        attenuation_frequency(&r)?,
    ))
}

/// Lower and upper bounds of the four backrest fields: stiffness 0–200 kN/m,
/// damping ratios 0.02–1.25 (as the shared calibration).
pub const BACKREST_BOUNDS: ([f64; 4], [f64; 4]) = ([0.0, 0.0, 0.02, 0.02], [2e5, 2e5, 1.25, 1.25]);

/// Fits the backrest parameters of `body` for the backrest angle of `target`
/// (a [`Backrest::Angle`]), starting from `start`, to the target's peak and,
/// when `attenuation_hz` is given, to that attenuation frequency (residuals
/// cubed after dividing by the tolerances: 5 %, 0.5 Hz, 0.5 Hz).
///
/// # Errors
/// [`Error::InvalidParameter`] for a target without a backrest; template,
/// response and fit errors.
pub fn fit_backrest(
    subject: &Subject,
    body: &Seated9Params,
    target: &StthtTarget,
    attenuation_hz: Option<f64>,
    start: &BackrestSet,
) -> Result<AngleFit> {
    let Backrest::Angle(beta) = target.backrest else {
        return Err(Error::InvalidParameter {
            name: "per-angle target backrest".to_owned(),
            value: f64::NAN,
            expected: "a backrest angle",
        });
    };
    let residuals = |v: &[f64]| -> Result<Vec<f64>> {
        let p = BackrestSet::from_slice(beta, v).apply(body);
        let (peak, att) = angle_response(subject, &p, target)?;
        let mut r = vec![
            (peak.magnitude_error() / MAGNITUDE_TOLERANCE).powi(RESIDUAL_POWER),
            (peak.frequency_error_hz() / FREQUENCY_TOLERANCE_HZ).powi(RESIDUAL_POWER),
        ];
        if let Some(source) = attenuation_hz {
            // No crossing inside the band counts as the band edge.
            let ours = att.unwrap_or(STHT_BAND_HZ.1);
            r.push(((ours - source) / FREQUENCY_TOLERANCE_HZ).powi(RESIDUAL_POWER));
        }
        Ok(r)
    };
    let (lo, hi) = BACKREST_BOUNDS;
    let report = bounded_fit(&start.to_vec(), &lo, &hi, residuals)?;
    let backrest = BackrestSet::from_slice(beta, &report.params);
    let (peak, att) = angle_response(subject, &backrest.apply(body), target)?;
    Ok(AngleFit {
        backrest,
        peak,
        source_attenuation_hz: attenuation_hz,
        attenuation_hz: att,
        cost: report.cost,
        iterations: report.iterations,
        converged: report.converged,
    })
}
