//! The calibrated seated 9-DoF model against Bhardawaj et al.'s published STHT peaks,
//! computed afresh from the parameters stored in the calibration fixture.

use wbv_anthropometry::{
    BHARDAWAJ_TARGETS, Backrest, DirectResponse, STHT_BAND_HZ, Seated9Params, Subject, seated_9dof,
    seated_9dof_peaks,
};

/// Targets the shared-parameter fit meets (±5 %, ±0.5 Hz).
const MET: [Backrest; 2] = [Backrest::None, Backrest::Angle(30.0)];
/// Targets it misses by a little (0°: −5.7 % magnitude; 15°: +5.5 %).
const NOT_MET: [Backrest; 2] = [Backrest::Angle(0.0), Backrest::Angle(15.0)];

fn fixture() -> serde_json::Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/calibration/seated_9dof.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn fixture_params() -> Seated9Params {
    serde_json::from_value(fixture()["params"].clone()).unwrap()
}

#[test]
fn library_default_is_the_fixture_calibration() {
    assert_eq!(fixture_params(), Seated9Params::default());
    let subject: Subject = serde_json::from_value(fixture()["subject"].clone()).unwrap();
    assert_eq!(subject, Subject::default());
}

#[test]
fn calibrated_peaks_against_bhardawaj() {
    // Oracle: Bhardawaj et al.'s reported peaks (BHARDAWAJ_TARGETS); tolerance ±5 % in
    // magnitude and ±0.5 Hz, the acceptance band.
    let peaks =
        seated_9dof_peaks(&Subject::default(), &fixture_params(), &BHARDAWAJ_TARGETS).unwrap();
    for p in &peaks {
        println!(
            "{:?}: {:.4} at {:.3} Hz vs {:.4} at {} Hz",
            p.target.backrest,
            p.magnitude,
            p.frequency_hz,
            p.target.magnitude,
            p.target.frequency_hz
        );
    }
    let get = |b: Backrest| peaks.iter().find(|p| p.target.backrest == b).unwrap();
    // Met by the shared-parameter fit:
    for b in MET {
        let p = get(b);
        assert!(p.within_tolerance(), "{b:?}: {p:?}");
    }
    // Not met (see docs/validation.md, "Human models"): still within twice the band.
    for b in NOT_MET {
        let p = get(b);
        assert!(p.magnitude_error().abs() <= 0.10, "{b:?}: {p:?}");
        assert!(p.frequency_error_hz().abs() <= 1.0, "{b:?}: {p:?}");
    }
    // Trends the study reports: every backrest lowers the peak, and 30° is lowest.
    let none = get(Backrest::None).magnitude;
    for b in [0.0, 15.0, 30.0] {
        assert!(get(Backrest::Angle(b)).magnitude < none);
    }
    assert!(get(Backrest::Angle(30.0)).magnitude < get(Backrest::Angle(0.0)).magnitude);
}

#[test]
fn fixture_records_the_peaks_it_claims() {
    let fresh =
        seated_9dof_peaks(&Subject::default(), &fixture_params(), &BHARDAWAJ_TARGETS).unwrap();
    let stored = fixture()["peaks"].as_array().unwrap().clone();
    assert_eq!(stored.len(), fresh.len());
    for (s, f) in stored.iter().zip(&fresh) {
        // Same computation: agreement to the peak search's resolution.
        assert!((s["magnitude"].as_f64().unwrap() - f.magnitude).abs() < 1e-9);
        assert!((s["frequency_hz"].as_f64().unwrap() - f.frequency_hz).abs() < 1e-6);
        assert_eq!(
            s["within_tolerance"].as_bool().unwrap(),
            f.within_tolerance()
        );
    }
}

/// Local maxima of |T| seat → head.z on a uniform 1e-4 Hz grid over the band
/// (a second search, independent of the solver's), highest first: frequency
/// and magnitude.
fn dense_grid_maxima(r: &DirectResponse) -> Vec<(f64, f64)> {
    let (lo, hi) = STHT_BAND_HZ;
    let n = ((hi - lo) / 1e-4).round() as usize;
    let freqs: Vec<f64> = (0..=n)
        .map(|k| lo + (hi - lo) * k as f64 / n as f64)
        .collect();
    let t: Vec<f64> = r
        .frequency_response()
        .transmissibility("seat", "head.z", &freqs)
        .unwrap()
        .iter()
        .map(|z| z.norm())
        .collect();
    let mut maxima: Vec<(f64, f64)> = (0..=n)
        .filter(|&k| (k == 0 || t[k] > t[k - 1]) && (k == n || t[k] >= t[k + 1]))
        .map(|k| (freqs[k], t[k]))
        .collect();
    maxima.sort_by(|a, b| b.1.total_cmp(&a.1));
    maxima
}

#[test]
fn calibration_peaks_are_the_dense_grid_maxima() {
    // Oracle: a 1e-4 Hz grid (each of its maxima is below the true one by
    // ~1e-9 here). At 30° |T| has two maxima 1.8e-7 apart in height (near 4.62
    // and 5.71 Hz): the peak must be the higher one and `peaks` must report
    // the other as its twin; elsewhere no second maximum comes within 1 %.
    let params = fixture_params();
    for t in BHARDAWAJ_TARGETS {
        let model = seated_9dof(&Subject::default(), t.backrest, &params).unwrap();
        let r = DirectResponse::new(&model).unwrap();
        let grid = dense_grid_maxima(&r);
        let near = |p: &wbv_anthropometry::Peak, (f, v): (f64, f64)| {
            (p.frequency_hz - f).abs() < 1e-4 && p.magnitude >= v && p.magnitude - v < 1e-8
        };
        let p = r
            .peak("seat", "head.z", STHT_BAND_HZ.0, STHT_BAND_HZ.1)
            .unwrap();
        assert!(
            near(&p, grid[0]),
            "{:?}: {p:?} against {grid:?}",
            t.backrest
        );
        let (lo, hi) = STHT_BAND_HZ;
        let both = wbv_solver::peaks(r.frequency_response(), "seat", "head.z", lo, hi).unwrap();
        assert_eq!(both.peak, p);
        let second_within_1_percent = grid.len() > 1 && grid[1].1 >= 0.99 * grid[0].1;
        assert_eq!(
            both.twin.is_some(),
            second_within_1_percent,
            "{:?}",
            t.backrest
        );
        assert_eq!(second_within_1_percent, t.backrest == Backrest::Angle(30.0));
        if let Some(twin) = both.twin {
            assert!(near(&twin, grid[1]), "{twin:?} against {grid:?}");
        }
    }
}
