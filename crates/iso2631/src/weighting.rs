//! Frequency weightings of ISO 2631-1:1997 Annex A (and ISO 8041-1, ISO 2631-2,
//! ISO 2631-4, ISO 5349-1): the analog transfer functions that define them.

use std::f64::consts::{PI, SQRT_2};

use num_complex::Complex64;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::filter::WeightingFilter;

/// A frequency weighting of ISO 2631 / ISO 8041-1.
///
/// The analog transfer function `H(s) = Hh·Hl·Ht·Hs` (ISO 2631-1:1997 Annex A,
/// ISO 8041-1:2017 formulae (1)–(5)) is the definition; [`Weighting::response`]
/// evaluates it at any frequency and [`Weighting::filter`] builds a digital
/// filter for time series.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Weighting {
    /// ISO 2631-1 vertical (z) on the seat, feet, standing; health, comfort, perception.
    Wk,
    /// ISO 2631-1 horizontal (x, y) on the seat, standing, recumbent.
    Wd,
    /// ISO 2631-1 motion sickness (vertical).
    Wf,
    /// ISO 2631-1 seat back, fore-aft (x).
    Wc,
    /// ISO 2631-1 rotational vibration on the seat.
    We,
    /// ISO 2631-1 recumbent, vertical under the head.
    Wj,
    /// ISO 2631-4 / ISO 8041-1 rail ride comfort (vertical), with `K = 1.024`.
    Wb,
    /// ISO 2631-2 vibration in buildings (ISO 8041-1 exact corner frequencies).
    Wm,
    /// ISO 5349-1 hand-arm vibration (ISO 8041-1 exact corner frequencies).
    Wh,
}

/// Parameters of a weighting (ISO 8041-1:2017 Table 3). Frequencies in Hz;
/// `None` means the stage, zero or pole is absent (the table's ∞).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WeightingParameters {
    /// High-pass band-limiting corner `f1` (Hz), 2nd-order Butterworth.
    pub f1: f64,
    /// Low-pass band-limiting corner `f2` (Hz), 2nd-order Butterworth.
    pub f2: f64,
    /// Acceleration–velocity transition zero `f3` (Hz).
    pub f3: Option<f64>,
    /// Acceleration–velocity transition pole `f4` (Hz).
    pub f4: Option<f64>,
    /// Quality factor of the transition pole pair (1).
    pub q4: f64,
    /// Upward-step zero pair `f5` (Hz).
    pub f5: Option<f64>,
    /// Quality factor of the upward-step zeros (1).
    pub q5: f64,
    /// Upward-step pole pair `f6` (Hz).
    pub f6: Option<f64>,
    /// Quality factor of the upward-step poles (1).
    pub q6: f64,
    /// Gain `K` of the transition stage (1).
    pub gain: f64,
}

/// One stage of the analog weighting as a rational function of `s` of degree
/// at most two: `(n0 + n1 s + n2 s²) / (d0 + d1 s + d2 s²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AnalogStage {
    pub(crate) num: [f64; 3],
    pub(crate) den: [f64; 3],
    /// Characteristic frequency (Hz) at which the bilinear transform is pre-warped.
    pub(crate) prewarp_hz: f64,
}

impl AnalogStage {
    fn eval(&self, s: Complex64) -> Complex64 {
        let n = self.num[0] + s * (self.num[1] + s * self.num[2]);
        let d = self.den[0] + s * (self.den[1] + s * self.den[2]);
        n / d
    }
}

/// Ratio of the lowest supported sampling rate to the highest stage frequency
/// (`f2`): the bilinear pre-warp needs every stage frequency below `fs/2`, and
/// the filter error tests (`tests/weighting.rs`) are measured from this rate up.
pub(crate) const MIN_FS_PER_F2: f64 = 2.5;
/// Lowest sampling rate of Wf (Hz), about 16 × its `f2` = 0.63 Hz.
const WF_MIN_FS_HZ: f64 = 10.0;

impl Weighting {
    /// Every weighting, in the order of the enum.
    pub const ALL: [Weighting; 9] = [
        Weighting::Wk,
        Weighting::Wd,
        Weighting::Wf,
        Weighting::Wc,
        Weighting::We,
        Weighting::Wj,
        Weighting::Wb,
        Weighting::Wm,
        Weighting::Wh,
    ];

    /// The weightings of ISO 2631-1:1997 Annex A: Wk, Wd, Wf, Wc, We, Wj
    /// (the first six of [`Weighting::ALL`]).
    pub const ISO_2631_1: &'static [Weighting] = Weighting::ALL.split_at(6).0;

    /// Parses a weighting name, case-insensitive: `"wk"`, `"Wd"`, `"WF"`, ...
    ///
    /// # Errors
    /// [`Error::UnknownWeighting`] for any other name.
    pub fn from_name(name: &str) -> Result<Self> {
        let lower = name.trim().to_ascii_lowercase();
        Self::ALL
            .into_iter()
            .find(|w| w.name().eq_ignore_ascii_case(&lower))
            .ok_or(Error::UnknownWeighting {
                name: name.to_string(),
            })
    }

    /// The conventional name: `"Wk"`, `"Wd"`, ...
    pub fn name(self) -> &'static str {
        match self {
            Weighting::Wk => "Wk",
            Weighting::Wd => "Wd",
            Weighting::Wf => "Wf",
            Weighting::Wc => "Wc",
            Weighting::We => "We",
            Weighting::Wj => "Wj",
            Weighting::Wb => "Wb",
            Weighting::Wm => "Wm",
            Weighting::Wh => "Wh",
        }
    }

    /// The parameters of ISO 8041-1:2017 Table 3 (as collected in
    /// `fixtures/reference/weightings.json`).
    pub fn parameters(self) -> WeightingParameters {
        // Arguments: the band limits (f1, f2), the transition (f3, f4, q4),
        // the upward step (f5, q5, f6, q6) and the gain K; an absent stage's
        // quality factors are NaN.
        let p = |(f1, f2), (f3, f4, q4), (f5, q5, f6, q6), gain| WeightingParameters {
            f1,
            f2,
            f3,
            f4,
            q4,
            f5,
            q5,
            f6,
            q6,
            gain,
        };
        let nan = f64::NAN;
        let band = (0.4, 100.0);
        let no_step = (None, nan, None, nan);
        match self {
            Weighting::Wk => p(
                band,
                (Some(12.5), Some(12.5), 0.63),
                (Some(2.37), 0.91, Some(3.35), 0.91),
                1.0,
            ),
            Weighting::Wd => p(band, (Some(2.0), Some(2.0), 0.63), no_step, 1.0),
            Weighting::Wf => p(
                (0.08, 0.63),
                (None, Some(0.25), 0.86),
                (Some(0.0625), 0.8, Some(0.1), 0.8),
                1.0,
            ),
            Weighting::Wc => p(band, (Some(8.0), Some(8.0), 0.63), no_step, 1.0),
            Weighting::We => p(band, (Some(1.0), Some(1.0), 0.63), no_step, 1.0),
            Weighting::Wj => p(
                band,
                (None, None, nan),
                (Some(3.75), 0.91, Some(5.32), 0.91),
                1.0,
            ),
            Weighting::Wb => p(
                band,
                (Some(16.0), Some(16.0), 0.55),
                (Some(2.5), 0.9, Some(4.0), 0.95),
                1.024,
            ),
            // ISO 8041-1 exact corners: f1 = 10^-0.1, f3 = f4 = 1/(0.028·2π).
            Weighting::Wm => {
                let f34 = 1.0 / (0.028 * 2.0 * PI);
                p(
                    (10f64.powf(-0.1), 100.0),
                    (Some(f34), Some(f34), 0.5),
                    no_step,
                    1.0,
                )
            }
            // ISO 8041-1 exact corners: f1 = 10^0.8, f2 = 10^3.1, f3 = f4 = 100/(2π).
            Weighting::Wh => {
                let f34 = 100.0 / (2.0 * PI);
                p(
                    (10f64.powf(0.8), 10f64.powf(3.1)),
                    (Some(f34), Some(f34), 0.64),
                    no_step,
                    1.0,
                )
            }
        }
    }

    /// The analog stages (high-pass, low-pass, transition, step), each a
    /// rational function of `s`; the transition gain `K` is folded into the
    /// transition stage (or into the low-pass when there is no transition).
    pub(crate) fn stages(self) -> Vec<AnalogStage> {
        let p = self.parameters();
        let w = |f: f64| 2.0 * PI * f;
        let w1 = w(p.f1);
        let w2 = w(p.f2);
        let mut stages = vec![
            // Hh = 1 / (1 + √2 w1/s + (w1/s)²) = s² / (s² + √2 w1 s + w1²)
            AnalogStage {
                num: [0.0, 0.0, 1.0],
                den: [w1 * w1, SQRT_2 * w1, 1.0],
                prewarp_hz: p.f1,
            },
            // Hl = 1 / (1 + √2 s/w2 + (s/w2)²)
            AnalogStage {
                num: [1.0, 0.0, 0.0],
                den: [1.0, SQRT_2 / w2, 1.0 / (w2 * w2)],
                prewarp_hz: p.f2,
            },
        ];
        match p.f4 {
            Some(f4) => {
                let w4 = w(f4);
                let n1 = p.f3.map_or(0.0, |f3| p.gain / w(f3));
                stages.push(AnalogStage {
                    num: [p.gain, n1, 0.0],
                    den: [1.0, 1.0 / (p.q4 * w4), 1.0 / (w4 * w4)],
                    prewarp_hz: f4,
                });
            }
            None => {
                stages[1].num[0] = p.gain;
            }
        }
        if let (Some(f5), Some(f6)) = (p.f5, p.f6) {
            let (w5, w6) = (w(f5), w(f6));
            let g = (w5 / w6) * (w5 / w6);
            stages.push(AnalogStage {
                num: [g, g / (p.q5 * w5), g / (w5 * w5)],
                den: [1.0, 1.0 / (p.q6 * w6), 1.0 / (w6 * w6)],
                // The step is defined by two frequencies; pre-warp at their
                // geometric mean, the centre of the step on a log axis.
                prewarp_hz: (f5 * f6).sqrt(),
            });
        }
        stages
    }

    /// The analog transfer function `H(j2πf)` at `freq_hz` (Hz), a complex
    /// number (1): its modulus is the weighting factor `W(f)`.
    pub fn response(self, freq_hz: f64) -> Complex64 {
        let s = Complex64::new(0.0, 2.0 * PI * freq_hz);
        self.stages()
            .iter()
            .fold(Complex64::new(1.0, 0.0), |h, st| h * st.eval(s))
    }

    /// The weighting factor `W(f) = |H(j2πf)|` (1) at `freq_hz` (Hz).
    pub fn magnitude(self, freq_hz: f64) -> f64 {
        self.response(freq_hz).norm()
    }

    /// The phase of `H(j2πf)` (degrees, in (−180, 180]) at `freq_hz` (Hz).
    pub fn phase_deg(self, freq_hz: f64) -> f64 {
        self.response(freq_hz).arg().to_degrees()
    }

    /// The lowest sampling rate (Hz) [`Weighting::filter`] accepts:
    /// 2.5 × `f2`, the low-pass band limit (250 Hz for the 100 Hz band limit
    /// of Wk, Wd, Wc, We, Wj, Wb, Wm; 3147 Hz for Wh), and 10 Hz for Wf, whose
    /// stages all lie within a factor 10 below `f2` so that the bilinear
    /// warping of its transition stage would otherwise exceed the stated
    /// tolerance near `f2`.
    pub fn min_sample_rate_hz(self) -> f64 {
        match self {
            Weighting::Wf => WF_MIN_FS_HZ,
            _ => MIN_FS_PER_F2 * self.parameters().f2,
        }
    }

    /// A digital filter realizing this weighting at the sampling rate `fs_hz` (Hz).
    ///
    /// # Errors
    /// [`Error::InvalidSampleRate`] if `fs_hz` is not positive and finite;
    /// [`Error::SampleRateTooLow`] below [`Weighting::min_sample_rate_hz`].
    pub fn filter(self, fs_hz: f64) -> Result<WeightingFilter> {
        WeightingFilter::new(self, fs_hz)
    }
}

impl std::fmt::Display for Weighting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Weighting {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Weighting::from_name(s)
    }
}
