//! The meter's path for long slices: weighting and every ISO 2631-1
//! accumulation in one pass, over [`LANES`] stretches of the slice side by
//! side.
//!
//! Stretch `l` reads `x[l·m + t]` for `t` in `0..W + m`. Stretch 0 starts
//! from the meter's true state and counts from `t = 0`; the others start from
//! rest and count from `t = W` only: their first `W` samples (the end of the
//! previous stretch) are a warm-up, `W` = the filter's settling length (free
//! response down by 10⁻¹⁸) plus that of the exponential mean square
//! (`keep^k` down by 10⁻¹⁸, at least one window). After the warm-up the state
//! of a stretch equals the true state to that level, so every sample is
//! counted once with the true state's values, to rounding.
//!
//! The lane arithmetic is plain arrays, vectorized by the compiler; on
//! x86-64 with AVX2 and FMA (detected at run time) the same code is compiled
//! again with those features and fused multiply-adds.

use crate::filter::Biquad;

/// Stretches run side by side (one AVX2 register of four `f64`).
pub(crate) const LANES: usize = 4;

type V = [f64; LANES];

/// One section in the state-space form of the transposed direct form II,
/// with the output substituted into the state update so that each state
/// depends on the previous states through one multiply-add:
/// `y = b0 u + s0`, `s0' = −a1 s0 + (s1 + c1 u)`, `s1' = −a2 s0 + c2 u`,
/// with `c1 = b1 − a1 b0`, `c2 = b2 − a2 b0`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Section {
    b0: f64,
    c1: f64,
    c2: f64,
    na1: f64,
    na2: f64,
}

impl Section {
    /// The section `b` with its numerator scaled by `gain`.
    pub(crate) fn new(b: &Biquad, gain: f64) -> Self {
        let (b0, b1, b2) = (gain * b.b0, gain * b.b1, gain * b.b2);
        Section {
            b0,
            c1: b1 - b.a1 * b0,
            c2: b2 - b.a2 * b0,
            na1: -b.a1,
            na2: -b.a2,
        }
    }
}

/// Coefficients of the weighting cascade and of the exponential mean square.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Coefs {
    /// The sections (the first `count` used), the input gain in the first.
    pub sections: [Section; 4],
    /// Number of sections (2 to 4).
    pub count: usize,
    /// Exponential mean square, kept divided by its input gain `1 − keep`:
    /// `ms ← keep·ms + y²`.
    pub keep: f64,
}

/// The per-lane state and accumulators.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Lanes {
    /// Filter state: section, `[s0, s1]`, lane.
    pub filt: [[V; 2]; 4],
    /// Exponential mean square divided by `1 − keep`.
    pub ms: V,
    /// Sum of the squares in the ring (one window).
    pub wsum: V,
    /// Sum of squares.
    pub s2: V,
    /// Sum of fourth powers.
    pub s4: V,
    /// Largest absolute value.
    pub peak: V,
    /// Largest window sum.
    pub max_w: V,
    /// Largest exponential mean square divided by `1 − keep`.
    pub max_ms: V,
}

impl Lanes {
    pub(crate) fn zero() -> Self {
        let z = [0.0; LANES];
        Lanes {
            filt: [[z; 2]; 4],
            ms: z,
            wsum: z,
            s2: z,
            s4: z,
            peak: z,
            max_w: z,
            max_ms: z,
        }
    }

    /// Clears the accumulators (not the state) of every lane but the first:
    /// the end of the warm-up.
    pub(crate) fn end_warm_up(&mut self) {
        for l in 1..LANES {
            self.s2[l] = 0.0;
            self.s4[l] = 0.0;
            self.peak[l] = 0.0;
            self.max_w[l] = 0.0;
            self.max_ms[l] = 0.0;
        }
    }

    /// Recomputes the window sums from the ring (so that rounding in the
    /// running sums cannot drift), summing in ring order.
    pub(crate) fn refresh_window(&mut self, ring: &[V]) {
        // Four partial sums (rows j mod 4) keep the adds independent.
        let mut s = [[0.0; LANES]; 4];
        let quads = ring.chunks_exact(4);
        let tail = quads.remainder();
        for q in quads {
            for (p, row) in s.iter_mut().zip(q) {
                for l in 0..LANES {
                    p[l] += row[l];
                }
            }
        }
        for row in tail {
            for l in 0..LANES {
                s[0][l] += row[l];
            }
        }
        self.wsum = std::array::from_fn(|l| (s[0][l] + s[1][l]) + (s[2][l] + s[3][l]));
    }
}

trait Arith {
    fn fma(a: f64, b: f64, c: f64) -> f64;
}

/// Fused multiply-add (only where the hardware has it).
struct Fused;
/// Separate multiply and add.
struct Plain;

impl Arith for Fused {
    #[inline(always)]
    fn fma(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

impl Arith for Plain {
    #[inline(always)]
    fn fma(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

/// The larger of two finite numbers, one instruction where `f64::max`
/// (which also orders NaN) takes several.
#[inline(always)]
fn max(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// Steps filtered before their metrics are taken (lane-innermost rows).
const BLOCK: usize = 128;

const _: () = assert!(LANES == 4, "the kernel reads four lanes");

/// Steps `t0..t0 + ring.len()` of every lane: lane `l` reads `x[l·m + t]`;
/// `ring` holds the rows of squares that these steps replace. Per block of
/// steps, the cascade runs first (its eight states stay in registers), then
/// the accumulations over the block's outputs.
#[inline(always)]
fn steps<A: Arith, const R: usize>(
    c: &Coefs,
    st: &mut Lanes,
    x: &[f64],
    m: usize,
    t0: usize,
    ring: &mut [V],
) {
    let n = ring.len();
    let lane = |l: usize| &x[l * m + t0..l * m + t0 + n];
    let (x0, x1, x2, x3) = (lane(0), lane(1), lane(2), lane(3));
    let keep = c.keep;
    let sec: [Section; R] = std::array::from_fn(|k| c.sections[k]);
    let mut s = st.filt;
    let (mut ms, mut wsum) = (st.ms, st.wsum);
    let (mut s2, mut s4, mut peak) = (st.s2, st.s4, st.peak);
    let (mut max_w, mut max_ms) = (st.max_w, st.max_ms);
    let mut out = [[0.0; LANES]; BLOCK];
    for (b, rows) in ring.chunks_mut(BLOCK).enumerate() {
        let r = b * BLOCK..b * BLOCK + rows.len();
        let xs = x0[r.clone()]
            .iter()
            .zip(&x1[r.clone()])
            .zip(&x2[r.clone()])
            .zip(&x3[r]);
        for (o, (((a, b), c), d)) in out.iter_mut().zip(xs) {
            let mut v: V = [*a, *b, *c, *d];
            for (k, q) in sec.iter().enumerate() {
                for l in 0..LANES {
                    let (u, s0, s1) = (v[l], s[k][0][l], s[k][1][l]);
                    v[l] = A::fma(q.b0, u, s0);
                    s[k][0][l] = A::fma(q.na1, s0, A::fma(q.c1, u, s1));
                    s[k][1][l] = A::fma(q.na2, s0, q.c2 * u);
                }
            }
            *o = v;
        }
        for (v, row) in out.iter().zip(rows.iter_mut()) {
            for l in 0..LANES {
                let y = v[l];
                let y2 = y * y;
                s2[l] += y2;
                s4[l] = A::fma(y2, y2, s4[l]);
                peak[l] = max(peak[l], y.abs());
                wsum[l] += y2 - row[l];
                row[l] = y2;
                max_w[l] = max(max_w[l], wsum[l]);
                ms[l] = A::fma(keep, ms[l], y2);
                max_ms[l] = max(max_ms[l], ms[l]);
            }
        }
    }
    st.filt = s;
    st.ms = ms;
    st.wsum = wsum;
    st.s2 = s2;
    st.s4 = s4;
    st.peak = peak;
    st.max_w = max_w;
    st.max_ms = max_ms;
}

#[inline(always)]
fn steps_any<A: Arith>(c: &Coefs, st: &mut Lanes, x: &[f64], m: usize, t0: usize, ring: &mut [V]) {
    match c.count {
        2 => steps::<A, 2>(c, st, x, m, t0, ring),
        3 => steps::<A, 3>(c, st, x, m, t0, ring),
        _ => steps::<A, 4>(c, st, x, m, t0, ring),
    }
}

#[cfg(target_arch = "x86_64")]
struct WithFma<'a> {
    c: &'a Coefs,
    st: &'a mut Lanes,
    x: &'a [f64],
    m: usize,
    t0: usize,
    ring: &'a mut [V],
}

#[cfg(target_arch = "x86_64")]
impl pulp::NullaryFnOnce for WithFma<'_> {
    type Output = ();

    #[inline(always)]
    fn call(self) {
        steps_any::<Fused>(self.c, self.st, self.x, self.m, self.t0, self.ring);
    }
}

/// Advances every lane over the steps `t0..t0 + ring.len()` (see
/// [`steps`]), with AVX2 and FMA where the processor has them.
///
/// # Panics
/// If a lane's samples run past the end of `x`.
pub(crate) fn advance(c: &Coefs, st: &mut Lanes, x: &[f64], m: usize, t0: usize, ring: &mut [V]) {
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        v3.vectorize(WithFma {
            c,
            st,
            x,
            m,
            t0,
            ring,
        });
        return;
    }
    steps_any::<Plain>(c, st, x, m, t0, ring);
}
