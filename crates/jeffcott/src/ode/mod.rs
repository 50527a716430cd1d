//! Integration of ordinary differential equations: the problem traits, solver options and
//! statistics, events, and the driver that every method shares.
//!
//! The layering follows diffsol: the *problem* ([`OdeSystem`]) is separate from the *method*
//! (a [`Stepper`]: [`dop853::Dop853`] for non-stiff problems, [`rosenbrock::Rodas`],
//! [`radau::Radau5`] and [`bdf::Bdf`] for stiff
//! ones, [`taylor::Taylor`] for systems that give the Taylor coefficients of their
//! solution); every method takes one accepted step at a time and offers dense output on the last
//! step; the *driver* ([`integrate`]) turns steps into output samples and locates events as
//! roots of user functions on the dense output.
//!
//! Time runs forward only (`t_end > t0`).
//!
//! # Events
//!
//! On every accepted step `[t_a, t_b]` each event function is seen through the dense
//! output `u(t)` of the step, as `G(t) = g(t, u(t))`:
//!
//! 1. **Samples.** `G` is evaluated at `m + 1` equally spaced points `t_k = t_a + k
//!    delta`, `delta = (t_b - t_a) / m` (`t_a` and `t_b` from the step's ends, the `m - 1`
//!    interior points from one interpolation each, shared by all events); `m` is the
//!    method's [`Stepper::event_substeps`]: 4, and 8 for the Taylor method, whose steps
//!    are longer.
//! 2. **Dips.** Between samples of one sign `s` a pair of crossings shows no sign change.
//!    At every sample `j` where `s G` is a discrete local minimum and
//!    `s G(t_j) <= 2 D`, with `D` the largest second difference
//!    `|G_{k+1} - 2 G_k + G_{k-1}|` of the step's samples, `s G` is minimised on
//!    `[t_{j-1}, t_{j+1}]` (within the run of samples of sign `s`) by Brent's minimiser
//!    (golden section with parabolic steps), run until the abscissa is known to
//!    `sqrt(eps) delta` or a value below `-64 eps max_k |G_k|` is found. Such a point is a
//!    dip: it joins the samples.
//! 3. **Crossings.** Walking the samples in time order, every sign change is a crossing,
//!    located on the dense output with Brent's method (zeroin) until the bracket is a few
//!    ulps wide (`|t - t_root| <= 4 eps |t|`). The reported time is the bracket end on the
//!    far side of the crossing, so `g` there already has the new sign (or is exactly zero)
//!    and the same crossing is never found twice, while `|g(t, y)|` is at round-off level.
//!    Crossings in a direction the event accepts are events.
//!
//! ## What is guaranteed
//!
//! - Every pair of consecutive crossings of `G` more than `delta` apart is found (a sample
//!   lies between them).
//! - A pair closer than `delta` (a dip of depth `d` below zero) is found when (U) the
//!   critical points of `G` are more than `2 delta` apart (then the dip's minimum lies in
//!   the window of a discrete local minimum, on which `s G` is unimodal, so the minimiser
//!   converges to it), (Q) `max |G''|` over that window is at most 4 times the largest
//!   sampled `D / delta^2` (then `s G(t_j) - (-d) <= max|G''| delta^2 / 2 <= 2 D`: the gate
//!   of step 2 cannot skip it; for a quadratic `G` the gate has a margin of 4), and the
//!   depth exceeds the rounding floor `64 eps max_k |G_k|`. (U) and (Q) say that the step
//!   resolves `G`: its curvature does not change by more than a factor 4, nor its
//!   monotonicity more than once, within two sub-steps. Error control on the solution
//!   makes this true for event functions that vary on the solution's own time scales.
//! - Each located time is a root of `G` to a few ulps; its distance to the root of the
//!   exact `g(t, y(t))` is the dense output's error at that point divided by `|dG/dt|`
//!   (for a grazing root, where `dG/dt` is small, the time is correspondingly less
//!   certain, but the event is reported).
//!
//! Cost (`m = 4`): `m - 1 = 3` interpolations and `3` evaluations of every `g` per step, plus a
//! minimisation (typically 10 to 30 evaluations of `g` on the dense output) only on steps
//! where some `g` comes within `2 D` of zero, and a root location per crossing.
//!
//! Exact zeros: a `g` that is exactly zero at a sample is not decided there; if the sign
//! then changes, the crossing is reported at the last point where `g` was zero, and if `g`
//! returns to its old sign it only touched zero and nothing is reported. A `g` that is
//! zero at `t0` has no sign yet: leaving zero is not an event. Several crossings of one or
//! of different events in one step are all reported, earliest first.

pub mod bdf;
pub mod dop853;
mod driver;
mod lu;
pub mod radau;
pub mod rosenbrock;
pub mod taylor;

pub use driver::{integrate, integrate_observed, Observer, Sample};

use std::fmt;

/// A first-order system `y' = f(t, y)`.
pub trait OdeSystem {
    /// Number of states.
    fn dim(&self) -> usize;

    /// Right-hand side `dydt = f(t, y)`.
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]);

    /// Jacobian `df/dy` at `(t, y)`, written row-major into `jac` (`dim * dim`), where `f`
    /// is `f(t, y)` already evaluated. Returns the number of right-hand-side evaluations it
    /// spent (counted into [`Stats::rhs_evals`]). Default: forward differences.
    fn jacobian(&self, t: f64, y: &[f64], f: &[f64], jac: &mut [f64]) -> u64 {
        forward_difference_jacobian(self, t, y, f, jac)
    }

    /// The fast-changing rank-one part of the Jacobian, if the system has one:
    /// `J = J_smooth + u v^T`, where `J_smooth` varies on the solution's time scales and
    /// `u v^T` (a steep scalar nonlinearity, such as the regularised friction law
    /// `mu(v_rel)`: `u = (df/dmu) mu'`, `v = grad v_rel`) much faster. Writes `u` and `v`
    /// at `(t, y)` and returns the right-hand-side evaluations spent, or `None` (the
    /// default) when the Jacobian has no such part. The BDF keeps `J_smooth` from its last
    /// full [`OdeSystem::jacobian`] and refreshes the rank-one term at every step.
    fn jacobian_rank_one(&self, t: f64, y: &[f64], u: &mut [f64], v: &mut [f64]) -> Option<u64> {
        let _ = (t, y, u, v);
        None
    }

    /// The Taylor coefficients of the solution through `(t, y)` up to `order`, if the system
    /// can compute them (by automatic differentiation recurrences): writes
    /// `coeffs[k * dim + i] = y_i^(k)(t) / k!` for `k = 0..=order` and returns `true`.
    /// Default: `false` (no coefficients; the [`taylor::Taylor`] method then refuses the
    /// system).
    fn taylor_coefficients(&self, t: f64, y: &[f64], order: usize, coeffs: &mut [f64]) -> bool {
        let _ = (t, y, order, coeffs);
        false
    }

    /// Partial derivative `df/dt` at `(t, y)` (needed by Rosenbrock methods on
    /// non-autonomous problems). Returns the number of right-hand-side evaluations spent.
    /// Default: forward difference in `t`.
    fn time_derivative(&self, t: f64, y: &[f64], f: &[f64], dfdt: &mut [f64]) -> u64 {
        let n = self.dim();
        let h = f64::EPSILON.sqrt() * t.abs().max(1.0);
        let mut f1 = vec![0.0; n];
        self.rhs(t + h, y, &mut f1);
        for i in 0..n {
            dfdt[i] = (f1[i] - f[i]) / h;
        }
        1
    }
}

/// Forward-difference Jacobian, row-major, `dim` right-hand-side evaluations.
pub fn forward_difference_jacobian<S: OdeSystem + ?Sized>(
    sys: &S,
    t: f64,
    y: &[f64],
    f: &[f64],
    jac: &mut [f64],
) -> u64 {
    forward_difference(|y, out| sys.rhs(t, y, out), y, f, jac)
}

/// Forward-difference Jacobian of `g: R^n -> R^n` at `y`, where `g0 = g(y)`, row-major;
/// steps `sqrt(eps) max(|y_j|, 1e-5)`. Returns the number of evaluations (`n`).
pub fn forward_difference(
    g: impl Fn(&[f64], &mut [f64]),
    y: &[f64],
    g0: &[f64],
    jac: &mut [f64],
) -> u64 {
    let n = y.len();
    let mut yp = y.to_vec();
    let mut fp = vec![0.0; n];
    for j in 0..n {
        let h = f64::EPSILON.sqrt() * y[j].abs().max(1e-5);
        yp[j] = y[j] + h;
        let h = yp[j] - y[j];
        g(&yp, &mut fp);
        for i in 0..n {
            jac[i * n + j] = (fp[i] - g0[i]) / h;
        }
        yp[j] = y[j];
    }
    n as u64
}

/// Check a state handed to a stepper: finite time, length `n`, finite components.
pub(crate) fn check_state(n: usize, t: f64, y: &[f64]) -> Result<(), SolverError> {
    if !t.is_finite() {
        return Err(SolverError::InvalidInput(format!(
            "time must be finite, got {t}"
        )));
    }
    if y.len() != n {
        return Err(SolverError::InvalidInput(format!(
            "state has length {}, the system has dimension {n}",
            y.len()
        )));
    }
    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
        return Err(SolverError::InvalidInput(format!(
            "state component {i} is not finite ({})",
            y[i]
        )));
    }
    Ok(())
}

/// Tolerances and limits of an integration.
#[derive(Clone, Debug)]
pub struct Options {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance, the same for every component.
    pub atol: f64,
    /// Initial step; `None` lets the method choose (Hairer's starting-step heuristic).
    pub h0: Option<f64>,
    /// Largest step; `f64::INFINITY` for no limit.
    pub h_max: f64,
    /// Largest number of steps (accepted plus rejected) before giving up.
    pub max_steps: u64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            rtol: 1e-8,
            atol: 1e-10,
            h0: None,
            h_max: f64::INFINITY,
            max_steps: 50_000_000,
        }
    }
}

/// Work done by an integration, returned with every result.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Right-hand-side evaluations, including those spent on difference Jacobians.
    pub rhs_evals: u64,
    /// Jacobian evaluations (stiff methods).
    pub jac_evals: u64,
    /// LU decompositions (stiff methods).
    pub lu_decomps: u64,
}

impl std::ops::AddAssign for Stats {
    fn add_assign(&mut self, o: Stats) {
        self.steps += o.steps;
        self.rejected += o.rejected;
        self.rhs_evals += o.rhs_evals;
        self.jac_evals += o.jac_evals;
        self.lu_decomps += o.lu_decomps;
    }
}

/// Why an integration failed, and where.
#[derive(Clone, Debug, PartialEq)]
pub enum SolverError {
    /// The step size fell below what floating point can resolve at `t`.
    StepSizeUnderflow { t: f64, h: f64 },
    /// The right-hand side or the solution became NaN or infinite at `t`.
    NonFinite { t: f64 },
    /// More than `max_steps` steps were taken; `t` is where the integration stopped.
    MaxSteps { t: f64, max_steps: u64 },
    /// The iteration matrix of an implicit method is singular at `t`.
    SingularMatrix { t: f64 },
    /// Bad arguments (tolerances, span, initial state, step limits).
    InvalidInput(String),
}

impl fmt::Display for SolverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SolverError::StepSizeUnderflow { t, h } => {
                write!(f, "step size underflow at tau = {t:.9e} (h = {h:.3e})")
            }
            SolverError::NonFinite { t } => {
                write!(
                    f,
                    "non-finite state or derivative (NaN or infinity) at tau = {t:.9e}"
                )
            }
            SolverError::MaxSteps { t, max_steps } => {
                write!(
                    f,
                    "step limit of {max_steps} steps reached at tau = {t:.9e}"
                )
            }
            SolverError::SingularMatrix { t } => {
                write!(f, "singular iteration matrix at tau = {t:.9e}")
            }
            SolverError::InvalidInput(s) => write!(f, "invalid solver input: {s}"),
        }
    }
}

impl std::error::Error for SolverError {}

/// One integration method. The driver calls [`Stepper::init`] once, then [`Stepper::step`]
/// repeatedly; after each step, [`Stepper::interpolate`] gives the solution anywhere in
/// `[t_prev(), t()]`.
pub trait Stepper {
    /// Start at `(t0, y0)`, integrating towards `t_end`.
    fn init<S: OdeSystem>(
        &mut self,
        sys: &S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        opts: &Options,
    ) -> Result<(), SolverError>;

    /// Take one accepted step that does not pass `t_stop` (rejected trials included).
    fn step<S: OdeSystem>(&mut self, sys: &S, t_stop: f64) -> Result<(), SolverError>;

    /// Start again at `(t, y)` as at a discontinuity: the step-size controller and any
    /// stored derivative (FSAL) are reset; statistics are kept.
    fn restart<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64]) -> Result<(), SolverError>;

    /// Time at the end of the last accepted step.
    fn t(&self) -> f64;
    /// Time at the start of the last accepted step.
    fn t_prev(&self) -> f64;
    /// State at [`Stepper::t`].
    fn y(&self) -> &[f64];
    /// Dense output: the state at `t` in `[t_prev(), t()]`.
    fn interpolate(&self, t: f64, out: &mut [f64]);
    /// Work done so far.
    fn stats(&self) -> Stats;

    /// Hint from the driver, given before [`Stepper::init`]: whether [`Stepper::interpolate`]
    /// will be called (output at given times, events). A method may then skip work that only
    /// the dense output needs (DOP853 saves three evaluations of `f` per step); its
    /// `interpolate` must still return a (possibly lower-order) interpolant. Default: ignored.
    fn set_dense_output(&mut self, needed: bool) {
        let _ = needed;
    }

    /// How many equal parts the driver samples each step in when it looks for events (`m`
    /// in the module doc; at least 2). Default 4; a method whose steps are long compared
    /// with the event functions' time scales (the Taylor method) asks for more.
    fn event_substeps(&self) -> usize {
        driver::EVENT_SUBSTEPS
    }
}

/// Direction in which an event function must cross zero to count.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    /// From negative to positive.
    Rising,
    /// From positive to negative.
    Falling,
    /// Either way.
    Either,
}

/// What the driver does when an event is found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventAction {
    /// Record it and go on.
    Continue,
    /// Record it and go on, restarting the method there (the event marks a switching
    /// surface where the right-hand side or its derivatives jump).
    Restart,
    /// Record it and stop the integration there.
    Stop,
}

/// The scalar function `g(t, y)` of an event.
pub type EventFn<'a> = Box<dyn Fn(f64, &[f64]) -> f64 + 'a>;

/// An event: a root of a scalar function `g(t, y)` crossed in a given direction.
pub struct Event<'a> {
    /// Name used in records (`"contact-onset"`, `"section"`, ...).
    pub name: &'a str,
    /// The scalar function whose zero is the event.
    pub g: EventFn<'a>,
    /// Which crossings count.
    pub direction: Direction,
    /// What to do on a crossing.
    pub action: EventAction,
}

impl<'a> Event<'a> {
    /// An event that is recorded and the integration goes on.
    pub fn new(name: &'a str, direction: Direction, g: impl Fn(f64, &[f64]) -> f64 + 'a) -> Self {
        Event {
            name,
            g: Box::new(g),
            direction,
            action: EventAction::Continue,
        }
    }

    /// The same event with another action.
    pub fn with_action(mut self, action: EventAction) -> Self {
        self.action = action;
        self
    }
}

/// A located event.
#[derive(Clone, Debug, PartialEq)]
pub struct EventRecord {
    /// Index of the event in the slice given to the driver.
    pub index: usize,
    /// Time of the root.
    pub t: f64,
    /// State at the root (from dense output).
    pub y: Vec<f64>,
}

/// Where output samples are wanted.
#[derive(Clone, Debug)]
pub enum OutputTimes {
    /// Only the final state.
    None,
    /// The end of every accepted step.
    Steps,
    /// These times (increasing, inside the span), by dense output.
    Times(Vec<f64>),
}

/// How an integration ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Termination {
    /// Reached `t_end`.
    Completed,
    /// Stopped by the event with this index.
    Event(usize),
}

/// Result of [`integrate`].
#[derive(Clone, Debug)]
pub struct Solution {
    /// Output times.
    pub t: Vec<f64>,
    /// States at the output times.
    pub y: Vec<Vec<f64>>,
    /// Events in the order found.
    pub events: Vec<EventRecord>,
    /// Time reached.
    pub t_final: f64,
    /// State reached.
    pub y_final: Vec<f64>,
    /// How it ended.
    pub termination: Termination,
    /// Work done.
    pub stats: Stats,
}

/// The methods available, for callers that choose at run time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Explicit Runge-Kutta 8(5,3) of Dormand and Prince, dense output of order 7.
    Dop853,
    /// Linearly implicit (Rosenbrock) stiff method.
    Rodas,
    /// Radau IIA implicit Runge-Kutta method of order 5 (stiff), after Hairer's RADAU5.
    Radau5,
    /// Variable-order BDF/NDF of orders 1-5 (stiff), as MATLAB's `ode15s`.
    Bdf,
    /// The Taylor series method ([`taylor::Taylor`]), for systems that give their Taylor
    /// coefficients ([`OdeSystem::taylor_coefficients`]: the rigid model's mode fields with
    /// exact friction); of order [`taylor::DEFAULT_ORDER`] where no order is given.
    Taylor,
}
