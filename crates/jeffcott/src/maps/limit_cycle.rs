//! What follows a Hopf instability of the forward whirl with torsion (Section 4.1, the
//! yellow and green regions of Figs. 6 and 8): the rigid-contact model is integrated from
//! the perturbed equilibrium until either the normal force reaches zero (lift-off: the
//! paper's yellow) or the oscillation settles on a limit cycle in contact (green).
//!
//! - **Perturbation**: `gamma` and `theta` of the equilibrium state `[gamma_o, theta_o,
//!   Omega, 0]` are each increased by `perturbation` (default 1e-4); every generic
//!   perturbation has a component along the unstable pair.
//! - **Poincare section**: maxima of `gamma_hat = gamma - Omega tau - gamma_o` (the paper's
//!   Fig. 7), i.e. `gamma' - Omega` crossing zero downwards, located as events.
//! - **Stopping rule**: stop at the lift-off event `F_n = 0` (falling); or when the section
//!   values `m_k` have converged to a cycle of period 1, 2 or 4 maxima: for the last `2p`
//!   maxima `|m_k - m_{k-p}| <= 0.05 (rho^p - 1) |m_k|`, `rho = exp(2 pi Re(lambda) /
//!   Im(lambda))` the growth per period of the linearised oscillation (so the linear growth
//!   phase never passes the test, however slow); or at the time cap
//!   `t_cap = clamp(growth_lengths / Re(lambda), t_min, t_max)` with the default
//!   `growth_lengths = ln(1/perturbation) + 40` (the linear growth from the perturbation to
//!   O(1) takes `ln(1/perturbation)/Re(lambda)`). Reaching the cap without lift-off counts
//!   as a cycle in contact, reported as not converged.
//!
//! The integration goes in chunks of 20 oscillation periods (at least 10 time units), each
//! a fresh call of the driver, so the convergence test can stop it.

use crate::forward_whirl::ForwardWhirl;
use crate::model::{ContactModel, Regularised, RigidContactModel};
use crate::ode::dop853::Dop853;
use crate::ode::{
    integrate_observed, Direction, Event, EventAction, Options, OutputTimes, Sample, SolverError,
    Termination,
};
use crate::params::Params;
use crate::stability::Eigen;
use serde::{Deserialize, Serialize};

/// Settings of the limit-cycle decision.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CycleSettings {
    /// Added to `gamma` and to `theta` of the equilibrium.
    pub perturbation: f64,
    /// The cap in units of `1/Re(lambda)`; `None`: `ln(1/perturbation) + 40`.
    pub growth_lengths: Option<f64>,
    /// Smallest cap.
    pub t_min: f64,
    /// Largest cap.
    pub t_max: f64,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Step limit per chunk.
    pub max_steps: u64,
}

impl Default for CycleSettings {
    fn default() -> Self {
        CycleSettings {
            perturbation: 1e-4,
            growth_lengths: None,
            t_min: 200.0,
            t_max: 2e4,
            rtol: 1e-9,
            atol: 1e-12,
            max_steps: 2_000_000,
        }
    }
}

impl CycleSettings {
    /// The time cap for a leading eigenvalue with real part `re > 0`.
    pub fn t_cap(&self, re: f64) -> f64 {
        let k = self
            .growth_lengths
            .unwrap_or((1.0 / self.perturbation).ln() + 40.0);
        (k / re).clamp(self.t_min, self.t_max)
    }
}

/// The outcome of the oscillation after a Hopf instability.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CycleOutcome {
    /// `F_n` reached zero: the rotor lifts off (yellow).
    LiftOff,
    /// The motion stayed in contact up to convergence or the cap (green).
    Cycle,
}

/// The result of [`hopf_outcome`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CycleResult {
    /// The decision.
    pub outcome: CycleOutcome,
    /// Time reached.
    pub t_end: f64,
    /// Whether the section converged (a cycle of `period` maxima); false at the cap or on
    /// lift-off.
    pub converged: bool,
    /// Period of the converged cycle in section points (1, 2 or 4; 0 if not converged).
    pub period: u8,
    /// Smallest `F_n` at the step ends of the last chunk.
    pub f_n_min: f64,
    /// Largest `|gamma_hat|` among the section points of the last chunk.
    pub amplitude: f64,
    /// Section points found.
    pub maxima: usize,
    /// Accepted steps.
    pub steps: u64,
}

/// Whether the section values have converged to a cycle of `p` points (see module doc).
fn converged(m: &[f64], rho: f64) -> Option<u8> {
    for p in [1usize, 2, 4] {
        let need = 2 * p + p + 2;
        if m.len() < need.max(8) {
            continue;
        }
        let tol = 0.05 * (rho.powi(p as i32) - 1.0);
        let n = m.len();
        if (n - 2 * p..n).all(|k| (m[k] - m[k - p]).abs() <= tol * m[k].abs()) {
            return Some(p as u8);
        }
    }
    None
}

/// Integrate the rigid-contact model from the perturbed forward whirl `w` whose
/// linearisation has leading eigenvalues `eig` (real part > 0, complex pair), and decide
/// lift-off versus a limit cycle in contact.
pub fn hopf_outcome(
    p: &Params,
    w: &ForwardWhirl,
    eig: &Eigen,
    s: &CycleSettings,
) -> Result<CycleResult, SolverError> {
    let model = RigidContactModel::new(*p).map_err(|e| SolverError::InvalidInput(e.to_string()))?;
    let sys = Regularised::new(&model);
    let (re, im) = (eig.max_re(), eig.leading_im());
    if !(re > 0.0 && im > 0.0) {
        return Err(SolverError::InvalidInput(format!(
            "the leading eigenvalue {re} + {im} i is not an unstable complex pair"
        )));
    }
    let rho = (std::f64::consts::TAU * re / im).exp();
    let t_cap = s.t_cap(re);
    let chunk = (20.0 * std::f64::consts::TAU / im).max(10.0);
    let omega = p.omega;
    let gamma_o = w.gamma_o;
    let f_n = |t: f64, y: &[f64]| {
        let mut dy = [0.0; 4];
        let mu = model.params().mu_at(model.v_rel(y));
        model.rhs_mu(t, y, mu, &mut dy)
    };
    let events = [
        Event::new("lift-off", Direction::Falling, f_n).with_action(EventAction::Stop),
        Event::new("section", Direction::Falling, move |_, y: &[f64]| {
            y[2] - omega
        }),
    ];
    let opts = Options {
        rtol: s.rtol,
        atol: s.atol,
        max_steps: s.max_steps,
        ..Options::default()
    };
    let mut y = w.state(p).to_vec();
    y[0] += s.perturbation;
    y[1] += s.perturbation;
    let mut t = 0.0;
    let mut maxima: Vec<f64> = Vec::new();
    let mut steps = 0;
    let mut stepper = Dop853::new();
    loop {
        let t_next = (t + chunk).min(t_cap);
        let mut f_n_min = f64::INFINITY;
        let mut observer = |smp: Sample<'_>| {
            if smp.event.is_none() {
                f_n_min = f_n_min.min(f_n(smp.t, smp.y));
            }
        };
        let sol = integrate_observed(
            &mut stepper,
            &sys,
            t,
            &y,
            t_next,
            &opts,
            &OutputTimes::Steps,
            &events,
            &mut observer,
        )?;
        steps += sol.stats.steps;
        let first_new = maxima.len();
        for e in sol.events.iter().filter(|e| e.index == 1) {
            maxima.push(e.y[0] - omega * e.t - gamma_o);
        }
        let amplitude = maxima[first_new..]
            .iter()
            .fold(0.0f64, |a, v| a.max(v.abs()));
        let done = |outcome, converged, period| CycleResult {
            outcome,
            t_end: sol.t_final,
            converged,
            period,
            f_n_min,
            amplitude,
            maxima: maxima.len(),
            steps,
        };
        if let Termination::Event(0) = sol.termination {
            return Ok(done(CycleOutcome::LiftOff, false, 0));
        }
        if let Some(per) = converged(&maxima, rho) {
            return Ok(done(CycleOutcome::Cycle, true, per));
        }
        if sol.t_final >= t_cap {
            return Ok(done(CycleOutcome::Cycle, false, 0));
        }
        t = sol.t_final;
        y = sol.y_final;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn convergence_rule() {
        let rho = 1.1f64;
        // Linear growth never passes.
        let lin: Vec<f64> = (0..40).map(|k| 1e-4 * rho.powi(k)).collect();
        assert_eq!(converged(&lin, rho), None);
        // A settled period-1 and a period-2 cycle pass.
        let c1: Vec<f64> = (0..12).map(|k| 0.3 + 1e-6 * 0.5f64.powi(k)).collect();
        assert_eq!(converged(&c1, rho), Some(1));
        let c2: Vec<f64> = (0..16)
            .map(|k| if k % 2 == 0 { 0.3 } else { 0.2 })
            .collect();
        assert_eq!(converged(&c2, rho), Some(2));
    }
}
