//! `jeffcott continue backward-whirl-curves`: Fig. 9's boundaries (`stick-onset`,
//! `lift-off`) as two-parameter curves in `(Omega, mu_o)`, each a defining system continued
//! by the pseudo-arclength engine (`jeffcott::continuation::backward::curves`); writes
//! `curves.csv` (`curve`, `omega`, `mu_o`, `how`: the defining condition of the point's
//! stretch, `SS` on the stick-onset curve, `stability` on the lift-off curve's fold stretch,
//! `grazing-sliding` below its `GS` point), `curves.json` and `curves.png`/`.svg`.

use crate::continue_cmd::{parse_range, CommonArgs};
use crate::grid_args::GridParamArgs;
use crate::output::{write_atomic, write_json};
use crate::params_args::{build_params, params_json, read_config, ParamConfig};
use crate::plot::{save_figure, Figure, Panel, Series};
use crate::sweep::check_out_dir;
use clap::Args;
use jeffcott::continuation::backward::curves::{
    backward_curves, BackwardCurves, BoundaryCurve, CurveBox,
};
use jeffcott::continuation::Settings;
use jeffcott::maps::backward_whirl::{omega_stick, BarthaMass};
use jeffcott::{Params, SignModel};
use std::path::Path;

/// Upper `Omega` of the box when `--omega` gives one number (Fig. 9's map goes to 10).
pub const OMEGA_MAX: f64 = 10.0;

/// Options of `jeffcott continue backward-whirl-curves`.
#[derive(Args, Clone, Debug)]
#[command(
    allow_negative_numbers = true,
    mut_arg("mu_o", |a| a
        .help("The mu_o range of the curves, A:B (each curve ends where it leaves it)")
        .value_name("A:B")
        .required(true)),
    mut_arg("omega", |a| a
        .help("The Omega range of the curves, A:B, or A (up to 10) [default 0.1:10, Fig. 9's map]")
        .value_name("A[:B]"))
)]
pub struct CurvesArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub params: GridParamArgs,
}

/// A checked job.
pub struct CurvesJob {
    /// Parameters (exact friction).
    pub params: Params,
    /// The box.
    pub bounds: CurveBox,
    /// Engine settings.
    pub settings: Settings,
}

fn parse_omega(text: Option<&str>) -> Result<(f64, f64), String> {
    let Some(t) = text else {
        return Ok((0.1, OMEGA_MAX));
    };
    let r = if t.contains(':') {
        parse_range("--omega", t)?
    } else {
        let v: f64 = t
            .trim()
            .parse()
            .map_err(|_| format!("invalid --omega '{t}': expected A:B or one number > 0"))?;
        (v, OMEGA_MAX)
    };
    let (lo, hi) = (r.0.min(r.1), r.0.max(r.1));
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Err(format!(
            "invalid --omega '{t}': need 0 < A < B (got {lo}..{hi})"
        ));
    }
    Ok((lo, hi))
}

/// Parse and validate (no files touched).
pub fn prepare(a: &CurvesArgs) -> Result<CurvesJob, String> {
    let text = a.params.mu_o.as_deref().unwrap_or_default();
    let r = parse_range("--mu-o", text)?;
    let mu = (r.0.min(r.1), r.0.max(r.1));
    if !(mu.0 > 0.0 && mu.1 > mu.0) {
        return Err(format!(
            "invalid --mu-o '{text}': expected A:B with 0 < A < B"
        ));
    }
    let omega = parse_omega(a.params.omega.as_deref())?;
    let cfg = match &a.common.config {
        Some(p) => read_config(p)?,
        None => ParamConfig::default(),
    };
    let params = build_params(&a.params.params, Some(&cfg))?;
    if params.friction.sign != SignModel::Exact {
        return Err("continue backward-whirl-curves needs exact friction (--friction-mode exact, the default)".into());
    }
    for m in [mu.0, mu.1] {
        jeffcott::maps::MapBase::new(params)
            .at(omega.0, m)
            .validate()
            .map_err(|e| format!("--mu-o/--omega: {e}"))?;
    }
    let mut settings = crate::continue_backward::backward_settings(&a.common, 300)?;
    // The curves' own defaults (`boundary_settings`): the arclength is dominated by gamma'.
    let own = jeffcott::continuation::backward::curves::boundary_settings();
    if a.common.ds.is_none() {
        settings.ds = own.ds;
    }
    if a.common.ds_max.is_none() {
        settings.ds_max = own.ds_max;
    }
    Ok(CurvesJob {
        params,
        bounds: CurveBox { omega, mu_o: mu },
        settings,
    })
}

/// Parse and validate without running.
pub fn check(a: &CurvesArgs) -> Result<(), String> {
    prepare(a).map(|_| ())
}

/// Run `jeffcott continue backward-whirl-curves`.
pub fn run(a: &CurvesArgs) -> Result<(), String> {
    let job = prepare(a)?;
    check_out_dir(&a.common.out, a.common.force)?;
    let c = backward_curves(&job.params, job.bounds, &job.settings);
    write_curves(&a.common.out, &c, &job)?;
    if !a.common.no_plots {
        plot_curves(&a.common.out, &c, &job)?;
    }
    for (k, why) in &c.failures {
        eprintln!("backward-whirl-curves: {}: {why}", k.name());
    }
    if c.curves.is_empty() {
        return Err("continue backward-whirl-curves: neither curve could be continued".into());
    }
    Ok(())
}

fn write_curves(dir: &Path, c: &BackwardCurves, job: &CurvesJob) -> Result<(), String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["curve", "omega", "mu_o", "how"])
        .map_err(|e| e.to_string())?;
    for p in c.points() {
        w.write_record([
            p.curve.name().to_string(),
            p.omega.to_string(),
            p.mu_o.to_string(),
            p.how.to_string(),
        ])
        .map_err(|e| e.to_string())?;
    }
    write_atomic(
        &dir.join("curves.csv"),
        &w.into_inner().map_err(|e| e.to_string())?,
    )?;
    let failures: Vec<_> = c
        .failures
        .iter()
        .map(|(k, why)| serde_json::json!({"curve": k.name(), "reason": why}))
        .collect();
    let json = serde_json::json!({
        "kind": "backward-whirl-curves",
        "model": "rigid",
        "friction": "exact",
        "box": c.bounds,
        "parameters": params_json(&job.params),
        "params_exact": job.params,
        "settings": job.settings,
        "curves": c.curves,
        "failures": failures,
    });
    write_json(&dir.join("curves.json"), &json)
}

/// The curves' series (lines, and their labelled points as markers), for `curves.png` and
/// Fig. 9 of `jeffcott figures`.
pub fn curve_series(c: &BackwardCurves) -> Vec<Series> {
    let mut out = Vec::new();
    for run in &c.curves {
        let color = match run.curve {
            BoundaryCurve::StickOnset => (0, 114, 178),
            BoundaryCurve::LiftOff => (213, 94, 0),
        };
        let how = match run.curve {
            BoundaryCurve::StickOnset => "max |μ_needed| = μ₀",
            BoundaryCurve::LiftOff => "fold |ρ| = 1; below GS: min v_rel = 0",
        };
        let (x, y): (Vec<f64>, Vec<f64>) = run.points.iter().map(|p| (p.omega, p.mu_o)).unzip();
        out.push(Series::line(format!("{} ({how})", run.curve.name()), x, y).color(color));
        let labelled: Vec<_> = run
            .points
            .iter()
            .filter(|p| !p.label.is_empty() && p.label != "start")
            .collect();
        for p in labelled {
            out.push(
                Series::points(
                    format!("{} {}", run.curve.name(), p.label),
                    vec![p.omega],
                    vec![p.mu_o],
                )
                .color(color),
            );
        }
    }
    one_legend_entry_per_text(&mut out);
    out
}

/// Keep only the first series of each legend text in the legend: a curve's two halves, and
/// both ends labelled `EP`, would otherwise list the same entry twice (an empty label keeps
/// a series out of the legend; the series themselves are all drawn).
fn one_legend_entry_per_text(series: &mut [Series]) {
    let mut seen: Vec<String> = Vec::new();
    for s in series.iter_mut().filter(|s| !s.label.is_empty()) {
        if seen.contains(&s.label) {
            s.label.clear();
        } else {
            seen.push(s.label.clone());
        }
    }
}

fn plot_curves(dir: &Path, c: &BackwardCurves, job: &CurvesJob) -> Result<(), String> {
    let mut panel = Panel::new(
        "Backward-whirl boundaries (rigid model, exact friction)",
        "Ω (non-dimensional)",
        "μ₀ (non-dimensional)",
    );
    panel.series = curve_series(c);
    let p = &job.params;
    let n = 60;
    let (x, y): (Vec<f64>, Vec<f64>) = (0..n)
        .map(|k| {
            let m = job.bounds.mu_o.0
                + (job.bounds.mu_o.1 - job.bounds.mu_o.0) * k as f64 / (n - 1) as f64;
            (
                omega_stick(p.zeta_b, p.r_over_delta, 0.9, BarthaMass::Rotor, m),
                m,
            )
        })
        .filter(|(w, _)| *w <= job.bounds.omega.1)
        .unzip();
    panel
        .series
        .push(Series::dashed("Eq. (28), rotor mass M", x, y).color((120, 120, 120)));
    let fig = Figure {
        title: format!(
            "Backward whirl in (Ω, μ₀): stick-onset and lift-off curves (ζ_t = {})",
            p.zeta_t
        ),
        panels: vec![panel],
        layout: (1, 1),
        size: (1000, 800),
    };
    save_figure(&fig, &dir.join("curves"))
        .map(|_| ())
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_repeated_legend_text_is_listed_once() {
        let pt = |l: &str| Series::points(l, vec![1.0], vec![0.1]);
        let mut s = vec![
            pt("stick-onset EP"),
            pt("lift-off GS"),
            pt("stick-onset EP"),
            pt(""),
        ];
        one_legend_entry_per_text(&mut s);
        let labels: Vec<&str> = s.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(labels, ["stick-onset EP", "lift-off GS", "", ""]);
        assert_eq!(s.len(), 4, "every series is still drawn");
    }
}
