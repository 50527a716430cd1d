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
    Ok(())
}
