//! A pure-stick backward-whirl cycle solved in the stick subspace (Fig. 9's pure-stick
//! cells, issue 13 item 4).
//!
//! In stick the rolling constraint slaves `gamma' = -(Omega + theta') R/delta` (MODEL.md,
//! the stick mode of [`RigidField`]), so the state is `(psi, theta, theta')` and the drive
//! phase advances at `psi' = (1 + R/delta)(Omega + theta')`. Where `psi' > 0` throughout,
//! `psi` is the independent variable:
//!
//! ```text
//! d theta/d psi = theta'/psi',   d theta'/d psi = theta''/psi',   d tau/d psi = 1/psi'
//! ```
//!
//! and the drive-phase section map `psi = 0 -> 2 pi q` is the flow of this 2-d
//! non-autonomous system over `[0, 2 pi q]`: no section event, no phase condition, no
//! unknown period. A cycle is its fixed point `x0 = (theta, theta')`; Newton solves
//! `x(2 pi q) - x0 = 0` with `M2 = dx(2 pi q)/dx0` from the 2 x 2 variational equations
//! (the Jacobian of the reduced field exact from dual numbers), 7 equations in all against
//! the 20 of the full shooting ([`super::shooting`]). `M2` is the section map's Jacobian,
//! so its eigenvalues are the cycle's non-trivial Floquet multipliers in stick; the full
//! monodromy adds the trivial 1 and the 0 of the direction off the surface `v_rel = 0`
//! (sliding removes it), which are reported as such.
//!
//! The cycle is a pure-stick cycle only if `|mu_needed| < mu_o` over it: the final orbit
//! locates the extrema of `mu_needed` and of `F_n` as events (`d/d psi` through 0, the ends
//! included) and the solve fails where `|mu_needed|` reaches `mu_o` or `psi'` is not
//! positive (the caller then uses the full shooting).

use super::shooting::{mu_rate, BackwardFlow, BackwardInfo, Motion, SolvedCycle};
use crate::continuation::periodic::dual::Dual;
use crate::continuation::periodic::field::RigidField;
use crate::continuation::periodic::floquet::Floquet;
use crate::continuation::periodic::orbit::OrbitOptions;
use crate::continuation::periodic::rigid::CycleParam;
use crate::continuation::ContinuationError;
use crate::ode::{dop853::Dop853, integrate, Direction, Event, OdeSystem, OutputTimes};
use crate::params::Params;
use crate::stability::eigenvalues;
use crate::stick_slip::Mode;
use std::f64::consts::TAU;

/// The stick field in `psi`: state `[theta, theta', tau]`, with the 2 x 2 variational
/// matrix of `(theta, theta')` (row-major, 4 more states) when `variational`.
struct StickInPsi<'a> {
    field: &'a RigidField,
    variational: bool,
}

impl StickInPsi<'_> {
    /// `z = [psi, theta, gamma' (rolling), theta']`.
    fn z4(&self, psi: f64, y: &[f64]) -> [f64; 4] {
        [psi, y[0], self.field.rolling(y[1]), y[1]]
    }
}

impl OdeSystem for StickInPsi<'_> {
    fn dim(&self) -> usize {
        if self.variational {
            7
        } else {
            3
        }
    }
    #[inline]
    fn rhs(&self, psi: f64, y: &[f64], dy: &mut [f64]) {
        if !self.variational {
            let (f, _, _) = self.field.value(Mode::Stick, &self.z4(psi, y));
            dy[0] = f[1] / f[0];
            dy[1] = f[3] / f[0];
            dy[2] = 1.0 / f[0];
            return;
        }
        let z = [
            Dual::<2>::c(psi),
            Dual::var(y[0], 0),
            Dual::c(0.0),
            Dual::var(y[1], 1),
        ];
        let e = self.field.eval(Mode::Stick, &z);
        let g0 = e.f[1] / e.f[0];
        let g1 = e.f[3] / e.f[0];
        dy[0] = g0.v;
        dy[1] = g1.v;
        dy[2] = 1.0 / e.f[0].v;
        let a = [g0.d[0], g0.d[1], g1.d[0], g1.d[1]];
        for i in 0..2 {
            for j in 0..2 {
                dy[3 + i * 2 + j] = a[i * 2] * y[3 + j] + a[i * 2 + 1] * y[5 + j];
            }
        }
    }
}

/// The end of one stick orbit over `psi` in `[0, 2 pi q]`.
struct StickEnd {
    /// `(theta, theta')` at the end.
    x: [f64; 2],
    /// Time taken (the period at a fixed point).
    tau: f64,
    /// `M2`, row-major, when variational.
    m2: Option<[f64; 4]>,
    /// Smallest `F_n` and largest `|mu_needed|` (located), when asked for.
    extrema: Option<(f64, f64)>,
}

/// One orbit from `x0`; `extrema` locates the extrema of `F_n` and `mu_needed`.
fn stick_orbit(
    field: &RigidField,
    x0: [f64; 2],
    turns: usize,
    variational: bool,
    extrema: bool,
    opts: &OrbitOptions,
) -> Result<StickEnd, ContinuationError> {
    let sys = StickInPsi { field, variational };
    let mut y0 = vec![x0[0], x0[1], 0.0];
    if variational {
        y0.extend_from_slice(&[1.0, 0.0, 0.0, 1.0]);
    }
    let p = field.params();
    let psi_rate = (1.0 + p.r_over_delta) * p.omega;
    let mut ode = opts.ode.clone();
    // The orbit's `h_max` in time, as a drive-phase step, at most an eighth of a turn:
    // no two extrema of one quantity in one step (events are never stepped over).
    ode.h_max = (opts.ode.h_max * psi_rate).min(TAU / 8.0);
    if !extrema {
        ode.h_max = f64::INFINITY;
    }
    // psi' must stay positive: a falling psi' ends the orbit (the caller shoots in full).
    let psi_dot = |psi: f64, y: &[f64]| field.value(Mode::Stick, &sys.z4(psi, y)).0[0];
    let fn_rate = |psi: f64, y: &[f64]| {
        let z = sys.z4(psi, y);
        let f = field.value(Mode::Stick, &z).0;
        field.f_n_rate_along(Mode::Stick, &z, &f)
    };
    let mu_ext = |psi: f64, y: &[f64]| mu_rate(field, &sys.z4(psi, y));
    let psi_floor = 1e-3 * psi_rate;
    let mut events = vec![Event::new(
        "psi-rate",
        Direction::Falling,
        move |psi: f64, y: &[f64]| psi_dot(psi, y) - psi_floor,
    )
    .with_action(crate::ode::EventAction::Stop)];
    if extrema {
        events.push(Event::new("f_n-min", Direction::Rising, fn_rate));
        events.push(Event::new("mu-extremum", Direction::Either, mu_ext));
    }
    let t1 = TAU * turns as f64;
    let sol = integrate(
        &mut Dop853::new(),
        &sys,
        0.0,
        &y0,
        t1,
        &ode,
        &OutputTimes::None,
        &events,
    )
    .map_err(|e| ContinuationError::Solver(e.to_string()))?;
    if sol.termination != crate::ode::Termination::Completed {
        return Err(ContinuationError::Domain(
            "the drive phase stops advancing in stick (psi' -> 0)".into(),
        ));
    }
    let y = &sol.y_final;
    if y[2] > opts.max_time {
        return Err(ContinuationError::Domain(format!(
            "the stick period {:.6e} exceeds max_time = {:e}",
            y[2], opts.max_time
        )));
    }
    let ext = extrema.then(|| {
        let vals = |psi: f64, y: &[f64]| {
            let (_, f_n, mu) = field.value(Mode::Stick, &sys.z4(psi, y));
            (f_n, mu.abs())
        };
        let mut all = vec![vals(0.0, &y0), vals(t1, y)];
        all.extend(sol.events.iter().map(|e| vals(e.t, &e.y)));
        all.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &(f, m)| {
            (a.min(f), b.max(m))
        })
    });
    Ok(StickEnd {
        x: [y[0], y[1]],
        tau: y[2],
        m2: variational.then(|| [y[3], y[4], y[5], y[6]]),
        extrema: ext,
    })
}

/// The non-trivial multipliers `M2`'s eigenvalues, with the trivial 1 and the 0 of the
/// direction off the surface, by decreasing modulus as [`crate::continuation::periodic::floquet`] sorts
/// them; the trivial one marked.
fn stick_floquet(m2: &[f64; 4]) -> Floquet {
    let e = eigenvalues(m2, 2);
    let mut v: Vec<(f64, f64)> = e.re.into_iter().zip(e.im).collect();
    v.push((1.0, 0.0));
    v.push((0.0, 0.0));
    v.sort_by(|a, b| {
        b.0.hypot(b.1)
            .total_cmp(&a.0.hypot(a.1))
            .then(b.1.total_cmp(&a.1))
    });
    let trivial = v.iter().position(|&m| m == (1.0, 0.0));
    Floquet {
        multipliers: v,
        trivial,
    }
}

/// The section map's Jacobian in the frame `[psi, theta, gamma', theta']` (row-major
/// `4 x 4`, as [`super::shooting::solve_cycle_at`] gives it): `M2` on `(theta, theta')`,
/// `d gamma' = -(R/delta) d theta'` on the surface, zero `psi` row and column and zero
/// `gamma'` column (the projection onto the surface).
fn section_jacobian_4(m2: &[f64; 4], rd: f64) -> [f64; 16] {
    let mut j = [0.0; 16];
    for (row, (a, b)) in [
        (1, (m2[0], m2[1])),
        (3, (m2[2], m2[3])),
        (2, (-rd * m2[2], -rd * m2[3])),
    ] {
        j[row * 4 + 1] = a;
        j[row * 4 + 3] = b;
    }
    j
}

/// Newton in the stick subspace from the section state `z` (`psi = 0`, its `gamma'`
/// ignored) over `turns` turns: the fixed point of the 2-d section map, then one orbit
/// there for the multipliers, the period and the located extrema. Returns the cycle as
/// [`super::shooting::solve_cycle_at`] does (`u = (z0, T)` with `gamma'` rolling, on the
/// shooting flow with a section point in stick) with the section map's Jacobian.
///
/// Fails (the caller shoots in full) when Newton does not converge in `max_iter` steps,
/// when `psi'` falls to 0, or when the cycle needs `|mu_needed| >= mu_o` somewhere (it is
/// then no pure-stick cycle). `tol` bounds the last Newton step (relative to `1 + |x|`).
pub fn solve_stick_cycle(
    p: &Params,
    z: &[f64; 4],
    turns: usize,
    opts: &OrbitOptions,
    tol: f64,
) -> Result<(SolvedCycle, [f64; 16]), ContinuationError> {
    stick_cycle(p, z, turns, opts, tol, true)
}

/// [`solve_stick_cycle`] for one cell of Fig. 9's map: Newton alone, without the final
/// orbit. The multipliers, the section map's Jacobian and the period are those of the last
/// Newton orbit (at the iterate before the last step, which is below `tol`: they differ
/// from the fixed point's by `O(tol)`), and the extrema of `F_n` and `mu_needed` are not
/// located (`f_n_min` and `mu_ratio_max` are `NaN`): the map's verification by the exact
/// section map ([`crate::dynamics::backward`]) locates stick exit and lift-off itself and
/// keeps the cycle only if that return is wholly in stick.
pub fn solve_stick_cycle_unlocated(
    p: &Params,
    z: &[f64; 4],
    turns: usize,
    opts: &OrbitOptions,
    tol: f64,
) -> Result<(SolvedCycle, [f64; 16]), ContinuationError> {
    stick_cycle(p, z, turns, opts, tol, false)
}

/// [`solve_stick_cycle`] (`locate`: the final orbit) or [`solve_stick_cycle_unlocated`].
fn stick_cycle(
    p: &Params,
    z: &[f64; 4],
    turns: usize,
    opts: &OrbitOptions,
    tol: f64,
    locate: bool,
) -> Result<(SolvedCycle, [f64; 16]), ContinuationError> {
    let field = RigidField::new(*p).map_err(|e| ContinuationError::Domain(e.to_string()))?;
    let turns = turns.max(1);
    let mut x = [z[1], z[3]];
    let mut iterations = 0;
    let mut converged = false;
    // The last Newton orbit's period and `M2` (at the iterate before the last step).
    let mut last: Option<(f64, [f64; 4])> = None;
    // Newton steps, `M2` formed at every iterate: from a map's short transient, 4 orbits
    // of 7 equations against 9-10 for chord steps with `M2` kept while each step is at
    // most a quarter of the one before (Fig. 9's pure-stick cells; the chord's linear
    // rate is too slow for 2 x 2 variational equations to be worth saving).
    // Without the final orbit (the map), the early iterates' orbits are integrated at a
    // tolerance of 1 % of the square of the step before (at most LOOSE_RTOL): a Newton step
    // from `x` is off by `O(|x - x*|^2)` anyway (inexact Newton); only a step from an
    // orbit at `opts`' own tolerance can end the iteration.
    let mut prev_step = f64::INFINITY;
    let mut loose = opts.clone();
    while iterations < MAX_ITER {
        iterations += 1;
        let rtol = if locate {
            opts.ode.rtol
        } else {
            (0.01 * prev_step * prev_step).clamp(opts.ode.rtol, LOOSE_RTOL.max(opts.ode.rtol))
        };
        loose.ode.rtol = rtol;
        loose.ode.atol = opts.ode.atol * (rtol / opts.ode.rtol);
        let exact = rtol == opts.ode.rtol;
        let end = stick_orbit(&field, x, turns, true, false, &loose)?;
        let mm = end.m2.expect("variational");
        last = Some((end.tau, mm));
        let r = [end.x[0] - x[0], end.x[1] - x[1]];
        // (M2 - I) dx = -r
        let (a, b, c, d) = (mm[0] - 1.0, mm[1], mm[2], mm[3] - 1.0);
        let det = a * d - b * c;
        if !(det.abs() > 1e-300) {
            return Err(ContinuationError::Singular);
        }
        let dx = [(-r[0] * d + r[1] * b) / det, (r[0] * c - r[1] * a) / det];
        let ndx = dx[0].hypot(dx[1]);
        if !ndx.is_finite() {
            break;
        }
        x = [x[0] + dx[0], x[1] + dx[1]];
        if exact && ndx <= tol * (1.0 + x[0].hypot(x[1])) {
            converged = true;
            break;
        }
        prev_step = ndx / (1.0 + x[0].hypot(x[1]));
    }
    if !converged {
        return Err(ContinuationError::NoConvergence {
            iterations,
            residual: f64::NAN,
        });
    }
    let (tau, m2, f_n_min, mu_ratio_max) = if locate {
        let end = stick_orbit(&field, x, turns, true, true, opts)?;
        let (f_n_min, mu_max) = end.extrema.expect("extrema");
        let mu_ratio_max = mu_max / p.mu_o();
        if !(mu_ratio_max < 1.0) {
            return Err(ContinuationError::Domain(format!(
                "the stick cycle needs |mu_needed| = {mu_ratio_max:.6} mu_o: not pure stick"
            )));
        }
        (end.tau, end.m2.expect("variational"), f_n_min, mu_ratio_max)
    } else {
        let (tau, m2) = last.expect("a Newton orbit");
        (tau, m2, f64::NAN, f64::NAN)
    };
    let mut flow = BackwardFlow::new(*p, CycleParam::Omega, turns, true);
    flow.opts = opts.clone();
    let u = vec![0.0, x[0], field.rolling(x[1]), x[1], tau];
    let info = BackwardInfo {
        period: tau,
        turns,
        motion: Motion::PureStick,
        stick_fraction: 1.0,
        f_n_min,
        mu_ratio_max,
        modes: vec![Mode::Stick],
        switch_times: vec![],
        floquet: stick_floquet(&m2),
    };
    let jac = section_jacobian_4(&m2, p.r_over_delta);
    Ok((
        SolvedCycle {
            flow,
            u,
            info,
            iterations,
        },
        jac,
    ))
}

/// Newton steps before the stick solve gives up.
const MAX_ITER: usize = 24;

/// The loosest relative tolerance of an early Newton orbit of
/// [`solve_stick_cycle_unlocated`].
const LOOSE_RTOL: f64 = 1e-5;
