//! Starting a cycle branch at a Hopf point of the forward whirl (branch switching along the
//! critical eigenvector).
//!
//! At the Hopf point `p_H` the Jacobian `A` of the slip field at the whirl `z_e` has the
//! pair `+- i w`, eigenvector `v`. The cycle born there is, to first order in its amplitude
//! `eps`, `z(t) = z_e + eps Re(v e^{i w t})`, period `2 pi / w`, at `p = p_H + O(eps^2)`.
//! `v` is rotated so that `t = 0` is a maximum of `gamma - Omega tau` (the phase condition
//! `gamma' = Omega`, with `gamma''` < 0). The first cycle is then solved for exactly with
//! the amplitude fixed instead of the parameter: the shooting equations plus
//! `<e, z0 - z_e> = eps` (`e = Re v / |Re v|^2`) in the unknowns `(z0, T, p)`. That works on
//! either side of the Hopf point, sub- or supercritical, without the Lyapunov coefficient.

use super::field::RigidField;
use super::rigid::RigidCycles;
use super::shooting::Shooting;
use crate::continuation::{ContinuationError, ContinuationProblem};
use crate::forward_whirl::forward_whirl_states;
use crate::stability::{eigenvalues, solve_dense, Eigen};
use crate::stick_slip::Mode;

/// A Hopf point of the forward whirl.
#[derive(Clone, Debug, PartialEq)]
pub struct HopfPoint {
    /// Parameter value.
    pub p: f64,
    /// The whirl there, `z = [psi, theta, gamma', theta']`.
    pub z_eq: [f64; 4],
    /// Frequency `w` of the critical pair.
    pub frequency: f64,
    /// Critical eigenvector, real and imaginary parts, phased as the module doc says.
    pub v_re: [f64; 4],
    /// Imaginary part.
    pub v_im: [f64; 4],
    /// Which root of Eq. (30) (0 or 1, as [`crate::forward_whirl::ForwardWhirl::branch`]).
    pub root: u8,
}

/// The forward whirl of root `root` at the field's parameters, Newton-polished on the slip
/// field; `None` where it does not exist or `F_n <= 0`.
pub fn whirl(field: &RigidField, root: u8) -> Option<[f64; 4]> {
    let p = field.params();
    let w = forward_whirl_states(p, true)
        .into_iter()
        .find(|w| w.branch == root && w.f_n > 0.0)?;
    let mut z = [w.theta_o - w.gamma_o, w.theta_o, p.omega, 0.0];
    for _ in 0..20 {
        let (mut f, mut j) = ([0.0; 4], [0.0; 16]);
        field.jacobian(Mode::SlipPositive, &z, &mut f, &mut j);
        let neg: Vec<f64> = f.iter().map(|x| -x).collect();
        let dz = solve_dense(&j, &neg, 4)?;
        for i in 0..4 {
            z[i] += dz[i];
        }
        if dz.iter().map(|x| x.abs()).fold(0.0, f64::max) < 1e-15 * (1.0 + z[0].abs()) {
            break;
        }
    }
    (field.value(Mode::SlipPositive, &z).1 > 0.0).then_some(z)
}

/// Eigenvalues and Jacobian of the slip field at `z`.
pub fn spectrum(field: &RigidField, z: &[f64; 4]) -> (Eigen, [f64; 16]) {
    let (mut f, mut j) = ([0.0; 4], [0.0; 16]);
    field.jacobian(Mode::SlipPositive, z, &mut f, &mut j);
    (eigenvalues(&j, 4), j)
}

/// The Hopf point in `[lo, hi]` (a sign change of the whirl's spectral abscissa, by
/// bisection to `tol`), on whichever root changes sign; `None` without one.
pub fn locate_hopf(sys: &RigidCycles, lo: f64, hi: f64, tol: f64) -> Option<HopfPoint> {
    let abscissa = |p: f64, root: u8| -> Option<f64> {
        let field = sys.field(p).ok()?;
        let z = whirl(&field, root)?;
        Some(spectrum(&field, &z).0.max_re())
    };
    for root in [0u8, 1] {
        let (Some(fa), Some(fb)) = (abscissa(lo, root), abscissa(hi, root)) else {
            continue;
        };
        if (fa < 0.0) == (fb < 0.0) {
            continue;
        }
        let (mut a, mut b) = (lo, hi);
        while (b - a).abs() > tol {
            let m = 0.5 * (a + b);
            let fm = abscissa(m, root)?;
            if (fm < 0.0) == (fa < 0.0) {
                a = m;
            } else {
                b = m;
            }
        }
        return hopf_at(sys, 0.5 * (a + b), root);
    }
    None
}

/// The Hopf point nearest `v`: the whirl's spectral abscissa (either root) sampled at
/// `v +- k step` for `k` up to `reach / step` (where the whirl exists in contact), the
/// nearest sign change bisected to `tol`; `None` without one.
pub fn nearest_hopf(
    sys: &RigidCycles,
    v: f64,
    reach: f64,
    step: f64,
    tol: f64,
) -> Option<HopfPoint> {
    let abscissa = |p: f64, root: u8| -> Option<f64> {
        let field = sys.field(p).ok()?;
        let z = whirl(&field, root)?;
        Some(spectrum(&field, &z).0.max_re())
    };
    let n = (reach / step).ceil() as usize;
    for k in 0..n {
        for side in [1.0, -1.0] {
            let (a, b) = (v + side * k as f64 * step, v + side * (k + 1) as f64 * step);
            for root in [0u8, 1] {
                if let (Some(fa), Some(fb)) = (abscissa(a, root), abscissa(b, root)) {
                    if (fa < 0.0) != (fb < 0.0) {
                        if let Some(h) = locate_hopf(sys, a.min(b), a.max(b), tol) {
                            return Some(h);
                        }
                    }
                }
            }
        }
    }
    None
}

/// The whirl, critical frequency and eigenvector at `p` (taken as the Hopf point).
pub fn hopf_at(sys: &RigidCycles, p: f64, root: u8) -> Option<HopfPoint> {
    let field = sys.field(p).ok()?;
    let z = whirl(&field, root)?;
    let (eig, jac) = spectrum(&field, &z);
    let w = eig.im[0].abs();
    if w == 0.0 {
        return None;
    }
    let (re, im) = complex_eigenvector(&jac, 4, w)?;
    let x: Vec<f64> = re.into_iter().chain(im).collect();
    // Rotate: v2 -> i |v2| (gamma' = Omega at t = 0, falling).
    let (a2, b2) = (x[2], x[6]);
    let m2 = a2.hypot(b2);
    let (cr, ci) = (b2 / m2, a2 / m2); // i |v2| / v2 = (b2 + i a2) / |v2|
    let mut v_re = [0.0; 4];
    let mut v_im = [0.0; 4];
    for k in 0..4 {
        v_re[k] = x[k] * cr - x[k + 4] * ci;
        v_im[k] = x[k] * ci + x[k + 4] * cr;
    }
    Some(HopfPoint {
        p,
        z_eq: z,
        frequency: w,
        v_re,
        v_im,
        root,
    })
}

/// The eigenvector `a + i b` of the `n x n` matrix `jac` (row-major) for its eigenvalue
/// `i w` (or nearest to it): inverse iteration on `A - i w' I` with `w'` slightly off `w`,
/// in the real `2n x 2n` form `[[A, w' I], [-w' I, A]] [a; b]`. Returns `(a, b)`,
/// normalised to `|a|^2 + |b|^2 = 1`, or `None` where the shifted matrix is singular to
/// working precision.
pub fn complex_eigenvector(jac: &[f64], n: usize, w: f64) -> Option<(Vec<f64>, Vec<f64>)> {
    let s = w * (1.0 + 1e-9);
    let m = 2 * n;
    let mut big = vec![0.0; m * m];
    for i in 0..n {
        for j in 0..n {
            big[i * m + j] = jac[i * n + j];
            big[(i + n) * m + j + n] = jac[i * n + j];
        }
        big[i * m + i + n] = s; // (A - i s)(a + i b): real A a + s b, imaginary A b - s a
        big[(i + n) * m + i] = -s;
    }
    let mut x: Vec<f64> = (0..m)
        .map(|k| [1.0, 0.3, -0.2, 0.5, 0.1, -0.4, 0.7, 0.2][k % 8])
        .collect();
    for _ in 0..3 {
        x = solve_dense(&big, &x, m)?;
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        x.iter_mut().for_each(|v| *v /= norm);
    }
    let b = x.split_off(n);
    Some((x, b))
}

/// The first cycle of the branch born at `h`, amplitude `eps` along `Re v` (normalised to
/// `|v| = 1`): `(u = (z0, T), p)`, solved to `tol`.
pub fn first_cycle(
    sys: &RigidCycles,
    h: &HopfPoint,
    eps: f64,
    tol: f64,
) -> Result<(Vec<f64>, f64), ContinuationError> {
    let mut u: Vec<f64> = (0..4).map(|i| h.z_eq[i] + eps * h.v_re[i]).collect();
    u.push(std::f64::consts::TAU / h.frequency);
    solve_at_amplitude(sys, h, eps, u, h.p, tol)
}

/// The cycle with amplitude `<e, z0 - z_e> = eps` (module doc) by Newton from `(u, p)`.
pub fn solve_at_amplitude(
    sys: &RigidCycles,
    h: &HopfPoint,
    eps: f64,
    mut u: Vec<f64>,
    mut p: f64,
    tol: f64,
) -> Result<(Vec<f64>, f64), ContinuationError> {
    let e2: f64 = h.v_re.iter().map(|x| x * x).sum();
    let prob = Shooting(sys.clone());
    let (mut ju, mut jp, mut f) = ([0.0; 25], [0.0; 5], [0.0; 5]);
    for _ in 0..30 {
        prob.residual(&u, p, &mut f)?;
        prob.jacobian(&u, p, &mut ju, &mut jp)?;
        let mut a = [0.0; 36];
        let mut rhs = [0.0; 6];
        for i in 0..5 {
            a[i * 6..i * 6 + 5].copy_from_slice(&ju[i * 5..i * 5 + 5]);
            a[i * 6 + 5] = jp[i];
            rhs[i] = -f[i];
        }
        let mut c = -eps;
        for k in 0..4 {
            a[30 + k] = h.v_re[k] / e2;
            c += h.v_re[k] / e2 * (u[k] - h.z_eq[k]);
        }
        rhs[5] = -c;
        let d = solve_dense(&a, &rhs, 6).ok_or(ContinuationError::Singular)?;
        for i in 0..5 {
            u[i] += d[i];
        }
        p += d[5];
        let norm = d.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm < tol {
            return Ok((u, p));
        }
    }
    Err(ContinuationError::NoConvergence {
        iterations: 30,
        residual: f.iter().map(|x| x * x).sum::<f64>().sqrt(),
    })
}
