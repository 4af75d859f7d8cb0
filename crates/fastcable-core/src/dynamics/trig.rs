//! The exact flow of a linear oscillator under a polynomial force, the
//! kernel of the trigonometric integrator of [`super::Simulation`].
//!
//! Over a step the platform's motion is written M xi'' = -K xi + M r(t),
//! K the symmetric part of the stiffness at the step's start and r the rest
//! of the acceleration. In the coordinates y of the generalised eigenvectors
//! (K Phi = M Phi Lambda, Phi^T M Phi = I) each mode is y'' + lambda y = g(t)
//! with g = Phi^-1 r, and for g a polynomial sum_k c_k t^k the solution is
//! exact (variation of constants):
//!
//!   y(t)  = psi_0 y0 + t psi_1 y0' + sum_k k! t^(k+2) psi_(k+2) c_k,
//!   y'(t) = -lambda t psi_1 y0 + psi_0 y0' + sum_k k! t^(k+1) psi_(k+1) c_k,
//!
//! with psi_m = psi_m(lambda t^2), psi_m(z) = sum_j (-z)^j / (2j + m)!: so
//! psi_0 = cos(sqrt z), psi_1 = sin(sqrt z) / sqrt z, and psi_(m+2) =
//! (1/m! - psi_m) / z. For z < 0 (a direction the stiffness does not hold)
//! they are the hyperbolic functions, and at z = 0 the polynomials of a free
//! mass: one formula for every sign of the stiffness.

use nalgebra::{Matrix2, Matrix3, Matrix6, Vector2, Vector3, Vector6};

use crate::catenary::EndForces;

use crate::error::{CableError, Result};

/// Below this |z| the series, above it the closed forms (which lose about
/// two digits there, to the cancellation in psi_4).
const SERIES: f64 = 0.5;

/// Terms of the series: 0.5^9 / 18! < 1e-18.
const TERMS: usize = 9;

/// COEFFICIENTS[m][j] = (-1)^j / (2j + m)!.
const COEFFICIENTS: [[f64; TERMS]; 5] = {
    let mut c = [[0.0; TERMS]; 5];
    let mut m = 0;
    while m < 5 {
        let mut j = 0;
        while j < TERMS {
            let mut f = 1.0;
            let mut k = 2;
            while k <= 2 * j + m {
                f *= k as f64;
                k += 1;
            }
            c[m][j] = if j % 2 == 0 { 1.0 / f } else { -1.0 / f };
            j += 1;
        }
        m += 1;
    }
    c
};

/// psi_0(z) ..= psi_4(z).
#[must_use]
pub(crate) fn psi(z: f64) -> [f64; 5] {
    if z.abs() < SERIES {
        psi_series(z)
    } else {
        psi_closed(z)
    }
}

fn psi_series(z: f64) -> [f64; 5] {
    COEFFICIENTS.map(|c| c.iter().rev().fold(0.0_f64, |acc, &ck| acc * z + ck))
}

fn psi_closed(z: f64) -> [f64; 5] {
    let s = z.abs().sqrt();
    let (p0, p1) = if z > 0.0 {
        let (sn, cs) = s.sin_cos();
        (cs, sn / s)
    } else {
        (s.cosh(), s.sinh() / s)
    };
    let p2 = (1.0 - p0) / z;
    let p3 = (1.0 - p1) / z;
    let p4 = (0.5 - p2) / z;
    [p0, p1, p2, p3, p4]
}

#[cfg(test)]
fn factorial(m: usize) -> f64 {
    (1..=m).map(|k| k as f64).product()
}

/// The platform's oscillators at one linearisation: each mode's lambda
/// (rad^2/s^2) and the maps between the coordinates xi (displacement of the
/// centre of mass, rotation vector) and the modal y.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Oscillators {
    pub(crate) lambda: Vector6<f64>,
    /// y = to_modal xi.
    pub(crate) to_modal: Matrix6<f64>,
    /// xi = from_modal y.
    pub(crate) from_modal: Matrix6<f64>,
}

impl Oscillators {
    /// The oscillators of the symmetric part of `stiffness` with mass
    /// matrix `mass` (symmetric positive definite).
    ///
    /// # Errors
    /// [`CableError::Singular`] where `mass` is not positive definite.
    pub(crate) fn new(stiffness: &Matrix6<f64>, mass: &Matrix6<f64>) -> Result<Self> {
        let chol = mass.cholesky().ok_or(CableError::Singular {
            what: "the mass matrix",
        })?;
        let l = chol.l();
        // L^-1 K L^-T, from two triangular solves.
        let k = 0.5 * (stiffness + stiffness.transpose());
        let half = l.solve_lower_triangular(&k).ok_or(CableError::Singular {
            what: "the mass matrix",
        })?;
        let a = l
            .solve_lower_triangular(&half.transpose())
            .ok_or(CableError::Singular {
                what: "the mass matrix",
            })?;
        let a = 0.5 * (a + a.transpose());
        // A cap on the iterations: the unbounded solver can loop on some
        // inputs (nalgebra issue 1025).
        let eig = a.try_symmetric_eigen(f64::EPSILON, 1000).ok_or(CableError::Singular {
            what: "the platform's stiffness",
        })?;
        let (lambda, u) = (eig.eigenvalues, eig.eigenvectors);
        if !lambda.iter().all(|v| v.is_finite()) {
            return Err(CableError::Singular {
                what: "the platform's stiffness",
            });
        }
        let from_modal = l.transpose().solve_upper_triangular(&u).ok_or(CableError::Singular {
            what: "the mass matrix",
        })?;
        Ok(Self {
            lambda,
            to_modal: u.transpose() * l.transpose(),
            from_modal,
        })
    }

    /// The modal state at `t` from `y0`, `v0` at 0 under the modal force
    /// sum_k `c[k]` t^k (up to t^2): (y, y').
    #[must_use]
    pub(crate) fn flow(
        &self,
        y0: &Vector6<f64>,
        v0: &Vector6<f64>,
        c: &[Vector6<f64>],
        t: f64,
    ) -> (Vector6<f64>, Vector6<f64>) {
        self.flow_with(&self.psi_at(t), y0, v0, c, t)
    }

    /// Each mode's psi_0 ..= psi_4 at lambda t^2.
    #[must_use]
    pub(crate) fn psi_at(&self, t: f64) -> [[f64; 5]; 6] {
        std::array::from_fn(|i| psi(self.lambda[i] * t * t))
    }

    /// [`Self::flow`] with each mode's psi at t given (from [`Self::psi_at`]).
    #[must_use]
    pub(crate) fn flow_with(
        &self,
        psis: &[[f64; 5]; 6],
        y0: &Vector6<f64>,
        v0: &Vector6<f64>,
        c: &[Vector6<f64>],
        t: f64,
    ) -> (Vector6<f64>, Vector6<f64>) {
        let mut y = Vector6::zeros();
        let mut v = Vector6::zeros();
        for (i, p) in psis.iter().enumerate() {
            let lam = self.lambda[i];
            y[i] = p[0] * y0[i] + t * p[1] * v0[i];
            v[i] = -lam * t * p[1] * y0[i] + p[0] * v0[i];
            let mut tk = 1.0; // t^k
            let mut fact = 1.0; // k!
            for (k, ck) in c.iter().take(3).enumerate() {
                y[i] += fact * tk * t * t * p[k + 2] * ck[i];
                v[i] += fact * tk * t * p[k + 1] * ck[i];
                tk *= t;
                fact *= (k + 1) as f64;
            }
        }
        (y, v)
    }
}

/// The platform linearised at one state (of the trigonometric integrator
/// of [`super::Simulation`]): its oscillators, and what the states near it
/// expand from.
#[derive(Debug, Clone)]
pub(crate) struct Linear {
    pub(crate) osc: Oscillators,
    pub(crate) position: Vector3<f64>,
    pub(crate) rotation: Matrix3<f64>,
    /// Each cable's static solution there.
    pub(crate) ends: Vec<CableEnd>,
}

/// One static catenary's solution and its gain d(H, V_A)/d(span, height).
#[derive(Debug, Clone, Copy)]
pub(crate) struct CableEnd {
    pub(crate) span: f64,
    pub(crate) height: f64,
    pub(crate) forces: EndForces,
    pub(crate) gain: Matrix2<f64>,
}

impl CableEnd {
    /// (H, V_A) to first order at another span and height.
    pub(crate) fn forces_at(&self, span: f64, height: f64) -> Vector2<f64> {
        Vector2::new(self.forces.horizontal, self.forces.vertical_a)
            + self.gain * Vector2::new(span - self.span, height - self.height)
    }
}

/// A step of the trigonometric integrator taken or tried: what its states
/// between need.
#[derive(Debug, Clone)]
pub(crate) struct TrigStep {
    pub(crate) t0: f64,
    pub(crate) h: f64,
    /// The modal velocity at the start.
    pub(crate) v0: Vector6<f64>,
    /// The modal force's coefficients of 1, t and t^2.
    pub(crate) force: [Vector6<f64>; 3],
    /// The linearisations at its start and (where it was taken) its end.
    pub(crate) start: Linear,
    pub(crate) end: Option<Linear>,
    /// Why a trial or end state could not be evaluated (the step is then
    /// rejected; the error is the run's if the steps shrink to nothing).
    pub(crate) failure: Option<CableError>,
}

/// The left Jacobian of the rotation vector, J(theta) = I + a [theta]x +
/// b [theta]x^2 (omega = J theta' for R = exp([theta]x) R0), and the
/// rate of change of J along theta' applied to theta': (J, dJ/dt theta').
#[must_use]
pub(crate) fn rotation_jacobian(theta: &Vector3<f64>, rate: &Vector3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
    let n2 = theta.norm_squared();
    let n = n2.sqrt();
    // a = (1 - cos n) / n^2, b = (n - sin n) / n^3 and their derivatives
    // over n, da/n = a'(n) / n, db/n = b'(n) / n.
    let (a, b, da, db) = if n < 1e-2 {
        (
            0.5 - n2 / 24.0 + n2 * n2 / 720.0,
            1.0 / 6.0 - n2 / 120.0 + n2 * n2 / 5040.0,
            -1.0 / 12.0 + n2 / 180.0 - n2 * n2 / 6720.0,
            -1.0 / 60.0 + n2 / 1260.0 - n2 * n2 / 60480.0,
        )
    } else {
        let (s, c) = n.sin_cos();
        (
            (1.0 - c) / n2,
            (n - s) / (n2 * n),
            (n * s - 2.0 * (1.0 - c)) / (n2 * n2),
            (3.0 * s - n * c - 2.0 * n) / (n2 * n2 * n),
        )
    };
    let hat = theta.cross_matrix();
    let j = Matrix3::identity() + a * hat + b * hat * hat;
    // d/dt (a [theta] + b [theta]^2) theta' with [theta'] theta' = 0.
    let dot = theta.dot(rate);
    let t_x_r = theta.cross(rate);
    let djr = da * dot * t_x_r + db * dot * theta.cross(&t_x_r) + b * rate.cross(&t_x_r);
    (j, djr)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_series_and_the_closed_forms_agree_where_they_meet() {
        for z in [SERIES, -SERIES] {
            for (a, b) in psi_series(z).iter().zip(&psi_closed(z)) {
                assert_relative_eq!(a, b, max_relative = 1e-13);
            }
        }
    }

    #[test]
    fn psi_is_cos_and_sinc_and_their_integrals() {
        for z in [-30.0, -1.5, -1e-3, 0.0, 1e-6, 0.7, 1.9, 2.5, 40.0, 900.0] {
            let p = psi(z);
            let (c, s) = if z >= 0.0 {
                let r = f64::sqrt(z);
                (r.cos(), if r > 0.0 { r.sin() / r } else { 1.0 })
            } else {
                let r = f64::sqrt(-z);
                (r.cosh(), r.sinh() / r)
            };
            assert_relative_eq!(p[0], c, epsilon = 1e-14, max_relative = 1e-12);
            assert_relative_eq!(p[1], s, epsilon = 1e-14, max_relative = 1e-12);
            // psi_m = 1/m! - z psi_(m+2).
            for m in 0..3 {
                assert_relative_eq!(
                    p[m],
                    1.0 / factorial(m) - z * p[m + 2],
                    epsilon = 1e-13,
                    max_relative = 1e-11
                );
            }
        }
    }

    /// y'' + lambda y = c0 + c1 t + c2 t^2 from rest-free start, against the
    /// closed form of its particular solution plus the free oscillation.
    #[test]
    fn the_flow_solves_a_forced_oscillator() {
        let lam = 7.3_f64;
        let w = lam.sqrt();
        let (y0, v0) = (0.3, -1.1);
        let (c0, c1, c2) = (0.5, -0.8, 1.7);
        let exact = |t: f64| {
            // Particular: p(t) = c2 t^2 / lam + c1 t / lam + (c0 - 2 c2 / lam) / lam.
            let p = c2 * t * t / lam + c1 * t / lam + (c0 - 2.0 * c2 / lam) / lam;
            let dp = 2.0 * c2 * t / lam + c1 / lam;
            let (a, b) = (y0 - (c0 - 2.0 * c2 / lam) / lam, (v0 - c1 / lam) / w);
            (
                a * (w * t).cos() + b * (w * t).sin() + p,
                -a * w * (w * t).sin() + b * w * (w * t).cos() + dp,
            )
        };
        let mut lambda = Vector6::zeros();
        lambda[0] = lam;
        lambda[1] = -lam;
        let osc = Oscillators {
            lambda,
            to_modal: Matrix6::identity(),
            from_modal: Matrix6::identity(),
        };
        let y = Vector6::from_element(y0);
        let v = Vector6::from_element(v0);
        let c = [
            Vector6::from_element(c0),
            Vector6::from_element(c1),
            Vector6::from_element(c2),
        ];
        for t in [1e-4, 0.3, 0.52, 2.0, 5.0] {
            let (yt, vt) = osc.flow(&y, &v, &c, t);
            let (ye, ve) = exact(t);
            assert_relative_eq!(yt[0], ye, epsilon = 1e-12, max_relative = 1e-11);
            assert_relative_eq!(vt[0], ve, epsilon = 1e-12, max_relative = 1e-11);
            // lambda = 0: a free mass, y0 + v0 t + c0 t^2/2 + c1 t^3/6 + c2 t^4/12.
            let free = y0 + v0 * t + c0 * t * t / 2.0 + c1 * t.powi(3) / 6.0 + c2 * t.powi(4) / 12.0;
            assert_relative_eq!(yt[2], free, epsilon = 1e-12, max_relative = 1e-11);
        }
        // lambda < 0: the hyperbolic flow, checked by the equation itself
        // (central differences of y'(t)).
        let t = 0.8;
        let d = 1e-5;
        let acc = (osc.flow(&y, &v, &c, t + d).1[1] - osc.flow(&y, &v, &c, t - d).1[1]) / (2.0 * d);
        let y1 = osc.flow(&y, &v, &c, t).0[1];
        assert_relative_eq!(acc - lam * y1, c0 + c1 * t + c2 * t * t, max_relative = 1e-7);
    }

    #[test]
    fn the_oscillators_diagonalise_the_stiffness_with_the_mass() {
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).fill_diagonal(213.0);
        let j = Matrix3::new(13.0, 1.0, 0.5, 1.0, 14.0, 0.2, 0.5, 0.2, 27.0);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&j);
        let mut k = Matrix6::from_fn(|i, j| ((i * 7 + j * 3) % 5) as f64 * 100.0 + if i == j { 2e4 } else { 0.0 });
        k[(0, 5)] += 300.0; // an asymmetric part, which is left out
        let osc = Oscillators::new(&k, &m).unwrap();
        let ks = 0.5 * (k + k.transpose());
        let phi = osc.from_modal;
        let ident = phi.transpose() * m * phi;
        let diag = phi.transpose() * ks * phi;
        for i in 0..6 {
            for jj in 0..6 {
                let want = if i == jj { 1.0 } else { 0.0 };
                assert_relative_eq!(ident[(i, jj)], want, epsilon = 1e-12);
                let want = if i == jj { osc.lambda[i] } else { 0.0 };
                assert_relative_eq!(diag[(i, jj)], want, epsilon = 1e-9);
            }
        }
        assert!((osc.to_modal * osc.from_modal - Matrix6::identity()).amax() < 1e-12);
    }

    /// omega = J(theta) theta' against central differences of the rotation.
    #[test]
    fn the_rotation_jacobian_maps_the_rotation_vectors_rate_to_omega() {
        use nalgebra::Rotation3;
        for theta in [Vector3::new(1e-4, -2e-4, 3e-4), Vector3::new(0.3, -0.2, 0.5)] {
            let rate = Vector3::new(0.7, 0.1, -0.4);
            let d = 1e-6;
            let r = |s: f64| Rotation3::new(theta + s * rate).into_inner();
            let rdot = (r(d) - r(-d)) / (2.0 * d);
            let w = rdot * r(0.0).transpose();
            let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
            let (j, djr) = rotation_jacobian(&theta, &rate);
            assert!((j * rate - omega).amax() < 1e-9);
            // d/dt (J(theta + s rate) rate) at s = 0.
            let jr = |s: f64| rotation_jacobian(&(theta + s * rate), &rate).0 * rate;
            let numeric = (jr(d) - jr(-d)) / (2.0 * d);
            assert!((djr - numeric).amax() < 1e-8, "{djr} {numeric}");
        }
    }
}
