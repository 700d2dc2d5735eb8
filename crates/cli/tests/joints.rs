//! Joints and inclined seats through the `wbv` binary: joint forces against
//! closed forms, the ride's new columns against the library, the overdamped
//! note of `wbv check`.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(rel)
}

fn wbv(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_wbv"))
        .args(args)
        .output()
        .expect("run wbv");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn ok_json(args: &[&str]) -> Value {
    let (code, out, err) = wbv(args);
    assert_eq!(code, 0, "stderr: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"))
}

/// `wbv frf PATH ARGS… --from 0.5 --to 20 --step 0.5 --format json`.
fn frf_0_5_to_20_hz(path: &std::path::Path, args: &[&str]) -> Value {
    let grid = [
        "--from", "0.5", "--to", "20", "--step", "0.5", "--format", "json",
    ];
    let all: Vec<&str> = ["frf", path.to_str().unwrap()]
        .iter()
        .chain(args)
        .chain(&grid)
        .copied()
        .collect();
    ok_json(&all)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn pin_force_per_unit_seat_acceleration_is_the_pinned_mass_times_the_transmissibility() {
    // lower (60 kg) + upper (20 kg) move together: T = (k + iωc)/(k − 80 ω² + iωc);
    // the pin pushes the upper mass with 20 kg × its acceleration, per unit
    // seat acceleration 20 T (kg).
    let path = fixture("models/pinned_mass.json");
    let v = frf_0_5_to_20_hz(&path, &["--input", "seat", "--output", "pin.force.z"]);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 40);
    let (k, c, m, mu) = (4.0e4, 800.0, 80.0, 20.0);
    for r in rows {
        let f = r["frequency_hz"].as_f64().unwrap();
        let w = 2.0 * std::f64::consts::PI * f;
        let t = nalgebra::Complex::new(k, w * c) / nalgebra::Complex::new(k - m * w * w, w * c);
        let want = mu * t.norm();
        assert!(rel(r["magnitude"].as_f64().unwrap(), want) < 1e-9, "{f} Hz");
    }
    // The pin holds nothing fore-aft: no x force.
    let v = ok_json(&[
        "frf",
        path.to_str().unwrap(),
        "--output",
        "pin.force.x",
        "--from",
        "1",
        "--to",
        "2",
        "--step",
        "1",
        "--format",
        "json",
    ]);
    assert!(
        v.as_array()
            .unwrap()
            .iter()
            .all(|r| r["magnitude"].as_f64().unwrap() < 1e-9)
    );
}

#[test]
fn simulated_pin_force_is_the_pinned_mass_times_the_common_acceleration() {
    let dir = std::env::temp_dir().join(format!("wbv-joint-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let accel = dir.join("seat.csv");
    let mut text = String::from("time_s,accel\n");
    for i in 0..2000 {
        let t = i as f64 / 1000.0;
        text += &format!("{t},{}\n", (2.0 * std::f64::consts::PI * 3.0 * t).sin());
    }
    std::fs::write(&accel, text).unwrap();
    let path = fixture("models/pinned_mass.json");
    let (code, out, err) = wbv(&[
        "simulate",
        path.to_str().unwrap(),
        "--accel",
        accel.to_str().unwrap(),
        "--output",
        "lower.z",
        "--output",
        "pin.force.z",
        "--output",
        "upper.z",
        "--format",
        "csv",
    ]);
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(code, 0, "{err}");
    let mut lines = out.lines();
    assert_eq!(lines.next().unwrap(), "time_s,lower.z,pin.force.z,upper.z");
    let mut peak = 0.0_f64;
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
        peak = peak.max(v[1].abs());
        // F = m_upper a_upper, and the pin makes a_upper = a_lower.
        assert!(
            (v[2] - 20.0 * v[1]).abs() <= 1e-9 * 20.0 * peak.max(1e-3),
            "{line}"
        );
        assert!((v[3] - v[1]).abs() <= 1e-12 * peak.max(1e-3), "{line}");
    }
    assert!(peak > 0.5);
}

#[test]
fn inclined_ride_reports_the_new_columns_and_the_joint_model() {
    let path = fixture("vehicles/bus_6dof.json");
    let p = path.to_str().unwrap();
    let v = ok_json(&[
        "ride",
        p,
        "--road",
        "rounded-hump",
        "--speeds",
        "10,30,50",
        "--incline",
        "60",
        "--frame",
        "vehicle",
        "--format",
        "json",
    ]);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 6);
    for key in [
        "incline_deg",
        "frame",
        "a_w",
        "vdv",
        "a_w_x",
        "vdv_x",
        "s_e",
        "s_ed",
        "exposure",
        "risk",
    ] {
        assert!(!rows[0][key].is_null(), "missing {key}");
    }
    assert_eq!(rows[0]["frame"], "vehicle");
    assert_eq!(rows[0]["incline_deg"], 60.0);
    assert!(rows[0]["exposure"].as_str().unwrap().contains("8 h a day"));
    // The library's ride (itself checked against a relative-coordinate model in
    // wbv-vehicle's tests) gives the same S_e.
    let vehicle = wbv::vehicle::Vehicle::from_json(&std::fs::read_to_string(&path).unwrap())
        .unwrap()
        .with_seat_incline(60.0);
    let mut ride =
        wbv::vehicle::Ride::new(vehicle, wbv::vehicle::Road::parse("rounded-hump").unwrap());
    ride.frame = wbv::vehicle::Frame::Vehicle;
    let lib = ride.prepare().unwrap().run(10.0).unwrap();
    for l in &lib {
        let row = rows
            .iter()
            .find(|r| r["seat"] == l.seat.as_str() && r["speed_kmh"] == 10.0)
            .unwrap();
        assert!(rel(row["s_e"].as_f64().unwrap(), l.s_e) < 1e-12);
    }
    // N passages a day: S_ed = S_e N^(1/6).
    let v = ok_json(&[
        "ride",
        p,
        "--speeds",
        "10",
        "--incline",
        "60",
        "--passages-per-day",
        "64",
        "--format",
        "json",
    ]);
    for r in v.as_array().unwrap() {
        let (s_e, s_ed) = (r["s_e"].as_f64().unwrap(), r["s_ed"].as_f64().unwrap());
        assert!(rel(s_ed, s_e * 2.0) < 1e-12, "{r}");
        assert!(r["exposure"].as_str().unwrap().contains("64 passages"));
    }
    let (code, out, err) = wbv(&["ride", p, "--speeds", "10", "--incline", "nan"]);
    assert_eq!(code, 2);
    assert!(out.is_empty() && err.contains("--incline"), "{err}");
    let (code, _, err) = wbv(&[
        "ride",
        p,
        "--speeds",
        "10",
        "--exposure-hours",
        "2",
        "--passages-per-day",
        "3",
    ]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn ride_2018_edition_gives_a_dose_and_no_2004_risk_band() {
    let path = fixture("vehicles/bus_6dof.json");
    let v = ok_json(&[
        "ride",
        path.to_str().unwrap(),
        "--speeds",
        "20",
        "--edition",
        "2018",
        "--format",
        "json",
    ]);
    for r in v.as_array().unwrap() {
        assert!(r["s_ed"].as_f64().unwrap() > r["s_e"].as_f64().unwrap());
        assert!(
            r["risk"]
                .as_str()
                .unwrap()
                .starts_with("injury probability")
        );
    }
}

#[test]
fn check_notes_an_overdamped_vehicle_mode() {
    // The front damper as printed (800 000 N·s/m) locks the front suspension.
    let locked = fixture("vehicles/bus_6dof.json");
    let v = ok_json(&["check", locked.to_str().unwrap(), "--format", "json"]);
    assert!(
        !v["overdamped_time_constants_s"]
            .as_array()
            .unwrap()
            .is_empty()
    );
    let (_, _, err) = wbv(&["check", locked.to_str().unwrap()]);
    assert!(err.contains("overdamped"), "{err}");
    let variant = fixture("vehicles/bus_6dof_damper8000.json");
    let v = ok_json(&["check", variant.to_str().unwrap(), "--format", "json"]);
    assert!(
        v["overdamped_time_constants_s"]
            .as_array()
            .unwrap()
            .is_empty()
    );
}

/// A slider at 30° between a sprung mass and a second mass makes the reduced
/// mass matrix coupled; `wbv fit` recovers the inclined spring's k and the
/// cushion's c from |T| computed here by a dense complex solve of the
/// reduced equations `(K − ω²M + iωC) X = Kb + iωCb − ω²Mb` (not through the
/// solver's kernels), starting 50 % and 30 % off.
#[test]
fn fit_of_a_model_with_a_coupled_mass_matrix_recovers_its_parameters() {
    use nalgebra::{Complex, DMatrix, DVector};
    let model_json = r#"{
      "name": "mass on an inclined slider over a sprung mass",
      "bodies": [
        {"name": "lower", "mass": 60.0, "dofs": ["z"]},
        {"name": "upper", "mass": 20.0, "dofs": ["x", "z"]}
      ],
      "bases": [{"name": "seat"}],
      "elements": [
        {"name": "cushion", "between": ["lower", "seat"], "k": 40000.0, "c": 800.0},
        {"name": "spine", "between": ["upper", "lower"], "k": 20000.0, "c": 300.0, "angle_deg": 30.0}
      ],
      "joints": [
        {"name": "line", "kind": "slider", "between": ["lower", "upper"], "angle_deg": 30.0}
      ]
    }"#;
    let model = wbv::mdof::Model::from_json(model_json).unwrap();
    let sys = model.assemble().unwrap();
    assert!(
        !sys.mass_is_diagonal(),
        "the slider couples the reduced masses"
    );
    let out = sys
        .dof_labels()
        .iter()
        .position(|l| l == "upper.z")
        .expect("upper.z is a master DoF");
    let seat = sys.base_index("seat").expect("the seat base");
    let cplx = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
    let (m, c, k) = (cplx(sys.mass()), cplx(sys.damping()), cplx(sys.stiffness()));
    let kb = sys
        .input_stiffness()
        .column(seat)
        .map(|v| Complex::new(v, 0.0));
    let cb = sys
        .input_damping()
        .column(seat)
        .map(|v| Complex::new(v, 0.0));
    let mb = sys.input_mass().column(seat).map(|v| Complex::new(v, 0.0));
    let freqs: Vec<f64> = (1..=80).map(|i| i as f64 * 0.25).collect();
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("target.csv");
    let mut text = "frequency_hz,magnitude\n".to_string();
    for f in &freqs {
        let w = Complex::new(2.0 * std::f64::consts::PI * f, 0.0);
        let i = Complex::new(0.0, 1.0);
        let a = &k - &m * (w * w) + &c * (i * w);
        let rhs: DVector<Complex<f64>> = &kb + &cb * (i * w) - &mb * (w * w);
        let x = a.lu().solve(&rhs).expect("regular at every frequency");
        text.push_str(&format!("{f},{}\n", x[out].norm()));
    }
    std::fs::write(&target, text).unwrap();
    let mut start = model.clone();
    start.set_parameter("spine.k", 30000.0).unwrap();
    start.set_parameter("cushion.c", 560.0).unwrap();
    let start_path = dir.path().join("start.json");
    std::fs::write(&start_path, start.to_json()).unwrap();
    let js = ok_json(&[
        "fit",
        start_path.to_str().unwrap(),
        "--target",
        target.to_str().unwrap(),
        "--parameter",
        "spine.k=1e3:1e6",
        "--parameter",
        "cushion.c=10:1e4",
        "--input",
        "seat",
        "--output",
        "upper.z",
        "--format",
        "json",
    ]);
    let fk = js["parameters"]["spine.k"].as_f64().unwrap();
    let fc = js["parameters"]["cushion.c"].as_f64().unwrap();
    assert!(rel(fk, 20000.0) < 1e-4, "spine.k {fk}");
    assert!(rel(fc, 800.0) < 1e-4, "cushion.c {fc}");
}

#[test]
fn wei_template_gives_the_fore_aft_response_and_the_horizontal_backrest_force() {
    // The thesis's model has no horizontal stiffness: the body moves with the
    // seat fore-aft (|T| = 1) and, by Newton, the backrest carries m1 = 33.4 kg
    // (F_2 per unit fore-aft seat acceleration); vertical seat motion puts no
    // horizontal force on the backrest (kb vertical, as in the thesis's equations).
    let dir = tempfile::tempdir().unwrap();
    let (code, model, err) = wbv(&["template", "wei_2000", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let path = dir.path().join("wei.json");
    std::fs::write(&path, model).unwrap();
    let frf = |input: &str, output: &str| -> Vec<f64> {
        let v = frf_0_5_to_20_hz(&path, &["--input", input, "--output", output]);
        v.as_array()
            .unwrap()
            .iter()
            .map(|r| r["magnitude"].as_f64().unwrap())
            .collect()
    };
    for t in frf("seat.x", "upper_body.x") {
        assert!(rel(t, 1.0) < 1e-9, "|T_x| = {t}");
    }
    for f2 in frf("seat.x", "backrest_contact.force.x") {
        assert!(rel(f2, 33.4) < 1e-9, "|F_2/a_x| = {f2}");
    }
    for f2 in frf("seat", "backrest_contact.force.x") {
        assert!(f2 < 1e-9, "|F_2/a_z| = {f2}");
    }
}

#[test]
fn bodies_held_fore_aft_by_sliders_make_up_the_seats_fore_aft_apparent_mass() {
    // The Wei (2000) template holds every body fore-aft to the seat (or the
    // backrest, which moves with it) by sliders along z: fore-aft the seat
    // carries the whole body rigidly, so its apparent mass is the sum of the
    // masses in the model file at every frequency, phase 0.
    let path = fixture("models/templates/wei_2000.json");
    let model: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let total: f64 = model["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["mass"].as_f64().unwrap())
        .sum();
    let v = frf_0_5_to_20_hz(&path, &["--input", "seat.x", "--kind", "apparent-mass"]);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 40);
    for r in rows {
        let f = r["frequency_hz"].as_f64().unwrap();
        assert!(
            rel(r["magnitude"].as_f64().unwrap(), total) < 1e-9,
            "{f} Hz"
        );
        assert!(r["phase_deg"].as_f64().unwrap().abs() < 1e-6, "{f} Hz");
    }
}
