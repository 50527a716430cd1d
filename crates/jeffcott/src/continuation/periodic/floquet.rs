//! Floquet multipliers: the eigenvalues of the monodromy matrix `M = dphi_T/dz0` of a
//! periodic orbit. An autonomous flow has the trivial multiplier 1 (`M f(z0) = f(z0)`,
//! the perturbation along the orbit); it is identified as the eigenvalue nearest 1 and
//! reported with its distance from 1, a check of the whole computation. Stability and
//! the special points of a cycle branch read the others.
//!
//! Where a non-trivial multiplier lies close to 1 (a cycle family that is nearly neutral
//! in its amplitude, as the full model's stator contact mode is, or a branch near a fold),
//! the two eigenvalues of `M` near 1 form a nearly defective pair, and rounding of size
//! `delta` in `M` moves them by about `sqrt(delta)`: `1e-5` from `1e-10`, which decides the
//! side of the unit circle by chance. [`floquet_deflated`] removes the trivial multiplier
//! exactly before the eigenvalues are taken.

use crate::stability::eigenvalues;
use serde::Serialize;

/// The multipliers of one orbit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Floquet {
    /// All multipliers `(re, im)`, by decreasing modulus.
    pub multipliers: Vec<(f64, f64)>,
    /// Index of the trivial multiplier (nearest 1) in `multipliers`; `None` for a
    /// non-autonomous flow.
    pub trivial: Option<usize>,
}

impl Floquet {
    /// `|mu_trivial - 1|`.
    pub fn trivial_error(&self) -> f64 {
        self.trivial.map_or(0.0, |k| {
            let (re, im) = self.multipliers[k];
            (re - 1.0).hypot(im)
        })
    }

    /// The non-trivial multipliers, by decreasing modulus.
    pub fn nontrivial(&self) -> Vec<(f64, f64)> {
        self.multipliers
            .iter()
            .enumerate()
            .filter(|(k, _)| Some(*k) != self.trivial)
            .map(|(_, m)| *m)
            .collect()
    }

    /// Modulus of the largest non-trivial multiplier.
    pub fn max_modulus(&self) -> f64 {
        self.nontrivial()
            .first()
            .map_or(0.0, |(re, im)| re.hypot(*im))
    }

    /// Number of non-trivial multipliers outside the unit circle.
    pub fn n_unstable(&self) -> usize {
        self.nontrivial()
            .iter()
            .filter(|(re, im)| re.hypot(*im) > 1.0)
            .count()
    }
}

/// The multipliers of the monodromy `m` (row-major `n x n`) of an autonomous flow's cycle
/// whose field at the start is `f` (`M f = f`), with the trivial multiplier deflated: the
/// non-trivial ones are the eigenvalues of `B^T M B`, `B` an orthonormal basis of `f`'s
/// orthogonal complement (the columns 2..n of the Householder reflection taking `f` to the
/// first axis). Why: `M` maps `span(f)` to itself, so it induces a map on the quotient
/// `R^n / span(f)` whose spectrum is `M`'s with one multiplier 1 removed, and `B^T M B`
/// is that map in the basis `B` (for `x` orthogonal to `f`, `B^T M x` is `M x` modulo
/// `f`). A non-trivial multiplier near 1 is then a simple eigenvalue, resolved to the
/// rounding of `M` instead of its square root. The trivial multiplier is still reported,
/// as `M`'s eigenvalue nearest 1 (the check of [`Floquet::trivial_error`]).
pub fn floquet_deflated(m: &[f64], n: usize, f: &[f64]) -> Floquet {
    let norm = f.iter().map(|x| x * x).sum::<f64>().sqrt();
    if n < 2 || norm == 0.0 || !norm.is_finite() {
        return floquet(m, n, true);
    }
    // Householder w = v + sign(v_0) e_0, H = I - 2 w w^T / |w|^2: H v = -sign(v_0) e_0.
    let mut w: Vec<f64> = f.iter().map(|x| x / norm).collect();
    w[0] += 1f64.copysign(w[0]);
    let w2: f64 = w.iter().map(|x| x * x).sum();
    let h = |i: usize, j: usize| f64::from(u8::from(i == j)) - 2.0 * w[i] * w[j] / w2;
    let k = n - 1;
    let mut mb = vec![0.0; n * k]; // M B, n x k
    for i in 0..n {
        for j in 0..k {
            mb[i * k + j] = (0..n).map(|l| m[i * n + l] * h(l, j + 1)).sum();
        }
    }
    let mut p = vec![0.0; k * k]; // B^T M B
    for i in 0..k {
        for j in 0..k {
            p[i * k + j] = (0..n).map(|l| h(l, i + 1) * mb[l * k + j]).sum();
        }
    }
    let trivial = floquet(m, n, true);
    let t = trivial
        .trivial
        .map(|i| trivial.multipliers[i])
        .unwrap_or((1.0, 0.0));
    let e = eigenvalues(&p, k);
    let mut v: Vec<(f64, f64)> = e.re.into_iter().zip(e.im).collect();
    v.push(t);
    sort_by_modulus(&mut v);
    let trivial = v.iter().position(|x| *x == t);
    Floquet {
        multipliers: v,
        trivial,
    }
}

/// Multipliers in the order a [`Floquet`] reports them: largest modulus first, then the
/// larger imaginary part.
fn sort_by_modulus(v: &mut [(f64, f64)]) {
    v.sort_by(|a, b| {
        b.0.hypot(b.1)
            .total_cmp(&a.0.hypot(a.1))
            .then(b.1.total_cmp(&a.1))
    });
}

/// The multipliers of the row-major `n x n` monodromy `m`; `autonomous` marks the one
/// nearest 1 as trivial.
pub fn floquet(m: &[f64], n: usize, autonomous: bool) -> Floquet {
    let e = eigenvalues(m, n);
    let mut v: Vec<(f64, f64)> = e.re.into_iter().zip(e.im).collect();
    sort_by_modulus(&mut v);
    let trivial = autonomous.then(|| {
        (0..v.len())
            .min_by(|&i, &j| {
                let d = |k: usize| (v[k].0 - 1.0).hypot(v[k].1);
                d(i).total_cmp(&d(j))
            })
            .unwrap_or(0)
    });
    Floquet {
        multipliers: v,
        trivial,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// `M = S D S^-1` with the trivial multiplier 1 (eigenvector `f = S e_0`), a non-trivial
    /// one `l` whose eigenvector is within 1e-3 of `f`'s direction, a complex pair and two
    /// reals; returns `M`, `f` and the non-trivial multipliers.
    fn monodromy(l: f64) -> (Vec<f64>, Vec<f64>, Vec<(f64, f64)>) {
        let n = 6;
        let mut d = DMatrix::<f64>::zeros(n, n);
        d[(0, 0)] = 1.0;
        d[(1, 1)] = l;
        d[(2, 2)] = 0.5;
        d[(2, 3)] = -0.3;
        d[(3, 2)] = 0.3;
        d[(3, 3)] = 0.5;
        d[(4, 4)] = 0.97;
        d[(5, 5)] = 0.01;
        let mut s = DMatrix::<f64>::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 5) as f64 * 0.3 - 0.5);
        for i in 0..n {
            s[(i, i)] += 2.0;
        }
        for i in 0..n {
            s[(i, 1)] = s[(i, 0)] + 1e-3 * s[(i, 1)];
        }
        let m = &s * d * s.clone().try_inverse().unwrap();
        let m: Vec<f64> = (0..n * n).map(|k| m[(k / n, k % n)]).collect();
        let f: Vec<f64> = (0..n).map(|i| s[(i, 0)]).collect();
        let want = vec![(l, 0.0), (0.97, 0.0), (0.5, 0.3), (0.5, -0.3), (0.01, 0.0)];
        (m, f, want)
    }

    /// The largest distance from a wanted multiplier to the nearest one got.
    fn error(got: &[(f64, f64)], want: &[(f64, f64)]) -> f64 {
        want.iter()
            .map(|w| {
                got.iter()
                    .map(|g| (g.0 - w.0).hypot(g.1 - w.1))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    }

    /// A non-trivial multiplier `1 - 1e-7` beside the trivial one: the deflated multipliers
    /// are exact to 1e-11, so it is inside the unit circle; the plain eigenvalues of `M`
    /// put the pair near 1 apart by the square root of their rounding.
    #[test]
    fn deflation_resolves_a_multiplier_next_to_the_trivial_one() {
        let (m, f, want) = monodromy(1.0 - 1e-7);
        let fl = floquet_deflated(&m, 6, &f);
        assert_eq!(fl.multipliers.len(), 6);
        assert!(fl.trivial_error() < 1e-6, "{:?}", fl.multipliers);
        let e = error(&fl.nontrivial(), &want);
        assert!(
            e < 1e-11,
            "deflated multipliers off by {e:e}: {:?}",
            fl.multipliers
        );
        assert!(
            fl.max_modulus() < 1.0 && fl.n_unstable() == 0,
            "{:?}",
            fl.multipliers
        );
        let plain = error(&floquet(&m, 6, true).nontrivial(), &want);
        assert!(
            plain > 100.0 * e.max(1e-14),
            "plain {plain:e}, deflated {e:e}"
        );
    }

    /// Where the multipliers are well apart, deflated and plain agree to the plain ones'
    /// rounding, which the near-parallel eigenvectors of 1 and 0.6 amplify about 1e3 times
    /// (7.7e-12 from the exact values, against the deflated ones' 1.3e-14).
    #[test]
    fn deflation_agrees_with_the_plain_eigenvalues_where_they_are_well_separated() {
        let (m, f, want) = monodromy(0.6);
        let (plain, defl) = (floquet(&m, 6, true), floquet_deflated(&m, 6, &f));
        let (ed, ep) = (
            error(&defl.nontrivial(), &want),
            error(&plain.nontrivial(), &want),
        );
        assert!(ed < 1e-12 && ep < 1e-10, "deflated {ed:e}, plain {ep:e}");
        assert!(error(&defl.nontrivial(), &plain.nontrivial()) < 1e-10);
        assert!((defl.trivial_error() - plain.trivial_error()).abs() < 1e-15);
    }
}
