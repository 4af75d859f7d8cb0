//! Per-thread scratch state (Pinocchio's "Data"): every buffer the solvers
//! use, sized once for a model, so that a solve allocates nothing; and the
//! warm starts of the single-cable solves. Results never depend on it beyond
//! the iteration count; [`Data::reset`] makes a solve independent of the
//! previous one.

use nalgebra::{Dyn, Matrix2, Matrix3, Matrix6x2, OMatrix, Vector2, Vector3, Vector6, U6};

use crate::distribution::Active;
use crate::error::{CableError, Result};

use crate::catenary::{EndForces, Evaluation};
use crate::force::CableForce;
use crate::geometry::CableGeometry;
use crate::model::Manipulator;
use crate::pose::Pose;

/// Scratch state for one thread, sized for one model.
#[derive(Debug, Clone)]
pub struct Data {
    n_cables: usize,
    /// The last accepted solution of each cable (FK), for warm starts.
    pub(crate) warm: Vec<Option<WarmStart>>,
    /// d IK_line / d q at the model's home pose (FK's first seed Jacobian),
    /// computed on first use; depends on the model only.
    pub(crate) home_jacobian: Option<OMatrix<f64, Dyn, U6>>,
    /// FK's energy Newton: the current iterate and a trial.
    pub(crate) eval: PoseEval,
    pub(crate) trial: PoseEval,
    /// FK's coupled Newton: the current state, a trial and the step.
    pub(crate) coupled: CoupledState,
    pub(crate) coupled_trial: CoupledState,
    pub(crate) coupled_step: CoupledStep,
    /// IK's buffers.
    pub(crate) ik: IkScratch,
    /// The distribution QP's multipliers of the last solve (its warm start).
    pub(crate) multipliers: Option<Vector6<f64>>,
    /// The wrench-feasibility LP's problem and tableau.
    pub(crate) lp: LpData,
    /// The modes' eigensolver's storage, kept for the next call.
    pub(crate) eigen: crate::dynamics::eigen::Scratch,
}

/// The wrench-feasibility programs' data: the LP's rows g x <= h and
/// objective c with the simplex's scratch; each cable's lowest tension, T_A
/// and T_B with their rates along its curve (the catenary's SLP); the
/// equilibrium's elimination, the free cables, each unknown's affine form
/// in the free ones and their units; the SLP's trust radii and last steps,
/// and the line model's optimal basis that warm-starts its first program.
#[derive(Debug, Clone, Default)]
pub(crate) struct LpData {
    pub(crate) g: Vec<f64>,
    pub(crate) h: Vec<f64>,
    pub(crate) c: Vec<f64>,
    pub(crate) scratch: crate::lp::LpScratch,
    pub(crate) tensions: Vec<[f64; 6]>,
    pub(crate) work: Vec<f64>,
    pub(crate) basis: Vec<usize>,
    pub(crate) free: Vec<usize>,
    pub(crate) coef: Vec<f64>,
    pub(crate) unit: Vec<f64>,
    pub(crate) trust: Vec<f64>,
    pub(crate) radius: Vec<f64>,
    pub(crate) last: Vec<f64>,
    /// The line model's optimal basis as keys of its binding rows (2 i for
    /// cable i's lower limit, 2 i + 1 for its upper one), the step program's
    /// row of each key (`usize::MAX` where left out) and the mapped basis.
    pub(crate) line_basis: Vec<usize>,
    pub(crate) row_of: Vec<usize>,
    pub(crate) hint: Vec<usize>,
    /// The step program's first trust-region row of each cable (the second
    /// follows it).
    pub(crate) trust_row: Vec<usize>,
    /// The line model's limits and its six-row dual simplex.
    pub(crate) lower: Vec<f64>,
    pub(crate) lower_slope: Vec<f64>,
    pub(crate) upper: Vec<f64>,
    pub(crate) upper_slope: Vec<f64>,
    pub(crate) margin: crate::margin_lp::MarginScratch,
    /// The dense program's maximising tensions.
    pub(crate) tensions_out: Vec<f64>,
    /// The tension SLP's highest tension of each cable, its rate over the
    /// lowest's, and the bound of its linearised upper row.
    pub(crate) high: Vec<f64>,
    pub(crate) rise: Vec<f64>,
    pub(crate) high_bound: Vec<f64>,
    /// Whether a step program of this pose found no taut distribution in
    /// its linearisation that no separating direction certified.
    pub(crate) slack_uncertified: bool,
    /// The pieces of the cables' curves that the last vertical-balance
    /// certificate left open (the one it stopped at, and with its deepest
    /// search the next few it had still to try): each cable's lowest
    /// tension (N) at its piece's middle, where an equilibrium may lie.
    pub(crate) open: Vec<Vec<f64>>,
}

impl LpData {
    /// Room for the programs of m cables: 6 rows per cable in m - 5 unknowns.
    fn sized(m: usize) -> Self {
        let (rows, n) = (6 * m, m.saturating_sub(5));
        Self {
            g: Vec::with_capacity(rows * n),
            h: Vec::with_capacity(rows),
            c: Vec::with_capacity(n),
            scratch: crate::lp::LpScratch::sized(n, rows),
            tensions: vec![[0.0; 6]; m],
            work: Vec::with_capacity(6 * (m + 1)),
            basis: Vec::with_capacity(6),
            free: Vec::with_capacity(m),
            coef: Vec::with_capacity(m * n),
            unit: vec![0.0; m],
            trust: vec![0.0; m],
            radius: vec![0.0; m],
            last: vec![0.0; m],
            line_basis: Vec::with_capacity(n),
            row_of: vec![usize::MAX; 2 * m],
            hint: Vec::with_capacity(n),
            trust_row: vec![usize::MAX; m],
            lower: Vec::with_capacity(m),
            lower_slope: Vec::with_capacity(m),
            upper: Vec::with_capacity(m),
            upper_slope: Vec::with_capacity(m),
            margin: crate::margin_lp::MarginScratch::default(),
            tensions_out: Vec::with_capacity(m),
            high: Vec::with_capacity(m),
            rise: Vec::with_capacity(m),
            high_bound: Vec::with_capacity(m),
            slack_uncertified: false,
            open: Vec::new(),
        }
    }
}

/// A cable's last solution and its sensitivity, to predict the forces at a
/// nearby geometry and length to first order.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WarmStart {
    pub(crate) forces: EndForces,
    pub(crate) span: f64,
    pub(crate) height: f64,
    /// d(H, V_A)/d(span, height) at fixed length.
    pub(crate) gain: Matrix2<f64>,
    /// The unstrained length (m), and d(H, V_A)/d(length) at fixed end
    /// points (N/m; zero where not known).
    pub(crate) length: f64,
    pub(crate) length_rate: Vector2<f64>,
}

impl WarmStart {
    /// Whether geometry `g` and `length` are within 1% of the cable's chord
    /// and length from this start's.
    pub(crate) fn near(&self, g: &CableGeometry, length: f64) -> bool {
        (g.span - self.span).hypot(g.height - self.height) <= 0.01 * g.chord
            && (length - self.length).abs() <= 0.01 * length
    }

    pub(crate) fn predict(&self, g: &CableGeometry, length: f64) -> EndForces {
        let d = self.gain * Vector2::new(g.span - self.span, g.height - self.height)
            + self.length_rate * (length - self.length);
        EndForces {
            horizontal: self.forces.horizontal + d.x,
            vertical_a: self.forces.vertical_a + d.y,
        }
    }
}

/// Every cable's force at one pose for fixed unstrained lengths.
#[derive(Debug, Clone, Default)]
pub(crate) struct PoseEval {
    pub(crate) pose: Pose,
    pub(crate) geometry: Vec<CableGeometry>,
    pub(crate) cables: Vec<CableForce>,
    /// Net wrench of the cables and the weight (N, N m about O').
    pub(crate) statics: Vector6<f64>,
    /// Squared scaled norm of `statics`.
    pub(crate) merit: f64,
    /// Total potential energy: the cables' and the platform's weight (J).
    pub(crate) energy: f64,
}

/// The coupled FK Newton's iterate: the pose and every cable's end forces.
#[derive(Debug, Clone, Default)]
pub(crate) struct CoupledState {
    pub(crate) pose: Pose,
    pub(crate) forces: Vec<EndForces>,
    pub(crate) geometry: Vec<CableGeometry>,
    pub(crate) evals: Vec<Evaluation>,
    pub(crate) residual: Vec<Vector2<f64>>,
    pub(crate) statics: Vector6<f64>,
    pub(crate) merit: f64,
    pub(crate) converged: bool,
}

/// The coupled FK Newton's per-cable step quantities.
#[derive(Debug, Clone, Default)]
pub(crate) struct CoupledStep {
    pub(crate) cinv: Vec<Matrix2<f64>>,
    pub(crate) jac: Vec<Matrix3<f64>>,
    pub(crate) force: Vec<Vector3<f64>>,
    pub(crate) df: Vec<Vector2<f64>>,
}

/// The catenary IK Newton's iterate: every cable's forces and length.
#[derive(Debug, Clone, Default)]
pub(crate) struct IkState {
    pub(crate) forces: Vec<EndForces>,
    pub(crate) lengths: Vec<f64>,
}

/// The catenary IK Newton's evaluation at an iterate.
#[derive(Debug, Clone, Default)]
pub(crate) struct IkEval {
    pub(crate) residual: Vec<Vector2<f64>>,
    pub(crate) compliance: Vec<Matrix2<f64>>,
    pub(crate) d_length: Vec<Vector2<f64>>,
    pub(crate) statics: Vector6<f64>,
    pub(crate) merit: f64,
    pub(crate) length_ok: bool,
}

/// IK's buffers.
#[derive(Debug, Clone, Default)]
pub(crate) struct IkScratch {
    pub(crate) geometry: Vec<CableGeometry>,
    pub(crate) signed: Vec<f64>,
    pub(crate) maps: Vec<Matrix6x2<f64>>,
    pub(crate) state: IkState,
    pub(crate) trial: IkState,
    pub(crate) eval: IkEval,
    pub(crate) trial_eval: IkEval,
    pub(crate) a: Vec<Vector2<f64>>,
    pub(crate) b: Vec<Vector2<f64>>,
    pub(crate) step: Vec<(f64, Vector2<f64>)>,
    /// The distribution's columns of W, preferred tensions, limits and active set.
    pub(crate) columns: Vec<Vector6<f64>>,
    pub(crate) preferred: Vec<f64>,
    pub(crate) lower: Vec<f64>,
    pub(crate) upper: Vec<f64>,
    pub(crate) active: Vec<Active>,
    /// The middle of each cable's limits (closest_to_mean's target).
    pub(crate) mid: Vec<f64>,
    /// The redundant catenary IK's step bounds and scales.
    pub(crate) step_lower: Vec<f64>,
    pub(crate) step_upper: Vec<f64>,
    pub(crate) step_scale: Vec<f64>,
    /// Its end-point maps at the iterate, and the free lengths with their
    /// derivatives in (H, V_A, l0).
    pub(crate) evals: Vec<Evaluation>,
    pub(crate) free: Vec<(f64, [f64; 3])>,
}

impl IkState {
    fn sized(m: usize) -> Self {
        Self {
            forces: vec![EndForces::default(); m],
            lengths: vec![0.0; m],
        }
    }
}

impl IkEval {
    fn sized(m: usize) -> Self {
        Self {
            residual: vec![Vector2::zeros(); m],
            compliance: vec![Matrix2::zeros(); m],
            d_length: vec![Vector2::zeros(); m],
            ..Self::default()
        }
    }
}

impl CoupledState {
    fn sized(m: usize) -> Self {
        Self {
            forces: vec![EndForces::default(); m],
            geometry: Vec::with_capacity(m),
            evals: Vec::with_capacity(m),
            residual: vec![Vector2::zeros(); m],
            ..Self::default()
        }
    }
}

impl Data {
    /// Each static catenary's next solve starts from its answer in `eval`
    /// at the unstrained `lengths` (with its gain, or the last one where the
    /// evaluation took no stiffness), the lengths held.
    pub(crate) fn keep_warm(&mut self, lengths: &[f64]) {
        let ev = &self.eval;
        for (((w, c), g), l) in self.warm.iter_mut().zip(&ev.cables).zip(&ev.geometry).zip(lengths) {
            *w = Some(WarmStart {
                forces: c.ends,
                span: g.span,
                height: g.height,
                gain: c.gain,
                length: *l,
                length_rate: Vector2::zeros(),
            });
        }
    }

    /// Fresh scratch state for `model`.
    #[must_use]
    pub fn new(model: &Manipulator) -> Self {
        let m = model.n_cables();
        let eval = PoseEval {
            geometry: Vec::with_capacity(m),
            cables: Vec::with_capacity(m),
            ..PoseEval::default()
        };
        Self {
            n_cables: m,
            warm: vec![None; m],
            home_jacobian: None,
            trial: eval.clone(),
            eval,
            coupled: CoupledState::sized(m),
            coupled_trial: CoupledState::sized(m),
            coupled_step: CoupledStep {
                cinv: vec![Matrix2::zeros(); m],
                jac: vec![Matrix3::zeros(); m],
                force: vec![Vector3::zeros(); m],
                df: vec![Vector2::zeros(); m],
            },
            ik: IkScratch {
                geometry: Vec::with_capacity(m),
                signed: vec![0.0; m],
                maps: vec![Matrix6x2::zeros(); m],
                state: IkState::sized(m),
                trial: IkState::sized(m),
                eval: IkEval::sized(m),
                trial_eval: IkEval::sized(m),
                a: vec![Vector2::zeros(); m],
                b: vec![Vector2::zeros(); m],
                step: vec![(0.0, Vector2::zeros()); m],
                columns: vec![Vector6::zeros(); m],
                preferred: vec![0.0; m],
                lower: model.cables().iter().map(|c| c.tension_min).collect(),
                upper: model.cables().iter().map(|c| c.tension_max).collect(),
                active: vec![0; m],
                mid: model
                    .cables()
                    .iter()
                    .map(|c| 0.5 * (c.tension_min + c.tension_max))
                    .collect(),
                step_lower: vec![0.0; m],
                step_upper: vec![0.0; m],
                step_scale: vec![1.0; m],
                evals: vec![Evaluation::default(); m],
                free: vec![(0.0, [0.0, 0.0, 1.0]); m],
            },
            multipliers: None,
            lp: LpData::sized(m),
            eigen: crate::dynamics::eigen::Scratch::default(),
        }
    }

    /// Forgets all warm starts (the model-derived cache stays).
    pub fn reset(&mut self) {
        self.warm.fill(None);
        self.multipliers = None;
    }

    /// The number of cables it is sized for.
    #[must_use]
    pub fn n_cables(&self) -> usize {
        self.n_cables
    }
}

/// Refuses scratch state sized for another model.
pub(crate) fn check_data(model: &Manipulator, data: &Data) -> Result<()> {
    if data.n_cables() == model.n_cables() {
        Ok(())
    } else {
        Err(CableError::InvalidInput {
            name: "data",
            value: data.n_cables() as f64,
            reason: "scratch state sized for another model",
        })
    }
}
