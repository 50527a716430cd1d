//! Basins of attraction: which motion each initial condition of a plane of initial states
//! reaches, and how long it takes to settle.
//!
//! A cell is integrated window by window, each window a whole number of drive periods
//! `W = n 2 pi / Omega` ([`BasinSettings::window_periods`]; `2 pi` when `Omega = 0`), so
//! that the end states of consecutive windows are the stroboscopic (drive-period) map of
//! the motion: the synchronous whirls (free, forward) are its fixed points. After every
//! window the rules below are tried in order; the first that holds ends the cell, at the
//! end of that window, not at a fixed end time. Each window's statistics are those of
//! `simulate` ([`crate::motion`]): contact fraction, stick fraction (exact time fractions
//! from the mode history of the exact set-valued friction, or from located events when
//! regularised), whirl ratio `<gamma'>/Omega` of the unwrapped polar angle, the range of
//! `rho` and of `F_n`; [`crate::motion::classify`] names the window's motion.
//!
//! | rule | when | attractor |
//! |---|---|---|
//! | `lift-off` | rigid model: `F_n` falls to 0 (a located event), or is negative at the start | `lift-off` |
//! | `pure-rolling` | a window wholly in stick, the stick having begun before it (exact friction: the stick mode, continuous contact with `v_rel = 0` held; regularised: `abs(v_rel) < stick_tol`), in the window the stick margin `mu_o - abs(mu_needed) >= 0.1 mu_o` and `F_n >= 0.1 max F_n` (firmly inside the stick cone and in contact), whirl ratio `<= -R/(2 delta)` | `backward-whirl` |
//! | `free-converged` | two consecutive windows without contact, the stroboscopic steps contracting (`q = d_k/d_{k-1} <= 0.9`) and the orbit clear of the stator with the rest of the geometric tail: `rho_max + 2 (1 + max abs y) d_k q/(1 - q) < 1` | `free-whirl` (`equilibrium` at `Omega = 0`) |
//! | `fixed-point` | the stroboscopic step `d_k` (max norm relative to `1 + abs y`, the rigid model's `gamma` modulo `2 pi`) below `strobe_tol` | the window's motion: `free-whirl`, `forward-whirl`, `rub`; `cycle` otherwise; `equilibrium` at `Omega = 0` |
//! | `signature` | the last `confirm` windows' signatures (contact and stick fractions, whirl ratio, `rho` and `F_n` ranges) agree to `sig_tol` (`abs(a - b) <= sig_tol (1 + max(abs a, abs b))`) | the window's motion; continuous contact at whirl ratio 1 is `forward-whirl` if the stroboscopic steps contract (each `d_k <= 0.98 d_{k-1}`), else `cycle` (a periodic or quasi-periodic motion in contact: the Hopf cycle); continuous contact at another whirl ratio is `cycle` |
//! | `section` | rigid model, undecided after [`HANDOVER`] windows: [`crate::dynamics::find_steady`] (section of `gamma_hat` maxima in the imbalance frame, direct iteration and Newton shooting with Floquet multipliers) from the end state, for the time left | equilibrium: `forward-whirl`; cycle: `cycle`; lift-off: `lift-off`; not converged by `t_max`: `unsettled` (rule `cap`) |
//! | `persistent-rub` | `t_max` reached with intermittent contact in every window of its second half | `rub` |
//! | `cap` | `t_max` reached otherwise | `unsettled` |
//!
//! `t_settle` is, for `pure-rolling`, the start of the stick interval (rolling since),
//! for `free-converged` the last contact loss (free since), otherwise the start of the earliest window from which every window's signature
//! equals the last one's to `sig_tol` (for `lift-off`, the lift-off time): the time the
//! motion took to become indistinguishable from its attractor; `t_end` is when the cell
//! stopped. The early decision is tested against long runs of
//! [`crate::simulate::simulate`] (`tests/basins.rs`).

mod request;
mod table;
mod window;

pub use request::{basin_request, default_axis, AxisOption, PlaneOptions, GRID_OPTIONS};
pub use table::{
    columns, row_fields, settle_cell, settle_plane, BasinTally, CellOutcome, SettleTimes, ERROR,
    FIRST_END_COLUMN,
};

use crate::maps::GridAxis;
use crate::model::{FullModel, RigidContactModel};
use crate::motion::{classify, Motion, MotionStats};
use crate::ode::Method;
use crate::simulate::{MethodChoice, ModelKind, SimError};
use crate::stick_slip::StickSlipModel;
use crate::Params;
use serde::{Deserialize, Serialize};
use window::{feasible_start, run_window, Contact, Window, WindowOptions};

/// Rule `pure-rolling`: the stick margin `mu_o - |mu_needed|` must stay above this
/// fraction of `mu_o`, and `F_n` above this fraction of its window maximum.
pub const ROLLING_MARGIN: f64 = 0.1;

/// The attractor a cell reaches.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Attractor {
    /// The synchronous unbalance orbit without contact.
    FreeWhirl,
    /// Synchronous forward whirl in continuous contact (a fixed point of the drive-period map).
    ForwardWhirl,
    /// Backward whirl: continuous contact, rolling backwards (`gamma'/Omega <= -R/(2 delta)`).
    BackwardWhirl,
    /// Intermittent contact that persists.
    Rub,
    /// Rigid model: the normal force reached zero.
    LiftOff,
    /// A settled motion in continuous contact that is not a steady whirl (the Hopf cycle
    /// of the forward whirl with torsion, or contact at another whirl ratio).
    Cycle,
    /// The rotor comes to rest (`Omega = 0`).
    Equilibrium,
    /// Not settled by `t_max`.
    Unsettled,
}

impl Attractor {
    /// Every attractor, in the order of files and legends.
    pub const ALL: [Attractor; 8] = [
        Attractor::FreeWhirl,
        Attractor::ForwardWhirl,
        Attractor::BackwardWhirl,
        Attractor::Rub,
        Attractor::LiftOff,
        Attractor::Cycle,
        Attractor::Equilibrium,
        Attractor::Unsettled,
    ];

    /// The name in files.
    pub fn name(&self) -> &'static str {
        match self {
            Attractor::FreeWhirl => "free-whirl",
            Attractor::ForwardWhirl => "forward-whirl",
            Attractor::BackwardWhirl => "backward-whirl",
            Attractor::Rub => "rub",
            Attractor::LiftOff => "lift-off",
            Attractor::Cycle => "cycle",
            Attractor::Equilibrium => "equilibrium",
            Attractor::Unsettled => "unsettled",
        }
    }

    /// The attractor of a name.
    pub fn from_name(s: &str) -> Option<Attractor> {
        Attractor::ALL.into_iter().find(|a| a.name() == s)
    }
}

/// Which settling rule decided a cell (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Rule {
    /// `F_n` reached 0.
    LiftOff,
    /// Two windows of pure stick.
    PureRolling,
    /// Free motion converging clear of the stator.
    FreeConverged,
    /// A fixed point of the drive-period map.
    FixedPoint,
    /// Repeating window signatures.
    Signature,
    /// Rigid model: the section steady-state detection.
    Section,
    /// Intermittent contact to the cap.
    PersistentRub,
    /// The cap.
    Cap,
}

impl Rule {
    /// The name in files.
    pub fn name(&self) -> &'static str {
        match self {
            Rule::LiftOff => "lift-off",
            Rule::PureRolling => "pure-rolling",
            Rule::FreeConverged => "free-converged",
            Rule::FixedPoint => "fixed-point",
            Rule::Signature => "signature",
            Rule::Section => "section",
            Rule::PersistentRub => "persistent-rub",
            Rule::Cap => "cap",
        }
    }
}

/// Settings of the settling rules and of the integration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BasinSettings {
    /// Drive periods per window.
    pub window_periods: usize,
    /// Time cap.
    pub t_max: f64,
    /// Signature agreement (relative).
    pub sig_tol: f64,
    /// Stroboscopic fixed-point tolerance (relative max norm).
    pub strobe_tol: f64,
    /// Windows whose signatures must agree (rule `signature`), at least 2.
    pub confirm: usize,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Regularised friction: `|v_rel|` below which contact counts as stick.
    pub stick_tol: f64,
    /// Integrator (regularised friction; exact friction integrates its modes with DOP853).
    pub method: MethodChoice,
    /// Step limit of one window.
    pub max_steps: u64,
}

impl Default for BasinSettings {
    /// One drive period per window, `t_max = 400`, `sig_tol = 1e-3`, `strobe_tol = 1e-6`,
    /// three windows to confirm, rtol 1e-6, atol 1e-8 (looser than `simulate`'s 1e-8, 1e-10:
    /// the classification, not the trajectory, is the result; `tests/basins.rs` checks it
    /// against long runs at `simulate`'s tolerances), stick tolerance 1e-4.
    fn default() -> Self {
        BasinSettings {
            window_periods: 1,
            t_max: 400.0,
            sig_tol: 1e-3,
            strobe_tol: 1e-6,
            confirm: 3,
            rtol: 1e-6,
            atol: 1e-8,
            stick_tol: 1e-4,
            method: MethodChoice::Auto,
            max_steps: 5_000_000,
        }
    }
}

/// A basin problem: the model, its parameters and the settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BasinProblem {
    /// The model.
    pub model: ModelKind,
    /// Its parameters.
    pub params: Params,
    /// The settings.
    pub settings: BasinSettings,
}

/// What one cell reached.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BasinCell {
    /// The attractor.
    pub attractor: Attractor,
    /// The rule that decided it.
    pub rule: Rule,
    /// Time to settle (module doc); `None` when unsettled.
    pub t_settle: Option<f64>,
    /// Time integrated.
    pub t_end: f64,
    /// Whirl ratio `<gamma'>/Omega` of the last window (`None` at `Omega = 0`).
    pub whirl_ratio: Option<f64>,
    /// Contact fraction of the last window.
    pub contact_fraction: f64,
    /// Stick fraction of the last window.
    pub stick_fraction: f64,
    /// Smallest `rho` of the last window.
    pub rho_min: f64,
    /// Largest `rho` of the last window.
    pub rho_max: f64,
    /// The state at `t_end` (on the attractor when settled).
    pub state_end: Vec<f64>,
    /// Windows integrated.
    pub windows: usize,
    /// Integration steps (accepted).
    pub steps: u64,
}

/// The window length `window_periods` drive periods (`2 pi` each when `Omega = 0`).
pub fn window_length(omega: f64, window_periods: usize) -> f64 {
    let period = if omega > 0.0 {
        std::f64::consts::TAU / omega
    } else {
        std::f64::consts::TAU
    };
    period * window_periods as f64
}

fn bad(name: &'static str, message: String) -> SimError {
    SimError::Setting { name, message }
}

/// Check the settings.
pub fn validate(p: &BasinProblem) -> Result<(), SimError> {
    p.params.validate()?;
    let s = &p.settings;
    if s.window_periods == 0 {
        return Err(bad("window_periods", "must be at least 1, got 0".into()));
    }
    let w = window_length(p.params.omega, s.window_periods);
    if !(s.t_max.is_finite() && s.t_max >= w) {
        return Err(bad(
            "t_max",
            format!(
                "must be finite and at least one window ({w}), got {}",
                s.t_max
            ),
        ));
    }
    for (name, v) in [("sig_tol", s.sig_tol), ("strobe_tol", s.strobe_tol)] {
        if !(v.is_finite() && v > 0.0 && v < 1.0) {
            return Err(bad(name, format!("must be in (0, 1), got {v}")));
        }
    }
    if s.confirm < 2 {
        return Err(bad(
            "confirm",
            format!("must be at least 2, got {}", s.confirm),
        ));
    }
    if !(s.rtol.is_finite() && s.rtol > 0.0 && s.rtol < 1.0) {
        return Err(bad("rtol", format!("must be in (0, 1), got {}", s.rtol)));
    }
    for (name, v) in [("atol", s.atol), ("stick_tol", s.stick_tol)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(name, format!("must be finite and > 0, got {v}")));
        }
    }
    if p.params.friction.sign == crate::SignModel::Exact
        && matches!(
            s.method,
            MethodChoice::Rodas | MethodChoice::Radau5 | MethodChoice::Bdf
        )
    {
        return Err(bad(
            "method",
            "rodas, radau5 and bdf are for the regularised friction; exact friction integrates \
             its mode segments with dop853 or, on the rigid model, taylor (use auto, dop853 or \
             taylor)"
                .into(),
        ));
    }
    if s.method == MethodChoice::Taylor
        && (p.model != ModelKind::Rigid || p.params.friction.sign != crate::SignModel::Exact)
    {
        return Err(bad(
            "method",
            "taylor needs the rigid model (--model rigid) with exact friction (--friction-mode \
             exact); otherwise use auto or dop853 (or, regularised, rodas, radau5 or bdf)"
                .into(),
        ));
    }
    Ok(())
}

/// Integrate from `y0` until a settling rule holds (module doc).
pub fn settle(p: &BasinProblem, y0: &[f64]) -> Result<BasinCell, SimError> {
    validate(p)?;
    let n = p.model.dim();
    if y0.len() != n || y0.iter().any(|v| !v.is_finite()) {
        return Err(bad("state", format!("needs {n} finite values, got {y0:?}")));
    }
    match p.model {
        ModelKind::Full => settle_with(&FullModel::new(p.params)?, p, y0),
        ModelKind::Rigid => settle_with(&RigidContactModel::new(p.params)?, p, y0),
    }
}

/// The statistics of a window that the rules compare.
#[derive(Clone, Copy, Debug)]
struct Signature {
    t0: f64,
    contact: f64,
    stick: f64,
    /// Whirl ratio (mean `gamma'` at `Omega = 0`).
    ratio: f64,
    rho: (f64, f64),
    f_n: (f64, f64),
    all_stick: bool,
    /// Smallest `mu_o - |mu_needed|` in stick.
    margin: f64,
}

impl Signature {
    fn of(w: &Window, omega: f64) -> Self {
        let span = (w.t1 - w.t0).max(f64::MIN_POSITIVE);
        let mean = w.dgamma / span;
        Signature {
            t0: w.t0,
            contact: (w.contact_time / span).clamp(0.0, 1.0),
            stick: (w.stick_time / span).clamp(0.0, 1.0),
            ratio: if omega > 0.0 { mean / omega } else { mean },
            rho: (w.rho_min, w.rho_max),
            f_n: (w.f_n_min, w.f_n_max),
            all_stick: w.all_stick,
            margin: w.stick_margin,
        }
    }

    fn agrees(&self, o: &Signature, tol: f64) -> bool {
        let close = |a: f64, b: f64| (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()));
        close(self.contact, o.contact)
            && close(self.stick, o.stick)
            && close(self.ratio, o.ratio)
            && close(self.rho.0, o.rho.0)
            && close(self.rho.1, o.rho.1)
            && close(self.f_n.0, o.f_n.0)
            && close(self.f_n.1, o.f_n.1)
    }

    /// The window's motion by [`crate::motion::classify`].
    fn motion(&self, omega: f64, r_over_delta: f64) -> Motion {
        let stats = MotionStats {
            t_start: self.t0,
            t_end: self.t0,
            contact_fraction: self.contact,
            stick_fraction: self.stick,
            mean_gamma_dot: self.ratio * omega.max(1.0),
            whirl_ratio: (omega > 0.0).then_some(self.ratio),
            rho_min: self.rho.0,
            rho_max: self.rho.1,
            f_n_min: self.f_n.0,
            f_n_max: self.f_n.1,
            contact_onsets: 0,
            stick_entries: 0,
        };
        classify(&stats, r_over_delta, false)
    }
}

/// Relative max-norm distance of two states, the rigid model's `gamma` modulo `2 pi`.
fn strobe_distance(rigid: bool, a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .enumerate()
        .map(|(i, (x, y))| {
            let d = if i == 0 && rigid {
                crate::dynamics::section::wrap(x - y)
            } else {
                x - y
            };
            d.abs() / (1.0 + x.abs().min(1e3))
        })
        .fold(0.0, f64::max)
}

/// The trailing windows' histories.
struct History {
    sigs: Vec<Signature>,
    /// Stroboscopic steps `d_k = |y(t_{k+1}) - y(t_k)|`.
    steps: Vec<f64>,
    /// The contact state at the end and since when it has held.
    since: (Contact, f64),
}

impl History {
    /// Start of the earliest window from which every signature agrees with the last.
    fn t_settle(&self, tol: f64) -> f64 {
        let last = self.sigs[self.sigs.len() - 1];
        let mut t = last.t0;
        for s in self.sigs.iter().rev() {
            if !s.agrees(&last, tol) {
                break;
            }
            t = s.t0;
        }
        t
    }
}

/// The rules of the module doc, in order (except lift-off and the cap).
fn decide(h: &History, y: &[f64], p: &BasinProblem) -> Option<(Attractor, Rule)> {
    let s = &p.settings;
    let (omega, rd) = (p.params.omega, p.params.r_over_delta);
    let n = h.sigs.len();
    let last = h.sigs[n - 1];
    let motion = last.motion(omega, rd);
    let at_rest = omega == 0.0;
    if n >= 2 {
        let prev = h.sigs[n - 2];
        let firm = |g: &Signature| {
            g.all_stick
                && g.margin >= ROLLING_MARGIN * p.params.mu_o()
                && g.f_n.0 >= ROLLING_MARGIN * g.f_n.1
        };
        let rolling_before = h.since.0 == Contact::Stick && h.since.1 < last.t0;
        if firm(&last) && rolling_before && prev.contact > 0.0 && motion == Motion::BackwardWhirl {
            return Some((Attractor::BackwardWhirl, Rule::PureRolling));
        }
        let (d1, d0) = (h.steps[n - 1], h.steps[n - 2]);
        if last.contact == 0.0 && prev.contact == 0.0 && d1 <= 0.9 * d0 {
            let q = if d0 > 0.0 { d1 / d0 } else { 0.0 };
            let ymax = y.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let tail = (1.0 + ymax) * d1 * q / (1.0 - q);
            if last.rho.1 + 2.0 * tail < 1.0 {
                let a = if at_rest {
                    Attractor::Equilibrium
                } else {
                    Attractor::FreeWhirl
                };
                return Some((a, Rule::FreeConverged));
            }
        }
    }
    if h.steps[n - 1] <= s.strobe_tol {
        let a = match motion {
            _ if at_rest => Attractor::Equilibrium,
            Motion::FreeWhirl => Attractor::FreeWhirl,
            Motion::ForwardWhirl => Attractor::ForwardWhirl,
            Motion::Rub => Attractor::Rub,
            _ => Attractor::Cycle,
        };
        return Some((a, Rule::FixedPoint));
    }
    let k = s.confirm;
    if n >= k
        && h.sigs[n - k..]
            .windows(2)
            .all(|w| w[0].agrees(&w[1], s.sig_tol))
    {
        let contracting = h.steps[n - k..].windows(2).all(|d| d[1] <= 0.98 * d[0]);
        let a = match motion {
            _ if at_rest && last.contact == 0.0 => Attractor::Equilibrium,
            Motion::FreeWhirl => Attractor::FreeWhirl,
            Motion::ForwardWhirl if contracting => Attractor::ForwardWhirl,
            Motion::BackwardWhirl => Attractor::BackwardWhirl,
            Motion::Rub => Attractor::Rub,
            _ => Attractor::Cycle,
        };
        return Some((a, Rule::Signature));
    }
    None
}

fn settle_with<M: StickSlipModel>(
    model: &M,
    p: &BasinProblem,
    y0: &[f64],
) -> Result<BasinCell, SimError> {
    let s = &p.settings;
    let rigid = p.model == ModelKind::Rigid;
    let o = WindowOptions {
        rtol: s.rtol,
        atol: s.atol,
        stick_tol: s.stick_tol,
        method: resolve(s.method, p.model, &p.params),
        max_steps: s.max_steps,
    };
    let w_len = window_length(p.params.omega, s.window_periods);
    let cell = |attractor,
                rule,
                t_settle,
                t_end,
                sig: Option<&Signature>,
                y: &[f64],
                h: &History,
                steps| {
        let sig = sig.copied();
        BasinCell {
            attractor,
            rule,
            t_settle,
            t_end,
            whirl_ratio: sig.and_then(|g| (p.params.omega > 0.0).then_some(g.ratio)),
            contact_fraction: sig.map_or(f64::NAN, |g| g.contact),
            stick_fraction: sig.map_or(f64::NAN, |g| g.stick),
            rho_min: sig.map_or(f64::NAN, |g| g.rho.0),
            rho_max: sig.map_or(f64::NAN, |g| g.rho.1),
            state_end: y.to_vec(),
            windows: h.sigs.len(),
            steps,
        }
    };
    let mut h = History {
        sigs: Vec::new(),
        steps: Vec::new(),
        since: (Contact::Free, 0.0),
    };
    if !feasible_start(model, y0) {
        return Ok(cell(
            Attractor::LiftOff,
            Rule::LiftOff,
            Some(0.0),
            0.0,
            None,
            y0,
            &h,
            0,
        ));
    }
    let mut y = y0.to_vec();
    let mut t = 0.0;
    let mut steps = 0u64;
    let mut k = 0usize;
    loop {
        let t1 = (k + 1) as f64 * w_len;
        if t1 > s.t_max * (1.0 + 1e-12) {
            let half = h.sigs.len() / 2;
            let rub = !h.sigs.is_empty()
                && h.sigs[half..]
                    .iter()
                    .all(|g| g.contact > 0.0 && g.contact < 1.0);
            let (a, r, ts) = if rub {
                (
                    Attractor::Rub,
                    Rule::PersistentRub,
                    Some(h.t_settle(s.sig_tol)),
                )
            } else {
                (Attractor::Unsettled, Rule::Cap, None)
            };
            return Ok(cell(a, r, ts, t, h.sigs.last(), &y, &h, steps));
        }
        let w = run_window(model, &o, t, &y, t1)?;
        steps += w.stats.steps;
        if w.lifted {
            let sig = Signature::of(&w, p.params.omega);
            h.sigs.push(sig);
            return Ok(cell(
                Attractor::LiftOff,
                Rule::LiftOff,
                Some(w.t1),
                w.t1,
                Some(&sig),
                &w.y_end,
                &h,
                steps,
            ));
        }
        h.since = if w.last.1 == w.t0 && h.since.0 == w.last.0 && k > 0 {
            h.since
        } else {
            w.last
        };
        h.sigs.push(Signature::of(&w, p.params.omega));
        h.steps.push(strobe_distance(rigid, &w.y_end, &y));
        y = w.y_end;
        t = w.t1;
        k += 1;
        if rigid && k == HANDOVER && t < s.t_max {
            let r = section_steady(p, &y, s.t_max - t)?;
            let total = steps + r.4.stats.steps;
            let t_end = t + r.4.t_end;
            return Ok(cell(
                r.0,
                r.1,
                r.2.map(|x| t + x),
                t_end,
                h.sigs.last(),
                &r.3,
                &h,
                total,
            ));
        }
        if let Some((a, r)) = decide(&h, &y, p) {
            let ts = match r {
                Rule::PureRolling | Rule::FreeConverged => h.since.1,
                _ => h.t_settle(s.sig_tol),
            };
            return Ok(cell(a, r, Some(ts), t, h.sigs.last(), &y, &h, steps));
        }
    }
}

/// Rigid model: windows after which an undecided cell in contact is handed to the section
/// steady-state detection ([`crate::dynamics::steady`]).
pub const HANDOVER: usize = 8;

type SectionResult = (
    Attractor,
    Rule,
    Option<f64>,
    Vec<f64>,
    crate::dynamics::Steady,
);

/// Rule `section`: the rigid model's steady state by [`crate::dynamics::find_steady`] on
/// the section of `gamma_hat` maxima in the imbalance frame (exact friction when the
/// parameters say so), from `y` at a whole drive period, for at most `t_left`: an
/// equilibrium is the forward whirl with torsion, a cycle a `cycle`, lift-off `lift-off`;
/// not converged by the cap: `unsettled`. The times are from `y`.
fn section_steady(p: &BasinProblem, y: &[f64], t_left: f64) -> Result<SectionResult, SimError> {
    use crate::dynamics::frame::PsiFrame;
    use crate::dynamics::{find_steady, SteadyKind, SteadySettings};
    let s = &p.settings;
    let st = SteadySettings {
        rtol: s.rtol,
        atol: s.atol,
        t_max: t_left,
        method: Method::Dop853,
        ..SteadySettings::default()
    };
    let exact = p.params.friction.sign == crate::SignModel::Exact;
    let flow = if exact {
        PsiFrame::exact(p.params)?
    } else {
        PsiFrame::new(p.params)?
    };
    let z0 = flow.from_model(0.0, y);
    let r = find_steady(&flow, &z0, &st)?;
    let a = match r.kind {
        SteadyKind::Equilibrium => Attractor::ForwardWhirl,
        SteadyKind::Cycle => Attractor::Cycle,
        SteadyKind::LiftOff => Attractor::LiftOff,
        SteadyKind::ContactLoss | SteadyKind::Unconverged => Attractor::Unsettled,
    };
    let rule = match a {
        Attractor::Unsettled => Rule::Cap,
        Attractor::LiftOff => Rule::LiftOff,
        _ => Rule::Section,
    };
    let ts = match r.kind {
        SteadyKind::Cycle => Some(r.t_end - r.cycle_time),
        SteadyKind::Unconverged | SteadyKind::ContactLoss => None,
        _ => Some(r.t_end),
    };
    let z = PsiFrame::to_model(&r.z).to_vec();
    Ok((a, rule, ts, z, r))
}

fn resolve(m: MethodChoice, model: ModelKind, p: &Params) -> Method {
    m.resolve(model, p)
}

/// Names of the state components of a model, as [`crate::ContactModel::state_names`].
pub fn state_names(model: ModelKind) -> &'static [&'static str] {
    match model {
        ModelKind::Full => &["x", "y", "theta", "dx", "dy", "dtheta"],
        ModelKind::Rigid => &["gamma", "theta", "dgamma", "dtheta"],
    }
}

/// A plane of initial states: two components on grids, the others from a base state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BasinPlane {
    /// The state the other components come from.
    pub base: Vec<f64>,
    /// Indices of the two components (first: the faster-varying axis).
    pub components: [usize; 2],
    /// Grid of the first component.
    pub a: GridAxis,
    /// Grid of the second component.
    pub b: GridAxis,
}

impl BasinPlane {
    /// A plane of `model`'s components `names`, with the grids `a` and `b`; the error names
    /// the bad component and the valid ones.
    pub fn new(
        model: ModelKind,
        base: Vec<f64>,
        names: [&str; 2],
        a: GridAxis,
        b: GridAxis,
    ) -> Result<Self, String> {
        let valid = state_names(model);
        let idx = |name: &str| {
            valid.iter().position(|v| *v == name).ok_or_else(|| {
                format!(
                    "unknown state component '{name}' of the {} model: must be one of {}",
                    if model == ModelKind::Full {
                        "full"
                    } else {
                        "rigid"
                    },
                    valid.join(", ")
                )
            })
        };
        let (i, j) = (idx(names[0])?, idx(names[1])?);
        if i == j {
            return Err(format!(
                "the plane needs two different components, got {0},{0}",
                names[0]
            ));
        }
        if base.len() != valid.len() {
            return Err(format!(
                "the base state needs {} values ({}), got {}",
                valid.len(),
                valid.join(","),
                base.len()
            ));
        }
        Ok(BasinPlane {
            base,
            components: [i, j],
            a,
            b,
        })
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.a.n * self.b.n
    }

    /// Whether the plane has no cells (never: axes have at least one value).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The coordinates of cell `k` (the first component fastest).
    pub fn coords(&self, k: usize) -> (f64, f64) {
        (self.a.value(k % self.a.n), self.b.value(k / self.a.n))
    }

    /// The initial state of cell `k`.
    pub fn state(&self, k: usize) -> Vec<f64> {
        let (u, v) = self.coords(k);
        let mut y = self.base.clone();
        y[self.components[0]] = u;
        y[self.components[1]] = v;
        y
    }
}

/// The states along the attractor reached from `y_end` (a cell's [`BasinCell::state_end`]
/// at the whole-window time it ended, which is the drive phase of `tau = 0`): one window
/// sampled every `dt`, for drawing the attractor in its plane.
pub fn attractor_trace(
    p: &BasinProblem,
    y_end: &[f64],
    dt: f64,
) -> Result<Vec<Vec<f64>>, SimError> {
    validate(p)?;
    let spec = crate::simulate::SimulationSpec {
        state: y_end.to_vec(),
        t_end: window_length(p.params.omega, p.settings.window_periods),
        transient: 0.0,
        output_dt: dt,
        rtol: p.settings.rtol,
        atol: p.settings.atol,
        method: p.settings.method,
        stick_tol: p.settings.stick_tol,
        ..crate::simulate::SimulationSpec::new(p.model, p.params, y_end.to_vec())
    };
    Ok(crate::simulate::simulate(&spec)?.states)
}
