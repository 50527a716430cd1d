//! `jeffcott basins`: basins of attraction over a plane of initial states
//! (`jeffcott::dynamics::basins`): `basins.csv` (one row per cell), `basins.json` (counts
//! and fractions per attractor, parameters), `basins.png` / `.svg` (the map, with the
//! attractors drawn where they lie in the plane). Columns and rules: docs/basins.md.
//!
//! The options become a [`BasinSpec`] ([`prepare`]); the cells run through the sweep
//! engine ([`crate::sweep`], in [`run_sweep`] only: checkpoint, `--resume`, `--shard`,
//! failure rows); the outputs are written from the rows alone ([`write_outputs`], also
//! used by `jeffcott merge`).

use crate::map_rows::{num, text};
use crate::output::write_atomic;
use crate::params_args::{build_params, params_json, read_config, ParamArgs, ParamConfig};
use crate::plot::{save_region_map, RegionMap, Series};
use crate::simulate_cmd::{MethodArg, ModelArg};
use crate::sweep::{self, OutMode, Outcome, Shard, Sweep};
use clap::Args;
use jeffcott::dynamics::basins::{
    attractor_trace, basin_request, row_fields, settle_cell, state_names, window_length, Attractor,
    AxisOption, BasinPlane, BasinProblem, BasinTally, PlaneOptions, FIRST_END_COLUMN,
};
use jeffcott::options::BasinOptions;
use jeffcott::simulate::ModelKind;
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of `jeffcott basins`.
#[derive(Args, Clone, Debug)]
#[command(allow_negative_numbers = true)]
pub struct BasinsArgs {
    /// TOML config file with parameter keys (options override it)
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Model [default full]
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// The two state components on the axes, e.g. x,dy (full: x,y,theta,dx,dy,dtheta;
    /// rigid: gamma,theta,dgamma,dtheta)
    #[arg(long)]
    pub plane: String,
    /// The other components' values (the whole state, comma separated)
    /// [default: the model's default start, full 1.001,0,0,0,-20,0; rigid 0,0,-6.6,0]
    #[arg(long, allow_hyphen_values = true, value_delimiter = ',')]
    pub state: Option<Vec<f64>>,
    /// Grid A:B:N of x [default -1.5:1.5:51]
    #[arg(long, allow_hyphen_values = true)]
    pub x: Option<String>,
    /// Grid A:B:N of y [default -1.5:1.5:51]
    #[arg(long, allow_hyphen_values = true)]
    pub y: Option<String>,
    /// Grid A:B:N of theta [default -0.5:0.5:51]
    #[arg(long, allow_hyphen_values = true)]
    pub theta: Option<String>,
    /// Grid A:B:N of x' [default -25:25:51]
    #[arg(long, allow_hyphen_values = true)]
    pub dx: Option<String>,
    /// Grid A:B:N of y' [default -25:25:51]
    #[arg(long, allow_hyphen_values = true)]
    pub dy: Option<String>,
    /// Grid A:B:N of theta' [default -5:5:51]
    #[arg(long, allow_hyphen_values = true)]
    pub dtheta: Option<String>,
    /// Grid A:B:N of gamma (rigid) [default -3.1416:3.1416:51]
    #[arg(long, allow_hyphen_values = true)]
    pub gamma: Option<String>,
    /// Grid A:B:N of gamma' (rigid) [default -30:30:51]
    #[arg(long, allow_hyphen_values = true)]
    pub dgamma: Option<String>,
    /// Time cap of a cell [default 400]
    #[arg(long = "t-max")]
    pub t_max: Option<f64>,
    /// Drive periods per window of the settling rules [default 1]
    #[arg(long = "window-periods", value_parser = crate::dynamics_args::whole_at_least::<usize>(1))]
    pub window_periods: Option<usize>,
    /// Windows whose signatures must agree [default 3]
    #[arg(long, value_parser = crate::dynamics_args::whole_at_least::<usize>(2))]
    pub confirm: Option<usize>,
    /// Relative agreement of window signatures [default 1e-3]
    #[arg(long = "sig-tol")]
    pub sig_tol: Option<f64>,
    /// Stroboscopic fixed-point tolerance [default 1e-6]
    #[arg(long = "strobe-tol")]
    pub strobe_tol: Option<f64>,
    /// Relative tolerance [default 1e-6]
    #[arg(long)]
    pub rtol: Option<f64>,
    /// Absolute tolerance [default 1e-8]
    #[arg(long)]
    pub atol: Option<f64>,
    /// Integrator [default auto]
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Regularised friction: |v_rel| below which contact counts as stick [default 1e-4]
    #[arg(long = "stick-tol")]
    pub stick_tol: Option<f64>,
    /// Step limit of one window [default 5000000]; a cell that reaches it is an error row
    #[arg(long = "max-steps", value_parser = crate::dynamics_args::whole_at_least::<u64>(1))]
    pub max_steps: Option<u64>,
    /// Output directory
    #[arg(long)]
    pub out: PathBuf,
    /// Skip the picture (does not change basins.csv)
    #[arg(long = "no-plots")]
    pub no_plots: bool,
    /// Compute only shard K of N (cells with index % N == K - 1); writes
    /// basins.shard.csv for `jeffcott merge`
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Continue the interrupted sweep in --out (same command and parameters)
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Overwrite an existing output directory
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub params: ParamArgs,
}

/// Everything that determines the rows: the sweep's recorded parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BasinSpec {
    /// Model, parameters, settings.
    pub problem: BasinProblem,
    /// The plane.
    pub plane: BasinPlane,
}

impl BasinSpec {
    /// The names of the plane's two components.
    pub fn axis_names(&self) -> [&'static str; 2] {
        let names = state_names(self.problem.model);
        self.plane.components.map(|i| names[i])
    }
}

/// The grid options in [`jeffcott::dynamics::basins::GRID_OPTIONS`]' order.
fn grid_options(a: &BasinsArgs) -> [Option<AxisOption>; 8] {
    [
        &a.x, &a.y, &a.theta, &a.dx, &a.dy, &a.dtheta, &a.gamma, &a.dgamma,
    ]
    .map(|o| o.clone().map(AxisOption::Text))
}

/// The settings as the library's options ([`BasinOptions`], which validates them).
fn settings(a: &BasinsArgs) -> BasinOptions {
    BasinOptions {
        t_max: a.t_max,
        window_periods: a.window_periods,
        confirm: a.confirm,
        sig_tol: a.sig_tol,
        strobe_tol: a.strobe_tol,
        rtol: a.rtol,
        atol: a.atol,
        stick_tol: a.stick_tol,
        max_steps: a.max_steps,
        method: a.method.map(|m| m.choice()),
    }
}

/// Parse and validate every option (no files touched): the spec, and the shard if any.
/// The plane and the settings are checked by the library ([`basin_request`]), as for
/// Python's `jeffcott.basins`.
pub fn prepare(a: &BasinsArgs) -> Result<(BasinSpec, Option<Shard>), String> {
    let shard = a.shard.as_deref().map(Shard::parse).transpose()?;
    let cfg: ParamConfig = match &a.config {
        Some(path) => read_config(path)?,
        None => ParamConfig::default(),
    };
    let params = build_params(&a.params, Some(&cfg))?;
    let model = match a.model.unwrap_or(ModelArg::Full) {
        ModelArg::Full => ModelKind::Full,
        ModelArg::Rigid => ModelKind::Rigid,
    };
    let plane = PlaneOptions {
        plane: a.plane.clone(),
        state: a.state.clone(),
        grids: grid_options(a),
    };
    let (problem, plane) = basin_request(model, params, &plane, &settings(a))?;
    Ok((BasinSpec { problem, plane }, shard))
}

/// The CSV header of a row (the library's [`jeffcott::dynamics::basins::columns`]).
pub fn columns(spec: &BasinSpec) -> Vec<String> {
    jeffcott::dynamics::basins::columns(&spec.problem, &spec.plane)
}

/// The row of cell `k` (a failure is an error row, through [`error_row`]).
pub fn cell_row(spec: &BasinSpec, k: usize) -> Result<Vec<String>, String> {
    let c = settle_cell(&spec.problem, &spec.plane, k);
    if let Err(m) = &c {
        return Err(m.clone());
    }
    Ok(row_fields(&spec.plane, k, &c).iter().map(text).collect())
}

/// The row of a cell that failed: its coordinates, `error`, the message last.
pub fn error_row(spec: &BasinSpec, k: usize, message: &str) -> Vec<String> {
    row_fields(&spec.plane, k, &Err(message.to_string()))
        .iter()
        .map(text)
        .collect()
}

/// The final files of a basins sweep.
pub const FILES: [&str; 2] = ["basins.csv", "basins.json"];

/// The one place that runs the cells on the sweep engine.
fn run_sweep(
    spec: &BasinSpec,
    shard: Option<Shard>,
    out: &Path,
    mode: OutMode,
) -> Result<Outcome, String> {
    let sw = Sweep {
        name: "basins",
        columns: columns(spec),
        n_cells: spec.plane.len(),
        parameters: serde_json::to_value(spec).map_err(|e| e.to_string())?,
        shard,
        out,
        mode,
    };
    sweep::run(
        &sw,
        &FILES,
        |k| cell_row(spec, k),
        |k, m| error_row(spec, k, m),
    )
}

/// Run `jeffcott basins`.
pub fn run(a: &BasinsArgs) -> Result<(), String> {
    let t0 = Instant::now();
    let (spec, shard) = prepare(a)?;
    let outcome = run_sweep(&spec, shard, &a.out, OutMode::from_flags(a.force, a.resume))?;
    let out = a.out.display();
    match outcome {
        Outcome::AlreadyComplete => {
            eprintln!("jeffcott basins: the sweep in {out} is already complete")
        }
        Outcome::ShardWritten { path, cells } => eprintln!(
            "jeffcott basins: {cells} cells of shard {} in {:.2} s -> {}",
            a.shard.as_deref().unwrap_or(""),
            t0.elapsed().as_secs_f64(),
            path.display()
        ),
        Outcome::Rows {
            rows,
            resumed,
            computed,
        } => {
            let sweep = json!({"resumed_cells": resumed, "computed_cells": computed});
            write_outputs(
                &spec,
                &rows,
                &a.out,
                a.no_plots,
                sweep,
                t0.elapsed().as_secs_f64(),
            )?;
            sweep::complete(&a.out, "basins")?;
            let failed = rows.iter().filter(|r| r[2] == "error").count();
            eprintln!(
                "jeffcott basins: {} cells ({resumed} from the checkpoint, {failed} failed) in {:.2} s -> {out}",
                rows.len(),
                t0.elapsed().as_secs_f64()
            );
        }
    }
    Ok(())
}

/// Region colours, in [`Attractor::ALL`] order, then `error`.
fn regions() -> Vec<(String, (u8, u8, u8))> {
    let mut v: Vec<(String, (u8, u8, u8))> = Attractor::ALL
        .iter()
        .map(|a| (a.name().to_string(), fill(*a)))
        .collect();
    v.push(("error".into(), (0, 0, 0)));
    v
}

fn fill(a: Attractor) -> (u8, u8, u8) {
    match a {
        Attractor::FreeWhirl => (158, 202, 225),
        Attractor::ForwardWhirl => (253, 174, 107),
        Attractor::BackwardWhirl => (239, 120, 120),
        Attractor::Rub => (255, 237, 111),
        Attractor::LiftOff => (189, 189, 189),
        Attractor::Cycle => (161, 217, 155),
        Attractor::Equilibrium => (188, 128, 189),
        Attractor::Unsettled => (255, 255, 255),
    }
}

/// The trace colour of an attractor: its fill, darkened.
fn dark(a: Attractor) -> (u8, u8, u8) {
    let (r, g, b) = fill(a);
    let d = |c: u8| (c as f64 * 0.45) as u8;
    (d(r), d(g), d(b))
}

/// Per attractor: the first cell that reached it and its trace in the plane (one window
/// from the cell's end state, projected on the plane's components).
fn traces(spec: &BasinSpec, rows: &[Vec<String>]) -> Vec<(Attractor, usize, Vec<f64>, Vec<f64>)> {
    let n_state = state_names(spec.problem.model).len();
    let first_end = FIRST_END_COLUMN;
    let mut out = Vec::new();
    for a in Attractor::ALL {
        if matches!(a, Attractor::LiftOff | Attractor::Unsettled) {
            continue;
        }
        let Some(k) = rows.iter().position(|r| r[2] == a.name()) else {
            continue;
        };
        let y: Vec<f64> = rows[k][first_end..first_end + n_state]
            .iter()
            .map(|s| num(s))
            .collect();
        let w = window_length(
            spec.problem.params.omega,
            spec.problem.settings.window_periods,
        );
        let Ok(states) = attractor_trace(&spec.problem, &y, w / 2000.0) else {
            continue;
        };
        let [i, j] = spec.plane.components;
        out.push((
            a,
            k,
            states.iter().map(|s| s[i]).collect(),
            states.iter().map(|s| s[j]).collect(),
        ));
    }
    out
}

/// The components of the start that are not on the axes, `name = value`.
fn others(spec: &BasinSpec) -> String {
    let names = state_names(spec.problem.model);
    (0..names.len())
        .filter(|i| !spec.plane.components.contains(i))
        .map(|i| format!("{} = {}", names[i], spec.plane.base[i]))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Axis label of a component, with its unit.
fn axis_label(name: &str) -> String {
    let what = match name {
        "x" | "y" => format!("{name} (units of the clearance δ)"),
        "theta" | "gamma" => format!("{} (rad)", if name == "theta" { "θ" } else { "γ" }),
        "dx" | "dy" => format!("{}' (units of δ ω_b)", &name[1..]),
        "dtheta" => "θ' (units of ω_b)".to_string(),
        _ => "γ' (units of ω_b)".to_string(),
    };
    what
}

/// Write basins.csv, basins.json and the picture from the rows (a fresh run, a resumed
/// run and a merge of shards write the same files).
pub fn write_outputs(
    spec: &BasinSpec,
    rows: &[Vec<String>],
    out: &Path,
    no_plots: bool,
    sweep: serde_json::Value,
    wall_time_s: f64,
) -> Result<(), String> {
    let header = columns(spec);
    write_atomic(
        &out.join("basins.csv"),
        &sweep::csv_file(&header, rows.iter())?,
    )?;
    let tally = BasinTally::new(rows.iter().map(|r| (r[2].as_str(), num(&r[3]))));
    let traces = if no_plots {
        Vec::new()
    } else {
        traces(spec, rows)
    };
    let [na, nb] = spec.axis_names();
    let failures = &tally.failures;
    let summary = json!({
        "model": match spec.problem.model { ModelKind::Full => "full", ModelKind::Rigid => "rigid" },
        "parameters": params_json(&spec.problem.params),
        "plane": {
            "components": [na, nb],
            "base_state": spec.plane.base,
            na: spec.plane.a, nb: spec.plane.b,
            "cells": spec.plane.len(),
            "order": format!("row-major, {na} fastest"),
        },
        "settings": spec.problem.settings,
        "window_length": window_length(spec.problem.params.omega, spec.problem.settings.window_periods),
        "counts": tally.counts,
        "fractions": tally.fractions,
        "t_settle": tally.t_settle,
        "failures": {"count": failures.len(), "first": failures.iter().take(20).collect::<Vec<_>>()},
        "attractor_cells": traces.iter().map(|(a, k, _, _)| json!({"attractor": a.name(), "cell": k})).collect::<Vec<_>>(),
        "threads": rayon::current_num_threads(),
        "sweep": sweep,
        "wall_time_s": wall_time_s,
    });
    if !no_plots {
        let names = regions();
        let p = &spec.problem.params;
        let map = RegionMap {
            title: format!(
                "Basins of attraction, {} model\nμ₀ = {}, Ω = {}, ζ_t = {}; start with {}",
                if spec.problem.model == ModelKind::Full {
                    "full"
                } else {
                    "rigid-contact"
                },
                p.mu_o(),
                p.omega,
                p.zeta_t,
                others(spec)
            ),
            x_label: axis_label(na),
            y_label: axis_label(nb),
            x: spec.plane.a.values(),
            y: spec.plane.b.values(),
            cells: rows
                .iter()
                .map(|r| {
                    names
                        .iter()
                        .position(|(m, _)| *m == r[2])
                        .unwrap_or(names.len() - 1)
                })
                .collect(),
            regions: names,
            curves: traces
                .into_iter()
                .flat_map(|(a, _, x, y)| {
                    let (px, py) = (vec![x[0]], vec![y[0]]);
                    [
                        Series::line(format!("{}: one window of it, projected", a.name()), x, y)
                            .color(dark(a)),
                        Series::points(format!("{}: at drive phase 0", a.name()), px, py)
                            .color((0, 0, 0)),
                    ]
                })
                .collect(),
            size: (1300, 900),
            ..RegionMap::default()
        };
        save_region_map(&map, &out.join("basins")).map_err(|e| e.to_string())?;
    }
    let text = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    write_atomic(&out.join("basins.json"), text.as_bytes())
}
