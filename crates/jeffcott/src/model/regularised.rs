//! The models with the regularised friction law of Eq. (20), as an ODE system.

use super::ContactModel;
use crate::ode::{forward_difference, OdeSystem};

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
        let mu = self.mu(y);
        self.model.rhs_mu(t, y, mu, dydt);
    }

    fn jacobian(&self, t: f64, y: &[f64], f: &[f64], jac: &mut [f64]) -> u64 {
        let n = self.model.dim();
        let mu = self.mu(y);
        // The smooth part, differenced with mu frozen.
        let mut evals = forward_difference(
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
                evals += 2;
                for i in 0..n {
                    for j in 0..n {
                        jac[i * n + j] += dfdmu[i] * dmu * g[j];
                    }
                }
            }
        }
        evals
    }
}
