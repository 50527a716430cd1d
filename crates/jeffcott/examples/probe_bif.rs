use jeffcott::dynamics::bifurcation::{
    bifurcation, eigenvalue_hopf_omega, transitions, BifurcationSpec,
};
use jeffcott::dynamics::SteadySettings;
use jeffcott::maps::MapBase;
use jeffcott::simulate::ModelKind;
use jeffcott::Params;
use std::time::Instant;
fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (zeta_t, mu_o, w0, w1, n) = (a[0], a[1], a[2], a[3], a[4] as usize);
    let base = Params {
        zeta_t,
        ..Params::default()
    }
    .with_mu_o(mu_o);
    let values: Vec<f64> = (0..n)
        .map(|k| w0 + (w1 - w0) * k as f64 / (n - 1) as f64)
        .collect();
    let spec = BifurcationSpec {
        model: ModelKind::Rigid,
        base,
        param: "omega".into(),
        values,
        initial: None,
        steady: SteadySettings::default(),
        perturbation: 1e-4,
    };
    let t0 = Instant::now();
    let br = bifurcation(&spec).unwrap();
    for b in &br {
        println!(
            "{:.4} {:?} p={} pts={:?} t={:.0} ret={} newton={} stab={:.3e} ev={:?}",
            b.value,
            b.steady.kind,
            b.steady.period,
            b.steady
                .points
                .iter()
                .map(|v| (v * 1e4).round() / 1e4)
                .collect::<Vec<_>>(),
            b.steady.t_end,
            b.steady.returns,
            b.steady.newton,
            b.steady.stability,
            b.event
        );
    }
    println!("{:?}", transitions(&br));
    println!("wall {:.2}", t0.elapsed().as_secs_f64());
    let mb = MapBase::new(base);
    println!(
        "eig hopf {:?}",
        eigenvalue_hopf_omega(&mb, mu_o, w0.min(w1), w0.max(w1), 1e-10)
    );
}
