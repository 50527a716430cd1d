//! The limit-cycle decision of the torsion map (Figs. 6, 8) from continued branches instead
//! of transients, one `mu_o` row of the grid at a time ([`row_plan`]), and the coexistence
//! of a stable cycle in contact with a lift-off found by simulation.
//!
//! Per row (fixed `mu_o`, the grid's `Omega` nodes):
//!
//! 1. The row's cells are classified by their eigenvalues alone. A **Hopf point** is
//!    bisected ([`super::torsion::hopf_in_omega`], to 1e-12) between each pair of
//!    neighbouring cells of which one is `stable` and the other Hopf-unstable; its first
//!    Lyapunov coefficient `l1` is [`crate::continuation::equilibria::hopf_coefficient`].
//! 2. From each Hopf point the Hopf-born cycle branch is continued in `Omega`
//!    ([`crate::continuation::periodic::branch`]: shooting, Floquet multipliers, saltation at
//!    friction switches) across the row, through its grazing point `GR`
//!    ([`CycleTests::grazing_terminal`] off: the rigid model's cycle with `F_n < 0` on part
//!    of it, for rule L).
//! 3. **Rule C (decides `hopf-cycle`)**: from a supercritical Hopf point (`l1 < 0`) the
//!    branch starts into the Hopf-unstable side. Along it, from the Hopf point up to its
//!    first special point (`PD`, `NS`, `LPC`, `GR`), a point whose multipliers are not all
//!    inside the unit circle, a point whose smallest `F_n` is below [`GRAZING_MARGIN`] of the
//!    equilibrium's, the end of a smooth piece (a kink of the exact-friction
//!    branch: the parameter interval it jumps is not covered), or the end of the run of
//!    cells next to the Hopf point whose primary root has exactly one unstable complex pair,
//!    the cycle exists, is stable and is in contact. A cell on that stretch whose
//!    equilibrium has exactly one unstable complex pair is `hopf-cycle` without a transient.
//!    Why: at the Hopf point the equilibrium's 2-D unstable manifold is, by the centre
//!    manifold and Hopf theorems, a disk whose boundary is the small stable cycle, so every
//!    orbit leaving the perturbed equilibrium (the generic perturbation has a component on
//!    the unstable pair, the other components decay) spirals onto it. Along the stretch the
//!    disk and its bounding cycle are continued together: the equilibrium keeps its one
//!    unstable pair (so its unstable manifold stays 2-D), the cycle stays hyperbolic and
//!    attracting, so it cannot lose the orbits of the disk without a bifurcation of the
//!    cycle (one of the special points above) or of the equilibrium (the end of the run).
//!    The centre-manifold step is exact near the Hopf point; further along it is the
//!    continuation of that picture, which the agreement test checks against simulation
//!    cell by cell (docs/maps.md).
//! 4. **Rule L (decides `hopf-lift-off`)**: on the same branch, when rule C's stretch ends
//!    at grazing, the points past it where the cycle is still stable (no special point but
//!    `GR` and no unstable point since the Hopf point) and its smallest `F_n` is below
//!    `-GRAZING_MARGIN` times the equilibrium's, within the same run of one-pair cells
//!    (`rule_l`). Why: grazing is no bifurcation of the rigid model's cycle; the orbit of
//!    the perturbed equilibrium is the physical one until its first `F_n = 0`, and it
//!    converges to the attracting cycle (rule C's picture, continued), which has `F_n < 0`
//!    on part of it, so it reaches `F_n = 0` in finite time.
//! 5. **Stretch ends at the cells**: where rule C's stretch ends at a point that is
//!    unstable or within the grazing margin, or rule L's run starts or ends between two
//!    points of one smooth piece, the end is a step position of the engine. The cycle is
//!    then solved at each grid node in that gap, in order ([`reach_nodes`]: Newton at the
//!    node's `Omega`, the branch points' own numbers), and the stretch goes on to the
//!    last node whose cycle passes the rule's test. (The special points are located by
//!    the engine to 1e-9 and are points of the branch themselves.)
//! 6. **Column walks** ([`super::column_walk`], after all rows are planned): rules C and
//!    L carried in `mu_o` at each column's `Omega`, from the cells the rows decide to
//!    their undecided neighbours, with the cycle solved node by node (the argument of
//!    both rules is about a path in the parameter plane, not a row).
//! 7. Everything else (a subcritical Hopf side no walk reaches, beyond the first special
//!    point, Hopf regions not bordering a stable cell, a row whose continuation fails) is
//!    simulated ([`super::limit_cycle`]).
//! 8. **Coexistence**: a stretch of the row where some continued period-1 branch is stable
//!    and in contact (any point of any branch of step 2, not only the first stretch, and
//!    any node of a column walk), or
//!    a period-doubled orbit born at a `PD` of one (period 2, and period 4 from a `PD` of
//!    a doubled branch; [`doubled_stretches`], its ends decided at the grid nodes), or a
//!    node where a cycle continued along its column in `mu_o` from the column's Hopf
//!    point, or a doubled orbit of it, is stable and in contact
//!    ([`super::column_coexistence`]). A cell that lifts off (`hopf-lift-off`, simulated
//!    or rule L's) there has `coexisting_cycle = true`; elsewhere `false` ("no stable
//!    continued cycle in contact"; orbits on neither a row's nor a column's branches nor
//!    a column walk are not searched).

use super::column_coexistence::{column_coexistence, ColumnCycle};
use super::column_walk::{column_walks, PlanBranch};
use super::torsion::{hopf_in_omega, torsion_cell, TorsionOptions, TorsionRegion};
use super::{Grid, MapBase};
use crate::continuation::equilibria::{hopf_coefficient, EqModel, EqParam, Equilibria};
use crate::continuation::periodic::branch::{
    continue_cycles, continue_cycles_kinks, start_at_hopf, start_at_pd, CycleBranch, CyclePoint,
    CycleTests,
};
use crate::continuation::periodic::hopf::{hopf_at, HopfPoint};
use crate::continuation::periodic::{
    cycle_info, newton_fixed_p, CycleInfo, CycleParam, OrbitOptions, RigidCycles, Shooting,
};
use crate::continuation::Settings;
use crate::continuation::Start;
use crate::stability::Eigen;
use serde::{Deserialize, Serialize};

/// How a Hopf-unstable cell is decided.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LcMethod {
    /// From continued branches where the module's rules C and L hold, simulated elsewhere.
    #[default]
    Continuation,
    /// Every Hopf-unstable cell by a transient from the perturbed equilibrium.
    Simulate,
}

impl LcMethod {
    /// The name on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            LcMethod::Continuation => "continuation",
            LcMethod::Simulate => "simulate",
        }
    }
}

/// A closed `Omega` interval of one row.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stretch {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// The Hopf point whose branch it lies on.
    pub hopf_omega: f64,
}

impl Stretch {
    /// Whether `omega` lies in it.
    pub fn contains(&self, omega: f64) -> bool {
        omega >= self.lo && omega <= self.hi
    }
}

/// A Hopf point of the row with what its branch gave.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RowHopf {
    /// Where.
    pub omega: f64,
    /// The first Lyapunov coefficient (`None` where it could not be computed).
    pub l1: Option<f64>,
    /// The side of the Hopf point that is Hopf-unstable (+1: larger `Omega`).
    pub unstable_side: f64,
    /// Why rule C's stretch ends (or why there is none).
    pub stretch_end: String,
    /// Points of the continued branch (0 if it failed).
    pub branch_points: usize,
    /// The end of the run of one-pair cells that bounds rules C and L (`NaN` if none).
    pub run_end: f64,
    /// The branch's last point: `Omega`, unstable multipliers, smallest `F_n`, label,
    /// the engine's end reason (empty if no branch).
    pub branch_end: String,
}

/// What the continuation says about one `mu_o` row.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RowPlan {
    /// The row.
    pub mu_o: f64,
    /// The Hopf points of the row.
    pub hopf: Vec<RowHopf>,
    /// Rule C's stretches: cells there with one unstable pair are `hopf-cycle`.
    pub decides: Vec<Stretch>,
    /// Stretches with a stable continued period-1 cycle in contact.
    pub stable_cycles: Vec<Stretch>,
    /// Rule L's stretches: cells there with one unstable pair are `hopf-lift-off`.
    pub lifts_off: Vec<Stretch>,
    /// Stretches with a stable period-doubled orbit in contact, continued from a `PD` of a
    /// period-1 branch ([`doubled_stretches`]).
    pub stable_doubled: Vec<DoubledStretch>,
    /// Cells (one-node stretches) that a column walk from a decided cell of another row
    /// decides `hopf-cycle` ([`super::column_walk`]; `hopf_omega` is the Hopf point of the
    /// seed's row).
    pub walk_decides: Vec<Stretch>,
    /// Cells that a column walk decides `hopf-lift-off`.
    pub walk_lifts_off: Vec<Stretch>,
    /// The row's nodes where a cycle continued along its column in `mu_o` is stable and
    /// in contact ([`super::column_coexistence`]).
    pub column_cycles: Vec<ColumnCycle>,
    /// The cycle `(z0, T)` of each cell a column walk decides, by its `Omega` (not written
    /// out).
    #[serde(skip)]
    pub walk_cycles: Vec<(f64, Vec<f64>)>,
    /// The row's cycle branches from its Hopf points that rules C or L used, for the
    /// column walks' seeds (not written out).
    #[serde(skip)]
    pub branches: Vec<PlanBranch>,
    /// The class of each of the row's `Omega` nodes (empty with the regularised law, which
    /// has no plan; not written out).
    #[serde(skip)]
    pub nodes: Vec<NodeClass>,
}

impl RowPlan {
    /// Whether rule C decides a cell at `omega`, on the row or by a column walk (its
    /// equilibrium checked by the caller).
    pub fn decides(&self, omega: f64) -> Option<&Stretch> {
        self.decides
            .iter()
            .chain(&self.walk_decides)
            .find(|s| s.contains(omega))
    }

    /// Whether rule L decides a cell at `omega`, on the row or by a column walk (its
    /// equilibrium checked by the caller).
    pub fn lifts_off(&self, omega: f64) -> Option<&Stretch> {
        self.lifts_off
            .iter()
            .chain(&self.walk_lifts_off)
            .find(|s| s.contains(omega))
    }

    /// Whether a stable continued cycle in contact exists at `omega`: a period-1 one
    /// (`stable_cycles`), a period-doubled one (`stable_doubled`), or one continued along
    /// the column (`column_cycles`, at the node `omega` itself).
    pub fn stable_cycle_at(&self, omega: f64) -> bool {
        self.stable_cycles.iter().any(|s| s.contains(omega))
            || self.doubled_at(omega).is_some()
            || self.column_cycles.iter().any(|c| c.omega == omega)
    }

    /// The stretch of a stable period-doubled orbit in contact at `omega`, if any.
    pub fn doubled_at(&self, omega: f64) -> Option<&DoubledStretch> {
        self.stable_doubled
            .iter()
            .find(|d| d.stretch.contains(omega))
    }
}

/// Number of eigenvalues with positive real part that are members of complex pairs, and
/// whether any real one is positive.
pub fn unstable_pairs(e: &Eigen) -> (usize, bool) {
    let mut pairs = 0;
    let mut real = false;
    for (re, im) in e.re.iter().zip(&e.im) {
        if *re > 0.0 {
            if *im > 0.0 {
                pairs += 1;
            } else if *im == 0.0 {
                real = true;
            }
        }
    }
    (pairs, real)
}

/// One grid node of a row as its equilibrium classifies it (eigenvalues only, no limit
/// cycles): its region, whether it qualifies for rules C and L (Hopf-unstable with exactly
/// one unstable complex pair of its primary root), and its primary root's `F_n` there
/// (`None` elsewhere, so that plans compare equal: no NaN). Computed once per node by the
/// row plan, and read by the column walks ([`super::column_walk`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeClass {
    /// The cell's region without the limit-cycle decision.
    pub region: TorsionRegion,
    /// Hopf-unstable with exactly one unstable complex pair.
    pub one_pair: bool,
    /// The equilibrium's normal force where `one_pair`.
    pub f_n_eq: Option<f64>,
}

/// The class of the node `(omega, mu_o)`.
fn classify(base: &MapBase, omega: f64, mu_o: f64) -> NodeClass {
    let opt = TorsionOptions {
        limit_cycles: false,
        compliant: false,
        ..TorsionOptions::default()
    };
    let Ok(c) = torsion_cell(base, omega, mu_o, &opt) else {
        return NodeClass {
            region: TorsionRegion::NoSolution,
            one_pair: false,
            f_n_eq: None,
        };
    };
    let root = c
        .primary_root()
        .filter(|r| c.region == TorsionRegion::Hopf && unstable_pairs(&r.eig) == (1, false));
    NodeClass {
        region: c.region,
        one_pair: root.is_some(),
        f_n_eq: root.map(|r| r.whirl.f_n),
    }
}

/// The engine settings of a row's cycle branch over `[lo, hi]`.
pub(crate) fn settings(lo: f64, hi: f64, dir: f64) -> Settings {
    Settings {
        ds: 0.02,
        ds_max: 0.1,
        max_points: 300,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        p_min: lo,
        p_max: hi,
        direction: dir,
        ..Settings::default()
    }
}

/// The stretches of `b` (points in order from the Hopf point) on which the cycle is stable
/// and in contact: maximal runs of such points within one smooth piece.
pub(crate) fn stable_runs(b: &CycleBranch, hopf_omega: f64) -> Vec<(Stretch, usize)> {
    let mut runs = Vec::new();
    let mut cur: Option<(f64, f64, usize)> = None;
    for (k, q) in b.points.iter().enumerate() {
        let ok = q.info.floquet.n_unstable() == 0 && q.info.f_n_min > 0.0;
        let new_piece = b.kinks.contains(&k);
        if !ok || new_piece {
            if let Some((lo, hi, s)) = cur.take() {
                runs.push((Stretch { lo, hi, hopf_omega }, s));
            }
        }
        if ok {
            let (lo, hi, s) = cur.unwrap_or((q.p, q.p, k));
            cur = Some((lo.min(q.p), hi.max(q.p), s));
        }
    }
    if let Some((lo, hi, s)) = cur {
        runs.push((Stretch { lo, hi, hopf_omega }, s));
    }
    runs
}

/// Rule C ends where the cycle's smallest normal force falls below this fraction of the
/// equilibrium's: the unstable manifold of the equilibrium is a 2-D surface in the 4-D state
/// space, and the transient that spirals onto the cycle along it can reach a smaller `F_n`
/// than the cycle itself (Fig. 6(a), Omega = 1.7374, mu_o = 0.697: cycle `F_n` min 0.25 % of
/// the equilibrium's, 0.0003 past `GR`, the perturbed equilibrium lifts off at tau = 1735
/// for rtol 1e-9 and 1e-11 and perturbations 1e-6 to 1e-3). Closer to `GR` the cells are
/// simulated.
pub const GRAZING_MARGIN: f64 = 0.05;

/// Rule C's stretches on `b` from the supercritical Hopf point at `hopf_omega`: from the
/// Hopf point to the first special point (included: it is located to 1e-9), or to the last
/// point before the first point that is unstable or out of contact; with why it ends. A
/// kink of the exact-friction branch (a new smooth piece, [`CycleBranch::kinks`]) splits
/// the stretch: the parameter interval the branch jumped there is left out (its cells are
/// simulated), the stretch goes on from the first point after the jump.
///
/// Where the stretch ends at an unstable point or at the grazing margin, that end is a
/// step position of the engine, not a located zero: `reach` ([`reach_nodes`]) solves the
/// cycle at the grid nodes between the last good point and that point (same smooth
/// piece) and the stretch goes on to the last node in a row whose own cycle is stable and
/// at least the margin in contact.
fn rule_c(
    b: &CycleBranch,
    hopf_omega: f64,
    f_n_eq: &dyn Fn(f64) -> f64,
    reach: Reach,
) -> (Vec<Stretch>, String) {
    let mut out = Vec::new();
    let mut cur = (hopf_omega, hopf_omega);
    let in_contact = |w: f64, i: &CycleInfo| {
        i.floquet.n_unstable() == 0 && i.f_n_min >= GRAZING_MARGIN * f_n_eq(w)
    };
    for (k, q) in b.points.iter().enumerate() {
        if b.kinks.contains(&k) {
            out.push(stretch(cur, hopf_omega));
            cur = (q.p, q.p);
        }
        let unstable = if k > 0 && !q.label.is_empty() {
            // A located special point: its critical multiplier is on the unit circle to
            // the location's tolerance, and its modulus may round to just above 1.
            q.info
                .floquet
                .nontrivial()
                .iter()
                .any(|(re, im)| re.hypot(*im) > 1.0 + LOCATED_MODULUS_TOL)
        } else {
            q.info.floquet.n_unstable() != 0
        };
        let near_grazing = !(q.info.f_n_min >= GRAZING_MARGIN * f_n_eq(q.p));
        if unstable || near_grazing {
            if k > 0 && !b.kinks.contains(&k) {
                if let Some(w) = reach(&b.points[k - 1], q, &in_contact) {
                    cur = (cur.0.min(w), cur.1.max(w));
                }
            }
            if cur.0 < cur.1 {
                out.push(stretch(cur, hopf_omega));
            }
            let why = if unstable {
                "unstable point"
            } else {
                "near grazing"
            };
            return (out, why.into());
        }
        cur = (cur.0.min(q.p), cur.1.max(q.p));
        if k > 0 && !q.label.is_empty() {
            out.push(stretch(cur, hopf_omega));
            return (out, q.label.clone());
        }
    }
    out.push(stretch(cur, hopf_omega));
    (out, "branch end".into())
}

/// How far above 1 the critical multiplier of a located special point (`PD`, `NS`,
/// `LPC`, labelled by the engine at its zero of the test function, located to 1e-9 in
/// `Omega`) may lie and the point still end rule C's stretch as that special point rather
/// than as an unstable point: every other multiplier of the point must be inside this.
const LOCATED_MODULUS_TOL: f64 = 1e-6;

/// How a stretch end between two points of one smooth piece is refined at the grid's
/// nodes: `(from, to, ok)` gives the farthest node reached from `from` towards `to`
/// ([`reach_nodes`]).
type Reach<'a> =
    &'a dyn Fn(&CyclePoint, &CyclePoint, &dyn Fn(f64, &CycleInfo) -> bool) -> Option<f64>;

/// Newton tolerance of the cycle solved at a grid node ([`reach_nodes`]): the engine's
/// corrector tolerance.
const NODE_NEWTON_TOL: f64 = 1e-9;

/// The grid nodes `nodes` strictly between the consecutive points `from` and `to` of one
/// smooth piece of a branch, taken from `from` towards `to`, as far as the cycle at each
/// node satisfies `ok`: the cycle is solved at the node's `Omega` by Newton at fixed
/// parameter ([`newton_fixed_p`], tolerance [`NODE_NEWTON_TOL`], the same shooting as the
/// branch's points) from the chord between the two points, and reported by
/// [`cycle_info`] (period, smallest `F_n`, Floquet multipliers with saltation), the very
/// numbers a branch point carries. The first node where Newton fails, where the solution
/// is farther from its chord start than `to` is from `from` (another cycle, not this
/// piece's), or where `ok` is false ends the walk. Returns the last node reached, `None`
/// if none. So a stretch end is decided at the cells themselves: between two points of
/// a smooth piece the engine locates every special point (they are points of the branch),
/// so a node between them lies on the stretch exactly when its own cycle passes the
/// stretch's test, as at a branch point.
fn reach_nodes(
    sys: &RigidCycles,
    nodes: &[f64],
    from: &CyclePoint,
    to: &CyclePoint,
    ok: &dyn Fn(f64, &CycleInfo) -> bool,
) -> Option<f64> {
    let (a, b) = (from.p, to.p);
    if a == b {
        return None;
    }
    let mut between: Vec<f64> = nodes
        .iter()
        .copied()
        .filter(|&w| (w - a) * (b - w) > 0.0)
        .collect();
    between.sort_by(|x, y| (x - a).abs().total_cmp(&(y - a).abs()));
    let dist = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q) * (p - q))
            .sum::<f64>()
            .sqrt()
    };
    let gap = dist(&from.u, &to.u);
    let prob = Shooting(sys.clone());
    let mut reached = None;
    for w in between {
        let s = (w - a) / (b - a);
        let u0: Vec<f64> = from
            .u
            .iter()
            .zip(&to.u)
            .map(|(x, y)| x + s * (y - x))
            .collect();
        let Ok((u, _)) = newton_fixed_p(&prob, &u0, w, NODE_NEWTON_TOL, 12) else {
            break;
        };
        if !(dist(&u, &u0) <= gap) {
            break;
        }
        let Ok(info) = cycle_info(sys, &u, w) else {
            break;
        };
        if !ok(w, &info) {
            break;
        }
        reached = Some(w);
    }
    reached
}

/// Rule L's stretches on `b` from the supercritical Hopf point at `hopf_omega`: where the
/// cycle, still stable and continued from the Hopf point without any special point but `GR`
/// and without an unstable point, has grazed (`GR`) and its smallest `F_n` is below
/// `-GRAZING_MARGIN` times the equilibrium's; up to its next special point (included), the
/// last point before one that is unstable or not that far below `F_n = 0`, or a kink (the
/// jumped interval left out, the stretch goes on after it).
/// Why it holds: the rigid model's equations (its mode fields and the mode decision at
/// `v_rel = 0`) stay defined for `F_n < 0`, so the cycle, its multipliers (saltation
/// included) and the picture of rule C (the equilibrium's 2-D unstable manifold, a disk
/// bounded by the attracting cycle) continue through `GR`: grazing is no
/// bifurcation of the rigid model's cycle. The orbit of the perturbed equilibrium is the
/// physical one until its first `F_n = 0`, and it converges to the cycle, which has
/// `F_n < 0` on part of it, so it reaches `F_n = 0` in finite time: lift-off. The
/// condition is that of rule C, continued: the equilibrium keeps one unstable pair (the
/// run) and the cycle stays attracting (no unstable point, no `PD`, `NS`, `LPC` since the
/// Hopf point). The margin keeps the cells next to `GR` out: there the orbit must come
/// within about `|F_n min|` of the cycle before it lifts off, a time that grows without
/// bound as `F_n min -> 0-` and can pass the simulation's cap.
fn rule_l(
    b: &CycleBranch,
    hopf_omega: f64,
    f_n_eq: &dyn Fn(f64) -> f64,
    reach: Reach,
) -> Vec<Stretch> {
    // The equilibrium's `F_n` as the scale (its modulus: a point between grid nodes may
    // lie past the equilibrium's own lift-off, where it is negative).
    let below_at =
        |w: f64, f_n_min: f64| f_n_min < 0.0 && f_n_min <= -GRAZING_MARGIN * f_n_eq(w).abs();
    let node_ok = |w: f64, i: &CycleInfo| i.floquet.n_unstable() == 0 && below_at(w, i.f_n_min);
    // A run of points `first..=last`, its ends refined at the nodes before `first` and
    // after `last` (towards `next`) where those gaps lie within one smooth piece.
    let close = |(first, last): (usize, usize), next: Option<usize>| {
        let pts = &b.points;
        let (mut lo, mut hi) = (pts[first].p.min(pts[last].p), pts[first].p.max(pts[last].p));
        let mut widen = |w: Option<f64>| {
            if let Some(w) = w {
                lo = lo.min(w);
                hi = hi.max(w);
            }
        };
        if first > 0 && !b.kinks.contains(&first) {
            widen(reach(&pts[first], &pts[first - 1], &node_ok));
        }
        if let Some(n) = next.filter(|n| !b.kinks.contains(n)) {
            widen(reach(&pts[last], &pts[n], &node_ok));
        }
        stretch((lo, hi), hopf_omega)
    };
    let mut out = Vec::new();
    let mut run: Option<(usize, usize)> = None;
    for (k, q) in b.points.iter().enumerate() {
        let below = below_at(q.p, q.info.f_n_min);
        let unstable = q.info.floquet.n_unstable() != 0;
        if unstable || b.kinks.contains(&k) || !below {
            if let Some(r) = run.take() {
                out.push(close(r, Some(k)));
            }
        }
        if unstable {
            break;
        }
        if below {
            run = Some(run.map_or((k, k), |(f, _)| (f, k)));
        }
        if k > 0 && !q.label.is_empty() && q.label != "GR" {
            break;
        }
    }
    if let Some(r) = run {
        out.push(close(r, None));
    }
    out
}

/// The last point of `b` and why it ended, for [`RowHopf::branch_end`].
fn branch_end(b: &CycleBranch) -> String {
    b.points.last().map_or(String::new(), |q| {
        format!(
            "Omega {} n_unstable {} f_n_min {} label '{}' end {:?}",
            q.p,
            q.info.floquet.n_unstable(),
            q.info.f_n_min,
            q.label,
            b.end
        )
    })
}

fn stretch((lo, hi): (f64, f64), hopf_omega: f64) -> Stretch {
    Stretch { lo, hi, hopf_omega }
}

/// The continuation's plan for the row `mu_o` over the `Omega` nodes of `omega`. The cycle
/// branches are those of exact friction ([`crate::continuation::periodic`]), so with the
/// regularised law (Eq. 20) the plan is empty and every Hopf-unstable cell is simulated
/// with the law of the map.
pub fn row_plan(base: &MapBase, mu_o: f64, omega: &[f64]) -> RowPlan {
    row_plan_with(base, mu_o, omega, &plan_orbit_options())
}

/// Largest number of integration steps of one orbit in the row plans
/// ([`OrbitOptions::max_total_steps`]). A cycle of the plans' branches takes 30 to 40
/// DOP853 steps per period of about 2 (Fig. 6(a), mu_o = 0.677; `h_max = 0.1` alone
/// needs 10 per unit of time, 1000 at the longest period `max_time = 100`). The bound
/// is for the Newton iterates that run far off when a kink is jumped
/// (`continue_cycles`' Newton at fixed `Omega`, 12 iterations, undamped): at Fig. 6(a)'s
/// 400 x 400 row 270 (mu_o = 0.6767, `Omega` 1.7484) one went through states of order
/// 1e2 and 1e3 in contact (a stiff contact force: 47 911 and 1 833 935 steps, 0.3 s and
/// 13 s for the orbit, three times that for its monodromy) before it failed anyway
/// (a negative period): 71 s of the row's 72. With the bound such an orbit fails at
/// once, and so does its Newton solve, which failed without it.
pub const PLAN_MAX_TOTAL_STEPS: u64 = 20_000;

/// The orbit options of the row plans' cycles: the engine's defaults with
/// [`PLAN_MAX_TOTAL_STEPS`]. An orbit within the bound is integrated exactly as with the
/// defaults, so a plan differs from [`row_plan_with`]`(.., &OrbitOptions::default())`
/// only where an orbit beyond the bound took part in a Newton solve that converged
/// (checked on rows of Figs. 6(a), 6(b), 8: `tests/torsion_continuation.rs`).
pub fn plan_orbit_options() -> OrbitOptions {
    OrbitOptions {
        max_total_steps: PLAN_MAX_TOTAL_STEPS,
        ..OrbitOptions::default()
    }
}

/// [`row_plan`] with the orbit options `orbits` for every cycle of the plan.
pub fn row_plan_with(base: &MapBase, mu_o: f64, omega: &[f64], orbits: &OrbitOptions) -> RowPlan {
    let mut plan = RowPlan {
        mu_o,
        ..RowPlan::default()
    };
    if base.params.friction.sign != crate::SignModel::Exact {
        return plan;
    }
    let n = omega.len();
    let nodes: Vec<NodeClass> = omega.iter().map(|&w| classify(base, w, mu_o)).collect();
    for k in 1..n {
        let (a, b) = (nodes[k - 1].region, nodes[k].region);
        let dir = match (a, b) {
            (TorsionRegion::Stable, TorsionRegion::Hopf) => 1.0,
            (TorsionRegion::Hopf, TorsionRegion::Stable) => -1.0,
            _ => continue,
        };
        let Some(wh) = hopf_in_omega(base, mu_o, omega[k - 1], omega[k], 1e-12) else {
            continue;
        };
        // The run of one-pair cells from the Hopf point into the unstable side.
        let first = if dir > 0.0 { k } else { k - 1 };
        let mut last = first;
        while nodes[last].one_pair {
            let next = last as isize + dir as isize;
            if next < 0 || next >= n as isize || !nodes[next as usize].one_pair {
                break;
            }
            last = next as usize;
        }
        let run_end = omega[last];
        // A branch from an earlier Hopf point of the row that already decides the cell
        // next to this one (two Hopf points joined by one branch): nothing new to learn.
        if let Some(s) = plan.decides.iter().find(|s| s.contains(omega[first])) {
            plan.hopf.push(RowHopf {
                omega: wh,
                l1: None,
                unstable_side: dir,
                stretch_end: format!(
                    "covered by the branch from the Hopf point at {}",
                    s.hopf_omega
                ),
                branch_points: 0,
                run_end,
                branch_end: String::new(),
            });
            continue;
        }
        plan.hopf.push(branch_at(
            base,
            mu_o,
            wh,
            dir,
            run_end,
            omega,
            orbits,
            &mut plan.decides,
            &mut plan.stable_cycles,
            &mut plan.lifts_off,
            &mut plan.stable_doubled,
            &mut plan.branches,
        ));
    }
    plan.nodes = nodes;
    plan
}

/// The Hopf point of the cycles `sys` at the grid point `(omega, mu_o)` (the parameter
/// `sys` continues is the one bisected there): the critical pair of the whirl of the
/// primary root ([`hopf_at`]), or why there is none. Shared by the row plans and the
/// columns ([`super::column_coexistence`]).
pub(crate) fn hopf_point(
    base: &MapBase,
    sys: &RigidCycles,
    (omega, mu_o): (f64, f64),
) -> Result<HopfPoint, &'static str> {
    let opt = TorsionOptions {
        limit_cycles: false,
        compliant: false,
        ..TorsionOptions::default()
    };
    let root = torsion_cell(base, omega, mu_o, &opt)
        .ok()
        .and_then(|c| c.primary_root().map(|r| r.whirl.branch))
        .ok_or("no primary root at the Hopf point")?;
    let p = match sys.param {
        CycleParam::Omega => omega,
        CycleParam::MuO => mu_o,
    };
    hopf_at(sys, p, root).ok_or("no critical pair at the Hopf point")
}

/// The first cycle of the branch from `hp`: at amplitude 0.05 (as `continue cycles`),
/// smaller (0.02, 0.005) where its Newton solve fails.
pub(crate) fn first_cycle(sys: &RigidCycles, hp: &HopfPoint) -> Option<Start> {
    [0.05, 0.02, 0.005]
        .iter()
        .find_map(|&eps| start_at_hopf(sys, hp, eps).ok())
}

/// Continue from the Hopf point `wh` (unstable side `dir`) and record the stretches.
#[allow(clippy::too_many_arguments)]
fn branch_at(
    base: &MapBase,
    mu_o: f64,
    wh: f64,
    dir: f64,
    run_end: f64,
    omega: &[f64],
    orbits: &OrbitOptions,
    decides: &mut Vec<Stretch>,
    stable: &mut Vec<Stretch>,
    lifts: &mut Vec<Stretch>,
    doubled: &mut Vec<DoubledStretch>,
    branches: &mut Vec<PlanBranch>,
) -> RowHopf {
    let mut h = RowHopf {
        omega: wh,
        l1: None,
        unstable_side: dir,
        stretch_end: String::new(),
        branch_points: 0,
        run_end,
        branch_end: String::new(),
    };
    let p = base.at(wh, mu_o);
    let sys = RigidCycles {
        base: p,
        param: CycleParam::Omega,
        opts: orbits.clone(),
    };
    let opt = TorsionOptions {
        limit_cycles: false,
        compliant: false,
        ..TorsionOptions::default()
    };
    let hp = match hopf_point(base, &sys, (wh, mu_o)) {
        Ok(hp) => hp,
        Err(why) => {
            h.stretch_end = why.into();
            return h;
        }
    };
    h.l1 = hopf_coefficient(
        &Equilibria::new(p, EqModel::Rigid, EqParam::Omega),
        &hp.z_eq,
        wh,
    )
    .map(|c| c.l1);
    let (lo, hi) = branch_range(omega, wh, dir, run_end);
    let Some(start) = first_cycle(&sys, &hp) else {
        h.stretch_end = "no first cycle at amplitude 0.05, 0.02 or 0.005".into();
        return h;
    };
    let b = match continue_cycles(&sys, &start, &settings(lo, hi, dir)) {
        Ok(b) => b,
        Err(e) => {
            h.stretch_end = format!("continuation failed: {e}");
            return h;
        }
    };
    h.branch_points = b.points.len();
    h.branch_end = branch_end(&b);
    stable.extend(stable_runs(&b, wh).into_iter().map(|(s, _)| s));
    let d = doubled_stretches(&sys, &b, (lo, hi), omega, wh, doubled);
    doubled.extend(d);
    let supercritical = h.l1.is_some_and(|l| l < 0.0);
    let into_unstable = b.points.first().is_some_and(|q| (q.p - wh) * dir > 0.0);
    if !supercritical {
        h.stretch_end = "not supercritical".into();
    } else if !into_unstable {
        h.stretch_end = "the branch starts on the stable side".into();
    } else {
        let f_n_eq = |w: f64| {
            torsion_cell(base, w, mu_o, &opt)
                .ok()
                .and_then(|c| c.primary_root().map(|r| r.whirl.f_n))
                .unwrap_or(f64::INFINITY)
        };
        let reach = |from: &CyclePoint, to: &CyclePoint, ok: &dyn Fn(f64, &CycleInfo) -> bool| {
            reach_nodes(&sys, omega, from, to, ok)
        };
        let (ss, why) = rule_c(&b, wh, &f_n_eq, &reach);
        h.stretch_end = why;
        for s in ss {
            // Bounded by the run of one-pair cells next to the Hopf point.
            if (dir > 0.0 && s.hi > run_end) || (dir < 0.0 && s.lo < run_end) {
                h.stretch_end = "end of the Hopf run".into();
            }
            decides.extend(within_run(s, dir, run_end));
        }
        let b = if h.stretch_end == "GR" || h.stretch_end == "near grazing" {
            let b = past_grazing(&sys, b, (lo, hi), &f_n_eq);
            h.branch_points = b.points.len();
            h.branch_end = branch_end(&b);
            lifts.extend(
                rule_l(&b, wh, &f_n_eq, &reach)
                    .into_iter()
                    .filter_map(|s| within_run(s, dir, run_end)),
            );
            b
        } else {
            b
        };
        branches.push(PlanBranch {
            hopf_omega: wh,
            points: b.points.iter().map(|q| (q.p, q.u.clone())).collect(),
            kinks: b.kinks.clone(),
        });
    }
    h
}

/// Points per piece of the continuation past grazing ([`past_grazing`]) between checks
/// of whether rule L's stretch is over.
const PAST_GRAZING_CHUNK: usize = 8;

/// Largest number of points continued past grazing ([`past_grazing`]): a bound on the cost
/// (fewer points only leave more cells to simulation).
const PAST_GRAZING_POINTS: usize = 80;

/// The branch `b` (from the Hopf point, ended at its `GR`) continued through grazing for
/// rule L: the rigid model's cycle with `GR` not terminal
/// ([`CycleTests::grazing_terminal`]), over `range` (the row's branch range), in pieces
/// of [`PAST_GRAZING_CHUNK`] points from the last point and its tangent, until rule L's
/// stretch is over: a point with a multiplier outside the unit circle, a special point
/// other than `GR`, a point back above `-GRAZING_MARGIN` of the equilibrium's `F_n` after
/// some below it, the end of the range or a failed step, or [`PAST_GRAZING_POINTS`]
/// points. (Continued in one run to the end of the range, a branch joining two Hopf
/// points of the row goes round its loop until its point budget is spent.) `b` itself if
/// it did not end at `GR`.
fn past_grazing(
    sys: &RigidCycles,
    mut b: CycleBranch,
    (lo, hi): (f64, f64),
    f_n_eq: &dyn Fn(f64) -> f64,
) -> CycleBranch {
    let at_gr = b.points.last().is_some_and(|q| q.label == "GR");
    if !at_gr {
        return b;
    }
    let through = CycleTests {
        grazing_terminal: false,
        end_at_hopf: false,
    };
    let n0 = b.points.len();
    let mut was_below = false;
    while b.points.len() < n0 + PAST_GRAZING_POINTS {
        let Some(last) = b.pieces.last().and_then(|r| r.points.last()).cloned() else {
            break;
        };
        let dir = last.tangent.last().copied().unwrap_or(0.0).signum();
        let mut set = settings(lo, hi, dir);
        set.max_points = PAST_GRAZING_CHUNK + 1;
        if last.ds > 0.0 {
            set.ds = last.ds.min(set.ds_max);
        }
        let start = Start {
            u: last.u.clone(),
            p: last.p,
            tangent: Some(last.tangent.clone()),
        };
        let Ok(c) = continue_cycles_kinks(sys, &start, &set, 8, through) else {
            break;
        };
        let offset = b.points.len() - 1;
        let mut over = !matches!(c.end, crate::continuation::EndReason::MaxPoints);
        for (k, q) in c.points.iter().enumerate().skip(1) {
            let below =
                q.info.f_n_min < 0.0 && q.info.f_n_min <= -GRAZING_MARGIN * f_n_eq(q.p).abs();
            over |= q.info.floquet.n_unstable() != 0
                || (!q.label.is_empty() && q.label != "GR")
                || (was_below && !below);
            was_below |= below;
            if c.kinks.contains(&k) {
                b.kinks.push(offset + k);
            }
            b.points.push(q.clone());
        }
        b.pieces.extend(c.pieces);
        b.end = c.end;
        if over || c.points.len() < 2 {
            break;
        }
    }
    b
}

/// How far into the stable side of a Hopf point its branch is continued: far enough for a
/// subcritical branch to turn at a fold (`LPC`) and come back into the unstable side.
pub const STABLE_SIDE_REACH: f64 = 0.2;

/// The `Omega` interval a row's branch from the Hopf point `wh` (unstable side `dir`) is
/// continued over: on the unstable side to the node after the last one-pair cell
/// `run_end` (no rule decides a cell beyond it, and past it the branch is not needed),
/// on the stable side [`STABLE_SIDE_REACH`]; within the row.
fn branch_range(omega: &[f64], wh: f64, dir: f64, run_end: f64) -> (f64, f64) {
    let (a, b) = (omega[0], omega[omega.len() - 1]);
    let (row_lo, row_hi) = (a.min(b), a.max(b));
    let k = omega.iter().position(|&w| w == run_end).unwrap_or(0);
    if dir > 0.0 {
        let end = omega.get(k + 1).copied().unwrap_or(run_end);
        ((wh - STABLE_SIDE_REACH).max(row_lo), end.min(row_hi))
    } else {
        let end = if k > 0 { omega[k - 1] } else { run_end };
        (end.max(row_lo), (wh + STABLE_SIDE_REACH).min(row_hi))
    }
}

/// `s` bounded by the run of one-pair cells next to the Hopf point (ending at `run_end` on
/// the side `dir`); `None` if nothing of it is left.
fn within_run(mut s: Stretch, dir: f64, run_end: f64) -> Option<Stretch> {
    if dir > 0.0 {
        s.hi = s.hi.min(run_end);
    } else {
        s.lo = s.lo.max(run_end);
    }
    (s.lo <= s.hi).then_some(s)
}

/// The plans of every `mu_o` row of `grid`, in row order, with the column walks'
/// decisions ([`column_walks`]) and the cycles continued along the columns
/// ([`column_coexistence`]). Rows in parallel, then columns; each plan depends on its row
/// only and each walk on its column and the plans, so the result is the same for any
/// thread count.
pub fn row_plans(base: &MapBase, grid: &Grid) -> Vec<RowPlan> {
    use rayon::prelude::*;
    let omega = grid.omega.values();
    let mu = grid.mu_o.values();
    let mut plans: Vec<RowPlan> = mu.par_iter().map(|&m| row_plan(base, m, &omega)).collect();
    column_walks(base, &omega, &mu, &mut plans);
    column_coexistence(base, &omega, &mu, &mut plans);
    plans
}

/// The plan of the row of cell `k` of `grid` (omega runs fastest).
pub fn plan_of_cell<'a>(plans: &'a [RowPlan], grid: &Grid, k: usize) -> Option<&'a RowPlan> {
    plans.get(k / grid.omega.n)
}

// ---- Coexistence with period-doubled orbits (issue 18 item 2) ----

/// A stretch of a row on which a period-doubled orbit, continued from a `PD` of a row's
/// cycle branch, is stable and in contact ([`doubled_stretches`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DoubledStretch {
    /// Where, and the Hopf point of the period-1 branch it descends from.
    pub stretch: Stretch,
    /// The `PD` the orbit was born at (on the period-1 branch, or on a doubled one for
    /// period 4).
    pub pd_omega: f64,
    /// Its period in units of the period-1 cycle's: 2 or 4.
    pub multiple: u32,
}

/// Points of all the doubled branches continued from one period-1 branch
/// ([`doubled_stretches`]): a bound on the cost (fewer points only leave fewer
/// `coexisting_cycle = true` cells; nothing else reads them). Fig. 6(b) at 100 x 100: a
/// simple doubled branch from its `PD` to the row's range end takes 21 to 41 points; a
/// doubled branch that closes on itself (mu_o 0.22, 0.23, where two Hopf points of the
/// row share a period-1 branch) over 100.
const DOUBLED_POINTS: usize = 60;

/// Two `PD` points closer than this in `Omega` are the same ([`doubled_stretches`]; the
/// engine locates them to 1e-9).
const PD_SAME: f64 = 1e-6;

/// Largest period multiple continued ([`doubled_stretches`]): from a `PD` of a doubled
/// branch the period-4 orbit, no further.
const DOUBLED_MAX_MULTIPLE: u32 = 4;

/// Amplitude of the first doubled orbit at a `PD` ([`start_at_pd`]; as `jeffcott continue
/// cycles --from-branch --at PD`).
const DOUBLED_START_AMPLITUDE: f64 = 0.02;

/// The stretches of the row where a period-doubled orbit is stable (every non-trivial
/// multiplier of its own monodromy, saltation included, inside the unit circle) and in
/// contact (`F_n > 0` over its whole period): from each located `PD` of the period-1
/// branch `b` the doubled orbit's branch ([`start_at_pd`], then the engine as for `b`,
/// `GR` terminal) over `range` (the row's branch range), and from each `PD` of a doubled
/// branch the period-4 one, at most [`DOUBLED_POINTS`] points in all. A stretch is a run
/// of stable points in contact within one smooth piece; its ends are decided at the grid
/// nodes `nodes` ([`reach_nodes`]: the orbit solved at each node between the run's end
/// point and its neighbour, kept while its own multipliers are inside the circle and its
/// `F_n` positive), so the special points that end it (the orbit's `NS` or `PD`, located
/// by the engine; its grazing `GR`, which ends the branch) and the step positions between
/// are resolved at the cells themselves. A run that starts at the branch's first point
/// is refined towards the `PD` (the period-1 orbit traversed twice: the doubled branch
/// emanates from it). Only `coexisting_cycle` reads these stretches: no region depends on
/// them (rule "P", docs/maps.md: the perturbed equilibrium's orbit does not follow the
/// doubled orbit a few cells past the `PD`).
pub(crate) fn doubled_stretches(
    sys: &RigidCycles,
    b: &CycleBranch,
    (lo, hi): (f64, f64),
    nodes: &[f64],
    hopf_omega: f64,
    known: &[DoubledStretch],
) -> Vec<DoubledStretch> {
    let pds = |br: &CycleBranch, m: u32| -> Vec<(CyclePoint, u32)> {
        br.points
            .iter()
            .enumerate()
            .filter(|(k, q)| *k > 0 && q.label == "PD" && q.p > lo && q.p < hi)
            .map(|(_, q)| (q.clone(), m))
            .collect()
    };
    let mut todo = pds(b, 2);
    let mut out: Vec<DoubledStretch> = Vec::new();
    let mut done: Vec<f64> = known.iter().map(|d| d.pd_omega).collect();
    let mut budget = DOUBLED_POINTS;
    let mut i = 0;
    while i < todo.len() && budget >= 2 {
        let (pd, m) = todo[i].clone();
        i += 1;
        // The same PD met again (a branch that passes it twice, or two Hopf points of the
        // row joined by one branch): its doubled branch is known.
        if done.iter().any(|&w| (w - pd.p).abs() < PD_SAME) {
            continue;
        }
        done.push(pd.p);
        let Ok(start) = start_at_pd(sys, &pd.u, pd.p, DOUBLED_START_AMPLITUDE) else {
            continue;
        };
        let mut set = settings(lo, hi, 1.0);
        set.max_points = budget;
        let Ok(d) = continue_cycles(sys, &start, &set) else {
            continue;
        };
        budget = budget.saturating_sub(d.points.len());
        out.extend(
            doubled_runs(sys, &d, &pd, nodes)
                .into_iter()
                .map(|(lo, hi)| DoubledStretch {
                    stretch: stretch((lo, hi), hopf_omega),
                    pd_omega: pd.p,
                    multiple: m,
                }),
        );
        if 2 * m <= DOUBLED_MAX_MULTIPLE {
            todo.extend(pds(&d, 2 * m));
        }
    }
    out
}

/// The stable-in-contact runs of the doubled branch `d` born at `pd`, their ends refined
/// at the grid nodes ([`doubled_stretches`]): `(lo, hi)` in `Omega`.
fn doubled_runs(
    sys: &RigidCycles,
    d: &CycleBranch,
    pd: &CyclePoint,
    nodes: &[f64],
) -> Vec<(f64, f64)> {
    let good = |i: &CycleInfo| i.floquet.n_unstable() == 0 && i.f_n_min > 0.0;
    let ok = |_: f64, i: &CycleInfo| good(i);
    let pts = &d.points;
    // The doubled branch's limit at the PD: the period-1 orbit traversed twice.
    let mut twice = pd.clone();
    twice.u[4] *= 2.0;
    let reach = |from: &CyclePoint, to: &CyclePoint| reach_nodes(sys, nodes, from, to, &ok);
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for (k, q) in pts.iter().enumerate() {
        let extend = good(&q.info)
            && runs
                .last()
                .is_some_and(|&(_, last)| last + 1 == k && !d.kinks.contains(&k));
        if extend {
            runs.last_mut().unwrap().1 = k;
        } else if good(&q.info) {
            runs.push((k, k));
        }
    }
    runs.into_iter()
        .map(|(first, last)| {
            let (mut a, mut z) = (pts[first].p.min(pts[last].p), pts[first].p.max(pts[last].p));
            let mut widen = |w: Option<f64>| {
                if let Some(w) = w {
                    a = a.min(w);
                    z = z.max(w);
                }
            };
            if first == 0 {
                widen(reach(&pts[0], &twice));
            } else if !d.kinks.contains(&first) {
                widen(reach(&pts[first], &pts[first - 1]));
            }
            if last + 1 < pts.len() && !d.kinks.contains(&(last + 1)) {
                widen(reach(&pts[last], &pts[last + 1]));
            }
            (a, z)
        })
        .collect()
}
