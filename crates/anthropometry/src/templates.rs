//! Human model templates: the source studies' models and classic literature models as
//! [`wbv_mdof::Model`]s.
//!
//! Naming contract (`docs/model-format.md`): the seat base is `seat`, a backrest base
//! `backrest` (moving with the seat), the head body `head`, the standing
//! model's base `floor`.

use serde::{Deserialize, Serialize};
use wbv_mdof::{Axis, Base, Body, Coefficients, Dof, Element, Joint, Model, SliderAxis};

use crate::ellipsoid::{DampingConvention, Ellipsoid, Tissue, damping, series};
use crate::error::{Error, Result};
use crate::per_angle::Seated9Calibration;
use crate::subject::{Segment, SegmentData, Subject};

/// Backrest configuration of a seated template.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Backrest {
    /// No backrest.
    None,
    /// A backrest inclined by this angle from vertical, toward the rear (degrees).
    Angle(f64),
}

impl Backrest {
    /// Parses `none` or an angle in degrees (`0`, `15`, `30.5`), as given to
    /// `wbv template NAME --backrest …`.
    ///
    /// # Errors
    /// [`Error::InvalidBackrest`] for other text or an angle outside ±89°.
    pub fn parse(text: &str) -> Result<Backrest> {
        let t = text.trim();
        if t.eq_ignore_ascii_case("none") {
            return Ok(Backrest::None);
        }
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() && v.abs() <= 89.0 => Ok(Backrest::Angle(v)),
            _ => Err(Error::InvalidBackrest {
                text: text.to_owned(),
            }),
        }
    }
}

/// Options of [`template`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TemplateOptions {
    /// The subject (templates with fixed literature parameters ignore it).
    pub subject: Subject,
    /// Backrest; `None` keeps the template's own default.
    pub backrest: Option<Backrest>,
}

/// Names accepted by [`template`].
pub const TEMPLATE_NAMES: [&str; 6] = [
    "seated_9dof",
    "standing_6dof",
    "wei_2000",
    "wei_2000_a2",
    "boileau_rakheja_1998",
    "dri_stech_payne_1969",
];

/// The template `name` built with `options`.
///
/// | name | model | backrest default |
/// |---|---|---|
/// | `seated_9dof` | [`seated_9dof`] with [`Seated9Params::default`] (calibrated) | none |
/// | `standing_6dof` | [`standing_6dof`] with [`Standing6Params::default`] | — (rejected) |
/// | `wei_2000` | [`wei_2000`], [`WeiSet::Table21`] | vertical (0°) |
/// | `wei_2000_a2` | [`wei_2000`], [`WeiSet::AppendixA2`] | vertical (0°) |
/// | `boileau_rakheja_1998` | [`boileau_rakheja_1998`] | — (rejected) |
/// | `dri_stech_payne_1969` | [`dri_stech_payne_1969`] | — (rejected) |
///
/// ```
/// use wbv_anthropometry::{template, Backrest, TemplateOptions};
/// let opts = TemplateOptions { backrest: Some(Backrest::Angle(15.0)), ..Default::default() };
/// let m = template("seated_9dof", &opts)?;
/// assert!(m.base("backrest").is_some() && m.body("head").is_some());
/// # Ok::<(), wbv_anthropometry::Error>(())
/// ```
///
/// # Errors
/// [`Error::UnknownTemplate`]; [`Error::UnsupportedOption`] for a backrest on a
/// template without one; subject and model errors.
pub fn template(name: &str, options: &TemplateOptions) -> Result<Model> {
    template_with_calibration(name, options, Seated9Calibration::Shared)
}

/// [`template`] with the calibration `seated_9dof` takes its parameters from
/// ([`Seated9Params::calibrated_for`]); the other templates ignore it.
///
/// # Errors
/// As [`template`].
pub fn template_with_calibration(
    name: &str,
    options: &TemplateOptions,
    calibration: Seated9Calibration,
) -> Result<Model> {
    let no_backrest = |t: &str| -> Result<()> {
        match options.backrest {
            None => Ok(()),
            Some(_) => Err(Error::UnsupportedOption {
                template: t.to_owned(),
                option: "--backrest",
            }),
        }
    };
    match name {
        "seated_9dof" => {
            let backrest = options.backrest.unwrap_or(Backrest::None);
            seated_9dof(
                &options.subject,
                backrest,
                &Seated9Params::calibrated_for(backrest, calibration),
            )
        }
        "standing_6dof" => {
            no_backrest(name)?;
            standing_6dof(&options.subject, &Standing6Params::default())
        }
        "wei_2000" => wei_2000(
            WeiSet::Table21,
            options.backrest.unwrap_or(Backrest::Angle(0.0)),
        ),
        "wei_2000_a2" => wei_2000(
            WeiSet::AppendixA2,
            options.backrest.unwrap_or(Backrest::Angle(0.0)),
        ),
        "boileau_rakheja_1998" => {
            no_backrest(name)?;
            boileau_rakheja_1998()
        }
        "dri_stech_payne_1969" => {
            no_backrest(name)?;
            dri_stech_payne_1969()
        }
        _ => Err(Error::UnknownTemplate {
            name: name.to_owned(),
            known: TEMPLATE_NAMES.iter().map(|s| (*s).to_owned()).collect(),
        }),
    }
}

fn check_positive(name: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: name.to_owned(),
            value,
            expected: "a positive, finite value",
        })
    }
}

fn check_non_negative(name: &str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: name.to_owned(),
            value,
            expected: "a non-negative, finite value",
        })
    }
}

/// Parameters of [`seated_9dof`] that the anthropometry does not fix.
///
/// `Default` is the calibration to Bhardawaj et al.'s STHT peaks for the default
/// subject (`fixtures/calibration/seated_9dof.json`, made by
/// `cargo run -p wbv-anthropometry --example calibrate_seated_9dof`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Seated9Params {
    /// Truncation factor of the ellipsoids (Bhardawaj et al.: 1 %).
    pub truncation: f64,
    /// Material constants.
    pub tissue: Tissue,
    /// Factor on every vertical (z) element stiffness from the ellipsoids.
    pub vertical_stiffness_scale: f64,
    /// Factor on every horizontal (x) element stiffness from the ellipsoids.
    pub horizontal_stiffness_scale: f64,
    /// Damping ratio of the vertical elements.
    pub vertical_damping_ratio: f64,
    /// Damping ratio of the horizontal elements.
    pub horizontal_damping_ratio: f64,
    /// Stiffness of the backrest element along the backrest's z axis (N/m).
    pub backrest_vertical_stiffness: f64,
    /// Stiffness of the backrest element along the backrest's x axis (N/m).
    pub backrest_horizontal_stiffness: f64,
    /// Damping ratio of the backrest element along its z axis (on the torso mass).
    pub backrest_vertical_damping_ratio: f64,
    /// Damping ratio of the backrest element along its x axis (on the torso mass).
    pub backrest_horizontal_damping_ratio: f64,
    /// How damping ratios become coefficients.
    pub convention: DampingConvention,
}

impl Default for Seated9Params {
    fn default() -> Self {
        Seated9Params::CALIBRATED
    }
}

impl Seated9Params {
    /// The parameters calibrated to Bhardawaj et al. (see the type docs).
    pub const CALIBRATED: Seated9Params = Seated9Params {
        truncation: 0.01,
        tissue: Tissue {
            bone_modulus: 22.6e9,
            tissue_modulus: 7.5e3,
            poisson_ratio: 0.5,
        },
        vertical_stiffness_scale: 0.03423877560052729,
        horizontal_stiffness_scale: 0.004525716976677063,
        vertical_damping_ratio: 0.5371514421052566,
        horizontal_damping_ratio: 1.2107062655986955,
        backrest_vertical_stiffness: 1039.7258867014218,
        backrest_horizontal_stiffness: 43904.858608490445,
        backrest_vertical_damping_ratio: 1.0578111122471732,
        backrest_horizontal_damping_ratio: 0.5402137344155132,
        convention: DampingConvention::Critical,
    };

    fn validate(&self) -> Result<()> {
        check_positive("truncation", self.truncation)?;
        check_positive("tissue.bone_modulus", self.tissue.bone_modulus)?;
        check_positive("tissue.tissue_modulus", self.tissue.tissue_modulus)?;
        if !(self.tissue.poisson_ratio > -1.0 && self.tissue.poisson_ratio <= 0.5) {
            return Err(Error::InvalidParameter {
                name: "tissue.poisson_ratio".to_owned(),
                value: self.tissue.poisson_ratio,
                expected: "a Poisson's ratio in (-1, 0.5]",
            });
        }
        check_positive("vertical_stiffness_scale", self.vertical_stiffness_scale)?;
        check_positive(
            "horizontal_stiffness_scale",
            self.horizontal_stiffness_scale,
        )?;
        check_non_negative("vertical_damping_ratio", self.vertical_damping_ratio)?;
        check_non_negative("horizontal_damping_ratio", self.horizontal_damping_ratio)?;
        check_non_negative(
            "backrest_vertical_stiffness",
            self.backrest_vertical_stiffness,
        )?;
        check_non_negative(
            "backrest_horizontal_stiffness",
            self.backrest_horizontal_stiffness,
        )?;
        check_non_negative(
            "backrest_vertical_damping_ratio",
            self.backrest_vertical_damping_ratio,
        )?;
        check_non_negative(
            "backrest_horizontal_damping_ratio",
            self.backrest_horizontal_damping_ratio,
        )
    }
}

/// Axial and shear stiffness of a (pair of) segment ellipsoid(s) (N/m).
#[derive(Debug, Clone, Copy)]
struct SegmentStiffness {
    axial: f64,
    shear: f64,
}

fn segment_stiffness(
    e: &Ellipsoid,
    tissue: &Tissue,
    truncation: f64,
    count: f64,
) -> Result<SegmentStiffness> {
    Ok(SegmentStiffness {
        axial: count * e.axial_stiffness(tissue.modulus(), truncation)?,
        shear: count * e.shear_stiffness(tissue.shear_modulus(), truncation)?,
    })
}

/// Masses of the five bodies of [`seated_9dof`] for `subject` (kg), in the
/// order lower legs + feet, thighs + arms, pelvis, torso, head–neck.
pub fn seated_9dof_masses(subject: &Subject) -> [f64; 5] {
    let m = |s| subject.segment_mass(s);
    [
        2.0 * (m(Segment::Shank) + m(Segment::Foot)),
        2.0 * (m(Segment::Thigh) + m(Segment::UpperArm) + m(Segment::Forearm) + m(Segment::Hand)),
        m(Segment::LowerTrunk),
        m(Segment::UpperTrunk) + m(Segment::MiddleTrunk),
        m(Segment::Head),
    ]
}

/// The seated 9-DoF model of Bhardawaj et al., parameters re-derived
/// from `subject` by the truncated-ellipsoid method.
///
/// Bodies (Bhardawaj et al.'s clubbing): `lower_legs` (shanks + feet; x, z),
/// `thighs` (thighs, with the arms resting in the lap; z only), `pelvis`
/// (de Leva lower trunk; x, z), `torso` (upper + middle trunk; x, z), `head`
/// (head–neck; x, z): 9 DoFs. Bases: `seat`, `floor` (moves with the seat:
/// the seat is fixed to the floor), and `backrest` (moves with the seat)
/// when there is one.
///
/// Elements, as the study describes (four vertical and two horizontal springs
/// inside the body; feet and seat to the floor by two vertical and two
/// horizontal springs): `feet_z`, `feet_x` (floor–lower_legs), `knee_z`
/// (lower_legs–thighs), `hip_z` (thighs–pelvis), `seat_z`, `seat_x`
/// (seat–pelvis), `lumbar_z`, `lumbar_x` (pelvis–torso), `neck_z`, `neck_x`
/// (torso–head). With a backrest at angle β: `backrest_z` and `backrest_x`
/// between torso and backrest, the pair tilted by β (their vertical and
/// horizontal components follow from the direction).
///
/// Stiffness: each segment is a truncated ellipsoid (`c` = half its length;
/// `a·b` from its volume `m/ρ`, see [`Ellipsoid::from_segment`]); its load
/// axis is vertical for shanks, pelvis, torso and head and horizontal
/// (fore-aft) for the thighs, so a thigh resists vertical motion in shear and
/// fore-aft motion axially. A segment is two halves in series, each of twice
/// the segment stiffness; a joint spring is the series combination of the two
/// adjoining halves, a contact spring (feet, seat) the half next to it; limbs
/// count twice (left and right in parallel). Every z element is then scaled
/// by `vertical_stiffness_scale`, every x element by
/// `horizontal_stiffness_scale`. Damping: `c = 2 ξ √(k m)` with `m` the mass
/// of the body at the element's upper end.
///
/// # Errors
/// Invalid subject or parameters; model validation errors.
pub fn seated_9dof(subject: &Subject, backrest: Backrest, p: &Seated9Params) -> Result<Model> {
    subject.validate()?;
    p.validate()?;
    let seg = |s| subject.segment(s);
    let tr = p.truncation;
    let t = &p.tissue;
    let shank = segment_stiffness(&Ellipsoid::from_segment(&seg(Segment::Shank)), t, tr, 2.0)?;
    let thigh = segment_stiffness(&Ellipsoid::from_segment(&seg(Segment::Thigh)), t, tr, 2.0)?;
    let pelvis = segment_stiffness(
        &Ellipsoid::from_segment(&seg(Segment::LowerTrunk)),
        t,
        tr,
        1.0,
    )?;
    let torso_data: [SegmentData; 2] = [seg(Segment::UpperTrunk), seg(Segment::MiddleTrunk)];
    let torso = segment_stiffness(&Ellipsoid::stacked(&torso_data), t, tr, 1.0)?;
    let head = segment_stiffness(&Ellipsoid::from_segment(&seg(Segment::Head)), t, tr, 1.0)?;

    let [m_legs, m_thighs, m_pelvis, m_torso, m_head] = seated_9dof_masses(subject);
    let (sz, sx) = (p.vertical_stiffness_scale, p.horizontal_stiffness_scale);
    let half = |k: f64| 2.0 * k;
    // Between two segments, their halves in series.
    let joint = |lower: f64, upper: f64| series(half(lower), half(upper));
    // (name, upper body, lower endpoint, k, mass for damping)
    #[rustfmt::skip]
    let z = [
        ("feet_z", "lower_legs", "floor", half(shank.axial), m_legs),
        ("knee_z", "thighs", "lower_legs", joint(shank.axial, thigh.shear), m_thighs),
        ("hip_z", "pelvis", "thighs", joint(thigh.shear, pelvis.axial), m_pelvis),
        ("seat_z", "pelvis", "seat", half(pelvis.axial), m_pelvis),
        ("lumbar_z", "torso", "pelvis", joint(pelvis.axial, torso.axial), m_torso),
        ("neck_z", "head", "torso", joint(torso.axial, head.axial), m_head),
    ];
    #[rustfmt::skip]
    let x = [
        ("feet_x", "lower_legs", "floor", half(shank.shear), m_legs),
        ("seat_x", "pelvis", "seat", half(pelvis.shear), m_pelvis),
        ("lumbar_x", "torso", "pelvis", joint(pelvis.shear, torso.shear), m_torso),
        ("neck_x", "head", "torso", joint(torso.shear, head.shear), m_head),
    ];

    let mut model = Model::new("seated_9dof");
    model.source = "Bhardawaj et al.: 9-DoF seated model, backrest at 0°, 15°, 30°; \
        parameters re-derived: de Leva (1996) masses and lengths, Dempster densities (Winter 2009, \
        Table 4.1), truncated ellipsoids (Nigam & Malik 1987), scales and damping ratios \
        calibrated to Bhardawaj et al.'s STHT peaks"
        .to_owned();
    model.notes = format!(
        "subject `{}`: {} kg, {} m; truncation {}; stiffness scales z {}, x {}; damping ratios z {}, \
         x {}, backrest z {} x {} (c = 2ξ√(km), m = body at the element's upper end); backrest: {}",
        subject.name,
        subject.mass,
        subject.stature,
        tr,
        sz,
        sx,
        p.vertical_damping_ratio,
        p.horizontal_damping_ratio,
        p.backrest_vertical_damping_ratio,
        p.backrest_horizontal_damping_ratio,
        match backrest {
            Backrest::None => "none".to_owned(),
            Backrest::Angle(b) => format!("{b}° from vertical"),
        }
    );
    model.bodies = vec![
        Body::new("lower_legs", m_legs, &[Dof::X, Dof::Z]),
        Body::new("thighs", m_thighs, &[Dof::Z]),
        Body::new("pelvis", m_pelvis, &[Dof::X, Dof::Z]),
        Body::new("torso", m_torso, &[Dof::X, Dof::Z]),
        Body::new("head", m_head, &[Dof::X, Dof::Z]),
    ];
    model.bases = vec![Base::new("seat"), Base::moving_with("floor", "seat")];
    for (name, a, b, k, m) in z {
        let k = sz * k;
        let c = damping(p.vertical_damping_ratio, k, m, p.convention);
        model
            .elements
            .push(Element::spring_damper(name, a, b, Coefficients { k, c }));
    }
    for (name, a, b, k, m) in x {
        let k = sx * k;
        let c = damping(p.horizontal_damping_ratio, k, m, p.convention);
        model
            .elements
            .push(Element::spring_damper(name, a, b, Coefficients { k, c }).along(Axis::X));
    }
    if let Backrest::Angle(beta) = backrest {
        model.bases.push(Base::moving_with("backrest", "seat"));
        let kz = p.backrest_vertical_stiffness;
        let kx = p.backrest_horizontal_stiffness;
        let cz = damping(p.backrest_vertical_damping_ratio, kz, m_torso, p.convention);
        let cx = damping(
            p.backrest_horizontal_damping_ratio,
            kx,
            m_torso,
            p.convention,
        );
        // Backrest reclined by β toward the rear (−x): tilt the pair by −β.
        model.elements.push(
            Element::spring_damper(
                "backrest_z",
                "torso",
                "backrest",
                Coefficients { k: kz, c: cz },
            )
            .tilted(-beta),
        );
        model.elements.push(
            Element::spring_damper(
                "backrest_x",
                "torso",
                "backrest",
                Coefficients { k: kx, c: cx },
            )
            .along(Axis::X)
            .tilted(-beta),
        );
    }
    model.validate()?;
    Ok(model)
}

/// Parameters of [`standing_6dof`] that the anthropometry does not fix.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Standing6Params {
    /// Truncation factor (Ajayi et al. 2023: 5 %).
    pub truncation: f64,
    /// Material constants.
    pub tissue: Tissue,
    /// Damping ratios, Ajayi et al. (2023) Table 3 (after Zanwar et al. 2015): head–neck,
    /// upper torso, abdomen, arms, hips, legs.
    pub damping_ratios: [f64; 6],
    /// Hip–upper-torso spring `K_s` (N/m), Ajayi et al. (2023) give 80 000 (no damper in Eqs. 2, 5).
    pub hip_torso_stiffness: f64,
    /// Damping convention: `c = 2ξ√(km)` by default; Ajayi et al. (2023)
    /// Eq. (19) omits the 2 ([`DampingConvention::AjayiEq19`]).
    pub convention: DampingConvention,
    /// Where the six masses come from.
    pub masses: Standing6Masses,
}

/// Where [`standing_6dof`] takes its six masses from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Standing6Masses {
    /// de Leva (1996) segment fractions of the subject (they sum to 100 %).
    #[default]
    DeLeva,
    /// Ajayi et al. (2023) Table 4 as printed: row `i` of the table on body
    /// `i` of the model (legs, hips, arms, abdomen, upper torso, head), i.e.
    /// the fractions of [`AJAYI_2023_MASS_FRACTIONS`] in their list order
    /// times the subject's mass. They sum to 78.3 %, and the row labels do not
    /// match the fractions (the "Leg" row is head + neck): this reproduces the
    /// study's numbers, not a plausible body.
    AjayiTable4,
}

/// Ajayi et al. (2023), §2: the six mass fractions in the order the study
/// lists them (label, fraction of body mass). They sum to 0.78312.
pub const AJAYI_2023_MASS_FRACTIONS: [(&str, f64); 6] = [
    ("head + neck", 0.075),
    ("upper torso", 0.0421),
    ("thorax", 0.21516),
    ("diaphragm", 0.0311),
    ("abdomen", 0.23776),
    ("thigh", 0.182),
];

/// Ajayi et al. (2023): the four subjects of Tables 4–6 (name, body mass kg).
pub const AJAYI_2023_SUBJECTS: [(&str, f64); 4] = [
    ("Male 1", 83.0),
    ("Male 2", 65.0),
    ("Male 3", 74.0),
    ("Female 1", 80.0),
];

/// Ajayi et al. (2023) Table 4 for a subject of `body_mass_kg`: the six rows
/// in their printed order (Leg, Hip, Arm, Abdomen, Upper Torso, Neck & Head),
/// each the fraction of [`AJAYI_2023_MASS_FRACTIONS`] at the same position
/// times the body mass (kg, unrounded; the table rounds to 0.01 kg).
pub fn ajayi_2023_table_4(body_mass_kg: f64) -> [f64; 6] {
    AJAYI_2023_MASS_FRACTIONS.map(|(_, f)| f * body_mass_kg)
}

impl Default for Standing6Params {
    fn default() -> Self {
        Standing6Params {
            truncation: 0.05,
            tissue: Tissue::default(),
            damping_ratios: [0.009445, 0.3212, 0.675, 0.0055, 0.75, 1.25],
            hip_torso_stiffness: 80_000.0,
            convention: DampingConvention::Critical,
            masses: Standing6Masses::DeLeva,
        }
    }
}

/// The standing 6-DoF model of Ajayi et al. (2023), feet on a vibrating floor.
///
/// Bodies (vertical DoF each): `legs` (M1: both thighs, shanks, feet), `hips`
/// (M2: lower trunk), `arms` (M3: both arms), `abdomen` (M4: middle trunk),
/// `upper_torso` (M5: upper trunk), `head` (M6: head–neck); masses from the
/// subject: de Leva fractions by default, or Ajayi et al.'s Table 4 as
/// printed ([`Standing6Masses`]; it sums to 78.3 % of the body and its labels
/// do not match its values, see `docs/conventions.md`). Base `floor`.
///
/// Elements (Ajayi et al. (2023) Eqs. 1–6): `legs_k` floor–legs (leg ellipsoid; the study
/// drives M1 by a force instead), `k1` legs–hips (hip ellipsoid), `k2`
/// hips–abdomen, `k4` abdomen–upper_torso, `ks` hips–upper_torso (`K_s`,
/// undamped), `k3` upper_torso–arms, `k5` upper_torso–head. Each stiffness is
/// that of the segment's truncated ellipsoid (limbs: left and right in
/// parallel; a stacked ellipsoid for thigh + shank); damping
/// `c = 2ξ √(k m)` with the segment's own ξ, k and m, or the study's Eq. 19
/// form `ξ √(k m)` with [`DampingConvention::AjayiEq19`].
/// The arm's second spring `K_a`, `B_a` to an unnamed point `x_a` (Eq. 4) is
/// left out: the study does not say what `x_a` is attached to.
///
/// # Errors
/// Invalid subject or parameters; model validation errors.
pub fn standing_6dof(subject: &Subject, p: &Standing6Params) -> Result<Model> {
    subject.validate()?;
    check_positive("truncation", p.truncation)?;
    check_non_negative("hip_torso_stiffness", p.hip_torso_stiffness)?;
    for (i, r) in p.damping_ratios.iter().enumerate() {
        check_non_negative(&format!("damping_ratios[{i}]"), *r)?;
    }
    let seg = |s| subject.segment(s);
    let m = |s| subject.segment_mass(s);
    let e_mod = p.tissue.modulus();
    let k_of = |e: Ellipsoid, count: f64| -> Result<f64> {
        Ok(count * e.axial_stiffness(e_mod, p.truncation)?)
    };
    let leg = k_of(
        Ellipsoid::stacked(&[seg(Segment::Thigh), seg(Segment::Shank)]),
        2.0,
    )?;
    let hips = k_of(Ellipsoid::from_segment(&seg(Segment::LowerTrunk)), 1.0)?;
    let arm = k_of(
        Ellipsoid::stacked(&[
            seg(Segment::UpperArm),
            seg(Segment::Forearm),
            seg(Segment::Hand),
        ]),
        2.0,
    )?;
    let abdomen = k_of(Ellipsoid::from_segment(&seg(Segment::MiddleTrunk)), 1.0)?;
    let upper = k_of(Ellipsoid::from_segment(&seg(Segment::UpperTrunk)), 1.0)?;
    let head = k_of(Ellipsoid::from_segment(&seg(Segment::Head)), 1.0)?;

    let de_leva = [
        2.0 * (m(Segment::Thigh) + m(Segment::Shank) + m(Segment::Foot)),
        m(Segment::LowerTrunk),
        2.0 * (m(Segment::UpperArm) + m(Segment::Forearm) + m(Segment::Hand)),
        m(Segment::MiddleTrunk),
        m(Segment::UpperTrunk),
        m(Segment::Head),
    ];
    let values = match p.masses {
        Standing6Masses::DeLeva => de_leva,
        Standing6Masses::AjayiTable4 => ajayi_2023_table_4(subject.mass),
    };
    let names = ["legs", "hips", "arms", "abdomen", "upper_torso", "head"];
    let masses: [(&str, f64); 6] = std::array::from_fn(|i| (names[i], values[i]));
    let mass_of = |n: &str| {
        masses
            .iter()
            .find(|(b, _)| *b == n)
            .map_or(0.0, |(_, v)| *v)
    };
    let [xi_head, xi_upper, xi_abd, xi_arm, xi_hip, xi_leg] = p.damping_ratios;
    let mut model = Model::new("standing_6dof");
    model.source = "Ajayi et al. (2023): 6-DoF standing model, Eqs. 1–6, 15–19, Table 3; \
        lengths de Leva (1996), densities Dempster (Winter 2009, Table 4.1)"
        .to_owned();
    model.notes = format!(
        "subject `{}`: {} kg, {} m; masses {}; truncation {}; damping {}; \
         K_s = {} N/m undamped; the arm spring K_a/B_a to x_a is omitted (attachment not stated)",
        subject.name,
        subject.mass,
        subject.stature,
        match p.masses {
            Standing6Masses::DeLeva => "de Leva (1996) fractions",
            Standing6Masses::AjayiTable4 =>
                "Ajayi et al. (2023) Table 4 as printed (78.3 % of the body)",
        },
        p.truncation,
        match p.convention {
            DampingConvention::Critical => "c = 2ξ√(km)",
            DampingConvention::AjayiEq19 => "c = ξ√(km) (Ajayi et al. 2023 Eq. 19, no factor 2)",
        },
        p.hip_torso_stiffness
    );
    for (n, mass) in masses {
        model.bodies.push(Body::new(n, mass, &[Dof::Z]));
    }
    model.bases.push(Base::new("floor"));
    let conv = p.convention;
    let mut add = |name: &str, a: &str, b: &str, k: f64, xi: f64, body: &str| {
        let c = damping(xi, k, mass_of(body), conv);
        model
            .elements
            .push(Element::spring_damper(name, a, b, Coefficients { k, c }));
    };
    add("legs_k", "legs", "floor", leg, xi_leg, "legs");
    add("k1", "hips", "legs", hips, xi_hip, "hips");
    add("k2", "abdomen", "hips", abdomen, xi_abd, "abdomen");
    add(
        "k4",
        "upper_torso",
        "abdomen",
        upper,
        xi_upper,
        "upper_torso",
    );
    add("k3", "arms", "upper_torso", arm, xi_arm, "arms");
    add("k5", "head", "upper_torso", head, xi_head, "head");
    model.elements.push(Element::spring_damper(
        "ks",
        "upper_torso",
        "hips",
        Coefficients {
            k: p.hip_torso_stiffness,
            c: 0.0,
        },
    ));
    model.validate()?;
    Ok(model)
}

/// The two parameter sets of Wei et al. (2000) in the front-seat passenger thesis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WeiSet {
    /// The front-seat passenger thesis Table 2.1: k = 81924, c = 192, k1 = 35776, c1 = 761,
    /// k2 = 38372, c2 = 458 (kb, cb not tabulated: Appendix A.2's are used).
    Table21,
    /// The front-seat passenger thesis Appendix A.2 (MATLAB): k = 67317, c = 172, k1 = 35776,
    /// c1 = 761, k2 = 38374, c2 = 458, kb = 13000, cb = 100.
    AppendixA2,
}

/// Wei et al. (2000) seat–person model with backrest, as in the front-seat passenger thesis §2.2.
///
/// Bodies: `pelvis` (m = 6.7 kg: seat, pelvis, lower body), `upper_body`
/// (m1 = 33.4 kg), `m2` (10.7 kg). Bases `seat` and `backrest` (moving with
/// the seat). Elements `k` pelvis–seat, `k1` upper_body–pelvis, `k2` m2–pelvis,
/// `kb` upper_body–backrest (tilted by the backrest angle; `Backrest::None`
/// drops it). The model has no head body; `pelvis.z` and `upper_body.z` are
/// the thesis's TR_s and TR_b.
///
/// Fore-aft: the thesis's equations of motion (§2.2, Appendix A.1) are
/// vertical only; its backrest force F_b has a horizontal part F_2 (its
/// Figure 2.1) but the thesis gives no horizontal stiffness or damping. So
/// each body has an `x` DoF held by a slider along z to what carries it: the
/// joint `cushion_contact` (seat → pelvis), `backrest_contact` (backrest →
/// upper_body; `waist_fore_aft`, pelvis → upper_body, without a backrest) and
/// `m2_fore_aft` (pelvis → m2). The body moves rigidly with the seat
/// fore-aft (`upper_body.x`: |T| = 1 from `seat.x`). `backrest_contact.force.x`
/// is the horizontal force the backrest puts on m1 besides `kb`; with the
/// vertical `kb` of the thesis's equations (0°, the default) it is the whole
/// horizontal backrest force F_2 = m1 · a_seat,x, and 0 under vertical seat
/// motion. A tilted `kb` adds its horizontal part, and the joint force takes
/// it back: m1 does not move fore-aft relative to the seat, so the total stays
/// m1 · a_seat,x. The sliders hold only x: the vertical response is the
/// thesis's.
///
/// # Errors
/// Model validation errors (none for the tabulated values).
pub fn wei_2000(set: WeiSet, backrest: Backrest) -> Result<Model> {
    let (k, c, k2) = match set {
        WeiSet::Table21 => (81924.0, 192.0, 38372.0),
        WeiSet::AppendixA2 => (67317.0, 172.0, 38374.0),
    };
    let mut model = Model::new(match set {
        WeiSet::Table21 => "wei_2000",
        WeiSet::AppendixA2 => "wei_2000_a2",
    });
    model.source = match set {
        WeiSet::Table21 => {
            "Wei et al. (2000) seat-person model with backrest; the front-seat passenger thesis §2.2, Table 2.1 \
            (kb, cb from Appendix A.2: not in Table 2.1)"
        }
        WeiSet::AppendixA2 => {
            "Wei et al. (2000) seat-person model with backrest; the front-seat passenger thesis Appendix A.2"
        }
    }
    .to_owned();
    model.notes = "masses m = 6.7, m1 = 33.4, m2 = 10.7 kg (front-seat passenger thesis); the \
        backrest moves with the seat; fore-aft: the thesis gives no horizontal stiffness or \
        damping, so every body is carried rigidly fore-aft by a slider along z (cushion_contact, \
        backrest_contact or waist_fore_aft, m2_fore_aft); with the thesis's vertical kb, \
        backrest_contact.force.x is the horizontal backrest force F_2 on m1"
        .to_owned();
    let both = &[Dof::X, Dof::Z];
    model.bodies = vec![
        Body::new("upper_body", 33.4, both),
        Body::new("m2", 10.7, both),
        Body::new("pelvis", 6.7, both),
    ];
    model.bases = vec![Base::new("seat")];
    model.elements = vec![
        Element::spring_damper("k", "pelvis", "seat", Coefficients { k, c }),
        Element::spring_damper(
            "k1",
            "upper_body",
            "pelvis",
            Coefficients {
                k: 35776.0,
                c: 761.0,
            },
        ),
        Element::spring_damper("k2", "m2", "pelvis", Coefficients { k: k2, c: 458.0 }),
    ];
    let along_z = SliderAxis::default();
    model.joints = vec![
        Joint::slider("cushion_contact", "seat", "pelvis", along_z),
        Joint::slider("m2_fore_aft", "pelvis", "m2", along_z),
    ];
    match backrest {
        Backrest::Angle(beta) => {
            model.bases.push(Base::moving_with("backrest", "seat"));
            model.elements.push(
                Element::spring_damper(
                    "kb",
                    "upper_body",
                    "backrest",
                    Coefficients {
                        k: 13000.0,
                        c: 100.0,
                    },
                )
                .tilted(-beta),
            );
            model.joints.push(Joint::slider(
                "backrest_contact",
                "backrest",
                "upper_body",
                along_z,
            ));
        }
        Backrest::None => model.joints.push(Joint::slider(
            "waist_fore_aft",
            "pelvis",
            "upper_body",
            along_z,
        )),
    }
    model.validate()?;
    Ok(model)
}

/// Boileau & Rakheja (1998) 4-DoF seated model (no backrest, hands in lap).
///
/// Bodies, seat to head: `thighs_pelvis` 12.78 kg, `lower_torso` 8.62 kg,
/// `upper_torso` 28.49 kg, `head` 5.31 kg; springs k1…k4 = 90 000, 162 800,
/// 183 000, 310 000 N/m and dampers c1…c4 = 2 064, 4 585, 4 750, 400 N·s/m,
/// seat–thighs_pelvis, then up the chain. Values as widely reproduced in the
/// literature (e.g. reviews of seated lumped models); to verify against the
/// paper (*Int. J. Ind. Ergon.* 22:449–472).
///
/// # Errors
/// Model validation errors (none for the tabulated values).
pub fn boileau_rakheja_1998() -> Result<Model> {
    let mut model = Model::new("boileau_rakheja_1998");
    model.source = "Boileau & Rakheja (1998), Int. J. Ind. Ergon. 22:449-472, 4-DoF seated model; \
        values as widely reproduced, to verify against the paper"
        .to_owned();
    model.bodies = vec![
        Body::new("thighs_pelvis", 12.78, &[Dof::Z]),
        Body::new("lower_torso", 8.62, &[Dof::Z]),
        Body::new("upper_torso", 28.49, &[Dof::Z]),
        Body::new("head", 5.31, &[Dof::Z]),
    ];
    model.bases = vec![Base::new("seat")];
    model.elements = vec![
        Element::spring_damper(
            "k1",
            "thighs_pelvis",
            "seat",
            Coefficients {
                k: 90000.0,
                c: 2064.0,
            },
        ),
        Element::spring_damper(
            "k2",
            "lower_torso",
            "thighs_pelvis",
            Coefficients {
                k: 162800.0,
                c: 4585.0,
            },
        ),
        Element::spring_damper(
            "k3",
            "upper_torso",
            "lower_torso",
            Coefficients {
                k: 183000.0,
                c: 4750.0,
            },
        ),
        Element::spring_damper(
            "k4",
            "head",
            "upper_torso",
            Coefficients {
                k: 310000.0,
                c: 400.0,
            },
        ),
    ];
    model.validate()?;
    Ok(model)
}

/// Undamped natural frequency of the Dynamic Response Index model (rad/s),
/// Stech & Payne (1969).
pub const DRI_NATURAL_FREQUENCY_RAD_S: f64 = 52.9;
/// Damping ratio of the Dynamic Response Index model (1), Stech & Payne (1969).
pub const DRI_DAMPING_RATIO: f64 = 0.224;
/// The acceleration of gravity that scales the DRI (m/s²): standard gravity.
pub const DRI_G: f64 = 9.806_65;

/// The spinal model of the Dynamic Response Index: one mass on a spring and
/// damper above the seat (`upper_body` on `spine` over `seat`), with
/// `ω_n = 52.9 rad/s` and `ζ = 0.224` (E. L. Stech and P. R. Payne, *Dynamic
/// models of the human body*, AMRL-TR-66-157, Aerospace Medical Research
/// Laboratory, 1969; the values adopted for ejection seats in MIL-S-9479 and
/// STANAG 3614). The model is per unit mass: m = 1 kg, k = ω_n² m,
/// c = 2 ζ ω_n m; the DRI, `ω_n² · max compression / g`, does not depend on m.
///
/// # Errors
/// Model validation errors (none for these values).
pub fn dri_stech_payne_1969() -> Result<Model> {
    let m = 1.0;
    let w = DRI_NATURAL_FREQUENCY_RAD_S;
    let mut model = Model::new("dri_stech_payne_1969");
    model.source = "Stech & Payne (1969), AMRL-TR-66-157, Dynamic Response Index spinal model: \
        omega_n = 52.9 rad/s, zeta = 0.224, per unit mass"
        .to_owned();
    model.bodies = vec![Body::new("upper_body", m, &[Dof::Z])];
    model.bases = vec![Base::new("seat")];
    model.elements = vec![Element::spring_damper(
        "spine",
        "upper_body",
        "seat",
        Coefficients {
            k: w * w * m,
            c: 2.0 * DRI_DAMPING_RATIO * w * m,
        },
    )];
    model.validate()?;
    Ok(model)
}
