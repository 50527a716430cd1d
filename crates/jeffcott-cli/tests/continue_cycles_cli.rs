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
        "pt,omega,mu_o,type,stable,n_unstable,period,f_n_min,amplitude_gamma,amplitude_theta,max_multiplier"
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
