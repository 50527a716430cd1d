//! `jeffcott map backward-whirl`: the (Omega, mu_o) map of the self-excited backward whirl
//! with torsion (Fig. 9): each cell integrates the rigid model from rolling backward whirl to
//! its steady cycle (`jeffcott::dynamics::backward`) and classifies it. It runs on the sweep
//! engine like the other maps ([`crate::sweep`]: `--shard`, `--resume`, `jeffcott merge`,
//! error rows): the library's [`jeffcott::map::BackwardRow`] is the row of a cell, and [`outputs`] rebuilds
//! the summary and the picture from the rows alone (called by [`crate::map_outputs`]).

use crate::map_cmd::MapSpec;
use crate::plot::{RegionMap, Series};
use jeffcott::dynamics::backward::{friction_mode, BackwardRegion};
use jeffcott::map::{MapCurves, MapDigest};
use jeffcott::maps::backward_whirl::{omega_stick, BarthaMass};
use serde_json::{json, Value};

/// Columns of map.csv for backward-whirl.
pub use jeffcott::map::cells::BACKWARD_COLUMNS as COLUMNS;

/// The regions and their colours, in [`BackwardRegion::ALL`] order without `error`.
pub fn regions() -> Vec<(String, (u8, u8, u8))> {
    BackwardRegion::ALL
        .iter()
        .filter(|r| **r != BackwardRegion::Error)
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
        .collect()
}

/// The summary keys and the picture's title and curves, from the cells' digest and the
/// library's curves ([`jeffcott::map::MapCurves`]: Eq. (28) in both conventions, the
/// lower boundaries of contact and of pure stick per `mu_o` row).
pub fn outputs(
    spec: &MapSpec,
    d: &MapDigest,
    lc: &MapCurves,
    obj: &mut serde_json::Map<String, Value>,
    map: &mut RegionMap,
) -> Result<(), String> {
    let p = spec.base.params;
    let mass_ratio = spec.mass_ratio;
    let (cr, ct) = lc.bartha.clone().unwrap_or_default();
    let contact = lc
        .get("contact-lower-boundary")
        .map_or(&[][..], |c| &c.points[..]);
    // Where Eq. (28) lies relative to the true lower boundary of contact.
    let under: Vec<Value> = contact
        .iter()
        .map(|&(w, mu)| {
            json!({"mu_o": mu, "omega_contact": w,
                   "omega_eq28_rotor": omega_stick(p.zeta_b, p.r_over_delta, mass_ratio, BarthaMass::Rotor, mu)})
        })
        .collect();
    let slowest = d.slowest.map(|s| {
        json!({"omega": s.omega, "mu_o": s.mu_o,
               "steps": s.steps as f64, "returns": s.returns as f64})
    });
    let settings = spec
        .backward
        .as_ref()
        .map(|b| b.settings(&spec.base))
        .transpose()?;
    obj.insert("steady_status".into(), json!(d.steady_status));
    obj.insert("settings".into(), json!(settings));
    obj.insert(
        "curves".into(),
        json!({
            "mass_ratio": mass_ratio,
            "max_mu_o_with_stick_slip": d.max_stick_slip_mu,
            "contact_lower_boundary_vs_eq28": under,
        }),
    );
    obj.insert("slowest_cell".into(), json!(slowest));
    let unz = |v: &Vec<(f64, f64)>| -> (Vec<f64>, Vec<f64>) { v.iter().copied().unzip() };
    let (rx, ry) = unz(&cr);
    let (tx, ty) = unz(&ct);
    map.title = format!(
        "Backward whirl with torsion (Fig. 9)\n{} friction; ζ_t = {}, ζ_b = {}, r = {}",
        friction_mode(&spec.base.params),
        crate::map_outputs::short(spec.base.params.zeta_t),
        crate::map_outputs::short(spec.base.params.zeta_b),
        crate::map_outputs::short(spec.base.params.r)
    );
    // Log Omega: the lift-off and stick-slip structure lies at small Omega (0.1 to ~1);
    // its grid is best log-spaced too (the default, and Fig. 9's: `A:B:N:log`).
    map.x_log = spec.grid.omega.start > 0.0;
    map.curves = vec![
        Series::dashed("Eq. (28), mass M (paper)", rx, ry).color((0, 0, 0)),
        Series::dashed("Eq. (28), mass M + m", tx, ty).color((0, 114, 178)),
    ];
    // `--coexistence`: the cells inside a coexistence interval of their row's cascade.
    if d.coexisting_counts.0 > 0 {
        map.outline = Some(crate::plot::Hatch {
            cells: d.coexisting.clone(),
            label: "two stable cycles coexist (the row's period-doubling cascade)".into(),
            color: (200, 0, 120),
        });
    }
    Ok(())
}

/// `--coexistence`: write `coexistence.csv` (`mu_o`, `from`, `to`, `turns`: one row per
/// interval of a continued row, `turns` `;`-separated) and return map.json's
/// `coexistence` (`rows_continued`, `cells_marked`, `cells_unmarked` of the continued
/// rows, and per continued row its `range`, `branches`, `intervals` and `failures`).
pub fn write_coexistence(
    out: &std::path::Path,
    rows: &[jeffcott::map::backward_coexistence::RowCoexistence],
    d: &MapDigest,
) -> Result<Value, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["mu_o", "from", "to", "turns"])
        .map_err(|e| e.to_string())?;
    for r in rows {
        for x in &r.intervals {
            let turns: Vec<String> = x.turns.iter().map(|t| t.to_string()).collect();
            w.serialize((r.mu_o, x.from, x.to, turns.join(";")))
                .map_err(|e| e.to_string())?;
        }
    }
    crate::output::write_atomic(
        &out.join("coexistence.csv"),
        &w.into_inner().map_err(|e| e.to_string())?,
    )?;
    let per_row: Vec<Value> = rows
        .iter()
        .map(|r| {
            json!({
                "mu_o": r.mu_o, "range": [r.range.0, r.range.1], "branches": r.branches,
                "intervals": r.intervals.iter().map(|x| json!({"from": x.from, "to": x.to, "turns": x.turns})).collect::<Vec<_>>(),
                "failures": r.failures,
            })
        })
        .collect();
    Ok(json!({
        "depth": jeffcott::map::backward_coexistence::ROW_DEPTH,
        "rows_continued": rows.len(),
        "cells_marked": d.coexisting_counts.0,
        "cells_unmarked": d.coexisting_counts.1,
        "rows": per_row,
    }))
}
