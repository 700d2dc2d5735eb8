//! ISO 2631-1 (three axes, Annex B, Directive 2002/44/EC) and ISO 2631-5
//! (both editions) for the bus with human models, under one exposure.

use anyhow::{Result, anyhow};
use wbv::iso2631::{
    self, AXIS_WEIGHTINGS, AxisFactors, Criterion, Exposure, Iso2631Report, Posture,
    RecordExtension, Sex, Weighting,
};
use wbv::vehicle::PreparedRide;

use super::vehicle::{HUMPS, ROAD_SPEED_KMH, Rides};
use super::{PASSAGES_PER_DAY, Page, exposure_hours};
use crate::output::fmt_sig;
use crate::plot::{Chart, Series, logspace};

/// Speeds of the verdict tables (km/h).
const VERDICT_SPEEDS_KMH: [f64; 3] = [10.0, 30.0, 50.0];

fn lower<T: std::fmt::Debug>(v: T) -> String {
    format!("{v:?}").to_lowercase()
}

/// The figures of one seat over one passage.
struct Verdict {
    case: [String; 3],
    axes: [Option<Iso2631Report>; 3],
    assessment: iso2631::AxesAssessment,
    s_e_2004: f64,
    s_ed_2004: iso2631::SedReport,
    s_d_passage_2018: f64,
    s_2018: iso2631::Spine2018Report,
}

fn verdicts(
    prepared: &PreparedRide,
    road: &str,
    speed: f64,
    hours: f64,
    passage_hours: f64,
) -> Result<Vec<Verdict>> {
    let blame = |e: &dyn std::fmt::Display| anyhow!("bus over {road} at {speed} km/h: {e}");
    let hist = prepared.histories(speed).map_err(|e| blame(&e))?;
    let fs = hist.sample_rate_hz;
    let mut out = Vec::new();
    for seat in &hist.seats {
        let has_x = seat.x.iter().any(|v| *v != 0.0);
        let x = has_x.then_some(seat.x.as_slice());
        let mut axes: [Option<Iso2631Report>; 3] = [None, None, None];
        for (slot, (signal, w)) in axes.iter_mut().zip(
            [x, None, Some(seat.z.as_slice())]
                .into_iter()
                .zip(AXIS_WEIGHTINGS),
        ) {
            if let Some(s) = signal {
                *slot = Some(iso2631::evaluate(s, fs, w).map_err(|e| blame(&e))?);
            }
        }
        let assessment = iso2631::assess_axes(
            [axes[0].as_ref(), axes[1].as_ref(), axes[2].as_ref()],
            AxisFactors::for_posture(Posture::Seated, Criterion::Health),
            Posture::Seated,
            Criterion::Health,
            hours,
        )
        .map_err(|e| blame(&e))?;
        let s_ed_2004 = iso2631::sed_2004(x, None, &seat.z, fs, Exposure::hours(hours))
            .map_err(|e| blame(&e))?;
        let spine = |h: f64| {
            iso2631::spine_2018(
                &seat.z,
                fs,
                RecordExtension::FromRest,
                Sex::Male,
                Exposure::hours(h),
            )
            .map_err(|e| blame(&e))
        };
        let s_2018 = spine(hours)?;
        let s_d_passage_2018 = spine(passage_hours)?.s_d;
        out.push(Verdict {
            case: [seat.seat.clone(), road.to_string(), fmt_sig(speed)],
            axes,
            assessment,
            s_e_2004: s_ed_2004.s_e,
            s_ed_2004,
            s_d_passage_2018,
            s_2018,
        });
    }
    Ok(out)
}

pub(super) fn section(page: &mut Page, rides: &Rides) -> Result<()> {
    page.section("iso2631", "4. ISO 2631-1 and ISO 2631-5 verdicts");
    let hours = exposure_hours(rides.duration_s);
    let passage_hours = rides.duration_s / 3600.0;
    page.p(&format!(
        "Exposure, used for every daily figure below: a working day is {PASSAGES_PER_DAY} \
         passages, each one {} s record (the hump passages, or {} s of the ISO 8608 road), so \
         t_d = {} × {} s = {} h. A per-passage figure is the record's own (t_d = t_m); the \
         daily one follows from it: r.m.s. A(8) = k a_w √(t_d / 8 h), VDV × {PASSAGES_PER_DAY}^¼, \
         ISO 2631-5 doses × {PASSAGES_PER_DAY}^⅙ = {:.3}. Inputs: the seat-point accelerations \
         of the bus with the seated 9-DoF models (section 3). The half car is planar: the seat \
         point has no lateral (y) motion, and fore-aft (x) motion only on an inclined seat.",
        fmt_sig(rides.duration_s),
        fmt_sig(rides.duration_s),
        PASSAGES_PER_DAY,
        fmt_sig(rides.duration_s),
        fmt_sig(hours),
        f64::from(PASSAGES_PER_DAY).powf(1.0 / 6.0),
    ));
    let mut all = Vec::new();
    for (hump, prepared) in &rides.humans {
        for &v in &VERDICT_SPEEDS_KMH {
            all.extend(verdicts(prepared, hump, v, hours, passage_hours)?);
        }
    }
    debug_assert_eq!(rides.humans.len(), HUMPS.len());
    all.extend(verdicts(
        &rides.road_c,
        "iso8608:C",
        ROAD_SPEED_KMH,
        hours,
        passage_hours,
    )?);

    page.h3("ISO 2631-1, one passage, per axis (k: 1.4 x, 1.4 y, 1 z)");
    let axis_cell = |r: &Option<Iso2631Report>, f: fn(&Iso2631Report) -> f64| {
        r.as_ref()
            .map_or("0 (no motion)".into(), |r| format!("{:.3}", f(r)))
    };
    let rows: Vec<Vec<String>> = all
        .iter()
        .map(|v| {
            let z = v.axes[2].as_ref();
            let mut r = v.case.to_vec();
            r.extend([
                axis_cell(&v.axes[0], |r| r.a_w),
                "0 (planar)".into(),
                axis_cell(&v.axes[2], |r| r.a_w),
                axis_cell(&v.axes[2], |r| r.vdv),
                axis_cell(&v.axes[2], |r| r.mtvv),
                z.map_or("—".into(), |r| format!("{:.1}", r.crest_factor)),
                if v.assessment.additional_methods_advised {
                    "advised"
                } else {
                    "not needed"
                }
                .into(),
            ]);
            r
        })
        .collect();
    page.table(
        Some("iso2631-1-passage"),
        &[
            "seat",
            "road",
            "speed (km/h)",
            "a_w x (m/s²)",
            "a_w y (m/s²)",
            "a_w z (m/s²)",
            "VDV z (m/s^1.75)",
            "MTVV z (m/s²)",
            "crest factor z",
            "additional methods",
        ],
        &rows,
    );
    page.h3(&format!(
        "ISO 2631-1, the day ({PASSAGES_PER_DAY} passages): Annex B zones and Directive 2002/44/EC"
    ));
    let directive = |d: &iso2631::DirectiveAssessment, vdv: bool| {
        let (action, limit) = if vdv {
            (d.vdv_action_exceeded, d.vdv_limit_exceeded)
        } else {
            (d.a8_action_exceeded, d.a8_limit_exceeded)
        };
        if limit {
            "above limit"
        } else if action {
            "above action"
        } else {
            "below action"
        }
        .to_string()
    };
    let rows: Vec<Vec<String>> = all
        .iter()
        .map(|v| {
            let a = &v.assessment;
            let mut r = v.case.to_vec();
            r.extend([
                format!("{:.3}", a.a_v),
                format!("{:.3}", a.a8),
                format!("{:.2}", a.vdv_exposure),
                a.health_zone.map_or("—".into(), lower),
                a.health_zone_vdv.map_or("—".into(), lower),
                directive(&a.directive, false),
                directive(&a.directive, true),
            ]);
            r
        })
        .collect();
    page.table(
        Some("iso2631-1-day"),
        &[
            "seat",
            "road",
            "speed (km/h)",
            "a_v (m/s²)",
            "A(8) (m/s²)",
            "VDV day (m/s^1.75)",
            "zone (r.m.s.)",
            "zone (VDV)",
            "Directive A(8)",
            "Directive VDV",
        ],
        &rows,
    );

    page.h3("ISO 2631-5, both editions: per passage and for the day");
    page.p(
        "2004 edition: the recurrent (z) and linear (x) lumbar models of Annex D, S_e of one \
         passage, S_ed of the day with its Annex C band (< 0.5 low, 0.5–0.8 moderate, > 0.8 MPa \
         significant) and R for 40 years from age 20, 240 days a year. 2018 edition: the \
         seat-to-spine response of its clause 5 (from rest), S_d = m_z D_zd per passage and per \
         day, R and the injury probability (male constants, same working life). The two \
         editions are separate assessments and are not combined.",
    );
    let rows: Vec<Vec<String>> = all
        .iter()
        .map(|v| {
            let mut r = v.case.to_vec();
            r.extend([
                format!("{:.3}", v.s_e_2004),
                format!("{:.3}", v.s_ed_2004.s_ed),
                lower(v.s_ed_2004.risk),
                format!("{:.3}", v.s_ed_2004.r_factor),
                format!("{:.3}", v.s_d_passage_2018),
                format!("{:.3}", v.s_2018.s_d),
                format!("{:.3}", v.s_2018.r_factor),
                format!("{:.2} %", 100.0 * v.s_2018.injury_probability),
            ]);
            r
        })
        .collect();
    page.table(
        Some("iso2631-5"),
        &[
            "seat",
            "road",
            "speed (km/h)",
            "2004: S_e passage (MPa)",
            "2004: S_ed day (MPa)",
            "2004: risk",
            "2004: R",
            "2018: S_d passage (MPa)",
            "2018: S_d day (MPa)",
            "2018: R",
            "2018: injury probability",
        ],
        &rows,
    );
    let count = |f: &dyn Fn(&Verdict) -> bool| all.iter().filter(|v| f(v)).count();
    let n = all.len();
    page.finding(format!(
        "For {PASSAGES_PER_DAY} passages a day with the human models on the seats: ISO 2631-1 \
         puts {} of {n} cases above the Annex B caution zone by VDV and {} by r.m.s. (the \
         r.m.s. over a short daily exposure understates shocks, which is why the standard \
         advises the VDV here in {} of {n} cases); ISO 2631-5:2004 rates {} of {n} \
         significant and {} moderate; the 2018 edition gives injury probabilities from {:.2} % \
         to {:.2} %.",
        count(&|v| v.assessment.health_zone_vdv == Some(iso2631::HealthZone::Above)),
        count(&|v| v.assessment.health_zone == Some(iso2631::HealthZone::Above)),
        count(&|v| v.assessment.additional_methods_advised),
        count(&|v| v.s_ed_2004.risk == iso2631::Risk::Significant),
        count(&|v| v.s_ed_2004.risk == iso2631::Risk::Moderate),
        100.0
            * all
                .iter()
                .map(|v| v.s_2018.injury_probability)
                .fold(f64::INFINITY, f64::min),
        100.0
            * all
                .iter()
                .map(|v| v.s_2018.injury_probability)
                .fold(f64::NEG_INFINITY, f64::max),
    ));
    weightings(page)
}

fn weightings(page: &mut Page) -> Result<()> {
    page.h3("The ISO 2631-1 frequency weightings used");
    let freqs = logspace(0.1, 400.0, 400);
    let mut chart = Chart::new(
        "ISO 2631-1 frequency weightings",
        "frequency (Hz)",
        "|W| (-)",
    );
    chart.log_x = true;
    chart.log_y = true;
    for &w in Weighting::ISO_2631_1 {
        let pts = freqs.iter().map(|&f| (f, w.magnitude(f))).collect();
        chart.series.push(Series::line(w.name(), pts));
    }
    page.figure(
        "weightings.svg",
        &chart,
        "ISO 2631-1 weightings Wk, Wd, Wf, Wc, We, Wj (band limiting included).",
    )
}
