//! Cycles of the rigid-contact model (the forward whirl's Hopf-born orbits of Figs. 6-8)
//! as a [`PeriodicFlow`]: exact friction with saltation at every mode switch
//! ([`super::orbit`]), phase condition `gamma'(0) = Omega` (the orbit starts on the
//! Poincare section of Fig. 7, an extremum of `gamma_hat = gamma - Omega tau - gamma_o`;
//! continuation keeps the one it starts with, the maximum from [`super::hopf`]).

use super::field::RigidField;
use super::floquet::{floquet, Floquet};
use super::orbit::{integrate_orbit, OrbitEnd, OrbitOptions};
use super::shooting::{FlowMap, PeriodicFlow};
use crate::continuation::ContinuationError;
use crate::params::Params;
use serde::Serialize;

/// The continuation parameter of a cycle branch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CycleParam {
    /// The drive speed `Omega`.
    Omega,
    /// The friction coefficient `mu_o` (a cubic law keeps `mu_o / mu_m`).
    MuO,
}

impl CycleParam {
    /// The parameters with this one set to `v`.
    pub fn set(&self, base: &Params, v: f64) -> Params {
        let mut p = *base;
        match self {
            CycleParam::Omega => p.omega = v,
            CycleParam::MuO => {
                crate::dynamics::bifurcation::set_param(&mut p, "mu_o", v)
                    .expect("mu_o applies to every law");
            }
        }
        p
    }

    /// The rigid model's mode fields with this parameter set to `v`.
    pub fn field(&self, base: &Params, v: f64) -> Result<RigidField, ContinuationError> {
        RigidField::new(self.set(base, v)).map_err(|e| ContinuationError::Domain(e.to_string()))
    }

    /// `base` with `mu_o` set to a two-parameter curve's unknown `mu_o`, which must be
    /// positive and finite.
    pub fn at_mu_o(base: &Params, mu_o: f64) -> Result<Params, ContinuationError> {
        if !(mu_o > 0.0 && mu_o.is_finite()) {
            return Err(ContinuationError::Domain(format!(
                "mu_o must be positive, got {mu_o}"
            )));
        }
        Ok(CycleParam::MuO.set(base, mu_o))
    }

    /// The value of this parameter in `p`.
    pub fn get(&self, p: &Params) -> f64 {
        match self {
            CycleParam::Omega => p.omega,
            CycleParam::MuO => p.mu_o(),
        }
    }

    /// Name in files.
    pub fn name(&self) -> &'static str {
        match self {
            CycleParam::Omega => "omega",
            CycleParam::MuO => "mu_o",
        }
    }
}

/// The rigid model's cycles in one parameter.
#[derive(Clone, Debug)]
pub struct RigidCycles {
    /// The other parameters.
    pub base: Params,
    /// Which one varies.
    pub param: CycleParam,
    /// Orbit integration settings.
    pub opts: OrbitOptions,
}

impl RigidCycles {
    /// The mode fields at parameter value `p`.
    pub fn field(&self, p: f64) -> Result<RigidField, ContinuationError> {
        self.param.field(&self.base, p)
    }

    /// One period from `z0` with the monodromy.
    ///
    /// A variational orbit is memoised ([`memo`]): a branch asks for the same one several
    /// times at each accepted point (the tangent's Jacobian, the test functions, the row of
    /// the point), and the memo returns the stored result for identical inputs, so the
    /// answers are those of a fresh integration, bit for bit.
    pub fn orbit(
        &self,
        p: f64,
        z0: &[f64],
        t: f64,
        variational: bool,
    ) -> Result<OrbitEnd, ContinuationError> {
        let z = [z0[0], z0[1], z0[2], z0[3]];
        let key = variational.then(|| memo::Key::new(self.base, self.param, p, &z, t, &self.opts));
        if let Some(end) = key.as_ref().and_then(memo::get) {
            return Ok(end);
        }
        let field = self.field(p)?;
        let end = integrate_orbit(&field, &z, t, variational, &self.opts)
            .map_err(ContinuationError::Solver)?;
        if let Some(k) = key {
            memo::put(k, &end);
        }
        Ok(end)
    }
}

/// A per-thread memo of the last variational orbits (the most expensive call of a cycle
/// branch), keyed by every input of the integration: parameters, continued parameter and
/// its value, start, period and integration options, compared bit for bit.
pub mod memo {
    use super::super::memo::{Memo, OrbitKey};
    use super::OrbitEnd;
    use std::cell::RefCell;

    /// Orbits kept per thread (a branch's points and its located special points).
    const CAPACITY: usize = 512;

    /// The inputs of one orbit integration.
    pub type Key = OrbitKey<14>;

    thread_local! {
        static MEMO: RefCell<Memo<Key, OrbitEnd>> = const { RefCell::new(Memo::new(CAPACITY)) };
    }

    /// The stored orbit for `key`, if any.
    pub fn get(key: &Key) -> Option<OrbitEnd> {
        MEMO.with(|m| m.borrow().get(key))
    }

    /// Store `end` under `key` (the oldest entry goes when the memo is full).
    pub fn put(key: Key, end: &OrbitEnd) {
        MEMO.with(|m| m.borrow_mut().put(key, end))
    }
}

impl PeriodicFlow for RigidCycles {
    fn dim(&self) -> usize {
        4
    }
    fn flow(
        &self,
        p: f64,
        z0: &[f64],
        t: f64,
        variational: bool,
    ) -> Result<FlowMap, ContinuationError> {
        let end = self.orbit(p, z0, t, variational)?;
        Ok(FlowMap {
            z: end.z.to_vec(),
            phi: end.phi.map(|m| m.to_vec()),
            f_end: end.f.to_vec(),
        })
    }
    fn phase(&self, p: f64, z0: &[f64]) -> (f64, Vec<f64>) {
        let omega = self.param.set(&self.base, p).omega;
        (z0[2] - omega, vec![0.0, 0.0, 1.0, 0.0])
    }
    /// Yes: a Jacobian costs a variational orbit (20 states) and two orbits more than a
    /// residual.
    fn quasi_newton(&self) -> bool {
        true
    }
}

/// What a branch reports about one cycle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CycleInfo {
    /// Period `T`.
    pub period: f64,
    /// Smallest normal force over the orbit (grazing where it reaches 0).
    pub f_n_min: f64,
    /// Half the range of `gamma - Omega tau` over the orbit.
    pub amplitude_gamma: f64,
    /// Half the range of `theta` over the orbit.
    pub amplitude_theta: f64,
    /// Floquet multipliers.
    pub floquet: Floquet,
    /// Mode switches per period: slip reversals, stick entries and exits in the rigid model;
    /// lift-offs and touch-downs (crossings of `rho = 1`) in the full model.
    pub switches: usize,
    /// The fraction of the period in contact with the stator: 1 in the rigid model (its
    /// rotor is in contact by definition, its branches ending at grazing), `time in contact
    /// / T` in the full model (below 1 past `GR`: a partial rub).
    pub contact_fraction: f64,
}

/// The cycle through `u = (z0, T)` at parameter `p`: one period with the monodromy.
pub fn cycle_info(sys: &RigidCycles, u: &[f64], p: f64) -> Result<CycleInfo, ContinuationError> {
    let end = sys.orbit(p, &u[..4], u[4], true)?;
    Ok(cycle_info_of(&end, u[4]))
}

/// The numbers of the cycle of period `period` whose variational orbit (one period, with
/// its monodromy) is `end`.
pub fn cycle_info_of(end: &OrbitEnd, period: f64) -> CycleInfo {
    let m = end.phi.expect("variational run has a monodromy");
    let e = &end.extrema;
    CycleInfo {
        period,
        f_n_min: e.f_n_min,
        amplitude_gamma: 0.5 * (e.gamma_rot.1 - e.gamma_rot.0),
        amplitude_theta: 0.5 * (e.theta.1 - e.theta.0),
        floquet: floquet(&m, 4, true),
        switches: end.switches.len(),
        contact_fraction: 1.0,
    }
}
