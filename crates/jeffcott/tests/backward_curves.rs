//! Oracles for Fig. 9's two-parameter boundary curves (issue 13, item 3): the curve points
//! against the cells of the map (`jeffcott map backward-whirl`'s cell computation, direct
//! iteration from the rolling start) on a fine slice either side, and the stick-onset
//! condition against the event-driven stick exit of the ordinary shooting flow.

use jeffcott::continuation::backward::curves::{
    backward_curves, boundary_settings, lift_off_start, BoundaryCurve, CurveBox,
};
use jeffcott::continuation::backward::shooting::cycle_info;
use jeffcott::continuation::backward::{BackwardFlow, Motion};
use jeffcott::continuation::periodic::shooting::{newton_fixed_p, Shooting};
use jeffcott::continuation::periodic::CycleParam;
use jeffcott::dynamics::backward::{backward_cycle, BackwardRegion, BackwardSettings};
use jeffcott::{Params, SignModel};

fn exact(omega: f64, mu_o: f64) -> Params {
    let mut p = Params::default().with_mu_o(mu_o);
    p.omega = omega;
    p.friction.sign = SignModel::Exact;
    p
}

fn region(omega: f64, mu_o: f64) -> BackwardRegion {
    backward_cycle(&exact(omega, mu_o), &BackwardSettings::default()).region
}

/// Half the cell width of the fine slice the curve points are checked on (step 0.005 in
/// `Omega`, ten times finer than Fig. 9's 200-cell map at its low-`Omega` end).
const H: f64 = 0.0025;

/// The stick-onset curve over Fig. 9's box: at several `mu_o`, the map cell `H` above the
/// curve's `Omega` is pure stick and the one `H` below is stick-slip; at points of the
/// curve up to `Omega = 2`, the pure-stick cycle solved on the ordinary shooting flow (stick exit at `|mu| =
/// mu_o` an event) stays in stick with `mu_o` 0.1 % above the curve's and leaves it 0.1 %
/// below.
#[test]
fn stick_onset_curve_against_the_map_cells() {
    let bounds = CurveBox {
        omega: (0.1, 10.0),
        mu_o: (0.03, 0.3),
    };
    let c = backward_curves(&exact(1.0, 0.1), bounds, &boundary_settings());
    let run = c
        .curves
        .iter()
        .find(|r| r.curve == BoundaryCurve::StickOnset)
        .unwrap_or_else(|| panic!("{:?}", c.failures));
    // Both ends leave the box: mu_o = 0.3 at the top, Omega = 10 at the bottom (the curve
    // runs to large Omega as mu_o falls towards ~0.034; docs/backward-whirl.md).
    assert_eq!(run.points.first().unwrap().label, "EP");
    assert!((run.points.first().unwrap().mu_o - 0.3).abs() < 1e-6);
    assert!((run.points.last().unwrap().omega - 10.0).abs() < 1e-6);
    for mu in [0.035, 0.04, 0.05, 0.06, 0.08, 0.1, 0.15, 0.2, 0.25, 0.29] {
        let w = c
            .omega_at(BoundaryCurve::StickOnset, mu)
            .unwrap_or_else(|| panic!("no stick-onset Omega at mu_o = {mu}"));
        assert_eq!(
            region(w + H, mu),
            BackwardRegion::PureStick,
            "mu_o {mu}: above {w}"
        );
        assert_eq!(
            region(w - H, mu),
            BackwardRegion::StickSlip,
            "mu_o {mu}: below {w}"
        );
    }
    // The pure-stick cycle on the ordinary flow stays in stick 0.1 % above the curve's
    // mu_o and leaves it 0.1 % below, over the whole curve. (Above Omega 2 this failed
    // while `periodic::orbit` stopped at the minima of v_rel in slip but not at the maxima
    // of |mu_needed| in stick: the short excursion above the friction limit fell inside
    // one step and the stick exit was stepped over.)
    let stick = |q: &jeffcott::continuation::backward::curves::CurvePoint, mu: f64| {
        let flow = BackwardFlow::new(exact(q.omega, mu), CycleParam::Omega, run.turns, true);
        newton_fixed_p(&Shooting(flow.clone()), &q.u, q.omega, 1e-10, 12)
            .ok()
            .and_then(|(u, _)| cycle_info(&flow, &u, q.omega).ok())
    };
    let pure = |i: &Option<jeffcott::continuation::backward::BackwardInfo>| {
        i.as_ref().is_some_and(|i| i.motion == Motion::PureStick)
    };
    for q in run.points.iter().step_by(10) {
        assert!(pure(&stick(q, q.mu_o * 1.001)), "{} {}", q.omega, q.mu_o);
        let below = stick(q, q.mu_o * 0.999);
        assert!(!pure(&below), "{} {}: {below:?}", q.omega, q.mu_o);
    }
}

/// Every point of both curves on the quick figures' box solves its defining system: the
/// shooting residual and the condition below 1e-8 (the engine's and the walk's Newton
/// tolerance is 1e-9; the walk across the lift-off curve's kinks keeps it).
#[test]
fn curve_points_solve_their_defining_system() {
    let c = quick_curves();
    let mut bad = Vec::new();
    for run in &c.curves {
        assert!(run.points.len() > 10, "{:?}: {:?}", run.curve, run.ends);
        for q in &run.points {
            // Each point on its stretch's system (the grazing-sliding stretch's below GS).
            let r = run.residual_at(q).unwrap_or([f64::NAN; 6]);
            let ok = r.iter().all(|v| v.abs() < 1e-8);
            if !ok {
                bad.push((run.curve, q.omega, q.mu_o, q.label.clone(), r));
            }
        }
    }
    assert!(bad.is_empty(), "{bad:?}");
}

fn quick_curves() -> jeffcott::continuation::backward::curves::BackwardCurves {
    let bounds = CurveBox {
        omega: (0.1, 2.0),
        mu_o: (0.01, 0.3),
    };
    backward_curves(&exact(1.0, 0.1), bounds, &boundary_settings())
}

/// The lift-off curve against the map's cells (issue 13, item 5). The curve is the fold of
/// the stick-slip cycle (its largest multiplier passes 1 there: a saddle-node of cycles).
/// Below the fold no such cycle exists, and at mu_o 0.07 and 0.1 the map's cells `DW` and
/// `DW / 5` below the curve lift off. Above it: at mu_o 0.07 the cell `DW / 5` above is
/// stick-slip; at mu_o 0.1 the cell `DW` above is stick-slip, while the cell `DW / 5` above
/// lifts off (coexistence next to the fold: the branch's
/// stable cycle exists there, docs/backward-whirl.md, and the rolling start lies outside
/// its shrinking basin). At mu_o 0.25 the
/// curve's point is above the map's boundary: the cell just below is stick-slip on a cycle
/// of another period (the rolling start settles elsewhere).
#[test]
fn lift_off_curve_against_the_map_cells() {
    const DW: f64 = 0.01;
    let c = quick_curves();
    let run = c
        .curves
        .iter()
        .find(|r| r.curve == BoundaryCurve::LiftOff)
        .unwrap_or_else(|| panic!("{:?}", c.failures));
    for mu in [0.07, 0.1] {
        let q = run
            .points
            .iter()
            .min_by(|a, b| (a.mu_o - mu).abs().total_cmp(&(b.mu_o - mu).abs()))
            .unwrap();
        assert!((q.mu_o - mu).abs() < 0.01, "no curve point near mu_o {mu}");
        let (w, m) = (q.omega, q.mu_o);
        for d in [DW, 0.2 * DW] {
            assert_eq!(
                region(w - d, m),
                BackwardRegion::LiftOff,
                "({w}, {m}) {d} below"
            );
        }
        if mu == 0.07 {
            assert_eq!(
                region(w + 0.2 * DW, m),
                BackwardRegion::StickSlip,
                "({w}, {m})"
            );
        } else {
            assert_eq!(
                region(w + 0.2 * DW, m),
                BackwardRegion::LiftOff,
                "({w}, {m})"
            );
            let cell = backward_cycle(&exact(w + DW, m), &BackwardSettings::default());
            assert_eq!(
                cell.region,
                BackwardRegion::StickSlip,
                "({w}, {m}) {DW} above"
            );
        }
    }
    // mu_o 0.25: the period-1 branch's loss of stability and the map's cell just below.
    let (_, u, w) = lift_off_start(&exact(1.0, 0.25), 0.25, 0.5, 0.1, &boundary_settings())
        .expect("the branch at mu_o 0.25 loses stability");
    let cell = backward_cycle(&exact(w - 0.5 * DW, 0.25), &BackwardSettings::default());
    assert_eq!(cell.region, BackwardRegion::StickSlip, "{w}");
    let settled = cell.shooting.expect("the cell's cycle by Newton").period;
    assert!((settled - u[4]).abs() > 0.2 * u[4], "{settled} {}", u[4]);
    // Two starts agree: the branch's loss of stability at mu_o 0.25 (continued from
    // Omega 0.5 down) is the curve's point there (continued from mu_o 0.1), and the curve
    // has a point at mu_o 0.15 (where the branch's start once failed) between them.
    let w25 = c
        .omega_at(BoundaryCurve::LiftOff, 0.25)
        .expect("lift-off at 0.25");
    assert!((w25 - w).abs() < 1e-6, "{w25} {w}");
    let w15 = c
        .omega_at(BoundaryCurve::LiftOff, 0.15)
        .expect("lift-off at 0.15");
    let w10 = c
        .omega_at(BoundaryCurve::LiftOff, 0.1)
        .expect("lift-off at 0.1");
    assert!(w25 < w15 && w15 < w10, "{w25} {w15} {w10}");
}

/// The lift-off curve is traced once and ends with its reason (issue 13): on main c53cf6f
/// the restart past its lower end landed on the curve 30 points back and the second half
/// retraced it to the top of the box (every `mu_o` level crossed twice), both ends reading
/// `box edge in mu_o`. Now each `mu_o` level of the fold stretch is crossed once, one end is
/// the box's top edge (`EP`) and the fold stretch's other end is where the critical cycle's
/// stick interval vanishes (stick fraction below 0.02 and falling), followed by the
/// grazing-sliding stretch from its first point `GS` (the codim-2 point; the stretch itself
/// in `backward_curves_gs.rs`). Below that point's `mu_o` the fold is not the boundary: at
/// `mu_o = 0.062` the branch from `Omega = 0.5` down keeps an attracting stick-slip cycle
/// (no `LPC`, every point stable) until its stick fraction is below 1e-3 and it meets `GS`
/// (the stable cycle loses its stick interval before any fold), as the codim-2 point where
/// the fold meets that boundary requires.
#[test]
fn lift_off_curve_traced_once_and_ends_where_its_stick_interval_vanishes() {
    use jeffcott::continuation::arclength::Settings;
    use jeffcott::continuation::backward::branch::continue_backward;
    use jeffcott::continuation::backward::curves::GRAZING;
    let c = quick_curves();
    let run = c
        .curves
        .iter()
        .find(|r| r.curve == BoundaryCurve::LiftOff)
        .unwrap_or_else(|| panic!("{:?}", c.failures));
    let fold: Vec<_> = run.points.iter().filter(|q| q.how != GRAZING).collect();
    for mu in [0.07, 0.08, 0.1, 0.15, 0.2, 0.25] {
        let n = fold
            .windows(2)
            .filter(|w| (w[0].mu_o - mu) * (w[1].mu_o - mu) <= 0.0)
            .count();
        assert_eq!(n, 1, "mu_o = {mu} crossed {n} times: {:?}", run.ends);
    }
    // No point twice in a row (a restart's first point is the walk's last one).
    for w in run.points.windows(2) {
        let d = (w[0].omega - w[1].omega).hypot(w[0].mu_o - w[1].mu_o);
        assert!(d > 1e-7, "repeated point ({}, {})", w[0].omega, w[0].mu_o);
    }
    let k = run
        .points
        .iter()
        .position(|q| q.how == GRAZING)
        .unwrap_or_else(|| panic!("no grazing-sliding stretch: {:?}", run.ends));
    let top = run.points.first().unwrap();
    assert_eq!(top.label, "EP", "{:?}", run.ends);
    assert!((top.mu_o - 0.3).abs() < 1e-9, "{}", top.mu_o);
    let gs = &run.points[k];
    assert_eq!(gs.label, "GS", "{:?}", run.ends);
    assert!(
        run.ends[1].contains("stick interval vanishes"),
        "{}",
        run.ends[1]
    );
    let end = &run.points[k - 1];
    assert!(
        end.stick_fraction > 0.0 && end.stick_fraction < 0.02,
        "{end:?}"
    );
    assert!(gs.mu_o > 0.06 && gs.mu_o < 0.065, "{gs:?}");
    // The stick fraction falls towards the fold stretch's end over its last points.
    let tail: Vec<f64> = run.points[k - 4..k]
        .iter()
        .map(|q| q.stick_fraction)
        .collect();
    assert!(tail.windows(2).all(|w| w[0] > w[1]), "{tail:?}");
    // Below the GS point's mu_o: the stable stick-slip cycle loses its stick interval
    // before it folds.
    let mu = 0.062;
    assert!(mu < gs.mu_o);
    let set = Settings {
        ds: 0.02,
        ds_max: 0.1,
        max_points: 250,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        ..Settings::default()
    };
    let b = continue_backward(&exact(0.5, mu), CycleParam::Omega, 0.5, 0.3, &set, 40).unwrap();
    assert!(b.points.iter().all(|q| q.label != "LPC"), "{:?}", b.end);
    let j = b
        .points
        .iter()
        .position(|q| q.label == "GS")
        .unwrap_or_else(|| panic!("no GS at mu_o {mu}: {:?}", b.end));
    assert!(
        b.points[..j]
            .iter()
            .all(|q| q.info.floquet.max_modulus() < 1.0),
        "an unstable point"
    );
    let end = &b.points[j - 1];
    assert!(end.info.stick_fraction < 1e-3, "{:?}", end.info);
    assert!(end.p > gs.omega, "{} {}", end.p, gs.omega);
}

/// The stick-onset curve's `ST` test (the pure-stick cycle's stability, `rho - 1`) takes
/// `rho` from the section map's Jacobian (`section_rho`). Oracle: the stick subspace's
/// 2 x 2 section map `M2` (`stick_cycle::solve_stick_cycle`, Newton on the stick flow in
/// `psi`, an independent integration), whose eigenvalues are the cycle's non-trivial
/// multipliers: at every 10th point of the curve the two agree to 1e-8. The old choice (the
/// monodromy's largest multiplier once the one nearest 1 is taken as trivial) is printed
/// beside them.
#[test]
fn stick_onset_stability_test_uses_the_section_map() {
    use jeffcott::continuation::arclength::TestFunctions;
    use jeffcott::continuation::backward::curves::{BoundaryTests, STICK_MU};
    use jeffcott::continuation::backward::stick_cycle::solve_stick_cycle;
    use jeffcott::continuation::periodic::{floquet, OrbitOptions};
    let bounds = CurveBox {
        omega: (0.1, 10.0),
        mu_o: (0.03, 0.3),
    };
    let c = backward_curves(&exact(1.0, 0.1), bounds, &boundary_settings());
    let run = c
        .curves
        .iter()
        .find(|r| r.curve == BoundaryCurve::StickOnset)
        .unwrap_or_else(|| panic!("{:?}", c.failures));
    let prob = run.problem(true);
    let tests = BoundaryTests {
        bounds,
        curve: BoundaryCurve::StickOnset,
    };
    let k = tests.names().iter().position(|n| n == "ST").unwrap();
    let mut worst_old: f64 = 0.0;
    for q in run.points.iter().step_by(10) {
        let mut u = q.u.clone();
        u.push(q.mu_o);
        let st = tests.eval(&prob, &u, q.omega, &[]).unwrap()[k] + 1.0;
        let z = [q.u[0], q.u[1], q.u[2], q.u[3]];
        let (cyc, _) = solve_stick_cycle(
            &exact(q.omega, STICK_MU),
            &z,
            run.turns,
            &OrbitOptions::default(),
            1e-12,
        )
        .unwrap_or_else(|e| panic!("{} {}: {e}", q.omega, q.mu_o));
        let m2 = cyc.info.floquet.max_modulus();
        let flow = prob.flow(q.mu_o).unwrap();
        let end = flow.orbit(q.omega, &q.u[..4], q.u[4], true).unwrap();
        let old = floquet(&end.phi.unwrap(), 4, true).max_modulus();
        eprintln!(
            "Omega {:.4} mu_o {:.4}: section {st:.12} M2 {m2:.12} old {old:.12} |old - M2| {:.1e}",
            q.omega,
            q.mu_o,
            (old - m2).abs()
        );
        worst_old = worst_old.max((old - m2).abs());
        assert!((st - m2).abs() < 1e-8, "{} {}: {st} {m2}", q.omega, q.mu_o);
    }
    eprintln!("largest |old - M2| {worst_old:.1e}");
}
