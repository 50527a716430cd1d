//! `jeffcott continue backward-whirl`: the backward-whirl cycle of the rigid model with
//! exact friction continued in `--param omega|mu_o` over `--range A:B` (from A towards B;
//! `jeffcott::continuation::backward::branch`), or the doubled cycle switched onto at a
//! period doubling of an earlier branch (`--from-branch D --at PD|PD:N`:
//! `jeffcott::continuation::backward::doubling`); writes `branch.csv`, `branch.json` and
//! `branch.png`/`.svg`.

use crate::continue_cmd::{parse_range, special_series, stability_runs, CommonArgs, ParamArg};
use crate::output::{write_atomic, write_json};
use crate::params_args::{build_params, params_json, read_config, ParamArgs, ParamConfig};
use crate::plot::{save_figure, Figure, Panel};
use crate::sweep::check_out_dir;
use clap::Args;
use jeffcott::continuation::backward::branch::{
    backward_rows, continue_backward, BackwardBranch, BackwardRow,
};
use jeffcott::continuation::backward::doubling::{
    continue_backward_at_pd, parse_at, BranchFile, PdPoint,
};
use jeffcott::continuation::periodic::CycleParam;
use jeffcott::continuation::Settings;
use jeffcott::{Params, SignModel};
use std::path::{Path, PathBuf};

/// Options of `jeffcott continue backward-whirl`.
#[derive(Args, Clone, Debug)]
#[command(allow_negative_numbers = true)]
pub struct BackwardArgs {
    /// The continued parameter
    #[arg(long, value_enum, default_value = "omega")]
    pub param: ParamArg,
    /// A:B, from A towards B (the branch starts at the cycle the rolling start reaches at A;
    /// with --from-branch, the bounds of the doubled branch, which must contain the PD)
    #[arg(long, allow_hyphen_values = true)]
    pub range: String,
    /// Start on the doubled cycle at a period doubling of the backward-whirl branch in this
    /// directory (its branch.json; with --at; the branch's parameters and --param are used,
    /// parameter options are refused)
    #[arg(long = "from-branch")]
    pub from_branch: Option<PathBuf>,
    /// The period doubling of --from-branch to switch at: PD (the first) or PD:N (the N-th)
    #[arg(long)]
    pub at: Option<String>,
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub params: ParamArgs,
}

/// A checked job.
pub struct BackwardJob {
    /// Parameters (exact friction).
    pub params: Params,
    /// The continued one.
    pub param: CycleParam,
    /// From, towards.
    pub range: (f64, f64),
    /// Engine settings.
    pub settings: Settings,
    /// With --from-branch: the period doubling switched at, and its `--at`.
    pub switch: Option<(PdPoint, String)>,
}

/// Parse and validate (no files touched).
pub fn prepare(a: &BackwardArgs) -> Result<BackwardJob, String> {
    let range = parse_range("--range", &a.range)?;
    let cfg = match &a.common.config {
        Some(p) => read_config(p)?,
        None => ParamConfig::default(),
    };
    let switch = match (&a.from_branch, &a.at) {
        (Some(dir), Some(at)) => Some((read_pd(dir, parse_at(at)?)?, at.clone())),
        (Some(_), None) => return Err("--from-branch needs --at (PD or PD:N)".into()),
        (None, Some(_)) => return Err("--at applies to --from-branch only".into()),
        (None, None) => None,
    };
    let given = a.params.options() != jeffcott::options::ParamOptions::default()
        || a.common.config.is_some();
    let params = match &switch {
        Some(_) if given => {
            return Err(
                "--from-branch takes the branch's parameters: do not give parameter \
                        options or --config with it"
                    .into(),
            )
        }
        Some((pd, _)) => pd.base,
        None => build_params(&a.params, Some(&cfg))?,
    };
    if params.friction.sign != SignModel::Exact {
        return Err(
            "continue backward-whirl needs exact friction (--friction-mode exact, the default): \
             the cycles' stick and slip segments are the modes of the set-valued law"
                .into(),
        );
    }
    let param = match (&switch, a.param) {
        (Some((pd, _)), _) => pd.param,
        (None, ParamArg::Omega) => CycleParam::Omega,
        (None, ParamArg::MuO) => CycleParam::MuO,
    };
    for v in [range.0, range.1] {
        let (w, m) = match param {
            CycleParam::Omega => (v, params.mu_o()),
            CycleParam::MuO => (params.omega, v),
        };
        jeffcott::maps::MapBase::new(params)
            .at(w, m)
            .validate()
            .map_err(|e| format!("--range: {e}"))?;
    }
    if let Some((pd, _)) = &switch {
        pd.check_range(range)?;
    }
    let settings = backward_settings(&a.common, 400)?;
    Ok(BackwardJob {
        params,
        param,
        range,
        settings,
        switch,
    })
}

/// The `n`-th PD of the backward-whirl branch in `dir` (its branch.json).
fn read_pd(dir: &Path, n: usize) -> Result<PdPoint, String> {
    let path = dir.join("branch.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("--from-branch: cannot read {}: {e}", path.display()))?;
    let file: BranchFile = serde_json::from_str(&text).map_err(|e| {
        format!(
            "--from-branch: {} is not a backward-whirl branch.json: {e}",
            path.display()
        )
    })?;
    file.pd_point(n, &dir.display().to_string())
}

/// The continuation settings of the backward-whirl branches and curves: the library's
/// cycle settings ([`jeffcott::options::ContinuationOptions::cycle_settings`]: `ds` 0.02,
/// `ds_max` 0.1 and Newton tolerances 1e-9 where unset, the Python package's too), with
/// `max_points` as given, else `max_points`.
pub fn backward_settings(c: &CommonArgs, max_points: usize) -> Result<Settings, String> {
    let mut o = c.options();
    o.max_points = o.max_points.or(Some(max_points));
    o.cycle_settings()
}

/// Parse and validate without running.
pub fn check(a: &BackwardArgs) -> Result<(), String> {
    prepare(a).map(|_| ())
}

/// Run `jeffcott continue backward-whirl`.
pub fn run(a: &BackwardArgs) -> Result<(), String> {
    let job = prepare(a)?;
    check_out_dir(&a.common.out, a.common.force)?;
    let b = match &job.switch {
        Some((pd, _)) => continue_backward_at_pd(pd, job.range, &job.settings, 40),
        None => continue_backward(
            &job.params,
            job.param,
            job.range.0,
            job.range.1,
            &job.settings,
            40,
        ),
    }
    .map_err(|e| format!("continue backward-whirl: {e}"))?;
    let rows = backward_rows(&b);
    write_branch(&a.common.out, &b, &rows, &job)?;
    if !a.common.no_plots {
        plot_branch(&a.common.out, &rows, &job)?;
    }
    for r in rows.iter().filter(|r| !r.kind.is_empty()) {
        println!(
            "{:<3} omega = {:.8}, mu_o = {:.8}, period = {:.8}, {}",
            r.kind, r.omega, r.mu_o, r.period, r.motion
        );
    }
    Ok(())
}

fn write_branch(
    dir: &Path,
    b: &BackwardBranch,
    rows: &[BackwardRow],
    job: &BackwardJob,
) -> Result<(), String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| e.to_string())?;
    }
    write_atomic(
        &dir.join("branch.csv"),
        &w.into_inner().map_err(|e| e.to_string())?,
    )?;
    let specials: Vec<serde_json::Value> = rows
        .iter()
        .filter(|r| !r.kind.is_empty())
        .map(|r| {
            let q = &b.points[r.pt];
            serde_json::json!({
                "type": r.kind, "pt": r.pt, "omega": r.omega, "mu_o": r.mu_o,
                "motion": r.motion, "period": r.period, "stick_fraction": r.stick_fraction,
                "f_n_min": r.f_n_min, "multipliers": q.info.floquet.nontrivial(),
                "modes": q.info.modes, "p": q.p, "u": q.u, "stick_start": q.stick_start,
            })
        })
        .collect();
    let json = serde_json::json!({
        "kind": "backward-whirl",
        "model": "rigid",
        "friction": "exact",
        "param": job.param.name(),
        "range": [job.range.0, job.range.1],
        "parameters": params_json(&job.params),
        "params_exact": job.params,
        "settings": job.settings,
        "switched_at": job.switch.as_ref().map(|(pd, at)| serde_json::json!({
            "at": at, "p": pd.p, "turns": pd.turns, "period": pd.u[4],
        })),
        "turns": b.turns,
        "end": b.end,
        "pieces": b.pieces,
        "sequence_changes": b.sequence_changes,
        "points": b.points.len(),
        "special_points": specials,
    });
    write_json(&dir.join("branch.json"), &json)
}

fn plot_branch(dir: &Path, rows: &[BackwardRow], job: &BackwardJob) -> Result<(), String> {
    let x: Vec<f64> = rows
        .iter()
        .map(|r| match job.param {
            CycleParam::Omega => r.omega,
            CycleParam::MuO => r.mu_o,
        })
        .collect();
    let xname = match job.param {
        CycleParam::Omega => "Ω (non-dimensional)",
        CycleParam::MuO => "μ₀ (non-dimensional)",
    };
    type Q = (&'static str, fn(&BackwardRow) -> f64);
    let quantities: [Q; 3] = [
        ("stick fraction of the period (non-dimensional)", |r| {
            r.stick_fraction
        }),
        ("min F_n over the orbit (non-dimensional)", |r| r.f_n_min),
        ("largest |multiplier| (non-dimensional)", |r| {
            r.max_multiplier
        }),
    ];
    let stable: Vec<bool> = rows.iter().map(|r| r.stable).collect();
    let mut panels = Vec::new();
    for (yname, get) in quantities {
        let y: Vec<f64> = rows.iter().map(get).collect();
        let mut panel = Panel::new(yname.to_string(), xname, yname);
        panel.series = stability_runs(&x, &y, &stable);
        let sp: Vec<(String, f64, f64, String)> = (0..rows.len())
            .filter(|&i| !rows[i].kind.is_empty())
            .map(|i| (rows[i].kind.clone(), x[i], y[i], format!("{:.4}", x[i])))
            .collect();
        panel.series.extend(special_series(&sp, false));
        panel.legend_outside = true;
        panels.push(panel);
    }
    let what = match &job.switch {
        Some((pd, at)) => format!(
            "Doubled backward whirl ({} turns, switched at {at}, {} = {:.6})",
            2 * pd.turns,
            match job.param {
                CycleParam::Omega => "Ω",
                CycleParam::MuO => "μ₀",
            },
            pd.p
        ),
        None => "Backward whirl".to_string(),
    };
    let fig = Figure {
        title: format!(
            "{what} of the rigid model (exact friction) continued in {} (ζ_t = {}, μ₀ = {}, Ω = {})",
            job.param.name(),
            job.params.zeta_t,
            job.params.mu_o(),
            job.params.omega
        ),
        panels,
        layout: (3, 1),
        size: (1200, 1300),
    };
    save_figure(&fig, &dir.join("branch"))
        .map(|_| ())
        .map_err(|e| e.to_string())
}
