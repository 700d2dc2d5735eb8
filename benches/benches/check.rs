//! `wbv check` of large models: a vertical chain of 5 000 bodies and a
//! chain of 50 000 bases each moving with the next (`moves_with`), through
//! [`Model::check`] (what `wbv check` runs after reading the file). Both
//! must take well under 2 s: the floating-body test runs on the envelope
//! factorization of the sparse stiffness, and each `moves_with` link is
//! followed once.

use criterion::{Criterion, criterion_group, criterion_main};
use wbv_mdof::{Base, Body, Coefficients, Dof, Element, Model};

/// `n` bodies of 10 kg in a vertical chain on the seat.
pub fn body_chain(n: usize) -> Model {
    let mut m = Model::new("chain");
    m.bases.push(Base::new("seat"));
    let mut prev = "seat".to_string();
    for i in 0..n {
        let name = format!("b{i}");
        m.bodies.push(Body::new(&name, 10.0, &[Dof::Z]));
        m.elements.push(Element::spring_damper(
            &format!("k{i}"),
            prev.as_str(),
            name.as_str(),
            Coefficients { k: 1e4, c: 100.0 },
        ));
        prev = name;
    }
    m
}

/// One body on a seat that is the end of a chain of `n` bases, each
/// moving with the next.
pub fn base_chain(n: usize) -> Model {
    let mut m = Model::new("bases");
    for i in 0..n {
        let name = format!("base{i}");
        m.bases.push(if i + 1 < n {
            Base::moving_with(&name, &format!("base{}", i + 1))
        } else {
            Base::new(&name)
        });
    }
    m.bodies.push(Body::new("mass", 80.0, &[Dof::Z]));
    m.elements.push(Element::spring_damper(
        "cushion",
        "mass",
        "base0",
        Coefficients { k: 8e4, c: 1e3 },
    ));
    m
}

fn check(c: &mut Criterion) {
    let chain = body_chain(5_000);
    let bases = base_chain(50_000);
    let mut g = c.benchmark_group("check");
    g.sample_size(10);
    g.bench_function("chain_5000_bodies", |b| {
        b.iter(|| chain.check().map(|l| l.dofs.len()))
    });
    g.bench_function("moves_with_chain_50000_bases", |b| {
        b.iter(|| bases.check().map(|l| l.bases.len()))
    });
    g.finish();
}

criterion_group!(benches, check);
criterion_main!(benches);
