//! fastcable-core: the kinematics and statics of cable-driven parallel
//! robots with heavy, elastic cables.
//!
//! * [`catenary`]: Irvine's elastic catenary for one cable (forward and shape
//!   problems, end tensions, profile); [`line`](mod@line): the straight elastic line.
//! * [`Manipulator`]: an immutable six-cable model (FAST's Table 1 via
//!   [`Manipulator::fast`]); [`Data`]: per-thread scratch state.
//! * [`ik`](ik::ik), [`fk`](fk::fk), [`stiffness`](fk::stiffness()): inverse and
//!   forward kinematics and the platform stiffness for either [`CableModel`].
//! * [`batch`]: parallel batches with results independent of the thread count.
//!
//! SI units throughout (m, N, kg, s, rad). Nothing here panics on bad input:
//! every failure is a [`CableError`].

pub mod batch;
pub mod catenary;
pub mod error;
pub mod fk;
mod fk_coupled;
pub mod force;
pub mod geometry;
pub mod ik;
pub mod line;
pub mod model;
pub mod pose;
pub mod statics;

pub use catenary::{Cable, EndForces, SolverOptions};
pub use error::{CableError, Result};
pub use fk::{fk, net_wrench, stiffness, Data, FkSolution};
pub use force::CableModel;
pub use ik::{ik, ik_catenary, ik_line, IkSolution, KinematicsOptions};
pub use model::{Manipulator, N_CABLES};
pub use pose::Pose;
