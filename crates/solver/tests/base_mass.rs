//! The inertia that joints tie rigidly to a base (`Mbb`, and `Mb` where the
//! reduced coordinates couple to it) in the apparent mass, the impedance and
//! the time-domain base force, against closed forms derived by hand and a
//! penalty model in which each weld is a stiff spring.

use std::f64::consts::PI;

use wbv_mdof::{Axis, Base, Body, Coefficients, Dof, Element, Endpoint, Joint, Model, SliderAxis};
use wbv_solver::{BaseMotion, BaseSeries, Complex, FrequencyResponse, simulate};

type C64 = Complex<f64>;

const FREQS: [f64; 9] = [0.0, 0.3, 1.0, 2.7, 5.0, 8.1, 11.0, 23.0, 60.0];

/// A mass on a spring–damper: `(k + iωc) / (k − mω² + iωc)`.
fn sdof(m: f64, k: f64, c: f64, w: f64) -> C64 {
    C64::new(k, w * c) / C64::new(k - m * w * w, w * c)
}

/// The apparent mass at `input` on both kernels (the system's own and the
/// direct solve) against `want(ω)`, relatively to 1e-9; the impedance
/// against `iω` times it.
fn check(model: &Model, input: &str, want: impl Fn(f64) -> C64) {
    let sys = model.assemble().unwrap();
    for frf in [
        FrequencyResponse::new(&sys).unwrap(),
        FrequencyResponse::direct(&sys).unwrap(),
    ] {
        let am = frf.apparent_mass(input, &FREQS).unwrap();
        let z = frf.impedance(input, &FREQS).unwrap();
        for ((&f, got), z) in FREQS.iter().zip(&am).zip(&z) {
            let w = 2.0 * PI * f;
            let want = want(w);
            let e = (got - want).norm() / want.norm();
            assert!(
                e < 1e-9,
                "{} {input} at {f} Hz: {got} vs {want}",
                model.name
            );
            let zw = want * C64::new(0.0, w);
            assert!(
                (z - zw).norm() <= 1e-9 * zw.norm().max(1e-300),
                "{z} vs {zw}"
            );
        }
    }
}

/// A body on a vertical spring–damper from the seat, held fore-aft to the
/// seat by a slider along z.
fn slider_carried(m: f64, k: f64, c: f64) -> Model {
    let mut model = Model::new("slider-carried body");
    model.bodies.push(Body::new("body", m, &[Dof::X, Dof::Z]));
    model.bases.push(Base::new("seat"));
    model.elements.push(Element::spring_damper(
        "cushion",
        "body",
        "seat",
        Coefficients { k, c },
    ));
    model
        .joints
        .push(Joint::slider("rail", "seat", "body", SliderAxis::default()));
    model
}

/// A frame (x, z, pitch) welded to the seat carrying a mass on a vertical
/// spring–damper at a lever arm; `penalty` replaces the weld by springs of
/// that stiffness (z and x at the frame's centre, and z at 0.5 m fore-aft to
/// hold its pitch).
fn welded_frame(mw: f64, m: f64, k: f64, c: f64, penalty: Option<f64>) -> Model {
    let mut model = Model::new("welded frame");
    model
        .bodies
        .push(Body::new("frame", mw, &[Dof::X, Dof::Z]).with_pitch(1.3));
    model.bodies.push(Body::new("mass", m, &[Dof::Z]));
    model.bases.push(Base::new("seat"));
    model.elements.push(Element::spring_damper(
        "mount",
        "mass",
        Endpoint::at("frame", 0.2, 0.1),
        Coefficients { k, c },
    ));
    match penalty {
        None => model.joints.push(Joint::weld("bolts", "seat", "frame")),
        Some(kappa) => {
            let stiff = Coefficients { k: kappa, c: 0.0 };
            model.elements.extend([
                Element::spring_damper("bolt_z", "frame", "seat", stiff),
                Element::spring_damper("bolt_x", "frame", "seat", stiff).along(Axis::X),
                Element::spring_damper("bolt_p", Endpoint::at("frame", 0.5, 0.0), "seat", stiff),
            ]);
        }
    }
    model
}

/// A body on a spring–damper along a line inclined by α from vertical, held
/// on the line by a slider from the floor; its DoF axes turned by `incline`.
fn inclined(m: f64, k: f64, c: f64, alpha: f64, incline: f64) -> Model {
    let mut model = Model::new("inclined slider");
    let mut body = Body::new("body", m, &[Dof::X, Dof::Z]);
    body.incline_deg = incline;
    model.bodies.push(body);
    model.bases.push(Base::new("floor"));
    model.elements.push(
        Element::spring_damper("line_spring", "floor", "body", Coefficients { k, c }).tilted(alpha),
    );
    model.joints.push(Joint::slider(
        "line",
        "floor",
        "body",
        SliderAxis {
            axis: Axis::Z,
            angle_deg: alpha,
            ..SliderAxis::default()
        },
    ));
    model
}

/// A bar (x, z, pitch; mass m, inertia J) pinned at L above its centre of
/// gravity to a pivot base, a fore-aft spring–damper from a wall base to its
/// centre of gravity.
fn pinned_bar(m: f64, j: f64, l: f64, k: f64, c: f64) -> Model {
    let mut model = Model::new("pinned bar");
    model
        .bodies
        .push(Body::new("bar", m, &[Dof::X, Dof::Z]).with_pitch(j));
    model.bases.push(Base::new("pivot"));
    model.bases.push(Base::new("wall"));
    model.elements.push(
        Element::spring_damper("spring", "wall", "bar", Coefficients { k, c }).along(Axis::X),
    );
    model
        .joints
        .push(Joint::pin("hinge", "pivot", Endpoint::at("bar", 0.0, l)));
    model
}

/// The pinned bar's apparent mass at `pivot.x`. With y = L θ + u the centre
/// of gravity's x (wall held): T = ½ m y'² + ½ (J/L²)(y' − u')², V = ½ k y²,
/// so (k + iωc − ω²(m + j)) Y = −ω² j U with j = J/L², and the pivot force
/// F = ∂T/∂u' differentiated = −j (y'' − u''): F / (−ω² U) = j (1 − Y/U) =
/// j (k + iωc − ω² m) / (k + iωc − ω² (m + j)).
fn pinned_bar_closed_form(m: f64, jj: f64, l: f64, k: f64, c: f64, w: f64) -> C64 {
    let j = jj / (l * l);
    j * C64::new(k - w * w * m, w * c) / C64::new(k - w * w * (m + j), w * c)
}

#[test]
fn a_body_held_to_the_seat_adds_its_mass_at_every_frequency() {
    let (m, k, c) = (54.0, 6.0e4, 900.0);
    let model = slider_carried(m, k, c);
    // Fore-aft the slider carries the body rigidly: its mass, whatever ω.
    check(&model, "seat.x", |_| C64::new(m, 0.0));
    check(&model, "seat.z", |w| m * sdof(m, k, c, w));
    // Held by the pin, the bar moves vertically with the pivot.
    let bar = pinned_bar(12.0, 0.7, 0.45, 3.0e4, 150.0);
    check(&bar, "pivot.z", |_| C64::new(12.0, 0.0));
}

#[test]
fn a_mass_on_a_spring_on_a_welded_frame_equals_its_closed_form() {
    // Frame welded to the seat: m_w + m (k + iωc) / (k − ω² m + iωc) along z,
    // m_w fore-aft (the mass has no x DoF); undamped m_w + m k / (k − ω² m)
    // (resonance at 4.50 Hz, off the grid).
    let (mw, m) = (23.0, 9.0);
    for (k, c) in [(7.2e3, 0.0), (7.2e3, 85.0), (4.0e5, 1.2e3)] {
        let model = welded_frame(mw, m, k, c, None);
        check(&model, "seat.z", |w| mw + m * sdof(m, k, c, w));
        check(&model, "seat.x", |_| C64::new(mw, 0.0));
    }
}

#[test]
fn an_inclined_slider_driven_vertically_equals_its_closed_form() {
    // Across the line the body moves rigidly with the floor, (−sin α) per unit
    // u_z along (cos α, −sin α): the across force m sin α ω²·(…) gives m sin²α
    // along z. Along the line the spring–damper carries it, cos α u_z at its
    // foot: m cos²α (k + iωc) / (k − mω² + iωc). The body's axes turned or not
    // (its master x couples to the floor through Mb when they are not).
    let (m, k, c) = (80.0, 9.5e5, 2.0e2);
    for (alpha, incline) in [(60.0_f64, 0.0), (60.0, 60.0), (25.0, 0.0), (35.0, 35.0)] {
        let (s, co) = alpha.to_radians().sin_cos();
        let model = inclined(m, k, c, alpha, incline);
        check(&model, "floor.z", |w| {
            m * s * s + m * co * co * sdof(m, k, c, w)
        });
    }
}

#[test]
fn a_pinned_bar_driven_fore_aft_equals_its_closed_form() {
    let (m, j, l, k, c) = (12.0, 0.7, 0.45, 3.0e4, 150.0);
    let model = pinned_bar(m, j, l, k, c);
    assert!(model.assemble().unwrap().input_mass().amax() > 0.0);
    check(&model, "pivot.x", |w| {
        pinned_bar_closed_form(m, j, l, k, c, w)
    });
}

#[test]
fn the_penalty_model_converges_to_the_weld() {
    // The weld as three springs of stiffness κ: the apparent mass differs from
    // the welded model's by O(ω² m_w / κ) (the frame's own resonance on the
    // springs, 105 Hz at κ = 1e7 N/m, gives 1.1 % at 11 Hz), so each decade
    // of κ takes a decade off the difference.
    let (mw, m, k, c) = (23.0, 9.0, 7.2e3, 85.0);
    let freqs = [0.7, 2.7, 4.5, 11.0];
    let joint = welded_frame(mw, m, k, c, None).assemble().unwrap();
    let want = FrequencyResponse::new(&joint)
        .unwrap()
        .apparent_mass("seat", &freqs)
        .unwrap();
    let mut errors = Vec::new();
    for kappa in [1e7, 1e8, 1e9, 1e10] {
        let sys = welded_frame(mw, m, k, c, Some(kappa)).assemble().unwrap();
        let got = FrequencyResponse::direct(&sys)
            .unwrap()
            .apparent_mass("seat", &freqs)
            .unwrap();
        let e = got
            .iter()
            .zip(&want)
            .map(|(g, w)| (g - w).norm() / w.norm())
            .fold(0.0, f64::max);
        errors.push(e);
    }
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((8.0..12.5).contains(&ratio), "{errors:?}");
    }
    assert!(errors[0] < 2e-2 && errors[3] < 2e-5, "{errors:?}");
}

/// The steady-state base force of a sine of acceleration amplitude 1 m/s² at
/// `f` Hz (given as acceleration, and as displacement and velocity) against
/// `Im(AM e^{iωt})` from the apparent mass, over the record's last second.
fn time_force_matches_frf(model: &Model, input: &str, f: f64) {
    let sys = model.assemble().unwrap();
    let w = 2.0 * PI * f;
    let am = FrequencyResponse::new(&sys)
        .unwrap()
        .apparent_mass(input, &[f])
        .unwrap()[0];
    let dt = 2.0e-4;
    let len = 20_000;
    let t: Vec<f64> = (0..len).map(|k| k as f64 * dt).collect();
    let a: Vec<f64> = t.iter().map(|t| (w * t).sin()).collect();
    let u: Vec<f64> = t.iter().map(|t| -(w * t).sin() / (w * w)).collect();
    let v: Vec<f64> = t.iter().map(|t| -(w * t).cos() / w).collect();
    let outputs: [&str; 0] = [];
    let by_acceleration = simulate(
        &sys,
        &BaseMotion::Acceleration {
            base: input,
            samples: &a,
        },
        dt,
        &outputs,
    )
    .unwrap();
    let by_displacement = simulate(
        &sys,
        &BaseMotion::Displacement(vec![BaseSeries::new(input, u, v)]),
        dt,
        &outputs,
    )
    .unwrap();
    for (how, h) in [
        ("acceleration", by_acceleration),
        ("displacement", by_displacement),
    ] {
        let force = h.base_force_of(input).unwrap();
        let worst = (len - 5000..len)
            .map(|k| (force[k] - (am * C64::new(0.0, w * t[k]).exp()).im).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 1e-5 * am.norm(),
            "{} {input} by {how}: {worst:e} of |AM| = {}",
            model.name,
            am.norm()
        );
    }
}

#[test]
fn the_time_domain_base_force_equals_the_frf_on_a_sine() {
    time_force_matches_frf(&welded_frame(23.0, 9.0, 7.2e3, 85.0, None), "seat", 3.0);
    time_force_matches_frf(&slider_carried(54.0, 6.0e4, 900.0), "seat.x", 3.0);
    time_force_matches_frf(&pinned_bar(12.0, 0.7, 0.45, 3.0e4, 150.0), "pivot.x", 3.0);
}
