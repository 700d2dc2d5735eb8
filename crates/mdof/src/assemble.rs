//! Validation and assembly of a [`Model`] into a [`System`] of matrices.

use std::collections::HashMap;

use nalgebra::{DMatrix, DVector};

use crate::assembly::{Assembly, FullMatrices};
use crate::error::{Error, Result};
use crate::joint::{ConstraintRow, Held, Reduction};
use crate::model::{Dof, Endpoint, Model};

use crate::system::{System, SystemParts};

/// Relative size below which an eigenvalue of `M^{-1/2} K M^{-1/2}` counts as
/// zero (a free motion). Symmetric eigenvalues carry an absolute error near
/// `ε·λ_max ≈ 2e-16·λ_max`; 1e-11 leaves room for models whose stiffest and
/// softest modes differ by ten decades.
pub(crate) const FREE_MODE_TOLERANCE: f64 = 1e-11;

/// A base participation below this is taken as exactly zero when deciding which
/// base directions a model uses (so `cos 90°` ≈ 6e-17 does not add an input).
pub(crate) const BASE_USE_TOLERANCE: f64 = 1e-12;

/// Largest accepted mass (kg) or inertia (kg·m²): far above any vehicle, low enough
/// that products of the model's numbers stay inside f64.
pub const MAX_MASS: f64 = 1e12;
/// Smallest accepted mass (kg) or inertia (kg·m²).
pub const MIN_MASS: f64 = 1e-9;
/// Largest accepted stiffness (N/m) or damping (N·s/m); a steel bar of 1 m² section
/// and 1 m length is about 2e11 N/m.
pub const MAX_COEFFICIENT: f64 = 1e15;
/// Smallest accepted non-zero stiffness (N/m) or damping (N·s/m): a softer
/// element is given as 0. Far below any body or seat, high enough that its
/// products with the model's other numbers stay normal f64 numbers (a
/// stiffness of 4e-314 N/m, a subnormal, gave a transmissibility off by 70 %).
pub const MIN_COEFFICIENT: f64 = 1e-9;
/// Largest accepted lever arm (m).
pub const MAX_LEVER_ARM: f64 = 1e3;

/// Where a named endpoint lands.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Target {
    Body(usize),
    /// Index of the root (independent) base.
    Base(usize),
}

/// How one end of a joint rotates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Rotation {
    /// A body's pitch DoF.
    Dof(usize),
    /// A base: it does not rotate.
    Held,
    /// A body without pitch: a point mass, its rotation not modelled.
    Unmodelled,
}

/// Index tables built once per assembly.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    pub(crate) names: HashMap<String, Target>,
    /// For each body, the DoF indices of x, z, pitch (if present).
    pub(crate) body_dofs: Vec<[Option<usize>; 3]>,
    pub(crate) dof_labels: Vec<String>,
}

/// Characters that print as nothing (zero-width spaces and joiners, the word
/// joiner, soft hyphen, byte-order mark, variation selectors) or reorder text
/// (bidirectional controls). Names holding one are refused.
pub fn invisible(c: char) -> bool {
    matches!(c,
        '\u{00ad}' | '\u{034f}' | '\u{061c}' | '\u{115f}' | '\u{1160}' | '\u{17b4}' | '\u{17b5}'
        | '\u{180b}'..='\u{180f}' | '\u{200b}'..='\u{200f}' | '\u{2028}'..='\u{202e}'
        | '\u{2060}'..='\u{206f}' | '\u{3164}' | '\u{fe00}'..='\u{fe0f}' | '\u{feff}'
        | '\u{ffa0}' | '\u{fff0}'..='\u{fff8}')
}

/// A character as a message shows it: escaped when control or invisible.
pub(crate) fn shown_char(c: char) -> String {
    if c.is_control() || invisible(c) {
        c.escape_unicode().to_string()
    } else {
        c.to_string()
    }
}

pub(crate) fn dof_slot(d: Dof) -> usize {
    match d {
        Dof::X => 0,
        Dof::Z => 1,
        Dof::Pitch => 2,
    }
}

impl Model {
    /// Checks the model: the same checks as [`Model::assemble`], without
    /// building its dense matrices (see [`Model::check`]).
    ///
    /// # Errors
    /// As [`Model::assemble`].
    pub fn validate(&self) -> Result<()> {
        self.check().map(|_| ())
    }

    /// Checks the model as [`Model::assemble`] does and returns its DoF and
    /// base labels, in time and memory linear in its size for chains and
    /// trees: the stiffness is kept sparse and the floating-body test runs on
    /// its envelope factorization (dense eigenvalues for up to
    /// [`DENSE_HELD_TEST_MAX_DOFS`] DoFs, as in `assemble`).
    ///
    /// A model with joints is assembled in full (its reduced mass matrix is
    /// coupled, and the floating test runs on the reduced system); its DoF
    /// labels are then those of the master DoFs.
    ///
    /// # Errors
    /// As [`Model::assemble`].
    pub fn check(&self) -> Result<Labels> {
        if !self.joints.is_empty() {
            let assembly = self.assembly()?;
            let system = assembly.system();
            return Ok(Labels {
                dofs: system.dof_labels().to_vec(),
                bases: system.base_labels().to_vec(),
            });
        }
        let layout = self.check_items()?;
        let roots = self.base_roots()?;
        let parts = self.participations(&layout, &roots)?;
        let n = layout.dof_labels.len();
        let (used, base_labels) = self.used_bases(&roots, &parts, &[]);
        drop(used);
        let mass = self.mass_vector(&layout);
        if n <= DENSE_HELD_TEST_MAX_DOFS {
            let mut k = DMatrix::zeros(n, n);
            for (el, p) in self.elements.iter().zip(&parts) {
                for &(i, gi) in &p.g {
                    for &(j, gj) in &p.g {
                        k[(i, j)] += el.k * gi * gj;
                    }
                }
            }
            self.check_held_dense(&mass, &k, &layout.dof_labels)?;
        } else {
            self.check_held_sparse(&mass, &parts, &layout.dof_labels)?;
        }
        Ok(Labels {
            dofs: layout.dof_labels,
            bases: base_labels,
        })
    }

    /// Validates the model and assembles `M`, `C`, `K`, `Kb`, `Cb`, `Mb`, `Kbb`,
    /// `Cbb`, `Mbb`, with the joints eliminated (see [`Model::assembly`]).
    ///
    /// Each element with unit direction `e` contributes through participation
    /// vectors `g` over the DoFs and `h` over the base motions (its elongation is
    /// `gᵀq + hᵀu`): `K += k g gᵀ`, `Kb −= k g hᵀ`, `Kbb += k h hᵀ`, and the same
    /// with `c` for damping. One rule covers vertical, horizontal, inclined and
    /// lever-arm elements.
    ///
    /// # Errors
    /// Any [`Error`] but [`Error::Json`]: the first problem found, naming the item.
    pub fn assemble(&self) -> Result<System> {
        self.assembly().map(Assembly::into_system)
    }

    /// Validates and assembles the model in full coordinates, then eliminates
    /// its joints by master/slave reduction (see `docs/joints.md`): the
    /// [`Assembly`] holds the reduced [`System`] and the maps back to full
    /// coordinates, points and joint forces. Without joints the reduced
    /// system is the full one.
    ///
    /// # Errors
    /// As [`Model::assemble`].
    pub fn assembly(&self) -> Result<Assembly> {
        let layout = self.check_items()?;
        let roots = self.base_roots()?;
        let parts = self.participations(&layout, &roots)?;
        let n = layout.dof_labels.len();
        let nb_all = 2 * self.bases.len();
        let rows = self.constraint_rows(&layout, &roots, n, nb_all)?;
        let mut by_joint = vec![false; nb_all];
        for r in &rows {
            for (col, v) in r.h.iter().enumerate() {
                by_joint[col] |= v.abs() > BASE_USE_TOLERANCE;
            }
        }
        let (used, base_labels) = self.used_bases(&roots, &parts, &by_joint);
        let nu = base_labels.len();
        let mass_vector = self.mass_vector(&layout);
        let mass = DMatrix::from_diagonal(&DVector::from_vec(mass_vector.clone()));

        let mut k = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(n, n);
        let mut kb = DMatrix::zeros(n, nu);
        let mut cb = DMatrix::zeros(n, nu);
        let mut kbb = DMatrix::zeros(nu, nu);
        let mut cbb = DMatrix::zeros(nu, nu);
        // Only the entries an element touches: a few per element, so
        // assembly is linear in the elements beyond zeroing the matrices.
        for (el, p) in self.elements.iter().zip(&parts) {
            let h: Vec<(usize, f64)> =
                p.h.iter()
                    .filter_map(|&(col, v)| used[col].map(|u| (u, v)))
                    .collect();
            for &(i, gi) in &p.g {
                for &(j, gj) in &p.g {
                    k[(i, j)] += el.k * gi * gj;
                    c[(i, j)] += el.c * gi * gj;
                }
                for &(j, hj) in &h {
                    kb[(i, j)] -= el.k * gi * hj;
                    cb[(i, j)] -= el.c * gi * hj;
                }
            }
            for &(i, hi) in &h {
                for &(j, hj) in &h {
                    kbb[(i, j)] += el.k * hi * hj;
                    cbb[(i, j)] += el.c * hi * hj;
                }
            }
        }
        // The used base columns, in the order of `u`.
        let used_cols: Vec<usize> = (0..nb_all).filter(|&col| used[col].is_some()).collect();
        let full = FullMatrices {
            mass,
            damping: c,
            stiffness: k,
            input_stiffness: kb,
            input_damping: cb,
            base_stiffness: kbb,
            base_damping: cbb,
            dof_labels: layout.dof_labels.clone(),
            base_labels,
        };
        let held = rows.iter().map(|r| (r.joint, r.held)).collect();
        if rows.is_empty() {
            self.check_held_dense(&mass_vector, &full.stiffness, &layout.dof_labels)?;
            let f = &full;
            let system = System::new(SystemParts {
                mass: f.mass.clone(),
                damping: f.damping.clone(),
                stiffness: f.stiffness.clone(),
                input_stiffness: f.input_stiffness.clone(),
                input_damping: f.input_damping.clone(),
                input_mass: DMatrix::zeros(n, nu),
                base_stiffness: f.base_stiffness.clone(),
                base_damping: f.base_damping.clone(),
                base_mass: DMatrix::zeros(nu, nu),
                dof_labels: f.dof_labels.clone(),
                base_labels: f.base_labels.clone(),
            })?;
            let reduction = Reduction::identity(n, nu);
            return Ok(Assembly::new(
                system, full, reduction, held, self, layout, roots, used_cols,
            ));
        }
        let mut kept = Vec::with_capacity(rows.len());
        for mut r in rows {
            r.h = DVector::from_fn(used_cols.len(), |j, _| r.h[used_cols[j]]);
            kept.push(r);
        }
        let names: Vec<&str> = self.joints.iter().map(|j| j.name.as_str()).collect();
        let reduction = Reduction::new(&kept, n, used_cols.len(), &names)?;
        let labels: Vec<String> = reduction
            .masters
            .iter()
            .map(|&i| layout.dof_labels[i].clone())
            .collect();
        let f = &full;
        let system = System::new(SystemParts {
            mass: reduction.congruent(&f.mass),
            damping: reduction.congruent(&f.damping),
            stiffness: reduction.congruent(&f.stiffness),
            input_stiffness: reduction.input(&f.stiffness, &f.input_stiffness),
            input_damping: reduction.input(&f.damping, &f.input_damping),
            // M T q_r'' + M P u'' premultiplied by Tᵀ: the inertia a body tied
            // to a base receives, moved to the right-hand side.
            input_mass: -(reduction.t.transpose() * &f.mass * &reduction.p),
            base_stiffness: reduction.base(&f.stiffness, &f.input_stiffness, &f.base_stiffness),
            base_damping: reduction.base(&f.damping, &f.input_damping, &f.base_damping),
            // PᵀMP: the inertia that moves rigidly with the bases (the bases
            // carry no mass of their own, so no input or base terms).
            base_mass: reduction.base(
                &f.mass,
                &DMatrix::zeros(n, used_cols.len()),
                &DMatrix::zeros(used_cols.len(), used_cols.len()),
            ),
            dof_labels: labels,
            base_labels: f.base_labels.clone(),
        })?;
        self.check_held_coupled(&system)?;
        Ok(Assembly::new(
            system, full, reduction, held, self, layout, roots, used_cols,
        ))
    }

    /// The constraint rows of every joint (over all `n` DoFs and the `nb_all`
    /// (z, x) directions of every base), in joint order.
    pub(crate) fn constraint_rows(
        &self,
        layout: &Layout,
        roots: &[usize],
        n: usize,
        nb_all: usize,
    ) -> Result<Vec<ConstraintRow>> {
        let mut rows = Vec::new();
        for (ji, joint) in self.joints.iter().enumerate() {
            let [a, b] = &joint.between;
            let body_of = |end: &Endpoint| match layout.names[end.target()] {
                Target::Body(bi) => Some(bi),
                Target::Base(_) => None,
            };
            let guide_incline = body_of(a).map_or(0.0, |bi| self.bodies[bi].incline_deg);
            let follower_dofs: Vec<usize> = body_of(b)
                .map(|bi| layout.body_dofs[bi].iter().flatten().copied().collect())
                .unwrap_or_default();
            for d in joint.held_directions(guide_incline) {
                let (mut g, mut h) =
                    self.dense_participation(layout, roots, &[(a, -1.0), (b, 1.0)], d, n, nb_all);
                let scale = g.amax().max(h.amax());
                g.iter_mut()
                    .chain(h.iter_mut())
                    .for_each(|v| *v = if v.abs() <= 1e-14 * scale { 0.0 } else { *v });
                if g.amax() == 0.0 {
                    // No DoF moves along d: nothing to hold.
                    continue;
                }
                if body_of(b).is_some() && follower_dofs.iter().all(|&i| g[i] == 0.0) {
                    return Err(Error::BadJoint {
                        joint: joint.name.clone(),
                        problem: format!(
                            "follower `{}` has no DoF along ({:.3}, {:.3}), so the joint would \
                             hold `{}` instead; give it the DoF",
                            b.target(),
                            d.0,
                            d.1,
                            a.target()
                        ),
                    });
                }
                rows.push(ConstraintRow {
                    joint: ji,
                    held: Held::Translation(d.0, d.1),
                    g,
                    // G q = H u with the base terms moved to the right.
                    h: -h,
                    follower_dofs: follower_dofs.clone(),
                });
            }
            if joint.holds_rotation() {
                // Rotation of each end: a pitch DoF, held (a base), or not modelled.
                let rot = |end: &Endpoint| match layout.names[end.target()] {
                    Target::Body(bi) => match layout.body_dofs[bi][2] {
                        Some(i) => Rotation::Dof(i),
                        None => Rotation::Unmodelled,
                    },
                    Target::Base(_) => Rotation::Held,
                };
                let (ra, rb) = (rot(a), rot(b));
                let modelled = ![ra, rb].contains(&Rotation::Unmodelled);
                let dofs: Vec<(usize, f64)> = [(ra, -1.0), (rb, 1.0)]
                    .into_iter()
                    .filter_map(|(r, s)| match r {
                        Rotation::Dof(i) => Some((i, s)),
                        _ => None,
                    })
                    .collect();
                if modelled && !dofs.is_empty() {
                    let mut g = DVector::zeros(n);
                    for (i, s) in dofs {
                        g[i] += s;
                    }
                    rows.push(ConstraintRow {
                        joint: ji,
                        held: Held::Rotation,
                        g,
                        h: DVector::zeros(nb_all),
                        follower_dofs: follower_dofs.clone(),
                    });
                }
            }
        }
        Ok(rows)
    }

    /// The participation of `ends` (each with its sign) along direction `e`,
    /// as dense vectors over the `n` DoFs and the `nb_all` (z, x) columns of
    /// every base.
    pub(crate) fn dense_participation(
        &self,
        layout: &Layout,
        roots: &[usize],
        ends: &[(&Endpoint, f64)],
        e: (f64, f64),
        n: usize,
        nb_all: usize,
    ) -> (DVector<f64>, DVector<f64>) {
        let mut p = Participation::default();
        for &(end, sign) in ends {
            self.add_participation(layout, roots, end, e, sign, &mut p);
        }
        let mut g = DVector::zeros(n);
        let mut h = DVector::zeros(nb_all);
        for (i, v) in p.g {
            g[i] += v;
        }
        for (i, v) in p.h {
            h[i] += v;
        }
        (g, h)
    }

    /// The participation vectors of every element (see [`Model::assemble`]),
    /// as their nonzero entries; fails on coefficients that overflow them.
    pub(crate) fn participations(
        &self,
        layout: &Layout,
        roots: &[usize],
    ) -> Result<Vec<Participation>> {
        let mut out = Vec::with_capacity(self.elements.len());
        for el in &self.elements {
            let e = el.direction();
            let mut p = Participation::default();
            for (end, sign) in el.between.iter().zip([-1.0, 1.0]) {
                self.add_participation(layout, roots, end, e, sign, &mut p);
            }
            // The largest entry an element adds is k·max(g, h)²; an overflow
            // there makes the assembled matrices non-finite.
            let big =
                p.g.iter()
                    .chain(&p.h)
                    .fold(0.0_f64, |a, &(_, v)| a.max(v.abs()));
            if !(el.k * big * big).is_finite() || !(el.c * big * big).is_finite() {
                return Err(Error::BadElement {
                    element: el.name.clone(),
                    problem: format!(
                        "k = {} N/m, c = {} N·s/m overflow the assembled matrices",
                        el.k, el.c
                    ),
                });
            }
            out.push(p);
        }
        Ok(out)
    }

    /// The base directions some element or joint acts along (`by_joint[col]`
    /// for the joints; empty for none): for each (base, z|x) column its place
    /// among the kept ones, and their labels.
    pub(crate) fn used_bases(
        &self,
        roots: &[usize],
        parts: &[Participation],
        by_joint: &[bool],
    ) -> (Vec<Option<usize>>, Vec<String>) {
        let nb_all = 2 * self.bases.len();
        // The diagonals of Kbb and Cbb, sums of k·h² (zero only for an unused
        // direction); both are positive semi-definite, so their largest
        // entries are on the diagonals.
        let mut kbb = vec![0.0; nb_all];
        let mut cbb = vec![0.0; nb_all];
        for (el, p) in self.elements.iter().zip(parts) {
            let mut h: Vec<(usize, f64)> = Vec::with_capacity(p.h.len());
            for &(col, v) in &p.h {
                match h.iter_mut().find(|(c, _)| *c == col) {
                    Some(e) => e.1 += v,
                    None => h.push((col, v)),
                }
            }
            for (col, v) in h {
                kbb[col] += el.k * v * v;
                cbb[col] += el.c * v * v;
            }
        }
        let scale =
            kbb.iter().fold(0.0_f64, |a, &v| a.max(v)) + cbb.iter().fold(0.0_f64, |a, &v| a.max(v));
        let mut used = vec![None; nb_all];
        let mut labels = Vec::new();
        for (bi, base) in self.bases.iter().enumerate() {
            if roots[bi] != bi {
                continue;
            }
            for (slot, dir) in [(0, "z"), (1, "x")] {
                let col = 2 * bi + slot;
                let joint = by_joint.get(col).copied().unwrap_or(false);
                if joint || kbb[col].max(cbb[col]) > BASE_USE_TOLERANCE * scale {
                    used[col] = Some(labels.len());
                    labels.push(format!("{}.{dir}", base.name));
                }
            }
        }
        (used, labels)
    }

    /// The diagonal of `M`: masses on x and z, inertias on pitch.
    pub(crate) fn mass_vector(&self, layout: &Layout) -> Vec<f64> {
        let mut mass = vec![0.0; layout.dof_labels.len()];
        for (bi, body) in self.bodies.iter().enumerate() {
            let [x, z, p] = layout.body_dofs[bi];
            for i in [x, z].into_iter().flatten() {
                mass[i] = body.mass;
            }
            if let Some(i) = p {
                // check_items guarantees inertia with pitch.
                mass[i] = body.inertia.unwrap_or(f64::NAN);
            }
        }
        mass
    }

    /// Adds the participation of one endpoint (with `sign` −1 for the first end,
    /// +1 for the second) along direction `e` to `g` (DoFs) and `h` (bases).
    pub(crate) fn add_participation(
        &self,
        layout: &Layout,
        roots: &[usize],
        end: &Endpoint,
        e: (f64, f64),
        sign: f64,
        p: &mut Participation,
    ) {
        let (ox, oz) = end.offset();
        match layout.names[end.target()] {
            Target::Body(bi) => {
                let body = &self.bodies[bi];
                let (s, co) = body.incline_deg.to_radians().sin_cos();
                let [x, z, pp] = layout.body_dofs[bi];
                let p_dof = pp;
                // Global displacement per unit DoF: x axis (cos α, −sin α),
                // z axis (sin α, cos α), pitch θ moves the point by (−oz, ox)·θ.
                let [x, z, pitch] = [x, z, p_dof];
                if let Some(i) = x {
                    add(&mut p.g, i, sign * (e.0 * co - e.1 * s));
                }
                if let Some(i) = z {
                    add(&mut p.g, i, sign * (e.0 * s + e.1 * co));
                }
                if let Some(i) = pitch {
                    add(&mut p.g, i, sign * (-e.0 * oz + e.1 * ox));
                }
            }
            Target::Base(bi) => {
                let root = roots[bi];
                add(&mut p.h, 2 * root, sign * e.1);
                add(&mut p.h, 2 * root + 1, sign * e.0);
            }
        }
    }
}

/// DoFs up to which [`Model::check`] runs the floating-body test on dense
/// eigenvalues, as [`Model::assemble`] does; above, on the sparse
/// factorization.
pub const DENSE_HELD_TEST_MAX_DOFS: usize = 300;

/// The DoF and base labels of a checked model ([`Model::check`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Labels {
    /// DoF labels, `body.dof`, in DoF order.
    pub dofs: Vec<String>,
    /// Labels of the base directions some element acts along, `base.z|x`.
    pub bases: Vec<String>,
}

/// The nonzero entries of one element's participation vectors: `g` over the
/// DoFs and `h` over the `(base, z|x)` columns `2·base + slot`.
#[derive(Debug, Default)]
pub(crate) struct Participation {
    pub(crate) g: Vec<(usize, f64)>,
    pub(crate) h: Vec<(usize, f64)>,
}

/// Adds `v` at `i` of a sparse vector.
pub(crate) fn add(vec: &mut Vec<(usize, f64)>, i: usize, v: f64) {
    match vec.iter_mut().find(|(j, _)| *j == i) {
        Some(e) => e.1 += v,
        None => vec.push((i, v)),
    }
}
