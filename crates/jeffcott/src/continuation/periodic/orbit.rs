//! One orbit segment of the rigid model with exact friction, mode by mode, with its
//! derivative: the flow map `z(t1)` of `z(0) = z0` and, optionally, `Phi = dz(t1)/dz0`
//! assembled from the variational equations of each mode's field and a saltation matrix at
//! each switch (Leine & Nijmeijer, *Dynamics and Bifurcations of Non-Smooth Mechanical
//! Systems*, Sect. 3.4; di Bernardo et al., *Piecewise-smooth Dynamical Systems*, Sect. 2.5).
//!
//! At a switch on the surface `h(z) = v_rel(z) = 0` from the field `f-` to `f+`, reached
//! at `t*` (the event time depends on `z0`), the saltation matrix is
//!
//! ```text
//! S = I + (f+(z*) - f-(z*)) grad h^T / (grad h . f-(z*))
//! ```
//!
//! - slip reversal (a crossing): `f+` the other slip field;
//! - entering stick: `f+` the stick field, tangent to the surface (`grad h . f+ = 0`), so
//!   `grad h^T S = 0`: `S` maps every perturbation into the surface, where the stick
//!   field's variational equations (the reduced field embedded, `d gamma' = -(R/delta) d
//!   theta'`) carry it;
//! - leaving stick (`|mu_needed|` reaching `mu_o`): the slip field with `mu = +-mu_o` at
//!   `v_rel = 0` equals the stick field with `mu_needed = +-mu_o`, so `S = I`.
//!
//! Along the way the extrema of `F_n`, `theta` and `gamma - Omega tau` are located as events
//! (`dF_n/dtau`, `theta'`, `gamma' - Omega` through zero), so the orbit's smallest normal
//! force and its amplitudes are located values, not samples. `F_n` jumps at a slip
//! reversal (it depends on `mu`): both sides are counted.

use super::field::RigidField;
use super::variational::{augmented_start, mat_mul, SmoothField};
use crate::dynamics::frame::PsiFrame;
use crate::ode::{
    dop853::Dop853, integrate, Direction, Event, EventAction, Options, OutputTimes, Termination,
};
use crate::stick_slip::{decide, initial_mode, Mode};

/// Switches at (nearly) the same time before the orbit is declared a Zeno point.
const MAX_SAME_TIME: usize = 16;

/// Settings of an orbit integration.
#[derive(Clone, Debug)]
pub struct OrbitOptions {
    /// DOP853 tolerances (`h_max` bounds the step so that no two extrema of one quantity
    /// fall in one step: events are never stepped over).
    pub ode: Options,
    /// Largest number of mode switches.
    pub max_switches: usize,
    /// Longest integration time accepted: a Newton iterate far off (a period of 1e6 from
    /// a diverging step) fails at once instead of integrating for minutes.
    pub max_time: f64,
    /// Largest number of DOP853 steps over the whole orbit (all segments; checked after
    /// each segment): an orbit that needs more fails. Default `u64::MAX` (no bound). A
    /// Newton iterate far off (states of order 1e3 in contact: a stiff contact force,
    /// millions of steps) then fails at once; an orbit within the bound is integrated
    /// exactly as without it (the bound only decides whether it fails).
    pub max_total_steps: u64,
}

impl Default for OrbitOptions {
    fn default() -> Self {
        OrbitOptions {
            ode: Options {
                rtol: 1e-11,
                atol: 1e-12,
                h_max: 0.1,
                max_steps: 1_000_000,
                ..Options::default()
            },
            max_switches: 1000,
            max_time: 100.0,
            max_total_steps: u64::MAX,
        }
    }
}

/// A mode switch met on the orbit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Switch {
    /// Time.
    pub t: f64,
    /// Mode before.
    pub from: Mode,
    /// Mode after.
    pub to: Mode,
}

/// Extrema over the orbit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extrema {
    /// Smallest `F_n`.
    pub f_n_min: f64,
    /// Smallest and largest twist.
    pub theta: (f64, f64),
    /// Smallest and largest `gamma - Omega tau = theta - psi`.
    pub gamma_rot: (f64, f64),
}

impl Extrema {
    fn new() -> Self {
        Extrema {
            f_n_min: f64::INFINITY,
            theta: (f64::INFINITY, f64::NEG_INFINITY),
            gamma_rot: (f64::INFINITY, f64::NEG_INFINITY),
        }
    }
    fn f_n(&mut self, v: f64) {
        self.f_n_min = self.f_n_min.min(v);
    }
    fn angles(&mut self, z: &[f64]) {
        let g = z[1] - z[0];
        self.theta = (self.theta.0.min(z[1]), self.theta.1.max(z[1]));
        self.gamma_rot = (self.gamma_rot.0.min(g), self.gamma_rot.1.max(g));
    }
}

/// The end of an orbit integration.
#[derive(Clone, Debug)]
pub struct OrbitEnd {
    /// `z(t1)` (in stick, `gamma'` the rolling velocity).
    pub z: [f64; 4],
    /// `dz(t1)/dz0`, row-major `4 x 4`, when asked for.
    pub phi: Option<[f64; 16]>,
    /// The field at `z(t1)` in the final mode.
    pub f: [f64; 4],
    /// Mode at the start.
    pub mode_start: Mode,
    /// Mode at the end.
    pub mode_end: Mode,
    /// The switches in time order.
    pub switches: Vec<Switch>,
    /// The extrema (over `[0, t1]`, ends included).
    pub extrema: Extrema,
    /// DOP853 steps over all segments.
    pub steps: u64,
    /// Where the smallest `F_n` is attained, if at an interior minimum (an `f_n-min`
    /// event strictly below the values at the ends and at every switch): the derivative
    /// of `f_n_min` in `z0` is then `grad F_n(z*) Phi(t*)` (envelope theorem).
    pub f_n_min_at: Option<FnMinAt>,
    /// The crossings of the section `gamma' = Omega` (extrema of `gamma - Omega tau`) met
    /// inside slip segments, in time order: other starts for the same orbit.
    pub sections: Vec<SectionCrossing>,
    /// Every interior local minimum of `F_n` (`f_n-min` events): `(t, F_n)` in time order.
    pub f_n_minima: Vec<(f64, f64)>,
}

/// An interior minimum of `F_n` on an orbit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FnMinAt {
    /// Time.
    pub t: f64,
    /// The state there (as its mode sees it).
    pub z: [f64; 4],
    /// The mode there.
    pub mode: Mode,
    /// `dz(t)/dz0` there (row-major), when the run was variational.
    pub phi: Option<[f64; 16]>,
}

/// A crossing of `gamma' = Omega` inside a slip segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectionCrossing {
    /// Time.
    pub t: f64,
    /// The state there.
    pub z: [f64; 4],
}

/// One mode's field as a [`SmoothField`] (for the variational equations), optionally
/// reversed in time (`-f`).
struct ModeField<'a> {
    field: &'a RigidField,
    mode: Mode,
    sign: f64,
}

impl SmoothField for ModeField<'_> {
    fn dim(&self) -> usize {
        4
    }
    #[inline]
    fn eval(&self, _t: f64, z: &[f64], f: &mut [f64], jac: &mut [f64]) {
        self.field.jacobian(self.mode, z, f, jac);
        if self.sign < 0.0 {
            f.iter_mut().for_each(|v| *v = -*v);
            jac.iter_mut().for_each(|v| *v = -*v);
        }
    }
}

/// The field alone (no variational equations), optionally reversed.
struct ModeValue<'a> {
    field: &'a RigidField,
    mode: Mode,
    sign: f64,
}

impl crate::ode::OdeSystem for ModeValue<'_> {
    fn dim(&self) -> usize {
        4
    }
    #[inline]
    fn rhs(&self, _t: f64, z: &[f64], dz: &mut [f64]) {
        let f = self.field.value(self.mode, z).0;
        for i in 0..4 {
            dz[i] = self.sign * f[i];
        }
    }
}

/// Integrate one mode's field (reversed if `dir < 0`) from `x` over `[t, t1]` with events.
#[allow(clippy::too_many_arguments)]
fn run_mode(
    field: &RigidField,
    mode: Mode,
    dir: f64,
    variational: bool,
    t: f64,
    x: &[f64],
    t1: f64,
    opts: &Options,
    events: &[Event<'_>],
) -> Result<crate::ode::Solution, String> {
    let res = if variational {
        integrate(
            &mut Dop853::new(),
            &super::variational::Augmented {
                field: &ModeField {
                    field,
                    mode,
                    sign: dir,
                },
            },
            t,
            x,
            t1,
            opts,
            &OutputTimes::None,
            events,
        )
    } else {
        integrate(
            &mut Dop853::new(),
            &ModeValue {
                field,
                mode,
                sign: dir,
            },
            t,
            x,
            t1,
            opts,
            &OutputTimes::None,
            events,
        )
    };
    res.map_err(|e| format!("orbit integration in {} failed: {e}", mode.name()))
}

/// Integrate the rigid model with exact friction from `z0` over `[0, t1]`, with the
/// derivative `dz(t1)/dz0` if `variational`. Fails (with the reason) on a solver failure,
/// a Zeno point, too many switches, or an orbit that starts on the switching surface.
///
/// A slip segment also stops at every minimum of `s v_rel` (`d(s v_rel)/dtau` rising
/// through 0): a dip of `v_rel` through 0 and back within one step shows no sign change
/// at the step ends and would be stepped over. If `s v_rel < 0` at the minimum, the
/// crossing before it is located by integrating back (the field reversed) to
/// `s v_rel = 0`, and everything recorded past it is discarded. A stick segment likewise
/// stops at every maximum of `|mu_needed|`: an excursion above `mu_o` and back within one
/// step (a short stick exit, longer steps at larger Omega) is located the same way.
pub fn integrate_orbit(
    field: &RigidField,
    z0: &[f64; 4],
    t1: f64,
    variational: bool,
    opts: &OrbitOptions,
) -> Result<OrbitEnd, String> {
    let mode_start = initial_mode(field.model(), 0.0, &PsiFrame::to_model(z0));
    if mode_start == Mode::Stick {
        return Err("the orbit starts in stick (v_rel = 0): shoot from a slip state".into());
    }
    integrate_orbit_any_start(field, z0, t1, variational, opts)
}

/// An error unless the integration time `t1` is positive, finite and at most
/// [`OrbitOptions::max_time`].
pub(crate) fn check_time(t1: f64, opts: &OrbitOptions) -> Result<(), String> {
    if !(t1 > 0.0 && t1.is_finite()) {
        return Err(format!(
            "the integration time must be positive and finite, got {t1}"
        ));
    }
    if t1 > opts.max_time {
        return Err(format!(
            "the integration time {t1:.6e} exceeds max_time = {:e}",
            opts.max_time
        ));
    }
    Ok(())
}

/// An error if `steps` (so far, by `tau = t`) exceed [`OrbitOptions::max_total_steps`].
fn too_many_steps(steps: u64, t: f64, opts: &OrbitOptions) -> Result<(), String> {
    if steps > opts.max_total_steps {
        return Err(format!(
            "more than max_total_steps = {} DOP853 steps by tau = {t:.9e}",
            opts.max_total_steps
        ));
    }
    Ok(())
}

/// [`integrate_orbit`] from any start, stick included. From a start in stick `Phi(0) = I`
/// and the stick field ignores `gamma'`, so the `gamma'` column of `Phi` carries no
/// information: the caller projects the start onto the surface (`Phi P`, `P d z =` the
/// perturbation with `d gamma' = -(R/delta) d theta'`), as the backward-whirl shooting does
/// ([`crate::continuation::backward`]).
pub fn integrate_orbit_any_start(
    field: &RigidField,
    z0: &[f64; 4],
    t1: f64,
    variational: bool,
    opts: &OrbitOptions,
) -> Result<OrbitEnd, String> {
    check_time(t1, opts)?;
    let model = field.model();
    let mode_start = initial_mode(model, 0.0, &PsiFrame::to_model(z0));
    let omega = field.params().omega;
    let mu_o = field.params().mu_o();
    let g = field.grad_v_rel();
    let mut x = if variational {
        augmented_start(z0)
    } else {
        z0.to_vec()
    };
    let (mut t, mut mode) = (0.0, mode_start);
    let mut switches = Vec::new();
    let mut ext = Extrema::new();
    ext.angles(z0);
    ext.f_n(field.value(mode, z0).1);
    let (mut steps, mut same_time) = (0u64, 0usize);
    let mut min_at: Option<FnMinAt> = None;
    let mut sections = Vec::new();
    let mut minima = Vec::new();
    // A value of F_n not at an interior minimum: if it is the smallest so far, the
    // minimum is not an interior one.
    let plain = |ext: &mut Extrema, at: &mut Option<FnMinAt>, v: f64| {
        if v < ext.f_n_min {
            *at = None;
        }
        ext.f_n(v);
    };
    loop {
        let m = mode;
        let sign = if m == Mode::SlipNegative { -1.0 } else { 1.0 };
        let switch_g = move |_: f64, x: &[f64]| {
            if m == Mode::Stick {
                mu_o - field.value(Mode::Stick, x).2.abs()
            } else {
                sign * field.v_rel(x)
            }
        };
        // The field at the last state asked for: the driver evaluates every event at the
        // same state, and two of them need the field there (the same numbers, once).
        let memo = std::cell::Cell::new(([f64::NAN; 4], [0.0; 4]));
        let field_at = |x: &[f64]| -> [f64; 4] {
            let (k, f) = memo.get();
            if k[..] == x[..4] {
                return f;
            }
            let f = field.value(m, x).0;
            memo.set(([x[0], x[1], x[2], x[3]], f));
            f
        };
        // Rising through 0 at a minimum of `s v_rel` in slip and at a maximum of
        // `|mu_needed|` in stick: where the switching function has its extremum, so that
        // a crossing and return within one step is not stepped over.
        let vmin_g = |_: f64, x: &[f64]| {
            let f = field_at(x);
            if m == Mode::Stick {
                let (mu, rate) = field.mu_rate_along(m, x, &f);
                -mu.signum() * rate
            } else {
                sign * (0..4).map(|i| g[i] * f[i]).sum::<f64>()
            }
        };
        let events = [
            Event::new("switch", Direction::Falling, switch_g).with_action(EventAction::Stop),
            Event::new("switch-extremum", Direction::Rising, vmin_g).with_action(EventAction::Stop),
            Event::new("f_n-min", Direction::Rising, |_, x: &[f64]| {
                field.f_n_rate_along(m, x, &field_at(x))
            }),
            Event::new("theta-extremum", Direction::Either, |_, x: &[f64]| x[3]),
            Event::new("gamma-extremum", Direction::Either, move |_, x: &[f64]| {
                field.effective(m, x)[2] - omega
            }),
        ];
        let sol = run_mode(field, m, 1.0, variational, t, &x, t1, &opts.ode, &events)?;
        steps += sol.stats.steps;
        too_many_steps(steps, t, opts)?;
        let mut t_new = sol.t_final;
        x = sol.y_final;
        let mut z = field.effective(m, &x[..4]);
        let mut at_switch = sol.termination == Termination::Event(0);
        // Below -tiny: a real dip (a segment leaving stick starts at v_rel = 0 with
        // d v_rel/dtau = 0 and may sit a rounding error below it at its first minimum).
        let tiny = 1e-10 * (1.0 + (omega * field.params().r_over_delta).abs());
        let crossed = if m == Mode::Stick {
            mu_o - field.value(m, &z).2.abs() < -1e-12 * mu_o.max(1e-300)
        } else {
            sign * field.v_rel(&z) < -tiny
        };
        if sol.termination == Termination::Event(1) && crossed {
            // A dip through v_rel = 0 (slip), or an excursion of |mu_needed| above mu_o
            // (stick), inside one step: back to the crossing.
            let back = [Event::new("switch-back", Direction::Rising, switch_g)
                .with_action(EventAction::Stop)];
            let bsol = run_mode(
                field,
                m,
                -1.0,
                variational,
                0.0,
                &x,
                t_new - t,
                &opts.ode,
                &back,
            )?;
            steps += bsol.stats.steps;
            too_many_steps(steps, t, opts)?;
            if bsol.termination != Termination::Event(0) {
                return Err(format!("lost the switch before tau = {t_new:.9e}"));
            }
            t_new -= bsol.t_final;
            x = bsol.y_final;
            z = field.effective(m, &x[..4]);
            at_switch = true;
        }
        for ev in sol.events.iter().filter(|e| e.t <= t_new) {
            let ze = field.effective(m, &ev.y[..4]);
            match ev.index {
                2 => {
                    let v = field.value(m, &ze).1;
                    minima.push((ev.t, v));
                    if v < ext.f_n_min {
                        min_at = Some(FnMinAt {
                            t: ev.t,
                            z: ze,
                            mode: m,
                            phi: (variational && ev.y.len() >= 20).then(|| {
                                let mut p = [0.0; 16];
                                p.copy_from_slice(&ev.y[4..20]);
                                p
                            }),
                        });
                    }
                    ext.f_n(v);
                }
                3 => ext.angles(&ze),
                4 => {
                    ext.angles(&ze);
                    if m != Mode::Stick {
                        sections.push(SectionCrossing { t: ev.t, z: ze });
                    }
                }
                _ => {}
            }
        }
        x[..4].copy_from_slice(&z);
        ext.angles(&z);
        plain(&mut ext, &mut min_at, field.value(m, &z).1);
        if sol.termination == Termination::Completed {
            break;
        }
        same_time = if t_new - t <= 1e-12 * t_new.abs().max(1.0) {
            same_time + 1
        } else {
            0
        };
        if same_time > MAX_SAME_TIME {
            return Err(format!(
                "Zeno point: repeated mode switches at tau = {t_new:.9e}"
            ));
        }
        t = t_new;
        if !at_switch {
            continue; // a minimum of v_rel on the right side: go on in the same mode
        }
        let next = next_mode(field, m, &z);
        if next == m {
            continue; // touched the surface and stayed (grazing the switch): same mode
        }
        switches.push(Switch {
            t,
            from: m,
            to: next,
        });
        if switches.len() > opts.max_switches {
            return Err(format!(
                "more than {} mode switches by tau = {t:.9e}",
                opts.max_switches
            ));
        }
        let z_new = field.effective(next, &z);
        if variational && m != Mode::Stick {
            let s = saltation(field, m, next, &z);
            let phi = mat_mul(&s, &x[4..], 4);
            x[4..].copy_from_slice(&phi);
        }
        x[..4].copy_from_slice(&z_new);
        plain(&mut ext, &mut min_at, field.value(next, &z_new).1);
        mode = next;
    }
    let zf = [x[0], x[1], x[2], x[3]];
    let phi = variational.then(|| {
        let mut p = [0.0; 16];
        p.copy_from_slice(&x[4..20]);
        p
    });
    Ok(OrbitEnd {
        z: zf,
        phi,
        f: field.value(mode, &zf).0,
        mode_start,
        mode_end: mode,
        switches,
        extrema: ext,
        steps,
        f_n_min_at: min_at,
        sections,
        f_n_minima: minima,
    })
}

/// The mode after a located switch from `from` at `z`: the Filippov decision
/// ([`decide`]), except that a stick segment ended by its switching function (`|mu_needed|`
/// reached `mu_o`, forward or located by integrating back) leaves stick in the direction of
/// `mu_needed`. The event watches the field's own `mu_needed`; `decide` computes it again
/// from the model, and at the located exit the two sit on either side of `mu_o` by a
/// rounding error (`|mu_o - |mu_needed|| ~ 1e-17`, the bracket's far side being `<= mu_o`
/// when the crossing was located backwards): `decide` then says stick, the segment would go
/// on from `|mu_needed| = mu_o` where its switching function is 0 (no sign, so its crossing
/// is no event) and the exit would be lost. (`crate::stick_slip` uses one `mu_needed` for
/// both, for the same reason.)
fn next_mode(field: &RigidField, from: Mode, z: &[f64; 4]) -> Mode {
    let d = decide(field.model(), 0.0, &PsiFrame::to_model(z), from);
    if from == Mode::Stick && d == Mode::Stick {
        if field.value(Mode::Stick, z).2 >= 0.0 {
            Mode::SlipPositive
        } else {
            Mode::SlipNegative
        }
    } else {
        d
    }
}

/// The saltation matrix `I + (f+ - f-) grad h^T / (grad h . f-)` of a switch on
/// `v_rel = 0` from mode `from` (a slip mode) to `to` at `z`.
pub fn saltation(field: &RigidField, from: Mode, to: Mode, z: &[f64]) -> [f64; 16] {
    let fm = field.value(from, z).0;
    let fp = field.value(to, &field.effective(to, z)).0;
    let g = field.grad_v_rel();
    let den: f64 = (0..4).map(|i| g[i] * fm[i]).sum();
    let mut s = [0.0; 16];
    for i in 0..4 {
        s[i * 4 + i] = 1.0;
        for j in 0..4 {
            s[i * 4 + j] += (fp[i] - fm[i]) * g[j] / den;
        }
    }
    s
}
