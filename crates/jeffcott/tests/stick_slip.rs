//! Exact set-valued friction (`stick_slip`): the regularised law approaches it as delta_f
//! grows; a mass on a moving belt has its closed-form stick phase; v_rel is exactly 0 in
//! stick; the number of switches stays bounded; same-time switches end.

mod common;

use common::belt::Belt;
use jeffcott::dynamics::backward::{backward_cycle, BackwardSettings};
use jeffcott::model::ContactModel;
use jeffcott::ode::{Direction, Event, EventAction, OutputTimes};
use jeffcott::simulate::{simulate, ModelKind, SimError, SimulationSpec};
use jeffcott::stick_slip::{integrate, End, ExactOptions, Mode, ModeFields, StickSlipError};
use jeffcott::{FrictionLaw, FullModel, Params, RigidContactModel, SignModel};

fn w2_params(sign: SignModel) -> Params {
    let mut p = Params::default().with_mu_o(0.054);
    p.omega = 0.66;
    p.zeta_t = 0.01;
    p.friction.sign = sign;
    p
}

/// Fig. 10c: pure stick of the rigid model at Omega = 7.98, mu_o = 0.05.
fn stick_params(sign: SignModel) -> Params {
    let mut p = Params::default().with_mu_o(0.05);
    p.omega = 7.98;
    p.zeta_t = 0.01;
    p.friction.sign = sign;
    p
}

fn run(p: Params, model: ModelKind, state: Vec<f64>, t_end: f64, rtol: f64) -> Vec<Vec<f64>> {
    let mut s = SimulationSpec::new(model, p, state);
    s.t_end = t_end;
    s.transient = 0.0;
    s.output_dt = 0.05;
    s.rtol = rtol;
    s.atol = rtol * 1e-2;
    simulate(&s).unwrap().states
}

fn max_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .flat_map(|(u, v)| u.iter().zip(v).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max)
}

/// The regularised solutions converge to the exact one as delta_f grows, at the rates of
/// the regularisation theory with `eps = 1/delta_f`: in pure stick (Fig. 10c) the
/// trajectory stays on the attracting sliding set, where the regularised one follows it at
/// distance O(eps): slope -1; on the stick-slip cycle W2 (Fig. 10a) every stick interval
/// ends where the trajectory leaves the sliding set tangentially (a visible fold), where
/// the regularised solution lags by O(eps^(2/3)) (the fold's blow-up scaling, Kristiansen
/// and Hogan, SIAM J. Appl. Dyn. Syst. 14, 2015): slope -2/3. The slopes are taken over two
/// decades each; 0.05 keeps the two rates (and 1/2) more than 5 tolerances apart.
#[test]
fn regularised_approaches_exact_as_delta_f_grows() {
    for (name, params, state, t_end, rate) in [
        (
            "W2 stick-slip",
            w2_params as fn(SignModel) -> Params,
            vec![0.0, 0.0, -6.6, 0.0],
            40.0,
            -2.0 / 3.0,
        ),
        (
            "Fig. 10c pure stick",
            stick_params,
            vec![0.0, 0.0, -79.8, 0.0],
            10.0,
            -1.0,
        ),
    ] {
        let exact = run(
            params(SignModel::Exact),
            ModelKind::Rigid,
            state.clone(),
            t_end,
            1e-10,
        );
        let mut diffs = Vec::new();
        for delta_f in [1e4, 1e6, 1e8] {
            let reg = run(
                params(SignModel::Regularised { delta_f }),
                ModelKind::Rigid,
                state.clone(),
                t_end,
                1e-10,
            );
            diffs.push(max_diff(&exact, &reg));
        }
        // The rate, as a slope of log diff against log delta_f over each two decades.
        let slopes: Vec<f64> = diffs
            .windows(2)
            .map(|d| (d[1] / d[0]).log10() / 2.0)
            .collect();
        for s in &slopes {
            assert!(
                (s - rate).abs() < 0.05,
                "{name}: slopes {slopes:?}, {diffs:?}"
            );
        }
    }
}

/// The belt oscillator (`common::belt`), belt speed 0.5.
fn belt_at_half(law: FrictionLaw) -> Belt {
    Belt::new(law, 0.5)
}

fn opts(rtol: f64) -> ExactOptions {
    let mut o = ExactOptions::default();
    o.ode.rtol = rtol;
    o.ode.atol = rtol * 1e-2;
    o
}

fn times(t_end: f64, dt: f64) -> OutputTimes {
    OutputTimes::Times((0..=(t_end / dt) as usize).map(|i| i as f64 * dt).collect())
}

/// Coulomb belt from rest on the belt at x0 = 0: stick `x = v_b t` until
/// `t* = mu_o N / (k v_b)`, then slip `x = x_c + (v_b/w) sin(w (t - t*))` around
/// `x_c = mu_o N / k`, which returns tangentially to the stick boundary after each period
/// (|mu_needed| = mu_o exactly there: the same-time switch case) and slips again.
#[test]
fn belt_coulomb_closed_form() {
    let mu_o = 0.3;
    let belt = belt_at_half(FrictionLaw::Coulomb { mu_o });
    let x_c = mu_o * belt.n / belt.k;
    let t_star = x_c / belt.v_b;
    let w = belt.k.sqrt();
    let t_end = t_star + 5.0 * std::f64::consts::TAU;
    let sol = integrate(
        &belt,
        0.0,
        &[0.0, belt.v_b],
        t_end,
        &opts(1e-11),
        &times(t_end, 0.01),
        &[],
    )
    .unwrap();
    assert_eq!(sol.end, End::Completed);
    assert_eq!(sol.modes[0].mode, Mode::Stick);
    // The stick exit is the root of k v_b t - mu_o N, linear in t: located to round-off.
    assert!(
        (sol.modes[0].t_end - t_star).abs() < 1e-12,
        "stick ends at {} vs t* = {t_star}",
        sol.modes[0].t_end
    );
    let mut err: f64 = 0.0;
    for (t, y) in sol.t.iter().zip(&sol.y) {
        let (x, v) = if *t <= t_star {
            (belt.v_b * t, belt.v_b)
        } else {
            let ph = w * (t - t_star);
            (x_c + belt.v_b / w * ph.sin(), belt.v_b * ph.cos())
        };
        err = err.max((y[0] - x).abs()).max((y[1] - v).abs());
        if *t < t_star {
            // Stick: v_rel exactly 0 by construction.
            assert_eq!(belt.v_rel(y), 0.0);
        }
    }
    println!(
        "Coulomb belt: max error {err:.2e}, {} switches, {} segments, modes {:?}",
        sol.switches,
        sol.segments,
        sol.modes.iter().map(|m| m.mode.name()).collect::<Vec<_>>()
    );
    // DOP853 at rtol 1e-11 on a harmonic oscillator: a phase drift of ~rtol per radian over
    // 5 periods (31 radians), ~3e-10 of the amplitude 0.5, plus one located switch per
    // return (each to ~rtol): 1e-8.
    assert!(err < 1e-8, "{err}");
    // At most a stick touch and its exit per grazing return.
    assert!(sol.switches <= 1 + 2 * 5, "{}", sol.switches);
}

/// Cubic (velocity-weakening) belt: a genuine stick-slip cycle. Every stick phase is the
/// closed form `x = x_entry + v_b (t - t_entry)` with `v_rel = 0`, and ends where the
/// spring force reaches the static friction, `k x = mu_o N`.
#[test]
fn belt_cubic_stick_phases() {
    let mu_o = 0.3;
    // Belt speed below v_m: the slip phase stays in the velocity-weakening branch, whose
    // negative damping brings v_rel back to 0.
    let mut belt = belt_at_half(FrictionLaw::Cubic {
        mu_o,
        mu_m: 0.2,
        v_m: 0.5,
    });
    belt.v_b = 0.2;
    let x_c = mu_o * belt.n / belt.k;
    let t_end = 60.0;
    let sol = integrate(
        &belt,
        0.0,
        &[0.0, belt.v_b],
        t_end,
        &opts(1e-11),
        &times(t_end, 0.01),
        &[],
    )
    .unwrap();
    let sticks: Vec<_> = sol.modes.iter().filter(|m| m.mode == Mode::Stick).collect();
    let slips = sol
        .modes
        .iter()
        .filter(|m| m.mode == Mode::SlipNegative)
        .count();
    println!(
        "cubic belt: {} switches, {} stick phases, {slips} slip phases",
        sol.switches,
        sticks.len()
    );
    assert!(sticks.len() >= 5, "{:?}", sol.modes);
    assert!(sol.modes.iter().all(|m| m.mode != Mode::SlipPositive));
    // Bounded: alternating stick and slip, one cycle at least every 2 pi / w.
    assert!(sol.switches <= 2 * sticks.len() as u64);
    let mut checked = 0;
    for st in &sticks {
        let i0 = sol.t.iter().position(|t| *t >= st.t_start).unwrap();
        let x_entry = sol.y[i0][0] - belt.v_b * (sol.t[i0] - st.t_start);
        for (t, y) in sol.t.iter().zip(&sol.y) {
            if *t > st.t_start && *t < st.t_end {
                let x = x_entry + belt.v_b * (t - st.t_start);
                // In stick the position is carried along v_b exactly: round-off only.
                assert!((y[0] - x).abs() < 1e-12, "t = {t}: {} vs {x}", y[0]);
                assert_eq!(belt.v_rel(y), 0.0);
                checked += 1;
            }
        }
        if st.t_end < t_end {
            // Exit at the static friction limit.
            let x_exit = x_entry + belt.v_b * (st.t_end - st.t_start);
            // The exit event k x = mu_o N located on the dense output at rtol 1e-11.
            assert!((x_exit - x_c).abs() < 1e-9, "exit at x = {x_exit}");
        }
    }
    assert!(checked > 100);
}

/// Starting exactly on the stick boundary (`|mu_needed| = mu_o`) decides slip at once;
/// starting a hair inside sticks and leaves at the same time: no loop, no error.
#[test]
fn same_time_switches_terminate() {
    let belt = belt_at_half(FrictionLaw::Coulomb { mu_o: 0.3 });
    for x0 in [0.3, 0.3 - 1e-15, 0.3 - 1e-13] {
        let sol = integrate(
            &belt,
            0.0,
            &[x0, belt.v_b],
            10.0,
            &opts(1e-10),
            &OutputTimes::None,
            &[],
        )
        .unwrap();
        println!("x0 = {x0}: modes {:?}", sol.modes);
        assert!(sol.switches <= 5, "{:?}", sol.modes);
        // Then the slip circle x = x_c + (v_b/w) sin(w t) (w = 1), as from x_c itself.
        // The starts differ from x_c by at most 1e-13, the rest is DOP853 at rtol 1e-10 over
        // 10 radians (~1e-9): 1e-7.
        let (x, v) = (0.3 + belt.v_b * 10f64.sin(), belt.v_b * 10f64.cos());
        assert!((sol.y_final[0] - x).abs() < 1e-7, "{:?}", sol.y_final);
        assert!((sol.y_final[1] - v).abs() < 1e-7, "{:?}", sol.y_final);
    }
}

/// W1 (full model, Fig. 4 backward whirl): after the initial impacts the rotor sticks for
/// good; v_rel is 0 (to round-off of Eq. 17) at every stick sample; O(1) switches, all
/// within the first time units.
#[test]
fn w1_pure_stick_bounded_switches_and_zero_slip() {
    let mut p = Params::default().with_mu_o(0.6);
    p.omega = 2.0;
    p.friction.sign = SignModel::Exact;
    let model = FullModel::new(p).unwrap();
    let sol = integrate(
        &model,
        0.0,
        &[1.001, 0.0, 0.0, 0.0, -20.0, 0.0],
        50.0,
        &opts(1e-8),
        &times(50.0, 0.01),
        &[],
    )
    .unwrap();
    let last = sol.modes.last().unwrap();
    println!(
        "W1: {} switches, last mode {:?} from {}",
        sol.switches, last.mode, last.t_start
    );
    assert_eq!(last.mode, Mode::Stick);
    assert!(last.t_start < 5.0);
    assert!(sol.switches < 100, "{}", sol.switches);
    let mut n = 0;
    for (t, y) in sol.t.iter().zip(&sol.y) {
        if sol
            .modes
            .iter()
            .any(|m| m.mode == Mode::Stick && *t > m.t_start && *t < m.t_end)
        {
            // Eq. (17) in stick: terms of size (R/delta) Omega = 20 cancel, round-off
            // 20 eps ~ 4e-15; 1e-13.
            assert!(model.v_rel(y).abs() < 1e-13, "t = {t}: {}", model.v_rel(y));
            n += 1;
        }
    }
    // Stick from before tau = 5 to 50, sampled every 0.01: over 4000 samples.
    assert!(n > 4000);
}

/// Fig. 10c pure stick with the rigid model: no switch at all, v_rel exactly 0; user
/// events are located through the reduced stick state and a Stop event ends the run.
#[test]
fn rigid_pure_stick_and_user_events() {
    let model = RigidContactModel::new(stick_params(SignModel::Exact)).unwrap();
    let section = Event::new("section", Direction::Falling, |_, y: &[f64]| y[3]);
    let stop = Event::new("stop", Direction::Rising, |t, _: &[f64]| t - 7.5)
        .with_action(EventAction::Stop);
    let sol = integrate(
        &model,
        0.0,
        &[0.0, 0.0, -79.8, 0.0],
        10.0,
        &opts(1e-9),
        &times(10.0, 0.01),
        &[section, stop],
    )
    .unwrap();
    assert_eq!(sol.switches, 0);
    assert_eq!(sol.modes.len(), 1);
    assert_eq!(sol.modes[0].mode, Mode::Stick);
    assert_eq!(sol.end, End::Event(1));
    // The stop event t - 7.5 is linear: located to round-off.
    assert!((sol.t_final - 7.5).abs() < 1e-12);
    for y in &sol.y {
        assert_eq!(model.v_rel(y), 0.0);
    }
    let sections: Vec<_> = sol.events.iter().filter(|e| e.index == 0).collect();
    assert!(sections.len() > 3);
    // On the section theta' = 0 to the event location's tolerance (rtol 1e-9 on the
    // dense output, theta' ~ 1e-2): 1e-10.
    for e in sections {
        assert!(e.y[3].abs() < 1e-10);
    }
}

/// Exact W2 through `simulate`: stick-slip with two switches per cycle and the stick
/// fraction of the regularised cycle, in fewer steps than the regularised Rodas path; a
/// tight switch limit is an error that names it.
#[test]
fn w2_exact_simulation_and_switch_limit() {
    let s = SimulationSpec::new(
        ModelKind::Rigid,
        w2_params(SignModel::Exact),
        vec![0.0, 0.0, -6.6, 0.0],
    );
    let sim = simulate(&s).unwrap();
    println!(
        "W2 exact: steps {}, rhs {}, switches {}, stick fraction {}",
        sim.solver.steps, sim.solver.rhs_evals, sim.mode_switches, sim.statistics.stick_fraction
    );
    assert_eq!(sim.motion.name(), "backward-whirl");
    // The steady cycle by the other route (regularised law, section map and Newton): one
    // stick interval per cycle, so two switches per cycle over the run (the first and the
    // last cycle may be partial: +-2), and the same stick fraction to the sampling's
    // resolution (output_dt = 0.01 against a cycle of ~0.87: 0.012 per interval edge).
    let cycle = backward_cycle(
        &w2_params(SignModel::Regularised { delta_f: 1e8 }),
        &BackwardSettings::default(),
    );
    let st = cycle.stats.unwrap();
    assert_eq!(st.stick_intervals, 1, "{st:?}");
    let cycles = s.t_end / st.period;
    let n = sim.mode_switches as f64;
    assert!(
        (n - 2.0 * cycles).abs() <= 2.0,
        "{n} switches, {cycles} cycles"
    );
    let f = sim.statistics.stick_fraction;
    assert!(
        (f - st.stick_fraction).abs() < 0.02,
        "{f} vs {}",
        st.stick_fraction
    );
    // Fewer steps than the regularised law through `MethodChoice::Auto` (Rodas5P on the
    // rigid model), which must
    // resolve the regularisation's boundary layers on both sides of every switch: at
    // least half of the steps saved (the claim "far fewer").
    let mut reg = s.clone();
    reg.params = w2_params(SignModel::Regularised { delta_f: 1e8 });
    let rsim = simulate(&reg).unwrap();
    assert!(
        2 * sim.solver.steps < rsim.solver.steps,
        "exact {} vs regularised {} steps",
        sim.solver.steps,
        rsim.solver.steps
    );

    let model = RigidContactModel::new(w2_params(SignModel::Exact)).unwrap();
    let o = ExactOptions {
        max_switches: 10,
        ..ExactOptions::default()
    };
    let e = integrate(
        &model,
        0.0,
        &[0.0, 0.0, -6.6, 0.0],
        200.0,
        &o,
        &OutputTimes::None,
        &[],
    )
    .unwrap_err();
    assert!(matches!(e, StickSlipError::TooManySwitches { .. }));
    assert!(e.to_string().contains("max_switches = 10"), "{e}");
    let _ = SimError::StickSlip(e);
}

/// 1e-4 off the unstable forward whirl of the full model at Omega = 2, mu_o = 0.6: the
/// stator contact oscillates with growing amplitude around rho = 1 + 2.6e-4 and soon dips
/// below rho = 1 (when: [`reference_contact_loss`]).
fn grazing_spec(sign: SignModel) -> SimulationSpec {
    let mut p = Params::default().with_mu_o(0.6);
    p.omega = 2.0;
    p.friction.sign = sign;
    let mut s = SimulationSpec::new(
        ModelKind::Full,
        p,
        vec![-0.2354, -0.9722, -0.0351, 1.9444, -0.4708, 0.0],
    );
    s.t_end = 40.0;
    s.transient = 30.0;
    s
}

/// The first contact loss of [`grazing_spec`] by an independent integration: DOP853 on the
/// regularised full model (`delta_f = 1e8`) at `rtol = 1e-13`, stopped at `rho = 1` falling,
/// without the simulation driver, its event list or its friction switching.
fn reference_contact_loss() -> f64 {
    use jeffcott::ode::{dop853::Dop853, integrate as ode_integrate, Options};
    let spec = grazing_spec(SignModel::Regularised { delta_f: 1e8 });
    let model = FullModel::new(spec.params).unwrap();
    let sys = jeffcott::Regularised::new(&model);
    let loss = Event::new("loss", Direction::Falling, |_, y: &[f64]| {
        y[0].hypot(y[1]) - 1.0
    })
    .with_action(EventAction::Stop);
    let o = Options {
        rtol: 1e-13,
        atol: 1e-15,
        ..Options::default()
    };
    let sol = ode_integrate(
        &mut Dop853::new(),
        &sys,
        0.0,
        &spec.state,
        10.0,
        &o,
        &OutputTimes::None,
        &[loss],
    )
    .unwrap();
    sol.events[0].t
}

fn first_event(sim: &jeffcott::simulate::Simulation, name: &str) -> f64 {
    sim.events
        .iter()
        .find(|e| e.name == name)
        .unwrap_or_else(|| panic!("no {name} event"))
        .t
}

/// Regression: the contact onset after the first contact loss (tau ~ 2.0409) used to start
/// an endless chain of zero-length free segments (the located onset state has rho = 1
/// exactly, which `initial_mode` called free). Exact friction now runs to tau = 40 with a
/// bounded number of switches, and agrees with the regularised run (delta_f = 1e8) and with
/// an independent DOP853 integration: same first contact loss and re-onset, both leave the
/// forward whirl and end in backward whirl.
#[test]
fn grazing_contact_of_full_model_matches_regularised() {
    let exact = simulate(&grazing_spec(SignModel::Exact)).unwrap();
    let reg = simulate(&grazing_spec(SignModel::Regularised { delta_f: 1e8 })).unwrap();
    println!(
        "exact: {} switches, {} steps, motion {}; regularised: {} steps, motion {}",
        exact.mode_switches,
        exact.solver.steps,
        exact.motion.name(),
        reg.solver.steps,
        reg.motion.name()
    );
    assert!((exact.t_final - 40.0).abs() < 1e-9);
    assert!(exact.mode_switches < 2_000, "{}", exact.mode_switches);
    // Event-time error at rtol = 1e-8: the state error, rtol amplified by the departure
    // from the unstable whirl (e^(lambda t) ~ 9 at t ~ 2, lambda ~ 1.1), over the radial
    // speed at the crossing ((rho_o - 1) sqrt(kappa) ~ 2.6e-2): 3.5e-6; 1e-5 for each run,
    // twice that between two runs.
    let t_ref = reference_contact_loss();
    for s in [&exact, &reg] {
        let t = first_event(s, "contact-loss");
        assert!((t - t_ref).abs() < 1e-5, "{t} vs reference {t_ref}");
    }
    let (te, tr) = (
        first_event(&exact, "contact-onset"),
        first_event(&reg, "contact-onset"),
    );
    assert!((te - tr).abs() < 2e-5, "contact-onset: {te} vs {tr}");
    assert_eq!(exact.motion.name(), "backward-whirl");
    assert_eq!(reg.motion.name(), "backward-whirl");
    for s in [&exact, &reg] {
        assert!(s.statistics.whirl_ratio.unwrap() < 0.0);
    }
}

/// States on rho = 1 exactly (as a located contact onset leaves them), crossing and
/// tangential (rho' = 0, rho'' > 0 and < 0), slipping: a few switches, no chattering.
#[test]
fn grazing_contact_unit_case_does_not_chatter() {
    let mut p = Params::default().with_mu_o(0.6);
    p.omega = 2.0;
    p.friction.sign = SignModel::Exact;
    let m = FullModel::new(p).unwrap();
    let o = ExactOptions {
        max_switches: 20,
        ..ExactOptions::default()
    };
    // (x', y'): crossing outwards, tangential fast (centrifugal rho'' > 0), tangential slow.
    for (dx, dy) in [(0.01, 1.0), (0.0, 2.0), (0.0, 0.2), (-1e-9, 2.0)] {
        let y0 = [1.0, 0.0, dx, dy, 0.0, 0.0];
        assert_eq!(m.rho(&y0), 1.0);
        let sol = integrate(&m, 0.0, &y0, 0.5, &o, &OutputTimes::None, &[])
            .unwrap_or_else(|e| panic!("(x', y') = ({dx}, {dy}): {e}"));
        assert_eq!(sol.end, End::Completed);
        assert!(sol.switches <= 4, "({dx}, {dy}): {:?}", sol.modes);
        if dx > 0.0 || dy == 2.0 {
            // Outwards (or centrifugal): contact at once, slipping forwards.
            assert_eq!(sol.modes[0].mode, Mode::Free);
            assert!(sol.modes.len() >= 2 && sol.modes[1].mode == Mode::SlipPositive);
            assert!(sol.modes[0].t_end < 1e-3, "{:?}", sol.modes);
        }
    }
}

/// Fig. 9's cell `Omega` 9.7015, `mu_o` 0.0318 (rigid model, exact friction): in the 787th
/// return of direct iteration from the rolling start a stick interval ends where
/// `mu_needed` crosses `+mu_o` transversally, a tangential exit (`v_rel = 0` and `d
/// v_rel/d tau = 0` there). Filippov's theory: the trajectory leaves the surface into slip
/// with `v_rel > 0` for a finite time. The integrator once met a chain of zero-length slip
/// segments there (an ulp of `gamma'` read as a return to `v_rel = 0`, reported as a Zeno
/// point at `tau = 4.116691728e-2`). Oracles: the exit time equals the root of `mu_o -
/// mu_needed` along the stick field integrated alone at 1e-12, and the slip after it is
/// positive and lasts a finite time (mid-interval `v_rel > 0`).
#[test]
fn tangential_stick_exit_leaves_into_slip() {
    use jeffcott::ode::{dop853::Dop853, integrate as ode_integrate, Options, Termination};
    use jeffcott::stick_slip::{ModeSystem, StickSlipModel};
    let mut p = Params::default().with_mu_o(0.005 + 9.0 * 0.295 / 99.0);
    p.omega = 0.1 + 193.0 * 9.9 / 199.0;
    p.friction.sign = SignModel::Exact;
    let m = RigidContactModel::new(p).unwrap();
    let mu_o = p.mu_o();
    // The section state (psi = 0) of that return: theta, gamma', theta'.
    let (th, gd, thd) = (
        -0.40410451170044426,
        -100.3607320652562,
        0.33456566883717753,
    );
    let y0 = [th, th, gd, thd]; // gamma = theta - psi
    let omega = p.omega;
    let section = Event::new("drive-phase", Direction::Rising, move |t, y: &[f64]| {
        omega * t - y[0] + y[1] - std::f64::consts::TAU
    })
    .with_action(EventAction::Stop);
    let o = ExactOptions {
        ode: Options {
            rtol: 1e-8,
            atol: 1e-10,
            ..Options::default()
        },
        ..ExactOptions::default()
    };
    let sol = integrate(&m, 0.0, &y0, 200.0, &o, &OutputTimes::None, &[section])
        .expect("the return completes");
    assert_eq!(sol.end, End::Event(0));
    let first_slip = sol
        .modes
        .iter()
        .position(|iv| iv.mode != Mode::Stick)
        .expect("the return slips");
    assert!(first_slip >= 1 && sol.modes[first_slip - 1].mode == Mode::Stick);
    let t_exit = sol.modes[first_slip].t_start;
    let slip = sol.modes[first_slip];
    assert_eq!(slip.mode, Mode::SlipPositive, "{:?}", sol.modes);
    assert!(slip.t_end - slip.t_start > 1e-4, "{slip:?}");

    // The stick field alone (state gamma, theta, theta'), its exit located at 1e-12.
    let sys = ModeSystem::new(&m, Mode::Stick);
    let full = |z: &[f64]| {
        let mut y = [z[0], z[1], 0.0, z[2]];
        y[2] = m.rolling_velocity(&y);
        y
    };
    let exit = [
        Event::new("stick-limit", Direction::Falling, |t, z: &[f64]| {
            mu_o - m.stick_friction(t, &full(z)).0.abs()
        })
        .with_action(EventAction::Stop),
    ];
    let tight = Options {
        rtol: 1e-12,
        atol: 1e-14,
        ..Options::default()
    };
    let z0 = [th, th, thd];
    let r = ode_integrate(
        &mut Dop853::new(),
        &sys,
        0.0,
        &z0,
        1.0,
        &tight,
        &OutputTimes::None,
        &exit,
    )
    .unwrap();
    assert_eq!(r.termination, Termination::Event(0));
    assert!(
        (r.t_final - t_exit).abs() < 1e-8,
        "exit {t_exit:.15e} vs {:.15e}",
        r.t_final
    );
    let (mu_n, _) = m.stick_friction(r.t_final, &full(&r.y_final));
    assert!(
        (mu_n - mu_o).abs() < 1e-12,
        "the limit reached at +mu_o: {mu_n}"
    );

    // Mid-slip the rotor slips forward.
    let t_mid = 0.5 * (slip.t_start + slip.t_end);
    let mid = integrate(&m, 0.0, &y0, t_mid, &o, &OutputTimes::None, &[]).unwrap();
    assert_eq!(mid.modes.last().unwrap().mode, Mode::SlipPositive);
    assert!(m.v_rel(&mid.y_final) > 0.0);
}

/// Fig. 4's basin cell `x = -1.32`, `y' = -14.5` (full model, `mu_o = 0.6`, `Omega = 2`)
/// met the same chain at a tangential stick exit (`tau = 5.205`, `mu_needed` reaching
/// `-mu_o`) and was the one failed cell of the 101 x 101 basins. It now settles, on the
/// motion of a long continuous run from the same state (an independent integration at
/// `simulate`'s 1e-8 / 1e-10, classified over [200, 400]): backward whirl.
#[test]
fn fig4_tangential_exit_cell_settles() {
    use jeffcott::dynamics::basins::{settle, Attractor, BasinProblem, BasinSettings};
    use jeffcott::Motion;
    let p = BasinProblem {
        model: ModelKind::Full,
        params: Params::default(),
        settings: BasinSettings::default(),
    };
    let y0 = [-1.32, 0.0, 0.0, 0.0, -14.5, 0.0];
    let c = settle(&p, &y0).expect("the cell settles");
    assert_eq!(c.attractor, Attractor::BackwardWhirl, "{c:?}");
    let mut spec = SimulationSpec::new(ModelKind::Full, p.params, y0.to_vec());
    spec.t_end = 400.0;
    spec.transient = 200.0;
    spec.output_dt = 0.5;
    let long = simulate(&spec).expect("long run");
    assert_eq!(long.motion, Motion::BackwardWhirl);
}

/// One exact integration of Fig. 4's full model from `y0` over `[0, t_end]` with the mode
/// fields `fields` at `rtol` (`atol = rtol / 100`).
fn fig4_run(
    y0: &[f64],
    t_end: f64,
    rtol: f64,
    fields: ModeFields,
) -> jeffcott::stick_slip::StickSlipSolution {
    let model = FullModel::new(Params::default()).unwrap();
    let mut o = opts(rtol);
    o.fields = fields;
    integrate(&model, 0.0, y0, t_end, &o, &OutputTimes::None, &[]).unwrap()
}

/// Largest difference of the switch times and of the end states of two runs with the
/// same mode sequence (asserted).
fn switch_and_end_diff(
    a: &jeffcott::stick_slip::StickSlipSolution,
    b: &jeffcott::stick_slip::StickSlipSolution,
    label: &str,
) -> (f64, f64) {
    let seq = |s: &jeffcott::stick_slip::StickSlipSolution| {
        s.modes.iter().map(|m| m.mode).collect::<Vec<_>>()
    };
    assert_eq!(seq(a), seq(b), "{label}: mode sequences differ");
    let dt = a
        .modes
        .iter()
        .zip(&b.modes)
        .map(|(u, v)| (u.t_end - v.t_end).abs())
        .fold(0.0, f64::max);
    let dy = a
        .y_final
        .iter()
        .zip(&b.y_final)
        .map(|(u, v)| (u - v).abs() / (1.0 + u.abs()))
        .fold(0.0, f64::max);
    (dt, dy)
}

/// The mode fields of `ModeFields::Extended` (each mode's field continued smoothly past
/// `rho = 1`, one evaluation of the model per stage) and of `Fused` against the model's
/// own field (`Reference`) on bouncing transients of Fig. 4's plane (the rotor thrown on
/// the stator, slipping, sticking and bouncing off again, tens of switches per time unit):
/// in every cell the same mode sequence as a tight reference run (rtol 1e-12), and over
/// the cells (W1 and six of the plane) every switch time (every located event) and the end state as close to it as
/// the reference field's own runs at the same tolerances (1e-9, 1e-10) are, to a factor 10 (the
/// bouncing amplifies every local error: the reference's own runs are up to 2e-5 off in
/// the switch times and 1e-3 in the end state after 8 time units); the extended fields in
/// fewer trial steps (the point of them), the fused ones in the reference's to 5 %.
#[test]
fn extended_mode_fields_match_the_reference_on_bouncing_transients() {
    let cells = [
        // W1: at rtol 1e-10 a stick exit 3.2e-4 before a contact loss (tau = 0.72847) was
        // once decided stick again (the event's and the decision's mu_needed summed
        // differently) and the slip interval lost.
        [1.001, 0.0, 0.0, 0.0, -20.0, 0.0],
        [-1.2, 0.0, 0.0, 0.0, -20.0, 0.0],
        [-1.32, 0.0, 0.0, 0.0, -14.5, 0.0],
        [0.3, 0.0, 0.0, 0.0, -5.0, 0.0],
        [1.2, 0.0, 0.0, 0.0, 15.0, 0.0],
        [1.5, 0.0, 0.0, 0.0, -25.0, 0.0],
        [-0.6, 0.0, 0.0, 0.0, 22.0, 0.0],
    ];
    let t_end = 8.0;
    let all = [
        ModeFields::Reference,
        ModeFields::Fused,
        ModeFields::Extended,
    ];
    // Per field: largest switch-time and end-state error, trial steps, switches.
    let mut worst = [(0.0f64, 0.0f64); 3];
    let mut trials = [0u64; 3];
    let mut switches = 0;
    for y0 in &cells {
        let tight = fig4_run(y0, t_end, 1e-12, ModeFields::Reference);
        switches += tight.switches;
        for (k, fields, rtol) in all
            .into_iter()
            .enumerate()
            .flat_map(|(k, f)| [(k, f, 1e-9), (k, f, 1e-10)])
        {
            let run = fig4_run(y0, t_end, rtol, fields);
            let label = format!("{fields:?} at rtol {rtol:e} from {y0:?}");
            let (dt, dy) = switch_and_end_diff(&run, &tight, &label);
            println!(
                "{label}: {} switches; switch times {dt:.2e} off, end state {dy:.2e}; steps {} + {} rejected",
                run.switches, run.stats.steps, run.stats.rejected
            );
            worst[k] = (worst[k].0.max(dt), worst[k].1.max(dy));
            trials[k] += run.stats.steps + run.stats.rejected;
        }
    }
    println!("{switches} switches; worst {worst:?}; trial steps {trials:?}");
    assert!(switches > 1000, "bouncing transients: {switches} switches");
    for k in 1..3 {
        assert!(
            worst[k].0 <= 10.0 * worst[0].0 && worst[k].1 <= 10.0 * worst[0].1,
            "{:?}: {:?} against the reference's {:?}",
            all[k],
            worst[k],
            worst[0]
        );
    }
    assert!(trials[2] < trials[0], "extended {trials:?}");
    assert!(
        (trials[1] as f64 - trials[0] as f64).abs() < 0.05 * trials[0] as f64,
        "fused {trials:?}"
    );
}

/// A step limit reached in a later segment is reported as the caller's limit: each
/// segment runs on what is left of it, and the error named that remainder (`jeffcott
/// basins --max-steps 5` said "step limit of 1 steps").
#[test]
fn step_limit_error_names_the_callers_limit() {
    let belt = belt_at_half(FrictionLaw::Coulomb { mu_o: 0.3 });
    let whole = integrate(
        &belt,
        0.0,
        &[0.0, belt.v_b],
        30.0,
        &opts(1e-9),
        &times(30.0, 0.5),
        &[],
    )
    .unwrap();
    assert!(whole.segments >= 3, "{} segments", whole.segments);
    let all = whole.stats.steps + whole.stats.rejected;
    let mut o = opts(1e-9);
    // Half the whole run's steps: reached after some of its segments.
    o.ode.max_steps = all / 2;
    let err = integrate(
        &belt,
        0.0,
        &[0.0, belt.v_b],
        30.0,
        &o,
        &times(30.0, 0.5),
        &[],
    )
    .unwrap_err();
    match &err {
        StickSlipError::Solver(jeffcott::ode::SolverError::MaxSteps { max_steps, .. }) => {
            assert_eq!(*max_steps, all / 2)
        }
        e => panic!("expected the step limit, got {e}"),
    }
    assert!(err
        .to_string()
        .contains(&format!("step limit of {} steps", all / 2)));
}
