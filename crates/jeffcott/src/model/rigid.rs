//! The rigid-stator (rigid-contact) reduced model of Sections 3-4: `rho = 1` held, `F_n` a
//! constraint force, re-derived from the polar Eqs. (12)-(14) as MODEL.md fixes it.

use super::ContactModel;
use crate::params::{ParamError, Params};

/// The rigid-contact model. State `[gamma, theta, gamma', theta']`;
/// `psi = Omega tau - gamma + theta`.
///
/// With `rho = 1` the polar equations read
///
/// ```text
/// F_n     = m_b (Omega+theta')^2 cos psi + m_b theta'' sin psi + gamma'^2 - 1        (12)
/// gamma'' + 2 zeta_b gamma' = m_b (Omega+theta')^2 sin psi - m_b theta'' cos psi - mu F_n  (13)
/// theta'' + 2 zeta_t theta' + r^2 theta = -m_t gamma'^2 sin psi - m_t gamma'' cos psi
///                                         - m_f mu F_n                                (14)
/// ```
///
/// linear in `(gamma'', theta'', F_n)` for given `mu`. Eliminating `F_n` and `gamma''`:
/// `theta'' D = S - m_t cos psi (Q - mu P) - m_f mu P`, with
/// `D = 1 - m_b m_t cos psi (cos psi + mu sin psi) + mu m_b m_f sin psi`, `P`, `Q`, `S` the
/// acceleration-free parts of (12), (13), (14). `D` stays near 1 for the paper's groups; it
/// vanishes only for friction coefficients of order `1/(m_b m_f) = 10` (a Painleve-type
/// paradox), where the right-hand side is NaN and the integrator reports a non-finite
/// state. The model is valid while `F_n >= 0`; below that the rotor lifts off.
#[derive(Clone, Debug)]
pub struct RigidContactModel {
    p: Params,
}

impl RigidContactModel {
    /// The model with validated parameters.
    pub fn new(p: Params) -> Result<Self, ParamError> {
        p.validate()?;
        Ok(RigidContactModel { p })
    }

    /// The constraint force `F_n` of Eq. (12) and the accelerations `(gamma'', theta'')`
    /// at `(t, y)` for friction coefficient `mu`.
    #[inline]
    pub fn solve(&self, t: f64, y: &[f64], mu: f64) -> (f64, f64, f64) {
        let p = &self.p;
        let RigidTerms { s, c, pp, q, ss } = self.terms(t, y);
        let d = 1.0 - p.m_b * p.m_t * c * (c + mu * s) + mu * p.m_b * p.m_f * s;
        let thdd = if d.abs() > 1e-12 {
            (ss - p.m_t * c * (q - mu * pp) - p.m_f * mu * pp) / d
        } else {
            f64::NAN
        };
        let gdd = q - mu * pp - p.m_b * (c + mu * s) * thdd;
        let f_n = pp + p.m_b * s * thdd;
        (f_n, gdd, thdd)
    }
}

/// The acceleration-free parts of Eqs. (12)-(14) at a state: `sin psi`, `cos psi`, and
/// `P`, `Q`, `S` (see [`RigidContactModel`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct RigidTerms {
    pub s: f64,
    pub c: f64,
    pub pp: f64,
    pub q: f64,
    pub ss: f64,
}

impl RigidContactModel {
    /// `sin psi`, `cos psi`, `P`, `Q`, `S` at `(t, y)`: shared by [`RigidContactModel::solve`]
    /// (slip, given `mu`) and the stick constraint (`crate::stick_slip`).
    #[inline]
    pub(crate) fn terms(&self, t: f64, y: &[f64]) -> RigidTerms {
        let p = &self.p;
        let (g, th, dg, dth) = (y[0], y[1], y[2], y[3]);
        let psi = p.omega * t - g + th;
        let (s, c) = psi.sin_cos();
        let bd = p.omega + dth;
        RigidTerms {
            s,
            c,
            pp: p.m_b * bd * bd * c + dg * dg - 1.0,
            q: -2.0 * p.zeta_b * dg + p.m_b * bd * bd * s,
            ss: -2.0 * p.zeta_t * dth - p.r * p.r * th - p.m_t * dg * dg * s,
        }
    }
}

impl ContactModel for RigidContactModel {
    fn dim(&self) -> usize {
        4
    }

    fn params(&self) -> &Params {
        &self.p
    }

    fn state_names(&self) -> &'static [&'static str] {
        &["gamma", "theta", "dgamma", "dtheta"]
    }

    #[inline]
    fn rhs_mu(&self, t: f64, y: &[f64], mu: f64, dy: &mut [f64]) -> f64 {
        let (f_n, gdd, thdd) = self.solve(t, y, mu);
        dy[0] = y[2];
        dy[1] = y[3];
        dy[2] = gdd;
        dy[3] = thdd;
        f_n
    }

    /// Eq. (17) with `rho = 1`: `v_rel = (Omega + theta') R/delta + gamma'`.
    #[inline]
    fn v_rel(&self, y: &[f64]) -> f64 {
        (self.p.omega + y[3]) * self.p.r_over_delta + y[2]
    }

    fn grad_v_rel(&self, _y: &[f64], g: &mut [f64]) {
        g.copy_from_slice(&[0.0, 0.0, 1.0, self.p.r_over_delta]);
    }

    fn in_contact(&self, _y: &[f64]) -> bool {
        true
    }

    fn rho(&self, _y: &[f64]) -> f64 {
        1.0
    }

    fn gamma_dot(&self, y: &[f64]) -> f64 {
        y[2]
    }

    fn gamma(&self, y: &[f64]) -> f64 {
        y[0]
    }
}
