//! `jeffcott continue cycles`: the branch of periodic orbits of the rigid model
//! (`jeffcott::continuation::periodic`), started at a Hopf point of the forward whirl
//! (`--from-hopf V`: the Hopf point nearest V) or at a period doubling of an earlier branch
//! (`--from-branch D --at PD|PD:N`: the doubled orbit, same parameters); with `--model full`
//! the full model's (compliant stator) from a Hopf point, continued through grazing
//! (`jeffcott::continuation::periodic::full`); writes `branch.csv`, `branch.json` and
//! `branch.png`/`.svg`.

use crate::continue_cmd::{parse_range, special_series, stability_runs, CommonArgs, ParamArg};
use crate::output::{write_atomic, write_json};
use crate::params_args::{build_params, params_json, read_config, ParamArgs, ParamConfig};
use crate::plot::{save_figure, Figure, Panel};
use crate::simulate_cmd::ModelArg;
use crate::sweep::check_out_dir;
use clap::Args;
use jeffcott::continuation::periodic::branch::{
    continue_cycles_to_hopf, cycle_rows, cycle_specials, parse_at, start_at_hopf, start_at_pd,
    CycleBranch, CycleBranchFile, CycleRow,
};
use jeffcott::continuation::periodic::full::{
    full_branch_from_hopf, full_branch_from_pd, FullCycles,
};
use jeffcott::continuation::periodic::hopf::nearest_hopf;
use jeffcott::continuation::periodic::{CycleParam, OrbitOptions, RigidCycles};
use jeffcott::continuation::Settings;
use std::path::{Path, PathBuf};

/// Options of `jeffcott continue cycles`.
#[derive(Args, Clone, Debug)]
#[command(allow_negative_numbers = true)]
pub struct CyclesArgs {
    /// The continued parameter
    #[arg(long, value_enum, default_value = "omega")]
    pub param: ParamArg,
    /// A:B, from A towards B
    #[arg(long, allow_hyphen_values = true)]
    pub range: String,
    /// Start at the Hopf point of the forward whirl nearest this parameter value
    #[arg(long = "from-hopf")]
    pub from_hopf: Option<f64>,
    /// Start from a special point of the cycle branch in this directory (with --at)
    #[arg(long = "from-branch")]
    pub from_branch: Option<PathBuf>,
    /// The period doubling of --from-branch to switch at: PD (the first) or PD:N (the N-th)
    #[arg(long)]
    pub at: Option<String>,
    /// Model [default rigid; with --from-branch the branch's own]; full: the compliant
    /// stator's cycles, continued through grazing into partial rub
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub params: ParamArgs,
}

struct CyclesJob {
    sys: RigidCycles,
    /// The full model's cycles (`--model full`), of the same parameters as `sys`.
    full: Option<FullCycles>,
    range: (f64, f64),
    settings: Settings,
    origin: Origin,
}

enum Origin {
    Hopf(f64),
    Pd { u: Vec<f64>, p: f64 },
}

fn config(path: &Option<PathBuf>) -> Result<ParamConfig, String> {
    match path {
        Some(p) => read_config(p),
        None => Ok(ParamConfig::default()),
    }
}

/// The engine settings for cycles: `--ds`, `--ds-max`, `--max-points` as given, else 0.02,
/// 0.1, 400; Newton tolerances 1e-9 (the shooting residual cannot fall below the orbit
/// integration's error, about 1e-10 at rtol 1e-11).
fn cycle_settings(c: &CommonArgs, range: (f64, f64)) -> Result<Settings, String> {
    let mut s = c.options().cycle_settings()?;
    s.p_min = range.0.min(range.1);
    s.p_max = range.0.max(range.1);
    s.direction = if range.1 >= range.0 { 1.0 } else { -1.0 };
    Ok(s)
}

fn prepare(a: &CyclesArgs) -> Result<CyclesJob, String> {
    let range = parse_range("--range", &a.range)?;
    let settings = cycle_settings(&a.common, range)?;
    match (&a.from_hopf, &a.from_branch) {
        (Some(v), None) => {
            if a.at.is_some() {
                return Err("--at applies to --from-branch only".into());
            }
            let params = build_params(&a.params, Some(&config(&a.common.config)?))?;
            let param = match a.param {
                ParamArg::Omega => CycleParam::Omega,
                ParamArg::MuO => CycleParam::MuO,
            };
            if !v.is_finite() {
                return Err(format!("invalid --from-hopf {v}: must be finite"));
            }
            params.validate().map_err(|e| format!("parameters: {e}"))?;
            let sys = RigidCycles {
                base: params,
                param,
                opts: OrbitOptions::default(),
            };
            let full =
                matches!(a.model, Some(ModelArg::Full)).then(|| FullCycles::new(params, param));
            Ok(CyclesJob {
                sys,
                full,
                range,
                settings,
                origin: Origin::Hopf(*v),
            })
        }
        (None, Some(dir)) => {
            let at =
                a.at.as_deref()
                    .ok_or("--from-branch needs --at (PD or PD:N)")?;
            let model = a.model.map(|m| match m {
                ModelArg::Full => "full",
                ModelArg::Rigid => "rigid",
            });
            let n = parse_at(at)?;
            let (sys, full, u, p) =
                read_branch_file(dir)?.switch_point(n, &dir.display().to_string(), model)?;
            Ok(CyclesJob {
                sys,
                full,
                range,
                settings,
                origin: Origin::Pd { u, p },
            })
        }
        (Some(_), Some(_)) => Err("give either --from-hopf or --from-branch, not both".into()),
        (None, None) => {
            Err("continue cycles needs --from-hopf V or --from-branch D --at PD".into())
        }
    }
}

/// The cycle branch.json in `dir`.
fn read_branch_file(dir: &Path) -> Result<CycleBranchFile, String> {
    let path = dir.join("branch.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("--from-branch: cannot read {}: {e}", path.display()))?;
    let file: CycleBranchFile = serde_json::from_str(&text).map_err(|e| {
        format!(
            "--from-branch: {} is not a cycle branch.json: {e}",
            path.display()
        )
    })?;
    Ok(file)
}

/// Parse and validate without running.
pub fn check(a: &CyclesArgs) -> Result<(), String> {
    prepare(a).map(|_| ())
}

/// Run `jeffcott continue cycles`.
pub fn run(a: &CyclesArgs) -> Result<(), String> {
    let job = prepare(a)?;
    check_out_dir(&a.common.out, a.common.force)?;
    if let Some(full) = &job.full {
        let b = match &job.origin {
            Origin::Hopf(v) => full_branch_from_hopf(full, *v, &job.settings)?,
            Origin::Pd { u, p } => full_branch_from_pd(full, u, *p, &job.settings)?,
        };
        return finish(a, &b, &job);
    }
    let start = match &job.origin {
        Origin::Hopf(v) => {
            let h = nearest_hopf(&job.sys, *v, 0.5, 0.01, 1e-12).ok_or_else(|| {
                format!(
                    "invalid --from-hopf {v}: the forward whirl has no Hopf point in {} within 0.5 of {v}",
                    job.sys.param.name()
                )
            })?;
            start_at_hopf(&job.sys, &h, 0.05).map_err(|e| {
                format!("continue cycles: no cycle near the Hopf point {}: {e}", h.p)
            })?
        }
        Origin::Pd { u, p } => start_at_pd(&job.sys, u, *p, 0.02)
            .map_err(|e| format!("continue cycles: no doubled orbit at the PD point {p}: {e}"))?,
    };
    let b = continue_cycles_to_hopf(&job.sys, &start, &job.settings)
        .map_err(|e| format!("continue cycles: cannot start at {}: {e}", start.p))?;
    finish(a, &b, &job)
}

/// Write the branch's files and print its special points (the rows read only the
/// parameters at each point, the same for `job.sys` and `job.full`).
fn finish(a: &CyclesArgs, b: &CycleBranch, job: &CyclesJob) -> Result<(), String> {
    write_branch(&a.common.out, b, job)?;
    if !a.common.no_plots {
        plot_branch(&a.common.out, &cycle_rows(&job.sys, b), job)?;
    }
    for s in cycle_specials(&job.sys, b) {
        println!(
            "{:<3} omega = {:.8}, mu_o = {:.8}, period = {:.8}{}",
            s.kind,
            s.omega,
            s.mu_o,
            s.period,
            if s.located {
                ""
            } else {
                " (not located: the first point past the zero)"
            }
        );
    }
    Ok(())
}

fn write_branch(dir: &Path, b: &CycleBranch, job: &CyclesJob) -> Result<(), String> {
    let rows = cycle_rows(&job.sys, b);
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in &rows {
        w.serialize(r).map_err(|e| e.to_string())?;
    }
    write_atomic(
        &dir.join("branch.csv"),
        &w.into_inner().map_err(|e| e.to_string())?,
    )?;
    let specials: Vec<serde_json::Value> = cycle_specials(&job.sys, b)
        .iter()
        .zip(rows.iter().filter(|r| !r.kind.is_empty()))
        .map(|(s, r)| {
            let q = &b.points[r.pt];
            serde_json::json!({
                "type": s.kind, "pt": r.pt, "omega": s.omega, "mu_o": s.mu_o,
                "period": s.period, "critical_multipliers": s.critical_multipliers,
                "located": s.located,
                "multipliers": q.info.floquet.multipliers, "p": q.p, "u": q.u,
            })
        })
        .collect();
    let json = serde_json::json!({
        "kind": "cycles",
        "model": if job.full.is_some() { "full" } else { "rigid" },
        "param": job.sys.param.name(),
        "range": [job.range.0, job.range.1],
        "parameters": params_json(&job.sys.base),
        "params_exact": job.sys.base,
        "settings": job.settings,
        "end": b.end,
        "kinks": b.kinks,
        "fixed_amplitude_points": b.fixed_amplitude,
        "points": b.points.len(),
        "special_points": specials,
    });
    write_json(&dir.join("branch.json"), &json)
}

fn plot_branch(dir: &Path, rows: &[CycleRow], job: &CyclesJob) -> Result<(), String> {
    let x: Vec<f64> = rows
        .iter()
        .map(|r| {
            if job.sys.param == CycleParam::Omega {
                r.omega
            } else {
                r.mu_o
            }
        })
        .collect();
    let xname = match job.sys.param {
        CycleParam::Omega => "Ω (non-dimensional)",
        CycleParam::MuO => "μ₀ (non-dimensional)",
    };
    type Q = (&'static str, fn(&CycleRow) -> f64);
    let mut quantities: Vec<Q> = vec![
        ("twist amplitude (rad)", |r| r.amplitude_theta),
        ("min F_n over the orbit (non-dimensional)", |r| r.f_n_min),
        ("largest |multiplier| (non-dimensional)", |r| {
            r.max_multiplier
        }),
    ];
    // The full model's partial rub: the fraction of the period in contact (1 throughout
    // in the rigid model, so not drawn there).
    if job.full.is_some() {
        quantities.push(("time in contact / period (non-dimensional)", |r| {
            r.contact_fraction
        }));
    }
    let mut panels = Vec::new();
    for (yname, get) in quantities {
        let y: Vec<f64> = rows.iter().map(get).collect();
        let mut panel = Panel::new(yname.to_string(), xname, yname);
        let stable: Vec<bool> = rows.iter().map(|r| r.stable).collect();
        panel.series = stability_runs(&x, &y, &stable);
        let sp: Vec<(String, f64, f64, String)> = (0..rows.len())
            .filter(|&i| !rows[i].kind.is_empty())
            .map(|i| (rows[i].kind.to_string(), x[i], y[i], format!("{:.4}", x[i])))
            .collect();
        panel.series.extend(special_series(&sp, false));
        panel.legend_outside = true;
        panels.push(panel);
    }
    let fig = Figure {
        title: format!(
            "Cycles of the {} (exact {} friction) continued in {} (ζ_t = {}, μ₀ = {})",
            match job.full {
                Some(_) => format!("full model, κ = {:e}", job.sys.base.kappa),
                None => "rigid model".to_string(),
            },
            match job.sys.base.friction.law {
                jeffcott::FrictionLaw::Coulomb { .. } => "Coulomb",
                jeffcott::FrictionLaw::Cubic { .. } => "cubic",
            },
            job.sys.param.name(),
            job.sys.base.zeta_t,
            job.sys.base.mu_o()
        ),
        panels,
        layout: (3, 1),
        size: (1200, 1300),
    };
    save_figure(&fig, &dir.join("branch"))
        .map(|_| ())
        .map_err(|e| e.to_string())
}
