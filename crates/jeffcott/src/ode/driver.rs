//! The driver shared by every method: output by dense output, event location.
//!
//! How events are found, and what is guaranteed: see the [`super`] (`ode`) module docs.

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

/// Sub-intervals per step on which every event function is sampled (`m`; `m - 1` interior
/// samples on the dense output).
pub(crate) const EVENT_SUBSTEPS: usize = 4;

/// The minimiser's search for a dip is triggered where `s g` at a sample is at most this
/// many times the largest second difference of the step's samples (see the module docs:
/// exact for a quadratic `g` with a margin of 4).
const DIP_GATE: f64 = 2.0;

/// A dip shallower than this many ulps of the largest sampled `|g|` is rounding, not an
/// event.
const DIP_FLOOR_ULPS: f64 = 64.0;

/// Evaluations allowed to one minimisation (Brent's method needs 10 to 30 here).
const DIP_MAX_EVALS: usize = 60;

/// One sign change of an event function found on a step.
#[derive(Clone, Copy, Debug)]
struct Crossing {
    t: f64,
    /// Sign of `g` after the crossing.
    sign: i8,
    /// In a direction the event accepts.
    wanted: bool,
}

/// Brent's minimiser (golden-section search with parabolic steps, Brent 1973, `localmin`)
/// of `f` on `[a, b]`, run until the abscissa is known to `sqrt(eps) (b - a)` or until a
/// value below `stop` is found. Returns the best point and its value. On a unimodal `f`
/// it converges to the minimum, so the value returned is the minimum to rounding
/// (`f(x) - f_min ~ f'' eps (b - a)^2 / 2`).
fn minimise<F: FnMut(f64) -> Result<f64, SolverError>>(
    mut f: F,
    a: f64,
    b: f64,
    stop: f64,
) -> Result<(f64, f64), SolverError> {
    const C: f64 = 0.381_966_011_250_105_1; // (3 - sqrt 5) / 2
    let tol_rel = f64::EPSILON.sqrt() * (b - a);
    let (mut a, mut b) = (a, b);
    let mut x = a + C * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x)?;
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 1..DIP_MAX_EVALS {
        if fx < stop {
            break;
        }
        let m = 0.5 * (a + b);
        let tol = tol_rel + 4.0 * f64::EPSILON * x.abs();
        let t2 = 2.0 * tol;
        if (x - m).abs() <= t2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            let r = e;
            e = d;
            if p.abs() < (0.5 * q * r).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < t2 || b - u < t2 {
                    d = if x < m { tol } else { -tol };
                }
                golden = false;
            }
        }
        if golden {
            e = if x < m { b - x } else { a - x };
            d = C * e;
        }
        let u = if d.abs() >= tol {
            x + d
        } else {
            x + tol.copysign(d)
        };
        let fu = f(u)?;
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    Ok((x, fx))
}

/// The dips of one event function on a step: points inside runs of samples of one sign
/// where `g` has the opposite sign (see the module docs for when they are found).
/// `ts`, `gs` are the step's samples; `g_at(t)` evaluates `g` on the dense output.
fn find_dips<F: FnMut(f64) -> Result<f64, SolverError>>(
    ts: &[f64],
    gs: &[f64],
    mut g_at: F,
    dips: &mut Vec<(f64, f64)>,
) -> Result<(), SolverError> {
    let m = gs.len() - 1;
    let d2 = (1..m)
        .map(|k| (gs[k + 1] - 2.0 * gs[k] + gs[k - 1]).abs())
        .fold(0.0, f64::max);
    if d2 == 0.0 {
        return Ok(()); // g is linear on the samples: no dip
    }
    let g_max = gs.iter().fold(0.0f64, |a, g| a.max(g.abs()));
    let floor = DIP_FLOOR_ULPS * f64::EPSILON * g_max;
    let mut k0 = 0;
    while k0 <= m {
        // The run k0..=k1 of samples with the same nonzero sign.
        let s = sgn(gs[k0]);
        let mut k1 = k0;
        while k1 < m && sgn(gs[k1 + 1]) == s {
            k1 += 1;
        }
        if s != 0 && k1 > k0 {
            let sf = s as f64;
            for j in k0..=k1 {
                let v = sf * gs[j];
                let local_min =
                    (j == k0 || v <= sf * gs[j - 1]) && (j == k1 || v <= sf * gs[j + 1]);
                if !local_min || v > DIP_GATE * d2 {
                    continue;
                }
                let (lo, hi) = (ts[j.saturating_sub(1).max(k0)], ts[(j + 1).min(k1)]);
                let (t, phi) = minimise(|t| Ok(sf * g_at(t)?), lo, hi, -floor)?;
                // A minimum within the minimiser's resolution of the window's ends is
                // the end itself (a monotone s g), whatever rounding says there.
                let margin = 2.0 * (f64::EPSILON.sqrt() * (hi - lo) + 4.0 * f64::EPSILON * t.abs());
                if phi < -floor && t - lo > margin && hi - t > margin {
                    dips.push((t, sf * phi));
                }
            }
        }
        k0 = k1 + 1;
    }
    Ok(())
}

/// The step's samples `gs` of one event function from the sign state `start`, when they
/// certainly hold nothing: every sample with the sign `s` of the state (nonzero, not at a
/// zero), and no sample where [`find_dips`] would search (a discrete local minimum of
/// `s g` at most `DIP_GATE` times the largest second difference: here `s g` exceeds that
/// at every sample, or the second differences vanish). Then [`find_dips`] finds no dip and
/// [`walk`] no crossing and ends in the state `(s, not zero)`: returns `Some(s)`.
/// Otherwise `None` (the full treatment).
fn quiet(gs: &[f64], start: EventState) -> Option<i8> {
    let s = start.sign;
    if s == 0 || start.zero {
        return None;
    }
    let sf = s as f64;
    let mut v_min = f64::INFINITY;
    for &g in gs {
        if sgn(g) != s {
            return None;
        }
        v_min = v_min.min(sf * g);
    }
    let m = gs.len() - 1;
    let d2 = (1..m)
        .map(|k| (gs[k + 1] - 2.0 * gs[k] + gs[k - 1]).abs())
        .fold(0.0, f64::max);
    (d2 == 0.0 || v_min > DIP_GATE * d2).then_some(s)
}

/// Walk the samples `(t, g)` of one event function on a step (sorted, the first at the
/// step's start), from the sign state at the start: every sign change is a crossing,
/// located by [`locate`] between the samples around it (or reported at the last exact zero
/// before it). Returns the state at the end of the step.
fn walk<F: FnMut(f64) -> Result<f64, SolverError>>(
    pts: &[(f64, f64)],
    start: EventState,
    direction: Direction,
    mut g_at: F,
    out: &mut Vec<Crossing>,
) -> Result<EventState, SolverError> {
    let mut st = start;
    // Last sample with the current nonzero sign, and the last exact zero after it.
    let mut prev = pts[0];
    let mut zero_t = if st.zero { Some(pts[0].0) } else { None };
    for &(t, g) in &pts[1..] {
        let sg = sgn(g);
        if sg == 0 {
            zero_t = Some(t);
            st.zero = true;
            continue;
        }
        if st.sign != 0 && sg != st.sign {
            let root = match zero_t {
                Some(tz) => tz,
                None => locate(&mut g_at, prev.0, prev.1, st.sign, t, g)?,
            };
            let wanted = match direction {
                Direction::Either => true,
                Direction::Rising => sg > 0,
                Direction::Falling => sg < 0,
            };
            out.push(Crossing {
                t: root,
                sign: sg,
                wanted,
            });
        }
        st = EventState {
            sign: sg,
            zero: false,
        };
        prev = (t, g);
        zero_t = None;
    }
    Ok(st)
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
    // g at the start of the current step, for every event.
    let mut g_start = Vec::with_capacity(events.len());
    for ev in events {
        let g = eval_g(ev, t0, y0)?;
        let mut s = EventState {
            sign: 0,
            zero: false,
        };
        s.update(g);
        state.push(s);
        g_start.push(g);
    }

    let mut records: Vec<EventRecord> = Vec::new();
    let ne = events.len();
    let m = method.event_substeps().max(2);
    // Samples of every event function on the step: gs[i * (m + 1) + k] at ts[k].
    let mut ts = vec![0.0; m + 1];
    let mut gs = vec![0.0; ne * (m + 1)];
    let mut end_state = state.clone();
    let mut crossings: Vec<Vec<Crossing>> = vec![Vec::new(); ne];
    let mut dips: Vec<(f64, f64)> = Vec::new();
    let mut pts: Vec<(f64, f64)> = Vec::new();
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

        // Crossings on [ta, tb]: sample every g at m + 1 points, look for dips between
        // samples of one sign, then locate every sign change in order.
        cands.clear();
        if ne > 0 {
            for (k, t) in ts.iter_mut().enumerate() {
                *t = ta + (tb - ta) * (k as f64 / m as f64);
            }
            ts[m] = tb;
            for (i, ev) in events.iter().enumerate() {
                gs[i * (m + 1)] = g_start[i];
                gs[i * (m + 1) + m] = eval_g(ev, tb, method.y())?;
            }
            if tb > ta {
                for k in 1..m {
                    method.interpolate(ts[k], &mut ybuf);
                    for (i, ev) in events.iter().enumerate() {
                        gs[i * (m + 1) + k] = eval_g(ev, ts[k], &ybuf)?;
                    }
                }
            } else {
                for i in 0..ne {
                    let g0 = gs[i * (m + 1)];
                    gs[i * (m + 1) + 1..i * (m + 1) + m].fill(g0);
                }
            }
        }
        for (i, ev) in events.iter().enumerate() {
            let g_i = &gs[i * (m + 1)..(i + 1) * (m + 1)];
            if let Some(s) = quiet(g_i, state[i]) {
                // No sign change and no dip search (what `find_dips` and `walk` would
                // conclude, without building the point list).
                crossings[i].clear();
                end_state[i] = EventState {
                    sign: s,
                    zero: false,
                };
                continue;
            }
            let m_ref: &M = method;
            let yb = &mut ybuf;
            let mut g_at = |t: f64| {
                m_ref.interpolate(t, yb);
                eval_g(ev, t, yb)
            };
            dips.clear();
            if tb > ta {
                find_dips(&ts, g_i, &mut g_at, &mut dips)?;
            }
            pts.clear();
            pts.extend(ts.iter().copied().zip(g_i.iter().copied()));
            if !dips.is_empty() {
                // The samples are in time order already; only dips need sorting in.
                pts.extend(dips.iter().map(|&(t, g)| (t, g)));
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            }
            crossings[i].clear();
            end_state[i] = walk(&pts, state[i], ev.direction, &mut g_at, &mut crossings[i])?;
            for c in crossings[i].iter().filter(|c| c.wanted) {
                cands.push(Candidate {
                    index: i,
                    t: c.t,
                    sign: c.sign,
                });
            }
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
                state.copy_from_slice(&end_state);
                for i in 0..ne {
                    g_start[i] = gs[i * (m + 1) + m];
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
                // Restart: events with a crossing handled at tc keep their new sign; the
                // others take their sign at the restart point (after their crossings
                // before it).
                for (i, ev) in events.iter().enumerate() {
                    let g = eval_g(ev, tc, &y_cut)?;
                    g_start[i] = g;
                    if !cands.iter().any(|c| c.index == i && c.t == tc) {
                        if let Some(c) = crossings[i].iter().rev().find(|c| c.t <= tc) {
                            state[i] = EventState {
                                sign: c.sign,
                                zero: false,
                            };
                        }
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

    /// `quiet` says "nothing here" only where `find_dips` finds no dip and `walk` no
    /// crossing and ends in `quiet`'s state: on a million pseudo-random sample sets
    /// (quadratics and cubics near zero, rounding noise, both signs, states of every kind),
    /// among them dips that come and go between two samples.
    #[test]
    fn quiet_agrees_with_the_full_treatment() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let ts: Vec<f64> = (0..=EVENT_SUBSTEPS).map(|k| k as f64 * 0.25).collect();
        let (mut quiet_count, mut dip_count) = (0, 0);
        for _ in 0..1_000_000 {
            // g(t) = c0 + c1 (t - t1) + c2 (t - t1)^2 + c3 (t - t1)^3 on [0, 1].
            let t1 = rnd();
            let scale = 10f64.powf(-6.0 * rnd());
            // Mostly near zero (crossings and dips), sometimes well clear of it.
            let lift = if rnd() < 0.5 { 1.0 } else { 30.0 };
            let c = [
                scale * lift * (rnd() - 0.3),
                scale * 4.0 * (rnd() - 0.5),
                scale * 40.0 * (rnd() - 0.3),
                scale * 40.0 * (rnd() - 0.5) * (rnd() < 0.5) as u8 as f64,
            ];
            let g = |t: f64| {
                let u = t - t1;
                c[0] + u * (c[1] + u * (c[2] + u * c[3]))
            };
            let gs: Vec<f64> = ts.iter().map(|&t| g(t)).collect();
            let start = EventState {
                sign: [sgn(gs[0]), sgn(gs[0]), sgn(gs[0]), -sgn(gs[0]), 0]
                    [(rnd() * 5.0) as usize % 5],
                zero: rnd() < 0.05,
            };
            let mut dips = Vec::new();
            find_dips(&ts, &gs, |t| Ok(g(t)), &mut dips).unwrap();
            let mut pts: Vec<(f64, f64)> = ts.iter().copied().zip(gs.iter().copied()).collect();
            pts.extend(dips.iter().copied());
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut out = Vec::new();
            let end = walk(&pts, start, Direction::Either, |t| Ok(g(t)), &mut out).unwrap();
            dip_count += !dips.is_empty() as usize;
            if let Some(s) = quiet(&gs, start) {
                quiet_count += 1;
                assert!(
                    dips.is_empty() && out.is_empty(),
                    "{c:?} t1 {t1}: {dips:?} {out:?}"
                );
                assert!(end.sign == s && !end.zero, "{c:?} t1 {t1}: {end:?} vs {s}");
            }
        }
        // Both kinds are well represented.
        assert!(
            quiet_count > 10_000 && dip_count > 10_000,
            "{quiet_count} {dip_count}"
        );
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
