//! The robot in time: the platform's rigid-body motion on lumped or
//! quasi-static cables, with winches paying out and an external wrench.
//!
//! The integrator is implicit and fourth order: each step of h is
//! Suzuki's symmetric composition of five steps of the trapezoidal rule
//! (Newmark's average acceleration), of g h, g h, (1 - 4 g) h, g h, g h
//! with g = 1 / (4 - 4^(1/3)). Each substep solves the equations of motion
//! at its end by a simplified Newton's method on a tangent K + (4 / h^2) M
//! (the arrowhead the modes factor, in O(m N); one factor for each of the
//! two substep sizes), taken at a step's start and kept while the steps
//! keep their size and Newton converges fast. The trapezoidal rule is
//! unconditionally stable and conserves the energy of a linear undamped
//! system, and so does a composition of it; being symmetric, the
//! composition keeps the energy of a nonlinear one bounded, without drift.
//! So the cables' stiff axial waves bound neither the step nor the energy.
//!
//! The step follows the error of the motion: the local error's leading term
//! C h^5 x^(5) (C = |sum g_k^5| / 80, from the trapezoidal rule's flow
//! exp(z + z^3 / 12 + z^5 / 80 + ...)), with x^(5) from the quintic through
//! both ends' positions, velocities and accelerations, kept below
//! `atol + rtol |dx|` on the platform's coordinates and on each node's
//! motion across its cable (its motion along it, the axial waves, carried
//! stably but not resolved, is left out). Rotations advance on the group,
//! R_{n+1} = exp([dtheta]x) R_n. The steps stop only where the command
//! bends or jumps (after a jump the next step starts from the acceleration
//! under the new command); the states between come from the same quintic
//! (for the trigonometric integrator below, from its own flow).
//!
//! For the quasi-static models, [`Integrator::Trigonometric`] instead
//! integrates the platform's oscillators at each step's stiffness exactly
//! and the rest of the force as a quadratic in time (the submodule
//! `trigonometric`): explicit, three evaluations of the cables a step, not
//! symmetric (its energy drifts with the tolerance), and several times
//! faster at the accuracy of a ring-down's comparison.
//!
//! Winches: a cable's unstrained free length follows its commanded length
//! (linear over each interval), shared equally by its segments, so a smooth
//! pay-out gives a smooth tension (no end segment grows alone); the nodes'
//! masses follow, their rate's momentum neglected. Over a pulley the free
//! span keeps the exit point and the wrapped length of the static solution
//! at the start.

use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};

use super::arrow::{Arrow, Factor};
use super::lumped::{Linearised, Lumped};
use super::{inertia_of, lumped_start, ModeModel};
use crate::data::Data;
use crate::equilibrium::{evaluate_at, forces_at, validate_lengths, wrench_twist_jacobian};
use crate::error::{CableError, Result};
use crate::force::CableModel;
use crate::model::Manipulator;
use crate::options::KinematicsOptions;
use crate::pose::validate_pose;
use crate::pose::{euler_angles, position, rotation, rotation_vector, Pose};
use crate::pulley;

mod controlled;
mod trigonometric;

/// Options of [`Simulation`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// Relative tolerance of each step's local error, per coordinate, on
    /// the step's displacement.
    pub rtol: f64,
    /// Absolute tolerance of each step's local error (m; rotations times
    /// the platform's scale).
    pub atol: f64,
    /// The longest step (s).
    pub max_step: f64,
    /// Steps allowed per [`Simulation::advance`].
    pub max_steps: u64,
    /// How the winches' pay-out reaches a lumped cable's segments.
    pub payout: Payout,
    /// Options of the quasi-static cables' solves.
    pub kinematics: KinematicsOptions,
    /// How the steps are taken.
    pub integrator: Integrator,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-4,
            atol: 1e-7,
            max_step: 0.05,
            max_steps: 10_000_000,
            payout: Payout::Uniform,
            kinematics: KinematicsOptions::default(),
            integrator: Integrator::Implicit,
        }
    }
}

/// The integrator of [`Simulation`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Integrator {
    /// Suzuki's fourth-order composition of the trapezoidal rule (the
    /// default): implicit, for every model; its energy stays bounded
    /// without drift.
    #[default]
    Implicit,
    /// The platform's oscillators at each step's start integrated exactly
    /// and the rest as a quadratic force in time (see the module
    /// `trigonometric`): explicit, for the quasi-static models only; its
    /// steps follow how far the force departs from linear, not the
    /// platform's periods; its energy drifts with the tolerance.
    Trigonometric,
}

/// How a winch's pay-out reaches a lumped cable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Payout {
    /// Every segment takes an equal share of the change (the default): a
    /// smooth pay-out gives a smooth tension, at any length.
    #[default]
    Uniform,
    /// The segment at the fixed end takes all of it, the nodes' masses
    /// stay: how explicit lumped-mass codes pay out, kept for comparison.
    EndSegment,
}

/// The state at one time.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// The platform's pose.
    pub pose: Pose,
    /// Its velocity (v, omega), inertial frame (m/s, rad/s).
    pub velocity: [f64; 6],
    /// Each cable's tension at the platform (N).
    pub tension_platform: Vec<f64>,
    /// Each cable's tension at its fixed end (N).
    pub tension_anchor: Vec<f64>,
    /// The total energy, kinetic and potential (J).
    pub energy: f64,
}

/// The mechanical system being integrated.
#[derive(Debug, Clone)]
enum Body {
    Lumped(Lumped),
    /// The platform alone, the cables in their static shape.
    QuasiStatic {
        kind: CableModel,
        position: Vector3<f64>,
        rotation: Matrix3<f64>,
    },
}

/// A running simulation: its state, and [`Simulation::advance`] to move it on.
#[derive(Debug, Clone)]
pub struct Simulation {
    model: Manipulator,
    inertia: Matrix3<f64>,
    body: Body,
    opts: SimOptions,
    t: f64,
    vel: Vec<f64>,
    acc: Vec<f64>,
    /// The commanded lengths at `t`, the wrench at `t`.
    lengths: Vec<f64>,
    wrench: Vector6<f64>,
    /// Over a pulley, the unstrained length on it (fixed at the start).
    wrapped: Vec<f64>,
    weights: Vec<f64>,
    h: f64,
    steps: u64,
    rejected: u64,
    violation: Option<(f64, usize, f64)>,
    data: Data,
    lin: Linearised,
    /// The step size the tangent's factors are for.
    factored: Option<f64>,
    /// Newton iterations so far.
    iterations: u64,
    /// The last substep's rate of change of the acceleration.
    jerk: Vec<f64>,
    /// The factors of the two substep sizes' tangents.
    factors: [Factor; 2],
    energy: f64,
    /// The size of the last step taken and its substeps' displacements: a
    /// step of the same size starts each substep's Newton iteration there,
    /// as successive steps' substeps move alike.
    taken_stages: Option<(f64, Vec<Vec<f64>>)>,
    /// The substeps' displacements of the step being tried.
    stages: Vec<Vec<f64>>,
    /// The size and the error estimate of the last step taken.
    last_error: Option<(f64, f64)>,
    /// Newton's contraction at the last substep, as eta = rate / (1 - rate).
    contraction: f64,
    /// The trigonometric integrator's linearisation at the current state.
    trig: Option<super::trig::Linear>,
}

impl Simulation {
    /// A simulation of `model` starting at `pose` with velocity
    /// `velocity` and commanded `lengths`: the lumped cables (with
    /// `segments` each) at rest on their static catenaries between their
    /// ends there, as for [`super::modes`], even off the equilibrium; with
    /// `settle`, the platform and the lumped cables at rest in the lumped
    /// model's own equilibrium for `lengths` (found from there).
    ///
    /// # Errors
    /// Input validation, [`CableError::InvalidInput`] naming
    /// `inertia_kg_m2` for a model without inertia, and the static solves'.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: &Manipulator,
        which: ModeModel,
        pose: &Pose,
        velocity: &[f64; 6],
        lengths: &[f64],
        segments: usize,
        settle: bool,
        opts: &SimOptions,
    ) -> Result<Self> {
        let inertia = inertia_of(model)?;
        validate_pose(pose, "initial")?;
        validate_lengths(model, lengths)?;
        for &v in velocity {
            crate::error::finite("initial", v)?;
        }
        validate_options(opts)?;
        if opts.integrator == Integrator::Trigonometric && which == ModeModel::Lumped {
            return Err(CableError::InvalidInput {
                name: "integrator",
                value: f64::NAN,
                reason: "the trigonometric integrator is for the quasi-static cables",
            });
        }
        let mut data = Data::new(model);
        let m = model.n_cables();
        let mut wrapped = vec![0.0; m];
        let body = match which {
            ModeModel::Lumped => {
                if !(2..=100_000).contains(&segments) {
                    return Err(CableError::InvalidInput {
                        name: "segments",
                        value: segments as f64,
                        reason: "a lumped cable has from 2 to 100000 segments",
                    });
                }
                let mut system = lumped_start(model, pose, lengths, &inertia, segments, &mut data, &opts.kinematics)?;
                if settle {
                    let mut lin = Linearised::default();
                    system.equilibrium(1e-10, model.weight(), model.platform_scale(), 60, &mut lin)?;
                }
                for (i, c) in system.cables.iter().enumerate() {
                    wrapped[i] = lengths[i] - c.segment * segments as f64;
                }
                Body::Lumped(system)
            }
            ModeModel::QuasiStatic(kind) => Body::QuasiStatic {
                kind,
                position: position(pose),
                rotation: rotation(pose),
            },
        };
        let dim = match &body {
            Body::Lumped(s) => 6 + s.cables.iter().map(|c| 3 * c.nodes.len()).sum::<usize>(),
            Body::QuasiStatic { .. } => 6,
        };
        let mut vel = vec![0.0; dim];
        vel[..6].copy_from_slice(velocity);
        let mut sim = Self {
            model: model.clone(),
            inertia,
            body,
            opts: *opts,
            t: 0.0,
            acc: vec![0.0; dim],
            vel,
            lengths: lengths.to_vec(),
            wrench: Vector6::zeros(),
            wrapped,
            weights: model.cables().iter().map(|c| c.cable.w).collect(),
            h: 1e-3,
            steps: 0,
            rejected: 0,
            violation: None,
            data,
            lin: Linearised::default(),
            factors: [Factor::default(), Factor::default()],
            jerk: Vec::new(),
            factored: None,
            iterations: 0,
            energy: 0.0,
            taken_stages: None,
            stages: Vec::new(),
            last_error: None,
            contraction: 1.0,
            trig: None,
        };
        sim.accelerate()?;
        sim.energy = sim.total_energy(&sim.body, &sim.vel);
        sim.check_limits();
        Ok(sim)
    }

    /// The time (s).
    #[must_use]
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The same simulation with its clock starting at `t0` (s) instead of 0.
    ///
    /// # Errors
    /// [`CableError::InvalidInput`] naming `t` for a non-finite time.
    pub fn starting_at(mut self, t0: f64) -> Result<Self> {
        self.t = crate::error::finite("t", t0)?;
        Ok(self)
    }

    /// Steps taken and steps rejected so far.
    #[must_use]
    pub fn steps(&self) -> (u64, u64) {
        (self.steps, self.rejected)
    }

    /// Newton iterations so far, over every substep of every step.
    #[must_use]
    pub fn iterations(&self) -> u64 {
        self.iterations
    }

    /// The first tension outside its cable's limits: (time, cable, tension).
    #[must_use]
    pub fn violation(&self) -> Option<(f64, usize, f64)> {
        self.violation
    }

    /// Moves the state to time `t1`, the commanded lengths going linearly
    /// from the current ones to `lengths` and the external wrench (force
    /// at O', N; moment about it, N m; inertial frame) from the current one
    /// to `wrench`.
    ///
    /// # Errors
    /// Input validation; [`CableError::NotConverged`] where a step cannot
    /// be made to converge or `max_steps` is reached.
    pub fn advance(&mut self, t1: f64, lengths: &[f64], wrench: &[f64; 6]) -> Result<()> {
        self.run(&[t1], lengths, &[*wrench], |_| {})
    }

    /// Moves the state through `times`, the commanded lengths reaching row
    /// i of `lengths` (flat, m per row) and the wrench row i of `wrench`
    /// at `times[i]`, linear in between, and hands `record` the state at
    /// each time.
    ///
    /// The steps stop only where the command bends (its rate changes) or
    /// jumps (two rows at one time); the states at the other times are,
    /// for the implicit integrator, the quintic through the x, v and a at
    /// both ends of their step, which agrees with the steps' own
    /// fourth-order accuracy, and for the trigonometric one its step's own
    /// flow there.
    ///
    /// # Errors
    /// Input validation; [`CableError::NotConverged`] where a step cannot
    /// be made to converge or `max_steps` is reached.
    pub fn run(
        &mut self,
        times: &[f64],
        lengths: &[f64],
        wrench: &[[f64; 6]],
        mut record: impl FnMut(Sample),
    ) -> Result<()> {
        let m = self.model.n_cables();
        if lengths.len() != times.len() * m || wrench.len() != times.len() {
            return Err(CableError::InvalidInput {
                name: "lengths",
                value: lengths.len() as f64,
                reason: "need one row of lengths and one wrench per time",
            });
        }
        let mut prev = self.t;
        for (i, &t) in times.iter().enumerate() {
            validate_lengths(&self.model, &lengths[i * m..(i + 1) * m])?;
            for &v in &wrench[i] {
                crate::error::finite("wrench", v)?;
            }
            if !(t.is_finite() && t >= prev) {
                return Err(CableError::InvalidInput {
                    name: "t",
                    value: t,
                    reason: "times must be finite and non-decreasing",
                });
            }
            prev = t;
        }
        let mut k = 0;
        while k < times.len() {
            // The knots of one straight stretch of the command: now, then
            // rows k..=j.
            let mut knots = Command {
                t: vec![self.t],
                lengths: self.lengths.clone(),
                wrench: vec![self.wrench],
                m,
            };
            let mut j = k;
            knots.push(times[k], &lengths[k * m..(k + 1) * m], &wrench[k]);
            while j + 1 < times.len()
                && knots.straight_to(times[j + 1], &lengths[(j + 1) * m..(j + 2) * m], &wrench[j + 1])
            {
                j += 1;
                knots.push(times[j], &lengths[j * m..(j + 1) * m], &wrench[j]);
            }
            self.stretch(&knots, &times[k..=j], &mut record)?;
            k = j + 1;
        }
        Ok(())
    }

    /// Integrates along one straight stretch of the command to its last
    /// knot, recording the state at each of `times`.
    fn stretch(&mut self, command: &Command, times: &[f64], record: &mut impl FnMut(Sample)) -> Result<()> {
        let t1 = *command.t.last().unwrap_or(&self.t);
        let at = |t: f64| command.at(t);
        let mut next = 0;
        let mut taken = 0;
        while self.t < t1 {
            if taken >= self.opts.max_steps {
                return Err(CableError::NotConverged {
                    iterations: u32::try_from(taken).unwrap_or(u32::MAX),
                    residual: f64::NAN,
                });
            }
            let h = self.h.min(self.opts.max_step).min(t1 - self.t);
            let last = h >= t1 - self.t;
            let t_next = if last { t1 } else { self.t + h };
            let trig = self.opts.integrator == Integrator::Trigonometric;
            let tried = if trig {
                self.trig_step(self.t, h, &at)
                    .map(|(step, state, err)| (Tried::Trig(Box::new(step)), state, err))
            } else {
                self.composite(self.t, h, &at)
                    .map(|(start, state, moved, err)| (Tried::Composite(Box::new(start), moved), state, err))
            };
            match tried {
                Ok((tried, state, err)) if err <= 1.0 => {
                    while next < times.len() && times[next] < t_next {
                        let s = match &tried {
                            Tried::Composite(start, moved) => {
                                self.between(self.t, h, start, &state, moved, times[next], &at)?
                            }
                            Tried::Trig(step) => self.trig_between(step, times[next], &at)?,
                        };
                        record(s);
                        next += 1;
                    }
                    (self.body, self.vel, self.acc) = (state.body, state.vel, state.acc);
                    self.t = t_next;
                    (self.lengths, self.wrench) = at(t_next);
                    self.steps += 1;
                    taken += 1;
                    // The next step grows only as far as both this step's
                    // error and the last one's, scaled to this size, allow:
                    // an oscillation's error estimate passes near zero, and
                    // a step grown on that alone is rejected.
                    let judged = match self.last_error {
                        Some((h0, e0)) => err.max(e0 * (h / h0).powi(5)),
                        None => err,
                    };
                    self.last_error = Some((h, err));
                    // Both integrators' estimates taken to grow as h^5:
                    // the composition's by its order; the trigonometric
                    // one's (O(h^4) as h -> 0) so measured on FAST's
                    // ring-downs, where fewer of its steps are rejected so.
                    let grow = if judged > 0.0 { 0.9 * judged.powf(-0.2) } else { 2.0 };
                    if let Tried::Trig(step) = tried {
                        // The end was evaluated and linearised at this
                        // command: its energy is the state's.
                        self.trig = step.end;
                        self.energy = self.total_energy(&self.body, &self.vel);
                        self.h = h * grow.clamp(0.2, 2.0);
                    } else {
                        self.taken_stages = Some((h, std::mem::take(&mut self.stages)));
                        // A step that would grow by less than a fifth keeps
                        // its size, and its factors.
                        self.h = if (1.0..1.2).contains(&grow) && self.factored == Some(h) {
                            h
                        } else {
                            h * grow.clamp(0.2, 2.0)
                        };
                        self.refresh()?;
                    }
                    self.check_limits();
                }
                Ok((tried, _, err)) => {
                    self.rejected += 1;
                    let mut failure = None;
                    if let Tried::Trig(step) = tried {
                        self.trig = Some(step.start);
                        failure = step.failure;
                    }
                    self.h = h * (0.9 * err.powf(-0.2)).clamp(0.1, 0.5);
                    if self.h < 1e-12 {
                        // A state the cables could not take, however short
                        // the step: its own error, else the step's.
                        return Err(failure.unwrap_or(CableError::NotConverged {
                            iterations: u32::try_from(taken).unwrap_or(u32::MAX),
                            residual: err,
                        }));
                    }
                }
                Err(CableError::NotConverged { .. } | CableError::Singular { .. }) => {
                    self.rejected += 1;
                    self.h = h * 0.3;
                    if self.h < 1e-12 {
                        return Err(CableError::NotConverged {
                            iterations: u32::try_from(taken).unwrap_or(u32::MAX),
                            residual: f64::NAN,
                        });
                    }
                }
                Err(e) => return Err(e),
            }
        }
        // The command at the stretch's end holds now (it jumps there when
        // no time passes, and so does the acceleration the next step
        // starts from).
        let (lengths, wrench) = at(t1);
        let jumped = lengths != self.lengths || wrench != self.wrench;
        (self.lengths, self.wrench) = (lengths, wrench);
        if jumped {
            // The trigonometric integrator keeps its oscillators; the
            // implicit one starts from the new command's acceleration.
            if !self.keep_across_jump()? {
                self.refresh()?;
                self.accelerate()?;
            }
        } else if taken == 0 || self.opts.integrator != Integrator::Trigonometric {
            // (The last trigonometric step of this stretch evaluated its
            // end in full at this command, its energy with it.)
            self.refresh()?;
        }
        for _ in next..times.len() {
            record(self.sample());
        }
        Ok(())
    }

    /// Sets the acceleration to the current state's under the current
    /// command: a = M^-1 (f - g - gyro - damping), the residual with no
    /// acceleration.
    fn accelerate(&mut self) -> Result<()> {
        let (lengths, wrench) = (self.lengths.clone(), self.wrench);
        let mut body = self.body.clone();
        let vel = self.vel.clone();
        let mut residual = Vec::with_capacity(vel.len());
        self.residual(
            &mut body,
            &lengths,
            &wrench,
            &vec![0.0; vel.len()],
            &vel,
            false,
            &mut residual,
        )?;
        let mut a: Vec<f64> = residual.iter().map(|r| -r).collect();
        mass_solve(&self.lin.arrow, &mut a)?;
        self.acc = a;
        Ok(())
    }

    /// Brings the energy, and the static cables' forces, of the current
    /// state up to date with the current command (a lumped state's step
    /// left its segments at that command).
    fn refresh(&mut self) -> Result<()> {
        let mut body = self.body.clone();
        let (lengths, wrench, vel) = (self.lengths.clone(), self.wrench, self.vel.clone());
        self.forces_at(&mut body, &lengths, &wrench, &vel)?;
        self.energy = self.total_energy(&body, &vel);
        self.body = body;
        Ok(())
    }

    /// Sets `body`'s cables to the commanded `lengths`; the static cables'
    /// forces evaluated there.
    fn forces_at(&mut self, body: &mut Body, lengths: &[f64], wrench: &Vector6<f64>, vel: &[f64]) -> Result<()> {
        match body {
            Body::Lumped(system) => system.set_lengths(&self.free_lengths(lengths)?, &self.weights, self.end_only()),
            Body::QuasiStatic {
                kind: CableModel::Catenary,
                position,
                rotation,
            } => {
                // A state recorded needs the cables' forces and energy, not
                // their stiffness.
                let (position, rotation) = (*position, *rotation);
                self.evaluate_cables(CableModel::Catenary, &position, &rotation, lengths, Evaluate::Energy)
            }
            Body::QuasiStatic { .. } => self
                .residual(
                    body,
                    lengths,
                    wrench,
                    &vec![0.0; vel.len()],
                    vel,
                    false,
                    &mut Vec::new(),
                )
                .map(|_| ()),
        }
    }

    /// The state at `tau` inside the step of `h` from `t0` that went from
    /// `start` to `end`, moving the coordinates by `moved`: the quintic
    /// Hermite interpolant of each coordinate.
    #[allow(clippy::too_many_arguments)]
    fn between(
        &mut self,
        t0: f64,
        h: f64,
        start: &State,
        end: &State,
        moved: &[f64],
        tau: f64,
        at: &dyn Fn(f64) -> (Vec<f64>, Vector6<f64>),
    ) -> Result<Sample> {
        let s = ((tau - t0) / h).clamp(0.0, 1.0);
        let (s2, s3) = (s * s, s * s * s);
        let (s4, s5) = (s3 * s, s3 * s2);
        let p = [
            s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5,
            0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5,
            0.5 * s3 - s4 + 0.5 * s5,
            -4.0 * s3 + 7.0 * s4 - 3.0 * s5,
            10.0 * s3 - 15.0 * s4 + 6.0 * s5,
        ];
        let d = [
            1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4,
            s - 4.5 * s2 + 6.0 * s3 - 2.5 * s4,
            1.5 * s2 - 4.0 * s3 + 2.5 * s4,
            -12.0 * s2 + 28.0 * s3 - 15.0 * s4,
            30.0 * s2 - 60.0 * s3 + 30.0 * s4,
        ];
        let dim = moved.len();
        let mut x = vec![0.0; dim];
        let mut v = vec![0.0; dim];
        for i in 0..dim {
            let (v0, v1, a0, a1) = (start.vel[i], end.vel[i], start.acc[i], end.acc[i]);
            let q = [h * v0, h * h * a0, h * h * a1, h * v1, moved[i]];
            x[i] = (0..5).map(|k| p[k] * q[k]).sum();
            v[i] = (0..5).map(|k| d[k] * q[k]).sum::<f64>() / h;
        }
        let mut body = start.body.clone();
        place(&mut body, &start.body, &x, &x);
        let (lengths, wrench) = at(tau);
        self.forces_at(&mut body, &lengths, &wrench, &v)?;
        let energy = self.total_energy(&body, &v);
        Ok(self.sample_of(tau, &body, &v, &lengths, energy))
    }

    /// One step of `h` from `t0`, from the current state: Suzuki's five
    /// trapezoidal steps, with the commanded lengths and wrench of `at` at
    /// the end of each. The new state, and the local error over its
    /// tolerance.
    fn composite(
        &mut self,
        t0: f64,
        h: f64,
        at: &dyn Fn(f64) -> (Vec<f64>, Vector6<f64>),
    ) -> Result<(State, State, Vec<f64>, f64)> {
        let start = State {
            body: self.body.clone(),
            vel: self.vel.clone(),
            acc: self.acc.clone(),
        };
        let dim = start.vel.len();
        if matches!(start.body, Body::Lumped(_)) && self.factored != Some(h) {
            // Simplified Newton: every substep iterates on one tangent,
            // factored once for each of the two substep sizes, and kept
            // while the step keeps its size and Newton converges fast.
            let (l, w) = at(t0);
            let mut body = start.body.clone();
            self.residual(&mut body, &l, &w, &start.acc, &start.vel, true, &mut Vec::new())?;
            self.factored = None;
            for (f, g) in self.factors.iter_mut().zip([SUZUKI[0], SUZUKI[2]]) {
                self.lin.arrow.factor_only(-4.0 / (g * h * g * h), f)?;
            }
            self.factored = Some(h);
        }
        let mut moved = vec![0.0; dim];
        let mut state: Option<State> = None;
        let mut tau = 0.0;
        // The last step's substeps, where it had this size: each substep's
        // start.
        let taken = self.taken_stages.take();
        let guesses = taken.as_ref().filter(|(last, _)| *last == h).map(|(_, stages)| stages);
        self.stages.clear();
        for (k, &g) in SUZUKI.iter().enumerate() {
            tau += g;
            let (l, w) = if k + 1 == SUZUKI.len() {
                at(t0 + h)
            } else {
                at(t0 + tau * h)
            };
            let from = state.as_ref().unwrap_or(&start);
            let guess = guesses.and_then(|stages| stages.get(k)).map(Vec::as_slice);
            let (next, delta) = self.trapezoid(from, g * h, usize::from(g < 0.0), &l, &w, guess)?;
            for (m, d) in moved.iter_mut().zip(&delta) {
                *m += d;
            }
            self.stages.push(delta);
            state = Some(next);
        }
        self.taken_stages = taken;
        let state = state.unwrap_or_else(|| start.clone());
        // The platform's turn over the whole step, exactly.
        if let (Some(r0), Some(r1)) = (start.body.rotation(), state.body.rotation()) {
            let turn = rotation_vector(&(r1 * r0.transpose()));
            moved[3..6].copy_from_slice(turn.as_slice());
        }
        let err = self.local_error(&start, &state, &moved, h);
        Ok((start, state, moved, err))
    }

    /// The local error of a step of `h` from `start` to `end` (which moved
    /// the coordinates by `moved`) over its tolerance, the largest over the
    /// platform's coordinates and the nodes' motion across their cable.
    ///
    /// The error's leading term is C h^5 x^(5), with h^5 x^(5) = 120 c5 of
    /// the quintic through both ends' x, v and a. A node's motion along its
    /// cable (the axial waves, which the implicit rule carries stably
    /// without resolving them) is left out of the measure.
    fn local_error(&self, start: &State, end: &State, moved: &[f64], h: f64) -> f64 {
        let scale = self.model.platform_scale();
        let (atol, rtol) = (self.opts.atol, self.opts.rtol);
        let c5 = |i: usize| {
            6.0 * moved[i] - 3.0 * h * (start.vel[i] + end.vel[i]) + 0.5 * h * h * (end.acc[i] - start.acc[i])
        };
        let k = error_constant() * 120.0;
        let mut worst: f64 = 0.0;
        for i in 0..6 {
            let w = if i >= 3 { scale } else { 1.0 };
            worst = worst.max(k * c5(i).abs() * w / (atol + rtol * moved[i].abs() * w));
        }
        if let Body::Lumped(system) = &end.body {
            let mut at = 6;
            for (i, c) in system.cables.iter().enumerate() {
                let (a, _) = system.end(i);
                let axis = (c.fixed - a).normalize();
                for _ in &c.nodes {
                    let e = Vector3::new(c5(at), c5(at + 1), c5(at + 2));
                    let d = Vector3::new(moved[at], moved[at + 1], moved[at + 2]);
                    let across = |v: Vector3<f64>| (v - axis * axis.dot(&v)).norm();
                    worst = worst.max(k * across(e) / (atol + rtol * across(d)));
                    at += 3;
                }
            }
        }
        if worst.is_finite() {
            worst
        } else {
            f64::INFINITY
        }
    }

    /// One trapezoidal (Newmark average-acceleration) step of `h` (of
    /// either sign) from `from` to the lengths and wrench at its end: the
    /// new state and its displacement in the modal coordinates.
    fn trapezoid(
        &mut self,
        from: &State,
        h: f64,
        which: usize,
        lengths: &[f64],
        wrench: &Vector6<f64>,
        guess: Option<&[f64]>,
    ) -> Result<(State, Vec<f64>)> {
        let dim = from.vel.len();
        let scale = self.model.platform_scale();
        let (v0, a0) = (&from.vel, &from.acc);
        // Predictor: this substep's displacement in the last step of the
        // same size; else the acceleration changing at the last substep's
        // rate.
        let jerk = if self.jerk.len() == dim {
            &self.jerk[..]
        } else {
            &[][..]
        };
        let mut delta: Vec<f64> = match guess {
            Some(g) if g.len() == dim => g.to_vec(),
            _ => (0..dim)
                .map(|i| h * v0[i] + 0.5 * h * h * a0[i] + 0.25 * h * h * h * jerk.get(i).copied().unwrap_or(0.0))
                .collect(),
        };
        let mut a1 = Vec::with_capacity(dim);
        let mut v1 = Vec::with_capacity(dim);
        let mut d = Vec::with_capacity(dim);
        let c = 4.0 / (h * h);
        let mut body = from.body.clone();
        place(&mut body, &from.body, &delta, &delta);
        let mut last = f64::INFINITY;
        for iteration in 0..12 {
            self.iterations += 1;
            if iteration == 3 {
                // Slow: the next step takes a fresh tangent.
                self.factored = None;
            }
            rates(&mut a1, &mut v1, &delta, v0, a0, h);
            // d = -(tangent)^-1 r: r solved for in place, then negated.
            self.residual(&mut body, lengths, wrench, &a1, &v1, false, &mut d)?;
            if let Body::QuasiStatic { .. } = body {
                // The platform alone: Newton's own tangent, every iteration.
                self.lin.arrow.solve_hub(-c, &mut d)?;
            } else {
                self.lin.arrow.solve(&self.factors[which], &mut d);
            }
            for (x, dx) in delta.iter_mut().zip(d.iter_mut()) {
                *dx = -*dx;
                *x += *dx;
            }
            let worst = correction_size(&d, &delta, self.opts.atol, self.opts.rtol, scale);
            place(&mut body, &from.body, &delta, &d);
            // Converged when what is left, estimated from the contraction
            // of the corrections, is a small part of the tolerance.
            let rate = worst / last;
            last = worst;
            // What is left after this correction: eta |d| with eta =
            // rate / (1 - rate) from this substep's contraction, or at the
            // first iteration from the last substep's (Hairer and Wanner,
            // Solving ODEs II, IV.8), which its power 0.8 lets grow, so that
            // a substep that stops at once is followed by one that measures.
            let eta = if iteration == 0 {
                self.contraction.max(f64::EPSILON).powf(0.8)
            } else if rate < 1.0 {
                rate / (1.0 - rate)
            } else {
                f64::INFINITY
            };
            if worst <= NEWTON || eta * worst <= NEWTON {
                self.contraction = eta;
                rates(&mut a1, &mut v1, &delta, v0, a0, h);
                if let Body::Lumped(system) = &mut body {
                    system.set_lengths(&self.free_lengths(lengths)?, &self.weights, self.end_only())?;
                }
                self.jerk.clear();
                self.jerk.extend(a1.iter().zip(a0).map(|(x, y)| (x - y) / h));
                let state = State { body, vel: v1, acc: a1 };
                return Ok((state, delta));
            }
        }
        Err(CableError::NotConverged {
            iterations: 12,
            residual: f64::NAN,
        })
    }

    /// The equations of motion's residual M a + gyro + dV/dx + damping -
    /// wrench at `body` with velocity `vel` and acceleration `acc`; leaves
    /// the mass, and with `tangent` the tangent stiffness, in `self.lin`
    /// (the static cables' always); the residual into `r`.
    #[allow(clippy::too_many_arguments)]
    fn residual(
        &mut self,
        body: &mut Body,
        lengths: &[f64],
        wrench: &Vector6<f64>,
        acc: &[f64],
        vel: &[f64],
        tangent: bool,
        r: &mut Vec<f64>,
    ) -> Result<()> {
        match body {
            Body::Lumped(system) => {
                system.set_lengths(&self.free_lengths(lengths)?, &self.weights, self.end_only())?;
                if tangent {
                    system.linearise(true, &mut self.lin);
                } else {
                    system.forces(&mut self.lin);
                }
                system.add_damping(vel, &mut self.lin.gradient);
            }
            Body::QuasiStatic {
                kind,
                position,
                rotation,
            } => {
                self.evaluate_cables(*kind, position, rotation, lengths, Evaluate::Stiffness)?;
                let ev = &self.data.eval;
                // In the twist (dx, dtheta) the steps move the platform by.
                let k = -wrench_twist_jacobian(ev);
                let mut m = nalgebra::Matrix6::zeros();
                m.fixed_view_mut::<3, 3>(0, 0).fill_diagonal(self.model.mass());
                m.fixed_view_mut::<3, 3>(3, 3)
                    .copy_from(&(*rotation * self.inertia * rotation.transpose()));
                self.lin.gradient.clear();
                self.lin.gradient.extend(ev.statics.iter().map(|v| -v));
                self.lin.arrow = Arrow {
                    hub: Some((k, m)),
                    chains: Vec::new(),
                };
            }
        }
        r.clear();
        r.extend_from_slice(&self.lin.gradient);
        self.lin.arrow.add_mass_times(acc, r);
        let (_, m_hub) = self.lin.arrow.hub.ok_or(CableError::Singular { what: "no platform" })?;
        let omega = Vector3::new(vel[3], vel[4], vel[5]);
        // The first moment of the platform's point masses about O': M's
        // coupling block is -[S]x.
        let s = Vector3::new(m_hub[(1, 5)], m_hub[(2, 3)], m_hub[(0, 4)]);
        let jo = m_hub.fixed_view::<3, 3>(3, 3).into_owned();
        let gyro_f = omega.cross(&omega.cross(&s));
        let gyro_m = omega.cross(&(jo * omega));
        for k in 0..3 {
            r[k] += gyro_f[k] - wrench[k];
            r[3 + k] += gyro_m[k] - wrench[3 + k];
        }
        Ok(())
    }

    /// Every static cable's force at the platform's `position` and
    /// `rotation` under `lengths`, into `self.data.eval`, each solve started
    /// from the last one's and its answer kept for the next; as much as
    /// `what` asks (the line model's always in full).
    fn evaluate_cables(
        &mut self,
        kind: CableModel,
        position: &Vector3<f64>,
        rotation: &Matrix3<f64>,
        lengths: &[f64],
        what: Evaluate,
    ) -> Result<()> {
        let warm = std::mem::take(&mut self.data.warm);
        let evaluated = if kind == CableModel::Catenary && what != Evaluate::Stiffness {
            forces_at(
                &self.model,
                lengths,
                position,
                rotation,
                &warm,
                &self.opts.kinematics,
                what == Evaluate::Energy,
                &mut self.data.eval,
            )
        } else {
            let a = euler_angles(rotation);
            let q = [position.x, position.y, position.z, a[0], a[1], a[2]];
            evaluate_at(
                &self.model,
                kind,
                lengths,
                &q,
                &warm,
                &self.opts.kinematics,
                &mut self.data.eval,
            )
        };
        self.data.warm = warm;
        evaluated?;
        if kind == CableModel::Catenary {
            self.data.keep_warm(lengths);
        }
        Ok(())
    }

    fn end_only(&self) -> bool {
        self.opts.payout == Payout::EndSegment
    }

    /// Each lumped cable's free length for commanded `lengths`: less what
    /// lies on its pulley.
    ///
    /// # Errors
    /// [`CableError::SlackCable`] where a command leaves no free span.
    fn free_lengths(&self, lengths: &[f64]) -> Result<Vec<f64>> {
        let free: Vec<f64> = lengths.iter().zip(&self.wrapped).map(|(l, w)| l - w).collect();
        if let Some((i, &l)) = free.iter().enumerate().find(|(_, &l)| l.is_nan() || l <= 0.0) {
            return Err(CableError::SlackCable { cable: i, tension: l });
        }
        Ok(free)
    }

    fn total_energy(&self, body: &Body, vel: &[f64]) -> f64 {
        let kinetic = 0.5 * self.lin.arrow.mass_norm(vel);
        let potential = match body {
            Body::Lumped(s) => s.energy(),
            Body::QuasiStatic { .. } => self.data.eval.energy,
        };
        kinetic + potential
    }

    /// The state now.
    #[must_use]
    pub fn sample(&self) -> Sample {
        self.sample_of(self.t, &self.body, &self.vel, &self.lengths, self.energy)
    }

    /// The state of `body` with `vel` at `t` under the commanded
    /// `lengths`, its cables' forces evaluated (by [`Self::residual`]).
    fn sample_of(&self, t: f64, body: &Body, vel: &[f64], lengths: &[f64], energy: f64) -> Sample {
        let m = self.model.n_cables();
        let (mut tp, mut ta) = (vec![0.0; m], vec![0.0; m]);
        let (position, rotation) = match body {
            Body::Lumped(s) => {
                s.end_tensions(&mut tp, &mut ta);
                s.platform
                    .as_ref()
                    .map_or((Vector3::zeros(), Matrix3::identity()), |p| (p.position, p.rotation))
            }
            Body::QuasiStatic {
                kind,
                position,
                rotation,
            } => {
                self.quasi_tensions(*kind, lengths, &mut tp, &mut ta);
                (*position, *rotation)
            }
        };
        let a = euler_angles(&rotation);
        Sample {
            t,
            pose: [position.x, position.y, position.z, a[0], a[1], a[2]],
            velocity: std::array::from_fn(|i| vel[i]),
            tension_platform: tp,
            tension_anchor: ta,
            energy,
        }
    }

    /// The static cables' tensions at A and at the upper end of their free
    /// span (the pulley passes it on to its entry point unchanged).
    fn quasi_tensions(&self, kind: CableModel, lengths: &[f64], tp: &mut [f64], ta: &mut [f64]) {
        for (i, (cf, spec)) in self.data.eval.cables.iter().zip(self.model.cables()).enumerate() {
            if kind == CableModel::Line {
                tp[i] = cf.tension.max(0.0);
                ta[i] = cf.tension.max(0.0);
                continue;
            }
            let free = if spec.pulley_radius > 0.0 {
                pulley::free_length(cf.ends, lengths[i], spec.cable, spec.pulley_radius).map_or(lengths[i], |(l, _)| l)
            } else {
                lengths[i]
            };
            // T = |(H, V)| at either end (no angles: they cost two atan2).
            let (h, va) = (cf.ends.horizontal, cf.ends.vertical_a);
            tp[i] = crate::catenary::norm2(h, va);
            ta[i] = crate::catenary::norm2(h, va + spec.cable.w * free);
        }
    }

    fn check_limits(&mut self) {
        if self.violation.is_some() {
            return;
        }
        // The tensions alone (a sample's pose and energy are not needed).
        let m = self.model.n_cables();
        let (mut tp, mut ta) = (vec![0.0; m], vec![0.0; m]);
        match &self.body {
            Body::Lumped(s) => s.end_tensions(&mut tp, &mut ta),
            Body::QuasiStatic { kind, .. } => self.quasi_tensions(*kind, &self.lengths, &mut tp, &mut ta),
        }
        for (i, spec) in self.model.cables().iter().enumerate() {
            for t in [tp[i], ta[i]] {
                if t < spec.tension_min || t > spec.tension_max {
                    self.violation = Some((self.t, i, t));
                    return;
                }
            }
        }
    }
}

/// The trapezoidal rule's acceleration and velocity at the end of a
/// substep of `h` that moved the coordinates by `delta` from velocity `v0`
/// and acceleration `a0`: a1 = 4 (delta - h v0) / h^2 - a0 and
/// v1 = v0 + h (a0 + a1) / 2, written into `a1` and `v1`.
fn rates(a1: &mut Vec<f64>, v1: &mut Vec<f64>, delta: &[f64], v0: &[f64], a0: &[f64], h: f64) {
    let c = 4.0 / (h * h);
    a1.clear();
    a1.extend(delta.iter().zip(v0).zip(a0).map(|((x, v), a)| c * (x - h * v) - a));
    v1.clear();
    v1.extend(
        v0.iter()
            .zip(a0)
            .zip(a1.iter())
            .map(|((v, a), b)| v + 0.5 * h * (a + b)),
    );
}

/// A substep's Newton iteration stops when what is left of its correction
/// (estimated from the contraction of the corrections) is this fraction of
/// the local error tolerance.
const NEWTON: f64 = 1e-2;

/// Suzuki's fourth-order composition of a symmetric one-step rule: steps
/// of g h, g h, (1 - 4 g) h, g h, g h with g = 1 / (4 - 4^(1/3)).
const SUZUKI: [f64; 5] = {
    let g = 0.414_490_771_794_375_7;
    [g, g, 1.0 - 4.0 * g, g, g]
};

/// The composition's local error on y' = lambda y is C (h lambda)^5 y,
/// C = sum(g_k^5) / 80: the trapezoidal rule's flow is exp(z + z^3 / 12 +
/// z^5 / 80 + ...), and the z^3 terms cancel.
fn error_constant() -> f64 {
    (SUZUKI.iter().map(|g| g.powi(5)).sum::<f64>() / 80.0).abs()
}

impl Body {
    /// The platform's rotation.
    fn rotation(&self) -> Option<Matrix3<f64>> {
        match self {
            Body::Lumped(s) => s.platform.as_ref().map(|p| p.rotation),
            Body::QuasiStatic { rotation, .. } => Some(*rotation),
        }
    }
}

/// The commanded lengths and wrench along one straight stretch: knots at
/// times `t`, linear in between.
#[derive(Debug, Clone)]
struct Command {
    t: Vec<f64>,
    /// m per knot.
    lengths: Vec<f64>,
    wrench: Vec<Vector6<f64>>,
    m: usize,
}

impl Command {
    fn push(&mut self, t: f64, lengths: &[f64], wrench: &[f64; 6]) {
        self.t.push(t);
        self.lengths.extend_from_slice(lengths);
        self.wrench.push(Vector6::from_column_slice(wrench));
    }

    /// Whether the knot (`t`, `lengths`, `wrench`) continues the last
    /// interval's rate, to rounding: then no step need stop at the last
    /// knot.
    fn straight_to(&self, t: f64, lengths: &[f64], wrench: &[f64; 6]) -> bool {
        let k = self.t.len();
        if k < 2 {
            return false;
        }
        let (ta, tb) = (self.t[k - 2], self.t[k - 1]);
        if !(tb > ta && t > tb) {
            return false;
        }
        let s = (t - ta) / (tb - ta);
        let near = |a: f64, b: f64, x: f64| (a + (b - a) * s - x).abs() <= 1e-12 * (1.0 + x.abs());
        let m = self.m;
        let (la, lb) = (
            &self.lengths[(k - 2) * m..(k - 1) * m],
            &self.lengths[(k - 1) * m..k * m],
        );
        (0..m).all(|i| near(la[i], lb[i], lengths[i]))
            && (0..6).all(|i| near(self.wrench[k - 2][i], self.wrench[k - 1][i], wrench[i]))
    }

    /// The command at `t` (the last knot's after it, the first's before).
    fn at(&self, t: f64) -> (Vec<f64>, Vector6<f64>) {
        let m = self.m;
        let k = self.t.len();
        let i = self.t.partition_point(|&x| x < t).clamp(1, k.max(2) - 1);
        if k < 2 || t >= self.t[k - 1] {
            return (self.lengths[(k - 1) * m..].to_vec(), self.wrench[k - 1]);
        }
        let (ta, tb) = (self.t[i - 1], self.t[i]);
        let s = if tb > ta {
            ((t - ta) / (tb - ta)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let (la, lb) = (&self.lengths[(i - 1) * m..i * m], &self.lengths[i * m..(i + 1) * m]);
        let l = la.iter().zip(lb).map(|(a, b)| a + (b - a) * s).collect();
        (l, self.wrench[i - 1] + (self.wrench[i] - self.wrench[i - 1]) * s)
    }
}

/// How much of the static cables an evaluation takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Evaluate {
    /// The forces alone.
    Forces,
    /// The forces and the energy.
    Energy,
    /// The forces, the energy and the stiffness.
    Stiffness,
}

/// A step tried: what its states between need.
enum Tried {
    /// The composition's start and its coordinates' displacement.
    Composite(Box<State>, Vec<f64>),
    Trig(Box<super::trig::TrigStep>),
}

/// A state of the integration: the body and its velocity and
/// acceleration in the modal coordinates.
#[derive(Debug, Clone)]
struct State {
    body: Body,
    vel: Vec<f64>,
    acc: Vec<f64>,
}

/// Puts `body` at `from` moved by `delta`: the platform exactly, the
/// nodes (already at `delta - d`) by the last correction `d`.
fn place(body: &mut Body, from: &Body, delta: &[f64], d: &[f64]) {
    let turn = |r: &Matrix3<f64>| Rotation3::new(Vector3::new(delta[3], delta[4], delta[5])).into_inner() * r;
    match (body, from) {
        (Body::Lumped(s), Body::Lumped(f)) => {
            let mut at = 0;
            if let (Some(p), Some(p0)) = (&mut s.platform, &f.platform) {
                p.position = p0.position + Vector3::new(delta[0], delta[1], delta[2]);
                p.rotation = turn(&p0.rotation);
                at = 6;
            }
            for c in &mut s.cables {
                for p in &mut c.nodes {
                    *p += Vector3::new(d[at], d[at + 1], d[at + 2]);
                    at += 3;
                }
            }
        }
        (
            Body::QuasiStatic { position, rotation, .. },
            Body::QuasiStatic {
                position: p0,
                rotation: r0,
                ..
            },
        ) => {
            *position = p0 + Vector3::new(delta[0], delta[1], delta[2]);
            *rotation = turn(r0);
        }
        _ => {}
    }
}

/// The size of a correction `d` to the displacement `x` against the
/// tolerance: the largest |d_i| w_i / (atol + rtol |x_i| w_i), w_i the
/// platform's scale on its rotation (coordinates 3..6) and 1 elsewhere;
/// infinite where `d` is not finite.
///
/// Four independent lanes, so that the reduction over thousands of
/// coordinates is not one chain of dependent maxima.
fn correction_size(d: &[f64], x: &[f64], atol: f64, rtol: f64, scale: f64) -> f64 {
    let ratio = |d: f64, x: f64, w: f64| d.abs() * w / (atol + rtol * x.abs() * w);
    let head = d.len().min(6);
    let mut worst = [0.0_f64; 4];
    let mut sum = [0.0_f64; 4];
    for i in 0..head {
        let r = ratio(d[i], x[i], if i >= 3 { scale } else { 1.0 });
        worst[0] = worst[0].max(r);
        sum[0] += r;
    }
    let (d, x) = (&d[head..], &x[head..]);
    let (dc, xc) = (d.chunks_exact(4), x.chunks_exact(4));
    let (dr, xr) = (dc.remainder(), xc.remainder());
    for (dk, xk) in dc.zip(xc) {
        for l in 0..4 {
            let r = ratio(dk[l], xk[l], 1.0);
            worst[l] = worst[l].max(r);
            sum[l] += r;
        }
    }
    for (l, (&dk, &xk)) in dr.iter().zip(xr).enumerate() {
        let r = ratio(dk, xk, 1.0);
        worst[l] = worst[l].max(r);
        sum[l] += r;
    }
    // f64::max passes over a NaN; the sums do not.
    if sum.iter().sum::<f64>().is_finite() {
        worst.iter().fold(0.0, |a, &b| a.max(b))
    } else {
        f64::INFINITY
    }
}

/// Solves M x = b in place (M block diagonal: the platform's 6x6 and the
/// nodes' masses).
fn mass_solve(a: &Arrow, b: &mut [f64]) -> Result<()> {
    if let Some((_, m)) = &a.hub {
        let x = m
            .lu()
            .solve(&Vector6::from_column_slice(&b[..6]))
            .ok_or(CableError::Singular {
                what: "the mass matrix",
            })?;
        b[..6].copy_from_slice(x.as_slice());
    }
    let mut at = a.hub_dim();
    for c in &a.chains {
        for &mass in &c.mass {
            for k in 0..3 {
                b[at + k] /= mass;
            }
            at += 3;
        }
    }
    Ok(())
}

fn validate_options(opts: &SimOptions) -> Result<()> {
    for (name, v) in [("rtol", opts.rtol), ("atol", opts.atol), ("max_step", opts.max_step)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(CableError::InvalidInput {
                name,
                value: v,
                reason: "must be finite and > 0",
            });
        }
    }
    opts.kinematics.validate()
}

/// One of [`simulate_batch`]'s independent runs: its robot, its start and
/// its wrench at each time (one row per time, or none for no wrench).
#[derive(Debug, Clone, Copy)]
pub struct Run<'a> {
    /// The robot (a parameter draw, say).
    pub model: &'a Manipulator,
    /// The start pose and velocity, and whether to settle there first (see
    /// [`Simulation::new`]).
    pub pose: Pose,
    /// The start velocity (v, omega).
    pub velocity: [f64; 6],
    /// Whether the lumped model starts in its own equilibrium.
    pub settle: bool,
    /// The wrench at each time (a gust, say); empty for none.
    pub wrench: &'a [[f64; 6]],
}

/// One run of [`simulate_batch`]: its samples and its integrator's report.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct RunRecord {
    /// The state at each time.
    pub samples: Vec<Sample>,
    /// Steps taken and rejected.
    pub steps: (u64, u64),
    /// The first tension outside its limits: (time, cable, tension).
    pub violation: Option<(f64, usize, f64)>,
}

/// Independent simulations in parallel, each over the times `t` with the
/// commanded `lengths` (flat, one row of m per time, linear in between):
/// each run's samples at every time, or why it failed. The answers do not
/// depend on the number of threads.
#[must_use]
pub fn simulate_batch(
    runs: &[Run<'_>],
    which: super::ModeModel,
    t: &[f64],
    lengths: &[f64],
    segments: usize,
    opts: &SimOptions,
) -> Vec<Result<RunRecord>> {
    let one = |run: &Run<'_>| -> Result<RunRecord> {
        let m = run.model.n_cables();
        if lengths.len() != t.len() * m || t.is_empty() {
            return Err(CableError::InvalidInput {
                name: "lengths",
                value: lengths.len() as f64,
                reason: "need one row of lengths per time",
            });
        }
        if !(run.wrench.is_empty() || run.wrench.len() == t.len()) {
            return Err(CableError::InvalidInput {
                name: "wrench",
                value: run.wrench.len() as f64,
                reason: "need one wrench per time, or none",
            });
        }
        let mut sim = Simulation::new(
            run.model,
            which,
            &run.pose,
            &run.velocity,
            &lengths[..m],
            segments,
            run.settle,
            opts,
        )?
        .starting_at(t[0])?;
        let wrench = if run.wrench.is_empty() {
            vec![[0.0; 6]; t.len()]
        } else {
            run.wrench.to_vec()
        };
        let mut out = Vec::with_capacity(t.len());
        // The first row only sets the wrench of the start (no time passes).
        sim.run(t, lengths, &wrench, |s| out.push(s))?;
        Ok(RunRecord {
            samples: out,
            steps: sim.steps(),
            violation: sim.violation(),
        })
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        runs.par_iter().map(one).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        runs.iter().map(one).collect()
    }
}
