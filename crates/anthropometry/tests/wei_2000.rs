//! The Wei et al. (2000) template against the front-seat passenger thesis's own
//! equations, written out here as small dense systems and solved by LU: the
//! vertical transmissibilities (Appendix A.1, relative coordinates), the seat
//! force F(t) of §2.2, and the fore-aft carriage with the horizontal backrest
//! force F_2 (Figure 2.1) that the template adds.

use nalgebra::{Complex, Matrix3, Vector3};
use wbv_anthropometry::{Backrest, WeiSet, wei_2000};
use wbv_mdof::Model;
use wbv_solver::FrequencyResponse;

type C64 = Complex<f64>;

const FREQS_HZ: [f64; 6] = [0.7, 2.3, 5.1, 5.5, 9.0, 17.0];
const TOL: f64 = 1e-9;

/// The thesis's parameters: (k, c, k1, c1, k2, c2, kb, cb) of Table 2.1 (kb,
/// cb from Appendix A.2) and of Appendix A.2; masses m, m1, m2.
fn params(set: WeiSet) -> [f64; 8] {
    match set {
        WeiSet::Table21 => [
            81924.0, 192.0, 35776.0, 761.0, 38372.0, 458.0, 13000.0, 100.0,
        ],
        WeiSet::AppendixA2 => [
            67317.0, 172.0, 35776.0, 761.0, 38374.0, 458.0, 13000.0, 100.0,
        ],
    }
}
const M: f64 = 6.7;
const M1: f64 = 33.4;
const M2: f64 = 10.7;

/// Appendix A.1 in the frequency domain: with z1 = x1 − z, z2 = x2 − z,
/// zs = x − z and the matrices printed there (order m1, m2, m),
/// (−ω²M + iωC + K) Z_r = −M·1·z̈, z̈ = −ω² for a unit seat displacement.
/// `kb_factor` scales kb and cb (cos²β for a backrest element tilted by β;
/// 1 for the thesis's vertical one). Returns the absolute (X1, X2, X).
fn thesis_vertical(set: WeiSet, kb_factor: f64, f_hz: f64) -> Vector3<C64> {
    let [k, c, k1, c1, k2, c2, kb, cb] = params(set);
    let (kb, cb) = (kb * kb_factor, cb * kb_factor);
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let kk = Matrix3::new(k1 + kb, 0.0, -k1, 0.0, k2, -k2, -k1, -k2, k + k1 + k2);
    let cc = Matrix3::new(c1 + cb, 0.0, -c1, 0.0, c2, -c2, -c1, -c2, c + c1 + c2);
    let mm = Matrix3::from_diagonal(&Vector3::new(M1, M2, M));
    let d: Matrix3<C64> =
        Matrix3::from_fn(|i, j| C64::new(kk[(i, j)] - w * w * mm[(i, j)], w * cc[(i, j)]));
    let rhs = Vector3::new(M1, M2, M).map(|m| C64::new(m * w * w, 0.0));
    let zr = d
        .lu()
        .solve(&rhs)
        .expect("the dynamic stiffness is regular");
    zr.map(|v| v + C64::new(1.0, 0.0))
}

fn close(a: C64, b: C64, what: &str) {
    assert!(
        (a - b).norm() <= TOL * b.norm().max(1.0),
        "{what}: template {a} vs thesis {b}"
    );
}

/// A derived output (`<joint>.force.x`, a DoF held by a joint) of `model` at
/// `f_hz` for a unit harmonic motion of `input`; forces per unit input
/// acceleration (N per m/s²), as `wbv frf` reports them.
fn derived(model: &Model, input: &str, label: &str, f_hz: f64, force: bool) -> C64 {
    let asm = model.assembly().unwrap();
    let sys = asm.system();
    let frf = FrequencyResponse::new(sys).unwrap();
    let q: Vec<C64> = sys
        .dof_labels()
        .iter()
        .map(|l| frf.transmissibility(input, l, &[f_hz]).unwrap()[0])
        .collect();
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let y = asm
        .output(label)
        .unwrap()
        .harmonic(w, &q, sys.base_index(input).unwrap());
    if force { y / -(w * w) } else { y }
}

#[test]
fn vertical_transmissibility_is_the_thesis_appendix_a1() {
    for (set, name) in [
        (WeiSet::Table21, "wei_2000"),
        (WeiSet::AppendixA2, "wei_2000_a2"),
    ] {
        let model = wei_2000(set, Backrest::Angle(0.0)).unwrap();
        let frf = FrequencyResponse::new(&model.assemble().unwrap()).unwrap();
        for (i, out) in ["upper_body.z", "m2.z", "pelvis.z"].iter().enumerate() {
            let t = frf.transmissibility("seat", out, &FREQS_HZ).unwrap();
            for (f, ti) in FREQS_HZ.iter().zip(t) {
                close(
                    ti,
                    thesis_vertical(set, 1.0, *f)[i],
                    &format!("{name} {out} {f} Hz"),
                );
            }
        }
    }
}

#[test]
fn seat_force_is_the_thesis_f_of_t() {
    // §2.2: F(t) = k(z − x) + c(ż − ẋ) + kb(z − x1) + cb(ż − x1'), the vertical
    // force of cushion and backrest together; per unit seat acceleration −ω² z.
    for set in [WeiSet::Table21, WeiSet::AppendixA2] {
        let [k, c, _, _, _, _, kb, cb] = params(set);
        let model = wei_2000(set, Backrest::Angle(0.0)).unwrap();
        let frf = FrequencyResponse::new(&model.assemble().unwrap()).unwrap();
        let am = frf.apparent_mass("seat", &FREQS_HZ).unwrap();
        for (f, got) in FREQS_HZ.iter().zip(am) {
            let w = 2.0 * std::f64::consts::PI * f;
            let x = thesis_vertical(set, 1.0, *f);
            let one = C64::new(1.0, 0.0);
            let force = C64::new(k, w * c) * (one - x[2]) + C64::new(kb, w * cb) * (one - x[0]);
            close(
                got,
                force / -(w * w),
                &format!("{set:?} apparent mass {f} Hz"),
            );
        }
    }
}

#[test]
fn fore_aft_the_body_moves_with_the_seat_and_the_backrest_carries_m1() {
    // No horizontal stiffness in the thesis: the body is carried rigidly
    // fore-aft, so by Newton the backrest holds m1 (F_2 = m1 a_x), the
    // cushion the pelvis and m2, and every body's x follows the seat.
    let model = wei_2000(WeiSet::Table21, Backrest::Angle(0.0)).unwrap();
    let one = C64::new(1.0, 0.0);
    for f in FREQS_HZ {
        for body in ["upper_body", "m2", "pelvis"] {
            let t = derived(&model, "seat.x", &format!("{body}.x"), f, false);
            close(t, one, &format!("{body}.x / seat.x at {f} Hz"));
        }
        let f2 = derived(&model, "seat.x", "backrest_contact.force.x", f, true);
        close(f2, C64::new(M1, 0.0), &format!("F_2 / a_x at {f} Hz"));
        let fv = derived(&model, "seat.x", "cushion_contact.force.x", f, true);
        close(
            fv,
            C64::new(M + M2, 0.0),
            &format!("cushion x / a_x at {f} Hz"),
        );
        // Vertical seat motion: m1 does not move fore-aft and the thesis's kb is
        // vertical, so the backrest puts no horizontal force on it.
        let cross = derived(&model, "seat", "backrest_contact.force.x", f, true);
        assert!(cross.norm() <= TOL * M1, "F_2 / a_z at {f} Hz: {cross}");
    }
    let none = wei_2000(WeiSet::Table21, Backrest::None).unwrap();
    let f2 = derived(&none, "seat.x", "waist_fore_aft.force.x", 5.1, true);
    close(f2, C64::new(M1, 0.0), "no backrest: waist x / a_x");
    // Together backrest and cushion carry the whole body: the seat's fore-aft
    // apparent mass is m + m1 + m2 at every frequency, with or without the
    // backrest.
    for (name, m) in [("backrest", &model), ("no backrest", &none)] {
        let frf = FrequencyResponse::new(&m.assemble().unwrap()).unwrap();
        let am = frf.apparent_mass("seat.x", &FREQS_HZ).unwrap();
        for (f, am) in FREQS_HZ.iter().zip(am) {
            let want = C64::new(M + M1 + M2, 0.0);
            close(am, want, &format!("{name}: seat.x apparent mass at {f} Hz"));
        }
    }
}

#[test]
fn tilted_backrest_element_the_joint_takes_back_its_horizontal_part() {
    // kb along a backrest line inclined β from vertical, e = (−sin β, cos β):
    // with x1 held to the seat its elongation is cos β (z − x1), so it adds
    // kb cos²β vertically and pushes m1 by −sin β cos β (kb + iω cb)(z − x1)
    // horizontally, which the joint balances (m1 has no fore-aft acceleration).
    let beta = 20.0_f64.to_radians();
    let (s, c) = beta.sin_cos();
    let [_, _, _, _, _, _, kb, cb] = params(WeiSet::Table21);
    let model = wei_2000(WeiSet::Table21, Backrest::Angle(20.0)).unwrap();
    let frf = FrequencyResponse::new(&model.assemble().unwrap()).unwrap();
    let one = C64::new(1.0, 0.0);
    for f in FREQS_HZ {
        let w = 2.0 * std::f64::consts::PI * f;
        let x = thesis_vertical(WeiSet::Table21, c * c, f);
        let t = frf.transmissibility("seat", "upper_body.z", &[f]).unwrap()[0];
        close(t, x[0], &format!("20°: upper_body.z at {f} Hz"));
        let joint = C64::new(kb, w * cb) * (one - x[0]) * (s * c) / -(w * w);
        let got = derived(&model, "seat", "backrest_contact.force.x", f, true);
        close(
            got,
            joint,
            &format!("20°: backrest_contact.force.x / a_z at {f} Hz"),
        );
    }
}
