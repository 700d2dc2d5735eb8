//! temp
use std::time::Instant;
use wbv_mdof::Model;
use wbv_solver::FrequencyResponse;
fn best<T>(reps: usize, mut f: impl FnMut() -> T) -> f64 {
    let mut b = f64::INFINITY;
    for _ in 0..reps {
        let t0 = Instant::now();
        for _ in 0..10 {
            std::hint::black_box(f());
        }
        b = b.min(t0.elapsed().as_secs_f64() / 10.0);
    }
    b
}
fn main() {
    let path = format!(
        "{}/../../fixtures/models/chain_24dof.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let sys = Model::from_json(&std::fs::read_to_string(path).unwrap())
        .unwrap()
        .assemble()
        .unwrap();
    let freqs: Vec<f64> = (0..10_000)
        .map(|i| 0.1 + 49.9 * i as f64 / 9999.0)
        .collect();
    let out = "b23.z";
    let tot = best(30, || {
        FrequencyResponse::new(&sys)
            .unwrap()
            .transmissibility("seat", out, &freqs)
            .unwrap()
    });
    let newt = best(30, || FrequencyResponse::new(&sys).unwrap());
    let frf = FrequencyResponse::new(&sys).unwrap();
    let ev = best(30, || frf.transmissibility("seat", out, &freqs).unwrap());
    let small: Vec<f64> = freqs[..16].to_vec();
    let ev16 = best(30, || frf.transmissibility("seat", out, &small).unwrap());
    println!(
        "total {:.0} us new {:.0} us eval {:.0} us eval16 {:.1} us decomposed {}",
        tot * 1e6,
        newt * 1e6,
        ev * 1e6,
        ev16 * 1e6,
        frf.is_decomposed()
    );
}
