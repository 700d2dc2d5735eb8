//! Joints against closed forms, hand-derived matrices, a merged rigid body, a
//! penalty model and the Newton–Euler equations of every body.

use nalgebra::{Complex, DMatrix, DVector};
use proptest::prelude::*;
use wbv_mdof::{
    Assembly, Axis, Base, Body, Coefficients, Dof, Element, Endpoint, Error, Joint, JointFrame,
    Model, SliderAxis,
};

type C = Complex<f64>;

fn cx(m: &DMatrix<f64>) -> DMatrix<C> {
    m.map(|v| C::new(v, 0.0))
}

/// Full-coordinate harmonic response `q` to a unit motion of input `input`
/// at `omega`, and the reduced response it comes from.
fn harmonic(asm: &Assembly, omega: f64, input: usize) -> (DVector<C>, DVector<C>) {
    let sys = asm.system();
    let s = C::new(0.0, omega);
    let dyn_m = cx(sys.stiffness()) + cx(sys.damping()) * s + cx(sys.mass()) * (s * s);
    let rhs_m =
        cx(sys.input_stiffness()) + cx(sys.input_damping()) * s + cx(sys.input_mass()) * (s * s);
    let rhs = rhs_m.column(input).clone_owned();
    let qr = dyn_m.lu().solve(&rhs).expect("regular");
    let q = cx(asm.slave_map()) * &qr + cx(asm.base_map()).column(input);
    (q, qr)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// A mass on a spring–damper along a line inclined by α from vertical, held on
/// that line by a slider from a vertically driven floor.
fn inclined_slider(alpha_deg: f64, body_incline: f64) -> Model {
    let mut m = Model::new("inclined slider");
    let mut b = Body::new("m", 80.0, &[Dof::X, Dof::Z]);
    b.incline_deg = body_incline;
    m.bodies.push(b);
    m.bases.push(Base::new("floor"));
    m.elements.push(
        Element::spring_damper("seat", "floor", "m", Coefficients { k: 9.5e5, c: 2.0e2 })
            .tilted(alpha_deg),
    );
    m.joints.push(Joint::slider(
        "line",
        "floor",
        "m",
        SliderAxis {
            axis: Axis::Z,
            angle_deg: alpha_deg,
            frame: JointFrame::Model,
        },
    ));
    m
}

#[test]
fn slider_on_a_vertically_driven_base_equals_its_closed_form() {
    // s'' m + c s' + k s = −m cos α ü (s along the line relative to the floor):
    // along the line the mass moves by cos α (k + iωc)/(k − mω² + iωc) per unit
    // floor motion; across it, rigidly with the floor: −sin α.
    let (mass, k, c) = (80.0, 9.5e5, 2.0e2);
    for (alpha, incline) in [(60.0_f64, 0.0), (60.0, 60.0), (25.0, 0.0), (0.0, 0.0)] {
        let asm = inclined_slider(alpha, incline).assembly().unwrap();
        assert_eq!(asm.system().n_dofs(), 1, "one DoF along the line");
        let input = asm.system().base_index("floor.z").unwrap();
        let (sa, ca) = alpha.to_radians().sin_cos();
        for f in [0.5, 5.0, 17.3, 40.0, 200.0] {
            let w = 2.0 * std::f64::consts::PI * f;
            let (q, _) = harmonic(&asm, w, input);
            let labels = asm.full_dof_labels();
            let (ix, iz) = (
                labels.iter().position(|l| l == "m.x").unwrap(),
                labels.iter().position(|l| l == "m.z").unwrap(),
            );
            // Global displacement of the mass from its DoF axes.
            let (bs, bc) = incline.to_radians().sin_cos();
            let gx = q[ix] * bc + q[iz] * bs;
            let gz = -q[ix] * bs + q[iz] * bc;
            let along = gx * sa + gz * ca;
            let across = gx * ca - gz * sa;
            let closed = C::new(k, w * c) / C::new(k - mass * w * w, w * c) * ca;
            assert!(rel(along.norm(), closed.norm()) < 1e-9, "α {alpha} f {f}");
            assert!((across.norm() - sa).abs() < 1e-9, "α {alpha} f {f}");
        }
    }
}

#[test]
fn slider_slave_is_the_follower_across_its_line() {
    // With the body turned with the line, its own x is across the line.
    let asm = inclined_slider(60.0, 60.0).assembly().unwrap();
    assert_eq!(asm.system().dof_labels(), ["m.z"]);
}

/// A bar (x, z, pitch) pinned at the point L above its centre of gravity to a
/// pivot base, with a fore-aft spring from a wall to its centre of gravity.
fn pendulum(l: f64) -> Model {
    let mut m = Model::new("pinned bar");
    m.bodies
        .push(Body::new("bar", 12.0, &[Dof::X, Dof::Z]).with_pitch(0.7));
    m.bases.push(Base::new("pivot"));
    m.bases.push(Base::new("wall"));
    m.elements.push(
        Element::spring_damper("spring", "wall", "bar", Coefficients { k: 3.0e4, c: 0.0 })
            .along(Axis::X),
    );
    m.joints
        .push(Joint::pin("hinge", "pivot", Endpoint::at("bar", 0.0, l)));
    m
}

#[test]
fn pin_on_a_lever_arm_equals_the_hand_derived_matrices() {
    // x = L θ + u_px, z = u_pz: T = ½ m (L θ' + u_px')² + ½ J θ'², V = ½ k (L θ + u_px − w)².
    // M = J + m L², K = k L², Kb = [−k L (pivot.x), +k L (wall.x)], Mb = [−m L (pivot.x)].
    let (m, j, k, l) = (12.0, 0.7, 3.0e4, 0.45);
    let asm = pendulum(l).assembly().unwrap();
    let sys = asm.system();
    assert_eq!(sys.dof_labels(), ["bar.pitch"]);
    let (px, wx) = (
        sys.base_index("pivot.x").unwrap(),
        sys.base_index("wall.x").unwrap(),
    );
    assert!(rel(sys.mass()[(0, 0)], j + m * l * l) < 1e-14);
    assert!(rel(sys.stiffness()[(0, 0)], k * l * l) < 1e-14);
    assert!(rel(sys.input_stiffness()[(0, px)], -k * l) < 1e-14);
    assert!(rel(sys.input_stiffness()[(0, wx)], k * l) < 1e-14);
    assert!(rel(sys.input_mass()[(0, px)], -m * l) < 1e-14);
    assert!(sys.input_mass()[(0, wx)].abs() < 1e-300);
    // The pin carries the whole weight: m g up on the bar, nothing fore-aft.
    let (_, forces) = asm.static_state(9.81).unwrap();
    assert!(rel(forces[0].z, m * 9.81) < 1e-12, "{:?}", forces[0]);
    assert!(forces[0].x.abs() < 1e-9);
}

#[test]
fn weld_reproduces_the_merged_rigid_body() {
    // Body A at the origin, B with its centre of gravity at (dx, dz) from A's:
    // welded, they are one body of mass mA + mB with its centre of gravity at
    // the mass-weighted mean and the parallel-axis inertia.
    let (ma, ja, mb, jb, dx, dz) = (30.0, 2.0, 10.0, 0.5, 0.8, -0.3);
    let springs = [
        ((-0.6, 0.1), Axis::Z, 2.0e4, 150.0),
        ((0.9, -0.2), Axis::Z, 3.0e4, 90.0),
        ((0.2, 0.4), Axis::X, 1.5e4, 40.0),
    ];
    let mut split = Model::new("welded");
    split
        .bodies
        .push(Body::new("a", ma, &[Dof::X, Dof::Z]).with_pitch(ja));
    split
        .bodies
        .push(Body::new("b", mb, &[Dof::X, Dof::Z]).with_pitch(jb));
    split.bases.push(Base::new("ground"));
    split
        .joints
        .push(Joint::weld("w", Endpoint::at("a", dx, dz), "b"));
    let m = ma + mb;
    let (cx_, cz_) = (mb * dx / m, mb * dz / m);
    let j = ja + jb + ma * (cx_ * cx_ + cz_ * cz_) + mb * ((dx - cx_).powi(2) + (dz - cz_).powi(2));
    let mut merged = Model::new("merged");
    merged
        .bodies
        .push(Body::new("ab", m, &[Dof::X, Dof::Z]).with_pitch(j));
    merged.bases.push(Base::new("ground"));
    for (i, ((x, z), axis, k, c)) in springs.into_iter().enumerate() {
        // Springs 0 and 2 on A, spring 1 on B (lever arm from B's centre of gravity).
        let (body, ox, oz) = if i == 1 {
            ("b", x - dx, z - dz)
        } else {
            ("a", x, z)
        };
        split.elements.push(
            Element::spring_damper(
                &format!("s{i}"),
                "ground",
                Endpoint::at(body, ox, oz),
                Coefficients { k, c },
            )
            .along(axis),
        );
        merged.elements.push(
            Element::spring_damper(
                &format!("s{i}"),
                "ground",
                Endpoint::at("ab", x - cx_, z - cz_),
                Coefficients { k, c },
            )
            .along(axis),
        );
    }
    let a = split.assembly().unwrap();
    let b = merged.assembly().unwrap();
    assert_eq!(a.system().n_dofs(), 3);
    let eig = |s: &wbv_mdof::System| {
        let l = s.mass().clone().cholesky().unwrap().l();
        let li = l.try_inverse().unwrap();
        let mut e: Vec<f64> = (&li * s.stiffness() * li.transpose())
            .symmetric_eigen()
            .eigenvalues
            .iter()
            .copied()
            .collect();
        e.sort_by(f64::total_cmp);
        e
    };
    for (x, y) in eig(a.system()).iter().zip(eig(b.system())) {
        assert!(rel(*x, y) < 1e-12, "{x} vs {y}");
    }
    // The same point (B's centre of gravity) moves alike in both at every frequency.
    let input = a.system().base_index("ground.z").unwrap();
    let [_, pz_a] = a.point_motion(&"b".into()).unwrap();
    let [_, pz_b] = b
        .point_motion(&Endpoint::at("ab", dx - cx_, dz - cz_))
        .unwrap();
    for f in [0.3, 2.0, 6.0, 30.0] {
        let w = 2.0 * std::f64::consts::PI * f;
        let (_, qa) = harmonic(&a, w, input);
        let (_, qb) = harmonic(&b, w, input);
        let ya = pz_a.harmonic(w, qa.as_slice(), input);
        let yb = pz_b.harmonic(w, qb.as_slice(), input);
        assert!(
            (ya - yb).norm() < 1e-12 * yb.norm().max(1e-3),
            "f {f}: {ya} vs {yb}"
        );
    }
}

#[test]
fn redundant_and_conflicting_joints_are_refused_by_name() {
    let mut m = pendulum(0.3);
    m.joints
        .push(Joint::pin("again", "pivot", Endpoint::at("bar", 0.0, 0.3)));
    let e = m.assemble().unwrap_err();
    assert!(
        matches!(&e, Error::RedundantJoint { joint, with, .. } if joint == "again" && with == &["hinge"]),
        "{e}"
    );
    let mut m = pendulum(0.3);
    m.joints
        .push(Joint::pin("other", "wall", Endpoint::at("bar", 0.0, 0.3)));
    let e = m.assemble().unwrap_err();
    assert!(
        matches!(&e, Error::ConflictingJoint { joint, with, .. } if joint == "other" && with == &["hinge"]),
        "{e}"
    );
    assert!(e.to_string().contains("`other`") && e.to_string().contains("hinge"));
}

#[test]
fn joints_round_trip_through_json() {
    let m = inclined_slider(30.0, 0.0);
    let text = m.to_json();
    assert!(text.contains("\"kind\": \"slider\""));
    assert_eq!(Model::from_json(&text).unwrap(), m);
    let bad = text.replace("\"kind\": \"slider\"", "\"kind\": \"pin\"");
    let e = Model::from_json(&bad).unwrap().assemble().unwrap_err();
    assert!(matches!(e, Error::BadJoint { .. }), "{e}");
}

// --- Random constrained trees -------------------------------------------------

/// For body i ≥ 1: parent index, joint kind (0 pin, 1 slider, 2 weld),
/// lever arm on the parent, lever arm on the child, slider angle.
type JointSpec = (usize, u8, (f64, f64), (f64, f64), f64);

/// A spring to ground: lever arm, axis x?, k, c.
type SpringSpec = ((f64, f64), bool, f64, f64);

#[derive(Debug, Clone)]
struct TreeSpec {
    bodies: Vec<(f64, f64)>,
    joints: Vec<JointSpec>,
    /// Springs to ground per body.
    springs: Vec<Vec<SpringSpec>>,
}

fn tree_spec() -> impl Strategy<Value = TreeSpec> {
    (2usize..5).prop_flat_map(|n| {
        let bodies = prop::collection::vec((1.0..50.0f64, 0.1..5.0f64), n);
        let arm = || (-0.8..0.8f64, -0.8..0.8f64);
        let joints =
            prop::collection::vec((0usize..100, 0u8..3, arm(), arm(), -70.0..70.0f64), n - 1);
        let spring = (arm(), any::<bool>(), 1.0e3..1.0e5f64, 0.0..200.0f64);
        let springs = prop::collection::vec(prop::collection::vec(spring, 3), n);
        (bodies, joints, springs).prop_map(|(bodies, joints, springs)| TreeSpec {
            joints: joints
                .into_iter()
                .enumerate()
                .map(|(i, (p, k, a, b, ang))| (p % (i + 1), k, a, b, ang))
                .collect(),
            bodies,
            springs,
        })
    })
}

fn tree_model(spec: &TreeSpec) -> Model {
    let mut m = Model::new("tree");
    m.bases.push(Base::new("ground"));
    for (i, &(mass, j)) in spec.bodies.iter().enumerate() {
        m.bodies
            .push(Body::new(&format!("b{i}"), mass, &[Dof::X, Dof::Z]).with_pitch(j));
        for (s, &((x, z), along_x, k, c)) in spec.springs[i].iter().enumerate() {
            // One spring of each body along x, the others along z, so every body is held.
            let _ = along_x;
            let axis = if s == 0 { Axis::X } else { Axis::Z };
            let (x, z) = if s == 2 { (x + 1.0, z) } else { (x, z) };
            m.elements.push(
                Element::spring_damper(
                    &format!("k{i}_{s}"),
                    "ground",
                    Endpoint::at(&format!("b{i}"), x, z),
                    Coefficients { k, c },
                )
                .along(axis),
            );
        }
    }
    for (i, &(parent, kind, pa, ca, ang)) in spec.joints.iter().enumerate() {
        let child = i + 1;
        let a = Endpoint::at(&format!("b{parent}"), pa.0, pa.1);
        let b = Endpoint::at(&format!("b{child}"), ca.0, ca.1);
        let name = format!("j{child}");
        m.joints.push(match kind {
            0 => Joint::pin(&name, a, b),
            1 => Joint::slider(
                &name,
                a,
                b,
                SliderAxis {
                    axis: Axis::Z,
                    angle_deg: ang,
                    frame: JointFrame::Model,
                },
            ),
            _ => Joint::weld(&name, a, b),
        });
    }
    m
}

/// Complex displacement (x, z) and rotation of a point at (ox, oz) on body `i`.
fn point(q: &DVector<C>, i: usize, ox: f64, oz: f64) -> (C, C, C) {
    let (x, z, th) = (q[3 * i], q[3 * i + 1], q[3 * i + 2]);
    (x - th * oz, z + th * ox, th)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn reduced_trees_equal_stiff_penalty_models_and_balance_every_body(spec in tree_spec()) {
        let model = tree_model(&spec);
        let asm = model.assembly().unwrap();
        let sys = asm.system();
        let input = sys.base_index("ground.z").unwrap();
        let n = asm.full_dof_labels().len();
        // Labels are b0.x, b0.z, b0.pitch, b1.x, ...
        prop_assert_eq!(n, 3 * spec.bodies.len());
        let g = asm.constraint_matrix().clone();
        let h = asm.constraint_input();
        let k_ref = asm.full_stiffness().amax();
        let w = 2.0 * std::f64::consts::PI * 3.0;
        let s = C::new(0.0, w);
        let (q_red, qr) = harmonic(&asm, w, input);

        // Penalty model: K + κ GᵀG, Kb + κ GᵀH; the error falls as 1/κ.
        let mut errors = Vec::new();
        for kappa in [1e2, 1e4, 1e6] {
            let kk = kappa * k_ref;
            let kp = asm.full_stiffness() + kk * g.transpose() * &g;
            let kbp = asm.full_input_stiffness() + kk * g.transpose() * &h;
            let d = cx(&kp) + cx(asm.full_damping()) * s + cx(asm.full_mass()) * (s * s);
            let r = cx(&kbp) + cx(asm.full_input_damping()) * s;
            let q_pen = d.lu().solve(&r.column(input).clone_owned()).unwrap();
            errors.push((&q_pen - &q_red).norm() / q_red.norm());
        }
        prop_assert!(errors[2] < 1e-4, "penalty errors {:?}", errors);
        prop_assert!(errors[2] < 0.05 * errors[0] || errors[0] < 1e-9, "no convergence {:?}", errors);

        // Newton–Euler for every body: m a = Σ element forces + Σ joint forces.
        let mut force = vec![[C::new(0.0, 0.0); 3]; spec.bodies.len()];
        let u = C::new(1.0, 0.0); // ground.z motion; ground.x not driven
        for el in &model.elements {
            let Endpoint::Point(p) = &el.between[1] else { unreachable!() };
            let i: usize = p.body[1..].parse().unwrap();
            let (e_x, e_z) = el.direction();
            let (px, pz, _) = point(&q_red, i, p.x, p.z);
            let elong = px * e_x + pz * e_z - u * e_z;
            let f = -elong * C::new(el.k, w * el.c);
            let (fx, fz) = (f * e_x, f * e_z);
            force[i][0] += fx;
            force[i][1] += fz;
            force[i][2] += fz * p.x - fx * p.z;
        }
        for (jn, joint) in model.joints.iter().enumerate() {
            let fx = asm.output(&format!("{}.force.x", joint.name)).unwrap().harmonic(w, qr.as_slice(), input);
            let fz = asm.output(&format!("{}.force.z", joint.name)).unwrap().harmonic(w, qr.as_slice(), input);
            let mo = asm.output(&format!("{}.moment", joint.name)).unwrap().harmonic(w, qr.as_slice(), input);
            for (end, sign) in joint.between.iter().zip([-1.0, 1.0]) {
                let i: usize = end.target()[1..].parse().unwrap();
                let (ox, oz) = end.offset();
                force[i][0] += fx * sign;
                force[i][1] += fz * sign;
                force[i][2] += (fz * ox - fx * oz + mo) * sign;
            }
            let _ = jn;
        }
        let scale = k_ref * q_red.norm();
        for (i, &(mass, inertia)) in spec.bodies.iter().enumerate() {
            let acc = -w * w;
            let inertial = [
                q_red[3 * i] * acc * mass,
                q_red[3 * i + 1] * acc * mass,
                q_red[3 * i + 2] * acc * inertia,
            ];
            for a in 0..3 {
                let res = (inertial[a] - force[i][a]).norm();
                prop_assert!(res <= 1e-9 * scale, "body {} axis {}: residual {:e} of {:e}", i, a, res, scale);
            }
        }
    }
}
