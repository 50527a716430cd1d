//! Fig. 9's boundaries as two-parameter curves in `(Omega, mu_o)` (issue 13): each is a
//! defining system continued by the pseudo-arclength engine of
//! [`crate::continuation::arclength`], as the codim-2 curves of [`crate::continuation::codim2`]
//! are. Unknowns `u = [z0 (4), T, mu_o]`, parameter `p = Omega`; equations: the shooting
//! residual and phase condition of [`super::shooting::BackwardFlow`] (6 equations with the
//! condition `g`):
//!
//! - **stick onset** ([`BoundaryCurve::StickOnset`], `SS`): the pure-stick cycle and
//!   `g = max_t |mu_needed(t)| - mu_o`, the friction the stick cycle needs at its most
//!   demanding instant equals the friction available. The stick field does not depend on
//!   `mu_o` (the friction force is whatever rolling needs), so the cycle is integrated with
//!   the friction limit [`STICK_MU`] (the pure-stick cycle followed whether or not `mu_o`
//!   admits it) and `mu_o` enters through `g` alone. The maximum is taken at an interior
//!   extremum located as an event (`d mu_needed / d tau = 0`), so `g` is smooth while it is
//!   unique (envelope theorem, as the grazing condition of [`crate::continuation::codim2::cycles`]).
//!   Above the curve in `mu_o` pure stick is admissible.
//! - **lift-off** ([`BoundaryCurve::LiftOff`], `stability`): the cycle in contact (stick-slip
//!   in Fig. 9's range) at the edge of stability, `g = rho - 1`, `rho` the largest modulus
//!   among the multipliers of the section map `psi = 0` ([`section_rho`]: no multiplier has
//!   to be told from the trivial one). docs/backward-whirl.md found that at `mu_o = 0.1` the
//!   branch loses stability at its fold (a multiplier through +1) and meets no `F_n = 0`:
//!   this is the curve of that loss of stability, with `LO` (`F_n` min reaching 0) as a test
//!   along it.
//!
//! The rows of `g` are central differences (steps `1e-5 max(|x|, 1)`, as the cycle curves);
//! the shooting rows are analytic in `(z0, T)` ([`crate::continuation::periodic::Shooting`]).
//! A curve starts from one located point (`SS`: the pure-stick cycle at `Omega = 1`, where
//! Newton at fixed `Omega` gives `mu_o`; `stability`: between the last stable and the first
//! unstable point of the branch at `mu_o = 0.1`) and is continued both ways until it leaves
//! the box, meets a terminal test or a step fails; where a step fails at a kink (the mode
//! sequence of the critical cycle changes, or its section point moves between stick and
//! slip) the curve is posed again there and restarted past it ([`continue_half`]). Where a
//! step of the lift-off curve fails as its critical cycle's stick interval vanishes, the
//! half ends there, labelled `GS` ([`stick_vanishes`]: the fold meets the grazing-sliding
//! boundary, a codim-2 point); a restart that would retrace the curve is refused
//! ([`retraces`]); a half that finds no way past a failed step ends labelled `MX`.
//! Below that `GS` point the lift-off curve goes on as the grazing-sliding boundary
//! ([`super::grazing_curve`], points with `how` = [`GRAZING`]): there the attracting
//! stick-slip cycle does not fold but loses its stick interval and ends with an unstable
//! slip cycle (a non-smooth fold).

use super::branch::{continue_backward, start_cycle};
use super::grazing::GrazingProblem;
use super::grazing_curve::grazing_stretch;
use super::shooting::{cycle_info, info_of_orbit, stick_mu_max, BackwardFlow, BackwardInfo};
use super::walk::{residual_on_curve, walk, walk_param, walk_steps};
use crate::continuation::arclength::TestFunctions;
use crate::continuation::arclength::{continue_branch, EndReason, Point, Settings, Start};
use crate::continuation::periodic::floquet;
use crate::continuation::periodic::rigid::CycleParam;
use crate::continuation::periodic::shooting::{newton_fixed_p, Shooting};
use crate::continuation::periodic::{OrbitEnd, OrbitOptions};
use crate::continuation::problem::SwapLast;
use crate::continuation::{ContinuationError, ContinuationProblem};
use crate::maps::backward_whirl::{omega_stick, BarthaMass};
use crate::params::Params;
use crate::stick_slip::Mode;
use serde::Serialize;

/// The friction limit with which the pure-stick cycle of the stick-onset curve is
/// integrated (above any `|mu_needed|` of Fig. 9's range, `mu_o <= 0.3`): the cycle never
/// leaves stick, whatever `mu_o` of the curve.
pub const STICK_MU: f64 = 1.0;

/// Which boundary a curve follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BoundaryCurve {
    /// Pure stick to stick-slip (`SS`).
    StickOnset,
    /// End of the attracting cycle in contact (its loss of stability).
    LiftOff,
}

impl BoundaryCurve {
    /// Name in files.
    pub fn name(&self) -> &'static str {
        match self {
            BoundaryCurve::StickOnset => "stick-onset",
            BoundaryCurve::LiftOff => "lift-off",
        }
    }
    /// What the condition `g` is.
    pub fn how(&self) -> &'static str {
        match self {
            BoundaryCurve::StickOnset => "SS",
            BoundaryCurve::LiftOff => "stability",
        }
    }
}

/// The defining system of a boundary curve (module doc).
#[derive(Clone, Debug)]
pub struct BoundaryProblem {
    /// The parameters (`Omega`, `mu_o` replaced by `p`, `u[5]`).
    pub base: Params,
    /// The curve.
    pub curve: BoundaryCurve,
    /// Turns of the drive phase per period.
    pub turns: usize,
    /// The section point sticks (always on the stick-onset curve).
    pub stick_start: bool,
    /// Orbit integration settings.
    pub opts: OrbitOptions,
}

impl BoundaryProblem {
    /// The shooting flow at `mu_o` (the stick-onset curve's at [`STICK_MU`]).
    pub fn flow(&self, mu_o: f64) -> Result<BackwardFlow, ContinuationError> {
        if !(mu_o > 0.0 && mu_o.is_finite()) {
            return Err(ContinuationError::Domain(format!(
                "mu_o must be positive, got {mu_o}"
            )));
        }
        let mu = match self.curve {
            BoundaryCurve::StickOnset => STICK_MU,
            BoundaryCurve::LiftOff => mu_o,
        };
        let p = CycleParam::MuO.set(&self.base, mu);
        let mut f = BackwardFlow::new(p, CycleParam::Omega, self.turns, self.stick_start);
        f.opts = self.opts.clone();
        Ok(f)
    }

    /// The condition `g` at `u = (z0, T, mu_o)`, `Omega = p`.
    pub fn condition(&self, u: &[f64], p: f64) -> Result<f64, ContinuationError> {
        let flow = self.flow(u[5])?;
        match self.curve {
            BoundaryCurve::StickOnset => Ok(stick_mu_max(&flow, p, &u[..4], u[4])? - u[5]),
            BoundaryCurve::LiftOff => Ok(section_rho(&flow.orbit(p, &u[..4], u[4], true)?)? - 1.0),
        }
    }

    /// The cycle's numbers at `u`, `Omega = p` (on the stick-onset curve at the curve's
    /// `mu_o`: `mu_ratio_max` is `max |mu_needed| / mu_o`, 1 on the curve).
    pub fn info(&self, u: &[f64], p: f64) -> Result<BackwardInfo, ContinuationError> {
        let flow = self.flow(u[5])?;
        let mut info = cycle_info(&flow, &u[..5], p)?;
        if self.curve == BoundaryCurve::StickOnset {
            info.mu_ratio_max *= STICK_MU / u[5];
        }
        Ok(info)
    }

    /// [`Self::info`] and the section map's `rho` ([`section_rho`]) from one variational
    /// orbit (the same orbit each computes alone: the same numbers).
    pub fn info_rho(&self, u: &[f64], p: f64) -> Result<(BackwardInfo, f64), ContinuationError> {
        let flow = self.flow(u[5])?;
        let end = flow.orbit(p, &u[..4], u[4], true)?;
        let mut info = info_of_orbit(&flow, &u[..5], p, &end)?;
        if self.curve == BoundaryCurve::StickOnset {
            info.mu_ratio_max *= STICK_MU / u[5];
        }
        Ok((info, section_rho(&end)?))
    }
}

impl ContinuationProblem for BoundaryProblem {
    fn dim(&self) -> usize {
        6
    }

    fn residual(&self, u: &[f64], p: f64, out: &mut [f64]) -> Result<(), ContinuationError> {
        Shooting(self.flow(u[5])?).residual(&u[..5], p, &mut out[..5])?;
        out[5] = self.condition(u, p)?;
        Ok(())
    }

    /// Shooting rows from [`Shooting`] (analytic in `(z0, T)`, central differences in `p`),
    /// their `mu_o` column by central differences (zero on the stick-onset curve, whose flow
    /// does not see `mu_o`); the row of `g` by central differences, steps `1e-5 max(|x|,
    /// 1)` (truncation `1e-10`, rounding `1e-11 / 1e-5`: ample for Newton, which converges
    /// to the residual).
    fn jacobian(
        &self,
        u: &[f64],
        p: f64,
        ju: &mut [f64],
        jp: &mut [f64],
    ) -> Result<(), ContinuationError> {
        let shoot = Shooting(self.flow(u[5])?);
        let (mut j5, mut jp5) = ([0.0; 25], [0.0; 5]);
        shoot.jacobian(&u[..5], p, &mut j5, &mut jp5)?;
        for i in 0..5 {
            ju[i * 6..i * 6 + 5].copy_from_slice(&j5[i * 5..i * 5 + 5]);
            jp[i] = jp5[i];
            ju[i * 6 + 5] = 0.0;
        }
        if self.curve == BoundaryCurve::LiftOff {
            let h = f64::EPSILON.cbrt() * u[5].abs().max(1.0);
            let (mut a, mut b) = ([0.0; 5], [0.0; 5]);
            Shooting(self.flow(u[5] + h)?).residual(&u[..5], p, &mut a)?;
            Shooting(self.flow(u[5] - h)?).residual(&u[..5], p, &mut b)?;
            for i in 0..5 {
                ju[i * 6 + 5] = (a[i] - b[i]) / (2.0 * h);
            }
        }
        let mut x = u.to_vec();
        x.push(p);
        for k in 0..7 {
            if self.curve == BoundaryCurve::StickOnset && k == 5 {
                ju[35] = -1.0;
                continue;
            }
            let h = 1e-5 * x[k].abs().max(1.0);
            let mut xp = x.clone();
            xp[k] += h;
            let gp = self.condition(&xp[..6], xp[6])?;
            xp[k] -= 2.0 * h;
            let gm = self.condition(&xp[..6], xp[6])?;
            let d = (gp - gm) / (2.0 * h);
            if k < 6 {
                ju[30 + k] = d;
            } else {
                jp[5] = d;
            }
        }
        Ok(())
    }
}

/// The `(Omega, mu_o)` box of the curves.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CurveBox {
    /// `[Omega_min, Omega_max]`.
    pub omega: (f64, f64),
    /// `[mu_o_min, mu_o_max]`.
    pub mu_o: (f64, f64),
}

/// The test functions along a boundary curve: the `mu_o` edges of the box (`EP`,
/// terminal); `LO`, the cycle's smallest `F_n` (terminal: the rigid model stops holding);
/// on the stick-onset curve `ST`, the pure-stick cycle's `rho - 1` (its stability; not
/// terminal; `rho` from the section map, [`section_rho`], as on the lift-off curve: until
/// 2026-12-24 it was the monodromy's largest multiplier once the one nearest 1 was taken as
/// the trivial one); on the lift-off curve `SS`, minus its slip fraction (zero where the cycle at
/// the edge of stability becomes pure stick: the curve meets the stick-onset curve;
/// terminal, the formulation changes there).
pub struct BoundaryTests {
    /// The box.
    pub bounds: CurveBox,
    /// The curve.
    pub curve: BoundaryCurve,
}

impl TestFunctions<BoundaryProblem> for BoundaryTests {
    fn names(&self) -> Vec<String> {
        let last = match self.curve {
            BoundaryCurve::StickOnset => "ST",
            BoundaryCurve::LiftOff => "SS",
        };
        ["EP", "EP", "LO", last].map(String::from).to_vec()
    }
    fn eval(
        &self,
        prob: &BoundaryProblem,
        u: &[f64],
        p: f64,
        _t: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        let (info, rho) = prob.info_rho(u, p)?;
        let last = match prob.curve {
            BoundaryCurve::StickOnset => rho - 1.0,
            BoundaryCurve::LiftOff => -(1.0 - info.stick_fraction),
        };
        Ok(vec![
            u[5] - self.bounds.mu_o.0,
            u[5] - self.bounds.mu_o.1,
            info.f_n_min,
            last,
        ])
    }
    fn terminal(&self, k: usize) -> bool {
        k < 3 || self.curve == BoundaryCurve::LiftOff
    }
}

/// One point of a boundary curve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurvePoint {
    /// The curve.
    pub curve: BoundaryCurve,
    /// Drive speed.
    pub omega: f64,
    /// Friction coefficient.
    pub mu_o: f64,
    /// The condition followed: `SS`, `stability` or [`GRAZING`].
    pub how: &'static str,
    /// Empty, a special point (`LO`, `ST` on the stick-onset curve, `SS` on the lift-off
    /// curve; `GS`, the codim-2 point where the grazing-sliding stretch begins, and `PD`
    /// on that stretch), `EP` at an end or `start`.
    pub label: String,
    /// `(z0, T)` of the critical cycle.
    pub u: Vec<f64>,
    /// The section point's formulation.
    pub stick_start: bool,
    /// The condition `g` there (0 to Newton's tolerance).
    pub condition: f64,
    /// Smallest `F_n` over the cycle.
    pub f_n_min: f64,
    /// Stick fraction of the cycle.
    pub stick_fraction: f64,
}

/// A continued boundary curve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BoundaryRun {
    /// The curve.
    pub curve: BoundaryCurve,
    /// Where it started `(Omega, mu_o)`.
    pub start: (f64, f64),
    /// Points in order (the backward half reversed, then the forward).
    pub points: Vec<CurvePoint>,
    /// How the halves ended (backward, forward).
    pub ends: Vec<String>,
    /// Restarts past kinks: `(Omega, mu_o)` of the last point before each.
    pub kinks: Vec<(f64, f64)>,
    /// The parameters (`Omega`, `mu_o` set by the curve).
    pub base: Params,
    /// Turns of the drive phase per period.
    pub turns: usize,
    /// The slip mode of the lift-off curve's grazing-sliding stretch (`None` without one).
    pub slip_mode: Option<Mode>,
}

impl BoundaryRun {
    /// The defining system with the section point's formulation `stick_start`.
    pub fn problem(&self, stick_start: bool) -> BoundaryProblem {
        BoundaryProblem {
            base: self.base,
            curve: self.curve,
            turns: self.turns,
            stick_start,
            opts: OrbitOptions::default(),
        }
    }

    /// The grazing-sliding stretch's defining system ([`GrazingProblem`]), if there is one.
    pub fn grazing_problem(&self) -> Option<GrazingProblem> {
        Some(GrazingProblem {
            base: self.base,
            turns: self.turns,
            mode: self.slip_mode?,
            opts: OrbitOptions::default(),
        })
    }

    /// The defining system's residual at the curve point `q` (the system of its stretch:
    /// `q.how`), `u = (z0, T, mu_o)`, `Omega = q.omega`.
    pub fn residual_at(&self, q: &CurvePoint) -> Result<[f64; 6], ContinuationError> {
        let mut u = q.u.clone();
        u.push(q.mu_o);
        let mut r = [0.0; 6];
        if q.how == GRAZING {
            let g = self.grazing_problem().ok_or(ContinuationError::Singular)?;
            g.residual(&u, q.omega, &mut r)?;
        } else {
            self.problem(q.stick_start).residual(&u, q.omega, &mut r)?;
        }
        Ok(r)
    }
}

/// `CurvePoint::how` on the lift-off curve's grazing-sliding stretch.
pub const GRAZING: &str = "grazing-sliding";

/// Both curves (or why one failed).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BackwardCurves {
    /// The curves continued.
    pub curves: Vec<BoundaryRun>,
    /// Curves that could not be started or continued, with the reason.
    pub failures: Vec<(BoundaryCurve, String)>,
    /// The box.
    pub bounds: CurveBox,
}

impl BackwardCurves {
    /// Every point of every curve, in order.
    pub fn points(&self) -> impl Iterator<Item = &CurvePoint> {
        self.curves.iter().flat_map(|c| c.points.iter())
    }

    /// The curve's `Omega` at `mu_o`: Newton on the defining system at fixed `mu_o` (for
    /// `(z0, T, Omega)`) from the curve's point before the crossing, the guess interpolated
    /// linearly (the largest such `Omega` if the curve crosses `mu_o` more than once).
    pub fn omega_at(&self, curve: BoundaryCurve, mu_o: f64) -> Option<f64> {
        let c = self.curves.iter().find(|c| c.curve == curve)?;
        c.points
            .windows(2)
            .filter_map(|w| {
                let (a, b) = (&w[0], &w[1]);
                let (lo, hi) = (a.mu_o.min(b.mu_o), a.mu_o.max(b.mu_o));
                if !(mu_o >= lo && mu_o <= hi && hi > lo) {
                    return None;
                }
                let w0 = a.omega + (b.omega - a.omega) * (mu_o - a.mu_o) / (b.mu_o - a.mu_o);
                let mut v = a.u.clone();
                v.push(w0);
                let (v, _) = if a.how == GRAZING && b.how == GRAZING {
                    let g = c.grazing_problem()?;
                    newton_fixed_p(&SwapLast(&g), &v, mu_o, 1e-10, 12).ok()?
                } else {
                    let prob = c.problem(a.stick_start);
                    newton_fixed_p(&SwapLast(&prob), &v, mu_o, 1e-10, 12).ok()?
                };
                Some(v[5])
            })
            .fold(None, |m: Option<f64>, w| Some(m.map_or(w, |m| m.max(w))))
    }
}

/// The located start of the stick-onset curve: the pure-stick cycle at `Omega = omega`
/// (reached from the rolling start at `mu_o =` [`STICK_MU`]) and Newton at fixed `Omega`
/// for `mu_o = max |mu_needed|`.
pub fn stick_onset_start(base: &Params, omega: f64) -> Result<(BoundaryProblem, Vec<f64>), String> {
    let p = CycleParam::MuO.set(base, STICK_MU);
    let (flow, u) = start_cycle(&p, CycleParam::Omega, omega)?;
    if !flow.stick_start {
        return Err(format!(
            "no pure-stick cycle from the rolling start at Omega = {omega}"
        ));
    }
    let prob = BoundaryProblem {
        base: *base,
        curve: BoundaryCurve::StickOnset,
        turns: flow.turns,
        stick_start: true,
        opts: flow.opts.clone(),
    };
    let mut u6 = u;
    u6.push(0.1);
    u6[5] = stick_mu_max(
        &prob.flow(0.1).map_err(|e| e.to_string())?,
        omega,
        &u6[..4],
        u6[4],
    )
    .map_err(|e| e.to_string())?;
    let (u6, _) = newton_fixed_p(&prob, &u6, omega, 1e-9, 12)
        .map_err(|e| format!("stick onset at Omega = {omega}: {e}"))?;
    Ok((prob, u6))
}

/// The located start of the lift-off curve: the backward-whirl branch at `mu_o = mu`
/// from `omega_hi` down to `omega_lo`, the first point where `rho` passes 1 after a stable
/// one, `Omega` interpolated there and Newton at fixed `Omega` for `(z0, T, mu_o)`.
pub fn lift_off_start(
    base: &Params,
    mu: f64,
    omega_hi: f64,
    omega_lo: f64,
    set: &Settings,
) -> Result<(BoundaryProblem, Vec<f64>, f64), String> {
    let p = CycleParam::MuO.set(base, mu);
    // The branch's own steps (as `continue backward-whirl`), not the curves' longer ones.
    let bset = Settings {
        ds: 0.02,
        ds_max: 0.1,
        ..*set
    };
    let b = continue_backward(&p, CycleParam::Omega, omega_hi, omega_lo, &bset, 40)?;
    let rho = |q: &super::branch::BackwardPoint| -> Option<f64> {
        let flow = BackwardFlow::new(b.base, b.param, b.turns, q.stick_start);
        section_rho(&flow.orbit(q.p, &q.u[..4], q.u[4], true).ok()?).ok()
    };
    let mut prev: Option<(usize, f64)> = None;
    for (k, q) in b.points.iter().enumerate() {
        let Some(r) = rho(q) else { continue };
        if let Some((j, rj)) = prev.filter(|&(_, rj)| rj < 1.0 && r >= 1.0) {
            let a = &b.points[j];
            let w = a.p + (q.p - a.p) * (1.0 - rj) / (r - rj);
            // Either formulation of the section point, from either end of the bracket.
            let mut last_err = String::new();
            for (from, stick) in [(a, a.stick_start), (q, q.stick_start), (a, !a.stick_start)] {
                let prob = BoundaryProblem {
                    base: *base,
                    curve: BoundaryCurve::LiftOff,
                    turns: b.turns,
                    stick_start: stick,
                    opts: OrbitOptions::default(),
                };
                // Newton at fixed mu_o for (z0, T, Omega): rho crosses 1 in Omega there.
                let mut v = from.u.clone();
                v.push(w);
                match newton_fixed_p(&SwapLast(&prob), &v, mu, 1e-9, 12) {
                    Ok((v, _)) => {
                        let (u6, w) = InMu::swap(&v, mu);
                        return Ok((prob, u6, w));
                    }
                    Err(e) => last_err = e.to_string(),
                }
            }
            return Err(format!(
                "loss of stability at Omega = {w}, mu_o = {mu}: {last_err}"
            ));
        }
        prev = Some((k, r));
    }
    Err(format!(
        "the branch at mu_o = {mu} from Omega = {omega_hi} to {omega_lo} does not lose stability ({:?})",
        b.end
    ))
}

/// The largest modulus among the eigenvalues of the section map's Jacobian
/// `(I - f e_psi^T / f_psi) M` (`psi = 0` to `psi = 2 pi q`; `M` the monodromy of `end`, `f`
/// the field at its end): the non-trivial Floquet multipliers, with 0 in place of the
/// trivial one, so no multiplier has to be told from the trivial one. (At a fold of cycles
/// the monodromy has a Jordan block at 1: its two eigenvalues next to 1 split by the square
/// root of the integration error, about 1e-5, and picking the one nearest 1 as the trivial
/// one makes `rho - 1` noise of that size: Newton on the curve fails there.) The same
/// matrix as `shooting::section_jacobian` (the map's capture test).
pub fn section_rho(end: &OrbitEnd) -> Result<f64, ContinuationError> {
    let s = super::shooting::section_jacobian(end)?;
    let (re, im) = floquet(&s, 4, false).multipliers[0];
    Ok(re.hypot(im))
}

/// The engine settings of the curves: `ds` 0.05, `ds_max` 0.5 (the arclength is dominated by
/// `gamma'(0)`, about `-10 Omega` in stick: a step of 0.5 moves `Omega` by about 0.05), at most
/// 300 points per half, Newton tolerances 1e-9 (the shooting residual holds the orbit
/// integration's error, about `1e-10`).
pub fn boundary_settings() -> Settings {
    Settings {
        ds: 0.05,
        ds_max: 0.5,
        max_points: 300,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        ..Settings::default()
    }
}

/// Both curves inside `bounds` (module doc): the stick-onset curve from `Omega = 1`, the
/// lift-off curve from the branch at `mu_o = 0.1` (clamped into the box).
pub fn backward_curves(base: &Params, bounds: CurveBox, set: &Settings) -> BackwardCurves {
    let mut out = BackwardCurves {
        curves: Vec::new(),
        failures: Vec::new(),
        bounds,
    };
    // The stick-onset start (mu_o = max |mu_needed| at Omega = 1) may lie outside the box
    // in mu_o: the curve is continued in the box widened past it (by a tenth of the start's
    // mu_o, so that the start is not on an edge, where the edge's test function is 0 and
    // the half that should go into the box may end at once), then cut to the box.
    let w0 = 1.0_f64.clamp(bounds.omega.0, bounds.omega.1);
    let ss = stick_onset_start(base, w0).and_then(|(prob, u)| {
        let margin = 0.1 * u[5].abs();
        let wide = CurveBox {
            omega: bounds.omega,
            mu_o: (
                bounds.mu_o.0.min(u[5] - margin),
                bounds.mu_o.1.max(u[5] + margin),
            ),
        };
        let mut run = run_curve(prob, u, w0, wide, set)?;
        cut_to_box(&mut run, &bounds);
        Ok(run)
    });
    let mu = 0.1_f64.clamp(bounds.mu_o.0, bounds.mu_o.1);
    let w_hi = (2.0 * omega_stick(base.zeta_b, base.r_over_delta, 0.9, BarthaMass::Rotor, mu))
        .max(0.5)
        .min(bounds.omega.1);
    let lo = lift_off_start(base, mu, w_hi, bounds.omega.0.max(0.05), set)
        .and_then(|(prob, u, w)| run_curve(prob, u, w, bounds, set))
        .map(|mut run| {
            grazing_stretch(&mut run, bounds, set);
            run
        });
    for (c, r) in [
        (BoundaryCurve::StickOnset, ss),
        (BoundaryCurve::LiftOff, lo),
    ] {
        match r {
            Ok(run) => out.curves.push(run),
            Err(e) => out.failures.push((c, e)),
        }
    }
    out
}

/// Keep the points of `run` inside `bounds` in `mu_o` (the first stretch), the ends cut
/// labelled `EP`.
fn cut_to_box(run: &mut BoundaryRun, bounds: &CurveBox) {
    let inside =
        |q: &CurvePoint| q.mu_o >= bounds.mu_o.0 - 1e-12 && q.mu_o <= bounds.mu_o.1 + 1e-12;
    let Some(a) = run.points.iter().position(inside) else {
        run.points.clear();
        return;
    };
    let n = run.points[a..].iter().take_while(|q| inside(q)).count();
    let cut = (a > 0, a + n < run.points.len());
    run.points = run.points[a..a + n].to_vec();
    if cut.0 {
        run.points[0].label = "EP".into();
        run.ends[0] = "box edge in mu_o".into();
    }
    if cut.1 {
        run.points[n - 1].label = "EP".into();
        run.ends[1] = "box edge in mu_o".into();
    }
}

/// One half of a curve: its points with the problem each was solved on, the kinks and the
/// end.
struct Half {
    points: Vec<(Point, bool, String)>,
    kinks: Vec<(f64, f64)>,
    end: EndReason,
    /// How the half ended, where [`end_text`] of `end` does not say enough (the `GS` end).
    note: Option<String>,
}

impl Half {
    fn end_text(&self) -> String {
        self.note.clone().unwrap_or_else(|| end_text(&self.end))
    }
}

/// Where a step of the lift-off curve fails with the critical cycle's stick fraction below
/// this and falling, its stick interval is vanishing: the half ends there (`GS`, see
/// [`stick_vanishes`]).
const STICK_VANISHES: f64 = 0.02;

/// A restart past a kink that lands within this distance (in walk steps,
/// [`super::walk::walk_steps`]) of the part of the half already traced retraces it
/// ([`retraces`]) and is refused.
const RETRACE_TOL: f64 = 0.05;

/// At most this many restarts per half (each a walk or a step past a kink).
const MAX_KINKS: usize = 40;

/// The engine's smallest step on the curves: where the step halves down to it, the engine is
/// at a kink and the walk takes over (smaller steps only crept up to the kink, ever more
/// slowly: the cost of the lower half of the lift-off curve).
const DS_MIN: f64 = 1e-3;

/// Steps of the first walk past a kink ([`super::walk`]); doubled, up to [`MAX_WALK`], after
/// each engine piece of fewer than [`RUN`] points (a run of kinks).
const WALK_STEPS: usize = 3;

/// Longest walk.
const MAX_WALK: usize = 48;

/// An engine piece shorter than this (points) between two kinks makes the next walk longer.
const RUN: usize = 4;

/// The walk's step in the parameter that moves most, as a fraction of the box's width in it.
const WALK_FRAC: f64 = 0.01;

/// Steps tried, smallest first, to step past a kink.
const KINK_STEPS: [f64; 4] = [1e-4, 1e-3, 1e-2, 3e-2];

/// The curve both ways from its located point `(u, Omega = w)`.
pub fn run_curve(
    prob: BoundaryProblem,
    u: Vec<f64>,
    w: f64,
    bounds: CurveBox,
    set: &Settings,
) -> Result<BoundaryRun, String> {
    let tests = BoundaryTests {
        bounds,
        curve: prob.curve,
    };
    let set = Settings {
        p_min: bounds.omega.0,
        p_max: bounds.omega.1,
        newton_tol: set.newton_tol.max(1e-9),
        step_tol: set.step_tol.max(1e-9),
        ds_min: set.ds_min.max(DS_MIN),
        ..*set
    };
    let start = Start {
        u: u.clone(),
        p: w,
        tangent: None,
    };
    let half = |dir: f64| {
        continue_half(
            &prob,
            &tests,
            &start,
            &Settings {
                direction: dir,
                ..set
            },
        )
    };
    let (back, fwd) = (half(-1.0)?, half(1.0)?);
    let mut pts: Vec<CurvePoint> = Vec::new();
    let mut on: Vec<bool> = Vec::new();
    for (q, stick, label) in back.points.iter().rev().chain(fwd.points.iter().skip(1)) {
        let mut pr = prob.clone();
        pr.stick_start = *stick;
        let (mut c, ok) = curve_point(&pr, q);
        c.label = label.clone();
        pts.push(c);
        on.push(ok);
    }
    let n = back.points.len();
    if let Some(q) = pts.get_mut(n.saturating_sub(1)) {
        q.label = "start".into();
    }
    // EP only where the curve leaves the box (or the point budget is spent); MX (AUTO's
    // label for no convergence) where a step failed and no restart got past it.
    let end_label = |e: &EndReason| match e {
        EndReason::Terminal { label } => label.clone(),
        EndReason::StepFailed { .. } => "MX".to_string(),
        _ => "EP".to_string(),
    };
    if let Some(q) = pts.first_mut() {
        q.label = end_label(&back.end);
    }
    if let Some(q) = pts.last_mut() {
        q.label = end_label(&fwd.end);
    }
    // A point the engine returned off the curve (a located terminal point where the
    // corrector jumped to another cycle: the lift-off curve's SS end, where the cycle turns
    // pure stick) is dropped; the end point then reads EP, the end's text says why.
    let n0 = pts.len();
    let first_off = on.first().is_some_and(|ok| !ok);
    let last_off = on.last().is_some_and(|ok| !ok);
    let mut keep = on.iter();
    pts.retain(|_| *keep.next().expect("one flag per point"));
    if pts.len() < n0 {
        if let Some(q) = pts.first_mut().filter(|_| first_off) {
            q.label = "EP".into();
        }
        if let Some(q) = pts.last_mut().filter(|_| last_off) {
            q.label = "EP".into();
        }
    }
    let ends = vec![back.end_text(), fwd.end_text()];
    let mut kinks = back.kinks;
    kinks.extend(fwd.kinks);
    Ok(BoundaryRun {
        curve: prob.curve,
        start: (w, u[5]),
        points: pts,
        ends,
        kinks,
        base: prob.base,
        turns: prob.turns,
        slip_mode: None,
    })
}

/// `prob` with the section point's formulation `stick`.
fn c_prob(prob: &BoundaryProblem, stick: bool) -> BoundaryProblem {
    BoundaryProblem {
        stick_start: stick,
        ..prob.clone()
    }
}

/// The curve's point at `q`, and whether it solves the defining system to the walk's
/// residual tolerance ([`residual_on_curve`]; the condition is computed once for both).
fn curve_point(prob: &BoundaryProblem, q: &Point) -> (CurvePoint, bool) {
    let ir = prob.info_rho(&q.u, q.p).ok();
    let condition = match (prob.curve, &ir) {
        (BoundaryCurve::LiftOff, Some((_, rho))) => rho - 1.0,
        (BoundaryCurve::LiftOff, None) => f64::NAN,
        (BoundaryCurve::StickOnset, _) => prob.condition(&q.u, q.p).unwrap_or(f64::NAN),
    };
    let mut r = [0.0; 6];
    r[5] = condition;
    let shot = prob
        .flow(q.u[5])
        .and_then(|f| Shooting(f).residual(&q.u[..5], q.p, &mut r[..5]));
    let ok = shot.is_ok() && residual_on_curve(&r);
    let info = ir.map(|(i, _)| i);
    let c = CurvePoint {
        curve: prob.curve,
        omega: q.p,
        mu_o: q.u[5],
        how: prob.curve.how(),
        label: String::new(),
        u: q.u[..5].to_vec(),
        stick_start: prob.stick_start,
        condition,
        f_n_min: info.as_ref().map_or(f64::NAN, |i| i.f_n_min),
        stick_fraction: info.as_ref().map_or(f64::NAN, |i| i.stick_fraction),
    };
    (c, ok)
}

/// How a half ended, as text.
pub fn end_text(e: &EndReason) -> String {
    match e {
        EndReason::ParameterBound { bound } => format!("box edge Omega = {bound}"),
        EndReason::Terminal { label } if label == "EP" => "box edge in mu_o".into(),
        EndReason::Terminal { label } if label == "LO" => {
            "LO: the critical cycle's smallest F_n reached 0".into()
        }
        EndReason::Terminal { label } => format!("{label} (terminal test)"),
        EndReason::Closed => "the curve closed".into(),
        EndReason::MaxPoints => "point budget spent".into(),
        EndReason::StepFailed { ds, reason } => format!("step failed at ds = {ds:e}: {reason}"),
    }
}

/// One half from `start`; where a step fails (a kink of the shooting map), the curve is
/// walked past it by natural-parameter steps ([`super::walk`]: [`WALK_STEPS`], more after
/// each short engine piece, in the parameter that moved most) and the engine goes on from
/// the walk's last point along its secant. Where not even the walk's first step converges,
/// the last point is posed again with the other formulation of its section point, or the
/// parameter that moved most is stepped past the kink by [`KINK_STEPS`] with the other
/// solved by Newton (at most [`MAX_KINKS`] restarts).
fn continue_half(
    prob: &BoundaryProblem,
    tests: &BoundaryTests,
    start: &Start,
    set: &Settings,
) -> Result<Half, String> {
    let mut half = Half {
        points: Vec::new(),
        kinks: Vec::new(),
        end: EndReason::MaxPoints,
        note: None,
    };
    let (mut prob, mut start) = (prob.clone(), start.clone());
    let mut walk_len = WALK_STEPS;
    loop {
        // The piece's points, a restart's repeated first point counted (the walk's length
        // depends on it, as before that point was merged).
        let mut piece = 0;
        let s = Settings {
            max_points: set.max_points.saturating_sub(half.points.len()).max(2),
            ..*set
        };
        let b = match continue_branch(&prob, tests, &start, &s) {
            Ok(b) => b,
            Err(e) if half.points.is_empty() => return Err(e.to_string()),
            Err(e) => {
                half.end = EndReason::StepFailed {
                    ds: 0.0,
                    reason: format!("no restart past the kink: {e}"),
                };
                break;
            }
        };
        for q in b.points {
            let label = b
                .specials
                .iter()
                .find(|sp| sp.point == q && sp.label != "EP")
                .map(|sp| sp.label.clone())
                .unwrap_or_default();
            // A located point may come twice (as the special point and as the point the
            // engine continues from), and a restart's first point is the walk's last one
            // solved again (equal to the solve's tolerance): one row, with the label.
            if let Some(last) = half.points.last_mut().filter(|l| same_point(&l.0, &q)) {
                if !(last.0.p == q.p && last.0.u == q.u) {
                    piece += 1;
                }
                if last.2.is_empty() {
                    last.2 = label;
                }
                continue;
            }
            half.points.push((q, prob.stick_start, label));
            piece += 1;
        }
        half.end = b.end;
        if !matches!(half.end, EndReason::StepFailed { .. }) || half.kinks.len() >= MAX_KINKS {
            break;
        }
        if prob.curve == BoundaryCurve::LiftOff {
            if let Some(note) = stick_vanishes(&prob, &half.points) {
                half.points.last_mut().expect("a piece has points").2 = "GS".into();
                half.end = EndReason::Terminal { label: "GS".into() };
                half.note = Some(note);
                break;
            }
        }
        let a = half.points.last().expect("a piece has points").0.clone();
        half.kinks.push((a.p, a.u[5]));
        let moved = |q: &Point| (q.p - a.p).abs().max((q.u[5] - a.u[5]).abs());
        if let Some(b) = half.points.iter().rev().find(|q| moved(&q.0) > 1e-4) {
            if piece < RUN && half.kinks.len() > 1 {
                walk_len = (walk_len * 2).min(MAX_WALK);
            } else {
                walk_len = WALK_STEPS;
            }
            let (q, h) = walk_param(&a, &b.0, &tests.bounds, WALK_FRAC);
            let walked = walk(&prob, tests, &a, &b.0, q, h, walk_len)
                .filter(|(_, w)| !retraces(&half.points, &w.points[0].0, &tests.bounds));
            if let Some((p2, w)) = walked {
                half.points.extend(w.points);
                if let Some(end) = w.end {
                    half.end = end;
                    break;
                }
                let z = &half.points.last().expect("the walk has points").0;
                start = Start {
                    u: z.u.clone(),
                    p: z.p,
                    tangent: Some(z.tangent.clone()),
                };
                prob = p2;
                continue;
            }
        }
        let Some((p2, next)) = jump_kink(&prob, &half.points, &tests.bounds) else {
            if let EndReason::StepFailed { reason, .. } = &mut half.end {
                *reason = format!(
                    "{reason}; no restart past the kink at (Omega, mu_o) = ({:.5}, {:.5}) \
                     (none converged, or each landed on the part of the curve already traced)",
                    a.p, a.u[5]
                );
            }
            break;
        };
        (prob, start) = (p2, next);
    }
    Ok(half)
}

/// Whether the lift-off curve's critical cycle is losing its stick interval at the half's
/// last point (stick fraction below [`STICK_VANISHES`] and smaller than at the point
/// before): the fold of the stick-slip cycle meets the boundary where its stick interval
/// vanishes (the slip cycle grazes `v_rel = 0`: a grazing-sliding point), a codim-2 point,
/// and the defining system stops being regular there (the stick entry's saltation matrix
/// divides by `dv_rel/dtau`, which vanishes at the grazing, and the located entry's error
/// grows as the square root of the integration error: the engine's and the walk's Newton
/// stall just above the tolerance). Returns the end's text, with the codim-2 point
/// extrapolated linearly in the stick fraction from the last two points.
fn stick_vanishes(prob: &BoundaryProblem, points: &[(Point, bool, String)]) -> Option<String> {
    let (a, sa, _) = points.last()?;
    let (b, sb) = points
        .iter()
        .rev()
        .find(|q| q.0.p != a.p || q.0.u[5] != a.u[5])
        .map(|q| (&q.0, &q.1))?;
    let sf = |q: &Point, stick: bool| c_prob(prob, stick).info(&q.u, q.p).ok();
    let (fa, fb) = (sf(a, *sa)?.stick_fraction, sf(b, *sb)?.stick_fraction);
    if !(fa < STICK_VANISHES && fa < fb) {
        return None;
    }
    let s = fa / (fb - fa);
    let (w, m) = (a.p + s * (a.p - b.p), a.u[5] + s * (a.u[5] - b.u[5]));
    Some(format!(
        "GS: the critical cycle's stick interval vanishes (stick fraction {fa:.2e} at the last \
         point, extrapolated to 0 at (Omega, mu_o) = ({w:.5}, {m:.5})): the fold of the \
         stick-slip cycle meets the grazing-sliding boundary, where the defining system \
         stops being regular"
    ))
}

/// Whether the point `z` (a restart past the kink at the half's last point `a`) lies on
/// the part of the half already traced: within [`RETRACE_TOL`] walk steps of a segment
/// between two of its points that is not wholly nearer to `a` than `z` is (the distances
/// in walk steps, [`walk_steps`]). Such a restart would trace the curve a second time (on
/// main c53cf6f the lift-off curve's restart past its lower end, 0.01 lower in `Omega`,
/// landed on the curve 30 points back and retraced it to the top of the box).
fn retraces(points: &[(Point, bool, String)], z: &Point, bounds: &CurveBox) -> bool {
    let Some(a) = points.last() else {
        return false;
    };
    let (hw, hm) = walk_steps(bounds, WALK_FRAC);
    let s = |q: &Point| (q.p / hw, q.u[5] / hm);
    let d = |x: (f64, f64), y: (f64, f64)| (x.0 - y.0).hypot(x.1 - y.1);
    let (za, zz) = (s(&a.0), s(z));
    let r = d(zz, za);
    points.windows(2).any(|w| {
        let (x, y) = (s(&w[0].0), s(&w[1].0));
        if d(x, za).max(d(y, za)) <= r {
            return false;
        }
        // Distance from zz to the segment x-y.
        let (ex, ey) = (y.0 - x.0, y.1 - x.1);
        let l2 = ex * ex + ey * ey;
        let t = if l2 > 0.0 {
            (((zz.0 - x.0) * ex + (zz.1 - x.1) * ey) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        d(zz, (x.0 + t * ex, x.1 + t * ey)) < RETRACE_TOL
    })
}

/// Whether two points of a half are the same point to the solve's tolerance (`Omega` and
/// every unknown within `1e-8 (1 + |x|)`).
fn same_point(a: &Point, b: &Point) -> bool {
    let near = |x: f64, y: f64| (x - y).abs() <= 1e-8 * (1.0 + x.abs());
    near(a.p, b.p) && a.u.len() == b.u.len() && a.u.iter().zip(&b.u).all(|(x, y)| near(*x, *y))
}

/// A restart past a kink (see [`continue_half`]).
fn jump_kink(
    prob: &BoundaryProblem,
    points: &[(Point, bool, String)],
    bounds: &CurveBox,
) -> Option<(BoundaryProblem, Start)> {
    let a = &points.last()?.0;
    let moved = |q: &Point| (q.p - a.p).abs().max((q.u[5] - a.u[5]).abs());
    let b = &points.iter().rev().find(|q| moved(&q.0) > 1e-4)?.0;
    let (dw, dm) = (a.p - b.p, a.u[5] - b.u[5]);
    let inside = |w: f64, m: f64| {
        w >= bounds.omega.0 && w <= bounds.omega.1 && m >= bounds.mu_o.0 && m <= bounds.mu_o.1
    };
    let fresh = |u: &[f64], w: f64| {
        let z = Point {
            u: u.to_vec(),
            p: w,
            tangent: Vec::new(),
            tests: Vec::new(),
            ds: 0.0,
            newton_iterations: 0,
        };
        !retraces(points, &z, bounds)
    };
    let mut forms = vec![prob.clone()];
    if prob.curve == BoundaryCurve::LiftOff {
        let mut other = prob.clone();
        other.stick_start = !prob.stick_start;
        forms.push(other);
    }
    for pr in &forms {
        for in_omega in [dw.abs() >= dm.abs(), dw.abs() < dm.abs()] {
            for dp in KINK_STEPS {
                let Some((u, w)) =
                    solve_stepped(pr, a, in_omega, dp * dw.signum(), dp * dm.signum())
                else {
                    continue;
                };
                if !inside(w, u[5]) || !fresh(&u, w) {
                    continue;
                }
                let mut t: Vec<f64> = u.iter().zip(&a.u).map(|(x, y)| x - y).collect();
                t.push(w - a.p);
                let l = t.iter().map(|v| v * v).sum::<f64>().sqrt();
                if !(l > 0.0) {
                    continue;
                }
                t.iter_mut().for_each(|v| *v /= l);
                return Some((
                    pr.clone(),
                    Start {
                        u,
                        p: w,
                        tangent: Some(t),
                    },
                ));
            }
        }
    }
    None
}

/// Newton from point `a` with `Omega` stepped by `dw` (`in_omega`) or `mu_o` by `dm`, the
/// other unknown free. Returns `(u, Omega)`.
fn solve_stepped(
    prob: &BoundaryProblem,
    a: &Point,
    in_omega: bool,
    dw: f64,
    dm: f64,
) -> Option<(Vec<f64>, f64)> {
    let mut u0 = a.u.clone();
    if prob.stick_start {
        let prm = CycleParam::MuO.set(&prob.base, u0[5]);
        u0[2] = -(a.p + u0[3]) * prm.r_over_delta;
    }
    if in_omega {
        let w = a.p + dw;
        return newton_fixed_p(prob, &u0, w, 1e-9, 12)
            .ok()
            .map(|(u, _)| (u, w));
    }
    let m = a.u[5] + dm;
    let (v, _) = InMu::swap(&u0, a.p);
    let (v, _) = newton_fixed_p(&SwapLast(prob), &v, m, 1e-9, 12).ok()?;
    Some(InMu::swap(&v, m))
}

/// The system with `Omega` and `mu_o` exchanged: unknowns `[z0, T, Omega]`, parameter
/// `mu_o`.
type InMu<'a> = SwapLast<'a, BoundaryProblem>;
