//! Where our BDF spends its work on workload W1 (regularised, delta_f 1e8, rtol 1e-8,
//! atol 1e-10): steps, rejections, Jacobians, LUs and rhs evaluations per window of tau,
//! with the mean order and step. `cargo run --release -p jeffcott --example bdf_profile --
//! T_END [WINDOW]` (e.g. `-- 20 1`).
use jeffcott::model::{FullModel, Regularised};
use jeffcott::ode::bdf::Bdf;
use jeffcott::ode::{Options, Stats, Stepper};
use jeffcott::{Params, SignModel};
use std::time::Instant;

fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap_or_else(|_| panic!("not a number: {s}")))
        .collect();
    let t_end = a.first().copied().unwrap_or(20.0);
    let window = a.get(1).copied().unwrap_or(1.0);
    let mut p = Params::default().with_mu_o(0.6);
    p.omega = 2.0;
    p.friction.sign = SignModel::Regularised { delta_f: 1e8 };
    let m = FullModel::new(p).unwrap();
    let sys = Regularised::new(&m);
    let y0 = [1.001, 0.0, 0.0, 0.0, -20.0, 0.0];
    let o = Options {
        rtol: 1e-8,
        atol: 1e-10,
        ..Options::default()
    };
    let start = Instant::now();
    let mut b = Bdf::new();
    b.init(&sys, 0.0, &y0, t_end, &o).unwrap();
    let mut last = Stats::default();
    let mut w_end = window;
    let (mut ord_sum, mut h_sum, mut n) = (0.0, 0.0, 0.0);
    println!("| tau | steps | rejected | jac | lu | rhs | mean order | mean h |");
    println!("|---|---|---|---|---|---|---|---|");
    while b.t() < t_end {
        b.step(&sys, t_end).unwrap();
        ord_sum += b.order() as f64;
        h_sum += b.t() - b.t_prev();
        n += 1.0;
        if b.t() >= w_end || b.t() >= t_end {
            let s = b.stats();
            println!(
                "| {:.0}..{:.0} | {} | {} | {} | {} | {} | {:.2} | {:.2e} |",
                w_end - window,
                w_end,
                s.steps - last.steps,
                s.rejected - last.rejected,
                s.jac_evals - last.jac_evals,
                s.lu_decomps - last.lu_decomps,
                s.rhs_evals - last.rhs_evals,
                ord_sum / n,
                h_sum / n
            );
            last = s;
            (ord_sum, h_sum, n) = (0.0, 0.0, 0.0);
            while w_end <= b.t() {
                w_end += window;
            }
        }
    }
    println!(
        "total {:?} in {:.1?}; y = {:?}",
        b.stats(),
        start.elapsed(),
        b.y()
    );
}
