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

mod continuant;
mod rational;

pub(crate) use continuant::Chain;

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
        let adj = adjacency([sys.stiffness(), sys.mass(), sys.damping()]);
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
            k: band(sys.stiffness()),
            m: band(sys.mass()),
            c: band(sys.damping()),
            perm,
            arch: pulp::Arch::new(),
        }
    }

    /// A workspace for [`BandSystem::solve`].
    pub(crate) fn work(&self) -> BandWork {
        BandWork {
            a: vec![C64::new(0.0, 0.0); self.n * (3 * self.b + 1)],
            x: vec![C64::new(0.0, 0.0); self.n],
        }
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
            let inv = reciprocal(pivot_row[0]);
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
            x[k] = s * reciprocal(row[0]);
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

/// `1/z` without overflow or underflow in `|z|²` (scaled by the larger
/// part first); infinite or NaN for a zero or non-finite `z`.
fn reciprocal(z: C64) -> C64 {
    let s = z.re.abs().max(z.im.abs());
    let (re, im) = (z.re / s, z.im / s);
    C64::new(re, -im) * (1.0 / ((re * re + im * im) * s))
}

#[cfg(test)]
mod tests {
    use super::*;
    use wbv_mdof::{Base, Body, Coefficients, Dof, Element, Model};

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
            m.elements.push(Element::spring_damper(
                &format!("e{i}"),
                format!("b{body}").as_str(),
                to.as_str(),
                Coefficients {
                    k: 2.0e4 + 3.0e3 * i as f64,
                    c: 100.0 + 10.0 * i as f64,
                },
            ));
        }
        m.elements.push(Element::spring_damper(
            "extra",
            "b5",
            "b8",
            Coefficients { k: 1.0e4, c: 50.0 },
        ));
        m.assemble().unwrap()
    }

    /// The generalized force `Kb + iω Cb` of the first base, by DoF.
    fn first_base_force(sys: &System, w: f64) -> impl Fn(usize) -> C64 + '_ {
        move |i| {
            C64::new(
                sys.input_stiffness()[(i, 0)],
                w * sys.input_damping()[(i, 0)],
            )
        }
    }

    /// `(K − ω² M + iω C)⁻¹ (Kb + iω Cb)` of the first base by nalgebra's
    /// dense LU.
    fn dense_solution(sys: &System, w: f64) -> nalgebra::DVector<C64> {
        let n = sys.n_dofs();
        let d = DMatrix::from_fn(n, n, |i, j| {
            C64::new(
                sys.stiffness()[(i, j)] - w * w * sys.mass()[(i, j)],
                w * sys.damping()[(i, j)],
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
        m.elements.push(Element::spring_damper(
            "k",
            "mass",
            "seat",
            Coefficients { k: w * w, c: 0.0 },
        ));
        m.assemble().unwrap()
    }

    #[test]
    fn band_solve_equals_dense_lu() {
        let sys = tree();
        let band = BandSystem::new(&sys);
        assert!(band.b < 8, "{}", band.b);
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
}
