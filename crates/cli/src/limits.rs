//! What the command line accepts: the ranges of its numeric options, the
//! memory a request may take, and the shortest record each metric is computed
//! for. `docs/robustness.md` lists the same figures with their reasons.
//!
//! Every refusal is one line naming the option (or file) and the value, with
//! numbers shown by [`show`] so that a 301-digit argument stays short.

use anyhow::{Result, bail};

/// Memory one request may take (bytes): 1 GiB. Requests whose estimate is
/// above it are refused before anything is allocated.
pub const MEMORY_BUDGET_BYTES: f64 = 1024.0 * 1024.0 * 1024.0;

/// Longest daily exposure (h): a day.
pub const MAX_EXPOSURE_HOURS: f64 = 24.0;

/// Highest vehicle speed (km/h) `ride` simulates.
pub const MAX_SPEED_KMH: f64 = 400.0;

/// Most speeds one `ride` takes, as a list or a range.
pub const MAX_SPEEDS: usize = 10_000;

/// Range of `weighting --freqs` (Hz), where every weighting's magnitude and
/// phase are finite numbers, and the most frequencies one call takes.
pub const WEIGHTING_FREQ_RANGE_HZ: (f64, f64) = (1e-6, 1e6);

/// Most frequencies one `weighting --freqs` list takes.
pub const MAX_FREQS: usize = 100_000;

/// Most frequencies of a `frf`/`peak` grid (`--from`, `--to`, `--step`):
/// 0.0001 Hz steps over 50 Hz. The response is written once the whole grid
/// is computed, about 900 bytes a frequency at the peak in the table format
/// (1.8 GB for the 2·10⁶ frequencies once allowed, found by the command-line
/// fuzz loop), so this keeps a grid well inside [`MEMORY_BUDGET_BYTES`].
pub const MAX_GRID_FREQS: usize = 500_000;

/// Highest frequency (Hz) of a `frf`/`peak` band: ten times the highest
/// frequency any ISO 2631 weighting is defined for is far beyond any body mode.
pub const MAX_BAND_HZ: f64 = 1e6;

/// Shortest record (s) `iso2631` evaluates: the 1 s integration time of the
/// running r.m.s. behind MTVV. A shorter record has no MTVV and an a_w that
/// says nothing about an exposure.
pub const MIN_RECORD_ISO2631_S: f64 = 1.0;

/// Shortest record (s) `sed` evaluates (both editions): 1 s, the same floor
/// as ISO 2631-1 (the 2004 dose is a sum of response peaks, and a record
/// shorter than a second holds too few of them to stand for a day).
pub const MIN_RECORD_SED_S: f64 = 1.0;

/// Shortest `ride --duration` (s): the 1 s running r.m.s. of MTVV.
pub const MIN_RIDE_DURATION_S: f64 = 1.0;

/// Largest acceleration sample (m/s², either sign) the signal commands take:
/// 10⁵ m/s² (about 10 000 g) is beyond any vibration a person survives, and
/// the fourth powers of VDV stay finite far beyond it.
pub const MAX_ACCELERATION: f64 = 1e5;

/// A number for a message: the shortest form that reads back as the same
/// value when that is short, else 6 significant digits with an exponent.
pub fn show(v: f64) -> String {
    let plain = format!("{v}");
    let e = format!("{v:e}");
    let shorter = if e.len() < plain.len() {
        e
    } else {
        plain.clone()
    };
    if plain.len() <= 8 {
        plain
    } else if shorter.len() <= 12 {
        shorter
    } else {
        crate::output::fmt_sig(v)
    }
}

/// Bytes for a message: "1.5 GB", "800 MB".
pub fn show_bytes(bytes: f64) -> String {
    if bytes >= 1e9 {
        format!("{} GB", show((bytes / 1e8).round() / 10.0))
    } else {
        format!("{} MB", show((bytes / 1e5).round() / 10.0))
    }
}

/// Refuses a request whose memory estimate exceeds [`MEMORY_BUDGET_BYTES`];
/// `what` names the option or file and its value, `why` what takes the memory.
pub fn within_budget(what: &str, bytes: f64, why: &str) -> Result<()> {
    if !(bytes.is_finite() && bytes <= MEMORY_BUDGET_BYTES) {
        bail!(
            "{what}: {why} needs {}, more than the memory budget of {}",
            if bytes.is_finite() {
                show_bytes(bytes)
            } else {
                "more than can be counted".to_string()
            },
            show_bytes(MEMORY_BUDGET_BYTES)
        );
    }
    Ok(())
}

/// Most passages a day `wbv ride --passages-per-day` accepts (about one a
/// second, far beyond any route).
pub const MAX_PASSAGES_PER_DAY: f64 = 1e5;

/// A daily exposure in (0, 24] h; the error names the option.
pub fn exposure_hours(v: f64) -> Result<f64> {
    if !(v.is_finite() && v > 0.0 && v <= MAX_EXPOSURE_HOURS) {
        bail!(
            "--exposure-hours {}: must be a daily exposure above 0 and at most {} h",
            show(v),
            show(MAX_EXPOSURE_HOURS)
        );
    }
    Ok(v)
}

/// A finite number in `[lo, hi]`; the error names the option and the unit.
pub fn in_range(option: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<f64> {
    if !(v.is_finite() && v >= lo && v <= hi) {
        bail!(
            "{option} {}: must be from {} to {} {unit}",
            show(v),
            show(lo),
            show(hi)
        );
    }
    Ok(v)
}

/// Refuses a record shorter than a method's minimum; `file` names it.
pub fn long_enough(file: &str, duration_s: f64, min_s: f64, method: &str) -> Result<()> {
    if duration_s < min_s || duration_s.is_nan() {
        bail!(
            "{file}: the record lasts {} s, shorter than the {} s {method} needs",
            show(duration_s),
            show(min_s)
        );
    }
    Ok(())
}

/// Refuses acceleration samples beyond ±[`MAX_ACCELERATION`]; `file` names
/// the record and the error gives the sample's time.
pub fn plausible_accelerations(file: &str, values: &[f64], start_s: f64, dt_s: f64) -> Result<()> {
    // One branch-free scan; the sample is looked for only when there is one.
    let plausible = |v: &f64| v.abs() <= MAX_ACCELERATION;
    if values.iter().fold(true, |all, v| all & plausible(v)) {
        return Ok(());
    }
    if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !plausible(v)) {
        bail!(
            "{file}: sample at {} s is {} m/s², beyond the ±{} m/s² an acceleration record may hold",
            show(start_s + i as f64 * dt_s),
            show(*v),
            show(MAX_ACCELERATION)
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_messages_stay_short() {
        assert_eq!(show(1.5), "1.5");
        assert_eq!(show(-1.0), "-1");
        assert_eq!(show(1e300), "1e300");
        assert_eq!(show(123456.789012345), "123457");
        assert_eq!(show(5.032921210448704), "5.03292");
        assert_eq!(show(f64::INFINITY), "inf");
        assert!(show(1.0 / 3.0).len() <= 12);
        assert_eq!(show(1e9), "1e9");
        assert_eq!(show(-1000.0), "-1000");
    }

    #[test]
    fn the_budget_names_the_amount() {
        let e = within_budget("--sample-rate 1e9", 8e9, "the 1 s window")
            .unwrap_err()
            .to_string();
        assert!(e.contains("8 GB"), "{e}");
        assert!(e.contains("1.1 GB"), "{e}");
        assert!(within_budget("x", 1e6, "y").is_ok());
        assert!(within_budget("x", f64::INFINITY, "y").is_err());
    }
}
