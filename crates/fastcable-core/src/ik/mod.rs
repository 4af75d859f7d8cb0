//! Inverse kinematics: pose -> the unstrained lengths that hold the
//! platform there in static equilibrium, with the cable forces.
//!
//! * [`line`](mod@line): the straight elastic line, the tension distribution of
//!   redundant robots;
//! * [`catenary`](mod@catenary): the elastic catenary of six cables (18 equations);
//! * [`redundant`]: the elastic catenary of m > 6 cables with the distribution.

mod catenary;
mod line;
mod redundant;

pub use catenary::ik_catenary;
pub use line::ik_line;

use nalgebra::Vector3;

use crate::catenary::EndForces;
use crate::data::Data;
use crate::error::{CableError, Result};
use crate::force::CableModel;
use crate::geometry::CableGeometry;
use crate::model::Manipulator;
use crate::options::KinematicsOptions;
use crate::pose::Pose;
use crate::pulley;

/// The answer of IK at one pose; every array has one entry per cable.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct IkSolution {
    /// Unstrained lengths l0 (m).
    pub lengths: Vec<f64>,
    /// End forces at the platform (H, V_A) (N). For the line model,
    /// H = T L / l and V_A = T h / l.
    pub forces: Vec<EndForces>,
    /// Horizontal spans L (m) of the free spans (to the exit point).
    pub span: Vec<f64>,
    /// Heights h = z_B - z_A (m) of the free spans.
    pub height: Vec<f64>,
    /// Chords |B - A| (m) of the free spans.
    pub chord: Vec<f64>,
    /// Newton iterations (0 for the line model, which is direct).
    pub iterations: u32,
    /// Final scaled residual (dimensionless).
    pub residual: f64,
    /// Where each tension sits in its limits: -1 at t_min, +1 at t_max, 0 between.
    pub active: Vec<i8>,
    /// Where each cable leaves its anchor towards the platform (m): the
    /// anchor itself, or the exit point on its pulley.
    pub exit_points: Vec<Vector3<f64>>,
    /// Each cable's wrap angle on its pulley (rad); 0 without one.
    pub wrap_angles: Vec<f64>,
}

impl IkSolution {
    /// An empty solution with room for `model`'s cables.
    #[must_use]
    pub fn new(model: &Manipulator) -> Self {
        let m = model.n_cables();
        Self {
            lengths: Vec::with_capacity(m),
            forces: Vec::with_capacity(m),
            span: Vec::with_capacity(m),
            height: Vec::with_capacity(m),
            chord: Vec::with_capacity(m),
            iterations: 0,
            residual: 0.0,
            active: Vec::with_capacity(m),
            exit_points: Vec::with_capacity(m),
            wrap_angles: Vec::with_capacity(m),
        }
    }

    /// Tension magnitude at the platform end of each cable (N).
    #[must_use]
    pub fn tension(&self) -> Vec<f64> {
        self.forces.iter().map(|f| f.horizontal.hypot(f.vertical_a)).collect()
    }
}

/// Packs IK's answer: `lengths` are the total unstrained lengths from each
/// anchor; over a pulley the exit points, wrap angles and the free spans'
/// geometry follow (for the catenary from the free length they leave:
/// `free`'s first entries where the caller has them, else solved here).
#[allow(clippy::too_many_arguments)]
pub(crate) fn write_solution(
    model: &Manipulator,
    kind: CableModel,
    geometry: &[CableGeometry],
    active: &[i8],
    lengths: &[f64],
    forces: &[EndForces],
    free: Option<&[(f64, [f64; 3])]>,
    iterations: u32,
    residual: f64,
    out: &mut IkSolution,
) -> Result<()> {
    let finite = lengths.iter().all(|l| l.is_finite())
        && forces
            .iter()
            .all(|f| f.horizontal.is_finite() && f.vertical_a.is_finite());
    if !finite {
        return Err(CableError::InvalidInput {
            name: "poses",
            value: geometry[0].chord,
            reason: "the model's forces at this pose are beyond floating point range",
        });
    }
    out.lengths.clear();
    out.forces.clear();
    out.forces.extend_from_slice(forces);
    out.span.clear();
    out.height.clear();
    out.chord.clear();
    out.exit_points.clear();
    out.wrap_angles.clear();
    for (i, (g, spec)) in geometry.iter().zip(model.cables()).enumerate() {
        let r = spec.pulley_radius;
        if kind == CableModel::Catenary && r > 0.0 {
            let f = forces[i];
            let free = match free {
                Some(known) => known[i].0,
                None => pulley::free_length(f, lengths[i], spec.cable, r)?.0,
            };
            let exit = pulley::catenary_exit(f, free, spec.cable, r);
            let (span, height) = (g.span - exit.offset[0], g.height + exit.offset[1]);
            out.lengths.push(lengths[i]);
            out.span.push(span);
            out.height.push(height);
            out.chord.push(span.hypot(height));
            out.exit_points.push(g.catenary_exit_point(spec, &exit));
            out.wrap_angles.push(exit.wrap);
        } else {
            out.lengths.push(lengths[i]);
            out.span.push(g.span);
            out.height.push(g.height);
            out.chord.push(g.chord);
            out.exit_points.push(g.exit_point);
            out.wrap_angles.push(g.wrap_angle);
        }
    }
    out.active.clear();
    out.active.extend_from_slice(active);
    out.iterations = iterations;
    out.residual = residual;
    Ok(())
}

/// IK with either cable model, into `out`, with the scratch state `data`.
///
/// # Errors
/// See [`ik_line`] and [`ik_catenary`].
pub fn ik_into(
    model: &Manipulator,
    kind: CableModel,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut IkSolution,
) -> Result<()> {
    opts.validate()?;
    match kind {
        CableModel::Line => ik_line(model, q, data, opts, out),
        CableModel::Catenary => ik_catenary(model, q, data, opts, out),
    }
}

/// IK with either cable model: [`ik_into`] with fresh scratch state.
///
/// # Errors
/// See [`ik_line`] and [`ik_catenary`].
pub fn ik(model: &Manipulator, kind: CableModel, q: &Pose, opts: &KinematicsOptions) -> Result<IkSolution> {
    let mut out = IkSolution::new(model);
    ik_into(model, kind, q, &mut Data::new(model), opts, &mut out)?;
    Ok(out)
}

/// IK of a platform that carries `wrench` besides its weight (force at O',
/// N; moment about O', N m; inertial frame): the lengths whose cables hold
/// both at `q`, e.g. a feed-forward of the platform's inertia, -M a.
///
/// # Errors
/// [`CableError`] for a non-finite wrench; see [`ik_into`].
pub fn ik_loaded(
    model: &Manipulator,
    kind: CableModel,
    q: &Pose,
    wrench: &[f64; 6],
    opts: &KinematicsOptions,
) -> Result<IkSolution> {
    let loaded = model.loaded(&nalgebra::Vector6::from_column_slice(wrench))?;
    ik(&loaded, kind, q, opts)
}
