//! Why a torsion-map row's cycle branch continued past grazing (rule L of
//! `maps::torsion_continuation`) ends: the branch of Fig. 6(b) (zeta_t 0.01, Coulomb, exact
//! friction) at one `mu_o` from its Hopf point `OMEGA_H` (unstable side towards smaller
//! Omega), continued with `GR` not terminal and the row plans' settings, one line per point
//! (Omega, unstable multipliers, largest modulus, smallest `F_n`, period, mode switches per
//! period, label), then the end reason and, at the last point, Newton at fixed Omega
//! stepped both ways from it (does a cycle exist beyond it, and is it the same cycle?).
//!
//! `cargo run --release -p jeffcott --example grazing_probe -- MU_O OMEGA_H [DS_MAX]`

use jeffcott::continuation::periodic::branch::{continue_cycles_kinks, start_at_hopf, CycleTests};
use jeffcott::continuation::periodic::hopf::hopf_at;
use jeffcott::continuation::periodic::{
    newton_fixed_p, CycleParam, OrbitOptions, RigidCycles, Shooting,
};
use jeffcott::continuation::Settings;
use jeffcott::maps::torsion::{torsion_cell, TorsionOptions};
use jeffcott::maps::MapBase;
use jeffcott::{Params, SignModel};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let mu_o: f64 = a[1].parse().expect("MU_O");
    let wh: f64 = a[2].parse().expect("OMEGA_H");
    let ds_max: f64 = a.get(3).map_or(0.1, |s| s.parse().expect("DS_MAX"));
    let mut p = Params::default().with_sign(SignModel::Exact);
    p.zeta_t = 0.01;
    let base = MapBase::new(p);
    let opt = TorsionOptions {
        limit_cycles: false,
        compliant: false,
        ..TorsionOptions::default()
    };
    let root = torsion_cell(&base, wh, mu_o, &opt)
        .unwrap()
        .primary_root()
        .unwrap()
        .whirl
        .branch;
    let sys = RigidCycles {
        base: base.at(wh, mu_o),
        param: CycleParam::Omega,
        opts: OrbitOptions::default(),
    };
    let hp = hopf_at(&sys, wh, root).expect("Hopf point");
    let start = start_at_hopf(&sys, &hp, 0.05).expect("first cycle");
    let set = Settings {
        ds: 0.02,
        ds_max,
        max_points: 300,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        p_min: 0.8,
        p_max: wh + 0.2,
        direction: -1.0,
        ..Settings::default()
    };
    let tests = CycleTests {
        grazing_terminal: false,
        end_at_hopf: false,
    };
    let b = continue_cycles_kinks(&sys, &start, &set, 8, tests).expect("branch");
    for (k, q) in b.points.iter().enumerate() {
        let fl = &q.info.floquet;
        let m = fl
            .multipliers
            .iter()
            .enumerate()
            .filter(|(i, _)| Some(*i) != fl.trivial)
            .map(|(_, z)| z.0.hypot(z.1))
            .fold(0.0f64, f64::max);
        println!(
            "{k:3} {:.6} nu {} |m|max {:.4} f_n_min {:+.4} T {:.5} switches {} {}{}",
            q.p,
            q.info.floquet.n_unstable(),
            m,
            q.info.f_n_min,
            q.info.period,
            q.info.switches,
            q.label,
            if b.kinks.contains(&k) { " [kink]" } else { "" }
        );
    }
    println!("end {:?}", b.end);
    let last = b.points.last().unwrap();
    let prob = Shooting(sys.clone());
    for dp in [-3e-2, -1e-2, -1e-3, -1e-4, 1e-4, 1e-3, 1e-2] {
        match newton_fixed_p(&prob, &last.u, last.p + dp, 1e-11, 20) {
            Ok((u, _)) => {
                let d = u
                    .iter()
                    .zip(&last.u)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0f64, f64::max);
                println!(
                    "Newton at Omega {:+e}: converged, |u - u_last|max {d:.3e}, T {:.5}",
                    dp, u[4]
                );
            }
            Err(e) => println!("Newton at Omega {:+e}: {e}", dp),
        }
    }
}
