//! The one error type of `wbv-multibody`.

use wbv_vehicle::{BadValue, JsonFault};

/// What can be wrong with a multibody model, a driver description or a run.
///
/// Every variant names the offending item, the field and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The JSON text is not a valid description.
    #[error("JSON, {0}")]
    Json(JsonFault),
    /// A numeric field is out of its physical range.
    #[error(transparent)]
    BadValue(#[from] BadValue),
    /// A name is used twice, or refers to nothing.
    #[error("{item}: {message}")]
    BadName {
        /// The item, e.g. "joint `neck`".
        item: String,
        /// What is wrong with the name.
        message: String,
    },
    /// The enabled constraints are redundant (their Jacobian is rank
    /// deficient): the joint forces would not be unique.
    #[error(
        "redundant constraints: joints {joints} remove no freedom the others do not already remove (constraint Jacobian rank {rank} of {rows})"
    )]
    Redundant {
        /// The joints whose rows are dependent on the others, comma separated.
        joints: String,
        /// Rank found.
        rank: usize,
        /// Constraint rows.
        rows: usize,
    },
    /// The equilibrium is not stable: the stiffness on the constraint
    /// manifold is not positive definite.
    #[error(
        "static equilibrium is unstable: the reduced stiffness has eigenvalue {value} (mode mostly in {dof})"
    )]
    Unstable {
        /// The most negative eigenvalue (N·m/rad or N/m).
        value: f64,
        /// The coordinate with the largest share of that mode.
        dof: String,
    },
    /// No element holds some freedom in the posture (a floating or freely
    /// hanging body): the posture cannot be an equilibrium.
    #[error("posture cannot be held: nothing supports `{dof}` (force residual {residual})")]
    Unsupported {
        /// The coordinate with the largest unbalanced force.
        dof: String,
        /// The unbalanced generalized force (N or N·m).
        residual: f64,
    },
    /// A Newton iteration did not converge.
    #[error("{stage}: Newton iteration did not converge at t = {time_s} s (residual {residual})")]
    NoConvergence {
        /// Statics or time step.
        stage: &'static str,
        /// Time (s).
        time_s: f64,
        /// The last residual norm.
        residual: f64,
    },
    /// A linear solve met a singular matrix.
    #[error("{stage}: singular system matrix")]
    Singular {
        /// Where.
        stage: &'static str,
    },
    /// A vehicle or road description error.
    #[error(transparent)]
    Vehicle(#[from] wbv_vehicle::Error),
    /// A linear-system error (modes, frequency response).
    #[error(transparent)]
    Solver(#[from] wbv_solver::Error),
}

/// Result with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

pub(crate) fn positive(item: impl Fn() -> String, field: &'static str, value: f64) -> Result<()> {
    BadValue::check(
        item,
        field,
        value,
        value > 0.0,
        "must be positive and finite",
    )?;
    Ok(())
}

pub(crate) fn non_negative(
    item: impl Fn() -> String,
    field: &'static str,
    value: f64,
) -> Result<()> {
    BadValue::check(
        item,
        field,
        value,
        value >= 0.0,
        "must be non-negative and finite",
    )?;
    Ok(())
}

pub(crate) fn finite(item: impl Fn() -> String, field: &'static str, value: f64) -> Result<()> {
    BadValue::check(item, field, value, true, "must be finite")?;
    Ok(())
}
