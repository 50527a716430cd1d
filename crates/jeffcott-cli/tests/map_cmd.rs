//! `jeffcott map` and `jeffcott friction` end to end: documented columns, thread-count
//! invariance, bad ranges rejected with a message naming the option.

use jeffcott_cli::map_rows::{BACKWARD_COLUMNS, SYNC_COLUMNS, TORSION_COLUMNS};
use std::process::Command;

fn run(args: &[&str], threads: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_jeffcott"))
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .expect("run jeffcott")
}

fn header(path: &std::path::Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .next()
        .unwrap()
        .split(',')
        .map(String::from)
        .collect()
}

#[test]
fn map_csv_has_the_documented_columns_and_is_thread_count_invariant() {
    let dir = tempfile::tempdir().unwrap();
    for (kind, cols, extra) in [
        ("forward-whirl", SYNC_COLUMNS, vec![]),
        (
            "forward-whirl-torsion",
            TORSION_COLUMNS,
            vec!["--zeta-t", "0"],
        ),
        ("backward-whirl-bound", BACKWARD_COLUMNS, vec![]),
    ] {
        let mut outs = Vec::new();
        for threads in ["1", "2"] {
            let out = dir.path().join(format!("{kind}-{threads}"));
            let o = out.to_str().unwrap();
            let mut args = vec![
                "map", kind, "--omega", "0.8:3:12", "--mu-o", "0:0.8:9", "--out", o,
            ];
            args.extend(&extra);
            if threads == "2" {
                args.push("--no-plots");
            }
            let r = run(&args, threads);
            assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
            assert_eq!(header(&out.join("map.csv")), cols);
            assert_eq!(header(&out.join("curves.csv")), ["curve", "omega", "mu_o"]);
            let json: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(out.join("map.json")).unwrap())
                    .unwrap();
            let total: u64 = json["counts"]
                .as_object()
                .unwrap()
                .values()
                .map(|v| v.as_u64().unwrap())
                .sum();
            assert_eq!(total, 12 * 9);
            outs.push(std::fs::read(out.join("map.csv")).unwrap());
            if threads == "1" {
                assert!(out.join("map.png").exists() && out.join("map.svg").exists());
            }
        }
        assert_eq!(
            outs[0], outs[1],
            "{kind}: CSV differs between 1 and 2 threads"
        );
        let rows = String::from_utf8(outs[0].clone()).unwrap().lines().count();
        assert_eq!(rows, 1 + 12 * 9);
    }
}

#[test]
fn bad_ranges_are_rejected_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().to_str().unwrap();
    for (opt, val, want) in [
        ("--omega", "2:1:5", "invalid --omega: A must not exceed B"),
        ("--mu-o", "0:1:0", "invalid --mu-o: N must be at least 1"),
        (
            "--mu-o",
            "0:one:3",
            "invalid --mu-o: B = 'one' is not a number",
        ),
        ("--omega", "1:2", "invalid --omega: expected A:B:N"),
    ] {
        let r = run(&["map", "forward-whirl", opt, val, "--out", o], "1");
        assert!(!r.status.success());
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(err.contains(want), "{opt} {val}: {err}");
    }
    // A single value A:A:1 is fine.
    let r = run(
        &[
            "map",
            "forward-whirl",
            "--omega",
            "2:2:1",
            "--mu-o",
            "0.3:0.3:1",
            "--out",
            o,
            "--no-plots",
        ],
        "1",
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
}

/// `A:B:N:log`: the map's cells at equal ratios (here the closed form `0.1 * 10^(k/2)`,
/// computed independently of the grid code), recorded as such in `map.json` (a linear
/// axis without the key, as before it existed, so that earlier checkpoints resume); the
/// options whose values must be equally spaced refuse it by name with exit status 2.
#[test]
fn log_grids_give_equal_ratios_and_are_refused_where_steps_must_be_equal() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("log");
    let o = out.to_str().unwrap();
    let r = run(
        &[
            "map",
            "forward-whirl",
            "--omega",
            "0.1:10:5:log",
            "--mu-o",
            "0:0.2:2",
            "--out",
            o,
        ],
        "2",
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string(out.join("map.csv")).unwrap();
    let omega: Vec<f64> = text
        .lines()
        .skip(1)
        .take(5)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    for (k, w) in omega.iter().enumerate() {
        let want = 0.1 * 10f64.powf(k as f64 / 2.0);
        assert!(
            (w / want - 1.0).abs() < 1e-15,
            "node {k}: {w} against {want}"
        );
    }
    assert_eq!((omega[0], omega[2], omega[4]), (0.1, 1.0, 10.0));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("map.json")).unwrap()).unwrap();
    assert_eq!(json["grid"]["omega"]["spacing"], "log");
    assert!(
        json["grid"]["mu_o"].get("spacing").is_none(),
        "{}",
        json["grid"]
    );
    assert!(out.join("map.png").exists() && out.join("map.svg").exists());
    let e = dir.path().join("e");
    let e = e.to_str().unwrap();
    for args in [
        vec!["map", "forward-whirl", "--omega", "0:4:5:log", "--out", e],
        vec!["map", "forward-whirl", "--omega", "0.5:4:5:lg", "--out", e],
        vec![
            "bifurcation",
            "--param",
            "omega",
            "--range",
            "1:3:5:log",
            "--out",
            e,
        ],
        vec!["friction", "--v", "0.1:1:5:log", "--out", e],
        vec![
            "basins",
            "--plane",
            "x,dy",
            "--x",
            "0.1:1:5:log",
            "--out",
            e,
        ],
    ] {
        let r = run(&args, "1");
        assert_eq!(r.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&r.stderr);
        let want = match args[0] {
            "map" if args[3].starts_with('0') && args[3].ends_with("log") => {
                "invalid --omega: log spacing needs A > 0, got A = 0"
            }
            "map" => "invalid --omega: the fourth field must be 'log'",
            "bifurcation" => "invalid --range: log spacing (A:B:N:log) is for the axes of `jeffcott map`; --range takes A:B:N",
            "friction" => "invalid --v: log spacing (A:B:N:log) is for the axes of `jeffcott map`; --v takes A:B:N",
            _ => "log spacing (A:B:N:log) is for the axes of `jeffcott map`; a plane axis of basins takes A:B:N",
        };
        assert!(err.contains(want), "{args:?}: {err}");
    }
}

#[test]
fn friction_writes_both_laws_of_fig_2() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().to_str().unwrap();
    let r = run(&["friction", "--out", o], "1");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let p = dir.path().join("friction.csv");
    assert_eq!(header(&p), ["v", "coulomb", "cubic"]);
    // The cubic minimum mu_m = 0.05 at v = v_m = 0.1 (Fig. 2's parameters).
    let text = std::fs::read_to_string(&p).unwrap();
    let row: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap())
                .collect::<Vec<f64>>()
        })
        .find(|r| (r[0] - 0.1).abs() < 1e-12)
        .unwrap();
    // Coulomb: mu_o itself; cubic: mu(v_m) = mu_m in closed form (Eq. 19), both to the
    // round-off of the evaluation and the file's decimal round trip.
    assert!(
        (row[1] - 0.1).abs() < 1e-15 && (row[2] - 0.05).abs() < 1e-12,
        "{row:?}"
    );
    assert!(dir.path().join("friction.png").exists());
    // A second run into the same directory needs --force (the one out-directory rule).
    let again = ["friction", "--friction", "coulomb", "--out", o];
    assert_eq!(run(&again, "1").status.code(), Some(2));
    let r = run(&[&again[..], &["--force"]].concat(), "1");
    assert!(r.status.success());
    assert_eq!(header(&p), ["v", "coulomb"]);
}

/// A row of Fig. 6(b) between the supercritical Hopf point (2.0653) and the first period
/// doubling (2.2087) of its cycle, without plots or the compliant stator.
const FIG_6B_ROW: [&str; 10] = [
    "map",
    "forward-whirl-torsion",
    "--zeta-t",
    "0.01",
    "--omega",
    "2:2.2:5",
    "--mu-o",
    "0.1:0.1:1",
    "--no-plots",
    "--no-compliant",
];

/// `--lc-method`: on a row of Fig. 6(b) between the supercritical Hopf point (2.0653) and
/// the first period doubling (2.2087) of its cycle, `continuation` decides the Hopf cells
/// without a transient (`lc_status` `continued`; the Hopf point is bracketed by the stable
/// cells 2 and 2.05) and gives the regions `simulate` gives;
/// a bad value is an error naming the option, exit 2.
#[test]
fn lc_method_continuation_matches_simulate_on_a_row() {
    let dir = tempfile::tempdir().unwrap();
    let mut regions = Vec::new();
    for method in ["continuation", "simulate"] {
        let out = dir.path().join(method);
        let args = [
            &FIG_6B_ROW[..],
            &["--lc-method", method, "--out", out.to_str().unwrap()],
        ];
        let o = run(&args.concat(), "2");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read_to_string(out.join("map.csv")).unwrap();
        let cols = header(&out.join("map.csv"));
        let (ri, si) = (
            cols.iter().position(|c| c == "region").unwrap(),
            cols.iter().position(|c| c == "lc_status").unwrap(),
        );
        let rows: Vec<Vec<String>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(String::from).collect())
            .collect();
        if method == "continuation" {
            let hopf = rows.iter().filter(|r| r[ri].starts_with("hopf"));
            assert!(
                hopf.clone().count() == 3 && hopf.into_iter().all(|r| r[si] == "continued"),
                "{text}"
            );
        }
        regions.push(rows.iter().map(|r| r[ri].clone()).collect::<Vec<_>>());
    }
    assert_eq!(regions[0], regions[1]);
    assert_eq!(
        regions[0],
        ["stable", "stable", "hopf-cycle", "hopf-cycle", "hopf-cycle"]
    );
    let out = dir.path().join("bad");
    let o = run(
        &[
            "map",
            "forward-whirl-torsion",
            "--lc-method",
            "transient",
            "--out",
            out.to_str().unwrap(),
        ],
        "1",
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--lc-method"));
}

/// `--lc-literal-start`: the same row simulated with the growth integrated from the
/// perturbed equilibrium gives the same regions as the default closed-form growth, and
/// `map.json` records which (`limit_cycle.settings.manifold_start`).
#[test]
fn lc_literal_start_is_recorded_and_decides_the_row_alike() {
    let dir = tempfile::tempdir().unwrap();
    let mut regions = Vec::new();
    for (name, extra) in [("closed", None), ("literal", Some("--lc-literal-start"))] {
        let out = dir.path().join(name);
        let mut args = FIG_6B_ROW.to_vec();
        args.extend(["--lc-method", "simulate", "--out", out.to_str().unwrap()]);
        args.extend(extra);
        let o = run(&args, "2");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("map.json")).unwrap()).unwrap();
        let manifold = &json["limit_cycle"]["settings"]["manifold_start"];
        assert_eq!(manifold.as_bool(), Some(extra.is_none()), "{json}");
        let cols = header(&out.join("map.csv"));
        let ri = cols.iter().position(|c| c == "region").unwrap();
        let text = std::fs::read_to_string(out.join("map.csv")).unwrap();
        regions.push(
            text.lines()
                .skip(1)
                .map(|l| l.split(',').nth(ri).unwrap().to_string())
                .collect::<Vec<_>>(),
        );
    }
    assert_eq!(regions[0], regions[1]);
    assert_eq!(
        regions[0],
        ["stable", "stable", "hopf-cycle", "hopf-cycle", "hopf-cycle"]
    );
}
