//! `jeffcott continue backward-whirl`: the documented command, its files and columns, the
//! special points' rows; bad input is an error naming the option (exit 2).

use std::process::Command;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_jeffcott"))
        .args(args)
        .output()
        .expect("run jeffcott")
}

/// Each case (`prefix`, then its arguments) exits 2 with its needle on stderr.
fn refused(prefix: &[&str], cases: &[(Vec<&str>, &str)]) {
    for (args, needle) in cases {
        let mut a = prefix.to_vec();
        a.extend(args.iter());
        let r = run(&a);
        assert_eq!(r.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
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
    let cases = [
        (vec!["--range", "2:2"], "--range"),
        (vec!["--range", "2:x"], "--range"),
        (
            vec!["--range", "2:0.2", "--friction-mode", "regularised"],
            "exact friction",
        ),
        (vec!["--range", "2:-1"], "--range"),
        (vec!["--range", "2:0.2", "--ds", "-1"], "--ds"),
    ];
    refused(
        &["continue", "backward-whirl", "--mu-o", "0.1", "--out", out],
        &cases,
    );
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

/// `--from-branch D --at PD`: the doubled cycle at the period-1 branch's first PD on Fig.
/// 9's row mu_o = 0.26126 (tests/backward_map.rs in the library checks it against the
/// period-2 branch from the rolling start); its files, `switched_at`, twice the turns and
/// the period, and every bad `--from-branch`/`--at`/`--range` an exit 2 naming it.
#[test]
fn backward_whirl_switches_at_a_period_doubling() {
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("one");
    let two = dir.path().join("two");
    let mu = "0.26126262626262625";
    let r = run(&[
        "continue",
        "backward-whirl",
        "--mu-o",
        mu,
        "--range",
        "0.21:0.15",
        "--no-plots",
        "--out",
        one.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let read = |d: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("branch.json")).unwrap()).unwrap()
    };
    let j1 = read(&one);
    let pd = j1["special_points"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["type"] == "PD")
        .expect("a PD on the period-1 branch")
        .clone();
    let r = run(&[
        "continue",
        "backward-whirl",
        "--from-branch",
        one.to_str().unwrap(),
        "--at",
        "PD",
        "--range",
        "0.25:0.15",
        "--out",
        two.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for f in ["branch.csv", "branch.json", "branch.png", "branch.svg"] {
        assert!(two.join(f).exists(), "{f}");
    }
    let j2 = read(&two);
    assert_eq!(j2["kind"], "backward-whirl");
    assert_eq!(j2["turns"], 2);
    assert_eq!(j2["switched_at"]["at"], "PD");
    assert_eq!(j2["switched_at"]["p"], pd["p"]);
    assert_eq!(j2["params_exact"], j1["params_exact"]);
    let csv = std::fs::read_to_string(two.join("branch.csv")).unwrap();
    let first: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let (w0, t0) = (
        first[1].parse::<f64>().unwrap(),
        first[6].parse::<f64>().unwrap(),
    );
    assert!((w0 - pd["omega"].as_f64().unwrap()).abs() < 1e-4, "{w0}");
    assert!(
        (t0 / pd["period"].as_f64().unwrap() - 2.0).abs() < 1e-3,
        "{t0}"
    );
    assert!(csv.lines().any(|l| l.split(',').nth(3) == Some("LPC")));

    let o = dir.path().join("x");
    let out = o.to_str().unwrap();
    let fake = dir.path().join("fake");
    std::fs::create_dir(&fake).unwrap();
    std::fs::write(fake.join("branch.json"), r#"{"kind": "cycles"}"#).unwrap();
    let (d1, df) = (one.to_str().unwrap(), fake.to_str().unwrap());
    let cases = [
        (vec!["--from-branch", d1, "--range", "0.25:0.15"], "--at"),
        (
            vec!["--at", "PD", "--range", "0.25:0.15"],
            "--at applies to --from-branch",
        ),
        (
            vec!["--from-branch", d1, "--at", "LPC", "--range", "0.25:0.15"],
            "invalid --at LPC",
        ),
        (
            vec!["--from-branch", d1, "--at", "PD:9", "--range", "0.25:0.15"],
            "--at PD:9",
        ),
        (
            vec!["--from-branch", d1, "--at", "PD", "--range", "0.3:0.25"],
            "invalid --range",
        ),
        (
            vec!["--from-branch", df, "--at", "PD", "--range", "0.3:0.1"],
            "not a backward-whirl",
        ),
        (
            vec!["--from-branch", out, "--at", "PD", "--range", "0.3:0.1"],
            "cannot read",
        ),
        (
            vec![
                "--from-branch",
                d1,
                "--at",
                "PD",
                "--mu-o",
                "0.2",
                "--range",
                "0.25:0.15",
            ],
            "takes the branch's parameters",
        ),
    ];
    refused(&["continue", "backward-whirl", "--out", out], &cases);
}

/// `continue backward-whirl-cascade` on Fig. 9's row mu_o = 0.26126 over 0.21..0.19, depth 1:
/// the period-1 branch and the period-2 branch switched at its PD; the files and their
/// columns, the coexistence of 1 and 2 turns from that PD, and bad options exit 2.
#[test]
fn backward_whirl_cascade_files_and_coexistence() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("c");
    let r = run(&[
        "continue",
        "backward-whirl-cascade",
        "--mu-o",
        "0.26126262626262625",
        "--range",
        "0.21:0.19",
        "--depth",
        "1",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for f in [
        "branches.csv",
        "segments.csv",
        "coexistence.csv",
        "cascade.json",
        "cascade.png",
        "cascade.svg",
    ] {
        assert!(d.join(f).exists(), "{f}");
    }
    let text = |f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    let branches = text("branches.csv");
    assert_eq!(
        branches.lines().next().unwrap(),
        "branch,parent,turns,pt,omega,mu_o,type,motion,stable,period,stick_fraction,f_n_min,max_multiplier"
    );
    assert_eq!(
        text("segments.csv").lines().next().unwrap(),
        "branch,turns,from,to"
    );
    let coex = text("coexistence.csv");
    let mut lines = coex.lines();
    assert_eq!(lines.next().unwrap(), "from,to,turns,branches");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let j: serde_json::Value = serde_json::from_str(&text("cascade.json")).unwrap();
    assert_eq!(j["kind"], "backward-whirl-cascade");
    let b = j["branches"].as_array().unwrap();
    assert_eq!(b.len(), 2, "{b:?}");
    assert_eq!(b[1]["parent"], 0);
    assert_eq!(b[1]["turns"], 2);
    let pd = b[1]["switched_at"].as_f64().unwrap();
    assert!(b[0]["special_points"]
        .as_array()
        .unwrap()
        .iter()
        .any(|s| s["type"] == "PD" && s["p"].as_f64() == Some(pd)));
    let one_two: Vec<&Vec<&str>> = rows.iter().filter(|r| r[2] == "1;2").collect();
    assert_eq!(one_two.len(), 1, "{rows:?}");
    assert_eq!(one_two[0][3], "0;1");
    assert_eq!(one_two[0][0].parse::<f64>().unwrap(), pd);
    assert!(one_two[0][1].parse::<f64>().unwrap() > pd);
    assert_eq!(j["coexistence"].as_array().unwrap().len(), rows.len());
    for r in branches.lines().skip(1) {
        let f: Vec<&str> = r.split(',').collect();
        assert!(
            f[0] == "0" && f[1].is_empty() && f[2] == "1"
                || f[0] == "1" && f[1] == "0" && f[2] == "2",
            "{r}"
        );
    }
    let out = dir.path().join("x");
    let cases = [
        (vec!["--range", "0.21:0.19", "--depth", "0"], "--depth"),
        (vec!["--range", "0.21:0.19", "--depth", "7"], "--depth"),
        (
            vec!["--range", "0.21:0.19", "--max-branches", "0"],
            "--max-branches",
        ),
        (
            vec!["--range", "0.21:0.19", "--friction-mode", "regularised"],
            "exact friction",
        ),
        (vec!["--range", "0.21:x"], "--range"),
    ];
    let o = out.to_str().unwrap();
    refused(
        &[
            "continue",
            "backward-whirl-cascade",
            "--mu-o",
            "0.26",
            "--out",
            o,
        ],
        &cases,
    );
}

/// `map backward-whirl --coexistence` on two rows next to Fig. 9's doublings: the rows
/// whose cells show doubling are continued; the row mu_o = 0.26126's intervals are those of
/// `continue backward-whirl-cascade` over the same range and depth (2); `cells_marked` is
/// the number of cells inside the intervals (recounted here from map.csv), among them the
/// period-1 cell 0.205 of that row (a period-2 cycle coexists: the library's
/// `fig9_cascade_coexistence_is_confirmed_by_direct_iteration`). Bad uses exit 2.
#[test]
fn backward_map_coexistence_marks_the_cells_of_the_rows_cascade() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("m");
    let mu = "0.26126262626262625";
    let grid_mu = format!("{mu}:0.27:2");
    let r = run(&[
        "map",
        "backward-whirl",
        "--omega",
        "0.17:0.21:9",
        "--mu-o",
        &grid_mu,
        "--coexistence",
        "--no-plots",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let coex = std::fs::read_to_string(d.join("coexistence.csv")).unwrap();
    let mut lines = coex.lines();
    assert_eq!(lines.next().unwrap(), "mu_o,from,to,turns");
    let rows: Vec<(f64, f64, f64, String)> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].parse().unwrap(),
                f[1].parse().unwrap(),
                f[2].parse().unwrap(),
                f[3].to_string(),
            )
        })
        .collect();
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("map.json")).unwrap()).unwrap();
    let c = &j["coexistence"];
    assert_eq!(c["rows_continued"], 2, "{c}");
    let range = c["rows"][0]["range"].as_array().unwrap().clone();
    let (a, b) = (range[0].as_f64().unwrap(), range[1].as_f64().unwrap());
    let cas = dir.path().join("c");
    let r = run(&[
        "continue",
        "backward-whirl-cascade",
        "--mu-o",
        mu,
        "--range",
        &format!("{a}:{b}"),
        "--depth",
        "2",
        "--no-plots",
        "--out",
        cas.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let cc = std::fs::read_to_string(cas.join("coexistence.csv")).unwrap();
    let from_cascade: Vec<(String, String, String)> = cc
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].to_string(), f[1].to_string(), f[2].to_string())
        })
        .collect();
    let mu_f: f64 = mu.parse().unwrap();
    let in_map: Vec<(String, String, String)> = coex
        .lines()
        .skip(1)
        .filter(|l| l.split(',').next().unwrap().parse::<f64>().unwrap() == mu_f)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[1].to_string(), f[2].to_string(), f[3].to_string())
        })
        .collect();
    assert_eq!(in_map, from_cascade);
    assert!(in_map.iter().any(|x| x.2 == "1;2"));
    // Recount the marked cells from map.csv.
    let csv = std::fs::read_to_string(d.join("map.csv")).unwrap();
    let mut marked = 0;
    let mut cell_0205 = false;
    for l in csv.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        let (w, m): (f64, f64) = (f[0].parse().unwrap(), f[1].parse().unwrap());
        if rows.iter().any(|r| r.0 == m && w >= r.1 && w <= r.2) {
            marked += 1;
            cell_0205 |= m == mu_f && w == 0.205;
        }
    }
    assert_eq!(c["cells_marked"].as_u64(), Some(marked), "{c}");
    assert!(cell_0205, "the period-1 cell 0.205 of row {mu}");
    let out = dir.path().join("x");
    let o = out.to_str().unwrap();
    refused(
        &["map", "forward-whirl", "--out", o],
        &[(vec!["--coexistence"], "backward-whirl only")],
    );
    refused(
        &["map", "backward-whirl", "--coexistence", "--out", o],
        &[
            (vec!["--shard", "1/2"], "--shard"),
            (vec!["--friction-mode", "regularised"], "exact friction"),
        ],
    );
}
