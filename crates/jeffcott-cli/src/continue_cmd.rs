//! `jeffcott continue`: numerical continuation (the library's `continuation` module).
//!
//! - `continue equilibria`: a branch of forward whirl in `--param omega|mu_o` over
//!   `--range A:B` (from A towards B), rigid model or `--model full`; writes `branch.csv`,
//!   `branch.json` and `branch.png`/`.svg`.
//! - `continue hopf-curve | fold-curve | lift-off-curve`: a curve of special points in
//!   `(Omega, mu_o)` through the special point nearest `--from OMEGA,MU_O`, inside
//!   `--omega A:B` x `--mu-o A:B`; writes `curve.csv`, `curve.json`, `curve.png`/`.svg`.
//!
//! Periodic-orbit subcommands (`cycles`, `pd-curve`, `ns-curve`, `grazing-curve`) slot into
//! [`ContinueCommand`] beside these, sharing [`CommonArgs`], [`parse_range`] and the writers.

use crate::grid_args::BoxParamArgs;
use crate::output::{write_atomic, write_json};
use crate::params_args::{build_params, params_json, read_config, ParamArgs, ParamConfig};
use crate::plot::{save_figure, Figure, Panel, Series};
use crate::simulate_cmd::ModelArg;
use crate::sweep::check_out_dir;
use clap::{Args, Subcommand, ValueEnum};
use jeffcott::continuation::codim2::cycles::CycleCurveKind::{
    Fold, Grazing, NeimarkSacker, PeriodDoubling,
};
use jeffcott::continuation::codim2::{run_curve, Curve, CurveKind, ParamBox};
use jeffcott::continuation::equilibria::{equilibrium_branch, EqBranch, EqModel, EqParam, EqPoint};
use jeffcott::continuation::Settings;
use jeffcott::Params;
use std::path::{Path, PathBuf};

/// Options of `jeffcott continue`.
#[derive(Args, Clone, Debug)]
pub struct ContinueArgs {
    /// What to continue.
    #[command(subcommand)]
    pub what: ContinueCommand,
}

/// The continuation subcommands.
#[derive(Subcommand, Clone, Debug)]
pub enum ContinueCommand {
    /// A branch of forward-whirl equilibria in Omega or mu_o
    Equilibria(EquilibriaArgs),
    /// The Hopf curve of the forward whirl in (Omega, mu_o)
    HopfCurve(CurveArgs),
    /// The fold curve of the forward whirl in (Omega, mu_o)
    FoldCurve(CurveArgs),
    /// The lift-off curve (F_n = 0) of the forward whirl in (Omega, mu_o)
    LiftOffCurve(CurveArgs),
    /// A branch of periodic orbits (rigid model; --model full: the compliant stator's, through grazing) from a Hopf point or a PD point
    Cycles(crate::continue_cycles::CyclesArgs),
    /// The grazing curve of the Hopf-born cycles (rigid model) in (Omega, mu_o)
    GrazingCurve(CurveArgs),
    /// The period-doubling curve of the Hopf-born cycles (rigid model) in (Omega, mu_o)
    PdCurve(CurveArgs),
    /// The Neimark-Sacker curve of the cycles (rigid model, the doubled orbits too) in (Omega, mu_o)
    NsCurve(CurveArgs),
    /// The fold-of-cycles (LPC) curve of the Hopf-born cycles (rigid model) in (Omega, mu_o)
    LpcCurve(CurveArgs),
    /// A branch of backward-whirl cycles (rigid model, exact friction, stick-slip) in Omega or mu_o
    BackwardWhirl(crate::continue_backward::BackwardArgs),
    /// The backward whirl's period-doubling cascade along one parameter (every PD switched at) and where stable cycles coexist
    BackwardWhirlCascade(crate::continue_backward_cascade::CascadeArgs),
    /// Fig. 9's boundaries (stick onset, lift-off) of the backward whirl as curves in (Omega, mu_o)
    BackwardWhirlCurves(crate::continue_backward_curves::CurvesArgs),
}

/// Options every continuation shares.
#[derive(Args, Clone, Debug)]
pub struct CommonArgs {
    /// TOML config file with parameter keys (options override it)
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output directory
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite an existing, non-empty output directory
    #[arg(long)]
    pub force: bool,
    /// Skip the pictures
    #[arg(long = "no-plots")]
    pub no_plots: bool,
    /// First arclength step [default 0.01 for equilibria and their curves, 0.02 for periodic
    /// orbits: cycles, the backward whirl and their curves]
    #[arg(long)]
    pub ds: Option<f64>,
    /// Largest arclength step [default 0.05 for equilibria and their curves, 0.1 for
    /// periodic orbits]
    #[arg(long = "ds-max")]
    pub ds_max: Option<f64>,
    /// Largest number of points per branch [default 2000 for equilibria and their curves,
    /// 400 for periodic orbits, 300 per curve of backward-whirl-curves]
    #[arg(long = "max-points")]
    pub max_points: Option<usize>,
}

impl CommonArgs {
    /// The engine settings, checked.
    pub fn settings(&self) -> Result<Settings, String> {
        self.options().settings()
    }

    /// The options as the library's (checked there, for the Python package too).
    pub fn options(&self) -> jeffcott::options::ContinuationOptions {
        jeffcott::options::ContinuationOptions {
            ds: self.ds,
            ds_max: self.ds_max,
            max_points: self.max_points,
        }
    }
}

/// The continued parameter on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ParamArg {
    /// The drive speed Omega.
    #[value(name = "omega")]
    Omega,
    /// The friction coefficient mu_o.
    #[value(name = "mu_o", alias = "mu-o")]
    MuO,
}

/// Options of `jeffcott continue equilibria`.
#[derive(Args, Clone, Debug)]
#[command(allow_negative_numbers = true)]
pub struct EquilibriaArgs {
    /// The continued parameter
    #[arg(long, value_enum, default_value = "omega")]
    pub param: ParamArg,
    /// A:B, from A towards B
    #[arg(long, allow_hyphen_values = true)]
    pub range: String,
    /// Model [default rigid]
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub params: ParamArgs,
}

/// Options of the curve subcommands.
#[derive(Args, Clone, Debug)]
#[command(allow_negative_numbers = true)]
pub struct CurveArgs {
    /// OMEGA,MU_O near the special point to start from
    #[arg(long, allow_hyphen_values = true)]
    pub from: String,
    /// Model [default rigid]
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    #[command(flatten)]
    pub common: CommonArgs,
    /// Every parameter option of `simulate`, `--omega` and `--mu-o` as the box.
    #[command(flatten)]
    pub params: BoxParamArgs,
}

/// `A:B` with two different finite numbers.
pub fn parse_range(option: &str, text: &str) -> Result<(f64, f64), String> {
    let bad =
        || format!("invalid {option} '{text}': expected A:B with two different finite numbers");
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if !(a.is_finite() && b.is_finite()) || a == b {
        return Err(bad());
    }
    Ok((a, b))
}

/// `X,Y` with two finite numbers.
pub fn parse_pair(option: &str, text: &str) -> Result<(f64, f64), String> {
    let bad = || format!("invalid {option} '{text}': expected OMEGA,MU_O (two finite numbers)");
    let (a, b) = text.split_once(',').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if !(a.is_finite() && b.is_finite()) {
        return Err(bad());
    }
    Ok((a, b))
}

fn model_of(m: Option<ModelArg>) -> EqModel {
    match m.unwrap_or(ModelArg::Rigid) {
        ModelArg::Rigid => EqModel::Rigid,
        ModelArg::Full => EqModel::Full,
    }
}

fn config(path: &Option<PathBuf>) -> Result<ParamConfig, String> {
    match path {
        Some(p) => read_config(p),
        None => Ok(ParamConfig::default()),
    }
}

/// Check the parameters at `(omega, mu_o)`: the error names the parameter and the range.
fn check_at(p: &Params, omega: f64, mu_o: f64, option: &str) -> Result<(), String> {
    jeffcott::options::check_at(p, omega, mu_o, option)
}

/// Run `jeffcott continue ...`.
pub fn run(a: &ContinueArgs) -> Result<(), String> {
    match &a.what {
        ContinueCommand::Equilibria(e) => run_equilibria(e),
        ContinueCommand::HopfCurve(c) => run_curve_cmd(c, CurveKind::Hopf),
        ContinueCommand::FoldCurve(c) => run_curve_cmd(c, CurveKind::Fold),
        ContinueCommand::LiftOffCurve(c) => run_curve_cmd(c, CurveKind::LiftOff),
        ContinueCommand::Cycles(c) => crate::continue_cycles::run(c),
        ContinueCommand::GrazingCurve(c) => crate::continue_cycle_curves::run(c, Grazing),
        ContinueCommand::PdCurve(c) => crate::continue_cycle_curves::run(c, PeriodDoubling),
        ContinueCommand::NsCurve(c) => crate::continue_cycle_curves::run(c, NeimarkSacker),
        ContinueCommand::LpcCurve(c) => crate::continue_cycle_curves::run(c, Fold),
        ContinueCommand::BackwardWhirl(c) => crate::continue_backward::run(c),
        ContinueCommand::BackwardWhirlCascade(c) => crate::continue_backward_cascade::run(c),
        ContinueCommand::BackwardWhirlCurves(c) => crate::continue_backward_curves::run(c),
    }
}

/// Parse and validate without running (for `cli::check`).
pub fn check(a: &ContinueArgs) -> Result<(), String> {
    match &a.what {
        ContinueCommand::Equilibria(e) => prepare_equilibria(e).map(|_| ()),
        ContinueCommand::HopfCurve(c)
        | ContinueCommand::FoldCurve(c)
        | ContinueCommand::LiftOffCurve(c) => prepare_curve(c).map(|_| ()),
        ContinueCommand::Cycles(c) => crate::continue_cycles::check(c),
        ContinueCommand::GrazingCurve(c)
        | ContinueCommand::PdCurve(c)
        | ContinueCommand::NsCurve(c)
        | ContinueCommand::LpcCurve(c) => crate::continue_cycle_curves::prepare(c).map(|_| ()),
        ContinueCommand::BackwardWhirl(c) => crate::continue_backward::check(c),
        ContinueCommand::BackwardWhirlCascade(c) => crate::continue_backward_cascade::check(c),
        ContinueCommand::BackwardWhirlCurves(c) => crate::continue_backward_curves::check(c),
    }
}

struct EqJob {
    params: Params,
    model: EqModel,
    param: EqParam,
    range: (f64, f64),
    settings: Settings,
}

fn prepare_equilibria(a: &EquilibriaArgs) -> Result<EqJob, String> {
    let range = parse_range("--range", &a.range)?;
    let params = build_params(&a.params, Some(&config(&a.common.config)?))?;
    let param = match a.param {
        ParamArg::Omega => EqParam::Omega,
        ParamArg::MuO => EqParam::MuO,
    };
    for v in [range.0, range.1] {
        let (w, m) = match param {
            EqParam::Omega => (v, params.mu_o()),
            EqParam::MuO => (params.omega, v),
        };
        check_at(&params, w, m, "--range")?;
    }
    Ok(EqJob {
        params,
        model: model_of(a.model),
        param,
        range,
        settings: a.common.settings()?,
    })
}

fn run_equilibria(a: &EquilibriaArgs) -> Result<(), String> {
    let job = prepare_equilibria(a)?;
    check_out_dir(&a.common.out, a.common.force)?;
    let b = equilibrium_branch(
        job.params,
        job.model,
        job.param,
        job.range.0,
        job.range.1,
        &job.settings,
    )
    .map_err(|e| format!("continue equilibria: cannot start at {}: {e}", job.range.0))?;
    write_branch(&a.common.out, &b, &job)?;
    if !a.common.no_plots {
        plot_branch(&a.common.out, &b, &job)?;
    }
    print_summary(
        &b.specials
            .iter()
            .map(|s| (s.label.as_str(), s.omega, s.mu_o))
            .collect::<Vec<_>>(),
    );
    Ok(())
}

fn print_summary(specials: &[(&str, f64, f64)]) {
    for (label, w, m) in specials {
        println!("{label:<3} omega = {w:.8}, mu_o = {m:.8}");
    }
}

fn param_name(p: EqParam) -> &'static str {
    match p {
        EqParam::Omega => "omega",
        EqParam::MuO => "mu_o",
    }
}

fn model_name(m: EqModel) -> &'static str {
    match m {
        EqModel::Rigid => "rigid",
        EqModel::Full => "full",
    }
}

fn csv_err(e: csv::Error) -> String {
    e.to_string()
}

fn write_branch(dir: &Path, b: &EqBranch, job: &EqJob) -> Result<(), String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "pt",
        "omega",
        "mu_o",
        "type",
        "stable",
        "n_unstable",
        "gamma_o",
        "theta_o",
        "f_n",
        "max_re",
    ])
    .map_err(csv_err)?;
    for (i, q) in b.points.iter().enumerate() {
        w.write_record([
            i.to_string(),
            format!("{:e}", q.omega),
            format!("{:e}", q.mu_o),
            q.label.clone(),
            q.stable().to_string(),
            q.n_unstable.to_string(),
            format!("{:e}", q.gamma_o),
            format!("{:e}", q.theta_o),
            format!("{:e}", q.f_n),
            format!("{:e}", q.max_re),
        ])
        .map_err(csv_err)?;
    }
    write_atomic(
        &dir.join("branch.csv"),
        &w.into_inner().map_err(|e| e.to_string())?,
    )?;
    let specials: Vec<serde_json::Value> = b
        .specials
        .iter()
        .map(|s| {
            serde_json::json!({
                "type": s.label, "pt": s.index, "omega": s.omega, "mu_o": s.mu_o,
                "frequency": s.hopf.map(|h| h.frequency),
                "first_lyapunov": s.hopf.map(|h| h.l1),
                "criticality": s.criticality, "reason": s.reason, "located": s.located,
                "eigenvalues": b.points[s.index].eig,
            })
        })
        .collect();
    let json = serde_json::json!({
        "kind": "equilibria",
        "model": model_name(job.model),
        "param": param_name(job.param),
        "range": [job.range.0, job.range.1],
        "parameters": params_json(&job.params),
        "settings": b.settings,
        "end": b.end,
        "points": b.points.len(),
        "special_points": specials,
    });
    write_json(&dir.join("branch.json"), &json)
}

const STABLE: (u8, u8, u8) = (31, 119, 180);
/// The special points of every branch kind (equilibria, then cycles) and their colours.
const SPECIAL: [(&str, (u8, u8, u8)); 22] = [
    ("HB", (214, 39, 40)),
    ("SS", (23, 190, 207)),
    ("LP", (44, 160, 44)),
    ("LO", (148, 103, 189)),
    ("GH", (255, 127, 14)),
    ("BT", (140, 86, 75)),
    ("ZH", (227, 119, 194)),
    ("HH", (174, 199, 232)),
    ("CP", (23, 190, 207)),
    ("PD", (214, 39, 40)),
    ("NS", (255, 127, 14)),
    ("LPC", (44, 160, 44)),
    ("GR", (148, 103, 189)),
    ("GS", (188, 189, 34)),
    ("LPPD", (0, 0, 0)),
    ("PDNS", (227, 119, 194)),
    ("LPNS", (188, 189, 34)),
    ("R1", (140, 86, 75)),
    ("R2", (214, 39, 40)),
    ("R3", (44, 160, 44)),
    ("R4", (148, 103, 189)),
    ("EP", (90, 90, 90)),
];

fn special_color(label: &str) -> (u8, u8, u8) {
    SPECIAL
        .iter()
        .find(|s| s.0 == label)
        .map(|s| s.1)
        .unwrap_or((0, 0, 0))
}

/// Runs of equal stability as solid (stable) and dashed (unstable) series, each run
/// sharing its end points with its neighbours so the line is unbroken.
pub(crate) fn stability_runs(x: &[f64], y: &[f64], stable: &[bool]) -> Vec<Series> {
    let mut out = Vec::new();
    let (mut start, mut first_s, mut first_u) = (0, true, true);
    for i in 1..=x.len() {
        if i == x.len() || stable[i] != stable[start] {
            let end = i.min(x.len() - 1);
            let (xs, ys) = (x[start..=end].to_vec(), y[start..=end].to_vec());
            let s = if stable[start] {
                let l = if first_s { "stable" } else { "" };
                first_s = false;
                Series::line(l, xs, ys)
            } else {
                let l = if first_u { "unstable" } else { "" };
                first_u = false;
                Series::dashed(l, xs, ys)
            };
            out.push(s.color(STABLE));
            start = i.min(x.len() - 1);
        }
    }
    out
}

/// One marker series per special-point type, the values listed in the legend (`curve`: as
/// `(Omega, mu_o)` pairs).
pub(crate) fn special_series(points: &[(String, f64, f64, String)], curve: bool) -> Vec<Series> {
    let mut out = Vec::new();
    for (label, _) in SPECIAL {
        let pts: Vec<&(String, f64, f64, String)> =
            points.iter().filter(|p| p.0 == label).collect();
        if pts.is_empty() {
            continue;
        }
        // A legend beside the axes must not squeeze them: more than two points of a kind
        // are counted, their values are in the JSON.
        let text = if pts.len() <= 2 {
            pts.iter()
                .map(|p| p.3.clone())
                .collect::<Vec<_>>()
                .join(", ")
        } else {
            format!("{} points (values in the JSON)", pts.len())
        };
        out.push(
            Series::points(
                format!("{label}{}: {text}", if curve { " at (Ω, μ₀)" } else { "" }),
                pts.iter().map(|p| p.1).collect(),
                pts.iter().map(|p| p.2).collect(),
            )
            .color(special_color(label)),
        );
    }
    out
}

fn title_params(p: &Params) -> String {
    let mode = match p.friction.sign {
        jeffcott::SignModel::Exact => "exact".to_string(),
        jeffcott::SignModel::Regularised { delta_f } => format!("regularised δ_f = {delta_f:e}"),
    };
    let law = match p.friction.law {
        jeffcott::FrictionLaw::Coulomb { .. } => "Coulomb",
        jeffcott::FrictionLaw::Cubic { .. } => "cubic",
    };
    format!(
        "{law} friction ({mode}); ζ_t = {}, ζ_b = {}, r = {:.4}, R/δ = {}",
        p.zeta_t, p.zeta_b, p.r, p.r_over_delta
    )
}

/// A plotted quantity of a branch point: its axis label and how to read it.
type Quantity = (&'static str, fn(&EqPoint) -> f64);

fn plot_branch(dir: &Path, b: &EqBranch, job: &EqJob) -> Result<(), String> {
    let x: Vec<f64> = b
        .points
        .iter()
        .map(|q| {
            if job.param == EqParam::Omega {
                q.omega
            } else {
                q.mu_o
            }
        })
        .collect();
    let stable: Vec<bool> = b.points.iter().map(|q| q.stable()).collect();
    let (xname, fixed) = match job.param {
        EqParam::Omega => ("Ω (non-dimensional)", format!("μ₀ = {}", job.params.mu_o())),
        EqParam::MuO => ("μ₀ (non-dimensional)", format!("Ω = {}", job.params.omega)),
    };
    let mut panels = Vec::new();
    let quantities: [Quantity; 2] = [
        ("normal force F_n (non-dimensional)", |q| q.f_n),
        ("max Re λ (non-dimensional)", |q| q.max_re),
    ];
    for (k, (yname, get)) in quantities.iter().enumerate() {
        let y: Vec<f64> = b.points.iter().map(get).collect();
        let ptitle = if k == 0 {
            format!("Normal force; {}", title_params(&job.params))
        } else {
            "Spectral abscissa".into()
        };
        let mut panel = Panel::new(ptitle, xname, *yname);
        panel.series = stability_runs(&x, &y, &stable);
        let sp: Vec<(String, f64, f64, String)> = b
            .specials
            .iter()
            .map(|s| {
                let at = x[s.index];
                let extra = s
                    .criticality
                    .as_deref()
                    .map(|c| format!(" ({})", &c[..c.len().min(5)]))
                    .unwrap_or_default();
                (
                    s.label.clone(),
                    at,
                    y[s.index],
                    format!("{:.4}{extra}", at + 0.0),
                )
            })
            .collect();
        panel.series.extend(special_series(&sp, false));
        panel.legend_outside = true;
        panels.push(panel);
    }
    let fig = Figure {
        title: format!(
            "Forward whirl continued in {} ({} model, {fixed})",
            if job.param == EqParam::Omega {
                "Ω"
            } else {
                "μ₀"
            },
            model_name(job.model),
        ),
        panels,
        layout: (2, 1),
        size: (1200, 1000),
    };
    save_figure(&fig, &dir.join("branch"))
        .map(|_| ())
        .map_err(|e| e.to_string())
}

pub(crate) struct CurveJob {
    pub(crate) params: Params,
    model: EqModel,
    pub(crate) from: (f64, f64),
    pub(crate) bounds: ParamBox,
    pub(crate) settings: Settings,
}

pub(crate) fn prepare_curve(a: &CurveArgs) -> Result<CurveJob, String> {
    let from = parse_pair("--from", &a.from)?;
    let omega = parse_range("--omega", &a.params.omega)?;
    let mu_o = parse_range("--mu-o", &a.params.mu_o)?;
    let params = build_params(&a.params.params, Some(&config(&a.common.config)?))?;
    let bounds = jeffcott::options::curve_box(&params, from, omega, mu_o)?;
    Ok(CurveJob {
        params: jeffcott::maps::MapBase::new(params).at(from.0, from.1),
        model: model_of(a.model),
        from,
        bounds,
        settings: a.common.settings()?,
    })
}

fn kind_name(k: CurveKind) -> &'static str {
    match k {
        CurveKind::Hopf => "hopf-curve",
        CurveKind::Fold => "fold-curve",
        CurveKind::LiftOff => "lift-off-curve",
    }
}

fn run_curve_cmd(a: &CurveArgs, kind: CurveKind) -> Result<(), String> {
    let job = prepare_curve(a)?;
    check_out_dir(&a.common.out, a.common.force)?;
    let c = run_curve(
        job.params,
        job.model,
        kind,
        job.from,
        job.bounds,
        &job.settings,
    )
    .map_err(|e| format!("continue {}: {e}", kind_name(kind)))?;
    write_curve(&a.common.out, &c, &job)?;
    if !a.common.no_plots {
        plot_curve(&a.common.out, &c, &job)?;
    }
    print_summary(
        &c.specials
            .iter()
            .map(|s| (s.label.as_str(), s.omega, s.mu_o))
            .collect::<Vec<_>>(),
    );
    Ok(())
}

fn write_curve(dir: &Path, c: &Curve, job: &CurveJob) -> Result<(), String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["pt", "omega", "mu_o", "type"])
        .map_err(csv_err)?;
    for (i, q) in c.points.iter().enumerate() {
        w.write_record([
            i.to_string(),
            format!("{:e}", q.omega),
            format!("{:e}", q.mu_o),
            q.label.clone(),
        ])
        .map_err(csv_err)?;
    }
    write_atomic(
        &dir.join("curve.csv"),
        &w.into_inner().map_err(|e| e.to_string())?,
    )?;
    let specials: Vec<serde_json::Value> = c
        .specials
        .iter()
        .map(|s| {
            let q = &c.points[s.index];
            serde_json::json!({
                "type": s.label, "pt": s.index, "omega": s.omega, "mu_o": s.mu_o,
                "f_n": q.f_n, "frequency": q.frequency, "first_lyapunov": q.l1, "reason": s.reason, "located": s.located,
            })
        })
        .collect();
    let json = serde_json::json!({
        "kind": kind_name(c.kind),
        "model": model_name(c.model),
        "from": [job.from.0, job.from.1],
        "start": [c.start.0, c.start.1],
        "box": {"omega": [c.bounds.omega.0, c.bounds.omega.1], "mu_o": [c.bounds.mu_o.0, c.bounds.mu_o.1]},
        "parameters": params_json(&job.params),
        "settings": c.settings,
        "closed": c.closed,
        "ends": c.ends,
        "points": c.points.len(),
        "special_points": specials,
    });
    write_json(&dir.join("curve.json"), &json)
}

fn plot_curve(dir: &Path, c: &Curve, job: &CurveJob) -> Result<(), String> {
    let name = match c.kind {
        CurveKind::Hopf => "Hopf curve",
        CurveKind::Fold => "Fold curve",
        CurveKind::LiftOff => "Lift-off curve",
    };
    let mut panel = Panel::new(
        title_params(&job.params),
        "Ω (non-dimensional)",
        "μ₀ (non-dimensional)",
    );
    panel.series.push(
        Series::line(
            name,
            c.points.iter().map(|q| q.omega).collect(),
            c.points.iter().map(|q| q.mu_o).collect(),
        )
        .color(STABLE),
    );
    let sp: Vec<(String, f64, f64, String)> = c
        .specials
        .iter()
        .map(|s| {
            (
                s.label.clone(),
                s.omega,
                s.mu_o,
                format!("({:.3}, {:.3})", s.omega + 0.0, s.mu_o + 0.0),
            )
        })
        .collect();
    panel.series.extend(special_series(&sp, true));
    panel.x_range = Some(c.bounds.omega);
    panel.y_range = Some(c.bounds.mu_o);
    let fig = Figure {
        title: format!(
            "{name} ({} model), from Ω = {}, μ₀ = {}",
            model_name(c.model),
            job.from.0,
            job.from.1,
        ),
        panels: vec![panel],
        layout: (1, 1),
        size: (1200, 850),
    };
    save_figure(&fig, &dir.join("curve"))
        .map(|_| ())
        .map_err(|e| e.to_string())
}
