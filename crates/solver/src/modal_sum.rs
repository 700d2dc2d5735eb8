//! The modal sum `Σ_k (p0_k + s p1_k + s² p2_k) / (s − λ_k)` at `s = iω`,
//! evaluated for many frequencies at once.
//!
//! The state matrix is real, so its complex eigenvalues come in conjugate
//! pairs with conjugate residues. Each pair is summed as one real-coefficient
//! second-order term
//!
//! ```text
//! (n3 s³ + n2 s² + n1 s + n0) / (s² − 2 Re λ s + |λ|²),
//! n3 = 2 Re p2, n2 = 2 Re(p1 − p2 λ̄), n1 = 2 Re(p0 − p1 λ̄), n0 = −2 Re(p0 λ̄),
//! ```
//!
//! and every other eigenvalue (a real one: an overdamped mode) singly. Every
//! term is then a quotient `(A(ω) + i B(ω)) / (C(ω) + i D(ω))` of real
//! polynomials in `ω`. The loop runs over a vector of frequencies at a time
//! with the terms innermost and the sums in registers, compiled for the
//! processor's widest vector instructions (chosen at run time), one real
//! division `1/|C + iD|²` per term; each frequency checks that its
//! denominators lie in `[1/SAFE, SAFE]`.
//!
//! Each frequency also gets a first-order bound on its rounding error,
//! `ε · cond(V) · Σ_k e_k(ω) / |D_k(ω)|`, where `e_k` collects the magnitudes
//! entering term `k`'s numerator. The sum of quotients is bounded without a
//! square root by Cauchy–Schwarz, `(Σ e_k/|D_k|)² ≤ N Σ e_k²/|D_k|²`.
//! Value and verdict at a frequency depend on that frequency only.

use crate::state::C64;

/// `|s − λ|² ≤ RESONANCE · |λ|²` is treated as an undamped resonance.
const RESONANCE: f64 = 1e-30;

/// Denominators within `[1/SAFE, SAFE]` keep every term and its error
/// clear of overflow and underflow; a frequency with a denominator outside
/// is not trusted.
const SAFE: f64 = 1e70;

/// One term `(A(ω) + i B(ω)) / (C(ω) + i D(ω))` with
/// `A = a0 + a1 ω + a2 ω²`, `B = b0 + b1 ω + b2 ω² + b3 ω³`, `C = c0 + c2 ω²`,
/// `D = d0 + d1 ω`, its error magnitude `e(ω) = e0 + e1 ω + e2 ω² + e3 ω³`
/// and `res`, which scales `C² + D²` to `|s − λ|² / |λ|²` for the resonance
/// test (exactly for a single eigenvalue; for a pair the nearer member
/// dominates `|D|² = |s − λ|² |s − λ̄|² ≈ |s − λ|² · 4|λ|²`).
#[derive(Debug, Clone, Copy)]
struct Term {
    a: [f64; 3],
    b: [f64; 4],
    c0: f64,
    c2: f64,
    d0: f64,
    d1: f64,
    e: [f64; 4],
    res: f64,
    /// A conjugate pair (`a1 = b0 = b2 = d0 = 0`, `c2 = −1`, which its loop
    /// leaves out), or a single eigenvalue.
    pair: bool,
}

impl Term {
    /// The pair of `λ` (positive imaginary part) and `λ̄` with numerators
    /// `p = [p0, p1, p2]` at `λ`.
    fn pair(lambda: C64, p: [C64; 3]) -> Self {
        let lb = lambda.conj();
        let l = lambda.norm();
        let q0 = lambda.norm_sqr();
        let [n0, n1, n2, n3] = [
            -2.0 * (p[0] * lb).re,
            2.0 * (p[0] - p[1] * lb).re,
            2.0 * (p[1] - p[2] * lb).re,
            2.0 * p[2].re,
        ];
        let a = [p[0].norm(), p[1].norm(), p[2].norm()];
        Term {
            // (n0 − n2 ω²) + i ω (n1 − n3 ω²) over (|λ|² − ω²) − i 2 Re λ ω.
            a: [n0, 0.0, -n2],
            b: [0.0, n1, 0.0, -n3],
            c0: q0,
            c2: -1.0,
            d0: 0.0,
            d1: -2.0 * lambda.re,
            e: [
                2.0 * a[0] * l,
                2.0 * (a[0] + a[1] * l),
                2.0 * (a[1] + a[2] * l),
                2.0 * a[2],
            ],
            res: 1.0 / (4.0 * q0 * q0),
            pair: true,
        }
    }

    /// The term of one eigenvalue `λ` with numerators `p = [p0, p1, p2]`.
    fn single(lambda: C64, p: [C64; 3]) -> Self {
        Term {
            // (p0 + iω p1 − ω² p2) / (iω − λ).
            a: [p[0].re, -p[1].im, -p[2].re],
            b: [p[0].im, p[1].re, -p[2].im, 0.0],
            c0: -lambda.re,
            c2: 0.0,
            d0: -lambda.im,
            d1: 1.0,
            e: [p[0].norm(), p[1].norm(), p[2].norm(), 0.0],
            res: 1.0 / lambda.norm_sqr(),
            pair: false,
        }
    }
}

/// The terms of one response, ready to evaluate.
#[derive(Debug, Clone)]
pub(crate) struct ModalTerms {
    /// The pairs, then the single terms.
    terms: Vec<Term>,
    /// How many pairs lead `terms`.
    pairs: usize,
    arch: pulp::Arch,
}

/// How far a kernel's value at one frequency can be trusted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Trust {
    /// The value, trusted to the kernel's limit.
    Value,
    /// The modal terms cancel beyond double precision, or the continuants
    /// left their range: solve directly.
    Cancelled,
    /// `iω` lies on an eigenvalue (zero damping).
    Resonance,
}

impl ModalTerms {
    /// Pairs each eigenvalue of positive imaginary part with its conjugate
    /// (within `1e-12 |λ|`); the numerators `p0 + s p1 + s² p2` of the pair's
    /// first member define both.
    pub(crate) fn new(lambdas: &[C64], p0: &[C64], p1: &[C64], p2: &[C64]) -> Self {
        let m = lambdas.len();
        let mut used = vec![false; m];
        let mut terms = Vec::new();
        for k in 0..m {
            if used[k] {
                continue;
            }
            used[k] = true;
            let lk = lambdas[k];
            // The nearest unused eigenvalue of opposite imaginary sign to λ̄.
            let partner = (0..m)
                .filter(|&j| !used[j] && lk.im != 0.0 && lambdas[j].im * lk.im < 0.0)
                .map(|j| (j, (lambdas[j] - lk.conj()).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .filter(|&(_, d)| d <= 1e-12 * lk.norm())
                .map(|(j, _)| j);
            match partner {
                Some(j) => {
                    used[j] = true;
                    // The member with positive imaginary part carries the numerators.
                    let top = if lk.im > 0.0 { k } else { j };
                    terms.push(Term::pair(lambdas[top], [p0[top], p1[top], p2[top]]));
                }
                None => terms.push(Term::single(lk, [p0[k], p1[k], p2[k]])),
            }
        }
        terms.sort_by_key(|t| !t.pair);
        ModalTerms {
            pairs: terms.iter().filter(|t| t.pair).count(),
            terms,
            arch: pulp::Arch::new(),
        }
    }

    /// How many terms the sum has (a pair counts once).
    pub(crate) fn term_count(&self) -> usize {
        self.terms.len()
    }

    /// The sum at each `ω = to_omega · x ≥ 0` (rad/s) for `x` in `freqs`
    /// (`to_omega = 2π` for frequencies in Hz), with
    /// `eps_cond = ε·cond(V)` and the accepted relative rounding error
    /// `limit`, into `sums` (same length as `freqs`), and how far each can be
    /// trusted into `trust`.
    pub(crate) fn evaluate(
        &self,
        freqs: &[f64],
        to_omega: f64,
        eps_cond: f64,
        limit: f64,
        sums: &mut [C64],
        trust: &mut [Trust],
    ) {
        self.arch
            .dispatch(self.op(freqs, to_omega, eps_cond, limit, sums, trust));
    }

    /// The work of [`ModalTerms::evaluate`], for any instruction set.
    fn op<'a>(
        &'a self,
        freqs: &'a [f64],
        to_omega: f64,
        eps_cond: f64,
        limit: f64,
        sums: &'a mut [C64],
        trust: &'a mut [Trust],
    ) -> ModalSums<'a> {
        assert!(
            sums.len() == freqs.len() && trust.len() == freqs.len(),
            "one sum and one verdict per frequency"
        );
        ModalSums {
            terms: &self.terms,
            pairs: self.pairs,
            freqs,
            to_omega,
            scale: self.terms.len() as f64 * eps_cond * eps_cond,
            limit2: limit * limit,
            sums,
            trust,
        }
    }
}

/// [`ModalTerms::evaluate`] as a [`pulp::WithSimd`] operation, so
/// that it is compiled (inlined) with the instruction set chosen at run
/// time.
struct ModalSums<'a> {
    terms: &'a [Term],
    pairs: usize,
    freqs: &'a [f64],
    to_omega: f64,
    /// `N (ε·cond)²`: the squared error bound is `scale · Σ e²/|D|²`.
    scale: f64,
    limit2: f64,
    sums: &'a mut [C64],
    trust: &'a mut [Trust],
}

/// Lanes of the widest vector type (`f64` lanes of any [`pulp::Simd`]: 8
/// with AVX-512).
const MAX_LANES: usize = 8;

impl pulp::WithSimd for ModalSums<'_> {
    type Output = ();

    /// The sums, a vector of frequencies at a time (8 with
    /// AVX-512, 4 with AVX2, 1 in the scalar fallback; the last vector
    /// padded with 0 Hz, whose results are discarded), each verdict taken
    /// in the vector registers.
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let lanes = S::F64_LANES;
        assert!(lanes <= MAX_LANES, "{lanes} lanes");
        let (one, zero) = (simd.splat_f64s(1.0), simd.splat_f64s(0.0));
        let to_w = simd.splat_f64s(self.to_omega);
        let (mut re, mut im, mut good, mut near) = (
            [0.0; MAX_LANES],
            [0.0; MAX_LANES],
            [0.0; MAX_LANES],
            [0.0; MAX_LANES],
        );
        for (k, f) in self.freqs.chunks(lanes).enumerate() {
            let w = simd.mul_f64s(simd.partial_load_f64s(f), to_w);
            let acc = chunk_sums(simd, self.terms, self.pairs, w);
            let ok = verdict(simd, &acc, self.scale, self.limit2);
            simd.partial_store_f64s(&mut re[..lanes], acc.sr);
            simd.partial_store_f64s(&mut im[..lanes], acc.si);
            simd.partial_store_f64s(&mut good[..lanes], simd.select_f64s(ok, one, zero));
            simd.partial_store_f64s(&mut near[..lanes], acc.near);
            for l in 0..f.len() {
                let at = k * lanes + l;
                self.sums[at] = C64::new(re[l], im[l]);
                self.trust[at] = if good[l] > 0.5 {
                    Trust::Value
                } else if near[l] <= RESONANCE {
                    Trust::Resonance
                } else {
                    Trust::Cancelled
                };
            }
        }
    }
}

/// Whether each lane of `acc` is trusted: its error bound within `limit²`
/// of `|sum|²`, the sum finite, clear of resonance and its denominators in
/// `[1/SAFE, SAFE]`. Written so that NaN fails every test.
#[inline(always)]
fn verdict<S: pulp::Simd>(simd: S, acc: &LaneSums<S::f64s>, scale: f64, limit2: f64) -> S::m64s {
    let splat = |v: f64| simd.splat_f64s(v);
    let big = splat(f64::MAX);
    let n2 = simd.mul_add_f64s(acc.sr, acc.sr, simd.mul_f64s(acc.si, acc.si));
    let bound = simd.mul_f64s(splat(scale), acc.err);
    let tests = [
        simd.less_than_or_equal_f64s(bound, simd.mul_f64s(splat(limit2), n2)),
        simd.less_than_or_equal_f64s(simd.abs_f64s(acc.sr), big),
        simd.less_than_or_equal_f64s(simd.abs_f64s(acc.si), big),
        simd.greater_than_f64s(acc.near, splat(RESONANCE)),
        simd.greater_than_or_equal_f64s(acc.lo, splat(1.0 / SAFE)),
        simd.less_than_or_equal_f64s(acc.hi, splat(SAFE)),
    ];
    tests[1..]
        .iter()
        .fold(tests[0], |ok, &t| simd.and_m64s(ok, t))
}

/// The sums of one vector of frequencies: the value (real, imaginary), the
/// squared error scale, the nearest approach to an eigenvalue and the
/// smallest and largest denominator.
struct LaneSums<V> {
    sr: V,
    si: V,
    err: V,
    near: V,
    lo: V,
    hi: V,
}

/// `(C, D, C² + D²)` of term `t` (a pair when `PAIR`) at `ω = w`, `w2 = ω²`.
#[inline(always)]
fn denominator<S: pulp::Simd, const PAIR: bool>(
    simd: S,
    t: &Term,
    w: S::f64s,
    w2: S::f64s,
) -> [S::f64s; 3] {
    let (dre, dim) = if PAIR {
        (
            simd.sub_f64s(simd.splat_f64s(t.c0), w2),
            simd.mul_f64s(simd.splat_f64s(t.d1), w),
        )
    } else {
        (
            simd.mul_add_f64s(simd.splat_f64s(t.c2), w2, simd.splat_f64s(t.c0)),
            simd.mul_add_f64s(simd.splat_f64s(t.d1), w, simd.splat_f64s(t.d0)),
        )
    };
    [
        dre,
        dim,
        simd.mul_add_f64s(dre, dre, simd.mul_f64s(dim, dim)),
    ]
}

/// `(A, B)` of term `t` (a pair when `PAIR`) at `ω = w`, `w2 = ω²`.
#[inline(always)]
fn numerator<S: pulp::Simd, const PAIR: bool>(
    simd: S,
    t: &Term,
    w: S::f64s,
    w2: S::f64s,
) -> (S::f64s, S::f64s) {
    let splat = |v: f64| simd.splat_f64s(v);
    let a = simd.mul_add_f64s(splat(t.a[2]), w2, splat(t.a[0]));
    if PAIR {
        let b = simd.mul_add_f64s(splat(t.b[3]), w2, splat(t.b[1]));
        (a, simd.mul_f64s(w, b))
    } else {
        let a = simd.mul_add_f64s(splat(t.a[1]), w, a);
        let b = simd.mul_add_f64s(splat(t.b[3]), w, splat(t.b[2]));
        let b = simd.mul_add_f64s(b, w, splat(t.b[1]));
        (a, simd.mul_add_f64s(b, w, splat(t.b[0])))
    }
}

impl<V: Copy> LaneSums<V> {
    /// Adds every term of `terms` (pairs when `PAIR`).
    #[inline(always)]
    fn add_all<S: pulp::Simd<f64s = V>, const PAIR: bool>(
        &mut self,
        simd: S,
        terms: &[Term],
        w: V,
        w2: V,
    ) {
        let one = simd.splat_f64s(1.0);
        for t in terms {
            let [dre, dim, den] = denominator::<S, PAIR>(simd, t, w, w2);
            let inv = simd.div_f64s(one, den);
            let (nre, nim) = numerator::<S, PAIR>(simd, t, w, w2);
            let re = simd.mul_add_f64s(nre, dre, simd.mul_f64s(nim, dim));
            let im = simd.mul_add_f64s(nim, dre, simd.neg_f64s(simd.mul_f64s(nre, dim)));
            self.sr = simd.mul_add_f64s(re, inv, self.sr);
            self.si = simd.mul_add_f64s(im, inv, self.si);
            let c = t.e;
            let e = simd.mul_add_f64s(simd.splat_f64s(c[3]), w, simd.splat_f64s(c[2]));
            let e = simd.mul_add_f64s(e, w, simd.splat_f64s(c[1]));
            let e = simd.mul_add_f64s(e, w, simd.splat_f64s(c[0]));
            self.err = simd.mul_add_f64s(simd.mul_f64s(e, e), inv, self.err);
            self.near = simd.min_f64s(simd.mul_f64s(den, simd.splat_f64s(t.res)), self.near);
            self.lo = simd.min_f64s(den, self.lo);
            self.hi = simd.max_f64s(den, self.hi);
        }
    }
}

/// Every term's contribution at the frequencies `w` (rad/s): the pairs
/// (`terms[..pairs]`), then the single terms.
#[inline(always)]
fn chunk_sums<S: pulp::Simd>(
    simd: S,
    terms: &[Term],
    pairs: usize,
    w: S::f64s,
) -> LaneSums<S::f64s> {
    let w2 = simd.mul_f64s(w, w);
    let (zero, inf) = (simd.splat_f64s(0.0), simd.splat_f64s(f64::INFINITY));
    let mut acc = LaneSums {
        sr: zero,
        si: zero,
        err: zero,
        near: inf,
        lo: inf,
        hi: zero,
    };
    acc.add_all::<S, true>(simd, &terms[..pairs], w, w2);
    acc.add_all::<S, false>(simd, &terms[pairs..], w, w2);
    acc
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The value of the modal sum at one frequency.
    #[derive(Debug, Clone, Copy, PartialEq)]
    enum ModalValue {
        Value(C64),
        Cancelled,
        Resonance,
    }

    impl ModalTerms {
        /// Pair terms and single terms.
        fn counts(&self) -> (usize, usize) {
            (self.pairs, self.terms.len() - self.pairs)
        }

        /// The sum at each `ω ≥ 0` (rad/s) of `omegas` (dispatched).
        fn values(&self, omegas: &[f64], eps_cond: f64, limit: f64) -> Vec<ModalValue> {
            self.evaluate_on(None::<pulp::Scalar>, omegas, eps_cond, limit)
        }

        /// As [`ModalTerms::values`] on the instruction set of `simd`.
        fn evaluate_with<S: pulp::Simd>(
            &self,
            simd: S,
            omegas: &[f64],
            eps_cond: f64,
            limit: f64,
        ) -> Vec<ModalValue> {
            self.evaluate_on(Some(simd), omegas, eps_cond, limit)
        }

        fn evaluate_on<S: pulp::Simd>(
            &self,
            simd: Option<S>,
            omegas: &[f64],
            eps_cond: f64,
            limit: f64,
        ) -> Vec<ModalValue> {
            let w = omegas;
            let mut sums = vec![C64::new(0.0, 0.0); w.len()];
            let mut trust = vec![Trust::Cancelled; w.len()];
            match simd {
                None => self.evaluate(w, 1.0, eps_cond, limit, &mut sums, &mut trust),
                Some(simd) => {
                    let op = self.op(w, 1.0, eps_cond, limit, &mut sums, &mut trust);
                    pulp::WithSimd::with_simd(op, simd);
                }
            }
            sums.iter()
                .zip(&trust)
                .map(|(&v, t)| match t {
                    Trust::Value => ModalValue::Value(v),
                    Trust::Cancelled => ModalValue::Cancelled,
                    Trust::Resonance => ModalValue::Resonance,
                })
                .collect()
        }
    }

    /// `Σ_k (p0_k + s p1_k + s² p2_k) / (s − λ_k)` at `s = iω`, one complex
    /// quotient per eigenvalue (the definition).
    fn term_by_term(lambdas: &[C64], [p0, p1, p2]: [&[C64]; 3], w: f64) -> C64 {
        let s = C64::new(0.0, w);
        (0..lambdas.len())
            .map(|k| (p0[k] + s * p1[k] + s * s * p2[k]) / (s - lambdas[k]))
            .sum()
    }

    /// Pairs and singles against the term-by-term complex sum.
    #[test]
    fn paired_sum_equals_term_by_term_sum() {
        let lambdas = [
            C64::new(-1.5, 30.0),
            C64::new(-4.0, 0.0),
            C64::new(-1.5, -30.0),
            C64::new(-0.2, -7.0),
            C64::new(-0.2, 7.0),
            C64::new(-9.0, 0.0),
        ];
        let p0 = [
            C64::new(0.3, -2.0),
            C64::new(1.5, 0.0),
            C64::new(0.3, 2.0),
            C64::new(-0.7, -0.1),
            C64::new(-0.7, 0.1),
            C64::new(-2.0, 0.0),
        ];
        let p1: Vec<C64> = p0.iter().map(|p| p * C64::new(0.01, 0.0)).collect();
        let p2: Vec<C64> = p0.iter().map(|p| p.conj() * C64::new(1e-4, 0.0)).collect();
        // Conjugate numerators for conjugate eigenvalues.
        let p2 = [p2[0], p2[1], p2[0].conj(), p2[4].conj(), p2[4], p2[5]];
        let terms = ModalTerms::new(&lambdas, &p0, &p1, &p2);
        assert_eq!(terms.counts(), (2, 2));
        let omegas: Vec<f64> = (0..200).map(|i| 0.37 * i as f64).collect();
        let got = terms.values(&omegas, 1e-16, 1e-11);
        for (w, v) in omegas.iter().zip(got) {
            let want = term_by_term(&lambdas, [&p0, &p1, &p2], *w);
            let ModalValue::Value(v) = v else {
                panic!("ω = {w}: {v:?}");
            };
            assert!(
                (v - want).norm() < 1e-12 * want.norm(),
                "ω = {w}: {v} vs {want}"
            );
        }
    }

    #[test]
    fn resonance_and_cancellation_are_flagged() {
        let lambdas = [C64::new(0.0, 10.0), C64::new(0.0, -10.0)];
        let p = [C64::new(0.0, -1.0), C64::new(0.0, 1.0)];
        let z = [C64::new(0.0, 0.0); 2];
        let terms = ModalTerms::new(&lambdas, &p, &z, &z);
        let got = terms.values(&[10.0, 3.0], 1e-16, 1e-11);
        assert_eq!(got[0], ModalValue::Resonance);
        assert!(matches!(got[1], ModalValue::Value(_)));
        // Two pairs that cancel exactly: every digit is rounding.
        let lambdas = [
            C64::new(-1.0, 10.0),
            C64::new(-1.0, -10.0),
            C64::new(-1.0, 10.0 + 1e-9),
            C64::new(-1.0, -10.0 - 1e-9),
        ];
        let p0 = [
            C64::new(1.0, 1.0),
            C64::new(1.0, -1.0),
            C64::new(-1.0, -1.0),
            C64::new(-1.0, 1.0),
        ];
        let z = [C64::new(0.0, 0.0); 4];
        let terms = ModalTerms::new(&lambdas, &p0, &z, &z);
        let got = terms.values(&[2.0], 1e-16, 1e-11);
        assert_eq!(got[0], ModalValue::Cancelled);
    }

    /// The sums of `terms` on every instruction set this processor has
    /// (dispatched, scalar, AVX2) against the term-by-term complex sum of
    /// `lambdas` and `p`, to 1e-12 relative.
    fn check_every_path(
        label: &str,
        terms: &ModalTerms,
        lambdas: &[C64],
        p: [&[C64]; 3],
        omegas: &[f64],
    ) {
        let mut paths = vec![
            ("dispatched", terms.values(omegas, 1e-16, 1e-11)),
            (
                "scalar",
                terms.evaluate_with(pulp::Scalar::new(), omegas, 1e-16, 1e-11),
            ),
        ];
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = pulp::x86::V3::try_new() {
            paths.push(("avx2", terms.evaluate_with(v3, omegas, 1e-16, 1e-11)));
        }
        for (path, got) in paths {
            for (w, v) in omegas.iter().zip(got) {
                let want = term_by_term(lambdas, p, *w);
                let ModalValue::Value(v) = v else {
                    panic!("{label} {path}, ω = {w}: {v:?}");
                };
                assert!(
                    (v - want).norm() < 1e-12 * want.norm(),
                    "{label} {path}, ω = {w}: {v} vs {want}"
                );
            }
        }
    }

    /// Two pairs and four real eigenvalues (as in the 4-DoF seat model),
    /// eight pairs from 5 to 330 rad/s, and eight lightly damped pairs
    /// spread over three decades: every value equals the term-by-term
    /// complex sum on every instruction set.
    #[test]
    fn many_and_widely_spread_terms_equal_term_by_term_sum() {
        let omegas: Vec<f64> = (0..700).map(|i| 0.5 * i as f64).collect();
        for (pairs, singles) in [(2, 4), (8, 0)] {
            let (lambdas, [p0, p1, p2]) = random_terms(pairs, singles);
            let terms = ModalTerms::new(&lambdas, &p0, &p1, &p2);
            let label = format!("{pairs}+{singles}");
            check_every_path(&label, &terms, &lambdas, [&p0, &p1, &p2], &omegas);
        }
        let mut lambdas = Vec::new();
        let (mut p0, mut p1) = (Vec::new(), Vec::new());
        for k in 0..8 {
            let im = 5.0 * 2.6f64.powi(k);
            let l = C64::new(-0.02 * im, im);
            let r = C64::new(1.0 + 0.1 * k as f64, -0.3) * im;
            for (member, res) in [(l, r), (l.conj(), r.conj())] {
                lambdas.push(member);
                p0.push(res);
                p1.push(res * 1e-3);
            }
        }
        let p2 = vec![C64::new(0.0, 0.0); lambdas.len()];
        let terms = ModalTerms::new(&lambdas, &p0, &p1, &p2);
        let wide: Vec<f64> = (0..2000).map(|i| 0.02 * 1.004f64.powi(i)).collect();
        check_every_path("spread", &terms, &lambdas, [&p0, &p1, &p2], &wide);
    }

    /// Terms with conjugate residues: `pairs` pairs and `singles` real
    /// eigenvalues, coefficients from a fixed sequence.
    fn random_terms(pairs: usize, singles: usize) -> (Vec<C64>, [Vec<C64>; 3]) {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let (mut lambdas, mut p) = (Vec::new(), [Vec::new(), Vec::new(), Vec::new()]);
        for k in 0..pairs {
            let im = 5.0 + 40.0 * k as f64 + 10.0 * next();
            let l = C64::new(-(0.05 + 0.3 * next().abs()) * im, im);
            let q: [C64; 3] =
                std::array::from_fn(|d| C64::new(next(), next()) * 10f64.powi(-(2 * d as i32)));
            for member in [l, l.conj()] {
                lambdas.push(member);
                for d in 0..3 {
                    p[d].push(if member.im > 0.0 { q[d] } else { q[d].conj() });
                }
            }
        }
        for k in 0..singles {
            lambdas.push(C64::new(-3.0 - 20.0 * k as f64 - next().abs(), 0.0));
            for pd in &mut p {
                pd.push(C64::new(next(), 0.0));
            }
        }
        (lambdas, p)
    }

    /// Pairs, single terms and their mixtures on every instruction set this
    /// processor has, against the term-by-term complex sum.
    #[test]
    fn mixed_terms_on_every_instruction_set_equal_term_by_term_sum() {
        let omegas: Vec<f64> = (0..150).map(|i| 0.9 * i as f64).collect();
        for (pairs, singles) in [(1, 0), (0, 1), (1, 1), (2, 1), (3, 2), (5, 2), (4, 5)] {
            let (lambdas, [p0, p1, p2]) = random_terms(pairs, singles);
            let terms = ModalTerms::new(&lambdas, &p0, &p1, &p2);
            assert_eq!(terms.counts(), (pairs, singles));
            let label = format!("{pairs}+{singles}");
            check_every_path(&label, &terms, &lambdas, [&p0, &p1, &p2], &omegas);
        }
    }

    /// A denominator beyond the safe range is not trusted (the caller
    /// solves directly), not summed wrongly.
    #[test]
    fn denominators_out_of_safe_range_are_not_trusted() {
        let (lambdas, [p0, p1, p2]) = random_terms(4, 0);
        let terms = ModalTerms::new(&lambdas, &p0, &p1, &p2);
        // |D| ≈ ω⁴ = 1e80 > SAFE at 1e20 rad/s; fine at 1e3 rad/s.
        let got = terms.values(&[1e3, 1e20], 1e-16, 1e-11);
        assert!(matches!(got[0], ModalValue::Value(_)), "{:?}", got[0]);
        assert_eq!(got[1], ModalValue::Cancelled);
    }

    /// Eigenvalues without a conjugate partner (as a complex model would
    /// have) take the single-term loop, on every
    /// instruction set.
    #[test]
    fn unpaired_complex_eigenvalues_take_the_single_term_loop() {
        let omegas: Vec<f64> = (0..100).map(|i| 1.3 * i as f64).collect();
        for n in [1, 3, 7] {
            let (mut lambdas, [mut p0, mut p1, mut p2]) = random_terms(2, 1);
            for k in 0..n {
                let x = k as f64;
                lambdas.push(C64::new(-1.0 - 0.3 * x, 12.0 + 17.0 * x));
                p0.push(C64::new(0.5 - 0.1 * x, 0.2 + 0.05 * x));
                p1.push(C64::new(0.01 * x, -0.02));
                p2.push(C64::new(1e-4, 1e-4 * x));
            }
            let terms = ModalTerms::new(&lambdas, &p0, &p1, &p2);
            assert_eq!(terms.counts(), (2, 1 + n));
            check_every_path(
                &format!("{n} general"),
                &terms,
                &lambdas,
                [&p0, &p1, &p2],
                &omegas,
            );
        }
    }
}
