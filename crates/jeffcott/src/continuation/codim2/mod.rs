//! Two-parameter curves of special points of the forward whirl in `(Omega, mu_o)`, each a
//! minimally augmented system continued by the same pseudo-arclength engine: unknowns
//! `u = [z, mu_o]`, parameter `p = Omega` (pseudo-arclength follows a curve whatever its
//! slope, vertical lines such as lift-off included), equations `F(z; Omega, mu_o) = 0` and
//! one scalar condition `g`:
//!
//! - **Hopf** ([`CurveKind::Hopf`]): `g = Re lambda_c`, the real part of the complex pair of
//!   `F_z` nearest the imaginary axis. Test functions along it: `GH` (the first Lyapunov
//!   coefficient, zero at a generalised Hopf point; a sign change through its pole at a
//!   zero eigenvalue is not one), `ZH` (`det F_z`: fold-Hopf), `HH` (the other eigenvalues'
//!   bialternate product: double Hopf), `LO` (`F_n`, terminal: the Hopf curve ends on the
//!   lift-off boundary); [`degeneracies`].
//! - **fold** ([`CurveKind::Fold`]): `g = det F_z` (full model: over the product of its
//!   rows' norms, which are `kappa`-sized). Tests: `BT` (the principal minors' sum:
//!   Bogdanov-Takens), `ZH` (the nonzero eigenvalues' bialternate product: fold-Hopf), `CP`
//!   (the fold's quadratic coefficient: cusp), `LO` (terminal).
//! - **lift-off** ([`CurveKind::LiftOff`]): `g = F_n`. Tests: `HB` (the Hopf product of
//!   [`super::equilibria`]: the Hopf curve meets lift-off) and `LP` (`det F_z`: the fold
//!   meets lift-off).
//!
//! Every curve also has the box edges in `mu_o` as terminal tests (`EP`); the `Omega` edges
//! are the engine's parameter bounds. A curve is started from a special point of an
//! equilibrium branch near the given `(Omega, mu_o)` and continued both ways until it closes,
//! ends on a terminal test, leaves the box or fails (an `EP` with the reason).

pub mod cycles;
pub mod degeneracies;

use super::arclength::{continue_branch, Branch, EndReason, Point, Settings, Start, TestFunctions};
use super::equilibria::{
    critical_pair, critical_pair_in, equilibrium_branch, hopf_coefficient_at, hopf_is_complex,
    hopf_product, l1_resolved, scaled_jacobian, Band, EqModel, EqParam, Equilibria,
};
use super::problem::{ContinuationError, ContinuationProblem};
use crate::params::Params;
use crate::stability::eigenvalues;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;

/// Which special point a curve follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CurveKind {
    /// Hopf points (`HB`).
    Hopf,
    /// Folds (`LP`).
    Fold,
    /// Lift-off of the equilibrium (`LO`, `F_n = 0`).
    LiftOff,
}

impl CurveKind {
    /// The label of the special point followed.
    pub fn label(&self) -> &'static str {
        match self {
            CurveKind::Hopf => "HB",
            CurveKind::Fold => "LP",
            CurveKind::LiftOff => "LO",
        }
    }
}

/// The `(Omega, mu_o)` box a curve stays in.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParamBox {
    /// `[Omega_min, Omega_max]`.
    pub omega: (f64, f64),
    /// `[mu_o_min, mu_o_max]`.
    pub mu_o: (f64, f64),
}

/// The defining system of one curve kind.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveProblem {
    /// The equilibrium problem (its `param` is `Omega`; `other` is replaced by `u[n]`).
    pub eq: Equilibria,
    /// The curve kind.
    pub kind: CurveKind,
    /// Hopf curve: the frequencies its critical pair is taken from
    /// ([`super::equilibria::critical_index`]; `run_curve` sets half to twice the start's).
    pub band: Band,
}

impl CurveProblem {
    /// The problem for `params` (all but `Omega` and `mu_o` held), any frequency.
    pub fn new(params: Params, model: EqModel, kind: CurveKind) -> Self {
        CurveProblem {
            eq: Equilibria::new(params, model, EqParam::Omega),
            kind,
            band: None,
        }
    }

    /// The same problem with the critical pair taken from `band`.
    pub fn with_band(self, band: Band) -> Self {
        CurveProblem { band, ..self }
    }

    /// The equilibrium problem at `mu_o`, continued in `Omega`.
    pub fn at_mu(&self, mu_o: f64) -> Equilibria {
        Equilibria {
            other: mu_o,
            ..self.eq
        }
    }

    fn n(&self) -> usize {
        self.eq.states()
    }

    /// The scalar condition `g` at `(z, Omega, mu_o)`.
    pub fn condition(&self, z: &[f64], omega: f64, mu_o: f64) -> Result<f64, ContinuationError> {
        let eq = self.at_mu(mu_o);
        match self.kind {
            CurveKind::LiftOff => Ok(eq.observe(z, omega)?.2),
            CurveKind::Hopf => {
                let e = eigenvalues(&eq.jacobian_z(z, omega)?, self.n());
                critical_pair_in(&e, self.band)
                    .map(|(re, _)| re)
                    .ok_or_else(|| ContinuationError::Domain("no complex eigenvalue pair".into()))
            }
            CurveKind::Fold => {
                let n = self.n();
                let a = DMatrix::from_row_slice(n, n, &eq.jacobian_z(z, omega)?);
                // The full model's rows hold kappa-sized entries: det F_z over the rows'
                // norms (a smooth positive factor: the same zeros and signs) is O(1).
                let norms: f64 = match self.eq.model {
                    EqModel::Rigid => 1.0,
                    EqModel::Full => a.row_iter().map(|r| r.norm()).product(),
                };
                Ok(a.determinant() / norms)
            }
        }
    }
}

impl ContinuationProblem for CurveProblem {
    fn dim(&self) -> usize {
        self.n() + 1
    }

    fn residual(&self, u: &[f64], p: f64, out: &mut [f64]) -> Result<(), ContinuationError> {
        let n = self.n();
        let eq = self.at_mu(u[n]);
        eq.residual(&u[..n], p, &mut out[..n])?;
        out[n] = self.condition(&u[..n], p, u[n])?;
        Ok(())
    }

    /// The full model's curves: the parabola (Newton from the tangent's guess took 4
    /// iterations at `kappa = 4e4`, so the step never grew).
    fn curved_predictor(&self) -> bool {
        self.eq.model == EqModel::Full
    }

    /// Central differences. The rigid model: steps ten times the default (`6e-5
    /// max(|x|, 1)`): the condition holds a difference Jacobian (rounding ~1e-10), which a
    /// step of 6e-6 would turn into a 2e-5 error in its derivative; truncation stays at
    /// 4e-9 relative. The full model: steps of `1e-2 / kappa` ([`full_step_scale`]).
    fn jacobian(
        &self,
        u: &[f64],
        p: f64,
        ju: &mut [f64],
        jp: &mut [f64],
    ) -> Result<(), ContinuationError> {
        let scale = match self.eq.model {
            EqModel::Rigid => 10.0,
            EqModel::Full => full_step_scale(self.eq.params_at(p).kappa),
        };
        scaled_jacobian(self, u, p, scale, ju, jp)
    }
}

/// The difference-step scale (relative to `eps^(1/3) max(|x|, 1)`) of the full model's
/// curve Jacobian: steps of `1e-2 / kappa`, at most the default. The conditions depend on
/// the state through the normal force `F_n = kappa (rho - 1)` (the eigenvalues of `F_z`,
/// whose entries hold `F_n` and `F_n / rho`), so they vary on the radial scale `1 /
/// kappa`: a step `h` has a relative truncation error near `(kappa h)^2`. The default
/// step (`6e-6`) is a quarter of that scale at `kappa = 4e4`; the tangent then came out
/// wrong by 9e-3 rad, Newton took 5 iterations from a step of 1.7e-3 (the step control
/// grows the step only after at most 3) and the curve crept (steps of 3e-5, 4000 points
/// for a tenth of the curve). The conditions' rounding (measured 3e-13) over a step of
/// `2.5e-7` is below `1e-5` relative.
pub fn full_step_scale(kappa: f64) -> f64 {
    (1e-2 / (kappa * f64::EPSILON.cbrt())).min(1.0)
}

/// The test functions along a curve of one kind (see the module documentation): the
/// kind's own, then the two `mu_o` edges of the box.
pub struct CurveTests {
    /// The curve kind.
    pub kind: CurveKind,
    /// The box.
    pub bounds: ParamBox,
    /// The fold's null vectors `(q, p)` at the last point evaluated, which orient the next
    /// ones (`CP`, [`degeneracies::fold_quadratic`]); one `CurveTests` per run.
    orientation: RefCell<Option<(Vec<f64>, Vec<f64>)>>,
}

impl CurveTests {
    /// The tests of a curve of `kind` in `bounds`, with no orientation yet.
    pub fn new(kind: CurveKind, bounds: ParamBox) -> Self {
        CurveTests {
            kind,
            bounds,
            orientation: RefCell::new(None),
        }
    }

    /// `CP`'s value at a point `(z, Omega)` of a fold curve with Jacobian `j`, turning the
    /// null vectors the way of the previous point's and keeping them.
    fn cusp(
        &self,
        eq: &Equilibria,
        z: &[f64],
        omega: f64,
        j: &[f64],
    ) -> Result<f64, ContinuationError> {
        let mut o = self.orientation.borrow_mut();
        let reference = o.as_ref().map(|(q, p)| (q.as_slice(), p.as_slice()));
        // The equilibria's own residual: for the full model the field with the contact
        // force continued past lift-off, as for `F_z` and `l1`. The real field, which this
        // took until 2026-12-25, has its kink at `rho = 1`, which the step `1.2e-4` can
        // reach from a contact equilibrium (`rho - 1 = F_n / kappa`, 5e-5 at `F_n = 0.5`,
        // `kappa = 10^4`); on the Fig. 6 fold curves the null vector's radial part kept it
        // off (the two values agree to 6 digits at every 20th point, kappa = 10^4).
        let (a, q, p) = degeneracies::fold_quadratic(j, z.len(), z, reference, |x, out| {
            eq.residual(x, omega, out)
        })?;
        *o = Some((q, p));
        Ok(a)
    }
}

impl TestFunctions<CurveProblem> for CurveTests {
    fn names(&self) -> Vec<String> {
        let mut v: Vec<String> = match self.kind {
            CurveKind::Hopf => vec!["GH".into(), "ZH".into(), "HH".into(), "LO".into()],
            CurveKind::Fold => vec!["BT".into(), "ZH".into(), "CP".into(), "LO".into()],
            CurveKind::LiftOff => vec!["HB".into(), "LP".into()],
        };
        v.push("EP".into());
        v.push("EP".into());
        v
    }

    fn eval(
        &self,
        prob: &CurveProblem,
        u: &[f64],
        p: f64,
        _t: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        let n = prob.n();
        let (z, mu_o) = (&u[..n], u[n]);
        let eq = prob.at_mu(mu_o);
        let mut v = match prob.kind {
            CurveKind::Hopf => {
                let j = eq.jacobian_z(z, p)?;
                let e = eigenvalues(&j, n);
                let l1 = critical_pair_in(&e, prob.band)
                    .and_then(|(_, w)| hopf_coefficient_at(&eq, z, p, &j, w, 1.0))
                    .map(|h| h.l1)
                    .unwrap_or(f64::NAN);
                let hh = degeneracies::others_than_pair(&e, prob.band)
                    .map(|o| hopf_product(&o))
                    .unwrap_or(f64::NAN);
                let det = DMatrix::from_row_slice(n, n, &j).determinant();
                vec![l1, det, hh, eq.observe(z, p)?.2]
            }
            CurveKind::Fold => {
                let j = eq.jacobian_z(z, p)?;
                let zh = degeneracies::others_than_zero(&eigenvalues(&j, n))
                    .map(|o| hopf_product(&o))
                    .unwrap_or(f64::NAN);
                vec![
                    degeneracies::principal_minor_sum(&j, n),
                    zh,
                    self.cusp(&eq, z, p, &j)?,
                    eq.observe(z, p)?.2,
                ]
            }
            CurveKind::LiftOff => {
                let j = eq.jacobian_z(z, p)?;
                let e = eigenvalues(&j, n);
                vec![
                    hopf_product(&e),
                    DMatrix::from_row_slice(n, n, &j).determinant(),
                ]
            }
        };
        v.push(mu_o - self.bounds.mu_o.0);
        v.push(mu_o - self.bounds.mu_o.1);
        Ok(v)
    }

    fn terminal(&self, k: usize) -> bool {
        let names = self.names();
        names[k] == "EP" || names[k] == "LO"
    }

    /// A zero of a Hopf product (`HB` on the lift-off curve, `HH` on the Hopf curve, `ZH`
    /// on the fold curve) is kept only with a complex pair; a sign change of `l1` (`GH`)
    /// only where it is not the pole at a zero eigenvalue (then the curve's `ZH` is there).
    fn confirm(&self, k: usize, prob: &CurveProblem, pt: &Point) -> bool {
        let n = prob.n();
        let eq = prob.at_mu(pt.u[n]);
        let Ok(e) = eq.jacobian_z(&pt.u[..n], pt.p).map(|j| eigenvalues(&j, n)) else {
            return false;
        };
        match (self.kind, self.names()[k].as_str()) {
            (CurveKind::LiftOff, "HB") => hopf_is_complex(&e),
            (CurveKind::Hopf, "GH") => !degeneracies::is_pole_of_l1(&e, prob.band),
            (CurveKind::Hopf, "HH") => {
                degeneracies::others_than_pair(&e, prob.band).is_some_and(|o| hopf_is_complex(&o))
            }
            (CurveKind::Fold, "ZH") => {
                degeneracies::others_than_zero(&e).is_some_and(|o| hopf_is_complex(&o))
            }
            _ => true,
        }
    }
}

/// One point of a curve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurvePoint {
    /// Drive speed.
    pub omega: f64,
    /// Zero-speed friction coefficient.
    pub mu_o: f64,
    /// `GH`, `ZH`, `HH`, `BT`, `CP`, `LO`, `HB`, `LP`, `EP`, or empty.
    pub label: String,
    /// The equilibrium state.
    pub z: Vec<f64>,
    /// Its normal force.
    pub f_n: f64,
    /// Hopf curve: the frequency of the critical pair.
    pub frequency: Option<f64>,
    /// Hopf curve: the first Lyapunov coefficient.
    pub l1: Option<f64>,
}

/// A special point on a curve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurveSpecial {
    /// The label.
    pub label: String,
    /// Drive speed.
    pub omega: f64,
    /// Zero-speed friction coefficient.
    pub mu_o: f64,
    /// Index in [`Curve::points`].
    pub index: usize,
    /// At an `EP`: why the curve ended there.
    pub reason: Option<String>,
    /// Whether the zero was located to `locate_tol` (ends that are not zeros: true).
    pub located: bool,
}

/// A two-parameter curve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Curve {
    /// The kind.
    pub kind: CurveKind,
    /// The model.
    pub model: EqModel,
    /// The start, a special point of an equilibrium branch.
    pub start: (f64, f64),
    /// Points in order along the curve (the backward half reversed, then the forward).
    pub points: Vec<CurvePoint>,
    /// The special points, both ends included.
    pub specials: Vec<CurveSpecial>,
    /// Whether the curve closed on itself.
    pub closed: bool,
    /// How the two halves ended (backward, forward).
    pub ends: Vec<EndReason>,
    /// The box.
    pub bounds: ParamBox,
    /// The continuation settings.
    pub settings: Settings,
}

/// How a half of a curve ended, as text (shared by the cycle curves, whose only terminal
/// test is the box's `mu_o` edge, `EP`).
pub(super) fn end_text(e: &EndReason) -> String {
    match e {
        EndReason::ParameterBound { bound } => format!("box edge Omega = {bound}"),
        EndReason::Terminal { label } if label == "EP" => "box edge in mu_o".into(),
        EndReason::Terminal { label } if label == "GH" => {
            "GH: the fold of cycles ends at a generalised Hopf point (continued down to the amplitude 0.03, O(amplitude^2) from it)".into()
        }
        EndReason::Terminal { label } => {
            format!("{label}: the curve ends on the lift-off boundary")
        }
        EndReason::Closed => "the curve closed".into(),
        EndReason::MaxPoints => "point budget spent".into(),
        EndReason::StepFailed { ds, reason } => format!("step failed at ds = {ds:e}: {reason}"),
    }
}

/// The special point of kind `kind` of an equilibrium branch nearest `(omega, mu_o)`, as a
/// start `(z, Omega, mu_o)`. The branches start at the first point with a forward whirl in
/// contact among `(omega, mu_o)` and 16 points on the box's lines through it (nearest first),
/// and are continued from there across the box in `Omega` and in `mu_o`, both ways.
pub fn find_start(
    params: Params,
    model: EqModel,
    kind: CurveKind,
    from: (f64, f64),
    bounds: &ParamBox,
    settings: &Settings,
) -> Result<(Vec<f64>, f64, f64), ContinuationError> {
    let (w0, m0) = from;
    let mut starts = vec![(w0, m0)];
    for k in 0..=8 {
        let f = k as f64 / 8.0;
        starts.push((w0, bounds.mu_o.0 + f * (bounds.mu_o.1 - bounds.mu_o.0)));
        starts.push((bounds.omega.0 + f * (bounds.omega.1 - bounds.omega.0), m0));
    }
    let d = |(w, m): (f64, f64)| (w - w0).hypot(m - m0);
    starts[1..].sort_by(|a, b| d(*a).total_cmp(&d(*b)));
    let family = crate::maps::MapBase::new(params);
    let at = |(w, m): (f64, f64)| family.at(w, m);
    let Some(&(ws, ms)) = starts.iter().find(|&&s| {
        Equilibria::new(at(s), model, EqParam::Omega)
            .closed_form_start(s.0)
            .is_ok()
    }) else {
        return Err(ContinuationError::Domain(format!(
            "no forward whirl in contact at omega = {w0}, mu_o = {m0} nor on the box's lines through it"
        )));
    };
    let mut best: Option<(f64, Vec<f64>, f64, f64)> = None;
    for (param, lo, hi, at_p) in [
        (EqParam::Omega, bounds.omega.0, bounds.omega.1, ws),
        (EqParam::MuO, bounds.mu_o.0, bounds.mu_o.1, ms),
    ] {
        for to in [lo, hi] {
            if to == at_p {
                continue;
            }
            if let Ok(b) = equilibrium_branch(at((ws, ms)), model, param, at_p, to, settings) {
                for s in b.specials.iter().filter(|s| s.label == kind.label()) {
                    let dist = d((s.omega, s.mu_o));
                    if best.as_ref().is_none_or(|b| dist < b.0) {
                        best = Some((dist, b.points[s.index].z.clone(), s.omega, s.mu_o));
                    }
                }
            }
        }
    }
    best.map(|(_, z, w, m)| (z, w, m)).ok_or_else(|| {
        ContinuationError::Domain(format!(
            "no {} point on the forward-whirl branches through omega = {ws}, mu_o = {ms} inside the box",
            kind.label()
        ))
    })
}

/// Continue the curve of `kind` through the special point nearest `from`, both ways, inside
/// `bounds`.
pub fn run_curve(
    params: Params,
    model: EqModel,
    kind: CurveKind,
    from: (f64, f64),
    bounds: ParamBox,
    settings: &Settings,
) -> Result<Curve, ContinuationError> {
    let (z, w, m) = find_start(params, model, kind, from, &bounds, settings)?;
    let mut prob = CurveProblem::new(params, model, kind);
    if kind == CurveKind::Hopf {
        // The pair of the start's Hopf point: half to twice its frequency.
        let eq = prob.at_mu(m);
        let e = eigenvalues(&eq.jacobian_z(&z, w)?, prob.n());
        prob = prob.with_band(critical_pair(&e).map(|(_, f)| (0.5 * f, 2.0 * f)));
    }
    let mut u = z;
    u.push(m);
    // The conditions hold difference Jacobians (rounding ~1e-10 in g): Newton's residual
    // tolerance at least 1e-9.
    let set = Settings {
        p_min: bounds.omega.0,
        p_max: bounds.omega.1,
        newton_tol: settings.newton_tol.max(1e-9),
        ..*settings
    };
    let start = Start {
        u,
        p: w,
        tangent: None,
    };
    let fwd = continue_branch(
        &prob,
        &CurveTests::new(kind, bounds),
        &start,
        &Settings {
            direction: 1.0,
            ..set
        },
    )?;
    let back = if fwd.end == EndReason::Closed {
        None
    } else {
        Some(continue_branch(
            &prob,
            &CurveTests::new(kind, bounds),
            &start,
            &Settings {
                direction: -1.0,
                ..set
            },
        )?)
    };
    Ok(assemble(
        &prob,
        kind,
        model,
        (w, m),
        back.as_ref(),
        &fwd,
        bounds,
        set,
    ))
}

fn curve_point(prob: &CurveProblem, q: &Point) -> CurvePoint {
    let n = prob.n();
    let (z, mu_o) = (&q.u[..n], q.u[n]);
    let eq = prob.at_mu(mu_o);
    let f_n = eq.observe(z, q.p).map(|o| o.2).unwrap_or(f64::NAN);
    let (frequency, l1) = if prob.kind == CurveKind::Hopf {
        // l1 is the Hopf curve's first test (`GH`, `CurveTests::eval`), already evaluated
        // at this point with the same pair; only the frequency is left to read.
        let w = eq
            .jacobian_z(z, q.p)
            .ok()
            .and_then(|j| critical_pair_in(&eigenvalues(&j, n), prob.band))
            .map(|c| c.1);
        match q.tests.first().copied().filter(|v| v.is_finite()) {
            Some(l1) => (w, Some(l1)),
            None => (None, None),
        }
    } else {
        (None, None)
    };
    CurvePoint {
        omega: q.p,
        mu_o,
        label: String::new(),
        z: z.to_vec(),
        f_n,
        frequency,
        l1,
    }
}

/// Whether the `GH` at `points[i]` is a resolved sign change of `l1`: the nearest points
/// on either side (before the neighbouring `GH`s, `gh` their indices) where `l1` is
/// resolved ([`l1_resolved`]) have opposite signs. Right beside a zero `l1` is small and
/// its error relatively large, so the search walks outwards; a sign change of an `l1`
/// that is nowhere above its differences' error (the contact mode's) is no generalised
/// Hopf point that can be told.
fn gh_resolved(prob: &CurveProblem, points: &[CurvePoint], gh: &[usize], i: usize) -> bool {
    let l1 = |k: usize| {
        let q = &points[k];
        let (w, l1) = (q.frequency?, q.l1?);
        l1_resolved(&prob.at_mu(q.mu_o), &q.z, q.omega, w, l1).then_some(l1)
    };
    let lo = gh.iter().copied().filter(|&k| k < i).max().unwrap_or(0);
    let hi = gh
        .iter()
        .copied()
        .filter(|&k| k > i)
        .min()
        .unwrap_or(points.len());
    let left = (lo..i).rev().find_map(l1);
    let right = (i + 1..hi).find_map(l1);
    matches!((left, right), (Some(x), Some(y)) if x * y < 0.0)
}

#[allow(clippy::too_many_arguments)]
fn assemble(
    prob: &CurveProblem,
    kind: CurveKind,
    model: EqModel,
    start: (f64, f64),
    back: Option<&Branch>,
    fwd: &Branch,
    bounds: ParamBox,
    settings: Settings,
) -> Curve {
    let mut points = Vec::new();
    let mut specials = Vec::new();
    let mut ends = Vec::new();
    let push_specials =
        |b: &Branch, offset: &dyn Fn(usize) -> usize, specials: &mut Vec<CurveSpecial>| {
            for s in &b.specials {
                specials.push(CurveSpecial {
                    label: s.label.clone(),
                    omega: s.point.p,
                    mu_o: s.point.u[prob.n()],
                    index: offset(s.after + 1),
                    reason: (s.label == "EP").then(|| end_text(&b.end)),
                    located: s.located,
                });
            }
        };
    if let Some(b) = back {
        let len = b.points.len();
        points.extend(b.points.iter().rev().map(|q| curve_point(prob, q)));
        push_specials(b, &|i| len - 1 - i, &mut specials);
        specials.reverse();
        ends.push(b.end.clone());
    }
    let offset = points.len().saturating_sub(1);
    let skip = usize::from(back.is_some());
    points.extend(fwd.points.iter().skip(skip).map(|q| curve_point(prob, q)));
    push_specials(fwd, &|i| offset + i, &mut specials);
    ends.push(fwd.end.clone());
    // Ends that are not located special points (closure, failure, budget) get an EP.
    let last = points.len() - 1;
    let add_end = |index: usize, end: &EndReason, specials: &mut Vec<CurveSpecial>| {
        if !specials.iter().any(|s| s.index == index) {
            specials.push(CurveSpecial {
                label: "EP".into(),
                omega: points[index].omega,
                mu_o: points[index].mu_o,
                index,
                reason: Some(end_text(end)),
                located: true,
            });
        }
    };
    if let Some(b) = back {
        add_end(0, &b.end, &mut specials);
    }
    add_end(last, &fwd.end, &mut specials);
    specials.sort_by_key(|s| s.index);
    let gh: Vec<usize> = specials
        .iter()
        .filter(|s| s.label == "GH")
        .map(|s| s.index)
        .collect();
    specials.retain(|s| s.label != "GH" || gh_resolved(prob, &points, &gh, s.index));
    for s in &specials {
        points[s.index].label = s.label.clone();
    }
    Curve {
        kind,
        model,
        start,
        closed: fwd.end == EndReason::Closed,
        points,
        specials,
        ends,
        bounds,
        settings,
    }
}

/// Distance of `q` from the segment `a`-`b` in coordinates scaled by `scale`.
fn segment_distance(q: (f64, f64), a: (f64, f64), b: (f64, f64), scale: (f64, f64)) -> f64 {
    let s = |p: (f64, f64)| (p.0 / scale.0, p.1 / scale.1);
    let (q, a, b) = (s(q), s(a), s(b));
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((q.0 - a.0) * dx + (q.1 - a.1) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (q.0 - a.0 - t * dx).hypot(q.1 - a.1 - t * dy)
}

/// Whether `q` lies within `cover` (as a fraction of the box's sides) of the curve `c`.
fn covers(c: &Curve, q: (f64, f64), cover: f64) -> bool {
    let p: Vec<(f64, f64)> = c.points.iter().map(|p| (p.omega, p.mu_o)).collect();
    near_polyline(&p, &c.bounds, q, cover)
}

/// Whether `q` lies within `cover` (a fraction of the box's sides) of the polyline `p`.
pub(super) fn near_polyline(p: &[(f64, f64)], b: &ParamBox, q: (f64, f64), cover: f64) -> bool {
    let scale = (b.omega.1 - b.omega.0, b.mu_o.1 - b.mu_o.0);
    match p.len() {
        0 => false,
        1 => segment_distance(q, p[0], p[0], scale) <= cover,
        _ => p
            .windows(2)
            .any(|w| segment_distance(q, w[0], w[1], scale) <= cover),
    }
}

/// The curves of `kind` through `seeds` (points near the curves, e.g. a map's bisected
/// boundary points): a curve is continued from the first seed and from every later seed
/// that lies farther than `cover` (a fraction of the box's sides) from the curves so far,
/// at most `max_curves`; seeds from which no curve starts are skipped.
#[allow(clippy::too_many_arguments)]
pub fn curves_through(
    params: Params,
    model: EqModel,
    kind: CurveKind,
    seeds: &[(f64, f64)],
    bounds: ParamBox,
    settings: &Settings,
    cover: f64,
    max_curves: usize,
) -> Vec<Curve> {
    let mut out: Vec<Curve> = Vec::new();
    for &q in seeds {
        if out.len() >= max_curves {
            break;
        }
        if out.iter().any(|c| covers(c, q, cover)) {
            continue;
        }
        if let Ok(c) = run_curve(params, model, kind, q, bounds, settings) {
            if covers(&c, q, cover) {
                out.push(c);
            }
        }
    }
    out
}
