//! Typed records of results, as every front end reports them: the columns of a
//! simulation's trajectory (`trajectory.csv`), its summary (`summary.json`), the flat
//! parameter record of every summary file, a backward-whirl cycle's samples (`cycle.csv`)
//! and summary (`cycle.json`). Values only: the command line writes them to files, the
//! Python package hands them out as arrays and dicts, from the same calls.

use crate::continuation::backward::BackwardInfo;
use crate::dynamics::backward::{BackwardCycle, BackwardSettings};
use crate::friction::{FrictionLaw, SignModel};
use crate::motion::MotionStats;
use crate::ode::{Method, Stats};
use crate::params::Params;
use crate::simulate::{ModelKind, Simulation, SimulationSpec};
use serde::Serialize;
use std::collections::BTreeMap;

/// The parameters, flat (the `parameters` object of summary files): the groups, the law's
/// family and coefficients, the sign's treatment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ParamsRecord {
    pub zeta_b: f64,
    pub zeta_t: f64,
    pub r: f64,
    pub m_b: f64,
    pub m_t: f64,
    pub m_f: f64,
    pub r_over_delta: f64,
    pub kappa: f64,
    pub omega: f64,
    pub v_scale: f64,
    pub mu_o: f64,
    /// `coulomb` or `cubic`.
    pub friction: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mu_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v_m: Option<f64>,
    /// `exact` or `regularised`.
    pub friction_mode: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delta_f: Option<f64>,
}

impl From<&Params> for ParamsRecord {
    fn from(p: &Params) -> Self {
        let (friction, mu_m, v_m) = match p.friction.law {
            FrictionLaw::Coulomb { .. } => ("coulomb", None, None),
            FrictionLaw::Cubic { mu_m, v_m, .. } => ("cubic", Some(mu_m), Some(v_m)),
        };
        let (friction_mode, delta_f) = match p.friction.sign {
            SignModel::Regularised { delta_f } => ("regularised", Some(delta_f)),
            SignModel::Exact => ("exact", None),
        };
        ParamsRecord {
            zeta_b: p.zeta_b,
            zeta_t: p.zeta_t,
            r: p.r,
            m_b: p.m_b,
            m_t: p.m_t,
            m_f: p.m_f,
            r_over_delta: p.r_over_delta,
            kappa: p.kappa,
            omega: p.omega,
            v_scale: p.v_scale,
            mu_o: p.mu_o(),
            friction,
            mu_m,
            v_m,
            friction_mode,
            delta_f,
        }
    }
}

/// The column names of a trajectory of `model` (trajectory.csv's header). The rigid model's
/// rows carry its state as the full model's names where they exist (`x = cos gamma`,
/// `y = sin gamma`, `rho = 1`) and `gamma`, `gamma_dot` besides.
pub fn trajectory_names(model: ModelKind) -> &'static [&'static str] {
    match model {
        ModelKind::Full => &[
            "tau",
            "x",
            "y",
            "theta",
            "dx",
            "dy",
            "dtheta",
            "rho",
            "gamma_dot",
            "v_rel",
            "f_n",
        ],
        ModelKind::Rigid => &[
            "tau",
            "x",
            "y",
            "theta",
            "dtheta",
            "gamma",
            "gamma_dot",
            "rho",
            "v_rel",
            "f_n",
        ],
    }
}

/// One row of the trajectory at output sample `k` (in [`trajectory_names`]'s order).
pub fn trajectory_row(model: ModelKind, sim: &Simulation, k: usize) -> Vec<f64> {
    let (t, y, o) = (sim.t[k], &sim.states[k], &sim.observables[k]);
    match model {
        ModelKind::Full => {
            let mut row = vec![t];
            row.extend_from_slice(y);
            row.extend_from_slice(&[o.rho, o.gamma_dot, o.v_rel, o.f_n]);
            row
        }
        ModelKind::Rigid => vec![
            t,
            y[0].cos(),
            y[0].sin(),
            y[1],
            y[3],
            y[0],
            y[2],
            1.0,
            o.v_rel,
            o.f_n,
        ],
    }
}

/// The trajectory column by column, named as [`trajectory_names`].
pub fn trajectory_columns(model: ModelKind, sim: &Simulation) -> Vec<(&'static str, Vec<f64>)> {
    let names = trajectory_names(model);
    let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(sim.t.len()); names.len()];
    for k in 0..sim.t.len() {
        for (c, v) in cols.iter_mut().zip(trajectory_row(model, sim, k)) {
            c.push(v);
        }
    }
    names.iter().copied().zip(cols).collect()
}

/// The solver's work in a summary.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SolverRecord {
    pub method: Method,
    pub steps: u64,
    pub rejected: u64,
    pub rhs_evals: u64,
    pub jac_evals: u64,
    pub lu_decomps: u64,
    pub mode_switches: u64,
    /// Wall-clock time of the run, measured by the caller, s.
    pub wall_time_s: f64,
    /// The Taylor method's order (`method` `taylor` only; absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub taylor_order: Option<usize>,
}

/// The summary of a simulation (summary.json).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimulationSummary {
    /// `full` or `rigid`.
    pub model: &'static str,
    pub parameters: ParamsRecord,
    pub initial_state: Vec<f64>,
    pub t_end: f64,
    pub t_final: f64,
    pub transient: f64,
    pub output_dt: f64,
    pub rtol: f64,
    pub atol: f64,
    pub stick_tol: f64,
    pub solver: SolverRecord,
    /// [`crate::Motion::name`].
    pub motion: &'static str,
    pub whirl_ratio: Option<f64>,
    pub contact_fraction: f64,
    pub stick_fraction: f64,
    pub statistics: MotionStats,
    /// Located events by name, transient included.
    pub events: BTreeMap<&'static str, u64>,
}

impl SimulationSummary {
    /// The summary of `sim`, the run of `spec` that took `wall_time_s` seconds.
    pub fn new(spec: &SimulationSpec, sim: &Simulation, wall_time_s: f64) -> Self {
        let s = &sim.statistics;
        let mut events = BTreeMap::new();
        for e in &sim.events {
            *events.entry(e.name).or_default() += 1;
        }
        let Stats {
            steps,
            rejected,
            rhs_evals,
            jac_evals,
            lu_decomps,
        } = sim.solver;
        SimulationSummary {
            model: match spec.model {
                ModelKind::Full => "full",
                ModelKind::Rigid => "rigid",
            },
            parameters: ParamsRecord::from(&spec.params),
            initial_state: spec.state.clone(),
            t_end: spec.t_end,
            t_final: sim.t_final,
            transient: spec.transient,
            output_dt: spec.output_dt,
            rtol: spec.rtol,
            atol: spec.atol,
            stick_tol: spec.stick_tol,
            solver: SolverRecord {
                method: sim.method,
                steps,
                rejected,
                rhs_evals,
                jac_evals,
                lu_decomps,
                mode_switches: sim.mode_switches,
                wall_time_s,
                taylor_order: sim.taylor_order,
            },
            motion: sim.motion.name(),
            whirl_ratio: s.whirl_ratio,
            contact_fraction: s.contact_fraction,
            stick_fraction: s.stick_fraction,
            statistics: *s,
            events,
        }
    }
}

/// The column names of a backward-whirl cycle's samples (cycle.csv's header).
pub const CYCLE_NAMES: [&str; 7] = ["tau", "theta", "dtheta", "gamma_dot", "v_rel", "f_n", "psi"];

/// The cycle's samples column by column, named as [`CYCLE_NAMES`].
pub fn cycle_columns(c: &BackwardCycle) -> Vec<(&'static str, Vec<f64>)> {
    let rows: Vec<[f64; 7]> = c
        .samples
        .iter()
        .map(|q| [q.tau, q.theta, q.dtheta, q.gamma_dot, q.v_rel, q.f_n, q.psi])
        .collect();
    CYCLE_NAMES
        .iter()
        .enumerate()
        .map(|(j, n)| (*n, rows.iter().map(|r| r[j]).collect()))
        .collect()
}

/// The summary of a backward-whirl cycle (cycle.json).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CycleSummary {
    pub friction_mode: &'static str,
    /// [`crate::BackwardRegion::name`].
    pub classification: &'static str,
    /// [`crate::SteadyKind::name`].
    pub steady: &'static str,
    pub section_points: usize,
    pub section_values: Vec<f64>,
    pub period: Option<f64>,
    pub period_drive: Option<f64>,
    pub stick_fraction: Option<f64>,
    pub stick_intervals: Option<usize>,
    pub f_n_min: Option<f64>,
    pub f_n_max: Option<f64>,
    pub v_rel_max: Option<f64>,
    pub theta_mean: Option<f64>,
    pub theta_amplitude: Option<f64>,
    pub whirl_ratio: Option<f64>,
    pub stick_tol: Option<f64>,
    pub t_end: f64,
    pub returns: usize,
    pub newton: bool,
    pub floquet_max_modulus: f64,
    /// Non-trivial Floquet multipliers `[re, im]` of the Newton-shooting cycle (exact
    /// friction: saltation at every switch), by decreasing modulus.
    pub multipliers: Option<Vec<(f64, f64)>>,
    /// The Newton shooting's record (mode sequence, residual, multipliers).
    pub shooting: Option<BackwardInfo>,
    pub repeat_residual: f64,
    pub solver: Stats,
    pub error: Option<String>,
    pub parameters: ParamsRecord,
    /// The rigid model's `gamma, theta, gamma', theta'` the search started from.
    pub initial_state: Vec<f64>,
    pub settings: BackwardSettings,
    /// Wall-clock time, measured by the caller, s.
    pub wall_time_s: f64,
}

impl CycleSummary {
    /// The summary of `c`, the cycle at `p` with settings `s` started from the rigid
    /// model's `initial_state`, found in `wall_time_s` seconds.
    pub fn new(
        c: &BackwardCycle,
        p: &Params,
        initial_state: Vec<f64>,
        s: &BackwardSettings,
        wall_time_s: f64,
    ) -> Self {
        let st = c.stats;
        CycleSummary {
            friction_mode: c.friction_mode,
            classification: c.region.name(),
            steady: c.steady.kind.name(),
            section_points: c.steady.period,
            section_values: c.steady.points.clone(),
            period: st.map(|s| s.period),
            period_drive: st.map(|s| s.period_drive),
            stick_fraction: st.map(|s| s.stick_fraction),
            stick_intervals: st.map(|s| s.stick_intervals),
            f_n_min: st.map(|s| s.f_n_min),
            f_n_max: st.map(|s| s.f_n_max),
            v_rel_max: st.map(|s| s.v_rel_max),
            theta_mean: st.map(|s| s.theta_mean),
            theta_amplitude: st.map(|s| s.theta_amplitude),
            whirl_ratio: st.map(|s| s.whirl_ratio),
            stick_tol: st.map(|s| s.stick_tol),
            t_end: c.steady.t_end,
            returns: c.steady.returns,
            newton: c.steady.newton,
            floquet_max_modulus: c.steady.stability,
            multipliers: c.shooting.as_ref().map(|i| i.floquet.nontrivial()),
            shooting: c.shooting.clone(),
            repeat_residual: c.steady.residual,
            solver: c.steady.stats,
            error: c.error.clone(),
            parameters: ParamsRecord::from(p),
            initial_state,
            settings: *s,
            wall_time_s,
        }
    }
}

/// The steady backward-whirl cycle at `p` (`jeffcott cycle`): from the rigid model's
/// `state` (`gamma, theta, gamma', theta'`), or from the rolling start
/// ([`crate::dynamics::backward::rolling_start`]) when `state` is `None`. Returns the cycle
/// and the start in the rigid model's coordinates.
pub fn backward_cycle_at(
    p: &Params,
    state: Option<&[f64]>,
    s: &BackwardSettings,
) -> Result<(BackwardCycle, Vec<f64>), String> {
    use crate::dynamics::backward::{backward_cycle, cycle_from, rolling_start};
    use crate::dynamics::frame::PsiFrame;
    match state {
        None => {
            let z = rolling_start(p);
            Ok((backward_cycle(p, s), vec![z[1] - z[0], z[1], z[2], z[3]]))
        }
        Some(y) => {
            if y.len() != 4 {
                return Err(format!(
                    "invalid --state: the rigid model needs 4 values, got {}",
                    y.len()
                ));
            }
            let frame = PsiFrame::new(*p).map_err(|e| e.to_string())?;
            Ok((cycle_from(p, &frame.from_model(0.0, y), s), y.to_vec()))
        }
    }
}

/// Why `c` is not a result, if it is not: the integration failed, or the search reached
/// its time cap without a steady state. (Lift-off is a result: the rigid model's answer is
/// that the rotor leaves the stator.)
pub fn cycle_failure(c: &BackwardCycle, s: &BackwardSettings) -> Option<String> {
    use crate::dynamics::backward::BackwardRegion;
    match c.region {
        BackwardRegion::Error => Some(
            c.error
                .clone()
                .unwrap_or_else(|| "the integration failed".into()),
        ),
        BackwardRegion::Unconverged => Some(format!(
            "no steady state by the time cap tau = {} (--t-max; section states repeating to \
             --cycle-tol {})",
            s.steady.t_max, s.steady.tol
        )),
        _ => None,
    }
}
