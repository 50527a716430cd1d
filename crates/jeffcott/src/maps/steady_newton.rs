//! An independent solve of the steady forward whirl with torsion (Eqs. 29-30): Newton's
//! method on the rigid-contact model's own steady residual from several starts, with the
//! converged solutions deduplicated. It shares nothing with the closed form of
//! [`crate::forward_whirl::forward_whirl_states`] but the model, so agreement of the two
//! checks both.
//!
//! Residual: with `gamma = Omega tau + gamma_o`, `theta = theta_o`, the rigid model's
//! accelerations `(gamma'', theta'')` at the state `[gamma_o, theta_o, Omega, 0]`, `tau = 0`
//! (friction at the forward slip speed) must vanish.

use crate::forward_whirl::forward_mu;
use crate::model::RigidContactModel;
use crate::params::Params;
use crate::stability::solve_dense;
use serde::Serialize;

/// A steady state found by Newton's method.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct NewtonSteady {
    /// `gamma_o`, wrapped to `(-pi, pi]`.
    pub gamma_o: f64,
    /// `theta_o`.
    pub theta_o: f64,
    /// Final residual norm.
    pub residual: f64,
}

fn wrap(a: f64) -> f64 {
    let mut w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w -= std::f64::consts::TAU;
    }
    w
}

/// Newton from `n_starts` values of `gamma_o` equally spaced on the circle (and
/// `theta_o = 0`), keeping converged solutions with `|theta_o| <= theta_max`; solutions
/// closer than `1e-8` (in `gamma_o` on the circle and in `theta_o`) count once. Sorted by
/// `gamma_o`.
pub fn steady_states_newton(
    p: &Params,
    n_starts: usize,
    theta_max: f64,
) -> Result<Vec<NewtonSteady>, crate::ParamError> {
    let model = RigidContactModel::new(*p)?;
    let mu = forward_mu(p);
    let res = |x: [f64; 2]| {
        let (_, gdd, thdd) = model.solve(0.0, &[x[0], x[1], p.omega, 0.0], mu);
        [gdd, thdd]
    };
    let mut found: Vec<NewtonSteady> = Vec::new();
    for k in 0..n_starts {
        let mut x = [
            -std::f64::consts::PI + std::f64::consts::TAU * (k as f64 + 0.5) / n_starts as f64,
            0.0,
        ];
        let mut ok = false;
        let mut norm = f64::INFINITY;
        for _ in 0..60 {
            let r = res(x);
            norm = r[0].hypot(r[1]);
            if norm < 1e-13 {
                ok = true;
                break;
            }
            let mut jac = [0.0; 4];
            for j in 0..2 {
                let h = 1e-6 * x[j].abs().max(1.0);
                let (mut xp, mut xm) = (x, x);
                xp[j] += h;
                xm[j] -= h;
                let (rp, rm) = (res(xp), res(xm));
                for i in 0..2 {
                    jac[i * 2 + j] = (rp[i] - rm[i]) / (2.0 * h);
                }
            }
            let Some(step) = solve_dense(&jac, &r, 2) else {
                break;
            };
            // Damped: at most a quarter turn per step keeps Newton in its basin.
            let len = step[0].hypot(step[1]);
            let scale = if len > 0.8 { 0.8 / len } else { 1.0 };
            x[0] = wrap(x[0] - scale * step[0]);
            x[1] -= scale * step[1];
            if !x.iter().all(|v| v.is_finite()) {
                break;
            }
        }
        if !ok || x[1].abs() > theta_max {
            continue;
        }
        let s = NewtonSteady {
            gamma_o: x[0],
            theta_o: x[1],
            residual: norm,
        };
        let dup = found.iter().any(|f| {
            wrap(f.gamma_o - s.gamma_o).abs() < 1e-8 && (f.theta_o - s.theta_o).abs() < 1e-8
        });
        if !dup {
            found.push(s);
        }
    }
    found.sort_by(|a, b| a.gamma_o.total_cmp(&b.gamma_o));
    Ok(found)
}
