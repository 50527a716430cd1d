//! One integration of a Fig. 9 cell with exact friction (rigid model, `Omega` 9.7015,
//! `mu_o` 0.0318, from the drive-phase section state of `tests/stick_slip.rs`'s
//! `tangential_stick_exit_leaves_into_slip`, tau in [0, 20], rtol 1e-8, atol 1e-10), its
//! segments by DOP853 (`ORDER` 0) or by the Taylor method of order `ORDER`, for
//! `valgrind --tool=callgrind` (`tests/ode_taylor.rs` checks the accuracy of both against
//! DOP853 at rtol 1e-12):
//! `cargo run --release -p jeffcott --example taylor_fig9_cell -- ORDER`.
use jeffcott::ode::{Options, OutputTimes};
use jeffcott::stick_slip::{integrate, ExactOptions};
use jeffcott::{Params, RigidContactModel, SignModel};

fn main() {
    let order: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("ORDER must be an integer"))
        .unwrap_or(24);
    let mut p = Params::default().with_mu_o(0.005 + 9.0 * 0.295 / 99.0);
    p.omega = 0.1 + 193.0 * 9.9 / 199.0;
    p.friction.sign = SignModel::Exact;
    let m = RigidContactModel::new(p).unwrap();
    let (th, gd, thd) = (
        -0.40410451170044426,
        -100.3607320652562,
        0.33456566883717753,
    );
    let opts = ExactOptions {
        ode: Options {
            rtol: 1e-8,
            atol: 1e-10,
            ..Options::default()
        },
        taylor_order: (order > 0).then_some(order),
        ..ExactOptions::default()
    };
    let y0 = [th, th, gd, thd];
    let sol = integrate(&m, 0.0, &y0, 20.0, &opts, &OutputTimes::None, &[]).unwrap();
    println!(
        "{}: {:?}, {} switches, {:.2} steps per switch",
        if order > 0 {
            format!("Taylor order {order}")
        } else {
            "DOP853".into()
        },
        sol.stats,
        sol.switches,
        sol.stats.steps as f64 / sol.switches as f64
    );
}
