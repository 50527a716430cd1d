//! One period of a converged cycle, sampled densely, and what it shows: the `(theta,
//! theta')` phase portrait and `v_rel(tau)` of the paper's Fig. 10, stick and slip, the
//! smallest normal force.

use super::frame::Flow;
use super::stepper::AnyStepper;
use crate::ode::{integrate, Method, Options, OutputTimes, SolverError, Stats};
use serde::Serialize;

/// One sample of a cycle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CycleSample {
    /// Time from the section point.
    pub tau: f64,
    /// Twist.
    pub theta: f64,
    /// Twist rate.
    pub dtheta: f64,
    /// Whirl speed `gamma'`.
    pub gamma_dot: f64,
    /// Imbalance angle `psi`.
    pub psi: f64,
    /// Slip speed, Eq. (17).
    pub v_rel: f64,
    /// Normal force.
    pub f_n: f64,
    /// Radius (1 for rigid contact).
    pub rho: f64,
}

/// Statistics of one period.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CycleStats {
    /// Period in `tau`.
    pub period: f64,
    /// Period in drive periods `2 pi / Omega`.
    pub period_drive: f64,
    /// Fraction of the period with `|v_rel| < stick_tol`.
    pub stick_fraction: f64,
    /// Number of stick intervals in the period.
    pub stick_intervals: usize,
    /// Smallest normal force.
    pub f_n_min: f64,
    /// Largest normal force.
    pub f_n_max: f64,
    /// Largest `|v_rel|`.
    pub v_rel_max: f64,
    /// Mean twist.
    pub theta_mean: f64,
    /// Half the twist's range.
    pub theta_amplitude: f64,
    /// Mean `gamma'/Omega` (about `-R/delta` in backward whirl).
    pub whirl_ratio: f64,
    /// `|v_rel|` below which contact counts as stick.
    pub stick_tol: f64,
}

/// Sample one period `period` of the cycle through `z0` at `n` equally spaced times
/// (both ends included: the last repeats the first to the cycle's tolerance).
pub fn sample_cycle<F: Flow>(
    flow: &F,
    z0: &[f64],
    period: f64,
    n: usize,
    method: Method,
    rtol: f64,
    atol: f64,
) -> Result<(Vec<CycleSample>, Stats), SolverError> {
    let n = n.max(2);
    let times: Vec<f64> = (0..n)
        .map(|k| (period * k as f64 / (n - 1) as f64).min(period))
        .collect();
    let opts = Options {
        rtol,
        atol,
        ..Options::default()
    };
    let mut st = AnyStepper::new(method);
    let sol = integrate(
        &mut st,
        flow,
        0.0,
        z0,
        period,
        &opts,
        &OutputTimes::Times(times),
        &[],
    )?;
    let out = sol
        .t
        .iter()
        .zip(&sol.y)
        .map(|(&tau, z)| CycleSample {
            tau,
            theta: flow.theta(z),
            dtheta: flow.dtheta(z),
            gamma_dot: flow.gamma_dot(z),
            psi: flow.psi(z),
            v_rel: flow.v_rel(z),
            f_n: flow.f_n(z),
            rho: flow.rho(z),
        })
        .collect();
    Ok((out, sol.stats))
}

/// Statistics of a sampled period (the samples of [`sample_cycle`]; the last sample,
/// equal to the first, is not counted twice).
pub fn cycle_stats(samples: &[CycleSample], omega: f64, stick_tol: f64) -> CycleStats {
    let period = samples.last().map_or(0.0, |s| s.tau);
    let body = &samples[..samples.len().saturating_sub(1).max(1)];
    let m = body.len() as f64;
    let stick: Vec<bool> = body.iter().map(|s| s.v_rel.abs() < stick_tol).collect();
    let n_stick = stick.iter().filter(|b| **b).count();
    // Stick intervals on the periodic sequence: entries from slip into stick.
    let mut intervals = 0;
    for k in 0..stick.len() {
        let prev = stick[(k + stick.len() - 1) % stick.len()];
        if stick[k] && !prev {
            intervals += 1;
        }
    }
    if n_stick == stick.len() && !stick.is_empty() {
        intervals = 1;
    }
    let fold = |f: fn(&CycleSample) -> f64, init: f64, op: fn(f64, f64) -> f64| {
        body.iter().map(f).fold(init, op)
    };
    let th_max = fold(|s| s.theta, f64::NEG_INFINITY, f64::max);
    let th_min = fold(|s| s.theta, f64::INFINITY, f64::min);
    CycleStats {
        period,
        period_drive: period * omega / std::f64::consts::TAU,
        stick_fraction: n_stick as f64 / m,
        stick_intervals: intervals,
        f_n_min: fold(|s| s.f_n, f64::INFINITY, f64::min),
        f_n_max: fold(|s| s.f_n, f64::NEG_INFINITY, f64::max),
        v_rel_max: fold(|s| s.v_rel.abs(), 0.0, f64::max),
        theta_mean: body.iter().map(|s| s.theta).sum::<f64>() / m,
        theta_amplitude: 0.5 * (th_max - th_min),
        whirl_ratio: body.iter().map(|s| s.gamma_dot).sum::<f64>() / (m * omega),
        stick_tol,
    }
}
