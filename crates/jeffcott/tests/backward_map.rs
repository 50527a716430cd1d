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

fn run(p: &Params, shooting: bool, tight: bool) -> BackwardCycle {
    let mut s = BackwardSettings::default();
    s.steady.shooting = shooting;
    s.capture = shooting;
    if tight {
        s.steady.rtol = 1e-12;
        s.steady.atol = 1e-13;
        s.steady.tol = 1e-11;
        s.steady.t_max = 2e4;
    }
    backward_cycle(p, &s)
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
/// cell. Both at rtol 1e-12 with section states repeating to 1e-11: the two cycles are the
/// same fixed point to about 1e-10 (the repetition test over 1 - |mu| ~ 5e-3), so 1e-8
/// leaves two orders for the period and the stick time located as events.
#[test]
fn captured_cycle_matches_direct_iteration() {
    for (w, mu) in [(9.8, 0.0288), (0.66, 0.054), (5.0, 0.2)] {
        let p = exact(w, mu);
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
    }
}
