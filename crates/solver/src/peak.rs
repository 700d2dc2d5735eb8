//! Resonance peaks of a transmissibility and their sensitivity to model
//! parameters (the front-seat passenger thesis §2.3).

use wbv_mdof::Model;

use crate::error::{Error, Result, input_index, output_index};
use crate::frf::FrequencyResponse;
use crate::modes::modes;

/// The largest magnitude of a response over a band and where it occurs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Frequency of the maximum (Hz).
    pub frequency_hz: f64,
    /// The maximum magnitude `|T|` (dimensionless for transmissibility).
    pub magnitude: f64,
}

/// One value of a parameter sweep and the peak it gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPoint {
    /// The parameter value (the parameter's unit: kg, N/m, N·s/m, degrees).
    pub value: f64,
    /// The transmissibility peak with that value.
    pub peak: Peak,
}

/// Grid points per decade of the coarse search; peaks narrower than the grid
/// are caught anyway because the damped natural frequencies join the grid.
const POINTS_PER_DECADE: f64 = 400.0;

/// Relative bracket width at which the golden-section refinement stops. The
/// magnitude is flat to second order at the peak, so the frequency is only
/// determined to about √ε ≈ 1e-8 relative; 1e-10 is below that.
const REFINE_TOLERANCE: f64 = 1e-10;

/// The peak of `|T(f)|` from `input` to `output` between `from_hz` and `to_hz`.
///
/// A logarithmic grid (400 points per decade, plus the damped natural
/// frequencies inside the band) locates the largest value; a golden-section
/// search between its neighbours refines the frequency below the grid spacing.
/// A maximum at an end of the band is reported there ([`peaks`] says whether
/// it is, and whether a second maximum comes within 1 %).
///
/// # Errors
/// [`Error::BadRange`] unless `0 ≤ from_hz < to_hz` (finite); unknown labels;
/// [`Error::UndampedResonance`] when an undamped mode lies on the path.
pub fn find_peak(
    frf: &FrequencyResponse,
    input: &str,
    output: &str,
    from_hz: f64,
    to_hz: f64,
) -> Result<Peak> {
    Ok(peaks(frf, input, output, from_hz, to_hz)?.peak)
}

/// Two maxima whose magnitudes differ by less than this fraction of the
/// larger are a double peak: 1 %.
pub const DOUBLE_PEAK_TOLERANCE: f64 = 0.01;

/// The global maximum of `|T(f)|` over a band, told honestly: whether a second
/// maximum comes within [`DOUBLE_PEAK_TOLERANCE`] of it (a double peak, both
/// frequencies reported) and whether it lies at an end of the band (then it
/// is no resonance inside the band: the response still grows beyond it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peaks {
    /// The global maximum over the band.
    pub peak: Peak,
    /// The largest other local maximum when its magnitude is within
    /// [`DOUBLE_PEAK_TOLERANCE`] of [`Peaks::peak`]'s: the two make a double
    /// peak. `None` otherwise.
    pub twin: Option<Peak>,
    /// Whether the global maximum lies at `from_hz` or `to_hz`: no interior
    /// peak.
    pub at_band_edge: bool,
}

/// [`find_peak`] with the double-peak and band-edge verdicts of [`Peaks`].
/// Every local maximum of the grid is refined as the global one is; the
/// largest of the others is the twin when within 1 % of the global maximum.
///
/// # Errors
/// As [`find_peak`].
pub fn peaks(
    frf: &FrequencyResponse,
    input: &str,
    output: &str,
    from_hz: f64,
    to_hz: f64,
) -> Result<Peaks> {
    if !(from_hz.is_finite() && to_hz.is_finite() && from_hz >= 0.0 && from_hz < to_hz) {
        return Err(Error::BadRange { from_hz, to_hz });
    }
    input_index(frf.system(), input)?;
    output_index(frf.system(), output)?;
    let mut grid = band_grid(from_hz, to_hz);
    // Without modes (eigen failure) the grid alone is searched.
    if let Ok(m) = modes(frf.system()) {
        for d in m.damped {
            if d.frequency_hz > from_hz && d.frequency_hz < to_hz {
                grid.push(d.frequency_hz);
            }
        }
    }
    grid.sort_by(f64::total_cmp);
    grid.dedup();
    let mags: Vec<f64> = frf
        .transmissibility(input, output, &grid)?
        .iter()
        .map(|t| t.norm())
        .collect();
    let last = grid.len() - 1;
    let magnitude_at =
        |f: f64| -> Result<f64> { Ok(frf.transmissibility(input, output, &[f])?[0].norm()) };
    // The maximum around grid point `i`, refined between its neighbours.
    let refine = |i: usize| -> Result<Peak> {
        let lo = grid[i.saturating_sub(1)];
        let hi = grid[(i + 1).min(last)];
        let (f, m) = golden_max(magnitude_at, lo, hi, grid[i], mags[i])?;
        Ok(Peak {
            frequency_hz: f,
            magnitude: m,
        })
    };
    let (best, best_mag) =
        mags.iter().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |acc, (i, &m)| if m > acc.1 { (i, m) } else { acc },
        );
    // Candidates for the twin: the other local maxima of the grid (an end
    // counts when above its neighbour; of equal neighbours the first) that
    // come near the best one; each is refined as the best one is.
    let near = (1.0 - 2.0 * DOUBLE_PEAK_TOLERANCE) * best_mag;
    let mut found = vec![(best, refine(best)?)];
    for i in (0..=last).filter(|&i| i != best && mags[i] >= near) {
        let left = i == 0 || mags[i] > mags[i - 1];
        let right = i == last || mags[i] >= mags[i + 1];
        if left && right {
            found.push((i, refine(i)?));
        }
    }
    // The largest refined maximum is the peak (a refined twin may overtake
    // the grid's best by a hair), the next the twin if within 1 %.
    found.sort_by(|a, b| b.1.magnitude.total_cmp(&a.1.magnitude));
    let (at, peak) = found[0];
    let twin = found
        .get(1)
        .map(|&(_, t)| t)
        .filter(|t| t.magnitude >= (1.0 - DOUBLE_PEAK_TOLERANCE) * peak.magnitude);
    let at_band_edge = at == 0 || at == last;
    Ok(Peaks {
        peak,
        twin,
        at_band_edge,
    })
}

/// Decades of the logarithmic grid at most (a fuzz finding: see `band_grid`).
const MAX_DECADES: f64 = 40.0;

/// Logarithmic grid over the band; a band starting at 0 Hz starts its
/// logarithmic part three decades below its top.
fn band_grid(from_hz: f64, to_hz: f64) -> Vec<f64> {
    // At most MAX_DECADES decades below the top: a band from 5e-324 Hz has
    // an infinite ratio, and its point count overflowed the allocation.
    // And never below the least normal double: for a band ending at
    // 5e-324 Hz both bounds underflowed to 0 and the ratio was infinite.
    let floor = (to_hz * 10f64.powf(-MAX_DECADES)).max(f64::MIN_POSITIVE);
    let lo = if from_hz > 0.0 {
        from_hz.max(floor)
    } else {
        (to_hz * 1e-3).max(floor)
    };
    let decades = (to_hz / lo).log10().max(0.0);
    let n = ((decades * POINTS_PER_DECADE).ceil() as usize).max(16);
    let mut grid: Vec<f64> = (0..=n)
        .map(|i| lo * (to_hz / lo).powf(i as f64 / n as f64))
        .collect();
    if from_hz < lo {
        grid.insert(0, from_hz);
    }
    grid[0] = from_hz;
    if let Some(last) = grid.last_mut() {
        *last = to_hz;
    }
    grid
}

/// Golden-section search for the maximum of `g` on `[lo, hi]`, given the best
/// known point `(x0, g0)`; returns the best point seen.
fn golden_max(
    g: impl Fn(f64) -> Result<f64>,
    mut lo: f64,
    mut hi: f64,
    x0: f64,
    g0: f64,
) -> Result<(f64, f64)> {
    let ratio = (5.0_f64.sqrt() - 1.0) / 2.0;
    let mut best = (x0, g0);
    let mut x1 = hi - ratio * (hi - lo);
    let mut x2 = lo + ratio * (hi - lo);
    let mut g1 = g(x1)?;
    let mut g2 = g(x2)?;
    for _ in 0..200 {
        if hi - lo <= REFINE_TOLERANCE * hi.abs().max(f64::MIN_POSITIVE) {
            break;
        }
        if g1 > g2 {
            hi = x2;
            x2 = x1;
            g2 = g1;
            x1 = hi - ratio * (hi - lo);
            g1 = g(x1)?;
        } else {
            lo = x1;
            x1 = x2;
            g1 = g2;
            x2 = lo + ratio * (hi - lo);
            g2 = g(x2)?;
        }
        for (x, v) in [(x1, g1), (x2, g2)] {
            if v > best.1 {
                best = (x, v);
            }
        }
    }
    Ok(best)
}

/// Values `nominal · (1 + p/100)` for each percentage `p` (e.g. `[-20, -10, 0,
/// 10, 20]`), for the ±% sensitivity tables of the front-seat passenger thesis §2.3.
pub fn percent_steps(nominal: f64, percents: &[f64]) -> Vec<f64> {
    percents
        .iter()
        .map(|p| nominal * (1.0 + p / 100.0))
        .collect()
}

/// Where a sweep looks for its peak: the transmissibility from base `input`
/// (`seat`) to DoF `output` (`head.z`) between `from_hz` and `to_hz` (Hz).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakBand<'a> {
    /// Base input label.
    pub input: &'a str,
    /// Output DoF label.
    pub output: &'a str,
    /// Lower end of the band (Hz).
    pub from_hz: f64,
    /// Upper end of the band (Hz).
    pub to_hz: f64,
}

/// Sets the model parameter `parameter` (`k1.k`, `head.mass`, see
/// [`Model::set_parameter`]) to each value in turn, re-assembles, and reports
/// the transmissibility peak in `band`.
///
/// # Errors
/// [`Error::Model`] for an unknown parameter or a value the model rejects
/// (naming it); the errors of [`find_peak`].
pub fn sweep(
    model: &Model,
    parameter: &str,
    values: &[f64],
    band: &PeakBand<'_>,
) -> Result<Vec<SweepPoint>> {
    model.parameter(parameter)?;
    let mut varied = model.clone();
    values
        .iter()
        .map(|&value| {
            varied.set_parameter(parameter, value)?;
            let frf = FrequencyResponse::new(&varied.assemble()?)?;
            let peak = find_peak(&frf, band.input, band.output, band.from_hz, band.to_hz)?;
            Ok(SweepPoint { value, peak })
        })
        .collect()
}

/// Sweep by percentages of the parameter's nominal value (see
/// [`percent_steps`] and [`sweep`]).
///
/// # Errors
/// As [`sweep`].
pub fn sweep_percent(
    model: &Model,
    parameter: &str,
    percents: &[f64],
    band: &PeakBand<'_>,
) -> Result<Vec<SweepPoint>> {
    let nominal = model.parameter(parameter)?;
    sweep(model, parameter, &percent_steps(nominal, percents), band)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_models::sdof;
    use std::f64::consts::PI;

    /// Peak of the SDOF base-excited transmissibility: at
    /// r² = (√(1 + 8ζ²) − 1) / (4ζ²), by differentiating |T|².
    fn sdof_peak(m: f64, k: f64, c: f64) -> (f64, f64) {
        let wn = (k / m).sqrt();
        let z = c / (2.0 * (k * m).sqrt());
        let r2 = ((1.0 + 8.0 * z * z).sqrt() - 1.0) / (4.0 * z * z);
        let t2 = (1.0 + 4.0 * z * z * r2) / ((1.0 - r2).powi(2) + 4.0 * z * z * r2);
        (r2.sqrt() * wn / (2.0 * PI), t2.sqrt())
    }

    #[test]
    fn sdof_peak_matches_closed_form() {
        for c in [200.0, 1.0e3, 4.0e3] {
            let sys = sdof(8.0e4, c).assemble().unwrap();
            let frf = FrequencyResponse::new(&sys).unwrap();
            let p = find_peak(&frf, "seat", "mass.z", 0.5, 50.0).unwrap();
            let (f, t) = sdof_peak(80.0, 8.0e4, c);
            // Frequency only to ~√ε (flat maximum); magnitude to 1e-12.
            assert!(
                (p.frequency_hz - f).abs() < 1e-6 * f,
                "{} vs {f}",
                p.frequency_hz
            );
            assert!(
                (p.magnitude - t).abs() < 1e-12 * t,
                "{} vs {t}",
                p.magnitude
            );
        }
    }

    #[test]
    fn narrow_peak_between_grid_points_is_found() {
        // ζ = 1e-4: half-power band 0.02 % of f_n, far below the grid spacing.
        let c = 2.0 * 1e-4 * (8.0e4_f64 * 80.0).sqrt();
        let frf = FrequencyResponse::new(&sdof(8.0e4, c).assemble().unwrap()).unwrap();
        let p = find_peak(&frf, "seat", "mass.z", 0.0, 100.0).unwrap();
        let (f, t) = sdof_peak(80.0, 8.0e4, c);
        assert!((p.frequency_hz - f).abs() < 1e-6 * f);
        assert!((p.magnitude - t).abs() < 1e-8 * t, "{} vs {t}", p.magnitude);
    }

    const BAND: PeakBand<'static> = PeakBand {
        input: "seat",
        output: "mass.z",
        from_hz: 0.5,
        to_hz: 50.0,
    };

    #[test]
    fn stiffness_sweep_follows_closed_form() {
        let model = sdof(8.0e4, 1.0e3);
        let points = sweep_percent(&model, "cushion.k", &[-20.0, 0.0, 20.0], &BAND).unwrap();
        for (p, k) in points.iter().zip(percent_steps(8.0e4, &[-20.0, 0.0, 20.0])) {
            assert!((p.value - k).abs() < 1e-9 * k);
            let (f, t) = sdof_peak(80.0, k, 1.0e3);
            assert!((p.peak.frequency_hz - f).abs() < 1e-6 * f);
            assert!((p.peak.magnitude - t).abs() < 1e-12 * t);
        }
    }

    #[test]
    fn bad_sweep_requests_name_the_problem() {
        let model = sdof(8.0e4, 1.0e3);
        let e = sweep(&model, "cushion.q", &[1.0], &BAND).unwrap_err();
        assert!(e.to_string().contains("cushion.q"), "{e}");
        let e = sweep(&model, "cushion.k", &[-1.0], &BAND).unwrap_err();
        assert!(e.to_string().contains("cushion"), "{e}");
        let frf = FrequencyResponse::new(&model.assemble().unwrap()).unwrap();
        assert!(matches!(
            find_peak(&frf, "seat", "mass.z", 5.0, 1.0),
            Err(Error::BadRange { .. })
        ));
    }
}
