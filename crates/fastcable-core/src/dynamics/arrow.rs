//! The symmetric matrices of a platform on lumped cables: an "arrowhead"
//! of block-tridiagonal chains. Each cable's interior nodes form a chain of
//! 3x3 blocks that couples to the platform's six coordinates through its
//! first node only, so factoring, solving and counting eigenvalues cost
//! O(m N) small-block operations, not O((m N)^3).
//!
//! Vector layout: the platform's six coordinates (when there is a
//! platform), then each chain's nodes in order, three coordinates each,
//! node 0 next to the platform.

use nalgebra::{DMatrix, Matrix3, Matrix3x6, Matrix6, Vector3, Vector6};

use crate::error::{CableError, Result};

/// One cable's interior nodes: K's diagonal and upper blocks, its coupling to
/// the platform and the nodes' masses.
#[derive(Debug, Clone, Default)]
pub(crate) struct Chain {
    /// K_kk, k = 0..n.
    pub(crate) diag: Vec<Matrix3<f64>>,
    /// K_{k, k+1}, k = 0..n-1.
    pub(crate) upper: Vec<Matrix3<f64>>,
    /// K between node 0 and the platform's coordinates.
    pub(crate) hub: Matrix3x6<f64>,
    /// Each node's mass (kg).
    pub(crate) mass: Vec<f64>,
}

impl Chain {
    pub(crate) fn len(&self) -> usize {
        self.diag.len()
    }
}

/// A platform on chains: stiffness K and mass M of the same structure.
#[derive(Debug, Clone, Default)]
pub(crate) struct Arrow {
    /// The platform's K and M blocks (6x6), or `None` for chains alone.
    pub(crate) hub: Option<(Matrix6<f64>, Matrix6<f64>)>,
    pub(crate) chains: Vec<Chain>,
}

/// Which matrix of the pencil to apply.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Which {
    Stiffness,
    Mass,
}

fn v3(x: &[f64], at: usize) -> Vector3<f64> {
    Vector3::new(x[at], x[at + 1], x[at + 2])
}

fn put3(x: &mut [f64], at: usize, v: &Vector3<f64>) {
    x[at..at + 3].copy_from_slice(v.as_slice());
}

impl Arrow {
    /// Coordinates before the first chain's nodes.
    pub(crate) fn hub_dim(&self) -> usize {
        if self.hub.is_some() {
            6
        } else {
            0
        }
    }

    /// Where each chain's nodes start in a vector.
    pub(crate) fn offsets(&self) -> impl Iterator<Item = usize> + '_ {
        self.chains.iter().scan(self.hub_dim(), |at, c| {
            let here = *at;
            *at += 3 * c.len();
            Some(here)
        })
    }

    /// The number of coordinates.
    pub(crate) fn dim(&self) -> usize {
        self.hub_dim() + self.chains.iter().map(|c| 3 * c.len()).sum::<usize>()
    }

    /// `out = K x` or `out = M x`.
    pub(crate) fn apply(&self, which: Which, x: &[f64], out: &mut [f64]) {
        let xh = if self.hub.is_some() {
            Vector6::from_column_slice(&x[..6])
        } else {
            Vector6::zeros()
        };
        let mut oh = match (&self.hub, which) {
            (Some((k, _)), Which::Stiffness) => k * xh,
            (Some((_, m)), Which::Mass) => m * xh,
            (None, _) => Vector6::zeros(),
        };
        for (c, at) in self.chains.iter().zip(self.offsets()) {
            let n = c.len();
            for k in 0..n {
                let xk = v3(x, at + 3 * k);
                let y = match which {
                    Which::Mass => xk * c.mass[k],
                    Which::Stiffness => {
                        let mut y = c.diag[k] * xk;
                        if k + 1 < n {
                            y += c.upper[k] * v3(x, at + 3 * k + 3);
                        }
                        if k > 0 {
                            y += c.upper[k - 1].tr_mul(&v3(x, at + 3 * k - 3));
                        }
                        if k == 0 && self.hub.is_some() {
                            y += c.hub * xh;
                            oh += c.hub.tr_mul(&xk);
                        }
                        y
                    }
                };
                put3(out, at + 3 * k, &y);
            }
        }
        if self.hub.is_some() {
            out[..6].copy_from_slice(oh.as_slice());
        }
    }

    /// `out += M x`.
    pub(crate) fn add_mass_times(&self, x: &[f64], out: &mut [f64]) {
        if let Some((_, m)) = &self.hub {
            let y = m * Vector6::from_column_slice(&x[..6]);
            for (o, v) in out[..6].iter_mut().zip(y.iter()) {
                *o += v;
            }
        }
        let mut at = self.hub_dim();
        for c in &self.chains {
            let n = 3 * c.len();
            let (xs, os) = (&x[at..at + n], &mut out[at..at + n]);
            for ((o3, x3), &m) in os.chunks_exact_mut(3).zip(xs.chunks_exact(3)).zip(&c.mass) {
                for (o, v) in o3.iter_mut().zip(x3) {
                    *o += m * v;
                }
            }
            at += n;
        }
    }

    /// x^T M x.
    pub(crate) fn mass_norm(&self, x: &[f64]) -> f64 {
        let mut sum = match &self.hub {
            Some((_, m)) => {
                let xh = Vector6::from_column_slice(&x[..6]);
                xh.dot(&(m * xh))
            }
            None => 0.0,
        };
        let mut at = self.hub_dim();
        for c in &self.chains {
            let n = 3 * c.len();
            for (x3, &m) in x[at..at + n].chunks_exact(3).zip(&c.mass) {
                sum += m * (x3[0] * x3[0] + x3[1] * x3[1] + x3[2] * x3[2]);
            }
            at += n;
        }
        sum
    }

    /// K and M as dense matrices (for small systems and for tests).
    pub(crate) fn dense(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = self.dim();
        let mut k = DMatrix::zeros(n, n);
        let mut m = DMatrix::zeros(n, n);
        let mut e = vec![0.0; n];
        let mut col = vec![0.0; n];
        for j in 0..n {
            e[j] = 1.0;
            self.apply(Which::Stiffness, &e, &mut col);
            k.column_mut(j).copy_from_slice(&col);
            self.apply(Which::Mass, &e, &mut col);
            m.column_mut(j).copy_from_slice(&col);
            e[j] = 0.0;
        }
        (k, m)
    }

    /// Writes into `out` the congruent pencil with M = I: coordinates
    /// y = L^T x with M = L L^T (each node's sqrt(mass), the platform's 6x6
    /// Cholesky factor). Its K keeps the arrowhead structure and its
    /// eigenvalues are the same; a Lanczos basis in it needs no mass
    /// products and Euclidean dot products.
    ///
    /// # Errors
    /// [`CableError::Singular`] when a node's mass is not positive or the
    /// platform's mass matrix is not positive definite.
    pub(crate) fn standardise_into(&self, out: &mut Arrow) -> Result<Scaling> {
        let singular = || CableError::Singular {
            what: "the mass matrix",
        };
        let linv = match &self.hub {
            Some((k, m)) => {
                let l = m.cholesky().ok_or_else(singular)?.l();
                let linv = l.try_inverse().ok_or_else(singular)?;
                out.hub = Some((linv * k * linv.transpose(), Matrix6::identity()));
                Some(linv)
            }
            None => {
                out.hub = None;
                None
            }
        };
        out.chains.resize_with(self.chains.len(), Chain::default);
        let mut nodes = Vec::with_capacity(self.dim() / 3);
        for (c, o) in self.chains.iter().zip(out.chains.iter_mut()) {
            if c.mass.iter().any(|&m| m.is_nan() || m <= 0.0) {
                return Err(singular());
            }
            let at = nodes.len();
            nodes.extend(c.mass.iter().map(|m| 1.0 / m.sqrt()));
            let s = &nodes[at..];
            o.diag.clear();
            o.diag.extend(c.diag.iter().zip(s).map(|(d, si)| d * (si * si)));
            o.upper.clear();
            o.upper
                .extend(c.upper.iter().enumerate().map(|(k, u)| u * (s[k] * s[k + 1])));
            o.hub = match &linv {
                Some(linv) => c.hub * linv.transpose() * s[0],
                None => c.hub,
            };
            o.mass.clear();
            o.mass.resize(s.len(), 1.0);
        }
        Ok(Scaling {
            hub: linv.map(|l| l.transpose()),
            nodes,
        })
    }

    /// The block factorisation of K - sigma M, with the number of its
    /// negative eigenvalues (Sylvester's law of inertia: the number of
    /// eigenvalues of the pencil below sigma).
    ///
    /// # Errors
    /// [`CableError::Singular`] where a pivot block is singular.
    pub(crate) fn factor(&self, sigma: f64, out: &mut Factor) -> Result<()> {
        self.factor_counting(sigma, true, out)
    }

    /// [`Arrow::factor`] without the count of negative eigenvalues (left 0).
    pub(crate) fn factor_only(&self, sigma: f64, out: &mut Factor) -> Result<()> {
        self.factor_counting(sigma, false, out)
    }

    fn factor_counting(&self, sigma: f64, count: bool, out: &mut Factor) -> Result<()> {
        out.negatives = 0;
        out.inverses.resize(self.chains.len(), Vec::new());
        out.gains.resize(self.chains.len(), Vec::new());
        out.hub_gains.resize(self.chains.len(), Matrix3x6::zeros());
        let mut schur = match &self.hub {
            Some((k, m)) => k - m * sigma,
            None => Matrix6::zeros(),
        };
        let chains = self
            .chains
            .iter()
            .zip(out.inverses.iter_mut())
            .zip(out.gains.iter_mut());
        for (((c, inv), gain), hub_gain) in chains.zip(out.hub_gains.iter_mut()) {
            let n = c.len();
            inv.resize(n, Matrix3::zeros());
            gain.resize(n - 1, Matrix3::zeros());
            let mut d = c.diag[n - 1] - Matrix3::identity() * (sigma * c.mass[n - 1]);
            for k in (0..n).rev() {
                if k + 1 < n {
                    let u = &c.upper[k];
                    gain[k] = u * inv[k + 1];
                    d = c.diag[k] - Matrix3::identity() * (sigma * c.mass[k]) - gain[k] * u.transpose();
                }
                if count {
                    out.negatives += negatives3(&d);
                }
                inv[k] = d.try_inverse().ok_or(CableError::Singular {
                    what: "a cable's block of K - sigma M",
                })?;
            }
            if self.hub.is_some() {
                *hub_gain = inv[0] * c.hub;
                schur -= c.hub.transpose() * *hub_gain;
            }
        }
        if self.hub.is_some() {
            let sym = (schur + schur.transpose()) * 0.5;
            if count {
                out.negatives += sym.symmetric_eigenvalues().iter().filter(|&&v| v < 0.0).count();
            }
            out.schur = sym.try_inverse().ok_or(CableError::Singular {
                what: "the platform's block of K - sigma M",
            })?;
        }
        Ok(())
    }

    /// Solves (K - sigma M) x = b in place for the platform alone (no
    /// chains), K - sigma M symmetrised as [`Arrow::factor_only`] takes it:
    /// by Cholesky where it is positive definite, else by LU. For a tangent
    /// that serves one solve (the quasi-static Newton takes a fresh one at
    /// every iteration), this is a fraction of forming its inverse.
    ///
    /// # Errors
    /// [`CableError::Singular`] where it is singular or there is no
    /// platform.
    pub(crate) fn solve_hub(&self, sigma: f64, b: &mut [f64]) -> Result<()> {
        let singular = CableError::Singular {
            what: "the platform's block of K - sigma M",
        };
        let Some((k, m)) = &self.hub else {
            return Err(singular);
        };
        let schur = k - m * sigma;
        let sym = (schur + schur.transpose()) * 0.5;
        let rhs = Vector6::from_column_slice(&b[..6]);
        let x = match sym.cholesky() {
            Some(c) => c.solve(&rhs),
            None => sym.lu().solve(&rhs).ok_or(singular)?,
        };
        b[..6].copy_from_slice(x.as_slice());
        Ok(())
    }

    /// Solves (K - sigma M) x = b in place with `f` = [`Arrow::factor`]'s.
    ///
    /// Each sweep along a chain is a chain of dependent 3x3 products; the
    /// chains are independent, so the sweeps take them two at a time, node
    /// by node, and the processor overlaps their latencies.
    pub(crate) fn solve(&self, f: &Factor, b: &mut [f64]) {
        let hub = self.hub.is_some();
        let (head, mut rest) = b.split_at_mut(self.hub_dim());
        let mut parts: Vec<&mut [f64]> = Vec::with_capacity(self.chains.len());
        for c in &self.chains {
            let (part, tail) = std::mem::take(&mut rest).split_at_mut(3 * c.len());
            parts.push(part);
            rest = tail;
        }
        // Eliminate each chain from its fixed end towards the platform:
        // y_k = b_k - G_k y_(k+1); each chain's y_0 is left in `first`.
        let mut first = vec![Vector3::zeros(); parts.len()];
        in_pairs(
            &mut parts,
            &f.gains,
            &mut first,
            |part, gain| {
                let (inner, last) = part.split_at_mut(part.len() - 3);
                let y = Vector3::from_column_slice(last);
                (y, inner.chunks_exact_mut(3).rev().zip(gain.iter().rev()))
            },
            |y, (bk, g)| {
                *y = Vector3::new(bk[0], bk[1], bk[2]) - g * *y;
                bk.copy_from_slice(y.as_slice());
            },
        );
        let xh = if hub {
            let mut rh = Vector6::from_column_slice(&head[..6]);
            for (hub_gain, y0) in f.hub_gains.iter().zip(&first) {
                rh -= hub_gain.tr_mul(y0);
            }
            let xh = f.schur * rh;
            head[..6].copy_from_slice(xh.as_slice());
            xh
        } else {
            Vector6::zeros()
        };
        // x_k = D_k^-1 y_k - G_{k-1}^T x_{k-1}, as D_k^-1 U_{k-1}^T = G_{k-1}^T.
        let starts: Vec<_> = f
            .inverses
            .iter()
            .zip(&f.gains)
            .zip(&f.hub_gains)
            .map(|((inv, gain), hub_gain)| (inv, gain, hub_gain))
            .collect();
        in_pairs(
            &mut parts,
            &starts,
            &mut first,
            |part, (inv, gain, hub_gain)| {
                let (b0, others) = part.split_at_mut(3);
                let mut x = inv[0] * Vector3::from_column_slice(b0);
                if hub {
                    x -= *hub_gain * xh;
                }
                b0.copy_from_slice(x.as_slice());
                (x, others.chunks_exact_mut(3).zip(&inv[1..]).zip(gain.iter()))
            },
            |x, ((bk, d), g)| {
                *x = d * Vector3::new(bk[0], bk[1], bk[2]) - g.tr_mul(x);
                bk.copy_from_slice(x.as_slice());
            },
        );
    }
}

/// Runs one sweep over every chain, two chains at a time in lockstep where
/// they have as many nodes: `start` gives a chain's carried value and its
/// nodes' iterator, `step` takes one node. Each chain's carried value at
/// the end goes into `carried`.
fn in_pairs<'a, D: 'a, I, T>(
    parts: &'a mut [&mut [f64]],
    data: &'a [D],
    carried: &mut [Vector3<f64>],
    start: impl Fn(&'a mut [f64], &'a D) -> (Vector3<f64>, I),
    step: impl Fn(&mut Vector3<f64>, T),
) where
    I: Iterator<Item = T> + ExactSizeIterator,
{
    let mut chains = parts.iter_mut().zip(data).zip(carried.iter_mut());
    while let Some(((pa, da), ca)) = chains.next() {
        let (mut ya, ia) = start(pa, da);
        match chains.next() {
            Some(((pb, db), cb)) => {
                let (mut yb, ib) = start(pb, db);
                if ia.len() == ib.len() {
                    for (na, nb) in ia.zip(ib) {
                        step(&mut ya, na);
                        step(&mut yb, nb);
                    }
                } else {
                    ia.for_each(|n| step(&mut ya, n));
                    ib.for_each(|n| step(&mut yb, n));
                }
                *cb = yb;
            }
            None => ia.for_each(|n| step(&mut ya, n)),
        }
        *ca = ya;
    }
}

/// The map x = L^-T y back from [`Arrow::standardised`]'s coordinates.
#[derive(Debug, Clone)]
pub(crate) struct Scaling {
    /// L^-T of the platform's mass matrix.
    hub: Option<Matrix6<f64>>,
    /// 1 / sqrt(mass) of each node, in vector order.
    nodes: Vec<f64>,
}

impl Scaling {
    /// `y` (standardised coordinates) to x in place.
    pub(crate) fn restore(&self, y: &mut [f64]) {
        let at = match &self.hub {
            Some(lt) => {
                let x = lt * Vector6::from_column_slice(&y[..6]);
                y[..6].copy_from_slice(x.as_slice());
                6
            }
            None => 0,
        };
        for (node, s) in y[at..].chunks_exact_mut(3).zip(&self.nodes) {
            node.iter_mut().for_each(|v| *v *= s);
        }
    }
}

/// A factorisation of K - sigma M: each chain eliminated from its fixed end,
/// D_k = K_kk - sigma m_k - G_k U_k^T with the gains G_k = U_k D_(k+1)^-1,
/// then the platform's Schur complement.
#[derive(Debug, Clone, Default)]
pub(crate) struct Factor {
    /// D_k^-1 of each chain's nodes.
    inverses: Vec<Vec<Matrix3<f64>>>,
    /// G_k, k = 0..n-1.
    gains: Vec<Vec<Matrix3<f64>>>,
    /// D_0^-1 times the chain's coupling to the platform.
    hub_gains: Vec<Matrix3x6<f64>>,
    schur: Matrix6<f64>,
    /// The number of negative eigenvalues of K - sigma M.
    pub(crate) negatives: usize,
}

/// The number of negative eigenvalues of a symmetric 3x3 matrix: the sign
/// changes along its leading principal minors (Jacobi's rule).
fn negatives3(a: &Matrix3<f64>) -> usize {
    let d1 = a[(0, 0)];
    let d2 = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)];
    let d3 = a.determinant();
    if d1 == 0.0 || d2 == 0.0 {
        return a.symmetric_eigenvalues().iter().filter(|&&v| v < 0.0).count();
    }
    [1.0, d1, d2, d3]
        .windows(2)
        .filter(|p| (p[0] < 0.0) != (p[1] < 0.0))
        .count()
}
