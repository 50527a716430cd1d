//! Oracles for the lift-off curve below its `GS` point (issue 13, item 3): the
//! grazing-sliding stretch (`continuation::backward::grazing`) against the fold stretch's
//! end, the map's cells, the one-parameter branch through `GS` at fixed `mu_o`, and the
//! limit of the stick-slip cycle's multipliers as its stick interval vanishes.

use jeffcott::continuation::backward::branch::{continue_backward, BackwardBranch};
use jeffcott::continuation::backward::curves::{
    boundary_settings, lift_off_start, run_curve, BackwardCurves, BoundaryCurve, BoundaryRun,
    CurveBox, GRAZING,
};
use jeffcott::continuation::backward::grazing::{grazing_info, slip_shooting, GrazingProblem};
use jeffcott::continuation::backward::grazing_curve::grazing_stretch;
use jeffcott::continuation::backward::shooting::cycle_info;
use jeffcott::continuation::backward::{BackwardFlow, Motion};
use jeffcott::continuation::periodic::{CycleParam, OrbitOptions};
use jeffcott::continuation::problem::central_jacobian;
use jeffcott::continuation::{ContinuationProblem, Settings};
use jeffcott::dynamics::backward::{backward_cycle, BackwardRegion, BackwardSettings};
use jeffcott::stick_slip::Mode;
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

/// The lift-off curve with its grazing-sliding stretch on `Omega` 0.1 to 1.5, `mu_o`
/// 0.015 to 0.3 (the lift-off curve alone: no stick-onset curve).
fn lift_off_run() -> BoundaryRun {
    let bounds = CurveBox {
        omega: (0.1, 1.5),
        mu_o: (0.015, 0.3),
    };
    let set = boundary_settings();
    let base = exact(1.0, 0.1);
    let (prob, u, w) = lift_off_start(&base, 0.1, 0.5, 0.1, &set).expect("lift-off start");
    let mut run = run_curve(prob, u, w, bounds, &set).expect("lift-off curve");
    grazing_stretch(&mut run, bounds, &set);
    run
}

fn branch_settings() -> Settings {
    Settings {
        ds: 0.02,
        ds_max: 0.1,
        max_points: 400,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        ..Settings::default()
    }
}

/// The branch at `mu_o` from `w0` towards `w1`.
fn branch(mu: f64, w0: f64, w1: f64) -> BackwardBranch {
    continue_backward(
        &exact(w0, mu),
        CycleParam::Omega,
        w0,
        w1,
        &branch_settings(),
        40,
    )
    .unwrap_or_else(|e| panic!("branch at mu_o {mu}: {e}"))
}

/// The grazing-sliding stretch starts where the fold stretch ends: its first point `GS`
/// (the codim-2 point, located as a multiplier of the sliding side's limit through +1)
/// equals the fold stretch's last two points extrapolated linearly to stick fraction 0 (an
/// independent estimate, from the stick-slip side) to 1e-4; every point of the stretch
/// solves its defining system to 1e-8 and needs exactly the friction available at its
/// grazing point (`mu_needed / mu_o = 1` to 1e-6: the slip field there is the stick field);
/// at `mu_o` 0.05, 0.03 and 0.02 the map's cell 0.0025 below the curve lifts off, and the
/// branch at that `mu_o` meets `GS` at the curve's `Omega` (to 1e-6), stable stick-slip on
/// one side and the unstable slip cycle turning back on the other (a non-smooth fold);
/// above the curve the cell 0.0025 above is stick-slip at 0.05, while at 0.03 and 0.02 it
/// lifts off although the branch's stable cycle exists there (coexistence: the rolling
/// start lies outside its basin) and the cell 0.05 above is stick-slip.
#[test]
fn grazing_stretch_against_the_fold_end_the_map_cells_and_the_branch() {
    let run = lift_off_run();
    let k = run
        .points
        .iter()
        .position(|q| q.how == GRAZING)
        .unwrap_or_else(|| panic!("no grazing-sliding stretch: {:?}", run.ends));
    assert!(k >= 2, "{:?}", run.ends);
    let gs = &run.points[k];
    assert_eq!(gs.label, "GS", "{:?}", run.ends);
    let (a, b) = (&run.points[k - 1], &run.points[k - 2]);
    assert!(a.how != GRAZING && a.stick_fraction < 0.02, "{a:?}");
    let s = a.stick_fraction / (b.stick_fraction - a.stick_fraction);
    let (w, m) = (
        a.omega + s * (a.omega - b.omega),
        a.mu_o + s * (a.mu_o - b.mu_o),
    );
    assert!(
        (w - gs.omega).abs() < 1e-4 && (m - gs.mu_o).abs() < 1e-4,
        "GS ({}, {}) against the fold stretch's extrapolation ({w}, {m})",
        gs.omega,
        gs.mu_o
    );
    let g = run.grazing_problem().expect("the stretch's problem");
    for q in &run.points[k..] {
        assert_eq!(q.how, GRAZING);
        let r = run.residual_at(q).expect("residual");
        assert!(r.iter().all(|v| v.abs() < 1e-8), "{q:?}: {r:?}");
        let mut u = q.u.clone();
        u.push(q.mu_o);
        let info = g.info(&u, q.omega).expect("info");
        assert!((info.mu_ratio_at_min - 1.0).abs() < 1e-6, "{info:?}");
    }
    assert_eq!(run.points.last().unwrap().label, "EP", "{:?}", run.ends);
    let curves = BackwardCurves {
        curves: vec![run.clone()],
        failures: Vec::new(),
        bounds: CurveBox {
            omega: (0.1, 1.5),
            mu_o: (0.015, 0.3),
        },
    };
    const H: f64 = 0.0025;
    for mu in [0.05, 0.03, 0.02] {
        let w = curves
            .omega_at(BoundaryCurve::LiftOff, mu)
            .unwrap_or_else(|| panic!("no lift-off Omega at mu_o {mu}"));
        assert_eq!(
            region(w - H, mu),
            BackwardRegion::LiftOff,
            "{mu}: below {w}"
        );
        if mu == 0.05 {
            assert_eq!(
                region(w + H, mu),
                BackwardRegion::StickSlip,
                "{mu}: above {w}"
            );
        } else {
            assert_eq!(
                region(w + H, mu),
                BackwardRegion::LiftOff,
                "{mu}: above {w}"
            );
            assert_eq!(
                region(w + 0.05, mu),
                BackwardRegion::StickSlip,
                "{mu}: 0.05 above {w}"
            );
        }
        let b = branch(mu, w + 0.1, w - 0.1);
        let j = b
            .points
            .iter()
            .position(|q| q.label == "GS")
            .unwrap_or_else(|| panic!("no GS on the branch at mu_o {mu}: {:?}", b.end));
        let q = &b.points[j];
        assert!(
            (q.p - w).abs() < 1e-6,
            "mu_o {mu}: branch GS {} curve {w}",
            q.p
        );
        assert!(b.points[..j]
            .iter()
            .all(|q| q.info.motion == Motion::StickSlip && q.info.floquet.max_modulus() < 1.0));
        assert!(b.points[j + 1..]
            .iter()
            .all(|q| q.info.motion == Motion::Slip
                && q.info.floquet.max_modulus() > 1.0
                && q.p > w));
        assert!(b.points.iter().all(|q| q.p >= w - 1e-9), "below GS");
    }
}

/// The branch through `GS` at `mu_o = 0.05` (`continue backward-whirl --mu-o 0.05 --param
/// omega --range 0.5:0.3`): on the stick-slip side the stick fraction falls to below 1e-3,
/// and the last stick-slip point, `GS` and the first slip point are one continuous branch
/// (period and section state within 1e-4); the stick-slip cycle's largest multiplier
/// extrapolated linearly in the stick fraction to 0 from its last two points equals the
/// sliding side's limit at `GS` (`Phi(T, t*) S0 Phi(t*, 0)` of the grazing slip cycle,
/// `GrazingInfo::rho_sliding`) to 1e-3; `GS`'s own multipliers are the slip cycle's, which
/// the Filippov flow (`shooting::cycle_info`, events and saltation) and the smooth slip field
/// (`grazing::slip_orbit`) give alike, to 1e-8, at the first slip point.
#[test]
fn branch_through_gs_is_continuous_and_its_multipliers_have_the_sliding_limit() {
    let b = branch(0.05, 0.5, 0.3);
    let j = b
        .points
        .iter()
        .position(|q| q.label == "GS")
        .unwrap_or_else(|| panic!("no GS: {:?}", b.end));
    assert!(j >= 2 && j + 1 < b.points.len(), "{j} {}", b.points.len());
    let (s1, s2, gs, sl) = (
        &b.points[j - 1],
        &b.points[j - 2],
        &b.points[j],
        &b.points[j + 1],
    );
    assert_eq!(s1.info.motion, Motion::StickSlip);
    assert!(s1.info.stick_fraction < 1e-3, "{:?}", s1.info);
    assert!(s1.info.stick_fraction < s2.info.stick_fraction);
    assert_eq!(
        (gs.info.motion, sl.info.motion),
        (Motion::Slip, Motion::Slip)
    );
    for q in [s1, sl] {
        let d =
            q.u.iter()
                .zip(&gs.u)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
        assert!(d < 1e-4, "state {:?} against GS {:?}", q.u, gs.u);
        assert!((q.info.period - gs.info.period).abs() < 1e-4);
    }
    let g = GrazingProblem {
        base: exact(0.5, 0.05),
        turns: b.turns,
        mode: Mode::SlipPositive,
        opts: OrbitOptions::default(),
    };
    let mut u = gs.u.clone();
    u.push(0.05);
    let info = g.info(&u, gs.p).expect("GS info");
    assert!(info.v_rel_min.abs() < 1e-9, "{info:?}");
    let (r1, r2) = (s1.info.floquet.max_modulus(), s2.info.floquet.max_modulus());
    let (f1, f2) = (s1.info.stick_fraction, s2.info.stick_fraction);
    let limit = r1 - f1 * (r2 - r1) / (f2 - f1);
    assert!(
        (limit - info.rho_sliding).abs() < 1e-3,
        "branch {limit} sliding limit {}",
        info.rho_sliding
    );
    assert!(info.rho_sliding < 1.0 && info.rho_slip > 1.0, "{info:?}");
    // The first slip point by both integrations.
    let sh = slip_shooting(
        &exact(0.5, 0.05),
        CycleParam::Omega,
        b.turns,
        Mode::SlipPositive,
    );
    let smooth = grazing_info(&sh.0, &sl.u, sl.p).expect("smooth slip orbit");
    let flow = BackwardFlow::new(exact(0.5, 0.05), CycleParam::Omega, b.turns, false);
    let fil = cycle_info(&flow, &sl.u, sl.p).expect("Filippov orbit");
    assert!(smooth.v_rel_min > 0.0 && fil.switch_times.is_empty());
    let (a, c) = (smooth.floquet.nontrivial(), fil.floquet.nontrivial());
    for (x, y) in a.iter().zip(&c) {
        assert!(
            (x.0 - y.0).abs() < 1e-8 && (x.1 - y.1).abs() < 1e-8,
            "{a:?} {c:?}"
        );
    }
}

/// The grazing system's Jacobian (analytic shooting rows, the row of `min v_rel` from the
/// variational matrix at the located minimum, envelope theorem) against central
/// differences of its residual, at a point near `GS` for `mu_o = 0.05`, to 1e-5 relative.
#[test]
fn grazing_jacobian_against_central_differences() {
    let b = branch(0.05, 0.5, 0.3);
    let gs = b.points.iter().find(|q| q.label == "GS").expect("GS");
    let g = GrazingProblem {
        base: exact(0.5, 0.05),
        turns: b.turns,
        mode: Mode::SlipPositive,
        opts: OrbitOptions::default(),
    };
    let mut u = gs.u.clone();
    u.push(0.05);
    let (mut ju, mut jp) = (vec![0.0; 36], vec![0.0; 6]);
    g.jacobian(&u, gs.p, &mut ju, &mut jp).expect("jacobian");
    let (mut cu, mut cp) = (vec![0.0; 36], vec![0.0; 6]);
    central_jacobian(&g, &u, gs.p, &mut cu, &mut cp).expect("central differences");
    for k in 0..36 {
        assert!(
            (ju[k] - cu[k]).abs() < 1e-5 * (1.0 + cu[k].abs()),
            "u {k}: {} {}",
            ju[k],
            cu[k]
        );
    }
    for k in 0..6 {
        assert!((jp[k] - cp[k]).abs() < 1e-5 * (1.0 + cp[k].abs()), "p {k}");
    }
}
