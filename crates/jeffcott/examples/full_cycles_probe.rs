//! Probe: the full model's cycle branch from a Hopf point of its forward whirl, printed
//! point by point. `cargo run --release -p jeffcott --example full_cycles_probe -- OMEGA_HOPF
//! OMEGA_END MU_O ZETA_T KAPPA`.
use jeffcott::continuation::periodic::branch::{continue_cycles_kinks, CycleTests};
use jeffcott::continuation::periodic::full::{
    full_hopf_amplitude, nearest_full_hopf, start_at_full_hopf, FullCycles,
};
use jeffcott::continuation::periodic::CycleParam;
use jeffcott::continuation::Settings;
use jeffcott::Params;

fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let mut p = Params::default().with_mu_o(a[2]);
    p.zeta_t = a[3];
    p.kappa = a[4];
    p.omega = a[0];
    let sys = FullCycles::new(p, CycleParam::Omega);
    let t0 = std::time::Instant::now();
    let h = nearest_full_hopf(&sys, a[0], 0.3).expect("no Hopf point");
    let eps = full_hopf_amplitude(&h);
    println!(
        "HB p = {:.10} w = {:.8} eps = {eps:.3e} z = {:?} ({:?})",
        h.p,
        h.frequency,
        h.z_eq,
        t0.elapsed()
    );
    let start = start_at_full_hopf(&sys, &h, eps).expect("start");
    println!("start p = {:.10} T = {:.8}", start.p, start.u[6]);
    let set = Settings {
        p_min: a[0].min(a[1]),
        p_max: a[0].max(a[1]),
        direction: if a[1] > a[0] { 1.0 } else { -1.0 },
        ds: 0.02,
        ds_max: 0.1,
        max_points: 300,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        ..Settings::default()
    };
    let b = continue_cycles_kinks(
        &sys,
        &start,
        &set,
        8,
        CycleTests {
            grazing_terminal: false,
            end_at_hopf: false,
        },
    )
    .expect("branch");
    for (k, q) in b.points.iter().enumerate() {
        let f = &q.info.floquet;
        println!(
            "{k:4} {:>3} p {:.8} T {:.8} fnmin {:.6e} amp {:.5e} sw {} maxmult {:.6} unst {}",
            q.label,
            q.p,
            q.info.period,
            q.info.f_n_min,
            q.info.amplitude_gamma,
            q.info.switches,
            f.max_modulus(),
            f.n_unstable()
        );
    }
    for s in &b.pieces[0].specials {
        println!(
            "special {} after {} p {:.10} located {}",
            s.label, s.after, s.point.p, s.located
        );
    }
    println!("end {:?} kinks {:?} {:?}", b.end, b.kinks, t0.elapsed());
}
