//! A method chosen at run time: one type for every method so that the analyses need not
//! be generic over the stepper; and [`exact_section_return`], the section-to-section step
//! of the rigid model with exact set-valued friction.

use crate::model::RigidContactModel;
use crate::ode::bdf::Bdf;
use crate::ode::dop853::Dop853;
use crate::ode::radau::Radau5;
use crate::ode::rosenbrock::Rodas;
use crate::ode::taylor::{self, Taylor};
use crate::ode::{
    Direction, Event, EventAction, Method, OdeSystem, Options, OutputTimes, SolverError, Stats,
    Stepper,
};
use crate::stick_slip::{self, End, ExactOptions, StickSlipError};
use crate::ContactModel;

/// A method chosen at run time.
pub enum AnyStepper {
    /// Explicit DOP853.
    Dop853(Box<Dop853>),
    /// Linearly implicit Rodas5P.
    Rodas(Box<Rodas>),
    /// Implicit Radau IIA of order 5.
    Radau5(Box<Radau5>),
    /// Variable-order BDF/NDF.
    Bdf(Box<Bdf>),
    /// The Taylor series method of [`taylor::DEFAULT_ORDER`] (systems with Taylor
    /// coefficients only; others are refused by its `init`).
    Taylor(Box<Taylor>),
}

impl AnyStepper {
    /// A fresh stepper of the given method.
    pub fn new(method: Method) -> Self {
        match method {
            Method::Dop853 => AnyStepper::Dop853(Box::new(Dop853::new())),
            Method::Rodas => AnyStepper::Rodas(Box::new(Rodas::new())),
            Method::Radau5 => AnyStepper::Radau5(Box::new(Radau5::new())),
            Method::Bdf => AnyStepper::Bdf(Box::new(Bdf::new())),
            Method::Taylor => AnyStepper::Taylor(Box::new(Taylor::new(taylor::DEFAULT_ORDER))),
        }
    }

    /// The step size the controller proposes next (a good `h0` for a follow-on call).
    pub fn next_step_size(&self) -> f64 {
        match self {
            AnyStepper::Dop853(s) => s.next_step_size(),
            AnyStepper::Rodas(s) => s.next_step_size(),
            AnyStepper::Radau5(s) => s.next_step_size(),
            AnyStepper::Bdf(s) => s.next_step_size(),
            AnyStepper::Taylor(s) => s.next_step_size(),
        }
    }
}

macro_rules! delegate {
    ($self:ident, $s:ident => $e:expr) => {
        match $self {
            AnyStepper::Dop853($s) => $e,
            AnyStepper::Rodas($s) => $e,
            AnyStepper::Radau5($s) => $e,
            AnyStepper::Bdf($s) => $e,
            AnyStepper::Taylor($s) => $e,
        }
    };
}

impl Stepper for AnyStepper {
    fn init<S: OdeSystem>(
        &mut self,
        sys: &S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        opts: &Options,
    ) -> Result<(), SolverError> {
        delegate!(self, s => s.init(sys, t0, y0, t_end, opts))
    }
    fn step<S: OdeSystem>(&mut self, sys: &S, t_stop: f64) -> Result<(), SolverError> {
        delegate!(self, s => s.step(sys, t_stop))
    }
    fn restart<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64]) -> Result<(), SolverError> {
        delegate!(self, s => s.restart(sys, t, y))
    }
    fn t(&self) -> f64 {
        delegate!(self, s => s.t())
    }
    fn t_prev(&self) -> f64 {
        delegate!(self, s => s.t_prev())
    }
    fn y(&self) -> &[f64] {
        delegate!(self, s => s.y())
    }
    fn interpolate(&self, t: f64, out: &mut [f64]) {
        delegate!(self, s => s.interpolate(t, out))
    }
    fn stats(&self) -> Stats {
        delegate!(self, s => s.stats())
    }
    fn set_dense_output(&mut self, needed: bool) {
        delegate!(self, s => s.set_dense_output(needed))
    }
    fn event_substeps(&self) -> usize {
        delegate!(self, s => s.event_substeps())
    }
}

/// How one exact-friction return ([`exact_section_return`]) ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExactHit {
    /// Reached the drive-phase section `psi = 2 pi k` (rising).
    Section,
    /// The constraint force `F_n` fell to 0.
    LiftOff,
    /// `window` time without a section crossing.
    Window,
}

/// One return of the rigid model with exact friction.
#[derive(Clone, Debug)]
pub struct ExactReturn {
    /// How it ended.
    pub hit: ExactHit,
    /// Time integrated.
    pub dt: f64,
    /// End state in the frame `[psi, theta, gamma', theta']`, `psi` reduced by the `2 pi k`
    /// crossed (about 0 on the section).
    pub z: [f64; 4],
    /// Solver work.
    pub stats: Stats,
    /// Whether the whole return was in stick (no mode switch).
    pub all_stick: bool,
}

/// Advance the rigid model with exact set-valued friction (`crate::stick_slip`, DOP853 per
/// mode segment) from `z` (frame `[psi, theta, gamma', theta']`) to the next drive-phase
/// section crossing `psi = Omega tau - gamma + theta = 2 pi k` (rising), lift-off, or
/// `window` time. The model depends on `tau` and `gamma` only through `psi`, so the inertial
/// state is started at `tau = 0` with `gamma = theta - psi`, and `psi` is read back as
/// `Omega tau - gamma + theta`; the section is a `Stop` user event of the stick-slip driver.
pub fn exact_section_return(
    model: &RigidContactModel,
    z: &[f64; 4],
    window: f64,
    opts: &ExactOptions,
) -> Result<ExactReturn, StickSlipError> {
    use std::f64::consts::TAU;
    let omega = model.params().omega;
    let psi0 = z[0];
    let target = TAU * ((psi0 / TAU + 1e-6).floor() + 1.0);
    let y0 = [z[1] - psi0, z[1], z[2], z[3]];
    let section = Event::new("drive-phase", Direction::Rising, move |t, y: &[f64]| {
        omega * t - y[0] + y[1] - target
    })
    .with_action(EventAction::Stop);
    let sol = stick_slip::integrate(
        model,
        0.0,
        &y0,
        window,
        opts,
        &OutputTimes::None,
        &[section],
    )?;
    let y = &sol.y_final;
    let psi = omega * sol.t_final - y[0] + y[1];
    let hit = match sol.end {
        End::Event(_) => ExactHit::Section,
        End::LiftOff => ExactHit::LiftOff,
        End::Completed => ExactHit::Window,
    };
    let psi = if hit == ExactHit::Section {
        psi - target
    } else {
        psi.rem_euclid(TAU)
    };
    Ok(ExactReturn {
        hit,
        dt: sol.t_final,
        z: [psi, y[1], y[2], y[3]],
        stats: sol.stats,
        all_stick: !sol.modes.is_empty()
            && sol
                .modes
                .iter()
                .all(|iv| iv.mode == stick_slip::Mode::Stick),
    })
}
