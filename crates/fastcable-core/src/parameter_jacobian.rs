//! How an equilibrium pose moves with the model's parameters: the
//! derivative of FK's answer with respect to the platform's mass and each
//! cable's unstrained length, weight w, axial stiffness EA, anchor and
//! attachment point, by implicit differentiation of the force balance.
//!
//! At an equilibrium q of lengths l the net wrench `R(q, p) = sum_i W_i(q,
//! p) - W_required(p)` vanishes; for a parameter p,
//!
//! ```text
//! dq/dp = -(dR/dq)^-1 dR/dp
//! ```
//!
//! with dR/dq the pose Jacobian FK's Newton uses. dR/dp holds the geometry
//! fixed: each cable's end forces move by `d(H, V_A) = -C^-1 d(L, h)/dp`
//! (C the cable's compliance, d(L, h)/dp the end-point map's rate at fixed
//! forces); an anchor moves the chord, an attachment the chord and the
//! lever arm. The rates of Irvine's map in w and EA follow from its two
//! scalings: (L, h) is unchanged when H, V_A, w and EA scale together, and
//! scales with l0 when w scales inversely, so that
//!
//! ```text
//! w d(L, h)/dw = l0 d(L, h)/dl0 - (L, h),   EA d(L, h)/dEA = -(elastic stretch part)
//! ```
//!
//! Over a pulley the map's rates in w and EA are central differences of
//! its closed form.
//!
//! Columns of the (6, 1 + 9 m) result, row-major (pose row r, column c at
//! `r * (1 + 9 m) + c`): 0 the mass (kg); then for cable i from `1 + 9 i`:
//! its length l0 (m), w (N/m), EA (N), anchor x, y, z (m, inertial frame),
//! attachment x, y, z (m, platform frame). Rows: d[x, y, z, alpha, beta,
//! gamma] (m, rad) per unit of the column's parameter.

use nalgebra::{Vector2, Vector3, Vector6};

use crate::catenary::{Cable, EndForces, Evaluation};
use crate::data::Data;
use crate::equilibrium::{evaluate_at, wrench_jacobian};
use crate::error::{CableError, Result};
use crate::force::{catenary_map_total, CableForce, CableModel};
use crate::geometry::CableGeometry;
use crate::linalg::solve6;
use crate::model::{CableSpec, Manipulator};
use crate::options::KinematicsOptions;
use crate::pose::{rotation, Pose};
use crate::statics::wrench_of_force;
use crate::stiffness::validate_at;

/// Parameters per cable: l0, w, EA, anchor (3), attachment (3).
pub const PARAMETERS_PER_CABLE: usize = 9;

/// Columns of the parameter Jacobian of a model of `m` cables: the mass and
/// [`PARAMETERS_PER_CABLE`] per cable.
#[must_use]
pub const fn parameter_columns(m: usize) -> usize {
    1 + PARAMETERS_PER_CABLE * m
}

/// The derivative of the equilibrium pose `pose` of unstrained `lengths`
/// with respect to every parameter of `model`, into `out` (6 rows of
/// [`parameter_columns`] values, row-major; the module's layout).
///
/// `pose` should be an equilibrium of `lengths` (FK's answer); elsewhere
/// this is the rate of the pose Newton would move to, not of an answer.
///
/// # Errors
/// [`CableError::InvalidInput`] for bad input or an `out` of the wrong
/// size; the single-cable solves' errors; [`CableError::Singular`] where
/// the platform has no stiffness in some direction.
pub fn pose_parameter_jacobian(
    model: &Manipulator,
    kind: CableModel,
    pose: &Pose,
    lengths: &[f64],
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut [f64],
) -> Result<()> {
    validate_at(model, pose, lengths, data, opts)?;
    let cols = parameter_columns(model.n_cables());
    if out.len() != 6 * cols {
        return Err(CableError::InvalidInput {
            name: "out",
            value: out.len() as f64,
            reason: "need 6 rows of 1 + 9 m values",
        });
    }
    evaluate_at(model, kind, lengths, pose, &[], opts, &mut data.eval)?;
    let k = wrench_jacobian(&data.eval);
    let rot = rotation(pose);
    let mut put = |c: usize, d_wrench: &Vector6<f64>| -> Result<()> {
        let dq = solve6(&k, &(-d_wrench), "the platform's stiffness")?;
        for (r, v) in dq.iter().enumerate() {
            out[r * cols + c] = *v;
        }
        Ok(())
    };
    // The cables must supply (0, 0, m g): a heavier platform pulls down.
    put(0, &Vector6::new(0.0, 0.0, -model.gravity(), 0.0, 0.0, 0.0))?;
    for (i, ((g, cf), spec)) in data
        .eval
        .geometry
        .iter()
        .zip(&data.eval.cables)
        .zip(model.cables())
        .enumerate()
    {
        let base = 1 + PARAMETERS_PER_CABLE * i;
        let [dl0, dw, dea] = force_rates(kind, g, cf, lengths[i], spec);
        put(base, &wrench_of_force(&g.lever, &dl0))?;
        put(base + 1, &wrench_of_force(&g.lever, &dw))?;
        put(base + 2, &wrench_of_force(&g.lever, &dea))?;
        // The force depends on B - A: an anchor step moves it by +db.
        for a in 0..3 {
            put(
                base + 3 + a,
                &wrench_of_force(&g.lever, &cf.jacobian.column(a).into_owned()),
            )?;
        }
        // An attachment step da moves A and the lever by R da.
        for a in 0..3 {
            let step: Vector3<f64> = rot.column(a).into_owned();
            let df = -(cf.jacobian * step);
            let mut dr = wrench_of_force(&g.lever, &df);
            let dm = step.cross(&cf.force);
            for r in 0..3 {
                dr[3 + r] += dm[r];
            }
            put(base + 6 + a, &dr)?;
        }
    }
    Ok(())
}

/// d force / d(l0, w, EA) of one cable at fixed end points.
fn force_rates(kind: CableModel, g: &CableGeometry, cf: &CableForce, l0: f64, spec: &CableSpec) -> [Vector3<f64>; 3] {
    let cable = spec.cable;
    match kind {
        CableModel::Line => {
            if cf.tension <= 0.0 {
                return [Vector3::zeros(); 3];
            }
            // T = EA (l - l0) / l0 along u, l the chord plus the wrap.
            let u = g.chord_vector / g.chord;
            let stretched = g.chord + g.wrap_length;
            [
                u * (-cable.ea * stretched / (l0 * l0)),
                Vector3::zeros(),
                u * ((stretched - l0) / l0),
            ]
        }
        CableModel::Catenary => {
            let f = cf.ends;
            let ev = catenary_map_total(spec, f, l0);
            let dl0 = Vector2::new(ev.d_length[0], ev.d_length[1]);
            let (dw, dea) = if spec.pulley_radius > 0.0 {
                map_rates_by_differences(spec, f, l0)
            } else {
                map_rates(f, l0, cable, &ev)
            };
            // d(H, V_A) = -C^-1 d(L, h); the force is H e + V_A z.
            let to_force = |d: Vector2<f64>| {
                let dhv = -(cf.gain * d);
                g.direction * dhv[0] + Vector3::z() * dhv[1]
            };
            [to_force(dl0), to_force(dw), to_force(dea)]
        }
    }
}

/// d(L, h)/dw and d(L, h)/dEA of Irvine's map at fixed forces, from its
/// scalings (the module's note).
fn map_rates(f: EndForces, l0: f64, cable: Cable, ev: &Evaluation) -> (Vector2<f64>, Vector2<f64>) {
    let Cable { ea, w } = cable;
    let stretch = Vector2::new(f.horizontal * l0 / ea, (f.vertical_a * l0 + 0.5 * w * l0 * l0) / ea);
    let dea = -stretch / ea;
    let dw = (Vector2::new(ev.d_length[0], ev.d_length[1]) * l0 - Vector2::new(ev.span, ev.height)) / w;
    (dw, dea)
}

/// d(L, h)/dw and d(L, h)/dEA of a cable's map over its pulley at fixed
/// forces and total length, by central differences of relative step 1e-6.
fn map_rates_by_differences(spec: &CableSpec, f: EndForces, l0: f64) -> (Vector2<f64>, Vector2<f64>) {
    const STEP: f64 = 1e-6;
    let at = |cable: Cable| {
        let ev = catenary_map_total(&CableSpec { cable, ..*spec }, f, l0);
        Vector2::new(ev.span, ev.height)
    };
    let Cable { ea, w } = spec.cable;
    let dw = (at(Cable {
        w: w * (1.0 + STEP),
        ea,
    }) - at(Cable {
        w: w * (1.0 - STEP),
        ea,
    })) / (2.0 * STEP * w);
    let dea = (at(Cable {
        w,
        ea: ea * (1.0 + STEP),
    }) - at(Cable {
        w,
        ea: ea * (1.0 - STEP),
    })) / (2.0 * STEP * ea);
    (dw, dea)
}
