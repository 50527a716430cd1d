//! `jeffcott map KIND`: steady-state maps over an (Omega, mu_o) grid (Figs. 3, 5, 6, 8):
//! `map.csv` (one row per cell), `curves.csv` (boundary curves), `map.json` (summary),
//! `map.png` / `map.svg`.
//!
//! The options become a [`MapSpec`] (validated, [`prepare`]) and the library's
//! [`MapRequest`]; the cells ([`jeffcott::map::MapCell`]) run through the sweep engine
//! ([`crate::sweep::run_streamed`]: checkpoint, `--resume`, `--shard`, failure rows), which
//! passes them on in cell order to `map.csv` as they complete; only their digest is kept
//! for the other outputs ([`crate::map_outputs`]). The spec, as JSON, is the sweep's
//! recorded parameters, so `jeffcott merge` rebuilds the outputs from it.

use crate::grid_args::GridParamArgs;
use crate::map_outputs::{MapStream, Provenance};
use crate::map_rows::{columns, parse_row, row};
use crate::params_args::{build_params, read_config, ParamConfig};
use crate::sweep::{self, OutMode, Shard, Streamed, Sweep, SweepCells};
use clap::{Args, ValueEnum};
use jeffcott::map::{MapCell, MapRequest};
use jeffcott::maps::backward_whirl::BarthaMass;
use jeffcott::maps::torsion::TorsionOptions;
use jeffcott::maps::torsion_continuation::LcMethod;
use jeffcott::maps::{Grid, GridAxis, MapBase};
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// The kinds of map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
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
    /// The name on the command line and in files.
    pub fn name(&self) -> &'static str {
        match self {
            MapKind::ForwardWhirl => "forward-whirl",
            MapKind::ForwardWhirlTorsion => "forward-whirl-torsion",
            MapKind::BackwardWhirlBound => "backward-whirl-bound",
            MapKind::BackwardWhirl => "backward-whirl",
        }
    }

    /// The library's kind.
    pub fn lib(self) -> jeffcott::map::MapKind {
        match self {
            MapKind::ForwardWhirl => jeffcott::map::MapKind::ForwardWhirl,
            MapKind::ForwardWhirlTorsion => jeffcott::map::MapKind::ForwardWhirlTorsion,
            MapKind::BackwardWhirlBound => jeffcott::map::MapKind::BackwardWhirlBound,
            MapKind::BackwardWhirl => jeffcott::map::MapKind::BackwardWhirl,
        }
    }
}

/// `--lc-method` on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LcMethodArg {
    /// From continued branches where rigorous, simulated elsewhere.
    Continuation,
    /// A transient from the perturbed equilibrium in every Hopf-unstable cell.
    Simulate,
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
#[command(
    allow_negative_numbers = true,
    mut_arg("section", |a| a.help(format!("backward-whirl: {}", crate::dynamics_args::BACKWARD_SECTION_HELP))),
    mut_arg("method", |a| a.help(format!("backward-whirl: {}", crate::dynamics_args::BACKWARD_METHOD_HELP)))
)]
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
    /// forward-whirl-torsion: how Hopf-unstable cells are decided: `continuation` (from
    /// continued cycle branches per mu_o row where that is rigorous, simulated elsewhere;
    /// docs/maps.md) or `simulate` (a transient in every cell) [default continuation]
    #[arg(long = "lc-method", value_enum)]
    pub lc_method: Option<LcMethodArg>,
    /// Limit-cycle decision: perturbation of gamma and theta [default 1e-4]
    #[arg(long = "lc-perturbation")]
    pub lc_perturbation: Option<f64>,
    /// Limit-cycle decision: time cap in units of 1/Re(lambda) [default ln(1/perturbation)+40]
    #[arg(long = "lc-growth-lengths")]
    pub lc_growth_lengths: Option<f64>,
    /// Limit-cycle decision: largest time cap [default 2e4]
    #[arg(long = "lc-t-max")]
    pub lc_t_max: Option<f64>,
    /// Limit-cycle decision: relative tolerance of the integration [default 1e-9]
    /// (absolute: 1e-3 of it)
    #[arg(long = "lc-rtol")]
    pub lc_rtol: Option<f64>,
    /// Limit-cycle decision: integrate the linear growth from the perturbed equilibrium
    /// instead of taking it in closed form on the equilibrium's unstable manifold
    /// (docs/maps.md, "The growth in closed form")
    #[arg(long = "lc-literal-start")]
    pub lc_literal_start: bool,
    /// backward-whirl-bound: the mass in Eq. (28) used for `region` [default rotor]
    #[arg(long = "bartha-mass", value_enum)]
    pub bartha_mass: Option<BarthaMassArg>,
    /// backward-whirl-bound: mass ratio M/(M+m) (Table 1: 0.9)
    #[arg(long = "mass-ratio", default_value_t = 0.9)]
    pub mass_ratio: f64,
    /// forward-whirl-torsion: step limit per chunk of the limit-cycle integration
    /// [default 2000000]; a cell that reaches it is an `error` row
    #[arg(long = "max-steps", value_parser = crate::dynamics_args::whole_at_least::<u64>(1))]
    pub max_steps: Option<u64>,
    /// Skip the pictures (does not change map.csv)
    #[arg(long = "no-plots")]
    pub no_plots: bool,
    /// Compute only shard K of N: the cells with index % N == K - 1; writes
    /// map.shard.csv for `jeffcott merge`
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// backward-whirl: after the cells, continue the period-doubling cascade along every row
    /// whose cells show doubling (period > 1 or unconverged) and mark the cells where two
    /// stable cycles coexist (coexistence.csv, outlined in the map; seconds per such row;
    /// exact friction, not with --shard)
    #[arg(long)]
    pub coexistence: bool,
    /// Continue the interrupted sweep in --out (same command and parameters)
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Overwrite an existing output directory
    #[arg(long)]
    pub force: bool,
    /// backward-whirl: |v_rel| below which contact counts as stick [default 1e-4]
    #[arg(long = "stick-tol")]
    pub stick_tol: Option<f64>,
    #[command(flatten)]
    pub steady: crate::dynamics_args::SteadyArgs,
    #[command(flatten)]
    pub grid: GridParamArgs,
}

/// The grid of a kind when `--omega` or `--mu-o` is not given: `(omega, mu_o)`.
pub fn default_grid(kind: MapKind) -> (&'static str, &'static str) {
    match kind {
        MapKind::ForwardWhirl => ("0.5:4:351", "0:1:201"),
        MapKind::ForwardWhirlTorsion => ("0.5:4:141", "0:1:101"),
        MapKind::BackwardWhirlBound => ("0:1:201", "0.005:1:200"),
        MapKind::BackwardWhirl => ("0.1:10:100:log", "0.01:0.3:30"),
    }
}

/// Parse the grid options, naming the option in errors.
pub fn parse_grid(a: &MapArgs) -> Result<Grid, String> {
    let (dw, dm) = default_grid(a.kind);
    let axis = |opt: &Option<String>, def: &str, name: &str| {
        GridAxis::parse(opt.as_deref().unwrap_or(def)).map_err(|e| format!("invalid --{name}: {e}"))
    };
    Grid::new(
        axis(&a.grid.omega, dw, "omega")?,
        axis(&a.grid.mu_o, dm, "mu-o")?,
    )
    .map_err(|e| format!("invalid grid --omega x --mu-o: {e}"))
}

/// Everything that determines a map's rows: recorded as the sweep's parameters.
/// Options that do not apply to the kind are left at their defaults (`torsion` is `None`
/// except for forward-whirl-torsion; `bartha_mass`, `mass_ratio` matter for
/// backward-whirl-bound only), so they cannot make two runs differ.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapSpec {
    /// The kind.
    pub kind: MapKind,
    /// Fixed parameters and friction family.
    pub base: MapBase,
    /// The grid.
    pub grid: Grid,
    /// Options of forward-whirl-torsion.
    pub torsion: Option<TorsionOptions>,
    /// The mass of Eq. (28).
    pub bartha_mass: BarthaMass,
    /// M/(M+m).
    pub mass_ratio: f64,
    /// Options of backward-whirl (`None` for the other kinds).
    #[serde(default)]
    pub backward: Option<BackwardSpec>,
}

/// The options of `map backward-whirl` that determine its rows: the steady-state options
/// as given and `--stick-tol` (resolved by [`BackwardSpec::settings`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BackwardSpec {
    /// Steady-state detection options.
    pub steady: crate::dynamics_args::SteadyArgs,
    /// `--stick-tol`.
    pub stick_tol: Option<f64>,
}

impl MapSpec {
    /// The library's request for these cells ([`jeffcott::map::MapRequest`]).
    pub fn request(&self) -> Result<MapRequest, String> {
        let mut req = MapRequest::on_grid(self.kind.lib(), self.base, &self.grid);
        req.torsion = self.torsion.unwrap_or_default();
        req.bartha_mass = self.bartha_mass;
        req.mass_ratio = self.mass_ratio;
        if let Some(b) = &self.backward {
            req.backward = b.settings(&self.base)?;
        }
        Ok(req)
    }
}

impl BackwardSpec {
    /// The library's settings for the friction of `base` (with exact friction they record
    /// what runs: DOP853 on the drive-phase section).
    pub fn settings(
        &self,
        base: &MapBase,
    ) -> Result<jeffcott::dynamics::backward::BackwardSettings, String> {
        let exact = base.params.friction.sign == jeffcott::SignModel::Exact;
        crate::cycle_cmd::backward_settings(&self.steady, self.stick_tol, None, exact)
    }
}

/// Parse and validate every option (no files touched): the spec, and the shard if any.
pub fn prepare(a: &MapArgs) -> Result<(MapSpec, Option<Shard>), String> {
    let grid = parse_grid(a)?;
    let shard = a.shard.as_deref().map(Shard::parse).transpose()?;
    if a.coexistence && shard.is_some() {
        return Err("--coexistence needs the whole map: not with --shard".into());
    }
    let cfg: ParamConfig = match &a.config {
        Some(path) => read_config(path)?,
        None => ParamConfig::default(),
    };
    for (key, given) in [("omega", cfg.omega.is_some()), ("mu_o", cfg.mu_o.is_some())] {
        if given {
            return Err(format!(
                "config file: '{key}' is a grid axis in a map; give it as --{} A:B:N",
                key.replace('_', "-")
            ));
        }
    }
    let mut pa = a.grid.params.clone();
    // The grid replaces the scalar options; give build_params values that validate.
    pa.omega = Some(grid.omega.start);
    pa.mu_o = Some(grid.mu_o.stop.max(grid.mu_o.start));
    let params = build_params(&pa, Some(&cfg))?;
    // mu_m given explicitly: the same in every cell; otherwise mu_o/1.5 (the library's rule).
    let base = jeffcott::map::map_base(params, a.grid.params.mu_m.or(cfg.mu_m));
    if a.kind != MapKind::BackwardWhirlBound {
        base.validate(&grid).map_err(|e| e.to_string())?;
    }
    if !(a.mass_ratio > 0.0 && a.mass_ratio <= 1.0) {
        return Err(format!(
            "invalid --mass-ratio {}: must be in (0, 1] (M/(M+m))",
            a.mass_ratio
        ));
    }
    // The limit-cycle options, checked by the library (the Python package's too).
    let opt = jeffcott::map::LcOptions {
        no_limit_cycles: a.no_limit_cycles,
        no_compliant: a.no_compliant,
        method: a.lc_method.map(|m| match m {
            LcMethodArg::Simulate => LcMethod::Simulate,
            LcMethodArg::Continuation => LcMethod::Continuation,
        }),
        perturbation: a.lc_perturbation,
        growth_lengths: a.lc_growth_lengths,
        t_max: a.lc_t_max,
        rtol: a.lc_rtol,
        max_steps: a.max_steps,
        literal_start: a.lc_literal_start,
    }
    .torsion()?;
    if a.coexistence {
        jeffcott::map::backward_coexistence::check_applies(
            a.kind.lib(),
            base.params.friction.sign,
        )?;
    }
    let backward = a.kind == MapKind::BackwardWhirlBound;
    let whirl = a.kind == MapKind::BackwardWhirl;
    let backward_spec = if whirl {
        // Each cell integrates the friction law of the parameters: exact set-valued friction
        // (event-driven stick-slip, the default) or the regularised law; the recorded
        // parameters say which.
        let b = BackwardSpec {
            steady: a.steady.clone(),
            stick_tol: a.stick_tol,
        };
        b.settings(&base)?;
        Some(b)
    } else {
        None
    };
    let spec = MapSpec {
        kind: a.kind,
        base,
        grid,
        torsion: (a.kind == MapKind::ForwardWhirlTorsion).then_some(opt),
        bartha_mass: match a.bartha_mass {
            Some(BarthaMassArg::Total) if backward => BarthaMass::Total,
            _ => BarthaMass::Rotor,
        },
        mass_ratio: if backward || whirl { a.mass_ratio } else { 0.9 },
        backward: backward_spec,
    };
    Ok((spec, shard))
}

/// The sweep of a map (name `map`).
pub fn map_sweep<'a>(
    spec: &MapSpec,
    shard: Option<Shard>,
    out: &'a std::path::Path,
    mode: OutMode,
) -> Result<Sweep<'a>, String> {
    Ok(Sweep {
        name: "map",
        columns: columns(spec.kind).iter().map(|c| c.to_string()).collect(),
        n_cells: spec.grid.len(),
        parameters: serde_json::to_value(spec).map_err(|e| e.to_string())?,
        shard,
        out,
        mode,
    })
}

/// A map's cells for the sweep engine: typed rows ([`MapCell`]), written and read back
/// as text by [`crate::map_rows`].
pub struct MapCells<'a> {
    /// The spec (its kind).
    pub spec: &'a MapSpec,
    /// The library's request.
    pub req: MapRequest,
}

impl SweepCells for MapCells<'_> {
    type Row = MapCell;

    fn compute(&self, k: usize) -> MapCell {
        self.req.cell(k)
    }

    fn fields(&self, c: &MapCell) -> Vec<String> {
        row(self.spec.kind, c)
    }

    fn parse(&self, _: usize, fields: &[String]) -> Result<MapCell, String> {
        parse_row(self.spec.kind, fields)
    }
}

/// Run `jeffcott map`.
pub fn run(a: &MapArgs) -> Result<(), String> {
    let t0 = Instant::now();
    let (spec, shard) = prepare(a)?;
    let sw = map_sweep(&spec, shard, &a.out, OutMode::from_flags(a.force, a.resume))?;
    let cells = MapCells {
        spec: &spec,
        req: {
            let mut req = spec.request()?;
            // The continuation's row plans and column walks (pure functions of the spec,
            // so resumed and sharded sweeps compute the same plans).
            let tp = Instant::now();
            req.plan_rows();
            if !req.plans.is_empty() {
                eprintln!(
                    "jeffcott map: {} row plans, their column walks and the columns' cycles in {:.2} s",
                    req.plans.len(),
                    tp.elapsed().as_secs_f64()
                );
            }
            req
        },
    };
    // map.csv is written as the rows come (cell order); the stream starts with the first
    // row, once the sweep has prepared the directory.
    let mut stream: Option<MapStream> = None;
    let mut sink = |_: usize, c: &MapCell, fields: &[String]| -> Result<(), String> {
        if stream.is_none() {
            stream = Some(MapStream::create(&spec, &a.out)?);
        }
        stream.as_mut().expect("created").push(c, fields)
    };
    let outcome = sweep::run_streamed(
        &sw,
        &["map.csv", "map.json", "curves.csv"],
        &cells,
        &mut sink,
    )?;
    let out = a.out.display();
    match outcome {
        Streamed::AlreadyComplete => {
            eprintln!("jeffcott map: the sweep in {out} is already complete");
        }
        Streamed::ShardWritten { path, cells } => {
            eprintln!(
                "jeffcott map {}: {cells} cells of shard {} in {:.2} s -> {}",
                spec.kind.name(),
                a.shard.as_deref().unwrap_or(""),
                t0.elapsed().as_secs_f64(),
                path.display()
            );
        }
        Streamed::Done { resumed, computed } => {
            let prov = Provenance {
                sweep: json!({"resumed_cells": resumed, "computed_cells": computed}),
                threads: rayon::current_num_threads(),
                wall_time_s: t0.elapsed().as_secs_f64(),
            };
            let mut stream = stream.take().ok_or("internal: a map without cells")?;
            let failed = stream.digest.failure_count;
            let coexistence = if a.coexistence {
                let tc = Instant::now();
                let rows = jeffcott::map::backward_coexistence::mark_coexistence(
                    &cells.req.base,
                    &cells.req.omega,
                    &cells.req.mu_o,
                    &mut stream.digest,
                );
                eprintln!(
                    "jeffcott map: the cascade along {} rows in {:.2} s",
                    rows.len(),
                    tc.elapsed().as_secs_f64()
                );
                Some(crate::backward_map::write_coexistence(
                    &a.out,
                    &rows,
                    &stream.digest,
                )?)
            } else {
                None
            };
            stream.finish(&spec, &a.out, a.no_plots, &prov, coexistence)?;
            sweep::complete(&a.out, "map")?;
            eprintln!(
                "jeffcott map {}: {} cells ({resumed} from the checkpoint, {failed} failed) in {:.2} s -> {out}",
                spec.kind.name(),
                spec.grid.len(),
                t0.elapsed().as_secs_f64(),
            );
        }
    }
    Ok(())
}
