use jeffcott::model::{ContactModel, FullModel};
use jeffcott::ode::{Options, OutputTimes};
use jeffcott::stick_slip::{integrate, ExactOptions};
use jeffcott::{Params, SignModel};
fn main() {
    let mut p = Params::default().with_mu_o(0.6);
    p.omega = 2.0;
    p.friction.sign = SignModel::Exact;
    let m = FullModel::new(p).unwrap();
    let y0 = [-0.2354, -0.9722, -0.0351, 1.9444, -0.4708, 0.0];
    let opts = ExactOptions {
        max_switches: 40,
        ode: Options::default(),
        ..ExactOptions::default()
    };
    match integrate(&m, 0.0, &y0, 2.1, &opts, &OutputTimes::None, &[]) {
        Ok(s) => println!("ok {:?}", s.stats),
        Err(e) => println!("err {e}"),
    }
    let opts = ExactOptions {
        max_switches: 30,
        ode: Options::default(),
        ..ExactOptions::default()
    };
    let s = integrate(&m, 0.0, &y0, 2.0409, &opts, &OutputTimes::None, &[]).unwrap();
    for iv in s.modes.iter().rev().take(12) {
        println!("{:?}", iv);
    }
    let y = &s.y_final;
    println!(
        "rho {} vrel {} gdot {}",
        m.rho(y),
        m.v_rel(y),
        m.gamma_dot(y)
    );
}
