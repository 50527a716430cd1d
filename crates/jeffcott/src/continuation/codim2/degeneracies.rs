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
//!   other than the zero one, kept only for a complex pair; `CP` (cusp: the fold's
//!   quadratic coefficient vanishes) by [`fold_quadratic`], `<p, B(q, q)> / 2` with the
//!   unit null vectors `q` of `A` and `p` of `A^T`, oriented continuously along the curve
//!   (each aligned with the previous point's: the coefficient's sign is that of `p` and
//!   means nothing alone, so only the continuity of the orientation makes its sign change
//!   a zero).
//!
//! And along the **cycle curves** of [`super::cycles`] (Kuznetsov Sec. 9.5 and 10.3.2;
//! MatCont's `LPPD`, `PDNS`, `R1`-`R4`, `LPNS`), from the monodromy `M` (with saltation) of
//! the critical cycle of the rigid model (4 states, one trivial multiplier 1):
//!
//! - on a **`PD` curve** (a multiplier at -1): `LPPD` (fold-flip: another multiplier at
//!   +1, an `LPC` curve meets the `PD` curve) by the principal 3-minors' sum of `M - I`,
//!   the product of `mu - 1` over the non-trivial multipliers (the trivial one is 1, so
//!   no multiplier need be told apart); `R2` (1:2 resonance: a second multiplier at -1)
//!   by that of `M + I`; `PDNS` (flip-Neimark-Sacker: the two others a pair on the unit
//!   circle) by `mu_a mu_b - 1` of the two multipliers other than the trivial one and the
//!   one nearest -1, kept only if they are complex.
//! - on an **`NS` curve** (a pair `mu mu' = 1`): with `kappa = Re(mu + mu') / 2` (`cos
//!   theta` on the unit circle, `> 1` or `< -1` on a neutral-saddle part of the curve),
//!   `R1` (`kappa = 1`, 1:1), `R2` (`-1`, 1:2), `R3` (`-1/2`, 1:3), `R4` (`0`, 1:4); with
//!   the third non-trivial multiplier `mu_r` (real), `LPNS` (`mu_r = 1`) and `PDNS`
//!   (`mu_r = -1`).
//! - on an **`LPC` curve** (a non-trivial multiplier at +1): `LPPD` (another at -1) by
//!   `det(M + I)`; `LPNS` (the two others a pair on the unit circle) by `mu_a mu_b - 1`
//!   of the multipliers other than the trivial one and the one nearest +1, kept only if
//!   they are complex.
//!
//! Written here because no crate computes bifurcation test functions for a field given by
//! its Jacobian; nalgebra gives the eigenvalues and determinants.

use crate::continuation::equilibria::{critical_index, Band};
pub use crate::continuation::equilibria::{hopf_is_complex, hopf_product};
use crate::continuation::periodic::floquet::floquet;
use crate::continuation::problem::ContinuationError;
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

/// The indices of the critical pair (the complex pair nearest the imaginary axis with its
/// frequency in `band`, as [`critical_index`] picks it) and of its conjugate.
fn critical_indices(e: &Eigen, band: Band) -> Option<[usize; 2]> {
    let i = critical_index(e, band)?;
    let j = (0..e.re.len()).filter(|&j| j != i).min_by(|&a, &b| {
        let d = |k: usize| (e.re[k] - e.re[i]).hypot(e.im[k] + e.im[i]);
        d(a).total_cmp(&d(b))
    })?;
    Some([i, j])
}

/// The eigenvalues on a Hopf curve other than the critical pair (taken from `band`);
/// `None` without a complex pair.
pub fn others_than_pair(e: &Eigen, band: Band) -> Option<Eigen> {
    critical_indices(e, band).map(|ij| without(e, &ij))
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

/// Unit null vectors of a fold, `q` of `A` and `p` of `A^T` (`A = F_z`, row-major
/// `n x n`): the right and left singular vectors of its smallest singular value.
pub fn null_vectors(a: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let svd = DMatrix::from_row_slice(n, n, a).svd(true, true);
    let k = (0..n)
        .min_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]))
        .unwrap_or(0);
    let (u, vt) = (svd.u.as_ref(), svd.v_t.as_ref());
    let q = vt.map_or_else(Vec::new, |v| v.row(k).iter().copied().collect());
    let p = u.map_or_else(Vec::new, |u| u.column(k).iter().copied().collect());
    (q, p)
}

/// `v`, or `-v` if that points the way of `reference` (`v . reference >= 0`).
fn aligned(mut v: Vec<f64>, reference: Option<&[f64]>) -> Vec<f64> {
    if let Some(r) = reference {
        if v.iter().zip(r).map(|(a, b)| a * b).sum::<f64>() < 0.0 {
            v.iter_mut().for_each(|x| *x = -*x);
        }
    }
    v
}

/// The quadratic coefficient of a fold of `F(z) = 0` (the cusp test, Kuznetsov
/// Sec. 8.2 and 10.2.2): `a = <p, B(q, q)> / 2`, with the unit null vectors `q` of
/// `A = F_z` and `p` of `A^T` ([`null_vectors`]), each turned to point the way of
/// `reference` (`(q, p)` of the previous point of the curve), and `B(q, q)` the second
/// central difference of `F` along `q`, step `h = eps^(1/4) max(|z|, 1)` (truncation
/// `O(h^2)`, rounding `eps |F| / h^2`, both ~1e-8 relative). Returns `(a, q, p)`.
///
/// Near a fold of a one-parameter family in `lambda` the two equilibria are
/// `z0 +- s q + O(s^2)` with `a s^2 = -<p, F_lambda> (lambda - lambda0)`: `a = 0` is a cusp,
/// where three equilibria meet.
pub fn fold_quadratic(
    a: &[f64],
    n: usize,
    z: &[f64],
    reference: Option<(&[f64], &[f64])>,
    mut field: impl FnMut(&[f64], &mut [f64]) -> Result<(), ContinuationError>,
) -> Result<(f64, Vec<f64>, Vec<f64>), ContinuationError> {
    let (q, p) = null_vectors(a, n);
    let q = aligned(q, reference.map(|r| r.0));
    let p = aligned(p, reference.map(|r| r.1));
    let h = f64::EPSILON.powf(0.25) * z.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let shifted = |s: f64| -> Vec<f64> { z.iter().zip(&q).map(|(a, b)| a + s * b).collect() };
    let (mut fp, mut fm, mut f0) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    field(&shifted(h), &mut fp)?;
    field(&shifted(-h), &mut fm)?;
    field(z, &mut f0)?;
    let pbqq: f64 = (0..n)
        .map(|i| p[i] * (fp[i] + fm[i] - 2.0 * f0[i]) / (h * h))
        .sum();
    Ok((0.5 * pbqq, q, p))
}

/// The test functions `LPPD`, `R2`, `PDNS` of a `PD` curve at its monodromy `m`
/// (row-major 4 x 4) and whether the `PDNS` pair is complex (module doc).
pub fn pd_curve_tests(m: &[f64]) -> ([f64; 3], bool) {
    let shifted = |s: f64| -> Vec<f64> {
        (0..16)
            .map(|k| m[k] + if k % 5 == 0 { s } else { 0.0 })
            .collect()
    };
    let lppd = principal_minor_sum(&shifted(-1.0), 4);
    let r2 = principal_minor_sum(&shifted(1.0), 4);
    let (pdns, complex) = other_pair(m, -1.0);
    ([lppd, r2, pdns], complex)
}

/// `mu_a mu_b - 1` of the two non-trivial multipliers of `m` other than the one nearest
/// `at` (+1 or -1), and whether they are complex; NaN unless there are two.
fn other_pair(m: &[f64], at: f64) -> (f64, bool) {
    let nt = floquet(m, 4, true).nontrivial();
    let skip = (0..nt.len()).min_by(|&a, &b| {
        let d = |k: usize| (nt[k].0 - at).hypot(nt[k].1);
        d(a).total_cmp(&d(b))
    });
    let others: Vec<(f64, f64)> = (0..nt.len())
        .filter(|&k| Some(k) != skip)
        .map(|k| nt[k])
        .collect();
    match others.as_slice() {
        [a, b] => (
            a.0 * b.0 - a.1 * b.1 - 1.0,
            a.1.abs() > 1e-9 * (1.0 + a.0.abs()),
        ),
        _ => (f64::NAN, false),
    }
}

/// The test functions `LPPD`, `LPNS` of an `LPC` curve at its monodromy `m` (row-major
/// 4 x 4) and whether the `LPNS` pair is complex (module doc).
pub fn lpc_curve_tests(m: &[f64]) -> ([f64; 2], bool) {
    let plus: Vec<f64> = (0..16)
        .map(|k| m[k] + if k % 5 == 0 { 1.0 } else { 0.0 })
        .collect();
    let lppd = DMatrix::from_row_slice(4, 4, &plus).determinant();
    let (lpns, complex) = other_pair(m, 1.0);
    ([lppd, lpns], complex)
}

/// The test functions `R1`, `R2`, `R3`, `R4`, `LPNS`, `PDNS` of an `NS` curve at its
/// monodromy `m` (row-major 4 x 4; module doc): `kappa - 1`, `kappa + 1`, `kappa + 1/2`,
/// `kappa`, `mu_r - 1`, `mu_r + 1`, the pair the two non-trivial multipliers whose product
/// is nearest 1.
pub fn ns_curve_tests(m: &[f64]) -> [f64; 6] {
    let nt = floquet(m, 4, true).nontrivial();
    if nt.len() != 3 {
        return [f64::NAN; 6];
    }
    let product = |i: usize, j: usize| {
        let (a, b) = (nt[i], nt[j]);
        (a.0 * b.0 - a.1 * b.1 - 1.0).hypot(a.0 * b.1 + a.1 * b.0)
    };
    let (i, j) = [(0, 1), (0, 2), (1, 2)]
        .into_iter()
        .min_by(|a, b| product(a.0, a.1).total_cmp(&product(b.0, b.1)))
        .unwrap_or((0, 1));
    let kappa = 0.5 * (nt[i].0 + nt[j].0);
    let r = nt[3 - i - j].0;
    [
        kappa - 1.0,
        kappa + 1.0,
        kappa + 0.5,
        kappa,
        r - 1.0,
        r + 1.0,
    ]
}

/// Whether a sign change of `l1` located on a Hopf curve is the pole at a zero eigenvalue
/// (a `ZH` point) rather than a zero (`GH`): some eigenvalue other than the critical pair
/// is within `1e-6` of 0 relative to the spectrum's scale. At a located zero of `l1` the
/// other eigenvalues are generically of order 1.
pub fn is_pole_of_l1(e: &Eigen, band: Band) -> bool {
    let scale = e.re.iter().chain(&e.im).fold(1.0f64, |a, v| a.max(v.abs()));
    others_than_pair(e, band).is_some_and(|o| {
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
        let o = others_than_pair(&e, None).unwrap();
        assert_eq!(o.re, vec![-0.5, -0.5]);
        assert_eq!(hopf_product(&o), -1.0);
        assert!(hopf_is_complex(&o));
        let real = eig(&[(1e-3, 3.0), (1e-3, -3.0), (0.7, 0.0), (-0.7, 0.0)]);
        let o = others_than_pair(&real, None).unwrap();
        assert!((hopf_product(&o)).abs() < 1e-15);
        assert!(!hopf_is_complex(&o), "a neutral saddle is no Hopf pair");
    }

    /// `F = (beta x - x^3 + y^2 x, x^2 - y)` with `beta = 3 x^2 - 5 x^4` and `y = x^2`:
    /// `F_z = [[beta - 3x^2 + y^2, 2xy], [2x, -1]]` is singular, with `q = (1, 2x)/|.|`
    /// and `p = (1, 2xy)/|.|`; by hand, with `|q|`, `|p|` those vectors' norms,
    /// `<p, B(q, q)> = (-6x + 20 x^3) / (|q|^2 |p|)` (`B_0 = -6x q0^2 + 4y q0 q1 + 2x q1^2`,
    /// `B_1 = 2 q0^2`), zero at `x = 0`: the cusp.
    #[test]
    fn the_fold_coefficient_is_the_hand_computed_second_derivative_and_vanishes_at_the_cusp() {
        let mut prev: Option<(Vec<f64>, Vec<f64>)> = None;
        let mut signs = Vec::new();
        for k in -4..=4 {
            let x = 0.1 * k as f64 + 0.013;
            let y = x * x;
            let beta = 3.0 * x * x - 5.0 * x.powi(4);
            let field = |z: &[f64], out: &mut [f64]| -> Result<(), ContinuationError> {
                out[0] = beta * z[0] - z[0].powi(3) + z[1] * z[1] * z[0];
                out[1] = z[0] * z[0] - z[1];
                Ok(())
            };
            let a = [beta - 3.0 * x * x + y * y, 2.0 * x * y, 2.0 * x, -1.0];
            let r = prev.as_ref().map(|(q, p)| (q.as_slice(), p.as_slice()));
            let (c, q, p) = fold_quadratic(&a, 2, &[x, y], r, field).unwrap();
            let nq = (1.0 + 4.0 * x * x).sqrt();
            let np = (1.0 + 4.0 * x * x * y * y).sqrt();
            assert!(
                (q[1] / q[0] - 2.0 * x).abs() < 1e-12 && (p[1] / p[0] - 2.0 * x * y).abs() < 1e-12
            );
            // B(q, q) is even in q; the sign is p's.
            let exact = p[0].signum() * 0.5 * (-6.0 * x + 20.0 * x.powi(3)) / (nq * nq * np);
            assert!((c - exact).abs() < 1e-7, "x {x}: {c} against {exact}");
            signs.push(c.signum());
            prev = Some((q, p));
        }
        // The orientation follows the previous point: one sign change, at the cusp
        // (between x = -0.087 and 0.013).
        let changes: Vec<usize> = (1..signs.len())
            .filter(|&i| signs[i] != signs[i - 1])
            .collect();
        assert_eq!(changes, vec![4], "{signs:?}");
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

    /// `S diag-blocks S^-1`: a 4 x 4 monodromy with the multipliers `real` (real ones) and
    /// the pairs `r e^(+-i t)` of `pairs`, in a non-orthogonal basis.
    fn monodromy(real: &[f64], pairs: &[(f64, f64)]) -> Vec<f64> {
        let mut d = DMatrix::<f64>::zeros(4, 4);
        let mut k = 0;
        for &(r, t) in pairs {
            d[(k, k)] = r * t.cos();
            d[(k, k + 1)] = -r * t.sin();
            d[(k + 1, k)] = r * t.sin();
            d[(k + 1, k + 1)] = r * t.cos();
            k += 2;
        }
        for &x in real {
            d[(k, k)] = x;
            k += 1;
        }
        let s = DMatrix::from_row_slice(
            4,
            4,
            &[
                1.0, 0.3, 0.0, 0.2, 0.1, 1.0, 0.4, 0.0, 0.0, 0.2, 1.0, 0.3, 0.5, 0.0, 0.1, 1.0,
            ],
        );
        let m = &s * d * s.clone().try_inverse().unwrap();
        (0..16).map(|k| m[(k / 4, k % 4)]).collect()
    }

    #[test]
    fn pd_curve_tests_vanish_at_fold_flip_1_2_and_flip_ns() {
        // Multipliers 1 (trivial), -1 (the PD), and the others: (mu_o - 1)(mu_s - 1)(-2) and
        // 2 (mu_o + 1)(mu_s + 1).
        let ([lppd, r2, pdns], complex) = pd_curve_tests(&monodromy(&[1.0, -1.0, 0.5, 0.2], &[]));
        assert!((lppd - (-2.0 * -0.5 * -0.8)).abs() < 1e-12, "{lppd}");
        assert!((r2 - 2.0 * 1.5 * 1.2).abs() < 1e-12, "{r2}");
        assert!((pdns - (0.1 - 1.0)).abs() < 1e-12 && !complex);
        let ([lppd, ..], _) = pd_curve_tests(&monodromy(&[1.0, -1.0, 1.0, 0.2], &[]));
        assert!(lppd.abs() < 1e-12, "fold-flip: {lppd}");
        let ([_, r2, _], _) = pd_curve_tests(&monodromy(&[1.0, -1.0, -1.0, 0.2], &[]));
        assert!(r2.abs() < 1e-12, "1:2: {r2}");
        let ([_, _, pdns], complex) = pd_curve_tests(&monodromy(&[1.0, -1.0], &[(1.0, 0.7)]));
        assert!(pdns.abs() < 1e-12 && complex, "flip-NS: {pdns}");
    }

    #[test]
    fn lpc_curve_tests_vanish_at_fold_flip_and_fold_ns() {
        // Multipliers 1 (trivial), 1 (the fold), and the others: det(M + I) = 4 (1 + a)(1 + b).
        let ([lppd, lpns], complex) = lpc_curve_tests(&monodromy(&[1.0, 1.0, 0.5, -0.2], &[]));
        assert!((lppd - 4.0 * 1.5 * 0.8).abs() < 1e-12, "{lppd}");
        assert!((lpns - (-0.1 - 1.0)).abs() < 1e-12 && !complex);
        let ([lppd, _], _) = lpc_curve_tests(&monodromy(&[1.0, 1.0, -1.0, 0.3], &[]));
        assert!(lppd.abs() < 1e-12, "fold-flip: {lppd}");
        let ([_, lpns], complex) = lpc_curve_tests(&monodromy(&[1.0, 1.0], &[(1.0, 0.4)]));
        assert!(lpns.abs() < 1e-12 && complex, "fold-NS: {lpns}");
    }

    #[test]
    fn ns_curve_tests_are_kappa_and_the_third_multiplier() {
        for (t, want) in [
            (0.7f64, 0.7f64.cos()),
            (2.0 * std::f64::consts::PI / 3.0, -0.5),
        ] {
            let v = ns_curve_tests(&monodromy(&[1.0, 0.3], &[(1.0, t)]));
            assert!((v[3] - want).abs() < 1e-12, "kappa {} for {want}", v[3]);
            assert!((v[2] - (want + 0.5)).abs() < 1e-12);
            assert!((v[4] + 0.7).abs() < 1e-12 && (v[5] - 1.3).abs() < 1e-12);
        }
        // A neutral saddle (2, 1/2): kappa = 1.25, past R1.
        let v = ns_curve_tests(&monodromy(&[1.0, 2.0, 0.5, -0.4], &[]));
        assert!((v[0] - 0.25).abs() < 1e-12, "{v:?}");
        assert!((v[5] - 0.6).abs() < 1e-12, "{v:?}");
    }

    #[test]
    fn a_small_real_eigenvalue_beside_the_pair_is_the_pole() {
        let zh = eig(&[(0.0, 3.0), (0.0, -3.0), (2e-9, 0.0), (-1.0, 0.0)]);
        assert!(is_pole_of_l1(&zh, None));
        let gh = eig(&[(0.0, 3.0), (0.0, -3.0), (-0.2, 0.0), (-1.0, 0.0)]);
        assert!(!is_pole_of_l1(&gh, None));
    }
}
