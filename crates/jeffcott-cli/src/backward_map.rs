//! `jeffcott map backward-whirl`: the (Omega, mu_o) map of the self-excited backward whirl
//! with torsion (Fig. 9): each cell integrates the rigid model from rolling backward whirl to
//! its steady cycle (`jeffcott::dynamics::backward`) and classifies it. Same files as the
//! other maps: `map.csv`, `curves.csv` (Eq. 28 and the boundaries found), `map.json`,
//! `map.png/svg`.

use crate::output::write_atomic;
use crate::plot::{save_region_map, RegionMap, Series};
use indicatif::{ProgressBar, ProgressStyle};
use jeffcott::dynamics::backward::{
    backward_cycle, BackwardCycle, BackwardRegion, BackwardSettings,
};
use jeffcott::maps::backward_whirl::{omega_stick, BarthaMass};
use jeffcott::maps::{sweep, Grid, MapBase};
use serde_json::json;
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::Path;
use std::time::Instant;

/// Columns of map.csv for backward-whirl.
pub const COLUMNS: &[&str] = &[
    "omega",
    "mu_o",
    "region",
    "period",
    "cycle_time",
    "period_drive",
    "stick_fraction",
    "stick_intervals",
    "f_n_min",
    "v_rel_max",
    "theta_mean",
    "theta_amplitude",
    "whirl_ratio",
    "t_end",
    "returns",
    "steps",
    "newton",
    "status",
];

fn f(v: f64) -> String {
    format!("{v:e}")
}

/// One cell: the parameters of `base` at `(omega, mu_o)`.
pub fn cell(base: &MapBase, omega: f64, mu_o: f64, s: &BackwardSettings) -> BackwardCycle {
    let p = base.at(omega, mu_o);
    let mut c = backward_cycle(&p, s);
    c.samples = Vec::new();
    c
}

/// map.csv bytes.
pub fn csv(grid: &Grid, cells: &[BackwardCycle]) -> Result<Vec<u8>, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(COLUMNS).map_err(|e| e.to_string())?;
    let nan = f64::NAN;
    for (k, c) in cells.iter().enumerate() {
        let (om, mu) = grid.cell(k);
        let st = c.stats;
        let g = |h: fn(&jeffcott::dynamics::cycle::CycleStats) -> f64| st.as_ref().map_or(nan, h);
        w.write_record([
            f(om),
            f(mu),
            c.region.name().into(),
            c.steady.period.to_string(),
            f(g(|s| s.period)),
            f(g(|s| s.period_drive)),
            f(g(|s| s.stick_fraction)),
            st.map_or(0, |s| s.stick_intervals).to_string(),
            f(g(|s| s.f_n_min)),
            f(g(|s| s.v_rel_max)),
            f(g(|s| s.theta_mean)),
            f(g(|s| s.theta_amplitude)),
            f(g(|s| s.whirl_ratio)),
            f(c.steady.t_end),
            c.steady.returns.to_string(),
            c.steady.stats.steps.to_string(),
            (c.steady.newton as u8).to_string(),
            if c.region == BackwardRegion::Error {
                "error".into()
            } else {
                c.steady.kind.name().into()
            },
        ])
        .map_err(|e| e.to_string())?;
    }
    w.into_inner().map_err(|e| e.to_string())
}

/// Points `(Omega, mu_o)` of a boundary curve.
pub type Curve = Vec<(f64, f64)>;

/// Per `mu_o` row: the smallest `Omega` whose cell is in contact (not lift-off), and the
/// smallest `Omega` from which every larger cell is pure stick.
pub fn boundaries(grid: &Grid, cells: &[BackwardCycle]) -> (Curve, Curve) {
    let (nx, ny) = (grid.omega.n, grid.mu_o.n);
    let mut contact = Vec::new();
    let mut stick = Vec::new();
    for j in 0..ny {
        let row = &cells[j * nx..(j + 1) * nx];
        let mu = grid.mu_o.value(j);
        if let Some(i) = row
            .iter()
            .position(|c| !matches!(c.region, BackwardRegion::LiftOff | BackwardRegion::Error))
        {
            contact.push((grid.omega.value(i), mu));
        }
        let mut i0 = None;
        for i in (0..nx).rev() {
            if row[i].region == BackwardRegion::PureStick {
                i0 = Some(i);
            } else {
                break;
            }
        }
        if let Some(i) = i0 {
            stick.push((grid.omega.value(i), mu));
        }
    }
    (contact, stick)
}

/// Run the map; `summary` is the common part of map.json.
pub fn run(
    grid: &Grid,
    base: &MapBase,
    s: &BackwardSettings,
    mass_ratio: f64,
    out: &Path,
    no_plots: bool,
    mut summary: serde_json::Value,
) -> Result<(), String> {
    let t0 = Instant::now();
    let pb = if std::io::stderr().is_terminal() {
        let pb = ProgressBar::new(grid.len() as u64);
        if let Ok(style) = ProgressStyle::with_template(
            "backward-whirl [{bar:40}] {pos}/{len} cells, {per_sec}, eta {eta}",
        ) {
            pb.set_style(style.progress_chars("=> "));
        }
        pb
    } else {
        ProgressBar::hidden()
    };
    let cells = sweep(grid, |w, m| cell(base, w, m, s), || pb.inc(1));
    pb.finish_and_clear();
    write_atomic(&out.join("map.csv"), &csv(grid, &cells)?)?;
    let p = base.params;
    let mus = grid.mu_o.values();
    let bartha = |m: BarthaMass| -> Vec<(f64, f64)> {
        mus.iter()
            .map(|&mu| (omega_stick(p.zeta_b, p.r_over_delta, mass_ratio, m, mu), mu))
            .filter(|q| q.0.is_finite())
            .collect()
    };
    let (cr, ct) = (bartha(BarthaMass::Rotor), bartha(BarthaMass::Total));
    let (contact, stick) = boundaries(grid, &cells);
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["curve", "omega", "mu_o"])
        .map_err(|e| e.to_string())?;
    for (name, pts) in [
        ("bartha-rotor-mass", &cr),
        ("bartha-total-mass", &ct),
        ("contact-lower-boundary", &contact),
        ("pure-stick-lower-boundary", &stick),
    ] {
        for &(x, y) in pts.iter() {
            w.write_record([name.to_string(), f(x), f(y)])
                .map_err(|e| e.to_string())?;
        }
    }
    write_atomic(
        &out.join("curves.csv"),
        &w.into_inner().map_err(|e| e.to_string())?,
    )?;
    let mut counts: BTreeMap<&str, u64> = BTreeMap::new();
    let mut status: BTreeMap<&str, u64> = BTreeMap::new();
    for c in &cells {
        *counts.entry(c.region.name()).or_default() += 1;
        *status.entry(c.steady.kind.name()).or_default() += 1;
    }
    let max_stick_slip_mu = cells
        .iter()
        .enumerate()
        .filter(|(_, c)| c.region == BackwardRegion::StickSlip)
        .map(|(k, _)| grid.cell(k).1)
        .fold(f64::NAN, f64::max);
    // Where Eq. (28) lies relative to the true lower boundary of contact.
    let under: Vec<serde_json::Value> = contact
        .iter()
        .map(|&(w, mu)| {
            json!({"mu_o": mu, "omega_contact": w,
                   "omega_eq28_rotor": omega_stick(p.zeta_b, p.r_over_delta, mass_ratio, BarthaMass::Rotor, mu)})
        })
        .collect();
    let slowest = cells
        .iter()
        .enumerate()
        .max_by_key(|(_, c)| c.steady.stats.steps)
        .map(|(k, c)| json!({"omega": grid.cell(k).0, "mu_o": grid.cell(k).1, "steps": c.steady.stats.steps, "returns": c.steady.returns}));
    let o = summary.as_object_mut().expect("object");
    o.insert("counts".into(), json!(counts));
    o.insert("steady_status".into(), json!(status));
    o.insert("settings".into(), json!(s));
    o.insert(
        "curves".into(),
        json!({
            "mass_ratio": mass_ratio,
            "max_mu_o_with_stick_slip": max_stick_slip_mu,
            "contact_lower_boundary_vs_eq28": under,
        }),
    );
    o.insert("slowest_cell".into(), json!(slowest));
    o.insert(
        "cells_per_second".into(),
        json!(grid.len() as f64 / t0.elapsed().as_secs_f64()),
    );
    if !no_plots {
        let unz = |v: &Vec<(f64, f64)>| -> (Vec<f64>, Vec<f64>) { v.iter().copied().unzip() };
        let (rx, ry) = unz(&cr);
        let (tx, ty) = unz(&ct);
        let map = RegionMap {
            title: format!(
                "Backward whirl with torsion (Fig. 9), zeta_t = {}",
                base.params.zeta_t
            ),
            x_label: "Omega".into(),
            y_label: "mu_o".into(),
            x: grid.omega.values(),
            y: mus.clone(),
            cells: cells
                .iter()
                .map(|c| {
                    BackwardRegion::ALL
                        .iter()
                        .position(|r| *r == c.region)
                        .unwrap_or(5)
                })
                .collect(),
            regions: BackwardRegion::ALL
                .iter()
                .map(|r| {
                    let col = match r {
                        BackwardRegion::PureStick => (150, 190, 230),
                        BackwardRegion::StickSlip => (110, 200, 120),
                        BackwardRegion::Slip => (240, 228, 66),
                        BackwardRegion::LiftOff => (215, 215, 215),
                        BackwardRegion::Unconverged => (230, 159, 0),
                        BackwardRegion::Error => (200, 60, 60),
                    };
                    (r.name().to_string(), col)
                })
                .collect(),
            curves: vec![
                Series::dashed("Eq. (28), mass M (paper)", rx, ry).color((0, 0, 0)),
                Series::dashed("Eq. (28), mass M + m", tx, ty).color((0, 114, 178)),
            ],
            size: (1300, 800),
        };
        save_region_map(&map, &out.join("map")).map_err(|e| e.to_string())?;
    }
    o.insert("wall_time_s".into(), json!(t0.elapsed().as_secs_f64()));
    let text = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    write_atomic(&out.join("map.json"), text.as_bytes())?;
    eprintln!(
        "jeffcott map backward-whirl: {} cells in {:.2} s -> {}",
        grid.len(),
        t0.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}
