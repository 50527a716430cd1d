//! Coexistence seen along the `Omega` columns (issue 18 item 2): each column's Hopf-born
//! cycles continued in `mu_o`, with the period-doubled orbits born at their `PD`s.
//!
//! The row plans ([`super::torsion_continuation`]) continue the cycle of each of a row's
//! Hopf points in `Omega`. Where a Hopf curve runs nearly along the rows (Fig. 6(a),
//! Omega 2 to 4: the lower curve at mu_o 0.010 to 0.013) the rows above it have no Hopf
//! point of their own, and an orbit that exists only above that curve is on no row's
//! branch. One such orbit: at Omega = 2.0556 the lower Hopf point (mu_o = 0.011372) has a
//! cycle that doubles its period at mu_o = 0.011501, and the doubled orbit (period 3.94)
//! is stable and in contact up to its grazing at mu_o = 0.033349 (`jeffcott continue
//! cycles --param mu-o ... --from-branch D --at PD`), while the perturbed equilibrium of
//! the cells it spans lifts off: without the columns those cells had `coexisting_cycle =
//! false` (docs/maps.md, "Coexistence along the columns").
//!
//! Per column (its nodes classified by the row plans, [`RowPlan::nodes`]):
//!
//! 1. a Hopf point is bisected in `mu_o` ([`hopf_boundary`], to 1e-12) between each pair
//!    of neighbouring nodes of which one is `stable` and the other Hopf-unstable;
//! 2. its cycle is continued in `mu_o` (shooting with exact friction and saltation,
//!    `CycleParam::MuO`, the row plans' engine settings and orbit options, `GR` terminal)
//!    over the column's range, at most [`COLUMN_POINTS`] points, from amplitude 0.05
//!    (0.02, 0.005 where that Newton solve fails);
//! 3. the stretches of `mu_o` where it is stable and in contact (runs of such points of a
//!    smooth piece), and those of the period-doubled (and period-4) orbits continued from
//!    its `PD`s ([`doubled_stretches`]: the same code as the rows', so the same tests, the
//!    runs' ends decided at the column's nodes by Newton at the node's own `mu_o`), give
//!    the nodes where a stable cycle in contact coexists.
//!
//! Only `coexisting_cycle` reads them ([`RowPlan::stable_cycle_at`]): no region changes.

use super::torsion::{hopf_boundary, TorsionRegion};
use super::torsion_continuation::{
    doubled_stretches, first_cycle, hopf_point, plan_orbit_options, settings, stable_runs,
    DoubledStretch, RowPlan,
};
use super::MapBase;
use crate::continuation::periodic::branch::continue_cycles;
use crate::continuation::periodic::{CycleParam, RigidCycles};
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};

/// Largest number of points of a column's period-1 branch (a bound on the cost: fewer
/// points only leave fewer `coexisting_cycle = true` cells). Fig. 6(a) at Omega = 2.0556:
/// the first `PD` lies 1.3e-4 in `mu_o` past the Hopf point; 100 points find 740 of the
/// 100 x 100 map's `true` cells where 30 find 694 (docs/maps.md).
pub const COLUMN_POINTS: usize = 30;

/// A node of a column where a cycle continued along the column in `mu_o` is stable and in
/// contact.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ColumnCycle {
    /// The column (the node's `Omega`).
    pub omega: f64,
    /// The column's Hopf point (`mu_o`) the cycle descends from.
    pub hopf_mu_o: f64,
    /// The `PD` (`mu_o`) a doubled orbit was born at; `None` for the period-1 cycle.
    pub pd_mu_o: Option<f64>,
    /// Its period in units of the period-1 cycle's: 1, 2 or 4.
    pub multiple: u32,
}

/// A `mu_o` interval of one column with the cycle it holds.
#[derive(Clone, Copy, Debug)]
struct Run {
    lo: f64,
    hi: f64,
    cycle: ColumnCycle,
}

/// Add to `plans` (one per row of `mu`, each with its nodes' classes over the `Omega`
/// nodes `omega`) the nodes where a cycle continued along the column is stable and in
/// contact ([`RowPlan::column_cycles`]; module doc). Columns in parallel, merged in column
/// order, so the result does not depend on the thread count. Nothing is done without the
/// plans' node classes (the regularised law has no plans).
pub fn column_coexistence(base: &MapBase, omega: &[f64], mu: &[f64], plans: &mut [RowPlan]) {
    column_coexistence_until(base, omega, mu, plans, None);
}

/// [`column_coexistence`], stopped between columns once `cancel` is set: false if it was
/// (the plans are then left without any column's cycles).
pub fn column_coexistence_until(
    base: &MapBase,
    omega: &[f64],
    mu: &[f64],
    plans: &mut [RowPlan],
    cancel: Option<&AtomicBool>,
) -> bool {
    use rayon::prelude::*;
    if plans.len() != mu.len() || plans.iter().any(|p| p.nodes.len() != omega.len()) {
        return true;
    }
    let cancelled = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    let found: Option<Vec<Vec<(usize, ColumnCycle)>>> = omega
        .par_iter()
        .enumerate()
        .map(|(i, &w)| (!cancelled()).then(|| column(base, i, w, mu, plans)))
        .collect();
    let Some(found) = found.filter(|_| !cancelled()) else {
        return false;
    };
    for (j, c) in found.into_iter().flatten() {
        plans[j].column_cycles.push(c);
    }
    true
}

/// The column `omega` (index `i` of the plans' nodes): `(row, cycle)` for each of its
/// nodes where a continued cycle is stable and in contact. Only a column with a node that
/// can lift off (Hopf-unstable, not decided `hopf-cycle` by its row's rule C) is
/// continued, over the whole column.
fn column(
    base: &MapBase,
    i: usize,
    omega: f64,
    mu: &[f64],
    plans: &[RowPlan],
) -> Vec<(usize, ColumnCycle)> {
    let region = |j: usize| plans[j].nodes[i].region;
    let n = mu.len();
    // The nodes that can lift off: Hopf-unstable and not decided `hopf-cycle` by a rule
    // C stretch of the row (rule C needs the one unstable pair; a cell without it is
    // simulated).
    let candidate = |j: usize| {
        let c = plans[j].nodes[i];
        c.region == TorsionRegion::Hopf && !(c.one_pair && plans[j].decides(omega).is_some())
    };
    if !(0..n).any(candidate) {
        return Vec::new();
    }
    let range = (mu[0].min(mu[n - 1]), mu[0].max(mu[n - 1]));
    let mut runs: Vec<Run> = Vec::new();
    let mut known: Vec<DoubledStretch> = Vec::new();
    for k in 1..n {
        let dir = match (region(k - 1), region(k)) {
            (TorsionRegion::Stable, TorsionRegion::Hopf) => 1.0,
            (TorsionRegion::Hopf, TorsionRegion::Stable) => -1.0,
            _ => continue,
        };
        let Some(mh) = hopf_boundary(base, omega, mu[k - 1], mu[k], 1e-12) else {
            continue;
        };
        runs.extend(hopf_runs(base, omega, mh, dir, range, mu, &mut known));
    }
    (0..n)
        .filter_map(|j| {
            runs.iter()
                .find(|r| mu[j] >= r.lo && mu[j] <= r.hi)
                .map(|r| (j, r.cycle))
        })
        .collect()
}

/// The stable-in-contact runs of the cycle of the column's Hopf point `mh` (unstable side
/// `dir`) and of its doubled orbits (those born at a `PD` already in `known` skipped; the
/// new ones added to it).
fn hopf_runs(
    base: &MapBase,
    omega: f64,
    mh: f64,
    dir: f64,
    range: (f64, f64),
    mu: &[f64],
    known: &mut Vec<DoubledStretch>,
) -> Vec<Run> {
    let sys = RigidCycles {
        base: base.at(omega, mh),
        param: CycleParam::MuO,
        opts: plan_orbit_options(),
    };
    let Some(start) = hopf_point(base, &sys, (omega, mh))
        .ok()
        .and_then(|hp| first_cycle(&sys, &hp))
    else {
        return Vec::new();
    };
    let mut set = settings(range.0, range.1, dir);
    set.max_points = COLUMN_POINTS;
    let Ok(b) = continue_cycles(&sys, &start, &set) else {
        return Vec::new();
    };
    let cycle = |pd_mu_o, multiple| ColumnCycle {
        omega,
        hopf_mu_o: mh,
        pd_mu_o,
        multiple,
    };
    let mut runs: Vec<Run> = stable_runs(&b, mh)
        .into_iter()
        .map(|(s, _)| Run {
            lo: s.lo,
            hi: s.hi,
            cycle: cycle(None, 1),
        })
        .collect();
    let doubled = doubled_stretches(&sys, &b, range, mu, mh, known);
    runs.extend(doubled.iter().map(|d| Run {
        lo: d.stretch.lo,
        hi: d.stretch.hi,
        cycle: cycle(Some(d.pd_omega), d.multiple),
    }));
    known.extend(doubled);
    runs
}
