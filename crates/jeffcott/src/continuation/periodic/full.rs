//! Cycles of the full model (the compliant stator) by shooting in the rotating frame
//! ([`super::full_field`]), with their Floquet multipliers: the compliant counterpart of
//! [`super::rigid`], and the one that goes on past grazing.
//!
//! # The orbit, segment by segment
//!
//! An orbit is integrated mode by mode (contact, free flight), each segment ended at the
//! located crossing of `rho = 1` (past a band of 16 ulps, [`ROUNDING_BAND`]) by the shared
//! event driver (which also finds a brief lift-off or touch inside one step, [`crate::ode`]).
//! The field is continuous there (`F_n = kappa (rho - 1) = 0` on both sides), so the
//! saltation matrix
//! `I + (f+ - f-) grad h^T / (grad h . f-)` of a lift-off or a touch-down is the identity
//! and the monodromy is the product of the segments' variational flows (DOP853 on the 6 +
//! 36 states, the Jacobians exact from duals). The shooting map stays `C^1` through
//! grazing (not `C^2`: its derivative changes like `kappa` times the square root of the
//! lift-off's depth, so Newton's basin shrinks there), so a branch passes it: past it the
//! cycle leaves the stator for part of each period (a partial rub), which the rigid model
//! cannot describe (its branches end at `GR`). `GR` itself is located on the contact-only
//! orbits ([`FullCycles::extend_contact`]), where the shooting map is smooth.
//!
//! A slip reversal in contact (`v_rel` through 0, where the friction force jumps and stick
//! may follow) is not continued: the integration fails there with its time, and the
//! branch ends. The forward whirl slips at `v_rel = Omega (R/delta + 1)`.
//!
//! # Unknowns and phase condition
//!
//! `u = (z0, T)` with `z0` in the rotating frame, and `s(z0) = u v' - v u' = 0`: the start
//! is an extremum of the whirl angle in the rotating frame, `gamma - Omega tau` (the rigid
//! model's `gamma' = Omega`). The equilibrium lies on the section, as in the rigid model.
//!
//! # What a cycle reports ([`CycleInfo`])
//!
//! `f_n_min` is `kappa (rho_min - 1)`, the smallest normal force while the orbit stays in
//! contact and its continuation below zero past grazing (the depth of the lift-off in
//! force units, a smooth test function through `GR`); `amplitude_gamma` half the range of
//! the whirl angle in the rotating frame; `amplitude_theta` half the range of the twist;
//! `switches` the lift-offs and touch-downs per period (0 in full contact);
//! `contact_fraction` the time in contact over the period (1 in full contact). The
//! multipliers are deflated ([`super::floquet::floquet_deflated`]): a non-trivial one next
//! to 1 (a nearly neutral cycle family) is resolved.
//!
//! # The stator contact mode's Hopf point
//!
//! Its cycles are nearly linear until they graze (their parameter constant to its
//! resolution), so their branch starts through grazing ([`start_through_grazing`]): cycles
//! at fixed amplitude up to past `GR`, then the engine. Where a cycle's start nears the
//! rotating frame's origin ([`START_NEAR_ORIGIN`]: the whirl angle's phase condition
//! degenerates there) the branch is restarted at the cycle's largest radius with a
//! radius-extremum phase condition ([`rephase`], [`FullPhase`]).
//!
//! # Grazings of the other radius extrema
//!
//! A partial-rub cycle's other maxima and minima of the radius reach `rho = 1` too (a
//! brief contact or a brief free flight appears or vanishes); the branch locates each and
//! goes on across it ([`super::full_grazing`], `continue_full`).

use super::branch::CycleSystem;
use super::floquet::floquet_deflated;
use super::full_field::{angular_rate, radial_rate, radius, FullField};
use super::hopf::complex_eigenvector;
use super::orbit::OrbitOptions;
use super::rigid::{CycleInfo, CycleParam};
use super::shooting::{FlowMap, PeriodicFlow};
use super::variational::{augmented_start, SmoothField};
use crate::continuation::equilibria::{equilibrium_branch, EqModel, EqParam};
use crate::continuation::{ContinuationError, Settings};
use crate::ode::{
    dop853::Dop853, integrate, Direction, Event, EventAction, OdeSystem, OutputTimes, Termination,
};
use crate::params::Params;
use crate::stability::{eigenvalues, solve_dense};

/// Half the width of the band around `rho = 1` that a crossing must pass: a lift-off is
/// `rho - 1` falling below `-ROUNDING_BAND`, a touch-down rising above `+ROUNDING_BAND`
/// (16 ulps of `rho = 1`). Without it a grazing orbit (its located `GR`: `rho_min - 1` of
/// `-8e-16`) read the rounding of `rho - 1` inside its dip as a chain of crossings (more
/// than 1000 within `1e-8` of time), or, starting its free flight at `rho - 1 = 0`, missed
/// the touch-down and flew through the stator. A dip inside the band is a touch; the contact
/// force over it is below `kappa ROUNDING_BAND` (`4e-11` at `kappa = 1e4`).
pub const ROUNDING_BAND: f64 = 16.0 * f64::EPSILON;

/// The smallest radius of a cycle's start `z0` that the shooting accepts. The phase
/// condition, an extremum of the whirl angle (`u v' - v u' = 0`), holds trivially at the
/// rotating frame's origin, and its rate along the orbit vanishes there, so where a large
/// partial-rub cycle's free flight passes the origin the start slides onto it and the
/// branch turns (a false `LPC` with `z0` at `7e-11` from the origin: the stator contact
/// mode's branch at `mu_o = 0.1`, `Omega = 1.73899`), then retraces the same cycles from the
/// whirl angle's other extremum. An orbit from a start inside this radius fails with the
/// reason, so the piece ends there, and the branch goes on from the same
/// cycle started at its largest radius ([`rephase`]).
pub const START_NEAR_ORIGIN: f64 = 0.1;

/// Crossings of `rho = 1` at (nearly) the same time before the orbit is declared a Zeno
/// point.
const MAX_SAME_TIME: usize = 16;

/// The end of a full-model orbit integration.
#[derive(Clone, Debug, PartialEq)]
pub struct FullOrbitEnd {
    /// `z(t1)`.
    pub z: [f64; 6],
    /// `dz(t1)/dz0`, row-major `6 x 6`, when asked for.
    pub phi: Option<[f64; 36]>,
    /// The field at `z(t1)`.
    pub f: [f64; 6],
    /// In contact at the start.
    pub contact_start: bool,
    /// The times of the crossings of `rho = 1` (lift-offs and touch-downs), in order.
    pub crossings: Vec<f64>,
    /// Time spent in contact.
    pub time_in_contact: f64,
    /// Smallest and largest radius (located extrema and the ends).
    pub rho: (f64, f64),
    /// Smallest and largest whirl angle in the rotating frame, from the start's.
    pub angle: (f64, f64),
    /// Smallest and largest twist.
    pub theta: (f64, f64),
    /// The extrema of the whirl angle in the rotating frame inside the span (the zeros of
    /// `u v' - v u'`, where [`FullPhase::AngleExtremum`] holds): `(t, z(t))`.
    pub angle_extrema: Vec<(f64, [f64; 6])>,
    /// The extrema of the radius inside the span (the zeros of `u u' + v v'`, where
    /// [`FullPhase::RadiusExtremum`] holds): `(t, z(t))`.
    pub radius_extrema: Vec<(f64, [f64; 6])>,
    /// DOP853 steps over all segments.
    pub steps: u64,
}

impl FullOrbitEnd {
    /// The radius extrema of a cycle of period `t` but for those within `1e-3 T` of the
    /// period's ends (they come and go across its start).
    pub fn interior_radius_extrema(&self, t: f64) -> impl Iterator<Item = &(f64, [f64; 6])> {
        self.radius_extrema
            .iter()
            .filter(move |(s, _)| *s > 1e-3 * t && *s < (1.0 - 1e-3) * t)
    }
}

/// One mode's field with its Jacobian, for the variational equations.
struct ModeField<'a> {
    field: &'a FullField,
    contact: bool,
}

impl SmoothField for ModeField<'_> {
    fn dim(&self) -> usize {
        6
    }
    #[inline]
    fn eval(&self, _t: f64, z: &[f64], f: &mut [f64], jac: &mut [f64]) {
        self.field.jacobian(self.contact, z, f, jac);
    }
}

impl OdeSystem for ModeField<'_> {
    fn dim(&self) -> usize {
        6
    }
    #[inline]
    fn rhs(&self, _t: f64, z: &[f64], dz: &mut [f64]) {
        dz.copy_from_slice(&self.field.value(self.contact, z).0);
    }
}

/// Running extrema of an orbit.
struct Ranges {
    rho: (f64, f64),
    angle: (f64, f64),
    theta: (f64, f64),
    angle0: f64,
}

impl Ranges {
    fn new(z0: &[f64]) -> Self {
        let mut r = Ranges {
            rho: (f64::INFINITY, f64::NEG_INFINITY),
            angle: (f64::INFINITY, f64::NEG_INFINITY),
            theta: (f64::INFINITY, f64::NEG_INFINITY),
            angle0: z0[1].atan2(z0[0]),
        };
        r.see(z0);
        r
    }
    fn see(&mut self, z: &[f64]) {
        let rho = radius(z);
        let a = wrap(z[1].atan2(z[0]) - self.angle0);
        self.rho = (self.rho.0.min(rho), self.rho.1.max(rho));
        self.angle = (self.angle.0.min(a), self.angle.1.max(a));
        self.theta = (self.theta.0.min(z[2]), self.theta.1.max(z[2]));
    }
}

fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    a - t * (a / t).round()
}

/// Integrate the full model in the rotating frame from `z0` over `[0, t1]`, with the
/// derivative `dz(t1)/dz0` if `variational`. Fails (with the reason and the time) on a
/// solver failure, a slip reversal in contact, a Zeno point, or more than
/// `opts.max_switches` crossings of `rho = 1`.
pub fn integrate_full_orbit(
    field: &FullField,
    z0: &[f64; 6],
    t1: f64,
    variational: bool,
    opts: &OrbitOptions,
) -> Result<FullOrbitEnd, String> {
    integrate_full_orbit_in(field, z0, t1, variational, false, opts)
}

/// [`integrate_full_orbit`], or with `extend_contact` the contact field throughout, also
/// where `rho < 1` (`F_n = kappa (rho - 1) < 0`, an adhesive stator: no crossing of
/// `rho = 1` ends a segment). That orbit is the physical one as long as it stays in
/// contact, and it touches `rho = 1` from inside exactly where the physical one grazes:
/// [`FullCycles::extend_contact`] locates `GR` on it.
pub fn integrate_full_orbit_in(
    field: &FullField,
    z0: &[f64; 6],
    t1: f64,
    variational: bool,
    extend_contact: bool,
    opts: &OrbitOptions,
) -> Result<FullOrbitEnd, String> {
    super::orbit::check_time(t1, opts)?;
    let rho0 = radius(z0);
    let contact_start = extend_contact || rho0 > 1.0 || (rho0 == 1.0 && radial_rate(z0) > 0.0);
    let mut x = if variational {
        augmented_start(z0)
    } else {
        z0.to_vec()
    };
    let (mut t, mut contact, mut steps, mut same_time) = (0.0, contact_start, 0u64, 0usize);
    let (mut crossings, mut time_in_contact) = (Vec::new(), 0.0);
    let mut ranges = Ranges::new(z0);
    let (mut angle_extrema, mut radius_extrema) = (Vec::new(), Vec::new());
    loop {
        let c = contact;
        if c && field.v_rel(&x[..6]) <= 0.0 {
            return Err(format!(
                "v_rel <= 0 in contact at tau = {t:.9e}: the full model's cycles are continued in slip only"
            ));
        }
        let events = [
            Event::new(
                "contact",
                if c {
                    Direction::Falling
                } else {
                    Direction::Rising
                },
                move |_, x: &[f64]| {
                    if extend_contact {
                        1.0
                    } else if c {
                        radius(x) - 1.0 + ROUNDING_BAND
                    } else {
                        radius(x) - 1.0 - ROUNDING_BAND
                    }
                },
            )
            .with_action(EventAction::Stop),
            Event::new("slip-reversal", Direction::Falling, move |_, x: &[f64]| {
                if c {
                    field.v_rel(x)
                } else {
                    1.0
                }
            })
            .with_action(EventAction::Stop),
            Event::new("rho-extremum", Direction::Either, |_, x: &[f64]| {
                radial_rate(x)
            }),
            Event::new("angle-extremum", Direction::Either, |_, x: &[f64]| {
                angular_rate(x)
            }),
            Event::new("theta-extremum", Direction::Either, |_, x: &[f64]| x[5]),
        ];
        let sys = ModeField { field, contact: c };
        let res = if variational {
            integrate(
                &mut Dop853::new(),
                &super::variational::Augmented { field: &sys },
                t,
                &x,
                t1,
                &opts.ode,
                &OutputTimes::None,
                &events,
            )
        } else {
            integrate(
                &mut Dop853::new(),
                &sys,
                t,
                &x,
                t1,
                &opts.ode,
                &OutputTimes::None,
                &events,
            )
        };
        let mode = if c { "contact" } else { "free flight" };
        let sol = res.map_err(|e| format!("orbit integration in {mode} failed: {e}"))?;
        steps += sol.stats.steps;
        if steps > opts.max_total_steps {
            return Err(format!(
                "more than max_total_steps = {} DOP853 steps by tau = {:.9e}",
                opts.max_total_steps, sol.t_final
            ));
        }
        for ev in sol.events.iter().filter(|e| e.index >= 2) {
            ranges.see(&ev.y[..6]);
            let mut z = [0.0; 6];
            z.copy_from_slice(&ev.y[..6]);
            match ev.index {
                2 => radius_extrema.push((ev.t, z)),
                3 => angle_extrema.push((ev.t, z)),
                _ => {}
            }
        }
        x = sol.y_final;
        ranges.see(&x[..6]);
        if c {
            time_in_contact += sol.t_final - t;
        }
        match sol.termination {
            Termination::Completed => break,
            Termination::Event(1) => {
                return Err(format!(
                    "slip reversal (v_rel = 0) in contact at tau = {:.9e}: the full model's cycles are continued in slip only",
                    sol.t_final
                ))
            }
            _ => {}
        }
        same_time = if sol.t_final - t <= 1e-12 * sol.t_final.abs().max(1.0) {
            same_time + 1
        } else {
            0
        };
        if same_time > MAX_SAME_TIME {
            return Err(format!(
                "Zeno point: repeated crossings of rho = 1 at tau = {:.9e}",
                sol.t_final
            ));
        }
        t = sol.t_final;
        crossings.push(t);
        if crossings.len() > opts.max_switches {
            return Err(format!(
                "more than {} crossings of rho = 1 by tau = {t:.9e}",
                opts.max_switches
            ));
        }
        // The field is continuous across rho = 1: the saltation matrix is the identity.
        contact = !c;
    }
    let mut z = [0.0; 6];
    z.copy_from_slice(&x[..6]);
    let phi = variational.then(|| {
        let mut p = [0.0; 36];
        p.copy_from_slice(&x[6..42]);
        p
    });
    Ok(FullOrbitEnd {
        z,
        phi,
        f: field.value(contact, &z).0,
        contact_start,
        crossings,
        time_in_contact,
        rho: ranges.rho,
        angle: ranges.angle,
        theta: ranges.theta,
        angle_extrema,
        radius_extrema,
        steps,
    })
}

/// The full model's cycles in one parameter.
#[derive(Clone, Debug)]
pub struct FullCycles {
    /// The other parameters (`kappa` among them).
    pub base: Params,
    /// Which one varies.
    pub param: CycleParam,
    /// Orbit integration settings.
    pub opts: OrbitOptions,
    /// Whether the orbits keep the contact field where `rho < 1`
    /// ([`integrate_full_orbit_in`]). `false` for the physical cycles; `true` only in the
    /// system that locates grazing ([`CycleSystem::grazing_locator`]): across `GR` the
    /// physical shooting map is only `C^1` (its derivative changes like `kappa` times the
    /// square root of the lift-off's depth, so Newton's basin shrinks and a trial's iterate
    /// strayed into `v_rel <= 0`), while the contact-only map is smooth, and its orbit with
    /// `rho_min = 1` is the physical grazing orbit.
    pub extend_contact: bool,
    /// The phase condition on the start `z0`.
    pub phase: FullPhase,
}

/// The phase condition of a full-model cycle's start `z0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FullPhase {
    /// An extremum of the whirl angle in the rotating frame, `u v' - v u' = 0` (the rigid
    /// model's `gamma' = Omega`; the equilibrium lies on it, which the Hopf start uses).
    AngleExtremum,
    /// An extremum of the radius, `u u' + v v' = 0`: for a cycle whose free flight passes
    /// near the origin, where the whirl angle's extrema both lie (a branch restarted by
    /// [`rephase`] at its largest radius).
    RadiusExtremum,
}

impl FullCycles {
    /// The physical cycles in `param` (the others `base`), with the default orbit settings.
    pub fn new(base: Params, param: CycleParam) -> Self {
        FullCycles {
            base,
            param,
            opts: OrbitOptions::default(),
            extend_contact: false,
            phase: FullPhase::AngleExtremum,
        }
    }

    /// The mode fields at parameter value `p`.
    pub fn field(&self, p: f64) -> Result<FullField, ContinuationError> {
        FullField::new(self.param.set(&self.base, p))
            .map_err(|e| ContinuationError::Domain(e.to_string()))
    }

    /// One period from `z0` (with the monodromy if `variational`); variational orbits are
    /// memoised per thread like the rigid model's ([`memo`]).
    pub fn orbit(
        &self,
        p: f64,
        z0: &[f64],
        t: f64,
        variational: bool,
    ) -> Result<FullOrbitEnd, ContinuationError> {
        let mut z = [0.0; 6];
        z.copy_from_slice(&z0[..6]);
        if radius(&z) < START_NEAR_ORIGIN {
            return Err(ContinuationError::Domain(format!(
                "the cycle's start is {:.3} {NEAR_ORIGIN} (below {START_NEAR_ORIGIN}), where the phase condition degenerates",
                radius(&z)
            )));
        }
        let key = variational.then(|| {
            memo::Key::new(self.base, self.param, p, &z, t, &self.opts)
                .with_variant(self.extend_contact as u64)
        });
        if let Some(end) = key.as_ref().and_then(memo::get) {
            return Ok(end);
        }
        let field = self.field(p)?;
        let end =
            integrate_full_orbit_in(&field, &z, t, variational, self.extend_contact, &self.opts)
                .map_err(ContinuationError::Solver)?;
        if let Some(k) = key {
            memo::put(k, &end);
        }
        Ok(end)
    }
}

/// A per-thread memo of the last variational orbits, keyed by every input bit for bit (as
/// [`super::rigid::memo`]).
pub mod memo {
    use super::super::memo::{Memo, OrbitKey};
    use super::FullOrbitEnd;
    use std::cell::RefCell;

    /// The inputs of one orbit integration.
    pub type Key = OrbitKey<16>;

    thread_local! {
        static MEMO: RefCell<Memo<Key, FullOrbitEnd>> = const { RefCell::new(Memo::new(256)) };
    }

    /// The stored orbit for `key`, if any.
    pub fn get(key: &Key) -> Option<FullOrbitEnd> {
        MEMO.with(|m| m.borrow().get(key))
    }

    /// Store `end` under `key` (the oldest entry goes when the memo is full).
    pub fn put(key: Key, end: &FullOrbitEnd) {
        MEMO.with(|m| m.borrow_mut().put(key, end))
    }
}

impl PeriodicFlow for FullCycles {
    fn dim(&self) -> usize {
        6
    }
    fn flow(
        &self,
        p: f64,
        z0: &[f64],
        t: f64,
        variational: bool,
    ) -> Result<FlowMap, ContinuationError> {
        let end = self.orbit(p, z0, t, variational)?;
        Ok(FlowMap {
            z: end.z.to_vec(),
            phi: end.phi.map(|m| m.to_vec()),
            f_end: end.f.to_vec(),
        })
    }
    fn phase(&self, _p: f64, z: &[f64]) -> (f64, Vec<f64>) {
        match self.phase {
            FullPhase::AngleExtremum => (angular_rate(z), vec![z[4], -z[3], 0.0, -z[1], z[0], 0.0]),
            FullPhase::RadiusExtremum => (radial_rate(z), vec![z[3], z[4], 0.0, z[0], z[1], 0.0]),
        }
    }
    /// No: Newton. Broyden's iterates, from the Jacobian of the previous point, left the
    /// domain in a located trial (the Fig. 7 branch at `kappa = 1e4`, `mu_o = 0.1`: an
    /// iterate slipped backwards, `v_rel = 0` at `tau = 7e-3`, so its `PD` stayed
    /// unlocated); Newton located it in 3 iterations per trial, at about 4 times the cost.
    fn quasi_newton(&self) -> bool {
        false
    }
}

/// The numbers of the cycle of period `period` whose variational orbit is `end`
/// (module doc).
pub fn full_cycle_info_of(end: &FullOrbitEnd, period: f64, kappa: f64) -> CycleInfo {
    let m = end.phi.expect("variational run has a monodromy");
    CycleInfo {
        period,
        f_n_min: kappa * (end.rho.0 - 1.0),
        amplitude_gamma: 0.5 * (end.angle.1 - end.angle.0),
        amplitude_theta: 0.5 * (end.theta.1 - end.theta.0),
        floquet: floquet_deflated(&m, 6, &end.f),
        switches: end.crossings.len(),
        contact_fraction: end.time_in_contact / period,
    }
}

impl CycleSystem for FullCycles {
    fn info(&self, u: &[f64], p: f64) -> Result<CycleInfo, ContinuationError> {
        let end = self.orbit(p, &u[..6], u[6], true)?;
        Ok(full_cycle_info_of(&end, u[6], self.base.kappa))
    }
    fn params_at(&self, p: f64) -> Params {
        self.param.set(&self.base, p)
    }
    fn hopf_near(&self, p: f64, reach: f64) -> Option<(f64, f64)> {
        nearest_full_hopf(self, p, reach).map(|h| (h.p, h.frequency))
    }
    fn grazing_locator(&self) -> Option<Self> {
        Some(FullCycles {
            extend_contact: true,
            ..self.clone()
        })
    }
}

/// A Hopf point of the full model's forward whirl.
#[derive(Clone, Debug, PartialEq)]
pub struct FullHopf {
    /// Parameter value.
    pub p: f64,
    /// The compliant whirl there (rotating frame).
    pub z_eq: [f64; 6],
    /// Frequency `w` of the critical pair.
    pub frequency: f64,
    /// Critical eigenvector, real part (phased so that `t = 0` is on the section to first
    /// order: `s(z_e + eps Re v) = O(eps^2)`).
    pub v_re: [f64; 6],
    /// Imaginary part.
    pub v_im: [f64; 6],
}

/// The Hopf points of the full model's forward whirl (the primary root of Eq. 30, polished
/// in contact) in the parameter interval from `from` to `to`: the `HB` points of its
/// equilibrium branch ([`equilibrium_branch`], the full model), in the branch's order.
pub fn full_hopf_points(
    sys: &FullCycles,
    from: f64,
    to: f64,
) -> Result<Vec<FullHopf>, ContinuationError> {
    let param = match sys.param {
        CycleParam::Omega => EqParam::Omega,
        CycleParam::MuO => EqParam::MuO,
    };
    let mut base = sys.base;
    base.friction.sign = crate::SignModel::Exact;
    let b = equilibrium_branch(base, EqModel::Full, param, from, to, &Settings::default())?;
    let mut out = Vec::new();
    for s in b.specials.iter().filter(|s| s.label == "HB" && s.located) {
        let pt = &b.points[s.index];
        let p = match sys.param {
            CycleParam::Omega => pt.omega,
            CycleParam::MuO => pt.mu_o,
        };
        if let Some(h) = full_hopf_at(sys, p, &pt.z) {
            out.push(h);
        }
    }
    Ok(out)
}

/// The Hopf point nearest `v` within `reach`: the full model's equilibrium branch
/// continued from `v` both ways.
pub fn nearest_full_hopf(sys: &FullCycles, v: f64, reach: f64) -> Option<FullHopf> {
    let mut all = Vec::new();
    for to in [v + reach, v - reach] {
        if let Ok(h) = full_hopf_points(sys, v, to) {
            all.extend(h);
        }
    }
    all.into_iter()
        .min_by(|a, b| (a.p - v).abs().total_cmp(&(b.p - v).abs()))
}

/// The whirl `z` at the Hopf point `p` polished on the contact field, its critical pair and
/// eigenvector, phased onto the section.
fn full_hopf_at(sys: &FullCycles, p: f64, z: &[f64]) -> Option<FullHopf> {
    let field = sys.field(p).ok()?;
    let mut z_eq = [0.0; 6];
    z_eq.copy_from_slice(z);
    let (mut f, mut jac) = ([0.0; 6], [0.0; 36]);
    for _ in 0..20 {
        field.jacobian(true, &z_eq, &mut f, &mut jac);
        let neg: Vec<f64> = f.iter().map(|x| -x).collect();
        let dz = solve_dense(&jac, &neg, 6)?;
        (0..6).for_each(|i| z_eq[i] += dz[i]);
        if dz.iter().map(|x| x.abs()).fold(0.0, f64::max) < 1e-15 {
            break;
        }
    }
    field.jacobian(true, &z_eq, &mut f, &mut jac);
    let eig = eigenvalues(&jac, 6);
    let k = (0..6)
        .filter(|&i| eig.im[i] > 0.0)
        .min_by(|&i, &j| eig.re[i].abs().total_cmp(&eig.re[j].abs()))?;
    let w = eig.im[k];
    let (a, b) = complex_eigenvector(&jac, 6, w)?;
    // s(z_e + eps Re(v e^{i phi})) = eps Re(e^{i phi} c) + O(eps^2) with
    // c = u_e v_4 - v_e v_3: rotate c onto the imaginary axis.
    let (cr, ci) = (
        z_eq[0] * a[4] - z_eq[1] * a[3],
        z_eq[0] * b[4] - z_eq[1] * b[3],
    );
    let m = cr.hypot(ci);
    if m == 0.0 {
        return None;
    }
    let (er, ei) = (ci / m, cr / m); // e^{i phi} = i |c| / c
    let mut v_re = [0.0; 6];
    let mut v_im = [0.0; 6];
    for i in 0..6 {
        v_re[i] = a[i] * er - b[i] * ei;
        v_im[i] = a[i] * ei + b[i] * er;
    }
    Some(FullHopf {
        p,
        z_eq,
        frequency: w,
        v_re,
        v_im,
    })
}

/// The default amplitude of a first full-model cycle: small against the contact depth,
/// `0.25 (rho_e - 1)` in the radial direction, and at most 0.02.
pub fn full_hopf_amplitude(h: &FullHopf) -> f64 {
    let (depth, radial) = contact_depth(h);
    (0.25 * depth / radial).min(0.02)
}

/// The start of the full-model cycle branch born at `h`: the cycles of amplitude `eps / 2`
/// and `eps` along `Re v` (`<e, z0 - z_e> = eps`, `e = Re v / |Re v|^2`, in `(z0, T, p)`),
/// the second with the secant tangent.
pub fn start_at_full_hopf(
    sys: &FullCycles,
    h: &FullHopf,
    eps: f64,
) -> Result<crate::continuation::Start, ContinuationError> {
    let prob = super::shooting::Shooting(sys.clone());
    let e2: f64 = h.v_re.iter().map(|x| x * x).sum();
    let e: Vec<f64> = h.v_re.iter().map(|x| x / e2).collect();
    let solve = |eps: f64| {
        let mut x: Vec<f64> = (0..6).map(|i| h.z_eq[i] + eps * h.v_re[i]).collect();
        x.push(std::f64::consts::TAU / h.frequency);
        super::branch::amplitude_solve(&prob, &x, h.p, &h.z_eq, &e, eps, 1e-11)
    };
    let (u1, p1) = solve(0.5 * eps)?;
    let (u2, p2) = solve(eps)?;
    Ok(super::branch::secant_start(&u1, p1, u2, p2))
}

/// The Newton step test of a branch started through grazing ([`start_through_grazing`]):
/// its parameter is resolved only to about the residual's rounding over `dF/dp`. At the
/// stator contact mode's Hopf point (`kappa = 1e4`, `mu_o = 0.1`, `Omega = 1.0078`) the
/// parameter's last Newton steps scatter by 1e-9 to 4e-8 with the residual at 1e-13
/// whatever the orbit's tolerance (rtol 1e-11 and 1e-13 alike), so the engine's default
/// 1e-10 is never met and its steps shrink to `ds_min`. The residual test (`newton_tol`)
/// is kept: every cycle closes as tightly as elsewhere.
pub const GRAZING_START_STEP_TOL: f64 = 1e-8;

/// Amplitudes, as fractions of the linear grazing amplitude, of the family's cycles before
/// grazing ([`start_through_grazing`]).
pub const BEFORE_GRAZING: [f64; 4] = [0.25, 0.5, 0.75, 0.9];

/// Largest amplitude step of the family past grazing, relative to the grazing amplitude
/// (halved where Newton fails, down to [`PAST_GRAZING_MIN_STEP`]).
pub const PAST_GRAZING_STEP: f64 = 0.02;

/// Smallest amplitude step past grazing.
pub const PAST_GRAZING_MIN_STEP: f64 = 1e-4;

/// How far past grazing, in grazing amplitudes, the family is followed for the parameter
/// to move.
pub const PAST_GRAZING_REACH: f64 = 3.0;

/// One cycle of a nearly linear Hopf family at fixed amplitude ([`start_through_grazing`]).
#[derive(Clone, Debug)]
pub struct FamilyCycle {
    /// `(z0, T)`.
    pub u: Vec<f64>,
    /// Parameter value.
    pub p: f64,
    /// The amplitude `<e, z0 - z_e>`.
    pub eps: f64,
    /// The physical cycle's numbers ([`CycleSystem::info`]).
    pub info: CycleInfo,
}

/// The head of a branch started through grazing: the cycles at fixed amplitude `eps` along
/// `Re v`, in order of amplitude, and the engine's start.
#[derive(Clone, Debug)]
pub struct GrazingStart {
    /// The cycles; the last is the start's point.
    pub family: Vec<FamilyCycle>,
    /// The index in `family` of the grazing cycle (`F_n` min zero, located on the
    /// contact-only orbits), or, where its location failed, of the first cycle past it.
    pub grazing: usize,
    /// Whether the grazing cycle was located.
    pub grazing_located: bool,
    /// The start: the last cycle; its tangent is the engine's (the null vector of
    /// `[F_u F_p]`), oriented by [`GrazingStart::direction`].
    pub start: crate::continuation::Start,
    /// The sign of the parameter's change from grazing to the last cycle: the way the
    /// branch leaves the Hopf point (the secant of two neighbouring cycles can point the
    /// other way where their parameters differ by less than its noise).
    pub direction: f64,
}

/// The start of the cycle branch of a Hopf point whose cycles are nearly linear until they
/// graze: the stator contact mode's (frequency about `sqrt(kappa)`, first Lyapunov
/// coefficient of order 1e-6), whose contact force is linear in `rho - 1`. Its cycles grow
/// at the Hopf point's parameter to within the parameter's resolution (the family's
/// spread, about 5e-8) up to the amplitude `eps_g = (rho_e - 1) / |radial part of v|` at
/// which the linear orbit touches `rho = 1`; only past grazing, where the rotor leaves the
/// stator for part of each period, does the parameter move. So the cycles are solved at
/// fixed amplitude (shooting plus `<e, z0 - z_e> = eps`, the Newton test of the engine
/// with the step test [`GRAZING_START_STEP_TOL`]): at [`BEFORE_GRAZING`] times `eps_g`,
/// then at steps of up to [`PAST_GRAZING_STEP`] `eps_g` past it (predicted by the secant
/// in the amplitude, halved where Newton fails: its basin shrinks at grazing, where the
/// shooting map is only `C^1`), until the parameter has left the family's spread by 100
/// times it and two cycles lie past grazing; the grazing cycle between is located on the
/// contact-only orbits (where `F_n` min is smooth in the amplitude) by the Illinois
/// method. Fails where the family is not nearly linear (a spread above 1e-4), where a
/// cycle is not found (the step past grazing halved below [`PAST_GRAZING_MIN_STEP`]), or
/// where the parameter does not move within [`PAST_GRAZING_REACH`] times `eps_g`.
pub fn start_through_grazing(
    sys: &FullCycles,
    h: &FullHopf,
    set: &Settings,
) -> Result<GrazingStart, ContinuationError> {
    let prob = super::shooting::Shooting(sys.clone());
    let tol = Settings {
        step_tol: set.step_tol.max(GRAZING_START_STEP_TOL),
        ..*set
    };
    let e2: f64 = h.v_re.iter().map(|x| x * x).sum();
    let e: Vec<f64> = h.v_re.iter().map(|x| x / e2).collect();
    let eps_g = grazing_amplitude(h);
    // The cycle at amplitude `eps`, from the family's secant.
    let solve = |fam: &[FamilyCycle], eps: f64| {
        let (x0, p0) = amplitude_guess(h, fam, eps);
        let (u, p) = super::branch::amplitude_solve_to(&prob, &x0, p0, &h.z_eq, &e, eps, &tol)?;
        let info = sys.info(&u, p)?;
        Ok::<_, ContinuationError>(FamilyCycle { u, p, eps, info })
    };
    let mut fam: Vec<FamilyCycle> = Vec::new();
    for f in BEFORE_GRAZING {
        let c = solve(&fam, f * eps_g)?;
        if c.info.switches > 0 || c.info.f_n_min <= 0.0 {
            break;
        }
        fam.push(c);
    }
    let before = fam.len();
    let ps = fam.iter().map(|c| c.p);
    let spread = ps.clone().fold(f64::NEG_INFINITY, f64::max) - ps.fold(f64::INFINITY, f64::min);
    if before < 2 || spread > 1e-4 {
        return Err(ContinuationError::Domain(format!(
            "the Hopf point's cycles are not a nearly linear family up to grazing ({before} cycles before grazing, spread {spread:.1e} in the parameter)"
        )));
    }
    let p_mid = 0.5 * (fam[0].p + fam[before - 1].p);
    let (mut past, mut step, mut eps) = (0, PAST_GRAZING_STEP, fam[before - 1].eps);
    let resolved = |p: f64| (p - p_mid).abs() > 100.0 * spread.max(1e-9);
    while eps < PAST_GRAZING_REACH * eps_g {
        let trial = eps.max(eps_g) + step * eps_g;
        match solve(&fam, trial) {
            Ok(c) => {
                eps = trial;
                past += usize::from(c.info.f_n_min < 0.0);
                let p = c.p;
                fam.push(c);
                if past >= 2 && resolved(p) {
                    break;
                }
                step = (1.5 * step).min(PAST_GRAZING_STEP);
            }
            // Newton's basin shrinks at grazing (the shooting map is only C^1 there).
            Err(_) if step > PAST_GRAZING_MIN_STEP => step *= 0.5,
            Err(e) => return Err(e),
        }
    }
    if past < 2 || !resolved(fam[fam.len() - 1].p) {
        return Err(ContinuationError::Domain(format!(
            "the parameter of the Hopf point's cycles does not leave the spread {spread:.1e} by {PAST_GRAZING_REACH} times the grazing amplitude"
        )));
    }
    let first_past = (before..fam.len())
        .find(|&k| fam[k].info.f_n_min < 0.0)
        .unwrap_or(before);
    let located = locate_family_grazing(sys, h, &e, &tol, &fam[first_past - 1], &fam[first_past]);
    let grazing_located = located.is_some();
    if let Some(g) = located {
        fam.insert(first_past, g);
    }
    let (u, p) = (fam[fam.len() - 1].u.clone(), fam[fam.len() - 1].p);
    Ok(GrazingStart {
        direction: (p - fam[first_past].p).signum(),
        family: fam,
        grazing: first_past,
        grazing_located,
        start: crate::continuation::Start {
            u,
            p,
            tangent: None,
        },
    })
}

/// The amplitude at which the Hopf point's linear orbit `z_e + eps Re(v e^{i w t})`
/// touches `rho = 1`: `(rho_e - 1) / |radial part of v|`.
fn grazing_amplitude(h: &FullHopf) -> f64 {
    let (depth, radial) = contact_depth(h);
    depth / radial
}

/// The whirl's depth in the stator, `rho_e - 1`, and the modulus of the critical
/// eigenvector's radial part (at least 1e-12).
fn contact_depth(h: &FullHopf) -> (f64, f64) {
    let rho = radius(&h.z_eq);
    let (er, ei) = (h.z_eq[0] / rho, h.z_eq[1] / rho);
    let radial = (er * h.v_re[0] + ei * h.v_re[1]).hypot(er * h.v_im[0] + ei * h.v_im[1]);
    (rho - 1.0, radial.max(1e-12))
}

/// The guess of the family's cycle at amplitude `eps`: the secant through its last two
/// cycles in the amplitude, or the linear orbit at the Hopf point.
fn amplitude_guess(h: &FullHopf, fam: &[FamilyCycle], eps: f64) -> (Vec<f64>, f64) {
    match fam {
        [.., a, b] => {
            let s = (eps - b.eps) / (b.eps - a.eps);
            let u = b.u.iter().zip(&a.u).map(|(y, x)| y + s * (y - x)).collect();
            (u, b.p + s * (b.p - a.p))
        }
        [b] => {
            let mut u = b.u.clone();
            (0..6).for_each(|i| u[i] += (eps - b.eps) * h.v_re[i]);
            (u, b.p)
        }
        [] => {
            let mut x: Vec<f64> = (0..6).map(|i| h.z_eq[i] + eps * h.v_re[i]).collect();
            x.push(std::f64::consts::TAU / h.frequency);
            (x, h.p)
        }
    }
}

/// The family's grazing cycle between `a` (in contact) and `b` (past grazing): the zero of
/// `F_n` min of the contact-only cycle at amplitude `eps` (smooth there), by the Illinois
/// method to `1e-9` in `F_n` or `1e-12 eps` in the amplitude, with the physical cycle's
/// numbers there; `None` if a solve fails.
fn locate_family_grazing(
    sys: &FullCycles,
    h: &FullHopf,
    e: &[f64],
    tol: &Settings,
    a: &FamilyCycle,
    b: &FamilyCycle,
) -> Option<FamilyCycle> {
    let loc = sys.grazing_locator()?;
    let prob = super::shooting::Shooting(loc.clone());
    // `(u, p, eps)` of the contact-only cycles.
    let g = |x: &(Vec<f64>, f64, f64)| loc.info(&x.0, x.1).ok().map(|i| i.f_n_min);
    let (mut lo, mut hi) = ((a.u.clone(), a.p, a.eps), (b.u.clone(), b.p, b.eps));
    let (mut g_lo, mut g_hi) = (g(&lo)?, g(&hi)?);
    let mut side = 0i8;
    for _ in 0..40 {
        let t = g_lo / (g_lo - g_hi);
        let eps = lo.2 + t * (hi.2 - lo.2);
        let x0: Vec<f64> =
            lo.0.iter()
                .zip(&hi.0)
                .map(|(p, q)| p + t * (q - p))
                .collect();
        let (u, p) = super::branch::amplitude_solve_to(
            &prob,
            &x0,
            lo.1 + t * (hi.1 - lo.1),
            &h.z_eq,
            e,
            eps,
            tol,
        )
        .ok()?;
        let m = (u, p, eps);
        let gm = g(&m)?;
        if gm.abs() <= 1e-9 || (hi.2 - lo.2).abs() <= 1e-12 * eps {
            let info = sys.info(&m.0, m.1).ok()?;
            return Some(FamilyCycle {
                u: m.0,
                p: m.1,
                eps,
                info,
            });
        }
        if (gm > 0.0) == (g_lo > 0.0) {
            (lo, g_lo) = (m, gm);
            if side == 1 {
                g_hi *= 0.5;
            }
            side = 1;
        } else {
            (hi, g_hi) = (m, gm);
            if side == -1 {
                g_lo *= 0.5;
            }
            side = -1;
        }
    }
    None
}

/// The full model's cycle branch from its Hopf point nearest `v` (within 0.5), as `jeffcott
/// continue cycles --model full` runs it: the first cycles at [`full_hopf_amplitude`], then
/// continued through grazing (`GR` labelled, not terminal: past it the cycle is a partial
/// rub). Where that start fails (the stator contact mode's Hopf point, whose cycles are
/// nearly linear), the branch starts through grazing ([`start_through_grazing`]): its
/// fixed-amplitude cycles are the branch's first points
/// ([`super::branch::CycleBranch::fixed_amplitude`]), `GR` among them. Errors name the
/// option and the reason.
pub fn full_branch_from_hopf(
    sys: &FullCycles,
    v: f64,
    set: &Settings,
) -> Result<super::branch::CycleBranch, String> {
    let h = nearest_full_hopf(sys, v, 0.5).ok_or_else(|| {
        format!(
            "invalid --from-hopf {v}: the full model's forward whirl has no Hopf point in {} within 0.5 of {v}",
            sys.param.name()
        )
    })?;
    let first = match start_at_full_hopf(sys, &h, full_hopf_amplitude(&h)) {
        Ok(start) => return continue_full(sys, &start, set),
        Err(e) => e,
    };
    // The stator contact mode's cycles: nearly linear up to grazing.
    let head = start_through_grazing(sys, &h, set).map_err(|e| {
        format!(
            "continue cycles: no cycle near the Hopf point {}: {first}; nor through grazing: {e}",
            h.p
        )
    })?;
    // The first step no longer than the head's last: with the default 0.02 the branch at
    // kappa = 2e4 ended at once, at the range's lower bound, from its first point.
    let n = head.family.len();
    let (a, b) = (&head.family[n - 2], &head.family[n - 1]);
    let last = super::full_grazing::distance(&a.u, a.p, &b.u, b.p);
    let engine = Settings {
        step_tol: set.step_tol.max(GRAZING_START_STEP_TOL),
        direction: head.direction,
        ds: set.ds.min(last).max(set.ds_min),
        // The branch's point budget includes the head's points.
        max_points: set.max_points.saturating_sub(n - 1).max(2),
        ..*set
    };
    let mut b = continue_full(sys, &head.start, &engine)?;
    let n = head.family.len() - 1; // the last is the engine's first point
    let mut points: Vec<_> = (head.family.into_iter().take(n).enumerate())
        .map(|(k, c)| super::branch::CyclePoint {
            p: c.p,
            u: c.u,
            label: if head.grazing == k {
                "GR".into()
            } else {
                String::new()
            },
            located: head.grazing != k || head.grazing_located,
            info: c.info,
        })
        .collect();
    points.append(&mut b.points);
    b.points = points;
    b.kinks.iter_mut().for_each(|k| *k += n);
    b.fixed_amplitude = n;
    Ok(b)
}

/// The start of the full model's doubled branch at the period doubling `(u, p)` of one of
/// its branches: the flip vector of the monodromy there and the doubled orbit at the
/// amplitudes `eps / 2` and `eps` along it ([`super::branch::doubled_start`], as the rigid
/// model's [`super::branch::start_at_pd`]).
pub fn start_at_full_pd(
    sys: &FullCycles,
    u: &[f64],
    p: f64,
    eps: f64,
) -> Result<crate::continuation::Start, ContinuationError> {
    let end = sys.orbit(p, &u[..6], u[6], true)?;
    let m = end.phi.ok_or(ContinuationError::Singular)?;
    let prob = super::shooting::Shooting(sys.clone());
    super::branch::doubled_start(&prob, &m, u, p, eps, 1e-11)
}

/// The full model's doubled branch from its period doubling `(u, p)` (`jeffcott continue
/// cycles --from-branch D --at PD` on a full-model branch): the start at amplitude 0.02,
/// continued as [`full_branch_from_hopf`] continues (through grazing).
pub fn full_branch_from_pd(
    sys: &FullCycles,
    u: &[f64],
    p: f64,
    set: &Settings,
) -> Result<super::branch::CycleBranch, String> {
    let start = start_at_full_pd(sys, u, p, 0.02)
        .map_err(|e| format!("continue cycles: no doubled orbit at the PD point {p}: {e}"))?;
    continue_full(sys, &start, set)
}

/// A full-model branch from `start`, continued through grazing (`GR` not terminal), up to
/// 8 kinks jumped as the rigid model's branches are. Where a piece ends because the
/// cycle's start came near the rotating frame's origin ([`START_NEAR_ORIGIN`]), the same
/// cycle is started again at its largest radius with the radius-extremum phase condition
/// ([`rephase`]), and the branch goes on the way it went (a kink of the branch: a new
/// piece; at most [`MAX_REPHASES`] times). Where a piece's step fails next to the grazing
/// of a radius extremum, the grazing is located and the branch goes on across it
/// ([`super::full_grazing::cross_grazing`]), or, if the piece had stepped over that grazing
/// and then followed the other side back towards it ([`jumped_grazing`]), from the first
/// point past the step, away from it ([`restart_past_jump`]); at most
/// [`MAX_GRAZING_CROSSINGS`] times. Every other change in the number of crossings of `rho =
/// 1` between two points is a grazing stepped over: located and labelled `GR`
/// ([`label_grazings`]).
fn continue_full(
    sys: &FullCycles,
    start: &crate::continuation::Start,
    set: &Settings,
) -> Result<super::branch::CycleBranch, String> {
    let piece = |sys: &FullCycles, start: &crate::continuation::Start, set: &Settings| {
        super::branch::continue_cycles_kinks(
            sys,
            start,
            set,
            8,
            super::branch::CycleTests {
                grazing_terminal: false,
                end_at_hopf: true,
            },
        )
        .map_err(|e| format!("continue cycles: cannot start at {}: {e}", start.p))
    };
    let mut b = piece(sys, start, set)?;
    let (mut cur, mut rephases, mut crossings) = (sys.clone(), 0, 0);
    // The system (phase condition) of the points from each index on.
    let mut systems = vec![(0, sys.clone())];
    loop {
        let crate::continuation::arclength::EndReason::StepFailed { reason, .. } = &b.end else {
            break;
        };
        let near_origin = reason.contains(NEAR_ORIGIN);
        let Some(last) = b.pieces.last().and_then(|r| r.points.last()).cloned() else {
            break;
        };
        let remaining = set.max_points.saturating_sub(b.points.len());
        if remaining < 2 {
            break;
        }
        if near_origin && rephases < MAX_REPHASES {
            let Some((next_sys, u)) = rephase(&cur, &last.u, last.p) else {
                break;
            };
            rephases += 1;
            let next = Settings {
                direction: last.tangent.last().copied().unwrap_or(1.0).signum(),
                ds: if last.ds > 0.0 {
                    last.ds.min(set.ds_max)
                } else {
                    set.ds
                },
                max_points: remaining + 1,
                ..*set
            };
            let start = crate::continuation::Start {
                u,
                p: last.p,
                tangent: None,
            };
            let c = piece(&next_sys, &start, &next)?;
            // c's first point is b's last cycle, started at its largest radius.
            append_piece(&mut b, c, true);
            cur = next_sys;
            systems.push((b.kinks.last().copied().unwrap_or(0), cur.clone()));
        } else if !near_origin && crossings < MAX_GRAZING_CROSSINGS {
            let Some(g) = super::full_grazing::cross_grazing(&cur, &last) else {
                break;
            };
            crossings += 1;
            let c = match jumped_grazing(&b, &g) {
                Some(k) => restart_past_jump(&cur, &mut b, k, &g, set, &piece)?,
                None => {
                    let next = Settings {
                        direction: g.tangent.last().copied().unwrap_or(1.0).signum(),
                        ds: set.ds.min(GRAZING_CROSSING_DS).max(set.ds_min),
                        max_points: remaining,
                        ..*set
                    };
                    let start = crate::continuation::Start {
                        u: g.u,
                        p: g.p,
                        tangent: Some(g.tangent),
                    };
                    let mut c = piece(&cur, &start, &next)?;
                    // c's first point is the grazing cycle.
                    if let Some(q) = c.points.first_mut() {
                        q.label = "GR".into();
                        q.located = true;
                    }
                    c
                }
            };
            append_piece(&mut b, c, false);
        } else {
            break;
        }
    }
    label_grazings(&systems, &mut b);
    Ok(b)
}

/// Insert the grazings that `b` stepped over ([`super::full_grazing::grazing_between`]),
/// located and labelled `GR`, between the two points of a piece whose orbits cross `rho =
/// 1` a different number of times (not across a kink, not next to a `GR` already there).
/// `systems` gives the cycle system of the points from each index on.
fn label_grazings(systems: &[(usize, FullCycles)], b: &mut super::branch::CycleBranch) {
    let mut found = Vec::new();
    for k in b.fixed_amplitude..b.points.len().saturating_sub(1) {
        let (q0, q1) = (&b.points[k], &b.points[k + 1]);
        if q0.info.switches == q1.info.switches
            || b.kinks.contains(&(k + 1))
            || q0.label == "GR"
            || q1.label == "GR"
        {
            continue;
        }
        let Some((_, sys)) = systems.iter().rev().find(|(i, _)| *i <= k) else {
            continue;
        };
        let g = super::full_grazing::grazing_between(
            sys,
            (&q0.u, q0.p, q0.info.switches),
            (&q1.u, q1.p, q1.info.switches),
        );
        if let Some((u, p, _)) = g {
            if let Ok(info) = sys.info(&u, p) {
                found.push((k + 1, u, p, info));
            }
        }
    }
    for (at, u, p, info) in found.into_iter().rev() {
        b.points.insert(
            at,
            super::branch::CyclePoint {
                p,
                u,
                label: "GR".into(),
                located: true,
                info,
            },
        );
        b.kinks
            .iter_mut()
            .filter(|i| **i >= at)
            .for_each(|i| *i += 1);
    }
}

/// Where the last piece of `b` had stepped over the grazing `g` on its way (between the
/// points `k` and `k + 1` its orbit's crossings of `rho = 1` changed in number, and `g` is
/// within two of that step's lengths of point `k`), and then followed the other side back
/// towards `g` (the tangent at `k + 1` oriented by the step, across the fold that the
/// branch makes inside the grazing layer): `k`. `None` where the piece reached `g`
/// without a jump.
fn jumped_grazing(
    b: &super::branch::CycleBranch,
    g: &super::full_grazing::GrazingCrossing,
) -> Option<usize> {
    let from = b.kinks.last().copied().unwrap_or(0).max(b.fixed_amplitude);
    let n = b.points.len();
    let last = b.points.last()?.info.switches;
    let k = (from..n.checked_sub(1)?)
        .rev()
        .find(|&k| b.points[k].info.switches != last)?;
    let dist =
        |u: &[f64], p: f64| super::full_grazing::distance(u, p, &b.points[k].u, b.points[k].p);
    let step = dist(&b.points[k + 1].u, b.points[k + 1].p);
    (dist(&g.u, g.p) <= 2.0 * step).then_some(k)
}

/// Drop the points of `b` after the jump at `k` ([`jumped_grazing`]), put the located
/// grazing `g` in their place, and continue from point `k + 1` (the first cycle on the
/// other side) away from the grazing: along its tangent reversed.
fn restart_past_jump(
    sys: &FullCycles,
    b: &mut super::branch::CycleBranch,
    k: usize,
    g: &super::full_grazing::GrazingCrossing,
    set: &Settings,
    piece: &dyn Fn(
        &FullCycles,
        &crate::continuation::Start,
        &Settings,
    ) -> Result<super::branch::CycleBranch, String>,
) -> Result<super::branch::CycleBranch, String> {
    let after = b.points[k + 1].clone();
    let tangent = b
        .pieces
        .iter()
        .flat_map(|r| r.points.iter())
        .find(|q| q.p == after.p && q.u == after.u)
        .map(|q| q.tangent.iter().map(|v| -v).collect::<Vec<f64>>())
        .ok_or("continue cycles: the point past a jumped grazing has no tangent")?;
    let info = sys
        .info(&g.u, g.p)
        .map_err(|e| format!("continue cycles: the grazing cycle at {}: {e}", g.p))?;
    b.points.truncate(k + 1);
    b.kinks.retain(|&i| i <= k);
    b.points.push(super::branch::CyclePoint {
        p: g.p,
        u: g.u.clone(),
        label: "GR".into(),
        located: true,
        info,
    });
    let next = Settings {
        direction: tangent.last().copied().unwrap_or(1.0).signum(),
        ds: set.ds.min(GRAZING_CROSSING_DS).max(set.ds_min),
        max_points: set.max_points.saturating_sub(b.points.len()).max(2),
        ..*set
    };
    let start = crate::continuation::Start {
        u: after.u,
        p: after.p,
        tangent: Some(tangent),
    };
    let mut c = piece(sys, &start, &next)?;
    if let Some(q) = c.points.first_mut() {
        q.label.clear();
        q.located = true;
    }
    Ok(c)
}

/// Append the branch `c` continued from `b`'s end as a new piece of `b` (a kink at its
/// first point), without `c`'s first point if `skip_first` (the same cycle as `b`'s last).
fn append_piece(
    b: &mut super::branch::CycleBranch,
    c: super::branch::CycleBranch,
    skip_first: bool,
) {
    let offset = b.points.len() - usize::from(skip_first);
    b.kinks.push(b.points.len());
    b.kinks.extend(c.kinks.iter().map(|k| offset + k));
    b.points
        .extend(c.points.into_iter().skip(usize::from(skip_first)));
    b.pieces.extend(c.pieces);
    b.end = c.end;
}

/// Grazings of a radius extremum crossed by a full-model branch
/// ([`super::full_grazing::cross_grazing`]).
pub const MAX_GRAZING_CROSSINGS: usize = 8;

/// The first arclength step from a crossed grazing (at most; the settings' `ds` if
/// smaller).
pub const GRAZING_CROSSING_DS: f64 = 1e-4;

/// Restarts of a full-model branch at another phase ([`rephase`]).
pub const MAX_REPHASES: usize = 4;

/// The words of the orbit's refusal of a start near the origin.
const NEAR_ORIGIN: &str = "from the rotating frame's origin";

/// The cycle `u = (z0, T)` at `p` of `sys` started instead at its largest radius (a zero of
/// `u u' + v v'`), with the system whose phase condition is that
/// ([`FullPhase::RadiusExtremum`]): for a cycle whose whirl angle's extrema both lie near
/// the origin (its free flight passing close to it). `None` where the largest radius inside
/// the span is not at least twice [`START_NEAR_ORIGIN`].
pub fn rephase(sys: &FullCycles, u: &[f64], p: f64) -> Option<(FullCycles, Vec<f64>)> {
    let t = u[6];
    let end = sys.orbit(p, &u[..6], t, false).ok()?;
    let (_, z) = end
        .interior_radius_extrema(t)
        .max_by(|a, b| radius(&a.1).total_cmp(&radius(&b.1)))?;
    let next = FullCycles {
        phase: FullPhase::RadiusExtremum,
        ..sys.clone()
    };
    (radius(z) >= 2.0 * START_NEAR_ORIGIN).then(|| (next, z.iter().copied().chain([t]).collect()))
}
