//! Transfer estimation from measured input and output records: Welch-averaged
//! cross-spectra, the H1 estimator and coherence (the spectral analysis of
//! the front-seat passenger thesis §3–4).

use std::f64::consts::PI;

use realfft::RealFftPlanner;

use crate::error::{Error, Result, check_series};
use crate::state::C64;

/// Taper applied to each segment before its FFT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Window {
    /// Periodic Hann window `0.5 − 0.5 cos(2πk/N)`.
    #[default]
    Hann,
    /// Periodic Hamming window `0.54 − 0.46 cos(2πk/N)`.
    Hamming,
    /// No taper.
    Rectangular,
}

impl Window {
    fn coefficients(self, n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| {
                let c = (2.0 * PI * k as f64 / n as f64).cos();
                match self {
                    Window::Hann => 0.5 - 0.5 * c,
                    Window::Hamming => 0.54 - 0.46 * c,
                    Window::Rectangular => 1.0,
                }
            })
            .collect()
    }
}

/// Welch averaging options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WelchOptions {
    /// Samples per segment (the frequency resolution is `fs / segment_len`).
    pub segment_len: usize,
    /// Fraction of a segment shared with the next, in `[0, 1)`.
    pub overlap: f64,
    /// Taper.
    pub window: Window,
    /// Remove each segment's mean before tapering.
    pub detrend_mean: bool,
}

impl Default for WelchOptions {
    /// 1024-sample Hann segments, 50 % overlap, mean removed.
    fn default() -> Self {
        WelchOptions {
            segment_len: 1024,
            overlap: 0.5,
            window: Window::Hann,
            detrend_mean: true,
        }
    }
}

/// A transfer function estimated from records.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferEstimate {
    /// Frequencies `k fs / segment_len`, 0 to Nyquist (Hz).
    pub freqs_hz: Vec<f64>,
    /// H1 estimate `P_xy / P_xx` (output unit per input unit).
    pub h1: Vec<C64>,
    /// Magnitude-squared coherence `|P_xy|² / (P_xx P_yy)`, in `[0, 1]`.
    pub coherence: Vec<f64>,
    /// One-sided power spectral density of the input (input unit² / Hz).
    pub input_psd: Vec<f64>,
    /// One-sided power spectral density of the output (output unit² / Hz).
    pub output_psd: Vec<f64>,
    /// Number of segments averaged.
    pub segments: usize,
}

/// Estimates the transfer function from `input` to `output` (same length, both
/// sampled at `fs_hz`) by Welch's method: segments tapered and averaged, then
/// `H1 = P_xy / P_xx` with `P_xy = Σ conj(X) Y`, and coherence.
///
/// H1 is unbiased by noise on the output; a frequency where the input has no
/// power gives NaN-free zeros (H1 = 0, coherence = 0).
///
/// # Errors
/// [`Error::BadOption`] for a sample rate, segment length or overlap out of
/// range (a segment longer than the records included);
/// [`Error::SeriesLength`] when the records differ in length;
/// [`Error::NonFiniteSample`].
pub fn welch_transfer(
    input: &[f64],
    output: &[f64],
    fs_hz: f64,
    opts: &WelchOptions,
) -> Result<TransferEstimate> {
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return Err(Error::BadOption {
            option: "fs_hz",
            value: fs_hz,
            reason: "the sample rate must be positive and finite",
        });
    }
    if output.len() != input.len() {
        return Err(Error::SeriesLength {
            series: "output".to_string(),
            len: output.len(),
            expected: input.len(),
        });
    }
    check_series("input", input)?;
    check_series("output", output)?;
    let n = opts.segment_len;
    if n < 2 || n > input.len() {
        return Err(Error::BadOption {
            option: "segment_len",
            value: n as f64,
            reason: "a segment needs at least 2 samples and no more than the record",
        });
    }
    if !(opts.overlap.is_finite() && (0.0..1.0).contains(&opts.overlap)) {
        return Err(Error::BadOption {
            option: "overlap",
            value: opts.overlap,
            reason: "the overlap is a fraction in [0, 1)",
        });
    }
    let step = ((n as f64 * (1.0 - opts.overlap)).round() as usize).max(1);
    let window = opts.window.coefficients(n);
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let nf = n / 2 + 1;
    let (mut pxx, mut pyy) = (vec![0.0; nf], vec![0.0; nf]);
    let mut pxy = vec![C64::new(0.0, 0.0); nf];
    let mut xin = fft.make_input_vec();
    let mut yin = fft.make_input_vec();
    let mut xs = fft.make_output_vec();
    let mut ys = fft.make_output_vec();
    let mut segments = 0;
    let mut start = 0;
    while start + n <= input.len() {
        for (buf, rec) in [(&mut xin, input), (&mut yin, output)] {
            let seg = &rec[start..start + n];
            let mean = if opts.detrend_mean {
                seg.iter().sum::<f64>() / n as f64
            } else {
                0.0
            };
            for ((b, &s), &w) in buf.iter_mut().zip(seg).zip(&window) {
                *b = (s - mean) * w;
            }
        }
        // Lengths match the plan by construction.
        let _ = fft.process(&mut xin, &mut xs);
        let _ = fft.process(&mut yin, &mut ys);
        for k in 0..nf {
            pxx[k] += xs[k].norm_sqr();
            pyy[k] += ys[k].norm_sqr();
            pxy[k] += xs[k].conj() * ys[k];
        }
        segments += 1;
        start += step;
    }
    let h1 = pxy
        .iter()
        .zip(&pxx)
        .map(|(&xy, &xx)| {
            if xx > 0.0 {
                xy / xx
            } else {
                C64::new(0.0, 0.0)
            }
        })
        .collect();
    let coherence = (0..nf)
        .map(|k| {
            let d = pxx[k] * pyy[k];
            if d > 0.0 {
                (pxy[k].norm_sqr() / d).min(1.0)
            } else {
                0.0
            }
        })
        .collect();
    // One-sided density: 2 / (fs Σw² · segments), single at DC and Nyquist.
    let w2: f64 = window.iter().map(|w| w * w).sum();
    let density = |k: usize, p: f64| {
        let one_sided = if k == 0 || (n.is_multiple_of(2) && k == nf - 1) {
            1.0
        } else {
            2.0
        };
        one_sided * p / (fs_hz * w2 * segments as f64)
    };
    Ok(TransferEstimate {
        freqs_hz: (0..nf).map(|k| k as f64 * fs_hz / n as f64).collect(),
        h1,
        coherence,
        input_psd: pxx
            .iter()
            .enumerate()
            .map(|(k, &p)| density(k, p))
            .collect(),
        output_psd: pyy
            .iter()
            .enumerate()
            .map(|(k, &p)| density(k, p))
            .collect(),
        segments,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `len` deterministic pseudo-random samples, uniform on [−½, ½): the
    /// top 53 bits of a 64-bit linear congruential sequence from `seed`.
    fn uniform_noise(len: usize, seed: u64) -> Vec<f64> {
        let mut state = seed;
        (0..len)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    #[test]
    fn pure_gain_and_delay_are_recovered() {
        // y[k] = 2 x[k − 3]: H1 = 2 e^{−iω·3/fs} exactly (circular effects
        // average out for white-ish input; a deterministic pseudo-random input).
        let fs = 100.0;
        let x = uniform_noise(20_000, 12345);
        let y: Vec<f64> = (0..x.len())
            .map(|k| if k >= 3 { 2.0 * x[k - 3] } else { 0.0 })
            .collect();
        let opts = WelchOptions {
            segment_len: 256,
            ..WelchOptions::default()
        };
        let est = welch_transfer(&x, &y, fs, &opts).unwrap();
        for (k, (&f, h)) in est
            .freqs_hz
            .iter()
            .zip(&est.h1)
            .enumerate()
            .skip(1)
            .take(100)
        {
            let want = C64::from_polar(2.0, -2.0 * PI * f * 3.0 / fs);
            // The delay leaks 3/256 of each segment: ~1 % bias at most.
            assert!((h - want).norm() < 0.03 * 2.0, "k = {k}: {h} vs {want}");
            assert!(est.coherence[k] > 0.95);
        }
    }

    #[test]
    fn white_noise_psd_integrates_to_variance() {
        let x = uniform_noise(50_000, 99);
        let fs = 200.0;
        let est = welch_transfer(&x, &x, fs, &WelchOptions::default()).unwrap();
        let df = fs / 1024.0;
        let var: f64 = est.input_psd.iter().sum::<f64>() * df;
        // Uniform on [−½, ½]: variance 1/12 (Parseval, within the estimate's scatter).
        assert!((var - 1.0 / 12.0).abs() < 0.01 / 12.0 * 5.0, "{var}");
    }

    #[test]
    fn bad_options_are_reported() {
        let x = vec![0.0; 100];
        // The option the estimate refuses, if it refuses one.
        let refused = |opts: &WelchOptions| match welch_transfer(&x, &x, 10.0, opts) {
            Err(Error::BadOption { option, .. }) => Some(option),
            _ => None,
        };
        let opts = WelchOptions {
            segment_len: 200,
            ..WelchOptions::default()
        };
        assert_eq!(refused(&opts), Some("segment_len"));
        let opts = WelchOptions {
            segment_len: 50,
            overlap: 1.0,
            ..WelchOptions::default()
        };
        assert_eq!(refused(&opts), Some("overlap"));
        assert!(matches!(
            welch_transfer(&x, &x[..99], 10.0, &opts),
            Err(Error::SeriesLength { .. })
        ));
        let mut y = x.clone();
        y[7] = f64::INFINITY;
        let opts = WelchOptions {
            segment_len: 50,
            ..WelchOptions::default()
        };
        assert!(matches!(
            welch_transfer(&x, &y, 10.0, &opts),
            Err(Error::NonFiniteSample { index: 7, .. })
        ));
    }
}
