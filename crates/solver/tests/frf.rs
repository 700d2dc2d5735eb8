//! Frequency response against closed forms and the direct solve.

mod common;

use common::*;
use proptest::prelude::*;
use wbv_mdof::{Base, Body, Coefficients, Dof, Element, Model, System};
use wbv_solver::{Complex, Error, FrequencyResponse};

fn max_rel(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm() / y.norm())
        .fold(0.0, f64::max)
}

#[test]
fn sdof_transmissibility_matches_closed_form() {
    let (m, k, c) = (80.0, 8.0e4, 1.2e3);
    let sys = sdof(m, k, c).assemble().unwrap();
    let freqs = log_grid(0.1, 100.0, 2001);
    for frf in [
        FrequencyResponse::new(&sys).unwrap(),
        FrequencyResponse::direct(&sys).unwrap(),
    ] {
        sdof_transmissibility_against_closed_form(&frf, m, k, c, &freqs);
        sdof_transmissibility_against_closed_form(&frf, m, k, c, &freqs[..7]);
    }
}

fn sdof_transmissibility_against_closed_form(
    frf: &FrequencyResponse,
    m: f64,
    k: f64,
    c: f64,
    freqs: &[f64],
) {
    let t = frf.transmissibility("seat", "mass.z", freqs).unwrap();
    let wn = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    for (f, t) in freqs.iter().zip(&t) {
        let r = 2.0 * std::f64::consts::PI * f / wn;
        let closed = ((1.0 + (2.0 * zeta * r).powi(2))
            / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)))
        .sqrt();
        // Issue #3 target: 1e-10 relative.
        assert!(
            (t.norm() - closed).abs() < 1e-10 * closed,
            "f = {f}: {} vs {closed}",
            t.norm()
        );
    }
}

#[test]
fn sdof_apparent_mass_and_impedance_match_closed_form() {
    let (m, k, c) = (80.0, 8.0e4, 1.2e3);
    let sys = sdof(m, k, c).assemble().unwrap();
    let frf = FrequencyResponse::new(&sys).unwrap();
    let freqs = log_grid(0.1, 100.0, 301);
    let am = frf.apparent_mass("seat", &freqs).unwrap();
    let z = frf.impedance("seat", &freqs).unwrap();
    for ((f, am), z) in freqs.iter().zip(&am).zip(&z) {
        let w = 2.0 * std::f64::consts::PI * f;
        let kc = Complex::new(k, w * c);
        // M(ω) = m (k + iωc) / (k − ω² m + iωc).
        let closed = kc * m / (kc - m * w * w);
        assert!((am - closed).norm() < 1e-10 * closed.norm(), "f = {f}");
        let zc = closed * Complex::new(0.0, w);
        assert!((z - zc).norm() < 1e-10 * zc.norm());
    }
}

#[test]
fn wei_model_modal_sum_equals_direct_solve() {
    let sys = wei_2000().assemble().unwrap();
    let frf = FrequencyResponse::new(&sys).unwrap();
    let freqs = log_grid(0.1, 100.0, 500);
    for out in ["upper_body.z", "m2.z", "pelvis.z"] {
        let a = frf.transmissibility("seat", out, &freqs).unwrap();
        let b = FrequencyResponse::direct(&sys)
            .unwrap()
            .transmissibility("seat", out, &freqs)
            .unwrap();
        assert!(max_rel(&a, &b) < 1e-9, "{out}: {}", max_rel(&a, &b));
    }
    let a = frf
        .relative_transmissibility("seat", "upper_body.z", "pelvis.z", &freqs)
        .unwrap();
    let b = FrequencyResponse::direct(&sys)
        .unwrap()
        .relative_transmissibility("seat", "upper_body.z", "pelvis.z", &freqs)
        .unwrap();
    assert!(max_rel(&a, &b) < 1e-9);
    let a = frf.apparent_mass("seat", &freqs).unwrap();
    let b = FrequencyResponse::direct(&sys)
        .unwrap()
        .apparent_mass("seat", &freqs)
        .unwrap();
    assert!(max_rel(&a, &b) < 1e-9, "{}", max_rel(&a, &b));
    let a = frf.impedance("seat", &freqs).unwrap();
    let b = FrequencyResponse::direct(&sys)
        .unwrap()
        .impedance("seat", &freqs)
        .unwrap();
    assert!(max_rel(&a, &b) < 1e-9);
}

/// Checks every response of a system against the direct solve and the f → 0
/// limits (T → 1 for a rigid carrier, apparent mass → supported mass).
fn check_against_direct(name: &str, sys: &System, freqs: &[f64]) {
    check_planner_against_direct(name, sys, freqs, &FrequencyResponse::new(sys).unwrap());
    // A longer grid: the same values wherever both have a frequency.
    let dense = log_grid(freqs[0], freqs[freqs.len() - 1], 1500);
    check_planner_against_direct(name, sys, &dense, &FrequencyResponse::new(sys).unwrap());
}

fn check_planner_against_direct(name: &str, sys: &System, freqs: &[f64], frf: &FrequencyResponse) {
    for input in sys.base_labels() {
        for out in sys.dof_labels() {
            let a = frf.transmissibility(input, out, freqs).unwrap();
            let b = FrequencyResponse::direct(sys)
                .unwrap()
                .transmissibility(input, out, freqs)
                .unwrap();
            let err = max_rel(&a, &b);
            assert!(err < 1e-9, "{name} {input}->{out}: {err:e}");
        }
        if sys.n_dofs() > 1 {
            let (first, last) = (&sys.dof_labels()[0], &sys.dof_labels()[sys.n_dofs() - 1]);
            let a = frf
                .relative_transmissibility(input, last, first, freqs)
                .unwrap();
            let b = FrequencyResponse::direct(sys)
                .unwrap()
                .relative_transmissibility(input, last, first, freqs)
                .unwrap();
            let err = max_rel(&a, &b);
            assert!(err < 1e-9, "{name} {input}->{last} rel. {first}: {err:e}");
        }
        let a = frf.apparent_mass(input, freqs).unwrap();
        let b = FrequencyResponse::direct(sys)
            .unwrap()
            .apparent_mass(input, freqs)
            .unwrap();
        let err = max_rel(&a, &b);
        assert!(err < 1e-9, "{name} apparent mass at {input}: {err:e}");
    }
    if sys.n_bases() == 1 {
        let input = &sys.base_labels()[0];
        let total: f64 = sys
            .mass_diagonal()
            .iter()
            .zip(sys.dof_labels())
            .filter(|(_, l)| l.ends_with(if input.ends_with(".x") { ".x" } else { ".z" }))
            .map(|(m, _)| m)
            .sum();
        let am0 = frf.apparent_mass(input, &[0.0, 1e-3]).unwrap();
        // rᵀ M r at 0 Hz equals the supported mass up to the rounding of K⁻¹Kb.
        assert!(
            (am0[0].re - total).abs() < 1e-9 * total,
            "{name}: {} vs {total}",
            am0[0]
        );
        assert!(
            (am0[1] - total).norm() < 1e-4 * total,
            "{name}: {} vs {total}",
            am0[1]
        );
        for out in sys.dof_labels() {
            if out.ends_with(".pitch") {
                continue;
            }
            let t = frf.transmissibility(input, out, &[0.0, 1e-3]).unwrap();
            let same_axis = out.rsplit('.').next()
                == input
                    .rsplit('.')
                    .next()
                    .filter(|s| *s == "x" || *s == "z")
                    .or(Some("z"));
            let expect = if same_axis { 1.0 } else { 0.0 };
            assert!(
                (t[0].re - expect).abs() < 1e-9,
                "{name} {out}: T(0) = {}",
                t[0]
            );
            assert!(
                (t[1].re - expect).abs() < 1e-4,
                "{name} {out}: T(1 mHz) = {}",
                t[1]
            );
        }
    }
}

#[test]
fn models_in_code_match_direct_solve() {
    let freqs = log_grid(0.1, 100.0, 300);
    check_against_direct("wei", &wei_2000().assemble().unwrap(), &freqs);
    check_against_direct("chain6", &chain(6).assemble().unwrap(), &freqs);
    check_against_direct("chain24", &chain(24).assemble().unwrap(), &freqs);
    check_against_direct("half car", &half_car().assemble().unwrap(), &freqs);
}

#[test]
fn fixture_models_match_direct_solve() {
    let freqs = log_grid(0.1, 100.0, 300);
    for (name, sys) in fixtures() {
        check_against_direct(&name, &sys, &freqs);
    }
}

/// Repeated eigenvalues (two identical bodies side by side on one seat) and
/// a damping matrix made unsymmetric by hand: neither has the structure the
/// symmetric structure of proportional damping has, and both still
/// equal the direct solve.
#[test]
fn repeated_modes_and_unsymmetric_damping_match_direct_solve() {
    let freqs = log_grid(0.1, 100.0, 300);
    let mut twins = Model::new("twins");
    twins.bases.push(Base::new("seat"));
    for name in ["left", "right"] {
        twins.bodies.push(Body::new(name, 20.0, &[Dof::Z]));
        twins.elements.push(Element::spring_damper(
            &format!("{name}.k"),
            name,
            "seat",
            Coefficients { k: 2.0e4, c: 150.0 },
        ));
        let head = format!("{name}.head");
        twins.bodies.push(Body::new(&head, 5.0, &[Dof::Z]));
        twins.elements.push(Element::spring_damper(
            &format!("{name}.neck"),
            head.as_str(),
            name,
            Coefficients { k: 8.0e3, c: 40.0 },
        ));
    }
    let sys = twins.assemble().unwrap();
    check_against_direct("twins", &sys, &freqs);

    // An unsymmetric damping matrix is refused by `System::new`; a symmetric
    // coupling term added by hand makes the damping far from proportional.
    let mut p = wei_2000().assemble().unwrap().into_parts();
    let extra = 0.2 * p.damping[(0, 0)].abs();
    p.damping[(0, 1)] += extra;
    p.damping[(1, 0)] += extra;
    let sys = System::new(p).unwrap();
    let frf = FrequencyResponse::new(&sys).unwrap();
    for out in sys.dof_labels() {
        let a = frf.transmissibility("seat", out, &freqs).unwrap();
        let b = FrequencyResponse::direct(&sys)
            .unwrap()
            .transmissibility("seat", out, &freqs)
            .unwrap();
        assert!(
            max_rel(&a, &b) < 1e-9,
            "unsymmetric {out}: {:e}",
            max_rel(&a, &b)
        );
    }
}

/// The 24-body chain on 50 frequencies, on 20 000 and on 50 again: the
/// response equals the direct solve whatever the grid (one kernel per
/// system, chosen when it is built).
#[test]
fn long_chain_equals_direct_solve_on_any_grid() {
    let sys = chain(24).assemble().unwrap();
    let (input, output) = ("seat", "b23.z");
    let cheaper = FrequencyResponse::new(&sys).unwrap();
    let large = log_grid(0.1, 60.0, 20_000);
    let small = log_grid(0.5, 40.0, 50);
    for freqs in [&small, &large, &small] {
        let a = cheaper.transmissibility(input, output, freqs).unwrap();
        let c = FrequencyResponse::direct(&sys)
            .unwrap()
            .transmissibility(input, output, freqs)
            .unwrap();
        assert!(
            max_rel(&a, &c) < 1e-9,
            "{}: {}",
            freqs.len(),
            max_rel(&a, &c)
        );
        let a = cheaper.apparent_mass(input, freqs).unwrap();
        let c = FrequencyResponse::direct(&sys)
            .unwrap()
            .apparent_mass(input, freqs)
            .unwrap();
        assert!(
            max_rel(&a, &c) < 1e-9,
            "{}: {}",
            freqs.len(),
            max_rel(&a, &c)
        );
    }
}

#[test]
fn benchmark_chain_fixture_is_the_chain_rule() {
    // fixtures/models/chain_24dof.json (written by benches/scripts/chain_24dof.py,
    // loaded by the solver bench and the timing example) against this crate's
    // `chain(24)`: two writings of one rule, equal value for value (exact:
    // both compute the same IEEE expressions, the file stores them round-trip).
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/models/chain_24dof.json"
    );
    let fixture = Model::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
    let rule = chain(24);
    assert_eq!(fixture.bodies, rule.bodies);
    assert_eq!(fixture.bases, rule.bases);
    assert_eq!(fixture.elements, rule.elements);
}

#[test]
fn held_base_apparent_mass_at_zero_is_an_error() {
    // A mass between floor and ceiling: moving the floor statically strains the
    // ceiling spring, so F/a → ∞ as f → 0.
    let mut m = Model::new("held");
    m.bodies.push(Body::new("mass", 10.0, &[Dof::Z]));
    m.bases.push(Base::new("floor"));
    m.bases.push(Base::new("ceiling"));
    m.elements.push(Element::spring_damper(
        "lower",
        "mass",
        "floor",
        Coefficients { k: 1.0e4, c: 20.0 },
    ));
    m.elements.push(Element::spring_damper(
        "upper",
        "mass",
        "ceiling",
        Coefficients { k: 3.0e4, c: 10.0 },
    ));
    let sys = m.assemble().unwrap();
    let frf = FrequencyResponse::new(&sys).unwrap();
    let err = frf.apparent_mass("floor", &[0.0]).unwrap_err();
    match err {
        // Condensed stiffness k1 k2 / (k1 + k2) = 7500 N/m.
        Error::StaticallyHeld {
            static_stiffness, ..
        } => {
            assert!((static_stiffness - 7500.0).abs() < 1e-9 * 7500.0)
        }
        e => panic!("{e}"),
    }
    let freqs = log_grid(0.1, 100.0, 200);
    check_against_direct("held", &sys, &freqs);
    // The half car's front wheel pitches the car about the rear: a rigid motion,
    // so its apparent mass at 0 Hz is finite (the effective mass rᵀ M r).
    let sys = half_car().assemble().unwrap();
    let frf = FrequencyResponse::new(&sys).unwrap();
    let am = frf.apparent_mass("front_road", &[0.0, 1e-3]).unwrap();
    assert!((am[0] - am[1]).norm() < 1e-4 * am[0].norm());
}

#[test]
fn unknown_labels_name_the_valid_ones() {
    let sys = wei_2000().assemble().unwrap();
    let frf = FrequencyResponse::new(&sys).unwrap();
    let e = frf
        .transmissibility("floor", "pelvis.z", &[1.0])
        .unwrap_err()
        .to_string();
    assert!(e.contains("`floor`") && e.contains("seat.z"), "{e}");
    let e = frf
        .transmissibility("seat", "head.z", &[1.0])
        .unwrap_err()
        .to_string();
    assert!(e.contains("`head.z`") && e.contains("upper_body.z"), "{e}");
    let e = frf
        .transmissibility("seat", "pelvis.z", &[-1.0])
        .unwrap_err();
    assert!(matches!(e, Error::BadFrequency { index: 0, .. }));
}

#[test]
fn undamped_resonance_is_an_error_not_nan() {
    let (m, k) = (1.0, (2.0 * std::f64::consts::PI).powi(2));
    let sys = sdof(m, k, 0.0).assemble().unwrap();
    for frf in [
        FrequencyResponse::new(&sys).unwrap(),
        FrequencyResponse::direct(&sys).unwrap(),
    ] {
        match frf.transmissibility("seat", "mass.z", &[1.0]) {
            Err(Error::UndampedResonance { .. }) => {}
            Ok(t) => assert!(
                t[0].norm() > 1e10 && t[0].re.is_finite() || t[0].norm().is_infinite(),
                "{t:?}"
            ),
            Err(e) => panic!("{e}"),
        }
        let t = frf.transmissibility("seat", "mass.z", &[0.5, 2.0]).unwrap();
        assert!(t.iter().all(|v| v.re.is_finite()));
    }
}

/// A random tree: body i hangs from a random earlier body or the seat.
fn random_tree(masses: &[f64], ks: &[f64], cs: &[f64], parents: &[usize]) -> Model {
    let mut m = Model::new("tree");
    m.bases.push(Base::new("seat"));
    for (i, &mass) in masses.iter().enumerate() {
        m.bodies.push(Body::new(&format!("b{i}"), mass, &[Dof::Z]));
        let parent = if i == 0 {
            "seat".to_string()
        } else {
            let p = parents[i] % (i + 1);
            if p == i {
                "seat".to_string()
            } else {
                format!("b{p}")
            }
        };
        m.elements.push(Element::spring_damper(
            &format!("e{i}"),
            format!("b{i}").as_str(),
            parent.as_str(),
            Coefficients { k: ks[i], c: cs[i] },
        ));
    }
    m
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_trees_modal_sum_equals_direct(
        n in 1usize..9,
        masses in prop::collection::vec(0.5f64..60.0, 9),
        ks in prop::collection::vec(1.0e3f64..2.0e5, 9),
        cs in prop::collection::vec(5.0f64..2.0e3, 9),
        parents in prop::collection::vec(0usize..9, 9),
    ) {
        let model = random_tree(&masses[..n], &ks[..n], &cs[..n], &parents[..n]);
        let sys = model.assemble().unwrap();
        let freqs = log_grid(0.1, 100.0, 60);
        check_against_direct("tree", &sys, &freqs);
    }
}

/// The shrunk case of a `random_trees_modal_sum_equals_direct` failure: the
/// modal sum of the displacement of b5 relative to b0 was 1.7e-9 off the
/// direct solve (the residues are differences of shape entries, whose
/// rounding the modal bound did not see); such responses are now solved
/// directly.
#[test]
fn relative_motion_in_a_lightly_damped_tree_equals_the_direct_solve() {
    let masses = [
        38.956361510037475,
        21.56957905145077,
        28.39445047434709,
        53.88703902502521,
        0.5,
        0.5,
    ];
    let ks = [
        125290.45834158706,
        128412.94783933875,
        174948.08298800339,
        75565.90668357989,
        88998.79457018757,
        6541.474467883023,
    ];
    let cs = [5.0, 5.0, 5.0, 5.0, 5.0, 1332.9809740952733];
    let parents = [0, 2, 1, 0, 0, 6];
    let sys = random_tree(&masses, &ks, &cs, &parents).assemble().unwrap();
    check_against_direct("tree", &sys, &log_grid(0.1, 100.0, 60));
}

/// The dense complex LU solve of `(K − ω² M + iω C) X = Kb + iω Cb`, written
/// here independently of the library's band solver.
fn dense_transmissibility(sys: &System, f: f64) -> nalgebra::DVector<Complex<f64>> {
    let n = sys.n_dofs();
    let w = 2.0 * std::f64::consts::PI * f;
    let d = nalgebra::DMatrix::from_fn(n, n, |i, j| {
        Complex::new(
            sys.stiffness()[(i, j)] - w * w * sys.mass()[(i, j)],
            w * sys.damping()[(i, j)],
        )
    });
    let rhs = nalgebra::DVector::from_fn(n, |i, _| {
        Complex::new(
            sys.input_stiffness()[(i, 0)],
            w * sys.input_damping()[(i, 0)],
        )
    });
    d.lu().solve(&rhs).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// The direct (band, reordered) solve equals a dense LU solve on random
    /// trees with extra cross links, whose natural numbering has a wide band.
    #[test]
    fn direct_solve_equals_dense_lu(
        n in 2usize..12,
        masses in prop::collection::vec(0.5f64..60.0, 12),
        ks in prop::collection::vec(1.0e3f64..2.0e5, 12),
        cs in prop::collection::vec(5.0f64..2.0e3, 12),
        parents in prop::collection::vec(0usize..12, 12),
        links in prop::collection::vec((0usize..12, 0usize..12), 0..4),
    ) {
        let mut model = random_tree(&masses[..n], &ks[..n], &cs[..n], &parents[..n]);
        for (k, (a, b)) in links.iter().enumerate() {
            let (a, b) = (a % n, b % n);
            if a != b {
                model.elements.push(Element::spring_damper(
                    &format!("x{k}"),
                    format!("b{a}").as_str(),
                    format!("b{b}").as_str(),
                    Coefficients { k: ks[k] * 0.5, c: cs[k] * 0.5 },
                ));
            }
        }
        let sys = model.assemble().unwrap();
        let freqs = log_grid(0.1, 100.0, 25);
        let dense: Vec<_> = freqs.iter().map(|&f| dense_transmissibility(&sys, f)).collect();
        for out in 0..n {
            let label = &sys.dof_labels()[out];
            let t = FrequencyResponse::direct(&sys).unwrap().transmissibility("seat", label, &freqs).unwrap();
            for ((f, t), x) in freqs.iter().zip(&t).zip(&dense) {
                let want = x[out];
                // Both are backward-stable eliminations: equal to rounding
                // relative to the component, or to the whole solution for
                // components far below it.
                let scale = x.iter().map(|v| v.norm()).fold(0.0, f64::max);
                let tol = 1e-10 * want.norm() + 1e-14 * scale;
                prop_assert!((t - want).norm() <= tol, "{label} at {f} Hz: {t} vs {want}");
            }
        }
    }
}

/// A grid long enough to be evaluated in parallel pieces gives, bit for bit,
/// what the serial loop gives for its short slices, for every quantity, on
/// every fixture and on a long chain whose roll-off falls back to the direct
/// solve.
/// A large grid runs in pieces on rayon's pool (here the 24-body chain's:
/// 5000 frequencies × 24 terms; the small models stay on one thread): the
/// result is the one a single thread gives, to the last bit, and a grid cut
/// into slices gives the same values to rounding (a slice's blocks start
/// elsewhere, and a block may choose the other of two sums that are both
/// within 1e-11).
#[test]
fn parallel_pieces_equal_one_thread_and_slices() {
    let freqs: Vec<f64> = (0..5000).map(|i| 0.01 * i as f64).collect();
    let one_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two_threads = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let mut systems = fixtures();
    systems.push(("chain(24)".into(), chain(24).assemble().unwrap()));
    let (n_systems, mut compared) = (systems.len(), 0);
    for (name, sys) in systems {
        let frf = FrequencyResponse::new(&sys).unwrap();
        let input = sys.base_labels()[0].clone();
        let output = sys.dof_labels()[sys.n_dofs() - 1].clone();
        type Eval<'a> = Box<dyn Fn(&[f64]) -> Result<Vec<Complex<f64>>, Error> + Sync + 'a>;
        let quantities: [(&str, Eval); 3] = [
            (
                "transmissibility",
                Box::new(|f| frf.transmissibility(&input, &output, f)),
            ),
            ("apparent mass", Box::new(|f| frf.apparent_mass(&input, f))),
            ("impedance", Box::new(|f| frf.impedance(&input, f))),
        ];
        for (quantity, eval) in quantities {
            let whole = match two_threads.install(|| eval(&freqs)) {
                Ok(v) => v,
                // Statically held bases have no apparent mass at 0 Hz.
                Err(Error::StaticallyHeld { .. }) => continue,
                Err(e) => panic!("{name} {quantity}: {e}"),
            };
            let serial = one_thread.install(|| eval(&freqs)).unwrap();
            let pieces: Vec<Complex<f64>> =
                freqs.chunks(1000).flat_map(|f| eval(f).unwrap()).collect();
            assert_eq!(whole.len(), pieces.len());
            compared += 1;
            for (i, ((a, b), c)) in whole.iter().zip(&serial).zip(&pieces).enumerate() {
                assert!(
                    a.re.to_bits() == b.re.to_bits() && a.im.to_bits() == b.im.to_bits(),
                    "{name} {quantity} at {} Hz: {a} (two threads) vs {b} (one)",
                    freqs[i]
                );
                assert!(
                    (a - c).norm() <= 1e-11 * a.norm(),
                    "{name} {quantity} at {} Hz: {a} (whole) vs {c} (slice)",
                    freqs[i]
                );
            }
        }
    }
    // Every transmissibility at least, and the base quantities of most.
    assert!(
        compared >= 2 * n_systems,
        "{compared} of {n_systems} systems"
    );
}
