//! wbv: a toolkit for human whole-body vibration.
//!
//! From a subject's anthropometry to a biodynamic lumped-parameter model, its
//! modes and transmissibility, its response on a vehicle crossing a speed
//! hump, and the ISO 2631 exposure figures. Each stage is its own crate,
//! re-exported here under a module:
//!
//! | module | crate | what it holds |
//! |---|---|---|
//! | [`mdof`] | `wbv-mdof` | [`Model`](mdof::Model) (bodies, bases, spring-dampers), assembly into a [`System`](mdof::System), mounting |
//! | [`solver`] | `wbv-solver` | [`modes`](solver::modes), [`FrequencyResponse`](solver::FrequencyResponse), peaks and sweeps, time response |
//! | [`anthropometry`] | `wbv-anthropometry` | [`Subject`](anthropometry::Subject), truncated ellipsoids, model [`template`](anthropometry::template)s |
//! | [`iso2631`] | `wbv-iso2631` | [`Weighting`](iso2631::Weighting)s, a_w, VDV, MTVV, A(8), health zones, ISO 2631-5 S_ed |
//! | [`vehicle`] | `wbv-vehicle` | half-car [`Vehicle`](vehicle::Vehicle)s, humps and ISO 8608 roads, [`Ride`](vehicle::Ride)s |
//!
//! [`prelude`] brings the main types into scope at once.
//!
//! ```
//! use wbv::prelude::*;
//!
//! // Seat-to-head transmissibility of the seated 9-DoF template with a 15° backrest.
//! let opts = TemplateOptions { backrest: Some(Backrest::Angle(15.0)), ..Default::default() };
//! let human = template("seated_9dof", &opts)?;
//! let frf = FrequencyResponse::new(&human.assemble()?)?;
//! let peak = find_peak(&frf, "seat", "head.z", 0.5, 20.0)?;
//! assert!(peak.magnitude > 1.0 && peak.frequency_hz > 1.0);
//!
//! // Its ISO 2631-1 weighting factor at the peak frequency.
//! let w = Weighting::Wk.magnitude(peak.frequency_hz);
//! assert!(w > 0.9 && w < 1.1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The examples under `crates/wbv/examples/` reproduce the four source
//! studies end to end: `cargo run --release -p wbv --example bhardawaj_stht_backrest`
//! (and `wei_2000_sensitivity`, `ajayi_2023_segment_transmissibility`,
//! `bus_hump_sed_speed`).

#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub use wbv_anthropometry as anthropometry;
pub use wbv_iso2631 as iso2631;
pub use wbv_mdof as mdof;
pub use wbv_multibody as multibody;
pub use wbv_solver as solver;
pub use wbv_vehicle as vehicle;

/// The main types and functions of every stage, for `use wbv::prelude::*`.
pub mod prelude {
    pub use wbv_anthropometry::{Backrest, Subject, TemplateOptions, template};
    pub use wbv_iso2631::{Exposure, Weighting, evaluate, sed_2004};
    pub use wbv_mdof::{
        Axis, Base, Body, Coefficients, Dof, Element, Endpoint, Model, Mounting, System,
    };
    pub use wbv_solver::{
        BaseMotion, FrequencyResponse, Modes, Peak, PeakBand, find_peak, modes, simulate,
        sweep_percent,
    };
    pub use wbv_vehicle::{Occupant, Ride, RideRow, Road, Vehicle, sweep_speeds};
}
