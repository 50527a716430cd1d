//! `jeffcott bifurcation`: a one-parameter diagram by direct integration (Fig. 7):
//! `bifurcation.csv` (one row per Poincare point), `bifurcation.json` (transitions),
//! `bifurcation.png/svg`.
//!
//! Surviving long runs: each finished parameter value is appended (one `write`) to
//! `bifurcation.partial.csv` with its Poincare points and the model state of the attractor
//! it ended on; `--resume` replays that file and goes on from the last finished value's
//! state, and the outputs are built from these records alone, so a resumed run writes the
//! same `bifurcation.csv` as an uninterrupted one. The sweep is the library's
//! (`jeffcott::dynamics::diagram::BifurcationSweep`: value by value, each from the previous
//! attractor's model state, the stop rules, the transitions); this command persists its
//! records, replays them on `--resume`, and writes the files. A failed value is a row with
//! its error (`steady` = `error`) and the sweep goes on from the last good attractor. A
//! continuation is sequential (no `--shard`), also for `--direction both` (the way down
//! starts from where the way up ended).
//!
//! Friction: `--friction-mode` is honoured. Exact (the default) integrates the rigid
//! model's returns with the event-driven stick-slip integrator; the full model has no exact
//! path: `--model full --friction-mode exact` is refused (exit 2) and `--model full` alone
//! runs the regularised law (`delta_f = 1e8`). `bifurcation.json` records the mode run. A direction that reaches lift-off (loss of
//! contact, full model) stops there: the JSON's `stopped` and the summary on stderr say so.

use crate::dynamics_args::SteadyArgs;
use crate::output::write_atomic;
use crate::params_args::{
    build_params, params_json, read_config, FrictionMode, ParamArgs, ParamConfig,
};
use crate::plot::{save_figure, Figure, Panel, Series};
use crate::simulate_cmd::ModelArg;
use crate::sweep::{
    check_out_dir, complete, csv_line, resume_state, start_fresh, OutMode, Resumed, Sweep,
};
use clap::{Args, ValueEnum};
use jeffcott::dynamics::bifurcation::{eigenvalue_hopf_omega, BifurcationSpec, Transition};
use jeffcott::dynamics::diagram::{
    check_request, BifurcationSweep, Diagram, Direction, Pass, PassDiagram, Reached, StepRecord,
};
use jeffcott::dynamics::{PoincareSection, SteadyKind, SteadySettings};
use jeffcott::maps::{GridAxis, MapBase};
use jeffcott::simulate::ModelKind;
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// Sweep direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DirectionArg {
    /// From A to B.
    Up,
    /// From B to A.
    Down,
    /// Up, then back down from the last attractor.
    Both,
}

/// Options of `jeffcott bifurcation`.
#[derive(Args, Clone, Debug)]
#[command(
    allow_negative_numbers = true,
    after_help = "Friction: --friction-mode exact (the default) integrates the rigid model \
                  with the event-driven stick-slip integrator; --model full has no exact path \
                  and runs the regularised law, Eq. (20) (--delta-f, default 1e8); \
                  --model full --friction-mode exact is refused. A direction that reaches \
                  lift-off (loss of contact) stops there."
)]
pub struct BifurcationArgs {
    /// The swept parameter (omega, mu_o, zeta_t, ...)
    #[arg(long, default_value = "omega")]
    pub param: String,
    /// Values A:B:N (N points from A to B inclusive)
    #[arg(long, allow_hyphen_values = true)]
    pub range: String,
    /// Sweep direction
    #[arg(long, value_enum, default_value = "up")]
    pub direction: DirectionArg,
    /// Model [default rigid]
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// Initial model state at the first value (rigid gamma,theta,gamma',theta'; full
    /// x,y,theta,x',y',theta') [default: the forward whirl, perturbed]
    #[arg(long, allow_hyphen_values = true, value_delimiter = ',')]
    pub state: Option<Vec<f64>>,
    /// Perturbation of a stable equilibrium before the next value
    #[arg(long, default_value_t = 1e-4)]
    pub perturbation: f64,
    /// TOML config file with parameter keys (options override it)
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output directory
    #[arg(long)]
    pub out: PathBuf,
    /// Skip the pictures
    #[arg(long = "no-plots")]
    pub no_plots: bool,
    /// Step limit of one integrator call [default 5000000]; a value that reaches it is a
    /// row with its error, and the sweep goes on from the last good attractor
    #[arg(long = "max-steps", value_parser = crate::dynamics_args::whole_at_least::<u64>(1))]
    pub max_steps: Option<u64>,
    /// Continue the interrupted sweep in --out (same command and parameters)
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Overwrite an existing output directory
    #[arg(long)]
    pub force: bool,
    /// Draw the continued branches over the picture (equilibrium, Hopf-born cycles, the
    /// doubled orbit; rigid model, --param omega, the gamma-hat-max section)
    #[arg(long)]
    pub continuation: bool,
    #[command(flatten)]
    pub steady: SteadyArgs,
    #[command(flatten)]
    pub params: ParamArgs,
}

fn f(v: f64) -> String {
    crate::output::fmt_num(v)
}

/// Columns of the checkpoint `bifurcation.partial.csv` (after `index`, the step number in
/// sweep order): one row per finished parameter value.
pub const PARTIAL_COLUMNS: &[&str] = &[
    "direction",
    "value",
    "steady",
    "period",
    "t_end",
    "returns",
    "points",
    "state",
    "error",
];

/// A record's checkpoint row (after its step number): [`PARTIAL_COLUMNS`]. A failed value
/// is `error` with period 0, `t_end` NaN, no points and no state.
fn fields(r: &StepRecord) -> Vec<String> {
    let (steady, period, t_end, returns, points, state, error) = match &r.outcome {
        Ok(x) => (
            x.kind.name().to_string(),
            x.period,
            x.t_end,
            x.returns,
            join(&x.points),
            join(&x.state),
            String::new(),
        ),
        Err(e) => (
            "error".into(),
            0,
            f64::NAN,
            0,
            String::new(),
            String::new(),
            e.clone(),
        ),
    };
    vec![
        r.pass.name().to_string(),
        f(r.value),
        steady,
        period.to_string(),
        f(t_end),
        returns.to_string(),
        points,
        state,
        error,
    ]
}

fn join(v: &[f64]) -> String {
    v.iter().map(|x| f(*x)).collect::<Vec<_>>().join(";")
}

fn split(s: &str) -> Result<Vec<f64>, String> {
    if s.is_empty() {
        return Ok(vec![]);
    }
    s.split(';')
        .map(|t| {
            t.parse::<f64>()
                .map_err(|_| format!("bad number '{t}' in the checkpoint"))
        })
        .collect()
}

/// The steady kinds by their names in files.
const KINDS: [SteadyKind; 5] = [
    SteadyKind::Equilibrium,
    SteadyKind::Cycle,
    SteadyKind::LiftOff,
    SteadyKind::ContactLoss,
    SteadyKind::Unconverged,
];

/// A checkpoint row (after its step number) back into its record.
fn parse(r: &[String]) -> Result<StepRecord, String> {
    let bad = |what: &str| format!("checkpoint: bad {what} '{}'", r.join(","));
    let pass = Pass::parse(&r[0]).ok_or_else(|| bad("direction"))?;
    let value = r[1].parse().map_err(|_| bad("value"))?;
    let outcome = if r[2] == "error" {
        Err(r[8].clone())
    } else {
        Ok(Reached {
            kind: KINDS
                .into_iter()
                .find(|k| k.name() == r[2])
                .ok_or_else(|| bad("steady"))?,
            period: r[3].parse().map_err(|_| bad("period"))?,
            t_end: r[4].parse().map_err(|_| bad("t_end"))?,
            returns: r[5].parse().map_err(|_| bad("returns"))?,
            points: split(&r[6])?,
            state: split(&r[7])?,
        })
    };
    Ok(StepRecord {
        pass,
        value,
        outcome,
    })
}

/// A record's name of what it reached in files (`error` for a failed value).
fn steady_name(r: &StepRecord) -> &'static str {
    r.kind().map_or("error", |k| k.name())
}

/// Run `jeffcott bifurcation`.
pub fn run(a: &BifurcationArgs) -> Result<(), String> {
    let t0 = Instant::now();
    let axis = GridAxis::parse(&a.range)
        .and_then(|x| x.linear_only("--range"))
        .map_err(|e| format!("invalid --range: {e}"))?;
    let param = a.param.replace('-', "_");
    let cfg: ParamConfig = match &a.config {
        Some(p) => read_config(p)?,
        None => ParamConfig::default(),
    };
    let base = build_params(&a.params, Some(&cfg))?;
    let full = a.model == Some(ModelArg::Full);
    if full && a.params.friction_mode.or(cfg.friction_mode) == Some(FrictionMode::Exact) {
        return Err(
            "invalid --friction-mode exact with --model full: the full model's sweep \
                    has no stick-slip integration; use --friction-mode regularised \
                    [--delta-f D] (its default) or --model rigid"
                .into(),
        );
    }
    // --model full without --friction-mode: the regularised law, delta_f = 1e8 (recorded).
    let base = if full {
        jeffcott::dynamics::frame::regularised(base)
    } else {
        base
    };
    let model = match a.model.unwrap_or(ModelArg::Rigid) {
        ModelArg::Rigid => ModelKind::Rigid,
        ModelArg::Full => ModelKind::Full,
    };
    check_request(
        model,
        &base,
        &a.param,
        [axis.start, axis.stop],
        a.perturbation,
        a.state.as_deref(),
    )?;
    let mut steady = a.steady.apply(SteadySettings::default())?;
    if let Some(n) = a.max_steps {
        if n == 0 {
            return Err("invalid --max-steps 0: must be >= 1".into());
        }
        steady.max_steps = n;
    }
    if a.continuation
        && (model != ModelKind::Rigid
            || param != "omega"
            || steady.section != PoincareSection::GammaHatMax)
    {
        return Err(
            "invalid --continuation: available for --model rigid, --param omega and \
                    the gamma-hat-max section only"
                .into(),
        );
    }
    let direction = match a.direction {
        DirectionArg::Up => Direction::Up,
        DirectionArg::Down => Direction::Down,
        DirectionArg::Both => Direction::Both,
    };
    let direction_name = direction.name();
    let model_name = match model {
        ModelKind::Rigid => "rigid",
        ModelKind::Full => "full",
    };
    let parameters = json!({
        "param": param, "range": axis, "direction": direction_name, "model": model_name,
        "state": a.state, "perturbation": a.perturbation,
        "parameters": params_json(&base), "settings": steady,
    });
    let spec = BifurcationSpec {
        model,
        base,
        param: param.clone(),
        values: axis.values(),
        initial: a.state.clone(),
        steady,
        perturbation: a.perturbation,
    };
    let mut sweep = BifurcationSweep::new(spec, direction);
    let sw = Sweep {
        name: "bifurcation",
        columns: PARTIAL_COLUMNS.iter().map(|c| c.to_string()).collect(),
        n_cells: sweep.planned(),
        parameters,
        shard: None,
        out: &a.out,
        mode: OutMode::from_flags(a.force, a.resume),
    };
    let final_files = ["bifurcation.csv", "bifurcation.json"];
    match sw.mode {
        OutMode::Fresh | OutMode::Force => {
            check_out_dir(&a.out, sw.mode == OutMode::Force)?;
            start_fresh(&sw)?;
        }
        OutMode::Resume => match resume_state(&sw, &final_files)? {
            Resumed::Done => {
                eprintln!(
                    "jeffcott bifurcation: the sweep in {} is already complete",
                    a.out.display()
                );
                return Ok(());
            }
            Resumed::Fresh => {
                check_out_dir(&a.out, false)?;
                start_fresh(&sw)?;
            }
            Resumed::Partial(rows) => {
                // Steps are written in order: keep the leading run 0, 1, 2, ...
                let mut v = Vec::new();
                for (k, r) in rows {
                    if k != v.len() {
                        return Err(format!(
                            "--resume: the checkpoint of {} misses step {} (corrupt file)",
                            a.out.display(),
                            v.len()
                        ));
                    }
                    v.push(parse(&r)?);
                }
                sweep
                    .replay(v)
                    .map_err(|e| format!("--resume: {}: {e}", a.out.display()))?;
            }
        },
    };
    let resumed = sweep.records().len();
    let partial_path = a.out.join("bifurcation.partial.csv");
    let mut partial = std::fs::OpenOptions::new()
        .append(true)
        .open(&partial_path)
        .map_err(|e| format!("cannot open {}: {e}", partial_path.display()))?;
    // The library's sweep goes on from the checkpoint; each finished value is appended.
    let mut step = resumed;
    while let Some(rec) = sweep.advance() {
        let mut row = vec![step.to_string()];
        row.extend(fields(rec));
        step += 1;
        partial
            .write_all(&csv_line(&row)?)
            .map_err(|e| format!("cannot append to {}: {e}", partial_path.display()))?;
    }
    drop(partial);
    let diagram = sweep.diagram();
    let recs = sweep.records();
    write_final(
        a,
        &diagram,
        &param,
        &axis,
        base,
        model,
        steady,
        direction_name,
        resumed,
        t0,
    )?;
    complete(&a.out, "bifurcation")?;
    let failed = recs.iter().filter(|r| r.outcome.is_err()).count();
    let planned = sweep.planned();
    let n = axis.values().len();
    let stops: String = diagram
        .passes
        .iter()
        .filter_map(|d| d.stop.as_ref().map(|s| (d.pass, s)))
        .map(|(pass, s)| {
            format!(
                "; {} stopped at {} at {param} = {} ({} of its {n} values not run: the contact \
                 branch ends there)",
                pass.name(),
                s.kind.name(),
                s.value,
                s.not_run,
            )
        })
        .collect();
    eprintln!(
        "jeffcott bifurcation: {} values of {planned} ({resumed} from the checkpoint, {failed} failed){stops}; {:.2} s -> {}",
        recs.len(),
        t0.elapsed().as_secs_f64(),
        a.out.display()
    );
    Ok(())
}

/// A record's section points in the files: a settled value's, and an unconverged value's
/// last ones (if any); a value without points has one row with NaN.
fn rows_of(r: &StepRecord) -> Vec<f64> {
    match &r.outcome {
        Ok(x) if r.settled() || (x.kind == SteadyKind::Unconverged && !x.points.is_empty()) => {
            x.points.clone()
        }
        _ => vec![f64::NAN],
    }
}

/// bifurcation.csv: one row per Poincare point; a failed value is one row with its error.
fn csv_bytes(d: &Diagram, param: &str, both: bool) -> Result<Vec<u8>, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec![param, "section", "period", "event"];
    if both {
        header.push("direction");
    }
    header.extend(["steady", "t_end", "returns", "error"]);
    w.write_record(&header).map_err(|e| e.to_string())?;
    for pd in &d.passes {
        for (b, e) in pd.steps.iter().zip(&pd.events) {
            for v in rows_of(b) {
                let mut r = vec![f(b.value)];
                match &b.outcome {
                    Ok(x) => r.extend([f(v), x.period.to_string()]),
                    Err(_) => r.extend([String::new(), String::new()]),
                }
                r.push(e.map_or("", |e| e.name()).to_string());
                if both {
                    r.push(pd.pass.name().to_string());
                }
                r.push(steady_name(b).to_string());
                match &b.outcome {
                    Ok(x) => r.extend([f(x.t_end), x.returns.to_string(), String::new()]),
                    Err(msg) => r.extend([String::new(), String::new(), msg.clone()]),
                }
                w.write_record(&r).map_err(|e| e.to_string())?;
            }
        }
    }
    w.into_inner().map_err(|e| e.to_string())
}

/// The outputs, from the records alone (fresh and resumed runs write the same files).
#[allow(clippy::too_many_arguments)]
fn write_final(
    a: &BifurcationArgs,
    diagram: &Diagram,
    param: &str,
    axis: &GridAxis,
    base: jeffcott::Params,
    model: ModelKind,
    steady: SteadySettings,
    direction_name: &str,
    resumed: usize,
    t0: Instant,
) -> Result<(), String> {
    let both = a.direction == DirectionArg::Both;
    let branches: &[PassDiagram] = &diagram.passes;
    let recs: Vec<&StepRecord> = branches.iter().flat_map(|p| &p.steps).collect();
    write_atomic(
        &a.out.join("bifurcation.csv"),
        &csv_bytes(diagram, param, both)?,
    )?;
    // JSON: transitions and the eigenvalue Hopf for comparison.
    let mut trans = Vec::new();
    let mut lines: Vec<(&str, Transition, f64)> = Vec::new();
    for pd in branches {
        let dir = pd.pass.name();
        for t in &pd.transitions {
            trans.push(json!({
                "direction": dir, "kind": t.kind.name(), "from": t.from, "to": t.to,
                "estimate": t.estimate,
            }));
            lines.push((dir, t.kind, t.estimate));
        }
    }
    let eig_hopf = if param == "omega" && model == ModelKind::Rigid {
        eigenvalue_hopf_omega(
            &MapBase::new(base),
            base.mu_o(),
            axis.start,
            axis.stop,
            1e-10,
        )
    } else {
        None
    };
    let counts: serde_json::Value = branches
        .iter()
        .map(|pd| {
            let mut m = serde_json::Map::new();
            for b in &pd.steps {
                let name = steady_name(b);
                let c = m.get(name).and_then(|v| v.as_u64()).unwrap_or(0) + 1;
                m.insert(name.to_string(), c.into());
            }
            (pd.pass.name().to_string(), serde_json::Value::Object(m))
        })
        .collect::<serde_json::Map<_, _>>()
        .into();
    let failures: Vec<serde_json::Value> = recs
        .iter()
        .filter_map(|r| {
            r.outcome
                .as_ref()
                .err()
                .map(|e| json!({"direction": r.pass.name(), "value": r.value, "error": e}))
        })
        .collect();
    let mut pj = params_json(&base);
    if let Some(o) = pj.as_object_mut() {
        o.remove(param);
    }
    let summary = json!({
        "param": param, "range": axis, "direction": direction_name,
        "model": match model { ModelKind::Rigid => "rigid", ModelKind::Full => "full" },
        "parameters": pj, "settings": steady, "perturbation": a.perturbation,
        "transitions": trans,
        "eigenvalue_hopf": eig_hopf,
        "steady_counts": counts,
        "failures": {"count": failures.len(), "first": failures.iter().take(20).collect::<Vec<_>>()},
        "returns": recs.iter().map(|r| r.outcome.as_ref().map_or(0, |x| x.returns)).sum::<usize>(),
        "sweep": {"resumed_values": resumed, "computed_values": recs.len() - resumed},
        "stopped": branches.iter().filter_map(|pd| pd.stop.as_ref().map(|s| json!({
            "direction": pd.pass.name(), "kind": s.kind.name(), "value": s.value,
            "values_not_run": s.not_run,
        }))).collect::<Vec<_>>(),
        "wall_time_s": t0.elapsed().as_secs_f64(),
    });
    let text = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    write_atomic(&a.out.join("bifurcation.json"), text.as_bytes())?;
    if !a.no_plots {
        let (section_text, sec) = match steady.section {
            PoincareSection::GammaHatMax => ("maxima of γ − Ωτ − γ₀", "γ − Ωτ − γ₀"),
            PoincareSection::ThetaMax => ("maxima of θ", "θ"),
            PoincareSection::DrivePhase => ("drive phase ψ = 0 mod 2π", "θ"),
        };
        let mut panel = Panel::new(
            format!("Poincaré section: {section_text}"),
            axis_label(param),
            format!("{sec} on the section (rad)"),
        );
        // Many entries, and the transition lines run the full height: beside the axes.
        panel.legend_outside = true;
        // A transition lies between two values of the sweep: its estimate (the midpoint)
        // is good to half a step, and printed to that precision.
        let half = if axis.n > 1 {
            0.5 * (axis.stop - axis.start).abs() / (axis.n - 1) as f64
        } else {
            f64::NAN
        };
        let d = decimals_for(half);
        let colours = [(0, 114, 178), (213, 94, 0)];
        for (k, pd) in branches.iter().enumerate() {
            let dir = pd.pass.name();
            let (mut x, mut y) = (vec![], vec![]);
            for b in pd.steps.iter().filter(|b| b.settled()) {
                for v in b.outcome.iter().flat_map(|o| &o.points) {
                    x.push(b.value);
                    y.push(*v);
                }
            }
            let label = if both {
                format!("sweep {dir}")
            } else {
                String::new()
            };
            panel
                .series
                .push(Series::points(label, x, y).color(colours[k % 2]));
            // Values without a steady state by the time cap (in contact): their last
            // section points, as a cloud.
            let (mut x, mut y) = (vec![], vec![]);
            for b in pd.steps.iter() {
                let Ok(o) = &b.outcome else { continue };
                if o.kind != SteadyKind::Unconverged {
                    continue;
                }
                for v in &o.points {
                    x.push(b.value);
                    y.push(*v);
                }
            }
            if !x.is_empty() {
                let label = if both {
                    format!("not settled by the cap, last section points ({dir})")
                } else {
                    "not settled by the cap: last section points".to_string()
                };
                panel
                    .series
                    .push(Series::points(label, x, y).color((150, 150, 150)));
            }
        }
        for (dir, kind, estimate) in lines {
            let kind = kind.name();
            let label = if both {
                format!("{kind} ({dir}) {estimate:.d$} ± {half:.d$}")
            } else {
                format!("{kind} {estimate:.d$} ± {half:.d$}")
            };
            panel.vlines.push((estimate, label));
        }
        if a.continuation {
            // The branches from the sweep's first value towards its last (down: from the
            // top), as the sweep meets them.
            let (from, to) = if a.direction == DirectionArg::Down {
                (axis.stop.max(axis.start), axis.stop.min(axis.start))
            } else {
                (axis.stop.min(axis.start), axis.stop.max(axis.start))
            };
            let slice = jeffcott::continuation::slice::continue_slice(base, from, to)
                .map_err(|e| format!("--continuation: {e}"))?;
            crate::bifurcation_overlay::overlay(&mut panel, &slice);
        }
        if let Some(h) = eig_hopf {
            panel
                .vlines
                .push((h, format!("Hopf from eigenvalues {h:.4}")));
        }
        let fig = Figure {
            title: format!(
                "Bifurcation diagram in {}: {} model, μ₀ = {}, ζ_t = {}",
                symbol(param),
                match model {
                    ModelKind::Rigid => "rigid",
                    ModelKind::Full => "full",
                },
                base.mu_o(),
                base.zeta_t
            ),
            panels: vec![panel],
            layout: (1, 1),
            size: (1600, 800),
        };
        save_figure(&fig, &a.out.join("bifurcation")).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Decimals that print a value known to within `half` (a half step) without false digits:
/// the first decimal place of `half` (0.01 -> 2, 0.0215 -> 2, 0.05 -> 2, 0.5 -> 1).
fn decimals_for(half: f64) -> usize {
    if half.is_finite() && half > 0.0 {
        (-half.log10()).ceil().clamp(0.0, 12.0) as usize
    } else {
        4
    }
}

/// The axis label of a swept parameter: its symbol and unit.
fn axis_label(param: &str) -> String {
    let unit = match param {
        "omega" => "drive speed, units of ω_b",
        _ => "non-dimensional",
    };
    format!("{} ({unit})", symbol(param))
}

/// The paper's symbol for a swept parameter's name, for axis labels.
fn symbol(param: &str) -> String {
    match param {
        "omega" => "Ω".into(),
        "mu_o" => "μ₀".into(),
        "zeta_t" => "ζ_t".into(),
        "zeta_b" => "ζ_b".into(),
        "kappa" => "κ".into(),
        other => other.into(),
    }
}
