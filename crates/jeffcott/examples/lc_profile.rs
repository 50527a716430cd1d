//! Profile the limit-cycle transients of a torsion map (`maps::limit_cycle::hopf_outcome`):
//! for every Hopf-unstable cell of an `N x N` grid of a figure (every `STRIDE`-th cell),
//! simulate the perturbed equilibrium and print one line per cell (Omega, mu_o, outcome,
//! `t_end`, accepted steps, `max Re lambda`, `Im lambda`, wall microseconds, section maxima
//! of the integrated part), then totals by outcome.
//!
//! `cargo run --release -p jeffcott --example lc_profile -- FIG N [STRIDE] [RTOL] [ATOL]`,
//! FIG one of `6a`, `6b`, `8` (Omega 0.5..4, mu_o 0..1, exact friction). One thread.
//! `LC_LITERAL_START=1` integrates the growth from the perturbed equilibrium
//! (`CycleSettings::manifold_start` off, the map's `--lc-literal-start`).

use jeffcott::friction::FrictionLaw;
use jeffcott::maps::limit_cycle::{hopf_outcome, CycleOutcome, CycleSettings};
use jeffcott::maps::torsion::{torsion_cell, TorsionOptions, TorsionRegion};
use jeffcott::maps::{GridAxis, LawFamily, MapBase, MuM};
use jeffcott::{Params, SignModel};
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
    if a.len() < 3 {
        eprintln!("usage: lc_profile 6a|6b|8 N [STRIDE] [RTOL] [ATOL]");
        std::process::exit(2);
    }
    let b = base(&a[1]);
    let n: usize = a[2].parse().expect("N");
    let stride: usize = a.get(3).map_or(1, |s| s.parse().expect("STRIDE"));
    let mut cs = CycleSettings::default();
    if let Some(r) = a.get(4) {
        cs.rtol = r.parse().expect("RTOL");
    }
    if let Some(r) = a.get(5) {
        cs.atol = r.parse().expect("ATOL");
    }
    cs.manifold_start = std::env::var("LC_LITERAL_START").map_or(true, |v| v != "1");
    let omega = GridAxis::new(0.5, 4.0, n).unwrap();
    let mu = GridAxis::new(0.0, 1.0, n).unwrap();
    let opt = TorsionOptions {
        limit_cycles: false,
        compliant: false,
        ..TorsionOptions::default()
    };
    // (outcome, cells, time units, steps, seconds)
    let mut tot = [(0usize, 0.0f64, 0u64, 0.0f64); 3];
    let mut k = 0usize;
    for j in 0..n {
        for i in 0..n {
            let (w, m) = (omega.value(i), mu.value(j));
            let c = torsion_cell(&b, w, m, &opt).expect("cell");
            if c.region != TorsionRegion::Hopf {
                continue;
            }
            k += 1;
            if k % stride != 0 {
                continue;
            }
            let r = c.primary_root().expect("root");
            let p = b.at(w, m);
            let t0 = Instant::now();
            let res = hopf_outcome(&p, &r.whirl, &r.eig, &cs).expect("transient");
            let dt = t0.elapsed().as_secs_f64();
            let cat = match (res.outcome, res.converged) {
                (CycleOutcome::LiftOff, _) => 0,
                (CycleOutcome::Cycle, true) => 1,
                (CycleOutcome::Cycle, false) => 2,
            };
            let e = &mut tot[cat];
            e.0 += 1;
            e.1 += res.t_end;
            e.2 += res.steps;
            e.3 += dt;
            println!(
                "{w:.6} {m:.6} {} {:.9} {} {:.4e} {:.4e} {:.0} {}",
                ["lift-off", "cycle", "cap"][cat],
                res.t_end,
                res.steps,
                r.eig.max_re(),
                r.eig.leading_im(),
                dt * 1e6,
                res.maxima
            );
        }
    }
    for (name, e) in ["lift-off", "cycle", "cap"].iter().zip(tot) {
        eprintln!(
            "{name}: {} cells, {:.3e} time units, {} steps ({:.2} per time unit), {:.2} s CPU ({:.0} ns per step)",
            e.0,
            e.1,
            e.2,
            e.2 as f64 / e.1.max(1e-300),
            e.3,
            e.3 / (e.2.max(1) as f64) * 1e9
        );
    }
}
