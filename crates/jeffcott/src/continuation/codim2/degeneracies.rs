//! Test functions of the codim-2 points met along the equilibrium curves of
//! [`super`] (Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., Sec. 10.2.2;
//! MatCont's choices for the Hopf and fold curves), all from the eigenvalues or the
//! Jacobian `A = F_z` at a point of the curve:
//!
//! - on a **Hopf curve** (`A` has `+-i omega`): `ZH` (fold-Hopf, zero-Hopf: a real
//!   eigenvalue crosses 0) by `det A`, which is `omega^2` times the product of the other
//!   eigenvalues, so it changes sign exactly there; `HH` (double Hopf: a second pair
//!   crosses the imaginary axis) by the bialternate product `prod_{i<j} (l_i + l_j)` of the
//!   other eigenvalues ([`hopf_product`] of them), kept only if the pair summing to zero is
//!   complex ([`hopf_is_complex`]: a neutral saddle `+-a` is not a Hopf pair). `GH` (the first Lyapunov coefficient) is in [`super`]; at a
//!   `ZH` point `l1` has a pole (Kuznetsov's formula solves with `A`, singular there) and
//!   changes sign through it, which [`is_pole_of_l1`] tells from a zero.
//! - on a **fold curve** (`A` has the eigenvalue 0): `BT` (Bogdanov-Takens: a second
//!   eigenvalue reaches 0) by the sum of the principal `(n-1)`-minors of `A`, the
//!   coefficient of `lambda` in its characteristic polynomial, which on the curve is the
//!   product of the nonzero eigenvalues; `ZH` by the bialternate product of the eigenvalues
//!   other than the zero one, kept only for a complex pair.
//!
//! Written here because no crate computes bifurcation test functions for a field given by
//! its Jacobian; nalgebra gives the eigenvalues and determinants.

pub use crate::continuation::equilibria::{hopf_is_complex, hopf_product};
use crate::stability::Eigen;
use nalgebra::DMatrix;

/// The eigenvalues without the entries at `skip` (indices into `e`).
fn without(e: &Eigen, skip: &[usize]) -> Eigen {
    let keep = |i: &usize| !skip.contains(i);
    Eigen {
        re: (0..e.re.len()).filter(keep).map(|i| e.re[i]).collect(),
        im: (0..e.im.len()).filter(keep).map(|i| e.im[i]).collect(),
    }
}

/// The indices of the critical pair (the complex pair nearest the imaginary axis, as
/// [`crate::continuation::equilibria::critical_pair`] picks it) and of its conjugate.
fn critical_indices(e: &Eigen) -> Option<[usize; 2]> {
    let scale = e.re.iter().chain(&e.im).fold(1.0f64, |a, v| a.max(v.abs()));
    let i = (0..e.re.len())
        .filter(|&i| e.im[i] > 1e-9 * scale)
        .min_by(|&a, &b| e.re[a].abs().total_cmp(&e.re[b].abs()))?;
    let j = (0..e.re.len()).filter(|&j| j != i).min_by(|&a, &b| {
        let d = |k: usize| (e.re[k] - e.re[i]).hypot(e.im[k] + e.im[i]);
        d(a).total_cmp(&d(b))
    })?;
    Some([i, j])
}

/// The eigenvalues on a Hopf curve other than the critical pair; `None` without a complex
/// pair.
pub fn others_than_pair(e: &Eigen) -> Option<Eigen> {
    critical_indices(e).map(|ij| without(e, &ij))
}

/// The eigenvalues on a fold curve other than the real one nearest 0; `None` if there is
/// no real eigenvalue.
pub fn others_than_zero(e: &Eigen) -> Option<Eigen> {
    let scale = e.re.iter().chain(&e.im).fold(1.0f64, |a, v| a.max(v.abs()));
    let i = (0..e.re.len())
        .filter(|&i| e.im[i].abs() <= 1e-9 * scale)
        .min_by(|&a, &b| e.re[a].abs().total_cmp(&e.re[b].abs()))?;
    Some(without(e, &[i]))
}

/// The sum of the principal `(n-1) x (n-1)` minors of the row-major `n x n` matrix `a`
/// (the coefficient of `lambda` in `det(A - lambda I)` up to sign: `e_{n-1}` of the
/// eigenvalues), which is the product of the nonzero eigenvalues where one is 0.
pub fn principal_minor_sum(a: &[f64], n: usize) -> f64 {
    (0..n)
        .map(|k| {
            let idx: Vec<usize> = (0..n).filter(|&i| i != k).collect();
            DMatrix::from_fn(n - 1, n - 1, |r, c| a[idx[r] * n + idx[c]]).determinant()
        })
        .sum()
}

/// Whether a sign change of `l1` located on a Hopf curve is the pole at a zero eigenvalue
/// (a `ZH` point) rather than a zero (`GH`): some eigenvalue other than the critical pair
/// is within `1e-6` of 0 relative to the spectrum's scale. At a located zero of `l1` the
/// other eigenvalues are generically of order 1.
pub fn is_pole_of_l1(e: &Eigen) -> bool {
    let scale = e.re.iter().chain(&e.im).fold(1.0f64, |a, v| a.max(v.abs()));
    others_than_pair(e).is_some_and(|o| {
        o.re.iter()
            .zip(&o.im)
            .any(|(r, i)| r.hypot(*i) < 1e-6 * scale)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eig(v: &[(f64, f64)]) -> Eigen {
        let mut v = v.to_vec();
        v.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.total_cmp(&a.1)));
        Eigen {
            re: v.iter().map(|c| c.0).collect(),
            im: v.iter().map(|c| c.1).collect(),
        }
    }

    #[test]
    fn the_critical_pair_is_removed_with_its_conjugate() {
        let e = eig(&[(0.0, 2.0), (0.0, -2.0), (-0.5, 1.0), (-0.5, -1.0)]);
        // Both pairs have Re <= 0; the one nearest the axis is the critical one.
        let o = others_than_pair(&e).unwrap();
        assert_eq!(o.re, vec![-0.5, -0.5]);
        assert_eq!(hopf_product(&o), -1.0);
        assert!(hopf_is_complex(&o));
        let real = eig(&[(1e-3, 3.0), (1e-3, -3.0), (0.7, 0.0), (-0.7, 0.0)]);
        let o = others_than_pair(&real).unwrap();
        assert!((hopf_product(&o)).abs() < 1e-15);
        assert!(!hopf_is_complex(&o), "a neutral saddle is no Hopf pair");
    }

    #[test]
    fn the_minor_sum_is_the_product_of_the_nonzero_eigenvalues_at_a_fold() {
        // A = S diag(0, -1, -2, 3) S^-1 with a non-orthogonal S: e_3 = 0 + (-1)(-2)(3) = 6.
        let s = DMatrix::from_row_slice(
            4,
            4,
            &[
                1.0, 2.0, 0.0, 1.0, 0.0, 1.0, 3.0, 0.0, 1.0, 0.0, 1.0, 2.0, 0.5, 1.0, 0.0, 1.0,
            ],
        );
        let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.0, -1.0, -2.0, 3.0]));
        let a = &s * d * s.clone().try_inverse().unwrap();
        let rows: Vec<f64> = (0..16).map(|k| a[(k / 4, k % 4)]).collect();
        assert!((principal_minor_sum(&rows, 4) - 6.0).abs() < 1e-9);
        let e = eig(&[(0.0, 0.0), (-1.0, 0.0), (-2.0, 0.0), (3.0, 0.0)]);
        let o = others_than_zero(&e).unwrap();
        assert_eq!(o.re.len(), 3);
        // (-1 - 2)(-1 + 3)(-2 + 3) = -6
        assert_eq!(hopf_product(&o), -6.0);
    }

    #[test]
    fn a_small_real_eigenvalue_beside_the_pair_is_the_pole() {
        let zh = eig(&[(0.0, 3.0), (0.0, -3.0), (2e-9, 0.0), (-1.0, 0.0)]);
        assert!(is_pole_of_l1(&zh));
        let gh = eig(&[(0.0, 3.0), (0.0, -3.0), (-0.2, 0.0), (-1.0, 0.0)]);
        assert!(!is_pole_of_l1(&gh));
    }
}
