//! Print the continuation's row plans of a torsion map (`maps::torsion_continuation`), a
//! few lines per `mu_o` row, with the time the plans took: what `jeffcott map
//! forward-whirl-torsion --lc-method continuation` plans before its cells, for looking at
//! where rules C and L decide, which Hopf points are subcritical and where a stable
//! continued cycle in contact exists (`stable_cycles`). The rows only: the column walks
//! (`maps::column_walk`), which `row_plans` and the map run after all rows, are not here.
//!
//! `cargo run --release -p jeffcott --example torsion_plans -- FIG N_OMEGA N_MU [ROW]`,
//! FIG one of `6a`, `6b`, `8` (the figures' recipes: Omega 0.5..4, mu_o 0..1, exact
//! friction); ROW: only that row index. With `TORSION_PLANS_ORBITS=default` in the
//! environment the plans use the engine's default orbit options (no
//! `PLAN_MAX_TOTAL_STEPS` bound: the plans as before 2026-12-24, for comparison); with
//! `TORSION_PLANS_ORBITS=N` the bound `N` instead.

use jeffcott::continuation::periodic::OrbitOptions;
use jeffcott::friction::FrictionLaw;
use jeffcott::maps::torsion_continuation::{plan_orbit_options, row_plan_with};
use jeffcott::maps::{GridAxis, LawFamily, MapBase, MuM};
use jeffcott::{Params, SignModel};
use rayon::prelude::*;
use std::time::Instant;

fn base(fig: &str) -> MapBase {
    let mut p = Params::default().with_sign(SignModel::Exact);
    p.zeta_t = if fig == "6a" { 0.0 } else { 0.01 };
    let cubic = fig == "8";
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

fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a.len() < 4 {
        eprintln!("usage: torsion_plans 6a|6b|8 N_OMEGA N_MU [ROW]");
        std::process::exit(2);
    }
    let b = base(&a[1]);
    let n_w: usize = a[2].parse().expect("N_OMEGA");
    let n_m: usize = a[3].parse().expect("N_MU");
    let omega = GridAxis::new(0.5, 4.0, n_w).unwrap().values();
    let mu = GridAxis::new(0.0, 1.0, n_m).unwrap();
    let rows: Vec<usize> = match a.get(4) {
        Some(r) => vec![r.parse().expect("ROW")],
        None => (0..n_m).collect(),
    };
    let orbits = match std::env::var("TORSION_PLANS_ORBITS").as_deref() {
        Ok("default") => OrbitOptions::default(),
        Ok(n) => OrbitOptions {
            max_total_steps: n
                .parse()
                .expect("TORSION_PLANS_ORBITS: default or a step bound"),
            ..OrbitOptions::default()
        },
        _ => plan_orbit_options(),
    };
    let t0 = Instant::now();
    let plans: Vec<_> = rows
        .par_iter()
        .map(|&j| (j, row_plan_with(&b, mu.value(j), &omega, &orbits)))
        .collect();
    let dt = t0.elapsed().as_secs_f64();
    for (j, p) in &plans {
        println!("row {j} mu_o {}", p.mu_o);
        for h in &p.hopf {
            println!(
                "  hopf {} l1 {:?} side {} points {} end: {} | run end {} | last point {}",
                h.omega,
                h.l1,
                h.unstable_side,
                h.branch_points,
                h.stretch_end,
                h.run_end,
                h.branch_end
            );
        }
        let show = |name: &str, v: &[jeffcott::maps::torsion_continuation::Stretch]| {
            for s in v {
                println!("  {name} {}..{} (hopf {})", s.lo, s.hi, s.hopf_omega);
            }
        };
        show("rule-c", &p.decides);
        show("rule-l", &p.lifts_off);
        show("stable", &p.stable_cycles);
        for d in &p.stable_doubled {
            let s = &d.stretch;
            println!(
                "  stable-x{} {}..{} (pd {}, hopf {})",
                d.multiple, s.lo, s.hi, d.pd_omega, s.hopf_omega
            );
        }
    }
    eprintln!("{} row plans in {dt:.2} s", plans.len());
}
