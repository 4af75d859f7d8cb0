//! The cable laws: the force one cable exerts on the platform as a function
//! of where its ends are, for either cable model, with its derivative (for
//! Newton and for the stiffness matrix).

use nalgebra::{Matrix2, Matrix2x3, Matrix3, Matrix3x2, Vector3};

use crate::catenary::{self, EndForces, Evaluation, SolverOptions};
use crate::error::Result;
use crate::geometry::CableGeometry;
use crate::line;
use crate::model::CableSpec;
use crate::pulley;

/// Which cable model to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum CableModel {
    /// Straight, massless, elastic (eqs. 13-17).
    Line,
    /// Irvine's elastic catenary (eqs. 1-12).
    Catenary,
}

/// One cable's pull on the platform at a fixed unstrained length.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CableForce {
    /// Force on the platform at A (N), inertial frame.
    pub force: Vector3<f64>,
    /// d force / d (B - A) (N/m).
    pub jacobian: Matrix3<f64>,
    /// H and V_A of that force.
    pub ends: EndForces,
    /// d(H, V_A)/d(L, h), the inverse compliance (N/m); zero for the line model.
    pub gain: nalgebra::Matrix2<f64>,
    /// Tension at A (N); for the line model EA (l - l0) / l0, negative when slack.
    pub tension: f64,
    /// Potential energy of the cable (J), see [`catenary::potential`].
    pub energy: f64,
    /// Inner Newton iterations (0 for the line model).
    pub iterations: u32,
}

/// The pull of a cable of unstrained length `l0` on geometry `g` (the line
/// view of [`crate::geometry::line_geometry_into`] for the line model, the
/// view to the anchor for the catenary).
///
/// The line model is a cable, not a bar: T = EA (l - l0) / l0 when taut and
/// zero (with no stiffness) when slack, so no compressed equilibrium exists;
/// over a pulley l is the straight segment plus the wrapped arc. `l0` is the
/// whole unstrained length from the anchor (the pulley's entry point).
///
/// # Errors
/// Those of [`catenary::solve`] and [`pulley::solve`] for the catenary model.
pub fn cable_force(
    kind: CableModel,
    g: &CableGeometry,
    l0: f64,
    spec: &CableSpec,
    warm: Option<EndForces>,
    options: &SolverOptions,
) -> Result<CableForce> {
    let cable = spec.cable;
    match kind {
        CableModel::Line => {
            let u = g.chord_vector / g.chord;
            let stretched = g.chord + g.wrap_length;
            let signed = line::line_tension(stretched, l0, cable.ea);
            let t = signed.max(0.0);
            let uu = u * u.transpose();
            let jacobian = if signed <= 0.0 {
                Matrix3::zeros()
            } else if spec.pulley_radius > 0.0 {
                line_pulley_jacobian(g, l0, spec)
            } else {
                uu * (cable.ea / l0) + (Matrix3::identity() - uu) * (t / g.chord)
            };
            Ok(CableForce {
                force: u * t,
                jacobian,
                ends: EndForces {
                    horizontal: t * (g.span / g.chord),
                    vertical_a: t * (g.height / g.chord),
                },
                gain: nalgebra::Matrix2::zeros(),
                tension: signed,
                energy: line::line_potential(stretched, l0, cable.ea),
                iterations: 0,
            })
        }
        CableModel::Catenary if spec.pulley_radius > 0.0 => {
            let r = spec.pulley_radius;
            let sol = pulley::solve(g.span, g.height, l0, cable, r, warm, options)?;
            let f = sol.forces;
            let (ev, offset, free) = pulley::augmented_total(f, l0, cable, r)?;
            let (jacobian, gain) = catenary_jacobian(g, f, &ev);
            // The free span's potential between A and the exit point; FK's
            // energy descent is not used over pulleys (see fk::catenary_first).
            let span = g.span - offset[0];
            let height = g.height + offset[1];
            Ok(CableForce {
                energy: catenary::potential(f, free, span, height, cable),
                force: g.direction * f.horizontal + Vector3::z() * f.vertical_a,
                jacobian,
                gain,
                ends: f,
                tension: catenary::norm2(f.horizontal, f.vertical_a),
                iterations: sol.iterations,
            })
        }
        CableModel::Catenary => {
            let sol = catenary::solve(g.span, g.height, l0, cable, warm, options)?;
            let f = sol.forces;
            let ev = catenary::evaluate(f, l0, cable);
            let (jacobian, gain) = catenary_jacobian(g, f, &ev);
            Ok(CableForce {
                energy: catenary::potential_evaluated(f, l0, g.span, g.height, cable, &ev),
                force: g.direction * f.horizontal + Vector3::z() * f.vertical_a,
                jacobian,
                gain,
                ends: f,
                tension: catenary::norm2(f.horizontal, f.vertical_a),
                iterations: sol.iterations,
            })
        }
    }
}

/// d force / d(B - A) of a straight cable over a pulley, by central
/// differences of its closed form in A (the tangent point slides as A moves).
fn line_pulley_jacobian(g: &CableGeometry, l0: f64, spec: &CableSpec) -> Matrix3<f64> {
    let force_at = |a: Vector3<f64>| -> Vector3<f64> {
        CableGeometry::over_pulley(a, g.lever, &spec.anchor, spec.pulley_radius).map_or(Vector3::zeros(), |p| {
            let t = line::line_tension(p.chord + p.wrap_length, l0, spec.cable.ea).max(0.0);
            p.chord_vector * (t / p.chord)
        })
    };
    let h = 1e-6 * g.chord.max(1e-3);
    let mut jac = Matrix3::zeros();
    for k in 0..3 {
        let mut dp = Vector3::zeros();
        dp[k] = h;
        // d(B - A) = -dA.
        let column = (force_at(g.platform_point - dp) - force_at(g.platform_point + dp)) / (2.0 * h);
        jac.set_column(k, &column);
    }
    jac
}

/// d(H e + V_A z)/d(B - A) for a catenary in equilibrium, and d(H, V_A)/d(L, h).
pub(crate) fn catenary_jacobian(
    g: &CableGeometry,
    f: EndForces,
    ev: &catenary::Evaluation,
) -> (Matrix3<f64>, Matrix2<f64>) {
    // The compliance is symmetric for a cable between fixed points (then
    // c = b); over a pulley its exit point makes it not.
    let [[a, b], [c, d]] = ev.compliance;
    let det = a * d - b * c;
    let e = g.direction;
    let ixy = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.0));
    if g.span > 0.0 && det > 0.0 && det.is_finite() {
        // d(L, h) = P d(B - A); d(H, V) = C^-1 d(L, h); de = (I_xy - e e^T) d(B - A) / L
        let cinv = Matrix2::new(d, -b, -c, a) / det;
        let basis = Matrix3x2::from_columns(&[e, Vector3::z()]);
        let proj = Matrix2x3::new(e.x, e.y, 0.0, 0.0, 0.0, 1.0);
        let jac = basis * cinv * proj + (ixy - e * e.transpose()) * (f.horizontal / g.span);
        (jac, cinv)
    } else {
        // Vertical cable: H = 0, the compliance is diagonal; an infinite
        // horizontal compliance (folded cable) gives no lateral stiffness.
        let kx = if a.is_finite() && a > 0.0 { 1.0 / a } else { 0.0 };
        let kz = if d > 0.0 { 1.0 / d } else { 0.0 };
        let jac = ixy * kx + Vector3::z() * Vector3::z().transpose() * kz;
        (jac, Matrix2::new(kx, 0.0, 0.0, kz))
    }
}

/// The end-point map of a catenary cable at free length `l0_free`,
/// augmented over its pulley where it has one (see [`pulley::augmented`]).
#[must_use]
pub fn catenary_map(spec: &CableSpec, f: EndForces, l0_free: f64) -> Evaluation {
    if spec.pulley_radius > 0.0 {
        pulley::augmented(f, l0_free, spec.cable, spec.pulley_radius).0
    } else {
        catenary::evaluate(f, l0_free, spec.cable)
    }
}

/// The end-point map of a catenary cable at total length `l0` (FK's), over
/// its pulley where it has one (see [`pulley::augmented_total`]); NaN where
/// the free length cannot be found.
#[must_use]
pub fn catenary_map_total(spec: &CableSpec, f: EndForces, l0: f64) -> Evaluation {
    catenary_map_free(spec, f, l0).0
}

/// [`catenary_map_total`] with the cable's free length and its derivatives
/// d l0_free / d(H, V_A, l0) (`l0` and (0, 0, 1) without a pulley; NaN where
/// the free length cannot be found).
pub(crate) fn catenary_map_free(spec: &CableSpec, f: EndForces, l0: f64) -> (Evaluation, f64, [f64; 3]) {
    if spec.pulley_radius > 0.0 {
        pulley::augmented_total_free(f, l0, spec.cable, spec.pulley_radius).map_or(
            (
                Evaluation {
                    span: f64::NAN,
                    height: f64::NAN,
                    compliance: [[f64::NAN; 2]; 2],
                    d_length: [f64::NAN; 2],
                },
                f64::NAN,
                [f64::NAN; 3],
            ),
            |(ev, _, free, rates)| (ev, free, rates),
        )
    } else {
        (catenary::evaluate(f, l0, spec.cable), l0, [0.0, 0.0, 1.0])
    }
}

/// A catenary cable's end forces on geometry `g` (the view to its anchor)
/// for its total unstrained length `l0` from the anchor.
///
/// # Errors
/// Those of [`catenary::solve`] and [`pulley::solve`].
pub fn catenary_solve(
    spec: &CableSpec,
    g: &CableGeometry,
    l0: f64,
    warm: Option<EndForces>,
    options: &SolverOptions,
) -> Result<catenary::Solution> {
    if spec.pulley_radius > 0.0 {
        pulley::solve(g.span, g.height, l0, spec.cable, spec.pulley_radius, warm, options)
    } else {
        catenary::solve(g.span, g.height, l0, spec.cable, warm, options)
    }
}

/// The forces a cold [`catenary_solve`] starts from over a pulley (the
/// catenary of the straight cable's exit); without one, its solution.
///
/// # Errors
/// Those of [`catenary::solve`].
pub(crate) fn catenary_cold_start(
    spec: &CableSpec,
    g: &CableGeometry,
    l0: f64,
    options: &SolverOptions,
) -> Result<EndForces> {
    if spec.pulley_radius > 0.0 {
        pulley::cold_start(g.span, g.height, l0, spec.cable, spec.pulley_radius, options)
    } else {
        Ok(catenary::solve(g.span, g.height, l0, spec.cable, None, options)?.forces)
    }
}
