//! The boundary curves of the forward-whirl maps, solved directly (not read off a grid):
//!
//! - the lift-off lines, `F_n = 0`. With Eq. (22a) `F_n = 0` gives
//!   `cos psi = (1 - Omega^2)/(m_b Omega^2)` and Eq. (22b) `sin psi = 2 zeta_b/(m_b Omega)`,
//!   whatever `mu`; so the lift-off set is the vertical lines at the positive roots of
//!   `4 zeta_b^2 Omega^2 + (1 - Omega^2)^2 = m_b^2 Omega^4`, a quadratic in `s = Omega^2`:
//!   `(m_b^2 - 1) s^2 + (2 - 4 zeta_b^2) s - 1 = 0`. (Torsion does not move `psi`, so the
//!   same lines bound the torsional map.)
//! - the fold curve `mu_fold(Omega)`, where `|A| = 1` in Eq. (24) and the two roots of
//!   Eq. (23) coincide: `(2 zeta_b Omega + mu (Omega^2 - 1))^2 = m_b^2 Omega^4 (1 + mu^2)`,
//!   a quadratic in the effective `mu` at the forward slip speed, which is affine in `mu_o`
//!   for both laws (the cubic's `mu_1`, `mu_3` are linear in `mu_o - mu_m`); each root is
//!   then polished by Newton's method on `A(mu_o) = +-1` with the friction as configured.

use super::synchronous::sync_cell;
use super::MapBase;
use crate::forward_whirl::{existence_argument, forward_mu};
use serde::Serialize;

/// One lift-off line `Omega = omega` (where the root with `F_n = 0` sits).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LiftOffLine {
    /// The drive speed of the line.
    pub omega: f64,
    /// `psi` there (`atan2(2 zeta_b/(m_b Omega), (1 - Omega^2)/(m_b Omega^2))`).
    pub psi: f64,
    /// Residual of `4 zeta_b^2 Omega^2 + (1 - Omega^2)^2 - m_b^2 Omega^4`.
    pub residual: f64,
}

fn lift_off_residual(zeta_b: f64, m_b: f64, w: f64) -> f64 {
    let s = w * w;
    4.0 * zeta_b * zeta_b * s + (1.0 - s) * (1.0 - s) - m_b * m_b * s * s
}

/// Real roots of `a x^2 + b x + c = 0` (stable formulas; `a = 0` allowed).
pub fn quadratic_roots(a: f64, b: f64, c: f64) -> Vec<f64> {
    if a == 0.0 {
        return if b != 0.0 { vec![-c / b] } else { Vec::new() };
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return Vec::new();
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let mut r = Vec::with_capacity(2);
    if q != 0.0 {
        r.push(q / a);
        r.push(c / q);
    } else {
        r.push(0.0);
    }
    r.sort_by(f64::total_cmp);
    r.dedup();
    r
}

/// The lift-off lines for damping `zeta_b` and imbalance `m_b`, in increasing `Omega`,
/// each polished by Newton's method to a relative step below 1e-14.
pub fn lift_off_lines(zeta_b: f64, m_b: f64) -> Vec<LiftOffLine> {
    let a = m_b * m_b - 1.0;
    let b = 2.0 - 4.0 * zeta_b * zeta_b;
    let mut out = Vec::new();
    for s in quadratic_roots(a, b, -1.0) {
        if s.is_nan() || s <= 0.0 {
            continue;
        }
        let mut w = s.sqrt();
        for _ in 0..20 {
            let g = lift_off_residual(zeta_b, m_b, w);
            let s = w * w;
            let dg = 8.0 * zeta_b * zeta_b * w - 4.0 * w * (1.0 - s) - 4.0 * m_b * m_b * s * w;
            if dg == 0.0 {
                break;
            }
            let step = g / dg;
            w -= step;
            if step.abs() <= 1e-15 * w.abs() {
                break;
            }
        }
        let s = w * w;
        out.push(LiftOffLine {
            omega: w,
            psi: (2.0 * zeta_b / (m_b * w)).atan2((1.0 - s) / (m_b * s)),
            residual: lift_off_residual(zeta_b, m_b, w),
        });
    }
    out.sort_by(|x, y| x.omega.total_cmp(&y.omega));
    out
}

/// Whether the root with `F_n = 0` on the lift-off line at `omega` is the stable root of
/// Eq. (23) for this `mu_o` (eigenvalues of the 2x2 rigid model); `None` if no root there.
pub fn lift_off_on_stable_root(base: &MapBase, omega: f64, mu_o: f64) -> Option<bool> {
    let c = sync_cell(base, omega, mu_o);
    let (k, _) = c
        .roots
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.whirl.f_n.abs().total_cmp(&b.1.whirl.f_n.abs()))?;
    Some(c.stable == Some(k))
}

/// A point of the fold curve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FoldPoint {
    /// Drive speed.
    pub omega: f64,
    /// `mu_o` on the fold.
    pub mu_o: f64,
    /// The effective `mu` there (at the forward slip speed).
    pub mu: f64,
    /// `+1` where `A = 1`, `-1` where `A = -1`.
    pub sign: f64,
    /// `|A - sign|` after polishing.
    pub residual: f64,
}

/// The fold points at one `Omega` with `mu_o >= 0` (0, 1 or 2 of them), by `mu_o`.
pub fn fold_points(base: &MapBase, omega: f64) -> Vec<FoldPoint> {
    let p0 = base.at(omega, 0.0);
    let (zb, mb) = (p0.zeta_b, p0.m_b);
    let w = omega;
    if w.is_nan() || w <= 0.0 {
        return Vec::new();
    }
    let a_of = |mu_o: f64| existence_argument(&base.at(omega, mu_o));
    // mu_eff(mu_o) = c0 + c1 mu_o.
    let c0 = forward_mu(&p0);
    let c1 = forward_mu(&base.at(omega, 1.0)) - c0;
    let s = w * w;
    let qa = (s - 1.0) * (s - 1.0) - mb * mb * s * s;
    let qb = 4.0 * zb * w * (s - 1.0);
    let qc = 4.0 * zb * zb * s - mb * mb * s * s;
    let mut out = Vec::new();
    for mu in quadratic_roots(qa, qb, qc) {
        if c1 == 0.0 {
            continue;
        }
        let mut mu_o = (mu - c0) / c1;
        if !(mu_o.is_finite() && mu_o >= -1e-12) {
            continue;
        }
        mu_o = mu_o.max(0.0);
        let sign = if a_of(mu_o) >= 0.0 { 1.0 } else { -1.0 };
        // Newton polish on A(mu_o) = sign.
        for _ in 0..30 {
            let r = a_of(mu_o) - sign;
            if r.abs() < 1e-14 {
                break;
            }
            let h = 1e-7 * mu_o.abs().max(1e-3);
            let d = (a_of(mu_o + h) - a_of((mu_o - h).max(0.0))) / (mu_o + h - (mu_o - h).max(0.0));
            if d == 0.0 || !d.is_finite() {
                break;
            }
            mu_o = (mu_o - r / d).max(0.0);
        }
        let residual = (a_of(mu_o) - sign).abs();
        out.push(FoldPoint {
            omega,
            mu_o,
            mu: forward_mu(&base.at(omega, mu_o)),
            sign,
            residual,
        });
    }
    out.sort_by(|x, y| x.mu_o.total_cmp(&y.mu_o));
    out
}
