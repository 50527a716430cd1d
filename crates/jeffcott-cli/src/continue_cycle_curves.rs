//! `jeffcott continue grazing-curve | pd-curve | ns-curve | lpc-curve`: curves of cycle bifurcations of the rigid
//! model in `(Omega, mu_o)` (`jeffcott::continuation::codim2::cycles`), through the special
//! point of the Hopf-born cycle branch nearest `--from OMEGA,MU_O`, inside `--omega A:B` x
//! `--mu-o A:B`; writes `curve.csv`, `curve.json`, `curve.png`/`.svg`.

use crate::continue_cmd::{prepare_curve, CurveArgs, CurveJob};
use crate::output::{write_atomic, write_json};
use crate::params_args::params_json;
use crate::plot::{save_figure, Figure, Panel, Series};
use crate::simulate_cmd::ModelArg;
use crate::sweep::check_out_dir;
use jeffcott::continuation::codim2::cycles::{run_cycle_curve, CycleCurve, CycleCurveKind};
use std::path::Path;

fn name(k: CycleCurveKind) -> &'static str {
    match k {
        CycleCurveKind::Grazing => "grazing-curve",
        CycleCurveKind::PeriodDoubling => "pd-curve",
        CycleCurveKind::NeimarkSacker => "ns-curve",
        CycleCurveKind::Fold => "lpc-curve",
    }
}

/// Parse and validate: the curve options of `hopf-curve`, the rigid model only; the engine
/// settings of `continue cycles` (`--ds` 0.02, `--ds-max` 0.1, `--max-points` 400 unless
/// given; Newton tolerances 1e-9, the orbit integration's error being about 1e-10).
pub(crate) fn prepare(a: &CurveArgs) -> Result<CurveJob, String> {
    if a.model == Some(ModelArg::Full) {
        return Err(
            "invalid --model full: cycle curves are computed for the rigid model only".into(),
        );
    }
    let mut job = prepare_curve(a)?;
    if job.from.1 <= 0.0 {
        return Err(format!(
            "invalid --from {},{}: mu_o must be positive",
            job.from.0, job.from.1
        ));
    }
    let s = &mut job.settings;
    if a.common.ds.is_none() {
        s.ds = 0.02;
    }
    if a.common.ds_max.is_none() {
        s.ds_max = 0.1;
    }
    if a.common.max_points.is_none() {
        s.max_points = 400;
    }
    s.newton_tol = s.newton_tol.max(1e-9);
    s.step_tol = s.step_tol.max(1e-9);
    Ok(job)
}

/// Run `jeffcott continue grazing-curve | pd-curve | ns-curve | lpc-curve`.
pub fn run(a: &CurveArgs, kind: CycleCurveKind) -> Result<(), String> {
    let job = prepare(a)?;
    check_out_dir(&a.common.out, a.common.force)?;
    let c = run_cycle_curve(job.params, kind, job.from, job.bounds, &job.settings)
        .map_err(|e| format!("continue {}: {e}", name(kind)))?;
    write_curve(&a.common.out, &c, &job)?;
    if !a.common.no_plots {
        plot_curve(&a.common.out, &c, &job)?;
    }
    println!(
        "{} start omega = {:.8}, mu_o = {:.8}; {} points",
        kind.label(),
        c.start.0,
        c.start.1,
        c.points.len()
    );
    for s in &c.specials {
        println!(
            "{:<4} omega = {:.8}, mu_o = {:.8}",
            s.label, s.omega, s.mu_o
        );
    }
    for k in &c.kinks {
        let q = &c.points[k.index];
        println!(
            "kink after omega = {:.8}, mu_o = {:.8}: mode switches per period {} -> {}, jumped by {} {:e}",
            q.omega, q.mu_o, k.switches.0, k.switches.1, k.stepped, k.step
        );
    }
    if c.closed {
        println!("the curve closed");
    } else {
        for (q, why) in [c.points.first(), c.points.last()].iter().zip(&c.ends) {
            if let Some(q) = q {
                println!(
                    "{:<3} omega = {:.8}, mu_o = {:.8}: {why}",
                    q.label, q.omega, q.mu_o
                );
            }
        }
    }
    Ok(())
}

fn write_curve(dir: &Path, c: &CycleCurve, job: &CurveJob) -> Result<(), String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let e = |e: csv::Error| e.to_string();
    w.write_record(["pt", "omega", "mu_o", "type", "period", "condition"])
        .map_err(e)?;
    for (i, q) in c.points.iter().enumerate() {
        w.write_record([
            i.to_string(),
            format!("{:e}", q.omega),
            format!("{:e}", q.mu_o),
            q.label.clone(),
            format!("{:e}", q.u[4]),
            format!("{:e}", q.condition),
        ])
        .map_err(e)?;
    }
    write_atomic(
        &dir.join("curve.csv"),
        &w.into_inner().map_err(|e| e.to_string())?,
    )?;
    let json = serde_json::json!({
        "kind": name(c.kind),
        "model": "rigid",
        "condition": match c.kind {
            CycleCurveKind::Grazing => "min over the orbit of F_n",
            CycleCurveKind::PeriodDoubling => "det(M + I)",
            CycleCurveKind::NeimarkSacker => "det(C2(M) - I), C2 the second compound",
            CycleCurveKind::Fold => "sum of the principal 3-minors of M - I",
        },
        "from": [job.from.0, job.from.1],
        "start": [c.start.0, c.start.1],
        "box": {"omega": [c.bounds.omega.0, c.bounds.omega.1], "mu_o": [c.bounds.mu_o.0, c.bounds.mu_o.1]},
        "parameters": params_json(&job.params),
        "settings": c.settings,
        "closed": c.closed,
        "ends": c.ends,
        "kinks": c.kinks,
        "special_points": c.specials,
        "points": c.points,
    });
    write_json(&dir.join("curve.json"), &json)
}

fn plot_curve(dir: &Path, c: &CycleCurve, job: &CurveJob) -> Result<(), String> {
    let what = match c.kind {
        CycleCurveKind::Grazing => "Grazing curve",
        CycleCurveKind::PeriodDoubling => "Period-doubling curve",
        CycleCurveKind::NeimarkSacker => "Neimark-Sacker curve",
        CycleCurveKind::Fold => "Fold-of-cycles curve",
    };
    let p = &job.params;
    let mut panel = Panel::new(
        format!("ζ_t = {}, ζ_b = {}, r = {:.4}", p.zeta_t, p.zeta_b, p.r),
        "Ω (non-dimensional)",
        "μ₀ (non-dimensional)",
    );
    panel.series.push(
        Series::line(
            what,
            c.points.iter().map(|q| q.omega).collect(),
            c.points.iter().map(|q| q.mu_o).collect(),
        )
        .color((31, 119, 180)),
    );
    panel.series.push(
        Series::points(
            format!("start ({:.4}, {:.4})", c.start.0, c.start.1),
            vec![c.start.0],
            vec![c.start.1],
        )
        .color((148, 103, 189)),
    );
    let ends: Vec<_> = c.points.iter().filter(|q| q.label == "EP").collect();
    if !ends.is_empty() {
        panel.series.push(
            Series::points(
                "EP",
                ends.iter().map(|q| q.omega).collect(),
                ends.iter().map(|q| q.mu_o).collect(),
            )
            .color((90, 90, 90)),
        );
    }
    let sp: Vec<(String, f64, f64, String)> = c
        .specials
        .iter()
        .map(|s| {
            let at = format!("({:.3}, {:.3})", s.omega + 0.0, s.mu_o + 0.0);
            (s.label.clone(), s.omega, s.mu_o, at)
        })
        .collect();
    panel
        .series
        .extend(crate::continue_cmd::special_series(&sp, true));
    panel.x_range = Some(c.bounds.omega);
    panel.y_range = Some(c.bounds.mu_o);
    let fig = Figure {
        title: format!(
            "{what} of the rigid model's cycles, from Ω = {}, μ₀ = {}",
            job.from.0, job.from.1
        ),
        panels: vec![panel],
        layout: (1, 1),
        size: (1200, 850),
    };
    save_figure(&fig, &dir.join("curve"))
        .map(|_| ())
        .map_err(|e| e.to_string())
}
