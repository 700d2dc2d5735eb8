//! Runs the `wbv` binary on fixtures and checks its numbers against closed
//! forms, a published table, or the library's direct solve.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use serde_json::Value;

#[path = "support/run.rs"]
mod run;
use run::{fixture, ok_json, wbv};

/// Parses CSV text into (header, rows of numbers).
fn csv_numbers(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
        .collect();
    (header, rows)
}

/// Mass, stiffness and damping of the SDOF fixture, read from the file itself.
fn sdof_parameters() -> (f64, f64, f64) {
    let text = std::fs::read_to_string(fixture("models/sdof.json")).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    let m = v["bodies"][0]["mass"].as_f64().unwrap();
    let k = v["elements"][0]["k"].as_f64().unwrap();
    let c = v["elements"][0]["c"].as_f64().unwrap();
    (m, k, c)
}

/// Base-excited SDOF transmissibility |T| = √((1+(2ζr)²)/((1−r²)²+(2ζr)²)) and its phase.
fn sdof_t(f: f64) -> (f64, f64) {
    let (m, k, c) = sdof_parameters();
    let fn_hz = (k / m).sqrt() / (2.0 * PI);
    let zeta = c / (2.0 * (k * m).sqrt());
    let r = f / fn_hz;
    let mag = ((1.0 + (2.0 * zeta * r).powi(2))
        / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)))
    .sqrt();
    let phase = ((2.0 * zeta * r).atan2(1.0) - (2.0 * zeta * r).atan2(1.0 - r * r)).to_degrees();
    (mag, phase)
}

fn write_signal(dir: &Path, name: &str, fs: f64, n: usize, f: impl Fn(f64) -> f64) -> PathBuf {
    let p = dir.join(name);
    let mut s = String::from("time_s,accel_m_s2\n");
    for i in 0..n {
        let t = i as f64 / fs;
        s.push_str(&format!("{t:.6},{:.12}\n", f(t)));
    }
    std::fs::write(&p, s).unwrap();
    p
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn check_lists_dofs_and_bases() {
    let v = ok_json(&[
        "check",
        fixture("models/sdof.json").to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(v["dofs"], serde_json::json!(["mass.z"]));
    assert_eq!(v["bases"], serde_json::json!(["seat.z"]));
    assert_eq!(v["valid"], true);
}

#[test]
fn modes_of_sdof_match_closed_form() {
    let (m, k, c) = sdof_parameters();
    let v = ok_json(&[
        "modes",
        fixture("models/sdof.json").to_str().unwrap(),
        "--format",
        "json",
    ]);
    let fn_hz = (k / m).sqrt() / (2.0 * PI);
    let zeta = c / (2.0 * (k * m).sqrt());
    // Eigen solvers agree with the closed form to rounding: 1e-9 relative.
    assert!(rel(v["natural_frequencies_hz"][0].as_f64().unwrap(), fn_hz) < 1e-9);
    let d = &v["damped"][0];
    assert!(rel(d["damping_ratio"].as_f64().unwrap(), zeta) < 1e-9);
    assert!(
        rel(
            d["frequency_hz"].as_f64().unwrap(),
            fn_hz * (1.0 - zeta * zeta).sqrt()
        ) < 1e-9
    );
    assert!((v["shapes"][0]["mass.z"].as_f64().unwrap() - 1.0).abs() < 1e-12);
}

#[test]
fn modes_table_pairs_damped_modes_by_shape_not_by_position() {
    // Two bodies on the seat, each with c = α k (α = 0.01 s): body a has
    // ω_n = 120 rad/s, ζ = α ω_n / 2 = 0.6, ω_d = 96 rad/s; body b has
    // ω_n = 180 rad/s, ζ = 0.9, ω_d = 180 √0.19 = 78.46 rad/s. Damping
    // reverses the order, so the second damped mode belongs to the first
    // undamped one.
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("two.json");
    std::fs::write(
        &model,
        r#"{"name": "two", "bodies": [
            {"name": "a", "mass": 1.0, "dofs": ["z"]},
            {"name": "b", "mass": 1.0, "dofs": ["z"]}],
          "bases": [{"name": "seat"}],
          "elements": [
            {"name": "ka", "between": ["a", "seat"], "k": 14400.0, "c": 144.0},
            {"name": "kb", "between": ["b", "seat"], "k": 32400.0, "c": 324.0}]}"#,
    )
    .unwrap();
    let r = wbv(&["modes", model.to_str().unwrap(), "--format", "csv"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let (header, rows) = csv_numbers(&r.stdout);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let hz = |w: f64| w / (2.0 * PI);
    for (row, wn, zeta, wd) in [
        (&rows[0], 120.0, 0.6, 96.0),
        (&rows[1], 180.0, 0.9, 180.0 * 0.19f64.sqrt()),
    ] {
        assert!(rel(row[col("natural_frequency_hz")], hz(wn)) < 1e-9);
        assert!(rel(row[col("damped_frequency_hz")], hz(wd)) < 1e-9);
        assert!(rel(row[col("damping_ratio")], zeta) < 1e-9);
        assert!((row[col("shape_mac")] - 1.0).abs() < 1e-12);
    }
}

#[test]
fn modes_of_wei_model_have_documented_keys_and_a_plot() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("modes.svg");
    let v = ok_json(&[
        "modes",
        fixture("models/wei_2000_table_2_1.json").to_str().unwrap(),
        "--format",
        "json",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let f = v["natural_frequencies_hz"].as_array().unwrap();
    assert_eq!(f.len(), 3);
    assert!(f.windows(2).all(|w| w[0].as_f64() < w[1].as_f64()));
    assert_eq!(v["shapes"].as_array().unwrap().len(), 3);
    for key in ["upper_body.z", "m2.z", "pelvis.z"] {
        assert!(v["shapes"][0][key].is_number(), "{key}");
    }
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
}

#[test]
fn frf_of_sdof_matches_closed_form_transmissibility() {
    let r = wbv(&[
        "frf",
        fixture("models/sdof.json").to_str().unwrap(),
        "--input",
        "seat",
        "--output",
        "mass.z",
        "--from",
        "0.5",
        "--to",
        "20",
        "--step",
        "0.5",
        "--format",
        "csv",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let (header, rows) = csv_numbers(&r.stdout);
    assert_eq!(header, ["frequency_hz", "magnitude", "phase_deg"]);
    assert_eq!(rows.len(), 40);
    for row in rows {
        let (mag, phase) = sdof_t(row[0]);
        // Modal sum vs closed form: rounding only.
        assert!(
            rel(row[1], mag) < 1e-9,
            "f = {}: {} vs {mag}",
            row[0],
            row[1]
        );
        assert!(
            (row[2] - phase).abs() < 1e-6,
            "f = {}: {} vs {phase}",
            row[0],
            row[2]
        );
    }
}

#[test]
fn apparent_mass_of_sdof_matches_closed_form() {
    let (m, k, c) = sdof_parameters();
    let r = wbv(&[
        "frf",
        fixture("models/sdof.json").to_str().unwrap(),
        "--kind",
        "apparent-mass",
        "--from",
        "1",
        "--to",
        "10",
        "--step",
        "1",
        "--format",
        "csv",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let (_, rows) = csv_numbers(&r.stdout);
    for row in rows {
        // M(ω) = m (k + iωc) / (k − mω² + iωc).
        let w = 2.0 * PI * row[0];
        let num = (k * k + (w * c).powi(2)).sqrt();
        let den = ((k - m * w * w).powi(2) + (w * c).powi(2)).sqrt();
        assert!(rel(row[1], m * num / den) < 1e-9, "f = {}", row[0]);
    }
}

#[test]
fn frf_of_wei_model_matches_the_direct_solve() {
    let path = fixture("models/wei_2000_table_2_1.json");
    let r = wbv(&[
        "frf",
        path.to_str().unwrap(),
        "--output",
        "upper_body.z",
        "--from",
        "0.5",
        "--to",
        "20",
        "--step",
        "0.25",
        "--format",
        "json",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let rows: Vec<Value> = serde_json::from_str(&r.stdout).unwrap();
    let model = wbv::mdof::Model::from_json(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let sys = model.assemble().unwrap();
    let freqs: Vec<f64> = rows
        .iter()
        .map(|r| r["frequency_hz"].as_f64().unwrap())
        .collect();
    let direct = wbv::solver::FrequencyResponse::direct(&sys)
        .unwrap()
        .transmissibility("seat", "upper_body.z", &freqs)
        .unwrap();
    for (row, d) in rows.iter().zip(direct) {
        // Modal evaluation vs LU solve of (K − ω²M + iωC) X = Kb + iωCb: 1e-8.
        assert!(rel(row["magnitude"].as_f64().unwrap(), d.norm()) < 1e-8);
        assert!((row["phase_deg"].as_f64().unwrap() - d.arg().to_degrees()).abs() < 1e-6);
    }
}

#[test]
fn peak_of_sdof_matches_closed_form() {
    let (m, k, c) = sdof_parameters();
    let v = ok_json(&[
        "peak",
        fixture("models/sdof.json").to_str().unwrap(),
        "--output",
        "mass.z",
        "--format",
        "json",
    ]);
    let fn_hz = (k / m).sqrt() / (2.0 * PI);
    let zeta = c / (2.0 * (k * m).sqrt());
    // d|T|²/dr = 0 for base excitation: r² = (√(1 + 8ζ²) − 1) / (4ζ²).
    let r_peak = (((1.0 + 8.0 * zeta * zeta).sqrt() - 1.0) / (4.0 * zeta * zeta)).sqrt();
    let (mag, _) = sdof_t(r_peak * fn_hz);
    // The peak is flat to second order, so the frequency is found to ~√ε; 1e-6 relative.
    assert!(rel(v["frequency_hz"].as_f64().unwrap(), r_peak * fn_hz) < 1e-6);
    assert!(rel(v["magnitude"].as_f64().unwrap(), mag) < 1e-10);
    assert_eq!(v["verdict"], "peak");
    assert!(v["double_peak"].is_null() && v["at_band_edge"] == false);
}

#[test]
fn peak_above_the_resonance_is_no_interior_peak() {
    // Over 10–20 Hz the SDOF's |T| (f_n = 5.03 Hz) only falls: the maximum is
    // |T(10 Hz)| at the band's lower edge, which is not a resonance.
    let v = ok_json(&[
        "peak",
        fixture("models/sdof.json").to_str().unwrap(),
        "--output",
        "mass.z",
        "--from",
        "10",
        "--to",
        "20",
        "--format",
        "json",
    ]);
    assert_eq!(v["at_band_edge"], true);
    assert!(
        v["verdict"]
            .as_str()
            .unwrap()
            .starts_with("no interior peak")
    );
    let f = v["frequency_hz"].as_f64().unwrap();
    assert!((f - 10.0).abs() < 1e-6, "{f}");
    assert!(rel(v["magnitude"].as_f64().unwrap(), sdof_t(f).0) < 1e-10);
}

#[test]
fn equal_maxima_are_reported_as_a_double_peak() {
    // The seated 9-DoF template at a 30° backrest has two maxima of equal
    // height in 1–20 Hz (docs/validation.md: 4.62 and 5.71 Hz). Reference: the
    // two largest local maxima of |T| by the direct solve on a 0.001 Hz grid.
    let dir = tempfile::tempdir().unwrap();
    let r = wbv(&["template", "seated_9dof", "--backrest", "30"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let path = dir.path().join("s30.json");
    std::fs::write(&path, &r.stdout).unwrap();
    let v = ok_json(&[
        "peak",
        path.to_str().unwrap(),
        "--output",
        "head.z",
        "--from",
        "1",
        "--to",
        "20",
        "--format",
        "json",
    ]);
    let model = wbv::mdof::Model::from_json(&r.stdout).unwrap();
    let sys = model.assemble().unwrap();
    let grid: Vec<f64> = (0..=19_000).map(|i| 1.0 + i as f64 * 0.001).collect();
    let mags: Vec<f64> = wbv::solver::FrequencyResponse::direct(&sys)
        .unwrap()
        .transmissibility("seat", "head.z", &grid)
        .unwrap()
        .iter()
        .map(|t| t.norm())
        .collect();
    let mut maxima: Vec<(f64, f64)> = (1..grid.len() - 1)
        .filter(|&i| mags[i] > mags[i - 1] && mags[i] >= mags[i + 1])
        .map(|i| (grid[i], mags[i]))
        .collect();
    maxima.sort_by(|a, b| b.1.total_cmp(&a.1));
    let (a, b) = (maxima[0], maxima[1]);
    assert!(
        b.1 > 0.99 * a.1,
        "the reference has no double peak: {maxima:?}"
    );
    assert_eq!(v["verdict"], "double peak");
    let twin = &v["double_peak"];
    let mut found = [
        (
            v["frequency_hz"].as_f64().unwrap(),
            v["magnitude"].as_f64().unwrap(),
        ),
        (
            twin["frequency_hz"].as_f64().unwrap(),
            twin["magnitude"].as_f64().unwrap(),
        ),
    ];
    found.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut reference = [a, b];
    reference.sort_by(|x, y| x.0.total_cmp(&y.0));
    for (f, r) in found.iter().zip(&reference) {
        // Refined below the reference grid: within one grid step, and the
        // magnitude at least the grid's and above it by no more than the
        // curvature allows over half a step.
        assert!((f.0 - r.0).abs() <= 0.001, "{found:?} vs {reference:?}");
        assert!(
            f.1 >= r.1 * (1.0 - 1e-12) && f.1 - r.1 < 1e-5 * r.1,
            "{found:?} vs {reference:?}"
        );
    }
}

#[test]
fn simulate_sdof_steady_state_amplitude_is_the_transmissibility() {
    let dir = tempfile::tempdir().unwrap();
    let (fs, f) = (1000.0, 4.0);
    let seat = write_signal(dir.path(), "seat.csv", fs, 8000, |t| {
        (2.0 * PI * f * t).sin()
    });
    let r = wbv(&[
        "simulate",
        fixture("models/sdof.json").to_str().unwrap(),
        "--accel",
        seat.to_str().unwrap(),
        "--output",
        "mass.z",
        "--format",
        "csv",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let (header, rows) = csv_numbers(&r.stdout);
    assert_eq!(header, ["time_s", "mass.z"]);
    assert_eq!(rows.len(), 8000);
    assert!((rows[1][0] - 0.001).abs() < 1e-12);
    // Transient decays as exp(−ζω_n t) ≈ exp(−6.25 t): gone after 7 s. Sampled
    // peaks at 1 kHz under-read a 4 Hz sine by at most 1 − cos(π·4/1000) ≈ 8e-5.
    let last: f64 = rows[7000..].iter().map(|r| r[1].abs()).fold(0.0, f64::max);
    let (mag, _) = sdof_t(f);
    assert!(rel(last, mag) < 1e-3, "{last} vs {mag}");
}

/// ISO 2631-1:1997 analog weighting from its stage formulas (Annex A), with
/// the Wk parameters of ISO 8041-1 Table 3 (fixtures/reference/weightings.json).
fn wk_analog(f: f64) -> f64 {
    use wbv::iso2631::Complex64 as C;
    let s = C::new(0.0, 2.0 * PI * f);
    let w = |hz: f64| 2.0 * PI * hz;
    let (w1, w2, w3, w4, q4) = (w(0.4), w(100.0), w(12.5), w(12.5), 0.63);
    let (w5, q5, w6, q6) = (w(2.37), 0.91, w(3.35), 0.91);
    let sq2 = 2f64.sqrt();
    let hh = 1.0 / (1.0 + sq2 * w1 / s + (w1 / s).powi(2));
    let hl = 1.0 / (1.0 + sq2 * s / w2 + (s / w2).powi(2));
    let ht = (1.0 + s / w3) / (1.0 + s / (q4 * w4) + (s / w4).powi(2));
    let hs = (1.0 + s / (q5 * w5) + (s / w5).powi(2)) / (1.0 + s / (q6 * w6) + (s / w6).powi(2))
        * (w5 / w6).powi(2);
    (hh * hl * ht * hs).norm()
}

#[test]
fn weighting_wk_matches_iso_table_and_stage_formulas() {
    // ISO 2631-1:1997 Table 3, Wk factors × 1000 at these third-octave centres.
    let table = [
        (0.5, 418.0),
        (1.0, 482.0),
        (4.0, 967.0),
        (8.0, 1036.0),
        (16.0, 768.0),
    ];
    let r = wbv(&[
        "weighting",
        "wk",
        "--freqs",
        "0.5,1,4,8,16",
        "--format",
        "csv",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let (header, rows) = csv_numbers(&r.stdout);
    assert_eq!(header, ["frequency_hz", "magnitude", "phase_deg"]);
    assert_eq!(rows.len(), 5);
    for (row, (f, w1000)) in rows.iter().zip(table) {
        assert!((row[0] - f).abs() < 1e-12);
        // The table is rounded to 3 digits (±0.0005) and uses nominal band centres: 0.3 %.
        assert!(rel(row[1], w1000 / 1000.0) < 3e-3, "f = {f}: {}", row[1]);
        // Same analog definition: rounding only.
        assert!(rel(row[1], wk_analog(f)) < 1e-9, "f = {f}");
    }
}

#[test]
fn iso2631_of_a_sine_matches_closed_forms() {
    let dir = tempfile::tempdir().unwrap();
    let (fs, f, amp, secs) = (1000.0, 8.0, 1.5, 60.0);
    let n = (fs * secs) as usize;
    let p = write_signal(dir.path(), "sine.csv", fs, n, |t| {
        amp * (2.0 * PI * f * t).sin()
    });
    let v = ok_json(&[
        "iso2631",
        p.to_str().unwrap(),
        "--exposure-hours",
        "2",
        "--format",
        "json",
    ]);
    for key in [
        "a_w",
        "vdv",
        "mtvv",
        "mtvv_exp",
        "crest_factor",
        "mtvv_ratio",
        "vdv_ratio",
        "a8",
        "health_zone",
    ] {
        assert!(!v[key].is_null(), "missing {key}");
    }
    let peak = amp * wk_analog(f);
    // Steady sine: a_w = A|W|/√2, VDV = A|W|(3T/8)^¼, crest factor √2. The
    // digital filter's start-up transient and its deviation from the analog
    // weighting near 8 Hz stay below 1 % over 60 s.
    let a_w = v["a_w"].as_f64().unwrap();
    assert!(rel(a_w, peak / 2f64.sqrt()) < 0.01, "{a_w}");
    assert!(
        rel(
            v["vdv"].as_f64().unwrap(),
            peak * (3.0 * secs / 8.0).powf(0.25)
        ) < 0.01
    );
    // The crest factor uses the maximum over the record, which includes the
    // filter's start-up overshoot (about 7 % here): at least √2, within 10 %.
    let cf = v["crest_factor"].as_f64().unwrap();
    assert!(
        cf >= 2f64.sqrt() * 0.999 && rel(cf, 2f64.sqrt()) < 0.1,
        "{cf}"
    );
    // A(8) = a_w √(T/8 h) with T = 2 h.
    assert!(rel(v["a8"].as_f64().unwrap(), a_w * 0.5) < 1e-12);
    assert_eq!(v["health_zone"], "within");
}

#[test]
fn sed_matches_the_library_and_has_documented_keys() {
    let dir = tempfile::tempdir().unwrap();
    let fs = 500.0;
    let n = 4000;
    let shock =
        |t: f64| 8.0 * (-((t - 2.0) / 0.02).powi(2)).exp() + 0.5 * (2.0 * PI * 3.0 * t).sin();
    let z = write_signal(dir.path(), "z.csv", fs, n, shock);
    let x = write_signal(dir.path(), "x.csv", fs, n, |t| 0.5 * shock(t));
    let v = ok_json(&[
        "sed",
        "--x",
        x.to_str().unwrap(),
        "--z",
        z.to_str().unwrap(),
        "--exposure-hours",
        "4",
        "--format",
        "json",
    ]);
    for key in [
        "d_x", "d_y", "d_z", "d_xd", "d_yd", "d_zd", "s_e", "s_ed", "risk",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert!(v["d_y"].is_null());
    let samples = |g: &dyn Fn(f64) -> f64| -> Vec<f64> {
        // The same values the CSV holds (12 decimals).
        (0..n)
            .map(|i| format!("{:.12}", g(i as f64 / fs)).parse().unwrap())
            .collect()
    };
    let zs = samples(&shock);
    let xs = samples(&|t| 0.5 * shock(t));
    let lib = wbv::iso2631::sed_2004(Some(&xs), None, &zs, fs, wbv::iso2631::Exposure::hours(4.0))
        .unwrap();
    assert!(rel(v["s_ed"].as_f64().unwrap(), lib.s_ed) < 1e-9);
    assert!(rel(v["d_z"].as_f64().unwrap(), lib.d_z) < 1e-9);
    assert!(rel(v["d_x"].as_f64().unwrap(), lib.d_x.unwrap()) < 1e-9);
    // D_kd = D_k (t_d / t_m)^(1/6) with t_d = 4 h, t_m = 8 s.
    let scale = (4.0 * 3600.0 / (n as f64 / fs)).powf(1.0 / 6.0);
    assert!(
        rel(
            v["d_zd"].as_f64().unwrap(),
            v["d_z"].as_f64().unwrap() * scale
        ) < 1e-9
    );
}

#[test]
fn sed_edition_2018_matches_the_library_and_its_closed_forms() {
    let dir = tempfile::tempdir().unwrap();
    let (fs, n) = (500.0, 5000);
    let sine = |t: f64| 2.0 * (2.0 * PI * 5.0 * t).sin();
    let z = write_signal(dir.path(), "z.csv", fs, n, sine);
    let zs: Vec<f64> = (0..n)
        .map(|i| format!("{:.12}", sine(i as f64 / fs)).parse().unwrap())
        .collect();
    for (sex, lib_sex, m_z) in [
        ("male", wbv::iso2631::Sex::Male, 0.029),
        ("female", wbv::iso2631::Sex::Female, 0.025),
    ] {
        let v = ok_json(&[
            "sed",
            "--edition",
            "2018",
            "--sex",
            sex,
            "--z",
            z.to_str().unwrap(),
            "--exposure-hours",
            "2",
            "--format",
            "json",
        ]);
        assert_eq!(v["edition"], "ISO 2631-5:2018");
        assert!(v.get("s_ed").is_none(), "no 2004 quantity in a 2018 report");
        let lib = wbv::iso2631::spine_2018(
            &zs,
            fs,
            wbv::iso2631::RecordExtension::FromRest,
            lib_sex,
            wbv::iso2631::Exposure::hours(2.0),
        )
        .unwrap();
        let d_z = v["d_z"].as_f64().unwrap();
        assert!(rel(d_z, lib.d_z) < 1e-9);
        // The command streams the record through the library's
        // Spine2018Meter (overlap-save over one block), which equals the
        // whole-record transform to ~1e-9 in D_z (3e-10 here); the
        // probability's slope in D_z carries that about four times over.
        assert!(
            rel(
                v["injury_probability"].as_f64().unwrap(),
                lib.injury_probability
            ) < 5e-9
        );
        // Formula 4: D_zd = D_z (t_d / t_m)^(1/6), t_d = 2 h, t_m = 10 s;
        // Formula C.1: S_d = m_z D_zd with m_z of the sex.
        let d_zd = d_z * (2.0 * 3600.0 / 10.0f64).powf(1.0 / 6.0);
        assert!(rel(v["d_zd"].as_f64().unwrap(), d_zd) < 1e-9);
        assert!(rel(v["s_d"].as_f64().unwrap(), m_z * d_zd) < 1e-9);
    }
    // The editions are not mixed, and the 2018 response needs 256 Hz.
    let zp = z.to_str().unwrap();
    assert_one_line_error(
        &["sed", "--edition", "2018", "--x", zp, "--z", zp],
        "--x",
        "vertical axis only",
    );
    assert_one_line_error(&["sed", "--sex", "female", "--z", zp], "--sex", "2018 only");
    let slow = write_signal(dir.path(), "slow.csv", 160.0, 1600, sine);
    assert_one_line_error(
        &["sed", "--edition", "2018", "--z", slow.to_str().unwrap()],
        "slow.csv",
        "256",
    );
}

#[test]
fn ride_exposure_hours_scale_s_ed_by_the_sixth_root() {
    let path = fixture("vehicles/bus_6dof.json");
    let run = |hours: &str| {
        ok_json(&[
            "ride",
            path.to_str().unwrap(),
            "--speeds",
            "20",
            "--exposure-hours",
            hours,
            "--format",
            "json",
        ])
    };
    let (day, hour) = (run("8"), run("1"));
    for (a, b) in day.as_array().unwrap().iter().zip(hour.as_array().unwrap()) {
        assert_eq!(a["seat"], b["seat"]);
        // ISO 2631-5:2004: S_ed ∝ t_d^(1/6).
        let want = a["s_ed"].as_f64().unwrap() * (1.0f64 / 8.0).powf(1.0 / 6.0);
        assert!(
            rel(b["s_ed"].as_f64().unwrap(), want) < 1e-12,
            "{}",
            a["seat"]
        );
    }
}

#[test]
fn ride_matches_the_library_and_puts_the_rear_passenger_higher() {
    let path = fixture("vehicles/bus_6dof.json");
    let v = ok_json(&[
        "ride",
        path.to_str().unwrap(),
        "--road",
        "rounded-hump",
        "--speeds",
        "10:30:10",
        "--format",
        "json",
    ]);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 6);
    for key in ["seat", "speed_kmh", "a_w", "vdv", "s_ed"] {
        assert!(!rows[0][key].is_null(), "missing {key}");
    }
    let vehicle =
        wbv::vehicle::Vehicle::from_json(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let ride = wbv::vehicle::Ride::new(vehicle, wbv::vehicle::Road::parse("rounded-hump").unwrap());
    let lib = ride.prepare().unwrap().run(20.0).unwrap();
    for l in &lib {
        let row = rows
            .iter()
            .find(|r| r["seat"] == l.seat.as_str() && r["speed_kmh"] == 20.0)
            .unwrap();
        assert!(rel(row["s_ed"].as_f64().unwrap(), l.s_ed) < 1e-12);
        assert!(rel(row["vdv"].as_f64().unwrap(), l.vdv) < 1e-12);
    }
    // The speed-hump thesis: the rear-overhang passenger always gets the higher S_ed.
    for speed in [10.0, 20.0, 30.0] {
        let s = |seat: &str| {
            rows.iter()
                .find(|r| r["seat"] == seat && r["speed_kmh"] == speed)
                .unwrap()["s_ed"]
                .as_f64()
                .unwrap()
        };
        assert!(s("passenger2") > s("passenger1"), "at {speed} km/h");
    }
}

#[test]
fn template_writes_a_valid_model_with_the_contract_names() {
    let dir = tempfile::tempdir().unwrap();
    for (name, backrest, base, head) in [
        ("seated_9dof", Some("15"), "seat", "head"),
        ("seated_9dof", Some("none"), "seat", "head"),
        ("standing_6dof", None, "floor", "head"),
    ] {
        let mut args = vec!["template", name];
        if let Some(b) = backrest {
            args.extend(["--backrest", b]);
        }
        let r = wbv(&args);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let model = wbv::mdof::Model::from_json(&r.stdout).unwrap();
        assert!(model.base(base).is_some(), "{name}: base {base}");
        assert!(model.body(head).is_some(), "{name}: body {head}");
        assert_eq!(model.base("backrest").is_some(), backrest == Some("15"));
        // The same model as the library's template.
        let opts = wbv::anthropometry::TemplateOptions {
            backrest: backrest.map(|b| wbv::anthropometry::Backrest::parse(b).unwrap()),
            ..Default::default()
        };
        assert_eq!(model, wbv::anthropometry::template(name, &opts).unwrap());
        // And `check` accepts the written file.
        let p = dir.path().join(format!("{name}.json"));
        std::fs::write(&p, &r.stdout).unwrap();
        assert_eq!(wbv(&["check", p.to_str().unwrap()]).code, 0);
    }
}

#[test]
fn report_of_a_user_signal_has_every_axis_and_both_editions() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rep");
    let seat3 = fixture("signals/seat3.csv").display().to_string();
    let r = wbv(&[
        "report",
        "--signal",
        &seat3,
        "--x",
        "ax",
        "--y",
        "ay",
        "--z",
        "az",
        "--out",
        out.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    // The page's a_w of z equals `wbv iso2631` on the same column (one computation).
    let iso = wbv(&[
        "iso2631", &seat3, "--x", "ax", "--y", "ay", "--z", "az", "--format", "json",
    ]);
    assert_eq!(iso.code, 0, "{}", iso.stderr);
    let v: serde_json::Value = serde_json::from_str(&iso.stdout).unwrap();
    let a_w = v["axes"]["z"]["a_w"].as_f64().unwrap();
    assert!(
        html.contains(&format!("<td>{a_w:.4}</td>")),
        "a_w z {a_w:.4} not on the page"
    );
    for needle in [
        "a_w (m/s²)",
        "MTVV",
        "crest factor",
        "A(8)",
        "Directive 2002/44/EC",
        "S_ed of the day",
        "<td>x</td>",
        "<td>y</td>",
        "<td>z</td>",
    ] {
        assert!(html.contains(needle), "{needle}");
    }
    // Both editions (the file's 256 Hz, rounded to 1 µs in its time column,
    // is 255.999998 Hz: still the 2018 edition's rate).
    assert!(
        html.contains("injury probability") && !html.contains("not evaluated"),
        "no ISO 2631-5:2018 result"
    );
    for f in ["record_running_rms.svg", "record_spectra.svg"] {
        let svg = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(svg.starts_with("<svg"), "{f}");
    }
    // Columns without --signal, or a missing file: one line, status 2, nothing written.
    let none = dir.path().join("none");
    let r = wbv(&["report", "--z", "az", "--out", none.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(
        r.stdout.is_empty() && r.stderr.contains("--signal"),
        "{}",
        r.stderr
    );
    let r = wbv(&[
        "report",
        "--signal",
        "/nonexistent.csv",
        "--out",
        none.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("/nonexistent.csv"), "{}", r.stderr);
    assert!(!none.exists());
}

#[test]
fn report_writes_index_and_every_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rep");
    let r = wbv(&["report", "--out", out.to_str().unwrap(), "--format", "json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let srcs: Vec<&str> = html
        .split("<img src=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    assert!(srcs.len() >= 7, "{srcs:?}");
    for s in srcs {
        let svg = std::fs::read_to_string(out.join(s)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{s}"
        );
    }
    for needle in [
        "backrest 30°",
        "k1",
        "c1",
        "Wk",
        "passenger2",
        "0.8 MPa",
        "Bhardawaj et al.",
        "Ajayi et al. (2023)",
        "Wei et al. (2000)",
        "ISO 2631-5:2004",
        "2018",
        "<nav id=\"contents\">",
        "<section id=\"subject\">",
        "<section id=\"human-models\">",
        "<section id=\"vehicle\">",
        "<section id=\"iso2631\">",
        "<section id=\"multibody\">",
        "<section id=\"conclusion\">",
    ] {
        assert!(
            html.contains(needle) || html.contains(&needle.replace('°', "&deg;")),
            "{needle}"
        );
    }
    // No temporary files left behind.
    assert!(
        std::fs::read_dir(&out).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .ends_with(".tmp"))
    );
}

/// One line on stderr naming `file` and containing `problem`, exit status 2, nothing on stdout.
fn assert_one_line_error(args: &[&str], file: &str, problem: &str) {
    let r = wbv(args);
    assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
    assert!(r.stdout.is_empty(), "{args:?}: stdout {}", r.stdout);
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: {}", r.stderr);
    assert!(lines[0].starts_with("wbv: "), "{}", lines[0]);
    assert!(lines[0].contains(file), "{} lacks {file}", lines[0]);
    assert!(lines[0].contains(problem), "{} lacks {problem}", lines[0]);
}

#[test]
fn errors_are_one_line_naming_file_and_problem() {
    let missing = fixture("models/no_such_model.json");
    assert_one_line_error(
        &["modes", missing.to_str().unwrap()],
        "no_such_model.json",
        "cannot read",
    );
    let bad = fixture("bad/not_json.json");
    assert_one_line_error(&["check", bad.to_str().unwrap()], "not_json.json", "JSON");
    let floating = fixture("bad/floating_body.json");
    assert_one_line_error(
        &["frf", floating.to_str().unwrap()],
        "floating_body.json",
        "not held",
    );
    let nan = fixture("bad/signal_nan.csv");
    assert_one_line_error(&["iso2631", nan.to_str().unwrap()], "signal_nan.csv", "NaN");
    let uneven = fixture("bad/signal_uneven.csv");
    assert_one_line_error(
        &["iso2631", uneven.to_str().unwrap()],
        "signal_uneven.csv",
        "time step",
    );
    let sdof = fixture("models/sdof.json");
    assert_one_line_error(
        &[
            "simulate",
            sdof.to_str().unwrap(),
            "--accel",
            nan.to_str().unwrap(),
        ],
        "signal_nan.csv",
        "line",
    );
    assert_one_line_error(
        &["frf", sdof.to_str().unwrap(), "--output", "head.z"],
        "sdof.json",
        "head.z",
    );
}

#[test]
fn bad_signals_from_the_catalogue_are_rejected() {
    for (file, problem) in [
        ("signal_empty.csv", "no samples"),
        ("signal_header_only.csv", "no samples"),
        ("signal_one_sample.csv", "one sample"),
        ("signal_inf.csv", "not finite"),
        ("signal_non_monotonic.csv", "does not increase"),
        ("signal_repeated_time.csv", "does not increase"),
        ("signal_text.csv", "not a number"),
        ("signal_ragged.csv", "columns"),
        ("signal_one_column.csv", "value column"),
        ("signal_too_slow.csv", "250 Hz"),
    ] {
        let p = fixture(&format!("bad/{file}"));
        assert_one_line_error(&["iso2631", p.to_str().unwrap()], file, problem);
    }
}

#[test]
fn usage_errors_exit_2_on_one_line() {
    let r = wbv(&["frf", "--no-such-option"]);
    assert_eq!(r.code, 2);
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    let r = wbv(&["weighting", "wz"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("wz"), "{}", r.stderr);
    let r = wbv(&["frf", "--help"]);
    assert_eq!(r.code, 0);
    assert!(r.stdout.contains("(Hz)"), "help states units");
}
