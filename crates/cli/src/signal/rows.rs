//! The data rows of a text signal file, once its first data line has fixed
//! the fields: each line read into a [`Parsed`] chunk, the common ASCII row
//! from its bytes, any other line as text with the message of a bad row.

use anyhow::{Result, bail};

use super::fields::{
    Separator, content, each_field, is_space, number, resolution, resolution_exponent, split,
    trim_ascii,
};
use super::shown;

/// How the data rows are read: the fields of the first data row, the
/// columns asked, the unit.
#[derive(Debug, Clone)]
pub(super) struct Rows {
    /// Whether the first field is time.
    pub(super) timed: bool,
    pub(super) factor: f64,
    pub(super) n_fields: usize,
    /// Field index of each value column asked.
    pub(super) wanted: Vec<usize>,
    /// Whether each field is read (time and the columns asked).
    pub(super) need: Vec<bool>,
    /// The numbers of the fields read, by field index.
    scratch: Vec<f64>,
    /// The last resolution computed: its power of ten and value.
    last_resolution: (i32, f64),
    /// The separator of the first data row when it is a comma, a semicolon
    /// or white space (`b' '`): rows like it are read in one scan
    /// ([`Rows::plain_row`]).
    plain: Option<u8>,
}

/// Rows read: time stamp, its resolution and line of each, and the values,
/// one vector per column asked.
#[derive(Debug, Default, PartialEq)]
pub(super) struct Parsed {
    pub(super) times: Vec<f64>,
    pub(super) resolutions: Vec<f64>,
    pub(super) lines: Vec<usize>,
    pub(super) values: Vec<Vec<f64>>,
}

impl Parsed {
    /// No rows, `columns` value vectors.
    pub(super) fn clear(&mut self, columns: usize) {
        self.times.clear();
        self.resolutions.clear();
        self.lines.clear();
        self.values.resize_with(columns, Vec::new);
        for v in &mut self.values {
            v.clear();
        }
    }

    pub(super) fn len(&self) -> usize {
        self.times.len()
    }

    pub(super) fn push(&mut self, row: Row) {
        self.times.push(row.time);
        self.resolutions.push(row.resolution);
        self.lines.push(row.lineno);
        for (o, v) in self.values.iter_mut().zip(row.values) {
            o.push(v);
        }
    }

    /// Appends the rows `from..to` of `other`.
    pub(super) fn extend(&mut self, other: &Parsed, from: usize, to: usize) {
        self.times.extend_from_slice(&other.times[from..to]);
        self.resolutions
            .extend_from_slice(&other.resolutions[from..to]);
        self.lines.extend_from_slice(&other.lines[from..to]);
        for (o, v) in self.values.iter_mut().zip(&other.values) {
            o.extend_from_slice(&v[from..to]);
        }
    }
}

/// One data row, checked.
#[derive(Debug)]
pub(super) struct Row {
    pub(super) lineno: usize,
    pub(super) time: f64,
    pub(super) resolution: f64,
    pub(super) values: Vec<f64>,
}

/// How [`Rows::ascii_row`] found a line.
enum Line {
    /// Blank or a comment.
    Blank,
    /// A row, with the resolution of its time stamp.
    Row(f64),
    /// Anything else.
    Other,
}

impl Rows {
    /// The rules for rows of `n_fields` fields, reading the fields `wanted`
    /// (and time, when `timed`), values times `factor`.
    pub(super) fn new(
        timed: bool,
        factor: f64,
        n_fields: usize,
        wanted: Vec<usize>,
        separator: Separator,
    ) -> Rows {
        let mut need = vec![false; n_fields];
        if timed {
            need[0] = true;
        }
        for &j in &wanted {
            need[j] = true;
        }
        Rows {
            timed,
            factor,
            n_fields,
            wanted,
            need,
            scratch: vec![0.0; n_fields],
            last_resolution: (0, 1.0),
            plain: match separator {
                Separator::Comma => Some(b','),
                Separator::Semicolon => Some(b';'),
                Separator::Whitespace => Some(b' '),
                Separator::Tab => None,
            },
        }
    }

    /// The reading of every line by the rules of [`Rows::ascii_row`] and
    /// [`Rows::text_row`], without the one-scan route (the tests' reference).
    #[cfg(test)]
    pub(super) fn without_plain_rows(mut self) -> Rows {
        self.plain = None;
        self
    }

    /// Reads the lines of `bytes`, the first being line `first`, into `out`
    /// (as [`Rows::read`] each line, without its line ending); a bad row is
    /// the error, after the rows before it.
    pub(super) fn read_lines(
        &mut self,
        bytes: &[u8],
        first: usize,
        out: &mut Parsed,
    ) -> Result<()> {
        let (mut at, mut lineno) = (0, first);
        while at < bytes.len() {
            let rest = &bytes[at..];
            at += match self.plain_row(rest) {
                Some((len, res)) => {
                    self.push_scratch(res, lineno, out);
                    len
                }
                None => {
                    let len = memchr::memchr(b'\n', rest).map_or(rest.len(), |i| i + 1);
                    let line = &rest[..len];
                    let line = match line.strip_suffix(b"\n") {
                        Some(l) => l.strip_suffix(b"\r").unwrap_or(l),
                        None => line,
                    };
                    self.read_other(line, lineno, out)?;
                    len
                }
            };
            lineno += 1;
        }
        Ok(())
    }

    /// Reads line `lineno` (without its line ending) into `out`: a row, or
    /// nothing for a blank or comment line; a bad row is the error.
    pub(super) fn read(&mut self, line: &[u8], lineno: usize, out: &mut Parsed) -> Result<()> {
        match self.plain_row(line) {
            Some((len, res)) if len == line.len() => {
                self.push_scratch(res, lineno, out);
                Ok(())
            }
            _ => self.read_other(line, lineno, out),
        }
    }

    /// [`Rows::read`] of a line that is not a plain row.
    fn read_other(&mut self, line: &[u8], lineno: usize, out: &mut Parsed) -> Result<()> {
        match self.ascii_row(line) {
            Line::Blank => Ok(()),
            Line::Row(res) => {
                self.push_scratch(res, lineno, out);
                Ok(())
            }
            Line::Other => self.text_row(line, lineno, out),
        }
    }

    fn push_scratch(&self, res: f64, lineno: usize, out: &mut Parsed) {
        out.times
            .push(if self.timed { self.scratch[0] } else { 0.0 });
        out.resolutions.push(if self.timed { res } else { 0.0 });
        out.lines.push(lineno);
        for (o, &j) in out.values.iter_mut().zip(&self.wanted) {
            o.push(self.scratch[j] * self.factor);
        }
    }

    /// The commonest row read in one scan of its bytes, each field parsed
    /// where it stands: the fields of the first data row's separator, with
    /// nothing around them (a comma or semicolon between two fields, runs of
    /// spaces and tabs between fields separated by white space), numbers
    /// where they are needed, printable ASCII without separators, `;` or `#`
    /// where they are not. Returns the bytes read, the line ending included,
    /// and the resolution of the time stamp. Any other line is `None` and is
    /// read by the general rules, which accept every plain row with the
    /// same numbers.
    fn plain_row(&mut self, bytes: &[u8]) -> Option<(usize, f64)> {
        let sep = self.plain?;
        let white = sep == b' ';
        let (mut at, mut res) = (0, 0.0);
        for j in 0..self.n_fields {
            if j > 0 {
                let start = at;
                if white {
                    while matches!(bytes.get(at), Some(b' ' | b'\t')) {
                        at += 1;
                    }
                } else if bytes.get(at) == Some(&sep) {
                    at += 1;
                }
                if at == start {
                    return None;
                }
            }
            let rest = &bytes[at..];
            let len = if self.need[j] {
                let (v, len) = fast_float2::parse_partial::<f64, _>(rest).ok()?;
                if !v.is_finite() {
                    return None;
                }
                self.scratch[j] = v;
                if j == 0 && self.timed {
                    res = self.stamp_resolution(&rest[..len]);
                }
                len
            } else {
                let len = rest
                    .iter()
                    .position(|&b| !b.is_ascii_graphic() || matches!(b, b',' | b';' | b'#'))
                    .unwrap_or(rest.len());
                if white && len == 0 {
                    return None;
                }
                len
            };
            at += len;
        }
        if white {
            while matches!(bytes.get(at), Some(b' ' | b'\t')) {
                at += 1;
            }
        }
        match (bytes.get(at), bytes.get(at + 1)) {
            (None, _) => Some((at, res)),
            (Some(b'\n'), _) => Some((at + 1, res)),
            (Some(b'\r'), Some(b'\n')) => Some((at + 2, res)),
            _ => None,
        }
    }

    /// The resolution of a time stamp as printed ([`resolution`]), the
    /// last one kept: the stamps of a file mostly share one.
    fn stamp_resolution(&mut self, field: &[u8]) -> f64 {
        let k = resolution_exponent(field);
        if k != self.last_resolution.0 {
            self.last_resolution = (k, 10f64.powi(k));
        }
        self.last_resolution.1
    }

    /// The common case read from the bytes, without UTF-8 decoding or
    /// allocation: an ASCII line that is blank, a comment, or a row of the
    /// right number of fields with finite numbers where they are needed.
    /// Any other line is [`Line::Other`], read as text.
    fn ascii_row(&mut self, line: &[u8]) -> Line {
        let text = trim_ascii(line);
        let (mut semicolon, mut comma, mut tab, mut ascii) = (false, false, false, true);
        for &b in text {
            semicolon |= b == b';';
            comma |= b == b',';
            tab |= b == b'\t';
            ascii &= b < 0x80;
        }
        if !ascii {
            return Line::Other;
        }
        if text.first().is_none_or(|&b| b == b'#') {
            return Line::Blank;
        }
        // As `Separator::of`.
        let (sep, dc) = if semicolon {
            (b';', true)
        } else if comma && tab {
            (b'\t', true)
        } else if comma {
            (b',', false)
        } else {
            (b' ', false)
        };
        let read = if sep == b' ' {
            let fields = text.split(|&b| is_space(b)).filter(|f| !f.is_empty());
            self.fields(fields, dc)
        } else {
            let fields = text.split(|&b| b == sep).map(trim_ascii);
            self.fields(fields, dc)
        };
        read.map_or(Line::Other, Line::Row)
    }

    /// The fields of a row into `scratch`: the resolution of its time stamp,
    /// `None` unless the fields are as many as expected and the needed ones
    /// finite numbers.
    fn fields<'l>(&mut self, fields: impl Iterator<Item = &'l [u8]>, dc: bool) -> Option<f64> {
        let mut count = 0;
        let mut res = 0.0;
        for (j, f) in fields.enumerate() {
            if self.need.get(j) == Some(&true) {
                let v = number(f, dc).filter(|v| v.is_finite())?;
                self.scratch[j] = v;
                if j == 0 && self.timed {
                    res = self.stamp_resolution(f);
                }
            }
            count += 1;
        }
        (count == self.n_fields).then_some(res)
    }

    /// A line that is not plain ASCII (Unicode spaces, a byte-order mark)
    /// or not a good row, read as text: a row, nothing, or the message.
    fn text_row(&mut self, line: &[u8], lineno: usize, out: &mut Parsed) -> Result<()> {
        let Some(text) = content(line, lineno)? else {
            return Ok(());
        };
        let sep = Separator::of(text);
        let dc = sep.decimal_comma();
        let (need, scratch) = (&self.need, &mut self.scratch);
        let (mut count, mut ok, mut res) = (0usize, true, 0.0);
        each_field(text, sep, |j, f| {
            if need.get(j) == Some(&true) {
                match number(f.as_bytes(), dc) {
                    Some(v) if v.is_finite() => scratch[j] = v,
                    _ => ok = false,
                }
                if j == 0 {
                    res = resolution(f.as_bytes());
                }
            }
            count += 1;
        });
        if ok && count == self.n_fields {
            self.push_scratch(res, lineno, out);
            return Ok(());
        }
        // A bad row: the checks again, for the message.
        out.push(self.row(text, lineno)?);
        Ok(())
    }

    /// One data row of line `lineno`: the time and values asked, checked.
    pub(super) fn row(&self, text: &str, lineno: usize) -> Result<Row> {
        let mut fields = Vec::new();
        let dc = split(text, &mut fields).decimal_comma();
        if fields.len() != self.n_fields {
            bail!(
                "line {lineno}: {} columns, expected {} like the first data line",
                fields.len(),
                self.n_fields
            );
        }
        let parse = |j: usize, what: &str| -> Result<f64> {
            let f = fields[j];
            match number(f.as_bytes(), dc) {
                None => bail!("line {lineno}: {what} `{}` is not a number", shown(f)),
                Some(v) if !v.is_finite() => {
                    bail!("line {lineno}: {what} is {} (not finite)", shown(f))
                }
                Some(v) => Ok(v),
            }
        };
        let (time, resolution) = if self.timed {
            (parse(0, "time")?, resolution(fields[0].as_bytes()))
        } else {
            (0.0, 0.0)
        };
        let values = self
            .wanted
            .iter()
            .map(|&j| parse(j, "value").map(|v| v * self.factor))
            .collect::<Result<_>>()?;
        Ok(Row {
            lineno,
            time,
            resolution,
            values,
        })
    }
}
