//! The backward-whirl branch in one parameter (`Omega` or `mu_o`): the pseudo-arclength
//! engine ([`crate::continuation::arclength`]) on the shooting problem of
//! [`super::shooting`], with the test functions
//!
//! - `SS`: stick-slip onset, [`BackwardInfo::ss_test`] (`1 - max |mu_needed| / mu_o` on a
//!   pure-stick cycle, minus the slip fraction on a stick-slip one);
//! - `LO`: lift-off, the orbit's smallest `F_n` (terminal: the rigid model stops holding);
//! - `PD`: `prod (1 + mu_i)` over the non-trivial multipliers;
//! - `LPC`: `dp/ds`;
//! - `GS` (not an engine test): grazing-sliding, the stick-slip cycle's stick interval
//!   vanishes and it meets a pure-slip cycle ([`super::grazing_branch`]: located on the slip
//!   cycle, `min s v_rel = 0`; the branch goes on on the admissible slip cycle).
//!
//! # Changes of the segment sequence
//!
//! The shooting problem never fixes the mode sequence: each flow evaluation finds its
//! switches by events, so a new slip or stick segment (at `SS`, or a slip interval that
//! splits) is simply met. Where the sequence changes, the shooting map is only piecewise
//! smooth and its Jacobian jumps; the engine's step halving may stall there. The branch
//! then goes on with a new piece: at the last point, the shooting problem is posed again
//! (the section point's mode re-decided: a stick-slip cycle whose section point moved from
//! stick into slip needs the other formulation) and solved at fixed parameter, first at the
//! last point's value, then stepped past the kink by [`KINK_STEPS`]. Every change of the
//! sequence between consecutive points is recorded ([`SequenceChange`]); a special point
//! whose test changed sign across a piece boundary is located by bisection in the
//! parameter, each trial solved at fixed parameter.

use super::grazing_branch::{at_grazing, insert_gs_rows, through_gs};
use super::shooting::{cycle_info, solve_cycle, BackwardFlow, BackwardInfo, Motion};
use crate::continuation::arclength::{
    continue_branch, Branch, EndReason, Settings, Start, TestFunctions,
};
use crate::continuation::periodic::branch::pd_test;
use crate::continuation::periodic::orbit::OrbitOptions;
use crate::continuation::periodic::rigid::CycleParam;
use crate::continuation::periodic::shooting::{newton_fixed_p, Shooting};
use crate::continuation::ContinuationError;
use crate::dynamics::backward::{backward_cycle, BackwardRegion, BackwardSettings};
use crate::params::Params;
use crate::stick_slip::Mode;
use serde::Serialize;

/// Test-function names, in order.
pub const BACKWARD_TESTS: [&str; 4] = ["SS", "LO", "PD", "LPC"];

/// Parameter steps tried, smallest first, to step past a kink of the branch.
pub const KINK_STEPS: [f64; 5] = [1e-5, 1e-4, 1e-3, 1e-2, 3e-2];

/// Newton tolerance at fixed parameter (relative step; the orbit integration at rtol
/// 1e-11 limits the fixed point to about 1e-10).
const FIXED_TOL: f64 = 1e-10;

/// The branch's test functions.
pub struct BackwardTests;

impl TestFunctions<Shooting<BackwardFlow>> for BackwardTests {
    fn names(&self) -> Vec<String> {
        BACKWARD_TESTS.iter().map(|s| s.to_string()).collect()
    }
    fn eval(
        &self,
        prob: &Shooting<BackwardFlow>,
        u: &[f64],
        p: f64,
        tangent: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        let info = cycle_info(&prob.0, u, p)?;
        Ok(test_values(&info, tangent[5]))
    }
    fn terminal(&self, k: usize) -> bool {
        k == 1
    }
}

fn test_values(info: &BackwardInfo, dp_ds: f64) -> Vec<f64> {
    vec![info.ss_test(), info.f_n_min, pd_test(&info.floquet), dp_ds]
}

/// One point of the branch.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BackwardPoint {
    /// Parameter value.
    pub p: f64,
    /// `(z0, T)`.
    pub u: Vec<f64>,
    /// Empty or the special point's label.
    pub label: String,
    /// Whether the section point sticks (the formulation of the shooting problem).
    pub stick_start: bool,
    /// The cycle's numbers.
    pub info: BackwardInfo,
}

/// A change of the mode sequence between two consecutive points.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SequenceChange {
    /// Index of the point after the change.
    pub at: usize,
    /// Parameter values of the two points.
    pub between: (f64, f64),
    /// Mode sequences before and after (mode at the section point, then after each switch).
    pub from: Vec<&'static str>,
    /// After.
    pub to: Vec<&'static str>,
}

/// A continued backward-whirl branch.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BackwardBranch {
    /// The other parameters.
    pub base: Params,
    /// Which one varies.
    pub param: CycleParam,
    /// Turns of the drive phase per period.
    pub turns: usize,
    /// Points in order, special points among them with their labels.
    pub points: Vec<BackwardPoint>,
    /// Indices into `points` of the first point of each piece after the first.
    pub pieces: Vec<usize>,
    /// The changes of the mode sequence.
    pub sequence_changes: Vec<SequenceChange>,
    /// Why the branch ended.
    pub end: EndReason,
}

/// The start of a branch at `p`: the cycle reached from the rolling start (direct
/// iteration, then Newton shooting: [`backward_cycle`]), solved again on the shooting
/// problem. Fails where the rolling start lifts off or no cycle is found.
pub fn start_cycle(
    base: &Params,
    param: CycleParam,
    p: f64,
) -> Result<(BackwardFlow, Vec<f64>), String> {
    let mut prm = param.set(base, p);
    prm.friction.sign = crate::SignModel::Exact;
    prm.validate().map_err(|e| e.to_string())?;
    let c = backward_cycle(&prm, &BackwardSettings::default());
    if !matches!(
        c.region,
        BackwardRegion::PureStick | BackwardRegion::StickSlip | BackwardRegion::Slip
    ) {
        return Err(format!(
            "the rolling start reaches no cycle in contact at {} = {p} ({}{})",
            param.name(),
            c.region.name(),
            c.error.map(|e| format!(": {e}")).unwrap_or_default()
        ));
    }
    let z = [c.steady.z[0], c.steady.z[1], c.steady.z[2], c.steady.z[3]];
    let s = solve_cycle(
        &prm,
        &z,
        c.steady.cycle_time,
        c.steady.period,
        &OrbitOptions::default(),
        FIXED_TOL,
    )
    .map_err(|e| format!("Newton shooting failed at {} = {p}: {e}", param.name()))?;
    let flow = BackwardFlow::new(prm, param, s.flow.turns, s.flow.stick_start);
    Ok((flow, s.u))
}

pub(crate) fn point(
    flow: &BackwardFlow,
    u: &[f64],
    p: f64,
    label: &str,
) -> Result<BackwardPoint, String> {
    let info = cycle_info(flow, u, p).map_err(|e| e.to_string())?;
    Ok(BackwardPoint {
        p,
        u: u.to_vec(),
        label: label.to_string(),
        stick_start: flow.stick_start,
        info,
    })
}

/// `flow` with the section point's formulation `stick`, and `u` adapted to it.
fn posed(flow: &BackwardFlow, stick: bool, u: &[f64], p: f64) -> (BackwardFlow, Vec<f64>) {
    let mut f = flow.clone();
    f.stick_start = stick;
    let mut u = u.to_vec();
    if stick {
        let prm = flow.param.set(&flow.base, p);
        u[2] = -(prm.omega + u[3]) * prm.r_over_delta;
    }
    (f, u)
}

/// Solve at fixed `p` from `(flow, u)`, either formulation of the section point (the
/// current one first).
pub(crate) fn solve_at(flow: &BackwardFlow, u: &[f64], p: f64) -> Option<(BackwardFlow, Vec<f64>)> {
    for stick in [flow.stick_start, !flow.stick_start] {
        let (f, u0) = posed(flow, stick, u, p);
        if let Ok((u1, _)) = newton_fixed_p(&Shooting(f.clone()), &u0, p, FIXED_TOL, 12) {
            if cycle_info(&f, &u1, p).is_ok() {
                return Some((f, u1));
            }
        }
    }
    None
}

/// Continue the backward whirl from `p0` towards `p1` (`set`'s bounds and direction are
/// taken from them); at most `max_pieces` pieces (see the module doc).
pub fn continue_backward(
    base: &Params,
    param: CycleParam,
    p0: f64,
    p1: f64,
    set: &Settings,
    max_pieces: usize,
) -> Result<BackwardBranch, String> {
    let (flow, u) = start_cycle(base, param, p0)?;
    let mut set = *set;
    let dir = if p1 >= p0 { 1.0 } else { -1.0 };
    // The start's side of the range widened by a rounding margin: the engine's correction
    // of the start at fixed parameter can leave it an ulp outside (Omega 1.1800000000000002
    // for `--range 1.18:1`), and the bound's crossing on the first step then ended the
    // branch at once (two points, `EP` both).
    let margin = 1e-12 * (1.0 + p0.abs());
    set.p_min = p0.min(p1) - if dir > 0.0 { margin } else { 0.0 };
    set.p_max = p0.max(p1) + if dir < 0.0 { margin } else { 0.0 };
    set.direction = dir;
    let start = Start {
        u,
        p: p0,
        tangent: None,
    };
    continue_from(base, param, flow, start, &set, max_pieces)
}

/// Continue from `start` on `flow`'s shooting problem within `set`'s bounds, first in
/// `set.direction` (or along `start.tangent` when it is given); at most `max_pieces`
/// pieces (module doc).
pub(crate) fn continue_from(
    base: &Params,
    param: CycleParam,
    mut flow: BackwardFlow,
    mut start: Start,
    set: &Settings,
    max_pieces: usize,
) -> Result<BackwardBranch, String> {
    let set = *set;
    let turns = flow.turns;
    let mut points: Vec<BackwardPoint> = Vec::new();
    let mut pieces = Vec::new();
    let mut end = EndReason::MaxPoints;
    // The direction the branch moves in the parameter at its last point: a new piece goes
    // on that way (past a fold it is the opposite of the first direction, which would send
    // the piece back down the branch it came from, to the fold again).
    let mut moving = match &start.tangent {
        Some(t) if t[t.len() - 1] != 0.0 => t[t.len() - 1].signum(),
        _ => set.direction,
    };
    for piece in 0..max_pieces.max(1) {
        let mut s = set;
        s.direction = moving;
        s.max_points = set.max_points.saturating_sub(points.len()).max(2);
        let prob = Shooting(flow.clone());
        let raw: Branch = match continue_branch(&prob, &BackwardTests, &start, &s) {
            Ok(r) => r,
            Err(e) if piece == 0 => {
                return Err(format!(
                    "cannot start at {} = {}: {e}",
                    param.name(),
                    start.p
                ))
            }
            Err(e) => {
                // A later piece that cannot start ends the branch where it got to.
                end = EndReason::StepFailed {
                    ds: 0.0,
                    reason: format!("no new piece at {} = {}: {e}", param.name(), start.p),
                };
                break;
            }
        };
        if piece > 0 {
            pieces.push(points.len());
        }
        for pt in &raw.points {
            let label = raw
                .specials
                .iter()
                .find(|sp| sp.point == *pt && sp.label != "EP")
                .map(|sp| sp.label.clone())
                .unwrap_or_default();
            // The engine may hand over a located point twice (as the special point and as
            // the point it continues from): keep one row, with the label.
            if let Some(q) = points.last_mut().filter(|q| q.p == pt.p && q.u == pt.u) {
                if q.label.is_empty() {
                    q.label = label;
                }
                continue;
            }
            points.push(point(&flow, &pt.u, pt.p, &label)?);
        }
        end = raw.end.clone();
        if !matches!(end, EndReason::StepFailed { .. }) || points.len() >= set.max_points {
            break;
        }
        // A kink or a change of formulation: pose again at the last point, then step past
        // (in the direction the branch was moving).
        let last = points.last().expect("a piece has points").clone();
        if let Some(prev) = points.iter().rev().nth(1).filter(|q| q.p != last.p) {
            moving = (last.p - prev.p).signum();
        }
        // The stick interval vanishing: through the grazing-sliding point onto the slip
        // cycle (super::grazing_branch).
        if at_grazing(&points) {
            if let Some((gs, f, u1, p, side)) =
                through_gs(base, param, turns, &last, (set.p_min, set.p_max))
            {
                points.push(gs);
                if side == 0.0 {
                    end = EndReason::Terminal { label: "GS".into() };
                    break;
                }
                flow = f;
                start = Start {
                    u: u1,
                    p,
                    tangent: None,
                };
                moving = side;
                continue;
            }
        }
        let mut next = None;
        let (mut fl, mut ul) = (flow.clone(), last.u.clone());
        if let Some((f, u1)) = solve_at(&flow, &last.u, last.p) {
            if f.stick_start != flow.stick_start {
                next = Some((f, u1, last.p));
            } else {
                (fl, ul) = (f, u1);
            }
        }
        if next.is_none() {
            for dp in KINK_STEPS {
                let p = last.p + moving * dp;
                if p < set.p_min || p > set.p_max {
                    break;
                }
                if let Some((f, u1)) = solve_at(&fl, &ul, p) {
                    next = Some((f, u1, p));
                    break;
                }
            }
        }
        match next {
            Some((f, u1, p)) => {
                flow = f;
                start = Start {
                    u: u1,
                    p,
                    tangent: None,
                };
            }
            None => break,
        }
    }
    let mut b = BackwardBranch {
        base: *base,
        param,
        turns,
        points,
        pieces,
        sequence_changes: Vec::new(),
        end,
    };
    locate_across_pieces(&mut b);
    refine_ss(&mut b);
    insert_gs_rows(&mut b);
    b.sequence_changes = sequence_changes(&b.points);
    Ok(b)
}

/// Each `SS` point again, from the pure-stick side: pure-stick and stick-slip cycles
/// coexist near the onset, so the engine's corrector may land on the stick-slip cycle
/// before the pure-stick one reaches `max |mu_needed| = mu_o`, and its sign change of the
/// `SS` test is then where it jumped. Bisection in the parameter between the last
/// pure-stick point and the `SS` point, each trial the pure-stick cycle solved by Newton
/// from the pure-stick end ([`stick_trial`]; a trial that needs more than `mu_o` counts as
/// past the onset), to 1e-10: the point is the last pure-stick cycle, `max |mu_needed| /
/// mu_o = 1` to the bisection's width.
fn refine_ss(b: &mut BackwardBranch) {
    for k in 1..b.points.len() {
        if b.points[k].label != "SS" {
            continue;
        }
        let Some(j) = (0..k).rev().find(|&j| is_pure_stick(&b.points[j])) else {
            continue;
        };
        let mut lo = b.points[j].clone();
        let mut hi_p = b.points[k].p;
        for _ in 0..60 {
            if (hi_p - lo.p).abs() <= 1e-10 * (1.0 + lo.p.abs()) {
                break;
            }
            let p = 0.5 * (lo.p + hi_p);
            match stick_trial(b, &lo.u, p).filter(|&(_, r)| r < 1.0) {
                Some((u, _)) => {
                    lo.p = p;
                    lo.u = u;
                }
                None => hi_p = p,
            }
        }
        let flow = BackwardFlow::new(b.base, b.param, b.turns, true);
        if let Ok(mut q) = point(&flow, &lo.u, lo.p, "SS") {
            if is_pure_stick(&q) {
                q.stick_start = true;
                b.points[k] = q;
            }
        }
    }
}

/// The pure-stick cycle at parameter `p` by Newton from `u`, integrated with the friction
/// limit [`super::curves::STICK_MU`] (the stick field does not depend on `mu_o`, so it
/// never leaves stick, as on the stick-onset curve), and its `max |mu_needed| / mu_o` at
/// the branch's `mu_o`. On the ordinary flow a Newton iterate whose orbit briefly needs
/// more than `mu_o` leaves stick, ends in slip and fails, so that next to the onset
/// (`1 - max |mu_needed| / mu_o` below about 1e-5) the pure-stick cycle would not be found.
fn stick_trial(b: &BackwardBranch, u: &[f64], p: f64) -> Option<(Vec<f64>, f64)> {
    let prm = b.param.set(&b.base, p);
    let base = CycleParam::MuO.set(&prm, super::curves::STICK_MU);
    let flow = BackwardFlow::new(base, CycleParam::Omega, b.turns, true);
    let (u1, _) = newton_fixed_p(&Shooting(flow.clone()), u, prm.omega, FIXED_TOL, 12).ok()?;
    let info = cycle_info(&flow, &u1, prm.omega).ok()?;
    (info.motion == Motion::PureStick)
        .then(|| (u1, info.mu_ratio_max * super::curves::STICK_MU / prm.mu_o()))
}

fn names(m: &[Mode]) -> Vec<&'static str> {
    m.iter().map(|m| m.name()).collect()
}

/// The changes of the mode sequence between consecutive points.
fn sequence_changes(points: &[BackwardPoint]) -> Vec<SequenceChange> {
    (1..points.len())
        .filter(|&k| points[k].info.modes != points[k - 1].info.modes)
        .map(|k| SequenceChange {
            at: k,
            between: (points[k - 1].p, points[k].p),
            from: names(&points[k - 1].info.modes),
            to: names(&points[k].info.modes),
        })
        .collect()
}

/// The test values of a point (`LPC` not evaluated across pieces: `NaN`).
fn tests_of(q: &BackwardPoint) -> Vec<f64> {
    test_values(&q.info, f64::NAN)
}

/// Special points whose test changed sign between the last point of a piece and the first
/// of the next, located by bisection in the parameter (each trial solved at fixed
/// parameter from the nearer end), inserted as rows of their own.
fn locate_across_pieces(b: &mut BackwardBranch) {
    let mut inserted = 0;
    for &k0 in &b.pieces.clone() {
        let k = k0 + inserted;
        if k == 0 || k >= b.points.len() {
            continue;
        }
        let (a, c) = (b.points[k - 1].clone(), b.points[k].clone());
        let (ta, tc) = (tests_of(&a), tests_of(&c));
        for t in 0..3 {
            if !(ta[t] * tc[t] < 0.0) {
                continue;
            }
            if let Some(q) = bisect(b, &a, &c, t) {
                b.points.insert(k, q);
                inserted += 1;
                break;
            }
        }
    }
    let shift: Vec<usize> = b
        .pieces
        .iter()
        .enumerate()
        .map(|(i, &k)| k + i.min(inserted))
        .collect();
    if inserted > 0 {
        b.pieces = shift;
    }
}

/// Bisection of test `t` between points `a` and `c` to `1e-10` in the parameter.
fn bisect(
    b: &BackwardBranch,
    a: &BackwardPoint,
    c: &BackwardPoint,
    t: usize,
) -> Option<BackwardPoint> {
    let flow_of = |q: &BackwardPoint| BackwardFlow::new(b.base, b.param, b.turns, q.stick_start);
    let (mut lo, mut hi) = (a.clone(), c.clone());
    let sign_lo = tests_of(&lo)[t].signum();
    for _ in 0..60 {
        if (hi.p - lo.p).abs() <= 1e-10 * (1.0 + lo.p.abs()) {
            break;
        }
        let p = 0.5 * (lo.p + hi.p);
        let mut found = None;
        for q in [&lo, &hi] {
            if let Some((f, u)) = solve_at(&flow_of(q), &q.u, p) {
                if let Ok(pt) = point(&f, &u, p, "") {
                    found = Some(pt);
                    break;
                }
            }
        }
        let m = found?;
        if tests_of(&m)[t].signum() == sign_lo {
            lo = m;
        } else {
            hi = m;
        }
    }
    // The side where the test is nearer zero (SS: the pure-stick side's touching).
    let mut q = if tests_of(&lo)[t].abs() <= tests_of(&hi)[t].abs() {
        lo
    } else {
        hi
    };
    q.label = BACKWARD_TESTS[t].to_string();
    Some(q)
}

/// One row of `branch.csv`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BackwardRow {
    /// Point index.
    pub pt: usize,
    /// Drive speed.
    pub omega: f64,
    /// Friction coefficient.
    pub mu_o: f64,
    /// Empty or `SS`, `LO`, `PD`, `LPC`, `GS`, `EP`.
    #[serde(rename = "type")]
    pub kind: String,
    /// `pure-stick` or `stick-slip` (or `slip`).
    pub motion: &'static str,
    /// No non-trivial multiplier outside the unit circle.
    pub stable: bool,
    /// Period `T`.
    pub period: f64,
    /// Time in stick over the period.
    pub stick_fraction: f64,
    /// Smallest `F_n` over the orbit.
    pub f_n_min: f64,
    /// Modulus of the largest non-trivial multiplier.
    pub max_multiplier: f64,
}

/// The rows of `branch.csv`: the first and last points are `EP` unless special.
pub fn backward_rows(b: &BackwardBranch) -> Vec<BackwardRow> {
    let n = b.points.len();
    (0..n)
        .map(|k| {
            let q = &b.points[k];
            let prm = b.param.set(&b.base, q.p);
            let f = &q.info.floquet;
            let kind = if q.label.is_empty() && (k == 0 || k + 1 == n) {
                "EP".to_string()
            } else {
                q.label.clone()
            };
            BackwardRow {
                pt: k,
                omega: prm.omega,
                mu_o: prm.mu_o(),
                kind,
                motion: q.info.motion.name(),
                stable: f.n_unstable() == 0,
                period: q.info.period,
                stick_fraction: q.info.stick_fraction,
                f_n_min: q.info.f_n_min,
                max_multiplier: f.max_modulus(),
            }
        })
        .collect()
}

/// Whether a motion is the pure stick of the branch's `SS` test.
pub fn is_pure_stick(q: &BackwardPoint) -> bool {
    q.info.motion == Motion::PureStick
}
