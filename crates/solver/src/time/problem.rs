//! The base motion as a discretizable problem `x' = A x + B d(t)`: absolute
//! coordinates for displacement drives, coordinates relative to the base for
//! an acceleration drive, and the outputs.

use super::*;

/// The coordinates relative to a base driven by its acceleration: the base,
/// the influence column `r = K⁻¹ Kb[:, b]` and the base-force coefficients
/// on its displacement and velocity, `Kbb − Kbᵀ r` and `Cbb − Cbᵀ r`.
pub(super) struct Relative {
    pub(super) base: usize,
    pub(super) r: DVector<f64>,
    pub(super) s_u: DVector<f64>,
    pub(super) s_v: DVector<f64>,
}

/// A discretizable problem: `x' = A x + B d(t)`, outputs `y = C x + D w`.
#[derive(Debug)]
pub(super) struct Problem {
    pub(super) dt: f64,
    /// State matrix (2n × 2n).
    pub(super) a: DMatrix<f64>,
    /// Drive matrix (2n × p).
    pub(super) b: DMatrix<f64>,
    /// The output inputs `w` (`pw` columns of `D`).
    pub(super) inputs: Inputs,
    /// The base label of an acceleration drive (for messages).
    pub(super) base: String,
    pub(super) x0: DVector<f64>,
    /// Output rows: displacements, velocities, accelerations, base forces.
    pub(super) out_c: DMatrix<f64>,
    pub(super) out_d: DMatrix<f64>,
    /// `M` (n × n), symmetric positive definite.
    pub(super) mass: DMatrix<f64>,
    pub(super) mass_is_diagonal: bool,
    pub(super) damping: DMatrix<f64>,
    pub(super) stiffness: DMatrix<f64>,
    /// `E = M⁻¹ Mb` (n × nb): the DoF motion per unit base motion of bodies
    /// tied to a base (zero without such ties).
    pub(super) tied: DMatrix<f64>,
}

impl Problem {
    /// The problem of `motion` and its drive series, checked.
    pub(super) fn new<'m>(
        sys: &System,
        motion: &'m BaseMotion<'_>,
        dt: f64,
        out_idx: &[usize],
    ) -> Result<(Problem, Window<'m>)> {
        match motion {
            BaseMotion::Acceleration { base, samples } => {
                let problem = Problem::accelerated(sys, base, dt, out_idx)?;
                check_finite(base, samples)?;
                if samples.is_empty() {
                    return Err(Error::SeriesLength {
                        series: base.to_string(),
                        len: 0,
                        expected: 1,
                    });
                }
                let win = Window {
                    series: vec![Some(*samples)],
                    offset: 0,
                    end: samples.len(),
                };
                Ok((problem, win))
            }
            BaseMotion::Displacement(series) => Problem::displaced(sys, series, dt, out_idx),
        }
    }

    /// The base label of an acceleration drive.
    pub(super) fn base_label(&self) -> &str {
        &self.base
    }

    /// One base driven by its acceleration, in coordinates relative to it.
    pub(super) fn accelerated(
        sys: &System,
        base: &str,
        dt: f64,
        out_idx: &[usize],
    ) -> Result<Problem> {
        let n = sys.n_dofs();
        let nb = sys.n_bases();
        let m = 2 * n;
        let bi = input_index(sys, base)?;
        let influence = static_influence(sys)?;
        let residual = damping_residual(sys, &influence, bi);
        if residual > RIGID_TOLERANCE {
            return Err(Error::NotRigidBase {
                input: base.to_string(),
                residual,
            });
        }
        let r = influence.column(bi).into_owned();
        let tied = mass_solve(sys, sys.input_mass());
        // Drive: (M⁻¹ Mb[:, b] − r) a in the accelerations.
        let mut b = DMatrix::zeros(m, 1);
        for i in 0..n {
            b[(n + i, 0)] = tied[(i, bi)] - r[i];
        }
        // Base-force coefficients on u_b and v_b: Kbb − Kbᵀ r, Cbb − Cbᵀ r.
        let s_u = DVector::from_fn(nb, |c, _| {
            sys.base_stiffness()[(c, bi)] - sys.input_stiffness().column(c).dot(&r)
        });
        let s_v = DVector::from_fn(nb, |c, _| {
            sys.base_damping()[(c, bi)] - sys.input_damping().column(c).dot(&r)
        });
        // Output inputs [a, v_b, u_b], computed block by block by the recorder.
        Ok(Problem::with_outputs(
            sys,
            dt,
            b,
            Inputs::Acceleration,
            base.to_string(),
            DVector::zeros(m),
            out_idx,
            tied,
            Some(Relative {
                base: bi,
                r,
                s_u,
                s_v,
            }),
        ))
    }

    /// Displacement and velocity series of some bases, absolute coordinates.
    pub(super) fn displaced<'m>(
        sys: &System,
        series: &'m [BaseSeries],
        dt: f64,
        out_idx: &[usize],
    ) -> Result<(Problem, Window<'m>)> {
        let n = sys.n_dofs();
        let nb = sys.n_bases();
        let m = 2 * n;
        let tied = mass_solve(sys, sys.input_mass());
        let is_tied = tied.iter().any(|v| *v != 0.0);
        let mut which = vec![None; nb];
        let mut len_opt: Option<usize> = None;
        for (si, s) in series.iter().enumerate() {
            let bi = input_index(sys, &s.base)?;
            if which[bi].is_some() {
                return Err(Error::DuplicateInput {
                    input: s.base.clone(),
                });
            }
            which[bi] = Some(si);
            check_finite(&format!("{} displacement", s.base), &s.displacement)?;
            check_finite(&format!("{} velocity", s.base), &s.velocity)?;
            let expected = len_opt.unwrap_or(s.displacement.len());
            for (name, l) in [
                ("displacement", s.displacement.len()),
                ("velocity", s.velocity.len()),
            ] {
                if l != expected || l == 0 {
                    return Err(Error::SeriesLength {
                        series: format!("{} {name}", s.base),
                        len: l,
                        expected: expected.max(1),
                    });
                }
            }
            len_opt = Some(expected);
        }
        let len = len_opt.ok_or(Error::SeriesLength {
            series: "base motion".to_string(),
            len: 0,
            expected: 1,
        })?;
        // M⁻¹ [Kb − K E, Cb − C E] (E = 0 without tied bodies).
        let mut forcing = DMatrix::zeros(n, 2 * nb);
        if is_tied {
            forcing
                .columns_mut(0, nb)
                .copy_from(&(sys.input_stiffness() - sys.stiffness() * &tied));
            forcing
                .columns_mut(nb, nb)
                .copy_from(&(sys.input_damping() - sys.damping() * &tied));
        } else {
            forcing.columns_mut(0, nb).copy_from(sys.input_stiffness());
            forcing.columns_mut(nb, nb).copy_from(sys.input_damping());
        }
        let mut b = DMatrix::zeros(m, 2 * nb);
        b.rows_mut(n, n).copy_from(&mass_solve(sys, &forcing));
        // Drive d = [u; u'], a held base's columns zero.
        let mut dv: Vec<Option<&[f64]>> = vec![None; 2 * nb];
        for (c, si) in which.iter().enumerate() {
            if let Some(si) = si {
                let s = &series[*si];
                dv[c] = Some(s.displacement.as_slice());
                dv[nb + c] = Some(s.velocity.as_slice());
            }
        }
        let influence = static_influence(sys)?;
        let u0 = DVector::from_fn(nb, |c, _| dv[c].map_or(0.0, |s| s[0]));
        let v0 = DVector::from_fn(nb, |c, _| dv[nb + c].map_or(0.0, |s| s[0]));
        let q0 = influence * &u0;
        let mut x0 = DVector::zeros(m);
        if is_tied {
            // At rest (q' = 0) in static equilibrium: q̃ = q − E u.
            x0.rows_mut(0, n).copy_from(&(q0 - &tied * &u0));
            x0.rows_mut(n, n).copy_from(&(-(&tied * &v0)));
        } else {
            x0.rows_mut(0, n).copy_from(&q0);
        }
        let problem = Problem::with_outputs(
            sys,
            dt,
            b,
            Inputs::Drive,
            String::new(),
            x0,
            out_idx,
            tied,
            None,
        );
        let win = Window {
            series: dv,
            offset: 0,
            end: len,
        };
        Ok((problem, win))
    }

    /// The output matrices: displacement, velocity, acceleration of each
    /// output, then the base forces; `tied` is `E = M⁻¹ Mb`, `rel` the base,
    /// the influence column and the base-force coefficients of an
    /// acceleration drive.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn with_outputs(
        sys: &System,
        dt: f64,
        b: DMatrix<f64>,
        inputs: Inputs,
        base: String,
        x0: DVector<f64>,
        out_idx: &[usize],
        tied: DMatrix<f64>,
        rel: Option<Relative>,
    ) -> Problem {
        let n = sys.n_dofs();
        let nb = sys.n_bases();
        let m = 2 * n;
        let a = state_matrix(sys);
        let no = out_idx.len();
        let pw = if rel.is_some() { 3 } else { 2 * nb };
        let rows = 3 * no + nb;
        let mut out_c = DMatrix::zeros(rows, m);
        let mut out_d = DMatrix::zeros(rows, pw);
        for (o, &j) in out_idx.iter().enumerate() {
            out_c[(o, j)] = 1.0;
            out_c[(no + o, n + j)] = 1.0;
            for c in 0..m {
                out_c[(2 * no + o, c)] = a[(n + j, c)];
            }
            match &rel {
                Some(Relative { base, r, .. }) => {
                    out_d[(no + o, 1)] = r[j];
                    out_d[(o, 2)] = r[j];
                    // Absolute acceleration: the relative one and r a, i.e.
                    // the state rows and M⁻¹ Mb a.
                    out_d[(2 * no + o, 0)] = tied[(j, *base)];
                }
                None => {
                    for c in 0..pw {
                        out_d[(2 * no + o, c)] = b[(n + j, c)];
                    }
                    // q = q̃ + E u, q' = q̃' + E u' (E u'' added after the run).
                    for c in 0..nb {
                        out_d[(o, c)] += tied[(j, c)];
                        out_d[(no + o, nb + c)] += tied[(j, c)];
                    }
                }
            }
        }
        // The inertia of bodies tied to the bases: −Mbᵀ q'' over the DoFs'
        // accelerations (the state rows and, relative to a base driven by its
        // acceleration, E a; for a displacement drive the drive rows, E u''
        // added after the run with Mbb u'').
        let mb = sys.input_mass();
        let tied_force = mb.iter().any(|v| *v != 0.0);
        for c in 0..nb {
            let row = 3 * no + c;
            for i in 0..n {
                out_c[(row, i)] = -sys.input_stiffness()[(i, c)];
                out_c[(row, n + i)] = -sys.input_damping()[(i, c)];
            }
            if tied_force {
                for j in 0..n {
                    let w = mb[(j, c)];
                    if w == 0.0 {
                        continue;
                    }
                    for col in 0..m {
                        out_c[(row, col)] -= w * a[(n + j, col)];
                    }
                    match &rel {
                        Some(Relative { base, .. }) => out_d[(row, 0)] -= w * tied[(j, *base)],
                        None => {
                            for col in 0..pw {
                                out_d[(row, col)] -= w * b[(n + j, col)];
                            }
                        }
                    }
                }
            }
            match &rel {
                Some(Relative { base, s_u, s_v, .. }) => {
                    out_d[(row, 0)] += sys.base_mass()[(c, *base)];
                    out_d[(row, 1)] = s_v[c];
                    out_d[(row, 2)] = s_u[c];
                }
                None => {
                    // With q = q̃ + E u: Kbb − Kbᵀ E and Cbb − Cbᵀ E on u and u'.
                    for e in 0..nb {
                        let (kt, ct) = (
                            sys.input_stiffness().column(c).dot(&tied.column(e)),
                            sys.input_damping().column(c).dot(&tied.column(e)),
                        );
                        out_d[(row, e)] += sys.base_stiffness()[(c, e)] - kt;
                        out_d[(row, nb + e)] += sys.base_damping()[(c, e)] - ct;
                    }
                }
            }
        }
        Problem {
            dt,
            a,
            b,
            inputs,
            base,
            x0,
            out_c,
            out_d,
            mass: sys.mass().clone(),
            mass_is_diagonal: sys.mass_is_diagonal(),
            damping: sys.damping().clone(),
            stiffness: sys.stiffness().clone(),
            tied,
        }
    }

    /// The number of drive columns `p`.
    pub(super) fn p(&self) -> usize {
        self.b.ncols()
    }

    /// The drive at sample `k` into `d` (`p` entries).
    pub(super) fn drive_into(win: &Window<'_>, k: usize, d: &mut [f64]) {
        for (l, v) in d.iter_mut().enumerate() {
            *v = win.at(l, k);
        }
    }

    /// The drive at sample `k`.
    pub(super) fn drive_at(&self, win: &Window<'_>, k: usize) -> DVector<f64> {
        let mut d = DVector::zeros(self.p());
        Problem::drive_into(win, k, d.as_mut_slice());
        d
    }

    /// `Φ`, `Γ0`, `Γ1` of `x_{k+1} = Φ x_k + Γ0 d_k + Γ1 d_{k+1}` for a
    /// piecewise-linear drive, from one exponential of the augmented matrix
    /// `[[A h, B h, 0], [0, 0, I], [0, 0, 0]]` = `[[Φ, G1, G2], [0, I, I], [0, 0, I]]`
    /// after exponentiation (time scaled by the step), so `Γ0 = G1 − G2`,
    /// `Γ1 = G2`.
    pub(super) fn discretize(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let m = self.a.nrows();
        let p = self.p();
        let h = self.dt;
        let mut f = DMatrix::zeros(m + 2 * p, m + 2 * p);
        f.view_mut((0, 0), (m, m)).copy_from(&(&self.a * h));
        f.view_mut((0, m), (m, p)).copy_from(&(&self.b * h));
        for i in 0..p {
            f[(m + i, m + p + i)] = 1.0;
        }
        let e = f.exp();
        let phi = e.view((0, 0), (m, m)).into_owned();
        let g1 = e.view((0, m), (m, p)).into_owned();
        let g2 = e.view((0, m + p), (m, p)).into_owned();
        (phi, &g1 - &g2, g2)
    }
}
