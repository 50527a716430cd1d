//! The rigid-contact model in the frame `z = [psi, theta, gamma', theta']`
//! ([`crate::dynamics::frame::PsiFrame`]) with *exact* friction, one smooth vector field per
//! mode of the contact (MODEL.md, Eqs. 12-14 and 17-19):
//!
//! - slip with sign `s = +-1` of `v_rel`: `mu = mu_o s - mu_1 v + mu_3 v^3`, `v = v_scale v_rel`,
//!   then `D theta'' = S - m_t cos psi (Q - mu P) - m_f mu P`,
//!   `gamma'' = Q - mu P - m_b (cos psi + mu sin psi) theta''`, `F_n = P + m_b sin psi theta''`
//!   ([`crate::RigidContactModel::solve`]);
//! - stick (`v_rel = 0` held): `gamma' = -(Omega + theta') R/delta`, the friction force an
//!   unknown, `theta'' (1 - m_t (R/delta) cos psi + m_f (R/delta - m_b cos psi)) = S - m_f Q`,
//!   `gamma'' = -(R/delta) theta''`, `mu_needed = (Q + (R/delta - m_b cos psi) theta'') / F_n`
//!   ([`crate::stick_slip`]'s rolling constraint). In stick the stored `gamma'` is ignored and
//!   replaced by the rolling velocity, so the Jacobian is that of the reduced 3-state field
//!   embedded in 4 states (`d gamma' = -(R/delta) d theta'`).
//!
//! Evaluated on [`Dual`] numbers, so the Jacobian of each field is exact to round-off.

use super::dual::Dual;
use crate::model::RigidContactModel;
use crate::params::{ParamError, Params};
use crate::stick_slip::Mode;

/// The field of one mode at one state, with the normal force and friction coefficient.
#[derive(Clone, Copy, Debug)]
pub struct ModeEval<const N: usize> {
    /// `dz/dtau`.
    pub f: [Dual<N>; 4],
    /// Normal force `F_n` (Eq. 12).
    pub f_n: Dual<N>,
    /// Friction coefficient (`mu_needed` in stick).
    pub mu: Dual<N>,
}

/// The rigid model's mode fields for one parameter set.
#[derive(Clone, Debug)]
pub struct RigidField {
    p: Params,
    model: RigidContactModel,
    mu_1: f64,
    mu_3: f64,
}

impl RigidField {
    /// The fields for validated parameters (the sign model is ignored: friction is exact).
    pub fn new(mut p: Params) -> Result<Self, ParamError> {
        p.friction.sign = crate::SignModel::Exact;
        let model = RigidContactModel::new(p)?;
        let (mu_1, mu_3) = p.friction.law.cubic_coefficients();
        Ok(RigidField {
            p,
            model,
            mu_1,
            mu_3,
        })
    }

    /// The parameters (exact sign).
    pub fn params(&self) -> &Params {
        &self.p
    }

    /// The rigid model with exact friction (for the Filippov decision).
    pub fn model(&self) -> &RigidContactModel {
        &self.model
    }

    /// Eq. (17) with `rho = 1`: `v_rel = (Omega + theta') R/delta + gamma'`.
    #[inline]
    pub fn v_rel(&self, z: &[f64]) -> f64 {
        (self.p.omega + z[3]) * self.p.r_over_delta + z[2]
    }

    /// Gradient of `v_rel` in `z`.
    pub fn grad_v_rel(&self) -> [f64; 4] {
        [0.0, 0.0, 1.0, self.p.r_over_delta]
    }

    /// `gamma'` of rolling contact (`v_rel = 0`) at twist rate `theta'`.
    #[inline]
    pub fn rolling(&self, dtheta: f64) -> f64 {
        -(self.p.omega + dtheta) * self.p.r_over_delta
    }

    /// `z` as the mode sees it: in stick `gamma'` is the rolling velocity.
    #[inline]
    pub fn effective(&self, mode: Mode, z: &[f64]) -> [f64; 4] {
        let mut e = [z[0], z[1], z[2], z[3]];
        if mode == Mode::Stick {
            e[2] = self.rolling(z[3]);
        }
        e
    }

    /// The field of `mode` at the dual state `z`.
    pub fn eval<const N: usize>(&self, mode: Mode, z: &[Dual<N>; 4]) -> ModeEval<N> {
        let p = &self.p;
        let rd = p.r_over_delta;
        let (psi, th, dth) = (z[0], z[1], z[3]);
        let dg = if mode == Mode::Stick {
            -(dth + p.omega) * rd
        } else {
            z[2]
        };
        let (s, c) = psi.sin_cos();
        let bd = dth + p.omega;
        let bd2 = bd.sq();
        let dg2 = dg.sq();
        let pp = p.m_b * bd2 * c + dg2 - 1.0;
        let q = -2.0 * p.zeta_b * dg + p.m_b * bd2 * s;
        let ss = -2.0 * p.zeta_t * dth - p.r * p.r * th - p.m_t * dg2 * s;
        let dpsi = dth - dg + p.omega;
        match mode {
            Mode::Stick => {
                let d = 1.0 - p.m_t * rd * c + p.m_f * (rd - p.m_b * c);
                let thdd = (ss - p.m_f * q) / d;
                let f_t = q + (rd - p.m_b * c) * thdd;
                let f_n = pp + p.m_b * s * thdd;
                ModeEval {
                    f: [dpsi, dth, -rd * thdd, thdd],
                    f_n,
                    mu: f_t / f_n,
                }
            }
            _ => {
                let sign = if mode == Mode::SlipNegative {
                    -1.0
                } else {
                    1.0
                };
                let v = ((dth + p.omega) * rd + dg) * p.v_scale;
                let mu = v * (v.sq() * self.mu_3 - self.mu_1) + p.mu_o() * sign;
                let d = 1.0 - p.m_b * p.m_t * c * (c + mu * s) + mu * s * (p.m_b * p.m_f);
                let thdd = (ss - p.m_t * c * (q - mu * pp) - p.m_f * mu * pp) / d;
                let gdd = q - mu * pp - p.m_b * (c + mu * s) * thdd;
                let f_n = pp + p.m_b * s * thdd;
                ModeEval {
                    f: [dpsi, dth, gdd, thdd],
                    f_n,
                    mu,
                }
            }
        }
    }

    /// The field of `mode` at `z` (values only).
    pub fn value(&self, mode: Mode, z: &[f64]) -> ([f64; 4], f64, f64) {
        let zd = [0, 1, 2, 3].map(|i| Dual::<0>::c(z[i]));
        let e = self.eval(mode, &zd);
        (e.f.map(|x| x.v), e.f_n.v, e.mu.v)
    }

    /// The field of `mode` at `z` and its Jacobian (row-major `4 x 4`).
    pub fn jacobian(&self, mode: Mode, z: &[f64], f: &mut [f64], jac: &mut [f64]) {
        let zd = [0, 1, 2, 3].map(|i| Dual::<4>::var(z[i], i));
        let e = self.eval(mode, &zd);
        for i in 0..4 {
            f[i] = e.f[i].v;
            jac[i * 4..i * 4 + 4].copy_from_slice(&e.f[i].d);
        }
    }

    /// `dF_n/dtau` along the field of `mode` at `z` (zero at an extremum of `F_n`).
    pub fn f_n_rate(&self, mode: Mode, z: &[f64]) -> f64 {
        let (f, _, _) = self.value(mode, z);
        self.f_n_rate_along(mode, z, &f)
    }

    /// `dF_n/dtau` at `z` along the given field value `f` (that of `mode` at `z`).
    pub fn f_n_rate_along(&self, mode: Mode, z: &[f64], f: &[f64; 4]) -> f64 {
        let zd = [0, 1, 2, 3].map(|i| Dual::<1> { v: z[i], d: [f[i]] });
        self.eval(mode, &zd).f_n.d[0]
    }

    /// `mu` and `dmu/dtau` at `z` along the given field value `f` (that of `mode` at `z`):
    /// in stick, the friction the constraint needs and its rate (zero at an extremum of
    /// `mu_needed`, where a stick exit inside one step would show no sign change).
    pub fn mu_rate_along(&self, mode: Mode, z: &[f64], f: &[f64; 4]) -> (f64, f64) {
        let zd = [0, 1, 2, 3].map(|i| Dual::<1> { v: z[i], d: [f[i]] });
        let mu = self.eval(mode, &zd).mu;
        (mu.v, mu.d[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ContactModel;
    use crate::stick_slip::StickSlipModel;

    fn params() -> Params {
        let mut p = Params::default().with_mu_o(0.1);
        p.omega = 2.1;
        p.friction.law = crate::FrictionLaw::Cubic {
            mu_o: 0.1,
            mu_m: 0.1 / 1.5,
            v_m: 1.0,
        };
        p
    }

    /// Slip fields equal the model's `rhs_mu` with the slip friction; the stick field its
    /// rolling-constraint solution: two independent codings of Eqs. (12)-(14).
    #[test]
    fn mode_fields_match_the_model() {
        let p = params();
        let field = RigidField::new(p).unwrap();
        let model = field.model().clone();
        let z = [0.3, 0.02, 1.9, -0.1];
        let y = crate::dynamics::frame::PsiFrame::to_model(&z);
        for (mode, s) in [(Mode::SlipPositive, 1.0), (Mode::SlipNegative, -1.0)] {
            let mu = p.friction.law.with_sign(s, p.v_scale * model.v_rel(&y));
            let mut dy = [0.0; 4];
            let f_n = model.rhs_mu(0.0, &y, mu, &mut dy);
            let (f, fn2, mu2) = field.value(mode, &z);
            // Same arithmetic in another order: a few ulps of terms of order 10.
            assert!((f_n - fn2).abs() < 1e-12 && (mu - mu2).abs() < 1e-14);
            for i in 1..4 {
                assert!((f[i] - dy[i]).abs() < 1e-12, "{mode:?} {i}");
            }
        }
        let mut ys = y;
        ys[2] = model.rolling_velocity(&y);
        let (mu_n, f_n) = model.stick_friction(0.0, &ys);
        let (f, fn2, mu2) = field.value(Mode::Stick, &z);
        assert!((f_n - fn2).abs() < 1e-12 && (mu_n - mu2).abs() < 1e-12);
        let mut dy = [0.0; 4];
        model.rhs_mu(0.0, &ys, mu_n, &mut dy);
        for i in 1..4 {
            assert!((f[i] - dy[i]).abs() < 1e-11, "stick {i}");
        }
    }

    /// The dual Jacobian against central differences of the values.
    #[test]
    fn jacobians_match_central_differences() {
        let field = RigidField::new(params()).unwrap();
        let z = [0.3, 0.02, 1.9, -0.1];
        for mode in [Mode::SlipPositive, Mode::SlipNegative, Mode::Stick] {
            let (mut f, mut jac) = ([0.0; 4], [0.0; 16]);
            field.jacobian(mode, &z, &mut f, &mut jac);
            let fd = crate::stability::central_jacobian(
                |x, out| out.copy_from_slice(&field.value(mode, x).0),
                &z,
            );
            // Central differences with h = eps^(1/3): error ~ h^2 |f'''| + eps |f| / h,
            // about 1e-9 for derivatives of order 100 (the R/delta terms).
            for k in 0..16 {
                assert!(
                    (jac[k] - fd[k]).abs() < 1e-7 * (1.0 + fd[k].abs()),
                    "{mode:?} {k}"
                );
            }
            // dF_n/dtau against a central difference along the field.
            let h = 1e-6;
            let zp: Vec<f64> = (0..4).map(|i| z[i] + h * f[i]).collect();
            let zm: Vec<f64> = (0..4).map(|i| z[i] - h * f[i]).collect();
            let fd_rate = (field.value(mode, &zp).1 - field.value(mode, &zm).1) / (2.0 * h);
            assert!((field.f_n_rate(mode, &z) - fd_rate).abs() < 1e-6 * (1.0 + fd_rate.abs()));
        }
    }
}
