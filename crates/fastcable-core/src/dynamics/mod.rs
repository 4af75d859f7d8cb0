//! Dynamics of a platform on heavy cables: the natural frequencies and
//! mode shapes of the undamped motion about a static equilibrium
//! ([`modes`], [`cable_modes`]), and the motion in time ([`Simulation`]).
//!
//! Two kinds of model (see [`ModeModel`]):
//!
//! * lumped cables: each cable's free span is N equal
//!   segments whose nodes carry its mass, so the platform's modes and the
//!   cables' own string modes come out together. Its modes converge to
//!   those of the continuous sagging cables as O(N^-2), and its static
//!   equilibrium to Irvine's catenary at the same rate;
//! * quasi-static cables: each cable holds its static catenary (or straight
//!   line) at every instant, massless; the platform alone has inertia, and
//!   the modes are the eigenpairs of the sag-aware stiffness with the
//!   platform's mass matrix.
//!
//! Coordinates (of a mode, of a step): the platform's displacement of its
//! centre of mass and small rotation vector (inertial frame), then (lumped)
//! every interior node's displacement. Over a pulley, a cable's free span
//! starts at the exit point of its static solution, held fixed.
//!
//! * `arrow`: the arrowhead matrices, their factorisation and inertia;
//! * `eigen`: the certified shift-invert block Lanczos;
//! * `lumped`: the lumped model's energy, gradient and Hessian, its statics;
//! * `modes`, `cable`: the robot's modes and one cable's;
//! * `simulate`: the integration in time (implicit; for the quasi-static
//!   models also trigonometric, on the kernel `trig`).

mod arrow;
mod cable;
pub(crate) mod eigen;
mod krylov;
mod lumped;
mod modes;
mod projection;
mod simulate;
mod trig;

use nalgebra::{Matrix3, Vector3};

use crate::catenary::{self, Cable, EndForces};
use crate::data::Data;
use crate::equilibrium::evaluate_at;
use crate::error::{CableError, Result};
use crate::force::CableModel;
use crate::model::Manipulator;
use crate::options::KinematicsOptions;
use crate::pose::{position, rotation, Pose};
use crate::pulley;
pub use cable::{cable_modes, CableModes};
use lumped::{Lumped, LumpedCable, Platform};
pub use modes::{modes, modes_batch, Modes};
pub use simulate::{simulate_batch, Integrator, Payout, Run, RunRecord, Sample, SimOptions, Simulation};

/// Which model of the cables the modes are of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ModeModel {
    /// Lumped-mass cables: the cables' inertia included.
    Lumped,
    /// Massless cables in their static shape (catenary or line).
    QuasiStatic(CableModel),
}

/// Options of [`modes`] and [`cable_modes`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeOptions {
    /// Segments per cable of the lumped model; `None`: doubled from 8 until
    /// the frequencies change by less than `convergence` (relative).
    pub segments: Option<usize>,
    /// The relative change of every frequency reported at which the
    /// segment count is converged.
    pub convergence: f64,
    /// The most segments per cable the convergence may reach.
    pub max_segments: usize,
    /// The relative force tolerance of the lumped model's statics.
    pub statics_tolerance: f64,
    /// Options of the quasi-static cables' solves.
    pub kinematics: KinematicsOptions,
}

impl Default for ModeOptions {
    fn default() -> Self {
        Self {
            segments: None,
            convergence: 1e-4,
            max_segments: 1024,
            statics_tolerance: 1e-10,
            kinematics: KinematicsOptions::default(),
        }
    }
}

impl ModeOptions {
    fn validate(&self) -> Result<()> {
        if let Some(n) = self.segments {
            if !(2..=100_000).contains(&n) {
                return Err(CableError::InvalidInput {
                    name: "segments",
                    value: n as f64,
                    reason: "a lumped cable has from 2 to 100000 segments",
                });
            }
        }
        if !(self.convergence > 0.0 && self.convergence < 1.0) {
            return Err(CableError::InvalidInput {
                name: "convergence",
                value: self.convergence,
                reason: "must be in (0, 1)",
            });
        }
        if !(self.statics_tolerance > 0.0 && self.statics_tolerance < 1.0) {
            return Err(CableError::InvalidInput {
                name: "statics_tolerance",
                value: self.statics_tolerance,
                reason: "must be in (0, 1)",
            });
        }
        self.kinematics.validate()
    }
}

pub(crate) const FIRST_SEGMENTS: usize = 8;

pub(crate) fn check_count(n: usize, most: usize) -> Result<()> {
    if n == 0 || n > most {
        return Err(CableError::InvalidInput {
            name: "n",
            value: n as f64,
            reason: "ask for at least one mode and no more than the model has",
        });
    }
    Ok(())
}

pub(crate) fn inertia_of(model: &Manipulator) -> Result<Matrix3<f64>> {
    model.inertia().copied().ok_or(CableError::InvalidInput {
        name: "inertia_kg_m2",
        value: f64::NAN,
        reason: "the model has no platform inertia: dynamics need it",
    })
}

/// Runs `at(segments)` for the given count, or doubling from `first` until
/// the frequencies (`frequencies(result)`) settle.
pub(crate) fn converged<T: Frequencies>(
    opts: &ModeOptions,
    first: usize,
    mut at: impl FnMut(usize) -> Result<T>,
) -> Result<T> {
    if let Some(s) = opts.segments {
        return at(s);
    }
    let mut segments = first;
    let mut last = at(segments)?;
    loop {
        segments *= 2;
        if segments > opts.max_segments {
            return Err(CableError::NotConverged {
                iterations: (segments / 2) as u32,
                residual: f64::NAN,
            });
        }
        let mut next = at(segments)?;
        let change = last
            .frequencies()
            .zip(next.frequencies())
            .map(|(a, b)| ((b - a) / b).abs())
            .fold(0.0, f64::max);
        next.set_change(change);
        if change < opts.convergence {
            return Ok(next);
        }
        last = next;
    }
}

pub(crate) trait Frequencies {
    fn frequencies(&self) -> impl Iterator<Item = f64> + '_;
    fn set_change(&mut self, change: f64);
}

pub(crate) fn hz(lambda: f64) -> f64 {
    lambda.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
}

/// The lumped model of `model`'s cables at `pose` with `lengths`, each
/// cable's nodes on its static catenary (over a pulley, its free span from
/// the static exit point).
pub(crate) fn lumped_start(
    model: &Manipulator,
    pose: &Pose,
    lengths: &[f64],
    inertia: &Matrix3<f64>,
    segments: usize,
    data: &mut Data,
    opts: &KinematicsOptions,
) -> Result<Lumped> {
    evaluate_at(model, CableModel::Catenary, lengths, pose, &[], opts, &mut data.eval)?;
    let g = model.gravity();
    let mut cables = Vec::with_capacity(model.n_cables());
    for (i, spec) in model.cables().iter().enumerate() {
        let geo = &data.eval.geometry[i];
        let forces = data.eval.cables[i].ends;
        let (free, fixed) = if spec.pulley_radius > 0.0 {
            let (free, _) = pulley::free_length(forces, lengths[i], spec.cable, spec.pulley_radius)?;
            let exit = pulley::catenary_exit(forces, free, spec.cable, spec.pulley_radius);
            (free, geo.catenary_exit_point(spec, &exit))
        } else {
            (lengths[i], spec.anchor)
        };
        let nodes = catenary_nodes(forces, free, spec.cable, segments, &geo.platform_point, &geo.direction)?;
        cables.push(LumpedCable {
            start: spec.attachment,
            fixed,
            segment: free / segments as f64,
            last: free / segments as f64,
            ea: spec.cable.ea,
            node_mass: spec.cable.w * free / (segments as f64 * g),
            damping: spec.damping,
            nodes,
        });
    }
    Ok(Lumped {
        platform: Some(Platform {
            position: position(pose),
            rotation: rotation(pose),
            mass: model.mass(),
            inertia: *inertia,
        }),
        cables,
        gravity: g,
    })
}

/// The N - 1 interior points of a catenary at equal unstrained arc length,
/// from A along horizontal `e`.
pub(crate) fn catenary_nodes(
    forces: EndForces,
    l0: f64,
    cable: Cable,
    segments: usize,
    a: &Vector3<f64>,
    e: &Vector3<f64>,
) -> Result<Vec<Vector3<f64>>> {
    let pts = catenary::profile(forces, l0, cable, segments + 1)?;
    Ok(pts[1..segments]
        .iter()
        .map(|[x, z]| a + e * *x + Vector3::z() * *z)
        .collect())
}
