//! Newton shooting for the backward-whirl cycle (module doc of [`super`]): unknowns
//! `u = (z0, T)`, equations `phi_T(z0) - z0 - 2 pi q e_psi = 0` and the phase condition
//! `psi(0) = 0` (the drive-phase section), through the generic [`Shooting`] problem, so the
//! pseudo-arclength engine continues it as it does the Hopf-born cycles.

use crate::continuation::periodic::field::RigidField;
use crate::continuation::periodic::floquet::{floquet, Floquet};
use crate::continuation::periodic::orbit::{integrate_orbit_any_start, OrbitEnd, OrbitOptions};
use crate::continuation::periodic::rigid::CycleParam;
use crate::continuation::periodic::shooting::{newton_fixed_p, FlowMap, PeriodicFlow, Shooting};
use crate::continuation::ContinuationError;
use crate::dynamics::frame::PsiFrame;
use crate::ode::{dop853::Dop853, integrate, Direction, Event, OdeSystem, OutputTimes};
use crate::params::Params;
use crate::stability::solve_dense;
use crate::stick_slip::{initial_mode, Mode};
use serde::Serialize;
use std::f64::consts::TAU;

/// The backward-whirl cycles in one parameter as a [`PeriodicFlow`].
#[derive(Clone, Debug)]
pub struct BackwardFlow {
    /// The other parameters.
    pub base: Params,
    /// Which one varies.
    pub param: CycleParam,
    /// Orbit integration settings.
    pub opts: OrbitOptions,
    /// Turns `q` of the drive phase per period.
    pub turns: usize,
    /// The section point sticks: `gamma'(0)` is the rolling velocity, `Phi` projected.
    pub stick_start: bool,
}

impl BackwardFlow {
    /// The flow at `base` varying `param`, closing after `turns` turns.
    pub fn new(base: Params, param: CycleParam, turns: usize, stick_start: bool) -> Self {
        BackwardFlow {
            base,
            param,
            opts: OrbitOptions::default(),
            turns,
            stick_start,
        }
    }

    /// The mode fields at parameter value `p`.
    pub fn field(&self, p: f64) -> Result<RigidField, ContinuationError> {
        self.param.field(&self.base, p)
    }

    /// One period from `z0` without the variational equations and without the checks of
    /// [`BackwardFlow::orbit`] on the modes at its ends (`gamma'` rolling if the section
    /// point sticks).
    fn orbit_unchecked(&self, p: f64, z0: &[f64], t: f64) -> Result<OrbitEnd, ContinuationError> {
        let field = self.field(p)?;
        let mut z = [z0[0], z0[1], z0[2], z0[3]];
        if self.stick_start {
            z[2] = field.rolling(z[3]);
        }
        integrate_orbit_any_start(&field, &z, t, false, &self.opts)
            .map_err(ContinuationError::Solver)
    }

    /// One period from `z0` (with `gamma'` replaced by the rolling velocity when the
    /// section point sticks), with `Phi P` if `variational`.
    pub fn orbit(
        &self,
        p: f64,
        z0: &[f64],
        t: f64,
        variational: bool,
    ) -> Result<OrbitEnd, ContinuationError> {
        let field = self.field(p)?;
        let mut z = [z0[0], z0[1], z0[2], z0[3]];
        if self.stick_start {
            z[2] = field.rolling(z[3]);
        }
        let mut end = integrate_orbit_any_start(&field, &z, t, variational, &self.opts)
            .map_err(ContinuationError::Solver)?;
        if self.stick_start != (end.mode_start == Mode::Stick) {
            return Err(ContinuationError::Domain(format!(
                "the section point {} stick (the shooting problem assumes it {})",
                if self.stick_start { "left" } else { "entered" },
                if self.stick_start { "sticks" } else { "slips" }
            )));
        }
        // A section point in stick closes only in stick: its `gamma'(0)` is the rolling
        // velocity and the unknown `gamma'` only matches `gamma'(T)`, so an orbit ending in
        // slip (`v_rel(T) != 0`) would satisfy the residual without being closed.
        if self.stick_start && end.mode_end != Mode::Stick {
            return Err(ContinuationError::Domain(
                "the orbit from a section point in stick ends in slip (not closed: the \
                 section point slips)"
                    .into(),
            ));
        }
        if let (true, Some(phi)) = (self.stick_start, end.phi.as_mut()) {
            project(phi, field.params().r_over_delta);
        }
        Ok(end)
    }
}

/// `Phi <- Phi P`, `P = I - e_2 grad v_rel^T` (the start projected onto `v_rel = 0`).
fn project(phi: &mut [f64; 16], rd: f64) {
    for i in 0..4 {
        let c2 = phi[i * 4 + 2];
        phi[i * 4 + 2] = 0.0;
        phi[i * 4 + 3] -= rd * c2;
    }
}

/// The flow map of an orbit of the backward whirl's frame from its end state `z`, its
/// monodromy `phi` and the field `f` there, with the whirl angle `psi = z[0]` taken back
/// by the `turns` whole turns the orbit makes (the periodicity of the frame), for
/// [`BackwardFlow`] and the slip cycles of `grazing.rs`.
pub(super) fn unwound_flow(
    mut z: [f64; 4],
    phi: Option<[f64; 16]>,
    f: [f64; 4],
    turns: usize,
) -> FlowMap {
    z[0] -= TAU * turns as f64;
    FlowMap {
        z: z.to_vec(),
        phi: phi.map(|m| m.to_vec()),
        f_end: f.to_vec(),
    }
}

impl PeriodicFlow for BackwardFlow {
    fn dim(&self) -> usize {
        4
    }
    fn flow(
        &self,
        p: f64,
        z0: &[f64],
        t: f64,
        variational: bool,
    ) -> Result<FlowMap, ContinuationError> {
        let end = self.orbit(p, z0, t, variational)?;
        Ok(unwound_flow(end.z, end.phi, end.f, self.turns))
    }
    fn phase(&self, _p: f64, z0: &[f64]) -> (f64, Vec<f64>) {
        (z0[0], vec![1.0, 0.0, 0.0, 0.0])
    }
}

/// The kind of contact over a cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Motion {
    /// Stick throughout.
    PureStick,
    /// Intervals of stick and of slip.
    StickSlip,
    /// Slip throughout.
    Slip,
}

impl Motion {
    /// Name in files.
    pub fn name(&self) -> &'static str {
        match self {
            Motion::PureStick => "pure-stick",
            Motion::StickSlip => "stick-slip",
            Motion::Slip => "slip",
        }
    }
}

/// What a converged backward-whirl cycle reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BackwardInfo {
    /// Period `T`.
    pub period: f64,
    /// Turns of the drive phase per period.
    pub turns: usize,
    /// Pure stick, stick-slip or slip.
    pub motion: Motion,
    /// Time in stick over the period.
    pub stick_fraction: f64,
    /// Smallest normal force over the orbit (lift-off where it reaches 0).
    pub f_n_min: f64,
    /// Largest `|mu_needed| / mu_o` over the stick of a pure-stick cycle (stick-slip
    /// onset where it reaches 1); `NaN` otherwise.
    pub mu_ratio_max: f64,
    /// The mode sequence: the mode at the start, then the mode after each switch.
    pub modes: Vec<Mode>,
    /// The switch times.
    pub switch_times: Vec<f64>,
    /// Floquet multipliers (the trivial one marked; 0 for the direction off the surface of
    /// a section point in stick).
    pub floquet: Floquet,
}

impl BackwardInfo {
    /// The stick-slip onset test: `1 - mu_ratio_max` on a pure-stick cycle (positive),
    /// minus the slip fraction otherwise (negative); zero at `SS`.
    pub fn ss_test(&self) -> f64 {
        match self.motion {
            Motion::PureStick => 1.0 - self.mu_ratio_max,
            _ => -(1.0 - self.stick_fraction),
        }
    }
}

/// The cycle through `u = (z0, T)` at parameter `p` of `flow`: one period with the
/// monodromy, the stick time and the mode sequence.
pub fn cycle_info(
    flow: &BackwardFlow,
    u: &[f64],
    p: f64,
) -> Result<BackwardInfo, ContinuationError> {
    let end = flow.orbit(p, &u[..4], u[4], true)?;
    info_of_orbit(flow, u, p, &end)
}

/// [`cycle_info`] from the variational orbit `end` over the period from `u`.
pub(crate) fn info_of_orbit(
    flow: &BackwardFlow,
    u: &[f64],
    p: f64,
    end: &OrbitEnd,
) -> Result<BackwardInfo, ContinuationError> {
    let t = u[4];
    let m = end.phi.expect("variational run has a monodromy");
    let mut modes = vec![end.mode_start];
    let mut times = Vec::new();
    let (mut stick, mut t_prev, mut mode) = (0.0, 0.0, end.mode_start);
    for s in &end.switches {
        if mode == Mode::Stick {
            stick += s.t - t_prev;
        }
        t_prev = s.t;
        mode = s.to;
        modes.push(s.to);
        times.push(s.t);
    }
    if mode == Mode::Stick {
        stick += t - t_prev;
    }
    let motion = if end.switches.is_empty() && end.mode_start == Mode::Stick {
        Motion::PureStick
    } else if stick > 0.0 {
        Motion::StickSlip
    } else {
        Motion::Slip
    };
    let mu_ratio_max = if motion == Motion::PureStick {
        stick_mu_max(flow, p, &u[..4], t)? / flow.field(p)?.params().mu_o()
    } else {
        f64::NAN
    };
    Ok(BackwardInfo {
        period: t,
        turns: flow.turns,
        motion,
        stick_fraction: if motion == Motion::PureStick {
            1.0
        } else {
            (stick / t).min(1.0)
        },
        f_n_min: end.extrema.f_n_min,
        mu_ratio_max,
        modes,
        switch_times: times,
        floquet: floquet(&m, 4, true),
    })
}

/// The stick field alone, for locating the extrema of `mu_needed`.
struct StickValue<'a>(&'a RigidField);

impl OdeSystem for StickValue<'_> {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&self, _t: f64, z: &[f64], dz: &mut [f64]) {
        dz.copy_from_slice(&self.0.value(Mode::Stick, z).0);
    }
}

/// `d mu_needed / d tau` along the stick field at `z` ([`RigidField::mu_rate_along`]).
pub(crate) fn mu_rate(field: &RigidField, z: &[f64]) -> f64 {
    let (f, _, _) = field.value(Mode::Stick, z);
    field.mu_rate_along(Mode::Stick, z, &f).1
}

/// Largest `|mu_needed|` over a stick orbit from `z0` over `[0, t]`, its extrema located
/// as events (`d mu_needed/d tau = 0`), the ends included.
pub(crate) fn stick_mu_max(
    flow: &BackwardFlow,
    p: f64,
    z0: &[f64],
    t: f64,
) -> Result<f64, ContinuationError> {
    let field = flow.field(p)?;
    let z = field.effective(Mode::Stick, z0);
    let ev = [Event::new(
        "mu-extremum",
        Direction::Either,
        |_, x: &[f64]| mu_rate(&field, x),
    )];
    let sol = integrate(
        &mut Dop853::new(),
        &StickValue(&field),
        0.0,
        &z,
        t,
        &flow.opts.ode,
        &OutputTimes::None,
        &ev,
    )
    .map_err(|e| ContinuationError::Solver(e.to_string()))?;
    let mu = |x: &[f64]| field.value(Mode::Stick, x).2.abs();
    Ok(sol
        .events
        .iter()
        .map(|e| mu(&e.y))
        .fold(mu(&z).max(mu(&sol.y_final)), f64::max))
}

/// A converged cycle: the problem it solves, `u = (z0, T)`, what it reports and the
/// Newton iterations.
#[derive(Clone, Debug)]
pub struct SolvedCycle {
    /// The shooting flow (parameter `Omega`).
    pub flow: BackwardFlow,
    /// `(z0, T)`.
    pub u: Vec<f64>,
    /// The cycle's numbers.
    pub info: BackwardInfo,
    /// Newton iterations.
    pub iterations: usize,
}

/// Newton shooting at `p` from a section state `z` (`psi = 0`, e.g. the last return of a
/// direct iteration) and a guess of the period `t_guess` over `turns` turns; the section
/// point sticks if the Filippov decision there says so. `opts` sets the integration;
/// `tol` the Newton step (relative to `1 + |u|`).
pub fn solve_cycle(
    p: &Params,
    z: &[f64; 4],
    t_guess: f64,
    turns: usize,
    opts: &OrbitOptions,
    tol: f64,
) -> Result<SolvedCycle, ContinuationError> {
    let field = RigidField::new(*p).map_err(|e| ContinuationError::Domain(e.to_string()))?;
    let z0 = [0.0, z[1], z[2], z[3]];
    let stick_start = initial_mode(field.model(), 0.0, &PsiFrame::to_model(&z0)) == Mode::Stick;
    let mut flow = BackwardFlow::new(*p, CycleParam::Omega, turns.max(1), stick_start);
    flow.opts = opts.clone();
    let prob = Shooting(flow);
    let u0 = [z0[0], z0[1], z0[2], z0[3], t_guess];
    let (u, iterations) = newton_fixed_p(&prob, &u0, p.omega, tol, 12)?;
    let flow = prob.0;
    let info = cycle_info(&flow, &u, p.omega)?;
    Ok(SolvedCycle {
        flow,
        u,
        info,
        iterations,
    })
}

/// Newton on the shooting equations at the fixed parameter `p`: a variational orbit gives
/// both the residual `phi_T(z0) - z0 - 2 pi q e_psi`, `psi(0)` and the Jacobian
/// `[[M - I, f(phi_T)], [e_psi^T, 0]]` (the same linear system as [`newton_fixed_p`] on
/// [`Shooting`], without its separate residual run and the central differences in the
/// parameter, which a fixed-parameter solve never uses).
///
/// Chord steps: the Jacobian is kept and the next iterations integrate the orbit alone
/// (4 equations instead of 20) while each step is at most [`CHORD_CONTRACTION`] of the one
/// before; otherwise the step is not taken and the Jacobian is formed again at the current
/// point (a Newton step). Stops after a Newton step below `tol (1 + |u|)` (its error is of
/// the order of the step squared), or after a chord step below it whose error estimate
/// `r/(1 - r) |du|` (`r` the last contraction ratio) is below [`CHORD_ERROR`] of that bound.
fn newton_one_run(
    flow: &BackwardFlow,
    u0: &[f64; 5],
    p: f64,
    tol: f64,
    max_iter: usize,
) -> Result<(Vec<f64>, usize), ContinuationError> {
    let mut u = u0.to_vec();
    let mut last_res = f64::NAN;
    let mut ju: Option<[f64; 25]> = None;
    let mut prev_du = f64::INFINITY;
    let t0 = u0[4];
    for it in 1..=max_iter {
        let t = u[4];
        if !(t > 0.0 && t.is_finite()) {
            return Err(ContinuationError::Domain(format!(
                "the period must be positive and finite, got {t}"
            )));
        }
        if !(t >= t0 / PERIOD_RANGE && t <= t0 * PERIOD_RANGE) {
            return Err(ContinuationError::Domain(format!(
                "the period left [{:.6e}, {:.6e}]: {t:.6e}",
                t0 / PERIOD_RANGE,
                t0 * PERIOD_RANGE
            )));
        }
        let fresh = ju.is_none();
        let end = flow.orbit(p, &u[..4], t, fresh)?;
        if end.extrema.f_n_min < 0.0 {
            return Err(ContinuationError::Domain(format!(
                "an iterate's orbit lifts off (F_n min {:.6e})",
                end.extrema.f_n_min
            )));
        }
        let fm = flow_map(flow, end);
        if fresh {
            let phi = fm.phi.as_ref().ok_or(ContinuationError::Singular)?;
            let mut j = [0.0; 25];
            for i in 0..4 {
                for k in 0..4 {
                    j[i * 5 + k] = phi[i * 4 + k] - if i == k { 1.0 } else { 0.0 };
                }
                j[i * 5 + 4] = fm.f_end[i];
            }
            let (_, grad) = flow.phase(p, &u[..4]);
            j[20..24].copy_from_slice(&grad);
            ju = Some(j);
        }
        let mut neg = [0.0; 5];
        for i in 0..4 {
            neg[i] = -(fm.z[i] - u[i]);
        }
        neg[4] = -flow.phase(p, &u[..4]).0;
        last_res = neg.iter().map(|x| x * x).sum::<f64>().sqrt();
        let j = ju.as_ref().expect("Jacobian");
        let du = solve_dense(j, &neg, 5).ok_or(ContinuationError::Singular)?;
        let norm_u = u.iter().map(|x| x * x).sum::<f64>().sqrt();
        let norm_du = du.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !norm_du.is_finite() {
            break;
        }
        let ratio = norm_du / prev_du;
        if !fresh && ratio > CHORD_CONTRACTION {
            ju = None; // the chord stalls: a Newton step from here
            prev_du = f64::INFINITY;
            continue;
        }
        for i in 0..5 {
            u[i] += du[i];
        }
        let bound = tol * (1.0 + norm_u);
        if norm_du <= bound && (fresh || ratio / (1.0 - ratio) * norm_du <= CHORD_ERROR * bound) {
            return Ok((u, it));
        }
        prev_du = norm_du;
    }
    Err(ContinuationError::NoConvergence {
        iterations: max_iter,
        residual: last_res,
    })
}

/// [`PeriodicFlow::flow`] from the orbit `end`: the end state with `psi` less `2 pi q`.
fn flow_map(flow: &BackwardFlow, end: OrbitEnd) -> FlowMap {
    let mut z = end.z;
    z[0] -= TAU * flow.turns as f64;
    FlowMap {
        z: z.to_vec(),
        phi: end.phi.map(|m| m.to_vec()),
        f_end: end.f.to_vec(),
    }
}

/// A section state in slip near the orbit from `z0` (section point in stick) over
/// `t_guess`: its end if that is in slip; otherwise, when its last switch is a stick
/// entry, its state [`SLIP_GUESS_BACK`] of the last slip segment before that entry; `psi`
/// less `2 pi q` (near 0: Newton's phase condition moves it onto the section).
fn slip_guess(flow: &BackwardFlow, p: f64, z0: &[f64; 4], t_guess: f64) -> Option<[f64; 4]> {
    let end = flow.orbit_unchecked(p, z0, t_guess).ok()?;
    let mut ze = if end.mode_end != Mode::Stick {
        end.z
    } else {
        let n = end.switches.len();
        let last = end.switches.last()?;
        if last.from == Mode::Stick {
            return None;
        }
        let t_prev = if n >= 2 { end.switches[n - 2].t } else { 0.0 };
        let t_g = last.t - SLIP_GUESS_BACK * (last.t - t_prev);
        flow.orbit_unchecked(p, z0, t_g).ok()?.z
    };
    ze[0] -= TAU * flow.turns as f64;
    let field = flow.field(p).ok()?;
    let slips = initial_mode(field.model(), 0.0, &PsiFrame::to_model(&ze)) != Mode::Stick;
    slips.then_some(ze)
}

/// See [`slip_guess`].
const SLIP_GUESS_BACK: f64 = 0.02;

/// The map's Newton ([`newton_one_run`]) gives up once an iterate's period leaves
/// `[T0/PERIOD_RANGE, T0 PERIOD_RANGE]` (`T0` the guess: the trajectory's own return
/// times) or its orbit lifts off (`F_n < 0` somewhere: the rigid model does not hold
/// there, and a cell whose trajectory lifts off has no cycle in contact to find). Either
/// way the trajectory goes on by direct iteration, so the cell's region is unchanged; what
/// is saved is the walk of a diverging Newton through long orbits (up to `max_time` = 100
/// with hundreds of switches: over a second at some lift-off cells of Fig. 9).
const PERIOD_RANGE: f64 = 2.0;

/// Newton and chord steps of the map's Newton ([`solve_cycle_at`]) before it gives up
/// (24 until 2026-12-24). At Fig. 9's lift-off cells (`Omega` 0.9457, `mu_o` 0.022879;
/// `Omega` 2.687, `mu_o` 0.00798; `Omega` 4.3286, `mu_o` 0.005) Newton from the
/// trajectory's section states stalls at a residual of 1e-2 to 1e-1 and used all 24 (3-15
/// ms a try); the cycles found at the slow stick-slip cells of
/// `docs/backward-whirl.md` converged in 5-9. A solve that gives up leaves
/// the cell to the trajectory (the next trigger, direct iteration), so the region is the
/// same.
const MAP_MAX_ITER: usize = 12;

/// Largest ratio of a chord step to the step before that keeps the Jacobian
/// ([`newton_one_run`]).
const CHORD_CONTRACTION: f64 = 0.25;

/// A chord iteration stops when its error estimate is below this fraction of the Newton
/// tolerance (a Newton step's error, the step squared, is far below the tolerance too).
const CHORD_ERROR: f64 = 0.01;

/// The Jacobian of the section map (`psi = 0` to `psi = 2 pi q`) at the cycle `u = (z0, T)`
/// from its variational orbit `end`:
/// `(I - f e_psi^T / f_psi) M`, row-major `4 x 4`, with `M` the monodromy (projected
/// when the section point sticks) and `f` the field at the end. Its non-trivial
/// eigenvalues are the Floquet multipliers; it maps a deviation of a section state from
/// the cycle's to the deviation one period later, to first order.
pub(crate) fn section_jacobian(end: &OrbitEnd) -> Result<[f64; 16], ContinuationError> {
    let m = end.phi.ok_or(ContinuationError::Singular)?;
    let f = end.f;
    if f[0].abs() < 1e-300 {
        return Err(ContinuationError::Singular);
    }
    let mut s = [0.0; 16];
    for i in 0..4 {
        for j in 0..4 {
            s[i * 4 + j] = m[i * 4 + j] - f[i] / f[0] * m[j];
        }
    }
    Ok(s)
}

/// [`solve_cycle`] for one cell of a map (the parameter fixed): Newton and chord steps
/// ([`newton_one_run`], which gives up on a diverging period or an iterate that lifts off:
/// [`PERIOD_RANGE`]), and the section map's Jacobian at the cycle ([`section_jacobian`])
/// for the capture test of [`crate::dynamics::backward`]. A section state in stick whose
/// Newton fails is shot once more with the section point in slip ([`slip_guess`]).
pub fn solve_cycle_at(
    p: &Params,
    z: &[f64; 4],
    t_guess: f64,
    turns: usize,
    opts: &OrbitOptions,
    tol: f64,
) -> Result<(SolvedCycle, [f64; 16]), ContinuationError> {
    let field = RigidField::new(*p).map_err(|e| ContinuationError::Domain(e.to_string()))?;
    let z0 = [0.0, z[1], z[2], z[3]];
    let stick_start = initial_mode(field.model(), 0.0, &PsiFrame::to_model(&z0)) == Mode::Stick;
    let mut flow = BackwardFlow::new(*p, CycleParam::Omega, turns.max(1), stick_start);
    flow.opts = opts.clone();
    let u0 = [z0[0], z0[1], z0[2], z0[3], t_guess];
    let (u, iterations) = match newton_one_run(&flow, &u0, p.omega, tol, MAP_MAX_ITER) {
        Ok(r) => r,
        Err(e) if stick_start => {
            // The section state sticks, but the cycle's section point may slip: stick entry
            // just after the section on the cycle, just before it on the transient (Fig.
            // 9's stick-slip cells at mu_o ~ 0.026, Omega 6-8), where Newton with the
            // section point held in stick fails. Newton with the section point in slip,
            // from the orbit's state shortly before its last stick entry.
            let ze = slip_guess(&flow, p.omega, &z0, t_guess).ok_or(e)?;
            flow.stick_start = false;
            let u0 = [ze[0], ze[1], ze[2], ze[3], t_guess];
            newton_one_run(&flow, &u0, p.omega, tol, MAP_MAX_ITER)?
        }
        Err(e) => return Err(e),
    };
    let end = flow.orbit(p.omega, &u[..4], u[4], true)?;
    let info = info_of_orbit(&flow, &u, p.omega, &end)?;
    let jac = section_jacobian(&end)?;
    Ok((
        SolvedCycle {
            flow,
            u,
            info,
            iterations,
        },
        jac,
    ))
}
