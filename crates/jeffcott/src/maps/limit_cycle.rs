//! What follows a Hopf instability of the forward whirl with torsion (Section 4.1, the
//! yellow and green regions of Figs. 6 and 8): the rigid-contact model is integrated from
//! the perturbed equilibrium until either the normal force reaches zero (lift-off: the
//! paper's yellow) or the oscillation settles on a limit cycle in contact (green).
//!
//! - **Perturbation**: `gamma` and `theta` of the equilibrium state `[gamma_o, theta_o,
//!   Omega, 0]` are each increased by `perturbation` (default 1e-4); every generic
//!   perturbation has a component along the unstable pair. With
//!   [`CycleSettings::manifold_start`] (the default) its growth is taken in closed form
//!   to where the orbit reaches an amplitude of up to 0.2 (0.07 to 0.14 at the cells
//!   tested) on the equilibrium's unstable manifold ([`super::unstable_manifold`]), and
//!   integrated from there.
//! - **Poincare section**: maxima of `gamma_hat = gamma - Omega tau - gamma_o` (the paper's
//!   Fig. 7), i.e. `gamma' - Omega` crossing zero downwards, located as events.
//! - **Stopping rule**: stop at the lift-off event `F_n = 0` (falling); or when the section
//!   values `m_k` have converged to a cycle of period 1, 2 or 4 maxima at every chunk end
//!   over a span of `2 / Re(lambda)` (the time scale on which the amplitude evolves), in
//!   contact throughout. Converged: for the last `4p` maxima the lag-`p` differences
//!   `d_k = m_k - m_{k-p}` satisfy `|d_k| <= 0.05 (rho^p - 1) |m_k|`, `rho = exp(2 pi
//!   Re(lambda) / Im(lambda))` the growth per period of the linearised oscillation (so the
//!   linear growth phase never passes the test, however slow), and do not grow, `|d_k| <=
//!   |d_{k-p}|` (or `|d_k|` below `1e-3` of the bound: round-off). The span is the
//!   verification: an oscillation whose envelope is still rising towards lift-off slows
//!   down or turns where a few differences are small, and was taken for a cycle by a test
//!   on the last `2p` maxima alone (Fig. 6b at `Omega = 3.576, mu_o = 0.121`: "cycle" at
//!   `tau = 337.7`, lift-off at `tau = 338.85` for every tolerance; at `Omega = 2.338, mu_o
//!   = 0.152`, `Re(lambda) = 0.0085`: "cycle" at `tau = 1290` after two chunks, lift-off
//!   at `tau` 1354 to 1401 for tolerances 1e-9 to 1e-12).
//!   Otherwise stop at the time cap `t_cap = clamp(growth_lengths / Re(lambda), t_min,
//!   t_max)` with the default `growth_lengths = ln(1/perturbation) + 40` (the linear growth
//!   from the perturbation to O(1) takes `ln(1/perturbation)/Re(lambda)`). Reaching the cap
//!   without lift-off counts as a cycle in contact, reported as not converged.
//!
//! The integration goes in chunks of 20 oscillation periods (at least 10 time units), each
//! a fresh call of the driver, so the convergence test can stop it.

use super::unstable_manifold::UnstableManifold;
use crate::forward_whirl::ForwardWhirl;
use crate::model::{ContactModel, Regularised, RigidContactModel};
use crate::ode::dop853::Dop853;
use crate::ode::{
    integrate_observed, Direction, Event, EventAction, Options, OutputTimes, Sample, Termination,
};
use crate::params::Params;
use crate::stability::Eigen;
use crate::stick_slip::{self, End, ExactOptions, StickSlipError};
use crate::SignModel;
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
    /// Take the perturbation's growth in closed form on the equilibrium's unstable manifold
    /// ([`super::unstable_manifold`]) where exactly one complex pair is unstable; `false`:
    /// integrate it from the perturbed equilibrium (`--lc-literal-start`).
    #[serde(default = "yes")]
    pub manifold_start: bool,
}

fn yes() -> bool {
    true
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
            manifold_start: true,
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
    /// Section points found (those of the integrated part: none of the closed-form growth).
    pub maxima: usize,
    /// Accepted steps.
    pub steps: u64,
}

/// Whether the section values have converged to a cycle of `p` points (see module doc).
fn converged(m: &[f64], rho: f64) -> Option<u8> {
    for p in [1usize, 2, 4] {
        let window = 4 * p;
        if m.len() < window + 2 * p {
            continue;
        }
        let tol = 0.05 * (rho.powi(p as i32) - 1.0);
        let n = m.len();
        let d = |k: usize| (m[k] - m[k - p]).abs();
        if (n - window..n).all(|k| {
            let bound = tol * m[k].abs();
            d(k) <= bound && (d(k) <= d(k - p) || d(k) <= 1e-3 * bound)
        }) {
            return Some(p as u8);
        }
    }
    None
}

/// One chunk of the integration: the section points `(t, gamma)` found, where it ended,
/// whether it ended by lift-off, its steps, and the smallest `F_n` at its step ends.
struct Chunk {
    section: Vec<(f64, f64)>,
    t_final: f64,
    y_final: Vec<f64>,
    lift_off: bool,
    steps: u64,
    f_n_min: f64,
}

/// Integrate the rigid-contact model from the perturbed forward whirl `w` whose
/// linearisation has leading eigenvalues `eig` (real part > 0, complex pair), and decide
/// lift-off versus a limit cycle in contact.
///
/// The friction is that of `p`: with [`SignModel::Exact`] the chunks are integrated with
/// exact set-valued friction ([`crate::stick_slip`]: stick phases of the oscillation are
/// held as a constraint, lift-off is the constraint force reaching 0); with
/// [`SignModel::Regularised`] by DOP853 on the regularised law, with lift-off as an event.
pub fn hopf_outcome(
    p: &Params,
    w: &ForwardWhirl,
    eig: &Eigen,
    s: &CycleSettings,
) -> Result<CycleResult, StickSlipError> {
    let model =
        RigidContactModel::new(*p).map_err(|e| StickSlipError::InvalidInput(e.to_string()))?;
    let (re, im) = (eig.max_re(), eig.leading_im());
    if !(re > 0.0 && im > 0.0) {
        return Err(StickSlipError::InvalidInput(format!(
            "the leading eigenvalue {re} + {im} i is not an unstable complex pair"
        )));
    }
    let rho = (std::f64::consts::TAU * re / im).exp();
    let t_cap = s.t_cap(re);
    let chunk = (20.0 * std::f64::consts::TAU / im).max(10.0);
    let omega = p.omega;
    let gamma_o = w.gamma_o;
    let opts = Options {
        rtol: s.rtol,
        atol: s.atol,
        max_steps: s.max_steps,
        ..Options::default()
    };
    let section = || {
        Event::new("section", Direction::Falling, move |_, y: &[f64]| {
            y[2] - omega
        })
    };
    let exact = p.friction.sign == SignModel::Exact;
    let exact_opts = ExactOptions {
        ode: opts.clone(),
        ..ExactOptions::default()
    };
    let sys = Regularised::new(&model);
    let mut stepper = Dop853::new();
    let mut run_chunk = |t0: f64, y0: &[f64], t1: f64| -> Result<Chunk, StickSlipError> {
        let mut f_n_min = f64::INFINITY;
        if exact {
            let mut observer = |smp: Sample<'_>| {
                if smp.event.is_none() {
                    f_n_min = f_n_min.min(stick_slip::observables(&model, smp.t, smp.y).f_n);
                }
            };
            let sol = stick_slip::integrate_observed(
                &model,
                t0,
                y0,
                t1,
                &exact_opts,
                &OutputTimes::Steps,
                &[section()],
                &mut observer,
            )?;
            Ok(Chunk {
                section: sol.events.iter().map(|e| (e.t, e.y[0])).collect(),
                t_final: sol.t_final,
                lift_off: sol.end == End::LiftOff,
                y_final: sol.y_final,
                steps: sol.stats.steps,
                f_n_min,
            })
        } else {
            let f_n = |t: f64, y: &[f64]| {
                let mut dy = [0.0; 4];
                let mu = model.params().mu_at(model.v_rel(y));
                model.rhs_mu(t, y, mu, &mut dy)
            };
            let events = [
                Event::new("lift-off", Direction::Falling, f_n).with_action(EventAction::Stop),
                section(),
            ];
            let mut observer = |smp: Sample<'_>| {
                if smp.event.is_none() {
                    f_n_min = f_n_min.min(f_n(smp.t, smp.y));
                }
            };
            let sol = integrate_observed(
                &mut stepper,
                &sys,
                t0,
                y0,
                t1,
                &opts,
                &OutputTimes::Steps,
                &events,
                &mut observer,
            )?;
            Ok(Chunk {
                section: sol
                    .events
                    .iter()
                    .filter(|e| e.index == 1)
                    .map(|e| (e.t, e.y[0]))
                    .collect(),
                t_final: sol.t_final,
                lift_off: matches!(sol.termination, Termination::Event(0)),
                y_final: sol.y_final,
                steps: sol.stats.steps,
                f_n_min,
            })
        }
    };
    let (mut t, mut y) = start(p, w, eig, s, t_cap, chunk);
    let mut maxima: Vec<f64> = Vec::new();
    let mut steps = 0;
    // The first of the chunk ends in a row at which the section had converged; the cycle is
    // accepted once they span `verify`.
    let mut first_pass: Option<f64> = None;
    let verify = 2.0 / re;
    loop {
        let t_next = (t + chunk).min(t_cap);
        let c = run_chunk(t, &y, t_next)?;
        steps += c.steps;
        let first_new = maxima.len();
        maxima.extend(c.section.iter().map(|&(te, g)| g - omega * te - gamma_o));
        let amplitude = maxima[first_new..]
            .iter()
            .fold(0.0f64, |a, v| a.max(v.abs()));
        let done = |outcome, converged, period| CycleResult {
            outcome,
            t_end: c.t_final,
            converged,
            period,
            f_n_min: c.f_n_min,
            amplitude,
            maxima: maxima.len(),
            steps,
        };
        if c.lift_off {
            return Ok(done(CycleOutcome::LiftOff, false, 0));
        }
        match (converged(&maxima, rho), first_pass) {
            (Some(per), Some(t1)) if c.t_final - t1 >= verify => {
                return Ok(done(CycleOutcome::Cycle, true, per))
            }
            (Some(_), None) => first_pass = Some(c.t_final),
            (Some(_), Some(_)) => {}
            (None, _) => first_pass = None,
        }
        if c.t_final >= t_cap {
            return Ok(done(CycleOutcome::Cycle, false, 0));
        }
        t = c.t_final;
        y = c.y_final;
    }
}

/// The time and state the integration starts from: the perturbed equilibrium at `tau = 0`,
/// or with [`CycleSettings::manifold_start`] the point its orbit reaches on the unstable
/// manifold ([`UnstableManifold::start`]). If that point lies beyond the cap, the orbit is
/// still in its closed-form growth at the cap (amplitude below the start's, `F_n` above
/// half the equilibrium's: no lift-off; radius below nine tenths of the small cycle's, so
/// the growth per period is above 19 % of the linear one and the section test, which
/// needs 5 %, cannot pass), so the outcome is the cap's whatever is integrated before it:
/// then only the last chunk before the cap is integrated, from the closed-form growth, for
/// the cap's `F_n` and amplitude.
fn start(
    p: &Params,
    w: &ForwardWhirl,
    eig: &Eigen,
    s: &CycleSettings,
    t_cap: f64,
    chunk: f64,
) -> (f64, Vec<f64>) {
    let d = [s.perturbation, s.perturbation, 0.0, 0.0];
    if s.manifold_start {
        if let Some(m) = UnstableManifold::new(p, w, eig) {
            match m.start(&d, s.perturbation) {
                Some(ms) if ms.t < t_cap => return (ms.t, ms.y.to_vec()),
                Some(_) => {
                    let t = (t_cap - chunk).max(0.0);
                    if let Some(y) = m.growth(&d, t) {
                        return (t, y.to_vec());
                    }
                }
                None => {}
            }
        }
    }
    let mut y = w.state(p);
    for k in 0..4 {
        y[k] += d[k];
    }
    (0.0, y.to_vec())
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
