//! `jeffcott figures`: every figure of the paper from one command, each as the same
//! subcommand a user would run (so a figure's data and picture are exactly what
//! `jeffcott map ...`, `jeffcott simulate ...` write), plus `REPRODUCTION.md` and timings.
//! A figure the paper draws as one picture of several runs is then composed from the files
//! those runs wrote: Fig. 3's four laws in `fig3/fig3.png`, `.svg` and `fig3_curves.csv`
//! (columns `law, curve, omega, mu_o`; see [`crate::fig3_composite`]).
//!
//! `--resume` continues an interrupted run: the maps and bifurcation sweeps (all the time
//! at full resolution) go on from their checkpoints, so no finished cell is computed again.

use crate::cli::Failure;
use crate::out_dir::{prepare_out_dir, OutMode};
use crate::output::write_atomic;
use crate::sweep::remove_if_exists;
use clap::Args;
use jeffcott::reproduction::{claims, Claim, Verdict};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of `jeffcott figures`.
#[derive(Args, Clone, Debug)]
#[command(allow_negative_numbers = true)]
pub struct FiguresArgs {
    /// Output directory (one folder per figure)
    #[arg(long)]
    pub out: PathBuf,
    /// Coarse grids (for CI: under a minute on 2 cores)
    #[arg(long)]
    pub quick: bool,
    /// Only these figures, comma separated (e.g. 3,6)
    #[arg(long, value_delimiter = ',', value_parser = crate::dynamics_args::whole_at_least::<u32>(1))]
    pub only: Option<Vec<u32>>,
    /// Do not write REPRODUCTION.md
    #[arg(long = "no-report")]
    pub no_report: bool,
    /// Write over an existing, non-empty output directory (every run with --force)
    #[arg(long)]
    pub force: bool,
    /// Continue an interrupted `jeffcott figures` in --out (same options): every map and
    /// bifurcation sweep goes on from its checkpoint (a finished one is kept as it is), the
    /// other runs (seconds each) are redone
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
}

/// One subcommand run of a figure: its folder under the figure's folder and its arguments.
struct Run {
    dir: &'static str,
    args: Vec<String>,
}

/// A figure: its number, the runs that make it, and what is built from the runs' files
/// once they are all written (in the figure's folder, given the runs' folder names).
struct Recipe {
    fig: u32,
    runs: Vec<Run>,
    compose: Option<Compose>,
}

/// Builds a figure's composite from its runs' outputs: `(figure folder, run folders)`,
/// returns the files written.
type Compose = fn(&Path, &[&str]) -> Result<Vec<PathBuf>, String>;

fn run(dir: &'static str, args: &str) -> Run {
    Run {
        dir,
        args: args.split_whitespace().map(str::to_string).collect(),
    }
}

/// The figures. Full resolution: maps of Figs. 3, 5, 6, 8 on 400 x 400 cells; quick: coarse.
fn recipes(quick: bool) -> Vec<Recipe> {
    let g3 = if quick {
        "--omega 0.5:4:36 --mu-o 0:1:21"
    } else {
        "--omega 0.5:4:400 --mu-o 0:1:400"
    };
    let g5 = if quick {
        "--omega 0:1:21 --mu-o 0.005:1:21"
    } else {
        "--omega 0:1:400 --mu-o 0.005:1:400"
    };
    let g6 = if quick {
        "--omega 0.5:4:15 --mu-o 0:1:11"
    } else {
        "--omega 0.5:4:400 --mu-o 0:1:400"
    };
    let n7 = if quick { 36 } else { 200 };
    let g9 = if quick {
        "--omega 0.1:2:10:log --mu-o 0.01:0.3:6"
    } else {
        "--omega 0.1:10:200:log --mu-o 0.005:0.3:100"
    };
    // Fig. 9's boundary curves over the map's box.
    let c9 = if quick {
        "--mu-o 0.01:0.3 --omega 0.1:2"
    } else {
        "--mu-o 0.005:0.3 --omega 0.1:10"
    };
    let t4 = if quick {
        "--t-end 20 --transient 0"
    } else {
        "--t-end 200 --transient 0"
    };
    // Fig. 4's basins over (x, y'): the 101 x 101 plane; quick: 11 x 11 of it.
    let b4 = if quick {
        "--x -1.5:1.5:11 --dy -25:25:11"
    } else {
        "--x -1.5:1.5:101 --dy -25:25:101"
    };
    let t4f = if quick {
        "--t-end 20 --transient 0"
    } else {
        "--t-end 60 --transient 0"
    };
    vec![
        Recipe { fig: 2, compose: None, runs: vec![run("friction", "friction")] },
        Recipe {
            fig: 3,
            compose: Some(crate::fig3_composite::write_fig3_composite),
            runs: vec![
                run("coulomb", &format!("map forward-whirl --friction coulomb {g3}")),
                run("cubic-vm-0.5", &format!("map forward-whirl --friction cubic --v-m 0.5 {g3}")),
                run("cubic-vm-0.25", &format!("map forward-whirl --friction cubic --v-m 0.25 {g3}")),
                run("cubic-vm-0.1", &format!("map forward-whirl --friction cubic --v-m 0.1 {g3}")),
            ],
        },
        Recipe {
            fig: 4,
            compose: None,
            runs: vec![
                run("backward-whirl", &format!("simulate --omega 2 --mu-o 0.6 --state 1.001,0,0,0,-20,0 {t4}")),
                run("free-whirl", &format!("simulate --omega 2 --mu-o 0.6 --state=-0.6553,-0.0873,0,0.1746,-1.3106,0 {t4}")),
                run(
                    "forward-whirl-departure",
                    &format!(
                        "simulate --omega 2 --mu-o 0.6 --state=-0.2354,-0.9722,-0.0351,1.9444,-0.4708,0 {t4f}"
                    ),
                ),
                run("basins", &format!("basins --model full --omega 2 --mu-o 0.6 --plane x,dy {b4}")),
            ],
        },
        Recipe { fig: 5, compose: None, runs: vec![run("bartha", &format!("map backward-whirl-bound {g5}"))] },
        Recipe {
            fig: 6,
            compose: None,
            runs: vec![
                run("a-zeta-t-0", &format!("map forward-whirl-torsion --friction coulomb --zeta-t 0 {g6}")),
                run("b-zeta-t-0.01", &format!("map forward-whirl-torsion --friction coulomb --zeta-t 0.01 {g6}")),
            ],
        },
        Recipe {
            fig: 7,
            compose: None,
            runs: vec![
                run(
                    "a-zeta-t-0-mu-0.35",
                    &format!("bifurcation --zeta-t 0 --mu-o 0.35 --param omega --range 1:3:{n7} --direction down --continuation"),
                ),
                run(
                    "b-zeta-t-0.01-mu-0.10",
                    &format!("bifurcation --zeta-t 0.01 --mu-o 0.1 --param omega --range 1.5:3:{n7} --direction up --continuation"),
                ),
            ],
        },
        Recipe {
            fig: 8,
            compose: None,
            runs: vec![
                run("zeta-t-0.01", &format!("map forward-whirl-torsion --friction cubic --v-m 1 --zeta-t 0.01 {g6}")),
                run("zeta-t-0.1", &format!("map forward-whirl-torsion --friction cubic --v-m 1 --zeta-t 0.1 {g6}")),
            ],
        },
        Recipe {
            fig: 9,
            compose: Some(crate::fig9_composite::write_fig9_composite),
            runs: vec![
                run("backward-whirl", &format!("map backward-whirl {g9}")),
                run("curves", &format!("continue backward-whirl-curves {c9}")),
            ],
        },
        Recipe {
            fig: 10,
            compose: None,
            runs: vec![
                run("stick-slip", "cycle --omega 0.66 --mu-o 0.054"),
                run("pure-stick", "cycle --omega 7.98 --mu-o 0.05"),
            ],
        },
    ]
}

/// The report as Markdown.
pub fn reproduction_markdown(claims: &[Claim]) -> String {
    let mut s = String::from(
        "# Reproduction of Vlajic, Champneys and Balachandran\n\n\
         Generated by `jeffcott figures` (`jeffcott::reproduction::claims`); do not edit by hand.\n\
         Each row is one of the paper's claims as a short fact, beside what jeffcott computes.\n\
         The numbers do not depend on the figures' grid resolution: boundary curves are solved\n\
         to 1e-10, stability comes from eigenvalues, and region counts come from fixed lattices.\n\n\
         | fig. | the paper | jeffcott | verdict |\n|---|---|---|---|\n",
    );
    for c in claims {
        let verdict = match c.verdict {
            Verdict::Agrees => "agrees",
            Verdict::Differs => "**differs**",
        };
        let cell = |t: &str| t.replace('|', "\\|");
        s.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            c.figure,
            cell(&c.paper),
            cell(&c.computed),
            verdict
        ));
    }
    let diffs: Vec<&Claim> = claims
        .iter()
        .filter(|c| c.verdict == Verdict::Differs)
        .collect();
    if !diffs.is_empty() {
        s.push_str("\n## Differences and their reasons\n\n");
        for c in diffs {
            s.push_str(&format!(
                "- **Fig. {}**: {} — {}.\n",
                c.figure,
                c.paper,
                c.reason.as_deref().unwrap_or("no reason recorded")
            ));
        }
    }
    s
}

/// The files of `figures` itself in `--out` (the figures are in their folders).
const OWN_FILES: [&str; 2] = ["figures.json", "REPRODUCTION.md"];

/// The command line of each run (with its `--out` and the flag the output-directory rule
/// of [`crate::out_dir`] asks for), in order, as `(figure, run folder, arguments)`.
fn command_lines(a: &FiguresArgs, selected: &[Recipe]) -> Vec<(u32, &'static str, Vec<String>)> {
    let mut lines = Vec::new();
    for r in selected {
        for run in &r.runs {
            let dir = a.out.join(format!("fig{}", r.fig)).join(run.dir);
            let mut args = run.args.clone();
            // `figures --force` writes over DIR: so do its runs. Resuming: a sweep (it has
            // its record, `NAME.sweep.json`) goes on from its checkpoint, or stays as it is
            // if finished; any other run started before is redone.
            let started = !crate::out_dir::is_empty_dir(&dir);
            if a.resume && started && crate::sweep::sweep_name_in(&dir).is_ok() {
                args.push("--resume".into());
            } else if a.force || (a.resume && started) {
                args.push("--force".into());
            }
            args.push("--out".into());
            args.push(dir.display().to_string());
            lines.push((r.fig, run.dir, args));
        }
    }
    lines
}

/// Run the subcommand; `dispatch` runs one `jeffcott` command line (without the program
/// name). Every run's command line is checked before the first one starts, so a bad one
/// fails at once rather than after the other figures.
pub fn run_figures(
    a: &FiguresArgs,
    dispatch: &dyn Fn(&[String]) -> Result<(), Failure>,
) -> Result<(), Failure> {
    if let Some(o) = &a.only {
        let known: Vec<u32> = recipes(a.quick).iter().map(|r| r.fig).collect();
        if let Some(bad) = o.iter().find(|f| !known.contains(f)) {
            return Err(format!(
                "invalid --only: figure {bad} is not produced; available: {}",
                known
                    .iter()
                    .map(|f| f.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            )
            .into());
        }
    }
    let mode = OutMode::from_flags(a.force, a.resume);
    prepare_out_dir(&a.out, mode, true, &OWN_FILES)?;
    if a.resume {
        // The summary of the run being resumed is stale until this run ends.
        remove_if_exists(&a.out.join("figures.json"))?;
    }
    let selected: Vec<Recipe> = recipes(a.quick)
        .into_iter()
        .filter(|r| a.only.as_ref().is_none_or(|o| o.contains(&r.fig)))
        .collect();
    let lines = command_lines(a, &selected);
    for (fig, dir, args) in &lines {
        let argv = std::iter::once("jeffcott".to_string()).chain(args.iter().cloned());
        crate::cli::check(&argv.collect::<Vec<_>>())
            .map_err(|e| format!("Fig. {fig} ({dir}): jeffcott {}: {e}", args.join(" ")))?;
    }
    let mut timings = serde_json::Map::new();
    let total = Instant::now();
    for r in &selected {
        let start = Instant::now();
        for (_, dir, args) in lines.iter().filter(|l| l.0 == r.fig) {
            eprintln!(
                "jeffcott figures: Fig. {}: jeffcott {}",
                r.fig,
                args.join(" ")
            );
            dispatch(args).map_err(|e| e.context(&format!("Fig. {} ({dir})", r.fig)))?;
        }
        if let Some(compose) = r.compose {
            let dirs: Vec<&str> = r.runs.iter().map(|run| run.dir).collect();
            let fig_dir = a.out.join(format!("fig{}", r.fig));
            let written = compose(&fig_dir, &dirs).map_err(|e| format!("Fig. {}: {e}", r.fig))?;
            eprintln!(
                "jeffcott figures: Fig. {}: composite of {} -> {}",
                r.fig,
                dirs.join(", "),
                written
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        timings.insert(
            format!("fig{}", r.fig),
            start.elapsed().as_secs_f64().into(),
        );
    }
    if !a.no_report {
        let start = Instant::now();
        let md = reproduction_markdown(&claims());
        write_atomic(&a.out.join("REPRODUCTION.md"), md.as_bytes())?;
        timings.insert("report".into(), start.elapsed().as_secs_f64().into());
    }
    timings.insert("total".into(), total.elapsed().as_secs_f64().into());
    let summary =
        serde_json::json!({ "quick": a.quick, "resumed": a.resume, "wall_time_s": timings });
    write_atomic(
        &a.out.join("figures.json"),
        serde_json::to_string_pretty(&summary)
            .map_err(|e| e.to_string())?
            .as_bytes(),
    )?;
    Ok(())
}

/// Where the committed report lives, relative to the workspace root.
pub fn committed_report(workspace: &Path) -> PathBuf {
    workspace.join("docs").join("REPRODUCTION.md")
}
