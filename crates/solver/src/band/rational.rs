//! The continuants of a short chain expanded once into a rational function
//! of `s = iω`.
//!
//! The recurrences of the continuant readout hold for polynomials in `s` as
//! they do for numbers. With `aₖ = dk + dc s + dm s²`, `βₖ = bk + bc s + bm s²`,
//! the weights `wₖ = p + q s` and the drive `f = fk + fc s`, the continuants
//! `θₖ = aₖ θₖ₋₁ − βₖ² θₖ₋₂` and `Sₖ = wₖ θₖ₋₁ − βₖ Sₖ₋₁` are polynomials of
//! degree `2k + 2` and at most `2k + 1`, and the readout is `N(s) / D(s)`
//! with `N = f Sₙ₋₁`, `D = θₙ₋₁`. For a chain of at most [`MOST_ROWS`] rows
//! their coefficients are formed once. At `s = iω` each polynomial is two
//! real ones in `u = ω²` (its even and odd powers), so a frequency costs a
//! few Horner steps and one division: at four rows, about a third of the
//! continuants' work.
//!
//! Rounding. Forming the coefficients and evaluating them by Horner's rule
//! err by at most `γ Ñ(ω)` and `γ D̃(ω)`, where `Ñ` and `D̃` are the same
//! recurrences run on the magnitudes of every entry (each `−` a `+`) and
//! evaluated at the real `ω` (Higham, *Accuracy and Stability of Numerical
//! Algorithms*, 2nd ed., 2002, §3.1 and §5.1), and `γ = m ε / (1 − m ε)`
//! for `m` the longest chain of roundings ([`roundings`]). To first order
//! the readout then errs by at most `γ (Ñ/|N| + D̃/|D|)` of its value. A
//! frequency takes the rational function's value only where each ratio is
//! at most [`LIMIT`]` / (2γ)`, `Ñ` and `D̃` are at most `2⁵⁰⁰` and `|N|`,
//! `|D|` at least `2⁻⁵⁰⁰` (no step overflows, and every coefficient is zero
//! or within `[2⁻⁹⁰⁰, 2⁹⁰⁰]`, so an underflow's error is negligible beside
//! the value). Elsewhere the continuants give it. The expansion, unlike the
//! continuants, can lose digits to cancellation; the bound sees it, and
//! long chains, whose roll-off cancels deeply, do not take it.

use pulp::bytemuck::cast_slice;

use super::continuant::{Chain, Row, continuants, omegas, verdicts};
use crate::modal_sum::Trust;
use crate::state::C64;

/// The most rows whose continuants are expanded.
pub(super) const MOST_ROWS: usize = 6;

/// The relative error accepted from the rational function at a frequency.
const LIMIT: f64 = 1e-11;

/// Every coefficient is zero or within `[LEAST_COEFF, 1 / LEAST_COEFF]`.
const LEAST_COEFF: f64 = 1.183_052_186_166_774_7e-271; // 2⁻⁹⁰⁰

/// `Ñ` and `D̃` at most `2⁵⁰⁰`; `|N|²` and `|D|²` at least `2⁻¹⁰⁰⁰`.
const MOST_MAGNITUDE: f64 = 3.273_390_607_896_142e150; // 2⁵⁰⁰
const LEAST_SQUARE: f64 = 9.332_636_185_032_189e-302; // 2⁻¹⁰⁰⁰

/// Coefficients of a polynomial here (degree at most `2 MOST_ROWS`), by
/// ascending powers.
const COEFFS: usize = 2 * MOST_ROWS + 2;
type Poly = [f64; COEFFS];

/// `p · q` for a short `p` (the readout's degrees fit in [`COEFFS`]).
fn times(p: &[f64], q: &Poly) -> Poly {
    let mut r = [0.0; COEFFS];
    for (i, &x) in p.iter().enumerate() {
        for (r, &y) in r[i..].iter_mut().zip(q) {
            *r += x * y;
        }
    }
    r
}

/// `(N, D)` of the readout, or with `magnitudes` the same recurrences on
/// the entries' magnitudes, every subtraction an addition (`(Ñ, D̃)`).
fn readout(rows: &[Row], fk: f64, fc: f64, magnitudes: bool) -> (Poly, Poly) {
    let m = |v: f64| if magnitudes { v.abs() } else { v };
    let minus = if magnitudes { 1.0 } else { -1.0 };
    let plus = |p: Poly, q: Poly| -> Poly { std::array::from_fn(|k| p[k] + minus * q[k]) };
    let unit = std::array::from_fn(|k| f64::from(u8::from(k == 0)));
    let (mut t1, mut t2, mut s) = (unit, [0.0; COEFFS], [0.0; COEFFS]);
    for r in rows {
        let a = [m(r.dk), m(r.dc), m(r.dm)];
        let b = [m(r.bk), m(r.bc), m(r.bm)];
        let b2 = times(&b, &times(&b, &unit));
        let t = plus(times(&a, &t1), times(&b2[..5], &t2));
        s = plus(times(&[m(r.p), m(r.q)], &t1), times(&b, &s));
        t2 = std::mem::replace(&mut t1, t);
    }
    (times(&[m(fk), m(fc)], &s), t1)
}

/// The longest chain of roundings from the entries to the value of a chain
/// of `rows` rows, counted with room to spare. A coefficient of `aₖ θₖ₋₁`
/// is a sum of at most three products (three roundings), of `βₖ² θₖ₋₂` of
/// five after the three of `βₖ²` (eight), and the difference one more, so
/// `θ` gains at most nine roundings every two rows and four every row; `S`
/// gains at most four a row after `θ`. Then the drive (two), a Horner step
/// per coefficient of the even part, `u = ω²` (one per power of `u`), the
/// odd part's `ω` and the division (four).
fn roundings(rows: usize, terms: usize) -> f64 {
    (6 * rows + 2 * terms + 8) as f64
}

/// A vector of values (real and imaginary parts) and the lanes that take
/// them.
type Lane<S> = (
    (<S as pulp::Simd>::f64s, <S as pulp::Simd>::f64s),
    <S as pulp::Simd>::m64s,
);

/// The readout `N(iω) / D(iω)` of a short chain, with its rounding bound.
#[derive(Debug)]
pub(super) struct Rational {
    /// Horner coefficients of `N`, highest power of `u` first: the even
    /// and odd parts, `(−1)ʲ c₂ⱼ` and `(−1)ʲ c₂ⱼ₊₁`.
    num: Vec<[f64; 2]>,
    /// The same of `D`.
    den: Vec<[f64; 2]>,
    /// The same of `Ñ` and `D̃`, without the signs.
    num_abs: Vec<[f64; 2]>,
    den_abs: Vec<[f64; 2]>,
    /// `(LIMIT / 2γ)²`.
    most_ratio2: f64,
}

impl Rational {
    /// The expansion of the chain `rows` driven by `fk + s fc`, or `None`
    /// for more than [`MOST_ROWS`] rows or a coefficient out of range.
    pub(super) fn new(rows: &[Row], fk: f64, fc: f64) -> Option<Rational> {
        if rows.len() > MOST_ROWS {
            return None;
        }
        let (n, d) = readout(rows, fk, fc, false);
        let (n_abs, d_abs) = readout(rows, fk, fc, true);
        let in_range = [&n, &d, &n_abs, &d_abs].iter().all(|p| {
            p.iter()
                .all(|c| *c == 0.0 || (LEAST_COEFF..=1.0 / LEAST_COEFF).contains(&c.abs()))
        });
        if !in_range {
            return None;
        }
        let terms = |p: &Poly| {
            p.iter()
                .rposition(|&c| c != 0.0)
                .map_or(0, |k| k + 1)
                .div_ceil(2)
        };
        let (tn, td) = (terms(&n_abs), terms(&d_abs));
        let gamma = roundings(rows.len(), tn.max(td)) * f64::EPSILON / 2.0;
        let gamma = gamma / (1.0 - gamma);
        let ratio = LIMIT / (2.0 * gamma);
        Some(Rational {
            num: split(&n, tn, true),
            den: split(&d, td, true),
            num_abs: split(&n_abs, tn, false),
            den_abs: split(&d_abs, td, false),
            most_ratio2: ratio * ratio,
        })
    }

    /// The readout of `chain` at `freqs` (Hz) into `out` and `ok`: this
    /// function's value where its bound accepts it, the continuants'
    /// elsewhere (`MASS`, `first_read`: their step and first row read).
    /// Four vectors of frequencies in flight, then what is left one vector
    /// at a time (the last padded with its last frequency).
    #[inline(always)]
    pub(super) fn solve<S: pulp::Simd, const MASS: bool>(
        &self,
        simd: S,
        chain: &Chain,
        first_read: usize,
        freqs: &[f64],
        out: &mut [C64],
        ok: &mut [Trust],
    ) {
        let lanes = S::F64_LANES;
        let mut at = 0;
        while at < freqs.len() {
            let (count, w, (values, all)) = if at + 4 * lanes <= freqs.len() {
                let mut w = [simd.splat_f64s(0.0); 4];
                for (p, w) in w.iter_mut().enumerate() {
                    *w = omegas(simd, &freqs[at + p * lanes..at + (p + 1) * lanes]);
                }
                (4, w, self.values::<S, 4>(simd, w))
            } else {
                let w = omegas(simd, &freqs[at..(at + lanes).min(freqs.len())]);
                let ([value], all) = self.values::<S, 1>(simd, [w]);
                (1, [w; 4], ([value; 4], all))
            };
            let end = (at + count * lanes).min(freqs.len());
            // The values of the group, then its verdicts.
            let (mut re, mut im) = ([w[0]; 4], [w[0]; 4]);
            let mut all_taken = [all; 4];
            for (p, ((yr, yi), taken)) in values.into_iter().enumerate().take(count) {
                (re[p], im[p]) = (yr, yi);
                all_taken[p] = all || simd.first_true_m64s(simd.not_m64s(taken)) >= lanes;
            }
            let (re, im): (&[f64], &[f64]) = (cast_slice(&re), cast_slice(&im));
            for ((o, &re), &im) in out[at..end].iter_mut().zip(re).zip(im) {
                *o = C64::new(re, im);
            }
            ok[at..end].fill(Trust::Value);
            for p in (0..count).filter(|&p| !all_taken[p]) {
                // A lane the bound refused takes the continuants' value and
                // verdict.
                let r = at + p * lanes..(at + (p + 1) * lanes).min(end);
                let n = r.len();
                let (mut v, mut t) = ([C64::new(0.0, 0.0); 16], [Trust::Cancelled; 16]);
                continuants::<S, MASS>(simd, chain, first_read, w[p], &mut v[..n], &mut t[..n]);
                let mut taken = [Trust::Cancelled; 16];
                verdicts(simd, values[p].1, &mut taken[..n]);
                for (l, i) in r.enumerate() {
                    if taken[l] != Trust::Value {
                        (out[i], ok[i]) = (v[l], t[l]);
                    }
                }
            }
            at = end;
        }
    }

    /// The values at `P` vectors of frequencies `w` (rad/s), the lanes
    /// that take them, and whether all do.
    ///
    /// `Ñ` and `D̃` grow with `ω` (their coefficients are not negative, and
    /// so is every rounded step), so their values at the highest `ω` bound
    /// them at every lane, and the least `|N|²`, `|D|²` bound those: where
    /// these pass the test, every lane's own test would. Only where they do
    /// not is each lane tested.
    #[inline(always)]
    pub(super) fn values<S: pulp::Simd, const P: usize>(
        &self,
        simd: S,
        w: [S::f64s; P],
    ) -> ([Lane<S>; P], bool) {
        let splat = |v: f64| simd.splat_f64s(v);
        // Loops, not closures over arrays: those are not always inlined
        // into the instruction set's context.
        let mut u = [splat(0.0); P];
        let mut w_max = w[0];
        for (u, &w) in u.iter_mut().zip(&w) {
            *u = simd.mul_f64s(w, w);
            w_max = simd.max_f64s(w_max, w);
        }
        let num = horner(simd, &self.num, u);
        let den = horner(simd, &self.den, u);
        let all = simd.equal_f64s(u[0], u[0]);
        let mut values = [((splat(0.0), splat(0.0)), all); P];
        let mut squares = [(splat(0.0), splat(0.0)); P];
        let (mut n2_min, mut d2_min) = (splat(f64::INFINITY), splat(f64::INFINITY));
        for p in 0..P {
            let w = w[p];
            let ([ne, no], [de, d_o]) = (num[p], den[p]);
            let (nr, ni) = (ne, simd.mul_f64s(w, no));
            let (dr, di) = (de, simd.mul_f64s(w, d_o));
            let n2 = simd.mul_add_f64s(nr, nr, simd.mul_f64s(ni, ni));
            let d2 = simd.mul_add_f64s(dr, dr, simd.mul_f64s(di, di));
            // N conj(D) / |D|².
            let inv = simd.div_f64s(splat(1.0), d2);
            let yr = simd.mul_f64s(simd.mul_add_f64s(nr, dr, simd.mul_f64s(ni, di)), inv);
            let yi = simd.mul_f64s(simd.negate_mul_add_f64s(nr, di, simd.mul_f64s(ni, dr)), inv);
            values[p].0 = (yr, yi);
            squares[p] = (n2, d2);
            n2_min = simd.min_f64s(n2_min, n2);
            d2_min = simd.min_f64s(d2_min, d2);
        }
        let w_max = simd.reduce_max_f64s(w_max);
        let ceiling = |coeffs: &[[f64; 2]]| {
            let [e, o] = horner(pulp::Scalar::new(), coeffs, [w_max * w_max])[0];
            // Room for another order of the same roundings.
            w_max.mul_add(o, e) * (1.0 + 1e-9)
        };
        let top = (splat(ceiling(&self.num_abs)), splat(ceiling(&self.den_abs)));
        let group = self.taken(simd, top, (n2_min, d2_min));
        if simd.first_true_m64s(simd.not_m64s(group)) >= S::F64_LANES {
            return (values, true);
        }
        for p in 0..P {
            let [[ne, no]] = horner(simd, &self.num_abs, [u[p]]);
            let [[de, d_o]] = horner(simd, &self.den_abs, [u[p]]);
            let abs = (
                simd.mul_add_f64s(w[p], no, ne),
                simd.mul_add_f64s(w[p], d_o, de),
            );
            values[p].1 = self.taken(simd, abs, squares[p]);
        }
        (values, false)
    }

    /// The lanes where the magnitudes `(Ñ, D̃)` pass the test of the
    /// module notes against `|N|²`, `|D|²`.
    #[inline(always)]
    fn taken<S: pulp::Simd>(
        &self,
        simd: S,
        abs: (S::f64s, S::f64s),
        squares: (S::f64s, S::f64s),
    ) -> S::m64s {
        let ((n_abs, d_abs), (n2, d2)) = (abs, squares);
        let splat = |v: f64| simd.splat_f64s(v);
        let le = |a, b| simd.less_than_or_equal_f64s(a, b);
        let r2 = splat(self.most_ratio2);
        let bounded = simd.and_m64s(
            le(simd.mul_f64s(n_abs, n_abs), simd.mul_f64s(r2, n2)),
            le(simd.mul_f64s(d_abs, d_abs), simd.mul_f64s(r2, d2)),
        );
        let most = le(simd.max_f64s(n_abs, d_abs), splat(MOST_MAGNITUDE));
        let least = le(splat(LEAST_SQUARE), simd.min_f64s(n2, d2));
        simd.and_m64s(bounded, simd.and_m64s(most, least))
    }
}

/// The Horner coefficients of `p` in `terms` steps (see [`Rational::num`];
/// without `signs`, as they are).
fn split(p: &[f64], terms: usize, signs: bool) -> Vec<[f64; 2]> {
    let c = |k: usize| p.get(k).copied().unwrap_or(0.0);
    (0..terms)
        .rev()
        .map(|j| {
            let sign = if signs && j % 2 == 1 { -1.0 } else { 1.0 };
            [sign * c(2 * j), sign * c(2 * j + 1)]
        })
        .collect()
}

/// The even and odd parts at each of `P` vectors `u`, highest coefficients
/// first (the chains start from the top coefficients).
#[inline(always)]
fn horner<S: pulp::Simd, const P: usize>(
    simd: S,
    coeffs: &[[f64; 2]],
    u: [S::f64s; P],
) -> [[S::f64s; 2]; P] {
    let Some((top, rest)) = coeffs.split_first() else {
        return [[simd.splat_f64s(0.0); 2]; P];
    };
    let mut acc = [[simd.splat_f64s(top[0]), simd.splat_f64s(top[1])]; P];
    for c in rest {
        let c = [simd.splat_f64s(c[0]), simd.splat_f64s(c[1])];
        for (acc, &u) in acc.iter_mut().zip(&u) {
            for (a, &c) in acc.iter_mut().zip(&c) {
                *a = simd.mul_add_f64s(*a, u, c);
            }
        }
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::band::BandSystem;
    use crate::band::continuant::tests::solve_with;
    use crate::test_models::{chain, dense};
    use std::f64::consts::PI;
    use wbv_mdof::{Model, System};

    /// The 4-DoF seated model of Boileau and Rakheja (1998).
    fn boileau() -> System {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../fixtures/models/boileau_rakheja_1998.json"
        );
        let text = std::fs::read_to_string(path).unwrap();
        Model::from_json(&text).unwrap().assemble().unwrap()
    }

    /// The chain readout of DoF `read` (less DoF `reference`) of `sys`
    /// driven by its first base, expanded.
    fn expanded(sys: &System, read: usize, reference: Option<usize>) -> Chain {
        let n = sys.n_dofs();
        let kb: Vec<f64> = sys.input_stiffness().column(0).iter().copied().collect();
        let cb: Vec<f64> = sys.input_damping().column(0).iter().copied().collect();
        let mut p = vec![0.0; n];
        p[read] = 1.0;
        if let Some(r) = reference {
            p[r] -= 1.0;
        }
        BandSystem::new(sys)
            .chain(&kb, &cb, &p, &vec![0.0; n])
            .expect("a chain driven at an end")
            .expanded()
    }

    /// The rational function's own values and verdicts at `freqs` (Hz),
    /// on the scalar path and without the continuants.
    fn raw(chain: &Chain, freqs: &[f64]) -> Vec<(C64, bool)> {
        let r = chain.rational.as_ref().expect("expanded");
        let simd = pulp::Scalar::new();
        freqs
            .iter()
            .map(|&f| {
                let ([((re, im), taken)], _) = r.values::<_, 1>(simd, [2.0 * PI * f]);
                (C64::new(re, im), taken)
            })
            .collect()
    }

    /// `(x[read] − x[reference]) / U` by a dense LU; for the top body of a
    /// chain relative to the one below (`read = n − 1`, `reference = n − 2`)
    /// by the top body's equation of motion, `x − x_below = m ω² x / (k + iω
    /// c)` (`k`, `c` its link), which does not cancel as the difference of
    /// the LU's two entries does at low frequency.
    fn want(sys: &System, read: usize, reference: Option<usize>, f: f64) -> C64 {
        let w = 2.0 * PI * f;
        let x = dense(sys, w);
        match reference {
            None => x[read],
            Some(r) => {
                assert_eq!((read, r), (sys.n_dofs() - 1, sys.n_dofs() - 2));
                let m = sys.mass()[(read, read)];
                let link = C64::new(-sys.stiffness()[(read, r)], -w * sys.damping()[(read, r)]);
                x[read] * (m * w * w) / link
            }
        }
    }

    /// Where the bound accepts the rational function, it equals the dense
    /// solution to its limit: the Boileau–Rakheja model (every DoF) and
    /// chains of 1 to 6 bodies (both ends and the middle), 0.05–500 Hz.
    /// The 4-DoF head is accepted at every frequency of 0.1–50 Hz, and
    /// three in four frequencies or more are accepted for every readout.
    #[test]
    fn accepted_values_are_within_the_limit() {
        let freqs: Vec<f64> = (0..240).map(|i| 0.05 * 1.04f64.powi(i)).collect();
        let mut cases: Vec<(System, usize)> = (0..4).map(|d| (boileau(), d)).collect();
        for n in 1..=MOST_ROWS {
            for d in [0, n / 2, n - 1] {
                cases.push((chain(n), d));
            }
        }
        for (sys, read) in &cases {
            let values = raw(&expanded(sys, *read, None), &freqs);
            let mut taken = 0;
            for (&f, (v, ok)) in freqs.iter().zip(&values) {
                let w = want(sys, *read, None, f);
                if *ok {
                    taken += 1;
                    assert!(
                        (v - w).norm() <= LIMIT * w.norm(),
                        "n = {}, DoF {read}, {f} Hz: {v} vs {w}",
                        sys.n_dofs()
                    );
                }
            }
            assert!(
                taken * 4 >= freqs.len() * 3,
                "n = {}, DoF {read}: {taken} taken",
                sys.n_dofs()
            );
        }
        let sys = boileau();
        let head = sys.dof_index("head.z").unwrap();
        let grid: Vec<f64> = (0..2000)
            .map(|i| 0.1 + 49.9 * f64::from(i) / 1999.0)
            .collect();
        assert!(
            raw(&expanded(&sys, head, None), &grid)
                .iter()
                .all(|(_, ok)| *ok)
        );
    }

    /// The bound has teeth. A six-body chain whose middle link is 10⁴
    /// times stiffer than the rest cancels deeply in its expansion: there
    /// the expanded value errs by more than 1e-10 of the dense solution at
    /// many frequencies, and every one of them is refused.
    #[test]
    fn the_bound_refuses_where_the_expansion_loses_digits() {
        let mut p = chain(6).into_parts();
        let extra = -p.stiffness[(3, 2)] * (1e4 - 1.0);
        p.stiffness[(3, 2)] -= extra;
        p.stiffness[(2, 3)] -= extra;
        p.stiffness[(3, 3)] += extra;
        p.stiffness[(2, 2)] += extra;
        let sys = System::new(p).unwrap();
        let freqs: Vec<f64> = (0..300).map(|i| 0.05 * 1.035f64.powi(i)).collect();
        let (mut wrong, mut taken) = (0, 0);
        for read in 0..6 {
            let values = raw(&expanded(&sys, read, None), &freqs);
            for (&f, (v, ok)) in freqs.iter().zip(&values) {
                let w = want(&sys, read, None, f);
                let error = (v - w).norm() / w.norm();
                wrong += usize::from(error > 1e-10);
                taken += usize::from(*ok);
                assert!(
                    !ok || error <= LIMIT,
                    "DoF {read}, {f} Hz accepted, error {error:.1e}"
                );
            }
        }
        assert!(
            wrong >= 10 && taken >= 50,
            "{wrong} lost digits, {taken} taken"
        );
    }

    /// Through every instruction set, the expanded readout equals the dense
    /// solution to 1e-11 at every frequency of 0.3–210 Hz, those its bound
    /// refuses (the continuants', below about 1 Hz for the relative motion)
    /// included, and every frequency is trusted.
    #[test]
    fn expanded_readouts_on_every_instruction_set() {
        let freqs: Vec<f64> = (0..100).map(|i| 0.3 * 1.068f64.powi(i)).collect();
        for (sys, read, reference) in [
            (boileau(), 3, None),
            (chain(6), 5, Some(4)),
            (chain(5), 0, None),
        ] {
            let chain = expanded(&sys, read, reference);
            let mut paths = vec![("scalar", solve_with(pulp::Scalar::new(), &chain, &freqs))];
            #[cfg(target_arch = "x86_64")]
            if let Some(v3) = pulp::x86::V3::try_new() {
                paths.push(("avx2", solve_with(v3, &chain, &freqs)));
            }
            #[cfg(target_arch = "x86_64")]
            if let Some(v4) = pulp::x86::V4::try_new() {
                paths.push(("avx512", solve_with(v4, &chain, &freqs)));
            }
            for (path, (out, ok)) in paths {
                for (l, &f) in freqs.iter().enumerate() {
                    let w = want(&sys, read, reference, f);
                    assert!(ok[l], "{path}, {f} Hz");
                    assert!(
                        (out[l] - w).norm() <= 1e-11 * w.norm(),
                        "{path}, {f} Hz: {} vs {w}",
                        out[l]
                    );
                }
            }
        }
    }
}
