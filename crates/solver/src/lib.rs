//! Modes, frequency response, time response and transfer estimation for `wbv-mdof` systems.
//!
//! Everything starts from an assembled [`wbv_mdof::System`]
//! (`M q'' + C q' + K q = Kb u + Cb u' + Mb u''`, absolute DoFs `q`, base motions `u`):
//!
//! - [`modes`] → [`Modes`]: undamped natural frequencies (Hz) and M-orthonormal
//!   shapes of `K φ = ω² M φ`; damped modes ([`DampedMode`]) from the state
//!   matrix, valid for non-proportional damping.
//! - [`FrequencyResponse`]: transmissibility, relative motion, apparent mass
//!   (kg) and impedance (N·s/m) at any frequencies, by continuants for chains
//!   driven at one end (expanded into one rational function for a
//!   displacement of up to six bodies) and by a modal sum over a
//!   decomposition made once for every other system, each with a
//!   per-frequency rounding bound and a direct-solve fallback;
//!   [`FrequencyResponse::direct`] is the reference.
//! - [`find_peak`] → [`Peak`] refined below the grid ([`peaks`] also tells a
//!   double peak and a maximum at the band's edge); [`sweep`] /
//!   [`sweep_percent`] for parameter sensitivity (the front-seat passenger thesis §2.3).
//! - [`simulate`] / [`simulate_with`] → [`TimeHistory`] for a [`BaseMotion`]:
//!   exact first-order-hold discretization (matrix exponential), or
//!   [`Integrator::Newmark`] / [`Integrator::Rk4`] for comparison.
//! - [`welch_transfer`] → [`TransferEstimate`]: H1 and coherence from measured
//!   records (the front-seat passenger thesis §3–4).
//! - [`fit`]: bounded Levenberg–Marquardt least squares for calibrating
//!   model parameters.
//!
//! ```
//! use wbv_mdof::{Base, Body, Coefficients, Dof, Element, Model};
//! use wbv_solver::{BaseMotion, FrequencyResponse, find_peak, modes, simulate};
//!
//! // Wei et al. (2000) seat-person model (the front-seat passenger thesis, Table 2.1; kb, cb from A.2).
//! let mut m = Model::new("Wei 2000");
//! m.bodies.push(Body::new("upper_body", 33.4, &[Dof::Z]));
//! m.bodies.push(Body::new("m2", 10.7, &[Dof::Z]));
//! m.bodies.push(Body::new("pelvis", 6.7, &[Dof::Z]));
//! m.bases.push(Base::new("seat"));
//! m.elements.push(Element::spring_damper(
//!     "k", "pelvis", "seat", Coefficients { k: 81924.0, c: 192.0 },
//! ));
//! m.elements.push(Element::spring_damper(
//!     "k1", "upper_body", "pelvis", Coefficients { k: 35776.0, c: 761.0 },
//! ));
//! m.elements.push(Element::spring_damper(
//!     "k2", "m2", "pelvis", Coefficients { k: 38372.0, c: 458.0 },
//! ));
//! m.elements.push(Element::spring_damper(
//!     "kb", "upper_body", "seat", Coefficients { k: 13000.0, c: 100.0 },
//! ));
//! let sys = m.assemble()?;
//!
//! let modes = modes(&sys)?;
//! assert_eq!(modes.natural_frequencies_hz.len(), 3);
//!
//! let frf = FrequencyResponse::new(&sys)?;
//! let t = frf.transmissibility("seat", "upper_body.z", &[0.0, 5.0])?;
//! assert!((t[0].norm() - 1.0).abs() < 1e-12); // rigid-body limit
//! let am = frf.apparent_mass("seat", &[0.0])?;
//! assert!((am[0].re - 50.8).abs() < 1e-9); // total supported mass (kg)
//! let peak = find_peak(&frf, "seat", "upper_body.z", 0.5, 20.0)?;
//! assert!(peak.magnitude > 1.0);
//!
//! // One second of a 4 Hz seat acceleration sampled at 1 kHz.
//! let samples: Vec<f64> = (0..1000).map(|k| (8.0 * std::f64::consts::PI * k as f64 / 1000.0).sin()).collect();
//! let motion = BaseMotion::Acceleration { base: "seat", samples: &samples };
//! let h = simulate(&sys, &motion, 1e-3, &["upper_body.z"])?;
//! assert_eq!(h.acceleration[0].len(), 1000);
//! # Ok::<(), wbv_solver::Error>(())
//! ```
//!
//! Equations: the state form and the relative-coordinate transformation are in
//! the [`simulate_with`] docs; the modal sum in [`FrequencyResponse`].

#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

mod band;
mod diagonal;
mod error;
mod fit;
mod frf;
mod modal_sum;
mod modes;
mod peak;
mod state;
#[cfg(test)]
mod test_models;
mod time;
mod welch;

pub use error::{Error, Result};
pub use fit::*;
pub use frf::FrequencyResponse;
pub use modes::{DampedMode, Modes, modes};
pub use nalgebra::Complex;
pub use peak::{
    DOUBLE_PEAK_TOLERANCE, Peak, PeakBand, Peaks, SweepPoint, find_peak, peaks, percent_steps,
    sweep, sweep_percent,
};
pub use time::{
    BaseMotion, BaseSeries, Integrator, ResponseBlock, Simulation, TimeHistory, sample_step,
    simulate, simulate_with,
};
pub use welch::{TransferEstimate, WelchOptions, Window, welch_transfer};
