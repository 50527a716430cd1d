//! Exact set-valued friction: event-driven stick-slip integration without regularisation.
//!
//! The friction laws of Eqs. (18)-(19) contain `sgn v`, set-valued at `v = 0`
//! (`mu in [-mu_o, mu_o]`). The paper smooths it with Eq. (20), `(2/pi) atan(delta_f v)`,
//! `delta_f = 1e8`, which makes the problem extremely stiff. Here the discontinuous system is
//! treated as what it is, a Filippov system with the switching surface `v_rel = 0`
//! (Eq. 17), and integrated mode by mode:
//!
//! - **Slip** ([`Mode::SlipPositive`], [`Mode::SlipNegative`]): the sign of `v_rel` is fixed,
//!   `mu = mu_o s - mu_1 v + mu_3 v^3` with `s = +-1` ([`FrictionLaw::with_sign`],
//!   `v = v_scale v_rel`). The model's right-hand side is smooth; the segment stops where
//!   `s v_rel` falls through 0.
//! - **Stick** ([`Mode::Stick`]): `v_rel = 0` is held as a constraint by eliminating one
//!   velocity ([`StickSlipModel::stick_index`]): `gamma' = -(Omega + theta') R/delta` in the
//!   rigid model (3 states), `theta' = -(x y' - y x')/(rho R/delta) - Omega` in the full model
//!   (5 states), so `v_rel` is 0 by construction. The friction coefficient is the one the
//!   constraint needs, `mu_needed`, solving `d v_rel / d tau = 0`
//!   ([`StickSlipModel::stick_friction`]): the full model is affine in `mu`
//!   (`d v_rel/d tau = a + b mu`, `mu_needed = -a/b`); in the rigid model the stick
//!   accelerations, `F_n` (Eq. 12) and the friction force `F_t = mu F_n` solve a linear
//!   system, `mu_needed = F_t / F_n`. Stick is valid while `|mu_needed| < mu_o`; the segment
//!   stops where `|mu_needed|` reaches `mu_o` (the bound of both laws at `v = 0`).
//! - **Free** ([`Mode::Free`], full model only): no contact (`rho <= 1`), no friction; the
//!   segment stops at contact onset `rho = 1`.
//!
//! The mode after a contact onset is a contact mode (slip in the direction of `v_rel`, or
//! the decision below on `v_rel = 0`), whatever the sign of `rho - 1` at the located point:
//! that point is on `rho = 1` to round-off, often exactly, where the state alone would read
//! as free and a free segment would find the same onset again at once.
//!
//! Contact loss (`rho = 1` falling, full model) ends stick or slip (no friction off the
//! stator); lift-off (`F_n = 0` falling, rigid model) ends the integration, since the
//! reduced model no longer holds.
//!
//! # The Filippov decision at `v_rel = 0`
//!
//! At a point on the switching surface (a slip segment reaching `v_rel = 0`, a stick
//! segment reaching `|mu_needed| = mu_o`, or an initial state with `v_rel = 0`) the two
//! one-sided vector fields are those with `mu = +mu_o` (the `v_rel > 0` side) and
//! `mu = -mu_o` (the `v_rel < 0` side). With `g+ = d v_rel/d tau` under the first and
//! `g-` under the second:
//!
//! - `g+ < 0 < g-`: both fields point towards `v_rel = 0` (attractive sliding): **stick**,
//!   provided `|mu_needed| < mu_o` (the same quantity the stick-exit event watches, so a
//!   stick segment always starts strictly inside its domain; with `d(d v_rel/d tau)/d mu < 0`,
//!   friction opposing slip, the two conditions are the same one);
//! - `g+ >= 0` and `g- >= 0`: slip with `v_rel > 0` (crossing upwards, or leaving stick
//!   upwards when `mu_needed` reached `+mu_o`); `g+ <= 0` and `g- <= 0`: slip with
//!   `v_rel < 0`;
//! - `g- < 0 < g+` (repulsive, never met while friction opposes slip): keep the previous
//!   slip direction.
//!
//! # Chattering and switches at the same time
//!
//! Each segment starts its switching functions with the sign of the side it starts on (the
//! function is 0 there: the driver alone would not see it leave zero the wrong way), so a
//! switch that the dynamics undoes at once is located within the first step and decided
//! again from the new point. Every switching function is an ordinary event of the shared
//! driver, located as the [`crate::ode`] docs describe (with the dip search: a switch that
//! is crossed and undone within one step is found). Consecutive segments of (almost) zero
//! length are counted: more than [`MAX_SAME_TIME_SWITCHES`] of them is a Zeno point and an
//! error, as is exceeding
//! [`ExactOptions::max_switches`]. Because the decision and the stick-exit event use the
//! same `mu_needed`, entering stick with `|mu_needed| = mu_o` exactly decides slip, and no
//! loop arises.
//!
//! # Tangential exits
//!
//! A stick segment ends where `|mu_needed|` reaches `mu_o`; there the slip field with
//! `mu = +-mu_o` equals the stick field, so the slip segment starts on `v_rel = 0` with
//! `d v_rel/d tau = 0` and `v_rel ~ a tau^2 / 2` (`a` the rate of the one-sided
//! `d v_rel/d tau`, of the sign of the slip when `mu_needed` crosses the limit
//! transversally): by Filippov's theory the trajectory leaves the surface into that slip.
//! In floating point `v_rel` is a sum of terms of the size of `Omega R/delta`, and an ulp
//! of them below 0 one step after the exit would be a crossing at once: decided again as
//! the same slip, then again, a chain of zero-length segments that is no Zeno point of the
//! model (Fig. 9's cell `Omega` 9.7015, `mu_o` 0.0318, and Fig. 4's basin cell `x = -1.32`,
//! `y' = -14.5` failed so). A slip segment therefore crosses the surface only where `s
//! v_rel` falls below `-`[`surface_tol`], a hundred times the rounding and far below any
//! integration tolerance. A genuine accumulation of switches is still an error
//! ([`StickSlipError::Zeno`], with the time, the state and the modes met there).
//!
//! # Mode fields
//!
//! A trial step of a segment may reach past the segment's switching surfaces before the
//! step is cut at the located event; what the field is there is free, since the accepted
//! solution ends at the event and is the mode's solution up to it. Past `v_rel = 0` and
//! past `|mu_needed| = mu_o` the slip and stick fields are already smooth (the same
//! formulas). Past the contact surface `rho = 1` of the full model, `rhs_mu` switches the
//! contact force on or off, and the field has a kink there (`F_n = kappa (rho - 1)`
//! continuous, its derivative not; in stick a jump, the constraint's friction force
//! dropping to 0), which an eighth-order step pays for in rejections. By default
//! ([`ModeFields::Extended`]) each mode's field is continued smoothly past `rho = 1`: the
//! contact modes keep `F_n = kappa (rho - 1)` where `rho < 1` (in stick with the friction
//! force `F_t` that holds `v_rel = 0`, finite across `rho = 1`), free flight keeps no
//! contact force where `rho > 1`. Nothing else changes:
//!
//! - the switching functions are the true modes' (`rho - 1`, `s v_rel`, and `mu_o -
//!   |mu_needed|` with the model's `F_n`, infinite where `rho <= 1`), located by the driver
//!   on the dense output of the step, as before;
//! - on its own domain each extended field *is* the mode's field, so up to the first root
//!   of a switching function the extended solution is the true one, and that root is the
//!   true event;
//! - a crossing cannot hide better than before: a transversal contact loss continued with
//!   the contact force is pulled back towards `rho = 1` only over the contact oscillation's
//!   time scale `~pi / sqrt(kappa)`, which the step resolves (its error control is on that
//!   extended solution), so the excursion spans several of the driver's event samples; a
//!   grazing one (`rho' ~ 0`) leaves the surface with the same `rho''` under both
//!   continuations (`F_n = 0` on the surface), so its dip is the one the switched field
//!   would have made; a contact onset continued without contact force goes deeper than the
//!   true motion, not less deep. `tests/stick_slip.rs` checks the extended and the
//!   reference integrations against each other (mode sequence, event times, end state) on
//!   bouncing transients of Fig. 4's plane.
//!
//! [`ModeFields::Fused`] (and `Extended`) also evaluates the full model once per stage:
//! [`ModeFields::Reference`] takes `stick_friction` and then `rhs_mu` for the stick field
//! (two evaluations of Eqs. 9-11, each with its own `sin_cos` and `hypot`; three before
//! the full model's `stick_friction` became one pass).
//!
//! # The Taylor method for the rigid model
//!
//! [`ExactOptions::taylor_order`] integrates the segments with [`crate::ode::taylor`]
//! instead of DOP853, for models whose mode fields give their Taylor coefficients
//! ([`StickSlipModel::mode_taylor`]; the rigid model's slip and stick fields, by the
//! recurrences of `stick_slip/rigid_taylor.rs`). Its step is set by the new mode's own
//! coefficients from the first step of a segment on, and at order 24 it is about twice
//! DOP853's at rtol 1e-8: workload W2 takes 2.5 steps per mode switch (DOP853: 5.5) with a
//! tenth of the error against DOP853 at rtol 1e-12 (`tests/ode_taylor.rs`, README
//! "Exact friction"), at about the same cost in instructions. Events, switching surfaces
//! included, are located by the shared driver on the series itself (the dense output),
//! with 8 samples per step.
//!
//! # Use
//!
//! [`integrate`] / [`integrate_observed`] take any [`StickSlipModel`] (implemented here for
//! [`RigidContactModel`] and [`FullModel`]), an initial state of the model (full state
//! vector; in stick the eliminated velocity is recomputed from the others), a span, user
//! [`Event`]s on the full state, and an observer; they return one stitched
//! [`StickSlipSolution`] with the events, the mode history, and the work summed over
//! segments. Example: the backward-whirl cycle of the rigid model with exact friction,
//! sampled at a Poincare section `theta' = 0` (falling):
//!
//! ```
//! use jeffcott::ode::{Direction, Event, EventAction, OutputTimes};
//! use jeffcott::stick_slip::{integrate, ExactOptions, Mode};
//! use jeffcott::{Params, RigidContactModel, SignModel};
//!
//! let mut p = Params::default().with_mu_o(0.054);
//! p.omega = 0.66;
//! p.friction.sign = SignModel::Exact;
//! let model = RigidContactModel::new(p).unwrap();
//! let section = Event::new("section", Direction::Falling, |_, y: &[f64]| y[3]);
//! let sol = integrate(
//!     &model,
//!     0.0,
//!     &[0.0, 0.0, -6.6, 0.0],
//!     50.0,
//!     &ExactOptions::default(),
//!     &OutputTimes::None,
//!     &[section],
//! )
//! .unwrap();
//! assert!(sol.modes.iter().any(|m| m.mode == Mode::Stick));
//! assert!(sol.modes.iter().any(|m| m.mode != Mode::Stick));
//! assert!(!sol.events.is_empty());
//! ```

use crate::friction::FrictionLaw;
use crate::model::{ContactModel, FullModel, Observables, RigidContactModel};
use crate::ode::bdf::Bdf;
use crate::ode::radau::Radau5;
use crate::ode::taylor::Taylor;
use crate::ode::{
    dop853::Dop853, integrate_observed as ode_integrate, rosenbrock::Rodas, Direction, Event,
    EventAction, EventRecord, Method, Observer, OdeSystem, Options, OutputTimes, Sample,
    SolverError, Stats, Termination,
};
use serde::Serialize;
use std::fmt;

mod rigid_taylor;

/// Largest model dimension the stack buffers hold.
const MAX_DIM: usize = 8;

/// Consecutive segments of zero length (a switch immediately followed by another at the same
/// time) allowed before the integration reports a Zeno point.
pub const MAX_SAME_TIME_SWITCHES: u32 = 16;

/// The state of the contact between two switches.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// No contact (full model, `rho <= 1`): no friction.
    Free,
    /// Slip with `v_rel > 0`: `mu = mu_o - mu_1 v + mu_3 v^3`.
    SlipPositive,
    /// Slip with `v_rel < 0`: `mu = -mu_o - mu_1 v + mu_3 v^3`.
    SlipNegative,
    /// Stick: `v_rel = 0` held, `mu = mu_needed`, `|mu_needed| < mu_o`.
    Stick,
}

impl Mode {
    /// The name used in files.
    pub fn name(&self) -> &'static str {
        match self {
            Mode::Free => "free",
            Mode::SlipPositive => "slip-positive",
            Mode::SlipNegative => "slip-negative",
            Mode::Stick => "stick",
        }
    }

    fn slip_sign(&self) -> Option<f64> {
        match self {
            Mode::SlipPositive => Some(1.0),
            Mode::SlipNegative => Some(-1.0),
            _ => None,
        }
    }
}

/// One interval of the mode history.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ModeInterval {
    /// Start time.
    pub t_start: f64,
    /// End time.
    pub t_end: f64,
    /// The mode in `[t_start, t_end]`.
    pub mode: Mode,
}

/// How the stator meets the rotor in a model: which contact events the integration needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactGeometry {
    /// Compliant stator (full model): contact while `rho > 1`; onset and loss are events.
    Compliant,
    /// Contact as a constraint (rigid model): valid while the constraint force `F_n >= 0`;
    /// `F_n` falling to 0 (lift-off) ends the integration.
    Constraint,
    /// Permanent contact with a given normal force (test models such as a mass on a belt).
    Permanent,
}

/// What the exact stick-slip integration needs from a model beyond [`ContactModel`].
pub trait StickSlipModel: ContactModel {
    /// Index of the velocity eliminated in stick (`v_rel` must be affine in it).
    fn stick_index(&self) -> usize;
    /// The value of `y[stick_index]` that makes `v_rel = 0` given the other components
    /// (must not read `y[stick_index]`).
    fn rolling_velocity(&self, y: &[f64]) -> f64;
    /// The contact events the model needs.
    fn contact_geometry(&self) -> ContactGeometry;

    /// `(mu_needed, F_n)`: the friction coefficient that keeps `d v_rel/d tau = 0` at
    /// `(t, y)`, and the normal force with it. `mu_needed` is infinite (never NaN) when no
    /// friction coefficient can hold the constraint (`F_n = 0`).
    ///
    /// Default, for models affine in `mu`: `d v_rel/d tau = grad v_rel . f(t, y; mu) = a + b mu`
    /// with `a` at `mu = 0` and `b = grad v_rel . (f(mu = 1) - f(mu = 0))`, so
    /// `mu_needed = -a/b`.
    fn stick_friction(&self, t: f64, y: &[f64]) -> (f64, f64) {
        let n = self.dim();
        let mut g = [0.0; MAX_DIM];
        self.grad_v_rel(y, &mut g[..n]);
        let mut f0 = [0.0; MAX_DIM];
        let mut f1 = [0.0; MAX_DIM];
        let f_n = self.rhs_mu(t, y, 0.0, &mut f0[..n]);
        self.rhs_mu(t, y, 1.0, &mut f1[..n]);
        let a = dot(&g[..n], &f0[..n]);
        let b = dot(&g[..n], &f1[..n]) - a;
        (ratio(-a, b), f_n)
    }

    /// The right-hand side of `mode` on the segment's state `z` (the reduced state in
    /// stick) into `dz`; returns `(mu, F_n)` there (in stick `mu_needed`, possibly
    /// infinite where `F_n = 0`; in free flight `mu = 0`).
    ///
    /// `extend`: each mode's field continued smoothly past its own contact surface
    /// `rho = 1` ([`ModeFields::Extended`]): the contact force of the contact modes kept
    /// where `rho < 1`, none in free flight where `rho > 1`. Otherwise the model's field
    /// with its switch at `rho = 1`. The default, for models without a compliant contact
    /// surface, is [`ModeFields::Reference`]'s: `rhs_mu` with the mode's `mu` (in stick
    /// `stick_friction` first), whatever `extend` says.
    fn mode_field(
        &self,
        t: f64,
        z: &[f64],
        mode: Mode,
        extend: bool,
        dz: &mut [f64],
    ) -> (f64, f64) {
        let _ = extend;
        reference_field(self, t, z, mode, dz)
    }

    /// The Taylor coefficients `0..=order` of `mode`'s solution through `(t, z)` (`z` the
    /// segment's state, reduced in stick) into `out[k * dim + i]`, for
    /// [`ExactOptions::taylor_order`]; `false` (the default) when the model has none.
    fn mode_taylor(&self, t: f64, z: &[f64], mode: Mode, order: usize, out: &mut [f64]) -> bool {
        let _ = (t, z, mode, order, out);
        false
    }
}

/// [`StickSlipModel::mode_field`] by the model's own `rhs_mu` and `stick_friction`
/// ([`ModeFields::Reference`]).
fn reference_field<M: StickSlipModel + ?Sized>(
    model: &M,
    t: f64,
    z: &[f64],
    mode: Mode,
    dz: &mut [f64],
) -> (f64, f64) {
    match mode {
        Mode::Free => (0.0, model.rhs_mu(t, z, 0.0, dz)),
        Mode::SlipPositive | Mode::SlipNegative => {
            let mu = slip_mu(model, mode.slip_sign().expect("slip"), z);
            (mu, model.rhs_mu(t, z, mu, dz))
        }
        Mode::Stick => {
            let n = model.dim();
            let mut y = [0.0; MAX_DIM];
            expand(model, z, &mut y[..n]);
            let (mu_n, f_n) = model.stick_friction(t, &y[..n]);
            // mu is infinite only where F_n = 0, which multiplies it.
            let mu = if mu_n.is_finite() { mu_n } else { 0.0 };
            let mut f = [0.0; MAX_DIM];
            model.rhs_mu(t, &y[..n], mu, &mut f[..n]);
            reduce(model.stick_index(), &f[..n], dz);
            (mu_n, f_n)
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `num / den`, infinite (signed) rather than NaN when `den = 0`, and 0 for `0/0`.
fn ratio(num: f64, den: f64) -> f64 {
    if den != 0.0 {
        let r = num / den;
        if r.is_nan() {
            f64::INFINITY
        } else {
            r
        }
    } else if num == 0.0 {
        0.0
    } else {
        f64::INFINITY.copysign(num)
    }
}

impl StickSlipModel for RigidContactModel {
    /// Stick eliminates `gamma'`.
    fn stick_index(&self) -> usize {
        2
    }

    /// Eq. (17) with `rho = 1` and `v_rel = 0`: `gamma' = -(Omega + theta') R/delta`.
    fn rolling_velocity(&self, y: &[f64]) -> f64 {
        let p = self.params();
        -(p.omega + y[3]) * p.r_over_delta
    }

    fn contact_geometry(&self) -> ContactGeometry {
        ContactGeometry::Constraint
    }

    /// Slip and stick by the recurrences of `rigid_taylor` (the same fields as
    /// [`RigidContactModel::solve`] and the stick constraint below), up to order
    /// [`crate::ode::taylor::MAX_ORDER`] (`false` above it).
    fn mode_taylor(&self, t: f64, z: &[f64], mode: Mode, order: usize, out: &mut [f64]) -> bool {
        if order > crate::ode::taylor::MAX_ORDER {
            return false;
        }
        match mode {
            Mode::SlipPositive | Mode::SlipNegative => {
                rigid_taylor::slip(self, mode.slip_sign().expect("slip"), t, z, order, out);
                true
            }
            Mode::Stick => {
                rigid_taylor::stick(self, t, z, order, out);
                true
            }
            Mode::Free => false,
        }
    }

    /// Rolling constraint in Eqs. (12)-(14): with `gamma'' = -(R/delta) theta''` and the
    /// friction force `F_t = mu F_n` as an unknown, (13) gives
    /// `F_t = Q + (R/delta - m_b cos psi) theta''` and (14) gives
    /// `theta'' (1 - m_t (R/delta) cos psi + m_f (R/delta - m_b cos psi)) = S - m_f Q`, then
    /// (12) `F_n = P + m_b sin psi theta''` and `mu_needed = F_t / F_n` (`P`, `Q`, `S` as in
    /// [`RigidContactModel::solve`], with `gamma'` the rolling velocity).
    fn stick_friction(&self, t: f64, y: &[f64]) -> (f64, f64) {
        let p = self.params();
        let rd = p.r_over_delta;
        let crate::model::RigidTerms { s, c, pp, q, ss } = self.terms(t, y);
        let d = 1.0 - p.m_t * rd * c + p.m_f * (rd - p.m_b * c);
        let thdd = (ss - p.m_f * q) / d;
        let f_t = q + (rd - p.m_b * c) * thdd;
        let f_n = pp + p.m_b * s * thdd;
        (ratio(f_t, f_n), f_n)
    }
}

impl StickSlipModel for FullModel {
    /// Stick eliminates `theta'`.
    fn stick_index(&self) -> usize {
        5
    }

    /// Eq. (17) with `v_rel = 0`: `theta' = -(x y' - y x')/(rho R/delta) - Omega`.
    fn rolling_velocity(&self, y: &[f64]) -> f64 {
        let p = self.params();
        let rho = y[0].hypot(y[1]);
        let whirl = if rho > 0.0 {
            (y[0] * y[4] - y[1] * y[3]) / rho
        } else {
            0.0
        };
        -whirl / p.r_over_delta - p.omega
    }

    fn contact_geometry(&self) -> ContactGeometry {
        ContactGeometry::Compliant
    }

    /// The default's `mu_needed = -a/b` in one evaluation of Eqs. (9)-(11)
    /// ([`FullModel::friction_split`]; `y[5]` as given). The stick-limit event and the
    /// Filippov decision both take this one, so that a located stick exit is decided slip
    /// (module doc, "Chattering").
    fn stick_friction(&self, t: f64, y: &[f64]) -> (f64, f64) {
        let rho = y[0].hypot(y[1]);
        let (mu_n, f_n, _) = full_stick(self, t, y, rho, rho > 1.0);
        (mu_n, f_n)
    }

    /// One evaluation of Eqs. (9)-(11) per call, in every mode ([`FullModel::friction_split`]:
    /// one `sin_cos` and one `hypot`, shared by the rolling velocity, `v_rel`, its gradient
    /// and the field). In stick the friction force that holds `d v_rel/d tau = 0` is
    /// `F_t = -(grad v_rel . f0) / (grad v_rel . d)` (the field is affine in `F_t`), so the
    /// stick field `f0 + F_t d` is smooth across `rho = 1` when extended (`mu_needed =
    /// F_t/F_n` is not: it is infinite at `F_n = 0`, where the stick-limit event has ended
    /// the segment before).
    fn mode_field(
        &self,
        t: f64,
        z: &[f64],
        mode: Mode,
        extend: bool,
        dz: &mut [f64],
    ) -> (f64, f64) {
        let p = self.params();
        let rho = z[0].hypot(z[1]);
        let (ex, ey) = if rho > 0.0 {
            (z[0] / rho, z[1] / rho)
        } else {
            (0.0, 0.0)
        };
        let contact = match mode {
            Mode::Free => !extend && rho > 1.0,
            _ => extend || rho > 1.0,
        };
        if mode == Mode::Stick {
            // Eq. (17) with v_rel = 0: the rolling theta' (as `rolling_velocity`).
            let whirl = if rho > 0.0 {
                (z[0] * z[4] - z[1] * z[3]) / rho
            } else {
                0.0
            };
            let y = [
                z[0],
                z[1],
                z[2],
                z[3],
                z[4],
                -whirl / p.r_over_delta - p.omega,
            ];
            let (mu_n, f_n, f) = full_stick(self, t, &y, rho, contact);
            dz[..5].copy_from_slice(&f[..5]);
            return (mu_n, f_n);
        }
        let (f0, d, f_n) = self.friction_split(t, z, rho, contact);
        let mu = match mode.slip_sign() {
            Some(s) => {
                // Eq. (17) with the shared rho.
                let v_rel = (p.omega + z[5]) * p.r_over_delta + (ex * z[4] - ey * z[3]);
                p.friction.law.with_sign(s, p.v_scale * v_rel)
            }
            None => 0.0,
        };
        let f_t = mu * f_n;
        for i in 0..6 {
            dz[i] = f0[i] + f_t * d[i];
        }
        (mu, f_n)
    }
}

/// The full model at a state `y` on `v_rel = 0` (`y[5]` given): `(mu_needed, F_n, f)` with
/// `f = f0 + F_t d` the field with the friction force `F_t = -(g . f0)/(g . d)` that holds
/// `d v_rel/d tau = g . f = 0` (`g = grad v_rel`, [`FullModel::friction_split`] with
/// `contact`), `mu_needed = F_t / F_n` (as the default `stick_friction`'s `-a/b`, infinite
/// where `F_n = 0`). `F_t` is finite across `rho = 1`, so is `f` when `contact` holds there.
fn full_stick(m: &FullModel, t: f64, y: &[f64], rho: f64, contact: bool) -> (f64, f64, [f64; 6]) {
    let p = m.params();
    let (f0, d, f_n) = m.friction_split(t, y, rho, contact);
    // grad v_rel as `grad_v_rel` (g[2] = 0; d[..3] = 0).
    let g = if rho > 0.0 {
        let l = y[0] * y[4] - y[1] * y[3];
        let r3 = rho * rho * rho;
        [
            y[4] / rho - l * y[0] / r3,
            -y[3] / rho - l * y[1] / r3,
            -y[1] / rho,
            y[0] / rho,
            p.r_over_delta,
        ]
    } else {
        [0.0, 0.0, 0.0, 0.0, p.r_over_delta]
    };
    let a = g[0] * f0[0] + g[1] * f0[1] + g[2] * f0[3] + g[3] * f0[4] + g[4] * f0[5];
    let b = g[2] * d[3] + g[3] * d[4] + g[4] * d[5];
    let f_t = if contact { ratio(-a, b) } else { 0.0 };
    let mu_n = if f_n != 0.0 {
        ratio(f_t, f_n)
    } else {
        ratio(-a, 0.0)
    };
    // F_t is infinite only where g . d = 0 (the default: mu infinite -> 0).
    let f_t = if f_t.is_finite() { f_t } else { 0.0 };
    let mut f = [0.0; 6];
    for i in 0..6 {
        f[i] = f0[i] + f_t * d[i];
    }
    (mu_n, f_n, f)
}

/// Settings of an exact stick-slip integration.
#[derive(Clone, Debug)]
pub struct ExactOptions {
    /// Tolerances and step limits of every segment (`max_steps` bounds the total).
    pub ode: Options,
    /// The integrator of the segments: DOP853 (default; without the regularisation the
    /// problem is not stiff), a stiff one, or [`Method::Taylor`] (of `taylor_order`, else
    /// [`crate::ode::taylor::DEFAULT_ORDER`]).
    pub method: Method,
    /// Largest number of segment boundaries (mode switches) before giving up.
    pub max_switches: u64,
    /// How each mode's right-hand side is evaluated inside the segments' steps (default
    /// [`ModeFields::Extended`]; module doc, "Mode fields").
    pub fields: ModeFields,
    /// `Some(p)`: integrate the segments with the Taylor series method of order `p`
    /// ([`crate::ode::taylor`]) instead of `method`, for models that provide their mode
    /// fields' Taylor coefficients ([`StickSlipModel::mode_taylor`]: the rigid model);
    /// otherwise the integration fails with an invalid-input error. Default `None`.
    pub taylor_order: Option<usize>,
}

impl Default for ExactOptions {
    fn default() -> Self {
        ExactOptions {
            ode: Options::default(),
            method: Method::Dop853,
            max_switches: 1_000_000,
            fields: ModeFields::Extended,
            taylor_order: None,
        }
    }
}

/// How a mode's vector field is evaluated in its segments (module doc, "Mode fields"). All
/// three give the same mode's field wherever the mode holds (in its domain, up to its
/// switching surfaces): they differ only outside it, where a trial step may reach, and in
/// rounding.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModeFields {
    /// The model's `rhs_mu` with the mode's `mu`, in stick after `stick_friction` (for the
    /// full model: two evaluations of Eqs. 9-11 per stage), with the model's switch at
    /// `rho = 1` inside trial steps that cross it. The reference the others are tested
    /// against.
    Reference,
    /// [`StickSlipModel::mode_field`]: the same fields, one evaluation per stage (the full
    /// model: one `sin_cos`, one `hypot`), still switched at `rho = 1`.
    Fused,
    /// [`StickSlipModel::mode_field`] with each mode's field continued smoothly past its own
    /// contact surface `rho = 1`: no kink inside trial steps that cross it.
    Extended,
}

/// How an exact integration ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum End {
    /// Reached the end of the span.
    Completed,
    /// Stopped by the user event with this index.
    Event(usize),
    /// Rigid model: the constraint force `F_n` fell to 0 (the reduced model stops holding).
    LiftOff,
}

/// Why an exact integration failed.
#[derive(Clone, Debug, PartialEq)]
pub enum StickSlipError {
    /// A segment's integration failed.
    Solver(SolverError),
    /// More than `max_switches` mode switches (chattering).
    TooManySwitches {
        /// Time reached.
        t: f64,
        /// The limit.
        max_switches: u64,
    },
    /// More than [`MAX_SAME_TIME_SWITCHES`] switches at the same time (a Zeno point).
    Zeno {
        /// Where.
        t: f64,
        /// The full state there.
        y: Vec<f64>,
        /// The modes of the zero-length segments met there, in order.
        modes: Vec<Mode>,
    },
    /// Bad arguments (dimension, initial state).
    InvalidInput(String),
}

impl fmt::Display for StickSlipError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StickSlipError::Solver(e) => write!(f, "{e}"),
            StickSlipError::TooManySwitches { t, max_switches } => write!(
                f,
                "more than max_switches = {max_switches} stick-slip mode switches by tau = {t:.9e} (chattering)"
            ),
            StickSlipError::Zeno { t, y, modes } => write!(
                f,
                "more than {MAX_SAME_TIME_SWITCHES} stick-slip mode switches at the same time tau = {t:.9e} (Zeno point) at the state {y:?}, modes {}",
                modes.iter().map(|m| m.name()).collect::<Vec<_>>().join(" -> ")
            ),
            StickSlipError::InvalidInput(s) => write!(f, "invalid input: {s}"),
        }
    }
}

impl std::error::Error for StickSlipError {}

impl From<SolverError> for StickSlipError {
    fn from(e: SolverError) -> Self {
        StickSlipError::Solver(e)
    }
}

/// The stitched result of an exact integration.
#[derive(Clone, Debug)]
pub struct StickSlipSolution {
    /// Output times (empty from [`integrate_observed`]).
    pub t: Vec<f64>,
    /// Full states at the output times.
    pub y: Vec<Vec<f64>>,
    /// Located user events (indices into the user's slice, full states).
    pub events: Vec<EventRecord>,
    /// Mode history, contiguous, adjacent intervals of different modes.
    pub modes: Vec<ModeInterval>,
    /// Time reached.
    pub t_final: f64,
    /// Full state reached.
    pub y_final: Vec<f64>,
    /// How it ended.
    pub end: End,
    /// Work summed over segments.
    pub stats: Stats,
    /// Mode changes (entries in `modes` minus one).
    pub switches: u64,
    /// Integration segments (a grazing return to `v_rel = 0` starts a new segment in the
    /// same mode).
    pub segments: u64,
}

/// The friction coefficient in slip with sign `s` at state `y`.
#[inline]
fn slip_mu<M: ContactModel + ?Sized>(model: &M, s: f64, y: &[f64]) -> f64 {
    let p = model.params();
    p.friction.law.with_sign(s, p.v_scale * model.v_rel(y))
}

/// Full state from the stick state `z` (one component fewer).
fn expand<M: StickSlipModel + ?Sized>(model: &M, z: &[f64], y: &mut [f64]) {
    let k = model.stick_index();
    y[..k].copy_from_slice(&z[..k]);
    y[k + 1..].copy_from_slice(&z[k..]);
    y[k] = 0.0;
    y[k] = model.rolling_velocity(y);
}

/// Stick state from a full state (drop the eliminated velocity).
fn reduce(k: usize, y: &[f64], z: &mut [f64]) {
    z[..k].copy_from_slice(&y[..k]);
    z[k..].copy_from_slice(&y[k + 1..]);
}

/// The right-hand side of a model in one mode (in stick: of the reduced state).
pub struct ModeSystem<'m, M: StickSlipModel> {
    model: &'m M,
    mode: Mode,
    fields: ModeFields,
}

impl<'m, M: StickSlipModel> ModeSystem<'m, M> {
    /// The system of `model` in `mode` with the [`ModeFields::Reference`] field.
    pub fn new(model: &'m M, mode: Mode) -> Self {
        ModeSystem {
            model,
            mode,
            fields: ModeFields::Reference,
        }
    }

    /// The same with the field evaluated as `fields` says.
    pub fn with_fields(mut self, fields: ModeFields) -> Self {
        self.fields = fields;
        self
    }
}

impl<M: StickSlipModel> OdeSystem for ModeSystem<'_, M> {
    fn dim(&self) -> usize {
        match self.mode {
            Mode::Stick => self.model.dim() - 1,
            _ => self.model.dim(),
        }
    }

    #[inline]
    fn rhs(&self, t: f64, z: &[f64], dz: &mut [f64]) {
        match self.fields {
            ModeFields::Reference => reference_field(self.model, t, z, self.mode, dz),
            ModeFields::Fused => self.model.mode_field(t, z, self.mode, false, dz),
            ModeFields::Extended => self.model.mode_field(t, z, self.mode, true, dz),
        };
    }

    fn taylor_coefficients(&self, t: f64, z: &[f64], order: usize, out: &mut [f64]) -> bool {
        self.model.mode_taylor(t, z, self.mode, order, out)
    }
}

/// `d v_rel/d tau` at `(t, y)` with friction coefficient `mu`.
fn v_rel_rate<M: StickSlipModel + ?Sized>(model: &M, t: f64, y: &[f64], mu: f64) -> f64 {
    let n = model.dim();
    let mut g = [0.0; MAX_DIM];
    let mut f = [0.0; MAX_DIM];
    model.grad_v_rel(y, &mut g[..n]);
    model.rhs_mu(t, y, mu, &mut f[..n]);
    dot(&g[..n], &f[..n])
}

/// The Filippov decision at a point of the switching surface `v_rel = 0` (module doc);
/// `prev` breaks the repulsive tie.
pub fn decide<M: StickSlipModel + ?Sized>(model: &M, t: f64, y: &[f64], prev: Mode) -> Mode {
    if model.contact_geometry() == ContactGeometry::Compliant && !model.in_contact(y) {
        return Mode::Free;
    }
    decide_in_contact(model, t, y, prev)
}

/// [`decide`] for a state taken to be in contact, whatever `rho` says (at a located contact
/// onset `rho = 1` to round-off, so `in_contact` may be false there).
fn decide_in_contact<M: StickSlipModel + ?Sized>(model: &M, t: f64, y: &[f64], prev: Mode) -> Mode {
    let law: FrictionLaw = model.params().friction.law;
    let mu_o = law.mu_o();
    // One-sided fields: v_rel -> 0+ and 0- (the cubic terms vanish at v = 0).
    let gp = v_rel_rate(model, t, y, law.with_sign(1.0, 0.0));
    let gm = v_rel_rate(model, t, y, law.with_sign(-1.0, 0.0));
    if gp < 0.0 && gm > 0.0 {
        let (mu_n, _) = model.stick_friction(t, y);
        if mu_n.abs() < mu_o {
            Mode::Stick
        } else if mu_n > 0.0 {
            Mode::SlipPositive
        } else {
            Mode::SlipNegative
        }
    } else if gp >= 0.0 && gm >= 0.0 && (gp > 0.0 || gm > 0.0) {
        Mode::SlipPositive
    } else if gp <= 0.0 && gm <= 0.0 && (gp < 0.0 || gm < 0.0) {
        Mode::SlipNegative
    } else {
        match prev {
            Mode::SlipNegative => Mode::SlipNegative,
            _ => Mode::SlipPositive,
        }
    }
}

/// `1e-12 (1 + |Omega R/delta|)`: how close to 0 `v_rel` must be for a state to be on the
/// switching surface (the initial mode), and how far below 0 `s v_rel` must fall for a
/// slip segment to cross it. `v_rel` is a sum of terms of the size of `Omega R/delta`
/// (`(Omega + theta') R/delta + gamma'` in the rigid model), so its rounding error is
/// about `1e-14 (1 + |Omega R/delta|)`; the band is a hundred times that and far below any
/// integration tolerance.
pub fn surface_tol(p: &crate::Params) -> f64 {
    1e-12 * (1.0 + (p.omega * p.r_over_delta).abs())
}

/// The mode of an initial state: free off the stator, the Filippov decision on the surface
/// (`|v_rel| <= 1e-12 (1 + Omega R/delta)`), otherwise slip in the direction of `v_rel`.
pub fn initial_mode<M: StickSlipModel + ?Sized>(model: &M, t: f64, y: &[f64]) -> Mode {
    if model.contact_geometry() == ContactGeometry::Compliant && !model.in_contact(y) {
        return Mode::Free;
    }
    let v = model.v_rel(y);
    if v.abs() <= surface_tol(model.params()) {
        decide(model, t, y, Mode::SlipPositive)
    } else if v > 0.0 {
        Mode::SlipPositive
    } else {
        Mode::SlipNegative
    }
}

/// The mode entered at a located contact onset (`rho = 1` rising): a contact mode, never
/// [`Mode::Free`]. The located state sits on `rho = 1` to round-off, often exactly at (or a
/// rounding error below) it, where [`initial_mode`] would say free, and a free segment
/// restarted there finds the same onset again at once: an endless chain of zero-length free
/// segments. The event, not the sign of `rho - 1` at the located point, says which side the
/// trajectory goes to.
fn onset_mode<M: StickSlipModel + ?Sized>(model: &M, t: f64, y: &[f64]) -> Mode {
    let v = model.v_rel(y);
    if v.abs() <= surface_tol(model.params()) {
        decide_in_contact(model, t, y, Mode::SlipPositive)
    } else if v > 0.0 {
        Mode::SlipPositive
    } else {
        Mode::SlipNegative
    }
}

/// Observables with the friction of the exact law: `mu_needed` when sticking (in contact
/// with `v_rel = 0` to round-off), the slip value otherwise; `F_n` with that `mu`.
pub fn observables<M: StickSlipModel + ?Sized>(model: &M, t: f64, y: &[f64]) -> Observables {
    let n = model.dim();
    let v_rel = model.v_rel(y);
    let p = model.params();
    let contact = model.contact_geometry() != ContactGeometry::Compliant || model.in_contact(y);
    let on_surface = v_rel.abs() <= 1e-10 * (1.0 + (p.omega * p.r_over_delta).abs());
    let mu = if !contact {
        0.0
    } else if on_surface {
        let (mu_n, _) = model.stick_friction(t, y);
        mu_n.clamp(-p.mu_o(), p.mu_o())
    } else {
        p.friction.law.mu_slip(p.v_scale * v_rel)
    };
    let mut dy = [0.0; MAX_DIM];
    let f_n = model.rhs_mu(t, y, mu, &mut dy[..n]);
    Observables {
        rho: model.rho(y),
        gamma_dot: model.gamma_dot(y),
        v_rel,
        f_n,
        mu,
    }
}

/// What an internal (mode) event marks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Switch {
    /// `s v_rel` fell through 0.
    VRelZero,
    /// `|mu_needed|` reached `mu_o`.
    StickLimit,
    ContactOnset,
    ContactLoss,
    LiftOff,
}

/// Integrate `model` with exact set-valued friction from `(t0, y0)` to `t_end`, storing the
/// output samples (full states) in the solution. See [`integrate_observed`].
pub fn integrate<M: StickSlipModel>(
    model: &M,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &ExactOptions,
    output: &OutputTimes,
    events: &[Event<'_>],
) -> Result<StickSlipSolution, StickSlipError> {
    let mut ts = Vec::new();
    let mut ys = Vec::new();
    let mut store = |s: Sample<'_>| {
        if s.event.is_none() {
            ts.push(s.t);
            ys.push(s.y.to_vec());
        }
    };
    let mut sol = integrate_observed(model, t0, y0, t_end, opts, output, events, &mut store)?;
    sol.t = ts;
    sol.y = ys;
    Ok(sol)
}

/// Integrate `model` with exact set-valued friction from `(t0, y0)` to `t_end`, one
/// [`crate::ode::integrate_observed`] call per mode segment, stitched.
///
/// - `y0` is a full state of the model; if it starts in stick its eliminated velocity is
///   recomputed from the others (so `v_rel = 0` exactly).
/// - `events` are user events on the full state `(t, y)`, with their usual actions
///   (`Stop` ends the whole integration with [`End::Event`]); they are located across all
///   segments and reported with their index in `events`.
/// - `observer` receives the output samples (full states) and the user events, as with the
///   driver; `Steps` output gives every segment's step ends, segment starts not repeated.
/// - The mode history is in [`StickSlipSolution::modes`]; the work, summed over segments,
///   in [`StickSlipSolution::stats`].
#[allow(clippy::too_many_arguments)]
pub fn integrate_observed<M: StickSlipModel>(
    model: &M,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &ExactOptions,
    output: &OutputTimes,
    events: &[Event<'_>],
    observer: &mut Observer<'_>,
) -> Result<StickSlipSolution, StickSlipError> {
    let n = model.dim();
    if !(2..=MAX_DIM).contains(&n) {
        return Err(StickSlipError::InvalidInput(format!(
            "model dimension {n} outside 2..={MAX_DIM}"
        )));
    }
    if y0.len() != n {
        return Err(StickSlipError::InvalidInput(format!(
            "initial state has {} components, the model has {n}",
            y0.len()
        )));
    }
    if !(t0.is_finite() && t_end.is_finite() && t_end > t0) {
        return Err(StickSlipError::InvalidInput(format!(
            "the span [{t0}, {t_end}] must be finite with t_end > t0"
        )));
    }
    let geometry = model.contact_geometry();
    let k = model.stick_index();
    let mu_o = model.params().mu_o();

    let mut t = t0;
    let mut y = y0.to_vec();
    let mut mode = initial_mode(model, t, &y);
    if mode == Mode::Stick {
        y[k] = model.rolling_velocity(&y);
    }
    if geometry == ContactGeometry::Constraint {
        let f_n = normal_force(model, mode, t, &y);
        if f_n.is_nan() || f_n < 0.0 {
            return Err(StickSlipError::InvalidInput(format!(
                "the rigid-contact model needs F_n >= 0 at the start; this state gives F_n = {f_n:.6e}"
            )));
        }
    }

    let mut stats = Stats::default();
    let mut records: Vec<EventRecord> = Vec::new();
    let mut modes: Vec<ModeInterval> = Vec::new();
    let mut segments = 0u64;
    let mut boundaries = 0u64;
    let mut same_time = 0u32;
    let mut same_modes: Vec<Mode> = Vec::new();
    let mut emitted = 0usize;
    let mut h_next = f64::NAN;
    let t_close = 4.0 * f64::EPSILON * t_end.abs().max(t0.abs());
    let end;
    loop {
        if t_end - t <= t_close {
            end = End::Completed;
            break;
        }
        let t_seg = t;
        let stick = mode == Mode::Stick;
        let m = if stick { n - 1 } else { n };
        // Internal events: the switching surfaces of this mode.
        let mut evs: Vec<Event<'_>> = Vec::new();
        let mut kinds: Vec<Switch> = Vec::new();
        // Full state of the segment's state vector (z in stick).
        let full = move |z: &[f64], y: &mut [f64]| {
            if stick {
                expand(model, z, &mut y[..n]);
            } else {
                y[..n].copy_from_slice(&z[..n]);
            }
        };
        // Start every switching function on the side the segment starts on.
        let at_start = move |t: f64, start_sign: f64, g: f64| {
            if t == t_seg {
                start_sign
            } else {
                g
            }
        };
        match mode {
            Mode::SlipPositive | Mode::SlipNegative => {
                let s = mode.slip_sign().expect("slip");
                // A crossing is `s v_rel` falling below `-surface_tol` (a rounding error
                // of `v_rel`'s sum is no crossing): after a tangential stick exit `v_rel`
                // starts at 0 with zero rate, and its rounding (an ulp of `gamma'` or
                // `theta'`) would read as a return to the surface at once, a chain of
                // zero-length slip segments at the exit (module doc, "Tangential exits").
                let band = surface_tol(model.params());
                evs.push(
                    Event::new("v-rel-zero", Direction::Falling, move |t, z: &[f64]| {
                        at_start(t, 1.0, s * model.v_rel(z) + band)
                    })
                    .with_action(EventAction::Stop),
                );
                kinds.push(Switch::VRelZero);
            }
            Mode::Stick => {
                evs.push(
                    Event::new("stick-limit", Direction::Falling, move |t, z: &[f64]| {
                        // The true mode's mu_needed (never an extended field's), and the
                        // very function `decide` takes at the located point.
                        let mut y = [0.0; MAX_DIM];
                        full(z, &mut y);
                        let (mu_n, _) = model.stick_friction(t, &y[..n]);
                        // Finite, so that the driver can locate the root.
                        (mu_o - mu_n.abs()).max(-1e300)
                    })
                    .with_action(EventAction::Stop),
                );
                kinds.push(Switch::StickLimit);
            }
            Mode::Free => {
                evs.push(
                    Event::new("contact-onset", Direction::Rising, move |t, z: &[f64]| {
                        at_start(t, -1.0, model.rho(z) - 1.0)
                    })
                    .with_action(EventAction::Stop),
                );
                kinds.push(Switch::ContactOnset);
            }
        }
        if mode != Mode::Free {
            match geometry {
                ContactGeometry::Compliant => {
                    evs.push(
                        Event::new("contact-loss", Direction::Falling, move |t, z: &[f64]| {
                            let mut y = [0.0; MAX_DIM];
                            full(z, &mut y);
                            at_start(t, 1.0, model.rho(&y[..n]) - 1.0)
                        })
                        .with_action(EventAction::Stop),
                    );
                    kinds.push(Switch::ContactLoss);
                }
                ContactGeometry::Constraint => {
                    evs.push(
                        Event::new("lift-off", Direction::Falling, move |t, z: &[f64]| {
                            let mut y = [0.0; MAX_DIM];
                            full(z, &mut y);
                            normal_force(model, mode, t, &y[..n])
                        })
                        .with_action(EventAction::Stop),
                    );
                    kinds.push(Switch::LiftOff);
                }
                ContactGeometry::Permanent => {}
            }
        }
        let n_int = evs.len();
        for ev in events {
            let g = &ev.g;
            evs.push(Event {
                name: ev.name,
                g: Box::new(move |t, z: &[f64]| {
                    let mut y = [0.0; MAX_DIM];
                    full(z, &mut y);
                    g(t, &y[..n])
                }),
                direction: ev.direction,
                action: ev.action,
            });
        }

        let mut z = vec![0.0; m];
        if stick {
            reduce(k, &y, &mut z);
        } else {
            z.copy_from_slice(&y);
        }
        let out = match output {
            OutputTimes::None => OutputTimes::None,
            OutputTimes::Steps => OutputTimes::Steps,
            OutputTimes::Times(v) => OutputTimes::Times(v[emitted.min(v.len())..].to_vec()),
        };
        let steps_output = matches!(output, OutputTimes::Steps);
        let skip_first = steps_output && segments > 0;
        let mut skipped = false;
        let mut emitted_here = 0usize;
        let mut seg_records: Vec<EventRecord> = Vec::new();
        let mut obs = |s: Sample<'_>| {
            let mut yb = [0.0; MAX_DIM];
            full(s.y, &mut yb);
            match s.event {
                Some(i) if i >= n_int => {
                    seg_records.push(EventRecord {
                        index: i - n_int,
                        t: s.t,
                        y: yb[..n].to_vec(),
                    });
                    observer(Sample {
                        t: s.t,
                        y: &yb[..n],
                        event: Some(i - n_int),
                    });
                }
                Some(_) => {}
                None => {
                    if skip_first && !skipped {
                        skipped = true;
                        return;
                    }
                    emitted_here += 1;
                    observer(Sample {
                        t: s.t,
                        y: &yb[..n],
                        event: None,
                    });
                }
            }
        };
        let sys = ModeSystem::new(model, mode).with_fields(opts.fields);
        let mut seg_opts = opts.ode.clone();
        let used = stats.steps + stats.rejected;
        seg_opts.max_steps = opts.ode.max_steps.saturating_sub(used).max(1);
        if opts.ode.h0.is_none() && h_next.is_finite() && h_next > 0.0 {
            // Carry the step size over the switch (saves the starting-step heuristic).
            seg_opts.h0 = Some(h_next);
        }
        let sol = match (opts.taylor_order, opts.method) {
            (Some(_), _) | (None, Method::Taylor) => {
                let p = opts
                    .taylor_order
                    .unwrap_or(crate::ode::taylor::DEFAULT_ORDER);
                let mut st = Taylor::new(p);
                ode_integrate(&mut st, &sys, t, &z, t_end, &seg_opts, &out, &evs, &mut obs)
            }
            (None, Method::Dop853) => {
                let mut st = Dop853::new();
                let r = ode_integrate(&mut st, &sys, t, &z, t_end, &seg_opts, &out, &evs, &mut obs);
                h_next = st.next_step_size();
                r
            }
            (None, Method::Rodas) => {
                let mut st = Rodas::new();
                let r = ode_integrate(&mut st, &sys, t, &z, t_end, &seg_opts, &out, &evs, &mut obs);
                h_next = st.next_step_size();
                r
            }
            (None, Method::Radau5) => {
                let mut st = Radau5::new();
                let r = ode_integrate(&mut st, &sys, t, &z, t_end, &seg_opts, &out, &evs, &mut obs);
                h_next = st.next_step_size();
                r
            }
            (None, Method::Bdf) => {
                let mut st = Bdf::new();
                let r = ode_integrate(&mut st, &sys, t, &z, t_end, &seg_opts, &out, &evs, &mut obs);
                h_next = st.next_step_size();
                r
            }
        };
        // A segment runs on what is left of the limit; a failure names the caller's limit.
        let sol = sol.map_err(|e| match e {
            SolverError::MaxSteps { t, .. } => SolverError::MaxSteps {
                t,
                max_steps: opts.ode.max_steps,
            },
            e => e,
        })?;
        segments += 1;
        emitted += emitted_here;
        records.append(&mut seg_records);
        stats += sol.stats;
        t = sol.t_final;
        let mut yn = vec![0.0; n];
        full(&sol.y_final, &mut yn);
        y = yn;
        push_interval(&mut modes, t_seg, t, mode);

        let i = match sol.termination {
            Termination::Completed => {
                end = End::Completed;
                break;
            }
            Termination::Event(i) => i,
        };
        if i >= n_int {
            end = End::Event(i - n_int);
            break;
        }
        let next = match kinds[i] {
            Switch::LiftOff => {
                end = End::LiftOff;
                break;
            }
            Switch::ContactLoss => Mode::Free,
            Switch::ContactOnset => onset_mode(model, t, &y),
            Switch::VRelZero | Switch::StickLimit => decide(model, t, &y, mode),
        };
        if next == Mode::Stick {
            y[k] = model.rolling_velocity(&y);
        }
        // In the rigid model F_n depends on mu, which jumps on entering stick.
        if geometry == ContactGeometry::Constraint
            && normal_force(model, next, t, &y).partial_cmp(&0.0)
                != Some(std::cmp::Ordering::Greater)
        {
            end = End::LiftOff;
            break;
        }
        boundaries += 1;
        if boundaries > opts.max_switches {
            return Err(StickSlipError::TooManySwitches {
                t,
                max_switches: opts.max_switches,
            });
        }
        if t - t_seg <= 4.0 * f64::EPSILON * t.abs().max(1.0) {
            same_time += 1;
            same_modes.push(mode);
            if same_time > MAX_SAME_TIME_SWITCHES {
                same_modes.push(next);
                return Err(StickSlipError::Zeno {
                    t,
                    y,
                    modes: same_modes,
                });
            }
        } else {
            same_time = 0;
            same_modes.clear();
        }
        mode = next;
    }
    let switches = modes.len().saturating_sub(1) as u64;
    Ok(StickSlipSolution {
        t: Vec::new(),
        y: Vec::new(),
        events: records,
        modes,
        t_final: t,
        y_final: y,
        end,
        stats,
        switches,
        segments,
    })
}

/// Append `[t0, t1]` in `mode`, merging with the previous interval when the mode is the same.
fn push_interval(modes: &mut Vec<ModeInterval>, t0: f64, t1: f64, mode: Mode) {
    if let Some(last) = modes.last_mut() {
        if last.mode == mode {
            last.t_end = t1;
            return;
        }
    }
    modes.push(ModeInterval {
        t_start: t0,
        t_end: t1,
        mode,
    });
}

/// The normal force `F_n` at `(t, y)` in `mode` (in stick: the constraint force with the
/// friction the constraint needs).
pub fn normal_force<M: StickSlipModel + ?Sized>(model: &M, mode: Mode, t: f64, y: &[f64]) -> f64 {
    let n = model.dim();
    let mut dy = [0.0; MAX_DIM];
    match mode {
        Mode::Free => model.rhs_mu(t, y, 0.0, &mut dy[..n]),
        Mode::SlipPositive => model.rhs_mu(t, y, slip_mu(model, 1.0, y), &mut dy[..n]),
        Mode::SlipNegative => model.rhs_mu(t, y, slip_mu(model, -1.0, y), &mut dy[..n]),
        Mode::Stick => model.stick_friction(t, y).1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Params;

    /// The rigid model's stick friction (linear solve) equals the root of the one-sided
    /// rates (rational in mu), and the stick right-hand side keeps v_rel' = 0.
    #[test]
    fn rigid_stick_friction_holds_the_constraint() {
        let mut p = Params::default().with_mu_o(0.3);
        p.omega = 0.66;
        let m = RigidContactModel::new(p).unwrap();
        let mut y = [0.3, -0.05, 0.0, 0.02];
        y[2] = m.rolling_velocity(&y);
        assert!(m.v_rel(&y).abs() < 1e-14);
        let (mu, f_n) = m.stick_friction(0.7, &y);
        let rate = v_rel_rate(&m, 0.7, &y, mu);
        assert!(rate.abs() < 1e-12, "rate {rate}");
        let (f_n2, _, _) = m.solve(0.7, &y, mu);
        assert!((f_n - f_n2).abs() < 1e-12 * f_n.abs().max(1.0));
        // Default (affine) formula is wrong for the rigid model only by its nonlinearity:
        // check the override against bisection of the rate instead.
        let (mut lo, mut hi) = (-5.0, 5.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if v_rel_rate(&m, 0.7, &y, mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        assert!((0.5 * (lo + hi) - mu).abs() < 1e-12, "{lo} vs {mu}");
    }

    #[test]
    fn full_stick_friction_holds_the_constraint() {
        let mut p = Params::default();
        p.friction.sign = crate::SignModel::Exact;
        let m = FullModel::new(p).unwrap();
        let mut y = [1.03, 0.1, 0.01, 0.5, -19.0, 0.0];
        y[5] = m.rolling_velocity(&y);
        assert!(m.v_rel(&y).abs() < 1e-13);
        let (mu, _) = m.stick_friction(0.3, &y);
        assert!(v_rel_rate(&m, 0.3, &y, mu).abs() < 1e-9);
        let sys = ModeSystem::new(&m, Mode::Stick);
        let mut z = [0.0; 5];
        reduce(5, &y, &mut z);
        let mut dz = [0.0; 5];
        sys.rhs(0.3, &z, &mut dz);
        let mut f = [0.0; 6];
        m.rhs_mu(0.3, &y, mu, &mut f);
        assert_eq!(&dz[..], &[f[0], f[1], f[2], f[3], f[4]][..]);
    }

    /// The full model's one-pass mode fields ([`StickSlipModel::mode_field`]): not extended,
    /// the reference field (`rhs_mu`, and `stick_friction` first in stick) to rounding, in
    /// and out of contact, and the same `(mu, F_n)`; extended, the same on each mode's own
    /// side of `rho = 1`, and past it the analytic continuation of the mode's field: the
    /// quadratic extrapolation of the reference field from three points on the mode's side
    /// (`rho = 1 +- h, 2h, 3h` along the ray of `(x, y)`) to `rho = 1 -+ h` and to `rho = 1`,
    /// which the switched reference field misses by the kink (`F_n = kappa h = 1` at
    /// `h = 1e-4`).
    #[test]
    fn full_mode_fields_fuse_and_extend_the_reference() {
        let m = FullModel::new(Params::default()).unwrap();
        let base = [0.6, -0.8, 0.02, 3.0, 1.5, -0.4];
        let at = |c: f64, mode: Mode| -> Vec<f64> {
            let mut z = base.to_vec();
            z[0] *= c;
            z[1] *= c;
            if mode == Mode::Stick {
                z.remove(5);
            }
            z
        };
        let field = |mode: Mode, z: &[f64], f: ModeFields| -> (Vec<f64>, f64, f64) {
            let mut dz = vec![0.0; z.len()];
            let (mu, f_n) = match f {
                ModeFields::Reference => reference_field(&m, 0.7, z, mode, &mut dz),
                ModeFields::Fused => m.mode_field(0.7, z, mode, false, &mut dz),
                ModeFields::Extended => m.mode_field(0.7, z, mode, true, &mut dz),
            };
            (dz, mu, f_n)
        };
        let dist = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .map(|(u, v)| (u - v).abs() / (1.0 + u.abs().max(v.abs())))
                .fold(0.0, f64::max)
        };
        let modes = [
            Mode::Free,
            Mode::SlipPositive,
            Mode::SlipNegative,
            Mode::Stick,
        ];
        // Fused = Reference at rho = 1.03, 0.97 and exactly 1; Extended too on each mode's
        // own side.
        for mode in modes {
            for c in [1.03, 0.97, 1.0] {
                let z = at(c, mode);
                let (fr, mur, fnr) = field(mode, &z, ModeFields::Reference);
                let (ff, muf, fnf) = field(mode, &z, ModeFields::Fused);
                assert!(dist(&fr, &ff) < 1e-13, "{mode:?} rho {c}: {fr:?} {ff:?}");
                assert!(
                    (fnr - fnf).abs() < 1e-10,
                    "{mode:?} rho {c}: F_n {fnr} {fnf}"
                );
                assert!(
                    mur == muf || (mur - muf).abs() < 1e-12 * (1.0 + mur.abs()),
                    "{mode:?} rho {c}: mu {mur} {muf}"
                );
                let own_side = if mode == Mode::Free {
                    c <= 1.0
                } else {
                    c > 1.0
                };
                if own_side {
                    let (fe, _, _) = field(mode, &z, ModeFields::Extended);
                    assert!(dist(&fr, &fe) < 1e-13, "{mode:?} rho {c} extended");
                }
            }
        }
        // The one-pass stick_friction is the default's -a/b (two rhs_mu and the gradient).
        for c in [1.03, 1.0005] {
            let mut y = at(c, Mode::Free);
            y[5] = m.rolling_velocity(&y);
            let (mut f0, mut f1, mut g) = ([0.0; 6], [0.0; 6], [0.0; 6]);
            let f_n = m.rhs_mu(0.7, &y, 0.0, &mut f0);
            m.rhs_mu(0.7, &y, 1.0, &mut f1);
            m.grad_v_rel(&y, &mut g);
            let a = dot(&g, &f0);
            let mu = -a / (dot(&g, &f1) - a);
            let (mu_n, f_n2) = m.stick_friction(0.7, &y);
            assert!(
                (mu - mu_n).abs() < 1e-11 * (1.0 + mu.abs()),
                "rho {c}: {mu} {mu_n}"
            );
            assert!((f_n - f_n2).abs() < 1e-12 * (1.0 + f_n.abs()));
        }
        // Past the surface (and on it): the continuation, not the switch.
        let h = 1e-4;
        for mode in modes {
            let side = if mode == Mode::Free { -1.0 } else { 1.0 };
            let r = |k: f64| field(mode, &at(1.0 + side * k * h, mode), ModeFields::Reference).0;
            let (f1, f2, f3) = (r(1.0), r(2.0), r(3.0));
            // Lagrange weights of the nodes 1, 2, 3 at -1 and at 0.
            let lagrange = |w: [f64; 3]| -> Vec<f64> {
                (0..f1.len())
                    .map(|i| w[0] * f1[i] + w[1] * f2[i] + w[2] * f3[i])
                    .collect()
            };
            let past = at(1.0 - side * h, mode);
            let (fe, _, _) = field(mode, &past, ModeFields::Extended);
            let (fr, _, _) = field(mode, &past, ModeFields::Reference);
            // Error 4 h^3 |f'''| with f''' of the size of kappa: 4e-8.
            let want = lagrange([6.0, -8.0, 3.0]);
            assert!(dist(&fe, &want) < 1e-6, "{mode:?}: {fe:?} vs {want:?}");
            assert!(dist(&fr, &want) > 1e-3, "{mode:?}: the switch is seen");
            let (fs, _, _) = field(mode, &at(1.0, mode), ModeFields::Extended);
            let want = lagrange([3.0, -3.0, 1.0]);
            assert!(
                dist(&fs, &want) < 1e-6,
                "{mode:?} on rho = 1: {fs:?} vs {want:?}"
            );
        }
    }
}
