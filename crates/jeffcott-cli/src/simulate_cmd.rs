//! `jeffcott simulate`: one simulation, its trajectory, summary and pictures.

use crate::cli::Failure;
use crate::out_dir::prepare_plain;
use crate::output::{csv_bytes, write_atomic};
use crate::params_args::{read_config, ParamArgs, ParamConfig};
use crate::plot::{self, save_figure, Circle, Figure, Panel, Series};
use clap::{Args, ValueEnum};
use jeffcott::options::SimulateOptions;
use jeffcott::records::{trajectory_names, trajectory_row, SimulationSummary};
use jeffcott::simulate::{simulate, MethodChoice, ModelKind, Simulation, SimulationSpec};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Model names on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelArg {
    /// The full 6-state model with a compliant stator.
    Full,
    /// The 4-state rigid-contact model.
    Rigid,
}

/// Integrator names on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MethodArg {
    /// For stiff regularised friction the BDF on the full model, Rodas5P on the rigid
    /// model; DOP853 otherwise (exact friction included).
    Auto,
    /// Explicit DOP853.
    Dop853,
    /// Stiff Rosenbrock (Rodas5P).
    Rodas,
    /// Stiff implicit Runge-Kutta (Radau IIA, order 5).
    Radau5,
    /// Stiff variable-order BDF/NDF (orders 1-5, as ode15s).
    Bdf,
    /// Taylor series per mode segment: simulate and basins, rigid model, exact friction
    /// (simulate: of order --taylor-order)
    Taylor,
}

impl MethodArg {
    /// The library's value.
    pub fn choice(self) -> MethodChoice {
        match self {
            MethodArg::Auto => MethodChoice::Auto,
            MethodArg::Dop853 => MethodChoice::Dop853,
            MethodArg::Rodas => MethodChoice::Rodas,
            MethodArg::Radau5 => MethodChoice::Radau5,
            MethodArg::Bdf => MethodChoice::Bdf,
            MethodArg::Taylor => MethodChoice::Taylor,
        }
    }
}

/// `--taylor-order`: a whole number in the Taylor method's range (the error, which clap
/// prints after the option's name, says the range, also for a negative value).
fn taylor_order(v: &str) -> Result<usize, String> {
    use jeffcott::ode::taylor::{MAX_ORDER, MIN_ORDER};
    v.trim()
        .parse::<usize>()
        .ok()
        .filter(|p| (MIN_ORDER..=MAX_ORDER).contains(p))
        .ok_or_else(|| format!("must be a whole number in {MIN_ORDER}..={MAX_ORDER}"))
}

/// Options of `jeffcott simulate`.
#[derive(Args, Clone, Debug)]
#[command(allow_negative_numbers = true)]
pub struct SimulateArgs {
    /// TOML config file with any of these settings (options override it)
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Model [default full]
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// Initial state, comma separated: full x,y,theta,x',y',theta'; rigid gamma,theta,gamma',theta'
    /// [default full 1.001,0,0,0,-20,0; rigid 0,0,-6.6,0]
    #[arg(long, allow_hyphen_values = true, value_delimiter = ',')]
    pub state: Option<Vec<f64>>,
    /// End time tau_end [default 200]
    #[arg(long = "t-end")]
    pub t_end: Option<f64>,
    /// Time discarded before output and statistics [default t_end/2]
    #[arg(long)]
    pub transient: Option<f64>,
    /// Output interval of trajectory.csv [default 0.005]
    #[arg(long)]
    pub dt: Option<f64>,
    /// Relative tolerance [default 1e-8]
    #[arg(long)]
    pub rtol: Option<f64>,
    /// Absolute tolerance [default 1e-10]
    #[arg(long)]
    pub atol: Option<f64>,
    /// Integrator [default auto]
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// |v_rel| below which contact counts as stick [default 1e-4]
    #[arg(long = "stick-tol")]
    pub stick_tol: Option<f64>,
    /// Order of --method taylor, 2 to 40 [default 24]
    #[arg(long = "taylor-order", value_parser = taylor_order)]
    pub taylor_order: Option<usize>,
    /// Output directory
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary JSON to stdout
    #[arg(long)]
    pub json: bool,
    /// Skip the pictures
    #[arg(long = "no-plots")]
    pub no_plots: bool,
    /// Write over an existing, non-empty output directory (its simulate outputs are replaced)
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub params: ParamArgs,
}

/// The config file of `simulate`: parameter keys plus these.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SimulateConfig {
    model: Option<ModelArg>,
    state: Option<Vec<f64>>,
    t_end: Option<f64>,
    transient: Option<f64>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: Option<MethodArg>,
    stick_tol: Option<f64>,
    taylor_order: Option<usize>,
    #[serde(flatten)]
    params: ParamConfig,
}

/// Build the simulation from options and config (merged and validated by the library's
/// [`SimulateOptions::spec`], which the Python package calls too).
pub fn spec_from_args(a: &SimulateArgs) -> Result<SimulationSpec, String> {
    let cfg: SimulateConfig = match &a.config {
        Some(path) => read_config(path)?,
        None => SimulateConfig::default(),
    };
    let model = |m: ModelArg| match m {
        ModelArg::Full => ModelKind::Full,
        ModelArg::Rigid => ModelKind::Rigid,
    };
    SimulateOptions {
        model: a.model.or(cfg.model).map(model),
        state: a.state.clone().or(cfg.state),
        t_end: a.t_end.or(cfg.t_end),
        transient: a.transient.or(cfg.transient),
        dt: a.dt.or(cfg.dt),
        rtol: a.rtol.or(cfg.rtol),
        atol: a.atol.or(cfg.atol),
        method: a.method.or(cfg.method).map(MethodArg::choice),
        stick_tol: a.stick_tol.or(cfg.stick_tol),
        taylor_order: a.taylor_order.or(cfg.taylor_order),
        params: a.params.options().over(&cfg.params.options()),
    }
    .spec()
}

/// The summary object written to summary.json (the library's [`SimulationSummary`]).
pub fn summary_json(spec: &SimulationSpec, sim: &Simulation, wall: f64) -> serde_json::Value {
    serde_json::to_value(SimulationSummary::new(spec, sim, wall)).expect("a summary record")
}

fn unwrap_angles(a: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for v in a {
        match out.last() {
            None => out.push(v),
            Some(&prev) => {
                let d = (v - prev + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                out.push(prev + d);
            }
        }
    }
    out
}

/// Write trajectory.csv (the library's [`trajectory_names`] and [`trajectory_row`]).
fn write_trajectory(spec: &SimulationSpec, sim: &Simulation, dir: &Path) -> Result<(), String> {
    let bytes = csv_bytes(
        trajectory_names(spec.model),
        (0..sim.t.len()).map(|k| trajectory_row(spec.model, sim, k)),
    )?;
    write_atomic(&dir.join("trajectory.csv"), &bytes)
}

/// The time axis of the pictures.
const TAU_LABEL: &str = "τ = ω_b t (non-dimensional)";

fn write_plots(spec: &SimulationSpec, sim: &Simulation, dir: &Path) -> Result<(), String> {
    let (x, y, gamma): (Vec<f64>, Vec<f64>, Vec<f64>) = match spec.model {
        ModelKind::Full => (
            sim.states.iter().map(|s| s[0]).collect(),
            sim.states.iter().map(|s| s[1]).collect(),
            unwrap_angles(sim.states.iter().map(|s| s[1].atan2(s[0]))),
        ),
        ModelKind::Rigid => (
            sim.states.iter().map(|s| s[0].cos()).collect(),
            sim.states.iter().map(|s| s[0].sin()).collect(),
            sim.states.iter().map(|s| s[0]).collect(),
        ),
    };
    let p = &spec.params;
    let title = format!(
        "{} model, {}, μ₀ = {}, Ω = {}: {}",
        match spec.model {
            ModelKind::Full => "full",
            ModelKind::Rigid => "rigid-contact",
        },
        match p.friction.law {
            jeffcott::FrictionLaw::Coulomb { .. } => "Coulomb",
            _ => "cubic",
        },
        p.mu_o(),
        p.omega,
        sim.motion.name()
    );
    let t = &sim.t;
    let mut orbit = Panel::new(
        "Rotor centre in the stator",
        "x / δ (non-dimensional)",
        "y / δ (non-dimensional)",
    );
    orbit.equal_aspect = true;
    orbit
        .series
        .push(Series::line("orbit", x.clone(), y.clone()));
    orbit
        .circles
        .push(Circle::dashed(0.0, 0.0, 1.0, "clearance ρ = 1"));
    // x and y over the whole run in panels of their own (on one set of axes the second
    // hides the first), and both over the last whirl periods, where they can be told apart.
    let (blue, vermillion) = (plot::PALETTE[0], plot::PALETTE[1]);
    let mut disp_x = Panel::new("x over the run", TAU_LABEL, "x / δ (non-dimensional)");
    disp_x
        .series
        .push(Series::line("", t.clone(), x.clone()).color(blue));
    let mut disp_y = Panel::new("y over the run", TAU_LABEL, "y / δ (non-dimensional)");
    disp_y
        .series
        .push(Series::line("", t.clone(), y.clone()).color(vermillion));
    // A detail of about the last five whirl periods, where the waveform is visible.
    let whirl = sim
        .statistics
        .mean_gamma_dot
        .abs()
        .max(spec.params.omega)
        .max(1e-3);
    let t_from = sim.t_final - 5.0 * std::f64::consts::TAU / whirl;
    let k0 = t.partition_point(|&v| v < t_from);
    let mut detail = Panel::new(
        "Detail: the end of the run",
        TAU_LABEL,
        "x / δ, y / δ (non-dimensional)",
    );
    detail.legend_outside = true;
    detail
        .series
        .push(Series::line("x", t[k0..].to_vec(), x[k0..].to_vec()).color(blue));
    detail
        .series
        .push(Series::dashed("y", t[k0..].to_vec(), y[k0..].to_vec()).color(vermillion));
    let mut angle = Panel::new("Polar angle (unwrapped)", TAU_LABEL, "γ (rad)");
    angle.series.push(Series::line("γ", t.clone(), gamma));
    let err = |e: plot::PlotError| e.to_string();
    for (stem, panels, size) in [
        ("orbit", vec![orbit], (900, 900)),
        ("displacements", vec![disp_x, disp_y, detail], (1200, 1300)),
        ("gamma", vec![angle], (1200, 600)),
    ] {
        let layout = (panels.len(), 1);
        let fig = Figure {
            title: title.clone(),
            panels,
            layout,
            size,
        };
        save_figure(&fig, &dir.join(stem)).map_err(err)?;
    }
    Ok(())
}

/// Run the subcommand.
pub fn run(a: &SimulateArgs) -> Result<(), Failure> {
    let spec = spec_from_args(a)?;
    if let Some(dir) = &a.out {
        let files = ["trajectory.csv", "summary.json"];
        prepare_plain(dir, a.force, &files, &["orbit", "displacements", "gamma"])?;
    }
    let start = Instant::now();
    // A solver that fails is a failed result (exit status 1), not bad input.
    let sim = simulate(&spec).map_err(|e| Failure::result(format!("simulate: {e}")))?;
    let wall = start.elapsed().as_secs_f64();
    let summary = summary_json(&spec, &sim, wall);
    if let Some(dir) = &a.out {
        write_trajectory(&spec, &sim, dir)?;
        let text = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
        write_atomic(&dir.join("summary.json"), text.as_bytes())?;
        if !a.no_plots {
            write_plots(&spec, &sim, dir)?;
        }
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?
        );
    } else {
        let s = &sim.statistics;
        eprintln!(
            "motion {} (contact fraction {:.4}, whirl ratio {}, stick fraction {:.4}); {} steps, {} rejected, {} rhs evaluations, {:.3} s{}",
            sim.motion.name(),
            s.contact_fraction,
            s.whirl_ratio.map(|w| format!("{w:.4}")).unwrap_or("n/a".into()),
            s.stick_fraction,
            sim.solver.steps,
            sim.solver.rejected,
            sim.solver.rhs_evals,
            wall,
            a.out
                .as_ref()
                .map_or(String::new(), |d| format!(" -> {}", d.display()))
        );
    }
    Ok(())
}
