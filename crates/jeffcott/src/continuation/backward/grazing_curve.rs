//! The lift-off curve below its `GS` point: the grazing-sliding boundary in `(Omega,
//! mu_o)` ([`super::grazing`]). The fold of the stick-slip cycle (the upper stretch of the
//! lift-off curve, [`super::curves`]) ends where it meets the grazing-sliding curve, where
//! the critical cycle's stick interval vanishes: a codim-2 point (`GS`). Below it the
//! attracting stick-slip cycle does not fold: its stick interval shrinks to 0 at a
//! grazing-sliding point where it meets an unstable pure-slip cycle, and both end there
//! (a non-smooth fold: the sliding side's limit multiplier `rho_sliding` below 1, the slip
//! cycle's real multiplier above 1). So the boundary of the attracting cycle in contact
//! is the grazing-sliding curve from `GS` down.
//!
//! The stretch is the defining system [`GrazingProblem`] (the slip cycle with `min s v_rel =
//! 0`) continued by the pseudo-arclength engine from the fold stretch's `GS` end (Newton at
//! fixed `Omega` for `(z0, T, mu_o)` from the critical cycle there, whose stick fraction is a
//! few 1e-3), both ways: one half meets `rho_sliding = 1` (the codim-2 point, located, the
//! stretch's first point, labelled `GS`), the other leaves the box (`EP`) or meets `LO`
//! (the slip cycle's smallest `F_n` reaching 0). Test functions along it: the box's `mu_o`
//! edges, `LO`, `GS` (a multiplier of the sliding side's limit through +1:
//! [`super::grazing::GrazingInfo::sliding_test`] at 1), all terminal, and `PD` (one through
//! -1: the stick-slip cycle's period doubling meets the grazing, another codim-2 point; not
//! terminal: between two `PD` points the stick-slip cycle next to the grazing is unstable, so
//! that part of the stretch bounds no attracting cycle, docs/backward-whirl.md).

use super::curves::{end_text, BoundaryRun, CurveBox, CurvePoint, GRAZING};
use super::grazing::GrazingProblem;
use crate::continuation::arclength::{
    continue_branch, Branch, EndReason, Settings, Start, TestFunctions,
};
use crate::continuation::periodic::shooting::newton_fixed_p;
use crate::continuation::periodic::OrbitOptions;
use crate::continuation::problem::SwapLast;
use crate::continuation::ContinuationError;
use crate::stick_slip::Mode;

/// The test functions along the grazing-sliding stretch (module doc).
pub struct GrazingTests {
    /// The box.
    pub bounds: CurveBox,
}

impl TestFunctions<GrazingProblem> for GrazingTests {
    fn names(&self) -> Vec<String> {
        ["EP", "EP", "LO", "GS", "PD"].map(String::from).to_vec()
    }
    fn eval(
        &self,
        prob: &GrazingProblem,
        u: &[f64],
        p: f64,
        _t: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        let info = prob.info(u, p)?;
        Ok(vec![
            u[5] - self.bounds.mu_o.0,
            u[5] - self.bounds.mu_o.1,
            info.f_n_min,
            info.sliding_test(1.0),
            info.sliding_test(-1.0),
        ])
    }
    fn terminal(&self, k: usize) -> bool {
        k < 4
    }
}

/// The slip mode next to the vanishing stick interval of the critical cycle `info`: the
/// mode before its stick entry.
pub(crate) fn slip_mode(modes: &[Mode]) -> Option<Mode> {
    let n = modes.len();
    (0..n)
        .find(|&k| modes[k] == Mode::Stick)
        .map(|k| modes[(k + n - 1) % n])
        .filter(|m| *m != Mode::Stick)
        .or_else(|| modes.iter().copied().find(|m| *m != Mode::Stick))
}

/// The located start: Newton at fixed `Omega` for `(z0, T, mu_o)` from the fold stretch's
/// `GS` end `q` (its critical cycle's section point slips: the slip cycle's state there),
/// else at fixed `mu_o` for `(z0, T, Omega)`.
fn grazing_start(g: &GrazingProblem, q: &CurvePoint) -> Result<(Vec<f64>, f64), String> {
    let mut u = q.u.clone();
    u.push(q.mu_o);
    if let Ok((u1, _)) = newton_fixed_p(g, &u, q.omega, 1e-10, 12) {
        return Ok((u1, q.omega));
    }
    let mut v = q.u.clone();
    v.push(q.omega);
    let (v, _) = newton_fixed_p(&SwapLast(g), &v, q.mu_o, 1e-10, 12)
        .map_err(|e| format!("the grazing-sliding point next to GS: {e}"))?;
    Ok(SwapLast::<GrazingProblem>::swap(&v, q.mu_o))
}

/// A point of the stretch as a curve point.
fn curve_point(
    g: &GrazingProblem,
    q: &crate::continuation::arclength::Point,
    label: &str,
) -> CurvePoint {
    let info = g.info(&q.u, q.p).ok();
    CurvePoint {
        curve: super::curves::BoundaryCurve::LiftOff,
        omega: q.p,
        mu_o: q.u[5],
        how: GRAZING,
        label: label.to_string(),
        u: q.u[..5].to_vec(),
        stick_start: false,
        condition: info.as_ref().map_or(f64::NAN, |i| i.v_rel_min),
        f_n_min: info.as_ref().map_or(f64::NAN, |i| i.f_n_min),
        stick_fraction: 0.0,
    }
}

/// The labelled points of an engine run, located ones with their label.
fn labelled(b: &Branch) -> Vec<(crate::continuation::arclength::Point, String)> {
    let mut out: Vec<(crate::continuation::arclength::Point, String)> = Vec::new();
    for q in &b.points {
        let label = b
            .specials
            .iter()
            .find(|sp| sp.point == *q && sp.label != "EP")
            .map(|sp| sp.label.clone())
            .unwrap_or_default();
        if let Some(last) = out.last_mut().filter(|l| l.0.p == q.p && l.0.u == q.u) {
            if last.1.is_empty() {
                last.1 = label;
            }
            continue;
        }
        out.push((q.clone(), label));
    }
    out
}

/// Append the grazing-sliding stretch to the lift-off curve `run` at its `GS` end (module
/// doc): the stretch from the codim-2 point `GS` to where it leaves the box; the fold
/// stretch's end loses its label, the end's text says both. Where the fold stretch has no
/// `GS` end nothing changes; where the stretch cannot be started or continued, the end's
/// text says why.
pub fn grazing_stretch(run: &mut BoundaryRun, bounds: CurveBox, set: &Settings) {
    let n = run.points.len();
    let at_end = match (run.points.first(), run.points.last()) {
        (_, Some(q)) if q.label == "GS" => n - 1,
        (Some(q), _) if q.label == "GS" => 0,
        _ => return,
    };
    let e = if at_end == 0 { 0 } else { 1 };
    let q = run.points[at_end].clone();
    let mut u = q.u.clone();
    u.push(q.mu_o);
    let Some(mode) = run
        .problem(q.stick_start)
        .info(&u, q.omega)
        .ok()
        .and_then(|i| slip_mode(&i.modes))
    else {
        run.ends[e] += "; no grazing-sliding stretch (the critical cycle's modes)";
        return;
    };
    let g = GrazingProblem {
        base: run.base,
        turns: run.turns,
        mode,
        opts: OrbitOptions::default(),
    };
    let (u0, w0) = match grazing_start(&g, &q) {
        Ok(s) => s,
        Err(why) => {
            run.ends[e] += &format!("; no grazing-sliding stretch: {why}");
            return;
        }
    };
    let tests = GrazingTests { bounds };
    let start = Start {
        u: u0,
        p: w0,
        tangent: None,
    };
    let half = |dir: f64| {
        let s = Settings {
            direction: dir,
            p_min: bounds.omega.0,
            p_max: bounds.omega.1,
            ..*set
        };
        continue_branch(&g, &tests, &start, &s)
    };
    let (a, b) = match (half(-1.0), half(1.0)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(x), _) | (_, Err(x)) => {
            run.ends[e] += &format!("; no grazing-sliding stretch: {x}");
            return;
        }
    };
    // The half that meets GS (rho_sliding = 1) runs back to the codim-2 point: reversed,
    // it comes first; the other goes on from the start.
    let is_gs = |b: &Branch| matches!(&b.end, EndReason::Terminal { label } if label == "GS");
    let (to_gs, on) = if is_gs(&a) || !is_gs(&b) {
        (a, b)
    } else {
        (b, a)
    };
    let mut pts: Vec<CurvePoint> = labelled(&to_gs)
        .iter()
        .rev()
        .map(|(p, l)| curve_point(&g, p, l))
        .collect();
    pts.extend(
        labelled(&on)
            .iter()
            .skip(1)
            .map(|(p, l)| curve_point(&g, p, l)),
    );
    let end_label = |b: &Branch| match &b.end {
        EndReason::Terminal { label } => label.clone(),
        EndReason::StepFailed { .. } => "MX".to_string(),
        _ => "EP".to_string(),
    };
    if let Some(p) = pts.first_mut() {
        p.label = end_label(&to_gs);
    }
    if let Some(p) = pts.last_mut() {
        p.label = end_label(&on);
    }
    let text = format!(
        "{}; then the grazing-sliding stretch from ({:.5}, {:.5}) ({}) to ({:.5}, {:.5}): {}",
        run.ends[e],
        pts.first().map_or(f64::NAN, |p| p.omega),
        pts.first().map_or(f64::NAN, |p| p.mu_o),
        end_text(&to_gs.end),
        pts.last().map_or(f64::NAN, |p| p.omega),
        pts.last().map_or(f64::NAN, |p| p.mu_o),
        end_text(&on.end),
    );
    run.ends[e] = text;
    run.points[at_end].label.clear();
    run.slip_mode = Some(mode);
    if at_end == 0 {
        pts.reverse();
        pts.extend(run.points.drain(..));
        run.points = pts;
    } else {
        run.points.extend(pts);
    }
}
