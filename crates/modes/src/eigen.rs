//! The smallest nonzero eigenvalues of `K phi = lambda M phi`, `M` the
//! free-surface mass (nonzero on the surface dofs only), by shift-invert
//! Lanczos on the surface.
//!
//! With `A = K + sigma M` (symmetric positive definite for `sigma > 0`:
//! `K`'s only null vector, the constant, has `M`-norm the surface area),
//! the surface block of `A^-1 M`, `T u = (A^-1 M u)_S`, is self-adjoint in
//! the inner product of `M_SS` and has the eigenvalues
//! `mu = 1 / (lambda + sigma)`: the smallest `lambda` are its largest
//! `mu`, which Lanczos finds first. Each step is one solve with the sparse
//! Cholesky factor of `A` (faer, with its fill-reducing ordering); the
//! Lanczos basis is reorthogonalised fully (twice), and the constant mode
//! (`lambda = 0`) is projected out of every vector. The interior dofs never
//! enter the basis: this is the Schur-complement (surface) problem without
//! forming its dense matrix.

use crate::assemble::Triplets;
use crate::error::{ModesError, Result};
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Side};

/// Converged eigenpairs.
pub struct Eigen {
    /// Eigenvalues `lambda = omega^2 / g` (1/m), increasing.
    pub values: Vec<f64>,
    /// Eigenvectors on the surface dofs, `M`-normalised.
    pub vectors: Vec<Vec<f64>>,
    /// Lanczos residual `|| T u - mu u ||_M / mu` of each.
    pub residuals: Vec<f64>,
    /// Lanczos steps taken.
    pub steps: usize,
}

/// The surface mass as rows of `(surface index, value)`.
struct SurfaceMass {
    rows: Vec<Vec<(usize, f64)>>,
}

impl SurfaceMass {
    fn apply(&self, u: &[f64]) -> Vec<f64> {
        self.rows
            .iter()
            .map(|r| r.iter().map(|&(j, v)| v * u[j]).sum())
            .collect()
    }

    fn dot(&self, u: &[f64], v: &[f64]) -> f64 {
        self.apply(u).iter().zip(v).map(|(a, b)| a * b).sum()
    }
}

fn axpy(y: &mut [f64], a: f64, x: &[f64]) {
    for (y, x) in y.iter_mut().zip(x) {
        *y += a * x;
    }
}

/// A small deterministic generator for the start vector (xorshift64*).
fn start_vector(n: usize) -> Vec<f64> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    (0..n)
        .map(|_| {
            s ^= s >> 12;
            s ^= s << 25;
            s ^= s >> 27;
            (s.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

/// The `nev` smallest nonzero eigenpairs of `K phi = lambda M phi` (`n`
/// dofs, lower triangles), with shift `sigma > 0`, to relative Lanczos
/// residual `tol`.
///
/// `component[d]` numbers the connected body of liquid of dof `d`: each
/// body's constant potential is an eigenvector of eigenvalue 0, removed.
pub fn smallest(
    k: &Triplets,
    m: &Triplets,
    component: &[usize],
    nev: usize,
    sigma: f64,
    tol: f64,
) -> Result<Eigen> {
    let n = component.len();
    // Surface dofs: those with surface mass.
    let mut local = vec![usize::MAX; n];
    let mut surface = Vec::new();
    for &(r, c, v) in m {
        if r == c && v > 0.0 && local[r] == usize::MAX {
            local[r] = surface.len();
            surface.push(r);
        }
    }
    let ns = surface.len();
    if ns < 2 {
        return Err(ModesError::Solver(format!(
            "the free surface holds {ns} node(s); refine the grid"
        )));
    }
    let mut rows = vec![Vec::new(); ns];
    for &(r, c, v) in m {
        let (i, j) = (local[r], local[c]);
        rows[i].push((j, v));
        if i != j {
            rows[j].push((i, v));
        }
    }
    let mass = SurfaceMass { rows };

    let entries: Vec<Triplet<usize, usize, f64>> = k
        .iter()
        .map(|&(r, c, v)| Triplet::new(r, c, v))
        .chain(m.iter().map(|&(r, c, v)| Triplet::new(r, c, sigma * v)))
        .collect();
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &entries)
        .map_err(|e| ModesError::Solver(format!("assembling K + sigma M: {e:?}")))?;
    let llt = a.sp_cholesky(Side::Lower).map_err(|e| {
        ModesError::Solver(format!(
            "Cholesky of K + sigma M: {e:?} (not positive definite)"
        ))
    })?;

    let op = |u: &[f64]| -> Vec<f64> {
        let mu = mass.apply(u);
        let mut b = Mat::<f64>::zeros(n, 1);
        for (i, &d) in surface.iter().enumerate() {
            b[(d, 0)] = mu[i];
        }
        llt.solve_in_place(b.as_mut());
        surface.iter().map(|&d| b[(d, 0)]).collect()
    };

    // One constant per body (disjoint supports: M-orthogonal).
    let bodies = component.iter().copied().max().map_or(0, |c| c + 1);
    let constants: Vec<(Vec<f64>, f64)> = (0..bodies)
        .map(|b| {
            let v: Vec<f64> = surface
                .iter()
                .map(|&d| (component[d] == b) as u8 as f64)
                .collect();
            let n2 = mass.dot(&v, &v);
            (v, n2)
        })
        .filter(|(_, n2)| *n2 > 0.0)
        .collect();
    let deflate = |v: &mut Vec<f64>| {
        for (c, n2) in &constants {
            let a = mass.dot(v, c) / n2;
            axpy(v, -a, c);
        }
    };

    let free = ns.saturating_sub(constants.len());
    if free == 0 {
        return Err(ModesError::Solver(
            "the free surface has no sloshing dof; refine the grid".into(),
        ));
    }
    let max_steps = free.min(300.max(12 * nev));
    let wanted = nev.min(free);
    let mut q: Vec<Vec<f64>> = Vec::new();
    let (mut alpha, mut beta) = (Vec::<f64>::new(), Vec::<f64>::new());
    let mut v = op(&start_vector(ns));
    deflate(&mut v);
    let nrm = mass.dot(&v, &v).sqrt();
    v.iter_mut().for_each(|x| *x /= nrm);
    // Ritz values, their tridiagonal eigenvectors, residuals.
    type Ritz = (Vec<f64>, Vec<Vec<f64>>, Vec<f64>);
    let mut last: Option<Ritz> = None;
    for j in 0..max_steps {
        q.push(v.clone());
        let mut w = op(&q[j]);
        deflate(&mut w);
        let aj = mass.dot(&w, &q[j]);
        alpha.push(aj);
        // Full reorthogonalisation, twice (Kahan's "twice is enough").
        for _ in 0..2 {
            for qi in &q {
                let c = mass.dot(&w, qi);
                axpy(&mut w, -c, qi);
            }
        }
        deflate(&mut w);
        let bj = mass.dot(&w, &w).sqrt();
        beta.push(bj);
        let steps = j + 1;
        let breakdown = bj <= 1e-14 * aj.abs();
        if steps >= wanted && (steps % 5 == 0 || breakdown || steps == max_steps) {
            let (theta, y) = tridiagonal_eigen(&alpha, &beta[..steps - 1])?;
            // Largest Ritz values first.
            let mut order: Vec<usize> = (0..steps).collect();
            order.sort_by(|&a, &b| theta[b].total_cmp(&theta[a]));
            let take = &order[..wanted];
            let res: Vec<f64> = take
                .iter()
                .map(|&i| (bj * y[i][steps - 1]).abs() / theta[i])
                .collect();
            let converged = res.iter().all(|&r| r <= tol) || breakdown;
            last = Some((
                take.iter().map(|&i| theta[i]).collect(),
                take.iter().map(|&i| y[i].clone()).collect(),
                res,
            ));
            if converged {
                break;
            }
        }
        if breakdown {
            break;
        }
        v = w;
        v.iter_mut().for_each(|x| *x /= bj);
    }
    let Some((theta, y, residuals)) = last else {
        return Err(ModesError::Solver("Lanczos took no step".into()));
    };
    if let Some(r) = residuals.iter().copied().find(|&r| r > tol.sqrt()) {
        return Err(ModesError::Solver(format!(
            "Lanczos did not converge in {} steps (residual {r:.1e})",
            q.len()
        )));
    }
    let mut values = Vec::new();
    let mut vectors = Vec::new();
    for (t, yi) in theta.iter().zip(&y) {
        values.push(1.0 / t - sigma);
        let mut u = vec![0.0; ns];
        for (qj, &c) in q.iter().zip(yi) {
            axpy(&mut u, c, qj);
        }
        let nrm = mass.dot(&u, &u).sqrt();
        u.iter_mut().for_each(|x| *x /= nrm);
        // Back to all dofs (zero off the surface: the shapes are read there).
        let mut full = vec![0.0; n];
        for (i, &d) in surface.iter().enumerate() {
            full[d] = u[i];
        }
        vectors.push(full);
    }
    Ok(Eigen {
        values,
        vectors,
        residuals,
        steps: q.len(),
    })
}

/// Eigenvalues and eigenvectors (as rows: `y[i]` for value `i`) of the
/// symmetric tridiagonal matrix with diagonal `a` and off-diagonal `b`.
fn tridiagonal_eigen(a: &[f64], b: &[f64]) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let m = a.len();
    let t = Mat::<f64>::from_fn(m, m, |i, j| {
        if i == j {
            a[i]
        } else if i == j + 1 {
            b[j]
        } else if j == i + 1 {
            b[i]
        } else {
            0.0
        }
    });
    let e = t
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| ModesError::Solver(format!("tridiagonal eigenproblem: {e:?}")))?;
    let s = e.S();
    let u = e.U();
    let values = (0..m).map(|i| s[i]).collect();
    let vectors = (0..m)
        .map(|i| (0..m).map(|r| u[(r, i)]).collect())
        .collect();
    Ok((values, vectors))
}
