//! The branch of cycles of a [`CycleSystem`] (the rigid model's, and the full model's of
//! [`super::full`]), started at a Hopf point and continued by the pseudo-arclength engine ([`crate::continuation::arclength`]) on the shooting problem,
//! with the Floquet multipliers at every point and the special points as zeros of test
//! functions:
//!
//! - `PD`: `prod (1 + mu_i)` over the non-trivial multipliers (a real one through -1; a
//!   complex pair contributes `|1 + mu|^2 > 0`);
//! - `NS`: `prod_{i<j} (mu_i mu_j - 1)` over the non-trivial multipliers (the bialternate
//!   product: zero when a complex pair crosses the unit circle, and also at a real pair
//!   with `mu_i mu_j = 1`, a neutral saddle, which [`CycleTests::confirm`] rejects);
//! - `LPC`: `dp/ds` (a fold of cycles);
//! - `GR`: the orbit's smallest normal force `F_n` (grazing: past it the rotor leaves the
//!   stator and the rigid model no longer holds; terminal unless
//!   [`CycleTests::grazing_terminal`] is off, as for the full model's branches, which go on
//!   into partial rub).

use super::floquet::Floquet;
use super::hopf::{first_cycle, HopfPoint};
use super::rigid::{cycle_info, CycleInfo, RigidCycles};
use super::shooting::{newton_fixed_p, PeriodicFlow, Shooting};
use crate::continuation::arclength::{
    continue_branch, Branch, EndReason, Point, Settings, Start, TestFunctions,
};
use crate::continuation::{ContinuationError, ContinuationProblem};
use crate::params::Params;
use crate::stability::solve_dense;
use serde::{Deserialize, Serialize};

/// A family of cycles in one parameter that a branch continues: the rigid model's
/// ([`RigidCycles`]) and the full model's ([`super::full::FullCycles`]).
pub trait CycleSystem: PeriodicFlow + Clone {
    /// The numbers of the cycle through `u = (z0, T)` at parameter `p` (one period with
    /// the monodromy).
    fn info(&self, u: &[f64], p: f64) -> Result<CycleInfo, ContinuationError>;
    /// The model parameters at parameter value `p`.
    fn params_at(&self, p: f64) -> Params;
    /// The system on which the branch's grazing (`GR`) is located, if not this one: the
    /// full model's contact-only orbits ([`super::full::FullCycles::extend_contact`]).
    /// Default: none (the rigid model's mode fields stay defined for `F_n < 0`, so its
    /// shooting map is smooth through grazing as it is).
    fn grazing_locator(&self) -> Option<Self> {
        None
    }
    /// The Hopf point of the whirl (the equilibrium) nearest `p` within `reach`: its
    /// parameter value and the critical pair's frequency.
    fn hopf_near(&self, p: f64, reach: f64) -> Option<(f64, f64)>;
}

impl CycleSystem for RigidCycles {
    fn info(&self, u: &[f64], p: f64) -> Result<CycleInfo, ContinuationError> {
        cycle_info(self, u, p)
    }
    fn params_at(&self, p: f64) -> Params {
        self.param.set(&self.base, p)
    }
    fn hopf_near(&self, p: f64, reach: f64) -> Option<(f64, f64)> {
        super::hopf::nearest_hopf(self, p, reach, 0.25 * reach, 1e-12).map(|h| (h.p, h.frequency))
    }
}

/// Test-function names, in order.
pub const CYCLE_TESTS: [&str; 4] = ["PD", "NS", "LPC", "GR"];

/// The cycle branch's test functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CycleTests {
    /// Whether the branch ends at `GR` (the default: past it the physical rotor leaves the
    /// stator). Off, the rigid model's cycle is continued through `GR` (still labelled):
    /// its equations stay defined for `F_n < 0`, which the torsion map's row plans use
    /// (rule L of [`crate::maps::torsion_continuation`]).
    pub grazing_terminal: bool,
    /// Whether the branch ends at an `LPC` that is another Hopf point of the whirl, where
    /// its cycle collapses ([`at_hopf_point`]; labelled `HB` by [`continue_cycles_kinks`]).
    /// Off (the default), the engine goes on through the collapse and retraces the branch,
    /// which the torsion map's row plans take as before.
    pub end_at_hopf: bool,
}

impl Default for CycleTests {
    fn default() -> Self {
        CycleTests {
            grazing_terminal: true,
            end_at_hopf: false,
        }
    }
}

/// The `PD` test function of the multipliers `f` (module doc).
pub fn pd_test(f: &Floquet) -> f64 {
    f.nontrivial().iter().fold(1.0, |a, (re, im)| {
        a * (1.0 + re).hypot(*im).copysign(1.0 + re)
    })
}

/// The `NS` test function of the multipliers `f` (module doc).
pub fn ns_test(f: &Floquet) -> f64 {
    let m = f.nontrivial();
    let mut prod = 1.0;
    for i in 0..m.len() {
        for j in i + 1..m.len() {
            let (a, b) = (m[i], m[j]);
            let (re, im) = (a.0 * b.0 - a.1 * b.1 - 1.0, a.0 * b.1 + a.1 * b.0);
            // Conjugate pairs of factors multiply to |.|^2; a factor is real for a complex
            // pair (|mu|^2 - 1) and for two real multipliers.
            prod *= if im.abs() <= 1e-12 * (1.0 + re.abs()) {
                re
            } else {
                re.hypot(im)
            };
        }
    }
    prod
}

impl<S: CycleSystem> TestFunctions<Shooting<S>> for CycleTests {
    fn names(&self) -> Vec<String> {
        CYCLE_TESTS.iter().map(|s| s.to_string()).collect()
    }
    fn eval(
        &self,
        prob: &Shooting<S>,
        u: &[f64],
        p: f64,
        tangent: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        let info = prob.0.info(u, p)?;
        Ok(vec![
            pd_test(&info.floquet),
            ns_test(&info.floquet),
            tangent[prob.dim()],
            info.f_n_min,
        ])
    }
    fn terminal(&self, k: usize) -> bool {
        k == 3 && self.grazing_terminal
    }
    fn ends_at(&self, k: usize, prob: &Shooting<S>, a: &Point, point: &Point) -> bool {
        TestFunctions::<Shooting<S>>::terminal(self, k)
            || (k == 2 && self.end_at_hopf && at_hopf_point(&prob.0, a, point))
    }
    fn locating_problem(&self, k: usize, prob: &Shooting<S>) -> Option<Box<Shooting<S>>> {
        (k == 3)
            .then(|| prob.0.grazing_locator())
            .flatten()
            .map(|s| Box::new(Shooting(s)))
    }
    fn confirm(&self, k: usize, prob: &Shooting<S>, point: &Point) -> bool {
        if k != 1 {
            return true;
        }
        // NS only where the multipliers nearest the unit circle are a complex pair.
        prob.0.info(&point.u, point.p).is_ok_and(|i| {
            i.floquet
                .nontrivial()
                .iter()
                .min_by(|a, b| {
                    (a.0.hypot(a.1) - 1.0)
                        .abs()
                        .total_cmp(&(b.0.hypot(b.1) - 1.0).abs())
                })
                .is_some_and(|m| m.1.abs() > 1e-8)
        })
    }
}

/// One point of a cycle branch with what it reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CyclePoint {
    /// Parameter value.
    pub p: f64,
    /// `(z0, T)`.
    pub u: Vec<f64>,
    /// Empty or the special point's label.
    pub label: String,
    /// For a labelled point, whether the engine located its zero (`false`: a trial of the
    /// location failed, and this is the first branch point past it); `true` otherwise.
    pub located: bool,
    /// The cycle's numbers.
    pub info: CycleInfo,
}

/// A continued cycle branch.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CycleBranch {
    /// Points in order, special points among them with their labels.
    pub points: Vec<CyclePoint>,
    /// The engine's runs (tangents, settings), one per smooth piece: a new piece starts
    /// where the branch crossed a kink (see [`continue_cycles`]).
    pub pieces: Vec<Branch>,
    /// Indices into `points` of the first point of each piece after the first.
    pub kinks: Vec<usize>,
    /// Why the branch ended (the last piece's reason).
    pub end: EndReason,
    /// How many points at the head were solved at fixed amplitude instead of by the engine
    /// (0 but for a branch started through grazing,
    /// [`super::full::start_through_grazing`]: its cycles from the Hopf point to past
    /// grazing, whose parameter stays within rounding of the Hopf point's).
    pub fixed_amplitude: usize,
}

/// Parameter steps tried, smallest first, to jump a kink of the branch.
const KINK_STEPS: [f64; 4] = [1e-4, 1e-3, 1e-2, 3e-2];

/// Continue the cycles from `start` (a point and its tangent) with `set`; label the points.
///
/// With exact friction the shooting map is only piecewise smooth: where the orbit first
/// touches `v_rel = 0` (the onset of a slip reversal or of stick) its Jacobian jumps, so
/// the engine's step halving stalls there (it ends with a failed step). The branch then
/// jumps the kink at fixed parameter ([`jump_kink`]) and a new piece is continued from
/// there (at most `max_kinks` times).
pub fn continue_cycles(
    sys: &RigidCycles,
    start: &Start,
    set: &Settings,
) -> Result<CycleBranch, ContinuationError> {
    continue_cycles_kinks(sys, start, set, 8, CycleTests::default())
}

/// [`continue_cycles`], ended where the branch meets another Hopf point of the whirl
/// ([`CycleTests::end_at_hopf`]): what `jeffcott continue cycles` runs for the rigid model.
pub fn continue_cycles_to_hopf(
    sys: &RigidCycles,
    start: &Start,
    set: &Settings,
) -> Result<CycleBranch, ContinuationError> {
    let tests = CycleTests {
        end_at_hopf: true,
        ..CycleTests::default()
    };
    continue_cycles_kinks(sys, start, set, 8, tests)
}

/// [`continue_cycles`] with a bound on the number of kinks jumped and the test functions'
/// setting (whether `GR` ends the branch).
pub fn continue_cycles_kinks<S: CycleSystem>(
    sys: &S,
    start: &Start,
    set: &Settings,
    max_kinks: usize,
    tests: CycleTests,
) -> Result<CycleBranch, ContinuationError> {
    let prob = Shooting(sys.clone());
    let mut pieces: Vec<Branch> = Vec::new();
    let mut kinks = Vec::new();
    let mut points: Vec<CyclePoint> = Vec::new();
    let mut start = start.clone();
    let mut direction = set.direction;
    loop {
        let mut piece_set = *set;
        piece_set.direction = direction;
        piece_set.max_points = set.max_points.saturating_sub(points.len()).max(2);
        let raw = continue_branch(&prob, &tests, &start, &piece_set)?;
        if !points.is_empty() {
            kinks.push(points.len());
        }
        for pt in &raw.points {
            let special = raw.specials.iter().find(|s| s.point == *pt);
            points.push(CyclePoint {
                p: pt.p,
                u: pt.u.clone(),
                label: special.map(|s| s.label.clone()).unwrap_or_default(),
                located: special.is_none_or(|s| s.located),
                info: sys.info(&pt.u, pt.p)?,
            });
        }
        let failed = matches!(raw.end, EndReason::StepFailed { .. });
        pieces.push(raw);
        if !failed || kinks.len() >= max_kinks || points.len() < 2 {
            break;
        }
        match jump_kink(&prob, &points, set) {
            Some((next, dir)) => {
                start = next;
                direction = dir;
            }
            None => break,
        }
    }
    let end = pieces
        .last()
        .map(|b| b.end.clone())
        .unwrap_or(EndReason::MaxPoints);
    // An `LPC` ends a branch only at a Hopf point of the whirl (`end_at_hopf`): say so.
    let end = match end {
        EndReason::Terminal { label } if label == "LPC" => {
            let hb = "HB".to_string();
            if let Some(q) = points.last_mut() {
                q.label = hb.clone();
            }
            EndReason::Terminal { label: hb }
        }
        other => other,
    };
    Ok(CycleBranch {
        points,
        pieces,
        kinks,
        end,
        fixed_amplitude: 0,
    })
}

/// Whether the `LPC` at `point` (found on the step from `a`) is another Hopf point of the
/// whirl, where the branch's cycle collapses onto the equilibrium. The branch is smooth
/// through the collapse and goes on as the same cycles with the start half a period later
/// (the phase condition's other extremum): `p` turns there, so the engine labels an `LPC`,
/// and the rest retraces the branch (Fig. 7's parameters at `Omega = 2.5` in `mu_o`: the
/// same `PD` points again, to 1e-10, and the branch "closes" at its start). So: a Hopf
/// point of the whirl within the step from `a` (in `p`, plus 1e-8), and the period within
/// 1e-3 of `2 pi / w` there.
pub fn at_hopf_point<S: CycleSystem>(sys: &S, a: &Point, point: &Point) -> bool {
    let Some((p_h, w)) = sys.hopf_near(point.p, 1e-3) else {
        return false;
    };
    let (t, t_h) = (point.u[point.u.len() - 1], std::f64::consts::TAU / w);
    (p_h - point.p).abs() <= (point.p - a.p).abs() + 1e-8 && (t - t_h).abs() <= 1e-3 * t_h
}

/// A start past a kink: the parameter stepped by [`KINK_STEPS`] beyond the last point, in
/// the direction the branch was going (from the last point at least `1e-4` away in `p`),
/// and the cycle there solved by Newton at fixed `p` from the last point; the first that
/// converges inside the bounds. Returns the start and the direction of `p`.
fn jump_kink<S: CycleSystem>(
    prob: &Shooting<S>,
    points: &[CyclePoint],
    set: &Settings,
) -> Option<(Start, f64)> {
    let a = points.last()?;
    let b = points.iter().rev().find(|q| (q.p - a.p).abs() > 1e-4)?;
    let dir = (a.p - b.p).signum();
    for dp in KINK_STEPS {
        let p = a.p + dir * dp;
        if p < set.p_min || p > set.p_max {
            break;
        }
        if let Ok((u, _)) = newton_fixed_p(prob, &a.u, p, 1e-11, 12) {
            return Some((
                Start {
                    u,
                    p,
                    tangent: None,
                },
                dir,
            ));
        }
    }
    None
}

/// The start of the cycle branch born at the Hopf point `h`: the cycle of amplitude `eps`
/// and the secant tangent from the one of amplitude `eps / 2` (towards larger amplitude).
pub fn start_at_hopf(
    sys: &RigidCycles,
    h: &HopfPoint,
    eps: f64,
) -> Result<Start, ContinuationError> {
    let (u1, p1) = first_cycle(sys, h, 0.5 * eps, 1e-11)?;
    let (u2, p2) = first_cycle(sys, h, eps, 1e-11)?;
    Ok(secant_start(&u1, p1, u2, p2))
}

pub(crate) fn secant_start(u1: &[f64], p1: f64, u2: Vec<f64>, p2: f64) -> Start {
    let mut t: Vec<f64> = u2.iter().zip(u1).map(|(a, b)| a - b).collect();
    t.push(p2 - p1);
    let l = t.iter().map(|v| v * v).sum::<f64>().sqrt();
    t.iter_mut().for_each(|v| *v /= l);
    Start {
        u: u2,
        p: p2,
        tangent: Some(t),
    }
}

/// The doubled orbit at a period-doubling point `(u, p)` (period `T`): the eigenvector `v`
/// of the monodromy for the multiplier -1 (null vector of `M + I`), then the cycle of
/// period about `2 T` with `<v, z0 - z_PD> = eps` solved in `(z0, T2, p)`, twice (`eps / 2`,
/// `eps`) for the secant tangent.
pub fn start_at_pd(
    sys: &RigidCycles,
    u: &[f64],
    p: f64,
    eps: f64,
) -> Result<Start, ContinuationError> {
    let end = sys.orbit(p, &u[..4], u[4], true)?;
    let m = end.phi.ok_or(ContinuationError::Singular)?;
    doubled_start(&Shooting(sys.clone()), &m, u, p, eps, 1e-11)
}

/// The start of the doubled branch at a period doubling `(u, p)` of a shooting problem
/// `u = (z0, T)`, from the monodromy `m` there (row-major `n x n`): `prob` is the shooting
/// problem of the doubled orbit (period about `2 T`); the flip vector `v` (null vector of
/// `M + I`, [`flip_vector`]) and two solutions of [`amplitude_solve`] at `eps / 2` and
/// `eps` (Newton until its step is below `tol`) give the point and the secant tangent. The
/// doubled orbit through `z_PD + eps v` and through `z_PD - eps v` is the same orbit
/// shifted by `T`, so one sign is the whole branch.
pub fn doubled_start<P: ContinuationProblem + ?Sized>(
    prob: &P,
    m: &[f64],
    u: &[f64],
    p: f64,
    eps: f64,
    tol: f64,
) -> Result<Start, ContinuationError> {
    let n = u.len() - 1;
    let v = flip_vector(m, n).ok_or(ContinuationError::Singular)?;
    let solve = |e: f64| -> Result<(Vec<f64>, f64), ContinuationError> {
        let mut x: Vec<f64> = (0..n).map(|i| u[i] + e * v[i]).collect();
        x.push(2.0 * u[n]);
        amplitude_solve(prob, &x, p, &u[..n], &v, e, tol)
    };
    let (u1, p1) = solve(0.5 * eps)?;
    let (u2, p2) = solve(eps)?;
    Ok(secant_start(&u1, p1, u2, p2))
}

/// `--at PD` (the first period doubling of the branch, 1) or `--at PD:N` (the `N`-th,
/// `N >= 1`, in the branch's order): the switch point of `continue cycles` and `continue
/// backward-whirl`.
pub fn parse_at(at: &str) -> Result<usize, String> {
    let bad = || {
        format!(
            "invalid --at {at}: branch switching is available at PD (the first) or PD:N (the N-th, N >= 1)"
        )
    };
    match at.split_once(':') {
        None if at == "PD" => Ok(1),
        Some(("PD", n)) => n.parse::<usize>().ok().filter(|&n| n >= 1).ok_or_else(bad),
        _ => Err(bad()),
    }
}

/// The parts of a cycle branch's `branch.json` (`jeffcott continue cycles`, and the
/// Python call's `branch_json`) that a switch at a `PD` reads; other keys are ignored.
#[derive(Clone, Debug, Deserialize)]
pub struct CycleBranchFile {
    /// `"cycles"`.
    pub kind: String,
    /// `"rigid"` or `"full"` (absent: rigid).
    #[serde(default)]
    pub model: Option<String>,
    /// The branch's parameters, exactly.
    pub params_exact: crate::params::Params,
    /// `"omega"` or `"mu_o"`.
    pub param: String,
    /// The labelled points (`type`, `p`, `u`).
    pub special_points: Vec<CycleSpecialRecord>,
}

/// A labelled point of [`CycleBranchFile`].
#[derive(Clone, Debug, Deserialize)]
pub struct CycleSpecialRecord {
    /// The label.
    #[serde(rename = "type")]
    pub kind: String,
    /// Parameter value.
    pub p: f64,
    /// `(z0, T)`.
    pub u: Vec<f64>,
}

/// The continued parameter as a branch.json names it (`omega` or `mu_o`).
pub fn param_named(name: &str, where_: &str) -> Result<super::rigid::CycleParam, String> {
    match name {
        "omega" => Ok(super::rigid::CycleParam::Omega),
        "mu_o" => Ok(super::rigid::CycleParam::MuO),
        other => Err(format!("--from-branch: {where_} has param {other:?}")),
    }
}

/// The index in `labels` of the `n`-th (1-based) `PD` of the branch in `where_`, or the
/// error naming `--at` and how many `PD`s it has.
pub fn nth_pd<'a>(
    labels: impl IntoIterator<Item = &'a str>,
    n: usize,
    where_: &str,
) -> Result<usize, String> {
    let pds: Vec<usize> = labels
        .into_iter()
        .enumerate()
        .filter(|(_, l)| *l == "PD")
        .map(|(k, _)| k)
        .collect();
    n.checked_sub(1)
        .and_then(|i| pds.get(i).copied())
        .ok_or_else(|| {
            let at = if n == 1 {
                "PD".to_string()
            } else {
                format!("PD:{n}")
            };
            format!(
                "--at {at}: the branch in {where_} has {} PD point{}",
                pds.len(),
                if pds.len() == 1 { "" } else { "s" }
            )
        })
}

impl CycleBranchFile {
    /// Whether the branch is the full model's (`"model": "full"`).
    pub fn is_full(&self) -> bool {
        self.model.as_deref() == Some("full")
    }

    /// The continued parameter and the `n`-th `PD` (1-based) of the branch in `where_`,
    /// whose state must have `len` values.
    fn pd_record(
        &self,
        n: usize,
        where_: &str,
        len: usize,
    ) -> Result<(super::rigid::CycleParam, &CycleSpecialRecord), String> {
        if self.kind != "cycles" {
            return Err(format!("--from-branch: {where_} is not a cycle branch"));
        }
        let param = param_named(&self.param, where_)?;
        let k = nth_pd(
            self.special_points.iter().map(|s| s.kind.as_str()),
            n,
            where_,
        )?;
        let s = &self.special_points[k];
        if s.u.len() != len {
            return Err(format!(
                "--from-branch: bad state of PD in {where_}: {} values, not {len}",
                s.u.len()
            ));
        }
        Ok((param, s))
    }

    /// The cycles' system and the `n`-th `PD` (1-based) of the rigid model's branch in
    /// `where_` (named in messages): `(system, u, p)`.
    pub fn pd_point(&self, n: usize, where_: &str) -> Result<(RigidCycles, Vec<f64>, f64), String> {
        if self.model.as_deref().is_some_and(|m| m != "rigid") {
            return Err(format!(
                "--from-branch: {where_} is a branch of the full model, not the rigid model's"
            ));
        }
        let (param, s) = self.pd_record(n, where_, 5)?;
        let sys = RigidCycles {
            base: self.params_exact,
            param,
            opts: super::orbit::OrbitOptions::default(),
        };
        Ok((sys, s.u.clone(), s.p))
    }

    /// The `n`-th `PD` of the branch in `where_` and the model it belongs to, for a switch
    /// (`continue cycles --from-branch D --at PD`): the branch's own model; `model`, if
    /// given (`"rigid"` or `"full"`, `--model`), must name it. Returns the rigid model's
    /// system of the branch's parameters (what the rows read), the full model's if the
    /// branch is the full model's, and `(u, p)`.
    #[allow(clippy::type_complexity)]
    pub fn switch_point(
        &self,
        n: usize,
        where_: &str,
        model: Option<&str>,
    ) -> Result<(RigidCycles, Option<super::full::FullCycles>, Vec<f64>, f64), String> {
        let full = self.is_full();
        let own = if full { "full" } else { "rigid" };
        if let Some(m) = model.filter(|m| *m != own) {
            return Err(format!(
                "--model {m}: the branch in {where_} is of the {own} model"
            ));
        }
        if full {
            let (f, u, p) = self.full_pd_point(n, where_)?;
            let sys = RigidCycles {
                base: f.base,
                param: f.param,
                opts: super::orbit::OrbitOptions::default(),
            };
            Ok((sys, Some(f), u, p))
        } else {
            let (sys, u, p) = self.pd_point(n, where_)?;
            Ok((sys, None, u, p))
        }
    }

    /// As [`CycleBranchFile::pd_point`] for a branch of the full model.
    pub fn full_pd_point(
        &self,
        n: usize,
        where_: &str,
    ) -> Result<(super::full::FullCycles, Vec<f64>, f64), String> {
        if !self.is_full() {
            return Err(format!(
                "--from-branch: {where_} is a branch of the rigid model, not the full model's"
            ));
        }
        let (param, s) = self.pd_record(n, where_, 7)?;
        let sys = super::full::FullCycles::new(self.params_exact, param);
        Ok((sys, s.u.clone(), s.p))
    }
}

/// The unit right singular vector of `M + I` for its smallest singular value (`M`
/// row-major `n x n`): the eigenvector of the multiplier -1 at a period doubling.
pub fn flip_vector(m: &[f64], n: usize) -> Option<Vec<f64>> {
    let mut a = nalgebra::DMatrix::from_row_slice(n, n, m);
    for i in 0..n {
        a[(i, i)] += 1.0;
    }
    let svd = a.svd(false, true);
    let vt = svd.v_t?;
    let k = (0..n).min_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]))?;
    Some((0..n).map(|j| vt[(k, j)]).collect())
}

/// Shooting plus `<v, z0 - z_ref> = eps` in `(z0, T, p)` by Newton (`prob`'s unknowns
/// `(z0, T)`, `z_ref` and `v` of the length of `z0`), until the Newton step's norm is
/// below `tol`; at most 30 iterations.
pub fn amplitude_solve<P: ContinuationProblem + ?Sized>(
    prob: &P,
    x0: &[f64],
    p0: f64,
    z_ref: &[f64],
    v: &[f64],
    eps: f64,
    tol: f64,
) -> Result<(Vec<f64>, f64), ContinuationError> {
    amplitude_newton(prob, x0, p0, z_ref, v, eps, |d, _, _| {
        d.iter().map(|x| x * x).sum::<f64>().sqrt() < tol
    })
}

/// [`amplitude_solve`] with the engine's convergence test ([`Settings`]): the last step's
/// max-norm at most `step_tol (1 + |(u, p)|)` and the residual's max-norm at most
/// `newton_tol` at the point it reached. For a family whose parameter is resolved only to
/// the rounding of the residual over `dF/dp` ([`super::full::start_through_grazing`]).
pub fn amplitude_solve_to<P: ContinuationProblem + ?Sized>(
    prob: &P,
    x0: &[f64],
    p0: f64,
    z_ref: &[f64],
    v: &[f64],
    eps: f64,
    set: &Settings,
) -> Result<(Vec<f64>, f64), ContinuationError> {
    let max = |x: &[f64]| x.iter().fold(0.0f64, |m, y| m.max(y.abs()));
    let (u, p) = amplitude_newton(prob, x0, p0, z_ref, v, eps, |d, u, p| {
        max(d) <= set.step_tol * (1.0 + max(u).max(p.abs()))
    })?;
    let mut f = vec![0.0; prob.dim()];
    prob.residual(&u, p, &mut f)?;
    if max(&f) <= set.newton_tol {
        Ok((u, p))
    } else {
        Err(ContinuationError::NoConvergence {
            iterations: 30,
            residual: max(&f),
        })
    }
}

/// Newton on the amplitude-fixed shooting system until `done(step, u, p)` (after the step).
fn amplitude_newton<P: ContinuationProblem + ?Sized>(
    prob: &P,
    x0: &[f64],
    p0: f64,
    z_ref: &[f64],
    v: &[f64],
    eps: f64,
    done: impl Fn(&[f64], &[f64], f64) -> bool,
) -> Result<(Vec<f64>, f64), ContinuationError> {
    let m = prob.dim();
    let w = m + 1;
    let (mut u, mut p) = (x0.to_vec(), p0);
    let (mut ju, mut jp, mut f) = (vec![0.0; m * m], vec![0.0; m], vec![0.0; m]);
    for _ in 0..30 {
        prob.residual(&u, p, &mut f)?;
        prob.jacobian(&u, p, &mut ju, &mut jp)?;
        let (mut a, mut rhs) = (vec![0.0; w * w], vec![0.0; w]);
        for i in 0..m {
            a[i * w..i * w + m].copy_from_slice(&ju[i * m..i * m + m]);
            a[i * w + m] = jp[i];
            rhs[i] = -f[i];
        }
        let mut c = -eps;
        for k in 0..z_ref.len() {
            a[m * w + k] = v[k];
            c += v[k] * (u[k] - z_ref[k]);
        }
        rhs[m] = -c;
        let d = solve_dense(&a, &rhs, w).ok_or(ContinuationError::Singular)?;
        for i in 0..m {
            u[i] += d[i];
        }
        p += d[m];
        if done(&d, &u, p) {
            return Ok((u, p));
        }
    }
    Err(ContinuationError::NoConvergence {
        iterations: 30,
        residual: f.iter().map(|x| x * x).sum::<f64>().sqrt(),
    })
}

/// One row of `branch.csv` for a cycle branch (issue 12, item 6).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CycleRow {
    /// Point index.
    pub pt: usize,
    /// Drive speed.
    pub omega: f64,
    /// Friction coefficient.
    pub mu_o: f64,
    /// Empty or the special point's label (`PD`, `NS`, `LPC`, `GR`, `EP`).
    #[serde(rename = "type")]
    pub kind: String,
    /// No non-trivial multiplier outside the unit circle.
    pub stable: bool,
    /// Number of non-trivial multipliers outside the unit circle.
    pub n_unstable: usize,
    /// Period.
    pub period: f64,
    /// Smallest normal force over the orbit.
    pub f_n_min: f64,
    /// Half the range of `gamma - Omega tau`.
    pub amplitude_gamma: f64,
    /// Half the range of `theta`.
    pub amplitude_theta: f64,
    /// Modulus of the largest non-trivial multiplier.
    pub max_multiplier: f64,
    /// Mode switches per period ([`CycleInfo::switches`]: slip reversals, stick entries and
    /// exits in the rigid model; lift-offs and touch-downs in the full model).
    pub switches: usize,
    /// The fraction of the period in contact ([`CycleInfo::contact_fraction`]; 1 in the
    /// rigid model).
    pub contact_fraction: f64,
}

/// A special point of a cycle branch for `branch.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CycleSpecial {
    /// Label.
    #[serde(rename = "type")]
    pub kind: String,
    /// Drive speed.
    pub omega: f64,
    /// Friction coefficient.
    pub mu_o: f64,
    /// Period there.
    pub period: f64,
    /// The critical multipliers `(re, im)`: the one nearest -1 at `PD`, the complex pair
    /// nearest the unit circle at `NS`; empty otherwise.
    pub critical_multipliers: Vec<(f64, f64)>,
    /// Whether the zero was located (to the engine's `locate_tol`); `false`: a trial of the
    /// location failed and the point is the first branch point past the zero.
    pub located: bool,
}

fn label_of(b: &CycleBranch, k: usize) -> String {
    let l = &b.points[k].label;
    if l.is_empty() && k + 1 == b.points.len() && k > 0 {
        "EP".to_string() // the branch ends here (bound, point budget or failed step)
    } else {
        l.clone()
    }
}

/// The rows of `branch.csv`.
pub fn cycle_rows<S: CycleSystem>(sys: &S, b: &CycleBranch) -> Vec<CycleRow> {
    (0..b.points.len())
        .map(|k| {
            let q = &b.points[k];
            let prm = sys.params_at(q.p);
            let f = &q.info.floquet;
            CycleRow {
                pt: k,
                omega: prm.omega,
                mu_o: prm.mu_o(),
                kind: label_of(b, k),
                stable: f.n_unstable() == 0,
                n_unstable: f.n_unstable(),
                period: q.info.period,
                f_n_min: q.info.f_n_min,
                amplitude_gamma: q.info.amplitude_gamma,
                amplitude_theta: q.info.amplitude_theta,
                max_multiplier: f.max_modulus(),
                switches: q.info.switches,
                contact_fraction: q.info.contact_fraction,
            }
        })
        .collect()
}

/// The special points of `branch.json`, in order along the branch.
pub fn cycle_specials<S: CycleSystem>(sys: &S, b: &CycleBranch) -> Vec<CycleSpecial> {
    (0..b.points.len())
        .filter_map(|k| {
            let kind = label_of(b, k);
            if kind.is_empty() {
                return None;
            }
            let q = &b.points[k];
            let prm = sys.params_at(q.p);
            let m = q.info.floquet.nontrivial();
            let critical = match kind.as_str() {
                "PD" => m
                    .iter()
                    .copied()
                    .min_by(|a, b| (a.0 + 1.0).hypot(a.1).total_cmp(&(b.0 + 1.0).hypot(b.1)))
                    .into_iter()
                    .collect(),
                "NS" => {
                    let dist = |a: &(f64, f64)| (a.0.hypot(a.1) - 1.0).abs();
                    let best = m
                        .iter()
                        .filter(|a| a.1 > 0.0)
                        .min_by(|a, b| dist(a).total_cmp(&dist(b)));
                    best.map(|&(re, im)| vec![(re, im), (re, -im)])
                        .unwrap_or_default()
                }
                _ => Vec::new(),
            };
            Some(CycleSpecial {
                kind,
                omega: prm.omega,
                mu_o: prm.mu_o(),
                period: q.info.period,
                critical_multipliers: critical,
                located: q.located,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fl(m: &[(f64, f64)]) -> Floquet {
        let mut v = vec![(1.0, 0.0)];
        v.extend_from_slice(m);
        Floquet {
            multipliers: v,
            trivial: Some(0),
        }
    }

    /// The test functions change sign exactly where their bifurcation happens, for
    /// multipliers set by hand: a real one through -1 (PD), a complex pair through the unit
    /// circle (NS), and not where a complex pair inside the circle becomes real.
    #[test]
    fn test_functions_vanish_at_their_crossings() {
        let pd = |mu: f64| pd_test(&fl(&[(mu, 0.0), (0.3, 0.2), (0.3, -0.2)]));
        assert!(pd(-0.99) > 0.0 && pd(-1.01) < 0.0);
        assert!((pd(-1.0)).abs() < 1e-15);
        let ns = |r: f64| ns_test(&fl(&[(0.0, r), (0.0, -r), (0.5, 0.0)]));
        assert!(ns(0.99) < 0.0 && ns(1.01) > 0.0);
        // A complex pair at modulus 0.6 splitting into the reals 0.6, 0.6 (a collision
        // inside the circle): the bialternate product keeps its sign.
        let inside = |im: f64| ns_test(&fl(&[(0.6, im), (0.6, -im), (0.5, 0.0)]));
        let real = ns_test(&fl(&[(0.65, 0.0), (0.55, 0.0), (0.5, 0.0)]));
        assert!(inside(1e-3) < 0.0 && real < 0.0);
        // A neutral saddle (real mu_1 mu_2 = 1) also zeroes it: confirm() must reject those.
        let saddle = |a: f64| ns_test(&fl(&[(a, 0.0), (1.0 / 2.0, 0.0), (0.1, 0.0)]));
        assert!(saddle(1.99) * saddle(2.01) < 0.0);
    }
}
