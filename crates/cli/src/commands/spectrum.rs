//! `wbv spectrum`: one-third-octave band r.m.s. (IEC 61260-1 filters) or the
//! Welch power spectral density of a record, unweighted and, with
//! `--weighting`, weighted.

use anyhow::{Result, anyhow, bail};
use wbv::iso2631::{self, Error as IsoError, Weighting};

use super::signals::checked_record;
use super::signals::weighting_named;
use crate::cli::{BandsArg, SpectrumArgs};
use crate::output::{Cell, Table, emit};
use crate::plot::{Chart, Series};
use crate::signal::read_signal;

/// `wbv spectrum FILE [--weighting W] [--bands third-octave|psd]`.
pub fn spectrum(a: &SpectrumArgs) -> Result<()> {
    let w: Option<Weighting> = a
        .weighting
        .as_deref()
        .map(|n| weighting_named("--weighting", n))
        .transpose()?;
    let sig = read_signal(&a.accel, a.signal.column.as_deref(), &a.signal.options())?;
    let file = a.accel.display().to_string();
    checked_record(&file, &sig, 0.0, "the spectrum")?;
    let fs = sig.sample_rate_hz();
    let weighted = match w {
        Some(w) => Some(iso2631::weighted(&sig.values, fs, w).map_err(|e| anyhow!("{file}: {e}"))?),
        None => None,
    };
    let record = Record {
        file: &file,
        fs,
        x: &sig.values,
        weighted: weighted.as_deref(),
        name: w.map(|w| w.name()).unwrap_or(""),
    };
    let (table, chart) = match a.bands {
        BandsArg::ThirdOctave => bands(a, &record)?,
        BandsArg::Psd => psd(a, &record)?,
    };
    if let Some(p) = &a.plot {
        chart.save(p)?;
    }
    let js = table.to_json();
    emit(a.common.format, &js, &table)
}

/// The record a spectrum is taken of.
struct Record<'a> {
    /// Its file, for messages and the chart title.
    file: &'a str,
    /// Sampling rate (Hz).
    fs: f64,
    /// The values (m/s²).
    x: &'a [f64],
    /// The weighted values (m/s²), with `--weighting`.
    weighted: Option<&'a [f64]>,
    /// Name of the weighting, empty without one.
    name: &'a str,
}

fn bands(a: &SpectrumArgs, r: &Record) -> Result<(Table, Chart)> {
    let file = r.file;
    let bands = iso2631::third_octave_bands(a.from, a.to)
        .map_err(|e| anyhow!("--from {} --to {}: {e}", a.from, a.to))?;
    let explain = |e: IsoError| match e {
        IsoError::RecordTooShort { .. } => {
            anyhow!("{file}: {e} (raise --from to start at a higher band)")
        }
        IsoError::SampleRateTooLow { .. } => {
            anyhow!("{file}: {e} (lower --to to end at a lower band)")
        }
        e => anyhow!("{file}: {e}"),
    };
    let rms = iso2631::band_rms(r.x, r.fs, &bands).map_err(explain)?;
    let w_rms = match r.weighted {
        Some(y) => Some(iso2631::band_rms(y, r.fs, &bands).map_err(explain)?),
        None => None,
    };
    let mut cols = vec!["band_hz", "centre_hz", "lower_hz", "upper_hz", "rms"];
    let w_col = format!("rms_{}", r.name.to_lowercase());
    if w_rms.is_some() {
        cols.push(&w_col);
    }
    let mut table = Table::new(&cols);
    for (i, b) in bands.iter().enumerate() {
        let mut row: Vec<Cell> = vec![
            b.nominal_hz.into(),
            b.centre_hz.into(),
            b.lower_hz.into(),
            b.upper_hz.into(),
            rms[i].into(),
        ];
        if let Some(w) = &w_rms {
            row.push(w[i].into());
        }
        table.push(row);
    }
    let mut chart = Chart::new(
        &format!("One-third-octave band r.m.s.: {file}"),
        "band mid-frequency (Hz)",
        "r.m.s. (m/s²)",
    );
    chart.log_x = true;
    chart.y_from_zero = true;
    let pts = |v: &[f64]| {
        bands
            .iter()
            .map(|b| b.centre_hz)
            .zip(v.iter().copied())
            .collect()
    };
    chart
        .series
        .push(Series::line("unweighted", pts(&rms)).with_markers());
    if let Some(w) = &w_rms {
        chart
            .series
            .push(Series::line(format!("{}-weighted", r.name), pts(w)).with_markers());
    }
    Ok((table, chart))
}

fn psd(a: &SpectrumArgs, r: &Record) -> Result<(Table, Chart)> {
    if !(a.segment_s.is_finite() && a.segment_s > 0.0) {
        bail!(
            "--segment-s {}: must be a positive duration (s)",
            a.segment_s
        );
    }
    if !(a.from.is_finite() && a.to.is_finite() && a.from >= 0.0 && a.to > a.from) {
        bail!("--from {} --to {}: need 0 <= from < to (Hz)", a.from, a.to);
    }
    let n = (a.segment_s * r.fs).round() as usize;
    let file = r.file;
    let explain = |e: IsoError| match e {
        IsoError::RecordTooShort { .. } => anyhow!("{file}: {e} (shorten --segment-s)"),
        e => anyhow!("{file}: {e}"),
    };
    let p = iso2631::welch_psd(r.x, r.fs, n, 0.5).map_err(explain)?;
    let pw = match r.weighted {
        Some(y) => Some(iso2631::welch_psd(y, r.fs, n, 0.5).map_err(explain)?),
        None => None,
    };
    let mut cols = vec!["frequency_hz", "psd"];
    let w_col = format!("psd_{}", r.name.to_lowercase());
    if pw.is_some() {
        cols.push(&w_col);
    }
    let mut table = Table::new(&cols);
    let mut pts = Vec::new();
    let mut w_pts = Vec::new();
    for (k, f) in p.freqs_hz.iter().enumerate() {
        if *f < a.from || *f > a.to {
            continue;
        }
        let mut row: Vec<Cell> = vec![(*f).into(), p.psd[k].into()];
        if *f > 0.0 {
            pts.push((*f, p.psd[k]));
        }
        if let Some(w) = &pw {
            row.push(w.psd[k].into());
            if *f > 0.0 {
                w_pts.push((*f, w.psd[k]));
            }
        }
        table.push(row);
    }
    if table.rows.is_empty() {
        bail!(
            "--from {} --to {}: no frequency of the {} Hz resolution falls in the band",
            a.from,
            a.to,
            r.fs / n as f64
        );
    }
    let mut chart = Chart::new(
        &format!(
            "Power spectral density (Welch, {} segments): {file}",
            p.segments
        ),
        "frequency (Hz)",
        "PSD ((m/s²)²/Hz)",
    );
    chart.log_x = true;
    chart.log_y = true;
    chart.series.push(Series::line("unweighted", pts));
    if pw.is_some() {
        chart
            .series
            .push(Series::line(format!("{}-weighted", r.name), w_pts));
    }
    Ok((table, chart))
}
