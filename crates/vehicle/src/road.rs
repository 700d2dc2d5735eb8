//! Road inputs: speed humps, sequences of humps and ISO 8608 random profiles,
//! turned into base motions (displacement and velocity) at each wheel.

use std::f64::consts::PI;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use realfft::RealFftPlanner;
use realfft::num_complex::Complex;
use serde::{Deserialize, Serialize};

use crate::error::{BadValue, Error, Result, finite, positive};

/// One speed hump, its profile a function of the distance `s` from its start.
///
/// Every shape starts and ends at height zero and lies in `0 ≤ s ≤ length()`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Hump {
    /// Flat platform with straight ramps (the speed-hump thesis, Eq. 2.5 and Table 2.1).
    FlatPlatform {
        /// Height (m).
        height: f64,
        /// Length of the ascending ramp (m).
        ramp_up: f64,
        /// Length of the plateau (m).
        plateau: f64,
        /// Length of the descending ramp (m).
        ramp_down: f64,
    },
    /// Rounded profile, a half sine `h sin(π s / l)` (the speed-hump thesis, Eq. 2.6 with
    /// the missing `t` restored, Table 2.2).
    Rounded {
        /// Height (m).
        height: f64,
        /// Length (m).
        length: f64,
    },
    /// Circular arc of chord `length` and rise `height` (needs `height ≤ length/2`).
    Circular {
        /// Height (m).
        height: f64,
        /// Length (m).
        length: f64,
    },
    /// Parabola `4 h s (l − s) / l²`.
    Parabolic {
        /// Height (m).
        height: f64,
        /// Length (m).
        length: f64,
    },
    /// Sinusoidal (smooth) hump `h sin²(π s / l)`: zero slope at both ends.
    Sinusoidal {
        /// Height (m).
        height: f64,
        /// Length (m).
        length: f64,
    },
    /// Flat-topped hump with smooth half-cosine ramps of equal length (a
    /// speed table); the straight-ramp variant is [`Hump::FlatPlatform`].
    FlatTopped {
        /// Height (m).
        height: f64,
        /// Length of each ramp (m).
        ramp: f64,
        /// Length of the plateau (m).
        plateau: f64,
    },
}

impl Hump {
    /// The flat platform of the speed-hump thesis, Table 2.1: h = 0.08 m, 1 m ramps, 10 m plateau.
    pub fn seed_flat_platform() -> Hump {
        Hump::FlatPlatform {
            height: 0.08,
            ramp_up: 1.0,
            plateau: 10.0,
            ramp_down: 1.0,
        }
    }

    /// The rounded profile of the speed-hump thesis, Table 2.2: h = 0.05 m, l = 0.96 m.
    pub fn seed_rounded() -> Hump {
        Hump::Rounded {
            height: 0.05,
            length: 0.96,
        }
    }

    /// Height of the hump (m).
    pub fn height(&self) -> f64 {
        match *self {
            Hump::FlatPlatform { height, .. }
            | Hump::Rounded { height, .. }
            | Hump::Circular { height, .. }
            | Hump::Parabolic { height, .. }
            | Hump::Sinusoidal { height, .. }
            | Hump::FlatTopped { height, .. } => height,
        }
    }

    /// Overall length along the road (m).
    pub fn length(&self) -> f64 {
        match *self {
            Hump::FlatPlatform {
                ramp_up,
                plateau,
                ramp_down,
                ..
            } => ramp_up + plateau + ramp_down,
            Hump::Rounded { length, .. }
            | Hump::Circular { length, .. }
            | Hump::Parabolic { length, .. }
            | Hump::Sinusoidal { length, .. } => length,
            Hump::FlatTopped { ramp, plateau, .. } => 2.0 * ramp + plateau,
        }
    }

    /// Checks the geometry: positive height and lengths (a plateau may be
    /// zero), circular arcs no more than a half circle.
    ///
    /// # Errors
    /// [`Error::BadValue`] naming the shape and field.
    pub fn validate(&self) -> Result<()> {
        let item = || format!("{} hump", self.shape_name());
        positive(item, "height", self.height())?;
        match *self {
            Hump::FlatPlatform {
                ramp_up,
                plateau,
                ramp_down,
                ..
            } => {
                positive(item, "ramp_up", ramp_up)?;
                positive(item, "ramp_down", ramp_down)?;
                crate::error::non_negative(item, "plateau", plateau)?;
            }
            Hump::FlatTopped { ramp, plateau, .. } => {
                positive(item, "ramp", ramp)?;
                crate::error::non_negative(item, "plateau", plateau)?;
            }
            Hump::Circular { height, length } => {
                positive(item, "length", length)?;
                if height > 0.5 * length {
                    return Err(BadValue {
                        item: item(),
                        field: "height",
                        expected: "must not exceed half the length (a half circle)",
                        value: height,
                    }
                    .into());
                }
            }
            Hump::Rounded { length, .. }
            | Hump::Parabolic { length, .. }
            | Hump::Sinusoidal { length, .. } => {
                positive(item, "length", length)?;
            }
        }
        Ok(())
    }

    fn shape_name(&self) -> &'static str {
        match self {
            Hump::FlatPlatform { .. } => "flat_platform",
            Hump::Rounded { .. } => "rounded",
            Hump::Circular { .. } => "circular",
            Hump::Parabolic { .. } => "parabolic",
            Hump::Sinusoidal { .. } => "sinusoidal",
            Hump::FlatTopped { .. } => "flat_topped",
        }
    }

    /// Height (m) and slope dh/ds (m/m) at distance `s` (m) from the hump's
    /// start; zero outside `0 ≤ s ≤ length()`.
    pub fn height_slope(&self, s: f64) -> (f64, f64) {
        if !(0.0..=self.length()).contains(&s) {
            return (0.0, 0.0);
        }
        match *self {
            Hump::FlatPlatform {
                height: h,
                ramp_up,
                plateau,
                ramp_down,
            } => {
                // Eq. 2.5 written in distance s = V t.
                if s < ramp_up {
                    (h * s / ramp_up, h / ramp_up)
                } else if s <= ramp_up + plateau {
                    (h, 0.0)
                } else {
                    let r = ramp_up + plateau + ramp_down - s;
                    (h * r / ramp_down, -h / ramp_down)
                }
            }
            Hump::Rounded { height: h, length } => {
                let w = PI / length;
                (h * (w * s).sin(), h * w * (w * s).cos())
            }
            Hump::Circular { height: h, length } => {
                let r = (0.25 * length * length + h * h) / (2.0 * h);
                let d = s - 0.5 * length;
                let root = (r * r - d * d).max(0.0).sqrt();
                let slope = if root > 0.0 { -d / root } else { 0.0 };
                ((root - (r - h)).max(0.0), slope)
            }
            Hump::Parabolic { height: h, length } => {
                let l2 = length * length;
                (
                    4.0 * h * s * (length - s) / l2,
                    4.0 * h * (length - 2.0 * s) / l2,
                )
            }
            Hump::Sinusoidal { height: h, length } => {
                let w = PI / length;
                let sn = (w * s).sin();
                (h * sn * sn, h * w * (2.0 * w * s).sin())
            }
            Hump::FlatTopped {
                height: h,
                ramp,
                plateau,
            } => {
                let w = PI / ramp;
                if s < ramp {
                    (0.5 * h * (1.0 - (w * s).cos()), 0.5 * h * w * (w * s).sin())
                } else if s <= ramp + plateau {
                    (h, 0.0)
                } else {
                    let r = 2.0 * ramp + plateau - s;
                    (
                        0.5 * h * (1.0 - (w * r).cos()),
                        -0.5 * h * w * (w * r).sin(),
                    )
                }
            }
        }
    }
}

/// A hump placed on the road.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlacedHump {
    /// Distance of the hump's start from the front wheel's position at t = 0 (m).
    pub start: f64,
    /// The hump.
    pub hump: Hump,
}

/// ISO 8608 road class, A (very good) to H (very poor).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum RoadClass {
    /// G_d(n0) = 16·10⁻⁶ m³.
    A,
    /// G_d(n0) = 64·10⁻⁶ m³.
    B,
    /// G_d(n0) = 256·10⁻⁶ m³.
    C,
    /// G_d(n0) = 1024·10⁻⁶ m³.
    D,
    /// G_d(n0) = 4096·10⁻⁶ m³.
    E,
    /// G_d(n0) = 16384·10⁻⁶ m³.
    F,
    /// G_d(n0) = 65536·10⁻⁶ m³.
    G,
    /// G_d(n0) = 262144·10⁻⁶ m³.
    H,
}

impl RoadClass {
    /// All classes, A to H.
    pub const ALL: [RoadClass; 8] = [
        RoadClass::A,
        RoadClass::B,
        RoadClass::C,
        RoadClass::D,
        RoadClass::E,
        RoadClass::F,
        RoadClass::G,
        RoadClass::H,
    ];

    /// Displacement PSD at n0 = 0.1 cycle/m (m³): the geometric mean of the
    /// class, `16·4^i · 10⁻⁶` for class index i (ISO 8608, Table 1).
    pub fn psd_at_n0(self) -> f64 {
        16.0e-6 * 4f64.powi(self as i32)
    }

    /// The class for a letter `A`–`H` (either case).
    pub fn from_letter(letter: &str) -> Option<RoadClass> {
        let l = letter.trim().to_ascii_uppercase();
        RoadClass::ALL.into_iter().find(|c| c.letter() == l)
    }

    /// The class letter.
    pub fn letter(self) -> &'static str {
        ["A", "B", "C", "D", "E", "F", "G", "H"][self as usize]
    }
}

/// Reference spatial frequency of ISO 8608 (cycle/m).
pub const ISO8608_N0: f64 = 0.1;

/// An ISO 8608 random road, generated by inverse FFT with random phases:
/// `h(s) = Σ A_k cos(2π n_k s + φ_k)` with `A_k = √(2 G_d(n_k) Δn)`,
/// `n_k = k/L`, `φ_k` uniform from a ChaCha8 generator seeded with `seed`.
///
/// The profile is periodic with period [`RandomRoad::period`]; the same
/// parameters always give the same profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomRoad {
    /// Road class.
    pub class: RoadClass,
    /// Generator seed.
    #[serde(default)]
    pub seed: u64,
    /// Minimum profile length (m); rounded up to a power-of-two number of samples.
    #[serde(default = "default_length")]
    pub length: f64,
    /// Sample spacing (m); must resolve `max_freq_cpm` (spacing < 1/(2 n_max)).
    #[serde(default = "default_spacing")]
    pub spacing: f64,
    /// Lowest spatial frequency generated (cycle/m).
    #[serde(default = "default_min_freq")]
    pub min_freq_cpm: f64,
    /// Highest spatial frequency generated (cycle/m).
    #[serde(default = "default_max_freq")]
    pub max_freq_cpm: f64,
    /// Waviness w of `G_d(n) = G_d(n0) (n/n0)^−w` (ISO 8608: 2).
    #[serde(default = "default_waviness")]
    pub waviness: f64,
}

fn default_length() -> f64 {
    2000.0
}
fn default_spacing() -> f64 {
    0.02
}
fn default_min_freq() -> f64 {
    0.01
}
fn default_max_freq() -> f64 {
    10.0
}
fn default_waviness() -> f64 {
    2.0
}

impl RandomRoad {
    /// A class `class` road with seed `seed` and the defaults: at least
    /// 2000 m, 0.02 m spacing, 0.01–10 cycle/m, waviness 2.
    pub fn new(class: RoadClass, seed: u64) -> RandomRoad {
        RandomRoad {
            class,
            seed,
            length: default_length(),
            spacing: default_spacing(),
            min_freq_cpm: default_min_freq(),
            max_freq_cpm: default_max_freq(),
            waviness: default_waviness(),
        }
    }

    /// The one-sided displacement PSD `G_d(n)` (m³) at `n` cycle/m.
    pub fn psd(&self, n: f64) -> f64 {
        self.class.psd_at_n0() * (n / ISO8608_N0).powf(-self.waviness)
    }

    /// Number of samples (a power of two covering `length`).
    pub fn n_samples(&self) -> usize {
        let n = (self.length / self.spacing).ceil().max(2.0) as usize;
        n.next_power_of_two()
    }

    /// The period of the generated profile (m).
    pub fn period(&self) -> f64 {
        self.n_samples() as f64 * self.spacing
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// [`Error::BadValue`] for non-positive length, spacing or frequencies,
    /// `min_freq_cpm ≥ max_freq_cpm`, a spacing too coarse for `max_freq_cpm`,
    /// or more than 2²⁶ samples.
    pub fn validate(&self) -> Result<()> {
        let item = || format!("ISO 8608 class {} road", self.class.letter());
        positive(item, "length", self.length)?;
        positive(item, "spacing", self.spacing)?;
        positive(item, "min_freq_cpm", self.min_freq_cpm)?;
        positive(item, "max_freq_cpm", self.max_freq_cpm)?;
        finite(item, "waviness", self.waviness)?;
        if self.min_freq_cpm >= self.max_freq_cpm {
            return Err(BadValue {
                item: item(),
                field: "min_freq_cpm",
                expected: "must be below max_freq_cpm",
                value: self.min_freq_cpm,
            }
            .into());
        }
        if self.max_freq_cpm * self.spacing >= 0.5 {
            return Err(BadValue {
                item: item(),
                field: "spacing",
                expected: "must be below 1/(2 max_freq_cpm)",
                value: self.spacing,
            }
            .into());
        }
        if self.length / self.spacing > (1u64 << 26) as f64 {
            return Err(BadValue {
                item: item(),
                field: "length",
                expected: "gives more than 2^26 samples at this spacing",
                value: self.length,
            }
            .into());
        }
        Ok(())
    }

    /// Generates the sampled profile (heights and exact spectral slopes).
    ///
    /// # Errors
    /// As [`RandomRoad::validate`].
    pub fn generate(&self) -> Result<SampledProfile> {
        self.validate()?;
        let n = self.n_samples();
        let period = n as f64 * self.spacing;
        let dn = 1.0 / period;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let half = n / 2;
        let mut spec_h = vec![Complex::new(0.0, 0.0); half + 1];
        let mut spec_s = vec![Complex::new(0.0, 0.0); half + 1];
        // Bins 1..half−1 only: the DC and Nyquist bins must stay real.
        for k in 1..half {
            // One phase per bin, drawn for every bin, so that the phase of a
            // given frequency does not depend on the band limits.
            let phi: f64 = rng.random::<f64>() * 2.0 * PI;
            let nk = k as f64 * dn;
            if nk < self.min_freq_cpm || nk > self.max_freq_cpm {
                continue;
            }
            // x_j = Σ_k A_k cos(2π k j / N + φ_k) from the unnormalized c2r
            // transform needs X_k = A_k e^{iφ}/2.
            let amp = (2.0 * self.psd(nk) * dn).sqrt();
            let x = Complex::from_polar(0.5 * amp, phi);
            spec_h[k] = x;
            spec_s[k] = x * Complex::new(0.0, 2.0 * PI * nk);
        }
        let mut planner = RealFftPlanner::<f64>::new();
        let inv = planner.plan_fft_inverse(n);
        let mut heights = vec![0.0; n];
        let mut slopes = vec![0.0; n];
        let fft_err = |e: realfft::FftError| Error::Numerics {
            stage: "ISO 8608 inverse FFT",
            message: e.to_string(),
        };
        inv.process(&mut spec_h, &mut heights).map_err(fft_err)?;
        inv.process(&mut spec_s, &mut slopes).map_err(fft_err)?;
        Ok(SampledProfile {
            spacing: self.spacing,
            heights,
            slopes,
        })
    }
}

/// A periodic road profile sampled at uniform spacing, with its slope.
///
/// Between samples, height and slope come from the cubic Hermite interpolant
/// of the sampled heights and slopes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampledProfile {
    /// Sample spacing (m).
    pub spacing: f64,
    /// Heights (m), sample j at `s = j·spacing`.
    pub heights: Vec<f64>,
    /// Slopes dh/ds (m/m) at the same points.
    pub slopes: Vec<f64>,
}

impl SampledProfile {
    /// Checks spacing and lengths.
    ///
    /// # Errors
    /// [`Error::BadValue`] for a non-positive spacing, fewer than two samples
    /// or slopes of another length than heights.
    pub fn validate(&self) -> Result<()> {
        positive(|| "sampled profile".into(), "spacing", self.spacing)?;
        if self.heights.len() < 2 || self.slopes.len() != self.heights.len() {
            return Err(BadValue {
                item: "sampled profile".into(),
                field: "slopes",
                expected: "must have as many samples as heights (at least 2)",
                value: self.slopes.len() as f64,
            }
            .into());
        }
        Ok(())
    }

    /// Height (m) and slope (m/m) at distance `s` (m), the profile repeating
    /// with period `len · spacing`.
    pub fn height_slope(&self, s: f64) -> (f64, f64) {
        let n = self.heights.len();
        let period = n as f64 * self.spacing;
        let u = s.rem_euclid(period) / self.spacing;
        let j = (u.floor() as usize).min(n - 1);
        let t = u - j as f64;
        let j1 = (j + 1) % n;
        let (h0, h1) = (self.heights[j], self.heights[j1]);
        let (m0, m1) = (
            self.slopes[j] * self.spacing,
            self.slopes[j1] * self.spacing,
        );
        let t2 = t * t;
        let t3 = t2 * t;
        let h = (2.0 * t3 - 3.0 * t2 + 1.0) * h0
            + (t3 - 2.0 * t2 + t) * m0
            + (-2.0 * t3 + 3.0 * t2) * h1
            + (t3 - t2) * m1;
        let dh = (6.0 * t2 - 6.0 * t) * h0
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (-6.0 * t2 + 6.0 * t) * h1
            + (3.0 * t2 - 2.0 * t) * m1;
        (h, dh / self.spacing)
    }
}

/// A road: what the wheels run over. `s = 0` is the front wheel's position at
/// t = 0; the rear wheel is a wheelbase behind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Road {
    /// A flat road (no input).
    Flat,
    /// One or more humps on a flat road (a sequence; overlapping humps add).
    Humps {
        /// The humps.
        humps: Vec<PlacedHump>,
    },
    /// An ISO 8608 random road, generated when the road is prepared.
    Iso8608(RandomRoad),
    /// A sampled profile (periodic).
    Sampled(SampledProfile),
}

impl Road {
    /// One hump starting under the front wheel at t = 0 (as the speed-hump thesis does).
    pub fn hump(hump: Hump) -> Road {
        Road::Humps {
            humps: vec![PlacedHump { start: 0.0, hump }],
        }
    }

    /// `count` copies of `hump`, the first at `start`, starts `pitch` apart (m).
    pub fn hump_sequence(hump: Hump, count: usize, start: f64, pitch: f64) -> Road {
        Road::Humps {
            humps: (0..count)
                .map(|i| PlacedHump {
                    start: start + i as f64 * pitch,
                    hump,
                })
                .collect(),
        }
    }

    /// The speed-hump thesis rounded hump (Eq. 2.6) under the front wheel at t = 0.
    pub fn seed_rounded_hump() -> Road {
        Road::hump(Hump::seed_rounded())
    }

    /// The speed-hump thesis flat platform (Eq. 2.5) under the front wheel at t = 0.
    pub fn seed_flat_platform() -> Road {
        Road::hump(Hump::seed_flat_platform())
    }

    /// A road by name, as the command line gives it: `flat`, `rounded-hump`,
    /// `flat-platform` (the speed-hump thesis humps), `iso8608:C` or `iso8608:C:SEED`.
    ///
    /// # Errors
    /// [`Error::UnknownRoad`] for any other name.
    pub fn parse(name: &str) -> Result<Road> {
        let unknown = |msg: &str| Error::UnknownRoad {
            name: name.to_owned(),
            message: msg.to_owned(),
        };
        match name.trim() {
            "flat" => Ok(Road::Flat),
            "rounded-hump" => Ok(Road::seed_rounded_hump()),
            "flat-platform" => Ok(Road::seed_flat_platform()),
            other => {
                let mut parts = other.split(':');
                if parts.next() != Some("iso8608") {
                    return Err(unknown(
                        "expected flat, rounded-hump, flat-platform, iso8608:CLASS or iso8608:CLASS:SEED",
                    ));
                }
                let class = parts
                    .next()
                    .and_then(RoadClass::from_letter)
                    .ok_or_else(|| unknown("the ISO 8608 class must be one letter A to H"))?;
                let seed = match parts.next() {
                    None => 0,
                    Some(s) => s
                        .parse()
                        .map_err(|_| unknown("the seed must be a non-negative integer"))?,
                };
                if parts.next().is_some() {
                    return Err(unknown("too many `:` fields"));
                }
                Ok(Road::Iso8608(RandomRoad::new(class, seed)))
            }
        }
    }

    /// Validates the road and prepares it for evaluation (generates a random
    /// profile once).
    ///
    /// # Errors
    /// [`Error::BadValue`] for bad hump geometry or random-road parameters.
    pub fn profile(&self) -> Result<RoadProfile> {
        match self {
            Road::Flat => Ok(RoadProfile::Humps(Vec::new())),
            Road::Humps { humps } => {
                for h in humps {
                    h.hump.validate()?;
                    finite(|| "placed hump".into(), "start", h.start)?;
                }
                Ok(RoadProfile::Humps(humps.clone()))
            }
            Road::Iso8608(r) => Ok(RoadProfile::Sampled(r.generate()?)),
            Road::Sampled(p) => {
                p.validate()?;
                Ok(RoadProfile::Sampled(p.clone()))
            }
        }
    }
}

/// A validated road ready to evaluate (see [`Road::profile`]).
#[derive(Debug, Clone, PartialEq)]
pub enum RoadProfile {
    /// Humps on a flat road (none: flat).
    Humps(Vec<PlacedHump>),
    /// A sampled periodic profile.
    Sampled(SampledProfile),
}

impl RoadProfile {
    /// Height (m) and slope (m/m) at distance `s` (m).
    pub fn height_slope(&self, s: f64) -> (f64, f64) {
        match self {
            RoadProfile::Humps(humps) => humps.iter().fold((0.0, 0.0), |(h, d), p| {
                let (hh, dd) = p.hump.height_slope(s - p.start);
                (h + hh, d + dd)
            }),
            RoadProfile::Sampled(p) => p.height_slope(s),
        }
    }

    /// The base motions at both wheels of a vehicle with `wheelbase` (m)
    /// travelling at `speed` (m/s): `n` samples at `sample_rate` (Hz) from
    /// t = 0. The front wheel is at `s = V t`, the rear at `s = V t − wheelbase`
    /// (delayed by wheelbase / V); velocity is `V · slope`.
    pub fn wheel_inputs(
        &self,
        speed: f64,
        wheelbase: f64,
        n: usize,
        sample_rate: f64,
    ) -> WheelInputs {
        let mut w = WheelInputs {
            sample_rate,
            front_displacement: Vec::with_capacity(n),
            front_velocity: Vec::with_capacity(n),
            rear_displacement: Vec::with_capacity(n),
            rear_velocity: Vec::with_capacity(n),
        };
        for i in 0..n {
            let s = speed * i as f64 / sample_rate;
            let (hf, df) = self.height_slope(s);
            let (hr, dr) = self.height_slope(s - wheelbase);
            w.front_displacement.push(hf);
            w.front_velocity.push(speed * df);
            w.rear_displacement.push(hr);
            w.rear_velocity.push(speed * dr);
        }
        w
    }
}

/// Base motions at the two wheels, sampled uniformly from t = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WheelInputs {
    /// Sample rate (Hz).
    pub sample_rate: f64,
    /// Road height under the front tyre (m).
    pub front_displacement: Vec<f64>,
    /// Its rate (m/s).
    pub front_velocity: Vec<f64>,
    /// Road height under the rear tyre (m).
    pub rear_displacement: Vec<f64>,
    /// Its rate (m/s).
    pub rear_velocity: Vec<f64>,
}
