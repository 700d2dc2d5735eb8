//! Eigenvalues (only) of a small real matrix: Householder reduction to upper
//! Hessenberg form, then the Francis double-shift QR iteration on the active
//! block (the classic `hqr` scheme: Wilkinson, Reinsch, *Handbook for
//! Automatic Computation* II, 1971; as in EISPACK and *Numerical Recipes*
//! §11.6), with exceptional shifts after 10 and 20 sweeps without
//! deflation and at most [`SWEEPS_PER_EIGENVALUE`] sweeps per eigenvalue.
//!
//! The symmetric route of [`crate::diagonal`] needs the eigenvalues of the
//! state matrix but not its Schur vectors; forming and updating those (as a
//! full Schur decomposition does) was about a third of the planning time of
//! the 4-DoF model. The eigenvectors are found afterwards and the whole
//! diagonalization is checked by residuals, so an eigenvalue this gets wrong
//! sends the planner to the general route or the direct solve, never to a
//! wrong response.

use crate::state::C64;

/// Francis QR sweeps allowed per eigenvalue before giving up (LAPACK's
/// `dlahqr` allows 30).
pub(crate) const SWEEPS_PER_EIGENVALUE: usize = 30;

/// The eigenvalues of the square matrix `a` (`m × m`, column-major as
/// nalgebra stores it), or `None` when an entry is not finite or the
/// iteration does not converge.
pub(crate) fn eigenvalues(a: &nalgebra::DMatrix<f64>) -> Option<Vec<C64>> {
    let m = a.nrows();
    assert_eq!(m, a.ncols(), "square matrix");
    if !a.iter().all(|x| x.is_finite()) {
        return None;
    }
    // Row-major working copy: `h[i * m + j]` is entry (i, j).
    let mut h = Vec::with_capacity(m * m);
    for row in a.row_iter() {
        h.extend(row.iter());
    }
    hessenberg(&mut h, m);
    hqr(&mut h, m)
}

/// Reduces `h` (row-major `m × m`) to upper Hessenberg form in place by
/// Householder similarity transformations (the transformations are not
/// kept; entries below the subdiagonal are set to zero).
fn hessenberg(h: &mut [f64], m: usize) {
    let mut v = vec![0.0; m];
    let mut dots = vec![0.0; m];
    for k in 0..m.saturating_sub(2) {
        // The reflector that zeroes column k below row k + 1.
        let norm = (k + 1..m).map(|i| h[i * m + k].powi(2)).sum::<f64>().sqrt();
        if norm == 0.0 {
            continue;
        }
        let x0 = h[(k + 1) * m + k];
        let alpha = if x0 > 0.0 { -norm } else { norm };
        for i in k + 1..m {
            v[i] = h[i * m + k];
        }
        v[k + 1] -= alpha;
        let v2: f64 = (k + 1..m).map(|i| v[i] * v[i]).sum();
        if v2 == 0.0 {
            continue;
        }
        let beta = 2.0 / v2;
        let vk = &v[k + 1..m];
        // From the left (rows k + 1.., columns k..): H ← H − β v (vᵀ H), the
        // products vᵀ H accumulated row by row (contiguous).
        let dots = &mut dots[k..m];
        dots.fill(0.0);
        for (row, &vi) in h[(k + 1) * m..].chunks_exact(m).zip(vk) {
            for (d, &x) in dots.iter_mut().zip(&row[k..]) {
                *d += vi * x;
            }
        }
        for (row, &vi) in h[(k + 1) * m..].chunks_exact_mut(m).zip(vk) {
            let f = beta * vi;
            for (x, &d) in row[k..].iter_mut().zip(dots.iter()) {
                *x -= f * d;
            }
        }
        // From the right (every row, columns k + 1..): H ← H − β (H v) vᵀ.
        for row in h.chunks_exact_mut(m) {
            let tail = &mut row[k + 1..];
            let dot: f64 = tail.iter().zip(vk).map(|(x, y)| x * y).sum();
            let f = beta * dot;
            for (x, &y) in tail.iter_mut().zip(vk) {
                *x -= f * y;
            }
        }
        h[(k + 1) * m + k] = alpha;
        for i in k + 2..m {
            h[i * m + k] = 0.0;
        }
    }
}

/// `|a|` with the sign of `b`.
fn sign(a: f64, b: f64) -> f64 {
    if b >= 0.0 { a.abs() } else { -a.abs() }
}

/// The eigenvalues of the upper Hessenberg `h` (row-major `m × m`, destroyed)
/// by the Francis double-shift QR iteration; `None` past
/// [`SWEEPS_PER_EIGENVALUE`] sweeps for one eigenvalue. (Negligibility is
/// the exact test `|x| + s == s`: an entry below the rounding of `s`.)
#[allow(clippy::many_single_char_names, clippy::float_cmp)]
fn hqr(h: &mut [f64], m: usize) -> Option<Vec<C64>> {
    let at = |i: usize, j: usize| i * m + j;
    let mut out = vec![C64::new(0.0, 0.0); m];
    let mut anorm = 0.0;
    for i in 0..m {
        for j in i.saturating_sub(1)..m {
            anorm += h[at(i, j)].abs();
        }
    }
    // Accumulated exceptional shifts.
    let mut t = 0.0;
    let mut nn = m;
    while nn > 0 {
        let e = nn - 1; // the last row of the active block
        let mut sweeps = 0;
        loop {
            // The lowest negligible subdiagonal entry splits the block.
            let mut l = e;
            while l >= 1 {
                let mut s = h[at(l - 1, l - 1)].abs() + h[at(l, l)].abs();
                if s == 0.0 {
                    s = anorm;
                }
                if h[at(l, l - 1)].abs() + s == s {
                    h[at(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = h[at(e, e)];
            if l == e {
                // One real eigenvalue.
                out[e] = C64::new(x + t, 0.0);
                nn -= 1;
                break;
            }
            let mut y = h[at(e - 1, e - 1)];
            let mut w = h[at(e, e - 1)] * h[at(e - 1, e)];
            if l == e - 1 {
                // A 2 × 2 block: two real eigenvalues or a conjugate pair.
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    let z = p + sign(z, p);
                    let lo = x + z;
                    let hi = if z != 0.0 { x - w / z } else { lo };
                    out[e - 1] = C64::new(lo, 0.0);
                    out[e] = C64::new(hi, 0.0);
                } else {
                    out[e - 1] = C64::new(x + p, -z);
                    out[e] = C64::new(x + p, z);
                }
                nn -= 2;
                break;
            }
            if sweeps == SWEEPS_PER_EIGENVALUE {
                return None;
            }
            if sweeps == 10 || sweeps == 20 {
                // Exceptional shift.
                t += x;
                for i in 0..=e {
                    h[at(i, i)] -= x;
                }
                let s = h[at(e, e - 1)].abs() + h[at(e - 1, e - 2)].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            sweeps += 1;
            // The double shift, and the start of the sweep: two consecutive
            // small subdiagonal entries.
            let mut k0 = e - 2;
            let (mut p, mut q, mut r);
            loop {
                let z = h[at(k0, k0)];
                let rr = x - z;
                let ss = y - z;
                p = (rr * ss - w) / h[at(k0 + 1, k0)] + h[at(k0, k0 + 1)];
                q = h[at(k0 + 1, k0 + 1)] - z - rr - ss;
                r = h[at(k0 + 2, k0 + 1)];
                // (Scaled by reciprocals: the divisions' latency is on the
                // critical path of these small sweeps.)
                let inv = 1.0 / (p.abs() + q.abs() + r.abs());
                p *= inv;
                q *= inv;
                r *= inv;
                if k0 == l {
                    break;
                }
                let u = h[at(k0, k0 - 1)].abs() * (q.abs() + r.abs());
                let v =
                    p.abs() * (h[at(k0 - 1, k0 - 1)].abs() + z.abs() + h[at(k0 + 1, k0 + 1)].abs());
                if u + v == v {
                    break;
                }
                k0 -= 1;
            }
            for i in k0 + 2..=e {
                h[at(i, i - 2)] = 0.0;
                if i != k0 + 2 {
                    h[at(i, i - 3)] = 0.0;
                }
            }
            // The double QR sweep on rows l..=e and columns k0..=e.
            let mut xk = 0.0;
            for k in k0..e {
                if k != k0 {
                    p = h[at(k, k - 1)];
                    q = h[at(k + 1, k - 1)];
                    r = if k != e - 1 { h[at(k + 2, k - 1)] } else { 0.0 };
                    xk = p.abs() + q.abs() + r.abs();
                    if xk != 0.0 {
                        let inv = 1.0 / xk;
                        p *= inv;
                        q *= inv;
                        r *= inv;
                    }
                }
                let s = sign((p * p + q * q + r * r).sqrt(), p);
                if s == 0.0 {
                    continue;
                }
                if k == k0 {
                    if l != k0 {
                        h[at(k, k - 1)] = -h[at(k, k - 1)];
                    }
                } else {
                    h[at(k, k - 1)] = -s * xk;
                }
                p += s;
                let (inv_s, inv_p) = (1.0 / s, 1.0 / p);
                let (xr, yr, zr) = (p * inv_s, q * inv_s, r * inv_s);
                q *= inv_p;
                r *= inv_p;
                // Rows k, k + 1 (and k + 2) over columns k..=e, as slices.
                let (upper, lower) = h.split_at_mut((k + 1) * m);
                let row_k = &mut upper[k * m + k..k * m + e + 1];
                if k != e - 1 {
                    let (row_1, row_2) = lower.split_at_mut(m);
                    let (row_1, row_2) = (&mut row_1[k..=e], &mut row_2[k..=e]);
                    for ((a0, a1), a2) in row_k.iter_mut().zip(row_1).zip(row_2) {
                        let pj = *a0 + q * *a1 + r * *a2;
                        *a2 -= pj * zr;
                        *a1 -= pj * yr;
                        *a0 -= pj * xr;
                    }
                } else {
                    for (a0, a1) in row_k.iter_mut().zip(&mut lower[k..=e]) {
                        let pj = *a0 + q * *a1;
                        *a1 -= pj * yr;
                        *a0 -= pj * xr;
                    }
                }
                // Columns k, k + 1 (and k + 2) over rows l..=min(e, k + 3).
                let last = e.min(k + 3);
                for row in h[l * m..(last + 1) * m].chunks_exact_mut(m) {
                    if k != e - 1 {
                        let c = &mut row[k..k + 3];
                        let pi = xr * c[0] + yr * c[1] + zr * c[2];
                        c[2] -= pi * r;
                        c[1] -= pi * q;
                        c[0] -= pi;
                    } else {
                        let c = &mut row[k..k + 2];
                        let pi = xr * c[0] + yr * c[1];
                        c[1] -= pi * q;
                        c[0] -= pi;
                    }
                }
            }
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// Every expected eigenvalue has a computed one within `tol`, and the
    /// counts agree.
    fn assert_same(got: &[C64], want: &[C64], tol: f64, what: &str) {
        assert_eq!(got.len(), want.len(), "{what}");
        let mut used = vec![false; got.len()];
        for w in want {
            let (k, d) = got
                .iter()
                .enumerate()
                .filter(|(k, _)| !used[*k])
                .map(|(k, g)| (k, (g - w).norm()))
                .fold(
                    (usize::MAX, f64::INFINITY),
                    |a, b| if b.1 < a.1 { b } else { a },
                );
            assert!(d <= tol, "{what}: {w} missing (nearest at {d:e})");
            used[k] = true;
        }
    }

    /// `S D S⁻¹` for a block-diagonal `D` with known eigenvalues (2 × 2
    /// blocks `[a b; −b a]` for `a ± ib`) and a fixed well-conditioned `S`.
    fn similar_to(eigen: &[C64]) -> DMatrix<f64> {
        let m = eigen.len();
        let mut d = DMatrix::zeros(m, m);
        let mut i = 0;
        while i < m {
            let l = eigen[i];
            if l.im != 0.0 {
                d[(i, i)] = l.re;
                d[(i + 1, i + 1)] = l.re;
                d[(i, i + 1)] = l.im;
                d[(i + 1, i)] = -l.im;
                i += 2;
            } else {
                d[(i, i)] = l.re;
                i += 1;
            }
        }
        let s = DMatrix::from_fn(m, m, |i, j| {
            if i == j {
                2.0
            } else {
                ((3 * i + 7 * j) % 11) as f64 / 11.0 - 0.5
            }
        });
        let s_inv = s.clone().try_inverse().expect("S invertible");
        &s * d * s_inv
    }

    #[test]
    fn known_spectra_are_recovered() {
        let c = C64::new;
        let cases: Vec<Vec<C64>> = vec![
            vec![c(-1.0, 30.0), c(-1.0, -30.0), c(-4.0, 8.0), c(-4.0, -8.0)],
            vec![
                c(-0.5, 6.0),
                c(-0.5, -6.0),
                c(-20.0, 0.0),
                c(-3.0, 0.0),
                c(-7.0, 40.0),
                c(-7.0, -40.0),
                c(-100.0, 0.0),
                c(-0.01, 0.0),
            ],
            vec![c(2.0, 0.0), c(-2.0, 0.0), c(0.5, 0.0)],
            vec![c(-3.0, 0.0)],
            vec![c(-1.0, 2.0), c(-1.0, -2.0)],
        ];
        for want in cases {
            let a = similar_to(&want);
            let got = eigenvalues(&a).expect("converges");
            let scale = a.iter().map(|x| x.abs()).fold(0.0, f64::max);
            assert_same(&got, &want, 1e-12 * scale.max(1.0), &format!("{want:?}"));
        }
    }

    /// The cyclic shift has the roots of unity as eigenvalues; Francis
    /// sweeps with the standard shift make no progress on it without the
    /// exceptional shifts.
    #[test]
    fn cyclic_shift_needs_the_exceptional_shifts() {
        let m = 6;
        let a = DMatrix::from_fn(m, m, |i, j| if (j + 1) % m == i { 1.0 } else { 0.0 });
        let want: Vec<C64> = (0..m)
            .map(|k| C64::from_polar(1.0, 2.0 * std::f64::consts::PI * k as f64 / m as f64))
            .collect();
        let got = eigenvalues(&a).expect("converges");
        assert_same(&got, &want, 1e-12, "cyclic shift");
    }

    #[test]
    fn non_finite_entries_are_refused() {
        let mut a = DMatrix::identity(4, 4);
        a[(1, 2)] = f64::NAN;
        assert!(eigenvalues(&a).is_none());
        a[(1, 2)] = f64::INFINITY;
        assert!(eigenvalues(&a).is_none());
    }
}
