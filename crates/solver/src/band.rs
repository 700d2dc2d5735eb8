//! The direct frequency-domain solve `(K − ω² M + iω C) X = F` for one
//! frequency at a time, in band storage.
//!
//! Lumped-parameter models couple each body to a few neighbours, so after a
//! reverse Cuthill–McKee reordering of the DoFs the dynamic stiffness is a
//! band matrix of small half-bandwidth `b` (1 for a chain). Gaussian
//! elimination with partial pivoting confined to the band (the scheme of
//! LAPACK's `gbtrf`: row interchanges widen the upper band to `2b`) costs
//! `O(n b²)` per frequency instead of `O(n³)`, and chooses exactly the pivots
//! dense partial pivoting would (entries below the band are zero), so it is
//! as stable. The workspace is allocated once per planner call, not per
//! frequency.

use std::collections::VecDeque;

use nalgebra::DMatrix;
use wbv_mdof::System;

use crate::state::C64;

/// The reordered band pattern of `K`, `M` and `C` with their entries.
#[derive(Debug, Clone)]
pub(crate) struct BandSystem {
    n: usize,
    /// Half-bandwidth of the reordered pattern.
    b: usize,
    /// `perm[new] = old` DoF index.
    perm: Vec<usize>,
    /// `(K, M, C)` entries in band storage of the reordered matrix: row `i`,
    /// column `j` (|i − j| ≤ b) at `i·(2b+1) + (j + b − i)`.
    k: Vec<f64>,
    m: Vec<f64>,
    c: Vec<f64>,
    arch: pulp::Arch,
}

/// Frequencies solved together by [`BandSystem::solve_lanes`].
pub(crate) const LANE_BATCH: usize = 8;

/// Per-call workspace of [`BandSystem::solve_lanes`]: the factor (real and
/// imaginary parts, [`LANE_BATCH`] frequencies interleaved), the right-hand
/// side and the inverse pivots.
pub(crate) struct LaneWork {
    ar: Vec<f64>,
    ai: Vec<f64>,
    xr: Vec<f64>,
    xi: Vec<f64>,
    vr: Vec<f64>,
    vi: Vec<f64>,
}

/// Per-call workspace of a [`BandSystem`] solve.
pub(crate) struct BandWork {
    /// Factor storage: row `i`, column `j ∈ [i − b, i + 2b]` at
    /// `i·(3b+1) + (j + b − i)`.
    a: Vec<C64>,
    x: Vec<C64>,
}

/// Nonzero structure of `K`, `M` and `C` as adjacency lists (no self loops).
fn adjacency(mats: [&DMatrix<f64>; 3]) -> Vec<Vec<usize>> {
    let n = mats[0].nrows();
    (0..n)
        .map(|i| {
            (0..n)
                .filter(|&j| j != i && mats.iter().any(|a| a[(i, j)] != 0.0))
                .collect()
        })
        .collect()
}

fn bandwidth(adj: &[Vec<usize>], pos: &[usize]) -> usize {
    adj.iter()
        .enumerate()
        .flat_map(|(i, row)| row.iter().map(move |&j| pos[i].abs_diff(pos[j])))
        .max()
        .unwrap_or(0)
}

/// Reverse Cuthill–McKee order (`order[new] = old`), each connected component
/// started from a vertex of least degree.
fn reverse_cuthill_mckee(adj: &[Vec<usize>]) -> Vec<usize> {
    let n = adj.len();
    let mut seen = vec![false; n];
    let mut order = Vec::with_capacity(n);
    let mut by_degree: Vec<usize> = (0..n).collect();
    by_degree.sort_by_key(|&i| (adj[i].len(), i));
    for &start in &by_degree {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        let mut queue = VecDeque::from([start]);
        while let Some(v) = queue.pop_front() {
            order.push(v);
            let mut next: Vec<usize> = adj[v].iter().copied().filter(|&w| !seen[w]).collect();
            next.sort_by_key(|&w| (adj[w].len(), w));
            for w in next {
                seen[w] = true;
                queue.push_back(w);
            }
        }
    }
    order.reverse();
    order
}

impl BandSystem {
    /// The band form of `sys` under the better of the natural and the reverse
    /// Cuthill–McKee orderings.
    pub(crate) fn new(sys: &System) -> Self {
        let n = sys.n_dofs();
        let adj = adjacency([&sys.stiffness, &sys.mass, &sys.damping]);
        let natural: Vec<usize> = (0..n).collect();
        let rcm = reverse_cuthill_mckee(&adj);
        let mut pos = vec![0; n];
        for (new, &old) in rcm.iter().enumerate() {
            pos[old] = new;
        }
        let (perm, b) = {
            let b_rcm = bandwidth(&adj, &pos);
            let b_nat = bandwidth(&adj, &natural);
            if b_rcm < b_nat {
                (rcm, b_rcm)
            } else {
                (natural, b_nat)
            }
        };
        let w = 2 * b + 1;
        let band = |a: &DMatrix<f64>| {
            let mut out = vec![0.0; n * w];
            for i in 0..n {
                for j in i.saturating_sub(b)..(i + b + 1).min(n) {
                    out[i * w + (j + b - i)] = a[(perm[i], perm[j])];
                }
            }
            out
        };
        BandSystem {
            n,
            b,
            k: band(&sys.stiffness),
            m: band(&sys.mass),
            c: band(&sys.damping),
            perm,
            arch: pulp::Arch::new(),
        }
    }

    /// Half-bandwidth after reordering.
    #[cfg(test)]
    pub(crate) fn half_bandwidth(&self) -> usize {
        self.b
    }

    /// A workspace for [`BandSystem::solve`].
    pub(crate) fn work(&self) -> BandWork {
        BandWork {
            a: vec![C64::new(0.0, 0.0); self.n * (3 * self.b + 1)],
            x: vec![C64::new(0.0, 0.0); self.n],
        }
    }

    /// A workspace for [`BandSystem::solve_lanes`].
    pub(crate) fn lane_work(&self) -> LaneWork {
        let (n, wf) = (self.n, 3 * self.b + 1);
        let v = |len: usize| vec![0.0; len * LANE_BATCH];
        LaneWork {
            ar: v(n * wf),
            ai: v(n * wf),
            xr: v(n),
            xi: v(n),
            vr: v(n),
            vi: v(n),
        }
    }

    /// Solves `(K − ω² M + iω C) X = kb + iω cb` (`kb`, `cb` by original DoF)
    /// for up to [`LANE_BATCH`] frequencies `omegas` at once, each in a lane
    /// of the processor's vector registers: the same elimination with
    /// partial pivoting as [`BandSystem::solve`], the row interchanges chosen
    /// per lane. Frequency `l`'s solution (original order) goes to
    /// `out[l n .. (l + 1) n]`; `ok[l]` is false where a pivot vanished or the
    /// result is not finite (an undamped resonance).
    pub(crate) fn solve_lanes(
        &self,
        omegas: &[f64],
        kb: &[f64],
        cb: &[f64],
        work: &mut LaneWork,
        out: &mut [C64],
        ok: &mut [bool],
    ) {
        assert!(
            omegas.len() <= LANE_BATCH,
            "at most {LANE_BATCH} frequencies"
        );
        self.arch.dispatch(LaneSolve {
            band: self,
            omegas,
            kb,
            cb,
            work,
            out,
            ok,
        });
    }

    /// Solves `(K − ω² M + iω C) X = F` where `rhs(i)` gives `F` at the
    /// original DoF `i`; the solution (original order) is returned in the
    /// workspace. `None` when a pivot vanishes or the result is not finite
    /// (an undamped resonance at `ω`).
    pub(crate) fn solve<'w>(
        &self,
        omega: f64,
        rhs: impl Fn(usize) -> C64,
        work: &'w mut BandWork,
    ) -> Option<&'w [C64]> {
        let (n, b) = (self.n, self.b);
        let (w, wf) = (2 * b + 1, 3 * b + 1);
        let w2 = omega * omega;
        let zero = C64::new(0.0, 0.0);
        let a = &mut work.a;
        let x = &mut work.x;
        for (i, row) in a.chunks_exact_mut(wf).enumerate() {
            let src = i * w;
            let (k, m, c) = (
                &self.k[src..src + w],
                &self.m[src..src + w],
                &self.c[src..src + w],
            );
            let (band, fill) = row.split_at_mut(w);
            for (((v, k), m), c) in band.iter_mut().zip(k).zip(m).zip(c) {
                *v = C64::new(k - w2 * m, omega * c);
            }
            fill.fill(zero);
            x[i] = rhs(self.perm[i]);
        }
        // Row i holds columns i − b ..= i + 2b at offsets 0 ..= 3b; the
        // diagonal is at offset b.
        for k in 0..n {
            let below = b.min(n - 1 - k);
            let span = (2 * b).min(n - 1 - k);
            let mut p = 0;
            let mut best = a[k * wf + b].l1_norm();
            for r in 1..=below {
                let v = a[(k + r) * wf + b - r].l1_norm();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            if best == 0.0 || !best.is_finite() {
                return None;
            }
            if p != 0 {
                let (head, tail) = a.split_at_mut((k + p) * wf);
                let row_k = &mut head[k * wf + b..k * wf + b + span + 1];
                let row_p = &mut tail[b - p..b - p + span + 1];
                row_k.swap_with_slice(row_p);
                x.swap(k, k + p);
            }
            let (head, tail) = a.split_at_mut((k + 1) * wf);
            let pivot_row = &head[k * wf + b..k * wf + b + span + 1];
            let inv = pivot_row[0].inv();
            let xk = x[k];
            for r in 1..=below {
                let row = &mut tail[(r - 1) * wf + b - r..(r - 1) * wf + b - r + span + 1];
                let l = row[0] * inv;
                if l.re == 0.0 && l.im == 0.0 {
                    continue;
                }
                for (v, u) in row[1..].iter_mut().zip(&pivot_row[1..]) {
                    *v -= l * u;
                }
                x[k + r] -= l * xk;
            }
        }
        for k in (0..n).rev() {
            let span = (2 * b).min(n - 1 - k);
            let row = &a[k * wf + b..k * wf + b + span + 1];
            let mut s = x[k];
            for (u, xj) in row[1..].iter().zip(&x[k + 1..k + 1 + span]) {
                s -= u * xj;
            }
            x[k] = s / row[0];
        }
        if x.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()) {
            return None;
        }
        // Back to the original order (a[..n] is free now).
        for (new, &old) in self.perm.iter().enumerate() {
            a[old] = x[new];
        }
        x.copy_from_slice(&a[..n]);
        Some(&x[..])
    }
}

/// [`BandSystem::solve_lanes`] as a [`pulp::WithSimd`] operation, compiled
/// with the instruction set chosen at run time.
struct LaneSolve<'a> {
    band: &'a BandSystem,
    omegas: &'a [f64],
    kb: &'a [f64],
    cb: &'a [f64],
    work: &'a mut LaneWork,
    out: &'a mut [C64],
    ok: &'a mut [bool],
}

impl pulp::WithSimd for LaneSolve<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let LaneSolve {
            band,
            omegas,
            kb,
            cb,
            work,
            out,
            ok,
        } = self;
        let lanes = S::F64_LANES;
        let n = band.n;
        for (c, chunk) in omegas.chunks(lanes).enumerate() {
            // Pad with the last frequency; the padding lanes are discarded.
            let mut w = [0.0; LANE_BATCH];
            w[..chunk.len()].copy_from_slice(chunk);
            w[chunk.len()..].fill(chunk[chunk.len() - 1]);
            let w = simd.partial_load_f64s(&w[..lanes]);
            let good = solve_vector(simd, band, w, kb, cb, work);
            let (xr, _) = S::as_simd_f64s(&work.xr);
            let (xi, _) = S::as_simd_f64s(&work.xi);
            let mut re = [0.0; LANE_BATCH];
            let mut im = [0.0; LANE_BATCH];
            for (new, &old) in band.perm.iter().enumerate() {
                simd.partial_store_f64s(&mut re[..lanes], xr[new]);
                simd.partial_store_f64s(&mut im[..lanes], xi[new]);
                for l in 0..chunk.len() {
                    out[(c * lanes + l) * n + old] = C64::new(re[l], im[l]);
                }
            }
            let one = simd.splat_f64s(1.0);
            let zero = simd.splat_f64s(0.0);
            simd.partial_store_f64s(&mut re[..lanes], simd.select_f64s(good, one, zero));
            for l in 0..chunk.len() {
                ok[c * lanes + l] = re[l] > 0.5;
            }
        }
    }
}

/// `|re| + |im|`, the pivot size of [`BandSystem::solve`].
#[inline(always)]
fn l1<S: pulp::Simd>(simd: S, re: S::f64s, im: S::f64s) -> S::f64s {
    simd.add_f64s(simd.abs_f64s(re), simd.abs_f64s(im))
}

/// `(ar + i ai)(br + i bi)`.
#[inline(always)]
fn cmul<S: pulp::Simd>(
    simd: S,
    (ar, ai): (S::f64s, S::f64s),
    (br, bi): (S::f64s, S::f64s),
) -> (S::f64s, S::f64s) {
    (
        simd.mul_add_f64s(ar, br, simd.neg_f64s(simd.mul_f64s(ai, bi))),
        simd.mul_add_f64s(ar, bi, simd.mul_f64s(ai, br)),
    )
}

/// One vector of frequencies `w` through the band elimination of
/// [`BandSystem::solve`]; the solution (reordered DoFs) is left in
/// `work.xr`, `work.xi`. Returns the lanes whose pivots and results are
/// finite and non-zero.
#[inline(always)]
fn solve_vector<S: pulp::Simd>(
    simd: S,
    band: &BandSystem,
    w: S::f64s,
    kb: &[f64],
    cb: &[f64],
    work: &mut LaneWork,
) -> S::m64s {
    let (n, b) = (band.n, band.b);
    let (wb, wf) = (2 * b + 1, 3 * b + 1);
    let zero = simd.splat_f64s(0.0);
    let big = simd.splat_f64s(f64::MAX);
    let w2 = simd.mul_f64s(w, w);
    let (ar, _) = S::as_mut_simd_f64s(&mut work.ar);
    let (ai, _) = S::as_mut_simd_f64s(&mut work.ai);
    let (xr, _) = S::as_mut_simd_f64s(&mut work.xr);
    let (xi, _) = S::as_mut_simd_f64s(&mut work.xi);
    let (vr, _) = S::as_mut_simd_f64s(&mut work.vr);
    let (vi, _) = S::as_mut_simd_f64s(&mut work.vi);
    for i in 0..n {
        for o in 0..wf {
            let (re, im) = if o < wb {
                let src = i * wb + o;
                (
                    simd.negate_mul_add_f64s(
                        w2,
                        simd.splat_f64s(band.m[src]),
                        simd.splat_f64s(band.k[src]),
                    ),
                    simd.mul_f64s(w, simd.splat_f64s(band.c[src])),
                )
            } else {
                (zero, zero)
            };
            ar[i * wf + o] = re;
            ai[i * wf + o] = im;
        }
        let old = band.perm[i];
        xr[i] = simd.splat_f64s(kb[old]);
        xi[i] = simd.mul_f64s(w, simd.splat_f64s(cb[old]));
    }
    let mut good = simd.less_than_or_equal_f64s(zero, zero);
    for k in 0..n {
        let below = b.min(n - 1 - k);
        let span = (2 * b).min(n - 1 - k);
        let pk = k * wf + b;
        // Partial pivoting per lane: each candidate larger than the best so
        // far is swapped into row k (the other rows' order is immaterial).
        let mut best = l1(simd, ar[pk], ai[pk]);
        for r in 1..=below {
            let q = (k + r) * wf + b - r;
            let v = l1(simd, ar[q], ai[q]);
            let swap = simd.greater_than_f64s(v, best);
            best = simd.select_f64s(swap, v, best);
            for j in 0..=span {
                let (u, l) = (ar[pk + j], ar[q + j]);
                ar[pk + j] = simd.select_f64s(swap, l, u);
                ar[q + j] = simd.select_f64s(swap, u, l);
                let (u, l) = (ai[pk + j], ai[q + j]);
                ai[pk + j] = simd.select_f64s(swap, l, u);
                ai[q + j] = simd.select_f64s(swap, u, l);
            }
            let (u, l) = (xr[k], xr[k + r]);
            xr[k] = simd.select_f64s(swap, l, u);
            xr[k + r] = simd.select_f64s(swap, u, l);
            let (u, l) = (xi[k], xi[k + r]);
            xi[k] = simd.select_f64s(swap, l, u);
            xi[k + r] = simd.select_f64s(swap, u, l);
        }
        // A zero, infinite or NaN pivot fails its lane.
        good = simd.and_m64s(
            good,
            simd.and_m64s(
                simd.greater_than_f64s(best, zero),
                simd.less_than_or_equal_f64s(best, big),
            ),
        );
        let (pr, pi) = (ar[pk], ai[pk]);
        let scale = simd.div_f64s(
            simd.splat_f64s(1.0),
            simd.mul_add_f64s(pr, pr, simd.mul_f64s(pi, pi)),
        );
        vr[k] = simd.mul_f64s(pr, scale);
        vi[k] = simd.neg_f64s(simd.mul_f64s(pi, scale));
        for r in 1..=below {
            let q = (k + r) * wf + b - r;
            let l = cmul(simd, (ar[q], ai[q]), (vr[k], vi[k]));
            for j in 1..=span {
                let (ur, ui) = cmul(simd, l, (ar[pk + j], ai[pk + j]));
                ar[q + j] = simd.sub_f64s(ar[q + j], ur);
                ai[q + j] = simd.sub_f64s(ai[q + j], ui);
            }
            let (ur, ui) = cmul(simd, l, (xr[k], xi[k]));
            xr[k + r] = simd.sub_f64s(xr[k + r], ur);
            xi[k + r] = simd.sub_f64s(xi[k + r], ui);
        }
    }
    for k in (0..n).rev() {
        let span = (2 * b).min(n - 1 - k);
        let pk = k * wf + b;
        let (mut sr, mut si) = (xr[k], xi[k]);
        for j in 1..=span {
            let (ur, ui) = cmul(simd, (ar[pk + j], ai[pk + j]), (xr[k + j], xi[k + j]));
            sr = simd.sub_f64s(sr, ur);
            si = simd.sub_f64s(si, ui);
        }
        let (x_r, x_i) = cmul(simd, (sr, si), (vr[k], vi[k]));
        xr[k] = x_r;
        xi[k] = x_i;
        good = simd.and_m64s(
            good,
            simd.and_m64s(
                simd.less_than_or_equal_f64s(simd.abs_f64s(x_r), big),
                simd.less_than_or_equal_f64s(simd.abs_f64s(x_i), big),
            ),
        );
    }
    good
}

#[cfg(test)]
mod tests {
    use super::*;
    use wbv_mdof::{Base, Body, Dof, Element, Model};

    /// A branched tree numbered so that the natural order has a wide band.
    fn tree() -> System {
        let mut m = Model::new("tree");
        m.bases.push(Base::new("seat"));
        for i in 0..9 {
            m.bodies
                .push(Body::new(&format!("b{i}"), 3.0 + i as f64, &[Dof::Z]));
        }
        let links = [
            (0, None),
            (1, Some(8)),
            (2, Some(0)),
            (3, Some(7)),
            (4, Some(0)),
            (5, Some(3)),
            (6, Some(2)),
            (7, Some(0)),
            (8, Some(6)),
        ];
        for (i, (body, to)) in links.iter().enumerate() {
            let to = to.map_or("seat".to_string(), |t| format!("b{t}"));
            m.elements.push(Element::new(
                &format!("e{i}"),
                format!("b{body}").as_str(),
                to.as_str(),
                2.0e4 + 3.0e3 * i as f64,
                100.0 + 10.0 * i as f64,
            ));
        }
        m.elements
            .push(Element::new("extra", "b5", "b8", 1.0e4, 50.0));
        m.assemble().unwrap()
    }

    /// The generalized force `Kb + iω Cb` of the first base, by DoF.
    fn first_base_force(sys: &System, w: f64) -> impl Fn(usize) -> C64 + '_ {
        move |i| C64::new(sys.input_stiffness[(i, 0)], w * sys.input_damping[(i, 0)])
    }

    /// `(K − ω² M + iω C)⁻¹ (Kb + iω Cb)` of the first base by nalgebra's
    /// dense LU.
    fn dense_solution(sys: &System, w: f64) -> nalgebra::DVector<C64> {
        let n = sys.n_dofs();
        let d = DMatrix::from_fn(n, n, |i, j| {
            C64::new(
                sys.stiffness[(i, j)] - w * w * sys.mass[(i, j)],
                w * sys.damping[(i, j)],
            )
        });
        let rhs = nalgebra::DVector::from_fn(n, |i, _| first_base_force(sys, w)(i));
        d.lu().solve(&rhs).unwrap()
    }

    /// A unit mass on a spring `k = w²`, undamped: resonant at `w` (rad/s),
    /// where `k − ω² m` is exactly zero.
    fn undamped_sdof(w: f64) -> System {
        let mut m = Model::new("sdof");
        m.bases.push(Base::new("seat"));
        m.bodies.push(Body::new("mass", 1.0, &[Dof::Z]));
        m.elements
            .push(Element::new("k", "mass", "seat", w * w, 0.0));
        m.assemble().unwrap()
    }

    #[test]
    fn band_solve_equals_dense_lu() {
        let sys = tree();
        let band = BandSystem::new(&sys);
        assert!(band.half_bandwidth() < 8, "{}", band.half_bandwidth());
        let mut work = band.work();
        let n = sys.n_dofs();
        for f in [0.3, 2.0, 5.5, 17.0, 80.0] {
            let w = 2.0 * std::f64::consts::PI * f;
            let dense = dense_solution(&sys, w);
            let x = band.solve(w, first_base_force(&sys, w), &mut work).unwrap();
            for i in 0..n {
                assert!(
                    (x[i] - dense[i]).norm() <= 1e-12 * dense.norm(),
                    "f = {f}, dof {i}: {} vs {}",
                    x[i],
                    dense[i]
                );
            }
        }
    }

    #[test]
    fn undamped_resonance_is_refused() {
        let w = 2.0 * std::f64::consts::PI;
        let sys = undamped_sdof(w);
        let band = BandSystem::new(&sys);
        let mut work = band.work();
        assert!(band.solve(w, |_| C64::new(1.0, 0.0), &mut work).is_none());
    }

    /// Solves every frequency of `omegas` in batches of [`LANE_BATCH`] with
    /// `solve` (arguments as [`BandSystem::solve_lanes`]).
    fn in_batches(
        band: &BandSystem,
        sys: &System,
        omegas: &[f64],
        mut solve: impl FnMut(&[f64], &[f64], &[f64], &mut LaneWork, &mut [C64], &mut [bool]),
    ) -> (Vec<C64>, Vec<bool>) {
        let n = sys.n_dofs();
        let kb: Vec<f64> = sys.input_stiffness.column(0).iter().copied().collect();
        let cb: Vec<f64> = sys.input_damping.column(0).iter().copied().collect();
        let mut work = band.lane_work();
        let (mut out, mut ok) = (
            vec![C64::new(0.0, 0.0); omegas.len() * n],
            vec![false; omegas.len()],
        );
        for (i, w) in omegas.chunks(LANE_BATCH).enumerate() {
            let r = i * LANE_BATCH..i * LANE_BATCH + w.len();
            let out = &mut out[r.start * n..r.end * n];
            solve(w, &kb, &cb, &mut work, out, &mut ok[r]);
        }
        (out, ok)
    }

    /// [`in_batches`] on the instruction set of `simd`.
    fn lanes_with<S: pulp::Simd>(
        simd: S,
        band: &BandSystem,
        sys: &System,
        omegas: &[f64],
    ) -> (Vec<C64>, Vec<bool>) {
        in_batches(band, sys, omegas, |omegas, kb, cb, work, out, ok| {
            let op = LaneSolve {
                band,
                omegas,
                kb,
                cb,
                work,
                out,
                ok,
            };
            pulp::WithSimd::with_simd(op, simd);
        })
    }

    /// The lane solve on every instruction set this processor has equals the
    /// one-frequency solve, lane by lane, including pivots that differ
    /// between the lanes of one batch.
    #[test]
    fn lane_solve_equals_single_solve_on_every_instruction_set() {
        let mut chain = Model::new("chain");
        chain.bases.push(Base::new("seat"));
        for i in 0..12 {
            chain
                .bodies
                .push(Body::new(&format!("c{i}"), 2.0 + (i % 3) as f64, &[Dof::Z]));
            let to = if i == 0 {
                "seat".to_string()
            } else {
                format!("c{}", i - 1)
            };
            chain.elements.push(Element::new(
                &format!("k{i}"),
                format!("c{i}").as_str(),
                to.as_str(),
                1.0e4 * (1.0 + 0.3 * i as f64),
                20.0,
            ));
        }
        for sys in [tree(), chain.assemble().unwrap()] {
            let n = sys.n_dofs();
            let band = BandSystem::new(&sys);
            let omegas: Vec<f64> = (0..37)
                .map(|i| 2.0 * std::f64::consts::PI * 0.7 * 1.17f64.powi(i))
                .collect();
            let mut single = band.work();
            let dispatched = in_batches(&band, &sys, &omegas, |w, kb, cb, work, out, ok| {
                band.solve_lanes(w, kb, cb, work, out, ok)
            });
            let mut paths = vec![("dispatched", dispatched)];
            paths.push((
                "scalar",
                lanes_with(pulp::Scalar::new(), &band, &sys, &omegas),
            ));
            #[cfg(target_arch = "x86_64")]
            if let Some(v3) = pulp::x86::V3::try_new() {
                paths.push(("avx2", lanes_with(v3, &band, &sys, &omegas)));
            }
            for (path, (out, ok)) in paths {
                for (l, &w) in omegas.iter().enumerate() {
                    let want = band
                        .solve(w, first_base_force(&sys, w), &mut single)
                        .unwrap()
                        .to_vec();
                    assert!(ok[l], "{path}: ω = {w}");
                    let scale = want.iter().map(|v| v.norm()).fold(0.0, f64::max);
                    for i in 0..n {
                        let got = out[l * n + i];
                        assert!(
                            (got - want[i]).norm() <= 1e-12 * scale,
                            "{path}: ω = {w}, dof {i}: {got} vs {}",
                            want[i]
                        );
                    }
                }
            }
        }
    }

    /// An undamped resonance fails its own lane only.
    #[test]
    fn lane_solve_refuses_a_resonance_in_its_lane_only() {
        let w = 2.0 * std::f64::consts::PI;
        let sys = undamped_sdof(w);
        let band = BandSystem::new(&sys);
        let mut work = band.lane_work();
        let omegas = [0.5 * w, w, 2.0 * w];
        let (mut out, mut ok) = ([C64::new(0.0, 0.0); 3], [true; 3]);
        band.solve_lanes(&omegas, &[w * w], &[0.0], &mut work, &mut out, &mut ok);
        assert_eq!(ok, [true, false, true]);
        // Undamped SDOF: X/U = 1 / (1 − r²).
        assert!((out[0].re - 1.0 / 0.75).abs() < 1e-12, "{}", out[0]);
        assert!((out[2].re + 1.0 / 3.0).abs() < 1e-12, "{}", out[2]);
    }

    /// A zero diagonal at ω = 2 rad/s (k0 + k1 − ω² m0 = 0, no damping on
    /// the first body): only the lanes at that frequency must interchange
    /// rows, and they still give the dense solution.
    #[test]
    fn lanes_interchange_rows_where_their_pivot_vanishes() {
        let mut m = Model::new("zero pivot");
        m.bases.push(Base::new("seat"));
        m.bodies.push(Body::new("first", 1.0, &[Dof::Z]));
        m.bodies.push(Body::new("second", 1.0, &[Dof::Z]));
        m.elements
            .push(Element::new("k0", "first", "seat", 3.0, 0.0));
        m.elements
            .push(Element::new("k1", "first", "second", 1.0, 0.0));
        m.elements
            .push(Element::new("c2", "second", "seat", 0.0, 0.5));
        let sys = m.assemble().unwrap();
        let band = BandSystem::new(&sys);
        let omegas = [1.0, 2.0, 3.0, 2.0, 0.5];
        let (mut out, mut ok) = ([C64::new(0.0, 0.0); 10], [false; 5]);
        let mut work = band.lane_work();
        band.solve_lanes(
            &omegas,
            &[3.0, 0.0],
            &[0.0, 0.5],
            &mut work,
            &mut out,
            &mut ok,
        );
        assert_eq!(ok, [true; 5]);
        for (l, &w) in omegas.iter().enumerate() {
            let dense = dense_solution(&sys, w);
            for i in 0..2 {
                assert!(
                    (out[2 * l + i] - dense[i]).norm() <= 1e-14 * dense.norm(),
                    "ω = {w}, dof {i}: {} vs {}",
                    out[2 * l + i],
                    dense[i]
                );
            }
        }
    }
}
