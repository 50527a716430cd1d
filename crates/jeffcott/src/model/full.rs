//! The full 3-degree-of-freedom model with a compliant stator, in Cartesian coordinates
//! (Eqs. 9-11 with the contact law of Eqs. 15-16), as MODEL.md fixes it.

use super::ContactModel;
use crate::params::{ParamError, Params};

/// The full model. State `[x, y, theta, x', y', theta']`; `beta = Omega tau + theta`.
///
/// Eqs. (9)-(11), with the friction moment `-m_f mu F_n` (MODEL.md: the physical sign):
///
/// ```text
/// x''  + 2 zeta_b x' + x  = m_b (theta'' sin beta + beta'^2 cos beta) + F_x
/// y''  + 2 zeta_b y' + y  = m_b (-theta'' cos beta + beta'^2 sin beta) + F_y
/// theta'' + 2 zeta_t theta' + r^2 theta = m_t (x'' sin beta - y'' cos beta) - m_f mu F_n
/// ```
///
/// The three accelerations are coupled linearly; eliminating `x''` and `y''` from the third
/// equation gives `theta'' (1 - m_b m_t) = C + m_t (A sin beta - B cos beta)`, where `A`,
/// `B`, `C` are the right-hand sides without the acceleration terms.
#[derive(Clone, Debug)]
pub struct FullModel {
    p: Params,
}

impl FullModel {
    /// The model with validated parameters.
    pub fn new(p: Params) -> Result<Self, ParamError> {
        p.validate()?;
        Ok(FullModel { p })
    }

    /// Eq. (15): `F_n = kappa (rho - 1)` in contact, 0 otherwise.
    #[inline]
    pub fn normal_force(&self, y: &[f64]) -> f64 {
        let rho = y[0].hypot(y[1]);
        if rho > 1.0 {
            self.p.kappa * (rho - 1.0)
        } else {
            0.0
        }
    }

    /// Eq. (17) with `rho = |(x, y)|` given.
    #[inline]
    fn v_rel_rho(&self, y: &[f64], rho: f64) -> f64 {
        let spin = (self.p.omega + y[5]) * self.p.r_over_delta;
        if rho > 0.0 {
            spin + (y[0] * y[4] - y[1] * y[3]) / rho
        } else {
            spin
        }
    }

    /// Eqs. (9)-(11), (15)-(16) at `(t, y; mu)` with `rho = |(x, y)|` given; returns `F_n`.
    #[inline]
    fn rhs_rho(&self, t: f64, y: &[f64], rho: f64, mu: f64, dy: &mut [f64]) -> f64 {
        let p = &self.p;
        let (x, yy, th, dx, dyy, dth) = (y[0], y[1], y[2], y[3], y[4], y[5]);
        let beta = p.omega * t + th;
        let (sb, cb) = beta.sin_cos();
        let bd = p.omega + dth;
        // Eqs. (15)-(16): normal force and friction force F_t = mu F_n opposing slip.
        let (f_n, fx, fy) = if rho > 1.0 {
            let f_n = p.kappa * (rho - 1.0);
            let f_t = mu * f_n;
            (f_n, (f_t * yy - f_n * x) / rho, (-f_t * x - f_n * yy) / rho)
        } else {
            (0.0, 0.0, 0.0)
        };
        let a = -2.0 * p.zeta_b * dx - x + p.m_b * bd * bd * cb + fx;
        let b = -2.0 * p.zeta_b * dyy - yy + p.m_b * bd * bd * sb + fy;
        let c = -2.0 * p.zeta_t * dth - p.r * p.r * th - p.m_f * mu * f_n;
        let thdd = (c + p.m_t * (a * sb - b * cb)) / (1.0 - p.m_b * p.m_t);
        dy[0] = dx;
        dy[1] = dyy;
        dy[2] = dth;
        dy[3] = a + p.m_b * sb * thdd;
        dy[4] = b - p.m_b * cb * thdd;
        dy[5] = thdd;
        f_n
    }

    /// Total energy of the undamped, undriven rotor without contact (`Omega = 0`):
    /// `E = (x'^2 + y'^2)/2 + m_b beta' (-x' sin beta + y' cos beta)
    ///      + m_b/(2 m_t) (beta'^2 + r^2 theta^2) + (x^2 + y^2)/2`,
    /// the Lagrangian's energy in units of `(M + m) omega_b^2 delta^2`. Conserved when
    /// `zeta_b = zeta_t = 0`, `Omega = 0` and `rho <= 1` throughout.
    pub fn energy(&self, t: f64, y: &[f64]) -> f64 {
        let p = &self.p;
        let (x, yy, th, dx, dy, dth) = (y[0], y[1], y[2], y[3], y[4], y[5]);
        let beta = p.omega * t + th;
        let bd = p.omega + dth;
        let (sb, cb) = beta.sin_cos();
        0.5 * (dx * dx + dy * dy)
            + p.m_b * bd * (-dx * sb + dy * cb)
            + p.m_b / (2.0 * p.m_t) * (bd * bd + p.r * p.r * th * th)
            + 0.5 * (x * x + yy * yy)
    }

    /// Eqs. (9)-(11) split by the friction force: `f(t, y) = f0 + F_t d` with `F_t = mu F_n`
    /// the friction force, `f0` the field without friction and `d = df/dF_t` (zero in its
    /// first three components). `rho = hypot(x, y)` is passed in (the caller has it), and
    /// `contact` says whether the normal force acts: `F_n = kappa (rho - 1)` when it does,
    /// **whatever the sign of `rho - 1`** (the contact force continued analytically past
    /// `rho = 1`), 0 when it does not. With `contact = rho > 1` and `F_t = mu F_n` this is
    /// [`ContactModel::rhs_mu`] (the same equations, summed in another order). Returns
    /// `(f0, d, F_n)`.
    #[inline]
    pub(crate) fn friction_split(
        &self,
        t: f64,
        y: &[f64],
        rho: f64,
        contact: bool,
    ) -> ([f64; 6], [f64; 6], f64) {
        let p = &self.p;
        let (x, yy, th, dx, dyy, dth) = (y[0], y[1], y[2], y[3], y[4], y[5]);
        let beta = p.omega * t + th;
        let (sb, cb) = beta.sin_cos();
        let bd = p.omega + dth;
        let f_n = if contact { p.kappa * (rho - 1.0) } else { 0.0 };
        // Unit vectors of Eq. (16): the normal force along -(x, y)/rho, the friction force
        // along (y, -x)/rho.
        let (ex, ey) = if rho > 0.0 {
            (x / rho, yy / rho)
        } else {
            (0.0, 0.0)
        };
        let den = 1.0 - p.m_b * p.m_t;
        let a = -2.0 * p.zeta_b * dx - x + p.m_b * bd * bd * cb - f_n * ex;
        let b = -2.0 * p.zeta_b * dyy - yy + p.m_b * bd * bd * sb - f_n * ey;
        let c = -2.0 * p.zeta_t * dth - p.r * p.r * th;
        let thdd = (c + p.m_t * (a * sb - b * cb)) / den;
        let f0 = [
            dx,
            dyy,
            dth,
            a + p.m_b * sb * thdd,
            b - p.m_b * cb * thdd,
            thdd,
        ];
        // Per unit friction force: (a, b, c) += (ey, -ex, -m_f).
        let thdd_t = (-p.m_f + p.m_t * (ey * sb + ex * cb)) / den;
        let d = [
            0.0,
            0.0,
            0.0,
            ey + p.m_b * sb * thdd_t,
            -ex - p.m_b * cb * thdd_t,
            thdd_t,
        ];
        (f0, d, f_n)
    }
}

impl ContactModel for FullModel {
    fn dim(&self) -> usize {
        6
    }

    fn params(&self) -> &Params {
        &self.p
    }

    fn state_names(&self) -> &'static [&'static str] {
        &["x", "y", "theta", "dx", "dy", "dtheta"]
    }

    #[inline]
    fn rhs_mu(&self, t: f64, y: &[f64], mu: f64, dy: &mut [f64]) -> f64 {
        self.rhs_rho(t, y, y[0].hypot(y[1]), mu, dy)
    }

    /// One `hypot` for the contact test, the slip speed and the forces (in place of three
    /// through [`ContactModel::in_contact`], [`ContactModel::v_rel`] and
    /// [`ContactModel::rhs_mu`]): the same numbers.
    #[inline]
    fn rhs_law<F: Fn(f64) -> f64>(&self, t: f64, y: &[f64], mu_of: F, dy: &mut [f64]) -> f64 {
        let rho = y[0].hypot(y[1]);
        let mu = if rho > 1.0 {
            mu_of(self.v_rel_rho(y, rho))
        } else {
            0.0
        };
        self.rhs_rho(t, y, rho, mu, dy)
    }

    /// Eq. (17): `v_rel = (Omega + theta') R/delta + (x y' - y x') / rho` (the second term
    /// taken as 0 at `rho = 0`).
    #[inline]
    fn v_rel(&self, y: &[f64]) -> f64 {
        self.v_rel_rho(y, y[0].hypot(y[1]))
    }

    /// One `hypot` for both.
    #[inline]
    fn rho_and_v_rel(&self, y: &[f64]) -> (f64, f64) {
        let rho = y[0].hypot(y[1]);
        (rho, self.v_rel_rho(y, rho))
    }

    fn grad_v_rel(&self, y: &[f64], g: &mut [f64]) {
        self.grad_v_rel_rho(y, y[0].hypot(y[1]), g);
    }

    /// One `hypot` for the contact test and the three factors; `df/dmu` in closed form
    /// (no `mu` needed). The same numbers as the default.
    fn law_rank_one(&self, t: f64, y: &[f64], u: &mut [f64], v: &mut [f64]) -> u64 {
        let rho = y[0].hypot(y[1]);
        if !(rho > 1.0) {
            u[..6].iter_mut().for_each(|x| *x = 0.0);
            v[..6].iter_mut().for_each(|x| *x = 0.0);
            return 0;
        }
        let dmu = self.p.dmu_dv_rel(self.v_rel_rho(y, rho));
        self.grad_v_rel_rho(y, rho, v);
        self.dfdmu_rho(t, y, rho, u);
        u[..6].iter_mut().for_each(|x| *x *= dmu);
        0
    }

    #[inline]
    fn in_contact(&self, y: &[f64]) -> bool {
        y[0].hypot(y[1]) > 1.0
    }

    fn rho(&self, y: &[f64]) -> f64 {
        y[0].hypot(y[1])
    }

    fn gamma_dot(&self, y: &[f64]) -> f64 {
        let r2 = y[0] * y[0] + y[1] * y[1];
        if r2 > 0.0 {
            (y[0] * y[4] - y[1] * y[3]) / r2
        } else {
            0.0
        }
    }

    fn gamma(&self, y: &[f64]) -> f64 {
        y[1].atan2(y[0])
    }

    /// The model is affine in `mu`; `df/dmu` in closed form (the friction terms of
    /// Eqs. 9-11 with Eq. 16: `dF_x/dmu = F_n y / rho`, `dF_y/dmu = -F_n x / rho`,
    /// `dC/dmu = -m_f F_n`, carried through the elimination of `theta''`), no evaluation
    /// of the right-hand side.
    fn dfdmu(&self, t: f64, y: &[f64], _mu: f64, out: &mut [f64]) {
        self.dfdmu_rho(t, y, y[0].hypot(y[1]), out);
    }

    fn dfdmu_evals(&self) -> u64 {
        0
    }
}

impl FullModel {
    /// [`ContactModel::grad_v_rel`] with `rho = |(x, y)|` given.
    #[inline]
    fn grad_v_rel_rho(&self, y: &[f64], rho: f64, g: &mut [f64]) {
        let (x, yy, dx, dy) = (y[0], y[1], y[3], y[4]);
        g[..6].iter_mut().for_each(|v| *v = 0.0);
        g[5] = self.p.r_over_delta;
        if rho > 0.0 {
            let l = x * dy - yy * dx;
            let r3 = rho * rho * rho;
            g[0] = dy / rho - l * x / r3;
            g[1] = -dx / rho - l * yy / r3;
            g[3] = -yy / rho;
            g[4] = x / rho;
        }
    }

    /// [`ContactModel::dfdmu`] with `rho = |(x, y)|` given.
    #[inline]
    fn dfdmu_rho(&self, t: f64, y: &[f64], rho: f64, out: &mut [f64]) {
        let p = &self.p;
        out[..6].iter_mut().for_each(|v| *v = 0.0);
        if rho <= 1.0 {
            return;
        }
        let f_n = p.kappa * (rho - 1.0);
        let (sb, cb) = (p.omega * t + y[2]).sin_cos();
        let da = f_n * y[1] / rho;
        let db = -f_n * y[0] / rho;
        let dc = -p.m_f * f_n;
        let dthdd = (dc + p.m_t * (da * sb - db * cb)) / (1.0 - p.m_b * p.m_t);
        out[3] = da + p.m_b * sb * dthdd;
        out[4] = db - p.m_b * cb * dthdd;
        out[5] = dthdd;
    }
}
