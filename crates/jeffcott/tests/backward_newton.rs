//! Oracles for the backward-whirl Newton shooting with exact friction (issue 13, item 1):
//! the multipliers against finite differences of the non-smooth section map computed by
//! the independent event-driven integrator (`stick_slip`), the Newton cycle against long
//! direct iteration, and the saltation matrices at stick entry and exit against the closed
//! form of a mass on a belt.

use jeffcott::continuation::backward::saltation::{saltation_matrix, stick_exit_saltation};
use jeffcott::continuation::backward::{solve_cycle, Motion};
use jeffcott::continuation::periodic::field::RigidField;
use jeffcott::continuation::periodic::orbit::{saltation, OrbitOptions};
use jeffcott::dynamics::backward::{backward_cycle, BackwardRegion, BackwardSettings};
use jeffcott::ode::{Direction, Event, EventAction, Options, OutputTimes};
use jeffcott::stability::eigenvalues;
use jeffcott::stick_slip::{self, End, ExactOptions, Mode};
use jeffcott::{Params, RigidContactModel, SignModel};
use std::f64::consts::TAU;

fn exact(omega: f64, mu_o: f64) -> Params {
    let mut p = Params::default().with_mu_o(mu_o);
    p.omega = omega;
    p.friction.sign = SignModel::Exact;
    p
}

/// Direct iteration to a tight repetition test (section states to 1e-11, DOP853 at
/// rtol 1e-12), without Newton.
fn direct(p: &Params) -> jeffcott::dynamics::backward::BackwardCycle {
    let mut s = BackwardSettings::default();
    s.steady.shooting = false;
    s.steady.rtol = 1e-12;
    s.steady.atol = 1e-13;
    s.steady.tol = 1e-11;
    s.steady.t_max = 2e4;
    backward_cycle(p, &s)
}

/// The section map `(theta, gamma', theta') -> ` the same after `q` turns of `psi`, by the
/// event-driven stick-slip integrator (not the shooting's orbit integrator).
fn section_map(p: &Params, z: [f64; 3], q: usize) -> [f64; 3] {
    let model = RigidContactModel::new(*p).unwrap();
    let omega = p.omega;
    let target = TAU * q as f64;
    let ev = Event::new("psi", Direction::Rising, move |t, y: &[f64]| {
        omega * t - y[0] + y[1] - target
    })
    .with_action(EventAction::Stop);
    let opts = ExactOptions {
        ode: Options {
            rtol: 1e-13,
            atol: 1e-14,
            ..Options::default()
        },
        ..ExactOptions::default()
    };
    let y0 = [z[0], z[0], z[1], z[2]];
    let sol =
        stick_slip::integrate(&model, 0.0, &y0, 50.0, &opts, &OutputTimes::None, &[ev]).unwrap();
    assert_eq!(sol.end, End::Event(0));
    let y = &sol.y_final;
    [y[1], y[2], y[3]]
}

/// Eigenvalues sorted by modulus then imaginary part.
fn sorted_eigs(m: &[f64], n: usize) -> Vec<(f64, f64)> {
    let e = eigenvalues(m, n);
    let mut v: Vec<(f64, f64)> = e.re.into_iter().zip(e.im).collect();
    v.sort_by(|a, b| {
        b.0.hypot(b.1)
            .total_cmp(&a.0.hypot(a.1))
            .then(b.1.total_cmp(&a.1))
    });
    v
}

/// A converged Newton cycle from the direct iteration's last section state.
fn newton_from_direct(
    p: &Params,
) -> (
    jeffcott::dynamics::backward::BackwardCycle,
    jeffcott::continuation::backward::shooting::SolvedCycle,
) {
    let d = direct(p);
    assert!(
        matches!(
            d.region,
            BackwardRegion::StickSlip | BackwardRegion::PureStick
        ),
        "{:?} {:?}",
        d.region,
        d.error
    );
    let z = [d.steady.z[0], d.steady.z[1], d.steady.z[2], d.steady.z[3]];
    let c = solve_cycle(
        p,
        &z,
        d.steady.cycle_time,
        d.steady.period,
        &OrbitOptions::default(),
        1e-10,
    )
    .unwrap();
    (d, c)
}

/// Period and stick fraction of the Newton cycle equal those of direct iteration to 1e-8;
/// the trivial multiplier is 1 to 1e-8. Points: Fig. 10's stick-slip cycle (section point
/// in slip or stick, whichever it is), a period-2 stick-slip cycle, a pure-stick cycle.
#[test]
fn newton_cycle_matches_direct_iteration() {
    for (w, mu, motion) in [
        (0.66, 0.054, Motion::StickSlip),
        (0.35, 0.1, Motion::StickSlip),
        (1.0, 0.1, Motion::PureStick),
    ] {
        let p = exact(w, mu);
        let (d, c) = newton_from_direct(&p);
        let st = d.stats.unwrap();
        assert_eq!(c.info.motion, motion, "{w} {mu}");
        // Direct iteration converged to 1e-11 in the section states with rtol 1e-12; the
        // period from located section events and the stick time from located switches
        // (both to round-off of the event location): 1e-8 is the bound, with two
        // orders to spare over the direct iteration's own convergence.
        assert!(
            (c.info.period - d.steady.cycle_time).abs() < 1e-8,
            "{w} {mu}: period {} vs {}",
            c.info.period,
            d.steady.cycle_time
        );
        assert!(
            (c.info.stick_fraction - st.stick_fraction).abs() < 1e-8,
            "{w} {mu}: stick fraction {} vs {}",
            c.info.stick_fraction,
            st.stick_fraction
        );
        // The trivial multiplier (M f = f): exact in exact arithmetic, here to the orbit's
        // integration error (rtol 1e-11) amplified by the period.
        assert!(
            c.info.floquet.trivial_error() < 1e-8,
            "{w} {mu}: trivial {}",
            c.info.floquet.trivial_error()
        );
        assert!(
            c.info.floquet.max_modulus() < 1.0,
            "attracting: direct iteration reached it"
        );
    }
}

/// The non-trivial multipliers (monodromy from variational matrices and saltation
/// matrices) equal the eigenvalues of a central-difference Jacobian of the section map
/// computed by the event-driven integrator, to 1e-6, on cycles with stick entry, stick exit
/// and (Fig. 10) a section point in slip.
#[test]
fn multipliers_match_finite_differences_of_the_return_map() {
    for (w, mu) in [(0.66, 0.054), (0.35, 0.1), (1.0, 0.1)] {
        let p = exact(w, mu);
        let (_, c) = newton_from_direct(&p);
        assert!(c.info.modes.len() > 1 || c.info.motion == Motion::PureStick);
        let q = c.info.turns;
        let u = &c.u;
        let stick = c.flow.stick_start;
        // Section coordinates: (theta, gamma', theta') in slip; (theta, theta') in stick,
        // gamma' the rolling velocity.
        let rd = p.r_over_delta;
        let full = |x: &[f64]| -> [f64; 3] {
            if stick {
                [x[0], -(p.omega + x[1]) * rd, x[1]]
            } else {
                [x[0], x[1], x[2]]
            }
        };
        let coords = |z: [f64; 3]| -> Vec<f64> {
            if stick {
                vec![z[0], z[2]]
            } else {
                z.to_vec()
            }
        };
        let x0 = coords([u[1], u[2], u[3]]);
        let n = x0.len();
        // Central differences, h = 1e-5: truncation h^2 |P'''| ~ 1e-10, rounding of the
        // integration (rtol 1e-13) over 2h ~ 1e-8: both well below the 1e-6 asked.
        let h = 1e-5;
        let mut jac = vec![0.0; n * n];
        for j in 0..n {
            let (mut xp, mut xm) = (x0.clone(), x0.clone());
            xp[j] += h;
            xm[j] -= h;
            let (fp, fm) = (
                coords(section_map(&p, full(&xp), q)),
                coords(section_map(&p, full(&xm), q)),
            );
            for i in 0..n {
                jac[i * n + j] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        let fd = sorted_eigs(&jac, n);
        let mut nt = c.info.floquet.nontrivial();
        if stick {
            // The direction off the surface: multiplier 0 exactly (sliding).
            let k = nt
                .iter()
                .position(|m| m.0.hypot(m.1) < 1e-12)
                .expect("a zero multiplier for a section point in stick");
            nt.remove(k);
        }
        assert_eq!(nt.len(), fd.len());
        for (a, b) in nt.iter().zip(&fd) {
            assert!(
                (a.0 - b.0).hypot(a.1 - b.1) < 1e-6,
                "{w} {mu}: multiplier {a:?} vs finite differences {b:?}"
            );
        }
    }
}

/// At the rotor's stick entries the generic formula equals the orbit integrator's
/// saltation matrix; at its stick exits the generic formula with `h = mu_o - |mu_needed|`
/// is the identity (the fields agree there), which is what the monodromy applies.
#[test]
fn rotor_saltation_at_stick_entry_and_exit() {
    let p = exact(0.66, 0.054);
    let (_, c) = newton_from_direct(&p);
    let field = RigidField::new(p).unwrap();
    let (mut entries, mut exits) = (0, 0);
    for (k, &t) in c.info.switch_times.iter().enumerate() {
        let (from, to) = (c.info.modes[k], c.info.modes[k + 1]);
        let z = c.flow.orbit(p.omega, &c.u[..4], t, false).unwrap().z;
        if to == Mode::Stick {
            entries += 1;
            let fm = field.value(from, &z).0;
            let fp = field
                .value(Mode::Stick, &field.effective(Mode::Stick, &z))
                .0;
            let g = field.grad_v_rel();
            let s = saltation_matrix(&fm, &fp, &g);
            let s0 = saltation(&field, from, Mode::Stick, &z);
            for i in 0..16 {
                // Same formula, same inputs: round-off of entries of order 10.
                assert!((s[i] - s0[i]).abs() < 1e-12 * (1.0 + s0[i].abs()), "{i}");
            }
        } else if from == Mode::Stick {
            exits += 1;
            let s = stick_exit_saltation(&field, &z);
            for i in 0..4 {
                for j in 0..4 {
                    let d = s[i * 4 + j] - if i == j { 1.0 } else { 0.0 };
                    // f+ - f- is proportional to mu_o - |mu_needed|, zero at the located
                    // exit to the event tolerance (~1e-12), over a transversal rate.
                    assert!(d.abs() < 1e-8, "exit saltation - I [{i}][{j}] = {d}");
                }
            }
        }
    }
    assert!(entries > 0 && exits > 0, "{entries} entries, {exits} exits");
}

/// Mass on a belt, `x'' = -x - mu N sgn(x' - v_b)`, `v_rel = x' - v_b`, `c = mu_o N`
/// (unit mass and spring). From a slip start below the belt speed the mass moves on a
/// circle about `(c, 0)` until it reaches `x' = v_b` at `x_e = c - sqrt(r^2 - v_b^2)`
/// (stick entry, transversal), sticks (`x' = v_b`) until `x = c` (stick exit: `|mu_needed|
/// = |x|/N` reaches `mu_o`), then slips again, `x = c + v_b sin(t - t_x)`. The closed-form
/// derivative of the state at `T` (past the exit) is `-f(z(T)) grad t_x`; the saltation
/// route is `R(T - t_x) S_exit Phi_stick S_entry R(t_e)`, `R` the slip flow's rotation.
#[test]
fn belt_saltation_at_stick_entry_and_exit_closed_form() {
    let (c, v_b) = (0.3, 0.5);
    let (x0, v0) = (-0.2, -0.4);
    let big_t = 6.0;
    // Closed form of the exit time t_x(x0, v0).
    let exit_time = |x0: f64, v0: f64| -> (f64, f64) {
        // x - c = r cos(t + a), x' = -r sin(t + a).
        let r = (x0 - c).hypot(v0);
        let a = (-v0).atan2(x0 - c);
        // First t > 0 with -r sin(t + a) = v_b and x < c (cos < 0): t + a = pi + asin(v_b/r).
        let mut t_e = std::f64::consts::PI + (v_b / r).asin() - a;
        while t_e <= 0.0 {
            t_e += TAU;
        }
        while t_e > TAU {
            t_e -= TAU;
        }
        let x_e = c + r * (t_e + a).cos();
        (t_e, t_e + (c - x_e) / v_b)
    };
    let (t_e, t_x) = exit_time(x0, v0);
    assert!(t_x < big_t && t_x - t_e > 0.1);
    // Closed-form state after the exit and its field there.
    let s_end = big_t - t_x;
    let f_end = [v_b * s_end.cos(), -v_b * s_end.sin()];
    // grad t_x by central differences of the closed form (h = 1e-6: error h^2 ~ 1e-12).
    let h = 1e-6;
    let g = [
        (exit_time(x0 + h, v0).1 - exit_time(x0 - h, v0).1) / (2.0 * h),
        (exit_time(x0, v0 + h).1 - exit_time(x0, v0 - h).1) / (2.0 * h),
    ];
    let exact = [
        -f_end[0] * g[0],
        -f_end[0] * g[1],
        -f_end[1] * g[0],
        -f_end[1] * g[1],
    ];
    // Saltation route.
    let rot = |t: f64| [t.cos(), t.sin(), -t.sin(), t.cos()];
    let mul = |a: &[f64], b: &[f64]| {
        [
            a[0] * b[0] + a[1] * b[2],
            a[0] * b[1] + a[1] * b[3],
            a[2] * b[0] + a[3] * b[2],
            a[2] * b[1] + a[3] * b[3],
        ]
    };
    let r = (x0 - c).hypot(v0);
    let x_e = c - (r * r - v_b * v_b).sqrt();
    // Entry: h = v_rel = x' - v_b, f- the slip field (x' < v_b side: mu = -mu_o, x'' = -x + c),
    // f+ the stick field (x'' = 0).
    let s_entry = saltation_matrix(&[v_b, -x_e + c], &[v_b, 0.0], &[0.0, 1.0]);
    // Exit at x = c: h = mu_o - |mu_needed| = mu_o - |x|/N, grad h = (-1/N, 0); f- the
    // stick field, f+ the slip field at x = c, x' = v_b (x'' = -c + c = 0).
    let s_exit = saltation_matrix(&[v_b, 0.0], &[v_b, -c + c], &[-1.0, 0.0]);
    for i in 0..4 {
        let id = if i == 0 || i == 3 { 1.0 } else { 0.0 };
        assert!((s_exit[i] - id).abs() < 1e-15, "exit saltation is I");
    }
    // The stick field (x' = v_b, x'' = 0) has zero Jacobian: Phi_stick = I.
    let m = mul(&rot(s_end), &mul(&s_exit, &mul(&s_entry, &rot(t_e))));
    for i in 0..4 {
        // Closed form to round-off; the difference quotient of t_x to ~1e-10.
        assert!(
            (m[i] - exact[i]).abs() < 1e-8,
            "d z(T)/d z0 [{i}]: saltation {} vs closed form {}",
            m[i],
            exact[i]
        );
    }
    // Without the entry saltation the derivative is wrong by O(1): the test can fail.
    let wrong = mul(&rot(s_end), &rot(t_e));
    assert!((0..4).any(|i| (wrong[i] - exact[i]).abs() > 0.1));
}

/// The branch at mu_o = 0.1 from Omega = 2 down: it starts in pure stick, `SS` is located
/// where the pure-stick cycle's largest `|mu_needed|` reaches `mu_o` (test value zero to
/// the engine's location in arclength, 1e-9, times its slope), and `LPC` is the smallest
/// `Omega` of the branch (a fold: the branch turns back there).
#[test]
fn branch_locates_stick_slip_onset_and_fold() {
    use jeffcott::continuation::arclength::Settings;
    use jeffcott::continuation::backward::branch::continue_backward;
    use jeffcott::continuation::periodic::CycleParam;
    let p = exact(2.0, 0.1);
    let set = Settings {
        ds: 0.02,
        ds_max: 0.1,
        max_points: 250,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        ..Settings::default()
    };
    let b = continue_backward(&p, CycleParam::Omega, 2.0, 0.2, &set, 40).unwrap();
    assert_eq!(b.points[0].info.motion, Motion::PureStick);
    let k = b
        .points
        .iter()
        .position(|q| q.label == "SS")
        .expect("an SS point");
    let (ss, before) = (&b.points[k], &b.points[k - 1]);
    assert_eq!(before.info.motion, Motion::PureStick);
    assert_eq!(ss.info.motion, Motion::PureStick);
    // The SS point is the last pure-stick cycle (bisection to 1e-10 in Omega): it needs
    // all the friction there is, max |mu_needed| / mu_o = 1 to the bisection's width
    // times the slope (below 10 here), and so does the cycle 1e-7 above it, reached by
    // natural continuation from the point before (slope times 1e-7).
    assert!(
        (1.0 - ss.info.mu_ratio_max).abs() < 1e-6,
        "{}",
        ss.info.mu_ratio_max
    );
    use jeffcott::continuation::backward::BackwardFlow;
    use jeffcott::continuation::periodic::shooting::{newton_fixed_p, Shooting};
    let flow = BackwardFlow::new(b.base, b.param, b.turns, before.stick_start);
    let w = ss.p + 1e-7 * (before.p - ss.p).signum();
    // Natural continuation in 20 steps from the point before (pure-stick and stick-slip
    // cycles coexist near SS: a far guess may converge to the other one), on the stick
    // field alone (friction limit 1: a Newton iterate that needs more than mu_o = 0.1
    // for an instant does not leave stick), then checked on the ordinary flow.
    let stick_only = BackwardFlow::new(b.base.with_mu_o(1.0), b.param, b.turns, true);
    let mut u = before.u.clone();
    for i in 1..=20 {
        let wi = before.p + (w - before.p) * i as f64 / 20.0;
        u = newton_fixed_p(&Shooting(stick_only.clone()), &u, wi, 1e-10, 12)
            .unwrap()
            .0;
    }
    let info = jeffcott::continuation::backward::shooting::cycle_info(&flow, &u, w).unwrap();
    assert_eq!(info.motion, Motion::PureStick);
    assert!(
        (1.0 - info.mu_ratio_max).abs() < 1e-5,
        "max |mu_needed| / mu_o = {} just above SS",
        info.mu_ratio_max
    );
    // The first stick-slip point after SS slips for more than 1 % of the period (the slip
    // after a tangential stick exit lasts a finite time; docs/backward-whirl.md).
    let next = b.points[k + 1..]
        .iter()
        .find(|q| q.info.motion == Motion::StickSlip)
        .expect("stick-slip after SS");
    assert!(
        next.info.stick_fraction < 0.99,
        "{}",
        next.info.stick_fraction
    );
    let lpc = b
        .points
        .iter()
        .find(|q| q.label == "LPC")
        .expect("an LPC point");
    let w_min = b.points.iter().map(|q| q.p).fold(f64::INFINITY, f64::min);
    assert!(
        (lpc.p - w_min).abs() < 1e-6,
        "LPC {} vs smallest Omega {w_min}",
        lpc.p
    );
    // A fold of cycles has the multiplier +1 (the branch is a saddle-node of cycles there):
    // an independent check of the fold's location (the multipliers of the monodromy with
    // saltation, not the tangent). The stick-slip cycle is stable above the fold and
    // unstable past it.
    let rho = lpc.info.floquet.max_modulus();
    assert!(
        (rho - 1.0).abs() < 1e-6,
        "largest multiplier {rho} at the LPC"
    );
    let k_lpc = b.points.iter().position(|q| q.label == "LPC").unwrap();
    assert!(b.points[k_lpc - 1].info.floquet.max_modulus() < 1.0);
    assert!(b.points[k_lpc + 1].info.floquet.max_modulus() > 1.0);
    // Every point is a cycle in contact; before the fold the branch is stable from the
    // start (attracting pure stick, as direct iteration finds).
    assert!(b.points.iter().all(|q| q.info.f_n_min > 0.0));
    assert!(b.points[0].info.floquet.max_modulus() < 1.0);
    // Past the fold the unstable stick-slip cycle loses its stick interval at GS (located
    // on the slip cycle, min v_rel = 0, between the two points the engine stepped across)
    // and the branch goes on the same way as an unstable slip cycle (both sides unstable:
    // persistence, not the non-smooth fold of the stable cycle below mu_o 0.063).
    let g = b
        .points
        .iter()
        .position(|q| q.label == "GS")
        .expect("a GS point");
    let (a, gs, c) = (&b.points[g - 1], &b.points[g], &b.points[g + 1]);
    assert!(g > k_lpc);
    assert_eq!(
        (a.info.motion, gs.info.motion, c.info.motion),
        (Motion::StickSlip, Motion::Slip, Motion::Slip)
    );
    assert!(a.p < gs.p && gs.p < c.p, "{} {} {}", a.p, gs.p, c.p);
    assert!((gs.p - 0.63173).abs() < 1e-4, "{}", gs.p);
    assert!(a.info.floquet.max_modulus() > 1.0 && c.info.floquet.max_modulus() > 1.0);
}

/// The stick field alone (never leaves stick: the reference for the stick-exit events).
struct StickField<'a>(&'a RigidField);

impl jeffcott::ode::OdeSystem for StickField<'_> {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&self, _t: f64, z: &[f64], dz: &mut [f64]) {
        dz.copy_from_slice(&self.0.value(Mode::Stick, z).0);
    }
}

/// A stick exit whose excursion above `mu_o` is far shorter than one step is located,
/// not stepped over (`periodic::orbit` stops at every maximum of `|mu_needed|` in stick).
/// The pure-stick cycle at `Omega = 3`, `mu_o = 0.3` needs at most `M` (its maxima located
/// on the stick field alone); on the ordinary flow, with steps up to 1 (ten times the
/// default's limit of 0.1) and `mu_o = M (1 - eps)`, the orbit must leave stick
/// just before the largest maximum, at a root of `|mu_needed| = mu_o` of the reference,
/// and with `mu_o = M (1 + eps)` it must not. Down to `eps = 1e-10` (an excursion of
/// relative height 1e-10, lasting about 1e-5 of the period).
#[test]
fn short_stick_exit_inside_one_step_is_located() {
    use jeffcott::continuation::periodic::orbit::integrate_orbit_any_start;
    use jeffcott::ode::{dop853::Dop853, integrate};
    let p = exact(3.0, 0.3);
    let c = backward_cycle(&p, &BackwardSettings::default());
    assert_eq!(c.region, BackwardRegion::PureStick);
    let z = [c.steady.z[0], c.steady.z[1], c.steady.z[2], c.steady.z[3]];
    let s = solve_cycle(
        &p,
        &z,
        c.steady.cycle_time,
        c.steady.period,
        &OrbitOptions::default(),
        1e-10,
    )
    .unwrap();
    let field = RigidField::new(p).unwrap();
    let z0 = field.effective(Mode::Stick, &s.u[..4]);
    let period = s.u[4];
    let tight = Options {
        rtol: 1e-12,
        atol: 1e-13,
        ..Options::default()
    };
    let stick_to = |t: f64| -> [f64; 4] {
        let sol = integrate(
            &mut Dop853::new(),
            &StickField(&field),
            0.0,
            &z0,
            t,
            &tight,
            &OutputTimes::None,
            &[],
        )
        .unwrap();
        [
            sol.y_final[0],
            sol.y_final[1],
            sol.y_final[2],
            sol.y_final[3],
        ]
    };
    let rate = Event::new("mu-extremum", Direction::Either, |_, x: &[f64]| {
        field
            .mu_rate_along(Mode::Stick, x, &field.value(Mode::Stick, x).0)
            .1
    });
    let sol = integrate(
        &mut Dop853::new(),
        &StickField(&field),
        0.0,
        &z0,
        period,
        &tight,
        &OutputTimes::None,
        &[rate],
    )
    .unwrap();
    let mu_of = |x: &[f64]| field.value(Mode::Stick, x).2;
    let (t_max, mu_max) = sol
        .events
        .iter()
        .map(|e| (e.t, mu_of(&e.y)))
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .expect("an interior extremum of mu_needed");
    let m = mu_max.abs();
    assert!(m > mu_of(&z0).abs() && m < 0.3, "{m}");
    let mut opts = OrbitOptions::default();
    opts.ode.h_max = 1.0;
    for eps in [1e-10, 1e-6, 1e-3] {
        let below = RigidField::new(exact(3.0, m * (1.0 - eps))).unwrap();
        let end = integrate_orbit_any_start(&below, &z0, period, false, &opts).unwrap();
        let sw = end.switches.first().expect("the stick exit");
        assert_eq!(sw.from, Mode::Stick);
        let slip = if mu_max > 0.0 {
            Mode::SlipPositive
        } else {
            Mode::SlipNegative
        };
        assert_eq!(sw.to, slip, "eps {eps}");
        assert!(
            sw.t < t_max && t_max - sw.t < 0.05 * period,
            "eps {eps}: {sw:?}"
        );
        // A root of the reference: |mu_needed| = mu_o there to the reference's accuracy
        // (the maximum itself exceeds mu_o by eps, which this tells apart from 1e-6 on).
        let r = mu_of(&stick_to(sw.t)).abs() / (m * (1.0 - eps)) - 1.0;
        assert!(
            r.abs() < 1e-9,
            "eps {eps}: |mu_needed| / mu_o - 1 = {r:e} at the exit"
        );
        let above = RigidField::new(exact(3.0, m * (1.0 + eps))).unwrap();
        let end = integrate_orbit_any_start(&above, &z0, period, false, &opts).unwrap();
        assert!(end.switches.is_empty(), "eps {eps}: {:?}", end.switches);
        assert_eq!(end.mode_end, Mode::Stick);
    }
}
