//! ISO 2631-5:2004 `S_ed` in one pass over a record of any length.

use crate::error::{Error, Result};
use crate::filter::Cascade;
use crate::spine::{
    ANTI_ALIAS_HZ, Exposure, PeakRun, SPINE_FS_HZ, SedReport, ZNetwork, butterworth4,
    check_rate_2004, is_160_hz, sed_report, xy_model,
};

/// A streaming [`crate::sed_2004`]: seat accelerations (m/s², gravity removed
/// from z) are pushed in slices of any length, and the meter keeps only the
/// filter, model and peak states and the running sums `Σ A⁶` per axis, so
/// hours of recording at kHz rates never have to be held whole.
///
/// Each axis goes through the same steps as [`crate::sed_2004`]: the 75 Hz
/// anti-alias low-pass and linear interpolation to 160 Hz
/// ([`crate::resample_to_160`]), the lumbar model ([`crate::lumbar_xy`],
/// [`crate::lumbar_z`]), the peaks between zero crossings
/// ([`crate::response_peaks`]) and their sixth-power sum. A report at any
/// point equals [`crate::sed_2004`] on the samples pushed so far.
///
/// ```
/// use wbv_iso2631::{Exposure, SedMeter, sed_2004};
///
/// let fs = 1000.0;
/// let z: Vec<f64> = (0..20_000)
///     .map(|i| 4.0 * (2.0 * std::f64::consts::PI * 3.0 * i as f64 / fs).sin())
///     .collect();
/// let mut meter = SedMeter::new(fs, false, false)?;
/// for piece in z.chunks(777) {
///     meter.push(None, None, piece)?;
/// }
/// let streamed = meter.report(Exposure::hours(8.0))?;
/// let whole = sed_2004(None, None, &z, fs, Exposure::hours(8.0))?;
/// assert!((streamed.s_ed - whole.s_ed).abs() <= 1e-12 * whole.s_ed);
/// # Ok::<(), wbv_iso2631::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct SedMeter {
    fs_hz: f64,
    /// Samples pushed per axis.
    n: u64,
    x: Option<AxisDose>,
    y: Option<AxisDose>,
    z: AxisDose,
    /// Work buffers (160 Hz samples, lumbar response) of one push.
    resampled: Vec<f64>,
    lumbar: Vec<f64>,
}

/// The lumbar model of one axis.
#[derive(Debug, Clone)]
enum Lumbar {
    /// x, y: the second-order model of Annex D.3.
    Horizontal(Cascade),
    /// z: the recurrent network of Annex D.4.
    Vertical(ZNetwork),
}

/// One axis: resampler, lumbar model, peak scan and `Σ A⁶`.
#[derive(Debug, Clone)]
struct AxisDose {
    resampler: Resampler,
    lumbar: Lumbar,
    run: PeakRun,
    sum6: f64,
}

/// [`crate::resample_to_160`] one slice at a time: output `m` is at input
/// position `p = m · fs/160`, linearly interpolated between the filtered
/// samples `⌊p⌋` and `⌊p⌋ + 1`.
#[derive(Debug, Clone)]
struct Resampler {
    /// The anti-alias low-pass; `None` at 160 Hz (samples pass unchanged).
    filter: Option<Cascade>,
    ratio: f64,
    /// Index of the next output.
    m: u64,
    /// Index of the next input.
    j: u64,
    /// The last filtered input (index `j − 1`).
    prev: f64,
    filtered: Vec<f64>,
}

impl Resampler {
    fn new(fs_hz: f64) -> Self {
        Resampler {
            filter: (!is_160_hz(fs_hz)).then(|| butterworth4(ANTI_ALIAS_HZ, fs_hz)),
            ratio: fs_hz / SPINE_FS_HZ,
            m: 0,
            j: 0,
            prev: 0.0,
            filtered: Vec::new(),
        }
    }

    /// Appends the 160 Hz samples that `input` completes to `out`.
    fn push(&mut self, input: &[f64], out: &mut Vec<f64>) {
        let Some(filter) = &mut self.filter else {
            out.extend_from_slice(input);
            self.j += input.len() as u64;
            return;
        };
        self.filtered.resize(input.len(), 0.0);
        filter.process_into(input, &mut self.filtered);
        for &v in &self.filtered {
            // Outputs at p < j lie between the samples j − 1 and j.
            loop {
                let p = self.m as f64 * self.ratio;
                if p >= self.j as f64 {
                    break;
                }
                let i = p.floor();
                out.push(self.prev + (p - i) * (v - self.prev));
                self.m += 1;
            }
            self.prev = v;
            self.j += 1;
        }
    }

    /// The outputs the end of the record adds (positions on the last
    /// sample), for a record of the samples pushed so far.
    fn finish(&self, out: &mut Vec<f64>) {
        if self.filter.is_none() || self.j == 0 {
            return;
        }
        let last = self.j - 1;
        let n_out = ((last as f64) / self.ratio).floor() as u64 + 1;
        for _ in self.m..n_out {
            out.push(self.prev);
        }
    }
}

impl AxisDose {
    fn new(fs_hz: f64, lumbar: Lumbar, positive_only: bool) -> Self {
        AxisDose {
            resampler: Resampler::new(fs_hz),
            lumbar,
            run: PeakRun::new(positive_only),
            sum6: 0.0,
        }
    }

    /// Runs 160 Hz seat samples through the lumbar model and the peak scan.
    fn absorb(&mut self, seat_160hz: &[f64], lumbar: &mut Vec<f64>) {
        lumbar.resize(seat_160hz.len(), 0.0);
        match &mut self.lumbar {
            Lumbar::Horizontal(model) => model.process_into(seat_160hz, lumbar),
            Lumbar::Vertical(network) => {
                for (out, &a) in lumbar.iter_mut().zip(seat_160hz) {
                    *out = network.step(a);
                }
            }
        }
        for &v in lumbar.iter() {
            if let Some(peak) = self.run.push(v) {
                self.sum6 += peak.powi(6);
            }
        }
    }

    fn push(&mut self, input: &[f64], resampled: &mut Vec<f64>, lumbar: &mut Vec<f64>) {
        resampled.clear();
        self.resampler.push(input, resampled);
        self.absorb(resampled, lumbar);
    }

    /// `D = (Σ A⁶)^(1/6)` (m/s²) of the record so far, its end included.
    fn dose(&self) -> f64 {
        let mut end = self.clone();
        let mut tail = Vec::new();
        end.resampler.finish(&mut tail);
        end.absorb(&tail, &mut Vec::new());
        let sum6 = end.sum6 + end.run.last().map_or(0.0, |peak| peak.powi(6));
        sum6.powf(1.0 / 6.0)
    }
}

impl SedMeter {
    /// A meter for seat accelerations sampled at `fs_hz` (Hz, at least 160),
    /// z always, x and y if asked for.
    ///
    /// # Errors
    /// [`Error::InvalidSampleRate`], or [`Error::SampleRateTooLow`] below
    /// 160 Hz.
    pub fn new(fs_hz: f64, with_x: bool, with_y: bool) -> Result<SedMeter> {
        check_rate_2004(fs_hz)?;
        Ok(SedMeter {
            fs_hz,
            n: 0,
            x: with_x.then(|| AxisDose::new(fs_hz, Lumbar::Horizontal(xy_model()), false)),
            y: with_y.then(|| AxisDose::new(fs_hz, Lumbar::Horizontal(xy_model()), false)),
            z: AxisDose::new(fs_hz, Lumbar::Vertical(ZNetwork::default()), true),
            resampled: Vec::new(),
            lumbar: Vec::new(),
        })
    }

    /// Consumes the next samples (m/s²) of each axis: `z`, and `x`, `y` of
    /// the same length exactly when the meter was made with them.
    ///
    /// # Errors
    /// [`Error::AxisPresence`] for an axis given to a meter without it or
    /// missing from one with it, [`Error::LengthMismatch`], and
    /// [`Error::NonFiniteSample`] naming the axis and the sample's index in
    /// the whole stream. The meter is unchanged after an error.
    pub fn push(&mut self, x: Option<&[f64]>, y: Option<&[f64]>, z: &[f64]) -> Result<()> {
        for (axis, meter, given) in [("x", &self.x, x), ("y", &self.y, y)] {
            match (meter.is_some(), given) {
                (true, None) | (false, Some(_)) => {
                    return Err(Error::AxisPresence {
                        axis,
                        meter_has: meter.is_some(),
                    });
                }
                (_, Some(s)) if s.len() != z.len() => {
                    return Err(Error::LengthMismatch {
                        signal: axis,
                        len: s.len(),
                        expected: z.len(),
                    });
                }
                _ => {}
            }
        }
        for (axis, s) in [("x", x), ("y", y), ("z", Some(z))] {
            if let Some((i, &value)) = s
                .into_iter()
                .flatten()
                .enumerate()
                .find(|(_, v)| !v.is_finite())
            {
                return Err(Error::NonFiniteSample {
                    signal: axis,
                    index: self.n as usize + i,
                    value,
                });
            }
        }
        let (resampled, lumbar) = (&mut self.resampled, &mut self.lumbar);
        for (axis, s) in [(&mut self.x, x), (&mut self.y, y)] {
            if let (Some(axis), Some(s)) = (axis, s) {
                axis.push(s, resampled, lumbar);
            }
        }
        self.z.push(z, resampled, lumbar);
        self.n += z.len() as u64;
        Ok(())
    }

    /// Samples pushed per axis.
    pub fn samples(&self) -> u64 {
        self.n
    }

    /// The 2004 evaluation of the record pushed so far, for `exposure`
    /// (the meter keeps running).
    ///
    /// # Errors
    /// [`Error::EmptySignal`] before the first sample; an invalid exposure
    /// pattern.
    pub fn report(&self, exposure: Exposure) -> Result<SedReport> {
        if self.n == 0 {
            return Err(Error::EmptySignal { signal: "z" });
        }
        let measured_s = self.n as f64 / self.fs_hz;
        let d_x = self.x.as_ref().map(AxisDose::dose);
        let d_y = self.y.as_ref().map(AxisDose::dose);
        sed_report([d_x, d_y], self.z.dose(), measured_s, exposure)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::resample_to_160;

    /// The resampler fed in pieces, then finished, gives exactly the
    /// samples of [`resample_to_160`] on the whole record, for lengths that
    /// end on an output position and lengths that do not.
    #[test]
    fn pieces_resample_exactly_like_the_whole_record() {
        for (fs, n) in [
            (640.0, 4001),
            (640.0, 4003),
            (1000.0, 2501),
            (2560.0, 16 * 300 + 1),
            (160.0, 777),
        ] {
            let signal: Vec<f64> = (0..n)
                .map(|i| (0.37 * i as f64).sin() + 0.2 * (1.9 * i as f64).cos())
                .collect();
            let whole = resample_to_160(&signal, fs).unwrap();
            let mut resampler = Resampler::new(fs);
            let mut out = Vec::new();
            let mut start = 0;
            for (k, size) in [1usize, 5, 64, 1000, 3].iter().cycle().enumerate() {
                if start >= n || k > 10_000 {
                    break;
                }
                let end = (start + size).min(n);
                resampler.push(&signal[start..end], &mut out);
                start = end;
            }
            resampler.finish(&mut out);
            assert_eq!(out.len(), whole.len(), "{fs} Hz, {n} samples");
            for (i, (a, b)) in out.iter().zip(&whole).enumerate() {
                assert!(
                    a.to_bits() == b.to_bits(),
                    "{fs} Hz, {n} samples, output {i}: {a} vs {b}"
                );
            }
        }
    }
}
