//! Subcommands on one model file: `check`, `modes`, `frf`, `peak`, `simulate`, `template`.

use anyhow::{Result, anyhow, bail};
use serde_json::json;
use wbv::solver;

use super::{load_model, progress};
use crate::cli::{Band, CheckArgs, Format, FrfArgs, FrfKind, ModesArgs, PeakArgs, TemplateArgs};
use crate::limits::{self, show};
use crate::output::{Cell, Table, emit, num, print_stdout};
use crate::plot::{Chart, Series};

/// `wbv check MODEL.json`: validate, list DoFs and bases. A vehicle file
/// (with `front_axle`) is checked as the vehicle model with its occupants.
pub fn check(a: &CheckArgs) -> Result<()> {
    let text = crate::output::read_text(&a.model)?;
    let is_vehicle = serde_json::from_str::<serde_json::Value>(&text)
        .is_ok_and(|v| v.get("front_axle").is_some());
    let model = if is_vehicle {
        super::ride::load_vehicle(&a.model)?
            .model()
            .map_err(|e| anyhow!("{}: {e}", a.model.display()))?
    } else {
        load_model(&a.model)?
    };
    // Checked without the dense matrices: linear in the size of the model.
    let labels = model
        .check()
        .map_err(|e| anyhow!("{}: {e}", a.model.display()))?;
    let mut table = Table::new(&["kind", "label"]);
    for d in &labels.dofs {
        table.push(vec!["dof".into(), d.clone().into()]);
    }
    for b in &labels.bases {
        table.push(vec!["base".into(), b.clone().into()]);
    }
    // The overdamped-pole note needs the dense matrices: for the models small
    // enough to assemble them densely.
    let overdamped = if labels.dofs.len() <= wbv::mdof::DENSE_HELD_TEST_MAX_DOFS {
        let sys = model
            .assemble()
            .map_err(|e| anyhow!("{}: {e}", a.model.display()))?;
        overdamped_time_constants(&sys)
    } else {
        Vec::new()
    };
    if !overdamped.is_empty() {
        let list: Vec<String> = overdamped.iter().map(|t| format!("{t:.3e} s")).collect();
        eprintln!(
            "wbv check: {}: {} real (overdamped) pole(s), time constants {}: a damper locks \
             at least one mode instead of damping it",
            a.model.display(),
            overdamped.len(),
            list.join(", ")
        );
    }
    let js = json!({
        "file": a.model.display().to_string(),
        "name": model.name,
        "valid": true,
        "bodies": model.bodies.len(),
        "elements": model.elements.len(),
        "joints": model.joints.len(),
        "overdamped_time_constants_s": overdamped.iter().map(|t| num(*t)).collect::<Vec<_>>(),
        "total_mass_kg": num(model.total_mass()),
        "dofs": labels.dofs,
        "bases": labels.bases,
    });
    emit(a.common.format, &js, &table)
}

/// Time constants (s) of the real poles of `M q'' + C q' + K q = 0`: each an
/// overdamped motion, which a user of a vehicle file should notice (a damper
/// that locks a suspension instead of damping it).
pub fn overdamped_time_constants(sys: &wbv::mdof::System) -> Vec<f64> {
    let n = sys.n_dofs();
    let Some(m_inv) = sys.mass().clone().try_inverse() else {
        return Vec::new();
    };
    let mut a = nalgebra::DMatrix::zeros(2 * n, 2 * n);
    let mk = -(&m_inv * sys.stiffness());
    let mc = -(&m_inv * sys.damping());
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        for j in 0..n {
            a[(n + i, j)] = mk[(i, j)];
            a[(n + i, n + j)] = mc[(i, j)];
        }
    }
    let mut taus: Vec<f64> = a
        .complex_eigenvalues()
        .iter()
        .filter(|l| l.im.abs() <= 1e-9 * l.norm() && l.re < 0.0)
        .map(|l| -1.0 / l.re)
        .collect();
    taus.sort_by(|x, y| y.total_cmp(x));
    taus
}

/// `wbv modes MODEL.json`.
pub fn modes(a: &ModesArgs) -> Result<()> {
    let model = load_model(&a.model)?;
    let file = a.model.display().to_string();
    let sys = super::assemble_within_budget(&model, &a.model)?;
    let m = solver::modes(&sys).map_err(|e| anyhow!("{file}: {e}"))?;
    let shapes = unit_shapes(&m);
    let js = json!({
        "natural_frequencies_hz": m.natural_frequencies_hz.iter().map(|&f| num(f)).collect::<Vec<_>>(),
        "damped": m.damped.iter().map(|d| json!({
            "frequency_hz": num(d.frequency_hz),
            "damping_ratio": num(d.damping_ratio),
            "time_constant_s": d.time_constant_s.map(num),
            "undamped_mode": d.undamped.map(|k| k + 1),
        })).collect::<Vec<_>>(),
        "shapes": shapes.iter().map(|s| {
            m.dof_labels.iter().zip(s).map(|(l, &v)| (l.clone(), num(v))).collect::<serde_json::Map<_, _>>()
        }).collect::<Vec<_>>(),
    });
    let mut cols = vec![
        "mode".to_string(),
        "natural_frequency_hz".into(),
        "damped_frequency_hz".into(),
        "damping_ratio".into(),
        "shape_mac".into(),
    ];
    cols.extend(m.dof_labels.iter().cloned());
    let mut table = Table::new(&cols);
    for (i, f) in m.natural_frequencies_hz.iter().enumerate() {
        let mut row: Vec<Cell> = vec![((i + 1) as f64).into(), (*f).into()];
        match m.damped_of(i) {
            Some(d) => {
                row.extend([d.frequency_hz.into(), d.damping_ratio.into(), d.mac.into()]);
            }
            None => row.extend([Cell::from("-"), Cell::from("-"), Cell::from("-")]),
        }
        row.extend(shapes[i].iter().map(|&v| Cell::from(v)));
        table.push(row);
    }
    if let Some(p) = &a.plot {
        mode_shape_chart(
            &format!("Mode shapes: {}", model.name),
            &m,
            &shapes,
            shapes.len(),
        )
        .save(p)?;
    }
    emit(a.common.format, &js, &table)
}

/// A chart of the first `count` unit mode shapes (see [`unit_shapes`]) over
/// the DoF labels, one line per mode labelled with its frequency.
pub fn mode_shape_chart(
    title: &str,
    m: &solver::Modes,
    shapes: &[Vec<f64>],
    count: usize,
) -> Chart {
    let mut chart = Chart::new(title, "degree of freedom", "shape (largest entry 1)");
    chart.x_ticks = m.dof_labels.clone();
    for (i, s) in shapes.iter().take(count).enumerate() {
        let pts = s.iter().enumerate().map(|(j, &v)| (j as f64, v)).collect();
        chart.series.push(
            Series::line(
                format!("mode {} ({:.2} Hz)", i + 1, m.natural_frequencies_hz[i]),
                pts,
            )
            .with_markers(),
        );
    }
    chart
}

/// Undamped mode shapes scaled so that the entry of largest magnitude is +1.
pub fn unit_shapes(m: &solver::Modes) -> Vec<Vec<f64>> {
    (0..m.shapes.ncols())
        .map(|k| {
            let col: Vec<f64> = m.shapes.column(k).iter().copied().collect();
            let big = col
                .iter()
                .copied()
                .fold(0.0_f64, |acc, v| if v.abs() > acc.abs() { v } else { acc });
            if big == 0.0 {
                col
            } else {
                col.iter().map(|v| v / big).collect()
            }
        })
        .collect()
}

/// The frequency grid `from, from+step, …, to` (Hz); errors name the option.
pub fn grid(from: f64, to: f64, step: f64) -> Result<Vec<f64>> {
    let max = limits::MAX_BAND_HZ;
    if !(from.is_finite() && (0.0..max).contains(&from)) {
        bail!(
            "--from {}: must be a frequency from 0 to below {} Hz",
            show(from),
            show(max)
        );
    }
    if !(to.is_finite() && to > from && to <= max) {
        bail!(
            "--to {}: must be above --from {} Hz and at most {} Hz",
            show(to),
            show(from),
            show(max)
        );
    }
    if !(step.is_finite() && step > 0.0) {
        bail!(
            "--step {}: must be a positive frequency step (Hz)",
            show(step)
        );
    }
    let n = ((to - from) / step * (1.0 + 1e-12)).floor() + 1.0;
    if n > limits::MAX_GRID_FREQS as f64 {
        bail!(
            "--step {}: {} frequencies is too many (at most {})",
            show(step),
            show(n),
            limits::MAX_GRID_FREQS
        );
    }
    Ok((0..n as usize).map(|i| from + i as f64 * step).collect())
}

/// Evaluates the chosen FRF at `freqs`.
pub fn evaluate(
    frf: &solver::FrequencyResponse,
    band: &Band,
    freqs: &[f64],
) -> std::result::Result<Vec<solver::Complex<f64>>, solver::Error> {
    match band.kind {
        FrfKind::Transmissibility => frf.transmissibility(&band.input, &band.output, freqs),
        FrfKind::ApparentMass => frf.apparent_mass(&band.input, freqs),
        FrfKind::Impedance => frf.impedance(&band.input, freqs),
    }
}

/// |FRF| versus frequency (Hz) of the model `name` over `band`: the figure of
/// `frf`, on which `peak` marks its peak.
fn frf_chart(name: &str, band: &Band, freqs: &[f64], values: &[solver::Complex<f64>]) -> Chart {
    let (title, y) = kind_label(band);
    let mut chart = Chart::new(&format!("{title}: {name}"), "frequency (Hz)", y);
    let pts = freqs
        .iter()
        .zip(values)
        .map(|(f, v)| (*f, v.norm()))
        .collect();
    chart.series.push(Series::line(name.to_owned(), pts));
    chart.y_from_zero = true;
    chart
}

fn kind_label(band: &Band) -> (String, &'static str) {
    match band.kind {
        FrfKind::Transmissibility => (
            format!("Transmissibility {} → {}", band.input, band.output),
            "|T| (-)",
        ),
        FrfKind::ApparentMass => (format!("Apparent mass at {}", band.input), "|M| (kg)"),
        FrfKind::Impedance => (format!("Impedance at {}", band.input), "|Z| (N·s/m)"),
    }
}

fn frf_table(freqs: &[f64], values: &[solver::Complex<f64>]) -> (serde_json::Value, Table) {
    let mut table = Table::new(&["frequency_hz", "magnitude", "phase_deg"]);
    for (f, v) in freqs.iter().zip(values) {
        table.push(vec![
            (*f).into(),
            v.norm().into(),
            v.arg().to_degrees().into(),
        ]);
    }
    let js = table.to_json();
    (js, table)
}

/// The response of a derived output (see `Assembly::output`) to a unit
/// harmonic motion of `input`: a DoF eliminated by a joint as a
/// transmissibility; a joint force (`<joint>.force.x|z`, `<joint>.moment`)
/// per unit input acceleration (N per m/s², i.e. kg; N·m per m/s²).
fn joint_output_frf(
    plan: &solver::FrequencyResponse,
    asm: &wbv::mdof::Assembly,
    out: &wbv::mdof::LinearOutput,
    input: &str,
    freqs: &[f64],
) -> std::result::Result<Vec<solver::Complex<f64>>, solver::Error> {
    let sys = asm.system();
    let per_dof: Vec<Vec<solver::Complex<f64>>> = sys
        .dof_labels()
        .iter()
        .map(|l| plan.transmissibility(input, l, freqs))
        .collect::<std::result::Result<_, _>>()?;
    // `transmissibility` checked the input label.
    let k = sys.base_index(input).unwrap_or(0);
    let is_force =
        asm.system().dof_index(&out.label).is_none() && !asm.full_dof_labels().contains(&out.label);
    Ok(freqs
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let w = 2.0 * std::f64::consts::PI * f;
            let q: Vec<_> = per_dof.iter().map(|h| h[i]).collect();
            let y = out.harmonic(w, &q, k);
            if is_force { y / -(w * w) } else { y }
        })
        .collect())
}

/// `wbv frf MODEL.json`.
pub fn frf(a: &FrfArgs) -> Result<()> {
    let model = load_model(&a.model)?;
    let file = a.model.display().to_string();
    let freqs = grid(a.band.from, a.band.to, a.band.step)?;
    let asm = super::assembly_within_budget(&model, &a.model)?;
    let sys = asm.system();
    let plan = solver::FrequencyResponse::new(sys).map_err(|e| anyhow!("{file}: {e}"))?;
    let pb = progress(freqs.len() as u64, "frequency response");
    // A joint force or a DoF eliminated by a joint: a map over every reduced
    // DoF's response. Any other unknown label goes to the solver, whose
    // message lists the valid outputs.
    let derived = match a.band.kind {
        FrfKind::Transmissibility if sys.dof_index(&a.band.output).is_none() => {
            asm.output(&a.band.output).ok()
        }
        _ => None,
    };
    let values = if let Some(out) = derived {
        joint_output_frf(&plan, &asm, &out, &a.band.input, &freqs)
            .map_err(|e| anyhow!("{file}: {e}"))?
    } else {
        let mut values = Vec::with_capacity(freqs.len());
        for chunk in freqs.chunks(2048) {
            values.extend(evaluate(&plan, &a.band, chunk).map_err(|e| anyhow!("{file}: {e}"))?);
            pb.inc(chunk.len() as u64);
        }
        values
    };
    pb.finish_and_clear();
    let (js, table) = frf_table(&freqs, &values);
    if let Some(p) = &a.plot {
        frf_chart(&model.name, &a.band, &freqs, &values).save(p)?;
    }
    emit(a.common.format, &js, &table)
}

/// Modal damping ratio at or below which `peak` takes a mode for undamped.
const UNDAMPED_RATIO: f64 = 1e-9;

/// `wbv peak MODEL.json`.
pub fn peak(a: &PeakArgs) -> Result<()> {
    let model = load_model(&a.model)?;
    let file = a.model.display().to_string();
    let freqs = grid(a.band.from, a.band.to, a.band.step)?;
    let sys = super::assemble_within_budget(&model, &a.model)?;
    // An undamped mode inside the band has an unbounded peak: any grid or
    // refined search would return a large finite number that means nothing.
    let m = solver::modes(&sys).map_err(|e| anyhow!("{file}: {e}"))?;
    if let Some(d) = m.damped.iter().find(|d| {
        !d.overdamped
            && d.damping_ratio <= UNDAMPED_RATIO
            && (a.band.from..=a.band.to).contains(&d.frequency_hz)
    }) {
        bail!(
            "{file}: the mode at {} Hz is undamped, so the peak in {}–{} Hz is unbounded; \
             add damping or choose a band without it",
            limits::show(d.frequency_hz),
            limits::show(a.band.from),
            limits::show(a.band.to)
        );
    }
    let plan = solver::FrequencyResponse::new(&sys).map_err(|e| anyhow!("{file}: {e}"))?;
    let values = evaluate(&plan, &a.band, &freqs).map_err(|e| anyhow!("{file}: {e}"))?;
    let found = match a.band.kind {
        FrfKind::Transmissibility => {
            solver::peaks(&plan, &a.band.input, &a.band.output, a.band.from, a.band.to)
                .map_err(|e| anyhow!("{file}: {e}"))?
        }
        // The refined search is for transmissibility; other kinds take the grid maximum.
        _ => {
            let (i, m) = values.iter().map(|v| v.norm()).enumerate().fold(
                (0, f64::NEG_INFINITY),
                |acc, (i, m)| if m > acc.1 { (i, m) } else { acc },
            );
            solver::Peaks {
                peak: solver::Peak {
                    frequency_hz: freqs[i],
                    magnitude: m,
                },
                twin: None,
                at_band_edge: i == 0 || i + 1 == freqs.len(),
            }
        }
    };
    let peak = found.peak;
    // One definition everywhere: the global maximum over the band; a second
    // maximum within 1 % makes a double peak; a maximum at an end of the band
    // is no interior peak.
    let verdict = if found.at_band_edge {
        "no interior peak: the maximum is at the band edge"
    } else if found.twin.is_some() {
        "double peak"
    } else {
        "peak"
    };
    let twin = found
        .twin
        .map(|t| json!({"frequency_hz": num(t.frequency_hz), "magnitude": num(t.magnitude)}));
    let js = json!({
        "frequency_hz": num(peak.frequency_hz),
        "magnitude": num(peak.magnitude),
        "verdict": verdict,
        "double_peak": twin,
        "at_band_edge": found.at_band_edge,
    });
    let mut table = Table::new(&["maximum", "frequency_hz", "magnitude"]);
    table.push(vec![
        verdict.into(),
        peak.frequency_hz.into(),
        peak.magnitude.into(),
    ]);
    if let Some(t) = found.twin {
        table.push(vec![
            "second maximum (within 1 %)".into(),
            t.frequency_hz.into(),
            t.magnitude.into(),
        ]);
    }
    if let Some(p) = &a.plot {
        let mut chart = frf_chart(&model.name, &a.band, &freqs, &values);
        chart.series.push(
            Series::line(
                format!("peak {:.3} at {:.2} Hz", peak.magnitude, peak.frequency_hz),
                vec![(peak.frequency_hz, peak.magnitude)],
            )
            .with_markers(),
        );
        chart.save(p)?;
    }
    emit(a.common.format, &js, &table)
}

/// `wbv template NAME`: the model JSON on stdout (for `--format table` and
/// `json`); `--format csv` lists its parameters instead.
pub fn template(a: &TemplateArgs) -> Result<()> {
    use wbv::anthropometry::{
        Backrest, Seated9Calibration, Subject, TemplateOptions, template_with_calibration,
    };
    let mut options = TemplateOptions::default();
    let calibration = match &a.calibration {
        None => Seated9Calibration::Shared,
        Some(c) if a.name == "seated_9dof" => {
            Seated9Calibration::parse(c).map_err(|e| anyhow!("--calibration {c}: {e}"))?
        }
        Some(_) => bail!(
            "template {}: --calibration applies to seated_9dof only",
            a.name
        ),
    };
    if let Some(b) = &a.backrest {
        options.backrest = Some(Backrest::parse(b).map_err(|e| anyhow!("--backrest {b}: {e}"))?);
    }
    if let Some(p) = &a.subject {
        let text = crate::output::read_text(p)?;
        options.subject = Subject::from_json(&text).map_err(|e| anyhow!("{}: {e}", p.display()))?;
    }
    let model = template_with_calibration(&a.name, &options, calibration)
        .map_err(|e| anyhow!("template {}: {e}", a.name))?;
    match a.common.format {
        Format::Csv => {
            let mut table = Table::new(&["item", "name", "field", "value"]);
            for b in &model.bodies {
                table.push(vec![
                    "body".into(),
                    b.name.clone().into(),
                    "mass".into(),
                    b.mass.into(),
                ]);
                if let Some(i) = b.inertia {
                    table.push(vec![
                        "body".into(),
                        b.name.clone().into(),
                        "inertia".into(),
                        i.into(),
                    ]);
                }
            }
            for e in &model.elements {
                for (f, v) in [("k", e.k), ("c", e.c), ("angle_deg", e.angle_deg)] {
                    table.push(vec![
                        "element".into(),
                        e.name.clone().into(),
                        f.into(),
                        v.into(),
                    ]);
                }
            }
            print_stdout(&table.to_csv()?)
        }
        Format::Json | Format::Table => {
            let mut text = model.to_json();
            text.push('\n');
            print_stdout(&text)
        }
    }
}
