//! Frequency response by a direct complex solve, for calibration and checks:
//! a thin wrapper over [`wbv_solver::FrequencyResponse::direct`].
//!
//! For a base displacement `u = U e^{iωt}` on one input, the DoF amplitudes
//! solve `(K − ω²M + iωC) X = (Kb + iωCb) U` (the reference the
//! solver's modal path is tested against). Transmissibility is `X_out / U`
//! (displacement and acceleration ratios agree for harmonic motion); apparent
//! mass is the driving force along the input divided by the input
//! acceleration, with `F = (Kbb + iωCbb − ω²Mbb) U − (Kb + iωCb − ω²Mb)ᵀ X`
//! (`Mb`, `Mbb` the inertia of bodies tied to a base by joints). The solve and the
//! force are wbv-solver's; this type adds assembly from a [`Model`],
//! single-frequency calls, the peak by [`wbv_solver::find_peak`], and this
//! crate's [`Error`].

use wbv_mdof::{Model, System};
use wbv_solver::{Complex, FrequencyResponse};

pub use wbv_solver::Peak;

use crate::error::{Error, Result};

/// A model assembled once and planned for direct solves
/// ([`FrequencyResponse::direct`]), evaluated at one frequency per call.
#[derive(Debug, Clone)]
pub struct DirectResponse {
    name: String,
    frf: FrequencyResponse,
}

impl DirectResponse {
    /// Assembles `model` and plans the direct solve.
    ///
    /// # Errors
    /// [`Error::Model`] when the model does not validate; [`Error::Solver`]
    /// when its stiffness matrix is not positive definite.
    pub fn new(model: &Model) -> Result<Self> {
        let sys = model.assemble()?;
        Ok(DirectResponse {
            name: model.name.clone(),
            frf: FrequencyResponse::direct(&sys)?,
        })
    }

    /// The assembled system.
    pub fn system(&self) -> &System {
        self.frf.system()
    }

    /// The underlying wbv-solver planner (direct method), for evaluating many
    /// frequencies in one call.
    pub fn frequency_response(&self) -> &FrequencyResponse {
        &self.frf
    }

    fn check_input(&self, input: &str) -> Result<()> {
        let found = self.system().base_index(input);
        found.map(drop).ok_or_else(|| self.unknown("input", input))
    }

    fn check_output(&self, output: &str) -> Result<()> {
        let found = self.system().dof_index(output);
        found
            .map(drop)
            .ok_or_else(|| self.unknown("output DoF", output))
    }

    fn unknown(&self, kind: &'static str, label: &str) -> Error {
        Error::UnknownLabel {
            model: self.name.clone(),
            kind,
            label: label.to_owned(),
        }
    }

    /// This crate's error for a solver error.
    fn solver_error(&self, e: wbv_solver::Error) -> Error {
        match e {
            wbv_solver::Error::UndampedResonance { frequency_hz } => Error::SingularResponse {
                model: self.name.clone(),
                frequency_hz,
            },
            other => Error::Solver(other),
        }
    }

    /// Complex transmissibility from `input` (e.g. `seat`) to DoF `output`
    /// (e.g. `head.z`) at `f_hz` (Hz, ≥ 0; at 0 Hz the static solve).
    ///
    /// # Errors
    /// [`Error::UnknownLabel`], [`Error::SingularResponse`] (an undamped mode
    /// at `f_hz`), [`Error::Solver`] for a negative or non-finite `f_hz`.
    pub fn transmissibility(&self, input: &str, output: &str, f_hz: f64) -> Result<Complex<f64>> {
        self.check_input(input)?;
        self.check_output(output)?;
        let t = self
            .frf
            .transmissibility(input, output, &[f_hz])
            .map_err(|e| self.solver_error(e))?;
        Ok(t[0])
    }

    /// Complex apparent mass (kg) at `input` at `f_hz` (Hz, > 0).
    ///
    /// # Errors
    /// As [`DirectResponse::transmissibility`].
    pub fn apparent_mass(&self, input: &str, f_hz: f64) -> Result<Complex<f64>> {
        self.check_input(input)?;
        let m = self
            .frf
            .apparent_mass(input, &[f_hz])
            .map_err(|e| self.solver_error(e))?;
        Ok(m[0])
    }

    /// The maximum of `|T|` from `input` to `output` in `[from_hz, to_hz]`, by
    /// [`wbv_solver::find_peak`] (the project's one peak search: a logarithmic
    /// grid plus the damped natural frequencies, refined by golden section).
    /// Where two maxima are within 1 % of each other, [`wbv_solver::peaks`] on
    /// [`DirectResponse::frequency_response`] reports both.
    ///
    /// # Errors
    /// As [`DirectResponse::transmissibility`]; [`Error::Solver`] unless
    /// `0 ≤ from_hz < to_hz` (finite).
    pub fn peak(&self, input: &str, output: &str, from_hz: f64, to_hz: f64) -> Result<Peak> {
        self.check_input(input)?;
        self.check_output(output)?;
        wbv_solver::find_peak(&self.frf, input, output, from_hz, to_hz)
            .map_err(|e| self.solver_error(e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mass `m` (kg) on the seat through `k` (N/m) and `c` (N·s/m), in the
    /// model file format.
    fn sdof(m: f64, k: f64, c: f64) -> Model {
        let json = format!(
            r#"{{"name": "sdof", "bodies": [{{"name": "head", "mass": {m:e}, "dofs": ["z"]}}],
                "bases": [{{"name": "seat"}}],
                "elements": [{{"name": "k", "between": ["head", "seat"], "k": {k:e}, "c": {c:e}}}]}}"#
        );
        Model::from_json(&json).unwrap()
    }

    #[test]
    fn sdof_transmissibility_matches_closed_form() {
        // |T| = √((k² + (cω)²) / ((k − mω²)² + (cω)²)), base-excited SDOF.
        let (m, k, c) = (50.0, 5.0e4, 800.0);
        let r = DirectResponse::new(&sdof(m, k, c)).unwrap();
        for f in [0.5, 3.0, 5.03, 12.0] {
            let w: f64 = 2.0 * std::f64::consts::PI * f;
            let exact =
                ((k * k + (c * w).powi(2)) / ((k - m * w * w).powi(2) + (c * w).powi(2))).sqrt();
            let got = r.transmissibility("seat", "head.z", f).unwrap().norm();
            assert!((got / exact - 1.0).abs() < 1e-12, "{f}: {got} vs {exact}");
            // Apparent mass of an SDOF: m (k + icω) / (k − mω² + icω).
            let am =
                Complex::new(m, 0.0) * Complex::new(k, c * w) / Complex::new(k - m * w * w, c * w);
            let got = r.apparent_mass("seat", f).unwrap();
            assert!((got - am).norm() / am.norm() < 1e-10);
        }
    }

    #[test]
    fn sdof_peak_matches_closed_form() {
        // Peak of base-excited |T|: ω² = (k/m)(√(1 + 8ζ²) − 1)/(4ζ²).
        let (m, k, c): (f64, f64, f64) = (50.0, 5.0e4, 800.0);
        let zeta = c / (2.0 * (k * m).sqrt());
        let wn2 = k / m;
        let w2 = wn2 * ((1.0 + 8.0 * zeta * zeta).sqrt() - 1.0) / (4.0 * zeta * zeta);
        let f = w2.sqrt() / (2.0 * std::f64::consts::PI);
        let p = DirectResponse::new(&sdof(m, k, c))
            .unwrap()
            .peak("seat", "head.z", 0.5, 20.0)
            .unwrap();
        assert!(
            (p.frequency_hz - f).abs() < 1e-5,
            "{} vs {f}",
            p.frequency_hz
        );
    }

    #[test]
    fn undamped_resonance_is_a_singular_response() {
        // k = (2π)² N/m, m = 1 kg, c = 0: f_n = √(k/m)/2π = 1 Hz, where
        // K − ω²M is exactly zero.
        let w = 2.0 * std::f64::consts::PI;
        let r = DirectResponse::new(&sdof(1.0, w * w, 0.0)).unwrap();
        assert!(matches!(
            r.transmissibility("seat", "head.z", 1.0),
            Err(Error::SingularResponse { .. })
        ));
    }

    #[test]
    fn unknown_labels_are_errors() {
        let r = DirectResponse::new(&sdof(1.0, 1.0, 0.0)).unwrap();
        assert!(matches!(
            r.transmissibility("floor", "head.z", 1.0),
            Err(Error::UnknownLabel { .. })
        ));
        assert!(matches!(
            r.transmissibility("seat", "neck.z", 1.0),
            Err(Error::UnknownLabel { .. })
        ));
        assert!(matches!(
            r.apparent_mass("floor", 1.0),
            Err(Error::UnknownLabel { .. })
        ));
        assert!(r.peak("seat", "head.z", 5.0, 1.0).is_err());
        assert!(matches!(
            r.transmissibility("seat", "head.z", -1.0),
            Err(Error::Solver(_))
        ));
    }
}
