//! The lumped-mass model of heavy cables on a rigid platform.
//!
//! Each cable's free span is N equal segments of unstrained length
//! l_s = l0 / N. Its interior nodes carry w l0 / (N g) each, its end nodes
//! half of that: the fixed end's is lost to the frame, the platform end's
//! rides on the platform as a point mass at its attachment A. A segment of
//! length l pulls with T = EA (l / l_s - 1) when l > l_s and not at all
//! otherwise; gravity acts on every node.
//!
//! The potential energy V (the segments' strain energy and the weight of
//! the platform, of its point masses and of the nodes) is a function of the
//! platform's pose and the nodes' positions. Its gradient and Hessian are
//! written in the coordinates of the modal analysis: the platform's
//! displacement dx and small rotation vector dtheta (inertial frame:
//! R -> exp([dtheta]x) R), then every node's displacement. In those
//! coordinates, with G = [I, -[r]x] mapping them to A's motion and g the
//! gradient of V in A, the platform's block gains G^T k G from the first
//! segment and, from the rotation's second order, the geometric term
//! (g r^T + r g^T) / 2 - (g . r) I.

use nalgebra::{Matrix3, Matrix3x6, Matrix6, Rotation3, Vector3};

use super::arrow::{Arrow, Chain, Factor};
use crate::error::{CableError, Result};
use crate::linalg::backtrack;
use crate::pose::skew;

/// The rigid platform of a lumped model.
#[derive(Debug, Clone)]
pub(crate) struct Platform {
    pub(crate) position: Vector3<f64>,
    pub(crate) rotation: Matrix3<f64>,
    pub(crate) mass: f64,
    /// Inertia about the centre of mass, platform axes (kg m^2).
    pub(crate) inertia: Matrix3<f64>,
}

/// One lumped cable.
#[derive(Debug, Clone)]
pub(crate) struct LumpedCable {
    /// Its lower end: the attachment in platform axes (with a platform), or
    /// a fixed point (without).
    pub(crate) start: Vector3<f64>,
    /// Its fixed upper end (the anchor, or the exit point of its pulley).
    pub(crate) fixed: Vector3<f64>,
    /// Unstrained segment length l_s (m) and axial stiffness EA0 (N).
    pub(crate) segment: f64,
    /// The unstrained length of the last segment, at the fixed end (m):
    /// `segment`, unless a winch changes that one alone.
    pub(crate) last: f64,
    pub(crate) ea: f64,
    /// Mass of an interior node (kg).
    pub(crate) node_mass: f64,
    /// Axial damping BA (N s).
    pub(crate) damping: f64,
    /// The N - 1 interior nodes, from the platform end.
    pub(crate) nodes: Vec<Vector3<f64>>,
}

/// A platform (or none) on lumped cables.
#[derive(Debug, Clone)]
pub(crate) struct Lumped {
    pub(crate) platform: Option<Platform>,
    pub(crate) cables: Vec<LumpedCable>,
    pub(crate) gravity: f64,
}

/// One segment's pull and its stiffness (Hessian block of its energy in
/// its upper end).
struct Segment {
    /// Unit vector from the lower node to the upper one.
    unit: Vector3<f64>,
    tension: f64,
    stiffness: Matrix3<f64>,
    energy: f64,
}

fn segment(lower: &Vector3<f64>, upper: &Vector3<f64>, c: &LumpedCable, s: usize, stiffen: bool) -> Segment {
    let d = upper - lower;
    let l = d.norm();
    let unit = if l > 0.0 { d / l } else { Vector3::z() };
    let ls = c.length_of(s);
    let stretch = l - ls;
    let uu = unit * unit.transpose();
    let axial = c.ea / ls;
    if stretch > 0.0 {
        let t = axial * stretch;
        Segment {
            unit,
            tension: t,
            stiffness: uu * axial + (Matrix3::identity() - uu) * (t / l),
            energy: 0.5 * axial * stretch * stretch,
        }
    } else {
        // Slack: no pull. Newton's iterates may pass here (a coarse chain's
        // chords on the catenary fall short of its arcs); they keep the
        // axial stiffness of a taut segment and a transverse one of a pull
        // of the node's weight, so the step stays defined and descends.
        let transverse = c.node_mass * 9.81 / l.max(ls);
        Segment {
            unit,
            tension: 0.0,
            stiffness: if stiffen {
                uu * axial + (Matrix3::identity() - uu) * transverse
            } else {
                Matrix3::zeros()
            },
            energy: 0.0,
        }
    }
}

/// A segment's pull T u (N) on its upper end, u the unit vector from
/// `lower` to `upper`, and its tension T; `axial` is EA / l_s. No pull
/// when slack.
fn pull(lower: &Vector3<f64>, upper: &Vector3<f64>, ls: f64, axial: f64) -> (Vector3<f64>, f64) {
    let d = upper - lower;
    let l = d.norm();
    let stretch = l - ls;
    if stretch > 0.0 {
        let t = axial * stretch;
        (d * (t / l), t)
    } else {
        (Vector3::zeros(), 0.0)
    }
}

/// The state's gradient (forces and moments of imbalance) and Hessian.
#[derive(Debug, Clone)]
pub(crate) struct Linearised {
    pub(crate) gradient: Vec<f64>,
    pub(crate) arrow: Arrow,
    /// The lowest segment tension (N) and its cable.
    pub(crate) least: (f64, usize),
}

impl LumpedCable {
    /// The gradient of the energy in this cable's nodes (`grad`, 3 per
    /// node), its lower end at `a`: each node's pull from the segment below
    /// less that from the one above, and its weight under gravity `g`.
    /// Returns the first segment's pull (towards node 0) and the lowest
    /// tension. Each node is written once, in one pass: the forces of every
    /// Newton iteration come from here.
    fn pulls(&self, a: &Vector3<f64>, g: f64, grad: &mut [f64]) -> (Vector3<f64>, f64) {
        let n = self.nodes.len();
        let axial = self.ea / self.segment;
        let weight = Vector3::z() * (self.node_mass * g);
        let Some(node0) = self.nodes.first() else {
            return pull(a, &self.fixed, self.last, self.ea / self.last);
        };
        let (first, mut least) = pull(a, node0, self.segment, axial);
        let mut below = first;
        for (k, out) in grad.chunks_exact_mut(3).enumerate().take(n) {
            let (above, t) = if k + 1 < n {
                pull(&self.nodes[k], &self.nodes[k + 1], self.segment, axial)
            } else {
                pull(&self.nodes[k], &self.fixed, self.last, self.ea / self.last)
            };
            least = least.min(t);
            let gk = below - above + weight;
            out.copy_from_slice(gk.as_slice());
            below = above;
        }
        (first, least)
    }

    /// The unstrained length of segment `s` (0 at the platform end).
    fn length_of(&self, s: usize) -> f64 {
        if s == self.nodes.len() {
            self.last
        } else {
            self.segment
        }
    }
}

impl Lumped {
    /// The lower end A of cable `i` and its lever arm A - O'.
    pub(crate) fn end(&self, i: usize) -> (Vector3<f64>, Vector3<f64>) {
        let c = &self.cables[i];
        match &self.platform {
            Some(p) => {
                let lever = p.rotation * c.start;
                (p.position + lever, lever)
            }
            None => (c.start, Vector3::zeros()),
        }
    }

    /// The platform's point mass at each attachment (kg).
    fn end_mass(c: &LumpedCable) -> f64 {
        0.5 * c.node_mass
    }

    /// The total potential energy (J), up to a constant.
    pub(crate) fn energy(&self) -> f64 {
        let g = self.gravity;
        let mut e = self.platform.as_ref().map_or(0.0, |p| p.mass * g * p.position.z);
        for (i, c) in self.cables.iter().enumerate() {
            let (a, _) = self.end(i);
            if self.platform.is_some() {
                e += Self::end_mass(c) * g * a.z;
            }
            let mut lower = a;
            for (s, p) in c.nodes.iter().chain(std::iter::once(&c.fixed)).enumerate() {
                e += segment(&lower, p, c, s, false).energy;
                lower = *p;
            }
            e += c.nodes.iter().map(|p| c.node_mass * g * p.z).sum::<f64>();
        }
        e
    }

    /// Gradient and Hessian of the energy at the current state; `stiffen`
    /// keeps slack segments' axial stiffness (Newton's iterates).
    pub(crate) fn linearise(&self, stiffen: bool, out: &mut Linearised) {
        self.assemble(stiffen, true, out);
    }

    /// The gradient and the mass at the current state, the stiffness left
    /// as it is in `out` (a simplified Newton's fixed tangent).
    pub(crate) fn forces(&self, out: &mut Linearised) {
        let tangent =
            out.arrow.chains.len() != self.cables.len() || (self.platform.is_some() && out.arrow.hub.is_none());
        self.assemble(false, tangent, out);
    }

    /// The gradient, the mass and, with `tangent`, the stiffness.
    fn assemble(&self, stiffen: bool, tangent: bool, out: &mut Linearised) {
        let g = self.gravity;
        let hub = self.platform.is_some();
        let h0 = if hub { 6 } else { 0 };
        let dim = h0 + self.cables.iter().map(|c| 3 * c.nodes.len()).sum::<usize>();
        if tangent {
            out.gradient.clear();
            out.gradient.resize(dim, 0.0);
        } else {
            // Every node's entry is written once by its cable's pulls; the
            // platform's gather.
            out.gradient.resize(dim, 0.0);
            out.gradient[..h0].fill(0.0);
        }
        out.least = (f64::INFINITY, 0);
        let mut k_hub = match (&out.arrow.hub, tangent) {
            (Some((k, _)), false) => *k,
            _ => Matrix6::zeros(),
        };
        let mut m_hub = Matrix6::zeros();
        if let Some(p) = &self.platform {
            out.gradient[2] = p.mass * g;
            m_hub.fixed_view_mut::<3, 3>(0, 0).fill_diagonal(p.mass);
            m_hub
                .fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&(p.rotation * p.inertia * p.rotation.transpose()));
        }
        out.arrow.chains.resize(self.cables.len(), Chain::default());
        let mut at = h0;
        for (i, (c, chain)) in self.cables.iter().zip(out.arrow.chains.iter_mut()).enumerate() {
            let n = c.nodes.len();
            if tangent {
                chain.diag.clear();
                chain.upper.clear();
            }
            chain.mass.clear();
            chain.mass.resize(n, c.node_mass);
            let (a, r) = self.end(i);
            let mut first_pull = None;
            if !tangent {
                let (first, least) = c.pulls(&a, g, &mut out.gradient[at..at + 3 * n]);
                if least < out.least.0 {
                    out.least = (least, i);
                }
                first_pull = Some(first);
            }
            let mut lower = a;
            let mut first = None;
            for (s, p) in c.nodes.iter().chain(std::iter::once(&c.fixed)).enumerate() {
                if !tangent {
                    break;
                }
                let seg = segment(&lower, p, c, s, stiffen);
                if seg.tension < out.least.0 {
                    out.least = (seg.tension, i);
                }
                let pull = seg.unit * seg.tension;
                // Segment s joins node s - 1 (A for s = 0) and node s (the fixed end for s = n).
                if s < n {
                    let k = at + 3 * s;
                    for d in 0..3 {
                        out.gradient[k + d] += pull[d];
                    }
                    out.gradient[k + 2] += c.node_mass * g;
                    if tangent {
                        chain.diag.push(seg.stiffness);
                    }
                }
                if s > 0 {
                    let k = at + 3 * (s - 1);
                    for d in 0..3 {
                        out.gradient[k + d] -= pull[d];
                    }
                    if tangent {
                        chain.diag[s - 1] += seg.stiffness;
                        if s < n {
                            chain.upper.push(-seg.stiffness);
                        }
                    }
                }
                if s == 0 {
                    first = Some(seg);
                }
                lower = *p;
            }
            let first_pull = first_pull.or_else(|| first.as_ref().map(|seg| seg.unit * seg.tension));
            if let (true, Some(first_pull)) = (hub, first_pull) {
                let ma = Self::end_mass(c);
                // dV/dA: the first segment pulls A towards node 0; A's point mass weighs.
                let grad_a = -first_pull + Vector3::z() * (ma * g);
                let moment = r.cross(&grad_a);
                for d in 0..3 {
                    out.gradient[d] += grad_a[d];
                    out.gradient[3 + d] += moment[d];
                }
                if let (true, Some(seg)) = (tangent, &first) {
                    let mut gmap = Matrix3x6::zeros();
                    gmap.fixed_view_mut::<3, 3>(0, 0).fill_diagonal(1.0);
                    gmap.fixed_view_mut::<3, 3>(0, 3).copy_from(&-skew(&r));
                    k_hub += gmap.transpose() * seg.stiffness * gmap;
                    let geo =
                        (grad_a * r.transpose() + r * grad_a.transpose()) * 0.5 - Matrix3::identity() * grad_a.dot(&r);
                    let mut kt = k_hub.fixed_view_mut::<3, 3>(3, 3);
                    kt += geo;
                    chain.hub = -seg.stiffness * gmap;
                }
                let rx = skew(&r);
                let mut mm = m_hub.fixed_view_mut::<3, 3>(0, 0);
                mm += Matrix3::identity() * ma;
                let mut mt = m_hub.fixed_view_mut::<3, 3>(0, 3);
                mt -= rx * ma;
                let mut tm = m_hub.fixed_view_mut::<3, 3>(3, 0);
                tm += rx * ma;
                let mut tt = m_hub.fixed_view_mut::<3, 3>(3, 3);
                tt -= rx * rx * ma;
            } else {
                chain.hub = Matrix3x6::zeros();
            }
            at += 3 * n;
        }
        out.arrow.hub = hub.then_some((k_hub, m_hub));
    }

    /// Sets each cable's unstrained free length (m): every segment takes an
    /// equal share, and every node the matching share of the cable's mass;
    /// or, with `end_only`, the segment at the fixed end takes all of the
    /// change and the masses stay (how explicit lumped codes pay out).
    ///
    /// # Errors
    /// [`CableError::InvalidInput`] naming `lengths` where the end segment
    /// would vanish.
    pub(crate) fn set_lengths(&mut self, free: &[f64], weights: &[f64], end_only: bool) -> Result<()> {
        for ((c, &l), &w) in self.cables.iter_mut().zip(free).zip(weights) {
            let n = (c.nodes.len() + 1) as f64;
            if end_only {
                c.last = l - c.segment * (n - 1.0);
                if c.last <= 1e-9 * l {
                    return Err(CableError::InvalidInput {
                        name: "lengths",
                        value: l,
                        reason: "hauled in past its end segment (end-segment pay-out)",
                    });
                }
            } else {
                c.segment = l / n;
                c.last = c.segment;
                c.node_mass = w * l / (n * self.gravity);
            }
        }
        Ok(())
    }

    /// Adds the segments' axial damping, BA (dl/dt) / l_s along each taut
    /// segment, to the gradient of forces `grad` for the modal velocities
    /// `vel`.
    pub(crate) fn add_damping(&self, vel: &[f64], grad: &mut [f64]) {
        let hub = self.platform.is_some();
        let h0 = if hub { 6 } else { 0 };
        let platform_velocity = |lever: &Vector3<f64>| {
            if hub {
                Vector3::new(vel[0], vel[1], vel[2]) + Vector3::new(vel[3], vel[4], vel[5]).cross(lever)
            } else {
                Vector3::zeros()
            }
        };
        let mut at = h0;
        for (i, c) in self.cables.iter().enumerate() {
            let n = c.nodes.len();
            if c.damping > 0.0 {
                let (a, lever) = self.end(i);
                let mut lower = (a, platform_velocity(&lever));
                for s in 0..=n {
                    let upper = if s < n {
                        (
                            c.nodes[s],
                            Vector3::new(vel[at + 3 * s], vel[at + 3 * s + 1], vel[at + 3 * s + 2]),
                        )
                    } else {
                        (c.fixed, Vector3::zeros())
                    };
                    let d = upper.0 - lower.0;
                    let l = d.norm();
                    if l > c.length_of(s) {
                        let u = d / l;
                        let pull = u * (c.damping * u.dot(&(upper.1 - lower.1)) / c.length_of(s));
                        if s < n {
                            for k in 0..3 {
                                grad[at + 3 * s + k] += pull[k];
                            }
                        }
                        if s > 0 {
                            for k in 0..3 {
                                grad[at + 3 * (s - 1) + k] -= pull[k];
                            }
                        } else if hub {
                            let moment = lever.cross(&-pull);
                            for k in 0..3 {
                                grad[k] -= pull[k];
                                grad[3 + k] += moment[k];
                            }
                        }
                    }
                    lower = upper;
                }
            }
            at += 3 * n;
        }
    }

    /// Each cable's spring tension in its first segment (at the platform)
    /// and its last (at the fixed end) (N).
    pub(crate) fn end_tensions(&self, platform: &mut [f64], anchor: &mut [f64]) {
        for (i, c) in self.cables.iter().enumerate() {
            let (a, _) = self.end(i);
            let first = c.nodes.first().copied().unwrap_or(c.fixed);
            let last = c.nodes.last().copied().unwrap_or(a);
            platform[i] = segment(&a, &first, c, 0, false).tension;
            anchor[i] = segment(&last, &c.fixed, c, c.nodes.len(), false).tension;
        }
    }

    /// Moves the state by `step` (the modal coordinates) times `alpha`.
    pub(crate) fn advance(&mut self, step: &[f64], alpha: f64) {
        let mut at = 0;
        if let Some(p) = &mut self.platform {
            p.position += Vector3::new(step[0], step[1], step[2]) * alpha;
            let turn = Rotation3::new(Vector3::new(step[3], step[4], step[5]) * alpha);
            p.rotation = turn * p.rotation;
            at = 6;
        }
        for c in &mut self.cables {
            for p in &mut c.nodes {
                *p += Vector3::new(step[at], step[at + 1], step[at + 2]) * alpha;
                at += 3;
            }
        }
    }

    /// Newton's method on the energy to the static equilibrium: converged
    /// when every force of imbalance is below `tolerance` times
    /// `force_scale` (N; moments over `length_scale`, m). Returns the
    /// iterations and the linearisation there (slack segments without
    /// stiffness).
    ///
    /// # Errors
    /// [`CableError::NotConverged`]; [`CableError::Unstable`] where the
    /// Hessian is not positive definite; [`CableError::SlackCable`] where a
    /// segment is slack at the equilibrium.
    pub(crate) fn equilibrium(
        &mut self,
        tolerance: f64,
        force_scale: f64,
        length_scale: f64,
        max_iterations: u32,
        out: &mut Linearised,
    ) -> Result<u32> {
        let mut factor = Factor::default();
        let mut step = Vec::new();
        let h0 = if self.platform.is_some() { 6 } else { 0 };
        // Rounding leaves a node's position uncertain by eps times its
        // coordinates, and so each segment's pull by EA / l_s times that.
        let reach = self.platform.as_ref().map_or(0.0, |p| p.position.norm());
        let floor = 16.0
            * f64::EPSILON
            * self
                .cables
                .iter()
                .map(|c| c.ea / c.segment.min(c.last) * (c.fixed.norm() + c.start.norm() + reach))
                .fold(0.0, f64::max);
        let residual = |grad: &[f64]| {
            grad.iter()
                .enumerate()
                .map(|(i, v)| {
                    if (3..h0).contains(&i) {
                        v.abs() / length_scale
                    } else {
                        v.abs()
                    }
                })
                .fold(0.0, f64::max)
                / (force_scale + floor / tolerance)
        };
        let mut trial_lin = Linearised::default();
        self.linearise(true, out);
        for it in 0..=max_iterations {
            let r = residual(&out.gradient);
            if r <= tolerance {
                self.linearise(false, out);
                if out.least.0 <= 0.0 {
                    return Err(CableError::SlackCable {
                        cable: out.least.1,
                        tension: out.least.0,
                    });
                }
                return Ok(it);
            }
            if it == max_iterations {
                return Err(CableError::NotConverged {
                    iterations: it,
                    residual: r,
                });
            }
            out.arrow.factor(0.0, &mut factor)?;
            if factor.negatives > 0 {
                return Err(CableError::Unstable {
                    iterations: it,
                    residual: r,
                });
            }
            step.clear();
            step.extend(out.gradient.iter().map(|v| -v));
            out.arrow.solve(&factor, &mut step);
            let slope: f64 = step.iter().zip(&out.gradient).map(|(s, g)| s * g).sum();
            let e0 = self.energy();
            // Backtracking on the energy; near the answer its decrease is
            // below rounding, and a step that halves the residual is taken.
            // The 11th try (alpha below 1e-3) takes its step whatever it does.
            backtrack(1.0, 11, |alpha| {
                let mut trial = self.clone();
                trial.advance(&step, alpha);
                trial.linearise(true, &mut trial_lin);
                let descent = trial.energy() <= e0 + 1e-4 * alpha * slope;
                let take = descent || residual(&trial_lin.gradient) < 0.5 * r || alpha < 1e-3;
                if take {
                    *self = trial;
                    std::mem::swap(out, &mut trial_lin);
                }
                take
            });
        }
        Err(CableError::NotConverged {
            iterations: max_iterations,
            residual: f64::NAN,
        })
    }
}

impl Default for Linearised {
    fn default() -> Self {
        Self {
            gradient: Vec::new(),
            arrow: Arrow::default(),
            least: (f64::INFINITY, 0),
        }
    }
}
