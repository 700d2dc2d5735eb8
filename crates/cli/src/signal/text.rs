//! The text reader: the first pass that counts the lines (or checks the
//! whole file), and the chunked reading of rows with the checks of numbers,
//! finite values and uniform steps.

use std::collections::VecDeque;
use std::fs::File;
use std::io::{BufRead, BufReader, Cursor, Seek, SeekFrom};

use anyhow::{Result, anyhow, bail};

use super::fields::{Separator, choose_column, content, is_name, next_line, number, split};
use super::rows::{Parsed, Row, Rows};
use super::threads::{self, Threads};
use super::{CHUNK_ROWS, REFERENCE_STEPS, ReadOptions, step_tolerance};
use crate::output::fmt_sig;

/// Where a text file is read from.
pub(super) enum Input<'a> {
    /// Bytes in memory.
    Bytes(Cursor<&'a [u8]>),
    /// A file, whose rows are read on two threads once the first data row
    /// is known (when the machine has a second core).
    File(BufReader<File>),
    /// Handed to [`Threads`].
    Threads,
}

impl Input<'_> {
    fn next_line(&mut self, line: &mut Vec<u8>) -> Result<bool> {
        match self {
            Input::Bytes(c) => next_line(c, line),
            Input::File(f) => next_line(f, line),
            Input::Threads => Ok(false),
        }
    }
}

/// The first pass over a text file: how many data lines it has (the
/// header included) and the time of the last, which give the mean step
/// before any value is read.
#[derive(Debug, Clone, Copy)]
pub(super) struct Prepass {
    pub(super) data_lines: usize,
    pub(super) last_time: Option<f64>,
}

impl Prepass {
    /// Counts the lines and reads the first field of the last one (see
    /// [`Counter`]).
    pub(super) fn count(input: impl BufRead) -> Result<Prepass> {
        let mut counter = Counter::default();
        counter.feed_all(input)?;
        Ok(counter.finish())
    }

    /// [`Prepass::count`] of the file `open` opens: a file of at least
    /// [`SPLIT_BYTES`] on a machine with a second core is counted in two
    /// halves at once, the first up to the end of the line that crosses the
    /// middle, the second from there.
    pub(super) fn count_file(open: &(dyn Fn() -> Result<File> + Sync)) -> Result<Prepass> {
        Prepass::count_split(open, SPLIT_BYTES)
    }

    /// [`Prepass::count_file`], the file split from `split_bytes`.
    pub(super) fn count_split(
        open: &(dyn Fn() -> Result<File> + Sync),
        split_bytes: u64,
    ) -> Result<Prepass> {
        let file = open()?;
        let len = file.metadata().map_or(0, |m| m.len());
        if len < split_bytes || !threads::worthwhile() {
            return Prepass::count(BufReader::with_capacity(1 << 20, file));
        }
        let middle = len / 2;
        std::thread::scope(|scope| {
            let second = scope.spawn(|| -> Result<Option<Counter>> {
                let mut file = open()?;
                file.seek(SeekFrom::Start(middle))
                    .map_err(|e| anyhow!("cannot read: {e}"))?;
                let mut input = BufReader::with_capacity(1 << 20, file);
                // Skip the end of the line that crosses the middle.
                let mut skipped = Vec::new();
                input
                    .read_until(b'\n', &mut skipped)
                    .map_err(|e| anyhow!("cannot read: {e}"))?;
                if skipped.last() != Some(&b'\n') {
                    return Ok(None);
                }
                // Its lines are never the first of the file.
                let mut counter = Counter {
                    lineno: 1,
                    ..Counter::default()
                };
                counter.feed_all(input)?;
                Ok(Some(counter))
            });
            let mut first = Counter::default();
            let mut input = BufReader::with_capacity(1 << 20, file);
            let mut at = 0u64;
            loop {
                let buf = input.fill_buf().map_err(|e| anyhow!("cannot read: {e}"))?;
                if buf.is_empty() {
                    break;
                }
                let n = buf.len();
                // Up to the first line ending at or after the middle.
                let from = middle.saturating_sub(at).min(n as u64) as usize;
                if let Some(i) = memchr::memchr(b'\n', &buf[from..]) {
                    first.feed(&buf[..from + i + 1]);
                    break;
                }
                first.feed(buf);
                input.consume(n);
                at += n as u64;
            }
            let second = second
                .join()
                .map_err(|_| anyhow!("cannot read: the counting thread stopped"))??;
            Ok(match second {
                None => first.finish(),
                Some(second) => {
                    let data_lines = first.data_lines;
                    let first = first.finish();
                    let second = second.finish();
                    Prepass {
                        data_lines: data_lines + second.data_lines,
                        last_time: if second.data_lines > 0 {
                            second.last_time
                        } else {
                            first.last_time
                        },
                    }
                }
            })
        })
    }

    /// Reads the whole file with every check, every value within
    /// `max_abs`: the first bad line in the file's order is the error. The
    /// values are kept while there are at most `keep` of them (all columns).
    pub(super) fn validate<'a>(
        input: Input<'a>,
        columns: &[Option<&str>],
        options: &ReadOptions,
        max_abs: f64,
        keep: usize,
    ) -> Result<Checked<'a>> {
        let mut text = Text::new(input, options);
        text.max_abs = max_abs;
        // Counts are not known yet: the header is taken whatever follows.
        let unknown = Prepass {
            data_lines: usize::MAX,
            last_time: None,
        };
        let first = text.start(columns, &unknown)?;
        let header = usize::from(text.header.is_some());
        let mut kept = Some(VecDeque::new());
        let mut rows = 0;
        let mut last_time = None;
        if first != 0 {
            let mut sink = vec![Vec::with_capacity(CHUNK_ROWS); text.columns()];
            loop {
                for s in &mut sink {
                    s.clear();
                }
                let got = text.chunk(&mut sink)?;
                if got == 0 {
                    break;
                }
                rows += got;
                last_time = text.parsed.times.last().copied();
                match &mut kept {
                    Some(k) if rows * sink.len() <= keep => k.push_back((got, sink.clone())),
                    _ => kept = None,
                }
            }
        }
        let count = Prepass {
            data_lines: rows + header,
            last_time,
        };
        Ok(Checked {
            count,
            kept: kept.map(|chunks| Kept {
                text,
                first,
                chunks,
            }),
        })
    }
}

/// Files from this size are counted in two halves at once
/// ([`Prepass::count_file`]).
const SPLIT_BYTES: u64 = 1 << 24;

/// The count of the data lines of bytes fed in order, and the last one: the
/// lines found in each buffer as it is (`memchr`). A run of whole lines that
/// all start with a plain byte ([`plain_start`]) is all data and counted at
/// once; any other run line by line, each classified from its first byte
/// that is not white space.
#[derive(Debug, Default)]
struct Counter {
    /// A line across two buffers.
    carry: Vec<u8>,
    /// The last data line (when it is in an earlier buffer).
    last: Vec<u8>,
    lineno: usize,
    data_lines: usize,
}

impl Counter {
    /// Every byte of `input`, buffer by buffer.
    fn feed_all(&mut self, mut input: impl BufRead) -> Result<()> {
        loop {
            let buf = input.fill_buf().map_err(|e| anyhow!("cannot read: {e}"))?;
            if buf.is_empty() {
                return Ok(());
            }
            self.feed(buf);
            let n = buf.len();
            input.consume(n);
        }
    }

    fn feed(&mut self, buf: &[u8]) {
        // The line begun in an earlier buffer, up to its end here.
        let mut start = 0;
        if !self.carry.is_empty() {
            let Some(end) = memchr::memchr(b'\n', buf) else {
                self.carry.extend_from_slice(buf);
                return;
            };
            self.lineno += 1;
            self.carry.extend_from_slice(&buf[..end]);
            if is_data(line_of(&self.carry), self.lineno) {
                self.data_lines += 1;
                std::mem::swap(&mut self.carry, &mut self.last);
            }
            self.carry.clear();
            start = end + 1;
        }
        // The whole lines that start in this buffer.
        let whole = memchr::memrchr(b'\n', &buf[start..]).map_or(start, |i| start + i + 1);
        let lines = &buf[start..whole];
        // The last data line among them.
        let mut data_in_buf = None;
        if all_plain_starts(lines) {
            let count = memchr::memchr_iter(b'\n', lines).count();
            self.lineno += count;
            self.data_lines += count;
            if count > 0 {
                let from = memchr::memrchr(b'\n', &lines[..lines.len() - 1]).map_or(0, |i| i + 1);
                data_in_buf = Some((start + from, whole - 1));
            }
        } else {
            let base = start;
            for end in memchr::memchr_iter(b'\n', lines).map(|i| base + i) {
                self.lineno += 1;
                if is_data(line_of(&buf[start..end]), self.lineno) {
                    self.data_lines += 1;
                    data_in_buf = Some((start, end));
                }
                start = end + 1;
            }
        }
        if let Some((s, e)) = data_in_buf {
            self.last.clear();
            self.last.extend_from_slice(&buf[s..e]);
        }
        self.carry.extend_from_slice(&buf[whole..]);
    }

    /// The count, with a last line without a line ending, and the first
    /// field of the last data line.
    fn finish(mut self) -> Prepass {
        if !self.carry.is_empty() && is_data(&self.carry, self.lineno + 1) {
            self.data_lines += 1;
            self.last = self.carry;
        }
        let last = line_of(&self.last);
        let last_time = std::str::from_utf8(last).ok().and_then(|text| {
            let mut fields = Vec::new();
            let sep = split(text.trim(), &mut fields);
            number(fields.first()?.as_bytes(), sep.decimal_comma())
        });
        Prepass {
            data_lines: self.data_lines,
            last_time,
        }
    }
}

/// A line without its `\r` before the `\n` (as [`next_line`] reads it).
fn line_of(line: &[u8]) -> &[u8] {
    line.strip_suffix(b"\r").unwrap_or(line)
}

/// Whether a byte starting a line makes it a data line whatever follows:
/// printable ASCII other than `#`.
fn plain_start(b: u8) -> bool {
    b.is_ascii_graphic() && b != b'#'
}

/// Whether every line of `lines` (whole lines, each ending in `\n`)
/// starts with a [`plain_start`] byte: one branch-free scan.
fn all_plain_starts(lines: &[u8]) -> bool {
    let Some(&first) = lines.first() else {
        return true;
    };
    let other = lines
        .iter()
        .zip(&lines[1..])
        .fold(false, |other, (&a, &b)| {
            other | ((a == b'\n') & !plain_start(b))
        });
    plain_start(first) && !other
}

/// Whether line `lineno` holds data: not blank, not a comment.
pub(super) fn is_data(line: &[u8], lineno: usize) -> bool {
    let first = line
        .iter()
        .position(|b| !matches!(b, b' ' | b'\t' | b'\r' | 0x0b | 0x0c));
    match first {
        None => false,
        Some(i) if line[i] == b'#' => false,
        Some(i) if line[i] < 0x80 => true,
        // Non-ASCII: trimmed as text (Unicode spaces, a BOM).
        Some(_) => {
            content(line, lineno).is_ok_and(|c| c.is_some()) || std::str::from_utf8(line).is_err()
        }
    }
}

/// What [`Prepass::validate`] found: the counts, and the values when they
/// were few enough to keep.
pub(super) struct Checked<'a> {
    pub(super) count: Prepass,
    pub(super) kept: Option<Kept<'a>>,
}

/// The values of a checked file, kept: the reader at its end, the first
/// data line, and the chunks (rows, one vector per column asked).
pub(super) struct Kept<'a> {
    pub(super) text: Text<'a>,
    pub(super) first: usize,
    pub(super) chunks: VecDeque<(usize, Vec<Vec<f64>>)>,
}

/// The text reader's state between chunks.
pub(super) struct Text<'a> {
    input: Input<'a>,
    line: Vec<u8>,
    lineno: usize,
    /// Whether the first field is time.
    timed: bool,
    factor: f64,
    /// The largest magnitude a value may have (after the unit's factor).
    pub(super) max_abs: f64,
    header: Option<Vec<String>>,
    /// How the data rows are read, once the first is known.
    rows: Option<Rows>,
    /// The rows read on other threads.
    threads: Option<Threads>,
    first_time: f64,
    /// The first data row, parsed on opening, handed out with the first chunk.
    first_row: Option<Row>,
    /// The last time stamp handed out: line, time, resolution.
    previous: Option<(usize, f64, f64)>,
    /// The typical step (median of the first steps).
    reference: Option<f64>,
    /// Rows of the chunk being read.
    parsed: Parsed,
}

impl<'a> Text<'a> {
    pub(super) fn new(input: Input<'a>, options: &ReadOptions) -> Self {
        Text {
            input,
            line: Vec::new(),
            lineno: 0,
            timed: options.sample_rate_hz.is_none(),
            factor: options.unit.factor(),
            max_abs: f64::INFINITY,
            header: None,
            rows: None,
            threads: None,
            first_time: 0.0,
            first_row: None,
            previous: None,
            reference: None,
            parsed: Parsed::default(),
        }
    }

    /// Field index of each value column asked (none before the first row).
    fn wanted(&self) -> &[usize] {
        self.rows.as_ref().map_or(&[], |r| &r.wanted)
    }

    /// The number of value columns asked.
    fn columns(&self) -> usize {
        self.wanted().len()
    }

    /// Reads up to the first data row: the header if there is one, the
    /// columns asked. Returns the first data line's number (0 for none).
    pub(super) fn start(&mut self, columns: &[Option<&str>], count: &Prepass) -> Result<usize> {
        loop {
            if !self.input.next_line(&mut self.line)? {
                return Ok(0);
            }
            self.lineno += 1;
            let line = std::mem::take(&mut self.line);
            let result = self.first_content(&line, columns, count);
            self.line = line;
            match result? {
                Some(0) => continue,
                Some(first) => return Ok(first),
                None => return Ok(0),
            }
        }
    }

    /// [`Text::start`] on one line: `Some(0)` to go on, `Some(line)` for the
    /// first data line, `None` when a header is all there is.
    fn first_content(
        &mut self,
        line: &[u8],
        columns: &[Option<&str>],
        count: &Prepass,
    ) -> Result<Option<usize>> {
        let lineno = self.lineno;
        let Some(text) = content(line, lineno)? else {
            return Ok(Some(0));
        };
        let mut fields = Vec::new();
        let separator = split(text, &mut fields);
        if self.header.is_none() && fields.iter().all(|f| is_name(f)) {
            self.header = Some(
                fields
                    .iter()
                    .map(|s| s.trim_matches('"').to_string())
                    .collect(),
            );
            return Ok(if count.data_lines <= 1 { None } else { Some(0) });
        }
        let n_fields = fields.len();
        if let Some(h) = &self.header
            && h.len() != n_fields
        {
            // Decimal commas in a comma-separated line double the fields; in
            // a line separated by spaces they leave a space inside a field.
            let decimal_commas =
                n_fields == 2 * h.len() || fields.iter().any(|f| f.contains(char::is_whitespace));
            let hint = if Separator::of(text) == Separator::Comma && decimal_commas {
                " (decimal commas need `;` or tabs between the fields)"
            } else {
                ""
            };
            bail!(
                "line {lineno}: {} columns, but the header names {}{hint}",
                n_fields,
                h.len()
            );
        }
        let first_value = usize::from(self.timed);
        if n_fields < 1 + first_value {
            if self.timed {
                bail!(
                    "line {lineno}: need a time column and a value column, found {} column \
                     (a file without a time column needs --sample-rate HZ)",
                    n_fields
                );
            }
            bail!("line {lineno}: no value column");
        }
        let wanted = columns
            .iter()
            .map(|c| {
                choose_column(*c, self.header.as_deref(), n_fields, first_value).map_err(
                    |e| match c {
                        None => anyhow!("line {lineno}: {e:#}"),
                        Some(_) => e,
                    },
                )
            })
            .collect::<Result<_>>()?;
        let rows = Rows::new(self.timed, self.factor, n_fields, wanted, separator);
        let row = rows.row(text, lineno)?;
        self.rows = Some(rows);
        self.first_time = row.time;
        self.first_row = Some(row);
        Ok(Some(lineno))
    }

    /// The names of the columns asked.
    pub(super) fn column_names(&self) -> Vec<String> {
        self.wanted()
            .iter()
            .map(|&j| {
                self.header
                    .as_ref()
                    .and_then(|h| h.get(j).cloned())
                    .unwrap_or_else(|| format!("column {}", j + 1))
            })
            .collect()
    }

    /// The samples and their timing from the counts, once [`Text::start`]
    /// found the first data line `first`: the number of samples, the first
    /// time and the mean step (first to last stamp). A span or step out of
    /// range is an error after the first bad line, if any.
    pub(super) fn sampling(
        &mut self,
        first: usize,
        count: &Prepass,
        options: &ReadOptions,
    ) -> Result<(usize, f64, f64)> {
        let n = count.data_lines - usize::from(self.header.is_some());
        match n {
            0 => bail!("no samples"),
            1 => bail!("only one sample (line {first}); need at least two"),
            _ => {}
        }
        let (start_s, dt_s) = match options.sample_rate_hz {
            Some(fs) => (0.0, 1.0 / fs),
            None => {
                let t0 = self.first_time;
                let tn = count.last_time.filter(|t| t.is_finite());
                let mean = tn.map_or(f64::NAN, |tn| (tn - t0) / (n - 1) as f64);
                if !(mean.is_finite() && mean > 0.0 && (1.0 / mean).is_finite()) {
                    // The first bad line in the file's order, if any.
                    self.validate()?;
                    let tn = tn.unwrap_or(f64::NAN);
                    if !mean.is_finite() {
                        bail!(
                            "time span from {} s to {} s is out of range",
                            fmt_sig(t0),
                            fmt_sig(tn)
                        );
                    }
                    bail!(
                        "time step {} s is too small: the sampling rate is not a finite number",
                        fmt_sig(mean)
                    );
                }
                (t0, mean)
            }
        };
        Ok((n, start_s, dt_s))
    }

    /// Reads the next chunk of rows into `out` (one vector per column);
    /// returns the rows read.
    pub(super) fn chunk(&mut self, out: &mut Vec<Vec<f64>>) -> Result<usize> {
        let Some(rows) = &mut self.rows else {
            return Ok(0);
        };
        let columns = rows.wanted.len();
        self.parsed.clear(columns);
        if let Some(row) = self.first_row.take() {
            self.parsed.push(row);
        }
        if self.threads.is_none()
            && matches!(self.input, Input::File(_))
            && threads::worthwhile()
            && let Input::File(file) = std::mem::replace(&mut self.input, Input::Threads)
        {
            self.threads = Some(Threads::start(file, self.lineno, rows, columns));
        }
        match &mut self.threads {
            Some(t) => t.fill(&mut self.parsed)?,
            None => {
                while self.parsed.len() < CHUNK_ROWS {
                    if !self.input.next_line(&mut self.line)? {
                        break;
                    }
                    self.lineno += 1;
                    rows.read(&self.line, self.lineno, &mut self.parsed)?;
                }
            }
        }
        if self.timed {
            self.check_steps()?;
        }
        if self.max_abs < f64::INFINITY {
            let p = &self.parsed;
            for o in &p.values {
                if let Some((&l, v)) = p.lines.iter().zip(o).find(|(_, v)| v.abs() > self.max_abs) {
                    bail!(
                        "line {l}: value {} m/s² is beyond the ±{} m/s² an acceleration record may hold",
                        fmt_sig(*v),
                        fmt_sig(self.max_abs)
                    );
                }
            }
        }
        out.resize_with(columns, Vec::new);
        std::mem::swap(out, &mut self.parsed.values);
        Ok(self.parsed.len())
    }

    /// Checks the steps of the chunk's time stamps (from the last stamp
    /// of the previous chunk): increasing, finite, uniform.
    fn check_steps(&mut self) -> Result<()> {
        let Some(&last_t) = self.parsed.times.last() else {
            return Ok(());
        };
        let p = &self.parsed;
        let (previous, lines, times, res) = (self.previous, &p.lines, &p.times, &p.resolutions);
        let stamps = || {
            previous.into_iter().chain(
                lines
                    .iter()
                    .zip(times)
                    .zip(res)
                    .map(|((&l, &t), &r)| (l, t, r)),
            )
        };
        let steps = || stamps().zip(stamps().skip(1));
        // The typical step: the median of the first steps of the file.
        let reference = self.reference.or_else(|| {
            let mut first: Vec<f64> = steps()
                .take(REFERENCE_STEPS)
                .map(|((_, ta, _), (_, tb, _))| tb - ta)
                .collect();
            first.sort_by(f64::total_cmp);
            first.get(first.len() / 2).copied()
        });
        let Some(reference) = reference else {
            return Ok(());
        };
        let uniform = |((_, ta, ra), (_, tb, rb)): ((usize, f64, f64), (usize, f64, f64))| {
            ((tb - ta) - reference).abs() <= step_tolerance(reference, ra.max(rb))
        };
        // The common case in one branch-free scan: every step uniform (so
        // positive and finite, the typical step being positive).
        if !(reference > 0.0 && steps().fold(true, |all, s| all & uniform(s))) {
            // The first bad step in the file's order, by the order of the checks.
            for ((_, ta, _), (lb, tb, _)) in steps() {
                let step = tb - ta;
                if step <= 0.0 {
                    bail!("line {lb}: time {tb} s does not increase after {ta} s");
                }
                if !step.is_finite() {
                    bail!(
                        "line {lb}: time step from {} s to {} s is out of range",
                        fmt_sig(ta),
                        fmt_sig(tb)
                    );
                }
            }
            if let Some(((_, ta, _), (lb, tb, _))) = steps().find(|&s| !uniform(s)) {
                bail!(
                    "line {lb}: time step {} s differs from the typical step {} s by more than 1 % \
                     (uniform sampling required)",
                    fmt_sig(tb - ta),
                    fmt_sig(reference)
                );
            }
        }
        self.reference = Some(reference);
        let (&l, &r) = (lines.last().unwrap_or(&0), res.last().unwrap_or(&0.0));
        self.previous = Some((l, last_t, r));
        Ok(())
    }

    /// Reads every remaining row, checking it, and keeps nothing: the first
    /// bad line in the file's order is the error.
    fn validate(&mut self) -> Result<()> {
        let mut sink = vec![Vec::new(); self.columns()];
        loop {
            for s in &mut sink {
                s.clear();
            }
            if self.chunk(&mut sink)? == 0 {
                return Ok(());
            }
        }
    }
}
