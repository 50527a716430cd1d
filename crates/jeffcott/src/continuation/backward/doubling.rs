//! Branch switching at a period doubling of the backward whirl (a `PD` of
//! [`super::branch`]): the doubled cycle, `2 q` turns of the drive phase, continued as the
//! period-1 cycle is.
//!
//! At the `PD` point `(z_PD, T, p_PD)` a multiplier of the monodromy `M` (saltation
//! matrices at every switch, projected when the section point sticks: the module doc of
//! [`super`]) is -1, with eigenvector `v`. The doubled orbit is the solution of the
//! shooting problem over `2 q` turns with `<v, z0 - z_PD> = eps`, in `(z0, T2, p)`,
//! solved from `z0 = z_PD + eps v`, `T2 = 2 T`
//! ([`crate::continuation::periodic::branch::doubled_start`], shared with the smooth
//! cycles of `jeffcott continue cycles`); two amplitudes give the secant tangent. The
//! twice-traversed period-1 cycle solves the same doubled problem, so a solution is
//! accepted only if its orbit does not close after half its period (`q` turns): its
//! period-1 residual must be at least a tenth of `eps` ([`half_period_gap`]).
//!
//! The same formula holds at a non-smooth cycle because the monodromy with saltation is
//! the derivative of the Poincare map where the mode sequence does not change
//! (a `PD` inside one piece of the branch); at a `PD` where it changes the map has a
//! kink and the doubled cycle need not exist, which the accepted-solution check reports.

use super::branch::{continue_from, BackwardBranch};
use super::shooting::BackwardFlow;
use crate::continuation::arclength::{EndReason, Settings, Start};
pub use crate::continuation::periodic::branch::parse_at;
use crate::continuation::periodic::branch::{doubled_start, nth_pd, param_named};
use crate::continuation::periodic::rigid::CycleParam;
use crate::continuation::periodic::shooting::{PeriodicFlow, Shooting};
use crate::continuation::ContinuationProblem;
use crate::params::Params;
use crate::SignModel;
use serde::Deserialize;

/// Amplitudes `eps` tried along the flip vector, smallest first (the branch then starts
/// next to the `PD`: the doubled branch moves in the parameter as `eps^2`).
pub const PD_AMPLITUDES: [f64; 3] = [0.002, 0.01, 0.02];

/// A period-doubling point of a backward-whirl branch (a `PD` row of `branch.json`:
/// its `p`, `u` and `stick_start`), with the branch's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct PdPoint {
    /// The branch's parameters (the continued one is overridden by `p`).
    pub base: Params,
    /// The continued parameter.
    pub param: CycleParam,
    /// Turns of the drive phase per period of the cycle at the `PD`.
    pub turns: usize,
    /// Parameter value.
    pub p: f64,
    /// `(z0, T)` of the cycle.
    pub u: Vec<f64>,
    /// Whether its section point sticks.
    pub stick_start: bool,
}

/// The parts of a backward-whirl `branch.json` (`jeffcott continue backward-whirl`, and
/// the JSON of the Python call) that a switch at a `PD` reads; other keys are ignored.
#[derive(Clone, Debug, Deserialize)]
pub struct BranchFile {
    /// `"backward-whirl"`.
    pub kind: String,
    /// The branch's parameters, exactly.
    pub params_exact: Params,
    /// `"omega"` or `"mu_o"`.
    pub param: String,
    /// Turns per period.
    pub turns: usize,
    /// The labelled points.
    pub special_points: Vec<SpecialRecord>,
}

/// A labelled point of [`BranchFile`].
#[derive(Clone, Debug, Deserialize)]
pub struct SpecialRecord {
    /// The label (`PD`, `LPC`, ...).
    #[serde(rename = "type")]
    pub kind: String,
    /// Parameter value.
    pub p: f64,
    /// `(z0, T)`.
    pub u: Vec<f64>,
    /// Whether the section point sticks.
    pub stick_start: bool,
}

impl BranchFile {
    /// The `n`-th `PD` (1-based) of the branch in `where_` (named in messages).
    pub fn pd_point(&self, n: usize, where_: &str) -> Result<PdPoint, String> {
        if self.kind != "backward-whirl" {
            return Err(format!(
                "--from-branch: {where_} is not a backward-whirl branch (kind {:?})",
                self.kind
            ));
        }
        let param = param_named(&self.param, where_)?;
        let k = nth_pd(
            self.special_points.iter().map(|s| s.kind.as_str()),
            n,
            where_,
        )?;
        let s = &self.special_points[k];
        self.params_exact
            .validate()
            .map_err(|e| format!("--from-branch: bad parameters in {where_}: {e}"))?;
        Ok(PdPoint {
            base: self.params_exact,
            param,
            turns: self.turns,
            p: s.p,
            u: s.u.clone(),
            stick_start: s.stick_start,
        })
    }
}

impl PdPoint {
    /// Whether `range` (A:B, either order) contains the point: the doubled branch starts
    /// there. The error names `--range`.
    pub fn check_range(&self, range: (f64, f64)) -> Result<(), String> {
        let (lo, hi) = (range.0.min(range.1), range.0.max(range.1));
        if self.p >= lo && self.p <= hi {
            return Ok(());
        }
        Err(format!(
            "invalid --range {}:{}: the doubled branch starts at the PD, {} = {}, outside it",
            range.0,
            range.1,
            self.param.name(),
            self.p
        ))
    }

    fn flow(&self, turns: usize, stick_start: bool) -> BackwardFlow {
        let mut base = self.base;
        base.friction.sign = SignModel::Exact;
        BackwardFlow::new(base, self.param, turns, stick_start)
    }
}

/// The period-1 residual of the doubled cycle `u2 = (z0, T2)` after half its period: the
/// norm of `phi_{T2/2}(z0) - z0` over `q` turns (zero for the period-1 cycle traversed
/// twice).
pub fn half_period_gap(period_1: &BackwardFlow, u2: &[f64], p: f64) -> Option<f64> {
    let half = [u2[0], u2[1], u2[2], u2[3], 0.5 * u2[4]];
    let mut r = [0.0; 5];
    Shooting(period_1.clone()).residual(&half, p, &mut r).ok()?;
    Some(r[..4].iter().map(|x| x * x).sum::<f64>().sqrt())
}

/// The doubled cycle's flow and start at `pd` ([`PD_AMPLITUDES`] in turn, each with the
/// `PD`'s formulation of the section point, then the other).
pub fn start_at_pd(pd: &PdPoint) -> Result<(BackwardFlow, Start), String> {
    if pd.u.len() != 5 || pd.turns == 0 {
        return Err(format!(
            "the PD point needs u = (z0, T) of length 5 and turns >= 1, got {} and {}",
            pd.u.len(),
            pd.turns
        ));
    }
    let one = pd.flow(pd.turns, pd.stick_start);
    let m = one
        .flow(pd.p, &pd.u[..4], pd.u[4], true)
        .map_err(|e| format!("the cycle at the PD point does not close: {e}"))?
        .phi
        .ok_or("no monodromy at the PD point")?;
    let mut last = String::from("no amplitude tried");
    for eps in PD_AMPLITUDES {
        for stick in [pd.stick_start, !pd.stick_start] {
            let two = pd.flow(2 * pd.turns, stick);
            match doubled_start(&Shooting(two.clone()), &m, &pd.u, pd.p, eps, 1e-10) {
                Ok(start) => {
                    let gap = half_period_gap(&pd.flow(pd.turns, stick), &start.u, start.p);
                    if gap.is_some_and(|g| g >= 0.1 * eps) {
                        return Ok((two, start));
                    }
                    last = format!(
                        "amplitude {eps}: Newton returned to the period-1 cycle (half-period gap {})",
                        gap.map_or("undefined".to_string(), |g| format!("{g:.3e}"))
                    );
                }
                Err(e) => last = format!("amplitude {eps}: {e}"),
            }
        }
    }
    Err(format!(
        "no doubled cycle at the PD point {} = {}: {last}",
        pd.param.name(),
        pd.p
    ))
}

/// The doubled branch from `pd`, continued within `range` (its bounds; the branch leaves
/// the `PD` on the one side where the doubled cycle exists, whichever order the range
/// gives) with at most `max_pieces` pieces. `range` must contain the `PD`.
pub fn continue_backward_at_pd(
    pd: &PdPoint,
    range: (f64, f64),
    set: &Settings,
    max_pieces: usize,
) -> Result<BackwardBranch, String> {
    pd.check_range(range)?;
    let (lo, hi) = (range.0.min(range.1), range.0.max(range.1));
    let (flow, start) = start_at_pd(pd)?;
    let mut set = *set;
    set.p_min = lo;
    set.p_max = hi;
    set.direction = if range.1 >= range.0 { 1.0 } else { -1.0 };
    let mut b = continue_from(&pd.base, pd.param, flow, start, &set, max_pieces)?;
    end_at_merge(&mut b, &pd.flow(pd.turns, pd.stick_start));
    Ok(b)
}

/// Half-period gap below which a point of a doubled branch is the halved cycle traversed
/// twice (relative to `1 + |z0|`; a genuine doubled cycle's gap is of the order of its
/// distance from the halved one, the integration's error about 1e-10).
pub const MERGE_GAP: f64 = 1e-7;

/// A doubled branch ends where it meets the halved cycle again (at another `PD` of that
/// cycle: a period-doubling bubble): past it the continuation would go on along the
/// halved cycle traversed twice, which is the same doubled problem's solution. The branch
/// is cut before its first point (after the first) whose half-period gap
/// ([`half_period_gap`]) is below [`MERGE_GAP`], and ends `Terminal { label: "merge" }`.
fn end_at_merge(b: &mut BackwardBranch, halved: &BackwardFlow) {
    let merged = |q: &super::branch::BackwardPoint| {
        let mut f = halved.clone();
        f.stick_start = q.stick_start;
        let scale = 1.0 + q.u[..4].iter().map(|x| x * x).sum::<f64>().sqrt();
        half_period_gap(&f, &q.u, q.p).is_some_and(|g| g < MERGE_GAP * scale)
    };
    let Some(k) = (1..b.points.len()).find(|&k| merged(&b.points[k])) else {
        return;
    };
    b.points.truncate(k);
    b.pieces.retain(|&i| i < k);
    b.sequence_changes.retain(|c| c.at < k);
    b.end = EndReason::Terminal {
        label: "merge".into(),
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_names_the_first_or_the_n_th_pd() {
        assert_eq!(parse_at("PD"), Ok(1));
        assert_eq!(parse_at("PD:3"), Ok(3));
        for bad in ["PD:0", "PD:", "PD:x", "LPC", "pd", "PD:2:1", ""] {
            let e = parse_at(bad).unwrap_err();
            assert!(
                e.contains(&format!("invalid --at {bad}")) && e.contains("PD:N"),
                "{e}"
            );
        }
    }

    #[test]
    fn a_branch_file_gives_its_n_th_pd_or_says_how_many_it_has() {
        let pd = |p: f64| SpecialRecord {
            kind: "PD".into(),
            p,
            u: vec![0.0, 0.1, -2.0, 0.0, 2.9],
            stick_start: false,
        };
        let lpc = SpecialRecord {
            kind: "LPC".into(),
            ..pd(0.3)
        };
        let file = BranchFile {
            kind: "backward-whirl".into(),
            params_exact: Params::default(),
            param: "omega".into(),
            turns: 1,
            special_points: vec![lpc, pd(0.2), pd(0.15)],
        };
        assert_eq!(file.pd_point(1, "d").unwrap().p, 0.2);
        assert_eq!(file.pd_point(2, "d").unwrap().p, 0.15);
        let e = file.pd_point(3, "d").unwrap_err();
        assert!(
            e.contains("--at PD:3") && e.contains("has 2 PD points"),
            "{e}"
        );
        assert!(file.pd_point(0, "d").is_err());
        let cycles = BranchFile {
            kind: "cycles".into(),
            ..file.clone()
        };
        assert!(cycles
            .pd_point(1, "d")
            .unwrap_err()
            .contains("not a backward-whirl branch"));
        let at = file.pd_point(1, "d").unwrap();
        let e = continue_backward_at_pd(&at, (0.5, 1.0), &Settings::default(), 1).unwrap_err();
        assert!(
            e.contains("invalid --range 0.5:1") && e.contains("omega = 0.2"),
            "{e}"
        );
    }
}
