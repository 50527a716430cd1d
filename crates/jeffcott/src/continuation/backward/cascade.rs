//! The period-doubling cascade of the backward whirl along one parameter, followed
//! automatically, and the intervals where stable cycles coexist (`jeffcott continue
//! backward-whirl-cascade`).
//!
//! The period-1 branch is continued from the rolling start ([`continue_backward`]); at
//! every `PD` of a branch the doubled branch is switched onto ([`continue_backward_at_pd`]),
//! down to `depth` doublings, each branch within the same bounds, the `PD`s of one
//! generation in parallel (rayon). A `PD` where a sibling taken before it ends by merging
//! ([`super::doubling`]: the bubble's other end, within [`SAME_PD`]) is dropped, so a bubble
//! is listed once; the result is that of taking the `PD`s one after the other.
//!
//! **Stable segments.** Each branch is cut into runs of consecutive points without a
//! non-trivial multiplier outside the unit circle, each run split where the parameter turns
//! (a fold inside a run): a segment is such a run's parameter interval. A located `PD` or
//! `LPC` (a point of the branch, its critical multiplier on the unit circle to rounding)
//! ends the run it closes and starts the next, so a segment ends at the located point where
//! stability changes; elsewhere (a kink of the branch, its last point) at the branch's
//! resolution.
//!
//! **Coexistence.** Where two or more segments overlap, two stable cycles exist at the same
//! parameter, unless they are one cycle: segments of the same turns whose periods and
//! smallest normal forces agree at the overlap's midpoint to [`SAME_CYCLE`] (linear
//! interpolation along each segment) count once (a branch that runs a loop twice, the orbit
//! shifted by some turns, or one cycle family reached from two `PD`s). The
//! overlaps are reported as intervals with the segments present.

use super::branch::{backward_rows, continue_backward, BackwardBranch, BackwardPoint};
use super::doubling::{continue_backward_at_pd, PdPoint};
use crate::continuation::arclength::{EndReason, Settings};
use crate::continuation::periodic::rigid::CycleParam;
use crate::params::Params;
use rayon::prelude::*;
use serde::Serialize;

/// Relative distance in the parameter within which a `PD` is the end of a bubble already
/// computed (a merged branch's last point lies within about 1e-6 of the `PD` it met).
pub const SAME_PD: f64 = 1e-5;

/// Relative difference of the periods and of the smallest normal forces below which two
/// overlapping stable segments of the same turns are one cycle. Both are invariants of the
/// orbit (a copy shifted by some turns has other section points but the same period and
/// `F_n` range); each is interpolated linearly between a segment's points, whose spacing
/// (up to about 1e-3 in `Omega` on Fig. 9's rows) limits the comparison to about this.
pub const SAME_CYCLE: f64 = 1e-3;

/// One branch of the cascade.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CascadeBranch {
    /// Its index in [`Cascade::branches`].
    pub index: usize,
    /// The branch it was switched from (`None`: the period-1 branch).
    pub parent: Option<usize>,
    /// The parameter of the parent's `PD` it was switched at.
    pub switched_at: Option<f64>,
    /// Doublings from the period-1 branch.
    pub generation: usize,
    /// The branch.
    pub branch: BackwardBranch,
}

/// A parameter interval along which a branch's cycles are stable.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StableSegment {
    /// The branch's index.
    pub branch: usize,
    /// Turns of the drive phase per period.
    pub turns: usize,
    /// Lower end.
    pub from: f64,
    /// Upper end.
    pub to: f64,
    /// The points `(p, period, f_n_min)` of the run, in the branch's order.
    #[serde(skip)]
    pub points: Vec<(f64, f64, f64)>,
}

impl StableSegment {
    /// The period and the smallest `F_n` at `p` by linear interpolation between the run's
    /// points.
    pub fn at(&self, p: f64) -> (f64, f64) {
        let pts = &self.points;
        for w in pts.windows(2) {
            let ((p0, t0, f0), (p1, t1, f1)) = (w[0], w[1]);
            if (p - p0) * (p - p1) <= 0.0 {
                if p1 == p0 {
                    return (t0, f0);
                }
                let r = (p - p0) / (p1 - p0);
                return (t0 + (t1 - t0) * r, f0 + (f1 - f0) * r);
            }
        }
        pts.first().map_or((f64::NAN, f64::NAN), |q| (q.1, q.2))
    }

    /// The period at `p` ([`StableSegment::at`]).
    pub fn period_at(&self, p: f64) -> f64 {
        self.at(p).0
    }
}

/// An interval where stable cycles of two or more segments coexist.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Coexistence {
    /// Lower end.
    pub from: f64,
    /// Upper end.
    pub to: f64,
    /// Indices into [`Cascade::segments`] of the distinct cycles present.
    pub segments: Vec<usize>,
    /// Their turns, in the same order.
    pub turns: Vec<usize>,
}

/// A `PD` where no doubled branch was computed, and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CascadeFailure {
    /// The branch of the `PD`.
    pub branch: usize,
    /// Its parameter value.
    pub at: f64,
    /// Why.
    pub reason: String,
}

/// The cascade.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cascade {
    /// The continued parameter.
    pub param: CycleParam,
    /// The branches, the period-1 branch first, each after its parent.
    pub branches: Vec<CascadeBranch>,
    /// The stable segments of every branch.
    pub segments: Vec<StableSegment>,
    /// Where stable cycles coexist, ascending.
    pub coexistence: Vec<Coexistence>,
    /// `PD`s not switched at.
    pub failures: Vec<CascadeFailure>,
}

/// One row of `branches.csv`: the branch, then the columns of a branch's `branch.csv`
/// ([`super::branch::BackwardRow`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CascadeRow {
    /// The branch's index.
    pub branch: usize,
    /// The branch it was switched from (empty for the period-1 branch).
    pub parent: Option<usize>,
    /// Turns per period.
    pub turns: usize,
    /// Point index along the branch.
    pub pt: usize,
    /// Drive speed.
    pub omega: f64,
    /// Friction coefficient.
    pub mu_o: f64,
    /// Empty or `SS`, `LO`, `PD`, `LPC`, `GS`, `EP`.
    #[serde(rename = "type")]
    pub kind: String,
    /// `pure-stick`, `stick-slip` or `slip`.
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

/// One row of `coexistence.csv`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CoexistenceRow {
    /// Lower end.
    pub from: f64,
    /// Upper end.
    pub to: f64,
    /// Turns of the distinct stable cycles present, `;`-separated.
    pub turns: String,
    /// Their branches, `;`-separated.
    pub branches: String,
}

/// A labelled point of a branch in `cascade.json` (what a switch at it reads).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpecialSummary {
    /// The label.
    #[serde(rename = "type")]
    pub kind: String,
    /// Point index.
    pub pt: usize,
    /// Drive speed.
    pub omega: f64,
    /// Friction coefficient.
    pub mu_o: f64,
    /// Period `T`.
    pub period: f64,
    /// Parameter value.
    pub p: f64,
    /// `(z0, T)`.
    pub u: Vec<f64>,
    /// Whether the section point sticks.
    pub stick_start: bool,
}

/// A branch in `cascade.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BranchSummary {
    /// Its index.
    pub branch: usize,
    /// The branch it was switched from.
    pub parent: Option<usize>,
    /// The parent's `PD` it was switched at.
    pub switched_at: Option<f64>,
    /// Doublings from the period-1 branch.
    pub generation: usize,
    /// Turns per period.
    pub turns: usize,
    /// Why it ended.
    pub end: EndReason,
    /// Number of points.
    pub points: usize,
    /// Its labelled points.
    pub special_points: Vec<SpecialSummary>,
}

fn join(v: impl IntoIterator<Item = usize>) -> String {
    v.into_iter()
        .map(|t| t.to_string())
        .collect::<Vec<_>>()
        .join(";")
}

impl Cascade {
    /// Every branch's rows, branch by branch.
    pub fn rows(&self) -> Vec<CascadeRow> {
        let mut out = Vec::new();
        for b in &self.branches {
            for r in backward_rows(&b.branch) {
                out.push(CascadeRow {
                    branch: b.index,
                    parent: b.parent,
                    turns: b.branch.turns,
                    pt: r.pt,
                    omega: r.omega,
                    mu_o: r.mu_o,
                    kind: r.kind,
                    motion: r.motion,
                    stable: r.stable,
                    period: r.period,
                    stick_fraction: r.stick_fraction,
                    f_n_min: r.f_n_min,
                    max_multiplier: r.max_multiplier,
                });
            }
        }
        out
    }

    /// The coexistence intervals as rows.
    pub fn coexistence_rows(&self) -> Vec<CoexistenceRow> {
        self.coexistence
            .iter()
            .map(|x| CoexistenceRow {
                from: x.from,
                to: x.to,
                turns: join(x.turns.iter().copied()),
                branches: join(x.segments.iter().map(|&k| self.segments[k].branch)),
            })
            .collect()
    }

    /// The branches as `cascade.json` lists them.
    pub fn summaries(&self) -> Vec<BranchSummary> {
        self.branches
            .iter()
            .map(|b| {
                let special_points = backward_rows(&b.branch)
                    .into_iter()
                    .filter(|r| !r.kind.is_empty())
                    .map(|r| {
                        let q = &b.branch.points[r.pt];
                        SpecialSummary {
                            kind: r.kind,
                            pt: r.pt,
                            omega: r.omega,
                            mu_o: r.mu_o,
                            period: r.period,
                            p: q.p,
                            u: q.u.clone(),
                            stick_start: q.stick_start,
                        }
                    })
                    .collect();
                BranchSummary {
                    branch: b.index,
                    parent: b.parent,
                    switched_at: b.switched_at,
                    generation: b.generation,
                    turns: b.branch.turns,
                    end: b.branch.end.clone(),
                    points: b.branch.points.len(),
                    special_points,
                }
            })
            .collect()
    }
}

/// The `PD` point `q` of `b` as the start of a switch.
pub fn pd_of(b: &BackwardBranch, q: &BackwardPoint) -> PdPoint {
    PdPoint {
        base: b.base,
        param: b.param,
        turns: b.turns,
        p: q.p,
        u: q.u.clone(),
        stick_start: q.stick_start,
    }
}

/// Whether the `PD` at `p` of branch `parent` is the end of one of its children's
/// bubbles (or where a child was switched at).
fn known(branches: &[CascadeBranch], parent: usize, p: f64) -> bool {
    branches
        .iter()
        .filter(|c| c.parent == Some(parent))
        .any(|c| {
            let merged = c.branch.end
                == EndReason::Terminal {
                    label: "merge".into(),
                };
            let last = c.branch.points.last().map_or(f64::NAN, |q| q.p);
            c.switched_at == Some(p) || (merged && (last - p).abs() <= SAME_PD * (1.0 + p.abs()))
        })
}

/// Largest `depth` of [`backward_cascade`].
pub const MAX_DEPTH: usize = 6;

/// Largest `max_branches` of [`backward_cascade`].
pub const MAX_BRANCHES: usize = 64;

/// `depth` in 1..=[`MAX_DEPTH`] and `max_branches` in 1..=[`MAX_BRANCHES`]; the errors name
/// `--depth` and `--max-branches`.
pub fn check_options(depth: usize, max_branches: usize) -> Result<(), String> {
    if !(1..=MAX_DEPTH).contains(&depth) {
        return Err(format!("invalid --depth {depth}: must be 1 to {MAX_DEPTH}"));
    }
    if !(1..=MAX_BRANCHES).contains(&max_branches) {
        return Err(format!(
            "invalid --max-branches {max_branches}: must be 1 to {MAX_BRANCHES}"
        ));
    }
    Ok(())
}

/// Follow the cascade from the rolling start at `range.0` towards `range.1`, switching at
/// every `PD` down to `depth` doublings, at most `max_branches` branches (module doc;
/// [`check_options`] first).
pub fn backward_cascade(
    base: &Params,
    param: CycleParam,
    range: (f64, f64),
    depth: usize,
    set: &Settings,
    max_branches: usize,
) -> Result<Cascade, String> {
    check_options(depth, max_branches)?;
    let b0 = continue_backward(base, param, range.0, range.1, set, 40)?;
    let mut branches = vec![CascadeBranch {
        index: 0,
        parent: None,
        switched_at: None,
        generation: 0,
        branch: b0,
    }];
    let mut failures = Vec::new();
    // Generation by generation: every PD of the generation's branches is switched at in
    // parallel, then the results are taken in order (branch, then PD along it), as one
    // after the other would take them: a PD that a sibling taken before it ends at is
    // dropped (its branch was computed for nothing), the budget counts taken branches.
    let mut first = 0;
    while first < branches.len() {
        let last = branches.len();
        let cands: Vec<(usize, BackwardPoint)> = (first..last)
            .filter(|&i| branches[i].generation < depth)
            .flat_map(|i| {
                branches[i]
                    .branch
                    .points
                    .iter()
                    .filter(|q| q.label == "PD")
                    .map(move |q| (i, q.clone()))
                    .collect::<Vec<_>>()
            })
            .collect();
        let results: Vec<Result<BackwardBranch, String>> = cands
            .par_iter()
            .map(|(i, q)| continue_backward_at_pd(&pd_of(&branches[*i].branch, q), range, set, 40))
            .collect();
        for ((i, q), r) in cands.into_iter().zip(results) {
            if known(&branches, i, q.p) {
                continue;
            }
            if branches.len() >= max_branches {
                failures.push(CascadeFailure {
                    branch: i,
                    at: q.p,
                    reason: format!("the budget of {max_branches} branches is spent"),
                });
                continue;
            }
            match r {
                Ok(b) => {
                    let index = branches.len();
                    let generation = branches[i].generation + 1;
                    branches.push(CascadeBranch {
                        index,
                        parent: Some(i),
                        switched_at: Some(q.p),
                        generation,
                        branch: b,
                    });
                }
                Err(reason) => failures.push(CascadeFailure {
                    branch: i,
                    at: q.p,
                    reason,
                }),
            }
        }
        first = last;
    }
    let segments: Vec<StableSegment> = branches.iter().flat_map(stable_segments).collect();
    let coexistence = coexistence(&segments);
    Ok(Cascade {
        param,
        branches,
        segments,
        coexistence,
        failures,
    })
}

/// The stable segments of a branch (module doc).
pub fn stable_segments(c: &CascadeBranch) -> Vec<StableSegment> {
    let mut out = Vec::new();
    let mut run: Vec<(f64, f64, f64)> = Vec::new();
    let flush = |run: &mut Vec<(f64, f64, f64)>, out: &mut Vec<StableSegment>| {
        if run.len() >= 2 {
            let (lo, hi) = run
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                    (a.min(q.0), b.max(q.0))
                });
            if hi > lo {
                out.push(StableSegment {
                    branch: c.index,
                    turns: c.branch.turns,
                    from: lo,
                    to: hi,
                    points: std::mem::take(run),
                });
            }
        }
        run.clear();
    };
    for q in &c.branch.points {
        // A located PD or LPC is where stability changes: it ends the run before it and
        // may start the next (its own multipliers are on the unit circle to rounding).
        if q.label == "PD" || q.label == "LPC" {
            if !run.is_empty() {
                run.push((q.p, q.info.period, q.info.f_n_min));
            }
            flush(&mut run, &mut out);
            run.push((q.p, q.info.period, q.info.f_n_min));
            continue;
        }
        if q.info.floquet.n_unstable() > 0 {
            flush(&mut run, &mut out);
            continue;
        }
        // A fold inside the run: the parameter turns; start a new segment at the fold.
        if run.len() >= 2 {
            let (a, b) = (run[run.len() - 2].0, run[run.len() - 1].0);
            if (b - a) * (q.p - b) < 0.0 {
                let last = run[run.len() - 1];
                flush(&mut run, &mut out);
                run.push(last);
            }
        }
        run.push((q.p, q.info.period, q.info.f_n_min));
    }
    flush(&mut run, &mut out);
    out
}

/// The intervals where two or more distinct stable cycles exist (module doc).
pub fn coexistence(segments: &[StableSegment]) -> Vec<Coexistence> {
    let mut ends: Vec<f64> = segments.iter().flat_map(|s| [s.from, s.to]).collect();
    ends.sort_by(f64::total_cmp);
    ends.dedup();
    let mut out: Vec<Coexistence> = Vec::new();
    for w in ends.windows(2) {
        let (a, b) = (w[0], w[1]);
        let m = 0.5 * (a + b);
        let mut present: Vec<usize> = Vec::new();
        for (k, s) in segments.iter().enumerate() {
            if !(s.from <= a && s.to >= b) {
                continue;
            }
            let same = present.iter().any(|&j| {
                let o = &segments[j];
                let ((t0, f0), (t1, f1)) = (o.at(m), s.at(m));
                o.turns == s.turns
                    && (t0 - t1).abs() <= SAME_CYCLE * t0.abs()
                    && (f0 - f1).abs() <= SAME_CYCLE * (1.0 + f0.abs())
            });
            if !same {
                present.push(k);
            }
        }
        if present.len() < 2 {
            continue;
        }
        match out.last_mut() {
            Some(c) if c.to == a && c.segments == present => c.to = b,
            _ => out.push(Coexistence {
                from: a,
                to: b,
                turns: present.iter().map(|&k| segments[k].turns).collect(),
                segments: present,
            }),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(branch: usize, turns: usize, pts: &[(f64, f64)]) -> StableSegment {
        StableSegment {
            branch,
            turns,
            from: pts.iter().map(|q| q.0).fold(f64::INFINITY, f64::min),
            to: pts.iter().map(|q| q.0).fold(f64::NEG_INFINITY, f64::max),
            points: pts.iter().map(|&(p, t)| (p, t, 1.0)).collect(),
        }
    }

    #[test]
    fn overlapping_segments_of_distinct_cycles_coexist_and_one_cycle_counts_once() {
        let one = seg(0, 1, &[(0.21, 2.7), (0.20, 2.9)]);
        let two = seg(1, 2, &[(0.18, 6.5), (0.205, 5.8)]);
        // The same period-2 cycle again (a loop run twice): the same periods.
        let again = seg(2, 2, &[(0.19, 6.22), (0.205, 5.8)]);
        let four = seg(3, 4, &[(0.179, 13.1), (0.1805, 13.07)]);
        let c = coexistence(&[one, two.clone(), again, four]);
        let got: Vec<(f64, f64, Vec<usize>)> =
            c.iter().map(|c| (c.from, c.to, c.turns.clone())).collect();
        assert_eq!(
            got,
            vec![(0.18, 0.1805, vec![2, 4]), (0.20, 0.205, vec![1, 2])]
        );
        assert!((two.period_at(0.1925) - 6.15).abs() < 1e-12);
        // The same turns and periods but another smallest F_n: another cycle.
        let mut other = seg(4, 2, &[(0.19, 6.22), (0.205, 5.8)]);
        other.points.iter_mut().for_each(|q| q.2 = 1.5);
        let c = coexistence(&[two, other]);
        assert_eq!(c.len(), 1);
        assert_eq!(
            (c[0].from, c[0].to, c[0].turns.clone()),
            (0.19, 0.205, vec![2, 2])
        );
    }
}
