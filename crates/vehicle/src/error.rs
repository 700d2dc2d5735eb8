//! The one error type of `wbv-vehicle`.

/// What can be wrong with a vehicle description, a road or a ride request.
///
/// Every variant names the offending item, the field and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The JSON text is not a valid vehicle description.
    #[error("vehicle JSON, {0}")]
    Json(JsonFault),
    /// A numeric field is out of its physical range (non-positive, negative or
    /// not finite).
    #[error(transparent)]
    BadValue(#[from] BadValue),
    /// Two seats share a name.
    #[error("vehicle `{vehicle}`: two seats are named `{name}`")]
    DuplicateSeat {
        /// Vehicle name.
        vehicle: String,
        /// The repeated seat name.
        name: String,
    },
    /// A request names a seat the vehicle does not have.
    #[error("vehicle `{vehicle}`: no seat named `{name}`")]
    UnknownSeat {
        /// Vehicle name.
        vehicle: String,
        /// The seat asked for.
        name: String,
    },
    /// An occupant model has no base named `seat` to sit on.
    #[error("occupant of seat `{seat}`: model `{model}` has no base named `seat`")]
    NoSeatBase {
        /// Seat name.
        seat: String,
        /// The occupant model's name.
        model: String,
    },
    /// An occupant model cannot be mounted on its seat.
    #[error("occupant of seat `{seat}`: {source}")]
    Occupant {
        /// Seat name.
        seat: String,
        /// What `wbv-mdof` reported.
        source: wbv_mdof::Error,
    },
    /// A road name the parser does not know.
    #[error("road `{name}`: {message}")]
    UnknownRoad {
        /// The name given.
        name: String,
        /// What is accepted.
        message: String,
    },
    /// The assembled model is rejected by `wbv-mdof`.
    #[error(transparent)]
    Model(#[from] wbv_mdof::Error),
    /// A numerical stage of the vehicle crate itself failed (the road's FFT).
    #[error("{stage}: {message}")]
    Numerics {
        /// Which stage ("random road", ...).
        stage: &'static str,
        /// What went wrong.
        message: String,
    },
    /// The time response of the ride failed.
    #[error("time response at {speed_kmh} km/h: {source}")]
    TimeResponse {
        /// Vehicle speed (km/h).
        speed_kmh: f64,
        /// What `wbv-solver` reported.
        source: wbv_solver::Error,
    },
    /// An ISO 2631 figure of a seat's record failed.
    #[error("ISO 2631 metrics of seat `{seat}` at {speed_kmh} km/h: {source}")]
    Metric {
        /// Seat name.
        seat: String,
        /// Vehicle speed (km/h).
        speed_kmh: f64,
        /// What `wbv-iso2631` reported.
        source: wbv_iso2631::Error,
    },
    /// A ride output is missing from the assembled model (a seat's occupant
    /// without the DoF the ride reports, a road base no element acts on).
    #[error("ride assembly: the assembled model has no {what} `{label}`")]
    MissingOutput {
        /// "DoF" or "input".
        what: &'static str,
        /// The label looked for.
        label: String,
    },
}

/// Where and why a JSON text could not be read (the description crates
/// share it: each names its own kind of text before it).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line} column {column}: {message}")]
pub struct JsonFault {
    /// Line of the fault (1-based).
    pub line: usize,
    /// Column of the fault (1-based).
    pub column: usize,
    /// What the reader found wrong.
    pub message: String,
}

impl From<&serde_json::Error> for JsonFault {
    /// The reader's fault, its message without the position it appends.
    fn from(e: &serde_json::Error) -> JsonFault {
        let m = e.to_string();
        JsonFault {
            line: e.line(),
            column: e.column(),
            message: match m.rfind(" at line ") {
                Some(i) => m[..i].to_owned(),
                None => m,
            },
        }
    }
}

/// A numeric field out of its physical range (the description crates share it).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{item}: `{field}` {expected}, got {value}")]
pub struct BadValue {
    /// The item, e.g. "seat `passenger1`" or "rounded hump".
    pub item: String,
    /// The field, e.g. "x" or "height".
    pub field: &'static str,
    /// What it must be, e.g. "must be positive and finite".
    pub expected: &'static str,
    /// The value given.
    pub value: f64,
}

impl BadValue {
    /// `Ok(value)` when `value` is finite and `in_range`, else the fault of
    /// `item`'s `field` saying what it is `expected` to be.
    ///
    /// # Errors
    /// The [`BadValue`] when `value` is not finite or not `in_range`.
    pub fn check(
        item: impl FnOnce() -> String,
        field: &'static str,
        value: f64,
        in_range: bool,
        expected: &'static str,
    ) -> std::result::Result<f64, BadValue> {
        if value.is_finite() && in_range {
            Ok(value)
        } else {
            Err(BadValue {
                item: item(),
                field,
                expected,
                value,
            })
        }
    }
}

/// Result with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// `Ok(v)` when `v` is finite and positive, else a [`Error::BadValue`].
pub(crate) fn positive(item: impl FnOnce() -> String, field: &'static str, v: f64) -> Result<f64> {
    Ok(BadValue::check(
        item,
        field,
        v,
        v > 0.0,
        "must be positive and finite",
    )?)
}

/// `Ok(v)` when `v` is finite and not negative, else a [`Error::BadValue`].
pub(crate) fn non_negative(
    item: impl FnOnce() -> String,
    field: &'static str,
    v: f64,
) -> Result<f64> {
    Ok(BadValue::check(
        item,
        field,
        v,
        v >= 0.0,
        "must be finite and not negative",
    )?)
}

/// `Ok(v)` when `v` is finite, else a [`Error::BadValue`].
pub(crate) fn finite(item: impl FnOnce() -> String, field: &'static str, v: f64) -> Result<f64> {
    Ok(BadValue::check(item, field, v, true, "must be finite")?)
}
