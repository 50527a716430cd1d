//! Workload W2 with exact friction (rigid model, mu_o 0.054, Omega 0.66, zeta_t 0.01, state
//! (0, 0, -6.6, 0), tau in [0, 200], DOP853 per mode segment): how the steps of each mode
//! segment are spent. Per mode: segments, mean length, steps per segment, the median of the
//! interior steps (the accuracy-limited step, neither a segment's first nor its last), the
//! mean first and last step, and the segment lengths in units of the accuracy-limited step.
//! `cargo run --release -p jeffcott --example w2_segments -- [RTOL] [TAYLOR_ORDER]`
//! (atol = rtol / 100; with `TAYLOR_ORDER` the segments take the Taylor method of that
//! order instead of DOP853). Also prints the largest state difference over the samples
//! `tau = 0, 0.1, ..., 200` from DOP853 at rtol 1e-12 (the accuracy of
//! `tests/ode_mode_switch.rs`) and the integration's own time (the median and the least of
//! 11 runs, output `None`). A third argument `once` runs only that integration, once (for
//! `valgrind --tool=callgrind`, whose instruction count does not depend on the load):
//! `w2_segments 1e-8 24 once`, `w2_segments 1e-8 0 once` (order 0: DOP853).
use jeffcott::ode::{Options, OutputTimes};
use jeffcott::stick_slip::{integrate, ExactOptions, Mode};
use jeffcott::{Params, RigidContactModel, SignModel};

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let rtol: f64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("RTOL must be a number"))
        .unwrap_or(1e-8);
    let taylor_order: Option<usize> = std::env::args()
        .nth(2)
        .map(|s| s.parse().expect("TAYLOR_ORDER must be an integer"))
        .filter(|&p| p > 0);
    let once = std::env::args().nth(3).as_deref() == Some("once");
    let mut p = Params::default()
        .with_mu_o(0.054)
        .with_sign(SignModel::Exact);
    p.omega = 0.66;
    p.zeta_t = 0.01;
    let model = RigidContactModel::new(p).unwrap();
    let opts_at = |rtol: f64, taylor_order: Option<usize>| ExactOptions {
        ode: Options {
            rtol,
            atol: rtol * 1e-2,
            ..Options::default()
        },
        taylor_order,
        ..ExactOptions::default()
    };
    let opts = opts_at(rtol, taylor_order);
    let y0 = [0.0, 0.0, -6.6, 0.0];
    if once {
        let s = integrate(&model, 0.0, &y0, 200.0, &opts, &OutputTimes::None, &[]).unwrap();
        println!("{:?}, {} switches", s.stats, s.switches);
        return;
    }
    let sol = integrate(&model, 0.0, &y0, 200.0, &opts, &OutputTimes::Steps, &[]).unwrap();
    println!(
        "rtol {rtol:e}, {}: {:?}, {} switches, {:.2} steps per switch",
        match taylor_order {
            Some(p) => format!("Taylor order {p}"),
            None => "DOP853".to_string(),
        },
        sol.stats,
        sol.switches,
        sol.stats.steps as f64 / sol.switches as f64
    );
    let times = OutputTimes::Times((0..=2000).map(|i| i as f64 * 0.1).collect());
    let reference = integrate(&model, 0.0, &y0, 200.0, &opts_at(1e-12, None), &times, &[]).unwrap();
    let run = integrate(&model, 0.0, &y0, 200.0, &opts, &times, &[]).unwrap();
    let err = run
        .y
        .iter()
        .zip(&reference.y)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max);
    let mut secs: Vec<f64> = (0..11)
        .map(|_| {
            let t0 = std::time::Instant::now();
            let s = integrate(&model, 0.0, &y0, 200.0, &opts, &OutputTimes::None, &[]).unwrap();
            std::hint::black_box(s.t_final);
            t0.elapsed().as_secs_f64()
        })
        .collect();
    println!(
        "max state error against DOP853 rtol 1e-12: {err:.2e} (reference: {} switches, this run {}); integration (no output) {:.2} ms median, {:.2} ms least of 11",
        reference.switches,
        run.switches,
        1e3 * median(&mut secs),
        1e3 * secs[0]
    );
    // Step ends (sol.t starts with t0) per mode interval.
    for (name, is) in [("stick", true), ("slip", false)] {
        let (mut lens, mut counts, mut interior, mut first, mut last) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for m in sol.modes.iter().filter(|m| (m.mode == Mode::Stick) == is) {
            let mut ts: Vec<f64> = sol
                .t
                .iter()
                .copied()
                .filter(|&t| t > m.t_start && t <= m.t_end)
                .collect();
            ts.insert(0, m.t_start);
            let hs: Vec<f64> = ts.windows(2).map(|w| w[1] - w[0]).collect();
            if hs.is_empty() {
                continue;
            }
            lens.push(m.t_end - m.t_start);
            counts.push(hs.len() as f64);
            first.push(hs[0]);
            last.push(*hs.last().unwrap());
            if hs.len() > 2 {
                interior.extend_from_slice(&hs[1..hs.len() - 1]);
            }
        }
        let k = lens.len() as f64;
        let h_acc = median(&mut interior);
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let mut units: Vec<f64> = lens.iter().map(|l| l / h_acc).collect();
        let u_med = median(&mut units);
        println!(
            "{name}: {k} segments, mean length {:.3}, {:.2} steps per segment, accuracy-limited step {h_acc:.4} (median interior), first {:.4}, last {:.4}, length / step: median {u_med:.2}, min {:.2}, max {:.2}",
            mean(&lens),
            mean(&counts),
            mean(&first),
            mean(&last),
            units[0],
            units[units.len() - 1]
        );
    }
}
