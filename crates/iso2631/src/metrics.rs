//! ISO 2631-1:1997 clause 6 metrics in one pass: weighted r.m.s., running
//! r.m.s. (linear and exponential, τ = 1 s) and MTVV, VDV, crest factor and
//! the ratios that call for the additional methods.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::filter::WeightingFilter;
use crate::fused::{self, LANES, Lanes};
use crate::signal::{check_finite, check_sample_rate};
use crate::weighting::Weighting;

/// Integration time of the running r.m.s. (s), ISO 2631-1 6.3.1 (recommended τ = 1 s).
pub const RUNNING_RMS_TAU_S: f64 = 1.0;
/// Crest factor above which the basic method may underestimate (ISO 2631-1 6.2.1).
pub const CREST_FACTOR_LIMIT: f64 = 9.0;
/// MTVV/a_w above which the additional methods are advised (ISO 2631-1 6.3.3, Eq. 9).
pub const MTVV_RATIO_LIMIT: f64 = 1.5;
/// VDV/(a_w T^¼) above which the additional methods are advised (ISO 2631-1 6.3.3, Eq. 10).
pub const VDV_RATIO_LIMIT: f64 = 1.75;

/// The ISO 2631-1 evaluation of one weighted signal.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Iso2631Report {
    /// The weighting applied, `None` when the signal was weighted beforehand.
    pub weighting: Option<Weighting>,
    /// Sampling rate (Hz).
    pub sample_rate_hz: f64,
    /// Number of samples.
    pub samples: usize,
    /// Duration of the record `T = samples / fs` (s).
    pub duration_s: f64,
    /// Weighted r.m.s. acceleration `a_w` (m/s²), ISO 2631-1 Eq. (1).
    pub a_w: f64,
    /// Vibration dose value `VDV = (∫ a_w⁴ dt)^¼` (m/s^1.75), Eq. (8).
    pub vdv: f64,
    /// Maximum transient vibration value (m/s²): the largest linear running
    /// r.m.s. over τ = 1 s (Eq. 6), over every full window (over the whole
    /// record when it is shorter than τ).
    pub mtvv: f64,
    /// The largest exponential running r.m.s. with τ = 1 s (m/s²), Eq. (7).
    pub mtvv_exp: f64,
    /// Largest absolute weighted acceleration (m/s²).
    pub peak: f64,
    /// Crest factor `peak / a_w` (1).
    pub crest_factor: f64,
    /// `MTVV / a_w` (1), with the linear MTVV.
    pub mtvv_ratio: f64,
    /// `VDV / (a_w T^¼)` (1).
    pub vdv_ratio: f64,
    /// Crest factor above 9.
    pub crest_factor_exceeded: bool,
    /// `MTVV / a_w` above 1.5.
    pub mtvv_ratio_exceeded: bool,
    /// `VDV / (a_w T^¼)` above 1.75.
    pub vdv_ratio_exceeded: bool,
    /// Any of the three flags: ISO 2631-1 asks for the additional methods
    /// (running r.m.s. and VDV) besides a_w.
    pub additional_methods_advised: bool,
    /// Motion sickness dose value `MSDV = (∫ a_w² dt)^½` (m/s^1.5) when the
    /// weighting is Wf (ISO 2631-1 Annex D), else `None`.
    pub msdv: Option<f64>,
}

/// One-pass accumulator of every ISO 2631-1 metric: push samples (m/s²) in
/// any number of calls, ask for the [`Iso2631Report`] at any time. Memory is
/// one τ window of squares (τ·fs values), a buffer of pending samples (at
/// most one fused-path length, 16 MiB; see [`Iso2631Meter::push_slice`]),
/// and once a long slice has been pushed four more τ windows (fused path) or
/// a work buffer of at most 16 MiB, whatever the record length.
#[derive(Debug, Clone)]
pub struct Iso2631Meter {
    filter: Option<WeightingFilter>,
    fs_hz: f64,
    n: u64,
    sum2: f64,
    sum4: f64,
    peak: f64,
    // Linear running r.m.s.: ring of squares over one window and its sum.
    ring: Vec<f64>,
    pos: usize,
    window_sum: f64,
    max_window_sum: f64,
    // Exponential running mean square and its largest value.
    exp_ms: f64,
    max_exp_ms: f64,
    exp_keep: f64,
    exp_gain: f64,
    // Work buffer for long slices (empty until one is pushed).
    work: Vec<f64>,
    // Warm-up length of the fused lane path (usize::MAX: never taken).
    warm_up: usize,
    // Lane rings of the fused path (empty until it is taken).
    lane_ring: Vec<[f64; LANES]>,
    // Samples pushed in short slices, kept until they fill a fused-path
    // length (never more than that).
    pending: Vec<f64>,
}

impl Iso2631Meter {
    /// A meter that weights its input with `weighting` at `fs_hz` (Hz).
    ///
    /// # Errors
    /// An invalid or unsupported sampling rate (see [`Weighting::filter`]).
    pub fn new(fs_hz: f64, weighting: Weighting) -> Result<Self> {
        let filter = weighting.filter(fs_hz)?;
        Ok(Self::build(fs_hz, Some(filter)))
    }

    /// A meter for a signal already frequency-weighted (m/s²) at `fs_hz` (Hz).
    ///
    /// # Errors
    /// [`Error::InvalidSampleRate`], or a rate so low that τ = 1 s holds less
    /// than one sample.
    pub fn for_weighted(fs_hz: f64) -> Result<Self> {
        check_sample_rate(fs_hz)?;
        if fs_hz * RUNNING_RMS_TAU_S < 1.0 {
            return Err(Error::SampleRateTooLow {
                item: "running r.m.s. (τ = 1 s)".to_string(),
                fs_hz,
                min_hz: 1.0 / RUNNING_RMS_TAU_S,
            });
        }
        Ok(Self::build(fs_hz, None))
    }

    fn build(fs_hz: f64, filter: Option<WeightingFilter>) -> Self {
        let window = ((RUNNING_RMS_TAU_S * fs_hz).round() as usize).max(1);
        let dt = 1.0 / fs_hz;
        // Exact update of (1/τ)∫ a² e^{(t−t0)/τ} dt for a² held over each step.
        let keep = (-dt / RUNNING_RMS_TAU_S).exp();
        // Fused path: the filter settles, then keep^k falls below 1e-18 (and
        // the ring of one window fills).
        let exp_settle = ((1e-18f64).ln() / keep.ln()).ceil();
        let warm_up = match &filter {
            Some(f) if f.settle_samples() != usize::MAX && exp_settle < 1e12 => f
                .settle_samples()
                .saturating_add((exp_settle as usize).max(window)),
            _ => usize::MAX,
        };
        Iso2631Meter {
            filter,
            fs_hz,
            n: 0,
            sum2: 0.0,
            sum4: 0.0,
            peak: 0.0,
            ring: vec![0.0; window],
            pos: 0,
            window_sum: 0.0,
            max_window_sum: 0.0,
            exp_ms: 0.0,
            max_exp_ms: 0.0,
            exp_keep: keep,
            exp_gain: 1.0 - keep,
            work: Vec::new(),
            warm_up,
            lane_ring: Vec::new(),
            pending: Vec::new(),
        }
    }

    /// Length up to which short pushes are collected before they are
    /// consumed: the fused-path length, 0 (no collecting) when that exceeds
    /// 2²¹ samples (16 MiB) or the meter has no weighting.
    fn collect_up_to(&self) -> usize {
        match self.fused_from() {
            f if f <= 1 << 21 => f,
            _ => 0,
        }
    }

    /// A copy without the work buffers, its pending samples consumed.
    fn settled(&self) -> Self {
        let mut m = Iso2631Meter {
            filter: self.filter.clone(),
            ring: self.ring.clone(),
            work: Vec::new(),
            lane_ring: Vec::new(),
            pending: Vec::new(),
            ..*self
        };
        m.consume(&self.pending);
        m
    }

    /// The slice length from which [`Iso2631Meter::push_slice`] takes the
    /// fused lane path (each stretch at least half the warm-up long).
    pub(crate) fn fused_from(&self) -> usize {
        let w = self.warm_up;
        w.checked_mul(LANES / 2 + 1)
            .map_or(usize::MAX, |v| v.max(4096) + LANES)
    }

    /// Weighting and every accumulation over `LANES` stretches of `samples`
    /// side by side (see `fused`); the tail that does not fill the lanes
    /// goes through the ordinary path. Needs a full window consumed already.
    fn push_fused(&mut self, samples: &[f64]) {
        let Some(filter) = self.filter.as_mut() else {
            return;
        };
        let w = self.warm_up;
        let m = (samples.len() - w) / LANES;
        let used = w + LANES * m;
        let coefs = filter.fused_coefs(self.exp_keep);
        let state = filter.state_mut();
        let egain = self.exp_gain;
        let mut st = Lanes::zero();
        st.filt = fused::lanes_from_state(&coefs, state);
        st.ms[0] = self.exp_ms / egain;
        st.wsum[0] = self.window_sum;
        st.peak[0] = self.peak * self.peak;
        st.max_w[0] = self.max_window_sum;
        st.max_ms[0] = self.max_exp_ms / egain;
        let len = self.ring.len();
        let mut ring = std::mem::take(&mut self.lane_ring);
        ring.clear();
        ring.resize(len, [0.0; LANES]);
        for (row, v) in ring.iter_mut().zip(&self.ring) {
            row[0] = *v;
        }
        let (mut t, mut pos) = (0, self.pos);
        let total = w + m;
        while t < total {
            let stop = if t < w { w } else { total };
            let end = stop.min(t + (len - pos));
            let run = fused::Run {
                x: samples,
                m,
                t0: t,
                pos,
                len: end - t,
            };
            fused::advance(&coefs, &mut st, run, &mut ring);
            pos += end - t;
            if pos == len {
                pos = 0;
            }
            if end == w {
                st.end_warm_up();
            }
            t = end;
        }
        let last = LANES - 1;
        *state = fused::state_of_lane(&coefs, &st.filt, last);
        for (v, row) in self.ring.iter_mut().zip(&ring) {
            *v = row[last];
        }
        self.lane_ring = ring;
        self.pos = pos;
        self.exp_ms = egain * st.ms[last];
        self.window_sum = st.wsum[last];
        self.sum2 += st.s2.iter().sum::<f64>();
        self.sum4 += st.s4.iter().sum::<f64>();
        self.peak = st.peak.iter().fold(0.0, |a, &b| f64::max(a, b)).sqrt();
        self.max_window_sum = st.max_w.iter().fold(0.0, |a, &b| f64::max(a, b));
        self.max_exp_ms = egain * st.max_ms.iter().fold(0.0, |a, &b| f64::max(a, b));
        self.n += used as u64;
        self.consume(&samples[used..]);
    }

    /// Consumes samples (m/s²). Non-finite samples are the caller's to reject
    /// (see [`crate::check_finite`]); they would propagate to every metric.
    ///
    /// Long slices (at least about three warm-up lengths, see below; 2.3·10⁵
    /// samples for Wk at 1 kHz) take a fused path: the slice is cut into four
    /// stretches weighted and accumulated side by side in one pass, in SIMD
    /// registers (AVX2 and FMA where the processor has them, chosen at run
    /// time). Every stretch after the first starts from rest a warm-up length
    /// before its own samples: the settling length of the weighting (its free
    /// response down by 10⁻¹⁸) plus that of the exponential running mean
    /// square (41.5 τ); the results equal those of the sample-by-sample path
    /// to rounding. Slices too short for it but at least
    /// [`WeightingFilter::lane_chunk`] long are weighted in pieces of that
    /// length (a work buffer of at most 16 MiB, kept for later calls); short
    /// ones in pieces of 2048 samples on the stack.
    ///
    /// Slices shorter than the fused-path length are collected (copied into
    /// a buffer of that length, at most 16 MiB) and consumed together once
    /// they fill it, so that a stream pushed in small pieces, or sample by
    /// sample, takes the fused path too; [`Iso2631Meter::report`] and
    /// [`Iso2631Meter::samples`] count the collected samples.
    pub fn push_slice(&mut self, samples: &[f64]) {
        let full = self.collect_up_to();
        let mut rest = samples;
        if !self.pending.is_empty() || rest.len() < full {
            let take = (full - self.pending.len()).min(rest.len());
            self.pending.extend_from_slice(&rest[..take]);
            rest = &rest[take..];
            if self.pending.len() < full {
                return;
            }
            let buf = std::mem::take(&mut self.pending);
            self.consume(&buf);
            self.pending = buf;
            self.pending.clear();
        }
        if rest.len() >= full {
            self.consume(rest);
        } else {
            self.pending.extend_from_slice(rest);
        }
    }

    /// Weights and accumulates `samples` now (see [`Iso2631Meter::push_slice`]).
    fn consume(&mut self, samples: &[f64]) {
        const CHUNK: usize = 2048;
        if samples.len() >= self.fused_from() {
            // The fused path counts every window as full.
            let head = (self.ring.len() as u64).saturating_sub(self.n) as usize;
            if head > 0 {
                self.consume(&samples[..head]);
            }
            return self.push_fused(&samples[head..]);
        }
        let long = self
            .filter
            .as_ref()
            .map(|f| f.lane_chunk())
            .filter(|&c| samples.len() >= c);
        if let Some(chunk) = long {
            let mut buf = std::mem::take(&mut self.work);
            buf.resize(chunk, 0.0);
            for piece in samples.chunks(chunk) {
                let w = &mut buf[..piece.len()];
                if let Some(f) = &mut self.filter {
                    f.process_slice(piece, w);
                }
                self.accumulate(w);
            }
            self.work = buf;
            return;
        }
        let mut buf = [0.0; CHUNK];
        for chunk in samples.chunks(CHUNK) {
            let w = &mut buf[..chunk.len()];
            match &mut self.filter {
                Some(f) => f.process_slice(chunk, w),
                None => w.copy_from_slice(chunk),
            }
            self.accumulate(w);
        }
    }

    /// Consumes one sample (m/s²).
    pub fn push(&mut self, sample: f64) {
        self.push_slice(std::slice::from_ref(&sample));
    }

    fn accumulate(&mut self, weighted: &[f64]) {
        let len = self.ring.len();
        let mut rest = weighted;
        while !rest.is_empty() {
            // Runs up to the end of the ring so the loops have no wrap test.
            let take = rest.len().min(len - self.pos);
            let (now, later) = rest.split_at(take);
            let pos = self.pos;
            // Sample i of this run ends a full window when n + i + 1 ≥ len;
            // earlier ones do not count for MTVV.
            let full_from = ((len as u64).saturating_sub(self.n + 1)).min(take as u64) as usize;
            let mut ring = std::mem::take(&mut self.ring);
            let (head_r, tail_r) = ring[pos..pos + take].split_at_mut(full_from);
            let (head_x, tail_x) = now.split_at(full_from);
            self.run::<false>(head_x, head_r);
            self.run::<true>(tail_x, tail_r);
            self.ring = ring;
            self.n += take as u64;
            self.pos += take;
            if self.pos == len {
                self.pos = 0;
                // Refresh the running sum from the ring once per window so
                // rounding cannot drift over hours of data.
                self.window_sum = self.ring.iter().sum();
            }
            rest = later;
        }
    }

    /// The sums, maxima and recursions over `x`, whose squares replace the
    /// ring slots `ring`. Two samples per step with separate even and odd
    /// accumulators, and the two recursions (window sum, exponential mean
    /// square) advanced two steps at a time, halve the loop-carried latency.
    fn run<const FULL: bool>(&mut self, x: &[f64], ring: &mut [f64]) {
        let (keep, gain) = (self.exp_keep, self.exp_gain);
        let keep2 = keep * keep;
        let (mut s2, mut s2o, mut s4, mut s4o) = (0.0, 0.0, 0.0, 0.0);
        let (mut peak, mut peak_o) = (self.peak, 0.0f64);
        let mut wsum = self.window_sum;
        let (mut max_w, mut max_wo) = (self.max_window_sum, 0.0f64);
        let mut ms = self.exp_ms;
        let (mut max_ms, mut max_mso) = (self.max_exp_ms, 0.0f64);
        let pairs = x.len() / 2;
        let (xp, xt) = x.split_at(2 * pairs);
        let (rp, rt) = ring.split_at_mut(2 * pairs);
        for (xs, rs) in xp.chunks_exact(2).zip(rp.chunks_exact_mut(2)) {
            let (a, b) = (xs[0], xs[1]);
            let (a2, b2) = (a * a, b * b);
            s2 += a2;
            s2o += b2;
            s4 += a2 * a2;
            s4o += b2 * b2;
            peak = f64::max(peak, a.abs());
            peak_o = f64::max(peak_o, b.abs());
            let (d0, d1) = (a2 - rs[0], b2 - rs[1]);
            rs[0] = a2;
            rs[1] = b2;
            let w1 = wsum + d0;
            wsum += d0 + d1;
            if FULL {
                max_w = f64::max(max_w, w1);
                max_wo = f64::max(max_wo, wsum);
            }
            let u0 = gain * a2;
            let m1 = keep * ms + u0;
            ms = keep2 * ms + (keep * u0 + gain * b2);
            max_ms = f64::max(max_ms, m1);
            max_mso = f64::max(max_mso, ms);
        }
        for (&a, slot) in xt.iter().zip(rt.iter_mut()) {
            let a2 = a * a;
            s2 += a2;
            s4 += a2 * a2;
            peak = f64::max(peak, a.abs());
            wsum += a2 - *slot;
            *slot = a2;
            if FULL {
                max_w = f64::max(max_w, wsum);
            }
            ms = keep * ms + gain * a2;
            max_ms = f64::max(max_ms, ms);
        }
        self.sum2 += s2 + s2o;
        self.sum4 += s4 + s4o;
        self.peak = f64::max(peak, peak_o);
        self.window_sum = wsum;
        self.max_window_sum = f64::max(max_w, max_wo);
        self.exp_ms = ms;
        self.max_exp_ms = f64::max(max_ms, max_mso);
    }

    /// Number of samples consumed.
    pub fn samples(&self) -> u64 {
        self.n + self.pending.len() as u64
    }

    /// The metrics of everything pushed so far (collected samples are
    /// consumed by a copy of the meter, which stays as it is).
    ///
    /// # Errors
    /// [`Error::EmptySignal`] before the first sample.
    pub fn report(&self) -> Result<Iso2631Report> {
        if !self.pending.is_empty() {
            return self.settled().report();
        }
        if self.n == 0 {
            return Err(Error::EmptySignal { signal: "signal" });
        }
        let n = self.n as f64;
        let dt = 1.0 / self.fs_hz;
        let duration = n * dt;
        let a_w = (self.sum2 / n).sqrt();
        let vdv = (self.sum4 * dt).sqrt().sqrt();
        let window = self.ring.len() as f64;
        let mtvv = if self.n >= self.ring.len() as u64 {
            (self.max_window_sum / window).sqrt()
        } else {
            a_w
        };
        let mtvv_exp = self.max_exp_ms.sqrt();
        let ratio = |x: f64| if a_w > 0.0 { x / a_w } else { 0.0 };
        let crest_factor = ratio(self.peak);
        let mtvv_ratio = ratio(mtvv);
        let vdv_ratio = ratio(vdv / duration.powf(0.25));
        let weighting = self.filter.as_ref().map(WeightingFilter::weighting);
        let cf_x = crest_factor > CREST_FACTOR_LIMIT;
        let mr_x = mtvv_ratio > MTVV_RATIO_LIMIT;
        let vr_x = vdv_ratio > VDV_RATIO_LIMIT;
        Ok(Iso2631Report {
            weighting,
            sample_rate_hz: self.fs_hz,
            samples: self.n as usize,
            duration_s: duration,
            a_w,
            vdv,
            mtvv,
            mtvv_exp,
            peak: self.peak,
            crest_factor,
            mtvv_ratio,
            vdv_ratio,
            crest_factor_exceeded: cf_x,
            mtvv_ratio_exceeded: mr_x,
            vdv_ratio_exceeded: vr_x,
            additional_methods_advised: cf_x || mr_x || vr_x,
            msdv: (weighting == Some(Weighting::Wf)).then(|| (self.sum2 * dt).sqrt()),
        })
    }
}

/// Weights `signal` (m/s², sampled at `fs_hz` Hz) with `weighting` and
/// evaluates every ISO 2631-1 metric in one pass.
///
/// # Errors
/// Empty signal, a non-finite sample (with its index), an unsupported
/// sampling rate for the weighting.
pub fn evaluate(signal: &[f64], fs_hz: f64, weighting: Weighting) -> Result<Iso2631Report> {
    check_finite(signal, "signal")?;
    let mut meter = Iso2631Meter::new(fs_hz, weighting)?;
    meter.push_slice(signal);
    meter.report()
}

/// Evaluates a signal already frequency-weighted (m/s², at `fs_hz` Hz).
///
/// # Errors
/// Empty signal, a non-finite sample, an invalid sampling rate.
pub fn evaluate_weighted(weighted: &[f64], fs_hz: f64) -> Result<Iso2631Report> {
    check_finite(weighted, "signal")?;
    let mut meter = Iso2631Meter::for_weighted(fs_hz)?;
    meter.push_slice(weighted);
    meter.report()
}

/// Motion sickness dose value `MSDV_z = (∫ a_w² dt)^½` (m/s^1.5) of a vertical
/// acceleration (m/s², at `fs_hz` Hz) weighted with Wf (ISO 2631-1 Annex D).
///
/// # Errors
/// As [`evaluate`].
pub fn motion_sickness_dose(signal: &[f64], fs_hz: f64) -> Result<f64> {
    let report = evaluate(signal, fs_hz, Weighting::Wf)?;
    // Always `Some` for Wf; the fallback is the same quantity.
    Ok(report.msdv.unwrap_or(report.a_w * report.duration_s.sqrt()))
}

/// Percentage of a mixed, unadapted adult population expected to vomit,
/// `K_m · MSDV_z` with `K_m = 1/3` (ISO 2631-1 Annex D), from MSDV (m/s^1.5).
pub fn percent_vomiting(msdv: f64) -> f64 {
    msdv / 3.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The metrics computed naively here: the signal weighted sample by
    /// sample by the plain serial recursion, then each metric from its
    /// definition (every 1 s window summed afresh, the exponential mean
    /// square by its recursion).
    fn naive(w: Weighting, fs: f64, x: &[f64]) -> [f64; 5] {
        let mut f = w.filter(fs).expect("rate");
        let y: Vec<f64> = x.iter().map(|&v| f.process(v)).collect();
        let n = y.len() as f64;
        let dt = 1.0 / fs;
        let a_w = (y.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
        let vdv = (y.iter().map(|v| v.powi(4)).sum::<f64>() * dt).powf(0.25);
        let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let win = (fs * RUNNING_RMS_TAU_S).round() as usize;
        let max_win = y
            .windows(win)
            .map(|w| w.iter().map(|v| v * v).sum::<f64>())
            .fold(0.0f64, f64::max);
        let keep = (-dt / RUNNING_RMS_TAU_S).exp();
        let (mut ms, mut max_ms) = (0.0f64, 0.0f64);
        for v in &y {
            ms = keep * ms + (1.0 - keep) * v * v;
            max_ms = max_ms.max(ms);
        }
        [a_w, vdv, peak, (max_win / win as f64).sqrt(), max_ms.sqrt()]
    }

    /// Noise-like samples, a slow sine, an offset and a loud burst (so that
    /// maxima fall inside one stretch and quiet parts follow loud ones).
    fn signal(n: usize, fs: f64) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                let burst = if (n / 3..n / 3 + 40).contains(&i) {
                    25.0
                } else {
                    0.0
                };
                ((i * 7919) % 1013) as f64 / 1013.0 - 0.5 + 2.0 * (1.3 * t).sin() + 0.3 + burst
            })
            .collect()
    }

    /// Slices long enough for the fused lane path, pushed in pieces of odd
    /// sizes between short ones (ordinary path) and at the very start (the
    /// first window goes the ordinary way), give the naive metrics. 1e-10:
    /// rounding (fused multiply-adds, other association of the sums and of
    /// the cascade) is amplified by about 1/(1 − r)² ≈ 2·10⁴ in the slow
    /// high-pass (pole radius r at these rates); the differences seen are
    /// below 3e-12.
    #[test]
    fn fused_path_equals_naive_metrics() {
        for w in Weighting::ALL {
            let fs = w.min_sample_rate_hz() * 1.1;
            let mut m = Iso2631Meter::new(fs, w).expect("rate");
            let long = m.fused_from();
            // Wh (hand-arm, fs > 3 kHz) needs 4.5·10⁵ samples: one long piece.
            let pieces = if w == Weighting::Wh {
                vec![long + 3, 7]
            } else {
                assert!(long < 120_000, "{w}: fused from {long} samples");
                vec![long + 3, 7, 1001, 2 * long + 5, 3, long + LANES + 1]
            };
            let x = signal(pieces.iter().sum(), fs);
            let mut at = 0;
            for &p in &pieces {
                m.push_slice(&x[at..at + p]);
                at += p;
            }
            let r = m.report().expect("samples");
            assert_eq!(r.samples, x.len());
            let want = naive(w, fs, &x);
            let got = [r.a_w, r.vdv, r.peak, r.mtvv, r.mtvv_exp];
            for (name, (g, e)) in ["a_w", "vdv", "peak", "mtvv", "mtvv_exp"]
                .iter()
                .zip(got.iter().zip(&want))
            {
                assert!((g / e - 1.0).abs() < 1e-10, "{w} {name}: {g} vs {e}");
            }
            // The filter state carries on as the serial one's.
            let mut serial = w.filter(fs).expect("rate");
            for &v in &x {
                serial.process(v);
            }
            // (Collected samples first: the last piece leaves some pending.)
            let mut done = m.settled();
            let next = done.filter.as_mut().expect("weighted").process(1.0);
            let scale = want[2];
            assert!((next - serial.process(1.0)).abs() < 1e-9 * scale, "{w}");
        }
    }

    /// The first long push of a meter that has not yet seen one window, and
    /// a long push right after a short one.
    #[test]
    fn fused_path_from_the_first_sample() {
        let (w, fs) = (Weighting::Wd, 300.0);
        let mut m = Iso2631Meter::new(fs, w).expect("rate");
        let n = m.fused_from() + 11;
        let x = signal(n + 100, fs);
        m.push_slice(&x[..100]);
        m.push_slice(&x[100..]);
        let r = m.report().expect("samples");
        let want = naive(w, fs, &x);
        for (g, e) in [r.a_w, r.vdv, r.peak, r.mtvv, r.mtvv_exp].iter().zip(&want) {
            assert!((g / e - 1.0).abs() < 1e-9, "{g} vs {e}");
        }
    }

    /// A stream pushed sample by sample is collected into fused-path
    /// lengths; reports in between (on a copy) and at the end give the naive
    /// metrics of what was pushed so far (tolerance as above).
    #[test]
    fn sample_by_sample_pushes_are_collected() {
        let (w, fs) = (Weighting::Wd, 250.0);
        let mut m = Iso2631Meter::new(fs, w).expect("rate");
        let full = m.collect_up_to();
        assert!(full > 0 && full == m.fused_from());
        let x = signal(2 * full + 1234, fs);
        let check = |m: &Iso2631Meter, upto: usize| {
            assert_eq!(m.samples(), upto as u64);
            let r = m.report().expect("samples");
            let want = naive(w, fs, &x[..upto]);
            for (g, e) in [r.a_w, r.vdv, r.peak, r.mtvv, r.mtvv_exp].iter().zip(&want) {
                assert!((g / e - 1.0).abs() < 1e-10, "{upto}: {g} vs {e}");
            }
        };
        for (i, &v) in x.iter().enumerate() {
            m.push(v);
            if i + 1 == full / 2 || i + 1 == full + 77 {
                check(&m, i + 1);
            }
        }
        assert!(m.pending.len() < full);
        check(&m, x.len());
    }
}
