//! Where each cable runs at a given pose: platform points, spans, heights
//! (the cable's end geometry between its anchor and the platform).
//!
//! Two views of a cable over a pulley: [`cable_geometry_into`] runs from A
//! to the pulley's entry point P (the catenary's augmented end-point map of
//! [`crate::pulley`] closes on it), [`line_geometry_into`] from A to the
//! straight cable's tangent point on the pulley, with the wrapped arc.
//! Without a pulley both are the chord from A to the anchor.

use nalgebra::{Matrix6x2, Vector3, Vector6};

use crate::catenary::EndForces;

use crate::model::{CableSpec, Manipulator};
use crate::pose::{position, rotation, Pose};
use crate::pulley::{line_tangent, Exit};

/// The geometry of one cable at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CableGeometry {
    /// Platform anchor A in the inertial frame (m).
    pub platform_point: Vector3<f64>,
    /// Lever arm A - O' in the inertial frame (m).
    pub lever: Vector3<f64>,
    /// B - A (m).
    pub chord_vector: Vector3<f64>,
    /// Horizontal span L = |(B - A)_xy| (m).
    pub span: f64,
    /// Height h = z_B - z_A (m).
    pub height: f64,
    /// Chord |B - A| (m).
    pub chord: f64,
    /// Horizontal unit vector from A towards B (x-axis if the cable is vertical).
    pub direction: Vector3<f64>,
    /// Where the cable leaves its anchor towards A (m): the anchor, or the
    /// tangent point on the pulley in the line view.
    pub exit_point: Vector3<f64>,
    /// Wrap angle on the pulley in the line view (rad); 0 otherwise.
    pub wrap_angle: f64,
    /// Length of the cable on the pulley in the line view, r theta (m); 0 otherwise.
    pub wrap_length: f64,
}

impl CableGeometry {
    /// Geometry of a cable from platform point `anchor` (lever arm `lever`) to its frame anchor `tower`.
    #[must_use]
    pub fn new(anchor: Vector3<f64>, lever: Vector3<f64>, tower: &Vector3<f64>) -> Self {
        let d = tower - anchor;
        let span = crate::catenary::norm2(d.x, d.y);
        let direction = if span > 0.0 {
            Vector3::new(d.x / span, d.y / span, 0.0)
        } else {
            Vector3::x()
        };
        Self {
            platform_point: anchor,
            lever,
            chord_vector: d,
            span,
            height: d.z,
            chord: d.norm(),
            direction,
            exit_point: *tower,
            wrap_angle: 0.0,
            wrap_length: 0.0,
        }
    }

    /// The line view of a cable over a pulley of radius `r` whose entry
    /// point is `anchor`: the chord from A to the tangent point, and the
    /// wrapped arc. `None` where A lies inside the pulley's circle.
    #[must_use]
    pub fn over_pulley(
        platform_point: Vector3<f64>,
        lever: Vector3<f64>,
        anchor: &Vector3<f64>,
        r: f64,
    ) -> Option<Self> {
        let to_anchor = Self::new(platform_point, lever, anchor);
        let (exit, _) = line_tangent(to_anchor.span, to_anchor.height, r)?;
        // d points from the axis towards A: against A's direction towards the axis.
        let c = exit.point(anchor, &-to_anchor.direction);
        Some(Self {
            exit_point: c,
            wrap_angle: exit.wrap,
            wrap_length: r * exit.wrap,
            ..Self::new(platform_point, lever, &c)
        })
    }

    /// The exit point C of a catenary over a pulley of radius `r` leaving at `exit`.
    #[must_use]
    pub fn catenary_exit_point(&self, spec: &CableSpec, exit: &Exit) -> Vector3<f64> {
        exit.point(&spec.anchor, &-self.direction)
    }
}

/// The line view of every cable at pose `q` into `out`: over its pulley
/// where it has one (see [`CableGeometry::over_pulley`]).
///
/// # Errors
/// [`crate::CableError::InvalidInput`] where a platform point lies inside
/// a pulley's circle.
pub fn line_geometry_into(model: &Manipulator, q: &Pose, out: &mut Vec<CableGeometry>) -> crate::Result<()> {
    cable_geometry_into(model, q, out);
    for (g, spec) in out.iter_mut().zip(model.cables()) {
        if spec.pulley_radius > 0.0 {
            *g = CableGeometry::over_pulley(g.platform_point, g.lever, &spec.anchor, spec.pulley_radius).ok_or(
                crate::CableError::InvalidInput {
                    name: "poses",
                    value: g.chord,
                    reason: "a platform point lies inside its pulley's circle",
                },
            )?;
        }
    }
    Ok(())
}

/// The geometry of every cable at pose `q`, written into `out` (one entry per cable).
pub fn cable_geometry_into(model: &Manipulator, q: &Pose, out: &mut Vec<CableGeometry>) {
    let r = rotation(q);
    let p = position(q);
    out.clear();
    out.extend(model.cables().iter().map(|c| {
        let lever = r * c.attachment;
        CableGeometry::new(lever + p, lever, &c.anchor)
    }));
}

/// The geometry of every cable at pose `q`.
#[must_use]
pub fn cable_geometry(model: &Manipulator, q: &Pose) -> Vec<CableGeometry> {
    let mut out = Vec::with_capacity(model.n_cables());
    cable_geometry_into(model, q, &mut out);
    out
}

/// The end forces of straight cables of tensions `t` on `geometry`.
pub(crate) fn line_forces(geometry: &[CableGeometry], t: &[f64], out: &mut [EndForces]) {
    for ((f, g), &t) in out.iter_mut().zip(geometry).zip(t) {
        *f = EndForces {
            horizontal: t * (g.span / g.chord),
            vertical_a: t * (g.height / g.chord),
        };
    }
}

/// The 6x2 map from a cable's (H, V_A) to its wrench on the platform.
pub(crate) fn force_map(g: &CableGeometry) -> Matrix6x2<f64> {
    let e = g.direction;
    let z = Vector3::z();
    let me = g.lever.cross(&e);
    let mz = g.lever.cross(&z);
    Matrix6x2::from_columns(&[
        Vector6::new(e.x, e.y, e.z, me.x, me.y, me.z),
        Vector6::new(z.x, z.y, z.z, mz.x, mz.y, mz.z),
    ])
}
