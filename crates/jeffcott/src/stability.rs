//! Linear stability: difference Jacobians, eigenvalues of small nonsymmetric matrices
//! (nalgebra's Schur decomposition), small dense solves.

use nalgebra::DMatrix;
use serde::Serialize;

/// Eigenvalues of a Jacobian, sorted by decreasing real part.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Eigen {
    /// Real parts.
    pub re: Vec<f64>,
    /// Imaginary parts.
    pub im: Vec<f64>,
}

impl Eigen {
    /// Largest real part (the spectral abscissa): stable when negative.
    pub fn max_re(&self) -> f64 {
        self.re.first().copied().unwrap_or(f64::NEG_INFINITY)
    }

    /// Imaginary part (non-negative) of the eigenvalue with the largest real part: nonzero
    /// when the leading pair is complex (a Hopf candidate as it crosses).
    pub fn leading_im(&self) -> f64 {
        self.im.first().map(|v| v.abs()).unwrap_or(0.0)
    }
}

/// Central-difference Jacobian of `f: R^n -> R^n` at `x`, row-major `n x n`, with steps
/// `eps^(1/3) max(|x_j|, 1)` (error of order `eps^(2/3)` relative for smooth `f`).
pub fn central_jacobian(f: impl Fn(&[f64], &mut [f64]), x: &[f64]) -> Vec<f64> {
    central_jacobian_step(f, x, f64::EPSILON.cbrt())
}

/// As [`central_jacobian`] with steps `h max(|x_j|, 1)`: for a field that is smooth only
/// within a distance of `x` (the contact kink at `rho = 1` lies `F_n / kappa` away from a
/// compliant whirl), `h` must stay below that distance.
pub fn central_jacobian_step(f: impl Fn(&[f64], &mut [f64]), x: &[f64], h: f64) -> Vec<f64> {
    let n = x.len();
    let mut jac = vec![0.0; n * n];
    let mut xp = x.to_vec();
    let mut fp = vec![0.0; n];
    let mut fm = vec![0.0; n];
    for j in 0..n {
        let h = h * x[j].abs().max(1.0);
        xp[j] = x[j] + h;
        f(&xp, &mut fp);
        xp[j] = x[j] - h;
        f(&xp, &mut fm);
        xp[j] = x[j];
        for i in 0..n {
            jac[i * n + j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    jac
}

/// Eigenvalues of the row-major `n x n` matrix `a`, sorted by decreasing real part (ties:
/// by decreasing imaginary part).
pub fn eigenvalues(a: &[f64], n: usize) -> Eigen {
    let m = DMatrix::from_row_slice(n, n, a);
    let ev = m.complex_eigenvalues();
    let mut v: Vec<(f64, f64)> = ev.iter().map(|c| (c.re, c.im)).collect();
    v.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.total_cmp(&a.1)));
    Eigen {
        re: v.iter().map(|c| c.0).collect(),
        im: v.iter().map(|c| c.1).collect(),
    }
}

/// Solve `a x = b` for a small row-major `n x n` matrix; `None` if singular.
pub fn solve_dense(a: &[f64], b: &[f64], n: usize) -> Option<Vec<f64>> {
    let m = DMatrix::from_row_slice(n, n, a);
    let rhs = nalgebra::DVector::from_column_slice(b);
    m.lu().solve(&rhs).map(|x| x.iter().copied().collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_of_known_matrix() {
        // Block diagonal: rotation-scaling block with eigenvalues -0.1 +- 2i, and
        // upper-triangular 2x2 with eigenvalues 3 and -5, then similarity-transformed.
        let d = [
            -0.1, 2.0, 0.0, 0.0, //
            -2.0, -0.1, 0.0, 0.0, //
            0.0, 0.0, 3.0, 1.0, //
            0.0, 0.0, 0.0, -5.0,
        ];
        let s = DMatrix::from_row_slice(
            4,
            4,
            &[
                1.0, 2.0, 0.0, 1.0, 0.0, 1.0, 3.0, 0.0, 1.0, 0.0, 1.0, 2.0, 0.0, 1.0, 0.0, 1.0,
            ],
        );
        let a = &s * DMatrix::from_row_slice(4, 4, &d) * s.clone().try_inverse().unwrap();
        let row: Vec<f64> = (0..4)
            .flat_map(|i| (0..4).map(move |j| (i, j)))
            .map(|(i, j)| a[(i, j)])
            .collect();
        let e = eigenvalues(&row, 4);
        let want = [(3.0, 0.0), (-0.1, 2.0), (-0.1, -2.0), (-5.0, 0.0)];
        for (k, (re, im)) in want.iter().enumerate() {
            assert!((e.re[k] - re).abs() < 1e-12, "{e:?}");
            assert!((e.im[k] - im).abs() < 1e-12, "{e:?}");
        }
        assert_eq!(e.max_re(), e.re[0]);
    }

    #[test]
    fn central_jacobian_is_second_order_accurate() {
        let f = |x: &[f64], o: &mut [f64]| {
            o[0] = x[0].sin() * x[1];
            o[1] = x[0] * x[0] + x[1].exp();
        };
        let x = [0.7, -0.3];
        let j = central_jacobian(f, &x);
        let exact = [x[0].cos() * x[1], x[0].sin(), 2.0 * x[0], x[1].exp()];
        for k in 0..4 {
            assert!(
                (j[k] - exact[k]).abs() < 1e-9,
                "{k}: {} vs {}",
                j[k],
                exact[k]
            );
        }
    }
}
