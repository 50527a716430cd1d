use jeffcott::dynamics::backward::{backward_cycle, BackwardSettings};
use jeffcott::Params;
use std::time::Instant;
fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let p = Params {
        omega: args[0],
        zeta_t: 0.01,
        ..Params::default()
    }
    .with_mu_o(args[1]);
    let mut s = BackwardSettings::default();
    if args.len() > 2 {
        s.steady.shooting = args[2] != 0.0;
    }
    let t0 = Instant::now();
    let c = backward_cycle(&p, &s);
    println!("{:?} kind {:?} period {} t_end {:.1} returns {} newton {} stab {:.3e} res {:.2e} steps {} wall {:.3}s",
        c.region, c.steady.kind, c.steady.period, c.steady.t_end, c.steady.returns, c.steady.newton, c.steady.stability, c.steady.residual, c.steady.stats.steps, t0.elapsed().as_secs_f64());
    println!("{:?}", c.stats);
    println!("{:?}", c.error);
}
