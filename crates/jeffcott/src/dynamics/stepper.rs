//! A method chosen at run time: one type for DOP853 and Rodas so that the analyses need not
//! be generic over the stepper.

use crate::ode::dop853::Dop853;
use crate::ode::radau::Radau5;
use crate::ode::rosenbrock::Rodas;
use crate::ode::{Method, OdeSystem, Options, SolverError, Stats, Stepper};

/// DOP853 or Rodas, chosen at run time.
pub enum AnyStepper {
    /// Explicit DOP853.
    Dop853(Box<Dop853>),
    /// Linearly implicit Rodas5P.
    Rodas(Box<Rodas>),
    /// Implicit Radau IIA of order 5.
    Radau5(Box<Radau5>),
}

impl AnyStepper {
    /// A fresh stepper of the given method.
    pub fn new(method: Method) -> Self {
        match method {
            Method::Dop853 => AnyStepper::Dop853(Box::new(Dop853::new())),
            Method::Rodas => AnyStepper::Rodas(Box::new(Rodas::new())),
            Method::Radau5 => AnyStepper::Radau5(Box::new(Radau5::new())),
        }
    }

    /// The step size the controller proposes next (a good `h0` for a follow-on call).
    pub fn next_step_size(&self) -> f64 {
        match self {
            AnyStepper::Dop853(s) => s.next_step_size(),
            AnyStepper::Rodas(s) => s.next_step_size(),
            AnyStepper::Radau5(s) => s.next_step_size(),
        }
    }
}

macro_rules! delegate {
    ($self:ident, $s:ident => $e:expr) => {
        match $self {
            AnyStepper::Dop853($s) => $e,
            AnyStepper::Rodas($s) => $e,
            AnyStepper::Radau5($s) => $e,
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
}
