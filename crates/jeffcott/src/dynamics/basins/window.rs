//! One window of a basin cell: the integration from `t0` to `t1` (a whole number of drive
//! periods) with the statistics the settling rules read ([`super`]): contact and stick
//! time (exact, from the mode history or the located events), the unwrapped whirl angle,
//! the range of `rho` and of `F_n`, lift-off.

use super::super::stepper::AnyStepper;
use crate::model::Regularised;
use crate::ode::{integrate_observed, Direction, Event, EventAction, Options, OutputTimes};
use crate::ode::{Sample, Stats, Termination};
use crate::simulate::SimError;
use crate::stick_slip::{self, End, ExactOptions, Mode, StickSlipModel};
use crate::SignModel;

/// The statistics of one window.
#[derive(Clone, Debug)]
pub(crate) struct Window {
    /// Start.
    pub t0: f64,
    /// End (the lift-off time if `lifted`).
    pub t1: f64,
    /// Time in contact.
    pub contact_time: f64,
    /// Time in stick (exact: the stick mode; regularised: `|v_rel| < stick_tol` in contact).
    pub stick_time: f64,
    /// Change of the unwrapped whirl angle `gamma` over the window.
    pub dgamma: f64,
    /// Smallest `rho` sampled.
    pub rho_min: f64,
    /// Largest `rho` sampled.
    pub rho_max: f64,
    /// Smallest `F_n` sampled.
    pub f_n_min: f64,
    /// Largest `F_n` sampled.
    pub f_n_max: f64,
    /// Exact friction: the whole window in the stick mode (pure rolling).
    pub all_stick: bool,
    /// Rigid model: `F_n` fell to 0 (the window ends there).
    pub lifted: bool,
    /// Smallest stick margin `mu_o - |mu_needed|` sampled in stick (infinite if none).
    pub stick_margin: f64,
    /// The contact state at `t1` (free, stick or slip) and when it began (its start in
    /// this window, or `t0` if it held all the window).
    pub last: (Contact, f64),
    /// The state at `t1`.
    pub y_end: Vec<f64>,
    /// Solver work.
    pub stats: Stats,
}

/// The contact state: what the settling rules need of the friction mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Contact {
    /// Not touching the stator.
    Free,
    /// In contact, sticking (pure rolling).
    Stick,
    /// In contact, slipping.
    Slip,
}

/// Settings of a window's integration.
#[derive(Clone, Copy, Debug)]
pub(crate) struct WindowOptions {
    pub rtol: f64,
    pub atol: f64,
    pub stick_tol: f64,
    pub method: crate::ode::Method,
    pub max_steps: u64,
}

/// Angle sampling interval: fine enough to unwrap the polar angle (as
/// `simulate`'s statistics: `|gamma'| dt < 1/4` with `|gamma'| <= (R/delta + 1) Omega + 5`).
pub(crate) fn sample_dt(p: &crate::Params) -> f64 {
    0.25 / ((p.r_over_delta + 1.0) * p.omega.abs() + 5.0)
}

/// Evenly spaced sample times in `(t0, t1]`, `t1` exactly the last.
fn sample_times(t0: f64, t1: f64, dt: f64) -> Vec<f64> {
    let n = ((t1 - t0) / dt).ceil().max(1.0) as usize;
    (1..=n)
        .map(|i| {
            if i == n {
                t1
            } else {
                t0 + (t1 - t0) * i as f64 / n as f64
            }
        })
        .collect()
}

/// Running extremes and the unwrapped angle of the sampled states.
struct Tracker {
    rigid: bool,
    kappa: f64,
    gamma_prev: f64,
    dgamma: f64,
    rho: (f64, f64),
    f_n: (f64, f64),
    margin: f64,
    /// `|v_rel|` at or below which the state is on the stick surface.
    surface: f64,
}

impl Tracker {
    fn new<M: StickSlipModel>(model: &M, t0: f64, y0: &[f64], stick_tol: f64) -> Self {
        let p = model.params();
        let surface = if p.friction.sign == SignModel::Exact {
            1e-10 * (1.0 + (p.omega * p.r_over_delta).abs())
        } else {
            stick_tol
        };
        let mut t = Tracker {
            surface,
            rigid: model.dim() == 4,
            kappa: model.params().kappa,
            gamma_prev: model.gamma(y0),
            dgamma: 0.0,
            rho: (f64::INFINITY, f64::NEG_INFINITY),
            f_n: (f64::INFINITY, f64::NEG_INFINITY),
            margin: f64::INFINITY,
        };
        t.extremes(model, t0, y0);
        t
    }

    fn extremes<M: StickSlipModel>(&mut self, model: &M, t: f64, y: &[f64]) {
        let rho = model.rho(y);
        // Full model: Eq. (15) from rho; rigid: the constraint force of Eq. (12).
        let f_n = if self.rigid {
            stick_slip::observables(model, t, y).f_n
        } else {
            self.kappa * (rho - 1.0).max(0.0)
        };
        self.rho = (self.rho.0.min(rho), self.rho.1.max(rho));
        // In stick (contact with v_rel = 0 to round-off): how far mu_needed is from mu_o.
        let on_surface = model.v_rel(y).abs() <= self.surface;
        if on_surface && (self.rigid || rho > 1.0) {
            let (mu_n, _) = model.stick_friction(t, y);
            self.margin = self.margin.min(model.params().mu_o() - mu_n.abs());
        }
        self.f_n = (self.f_n.0.min(f_n), self.f_n.1.max(f_n));
    }

    fn sample<M: StickSlipModel>(&mut self, model: &M, t: f64, y: &[f64]) {
        let g = model.gamma(y);
        let mut d = g - self.gamma_prev;
        if !self.rigid {
            d = (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        }
        self.dgamma += d;
        self.gamma_prev = g;
        self.extremes(model, t, y);
    }
}

/// Integrate one window with the parameters' friction: exact (event-driven stick-slip) or
/// regularised (the driver with contact, lift-off and stick events).
pub(crate) fn run_window<M: StickSlipModel>(
    model: &M,
    o: &WindowOptions,
    t0: f64,
    y0: &[f64],
    t1: f64,
) -> Result<Window, SimError> {
    if model.params().friction.sign == SignModel::Exact {
        window_exact(model, o, t0, y0, t1)
    } else {
        window_regularised(model, o, t0, y0, t1)
    }
}

fn window_exact<M: StickSlipModel>(
    model: &M,
    o: &WindowOptions,
    t0: f64,
    y0: &[f64],
    t1: f64,
) -> Result<Window, SimError> {
    let times = sample_times(t0, t1, sample_dt(model.params()));
    let mut tr = Tracker::new(model, t0, y0, o.stick_tol);
    let mut obs = |s: Sample<'_>| {
        if s.event.is_none() {
            tr.sample(model, s.t, s.y);
        }
    };
    let opts = ExactOptions {
        ode: Options {
            rtol: o.rtol,
            atol: o.atol,
            max_steps: o.max_steps,
            ..Options::default()
        },
        // DOP853 (auto, dop853) or the Taylor method per mode segment.
        method: o.method,
        ..ExactOptions::default()
    };
    let sol = stick_slip::integrate_observed(
        model,
        t0,
        y0,
        t1,
        &opts,
        &OutputTimes::Times(times),
        &[],
        &mut obs,
    )?;
    let (mut contact, mut stick) = (0.0, 0.0);
    for m in &sol.modes {
        let span = m.t_end - m.t_start;
        if m.mode != Mode::Free {
            contact += span;
        }
        if m.mode == Mode::Stick {
            stick += span;
        }
    }
    let all_stick = sol.modes.iter().all(|m| m.mode == Mode::Stick);
    let last = sol.modes.last().map_or((Contact::Free, t0), |m| {
        let c = match m.mode {
            Mode::Free => Contact::Free,
            Mode::Stick => Contact::Stick,
            _ => Contact::Slip,
        };
        (c, m.t_start)
    });
    Ok(Window {
        t0,
        t1: sol.t_final,
        contact_time: contact,
        stick_time: stick,
        dgamma: tr.dgamma,
        rho_min: tr.rho.0,
        rho_max: tr.rho.1,
        f_n_min: tr.f_n.0,
        f_n_max: tr.f_n.1,
        all_stick,
        lifted: sol.end == End::LiftOff,
        stick_margin: tr.margin,
        last,
        y_end: sol.y_final,
        stats: sol.stats,
    })
}

fn window_regularised<M: StickSlipModel>(
    model: &M,
    o: &WindowOptions,
    t0: f64,
    y0: &[f64],
    t1: f64,
) -> Result<Window, SimError> {
    let sys = Regularised::new(model);
    let rigid = model.dim() == 4;
    let stick_tol = o.stick_tol;
    let rho_g = |_: f64, y: &[f64]| y[0].hypot(y[1]) - 1.0;
    let stick_g = |_: f64, y: &[f64]| model.v_rel(y).abs() - stick_tol;
    let lift_g = |t: f64, y: &[f64]| {
        let mut dy = [0.0; 4];
        let mu = model.params().mu_at(model.v_rel(y));
        model.rhs_mu(t, y, mu, &mut dy)
    };
    // Indices: 0 stick entry, 1 stick exit, then contact onset, loss (full) or lift-off.
    let mut events = vec![
        Event::new("stick-entry", Direction::Falling, stick_g),
        Event::new("stick-exit", Direction::Rising, stick_g),
    ];
    if rigid {
        events.push(
            Event::new("lift-off", Direction::Falling, lift_g).with_action(EventAction::Stop),
        );
    } else {
        events.push(
            Event::new("contact-onset", Direction::Rising, rho_g).with_action(EventAction::Restart),
        );
        events.push(
            Event::new("contact-loss", Direction::Falling, rho_g).with_action(EventAction::Restart),
        );
    }
    let times = sample_times(t0, t1, sample_dt(model.params()));
    let mut tr = Tracker::new(model, t0, y0, o.stick_tol);
    let mut in_contact = rigid || model.in_contact(y0);
    let mut sticking = model.v_rel(y0).abs() < stick_tol;
    let mut all_stick = in_contact && sticking;
    let (mut t_last, mut contact, mut stick) = (t0, 0.0, 0.0);
    let class = |c: bool, s: bool| match (c, s) {
        (false, _) => Contact::Free,
        (true, true) => Contact::Stick,
        (true, false) => Contact::Slip,
    };
    let mut last = (class(in_contact, sticking), t0);
    let mut obs = |s: Sample<'_>| {
        let span = s.t - t_last;
        if span > 0.0 && in_contact {
            contact += span;
            if sticking {
                stick += span;
            }
        }
        t_last = s.t.max(t_last);
        match s.event {
            Some(0) => sticking = true,
            Some(1) => sticking = false,
            Some(2) if !rigid => in_contact = true,
            Some(3) => in_contact = false,
            Some(_) => {}
            None => tr.sample(model, s.t, s.y),
        }
        all_stick &= in_contact && sticking;
        let now = class(in_contact, sticking);
        if now != last.0 {
            last = (now, s.t);
        }
    };
    let opts = Options {
        rtol: o.rtol,
        atol: o.atol,
        max_steps: o.max_steps,
        ..Options::default()
    };
    let mut stepper = AnyStepper::new(o.method);
    let sol = integrate_observed(
        &mut stepper,
        &sys,
        t0,
        y0,
        t1,
        &opts,
        &OutputTimes::Times(times),
        &events,
        &mut obs,
    )?;
    Ok(Window {
        t0,
        t1: sol.t_final,
        contact_time: contact,
        stick_time: stick,
        dgamma: tr.dgamma,
        rho_min: tr.rho.0,
        rho_max: tr.rho.1,
        f_n_min: tr.f_n.0,
        f_n_max: tr.f_n.1,
        all_stick,
        lifted: rigid && sol.termination != Termination::Completed,
        stick_margin: tr.margin,
        last,
        y_end: sol.y_final,
        stats: sol.stats,
    })
}

/// Whether the rigid model can start at `y0` (`F_n >= 0` with the friction of its initial
/// mode); always true for the full model.
pub(crate) fn feasible_start<M: StickSlipModel>(model: &M, y0: &[f64]) -> bool {
    if model.dim() != 4 {
        return true;
    }
    let f_n = if model.params().friction.sign == SignModel::Exact {
        let mode = stick_slip::initial_mode(model, 0.0, y0);
        stick_slip::normal_force(model, mode, 0.0, y0)
    } else {
        let mut dy = [0.0; 4];
        model.rhs_mu(0.0, y0, model.params().mu_at(model.v_rel(y0)), &mut dy)
    };
    f_n >= 0.0
}
