//! Reading sampled signals: text files (CSV, semicolon- or whitespace-separated)
//! and WAV recordings, streamed in chunks.
//!
//! A text signal file holds a time column (s) and one or more value columns,
//! separated by commas, semicolons, tabs or spaces, with an optional header
//! line of column names. Lines that are blank or start with `#` are skipped;
//! a UTF-8 byte-order mark is ignored. A first line is a header only when
//! every field is a name (not empty, not a number, not starting like one);
//! any other line that does not parse is an error naming the line.
//! Semicolon-separated and tab-separated files may use decimal commas
//! (`0,001;1,25`); a comma-separated file cannot, and says so.
//!
//! Sampling must be uniform: every time step within 1 % of the typical step
//! (the median of the first 256 steps) plus the rounding of the stamps as
//! printed — one unit in their last printed digit, counted when it is at most
//! half a step (stamps as coarse as the step itself cannot show uniform
//! sampling). The sample step reported is the mean, first to last stamp.
//! A file without a time column is read with [`ReadOptions::sample_rate_hz`].
//!
//! WAV recordings (PCM integer or float) carry their own rate; every channel
//! is a column (`channel 1`, …), integer samples scaled so full scale is 1
//! in the chosen [`Unit`].
//!
//! Files are read in chunks of [`CHUNK_ROWS`] rows by [`SignalReader`]
//! (memory independent of the record's length); [`read_signal`] and
//! [`read_signals`] collect whole records. Every error names the file and,
//! where there is one, the line, on one line.
//!
//! How: a first pass counts the data lines and reads the last time stamp
//! (line ends found with `memchr`), which give the sampling before any value
//! is read (runs of lines that all start with a plain byte counted at once);
//! the rows of a file are then read and parsed on two threads (each reading
//! a block of lines in turn and parsing it while the other reads; their rows
//! taken back in the file's order). The commonest row, numbers separated as
//! in the first data row, is parsed in one scan of its bytes (`fast-float2`
//! where each field stands); any other ASCII line from its bytes by the
//! general rules, any other line as text by the same rules. The modules:
//! `fields` (line and field rules), `rows` (a row's checks), `text` (the
//! passes and the step checks), `threads`, `wav`.

use std::collections::VecDeque;
use std::fs::File;
use std::io::{BufReader, Cursor, Read};
use std::path::Path;

use anyhow::{Result, anyhow, bail};

/// Relative tolerance on time steps (1 %).
pub const STEP_TOLERANCE: f64 = 0.01;

/// Rows per chunk handed out by [`SignalReader::next_chunk`].
pub const CHUNK_ROWS: usize = 8192;

/// Steps whose median is the typical step.
const REFERENCE_STEPS: usize = 256;

/// Bytes of the read buffer.
const READ_BUFFER: usize = 1 << 20;

/// Values (all columns) [`SignalReader::open_checked`] keeps from its
/// checking pass, 16 MiB: 35 min of one column at 1 kHz.
pub const KEPT_VALUES: usize = 1 << 21;

mod fields;
mod rows;
#[cfg(test)]
mod tests;
mod text;
mod threads;
mod wav;

use text::{Input, Kept, Prepass, Text};
use wav::Wav;

/// The unit of the values in a signal file; values are converted to m/s².
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Unit {
    /// m/s² (no conversion).
    #[default]
    #[value(name = "m/s2")]
    MetrePerSecondSquared,
    /// Standard gravity, 9.80665 m/s².
    #[value(name = "g")]
    StandardGravity,
    /// mm/s².
    #[value(name = "mm/s2")]
    MillimetrePerSecondSquared,
}

impl Unit {
    /// m/s² per unit.
    pub fn factor(self) -> f64 {
        match self {
            Unit::MetrePerSecondSquared => 1.0,
            Unit::StandardGravity => 9.80665,
            Unit::MillimetrePerSecondSquared => 1e-3,
        }
    }
}

/// How a signal file is read.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReadOptions {
    /// The sample rate (Hz) of a text file without a time column: every
    /// column is a value column, the first sample at 0 s.
    pub sample_rate_hz: Option<f64>,
    /// The unit of the values.
    pub unit: Unit,
}

/// A uniformly sampled signal read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct Signal {
    /// Time of the first sample (s).
    pub start_s: f64,
    /// Mean time step (s).
    pub dt_s: f64,
    /// The samples (m/s² for accelerations, after the unit conversion).
    pub values: Vec<f64>,
    /// Name of the column read (header name, or `column N`).
    pub column: String,
}

impl Signal {
    /// Sample rate (Hz).
    pub fn sample_rate_hz(&self) -> f64 {
        1.0 / self.dt_s
    }

    /// Time of each sample (s).
    pub fn times(&self) -> Vec<f64> {
        (0..self.values.len())
            .map(|i| self.start_s + i as f64 * self.dt_s)
            .collect()
    }
}

/// Reads one value column of the signal file at `path` whole; `column` picks
/// it by header name or by index counting from 1 (column 1 is time, unless
/// the file has none).
pub fn read_signal(path: &Path, column: Option<&str>, options: &ReadOptions) -> Result<Signal> {
    let mut all = read_signals(path, &[column], options)?;
    all.pop()
        .ok_or_else(|| anyhow!("{}: no column chosen", path.display()))
}

/// Reads several value columns of one file in one pass, whole.
pub fn read_signals(
    path: &Path,
    columns: &[Option<&str>],
    options: &ReadOptions,
) -> Result<Vec<Signal>> {
    collect(SignalReader::open(path, columns, options)?)
}

/// Parses the bytes of a text signal file (see [`read_signal`]); `name`
/// stands for the file in every message (`NAME: line N: problem`).
pub fn parse_signal_bytes(bytes: &[u8], name: &str, column: Option<&str>) -> Result<Signal> {
    let reader = SignalReader::from_bytes(bytes, name, &[column], &ReadOptions::default())?;
    let mut all = collect(reader)?;
    all.pop().ok_or_else(|| anyhow!("{name}: no column chosen"))
}

/// Parses signal text; errors name the line but not the file.
pub fn parse_signal(text: &str, column: Option<&str>) -> Result<Signal> {
    let reader = SignalReader::from_bytes(text.as_bytes(), "", &[column], &ReadOptions::default())
        .map_err(strip_name)?;
    let mut all = collect(reader).map_err(strip_name)?;
    all.pop().ok_or_else(|| anyhow!("no column chosen"))
}

fn strip_name(e: anyhow::Error) -> anyhow::Error {
    let m = format!("{e:#}");
    anyhow!("{}", m.strip_prefix(": ").unwrap_or(&m))
}

fn collect(mut reader: SignalReader<'_>) -> Result<Vec<Signal>> {
    let mut values: Vec<Vec<f64>> = vec![Vec::with_capacity(reader.len()); reader.columns.len()];
    while let Some(chunk) = reader.next_chunk()? {
        for (v, c) in values.iter_mut().zip(chunk) {
            v.extend_from_slice(c);
        }
    }
    Ok(values
        .into_iter()
        .zip(&reader.columns)
        .map(|(values, column)| Signal {
            start_s: reader.start_s,
            dt_s: reader.dt_s,
            values,
            column: column.clone(),
        })
        .collect())
}

/// A signal file read in chunks: the sampling is known on opening, the
/// values come [`CHUNK_ROWS`] rows at a time, each chunk checked (numbers,
/// finite values, uniform steps) before it is handed out.
pub struct SignalReader<'a> {
    name: String,
    columns: Vec<String>,
    start_s: f64,
    dt_s: f64,
    len: usize,
    source: Source<'a>,
    chunk: Vec<Vec<f64>>,
    delivered: usize,
}

impl std::fmt::Debug for SignalReader<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SignalReader")
            .field("name", &self.name)
            .field("columns", &self.columns)
            .field("dt_s", &self.dt_s)
            .field("len", &self.len)
            .finish_non_exhaustive()
    }
}

enum Source<'a> {
    Text(Box<Text<'a>>),
    Wav(Box<Wav<'a>>),
    /// Chunks read and checked already, handed out in turn: the rows of
    /// each and its values, one vector per column.
    Kept(VecDeque<(usize, Vec<Vec<f64>>)>),
}

impl<'a> SignalReader<'a> {
    /// Opens the file at `path` for the value columns `columns` (each by
    /// header name or index from 1; `None` for the one value column of a
    /// file that has one).
    pub fn open(
        path: &Path,
        columns: &[Option<&str>],
        options: &ReadOptions,
    ) -> Result<SignalReader<'static>> {
        SignalReader::open_file(path, columns, options, None)
    }

    /// [`SignalReader::open`] after a first pass that checks the whole file,
    /// every value also within `max_abs` (in the unit of the values read,
    /// m/s² for accelerations): for results written as they are computed,
    /// so that a bad line found late leaves nothing written. The values of
    /// that pass are kept and handed out when there are at most
    /// [`KEPT_VALUES`] (all columns), so such a file is read once; a longer
    /// one is read again.
    pub fn open_checked(
        path: &Path,
        columns: &[Option<&str>],
        options: &ReadOptions,
        max_abs: f64,
    ) -> Result<SignalReader<'static>> {
        SignalReader::open_file(path, columns, options, Some((max_abs, KEPT_VALUES)))
    }

    /// Opens the file; `checked`: the largest magnitude of a value and the
    /// values that may be kept (see [`SignalReader::open_checked`]).
    fn open_file(
        path: &Path,
        columns: &[Option<&str>],
        options: &ReadOptions,
        checked: Option<(f64, usize)>,
    ) -> Result<SignalReader<'static>> {
        let name = path.display().to_string();
        let open = || File::open(path).map_err(|e| anyhow!("{name}: cannot read: {e}"));
        let mut file = open()?;
        let mut magic = [0u8; 12];
        let got =
            read_up_to(&mut file, &mut magic).map_err(|e| anyhow!("{name}: cannot read: {e}"))?;
        if is_wav(&magic[..got]) {
            let wav = |max_abs| {
                let input = Box::new(BufReader::with_capacity(READ_BUFFER, open()?));
                SignalReader::wav(input, name.clone(), columns, options, max_abs)
            };
            let Some((max_abs, keep)) = checked else {
                return wav(f64::INFINITY);
            };
            let mut reader = wav(max_abs)?;
            return match reader.keep_all(keep)? {
                true => Ok(reader),
                false => wav(f64::INFINITY),
            };
        }
        let count = match checked {
            None => {
                let open = || File::open(path).map_err(|e| anyhow!("cannot read: {e}"));
                Prepass::count_file(&open).map_err(|e| anyhow!("{name}: {e:#}"))?
            }
            Some((max_abs, keep)) => {
                let first = BufReader::with_capacity(READ_BUFFER, open()?);
                let pass = Prepass::validate(Input::File(first), columns, options, max_abs, keep)
                    .map_err(|e| anyhow!("{name}: {e:#}"))?;
                if let Some(kept) = pass.kept {
                    return SignalReader::kept(kept, pass.count, name, options);
                }
                pass.count
            }
        };
        let input = BufReader::with_capacity(READ_BUFFER, open()?);
        SignalReader::text(Input::File(input), count, name, columns, options)
    }

    /// Reads a signal held in memory (text or WAV bytes); `name` stands for
    /// the file in messages.
    pub fn from_bytes(
        bytes: &'a [u8],
        name: &str,
        columns: &[Option<&str>],
        options: &ReadOptions,
    ) -> Result<SignalReader<'a>> {
        let name = name.to_string();
        if is_wav(bytes) {
            let input = Box::new(Cursor::new(bytes));
            return SignalReader::wav(input, name, columns, options, f64::INFINITY);
        }
        let count = Prepass::count(Cursor::new(bytes)).map_err(|e| anyhow!("{name}: {e:#}"))?;
        SignalReader::text(
            Input::Bytes(Cursor::new(bytes)),
            count,
            name,
            columns,
            options,
        )
    }

    fn text(
        input: Input<'a>,
        count: Prepass,
        name: String,
        columns: &[Option<&str>],
        options: &ReadOptions,
    ) -> Result<SignalReader<'a>> {
        check_rate(options)?;
        let mut text = Text::new(input, options);
        let first = text
            .start(columns, &count)
            .map_err(|e| anyhow!("{name}: {e:#}"))?;
        SignalReader::text_reader(text, first, count, name, options, None)
    }

    /// The reader of a file read whole by its checking pass, handing out
    /// the values kept.
    fn kept(
        kept: Kept<'a>,
        count: Prepass,
        name: String,
        options: &ReadOptions,
    ) -> Result<SignalReader<'a>> {
        check_rate(options)?;
        let Kept {
            text,
            first,
            chunks,
        } = kept;
        SignalReader::text_reader(text, first, count, name, options, Some(chunks))
    }

    /// The reader of a text file whose first data line `first` is found:
    /// the rows read on from `text`, or the `kept` chunks of its checking
    /// pass.
    fn text_reader(
        mut text: Text<'a>,
        first: usize,
        count: Prepass,
        name: String,
        options: &ReadOptions,
        kept: Option<VecDeque<(usize, Vec<Vec<f64>>)>>,
    ) -> Result<SignalReader<'a>> {
        let (len, start_s, dt_s) = text
            .sampling(first, &count, options)
            .map_err(|e| anyhow!("{name}: {e:#}"))?;
        let columns = text.column_names();
        let chunk = vec![Vec::with_capacity(CHUNK_ROWS); columns.len()];
        let source = match kept {
            Some(chunks) => Source::Kept(chunks),
            None => Source::Text(Box::new(text)),
        };
        Ok(SignalReader {
            name,
            columns,
            start_s,
            dt_s,
            len,
            source,
            chunk,
            delivered: 0,
        })
    }

    fn wav(
        input: Box<dyn Read + 'a>,
        name: String,
        columns: &[Option<&str>],
        options: &ReadOptions,
        max_abs: f64,
    ) -> Result<SignalReader<'a>> {
        let mut wav = Wav::new(input, columns, options).map_err(|e| anyhow!("{name}: {e:#}"))?;
        wav.max_abs = max_abs;
        let chunk = vec![Vec::with_capacity(CHUNK_ROWS); wav.channels_read.len()];
        Ok(SignalReader {
            columns: wav.names(),
            start_s: 0.0,
            dt_s: 1.0 / wav.rate,
            len: wav.frames,
            source: Source::Wav(Box::new(wav)),
            chunk,
            delivered: 0,
            name,
        })
    }

    /// Reads every chunk (with its checks), keeping the values when there
    /// are at most `keep` of them: `true` when they are kept and handed out
    /// next, `false` when the reader is spent.
    fn keep_all(&mut self, keep: usize) -> Result<bool> {
        let keep = self.len * self.columns.len() <= keep;
        let mut chunks = VecDeque::new();
        while let Some(chunk) = self.next_chunk()? {
            if keep {
                chunks.push_back((chunk.first().map_or(0, Vec::len), chunk.to_vec()));
            }
        }
        if keep {
            self.source = Source::Kept(chunks);
            self.delivered = 0;
        }
        Ok(keep)
    }

    /// Sample rate (Hz).
    pub fn sample_rate_hz(&self) -> f64 {
        1.0 / self.dt_s
    }

    /// The mean sample step (s).
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Time of the first sample (s).
    pub fn start_s(&self) -> f64 {
        self.start_s
    }

    /// Samples per column in the file.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the file has no samples (never true of an opened reader).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The names of the columns read, in the order asked.
    pub fn column_names(&self) -> &[String] {
        &self.columns
    }

    /// The file as named in messages.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The next chunk of samples, one slice per column asked (all of one
    /// length, at most [`CHUNK_ROWS`]); `None` after the last.
    pub fn next_chunk(&mut self) -> Result<Option<&[Vec<f64>]>> {
        for c in &mut self.chunk {
            c.clear();
        }
        let got = match &mut self.source {
            Source::Text(t) => t.chunk(&mut self.chunk),
            Source::Wav(w) => w.chunk(&mut self.chunk),
            Source::Kept(chunks) => Ok(match chunks.pop_front() {
                Some((rows, values)) => {
                    self.chunk = values;
                    rows
                }
                None => 0,
            }),
        }
        .map_err(|e| anyhow!("{}: {e:#}", self.name))?;
        self.delivered += got;
        if got == 0 {
            if self.delivered != self.len {
                bail!(
                    "{}: {} samples read, {} counted: the file changed while it was read",
                    self.name,
                    self.delivered,
                    self.len
                );
            }
            return Ok(None);
        }
        Ok(Some(&self.chunk))
    }
}

fn read_up_to(r: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match r.read(&mut buf[got..])? {
            0 => break,
            k => got += k,
        }
    }
    Ok(got)
}

/// Refuses a `--sample-rate` that is not a positive, finite rate.
fn check_rate(options: &ReadOptions) -> Result<()> {
    if let Some(fs) = options.sample_rate_hz
        && !(fs.is_finite() && fs > 0.0 && (1.0 / fs).is_finite())
    {
        bail!("--sample-rate {fs}: must be a positive, finite rate (Hz)");
    }
    Ok(())
}

fn is_wav(bytes: &[u8]) -> bool {
    bytes.len() >= 12 && &bytes[..4] == b"RIFF" && &bytes[8..12] == b"WAVE"
}

/// Longest field shown in a message (characters).
const SHOWN_MAX: usize = 40;

/// A field as shown in a message: control and line-separating characters
/// escaped (`\r`, `\u{2028}`) so the message stays on one line, and long
/// fields cut to [`SHOWN_MAX`] characters.
pub(crate) fn shown(field: &str) -> String {
    let mut out = String::new();
    for (i, c) in field.chars().enumerate() {
        if i == SHOWN_MAX {
            out.push('…');
            break;
        }
        if c.is_control() || matches!(c, '\u{2028}' | '\u{2029}') {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// The largest acceptable difference between a step and the typical step
/// `reference`, for stamps printed to `resolution` (s): 1 % plus the
/// rounding of the stamps, when they are fine enough to show it.
pub fn step_tolerance(reference: f64, resolution: f64) -> f64 {
    let rounding = if resolution <= 0.5 * reference {
        resolution
    } else {
        0.0
    };
    STEP_TOLERANCE * reference + rounding
}
