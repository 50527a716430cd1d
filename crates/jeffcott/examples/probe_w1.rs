use jeffcott::model::{ContactModel, FullModel, Regularised};
use jeffcott::ode::{integrate, rosenbrock::Rodas, Options, OutputTimes};
use jeffcott::Params;
fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (t_end, rtol, atol) = (args[0], args[1], args[2]);
    let mut p = Params::default();
    p.friction.sign = jeffcott::SignModel::Regularised { delta_f: args[3] };
    let m = FullModel::new(p).unwrap();
    let sys = Regularised::new(&m);
    let y0 = [1.001, 0.0, 0.0, 0.0, -20.0, 0.0];
    let opts = Options {
        rtol,
        atol,
        ..Options::default()
    };
    let sol = integrate(
        &mut Rodas::new(),
        &sys,
        0.0,
        &y0,
        t_end,
        &opts,
        &OutputTimes::Steps,
        &[],
    )
    .unwrap();
    println!("{:?}", sol.stats);
    let n = sol.t.len();
    for k in (1..n).step_by((n / 30).max(1)) {
        let y = &sol.y[k];
        println!(
            "t {:.5} h {:.3e} rho {:.6} vrel {:.3e} fn {:.3}",
            sol.t[k],
            sol.t[k] - sol.t[k - 1],
            m.rho(y),
            m.v_rel(y),
            m.normal_force(y)
        );
    }
}
