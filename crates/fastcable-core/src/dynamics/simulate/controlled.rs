//! A controller in the loop: the state at each time goes to a callback,
//! whose lengths the winches hold until the next time.

use super::{Sample, Simulation};
use crate::error::CableError;

impl Simulation {
    /// Moves the state through `times` under a controller. At each time
    /// the state is recorded (`record`) and handed to `controller`, and the
    /// lengths it returns (one per cable) hold from that time to the next
    /// one: a zero-order hold, the command jumping at each time. Until the
    /// first time the current command holds. The wrench reaches row i of
    /// `wrench` at `times[i]`, linear in between, as for [`Self::run`].
    ///
    /// The state recorded at a time is the one the previous command led
    /// to, before the controller's answer takes hold. Returns the lengths
    /// the controller gave, m per time.
    ///
    /// The controller's own error type `E` carries its failures out of the
    /// run unchanged; the run's own errors become `E` by `From`.
    ///
    /// # Errors
    /// As for [`Self::run`]; [`CableError::InvalidInput`] naming `lengths`
    /// where the controller returns other than one length per cable, or
    /// `wrench` without one row per time; the controller's errors.
    pub fn run_controlled<E: From<CableError>>(
        &mut self,
        times: &[f64],
        wrench: &[[f64; 6]],
        mut controller: impl FnMut(&Sample) -> Result<Vec<f64>, E>,
        mut record: impl FnMut(Sample),
    ) -> Result<Vec<f64>, E> {
        let m = self.model.n_cables();
        if wrench.len() != times.len() {
            return Err(CableError::InvalidInput {
                name: "wrench",
                value: wrench.len() as f64,
                reason: "need one wrench per time",
            }
            .into());
        }
        // Every time and wrench checked before the state moves.
        let mut prev = self.t;
        for (&t, w) in times.iter().zip(wrench) {
            if !(t.is_finite() && t >= prev) {
                return Err(CableError::InvalidInput {
                    name: "t",
                    value: t,
                    reason: "times must be finite and non-decreasing",
                }
                .into());
            }
            prev = t;
            for &v in w {
                crate::error::finite("wrench", v)?;
            }
        }
        let mut commanded = Vec::with_capacity(times.len() * m);
        for (&t, w) in times.iter().zip(wrench) {
            let held = self.lengths.clone();
            let mut reached = None;
            self.run(&[t], &held, std::slice::from_ref(w), |s| reached = Some(s))?;
            let state = reached.unwrap_or_else(|| self.sample());
            let next = controller(&state)?;
            record(state);
            if next.len() != m {
                return Err(CableError::InvalidInput {
                    name: "lengths",
                    value: next.len() as f64,
                    reason: "the controller must return one length per cable",
                }
                .into());
            }
            // No time passes: the command jumps to the controller's.
            self.run(&[t], &next, std::slice::from_ref(w), |_| {})?;
            commanded.extend_from_slice(&next);
        }
        Ok(commanded)
    }
}
