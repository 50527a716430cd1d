//! The two contact models and what they expose to integrators and analyses.
//!
//! Both models take the friction coefficient `mu` as an *input* of their right-hand side
//! ([`ContactModel::rhs_mu`]): the law that produces `mu` from the slip speed lives outside
//! (regularised in [`Regularised`], set-valued in an event-driven stick-slip integration),
//! so the equations of motion are written once.

mod full;
mod regularised;
mod rigid;

pub use full::FullModel;
pub(crate) use regularised::smooth_difference;
pub use regularised::Regularised;
pub use rigid::RigidContactModel;
pub(crate) use rigid::RigidTerms;

use crate::params::Params;
use serde::Serialize;

/// Quantities an analysis wants along a trajectory.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Observables {
    /// Radial displacement `rho` in units of the clearance (1 in the rigid model).
    pub rho: f64,
    /// Whirl speed `gamma'`.
    pub gamma_dot: f64,
    /// Non-dimensional slip speed at the contact point, Eq. (17).
    pub v_rel: f64,
    /// Normal contact force `F_n` (Eq. 15 in the full model, the constraint force of
    /// Eq. 12 in the rigid model).
    pub f_n: f64,
    /// Friction coefficient in effect.
    pub mu: f64,
}

/// A rotor-stator contact model: a first-order system whose right-hand side depends on the
/// friction coefficient `mu` supplied by the caller.
pub trait ContactModel: Sync {
    /// Number of states.
    fn dim(&self) -> usize;
    /// The parameters.
    fn params(&self) -> &Params;
    /// Names of the states, in order (CSV column names).
    fn state_names(&self) -> &'static [&'static str];
    /// `dy = f(t, y; mu)`; returns the normal force `F_n` at that point.
    fn rhs_mu(&self, t: f64, y: &[f64], mu: f64, dy: &mut [f64]) -> f64;
    /// `dy = f(t, y; mu)` with `mu = mu_of(v_rel)` in contact and 0 off the stator (the
    /// regularised law's right-hand side); returns `F_n`. A model may fuse the shared
    /// geometry of the three steps.
    #[inline]
    fn rhs_law<F: Fn(f64) -> f64>(&self, t: f64, y: &[f64], mu_of: F, dy: &mut [f64]) -> f64
    where
        Self: Sized,
    {
        let mu = if self.in_contact(y) {
            mu_of(self.v_rel(y))
        } else {
            0.0
        };
        self.rhs_mu(t, y, mu, dy)
    }
    /// Eq. (17): non-dimensional slip speed of the rotor surface over the stator.
    fn v_rel(&self, y: &[f64]) -> f64;
    /// `(rho, v_rel)` at `y`: [`ContactModel::rho`] and [`ContactModel::v_rel`], the same
    /// numbers (a model may share their geometry).
    #[inline]
    fn rho_and_v_rel(&self, y: &[f64]) -> (f64, f64) {
        (self.rho(y), self.v_rel(y))
    }
    /// Gradient of [`ContactModel::v_rel`] with respect to the state.
    fn grad_v_rel(&self, y: &[f64], grad: &mut [f64]);
    /// Whether the rotor touches the stator at `y` (friction acts only then).
    fn in_contact(&self, y: &[f64]) -> bool;
    /// Radial displacement `rho` at `y`.
    fn rho(&self, y: &[f64]) -> f64;
    /// Whirl speed `gamma'` at `y`.
    fn gamma_dot(&self, y: &[f64]) -> f64;
    /// Polar angle `gamma` at `y` (wrapped for the full model, as integrated for the rigid).
    fn gamma(&self, y: &[f64]) -> f64;

    /// `d f / d mu` at `(t, y; mu)` by central differences (exact for models affine in mu).
    fn dfdmu(&self, t: f64, y: &[f64], mu: f64, out: &mut [f64]) {
        let n = self.dim();
        let h = 1e-5 * mu.abs().max(1.0);
        let mut fm = vec![0.0; n];
        self.rhs_mu(t, y, mu + h, out);
        self.rhs_mu(t, y, mu - h, &mut fm);
        for i in 0..n {
            out[i] = (out[i] - fm[i]) / (2.0 * h);
        }
    }

    /// Right-hand-side evaluations one [`ContactModel::dfdmu`] costs (2 for the central
    /// difference; 0 for a closed form).
    fn dfdmu_evals(&self) -> u64 {
        2
    }

    /// The regularised law's rank-one Jacobian term at `(t, y)`
    /// ([`crate::ode::OdeSystem::jacobian_rank_one`] of [`Regularised`]):
    /// `u = (df/dmu) (dmu/dv_rel)`, `v = grad v_rel` in contact, both zero off the stator.
    /// Returns the right-hand-side evaluations spent ([`ContactModel::dfdmu_evals`] in
    /// contact). A model may share the geometry of the three factors (the same numbers).
    fn law_rank_one(&self, t: f64, y: &[f64], u: &mut [f64], v: &mut [f64]) -> u64 {
        if !self.in_contact(y) {
            u.iter_mut().for_each(|x| *x = 0.0);
            v.iter_mut().for_each(|x| *x = 0.0);
            return 0;
        }
        let v_rel = self.v_rel(y);
        let dmu = self.params().dmu_dv_rel(v_rel);
        self.grad_v_rel(y, v);
        self.dfdmu(t, y, self.params().mu_at(v_rel), u);
        u.iter_mut().for_each(|x| *x *= dmu);
        self.dfdmu_evals()
    }

    /// Observables at `(t, y)` with the friction coefficient of the parameters' law
    /// (regularised, or the slip value for the exact sign).
    fn observables(&self, t: f64, y: &[f64]) -> Observables {
        let v_rel = self.v_rel(y);
        let mu = if self.in_contact(y) {
            self.params().mu_at(v_rel)
        } else {
            0.0
        };
        let mut dy = vec![0.0; self.dim()];
        let f_n = self.rhs_mu(t, y, mu, &mut dy);
        Observables {
            rho: self.rho(y),
            gamma_dot: self.gamma_dot(y),
            v_rel,
            f_n,
            mu,
        }
    }
}
