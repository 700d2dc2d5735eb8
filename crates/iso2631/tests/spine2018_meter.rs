//! The streaming ISO 2631-5:2018 meter against the whole-record transform.

use wbv_iso2631::{Error, Exposure, RecordExtension, Sex, Spine2018Meter, spine_2018};

/// Vertical seat acceleration (m/s²): a 3 Hz ride, pseudo-random roughness
/// and a 40 m/s² half-sine shock (60 ms) every 2.5 s.
fn ride(fs: f64, seconds: f64) -> Vec<f64> {
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut noise = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    (0..(fs * seconds) as usize)
        .map(|i| {
            let t = i as f64 / fs;
            let s = t % 2.5 - 1.0;
            let shock = if (0.0..0.06).contains(&s) {
                40.0 * (std::f64::consts::PI * s / 0.06).sin()
            } else {
                0.0
            };
            2.0 * (2.0 * std::f64::consts::PI * 3.0 * t).sin() + noise() + shock
        })
        .collect()
}

/// Pieces of changing length give the whole record's D_z, S_d and injury
/// probability, midway and at the end. Tolerance: the two periodize the
/// impulse response differently (record length vs block length); the tail
/// beyond 4 s is below 5e-12, but the analog H cut off at the Nyquist
/// frequency leaves a slowly decaying ripple of relative size |H(fs/2)|,
/// 6.7e-5 at 256 Hz and below 1e-9 from 1 kHz up.
#[test]
fn streamed_assessment_equals_the_whole_record() {
    for (fs, tol) in [(256.0, 1e-6), (1000.0, 1e-9), (2048.0, 1e-9)] {
        let z = ride(fs, 21.0);
        let exposure = Exposure::hours(6.0);
        let mut meter = Spine2018Meter::new(fs).unwrap();
        let sizes = [1usize, 13, 4096, 77, 30_001, 2];
        let (mut start, mut k, mut midway) = (0, 0, false);
        while start < z.len() {
            let end = (start + sizes[k % sizes.len()]).min(z.len());
            meter.push(&z[start..end]).unwrap();
            start = end;
            k += 1;
            if !midway && start >= z.len() / 2 {
                let whole = spine_2018(
                    &z[..start],
                    fs,
                    RecordExtension::FromRest,
                    Sex::Female,
                    exposure,
                )
                .unwrap();
                let got = meter.report(Sex::Female, exposure).unwrap();
                let rel = (got.d_z - whole.d_z).abs() / whole.d_z;
                assert!(
                    rel < tol,
                    "{fs} Hz midway: D_z {} vs {} ({rel:e})",
                    got.d_z,
                    whole.d_z
                );
                midway = true;
            }
        }
        assert_eq!(meter.samples(), z.len() as u64);
        let whole = spine_2018(&z, fs, RecordExtension::FromRest, Sex::Male, exposure).unwrap();
        let got = meter.report(Sex::Male, exposure).unwrap();
        assert!(whole.d_z > 10.0, "a dose to compare: {}", whole.d_z);
        for (name, a, b) in [
            ("d_z", got.d_z, whole.d_z),
            ("s_d", got.s_d, whole.s_d),
            ("r_factor", got.r_factor, whole.r_factor),
            (
                "injury probability",
                got.injury_probability,
                whole.injury_probability,
            ),
        ] {
            let rel = (a - b).abs() / b.abs();
            assert!(rel < 6.0 * tol, "{fs} Hz {name}: {a} vs {b} ({rel:e})");
        }
        assert_eq!(got.edition, whole.edition);
    }
}

#[test]
fn bad_input_is_refused_and_changes_nothing() {
    assert!(matches!(
        Spine2018Meter::new(200.0),
        Err(Error::SampleRateTooLow { .. })
    ));
    let mut meter = Spine2018Meter::new(1000.0).unwrap();
    assert!(matches!(
        meter.report(Sex::Male, Exposure::hours(1.0)),
        Err(Error::EmptySignal { .. })
    ));
    let z = ride(1000.0, 3.0);
    meter.push(&z[..1000]).unwrap();
    let before = meter.report(Sex::Male, Exposure::hours(1.0)).unwrap();
    let mut bad = z[1000..2000].to_vec();
    bad[5] = f64::INFINITY;
    match meter.push(&bad) {
        Err(Error::NonFiniteSample {
            signal: "z",
            index: 1005,
            ..
        }) => {}
        other => panic!("{other:?}"),
    }
    assert_eq!(meter.samples(), 1000);
    assert_eq!(
        meter.report(Sex::Male, Exposure::hours(1.0)).unwrap(),
        before
    );
}
