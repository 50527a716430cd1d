//! Forward synchronous whirl with continuous contact: the steady states of the rigid-contact
//! model (Eqs. 21-24 without torsion, Eqs. 29-30 with it), their stability from the
//! linearised rigid model (Eqs. 31-35), and the same whirl in the full model with a
//! compliant stator, as an equilibrium in the frame rotating at `Omega`.
//!
//! In steady forward whirl `gamma = Omega tau + gamma_o`, `theta = theta_o`, so
//! `psi = theta_o - gamma_o`, `v_rel = Omega (R/delta + 1)` and, with `mu` evaluated there,
//! Eqs. (12)-(14) give
//!
//! ```text
//! F_n = m_b Omega^2 cos psi + Omega^2 - 1                       (22a)
//! 2 zeta_b Omega = m_b Omega^2 sin psi - mu F_n                 (22b)
//! r^2 theta_o = -m_t Omega^2 sin psi - m_f mu F_n               (30b)
//! ```
//!
//! Eliminating `F_n`: `m_b Omega^2 sqrt(1 + mu^2) sin(psi - phi) = 2 zeta_b Omega +
//! mu (Omega^2 - 1)` with `phi = atan mu`, so `psi = phi + asin A` or `phi + pi - asin A`,
//! `A` the argument of Eq. (24). Since `mu` depends only on `Omega` here, torsion does not
//! move `psi`: it only adds `theta_o`, and `gamma_o = theta_o - psi` (without torsion
//! `gamma_o = -psi`, which is Eq. 23). MODEL.md notes the paper's Eq. (30a) has the sign of
//! `psi` flipped.

use crate::model::{FullModel, Regularised, RigidContactModel};
use crate::ode::OdeSystem;
use crate::params::Params;
use crate::stability::{central_jacobian, central_jacobian_step, eigenvalues, Eigen};
use serde::Serialize;

/// Slip speed of steady forward whirl on the rigid stator, `v_rel = Omega (R/delta + 1)`
/// (the paper's `Omega (R + delta)` in units of `delta omega_b`).
pub fn forward_slip_speed(p: &Params) -> f64 {
    p.omega * (p.r_over_delta + 1.0)
}

/// The friction coefficient in steady forward whirl: the law at the forward slip speed,
/// with the parameters' own treatment of the sign (regularised: `1 - O(1/(delta_f v))` of
/// the exact value), so that the states below are exact equilibria of the models as
/// configured.
pub fn forward_mu(p: &Params) -> f64 {
    p.mu_at(forward_slip_speed(p))
}

/// Eq. (24): the argument `A` of the arcsine; forward whirl exists where `|A| < 1`, with a
/// fold where `|A| = 1`.
pub fn existence_argument(p: &Params) -> f64 {
    let mu = forward_mu(p);
    let w = p.omega;
    (2.0 * p.zeta_b * w + mu * (w * w - 1.0)) / (p.m_b * w * w * (1.0 + mu * mu).sqrt())
}

/// One steady forward-whirl state of the rigid-contact model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ForwardWhirl {
    /// Phase `gamma_o` of the whirl, wrapped to `(-pi, pi]`.
    pub gamma_o: f64,
    /// Steady twist `theta_o` (0 without torsion).
    pub theta_o: f64,
    /// `psi = theta_o - gamma_o`, the angle of the imbalance ahead of the whirl.
    pub psi: f64,
    /// Normal force, Eq. (22a); lift-off where it is not positive.
    pub f_n: f64,
    /// Friction coefficient in effect.
    pub mu: f64,
    /// Which root of the arcsine: 0 for `psi = phi + asin A`, 1 for `phi + pi - asin A`.
    pub branch: u8,
}

impl ForwardWhirl {
    /// The rigid-model state `[gamma, theta, gamma', theta']` of this whirl at `tau = 0`.
    pub fn state(&self, p: &Params) -> [f64; 4] {
        [self.gamma_o, self.theta_o, p.omega, 0.0]
    }
}

fn wrap(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut w = a.rem_euclid(two_pi);
    if w > std::f64::consts::PI {
        w -= two_pi;
    }
    w
}

/// Both steady forward-whirl states (Eq. 23 and its torsional version, Eq. 30), whatever
/// the sign of `F_n` (the caller decides lift-off); empty where Eq. (24) fails. With
/// `torsion = false`, `theta_o = 0` (the paper's Section 3, `k -> infinity`).
pub fn forward_whirl_states(p: &Params, torsion: bool) -> Vec<ForwardWhirl> {
    let a = existence_argument(p);
    // (NaN arguments fail the test too.)
    if a.is_nan() || a.abs() > 1.0 || p.omega <= 0.0 {
        return Vec::new();
    }
    let mu = forward_mu(p);
    let phi = mu.atan();
    let w2 = p.omega * p.omega;
    let asin = a.asin();
    let mut out = Vec::with_capacity(2);
    for (branch, psi) in [(0u8, phi + asin), (1u8, phi + std::f64::consts::PI - asin)] {
        let f_n = p.m_b * w2 * psi.cos() + w2 - 1.0;
        let theta_o = if torsion {
            (-p.m_t * w2 * psi.sin() - p.m_f * mu * f_n) / (p.r * p.r)
        } else {
            0.0
        };
        out.push(ForwardWhirl {
            gamma_o: wrap(theta_o - psi),
            theta_o,
            psi: wrap(psi),
            f_n,
            mu,
            branch,
        });
        if a.abs() == 1.0 {
            break; // the fold: both roots coincide
        }
    }
    out
}

/// Eigenvalues of the rigid-contact model (with torsion) linearised at a forward whirl,
/// Eqs. (31)-(35): the Jacobian of the 4-state model at `tau = 0`, which equals that of
/// the autonomous system in the rotating variables `gamma_hat = gamma - Omega tau`.
pub fn rigid_stability(p: &Params, w: &ForwardWhirl) -> Result<Eigen, crate::ParamError> {
    let model = RigidContactModel::new(*p)?;
    let sys = Regularised::new(&model);
    let y = w.state(p);
    let jac = central_jacobian(|y, f| sys.rhs(0.0, y, f), &y);
    Ok(eigenvalues(&jac, 4))
}

/// The rigid-contact model without torsion (Section 3): `gamma'' + 2 zeta_b gamma' =
/// m_b Omega^2 sin psi - mu F_n` with `psi = Omega tau - gamma` and `F_n` from Eq. (22a)'s
/// unsteady form. Eigenvalues of its 2x2 Jacobian at the whirl, in `(gamma_hat, gamma')`.
pub fn rigid_stability_no_torsion(p: &Params, w: &ForwardWhirl) -> Eigen {
    // mu follows the slip speed Omega R/delta + gamma' (it matters for the cubic law).
    let f = |y: &[f64], out: &mut [f64]| {
        // y = [gamma_hat, gamma_hat'], psi = -gamma_hat, gamma' = Omega + gamma_hat'.
        let psi = -y[0];
        let dg = p.omega + y[1];
        let mu = p
            .friction
            .law
            .mu_slip(p.v_scale * (p.omega * p.r_over_delta + dg));
        let f_n = p.m_b * p.omega * p.omega * psi.cos() + dg * dg - 1.0;
        out[0] = y[1];
        out[1] = -2.0 * p.zeta_b * dg + p.m_b * p.omega * p.omega * psi.sin() - mu * f_n;
    };
    let jac = central_jacobian(f, &[w.gamma_o, 0.0]);
    eigenvalues(&jac, 2)
}

/// The steady forward whirl of the full model (compliant stator), an equilibrium of the
/// full model written in the frame rotating at `Omega`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CompliantWhirl {
    /// Radius `rho_o` (> 1: the stator is indented by `F_n / kappa`).
    pub rho_o: f64,
    /// Phase `gamma_o` at `tau = 0`.
    pub gamma_o: f64,
    /// Steady twist `theta_o`.
    pub theta_o: f64,
    /// Normal force `kappa (rho_o - 1)`.
    pub f_n: f64,
}

impl CompliantWhirl {
    /// The full-model (inertial) state `[x, y, theta, x', y', theta']` at `tau = 0`.
    pub fn state(&self, p: &Params) -> [f64; 6] {
        let (s, c) = self.gamma_o.sin_cos();
        let (x, y) = (self.rho_o * c, self.rho_o * s);
        [x, y, self.theta_o, -p.omega * y, p.omega * x, 0.0]
    }
}

/// The full model's vector field in the frame rotating at `Omega`, state
/// `z = [u, v, theta, u', v', theta']` with `x + i y = (u + i v) e^{i Omega tau}`.
/// By the rotational symmetry of the model it is autonomous:
/// `z' = T0^{-1} (f(0, T0 z) - T0' z)`, which gives the inertial accelerations plus the
/// centrifugal `Omega^2 q` and Coriolis `-2 Omega S q'` terms.
pub fn rotating_rhs(sys: &Regularised<'_, FullModel>, omega: f64, z: &[f64], out: &mut [f64]) {
    rotating_frame(omega, z, out, |y, f| sys.rhs(0.0, y, f));
}

/// [`rotating_rhs`] for any inertial field: `z` to the inertial state `y` at `tau = 0`,
/// `inertial(y, f)` writing the inertial field `f` (its value returned), and `f` back to
/// the rotating frame in `out`.
pub fn rotating_frame<R>(
    omega: f64,
    z: &[f64],
    out: &mut [f64],
    inertial: impl FnOnce(&[f64; 6], &mut [f64; 6]) -> R,
) -> R {
    let (u, v, du, dv) = (z[0], z[1], z[3], z[4]);
    let y = [u, v, z[2], du - omega * v, dv + omega * u, z[5]];
    let mut f = [0.0; 6];
    let r = inertial(&y, &mut f);
    out[0] = du;
    out[1] = dv;
    out[2] = z[5];
    out[3] = f[3] + omega * omega * u + 2.0 * omega * dv;
    out[4] = f[4] + omega * omega * v - 2.0 * omega * du;
    out[5] = f[5];
    r
}

/// A difference step that keeps a point at radius `rho > 1` on the contact side of the
/// kink of Eq. (15).
fn kink_step(rho: f64) -> f64 {
    f64::EPSILON.cbrt().min(0.05 * (rho - 1.0).abs()).max(1e-12)
}

/// Newton's method for the full model's steady forward whirl, from the rigid-model whirl
/// `guess` (radius `1 + F_n / kappa`). `None` if Newton does not converge to a state in
/// contact.
pub fn compliant_whirl(p: &Params, guess: &ForwardWhirl) -> Option<CompliantWhirl> {
    let model = FullModel::new(*p).ok()?;
    let sys = Regularised::new(&model);
    let rho0 = 1.0 + guess.f_n.max(0.0) / p.kappa;
    let mut q = [
        rho0 * guess.gamma_o.cos(),
        rho0 * guess.gamma_o.sin(),
        guess.theta_o,
    ];
    let residual = |q: &[f64], r: &mut [f64]| {
        let z = [q[0], q[1], q[2], 0.0, 0.0, 0.0];
        let mut out = [0.0; 6];
        rotating_rhs(&sys, p.omega, &z, &mut out);
        r.copy_from_slice(&out[3..6]);
    };
    let mut r = [0.0; 3];
    for _ in 0..50 {
        residual(&q, &mut r);
        let norm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm < 1e-12 * p.kappa.max(1.0) {
            let rho_o = q[0].hypot(q[1]);
            if rho_o <= 1.0 {
                return None;
            }
            return Some(CompliantWhirl {
                rho_o,
                gamma_o: q[1].atan2(q[0]),
                theta_o: q[2],
                f_n: p.kappa * (rho_o - 1.0),
            });
        }
        // Difference steps well inside the contact (the kink of F_n at rho = 1).
        let rho = q[0].hypot(q[1]);
        let jac = central_jacobian_step(residual, &q, kink_step(rho));
        let step = crate::stability::solve_dense(&jac, &r, 3)?;
        for i in 0..3 {
            q[i] -= step[i];
        }
        if !q.iter().all(|v| v.is_finite()) {
            return None;
        }
    }
    None
}

/// Eigenvalues of the full model linearised at its steady forward whirl, in the rotating
/// frame (6 eigenvalues: the rigid model's four plus the stator's contact mode).
pub fn compliant_stability(p: &Params, w: &CompliantWhirl) -> Result<Eigen, crate::ParamError> {
    let model = FullModel::new(*p)?;
    let sys = Regularised::new(&model);
    let (s, c) = w.gamma_o.sin_cos();
    let z = [w.rho_o * c, w.rho_o * s, w.theta_o, 0.0, 0.0, 0.0];
    let jac = central_jacobian_step(
        |z, out| rotating_rhs(&sys, p.omega, z, out),
        &z,
        kink_step(w.rho_o),
    );
    Ok(eigenvalues(&jac, 6))
}
