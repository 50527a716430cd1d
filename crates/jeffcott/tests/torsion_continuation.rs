//! Issue 18, item 3: the torsion map's limit-cycle decision by continuation
//! (`LcMethod::Continuation`, `maps::torsion_continuation`) against simulation
//! (`LcMethod::Simulate`, `maps::limit_cycle`) on 100 x 100 grids of Fig. 6(a), 6(b) and
//! Fig. 8 (zeta_t = 0.01), exact friction as `jeffcott map` runs them.
//!
//! A Hopf-unstable cell that the continuation's rules C and L do not decide is simulated by
//! `torsion_cell_planned` with the very call (`limit_cycle::hopf_outcome`, same inputs)
//! that `simulate` makes, so both methods give it the same region by construction; the
//! test therefore simulates exactly the cells rules C and L decide, on their rows and by
//! the column walks (`maps::column_walk`; every one of them, no subsample), and compares
//! those. Cost: the three maps' row plans (the branches continued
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
    type Decided = (f64, f64, TorsionRegion, TorsionRegion, bool);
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
            // Rule C or L decided (on the row or by a column walk); simulation decides
            // for itself.
            let walk = plan
                .walk_decides
                .iter()
                .chain(&plan.walk_lifts_off)
                .any(|s| s.contains(w));
            let s = torsion_cell(b, w, m, &simulate).unwrap();
            (true, Some((w, m, by_plan, s.region, walk)))
        })
        .collect();
    let hopf_cells = cells.iter().filter(|c| c.0).count();
    let decided: Vec<_> = cells.iter().filter_map(|c| c.1).collect();
    let lift_off = decided
        .iter()
        .filter(|c| c.2 == TorsionRegion::HopfLiftOff)
        .count();
    let walked = |rule: TorsionRegion| decided.iter().filter(|c| c.4 && c.2 == rule).count();
    let differing: Vec<_> = decided
        .iter()
        .filter(|c| c.2 != c.3)
        .map(|c| (c.0, c.1, c.2, c.3))
        .collect();
    println!(
        "{name}: {hopf_cells} Hopf-unstable cells, {} decided by continuation ({} by rule C, \
         {lift_off} by rule L; of these by column walks {} and {}), {} differ",
        decided.len(),
        decided.len() - lift_off,
        walked(TorsionRegion::HopfCycle),
        walked(TorsionRegion::HopfLiftOff),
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

/// Fig. 6(b)'s row mu_o = 0.1010 (row 10 of 100), exact friction: the supercritical Hopf
/// point near Omega = 2.06 and the `PD` of its cycle near 2.2066 (docs/maps.md, "Rule
/// P"). The row plan on the nodes 40..=90 of the 100 x 100 grid (Omega 1.91 to 3.77:
/// they hold the Hopf point and both stretches of the doubled orbit).
fn fig_6b_row_10() -> (MapBase, Vec<f64>, f64) {
    let g = grid();
    let nodes: Vec<f64> = (40..=90).map(|k| g.omega.value(k)).collect();
    (base(0.01, false), nodes, g.mu_o.value(10))
}

/// The period-2 orbit `(z0, T2)` of the rigid model at `(w, m)`, by shooting at the cell's
/// own parameters: the Hopf-born branch from the Hopf point `wh` continued as `jeffcott
/// continue cycles --from-hopf` does (ds 0.02, ds_max 0.1, to Omega 4), the doubled
/// branch from its first `PD` as `--from-branch --at PD` does, then Newton at Omega = `w`
/// (tolerance 1e-11) from the doubled branch's point nearest `w`. Not the row plan's
/// branches (other steps and range) nor its node solves.
fn doubled_orbit_at(b: &MapBase, m: f64, wh: f64, w: f64) -> Vec<f64> {
    use jeffcott::continuation::periodic::CycleParam;
    doubled_orbit(b, CycleParam::Omega, (wh, m), w, 4.0).0
}

/// The period-2 orbit at the cell whose parameter `param` is `p` (the other that of the
/// Hopf point `hopf`, `(Omega, mu_o)`), by shooting: the Hopf-born branch continued in
/// `param` from the Hopf point up to `p_max` as `jeffcott continue cycles --from-hopf`
/// does (ds 0.02, ds_max 0.1, 300 points), the doubled branch from its first `PD` as
/// `--from-branch --at PD` does, then Newton at `p` (tolerance 1e-11) from the doubled
/// branch's point nearest `p`. Returns the orbit `(z0, T2)` and the doubled branch's
/// grazing point (`GR`), if it has one.
fn doubled_orbit(
    b: &MapBase,
    param: jeffcott::continuation::periodic::CycleParam,
    hopf: (f64, f64),
    p: f64,
    p_max: f64,
) -> (Vec<f64>, Option<f64>) {
    use jeffcott::continuation::periodic::branch::{continue_cycles, start_at_hopf, start_at_pd};
    use jeffcott::continuation::periodic::hopf::hopf_at;
    use jeffcott::continuation::periodic::{
        newton_fixed_p, CycleParam, OrbitOptions, RigidCycles, Shooting,
    };
    use jeffcott::continuation::Settings;
    let ph = match param {
        CycleParam::Omega => hopf.0,
        CycleParam::MuO => hopf.1,
    };
    let sys = RigidCycles {
        base: b.at(hopf.0, hopf.1),
        param,
        opts: OrbitOptions::default(),
    };
    let opt = TorsionOptions {
        compliant: false,
        ..TorsionOptions::default()
    };
    let root = torsion_cell(b, hopf.0, hopf.1, &opt)
        .unwrap()
        .primary_root()
        .unwrap()
        .whirl
        .branch;
    let hp = hopf_at(&sys, ph, root).unwrap();
    let set = |lo: f64| Settings {
        ds: 0.02,
        ds_max: 0.1,
        max_points: 300,
        p_min: lo,
        p_max,
        direction: 1.0,
        ..Settings::default()
    };
    let p1 = continue_cycles(&sys, &start_at_hopf(&sys, &hp, 0.05).unwrap(), &set(ph)).unwrap();
    let pd = p1.points.iter().find(|q| q.label == "PD").unwrap();
    let start = start_at_pd(&sys, &pd.u, pd.p, 0.02).unwrap();
    let p2 = continue_cycles(&sys, &start, &set(pd.p)).unwrap();
    let gr = p2.points.iter().find(|q| q.label == "GR").map(|q| q.p);
    let q = p2
        .points
        .iter()
        .min_by(|a, b| (a.p - p).abs().total_cmp(&(b.p - p).abs()))
        .unwrap();
    let (u, _) = newton_fixed_p(&Shooting(sys.clone()), &q.u, p, 1e-11, 30).unwrap();
    assert!(
        (u[4] - 2.0 * pd.info.period).abs() < 0.1 * pd.info.period,
        "period {} against the PD's {}",
        u[4],
        pd.info.period
    );
    (u, gr)
}

/// What the stick-slip integrator (the map's transient engine, not the shooting's orbit
/// integrator) says about the orbit `u = (z0, T2)` at `(w, m)`: the largest non-trivial
/// multiplier of the finite-difference monodromy over `T2` (central differences, step
/// 1e-6, rtol 1e-12; checked by the trivial multiplier's distance from 1, about 1e-9 here), the trivial one's distance from 1, the state's distance after half the period
/// (how far from period 1), after 100 periods (closure), the smallest `F_n` over them, and
/// whether it lifted off.
struct Integrated {
    max_multiplier: f64,
    trivial_error: f64,
    half_period_gap: f64,
    closure: f64,
    f_n_min: f64,
    lifted_off: bool,
}

fn integrate_orbit(b: &MapBase, w: f64, m: f64, u: &[f64]) -> Integrated {
    use jeffcott::dynamics::frame::PsiFrame;
    use jeffcott::ode::{Options, OutputTimes};
    use jeffcott::stick_slip::{self, End};
    use jeffcott::{ExactOptions, RigidContactModel};
    let p = b.at(w, m);
    let model = RigidContactModel::new(p).unwrap();
    let frame = PsiFrame::new(p).unwrap();
    let opts = ExactOptions {
        ode: Options {
            rtol: 1e-12,
            atol: 1e-14,
            ..Options::default()
        },
        ..ExactOptions::default()
    };
    let t2 = u[4];
    let flow = |z0: &[f64], t: f64| {
        let y0 = PsiFrame::to_model(z0);
        let s =
            stick_slip::integrate(&model, 0.0, &y0, t, &opts, &OutputTimes::Steps, &[]).unwrap();
        (frame.from_model(s.t_final, &s.y_final), s)
    };
    let h = 1e-6;
    let mut mono = vec![0.0; 16];
    for j in 0..4 {
        let (mut zp, mut zm) = (u[..4].to_vec(), u[..4].to_vec());
        zp[j] += h;
        zm[j] -= h;
        let (a, _) = flow(&zp, t2);
        let (c, _) = flow(&zm, t2);
        for i in 0..4 {
            mono[i * 4 + j] = (a[i] - c[i]) / (2.0 * h);
        }
    }
    let e = jeffcott::stability::eigenvalues(&mono, 4);
    let mut mu: Vec<(f64, f64)> = e.re.into_iter().zip(e.im).collect();
    let k = (0..4)
        .min_by(|&i, &j| {
            let d = |k: usize| (mu[k].0 - 1.0).hypot(mu[k].1);
            d(i).total_cmp(&d(j))
        })
        .unwrap();
    let trivial = mu.remove(k);
    let max_multiplier = mu.iter().map(|(re, im)| re.hypot(*im)).fold(0.0, f64::max);
    let (z_half, _) = flow(&u[..4], 0.5 * t2);
    let half_period_gap = (0..4).map(|i| (z_half[i] - u[i]).abs()).fold(0.0, f64::max);
    let n_periods = 100.0;
    let (z_end, sol) = flow(&u[..4], n_periods * t2);
    let f_n_min = sol
        .t
        .iter()
        .zip(&sol.y)
        .map(|(t, y)| stick_slip::observables(&model, *t, y).f_n)
        .fold(f64::INFINITY, f64::min);
    Integrated {
        max_multiplier,
        trivial_error: (trivial.0 - 1.0).hypot(trivial.1),
        half_period_gap,
        closure: (0..4).map(|i| (z_end[i] - u[i]).abs()).fold(0.0, f64::max),
        f_n_min,
        lifted_off: sol.end == End::LiftOff,
    }
}

/// The checks of a stable period-2 orbit in contact `u` at `(w, m)` (`r` its stick-slip
/// integration, [`integrate_orbit`], whose numbers it prints; `at` names the cell in the
/// messages): it does not lift
/// off, stays in contact, closes on itself after 100 periods to 1e-4 (far above the
/// shooting's 1e-11 and rtol 1e-12 over 100 periods, far below the orbit's amplitude: a
/// drift onto another motion shows at that level), is 1e-2 or more away from its start
/// half a period on (period 2, not period 1 traversed twice), has its finite-difference
/// multipliers inside the unit circle (the trivial one within 1e-6 of 1), and the
/// shooting's monodromy (variational equations with saltation, continued in `param`)
/// agrees with the integrator's finite differences to 1e-5.
fn assert_stable_doubled(
    b: &MapBase,
    param: jeffcott::continuation::periodic::CycleParam,
    (w, m): (f64, f64),
    u: &[f64],
    r: &Integrated,
    at: &str,
) {
    use jeffcott::continuation::periodic::{cycle_info, CycleParam, RigidCycles};
    println!(
        "{at}: period {}, FD multiplier max {} (trivial off 1 by {}), half-period gap {}, \
         closure after 100 periods {}, F_n min {}",
        u[4], r.max_multiplier, r.trivial_error, r.half_period_gap, r.closure, r.f_n_min
    );
    assert!(!r.lifted_off, "{at}: the orbit lifts off");
    assert!(r.f_n_min > 0.0, "{at}: F_n min {}", r.f_n_min);
    assert!(r.closure < 1e-4, "{at}: closure {}", r.closure);
    assert!(r.half_period_gap > 1e-2, "{at}: {}", r.half_period_gap);
    assert!(
        r.trivial_error < 1e-6,
        "{at}: FD monodromy {}",
        r.trivial_error
    );
    assert!(
        r.max_multiplier < 1.0,
        "{at}: multiplier {}",
        r.max_multiplier
    );
    let sys = RigidCycles {
        base: b.at(w, m),
        param,
        opts: Default::default(),
    };
    let p = match param {
        CycleParam::Omega => w,
        CycleParam::MuO => m,
    };
    let shooting = cycle_info(&sys, u, p).unwrap().floquet.max_modulus();
    assert!(
        (shooting - r.max_multiplier).abs() < 1e-5,
        "{at}: shooting {shooting}, finite differences {}",
        r.max_multiplier
    );
}

/// Issue 18 item 2: a stable period-2 orbit in contact coexists with the lift-off of the
/// perturbed equilibrium in Fig. 6(b)'s cells past the `PD` (docs/maps.md,
/// "Coexistence"). At two cells of row 10 that the plan marks `coexisting_cycle = true`
/// through a doubled orbit (Omega = 2.4798, inside the stretch, and 2.7273, its last
/// node before the orbit's `NS` near 2.7371), with no stable period-1 cycle there: the
/// perturbed equilibrium lifts off (the map's transient), while the period-2 orbit solved
/// by shooting at the cell's parameters, integrated by the stick-slip integrator for 100
/// periods, stays in contact and closes on itself, is not a period-1 orbit, and has its
/// finite-difference multipliers inside the unit circle.
#[test]
fn a_stable_doubled_orbit_in_contact_coexists_with_lift_off_in_fig_6b() {
    use jeffcott::maps::torsion::torsion_cell_planned;
    use jeffcott::maps::torsion_continuation::row_plan;
    let (b, nodes, m) = fig_6b_row_10();
    let plan = row_plan(&b, m, &nodes);
    let opt = TorsionOptions {
        compliant: false,
        ..TorsionOptions::default()
    };
    let g = grid();
    for k in [56, 63] {
        let w = g.omega.value(k);
        let c = torsion_cell_planned(&b, w, m, &opt, Some(&plan)).unwrap();
        assert_eq!(c.region, TorsionRegion::HopfLiftOff, "Omega {w}");
        assert_eq!(c.coexisting_cycle, Some(true), "Omega {w}: plan {plan:?}");
        assert!(
            !plan.stable_cycles.iter().any(|s| s.contains(w)),
            "Omega {w}: a period-1 stretch, not the doubled orbit's"
        );
        let d = plan.doubled_at(w).unwrap();
        assert_eq!(d.multiple, 2);
        let u = doubled_orbit_at(&b, m, d.stretch.hopf_omega, w);
        let r = integrate_orbit(&b, w, m, &u);
        println!(
            "Omega {w}, mu_o {m}: doubled orbit (PD at {}, stretch {}..{}); the perturbed \
             equilibrium lifts off at tau = {}",
            d.pd_omega,
            d.stretch.lo,
            d.stretch.hi,
            c.cycle.unwrap().t_end
        );
        assert_stable_doubled(
            &b,
            jeffcott::continuation::periodic::CycleParam::Omega,
            (w, m),
            &u,
            &r,
            &format!("Omega {w}"),
        );
    }
}

/// The cells of row 10 next to the doubled orbit's stretches that the plan leaves
/// `coexisting_cycle = false`: Omega = 2.7626 (the first node past the orbit's `NS` near
/// 2.7371) and 3.3636 (the last node before its second `NS` near 3.3777, where it turns
/// stable again). At their own parameters the period-2 orbit exists and stays in contact,
/// but a multiplier of its finite-difference monodromy (stick-slip integrator) lies
/// outside the unit circle (and the plan has no stable period-1 stretch there).
#[test]
fn no_stable_doubled_orbit_at_the_false_cells_next_to_fig_6b_stretch() {
    use jeffcott::maps::torsion::torsion_cell_planned;
    use jeffcott::maps::torsion_continuation::row_plan;
    let (b, nodes, m) = fig_6b_row_10();
    let plan = row_plan(&b, m, &nodes);
    let opt = TorsionOptions {
        compliant: false,
        ..TorsionOptions::default()
    };
    let g = grid();
    let wh = plan.stable_doubled[0].stretch.hopf_omega;
    for k in [64, 81] {
        let w = g.omega.value(k);
        let c = torsion_cell_planned(&b, w, m, &opt, Some(&plan)).unwrap();
        assert_eq!(c.region, TorsionRegion::HopfLiftOff, "Omega {w}");
        assert_eq!(c.coexisting_cycle, Some(false), "Omega {w}: plan {plan:?}");
        assert!(!plan.stable_cycles.iter().any(|s| s.contains(w)));
        let u = doubled_orbit_at(&b, m, wh, w);
        let r = integrate_orbit(&b, w, m, &u);
        println!(
            "Omega {w}, mu_o {m}: doubled orbit period {}, FD multiplier max {} (trivial off \
             1 by {}), F_n min {}",
            u[4], r.max_multiplier, r.trivial_error, r.f_n_min
        );
        assert!(
            r.trivial_error < 1e-6,
            "Omega {w}: FD monodromy {}",
            r.trivial_error
        );
        assert!(
            r.max_multiplier > 1.0 || r.f_n_min < 0.0,
            "Omega {w}: a stable doubled orbit in contact (multiplier {}, F_n min {})",
            r.max_multiplier,
            r.f_n_min
        );
    }
}

/// The row plans' bound on an orbit's integration steps (`PLAN_MAX_TOTAL_STEPS`,
/// `OrbitOptions::max_total_steps`) leaves the plans as they were with the engine's
/// default orbit options: on rows with rule C and L stretches, kinks, grazing and doubled
/// orbits of Figs. 6(a), 6(b) and 8 at 100 columns and one of Fig. 6(a) at 400 columns,
/// the bounded plan equals the unbounded one exactly (every stretch end, bit for bit,
/// every end reason and branch end).
#[test]
fn the_plans_step_bound_leaves_the_plans_unchanged() {
    use jeffcott::continuation::periodic::OrbitOptions;
    use jeffcott::maps::torsion_continuation::{row_plan, row_plan_with};
    let rows: [(&str, usize, usize); 6] = [
        ("6a", 100, 35),
        ("6a", 100, 69),
        ("6b", 100, 10),
        ("8", 100, 20),
        ("8", 100, 40),
        ("6a", 400, 272),
    ];
    rows.par_iter().for_each(|&(fig, n, j)| {
        let b = match fig {
            "6a" => base(0.0, false),
            "6b" => base(0.01, false),
            _ => base(0.01, true),
        };
        let omega = GridAxis::new(0.5, 4.0, n).unwrap().values();
        let m = GridAxis::new(0.0, 1.0, n).unwrap().value(j);
        let bounded = row_plan(&b, m, &omega);
        let unbounded = row_plan_with(&b, m, &omega, &OrbitOptions::default());
        assert!(!bounded.hopf.is_empty(), "{fig} row {j}: no Hopf point");
        assert_eq!(bounded, unbounded, "{fig} {n} columns row {j}");
    });
}

/// What the bound is for: the Newton iterate of a kink jump on Fig. 6(a)'s 400 x 400 row
/// 270 (mu_o = 0.6767, Omega = 1.74837: the iterate after 8 steps of the solve 0.01 past the
/// branch's last point) is a state far off (x, y of order 1e2 in contact) whose orbit
/// needs more than twice the plans' bound of integration steps (47 911 of DOP853, where a
/// cycle of the plans' branches needs 30 to 40), and fails at once with the bound; an
/// orbit of the branch (the cycle at Omega = 1.75837 of the same row) is the same, bit
/// for bit, with and without it.
#[test]
fn the_plans_step_bound_stops_a_newton_iterate_far_off() {
    use jeffcott::continuation::periodic::{CycleParam, OrbitOptions, RigidCycles};
    use jeffcott::maps::torsion_continuation::{plan_orbit_options, PLAN_MAX_TOTAL_STEPS};
    let b = base(0.0, false);
    let m = GridAxis::new(0.0, 1.0, 400).unwrap().value(270);
    let sys = |opts: OrbitOptions| RigidCycles {
        base: b.at(1.8287913709898835, m),
        param: CycleParam::Omega,
        opts,
    };
    let (free, bounded) = (sys(OrbitOptions::default()), sys(plan_orbit_options()));
    let far = [
        197.01601505538954,
        -173.0550717961111,
        1.7483670433939353,
        410.67975459290597,
    ];
    let w = 1.7483670433939353;
    let o = free.orbit(w, &far, 12.501110646650861, false).unwrap();
    assert!(o.steps > 2 * PLAN_MAX_TOTAL_STEPS, "steps {}", o.steps);
    let e = bounded
        .orbit(w, &far, 12.501110646650861, false)
        .unwrap_err();
    assert!(e.to_string().contains("max_total_steps"), "{e}");
    // A cycle of the branch (the branch's last point before the kink, Omega 1.75837).
    let z = [
        2.4389458138822047,
        0.49221649911417475,
        1.7583670433939353,
        -1.0461224623538397,
    ];
    let (p, t) = (1.7583670433939353, 1.9931301072420902);
    for variational in [false, true] {
        let a = free.orbit(p, &z, t, variational).unwrap();
        let c = bounded.orbit(p, &z, t, variational).unwrap();
        assert!(a.steps < 100, "steps {}", a.steps);
        assert_eq!(a.z, c.z);
        assert_eq!(a.phi, c.phi);
        assert_eq!(a.steps, c.steps);
        assert_eq!(a.switches, c.switches);
    }
}

/// The column walks (`maps::column_walk`) on Fig. 6(a)'s rows mu_o = 0.22 to 0.32 (Omega
/// 0.5..4 at 50 nodes): below the Bautin point of the Hopf curve (mu_o about 0.29) the
/// rows' Hopf points are subcritical, so rule C decides nothing there, and the walks from
/// the rows above decide their green cells. Checked independently of the shooting: every
/// cell a walk decides gets the same region from simulation (the perturbed equilibrium's
/// transient), and at the walk-decided `hopf-cycle` cell farthest below the lowest rule-C
/// row the walk's cycle, integrated by the stick-slip integrator, closes on itself after
/// 100 periods, stays in contact, and has its finite-difference multipliers inside the
/// unit circle. The plans are the same with one thread and with two.
#[test]
fn column_walks_decide_the_rows_below_the_supercritical_hopf_curve() {
    let b = base(0.0, false);
    let g = Grid {
        omega: GridAxis::new(0.5, 4.0, 50).unwrap(),
        mu_o: GridAxis::new(0.22, 0.32, 6).unwrap(),
    };
    let plans = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| row_plans(&b, &g));
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| row_plans(&b, &g));
    assert!(plans == one, "the plans depend on the thread count");
    let simulate = TorsionOptions {
        compliant: false,
        method: LcMethod::Simulate,
        ..TorsionOptions::default()
    };
    let lowest_c = plans
        .iter()
        .find(|p| !p.decides.is_empty())
        .map(|p| p.mu_o)
        .expect("a row with rule C");
    let mut walked = 0;
    let mut deepest: Option<(f64, f64, Vec<f64>)> = None;
    for p in &plans {
        let cells: Vec<(f64, TorsionRegion)> = p
            .walk_decides
            .iter()
            .map(|s| (s.lo, TorsionRegion::HopfCycle))
            .chain(
                p.walk_lifts_off
                    .iter()
                    .map(|s| (s.lo, TorsionRegion::HopfLiftOff)),
            )
            .collect();
        println!(
            "mu_o {:.3}: rule C {} stretches, walks {} hopf-cycle, {} hopf-lift-off",
            p.mu_o,
            p.decides.len(),
            p.walk_decides.len(),
            p.walk_lifts_off.len()
        );
        for (w, region) in cells {
            let s = torsion_cell(&b, w, p.mu_o, &simulate).unwrap();
            assert_eq!(
                s.region, region,
                "Omega {w}, mu_o {}: walk {region:?}, simulation {:?} ({:?})",
                p.mu_o, s.region, s.cycle
            );
            walked += 1;
            if region == TorsionRegion::HopfCycle && p.mu_o < lowest_c {
                if deepest.as_ref().is_none_or(|d| p.mu_o < d.1) {
                    let u = p.walk_cycles.iter().find(|c| c.0 == w).unwrap().1.clone();
                    deepest = Some((w, p.mu_o, u));
                }
            }
        }
    }
    assert!(walked >= 20, "the walks decided {walked} cells");
    let (w, m, u) = deepest.expect("a walk-decided hopf-cycle cell below the rule-C rows");
    let r = integrate_orbit(&b, w, m, &u);
    println!(
        "Omega {w}, mu_o {m} (lowest rule-C row {lowest_c}): closure {:.2e}, F_n min {:.4}, \
         multiplier {:.6} (trivial within {:.1e} of 1)",
        r.closure, r.f_n_min, r.max_multiplier, r.trivial_error
    );
    assert!(!r.lifted_off && r.f_n_min > 0.0);
    assert!(r.closure < 1e-6, "closure {}", r.closure);
    assert!(
        r.trivial_error < 1e-6,
        "trivial multiplier off by {}",
        r.trivial_error
    );
    assert!(r.max_multiplier < 1.0, "multiplier {}", r.max_multiplier);
}

/// Issue 18 item 2, along the columns (`maps::column_coexistence`): in Fig. 6(a)'s lower
/// right the Hopf curve runs nearly along the rows, so the rows above it have no Hopf
/// point, and the period-2 orbit born at the `PD` of the lower Hopf point's cycle is on
/// no row's branch. On the column Omega = 2.0556 (node 44 of the 100 x 100 grid, its
/// nodes mu_o 0 to 0.0606) the column's continuation marks the cell mu_o = 0.0303, whose
/// perturbed equilibrium lifts off (the map's transient), `coexisting_cycle = true`
/// through that doubled orbit (period 2, no stable period-1 cycle on the row); the orbit
/// solved by shooting at the cell's parameters along an independent continuation,
/// integrated by the stick-slip integrator for 100 periods, stays in contact, closes on
/// itself, is not a period-1 orbit, and has its finite-difference multipliers inside the
/// unit circle, in agreement with the shooting's. The cells mu_o = 0.0404 and 0.0505,
/// past the orbit's grazing (`GR`, mu_o 0.0333), stay `false`.
#[test]
fn a_stable_doubled_orbit_along_the_column_coexists_with_lift_off_in_fig_6a() {
    use jeffcott::maps::column_coexistence::column_coexistence;
    use jeffcott::maps::torsion::torsion_cell_planned;
    use jeffcott::maps::torsion_continuation::row_plan;
    let b = base(0.0, false);
    let g = grid();
    let w = g.omega.value(44);
    let mu: Vec<f64> = (0..=6).map(|j| g.mu_o.value(j)).collect();
    let mut plans: Vec<RowPlan> = mu.iter().map(|&m| row_plan(&b, m, &[w])).collect();
    column_coexistence(&b, &[w], &mu, &mut plans);
    let opt = TorsionOptions {
        compliant: false,
        ..TorsionOptions::default()
    };
    let (j, m) = (3, mu[3]);
    let plan = &plans[j];
    let c = torsion_cell_planned(&b, w, m, &opt, Some(plan)).unwrap();
    assert_eq!(c.region, TorsionRegion::HopfLiftOff, "mu_o {m}");
    assert_eq!(c.coexisting_cycle, Some(true), "mu_o {m}: plan {plan:?}");
    assert!(plan.stable_cycles.is_empty() && plan.stable_doubled.is_empty());
    let cc = plan.column_cycles.iter().find(|c| c.omega == w).unwrap();
    assert_eq!(cc.multiple, 2, "{cc:?}");
    let (u, gr) = doubled_orbit(
        &b,
        jeffcott::continuation::periodic::CycleParam::MuO,
        (w, cc.hopf_mu_o),
        m,
        1.0,
    );
    let r = integrate_orbit(&b, w, m, &u);
    println!(
        "Omega {w}, mu_o {m}: doubled orbit along the column (Hopf {}, PD {:?}, GR {gr:?}); \
         the perturbed equilibrium lifts off at tau = {}",
        cc.hopf_mu_o,
        cc.pd_mu_o,
        c.cycle.unwrap().t_end
    );
    assert_stable_doubled(
        &b,
        jeffcott::continuation::periodic::CycleParam::MuO,
        (w, m),
        &u,
        &r,
        &format!("mu_o {m}"),
    );
    // Past the doubled orbit's grazing the column marks nothing.
    let gr = gr.expect("the doubled branch grazes");
    for j in [4, 5] {
        assert!(mu[j] > gr);
        let c = torsion_cell_planned(&b, w, mu[j], &opt, Some(&plans[j])).unwrap();
        assert_eq!(c.region, TorsionRegion::HopfLiftOff, "mu_o {}", mu[j]);
        assert_eq!(
            c.coexisting_cycle,
            Some(false),
            "mu_o {}: {:?}",
            mu[j],
            plans[j]
        );
    }
}
