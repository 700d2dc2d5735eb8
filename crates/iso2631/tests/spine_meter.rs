//! The streaming ISO 2631-5:2004 meter against the whole-record evaluation.

use wbv_iso2631::{Error, Exposure, SedMeter, sed_2004};

/// Three axes of a rough ride with shocks: a few tones plus a deterministic
/// pseudo-random part and sharp vertical bumps (m/s²).
fn ride(fs: f64, seconds: f64) -> [Vec<f64>; 3] {
    let n = (fs * seconds) as usize;
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut noise = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let tone =
        |f: f64, a: f64, i: usize| a * (2.0 * std::f64::consts::PI * f * i as f64 / fs).sin();
    let mut axes = [
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    ];
    for i in 0..n {
        let bump = if i % (fs as usize) < (fs as usize) / 50 {
            12.0
        } else {
            0.0
        };
        axes[0].push(tone(1.7, 0.8, i) + 0.6 * noise());
        axes[1].push(tone(2.3, 0.5, i) + 0.4 * noise());
        axes[2].push(tone(4.1, 1.5, i) + noise() + bump);
    }
    axes
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Pieces of odd, changing lengths (1 sample up to several seconds) give the
/// doses and S_ed of the whole record, at the rate of the models, at a rate
/// with an integer ratio and at one without; so does a report taken midway.
#[test]
fn streamed_doses_equal_the_whole_record() {
    for fs in [160.0, 640.0, 1000.0, 2560.0] {
        let [x, y, z] = ride(fs, 12.0);
        let exposure = Exposure::hours(4.0);
        let mut meter = SedMeter::new(fs, true, true).unwrap();
        let sizes = [1usize, 7, 160, 999, 1, 4096, 33, 12_345];
        let (mut start, mut k) = (0, 0);
        let half = z.len() / 2;
        let mut checked_half = false;
        while start < z.len() {
            let end = (start + sizes[k % sizes.len()]).min(z.len());
            meter
                .push(Some(&x[start..end]), Some(&y[start..end]), &z[start..end])
                .unwrap();
            start = end;
            k += 1;
            if !checked_half && start >= half {
                let whole = sed_2004(
                    Some(&x[..start]),
                    Some(&y[..start]),
                    &z[..start],
                    fs,
                    exposure,
                )
                .unwrap();
                let got = meter.report(exposure).unwrap();
                assert!(
                    rel(got.s_ed, whole.s_ed) < 1e-12,
                    "{fs} Hz midway: {} vs {}",
                    got.s_ed,
                    whole.s_ed
                );
                checked_half = true;
            }
        }
        assert_eq!(meter.samples(), z.len() as u64);
        let whole = sed_2004(Some(&x), Some(&y), &z, fs, exposure).unwrap();
        let got = meter.report(exposure).unwrap();
        // The same recursions on the same samples: equal to rounding.
        for (name, a, b) in [
            ("d_x", got.d_x.unwrap(), whole.d_x.unwrap()),
            ("d_y", got.d_y.unwrap(), whole.d_y.unwrap()),
            ("d_z", got.d_z, whole.d_z),
            ("s_ed", got.s_ed, whole.s_ed),
            ("r_factor", got.r_factor, whole.r_factor),
        ] {
            assert!(rel(a, b) < 1e-12, "{fs} Hz {name}: {a} vs {b}");
        }
        assert!(whole.d_z > 1.0, "a dose to compare: {}", whole.d_z);
        assert_eq!(got.risk, whole.risk);
        assert!(rel(got.measured_s, whole.measured_s) < 1e-15);
    }
}

/// Wrong calls are refused with the axis, the index in the whole stream
/// and the value, and leave the meter as it was.
#[test]
fn bad_pushes_are_refused_and_change_nothing() {
    let fs = 500.0;
    let [x, _, z] = ride(fs, 2.0);
    let mut meter = SedMeter::new(fs, true, false).unwrap();
    meter.push(Some(&x[..100]), None, &z[..100]).unwrap();
    let before = meter.report(Exposure::hours(8.0)).unwrap();
    assert!(matches!(
        meter.push(None, None, &z[100..200]),
        Err(Error::AxisPresence {
            axis: "x",
            meter_has: true
        })
    ));
    assert!(matches!(
        meter.push(Some(&x[100..200]), Some(&x[100..200]), &z[100..200]),
        Err(Error::AxisPresence {
            axis: "y",
            meter_has: false
        })
    ));
    assert!(matches!(
        meter.push(Some(&x[100..150]), None, &z[100..200]),
        Err(Error::LengthMismatch {
            signal: "x",
            len: 50,
            expected: 100
        })
    ));
    let mut bad = z[100..200].to_vec();
    bad[17] = f64::NAN;
    match meter.push(Some(&x[100..200]), None, &bad) {
        Err(Error::NonFiniteSample {
            signal: "z",
            index: 117,
            value,
        }) => assert!(value.is_nan()),
        other => panic!("{other:?}"),
    }
    assert_eq!(meter.samples(), 100);
    assert_eq!(meter.report(Exposure::hours(8.0)).unwrap(), before);
    let msg = SedMeter::new(100.0, false, false).unwrap_err().to_string();
    assert!(msg.contains("100 Hz") && msg.contains("160"), "{msg}");
    assert!(matches!(
        SedMeter::new(1000.0, false, false)
            .unwrap()
            .report(Exposure::hours(8.0)),
        Err(Error::EmptySignal { .. })
    ));
}
