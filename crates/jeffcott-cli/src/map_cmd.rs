//! `jeffcott map KIND`: steady-state maps over an (Omega, mu_o) grid (Figs. 3, 5, 6, 8):
//! `map.csv` (one row per cell), `curves.csv` (boundary curves), `map.json` (summary),
//! `map.png` / `map.svg`.

use crate::grid_args::GridParamArgs;
use crate::output::{ensure_dir, write_atomic};
use crate::params_args::{build_params, params_json, read_config, ParamConfig};
use crate::plot::{save_region_map, RegionMap, Series};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use jeffcott::maps::backward_whirl::{backward_cell, omega_stick, BackwardCell, BarthaMass};
use jeffcott::maps::boundaries::{fold_points, lift_off_lines, lift_off_on_stable_root};
use jeffcott::maps::synchronous::{sync_cell, SyncCell, SyncRegion};
use jeffcott::maps::torsion::{
    hopf_boundary, stable_compliant, torsion_cell, TorsionCell, TorsionOptions, TorsionRegion,
};
use jeffcott::maps::{sweep, Grid, GridAxis, LawFamily, MapBase, MuM};
use serde_json::json;
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The kinds of map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MapKind {
    /// Forward synchronous whirl without torsion (Fig. 3).
    ForwardWhirl,
    /// Forward whirl with torsion: stability, Hopf, lift-off or limit cycle (Figs. 6, 8).
    ForwardWhirlTorsion,
    /// Bartha's pure-stick backward-whirl bound, Eq. (28) (Fig. 5).
    BackwardWhirlBound,
    /// Backward whirl with torsion by integration to the steady cycle (Fig. 9).
    BackwardWhirl,
}

impl MapKind {
    fn name(&self) -> &'static str {
        match self {
            MapKind::ForwardWhirl => "forward-whirl",
            MapKind::ForwardWhirlTorsion => "forward-whirl-torsion",
            MapKind::BackwardWhirlBound => "backward-whirl-bound",
            MapKind::BackwardWhirl => "backward-whirl",
        }
    }
}

/// Mass convention of Eq. (28) on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BarthaMassArg {
    /// The paper's: omega_n = sqrt(k_b/M), zeta = c_b/(2 sqrt(k_b M)).
    Rotor,
    /// The model's no-imbalance limit, mass M + m: omega_n = omega_b, zeta = zeta_b.
    Total,
}

/// Options of `jeffcott map`.
#[derive(Args, Clone, Debug)]
pub struct MapArgs {
    /// Which map
    #[arg(value_enum)]
    pub kind: MapKind,
    /// TOML config file with parameter keys (options override it)
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output directory
    #[arg(long)]
    pub out: PathBuf,
    /// forward-whirl-torsion: skip the lift-off / limit-cycle decision at Hopf points
    /// (region `hopf`)
    #[arg(long = "no-limit-cycles")]
    pub no_limit_cycles: bool,
    /// forward-whirl-torsion: skip the compliant-stator stability
    #[arg(long = "no-compliant")]
    pub no_compliant: bool,
    /// Limit-cycle decision: perturbation of gamma and theta [default 1e-4]
    #[arg(long = "lc-perturbation")]
    pub lc_perturbation: Option<f64>,
    /// Limit-cycle decision: time cap in units of 1/Re(lambda) [default ln(1/perturbation)+40]
    #[arg(long = "lc-growth-lengths")]
    pub lc_growth_lengths: Option<f64>,
    /// Limit-cycle decision: largest time cap [default 2e4]
    #[arg(long = "lc-t-max")]
    pub lc_t_max: Option<f64>,
    /// backward-whirl-bound: the mass in Eq. (28) used for `region` [default rotor]
    #[arg(long = "bartha-mass", value_enum)]
    pub bartha_mass: Option<BarthaMassArg>,
    /// backward-whirl-bound: mass ratio M/(M+m) (Table 1: 0.9)
    #[arg(long = "mass-ratio", default_value_t = 0.9)]
    pub mass_ratio: f64,
    /// Skip the pictures
    #[arg(long = "no-plots")]
    pub no_plots: bool,
    /// backward-whirl: |v_rel| below which contact counts as stick [default 1e-4]
    #[arg(long = "stick-tol")]
    pub stick_tol: Option<f64>,
    #[command(flatten)]
    pub steady: crate::dynamics_args::SteadyArgs,
    #[command(flatten)]
    pub grid: GridParamArgs,
}

fn default_grid(kind: MapKind) -> (&'static str, &'static str) {
    match kind {
        MapKind::ForwardWhirl => ("0.5:4:351", "0:1:201"),
        MapKind::ForwardWhirlTorsion => ("0.5:4:141", "0:1:101"),
        MapKind::BackwardWhirlBound => ("0:1:201", "0.005:1:200"),
        MapKind::BackwardWhirl => ("0.1:10:100", "0.01:0.3:30"),
    }
}

/// Parse the grid options, naming the option in errors.
pub fn parse_grid(a: &MapArgs) -> Result<Grid, String> {
    let (dw, dm) = default_grid(a.kind);
    let axis = |opt: &Option<String>, def: &str, name: &str| {
        GridAxis::parse(opt.as_deref().unwrap_or(def)).map_err(|e| format!("invalid --{name}: {e}"))
    };
    Ok(Grid {
        omega: axis(&a.grid.omega, dw, "omega")?,
        mu_o: axis(&a.grid.mu_o, dm, "mu-o")?,
    })
}

fn progress(n: usize) -> ProgressBar {
    if std::io::stderr().is_terminal() {
        let pb = ProgressBar::new(n as u64);
        if let Ok(style) =
            ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} cells, {per_sec}, eta {eta}")
        {
            pb.set_style(style.progress_chars("=> "));
        }
        pb
    } else {
        ProgressBar::hidden()
    }
}

fn f(v: f64) -> String {
    format!("{v:e}")
}

fn csv_writer() -> csv::Writer<Vec<u8>> {
    csv::Writer::from_writer(Vec::new())
}

fn finish(w: csv::Writer<Vec<u8>>) -> Result<Vec<u8>, String> {
    w.into_inner().map_err(|e| e.to_string())
}

/// Columns of map.csv for forward-whirl.
pub const SYNC_COLUMNS: &[&str] = &[
    "omega",
    "mu_o",
    "region",
    "mu",
    "arg24",
    "n_roots",
    "gamma_o_0",
    "f_n_0",
    "max_re_0",
    "gamma_o_1",
    "f_n_1",
    "max_re_1",
    "stable_root",
    "gamma_o_stable",
    "f_n_stable",
];

/// Columns of map.csv for forward-whirl-torsion.
pub const TORSION_COLUMNS: &[&str] = &[
    "omega",
    "mu_o",
    "region",
    "mu",
    "arg24",
    "n_roots",
    "primary_root",
    "gamma_o",
    "theta_o",
    "f_n",
    "max_re",
    "leading_im",
    "gamma_o_other",
    "theta_o_other",
    "f_n_other",
    "max_re_other",
    "lc_status",
    "lc_t_end",
    "lc_f_n_min",
    "lc_amplitude",
    "lc_period",
    "stable_compliant",
    "compliant_f_n",
    "compliant_max_re",
    "compliant_leading_im",
];

/// Columns of map.csv for backward-whirl-bound.
pub const BACKWARD_COLUMNS: &[&str] = &[
    "omega",
    "mu_o",
    "region",
    "omega_stick_rotor",
    "omega_stick_total",
    "stick_rotor",
    "stick_total",
];

fn sync_csv(cells: &[SyncCell]) -> Result<Vec<u8>, String> {
    let mut w = csv_writer();
    w.write_record(SYNC_COLUMNS).map_err(|e| e.to_string())?;
    for c in cells {
        let root = |k: usize| c.roots.get(k);
        let mut r = vec![f(c.omega), f(c.mu_o), c.region.name().to_string()];
        r.push(f(c.mu));
        r.push(f(c.arg));
        r.push(c.roots.len().to_string());
        for k in 0..2 {
            let (g, n, m) = root(k).map_or((f64::NAN, f64::NAN, f64::NAN), |r| {
                (r.whirl.gamma_o, r.whirl.f_n, r.max_re)
            });
            r.extend([f(g), f(n), f(m)]);
        }
        r.push(c.stable.map_or("-1".into(), |k| k.to_string()));
        let s = c.stable_root();
        r.push(f(s.map_or(f64::NAN, |r| r.whirl.gamma_o)));
        r.push(f(s.map_or(f64::NAN, |r| r.whirl.f_n)));
        w.write_record(&r).map_err(|e| e.to_string())?;
    }
    finish(w)
}

fn torsion_csv(cells: &[TorsionCell]) -> Result<Vec<u8>, String> {
    let mut w = csv_writer();
    w.write_record(TORSION_COLUMNS).map_err(|e| e.to_string())?;
    let nan = f64::NAN;
    for c in cells {
        let mut r = vec![f(c.omega), f(c.mu_o), c.region.name().to_string()];
        r.push(f(c.mu));
        r.push(f(c.arg));
        r.push(c.roots.len().to_string());
        r.push(c.primary.map_or("-1".into(), |k| k.to_string()));
        let p = c.primary_root();
        let other = c.primary.and_then(|k| c.roots.get(1 - k.min(1)));
        r.push(f(p.map_or(nan, |r| r.whirl.gamma_o)));
        r.push(f(p.map_or(nan, |r| r.whirl.theta_o)));
        r.push(f(p.map_or(nan, |r| r.whirl.f_n)));
        r.push(f(p.map_or(nan, |r| r.eig.max_re())));
        r.push(f(p.map_or(nan, |r| r.eig.leading_im())));
        r.push(f(other.map_or(nan, |r| r.whirl.gamma_o)));
        r.push(f(other.map_or(nan, |r| r.whirl.theta_o)));
        r.push(f(other.map_or(nan, |r| r.whirl.f_n)));
        r.push(f(other.map_or(nan, |r| r.eig.max_re())));
        let status = match (&c.cycle, c.cycle_failed) {
            (_, true) => "error",
            (None, _) => "none",
            (Some(r), _) => match (r.outcome, r.converged) {
                (jeffcott::maps::limit_cycle::CycleOutcome::LiftOff, _) => "lift-off",
                (_, true) => "cycle",
                (_, false) => "cap",
            },
        };
        r.push(status.into());
        let cy = c.cycle.as_ref();
        r.push(f(cy.map_or(nan, |r| r.t_end)));
        r.push(f(cy.map_or(nan, |r| r.f_n_min)));
        r.push(f(cy.map_or(nan, |r| r.amplitude)));
        r.push(cy.map_or(0, |r| r.period).to_string());
        r.push((stable_compliant(c) as u8).to_string());
        let cc = c.compliant.as_ref();
        r.push(f(cc.map_or(nan, |r| r.f_n)));
        r.push(f(cc.map_or(nan, |r| r.max_re)));
        r.push(f(cc.map_or(nan, |r| r.leading_im)));
        w.write_record(&r).map_err(|e| e.to_string())?;
    }
    finish(w)
}

fn backward_csv(cells: &[BackwardCell]) -> Result<Vec<u8>, String> {
    let mut w = csv_writer();
    w.write_record(BACKWARD_COLUMNS)
        .map_err(|e| e.to_string())?;
    for c in cells {
        let region = if c.stick { "stick" } else { "no-stick" };
        w.write_record([
            f(c.omega),
            f(c.mu_o),
            region.into(),
            f(c.omega_stick_rotor),
            f(c.omega_stick_total),
            ((c.omega > c.omega_stick_rotor) as u8).to_string(),
            ((c.omega > c.omega_stick_total) as u8).to_string(),
        ])
        .map_err(|e| e.to_string())?;
    }
    finish(w)
}

/// A boundary curve: name and points `(omega, mu_o)`.
struct Curve {
    name: String,
    pts: Vec<(f64, f64)>,
}

fn curves_csv(curves: &[Curve]) -> Result<Vec<u8>, String> {
    let mut w = csv_writer();
    w.write_record(["curve", "omega", "mu_o"])
        .map_err(|e| e.to_string())?;
    for c in curves {
        for &(x, y) in &c.pts {
            w.write_record([c.name.clone(), f(x), f(y)])
                .map_err(|e| e.to_string())?;
        }
    }
    finish(w)
}

/// The lift-off lines and the fold curve of the forward-whirl maps, with their summary.
fn whirl_curves(base: &MapBase, grid: &Grid) -> (Vec<Curve>, serde_json::Value, Vec<Series>) {
    let p = &base.params;
    let (w0, w1) = (grid.omega.start, grid.omega.stop);
    let (m0, m1) = (grid.mu_o.start, grid.mu_o.stop);
    let mut curves = Vec::new();
    let mut series = Vec::new();
    let mut lines = Vec::new();
    let mus = grid.mu_o.values();
    for l in lift_off_lines(p.zeta_b, p.m_b) {
        let on: Vec<bool> = mus
            .iter()
            .filter_map(|&m| lift_off_on_stable_root(base, l.omega, m))
            .collect();
        let n_stable = on.iter().filter(|b| **b).count();
        let name = if n_stable > 0 {
            "lift-off-stable-root"
        } else {
            "lift-off-saddle-root"
        };
        lines.push(json!({
            "omega": l.omega, "psi": l.psi, "residual": l.residual,
            "on_stable_root_for_mu_o_values": n_stable, "mu_o_values_checked": on.len(),
        }));
        curves.push(Curve {
            name: name.into(),
            pts: vec![(l.omega, m0), (l.omega, m1)],
        });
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
    // The fold, sampled finer than the grid.
    let n = (grid.omega.n * 4).max(801);
    let ax = GridAxis::new(w0, w1, if w1 > w0 { n } else { 1 }).expect("valid axis");
    let mut upper = Vec::new();
    let mut lower = Vec::new();
    let mut max_res = 0.0f64;
    let (mut sx_u, mut sy_u, mut sx_l, mut sy_l) = (vec![], vec![], vec![], vec![]);
    for w in ax.values() {
        let pts = fold_points(base, w);
        let (mut u, mut l) = (f64::NAN, f64::NAN);
        for fp in &pts {
            max_res = max_res.max(fp.residual);
            if fp.sign > 0.0 {
                upper.push((w, fp.mu_o));
                u = fp.mu_o;
            } else {
                lower.push((w, fp.mu_o));
                l = fp.mu_o;
            }
        }
        sx_u.push(w);
        sy_u.push(u);
        sx_l.push(w);
        sy_l.push(l);
    }
    let in_range = |v: &Vec<(f64, f64)>| v.iter().filter(|p| p.1 >= m0 && p.1 <= m1).count();
    let fold_json = json!({
        "samples": n, "points_a_plus_1": upper.len(), "points_a_minus_1": lower.len(),
        "points_in_mu_o_range": in_range(&upper) + in_range(&lower),
        "max_residual_abs_a_minus_sign": max_res,
        "mu_o_at_omega_2": fold_points(base, 2.0).iter().filter(|q| q.sign > 0.0).map(|q| q.mu_o).collect::<Vec<_>>(),
    });
    let clip = |y: Vec<f64>| -> Vec<f64> {
        y.into_iter()
            .map(|v| if v >= m0 && v <= m1 { v } else { f64::NAN })
            .collect()
    };
    series.push(Series::line("fold |A| = 1", sx_u.clone(), clip(sy_u.clone())).color((0, 0, 0)));
    if lower.iter().any(|p| p.1 >= m0 && p.1 <= m1) {
        series.push(Series::line("", sx_l, clip(sy_l)).color((0, 0, 0)));
    }
    // For the cubic law with mu_m = mu_o / ratio: the fold drawn against mu_m.
    let mut as_mu_m = None;
    if let LawFamily::Cubic {
        mu_m: MuM::Ratio(r),
        ..
    } = base.family
    {
        let pts: Vec<(f64, f64)> = upper.iter().map(|&(w, m)| (w, m / r)).collect();
        as_mu_m = Some(r);
        series.push(
            Series::dashed(
                "fold, ordinate mu_m".to_string(),
                sx_u.clone(),
                clip(sy_u.iter().map(|m| m / r).collect()),
            )
            .color((213, 94, 0)),
        );
        curves.push(Curve {
            name: "fold-as-mu-m".into(),
            pts,
        });
        // Coulomb's fold for comparison.
        let coul = MapBase {
            family: LawFamily::Coulomb,
            ..*base
        };
        let cy: Vec<f64> = sx_u
            .iter()
            .map(|&w| {
                fold_points(&coul, w)
                    .iter()
                    .find(|q| q.sign > 0.0)
                    .map_or(f64::NAN, |q| q.mu_o)
            })
            .collect();
        curves.push(Curve {
            name: "fold-coulomb".into(),
            pts: sx_u
                .iter()
                .copied()
                .zip(cy.iter().copied())
                .filter(|p| p.1.is_finite())
                .collect(),
        });
        series.push(Series::dashed("fold, Coulomb law", sx_u, clip(cy)).color((0, 114, 178)));
    }
    curves.push(Curve {
        name: "fold".into(),
        pts: upper,
    });
    curves.push(Curve {
        name: "fold-lower".into(),
        pts: lower,
    });
    let summary = json!({
        "lift_off_lines": lines,
        "fold": fold_json,
        "fold_as_mu_m_ratio": as_mu_m,
    });
    (curves, summary, series)
}

fn counts<'a>(names: impl Iterator<Item = &'a str>) -> BTreeMap<&'a str, u64> {
    let mut m = BTreeMap::new();
    for n in names {
        *m.entry(n).or_default() += 1;
    }
    m
}

fn law_label(base: &MapBase) -> String {
    match base.family {
        LawFamily::Coulomb => "Coulomb".into(),
        LawFamily::Cubic { v_m, mu_m } => match mu_m {
            MuM::Ratio(r) => format!("cubic, v_m = {v_m}, mu_m = mu_o/{r}"),
            MuM::Fixed(m) => format!("cubic, v_m = {v_m}, mu_m = {m}"),
        },
    }
}

/// Run `jeffcott map`.
pub fn run(a: &MapArgs) -> Result<(), String> {
    let t0 = Instant::now();
    let grid = parse_grid(a)?;
    let cfg: ParamConfig = match &a.config {
        Some(path) => read_config(path)?,
        None => ParamConfig::default(),
    };
    let mut pa = a.grid.params.clone();
    // The grid replaces the scalar options; give build_params values that validate.
    pa.omega = Some(grid.omega.start);
    pa.mu_o = Some(grid.mu_o.stop.max(grid.mu_o.start));
    let mut cfg_nogrid = cfg.clone();
    cfg_nogrid.omega = None;
    cfg_nogrid.mu_o = None;
    let params = build_params(&pa, Some(&cfg_nogrid))?;
    let mut base = MapBase::new(params);
    // mu_m given explicitly: the same in every cell; otherwise mu_o/1.5.
    if let LawFamily::Cubic { v_m, .. } = base.family {
        let fixed = a.grid.params.mu_m.or(cfg.mu_m);
        base.family = LawFamily::Cubic {
            v_m,
            mu_m: fixed.map_or(MuM::Ratio(1.5), MuM::Fixed),
        };
    }
    if a.kind != MapKind::BackwardWhirlBound {
        base.validate(&grid).map_err(|e| e.to_string())?;
    }
    if !(a.mass_ratio > 0.0 && a.mass_ratio <= 1.0) {
        return Err(format!(
            "invalid --mass-ratio {}: must be in (0, 1] (M/(M+m))",
            a.mass_ratio
        ));
    }
    ensure_dir(&a.out)?;
    let pb = progress(grid.len());
    pb.set_message(a.kind.name());
    let inc = || pb.inc(1);
    let mut fixed_params = params_json(&base.params);
    if let Some(o) = fixed_params.as_object_mut() {
        // Set cell by cell from the grid.
        o.remove("omega");
        o.remove("mu_o");
        o.remove("mu_m");
    }
    let mut summary = json!({
        "kind": a.kind.name(),
        "parameters": fixed_params,
        "friction_family": base.family,
        "grid": {
            "omega": grid.omega, "mu_o": grid.mu_o, "cells": grid.len(),
            "order": "row-major, omega fastest",
        },
        "threads": rayon::current_num_threads(),
    });
    let obj = summary.as_object_mut().expect("object");
    let mut map = RegionMap {
        x: grid.omega.values(),
        y: grid.mu_o.values(),
        x_label: "Omega".into(),
        y_label: "mu_o".into(),
        size: (1300, 800),
        ..RegionMap::default()
    };
    if a.kind == MapKind::BackwardWhirl {
        // The dynamics frames integrate the regularised law (exact stick-slip not wired in).
        base.params = jeffcott::dynamics::frame::regularised(base.params);
        if let Some(o) = summary.as_object_mut() {
            o.insert("parameters".into(), {
                let mut pj = params_json(&base.params);
                if let Some(m) = pj.as_object_mut() {
                    m.remove("omega");
                    m.remove("mu_o");
                }
                pj
            });
        }
        pb.finish_and_clear();
        let s = crate::cycle_cmd::backward_settings(&a.steady, a.stick_tol, None)?;
        return crate::backward_map::run(
            &grid,
            &base,
            &s,
            a.mass_ratio,
            &a.out,
            a.no_plots,
            summary,
        );
    }
    let curves: Vec<Curve>;
    let csv;
    match a.kind {
        MapKind::BackwardWhirl => unreachable!("handled above"),
        MapKind::ForwardWhirl => {
            let cells = sweep(&grid, |w, m| sync_cell(&base, w, m), inc);
            csv = sync_csv(&cells)?;
            let (c, s, series) = whirl_curves(&base, &grid);
            curves = c;
            obj.insert("curves".into(), s);
            obj.insert(
                "counts".into(),
                json!(counts(cells.iter().map(|c| c.region.name()))),
            );
            map.cells = cells.iter().map(|c| c.region as usize).collect();
            map.regions = SyncRegion::ALL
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
                .collect();
            map.curves = series;
            map.title = format!(
                "Forward synchronous whirl without torsion (Fig. 3), {}",
                law_label(&base)
            );
        }
        MapKind::ForwardWhirlTorsion => {
            let mut opt = TorsionOptions {
                limit_cycles: !a.no_limit_cycles,
                compliant: !a.no_compliant,
                ..TorsionOptions::default()
            };
            if let Some(v) = a.lc_perturbation {
                if !(v > 0.0 && v < 1.0) {
                    return Err(format!("invalid --lc-perturbation {v}: must be in (0, 1)"));
                }
                opt.cycle.perturbation = v;
            }
            if let Some(v) = a.lc_growth_lengths {
                if !(v > 0.0 && v.is_finite()) {
                    return Err(format!("invalid --lc-growth-lengths {v}: must be > 0"));
                }
                opt.cycle.growth_lengths = Some(v);
            }
            if let Some(v) = a.lc_t_max {
                if !(v >= opt.cycle.t_min && v.is_finite()) {
                    return Err(format!(
                        "invalid --lc-t-max {v}: must be >= {}",
                        opt.cycle.t_min
                    ));
                }
                opt.cycle.t_max = v;
            }
            let cells = sweep(&grid, |w, m| torsion_cell(&base, w, m, &opt), inc);
            csv = torsion_csv(&cells)?;
            let (mut c, s, mut series) = whirl_curves(&base, &grid);
            // Hopf boundary by bisection between neighbouring cells of each column.
            let (nx, ny) = (grid.omega.n, grid.mu_o.n);
            let mut hopf = Vec::new();
            for i in 0..nx {
                for j in 0..ny.saturating_sub(1) {
                    let (c0, c1) = (&cells[j * nx + i], &cells[(j + 1) * nx + i]);
                    let re = |c: &TorsionCell| {
                        c.primary_root()
                            .filter(|r| r.whirl.f_n > 0.0)
                            .map(|r| r.eig.max_re())
                    };
                    if let (Some(a0), Some(a1)) = (re(c0), re(c1)) {
                        if (a0 < 0.0) != (a1 < 0.0) {
                            if let Some(m) = hopf_boundary(&base, c0.omega, c0.mu_o, c1.mu_o, 1e-10)
                            {
                                hopf.push((c0.omega, m));
                            }
                        }
                    }
                }
            }
            let mut hx = Vec::new();
            let mut hy = Vec::new();
            for &(x, y) in &hopf {
                hx.push(x);
                hy.push(y);
            }
            series.push(Series::points("Hopf boundary", hx, hy).color((204, 121, 167)));
            c.push(Curve {
                name: "hopf".into(),
                pts: hopf.clone(),
            });
            curves = c;
            let n_cs = cells.iter().filter(|c| stable_compliant(c)).count();
            let n_cc = cells.iter().filter(|c| c.compliant.is_some()).count();
            // Compliant-stator stability as a layer of dots on a coarse lattice.
            let step = |n: usize| (n / 45).max(1);
            let (si, sj) = (step(nx), step(ny));
            let (mut cx, mut cy) = (Vec::new(), Vec::new());
            for j in (0..ny).step_by(sj) {
                for i in (0..nx).step_by(si) {
                    let c = &cells[j * nx + i];
                    if stable_compliant(c) {
                        cx.push(c.omega);
                        cy.push(c.mu_o);
                    }
                }
            }
            if !cx.is_empty() {
                series.push(
                    Series::points(
                        format!("compliant stable, kappa {:e}", base.params.kappa),
                        cx,
                        cy,
                    )
                    .color((0, 0, 0)),
                );
            }
            let mut s = s;
            s.as_object_mut()
                .expect("object")
                .insert("hopf_boundary_points".into(), json!(hopf.len()));
            obj.insert("curves".into(), s);
            obj.insert(
                "counts".into(),
                json!(counts(cells.iter().map(|c| c.region.name()))),
            );
            let lc_status = counts(cells.iter().filter_map(|c| {
                if c.cycle_failed {
                    Some("error")
                } else {
                    c.cycle.map(|r| match (r.outcome, r.converged) {
                        (jeffcott::maps::limit_cycle::CycleOutcome::LiftOff, _) => "lift-off",
                        (_, true) => "cycle",
                        (_, false) => "cap",
                    })
                }
            }));
            obj.insert(
                "limit_cycle".into(),
                json!({
                    "enabled": opt.limit_cycles, "settings": opt.cycle, "status_counts": lc_status,
                }),
            );
            obj.insert("compliant".into(), json!({
                "enabled": opt.compliant, "kappa": base.params.kappa,
                "cells_computed": n_cc, "cells_stable": n_cs,
                "max_re_range": [
                    cells.iter().filter_map(|c| c.compliant.map(|r| r.max_re)).fold(f64::INFINITY, f64::min),
                    cells.iter().filter_map(|c| c.compliant.map(|r| r.max_re)).fold(f64::NEG_INFINITY, f64::max),
                ],
            }));
            map.cells = cells.iter().map(|c| c.region as usize).collect();
            map.regions = TorsionRegion::ALL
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
                .collect();
            map.curves = series;
            map.title = format!(
                "Forward whirl with torsion (Figs. 6, 8), {}, zeta_t = {}",
                law_label(&base),
                base.params.zeta_t
            );
        }
        MapKind::BackwardWhirlBound => {
            let mass = match a.bartha_mass.unwrap_or(BarthaMassArg::Rotor) {
                BarthaMassArg::Rotor => BarthaMass::Rotor,
                BarthaMassArg::Total => BarthaMass::Total,
            };
            let p = base.params;
            let cells = sweep(
                &grid,
                |w, m| backward_cell(p.zeta_b, p.r_over_delta, a.mass_ratio, mass, w, m),
                inc,
            );
            csv = backward_csv(&cells)?;
            let mus = GridAxis::new(
                grid.mu_o.start,
                grid.mu_o.stop,
                if grid.mu_o.n > 1 {
                    grid.mu_o.n.max(400)
                } else {
                    1
                },
            )
            .expect("valid axis")
            .values();
            let curve = |m: BarthaMass| -> Vec<(f64, f64)> {
                mus.iter()
                    .map(|&mu| {
                        (
                            omega_stick(p.zeta_b, p.r_over_delta, a.mass_ratio, m, mu),
                            mu,
                        )
                    })
                    .filter(|q| q.0.is_finite())
                    .collect()
            };
            let (cr, ct) = (curve(BarthaMass::Rotor), curve(BarthaMass::Total));
            let unz = |v: &Vec<(f64, f64)>| -> (Vec<f64>, Vec<f64>) { v.iter().copied().unzip() };
            let (rx, ry) = unz(&cr);
            let (tx, ty) = unz(&ct);
            map.curves = vec![
                Series::line("Eq. (28), mass M (paper)", rx, ry).color((0, 0, 0)),
                Series::dashed("Eq. (28), mass M + m", tx, ty).color((0, 114, 178)),
            ];
            curves = vec![
                Curve {
                    name: "bartha-rotor-mass".into(),
                    pts: cr,
                },
                Curve {
                    name: "bartha-total-mass".into(),
                    pts: ct,
                },
            ];
            let at = |m, mu| omega_stick(p.zeta_b, p.r_over_delta, a.mass_ratio, m, mu);
            obj.insert("curves".into(), json!({
                "region_from": match mass { BarthaMass::Rotor => "rotor", BarthaMass::Total => "total" },
                "mass_ratio": a.mass_ratio,
                "omega_stick_at_mu_o_0_1": {"rotor": at(BarthaMass::Rotor, 0.1), "total": at(BarthaMass::Total, 0.1)},
                "omega_stick_at_mu_o_1": {"rotor": at(BarthaMass::Rotor, 1.0), "total": at(BarthaMass::Total, 1.0)},
                "omega_stick_limit_large_mu_o": {"rotor": 1.0 / (a.mass_ratio.sqrt() * p.r_over_delta), "total": 1.0 / p.r_over_delta},
            }));
            obj.insert(
                "counts".into(),
                json!(counts(cells.iter().map(|c| if c.stick {
                    "stick"
                } else {
                    "no-stick"
                }))),
            );
            map.cells = cells.iter().map(|c| c.stick as usize).collect();
            map.regions = vec![
                ("no-stick".into(), (240, 175, 165)),
                ("stick".into(), (160, 200, 235)),
            ];
            map.title = "Pure-stick backward whirl, Bartha's bound Eq. (28) (Fig. 5)".into();
        }
    }
    pb.finish_and_clear();
    let out = &a.out;
    write_atomic(&out.join("map.csv"), &csv)?;
    write_atomic(&out.join("curves.csv"), &curves_csv(&curves)?)?;
    if !a.no_plots {
        save_region_map(&map, &out.join("map")).map_err(|e| e.to_string())?;
    }
    obj.insert("wall_time_s".into(), json!(t0.elapsed().as_secs_f64()));
    let text = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    write_atomic(&out.join("map.json"), text.as_bytes())?;
    eprintln!(
        "jeffcott map {}: {} cells in {:.2} s -> {}",
        a.kind.name(),
        grid.len(),
        t0.elapsed().as_secs_f64(),
        display(out)
    );
    Ok(())
}

fn display(p: &Path) -> String {
    p.display().to_string()
}
