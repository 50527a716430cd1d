//! Taylor coefficients of the rigid model's mode fields (slip and stick), by automatic
//! differentiation recurrences, for [`crate::ode::taylor::Taylor`].
//!
//! The fields are those of [`RigidContactModel::solve`] (slip, Eqs. 12-14 with
//! `mu = mu_o s - mu_1 v + mu_3 v^3`) and of its stick constraint
//! (`RigidContactModel::stick_friction`: `gamma' = -(Omega + theta') R/delta`,
//! `theta'' = (S - m_f Q) / (1 + m_f R/delta - (m_t R/delta + m_f m_b) cos psi)`), written as
//! sequences of products, one quotient and `sin`/`cos` of `psi = Omega tau - gamma + theta`.
//! Coefficient `k` of every intermediate follows from the states' coefficients `0..=k`
//! ([`crate::ode::taylor`]'s `mul`, `div`, `sin_cos`), and the states' coefficient `k + 1`
//! is the field's coefficient `k` over `k + 1`. The linear solve of the mode field enters
//! as one division by the same `D` at every order (the highest coefficient of `theta''`
//! enters linearly).

use crate::model::{ContactModel, RigidContactModel};
use crate::ode::taylor::{div, mul, mul2, sin_cos, MAX_ORDER};

const L: usize = MAX_ORDER + 1;

/// The series shared by both modes: `psi`, `sin psi`, `cos psi`, `P`, `Q`, `S`.
struct Common {
    psi: [f64; L],
    s: [f64; L],
    c: [f64; L],
    bd2: [f64; L],
    dg2: [f64; L],
    bd2c: [f64; L],
    bd2s: [f64; L],
    dg2s: [f64; L],
    pp: [f64; L],
    q: [f64; L],
    ss: [f64; L],
}

impl Common {
    fn new() -> Self {
        Common {
            psi: [0.0; L],
            s: [0.0; L],
            c: [0.0; L],
            bd2: [0.0; L],
            dg2: [0.0; L],
            bd2c: [0.0; L],
            bd2s: [0.0; L],
            dg2s: [0.0; L],
            pp: [0.0; L],
            q: [0.0; L],
            ss: [0.0; L],
        }
    }

    /// Coefficient `k` of the shared series from those of `gamma`, `theta`, `gamma'`,
    /// `theta'` (`bd = Omega + theta'`); `rolling`: `gamma' = -(R/delta) bd` (stick), so
    /// that `gamma'^2 = (R/delta)^2 bd^2`.
    #[allow(clippy::too_many_arguments)]
    fn order(
        &mut self,
        m: &RigidContactModel,
        t: f64,
        k: usize,
        g: &[f64],
        th: &[f64],
        dg: &[f64],
        bd: &[f64],
        rolling: bool,
    ) {
        let p = m.params();
        self.psi[k] = match k {
            0 => p.omega * t - g[0] + th[0],
            1 => p.omega - g[1] + th[1],
            _ => -g[k] + th[k],
        };
        let (sk, ck) = sin_cos(&self.psi, &self.s, &self.c, k);
        self.s[k] = sk;
        self.c[k] = ck;
        self.bd2[k] = mul(bd, bd, k);
        let rd = p.r_over_delta;
        self.dg2[k] = if rolling {
            rd * rd * self.bd2[k]
        } else {
            mul(dg, dg, k)
        };
        (self.bd2c[k], self.bd2s[k]) = mul2(&self.bd2, &self.c, &self.s, k);
        self.dg2s[k] = mul(&self.dg2, &self.s, k);
        let one = if k == 0 { 1.0 } else { 0.0 };
        self.pp[k] = p.m_b * self.bd2c[k] + self.dg2[k] - one;
        self.q[k] = -2.0 * p.zeta_b * dg[k] + p.m_b * self.bd2s[k];
        self.ss[k] = -2.0 * p.zeta_t * bd[k] - p.r * p.r * th[k] - p.m_t * self.dg2s[k];
        if k == 0 {
            // bd = Omega + theta': the damping acts on theta' alone.
            self.ss[0] += 2.0 * p.zeta_t * p.omega;
        }
    }
}

/// Coefficients `0..=order` of the slip solution (sign `sgn` of `v_rel`) through
/// `(t, y)`, `y = [gamma, theta, gamma', theta']`, into `out[k * 4 + i]`.
pub(super) fn slip(
    m: &RigidContactModel,
    sgn: f64,
    t: f64,
    y: &[f64],
    order: usize,
    out: &mut [f64],
) {
    let p = m.params();
    let rd = p.r_over_delta;
    let (mu_1, mu_3) = p.friction.law.cubic_coefficients();
    let mu_o = p.mu_o();
    let cubic = mu_1 != 0.0 || mu_3 != 0.0;
    let (mut g, mut th, mut dg, mut dth) = ([0.0; L], [0.0; L], [0.0; L], [0.0; L]);
    let mut bd = [0.0; L];
    let mut cm = Common::new();
    let (mut v, mut v2, mut v3, mut mu) = ([0.0; L], [0.0; L], [0.0; L], [0.0; L]);
    let (mut mus, mut cc, mut cmus, mut d) = ([0.0; L], [0.0; L], [0.0; L], [0.0; L]);
    let (mut mupp, mut qm, mut num, mut thdd) = ([0.0; L], [0.0; L], [0.0; L], [0.0; L]);
    let mut cpms = [0.0; L];
    g[0] = y[0];
    th[0] = y[1];
    dg[0] = y[2];
    dth[0] = y[3];
    for k in 0..order {
        bd[k] = dth[k] + if k == 0 { p.omega } else { 0.0 };
        cm.order(m, t, k, &g, &th, &dg, &bd, false);
        if k == 0 || cubic {
            v[k] = p.v_scale * (bd[k] * rd + dg[k]);
            v2[k] = mul(&v, &v, k);
            v3[k] = mul(&v2, &v, k);
            mu[k] = -mu_1 * v[k] + mu_3 * v3[k] + if k == 0 { mu_o * sgn } else { 0.0 };
        }
        if cubic {
            mus[k] = mul(&mu, &cm.s, k);
            mupp[k] = mul(&mu, &cm.pp, k);
        } else {
            mus[k] = mu[0] * cm.s[k];
            mupp[k] = mu[0] * cm.pp[k];
        }
        (cc[k], cmus[k]) = mul2(&cm.c, &cm.c, &mus, k);
        d[k] = -p.m_b * p.m_t * (cc[k] + cmus[k]) + p.m_b * p.m_f * mus[k];
        if k == 0 {
            d[0] += 1.0;
        }
        qm[k] = cm.q[k] - mupp[k];
        num[k] = cm.ss[k] - p.m_t * mul(&cm.c, &qm, k) - p.m_f * mupp[k];
        thdd[k] = div(num[k], &d, &thdd, k);
        cpms[k] = cm.c[k] + mus[k];
        let gdd = qm[k] - p.m_b * mul(&cpms, &thdd, k);
        {
            let f = 1.0 / (k + 1) as f64;
            g[k + 1] = dg[k] * f;
            th[k + 1] = dth[k] * f;
            dg[k + 1] = gdd * f;
            dth[k + 1] = thdd[k] * f;
        }
    }
    for k in 0..=order {
        out[k * 4] = g[k];
        out[k * 4 + 1] = th[k];
        out[k * 4 + 2] = dg[k];
        out[k * 4 + 3] = dth[k];
    }
}

/// Coefficients `0..=order` of the stick solution through `(t, z)`,
/// `z = [gamma, theta, theta']` (`gamma'` the rolling velocity), into `out[k * 3 + i]`.
pub(super) fn stick(m: &RigidContactModel, t: f64, z: &[f64], order: usize, out: &mut [f64]) {
    let p = m.params();
    let rd = p.r_over_delta;
    let (mut g, mut th, mut dth) = ([0.0; L], [0.0; L], [0.0; L]);
    let (mut dg, mut bd, mut d, mut thdd) = ([0.0; L], [0.0; L], [0.0; L], [0.0; L]);
    let mut cm = Common::new();
    g[0] = z[0];
    th[0] = z[1];
    dth[0] = z[2];
    let d0 = 1.0 + p.m_f * rd;
    let d1 = p.m_t * rd + p.m_f * p.m_b;
    for k in 0..order {
        bd[k] = dth[k] + if k == 0 { p.omega } else { 0.0 };
        dg[k] = -rd * bd[k];
        cm.order(m, t, k, &g, &th, &dg, &bd, true);
        d[k] = -d1 * cm.c[k] + if k == 0 { d0 } else { 0.0 };
        thdd[k] = div(cm.ss[k] - p.m_f * cm.q[k], &d, &thdd, k);
        {
            let f = 1.0 / (k + 1) as f64;
            g[k + 1] = dg[k] * f;
            th[k + 1] = dth[k] * f;
            dth[k + 1] = thdd[k] * f;
        }
    }
    for k in 0..=order {
        out[k * 3] = g[k];
        out[k * 3 + 1] = th[k];
        out[k * 3 + 2] = dth[k];
    }
}
