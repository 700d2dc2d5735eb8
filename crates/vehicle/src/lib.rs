//! Half-car and quarter-car vehicles, speed humps, ISO 8608 roads and the
//! vehicle–occupant ride.
//!
//! - [`Vehicle`]: a half car (sprung [`BODY`] with bounce and pitch, front and
//!   rear [`Axle`]s with suspension and tyre) with named [`Seat`]s along the
//!   body; JSON files in `fixtures/vehicles/`. [`Vehicle::model`] builds the
//!   `wbv_mdof::Model` (bases [`FRONT_ROAD`], [`REAR_ROAD`]) with every
//!   [`Occupant`] mounted on its seat point through `Model::mount`, names
//!   prefixed `"<seat>."`: a one-DoF [`SeatedMass`] as in the speed-hump thesis or any
//!   human model with a `seat` base. [`QuarterCar`] for the two-mass case.
//!   [`static_state`] gives the gravity preload; every model is linear about it.
//! - [`Road`]: speed [`Hump`]s (the speed-hump thesis's flat platform, Eq. 2.5, and rounded
//!   profile, Eq. 2.6 corrected; circular, parabolic, sinusoidal, flat-topped),
//!   sequences of humps, ISO 8608 random roads ([`RandomRoad`], classes
//!   [`RoadClass`] A–H, seeded and repeatable). [`RoadProfile::wheel_inputs`]
//!   gives displacement and velocity at both wheels, the rear delayed by
//!   wheelbase / V.
//! - [`Ride`] → [`PreparedRide`] (assembled once) → [`PreparedRide::histories`]
//!   (seat accelerations in the occupant's or the vehicle's axes, [`Frame`])
//!   and [`PreparedRide::run`] ([`RideRow`]: ISO 2631-1 a_w and VDV, ISO
//!   2631-5:2004 S_ed). [`sweep_speeds`] and [`sweep_road_classes`] run in
//!   parallel (rayon) with a progress callback.
//!
//! ```
//! use wbv_vehicle::{Ride, Road, Vehicle};
//!
//! let text = std::fs::read_to_string(concat!(
//!     env!("CARGO_MANIFEST_DIR"),
//!     "/../../fixtures/vehicles/bus_6dof.json"
//! ))?;
//! let bus = Vehicle::from_json(&text)?;
//! let mut ride = Ride::new(bus, Road::seed_rounded_hump());
//! ride.duration_s = 4.0;
//! let rows = ride.prepare()?.run(20.0)?;
//! let (mid, rear) = (&rows[0], &rows[1]);
//! assert_eq!((mid.seat.as_str(), rear.seat.as_str()), ("passenger1", "passenger2"));
//! // The speed-hump thesis: the rear-overhang passenger takes the higher spinal dose.
//! assert!(rear.s_ed > mid.s_ed);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! References: the speed-hump thesis (bus half car, Tables 3.1–3.6 and 4.3–4.4, Eqs.
//! 2.5–2.6 and 3.2–3.13); ISO 8608:2016 (road classes); ISO 2631-1:1997;
//! ISO 2631-5:2004.

#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

mod error;
mod ride;
mod road;
mod vehicle;

pub use error::{BadValue, Error, JsonFault, Result};
pub use ride::{
    DailyExposure, Frame, PreparedRide, Ride, RideHistories, RideRow, SeatHistory, SpineEdition,
    sweep_road_classes, sweep_speeds,
};
pub use road::{
    Hump, ISO8608_N0, PlacedHump, RandomRoad, Road, RoadClass, RoadProfile, SampledProfile,
    WheelInputs,
};
pub use vehicle::{
    AXLE, Axle, BODY, FRONT_AXLE, FRONT_ROAD, GRAVITY, Occupant, QuarterCar, REAR_AXLE, REAR_ROAD,
    ROAD, SEAT_BASE, SEAT_LINE, Seat, SeatedMass, SpringDamper, SprungBody, StaticState, Vehicle,
    static_state,
};
