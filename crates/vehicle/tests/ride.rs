//! Ride runs: time responses against closed forms, and the qualitative
//! findings of the speed-hump thesis.

use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

use wbv_mdof::Model;
use wbv_solver::{BaseMotion, BaseSeries, Complex, simulate};
use wbv_vehicle::{
    Axle, Error, Frame, Occupant, QuarterCar, RandomRoad, Ride, Road, RoadClass, Seat, SeatedMass,
    SpringDamper, SprungBody, Vehicle, sweep_road_classes, sweep_speeds,
};

const SEED: u64 = 8608;

fn root(rel: &str) -> String {
    format!("{}/../../{rel}", env!("CARGO_MANIFEST_DIR"))
}

fn bus() -> Vehicle {
    Vehicle::from_json(&std::fs::read_to_string(root("fixtures/vehicles/bus_6dof.json")).unwrap())
        .unwrap()
}

/// Undamped quarter car, road step of 1 cm after the first sample. Closed
/// form: with λ the roots of m_s m_u λ² − (k_s m_u + (k_s + k_t) m_s) λ + k_s k_t = 0
/// and modes φ_r = (k_s, k_s − λ_r m_s), the unit-step response is
/// s(t) = Σ_r a_r φ_r (1 − cos ω_r t), a_r = φ_rᵀ M 1 / φ_rᵀ M φ_r. The sampled
/// input rises linearly over the first step (first-order hold), so the exact
/// response to it is (S(t) − S(t − dt)) / dt with S(t) = ∫ s = Σ a_r φ_r (t −
/// sin(ω_r t)/ω_r). Tolerance 1e-9 m on a 1e-2 m step (the discretization is
/// exact for piecewise-linear inputs; round-off over 4000 steps remains).
#[test]
fn quarter_car_step_response_matches_closed_form() {
    let q = QuarterCar {
        sprung_mass: 400.0,
        unsprung_mass: 40.0,
        suspension: SpringDamper { k: 20000.0, c: 0.0 },
        tyre: SpringDamper {
            k: 180000.0,
            c: 0.0,
        },
    };
    let sys = q.model().unwrap().assemble().unwrap();
    let (ms, mu, ks, kt): (f64, f64, f64, f64) = (400.0, 40.0, 20000.0, 180000.0);
    let (qa, qb, qc) = (ms * mu, -(ks * mu + (ks + kt) * ms), ks * kt);
    let disc = (qb * qb - 4.0 * qa * qc).sqrt();
    let lams = [(-qb - disc) / (2.0 * qa), (-qb + disc) / (2.0 * qa)];
    let modes: Vec<(f64, [f64; 2], f64)> = lams
        .iter()
        .map(|&l| {
            let phi = [ks, ks - l * ms];
            let a = (ms * phi[0] + mu * phi[1]) / (ms * phi[0] * phi[0] + mu * phi[1] * phi[1]);
            (l.sqrt(), phi, a)
        })
        .collect();
    let big_s = |t: f64, dof: usize| -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        modes
            .iter()
            .map(|(w, phi, a)| a * phi[dof] * (t - (w * t).sin() / w))
            .sum()
    };
    let (dt, n, h) = (1e-3, 4000, 0.01);
    let u: Vec<f64> = (0..n).map(|i| if i == 0 { 0.0 } else { h }).collect();
    let ud = vec![0.0; n];
    let motion = BaseMotion::Displacement(vec![BaseSeries::new("road", u, ud)]);
    let th = simulate(&sys, &motion, dt, &["body.z", "axle.z"]).unwrap();
    for (k, dof) in [(0, 0), (1, 1)] {
        for i in 0..n {
            let t = i as f64 * dt;
            let want = h * (big_s(t, dof) - big_s(t - dt, dof)) / dt;
            let got = th.displacement[k][i];
            assert!(
                (got - want).abs() < 1e-9,
                "dof {dof} at {t}: {got} vs {want}"
            );
        }
    }
}

/// Damped quarter car under a 2 Hz sine road: after the transient (8 s,
/// slowest decay time ≈ 0.5 s), the body acceleration amplitude equals
/// ω² |Z_s/Z_r| |U| of the closed-form FRF. Tolerance 1e-4: the first-order
/// hold of the 1 kHz samples errs by about (ω dt)²/12 ≈ 1e-5.
#[test]
fn quarter_car_sine_steady_state_matches_frf() {
    let q = QuarterCar {
        sprung_mass: 400.0,
        unsprung_mass: 40.0,
        suspension: SpringDamper {
            k: 20000.0,
            c: 1500.0,
        },
        tyre: SpringDamper {
            k: 180000.0,
            c: 100.0,
        },
    };
    let sys = q.model().unwrap().assemble().unwrap();
    let (f, dt, n, amp) = (2.0, 1e-3, 10_000, 0.01);
    let w = 2.0 * PI * f;
    let u: Vec<f64> = (0..n).map(|i| amp * (w * i as f64 * dt).sin()).collect();
    let ud: Vec<f64> = (0..n)
        .map(|i| amp * w * (w * i as f64 * dt).cos())
        .collect();
    let motion = BaseMotion::Displacement(vec![BaseSeries::new("road", u, ud)]);
    let th = simulate(&sys, &motion, dt, &["body.z"]).unwrap();
    let acc = &th.acceleration[0];
    let peak = acc[8000..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let kss = Complex::new(q.suspension.k, w * q.suspension.c);
    let ktt = Complex::new(q.tyre.k, w * q.tyre.c);
    let a11 = kss - w * w * q.sprung_mass;
    let a22 = kss + ktt - w * w * q.unsprung_mass;
    let t = kss * ktt / (a11 * a22 - kss * kss);
    let want = w * w * t.norm() * amp;
    // The sampled peak lies within (ω dt)²/2 ≈ 8e-5 of the true crest.
    assert!((peak / want - 1.0).abs() < 1e-4, "{peak} vs {want}");
}

/// A fore-aft symmetric half car with identical road inputs at both wheels
/// (zero wheelbase delay) does not pitch in the time domain either.
#[test]
fn symmetric_half_car_equal_inputs_zero_delay_no_pitch() {
    let axle = |x: f64| Axle {
        x,
        mass: 60.0,
        suspension: SpringDamper {
            k: 30000.0,
            c: 2000.0,
        },
        tyre: SpringDamper {
            k: 200000.0,
            c: 50.0,
        },
    };
    let v = Vehicle {
        name: "symmetric".into(),
        source: String::new(),
        notes: String::new(),
        body: SprungBody {
            mass: 1200.0,
            pitch_inertia: 1500.0,
        },
        front_axle: axle(1.3),
        rear_axle: axle(-1.3),
        seats: vec![],
    };
    let sys = v.model().unwrap().assemble().unwrap();
    let road = Road::seed_rounded_hump().profile().unwrap();
    let w = road.wheel_inputs(5.0, 0.0, 3000, 1000.0);
    let motion = BaseMotion::Displacement(vec![
        BaseSeries::new(
            "front_road",
            w.front_displacement.clone(),
            w.front_velocity.clone(),
        ),
        BaseSeries::new("rear_road", w.front_displacement, w.front_velocity),
    ]);
    let th = simulate(&sys, &motion, 1e-3, &["body.z", "body.pitch"]).unwrap();
    let zmax = th.acceleration[0]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let pmax = th.acceleration[1]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(zmax > 1.0);
    // rad/s² against m/s² of a 1.3 m lever: round-off only.
    assert!(pmax < 1e-10 * zmax, "pitch {pmax} vs bounce {zmax}");
}

/// The speed-hump thesis §3.4: over the rounded hump the rear-overhang passenger (x =
/// −4.23 m) takes a higher S_ed than the mid-bus passenger (x = −0.10 m) at
/// every speed from 10 to 50 km/h.
#[test]
fn rear_overhang_passenger_gets_higher_sed_at_every_speed_over_rounded_hump() {
    let ride = Ride::new(bus(), Road::seed_rounded_hump())
        .prepare()
        .unwrap();
    let speeds: Vec<f64> = (0..9).map(|i| 10.0 + 5.0 * i as f64).collect();
    let rows = sweep_speeds(&ride, &speeds, |_, _| {}).unwrap();
    assert_eq!(rows.len(), 18);
    for pair in rows.chunks(2) {
        let (p1, p2) = (&pair[0], &pair[1]);
        assert_eq!(
            (p1.seat.as_str(), p2.seat.as_str()),
            ("passenger1", "passenger2")
        );
        assert!(
            p2.s_ed > p1.s_ed && p2.a_w > p1.a_w,
            "{} km/h: passenger2 {} MPa vs passenger1 {} MPa",
            p1.speed_kmh,
            p2.s_ed,
            p1.s_ed
        );
    }
}

/// The speed-hump thesis §3.5 with the seat as a translational joint: the
/// passenger moves with the bus across the seat line, so inclining the seats
/// 0° → 60° lowers the vertical (vehicle z) weighted acceleration only a
/// little, through the seat spring that now carries cos α of the input, and
/// adds a fore-aft part `sin α s̈` (rounded hump, 10 km/h).
#[test]
fn seat_inclination_lowers_the_vertical_dose() {
    let mut last: Option<Vec<(f64, f64)>> = None;
    for incline in [0.0, 15.0, 30.0, 45.0, 60.0] {
        let v = bus().with_seat_incline(incline);
        let mut ride = Ride::new(v, Road::seed_rounded_hump());
        ride.frame = Frame::Vehicle;
        let veh = ride.prepare().unwrap().run(10.0).unwrap();
        let now: Vec<(f64, f64)> = veh.iter().map(|a| (a.a_w, a.a_w_x)).collect();
        if let Some(prev) = &last {
            for (p, n) in prev.iter().zip(&now) {
                assert!(n.0 < p.0, "{incline}°: vertical a_w {} !< {}", n.0, p.0);
                assert!(
                    n.0 > 0.9 * p.0,
                    "{incline}°: vertical a_w {} fell by > 10 %",
                    n.0
                );
                assert!(n.1 > 0.0, "{incline}°: no fore-aft motion");
            }
        }
        last = Some(now);
    }
}

#[test]
fn sweep_reports_progress_and_keeps_speed_order() {
    let ride = Ride::new(bus(), Road::seed_flat_platform())
        .prepare()
        .unwrap();
    let speeds = [30.0, 10.0, 20.0];
    let calls = AtomicUsize::new(0);
    let max_done = AtomicUsize::new(0);
    let rows = sweep_speeds(&ride, &speeds, |done, total| {
        assert_eq!(total, 3);
        calls.fetch_add(1, Ordering::Relaxed);
        max_done.fetch_max(done, Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 3);
    assert_eq!(max_done.load(Ordering::Relaxed), 3);
    let order: Vec<f64> = rows.iter().map(|r| r.speed_kmh).collect();
    assert_eq!(order, [30.0, 30.0, 10.0, 10.0, 20.0, 20.0]);
    assert!(rows.iter().all(|r| r.road == "flat-platform"));
    let json = serde_json::to_string(&rows[0]).unwrap();
    for key in [
        "\"seat\"",
        "\"speed_kmh\"",
        "\"a_w\"",
        "\"vdv\"",
        "\"s_ed\"",
    ] {
        assert!(json.contains(key), "{json}");
    }
    assert!(matches!(ride.run(-5.0), Err(Error::BadValue(_))));
}

/// The model is linear and ISO 8608 classes one step apart, with the same
/// seed, differ in height by exactly √4 = 2: a_w and VDV double from class to
/// class (1e-9 relative; both metrics are homogeneous of degree one).
#[test]
fn road_class_sweep_scales_linear_metrics_by_two_per_class() {
    let ride = Ride::new(bus(), Road::Iso8608(RandomRoad::new(RoadClass::A, SEED)));
    let classes = [RoadClass::B, RoadClass::C, RoadClass::D];
    let rows = sweep_road_classes(&ride, &classes, SEED, 40.0, |_, _| {}).unwrap();
    assert_eq!(rows.len(), 6);
    for i in 0..4 {
        let (a, b) = (&rows[i], &rows[i + 2]);
        assert_eq!(a.seat, b.seat);
        assert!((b.a_w / a.a_w - 2.0).abs() < 1e-9, "{} vs {}", b.a_w, a.a_w);
        assert!((b.vdv / a.vdv - 2.0).abs() < 1e-9);
    }
    assert_eq!(rows[0].road, format!("iso8608:B:{SEED}"));
    // The same run twice gives the same numbers.
    let again = sweep_road_classes(&ride, &classes[..1], SEED, 40.0, |_, _| {}).unwrap();
    assert_eq!(again[..], rows[..2]);
}

/// A multi-DoF human mounted on a seat point: its bodies and elements carry
/// the seat prefix, every independent base of it is fixed to the seat point,
/// and the ride reports the seat-point motion (an empty seat at the same x
/// gives the same point motion when the occupant is light).
#[test]
fn human_model_occupant_mounts_on_the_seat_point() {
    let human = Model::from_json(
        &std::fs::read_to_string(root("fixtures/models/wei_2000_table_2_1.json")).unwrap(),
    )
    .unwrap();
    let v = bus().with_occupant_on_every_seat(&Occupant::Model(human.clone()));
    let model = v.model().unwrap();
    let sys = model.assemble().unwrap();
    assert_eq!(sys.n_bases(), 2, "{:?}", sys.base_labels());
    for b in &human.bodies {
        assert!(sys.dof_index(&format!("passenger2.{}.z", b.name)).is_some());
    }
    let rows = Ride::new(v.with_seat_incline(20.0), Road::seed_rounded_hump())
        .prepare()
        .unwrap()
        .run(20.0)
        .unwrap();
    assert!(
        rows.iter()
            .all(|r| r.s_ed > 0.0 && r.a_w_x > 0.0 && (r.incline_deg - 20.0).abs() < 1e-12)
    );

    // A 1 g occupant barely loads the bus: the seat-point history equals the
    // empty seat's within 1e-4 relative.
    let mut light = Model::new("light");
    light
        .bodies
        .push(wbv_mdof::Body::new("m", 1e-3, &[wbv_mdof::Dof::Z]));
    light.bases.push(wbv_mdof::Base::new("seat"));
    light.elements.push(wbv_mdof::Element::spring_damper(
        "k",
        "m",
        "seat",
        wbv_mdof::Coefficients { k: 100.0, c: 1.0 },
    ));
    let mut empty = bus();
    for s in &mut empty.seats {
        s.occupant = None;
    }
    let with = bus().with_occupant_on_every_seat(&Occupant::Model(light));
    let h0 = Ride::new(empty, Road::seed_rounded_hump())
        .prepare()
        .unwrap()
        .histories(20.0)
        .unwrap();
    let h1 = Ride::new(with, Road::seed_rounded_hump())
        .prepare()
        .unwrap()
        .histories(20.0)
        .unwrap();
    let peak = h0.seats[1].z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (a, b) in h0.seats[1].z.iter().zip(&h1.seats[1].z) {
        assert!((a - b).abs() < 1e-4 * peak);
    }

    let mut bad = Model::new("no seat");
    bad.bodies
        .push(wbv_mdof::Body::new("m", 1.0, &[wbv_mdof::Dof::Z]));
    bad.bases.push(wbv_mdof::Base::new("floor"));
    bad.elements.push(wbv_mdof::Element::spring_damper(
        "k",
        "m",
        "floor",
        wbv_mdof::Coefficients { k: 1.0, c: 0.0 },
    ));
    let e = bus()
        .with_occupant_on_every_seat(&Occupant::Model(bad))
        .model()
        .unwrap_err();
    assert!(matches!(e, Error::NoSeatBase { .. }), "{e}");
}

#[test]
fn bad_ride_settings_are_errors() {
    let mut r = Ride::new(bus(), Road::seed_rounded_hump());
    r.sample_rate_hz = 100.0;
    assert!(
        r.prepare()
            .unwrap_err()
            .to_string()
            .contains("sample_rate_hz")
    );
    r.sample_rate_hz = 1000.0;
    r.duration_s = 0.0;
    assert!(r.prepare().unwrap_err().to_string().contains("duration_s"));
    let mut v = bus();
    v.seats.push(Seat {
        name: "x".into(),
        x: f64::NAN,
        incline_deg: 0.0,
        occupant: Some(Occupant::Sdof(SeatedMass {
            mass: 80.0,
            k: 1e5,
            c: 1e2,
        })),
    });
    assert!(
        Ride::new(v, Road::Flat)
            .prepare()
            .unwrap_err()
            .to_string()
            .contains("seat `x`")
    );
}

/// The two shared faults keep their words: the JSON fault names the text and
/// its position once, the out-of-range fault the item, field, rule and value.
#[test]
fn fault_messages_name_the_text_or_the_item_and_field() {
    let m = Vehicle::from_json("{\n  \"name\": 3\n}")
        .unwrap_err()
        .to_string();
    assert!(m.starts_with("vehicle JSON, line 2 column "), "{m}");
    assert!(!m.contains(" at line "), "{m}");
    let ride = Ride::new(bus(), Road::Flat).prepare().unwrap();
    assert_eq!(
        ride.run(-5.0).unwrap_err().to_string(),
        "ride: `speed_kmh` must be positive and finite, got -5"
    );
}
