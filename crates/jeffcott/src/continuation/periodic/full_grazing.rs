//! A full-model cycle branch across the grazing of one of its orbit's radius extrema: a
//! brief contact whose peak sinks to `rho = 1` (the contact interval vanishes), or a free
//! flight whose top rises to it (a new contact is born).
//!
//! The branch's own `GR` test ([`super::branch::CycleTests`]) is the orbit's smallest
//! `F_n`: it sees the first lift-off of a cycle in full contact. A partial-rub cycle has
//! other extrema of the radius, and one of them can reach `rho = 1` while the smallest
//! stays below it. On the side where that extremum is in contact (height `h = rho_e - 1 >
//! 0`), the contact lasts about `sqrt(h)` and the shooting map's derivative changes like
//! `kappa sqrt(h)` (module [`super::full`]); the engine's `dF/dp`, a central difference of
//! step `eps^(1/3) |p|`, spans both sides there, and its corrector fails a few `1e-7`
//! from the grazing (the compliant stator's branch at `mu_o = 0.1`, `Omega = 2.91494`: a
//! contact peak of `9e-8`, `kappa h^(1/2)` = 3). On the other side the extremum is in free
//! flight (a minimum: in contact) and the map is smooth. So the grazing is located:
//!
//! 1. the extremum nearest `rho = 1` of a cycle next to it, followed by its time along
//!    the orbit; its smooth side is the sign of `rho''` there ([`smooth_side`]);
//! 2. Newton on the bordered system `F(u, p) = 0, h(u, p) = 0` (the shooting residual and
//!    the extremum's height; `dh/d(u, p)` by forward differences, `h` being smooth on
//!    both sides to `O(kappa h^(3/2))`: the contact does not act on its own peak; `dF/dp`
//!    one-sided towards the smooth side).
//!
//! [`cross_grazing`] does it where a piece's step failed (the extremum within `kappa |h|
//! <=` [`JUMP_REACH`] of the last cycle), with the tangent there (the null vector of `[F_u
//! F_p]`, the map being `C^1`) oriented so that `h` changes sign: the branch goes on into
//! the side it had not reached. [`grazing_between`] does it between two points of a
//! branch whose orbits cross `rho = 1` a different number of times: a grazing the engine
//! stepped over, located and labelled (module [`super::full`]'s `continue_full` also
//! recognises a step over a grazing after which the engine turned back towards it).
//!
//! Written here because no continuation package handles a grazing of a piecewise-smooth
//! continuous flow (AUTO, MatCont, COCO's `po` toolbox assume a smooth map; COCO's hybrid
//! toolbox needs the event sequence fixed by hand, which is what changes here).

use super::full::{FullCycles, FullOrbitEnd};
use super::shooting::{newton_fixed_p, Shooting};
use crate::continuation::arclength::Point;
use crate::continuation::{ContinuationError, ContinuationProblem};
use crate::stability::solve_dense;

/// How close to `rho = 1` a radius extremum of a piece's last cycle must be, as the
/// contact force `kappa |rho_e - 1|` (in the model's force units), for the piece's failed
/// step to be taken for a grazing.
pub const JUMP_REACH: f64 = 0.1;

/// Newton iterations for the grazing cycle (its convergence can be linear: 17 at a rate
/// of 0.3 for one grazing of the compliant stator's branch at `kappa = 2e4`).
const MAX_ITER: usize = 40;

/// A located grazing of a radius extremum and the branch's way across it.
#[derive(Clone, Debug, PartialEq)]
pub struct GrazingCrossing {
    /// `(z0, T)` of the grazing cycle.
    pub u: Vec<f64>,
    /// Its parameter.
    pub p: f64,
    /// The unit tangent `(du/ds, dp/ds)` there, into the side the branch had not reached.
    pub tangent: Vec<f64>,
    /// The time of the grazing extremum along the orbit.
    pub t_extremum: f64,
    /// `rho_e - 1` of that extremum at the last cycle before it.
    pub height_before: f64,
}

/// The radius extremum of `end` (a cycle of period `t`) nearest in time to `t_ref`, or
/// with `t_ref = None` the one nearest `rho = 1`, among [`interior`]'s. Returns `(t_e,
/// rho_e - 1)`.
fn extremum(end: &FullOrbitEnd, t: f64, t_ref: Option<f64>) -> Option<(f64, f64)> {
    let inside = interior(end, t);
    match t_ref {
        Some(r) => inside.min_by(|a, b| (a.0 - r).abs().total_cmp(&(b.0 - r).abs())),
        None => inside.min_by(|a, b| a.1.abs().total_cmp(&b.1.abs())),
    }
}

/// [`FullOrbitEnd::interior_radius_extrema`] of `end` (a cycle of period `t`) as `(t_e,
/// rho_e - 1)`.
fn interior(end: &FullOrbitEnd, t: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
    end.interior_radius_extrema(t)
        .map(|(s, z)| (*s, z[0].hypot(z[1]) - 1.0))
}

/// `h(u, p)`: the height of the extremum followed from `t_ref`, and its time.
fn height(sys: &FullCycles, x: &[f64], t_ref: f64) -> Result<(f64, f64), ContinuationError> {
    let n = x.len() - 1;
    let end = sys.orbit(x[n], &x[..n - 1], x[n - 1], false)?;
    extremum(&end, x[n - 1], Some(t_ref))
        .map(|(t, h)| (h, t))
        .ok_or_else(|| ContinuationError::Solver("the grazing extremum left the orbit".into()))
}

/// The sign of `rho''` at the extremum `z` of the orbit at `p`: `-1` at a maximum of the
/// radius, `+1` at a minimum. It is also the sign of `h` on the extremum's smooth side (a
/// maximum below `rho = 1`, a minimum above it: no brief excursion into the other mode).
fn smooth_side(sys: &FullCycles, p: f64, z: &[f64; 6]) -> Option<f64> {
    let field = sys.field(p).ok()?;
    let (f, _, _) = field.value(z[0].hypot(z[1]) > 1.0, z);
    let curvature = z[3] * z[3] + z[4] * z[4] + z[0] * f[3] + z[1] * f[4];
    Some(curvature.signum())
}

/// Where the piece ending at `last` stopped next to the grazing of one of its orbit's
/// radius extrema: that grazing cycle and the tangent across it (module doc). `None` where
/// no extremum is within [`JUMP_REACH`] or the bordered Newton does not converge.
pub fn cross_grazing(sys: &FullCycles, last: &Point) -> Option<GrazingCrossing> {
    let n = last.u.len();
    let end = sys
        .orbit(last.p, &last.u[..n - 1], last.u[n - 1], false)
        .ok()?;
    let (t_ref, h_before) = extremum(&end, last.u[n - 1], None)?;
    if sys.base.kappa * h_before.abs() > JUMP_REACH {
        return None;
    }
    let z_e = end.radius_extrema.iter().find(|(s, _)| *s == t_ref)?.1;
    let side = smooth_side(sys, last.p, &z_e)?;
    let (x, a, t_ref) = grazing_newton(sys, &last.u, last.p, t_ref, side, f64::INFINITY)?;
    crossing(&x, &a, last, t_ref, h_before)
}

/// The grazing that a branch stepped over between two of its cycles `(u0, p0)` and `(u1,
/// p1)` whose orbits cross `rho = 1` a different number of times: from the one with fewer
/// crossings (where the grazing extremum is on its smooth side), its radius extremum nearest
/// `rho = 1`, provided the other cycle's extremum nearest it in time is on the other side
/// of `rho = 1`; `(u, p, t_e)` of the grazing cycle, by the bordered Newton or, where it
/// does not converge, by bisection ([`narrow`]), if it lies within two of the points'
/// distances of both.
pub fn grazing_between(
    sys: &FullCycles,
    (u0, p0, s0): (&[f64], f64, usize),
    (u1, p1, s1): (&[f64], f64, usize),
) -> Option<(Vec<f64>, f64, f64)> {
    let ((us, ps), (uo, po)) = if s0 < s1 {
        ((u0, p0), (u1, p1))
    } else {
        ((u1, p1), (u0, p0))
    };
    let n = us.len();
    let end = sys.orbit(ps, &us[..n - 1], us[n - 1], false).ok()?;
    let other = sys.orbit(po, &uo[..n - 1], uo[n - 1], false).ok()?;
    // The extremum nearest rho = 1 whose counterpart is on the other side.
    let (t_ref, _) = interior(&end, us[n - 1])
        .filter(|&(t, h)| {
            extremum(&other, uo[n - 1], Some(t)).is_some_and(|(_, h_o)| h * h_o < 0.0)
        })
        .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))?;
    let z_e = end.radius_extrema.iter().find(|(s, _)| *s == t_ref)?.1;
    let side = smooth_side(sys, ps, &z_e)?;
    let step = distance(u0, p0, u1, p1);
    let (x, t_e) = match grazing_newton(sys, us, ps, t_ref, side, step) {
        Some((x, _, t_e)) => (x, t_e),
        None => {
            let ((ua, pa), _) = narrow(sys, (us, ps), (uo, po), s0.min(s1))?;
            let end = sys.orbit(pa, &ua[..n - 1], ua[n - 1], false).ok()?;
            let (t_a, _) = extremum(&end, ua[n - 1], Some(t_ref))?;
            (ua.iter().copied().chain([pa]).collect(), t_a)
        }
    };
    let d = |u: &[f64], p: f64| distance(u, p, &x[..n], x[n]);
    (d(u0, p0).max(d(u1, p1)) <= 2.0 * step).then(|| (x[..n].to_vec(), x[n], t_e))
}

/// `|(u, p) - (v, q)|`.
pub fn distance(u: &[f64], p: f64, v: &[f64], q: f64) -> f64 {
    let du: f64 = u.iter().zip(v).map(|(a, b)| (a - b).powi(2)).sum();
    (du + (p - q).powi(2)).sqrt()
}

/// A cycle `(u, p)`.
type Cycle = (Vec<f64>, f64);

/// Halvings of the parameter interval in [`narrow`] (`2^-34`: 6e-11 of its length).
const NARROWING: usize = 34;

/// Where the bordered Newton from one of two neighbouring cycles does not converge (it can
/// swing between the two sides, at `kappa = 2e4` at two of the compliant stator branch's
/// grazings, and fail again from cycles `3e-7` apart): bisection in `p` between the cycles
/// `a` (crossing `rho = 1` `s_a` times per period) and `b`, each midpoint's cycle solved by
/// Newton at that `p` from the chord between them and put on the side of its crossing
/// count. Returns the last cycles on either side, `2^-34` of the interval apart: the
/// grazing to that, or to what the orbit resolves of `rho` (its rtol 1e-11) over the
/// height's rate in `p`.
fn narrow(
    sys: &FullCycles,
    a: (&[f64], f64),
    b: (&[f64], f64),
    s_a: usize,
) -> Option<(Cycle, Cycle)> {
    let prob = Shooting(sys.clone());
    let n = a.0.len();
    let (mut a, mut b): (Cycle, Cycle) = ((a.0.to_vec(), a.1), (b.0.to_vec(), b.1));
    for _ in 0..NARROWING {
        let mid = 0.5 * (a.1 + b.1);
        let guess: Vec<f64> = a.0.iter().zip(&b.0).map(|(x, y)| 0.5 * (x + y)).collect();
        let (v, _) = newton_fixed_p(&prob, &guess, mid, 1e-11, 20).ok()?;
        let switches = sys
            .orbit(mid, &v[..n - 1], v[n - 1], false)
            .ok()?
            .crossings
            .len();
        if switches == s_a {
            a = (v, mid);
        } else {
            b = (v, mid);
        }
    }
    Some((a, b))
}

/// Newton on `F(u, p) = 0, h(u, p) = 0` from `(u, p)`, `h` the height of the radius
/// extremum followed from time `t_ref`, `side` the sign of `h` on its smooth side
/// ([`smooth_side`]); a Newton step longer than `max_step` is cut to it (the grazing of
/// two neighbouring points lies within their distance; the height can vary slowly along
/// the branch, and a full first step then overshoots into another orbit). Returns the
/// grazing cycle `(u, p)`, the last bordered matrix `[[F_u F_p], [dh/dx]]` (row-major, `n +
/// 1`) and the extremum's time.
///
/// `dF/dp` is a one-sided difference towards the smooth side: the shooting problem's
/// central one spans both sides of the grazing, where the map's second derivative is
/// `kappa / sqrt(h)`, and Newton diverges with it.
fn grazing_newton(
    sys: &FullCycles,
    u: &[f64],
    p: f64,
    mut t_ref: f64,
    side: f64,
    max_step: f64,
) -> Option<(Vec<f64>, Vec<f64>, f64)> {
    let n = u.len();
    let prob = Shooting(sys.clone());
    let m = n + 1;
    let mut x: Vec<f64> = u.iter().copied().chain([p]).collect();
    let (mut f, mut ju) = (vec![0.0; n], vec![0.0; n * n]);
    let mut a = vec![0.0; m * m];
    for _ in 0..MAX_ITER {
        prob.residual(&x[..n], x[n], &mut f).ok()?;
        // `dF/du` only: `dF/dp` is the one-sided difference below.
        prob.jacobian_u(&x[..n], x[n], &mut ju).ok()?;
        // The same orbit as the differences' (the variational one's steps differ).
        let (h, t_e) = height(sys, &x, t_ref).ok()?;
        t_ref = t_e;
        for j in 0..m {
            let e = 1e-7 * x[j].abs().max(1.0);
            let mut y = x.clone();
            y[j] += e;
            a[n * m + j] = (height(sys, &y, t_ref).ok()?.0 - h) / e;
        }
        let e_p = 1e-7 * x[n].abs().max(1.0) * side * a[n * m + n].signum();
        let mut g = vec![0.0; n];
        prob.residual(&x[..n], x[n] + e_p, &mut g).ok()?;
        for i in 0..n {
            a[i * m..i * m + n].copy_from_slice(&ju[i * n..(i + 1) * n]);
            a[i * m + n] = (g[i] - f[i]) / e_p;
        }
        let rhs: Vec<f64> = f.iter().map(|v| -v).chain([-h]).collect();
        let dx = solve_dense(&a, &rhs, m)?;
        let size = dx.iter().map(|d| d * d).sum::<f64>().sqrt();
        let cut = (max_step / size).min(1.0);
        x.iter_mut().zip(&dx).for_each(|(v, d)| *v += cut * d);
        if size <= 1e-11 * (1.0 + x.iter().map(|v| v * v).sum::<f64>().sqrt()) {
            let (_, t_e) = height(sys, &x, t_ref).ok()?;
            return Some((x, a, t_e));
        }
    }
    None
}

/// The crossing at the converged grazing cycle `x`, from the bordered matrix `a` of the
/// last iteration: the tangent solves `[[F_u F_p], [t_last^T]] t = e_(n+1)`, oriented so
/// that `h` moves away from the sign it had at the last point.
fn crossing(
    x: &[f64],
    a: &[f64],
    last: &Point,
    t_ref: f64,
    h_before: f64,
) -> Option<GrazingCrossing> {
    let m = x.len();
    let n = m - 1;
    let mut b = a.to_vec();
    b[n * m..].copy_from_slice(&last.tangent);
    let mut rhs = vec![0.0; m];
    rhs[n] = 1.0;
    let mut t = solve_dense(&b, &rhs, m)?;
    let l = t.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(l.is_finite() && l > 0.0) {
        return None;
    }
    let dh: f64 = (0..m).map(|j| a[n * m + j] * t[j]).sum::<f64>() / l;
    let s = if dh * h_before > 0.0 {
        -1.0 / l
    } else {
        1.0 / l
    };
    t.iter_mut().for_each(|v| *v *= s);
    Some(GrazingCrossing {
        p: x[n],
        u: x[..n].to_vec(),
        tangent: t,
        t_extremum: t_ref,
        height_before: h_before,
    })
}
