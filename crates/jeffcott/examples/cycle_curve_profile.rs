//! The PD and NS curves of the `cycles` bench (Fig. 7(b)'s cycles, `zeta_t = 0.01`, the
//! Fig. 6 box `0.5..4.8 x 0..1`), timed in two parts: the start (the cycle branch from the
//! Hopf point, and for NS the doubled orbits) and the curve (wall time); points, kinks and
//! ends printed. For CPU time run it under `/usr/bin/time` with one of `pd`, `ns`.
//!
//! `cargo run --release -p jeffcott --example cycle_curve_profile [pd|ns]`

use jeffcott::continuation::codim2::cycles::{
    cycle_curve_from, cycle_curve_settings, find_cycle_start, CycleCurveKind,
};
use jeffcott::continuation::codim2::ParamBox;
use jeffcott::{FrictionLaw, Params};
use std::time::Instant;

fn main() {
    let which = std::env::args().nth(1).unwrap_or_else(|| "both".into());
    let mut pb = Params {
        zeta_t: 0.01,
        ..Params::default()
    };
    pb.friction.law = FrictionLaw::Coulomb { mu_o: 0.1 };
    let full = ParamBox {
        omega: (0.5, 4.8),
        mu_o: (0.0, 1.0),
    };
    let set = cycle_curve_settings();
    for (name, kind, from) in [
        ("pd", CycleCurveKind::PeriodDoubling, (2.2087, 0.1)),
        ("ns", CycleCurveKind::NeimarkSacker, (2.7278, 0.1)),
    ] {
        if which != "both" && which != name {
            continue;
        }
        let t0 = Instant::now();
        let (u, w) = find_cycle_start(pb, kind, from, &full, &set).expect("start");
        let t1 = Instant::now();
        println!("{name} start: {:.3} s wall", (t1 - t0).as_secs_f64());
        let c = cycle_curve_from(pb, kind, u, w, full, &set).expect("curve");
        let t2 = Instant::now();
        println!("{name} curve: {:.3} s wall", (t2 - t1).as_secs_f64());
        println!(
            "{name} start ({:.8}, {:.8}); {} points, {} kinks, closed {}, ends {:?}",
            c.start.0,
            c.start.1,
            c.points.len(),
            c.kinks.len(),
            c.closed,
            c.ends
        );
        let worst = c
            .points
            .iter()
            .map(|q| q.condition.abs())
            .fold(0.0, f64::max);
        println!("{name} largest |condition| {worst:.2e}");
    }
}
