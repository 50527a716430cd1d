//! The full model (the compliant stator: Eqs. 9-11 with the contact law of Eqs. 15-16 and
//! exact slip friction, Eqs. 17-19) in the frame rotating at `Omega`,
//! `z = [u, v, theta, u', v', theta']` with `x + i y = (u + i v) e^{i Omega tau}`
//! ([`crate::forward_whirl::rotating_frame`]), where the model is autonomous: the
//! forward whirl is an equilibrium and its Hopf-born whirl a cycle.
//!
//! Two smooth fields, one per contact mode:
//!
//! - **contact** (`rho = |(u, v)| > 1`): `F_n = kappa (rho - 1)` (Eq. 15), the friction force
//!   `mu F_n` opposing slip with the slip law at `v_rel > 0`,
//!   `mu = mu_o - mu_1 v + mu_3 v^3`, `v = v_scale v_rel` (Eqs. 18-19; Coulomb: `mu_1 = mu_3
//!   = 0`), `v_rel = (Omega + theta') R/delta + (x y' - y x') / rho` (Eq. 17);
//! - **free flight** (`rho < 1`): no contact force.
//!
//! Each is evaluated past its own boundary too (the contact field with `F_n < 0`), so that a
//! segment's field is one smooth field up to the located crossing. At `rho = 1` the two
//! agree (`F_n = 0`): the field is continuous, only its Jacobian jumps.
//!
//! Evaluated on [`Dual`] numbers, so the Jacobian of each field is exact to round-off (the
//! variational equations of [`super::full`]); the same field as
//! [`crate::continuation::equilibria::field_in_contact`] and the real field
//! [`crate::continuation::equilibria::field`] (tested), written once more on duals because
//! those take `f64` states.

use super::dual::Dual;
use crate::params::{ParamError, Params};

/// The field of one contact mode at one state, with the contact geometry.
#[derive(Clone, Copy, Debug)]
pub struct FullEval<const N: usize> {
    /// `dz/dtau`.
    pub f: [Dual<N>; 6],
    /// `kappa (rho - 1)`: the normal force in contact, continued (negative) past lift-off.
    pub f_n: Dual<N>,
    /// The slip speed `v_rel` (Eq. 17).
    pub v_rel: Dual<N>,
}

/// The full model's mode fields in the rotating frame, for one parameter set.
#[derive(Clone, Debug)]
pub struct FullField {
    p: Params,
    mu_1: f64,
    mu_3: f64,
}

impl FullField {
    /// The fields for validated parameters (the sign model is ignored: friction is exact).
    pub fn new(mut p: Params) -> Result<Self, ParamError> {
        p.friction.sign = crate::SignModel::Exact;
        p.validate()?;
        let (mu_1, mu_3) = p.friction.law.cubic_coefficients();
        Ok(FullField { p, mu_1, mu_3 })
    }

    /// The parameters (exact sign).
    pub fn params(&self) -> &Params {
        &self.p
    }

    /// The field of the mode `contact` (in contact, or free flight) at `z`.
    pub fn eval<const N: usize>(&self, contact: bool, z: &[Dual<N>; 6]) -> FullEval<N> {
        let p = &self.p;
        let w = p.omega;
        let (u, v, th, du, dv, dth) = (z[0], z[1], z[2], z[3], z[4], z[5]);
        // The inertial velocities of the rotating frame's state (at tau = 0, beta = theta).
        let (dx, dy) = (du - v * w, dv + u * w);
        let rho = (u.sq() + v.sq()).sqrt();
        let (sb, cb) = th.sin_cos();
        let bd = dth + w;
        let bd2 = bd.sq();
        let v_rel = bd * p.r_over_delta + (u * dy - v * dx) / rho;
        let f_n = (rho - 1.0) * p.kappa;
        let zero = Dual::c(0.0);
        let (fx, fy, f_t) = if contact {
            let s = v_rel * p.v_scale;
            let mu = s * (s.sq() * self.mu_3 - self.mu_1) + p.mu_o();
            let f_t = mu * f_n;
            ((f_t * v - f_n * u) / rho, (-(f_t * u) - f_n * v) / rho, f_t)
        } else {
            (zero, zero, zero)
        };
        let a = -2.0 * p.zeta_b * dx - u + p.m_b * bd2 * cb + fx;
        let b = -2.0 * p.zeta_b * dy - v + p.m_b * bd2 * sb + fy;
        let c = -2.0 * p.zeta_t * dth - p.r * p.r * th - p.m_f * f_t;
        let thdd = (c + p.m_t * (a * sb - b * cb)) * (1.0 / (1.0 - p.m_b * p.m_t));
        let xdd = a + p.m_b * sb * thdd;
        let ydd = b - p.m_b * cb * thdd;
        FullEval {
            f: [
                du,
                dv,
                dth,
                xdd + w * w * u + 2.0 * w * dv,
                ydd + w * w * v - 2.0 * w * du,
                thdd,
            ],
            f_n,
            v_rel,
        }
    }

    /// `v_rel` at `z` (Eq. 17), alone: the same operations as [`FullField::eval`]'s, so the
    /// same bits, without the field (the orbit's slip-reversal event evaluates it at every
    /// step's samples).
    #[inline]
    pub fn v_rel(&self, z: &[f64]) -> f64 {
        let w = self.p.omega;
        let (u, v, du, dv, dth) = (z[0], z[1], z[3], z[4], z[5]);
        let (dx, dy) = (du - v * w, dv + u * w);
        let rho = (u * u + v * v).sqrt();
        (dth + w) * self.p.r_over_delta + (u * dy - v * dx) * (1.0 / rho)
    }

    /// The field of mode `contact` at `z`, with `kappa (rho - 1)` and `v_rel`.
    pub fn value(&self, contact: bool, z: &[f64]) -> ([f64; 6], f64, f64) {
        let zd = [0, 1, 2, 3, 4, 5].map(|i| Dual::<0>::c(z[i]));
        let e = self.eval(contact, &zd);
        (e.f.map(|x| x.v), e.f_n.v, e.v_rel.v)
    }

    /// The field of mode `contact` at `z` and its Jacobian (row-major `6 x 6`).
    pub fn jacobian(&self, contact: bool, z: &[f64], f: &mut [f64], jac: &mut [f64]) {
        let zd = [0, 1, 2, 3, 4, 5].map(|i| Dual::<6>::var(z[i], i));
        let e = self.eval(contact, &zd);
        for i in 0..6 {
            f[i] = e.f[i].v;
            jac[i * 6..i * 6 + 6].copy_from_slice(&e.f[i].d);
        }
    }
}

/// `|(u, v)|`, the rotor's radius (`rho = 1`: the stator's surface).
#[inline]
pub fn radius(z: &[f64]) -> f64 {
    z[0].hypot(z[1])
}

/// `rho rho' = u u' + v v'` (zero at an extremum of the radius).
#[inline]
pub fn radial_rate(z: &[f64]) -> f64 {
    z[0] * z[3] + z[1] * z[4]
}

/// `rho^2 phi' = u v' - v u'`, `phi` the whirl angle in the rotating frame
/// (`gamma - Omega tau`): zero at its extrema, the cycles' phase condition.
#[inline]
pub fn angular_rate(z: &[f64]) -> f64 {
    z[0] * z[4] - z[1] * z[3]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::continuation::equilibria::{field, field_in_contact, EqModel};

    fn params(cubic: bool) -> Params {
        let mut p = Params::default().with_mu_o(0.3);
        p.omega = 1.7;
        p.zeta_t = 0.01;
        if cubic {
            p.friction.law = crate::FrictionLaw::Cubic {
                mu_o: 0.3,
                mu_m: 0.2,
                v_m: 0.5,
            };
        }
        p
    }

    /// The dual field is the equilibria's field, which is written on the inertial model
    /// (`FullModel`) through `rotating_frame`: in contact the contact-continued field, in
    /// free flight the real one, to round-off.
    #[test]
    fn the_mode_fields_are_the_models_field_in_the_rotating_frame() {
        for cubic in [false, true] {
            let p = params(cubic);
            let ff = FullField::new(p).unwrap();
            let states = [
                [1.002, 0.3, 0.05, 0.01, -0.02, 0.1],
                [-0.4, 0.95, -0.1, 0.3, 0.2, -0.05],
                [0.6, -0.5, 0.2, -0.1, 0.05, 0.3],
            ];
            for z in states {
                let contact = radius(&z) > 1.0;
                let (f, f_n, v_rel) = ff.value(contact, &z);
                assert_eq!(ff.v_rel(&z).to_bits(), v_rel.to_bits());
                let mut g = [0.0; 6];
                let fn_ref = if contact {
                    field_in_contact(EqModel::Full, &p, 1.0, &z, &mut g).unwrap()
                } else {
                    field(EqModel::Full, &p, 1.0, &z, &mut g).unwrap()
                };
                for i in 0..6 {
                    assert!(
                        (f[i] - g[i]).abs() < 1e-12 * (1.0 + g[i].abs()),
                        "{i}: {f:?} {g:?}"
                    );
                }
                assert!((f_n - p.kappa * (radius(&z) - 1.0)).abs() < 1e-9);
                if contact {
                    assert!((f_n - fn_ref).abs() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn the_dual_jacobians_match_central_differences() {
        let ff = FullField::new(params(true)).unwrap();
        for (z, contact) in [
            ([1.002, 0.3, 0.05, 0.01, -0.02, 0.1], true),
            ([0.6, -0.5, 0.2, -0.1, 0.05, 0.3], false),
        ] {
            let (mut f, mut jac) = ([0.0; 6], [0.0; 36]);
            ff.jacobian(contact, &z, &mut f, &mut jac);
            let fd = crate::stability::central_jacobian(
                |x, out| out.copy_from_slice(&ff.value(contact, x).0),
                &z,
            );
            for k in 0..36 {
                // Central differences, h ~ 6e-6: error ~ h^2 |f'''| ~ 1e-7 kappa-scaled.
                let tol = 1e-6 * (1.0 + fd[k].abs());
                assert!((jac[k] - fd[k]).abs() < tol, "{k}: {} vs {}", jac[k], fd[k]);
            }
        }
    }
}
