//! Writing results: tables, CSV, JSON on stdout; atomic files.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow};
use serde_json::Value;

use crate::cli::Format;

/// A rectangular result: named columns of numbers or text.
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Column names (CSV header).
    pub columns: Vec<String>,
    /// Rows, each as long as `columns`.
    pub rows: Vec<Vec<Cell>>,
}

/// One table cell.
#[derive(Debug, Clone)]
pub enum Cell {
    /// A number, written with full precision in CSV and 6 significant digits in tables.
    Num(f64),
    /// Text.
    Text(String),
}

impl From<f64> for Cell {
    fn from(v: f64) -> Self {
        Cell::Num(v)
    }
}

impl From<&str> for Cell {
    fn from(v: &str) -> Self {
        Cell::Text(v.to_string())
    }
}

impl From<String> for Cell {
    fn from(v: String) -> Self {
        Cell::Text(v)
    }
}

impl Table {
    /// A table with these column names and no rows.
    pub fn new<S: AsRef<str>>(columns: &[S]) -> Self {
        Table {
            columns: columns.iter().map(|c| c.as_ref().to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row.
    pub fn push(&mut self, row: Vec<Cell>) {
        debug_assert_eq!(row.len(), self.columns.len());
        self.rows.push(row);
    }

    /// Fails on the first number that is NaN or infinite, naming its row
    /// (the first text cell, else the row number) and column.
    pub fn check_finite(&self) -> Result<()> {
        for (r, row) in self.rows.iter().enumerate() {
            for (j, cell) in row.iter().enumerate() {
                if let Cell::Num(v) = cell
                    && !v.is_finite()
                {
                    let label = row
                        .iter()
                        .find_map(|c| match c {
                            Cell::Text(t) => Some(t.clone()),
                            Cell::Num(_) => None,
                        })
                        .unwrap_or_else(|| format!("row {}", r + 1));
                    let column = self.columns.get(j).map_or("?", String::as_str);
                    return Err(anyhow!(
                        "result `{label}`, `{column}` is {v}: the input is beyond what can be \
                         computed in double precision, so no result is printed"
                    ));
                }
            }
        }
        Ok(())
    }

    /// Rows as JSON objects keyed by column name.
    pub fn to_json(&self) -> Value {
        Value::Array(
            self.rows
                .iter()
                .map(|row| {
                    let map = self
                        .columns
                        .iter()
                        .zip(row)
                        .map(|(k, c)| (k.clone(), cell_json(c)))
                        .collect();
                    Value::Object(map)
                })
                .collect(),
        )
    }

    /// CSV text with a header line.
    pub fn to_csv(&self) -> Result<String> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&self.columns)?;
        for row in &self.rows {
            w.write_record(row.iter().map(cell_csv))?;
        }
        let bytes = w.into_inner().map_err(|e| anyhow!("{e}"))?;
        Ok(String::from_utf8(bytes)?)
    }

    /// Aligned columns for a terminal.
    pub fn to_text(&self) -> String {
        let cells: Vec<Vec<String>> = self
            .rows
            .iter()
            .map(|r| r.iter().map(cell_text).collect())
            .collect();
        let widths: Vec<usize> = (0..self.columns.len())
            .map(|j| {
                cells
                    .iter()
                    .map(|r| r[j].chars().count())
                    .chain(std::iter::once(self.columns[j].chars().count()))
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut out = String::new();
        let line = |out: &mut String, items: &[String]| {
            let parts: Vec<String> = items
                .iter()
                .zip(&widths)
                .map(|(s, w)| format!("{s:>w$}"))
                .collect();
            out.push_str(parts.join("  ").trim_end());
            out.push('\n');
        };
        line(&mut out, &self.columns);
        for r in &cells {
            line(&mut out, r);
        }
        out
    }
}

fn cell_json(c: &Cell) -> Value {
    match c {
        Cell::Num(v) => num(*v),
        Cell::Text(s) => Value::String(s.clone()),
    }
}

fn cell_csv(c: &Cell) -> String {
    match c {
        Cell::Num(v) => fmt_full(*v),
        Cell::Text(s) => s.clone(),
    }
}

/// A number in the fewest digits that read back as the same `f64`: whole
/// numbers below 10^15 as integers (`3`, `-0`), others shortest round-trip
/// (`0.001`, `2.371692252312041e-20`, `1e+300`; the `zmij` crate); non-finite
/// as `NaN`, `inf`, `-inf`.
pub fn fmt_full(v: f64) -> String {
    let mut s = String::new();
    push_full(&mut s, v);
    s
}

/// [`fmt_full`] appended to `out`.
pub fn push_full(out: &mut String, v: f64) {
    // An integer below 1e15 in magnitude (exact in an i64 and back).
    if v.abs() < 1e15 && v - (v as i64) as f64 == 0.0 {
        if v == 0.0 && v.is_sign_negative() {
            out.push_str("-0");
        } else {
            // Exact: |v| < 2^53.
            use std::fmt::Write as _;
            let _ = write!(out, "{}", v as i64);
        }
    } else if v.is_finite() {
        out.push_str(zmij::Buffer::new().format_finite(v));
    } else {
        out.push_str(&format!("{v}"));
    }
}

fn cell_text(c: &Cell) -> String {
    match c {
        Cell::Num(v) => fmt_sig(*v),
        Cell::Text(s) => s.clone(),
    }
}

/// A number with 6 significant digits, for reading.
pub fn fmt_sig(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".to_string();
    }
    let a = v.abs();
    if (1e-4..1e6).contains(&a) {
        let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.5e}")
    }
}

/// A JSON number; non-finite values become `null` (JSON has no NaN).
pub fn num(v: f64) -> Value {
    serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)
}

/// Writes one result to stdout in the chosen format. `json` is used for
/// `--format json`, `table` for `csv` and `table`.
///
/// A result that is not a finite number is never printed: the first one
/// found is an error naming it (the input was beyond what can be computed).
pub fn emit(format: Format, json: &Value, table: &Table) -> Result<()> {
    table.check_finite()?;
    let text = match format {
        Format::Json => {
            let mut s = serde_json::to_string_pretty(json)?;
            s.push('\n');
            s
        }
        Format::Csv => table.to_csv()?,
        Format::Table => table.to_text(),
    };
    print_stdout(&text)
}

/// Prints to stdout; a closed pipe (`| head`) ends quietly. Any other
/// failure — stdout closed (`>&-`), a full disk — is an error (exit status
/// 2): the result did not arrive. The standard library's stdout takes a
/// closed descriptor for success, so the text goes through a duplicate of it.
pub fn print_stdout(text: &str) -> Result<()> {
    write_stdout(text.as_bytes()).map(|_| ())
}

/// [`print_stdout`] for bytes; `Ok(false)` when the reader went away.
fn write_stdout(bytes: &[u8]) -> Result<bool> {
    use std::os::fd::AsFd;
    if CAPTURED.with(|c| {
        c.borrow_mut()
            .as_mut()
            .map(|buf| buf.extend_from_slice(bytes))
            .is_some()
    }) {
        return Ok(true);
    }
    let out = std::io::stdout();
    let lock = out.lock();
    let fd = lock
        .as_fd()
        .try_clone_to_owned()
        .map_err(|e| anyhow!("stdout: cannot write the result: {e}"))?;
    let mut file = fs::File::from(fd);
    match file.write_all(bytes).and_then(|()| file.flush()) {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(false),
        Err(e) => Err(anyhow!("stdout: cannot write the result: {e}")),
    }
}

/// Rows of numbers written to stdout as they are computed, through one
/// buffer of [`ROW_BUFFER`] bytes: CSV (shortest round-trip numbers), JSON
/// (an array of objects, as [`emit`] writes a table) or aligned columns of
/// fixed width. As with [`emit`], a number that is not finite is never
/// printed: it ends the output with an error naming its row and column.
#[derive(Debug)]
pub struct RowWriter {
    format: Format,
    columns: Vec<String>,
    buffer: String,
    /// The second half of a block of rows, formatted beside the first.
    spare: String,
    rows: usize,
    /// The reader went away (`| head`): the rest is dropped quietly.
    closed: bool,
}

/// Bytes a [`RowWriter`] gathers before it writes them out.
pub const ROW_BUFFER: usize = 1 << 20;

/// Rows from which [`RowWriter::rows`] formats CSV on two threads.
const PARALLEL_ROWS: usize = 1024;

/// Width of a number in the aligned table of a [`RowWriter`] (`-1.23457e-10`).
const NUMBER_WIDTH: usize = 12;

impl RowWriter {
    /// A writer for rows of `columns` in `format`; the header is the first
    /// thing written.
    pub fn new<S: AsRef<str>>(format: Format, columns: &[S]) -> Result<RowWriter> {
        let columns: Vec<String> = columns.iter().map(|c| c.as_ref().to_string()).collect();
        let buffer = match format {
            Format::Csv => {
                let mut h = csv::Writer::from_writer(Vec::new());
                h.write_record(&columns)?;
                let bytes = h.into_inner().map_err(|e| anyhow!("{e}"))?;
                String::from_utf8(bytes)?
            }
            Format::Json => "[".to_string(),
            Format::Table => {
                let parts: Vec<String> = columns
                    .iter()
                    .map(|c| format!("{c:>width$}", width = NUMBER_WIDTH.max(c.chars().count())))
                    .collect();
                let mut line = parts.join("  ").trim_end().to_string();
                line.push('\n');
                line
            }
        };
        Ok(RowWriter {
            format,
            columns,
            buffer,
            spare: String::new(),
            rows: 0,
            closed: false,
        })
    }

    /// Writes one row (as many numbers as columns).
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        if let Some((j, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            let column = self.columns.get(j).map_or("?", String::as_str);
            return Err(anyhow!(
                "result row {}, `{column}` is {v}: the input is beyond what can be \
                 computed in double precision, so the output stops here",
                self.rows + 1
            ));
        }
        let out = &mut self.buffer;
        match self.format {
            Format::Csv => {
                for (i, v) in values.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    push_full(out, *v);
                }
                out.push('\n');
            }
            Format::Json => {
                out.push_str(if self.rows == 0 { "\n  {" } else { ",\n  {" });
                for (i, (c, v)) in self.columns.iter().zip(values).enumerate() {
                    out.push_str(if i == 0 { "\n    " } else { ",\n    " });
                    out.push_str(&serde_json::to_string(c)?);
                    out.push_str(": ");
                    out.push_str(&serde_json::to_string(&num(*v))?);
                }
                out.push_str("\n  }");
            }
            Format::Table => {
                for (i, (c, v)) in self.columns.iter().zip(values).enumerate() {
                    if i > 0 {
                        out.push_str("  ");
                    }
                    let width = NUMBER_WIDTH.max(c.chars().count());
                    out.push_str(&format!("{:>width$}", fmt_sig(*v)));
                }
                out.push('\n');
            }
        }
        self.rows += 1;
        if self.buffer.len() >= ROW_BUFFER {
            self.flush()?;
        }
        Ok(())
    }

    /// Writes rows given by column (each slice one column, all of one
    /// length), as [`RowWriter::row`] writes them one by one. CSV rows are
    /// formatted on two threads, each half of the block into its own
    /// buffer, joined in order.
    pub fn rows(&mut self, columns: &[&[f64]]) -> Result<()> {
        let n = columns.first().map_or(0, |c| c.len());
        let row_at = |k: usize| -> Vec<f64> { columns.iter().map(|c| c[k]).collect() };
        if self.format != Format::Csv {
            for k in 0..n {
                self.row(&row_at(k))?;
            }
            return Ok(());
        }
        // Rows up to the first that holds a number not finite, which
        // `row` refuses with its message.
        let finite = columns.iter().all(|c| c.iter().all(|v| v.is_finite()));
        let good = if finite {
            n
        } else {
            (0..n)
                .find(|&k| columns.iter().any(|c| !c[k].is_finite()))
                .unwrap_or(n)
        };
        let half = if good >= PARALLEL_ROWS {
            good / 2
        } else {
            good
        };
        let (first, second) = (&mut self.buffer, &mut self.spare);
        second.clear();
        std::thread::scope(|s| {
            if half < good {
                s.spawn(|| csv_rows(second, columns, half..good));
            }
            csv_rows(first, columns, 0..half);
        });
        self.rows += good;
        if half < good {
            // Both halves out as they are, the first with what was waiting.
            self.flush()?;
            std::mem::swap(&mut self.buffer, &mut self.spare);
            self.flush()?;
        }
        if good < n {
            return self.row(&row_at(good));
        }
        if self.buffer.len() >= ROW_BUFFER {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        if !self.closed && !self.buffer.is_empty() {
            self.closed = !write_stdout(self.buffer.as_bytes())?;
        }
        self.buffer.clear();
        Ok(())
    }

    /// Ends the output (the JSON array's close) and writes what is left.
    pub fn finish(mut self) -> Result<()> {
        if self.format == Format::Json {
            self.buffer
                .push_str(if self.rows == 0 { "]\n" } else { "\n]\n" });
        }
        self.flush()
    }
}

/// CSV lines of the rows `rows` of `columns`, appended to `out`.
fn csv_rows(out: &mut String, columns: &[&[f64]], rows: std::ops::Range<usize>) {
    for k in rows {
        for (i, c) in columns.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            push_full(out, c[k]);
        }
        out.push('\n');
    }
}

thread_local! {
    /// Where [`print_stdout`] writes while [`crate::run_captured`] runs.
    static CAPTURED: std::cell::RefCell<Option<Vec<u8>>> = const { std::cell::RefCell::new(None) };
}

/// Starts capturing this thread's stdout text (see [`crate::run_captured`]).
pub(crate) fn capture_start() {
    CAPTURED.with(|c| *c.borrow_mut() = Some(Vec::new()));
}

/// Ends the capture and returns what was written.
pub(crate) fn capture_end() -> Vec<u8> {
    CAPTURED.with(|c| c.borrow_mut().take()).unwrap_or_default()
}

/// Writes `bytes` to `path` atomically: a temporary file in the same
/// directory, then a rename, so the path never holds a half-written file.
/// A symbolic link stays one (the file it points to is replaced); a
/// directory, FIFO or device is refused; the temporary file is removed on
/// failure and on SIGINT/SIGTERM.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let shown = path.display().to_string();
    let target = crate::files::output_target(path)?;
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = target
        .file_name()
        .ok_or_else(|| anyhow!("{shown}: not a file name"))?
        .to_string_lossy()
        .into_owned();
    let tmp = crate::files::Temporary::new(dir.join(format!(".{name}.{}.tmp", std::process::id())));
    let result = (|| -> std::io::Result<()> {
        let mut f = fs::File::create(tmp.path())?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(tmp.path(), &target)
    })();
    match result {
        Ok(()) => {
            tmp.keep();
            Ok(())
        }
        Err(e) => Err(anyhow!("{shown}: cannot write: {e}")),
    }
}

/// Reads a text file; the error names the path.
/// A UTF-8 byte-order mark at the start is dropped (editors on some
/// systems write one before JSON).
pub fn read_text(path: &Path) -> Result<String> {
    let text =
        fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits_trim_trailing_zeros() {
        assert_eq!(fmt_sig(1.5), "1.5");
        assert_eq!(fmt_sig(123456.0), "123456");
        assert_eq!(fmt_sig(0.00012345678), "0.000123457");
        assert_eq!(fmt_sig(-2.0), "-2");
        assert_eq!(fmt_sig(1.0e7), "1.00000e7");
    }

    #[test]
    fn csv_has_header_and_rows() {
        let mut t = Table::new(&["a", "b"]);
        t.push(vec![1.0.into(), "x".into()]);
        assert_eq!(t.to_csv().unwrap(), "a,b\n1,x\n");
        assert_eq!(t.to_json()[0]["a"], 1.0);
        let mut t = Table::new(&["a"]);
        for v in [
            -2.371692252312041e-20,
            0.001,
            -0.0,
            1e300,
            123456789012345.0,
            0.1 + 0.2,
        ] {
            t.push(vec![v.into()]);
        }
        assert_eq!(
            t.to_csv().unwrap(),
            "a\n-2.371692252312041e-20\n0.001\n-0\n1e+300\n123456789012345\n0.30000000000000004\n"
        );
    }

    /// The streamed rows, written through a buffer smaller than the output,
    /// read back as the table [`emit`] would print: the same CSV bytes, the
    /// same JSON value; a non-finite number stops the output with an error.
    #[test]
    fn streamed_rows_equal_the_whole_table() {
        let columns = ["time_s", "head.z"];
        let rows: Vec<[f64; 2]> = (0..50_000)
            .map(|k| [k as f64 * 1e-3, (k as f64 * 0.37).sin() * 1e-7])
            .collect();
        let mut table = Table::new(&columns);
        for r in &rows {
            table.push(vec![r[0].into(), r[1].into()]);
        }
        let streamed = |format: Format| {
            capture_start();
            let mut w = RowWriter::new(format, &columns).unwrap();
            for r in &rows {
                w.row(r).unwrap();
            }
            w.finish().unwrap();
            String::from_utf8(capture_end()).unwrap()
        };
        let csv = streamed(Format::Csv);
        assert!(csv.len() > ROW_BUFFER);
        assert_eq!(csv, table.to_csv().unwrap());
        // By blocks of columns (formatted on two threads from 1024 rows),
        // blocks of uneven lengths: the same bytes.
        let (t, v): (Vec<f64>, Vec<f64>) = rows.iter().map(|r| (r[0], r[1])).unzip();
        capture_start();
        let mut w = RowWriter::new(Format::Csv, &columns).unwrap();
        let mut at = 0;
        for len in [1, 1023, 1024, 1025, 7000].into_iter().cycle() {
            let end = (at + len).min(rows.len());
            w.rows(&[&t[at..end], &v[at..end]]).unwrap();
            at = end;
            if at == rows.len() {
                break;
            }
        }
        w.finish().unwrap();
        assert_eq!(String::from_utf8(capture_end()).unwrap(), csv);
        let json: Value = serde_json::from_str(&streamed(Format::Json)).unwrap();
        assert_eq!(json, table.to_json());
        let text = streamed(Format::Table);
        assert_eq!(text.lines().count(), rows.len() + 1);
        capture_start();
        let mut w = RowWriter::new(Format::Csv, &columns).unwrap();
        let e = w.row(&[0.0, f64::NAN]).unwrap_err().to_string();
        drop(capture_end());
        assert!(e.contains("row 1, `head.z` is NaN"), "{e}");
        // In a block, the rows before it are written and it is named.
        capture_start();
        let mut w = RowWriter::new(Format::Csv, &columns).unwrap();
        let mut v = v[..3000].to_vec();
        v[2500] = f64::INFINITY;
        let e = w.rows(&[&t[..3000], &v]).unwrap_err().to_string();
        assert!(e.contains("row 2501, `head.z` is inf"), "{e}");
        drop(capture_end());
    }

    #[test]
    fn full_numbers_read_back_as_the_same_bits() {
        // Every kind of f64 a result can hold: a spread of exponents and
        // mantissas, subnormals, the extremes, negative zero.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut values = vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            -f64::MAX,
            1e15,
            1e15 - 1.0,
        ];
        for _ in 0..20_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let v = f64::from_bits(state);
            if v.is_finite() {
                values.push(v);
            }
        }
        for v in values {
            let s = fmt_full(v);
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v:e} printed as {s}");
        }
    }

    #[test]
    fn atomic_write_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.svg");
        write_atomic(&p, b"<svg/>").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"<svg/>");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
