//! An orthonormal Krylov basis, grown a block at a time, and its projection.
//!
//! A block of new vectors is orthogonalised against the basis by block
//! classical Gram-Schmidt: one sweep over the basis for the products, one
//! for the update, each taking four basis vectors and all the block's
//! vectors at once. So each basis vector is read twice per block, not twice
//! per new vector: at these sizes the basis streams from the cache, and
//! those reads, not the arithmetic, bound the eigensolver's time. A second
//! pass follows only where the first removed most of a column ("twice is
//! enough"); then the block is orthonormalised within itself.

use nalgebra::DMatrix;
use pulp::Simd;

/// Vectors per block.
pub(crate) const BLOCK: usize = 4;

/// A deterministic pseudo-random sequence in (-1, 1) (xorshift64*).
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let r = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (r >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// An orthonormal basis v of at most `limit` vectors and the projection
/// `h[(i, j)] = v_i . A v_j` of the operator A whose images
/// [`Basis::extend`] was given.
pub(crate) struct Basis<'s> {
    pub(crate) v: Vec<Vec<f64>>,
    pub(crate) h: DMatrix<f64>,
    dim: usize,
    limit: usize,
    noise: Noise,
    /// Vectors to reuse, kept by the caller between calls: a fresh
    /// allocation of a large basis at every call costs more in page faults
    /// than the arithmetic.
    spare: &'s mut Vec<Vec<f64>>,
}

impl Drop for Basis<'_> {
    fn drop(&mut self) {
        self.spare.append(&mut self.v);
    }
}

impl<'s> Basis<'s> {
    /// An empty basis of vectors of length `dim`, with its own random
    /// sequence from `seed`, taking its storage from `spare`.
    pub(crate) fn new(dim: usize, limit: usize, seed: u64, spare: &'s mut Vec<Vec<f64>>) -> Self {
        let start = limit.min(16 * BLOCK);
        Basis {
            v: Vec::with_capacity(limit),
            h: DMatrix::zeros(start, start),
            dim,
            limit,
            noise: Noise(seed),
            spare,
        }
    }

    /// A vector of length `dim` from the spare storage.
    fn blank(&mut self) -> Vec<f64> {
        let mut x = self.spare.pop().unwrap_or_default();
        x.clear();
        x.resize(self.dim, 0.0);
        x
    }

    pub(crate) fn len(&self) -> usize {
        self.v.len()
    }

    /// Appends a pseudo-random vector orthonormal to the basis (none when
    /// three draws all lie in its span or the basis is full).
    pub(crate) fn fresh(&mut self) {
        pulp::Arch::new().dispatch(Fresh(self));
    }

    #[inline(always)]
    fn fresh_here(&mut self) {
        if self.v.len() >= self.limit.min(self.dim) {
            return;
        }
        for _ in 0..3 {
            let mut w = self.blank();
            for x in w.iter_mut() {
                *x = self.noise.next();
            }
            let scale = dot(&w, &w).sqrt();
            let mut coef = vec![0.0; self.v.len()];
            for _ in 0..2 {
                project(&self.v, &w, &mut coef);
                subtract(&self.v, &coef, &mut w);
            }
            let norm = dot(&w, &w).sqrt();
            if norm > 1e-8 * scale {
                w.iter_mut().for_each(|x| *x /= norm);
                self.v.push(w);
                return;
            }
            self.spare.push(w);
        }
    }

    /// Appends `x`, orthonormalised against the basis (nothing where it
    /// lies in its span).
    pub(crate) fn adopt(&mut self, x: &[f64]) {
        let mut w = self.blank();
        w.copy_from_slice(x);
        let scale = dot(&w, &w).sqrt();
        let mut coef = vec![0.0; self.v.len()];
        for _ in 0..2 {
            project(&self.v, &w, &mut coef);
            subtract(&self.v, &coef, &mut w);
        }
        let norm = dot(&w, &w).sqrt();
        if norm > 1e-8 * scale && self.v.len() < self.limit {
            w.iter_mut().for_each(|x| *x /= norm);
            self.v.push(w);
        } else {
            self.spare.push(w);
        }
    }

    /// Takes `w`, the images A v_j of the basis vectors `j0..j0 + w.len()`,
    /// and appends what each adds to the span, orthonormalised, recording
    /// the coefficients in h's columns `j0..`. Where an image adds nothing
    /// (an invariant subspace), a fresh vector takes its place.
    pub(crate) fn extend(&mut self, w: &mut [Vec<f64>], j0: usize) {
        pulp::Arch::new().dispatch(Extend { basis: self, w, j0 });
    }

    #[inline(always)]
    fn extend_here<S: Simd>(&mut self, simd: S, w: &mut [Vec<f64>], j0: usize) {
        let width = w.len();
        let k = self.v.len();
        self.reserve(k + width);
        let before = norms(simd, w);
        // In exact arithmetic an image is orthogonal to all but the last two
        // blocks (Lanczos' recurrence): those first, then the whole basis to
        // remove what rounding left.
        let recent = j0.saturating_sub(BLOCK);
        let mut left = if recent > 0 {
            self.pass(simd, w, recent, k, j0)
        } else {
            before.clone()
        };
        for _ in 0..2 {
            let after = self.pass(simd, w, 0, k, j0);
            let enough = after.iter().zip(&left).all(|(a, b)| *a > 0.5 * b);
            left = after;
            if enough {
                break;
            }
        }
        for (c, col) in w.iter_mut().enumerate() {
            for _ in 0..2 {
                for p in k..self.v.len() {
                    let r = dot_simd(simd, &self.v[p], col);
                    axpy(-r, &self.v[p], col);
                    self.h[(p, j0 + c)] += r;
                }
            }
            let beta = dot_simd(simd, col, col).sqrt();
            if beta > 1e-10 * before[c] && self.v.len() < self.limit {
                let at = self.v.len();
                self.h[(at, j0 + c)] = beta;
                let mut x = self.blank();
                for (x, c) in x.iter_mut().zip(col.iter()) {
                    *x = c / beta;
                }
                self.v.push(x);
            } else {
                self.fresh_here();
            }
        }
    }

    /// Grows h to hold `size` rows and columns.
    fn reserve(&mut self, size: usize) {
        if size > self.h.nrows() {
            let size = (2 * self.h.nrows()).max(size).min(self.limit.max(size));
            self.h.resize_mut(size, size, 0.0);
        }
    }

    /// One Gram-Schmidt pass of `w` against `v[from..k]`, the coefficients
    /// added into h; returns each column's norm left.
    #[inline(always)]
    fn pass<S: Simd>(&mut self, simd: S, w: &mut [Vec<f64>], from: usize, k: usize, j0: usize) -> Vec<f64> {
        let basis = &self.v[from..k];
        let width = w.len();
        let mut coef = vec![0.0; basis.len() * width];
        if let [w0, w1, w2, w3] = w {
            products4(simd, basis, [w0, w1, w2, w3], &mut coef);
            update4(simd, basis, &coef, [w0, w1, w2, w3]);
        } else {
            let mut column = vec![0.0; basis.len()];
            for (c, x) in w.iter_mut().enumerate() {
                project(basis, x, &mut column);
                subtract(basis, &column, x);
                for (i, v) in column.iter().enumerate() {
                    coef[i * width + c] = *v;
                }
            }
        }
        for (i, row) in coef.chunks_exact(width).enumerate() {
            for (c, v) in row.iter().enumerate() {
                self.h[(from + i, j0 + c)] += v;
            }
        }
        norms(simd, w)
    }

    /// The vectors `sum_i y[c][i] v_i` for each coefficient vector `y[c]`
    /// (all of the same length k, over the first k basis vectors).
    pub(crate) fn combine(&self, y: &[Vec<f64>]) -> Vec<Vec<f64>> {
        pulp::Arch::new().dispatch(Combine { basis: self, y })
    }

    #[inline(always)]
    fn combine_here<S: Simd>(&self, simd: S, y: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let mut out = vec![vec![0.0; self.dim]; y.len()];
        for (group, ys) in out.chunks_mut(4).zip(y.chunks(4)) {
            let k = ys[0].len();
            let basis = &self.v[..k];
            let coef: Vec<f64> = (0..k).flat_map(|i| ys.iter().map(move |yc| -yc[i])).collect();
            if let [o0, o1, o2, o3] = group {
                update4(simd, basis, &coef, [o0, o1, o2, o3]);
            } else {
                let width = ys.len();
                for (c, o) in group.iter_mut().enumerate() {
                    let column: Vec<f64> = (0..k).map(|i| coef[i * width + c]).collect();
                    subtract(basis, &column, o);
                }
            }
        }
        out
    }
}

// The basis's sweeps, compiled for the widest vector instructions the
// processor has (pulp inlines `with_simd` and what it calls into a
// function built for them, chosen at run time).

struct Fresh<'a, 's>(&'a mut Basis<'s>);

impl pulp::WithSimd for Fresh<'_, '_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) {
        self.0.fresh_here();
    }
}

struct Extend<'a, 's, 'w> {
    basis: &'a mut Basis<'s>,
    w: &'w mut [Vec<f64>],
    j0: usize,
}

impl pulp::WithSimd for Extend<'_, '_, '_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        self.basis.extend_here(simd, self.w, self.j0);
    }
}

struct Combine<'a, 's> {
    basis: &'a Basis<'s>,
    y: &'a [Vec<f64>],
}

impl pulp::WithSimd for Combine<'_, '_> {
    type Output = Vec<Vec<f64>>;
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Vec<Vec<f64>> {
        self.basis.combine_here(simd, self.y)
    }
}

/// `coef[4 i + c] = v[i] . w[c]`.
#[inline(always)]
fn products4<S: Simd>(simd: S, v: &[Vec<f64>], w: [&mut Vec<f64>; 4], coef: &mut [f64]) {
    let (w0, t0) = S::as_simd_f64s(w[0]);
    let (w1, t1) = S::as_simd_f64s(w[1]);
    let (w2, t2) = S::as_simd_f64s(w[2]);
    let (w3, t3) = S::as_simd_f64s(w[3]);
    for (b, out) in v.iter().zip(coef.chunks_exact_mut(4)) {
        let (bh, bt) = S::as_simd_f64s(b);
        let zero = simd.splat_f64s(0.0);
        let mut s = [zero; 4];
        for ((((x, y0), y1), y2), y3) in bh.iter().zip(w0).zip(w1).zip(w2).zip(w3) {
            s[0] = simd.mul_add_e_f64s(*x, *y0, s[0]);
            s[1] = simd.mul_add_e_f64s(*x, *y1, s[1]);
            s[2] = simd.mul_add_e_f64s(*x, *y2, s[2]);
            s[3] = simd.mul_add_e_f64s(*x, *y3, s[3]);
        }
        for (c, (acc, tail)) in out.iter_mut().zip(s.iter().zip([t0, t1, t2, t3])) {
            let rest: f64 = bt.iter().zip(tail).map(|(x, y)| x * y).sum();
            *c = simd.reduce_sum_f64s(*acc) + rest;
        }
    }
}

/// `w[c] -= sum_i coef[4 i + c] v[i]`, two basis vectors per sweep.
#[inline(always)]
fn update4<S: Simd>(simd: S, v: &[Vec<f64>], coef: &[f64], w: [&mut Vec<f64>; 4]) {
    let [w0, w1, w2, w3] = w;
    let (w0, t0) = S::as_mut_simd_f64s(w0);
    let (w1, t1) = S::as_mut_simd_f64s(w1);
    let (w2, t2) = S::as_mut_simd_f64s(w2);
    let (w3, t3) = S::as_mut_simd_f64s(w3);
    let mut pairs = v.chunks_exact(2).zip(coef.chunks_exact(8));
    for (g, c) in pairs.by_ref() {
        let (b0, r0) = S::as_simd_f64s(&g[0]);
        let (b1, r1) = S::as_simd_f64s(&g[1]);
        let k = [
            simd.splat_f64s(c[0]),
            simd.splat_f64s(c[1]),
            simd.splat_f64s(c[2]),
            simd.splat_f64s(c[3]),
            simd.splat_f64s(c[4]),
            simd.splat_f64s(c[5]),
            simd.splat_f64s(c[6]),
            simd.splat_f64s(c[7]),
        ];
        for (((((x0, x1), y0), y1), y2), y3) in b0
            .iter()
            .zip(b1)
            .zip(w0.iter_mut())
            .zip(w1.iter_mut())
            .zip(w2.iter_mut())
            .zip(w3.iter_mut())
        {
            *y0 = simd.negate_mul_add_e_f64s(k[4], *x1, simd.negate_mul_add_e_f64s(k[0], *x0, *y0));
            *y1 = simd.negate_mul_add_e_f64s(k[5], *x1, simd.negate_mul_add_e_f64s(k[1], *x0, *y1));
            *y2 = simd.negate_mul_add_e_f64s(k[6], *x1, simd.negate_mul_add_e_f64s(k[2], *x0, *y2));
            *y3 = simd.negate_mul_add_e_f64s(k[7], *x1, simd.negate_mul_add_e_f64s(k[3], *x0, *y3));
        }
        for (i, tail) in [&mut *t0, &mut *t1, &mut *t2, &mut *t3].into_iter().enumerate() {
            for ((y, x0), x1) in tail.iter_mut().zip(r0).zip(r1) {
                *y -= c[i] * x0 + c[4 + i] * x1;
            }
        }
    }
    let done = v.len() - v.len() % 2;
    for (b, c) in v[done..].iter().zip(coef[4 * done..].chunks_exact(4)) {
        let (bh, bt) = S::as_simd_f64s(b);
        let k = [
            simd.splat_f64s(c[0]),
            simd.splat_f64s(c[1]),
            simd.splat_f64s(c[2]),
            simd.splat_f64s(c[3]),
        ];
        for ((((x, y0), y1), y2), y3) in bh
            .iter()
            .zip(w0.iter_mut())
            .zip(w1.iter_mut())
            .zip(w2.iter_mut())
            .zip(w3.iter_mut())
        {
            *y0 = simd.negate_mul_add_e_f64s(k[0], *x, *y0);
            *y1 = simd.negate_mul_add_e_f64s(k[1], *x, *y1);
            *y2 = simd.negate_mul_add_e_f64s(k[2], *x, *y2);
            *y3 = simd.negate_mul_add_e_f64s(k[3], *x, *y3);
        }
        for (i, tail) in [&mut *t0, &mut *t1, &mut *t2, &mut *t3].into_iter().enumerate() {
            for (y, x) in tail.iter_mut().zip(bt) {
                *y -= c[i] * x;
            }
        }
    }
}

/// Each vector's norm. (A closure here would be compiled apart from the
/// vector instructions `simd` stands for.)
#[inline(always)]
fn norms<S: Simd>(simd: S, w: &[Vec<f64>]) -> Vec<f64> {
    let mut out = Vec::with_capacity(w.len());
    for x in w {
        out.push(dot_simd(simd, x, x).sqrt());
    }
    out
}

/// The dot product in vector registers.
#[inline(always)]
fn dot_simd<S: Simd>(simd: S, a: &[f64], b: &[f64]) -> f64 {
    let (ah, at) = S::as_simd_f64s(a);
    let (bh, bt) = S::as_simd_f64s(b);
    let mut s = simd.splat_f64s(0.0);
    for (x, y) in ah.iter().zip(bh) {
        s = simd.mul_add_e_f64s(*x, *y, s);
    }
    let rest: f64 = at.iter().zip(bt).map(|(x, y)| x * y).sum();
    simd.reduce_sum_f64s(s) + rest
}

/// `coef[i] = v[i] . w`, four basis vectors per sweep over `w`.
#[inline(always)]
fn project(v: &[Vec<f64>], w: &[f64], coef: &mut [f64]) {
    let n = w.len();
    let body = n - n % 4;
    let mut groups = v.chunks_exact(4);
    let mut at = 0;
    for g in groups.by_ref() {
        let (b0, b1, b2, b3) = (&g[0][..n], &g[1][..n], &g[2][..n], &g[3][..n]);
        let mut s = [[0.0; 4]; 4];
        let lanes = w
            .chunks_exact(4)
            .zip(b0.chunks_exact(4))
            .zip(b1.chunks_exact(4))
            .zip(b2.chunks_exact(4))
            .zip(b3.chunks_exact(4));
        for ((((x, y0), y1), y2), y3) in lanes {
            for l in 0..4 {
                s[0][l] += y0[l] * x[l];
                s[1][l] += y1[l] * x[l];
                s[2][l] += y2[l] * x[l];
                s[3][l] += y3[l] * x[l];
            }
        }
        for (c, (acc, b)) in coef[at..at + 4].iter_mut().zip(s.iter().zip([b0, b1, b2, b3])) {
            let tail: f64 = (body..n).map(|e| w[e] * b[e]).sum();
            *c = (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail;
        }
        at += 4;
    }
    for (c, b) in coef[at..].iter_mut().zip(groups.remainder()) {
        *c = dot(b, w);
    }
}

/// `w -= sum_i coef[i] v[i]`, four basis vectors per sweep over `w`.
#[inline(always)]
fn subtract(v: &[Vec<f64>], coef: &[f64], w: &mut [f64]) {
    let mut groups = v.chunks_exact(4);
    let mut at = 0;
    for g in groups.by_ref() {
        let (c0, c1, c2, c3) = (coef[at], coef[at + 1], coef[at + 2], coef[at + 3]);
        for ((((x, b0), b1), b2), b3) in w.iter_mut().zip(&g[0]).zip(&g[1]).zip(&g[2]).zip(&g[3]) {
            *x -= c0 * b0 + c1 * b1 + c2 * b2 + c3 * b3;
        }
        at += 4;
    }
    for (c, b) in coef[at..].iter().zip(groups.remainder()) {
        axpy(-c, b, w);
    }
}

/// `w += a x`.
#[inline(always)]
fn axpy(a: f64, x: &[f64], w: &mut [f64]) {
    for (w, x) in w.iter_mut().zip(x) {
        *w += a * x;
    }
}

/// The dot product, in four sums the compiler can keep in vector registers.
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut s = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca.remainder().iter().zip(cb.remainder()).map(|(x, y)| x * y).sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            s[k] += x[k] * y[k];
        }
    }
    (s[0] + s[1]) + (s[2] + s[3]) + tail
}
