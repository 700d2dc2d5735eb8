//! Fits the per-angle backrest parameters of `seated_9dof` (the shared body of
//! `Seated9Params::CALIBRATED`, backrest parameters per angle) to Bhardawaj et
//! al.'s peak and attenuation frequency at 0°, 15° and 30°, prints each fit
//! and, with `--write`, stores it with its residuals in
//! `fixtures/calibration/seated_9dof_per_angle.json`.
//!
//! Run from the workspace root:
//! `cargo run --release -p wbv-anthropometry --example calibrate_seated_9dof_per_angle -- [--chain] [--attenuation] [--write]`
//! (it starts from the stored per-angle sets, `PER_ANGLE_BACKRESTS`).

use wbv_anthropometry::{
    BHARDAWAJ_ATTENUATION, BHARDAWAJ_TARGETS, Backrest, BackrestSet, PER_ANGLE_BACKRESTS,
    Seated9Params, Subject, fit_backrest,
};

/// The run that produced the stored fixture: each angle from its previously
/// stored set (with `--chain` the 30° fit, started from the 15° one, ends in a
/// local minimum 8.8 % above the study's peak).
const COMMAND: &str =
    "cargo run --release -p wbv-anthropometry --example calibrate_seated_9dof_per_angle -- --write";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let write = std::env::args().any(|a| a == "--write");
    // With `--attenuation` the fit also aims at the study's attenuation
    // frequencies; the stored calibration fits the peaks only (see
    // docs/validation.md for why).
    let with_attenuation = std::env::args().any(|a| a == "--attenuation");
    let chain = std::env::args().any(|a| a == "--chain");
    let subject = Subject::default();
    let body = Seated9Params::CALIBRATED;
    let mut fits: Vec<wbv_anthropometry::AngleFit> = Vec::new();
    for target in BHARDAWAJ_TARGETS
        .iter()
        .filter(|t| matches!(t.backrest, Backrest::Angle(_)))
    {
        let Backrest::Angle(beta) = target.backrest else {
            continue;
        };
        let stored = PER_ANGLE_BACKRESTS
            .iter()
            .find(|s| (s.angle_deg - beta).abs() < 1e-9)
            .copied()
            .ok_or("no stored set for this angle")?;
        // With `--chain` each angle starts from the previous angle's fit.
        let start = match (chain, fits.last()) {
            (true, Some(prev)) => BackrestSet {
                angle_deg: beta,
                ..prev.backrest
            },
            _ => stored,
        };
        let attenuation = BHARDAWAJ_ATTENUATION
            .iter()
            .find(|(a, _)| (*a - beta).abs() < 1e-9)
            .map(|(_, f)| *f);
        let aim = if with_attenuation { attenuation } else { None };
        let mut fit = fit_backrest(&subject, &body, target, aim, &start)?;
        fit.source_attenuation_hz = attenuation;
        println!(
            "{beta:>4}°: |T| {:.4} at {:.3} Hz (source {:.4} at {} Hz): {:+.2} %, {:+.3} Hz; \
             attenuation {:?} Hz (source {:?}); cost {:.3e}, {} iterations, converged {}",
            fit.peak.magnitude,
            fit.peak.frequency_hz,
            target.magnitude,
            target.frequency_hz,
            100.0 * fit.peak.magnitude_error(),
            fit.peak.frequency_error_hz(),
            fit.attenuation_hz,
            attenuation,
            fit.cost,
            fit.iterations,
            fit.converged
        );
        println!("      {:?}", fit.backrest);
        fits.push(fit);
    }
    if write {
        let doc = serde_json::json!({
            "source": "Bhardawaj et al. STHT peaks 1.83 at 5.5 Hz (vertical backrest), 1.58 at 4.5 Hz \
                (15 deg), 1.55 at 5 Hz (30 deg); attenuation (|T| < 1) beyond 8.5 Hz at 15 deg and \
                7.5 Hz at 30 deg; default subject (de Leva 1996 adult male, 73.0 kg, 1.741 m)",
            "method": "body parameters of the shared calibration (fixtures/calibration/seated_9dof.json, \
                its no-backrest peak unchanged); for each angle the four backrest parameters fitted by \
                bounded Levenberg-Marquardt to the peak (global maximum of |T| over 1-20 Hz; the \
                attenuation frequency is reported, not fitted), residuals (error/tolerance)^3 with tolerances 5 % and 0.5 Hz",
            "command": COMMAND,
            "units": "stiffness N/m, frequency Hz, magnitude |T| (seat z to head z)",
            "body": body,
            "angles": fits.iter().map(|f| serde_json::json!({
                "backrest": f.backrest,
                "source_magnitude": f.peak.target.magnitude,
                "source_frequency_hz": f.peak.target.frequency_hz,
                "magnitude": f.peak.magnitude,
                "frequency_hz": f.peak.frequency_hz,
                "magnitude_error_relative": f.peak.magnitude_error(),
                "frequency_error_hz": f.peak.frequency_error_hz(),
                "within_tolerance": f.peak.within_tolerance(),
                "source_attenuation_hz": f.source_attenuation_hz,
                "attenuation_hz": f.attenuation_hz,
                "cost": f.cost,
                "iterations": f.iterations,
                "converged": f.converged,
            })).collect::<Vec<_>>(),
        });
        std::fs::write(
            "fixtures/calibration/seated_9dof_per_angle.json",
            serde_json::to_string_pretty(&doc)? + "\n",
        )?;
        println!("wrote fixtures/calibration/seated_9dof_per_angle.json");
    }
    Ok(())
}
