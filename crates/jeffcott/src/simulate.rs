//! One simulation of either model: integration with contact, lift-off and stick events,
//! a sampled trajectory, solver statistics, and the classified motion.

use crate::model::{ContactModel, FullModel, Observables, Regularised, RigidContactModel};
use crate::motion::{classify, Motion, MotionStats};
use crate::ode::{
    bdf::Bdf, dop853::Dop853, integrate_observed, radau::Radau5, rosenbrock::Rodas, taylor,
    Direction, Event, EventAction, Method, Options, OutputTimes, Sample, SolverError, Stats,
    Stepper, Termination,
};
use crate::params::{ParamError, Params};
use crate::stick_slip::{self, End, ExactOptions, Mode, StickSlipError, StickSlipModel};
use crate::SignModel;
use serde::{Deserialize, Serialize};
use std::cell::Cell;
use std::fmt;

/// Which model to integrate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    /// The full 6-state model with a compliant stator.
    Full,
    /// The 4-state rigid-contact model.
    Rigid,
}

impl ModelKind {
    /// Number of states.
    pub fn dim(&self) -> usize {
        match self {
            ModelKind::Full => 6,
            ModelKind::Rigid => 4,
        }
    }

    /// The default initial state, the command line's: full `[1.001, 0, 0, 0, -20, 0]`
    /// (rolling on the stator, Fig. 4's backward whirl), rigid `[0, 0, -6.6, 0]` (rolling
    /// backward whirl at `Omega = 0.66`, `gamma' = -(R/delta) Omega`, workload W2).
    pub fn default_state(&self) -> Vec<f64> {
        match self {
            ModelKind::Full => vec![1.001, 0.0, 0.0, 0.0, -20.0, 0.0],
            ModelKind::Rigid => vec![0.0, 0.0, -6.6, 0.0],
        }
    }
}

/// Which integrator to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MethodChoice {
    /// By the problem's stiff scales (README "Benchmarks", measured on W1 and W2 at
    /// rtol 1e-8):
    ///
    /// - regularised friction with a stiff law (`delta_f v_scale >= 1e3`: the
    ///   regularisation is narrower than 1e-3 in `v_rel`) on the **full** model, whose
    ///   compliant stator (`kappa`) adds the stiff contact scale: the **BDF** (on W1 60
    ///   times fewer steps than Rodas5P and about 70 times faster; the motion settles on
    ///   the stiff slow manifold of rolling, where a one-step linearly implicit method
    ///   misses the atan's curvature);
    /// - the same law on the **rigid** model (the regularisation is its only stiff scale):
    ///   **Rodas5P** (on W2, stick-slip through the atan's steep region 457 times, the BDF
    ///   takes twice the steps and is 1.15 times slower, its order and history restarting
    ///   at every transition);
    /// - otherwise (exact friction, whose mode segments are not stiff, or a mild
    ///   regularisation) **DOP853**; also on the rigid model with exact friction, where
    ///   [`MethodChoice::Taylor`] costs the same and is ten times more accurate through
    ///   stick-slip (W2, a Fig. 9 cell) but eight times less accurate in pure stick at
    ///   rtol 1e-8 (Fig. 10(c); README, "The Taylor method on the rigid model's segments").
    Auto,
    /// DOP853.
    Dop853,
    /// Rodas.
    Rodas,
    /// Radau5.
    Radau5,
    /// The variable-order BDF/NDF.
    Bdf,
    /// The Taylor series method ([`crate::ode::taylor`]) on the mode segments of the
    /// **rigid** model with **exact** friction (the only model that gives its fields'
    /// Taylor coefficients), of order [`SimulationSpec::taylor_order`].
    Taylor,
}

impl MethodChoice {
    /// The method this choice resolves to for the given model and parameters (the rule of
    /// [`MethodChoice::Auto`]).
    pub fn resolve(&self, model: ModelKind, p: &Params) -> Method {
        match self {
            MethodChoice::Dop853 => Method::Dop853,
            MethodChoice::Rodas => Method::Rodas,
            MethodChoice::Radau5 => Method::Radau5,
            MethodChoice::Bdf => Method::Bdf,
            MethodChoice::Taylor => Method::Taylor,
            MethodChoice::Auto => match (p.friction.sign, model) {
                (SignModel::Regularised { delta_f }, m) if delta_f * p.v_scale >= 1e3 => match m {
                    ModelKind::Full => Method::Bdf,
                    ModelKind::Rigid => Method::Rodas,
                },
                _ => Method::Dop853,
            },
        }
    }
}

/// What to simulate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimulationSpec {
    /// The model.
    pub model: ModelKind,
    /// Its parameters.
    pub params: Params,
    /// Initial state (`[x, y, theta, x', y', theta']` or `[gamma, theta, gamma', theta']`).
    pub state: Vec<f64>,
    /// End time.
    pub t_end: f64,
    /// Time discarded before statistics and output.
    pub transient: f64,
    /// Output interval of the trajectory.
    pub output_dt: f64,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Integrator.
    pub method: MethodChoice,
    /// `|v_rel|` below which contact counts as stick (non-dimensional).
    pub stick_tol: f64,
    /// Step limit.
    pub max_steps: u64,
    /// The order of the Taylor method ([`MethodChoice::Taylor`] only; `None`:
    /// [`taylor::DEFAULT_ORDER`]), in `taylor::MIN_ORDER..=taylor::MAX_ORDER`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub taylor_order: Option<usize>,
}

impl SimulationSpec {
    /// The default end time, 200.
    pub const DEFAULT_T_END: f64 = 200.0;
    /// The default output interval, 0.005.
    pub const DEFAULT_OUTPUT_DT: f64 = 0.005;
    /// The default relative tolerance, 1e-8.
    pub const DEFAULT_RTOL: f64 = 1e-8;
    /// The default absolute tolerance, 1e-10.
    pub const DEFAULT_ATOL: f64 = 1e-10;
    /// The default stick tolerance on `|v_rel|` (regularised friction only), 1e-4.
    pub const DEFAULT_STICK_TOL: f64 = 1e-4;
    /// The default step limit, 5e7.
    pub const DEFAULT_MAX_STEPS: u64 = 50_000_000;

    /// The default transient for an end time: half of it.
    pub fn default_transient(t_end: f64) -> f64 {
        t_end / 2.0
    }

    /// Defaults around the given model, parameters and initial state; they are the
    /// command line's (`jeffcott simulate` takes them from here): `t_end = 200`, transient
    /// `t_end / 2 = 100`, output every 0.005, rtol 1e-8, atol 1e-10, automatic method,
    /// stick tolerance 1e-4, at most 5e7 steps.
    pub fn new(model: ModelKind, params: Params, state: Vec<f64>) -> Self {
        SimulationSpec {
            model,
            params,
            state,
            t_end: Self::DEFAULT_T_END,
            transient: Self::default_transient(Self::DEFAULT_T_END),
            output_dt: Self::DEFAULT_OUTPUT_DT,
            rtol: Self::DEFAULT_RTOL,
            atol: Self::DEFAULT_ATOL,
            method: MethodChoice::Auto,
            stick_tol: Self::DEFAULT_STICK_TOL,
            max_steps: Self::DEFAULT_MAX_STEPS,
            taylor_order: None,
        }
    }

    /// The Taylor method's order this simulation runs with: `Some` when its method
    /// resolves to [`Method::Taylor`].
    pub fn resolved_taylor_order(&self) -> Option<usize> {
        (self.method.resolve(self.model, &self.params) == Method::Taylor)
            .then(|| self.taylor_order.unwrap_or(taylor::DEFAULT_ORDER))
    }
}

impl Default for SimulationSpec {
    /// What `jeffcott simulate` runs without options: the full model with
    /// [`Params::default`] (exact Coulomb friction, `mu_o = 0.6`, `Omega = 2`) from
    /// [`ModelKind::default_state`] (Fig. 4's backward whirl).
    fn default() -> Self {
        SimulationSpec::new(
            ModelKind::Full,
            Params::default(),
            ModelKind::Full.default_state(),
        )
    }
}

/// Why a simulation could not be done.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// A model parameter is out of range.
    Param(ParamError),
    /// A simulation setting is out of range: its name and the valid range.
    Setting {
        /// The setting (`t_end`, `state`, ...).
        name: &'static str,
        /// What is wrong and what is valid.
        message: String,
    },
    /// The integrator failed.
    Solver(SolverError),
    /// The exact stick-slip integration failed beyond a segment's solver (chattering,
    /// a Zeno point).
    StickSlip(StickSlipError),
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Param(e) => write!(f, "{e}"),
            SimError::Setting { name, message } => write!(f, "invalid {name}: {message}"),
            SimError::Solver(e) => write!(f, "integration failed: {e}"),
            SimError::StickSlip(e) => write!(f, "exact stick-slip integration failed: {e}"),
        }
    }
}

impl std::error::Error for SimError {}

impl From<ParamError> for SimError {
    fn from(e: ParamError) -> Self {
        SimError::Param(e)
    }
}

impl From<StickSlipError> for SimError {
    fn from(e: StickSlipError) -> Self {
        match e {
            StickSlipError::Solver(e) => SimError::Solver(e),
            StickSlipError::InvalidInput(m) => SimError::Setting {
                name: "state",
                message: m,
            },
            e => SimError::StickSlip(e),
        }
    }
}

impl From<SolverError> for SimError {
    fn from(e: SolverError) -> Self {
        SimError::Solver(e)
    }
}

/// A located event of a simulation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NamedEvent {
    /// `contact-onset`, `contact-loss`, `lift-off`, `stick-entry` or `stick-exit`.
    pub name: &'static str,
    /// Time.
    pub t: f64,
}

/// The result of a simulation.
#[derive(Clone, Debug, Serialize)]
pub struct Simulation {
    /// The method used.
    pub method: Method,
    /// Output times (after the transient).
    pub t: Vec<f64>,
    /// States at the output times.
    pub states: Vec<Vec<f64>>,
    /// Observables at the output times.
    pub observables: Vec<Observables>,
    /// Every located event, transient included.
    pub events: Vec<NamedEvent>,
    /// Solver work.
    pub solver: Stats,
    /// Statistics after the transient.
    pub statistics: MotionStats,
    /// The classified motion.
    pub motion: Motion,
    /// Time reached (less than `t_end` when the rigid model lifted off).
    pub t_final: f64,
    /// Exact friction: the mode history (transient included); empty when regularised.
    pub modes: Vec<stick_slip::ModeInterval>,
    /// Exact friction: the number of mode switches; 0 when regularised.
    pub mode_switches: u64,
    /// The Taylor method's order ([`Method::Taylor`] only).
    pub taylor_order: Option<usize>,
}

fn setting(name: &'static str, message: String) -> SimError {
    SimError::Setting { name, message }
}

/// Check the settings of a simulation.
pub fn validate(spec: &SimulationSpec) -> Result<(), SimError> {
    spec.params.validate()?;
    let n = spec.model.dim();
    if spec.state.len() != n {
        return Err(setting(
            "state",
            format!(
                "the {} model needs {n} values, got {}",
                model_name(spec.model),
                spec.state.len()
            ),
        ));
    }
    if let Some(v) = spec.state.iter().find(|v| !v.is_finite()) {
        return Err(setting("state", format!("values must be finite, got {v}")));
    }
    if !(spec.t_end.is_finite() && spec.t_end > 0.0) {
        return Err(setting(
            "t_end",
            format!("must be finite and > 0, got {}", spec.t_end),
        ));
    }
    if !(spec.transient.is_finite() && spec.transient >= 0.0 && spec.transient < spec.t_end) {
        return Err(setting(
            "transient",
            format!(
                "must be in [0, t_end) = [0, {}), got {}",
                spec.t_end, spec.transient
            ),
        ));
    }
    if !(spec.output_dt.is_finite() && spec.output_dt > 0.0) {
        return Err(setting(
            "output_dt",
            format!("must be finite and > 0, got {}", spec.output_dt),
        ));
    }
    let rows = (spec.t_end - spec.transient) / spec.output_dt;
    if rows > 5e7 {
        return Err(setting(
            "output_dt",
            format!("gives {rows:.0} output rows; at most 5e7 (make it larger)"),
        ));
    }
    if !(spec.rtol.is_finite() && spec.rtol > 0.0 && spec.rtol < 1.0) {
        return Err(setting(
            "rtol",
            format!("must be in (0, 1), got {}", spec.rtol),
        ));
    }
    if !(spec.atol.is_finite() && spec.atol > 0.0) {
        return Err(setting(
            "atol",
            format!("must be finite and > 0, got {}", spec.atol),
        ));
    }
    if !(spec.stick_tol.is_finite() && spec.stick_tol > 0.0) {
        return Err(setting(
            "stick_tol",
            format!("must be finite and > 0, got {}", spec.stick_tol),
        ));
    }
    if let (SignModel::Exact, MethodChoice::Rodas | MethodChoice::Radau5 | MethodChoice::Bdf) =
        (spec.params.friction.sign, spec.method)
    {
        return Err(setting(
            "method",
            "rodas, radau5 and bdf are for the stiff regularised friction; friction_mode exact \
             integrates its mode segments with dop853 or, on the rigid model, taylor (use \
             --method auto, dop853 or taylor)"
                .into(),
        ));
    }
    validate_taylor(spec)
}

/// The Taylor method's settings: the rigid model with exact friction, an order in range,
/// and an order only where the method is the Taylor method.
fn validate_taylor(spec: &SimulationSpec) -> Result<(), SimError> {
    if spec.method == MethodChoice::Taylor {
        if spec.model != ModelKind::Rigid {
            return Err(setting(
                "method",
                "taylor needs the rigid model (--model rigid), whose mode fields give their \
                 Taylor coefficients; the full model takes auto or dop853 with exact friction"
                    .into(),
            ));
        }
        if spec.params.friction.sign != SignModel::Exact {
            return Err(setting(
                "method",
                "taylor needs exact friction (--friction-mode exact); the regularised law \
                 takes auto, dop853, rodas, radau5 or bdf"
                    .into(),
            ));
        }
    }
    if let Some(p) = spec.taylor_order {
        if !(taylor::MIN_ORDER..=taylor::MAX_ORDER).contains(&p) {
            return Err(setting(
                "taylor_order",
                format!(
                    "must be a whole number in {}..={}, got {p}",
                    taylor::MIN_ORDER,
                    taylor::MAX_ORDER
                ),
            ));
        }
        if spec.resolved_taylor_order().is_none() {
            return Err(setting(
                "taylor_order",
                "applies to --method taylor only (with the rigid model and exact friction)".into(),
            ));
        }
    }
    Ok(())
}

fn model_name(m: ModelKind) -> &'static str {
    match m {
        ModelKind::Full => "full",
        ModelKind::Rigid => "rigid",
    }
}

/// Run a simulation.
pub fn simulate(spec: &SimulationSpec) -> Result<Simulation, SimError> {
    validate(spec)?;
    match spec.model {
        ModelKind::Full => run(&FullModel::new(spec.params)?, spec),
        ModelKind::Rigid => run(&RigidContactModel::new(spec.params)?, spec),
    }
}

fn run<M: StickSlipModel>(model: &M, spec: &SimulationSpec) -> Result<Simulation, SimError> {
    let method = spec.method.resolve(spec.model, &spec.params);
    if spec.params.friction.sign == SignModel::Exact {
        return run_exact(model, spec);
    }
    match method {
        Method::Dop853 => run_with(model, spec, &mut Dop853::new(), method),
        Method::Rodas => run_with(model, spec, &mut Rodas::new(), method),
        Method::Radau5 => run_with(model, spec, &mut Radau5::new(), method),
        Method::Bdf => run_with(model, spec, &mut Bdf::new(), method),
        // Refused by `validate` (the regularised system has no Taylor coefficients).
        Method::Taylor => Err(setting(
            "method",
            "taylor needs exact friction (--friction-mode exact)".into(),
        )),
    }
}

/// Statistics sampling interval: fine enough to unwrap the polar angle
/// (`|gamma'| dt < 1/4`, with `|gamma'|` bounded by `(R/delta + 1) Omega + 5`).
fn stats_dt(spec: &SimulationSpec) -> (f64, usize) {
    let p = &spec.params;
    let max_dt = 0.25 / ((p.r_over_delta + 1.0) * p.omega + 5.0);
    let m = (spec.output_dt / max_dt).ceil().max(1.0) as usize;
    (spec.output_dt / m as f64, m)
}

struct Accumulator {
    t_last: f64,
    in_contact: bool,
    sticking: bool,
    contact_time: f64,
    stick_time: f64,
    gamma_prev: f64,
    gamma_unwrapped: f64,
    gamma_start: Option<f64>,
    rho_min: f64,
    rho_max: f64,
    f_n_min: f64,
    f_n_max: f64,
    onsets: u64,
    stick_entries: u64,
}

/// The two event functions of the regularised run, `rho - 1` (contact) and
/// `|v_rel| - stick_tol` (stick), evaluated together (one `hypot` for both) with the last
/// state and values kept: the rising and the falling crossings of one function are two
/// events (two names), which the driver samples one after the other at the same points,
/// so every sample after the first at a point is a look-up (the same numbers, bit for
/// bit, as evaluating each function on its own).
struct EventGeometry<'m, M> {
    model: &'m M,
    stick_tol: f64,
    /// The last state (up to 6 components, bit patterns; `valid` once set) and
    /// `(rho - 1, |v_rel| - stick_tol)` there, in scalar cells (a cell of the whole
    /// record is copied by a library call on every access).
    key: [Cell<u64>; 6],
    valid: Cell<bool>,
    g: [Cell<f64>; 2],
}

impl<'m, M: ContactModel> EventGeometry<'m, M> {
    fn new(model: &'m M, stick_tol: f64) -> Self {
        EventGeometry {
            model,
            stick_tol,
            key: Default::default(),
            valid: Cell::new(false),
            g: Default::default(),
        }
    }

    #[inline]
    fn compute(&self, y: &[f64]) -> (f64, f64) {
        let (rho, v_rel) = self.model.rho_and_v_rel(y);
        (rho - 1.0, v_rel.abs() - self.stick_tol)
    }

    /// `(rho - 1, |v_rel| - stick_tol)` at `y`.
    #[inline]
    fn eval(&self, y: &[f64]) -> (f64, f64) {
        if y.len() > self.key.len() {
            return self.compute(y);
        }
        if self.valid.get() {
            // Branch-free comparison of the bit patterns (the state's length is fixed).
            let diff = self
                .key
                .iter()
                .zip(y)
                .fold(0u64, |acc, (k, v)| acc | (k.get() ^ v.to_bits()));
            if diff == 0 {
                return (self.g[0].get(), self.g[1].get());
            }
        }
        let g = self.compute(y);
        for (k, v) in self.key.iter().zip(y) {
            k.set(v.to_bits());
        }
        self.valid.set(true);
        self.g[0].set(g.0);
        self.g[1].set(g.1);
        g
    }
}

fn run_with<M: ContactModel, S: Stepper>(
    model: &M,
    spec: &SimulationSpec,
    stepper: &mut S,
    method: Method,
) -> Result<Simulation, SimError> {
    let sys = Regularised::new(model);
    let p = *model.params();
    let (dt, every) = stats_dt(spec);
    let t_a = spec.transient;
    let times = sample_times(spec, dt);
    let stick_tol = spec.stick_tol;
    let rigid = model.dim() == 4;
    let geometry = EventGeometry::new(model, stick_tol);
    let contact_g = |y: &[f64]| geometry.eval(y).0;
    let stick_g = |y: &[f64]| geometry.eval(y).1;
    let mut events: Vec<Event<'_>> = Vec::new();
    let mut names: Vec<&'static str> = Vec::new();
    if !rigid {
        events.push(
            Event::new("contact-onset", Direction::Rising, |_, y: &[f64]| {
                contact_g(y)
            })
            .with_action(EventAction::Restart),
        );
        names.push("contact-onset");
        events.push(
            Event::new("contact-loss", Direction::Falling, |_, y: &[f64]| {
                contact_g(y)
            })
            .with_action(EventAction::Restart),
        );
        names.push("contact-loss");
    } else {
        let sysr = &sys;
        events.push(
            Event::new("lift-off", Direction::Falling, move |t, y: &[f64]| {
                let mut dy = [0.0; 4];
                let mu = sysr.model.params().mu_at(sysr.model.v_rel(y));
                sysr.model.rhs_mu(t, y, mu, &mut dy)
            })
            .with_action(EventAction::Stop),
        );
        names.push("lift-off");
    }
    events.push(Event::new(
        "stick-entry",
        Direction::Falling,
        |_, y: &[f64]| stick_g(y),
    ));
    names.push("stick-entry");
    events.push(Event::new(
        "stick-exit",
        Direction::Rising,
        |_, y: &[f64]| stick_g(y),
    ));
    names.push("stick-exit");
    let idx = |name: &str| names.iter().position(|n| *n == name);
    let (i_on, i_off, i_se, i_sx) = (
        idx("contact-onset"),
        idx("contact-loss"),
        idx("stick-entry"),
        idx("stick-exit"),
    );

    let y0 = &spec.state;
    if rigid {
        let mut dy = [0.0; 4];
        let f_n = model.rhs_mu(0.0, y0, p.mu_at(model.v_rel(y0)), &mut dy);
        if f_n < 0.0 {
            return Err(setting(
                "state",
                format!("the rigid-contact model needs F_n >= 0 at the start; this state gives F_n = {f_n:.6e}"),
            ));
        }
    }
    let mut acc = Accumulator {
        t_last: t_a,
        in_contact: model.in_contact(y0),
        sticking: model.v_rel(y0).abs() < stick_tol,
        contact_time: 0.0,
        stick_time: 0.0,
        gamma_prev: 0.0,
        gamma_unwrapped: 0.0,
        gamma_start: None,
        rho_min: f64::INFINITY,
        rho_max: f64::NEG_INFINITY,
        f_n_min: f64::INFINITY,
        f_n_max: f64::NEG_INFINITY,
        onsets: 0,
        stick_entries: 0,
    };
    let mut out_t = Vec::new();
    let mut out_y = Vec::new();
    let mut out_obs = Vec::new();
    let mut all_events = Vec::new();
    let mut sample_count = 0usize;
    let mut observer = |s: Sample<'_>| {
        let in_window = s.t >= t_a;
        if in_window {
            let span = s.t - acc.t_last;
            if span > 0.0 {
                if acc.in_contact {
                    acc.contact_time += span;
                    if acc.sticking {
                        acc.stick_time += span;
                    }
                }
                acc.t_last = s.t;
            }
        }
        if let Some(i) = s.event {
            all_events.push(NamedEvent {
                name: names[i],
                t: s.t,
            });
            let e = Some(i);
            if e == i_on {
                acc.in_contact = true;
                acc.onsets += in_window as u64;
            } else if e == i_off {
                acc.in_contact = false;
            } else if e == i_se {
                acc.sticking = true;
                acc.stick_entries += in_window as u64;
            } else if e == i_sx {
                acc.sticking = false;
            }
            return;
        }
        if !in_window {
            return;
        }
        let obs = model.observables(s.t, s.y);
        let g = model.gamma(s.y);
        match acc.gamma_start {
            None => {
                acc.gamma_start = Some(g);
                acc.gamma_unwrapped = g;
            }
            Some(_) => {
                let mut d = g - acc.gamma_prev;
                if !rigid {
                    d = (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                        - std::f64::consts::PI;
                }
                acc.gamma_unwrapped += d;
            }
        }
        acc.gamma_prev = g;
        acc.rho_min = acc.rho_min.min(obs.rho);
        acc.rho_max = acc.rho_max.max(obs.rho);
        acc.f_n_min = acc.f_n_min.min(obs.f_n);
        acc.f_n_max = acc.f_n_max.max(obs.f_n);
        if sample_count.is_multiple_of(every) {
            out_t.push(s.t);
            out_y.push(s.y.to_vec());
            out_obs.push(obs);
        }
        sample_count += 1;
    };
    let opts = Options {
        rtol: spec.rtol,
        atol: spec.atol,
        max_steps: spec.max_steps,
        ..Options::default()
    };
    let sol = integrate_observed(
        stepper,
        &sys,
        0.0,
        y0,
        spec.t_end,
        &opts,
        &OutputTimes::Times(times),
        &events,
        &mut observer,
    )?;
    let lifted = rigid && sol.termination != Termination::Completed;
    let t_b = sol.t_final.max(t_a);
    let span = t_b - t_a;
    let mean_gamma_dot = match acc.gamma_start {
        Some(g0) if span > 0.0 => (acc.gamma_unwrapped - g0) / span,
        _ => f64::NAN,
    };
    let frac = |x: f64| {
        if span > 0.0 {
            (x / span).clamp(0.0, 1.0)
        } else {
            0.0
        }
    };
    let statistics = MotionStats {
        t_start: t_a,
        t_end: t_b,
        contact_fraction: frac(acc.contact_time),
        stick_fraction: frac(acc.stick_time),
        mean_gamma_dot,
        whirl_ratio: (p.omega > 0.0 && mean_gamma_dot.is_finite())
            .then(|| mean_gamma_dot / p.omega),
        rho_min: acc.rho_min,
        rho_max: acc.rho_max,
        f_n_min: acc.f_n_min,
        f_n_max: acc.f_n_max,
        contact_onsets: acc.onsets,
        stick_entries: acc.stick_entries,
    };
    let motion = classify(&statistics, p.r_over_delta, lifted);
    Ok(Simulation {
        method,
        t: out_t,
        states: out_y,
        observables: out_obs,
        events: all_events,
        solver: sol.stats,
        statistics,
        motion,
        t_final: sol.t_final,
        modes: Vec::new(),
        mode_switches: 0,
        taylor_order: None,
    })
}

/// The output and statistics times of a simulation: every statistics interval `dt` in
/// `[transient, t_end]`, the transient itself first.
fn sample_times(spec: &SimulationSpec, dt: f64) -> Vec<f64> {
    let t_a = spec.transient;
    let k0 = (t_a / dt).ceil() as usize;
    let k1 = (spec.t_end / dt).floor() as usize;
    let mut times: Vec<f64> = (k0..=k1).map(|k| k as f64 * dt).collect();
    if times.first() != Some(&t_a) {
        times.insert(0, t_a);
    }
    times
}

/// Simulation with the exact set-valued friction ([`stick_slip`]): contact and stick
/// fractions are exact time fractions of the mode history, and the events are its switches.
fn run_exact<M: StickSlipModel>(model: &M, spec: &SimulationSpec) -> Result<Simulation, SimError> {
    let p = *model.params();
    let (dt, every) = stats_dt(spec);
    let t_a = spec.transient;
    let times = sample_times(spec, dt);
    let rigid = model.dim() == 4;
    let mut out_t = Vec::new();
    let mut out_y = Vec::new();
    let mut out_obs = Vec::new();
    let mut gamma_prev = 0.0;
    let mut gamma_unwrapped = 0.0;
    let mut gamma_start: Option<f64> = None;
    let (mut rho_min, mut rho_max) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut f_n_min, mut f_n_max) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut sample_count = 0usize;
    let mut observer = |s: Sample<'_>| {
        if s.event.is_some() || s.t < t_a {
            return;
        }
        let obs = stick_slip::observables(model, s.t, s.y);
        let g = model.gamma(s.y);
        match gamma_start {
            None => {
                gamma_start = Some(g);
                gamma_unwrapped = g;
            }
            Some(_) => {
                let mut d = g - gamma_prev;
                if !rigid {
                    d = (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                        - std::f64::consts::PI;
                }
                gamma_unwrapped += d;
            }
        }
        gamma_prev = g;
        rho_min = rho_min.min(obs.rho);
        rho_max = rho_max.max(obs.rho);
        f_n_min = f_n_min.min(obs.f_n);
        f_n_max = f_n_max.max(obs.f_n);
        if sample_count.is_multiple_of(every) {
            out_t.push(s.t);
            out_y.push(s.y.to_vec());
            out_obs.push(obs);
        }
        sample_count += 1;
    };
    let taylor_order = spec.resolved_taylor_order();
    let opts = ExactOptions {
        ode: Options {
            rtol: spec.rtol,
            atol: spec.atol,
            max_steps: spec.max_steps,
            ..Options::default()
        },
        taylor_order,
        ..ExactOptions::default()
    };
    let sol = stick_slip::integrate_observed(
        model,
        0.0,
        &spec.state,
        spec.t_end,
        &opts,
        &OutputTimes::Times(times),
        &[],
        &mut observer,
    )?;
    let lifted = sol.end == End::LiftOff;
    let t_b = sol.t_final.max(t_a);
    let span = t_b - t_a;
    // Exact time fractions and counts from the mode history, over [t_a, t_b].
    let (mut contact_time, mut stick_time) = (0.0, 0.0);
    let (mut onsets, mut stick_entries) = (0u64, 0u64);
    let mut events = Vec::new();
    for (i, m) in sol.modes.iter().enumerate() {
        let overlap = (m.t_end.min(t_b) - m.t_start.max(t_a)).max(0.0);
        if m.mode != Mode::Free {
            contact_time += overlap;
        }
        if m.mode == Mode::Stick {
            stick_time += overlap;
        }
        if i == 0 {
            continue;
        }
        let prev = sol.modes[i - 1].mode;
        let t = m.t_start;
        let in_window = t >= t_a;
        if prev == Mode::Free {
            events.push(NamedEvent {
                name: "contact-onset",
                t,
            });
            onsets += in_window as u64;
        }
        if m.mode == Mode::Free {
            events.push(NamedEvent {
                name: "contact-loss",
                t,
            });
        }
        if prev == Mode::Stick {
            events.push(NamedEvent {
                name: "stick-exit",
                t,
            });
        }
        if m.mode == Mode::Stick {
            events.push(NamedEvent {
                name: "stick-entry",
                t,
            });
            stick_entries += in_window as u64;
        }
    }
    if lifted {
        events.push(NamedEvent {
            name: "lift-off",
            t: sol.t_final,
        });
    }
    let mean_gamma_dot = match gamma_start {
        Some(g0) if span > 0.0 => (gamma_unwrapped - g0) / span,
        _ => f64::NAN,
    };
    let frac = |x: f64| {
        if span > 0.0 {
            (x / span).clamp(0.0, 1.0)
        } else {
            0.0
        }
    };
    let statistics = MotionStats {
        t_start: t_a,
        t_end: t_b,
        contact_fraction: frac(contact_time),
        stick_fraction: frac(stick_time),
        mean_gamma_dot,
        whirl_ratio: (p.omega > 0.0 && mean_gamma_dot.is_finite())
            .then(|| mean_gamma_dot / p.omega),
        rho_min,
        rho_max,
        f_n_min,
        f_n_max,
        contact_onsets: onsets,
        stick_entries,
    };
    let motion = classify(&statistics, p.r_over_delta, lifted);
    Ok(Simulation {
        method: if taylor_order.is_some() {
            Method::Taylor
        } else {
            Method::Dop853
        },
        t: out_t,
        states: out_y,
        observables: out_obs,
        events,
        solver: sol.stats,
        statistics,
        motion,
        t_final: sol.t_final,
        modes: sol.modes,
        mode_switches: sol.switches,
        taylor_order,
    })
}
