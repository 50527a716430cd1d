//! The models with the regularised friction law of Eq. (20), as an ODE system.

use super::ContactModel;
use crate::ode::OdeSystem;

/// Forward-difference Jacobian of the smooth part `g` of a model's field at `y`
/// (`g0 = g(y)`), row-major, steps `sqrt(eps) max(|y_j|, 1)`: the models' states are
/// non-dimensional and O(1), so the error `h |g''| / 2 + 2 eps |g| / h` is ~`sqrt(eps)`
/// relative for every column. (The integrators' generic forward difference floors the
/// step at `sqrt(eps) 1e-5` for problems with tiny components; on a state component that
/// is 0, such as `theta' = 0` on every forward whirl, that made the rounding term
/// `2 eps |g| / h` ~3e-3 relative.) Returns the number of evaluations (`n`).
pub(crate) fn smooth_difference(
    g: impl Fn(&[f64], &mut [f64]),
    y: &[f64],
    g0: &[f64],
    jac: &mut [f64],
) -> u64 {
    let n = y.len();
    let mut yp = y.to_vec();
    let mut fp = vec![0.0; n];
    for j in 0..n {
        yp[j] = y[j] + f64::EPSILON.sqrt() * y[j].abs().max(1.0);
        let h = yp[j] - y[j];
        g(&yp, &mut fp);
        for i in 0..n {
            jac[i * n + j] = (fp[i] - g0[i]) / h;
        }
        yp[j] = y[j];
    }
    n as u64
}

/// A contact model whose friction coefficient comes from the parameters' law with the
/// regularised sign, `mu = mu(v_scale v_rel)` (Eqs. 18-20).
///
/// Its Jacobian separates the stiff part exactly: with `mu` frozen the right-hand side is
/// smooth and is differenced; the steep dependence through `mu` enters as the rank-one term
/// `(df/dmu) (dmu/dv_rel) (grad v_rel)^T`, all three factors exact (the slope of Eq. 20 is
/// up to `2 delta_f v_scale / pi = 6.4e5` per unit `v_rel`, far too steep to difference).
pub struct Regularised<'m, M: ContactModel> {
    /// The model.
    pub model: &'m M,
}

impl<'m, M: ContactModel> Regularised<'m, M> {
    /// Wrap a model.
    pub fn new(model: &'m M) -> Self {
        Regularised { model }
    }

    #[inline]
    fn mu(&self, y: &[f64]) -> f64 {
        if self.model.in_contact(y) {
            self.model.params().mu_at(self.model.v_rel(y))
        } else {
            0.0
        }
    }
}

impl<'m, M: ContactModel> OdeSystem for Regularised<'m, M> {
    fn dim(&self) -> usize {
        self.model.dim()
    }

    #[inline]
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let p = self.model.params();
        self.model.rhs_law(t, y, |v| p.mu_at(v), dydt);
    }

    fn jacobian(&self, t: f64, y: &[f64], f: &[f64], jac: &mut [f64]) -> u64 {
        let n = self.model.dim();
        let mu = self.mu(y);
        // The smooth part, differenced with mu frozen.
        let mut evals = smooth_difference(
            |y, out| {
                self.model.rhs_mu(t, y, mu, out);
            },
            y,
            f,
            jac,
        );
        if self.model.in_contact(y) {
            let dmu = self.model.params().dmu_dv_rel(self.model.v_rel(y));
            if dmu != 0.0 {
                let mut g = vec![0.0; n];
                self.model.grad_v_rel(y, &mut g);
                let mut dfdmu = vec![0.0; n];
                self.model.dfdmu(t, y, mu, &mut dfdmu);
                evals += self.model.dfdmu_evals();
                for i in 0..n {
                    for j in 0..n {
                        jac[i * n + j] += dfdmu[i] * dmu * g[j];
                    }
                }
            }
        }
        evals
    }

    /// The rank-one friction term of [`OdeSystem::jacobian`]:
    /// `u = (df/dmu) (dmu/dv_rel)`, `v = grad v_rel` in contact, zero off the stator.
    fn jacobian_rank_one(&self, t: f64, y: &[f64], u: &mut [f64], v: &mut [f64]) -> Option<u64> {
        Some(self.model.law_rank_one(t, y, u, v))
    }
}
