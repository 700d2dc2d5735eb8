//! Unit tests of the signal reader: the text rules, WAV, chunks.

use super::*;

fn err(text: &str) -> String {
    format!("{:#}", parse_signal(text, None).unwrap_err())
}

#[test]
fn two_columns_with_header_and_commas() {
    let s = parse_signal("time,accel\n0,1\n0.01,2\n0.02,3\n", None).unwrap();
    assert_eq!(s.values, [1.0, 2.0, 3.0]);
    assert!((s.dt_s - 0.01).abs() < 1e-15);
    assert!((s.sample_rate_hz() - 100.0).abs() < 1e-9);
    assert_eq!(s.column, "accel");
}

#[test]
fn whitespace_separated_without_header() {
    let s = parse_signal("# comment\n0.0 \t 0.5\n0.5   -0.5\n\n1.0 0.25\n", None).unwrap();
    assert_eq!(s.values, [0.5, -0.5, 0.25]);
    assert!((s.dt_s - 0.5).abs() < 1e-15);
    assert_eq!(s.column, "column 2");
}

#[test]
fn rounded_time_stamps_are_tolerated() {
    // 3 kHz stamps rounded to 6 decimals: each step is off by at most 1e-6 s
    // on 3.33e-4 s (0.3 %), inside the 1 % tolerance.
    let text: String = (0..100)
        .map(|i| format!("{:.6},{}\n", i as f64 / 3000.0, i))
        .collect();
    let s = parse_signal(&text, None).unwrap();
    assert!((s.sample_rate_hz() - 3000.0).abs() < 0.01);
}

#[test]
fn stamps_rounded_to_their_printed_digits_are_uniform() {
    // 2048 Hz written to 4 decimals: steps of 0.0004 and 0.0005 s on a
    // true 0.000488 s (18 % off), each within one unit of the last digit.
    let text: String = (0..4096)
        .map(|i| format!("{:.4},{}\n", i as f64 / 2048.0, i % 7))
        .collect();
    let s = parse_signal(&text, None).unwrap();
    // The mean step over 2 s: the rounding of two stamps over 4095 steps.
    let fs = s.sample_rate_hz();
    assert!((fs / 2048.0 - 1.0).abs() < 1e-5, "{fs}");
    // Stamps as coarse as the step show nothing: integers for 0.75 s steps.
    let e = err("0,1\n1,1\n1,1\n2,1\n3,1\n4,1\n");
    assert!(e.contains("does not increase"), "{e}");
    let e = err("0,1\n1,1\n2,1\n4,1\n5,1\n6,1\n");
    assert!(e.contains("line 4") && e.contains("time step 2"), "{e}");
}

#[test]
fn multi_column_by_name_and_index() {
    let text = "t,x,z\n0,1,10\n1,2,20\n";
    assert_eq!(parse_signal(text, Some("z")).unwrap().values, [10.0, 20.0]);
    assert_eq!(parse_signal(text, Some("2")).unwrap().values, [1.0, 2.0]);
    let e = format!("{:#}", parse_signal(text, None).unwrap_err());
    assert!(e.contains("--column"), "{e}");
    let e = format!("{:#}", parse_signal(text, Some("y")).unwrap_err());
    assert!(e.contains("--column y"), "{e}");
    let e = format!("{:#}", parse_signal(text, Some("1")).unwrap_err());
    assert!(e.contains("time column"), "{e}");
    // Several columns in one pass.
    let r = SignalReader::from_bytes(
        text.as_bytes(),
        "f",
        &[Some("z"), Some("x")],
        &ReadOptions::default(),
    )
    .unwrap();
    let s = collect(r).unwrap();
    assert_eq!(s[0].values, [10.0, 20.0]);
    assert_eq!(s[1].values, [1.0, 2.0]);
    assert_eq!(s[1].column, "x");
}

#[test]
fn nan_and_infinity_are_rejected_with_the_line() {
    let e = err("t,a\n0,1\n0.1,NaN\n0.2,1\n");
    assert!(e.contains("line 3") && e.contains("NaN"), "{e}");
    let e = err("0,1\n0.1,inf\n");
    assert!(e.contains("line 2") && e.contains("inf"), "{e}");
}

#[test]
fn uneven_steps_are_rejected_with_line_and_steps() {
    let e = err("0,1\n0.01,1\n0.02,1\n0.04,1\n0.05,1\n");
    assert!(e.contains("line 4") && e.contains("time step 0.02"), "{e}");
}

#[test]
fn empty_and_single_sample_files_are_rejected() {
    assert!(err("").contains("no samples"));
    assert!(err("time,accel\n").contains("no samples"));
    assert!(err("0,1\n").contains("only one sample"));
}

#[test]
fn a_first_row_is_a_header_only_when_it_is_one() {
    // A byte-order mark is not part of the first field.
    let s = parse_signal("\u{feff}0,0.5\n0.1,0.25\n", None).unwrap();
    assert_eq!(s.values, [0.5, 0.25]);
    let s = parse_signal("\u{feff}time,az\n0,0.5\n0.1,0.25\n", None).unwrap();
    assert_eq!(s.column, "az");
    // A trailing comma, a typo: errors at line 1, not a header.
    let e = err("0,0.5,\n0.1,0.25,\n0.2,1,\n");
    assert!(e.contains("line 1"), "{e}");
    let e = err("5O.0,1\n0.1,2\n0.2,3\n");
    assert_eq!(e, "line 1: time `5O.0` is not a number");
    let e = err("0,x1\n0.1,2\n0.2,3\n");
    assert_eq!(e, "line 1: value `x1` is not a number");
}

#[test]
fn semicolons_and_decimal_commas() {
    let s = parse_signal("t;a\n0,000;1,5\n0,001;-2,25\n0,002;3\n", None).unwrap();
    assert_eq!(s.values, [1.5, -2.25, 3.0]);
    assert!((s.sample_rate_hz() - 1000.0).abs() < 1e-6);
    let s = parse_signal("0,000\t1,5\n0,001\t2,5\n", None).unwrap();
    assert_eq!(s.values, [1.5, 2.5]);
    let e = err("t,a\n0,000,1,5\n0,001,2,5\n");
    assert!(e.contains("decimal commas need"), "{e}");
    // Separated by spaces, the decimal commas split the line into three.
    let e = err("t a\n0,000 1,5\n0,001 2,5\n");
    assert_eq!(
        e,
        "line 2: 3 columns, but the header names 2 (decimal commas need `;` or tabs between the fields)"
    );
    // A plain comma-separated mismatch gets no such hint.
    let e = err("t,a\n0.000,1.5,7\n0.001,2.5,7\n");
    assert_eq!(e, "line 2: 3 columns, but the header names 2");
}

#[test]
fn sample_rate_and_unit_options() {
    let o = ReadOptions {
        sample_rate_hz: Some(200.0),
        unit: Unit::StandardGravity,
    };
    let r = SignalReader::from_bytes(b"ax ay\n1 2\n0.5 4\n-1 8\n", "f", &[Some("ay")], &o).unwrap();
    assert_eq!(r.sample_rate_hz().to_bits(), 200f64.to_bits());
    let s = collect(r).unwrap();
    assert_eq!(s[0].values, [2.0 * 9.80665, 4.0 * 9.80665, 8.0 * 9.80665]);
    assert_eq!(s[0].start_s.to_bits(), 0f64.to_bits());
    let o = ReadOptions {
        sample_rate_hz: Some(100.0),
        unit: Unit::MillimetrePerSecondSquared,
    };
    let s = collect(SignalReader::from_bytes(b"1000\n2000\n", "f", &[None], &o).unwrap()).unwrap();
    assert_eq!(s[0].values, [1.0, 2.0]);
    let e = SignalReader::from_bytes(b"1\n2\n", "f", &[None], &ReadOptions::default()).unwrap_err();
    assert!(format!("{e:#}").contains("--sample-rate"), "{e:#}");
}

#[test]
fn wav_recordings_are_read_with_their_rate_and_scale() {
    let spec = hound::WavSpec {
        channels: 2,
        sample_rate: 1024,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut bytes = Cursor::new(Vec::new());
    {
        let mut w = hound::WavWriter::new(&mut bytes, spec).unwrap();
        for k in 0..20_000i32 {
            w.write_sample((k % 100) as i16).unwrap();
            w.write_sample(-16384i16).unwrap();
        }
        w.finalize().unwrap();
    }
    let bytes = bytes.into_inner();
    let o = ReadOptions {
        sample_rate_hz: None,
        unit: Unit::StandardGravity,
    };
    let r = SignalReader::from_bytes(&bytes, "rec.wav", &[Some("2"), Some("1")], &o).unwrap();
    assert_eq!(r.sample_rate_hz().to_bits(), 1024f64.to_bits());
    let s = collect(r).unwrap();
    assert_eq!(s[0].values.len(), 20_000);
    assert!(
        s[0].values
            .iter()
            .all(|&v| v.to_bits() == (-0.5 * 9.80665f64).to_bits())
    );
    assert_eq!(
        s[1].values[99].to_bits(),
        (99.0 / 32768.0 * 9.80665f64).to_bits()
    );
    assert_eq!(s[0].column, "channel 2");
    let e = SignalReader::from_bytes(&bytes, "rec.wav", &[None], &o).unwrap_err();
    assert!(format!("{e:#}").contains("2 channels"), "{e:#}");
}

#[test]
fn chunks_cross_boundaries_and_equal_the_whole_read() {
    // More rows than a chunk, with comments and blank lines between.
    let n = 3 * CHUNK_ROWS + 17;
    let mut text = String::from("time,a,b\n");
    for k in 0..n {
        if k.is_multiple_of(1000) {
            text.push_str("# note\n\n");
        }
        text.push_str(&format!(
            "{:.3},{},{}\n",
            k as f64 * 1e-3,
            (k as f64).sin(),
            k
        ));
    }
    let want_a: Vec<f64> = (0..n).map(|k| (k as f64).sin()).collect();
    let want_b: Vec<f64> = (0..n).map(|k| k as f64).collect();
    let mut r = SignalReader::from_bytes(
        text.as_bytes(),
        "f",
        &[Some("a"), Some("b")],
        &ReadOptions::default(),
    )
    .unwrap();
    assert_eq!(r.len(), n);
    let (mut a, mut b, mut chunks) = (Vec::new(), Vec::new(), 0);
    while let Some(c) = r.next_chunk().unwrap() {
        assert!(c[0].len() <= CHUNK_ROWS);
        a.extend_from_slice(&c[0]);
        b.extend_from_slice(&c[1]);
        chunks += 1;
    }
    assert_eq!(chunks, 4);
    assert_eq!(a, want_a);
    assert_eq!(b, want_b);
    // A bad step in a later chunk names its line.
    let bad = text.replacen("\n20.001,", "\n20.0015,", 1);
    let line = bad.lines().position(|l| l.starts_with("20.0015,")).unwrap() + 1;
    let e = format!("{:#}", parse_signal(&bad, Some("a")).unwrap_err());
    assert!(e.starts_with(&format!("line {line}: time step")), "{e}");
}

#[test]
fn messages_stay_on_one_line_whatever_the_field_holds() {
    // Fuzz finding: a CRLF file with a lost `\n` put a bare `\r` inside a
    // field, and the message carried it (two lines on a terminal).
    let e = err("0,0\r\n0.001,21\r29\r\n");
    assert_eq!(e, "line 2: value `21\\r29` is not a number");
    let e = err("0,1\n0.1,2\u{2028}3\n");
    assert_eq!(e, "line 2: value `2\\u{2028}3` is not a number");
    let e = format!(
        "{:#}",
        parse_signal("t,a\n0,1\n1,2\n", Some("x\ny")).unwrap_err()
    );
    assert_eq!(e, "--column x\\ny: no column of that name in the header");
    // A long field is cut, not echoed whole.
    let long = "x".repeat(1000);
    let e = err(&format!("0,1\n0.1,{long}\n"));
    assert_eq!(
        e,
        format!("line 2: value `{}…` is not a number", "x".repeat(40))
    );
}

#[test]
fn out_of_range_time_steps_are_rejected() {
    // Each step finite, but the span overflows: the mean step was +inf.
    let e = err("-1.7e308,0\n0,1\n1.7e308,2\n");
    assert!(e.contains("time span") && e.contains("out of range"), "{e}");
    // One step overflows on its own.
    let e = err("-1.7e308,0\n1.7e308,1\n");
    assert!(
        e.contains("line 2: time step") && e.contains("out of range"),
        "{e}"
    );
    // Subnormal steps: 1/dt overflows, no finite sampling rate.
    let e = err("0,0\n5e-324,1\n1e-323,2\n");
    assert!(e.contains("too small"), "{e}");
}

#[test]
fn ragged_rows_and_text_in_data_are_rejected() {
    assert!(err("0,1\n0.1,2,3\n").contains("line 2"));
    assert!(err("0,1\n0.1,abc\n").contains("`abc` is not a number"));
    assert!(err("0,1\n0,2\n").contains("does not increase"));
}

/// What [`read_all`] reads: samples, start and step (bits), the values (bits).
type Whole = (usize, u64, u64, Vec<Vec<u64>>);

/// Every chunk of a reader: its sampling and its values, or the error.
fn read_all(r: Result<SignalReader<'_>>) -> Result<Whole> {
    let mut r = r?;
    let (len, start, dt) = (r.len(), r.start_s().to_bits(), r.dt_s().to_bits());
    let mut values = vec![Vec::new(); r.column_names().len()];
    while let Some(chunk) = r.next_chunk()? {
        for (v, c) in values.iter_mut().zip(chunk) {
            v.extend(c.iter().map(|x| x.to_bits()));
        }
    }
    Ok((len, start, dt, values))
}

#[test]
fn a_checked_file_read_once_or_twice_equals_the_plain_read() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("seat.csv");
    let n = 3 * CHUNK_ROWS + 17;
    // Data from line 3; row `bad` replaced by `with`.
    let record = |bad: usize, with: &str| {
        let mut text = String::from("# a record\ntime,a,b\n");
        for k in 0..n {
            let t = k as f64 * 1e-3;
            if k == bad {
                text.push_str(&format!("{t:.4},{with},{k}\n"));
            } else {
                text.push_str(&format!("{t:.4},{},{:e}\n", (k as f64).sin(), k as f64));
            }
        }
        text
    };
    let cols = [Some("b"), Some("a")];
    let o = ReadOptions::default();
    let checked =
        |keep: usize| read_all(SignalReader::open_file(&path, &cols, &o, Some((1e5, keep))));
    let name = path.display().to_string();
    // A file's rows are read on two threads, bytes in memory on one.
    let in_memory =
        |text: &str| read_all(SignalReader::from_bytes(text.as_bytes(), &name, &cols, &o));
    std::fs::write(&path, record(n, "")).unwrap();
    let plain = read_all(SignalReader::open(&path, &cols, &o)).unwrap();
    assert_eq!(in_memory(&record(n, "")).unwrap(), plain);
    assert_eq!(plain.0, n);
    assert_eq!(plain.3[1].len(), n);
    for keep in [usize::MAX, 2 * n, 2 * n - 1, 0] {
        assert_eq!(checked(keep).unwrap(), plain, "keep {keep}");
    }
    // A bad line late in the file: the same message either way.
    std::fs::write(&path, record(20_000, "x1")).unwrap();
    let want = format!("{name}: line 20003: value `x1` is not a number");
    let e = read_all(SignalReader::open(&path, &cols, &o)).unwrap_err();
    assert_eq!(format!("{e:#}"), want);
    let e = in_memory(&record(20_000, "x1")).unwrap_err();
    assert_eq!(format!("{e:#}"), want);
    for keep in [usize::MAX, 0] {
        assert_eq!(
            format!("{:#}", checked(keep).unwrap_err()),
            want,
            "keep {keep}"
        );
    }
    // A value beyond the bound: refused by the checking pass only.
    std::fs::write(&path, record(15_000, "2e5")).unwrap();
    assert!(read_all(SignalReader::open(&path, &cols, &o)).is_ok());
    let want = format!(
        "{}: line 15003: value 200000 m/s² is beyond the ±100000 m/s² an acceleration record may hold",
        path.display()
    );
    for keep in [usize::MAX, 0] {
        assert_eq!(
            format!("{:#}", checked(keep).unwrap_err()),
            want,
            "keep {keep}"
        );
    }
}

#[test]
fn a_checked_float_wav_refuses_a_value_beyond_the_bound() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("seat.wav");
    let spec = hound::WavSpec {
        channels: 2,
        sample_rate: 1000,
        bits_per_sample: 32,
        sample_format: hound::SampleFormat::Float,
    };
    let write = |big: Option<usize>| {
        let mut w = hound::WavWriter::create(&path, spec).unwrap();
        for k in 0..2 * CHUNK_ROWS + 5 {
            let v = (k as f32 * 0.01).sin();
            w.write_sample(v).unwrap();
            w.write_sample(if big == Some(k) { -3e5 } else { 2.0 * v })
                .unwrap();
        }
        w.finalize().unwrap();
    };
    write(None);
    let cols = [Some("2")];
    let o = ReadOptions::default();
    let plain = read_all(SignalReader::open(&path, &cols, &o)).unwrap();
    assert_eq!(plain.3[0].len(), 2 * CHUNK_ROWS + 5);
    for keep in [usize::MAX, 0] {
        let checked = read_all(SignalReader::open_file(&path, &cols, &o, Some((1e5, keep))));
        assert_eq!(checked.unwrap(), plain, "keep {keep}");
    }
    write(Some(CHUNK_ROWS + 3));
    // Frame 8196 (from 1), channel 2: interleaved sample 2 × 8195 + 2.
    let want = format!(
        "{}: sample 16392: value -300000 m/s² is beyond the ±100000 m/s² an acceleration record may hold",
        path.display()
    );
    for keep in [usize::MAX, 0] {
        let e = read_all(SignalReader::open_file(&path, &cols, &o, Some((1e5, keep))));
        assert_eq!(format!("{:#}", e.unwrap_err()), want, "keep {keep}");
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(400))]

    /// Lines of ASCII text are read from their bytes; the same lines ending
    /// in a no-break space (white space to `str::trim`, so the same content)
    /// are read as text. Both give the same signal, or the same message.
    #[test]
    fn ascii_lines_read_as_bytes_equal_the_text_route(
        lines in proptest::collection::vec("[0-9.,;\t\x0b\x0c\r eE+#x-]{0,14}", 1..40),
        timed in proptest::bool::ANY,
    ) {
        let mut text = String::new();
        for (k, l) in lines.iter().enumerate() {
            // Mostly well-formed rows, with the random lines between.
            if k % 3 == 0 {
                text.push_str(l);
            } else {
                text.push_str(&format!("{}{}{}", k as f64 * 0.01, [",", ";", "\t", " "][k % 4], l));
            }
            text.push('\n');
        }
        let slow: String = text.lines().map(|l| format!("{l}\u{a0}\n")).collect();
        let o = ReadOptions { sample_rate_hz: (!timed).then_some(100.0), unit: Unit::default() };
        let read = |t: &str| -> std::result::Result<Whole, String> {
            read_all(SignalReader::from_bytes(t.as_bytes(), "f", &[Some("2")], &o))
                .map_err(|e| format!("{e:#}"))
        };
        proptest::prop_assert_eq!(read(&text), read(&slow));
    }
}

/// The lines of `text` as the line rules see them: numbered from 1,
/// without `\n` or `\r\n`.
fn numbered_lines(text: &[u8]) -> Vec<(usize, &[u8])> {
    text.split_inclusive(|&b| b == b'\n')
        .map(|l| match l.strip_suffix(b"\n") {
            Some(l) => l.strip_suffix(b"\r").unwrap_or(l),
            None => l,
        })
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .collect()
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(1000))]

    /// A block of lines read in one scan where the rows are plain equals the
    /// same lines read one by one by the general rules: the same rows, or the
    /// same rows up to the same message.
    #[test]
    fn plain_rows_read_in_one_scan_equal_the_line_rules(
        lines in proptest::collection::vec(proptest::collection::vec(proptest::prop_oneof![
            6 => "-?[0-9]{1,3}[.]?[0-9]{0,4}",
            2 => "[+-]?[0-9][.][0-9]{0,3}[eE][+-]?[0-9]{1,3}",
            1 => "[a-z_]{1,3}",
            1 => "#[0-9x]{0,3}|-?inf|NaN",
            2 => "[0-9.,;\t\r eE+#x-]{0,9}",
        ], 3), 1..30),
        separator in 0..3usize,
        timed in proptest::bool::ANY,
        crlf in proptest::bool::ANY,
        last_ending in proptest::bool::ANY,
    ) {
        let (sep, separator) = [
            (",", fields::Separator::Comma),
            (";", fields::Separator::Semicolon),
            (" ", fields::Separator::Whitespace),
        ][separator];
        let ending = if crlf { "\r\n" } else { "\n" };
        // Rows of three fields, the middle one not read: mostly numbers, some
        // names and random bytes in every place.
        let mut text = String::new();
        for row in &lines {
            text.push_str(&row.join(sep));
            text.push_str(ending);
        }
        if !last_ending {
            text.truncate(text.len() - ending.len());
        }
        let rows = rows::Rows::new(timed, 9.80665, 3, vec![2], separator);
        let mut one_scan = rows::Parsed::default();
        one_scan.clear(1);
        let scanned = rows
            .clone()
            .read_lines(text.as_bytes(), 1, &mut one_scan)
            .map_err(|e| format!("{e:#}"));
        let mut by_line = rows::Parsed::default();
        by_line.clear(1);
        let mut general = rows.without_plain_rows();
        let mut read = Ok(());
        for (lineno, line) in numbered_lines(text.as_bytes()) {
            if let Err(e) = general.read(line, lineno, &mut by_line) {
                read = Err(format!("{e:#}"));
                break;
            }
        }
        proptest::prop_assert_eq!(scanned, read);
        proptest::prop_assert_eq!(one_scan, by_line);
    }

    /// The first pass counts the data lines and finds the last one as the
    /// line rule classifies each line, whatever the buffer's size.
    #[test]
    fn the_first_pass_counts_lines_as_the_line_rule(
        lines in proptest::collection::vec("[0-9#\t\r x-]{0,6}", 0..60),
        capacity in 1..40usize,
        last_ending in proptest::bool::ANY,
    ) {
        let mut text = lines.join("\n");
        if last_ending {
            text.push('\n');
        }
        let count = text::Prepass::count(std::io::BufReader::with_capacity(
            capacity,
            text.as_bytes(),
        ))
        .unwrap();
        let data: Vec<&[u8]> = numbered_lines(text.as_bytes())
            .into_iter()
            .filter(|&(lineno, line)| text::is_data(line, lineno))
            .map(|(_, line)| line)
            .collect();
        proptest::prop_assert_eq!(count.data_lines, data.len());
        let last_time = data.last().and_then(|l| {
            let first = std::str::from_utf8(l).ok()?.split_whitespace().next()?;
            fields::number(first.as_bytes(), false)
        });
        proptest::prop_assert_eq!(count.last_time, last_time);
    }

    /// A file counted in two halves at once counts as one pass over it,
    /// wherever its middle falls.
    #[test]
    fn a_file_counted_in_halves_counts_as_one_pass(
        lines in proptest::collection::vec("[0-9#\t\r x-]{0,6}", 0..60),
        last_ending in proptest::bool::ANY,
    ) {
        let mut text = lines.join("\n");
        if last_ending {
            text.push('\n');
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.csv");
        std::fs::write(&path, &text).unwrap();
        let open = || std::fs::File::open(&path).map_err(|e| anyhow!("{e}"));
        let halves = text::Prepass::count_split(&open, 1).unwrap();
        let whole = text::Prepass::count(text.as_bytes()).unwrap();
        proptest::prop_assert_eq!(halves.data_lines, whole.data_lines);
        proptest::prop_assert_eq!(halves.last_time, whole.last_time);
    }
}
