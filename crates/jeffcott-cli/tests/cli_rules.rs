//! The rules every subcommand follows (issue 11, section 3): negative option values reach
//! the range checks; one output-directory rule (refuse a non-empty `--out`, `--force`
//! replaces, a file or an unwritable directory refused up front); a command that cannot
//! produce its result exits 1 with the reason on stderr; config errors at their own line;
//! `--help` says what actually runs.

use clap::CommandFactory;
use jeffcott_cli::cli::Cli;
use std::process::{Command, Output};

fn jeffcott(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jeffcott"))
        .args(args)
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn ok(args: &[&str]) -> Output {
    let o = jeffcott(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    o
}

/// Exit status `code`, and stderr contains every one of `want`.
fn fails(args: &[&str], code: i32, want: &[&str]) -> String {
    let o = jeffcott(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
    for w in want {
        assert!(err.contains(w), "{args:?}: expected {w:?} in {err}");
    }
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    err
}

/// Options that take a numeric value, by subcommand, read off the parser itself (so a new
/// option is covered too): `(subcommand, option long name, is a grid A:B:N)`.
fn numeric_options() -> Vec<(String, String, bool)> {
    use std::any::TypeId;
    let numeric = [
        TypeId::of::<f64>(),
        TypeId::of::<u64>(),
        TypeId::of::<usize>(),
        TypeId::of::<u32>(),
    ];
    let grids = [
        ("map", "omega"),
        ("map", "mu-o"),
        ("friction", "v"),
        ("bifurcation", "range"),
    ];
    let mut out = Vec::new();
    for sub in Cli::command().get_subcommands() {
        for arg in sub.get_arguments() {
            let Some(long) = arg.get_long() else { continue };
            // Initial states are lists whose values may be negative.
            if long == "state" || !arg.get_action().takes_values() {
                continue;
            }
            let grid = grids.contains(&(sub.get_name(), long));
            let t = arg.get_value_parser().type_id();
            if grid || numeric.iter().any(|n| t == *n) {
                out.push((sub.get_name().to_string(), long.to_string(), grid));
            }
        }
    }
    out
}

/// `--name -1` (a separate token, as a user types it): the range error naming the option,
/// exit status 2, never clap's "unexpected argument '-1'".
#[test]
fn negative_values_of_every_numeric_option_get_the_range_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    let opts = numeric_options();
    // Every subcommand with numbers is covered, and the two of the issue are in the list.
    for sub in [
        "simulate",
        "map",
        "friction",
        "figures",
        "bifurcation",
        "cycle",
    ] {
        assert!(
            opts.iter().any(|x| x.0 == sub),
            "{sub}: no numeric option found"
        );
    }
    assert!(opts.contains(&("friction".into(), "mu-o".into(), false)));
    assert!(opts.contains(&("map".into(), "lc-rtol".into(), false)));
    assert!(opts.len() > 60, "{} options", opts.len());
    for (sub, long, grid) in &opts {
        // Grids start at -1 (negative slip speeds are valid: friction's has no points).
        let value = match (*grid, sub.as_str()) {
            (false, _) => "-1",
            (true, "friction") => "-1:1:0",
            (true, _) => "-1:1:3",
        };
        let flag = format!("--{long}");
        let mut args: Vec<&str> = vec![sub];
        // What the subcommand needs besides, kept small so that nothing long would run.
        match sub.as_str() {
            "map" => args.push("backward-whirl"),
            "bifurcation" if long != "range" => args.extend(["--range", "2:2.1:2"]),
            "basins" => args.extend(["--plane", "x,dy"]),
            _ => {}
        }
        if sub == "map" && long != "omega" {
            args.extend(["--omega", "1:1:1"]);
        }
        if sub == "map" && long != "mu-o" {
            args.extend(["--mu-o", "0.1:0.1:1"]);
        }
        if (long == "mu-m" || long == "v-m") && sub != "friction" {
            args.extend(["--friction", "cubic"]);
        }
        if sub == "simulate" && long != "t-end" {
            args.extend(["--t-end", "1"]);
        }
        args.extend([flag.as_str(), value]);
        if sub != "simulate" {
            args.extend(["--out", o]);
        }
        let r = jeffcott(&args);
        let err = stderr(&r);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("unexpected argument"), "{args:?}: {err}");
        // The option, by its flag or as the parameter (`--zeta-b` is `zeta_b`, `--dt` is
        // `output_dt`), and its range.
        let named = err.contains(&flag) || err.contains(&long.replace('-', "_"));
        assert!(named, "{args:?}: the option is not named in {err}");
        assert!(err.contains("must"), "{args:?}: no range in {err}");
        assert!(!out.exists(), "{args:?}: wrote {}", out.display());
    }
}

/// The commands without checkpoints: `(name, arguments before --out, own picture file)`.
fn plain_commands() -> Vec<(&'static str, Vec<&'static str>, &'static str)> {
    vec![
        ("friction", vec!["friction"], "friction.png"),
        // Fig. 10's pure stick: a converged cycle in a few hundredths of a second.
        (
            "cycle",
            vec!["cycle", "--omega", "7.98", "--mu-o", "0.05"],
            "phase.png",
        ),
        (
            "simulate",
            vec!["simulate", "--t-end", "0.5", "--dt", "0.01"],
            "orbit.png",
        ),
        (
            "map",
            vec![
                "map",
                "forward-whirl",
                "--omega",
                "1:2:3",
                "--mu-o",
                "0:0.5:3",
            ],
            "map.png",
        ),
    ]
}

/// Every command refuses a non-empty `--out`; `--force` replaces its own files (also one
/// it does not write again, a picture under `--no-plots`) and leaves other files alone.
/// `friction` and `cycle` used to write over any directory silently.
#[test]
fn every_command_refuses_a_non_empty_out_and_force_replaces() {
    let dir = tempfile::tempdir().unwrap();
    for (name, base, picture) in plain_commands() {
        let out = dir.path().join(name);
        let o = out.to_str().unwrap();
        let with = |extra: &[&'static str]| -> Vec<&str> {
            let mut a = base.clone();
            a.extend(extra);
            a.extend(["--out", o]);
            a
        };
        let first = ok(&with(&[]));
        assert!(out.join(picture).exists(), "{name}: no {picture}");
        // A one-line summary naming where it wrote (friction printed nothing).
        assert!(stderr(&first).contains(o), "{name}: {}", stderr(&first));
        std::fs::write(out.join("notes.txt"), "mine").unwrap();
        let err = fails(&with(&[]), 2, &["not empty", "--force", o]);
        // Only the commands with checkpoints offer --resume (and map only to a sweep).
        if name != "map" {
            assert!(!err.contains("--resume"), "{name}: {err}");
        }
        ok(&with(&["--force", "--no-plots"]));
        assert!(!out.join(picture).exists(), "{name}: stale {picture} kept");
        assert_eq!(
            std::fs::read_to_string(out.join("notes.txt")).unwrap(),
            "mine"
        );
    }
    // `merge` has no --resume, so it does not suggest it, even over a merged sweep.
    let (s1, s2, m) = (
        dir.path().join("s1"),
        dir.path().join("s2"),
        dir.path().join("merged"),
    );
    let grid = [
        "map",
        "forward-whirl",
        "--omega",
        "1:2:3",
        "--mu-o",
        "0:0.5:3",
    ];
    for (k, d) in [("1/2", &s1), ("2/2", &s2)] {
        let mut a = grid.to_vec();
        a.extend(["--shard", k, "--out", d.to_str().unwrap()]);
        ok(&a);
    }
    let merge = [
        "merge",
        s1.to_str().unwrap(),
        s2.to_str().unwrap(),
        "--out",
        m.to_str().unwrap(),
    ];
    ok(&merge);
    let err = fails(&merge, 2, &["not empty", "--force"]);
    assert!(!err.contains("--resume"), "{err}");
    let mut forced = merge.to_vec();
    forced.push("--force");
    ok(&forced);
}

/// `--out` naming a file is refused up front in every mode, with no "starting the sweep"
/// announcement and no "File exists"; an unwritable directory is named as given.
#[test]
fn a_file_or_an_unwritable_directory_as_out_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let f = file.to_str().unwrap();
    let mut runs: Vec<Vec<&str>> = plain_commands().into_iter().map(|c| c.1).collect();
    let mut resume = plain_commands()[3].1.clone();
    resume.push("--resume");
    runs.push(resume);
    runs.push(vec!["figures", "--quick", "--only", "2", "--resume"]);
    runs.push(vec!["bifurcation", "--range", "2:2.1:2", "--resume"]);
    for mut args in runs {
        args.extend(["--out", f]);
        let err = fails(&args, 2, &["is a file, not a directory", f]);
        assert!(!err.contains("starting"), "{args:?}: {err}");
        assert!(!err.contains("File exists"), "{args:?}: {err}");
    }
    // A file that cannot be written is named as the user knows it, not as the hidden
    // temporary file it is written through (a directory in its place fails for root too).
    let blocked = dir.path().join("blocked");
    std::fs::create_dir_all(blocked.join("friction.csv")).unwrap();
    let b = blocked.to_str().unwrap();
    let err = fails(
        &["friction", "--force", "--out", b],
        2,
        &["cannot write", "friction.csv"],
    );
    assert!(!err.contains(".friction.csv.tmp"), "{err}");
    // Unwritable: only where permissions bind (not for root, who writes anyway).
    let ro = dir.path().join("read-only");
    std::fs::create_dir(&ro).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    if std::fs::write(ro.join("probe"), "x").is_ok() {
        eprintln!("permissions do not bind (root): the unwritable case is not exercised");
        let _ = std::fs::remove_file(ro.join("probe"));
    } else {
        let r = ro.to_str().unwrap();
        for (_, mut args, _) in plain_commands() {
            args.extend(["--out", r]);
            let err = fails(&args, 2, &["cannot write in output directory", r]);
            assert!(!err.contains("write-probe"), "{args:?}: {err}");
        }
    }
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
}

/// `cycle` where no cycle can be found exits 1 with the reason on stderr (it printed
/// `error (unconverged)` and exited 0; the reason was only in cycle.json), and still
/// writes cycle.json. A found cycle records what ran: DOP853 under exact friction.
#[test]
fn cycle_without_a_cycle_exits_1_and_records_what_ran() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("d");
    let o = d.to_str().unwrap();
    fails(
        &["cycle", "--omega", "0", "--mu-o", "0.05", "--out", o],
        1,
        &["no cycle", "F_n >= 0 at the start"],
    );
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("cycle.json")).unwrap()).unwrap();
    assert_eq!(j["classification"], "error");
    assert!(j["error"].as_str().unwrap().contains("F_n >= 0"));
    // A time cap too short for the transient: unconverged, exit 1, naming the cap.
    let u = dir.path().join("u");
    fails(
        &[
            "cycle",
            "--omega",
            "0.66",
            "--mu-o",
            "0.054",
            "--t-max",
            "5",
            "--out",
            u.to_str().unwrap(),
        ],
        1,
        &["no steady state by the time cap tau = 5", "--t-max"],
    );
    let c = dir.path().join("c");
    ok(&[
        "cycle",
        "--omega",
        "7.98",
        "--mu-o",
        "0.05",
        "--out",
        c.to_str().unwrap(),
    ]);
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(c.join("cycle.json")).unwrap()).unwrap();
    assert_eq!(j["friction_mode"], "exact");
    assert_eq!(
        j["settings"]["steady"]["method"], "dop853",
        "{}",
        j["settings"]
    );
    assert_eq!(j["settings"]["steady"]["section"], "drive-phase");
    // Asking exact friction for another integrator is refused, not ignored.
    let x = dir.path().join("x");
    fails(
        &["cycle", "--method", "rodas", "--out", x.to_str().unwrap()],
        2,
        &["--method rodas does not apply to exact friction"],
    );
    fails(
        &[
            "map",
            "backward-whirl",
            "--section",
            "theta-max",
            "--out",
            x.to_str().unwrap(),
        ],
        2,
        &["--section theta-max does not apply to exact friction"],
    );
}

/// An unknown key of a config file is reported at its own line (simulate's was at line 1).
#[test]
fn unknown_config_keys_are_reported_at_their_line() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("c.toml");
    std::fs::write(&cfg, "zeta_t = 0.01\n\n# a comment\nbogus_key = 3\n").unwrap();
    let dim = dir.path().join("d.toml");
    std::fs::write(&dim, "t_end = 5\n[dimensional]\nM = 1\nfoo = 2\n").unwrap();
    let (c, d) = (cfg.to_str().unwrap(), dim.to_str().unwrap());
    let out = dir.path().join("o");
    let o = out.to_str().unwrap();
    for (args, line) in [
        (vec!["simulate", "--config", c], "line 4"),
        (vec!["simulate", "--config", d], "line 4"),
        (vec!["cycle", "--config", c, "--out", o], "line 4"),
        (
            vec!["map", "forward-whirl", "--config", c, "--out", o],
            "line 4",
        ),
    ] {
        let err = fails(&args, 2, &[line]);
        assert!(!err.contains("line 1"), "{args:?}: {err}");
        assert!(err.contains("bogus_key") || err.contains("foo"), "{err}");
    }
}

fn help(args: &[&str]) -> String {
    String::from_utf8_lossy(&ok(args).stdout).into_owned()
}

/// `--help` says what runs: the backward whirl's method and section under exact friction,
/// no bifurcation defaults in `cycle` and `map`, each default once, the default grids,
/// Fig. 9 under `map`.
#[test]
fn help_says_what_actually_runs() {
    for cmd in [vec!["cycle", "--help"], vec!["map", "--help"]] {
        let h = help(&cmd);
        assert!(!h.contains("for bifurcation"), "{cmd:?}");
        assert!(!h.contains("rodas (stiff stick)"), "{cmd:?}");
        assert!(
            h.contains(
                "exact friction (the default) integrates each stick or slip segment with dop853"
            ),
            "{cmd:?}"
        );
        assert!(
            h.contains("exact friction (the default) always uses drive-phase"),
            "{cmd:?}"
        );
    }
    let b = help(&["bifurcation", "--help"]);
    assert!(b.contains("Poincare section [default gamma-hat-max]"));
    assert!(b.contains("Integrator [default dop853]"));
    let per = b.find("--perturbation").unwrap();
    let next = b[per + 2..]
        .find("\n      --")
        .map_or(b.len(), |k| per + 2 + k);
    let text = &b[per..next];
    assert_eq!(text.matches("default").count(), 1, "{text}");
    let m = help(&["map", "--help"]);
    for grid in [
        "forward-whirl 0.5:4:351",
        "forward-whirl-torsion 0.5:4:141",
        "backward-whirl-bound 0:1:201",
        "backward-whirl 0.1:10:100:log",
        "forward-whirl 0:1:201",
        "backward-whirl 0.01:0.3:30",
    ] {
        assert!(m.contains(grid), "map --help lacks the default grid {grid}");
    }
    assert!(help(&["--help"]).contains("(Figs. 3, 5, 6, 8, 9)"));
}

/// `--ds`, `--ds-max` and `--max-points` say the defaults that run: branch.json's
/// settings of an equilibrium branch (0.01, 0.05, 2000) and of a backward-whirl branch
/// (periodic orbits: 0.02, 0.1, 400), each as `--help` states them.
#[test]
fn continuation_step_defaults_in_help_are_the_settings_that_run() {
    let dir = tempfile::tempdir().unwrap();
    let help = String::from_utf8_lossy(&ok(&["continue", "backward-whirl", "--help"]).stdout)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    for want in [
        "default 0.01 for equilibria and their curves, 0.02 for periodic orbits",
        "default 0.05 for equilibria and their curves, 0.1 for periodic orbits",
        "default 2000 for equilibria and their curves, 400 for periodic orbits",
    ] {
        assert!(help.contains(want), "{want}: {help}");
    }
    let eq = dir.path().join("eq");
    ok(&[
        "continue",
        "equilibria",
        "--zeta-t",
        "0.01",
        "--mu-o",
        "0.1",
        "--range",
        "1:1.2",
        "--no-plots",
        "--out",
        eq.to_str().unwrap(),
    ]);
    let bw = dir.path().join("bw");
    ok(&[
        "continue",
        "backward-whirl",
        "--mu-o",
        "0.1",
        "--range",
        "2:1.9",
        "--no-plots",
        "--out",
        bw.to_str().unwrap(),
    ]);
    for (d, ds, ds_max, n) in [(&eq, 0.01, 0.05, 2000), (&bw, 0.02, 0.1, 400)] {
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("branch.json")).unwrap()).unwrap();
        let s = &j["settings"];
        assert_eq!(s["ds"].as_f64(), Some(ds), "{s}");
        assert_eq!(s["ds_max"].as_f64(), Some(ds_max), "{s}");
        assert_eq!(s["max_points"].as_u64(), Some(n), "{s}");
    }
}
