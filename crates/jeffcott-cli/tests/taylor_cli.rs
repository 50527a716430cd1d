//! `jeffcott simulate --method taylor` (issue 16, item 3): workload W2 with exact friction
//! (the README's W2 row: rigid model, Coulomb, zeta_t 0.01, Omega 0.66, mu_o 0.054, state
//! (0, 0, -6.6, 0), tau 0..200, the default rtol 1e-8 and atol 1e-10) takes at most 3 steps
//! per mode switch, and its states are closer to an independent reference (DOP853 at rtol
//! 1e-12) than DOP853's at the same tolerances; and the combinations it does not apply to
//! are refused with exit status 2, naming the option and the valid choices.

use std::path::Path;
use std::process::{Command, Output};

fn jeffcott() -> Command {
    Command::new(env!("CARGO_BIN_EXE_jeffcott"))
}

/// W2's command (README), with every sample written (`--transient 0`, `--dt 0.1`).
const W2: [&str; 13] = [
    "simulate",
    "--model",
    "rigid",
    "--mu-o",
    "0.054",
    "--omega",
    "0.66",
    "--zeta-t",
    "0.01",
    "--transient",
    "0",
    "--dt",
    "0.1",
];

/// The run's summary.json and its trajectory's four states `(theta, theta', gamma,
/// gamma')` at every row.
fn w2(dir: &Path, extra: &[&str]) -> (serde_json::Value, Vec<[f64; 4]>) {
    let o = jeffcott()
        .args(W2)
        .args(extra)
        .args(["--no-plots", "--json", "--out"])
        .arg(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let names: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| names.iter().position(|c| *c == n).unwrap();
    let idx = [col("theta"), col("dtheta"), col("gamma"), col("gamma_dot")];
    let rows = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            idx.map(|i| v[i])
        })
        .collect();
    (summary, rows)
}

/// The largest difference of the states over the rows, and at the last row.
fn difference(a: &[[f64; 4]], b: &[[f64; 4]]) -> (f64, f64) {
    assert_eq!(a.len(), b.len(), "the same output rows");
    let d = |x: &[f64; 4], y: &[f64; 4]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
    };
    let all = a.iter().zip(b).map(|(x, y)| d(x, y)).fold(0.0, f64::max);
    (all, d(a.last().unwrap(), b.last().unwrap()))
}

#[test]
fn w2_taylor_takes_at_most_three_steps_per_switch_and_beats_dop853_against_the_reference() {
    let tmp = tempfile::tempdir().unwrap();
    let (ts, taylor) = w2(&tmp.path().join("taylor"), &["--method", "taylor"]);
    let (ds, dop) = w2(&tmp.path().join("dop853"), &["--method", "dop853"]);
    let (rs, reference) = w2(
        &tmp.path().join("reference"),
        &["--method", "dop853", "--rtol", "1e-12", "--atol", "1e-14"],
    );
    let solver = |s: &serde_json::Value, k: &str| s["solver"][k].as_u64().unwrap();
    assert_eq!(ts["solver"]["method"].as_str(), Some("taylor"));
    assert_eq!(solver(&ts, "taylor_order"), 24, "the default order");
    assert_eq!(ds["solver"]["method"].as_str(), Some("dop853"));
    assert!(
        ds["solver"].get("taylor_order").is_none(),
        "{}",
        ds["solver"]
    );
    // The same mode sequence as the reference (457 switches, README).
    let switches = solver(&rs, "mode_switches");
    assert_eq!(solver(&ts, "mode_switches"), switches);
    assert_eq!(solver(&ds, "mode_switches"), switches);
    assert_eq!(ts["events"], rs["events"], "the same events by name");
    let per_switch = solver(&ts, "steps") as f64 / switches as f64;
    assert!(per_switch <= 3.0, "{per_switch} steps per switch");
    let (t_all, t_end) = difference(&taylor, &reference);
    let (d_all, d_end) = difference(&dop, &reference);
    println!(
        "W2 rtol 1e-8: taylor {per_switch:.2} steps per switch, error {t_all:.2e} (end \
         {t_end:.2e}); dop853 {:.2} per switch, error {d_all:.2e} (end {d_end:.2e})",
        solver(&ds, "steps") as f64 / switches as f64
    );
    // Two independent methods agree: the Taylor run is closer to the reference than
    // DOP853 at the same tolerances, over the whole run and at its end.
    assert!(t_all < d_all, "taylor {t_all:e} against dop853 {d_all:e}");
    assert!(t_end < d_end, "taylor {t_end:e} against dop853 {d_end:e}");
    // README's rows are these runs (the counts are deterministic).
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md"))
            .unwrap();
    for row in [
        format!(
            "| W2 (`--mu-o 0.054 --omega 0.66 --zeta-t 0.01`) | {switches} | {} ({}) | {d_all:.1e} \
             | {} | {t_all:.1e} |",
            grouped(solver(&ds, "steps")),
            grouped(solver(&ds, "rejected")),
            grouped(solver(&ts, "steps")),
        ),
        format!(
            "| W2, exact friction, `--method taylor` (order 24) | Taylor per mode | {} | {} | \
             {:.1} k |",
            grouped(solver(&ts, "steps")),
            solver(&ts, "rejected"),
            solver(&ts, "rhs_evals") as f64 / 1e3
        ),
    ] {
        assert!(readme.contains(&row), "README.md lacks the row {row}");
    }
}

/// `1234567` as `1 234 567` (the README's digit groups).
fn grouped(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i) % 3 == 0 {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

/// `--taylor-order` is the order run and recorded; the summary says so.
#[test]
fn taylor_order_is_run_and_recorded() {
    let tmp = tempfile::tempdir().unwrap();
    let (s, _) = w2(
        tmp.path(),
        &["--method", "taylor", "--taylor-order", "30", "--t-end", "5"],
    );
    assert_eq!(s["solver"]["method"].as_str(), Some("taylor"));
    assert_eq!(s["solver"]["taylor_order"].as_u64(), Some(30));
    // rhs_evals counts one per order of each expansion.
    assert_eq!(
        s["solver"]["rhs_evals"].as_u64().unwrap(),
        30 * s["solver"]["steps"].as_u64().unwrap()
    );
}

fn refused(args: &[&str]) -> String {
    let o: Output = jeffcott().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    err
}

#[test]
fn taylor_is_refused_where_it_does_not_apply() {
    let rigid = ["simulate", "--model", "rigid", "--t-end", "1"];
    for (args, says) in [
        (
            vec!["simulate", "--method", "taylor", "--t-end", "1"],
            "taylor needs the rigid model (--model rigid)",
        ),
        (
            [&rigid[..], &["--method", "taylor", "--delta-f", "1e8"]].concat(),
            "taylor needs exact friction (--friction-mode exact)",
        ),
        (
            [&rigid[..], &["--method", "taylor", "--taylor-order", "41"]].concat(),
            "invalid value '41' for '--taylor-order <TAYLOR_ORDER>': must be a whole number in \
             2..=40",
        ),
        (
            [&rigid[..], &["--method", "taylor", "--taylor-order", "1"]].concat(),
            "invalid value '1' for '--taylor-order <TAYLOR_ORDER>': must be a whole number in \
             2..=40",
        ),
        (
            [&rigid[..], &["--method", "taylor", "--taylor-order", "-3"]].concat(),
            "invalid value '-3' for '--taylor-order <TAYLOR_ORDER>': must be a whole number in \
             2..=40",
        ),
        (
            [&rigid[..], &["--method", "dop853", "--taylor-order", "20"]].concat(),
            "invalid taylor_order: applies to --method taylor only",
        ),
        (
            vec!["cycle", "--method", "taylor", "--out", "o"],
            "--method taylor applies to simulate and basins",
        ),
        (
            vec![
                "basins", "--plane", "x,dy", "--method", "taylor", "--out", "o",
            ],
            "taylor needs the rigid model (--model rigid) with exact friction",
        ),
    ] {
        let err = refused(&args);
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// `basins --method taylor` (rigid model, exact friction) runs the windows' mode segments
/// by the Taylor method: on a 3 x 3 plane the same attractor in every cell as DOP853, and
/// the end times (lift-off, settling, the cap) within 1e-5 relative (the basins' rtol 1e-6).
#[test]
fn basins_taylor_finds_dop853s_attractors() {
    let tmp = tempfile::tempdir().unwrap();
    let run = |m: &str| {
        let out = tmp.path().join(m);
        let o = jeffcott()
            .args([
                "basins",
                "--model",
                "rigid",
                "--zeta-t",
                "0.01",
                "--mu-o",
                "0.1",
                "--omega",
                "2.5",
                "--plane",
                "gamma,theta",
                "--state",
                "0,0,2.5,0",
                "--gamma",
                "0:1:3",
                "--theta",
                "-0.2:0.2:3",
                "--no-plots",
                "--method",
                m,
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read_to_string(out.join("basins.csv")).unwrap();
        text.lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (f[2].to_string(), f[4].parse::<f64>().unwrap())
            })
            .collect::<Vec<_>>()
    };
    let (d, t) = (run("dop853"), run("taylor"));
    assert_eq!(d.len(), 9);
    for ((a, ta), (b, tb)) in d.iter().zip(&t) {
        assert_eq!(a, b, "the same attractor");
        assert!(
            (ta - tb).abs() <= 1e-5 * ta.abs(),
            "settling {ta} against {tb}"
        );
    }
    assert!(d.iter().any(|c| c.0 == "cycle") && d.iter().any(|c| c.0 == "lift-off"));
}
