//! `jeffcott continue grazing-curve | pd-curve | ns-curve`: the documented files and columns, the
//! start against the one-parameter branch's special point, and errors naming the option
//! (exit 2).

use std::process::Command;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_jeffcott"))
        .args(args)
        .output()
        .expect("run jeffcott")
}

/// Both curves in a small box: `curve.csv` with `pt, omega, mu_o, type` first, an `EP` at
/// each end (both on the `mu_o` edges, located there to the engine's 1e-9), `curve.json`
/// and the pictures; the printed start is the special point of the `continue cycles`
/// branch at the same parameters (the same point found the same way: to the 8 digits
/// printed).
#[test]
fn the_cycle_curves_write_their_files() {
    let dir = tempfile::tempdir().unwrap();
    for (cmd, zeta_t, from, mu_box, label, hopf) in [
        (
            "grazing-curve",
            "0",
            "1.4257,0.35",
            "0.33:0.37",
            "GR",
            "2.5",
        ),
        ("pd-curve", "0.01", "2.2087,0.1", "0.09:0.11", "PD", "2.07"),
        (
            "ns-curve",
            "0.01",
            "2.7278,0.1",
            "0.099:0.101",
            "NS",
            "2.07",
        ),
    ] {
        let out = dir.path().join(cmd);
        let r = run(&[
            "continue",
            cmd,
            "--zeta-t",
            zeta_t,
            "--from",
            from,
            "--omega",
            "0.5:4.8",
            "--mu-o",
            mu_box,
            "--out",
            out.to_str().unwrap(),
        ]);
        let stdout = String::from_utf8_lossy(&r.stdout).to_string();
        assert!(
            r.status.success(),
            "{cmd}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        let text = std::fs::read_to_string(out.join("curve.csv")).unwrap();
        let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
        assert_eq!(rows[0][..4], ["pt", "omega", "mu_o", "type"]);
        assert!(rows.len() > 3, "{cmd}: {} rows", rows.len());
        assert_eq!(rows[1][3], "EP");
        assert_eq!(rows.last().unwrap()[3], "EP");
        let (lo, hi) = mu_box.split_once(':').unwrap();
        let mus: Vec<f64> = [&rows[1], rows.last().unwrap()]
            .iter()
            .map(|r| r[2].parse().unwrap())
            .collect();
        let edges = [mus[0].min(mus[1]), mus[0].max(mus[1])];
        let want = [lo.parse::<f64>().unwrap(), hi.parse::<f64>().unwrap()];
        assert!((edges[0] - want[0]).abs() < 1e-8 && (edges[1] - want[1]).abs() < 1e-8);
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("curve.json")).unwrap())
                .unwrap();
        assert_eq!(j["kind"], cmd);
        for f in ["curve.png", "curve.svg"] {
            assert!(out.join(f).exists(), "{cmd}: no {f}");
        }
        // The one-parameter branch at the start's mu_o has its special point there.
        let (_, mu) = from.split_once(',').unwrap();
        let bdir = dir.path().join(format!("{cmd}-branch"));
        let b = run(&[
            "continue",
            "cycles",
            "--zeta-t",
            zeta_t,
            "--mu-o",
            mu,
            "--from-hopf",
            hopf,
            "--range",
            "1.0:3.0",
            "--out",
            bdir.to_str().unwrap(),
            "--no-plots",
        ]);
        assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
        // The NS is on the doubled orbit, switched to at the branch's PD.
        let b = if label == "NS" {
            let ddir = dir.path().join(format!("{cmd}-doubled"));
            let d = run(&[
                "continue",
                "cycles",
                "--from-branch",
                bdir.to_str().unwrap(),
                "--at",
                "PD",
                "--range",
                "2.2:3.0",
                "--out",
                ddir.to_str().unwrap(),
                "--no-plots",
            ]);
            assert!(d.status.success(), "{}", String::from_utf8_lossy(&d.stderr));
            d
        } else {
            b
        };
        let bout = String::from_utf8_lossy(&b.stdout).to_string();
        let w = printed_omega(&bout, label);
        assert!(
            stdout.contains(&format!("start omega = {w}")),
            "{cmd}: {stdout} vs branch {bout}"
        );
    }
}

#[test]
fn bad_options_name_themselves_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().join("x");
    let o = o.to_str().unwrap();
    let base = |from: &'static str| {
        vec![
            "continue",
            "grazing-curve",
            "--zeta-t",
            "0",
            "--from",
            from,
            "--omega",
            "0.5:4.8",
            "--mu-o",
            "0:1",
            "--out",
            o,
        ]
    };
    let mut cases = vec![
        (base("1.4257"), "--from"),
        (base("9,0.35"), "--from"),
        (base("1.4257,0"), "--from"),
        (base("1.4257,x"), "--from"),
    ];
    let mut full = base("1.4257,0.35");
    full.extend(["--model", "full"]);
    cases.push((full, "--model"));
    // No Hopf point of the whirl inside this box: nothing to start from.
    cases.push((
        vec![
            "continue",
            "pd-curve",
            "--zeta-t",
            "0.01",
            "--from",
            "1,0.1",
            "--omega",
            "0.5:1.5",
            "--mu-o",
            "0.05:0.15",
            "--out",
            o,
        ],
        "Hopf",
    ));
    for (args, needle) in cases {
        let r = run(&args);
        let err = String::from_utf8_lossy(&r.stderr).to_string();
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// `continue lpc-curve`: the fold-of-cycles curve of Fig. 6(b) from the `LPC` of the
/// cycles born at the Hopf point near 3.6 at `mu_o = 0.216`: its start is that branch's
/// `LPC` (as `continue cycles` prints it), it passes a fold-flip (`LPPD`, a row of
/// `curve.csv` and an entry of `curve.json`'s `special_points` with its multipliers, -1 and
/// a double 1 among them) and ends at the generalised Hopf point (`GH`) and on the box
/// edge (`EP`); `pd-curve` labels the same `LPPD`.
#[test]
fn the_lpc_curve_labels_its_fold_flip_and_ends_at_gh() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("lpc");
    let r = run(&[
        "continue",
        "lpc-curve",
        "--zeta-t",
        "0.01",
        "--from",
        "3.82,0.216",
        "--omega",
        "0.5:4.8",
        "--mu-o",
        "0:1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let stdout = String::from_utf8_lossy(&r.stdout).to_string();
    let b = run(&[
        "continue",
        "cycles",
        "--zeta-t",
        "0.01",
        "--mu-o",
        "0.216",
        "--from-hopf",
        "3.6",
        "--range",
        "3.6:4.8",
        "--out",
        dir.path().join("b").to_str().unwrap(),
        "--no-plots",
    ]);
    let bout = String::from_utf8_lossy(&b.stdout).to_string();
    let omega = printed_omega(&bout, "LPC");
    assert!(
        stdout.contains(&format!("LPC start omega = {omega}")),
        "{stdout}\nbranch: {bout}"
    );
    let text = std::fs::read_to_string(out.join("curve.csv")).unwrap();
    let types: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap())
        .collect();
    assert!(types.contains(&"LPPD"), "{types:?}");
    let ends = [types[0], *types.last().unwrap()];
    assert!(ends.contains(&"GH") && ends.contains(&"EP"), "{ends:?}");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("curve.json")).unwrap()).unwrap();
    assert_eq!(j["kind"], "lpc-curve");
    let sp = j["special_points"].as_array().unwrap();
    let lppd = sp
        .iter()
        .find(|s| s["label"] == "LPPD")
        .expect("an LPPD entry");
    assert_eq!(lppd["located"], true);
    let m: Vec<(f64, f64)> = lppd["multipliers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| (v[0].as_f64().unwrap(), v[1].as_f64().unwrap()))
        .collect();
    assert!(
        m.iter().any(|(re, im)| (re + 1.0).hypot(*im) < 1e-6),
        "{m:?}"
    );
    assert!(
        m.iter().any(|(re, im)| (re - 1.0).hypot(*im) < 1e-5),
        "{m:?}"
    );
    assert!(sp.iter().any(|s| s["label"] == "GH"), "{sp:?}");
    assert!(stdout.lines().any(|l| l.starts_with("LPPD")), "{stdout}");
    let w: f64 = lppd["omega"].as_f64().unwrap();
    // The PD curve of Fig. 7(b) labels the same fold-flip (two defining systems).
    let pd = dir.path().join("pd");
    let r = run(&[
        "continue",
        "pd-curve",
        "--zeta-t",
        "0.01",
        "--from",
        "2.2087,0.1",
        "--omega",
        "0.5:4.8",
        "--mu-o",
        "0:1",
        "--out",
        pd.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(pd.join("curve.json")).unwrap()).unwrap();
    assert!(
        j["special_points"]
            .as_array()
            .unwrap()
            .iter()
            .any(|s| s["label"] == "LPPD" && (s["omega"].as_f64().unwrap() - w).abs() < 1e-7),
        "{}",
        j["special_points"]
    );
    for f in ["curve.png", "curve.svg"] {
        assert!(out.join(f).exists(), "no {f}");
    }
}

/// The `omega = W` of the first line of a command's output that starts with `label` (as
/// `continue cycles` prints its special points), as printed.
fn printed_omega(out: &str, label: &str) -> String {
    let line = out
        .lines()
        .find(|l| l.starts_with(label))
        .unwrap_or_else(|| panic!("no {label} in {out}"));
    line.split("omega = ")
        .nth(1)
        .and_then(|r| r.split(',').next())
        .unwrap_or_else(|| panic!("no omega in {line}"))
        .to_string()
}
