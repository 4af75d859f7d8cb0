//! The modes of one cable with both ends fixed: a lumped cable converged in
//! its segments, its in-plane and out-of-plane families apart.

use nalgebra::Vector3;

use super::eigen;
use super::lumped::{Linearised, Lumped, LumpedCable};
use super::{catenary_nodes, check_count, converged, hz, Frequencies, ModeOptions, FIRST_SEGMENTS};
use crate::catenary::{self, Cable, EndForces, SolverOptions};
use crate::error::{positive, CableError, Result};

/// The modes of one cable with both ends fixed.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct CableModes {
    /// In-plane natural frequencies (Hz), ascending.
    pub in_plane_hz: Vec<f64>,
    /// Out-of-plane natural frequencies (Hz), ascending.
    pub out_of_plane_hz: Vec<f64>,
    /// Segments of the lumped cable.
    pub segments: usize,
    /// The largest relative change of a frequency at the last doubling.
    pub change: f64,
    /// The static end forces of the continuous cable.
    pub forces: EndForces,
}

impl Frequencies for CableModes {
    fn frequencies(&self) -> impl Iterator<Item = f64> + '_ {
        self.in_plane_hz.iter().chain(&self.out_of_plane_hz).copied()
    }
    fn set_change(&mut self, change: f64) {
        self.change = change;
    }
}

/// The lowest `n` in-plane and `n` out-of-plane modes of one cable with
/// both ends fixed: span `span`, height `height` (m), unstrained length
/// `l0` (m), `cable`'s EA and weight, under gravity `gravity` (its mass per
/// metre w / g), as a lumped cable converged in its segments.
///
/// # Errors
/// Those of [`catenary::solve`]; [`CableError::InvalidInput`] for bad `n`
/// or `gravity`; [`CableError::NotConverged`] as for [`super::modes`].
pub fn cable_modes(
    span: f64,
    height: f64,
    l0: f64,
    cable: Cable,
    gravity: f64,
    n: usize,
    opts: &ModeOptions,
) -> Result<CableModes> {
    opts.validate()?;
    positive("gravity", gravity)?;
    check_count(n, 1000)?;
    let solution = catenary::solve(span, height, l0, cable, None, &SolverOptions::default())?;
    converged(opts, FIRST_SEGMENTS.max(2 * n + 2), |segments| {
        one_cable(span, height, l0, cable, gravity, n, segments, solution.forces, opts)
    })
}

#[allow(clippy::too_many_arguments)]
fn one_cable(
    span: f64,
    height: f64,
    l0: f64,
    cable: Cable,
    gravity: f64,
    n: usize,
    segments: usize,
    forces: EndForces,
    opts: &ModeOptions,
) -> Result<CableModes> {
    let (a, e) = (Vector3::zeros(), Vector3::x());
    let nodes = catenary_nodes(forces, l0, cable, segments, &a, &e)?;
    let mut system = Lumped {
        platform: None,
        cables: vec![LumpedCable {
            start: a,
            fixed: Vector3::new(span, 0.0, height),
            segment: l0 / segments as f64,
            last: l0 / segments as f64,
            ea: cable.ea,
            node_mass: cable.w * l0 / (segments as f64 * gravity),
            damping: 0.0,
            nodes,
        }],
        gravity,
    };
    let mut lin = Linearised::default();
    let tension = forces.horizontal.hypot(forces.vertical_a).max(cable.w * l0);
    system.equilibrium(opts.statics_tolerance, tension, 1.0, 200, &mut lin)?;
    let dim = lin.arrow.dim();
    let mut want = (2 * n + 2).min(dim);
    let mut scratch = eigen::Scratch::default();
    loop {
        let pairs = eigen::lowest(&lin.arrow, want, &mut scratch)?;
        let (mut inside, mut outside) = (Vec::new(), Vec::new());
        for (c, &lambda) in pairs.values.iter().enumerate() {
            let phi = pairs.vectors.column(c);
            let out_plane: f64 = (0..dim / 3).map(|k| phi[3 * k + 1].powi(2)).sum();
            let all: f64 = phi.norm_squared();
            if out_plane > 0.5 * all {
                outside.push(hz(lambda));
            } else {
                inside.push(hz(lambda));
            }
        }
        if (inside.len() >= n && outside.len() >= n) || want == dim {
            inside.truncate(n);
            outside.truncate(n);
            if inside.len() < n || outside.len() < n {
                return Err(CableError::InvalidInput {
                    name: "n",
                    value: n as f64,
                    reason: "more modes than the lumped cable has",
                });
            }
            return Ok(CableModes {
                in_plane_hz: inside,
                out_of_plane_hz: outside,
                segments,
                change: f64::NAN,
                forces,
            });
        }
        want = (2 * want).min(dim);
    }
}
