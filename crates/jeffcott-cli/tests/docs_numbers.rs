//! Numbers in the prose (README.md, docs/*.md) that come from a computation: each is
//! recomputed here, or read from the generated docs/REPRODUCTION.md (which
//! `tests/figures.rs` checks is current), and the prose must print it as the computation
//! does. A number that drifts fails here; the message gives the text to write.

use jeffcott::forward_whirl::existence_argument;
use jeffcott::{
    backward_cycle, compliant_stability, compliant_whirl, forward_whirl_states, omega_stick,
    rigid_stability, BackwardSettings, BarthaMass, Params, SignModel,
};
use std::path::PathBuf;
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(repo().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// `text` (the file `name`) contains `want`, line breaks and runs of spaces counting as
/// one space (prose is wrapped).
fn has(name: &str, text: &str, want: &str) {
    let flat = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        flat(text).contains(&flat(want)),
        "{name} should contain `{want}`"
    );
}

/// `x` to `n` significant digits, as the tables print it (`0` for 0).
fn sig(x: f64, n: i32) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let d = (n - 1 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.d$}")
}

/// `n` with a space between groups of three digits (`28 710`), as the README's tables.
fn grouped(n: u64) -> String {
    let d = n.to_string();
    let mut out = String::new();
    for (i, c) in d.chars().enumerate() {
        if i > 0 && (d.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

/// The paper's regularised law, which the Fig. 4 eigenvalue numbers of the README (and
/// `examples/fig4_stability.rs`) were computed with.
fn fig4_params(kappa: f64) -> Params {
    let mut p = Params::default()
        .with_mu_o(0.6)
        .with_sign(SignModel::Regularised { delta_f: 1e8 });
    p.omega = 2.0;
    p.kappa = kappa;
    p
}

/// README, Fig. 4: the three commands as printed, run, give the motions and numbers of
/// the table above them.
#[test]
fn readme_fig4_commands_give_the_table() {
    let readme = read("README.md");
    let dir = tempfile::tempdir().unwrap();
    let mut motions = Vec::new();
    for line in readme.lines().filter(|l| {
        l.starts_with("jeffcott simulate --omega 2 --mu-o 0.6 ") && l.contains("runs/fig4-")
    }) {
        let mut args: Vec<String> = line.split_whitespace().skip(1).map(String::from).collect();
        let k = args.iter().position(|a| a == "--out").expect("--out");
        args[k + 1] = dir
            .path()
            .join(format!("run{}", motions.len()))
            .display()
            .to_string();
        args.extend(["--no-plots".into(), "--json".into()]);
        let o = Command::new(env!("CARGO_BIN_EXE_jeffcott"))
            .args(&args)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{line}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        motions.push((line.to_string(), v));
    }
    assert_eq!(motions.len(), 3, "the three Fig. 4 commands");
    let motion = |i: usize| motions[i].1["motion"].as_str().unwrap().to_string();
    let stat = |i: usize, k: &str| motions[i].1["statistics"][k].as_f64().unwrap();
    // Backward whirl: pure stick, whirl ratio, the range of rho.
    assert_eq!(motion(0), "backward-whirl", "{}", motions[0].0);
    assert_eq!(motions[0].1["stick_fraction"].as_f64(), Some(1.0));
    has(
        "README.md",
        &readme,
        &format!(
            "`backward-whirl`, pure stick (`stick_fraction = 1`), whirl ratio {:.2}, `rho` {:.3}-{:.3}",
            stat(0, "whirl_ratio"),
            stat(0, "rho_min"),
            stat(0, "rho_max")
        ),
    );
    // The first command is workload W1 with exact friction (the defaults): the work in
    // the README's benchmark table is this run's.
    let solver = |k: &str| motions[0].1["solver"][k].as_u64().unwrap();
    has(
        "README.md",
        &readme,
        &format!(
            "| W1, exact friction ({} mode switches) | DOP853 per mode | {} | {} | {} k |",
            solver("mode_switches"),
            grouped(solver("steps")),
            grouped(solver("rejected")),
            (solver("rhs_evals") as f64 / 1e3).round()
        ),
    );
    assert_eq!(motion(1), "free-whirl", "{}", motions[1].0);
    has(
        "README.md",
        &readme,
        &format!("`free-whirl`, whirl ratio {:.3}", stat(1, "whirl_ratio")),
    );
    // The forward whirl is not reached: the command's window ends in backward whirl.
    assert_eq!(motion(2), "backward-whirl", "{}", motions[2].0);
    has("README.md", &readme, "**not reached**");
}

/// README, Fig. 4's difference from the paper: Eq. (24)'s argument, the stable root, its
/// rigid-model stability and the compliant contact-mode growth rate for each kappa.
#[test]
fn readme_fig4_eigenvalue_numbers() {
    let readme = read("README.md");
    let p = fig4_params(1e4);
    has(
        "README.md",
        &readme,
        &format!("its argument is {:.3}", existence_argument(&p)),
    );
    let w = forward_whirl_states(&p, true)[0];
    has(
        "README.md",
        &readme,
        &format!(
            "(`gamma_o = {:.3}`, `theta_o = {:.4}`, `F_n = {:.2}`)",
            w.gamma_o, w.theta_o, w.f_n
        ),
    );
    let rigid = rigid_stability(&p, &w).unwrap().max_re();
    has(
        "README.md",
        &readme,
        &format!("(largest real part {rigid:.4})"),
    );
    let c = compliant_whirl(&p, &w).unwrap();
    has("README.md", &readme, &format!("`rho_o = {:.5}`", c.rho_o));
    let growth = |kappa: f64| {
        let q = fig4_params(kappa);
        let c = compliant_whirl(&q, &w).unwrap();
        compliant_stability(&q, &c).unwrap().max_re()
    };
    has(
        "README.md",
        &readme,
        &format!("+{:.3} at kappa = 1e4", growth(1e4)),
    );
    let list: Vec<String> = [1e3, 1e4, 1e5, 1e6, 1e7]
        .iter()
        .map(|&k| format!("+{:.3}", growth(k)))
        .collect();
    has(
        "README.md",
        &readme,
        &format!("{} for kappa = 1e3 ... 1e7", list.join(", ")),
    );
}

/// README and docs/maps.md: the lift-off lines and Eq. (28) at mu_o = 0.1, as the report
/// prints them.
#[test]
fn map_numbers_match_the_report() {
    let report = read("docs/REPRODUCTION.md");
    let (readme, maps) = (read("README.md"), read("docs/maps.md"));
    for v in ["0.833712", "1.385012"] {
        has("docs/REPRODUCTION.md", &report, v);
        has("README.md", &readme, v);
        has("docs/maps.md", &maps, v);
    }
    let p = Params::default();
    let m = omega_stick(p.zeta_b, p.r_over_delta, 0.9, BarthaMass::Rotor, 0.1);
    let t = omega_stick(p.zeta_b, p.r_over_delta, 0.9, BarthaMass::Total, 0.1);
    has(
        "docs/REPRODUCTION.md",
        &report,
        &format!("at mu_o = 0.1: Omega > {m:.4} with the rotor mass M"),
    );
    let pair = format!("{t:.4} against {m:.4} at mu_o = 0.1");
    has("README.md", &readme, &pair);
    has(
        "docs/maps.md",
        &maps,
        &format!("Omega_stick = {m:.4} (M) vs {t:.4} (M + m)"),
    );
}

/// docs/dynamics.md's Fig. 7 table: the brackets of the report's sweeps (step 0.02).
#[test]
fn fig7_table_matches_the_report() {
    let report = read("docs/REPRODUCTION.md");
    let dynamics = read("docs/dynamics.md");
    // "hopf between Omega = 2.58 and 2.56" in the report is "2.58 -> 2.56" in the table.
    let bracket = |row: &str, kind: &str| -> String {
        let key = format!("{kind} between Omega = ");
        let i = row
            .find(&key)
            .unwrap_or_else(|| panic!("the report's Fig. 7 row has no {kind}: {row}"));
        let (a, rest) = row[i + key.len()..].split_once(" and ").unwrap();
        let b: String = rest
            .chars()
            .take_while(|c| c.is_ascii_digit() || *c == '.')
            .collect();
        format!("{a} -> {b}")
    };
    let row = |tag: &str| {
        report
            .lines()
            .find(|l| l.starts_with("| 7 |") && l.contains(tag))
            .unwrap_or_else(|| panic!("no Fig. 7 {tag} row in the report"))
            .to_string()
    };
    let (a, b) = (row("(a)"), row("(b)"));
    let crossing = |r: &str| {
        let i = r.find("eigenvalue crossing at Omega = ").unwrap() + 31;
        r[i..i + 8].to_string()
    };
    let want_a = format!(
        "| (a) zeta_t = 0, mu_o = 0.35 | down | {} | {} | none | {} |",
        bracket(&a, "hopf"),
        crossing(&a),
        bracket(&a, "lift-off")
    );
    let want_b = format!(
        "| (b) zeta_t = 0.01, mu_o = 0.10 | up | {} | {} | {} | {} |",
        bracket(&b, "hopf"),
        crossing(&b),
        bracket(&b, "period-doubling"),
        bracket(&b, "lift-off")
    );
    has("docs/dynamics.md", &dynamics, &want_a);
    has("docs/dynamics.md", &dynamics, &want_b);
}

/// docs/dynamics.md's Fig. 10 table: the two cycles recomputed (exact friction, the
/// command line's default; `jeffcott cycle` runs the same `backward_cycle`).
#[test]
fn fig10_table_is_recomputed() {
    let dynamics = read("docs/dynamics.md");
    for (w, mu, label) in [
        (0.66, 0.054, "Omega 0.66, mu_o 0.054"),
        (7.98, 0.05, "Omega 7.98, mu_o 0.05"),
    ] {
        let mut p = Params::default().with_mu_o(mu);
        p.omega = w;
        assert_eq!(p.friction.sign, SignModel::Exact);
        let c = backward_cycle(&p, &BackwardSettings::default());
        let s = c.stats.unwrap_or_else(|| panic!("{label}: {:?}", c.error));
        let row = format!(
            "| {label} | {} | {} | {} | {:.2} | {} | {:.1} | {} | {} |",
            c.region.name(),
            sig(s.period, 4),
            sig(s.period_drive, 3),
            s.stick_fraction,
            sig(s.v_rel_max, 2),
            s.f_n_min,
            sig(s.theta_mean, 3),
            sig(s.theta_amplitude, 2),
        );
        has("docs/dynamics.md", &dynamics, &row);
    }
}

/// docs/maps.md, findings 2 and 7: the Coulomb fold at Omega = 2 and 4, and the compliant
/// stator's contact-mode growth rate (Fig. 6a's parameters, zeta_t = 0) with the count of
/// compliant-stable cells of the 71 x 51 map.
#[test]
fn maps_md_fold_and_compliant_numbers() {
    use jeffcott::maps::boundaries::fold_points;
    use jeffcott::{torsion_cell, MapBase, TorsionOptions};
    let maps = read("docs/maps.md");
    let base = |zeta_t: f64, kappa: f64| {
        let mut p = Params::default().with_mu_o(0.5);
        p.zeta_t = zeta_t;
        p.kappa = kappa;
        MapBase::new(p)
    };
    let fold = |w: f64| {
        fold_points(&base(0.01, 1e4), w)
            .into_iter()
            .find(|f| f.sign > 0.0)
            .unwrap()
            .mu_o
    };
    has(
        "docs/maps.md",
        &maps,
        &format!(
            "mu_fold(2) = {:.4}, tending to ~{:.2} at Omega = 4",
            fold(2.0),
            fold(4.0)
        ),
    );
    let opt = TorsionOptions {
        limit_cycles: false,
        compliant: true,
        ..TorsionOptions::default()
    };
    let growth = |w: f64, mu: f64, kappa: f64| {
        let c = torsion_cell(&base(0.0, kappa), w, mu, &opt).unwrap();
        c.compliant.expect("compliant whirl").max_re
    };
    has(
        "docs/maps.md",
        &maps,
        &format!(
            "({:.3} at Omega = 2, mu_o = 0.3; {:.3} at Omega = 3, mu_o = 0.1)",
            growth(2.0, 0.3, 1e4),
            growth(3.0, 0.1, 1e4)
        ),
    );
    let list: Vec<String> = [1e3, 1e4, 1e5, 1e6]
        .iter()
        .map(|&k| format!("{:.3}", growth(2.0, 0.3, k)))
        .collect();
    has(
        "docs/maps.md",
        &maps,
        &format!("({} at Omega = 2, mu_o = 0.3)", list.join(", ")),
    );
    // The count, from the map itself (no limit-cycle decision: it does not change it).
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fig6a");
    let o = Command::new(env!("CARGO_BIN_EXE_jeffcott"))
        .args([
            "map",
            "forward-whirl-torsion",
            "--zeta-t",
            "0",
            "--omega",
            "0.5:4:71",
            "--mu-o",
            "0:1:51",
            "--no-limit-cycles",
            "--no-plots",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("map.json")).unwrap()).unwrap();
    has(
        "docs/maps.md",
        &maps,
        &format!(
            "({} of {} cells for Fig. 6a at 71 x 51)",
            j["compliant"]["cells_stable"], 3621
        ),
    );
}

/// docs/MODEL.md's `[dimensional]` table, run as a config file, gives the groups its table
/// lists (and `zeta_t = 0.01` from `c = 1e-4`).
#[test]
fn model_md_dimensional_config_gives_the_groups() {
    let model = read("docs/MODEL.md");
    let start = model.find("```toml\n").expect("a toml block") + "```toml\n".len();
    let toml = &model[start..start + model[start..].find("```").unwrap()];
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("table1.toml");
    std::fs::write(&cfg, toml).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_jeffcott"))
        .args([
            "simulate",
            "--config",
            cfg.to_str().unwrap(),
            "--t-end",
            "1",
        ])
        .args(["--no-plots", "--json", "--out"])
        .arg(dir.path().join("run"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let p = &v["parameters"];
    // Derived in floating point from the SI values: equal to the groups to round-off.
    for (k, want) in [
        ("zeta_b", 0.1),
        ("zeta_t", 0.01),
        ("r", 10f64.sqrt()),
        ("m_b", 0.5),
        ("m_t", 0.01),
        ("m_f", 0.2),
        ("r_over_delta", 10.0),
        ("kappa", 1e4),
        ("v_scale", 0.01),
        ("omega", 2.0),
    ] {
        let got = p[k].as_f64().unwrap();
        assert!((got - want).abs() <= 1e-12 * want, "{k}: {got} vs {want}");
    }
}

/// README, "Benchmarks": the work of the regularised BDF rows (W1 and W2 with
/// `--delta-f 1e8 --method bdf`; `auto` takes Rodas5P on the rigid model) is that of `jeffcott simulate` with these options; the counts are
/// deterministic (the wall times beside them are labelled as measured).
#[test]
fn readme_benchmark_regularised_rows_are_the_simulate_runs() {
    let readme = read("README.md");
    let dir = tempfile::tempdir().unwrap();
    let rows = [
        (
            "W1 full, Coulomb, delta_f = 1e8, mu_o 0.6, Omega 2, state (1.001,0,0,0,-20,0)",
            vec![
                "--omega", "2", "--mu-o", "0.6", "--delta-f", "1e8", "--method", "bdf",
            ],
        ),
        (
            "W2 rigid, Coulomb, delta_f = 1e8, zeta_t 0.01, Omega 0.66, mu_o 0.054, state (0,0,-6.6,0)",
            vec![
                "--model", "rigid", "--mu-o", "0.054", "--omega", "0.66", "--zeta-t", "0.01",
                "--delta-f", "1e8", "--method", "bdf",
            ],
        ),
    ];
    for (k, (label, args)) in rows.iter().enumerate() {
        let out = dir.path().join(format!("run{k}"));
        let o = Command::new(env!("CARGO_BIN_EXE_jeffcott"))
            .arg("simulate")
            .args(args)
            .args(["--no-plots", "--json", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let solver = |key: &str| v["solver"][key].as_u64().unwrap();
        assert_eq!(v["solver"]["method"].as_str(), Some("bdf"));
        let rhs = solver("rhs_evals") as f64;
        let rhs = if rhs >= 1e6 {
            format!("{} M", sig(rhs / 1e6, 3))
        } else {
            format!("{} k", (rhs / 1e3).round())
        };
        has(
            "README.md",
            &readme,
            &format!(
                "| {label} | BDF (ours, NDF) | {} | {} | {rhs} |",
                grouped(solver("steps")),
                grouped(solver("rejected")),
            ),
        );
    }
}
