//! Per-cell cost of Fig. 9's map (`jeffcott map backward-whirl`), one thread: for each cell
//! of the grid, the region, Newton flag, section returns, DOP853 steps and the time the
//! cell took, as CSV on stdout, and the totals per region on stderr.
//!
//! ```text
//! cargo run --release -p jeffcott --example backward_map_profile -- 0.1:10:200 0.005:0.3:100 [K [W0:W1 M0:M1]]
//! ```
//!
//! With `K`, only every `K`-th cell (a sample of the grid); then `W0:W1 M0:M1` keep only
//! the cells with `Omega` and `mu_o` in those intervals (the grid's own values, so a cell
//! is computed exactly as in the map). The cells are those of
//! [`jeffcott::map::MapRequest::cell`] with the CLI's default parameters (exact friction).

use jeffcott::map::{map_base, MapCell, MapKind, MapRequest};
use jeffcott::options::SteadyOptions;
use jeffcott::{GridAxis, Params, SignModel};
use std::collections::BTreeMap;
use std::time::Instant;

fn axis(s: &str) -> Vec<f64> {
    GridAxis::parse(s).expect("axis A:B:N").values()
}

/// `A:B` as a closed interval (all values when absent).
fn range(s: Option<&String>) -> (f64, f64) {
    s.map_or((f64::NEG_INFINITY, f64::INFINITY), |s| {
        let v: Vec<f64> = s.split(':').map(|x| x.parse().expect("number")).collect();
        (v[0], v[1])
    })
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let omega = axis(args.get(1).map_or("0.1:10:200", |s| s));
    let mu_o = axis(args.get(2).map_or("0.005:0.3:100", |s| s));
    let every: usize = args.get(3).map_or(1, |s| s.parse().expect("K"));
    let (w_lo, w_hi) = range(args.get(4));
    let (m_lo, m_hi) = range(args.get(5));
    let mut params = Params::default();
    params.friction.sign = SignModel::Exact;
    let base = map_base(params, None);
    let mut req = MapRequest::new(MapKind::BackwardWhirl, base, omega, mu_o).expect("request");
    req.backward = SteadyOptions::default()
        .backward(None, None, true)
        .expect("settings");
    println!("omega,mu_o,region,newton,period,stick_fraction,returns,steps,us");
    let mut tot: BTreeMap<String, (usize, f64, usize)> = BTreeMap::new();
    for k in (0..req.len()).step_by(every) {
        let (w, m) = req.coords(k);
        if w < w_lo || w > w_hi || m < m_lo || m > m_hi {
            continue;
        }
        let t0 = Instant::now();
        let c = req.cell(k);
        let us = t0.elapsed().as_secs_f64() * 1e6;
        let (name, line) = match &c {
            MapCell::Backward(r) => {
                let name = format!("{}/{}", r.region.name(), r.newton as u8);
                let line = format!(
                    "{},{},{},{},{},{},{},{},{:.0}",
                    r.omega,
                    r.mu_o,
                    r.region.name(),
                    r.newton as u8,
                    r.period,
                    r.stick_fraction,
                    r.returns,
                    r.steps,
                    us
                );
                (name, line)
            }
            _ => {
                let (w, m) = req.coords(k);
                ("error".into(), format!("{w},{m},error,0,0,NaN,0,0,{us:.0}"))
            }
        };
        println!("{line}");
        let e = tot.entry(name).or_default();
        e.0 += 1;
        e.1 += us;
        if let MapCell::Backward(r) = &c {
            e.2 += r.returns;
        }
    }
    let all: f64 = tot.values().map(|v| v.1).sum();
    for (k, v) in &tot {
        eprintln!(
            "{k:>16}: {:>6} cells {:>8.3} s ({:>5.1} %) {:>8.1} us/cell {:>6.1} returns/cell",
            v.0,
            v.1 * 1e-6,
            100.0 * v.1 / all,
            v.1 / v.0 as f64,
            v.2 as f64 / v.0 as f64
        );
    }
    eprintln!("total {:.3} s", all * 1e-6);
}
