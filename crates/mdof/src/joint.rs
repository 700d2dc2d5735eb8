//! Joints: small-motion kinematic constraints between two endpoints, and
//! their elimination by master/slave reduction.
//!
//! A joint between endpoints `a` (the guide) and `b` (the follower) holds some
//! components of their relative motion at zero:
//!
//! - [`JointKind::Slider`] (translational): no relative translation across its
//!   axis and no relative rotation; free along the axis.
//! - [`JointKind::Pin`] (revolute): no relative translation at the point;
//!   rotation free.
//! - [`JointKind::Weld`]: no relative motion at all.
//!
//! Each held component is one row of `G q = H u` (the relative displacement
//! `dᵀ(p_b − p_a)` along a direction `d`, or the relative rotation `θ_b − θ_a`).
//! Rotation rows exist only where both ends can rotate or are held against it
//! (a body with a `pitch` DoF, or a base), and at least one of them is a body
//! with `pitch`: a body without `pitch` is a point mass whose rotation is not
//! modelled. Rows in which no DoF takes part are dropped (the model has no
//! motion to hold in that direction).
//!
//! The constraints are eliminated once, by master/slave reduction: one DoF per
//! row becomes a slave, `q = T q_m + P u`, and the solver sees
//! `M_r = TᵀMT`, `C_r = TᵀCT`, `K_r = TᵀKT`, `Kb_r = Tᵀ(Kb − KP)`,
//! `Cb_r = Tᵀ(Cb − CP)`, the inertial input `Mb_r = −TᵀMP` of a body tied
//! to a base and the base mass `Mbb = PᵀMP` that moves rigidly with the
//! bases. The reduced coordinates keep the labels of the master DoFs.
//! The slave of a row is the follower's DoF that takes the largest part in it
//! (so a seat occupant, not the vehicle, loses its DoF across the seat line),
//! unless that part is below 1 % of the row's largest, when the row's largest
//! DoF is taken. A row that the earlier rows already imply is refused, naming
//! the joints: [`Error::RedundantJoint`] when it is consistent with them,
//! [`Error::ConflictingJoint`] when it contradicts them.
//!
//! Joint forces are the multipliers `λ` of `M q'' + C q' + K q = Kb u + Cb u' +
//! Gᵀλ` in full coordinates, `λ = (G Gᵀ)⁻¹ G (M q'' + C q' + K q − Kb u − Cb u')`:
//! the force row `r` exerts on the follower is `λ_r d_r` (and `−λ_r d_r` on the
//! guide).

use std::collections::BTreeSet;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::model::{Axis, Endpoint, axis_direction};

/// Relative size below which a constraint row, after elimination by the earlier
/// rows, counts as implied by them.
const DEPENDENT_ROW_TOLERANCE: f64 = 1e-9;

/// Below this fraction of a row's largest entry the follower's DoF is not
/// taken as the slave (a poor pivot).
const FOLLOWER_PIVOT_FRACTION: f64 = 1e-2;

/// The kind of a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    /// Translational joint: relative motion only along its axis, no relative rotation.
    Slider,
    /// Revolute joint: no relative translation at the point, rotation free.
    Pin,
    /// No relative motion.
    Weld,
}

/// The axes a slider's axis is given in.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointFrame {
    /// The model's own x–z axes (a vehicle's axes for a vehicle model).
    #[default]
    Model,
    /// The axes of the guide body (the first endpoint), turned by its
    /// `incline_deg`; the model axes when the guide is a base.
    Body,
}

/// A joint between two endpoints: `between[0]` is the guide, `between[1]` the
/// follower whose motion relative to the guide is restricted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Joint {
    /// Unique name (among bodies, bases, elements and joints); force outputs are
    /// `<name>.force.x`, `<name>.force.z`, `<name>.moment`.
    pub name: String,
    /// What the joint holds.
    pub kind: JointKind,
    /// Guide and follower: bodies, points on bodies or bases.
    pub between: [Endpoint; 2],
    /// A slider's axis before tilting; z when absent. Sliders only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Axis>,
    /// Tilt of a slider's axis in the x–z plane (degrees, toward +x for the z
    /// axis, as for elements). Sliders only.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub angle_deg: f64,
    /// The axes `axis` and `angle_deg` are given in. Sliders only.
    #[serde(default, skip_serializing_if = "is_default_frame")]
    pub frame: JointFrame,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_default_frame(f: &JointFrame) -> bool {
    *f == JointFrame::Model
}

/// Options of a slider: its axis and the frame it is given in.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SliderAxis {
    /// Axis before tilting.
    pub axis: Axis,
    /// Tilt (degrees).
    pub angle_deg: f64,
    /// The axes the direction is given in.
    pub frame: JointFrame,
}

impl Joint {
    /// A slider from `guide` to `follower` along `along`.
    pub fn slider(
        name: &str,
        guide: impl Into<Endpoint>,
        follower: impl Into<Endpoint>,
        along: SliderAxis,
    ) -> Joint {
        Joint {
            name: name.to_owned(),
            kind: JointKind::Slider,
            between: [guide.into(), follower.into()],
            axis: Some(along.axis),
            angle_deg: along.angle_deg,
            frame: along.frame,
        }
    }

    /// A pin between `guide` and `follower`.
    pub fn pin(name: &str, guide: impl Into<Endpoint>, follower: impl Into<Endpoint>) -> Joint {
        Joint::plain(name, JointKind::Pin, guide.into(), follower.into())
    }

    /// A weld between `guide` and `follower`.
    pub fn weld(name: &str, guide: impl Into<Endpoint>, follower: impl Into<Endpoint>) -> Joint {
        Joint::plain(name, JointKind::Weld, guide.into(), follower.into())
    }

    fn plain(name: &str, kind: JointKind, a: Endpoint, b: Endpoint) -> Joint {
        Joint {
            name: name.to_owned(),
            kind,
            between: [a, b],
            axis: None,
            angle_deg: 0.0,
            frame: JointFrame::Model,
        }
    }

    /// The held translation directions `(d_x, d_z)` in model axes, given the
    /// guide's inclination (degrees; 0 for a base).
    pub(crate) fn held_directions(&self, guide_incline_deg: f64) -> Vec<(f64, f64)> {
        match self.kind {
            JointKind::Pin | JointKind::Weld => vec![(1.0, 0.0), (0.0, 1.0)],
            JointKind::Slider => {
                let turn = match self.frame {
                    JointFrame::Model => 0.0,
                    JointFrame::Body => guide_incline_deg,
                };
                let axis = self.axis.unwrap_or_default();
                let across = match axis {
                    Axis::Z => Axis::X,
                    Axis::X => Axis::Z,
                };
                vec![axis_direction(across, self.angle_deg + turn)]
            }
        }
    }

    /// Whether the joint holds relative rotation.
    pub(crate) fn holds_rotation(&self) -> bool {
        matches!(self.kind, JointKind::Slider | JointKind::Weld)
    }
}

/// What one constraint row holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Held {
    /// Relative translation along `(d_x, d_z)`.
    Translation(f64, f64),
    /// Relative rotation.
    Rotation,
}

/// One row of `G q = H u`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ConstraintRow {
    /// Index of the joint in the model's list.
    pub joint: usize,
    pub held: Held,
    /// Participation over the DoFs (a row of `G`).
    pub g: DVector<f64>,
    /// Participation over the base motions, with the sign of `H` (a row of `H`).
    pub h: DVector<f64>,
    /// DoFs of the follower body (slave candidates first).
    pub follower_dofs: Vec<usize>,
}

/// The master/slave elimination of a set of constraint rows.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Reduction {
    /// `q = T q_m + P u`: n × n_m.
    pub t: DMatrix<f64>,
    /// n × nb.
    pub p: DMatrix<f64>,
    /// Indices (into q) of the master DoFs, in order.
    pub masters: Vec<usize>,
    /// `G` (rows kept), m × n.
    pub g: DMatrix<f64>,
    /// `(G Gᵀ)⁻¹ G`, m × n: multipliers from the full-coordinate residual.
    pub multipliers: DMatrix<f64>,
}

impl Reduction {
    /// Eliminates `rows` (over `n` DoFs and `nb` base motions); `names` are the
    /// joint names for errors.
    pub fn new(rows: &[ConstraintRow], n: usize, nb: usize, names: &[&str]) -> Result<Reduction> {
        let m = rows.len();
        let mut a = DMatrix::from_fn(m, n, |r, j| rows[r].g[j]);
        let mut b = DMatrix::from_fn(m, nb, |r, j| rows[r].h[j]);
        let g_full = a.clone();
        let mut sources: Vec<BTreeSet<usize>> =
            rows.iter().map(|r| BTreeSet::from([r.joint])).collect();
        let mut pivots: Vec<(usize, usize)> = Vec::with_capacity(m);
        for r in 0..m {
            let scale_g = a.row(r).amax();
            let scale_h = b.row(r).amax().max(scale_g);
            for &(pr, pc) in &pivots {
                let f = a[(r, pc)] / a[(pr, pc)];
                if f != 0.0 {
                    sub_row(&mut a, r, pr, f);
                    sub_row(&mut b, r, pr, f);
                    let src = sources[pr].clone();
                    sources[r].extend(src);
                }
            }
            let mx = a.row(r).amax();
            if mx <= DEPENDENT_ROW_TOLERANCE * scale_g {
                let joint = names[rows[r].joint].to_owned();
                let others: Vec<String> = sources[r]
                    .iter()
                    .filter(|&&j| j != rows[r].joint)
                    .map(|&j| names[j].to_owned())
                    .collect();
                let with = if others.is_empty() {
                    vec![joint.clone()]
                } else {
                    others
                };
                let what = match rows[r].held {
                    Held::Translation(dx, dz) => {
                        format!("translation along ({dx:.3}, {dz:.3})")
                    }
                    Held::Rotation => "rotation".to_owned(),
                };
                return Err(if b.row(r).amax() <= DEPENDENT_ROW_TOLERANCE * scale_h {
                    Error::RedundantJoint {
                        joint,
                        held: what,
                        with,
                    }
                } else {
                    Error::ConflictingJoint {
                        joint,
                        held: what,
                        with,
                    }
                });
            }
            let pick = |cands: &mut dyn Iterator<Item = usize>| {
                cands
                    .map(|j| (j, a[(r, j)].abs()))
                    .filter(|&(_, v)| v > 0.0)
                    .fold(None, |best: Option<(usize, f64)>, (j, v)| match best {
                        Some((_, bv)) if bv >= v => best,
                        _ => Some((j, v)),
                    })
            };
            let follower = pick(&mut rows[r].follower_dofs.iter().copied())
                .filter(|&(_, v)| v >= FOLLOWER_PIVOT_FRACTION * mx);
            let (col, _) = match follower {
                Some(p) => p,
                None => pick(&mut (0..n)).unwrap_or((0, 0.0)),
            };
            pivots.push((r, col));
        }
        // Gauss-Jordan: each pivot column zero in every other pivot row.
        for k in 0..pivots.len() {
            let (rk, ck) = pivots[k];
            for &(rj, _) in &pivots {
                if rj == rk {
                    continue;
                }
                let f = a[(rj, ck)] / a[(rk, ck)];
                if f != 0.0 {
                    sub_row(&mut a, rj, rk, f);
                    sub_row(&mut b, rj, rk, f);
                    a[(rj, ck)] = 0.0;
                }
            }
        }
        let slaves: Vec<usize> = pivots.iter().map(|&(_, c)| c).collect();
        let masters: Vec<usize> = (0..n).filter(|j| !slaves.contains(j)).collect();
        let mut t = DMatrix::zeros(n, masters.len());
        let mut p = DMatrix::zeros(n, nb);
        for (jm, &i) in masters.iter().enumerate() {
            t[(i, jm)] = 1.0;
        }
        for &(r, c) in &pivots {
            let piv = a[(r, c)];
            for (jm, &i) in masters.iter().enumerate() {
                t[(c, jm)] = -a[(r, i)] / piv;
            }
            for k in 0..nb {
                p[(c, k)] = b[(r, k)] / piv;
            }
        }
        let ggt = &g_full * g_full.transpose();
        let multipliers = match ggt.cholesky() {
            Some(ch) => ch.solve(&g_full),
            // G has full row rank (checked above), so G Gᵀ is positive definite.
            None => DMatrix::zeros(m, n),
        };
        Ok(Reduction {
            t,
            p,
            masters,
            g: g_full,
            multipliers,
        })
    }

    /// No constraint: `T = I`, `P = 0` over `n` DoFs and `nb` base motions.
    pub fn identity(n: usize, nb: usize) -> Reduction {
        Reduction {
            t: DMatrix::identity(n, n),
            p: DMatrix::zeros(n, nb),
            masters: (0..n).collect(),
            g: DMatrix::zeros(0, n),
            multipliers: DMatrix::zeros(0, n),
        }
    }

    /// `TᵀAT`, symmetrized (the rounding of the products leaves it asymmetric
    /// in the last bits).
    pub fn congruent(&self, a: &DMatrix<f64>) -> DMatrix<f64> {
        let r = self.t.transpose() * a * &self.t;
        (&r + r.transpose()) * 0.5
    }

    /// `Tᵀ(B − A P)`: the reduced input matrix of `A` (stiffness or damping)
    /// with full-coordinate input `B`.
    pub fn input(&self, a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
        self.t.transpose() * (b - a * &self.p)
    }

    /// `Kbb − PᵀKb − KbᵀP + PᵀKP`: the base matrix of `A` in reduced form
    /// (`PᵀMP` for the mass, whose input and base terms are zero).
    pub fn base(&self, a: &DMatrix<f64>, b: &DMatrix<f64>, bb: &DMatrix<f64>) -> DMatrix<f64> {
        let pt = self.p.transpose();
        let r = bb - &pt * b - b.transpose() * &self.p + &pt * a * &self.p;
        (&r + r.transpose()) * 0.5
    }
}

/// Row `dst` of `m` less `f` times row `src`.
fn sub_row(m: &mut DMatrix<f64>, dst: usize, src: usize, f: f64) {
    for j in 0..m.ncols() {
        let v = m[(src, j)];
        m[(dst, j)] -= f * v;
    }
}

/// A linear output of a constrained system: a value
/// `Σ_k a_kᵀ q^(k) + b_kᵀ u^(k)` over the reduced coordinates `q` and the base
/// motions `u`, and their first and second time derivatives (`k = 0, 1, 2`).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearOutput {
    /// Label, e.g. `seat_line.force.z` or `passenger1.mass.x`.
    pub label: String,
    /// Coefficients over the reduced coordinates: displacement, velocity, acceleration.
    pub dofs: [DVector<f64>; 3],
    /// Coefficients over the base motions: displacement, velocity, acceleration.
    pub bases: [DVector<f64>; 3],
}

impl LinearOutput {
    /// The value from the reduced coordinates and base motions and their
    /// derivatives, each `[displacement, velocity, acceleration]`.
    pub fn value(&self, q: [&[f64]; 3], u: [&[f64]; 3]) -> f64 {
        let dot = |a: &DVector<f64>, x: &[f64]| a.iter().zip(x).map(|(a, x)| a * x).sum::<f64>();
        (0..3)
            .map(|k| dot(&self.dofs[k], q[k]) + dot(&self.bases[k], u[k]))
            .sum()
    }

    /// The output's response at angular frequency `omega` (rad/s) to a unit
    /// harmonic base motion `u = e_input`, given the reduced coordinates'
    /// response `q` to it: `Σ_k (iω)^k (a_kᵀ q + b_k[input])`.
    pub fn harmonic(
        &self,
        omega: f64,
        q: &[nalgebra::Complex<f64>],
        input: usize,
    ) -> nalgebra::Complex<f64> {
        let s = nalgebra::Complex::new(0.0, omega);
        let mut sk = nalgebra::Complex::new(1.0, 0.0);
        let mut total = nalgebra::Complex::new(0.0, 0.0);
        for k in 0..3 {
            let dq: nalgebra::Complex<f64> = self.dofs[k].iter().zip(q).map(|(a, x)| x * *a).sum();
            let du = self.bases[k].get(input).copied().unwrap_or(0.0);
            total += sk * (dq + du);
            sk *= s;
        }
        total
    }

    /// Whether the output depends on the motion derivative of order `k`.
    pub fn uses_order(&self, k: usize) -> bool {
        k < 3 && (self.dofs[k].iter().any(|v| *v != 0.0) || self.bases[k].iter().any(|v| *v != 0.0))
    }

    /// Whether the output depends on base accelerations.
    pub fn uses_base_acceleration(&self) -> bool {
        self.bases[2].iter().any(|v| *v != 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(joint: usize, g: &[f64], h: &[f64], follower: &[usize]) -> ConstraintRow {
        ConstraintRow {
            joint,
            held: Held::Translation(1.0, 0.0),
            g: DVector::from_column_slice(g),
            h: DVector::from_column_slice(h),
            follower_dofs: follower.to_vec(),
        }
    }

    #[test]
    fn follower_dof_is_the_slave() {
        // q1 − 3 q0 = 0 with q1 the follower: q1 = 3 q0.
        let r = Reduction::new(&[row(0, &[-3.0, 1.0], &[0.0], &[1])], 2, 1, &["j"]).unwrap();
        assert_eq!(r.masters, [0]);
        assert!((r.t[(1, 0)] - 3.0).abs() < 1e-15);
    }

    #[test]
    fn dependent_rows_are_named() {
        let rows = [
            row(0, &[1.0, 0.0], &[1.0], &[0]),
            row(1, &[2.0, 0.0], &[2.0], &[0]),
        ];
        let e = Reduction::new(&rows, 2, 1, &["a", "b"]).unwrap_err();
        assert!(
            matches!(e, Error::RedundantJoint { ref joint, ref with, .. } if joint == "b" && with == &["a"])
        );
        let rows = [
            row(0, &[1.0, 0.0], &[1.0], &[0]),
            row(1, &[2.0, 0.0], &[0.0], &[0]),
        ];
        let e = Reduction::new(&rows, 2, 1, &["a", "b"]).unwrap_err();
        assert!(matches!(e, Error::ConflictingJoint { ref joint, .. } if joint == "b"));
    }
}
