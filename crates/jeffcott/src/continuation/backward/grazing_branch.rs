//! The one-parameter branch through a grazing-sliding point (`GS`, [`super::grazing`]):
//! where the stick-slip cycle's stick interval vanishes, its shooting map is not smooth
//! (the stick time grows as the square root of the distance to `GS`) and the engine's step
//! fails with the stick fraction falling towards 0. The branch then
//!
//! 1. locates `GS` on the slip cycle: the defining system [`GrazingProblem`] (`min s v_rel =
//!    0`) at the branch's other parameter fixed, by Newton for `(z0, T, p)` from the last
//!    point; that row (label `GS`) is the grazing slip cycle (motion `slip`, stick fraction
//!    0, its own multipliers);
//! 2. finds the side on which the slip cycle is admissible (`min s v_rel > 0`: an orbit of
//!    the Filippov system) by Newton on the slip field stepped by [`GS_STEPS`] either way,
//!    and goes on there with a new piece on the ordinary shooting flow (section point in
//!    slip), in that direction. Where the stick-slip cycle and the admissible slip cycle lie
//!    on the same side of `GS` (a non-smooth fold) the branch turns back at `GS`; where on
//!    opposite sides (persistence) it goes on the same way.
//!
//! A stick-slip point next to a slip point inside one piece (the engine stepped across a
//! grazing it could pass: persistence) gets its `GS` row by the same Newton, inserted
//! between them ([`insert_gs_rows`]).

use super::branch::{BackwardBranch, BackwardPoint};
use super::grazing::{grazing_info, GrazingProblem, SlipCycles};
use super::grazing_curve::slip_mode;
use super::shooting::{BackwardFlow, BackwardInfo, Motion};
use crate::continuation::periodic::orbit::OrbitOptions;
use crate::continuation::periodic::rigid::CycleParam;
use crate::continuation::periodic::shooting::{newton_fixed_p, Shooting};
use crate::continuation::problem::SwapLast;
use crate::params::Params;

/// A failed step with the last point's stick fraction below this and falling is taken to
/// be at a grazing-sliding point (as the lift-off curve's `GS` end).
pub const STICK_VANISHES: f64 = 0.02;

/// Parameter steps tried, smallest first, from `GS` onto the admissible slip cycle.
pub const GS_STEPS: [f64; 4] = [1e-4, 1e-3, 1e-2, 3e-2];

/// Newton tolerance at fixed parameter.
const TOL: f64 = 1e-10;

/// The grazing system with the branch's parameters.
fn grazing_problem(base: &Params, turns: usize, mode: crate::stick_slip::Mode) -> GrazingProblem {
    GrazingProblem {
        base: *base,
        turns,
        mode,
        opts: OrbitOptions::default(),
    }
}

/// `GS` from the cycle `u = (z0, T)` at `p`: the grazing slip cycle's `(z0, T)` and
/// parameter (Newton on [`GrazingProblem`] with the branch's other parameter fixed).
pub fn locate_gs(
    base: &Params,
    param: CycleParam,
    turns: usize,
    mode: crate::stick_slip::Mode,
    u: &[f64],
    p: f64,
) -> Option<(Vec<f64>, f64)> {
    let prm = param.set(base, p);
    let g = grazing_problem(&prm, turns, mode);
    let mut v = u[..5].to_vec();
    match param {
        CycleParam::Omega => {
            v.push(p);
            let (v, _) = newton_fixed_p(&SwapLast(&g), &v, prm.mu_o(), TOL, 12).ok()?;
            Some((v[..5].to_vec(), v[5]))
        }
        CycleParam::MuO => {
            v.push(p);
            let (v, _) = newton_fixed_p(&g, &v, prm.omega, TOL, 12).ok()?;
            Some((v[..5].to_vec(), v[5]))
        }
    }
}

/// The `GS` row: the grazing slip cycle's numbers (motion `slip`, stick fraction 0, its
/// multipliers).
fn gs_point(
    base: &Params,
    param: CycleParam,
    turns: usize,
    mode: crate::stick_slip::Mode,
    u: &[f64],
    p: f64,
) -> Option<BackwardPoint> {
    let sc = slip_cycles(base, param, turns, mode);
    let gi = grazing_info(&sc, u, p).ok()?;
    Some(BackwardPoint {
        p,
        u: u.to_vec(),
        label: "GS".into(),
        stick_start: false,
        info: BackwardInfo {
            period: u[4],
            turns,
            motion: Motion::Slip,
            stick_fraction: 0.0,
            f_n_min: gi.f_n_min,
            mu_ratio_max: f64::NAN,
            modes: vec![mode],
            switch_times: Vec::new(),
            floquet: gi.floquet,
        },
    })
}

fn slip_cycles(
    base: &Params,
    param: CycleParam,
    turns: usize,
    mode: crate::stick_slip::Mode,
) -> SlipCycles {
    SlipCycles {
        base: *base,
        param,
        opts: OrbitOptions::default(),
        turns,
        mode,
    }
}

/// Whether the failed step after `points` is at a grazing-sliding point: the last point is
/// stick-slip with a stick fraction below [`STICK_VANISHES`] and smaller than at the point
/// before.
pub fn at_grazing(points: &[BackwardPoint]) -> bool {
    let n = points.len();
    if n < 2 {
        return false;
    }
    let (a, b) = (&points[n - 1].info, &points[n - 2].info);
    a.motion == Motion::StickSlip
        && a.stick_fraction < STICK_VANISHES
        && a.stick_fraction < b.stick_fraction
}

/// Through `GS` after a failed step (module doc): the `GS` row, and the new piece's flow,
/// start `(u, p)` and direction (`+-1` in the parameter). `bounds` are the branch's
/// parameter bounds.
pub fn through_gs(
    base: &Params,
    param: CycleParam,
    turns: usize,
    last: &BackwardPoint,
    bounds: (f64, f64),
) -> Option<(BackwardPoint, BackwardFlow, Vec<f64>, f64, f64)> {
    let mode = slip_mode(&last.info.modes)?;
    let (ug, pg) = locate_gs(base, param, turns, mode, &last.u, last.p)?;
    let gs = gs_point(base, param, turns, mode, &ug, pg)?;
    let sc = slip_cycles(base, param, turns, mode);
    for dp in GS_STEPS {
        for side in [1.0, -1.0] {
            let p = pg + side * dp * pg.abs().max(1e-2);
            if p < bounds.0 || p > bounds.1 {
                continue;
            }
            let Ok((u, _)) = newton_fixed_p(&Shooting(sc.clone()), &ug, p, TOL, 12) else {
                continue;
            };
            if !grazing_info(&sc, &u, p).is_ok_and(|i| i.v_rel_min > 0.0) {
                continue;
            }
            let flow = BackwardFlow::new(*base, param, turns, false);
            let Ok((u1, _)) = newton_fixed_p(&Shooting(flow.clone()), &u, p, TOL, 12) else {
                continue;
            };
            let motion = super::shooting::cycle_info(&flow, &u1, p).map(|i| i.motion);
            if motion.is_ok_and(|m| m == Motion::Slip) {
                return Some((gs, flow, u1, p, side));
            }
        }
    }
    // GS located, no admissible slip cycle next to it: the row alone.
    Some((
        gs,
        BackwardFlow::new(*base, param, turns, false),
        Vec::new(),
        f64::NAN,
        0.0,
    ))
}

/// `GS` rows between consecutive stick-slip and slip points of `b` (an engine step across
/// a grazing it could pass), located by [`locate_gs`] from the slip point; the pieces'
/// indices shifted.
pub fn insert_gs_rows(b: &mut BackwardBranch) {
    let mut k = 1;
    while k < b.points.len() {
        let (a, c) = (&b.points[k - 1], &b.points[k]);
        let kinds = (a.info.motion, c.info.motion);
        let pair = matches!(
            kinds,
            (Motion::StickSlip, Motion::Slip) | (Motion::Slip, Motion::StickSlip)
        );
        if !pair || a.label == "GS" || c.label == "GS" {
            k += 1;
            continue;
        }
        let (ss, sl) = if a.info.motion == Motion::Slip {
            (c, a)
        } else {
            (a, c)
        };
        let found = slip_mode(&ss.info.modes).and_then(|mode| {
            let (ug, pg) = locate_gs(&b.base, b.param, b.turns, mode, &sl.u, sl.p)?;
            let (lo, hi) = (a.p.min(c.p), a.p.max(c.p));
            let w = 1e-6 * (1.0 + hi.abs());
            (pg >= lo - w && pg <= hi + w)
                .then(|| gs_point(&b.base, b.param, b.turns, mode, &ug, pg))
                .flatten()
        });
        if let Some(q) = found {
            b.points.insert(k, q);
            for i in b.pieces.iter_mut().filter(|i| **i >= k) {
                *i += 1;
            }
            k += 2;
        } else {
            k += 1;
        }
    }
}
