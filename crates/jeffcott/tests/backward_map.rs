//! Fig. 9's cells by Newton shooting with saltation (issue 13, item 4): a short transient,
//! Newton from it, and the cycle accepted once the trajectory follows the linearised
//! section map around it (`dynamics::backward`), against direct iteration of the section
//! map alone (`steady.shooting = false`).

use jeffcott::dynamics::backward::{
    backward_cycle, BackwardCycle, BackwardRegion, BackwardSettings,
};
use jeffcott::{Params, SignModel};

fn exact(omega: f64, mu_o: f64) -> Params {
    let mut p = Params::default().with_mu_o(mu_o);
    p.omega = omega;
    p.friction.sign = SignModel::Exact;
    p
}

/// A cell of `jeffcott map backward-whirl` with its default parameters: exact friction,
/// `mu_m = mu_o/1.5` (the map's friction family; [`exact`] keeps the default `mu_m`).
fn map_cell(omega: f64, mu_o: f64) -> Params {
    let mut p = Params::default();
    p.friction.sign = SignModel::Exact;
    jeffcott::map::map_base(p, None).at(omega, mu_o)
}

/// The map's settings (`shooting`: Newton with the capture test) or direct iteration of
/// the section map alone; `tight`: rtol 1e-12, section states repeating to 1e-11, up to
/// `t` = 2e4.
fn settings(shooting: bool, tight: bool) -> BackwardSettings {
    let mut s = BackwardSettings::default();
    s.steady.shooting = shooting;
    s.capture = shooting;
    if tight {
        s.steady.rtol = 1e-12;
        s.steady.atol = 1e-13;
        s.steady.tol = 1e-11;
        s.steady.t_max = 2e4;
    }
    s
}

fn run(p: &Params, shooting: bool, tight: bool) -> BackwardCycle {
    backward_cycle(p, &settings(shooting, tight))
}

/// `jeffcott continue backward-whirl`'s engine settings (the library's cycle settings,
/// 400 points).
fn branch_settings() -> jeffcott::continuation::Settings {
    jeffcott::options::ContinuationOptions {
        max_points: Some(400),
        ..Default::default()
    }
    .cycle_settings()
    .unwrap()
}

/// The map's settings: Newton and direct iteration give the same region in every cell of a
/// 6 x 5 grid spanning Fig. 9's regions (lift-off, slip, stick-slip, pure stick), and Newton
/// gives the cycle in the stick-slip and pure-stick cells.
#[test]
fn newton_and_direct_iteration_give_the_same_regions() {
    let mut seen = Vec::new();
    let mut newton = 0;
    for &mu in &[0.008, 0.02, 0.03, 0.05, 0.2] {
        for &w in &[0.5, 1.5, 3.0, 5.0, 7.5, 9.8] {
            let p = exact(w, mu);
            let a = run(&p, true, false);
            let b = run(&p, false, false);
            assert_eq!(
                a.region, b.region,
                "Omega {w} mu_o {mu}: {:?} {:?}",
                a.error, b.error
            );
            if !seen.contains(&a.region) {
                seen.push(a.region);
            }
            if matches!(
                a.region,
                BackwardRegion::StickSlip | BackwardRegion::PureStick
            ) {
                newton += a.steady.newton as usize;
            }
        }
    }
    for r in [
        BackwardRegion::LiftOff,
        BackwardRegion::Slip,
        BackwardRegion::StickSlip,
        BackwardRegion::PureStick,
    ] {
        assert!(seen.contains(&r), "{r:?} not on the grid: {seen:?}");
    }
    assert!(newton >= 20, "Newton gave only {newton} cycles");
}

/// Period and stick fraction of the cycle accepted by the capture test equal those of
/// direct iteration to 1e-8, at a stick-slip cell whose cycle contracts slowly (multipliers
/// of modulus about 0.995, the costly cells of Fig. 9), Fig. 10's point and a pure-stick
/// cell, and a stick-slip cell (`Omega` 6.816, `mu_o` 0.0258) where Newton from the short
/// transient converges to a cycle of the orbit integration that the exact section map does
/// not repeat (dropped by the verification; Newton again once the trajectory repeats to
/// 1e-3). Both at rtol 1e-12 with section states repeating to 1e-11: the two cycles are the
/// same fixed point to about 1e-10 (the repetition test over 1 - |mu| ~ 5e-3), so 1e-8
/// leaves two orders for the period and the stick time located as events.
///
/// Also at two cells of Fig. 9's grid (`Omega` 5.6221 and 6.8160, `mu_o` 0.025859, with the
/// map's parameters: [`map_cell`]) whose transient sticks at the section while the cycle's
/// section point slips (stick entry just after it): Newton from the stuck section state
/// fails there, and the map's Newton shoots again with the section point in slip from the
/// orbit's return. The cycle it finds after the short transient, verified and accepted by
/// the capture test, is the one direct iteration alone ends on, and it is found early
/// (within 20 returns, at these tolerances and at the map's; 329 and 419 returns in main
/// c53cf6f's map, which waited for the 1e-3 repetition).
#[test]
fn captured_cycle_matches_direct_iteration() {
    let slip_restart = [
        (5.622110552763819, 0.02585858585858586),
        (6.8160804020100505, 0.02585858585858586),
    ];
    for (w, mu) in [(9.8, 0.0288), (0.66, 0.054), (5.0, 0.2), (6.816, 0.0258)]
        .into_iter()
        .chain(slip_restart)
    {
        let p = if slip_restart.contains(&(w, mu)) {
            map_cell(w, mu)
        } else {
            exact(w, mu)
        };
        let a = run(&p, true, true);
        let b = run(&p, false, true);
        assert!(a.steady.newton, "Omega {w} mu_o {mu}: Newton not used");
        assert_eq!(a.region, b.region);
        let (sa, sb) = (a.stats.unwrap(), b.stats.unwrap());
        assert!(
            (sa.period - sb.period).abs() < 1e-8,
            "{w} {mu}: {} {}",
            sa.period,
            sb.period
        );
        assert!(
            (sa.stick_fraction - sb.stick_fraction).abs() < 1e-8,
            "{w} {mu}: {} {}",
            sa.stick_fraction,
            sb.stick_fraction
        );
        if slip_restart.contains(&(w, mu)) {
            assert!(
                a.steady.returns <= 20,
                "{w} {mu}: {} returns",
                a.steady.returns
            );
            let map = run(&p, true, false);
            assert!(
                map.steady.newton && map.steady.returns <= 20,
                "{w} {mu}: map settings"
            );
        }
    }
}

/// The seeded capture of a pure-stick cell counts the trajectory's start on the section (the
/// rolling start, `psi = 0`) as its 0th section state: at four pure-stick cells of Fig. 9's
/// grid (map parameters and settings) the candidate from the stick solve after two returns
/// is accepted at once (the start and the two returns: two periods whose deviations follow
/// the linearised section map), with 3 returns in all (the two and the verification; 4
/// before, the capture waiting for a third). Oracle: direct iteration alone from the same
/// start, until its section states repeat (1000-3000 returns: multipliers of modulus
/// 0.987-0.996), ends on the same cycle: the same region; at the map's settings period and
/// `theta_mean` within `2e-7/(1 - |mu|)` (each fixed point within `1e-7/(1 - |mu|)` of the
/// exact map's), and at rtol 1e-12 with repetition to 1e-11 within 1e-8 (as
/// [`captured_cycle_matches_direct_iteration`]).
#[test]
fn pure_stick_capture_from_the_start_matches_direct_iteration() {
    let omega = |i: usize| 0.1 + i as f64 * 9.9 / 199.0;
    let mu = |j: usize| 0.005 + j as f64 * 0.295 / 99.0;
    for (i, j) in [(120, 50), (180, 80), (60, 90), (199, 20)] {
        let p = map_cell(omega(i), mu(j));
        let a = run(&p, true, false);
        let b = run(&p, false, false);
        assert_eq!(a.region, BackwardRegion::PureStick, "{i} {j}");
        assert_eq!(b.region, BackwardRegion::PureStick, "{i} {j}");
        assert!(
            a.steady.newton && a.steady.returns == 3,
            "{i} {j}: {} returns",
            a.steady.returns
        );
        assert!(
            b.steady.returns > 300,
            "{i} {j}: direct {}",
            b.steady.returns
        );
        let m = a.shooting.as_ref().unwrap().floquet.max_modulus();
        let bound = 2e-7 / (1.0 - m);
        let (sa, sb) = (a.stats.unwrap(), b.stats.unwrap());
        assert!(
            (sa.period - sb.period).abs() < bound * sb.period,
            "{i} {j}: {} {}",
            sa.period,
            sb.period
        );
        assert!(
            (sa.theta_mean - sb.theta_mean).abs() < bound * (1.0 + sb.theta_mean.abs()),
            "{i} {j}: {} {}",
            sa.theta_mean,
            sb.theta_mean
        );
        let (a, b) = (run(&p, true, true), run(&p, false, true));
        assert!(a.steady.newton && a.region == b.region, "{i} {j} (tight)");
        let (sa, sb) = (a.stats.unwrap(), b.stats.unwrap());
        assert!(
            (sa.period - sb.period).abs() < 1e-8,
            "{i} {j}: {} {}",
            sa.period,
            sb.period
        );
        assert!(
            (sa.theta_mean - sb.theta_mean).abs() < 1e-8,
            "{i} {j}: {} {}",
            sa.theta_mean,
            sb.theta_mean
        );
    }
}

/// Fig. 9's slowly contracting stick-slip cells (multipliers of modulus 0.99-0.994), with
/// the map's parameters ([`map_cell`]) and settings: where Newton from the short transient
/// keeps no cycle (`Omega` 7.6618, `mu_o` 0.025859: its iterates' section point enters
/// stick; `Omega` 6.4678, `mu_o` 0.034798: the orbit from the section point in stick ends
/// in slip), the early retries after 6 and 12 returns find the cycle; where the exact
/// section map repeats Newton's fixed point only to about 1.5e-6 (`Omega` 9.1045, `mu_o`
/// 0.028838), the verification's correction towards the exact map's fixed point passes the
/// repetition test at once. All within 20 returns (main ad9c1fa's map: 494, 574 and 401
/// returns), on the cycle direct iteration alone ends on: the same region at the map's
/// settings, and period and stick fraction to 1e-8 at rtol 1e-12 (as
/// [`captured_cycle_matches_direct_iteration`]); at the map's settings the stick fraction
/// is direct iteration's to 1e-6 (section states repeating to 1e-7 over `1 - |mu|` ~
/// 6e-3; both differ from the rtol 1e-12 value by up to 1.7e-6, the integration's error at
/// the map's rtol 1e-8).
#[test]
fn slow_cells_are_found_early_on_the_direct_iterations_cycle() {
    for (w, mu) in [
        (7.66180904522613, 0.02585858585858586),
        (6.467839195979899, 0.03479797979797979),
        (9.104522613065327, 0.02883838383838384),
    ] {
        let p = map_cell(w, mu);
        let map = run(&p, true, false);
        let direct = run(&p, false, false);
        assert!(
            map.steady.newton && map.steady.returns <= 20,
            "{w} {mu}: newton {} returns {}",
            map.steady.newton,
            map.steady.returns
        );
        assert_eq!(map.region, BackwardRegion::StickSlip, "{w} {mu}");
        assert_eq!(map.region, direct.region, "{w} {mu}");
        let a = run(&p, true, true);
        let b = run(&p, false, true);
        assert!(a.steady.newton, "{w} {mu}: Newton not used (tight)");
        assert_eq!(a.region, b.region);
        let (sa, sb) = (a.stats.unwrap(), b.stats.unwrap());
        assert!(
            (sa.period - sb.period).abs() < 1e-8,
            "{w} {mu}: {} {}",
            sa.period,
            sb.period
        );
        assert!(
            (sa.stick_fraction - sb.stick_fraction).abs() < 1e-8,
            "{w} {mu}: {} {}",
            sa.stick_fraction,
            sb.stick_fraction
        );
        let (sm, sd) = (map.stats.unwrap(), direct.stats.unwrap());
        assert!(
            (sm.stick_fraction - sd.stick_fraction).abs() < 1e-6,
            "{w} {mu}: map {} direct {}",
            sm.stick_fraction,
            sd.stick_fraction
        );
    }
}

/// The pure-stick cycle solved in the stick subspace (`stick_cycle`: the 2-d section map in
/// `theta, theta'` over the drive phase, 2 x 2 variational equations) against the full
/// shooting (`solve_cycle_at`: 4 states, monodromy with the projection onto the surface),
/// both at the orbit's default tolerances (rtol 1e-11) from the same section state: the
/// same fixed point and period, the same non-trivial multipliers and section-map Jacobian
/// to 1e-8 (the full shooting's trivial multiplier is 1 to about 1e-9 there, the size of
/// what the two integrations can agree to).
#[test]
fn stick_subspace_cycle_matches_full_shooting() {
    use jeffcott::continuation::backward::shooting::solve_cycle_at;
    use jeffcott::continuation::backward::stick_cycle::{
        solve_stick_cycle, solve_stick_cycle_unlocated,
    };
    use jeffcott::continuation::periodic::orbit::OrbitOptions;
    for (w, mu) in [(5.0, 0.2), (7.0, 0.25), (2.0, 0.3)] {
        let p = exact(w, mu);
        let c = run(&p, false, false);
        assert_eq!(c.region, BackwardRegion::PureStick, "{w} {mu}");
        let z = [0.0, c.steady.z[1], c.steady.z[2], c.steady.z[3]];
        let opts = OrbitOptions::default();
        let (a, ja) = solve_stick_cycle(&p, &z, 1, &opts, 1e-12).expect("stick solve");
        let t_guess = c.steady.cycle_time;
        let (b, jb) = solve_cycle_at(&p, &z, t_guess, 1, &opts, 1e-12).expect("full solve");
        assert!(b.info.floquet.trivial_error() < 1e-8, "{w} {mu}");
        for i in 1..4 {
            assert!(
                (a.u[i] - b.u[i]).abs() < 1e-9 * (1.0 + b.u[i].abs()),
                "{w} {mu} u[{i}]: {} {}",
                a.u[i],
                b.u[i]
            );
        }
        assert!((a.u[4] - b.u[4]).abs() < 1e-10, "{w} {mu} period");
        let (ma, mb) = (a.info.floquet.nontrivial(), b.info.floquet.nontrivial());
        assert_eq!(ma.len(), mb.len());
        for (x, y) in ma.iter().zip(&mb) {
            assert!(
                (x.0 - y.0).hypot(x.1 - y.1) < 1e-8,
                "{w} {mu}: {ma:?} {mb:?}"
            );
        }
        for i in 1..4 {
            for j in 1..4 {
                let (x, y) = (ja[i * 4 + j], jb[i * 4 + j]);
                assert!(
                    (x - y).abs() < 1e-8 * (1.0 + y.abs()),
                    "{w} {mu} J[{i}][{j}]: {x} {y}"
                );
            }
        }
        assert!(a.info.mu_ratio_max < 1.0 && a.info.f_n_min > 0.0);
        assert!((a.info.mu_ratio_max - b.info.mu_ratio_max).abs() < 1e-8);
        assert!((a.info.f_n_min - b.info.f_n_min).abs() < 1e-8 * b.info.f_n_min);
        // The map's solve (no final orbit, loose early orbits): the same fixed point; its
        // multipliers and Jacobian from the last Newton orbit, one step (below 1e-12)
        // before the fixed point; the extrema not located.
        let (c, jc) = solve_stick_cycle_unlocated(&p, &z, 1, &opts, 1e-12).expect("map solve");
        for i in 1..5 {
            assert!(
                (c.u[i] - a.u[i]).abs() < 1e-9 * (1.0 + a.u[i].abs()),
                "{w} {mu} u[{i}]: {} {}",
                c.u[i],
                a.u[i]
            );
        }
        for (x, y) in c.info.floquet.nontrivial().iter().zip(&ma) {
            assert!((x.0 - y.0).hypot(x.1 - y.1) < 1e-8, "{w} {mu}");
        }
        for k in 0..16 {
            assert!(
                (jc[k] - ja[k]).abs() < 1e-8 * (1.0 + ja[k].abs()),
                "{w} {mu} J {k}"
            );
        }
        assert!(c.info.f_n_min.is_nan() && c.info.mu_ratio_max.is_nan());
    }
}

/// A stick cycle that needs more friction than `mu_o` is no pure-stick cycle: the stick
/// solve refuses it (Omega 1.5, mu_o 0.008: below Eq. 28's bound, 2.5), so the map shoots
/// in full there.
#[test]
fn stick_subspace_solve_refuses_a_cycle_that_would_slip() {
    use jeffcott::continuation::backward::stick_cycle::{
        solve_stick_cycle, solve_stick_cycle_unlocated,
    };
    use jeffcott::continuation::periodic::orbit::OrbitOptions;
    let p = exact(1.5, 0.008);
    let z = [0.0, 0.0, -15.0, 0.0];
    let e = solve_stick_cycle(&p, &z, 1, &OrbitOptions::default(), 1e-12).unwrap_err();
    assert!(e.to_string().contains("not pure stick"), "{e}");
    // The map's solve does not locate `mu_needed`: the same stick cycle, which the exact
    // integrator (the map's verification return) takes out of stick within one period.
    let (c, _) = solve_stick_cycle_unlocated(&p, &z, 1, &OrbitOptions::default(), 1e-12)
        .expect("the stick-subspace fixed point");
    let m = jeffcott::RigidContactModel::new(p).unwrap();
    let y0 = [c.u[1], c.u[1], c.u[2], c.u[3]];
    let sol = jeffcott::stick_slip::integrate(
        &m,
        0.0,
        &y0,
        c.u[4],
        &jeffcott::ExactOptions::default(),
        &jeffcott::ode::OutputTimes::None,
        &[],
    )
    .unwrap();
    assert!(
        sol.modes
            .iter()
            .any(|iv| iv.mode != jeffcott::stick_slip::Mode::Stick),
        "{:?}",
        sol.modes
    );
}

/// The map's Newton gives up at once where the trajectory heads for lift-off: at Fig. 9's
/// cell `Omega` 0.5477, `mu_o` 0.005 the Newton iterates from the short transient's section
/// state walked to periods of 18 (the trajectory's return time is 1.45) through orbits up to
/// `max_time = 100` (1.5 s of Newton at a load of 10) before it failed; now the first
/// iterate whose period leaves `[T0/2, 2 T0]` ends it. The cell is lift-off both with Newton and by direct iteration.
#[test]
fn map_newton_gives_up_on_a_diverging_period() {
    use jeffcott::continuation::backward::shooting::solve_cycle_at;
    use jeffcott::continuation::periodic::orbit::OrbitOptions;
    let p = map_cell(0.5477386934673367, 0.005);
    let a = run(&p, true, false);
    let b = run(&p, false, false);
    assert_eq!(a.region, BackwardRegion::LiftOff);
    assert_eq!(b.region, BackwardRegion::LiftOff);
    // The map's state after its 2-return transient (the rolling start's second return).
    let z = [
        0.0,
        -0.011405933833196507,
        -3.375206016084909,
        0.09610642530386981,
    ];
    let mut opts = OrbitOptions::default();
    opts.ode.rtol = 1e-8;
    opts.ode.atol = 1e-10;
    let e = solve_cycle_at(&p, &z, 1.4509274947400315, 1, &opts, 1e-7).unwrap_err();
    assert!(e.to_string().contains("period left"), "{e}");
}

/// Fig. 9's row `mu_o` = 0.26126 of the figures' grid (row 86 of `0.005:0.3:100`).
const FIG9_ROW: f64 = 0.26126262626262625;

/// The backward-whirl branch at `FIG9_ROW` from `w0` towards `w1`, with `jeffcott continue
/// backward-whirl`'s settings.
fn fig9_row_branch(w0: f64, w1: f64) -> jeffcott::continuation::backward::branch::BackwardBranch {
    use jeffcott::continuation::backward::branch::continue_backward;
    use jeffcott::continuation::periodic::CycleParam;
    continue_backward(
        &exact(w0, FIG9_ROW),
        CycleParam::Omega,
        w0,
        w1,
        &branch_settings(),
        40,
    )
    .unwrap()
}

/// The period-1 branch's first `PD` on `FIG9_ROW` (continued from `Omega` 0.21 down).
fn fig9_row_pd() -> jeffcott::continuation::backward::branch::BackwardPoint {
    fig9_row_branch(0.21, 0.15)
        .points
        .into_iter()
        .find(|q| q.label == "PD")
        .expect("a PD on the period-1 branch")
}

/// Fig. 9 on its log grid (`jeffcott figures`: `--omega 0.1:10:200:log`): along the row
/// `mu_o = 0.26126` (row 86 of 100) the rolling start settles, as `Omega` falls from the
/// pure-stick region towards lift-off, on stick-slip cycles of period 1, 2 and 4 (points
/// on the section, `map.csv`'s `period`), each cycle time about twice the last: period
/// doublings at the left edge of the stick-slip band (docs/backward-whirl.md, "Fig. 9 on
/// a log grid"). The map's method (Newton from a short
/// transient, capture test) and direct iteration of the section map alone, at rtol 1e-12
/// with section states repeating to 1e-11, agree on the period in section points and on
/// the cycle time to 1e-8, at the three cells of the map's grid where the periods are 1,
/// 2 and 4; each cycle is attracting there, its non-trivial Floquet multipliers (saltation
/// included) inside the unit circle (moduli 0.48, 0.76, 0.40). Independently, the period-1
/// branch continued along the row (`jeffcott continue backward-whirl --param omega --range
/// 0.21:0.15`, the same settings) loses stability at a located `PD` between the map's
/// period-1 and period-2 cells (0.2049 and 0.2002): the first doubling is the cycle's
/// period doubling (a multiplier through -1), the map's cells lying 0.004 from it.
#[test]
fn fig9_log_grid_row_doubles_the_period_towards_lift_off() {
    let mu = FIG9_ROW;
    let pd = fig9_row_pd().p;
    println!("period-1 branch at mu_o {mu}: first PD at Omega {pd:.8}");
    assert!(
        pd > 0.20022003718155845 && pd < 0.2049074689815847,
        "PD at {pd}"
    );
    for (w, period) in [
        (0.2049074689815847, 1),
        (0.19116440753857022, 2),
        (0.17834308769319093, 4),
    ] {
        let p = map_cell(w, mu);
        let map = run(&p, true, false);
        let a = run(&p, true, true);
        let b = run(&p, false, true);
        for (what, c) in [
            ("map", &map),
            ("tight Newton", &a),
            ("direct iteration", &b),
        ] {
            assert_eq!(
                c.region,
                BackwardRegion::StickSlip,
                "{w}: {what} {:?}",
                c.error
            );
            assert_eq!(c.steady.period, period, "{w}: {what}");
        }
        let (ta, tb) = (a.steady.cycle_time, b.steady.cycle_time);
        assert!((ta - tb).abs() < 1e-8, "{w}: cycle time {ta} against {tb}");
        let f = &a.shooting.as_ref().expect("shooting info").floquet;
        let m = &f.multipliers;
        let largest = f.max_modulus();
        assert!(f.trivial_error() < 1e-8, "{w}: {m:?}");
        assert!(
            largest < 0.9,
            "{w}: largest non-trivial multiplier {largest}"
        );
        println!(
            "Omega {w}: period {period}, cycle time {ta:.10} (Newton) {tb:.10} (direct), returns {} / {}, multipliers {m:?}",
            a.steady.returns, b.steady.returns
        );
    }
}

/// Coexistence next to Fig. 9's first doubling (row `mu_o` = 0.2613, docs/backward-whirl.md,
/// "Fig. 9 on a log grid"): the period-2 branch continued from the map's period-2 cell
/// (`Omega` 0.19116, as `jeffcott continue backward-whirl` from there) upwards is born at
/// the period-1 cycle's `PD` (found by the period-1 branch, as in the test above; on the
/// doubled branch that point is a branch point, labelled `LPC`, with twice the period-1
/// cycle's period) and turns at a fold (`LPC`) above it, the doubled cycle stable from the
/// fold down: the `PD` is subcritical, and between it and the fold a stable period-1 and a
/// stable period-2 cycle coexist. At the map's cell 0.2049, inside that interval, the rolling
/// start settles on the period-1 cycle (the map's region), and direct iteration of the
/// section map alone (rtol 1e-12) from the period-2 branch's stable point nearest the cell
/// (its non-trivial multipliers inside the unit circle) settles on a period-2 cycle, its
/// section states repeating to 1e-11: two attracting cycles at the same parameters.
#[test]
fn fig9_period_1_and_period_2_cycles_coexist_next_to_the_doubling() {
    let mu = FIG9_ROW;
    let w = 0.2049074689815847;
    let pd = &fig9_row_pd();
    let b2 = fig9_row_branch(0.19116440753857022, 0.21);
    let lpc: Vec<f64> = b2
        .points
        .iter()
        .filter(|q| q.label == "LPC")
        .map(|q| q.p)
        .collect();
    println!(
        "period-1 PD at {:.8} (period {:.8}); period-2 branch LPCs {lpc:?}",
        pd.p, pd.info.period
    );
    let birth = b2
        .points
        .iter()
        .find(|q| q.label == "LPC" && (q.p - pd.p).abs() < 1e-6)
        .expect("the doubled branch through the PD");
    assert!((birth.info.period / pd.info.period - 2.0).abs() < 1e-6);
    let fold = lpc.iter().copied().fold(f64::MIN, f64::max);
    assert!(
        fold > w && pd.p < w,
        "PD {} and fold {fold} around {w}",
        pd.p
    );
    // Stable points of the doubled branch (largest non-trivial multiplier inside).
    let q = b2
        .points
        .iter()
        .filter(|q| q.info.floquet.max_modulus() < 1.0 && q.p <= fold)
        .min_by(|a, b| (a.p - w).abs().total_cmp(&(b.p - w).abs()))
        .expect("a stable doubled point");
    println!("stable doubled point nearest {w}: Omega {:.6}", q.p);
    let p = exact(w, mu);
    let from_rolling = run(&p, true, true);
    assert_eq!(from_rolling.region, BackwardRegion::StickSlip);
    assert_eq!(from_rolling.steady.period, 1);
    let s = settings(false, true);
    let doubled = jeffcott::dynamics::backward::cycle_from(&p, &q.u[..4], &s);
    assert_eq!(
        doubled.region,
        BackwardRegion::StickSlip,
        "{:?}",
        doubled.error
    );
    assert_eq!(doubled.steady.period, 2);
    println!(
        "Omega {w}: rolling start period {} (cycle time {:.8}), from the doubled branch period {} (cycle time {:.8}, {} returns)",
        from_rolling.steady.period,
        from_rolling.steady.cycle_time,
        doubled.steady.period,
        doubled.steady.cycle_time,
        doubled.steady.returns
    );
}

/// Branch switching at the period-1 branch's first `PD` on `FIG9_ROW` (`jeffcott continue
/// backward-whirl --from-branch D --at PD`: the flip vector of the monodromy with
/// saltation, the doubled cycle over two turns) against two computations that do not
/// switch: the period-2 branch continued from the rolling start's period-2 cycle at
/// `Omega` 0.1912 (`fig9_row_branch`, a start by direct iteration) and the map's cells.
/// The switched branch starts at the `PD` with twice its period, is unstable there (the
/// doubling is subcritical), folds where the branch from the rolling start folds (to 1e-6
/// in `Omega`), is stable below the fold, and doubles again (period 2 -> 4) between the
/// map's period-2 and period-4 cells (0.1912 and 0.1783, direct iteration in
/// `fig9_log_grid_row_doubles_the_period_towards_lift_off`).
#[test]
fn fig9_doubled_branch_switched_at_the_pd_is_the_rolling_starts_period_2_branch() {
    use jeffcott::continuation::backward::doubling::{continue_backward_at_pd, PdPoint};
    use jeffcott::continuation::periodic::CycleParam;
    let pd = fig9_row_pd();
    let set = branch_settings();
    let at = PdPoint {
        base: exact(0.21, FIG9_ROW),
        param: CycleParam::Omega,
        turns: 1,
        p: pd.p,
        u: pd.u.clone(),
        stick_start: pd.stick_start,
    };
    let b = continue_backward_at_pd(&at, (0.25, 0.15), &set, 40).unwrap();
    assert_eq!(b.turns, 2);
    let first = &b.points[0];
    println!(
        "PD {:.8} (period {:.8}); switched branch starts at {:.8}, period {:.8}, {} points, end {:?}",
        pd.p,
        pd.info.period,
        first.p,
        first.info.period,
        b.points.len(),
        b.end
    );
    assert!((first.p - pd.p).abs() < 1e-3, "{}", first.p);
    assert!((first.info.period / pd.info.period - 2.0).abs() < 1e-2);
    assert!(
        first.info.floquet.max_modulus() > 1.0,
        "unstable next to a subcritical PD"
    );
    for q in b.points.iter().filter(|q| !q.label.is_empty()) {
        println!(
            "  {} at {:.8}, period {:.8}, |mu|max {:.6}",
            q.label,
            q.p,
            q.info.period,
            q.info.floquet.max_modulus()
        );
    }
    let fold = |br: &jeffcott::continuation::backward::branch::BackwardBranch| {
        br.points
            .iter()
            .filter(|q| q.label == "LPC")
            .map(|q| q.p)
            .fold(f64::MIN, f64::max)
    };
    let from_rolling = fold(&fig9_row_branch(0.19116440753857022, 0.21));
    let switched = fold(&b);
    assert!(
        (switched - from_rolling).abs() < 1e-6,
        "fold {switched} (switched) against {from_rolling} (from the rolling start)"
    );
    // Below the fold, the first PD of the switched branch: stable between it and the fold.
    let k_fold = b.points.iter().position(|q| q.p == switched).unwrap();
    let k_pd = (k_fold..b.points.len())
        .find(|&k| b.points[k].label == "PD")
        .expect("a PD below the fold");
    let pd2 = b.points[k_pd].p;
    assert!(
        pd2 > 0.17834308769319093 && pd2 < 0.19116440753857022,
        "period-2 -> 4 doubling at {pd2}"
    );
    for q in &b.points[k_fold + 1..k_pd] {
        assert!(q.info.floquet.max_modulus() < 1.0, "unstable at {}", q.p);
    }
    fig9_period_4_bubble(&b, k_pd);
}

/// The period-4 branch switched at the period-2 branch `b2`'s first `PD` (point `k_pd`):
/// it starts there with twice the period, folds above it (at 0.18049: the period-2 -> 4
/// doubling is subcritical too), is stable below that fold, where a stable period-2 and a
/// stable period-4 cycle coexist (both reached by direct iteration at one `Omega`), and
/// ends where it merges with the period-2 cycle again at that branch's next `PD` (0.16572:
/// a period-doubling bubble; past it the continuation would follow the period-2 cycle
/// traversed twice).
fn fig9_period_4_bubble(
    b2: &jeffcott::continuation::backward::branch::BackwardBranch,
    k_pd: usize,
) {
    use jeffcott::continuation::arclength::EndReason;
    use jeffcott::continuation::backward::doubling::continue_backward_at_pd;
    let q2 = &b2.points[k_pd];
    let set = branch_settings();
    let at = jeffcott::continuation::backward::cascade::pd_of(b2, q2);
    let b4 = continue_backward_at_pd(&at, (0.25, 0.15), &set, 40).unwrap();
    assert_eq!(b4.turns, 4);
    let first = &b4.points[0];
    assert!((first.p - q2.p).abs() < 1e-5, "{}", first.p);
    assert!((first.info.period / q2.info.period - 2.0).abs() < 1e-3);
    let fold4 = b4
        .points
        .iter()
        .filter(|q| q.label == "LPC")
        .map(|q| q.p)
        .fold(f64::MIN, f64::max);
    println!(
        "period-2 PD {:.8}; period-4 branch fold {fold4:.8}, end {:?}",
        q2.p, b4.end
    );
    assert!(fold4 > q2.p + 1e-3, "fold {fold4} above the PD {}", q2.p);
    // A stable period-4 point between the PD and the fold, and the period-2 branch's
    // stable point nearest it: direct iteration from each at the period-4 point's Omega.
    let q4 = b4
        .points
        .iter()
        .filter(|q| q.p > q2.p + 3e-4 && q.p < fold4 && q.info.floquet.max_modulus() < 1.0)
        .min_by(|a, c| (a.p - 0.1800).abs().total_cmp(&(c.p - 0.1800).abs()))
        .expect("a stable period-4 point above the period-2 PD");
    let near2 = b2.points[..k_pd]
        .iter()
        .min_by(|a, c| (a.p - q4.p).abs().total_cmp(&(c.p - q4.p).abs()))
        .unwrap();
    assert!(near2.info.floquet.max_modulus() < 1.0);
    // The period-2 cycle at q4's Omega, by Newton from that point.
    let flow2 = jeffcott::continuation::backward::BackwardFlow::new(
        b2.base,
        b2.param,
        b2.turns,
        near2.stick_start,
    );
    let shoot = jeffcott::continuation::periodic::shooting::Shooting(flow2);
    let (u2, _) = jeffcott::continuation::periodic::shooting::newton_fixed_p(
        &shoot, &near2.u, q4.p, 1e-10, 12,
    )
    .expect("the period-2 cycle at the period-4 point's Omega");
    let p = exact(q4.p, FIG9_ROW);
    let s = settings(false, true);
    for (u, period) in [(&q4.u, 4), (&u2, 2)] {
        let c = jeffcott::dynamics::backward::cycle_from(&p, &u[..4], &s);
        assert_eq!(c.region, BackwardRegion::StickSlip, "{:?}", c.error);
        assert_eq!(c.steady.period, period, "at Omega {}", q4.p);
        println!(
            "Omega {:.6}: from the period-{period} branch, period {} (cycle time {:.8})",
            q4.p, c.steady.period, c.steady.cycle_time
        );
    }
    assert_eq!(
        b4.end,
        EndReason::Terminal {
            label: "merge".into()
        }
    );
    let last = b4.points.last().unwrap().p;
    let merge = b2
        .points
        .iter()
        .filter(|q| q.label == "PD" && (q.p - last).abs() < 1e-5)
        .count();
    assert_eq!(
        merge, 1,
        "the bubble ends at {last}, at a PD of the period-2 branch"
    );
}

/// The cascade along `FIG9_ROW` (`jeffcott continue backward-whirl-cascade --mu-o
/// 0.26126262626262625 --range 0.21:0.15`, depth 3): every coexistence interval it reports
/// is confirmed by direct iteration, and the first is the one found by hand above. At the
/// midpoint of each interval wider than 1e-4, each stable cycle present (by Newton at the
/// midpoint from its branch's nearest stable point) is iterated directly (the section map
/// alone, rtol 1e-12) and keeps its period: distinct attracting cycles at one `Omega`. The
/// interval of periods 1 and 2 starts at the period-1 branch's `PD` and ends at the fold
/// of the period-2 branch started from the rolling start's period-2 cycle (to 1e-6: an
/// independent start), and one of periods 2 and 4 follows the second doubling; there is a
/// period-8 branch, and more than one doubled branch of the period-1 branch. No `PD` is
/// switched at twice, and every `PD` not switched at says why.
#[test]
fn fig9_cascade_coexistence_is_confirmed_by_direct_iteration() {
    use jeffcott::continuation::backward::cascade::backward_cascade;
    use jeffcott::continuation::backward::BackwardFlow;
    use jeffcott::continuation::periodic::shooting::{newton_fixed_p, Shooting};
    use jeffcott::continuation::periodic::CycleParam;
    let set = branch_settings();
    let base = exact(0.21, FIG9_ROW);
    let c = backward_cascade(&base, CycleParam::Omega, (0.21, 0.15), 3, &set, 16).unwrap();
    for b in &c.branches {
        println!(
            "branch {} ({} turns) from {:?} at {:?}: {} points, end {:?}",
            b.index,
            b.branch.turns,
            b.parent,
            b.switched_at,
            b.branch.points.len(),
            b.branch.end
        );
    }
    for f in &c.failures {
        println!(
            "not switched at {} of branch {}: {}",
            f.at, f.branch, f.reason
        );
        assert!(!f.reason.is_empty());
    }
    let mut seen: Vec<(usize, f64)> = c
        .branches
        .iter()
        .filter_map(|b| b.parent.zip(b.switched_at))
        .collect();
    let n = seen.len();
    seen.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    seen.dedup();
    assert_eq!(seen.len(), n, "a PD switched at twice");
    let turns: Vec<Vec<usize>> = c.coexistence.iter().map(|x| x.turns.clone()).collect();
    println!(
        "coexistence: {:?}",
        c.coexistence
            .iter()
            .map(|x| (x.from, x.to, &x.turns))
            .collect::<Vec<_>>()
    );
    let first = c
        .coexistence
        .iter()
        .find(|x| x.turns == [1, 2])
        .expect("periods 1 and 2 coexist");
    assert_eq!(first.from, fig9_row_pd().p);
    let fold = fig9_row_branch(0.19116440753857022, 0.21)
        .points
        .iter()
        .filter(|q| q.label == "LPC")
        .map(|q| q.p)
        .fold(f64::MIN, f64::max);
    assert!(
        (first.to - fold).abs() < 1e-6,
        "{} against {fold}",
        first.to
    );
    assert!(turns.contains(&vec![2, 4]), "{turns:?}");
    assert!(
        c.branches.iter().any(|b| b.branch.turns == 8),
        "a period-8 branch"
    );
    assert!(c.branches.iter().filter(|b| b.parent == Some(0)).count() >= 2);
    let s = settings(false, true);
    for x in c.coexistence.iter().filter(|x| x.to - x.from > 1e-4) {
        let mid = 0.5 * (x.from + x.to);
        for &k in &x.segments {
            let seg = &c.segments[k];
            let b = &c.branches[seg.branch].branch;
            let q = b
                .points
                .iter()
                .filter(|q| q.p >= seg.from && q.p <= seg.to && q.info.floquet.max_modulus() <= 1.0)
                .min_by(|a, c| (a.p - mid).abs().total_cmp(&(c.p - mid).abs()))
                .expect("a stable point in the segment");
            let u = [q.stick_start, !q.stick_start]
                .into_iter()
                .find_map(|st| {
                    let f = BackwardFlow::new(b.base, b.param, b.turns, st);
                    newton_fixed_p(&Shooting(f), &q.u, mid, 1e-10, 12).ok()
                })
                .map(|(u, _)| u)
                .expect("the cycle at the midpoint");
            let d = jeffcott::dynamics::backward::cycle_from(&exact(mid, FIG9_ROW), &u[..4], &s);
            println!(
                "Omega {mid:.6}: branch {} ({} turns) -> period {}",
                seg.branch, seg.turns, d.steady.period
            );
            assert_eq!(d.region, BackwardRegion::StickSlip, "{:?}", d.error);
            assert_eq!(
                d.steady.period, seg.turns,
                "at {mid} from branch {}",
                seg.branch
            );
        }
    }
}
