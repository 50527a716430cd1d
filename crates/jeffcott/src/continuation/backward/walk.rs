//! Natural-parameter steps of a boundary curve ([`super::curves`]) across a run of kinks.
//!
//! Where the critical cycle's mode sequence changes at almost every step (the lower half
//! of the lift-off curve), the pseudo-arclength engine halves its step at each kink until
//! it fails, and a restart just past the kink meets the next one: most of the cost. The
//! defining system is piecewise smooth there, so Newton at a fixed value of the parameter
//! that moves most (`q`, `Omega` or `mu_o`, the other one an unknown) converges on either
//! side of a kink: the walk takes steps `h` in `q` (halved, then the section point's other
//! formulation tried, where Newton fails), each point solved to the engine's tolerance,
//! the guess extrapolated along the secant of the last two points. The curve's tests are
//! evaluated at every point; a sign change is located by a safeguarded secant on the test
//! in `q` (each trial solved by Newton), so no special point is stepped over.

use super::curves::{BoundaryCurve, BoundaryProblem, BoundaryTests, CurveBox};
use crate::continuation::arclength::{EndReason, Point, TestFunctions};
use crate::continuation::periodic::rigid::CycleParam;
use crate::continuation::periodic::shooting::newton_fixed_p;
use crate::continuation::problem::SwapLast;
use crate::continuation::ContinuationProblem;

/// Newton's step tolerance of the walk's solves (the engine's `newton_tol` of the curves).
const TOL: f64 = 1e-9;

/// Width in `q` to which a test's zero is located.
const LOCATE_TOL: f64 = 1e-9;

/// The stepped unknown: `Omega` (`p`) or `mu_o` (`u[5]`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WalkParam {
    /// Drive speed.
    Omega,
    /// Friction coefficient.
    MuO,
}

impl WalkParam {
    fn of(&self, q: &Point) -> f64 {
        match self {
            WalkParam::Omega => q.p,
            WalkParam::MuO => q.u[5],
        }
    }
}

/// The points of a walk (each with the section point's formulation and its label) and how
/// the curve ended in it, if it did.
pub struct Walk {
    /// Points in order, the walk's start excluded.
    pub points: Vec<(Point, bool, String)>,
    /// `Some` where a terminal test or the box ended the curve.
    pub end: Option<EndReason>,
}

/// Newton for the curve's point at `q = value` from the guess `(u, Omega = w)`.
fn solve_at(
    prob: &BoundaryProblem,
    u: &[f64],
    w: f64,
    q: WalkParam,
    value: f64,
) -> Option<(Vec<f64>, f64, usize)> {
    let mut u0 = u.to_vec();
    if prob.stick_start {
        // On the stick surface gamma'(0) is the rolling velocity (as the branch's solves).
        let prm = CycleParam::MuO.set(&prob.base, u0[5]);
        u0[2] = -(w + u0[3]) * prm.r_over_delta;
    }
    let (u, w, it) = match q {
        WalkParam::Omega => {
            let (u, it) = newton_fixed_p(prob, &u0, value, TOL, 12).ok()?;
            (u, value, it)
        }
        WalkParam::MuO => {
            let (v, _) = SwapLast::<BoundaryProblem>::swap(&u0, w);
            let (v, it) = newton_fixed_p(&SwapLast(prob), &v, value, TOL, 12).ok()?;
            let (u, w) = SwapLast::<BoundaryProblem>::swap(&v, value);
            (u, w, it)
        }
    };
    Some((u, w, it))
}

/// Largest residual (max-norm) of a point a curve keeps ([`super::curves::run_curve`] drops
/// the others): the engine's `newton_tol` on the curves. Newton's step test alone is not
/// enough at a kink, where the central-difference row of the condition may straddle it and
/// the step stalls with the condition off zero.
const RES_TOL: f64 = 1e-9;

/// Whether `(u, Omega = w)` solves the defining system to [`RES_TOL`].
pub fn on_curve(prob: &BoundaryProblem, u: &[f64], w: f64) -> bool {
    let mut r = [0.0; 6];
    prob.residual(u, w, &mut r).is_ok() && residual_on_curve(&r)
}

/// Whether the defining system's residual `r` is below [`RES_TOL`] (NaN is not).
pub fn residual_on_curve(r: &[f64]) -> bool {
    r.iter().all(|v| v.abs() <= RES_TOL)
}

/// The values whose sign changes the walk watches: the curve's tests, then `Omega` minus
/// the box's two `Omega` edges.
fn watched(prob: &BoundaryProblem, tests: &BoundaryTests, u: &[f64], w: f64) -> Option<Vec<f64>> {
    let mut v = tests.eval(prob, u, w, &[]).ok()?;
    v.push(w - tests.bounds.omega.0);
    v.push(w - tests.bounds.omega.1);
    Some(v)
}

/// A point of the walk, its tangent the unit secant from `from`.
fn point(u: Vec<f64>, w: f64, from: &Point, tests: Vec<f64>, it: usize) -> Point {
    let mut t: Vec<f64> = u.iter().zip(&from.u).map(|(x, y)| x - y).collect();
    t.push(w - from.p);
    let l = t
        .iter()
        .map(|v| v * v)
        .sum::<f64>()
        .sqrt()
        .max(f64::MIN_POSITIVE);
    t.iter_mut().for_each(|v| *v /= l);
    Point {
        u,
        p: w,
        tangent: t,
        tests,
        ds: 0.0,
        newton_iterations: it,
    }
}

/// Up to `steps` steps of `h` (signed) in `q` from `a` (the last point of the curve), the
/// first guess along the secant from `b` (an earlier point). `None` if not even the first
/// step converged.
#[allow(clippy::too_many_arguments)]
pub fn walk(
    prob: &BoundaryProblem,
    tests: &BoundaryTests,
    a: &Point,
    b: &Point,
    q: WalkParam,
    h: f64,
    steps: usize,
) -> Option<(BoundaryProblem, Walk)> {
    let mut out = Walk {
        points: Vec::new(),
        end: None,
    };
    let (mut prob, mut a, mut b) = (prob.clone(), a.clone(), b.clone());
    let mut ga = watched(&prob, tests, &a.u, a.p)?;
    let names = tests.names();
    for _ in 0..steps {
        let Some((pr, c, gc)) = step(&prob, tests, &a, &b, q, h) else {
            break;
        };
        prob = pr;
        // The first watched value that changed sign between a and c.
        let crossed =
            (0..gc.len()).find(|&k| ga[k] * gc[k] < 0.0 || (gc[k] == 0.0 && ga[k] != 0.0));
        if let Some(k) = crossed {
            let z = locate(&prob, tests, &a, &c, q, k).unwrap_or_else(|| c.clone());
            let (label, terminal) = if k < names.len() {
                (names[k].clone(), tests.terminal(k))
            } else {
                ("EP".to_string(), true)
            };
            if terminal {
                out.end = Some(if k < names.len() {
                    EndReason::Terminal {
                        label: label.clone(),
                    }
                } else {
                    EndReason::ParameterBound { bound: z.p }
                });
                out.points.push((z, prob.stick_start, label));
                return Some((prob, out));
            }
            out.points.push((z, prob.stick_start, label));
        }
        out.points
            .push((c.clone(), prob.stick_start, String::new()));
        (b, a, ga) = (a, c, gc);
    }
    (!out.points.is_empty()).then_some((prob, out))
}

/// One step of the walk (see [`walk`]): `h`, then `h / 2`, `h / 4`, in either formulation.
fn step(
    prob: &BoundaryProblem,
    tests: &BoundaryTests,
    a: &Point,
    b: &Point,
    q: WalkParam,
    h: f64,
) -> Option<(BoundaryProblem, Point, Vec<f64>)> {
    let mut forms = vec![prob.clone()];
    if prob.curve == BoundaryCurve::LiftOff {
        let mut other = prob.clone();
        other.stick_start = !prob.stick_start;
        forms.push(other);
    }
    let dq = q.of(a) - q.of(b);
    for pr in &forms {
        for hk in [h, 0.5 * h, 0.25 * h] {
            let s = if dq != 0.0 { hk / dq } else { 0.0 };
            let gu: Vec<f64> = a.u.iter().zip(&b.u).map(|(x, y)| x + s * (x - y)).collect();
            let gw = a.p + s * (a.p - b.p);
            let Some((u, w, it)) = solve_at(pr, &gu, gw, q, q.of(a) + hk) else {
                continue;
            };
            let Some(g) = watched(pr, tests, &u, w) else {
                continue;
            };
            let n = g.len() - 2;
            return Some((pr.clone(), point(u, w, a, g[..n].to_vec(), it), g));
        }
    }
    None
}

/// The zero of watched value `k` between the walk's points `a` and `c` (opposite signs):
/// a secant in `q` kept inside the middle of the bracket, falling back to bisection.
fn locate(
    prob: &BoundaryProblem,
    tests: &BoundaryTests,
    a: &Point,
    c: &Point,
    q: WalkParam,
    k: usize,
) -> Option<Point> {
    let value = |pt: &Point| -> Option<f64> { watched(prob, tests, &pt.u, pt.p).map(|g| g[k]) };
    let (mut lo, mut hi) = (a.clone(), c.clone());
    let (mut glo, mut ghi) = (value(&lo)?, value(&hi)?);
    for it in 0..40 {
        let (ql, qh) = (q.of(&lo), q.of(&hi));
        if (qh - ql).abs() <= LOCATE_TOL * ql.abs().max(1.0) {
            break;
        }
        let frac = if it % 3 == 2 {
            0.5
        } else {
            (glo / (glo - ghi)).clamp(0.1, 0.9)
        };
        let qm = ql + frac * (qh - ql);
        let gu: Vec<f64> =
            lo.u.iter()
                .zip(&hi.u)
                .map(|(x, y)| x + frac * (y - x))
                .collect();
        let gw = lo.p + frac * (hi.p - lo.p);
        let (u, w, n) = solve_at(prob, &gu, gw, q, qm)?;
        let g = watched(prob, tests, &u, w)?;
        let m = point(u, w, &lo, g[..g.len() - 2].to_vec(), n);
        if g[k] * glo > 0.0 {
            (lo, glo) = (m, g[k]);
        } else {
            (hi, ghi) = (m, g[k]);
        }
    }
    // The end of the bracket nearer the zero.
    Some(if glo.abs() < ghi.abs() { lo } else { hi })
}

/// The widest box the walk's step scales with, `(Omega, mu_o)` widths: the quick figures'
/// box (`Omega` 0.1 to 2, `mu_o` 0.01 to 0.3). On Fig. 9's box (`Omega` 0.1 to 10) a step
/// of 1 % of its width (0.099 in `Omega`, halved to 0.05 where Newton failed) jumped from
/// the lift-off curve at `(0.2157, 0.2165)` to another fold at `(0.2351, 0.1529)` (stick
/// fraction 0.38 against 0.65), and the half went on along that.
pub const WALK_WIDTH: (f64, f64) = (1.9, 0.29);

/// The walk's steps `(Omega, mu_o)` on `bounds`: `frac` of the box's width in each, the
/// widths at most [`WALK_WIDTH`].
pub fn walk_steps(bounds: &CurveBox, frac: f64) -> (f64, f64) {
    (
        frac * (bounds.omega.1 - bounds.omega.0).min(WALK_WIDTH.0),
        frac * (bounds.mu_o.1 - bounds.mu_o.0).min(WALK_WIDTH.1),
    )
}

/// The parameter that moved most from `b` to `a`, and its step ([`walk_steps`]), signed
/// as the motion.
pub fn walk_param(a: &Point, b: &Point, bounds: &CurveBox, frac: f64) -> (WalkParam, f64) {
    let (dw, dm) = (a.p - b.p, a.u[5] - b.u[5]);
    let (hw, hm) = walk_steps(bounds, frac);
    if dw.abs() >= dm.abs() {
        (WalkParam::Omega, hw * dw.signum())
    } else {
        (WalkParam::MuO, hm * dm.signum())
    }
}
