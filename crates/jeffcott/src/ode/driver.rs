//! The driver shared by every method: output by dense output, event location.

use super::{Event, OdeSystem, Options, OutputTimes, Solution, SolverError, Stepper};

/// One output sample handed to an observer.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'s> {
    /// Time.
    pub t: f64,
    /// State.
    pub y: &'s [f64],
    /// `Some(index)` when this sample is a located event.
    pub event: Option<usize>,
}

/// Receives samples as the integration goes.
pub type Observer<'o> = dyn FnMut(Sample<'_>) + 'o;

/// Integrate from `(t0, y0)` to `t_end`, collecting output samples and events.
#[allow(clippy::too_many_arguments)]
pub fn integrate<M: Stepper, S: OdeSystem>(
    method: &mut M,
    sys: &S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &Options,
    output: &OutputTimes,
    events: &[Event<'_>],
) -> Result<Solution, SolverError> {
    let _ = (method, sys, t0, y0, t_end, opts, output, events);
    unimplemented!("driver")
}

/// As [`integrate`], but output samples go to `observer` instead of being stored
/// (the returned [`Solution`] has empty `t` and `y`; events are still recorded).
#[allow(clippy::too_many_arguments)]
pub fn integrate_observed<M: Stepper, S: OdeSystem>(
    method: &mut M,
    sys: &S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &Options,
    output: &OutputTimes,
    events: &[Event<'_>],
    observer: &mut Observer<'_>,
) -> Result<Solution, SolverError> {
    let _ = (method, sys, t0, y0, t_end, opts, output, events, observer);
    unimplemented!("driver")
}
