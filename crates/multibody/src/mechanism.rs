//! The assembled model: coordinates, constraint rows and the terms of the
//! equations of motion `M q̈ + Φ_qᵀ λ = Q(q, q̇, t)`, `Φ(q, t) = 0`.
//!
//! Absolute planar coordinates and the revolute/weld constraint rows follow
//! Nikravesh, *Computer-Aided Analysis of Mechanical Systems* (1988), ch. 6–7.

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::{DMatrix, DVector};
use wbv_vehicle::BadValue;

use crate::error::{Error, Result, finite, non_negative, positive};
use crate::excitation::{BaseState, Excitation};
use crate::model::{Attach, Coord, JointKind, Model, SpringEnd, Wheel};

/// Largest gap between the two points of a joint in the assembled pose (m).
pub const CLOSURE_TOLERANCE: f64 = 1e-9;

#[derive(Debug, Clone)]
pub(crate) struct BodyA {
    pub mass: f64,
    pub inertia: f64,
    /// Index of x, z, φ among the free coordinates.
    pub idx: [Option<usize>; 3],
    /// Assembled pose (m, m, rad).
    pub pose: [f64; 3],
}

#[derive(Debug, Clone)]
pub(crate) enum End {
    Body(usize, [f64; 2]),
    Base([f64; 2]),
}

#[derive(Debug, Clone)]
pub(crate) struct JointA {
    pub name: String,
    pub weld: bool,
    pub body: usize,
    pub s: [f64; 2],
    pub to: End,
    pub row: usize,
    pub phi0: f64,
}

impl JointA {
    pub fn rows(&self) -> usize {
        if self.weld { 3 } else { 2 }
    }
}

#[derive(Debug, Clone)]
pub(crate) struct TorsionalA {
    pub joint: String,
    pub a: usize,
    pub b: Option<usize>,
    pub k: f64,
    pub c: f64,
    pub theta0: f64,
}

#[derive(Debug, Clone)]
pub(crate) enum SEnd {
    Body(usize, f64),
    Road(Wheel),
}

#[derive(Debug, Clone)]
pub(crate) struct SpringA {
    pub name: String,
    pub a: SEnd,
    pub b: SEnd,
    pub k: f64,
    pub c: f64,
    pub delta0: f64,
}

/// The joint force of one joint on its child body at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointForce {
    /// Forward component (N).
    pub fx: f64,
    /// Upward component (N).
    pub fz: f64,
}

impl JointForce {
    /// Magnitude (N).
    pub fn magnitude(&self) -> f64 {
        self.fx.hypot(self.fz)
    }
}

/// A validated, assembled multibody model (see [`Model::assemble`]).
///
/// It holds the preloads of its spring–dampers (zero until
/// [`Mechanism::hold_posture`] or [`Mechanism::sag`] sets them).
#[derive(Debug, Clone)]
pub struct Mechanism {
    pub(crate) name: String,
    pub(crate) gravity: f64,
    pub(crate) bodies: Vec<BodyA>,
    pub(crate) joints: Vec<JointA>,
    pub(crate) torsional: Vec<TorsionalA>,
    pub(crate) springs: Vec<SpringA>,
    /// Preloads: torsional (N·m) then springs (N).
    pub(crate) preload: Vec<f64>,
    pub(crate) labels: Vec<String>,
    pub(crate) n_rows: usize,
    pub(crate) mass: DVector<f64>,
    pub(crate) k_elements: DMatrix<f64>,
    pub(crate) c_elements: DMatrix<f64>,
    /// Newton tolerance per equation (N or N·m).
    pub(crate) force_tolerance: DVector<f64>,
}

fn rot(phi: f64, s: [f64; 2]) -> [f64; 2] {
    let (sn, cs) = phi.sin_cos();
    [cs * s[0] - sn * s[1], sn * s[0] + cs * s[1]]
}

/// `B(φ) s = ∂(A(φ) s)/∂φ`.
fn drot(phi: f64, s: [f64; 2]) -> [f64; 2] {
    let (sn, cs) = phi.sin_cos();
    [-sn * s[0] - cs * s[1], cs * s[0] - sn * s[1]]
}

/// Base point `p` (from the base reference, the vehicle's centre of
/// gravity) under base state `b` = bounce u and pitch θ of a rigid body:
/// position `(0, u) + A(θ) p`, its velocity and acceleration.
fn base_point(p: [f64; 2], b: &BaseState) -> [[f64; 2]; 3] {
    let r = rot(b[3], p);
    let d = drot(b[3], p);
    let (w, wd) = (b[4], b[5]);
    [
        [r[0], b[0] + r[1]],
        [d[0] * w, b[1] + d[1] * w],
        [d[0] * wd - r[0] * w * w, b[2] + d[1] * wd - r[1] * w * w],
    ]
}

impl Model {
    /// Validates the model and assembles it: coordinates, constraint rows
    /// (enabled joints only), element matrices.
    ///
    /// # Errors
    /// [`Error::BadName`] for duplicate or unknown names (bodies, markers,
    /// joints); [`Error::BadValue`] for non-positive masses or inertias,
    /// negative or non-finite stiffness and damping, non-finite poses, and a
    /// joint that is not closed in the pose (gap over [`CLOSURE_TOLERANCE`]);
    /// [`Error::Redundant`] when enabled joints constrain the same freedom
    /// twice (the joint forces would not be unique).
    pub fn assemble(&self) -> Result<Mechanism> {
        positive(|| format!("model `{}`", self.name), "gravity", self.gravity).or_else(|_| {
            finite(|| format!("model `{}`", self.name), "gravity", self.gravity).and_then(|()| {
                non_negative(|| format!("model `{}`", self.name), "gravity", self.gravity)
            })
        })?;
        let mut names = BTreeMap::new();
        let mut bodies = Vec::with_capacity(self.bodies.len());
        let mut labels = Vec::new();
        for (i, b) in self.bodies.iter().enumerate() {
            let item = || format!("body `{}`", b.name);
            if names.insert(b.name.clone(), i).is_some() {
                return Err(Error::BadName {
                    item: item(),
                    message: "two bodies have this name".into(),
                });
            }
            positive(item, "mass", b.mass)?;
            finite(item, "pose.x", b.pose.x)?;
            finite(item, "pose.z", b.pose.z)?;
            finite(item, "pose.phi_deg", b.pose.phi_deg)?;
            let free: BTreeSet<Coord> = b.free.iter().copied().collect();
            if free.contains(&Coord::Phi) {
                positive(item, "inertia", b.inertia)?;
            } else {
                non_negative(item, "inertia", b.inertia)?;
            }
            for (m, p) in &b.markers {
                for v in p {
                    finite(|| format!("body `{}` marker `{m}`", b.name), "position", *v)?;
                }
            }
            let mut idx = [None; 3];
            for (k, c) in Coord::ALL.iter().enumerate() {
                if free.contains(c) {
                    idx[k] = Some(labels.len());
                    labels.push(format!("{}.{}", b.name, c.label()));
                }
            }
            bodies.push(BodyA {
                mass: b.mass,
                inertia: b.inertia,
                idx,
                pose: [b.pose.x, b.pose.z, b.pose.phi_deg.to_radians()],
            });
        }
        let marker =
            |body: &str, marker: &str, item: &dyn Fn() -> String| -> Result<(usize, [f64; 2])> {
                let &i = names.get(body).ok_or_else(|| Error::BadName {
                    item: item(),
                    message: format!("no body named `{body}`"),
                })?;
                let p = self.bodies[i]
                    .markers
                    .get(marker)
                    .ok_or_else(|| Error::BadName {
                        item: item(),
                        message: format!("body `{body}` has no marker `{marker}`"),
                    })?;
                Ok((i, *p))
            };
        let mut joint_names = BTreeSet::new();
        let mut joints = Vec::new();
        let mut row = 0;
        for j in &self.joints {
            let item = || format!("joint `{}`", j.name);
            if !joint_names.insert(j.name.clone()) {
                return Err(Error::BadName {
                    item: item(),
                    message: "two joints have this name".into(),
                });
            }
            let (body, s) = marker(&j.body, &j.marker, &item)?;
            let to = match &j.to {
                Attach::Body { body: b, marker: m } => {
                    let (bi, sb) = marker(b, m, &item)?;
                    if bi == body {
                        return Err(Error::BadName {
                            item: item(),
                            message: format!("joins body `{b}` to itself"),
                        });
                    }
                    End::Body(bi, sb)
                }
                Attach::Base { base } => {
                    for v in base {
                        finite(item, "to.base", *v)?;
                    }
                    End::Base(*base)
                }
            };
            if !j.enabled {
                continue;
            }
            let weld = j.kind == JointKind::Weld;
            let phi_b = match to {
                End::Body(b, _) => bodies[b].pose[2],
                End::Base(_) => 0.0,
            };
            let ja = JointA {
                name: j.name.clone(),
                weld,
                body,
                s,
                to,
                row,
                phi0: bodies[body].pose[2] - phi_b,
            };
            row += ja.rows();
            joints.push(ja);
        }
        let mut torsional = Vec::new();
        for t in &self.torsional {
            let item = || format!("torsional spring-damper at joint `{}`", t.joint);
            non_negative(item, "k", t.k)?;
            non_negative(item, "c", t.c)?;
            let Some(j) = self.joints.iter().find(|j| j.name == t.joint) else {
                return Err(Error::BadName {
                    item: item(),
                    message: format!("no joint named `{}`", t.joint),
                });
            };
            if j.kind == JointKind::Weld {
                return Err(Error::BadName {
                    item: item(),
                    message: "a weld has no relative rotation to act on".into(),
                });
            }
            if !j.enabled {
                continue;
            }
            let a = names[&j.body];
            let b = match &j.to {
                Attach::Body { body, .. } => Some(names[body]),
                Attach::Base { .. } => None,
            };
            let theta0 = bodies[a].pose[2] - b.map_or(0.0, |b| bodies[b].pose[2]);
            torsional.push(TorsionalA {
                joint: t.joint.clone(),
                a,
                b,
                k: t.k,
                c: t.c,
                theta0,
            });
        }
        let mut spring_names = BTreeSet::new();
        let mut springs = Vec::new();
        for s in &self.springs {
            let item = || format!("spring `{}`", s.name);
            if !spring_names.insert(s.name.clone()) {
                return Err(Error::BadName {
                    item: item(),
                    message: "two springs have this name".into(),
                });
            }
            non_negative(item, "k", s.k)?;
            non_negative(item, "c", s.c)?;
            let end = |e: &SpringEnd| -> Result<SEnd> {
                match e {
                    SpringEnd::Body { body, x } => {
                        finite(item, "x", *x)?;
                        let &i = names.get(body).ok_or_else(|| Error::BadName {
                            item: item(),
                            message: format!("no body named `{body}`"),
                        })?;
                        Ok(SEnd::Body(i, *x))
                    }
                    SpringEnd::Road { road } => Ok(SEnd::Road(*road)),
                }
            };
            let (a, b) = (end(&s.a)?, end(&s.b)?);
            let level = |e: &SEnd| match e {
                SEnd::Body(i, x) => bodies[*i].pose[1] + x * bodies[*i].pose[2],
                SEnd::Road(_) => 0.0,
            };
            springs.push(SpringA {
                name: s.name.clone(),
                delta0: level(&a) - level(&b),
                a,
                b,
                k: s.k,
                c: s.c,
            });
        }
        let n = labels.len();
        let mut mass = DVector::zeros(n);
        let mut force_tolerance = DVector::zeros(n);
        for b in &bodies {
            let scale = 1e-10 * (b.mass * self.gravity.max(1.0) + 1.0);
            for (k, i) in b.idx.iter().enumerate() {
                if let Some(i) = *i {
                    mass[i] = if k == 2 { b.inertia } else { b.mass };
                    force_tolerance[i] = scale;
                }
            }
        }
        let mut mech = Mechanism {
            name: self.name.clone(),
            gravity: self.gravity,
            preload: vec![0.0; torsional.len() + springs.len()],
            bodies,
            joints,
            torsional,
            springs,
            labels,
            n_rows: row,
            mass,
            k_elements: DMatrix::zeros(n, n),
            c_elements: DMatrix::zeros(n, n),
            force_tolerance,
        };
        let participations = mech.element_participations();
        let (nt, _) = (mech.torsional.len(), ());
        for (e, g) in participations.iter().enumerate() {
            let (k, c) = if e < nt {
                (mech.torsional[e].k, mech.torsional[e].c)
            } else {
                (mech.springs[e - nt].k, mech.springs[e - nt].c)
            };
            mech.k_elements += k * g * g.transpose();
            mech.c_elements += c * g * g.transpose();
        }
        mech.check_closure()?;
        mech.check_redundancy()?;
        Ok(mech)
    }
}

impl Mechanism {
    /// Number of free coordinates.
    pub fn n_coords(&self) -> usize {
        self.labels.len()
    }

    /// Number of constraint rows of the enabled joints.
    pub fn n_constraints(&self) -> usize {
        self.n_rows
    }

    /// Degrees of freedom: coordinates minus constraint rows (no redundant
    /// rows are left after assembly).
    pub fn dof(&self) -> usize {
        self.n_coords() - self.n_rows
    }

    /// Labels of the free coordinates (`thorax.phi`).
    pub fn coord_labels(&self) -> &[String] {
        &self.labels
    }

    /// Names of the enabled joints, in constraint order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.joints.iter().map(|j| j.name.as_str()).collect()
    }

    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Preloads of the torsional elements (N·m), by joint name.
    pub fn torsional_preloads(&self) -> Vec<(String, f64)> {
        self.torsional
            .iter()
            .zip(&self.preload)
            .map(|(t, p)| (t.joint.clone(), *p))
            .collect()
    }

    /// Preloads of the vertical springs (N), by name.
    pub fn spring_preloads(&self) -> Vec<(String, f64)> {
        let nt = self.torsional.len();
        self.springs
            .iter()
            .zip(&self.preload[nt..])
            .map(|(s, p)| (s.name.clone(), *p))
            .collect()
    }

    /// The diagonal mass matrix (kg, kg·m²).
    pub fn mass_diagonal(&self) -> &DVector<f64> {
        &self.mass
    }

    /// The assembled coordinates.
    pub fn initial_coords(&self) -> DVector<f64> {
        let mut q = DVector::zeros(self.n_coords());
        for b in &self.bodies {
            for k in 0..3 {
                if let Some(i) = b.idx[k] {
                    q[i] = b.pose[k];
                }
            }
        }
        q
    }

    /// Pose of body `b` at `q`.
    pub(crate) fn pose(&self, b: usize, q: &DVector<f64>) -> [f64; 3] {
        let body = &self.bodies[b];
        std::array::from_fn(|k| body.idx[k].map_or(body.pose[k], |i| q[i]))
    }

    /// Velocity of body `b` at `v`.
    pub(crate) fn rate(&self, b: usize, v: &DVector<f64>) -> [f64; 3] {
        let body = &self.bodies[b];
        std::array::from_fn(|k| body.idx[k].map_or(0.0, |i| v[i]))
    }

    /// Generalized-force participation of each element (torsional, then
    /// springs): the element's force times this vector is its generalized force.
    pub(crate) fn element_participations(&self) -> Vec<DVector<f64>> {
        let n = self.n_coords();
        let mut out = Vec::with_capacity(self.torsional.len() + self.springs.len());
        for t in &self.torsional {
            let mut g = DVector::zeros(n);
            if let Some(i) = self.bodies[t.a].idx[2] {
                g[i] += 1.0;
            }
            if let Some(i) = t.b.and_then(|b| self.bodies[b].idx[2]) {
                g[i] -= 1.0;
            }
            out.push(g);
        }
        for s in &self.springs {
            let mut g = DVector::zeros(n);
            for (e, sign) in [(&s.a, 1.0), (&s.b, -1.0)] {
                if let SEnd::Body(b, x) = e {
                    if let Some(i) = self.bodies[*b].idx[1] {
                        g[i] += sign;
                    }
                    if let Some(i) = self.bodies[*b].idx[2] {
                        g[i] += sign * x;
                    }
                }
            }
            out.push(g);
        }
        out
    }

    /// Position of the second end of joint `j` and its velocity and
    /// acceleration terms for a base end.
    fn to_point(&self, j: &JointA, q: &DVector<f64>, base: &BaseState) -> [f64; 2] {
        match j.to {
            End::Body(b, s) => {
                let p = self.pose(b, q);
                let r = rot(p[2], s);
                [p[0] + r[0], p[1] + r[1]]
            }
            End::Base(s) => base_point(s, base)[0],
        }
    }

    /// Constraint values `Φ(q, t)` (m, rad).
    pub(crate) fn constraints(&self, q: &DVector<f64>, base: &BaseState, phi: &mut DVector<f64>) {
        for j in &self.joints {
            let p = self.pose(j.body, q);
            let r = rot(p[2], j.s);
            let to = self.to_point(j, q, base);
            phi[j.row] = p[0] + r[0] - to[0];
            phi[j.row + 1] = p[1] + r[1] - to[1];
            if j.weld {
                let phi_b = match j.to {
                    End::Body(b, _) => self.pose(b, q)[2],
                    End::Base(_) => base[3],
                };
                phi[j.row + 2] = p[2] - phi_b - j.phi0;
            }
        }
    }

    /// Constraint Jacobian `Φ_q` (rows × coordinates).
    pub(crate) fn jacobian(&self, q: &DVector<f64>, jac: &mut DMatrix<f64>) {
        jac.fill(0.0);
        for j in &self.joints {
            let ends: [(usize, [f64; 2], f64); 2] = match j.to {
                End::Body(b, s) => [(j.body, j.s, 1.0), (b, s, -1.0)],
                End::Base(_) => [(j.body, j.s, 1.0), (usize::MAX, [0.0; 2], 0.0)],
            };
            for (b, s, sign) in ends {
                if b == usize::MAX {
                    continue;
                }
                let body = &self.bodies[b];
                let phi = self.pose(b, q)[2];
                let d = drot(phi, s);
                if let Some(i) = body.idx[0] {
                    jac[(j.row, i)] += sign;
                }
                if let Some(i) = body.idx[1] {
                    jac[(j.row + 1, i)] += sign;
                }
                if let Some(i) = body.idx[2] {
                    jac[(j.row, i)] += sign * d[0];
                    jac[(j.row + 1, i)] += sign * d[1];
                    if j.weld {
                        jac[(j.row + 2, i)] += sign;
                    }
                }
            }
        }
    }

    /// `Φ_t`: the explicit time derivative of the constraints (base ends).
    pub(crate) fn constraint_rate(&self, base: &BaseState, out: &mut DVector<f64>) {
        out.fill(0.0);
        for j in &self.joints {
            if let End::Base(s) = j.to {
                let v = base_point(s, base)[1];
                out[j.row] = -v[0];
                out[j.row + 1] = -v[1];
                if j.weld {
                    out[j.row + 2] = -base[4];
                }
            }
        }
    }

    /// `γ` of `Φ_q q̈ = γ` (the second time derivative of the constraints
    /// without the acceleration terms, negated).
    pub(crate) fn gamma(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        base: &BaseState,
        out: &mut DVector<f64>,
    ) {
        for j in &self.joints {
            let p = self.pose(j.body, q);
            let w = self.rate(j.body, v)[2];
            let r = rot(p[2], j.s);
            let mut g = [r[0] * w * w, r[1] * w * w];
            let mut g_angle = 0.0;
            match j.to {
                End::Body(b, s) => {
                    let pb = self.pose(b, q);
                    let wb = self.rate(b, v)[2];
                    let rb = rot(pb[2], s);
                    g[0] -= rb[0] * wb * wb;
                    g[1] -= rb[1] * wb * wb;
                }
                End::Base(s) => {
                    let acc = base_point(s, base)[2];
                    g[0] += acc[0];
                    g[1] += acc[1];
                    g_angle = base[5];
                }
            }
            out[j.row] = g[0];
            out[j.row + 1] = g[1];
            if j.weld {
                out[j.row + 2] = g_angle;
            }
        }
    }

    /// Adds the geometric stiffness `∂(Φ_qᵀ λ)/∂q` to `k`.
    pub(crate) fn add_geometric_stiffness(
        &self,
        q: &DVector<f64>,
        lambda: &DVector<f64>,
        k: &mut DMatrix<f64>,
    ) {
        for j in &self.joints {
            let l = [lambda[j.row], lambda[j.row + 1]];
            let p = self.pose(j.body, q);
            if let Some(i) = self.bodies[j.body].idx[2] {
                let r = rot(p[2], j.s);
                k[(i, i)] -= r[0] * l[0] + r[1] * l[1];
            }
            if let End::Body(b, s) = j.to
                && let Some(i) = self.bodies[b].idx[2]
            {
                let r = rot(self.pose(b, q)[2], s);
                k[(i, i)] += r[0] * l[0] + r[1] * l[1];
            }
        }
    }

    /// `Φ_qᵀ λ` added to `out`.
    pub(crate) fn add_constraint_forces(
        &self,
        q: &DVector<f64>,
        lambda: &DVector<f64>,
        out: &mut DVector<f64>,
    ) {
        for j in &self.joints {
            let l = [lambda[j.row], lambda[j.row + 1]];
            let lw = if j.weld { lambda[j.row + 2] } else { 0.0 };
            let mut add = |b: usize, s: [f64; 2], sign: f64| {
                let body = &self.bodies[b];
                let d = drot(self.pose(b, q)[2], s);
                if let Some(i) = body.idx[0] {
                    out[i] += sign * l[0];
                }
                if let Some(i) = body.idx[1] {
                    out[i] += sign * l[1];
                }
                if let Some(i) = body.idx[2] {
                    out[i] += sign * (d[0] * l[0] + d[1] * l[1] + lw);
                }
            };
            add(j.body, j.s, 1.0);
            if let End::Body(b, s) = j.to {
                add(b, s, -1.0);
            }
        }
    }

    /// Applied generalized forces `Q(q, q̇, t)`: gravity and the elements
    /// with their preloads.
    pub(crate) fn applied_forces(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        t: f64,
        excitation: &Excitation,
        base: &BaseState,
        out: &mut DVector<f64>,
    ) {
        out.fill(0.0);
        for b in &self.bodies {
            if let Some(i) = b.idx[1] {
                out[i] -= b.mass * self.gravity;
            }
        }
        for (e, el) in self.torsional.iter().enumerate() {
            let pa = self.pose(el.a, q)[2];
            let wa = self.rate(el.a, v)[2];
            let (pb, wb) = match el.b {
                Some(b) => (self.pose(b, q)[2], self.rate(b, v)[2]),
                None => (base[3], base[4]),
            };
            let tau = -el.k * (pa - pb - el.theta0) - el.c * (wa - wb) + self.preload[e];
            if let Some(i) = self.bodies[el.a].idx[2] {
                out[i] += tau;
            }
            if let Some(i) = el.b.and_then(|b| self.bodies[b].idx[2]) {
                out[i] -= tau;
            }
        }
        let nt = self.torsional.len();
        for (e, s) in self.springs.iter().enumerate() {
            let level = |end: &SEnd| -> (f64, f64) {
                match end {
                    SEnd::Body(b, x) => {
                        let p = self.pose(*b, q);
                        let w = self.rate(*b, v);
                        (p[1] + x * p[2], w[1] + x * w[2])
                    }
                    SEnd::Road(wheel) => excitation.road(*wheel, t),
                }
            };
            let (za, va) = level(&s.a);
            let (zb, vb) = level(&s.b);
            let f = -s.k * (za - zb - s.delta0) - s.c * (va - vb) + self.preload[nt + e];
            for (end, sign) in [(&s.a, 1.0), (&s.b, -1.0)] {
                if let SEnd::Body(b, x) = end {
                    if let Some(i) = self.bodies[*b].idx[1] {
                        out[i] += sign * f;
                    }
                    if let Some(i) = self.bodies[*b].idx[2] {
                        out[i] += sign * x * f;
                    }
                }
            }
        }
    }

    /// The force of joint `j` (by constraint order) on its child body from
    /// the multipliers: `−λ` (the child is the constraint's first body).
    pub(crate) fn joint_force(&self, j: usize, lambda: &DVector<f64>) -> JointForce {
        let r = self.joints[j].row;
        JointForce {
            fx: -lambda[r],
            fz: -lambda[r + 1],
        }
    }

    fn check_closure(&self) -> Result<()> {
        let q = self.initial_coords();
        let mut phi = DVector::zeros(self.n_rows);
        self.constraints(&q, &[0.0; 6], &mut phi);
        for j in &self.joints {
            let gap = phi[j.row].hypot(phi[j.row + 1]);
            if gap > CLOSURE_TOLERANCE || !gap.is_finite() {
                return Err(BadValue {
                    item: format!("joint `{}`", j.name),
                    field: "marker positions",
                    expected: "must coincide in the assembled pose (gap within 1e-9 m)",
                    value: gap,
                }
                .into());
            }
        }
        Ok(())
    }

    fn check_redundancy(&self) -> Result<()> {
        let q = self.initial_coords();
        let mut jac = DMatrix::zeros(self.n_rows, self.n_coords());
        self.jacobian(&q, &mut jac);
        let rank = |rows: usize| -> usize {
            if rows == 0 {
                return 0;
            }
            let sub = jac.rows(0, rows).clone_owned();
            let sv = sub.singular_values();
            let max = sv.max();
            sv.iter().filter(|s| **s > 1e-9 * max.max(1.0)).count()
        };
        let mut redundant = Vec::new();
        let mut prev = 0;
        for j in &self.joints {
            let r = rank(j.row + j.rows());
            if r < prev + j.rows() {
                redundant.push(j.name.clone());
            }
            prev = r;
        }
        if redundant.is_empty() {
            Ok(())
        } else {
            Err(Error::Redundant {
                joints: redundant.join(", "),
                rank: prev,
                rows: self.n_rows,
            })
        }
    }
}
