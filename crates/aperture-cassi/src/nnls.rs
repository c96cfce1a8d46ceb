//! Small dense linear algebra: non-negative least squares and symmetric
//! eigenvalues, for the synthetic scene and the spectral rank.
//!
//! - [`nnls_normal`]: `min_{w ≥ 0} ½wᵀQw − qᵀw` for a symmetric positive
//!   definite `Q` (the normal equations `Q = AᵀA + ρI`, `q = Aᵀb` of a ridge
//!   least-squares problem) by the active-set method of Lawson & Hanson,
//!   *Solving Least Squares Problems* (1974), ch. 23, written on the normal
//!   equations: free variables are added one at a time by the largest
//!   positive gradient `q − Qw`, the free subproblem is solved by Cholesky,
//!   and an infeasible step is cut back to the nearest bound.
//! - [`symmetric_eigenvalues`]: cyclic Jacobi rotations (Golub & Van Loan,
//!   *Matrix Computations*, 4th ed., §8.5), descending.

/// Cholesky solve of the sub-system of `q_mat` (`n×n`, row-major) on the
/// indices `idx`; `None` when the sub-matrix is not positive definite.
fn solve_sub(q_mat: &[f64], n: usize, q: &[f64], idx: &[usize]) -> Option<Vec<f64>> {
    let m = idx.len();
    let mut l = vec![0.0; m * m];
    for a in 0..m {
        for b in 0..=a {
            let mut s = q_mat[idx[a] * n + idx[b]];
            for c in 0..b {
                s -= l[a * m + c] * l[b * m + c];
            }
            if a == b {
                if s <= 0.0 {
                    return None;
                }
                l[a * m + a] = s.sqrt();
            } else {
                l[a * m + b] = s / l[b * m + b];
            }
        }
    }
    let mut z = vec![0.0; m];
    for a in 0..m {
        let s: f64 = (0..a).map(|c| l[a * m + c] * z[c]).sum();
        z[a] = (q[idx[a]] - s) / l[a * m + a];
    }
    for a in (0..m).rev() {
        let s: f64 = (a + 1..m).map(|c| l[c * m + a] * z[c]).sum();
        z[a] = (z[a] - s) / l[a * m + a];
    }
    Some(z)
}

/// Minimiser of `½wᵀQw − qᵀw` over `w ≥ 0` (see the module doc); `q_mat` is
/// `n×n` row-major, symmetric positive definite.
pub fn nnls_normal(q_mat: &[f64], q: &[f64]) -> Vec<f64> {
    let n = q.len();
    let scale = q.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-300);
    let tol = 1e-12 * scale;
    let mut w = vec![0.0; n];
    let mut free = vec![false; n];
    for _ in 0..3 * n + 10 {
        let grad: Vec<f64> = (0..n)
            .map(|i| q[i] - (0..n).map(|j| q_mat[i * n + j] * w[j]).sum::<f64>())
            .collect();
        let pick = (0..n)
            .filter(|i| !free[*i] && grad[*i] > tol)
            .max_by(|a, b| grad[*a].total_cmp(&grad[*b]));
        let Some(j) = pick else { break };
        free[j] = true;
        for _ in 0..3 * n + 10 {
            let idx: Vec<usize> = (0..n).filter(|i| free[*i]).collect();
            let Some(s) = solve_sub(q_mat, n, q, &idx) else {
                free[j] = false;
                break;
            };
            if s.iter().all(|v| *v > 0.0) {
                for (a, i) in idx.iter().enumerate() {
                    w[*i] = s[a];
                }
                break;
            }
            let mut alpha = 1.0f64;
            for (a, i) in idx.iter().enumerate() {
                if s[a] <= 0.0 {
                    alpha = alpha.min(w[*i] / (w[*i] - s[a]));
                }
            }
            for (a, i) in idx.iter().enumerate() {
                w[*i] += alpha * (s[a] - w[*i]);
                if w[*i] <= 1e-15 * scale {
                    w[*i] = 0.0;
                    free[*i] = false;
                }
            }
        }
    }
    w
}

/// Eigenvalues of the symmetric `n×n` matrix `a` (row-major), descending.
pub fn symmetric_eigenvalues(a: &[f64], n: usize) -> Vec<f64> {
    let mut m = a.to_vec();
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |j| *j != i).map(move |j| (i, j)))
            .map(|(i, j)| m[i * n + j] * m[i * n + j])
            .sum();
        let diag: f64 = (0..n).map(|i| m[i * n + i] * m[i * n + i]).sum();
        if off <= 1e-30 * diag.max(1e-300) {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = m[p * n + q];
                if apq.abs() < 1e-300 {
                    continue;
                }
                let theta = (m[q * n + q] - m[p * n + p]) / (2.0 * apq);
                let t = theta.signum().max(0.0) * 2.0 - 1.0;
                let t = t / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (mkp, mkq) = (m[k * n + p], m[k * n + q]);
                    m[k * n + p] = c * mkp - s * mkq;
                    m[k * n + q] = s * mkp + c * mkq;
                }
                for k in 0..n {
                    let (mpk, mqk) = (m[p * n + k], m[q * n + k]);
                    m[p * n + k] = c * mpk - s * mqk;
                    m[q * n + k] = s * mpk + c * mqk;
                }
            }
        }
    }
    let mut e: Vec<f64> = (0..n).map(|i| m[i * n + i]).collect();
    e.sort_by(|a, b| b.total_cmp(a));
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nnls_matches_hand_solutions() {
        // unconstrained optimum (1, 2) is feasible
        let q_mat = [2.0, 0.0, 0.0, 1.0];
        let w = nnls_normal(&q_mat, &[2.0, 2.0]);
        assert!((w[0] - 1.0).abs() < 1e-12 && (w[1] - 2.0).abs() < 1e-12);
        // Q = [[2, 1], [1, 2]], q = (1, -2): optimum w = (1/2, 0)
        let q_mat = [2.0, 1.0, 1.0, 2.0];
        let w = nnls_normal(&q_mat, &[1.0, -2.0]);
        assert!((w[0] - 0.5).abs() < 1e-12 && w[1] == 0.0, "{w:?}");
    }

    #[test]
    fn eigenvalues_of_known_matrices() {
        let e = symmetric_eigenvalues(&[2.0, 1.0, 1.0, 2.0], 2);
        assert!((e[0] - 3.0).abs() < 1e-12 && (e[1] - 1.0).abs() < 1e-12);
        let a = [4.0, 1.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0, 2.0];
        let e = symmetric_eigenvalues(&a, 3);
        // eigenvalues 3 and 3 ± √3
        let s3 = 3f64.sqrt();
        for (v, t) in e.iter().zip([3.0 + s3, 3.0, 3.0 - s3]) {
            assert!((v - t).abs() < 1e-10, "{e:?}");
        }
    }
}
