//! The start of FK along a trajectory: the last two answers extrapolated.

use crate::pose::Pose;

/// The largest step between two answers (m and rad, per coordinate) still
/// taken for the same smooth motion; a larger one is a jump.
const JUMP: f64 = 0.05;

/// The last two FK answers of a sequence, the latest first, and the next
/// solve's start from them: their linear extrapolation (a trajectory's
/// next sample to second order), the latest alone after one answer or a
/// jump (a step of more than 5 cm or 50 mrad in a coordinate), nothing at
/// first.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PoseHistory {
    latest: Option<Pose>,
    previous: Option<Pose>,
}

impl PoseHistory {
    /// The next solve's start.
    #[must_use]
    pub fn guess(&self) -> Option<Pose> {
        let (a, b) = match (self.latest, self.previous) {
            (Some(a), Some(b)) => (a, b),
            (a, _) => return a,
        };
        let smooth = (0..6).all(|k| (a[k] - b[k]).abs() <= JUMP);
        Some(if smooth {
            std::array::from_fn(|k| 2.0 * a[k] - b[k])
        } else {
            a
        })
    }

    /// Records a converged answer.
    pub fn push(&mut self, pose: Pose) {
        self.previous = self.latest.replace(pose);
    }

    /// Forgets every answer (after a failure, or to start afresh).
    pub fn clear(&mut self) {
        *self = Self::default();
    }
}
