//! The one error type of the core crate.

/// Why a computation refused to give an answer.
///
/// Every public function of the crate returns `Result<_, CableError>`; none
/// panics on bad input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CableError {
    /// An argument is NaN, infinite, out of its physical range or otherwise
    /// unusable.
    #[error("invalid input: {name} = {value} ({reason})")]
    InvalidInput {
        /// Name of the offending argument or field.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// An iterative solve stopped before meeting its tolerance.
    #[error("solver did not converge after {iterations} iterations (residual {residual:.3e})")]
    NotConverged {
        /// Iterations performed.
        iterations: u32,
        /// Residual at the last iterate (m for cable geometry, scaled for statics).
        residual: f64,
    },
    /// The requested pose or lengths need a cable to push, go slack, sag to
    /// the ground or leave its tension limits.
    #[error(
        "cable {} (index {cable}) would be slack, compressed or outside its tension limits (tension {tension:.6e} N)",
        .cable + 1
    )]
    SlackCable {
        /// 0-based index of the offending cable (cable `cable + 1` in the paper's numbering).
        cable: usize,
        /// The tension the statics asked of it (N): non-positive for a
        /// slack or compressed cable, 0 for one that would sag to the
        /// ground, the tension outside a limit otherwise.
        tension: f64,
    },
    /// FK converged to a pose with the platform upside down (tilt > 90 deg).
    #[error("forward kinematics reached a flipped platform (tilt {tilt:.3} rad); give a better guess")]
    Flipped {
        /// Angle between the platform normal and the vertical (rad).
        tilt: f64,
        /// Newton iterations taken.
        iterations: u32,
        /// Scaled statics residual there.
        residual: f64,
    },
    /// FK converged to an unstable equilibrium (a saddle of the potential
    /// energy): a real solution of the statics, but not where the platform
    /// hangs.
    #[error("forward kinematics reached an unstable equilibrium after {iterations} iterations; give a guess near the intended pose")]
    Unstable {
        /// Newton iterations taken.
        iterations: u32,
        /// Scaled statics residual there.
        residual: f64,
    },
    /// The wrench matrix or a Jacobian is singular at this configuration.
    #[error("singular configuration: {what}")]
    Singular {
        /// Which matrix is singular.
        what: &'static str,
    },
}

/// The status of one row of a batch: 0 where it solved, else the kind of
/// its error ([`CableError::status`]), with each code's name; 5 is left
/// for an error of none of these kinds.
pub const STATUS: [(i8, &str); 6] = [
    (0, "ok"),
    (1, "invalid input"),
    (2, "not converged"),
    (3, "slack cable"),
    (4, "singular configuration"),
    (5, "other error"),
];

impl CableError {
    /// This error's row status, a code of [`STATUS`].
    #[must_use]
    pub fn status(&self) -> i8 {
        match self {
            Self::InvalidInput { .. } => 1,
            Self::NotConverged { .. } | Self::Flipped { .. } | Self::Unstable { .. } => 2,
            Self::SlackCable { .. } => 3,
            Self::Singular { .. } => 4,
        }
    }

    /// The iterations a solver spent before this error, where it reports them.
    #[must_use]
    pub fn iterations(&self) -> Option<u32> {
        match *self {
            Self::NotConverged { iterations, .. }
            | Self::Flipped { iterations, .. }
            | Self::Unstable { iterations, .. } => Some(iterations),
            _ => None,
        }
    }
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, CableError>;

/// Checks that `value` is finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CableError::InvalidInput {
            name,
            value,
            reason: "must be finite",
        })
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CableError::InvalidInput {
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(CableError::InvalidInput {
            name,
            value,
            reason: "must be finite and >= 0",
        })
    }
}
