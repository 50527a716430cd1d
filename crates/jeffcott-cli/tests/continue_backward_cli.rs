//! `jeffcott continue backward-whirl`: the documented command, its files and columns, the
//! special points' rows; bad input is an error naming the option (exit 2).

use std::process::Command;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_jeffcott"))
        .args(args)
        .output()
        .expect("run jeffcott")
}

#[test]
fn backward_whirl_branch_files_and_columns() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("d");
    let r = run(&[
        "continue",
        "backward-whirl",
        "--mu-o",
        "0.1",
        "--param",
        "omega",
        "--range",
        "2:0.2",
        "--max-points",
        "250",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let csv = std::fs::read_to_string(d.join("branch.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "pt,omega,mu_o,type,motion,stable,period,stick_fraction,f_n_min,max_multiplier"
    );
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert!(rows.len() > 10);
    for r in &rows {
        assert!(
            ["", "SS", "LO", "PD", "LPC", "GS", "EP"].contains(&r[3].as_str()),
            "{r:?}"
        );
        // Past its fold (LPC at Omega 0.3326) the branch is unstable and its cycles lose
        // their stick interval at Omega 0.6317 (the row GS): `slip` (docs/backward-whirl.md).
        assert!(
            ["pure-stick", "stick-slip", "slip"].contains(&r[4].as_str()),
            "{r:?}"
        );
        assert_eq!(r[2], "0.1");
    }
    assert_eq!(rows[0][3], "EP");
    assert!((rows[0][1].parse::<f64>().unwrap() - 2.0).abs() < 1e-12);
    assert_eq!(rows[0][4], "pure-stick");
    assert!(rows.iter().any(|r| r[3] == "SS"), "no SS row");
    let gs: Vec<&Vec<String>> = rows.iter().filter(|r| r[3] == "GS").collect();
    assert_eq!(gs.len(), 1, "one GS row");
    assert_eq!(gs[0][4], "slip");
    assert_eq!(gs[0][7].parse::<f64>().unwrap(), 0.0);
    for f in ["branch.json", "branch.png", "branch.svg"] {
        assert!(d.join(f).exists(), "{f}");
    }
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("branch.json")).unwrap()).unwrap();
    assert_eq!(j["kind"], "backward-whirl");
    assert!(j["special_points"]
        .as_array()
        .unwrap()
        .iter()
        .any(|s| s["type"] == "SS"));
    assert!(j["sequence_changes"].is_array());
}

#[test]
fn backward_whirl_bad_input_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("d");
    let out = d.to_str().unwrap();
    for (args, needle) in [
        (vec!["--range", "2:2"], "--range"),
        (vec!["--range", "2:x"], "--range"),
        (
            vec!["--range", "2:0.2", "--friction-mode", "regularised"],
            "exact friction",
        ),
        (vec!["--range", "2:-1"], "--range"),
        (vec!["--range", "2:0.2", "--ds", "-1"], "--ds"),
    ] {
        let mut a = vec!["continue", "backward-whirl", "--mu-o", "0.1", "--out", out];
        a.extend(args.iter());
        let r = run(&a);
        assert_eq!(r.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn backward_whirl_curves_files_and_columns() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("d");
    let r = run(&[
        "continue",
        "backward-whirl-curves",
        "--mu-o",
        "0.1:0.15",
        "--omega",
        "0.2:1",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let csv = std::fs::read_to_string(d.join("curves.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next().unwrap(), "curve,omega,mu_o,how");
    let rows: Vec<Vec<f64>> = lines
        .filter(|l| l.starts_with("stick-onset"))
        .map(|l| {
            l.split(',')
                .skip(1)
                .take(2)
                .map(|v| v.parse().unwrap())
                .collect()
        })
        .collect();
    // The stick-onset curve (started at Omega = 1, mu_o about 0.053) is cut to the box in
    // mu_o: every row lies in [0.1, 0.15] (the cut ends are curve points, not located edges).
    assert!(rows.len() >= 3, "{rows:?}");
    assert!(
        rows.iter()
            .all(|r| r[1] >= 0.1 - 1e-12 && r[1] <= 0.15 + 1e-12),
        "{rows:?}"
    );
    for f in ["curves.json", "curves.png", "curves.svg"] {
        assert!(d.join(f).exists(), "{f}");
    }
    let r = run(&[
        "continue",
        "backward-whirl-curves",
        "--mu-o",
        "0.3:0.3",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("--mu-o"));
}
