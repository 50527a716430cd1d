//! `jeffcott figures`: the committed report is current, `--quick` writes every figure, and
//! Fig. 3's composite holds the four laws' curves.

use jeffcott::reproduction::{claims, Verdict};
use jeffcott_cli::figures_cmd::{committed_report, reproduction_markdown};
use std::path::Path;
use std::process::Command;

fn workspace() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .parent()
        .unwrap()
}

#[test]
fn committed_reproduction_report_is_current() {
    let c = claims();
    let fresh = reproduction_markdown(&c);
    let committed = std::fs::read_to_string(committed_report(workspace())).unwrap_or_default();
    assert!(
        fresh == committed,
        "docs/REPRODUCTION.md is stale: run `jeffcott figures --quick --out DIR` and copy DIR/REPRODUCTION.md to docs/"
    );
    // Claims that must agree (the analytic ones) do.
    assert!(c.iter().filter(|cl| cl.must_agree).count() >= 4);
    for cl in c.iter().filter(|cl| cl.must_agree) {
        assert_eq!(cl.verdict, Verdict::Agrees, "{cl:?}");
    }
}

#[test]
fn quick_figures_write_every_file() {
    let out = std::env::temp_dir().join(format!("jeffcott-figures-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_jeffcott"))
        .args(["figures", "--quick", "--no-report", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let expect = [
        "fig2/friction/friction",
        "fig3/coulomb/map",
        "fig3/cubic-vm-0.5/map",
        "fig3/cubic-vm-0.25/map",
        "fig3/cubic-vm-0.1/map",
        "fig3/fig3",
        "fig4/backward-whirl/orbit",
        "fig4/free-whirl/orbit",
        "fig4/forward-whirl-departure/displacements",
        "fig4/basins/basins",
        "fig5/bartha/map",
        "fig6/a-zeta-t-0/map",
        "fig6/b-zeta-t-0.01/map",
        "fig8/zeta-t-0.01/map",
        "fig8/zeta-t-0.1/map",
        "fig7/a-zeta-t-0-mu-0.35/bifurcation",
        "fig7/b-zeta-t-0.01-mu-0.10/bifurcation",
        "fig9/backward-whirl/map",
        "fig9/curves/curves",
        "fig9/fig9",
        "fig10/stick-slip/phase",
        "fig10/stick-slip/v_rel",
        "fig10/pure-stick/phase",
        "fig10/pure-stick/v_rel",
    ];
    for stem in expect {
        for ext in ["png", "svg"] {
            let p = out.join(format!("{stem}.{ext}"));
            let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
            assert!(
                len > 5_000,
                "{} missing or trivial ({len} bytes)",
                p.display()
            );
        }
        let dir = out.join(stem).parent().unwrap().to_path_buf();
        let data = [
            "map.csv",
            "fig3_curves.csv",
            "fig9_curves.csv",
            "curves.csv",
            "friction.csv",
            "trajectory.csv",
            "bifurcation.csv",
            "cycle.csv",
            "basins.csv",
        ]
        .iter()
        .map(|f| dir.join(f))
        .find(|p| p.exists());
        let data = data.unwrap_or_else(|| panic!("no CSV beside {stem}"));
        assert!(
            std::fs::read_to_string(&data).unwrap().lines().count() > 10,
            "{}",
            data.display()
        );
    }
    let timing: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("figures.json")).unwrap()).unwrap();
    assert!(timing["wall_time_s"]["total"].as_f64().unwrap() > 0.0);
    // A figure that is not produced is a clear error.
    let o = Command::new(env!("CARGO_BIN_EXE_jeffcott"))
        .args(["figures", "--quick", "--only", "1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("figure 1 is not produced"));
}

#[test]
fn fig3_composite_holds_the_four_laws() {
    let out = std::env::temp_dir().join(format!("jeffcott-fig3-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_jeffcott"))
        .args(["figures", "--quick", "--only", "3", "--no-report", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let fig = out.join("fig3");
    let png = std::fs::read(fig.join("fig3.png")).unwrap();
    assert!(
        png.starts_with(b"\x89PNG") && png.len() > 50_000,
        "{} bytes",
        png.len()
    );

    // The CSV is the four runs' curves.csv, verbatim, each row led by its law.
    let csv = std::fs::read_to_string(fig.join("fig3_curves.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("law,curve,omega,mu_o"));
    let rows: Vec<&str> = lines.collect();
    let laws = ["coulomb", "cubic-vm-0.5", "cubic-vm-0.25", "cubic-vm-0.1"];
    let mut expected = Vec::new();
    for law in laws {
        let own = std::fs::read_to_string(fig.join(law).join("curves.csv")).unwrap();
        let own: Vec<String> = own.lines().skip(1).map(|l| format!("{law},{l}")).collect();
        assert!(own.len() > 100, "{law}: {} rows", own.len());
        for curve in ["fold", "fold-lower", "lift-off-stable-root"] {
            let lead = format!("{law},{curve},");
            assert!(rows.iter().any(|r| r.starts_with(&lead)), "no {lead} rows");
        }
        expected.extend(own);
    }
    assert_eq!(rows, expected);

    // Every law in the legend, the ordinates and parameters in the titles.
    let svg = std::fs::read_to_string(fig.join("fig3.svg")).unwrap();
    assert!(svg.len() > 20_000, "{} bytes", svg.len());
    for t in [
        "Coulomb: fold |A| = 1",
        "cubic, v_m = 0.5: fold |A| = 1",
        "cubic, v_m = 0.25: fold |A| = 1",
        "cubic, v_m = 0.1: fold |A| = 1",
        "cubic, v_m = 0.5: fold, ordinate μ_m",
        "cubic, v_m = 0.25: fold, ordinate μ_m",
        "cubic, v_m = 0.1: fold, ordinate μ_m",
        "all laws: F_n = 0, stable root (0.8337)",
        "ζ_b = 0.1, m_b = 0.5",
        "ordinate μ₀; dashed: the cubic folds against μ_m = μ₀/1.5",
        "Ω (drive speed, units of ω_b)",
    ] {
        assert!(svg.contains(t), "SVG lacks {t:?}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Rows in a checkpoint file (0 if missing).
fn lines(p: &Path) -> usize {
    std::fs::read_to_string(p).map_or(0, |s| s.lines().count())
}

/// `figures --resume` after a kill in the middle of Fig. 6's first map: the maps go on
/// from their checkpoints (cells already computed are not computed again) and end with the
/// same `map.csv` as an uninterrupted run; the other runs are redone. Without `--resume`
/// the started directory is refused.
#[test]
fn an_interrupted_figures_run_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let (full, cut) = (tmp.path().join("full"), tmp.path().join("cut"));
    let args = [
        "figures",
        "--quick",
        "--only",
        "4,6",
        "--no-report",
        "--out",
    ];
    let run = |out: &Path, extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_jeffcott"))
            .args(args)
            .arg(out)
            .args(extra)
            .env("RAYON_NUM_THREADS", "1")
            .output()
            .unwrap()
    };
    let o = run(&full, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Kill during Fig. 6a (one thread: about 15 ms per cell).
    let mut child = Command::new(env!("CARGO_BIN_EXE_jeffcott"))
        .args(args)
        .arg(&cut)
        .env("RAYON_NUM_THREADS", "1")
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let partial = cut.join("fig6/a-zeta-t-0/map.partial.csv");
    let t0 = std::time::Instant::now();
    while lines(&partial) < 12 {
        assert!(t0.elapsed().as_secs() < 120, "no progress");
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before the kill"
        );
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!cut.join("fig6/a-zeta-t-0/map.csv").exists());
    let o = run(&cut, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    let o = run(&cut, &["--resume"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for case in ["a-zeta-t-0", "b-zeta-t-0.01"] {
        let f = |d: &Path| std::fs::read(d.join("fig6").join(case).join("map.csv")).unwrap();
        assert_eq!(f(&cut), f(&full), "{case}");
    }
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(cut.join("fig6/a-zeta-t-0/map.json")).unwrap())
            .unwrap();
    let resumed = j["sweep"]["resumed_cells"].as_u64().unwrap_or(0);
    assert!(resumed >= 11, "{}", j["sweep"]);
    assert!(cut.join("fig4/backward-whirl/orbit.png").exists());
    let fj: serde_json::Value =
        serde_json::from_slice(&std::fs::read(cut.join("figures.json")).unwrap()).unwrap();
    assert_eq!(fj["resumed"], true);
}

/// `figures --force` and `--resume` over a finished run go through Fig. 10 (its `cycle`
/// runs had no `--force`: both failed there, after every other figure, and left the old
/// figures.json and report). `--force` replaces figures' own files (the report too, here
/// not written again: `--no-report`); `--resume` redoes the runs that are not sweeps with
/// `--force`.
#[test]
fn figures_force_and_resume_go_through_fig_10() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("figs");
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_jeffcott"))
            .args([
                "figures",
                "--quick",
                "--only",
                "2,4,10",
                "--no-report",
                "--out",
            ])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap()
    };
    let summary = || -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(out.join("figures.json")).unwrap()).unwrap()
    };
    let o = run(&[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::write(out.join("figures.json"), "stale").unwrap();
    std::fs::write(out.join("REPRODUCTION.md"), "stale").unwrap();
    let o = run(&[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--force") && err.contains("--resume"), "{err}");
    for (flag, resumed) in [("--force", false), ("--resume", true)] {
        let cycle = out.join("fig10/pure-stick/cycle.json");
        std::fs::write(out.join("figures.json"), "stale").unwrap();
        std::fs::remove_file(&cycle).unwrap();
        let o = run(&[flag]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{flag}: {err}");
        assert!(
            err.contains("jeffcott cycle --omega 7.98 --mu-o 0.05 --force --out"),
            "{flag}: {err}"
        );
        assert!(
            err.contains("jeffcott friction --force --out"),
            "{flag}: {err}"
        );
        assert!(cycle.exists(), "{flag}: Fig. 10 not redone");
        assert_eq!(summary()["resumed"], resumed, "{flag}");
        assert!(
            !out.join("REPRODUCTION.md").exists(),
            "{flag}: stale report kept"
        );
    }
}
