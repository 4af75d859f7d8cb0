//! Irvine's elastic catenary for one cable.
//!
//! Notation (docs/spec.md): the cable runs from its lower end A (the
//! platform) to its upper end B (the tower). `span` L >= 0 is the horizontal
//! distance from A to B, `height` h = z_B - z_A, `l0` the unstrained length,
//! `ea` the axial stiffness EA0 (N) and `w` the weight per unstrained metre
//! (N/m). `horizontal` H > 0 is the horizontal tension and `vertical_a` V_A
//! the vertical force the cable exerts on A (positive up); V_B = V_A + w l0.
//!
//! With s the unstrained arc coordinate from A, V(s) = V_A + w s and
//! T(s) = sqrt(H^2 + V(s)^2), the end-point map is
//!
//! ```text
//! L = H l0 / EA + (H / w) [asinh(V_B / H) - asinh(V_A / H)]
//! h = (V_A l0 + w l0^2 / 2) / EA + (T_B - T_A) / w
//! ```
//!
//! Both right-hand sides are evaluated here in forms without overflow or
//! cancellation: the differences of asinh and of T are rewritten as divided
//! differences, which stay exact as w -> 0 (the elastic line) and as H -> 0
//! (the vertical cable).
//!
//! The map (H, V_A) -> (L, h) is the gradient of the strictly convex
//! complementary energy, so its Jacobian (the cable's compliance matrix) is
//! symmetric positive definite: Newton's direction always reduces the
//! residual, and the backtracking Newton below converges from any start.
//!
//! * [`kernel`]: the end-point map and its derivatives, the shape problem;
//! * [`guess`]: Newton's starting points (elastic parabola, Peyrot);
//! * [`solve`](mod@solve): the forward problem (one-step, Newton, bracketed);
//! * [`derived`]: tensions, lowest point, stretched length, energy, profile.

mod derived;
mod guess;
mod kernel;
mod solve;

pub use derived::{
    end_tensions, lowest_point_below_a, potential, potential_evaluated, profile, stretched_length, tension_range,
    EndTensions, MAX_PROFILE_POINTS,
};
pub(crate) use kernel::norm2;
pub use kernel::{evaluate, shape};
pub use solve::solve;

use crate::error::{positive, Result};

/// Axial stiffness and weight of one cable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cable {
    /// Axial stiffness EA0 (N).
    pub ea: f64,
    /// Weight per unstrained metre, rho g (N/m).
    pub w: f64,
}

impl Cable {
    /// A cable with axial stiffness `ea` (N) and weight per unstrained metre `w` (N/m).
    ///
    /// # Errors
    /// [`CableError::InvalidInput`] unless both are finite and positive.
    pub fn new(ea: f64, w: f64) -> Result<Self> {
        Ok(Self {
            ea: positive("ea", ea)?,
            w: positive("w", w)?,
        })
    }
}

/// End forces of a catenary: the force the cable exerts on its lower end A is
/// `horizontal * e + vertical_a * z_hat`, e the horizontal unit vector A -> B.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EndForces {
    /// Horizontal tension H (N), > 0.
    pub horizontal: f64,
    /// Vertical force at A, V_A (N), positive when the cable pulls A up.
    pub vertical_a: f64,
}

/// Options of the single-cable Newton solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Convergence when the geometric residual is below `tolerance` times the
    /// chord (m/m).
    pub tolerance: f64,
    /// Bound on Newton iterations.
    pub max_iterations: u32,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-12,
            max_iterations: 100,
        }
    }
}

/// A converged catenary solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution {
    /// The end forces.
    pub forces: EndForces,
    /// Newton iterations used.
    pub iterations: u32,
    /// Final geometric residual |(L(H, V_A) - L, h(H, V_A) - h)| (m).
    pub residual: f64,
}

/// The end-point map and its derivatives at one (H, V_A, l0).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Evaluation {
    /// Horizontal span L (m).
    pub span: f64,
    /// Height h = z_B - z_A (m).
    pub height: f64,
    /// Compliance d(L, h)/d(H, V_A) (m/N), symmetric: `[[dL/dH, dL/dV], [dh/dH, dh/dV]]`.
    pub compliance: [[f64; 2]; 2],
    /// d(L, h)/d l0 at fixed (H, V_A) (m/m).
    pub d_length: [f64; 2],
}
