//! `jeffcott figures`: the committed report is current, and `--quick` writes every figure.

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
        "fig4/backward-whirl/orbit",
        "fig4/free-whirl/orbit",
        "fig4/forward-whirl-departure/displacements",
        "fig5/bartha/map",
        "fig6/a-zeta-t-0/map",
        "fig6/b-zeta-t-0.01/map",
        "fig8/zeta-t-0.01/map",
        "fig8/zeta-t-0.1/map",
        "fig7/a-zeta-t-0-mu-0.35/bifurcation",
        "fig7/b-zeta-t-0.01-mu-0.10/bifurcation",
        "fig9/backward-whirl/map",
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
            "friction.csv",
            "trajectory.csv",
            "bifurcation.csv",
            "cycle.csv",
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
