//! `jeffcott continue backward-whirl-cascade`: the backward whirl's period-1 branch along
//! `--param` over `--range A:B`, the doubled branches switched onto at its period doublings
//! and theirs, down to `--depth` doublings, and the intervals where stable cycles coexist
//! (`jeffcott::continuation::backward::cascade`). Writes `branches.csv` (every branch's
//! rows: `branch`, `parent`, `turns`, then branch.csv's columns), `segments.csv` (`branch`,
//! `turns`, `from`, `to`: where a branch is stable), `coexistence.csv` (`from`, `to`,
//! `turns` and `branches`, `;`-separated: the distinct stable cycles present),
//! `cascade.json` and `cascade.png`/`.svg`.

use crate::continue_backward::{prepare, BackwardArgs, BackwardJob};
use crate::continue_cmd::{special_series, CommonArgs, ParamArg};
use crate::output::{write_atomic, write_json};
use crate::params_args::{params_json, ParamArgs};
use crate::plot::{save_figure, Figure, Panel, Series};
use crate::sweep::check_out_dir;
use clap::Args;
use jeffcott::continuation::backward::branch::{backward_rows, BackwardRow};
use jeffcott::continuation::backward::cascade::{backward_cascade, check_options, Cascade};
use jeffcott::continuation::periodic::CycleParam;
use serde::Serialize;
use std::path::Path;

/// Options of `jeffcott continue backward-whirl-cascade`.
#[derive(Args, Clone, Debug)]
#[command(allow_negative_numbers = true)]
pub struct CascadeArgs {
    /// The continued parameter
    #[arg(long, value_enum, default_value = "omega")]
    pub param: ParamArg,
    /// A:B, from A towards B (the period-1 branch starts at the cycle the rolling start
    /// reaches at A; every branch stays within the range)
    #[arg(long, allow_hyphen_values = true)]
    pub range: String,
    /// Period doublings followed from the period-1 branch (1 to 6)
    #[arg(long, default_value_t = 3)]
    pub depth: usize,
    /// Largest number of branches (1 to 64)
    #[arg(long = "max-branches", default_value_t = 16)]
    pub max_branches: usize,
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub params: ParamArgs,
}

fn job(a: &CascadeArgs) -> Result<BackwardJob, String> {
    check_options(a.depth, a.max_branches)?;
    prepare(&BackwardArgs {
        param: a.param,
        range: a.range.clone(),
        from_branch: None,
        at: None,
        common: a.common.clone(),
        params: a.params.clone(),
    })
}

/// Parse and validate without running.
pub fn check(a: &CascadeArgs) -> Result<(), String> {
    job(a).map(|_| ())
}

/// Run `jeffcott continue backward-whirl-cascade`.
pub fn run(a: &CascadeArgs) -> Result<(), String> {
    let job = job(a)?;
    check_out_dir(&a.common.out, a.common.force)?;
    let c = backward_cascade(
        &job.params,
        job.param,
        job.range,
        a.depth,
        &job.settings,
        a.max_branches,
    )
    .map_err(|e| format!("continue backward-whirl-cascade: {e}"))?;
    let rows: Vec<Vec<BackwardRow>> = c
        .branches
        .iter()
        .map(|b| backward_rows(&b.branch))
        .collect();
    write_files(&a.common.out, &c, &job, a)?;
    if !a.common.no_plots {
        plot(&a.common.out, &c, &rows, &job)?;
    }
    for b in &c.branches {
        println!(
            "branch {}: {} turns{}, {} points, end {}",
            b.index,
            b.branch.turns,
            b.switched_at
                .map(|p| format!(" (switched at PD {} = {p:.8})", job.param.name()))
                .unwrap_or_default(),
            b.branch.points.len(),
            serde_json::to_string(&b.branch.end).unwrap_or_default()
        );
    }
    for x in &c.coexistence {
        println!(
            "coexistence {} = {:.8}..{:.8}: stable cycles of {} turns",
            job.param.name(),
            x.from,
            x.to,
            x.turns
                .iter()
                .map(|t| t.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    for f in &c.failures {
        println!(
            "not switched at PD {:.8} of branch {}: {}",
            f.at, f.branch, f.reason
        );
    }
    Ok(())
}

fn csv_bytes<T: Serialize>(rows: impl IntoIterator<Item = T>) -> Result<Vec<u8>, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| e.to_string())?;
    }
    w.into_inner().map_err(|e| e.to_string())
}

fn write_files(dir: &Path, c: &Cascade, job: &BackwardJob, a: &CascadeArgs) -> Result<(), String> {
    write_atomic(&dir.join("branches.csv"), &csv_bytes(c.rows())?)?;
    write_atomic(&dir.join("segments.csv"), &csv_bytes(&c.segments)?)?;
    write_atomic(
        &dir.join("coexistence.csv"),
        &csv_bytes(c.coexistence_rows())?,
    )?;
    let json = serde_json::json!({
        "kind": "backward-whirl-cascade",
        "model": "rigid",
        "friction": "exact",
        "param": job.param.name(),
        "range": [job.range.0, job.range.1],
        "depth": a.depth,
        "max_branches": a.max_branches,
        "parameters": params_json(&job.params),
        "params_exact": job.params,
        "settings": job.settings,
        "branches": c.summaries(),
        "segments": c.segments,
        "coexistence": c.coexistence,
        "failures": c.failures,
    });
    write_json(&dir.join("cascade.json"), &json)
}

/// Branch colours (matplotlib's tab10), cycled.
const COLORS: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (148, 103, 189),
    (255, 127, 14),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

fn plot(
    dir: &Path,
    c: &Cascade,
    rows: &[Vec<BackwardRow>],
    job: &BackwardJob,
) -> Result<(), String> {
    let xv = |r: &BackwardRow| match job.param {
        CycleParam::Omega => r.omega,
        CycleParam::MuO => r.mu_o,
    };
    let xname = match job.param {
        CycleParam::Omega => "Ω (non-dimensional)",
        CycleParam::MuO => "μ₀ (non-dimensional)",
    };
    type Q = (&'static str, fn(&BackwardRow) -> f64);
    let quantities: [Q; 2] = [
        ("min F_n over the orbit (non-dimensional)", |r| r.f_n_min),
        ("period T per turn (non-dimensional)", |r| r.period),
    ];
    let mut panels = Vec::new();
    for (qi, (yname, get)) in quantities.into_iter().enumerate() {
        let mut panel = Panel::new(yname.to_string(), xname, yname);
        let mut sp = Vec::new();
        for (b, rs) in c.branches.iter().zip(rows) {
            let color = COLORS[b.index % COLORS.len()];
            let per_turn = if qi == 1 { b.branch.turns as f64 } else { 1.0 };
            let (x, y): (Vec<f64>, Vec<f64>) =
                rs.iter().map(|r| (xv(r), get(r) / per_turn)).unzip();
            let stable: Vec<bool> = rs.iter().map(|r| r.stable).collect();
            let name = format!(
                "branch {}: {} turn{}{}",
                b.index,
                b.branch.turns,
                if b.branch.turns == 1 { "" } else { "s" },
                b.switched_at
                    .map(|p| format!(", from PD at {p:.5}"))
                    .unwrap_or_default()
            );
            let mut first = true;
            let mut start = 0;
            for i in 1..=x.len() {
                if i == x.len() || stable[i] != stable[start] {
                    let end = i.min(x.len() - 1);
                    let (xs, ys) = (x[start..=end].to_vec(), y[start..=end].to_vec());
                    let label = if first && stable[start] {
                        name.clone()
                    } else {
                        String::new()
                    };
                    if stable[start] {
                        first = false;
                    }
                    let s = if stable[start] {
                        Series::line(label, xs, ys)
                    } else {
                        Series::dashed("", xs, ys)
                    };
                    panel.series.push(s.color(color));
                    start = end;
                }
            }
            if first {
                // No stable stretch: the branch named on its dashed line.
                if let Some(s) = panel.series.iter_mut().rev().find(|s| s.label.is_empty()) {
                    s.label = format!("{name} (unstable)");
                }
            }
            for (i, r) in rs.iter().enumerate() {
                if !r.kind.is_empty() && r.kind != "EP" {
                    sp.push((r.kind.clone(), x[i], y[i], format!("{:.4}", x[i])));
                }
            }
        }
        panel.series.extend(special_series(&sp, false));
        // Each coexistence interval as a black bar along the bottom of the panel.
        let y0 = panel
            .series
            .iter()
            .flat_map(|s| s.y.iter().copied())
            .filter(|y| y.is_finite())
            .fold(f64::INFINITY, f64::min);
        for x in &c.coexistence {
            let label = format!(
                "coexistence of {} turns: {:.5}..{:.5}",
                x.turns
                    .iter()
                    .map(|t| t.to_string())
                    .collect::<Vec<_>>()
                    .join(" and "),
                x.from,
                x.to
            );
            panel
                .series
                .push(Series::line(label, vec![x.from, x.to], vec![y0, y0]).color((0, 0, 0)));
        }
        panel.legend_outside = true;
        panels.push(panel);
    }
    let fig = Figure {
        title: format!(
            "Backward whirl: the period-doubling cascade in {} (rigid model, exact friction, ζ_t = {}, {}); solid stable, dashed unstable",
            match job.param {
                CycleParam::Omega => "Ω",
                CycleParam::MuO => "μ₀",
            },
            job.params.zeta_t,
            match job.param {
                CycleParam::Omega => format!("μ₀ = {}", job.params.mu_o()),
                CycleParam::MuO => format!("Ω = {}", job.params.omega),
            }
        ),
        panels,
        layout: (2, 1),
        size: (1300, 1100),
    };
    save_figure(&fig, &dir.join("cascade"))
        .map(|_| ())
        .map_err(|e| e.to_string())
}
