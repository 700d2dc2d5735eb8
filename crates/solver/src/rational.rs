//! The modal sum of a small system as one rational function `N(s) / D(s)`
//! with a rounding bound per frequency, the fast route of
//! [`crate::modal_sum`].
//!
//! A few real-coefficient terms `n_k(s) / q_k(s)` (a conjugate pair: `q_k`
//! quadratic; a real eigenvalue: linear) add up to `N / D` with
//! `D = Π q_k` and `N = Σ_k n_k Π_{j≠k} q_j`, whose coefficients are formed
//! once. At `s = iω` both are two real polynomials in `u = ω²` (even and odd
//! parts), so a frequency costs a few Horner steps and one division instead
//! of a quotient per term.
//!
//! The price is cancellation: a polynomial's value can be much smaller than
//! its terms. Forming the coefficients (products and sums) and evaluating
//! them by Horner's rule err by at most `γ · Ñ(ω)` and `γ · D̃(ω)`, where
//! `Ñ` and `D̃` are the same polynomials built from the coefficients'
//! magnitudes and evaluated at the real `ω` (Higham, *Accuracy and
//! Stability of Numerical Algorithms*, §3.1 and §5.1), with
//! `γ = k ε / (1 − k ε)` for `k` the longest chain of roundings. So
//! `|Ĥ − H| / |H| ≤ γ (Ñ/|N| + D̃/|D|)` to first order, checked at every
//! frequency; where it exceeds half the accepted error, the frequency is
//! left to the term-by-term sum. Small models pass everywhere (the 4-DoF
//! seat model, two pairs and four real eigenvalues, at every frequency of
//! 0.1–50 Hz; the same form evaluated in numpy is within 6e-14 of a direct
//! solve there), long chains almost nowhere, which is why the route is kept
//! to a few terms.

/// The most terms (conjugate pairs and real eigenvalues) summed as one
/// rational function: beyond it the polynomial coefficients lose too much
/// to cancellation to pass the bound (a 24-body chain, 24 terms, would fail
/// it at over 90 % of 0.1–50 Hz).
pub(crate) const MAX_TERMS: usize = 8;

/// Most coefficients of a polynomial here: a numerator of degree
/// `2 · MAX_TERMS + 1` (pairs with a cubic numerator).
pub(crate) const MAX_COEFFS: usize = 2 * MAX_TERMS + 2;

/// A polynomial with real coefficients (ascending powers), on the stack.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Poly {
    c: [f64; MAX_COEFFS],
    len: usize,
}

impl Poly {
    pub(crate) fn constant(x: f64) -> Self {
        let mut c = [0.0; MAX_COEFFS];
        c[0] = x;
        Poly { c, len: 1 }
    }

    /// The polynomial of the coefficients' magnitudes.
    pub(crate) fn abs(&self) -> Self {
        let mut p = *self;
        for c in &mut p.c {
            *c = c.abs();
        }
        p
    }

    pub(crate) fn coefficients(&self) -> &[f64] {
        &self.c[..self.len]
    }

    /// `self ← self · q`; `false` past [`MAX_COEFFS`].
    pub(crate) fn times(&mut self, q: &[f64]) -> bool {
        let len = self.len + q.len() - 1;
        if len > MAX_COEFFS {
            return false;
        }
        let mut c = [0.0; MAX_COEFFS];
        for (i, &x) in self.c[..self.len].iter().enumerate() {
            for (cij, &y) in c[i..].iter_mut().zip(q) {
                *cij += x * y;
            }
        }
        self.c = c;
        self.len = len;
        true
    }

    /// `self ← self + p · q` (`q` short); `false` past [`MAX_COEFFS`].
    pub(crate) fn add_product(&mut self, p: &Poly, q: &[f64]) -> bool {
        let len = p.len + q.len() - 1;
        if len > MAX_COEFFS {
            return false;
        }
        for (i, &x) in p.coefficients().iter().enumerate() {
            for (cij, &y) in self.c[i..].iter_mut().zip(q) {
                *cij += x * y;
            }
        }
        self.len = self.len.max(len);
        true
    }
}

/// A polynomial with double-double coefficients `hi + lo` (ascending
/// powers), for coefficients formed to about `ε²` of their magnitudes: each
/// product `hi · y` is split exactly into its rounded value and error (a
/// fused multiply-add), each sum into its rounded value and error (Knuth's
/// two-sum), and the errors gather in `lo`. One operation errs by at most
/// about `2 ε²` of the magnitudes it combines.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DdPoly {
    hi: [f64; MAX_COEFFS],
    lo: [f64; MAX_COEFFS],
    len: usize,
}

impl DdPoly {
    pub(crate) fn constant(x: f64) -> Self {
        let mut p = DdPoly {
            hi: [0.0; MAX_COEFFS],
            lo: [0.0; MAX_COEFFS],
            len: 1,
        };
        p.hi[0] = x;
        p
    }

    /// `out ← self · q` for double coefficients `q`; `false` past
    /// [`MAX_COEFFS`].
    #[inline(always)]
    pub(crate) fn times_into(&self, q: &[f64], out: &mut Self) -> bool {
        out.hi = [0.0; MAX_COEFFS];
        out.lo = [0.0; MAX_COEFFS];
        out.len = 1;
        out.add_product(self, q, 1.0)
    }

    /// `self ← self + sign · p · q` for double coefficients `q` and `sign`
    /// ±1; `false` past [`MAX_COEFFS`].
    #[inline(always)]
    pub(crate) fn add_product(&mut self, p: &Self, q: &[f64], sign: f64) -> bool {
        let len = p.len + q.len() - 1;
        if q.is_empty() || len > MAX_COEFFS {
            return false;
        }
        for i in 0..p.len {
            let (hi, lo) = (sign * p.hi[i], sign * p.lo[i]);
            for (j, &y) in q.iter().enumerate() {
                let x = hi * y;
                let e = hi.mul_add(y, -x);
                let (s, t) = two_sum(self.hi[i + j], x);
                self.hi[i + j] = s;
                self.lo[i + j] += t + e + lo * y;
            }
        }
        self.len = self.len.max(len);
        true
    }

    /// The coefficients rounded to doubles.
    pub(crate) fn rounded(&self) -> Poly {
        let mut p = Poly::constant(0.0);
        for (c, (hi, lo)) in p.c.iter_mut().zip(self.hi.iter().zip(&self.lo)) {
            *c = hi + lo;
        }
        p.len = self.len;
        p
    }
}

/// `a + b` as its rounded value and its exact error (Knuth's two-sum).
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// Most coefficients of one half (even or odd powers).
const HALF: usize = MAX_COEFFS / 2;

/// The polynomials evaluated per frequency, as the columns of
/// [`Rational::table`]: `N` and `D` at `s = iω` as `E(u) + i ω O(u)`
/// (`u = ω²`, signs of `i^{2k}` applied), and the magnitude polynomials `Ñ`,
/// `D̃` at the real `ω` as `Ẽ(u) + ω Õ(u)`.
const N_EVEN: usize = 0;
const N_ODD: usize = 1;
const D_EVEN: usize = 2;
const D_ODD: usize = 3;
const NA_EVEN: usize = 4;
const NA_ODD: usize = 5;
const DA_EVEN: usize = 6;
const DA_ODD: usize = 7;
const COLUMNS: usize = 8;

/// Puts the even and odd halves of `c` (ascending powers of `s`) into
/// columns `even` and `odd` of `table`; `signed` applies `i^{2k} = (−1)^k`.
fn split_into(
    table: &mut [[f64; COLUMNS]; HALF],
    c: &[f64],
    even: usize,
    odd: usize,
    signed: bool,
) {
    for (i, &x) in c.iter().enumerate() {
        let k = i / 2;
        let sign = if signed && k % 2 == 1 { -1.0 } else { 1.0 };
        table[k][if i % 2 == 0 { even } else { odd }] = sign * x;
    }
}

/// `N / D` of a few real terms, with `γ` for its rounding bound.
#[derive(Debug, Clone)]
pub(crate) struct Rational {
    /// Row `k`: the coefficients of `u^k` of every polynomial evaluated
    /// (columns `N_EVEN` … `DA_ODD`), zero past a polynomial's degree, so
    /// that one Horner loop runs all eight at once.
    table: [[f64; COLUMNS]; HALF],
    /// Rows in use: by the numerator's columns (`N`, `Ñ`), by the
    /// denominator's (`D`, `D̃`), and the more of the two.
    num_rows: usize,
    den_rows: usize,
    rows: usize,
    pub gamma: f64,
}

impl Rational {
    /// The sum of `terms`, each `(numerator, denominator)` with ascending
    /// real coefficients (at most 4 and 3); `None` for more than
    /// [`MAX_TERMS`] terms or coefficients that are not finite.
    pub(crate) fn new(terms: &[(&[f64], &[f64])]) -> Option<Self> {
        if terms.is_empty() || terms.len() > MAX_TERMS {
            return None;
        }
        // Term by term: N ← N q_k + n_k D, D ← D q_k, and the same on the
        // magnitudes (which gives Ñ = Σ_k |n_k| Π_{j≠k} |q_j| and D̃ = Π |q_k|).
        let (mut num, mut num_abs) = (Poly::constant(0.0), Poly::constant(0.0));
        let (mut den, mut den_abs) = (Poly::constant(1.0), Poly::constant(1.0));
        for &(n, q) in terms {
            if n.len() > 4 || q.len() > 3 || q.is_empty() || n.is_empty() {
                return None;
            }
            let mut n_abs = [0.0; 4];
            let mut q_abs = [0.0; 3];
            for (a, x) in n_abs.iter_mut().zip(n) {
                *a = x.abs();
            }
            for (a, x) in q_abs.iter_mut().zip(q) {
                *a = x.abs();
            }
            let (n_abs, q_abs) = (&n_abs[..n.len()], &q_abs[..q.len()]);
            let grown = num.times(q)
                && num.add_product(&den, n)
                && num_abs.times(q_abs)
                && num_abs.add_product(&den_abs, n_abs)
                && den.times(q)
                && den_abs.times(q_abs);
            if !grown {
                return None;
            }
        }
        // At most eight roundings per term in forming the coefficients (a
        // product with a short factor and an addition in each of the two
        // updates of N).
        Self::from_polynomials((&num, &num_abs), (&den, &den_abs), 8 * terms.len())
    }

    /// `N / D` from the polynomials `num`, `den` (ascending powers of `s`)
    /// and magnitude polynomials `Ñ`, `D̃` that bound the coefficients' own
    /// rounding: each coefficient within `γ_roundings` times the
    /// magnitude's (`roundings` the longest chain of roundings behind one).
    /// `None` for coefficients that are not finite.
    pub(crate) fn from_polynomials(
        (num, num_abs): (&Poly, &Poly),
        (den, den_abs): (&Poly, &Poly),
        roundings: usize,
    ) -> Option<Self> {
        let (mut num, mut num_abs) = (*num, *num_abs);
        // Exact zeros at the top (a numerator of lower degree) cost Horner
        // steps for nothing.
        while num_abs.len > 1 && num_abs.c[num_abs.len - 1] == 0.0 {
            num.len -= 1;
            num_abs.len -= 1;
        }
        let finite = |p: &Poly| p.coefficients().iter().all(|x| x.is_finite());
        if !(finite(&num) && finite(&num_abs) && finite(den) && finite(den_abs)) {
            return None;
        }
        // The longest chain of roundings behind one value: those of the
        // coefficients, two per Horner step in u, four in recombining and
        // squaring and three in the reciprocal of |D|² (shared by two
        // frequencies); doubled for margin.
        let degree = num.len.max(den.len);
        let k = 2 * (roundings + 2 * degree + 7);
        let ke = k as f64 * f64::EPSILON;
        let mut table = [[0.0; COLUMNS]; HALF];
        split_into(&mut table, num.coefficients(), N_EVEN, N_ODD, true);
        split_into(&mut table, den.coefficients(), D_EVEN, D_ODD, true);
        split_into(&mut table, num_abs.coefficients(), NA_EVEN, NA_ODD, false);
        split_into(&mut table, den_abs.coefficients(), DA_EVEN, DA_ODD, false);
        Some(Rational {
            table,
            num_rows: num.len.div_ceil(2),
            den_rows: den.len.div_ceil(2),
            rows: num.len.max(den.len).div_ceil(2),
            gamma: ke / (1.0 - ke),
        })
    }
}

impl Rational {
    /// Upper bounds of the magnitude polynomials `Ñ(ω)` and `D̃(ω)` for every
    /// `0 ≤ ω ≤ w_max`: their coefficients are non-negative, so they do not
    /// decrease with `ω`, and their values at `w_max` (a Horner chain of
    /// non-negative terms, within `2 · degree · ε` relative) are inflated by
    /// far more than that rounding.
    pub(crate) fn magnitude_ceiling(&self, w_max: f64) -> (f64, f64) {
        let u = w_max * w_max;
        let eval = |col: usize| {
            self.table[..self.rows]
                .iter()
                .rev()
                .fold(0.0, |acc, row| acc * u + row[col])
        };
        let inflate = 1.0 + 1e-12;
        (
            (eval(NA_EVEN) + w_max * eval(NA_ODD)) * inflate,
            (eval(DA_EVEN) + w_max * eval(DA_ODD)) * inflate,
        )
    }
}

/// The value `N/D` at `P` vectors of frequencies `w` (rad/s), computed
/// side by side so that their dependency chains overlap, and whether each
/// lane is trusted: its rounding bound at most `limit / 2` of it, and the
/// modal data's own error (`bound`, squared and in the units of `|H|²`) at
/// most `(limit / 2)²` of `|H|²`; values not finite fail.
///
/// With `MAGNITUDES` the rounding bound takes `Ñ` and `D̃` at each lane's
/// own frequency; without, the ceilings `magnitudes` (from
/// [`Rational::magnitude_ceiling`] over the lanes' range), which halves the
/// Horner work and can only refuse more.
#[inline(always)]
#[allow(clippy::type_complexity)]
pub(crate) fn values<S: pulp::Simd, const P: usize, const MAGNITUDES: bool>(
    simd: S,
    r: &Rational,
    w: [S::f64s; P],
    half_limit2: f64,
    bound: f64,
    magnitudes: (f64, f64),
) -> ([S::f64s; P], [S::f64s; P], [S::m64s; P]) {
    let mut u = w;
    for u in &mut u {
        *u = simd.mul_f64s(*u, *u);
    }
    let acc = horner::<S, P, MAGNITUDES>(simd, r, &u);
    let big = simd.splat_f64s(f64::MAX);
    let one = simd.splat_f64s(1.0);
    let two_gamma2 = 2.0 * r.gamma * r.gamma;
    // 2γ²Ñ² and −2γ²D̃² with the ceilings.
    let (c_n_max, neg_c_d_max) = (
        simd.splat_f64s(two_gamma2 * magnitudes.0 * magnitudes.0),
        simd.splat_f64s(-two_gamma2 * magnitudes.1 * magnitudes.1),
    );
    let two_gamma2 = simd.splat_f64s(two_gamma2);
    let half = simd.splat_f64s(half_limit2);
    let bound = simd.splat_f64s(bound);
    let tiny = simd.splat_f64s(f64::MIN_POSITIVE);
    let (d2s, invs, ab) = reciprocals::<S, P>(simd, &acc, &w);
    let mut normal = [simd.less_than_f64s(one, one); P];
    for p in 0..P {
        normal[p] = simd.and_m64s(
            simd.less_than_or_equal_f64s(ab[p], big),
            simd.greater_than_or_equal_f64s(ab[p], tiny),
        );
    }
    let mut hr = [one; P];
    let mut hi = [one; P];
    let mut oks = [simd.less_than_f64s(one, one); P];
    for p in 0..P {
        let a = &acc[p];
        let (ne, de) = (a[N_EVEN], a[D_EVEN]);
        let no = simd.mul_f64s(w[p], a[N_ODD]);
        let d_odd = simd.mul_f64s(w[p], a[D_ODD]);
        let (c_n, neg_c_d) = if MAGNITUDES {
            let na = simd.mul_add_f64s(w[p], a[NA_ODD], a[NA_EVEN]);
            let da = simd.mul_add_f64s(w[p], a[DA_ODD], a[DA_EVEN]);
            (
                simd.mul_f64s(two_gamma2, simd.mul_f64s(na, na)),
                simd.neg_f64s(simd.mul_f64s(two_gamma2, simd.mul_f64s(da, da))),
            )
        } else {
            (c_n_max, neg_c_d_max)
        };
        // H = N conj(D) / |D|².
        let n2 = simd.mul_add_f64s(ne, ne, simd.mul_f64s(no, no));
        let (d2, inv) = (d2s[p], invs[p]);
        let re = simd.mul_add_f64s(ne, de, simd.mul_f64s(no, d_odd));
        let im = simd.mul_add_f64s(no, de, simd.neg_f64s(simd.mul_f64s(ne, d_odd)));
        hr[p] = simd.mul_f64s(re, inv);
        hi[p] = simd.mul_f64s(im, inv);
        // Trusted where 2γ²Ñ²/|N|² + 2γ²D̃²/|D|² + bound/|H|² ≤ (limit/2)²:
        // then the rounding bound γ (Ñ/|N| + D̃/|D|) (squared with
        // (a + b)² ≤ 2 (a² + b²)) and the modal data's error (`bound`, in the
        // units of |H|²) are each within limit/2. Multiplied out by |N|²|D|²:
        // c_N |D|² + bound |D|⁴ ≤ |N|² ((limit/2)² |D|² − c_D), with the
        // right side finite (so |N|² is, and |D|² is normal: so are H's parts).
        let rhs = simd.mul_f64s(n2, simd.mul_add_f64s(half, d2, neg_c_d));
        let lhs = simd.mul_add_f64s(simd.mul_f64s(bound, d2), d2, simd.mul_f64s(c_n, d2));
        let ok = simd.and_m64s(
            normal[p],
            simd.and_m64s(
                simd.less_than_or_equal_f64s(lhs, rhs),
                simd.less_than_or_equal_f64s(rhs, big),
            ),
        );
        oks[p] = ok;
    }
    (hr, hi, oks)
}

/// What the values of a block need for one verdict over the whole block
/// ([`Extents::trusted`]), gathered lane by lane as they are computed: the
/// least `|N|²` and `|D|²`, the largest `|D|²`, the range of the numbers the
/// reciprocals were taken of, and a sum that stays zero only while every
/// value is finite (`x · 0` is not a number for an infinite or undefined
/// `x`, and stays so).
pub(crate) struct Extents<S: pulp::Simd> {
    n2_lo: S::f64s,
    d2_lo: S::f64s,
    d2_hi: S::f64s,
    taken_lo: S::f64s,
    taken_hi: S::f64s,
    finite: S::f64s,
}

impl<S: pulp::Simd> Extents<S> {
    #[inline(always)]
    pub(crate) fn new(simd: S) -> Self {
        let (inf, zero) = (simd.splat_f64s(f64::INFINITY), simd.splat_f64s(0.0));
        Extents {
            n2_lo: inf,
            d2_lo: inf,
            d2_hi: zero,
            taken_lo: inf,
            taken_hi: zero,
            finite: zero,
        }
    }

    /// Whether every value gathered passes the test of [`values`] (with the
    /// ceilings `magnitudes`): each of its three terms is largest where
    /// `|N|²` or `|D|²` is least (or `|D|²` largest), so
    /// `2γ²Ñ²/min|N|² + 2γ²D̃²/min|D|² + bound · max|D|²/min|N|² ≤ (limit/2)²`
    /// clears them all; every value finite and every reciprocal taken of a
    /// normal number, too.
    #[inline(always)]
    pub(crate) fn trusted(
        &self,
        simd: S,
        r: &Rational,
        half_limit2: f64,
        bound: f64,
        magnitudes: (f64, f64),
    ) -> bool {
        let n2 = simd.reduce_min_f64s(self.n2_lo);
        let (d2_lo, d2_hi) = (
            simd.reduce_min_f64s(self.d2_lo),
            simd.reduce_max_f64s(self.d2_hi),
        );
        let (taken_lo, taken_hi) = (
            simd.reduce_min_f64s(self.taken_lo),
            simd.reduce_max_f64s(self.taken_hi),
        );
        let finite = simd.reduce_sum_f64s(self.finite) == 0.0;
        let two_gamma2 = 2.0 * r.gamma * r.gamma;
        let c_n = two_gamma2 * magnitudes.0 * magnitudes.0;
        let c_d = two_gamma2 * magnitudes.1 * magnitudes.1;
        finite
            && taken_lo >= f64::MIN_POSITIVE
            && taken_hi <= f64::MAX
            && c_n / n2 + c_d / d2_lo + bound * d2_hi / n2 <= half_limit2
    }
}

/// The value `N/D` at `P` vectors of frequencies `w` (rad/s), as
/// [`values`] computes it, with no verdict per lane: what the verdict needs
/// is gathered into `extents`.
#[inline(always)]
pub(crate) fn values_extents<S: pulp::Simd, const P: usize>(
    simd: S,
    r: &Rational,
    w: [S::f64s; P],
    extents: &mut Extents<S>,
) -> ([S::f64s; P], [S::f64s; P]) {
    let mut u = w;
    for u in &mut u {
        *u = simd.mul_f64s(*u, *u);
    }
    let acc = horner::<S, P, false>(simd, r, &u);
    let (d2s, invs, taken) = reciprocals::<S, P>(simd, &acc, &w);
    let one = simd.splat_f64s(1.0);
    let zero = simd.splat_f64s(0.0);
    let (mut hr, mut hi) = ([one; P], [one; P]);
    let e = extents;
    for p in 0..P {
        let a = &acc[p];
        let (ne, de) = (a[N_EVEN], a[D_EVEN]);
        let no = simd.mul_f64s(w[p], a[N_ODD]);
        let d_odd = simd.mul_f64s(w[p], a[D_ODD]);
        let n2 = simd.mul_add_f64s(ne, ne, simd.mul_f64s(no, no));
        let re = simd.mul_add_f64s(ne, de, simd.mul_f64s(no, d_odd));
        let im = simd.mul_add_f64s(no, de, simd.neg_f64s(simd.mul_f64s(ne, d_odd)));
        hr[p] = simd.mul_f64s(re, invs[p]);
        hi[p] = simd.mul_f64s(im, invs[p]);
        e.n2_lo = simd.min_f64s(e.n2_lo, n2);
        e.d2_lo = simd.min_f64s(e.d2_lo, d2s[p]);
        e.d2_hi = simd.max_f64s(e.d2_hi, d2s[p]);
        if p % 2 == 0 {
            e.taken_lo = simd.min_f64s(e.taken_lo, taken[p]);
            e.taken_hi = simd.max_f64s(e.taken_hi, taken[p]);
        }
        e.finite = simd.mul_add_f64s(hr[p], zero, e.finite);
        e.finite = simd.mul_add_f64s(hi[p], zero, e.finite);
    }
    (hr, hi)
}

/// Horner's rule in `u = ω²` at `P` vectors: the numerator's two value
/// polynomials, then the denominator's (and their magnitude ones too with
/// `MAGNITUDES`), each from its own top row, which starts the chains (the
/// first step from zero is exact).
#[inline(always)]
fn horner<S: pulp::Simd, const P: usize, const MAGNITUDES: bool>(
    simd: S,
    r: &Rational,
    u: &[S::f64s; P],
) -> [[S::f64s; COLUMNS]; P] {
    let mut acc = [[simd.splat_f64s(0.0); COLUMNS]; P];
    let groups: [(&[usize], usize); 2] = if MAGNITUDES {
        [
            (&[N_EVEN, N_ODD, NA_EVEN, NA_ODD], r.num_rows),
            (&[D_EVEN, D_ODD, DA_EVEN, DA_ODD], r.den_rows),
        ]
    } else {
        [
            (&[N_EVEN, N_ODD], r.num_rows),
            (&[D_EVEN, D_ODD], r.den_rows),
        ]
    };
    for (columns, rows) in groups {
        let last = rows.max(1) - 1;
        for &col in columns {
            let c = simd.splat_f64s(r.table[last][col]);
            for acc in &mut acc {
                acc[col] = c;
            }
        }
        for row in r.table[..last].iter().rev() {
            for &col in columns {
                let c = simd.splat_f64s(row[col]);
                for p in 0..P {
                    acc[p][col] = simd.mul_add_f64s(acc[p][col], u[p], c);
                }
            }
        }
    }
    acc
}

/// `|D|²` of every vector, and their reciprocals from one division for two
/// vectors (`1/(ab) · b` and `1/(ab) · a`: the division's throughput bounds
/// the evaluation otherwise), with the number each reciprocal was taken of
/// (`ab`, or `|D|²` for the last of an odd count), which must be a normal
/// number for the reciprocals to be right.
#[inline(always)]
#[allow(clippy::type_complexity)]
fn reciprocals<S: pulp::Simd, const P: usize>(
    simd: S,
    acc: &[[S::f64s; COLUMNS]; P],
    w: &[S::f64s; P],
) -> ([S::f64s; P], [S::f64s; P], [S::f64s; P]) {
    let one = simd.splat_f64s(1.0);
    let mut d2s = [one; P];
    let mut invs = [one; P];
    let mut taken = [one; P];
    for p in 0..P {
        let (de, d_odd) = (acc[p][D_EVEN], simd.mul_f64s(w[p], acc[p][D_ODD]));
        d2s[p] = simd.mul_add_f64s(de, de, simd.mul_f64s(d_odd, d_odd));
    }
    let mut p = 0;
    while p + 1 < P {
        let ab = simd.mul_f64s(d2s[p], d2s[p + 1]);
        let inv = simd.div_f64s(one, ab);
        invs[p] = simd.mul_f64s(inv, d2s[p + 1]);
        invs[p + 1] = simd.mul_f64s(inv, d2s[p]);
        (taken[p], taken[p + 1]) = (ab, ab);
        p += 2;
    }
    if p < P {
        invs[p] = simd.div_f64s(one, d2s[p]);
        taken[p] = d2s[p];
    }
    (d2s, invs, taken)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_evaluates_at_i_omega() {
        // p(s) = 1 − 2 s + 3 s² + 4 s³ − 5 s⁴ at s = 0.7i, against complex powers.
        let c = [1.0, -2.0, 3.0, 4.0, -5.0];
        let s = nalgebra::Complex::new(0.0, 0.7);
        let want: nalgebra::Complex<f64> = c
            .iter()
            .enumerate()
            .map(|(k, &x)| s.powu(k as u32) * x)
            .sum();
        let mut table = [[0.0; COLUMNS]; HALF];
        split_into(&mut table, &c, N_EVEN, N_ODD, true);
        let m: Vec<f64> = c.iter().map(|x| x.abs()).collect();
        split_into(&mut table, &m, NA_EVEN, NA_ODD, false);
        let (w, u) = (0.7f64, 0.49f64);
        let ev = |col: usize| table.iter().rev().fold(0.0, |acc, row| acc * u + row[col]);
        let got = nalgebra::Complex::new(ev(N_EVEN), w * ev(N_ODD));
        assert!((got - want).norm() < 1e-15 * want.norm());
        let abs = ev(NA_EVEN) + w * ev(NA_ODD);
        let want_abs: f64 = c
            .iter()
            .enumerate()
            .map(|(k, x)| x.abs() * w.powi(k as i32))
            .sum();
        assert!((abs - want_abs).abs() < 1e-15 * want_abs);
    }

    /// The magnitude ceilings bound `Ñ(ω) = Σ_k ñ_k Π_{j≠k} q̃_j` and
    /// `D̃(ω) = Π_k q̃_k` on `[0, w_max]` (evaluated here term by term at `ω`,
    /// not from the combined coefficients) and are tight at `w_max`.
    #[test]
    fn magnitude_ceilings_bound_the_magnitudes_below_w_max() {
        let terms: [(&[f64], &[f64]); 4] = [
            (&[1.0, -0.5, 0.1, -0.01], &[900.0, 3.0, 1.0]),
            (&[-2.0, 0.3], &[40.0, 1.0]),
            (&[0.7, 0.2, -0.05, 0.003], &[1.6e4, 25.0, 1.0]),
            (&[5.0], &[7.0, 1.0]),
        ];
        let r = Rational::new(&terms).expect("four terms");
        let at = |c: &[f64], w: f64| -> f64 {
            c.iter()
                .enumerate()
                .map(|(i, x)| x.abs() * w.powi(i as i32))
                .sum()
        };
        let magnitudes = |w: f64| -> (f64, f64) {
            let d: f64 = terms.iter().map(|(_, q)| at(q, w)).product();
            let n: f64 = (0..terms.len())
                .map(|k| {
                    let others: f64 = (0..terms.len())
                        .filter(|&j| j != k)
                        .map(|j| at(terms[j].1, w))
                        .product();
                    at(terms[k].0, w) * others
                })
                .sum();
            (n, d)
        };
        for w_max in [0.0, 0.3, 5.0, 60.0, 300.0] {
            let (n_max, d_max) = r.magnitude_ceiling(w_max);
            for i in 0..=50 {
                let (n, d) = magnitudes(w_max * i as f64 / 50.0);
                assert!(n <= n_max && d <= d_max, "w_max {w_max}, step {i}");
            }
            let (n, d) = magnitudes(w_max);
            assert!(n_max <= n * (1.0 + 1e-11) && d_max <= d * (1.0 + 1e-11));
        }
    }

    /// Where `D(iω) = 0` (an undamped pole met exactly) the value is not
    /// trusted, even where `N(iω) = 0` too (0/0 would pass the verdict's
    /// products): with one vector and with two sharing a division.
    #[test]
    fn a_pole_on_the_axis_is_not_trusted() {
        let s = pulp::Scalar::new();
        let r = Rational::new(&[(&[0.0], &[4.0, 0.0, 1.0])]).expect("one term");
        let ceilings = r.magnitude_ceiling(3.0);
        let ([hr], _, [ok]) = values::<_, 1, true>(s, &r, [2.0], 1e-20, 0.0, ceilings);
        assert!(!ok, "trusted {hr} at the pole");
        let ([_, _], _, [ok_pole, _]) =
            values::<_, 2, false>(s, &r, [2.0, 1.0], 1e-20, 0.0, ceilings);
        assert!(!ok_pole);
        // Away from the pole the zero numerator is trusted as 0.
        let ([hr], [hi], [ok]) = values::<_, 1, true>(s, &r, [1.0], 1e-20, 0.0, ceilings);
        assert!(ok && hr == 0.0 && hi == 0.0);
    }

    #[test]
    fn too_many_terms_are_refused() {
        let t: (&[f64], &[f64]) = (&[1.0, 0.5, 0.1, 0.01], &[2.0, 0.3, 1.0]);
        assert!(Rational::new(&[t; MAX_TERMS]).is_some());
        assert!(Rational::new(&[t; MAX_TERMS + 1]).is_none());
    }
}
