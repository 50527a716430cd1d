//! Pseudo-arclength continuation of `F(u, p) = 0` (Keller; as in AUTO, MatCont, COCO and
//! BifurcationKit.jl): the branch is the curve `x(s) = (u(s), p(s))`, followed by
//!
//! 1. a **tangent predictor** `x_pred = x_k + ds t_k`, the tangent `t_k` the unit null
//!    vector of `[F_u F_p]` at `x_k`, oriented by `t_{k-1} . t_k = 1 / |.|` (so folds in `p`
//!    are passed: the orientation never flips where `t_p` changes sign); for the costly
//!    problems of item 2 the parabola through the previous point instead (error `O(ds^3)`);
//! 2. a **Newton corrector** on the bordered system
//!    `F(u, p) = 0`, `t_k . (x - x_k) = ds`, with matrix `[[F_u, F_p], [t_k^T]]` (regular at
//!    simple folds, where `F_u` alone is singular); for a problem whose Jacobian costs many
//!    residuals (shooting, [`ContinuationProblem::prefers_quasi_newton`]) Broyden's method
//!    from the matrix at `x_k` (computed there for the tangent) instead, one residual per
//!    iteration (a failure halves the step; Newton for the last try above `ds_min`, and for
//!    the trial points of item 4 where Broyden fails; a problem may ask for Broyden from a
//!    fresh Jacobian, then Newton, at the same step before it is halved:
//!    [`ContinuationProblem::quasi_newton_falls_back`]);
//! 3. an **adaptive step**: grown by 1.3 after a Newton in at most 3 iterations, halved after
//!    a failure (no convergence, a residual outside the domain, a turn of the tangent above
//!    `max_turn`); below `ds_min` the branch ends with an `EP` and the reason, never a panic;
//! 4. **test functions** evaluated at every accepted point ([`TestFunctions`]); a sign change
//!    between two points is located by the Illinois (regula falsi) secant along the branch,
//!    each trial point corrected on `t_k . (x - x_k) = s`, to `locate_tol` in `s` (hence in
//!    `p`, as `|dp/ds| <= 1`); for the costly problems of item 2 a secant trial next to an
//!    end of the bracket is moved past the zero it estimates, so that the bracket closes in
//!    a trial or two, not in bisections from the far end;
//! 5. **parameter bounds** `[p_min, p_max]`: the crossing is located the same way and ends
//!    the branch with an `EP` at the bound; a return to the first point (a closed curve)
//!    ends it too.
//!
//! Everything is generic over [`ContinuationProblem`]; results are plain serialisable data.

use super::problem::{ContinuationError, ContinuationProblem};
use crate::stability::solve_dense;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Step control and stopping rules of a continuation run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// First arclength step.
    pub ds: f64,
    /// Smallest step: a failure below it ends the branch.
    pub ds_min: f64,
    /// Largest step.
    pub ds_max: f64,
    /// Largest number of points (the start included).
    pub max_points: usize,
    /// Lower parameter bound.
    pub p_min: f64,
    /// Upper parameter bound.
    pub p_max: f64,
    /// Initial direction: the first tangent has `t_p * direction >= 0` (if `t_p` vanishes,
    /// its largest component has the sign of `direction`).
    pub direction: f64,
    /// Newton converged when the residual's max-norm is below this ...
    pub newton_tol: f64,
    /// ... and the last Newton step's max-norm below this.
    pub step_tol: f64,
    /// Newton iterations per correction.
    pub max_newton: usize,
    /// Largest angle (radians) between consecutive tangents of an accepted step.
    pub max_turn: f64,
    /// Width in arclength (and so in the parameter) to which zeros are located.
    pub locate_tol: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            ds: 0.01,
            ds_min: 1e-7,
            ds_max: 0.05,
            max_points: 2000,
            p_min: f64::NEG_INFINITY,
            p_max: f64::INFINITY,
            direction: 1.0,
            newton_tol: 1e-10,
            step_tol: 1e-10,
            max_newton: 8,
            max_turn: 0.3,
            locate_tol: 1e-9,
        }
    }
}

/// One converged point of a branch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// The unknowns.
    pub u: Vec<f64>,
    /// The parameter.
    pub p: f64,
    /// Unit tangent `(du/ds, dp/ds)`, length `n + 1`.
    pub tangent: Vec<f64>,
    /// The test functions' values, in [`TestFunctions::names`] order.
    pub tests: Vec<f64>,
    /// Arclength step that reached this point (0 at the start or a located point).
    pub ds: f64,
    /// Newton iterations of its correction.
    pub newton_iterations: usize,
}

/// A located zero of a test function (or a parameter bound).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpecialPoint {
    /// The test function's name (`LP`, `HB`, `LO`, ...) or `EP`.
    pub label: String,
    /// Index into [`Branch::points`] of the point just before it.
    pub after: usize,
    /// The point at the zero.
    pub point: Point,
    /// Final width of the bracket in arclength.
    pub bracket: f64,
    /// Whether the bracket reached `locate_tol`.
    pub located: bool,
}

/// Why a branch ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum EndReason {
    /// The parameter reached a bound.
    ParameterBound {
        /// The bound.
        bound: f64,
    },
    /// A terminal test function vanished (e.g. `LO`: the contact branch ends).
    Terminal {
        /// Its name.
        label: String,
    },
    /// The branch returned to its first point.
    Closed,
    /// The point budget is spent.
    MaxPoints,
    /// A step failed at the smallest step size.
    StepFailed {
        /// The step size of the last try.
        ds: f64,
        /// Why it failed.
        reason: String,
    },
}

/// A continued branch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Branch {
    /// The test functions' names.
    pub test_names: Vec<String>,
    /// The accepted points in order (located special points are among them).
    pub points: Vec<Point>,
    /// The located special points, in order along the branch.
    pub specials: Vec<SpecialPoint>,
    /// Why it ended.
    pub end: EndReason,
    /// The settings used.
    pub settings: Settings,
}

/// Test functions evaluated at every accepted point; a sign change of one between two points
/// is a special point.
pub trait TestFunctions<P: ContinuationProblem + ?Sized> {
    /// The names, one per value (`LP`, `HB`, ...).
    fn names(&self) -> Vec<String>;

    /// The values at a converged point with its unit tangent.
    fn eval(
        &self,
        prob: &P,
        u: &[f64],
        p: f64,
        tangent: &[f64],
    ) -> Result<Vec<f64>, ContinuationError>;

    /// Whether a zero of test `k` ends the branch (default: no).
    fn terminal(&self, _k: usize) -> bool {
        false
    }

    /// Whether the zero of test `k` at `point`, found on the step from `a`, ends the
    /// branch: [`Self::terminal`] unless the tests look at the point too (a cycle branch's
    /// `LPC` at another Hopf point of the equilibrium, where its cycle collapses).
    fn ends_at(&self, k: usize, _prob: &P, _a: &Point, _point: &Point) -> bool {
        self.terminal(k)
    }

    /// Whether a located zero of test `k` is a genuine special point (e.g. a zero of a Hopf
    /// test function at a neutral saddle is not); default: yes.
    fn confirm(&self, _k: usize, _prob: &P, _point: &Point) -> bool {
        true
    }

    /// The problem on which a zero of test `k` is located, if not the branch's own: one that
    /// agrees with it on the side of `a` and at the zero, and is smooth across it where the
    /// branch's problem is not (the full model's grazing). Default: the branch's own.
    fn locating_problem(&self, _k: usize, _prob: &P) -> Option<Box<P>> {
        None
    }
}

/// No test functions.
pub struct NoTests;

impl<P: ContinuationProblem + ?Sized> TestFunctions<P> for NoTests {
    fn names(&self) -> Vec<String> {
        Vec::new()
    }
    fn eval(&self, _: &P, _: &[f64], _: f64, _: &[f64]) -> Result<Vec<f64>, ContinuationError> {
        Ok(Vec::new())
    }
}

/// Where a branch starts.
#[derive(Clone, Debug, PartialEq)]
pub struct Start {
    /// Guess of the unknowns.
    pub u: Vec<f64>,
    /// Parameter.
    pub p: f64,
    /// The first tangent, used as given (branch switching); `None`: the null vector of
    /// `[F_u F_p]`, oriented by [`Settings::direction`].
    pub tangent: Option<Vec<f64>>,
}

/// The bordered Jacobian `[[F_u, F_p], [t^T]]`, row-major `(n+1) x (n+1)`.
fn bordered<P: ContinuationProblem + ?Sized>(
    prob: &P,
    x: &[f64],
    t: &[f64],
) -> Result<Vec<f64>, ContinuationError> {
    let n = prob.dim();
    let (mut ju, mut jp) = (vec![0.0; n * n], vec![0.0; n]);
    prob.jacobian(&x[..n], x[n], &mut ju, &mut jp)?;
    let m = n + 1;
    let mut a = vec![0.0; m * m];
    for i in 0..n {
        a[i * m..i * m + n].copy_from_slice(&ju[i * n..i * n + n]);
        a[i * m + n] = jp[i];
    }
    a[n * m..].copy_from_slice(t);
    Ok(a)
}

/// `[[F_u, F_p]]` at `x`, row-major `n x (n+1)` (the bordered matrix without its border).
fn jacobian_rows<P: ContinuationProblem + ?Sized>(
    prob: &P,
    x: &[f64],
) -> Result<Vec<f64>, ContinuationError> {
    let n = prob.dim();
    let mut a = bordered(prob, x, &vec![0.0; n + 1])?;
    a.truncate(n * (n + 1));
    Ok(a)
}

/// `rows` (`n x (n+1)`) with the border `t` appended: the bordered matrix.
fn with_border(rows: &[f64], t: &[f64]) -> Vec<f64> {
    let mut a = rows.to_vec();
    a.extend_from_slice(t);
    a
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

fn max_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, b| a.max(b.abs()))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The unit tangent at `x` oriented by `t_prev` (`t_prev . t > 0`): the solution of
/// `[[F_u, F_p], [t_prev^T]] t = e_{n+1}`, normalised.
pub fn tangent<P: ContinuationProblem + ?Sized>(
    prob: &P,
    x: &[f64],
    t_prev: &[f64],
) -> Result<Vec<f64>, ContinuationError> {
    let rows = jacobian_rows(prob, x)?;
    tangent_of(&rows, t_prev)
}

/// [`tangent`] from the rows `[F_u, F_p]` at the point.
fn tangent_of(rows: &[f64], t_prev: &[f64]) -> Result<Vec<f64>, ContinuationError> {
    let m = t_prev.len();
    let a = with_border(rows, t_prev);
    let mut rhs = vec![0.0; m];
    rhs[m - 1] = 1.0;
    let t = solve_dense(&a, &rhs, m).ok_or(ContinuationError::Singular)?;
    let l = norm(&t);
    if !(l.is_finite() && l > 0.0) {
        return Err(ContinuationError::Singular);
    }
    Ok(t.iter().map(|v| v / l).collect())
}

/// The unit null vector of `[F_u F_p]` at `x` (smallest right singular vector), with
/// `t_p * direction >= 0` (or, if `t_p = 0`, its largest component of that sign).
pub fn null_tangent<P: ContinuationProblem + ?Sized>(
    prob: &P,
    x: &[f64],
    direction: f64,
) -> Result<Vec<f64>, ContinuationError> {
    let n = prob.dim();
    let m = n + 1;
    // The n x (n+1) matrix padded with a zero row: its full SVD has the null vector.
    let mut a = bordered(prob, x, &vec![0.0; m])?;
    a[n * m..].fill(0.0);
    let svd = DMatrix::from_row_slice(m, m, &a).svd(false, true);
    let v_t = svd.v_t.ok_or(ContinuationError::Singular)?;
    let k = (0..m)
        .min_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]))
        .ok_or(ContinuationError::Singular)?;
    let mut t: Vec<f64> = (0..m).map(|j| v_t[(k, j)]).collect();
    let l = norm(&t);
    if !(l.is_finite() && l > 0.0) {
        return Err(ContinuationError::Singular);
    }
    let key = if t[n].abs() > 1e-12 {
        t[n]
    } else {
        *t.iter().max_by(|a, b| a.abs().total_cmp(&b.abs())).unwrap()
    };
    let s = if key * direction < 0.0 { -1.0 } else { 1.0 } / l;
    t.iter_mut().for_each(|v| *v *= s);
    Ok(t)
}

/// The residual `[F(u, p), t . (x - x0) - s]` at `x = (u, p)` into `r` (length `n + 1`);
/// a non-finite value is outside the domain.
fn bordered_residual<P: ContinuationProblem + ?Sized>(
    prob: &P,
    x: &[f64],
    x0: &[f64],
    t: &[f64],
    s: f64,
    r: &mut [f64],
) -> Result<(), ContinuationError> {
    let n = prob.dim();
    prob.residual(&x[..n], x[n], &mut r[..n])?;
    r[n] = dot(t, &diff(x, x0)) - s;
    if r.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ContinuationError::Domain("non-finite residual".into()))
    }
}

/// Newton's method on `F(u, p) = 0`, `t . (x - x0) = s` from `guess`; returns the point and
/// the iterations (Jacobians). Converged when the last step is below `step_tol` and the
/// residual *at the point it reached* below `newton_tol` (the residual is evaluated there
/// anyway, for the next iteration). Until 2026-12-25 the test took the residual before the
/// step, so where a tiny state error gives a large residual (the full model's contact
/// rows, `kappa (rho - 1)`: `6e-9` from a step of `3e-12` at `kappa = 4e4`) one more
/// Jacobian was spent to confirm a point already converged, and the step control, which
/// grows the step only after at most 3 iterations, never grew it.
pub fn correct<P: ContinuationProblem + ?Sized>(
    prob: &P,
    guess: &[f64],
    x0: &[f64],
    t: &[f64],
    s: f64,
    set: &Settings,
) -> Result<(Vec<f64>, usize), ContinuationError> {
    let n = prob.dim();
    let m = n + 1;
    let residual = |x: &[f64], r: &mut [f64]| bordered_residual(prob, x, x0, t, s, r);
    let mut x = guess.to_vec();
    let mut r = vec![0.0; m];
    residual(&x, &mut r)?;
    for it in 1..=set.max_newton {
        let a = bordered(prob, &x, t)?;
        let dx = solve_dense(&a, &r, m).ok_or(ContinuationError::Singular)?;
        x.iter_mut().zip(&dx).for_each(|(a, d)| *a -= d);
        let step = max_norm(&dx);
        if !step.is_finite() {
            // `r` is still the residual before this step, not at `x`.
            return Err(ContinuationError::NoConvergence {
                iterations: it,
                residual: max_norm(&r[..n]),
            });
        }
        residual(&x, &mut r)?;
        if step <= set.step_tol * (1.0 + max_norm(&x)) && max_norm(&r[..n]) <= set.newton_tol {
            return Ok((x, it));
        }
    }
    let res = max_norm(&r[..n]);
    if res <= set.newton_tol && res.is_finite() {
        return Ok((x, set.max_newton));
    }
    Err(ContinuationError::NoConvergence {
        iterations: set.max_newton,
        residual: res,
    })
}

/// Broyden's ("good") quasi-Newton method on the system of [`correct`], from the bordered
/// matrix `[[F_u, F_p], [t^T]]` with `rows = [F_u, F_p]` taken at the point the step starts
/// from (computed there for its tangent): one residual per iteration instead of a Jacobian.
/// Each iteration updates the matrix by the secant condition `A_new s = r_new - r` (rank
/// one; the border row, linear, stays exact), so the convergence is superlinear. Stops as
/// [`correct`] does (the step and the residual before it below the tolerances); gives up
/// when the steps stop shrinking by half or after `2 max_newton` iterations, and the caller
/// falls back to Newton.
fn correct_broyden<P: ContinuationProblem + ?Sized>(
    prob: &P,
    guess: &[f64],
    x0: &[f64],
    t: &[f64],
    s: f64,
    set: &Settings,
    rows: &[f64],
) -> Result<(Vec<f64>, usize), ContinuationError> {
    let n = prob.dim();
    let m = n + 1;
    let mut a = with_border(rows, t);
    let mut x = guess.to_vec();
    let residual = |x: &[f64], r: &mut [f64]| bordered_residual(prob, x, x0, t, s, r);
    let mut r = vec![0.0; m];
    residual(&x, &mut r)?;
    let mut prev_step = f64::INFINITY;
    let max_it = 2 * set.max_newton;
    for it in 1..=max_it {
        let dx = solve_dense(&a, &r, m).ok_or(ContinuationError::Singular)?;
        x.iter_mut().zip(&dx).for_each(|(a, d)| *a -= d);
        let step = max_norm(&dx);
        if step <= set.step_tol * (1.0 + max_norm(&x)) && max_norm(&r[..n]) <= set.newton_tol {
            return Ok((x, it));
        }
        if !step.is_finite() || (it > 1 && step > 0.5 * prev_step) {
            break;
        }
        prev_step = step;
        let mut r_new = vec![0.0; m];
        residual(&x, &mut r_new)?;
        // s = -dx, y = r_new - r: A += (y - A s) s^T / (s . s).
        let ss = dot(&dx, &dx);
        for i in 0..m {
            let a_s: f64 = (0..m).map(|j| -a[i * m + j] * dx[j]).sum();
            let c = (r_new[i] - r[i] - a_s) / ss;
            for j in 0..m {
                a[i * m + j] -= c * dx[j];
            }
        }
        r = r_new;
    }
    Err(ContinuationError::NoConvergence {
        iterations: max_it,
        residual: max_norm(&r[..n]),
    })
}

/// The corrector of a step from `x0` (where `rows = [F_u, F_p]` were computed, if given):
/// Broyden's method for a problem that prefers it
/// ([`ContinuationProblem::prefers_quasi_newton`]), Newton if it fails or otherwise.
/// Returns the point, the iterations and whether they were Broyden's.
#[allow(clippy::too_many_arguments)]
fn correct_from<P: ContinuationProblem + ?Sized>(
    prob: &P,
    guess: &[f64],
    x0: &[f64],
    t: &[f64],
    s: f64,
    set: &Settings,
    rows: Option<&[f64]>,
) -> Result<(Vec<f64>, usize, bool), ContinuationError> {
    if let Some(rows) = rows.filter(|_| prob.prefers_quasi_newton()) {
        if let Ok((x, it)) = correct_broyden(prob, guess, x0, t, s, set, rows) {
            return Ok((x, it, true));
        }
    }
    correct(prob, guess, x0, t, s, set).map(|(x, it)| (x, it, false))
}

/// The fallback of a step whose Broyden iterations from the last point's matrix failed
/// ([`ContinuationProblem::quasi_newton_falls_back`]): Broyden again from the Jacobian at
/// the predictor `guess` (one Jacobian, then residuals), Newton from there if that fails
/// too (its first Jacobian is the same one). Returns the point, the iterations and
/// whether they were Broyden's.
fn broyden_restart<P: ContinuationProblem + ?Sized>(
    prob: &P,
    guess: &[f64],
    x0: &[f64],
    t: &[f64],
    s: f64,
    set: &Settings,
) -> Result<(Vec<f64>, usize, bool), ContinuationError> {
    if let Ok(rows) = jacobian_rows(prob, guess) {
        if let Ok((x, it)) = correct_broyden(prob, guess, x0, t, s, set, &rows) {
            return Ok((x, it, true));
        }
    }
    correct(prob, guess, x0, t, s, set).map(|(x, it)| (x, it, false))
}

/// A converged point with tangent (oriented by `t_prev`) and test values.
fn make_point<P: ContinuationProblem + ?Sized, T: TestFunctions<P> + ?Sized>(
    prob: &P,
    tests: &T,
    x: Vec<f64>,
    t_prev: &[f64],
    ds: f64,
    iterations: usize,
) -> Result<Point, ContinuationError> {
    make_point_rows(prob, tests, x, t_prev, ds, iterations).map(|(pt, _)| pt)
}

/// [`make_point`], also returning the rows `[F_u, F_p]` at the point (for the corrector of
/// the next step).
fn make_point_rows<P: ContinuationProblem + ?Sized, T: TestFunctions<P> + ?Sized>(
    prob: &P,
    tests: &T,
    x: Vec<f64>,
    t_prev: &[f64],
    ds: f64,
    iterations: usize,
) -> Result<(Point, Vec<f64>), ContinuationError> {
    let n = prob.dim();
    let rows = jacobian_rows(prob, &x)?;
    let tangent = tangent_of(&rows, t_prev)?;
    let values = tests.eval(prob, &x[..n], x[n], &tangent)?;
    let pt = Point {
        u: x[..n].to_vec(),
        p: x[n],
        tangent,
        tests: values,
        ds,
        newton_iterations: iterations,
    };
    Ok((pt, rows))
}

fn state(pt: &Point) -> Vec<f64> {
    let mut x = pt.u.clone();
    x.push(pt.p);
    x
}

/// The zero of `g` on the branch between `a` (at `s = 0`) and the point reached with step
/// `s_b` from `a`, with `g(a) = g_a`, `g(b) = g_b` of opposite signs: Illinois regula falsi
/// in `s`, each trial point corrected from `a` on `t_a . (x - x_a) = s`. Returns the point
/// and the final bracket width.
#[allow(clippy::too_many_arguments)]
pub fn locate<P, T, G>(
    prob: &P,
    tests: &T,
    a: &Point,
    s_b: f64,
    g_a: f64,
    g_b: f64,
    g: G,
    set: &Settings,
) -> Result<(Point, f64), ContinuationError>
where
    P: ContinuationProblem + ?Sized,
    T: TestFunctions<P> + ?Sized,
    G: FnMut(&Point) -> f64,
{
    locate_(prob, tests, a, s_b, g_a, g_b, g, set, None, None)
}

/// [`locate`], the corrector starting from the rows `[F_u, F_p]` at `a` if given, each
/// trial's guess on the parabola through `a` (tangent `t_a`) and the bracket's far end
/// `x_b` if given ([`trial_guess`]), else on the tangent.
#[allow(clippy::too_many_arguments)]
fn locate_<P, T, G>(
    prob: &P,
    tests: &T,
    a: &Point,
    s_b: f64,
    g_a: f64,
    g_b: f64,
    mut g: G,
    set: &Settings,
    rows: Option<&[f64]>,
    x_b: Option<&[f64]>,
) -> Result<(Point, f64), ContinuationError>
where
    P: ContinuationProblem + ?Sized,
    T: TestFunctions<P> + ?Sized,
    G: FnMut(&Point) -> f64,
{
    let xa = state(a);
    let (mut lo, mut hi, mut g_lo, mut g_hi) = (0.0, s_b, g_a, g_b);
    let mut side = 0i8;
    let mut best: Option<Point> = None;
    // Whether the last trial stepped past a zero the secant put next to an end failed to
    // cross it (then the next such trial is a bisection).
    let mut nudge_failed = false;
    for _ in 0..100 {
        if (hi - lo).abs() <= set.locate_tol {
            break;
        }
        let mut s = if g_hi != g_lo {
            lo - g_lo * (hi - lo) / (g_hi - g_lo)
        } else {
            0.5 * (lo + hi)
        };
        // Keep the trial strictly inside, away from the ends by a fraction of the bracket.
        let w = hi - lo;
        let (near_lo, near_hi) = ((s - lo) / w < 1e-3, (hi - s) / w < 1e-3);
        let mut nudged = None;
        if !s.is_finite() {
            s = 0.5 * (lo + hi);
        } else if (near_lo || near_hi) && prob.prefers_quasi_newton() && !nudge_failed {
            // The secant puts the zero next to an end (its value there is small): step
            // past that estimate, by twice its distance from the end and at least half the
            // tolerance, so that the bracket closes on the zero in a trial or two instead of
            // bisections from the far end (costly problems only).
            let (e, dir, end) = if near_lo { (lo, w, -1) } else { (hi, -w, 1) };
            let d = (2.0 * (s - e).abs()).max(0.5 * set.locate_tol);
            s = e + dir.signum() * d.min(0.5 * w.abs());
            nudged = Some(end);
        } else if near_lo || near_hi {
            s = 0.5 * (lo + hi);
        }
        let guess = trial_guess(&xa, &a.tangent, x_b, s_b, s);
        let (x, it, _) = correct_from(prob, &guess, &xa, &a.tangent, s, set, rows)?;
        let pt = make_point(prob, tests, x, &a.tangent, 0.0, it)?;
        let gs = g(&pt);
        if gs == 0.0 {
            return Ok((pt, 0.0));
        }
        let moved = if (gs < 0.0) == (g_lo < 0.0) { -1 } else { 1 };
        nudge_failed = nudged == Some(moved);
        if moved == -1 {
            lo = s;
            g_lo = gs;
            if side == -1 {
                g_hi *= 0.5;
            }
            side = -1;
        } else {
            hi = s;
            g_hi = gs;
            if side == 1 {
                g_lo *= 0.5;
            }
            side = 1;
        }
        best = Some(pt);
    }
    let pt = match best {
        Some(p) => p,
        None => {
            let s = 0.5 * (lo + hi);
            let guess = trial_guess(&xa, &a.tangent, x_b, s_b, s);
            let (x, it, _) = correct_from(prob, &guess, &xa, &a.tangent, s, set, rows)?;
            make_point(prob, tests, x, &a.tangent, 0.0, it)?
        }
    };
    Ok((pt, (hi - lo).abs()))
}

/// The guess at `sigma = s` on the step's hyperplanes `t_a . (x - x_a) = sigma`: the
/// parabola `x_a + s t_a + (s / s_b)^2 (x_b - x_a - s_b t_a)` through `x_a` (tangent `t_a`)
/// and the step's end `x_b` (at `sigma = s_b`), error `O(s_b^3)`, for a problem with the
/// curved predictor (its steps outgrow the tangent's guess: at `kappa = 4e4` the full
/// model's curve located its `LO` and `ZH` from the tangent's guess at steps of 0.05 only
/// with failed trials, `located: false`, 2e-3 off); the tangent's `x_a + s t_a` otherwise.
fn trial_guess(xa: &[f64], ta: &[f64], x_b: Option<&[f64]>, s_b: f64, s: f64) -> Vec<f64> {
    let mut guess: Vec<f64> = xa.iter().zip(ta).map(|(x, t)| x + s * t).collect();
    if let Some(xb) = x_b {
        let k = (s / s_b) * (s / s_b);
        for i in 0..guess.len() {
            guess[i] += k * (xb[i] - xa[i] - s_b * ta[i]);
        }
    }
    guess
}

/// The predictor `x_a + ds t_a + c ds^2` of the parabola through `x_prev` with tangent
/// `t_a` at `x_a`, in the coordinate `sigma = t_a . (x - x_a)` (so on the step's
/// hyperplane, `c` normal to `t_a`): its error is `O(ds^3)`, not the tangent's `O(ds^2)`,
/// so the corrector needs fewer iterations. Kept to the tangent's guess unless `x_prev`
/// lies behind at a distance comparable to the step (`0.05 ds <= h`, `ds <= 3 h`).
fn curved_guess(guess: &mut [f64], xa: &[f64], ta: &[f64], x_prev: &[f64], ds: f64) {
    let h = dot(ta, &diff(xa, x_prev));
    if !(h >= 0.05 * ds && ds <= 3.0 * h) {
        return;
    }
    let k = (ds / h) * (ds / h);
    for i in 0..guess.len() {
        guess[i] += k * (x_prev[i] - xa[i] + ta[i] * h);
    }
}

/// Broyden iterations of a step up to which the next step grows (as after 3 of Newton's:
/// a step Newton corrects in 3 iterations takes Broyden about 5 to 8 from the previous
/// point's Jacobian, so the steps grow as they did with Newton).
const BROYDEN_GROW: usize = 8;

/// A crossing found in one step: test index (`None`: the parameter bound), its point.
struct Crossing {
    test: Option<usize>,
    bound: f64,
    point: Point,
    s: f64,
    bracket: f64,
    /// Not located: the point is `b` itself.
    at_b: bool,
}

/// Continue the branch of `prob` from `start` with test functions `tests`.
///
/// Errors only if the start cannot be corrected or its tangent computed; every later failure
/// ends the branch with [`EndReason::StepFailed`].
pub fn continue_branch<P, T>(
    prob: &P,
    tests: &T,
    start: &Start,
    set: &Settings,
) -> Result<Branch, ContinuationError>
where
    P: ContinuationProblem + ?Sized,
    T: TestFunctions<P> + ?Sized,
{
    let n = prob.dim();
    let mut x0 = start.u.clone();
    x0.push(start.p);
    // Correct the start: on the hyperplane normal to a given tangent; else at fixed p,
    // unless the branch is nearly vertical there (|t_p| < 0.1: p would not determine the
    // point), then normal to the guess's null vector.
    let border = match &start.tangent {
        Some(t) => t.clone(),
        None => {
            let t = null_tangent(prob, &x0, set.direction)?;
            if t[n].abs() < 0.1 {
                t
            } else {
                let mut e_p = vec![0.0; n + 1];
                e_p[n] = 1.0;
                e_p
            }
        }
    };
    let (x0, it0) = correct(prob, &x0, &x0, &border, 0.0, set)?;
    let t0 = match &start.tangent {
        Some(t) => {
            let l = norm(t);
            t.iter().map(|v| v / l).collect()
        }
        None => null_tangent(prob, &x0, set.direction)?,
    };
    let values = tests.eval(prob, &x0[..n], x0[n], &t0)?;
    // The rows [F_u, F_p] at the last point, for a quasi-Newton corrector from it.
    let mut rows_a = if prob.prefers_quasi_newton() {
        jacobian_rows(prob, &x0).ok()
    } else {
        None
    };
    let first = Point {
        u: x0[..n].to_vec(),
        p: x0[n],
        tangent: t0,
        tests: values,
        ds: 0.0,
        newton_iterations: it0,
    };
    let mut branch = Branch {
        test_names: tests.names(),
        points: vec![first],
        specials: Vec::new(),
        end: EndReason::MaxPoints,
        settings: *set,
    };
    let mut ds = set.ds.min(set.ds_max);
    while branch.points.len() < set.max_points {
        let a = branch.points.last().unwrap().clone();
        let xa = state(&a);
        let mut guess: Vec<f64> = xa.iter().zip(&a.tangent).map(|(x, t)| x + ds * t).collect();
        if let (true, Some(prev)) = (prob.curved_predictor(), branch.points.iter().rev().nth(1)) {
            curved_guess(&mut guess, &xa, &a.tangent, &state(prev), ds);
        }
        // Broyden alone: where it fails the step is halved (Newton, whose Jacobian per
        // iteration costs a variational orbit, only for the last try above ds_min), or,
        // for a problem that asks for it, Broyden from a fresh Jacobian and then Newton at
        // the same step first ([`ContinuationProblem::quasi_newton_falls_back`]).
        let rows = rows_a.as_deref().filter(|_| ds * 0.5 >= set.ds_min);
        let mut broyden = false;
        let step = match rows {
            Some(r) => correct_broyden(prob, &guess, &xa, &a.tangent, ds, set, r)
                .map(|(x, it)| (x, it, true))
                .or_else(|e| {
                    if prob.quasi_newton_falls_back() {
                        broyden_restart(prob, &guess, &xa, &a.tangent, ds, set)
                    } else {
                        Err(e)
                    }
                }),
            None => correct(prob, &guess, &xa, &a.tangent, ds, set).map(|(x, it)| (x, it, false)),
        }
        .and_then(|(x, it, q)| {
            broyden = q;
            make_point_rows(prob, tests, x, &a.tangent, ds, it)
        });
        let (b, rows_b) = match step {
            Ok((b, rows)) if dot(&a.tangent, &b.tangent) >= set.max_turn.cos() => (b, rows),
            other => {
                if ds * 0.5 < set.ds_min {
                    let reason = match other {
                        Err(e) => e.to_string(),
                        Ok((b, _)) => format!(
                            "the tangent turned by {:.3} rad (more than max_turn {})",
                            dot(&a.tangent, &b.tangent).clamp(-1.0, 1.0).acos(),
                            set.max_turn
                        ),
                    };
                    branch.end = EndReason::StepFailed { ds, reason };
                    return Ok(branch);
                }
                ds *= 0.5;
                continue;
            }
        };
        if let Some(end) = crossings(
            prob,
            tests,
            &mut branch,
            (&a, rows_a.as_deref()),
            &b,
            ds,
            set,
        ) {
            branch.end = end;
            return Ok(branch);
        }
        let it = b.newton_iterations;
        let closes = branch.points.len() > 3 && {
            let x0 = state(&branch.points[0]);
            let d: Vec<f64> = state(&b).iter().zip(&x0).map(|(p, q)| p - q).collect();
            norm(&d) < 0.5 * ds && dot(&b.tangent, &branch.points[0].tangent) > 0.0
        };
        branch.points.push(b);
        if prob.prefers_quasi_newton() {
            rows_a = Some(rows_b);
        }
        if closes {
            branch.end = EndReason::Closed;
            return Ok(branch);
        }
        // Newton's iterations, or Broyden's (one residual each, not a Jacobian: more of
        // them for the same step).
        let (grow, shrink) = if broyden {
            (BROYDEN_GROW, (2 * set.max_newton).saturating_sub(3))
        } else {
            (3, set.max_newton.saturating_sub(2))
        };
        if it <= grow {
            ds = (ds * 1.3).min(set.ds_max);
        } else if it >= shrink {
            ds = (ds * 0.7).max(set.ds_min);
        }
    }
    Ok(branch)
}

/// Locate the sign changes of the tests and the parameter-bound crossings between `a` and
/// `b` (reached with step `ds`), push those before the first terminal one; `Some(end)` if
/// the branch ends there.
fn crossings<P, T>(
    prob: &P,
    tests: &T,
    branch: &mut Branch,
    (a, rows_a): (&Point, Option<&[f64]>),
    b: &Point,
    ds: f64,
    set: &Settings,
) -> Option<EndReason>
where
    P: ContinuationProblem + ?Sized,
    T: TestFunctions<P> + ?Sized,
{
    let mut found: Vec<Crossing> = Vec::new();
    let (ga, gb) = (&a.tests, &b.tests);
    // The parabola's trial guesses for the Newton problems with the curved predictor only
    // (the full model's curves); the shooting problems' trials start from the tangent as
    // before (with the parabola the Fig. 6(a) grazing curve took 83 points, not 76: not
    // measured further, not taken).
    let x_b = (prob.curved_predictor() && !prob.prefers_quasi_newton()).then(|| state(b));
    for k in 0..ga.len().min(gb.len()) {
        if !(ga[k].is_finite() && gb[k].is_finite()) || (ga[k] < 0.0) == (gb[k] < 0.0) {
            continue;
        }
        // A zero that cannot be located (a trial correction failed) is kept at `b`,
        // unlocated, with the whole step as its bracket: reported, never dropped.
        let locator = tests.locating_problem(k, prob);
        let lprob: &P = locator.as_deref().unwrap_or(prob);
        let located = locate_(
            lprob,
            tests,
            a,
            ds,
            ga[k],
            gb[k],
            |q| q.tests[k],
            set,
            rows_a,
            x_b.as_deref(),
        );
        let at_b = located.is_err();
        let (pt, bracket) = located.unwrap_or_else(|_| (b.clone(), ds));
        if tests.confirm(k, lprob, &pt) {
            found.push(Crossing {
                test: Some(k),
                bound: f64::NAN,
                s: dot(&a.tangent, &diff(&state(&pt), &state(a))),
                point: pt,
                bracket,
                at_b,
            });
        }
    }
    for bound in [set.p_min, set.p_max] {
        let (fa, fb) = (a.p - bound, b.p - bound);
        if bound.is_finite() && (fa < 0.0) != (fb < 0.0) && fa != 0.0 {
            if let Ok((pt, bracket)) = locate_(
                prob,
                tests,
                a,
                ds,
                fa,
                fb,
                |q| q.p - bound,
                set,
                rows_a,
                x_b.as_deref(),
            ) {
                found.push(Crossing {
                    test: None,
                    bound,
                    s: dot(&a.tangent, &diff(&state(&pt), &state(a))),
                    point: pt,
                    bracket,
                    at_b: false,
                });
            } else {
                return Some(EndReason::ParameterBound { bound });
            }
        }
    }
    found.sort_by(|x, y| x.s.total_cmp(&y.s));
    // The unlocated zeros kept at `b` itself, labelled on `b` once the caller pushes it
    // (not a second copy of `b` among the points).
    let mut at_b: Vec<SpecialPoint> = Vec::new();
    for c in found {
        let terminal = c.test.is_none_or(|k| tests.ends_at(k, prob, a, &c.point));
        let label = match c.test {
            Some(k) => branch.test_names[k].clone(),
            None => "EP".to_string(),
        };
        let special = SpecialPoint {
            label: label.clone(),
            after: branch.points.len() - 1,
            point: c.point.clone(),
            bracket: c.bracket,
            located: c.bracket <= set.locate_tol,
        };
        if c.at_b && !terminal {
            at_b.push(special);
            continue;
        }
        // (A crossing ordered after one at `b`, which only a tie in `s` allows: the
        // points at `b` go in as points of their own, before it.)
        for mut early in at_b.drain(..) {
            early.after = branch.points.len() - 1;
            branch.points.push(early.point.clone());
            branch.specials.push(early);
        }
        branch.specials.push(special);
        branch.points.push(c.point);
        if terminal {
            return Some(match c.test {
                None => EndReason::ParameterBound { bound: c.bound },
                Some(_) => EndReason::Terminal { label },
            });
        }
    }
    for mut special in at_b {
        special.after = branch.points.len() - 1;
        branch.specials.push(special);
    }
    None
}

fn diff(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `F(u, p) = u^2 + p^2 - 1`: the unit circle, folds in `p` at `u = 0`.
    struct Circle;
    impl ContinuationProblem for Circle {
        fn dim(&self) -> usize {
            1
        }
        fn residual(&self, u: &[f64], p: f64, out: &mut [f64]) -> Result<(), ContinuationError> {
            out[0] = u[0] * u[0] + p * p - 1.0;
            Ok(())
        }
    }

    /// Test functions: `t_p` (fold) and `u - 0.5`.
    struct CircleTests;
    impl TestFunctions<Circle> for CircleTests {
        fn names(&self) -> Vec<String> {
            vec!["LP".into(), "U".into()]
        }
        fn eval(
            &self,
            _: &Circle,
            u: &[f64],
            _: f64,
            t: &[f64],
        ) -> Result<Vec<f64>, ContinuationError> {
            Ok(vec![t[1], u[0] - 0.5])
        }
    }

    /// `F(u, p) = [k (u0^2 + u1 - 1 - p), u1 - u0^3]`: its first row scaled by `k` (as the
    /// full model's contact rows are by `kappa`).
    struct Stiff(f64);
    impl ContinuationProblem for Stiff {
        fn dim(&self) -> usize {
            2
        }
        fn residual(&self, u: &[f64], p: f64, out: &mut [f64]) -> Result<(), ContinuationError> {
            out[0] = self.0 * (u[0] * u[0] + u[1] - 1.0 - p);
            out[1] = u[1] - u[0].powi(3);
            Ok(())
        }
    }

    /// Newton's iterates do not depend on a row scaling (the step solves the same system),
    /// and neither does its stopping rule, which takes the residual at the point its last
    /// step reached: the scaled problem converges in as many iterations as the plain one, to
    /// the same point. (With the residual before the last step, the row scaled by 1e4 took
    /// one more Jacobian: that residual is 1e4 times the plain one.)
    #[test]
    fn newtons_iterations_do_not_depend_on_a_row_scaling() {
        let set = Settings::default();
        // 0.02 off the solution: the last step is 3e-14 (below step_tol), the residual
        // before it 4e-9 in the scaled row (above newton_tol), after it at rounding.
        let (x0, t) = (vec![0.8, 0.5, 0.0], vec![0.0, 0.0, 1.0]);
        let guess = vec![0.7748776662466928, 0.4401597090019468, 0.0];
        let plain = correct(&Stiff(1.0), &guess, &x0, &t, 0.0, &set).unwrap();
        let stiff = correct(&Stiff(1e4), &guess, &x0, &t, 0.0, &set).unwrap();
        assert_eq!(plain.1, stiff.1, "{plain:?} {stiff:?}");
        for (a, b) in plain.0.iter().zip(&stiff.0) {
            assert!((a - b).abs() < 1e-14, "{plain:?} {stiff:?}");
        }
        // The point solves the plain system: u1 = u0^3 and u0^2 + u0^3 = 1 at p = 0.
        let u0 = plain.0[0];
        assert!((u0 * u0 + u0.powi(3) - 1.0).abs() < 1e-12 && plain.1 == 4);
    }

    #[test]
    fn circle_closes_through_both_folds_with_located_points() {
        let set = Settings {
            ds: 0.05,
            ds_max: 0.1,
            ..Settings::default()
        };
        let start = Start {
            u: vec![1.0],
            p: 0.0,
            tangent: None,
        };
        let b = continue_branch(&Circle, &CircleTests, &start, &set).unwrap();
        assert_eq!(b.end, EndReason::Closed, "{:?}", b.end);
        // Every point on the circle to Newton's tolerance (1e-10 on the residual).
        for q in &b.points {
            assert!((q.u[0].hypot(q.p) - 1.0).abs() < 1e-9);
        }
        let folds: Vec<&SpecialPoint> = b.specials.iter().filter(|s| s.label == "LP").collect();
        assert_eq!(folds.len(), 2);
        for f in folds {
            // The folds are p = +-1 exactly; the bracket is 1e-9 in s and p - (+-1) is
            // O(s^2) there, so |p| - 1 is at the residual tolerance.
            assert!((f.point.p.abs() - 1.0).abs() < 1e-9 && f.located, "{f:?}");
        }
        // u = 0.5 at p = +-sqrt(3)/2: crossed twice, located to 1e-9 in s (|dp/ds| < 1).
        let us: Vec<&SpecialPoint> = b.specials.iter().filter(|s| s.label == "U").collect();
        assert_eq!(us.len(), 2);
        for s in us {
            assert!((s.point.p.abs() - 0.75f64.sqrt()).abs() < 2e-9, "{s:?}");
        }
    }

    /// The circle, or (`bent`) `u^2 + p^2 - 1 + (u - 0.5) p`, which agrees with it on
    /// `u = 0.5` only, or (`broken`) a residual that always fails.
    struct Variant {
        bent: bool,
        broken: bool,
    }
    impl ContinuationProblem for Variant {
        fn dim(&self) -> usize {
            1
        }
        fn residual(&self, u: &[f64], p: f64, out: &mut [f64]) -> Result<(), ContinuationError> {
            if self.broken {
                return Err(ContinuationError::Solver("broken".into()));
            }
            let bend = if self.bent { (u[0] - 0.5) * p } else { 0.0 };
            out[0] = u[0] * u[0] + p * p - 1.0 + bend;
            Ok(())
        }
    }

    /// `U` (`u - 0.5`), located on the variant `locator`.
    struct VariantTests(Variant);
    impl TestFunctions<Variant> for VariantTests {
        fn names(&self) -> Vec<String> {
            vec!["U".into()]
        }
        fn eval(
            &self,
            _: &Variant,
            u: &[f64],
            _: f64,
            _: &[f64],
        ) -> Result<Vec<f64>, ContinuationError> {
            Ok(vec![u[0] - 0.5])
        }
        fn locating_problem(&self, _k: usize, _prob: &Variant) -> Option<Box<Variant>> {
            Some(Box::new(Variant { ..self.0 }))
        }
    }

    fn circle_with_locator(locator: Variant) -> Branch {
        let set = Settings {
            ds: 0.05,
            ds_max: 0.1,
            p_max: 0.95,
            ..Settings::default()
        };
        let start = Start {
            u: vec![1.0],
            p: 0.0,
            tangent: None,
        };
        let plain = Variant {
            bent: false,
            broken: false,
        };
        continue_branch(&plain, &VariantTests(locator), &start, &set).unwrap()
    }

    /// A zero is located on the tests' locating problem: on the bent variant, which meets
    /// the circle only on `u = 0.5`, at the circle's own zero `p = sqrt(3)/2`.
    #[test]
    fn a_zero_is_located_on_the_locating_problem() {
        let b = circle_with_locator(Variant {
            bent: true,
            broken: false,
        });
        let s = &b.specials[0];
        assert!(s.label == "U" && s.located, "{:?}", b.specials);
        assert!((s.point.p - 0.75f64.sqrt()).abs() < 2e-9, "{s:?}");
        assert!((s.point.u[0] - 0.5).abs() < 1e-9, "{s:?}");
    }

    /// A zero that cannot be located (every trial of the locating problem fails) is kept at
    /// the step's end `b`, unlocated, and labels `b`: the point is among the branch's points
    /// once, not twice.
    #[test]
    fn an_unlocated_zero_labels_the_steps_end_once() {
        let b = circle_with_locator(Variant {
            bent: false,
            broken: true,
        });
        let s = &b.specials[0];
        assert!(s.label == "U" && !s.located, "{:?}", b.specials);
        assert_eq!(b.points[s.after + 1], s.point);
        assert!(s.point.u[0] < 0.5, "{s:?}");
        for w in b.points.windows(2) {
            assert!(w[0].p < w[1].p, "a point repeated: {} {}", w[0].p, w[1].p);
        }
    }

    #[test]
    fn parameter_bound_ends_with_a_located_endpoint() {
        let set = Settings {
            p_max: 0.3,
            ..Settings::default()
        };
        let start = Start {
            u: vec![1.0],
            p: 0.0,
            tangent: None,
        };
        let b = continue_branch(&Circle, &NoTests, &start, &set).unwrap();
        assert_eq!(b.end, EndReason::ParameterBound { bound: 0.3 });
        let last = b.points.last().unwrap();
        // Located to 1e-9 in s, and |dp/ds| ~ 1 here.
        assert!((last.p - 0.3).abs() < 1e-9 && b.specials[0].label == "EP");
        assert!((last.u[0] - 0.91f64.sqrt()).abs() < 1e-9);
    }

    /// No solution beyond `p = 1` on a branch that does not turn: `F = u^3 - (1 - p)` has
    /// `F_u = 0` at `p = 1` and the corrector fails there.
    struct Cusp;
    impl ContinuationProblem for Cusp {
        fn dim(&self) -> usize {
            1
        }
        fn residual(&self, u: &[f64], p: f64, out: &mut [f64]) -> Result<(), ContinuationError> {
            if p > 1.0 + 1e-3 {
                return Err(ContinuationError::Domain(format!("p = {p} > 1")));
            }
            out[0] = u[0] - (1.0 - p).max(0.0).sqrt();
            Ok(())
        }
    }

    #[test]
    fn a_failing_step_ends_the_branch_with_its_reason() {
        let start = Start {
            u: vec![1.0],
            p: 0.0,
            tangent: None,
        };
        let b = continue_branch(&Cusp, &NoTests, &start, &Settings::default()).unwrap();
        match &b.end {
            EndReason::StepFailed { ds, reason } => {
                assert!(*ds < 2.0 * Settings::default().ds_min && !reason.is_empty())
            }
            e => panic!("{e:?}"),
        }
        assert!(b.points.iter().all(|q| q.p <= 1.0 + 1e-3));
    }

    #[test]
    fn backwards_retraces_forwards() {
        let set = Settings {
            p_min: -0.9,
            p_max: 0.9,
            ..Settings::default()
        };
        let start = Start {
            u: vec![1.0],
            p: -0.5,
            tangent: None,
        };
        let fwd = continue_branch(&Circle, &NoTests, &start, &set).unwrap();
        let last = fwd.points.last().unwrap();
        let back = continue_branch(
            &Circle,
            &NoTests,
            &Start {
                u: last.u.clone(),
                p: last.p,
                tangent: None,
            },
            &Settings {
                direction: -1.0,
                ..set
            },
        )
        .unwrap();
        let end = back.points.last().unwrap();
        // The ends are located to 1e-9 in s on the same curve.
        assert!((end.p + 0.9).abs() < 1e-9 && (end.u[0] - 0.19f64.sqrt()).abs() < 1e-8);
    }
}
