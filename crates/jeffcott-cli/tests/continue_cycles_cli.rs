//! `jeffcott continue cycles`: the documented commands, files and columns; the special points
//! equal the library's; errors name the option (exit 2).

use std::process::Command;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_jeffcott"))
        .args(args)
        .output()
        .expect("run jeffcott")
}

#[test]
fn cycles_from_hopf_then_the_doubled_orbit_from_pd() {
    let dir = tempfile::tempdir().unwrap();
    let (d, d2) = (dir.path().join("d"), dir.path().join("d2"));
    let r = run(&[
        "continue",
        "cycles",
        "--zeta-t",
        "0.01",
        "--mu-o",
        "0.1",
        "--param",
        "omega",
        "--from-hopf",
        "2.0653",
        "--range",
        "2.0653:3",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let csv = std::fs::read_to_string(d.join("branch.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "pt,omega,mu_o,type,stable,n_unstable,period,f_n_min,amplitude_gamma,amplitude_theta,max_multiplier,switches,contact_fraction"
    );
    for f in ["branch.json", "branch.png", "branch.svg"] {
        assert!(d.join(f).exists(), "{f}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("branch.json")).unwrap()).unwrap();
    let sp = json["special_points"].as_array().unwrap();
    let pd = sp.iter().find(|s| s["type"] == "PD").expect("a PD point");
    let crit = pd["critical_multipliers"][0][0].as_f64().unwrap();
    // Located to 1e-9 in arclength along the branch: the multiplier is -1 to about that.
    assert!((crit + 1.0).abs() < 1e-6, "critical multiplier {crit}");
    let t_pd = pd["period"].as_f64().unwrap();
    let r = run(&[
        "continue",
        "cycles",
        "--from-branch",
        d.to_str().unwrap(),
        "--at",
        "PD",
        "--range",
        "2.2:3",
        "--out",
        d2.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let csv2 = std::fs::read_to_string(d2.join("branch.csv")).unwrap();
    let first: Vec<&str> = csv2.lines().nth(1).unwrap().split(',').collect();
    let t2: f64 = first[6].parse().unwrap();
    // The doubled orbit starts 0.02 along the critical eigenvector: T2 - 2 T = O(0.02^2).
    assert!(
        (t2 - 2.0 * t_pd).abs() < 1e-2,
        "doubled period {t2} vs 2 x {t_pd}"
    );
    // `--at PD:1` is `--at PD`; past the branch's count, the count is the error.
    let d3 = dir.path().join("d3");
    let r = run(&[
        "continue",
        "cycles",
        "--from-branch",
        d.to_str().unwrap(),
        "--at",
        "PD:1",
        "--range",
        "2.2:3",
        "--out",
        d3.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(
        std::fs::read_to_string(d3.join("branch.csv")).unwrap(),
        csv2
    );
    let n_pd = sp.iter().filter(|s| s["type"] == "PD").count();
    let past = format!("PD:{}", n_pd + 1);
    let r = run(&[
        "continue",
        "cycles",
        "--from-branch",
        d.to_str().unwrap(),
        "--at",
        &past,
        "--range",
        "2.2:3",
        "--out",
        d3.to_str().unwrap(),
        "--force",
    ]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains(&format!("--at {past}")) && err.contains(&format!("has {n_pd} PD point")),
        "{err}"
    );
}

#[test]
fn cycles_errors_name_the_option_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("e");
    let o = out.to_str().unwrap();
    let cases: [(&[&str], &str); 3] = [
        (
            &[
                "--zeta-t",
                "0.01",
                "--mu-o",
                "0.1",
                "--from-hopf",
                "1.2",
                "--range",
                "1.2:1.5",
            ],
            "--from-hopf",
        ),
        (
            &[
                "--from-branch",
                "/nonexistent",
                "--at",
                "XX",
                "--range",
                "2.2:3",
            ],
            "--at",
        ),
        (&["--from-hopf", "2.0653", "--range", "2.0653"], "--range"),
    ];
    for (args, option) in cases {
        let mut a = vec!["continue", "cycles", "--out", o];
        a.extend_from_slice(args);
        let r = run(&a);
        assert_eq!(r.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(err.contains(option), "{args:?}: {err}");
    }
}

/// `--model full`: the compliant stator's cycles from the Hopf point, through the period
/// doubling and grazing (`GR`, then a fold of the partial-rub cycles, `LPC`); branch.csv's
/// `f_n_min` (the contact force continued, `kappa (rho_min - 1)`) falls below 0 past `GR`,
/// and the full model's `PD` lies within `O(1/kappa)` of the rigid model's (the library's
/// test `the_full_models_period_doubling_tends_to_the_rigid_models_like_1_over_kappa`
/// measures the rate).
#[test]
fn full_model_cycles_pass_grazing() {
    let dir = tempfile::tempdir().unwrap();
    let (d, r_dir) = (dir.path().join("full"), dir.path().join("rigid"));
    let args = |out: &std::path::Path, full: bool| {
        let mut a = vec![
            "continue".to_string(),
            "cycles".into(),
            "--zeta-t".into(),
            "0.01".into(),
            "--mu-o".into(),
            "0.1".into(),
            "--param".into(),
            "omega".into(),
            "--from-hopf".into(),
            "2.0653".into(),
            "--range".into(),
            "2.0653:3".into(),
            "--out".into(),
            out.to_str().unwrap().into(),
            "--no-plots".into(),
        ];
        if full {
            a.extend(["--model".into(), "full".into()]);
        }
        a
    };
    // The parameters of the special points `label` printed in `text`, in order.
    let values_in = |text: &str, label: &str| -> Vec<f64> {
        text.lines()
            .filter(|l| l.starts_with(label))
            .map(|l| l.split("omega = ").nth(1).unwrap()[..10].parse().unwrap())
            .collect()
    };
    let value_in = |text: &str, label: &str| values_in(text, label)[0];
    let a = args(&d, true);
    let r = run(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = String::from_utf8_lossy(&r.stdout).to_string();
    let labels: Vec<&str> = text
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    let at = |l: &str| labels.iter().position(|x| *x == l).unwrap();
    assert!(at("PD") < at("GR") && at("GR") < at("LPC"), "{text}");
    let csv = std::fs::read_to_string(d.join("branch.csv")).unwrap();
    let f_n_min: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(7).unwrap().parse().unwrap())
        .collect();
    assert!(f_n_min[0] > 0.0 && f_n_min.iter().any(|v| *v < 0.0));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("branch.json")).unwrap()).unwrap();
    assert_eq!(json["model"], "full");
    // Every special point located, GR included (on the contact-only orbits); none printed
    // as unlocated.
    let specials = json["special_points"].as_array().unwrap();
    assert!(
        specials.iter().all(|s| s["located"] == true),
        "{specials:?}"
    );
    assert!(!text.contains("not located"), "{text}");
    // The doubled orbit at its PD, in the branch's own model; --model must name it.
    let d2 = dir.path().join("full2");
    let (ds, d2s) = (d.to_str().unwrap(), d2.to_str().unwrap());
    let switch = |extra: &[&str]| {
        let mut a = vec!["continue", "cycles", "--from-branch", ds, "--at", "PD"];
        a.extend_from_slice(&["--range", "2.2:2.4", "--out", d2s, "--no-plots", "--force"]);
        a.extend_from_slice(extra);
        run(&a)
    };
    let r2 = switch(&[]);
    assert!(
        r2.status.success(),
        "{}",
        String::from_utf8_lossy(&r2.stderr)
    );
    let json2: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d2.join("branch.json")).unwrap()).unwrap();
    assert_eq!(json2["model"], "full");
    let r3 = switch(&["--model", "rigid"]);
    assert_eq!(r3.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r3.stderr).contains("--model rigid"));
    let a = args(&r_dir, false);
    let rr = run(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(rr.status.success());
    let rigid_text = String::from_utf8_lossy(&rr.stdout).to_string();
    let (pd_full, pd_rigid) = (value_in(&text, "PD "), value_in(&rigid_text, "PD "));
    // kappa = 1e4: 2.08e-3 apart; the rate is the library test's.
    assert!(
        pd_full > pd_rigid && pd_full - pd_rigid < 3e-3,
        "{pd_full} {pd_rigid}"
    );
    // docs/continuation-cycles.md prints these points as computed here.
    let value = |label: &str| value_in(&text, label);
    let docs = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/continuation-cycles.md"),
    )
    .unwrap();
    let flat = docs.split_whitespace().collect::<Vec<_>>().join(" ");
    let (folds, pds) = (values_in(&text, "LPC"), values_in(&text, "PD "));
    let grazings = values_in(&text, "GR ");
    assert!(
        folds.len() == 3 && pds.len() == 4 && grazings.len() >= 3,
        "{text}"
    );
    let turn = json["end"]["reason"].as_str().unwrap();
    for want in [
        format!("PD at Ω = {pd_full:.5} (the rigid model's at {pd_rigid:.5})"),
        format!("grazing (`GR`) at Ω = {:.5}", value("GR ")),
        format!(
            "(`LPC`) at Ω = {:.5}, and the branch turning back",
            folds[0]
        ),
        format!("a second fold (`LPC`) at Ω = {:.5}", folds[1]),
        format!("(`PD` at Ω = {:.5} and {:.5})", pds[1], pds[2]),
        // The third GR: where the brief contact between the lift-offs vanishes.
        format!("a grazing at Ω = {:.8}", grazings[2]),
        format!(
            "down to a fold (`LPC` {:.5}), a period doubling (`PD` {:.5})",
            folds[2], pds[3]
        ),
        format!(
            "The branch ends at Ω = {:.5} where the slip in contact reverses",
            value("EP ")
        ),
    ] {
        assert!(
            flat.contains(&want),
            "docs/continuation-cycles.md should contain `{want}`"
        );
    }
    assert!(turn.contains("slip reversal"), "{turn}");
}

/// docs/continuation-cycles.md's example of a branch joining two Hopf points: it ends at
/// the second (`HB`, `branch.json`'s end `terminal`), instead of turning there (an `LPC`)
/// and retracing itself.
#[test]
fn a_rigid_branch_ends_at_the_second_hopf_point() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("d");
    let r = run(&[
        "continue",
        "cycles",
        "--zeta-t",
        "0.01",
        "--omega",
        "2.5",
        "--param",
        "mu-o",
        "--from-hopf",
        "0.1",
        "--range",
        "0:0.4",
        "--out",
        d.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = String::from_utf8_lossy(&r.stdout).to_string();
    assert!(text.lines().last().unwrap().starts_with("HB "), "{text}");
    assert!(!text.contains("LPC"), "{text}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("branch.json")).unwrap()).unwrap();
    assert_eq!(json["end"]["kind"], "terminal");
    assert_eq!(json["end"]["label"], "HB");
    let csv = std::fs::read_to_string(d.join("branch.csv")).unwrap();
    assert_eq!(csv.lines().last().unwrap().split(',').nth(3), Some("HB"));
}

/// docs/continuation-cycles.md's command for the stator contact mode's cycles: the branch
/// starts through grazing (its first printed point `GR`, within 1e-7 of the Hopf point),
/// `branch.json` counts the points solved at fixed amplitude as the docs say, those before
/// `GR` are in full contact and those after leave the stator twice per period.
#[test]
fn the_stator_contact_modes_branch_starts_through_grazing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("cm");
    let r = run(&[
        "continue",
        "cycles",
        "--model",
        "full",
        "--zeta-t",
        "0.01",
        "--mu-o",
        "0.1",
        "--from-hopf",
        "1.0078",
        "--range",
        "1.0:1.3",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = String::from_utf8_lossy(&r.stdout).to_string();
    let first = text.lines().next().unwrap();
    assert!(first.starts_with("GR "), "{text}");
    let omega: f64 = first.split("omega = ").nth(1).unwrap()[..10]
        .parse()
        .unwrap();
    assert!((omega - 1.00781145).abs() < 1e-7, "{first}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("branch.json")).unwrap()).unwrap();
    let n = json["fixed_amplitude_points"].as_u64().unwrap() as usize;
    let docs = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/continuation-cycles.md"),
    )
    .unwrap();
    let flat = docs.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        flat.contains(&format!(
            "`fixed_amplitude_points` in `branch.json`: {n} here"
        )),
        "{n}"
    );
    let mut rd = csv::Reader::from_path(d.join("branch.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    let gr = rows.iter().position(|r| &r[3] == "GR").unwrap();
    assert!(gr < n);
    for (k, row) in rows.iter().enumerate() {
        let switches: usize = row[11].parse().unwrap();
        assert_eq!(switches, if k < gr { 0 } else { 2 }, "row {k}");
    }
    assert!(d.join("branch.png").exists() && d.join("branch.svg").exists());
}
