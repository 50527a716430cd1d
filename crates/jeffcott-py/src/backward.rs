//! The backward whirl continued (`jeffcott continue backward-whirl`,
//! `jeffcott continue backward-whirl-curves`): keywords to the library's call
//! ([`jeffcott::continuation::backward`]), its typed rows back as JSON.

use crate::convert::{self, param_options, value_error};
use jeffcott::continuation::backward::branch::{backward_rows, continue_backward};
use jeffcott::continuation::backward::cascade::{backward_cascade, check_options};
use jeffcott::continuation::backward::curves::{backward_curves, boundary_settings, CurveBox};
use jeffcott::continuation::backward::doubling::{
    continue_backward_at_pd, parse_at, BranchFile, PdPoint,
};
use jeffcott::continuation::equilibria::EqParam;
use jeffcott::continuation::periodic::CycleParam;
use jeffcott::maps::MapBase;
use jeffcott::options::ContinuationOptions;
use jeffcott::records::ParamsRecord;
use jeffcott::SignModel;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn json<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// The backward-whirl branches' and curves' engine settings: `ds`, `ds_max`,
/// `max_points` as given, else 0.02, 0.1 and `max_points` (the command line's 400 for a
/// branch, 300 for the curves' slices); Newton tolerances 1e-9 (the library's
/// [`ContinuationOptions::cycle_settings`], as the command line's `backward_settings`).
fn settings(
    ds: Option<f64>,
    ds_max: Option<f64>,
    max_points: Option<usize>,
    default_points: usize,
) -> PyResult<jeffcott::continuation::Settings> {
    ContinuationOptions {
        ds,
        ds_max,
        max_points: Some(max_points.unwrap_or(default_points)),
    }
    .cycle_settings()
    .map_err(value_error)
}

/// Exact friction, and valid parameters at both ends of `range` (the command line's
/// checks of `continue backward-whirl`).
fn check_branch_params(p: &jeffcott::Params, param: CycleParam, range: (f64, f64)) -> PyResult<()> {
    if p.friction.sign != SignModel::Exact {
        return Err(value_error(
            "continue backward-whirl needs exact friction (--friction-mode exact, the default): \
             the cycles' stick and slip segments are the modes of the set-valued law",
        ));
    }
    for v in [range.0, range.1] {
        let (w, m) = match param {
            CycleParam::Omega => (v, p.mu_o()),
            CycleParam::MuO => (p.omega, v),
        };
        MapBase::new(*p)
            .at(w, m)
            .validate()
            .map_err(|e| value_error(format!("--range: {e}")))?;
    }
    Ok(())
}

/// The backward whirl's period-doubling cascade along `param` over `range` (`jeffcott
/// continue backward-whirl-cascade`): branches.csv's rows (`rows`), the stable
/// `segments`, the `coexistence` intervals (and `coexistence_rows`, coexistence.csv's),
/// the `branches` of cascade.json and its `failures`, as JSON.
#[pyfunction]
#[pyo3(signature = (*, range, param="omega", depth=3, max_branches=16, ds=None,
    ds_max=None, max_points=None, **params))]
#[allow(clippy::too_many_arguments)]
fn continue_backward_whirl_cascade<'py>(
    py: Python<'py>,
    range: (f64, f64),
    param: &str,
    depth: usize,
    max_branches: usize,
    ds: Option<f64>,
    ds_max: Option<f64>,
    max_points: Option<usize>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<String> {
    let range = crate::check_range("--range", range)?;
    check_options(depth, max_branches).map_err(value_error)?;
    let p = param_options("continue_backward_whirl_cascade", params)?
        .build()
        .map_err(value_error)?;
    let param = match convert::eq_param(param)? {
        EqParam::Omega => CycleParam::Omega,
        EqParam::MuO => CycleParam::MuO,
    };
    check_branch_params(&p, param, range)?;
    let set = settings(ds, ds_max, max_points, 400)?;
    let c = py
        .detach(|| backward_cascade(&p, param, range, depth, &set, max_branches))
        .map_err(|e| PyRuntimeError::new_err(format!("continue backward-whirl-cascade: {e}")))?;
    json(&serde_json::json!({
        "kind": "backward-whirl-cascade", "param": param.name(), "range": [range.0, range.1],
        "depth": depth, "max_branches": max_branches, "parameters": ParamsRecord::from(&p),
        "params_exact": p, "settings": set, "rows": c.rows(), "branches": c.summaries(),
        "segments": c.segments, "coexistence": c.coexistence,
        "coexistence_rows": c.coexistence_rows(), "failures": c.failures,
    }))
}

/// The period doubling `at` (`PD` or `PD:N`) of the backward-whirl branch whose
/// branch.json text is `text` (named `name` in messages), checked against `range`.
fn switch_point(
    text: Option<&str>,
    name: &str,
    at: Option<&str>,
    range: (f64, f64),
) -> PyResult<Option<PdPoint>> {
    let (text, at) = match (text, at) {
        (Some(t), Some(a)) => (t, a),
        (Some(_), None) => return Err(value_error("--from-branch needs --at (PD or PD:N)")),
        (None, Some(_)) => return Err(value_error("--at applies to --from-branch only")),
        (None, None) => return Ok(None),
    };
    let n = parse_at(at).map_err(value_error)?;
    let file: BranchFile = serde_json::from_str(text).map_err(|e| {
        value_error(format!(
            "--from-branch: {name} is not a backward-whirl branch.json: {e}"
        ))
    })?;
    let pd = file.pd_point(n, name).map_err(value_error)?;
    pd.check_range(range).map_err(value_error)?;
    Ok(Some(pd))
}

/// The backward-whirl cycle of the rigid model with exact friction continued in `param`
/// over `range` (from A towards B), or the doubled cycle at a period doubling of an earlier
/// branch (`from_branch`: the text of its branch.json, named `branch_name`; `at`: `PD` or
/// `PD:N`; its parameters and `param`): branch.csv's rows and branch.json's content as JSON.
#[pyfunction]
#[pyo3(signature = (*, range, from_branch=None, branch_name="the branch", at=None,
    param="omega", ds=None, ds_max=None, max_points=None, **params))]
#[allow(clippy::too_many_arguments)]
fn continue_backward_whirl<'py>(
    py: Python<'py>,
    range: (f64, f64),
    from_branch: Option<&str>,
    branch_name: &str,
    at: Option<&str>,
    param: &str,
    ds: Option<f64>,
    ds_max: Option<f64>,
    max_points: Option<usize>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<String> {
    let range = crate::check_range("--range", range)?;
    let switch = switch_point(from_branch, branch_name, at, range)?;
    if let (Some(_), Some(d)) = (&switch, params.filter(|d| !d.is_empty())) {
        let keys: Vec<String> = d.keys().iter().map(|k| k.to_string()).collect();
        return Err(value_error(format!(
            "from_branch takes the branch's parameters: do not give {}",
            keys.join(", ")
        )));
    }
    let p = match &switch {
        Some(pd) => pd.base,
        None => param_options("continue_backward_whirl", params)?
            .build()
            .map_err(value_error)?,
    };
    let param = match (&switch, convert::eq_param(param)?) {
        (Some(pd), _) => pd.param,
        (None, EqParam::Omega) => CycleParam::Omega,
        (None, EqParam::MuO) => CycleParam::MuO,
    };
    check_branch_params(&p, param, range)?;
    let set = settings(ds, ds_max, max_points, 400)?;
    let b = py
        .detach(|| match &switch {
            Some(pd) => continue_backward_at_pd(pd, range, &set, 40),
            None => continue_backward(&p, param, range.0, range.1, &set, 40),
        })
        .map_err(|e| PyRuntimeError::new_err(format!("continue backward-whirl: {e}")))?;
    let rows = backward_rows(&b);
    let specials: Vec<serde_json::Value> = rows
        .iter()
        .filter(|r| !r.kind.is_empty())
        .map(|r| {
            let q = &b.points[r.pt];
            serde_json::json!({
                "type": r.kind, "pt": r.pt, "omega": r.omega, "mu_o": r.mu_o,
                "motion": r.motion, "period": r.period, "stick_fraction": r.stick_fraction,
                "f_n_min": r.f_n_min, "multipliers": q.info.floquet.nontrivial(),
                "modes": q.info.modes, "p": q.p, "u": q.u, "stick_start": q.stick_start,
            })
        })
        .collect();
    let switched_at = switch.as_ref().map(|pd| {
        serde_json::json!({
            "at": at, "p": pd.p, "turns": pd.turns, "period": pd.u[4],
        })
    });
    json(&serde_json::json!({
        "kind": "backward-whirl", "rows": rows, "param": param.name(),
        "range": [range.0, range.1], "parameters": ParamsRecord::from(&p),
        "params_exact": p, "settings": set, "switched_at": switched_at, "turns": b.turns,
        "end": b.end, "pieces": b.pieces, "sequence_changes": b.sequence_changes,
        "points": b.points.len(), "special_points": specials,
    }))
}

/// Fig. 9's boundaries (stick-onset, lift-off) continued in two parameters over the box
/// `omega` x `mu_o` (the command line's `--omega A:B`, `--mu-o A:B`): curves.json's content
/// as JSON (`box`, `parameters`, `settings`, `curves` with their points, `failures`).
#[pyfunction]
#[pyo3(signature = (*, mu_o, omega=(0.1, 10.0), ds=None, ds_max=None, max_points=None,
    **params))]
fn continue_backward_whirl_curves<'py>(
    py: Python<'py>,
    mu_o: (f64, f64),
    omega: (f64, f64),
    ds: Option<f64>,
    ds_max: Option<f64>,
    max_points: Option<usize>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<String> {
    let mu = (mu_o.0.min(mu_o.1), mu_o.0.max(mu_o.1));
    if !(mu.0 > 0.0 && mu.1 > mu.0 && mu.1.is_finite()) {
        return Err(value_error(format!(
            "invalid --mu-o '{}:{}': expected A:B with 0 < A < B",
            mu_o.0, mu_o.1
        )));
    }
    let w = (omega.0.min(omega.1), omega.0.max(omega.1));
    if !(w.0 > 0.0 && w.1 > w.0 && w.1.is_finite()) {
        return Err(value_error(format!(
            "invalid --omega '{}:{}': need 0 < A < B (got {}..{})",
            omega.0, omega.1, w.0, w.1
        )));
    }
    let p = param_options("continue_backward_whirl_curves", params)?
        .build()
        .map_err(value_error)?;
    if p.friction.sign != SignModel::Exact {
        return Err(value_error(
            "continue backward-whirl-curves needs exact friction (--friction-mode exact, the default)",
        ));
    }
    for m in [mu.0, mu.1] {
        MapBase::new(p)
            .at(w.0, m)
            .validate()
            .map_err(|e| value_error(format!("--mu-o/--omega: {e}")))?;
    }
    // The command line's settings: ds and ds_max default to the curves' own.
    let mut set = settings(ds, ds_max, max_points, 300)?;
    let own = boundary_settings();
    if ds.is_none() {
        set.ds = own.ds;
    }
    if ds_max.is_none() {
        set.ds_max = own.ds_max;
    }
    let bounds = CurveBox { omega: w, mu_o: mu };
    let c = py.detach(|| backward_curves(&p, bounds, &set));
    if c.curves.is_empty() {
        return Err(PyRuntimeError::new_err(
            "continue backward-whirl-curves: neither curve could be continued",
        ));
    }
    let failures: Vec<_> = c
        .failures
        .iter()
        .map(|(k, why)| serde_json::json!({"curve": k.name(), "reason": why}))
        .collect();
    json(&serde_json::json!({
        "box": c.bounds, "parameters": ParamsRecord::from(&p), "settings": set,
        "curves": c.curves, "failures": failures,
    }))
}

/// Register the bindings.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(continue_backward_whirl, m)?)?;
    m.add_function(wrap_pyfunction!(continue_backward_whirl_cascade, m)?)?;
    m.add_function(wrap_pyfunction!(continue_backward_whirl_curves, m)?)?;
    Ok(())
}
