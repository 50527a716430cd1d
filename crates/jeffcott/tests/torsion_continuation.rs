//! Issue 18, item 3: the torsion map's limit-cycle decision by continuation
//! (`LcMethod::Continuation`, `maps::torsion_continuation`) against simulation
//! (`LcMethod::Simulate`, `maps::limit_cycle`) on 100 x 100 grids of Fig. 6(a), 6(b) and
//! Fig. 8 (zeta_t = 0.01), exact friction as `jeffcott map` runs them.
//!
//! A Hopf-unstable cell that the continuation's rules C and L do not decide is simulated by
//! `torsion_cell_planned` with the very call (`limit_cycle::hopf_outcome`, same inputs)
//! that `simulate` makes, so both methods give it the same region by construction; the
//! test therefore simulates exactly the cells rules C and L decide (every one of them, no
//! subsample) and compares those. Cost: the three maps' row plans (the branches continued
//! through grazing for rule L) and rule C's cells, the slowest cells of a simulated map
//! (next to the Hopf curve, where the growth rate is smallest); rule L's cells lift off
//! after a few hundred time units each.

use jeffcott::friction::FrictionLaw;
use jeffcott::maps::torsion::{
    decided_by_plan, lift_off_by_plan, torsion_cell, TorsionOptions, TorsionRegion,
};
use jeffcott::maps::torsion_continuation::{row_plans, LcMethod, RowPlan};
use jeffcott::maps::{Grid, GridAxis, LawFamily, MapBase, MuM};
use jeffcott::{Params, SignModel};
use rayon::prelude::*;

fn base(zeta_t: f64, cubic: bool) -> MapBase {
    let mut p = Params::default().with_sign(SignModel::Exact);
    p.zeta_t = zeta_t;
    if cubic {
        p.friction.law = FrictionLaw::Cubic {
            mu_o: 0.5,
            mu_m: 0.5 / 1.5,
            v_m: 1.0,
        };
    }
    let mut b = MapBase::new(p);
    if cubic {
        b.family = LawFamily::Cubic {
            v_m: 1.0,
            mu_m: MuM::Ratio(1.5),
        };
    }
    b
}

/// The grid of the figures' recipes (`figures_cmd.rs`: Omega 0.5..4, mu_o 0..1) at 100 x 100.
fn grid() -> Grid {
    Grid {
        omega: GridAxis::new(0.5, 4.0, 100).unwrap(),
        mu_o: GridAxis::new(0.0, 1.0, 100).unwrap(),
    }
}

struct Agreement {
    hopf_cells: usize,
    decided: usize,
    /// Omega, mu_o, the continuation's region, the simulation's.
    differing: Vec<(f64, f64, TorsionRegion, TorsionRegion)>,
}

fn compare(name: &str, b: &MapBase) -> Agreement {
    let g = grid();
    let plans: Vec<RowPlan> = row_plans(b, &g);
    let eig_only = TorsionOptions {
        limit_cycles: false,
        compliant: false,
        ..TorsionOptions::default()
    };
    let simulate = TorsionOptions {
        compliant: false,
        method: LcMethod::Simulate,
        ..TorsionOptions::default()
    };
    type Decided = (f64, f64, TorsionRegion, TorsionRegion);
    let cells: Vec<(bool, Option<Decided>)> = (0..g.len())
        .into_par_iter()
        .map(|k| {
            let (w, m) = g.cell(k);
            let c = torsion_cell(b, w, m, &eig_only).unwrap();
            if c.region != TorsionRegion::Hopf {
                return (false, None);
            }
            let plan = &plans[k / g.omega.n];
            let root = c.primary_root().unwrap();
            let by_plan = if decided_by_plan(plan, w, &root.eig).is_some() {
                TorsionRegion::HopfCycle
            } else if lift_off_by_plan(plan, w, &root.eig).is_some() {
                TorsionRegion::HopfLiftOff
            } else {
                return (true, None);
            };
            // Rule C or L decided; simulation decides for itself.
            let s = torsion_cell(b, w, m, &simulate).unwrap();
            (true, Some((w, m, by_plan, s.region)))
        })
        .collect();
    let hopf_cells = cells.iter().filter(|c| c.0).count();
    let decided: Vec<_> = cells.iter().filter_map(|c| c.1).collect();
    let lift_off = decided
        .iter()
        .filter(|c| c.2 == TorsionRegion::HopfLiftOff)
        .count();
    let differing: Vec<_> = decided.iter().copied().filter(|c| c.2 != c.3).collect();
    println!(
        "{name}: {hopf_cells} Hopf-unstable cells, {} decided by continuation ({} by rule C, \
         {lift_off} by rule L), {} differ",
        decided.len(),
        decided.len() - lift_off,
        differing.len()
    );
    for (w, m, c, r) in &differing {
        println!(
            "  differs: Omega = {w}, mu_o = {m}: continuation {}, simulate {}",
            c.name(),
            r.name()
        );
    }
    Agreement {
        hopf_cells,
        decided: decided.len(),
        differing,
    }
}

/// The bar: the same region in at least 99.5 % of the Hopf-unstable cells of the
/// map (the differing cells are listed above and explained in docs/maps.md).
fn check(name: &str, b: &MapBase) {
    let a = compare(name, b);
    assert!(a.hopf_cells > 0, "{name}: no Hopf-unstable cell");
    // The rules must decide a real share of the cells, or the test compares nothing.
    assert!(
        a.decided * 10 > a.hopf_cells,
        "{name}: continuation decided {} of {}",
        a.decided,
        a.hopf_cells
    );
    let agree = 1.0 - a.differing.len() as f64 / a.hopf_cells as f64;
    assert!(agree >= 0.995, "{name}: agreement {agree}");
}

#[test]
fn continuation_agrees_with_simulation_on_fig_6a() {
    check("Fig. 6(a), zeta_t = 0", &base(0.0, false));
}

#[test]
fn continuation_agrees_with_simulation_on_fig_6b() {
    check("Fig. 6(b), zeta_t = 0.01", &base(0.01, false));
}

#[test]
fn continuation_agrees_with_simulation_on_fig_8() {
    check("Fig. 8, cubic v_m = 1, zeta_t = 0.01", &base(0.01, true));
}

/// Issue 18 item 3: the cell of Fig. 6(a)'s 100 x 100 map with `coexisting_cycle = true`
/// (Omega = 1.7374, mu_o = 0.697; docs/maps.md). The map's decision: the perturbed
/// equilibrium lifts off and the row's plan has a stable continued cycle in contact there.
/// Confirmed independently: the cycle solved by shooting at the cell's parameters and then
/// integrated by the stick-slip integrator (the map's transient engine, not the shooting's
/// orbit integrator) for 100 periods stays in contact and closes on itself.
#[test]
fn a_stable_cycle_in_contact_coexists_with_lift_off_in_fig_6a() {
    use jeffcott::continuation::periodic::branch::{continue_cycles, start_at_hopf};
    use jeffcott::continuation::periodic::hopf::hopf_at;
    use jeffcott::continuation::periodic::{
        newton_fixed_p, CycleParam, OrbitOptions, RigidCycles, Shooting,
    };
    use jeffcott::continuation::Settings;
    use jeffcott::dynamics::frame::PsiFrame;
    use jeffcott::maps::torsion::torsion_cell_planned;
    use jeffcott::maps::torsion_continuation::row_plan;
    use jeffcott::ode::OutputTimes;
    use jeffcott::stick_slip::{self, End};
    use jeffcott::{ExactOptions, RigidContactModel};

    let b = base(0.0, false);
    let g = grid();
    let (w, m) = (g.omega.value(35), g.mu_o.value(69));
    let nodes: Vec<f64> = (30..=40).map(|k| g.omega.value(k)).collect();
    let plan = row_plan(&b, m, &nodes);
    let opt = TorsionOptions {
        compliant: false,
        ..TorsionOptions::default()
    };
    let c = torsion_cell_planned(&b, w, m, &opt, Some(&plan)).unwrap();
    assert_eq!(
        c.region,
        TorsionRegion::HopfLiftOff,
        "the perturbed equilibrium"
    );
    assert_eq!(c.coexisting_cycle, Some(true), "plan {plan:?}");
    let wh = plan
        .stable_cycles
        .iter()
        .find(|s| s.contains(w))
        .unwrap()
        .hopf_omega;

    // The cycle at (w, m): the Hopf-born branch, then Newton at Omega = w from its nearest
    // stable point in contact.
    let sys = RigidCycles {
        base: b.at(wh, m),
        param: CycleParam::Omega,
        opts: OrbitOptions::default(),
    };
    let root = torsion_cell(&b, wh, m, &opt)
        .unwrap()
        .primary_root()
        .unwrap()
        .whirl
        .branch;
    let hp = hopf_at(&sys, wh, root).unwrap();
    let start = start_at_hopf(&sys, &hp, 0.05).unwrap();
    let set = Settings {
        ds: 0.02,
        ds_max: 0.1,
        max_points: 300,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        p_min: nodes[0],
        p_max: nodes[nodes.len() - 1],
        direction: -1.0,
        ..Settings::default()
    };
    let br = continue_cycles(&sys, &start, &set).unwrap();
    let q = br
        .points
        .iter()
        .filter(|q| q.info.floquet.n_unstable() == 0 && q.info.f_n_min > 0.0)
        .min_by(|a, b| (a.p - w).abs().total_cmp(&(b.p - w).abs()))
        .unwrap();
    let (u, _) = newton_fixed_p(&Shooting(sys.clone()), &q.u, w, 1e-11, 30).unwrap();
    let period = u[4];
    let y0 = PsiFrame::to_model(&u[..4]);
    let model = RigidContactModel::new(b.at(w, m)).unwrap();
    let opts = ExactOptions::default();
    let n_periods = 100.0;
    let sol = stick_slip::integrate(
        &model,
        0.0,
        &y0,
        n_periods * period,
        &opts,
        &OutputTimes::Steps,
        &[],
    )
    .unwrap();
    assert_ne!(
        sol.end,
        End::LiftOff,
        "the cycle lifts off at tau = {}",
        sol.t_final
    );
    let f_n_min = sol
        .t
        .iter()
        .zip(&sol.y)
        .map(|(t, y)| stick_slip::observables(&model, *t, y).f_n)
        .fold(f64::INFINITY, f64::min);
    assert!(f_n_min > 0.0, "F_n min {f_n_min} along the cycle");
    // Back on itself after 100 periods (gamma advances by Omega T per period in the
    // rotating sense; psi, theta and the rates repeat): 1e-4 is far above the shooting's
    // 1e-11 and the integrator's rtol times 100 periods, and far below the cycle's
    // amplitude (a drift onto another motion would show at that level).
    let z_end = PsiFrame::new(b.at(w, m))
        .unwrap()
        .from_model(sol.t_final, &sol.y_final);
    let gap: f64 = (0..4).map(|i| (z_end[i] - u[i]).abs()).fold(0.0, f64::max);
    assert!(
        gap < 1e-4,
        "after {n_periods} periods the state is {gap} from the start"
    );
    println!("coexisting cycle at Omega = {w}, mu_o = {m}: period {period}, F_n min {f_n_min}, closure {gap}; the perturbed equilibrium lifts off at tau = {}", c.cycle.unwrap().t_end);
}
