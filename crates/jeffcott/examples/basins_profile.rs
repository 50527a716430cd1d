//! Where a Fig. 4 basin cell's integration work goes (full model, mu_o 0.6, Omega 2, exact
//! Coulomb friction, basins' tolerances rtol 1e-6, atol 1e-8): for an N x N lattice of the
//! figure's (x, y') plane, one exact stick-slip integration per cell over [0, T], and per
//! mode (free, slip, stick) the time spent, the accepted steps and the segments; in total
//! the rejected steps, right-hand-side evaluations, mode switches and segments.
//! `cargo run --release -p jeffcott --example basins_profile -- [N] [T] [H_MAX] [H0] [FIELDS]`
//! (default 11, 20, no step limit, the carried-over first step of each segment, and the
//! stick-slip integrator's default mode fields; FIELDS `reference`, `fused` or `extended`,
//! `jeffcott::stick_slip::ModeFields`, may also come first).
use jeffcott::ode::{Options, OutputTimes, Sample};
use jeffcott::stick_slip::{integrate_observed, ExactOptions, Mode, ModeFields};
use jeffcott::{FullModel, Params};

fn main() {
    let mut fields = ExactOptions::default().fields;
    let mut args = std::env::args()
        .skip(1)
        .filter(|a| {
            let f = match a.as_str() {
                "reference" => ModeFields::Reference,
                "fused" => ModeFields::Fused,
                "extended" => ModeFields::Extended,
                _ => return true,
            };
            fields = f;
            false
        })
        .collect::<Vec<_>>()
        .into_iter();
    let n: usize = args.next().map_or(11, |s| s.parse().expect("N"));
    let t_end: f64 = args.next().map_or(20.0, |s| s.parse().expect("T"));
    let h_max: f64 = args
        .next()
        .map_or(f64::INFINITY, |s| s.parse().expect("H_MAX"));
    let h0: Option<f64> = args.next().map(|s| s.parse().expect("H0"));
    let model = FullModel::new(Params::default()).unwrap();
    let opts = ExactOptions {
        ode: Options {
            rtol: 1e-6,
            atol: 1e-8,
            h_max,
            h0,
            ..Options::default()
        },
        fields,
        ..ExactOptions::default()
    };
    let names = ["free", "slip", "stick"];
    let class = |m: Mode| match m {
        Mode::Free => 0,
        Mode::Stick => 2,
        _ => 1,
    };
    let (mut time, mut steps, mut segs) = ([0.0; 3], [0u64; 3], [0u64; 3]);
    let (mut rejected, mut rhs, mut switches, mut segments, mut cells) = (0, 0, 0, 0, 0);
    let mut step_times: Vec<f64> = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let x = -1.5 + 3.0 * i as f64 / (n - 1).max(1) as f64;
            let dy = -25.0 + 50.0 * j as f64 / (n - 1).max(1) as f64;
            let y0 = [x, 0.0, 0.0, 0.0, dy, 0.0];
            step_times.clear();
            let mut obs = |s: Sample<'_>| {
                if s.event.is_none() {
                    step_times.push(s.t);
                }
            };
            let sol = match integrate_observed(
                &model,
                0.0,
                &y0,
                t_end,
                &opts,
                &OutputTimes::Steps,
                &[],
                &mut obs,
            ) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("cell x {x} y' {dy}: {e}");
                    continue;
                }
            };
            cells += 1;
            rejected += sol.stats.rejected;
            rhs += sol.stats.rhs_evals;
            switches += sol.switches;
            segments += sol.segments;
            let mut k = 0;
            for m in &sol.modes {
                let c = class(m.mode);
                time[c] += m.t_end - m.t_start;
                segs[c] += 1;
                while k < step_times.len() && step_times[k] <= m.t_end {
                    steps[c] += 1;
                    k += 1;
                }
            }
        }
    }
    let total: u64 = steps.iter().sum();
    println!("mode fields {fields:?}");
    println!("{cells} cells, [0, {t_end}] each: {total} accepted steps, {rejected} rejected, {rhs} rhs evaluations, {switches} mode switches, {segments} segments");
    for c in 0..3 {
        println!(
            "{:>5}: {:6.1} % of the time, {:6.1} % of the steps, {:7.1} steps per time unit, {:6} intervals",
            names[c],
            100.0 * time[c] / (cells as f64 * t_end),
            100.0 * steps[c] as f64 / total as f64,
            steps[c] as f64 / time[c].max(1e-300),
            segs[c]
        );
    }
}
