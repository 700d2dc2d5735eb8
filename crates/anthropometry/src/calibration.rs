//! Calibration of [`seated_9dof`] to Bhardawaj et al.'s seat-to-head transmissibility
//! peaks, by bounded Levenberg–Marquardt ([`wbv_solver::fit`]).
//!
//! One parameter set is shared by all four configurations (no backrest, and a
//! backrest at 0°, 15°, 30°); the backrest elements are the only difference
//! between them. Each peak error is divided by its tolerance (5 % of the
//! magnitude, 0.5 Hz) and cubed, `r = (e/tol)³`: the least-squares cost is
//! then `½ Σ (e/tol)⁶`, close to a minimax fit, which suits the aim "every
//! target within its band" better than plain least squares (which spends
//! accuracy on targets that are already well inside).
//! [`PeakCheck::within_tolerance`] tells each target.

use serde::{Deserialize, Serialize};
use wbv_solver::{FitError, FitOptions, FitReport, fit};

use crate::error::{Error, Result};
use crate::response::DirectResponse;
use crate::subject::Subject;
use crate::templates::{Backrest, Seated9Params, seated_9dof};

/// Band of the peak search (Hz): Bhardawaj et al. analyse 1–20 Hz.
pub const STHT_BAND_HZ: (f64, f64) = (1.0, 20.0);
/// Tolerance on a peak magnitude (relative).
pub const MAGNITUDE_TOLERANCE: f64 = 0.05;
/// Tolerance on a peak frequency (Hz).
pub const FREQUENCY_TOLERANCE_HZ: f64 = 0.5;

/// Odd power applied to each tolerance-normalized peak error (see the module docs).
pub const RESIDUAL_POWER: i32 = 3;

/// A reported STHT peak (seat z to head z).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StthtTarget {
    /// Backrest configuration.
    pub backrest: Backrest,
    /// Peak |T|.
    pub magnitude: f64,
    /// Peak frequency (Hz).
    pub frequency_hz: f64,
}

/// Bhardawaj et al.'s reported peaks: 1.83 at 5.5 Hz (vertical backrest), 1.58 at
/// 4.5 Hz (15°), 1.55 at 5 Hz (30°); without a backrest the peak is the
/// vertical-backrest one over (1 − 0.1356) = 2.117, at a frequency the study
/// does not state (taken as 5.5 Hz, the vertical-backrest value, the study's
/// Figures 4 and 6 being compared at the same resonance).
pub const BHARDAWAJ_TARGETS: [StthtTarget; 4] = [
    StthtTarget {
        backrest: Backrest::None,
        magnitude: 1.83 / (1.0 - 0.1356),
        frequency_hz: 5.5,
    },
    StthtTarget {
        backrest: Backrest::Angle(0.0),
        magnitude: 1.83,
        frequency_hz: 5.5,
    },
    StthtTarget {
        backrest: Backrest::Angle(15.0),
        magnitude: 1.58,
        frequency_hz: 4.5,
    },
    StthtTarget {
        backrest: Backrest::Angle(30.0),
        magnitude: 1.55,
        frequency_hz: 5.0,
    },
];

/// A target against the model's peak.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PeakCheck {
    /// The target.
    pub target: StthtTarget,
    /// The model's peak |T|.
    pub magnitude: f64,
    /// The model's peak frequency (Hz).
    pub frequency_hz: f64,
}

impl PeakCheck {
    /// Relative magnitude error `(ours − source)/source`.
    pub fn magnitude_error(&self) -> f64 {
        self.magnitude / self.target.magnitude - 1.0
    }

    /// Frequency error `ours − source` (Hz).
    pub fn frequency_error_hz(&self) -> f64 {
        self.frequency_hz - self.target.frequency_hz
    }

    /// Within ±5 % in magnitude and ±0.5 Hz.
    pub fn within_tolerance(&self) -> bool {
        self.magnitude_error().abs() <= MAGNITUDE_TOLERANCE
            && self.frequency_error_hz().abs() <= FREQUENCY_TOLERANCE_HZ
    }
}

/// Peaks of `seated_9dof(subject, β, params)` for each target configuration.
///
/// # Errors
/// Template and response errors.
pub fn seated_9dof_peaks(
    subject: &Subject,
    params: &Seated9Params,
    targets: &[StthtTarget],
) -> Result<Vec<PeakCheck>> {
    targets
        .iter()
        .map(|t| {
            let model = seated_9dof(subject, t.backrest, params)?;
            let p = DirectResponse::new(&model)?.peak(
                "seat",
                "head.z",
                STHT_BAND_HZ.0,
                STHT_BAND_HZ.1,
            )?;
            Ok(PeakCheck {
                target: *t,
                magnitude: p.magnitude,
                frequency_hz: p.frequency_hz,
            })
        })
        .collect()
}

/// Result of [`calibrate_seated_9dof`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// Calibrated parameters.
    pub params: Seated9Params,
    /// Each target against the calibrated model.
    pub peaks: Vec<PeakCheck>,
    /// Final cost `½ Σ r²` with `r = (error/tolerance)³`.
    pub cost: f64,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
    /// Whether the iteration converged.
    pub converged: bool,
}

/// Names of the fitted fields of [`Seated9Params`], in fit order.
pub const CALIBRATED_FIELDS: [&str; 8] = [
    "vertical_stiffness_scale",
    "horizontal_stiffness_scale",
    "vertical_damping_ratio",
    "horizontal_damping_ratio",
    "backrest_vertical_stiffness",
    "backrest_horizontal_stiffness",
    "backrest_vertical_damping_ratio",
    "backrest_horizontal_damping_ratio",
];

/// Lower and upper bounds of the fitted fields: stiffness scales 0.001–1,
/// damping ratios 0.02–1.25 (the largest of Ajayi et al.'s Table 3), backrest
/// stiffness 0–200 kN/m.
pub const CALIBRATION_BOUNDS: ([f64; 8], [f64; 8]) = (
    [1e-3, 1e-3, 0.02, 0.02, 0.0, 0.0, 0.02, 0.02],
    [1.0, 1.0, 1.25, 1.25, 2e5, 2e5, 1.25, 1.25],
);

impl Seated9Params {
    /// These parameters with the eight calibrated fields replaced by `v`, in
    /// the order of [`CALIBRATED_FIELDS`].
    ///
    /// # Panics
    /// If `v` holds fewer than eight values.
    pub fn with_calibrated_fields(&self, v: &[f64]) -> Seated9Params {
        let mut p = *self;
        p.vertical_stiffness_scale = v[0];
        p.horizontal_stiffness_scale = v[1];
        p.vertical_damping_ratio = v[2];
        p.horizontal_damping_ratio = v[3];
        p.backrest_vertical_stiffness = v[4];
        p.backrest_horizontal_stiffness = v[5];
        p.backrest_vertical_damping_ratio = v[6];
        p.backrest_horizontal_damping_ratio = v[7];
        p
    }

    /// The eight calibrated fields, in the order of [`CALIBRATED_FIELDS`].
    pub fn calibrated_fields(&self) -> [f64; 8] {
        [
            self.vertical_stiffness_scale,
            self.horizontal_stiffness_scale,
            self.vertical_damping_ratio,
            self.horizontal_damping_ratio,
            self.backrest_vertical_stiffness,
            self.backrest_horizontal_stiffness,
            self.backrest_vertical_damping_ratio,
            self.backrest_horizontal_damping_ratio,
        ]
    }
}

/// Fits the [`CALIBRATED_FIELDS`] of `initial` so that the STHT peaks of
/// [`seated_9dof`] for `subject` match `targets` (residuals: the cubes of the
/// magnitude error over 5 % and the frequency error over 0.5 Hz).
///
/// # Errors
/// Template or response errors at the initial point; a failure of the fit.
pub fn calibrate_seated_9dof(
    subject: &Subject,
    initial: &Seated9Params,
    targets: &[StthtTarget],
) -> Result<Calibration> {
    let residuals = |v: &[f64]| -> Result<Vec<f64>> {
        let p = initial.with_calibrated_fields(v);
        let peaks = seated_9dof_peaks(subject, &p, targets)?;
        Ok(peaks
            .iter()
            .flat_map(|c| {
                [
                    (c.magnitude_error() / MAGNITUDE_TOLERANCE).powi(RESIDUAL_POWER),
                    (c.frequency_error_hz() / FREQUENCY_TOLERANCE_HZ).powi(RESIDUAL_POWER),
                ]
            })
            .collect())
    };
    // Peak frequencies are refined by golden section to 1e-10 relative: a
    // relative difference step of 1e-4 keeps that noise far below the signal.
    let (lo, hi) = CALIBRATION_BOUNDS;
    let report = bounded_fit(&initial.calibrated_fields(), &lo, &hi, residuals)?;
    let params = initial.with_calibrated_fields(&report.params);
    Ok(Calibration {
        params,
        peaks: seated_9dof_peaks(subject, &params, targets)?,
        cost: report.cost,
        iterations: report.iterations,
        converged: report.converged,
    })
}

/// The bounded Levenberg–Marquardt fit both seated calibrations use: the start
/// clamped into the bounds, finite-difference step 1e-4, at most 100
/// iterations, cost tolerance 1e-10; a residual error passes through as it is.
pub(crate) fn bounded_fit<F>(
    start: &[f64],
    lo: &[f64],
    hi: &[f64],
    residuals: F,
) -> Result<FitReport>
where
    F: Fn(&[f64]) -> Result<Vec<f64>>,
{
    let options = FitOptions {
        fd_step: 1e-4,
        max_iterations: 100,
        cost_tolerance: 1e-10,
        ..FitOptions::default()
    };
    let x0: Vec<f64> = start
        .iter()
        .zip(lo.iter().zip(hi))
        .map(|(v, (l, h))| v.clamp(*l, *h))
        .collect();
    fit(&x0, lo, hi, residuals, &options).map_err(|e| match e {
        FitError::Residuals(inner) => inner,
        other => Error::Calibration {
            message: other.to_string(),
        },
    })
}
