//! Self-excited backward whirl with torsion (Section 4.2, Eqs. 36-39, Figs. 9-10): the
//! rigid-contact model integrated from rolling backward whirl to its steady limit cycle,
//! and the cycle classified.
//!
//! Start: `gamma' = -(R/delta) Omega`, `theta = theta' = 0` (rigid state
//! `[0, 0, -(R/delta) Omega, 0]`, `v_rel = 0`), as the workload W2. Section: the drive
//! phase, `psi = Omega tau - gamma + theta = 0 mod 2 pi` (the imbalance seen from the
//! contact point; in backward whirl `psi` rotates at about `Omega (1 + R/delta)`), so a
//! cycle of `p` section points closes after `p` turns of `psi`. Regions:
//!
//! - `lift-off`: `F_n` reached zero (on the cycle or on the way to it: the constraint
//!   `rho = 1` ends there);
//! - `pure-stick`: `|v_rel| < stick_tol` over the whole sampled cycle;
//! - `stick-slip`: intervals of both;
//! - `slip`: `|v_rel| >= stick_tol` throughout;
//! - `unconverged`: no steady state by the time cap; `error`: the integration failed.
//!
//! Friction: with the exact set-valued sign ([`SignModel::Exact`], the CLI default) the
//! cycle is computed by the event-driven stick-slip integrator ([`crate::stick_slip`],
//! DOP853 per mode segment, whatever `steady.method`): the section map is iterated directly
//! until the last `p` section states repeat to `steady.tol`; stick is the integrator's
//! stick mode (`v_rel = 0` exactly, the stick fraction the time in stick over the period,
//! `stick_tol` unused). With `steady.shooting`, once three returns in a row were wholly in
//! stick or the last `q` section states repeat to 1e-3 (a second try at 1e-6), after
//! `steady.transient`, the cycle is solved by Newton shooting with saltation matrices at
//! every switch ([`crate::continuation::backward`], stick-slip and pure stick alike, at the
//! cycle's `rtol`/`atol`), accepted only for an attracting cycle in contact (its Floquet
//! multipliers in [`BackwardCycle::shooting`], the largest modulus as `stability`). The
//! iteration then goes on from the fixed point, so the cycle passes the same repetition
//! test as without Newton (and if that continued iteration fails, e.g. at a Zeno point
//! next to a stick exit, the cycle is computed again without Newton). With the
//! regularised sign the flow of [`PsiFrame`] goes through [`find_steady`] (Rodas, Newton
//! shooting) and stick is `|v_rel| < stick_tol`.

use super::cycle::{cycle_stats, sample_cycle, CycleSample, CycleStats};
use super::frame::PsiFrame;
use super::section::PoincareSection;
use super::steady::{find_steady, Steady, SteadyKind, SteadySettings};
use super::stepper::{exact_section_return, ExactHit};
use crate::continuation::backward::shooting::solve_cycle_at;
use crate::continuation::backward::stick_cycle::solve_stick_cycle_unlocated;
use crate::continuation::backward::{solve_cycle, BackwardInfo, Motion};
use crate::continuation::periodic::orbit::OrbitOptions;
use crate::model::{ContactModel, RigidContactModel};
use crate::ode::{Method, Options, OutputTimes, Sample, Stats};
use crate::params::Params;
use crate::stability::solve_dense;
use crate::stick_slip::{self, ExactOptions, Mode, StickSlipModel};
use crate::SignModel;
use serde::Serialize;

/// The regions of the backward-whirl map (Fig. 9).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BackwardRegion {
    /// `v_rel ~ 0` over the whole cycle.
    PureStick,
    /// Intervals of stick and of slip.
    StickSlip,
    /// Slip throughout.
    Slip,
    /// `F_n < 0` reached.
    LiftOff,
    /// No steady state by the cap.
    Unconverged,
    /// The integration failed.
    Error,
}

impl BackwardRegion {
    /// All regions, in the order of their index.
    pub const ALL: [BackwardRegion; 6] = [
        BackwardRegion::PureStick,
        BackwardRegion::StickSlip,
        BackwardRegion::Slip,
        BackwardRegion::LiftOff,
        BackwardRegion::Unconverged,
        BackwardRegion::Error,
    ];

    /// Name in files.
    pub fn name(&self) -> &'static str {
        match self {
            BackwardRegion::PureStick => "pure-stick",
            BackwardRegion::StickSlip => "stick-slip",
            BackwardRegion::Slip => "slip",
            BackwardRegion::LiftOff => "lift-off",
            BackwardRegion::Unconverged => "unconverged",
            BackwardRegion::Error => "error",
        }
    }
}

/// Settings of the backward-whirl cycle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BackwardSettings {
    /// Steady-state detection (section: the drive phase).
    pub steady: SteadySettings,
    /// `|v_rel|` below which contact counts as stick.
    pub stick_tol: f64,
    /// Samples of the cycle per section point.
    pub samples_per_point: usize,
    /// Exact friction with `steady.shooting`: Newton after a short transient, its cycle
    /// accepted by the capture test (Fig. 9's map); otherwise Newton once the section
    /// states repeat to 1e-3 and its cycle accepted at once (`cycle`, the branch start).
    pub capture: bool,
}

impl Default for BackwardSettings {
    fn default() -> Self {
        BackwardSettings {
            steady: SteadySettings {
                section: PoincareSection::DrivePhase,
                method: Method::Rodas,
                rtol: 1e-8,
                atol: 1e-10,
                tol: 1e-7,
                t_max: 2e3,
                window: 200.0,
                ..SteadySettings::default()
            },
            stick_tol: 1e-4,
            samples_per_point: 400,
            capture: false,
        }
    }
}

/// The steady backward whirl at one point.
#[derive(Clone, Debug, Serialize)]
pub struct BackwardCycle {
    /// The friction law integrated: `exact` (event-driven stick-slip) or `regularised`.
    pub friction_mode: &'static str,
    /// Region.
    pub region: BackwardRegion,
    /// The steady state found.
    pub steady: Steady,
    /// Statistics of the sampled cycle (converged cycles only).
    pub stats: Option<CycleStats>,
    /// The samples (converged cycles only).
    #[serde(skip)]
    pub samples: Vec<CycleSample>,
    /// Error message when the integration failed.
    pub error: Option<String>,
    /// The cycle by Newton shooting (exact friction, when it converged to an attracting
    /// cycle in contact): period, stick fraction, mode sequence and Floquet multipliers
    /// ([`crate::continuation::backward`]).
    pub shooting: Option<BackwardInfo>,
}

/// The rolling backward-whirl start `[psi, theta, gamma', theta'] = [0, 0, -(R/delta)
/// Omega, 0]`.
pub fn rolling_start(p: &Params) -> [f64; 4] {
    [0.0, 0.0, -p.r_over_delta * p.omega, 0.0]
}

/// Integrate to the steady backward whirl at `p` from the rolling start and classify it.
pub fn backward_cycle(p: &Params, s: &BackwardSettings) -> BackwardCycle {
    cycle_from(p, &rolling_start(p), s)
}

/// Integrate from `z0` (in the frame `[psi, theta, gamma', theta']`) to the steady cycle
/// at `p` and classify it.
pub fn cycle_from(p: &Params, z0: &[f64], s: &BackwardSettings) -> BackwardCycle {
    let fail = |msg: String| BackwardCycle {
        friction_mode: friction_mode(p),
        region: BackwardRegion::Error,
        steady: Steady {
            kind: SteadyKind::Unconverged,
            period: 0,
            points: vec![],
            z: vec![],
            cycle_time: 0.0,
            t_end: 0.0,
            returns: 0,
            residual: f64::NAN,
            newton: false,
            stability: f64::NAN,
            stats: Default::default(),
        },
        stats: None,
        samples: vec![],
        error: Some(msg),
        shooting: None,
    };
    if p.friction.sign == SignModel::Exact {
        // A Newton fixed point can sit next to a stick exit, where the continued iteration
        // may meet a Zeno point that the direct iterates did not: then without Newton.
        return exact_cycle_from(p, z0, s)
            .or_else(|e| {
                if !s.steady.shooting {
                    return Err(e);
                }
                let mut direct = *s;
                direct.steady.shooting = false;
                exact_cycle_from(p, z0, &direct)
            })
            .unwrap_or_else(fail);
    }
    let flow = match PsiFrame::new(*p) {
        Ok(f) => f,
        Err(e) => return fail(e.to_string()),
    };
    let steady = match find_steady(&flow, z0, &s.steady) {
        Ok(st) => st,
        Err(e) => return fail(e.to_string()),
    };
    let region = match steady.kind {
        SteadyKind::LiftOff => BackwardRegion::LiftOff,
        SteadyKind::Unconverged | SteadyKind::ContactLoss | SteadyKind::Equilibrium => {
            BackwardRegion::Unconverged
        }
        SteadyKind::Cycle => BackwardRegion::Slip, // refined below
    };
    if steady.kind != SteadyKind::Cycle {
        return BackwardCycle {
            friction_mode: "regularised",
            region,
            steady,
            stats: None,
            samples: vec![],
            error: None,
            shooting: None,
        };
    }
    let n = s.samples_per_point * steady.period + 1;
    let (samples, _) = match sample_cycle(
        &flow,
        &steady.z,
        steady.cycle_time,
        n,
        s.steady.method,
        s.steady.rtol,
        s.steady.atol,
    ) {
        Ok(v) => v,
        Err(e) => return fail(e.to_string()),
    };
    let st = cycle_stats(&samples, p.omega, s.stick_tol);
    let region = if st.f_n_min < 0.0 {
        BackwardRegion::LiftOff
    } else if st.stick_fraction >= 1.0 {
        BackwardRegion::PureStick
    } else if st.stick_fraction > 0.0 {
        BackwardRegion::StickSlip
    } else {
        BackwardRegion::Slip
    };
    BackwardCycle {
        friction_mode: "regularised",
        region,
        steady,
        stats: Some(st),
        samples,
        error: None,
        shooting: None,
    }
}

/// The name of the friction law the cycle computation integrates at `p`.
pub fn friction_mode(p: &Params) -> &'static str {
    match p.friction.sign {
        SignModel::Exact => "exact",
        SignModel::Regularised { .. } => "regularised",
    }
}

/// `max_i |a_i - b_i| / (1 + |a_i|)` over `theta, gamma', theta'` (section states: `psi`
/// is on the section).
fn section_dist(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    (1..4)
        .map(|i| (a[i] - b[i]).abs() / (1.0 + a[i].abs()))
        .fold(0.0, f64::max)
}

/// With the capture test, when Newton shooting is tried (at most one try per trigger, in
/// this order): after [`EARLY_RETURNS`] section returns (a short transient gives the mode
/// sequence; the slow approach of a weakly damped cycle is left to Newton; the later two
/// where the first found no cycle to keep), then when the last `q` section states repeat
/// to 1e-3 and to 1e-6 (in [`section_dist`]); three returns in a row wholly in stick make
/// the first try at once, with one turn. A try runs while the previous candidate waits for
/// the capture test no more.
const NEWTON_TRIGGERS: [f64; 5] = [f64::INFINITY, f64::INFINITY, f64::INFINITY, 1e-3, 1e-6];

/// Without the capture test: Newton when the section states repeat to these (or after
/// three returns wholly in stick), its attracting cycle accepted at once.
const DIRECT_TRIGGERS: [f64; 2] = [1e-3, 1e-6];

/// Section returns after the transient before each of the early Newton tries
/// ([`NEWTON_TRIGGERS`]): the first after two; where it keeps no cycle, again after 6 and
/// 12. At Fig. 9's stick-slip cells of row `mu_o` 0.025859, `Omega` 7.4-7.7, and
/// `Omega` 6.468, `mu_o` 0.0348 (multipliers of modulus 0.993-0.994), Newton from the
/// second return fails (its iterates' section point enters stick, or the orbit from the
/// section point in stick ends in slip) but succeeds from the 5th or 3rd; the next try was
/// the 1e-3 repetition, 480-570 returns in.
const EARLY_RETURNS: [usize; 3] = [2, 6, 12];

/// Newton shooting from the section state `z` over `q` turns with the period guess
/// `t_guess`: `Ok(Some(candidate))` for an attracting cycle in contact, `Ok(None)` for a
/// cycle that is not (lift-off on the cycle, a multiplier outside the unit circle: no
/// other solve is tried), `Err` where Newton fails. With the capture test (Fig. 9's map),
/// `stick` solves in the stick subspace ([`solve_stick_cycle_unlocated`]: the verification
/// decides whether the cycle stays in stick and in contact) and otherwise shoots in full
/// ([`solve_cycle_at`]); without it, [`solve_cycle`].
#[allow(clippy::too_many_arguments)]
fn newton_cycle(
    p: &Params,
    z: &[f64; 4],
    t_guess: f64,
    q: usize,
    opts: &OrbitOptions,
    tol: f64,
    capture: bool,
    stick: bool,
) -> Result<Option<Candidate>, ()> {
    let (c, jac) = if !capture {
        (
            solve_cycle(p, z, t_guess, q, opts, tol).map_err(|_| ())?,
            [0.0; 16],
        )
    } else if stick {
        solve_stick_cycle_unlocated(p, z, q, opts, tol).map_err(|_| ())?
    } else {
        solve_cycle_at(p, z, t_guess, q, opts, tol).map_err(|_| ())?
    };
    let info = c.info;
    let unlocated = capture && stick;
    let ok = (unlocated || info.f_n_min > 0.0) && info.floquet.max_modulus() < 1.0;
    let mut zf = [0.0, c.u[1], c.u[2], c.u[3]];
    let stick_start = c.flow.stick_start;
    if stick_start {
        zf[2] = -(p.omega + zf[3]) * p.r_over_delta;
    }
    Ok(ok.then_some(Candidate {
        zf,
        info,
        jac,
        q,
        stick_start,
        unlocated,
        returns: 0,
        e_prev: None,
        passes: 0,
        image: Vec::new(),
    }))
}

/// An attracting cycle found by Newton, waiting for the trajectory to be captured by it.
struct Candidate {
    /// Its section state.
    zf: [f64; 4],
    /// What it reports.
    info: BackwardInfo,
    /// Jacobian of its section map over `q` turns.
    jac: [f64; 16],
    /// Turns per period.
    q: usize,
    /// Its section point sticks (`gamma'` the rolling velocity).
    stick_start: bool,
    /// From the stick solve without located extrema ([`solve_stick_cycle_unlocated`]):
    /// kept only if its exact return is wholly in stick.
    unlocated: bool,
    /// Returns of the trajectory since it was found.
    returns: usize,
    /// The trajectory's deviation from `zf` one period ago.
    e_prev: Option<[f64; 4]>,
    /// Periods in a row whose deviation followed the linearisation.
    passes: usize,
    /// The exact section map's images of `zf` over one period (`q` returns) with their
    /// return times ([`verify_candidate`]).
    image: Vec<([f64; 4], f64)>,
}

/// Capture test: the trajectory's deviation `e` from the cycle's section state, one period
/// after `e_prev`, must equal the linearised section map's image `J e_prev` to
/// [`CAPTURE_MISMATCH`] of `|e_prev|` (both scaled by `1 + |zf|`, components `theta, gamma',
/// theta'`), with `|e_prev|` at most [`CAPTURE_RADIUS`], for [`CAPTURE_PASSES`] periods in a
/// row: the trajectory is then where the section map is its linearisation, whose
/// eigenvalues (the Floquet multipliers) are inside the unit circle, so it converges to the
/// cycle. A deviation below [`CAPTURE_CLOSE`] captures at once (closer to an attracting
/// cycle than the repetition tests of direct iteration ever ask).
const CAPTURE_MISMATCH: f64 = 0.1;
/// See [`CAPTURE_MISMATCH`].
const CAPTURE_RADIUS: f64 = 0.5;
/// See [`CAPTURE_MISMATCH`].
const CAPTURE_PASSES: usize = 2;
/// See [`CAPTURE_MISMATCH`].
const CAPTURE_CLOSE: f64 = 1e-6;
/// Periods after which a candidate that has not captured the trajectory is dropped.
const CAPTURE_MAX_PERIODS: usize = 400;

/// What the capture test says after a section return `z` of the trajectory.
#[derive(PartialEq)]
enum Capture {
    Wait,
    Captured,
    Drop,
}

impl Candidate {
    /// The trajectory's next section return `z`.
    fn step(&mut self, z: &[f64; 4]) -> Capture {
        self.returns += 1;
        if self.returns % self.q != 0 {
            return Capture::Wait;
        }
        self.period(z)
    }

    /// The trajectory's section state `z` one period after the last one given.
    fn period(&mut self, z: &[f64; 4]) -> Capture {
        let scale = |i: usize| 1.0 + self.zf[i].abs();
        let mut e = [0.0; 4];
        for i in 1..4 {
            e[i] = z[i] - self.zf[i];
        }
        let norm = |v: &[f64; 4]| (1..4).map(|i| v[i].abs() / scale(i)).fold(0.0, f64::max);
        if norm(&e) <= CAPTURE_CLOSE {
            return Capture::Captured;
        }
        if let Some(ep) = self.e_prev {
            let mut miss: f64 = 0.0;
            for i in 1..4 {
                let pred: f64 = (0..4).map(|j| self.jac[i * 4 + j] * ep[j]).sum();
                miss = miss.max((e[i] - pred).abs() / scale(i));
            }
            let ok = norm(&ep) <= CAPTURE_RADIUS && miss <= CAPTURE_MISMATCH * norm(&ep);
            self.passes = if ok { self.passes + 1 } else { 0 };
            if self.passes >= CAPTURE_PASSES {
                return Capture::Captured;
            }
        }
        self.e_prev = Some(e);
        if self.returns >= CAPTURE_MAX_PERIODS * self.q {
            Capture::Drop
        } else {
            Capture::Wait
        }
    }
}

/// A candidate is kept only if the exact section map ([`exact_section_return`], the
/// integrator of the direct iteration) takes its section state `zf` back to within this of
/// itself over one period ([`section_dist`]): Newton's orbit integration and the exact
/// integrator are two codings of the same flow, and a cycle of one that the other does not
/// repeat is none to capture the trajectory with. Within the repetition test's `tol` the
/// images serve as that test's first period.
const VERIFY_DIST: f64 = 1e-5;

/// What [`verify_candidate`] says.
#[derive(PartialEq)]
enum Verdict {
    /// Its images repeat it ([`VERIFY_DIST`]).
    Kept,
    /// They do not, or leave the section (lift-off).
    Dropped,
    /// A cycle of the stick solve ([`Candidate::unlocated`]) whose exact return leaves
    /// stick: no pure-stick cycle (the located stick solve refused those: the full
    /// shooting is tried instead).
    LeftStick,
}

/// Section states with their return times.
type Images = Vec<([f64; 4], f64)>;

/// The exact section map's images of `z` over `q` returns with their return times, and
/// whether they were wholly in stick; `None` if a return leaves the section.
fn exact_images(
    model: &RigidContactModel,
    z: &[f64; 4],
    q: usize,
    window: f64,
    opts: &ExactOptions,
    stats: &mut Stats,
) -> Result<Option<(Images, bool)>, String> {
    let mut y = *z;
    let mut image = Vec::with_capacity(q);
    let mut all_stick = true;
    for _ in 0..q {
        let r = exact_section_return(model, &y, window, opts).map_err(|e| e.to_string())?;
        *stats += r.stats;
        if r.hit != ExactHit::Section {
            return Ok(None);
        }
        all_stick &= r.all_stick;
        y = r.z;
        image.push((y, r.dt));
    }
    Ok(Some((image, all_stick)))
}

/// [`VERIFY_DIST`]: the images of `c.zf` over one period (`q` returns) stored in `c`
/// (`returns` counts them). Where they repeat it to within [`VERIFY_DIST`] but not to the
/// repetition test's `tol`, `c.zf` is corrected once towards the exact section map's own
/// fixed point, `zf + (I - J)^-1 (P(zf) - zf)` with `J` the candidate's section-map
/// Jacobian (the two integrations' cycles differ by up to 1.5e-6 at Fig. 9's cells `Omega`
/// 9.1045, `mu_o` 0.028838 and `Omega` 9.3533, `mu_o` 0.022879, multipliers of modulus
/// 0.99: the repetition test then waited some 300-400 returns for the iteration to cross
/// that distance), and the corrected state kept if its images repeat it better.
#[allow(clippy::too_many_arguments)]
fn verify_candidate(
    model: &RigidContactModel,
    c: &mut Candidate,
    window: f64,
    opts: &ExactOptions,
    tol: f64,
    stats: &mut Stats,
    returns: &mut usize,
) -> Result<Verdict, String> {
    *returns += c.q;
    let Some((mut image, all_stick)) = exact_images(model, &c.zf, c.q, window, opts, stats)? else {
        return Ok(Verdict::Dropped);
    };
    if c.unlocated && !all_stick {
        return Ok(Verdict::LeftStick);
    }
    let mut dist = section_dist(&image[c.q - 1].0, &c.zf);
    if dist > VERIFY_DIST {
        return Ok(Verdict::Dropped);
    }
    if dist > tol {
        if let Some(zc) = exact_fixed_point(model, c, &image[c.q - 1].0) {
            *returns += c.q;
            if let Some((im, st)) = exact_images(model, &zc, c.q, window, opts, stats)? {
                let d = section_dist(&im[c.q - 1].0, &zc);
                if d < dist && (st || !c.unlocated) {
                    (c.zf, image, dist) = (zc, im, d);
                }
            }
        }
    }
    debug_assert!(dist <= VERIFY_DIST);
    c.image = image;
    Ok(Verdict::Kept)
}

/// One Newton step on the exact section map `P` from the candidate's section state:
/// `zf + (I - J)^-1 (y - zf)`, `y = P(zf)` (the last of its `q` images), `J` the section
/// map's Jacobian of the candidate (components `theta, gamma', theta'`); `gamma'` the
/// rolling velocity again if the section point sticks.
fn exact_fixed_point(model: &RigidContactModel, c: &Candidate, y: &[f64; 4]) -> Option<[f64; 4]> {
    let mut a = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            a[i * 3 + j] = if i == j { 1.0 } else { 0.0 } - c.jac[(i + 1) * 4 + j + 1];
        }
    }
    let r: Vec<f64> = (1..4).map(|i| y[i] - c.zf[i]).collect();
    let d = solve_dense(&a, &r, 3)?;
    let mut zc = c.zf;
    for i in 0..3 {
        zc[i + 1] += d[i];
    }
    if c.stick_start {
        let p = model.params();
        zc[2] = -(p.omega + zc[3]) * p.r_over_delta;
    }
    zc.iter().all(|v| v.is_finite()).then_some(zc)
}

/// A captured candidate: the history restarts at the cycle's own section state followed by
/// its images under the exact section map ([`verify_candidate`]), so the repetition test
/// compares those with it (one period of returns, already integrated). Returns the state to
/// iterate on from (the last image).
fn restart_at(
    c: Candidate,
    hist: &mut Vec<[f64; 4]>,
    dts: &mut Vec<f64>,
    shooting: &mut Option<BackwardInfo>,
) -> [f64; 4] {
    hist.clear();
    dts.clear();
    hist.push(c.zf);
    dts.push(c.info.period / c.q as f64);
    for (y, dt) in &c.image {
        hist.push(*y);
        dts.push(*dt);
    }
    *shooting = Some(c.info);
    hist[hist.len() - 1]
}

/// Smallest Newton step tolerance of the shooting (relative to `1 + |u|`; the orbit
/// integration's `rtol` limits the fixed point anyway).
const NEWTON_TOL: f64 = 1e-10;

/// The backward-whirl cycle with exact friction: direct iteration of the drive-phase
/// section map ([`exact_section_return`]), then one period sampled with the mode history.
fn exact_cycle_from(p: &Params, z0: &[f64], s: &BackwardSettings) -> Result<BackwardCycle, String> {
    let st = &s.steady;
    let model = RigidContactModel::new(*p).map_err(|e| e.to_string())?;
    let opts = ExactOptions {
        ode: Options {
            rtol: st.rtol,
            atol: st.atol,
            max_steps: st.max_steps,
            ..Options::default()
        },
        method: Method::Dop853,
        ..ExactOptions::default()
    };
    if z0.len() != 4 {
        return Err(format!("the rigid model needs 4 values, got {}", z0.len()));
    }
    let mut z = [z0[0], z0[1], z0[2], z0[3]];
    // A start on the section (`psi = 0`, as the rolling start) is the trajectory's 0th
    // section state, while no window without a crossing has cleared the history.
    let start = z;
    let mut from_start = z0[0] == 0.0;
    let mut t = 0.0;
    let mut stats = Stats::default();
    let mut returns = 0usize;
    // Section states and return times since the last window without a crossing.
    let mut hist: Vec<[f64; 4]> = Vec::new();
    let mut dts: Vec<f64> = Vec::new();
    // Returns in a row wholly in stick; Newton tries made, and the cycle it found.
    let mut stick_run = 0usize;
    let triggers: &[f64] = if s.capture {
        &NEWTON_TRIGGERS
    } else {
        &DIRECT_TRIGGERS
    };
    let mut newton_tries = if st.shooting { 0 } else { triggers.len() };
    let mut shooting: Option<BackwardInfo> = None;
    // An attracting cycle from Newton not yet shown to capture the trajectory.
    let mut candidate: Option<Candidate> = None;
    // The shooting integrates at the cycle's own tolerances (the fixed point only seeds
    // the iteration, which checks it to `tol`); Newton stops at 10 rtol.
    let mut orbit_opts = OrbitOptions::default();
    orbit_opts.ode.rtol = st.rtol;
    orbit_opts.ode.atol = st.atol;
    let newton_tol = NEWTON_TOL.max(10.0 * st.rtol);
    let steady_of = |kind: SteadyKind,
                     period: usize,
                     points: Vec<f64>,
                     z: &[f64; 4],
                     cycle_time: f64,
                     t: f64,
                     returns: usize,
                     residual: f64,
                     stats: Stats| Steady {
        kind,
        period,
        points,
        z: z.to_vec(),
        cycle_time,
        t_end: t,
        returns,
        residual,
        newton: false,
        stability: f64::NAN,
        stats,
    };
    let done = |region: BackwardRegion, steady: Steady| BackwardCycle {
        friction_mode: "exact",
        region,
        steady,
        stats: None,
        samples: vec![],
        error: None,
        shooting: None,
    };
    let (period, cycle_time) = loop {
        if t >= st.t_max {
            let pts = hist
                .iter()
                .rev()
                .take(st.max_period)
                .rev()
                .map(|w| w[1])
                .collect();
            let sd = steady_of(
                SteadyKind::Unconverged,
                0,
                pts,
                &z,
                0.0,
                t,
                returns,
                f64::NAN,
                stats,
            );
            return Ok(done(BackwardRegion::Unconverged, sd));
        }
        let window = st.window.min(st.t_max - t).max(1e-9);
        let r = exact_section_return(&model, &z, window, &opts).map_err(|e| e.to_string())?;
        t += r.dt;
        stats += r.stats;
        returns += 1;
        z = r.z;
        match r.hit {
            ExactHit::LiftOff => {
                let sd = steady_of(
                    SteadyKind::LiftOff,
                    0,
                    vec![z[1]],
                    &z,
                    0.0,
                    t,
                    returns,
                    f64::NAN,
                    stats,
                );
                return Ok(done(BackwardRegion::LiftOff, sd));
            }
            ExactHit::Window => {
                candidate = None;
                from_start = false;
                hist.clear();
                dts.clear();
                continue;
            }
            ExactHit::Section => {}
        }
        hist.push(z);
        dts.push(r.dt);
        if t < st.transient {
            continue;
        }
        stick_run = if r.all_stick { stick_run + 1 } else { 0 };
        if let Some(c) = candidate.as_mut() {
            match c.step(&z) {
                Capture::Wait => {}
                Capture::Drop => candidate = None,
                Capture::Captured => {
                    let c = candidate.take().expect("candidate");
                    z = restart_at(c, &mut hist, &mut dts, &mut shooting);
                    newton_tries = triggers.len();
                }
            }
        }
        if candidate.is_none() && newton_tries < triggers.len() {
            let n = hist.len();
            let trigger = triggers[newton_tries];
            let early = trigger.is_infinite();
            let cand = if early {
                ((stick_run >= 3 && newton_tries == 0) || n >= EARLY_RETURNS[newton_tries])
                    .then_some(1)
            } else if stick_run >= 3 && !s.capture {
                Some(1)
            } else {
                (1..=st.max_period).find(|&q| {
                    n >= 2 * q
                        && (0..q).all(|i| {
                            section_dist(&hist[n - 1 - i], &hist[n - 1 - i - q]) <= trigger
                        })
                })
            };
            if let Some(q) = cand.filter(|&q| n >= q) {
                newton_tries += 1;
                let t_guess: f64 = dts[n - q..].iter().sum();
                let window = st.window.min(st.t_max - t).max(1e-9);
                let verify = |c: &mut Candidate, stats: &mut Stats, returns: &mut usize| {
                    verify_candidate(&model, c, window, &opts, st.tol, stats, returns)
                };
                // With the capture test, a trajectory wholly in stick: the cycle in the
                // stick subspace first (2 x 2 variational equations in the drive phase),
                // the full shooting where that fails or its cycle leaves stick.
                let mut full = !(s.capture && stick_run >= q);
                candidate = None;
                if !full {
                    let solve = |stick| {
                        newton_cycle(p, &z, t_guess, q, &orbit_opts, newton_tol, true, stick)
                    };
                    match solve(true) {
                        Err(()) => full = true,
                        Ok(None) => {}
                        Ok(Some(mut c)) => match verify(&mut c, &mut stats, &mut returns)? {
                            Verdict::Kept => candidate = Some(c),
                            Verdict::Dropped => {}
                            Verdict::LeftStick => full = true,
                        },
                    }
                }
                if full {
                    candidate =
                        newton_cycle(p, &z, t_guess, q, &orbit_opts, newton_tol, s.capture, false)
                            .ok()
                            .flatten();
                    if let (true, Some(c)) = (s.capture, candidate.as_mut()) {
                        if verify(c, &mut stats, &mut returns)? != Verdict::Kept {
                            candidate = None;
                        }
                    }
                }
                let pure = candidate
                    .as_ref()
                    .is_some_and(|c| c.info.motion == Motion::PureStick);
                if let (true, true, Some(c)) =
                    (s.capture, pure && stick_run >= n, candidate.as_mut())
                {
                    // A pure-stick cycle and a trajectory wholly in stick (the smooth
                    // stick flow): the trajectory's section states so far, its start on
                    // the section included, one period apart, are its first deviations
                    // from the cycle. (Not so for stick-slip: there the early returns
                    // captured cells whose trajectories later lift off.)
                    let seq: Vec<[f64; 4]> = from_start
                        .then_some(start)
                        .into_iter()
                        .chain(hist.iter().copied())
                        .collect();
                    let m = seq.len();
                    let k = (m / q).min(CAPTURE_PASSES + 1);
                    let seeded = (0..k)
                        .rev()
                        .map(|j| c.period(&seq[m - 1 - j * q]))
                        .any(|r| r == Capture::Captured);
                    if seeded {
                        let c = candidate.take().expect("candidate");
                        z = restart_at(c, &mut hist, &mut dts, &mut shooting);
                        newton_tries = triggers.len();
                    }
                }
                if !s.capture {
                    if let Some(c) = candidate.take() {
                        shooting = Some(c.info);
                        newton_tries = triggers.len();
                        z = c.zf;
                        hist.clear();
                        dts.clear();
                        continue;
                    }
                }
            }
        }
        let n = hist.len();
        let found = (1..=st.max_period).find(|&q| {
            n >= 2 * q
                && (0..q).all(|i| section_dist(&hist[n - 1 - i], &hist[n - 1 - i - q]) <= st.tol)
        });
        if let Some(q) = found {
            break (q, dts[n - q..].iter().sum::<f64>());
        }
    };
    let n_hist = hist.len();
    let residual = section_dist(&hist[n_hist - 1], &hist[n_hist - 1 - period]);
    let points = hist[n_hist - period..].iter().map(|w| w[1]).collect();
    let mut steady = steady_of(
        SteadyKind::Cycle,
        period,
        points,
        &z,
        cycle_time,
        t,
        returns,
        residual,
        stats,
    );
    steady.newton = shooting.is_some();
    steady.stability = shooting
        .as_ref()
        .map_or(f64::NAN, |i| i.floquet.max_modulus());

    // One period sampled from the section state, with the mode history.
    let omega = p.omega;
    let y0 = [z[1] - z[0], z[1], z[2], z[3]];
    let m = (s.samples_per_point * period + 1).max(2);
    let times: Vec<f64> = (0..m)
        .map(|k| (cycle_time * k as f64 / (m - 1) as f64).min(cycle_time))
        .collect();
    // The samples as fixed-size states (what `stick_slip::integrate` stores, without one
    // allocation per sample).
    let mut states: Vec<(f64, [f64; 4])> = Vec::with_capacity(m);
    let mut store = |x: Sample<'_>| {
        if x.event.is_none() {
            states.push((x.t, [x.y[0], x.y[1], x.y[2], x.y[3]]));
        }
    };
    let sol = stick_slip::integrate_observed(
        &model,
        0.0,
        &y0,
        cycle_time,
        &opts,
        &OutputTimes::Times(times),
        &[],
        &mut store,
    )
    .map_err(|e| e.to_string())?;
    steady.stats += sol.stats;
    let mode_at = |tau: f64| {
        sol.modes
            .iter()
            .find(|iv| tau <= iv.t_end)
            .or(sol.modes.last())
            .map_or(Mode::SlipPositive, |iv| iv.mode)
    };
    let samples: Vec<CycleSample> = states
        .iter()
        .map(|&(tau, mut y)| {
            let mode = mode_at(tau);
            if mode == Mode::Stick {
                y[model.stick_index()] = model.rolling_velocity(&y);
            }
            CycleSample {
                tau,
                theta: y[1],
                dtheta: y[3],
                gamma_dot: y[2],
                psi: omega * tau - y[0] + y[1],
                v_rel: if mode == Mode::Stick {
                    0.0
                } else {
                    model.v_rel(&y)
                },
                f_n: stick_slip::normal_force(&model, mode, tau, &y),
                rho: 1.0,
            }
        })
        .collect();
    let mut cs = cycle_stats(&samples, omega, s.stick_tol);
    // Stick from the mode history: time in stick over the period, intervals counted on
    // the periodic sequence (a stick interval across the section point counts once).
    let stick: Vec<_> = sol
        .modes
        .iter()
        .filter(|iv| iv.mode == Mode::Stick && iv.t_end > iv.t_start)
        .collect();
    let all_stick = !sol.modes.is_empty() && sol.modes.iter().all(|iv| iv.mode == Mode::Stick);
    let stick_time: f64 = stick.iter().map(|iv| iv.t_end - iv.t_start).sum();
    cs.stick_fraction = if all_stick {
        1.0
    } else {
        (stick_time / cycle_time).min(1.0)
    };
    let mut intervals = stick.len();
    if !all_stick && intervals > 1 {
        let first = sol.modes.first().map(|iv| iv.mode);
        let last = sol.modes.last().map(|iv| iv.mode);
        if first == Some(Mode::Stick) && last == Some(Mode::Stick) {
            intervals -= 1;
        }
    }
    cs.stick_intervals = if all_stick { 1 } else { intervals };
    let region = if cs.f_n_min < 0.0 {
        BackwardRegion::LiftOff
    } else if all_stick {
        BackwardRegion::PureStick
    } else if stick_time > 0.0 {
        BackwardRegion::StickSlip
    } else {
        BackwardRegion::Slip
    };
    Ok(BackwardCycle {
        friction_mode: "exact",
        region,
        steady,
        stats: Some(cs),
        samples,
        error: None,
        shooting,
    })
}
