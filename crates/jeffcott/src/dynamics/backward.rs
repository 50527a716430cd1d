//! Self-excited backward whirl with torsion (Section 4.2, Eqs. 36-39, Figs. 9-10): the
//! rigid-contact model integrated from rolling backward whirl to its steady limit cycle,
//! and the cycle classified.
//!
//! Start: `gamma' = -(R/delta) Omega`, `theta = theta' = 0` (rigid state
//! `[0, 0, -(R/delta) Omega, 0]`, `v_rel = 0`), as the workload W2. Section: the drive
//! phase, `psi = Omega tau - gamma + theta = 0 mod 2 pi` (the imbalance seen from the
//! contact point; in backward whirl `psi` rotates at about `Omega (1 + R/delta)`), so a
//! cycle of `p` section points closes after `p` turns of `psi`. Regions:
//!
//! - `lift-off`: `F_n` reached zero (on the cycle or on the way to it: the constraint
//!   `rho = 1` ends there);
//! - `pure-stick`: `|v_rel| < stick_tol` over the whole sampled cycle;
//! - `stick-slip`: intervals of both;
//! - `slip`: `|v_rel| >= stick_tol` throughout;
//! - `unconverged`: no steady state by the time cap; `error`: the integration failed.

use super::cycle::{cycle_stats, sample_cycle, CycleSample, CycleStats};
use super::frame::PsiFrame;
use super::section::PoincareSection;
use super::steady::{find_steady, Steady, SteadyKind, SteadySettings};
use crate::ode::Method;
use crate::params::Params;
use serde::Serialize;

/// The regions of the backward-whirl map (Fig. 9).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BackwardRegion {
    /// `v_rel ~ 0` over the whole cycle.
    PureStick,
    /// Intervals of stick and of slip.
    StickSlip,
    /// Slip throughout.
    Slip,
    /// `F_n < 0` reached.
    LiftOff,
    /// No steady state by the cap.
    Unconverged,
    /// The integration failed.
    Error,
}

impl BackwardRegion {
    /// All regions, in the order of their index.
    pub const ALL: [BackwardRegion; 6] = [
        BackwardRegion::PureStick,
        BackwardRegion::StickSlip,
        BackwardRegion::Slip,
        BackwardRegion::LiftOff,
        BackwardRegion::Unconverged,
        BackwardRegion::Error,
    ];

    /// Name in files.
    pub fn name(&self) -> &'static str {
        match self {
            BackwardRegion::PureStick => "pure-stick",
            BackwardRegion::StickSlip => "stick-slip",
            BackwardRegion::Slip => "slip",
            BackwardRegion::LiftOff => "lift-off",
            BackwardRegion::Unconverged => "unconverged",
            BackwardRegion::Error => "error",
        }
    }
}

/// Settings of the backward-whirl cycle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BackwardSettings {
    /// Steady-state detection (section: the drive phase).
    pub steady: SteadySettings,
    /// `|v_rel|` below which contact counts as stick.
    pub stick_tol: f64,
    /// Samples of the cycle per section point.
    pub samples_per_point: usize,
}

impl Default for BackwardSettings {
    fn default() -> Self {
        BackwardSettings {
            steady: SteadySettings {
                section: PoincareSection::DrivePhase,
                method: Method::Rodas,
                rtol: 1e-8,
                atol: 1e-10,
                tol: 1e-7,
                t_max: 2e3,
                window: 200.0,
                ..SteadySettings::default()
            },
            stick_tol: 1e-4,
            samples_per_point: 400,
        }
    }
}

/// The steady backward whirl at one point.
#[derive(Clone, Debug, Serialize)]
pub struct BackwardCycle {
    /// Region.
    pub region: BackwardRegion,
    /// The steady state found.
    pub steady: Steady,
    /// Statistics of the sampled cycle (converged cycles only).
    pub stats: Option<CycleStats>,
    /// The samples (converged cycles only).
    #[serde(skip)]
    pub samples: Vec<CycleSample>,
    /// Error message when the integration failed.
    pub error: Option<String>,
}

/// The rolling backward-whirl start `[psi, theta, gamma', theta'] = [0, 0, -(R/delta)
/// Omega, 0]`.
pub fn rolling_start(p: &Params) -> [f64; 4] {
    [0.0, 0.0, -p.r_over_delta * p.omega, 0.0]
}

/// Integrate to the steady backward whirl at `p` from the rolling start and classify it.
pub fn backward_cycle(p: &Params, s: &BackwardSettings) -> BackwardCycle {
    cycle_from(p, &rolling_start(p), s)
}

/// Integrate from `z0` (in the frame `[psi, theta, gamma', theta']`) to the steady cycle
/// at `p` and classify it.
pub fn cycle_from(p: &Params, z0: &[f64], s: &BackwardSettings) -> BackwardCycle {
    let fail = |msg: String| BackwardCycle {
        region: BackwardRegion::Error,
        steady: Steady {
            kind: SteadyKind::Unconverged,
            period: 0,
            points: vec![],
            z: vec![],
            cycle_time: 0.0,
            t_end: 0.0,
            returns: 0,
            residual: f64::NAN,
            newton: false,
            stability: f64::NAN,
            stats: Default::default(),
        },
        stats: None,
        samples: vec![],
        error: Some(msg),
    };
    let flow = match PsiFrame::new(*p) {
        Ok(f) => f,
        Err(e) => return fail(e.to_string()),
    };
    let steady = match find_steady(&flow, z0, &s.steady) {
        Ok(st) => st,
        Err(e) => return fail(e.to_string()),
    };
    let region = match steady.kind {
        SteadyKind::LiftOff => BackwardRegion::LiftOff,
        SteadyKind::Unconverged | SteadyKind::ContactLoss | SteadyKind::Equilibrium => {
            BackwardRegion::Unconverged
        }
        SteadyKind::Cycle => BackwardRegion::Slip, // refined below
    };
    if steady.kind != SteadyKind::Cycle {
        return BackwardCycle {
            region,
            steady,
            stats: None,
            samples: vec![],
            error: None,
        };
    }
    let n = s.samples_per_point * steady.period + 1;
    let (samples, _) = match sample_cycle(
        &flow,
        &steady.z,
        steady.cycle_time,
        n,
        s.steady.method,
        s.steady.rtol,
        s.steady.atol,
    ) {
        Ok(v) => v,
        Err(e) => return fail(e.to_string()),
    };
    let st = cycle_stats(&samples, p.omega, s.stick_tol);
    let region = if st.f_n_min < 0.0 {
        BackwardRegion::LiftOff
    } else if st.stick_fraction >= 1.0 {
        BackwardRegion::PureStick
    } else if st.stick_fraction > 0.0 {
        BackwardRegion::StickSlip
    } else {
        BackwardRegion::Slip
    };
    BackwardCycle {
        region,
        steady,
        stats: Some(st),
        samples,
        error: None,
    }
}
