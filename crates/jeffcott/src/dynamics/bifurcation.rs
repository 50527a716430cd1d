//! One-parameter bifurcation diagrams by direct integration (the paper's Fig. 7): sweep a
//! parameter, each step starting from the previous attractor, record the Poincare points of
//! the steady state ([`super::steady`]), and label the transitions along the branch.
//!
//! Transitions, labelled on the first parameter value past them:
//! - `hopf`: equilibrium <-> cycle (period 0 <-> period >= 1);
//! - `period-doubling`: the number of distinct section points doubles (or halves, when the
//!   sweep runs the other way);
//! - `lift-off` (rigid model: `F_n` reached 0) and `contact-loss` (full model: `rho < 1`):
//!   the contact branch ends there and the sweep in that direction stops.
//!
//! Continuation: the models are autonomous in the frames of [`super::frame`], so the
//! previous attractor's state is a valid start at the next value. It is carried over with
//! the rotor's inertial state kept ([`carry_over`]): its position, whirl speed `gamma'`
//! (or `x'`, `y'`) and spin speed `beta' = Omega + theta'`; only the drive speed steps, so
//! the twist rate `theta' = beta' - Omega` takes up the step. The contact quantities are then
//! continuous across the step: the slip speed `v_rel` (Eq. 17) and the velocity terms of
//! the normal force (`(Omega + theta')^2`, `gamma'^2` in Eq. 12 with `rho = 1`; `rho` in
//! Eq. 15), and so is `psi' = beta' - gamma'`. Two other choices kick the contact by an
//! amount proportional to the step, which lifts off a cycle whose `F_n` margin is smaller
//! than the kick, so that the lift-off moves with the step size (Fig. 7(a): about one step
//! early, `tests/bifurcation_sweep.rs`): keeping the twist rate `theta'` (with `gamma'`)
//! jumps `beta'` and `v_rel` by `dOmega R/delta`; keeping `gamma - Omega tau` and its rate
//! (the frame rotating with the drive) jumps `gamma'^2` in `F_n` by `2 Omega dOmega`.
//! A stable equilibrium is perturbed by `perturbation` (in `psi` and `theta`, or `u` and
//! `theta`) before the next step, so that an instability shows within the step instead of
//! waiting for round-off.
//!
//! Friction: the base parameters' sign is the one run. With the exact set-valued sign the
//! rigid model's returns are integrated by the event-driven stick-slip integrator
//! ([`super::frame::PsiFrame::exact`]): the forward whirl's Hopf cycles are not pure slip
//! (Fig. 7(a)'s reach `v_rel = 0` in the twist's oscillation), so stick is integrated as
//! the constraint it is. The full model has no exact path: exact parameters with
//! [`ModelKind::Full`] are an error.

use super::frame::{PsiFrame, RotatingFrame};
use super::steady::{find_steady, Steady, SteadyKind, SteadySettings};
use crate::forward_whirl::{compliant_whirl, forward_whirl_states, rigid_stability};
use crate::friction::FrictionLaw;
use crate::maps::MapBase;
use crate::ode::SolverError;
use crate::params::Params;
use crate::simulate::ModelKind;
use crate::SignModel;
use serde::Serialize;

/// The parameters a diagram can sweep, by their command-line names (underscores or
/// hyphens).
pub const SWEEPABLE: &[&str] = &[
    "omega",
    "mu_o",
    "mu_m",
    "v_m",
    "delta_f",
    "zeta_b",
    "zeta_t",
    "r",
    "m_b",
    "m_t",
    "m_f",
    "r_over_delta",
    "kappa",
    "v_scale",
];

/// Set the named parameter; `mu_o` keeps a cubic law's ratio `mu_o / mu_m`.
pub fn set_param(p: &mut Params, name: &str, v: f64) -> Result<(), String> {
    let name = name.replace('-', "_");
    match name.as_str() {
        "omega" => p.omega = v,
        "zeta_b" => p.zeta_b = v,
        "zeta_t" => p.zeta_t = v,
        "r" => p.r = v,
        "m_b" => p.m_b = v,
        "m_t" => p.m_t = v,
        "m_f" => p.m_f = v,
        "r_over_delta" => p.r_over_delta = v,
        "kappa" => p.kappa = v,
        "v_scale" => p.v_scale = v,
        "mu_o" => {
            p.friction.law = match p.friction.law {
                FrictionLaw::Coulomb { .. } => FrictionLaw::Coulomb { mu_o: v },
                FrictionLaw::Cubic { mu_o, mu_m, v_m } => FrictionLaw::Cubic {
                    mu_o: v,
                    mu_m: if mu_o > 0.0 { mu_m * v / mu_o } else { mu_m },
                    v_m,
                },
            }
        }
        "mu_m" | "v_m" => match &mut p.friction.law {
            FrictionLaw::Cubic { mu_m, v_m, .. } => {
                if name == "mu_m" {
                    *mu_m = v
                } else {
                    *v_m = v
                }
            }
            FrictionLaw::Coulomb { .. } => {
                return Err(format!("{name} applies to the cubic law only"));
            }
        },
        "delta_f" => p.friction.sign = SignModel::Regularised { delta_f: v },
        _ => {
            return Err(format!(
                "unknown parameter '{name}' (one of {})",
                SWEEPABLE.join(", ")
            ))
        }
    }
    Ok(())
}

/// A transition along the branch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Transition {
    /// Equilibrium <-> cycle.
    Hopf,
    /// The number of section points doubles (halves).
    PeriodDoubling,
    /// `F_n` reached zero (rigid model).
    LiftOff,
    /// `rho` fell below 1 (full model).
    ContactLoss,
}

impl Transition {
    /// Name in files.
    pub fn name(&self) -> &'static str {
        match self {
            Transition::Hopf => "hopf",
            Transition::PeriodDoubling => "period-doubling",
            Transition::LiftOff => "lift-off",
            Transition::ContactLoss => "contact-loss",
        }
    }
}

/// One parameter value of the branch.
#[derive(Clone, Debug, Serialize)]
pub struct BranchPoint {
    /// The swept parameter's value.
    pub value: f64,
    /// The steady state (its `points` are the diagram's ordinates).
    pub steady: Steady,
    /// The transition between the previous value and this one, if any.
    pub event: Option<Transition>,
    /// The reference phase `gamma_o` of `gamma_hat` used (the primary forward whirl's, 0
    /// where it does not exist).
    pub gamma_o: f64,
}

/// A located transition: between `from` and `to` (the first value past it).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TransitionPoint {
    /// What happened.
    pub kind: Transition,
    /// Last value before.
    pub from: f64,
    /// First value past.
    pub to: f64,
    /// Midpoint, the estimate to the sweep's resolution.
    pub estimate: f64,
}

/// What to sweep.
#[derive(Clone, Debug)]
pub struct BifurcationSpec {
    /// Model (its autonomous frame is integrated).
    pub model: ModelKind,
    /// Parameters other than the swept one.
    pub base: Params,
    /// The swept parameter's name ([`SWEEPABLE`]).
    pub param: String,
    /// The values, in sweep order.
    pub values: Vec<f64>,
    /// Initial model state (`[gamma, theta, gamma', theta']` or `[x, y, theta, x', y',
    /// theta']` at `tau = 0`); `None`: the primary forward whirl at the first value
    /// (compliant whirl for the full model), perturbed by `perturbation`.
    pub initial: Option<Vec<f64>>,
    /// Steady-state detection (its `gamma_o` is set per value).
    pub steady: SteadySettings,
    /// Perturbation added to a stable equilibrium before the next value.
    pub perturbation: f64,
}

/// The model state `y` (at `tau = 0`: rigid `[gamma, theta, gamma', theta']`, full `[x, y,
/// theta, x', y', theta']`) of an attractor at drive speed `omega_from`, carried to
/// `omega_to` with the rotor's inertial state kept (module doc): positions, `gamma'` (`x'`,
/// `y'`) and `beta' = Omega + theta'`, so `theta' -= omega_to - omega_from`.
pub fn carry_over(model: ModelKind, y: &[f64], omega_from: f64, omega_to: f64) -> Vec<f64> {
    let mut out = y.to_vec();
    out[model.dim() - 1] -= omega_to - omega_from;
    out
}

/// The primary forward whirl (positive determinant of the rigid Jacobian) at `p`.
pub(crate) fn primary_whirl(p: &Params) -> Option<crate::forward_whirl::ForwardWhirl> {
    let roots = forward_whirl_states(p, true);
    let pick = roots.iter().find(|w| {
        rigid_stability(p, w).is_ok_and(|e| {
            let (mut re, mut im) = (1.0f64, 0.0f64);
            for (a, b) in e.re.iter().zip(&e.im) {
                let r = re * a - im * b;
                im = re * b + im * a;
                re = r;
            }
            re > 0.0
        })
    });
    pick.or(roots.first()).copied()
}

enum AnyFlow {
    Rigid(PsiFrame),
    Full(RotatingFrame),
}

fn perturb(z: &mut [f64], model: ModelKind, eps: f64) {
    match model {
        ModelKind::Rigid => {
            z[0] += eps;
            z[1] += eps;
        }
        ModelKind::Full => {
            z[0] *= 1.0 + eps;
            z[2] += eps;
        }
    }
}

pub(crate) fn settled(k: SteadyKind) -> bool {
    matches!(k, SteadyKind::Equilibrium | SteadyKind::Cycle)
}

/// Sweep the branch (module doc): the values of `spec` in their order, each from the
/// previous attractor ([`super::diagram::BifurcationSweep`], the one sweep every front end
/// runs, here as one pass). Stops after a lift-off or loss of contact; the first value
/// that fails is the error.
pub fn bifurcation(spec: &BifurcationSpec) -> Result<Vec<BranchPoint>, String> {
    let mut sweep = super::diagram::BifurcationSweep::one_pass(spec.clone());
    let mut out = Vec::new();
    while let Some(b) = sweep.advance_point() {
        out.push(b?);
    }
    Ok(out)
}

/// One value of the sweep: the steady state at `value` of the swept parameter, started
/// from the model state `initial` (at `tau = 0`) or, without one, from the primary forward
/// whirl (the compliant whirl for the full model) perturbed by `spec.perturbation`. The
/// point's `event` is not set (it depends on the branch). `spec.values` is not read.
pub(crate) fn solve_value(
    spec: &BifurcationSpec,
    v: f64,
    initial: Option<&[f64]>,
) -> Result<BranchPoint, String> {
    let mut p = spec.base;
    set_param(&mut p, &spec.param, v)?;
    p.validate().map_err(|e| e.to_string())?;
    let whirl = primary_whirl(&p);
    let gamma_o = match spec.model {
        ModelKind::Rigid => whirl.map_or(0.0, |w| w.gamma_o),
        ModelKind::Full => whirl
            .and_then(|w| {
                compliant_whirl(&p, &w)
                    .map(|c| c.gamma_o)
                    .or(Some(w.gamma_o))
            })
            .unwrap_or(0.0),
    };
    let exact = p.friction.sign == SignModel::Exact;
    let flow = match spec.model {
        ModelKind::Rigid if exact => AnyFlow::Rigid(PsiFrame::exact(p).map_err(|e| e.to_string())?),
        ModelKind::Full if exact => {
            return Err("exact friction: the full model's sweep has no stick-slip \
                        integration; use the regularised law (Eq. 20) or the rigid model"
                .into())
        }
        ModelKind::Rigid => AnyFlow::Rigid(PsiFrame::new(p).map_err(|e| e.to_string())?),
        ModelKind::Full => AnyFlow::Full(RotatingFrame::new(p).map_err(|e| e.to_string())?),
    };
    let mut z0 = match (&flow, initial) {
        (AnyFlow::Rigid(f), Some(y)) => f.from_model(0.0, y).to_vec(),
        (AnyFlow::Full(f), Some(y)) => f.from_model(0.0, y).to_vec(),
        (AnyFlow::Rigid(f), None) => {
            let w = whirl.ok_or_else(|| {
                format!(
                    "no forward whirl at {} = {v}: give an initial state",
                    spec.param
                )
            })?;
            f.from_model(0.0, &w.state(&p)).to_vec()
        }
        (AnyFlow::Full(f), None) => {
            let c = whirl.and_then(|w| compliant_whirl(&p, &w)).ok_or_else(|| {
                format!(
                    "no compliant forward whirl at {} = {v}: give an initial state",
                    spec.param
                )
            })?;
            f.from_model(0.0, &c.state(&p)).to_vec()
        }
    };
    if initial.is_none() {
        perturb(&mut z0, spec.model, spec.perturbation);
    }
    let mut s = spec.steady;
    s.gamma_o = gamma_o;
    let run = |f: &dyn Fn() -> Result<Steady, SolverError>| f();
    let steady = match &flow {
        AnyFlow::Rigid(f) => run(&|| find_steady(f, &z0, &s)),
        AnyFlow::Full(f) => run(&|| find_steady(f, &z0, &s)),
    }
    .map_err(|e| format!("{} = {v}: integration failed: {e}", spec.param))?;
    Ok(BranchPoint {
        value: v,
        steady,
        event: None,
        gamma_o,
    })
}

/// The transition on a value of a branch that reached `kind` with `period` section points,
/// against the period of the last value that settled before it (`None`: none did).
pub(crate) fn label(
    last_settled: Option<usize>,
    kind: SteadyKind,
    period: usize,
) -> Option<Transition> {
    match kind {
        SteadyKind::LiftOff => Some(Transition::LiftOff),
        SteadyKind::ContactLoss => Some(Transition::ContactLoss),
        _ if !settled(kind) => None,
        // Compared with the last value that settled (unconverged values are skipped).
        _ => last_settled.and_then(|a| {
            let b = period;
            if (a == 0) != (b == 0) {
                Some(Transition::Hopf)
            } else if a > 0 && (b == 2 * a || a == 2 * b) {
                Some(Transition::PeriodDoubling)
            } else {
                None
            }
        }),
    }
}

/// The transitions of a branch, each between the last value that settled before it
/// (unconverged values skipped) and the first value past it.
pub fn transitions(branch: &[BranchPoint]) -> Vec<TransitionPoint> {
    located(
        branch
            .iter()
            .map(|b| (b.value, Some(b.steady.kind), b.event)),
    )
}

/// The transitions of a branch given as `(value, steady kind or None for a failed value,
/// event)` in sweep order ([`transitions`]).
pub(crate) fn located(
    marks: impl Iterator<Item = (f64, Option<SteadyKind>, Option<Transition>)>,
) -> Vec<TransitionPoint> {
    let marks: Vec<(f64, Option<Transition>, Standing)> = marks
        .map(|(value, kind, event)| {
            let st = match kind {
                Some(k) if settled(k) => Standing::Settled,
                Some(SteadyKind::Unconverged) => Standing::InContact,
                _ => Standing::Other,
            };
            (value, event, st)
        })
        .collect();
    transition_brackets(&marks, |k| {
        matches!(k, Transition::LiftOff | Transition::ContactLoss)
    })
    .into_iter()
    .map(|(kind, from, to)| TransitionPoint {
        kind,
        from,
        to,
        estimate: 0.5 * (from + to),
    })
    .collect()
}

/// What a value of a branch reached, for [`transition_brackets`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standing {
    /// A steady state (equilibrium or cycle).
    Settled,
    /// No steady state by the time cap, still in contact (e.g. a chaotic motion).
    InContact,
    /// Anything else (the end of contact, a failure).
    Other,
}

/// The bracket `(kind, from, to)` of each transition of a branch given as `(value, event,
/// standing)` in sweep order: `to` is the first value past the transition; `from` is the
/// last value before it with a steady state, except for a transition that ends the
/// contact (`ends_contact`: lift-off, loss of contact), whose `from` is the last value
/// before it still in contact, settled or not. (Fig. 7b: the cycle of the last settled
/// value, 2.72, is followed by unconverged motion in contact up to 2.82, and lift-off comes
/// at 2.83, not halfway between 2.72 and 2.83.)
pub fn transition_brackets<K: Copy>(
    marks: &[(f64, Option<K>, Standing)],
    ends_contact: impl Fn(K) -> bool,
) -> Vec<(K, f64, f64)> {
    let mut out = Vec::new();
    let (mut settled_at, mut contact_at): (Option<f64>, Option<f64>) = (None, None);
    for &(value, event, standing) in marks {
        if let Some(kind) = event {
            let from = if ends_contact(kind) {
                contact_at
            } else {
                settled_at
            };
            if let Some(from) = from {
                out.push((kind, from, value));
            }
        }
        match standing {
            Standing::Settled => {
                settled_at = Some(value);
                contact_at = Some(value);
            }
            Standing::InContact => contact_at = Some(value),
            Standing::Other => {}
        }
    }
    out
}

/// The Hopf point of the primary forward whirl in `Omega` at fixed `mu_o`, from the
/// eigenvalues of the rigid model (the spectral abscissa changes sign), by bisection in
/// `[lo, hi]` to `tol`; `None` without a sign change with the whirl in contact at both ends.
pub fn eigenvalue_hopf_omega(base: &MapBase, mu_o: f64, lo: f64, hi: f64, tol: f64) -> Option<f64> {
    crate::maps::torsion::hopf_in_omega(base, mu_o, lo, hi, tol)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`carry_over`] in the frames' coordinates: the rigid frame `[psi, theta, gamma', theta']`
    /// keeps `psi`, `theta`, `gamma'`; the full model's frame `[u, v, theta, u', v', theta']`
    /// rotates with the drive, so its `(u', v') = R(-Omega tau) (x', y') + Omega (v, -u)` moves
    /// with `Omega` to keep the inertial velocity.
    fn carry_frame(model: ModelKind, z: &mut [f64], omega_from: f64, omega_to: f64) {
        let dw = omega_to - omega_from;
        match model {
            ModelKind::Rigid => z[3] -= dw,
            ModelKind::Full => {
                z[3] += dw * z[1];
                z[4] -= dw * z[0];
                z[5] -= dw;
            }
        }
    }

    use crate::model::{ContactModel, FullModel, RigidContactModel};

    fn at(omega: f64) -> Params {
        Params {
            omega,
            ..Params::default()
        }
    }

    /// The carry-over keeps the slip speed (Eq. 17) and the inertial velocities, and its two
    /// forms (model coordinates, frame coordinates) are the same map.
    #[test]
    fn carry_over_keeps_v_rel_and_agrees_with_the_frames() {
        let (w1, w2) = (1.7, 1.65);
        let y = [0.3, -0.02, 1.69, 0.15];
        let c = carry_over(ModelKind::Rigid, &y, w1, w2);
        let (m1, m2) = (
            RigidContactModel::new(at(w1)).unwrap(),
            RigidContactModel::new(at(w2)).unwrap(),
        );
        assert!((m1.v_rel(&y) - m2.v_rel(&c)).abs() < 1e-12);
        assert_eq!((c[0], c[1], c[2]), (y[0], y[1], y[2]));
        let (f1, f2) = (
            PsiFrame::new(at(w1)).unwrap(),
            PsiFrame::new(at(w2)).unwrap(),
        );
        let mut z = f1.from_model(0.0, &y).to_vec();
        carry_frame(ModelKind::Rigid, &mut z, w1, w2);
        let zc = f2.from_model(0.0, &c);
        for i in 0..4 {
            assert!((z[i] - zc[i]).abs() < 1e-12, "{i}");
        }
        let y = [1.001, 0.2, -0.01, -0.3, 1.6, 0.05];
        let c = carry_over(ModelKind::Full, &y, w1, w2);
        let (m1, m2) = (
            FullModel::new(at(w1)).unwrap(),
            FullModel::new(at(w2)).unwrap(),
        );
        assert!((m1.v_rel(&y) - m2.v_rel(&c)).abs() < 1e-12);
        assert_eq!(&c[..5], &y[..5]);
        let (f1, f2) = (
            RotatingFrame::new(at(w1)).unwrap(),
            RotatingFrame::new(at(w2)).unwrap(),
        );
        let mut z = f1.from_model(0.0, &y).to_vec();
        carry_frame(ModelKind::Full, &mut z, w1, w2);
        let zc = f2.from_model(0.0, &c);
        for i in 0..6 {
            assert!((z[i] - zc[i]).abs() < 1e-12, "{i}");
        }
    }
}
