//! The resumable one-parameter sweep behind every bifurcation diagram (Fig. 7): one value
//! at a time, each a typed [`StepRecord`], restartable from the records of the completed
//! steps alone. `jeffcott bifurcation` persists each record as it comes (its checkpoint)
//! and resumes from them; [`super::bifurcation::bifurcation`] is the same sweep in one
//! call; the Python package runs it too.
//!
//! A step is [`super::bifurcation`]'s continuation on one value: it starts from the model
//! state (at `tau = 0`) of the last good attractor, carried over to the new value with the
//! rotor's inertial velocities kept ([`carry_over`]); a stable equilibrium is perturbed
//! (in `theta`, and the radial displacement for the full model) before the next value.
//! Since everything a step needs is in the records before it (the last good attractor's
//! model state and value, whether it was an equilibrium, the last settled period), a sweep
//! replayed from its records goes on exactly as the uninterrupted one.
//!
//! Stop rules: a pass that reaches lift-off or loss of contact stops there (the contact
//! branch ends); a failed value is a record with its error and the pass goes on from the
//! last good attractor; with [`Direction::Both`] the way down starts from the way up's last
//! attractor when the way up ran to its end, and otherwise as the way up started.

use super::bifurcation::{
    carry_over, label, located, set_param, solve_value, BifurcationSpec, BranchPoint, Transition,
    TransitionPoint, SWEEPABLE,
};
use super::steady::SteadyKind;
use crate::map::panic_message;
use crate::params::Params;
use crate::simulate::ModelKind;
use serde::Serialize;

/// The checks of a sweep's request before it runs, for every front end (the messages name
/// the command line's options, which are the Python keywords too): `param` one of
/// [`SWEEPABLE`] (hyphens read as underscores), the parameters `base` valid at both ends of
/// the range, `perturbation` finite and >= 0, an initial state of the model's size.
pub fn check_request(
    model: ModelKind,
    base: &Params,
    param: &str,
    ends: [f64; 2],
    perturbation: f64,
    initial: Option<&[f64]>,
) -> Result<(), String> {
    let name = param.replace('-', "_");
    if !SWEEPABLE.contains(&name.as_str()) {
        return Err(format!(
            "invalid --param '{param}': one of {}",
            SWEEPABLE.join(", ")
        ));
    }
    for v in ends {
        let mut p = *base;
        set_param(&mut p, &name, v)?;
        p.validate().map_err(|e| format!("--range: {e}"))?;
    }
    if !(perturbation.is_finite() && perturbation >= 0.0) {
        return Err(format!(
            "invalid --perturbation {perturbation}: must be >= 0"
        ));
    }
    if let Some(s) = initial {
        if s.len() != model.dim() {
            return Err(format!(
                "invalid --state: the model needs {} values, got {}",
                model.dim(),
                s.len()
            ));
        }
    }
    Ok(())
}

/// Which way a request sweeps its values (given from A to B).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// From A to B.
    Up,
    /// From B to A.
    Down,
    /// Up, then back down from the last attractor.
    Both,
}

impl Direction {
    /// Name in files (`up`, `down`, `both`).
    pub fn name(&self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
            Direction::Both => "both",
        }
    }
}

/// One pass of a sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Pass {
    /// From A to B.
    Up,
    /// From B to A.
    Down,
}

impl Pass {
    /// Name in files (`up`, `down`).
    pub fn name(&self) -> &'static str {
        match self {
            Pass::Up => "up",
            Pass::Down => "down",
        }
    }

    /// The pass named `up` or `down`.
    pub fn parse(name: &str) -> Option<Pass> {
        match name {
            "up" => Some(Pass::Up),
            "down" => Some(Pass::Down),
            _ => None,
        }
    }
}

/// What a value reached.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reached {
    /// The steady state's kind.
    pub kind: SteadyKind,
    /// Distinct section points (0 for an equilibrium).
    pub period: usize,
    /// Time integrated.
    pub t_end: f64,
    /// Section returns integrated.
    pub returns: usize,
    /// The section points (the diagram's ordinates; see [`super::steady::Steady::points`]).
    pub points: Vec<f64>,
    /// The model state at `tau = 0` of the attractor (rigid `[gamma, theta, gamma',
    /// theta']`, full `[x, y, theta, x', y', theta']`); the next value starts from it.
    pub state: Vec<f64>,
}

/// One completed step: a value of the swept parameter in a pass and what it reached, or
/// why it failed (one line).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepRecord {
    /// The pass.
    pub pass: Pass,
    /// The swept parameter's value.
    pub value: f64,
    /// What it reached, or the error (on one line).
    pub outcome: Result<Reached, String>,
}

impl StepRecord {
    /// The kind reached (`None`: failed).
    pub fn kind(&self) -> Option<SteadyKind> {
        self.outcome.as_ref().ok().map(|r| r.kind)
    }

    /// Whether it reached a steady state (an equilibrium or a cycle).
    pub fn settled(&self) -> bool {
        matches!(
            self.kind(),
            Some(SteadyKind::Equilibrium | SteadyKind::Cycle)
        )
    }

    /// Whether the contact branch ends here (lift-off, loss of contact).
    pub fn ends(&self) -> bool {
        matches!(
            self.kind(),
            Some(SteadyKind::LiftOff | SteadyKind::ContactLoss)
        )
    }
}

/// Where a pass stopped before its last value.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Stop {
    /// [`Transition::LiftOff`] or [`Transition::ContactLoss`].
    pub kind: Transition,
    /// The value where it happened.
    pub value: f64,
    /// Values of the pass not run.
    pub not_run: usize,
}

/// One pass of a finished (or interrupted) sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PassDiagram {
    /// The pass.
    pub pass: Pass,
    /// Its records in sweep order.
    pub steps: Vec<StepRecord>,
    /// The transition labelled on each record (against the last settled value; failed
    /// values skipped).
    pub events: Vec<Option<Transition>>,
    /// The located transitions ([`super::bifurcation::transitions`]).
    pub transitions: Vec<TransitionPoint>,
    /// Where it stopped at the end of contact, if it did.
    pub stop: Option<Stop>,
}

/// The diagram: the passes that ran, in order.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Diagram {
    /// The passes with at least one record.
    pub passes: Vec<PassDiagram>,
}

/// Where the sweep is: everything the next step needs, from the records before it.
#[derive(Clone, Debug, Default)]
struct Cursor {
    /// Pass index and value index in it.
    pass: usize,
    index: usize,
    /// The model state to start from and the value it was the attractor at (`None`: the
    /// request's initial state, given at the pass's first value).
    state: Option<(Vec<f64>, Option<f64>)>,
    /// The last good attractor was an equilibrium: perturb it.
    perturb_next: bool,
    /// The last good attractor of this pass and its value.
    last_good: Option<(Vec<f64>, f64)>,
    /// The period of the last settled value of this pass.
    last_settled: Option<usize>,
}

/// The resumable sweep (module doc).
#[derive(Clone, Debug)]
pub struct BifurcationSweep {
    spec: BifurcationSpec,
    passes: Vec<(Pass, Vec<f64>)>,
    records: Vec<StepRecord>,
    cur: Cursor,
}

impl BifurcationSweep {
    /// The sweep of `spec.values` (from A to B) in `direction`; `spec.initial` is the
    /// model state at the first value of the first pass (and of a way down that does not
    /// start from the way up's end).
    pub fn new(spec: BifurcationSpec, direction: Direction) -> Self {
        let up = spec.values.clone();
        let down: Vec<f64> = up.iter().rev().copied().collect();
        let passes = match direction {
            Direction::Up => vec![(Pass::Up, up)],
            Direction::Down => vec![(Pass::Down, down)],
            Direction::Both => vec![(Pass::Up, up), (Pass::Down, down)],
        };
        Self::with_passes(spec, passes)
    }

    /// One pass over `spec.values` in their order (labelled up).
    pub fn one_pass(spec: BifurcationSpec) -> Self {
        let values = spec.values.clone();
        Self::with_passes(spec, vec![(Pass::Up, values)])
    }

    fn with_passes(spec: BifurcationSpec, passes: Vec<(Pass, Vec<f64>)>) -> Self {
        let mut s = BifurcationSweep {
            spec,
            passes,
            records: Vec::new(),
            cur: Cursor::default(),
        };
        s.start_pass(0, None);
        s
    }

    /// Values planned over all passes (a pass that stops at the end of contact runs fewer).
    pub fn planned(&self) -> usize {
        self.passes.iter().map(|p| p.1.len()).sum()
    }

    /// The records so far, in sweep order.
    pub fn records(&self) -> &[StepRecord] {
        &self.records
    }

    /// Whether every pass has run to its end or stopped.
    pub fn is_done(&self) -> bool {
        self.cur.pass >= self.passes.len()
    }

    /// The pass and value of the next step, if any.
    pub fn next_value(&self) -> Option<(Pass, f64)> {
        let (pass, values) = self.passes.get(self.cur.pass)?;
        Some((*pass, values[self.cur.index]))
    }

    /// Replay records of completed steps (a checkpoint) without computing them: the sweep
    /// then goes on after the last one exactly as the run that wrote them did. Each must be
    /// the step the sweep plans next (its pass and value).
    pub fn replay(&mut self, records: impl IntoIterator<Item = StepRecord>) -> Result<(), String> {
        for r in records {
            let k = self.records.len();
            match self.next_value() {
                Some((pass, value)) if pass == r.pass && value == r.value => self.absorb(r),
                Some((pass, value)) => {
                    return Err(format!(
                        "step {k} of the checkpoint is {} {} = {}, the sweep's is {} {} = {}",
                        r.pass.name(),
                        self.spec.param,
                        r.value,
                        pass.name(),
                        self.spec.param,
                        value
                    ))
                }
                None => {
                    return Err(format!(
                        "step {k} of the checkpoint is past the sweep's {} values",
                        self.planned()
                    ))
                }
            }
        }
        Ok(())
    }

    /// Compute the next step and return its record (`None`: the sweep is done).
    pub fn advance(&mut self) -> Option<&StepRecord> {
        let _point = self.advance_point()?;
        self.records.last()
    }

    /// [`Self::advance`] with the full branch point of the value (its steady state with
    /// the attractor's frame state, residual, stability), or its error.
    pub fn advance_point(&mut self) -> Option<Result<BranchPoint, String>> {
        let (pass, value) = self.next_value()?;
        let got = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.solve(value)))
            .unwrap_or_else(|p| Err(panic_message(p)));
        let (rec, point) = match got {
            Ok((mut b, state)) => {
                let s = &b.steady;
                let reached = Reached {
                    kind: s.kind,
                    period: s.period,
                    t_end: s.t_end,
                    returns: s.returns,
                    points: s.points.clone(),
                    state,
                };
                b.event = label(self.cur.last_settled, s.kind, s.period);
                (Ok(reached), Ok(b))
            }
            Err(msg) => {
                let msg = msg.replace(['\n', '\r'], " ");
                (Err(msg.clone()), Err(msg))
            }
        };
        self.absorb(StepRecord {
            pass,
            value,
            outcome: rec,
        });
        Some(point)
    }

    /// The value's steady state from the carried state, and its attractor's model state.
    fn solve(&self, v: f64) -> Result<(BranchPoint, Vec<f64>), String> {
        let model = self.spec.model;
        let initial = match &self.cur.state {
            Some((y, Some(at))) => {
                let mut y = carry_over(model, y, self.omega_at(*at)?, self.omega_at(v)?);
                if self.cur.perturb_next {
                    perturb_model(&mut y, model, self.spec.perturbation);
                }
                Some(y)
            }
            Some((y, None)) => Some(y.clone()),
            None => None,
        };
        let b = solve_value(&self.spec, v, initial.as_deref())?;
        let state = model_state(&self.spec, &b)?;
        Ok((b, state))
    }

    fn omega_at(&self, v: f64) -> Result<f64, String> {
        let mut p = self.spec.base;
        set_param(&mut p, &self.spec.param, v)?;
        Ok(p.omega)
    }

    /// Set the cursor to the start of pass `k`, after a pass that ended on `prev` (whether
    /// it ran to its end, and its last good attractor).
    fn start_pass(&mut self, k: usize, prev: Option<(bool, Option<(Vec<f64>, f64)>)>) {
        let state = match prev {
            Some((true, Some((s, at)))) => Some((s, Some(at))),
            _ => self.spec.initial.clone().map(|s| (s, None)),
        };
        self.cur = Cursor {
            pass: k,
            index: 0,
            state,
            ..Cursor::default()
        };
        if self.passes.get(k).is_some_and(|p| p.1.is_empty()) {
            self.start_pass(k + 1, Some((true, None)));
        }
    }

    /// Take a completed step into the records and move the cursor past it.
    fn absorb(&mut self, r: StepRecord) {
        let c = &mut self.cur;
        c.index += 1;
        if let Ok(x) = &r.outcome {
            c.perturb_next = x.kind == SteadyKind::Equilibrium;
            c.state = Some((x.state.clone(), Some(r.value)));
            c.last_good = Some((x.state.clone(), r.value));
        }
        if r.settled() {
            c.last_settled = r.outcome.as_ref().ok().map(|x| x.period);
        }
        let ends = r.ends();
        self.records.push(r);
        let c = &mut self.cur;
        if ends || c.index >= self.passes[c.pass].1.len() {
            let prev = (!ends && c.last_good.is_some(), c.last_good.take());
            let next = c.pass + 1;
            self.start_pass(next, Some(prev));
        }
    }

    /// The diagram of the records so far.
    pub fn diagram(&self) -> Diagram {
        let passes = self
            .passes
            .iter()
            .filter_map(|(pass, values)| {
                let steps: Vec<StepRecord> = self
                    .records
                    .iter()
                    .filter(|r| r.pass == *pass)
                    .cloned()
                    .collect();
                (!steps.is_empty()).then(|| pass_diagram(*pass, steps, values.len()))
            })
            .collect();
        Diagram { passes }
    }
}

/// A pass's events, transitions and stop from its records (`n` values planned).
fn pass_diagram(pass: Pass, steps: Vec<StepRecord>, n: usize) -> PassDiagram {
    let mut events = Vec::with_capacity(steps.len());
    let mut last: Option<usize> = None;
    for r in &steps {
        events.push(match &r.outcome {
            Ok(x) => label(last, x.kind, x.period),
            Err(_) => None,
        });
        if r.settled() {
            last = r.outcome.as_ref().ok().map(|x| x.period);
        }
    }
    let transitions = located(
        steps
            .iter()
            .zip(&events)
            .map(|(r, e)| (r.value, r.kind(), *e)),
    );
    let stop = steps
        .iter()
        .zip(&events)
        .find(|(r, _)| r.ends())
        .map(|(r, e)| Stop {
            kind: e.unwrap_or(Transition::LiftOff),
            value: r.value,
            not_run: n.saturating_sub(steps.len()),
        });
    PassDiagram {
        pass,
        steps,
        events,
        transitions,
        stop,
    }
}

/// The model state (at `tau = 0`) of the attractor of a branch point (from its frame
/// state: the rigid model's `psi` frame has `gamma = theta - psi`; the full model's
/// rotating frame has the inertial velocities `(u' - Omega v, v' + Omega u)` at `tau = 0`).
pub fn model_state(spec: &BifurcationSpec, b: &BranchPoint) -> Result<Vec<f64>, String> {
    let z = &b.steady.z;
    Ok(match spec.model {
        ModelKind::Rigid => vec![z[1] - z[0], z[1], z[2], z[3]],
        ModelKind::Full => {
            let mut p = spec.base;
            set_param(&mut p, &spec.param, b.value)?;
            let w = p.omega;
            vec![z[0], z[1], z[2], z[3] - w * z[1], z[4] + w * z[0], z[5]]
        }
    })
}

/// Perturb a stable equilibrium's model state before the next value (in `theta`, and the
/// radial displacement for the full model).
fn perturb_model(y: &mut [f64], model: ModelKind, eps: f64) {
    match model {
        ModelKind::Rigid => y[1] += eps,
        ModelKind::Full => {
            y[0] *= 1.0 + eps;
            y[2] += eps;
        }
    }
}
