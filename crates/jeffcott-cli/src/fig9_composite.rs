//! Fig. 9 of `jeffcott figures`: the backward-whirl map (`map backward-whirl`) with the
//! two-parameter boundary curves (`continue backward-whirl-curves`) and Eq. (28) drawn over
//! it, from the files those runs wrote: `fig9/fig9.png` and `.svg`.

use crate::plot::{save_region_map, RegionMap, Series};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The cells of `map.csv` as `(omega, mu_o, region)`.
fn read_cells(path: &Path) -> Result<Vec<(f64, f64, String)>, String> {
    let mut r = csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let h = r.headers().map_err(|e| e.to_string())?.clone();
    let col = |n: &str| {
        h.iter()
            .position(|c| c == n)
            .ok_or_else(|| format!("{}: no column {n}", path.display()))
    };
    let (iw, im, ir) = (col("omega")?, col("mu_o")?, col("region")?);
    let mut out = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| e.to_string())?;
        let num = |i: usize| {
            rec[i]
                .parse::<f64>()
                .map_err(|e| format!("{}: {e}", path.display()))
        };
        out.push((num(iw)?, num(im)?, rec[ir].to_string()));
    }
    Ok(out)
}

fn sorted_unique(v: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = v.collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// Eq. (28) with the rotor mass from the map's `curves.csv` (`bartha-rotor-mass`).
fn eq28(path: &Path) -> Result<Series, String> {
    let mut r = csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for rec in r.records() {
        let rec = rec.map_err(|e| e.to_string())?;
        if &rec[0] == "bartha-rotor-mass" {
            x.push(rec[1].parse::<f64>().map_err(|e| e.to_string())?);
            y.push(rec[2].parse::<f64>().map_err(|e| e.to_string())?);
        }
    }
    Ok(Series::dashed("Eq. (28), rotor mass M (paper)", x, y).color((0, 0, 0)))
}

/// The curves of `curves.json`: one line per curve, its labelled points as markers.
fn curves(path: &Path, omega_max: f64) -> Result<Vec<Series>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let v: Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut out = Vec::new();
    for c in v["curves"].as_array().into_iter().flatten() {
        let name = c["curve"].as_str().unwrap_or("?");
        let (color, how) = match name {
            "stick-onset" => ((0, 114, 178), "max |μ_needed| = μ₀"),
            _ => ((213, 94, 0), "fold |ρ| = 1; below GS: min v_rel = 0"),
        };
        let pts: Vec<(f64, f64, String)> = c["points"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|p| {
                (
                    p["omega"].as_f64().unwrap_or(f64::NAN),
                    p["mu_o"].as_f64().unwrap_or(f64::NAN),
                    p["label"].as_str().unwrap_or("").to_string(),
                )
            })
            .filter(|p| p.0 <= omega_max)
            .collect();
        let (x, y) = pts.iter().map(|p| (p.0, p.1)).unzip();
        out.push(Series::line(format!("{name} curve ({how})"), x, y).color(color));
        // One legend entry per label (both ends of a curve may be `EP`).
        let mut labels: Vec<&str> = Vec::new();
        for p in pts.iter().filter(|p| !p.2.is_empty() && p.2 != "start") {
            if !labels.contains(&p.2.as_str()) {
                labels.push(&p.2);
            }
        }
        for l in labels {
            let (x, y) = pts.iter().filter(|p| p.2 == l).map(|p| (p.0, p.1)).unzip();
            out.push(Series::points(format!("{name}: {l}"), x, y).color(color));
        }
    }
    Ok(out)
}

/// Build `fig9.png`/`.svg` in `fig_dir` from the runs `dirs = [map, curves]`.
pub fn write_fig9_composite(fig_dir: &Path, dirs: &[&str]) -> Result<Vec<PathBuf>, String> {
    let [map_dir, curves_dir] = dirs else {
        return Err("Fig. 9 composite: expected the map's and the curves' runs".into());
    };
    let cells = read_cells(&fig_dir.join(map_dir).join("map.csv"))?;
    let x = sorted_unique(cells.iter().map(|c| c.0));
    let y = sorted_unique(cells.iter().map(|c| c.1));
    let mut regions = crate::backward_map::regions();
    let mut idx = vec![0usize; x.len() * y.len()];
    for (w, m, r) in &cells {
        let k = match regions.iter().position(|(n, _)| n == r) {
            Some(k) => k,
            None => {
                regions.push((r.clone(), (200, 60, 60)));
                regions.len() - 1
            }
        };
        let i = x.partition_point(|v| v < w);
        let j = y.partition_point(|v| v < m);
        idx[j * x.len() + i] = k;
    }
    let omega_max = x.last().copied().unwrap_or(f64::INFINITY);
    let mut series = vec![eq28(&fig_dir.join(map_dir).join("curves.csv"))?];
    series.extend(curves(
        &fig_dir.join(curves_dir).join("curves.json"),
        omega_max,
    )?);
    let map = RegionMap {
        title: "Backward whirl with torsion (Fig. 9): map from the rolling start (Newton \
                shooting with saltation, capture test), boundaries by two-parameter \
                continuation\nexact friction; rigid model"
            .into(),
        x_label: "Ω (drive speed, units of ω_b)".into(),
        y_label: "μ₀ (non-dimensional)".into(),
        x_log: x.first().is_some_and(|v| *v > 0.0),
        x,
        y,
        cells: idx,
        regions,
        curves: series,
        size: (1300, 800),
        ..RegionMap::default()
    };
    // The data drawn over the map: the curves' points and Eq. (28), one CSV.
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["curve", "omega", "mu_o"])
        .map_err(|e| e.to_string())?;
    for s in &map.curves {
        for (x, y) in s.x.iter().zip(&s.y) {
            w.write_record([s.label.clone(), x.to_string(), y.to_string()])
                .map_err(|e| e.to_string())?;
        }
    }
    let csv_path = fig_dir.join("fig9_curves.csv");
    crate::output::write_atomic(&csv_path, &w.into_inner().map_err(|e| e.to_string())?)?;
    let mut written = vec![csv_path];
    written.extend(save_region_map(&map, &fig_dir.join("fig9")).map_err(|e| e.to_string())?);
    Ok(written)
}
