//! fastcable-core: the kinematics and statics of cable-driven parallel
//! robots with heavy, elastic cables: any number m >= 6 of cables on one
//! 6-DOF platform.
//!
//! The modules depend on each other one way, in this order:
//!
//! * [`error`], [`linalg`]: the error type, validators, small dense solves;
//! * [`pose`]: poses and rotations;
//! * [`catenary`]: Irvine's elastic catenary for one cable (forward and shape
//!   problems, end tensions, profile); [`line`](mod@line): the straight elastic line;
//! * [`pulley`]: the exit point and wrap of a cable over a pulley;
//! * [`model`]: the immutable robot ([`Manipulator`], FAST's Table 1 via
//!   [`Manipulator::fast`]);
//! * [`model_file`]: model files (TOML) read into models, the shipped
//!   ones among them;
//! * [`geometry`]: where each cable runs at a pose;
//! * [`force`]: the cable laws (one cable's pull and its derivative);
//! * [`statics`]: wrench matrix, required wrench, tensions, pose Jacobian;
//! * [`distribution`]: the tension distribution of redundant robots (a QP);
//! * [`options`], [`data`]: solver options and per-thread scratch state;
//! * [`equilibrium`]: the force balance at a pose for fixed lengths;
//! * [`ik`](mod@ik), [`fk`](mod@fk), [`stiffness`](mod@stiffness): inverse and forward
//!   kinematics and the platform stiffness for either [`CableModel`];
//! * [`parameter_jacobian`]: the rate of an equilibrium pose in every model parameter;
//! * [`dynamics`]: the natural frequencies and mode shapes of the platform
//!   on lumped-mass or quasi-static cables;
//! * [`batch`]: parallel batches with results independent of the thread count.
//!
//! SI units throughout (m, N, kg, s, rad). Nothing here panics on bad input:
//! every failure is a [`CableError`].

pub mod batch;
pub mod catenary;
pub mod data;
pub mod distribution;
pub mod dynamics;
pub mod equilibrium;
pub mod error;
pub mod feasibility;
pub mod fk;
pub mod force;
pub mod geometry;
pub mod ik;
pub mod linalg;
pub mod line;
mod lp;
mod margin_lp;
pub mod model;
pub mod model_file;
pub mod options;
pub mod parameter_jacobian;
pub mod pose;
pub mod pulley;
pub mod statics;
pub mod stiffness;
mod taut;

pub use catenary::{Cable, EndForces, SolverOptions};
pub use data::Data;
pub use distribution::Distribution;
pub use error::{CableError, Result};
pub use fk::{fk, fk_into, FkSolution};
pub use force::CableModel;
pub use ik::{ik, ik_catenary, ik_into, ik_line, IkSolution};
pub use model::{CableSpec, Manipulator, MIN_CABLES};
pub use options::KinematicsOptions;
pub use pose::Pose;
pub use stiffness::{net_wrench, stiffness, twist_stiffness};
