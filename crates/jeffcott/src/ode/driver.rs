//! The driver shared by every method: output by dense output, event location.
//!
//! # Events
//!
//! Every event function is evaluated at the start and at the end of every accepted step
//! (and at every restart point). An event fires on a step `[t_a, t_b]` when the sign of `g`
//! at `t_b` differs from its last nonzero sign, in a direction the event accepts. The root is
//! then located on the dense output with Brent's method (zeroin) until the bracket is a few
//! ulps wide (`|t - t_root| <= 4 eps |t|`); the
//! reported time is the bracket end on the far side of the crossing, so `g` there already has
//! the new sign (or is exactly zero) and the same crossing is never found twice, while
//! `|g(t, y)|` is at round-off level.
//!
//! Exact zeros: a `g` that is exactly zero at a step end is not decided there; if the sign
//! then changes, the crossing is reported at the last point where `g` was zero (the start of
//! the step), and if `g` returns to its old sign it only touched zero and nothing is reported.
//! A `g` that is zero at `t0` has no sign yet: leaving zero is not an event.
//!
//! Limitation: roots are seen only through sign changes between evaluation points. An even
//! number of crossings of the same `g` within one step shows no sign change and is missed;
//! an odd number shows one and a single root among them is reported. Keep `h_max` below the
//! shortest time between two crossings of one function if that matters. Several *different*
//! events in one step are all reported, earliest first.

use super::{
    Direction, Event, EventAction, EventRecord, OdeSystem, Options, OutputTimes, Solution,
    SolverError, Stepper, Termination,
};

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
///
/// Output samples (see [`OutputTimes`]) are stored in [`Solution::t`] and [`Solution::y`];
/// with [`OutputTimes::None`] they stay empty and the final state is in
/// [`Solution::y_final`]. With [`OutputTimes::Steps`] the samples are `t0` and the end of
/// every accepted step, where a step cut short by a `Restart` or `Stop` event ends at the
/// event. [`OutputTimes::Times`] must be non-decreasing and inside `[t0, t_end]`; times past
/// a `Stop` event are not sampled. Events are in [`Solution::events`] (see the module
/// documentation for how they are found).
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
    let mut ts = Vec::new();
    let mut ys = Vec::new();
    let mut store = |s: Sample<'_>| {
        if s.event.is_none() {
            ts.push(s.t);
            ys.push(s.y.to_vec());
        }
    };
    let mut sol = integrate_observed(method, sys, t0, y0, t_end, opts, output, events, &mut store)?;
    sol.t = ts;
    sol.y = ys;
    Ok(sol)
}

/// Sign with NaN and zero both 0.
fn sgn(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// Sign state of one event function at the current left end of the integration.
#[derive(Clone, Copy, Debug)]
struct EventState {
    /// Last nonzero sign seen (0: `g` has been exactly zero since `t0`).
    sign: i8,
    /// `g` was exactly zero at the last evaluation point.
    zero: bool,
}

impl EventState {
    fn update(&mut self, g: f64) {
        let s = sgn(g);
        if s == 0 {
            self.zero = true;
        } else {
            self.sign = s;
            self.zero = false;
        }
    }
}

/// A crossing found on the current step.
struct Candidate {
    index: usize,
    t: f64,
    /// Sign of `g` after the crossing.
    sign: i8,
}

fn eval_g(ev: &Event<'_>, t: f64, y: &[f64]) -> Result<f64, SolverError> {
    let g = (ev.g)(t, y);
    if g.is_nan() {
        return Err(SolverError::InvalidInput(format!(
            "event function '{}' returned NaN at t = {t:.17e}",
            ev.name
        )));
    }
    Ok(g)
}

/// Locate the root of `g` in `[lo, hi]`, where `g(lo)` has sign `s_lo != 0` and `g(hi)` has
/// the opposite sign, by Brent's method (zeroin: inverse quadratic interpolation and secant
/// steps safeguarded by bisection) run to machine precision. Returns the end of the final
/// bracket on the far side of the crossing (`g` there has the new sign or is zero), within
/// `4 eps |t|` of the root.
fn locate<F: FnMut(f64) -> Result<f64, SolverError>>(
    mut g: F,
    lo: f64,
    glo: f64,
    s_lo: i8,
    hi: f64,
    ghi: f64,
) -> Result<f64, SolverError> {
    // g(lo) may be exactly zero when the sign before it was s_lo; give it that sign.
    let glo = if sgn(glo) == s_lo {
        glo
    } else {
        (s_lo as f64) * f64::MIN_POSITIVE
    };
    let (mut a, mut fa) = (lo, glo);
    let (mut b, mut fb) = (hi, ghi);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs();
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            break;
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * xm * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = g(b)?;
    }
    // b and c bracket the root; report the one past the crossing.
    if fb == 0.0 || sgn(fb) != s_lo {
        Ok(b)
    } else {
        Ok(c)
    }
}

/// Emits the regular output samples.
struct Output<'a> {
    kind: &'a OutputTimes,
    /// Next index into `Times`.
    next: usize,
    buf: Vec<f64>,
}

impl Output<'_> {
    /// Emit the `Times` samples at `t0` (before any step, from the initial state).
    fn times_at_start(&mut self, t0: f64, y0: &[f64], observer: &mut Observer<'_>) {
        if let OutputTimes::Times(v) = self.kind {
            while self.next < v.len() && v[self.next] <= t0 {
                observer(Sample {
                    t: v[self.next],
                    y: y0,
                    event: None,
                });
                self.next += 1;
            }
        }
    }

    /// Emit the `Times` samples up to and including `t_upto` from the method's dense output.
    fn times_upto<M: Stepper>(&mut self, method: &M, t_upto: f64, observer: &mut Observer<'_>) {
        if let OutputTimes::Times(v) = self.kind {
            while self.next < v.len() && v[self.next] <= t_upto {
                let t = v[self.next];
                method.interpolate(t, &mut self.buf);
                observer(Sample {
                    t,
                    y: &self.buf,
                    event: None,
                });
                self.next += 1;
            }
        }
    }
}

/// As [`integrate`], but output samples go to `observer` instead of being stored
/// (the returned [`Solution`] has empty `t` and `y`; events are still recorded).
///
/// The observer also receives every located event as a sample with `event: Some(index)`,
/// in time order with the regular samples (a regular sample at exactly the event time
/// comes first).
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
    let bad = |s: String| Err(SolverError::InvalidInput(s));
    if !t0.is_finite() || !t_end.is_finite() {
        return bad(format!("the span [{t0}, {t_end}] must be finite"));
    }
    if t_end <= t0 {
        return bad(format!(
            "t_end must exceed t0 (time runs forward), got t0 = {t0}, t_end = {t_end}"
        ));
    }
    let n = sys.dim();
    if y0.len() != n {
        return bad(format!(
            "initial state has {} components, the system has {n}",
            y0.len()
        ));
    }
    if let OutputTimes::Times(v) = output {
        if let Some(i) = v.iter().position(|t| !(*t >= t0 && *t <= t_end)) {
            return bad(format!(
                "output time {i} = {} lies outside [{t0}, {t_end}]",
                v[i]
            ));
        }
        if let Some(i) = v.windows(2).position(|w| w[1] < w[0]) {
            return bad(format!(
                "output times must be non-decreasing: t[{}] = {} > t[{}] = {}",
                i,
                v[i],
                i + 1,
                v[i + 1]
            ));
        }
    }

    method.set_dense_output(!events.is_empty() || matches!(output, OutputTimes::Times(_)));
    method.init(sys, t0, y0, t_end, opts)?;

    let mut out = Output {
        kind: output,
        next: 0,
        buf: vec![0.0; n],
    };
    let steps_output = matches!(output, OutputTimes::Steps);
    if steps_output {
        observer(Sample {
            t: t0,
            y: y0,
            event: None,
        });
    }
    out.times_at_start(t0, y0, observer);

    let mut state = Vec::with_capacity(events.len());
    for ev in events {
        let g = eval_g(ev, t0, y0)?;
        let mut s = EventState {
            sign: 0,
            zero: false,
        };
        s.update(g);
        state.push(s);
    }

    let mut records: Vec<EventRecord> = Vec::new();
    let mut g_end = vec![0.0; events.len()];
    let mut ybuf = vec![0.0; n];
    let mut cands: Vec<Candidate> = Vec::new();
    // Integration is complete when within rounding of t_end.
    let t_close = 4.0 * f64::EPSILON * t_end.abs();

    while t_end - method.t() > t_close {
        let st = method.stats();
        if st.steps + st.rejected >= opts.max_steps {
            return Err(SolverError::MaxSteps {
                t: method.t(),
                max_steps: opts.max_steps,
            });
        }
        method.step(sys, t_end)?;
        let ta = method.t_prev();
        let tb = method.t();

        // Crossings on [ta, tb].
        cands.clear();
        for (i, ev) in events.iter().enumerate() {
            let gb = eval_g(ev, tb, method.y())?;
            g_end[i] = gb;
            let s = state[i];
            let sb = sgn(gb);
            if sb == 0 || s.sign == 0 || sb == s.sign {
                continue;
            }
            let wanted = match ev.direction {
                Direction::Either => true,
                Direction::Rising => sb > 0,
                Direction::Falling => sb < 0,
            };
            if !wanted {
                continue;
            }
            let t_root = if s.zero {
                ta
            } else {
                method.interpolate(ta, &mut ybuf);
                let ga = eval_g(ev, ta, &ybuf)?;
                let m: &M = method;
                let yb = &mut ybuf;
                locate(
                    |t| {
                        m.interpolate(t, yb);
                        eval_g(ev, t, yb)
                    },
                    ta,
                    ga,
                    s.sign,
                    tb,
                    gb,
                )?
            };
            cands.push(Candidate {
                index: i,
                t: t_root,
                sign: sb,
            });
        }
        cands.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.index.cmp(&b.index)));

        // Handle them in time order up to the first Restart or Stop.
        let mut cut: Option<(f64, EventAction, usize)> = None;
        for c in &cands {
            if let Some((tc, _, _)) = cut {
                if c.t > tc {
                    break;
                }
            }
            out.times_upto(method, c.t, observer);
            let mut y_root = vec![0.0; n];
            if c.t == tb {
                y_root.copy_from_slice(method.y());
            } else {
                method.interpolate(c.t, &mut y_root);
            }
            let ev = &events[c.index];
            match (cut, ev.action) {
                (None, EventAction::Restart | EventAction::Stop) => {
                    cut = Some((c.t, ev.action, c.index));
                    if steps_output {
                        observer(Sample {
                            t: c.t,
                            y: &y_root,
                            event: None,
                        });
                    }
                }
                // A Stop at the same time as a Restart wins.
                (Some((tc, EventAction::Restart, _)), EventAction::Stop) => {
                    cut = Some((tc, EventAction::Stop, c.index));
                }
                _ => {}
            }
            observer(Sample {
                t: c.t,
                y: &y_root,
                event: Some(c.index),
            });
            state[c.index] = EventState {
                sign: c.sign,
                zero: false,
            };
            records.push(EventRecord {
                index: c.index,
                t: c.t,
                y: y_root,
            });
        }

        match cut {
            None => {
                for (i, s) in state.iter_mut().enumerate() {
                    s.update(g_end[i]);
                }
                out.times_upto(method, tb, observer);
                if steps_output {
                    observer(Sample {
                        t: tb,
                        y: method.y(),
                        event: None,
                    });
                }
            }
            Some((tc, action, index)) => {
                // The located state of the cutting event (the last record at time tc).
                let y_cut = records
                    .iter()
                    .rev()
                    .find(|r| r.index == index && r.t == tc)
                    .map(|r| r.y.clone())
                    .expect("cutting event was recorded");
                if action == EventAction::Stop {
                    return Ok(Solution {
                        t: Vec::new(),
                        y: Vec::new(),
                        events: records,
                        t_final: tc,
                        y_final: y_cut,
                        termination: Termination::Event(index),
                        stats: method.stats(),
                    });
                }
                // Restart: events handled at tc keep their new sign; the others take their
                // sign at the restart point.
                for (i, ev) in events.iter().enumerate() {
                    if !cands.iter().any(|c| c.index == i && c.t <= tc) {
                        let g = eval_g(ev, tc, &y_cut)?;
                        state[i].update(g);
                    }
                }
                method.restart(sys, tc, &y_cut)?;
            }
        }
    }

    // Times within rounding of t_end that the last step fell short of.
    out.times_upto(method, t_end, observer);
    Ok(Solution {
        t: Vec::new(),
        y: Vec::new(),
        events: records,
        t_final: method.t(),
        y_final: method.y().to_vec(),
        termination: Termination::Completed,
        stats: method.stats(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Root, number of evaluations.
    fn find(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> (f64, usize) {
        let mut count = 0;
        let s_lo = sgn(f(lo));
        let t = locate(
            |t| {
                count += 1;
                Ok(f(t))
            },
            lo,
            f(lo),
            s_lo,
            hi,
            f(hi),
        )
        .unwrap();
        // Far side of the crossing (or an exact zero).
        assert!(sgn(f(t)) != s_lo, "g({t}) = {} on the near side", f(t));
        (t, count)
    }

    #[test]
    fn locate_reaches_machine_precision_on_the_far_side() {
        type Case = (Box<dyn Fn(f64) -> f64>, f64, f64, f64);
        let cases: Vec<Case> = vec![
            (Box::new(|t| t - 1.0 / 3.0), 0.0, 1.0, 1.0 / 3.0),
            (Box::new(f64::cos), 1.0, 2.0, std::f64::consts::FRAC_PI_2),
            (Box::new(|t| (t - 0.7).powi(3)), 0.0, 1.0, 0.7),
            (Box::new(|t| (50.0 * (t - 0.25)).tanh()), 0.0, 1.0, 0.25),
            (
                Box::new(|t| -(t - 1e3 * std::f64::consts::PI).sin()),
                3141.0,
                3142.0,
                1e3 * std::f64::consts::PI,
            ),
        ];
        for (k, (f, lo, hi, root)) in cases.into_iter().enumerate() {
            let (t, count) = find(f, lo, hi);
            assert!(
                (t - root).abs() <= 4.0 * f64::EPSILON * root.abs(),
                "case {k}: {t} vs {root}, diff {:e}",
                t - root
            );
            // Simple roots converge fast; the triple root (case 2) needs about 2.5 times
            // the 53 bisections.
            let limit = if k == 2 { 160 } else { 20 };
            assert!(count < limit, "case {k}: {count} evaluations");
            println!("case {k}: {count} evaluations");
        }
    }
}
