//! Forward whirl with torsion (Section 4.1, Figs. 6 and 8): for one `(Omega, mu_o)`, both
//! steady states of Eqs. (29)-(30), the eigenvalues of the 4-state rigid-contact model
//! linearised there (Eqs. 31-35), the region, and, beyond the paper's rigid stator, the
//! stability of the same whirl in the full model with the given `kappa`.
//!
//! The *primary* root is the one whose 4x4 Jacobian has a positive determinant (an even
//! number of real positive eigenvalues: the continuation of the stable root of Section 3;
//! the other root, with a negative determinant, is a saddle and can never be stable).
//! Its region:
//!
//! - `no-solution`: Eq. (24) fails;
//! - `lift-off`: `F_n <= 0` at the primary root;
//! - `stable`: all eigenvalues in the left half plane;
//! - `hopf-lift-off` / `hopf-cycle`: unstable only through complex pairs (a Hopf
//!   instability), and the oscillation from the perturbed equilibrium lifts off / stays in
//!   contact ([`super::limit_cycle`]);
//! - `hopf`: Hopf-unstable, the decision switched off;
//! - `unstable`: a real positive eigenvalue.
//!
//! A cell that cannot be evaluated (invalid parameters, non-finite eigenvalues, a failed
//! limit-cycle integration: step size underflow, NaN, step limit) is a [`CellError`], never
//! a panic and never a silently wrong region.

use super::limit_cycle::{hopf_outcome, CycleOutcome, CycleResult, CycleSettings};
use super::torsion_continuation::{unstable_pairs, LcMethod, RowPlan, Stretch};
use super::{CellError, MapBase};
use crate::forward_whirl::{
    compliant_stability, compliant_whirl, existence_argument, forward_mu, forward_whirl_states,
    rigid_stability, ForwardWhirl,
};
use crate::stability::Eigen;
use serde::{Deserialize, Serialize};

/// The regions of the forward-whirl-with-torsion map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TorsionRegion {
    /// Eq. (24) fails.
    NoSolution,
    /// `F_n <= 0` at the primary root.
    LiftOff,
    /// Linearly stable.
    Stable,
    /// Unstable through a real eigenvalue.
    Unstable,
    /// Hopf-unstable, the ensuing oscillation lifts off (the paper's yellow).
    HopfLiftOff,
    /// Hopf-unstable, the oscillation settles on a limit cycle in contact (green).
    HopfCycle,
    /// Hopf-unstable, the decision switched off.
    Hopf,
}

impl TorsionRegion {
    /// Every region, in index order.
    pub const ALL: [TorsionRegion; 7] = [
        TorsionRegion::NoSolution,
        TorsionRegion::LiftOff,
        TorsionRegion::Stable,
        TorsionRegion::Unstable,
        TorsionRegion::HopfLiftOff,
        TorsionRegion::HopfCycle,
        TorsionRegion::Hopf,
    ];

    /// The name used in files.
    pub fn name(&self) -> &'static str {
        match self {
            TorsionRegion::NoSolution => "no-solution",
            TorsionRegion::LiftOff => "lift-off",
            TorsionRegion::Stable => "stable",
            TorsionRegion::Unstable => "unstable",
            TorsionRegion::HopfLiftOff => "hopf-lift-off",
            TorsionRegion::HopfCycle => "hopf-cycle",
            TorsionRegion::Hopf => "hopf",
        }
    }
}

/// One steady state with its rigid-model eigenvalues.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TorsionRoot {
    /// The steady state (`gamma_o`, `theta_o`, `F_n`, ...).
    pub whirl: ForwardWhirl,
    /// Eigenvalues of the 4x4 rigid-model Jacobian.
    pub eig: Eigen,
    /// Sign of the Jacobian's determinant (product of the eigenvalues).
    pub det_sign: f64,
}

/// The full-model (compliant stator) whirl next to the primary root.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CompliantResult {
    /// Normal force of the compliant whirl.
    pub f_n: f64,
    /// Largest real part of its 6 eigenvalues.
    pub max_re: f64,
    /// Imaginary part of the leading eigenvalue.
    pub leading_im: f64,
}

/// What to compute per cell.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TorsionOptions {
    /// Decide lift-off versus limit cycle at Hopf-unstable points (integration).
    pub limit_cycles: bool,
    /// Settings of that decision.
    pub cycle: CycleSettings,
    /// Compute the compliant-stator whirl and its stability.
    pub compliant: bool,
    /// How Hopf-unstable cells are decided ([`super::torsion_continuation`]); a cell
    /// evaluated without its row's plan is simulated either way.
    #[serde(default)]
    pub method: LcMethod,
}

impl Default for TorsionOptions {
    fn default() -> Self {
        TorsionOptions {
            limit_cycles: true,
            cycle: CycleSettings::default(),
            compliant: true,
            method: LcMethod::default(),
        }
    }
}

/// One cell of the torsion map.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TorsionCell {
    /// Drive speed.
    pub omega: f64,
    /// Zero-speed friction coefficient.
    pub mu_o: f64,
    /// Friction coefficient at the forward slip speed.
    pub mu: f64,
    /// Eq. (24)'s argument.
    pub arg: f64,
    /// Both roots (0 or 2).
    pub roots: Vec<TorsionRoot>,
    /// Index of the primary root in `roots`.
    pub primary: Option<usize>,
    /// The region.
    pub region: TorsionRegion,
    /// The limit-cycle decision by simulation, where made.
    pub cycle: Option<CycleResult>,
    /// The stretch of a continued stable cycle that decided the cell (rule C of
    /// [`super::torsion_continuation`]), where the continuation decided it.
    pub continued: Option<Stretch>,
    /// In a Hopf-unstable cell whose perturbed equilibrium lifts off, with the row's
    /// continuation plan: whether a stable continued cycle in contact exists at the same
    /// parameters; `None` elsewhere (or without a plan).
    pub coexisting_cycle: Option<bool>,
    /// The compliant whirl's stability, where computed and found.
    pub compliant: Option<CompliantResult>,
}

impl TorsionCell {
    /// The primary root.
    pub fn primary_root(&self) -> Option<&TorsionRoot> {
        self.primary.map(|i| &self.roots[i])
    }
}

fn det_sign(e: &Eigen) -> f64 {
    let (mut re, mut im) = (1.0f64, 0.0f64);
    for (a, b) in e.re.iter().zip(&e.im) {
        let r = re * a - im * b;
        im = re * b + im * a;
        re = r;
    }
    re.signum()
}

/// Whether the only eigenvalues with positive real part come in complex pairs.
fn hopf_type(e: &Eigen) -> bool {
    let scale = e.re.iter().chain(&e.im).fold(1.0f64, |a, v| a.max(v.abs()));
    e.re.iter()
        .zip(&e.im)
        .filter(|(re, _)| **re >= 0.0)
        .all(|(_, im)| im.abs() > 1e-9 * scale)
}

/// Evaluate one cell; an error names the stage that failed and why. Without a row plan
/// every Hopf-unstable cell is simulated ([`torsion_cell_planned`]).
pub fn torsion_cell(
    base: &MapBase,
    omega: f64,
    mu_o: f64,
    opt: &TorsionOptions,
) -> Result<TorsionCell, CellError> {
    torsion_cell_planned(base, omega, mu_o, opt, None)
}

/// Evaluate one cell with its row's continuation plan (used with
/// [`LcMethod::Continuation`]): a Hopf-unstable cell with exactly one unstable complex
/// pair on one of the plan's rule-C stretches is `hopf-cycle` without a transient; any
/// other Hopf-unstable cell is simulated, and where it lifts off the plan says whether a
/// stable cycle coexists.
pub fn torsion_cell_planned(
    base: &MapBase,
    omega: f64,
    mu_o: f64,
    opt: &TorsionOptions,
    plan: Option<&RowPlan>,
) -> Result<TorsionCell, CellError> {
    let plan = plan.filter(|_| opt.method == LcMethod::Continuation);
    let p = base.at(omega, mu_o);
    p.validate()
        .map_err(|e| CellError::new("parameters", e.to_string()))?;
    let mut cell = TorsionCell {
        omega,
        mu_o,
        mu: f64::NAN,
        arg: f64::NAN,
        roots: Vec::new(),
        primary: None,
        region: TorsionRegion::NoSolution,
        cycle: None,
        continued: None,
        coexisting_cycle: None,
        compliant: None,
    };
    cell.mu = forward_mu(&p);
    cell.arg = existence_argument(&p);
    for w in forward_whirl_states(&p, true) {
        let eig = rigid_stability(&p, &w)
            .map_err(|e| CellError::new("rigid-model eigenvalues", e.to_string()))?;
        if eig.re.iter().chain(&eig.im).any(|v| !v.is_finite()) {
            return Err(CellError::new(
                "rigid-model eigenvalues",
                format!("non-finite eigenvalues at gamma_o = {}", w.gamma_o),
            ));
        }
        cell.roots.push(TorsionRoot {
            det_sign: det_sign(&eig),
            whirl: w,
            eig,
        });
    }
    if cell.roots.is_empty() {
        return Ok(cell);
    }
    // Primary: positive determinant; at the fold (one root) that root.
    let primary = cell
        .roots
        .iter()
        .position(|r| r.det_sign > 0.0)
        .unwrap_or(0);
    cell.primary = Some(primary);
    let root = &cell.roots[primary];
    if opt.compliant && root.whirl.f_n > 0.0 {
        cell.compliant = compliant_whirl(&p, &root.whirl).and_then(|c| {
            compliant_stability(&p, &c).ok().map(|e| CompliantResult {
                f_n: c.f_n,
                max_re: e.max_re(),
                leading_im: e.leading_im(),
            })
        });
    }
    cell.region = if root.whirl.f_n <= 0.0 {
        TorsionRegion::LiftOff
    } else if root.eig.max_re() < 0.0 {
        TorsionRegion::Stable
    } else if !hopf_type(&root.eig) {
        TorsionRegion::Unstable
    } else if !opt.limit_cycles {
        TorsionRegion::Hopf
    } else if let Some(s) = plan.and_then(|pl| decided_by_plan(pl, omega, &root.eig)) {
        cell.continued = Some(*s);
        TorsionRegion::HopfCycle
    } else if let Some((pl, s)) =
        plan.and_then(|pl| lift_off_by_plan(pl, omega, &root.eig).map(|s| (pl, s)))
    {
        cell.continued = Some(*s);
        cell.coexisting_cycle = Some(pl.stable_cycle_at(omega));
        TorsionRegion::HopfLiftOff
    } else {
        let r = hopf_outcome(&p, &root.whirl, &root.eig, &opt.cycle)
            .map_err(|e| CellError::new("limit-cycle decision", e.to_string()))?;
        cell.cycle = Some(r);
        match r.outcome {
            CycleOutcome::LiftOff => {
                cell.coexisting_cycle = plan.map(|pl| pl.stable_cycle_at(omega));
                TorsionRegion::HopfLiftOff
            }
            CycleOutcome::Cycle => TorsionRegion::HopfCycle,
        }
    };
    Ok(cell)
}

/// The rule-C stretch of `plan` that decides a Hopf-unstable cell at `omega` whose primary
/// root has eigenvalues `eig` ([`super::torsion_continuation`]): `Some` where `omega` lies
/// on a stretch and the root has exactly one unstable complex pair (no real positive
/// eigenvalue); such a cell is `hopf-cycle` without a transient.
pub fn decided_by_plan<'a>(plan: &'a RowPlan, omega: f64, eig: &Eigen) -> Option<&'a Stretch> {
    plan.decides(omega)
        .filter(|_| unstable_pairs(eig) == (1, false))
}

/// The rule-L stretch of `plan` that decides a Hopf-unstable cell at `omega` whose primary
/// root has eigenvalues `eig` ([`super::torsion_continuation`]): `Some` where `omega` lies
/// on a stretch and the root has exactly one unstable complex pair; such a cell is
/// `hopf-lift-off` without a transient.
pub fn lift_off_by_plan<'a>(plan: &'a RowPlan, omega: f64, eig: &Eigen) -> Option<&'a Stretch> {
    plan.lifts_off(omega)
        .filter(|_| unstable_pairs(eig) == (1, false))
}

/// Whether the compliant whirl of the cell is linearly stable (false where not computed).
pub fn stable_compliant(cell: &TorsionCell) -> bool {
    cell.compliant.is_some_and(|c| c.max_re < 0.0)
}

/// The primary root's spectral abscissa at `(omega, mu_o)` (eigenvalues only: no limit
/// cycles, no compliant stator); `None` where there is no primary root in contact.
fn primary_abscissa(base: &MapBase, omega: f64, mu_o: f64) -> Option<f64> {
    let opt = TorsionOptions {
        limit_cycles: false,
        compliant: false,
        ..TorsionOptions::default()
    };
    let c = torsion_cell(base, omega, mu_o, &opt).ok()?;
    c.primary_root()
        .filter(|r| r.whirl.f_n > 0.0)
        .map(|r| r.eig.max_re())
}

/// Whether `(omega, mu_o)` lies on the Hopf boundary of the map's primary root: its
/// spectral abscissa within `tol` of 0 (a point of a continued Hopf curve may follow
/// another root, which the map does not colour).
pub fn on_primary_hopf(base: &MapBase, omega: f64, mu_o: f64, tol: f64) -> bool {
    primary_abscissa(base, omega, mu_o).is_some_and(|a| a.abs() <= tol)
}

/// Bisection for a sign change of `f` in `[lo, hi]` to `tol`; `None` without a sign change
/// or where `f` is undefined.
fn bisect_sign_change(f: impl Fn(f64) -> Option<f64>, lo: f64, hi: f64, tol: f64) -> Option<f64> {
    let (mut a, mut b) = (lo, hi);
    let (fa, fb) = (f(a)?, f(b)?);
    if (fa < 0.0) == (fb < 0.0) {
        return None;
    }
    let neg_a = fa < 0.0;
    while b - a > tol {
        let m = 0.5 * (a + b);
        let fm = f(m)?;
        if (fm < 0.0) == neg_a {
            a = m;
        } else {
            b = m;
        }
    }
    Some(0.5 * (a + b))
}

/// The Hopf boundary on one `Omega` column: the `mu_o` in `[lo, hi]` where the primary
/// root's spectral abscissa changes sign, by bisection to `tol` (needs a sign change and the
/// whirl in contact at both ends); `None` otherwise.
pub fn hopf_boundary(base: &MapBase, omega: f64, lo: f64, hi: f64, tol: f64) -> Option<f64> {
    bisect_sign_change(|mu| primary_abscissa(base, omega, mu), lo, hi, tol)
}

/// The Hopf point on one `mu_o` row: the `Omega` in `[lo, hi]` where the primary root's
/// spectral abscissa changes sign, by bisection to `tol`; `None` otherwise.
pub fn hopf_in_omega(base: &MapBase, mu_o: f64, lo: f64, hi: f64, tol: f64) -> Option<f64> {
    bisect_sign_change(|w| primary_abscissa(base, w, mu_o), lo, hi, tol)
}
