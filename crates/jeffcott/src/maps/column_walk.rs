//! Rules C and L carried from the cells a row plan decides to the cells of the rows above
//! and below, at the column's fixed `Omega`: the column walk (issue 18, item 1: "from
//! two-parameter" continuation where it is rigorous).
//!
//! The row plans ([`super::torsion_continuation`]) decide a Hopf-unstable cell where its
//! row's cycle branch, continued from a supercritical Hopf point of that row, is stable
//! (rule C: and in contact; rule L: past grazing). The argument of both rules is about a
//! path in parameter space, not about rows: at the Hopf point the equilibrium's 2-D
//! unstable manifold is a disk bounded by the small attracting cycle, and the disk and its
//! bounding cycle are continued together as long as the equilibrium keeps exactly one
//! unstable complex pair and the cycle stays attracting. A path in `mu_o` that starts at a
//! decided cell and continues that cell's cycle under the same conditions carries the same
//! picture. It reaches cells whose own row has no supercritical Hopf point: Fig. 6(a)
//! below `mu_o` of about 0.29, where the rows' Hopf points are subcritical and the stable
//! cycle of the green region is the one born on the supercritical part of the Hopf curve
//! above, come round a fold of cycles.
//!
//! **The walk** ([`column_walks`]): in each column, from each cell its row plan decides
//! (the seed) whose neighbour in `mu_o` is an undecided one-pair cell, the seed's cycle is
//! solved at the node from its row's branch points (Newton at the node's `Omega` from the
//! chord of the two points around it, as `reach_nodes` does), and then node by node in
//! `mu_o`: predicted by the cubic through the last four nodes (fewer after the seed or a
//! kink; the first step: the seed's cycle), solved by Newton at the node's own parameters
//! (the same shooting, tolerance 1e-9, 12 iterations), and kept when
//!
//! - Newton converged, and the solution lies within the last step's length of its
//!   prediction (the first step: within 5 % of the seed's norm), so it is the same cycle
//!   and not another one;
//! - all its non-trivial Floquet multipliers (saltation included) are inside the unit
//!   circle;
//! - the node's cell is Hopf-unstable with exactly one unstable complex pair of its
//!   primary root (the walk's run of one-pair cells), and no row plan decides it (the walk
//!   ends at a decided cell).
//!
//! The first node that fails a condition ends the walk. Where a node's cycle has another
//! number of mode switches per period than the last node's, a kink of the exact-friction
//! branch lies between them (the orbit starts or stops touching `v_rel = 0`, and the
//! branch's derivative jumps): the predictor starts afresh from the node (the next step
//! is a first step). The node itself is decided by its own cycle, as the row plans'
//! `reach_nodes` decides a node by the cycle solved there (the row plans leave a kink's
//! jumped interval out because the engine computes no cycle inside it; the walk has one
//! at every node). A kept node's cell is decided by its cycle's smallest `F_n` against
//! the equilibrium's, with rules C and L's margin
//! ([`GRAZING_MARGIN`]): `hopf-cycle` at or above `+margin`, `hopf-lift-off` below
//! `-margin` (rule L's reason: the orbit converges to the attracting cycle, which has
//! `F_n < 0` on part of it), and left to simulation in between (the walk goes on through
//! that band, as rule L's branch goes on through `GR`). A kept node whose cycle is in
//! contact is also a stretch of `stable_cycles` (for `coexisting_cycle`).
//!
//! The caveat is the row rules' own: the picture is exact near the Hopf point and further
//! along it is its continuation, which the agreement tests
//! (`tests/torsion_continuation.rs`) check against simulation in every decided cell. A
//! special point between two nodes that is undone before the next (two multiplier
//! crossings within one `mu_o` step) would not be seen.
//!
//! Columns are walked in parallel; each depends on its column and the row plans only, and
//! the decisions are merged into the plans in column order, so the plans are the same for
//! any thread count.

use super::torsion_continuation::{RowPlan, Stretch, GRAZING_MARGIN};
use super::MapBase;
use crate::continuation::periodic::{
    cycle_info_of, CycleInfo, CycleParam, OrbitOptions, RigidCycles,
};
use crate::stability::solve_dense;

/// A row plan's cycle branch as the walk needs it: its points `(Omega, u)` in order from
/// the Hopf point and the indices of the points that start a new smooth piece.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlanBranch {
    /// The Hopf point of the row the branch starts at.
    pub hopf_omega: f64,
    /// Points `(Omega, (z0, T))`.
    pub points: Vec<(f64, Vec<f64>)>,
    /// Indices into `points` of the first point of each piece after the first.
    pub kinks: Vec<usize>,
}

/// Newton tolerance of a node's cycle: the row plans' (`reach_nodes`).
const NEWTON_TOL: f64 = 1e-9;

/// Largest Newton iterations at a node.
const NEWTON_ITER: usize = 12;

/// Bound on the first step's distance from the seed's cycle, relative to its norm.
const FIRST_STEP: f64 = 0.05;

/// How a row plan decides a cell, and on which branch.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Rule {
    C(f64),
    L(f64),
}

/// One cell of a column: whether it has one unstable pair, its equilibrium's `F_n`, and
/// its row plan's decision.
#[derive(Clone, Copy, Debug)]
struct Cell {
    one_pair: bool,
    f_n_eq: f64,
    rule: Option<Rule>,
}

/// What a walk found at one node.
#[derive(Clone, Debug, PartialEq)]
struct Found {
    row: usize,
    /// `Some(true)`: hopf-cycle; `Some(false)`: hopf-lift-off; `None`: in the margin band.
    cycle: Option<bool>,
    /// Whether the node's cycle is in contact (`F_n > 0`): a stable cycle for
    /// `coexisting_cycle`.
    in_contact: bool,
    hopf_omega: f64,
    /// The node's cycle `(z0, T)`.
    u: Vec<f64>,
}

/// The orbit options of the walk's cycles: those of the row plans.
fn orbits() -> OrbitOptions {
    super::torsion_continuation::plan_orbit_options()
}

/// The rigid model's cycles at the cell `(omega, mu_o)`, solved at `p = omega`.
fn system(base: &MapBase, omega: f64, mu_o: f64) -> RigidCycles {
    RigidCycles {
        base: base.at(omega, mu_o),
        param: CycleParam::Omega,
        opts: orbits(),
    }
}

fn dist(x: &[f64], y: &[f64]) -> f64 {
    x.iter()
        .zip(y)
        .map(|(p, q)| (p - q) * (p - q))
        .sum::<f64>()
        .sqrt()
}

/// The cycle at `(omega, mu_o)` by Newton from `u0`, with its numbers; `None` if Newton
/// fails or lands farther than `bound` from `u0`.
///
/// Newton on the shooting equations `phi_T(z0) - z0 = 0`, `gamma'(0) = Omega` at fixed
/// parameters, each iteration one variational orbit, which gives the residual and the
/// Jacobian `[[M - I, f(z(T))], [e_3^T, 0]]` together (the continuation's
/// [`crate::continuation::periodic::newton_fixed_p`] also differentiates in the
/// parameter, two orbits more per iteration, which a fixed-parameter solve does not
/// need). Converged when the step is
/// below `1e-9 (1 + |u|)`; the numbers reported (multipliers, smallest `F_n`, switches)
/// are those of the last orbit, at the iterate before that step. An iterate farther than
/// `2 bound` from `u0` ends the solve at once: it is not going to the solution sought, and
/// it may be a state far off in stiff contact (Fig. 8 at 100 x 100: 13 such orbits ran
/// into the integrator's million-step limit, 5 to 9 s each, before this bound; none after).
fn solve(
    base: &MapBase,
    omega: f64,
    mu_o: f64,
    u0: &[f64],
    bound: f64,
) -> Option<(Vec<f64>, CycleInfo)> {
    let sys = system(base, omega, mu_o);
    let mut u = u0.to_vec();
    for _ in 0..NEWTON_ITER {
        if !(u[4] > 0.0 && u[4].is_finite()) {
            return None;
        }
        let end = sys.orbit(omega, &u[..4], u[4], true).ok()?;
        let m = end.phi?;
        let (mut a, mut r) = ([0.0; 25], [0.0; 5]);
        for i in 0..4 {
            for j in 0..4 {
                a[i * 5 + j] = m[i * 4 + j] - if i == j { 1.0 } else { 0.0 };
            }
            a[i * 5 + 4] = end.f[i];
            r[i] = u[i] - end.z[i];
        }
        // The phase condition's row: its gradient is e_3 (column 2).
        a[4 * 5 + 2] = 1.0;
        r[4] = omega - u[2];
        let du = solve_dense(&a, &r, 5)?;
        let norm_u = u.iter().map(|x| x * x).sum::<f64>().sqrt();
        let norm_du = du.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !norm_du.is_finite() {
            return None;
        }
        for (x, d) in u.iter_mut().zip(&du) {
            *x += d;
        }
        // The solution must lie within `bound` of `u0`: an iterate twice as far is not
        // going there (and may be a state far off, in stiff contact, costing a million
        // steps to integrate).
        let off = dist(&u, u0);
        if !(off <= 2.0 * bound) {
            return None;
        }
        if norm_du <= NEWTON_TOL * (1.0 + norm_u) {
            if !(off <= bound) {
                return None;
            }
            return Some((u.clone(), cycle_info_of(&end, u[4] - du[4])));
        }
    }
    None
}

/// The cycle of the branch `b` at the node `omega` of the row `mu_o`: Newton from the chord
/// of the first pair of consecutive points of one smooth piece around `omega` whose solved
/// cycle is stable and passes `ok` (the decision class of the seed).
fn seed_cycle(
    base: &MapBase,
    b: &PlanBranch,
    omega: f64,
    mu_o: f64,
    ok: &dyn Fn(&CycleInfo) -> bool,
) -> Option<(Vec<f64>, CycleInfo)> {
    for k in 1..b.points.len() {
        if b.kinks.contains(&k) {
            continue;
        }
        let ((a, ua), (c, uc)) = (&b.points[k - 1], &b.points[k]);
        if (omega - a) * (c - omega) < 0.0 || a == c {
            continue;
        }
        let s = (omega - a) / (c - a);
        let u0: Vec<f64> = ua.iter().zip(uc).map(|(x, y)| x + s * (y - x)).collect();
        if let Some((u, info)) = solve(base, omega, mu_o, &u0, dist(ua, uc)) {
            if info.floquet.n_unstable() == 0 && ok(&info) {
                return Some((u, info));
            }
        }
    }
    None
}

/// Nodes the predictor extrapolates from: a cubic through the last four.
const PREDICTOR_POINTS: usize = 4;

/// The cycle at `x` extrapolated from the nodes `hist` (`(mu_o, u)`, at least one) by the
/// Lagrange polynomial through them. The nodes' cycles are Newton solutions whose last
/// step was below the tolerance, so they are accurate to about its square, and the
/// extrapolation's error is the polynomial's: `O(h^4)` in the node spacing `h` with four
/// nodes, against `O(h^2)` for the secant: Fig. 6(a)'s walks at 400 x 400 take 1.59
/// variational orbits per node with it, 2.37 with the secant (60 146 against 89 524).
fn predict(hist: &[(f64, Vec<f64>)], x: f64) -> Vec<f64> {
    let mut u = vec![0.0; hist[0].1.len()];
    for (i, (xi, ui)) in hist.iter().enumerate() {
        let w: f64 = hist
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .map(|(_, (xj, _))| (x - xj) / (xi - xj))
            .product();
        for (a, b) in u.iter_mut().zip(ui) {
            *a += w * b;
        }
    }
    u
}

/// The decision of a node from its cycle's smallest `F_n` (module doc).
fn class(f_n_min: f64, f_n_eq: f64) -> Option<bool> {
    if f_n_min >= GRAZING_MARGIN * f_n_eq {
        Some(true)
    } else if f_n_min < 0.0 && f_n_min <= -GRAZING_MARGIN * f_n_eq.abs() {
        Some(false)
    } else {
        None
    }
}

/// Walk the column `omega` from the seed row `seed` in direction `dir` (module doc).
#[allow(clippy::too_many_arguments)]
fn walk(
    base: &MapBase,
    omega: f64,
    mu: &[f64],
    cells: &[Cell],
    taken: &[bool],
    seed: usize,
    dir: isize,
    b: &PlanBranch,
    cycle: bool,
) -> Vec<Found> {
    let mut out = Vec::new();
    let f_eq = cells[seed].f_n_eq;
    let ok = |i: &CycleInfo| class(i.f_n_min, f_eq) == Some(cycle);
    let Some((u_seed, info)) = seed_cycle(base, b, omega, mu[seed], &ok) else {
        return out;
    };
    let mut switches = info.switches;
    // The nodes since the seed or the last kink, `(mu_o, u)`, the last PREDICTOR_POINTS.
    let mut hist: Vec<(f64, Vec<f64>)> = vec![(mu[seed], u_seed)];
    let mut k = seed as isize + dir;
    while k >= 0 && (k as usize) < mu.len() {
        let row = k as usize;
        let c = cells[row];
        if !c.one_pair || c.rule.is_some() || taken[row] {
            break;
        }
        let u0 = predict(&hist, mu[row]);
        // The last step's length; the first step (after the seed or a kink): a share of
        // the last node's norm.
        let bound = match hist.as_slice() {
            [.., a, b] => dist(&a.1, &b.1),
            _ => FIRST_STEP * u0.iter().map(|x| x * x).sum::<f64>().sqrt(),
        };
        let Some((u, info)) = solve(base, omega, mu[row], &u0, bound) else {
            break;
        };
        if info.floquet.n_unstable() != 0 {
            break;
        }
        // A kink between the last node and this one (the derivative of the branch jumps
        // there): the predictor starts afresh from this node.
        let kink = info.switches != switches;
        out.push(Found {
            row,
            cycle: class(info.f_n_min, c.f_n_eq),
            in_contact: info.f_n_min > 0.0,
            hopf_omega: b.hopf_omega,
            u: u.clone(),
        });
        switches = info.switches;
        if kink {
            hist.clear();
        } else if hist.len() == PREDICTOR_POINTS {
            hist.remove(0);
        }
        hist.push((mu[row], u));
        k += dir;
    }
    out
}

/// The rule of row plan `plan` at `omega` for a one-pair cell.
fn rule_of(plan: &RowPlan, omega: f64) -> Option<Rule> {
    if let Some(s) = plan.decides.iter().find(|s| s.contains(omega)) {
        return Some(Rule::C(s.hopf_omega));
    }
    plan.lifts_off
        .iter()
        .find(|s| s.contains(omega))
        .map(|s| Rule::L(s.hopf_omega))
}

/// The cells of the column `i` of the plans' nodes.
fn column(i: usize, omega: f64, plans: &[RowPlan]) -> Vec<Cell> {
    plans
        .iter()
        .map(|plan| {
            let node = plan.nodes.get(i);
            let one_pair = node.is_some_and(|c| c.one_pair);
            Cell {
                one_pair,
                f_n_eq: node.and_then(|c| c.f_n_eq).unwrap_or(f64::NAN),
                rule: if one_pair { rule_of(plan, omega) } else { None },
            }
        })
        .collect()
}

/// The walks of one column: from every seed (a decided one-pair cell with an undecided
/// one-pair neighbour), up and down, in row order; a cell one walk decides is not walked
/// again (a cell a walk passes undecided, in the margin band, stays open to another).
fn column_walk(base: &MapBase, i: usize, omega: f64, mu: &[f64], plans: &[RowPlan]) -> Vec<Found> {
    let cells = column(i, omega, plans);
    let n = cells.len();
    let mut taken = vec![false; n];
    let mut out = Vec::new();
    for seed in 0..n {
        let Some(rule) = cells[seed].rule else {
            continue;
        };
        let (hopf_omega, cycle) = match rule {
            Rule::C(h) => (h, true),
            Rule::L(h) => (h, false),
        };
        let Some(b) = plans[seed]
            .branches
            .iter()
            .find(|b| b.hopf_omega == hopf_omega)
        else {
            continue;
        };
        for dir in [-1isize, 1] {
            let next = seed as isize + dir;
            let open = next >= 0
                && (next as usize) < n
                && cells[next as usize].one_pair
                && cells[next as usize].rule.is_none()
                && !taken[next as usize];
            if !open {
                continue;
            }
            let found = walk(base, omega, mu, &cells, &taken, seed, dir, b, cycle);
            for f in found.iter().filter(|f| f.cycle.is_some()) {
                taken[f.row] = true;
            }
            out.extend(found);
        }
    }
    out
}

/// Add to `plans` (one per row of `mu`, over the `Omega` nodes `omega`) the cells the
/// column walks decide (module doc): a walk's `hopf-cycle` cell as a one-node stretch of
/// [`RowPlan::walk_decides`], its `hopf-lift-off` cell of [`RowPlan::walk_lifts_off`], a
/// node whose cycle is in contact of [`RowPlan::stable_cycles`]; a decided cell's cycle
/// in [`RowPlan::walk_cycles`]. Columns in parallel, merged in column order.
pub fn column_walks(base: &MapBase, omega: &[f64], mu: &[f64], plans: &mut [RowPlan]) {
    use rayon::prelude::*;
    if plans.len() != mu.len() || plans.iter().all(|p| p.branches.is_empty()) {
        return;
    }
    let found: Vec<(f64, Vec<Found>)> = omega
        .par_iter()
        .enumerate()
        .map(|(i, &w)| (w, column_walk(base, i, w, mu, plans)))
        .collect();
    for (w, fs) in found {
        for f in fs {
            let s = Stretch {
                lo: w,
                hi: w,
                hopf_omega: f.hopf_omega,
            };
            let plan = &mut plans[f.row];
            match f.cycle {
                Some(true) => plan.walk_decides.push(s),
                Some(false) => plan.walk_lifts_off.push(s),
                None => {}
            }
            if f.in_contact {
                plan.stable_cycles.push(s);
            }
            if f.cycle.is_some() {
                plan.walk_cycles.push((w, f.u));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::continuation::periodic::{cycle_info, newton_fixed_p, Shooting};
    use crate::maps::torsion_continuation::row_plan;
    use crate::maps::GridAxis;
    use crate::{Params, SignModel};

    /// Fig. 6(a)'s recipe (exact friction, zeta_t = 0).
    fn fig_6a() -> MapBase {
        let mut p = Params::default().with_sign(SignModel::Exact);
        p.zeta_t = 0.0;
        MapBase::new(p)
    }

    /// The node Newton (one variational orbit per iteration, no parameter derivative)
    /// against the continuation's [`newton_fixed_p`] and [`cycle_info`] from the same start,
    /// at a node inside rule C's stretch of Fig. 6(a)'s row mu_o = 0.4: the same cycle
    /// (the two differ in the Jacobian's assembly and in where the numbers are taken).
    #[test]
    fn node_newton_matches_the_continuation_newton() {
        let base = fig_6a();
        let mu_o = 0.4;
        let omega = GridAxis::new(0.5, 4.0, 100).unwrap().values();
        let plan = row_plan(&base, mu_o, &omega);
        let s = plan
            .decides
            .iter()
            .max_by(|a, b| (a.hi - a.lo).total_cmp(&(b.hi - b.lo)))
            .expect("a rule C stretch");
        let b = plan
            .branches
            .iter()
            .find(|b| b.hopf_omega == s.hopf_omega)
            .expect("its branch");
        let mid = 0.5 * (s.lo + s.hi);
        let w = omega
            .iter()
            .copied()
            .filter(|&w| s.contains(w))
            .min_by(|a, b| (a - mid).abs().total_cmp(&(b - mid).abs()))
            .expect("a node on the stretch");
        println!("stretch {s:?}, node {w}");
        let (u, info) = seed_cycle(&base, b, w, mu_o, &|_| true).expect("the node's cycle");
        // The same start as seed_cycle's: the chord of the points around w.
        let k = (1..b.points.len())
            .find(|&k| (w - b.points[k - 1].0) * (b.points[k].0 - w) >= 0.0)
            .unwrap();
        let ((a, ua), (c, uc)) = (&b.points[k - 1], &b.points[k]);
        let t = (w - a) / (c - a);
        let u0: Vec<f64> = ua.iter().zip(uc).map(|(x, y)| x + t * (y - x)).collect();
        let sys = system(&base, w, mu_o);
        let (v, _) = newton_fixed_p(&Shooting(sys.clone()), &u0, w, NEWTON_TOL, 12).unwrap();
        let iv = cycle_info(&sys, &v, w).unwrap();
        let du = dist(&u, &v);
        let dm = (info.floquet.max_modulus() - iv.floquet.max_modulus()).abs();
        let df = (info.f_n_min - iv.f_n_min).abs();
        println!(
            "Omega {w}: |u - v| = {du:.2e}, max modulus {} vs {} ({dm:.2e}), F_n min {} ({df:.2e}), switches {} {}",
            info.floquet.max_modulus(),
            iv.floquet.max_modulus(),
            info.f_n_min,
            info.switches,
            iv.switches
        );
        assert!(du <= 1e-8, "|u - v| = {du}");
        assert!(dm <= 1e-6, "multiplier moduli differ by {dm}");
        assert!(df <= 1e-6, "F_n minima differ by {df}");
        assert_eq!(info.switches, iv.switches);
        assert!(info.floquet.max_modulus() < 1.0 && info.f_n_min > 0.0);
    }
}
