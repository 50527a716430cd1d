//! DOP853: explicit Runge-Kutta method of order 8 (Dormand and Prince), dense output of order 7.

use super::{OdeSystem, Options, SolverError, Stats, Stepper};

/// The DOP853 stepper.
#[derive(Clone, Debug, Default)]
pub struct Dop853 {
    t: f64,
    t_prev: f64,
    y: Vec<f64>,
    stats: Stats,
}

impl Dop853 {
    /// A new stepper.
    pub fn new() -> Self {
        Self::default()
    }
}

impl Stepper for Dop853 {
    fn init<S: OdeSystem>(
        &mut self,
        _sys: &S,
        _t0: f64,
        _y0: &[f64],
        _t_end: f64,
        _opts: &Options,
    ) -> Result<(), SolverError> {
        unimplemented!()
    }
    fn step<S: OdeSystem>(&mut self, _sys: &S, _t_stop: f64) -> Result<(), SolverError> {
        unimplemented!()
    }
    fn restart<S: OdeSystem>(&mut self, _sys: &S, _t: f64, _y: &[f64]) -> Result<(), SolverError> {
        unimplemented!()
    }
    fn t(&self) -> f64 {
        self.t
    }
    fn t_prev(&self) -> f64 {
        self.t_prev
    }
    fn y(&self) -> &[f64] {
        &self.y
    }
    fn interpolate(&self, _t: f64, _out: &mut [f64]) {
        unimplemented!()
    }
    fn stats(&self) -> Stats {
        self.stats
    }
}
