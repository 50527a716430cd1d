//! `jeffcott bifurcation`: the friction mode run is the one asked for and the one recorded
//! (exact with the full model is refused, exit 2); a sweep that stops at lift-off says so; `--shard` is not
//! an option; the command-line sweep (value by value, from its checkpoint records) finds
//! the same transitions as the library's sweep in one call.

use jeffcott::dynamics::bifurcation::{bifurcation, transitions, BifurcationSpec};
use jeffcott::dynamics::SteadySettings;
use jeffcott::simulate::ModelKind;
use jeffcott::Params;
use std::path::Path;
use std::process::{Command, Output};

fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jeffcott"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run jeffcott")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("bifurcation.json")).unwrap()).unwrap()
}

/// Fig. 7(a) near its lift-off, Omega decreasing at step 0.05.
const FIG7A: &[&str] = &[
    "bifurcation",
    "--zeta-t",
    "0",
    "--mu-o",
    "0.35",
    "--range",
    "1.3:1.6:7",
    "--direction",
    "down",
    "--no-plots",
];

fn args<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    FIG7A.iter().copied().chain(extra.iter().copied()).collect()
}

#[test]
fn the_friction_mode_run_is_the_one_asked_for_and_recorded() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // Exact friction, asked for or by default (the command line's default): run and recorded.
    for (out, extra) in [
        ("x", &["--friction-mode", "exact"][..]),
        ("default", &[][..]),
    ] {
        let mut a = args(extra);
        a.extend(["--out", out]);
        let o = run(d, &a);
        assert!(o.status.success(), "{}", stderr(&o));
        let j = json(&d.join(out));
        assert_eq!(j["parameters"]["friction_mode"], "exact", "{j}");
        assert!(j["parameters"].get("delta_f").is_none(), "{j}");
    }
    // The regularised law with an explicit delta_f: run and recorded.
    let o = run(d, &args(&["--delta-f", "1e6", "--out", "d6"]));
    assert!(o.status.success(), "{}", stderr(&o));
    let j6 = json(&d.join("d6"));
    assert_eq!(j6["parameters"]["friction_mode"], "regularised");
    assert_eq!(j6["parameters"]["delta_f"], 1e6);
    // The full model has no exact path: refused when asked for, regularised by default.
    let o = run(
        d,
        &args(&["--model", "full", "--friction-mode", "exact", "--out", "f"]),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--friction-mode exact with --model full"),
        "{}",
        stderr(&o)
    );
    assert!(!d.join("f/bifurcation.json").exists());
}

#[test]
fn a_sweep_stopped_at_lift_off_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let o = run(d, &args(&["--out", "a"]));
    assert!(o.status.success(), "{}", stderr(&o));
    let j = json(&d.join("a"));
    let lift: Vec<&serde_json::Value> = j["transitions"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["kind"] == "lift-off")
        .collect();
    assert_eq!(lift.len(), 1, "{j}");
    let stopped = j["stopped"].as_array().unwrap();
    assert_eq!(stopped.len(), 1, "{j}");
    let s = &stopped[0];
    assert_eq!(s["kind"], "lift-off");
    assert_eq!(s["direction"], "down");
    assert_eq!(s["value"], lift[0]["to"]);
    // Values run: from 1.6 down to the lift-off value, step 0.05; the rest not run.
    let to = lift[0]["to"].as_f64().unwrap();
    let run_values = ((1.6 - to) / 0.05).round() as u64 + 1;
    assert_eq!(s["values_not_run"].as_u64().unwrap(), 7 - run_values, "{j}");
    let err = stderr(&o);
    assert!(
        err.contains(&format!("{run_values} values of 7")) && err.contains("stopped at lift-off"),
        "{err}"
    );
    // The library's sweep in one call over the same values: the same transitions.
    // (The command line's default friction is exact.)
    let mut base = Params {
        zeta_t: 0.0,
        ..Params::default()
    }
    .with_mu_o(0.35);
    base.friction.sign = jeffcott::SignModel::Exact;
    let values: Vec<f64> = (0..7).map(|k| 1.6 - 0.05 * k as f64).collect();
    let br = bifurcation(&BifurcationSpec {
        model: ModelKind::Rigid,
        base,
        param: "omega".into(),
        values,
        initial: None,
        steady: SteadySettings::default(),
        perturbation: 1e-4,
    })
    .unwrap();
    let lib = transitions(&br);
    let cli = j["transitions"].as_array().unwrap();
    assert_eq!(lib.len(), cli.len(), "{lib:?} vs {cli:?}");
    for (a, b) in lib.iter().zip(cli) {
        assert_eq!(a.kind.name(), b["kind"]);
        // The grid values agree to round-off (1.6 - 0.05 k vs the CLI's A + (B - A) k / (N - 1)).
        assert!((a.from - b["from"].as_f64().unwrap()).abs() < 1e-12);
        assert!((a.to - b["to"].as_f64().unwrap()).abs() < 1e-12);
    }
}

#[test]
fn shard_is_not_an_option() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let o = run(d, &args(&["--shard", "1/2", "--out", "s"]));
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("unexpected argument '--shard'"),
        "{}",
        stderr(&o)
    );
    let help = run(d, &["bifurcation", "--help"]);
    let text = String::from_utf8_lossy(&help.stdout);
    assert!(!text.contains("--shard"), "{text}");
    assert!(text.contains("stick-slip integrator"), "{text}");
}

#[test]
fn continuation_overlay_runs_on_the_rigid_model_and_is_refused_elsewhere() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // Refused with the full model, or another parameter: exit 2, naming the option.
    let full: Vec<&str> = args(&["--model", "full"]);
    let mu: Vec<&str> = vec![
        "bifurcation",
        "--param",
        "mu-o",
        "--omega",
        "2",
        "--range",
        "0.3:0.4:3",
    ];
    for mut a in [full, mu] {
        a.extend(["--continuation", "--out", "refused"]);
        let o = run(d, &a);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("--continuation"), "{}", stderr(&o));
    }
    // Drawn on the rigid model in Omega.
    let mut a: Vec<&str> = FIG7A
        .iter()
        .copied()
        .filter(|s| *s != "--no-plots")
        .collect();
    a.extend(["--continuation", "--out", "drawn"]);
    let o = run(d, &a);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("drawn/bifurcation.png").exists());
}

/// The library's resumable sweep is the command's: `--direction both` (the way down from the
/// way up's end, through a Hopf point) gives in bifurcation.csv exactly the library's
/// records (section points to the bit: the files print the shortest round-trip decimal),
/// events and steady kinds; and the library's sweep stopped after some values and replayed
/// from their records goes on to the same records as the uninterrupted sweep.
#[test]
fn the_library_sweep_is_the_commands_and_resumes_exactly() {
    use jeffcott::dynamics::diagram::{BifurcationSweep, Direction};
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let o = run(
        d,
        &[
            "bifurcation",
            "--zeta-t",
            "0.01",
            "--mu-o",
            "0.1",
            "--range",
            "1:2.5:12",
            "--direction",
            "both",
            "--no-plots",
            "--out",
            "b",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let mut base = Params {
        zeta_t: 0.01,
        ..Params::default()
    }
    .with_mu_o(0.1);
    base.friction.sign = jeffcott::SignModel::Exact;
    let spec = BifurcationSpec {
        model: ModelKind::Rigid,
        base,
        param: "omega".into(),
        values: jeffcott::maps::GridAxis::new(1.0, 2.5, 12)
            .unwrap()
            .values(),
        initial: None,
        steady: SteadySettings::default(),
        perturbation: 1e-4,
    };
    let mut whole = BifurcationSweep::new(spec.clone(), Direction::Both);
    while whole.advance().is_some() {}
    let diagram = whole.diagram();
    assert_eq!(diagram.passes.len(), 2);
    // The library's rows as the file has them: (value, point, period, event, direction,
    // steady) per section point.
    let mut lib = Vec::new();
    for pd in &diagram.passes {
        for (r, e) in pd.steps.iter().zip(&pd.events) {
            let x = r.outcome.as_ref().expect("no value fails here");
            // The file's rule: a settled value's points, an unconverged value's last
            // ones; otherwise one row with NaN.
            let unconverged = x.kind == jeffcott::SteadyKind::Unconverged;
            let pts = if r.settled() || (unconverged && !x.points.is_empty()) {
                x.points.clone()
            } else {
                vec![f64::NAN]
            };
            for v in pts {
                lib.push((
                    r.value,
                    v,
                    x.period,
                    e.map_or("", |e| e.name()).to_string(),
                    pd.pass.name().to_string(),
                    x.kind.name().to_string(),
                ));
            }
        }
    }
    let mut rdr = csv::Reader::from_path(d.join("b/bifurcation.csv")).unwrap();
    let cli: Vec<csv::StringRecord> = rdr.records().map(|r| r.unwrap()).collect();
    assert_eq!(cli.len(), lib.len());
    for (c, l) in cli.iter().zip(&lib) {
        let num = |k: usize| c[k].parse::<f64>().unwrap();
        assert_eq!(num(0).to_bits(), l.0.to_bits(), "{c:?} vs {l:?}");
        let same = num(1).to_bits() == l.1.to_bits() || (num(1).is_nan() && l.1.is_nan());
        assert!(same, "{c:?} vs {l:?}");
        assert_eq!(
            (c[2].parse::<usize>().unwrap(), &c[3], &c[4], &c[5]),
            (l.2, l.3.as_str(), l.4.as_str(), l.5.as_str()),
        );
    }
    assert!(
        lib.iter().any(|l| l.3 == "hopf"),
        "no Hopf point on the way"
    );
    let json = json(&d.join("b"));
    let trans: Vec<_> = diagram.passes.iter().flat_map(|p| &p.transitions).collect();
    assert_eq!(json["transitions"].as_array().unwrap().len(), trans.len());
    // Stopped after each k values and replayed from the records: the same sweep.
    let records = whole.records().to_vec();
    for k in [1, 7, 12, 15] {
        let mut cut = BifurcationSweep::new(spec.clone(), Direction::Both);
        for _ in 0..k {
            cut.advance();
        }
        let mut resumed = BifurcationSweep::new(spec.clone(), Direction::Both);
        resumed.replay(cut.records().to_vec()).unwrap();
        while resumed.advance().is_some() {}
        assert_eq!(resumed.records(), &records[..], "cut after {k}");
    }
    // A checkpoint that is not this sweep's: refused, naming the step.
    let mut other = records[..3].to_vec();
    other[2].value += 0.5;
    let e = BifurcationSweep::new(spec, Direction::Both)
        .replay(other)
        .unwrap_err();
    assert!(e.contains("step 2"), "{e}");
}
