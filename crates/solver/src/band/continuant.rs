//! The readout of a chain driven at one end, by continuants.
//!
//! For a tridiagonal dynamic stiffness `D = K − ω² M + iω C` (half-bandwidth
//! ≤ 1) whose right-hand side `f` has one entry, at an end of the band, the
//! solution needs no elimination. Number the rows so that the driven one is
//! the last, `n − 1`; let `aₖ = Dₖₖ`, `βₖ = Dₖ₋₁,ₖ = Dₖ,ₖ₋₁` and let the
//! continuants be `θ₋₁ = 1`, `θₖ = aₖ θₖ₋₁ − βₖ² θₖ₋₂` (the determinants of
//! the leading blocks). Then
//!
//! `xᵢ = (−1)^(n−1−i) θᵢ₋₁ βᵢ₊₁ ⋯ βₙ₋₁ f / θₙ₋₁`,
//!
//! and a functional `Σ wᵢ xᵢ` is `f Sₙ₋₁ / θₙ₋₁` with `S₋₁ = 0`,
//! `Sₖ = wₖ θₖ₋₁ − βₖ Sₖ₋₁`: one pass, two complex products per row for `θ`,
//! one or two for `S`, and no division until the last row.
//!
//! Accuracy. Each `aₖ`, `βₖ²`, `βₖ` and `wₖ` enters the recurrences once,
//! so the rounding of every step can be pushed back into them: the computed
//! readout is the exact readout of a tridiagonal matrix (not quite
//! symmetric) and weights that differ from the given ones by a few units of
//! the last place, entry by entry. That componentwise backward error is no
//! larger than the rounding of the entries themselves, and the forward error
//! it leaves is bounded by the componentwise condition number, which never
//! exceeds the normwise one that bounds the pivoted elimination. No pivots
//! are needed: nothing is divided by a continuant that may vanish.
//!
//! Range. The continuants grow or shrink like the product of the diagonal.
//! The entries are first scaled by one power of two (the largest diagonal
//! entry of size 1), and every [`CHECK_EVERY`] rows the state
//! `(θₖ, θₖ₋₁, Sₖ)` is multiplied by the exact power of two that brings its
//! size into `[1, 2)`. A frequency is trusted only where every diagonal
//! entry is at most `2⁴⁰` and every coupling between `2⁻²⁰` and
//! `2²⁰` in size ([`Chain::trusts`]). Then between two checks the state
//! grows by less than `2³²⁸`, and, since two continuants in a row cannot both
//! be small unless the coupling is, shrinks by less than `2⁶⁴⁰`: no step
//! overflows or underflows, so the rounding argument above holds. A lane
//! still fails where its size left `[2⁻⁸⁹⁶, 2⁸⁹⁶]` (a safeguard), where `S`
//! fell below `2⁻⁴⁰⁰` of `θ` at a check (its digits could be lost to gradual
//! underflow before the next), or where the value is not finite (an undamped
//! resonance, `θₙ₋₁ = 0`). The caller solves what fails again by the pivoted
//! one-frequency elimination, whose verdict stands.

use super::BandSystem;
use super::rational::Rational;

/// Rows between two range checks of the recurrence state.
const CHECK_EVERY: usize = 8;

/// The exponent field of an `f64`, and twice the exponent bias in it.
const EXPONENT_FIELD: u64 = 0x7FF0_0000_0000_0000;
const TWICE_BIAS: u64 = 0x7FE0_0000_0000_0000;
/// A lane fails where its size left `[1 / RANGE, RANGE]` between checks.
const RANGE: f64 = 5.282_945_311_356_653e269; // 2⁸⁹⁶

/// One row of the recurrence, in the order of the pass (the driven row
/// last): the diagonal `(K, M, C)`, the coupling to the row before
/// (zero for the first row) and the weight `p + iω q`.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Row {
    pub(super) dk: f64,
    pub(super) dm: f64,
    pub(super) dc: f64,
    pub(super) bk: f64,
    pub(super) bm: f64,
    pub(super) bc: f64,
    pub(super) p: f64,
    pub(super) q: f64,
    /// `−β²` of a coupling without mass, `(bc² ω² − bk²) − iω 2 bk bc`:
    /// `−bk²` and `−2 bk bc` (`bc²` is `bc · bc`).
    neg_bk2: f64,
    neg_2kc: f64,
    bc2: f64,
    /// Whether the functional reads this row (`p` or `q` non-zero).
    reads: bool,
}

/// A functional `Σᵢ (pᵢ + iω qᵢ) xᵢ` of the solution of
/// `(K − ω² M + iω C) x = fk + iω fc` (one driven DoF, at an end of a chain),
/// set up for [`BandSystem::solve_chain`]. `K`, `M`, `C` and the drive are
/// scaled by one power of two, which leaves `x` as it is, so that the
/// largest diagonal entry is of size 1.
#[derive(Debug)]
pub(crate) struct Chain {
    rows: Vec<Row>,
    fk: f64,
    fc: f64,
    bounds: Bounds,
    /// Whether any coupling has mass (`M` off the diagonal), which takes
    /// the general step.
    coupling_mass: bool,
    /// The continuants as one rational function ([`Chain::expanded`]).
    pub(super) rational: Option<Rational>,
}

/// What [`Chain::trusts`] needs of the scaled rows: the largest diagonal
/// and coupling entries, the least coupling stiffness of the rows without
/// coupling mass (0 if any has one) and the least coupling damping.
#[derive(Debug, Default)]
struct Bounds {
    diagonal: [f64; 3],
    coupling: [f64; 3],
    least_stiffness: f64,
    least_damping: f64,
}

/// The range a frequency is trusted in (module notes): every
/// diagonal entry at most `2^40`, every coupling at most `2^20` and at
/// least `2^-20` in size. Between two checks, eight rows, the state then
/// grows by less than `2^328` and shrinks by less than `2^640`.
const MOST_DIAGONAL: f64 = 1_099_511_627_776.0; // 2⁴⁰
const MOST_COUPLING: f64 = 1_048_576.0; // 2²⁰
const LEAST_COUPLING: f64 = 1.0 / MOST_COUPLING;

/// A lane fails where `S` fell below `2^-400` of `θ` at a check.
const LEAST_S: f64 = 3.872_591_914_849_318e-121; // 2⁻⁴⁰⁰

/// `2^e` for `−1022 ≤ e ≤ 1023`.
fn pow2(e: i32) -> f64 {
    f64::from_bits(((e + 1023) as u64) << 52)
}

impl Chain {
    /// The chain with its continuants expanded into a rational function
    /// where it is short enough (see [`super::rational`]): the
    /// frequencies its rounding bound accepts take its value, the others
    /// the continuants'.
    pub(crate) fn expanded(mut self) -> Chain {
        self.rational = Rational::new(&self.rows, self.fk, self.fc);
        self
    }

    /// The lanes whose frequency `ω` (`w2 = ω²`) keeps every row in the
    /// trusted range (a chain of one body needs only its diagonal there).
    #[inline(always)]
    fn trusts<S: pulp::Simd>(&self, simd: S, w: S::f64s, w2: S::f64s) -> S::m64s {
        let b = &self.bounds;
        let splat = |v: f64| simd.splat_f64s(v);
        let [k, m, c] = b.diagonal;
        let diagonal = simd.mul_add_f64s(w, splat(c), simd.mul_add_f64s(w2, splat(m), splat(k)));
        let ok = simd.less_than_or_equal_f64s(diagonal, splat(MOST_DIAGONAL));
        if self.rows.len() == 1 {
            return ok;
        }
        let [k, m, c] = b.coupling;
        let coupling = simd.mul_add_f64s(w, splat(c), simd.mul_add_f64s(w2, splat(m), splat(k)));
        // |β| ≥ max(|K − ω² M|, ω |C|); the stiffness part only where no
        // coupling mass can cancel it.
        let least = simd.max_f64s(
            splat(b.least_stiffness),
            simd.mul_f64s(w, splat(b.least_damping)),
        );
        let ok = simd.and_m64s(
            ok,
            simd.less_than_or_equal_f64s(coupling, splat(MOST_COUPLING)),
        );
        simd.and_m64s(
            ok,
            simd.greater_than_or_equal_f64s(least, splat(LEAST_COUPLING)),
        )
    }
}

impl BandSystem {
    /// Whether the band is a chain (half-width 1, or a single DoF) driven
    /// by `kb + iω cb` (by original DoF) at exactly one DoF, at an end of
    /// the band: then its band position, and whether the pass runs against
    /// the band order (the driven DoF first in the band).
    pub(crate) fn driven_end(&self, kb: &[f64], cb: &[f64]) -> Option<(usize, bool)> {
        let n = self.n;
        if !(self.b == 1 || n == 1) {
            return None;
        }
        let mut driven =
            (0..n).filter(|&new| kb[self.perm[new]] != 0.0 || cb[self.perm[new]] != 0.0);
        let (Some(s), None) = (driven.next(), driven.next()) else {
            return None;
        };
        // The pass runs towards the driven row.
        match s {
            _ if s == n - 1 => Some((s, false)),
            0 => Some((s, true)),
            _ => None,
        }
    }

    /// The continuant readout of `Σᵢ (p[i] + iω q[i]) x[i]` for the
    /// right-hand side `kb + iω cb` (all by original DoF), or `None` unless
    /// the band is a chain (half-width 1, or a single DoF) whose right-hand
    /// side has exactly one non-zero entry, at an end of the band, and whose
    /// entries are finite.
    pub(crate) fn chain(&self, kb: &[f64], cb: &[f64], p: &[f64], q: &[f64]) -> Option<Chain> {
        let (n, b) = (self.n, self.b);
        let (s, reversed) = self.driven_end(kb, cb)?;
        // One power of two for every entry: the largest diagonal of size 1.
        let w = 2 * b + 1;
        let largest = (0..n)
            .map(|i| self.k[i * w + b].abs() + self.m[i * w + b].abs() + self.c[i * w + b].abs())
            .fold(0.0, f64::max);
        if !(largest.is_finite() && largest > f64::MIN_POSITIVE) {
            return None;
        }
        let exponent = ((largest.to_bits() >> 52) & 0x7ff) as i32 - 1023;
        if exponent > 1022 {
            return None;
        }
        let scale = pow2(-exponent);
        let mut bounds = Bounds {
            least_stiffness: f64::INFINITY,
            least_damping: f64::INFINITY,
            ..Bounds::default()
        };
        let mut rows = Vec::with_capacity(n);
        for k in 0..n {
            let i = if reversed { n - 1 - k } else { k };
            let entry = |o: usize| {
                let at = i * w + o;
                [self.k[at], self.m[at], self.c[at]].map(|v| v * scale)
            };
            let [dk, dm, dc] = entry(b);
            // The coupling to the row before in the pass: the band's left
            // neighbour, or in reverse its right one.
            let [bk, bm, bc] = if k == 0 {
                [0.0; 3]
            } else {
                entry(if reversed { 2 } else { 0 })
            };
            for (most, v) in bounds.diagonal.iter_mut().zip([dk, dm, dc]) {
                *most = most.max(v.abs());
            }
            if k > 0 {
                for (most, v) in bounds.coupling.iter_mut().zip([bk, bm, bc]) {
                    *most = most.max(v.abs());
                }
                let stiffness = if bm == 0.0 { bk.abs() } else { 0.0 };
                bounds.least_stiffness = bounds.least_stiffness.min(stiffness);
                bounds.least_damping = bounds.least_damping.min(bc.abs());
            }
            let old = self.perm[i];
            let (p, q) = (p[old], q[old]);
            rows.push(Row {
                dk,
                dm,
                dc,
                bk,
                bm,
                bc,
                p,
                q,
                neg_bk2: -bk * bk,
                neg_2kc: -2.0 * bk * bc,
                bc2: bc * bc,
                reads: p != 0.0 || q != 0.0,
            });
        }
        let finite = rows.iter().all(|r| {
            [r.dk, r.dm, r.dc, r.bk, r.bm, r.bc, r.p, r.q]
                .iter()
                .all(|v| v.is_finite())
        });
        let old = self.perm[s];
        let (fk, fc) = (kb[old] * scale, cb[old] * scale);
        let coupling_mass = rows.iter().any(|r| r.bm != 0.0);
        (finite && fk.is_finite() && fc.is_finite()).then_some(Chain {
            rows,
            fk,
            fc,
            bounds,
            coupling_mass,
            rational: None,
        })
    }

    /// The continuant readout at the frequencies `freqs` (Hz): `out[l]`
    /// for `freqs[l]` (`out` and `ok` at least as long), and `ok[l]`
    /// [`Trust::Value`], or [`Trust::Cancelled`] where the lane failed (its
    /// range was exceeded, or the value is not finite: an undamped
    /// resonance) and where `freqs[l]` leaves the trusted range
    /// ([`Chain::trusts`]); each lane's verdict depends on its own
    /// frequency only. A chain with a rational function takes its value
    /// where its bound accepts it.
    pub(crate) fn solve_chain(
        &self,
        chain: &Chain,
        freqs: &[f64],
        out: &mut [C64],
        ok: &mut [Trust],
    ) {
        let len = freqs.len();
        self.arch.dispatch(ChainSolve {
            chain,
            freqs,
            out: &mut out[..len],
            ok: &mut ok[..len],
        });
    }
}

use crate::modal_sum::Trust;
use crate::state::C64;

/// [`BandSystem::solve_chain`] as a [`pulp::WithSimd`] operation.
pub(super) struct ChainSolve<'a> {
    pub(super) chain: &'a Chain,
    pub(super) freqs: &'a [f64],
    pub(super) out: &'a mut [C64],
    pub(super) ok: &'a mut [Trust],
}

impl pulp::WithSimd for ChainSolve<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let ChainSolve {
            chain,
            freqs,
            out,
            ok,
        } = self;
        if chain.coupling_mass {
            solve::<S, true>(simd, chain, freqs, out, ok);
        } else {
            solve::<S, false>(simd, chain, freqs, out, ok);
        }
    }
}

/// [`ChainSolve`] with the step for couplings with mass (`MASS`) or
/// without.
#[inline(always)]
fn solve<S: pulp::Simd, const MASS: bool>(
    simd: S,
    chain: &Chain,
    freqs: &[f64],
    out: &mut [C64],
    ok: &mut [Trust],
) {
    let lanes = S::F64_LANES;
    // `S` stays zero until the first row read.
    let first_read = chain
        .rows
        .iter()
        .position(|r| r.reads)
        .unwrap_or(chain.rows.len());
    if let Some(rational) = &chain.rational {
        rational.solve::<S, MASS>(simd, chain, first_read, freqs, out, ok);
        return;
    }
    // Two vectors of frequencies in flight, then what is left one vector at
    // a time (the last one padded with its last frequency).
    let pair = 2 * lanes;
    let mut at = 0;
    while at + pair <= freqs.len() {
        let w0 = omegas(simd, &freqs[at..at + lanes]);
        let w1 = omegas(simd, &freqs[at + lanes..at + pair]);
        let (mut s0, mut s1) = (Lane::new(simd, w0), Lane::new(simd, w1));
        for (k, row) in chain.rows.iter().enumerate() {
            let live = k >= first_read;
            s0.step::<MASS>(simd, row, live);
            s1.step::<MASS>(simd, row, live);
            if k % CHECK_EVERY == CHECK_EVERY - 1 {
                s0.rescale(simd);
                s1.rescale(simd);
            }
        }
        s0.finish(simd, chain, &mut out[at..], &mut ok[at..]);
        s1.finish(simd, chain, &mut out[at + lanes..], &mut ok[at + lanes..]);
        at += pair;
    }
    while at < freqs.len() {
        let end = (at + lanes).min(freqs.len());
        let w = omegas(simd, &freqs[at..end]);
        continuants::<S, MASS>(
            simd,
            chain,
            first_read,
            w,
            &mut out[at..end],
            &mut ok[at..end],
        );
        at = end;
    }
}

/// The angular frequencies `2π f` of `f` (at most one vector; a short one
/// padded with its last).
#[inline(always)]
pub(super) fn omegas<S: pulp::Simd>(simd: S, f: &[f64]) -> S::f64s {
    let f = if f.len() == S::F64_LANES {
        S::as_simd_f64s(f).0[0]
    } else {
        let mut v = [f[f.len() - 1]; 16];
        v[..f.len()].copy_from_slice(f);
        simd.partial_load_f64s(&v[..S::F64_LANES])
    };
    simd.mul_f64s(f, simd.splat_f64s(2.0 * std::f64::consts::PI))
}

/// The continuants of one vector of frequencies `w` into `out` and `ok`.
#[inline(always)]
pub(super) fn continuants<S: pulp::Simd, const MASS: bool>(
    simd: S,
    chain: &Chain,
    first_read: usize,
    w: S::f64s,
    out: &mut [C64],
    ok: &mut [Trust],
) {
    let mut s0 = Lane::new(simd, w);
    for (k, row) in chain.rows.iter().enumerate() {
        s0.step::<MASS>(simd, row, k >= first_read);
        if k % CHECK_EVERY == CHECK_EVERY - 1 {
            s0.rescale(simd);
        }
    }
    s0.finish(simd, chain, out, ok);
}

/// The recurrence state of one vector of frequencies after row `k`:
/// `θₖ`, `θₖ₋₁`, `Sₖ` (real and imaginary parts) and the lanes still good.
struct Lane<S: pulp::Simd> {
    w: S::f64s,
    w2: S::f64s,
    t1: (S::f64s, S::f64s),
    t2: (S::f64s, S::f64s),
    s: (S::f64s, S::f64s),
    good: S::m64s,
}

impl<S: pulp::Simd> Lane<S> {
    #[inline(always)]
    fn new(simd: S, w: S::f64s) -> Self {
        let zero = simd.splat_f64s(0.0);
        Lane {
            w,
            w2: simd.mul_f64s(w, w),
            // θ₋₁ = 1; θ₋₂ is multiplied by the first row's zero coupling.
            t1: (simd.splat_f64s(1.0), zero),
            t2: (zero, zero),
            s: (zero, zero),
            good: simd.equal_f64s(zero, zero),
        }
    }

    /// `θₖ = aₖ θₖ₋₁ − βₖ² θₖ₋₂`, and `Sₖ = wₖ θₖ₋₁ − βₖ Sₖ₋₁` once `live`
    /// (from the first row read; `S` is zero before). `MASS`: the coupling
    /// may have mass; without, `−β²` is `bc² ω² − bk² − iω 2 bk bc` in two
    /// operations.
    #[inline(always)]
    fn step<const MASS: bool>(&mut self, simd: S, row: &Row, live: bool) {
        let splat = |v: f64| simd.splat_f64s(v);
        let (w, w2) = (self.w, self.w2);
        let ((t1r, t1i), (t2r, t2i), (sr, si)) = (self.t1, self.t2, self.s);
        // a = K − ω² M + iω C on the diagonal, β the coupling, n = −β².
        let ar = simd.negate_mul_add_f64s(w2, splat(row.dm), splat(row.dk));
        let ai = simd.mul_f64s(w, splat(row.dc));
        let bi = simd.mul_f64s(w, splat(row.bc));
        let (br, nr, ni) = if MASS {
            let br = simd.negate_mul_add_f64s(w2, splat(row.bm), splat(row.bk));
            let nr = simd.negate_mul_add_f64s(br, br, simd.mul_f64s(bi, bi));
            let ni = simd.mul_f64s(simd.mul_f64s(br, bi), splat(-2.0));
            (br, nr, ni)
        } else {
            let nr = simd.mul_add_f64s(w2, splat(row.bc2), splat(row.neg_bk2));
            (splat(row.bk), nr, simd.mul_f64s(w, splat(row.neg_2kc)))
        };
        // θ: the θₖ₋₂ terms first, off the dependency chain of θₖ₋₁.
        let re = simd.negate_mul_add_f64s(ni, t2i, simd.mul_f64s(nr, t2r));
        let re = simd.mul_add_f64s(ar, t1r, simd.negate_mul_add_f64s(ai, t1i, re));
        let im = simd.mul_add_f64s(ni, t2r, simd.mul_f64s(nr, t2i));
        let im = simd.mul_add_f64s(ar, t1i, simd.mul_add_f64s(ai, t1r, im));
        self.t2 = self.t1;
        self.t1 = (re, im);
        if !live {
            return;
        }
        // S: −β Sₖ₋₁, plus w θₖ₋₁ where the functional reads the row.
        let mut nsr = simd.negate_mul_add_f64s(br, sr, simd.mul_f64s(bi, si));
        let mut nsi =
            simd.negate_mul_add_f64s(bi, sr, simd.negate_mul_add_f64s(br, si, splat(0.0)));
        if row.reads {
            let (pr, pi) = (splat(row.p), simd.mul_f64s(w, splat(row.q)));
            nsr = simd.mul_add_f64s(pr, t1r, simd.negate_mul_add_f64s(pi, t1i, nsr));
            nsi = simd.mul_add_f64s(pr, t1i, simd.mul_add_f64s(pi, t1r, nsi));
        }
        self.s = (nsr, nsi);
    }

    /// The range check and scaling of the module notes: the state is
    /// multiplied by `2⁻ᵉ`, `e` the binary exponent of its size, which
    /// brings the size into `[1, 2)` exactly.
    #[inline(always)]
    fn rescale(&mut self, simd: S) {
        let splat = |v: f64| simd.splat_f64s(v);
        let size = simd.max_f64s(abs_max(simd, self.t1), abs_max(simd, self.t2));
        let in_range = simd.and_m64s(
            simd.less_than_or_equal_f64s(size, splat(RANGE)),
            simd.greater_than_or_equal_f64s(size, splat(1.0 / RANGE)),
        );
        let factor = inverse_power_of_two(simd, size);
        self.t1 = scale(simd, self.t1, factor);
        self.t2 = scale(simd, self.t2, factor);
        self.s = scale(simd, self.s, factor);
        // S beside θ of size 1 may be exactly zero (before the first row
        // read), not tiny.
        let s_size = abs_max(simd, self.s);
        let s_kept = simd.or_m64s(
            simd.greater_than_or_equal_f64s(s_size, splat(LEAST_S)),
            simd.equal_f64s(s_size, splat(0.0)),
        );
        self.good = simd.and_m64s(self.good, simd.and_m64s(in_range, s_kept));
    }

    /// `f Sₙ₋₁ / θₙ₋₁` into `out`, the lane verdicts into `ok` (as many
    /// lanes as `out` holds, at most one vector).
    #[inline(always)]
    fn finish(mut self, simd: S, chain: &Chain, out: &mut [C64], ok: &mut [Trust]) {
        self.rescale(simd);
        let splat = |v: f64| simd.splat_f64s(v);
        // θₙ₋₁ and S by the power of two that brings θₙ₋₁ alone into
        // [1, 2), so that |θ|² lies in [1, 8) (S ≥ 2⁻⁴⁰⁰ θ stays normal; a
        // zero θ gives a value that is not finite).
        let factor = inverse_power_of_two(simd, abs_max(simd, self.t1));
        let ((tr, ti), (sr, si)) = (scale(simd, self.t1, factor), scale(simd, self.s, factor));
        // f S.
        let (fr, fi) = (splat(chain.fk), simd.mul_f64s(self.w, splat(chain.fc)));
        let nr = simd.negate_mul_add_f64s(fi, si, simd.mul_f64s(fr, sr));
        let ni = simd.mul_add_f64s(fi, sr, simd.mul_f64s(fr, si));
        // f S conj(θ) / |θ|², one division.
        let inv = simd.div_f64s(splat(1.0), simd.mul_add_f64s(tr, tr, simd.mul_f64s(ti, ti)));
        let yr = simd.mul_f64s(simd.mul_add_f64s(nr, tr, simd.mul_f64s(ni, ti)), inv);
        let yi = simd.mul_f64s(simd.negate_mul_add_f64s(nr, ti, simd.mul_f64s(ni, tr)), inv);
        let big = splat(f64::MAX);
        let finite = simd.and_m64s(
            simd.less_than_or_equal_f64s(simd.abs_f64s(yr), big),
            simd.less_than_or_equal_f64s(simd.abs_f64s(yi), big),
        );
        // A lane outside the trusted range fails (the others do not depend
        // on it).
        let trusted = chain.trusts(simd, self.w, self.w2);
        let good = simd.and_m64s(simd.and_m64s(self.good, finite), trusted);
        store(simd, (yr, yi), good, out, ok);
    }
}

/// The lanes of `(re, im)` into `out` and the verdicts `good` into `ok`
/// (as many lanes as `out` holds, at most one vector).
#[inline(always)]
fn store<S: pulp::Simd>(
    simd: S,
    (yr, yi): (S::f64s, S::f64s),
    good: S::m64s,
    out: &mut [C64],
    ok: &mut [Trust],
) {
    let (mut re, mut im) = ([0.0; 16], [0.0; 16]);
    let lanes = S::F64_LANES;
    simd.partial_store_f64s(&mut re[..lanes], yr);
    simd.partial_store_f64s(&mut im[..lanes], yi);
    for ((o, &re), &im) in out.iter_mut().zip(&re[..lanes]).zip(&im) {
        *o = C64::new(re, im);
    }
    verdicts(simd, good, &mut ok[..out.len().min(lanes)]);
}

/// The lanes of `good` into `ok` (as many as it holds, at most a vector).
#[inline(always)]
pub(super) fn verdicts<S: pulp::Simd>(simd: S, good: S::m64s, ok: &mut [Trust]) {
    let good = simd.select_f64s(good, simd.splat_f64s(1.0), simd.splat_f64s(0.0));
    let mut flag = [0.0; 16];
    simd.partial_store_f64s(&mut flag[..S::F64_LANES], good);
    for (ok, &flag) in ok.iter_mut().zip(&flag) {
        *ok = if flag > 0.5 {
            Trust::Value
        } else {
            Trust::Cancelled
        };
    }
}

/// `max(|re|, |im|)`.
#[inline(always)]
fn abs_max<S: pulp::Simd>(simd: S, (re, im): (S::f64s, S::f64s)) -> S::f64s {
    simd.max_f64s(simd.abs_f64s(re), simd.abs_f64s(im))
}

/// `2⁻ᵉ` for `e` the binary exponent of a normal `size` (`size · 2⁻ᵉ` lies in
/// `[1, 2)`), from its exponent field `E = e + 1023`: the field `2046 − E`.
/// Zero, subnormal, infinite or NaN sizes give a factor of no meaning.
#[inline(always)]
fn inverse_power_of_two<S: pulp::Simd>(simd: S, size: S::f64s) -> S::f64s {
    let exponent = simd.and_u64s(
        simd.transmute_u64s_f64s(size),
        simd.splat_u64s(EXPONENT_FIELD),
    );
    simd.transmute_f64s_u64s(simd.sub_u64s(simd.splat_u64s(TWICE_BIAS), exponent))
}

/// `(re, im) · factor`.
#[inline(always)]
fn scale<S: pulp::Simd>(
    simd: S,
    (re, im): (S::f64s, S::f64s),
    factor: S::f64s,
) -> (S::f64s, S::f64s) {
    (simd.mul_f64s(re, factor), simd.mul_f64s(im, factor))
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::test_models::{chain, dense};
    use nalgebra::DVector;
    use wbv_mdof::{Base, Body, Coefficients, Dof, Element, Model, System};

    /// A model of bodies `names` on the bases `bases`, joined by `links`
    /// (body, body or base, stiffness, damping).
    fn model(bases: &[&str], bodies: &[(&str, f64)], links: &[(&str, &str, f64, f64)]) -> System {
        let mut m = Model::new("test");
        for b in bases {
            m.bases.push(Base::new(b));
        }
        for (name, mass) in bodies {
            m.bodies.push(Body::new(name, *mass, &[Dof::Z]));
        }
        for (i, (a, b, k, c)) in links.iter().enumerate() {
            m.elements.push(Element::spring_damper(
                &format!("e{i}"),
                *a,
                *b,
                Coefficients { k: *k, c: *c },
            ));
        }
        m.assemble().unwrap()
    }

    /// Five bodies numbered from the top, so that the driven one is last in
    /// the band and the pass runs in band order.
    fn top_down() -> System {
        let bodies: Vec<(String, f64)> =
            (0..5).map(|i| (format!("t{i}"), 4.0 + i as f64)).collect();
        let names: Vec<&str> = bodies.iter().map(|(n, _)| n.as_str()).collect();
        let mut links = vec![("t4", "seat", 4.0e4, 300.0)];
        for i in 0..4 {
            links.push((
                names[i],
                names[i + 1],
                1.5e4 + 2.0e3 * i as f64,
                80.0 + 9.0 * i as f64,
            ));
        }
        let bodies: Vec<(&str, f64)> = bodies.iter().map(|(n, m)| (n.as_str(), *m)).collect();
        model(&["seat"], &bodies, &links)
    }

    /// The 13-body chain with mass coupling neighbours (as a consistent mass
    /// matrix has), which takes the step for couplings with mass.
    fn coupled_mass() -> System {
        let mut p = chain(13).into_parts();
        for i in 0..12 {
            let m = 0.1 * p.mass[(i, i)].min(p.mass[(i + 1, i + 1)]);
            p.mass[(i, i + 1)] = m;
            p.mass[(i + 1, i)] = m;
        }
        System::new(p).unwrap()
    }

    /// Two bodies on two bases: a band of half-width 0, driven by the first
    /// base at one DoF.
    fn uncoupled() -> System {
        model(
            &["seat", "floor"],
            &[("d0", 3.0), ("d1", 5.0)],
            &[("d0", "seat", 2.0e4, 40.0), ("d1", "floor", 3.0e4, 60.0)],
        )
    }

    /// `Σ (p + iω q) x`.
    fn functional(x: &DVector<C64>, p: &[f64], q: &[f64], w: f64) -> C64 {
        x.iter()
            .zip(p.iter().zip(q))
            .map(|(x, (&p, &q))| C64::new(p, w * q) * x)
            .sum()
    }

    /// Values and verdicts at `freqs` (Hz) on the instruction set `simd`.
    pub(crate) fn solve_with<S: pulp::Simd>(simd: S, chain: &Chain, freqs: &[f64]) -> Readout {
        let mut out = vec![C64::new(0.0, 0.0); freqs.len()];
        let mut ok = vec![Trust::Cancelled; freqs.len()];
        let op = ChainSolve {
            chain,
            freqs,
            out: &mut out,
            ok: &mut ok,
        };
        pulp::WithSimd::with_simd(op, simd);
        (out, ok.iter().map(|&t| t == Trust::Value).collect())
    }

    /// Every functional the planner reads (a DoF, a relative displacement,
    /// the base force) of chains driven at either end of the band, with and
    /// without coupling mass, and of a single body equals the dense LU solution's, to 1e-12
    /// relative, on every instruction set this processor has, at 45
    /// frequencies from 0.7 Hz to ~830 Hz (pairs of vectors and single
    /// vectors both used).
    #[test]
    fn chain_readout_equals_dense_lu_on_every_instruction_set() {
        let freqs: Vec<f64> = (0..45).map(|i| 0.7 * 1.17f64.powi(i)).collect();
        let (mut passes, mut kernels) = (Vec::new(), Vec::new());
        for sys in [chain(13), top_down(), chain(1), coupled_mass()] {
            let n = sys.n_dofs();
            let band = BandSystem::new(&sys);
            let kb: Vec<f64> = sys.input_stiffness().column(0).iter().copied().collect();
            let cb: Vec<f64> = sys.input_damping().column(0).iter().copied().collect();
            let unit = |i: usize| {
                (0..n)
                    .map(|j| f64::from(u8::from(i == j)))
                    .collect::<Vec<_>>()
            };
            let zero = vec![0.0; n];
            let mut relative = unit(n - 1);
            relative[n / 2] -= 1.0;
            let functionals = [
                (unit(0), zero.clone()),
                (unit(n - 1), zero.clone()),
                (unit(n / 2), zero.clone()),
                (relative, zero.clone()),
                (
                    kb.iter().map(|k| -k).collect(),
                    cb.iter().map(|c| -c).collect(),
                ),
            ];
            let driven = (0..n).find(|&i| kb[i] != 0.0).unwrap();
            passes.push((
                band.b,
                band.perm.iter().position(|&o| o == driven).unwrap() == n - 1,
            ));
            for (p, q) in &functionals {
                let chain = band
                    .chain(&kb, &cb, p, q)
                    .expect("a chain driven at an end");
                kernels.push(chain.coupling_mass);
                let paths = readouts(&band, &chain, &freqs);
                for (path, (out, ok)) in paths {
                    for (l, &f) in freqs.iter().enumerate() {
                        let w = 2.0 * std::f64::consts::PI * f;
                        let want = functional(&dense(&sys, w), p, q, w);
                        assert!(ok[l], "{path}, n = {n}: ω = {w}");
                        assert!(
                            (out[l] - want).norm() <= 1e-12 * want.norm(),
                            "{path}, n = {n}, ω = {w}: {} vs {want}",
                            out[l]
                        );
                    }
                }
            }
        }
        // Both directions of the pass, a single body, both steps.
        assert_eq!(passes, [(1, false), (1, true), (0, true), (1, false)]);
        assert!(kernels.contains(&true) && kernels.contains(&false));
    }

    /// Values, and whether each was trusted.
    pub(crate) type Readout = (Vec<C64>, Vec<bool>);

    /// The readout of `chain` at `freqs` on every instruction set this
    /// processor has, and as dispatched.
    fn readouts(band: &BandSystem, chain: &Chain, freqs: &[f64]) -> Vec<(&'static str, Readout)> {
        let mut paths = vec![("scalar", solve_with(pulp::Scalar::new(), chain, freqs))];
        let (mut out, mut ok) = (
            vec![C64::new(0.0, 0.0); freqs.len()],
            vec![Trust::Cancelled; freqs.len()],
        );
        band.solve_chain(chain, freqs, &mut out, &mut ok);
        paths.push((
            "dispatched",
            (out, ok.iter().map(|&t| t == Trust::Value).collect()),
        ));
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = pulp::x86::V3::try_new() {
            paths.push(("avx2", solve_with(v3, chain, freqs)));
        }
        #[cfg(target_arch = "x86_64")]
        if let Some(v4) = pulp::x86::V4::try_new() {
            paths.push(("avx512", solve_with(v4, chain, freqs)));
        }
        paths
    }

    /// The continuants serve only a band of half-width ≤ 1 with one driven
    /// DoF at an end; anything else is left to the elimination.
    #[test]
    fn only_a_chain_driven_at_an_end_is_taken() {
        let taken = |sys: &System| {
            let n = sys.n_dofs();
            let band = BandSystem::new(sys);
            let kb: Vec<f64> = sys.input_stiffness().column(0).iter().copied().collect();
            let cb: Vec<f64> = sys.input_damping().column(0).iter().copied().collect();
            band.chain(&kb, &cb, &vec![1.0; n], &vec![0.0; n]).is_some()
        };
        assert!(taken(&chain(13)) && taken(&top_down()) && taken(&chain(1)));
        // Several bodies, none coupled.
        assert_eq!(BandSystem::new(&uncoupled()).b, 0);
        assert!(!taken(&uncoupled()));
        // Driven in the middle.
        let middle = model(
            &["seat"],
            &[("m0", 2.0), ("m1", 3.0), ("m2", 4.0)],
            &[
                ("m1", "seat", 1e4, 50.0),
                ("m0", "m1", 1e4, 20.0),
                ("m1", "m2", 1e4, 20.0),
            ],
        );
        assert!(!taken(&middle));
        // Driven at two DoFs (both ends of the chain on the seat).
        let both = model(
            &["seat"],
            &[("m0", 2.0), ("m1", 3.0)],
            &[
                ("m0", "seat", 1e4, 50.0),
                ("m0", "m1", 1e4, 20.0),
                ("m1", "seat", 1e4, 20.0),
            ],
        );
        assert!(!taken(&both));
        // Half-bandwidth 2: a body on the seat carrying two that are joined.
        let wide = model(
            &["seat"],
            &[("w0", 2.0), ("w1", 3.0), ("w2", 4.0), ("w3", 5.0)],
            &[
                ("w0", "seat", 1e4, 50.0),
                ("w1", "w0", 1e4, 20.0),
                ("w2", "w0", 1e4, 20.0),
                ("w1", "w2", 1e4, 20.0),
                ("w3", "w1", 1e4, 20.0),
                ("w3", "w2", 1e4, 20.0),
            ],
        );
        assert!(BandSystem::new(&wide).b >= 2);
        assert!(!taken(&wide));
    }

    /// The chain's `(K, M, C)` and drive scaled by `s`, and the readout of
    /// DoF `read` at `freqs` (Hz; values, verdicts).
    fn scaled_readout(sys: &System, s: f64, read: usize, freqs: &[f64]) -> (Vec<C64>, Vec<bool>) {
        let n = sys.n_dofs();
        let mut p = sys.clone().into_parts();
        for a in [&mut p.stiffness, &mut p.mass, &mut p.damping] {
            *a *= s;
        }
        let scaled = System::new(p).unwrap();
        let band = BandSystem::new(&scaled);
        let kb: Vec<f64> = sys
            .input_stiffness()
            .column(0)
            .iter()
            .map(|k| k * s)
            .collect();
        let cb: Vec<f64> = sys
            .input_damping()
            .column(0)
            .iter()
            .map(|c| c * s)
            .collect();
        let mut p = vec![0.0; n];
        p[read] = 1.0;
        let chain = band.chain(&kb, &cb, &p, &vec![0.0; n]).unwrap();
        let mut out = vec![C64::new(0.0, 0.0); freqs.len()];
        let mut ok = vec![Trust::Cancelled; freqs.len()];
        for (i, w) in freqs.chunks(16).enumerate() {
            let r = i * 16..i * 16 + w.len();
            band.solve_chain(&chain, w, &mut out[r.clone()], &mut ok[r]);
        }
        (out, ok.iter().map(|&t| t == Trust::Value).collect())
    }

    /// Scaling `K`, `M`, `C` and the drive by one factor leaves the solution
    /// as it is; from 1e-300 to 1e300 every lane of the 13-body chain gives
    /// the dense solution of the unscaled chain to 1e-12 (the one power of
    /// two the readout scales by takes the factor out).
    #[test]
    fn scaled_chains_give_the_unscaled_solution() {
        let sys = chain(13);
        let freqs: Vec<f64> = (0..24).map(|i| 0.5 * 1.3f64.powi(i)).collect();
        let omegas: Vec<f64> = freqs
            .iter()
            .map(|f| 2.0 * std::f64::consts::PI * f)
            .collect();
        let want: Vec<C64> = omegas.iter().map(|&w| dense(&sys, w)[12]).collect();
        for e in (-300..=300).step_by(10) {
            let (out, ok) = scaled_readout(&sys, 10f64.powi(e), 12, &freqs);
            for l in 0..24 {
                assert!(ok[l], "scale 1e{e}, ω = {} refused", omegas[l]);
                assert!(
                    (out[l] - want[l]).norm() <= 1e-12 * want[l].norm(),
                    "scale 1e{e}, ω = {}: {} vs {}",
                    omegas[l],
                    out[l],
                    want[l]
                );
            }
        }
    }

    /// A 150-body chain up to 2 kHz: its continuants span ~10⁹⁰⁰ and need the
    /// scaling between checks (without it they overflow). The driven body
    /// and the one above it equal the dense solution to 1e-10.
    #[test]
    fn a_long_chain_keeps_its_range() {
        let sys = chain(150);
        let freqs: Vec<f64> = (0..40).map(|i| 1.2f64.powi(i).min(2000.0)).collect();
        let omegas: Vec<f64> = freqs
            .iter()
            .map(|f| 2.0 * std::f64::consts::PI * f)
            .collect();
        for read in [0, 1] {
            let (out, ok) = scaled_readout(&sys, 1.0, read, &freqs);
            for (l, &w) in omegas.iter().enumerate() {
                let want = dense(&sys, w)[read];
                assert!(ok[l], "ω = {w} refused");
                assert!(
                    (out[l] - want).norm() <= 1e-10 * want.norm(),
                    "DoF {read}, ω = {w}: {} vs {want}",
                    out[l]
                );
            }
        }
    }

    /// The top of a 60-body chain rolls off to ~1e-290 of the drive by
    /// 3 kHz. Where the readout falls below 2⁻⁴⁰⁰ (~4e-121) of the
    /// continuant it is refused, before gradual underflow could take its
    /// digits; above ~1e-115 it is kept and equals the dense solution to
    /// 1e-9.
    #[test]
    fn a_deep_roll_off_is_refused_before_it_underflows() {
        let sys = chain(60);
        let freqs: Vec<f64> = (0..32).map(|i| 50.0 * 1.14f64.powi(i)).collect();
        let omegas: Vec<f64> = freqs
            .iter()
            .map(|f| 2.0 * std::f64::consts::PI * f)
            .collect();
        let (out, ok) = scaled_readout(&sys, 1.0, 59, &freqs);
        let (mut kept, mut refused) = (0, 0);
        for (l, &w) in omegas.iter().enumerate() {
            let want = dense(&sys, w)[59];
            if want.norm() > 1e-115 {
                assert!(ok[l], "ω = {w}, |x| = {} refused", want.norm());
                assert!(
                    (out[l] - want).norm() <= 1e-9 * want.norm(),
                    "{} vs {want}",
                    out[l]
                );
                kept += 1;
            } else if want.norm() < 1e-125 {
                assert!(!ok[l], "ω = {w}, |x| = {} kept", want.norm());
                refused += 1;
            }
        }
        assert!(kept > 5 && refused > 5, "{kept} kept, {refused} refused");
    }

    /// A coupling 1e-9 of the largest diagonal leaves the trusted range: the
    /// frequencies are refused, for the one-frequency solve. At 1e-3 it is solved,
    /// and right.
    #[test]
    fn a_chain_outside_the_trusted_range_is_refused() {
        let freqs = [0.5, 5.0, 50.0];
        let omegas = freqs.map(|f| 2.0 * std::f64::consts::PI * f);
        for (soft, trusted) in [(1e-9, false), (1e-3, true)] {
            let mut p = chain(5).into_parts();
            // Soften the link between c2 and c3 (stiffness and damping).
            for a in [&mut p.stiffness, &mut p.damping] {
                let link = -a[(2, 3)];
                let cut = link * (1.0 - soft);
                a[(2, 3)] += cut;
                a[(3, 2)] += cut;
                a[(2, 2)] -= cut;
                a[(3, 3)] -= cut;
            }
            let sys = System::new(p).unwrap();
            let (out, ok) = scaled_readout(&sys, 1.0, 4, &freqs);
            assert_eq!(ok, [trusted; 3], "coupling ×{soft}");
            if trusted {
                for (l, &w) in omegas.iter().enumerate() {
                    let want = dense(&sys, w)[4];
                    assert!(
                        (out[l] - want).norm() <= 1e-12 * want.norm(),
                        "{} vs {want}",
                        out[l]
                    );
                }
            }
        }
    }
}
