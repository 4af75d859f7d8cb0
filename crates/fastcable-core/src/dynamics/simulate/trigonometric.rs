//! The trigonometric integrator of the quasi-static models: each step
//! integrates the platform's oscillators at the stiffness of its start
//! exactly, and the rest of the motion (what the stiffness changes along
//! the step, its asymmetric part, the rotation's kinematics, the winches
//! and the wrench) as a force polynomial in time.
//!
//! A step of h from the state (x_n, R_n, v_n, omega_n) writes the platform
//! as x = x_n + dx, R = exp([theta]x) R_n and xi = (dx, theta), and its
//! equations as M xi'' = -K xi + M r, K the symmetric part of the
//! stiffness at the start, M the mass there (see [`super::super::trig`]).
//! The modal force g = Phi^-1 r is sampled at t = 0 (the start's own
//! acceleration), h / 2 and h, the last two on a flow that holds g at its
//! start value, and the quadratic through the three samples is integrated
//! exactly. The end is then evaluated with its stiffness, for the next
//! step's oscillators. So a step costs three evaluations of the cables,
//! whatever its length against the platform's periods: a linear system is
//! integrated exactly, and the step follows only how far the force departs
//! from it.
//!
//! The local error estimate is the quadratic's own part, what the chord
//! through g(0) and g(h) would miss, kept below `atol + rtol s` per
//! coordinate with s the larger of the step's displacement and its
//! velocities times h. The states between steps are the same flow at
//! their time; the static catenaries' end forces there are each end's
//! first-order expansion in the cable's span and height, blended linearly
//! across the step (exact at both ends) and taken one Newton step towards
//! the cable's ends, so that the blend's error enters them squared, and the
//! potential energy is the cables' at those forces, stationary in them.
//! Cables over pulleys and the line model are evaluated there in full.

use nalgebra::{Matrix2, Matrix3, Rotation3, Vector2, Vector3, Vector6};

use super::super::trig::{rotation_jacobian, CableEnd, Linear, Oscillators, TrigStep};
use super::{mass_solve, Body, Evaluate, Sample, Simulation, State};
use crate::catenary::{self, norm2, potential as potential_energy, Cable, EndForces};
use crate::error::{CableError, Result};
use crate::force::CableModel;
use crate::geometry::CableGeometry;
use crate::pose::euler_angles;

/// One Newton step of the catenary's end-point map from `f` towards the
/// ends (`span`, `height`): the blend's error squared. `f` itself where the
/// step would leave the map's domain (H < 0) or is not finite.
fn newton_step(f: EndForces, span: f64, height: f64, l0: f64, cable: Cable) -> EndForces {
    if f.horizontal.is_nan() || f.horizontal < 0.0 {
        return f;
    }
    let e = catenary::evaluate(f, l0, cable);
    let c = Matrix2::new(
        e.compliance[0][0],
        e.compliance[0][1],
        e.compliance[1][0],
        e.compliance[1][1],
    );
    let Some(d) = c.lu().solve(&Vector2::new(span - e.span, height - e.height)) else {
        return f;
    };
    let next = EndForces {
        horizontal: f.horizontal + d.x,
        vertical_a: f.vertical_a + d.y,
    };
    if next.horizontal >= 0.0 && next.vertical_a.is_finite() {
        next
    } else {
        f
    }
}

impl Simulation {
    /// The platform at `body` with velocity `vel` under `lengths` and
    /// `wrench`, linearised: its oscillators and expansions, and its
    /// acceleration (v', omega'). Leaves the evaluation in `self.data`.
    pub(super) fn linearise(
        &mut self,
        body: &Body,
        vel: &[f64],
        lengths: &[f64],
        wrench: &Vector6<f64>,
    ) -> Result<(Linear, Vec<f64>)> {
        let Body::QuasiStatic { position, rotation, .. } = body else {
            return Err(CableError::Singular {
                what: "the trigonometric integrator needs quasi-static cables",
            });
        };
        let (position, rotation) = (*position, *rotation);
        let mut b = body.clone();
        let mut r = Vec::with_capacity(6);
        self.residual(&mut b, lengths, wrench, &[0.0; 6], vel, true, &mut r)?;
        let mut acc: Vec<f64> = r.iter().map(|x| -x).collect();
        mass_solve(&self.lin.arrow, &mut acc)?;
        let (k, m) = self.lin.arrow.hub.ok_or(CableError::Singular { what: "no platform" })?;
        let osc = Oscillators::new(&k, &m)?;
        let ev = &self.data.eval;
        let linear = Linear {
            osc,
            position,
            rotation,
            ends: ev
                .cables
                .iter()
                .zip(&ev.geometry)
                .map(|(c, g)| CableEnd {
                    span: g.span,
                    height: g.height,
                    forces: c.ends,
                    gain: c.gain,
                })
                .collect(),
        };
        Ok((linear, acc))
    }

    /// After the command jumps with no time passing: the state's
    /// oscillators kept (a split of the force like any other, the next
    /// step's remainder carrying what the new command changes of the
    /// stiffness), the cables' forces, the energy and the acceleration
    /// those of the new command. False where there are none to keep (the
    /// caller then evaluates the state afresh).
    pub(super) fn keep_across_jump(&mut self) -> Result<bool> {
        let Some(mut lin) = self.trig.take() else {
            return Ok(false);
        };
        let Body::QuasiStatic { rotation, .. } = self.body else {
            return Ok(false);
        };
        self.refresh()?;
        let omega = Vector3::new(self.vel[3], self.vel[4], self.vel[5]);
        let (a, omega_dot) = self.platform_acceleration(&rotation, &omega, &self.wrench)?;
        self.acc = vec![a.x, a.y, a.z, omega_dot.x, omega_dot.y, omega_dot.z];
        for (end, c) in lin.ends.iter_mut().zip(&self.data.eval.cables) {
            end.forces = c.ends;
        }
        self.trig = Some(lin);
        Ok(true)
    }

    /// The acceleration xi'' in the step's coordinates at xi = (dx,
    /// theta) with rate (dx', theta') about `start`, under `lengths` and
    /// `wrench`: the cables' forces alone, no stiffness.
    fn stage(
        &mut self,
        kind: CableModel,
        start: &Linear,
        xi: &Vector6<f64>,
        rate: &Vector6<f64>,
        lengths: &[f64],
        wrench: &Vector6<f64>,
    ) -> Result<Vector6<f64>> {
        let theta = Vector3::new(xi[3], xi[4], xi[5]);
        let theta_dot = Vector3::new(rate[3], rate[4], rate[5]);
        let position = start.position + Vector3::new(xi[0], xi[1], xi[2]);
        let rotation = Rotation3::new(theta).into_inner() * start.rotation;
        self.evaluate_cables(kind, &position, &rotation, lengths, Evaluate::Forces)?;
        let (jl, djr) = rotation_jacobian(&theta, &theta_dot);
        let (a, omega_dot) = self.platform_acceleration(&rotation, &(jl * theta_dot), wrench)?;
        let theta_ddot = jl.lu().solve(&(omega_dot - djr)).ok_or(CableError::Singular {
            what: "the rotation vector's Jacobian",
        })?;
        Ok(Vector6::new(a.x, a.y, a.z, theta_ddot.x, theta_ddot.y, theta_ddot.z))
    }

    /// The platform's acceleration (v', omega') at `rotation` turning at
    /// `omega` under the cables' forces in `self.data.eval` and `wrench`.
    fn platform_acceleration(
        &self,
        rotation: &Matrix3<f64>,
        omega: &Vector3<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<(Vector3<f64>, Vector3<f64>)> {
        let w = self.data.eval.statics + wrench;
        let j = rotation * self.inertia * rotation.transpose();
        let moment = Vector3::new(w[3], w[4], w[5]) - omega.cross(&(j * omega));
        let omega_dot = j.lu().solve(&moment).ok_or(CableError::Singular {
            what: "the mass matrix",
        })?;
        Ok((Vector3::new(w[0], w[1], w[2]) / self.model.mass(), omega_dot))
    }

    /// One step of `h` from the current state (linearised in `self.trig`,
    /// made so here if it is not) under the command `at`: the step, the
    /// state at its end (evaluated and linearised only where the error is
    /// within tolerance), and the local error over its tolerance.
    pub(super) fn trig_step(
        &mut self,
        t0: f64,
        h: f64,
        at: &dyn Fn(f64) -> (Vec<f64>, Vector6<f64>),
    ) -> Result<(TrigStep, State, f64)> {
        let Body::QuasiStatic { kind, .. } = self.body else {
            return Err(CableError::Singular {
                what: "the trigonometric integrator needs quasi-static cables",
            });
        };
        // Taken: a step tried and rejected hands it back (`TrigStep::start`).
        let start = match self.trig.take() {
            Some(l) => l,
            None => {
                let (l, w) = at(t0);
                let (body, vel) = (self.body.clone(), self.vel.clone());
                let (lin, acc) = self.linearise(&body, &vel, &l, &w)?;
                self.acc = acc;
                lin
            }
        };
        let osc = &start.osc;
        let v0 = osc.to_modal * Vector6::from_column_slice(&self.vel[..6]);
        let g0 = osc.to_modal * Vector6::from_column_slice(&self.acc[..6]);
        let zero = Vector6::zeros();
        // The modal force at t from the state of the flow under `force`.
        let (at_half, at_h) = (osc.psi_at(0.5 * h), osc.psi_at(h));
        let sample = |sim: &mut Self, force: &[Vector6<f64>], t: f64, psis: &[[f64; 5]; 6]| -> Result<Vector6<f64>> {
            let (y, v) = osc.flow_with(psis, &zero, &v0, force, t);
            let (l, w) = at(t0 + t);
            let a = sim.stage(kind, &start, &(osc.from_modal * y), &(osc.from_modal * v), &l, &w)?;
            sim.iterations += 1;
            Ok(osc.to_modal * a + osc.lambda.component_mul(&y))
        };
        let held = [g0];
        // A trial state the cables cannot take (far off, where a step too
        // long has thrown it) is a step to retry shorter.
        let staged = sample(self, &held, 0.5 * h, &at_half).and_then(|a| Ok((a, sample(self, &held, h, &at_h)?)));
        let (g_half, g_one) = match staged {
            Ok(g) => g,
            Err(e) => {
                let state = State {
                    body: self.body.clone(),
                    vel: self.vel.clone(),
                    acc: self.acc.clone(),
                };
                let step = TrigStep {
                    t0,
                    h,
                    v0,
                    force: [g0, zero, zero],
                    start,
                    end: None,
                    failure: Some(e),
                };
                return Ok((step, state, f64::INFINITY));
            }
        };
        let c1 = (-3.0 * g0 + 4.0 * g_half - g_one) / h;
        let c2 = 2.0 * (g0 - 2.0 * g_half + g_one) / (h * h);
        let force = [g0, c1, c2];
        let (y, v) = osc.flow_with(&at_h, &zero, &v0, &force, h);
        let (xi, rate) = (osc.from_modal * y, osc.from_modal * v);
        // What the chord through g(0) and g(h) misses: c2 t (t - h),
        // integrated exactly.
        let mut miss = Vector6::zeros();
        for (i, p) in at_h.iter().enumerate() {
            miss[i] = c2[i] * h.powi(4) * (2.0 * p[4] - p[3]);
        }
        let miss = osc.from_modal * miss;
        let scale = self.model.platform_scale();
        let (atol, rtol) = (self.opts.atol, self.opts.rtol);
        let mut err: f64 = 0.0;
        for i in 0..6 {
            let w = if i >= 3 { scale } else { 1.0 };
            let reach = xi[i].abs().max(h * rate[i].abs()).max(h * self.vel[i].abs());
            err = err.max(miss[i].abs() * w / (atol + rtol * reach * w));
        }
        if !err.is_finite() {
            err = f64::INFINITY;
        }
        let theta = Vector3::new(xi[3], xi[4], xi[5]);
        let (jl, _) = rotation_jacobian(&theta, &Vector3::zeros());
        let omega = jl * Vector3::new(rate[3], rate[4], rate[5]);
        let body = Body::QuasiStatic {
            kind,
            position: start.position + Vector3::new(xi[0], xi[1], xi[2]),
            rotation: Rotation3::new(theta).into_inner() * start.rotation,
        };
        let vel = vec![rate[0], rate[1], rate[2], omega.x, omega.y, omega.z];
        let mut step = TrigStep {
            t0,
            h,
            v0,
            force,
            start,
            end: None,
            failure: None,
        };
        if err > 1.0 {
            return Ok((
                step,
                State {
                    body,
                    vel,
                    acc: vec![0.0; 6],
                },
                err,
            ));
        }
        let (l, w) = at(t0 + h);
        let linearised = self.linearise(&body, &vel, &l, &w);
        self.iterations += 1;
        match linearised {
            Ok((end, acc)) => {
                step.end = Some(end);
                Ok((step, State { body, vel, acc }, err))
            }
            Err(e) => {
                // As a trial state's: an end the cables cannot take.
                step.failure = Some(e);
                Ok((
                    step,
                    State {
                        body,
                        vel,
                        acc: vec![0.0; 6],
                    },
                    f64::INFINITY,
                ))
            }
        }
    }

    /// The state at `tau` inside `step`: the step's flow there, and the
    /// cables' forces and the energy from both ends' expansions.
    pub(super) fn trig_between(
        &mut self,
        step: &TrigStep,
        tau: f64,
        at: &dyn Fn(f64) -> (Vec<f64>, Vector6<f64>),
    ) -> Result<Sample> {
        let Body::QuasiStatic { kind, .. } = self.body else {
            return Err(CableError::Singular {
                what: "the trigonometric integrator needs quasi-static cables",
            });
        };
        let a = &step.start;
        let b = step.end.as_ref().unwrap_or(a);
        let t = (tau - step.t0).clamp(0.0, step.h);
        let s = t / step.h;
        let (y, v) = a.osc.flow(&Vector6::zeros(), &step.v0, &step.force, t);
        let (xi, rate) = (a.osc.from_modal * y, a.osc.from_modal * v);
        let theta = Vector3::new(xi[3], xi[4], xi[5]);
        let (jl, _) = rotation_jacobian(&theta, &Vector3::zeros());
        let omega = jl * Vector3::new(rate[3], rate[4], rate[5]);
        let position = a.position + Vector3::new(xi[0], xi[1], xi[2]);
        let rotation = Rotation3::new(theta).into_inner() * a.rotation;
        let vel = vec![rate[0], rate[1], rate[2], omega.x, omega.y, omega.z];
        let (lengths, wrench) = at(tau);
        let body = Body::QuasiStatic {
            kind,
            position,
            rotation,
        };
        let vv = Vector3::new(vel[0], vel[1], vel[2]);
        let j = rotation * self.inertia * rotation.transpose();
        let kinetic = 0.5 * (self.model.mass() * vv.norm_squared() + omega.dot(&(j * omega)));
        if kind != CableModel::Catenary || self.model.has_pulleys() {
            // Evaluated in full; the end's evaluation (and its mass) kept
            // for the state after the step.
            let (eval, lin) = (self.data.eval.clone(), self.lin.clone());
            let mut body = body;
            self.forces_at(&mut body, &lengths, &wrench, &vel)?;
            let sample = self.sample_of(tau, &body, &vel, &lengths, kinetic + self.data.eval.energy);
            (self.data.eval, self.lin) = (eval, lin);
            return Ok(sample);
        }
        let m = self.model.n_cables();
        let (mut tp, mut ta) = (vec![0.0; m], vec![0.0; m]);
        // The potential at the blended forces: the cable's energy is
        // stationary in its end forces at fixed ends, so their error enters
        // it only squared.
        let mut potential = self.model.weight() * position.z;
        for (i, spec) in self.model.cables().iter().enumerate() {
            let lever = rotation * spec.attachment;
            let g = CableGeometry::new(lever + position, lever, &spec.anchor);
            let f = (1.0 - s) * a.ends[i].forces_at(g.span, g.height) + s * b.ends[i].forces_at(g.span, g.height);
            let forces = newton_step(
                EndForces {
                    horizontal: f.x,
                    vertical_a: f.y,
                },
                g.span,
                g.height,
                lengths[i],
                spec.cable,
            );
            let vb = forces.vertical_a + spec.cable.w * lengths[i];
            tp[i] = norm2(forces.horizontal, forces.vertical_a);
            ta[i] = norm2(forces.horizontal, vb);
            potential += potential_energy(forces, lengths[i], g.span, g.height, spec.cable);
        }
        let angles = euler_angles(&rotation);
        Ok(Sample {
            t: tau,
            pose: [position.x, position.y, position.z, angles[0], angles[1], angles[2]],
            velocity: std::array::from_fn(|i| vel[i]),
            tension_platform: tp,
            tension_anchor: ta,
            energy: kinetic + potential,
        })
    }
}
