//! The lowest eigenpairs of the pencil K phi = lambda M phi of an [`Arrow`]
//! (K, M symmetric positive definite).
//!
//! Shift-invert block Lanczos on the congruent pencil with M = I
//! ([`Arrow::standardised`]): the Krylov space of K^-1 from a block of
//! pseudo-random vectors, orthonormal with full reorthogonalisation (classical
//! Gram-Schmidt, twice where needed), and Rayleigh-Ritz on its projection.
//! The largest eigenvalues 1/lambda of K^-1 are the lowest modes, well
//! separated from the cables' axial modes, so a space of a few times the
//! wanted count converges them. A single Krylov vector cannot find more
//! copies of an eigenvalue than the block holds, so the answer is
//! certified: Sylvester's law of inertia on K - sigma M, with sigma in a gap
//! above the last mode reported, must count exactly the modes found, or the
//! space grows from new vectors. Small systems are solved densely.

use nalgebra::{DMatrix, SymmetricEigen};

use super::arrow::{Arrow, Factor, Which};
use super::krylov::{dot, Basis, BLOCK};
use super::projection::Projection;
use crate::error::{CableError, Result};

/// Eigenpairs, ascending, the vectors M-orthonormal (columns).
#[derive(Debug, Clone)]
pub(crate) struct Eigenpairs {
    pub(crate) values: Vec<f64>,
    pub(crate) vectors: DMatrix<f64>,
}

/// Systems this small go to the dense solver.
const DENSE_BELOW: usize = 60;
/// A Ritz pair is converged when its residual |K^-1 phi - theta phi| is
/// below this times theta.
const RESIDUAL: f64 = 1e-8;
/// The shift, as a fraction of the pilot's estimate of the lowest
/// eigenvalue (an upper bound, here about 20% high).
const SHIFT: f64 = 0.7;

/// The eigensolver's storage, kept by the caller between calls (in
/// [`crate::Data`]): allocated afresh at every call, it costs more in page
/// faults than the arithmetic.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    vectors: Vec<Vec<f64>>,
    images: Vec<Vec<f64>>,
    factors: [Factor; 2],
    standard: Arrow,
}

/// The `n` lowest eigenpairs of `given`'s pencil.
///
/// # Errors
/// [`CableError::Unstable`] when K is not positive definite (the
/// equilibrium is not stable); [`CableError::NotConverged`] when the
/// Krylov space fills the whole system without a certificate.
pub(crate) fn lowest(given: &Arrow, n: usize, scratch: &mut Scratch) -> Result<Eigenpairs> {
    let dim = given.dim();
    let Scratch {
        vectors,
        images,
        factors: [factor, spare],
        standard: a,
    } = scratch;
    if dim < DENSE_BELOW {
        stable(given, factor)?;
        return dense(given, n);
    }
    let scaling = given.standardise_into(a)?;
    let (sigma, start) = shift(a, factor, spare, vectors, images)?;
    let max_dim = dim.min(20 * n + 16 * BLOCK);
    let mut basis = Basis::new(dim, max_dim + BLOCK, 0x9E37_79B9_7F4A_7C15, vectors);
    for x in &start {
        basis.adopt(x);
    }
    while basis.len() < BLOCK {
        basis.fresh();
    }
    let mut expanded = 0;
    // Rayleigh-Ritz from a space of three times the modes wanted, then at
    // every twelfth more: each costs a tridiagonalisation of the projection.
    let mut check = (3 * n).max(2 * BLOCK);
    let mut previous: Vec<f64> = Vec::new();
    while expanded < max_dim {
        let stop = basis.len();
        // The images (K - sigma)^-1 v_j of the last block (M = I).
        images.resize_with(stop - expanded, Vec::new);
        for (w, v) in images.iter_mut().zip(&basis.v[expanded..stop]) {
            w.clone_from(v);
            a.solve(factor, w);
        }
        basis.extend(images, expanded);
        expanded = stop;
        if expanded >= check || basis.len() == expanded {
            check = expanded + (expanded / 12).max(BLOCK);
            let mut p = Projection::new(&basis.h.view((0, 0), (expanded, expanded)).into_owned());
            if settled(&mut p, n, &mut previous) {
                if let Some(mut pairs) = ritz(a, &basis, &mut p, n, sigma, spare)? {
                    for phi in pairs.vectors.as_mut_slice().chunks_exact_mut(dim) {
                        scaling.restore(phi);
                    }
                    return Ok(pairs);
                }
            }
        }
        if basis.len() == expanded {
            break;
        }
    }
    Err(CableError::NotConverged {
        iterations: expanded as u32,
        residual: f64::NAN,
    })
}

/// A shift sigma below the lowest eigenvalue, with the factorisation of
/// K - sigma (M = I) left in `factor`. The shift brings the wanted
/// eigenvalues' images 1 / (lambda - sigma) apart from the rest, so fewer
/// Krylov vectors converge them; where the estimate overshoots, Sylvester's
/// count says so and the shift falls back to zero.
fn shift(
    a: &Arrow,
    factor: &mut Factor,
    spare: &mut Factor,
    vectors: &mut Vec<Vec<f64>>,
    images: &mut Vec<Vec<f64>>,
) -> Result<(f64, Vec<Vec<f64>>)> {
    stable(a, factor)?;
    let (lowest, start) = pilot(a, factor, vectors, images);
    let sigma = SHIFT * lowest;
    if sigma > 0.0 && a.factor(sigma, spare).is_ok() && spare.negatives == 0 {
        std::mem::swap(factor, spare);
        Ok((sigma, start))
    } else {
        Ok((0.0, start))
    }
}

/// An estimate of the lowest eigenvalue from two block steps of Lanczos
/// with `factor` (of K): the inverse of the largest Ritz value, an upper
/// bound.
fn pilot(a: &Arrow, factor: &Factor, vectors: &mut Vec<Vec<f64>>, images: &mut Vec<Vec<f64>>) -> (f64, Vec<Vec<f64>>) {
    let mut basis = Basis::new(a.dim(), 3 * BLOCK, 0x2545_F491_4F6C_DD1D, vectors);
    for _ in 0..BLOCK {
        basis.fresh();
    }
    let mut expanded = 0;
    for _ in 0..2 {
        let stop = basis.len();
        images.resize_with(stop - expanded, Vec::new);
        for (w, v) in images.iter_mut().zip(&basis.v[expanded..stop]) {
            w.clone_from(v);
            a.solve(factor, w);
        }
        basis.extend(images, expanded);
        expanded = stop;
    }
    let t = basis.h.view((0, 0), (expanded, expanded));
    let eig = SymmetricEigen::new((t + t.transpose()) * 0.5);
    let mut order: Vec<usize> = (0..expanded).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
    let y: Vec<Vec<f64>> = order[..BLOCK.min(expanded)]
        .iter()
        .map(|&i| eig.eigenvectors.column(i).iter().copied().collect())
        .collect();
    let start = basis.combine(&y);
    let theta = order.first().map_or(0.0, |&i| eig.eigenvalues[i]);
    (if theta > 0.0 { 1.0 / theta } else { 0.0 }, start)
}

/// The factorisation of K, which must be positive definite, into `factor`.
fn stable(a: &Arrow, factor: &mut Factor) -> Result<()> {
    a.factor(0.0, factor)?;
    if factor.negatives > 0 {
        return Err(CableError::Unstable {
            iterations: 0,
            residual: factor.negatives as f64,
        });
    }
    Ok(())
}

/// Whether the `n` largest eigenvalues of the projection moved by less
/// than 1e-10 (relative) since the last call, which `previous` remembers.
fn settled(p: &mut Projection, n: usize, previous: &mut Vec<f64>) -> bool {
    if p.len() < n {
        return false;
    }
    let values: Vec<f64> = (0..n).map(|j| p.value(j)).collect();
    let still = previous.len() == values.len()
        && values
            .iter()
            .zip(previous.iter())
            .all(|(a, b)| (a - b).abs() <= 1e-10 * a.abs());
    *previous = values;
    still
}

/// Rayleigh-Ritz on the first `k` vectors of the basis of (K - sigma)^-1
/// (M = I), whose projection is `p`: the `n` lowest pairs when they are
/// converged and certified, else `None`.
fn ritz(
    a: &Arrow,
    basis: &Basis<'_>,
    p: &mut Projection,
    n: usize,
    sigma: f64,
    count: &mut Factor,
) -> Result<Option<Eigenpairs>> {
    let k = p.len();
    if k < n {
        return Ok(None);
    }
    // theta = 1 / (lambda - sigma), largest first.
    let tail = basis.h.view((k, 0), (basis.len() - k, k));
    let converged = |p: &mut Projection, j: usize| {
        let theta = p.value(j);
        let r = (tail * p.vector(j)).norm();
        theta > 0.0 && r <= RESIDUAL * theta
    };
    if !(0..n).all(|j| converged(p, j)) {
        return Ok(None);
    }
    // The certificate's cut: after the first converged Ritz value (n-th on)
    // with a clear gap to the next one.
    let mut last = n - 1;
    loop {
        if last + 1 >= k || !converged(p, last + 1) {
            break;
        }
        let (here, next) = (sigma + 1.0 / p.value(last), sigma + 1.0 / p.value(last + 1));
        if next >= here * (1.0 + 1e-6) {
            break;
        }
        last += 1;
    }
    let lambda = |p: &mut Projection, j: usize| sigma + 1.0 / p.value(j);
    let here = lambda(p, last);
    let next = if last + 1 < k {
        lambda(p, last + 1)
    } else {
        f64::INFINITY
    };
    if next < here * (1.0 + 1e-6) {
        return Ok(None);
    }
    let cut = here * (1.0 + 1e-7) + (next - here).min(here) * 1e-3;
    a.factor(cut, count)?;
    if count.negatives > last + 1 {
        return Ok(None);
    }
    let dim = a.dim();
    let y: Vec<Vec<f64>> = (0..n).map(|j| p.vector(j).iter().copied().collect()).collect();
    let phis = basis.combine(&y);
    let mut vectors = DMatrix::zeros(dim, n);
    let mut values = Vec::with_capacity(n);
    let mut kphi = vec![0.0; dim];
    for (column, phi) in vectors.as_mut_slice().chunks_exact_mut(dim).zip(&phis) {
        column.copy_from_slice(phi);
        // The Rayleigh quotient with K itself: its error is the square of
        // the vector's, free of the factorisation's rounding in theta.
        a.apply(Which::Stiffness, phi, &mut kphi);
        values.push(dot(phi, &kphi) / dot(phi, phi));
    }
    Ok(Some(Eigenpairs { values, vectors }))
}

/// The dense generalised eigensolver: M = L L^T, eig(L^-1 K L^-T).
pub(crate) fn dense(a: &Arrow, n: usize) -> Result<Eigenpairs> {
    let (k, m) = a.dense();
    let dim = a.dim();
    let l = m.cholesky().ok_or(CableError::Singular {
        what: "the mass matrix",
    })?;
    let linv = l.l().try_inverse().ok_or(CableError::Singular {
        what: "the mass matrix",
    })?;
    let s = &linv * k * linv.transpose();
    let s = (&s + s.transpose()) * 0.5;
    let eig = SymmetricEigen::new(s);
    let phi = linv.transpose() * &eig.eigenvectors;
    let mut keep: Vec<usize> = (0..dim).collect();
    keep.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    keep.truncate(n);
    let vectors = DMatrix::from_fn(dim, keep.len(), |r, c| phi[(r, keep[c])]);
    let values = keep.iter().map(|&i| eig.eigenvalues[i]).collect();
    Ok(Eigenpairs { values, vectors })
}
