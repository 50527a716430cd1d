//! The outputs of a map, built from its rows alone (so that a fresh run, a resumed run
//! and a merge of shards write the same files): `map.csv` (rows in cell order),
//! `curves.csv` (boundary curves: closed forms from the parameters, the Hopf boundary
//! bisected between neighbouring rows), `map.json` (summary with counts per region,
//! failures) and `map.png` / `map.svg`.

use crate::map_cmd::{MapKind, MapSpec};
use crate::map_rows::{columns, f, parse_row};
use crate::output::write_atomic;
use crate::params_args::params_json;
use crate::plot::{save_region_map, trace_branches, Hatch, RegionMap, Series};
use crate::sweep::{csv_line, StreamFile};
use jeffcott::map::curves::{MapCurves, WhirlCurves};
use jeffcott::map::{MapCell, MapDigest, MapRequest};
use jeffcott::maps::backward_whirl::{omega_stick, BarthaMass};
use jeffcott::maps::synchronous::SyncRegion;
use jeffcott::maps::torsion::TorsionRegion;
use jeffcott::maps::{Grid, LawFamily, MapBase, MuM};
use serde_json::{json, Value};
use std::path::Path;

/// `map.csv` written as the rows come, in cell order, and the [`MapDigest`] of the cells
/// (all the other outputs need): the rows themselves are never held.
pub struct MapStream {
    kind: MapKind,
    csv: StreamFile,
    /// The cells' digest so far.
    pub digest: MapDigest,
}

impl MapStream {
    /// Start `map.csv` in `out` (a hidden temporary file until [`MapStream::finish`]).
    pub fn create(spec: &MapSpec, out: &Path) -> Result<Self, String> {
        let mut csv = StreamFile::create(&out.join("map.csv"))?;
        let header: Vec<String> = columns(spec.kind).iter().map(|c| c.to_string()).collect();
        csv.write(&csv_line(&header)?)?;
        Ok(MapStream {
            kind: spec.kind,
            csv,
            digest: MapDigest::new(spec.kind.lib(), spec.grid.len()),
        })
    }

    /// The next cell (index order) and its row as text.
    pub fn push(&mut self, cell: &MapCell, fields: &[String]) -> Result<(), String> {
        self.csv.write(&csv_line(fields)?)?;
        self.digest.push(cell);
        Ok(())
    }

    /// The next row as text (read back into its cell).
    pub fn push_text(&mut self, fields: &[String]) -> Result<(), String> {
        let cell = parse_row(self.kind, fields)?;
        self.push(&cell, fields)
    }

    /// Put `map.csv` in place and write the other outputs from the digest.
    pub fn finish(
        self,
        spec: &MapSpec,
        out: &Path,
        no_plots: bool,
        prov: &Provenance,
        coexistence: Option<Value>,
    ) -> Result<(), String> {
        if self.digest.len() != spec.grid.len() {
            return Err(format!(
                "internal: {} rows for {} cells",
                self.digest.len(),
                spec.grid.len()
            ));
        }
        self.csv.commit()?;
        write_summary(spec, &self.digest, out, no_plots, prov, coexistence)
    }
}

/// Colours of the regions of a kind, in index order, then `error`.
fn regions(kind: MapKind) -> Vec<(String, (u8, u8, u8))> {
    let mut v: Vec<(String, (u8, u8, u8))> = match kind {
        MapKind::ForwardWhirl => SyncRegion::ALL
            .iter()
            .map(|r| {
                let col = match r {
                    SyncRegion::NoSolution => (255, 255, 255),
                    SyncRegion::LiftOff => (215, 215, 215),
                    SyncRegion::ForwardWhirl => (150, 190, 230),
                    SyncRegion::Unstable => (235, 150, 140),
                };
                (r.name().to_string(), col)
            })
            .collect(),
        MapKind::ForwardWhirlTorsion => TorsionRegion::ALL
            .iter()
            .map(|r| {
                let col = match r {
                    TorsionRegion::NoSolution => (255, 255, 255),
                    TorsionRegion::LiftOff => (215, 215, 215),
                    TorsionRegion::Stable => (150, 190, 230),
                    TorsionRegion::Unstable => (235, 150, 140),
                    TorsionRegion::HopfLiftOff => (240, 228, 66),
                    TorsionRegion::HopfCycle => (110, 200, 120),
                    TorsionRegion::Hopf => (230, 159, 0),
                };
                (r.name().to_string(), col)
            })
            .collect(),
        MapKind::BackwardWhirlBound => vec![
            ("no-stick".into(), (240, 175, 165)),
            ("stick".into(), (160, 200, 235)),
        ],
        MapKind::BackwardWhirl => crate::backward_map::regions(),
    };
    v.push(("error".into(), (40, 40, 40)));
    v
}

/// Where the outputs come from, for `map.json`'s `sweep` object.
pub struct Provenance {
    /// Extra keys of `map.json`'s `sweep` object (resumed cells, merged shards, ...).
    pub sweep: Value,
    /// Threads of this process.
    pub threads: usize,
    /// Seconds since the command started.
    pub wall_time_s: f64,
}

/// Write every output of the map from its rows (cell order, as text).
pub fn write_outputs(
    spec: &MapSpec,
    rows: &[Vec<String>],
    out: &Path,
    no_plots: bool,
    prov: &Provenance,
) -> Result<(), String> {
    let mut m = MapStream::create(spec, out)?;
    for r in rows {
        m.push_text(r)?;
    }
    m.finish(spec, out, no_plots, prov, None)
}

/// `curves.csv`, `map.json` and the picture, from the digest of the cells.
fn write_summary(
    spec: &MapSpec,
    d: &MapDigest,
    out: &Path,
    no_plots: bool,
    prov: &Provenance,
    coexistence: Option<Value>,
) -> Result<(), String> {
    let req: MapRequest = spec.request()?;
    let lc = MapCurves::compute(&req, d);
    let base = &spec.base;
    let grid = &spec.grid;
    let mut fixed_params = params_json(&base.params);
    if let Some(o) = fixed_params.as_object_mut() {
        // Set cell by cell from the grid.
        o.remove("omega");
        o.remove("mu_o");
        o.remove("mu_m");
    }
    let failures: Vec<Value> = d
        .failures
        .iter()
        .map(|e| json!({"index": e.index, "omega": e.omega, "mu_o": e.mu_o, "error": e.error}))
        .collect();
    let mut summary = json!({
        "kind": spec.kind.name(),
        "parameters": fixed_params,
        "friction_family": base.family,
        "grid": {
            "omega": grid.omega, "mu_o": grid.mu_o, "cells": grid.len(),
            "order": "row-major, omega fastest",
        },
        "counts": d.counts,
        "failures": {"count": d.failure_count, "first": failures},
        "threads": prov.threads,
        "sweep": prov.sweep,
    });
    let obj = summary.as_object_mut().expect("object");
    let names = regions(spec.kind);
    let mut map = RegionMap {
        x: req.omega.clone(),
        y: req.mu_o.clone(),
        x_label: "Ω (drive speed, units of ω_b)".into(),
        y_label: "μ₀ (non-dimensional)".into(),
        size: (1300, 800),
        cells: d.region.iter().map(|&r| r as usize).collect(),
        regions: names,
        x_log: grid.omega.spacing == jeffcott::maps::Spacing::Log,
        ..RegionMap::default()
    };
    match spec.kind {
        MapKind::ForwardWhirl => {
            let w = lc.whirl.as_ref().expect("whirl curves");
            let (s, series) = whirl_summary(grid, w);
            obj.insert("curves".into(), s);
            map.curves = series;
            map.title = format!(
                "Forward synchronous whirl without torsion (Fig. 3)\n{}; ζ_b = {}, m_b = {}",
                law_label(base),
                base.params.zeta_b,
                base.params.m_b
            );
        }
        MapKind::ForwardWhirlTorsion => torsion_outputs(spec, d, &lc, obj, &mut map),
        MapKind::BackwardWhirlBound => backward_outputs(spec, &lc, obj, &mut map),
        MapKind::BackwardWhirl => crate::backward_map::outputs(spec, d, &lc, obj, &mut map)?,
    }
    write_atomic(&out.join("curves.csv"), &curves_csv(&lc)?)?;
    if !no_plots {
        save_region_map(&map, &out.join("map")).map_err(|e| e.to_string())?;
    }
    if let Some(c) = coexistence {
        obj.insert("coexistence".into(), c);
    }
    obj.insert("wall_time_s".into(), json!(prov.wall_time_s));
    let text = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    write_atomic(&out.join("map.json"), text.as_bytes())
}

fn torsion_outputs(
    spec: &MapSpec,
    d: &MapDigest,
    lc: &MapCurves,
    obj: &mut serde_json::Map<String, Value>,
    map: &mut RegionMap,
) {
    let (base, grid) = (&spec.base, &spec.grid);
    let opt = spec.torsion.unwrap_or_default();
    let (s, mut series) = whirl_summary(grid, lc.whirl.as_ref().expect("whirl curves"));
    let hopf = &lc.hopf_points;
    let continued = &lc.hopf_continued;
    // The Hopf curves continued in (Omega, mu_o) through the bisected points (issue 12,
    // item 7): drawn as the boundary; the bisected points stay in curves.csv and as markers.
    // Solid where the curve is the primary root's boundary (the map's colours), dashed
    // where it follows another root.
    let mut first = [true; 2];
    for hc in continued {
        let on = &hc.on_primary;
        let mut start = 0;
        for i in 1..=on.len() {
            if i < on.len() && on[i] == on[start] {
                continue;
            }
            let end = i.min(on.len() - 1);
            let (x, y) = hc.points[start..=end].iter().copied().unzip();
            let primary = on[start];
            let label = match (std::mem::take(&mut first[usize::from(!primary)]), primary) {
                (true, true) => "Hopf curve (continued, max Re λ = 0)",
                (true, false) => "Hopf curve continued on another root",
                _ => "",
            };
            let s = if primary {
                Series::line(label, x, y)
            } else {
                Series::dashed(label, x, y)
            };
            series.push(s.color((150, 40, 120)));
            start = end;
        }
    }
    // The grazing curves of the cycles born on the primary Hopf curve (issue 12, item 7).
    for (k, g) in lc.grazing_continued.iter().enumerate() {
        let (x, y) = g.iter().copied().unzip();
        let label = if k == 0 {
            "grazing curve of the Hopf cycles (continued, min F_n = 0)"
        } else {
            ""
        };
        series.push(Series::line(label, x, y).color((200, 0, 0)));
    }
    if !hopf.is_empty() {
        let label = if continued.is_empty() {
            "Hopf boundary (max Re λ = 0, bisected)"
        } else {
            "Hopf points bisected on the grid"
        };
        if continued.is_empty() {
            // Drawn as a line: the points of neighbouring columns joined where they
            // continue each other (a jump of more than a sixth of the mu_o range starts a
            // new piece).
            let (hx, hy) = trace_branches(hopf, (grid.mu_o.stop - grid.mu_o.start).abs() / 6.0);
            series.push(Series::line(label, hx, hy).color((150, 40, 120)));
        } else {
            let (hx, hy) = hopf.iter().copied().unzip();
            series.push(Series::points(label, hx, hy).color((150, 40, 120)));
        }
    }
    // Lift-off cells with a stable continued cycle in contact at the same parameters.
    if d.coexisting_counts.0 > 0 {
        map.outline = Some(Hatch {
            cells: d.coexisting.clone(),
            label: "lift-off, a stable cycle (period 1 or doubled) in contact coexists".into(),
            color: (0, 110, 255),
        });
    }
    let n_cs = d.compliant_stable.iter().filter(|b| **b).count();
    // Compliant-stator stability as hatching over the cells (the colours stay visible).
    if n_cs > 0 {
        map.hatch = Some(Hatch {
            cells: d.compliant_stable.clone(),
            label: format!("compliant stator stable, κ = {:e}", base.params.kappa),
            color: (40, 40, 40),
        });
    }
    let mut s = s;
    if let Some(o) = s.as_object_mut() {
        o.insert("hopf_boundary_points".into(), json!(hopf.len()));
    }
    obj.insert("curves".into(), s);
    obj.insert(
        "limit_cycle".into(),
        json!({
            "enabled": opt.limit_cycles, "method": opt.method.name(), "settings": opt.cycle,
            "status_counts": d.lc_status,
            "coexisting_cycle": {"true": d.coexisting_counts.0, "false": d.coexisting_counts.1},
        }),
    );
    let (lo, hi) = d.compliant_max_re_range;
    obj.insert(
        "compliant".into(),
        json!({
            "enabled": opt.compliant, "kappa": base.params.kappa,
            "cells_computed": d.compliant_computed, "cells_stable": n_cs,
            "max_re_range": [lo, hi],
        }),
    );
    map.curves = series;
    // The paper's Fig. 6 is the Coulomb law's map, Fig. 8 the cubic law's.
    let fig = match base.family {
        LawFamily::Coulomb => "Fig. 6",
        LawFamily::Cubic { .. } => "Fig. 8",
    };
    map.title = format!(
        "Forward whirl with torsion ({fig})\n{}; ζ_t = {}, ζ_b = {}, r = {}",
        law_label(base),
        short(base.params.zeta_t),
        short(base.params.zeta_b),
        short(base.params.r)
    );
}

fn backward_outputs(
    spec: &MapSpec,
    lc: &MapCurves,
    obj: &mut serde_json::Map<String, Value>,
    map: &mut RegionMap,
) {
    let (p, mass, ratio) = (spec.base.params, spec.bartha_mass, spec.mass_ratio);
    let (cr, ct) = lc.bartha.clone().unwrap_or_default();
    let unz = |v: &Vec<(f64, f64)>| -> (Vec<f64>, Vec<f64>) { v.iter().copied().unzip() };
    let (rx, ry) = unz(&cr);
    let (tx, ty) = unz(&ct);
    map.curves = vec![
        Series::line("Eq. (28), mass M (paper)", rx, ry).color((0, 0, 0)),
        Series::dashed("Eq. (28), mass M + m", tx, ty).color((0, 114, 178)),
    ];
    let at = |m, mu| omega_stick(p.zeta_b, p.r_over_delta, ratio, m, mu);
    obj.insert("curves".into(), json!({
        "region_from": match mass { BarthaMass::Rotor => "rotor", BarthaMass::Total => "total" },
        "mass_ratio": ratio,
        "omega_stick_at_mu_o_0_1": {"rotor": at(BarthaMass::Rotor, 0.1), "total": at(BarthaMass::Total, 0.1)},
        "omega_stick_at_mu_o_1": {"rotor": at(BarthaMass::Rotor, 1.0), "total": at(BarthaMass::Total, 1.0)},
        "omega_stick_limit_large_mu_o": {"rotor": 1.0 / (ratio.sqrt() * p.r_over_delta), "total": 1.0 / p.r_over_delta},
    }));
    map.title = format!(
        "Pure-stick backward whirl, Bartha's bound Eq. (28) (Fig. 5)\nζ_b = {}, R/δ = {}, M/(M+m) = {ratio}",
        p.zeta_b, p.r_over_delta
    );
}

fn curves_csv(lc: &MapCurves) -> Result<Vec<u8>, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["curve", "omega", "mu_o"])
        .map_err(|e| e.to_string())?;
    for c in &lc.named {
        for &(x, y) in &c.points {
            w.write_record([c.name.to_string(), f(x), f(y)])
                .map_err(|e| e.to_string())?;
        }
    }
    w.into_inner().map_err(|e| e.to_string())
}

/// The summary of the lift-off lines and the fold, and their picture's series.
fn whirl_summary(grid: &Grid, wc: &WhirlCurves) -> (Value, Vec<Series>) {
    let (w0, w1) = (grid.omega.start, grid.omega.stop);
    let (m0, m1) = (grid.mu_o.start, grid.mu_o.stop);
    let mut series = Vec::new();
    let mut lines = Vec::new();
    for lo in &wc.lift_off {
        let (l, n_stable) = (&lo.line, lo.on_stable_root);
        lines.push(json!({
            "omega": l.omega, "psi": l.psi, "residual": l.residual,
            "on_stable_root_for_mu_o_values": n_stable, "mu_o_values_checked": lo.checked,
        }));
        if l.omega >= w0 && l.omega <= w1 {
            let label = if n_stable > 0 {
                format!("F_n = 0, stable root ({:.4})", l.omega)
            } else {
                format!("F_n = 0, saddle root ({:.4})", l.omega)
            };
            let s = Series::dashed(label, vec![l.omega, l.omega], vec![m0, m1]);
            series.push(if n_stable > 0 {
                s.color((0, 0, 0))
            } else {
                s.color((120, 120, 120))
            });
        }
    }
    let fold = &wc.fold;
    let (upper, lower) = (&fold.upper_points, &fold.lower_points);
    let in_range = |v: &Vec<(f64, f64)>| v.iter().filter(|p| p.1 >= m0 && p.1 <= m1).count();
    let fold_json = json!({
        "samples": (grid.omega.n * 4).max(801), "points_a_plus_1": upper.len(), "points_a_minus_1": lower.len(),
        "points_in_mu_o_range": in_range(upper) + in_range(lower),
        "max_residual_abs_a_minus_sign": fold.max_residual,
        "mu_o_at_omega_2": fold.mu_o_at_omega_2,
    });
    let clip = |y: Vec<f64>| -> Vec<f64> {
        y.into_iter()
            .map(|v| if v >= m0 && v <= m1 { v } else { f64::NAN })
            .collect()
    };
    let sx = &fold.omega;
    series
        .push(Series::line("fold |A| = 1", sx.clone(), clip(fold.upper.clone())).color((0, 0, 0)));
    if lower.iter().any(|p| p.1 >= m0 && p.1 <= m1) {
        series.push(Series::line("", sx.clone(), clip(fold.lower.clone())).color((0, 0, 0)));
    }
    // For the cubic law with mu_m = mu_o / ratio: the fold drawn against mu_m, and
    // Coulomb's fold for comparison.
    if let Some(r) = fold.as_mu_m_ratio {
        series.push(
            Series::dashed(
                "fold, ordinate μ_m".to_string(),
                sx.clone(),
                clip(fold.upper.iter().map(|m| m / r).collect()),
            )
            .color((213, 94, 0)),
        );
        series.push(
            Series::dashed(
                "fold, Coulomb law",
                sx.clone(),
                clip(fold.coulomb_upper.clone()),
            )
            .color((0, 114, 178)),
        );
    }
    let summary = json!({
        "lift_off_lines": lines,
        "fold": fold_json,
        "fold_as_mu_m_ratio": fold.as_mu_m_ratio,
    });
    (summary, series)
}

/// A parameter value for a title: rounded to 4 decimals (`r = sqrt(10)` reads 3.1623).
pub fn short(v: f64) -> String {
    format!("{}", (v * 1e4).round() / 1e4)
}

fn law_label(base: &MapBase) -> String {
    match base.family {
        LawFamily::Coulomb => "Coulomb".into(),
        LawFamily::Cubic { v_m, mu_m } => match mu_m {
            MuM::Ratio(r) => format!("cubic, v_m = {v_m} m/s, μ_m = μ₀/{r}"),
            MuM::Fixed(m) => format!("cubic, v_m = {v_m} m/s, μ_m = {m}"),
        },
    }
}
