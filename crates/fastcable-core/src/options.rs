//! Options of the kinematics solvers, validated before any solve.

use crate::catenary::SolverOptions;
use crate::distribution::Distribution;
use crate::error::{CableError, Result};

/// Options of the kinematics solvers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinematicsOptions {
    /// Relative tolerance of the cable equations (m per m of chord).
    pub length_tolerance: f64,
    /// Tolerance of the statics residual, relative to the platform weight
    /// (forces) and weight times platform radius (moments).
    pub wrench_tolerance: f64,
    /// FK: the accuracy of the answer's pose (m for its position, rad for
    /// its angles). FK stops after a full Newton step shorter than this,
    /// which leaves an error far below it (the convergence is quadratic),
    /// or where the statics residual is within `length_tolerance` and
    /// `wrench_tolerance`. Looser, it stops sooner; the iterates are the
    /// same whatever its value.
    pub step_tolerance: f64,
    /// Bound on outer Newton iterations, every stage and fallback included.
    pub max_iterations: u32,
    /// Options of the inner single-cable solves.
    pub cable: SolverOptions,
    /// How redundant robots (m > 6) share the load among their cables.
    pub distribution: Distribution,
}

impl Default for KinematicsOptions {
    fn default() -> Self {
        Self {
            length_tolerance: 1e-12,
            wrench_tolerance: 1e-11,
            step_tolerance: 1e-11,
            max_iterations: 60,
            cable: SolverOptions::default(),
            distribution: Distribution::MinNorm,
        }
    }
}

impl KinematicsOptions {
    /// Checks every field: tolerances finite and in (0, 1), at least one iteration.
    ///
    /// # Errors
    /// [`CableError::InvalidInput`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("length_tolerance", self.length_tolerance),
            ("wrench_tolerance", self.wrench_tolerance),
            ("step_tolerance", self.step_tolerance),
            ("cable.tolerance", self.cable.tolerance),
        ] {
            if !(v > 0.0 && v < 1.0) {
                return Err(CableError::InvalidInput {
                    name,
                    value: v,
                    reason: "tolerances must be in (0, 1)",
                });
            }
        }
        for (name, v) in [
            ("max_iterations", self.max_iterations),
            ("cable.max_iterations", self.cable.max_iterations),
        ] {
            if v == 0 {
                return Err(CableError::InvalidInput {
                    name,
                    value: 0.0,
                    reason: "at least one iteration is needed",
                });
            }
        }
        Ok(())
    }
}
