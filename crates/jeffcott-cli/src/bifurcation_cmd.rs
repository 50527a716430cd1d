//! `jeffcott bifurcation`: a one-parameter diagram by direct integration (Fig. 7):
//! `bifurcation.csv` (one row per Poincare point), `bifurcation.json` (transitions),
//! `bifurcation.png/svg`.

use crate::dynamics_args::SteadyArgs;
use crate::output::{ensure_dir, write_atomic};
use crate::params_args::{build_params, params_json, read_config, ParamArgs, ParamConfig};
use crate::plot::{save_figure, Figure, Panel, Series};
use crate::simulate_cmd::ModelArg;
use clap::{Args, ValueEnum};
use jeffcott::dynamics::bifurcation::{
    bifurcation, eigenvalue_hopf_omega, set_param, transitions, BifurcationSpec, BranchPoint,
    SWEEPABLE,
};
use jeffcott::dynamics::{SteadyKind, SteadySettings};
use jeffcott::maps::{GridAxis, MapBase};
use jeffcott::simulate::ModelKind;
use serde_json::json;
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
#[command(allow_negative_numbers = true)]
pub struct BifurcationArgs {
    /// The swept parameter (omega, mu_o, zeta_t, ...)
    #[arg(long, default_value = "omega")]
    pub param: String,
    /// Values A:B:N (N points from A to B inclusive)
    #[arg(long)]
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
    /// Perturbation of a stable equilibrium before the next value [default 1e-4]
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
    #[command(flatten)]
    pub steady: SteadyArgs,
    #[command(flatten)]
    pub params: ParamArgs,
}

fn f(v: f64) -> String {
    format!("{v:e}")
}

/// Run `jeffcott bifurcation`.
pub fn run(a: &BifurcationArgs) -> Result<(), String> {
    let t0 = Instant::now();
    let axis = GridAxis::parse(&a.range).map_err(|e| format!("invalid --range: {e}"))?;
    let param = a.param.replace('-', "_");
    if !SWEEPABLE.contains(&param.as_str()) {
        return Err(format!(
            "invalid --param '{}': one of {}",
            a.param,
            SWEEPABLE.join(", ")
        ));
    }
    let cfg: ParamConfig = match &a.config {
        Some(p) => read_config(p)?,
        None => ParamConfig::default(),
    };
    let base = jeffcott::dynamics::frame::regularised(build_params(&a.params, Some(&cfg))?);
    for v in [axis.start, axis.stop] {
        let mut p = base;
        set_param(&mut p, &param, v)?;
        p.validate().map_err(|e| format!("--range: {e}"))?;
    }
    if !(a.perturbation.is_finite() && a.perturbation >= 0.0) {
        return Err(format!(
            "invalid --perturbation {}: must be >= 0",
            a.perturbation
        ));
    }
    let model = match a.model.unwrap_or(ModelArg::Rigid) {
        ModelArg::Rigid => ModelKind::Rigid,
        ModelArg::Full => ModelKind::Full,
    };
    if let Some(s) = &a.state {
        if s.len() != model.dim() {
            return Err(format!(
                "invalid --state: the model needs {} values, got {}",
                model.dim(),
                s.len()
            ));
        }
    }
    let steady = a.steady.apply(SteadySettings::default())?;
    ensure_dir(&a.out)?;
    let up: Vec<f64> = axis.values();
    let down: Vec<f64> = up.iter().rev().copied().collect();
    let mut spec = BifurcationSpec {
        model,
        base,
        param: param.clone(),
        values: vec![],
        initial: a.state.clone(),
        steady,
        perturbation: a.perturbation,
    };
    let mut branches: Vec<(&str, Vec<BranchPoint>)> = Vec::new();
    match a.direction {
        DirectionArg::Up | DirectionArg::Down => {
            spec.values = if a.direction == DirectionArg::Up {
                up
            } else {
                down
            };
            let name = if a.direction == DirectionArg::Up {
                "up"
            } else {
                "down"
            };
            branches.push((name, bifurcation(&spec)?));
        }
        DirectionArg::Both => {
            spec.values = up.clone();
            let b_up = bifurcation(&spec)?;
            // Back down from the last attractor when the branch survived to the end;
            // otherwise from the default start at the upper end.
            let survived = b_up.len() == up.len()
                && !matches!(
                    b_up.last().map(|b| b.steady.kind),
                    Some(SteadyKind::LiftOff | SteadyKind::ContactLoss)
                );
            spec.values = down;
            if survived {
                let last = b_up.last().expect("non-empty");
                spec.initial = Some(model_state(model, &spec, last)?);
            }
            let b_down = bifurcation(&spec)?;
            branches.push(("up", b_up));
            branches.push(("down", b_down));
        }
    }
    let both = a.direction == DirectionArg::Both;
    // CSV: one row per Poincare point.
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec![param.as_str(), "section", "period", "event"];
    if both {
        header.push("direction");
    }
    header.extend(["steady", "t_end", "returns"]);
    w.write_record(&header).map_err(|e| e.to_string())?;
    for (dir, br) in &branches {
        for b in br {
            let ev = b.event.map_or("", |e| e.name());
            let pts: Vec<f64> = match b.steady.kind {
                SteadyKind::Equilibrium | SteadyKind::Cycle => b.steady.points.clone(),
                _ => vec![f64::NAN],
            };
            for v in pts {
                let mut r = vec![
                    f(b.value),
                    f(v),
                    b.steady.period.to_string(),
                    ev.to_string(),
                ];
                if both {
                    r.push(dir.to_string());
                }
                r.extend([
                    b.steady.kind.name().to_string(),
                    f(b.steady.t_end),
                    b.steady.returns.to_string(),
                ]);
                w.write_record(&r).map_err(|e| e.to_string())?;
            }
        }
    }
    let csv = w.into_inner().map_err(|e| e.to_string())?;
    write_atomic(&a.out.join("bifurcation.csv"), &csv)?;
    // JSON: transitions and the eigenvalue Hopf for comparison.
    let mut trans = Vec::new();
    for (dir, br) in &branches {
        for t in transitions(br) {
            trans.push(json!({
                "direction": dir, "kind": t.kind.name(), "from": t.from, "to": t.to,
                "estimate": t.estimate,
            }));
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
        .map(|(d, br)| {
            let mut m = serde_json::Map::new();
            for b in br {
                let k = b.steady.kind.name();
                let c = m.get(k).and_then(|v| v.as_u64()).unwrap_or(0) + 1;
                m.insert(k.into(), c.into());
            }
            (d.to_string(), serde_json::Value::Object(m))
        })
        .collect::<serde_json::Map<_, _>>()
        .into();
    let mut pj = params_json(&base);
    if let Some(o) = pj.as_object_mut() {
        o.remove(&param);
    }
    let summary = json!({
        "param": param, "range": axis, "direction": match a.direction {
            DirectionArg::Up => "up", DirectionArg::Down => "down", DirectionArg::Both => "both" },
        "model": match model { ModelKind::Rigid => "rigid", ModelKind::Full => "full" },
        "parameters": pj, "settings": steady, "perturbation": a.perturbation,
        "transitions": trans,
        "eigenvalue_hopf": eig_hopf,
        "steady_counts": counts,
        "returns": branches.iter().flat_map(|(_, b)| b.iter().map(|p| p.steady.returns)).sum::<usize>(),
        "wall_time_s": t0.elapsed().as_secs_f64(),
    });
    let text = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    write_atomic(&a.out.join("bifurcation.json"), text.as_bytes())?;
    if !a.no_plots {
        let sec = steady.section.quantity();
        let mut panel = Panel::new(
            format!("Poincare section: {} ({})", steady.section.name(), sec),
            param.clone(),
            format!("{sec} on the section"),
        );
        let colours = [(0, 114, 178), (213, 94, 0)];
        for (k, (dir, br)) in branches.iter().enumerate() {
            let (mut x, mut y) = (vec![], vec![]);
            for b in br {
                if matches!(b.steady.kind, SteadyKind::Equilibrium | SteadyKind::Cycle) {
                    for v in &b.steady.points {
                        x.push(b.value);
                        y.push(*v);
                    }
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
        }
        for (dir, br) in &branches {
            for t in transitions(br) {
                let label = if both {
                    format!("{} ({dir}) {:.4}", t.kind.name(), t.estimate)
                } else {
                    format!("{} {:.4}", t.kind.name(), t.estimate)
                };
                panel.vlines.push((t.estimate, label));
            }
        }
        if let Some(h) = eig_hopf {
            panel
                .vlines
                .push((h, format!("Hopf from eigenvalues {h:.4}")));
        }
        let fig = Figure {
            title: format!(
                "Bifurcation diagram in {param}: {} model, mu_o = {}, zeta_t = {}",
                match model {
                    ModelKind::Rigid => "rigid",
                    ModelKind::Full => "full",
                },
                base.mu_o(),
                base.zeta_t
            ),
            panels: vec![panel],
            layout: (1, 1),
            size: (1200, 800),
        };
        save_figure(&fig, &a.out.join("bifurcation")).map_err(|e| e.to_string())?;
    }
    eprintln!(
        "jeffcott bifurcation: {} values in {:.2} s -> {}",
        branches.iter().map(|(_, b)| b.len()).sum::<usize>(),
        t0.elapsed().as_secs_f64(),
        a.out.display()
    );
    Ok(())
}

/// The model state (at `tau = 0`) of the attractor of a branch point.
fn model_state(
    model: ModelKind,
    spec: &BifurcationSpec,
    b: &BranchPoint,
) -> Result<Vec<f64>, String> {
    let z = &b.steady.z;
    Ok(match model {
        // psi frame: gamma = theta - psi at tau = 0.
        ModelKind::Rigid => vec![z[1] - z[0], z[1], z[2], z[3]],
        ModelKind::Full => {
            let mut p = spec.base;
            set_param(&mut p, &spec.param, b.value)?;
            let w = p.omega;
            vec![z[0], z[1], z[2], z[3] - w * z[1], z[4] + w * z[0], z[5]]
        }
    })
}
