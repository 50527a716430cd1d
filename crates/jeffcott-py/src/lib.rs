//! `jeffcott._jeffcott`: the native half of the Python package. Thin by design: it turns
//! keywords into the library's options (`jeffcott::options`, the validation the command
//! line uses), calls the library with the GIL released, and hands the typed results back
//! as numpy arrays and JSON text. No engine code lives here; the result classes and the
//! pictures are the pure-Python layer (`python/jeffcott/__init__.py`).

mod backward;
mod basins;
mod convert;
mod interrupt;
mod maps;

use convert::{arrays, param_options, pick, value_error};
use jeffcott::continuation::codim2::cycles::{run_cycle_curve, CycleCurveKind};
use jeffcott::continuation::codim2::{run_curve, CurveKind};
use jeffcott::continuation::equilibria::{equilibrium_branch, EqModel, EqParam};
use jeffcott::continuation::periodic::branch::{
    continue_cycles_to_hopf as cycles_branch, cycle_rows, cycle_specials, start_at_hopf,
    start_at_pd,
};
use jeffcott::continuation::periodic::full::{
    full_branch_from_hopf, full_branch_from_pd, FullCycles,
};
use jeffcott::continuation::periodic::hopf::nearest_hopf;
use jeffcott::continuation::periodic::{CycleParam, OrbitOptions, RigidCycles};
use jeffcott::maps::MapBase;
use jeffcott::options::{check_at, curve_box, ContinuationOptions, SimulateOptions, SteadyOptions};
use jeffcott::records::{
    backward_cycle_at, cycle_columns, cycle_failure, trajectory_columns, CycleSummary,
    SimulationSummary,
};
use jeffcott::simulate::simulate as run_simulation;
use jeffcott::{ModelKind, SignModel};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::time::Instant;

fn json<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// One simulation (`jeffcott simulate`): `(columns, summary_json)`, the columns named as
/// trajectory.csv's.
#[pyfunction]
#[pyo3(signature = (*, model=None, state=None, t_end=None, transient=None, dt=None,
    rtol=None, atol=None, method=None, stick_tol=None, taylor_order=None, **params))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    model: Option<&str>,
    state: Option<Vec<f64>>,
    t_end: Option<f64>,
    transient: Option<f64>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: Option<&str>,
    stick_tol: Option<f64>,
    taylor_order: Option<i64>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    let opts = SimulateOptions {
        model: pick(model, "model", convert::model)?,
        state,
        t_end,
        transient,
        dt,
        rtol,
        atol,
        method: pick(method, "method", convert::method)?,
        stick_tol,
        taylor_order: taylor_order.map(convert::taylor_order).transpose()?,
        params: param_options("simulate", params)?,
    };
    let spec = opts.spec().map_err(value_error)?;
    let (sim, wall) = py.detach(|| {
        let t0 = Instant::now();
        let sim = run_simulation(&spec);
        (sim, t0.elapsed().as_secs_f64())
    });
    let sim = sim.map_err(|e| PyRuntimeError::new_err(format!("simulate: {e}")))?;
    let cols = arrays(py, trajectory_columns(spec.model, &sim))?;
    Ok((cols, json(&SimulationSummary::new(&spec, &sim, wall))?))
}

/// The steady backward-whirl cycle of the rigid model (`jeffcott cycle`):
/// `(columns, summary_json)`, the columns named as cycle.csv's.
#[pyfunction]
#[pyo3(signature = (*, state=None, stick_tol=None, samples=None, section=None, method=None,
    rtol=None, atol=None, cycle_tol=None, transient=None, t_max=None, max_period=None,
    no_shooting=false, **params))]
#[allow(clippy::too_many_arguments)]
fn cycle<'py>(
    py: Python<'py>,
    state: Option<Vec<f64>>,
    stick_tol: Option<f64>,
    samples: Option<usize>,
    section: Option<&str>,
    method: Option<&str>,
    rtol: Option<f64>,
    atol: Option<f64>,
    cycle_tol: Option<f64>,
    transient: Option<f64>,
    t_max: Option<f64>,
    max_period: Option<usize>,
    no_shooting: bool,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    let p = param_options("cycle", params)?
        .build()
        .map_err(value_error)?;
    let steady = SteadyOptions {
        section: pick(section, "section", convert::section)?,
        method: pick(method, "method", convert::method)?,
        rtol,
        atol,
        cycle_tol,
        transient,
        t_max,
        max_period,
        no_shooting,
    };
    let exact = p.friction.sign == SignModel::Exact;
    let s = steady
        .backward(stick_tol, samples, exact)
        .map_err(value_error)?;
    let t0 = Instant::now();
    let found = py.detach(|| backward_cycle_at(&p, state.as_deref(), &s));
    let (c, start) = found.map_err(value_error)?;
    if let Some(why) = cycle_failure(&c, &s) {
        return Err(PyRuntimeError::new_err(format!(
            "cycle: no cycle at Omega = {}, mu_o = {}: {why}",
            p.omega,
            p.mu_o()
        )));
    }
    let summary = CycleSummary::new(&c, &p, start, &s, t0.elapsed().as_secs_f64());
    Ok((arrays(py, cycle_columns(&c))?, json(&summary)?))
}

pub(crate) fn check_range(option: &str, r: (f64, f64)) -> PyResult<(f64, f64)> {
    if r.0.is_finite() && r.1.is_finite() && r.0 != r.1 {
        Ok(r)
    } else {
        Err(value_error(format!(
            "invalid {option} '{}:{}': expected A:B with two different finite numbers",
            r.0, r.1
        )))
    }
}

fn eq_model(m: Option<&str>) -> PyResult<EqModel> {
    Ok(match pick(m, "model", convert::model)? {
        Some(ModelKind::Full) => EqModel::Full,
        _ => EqModel::Rigid,
    })
}

/// A branch of forward-whirl equilibria (`jeffcott continue equilibria`): the library's
/// typed branch as JSON.
#[pyfunction]
#[pyo3(signature = (*, range, param="omega", model=None, ds=None, ds_max=None,
    max_points=None, **params))]
#[allow(clippy::too_many_arguments)]
fn continue_equilibria<'py>(
    py: Python<'py>,
    range: (f64, f64),
    param: &str,
    model: Option<&str>,
    ds: Option<f64>,
    ds_max: Option<f64>,
    max_points: Option<usize>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<String> {
    let range = check_range("--range", range)?;
    let p = param_options("continue_equilibria", params)?
        .build()
        .map_err(value_error)?;
    let param = convert::eq_param(param)?;
    for v in [range.0, range.1] {
        let (w, m) = match param {
            EqParam::Omega => (v, p.mu_o()),
            EqParam::MuO => (p.omega, v),
        };
        check_at(&p, w, m, "--range").map_err(value_error)?;
    }
    let settings = ContinuationOptions {
        ds,
        ds_max,
        max_points,
    }
    .settings()
    .map_err(value_error)?;
    let model = eq_model(model)?;
    let b = py
        .detach(|| equilibrium_branch(p, model, param, range.0, range.1, &settings))
        .map_err(|e| {
            PyRuntimeError::new_err(format!(
                "continue equilibria: cannot start at {}: {e}",
                range.0
            ))
        })?;
    let stable: Vec<bool> = b.points.iter().map(|q| q.stable()).collect();
    json(&serde_json::json!({"branch": b, "stable": stable}))
}

/// A curve of special points in `(Omega, mu_o)` (`jeffcott continue hopf-curve`,
/// `fold-curve`, `lift-off-curve`, `grazing-curve`, `pd-curve`, `ns-curve`, `lpc-curve`): the library's
/// typed curve as JSON.
#[pyfunction]
#[pyo3(signature = (kind, *, from_, omega, mu_o, model=None, ds=None, ds_max=None,
    max_points=None, **params))]
#[allow(clippy::too_many_arguments)]
fn curve<'py>(
    py: Python<'py>,
    kind: &str,
    from_: (f64, f64),
    omega: (f64, f64),
    mu_o: (f64, f64),
    model: Option<&str>,
    ds: Option<f64>,
    ds_max: Option<f64>,
    max_points: Option<usize>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<String> {
    let omega = check_range("--omega", omega)?;
    let mu_o = check_range("--mu-o", mu_o)?;
    let p = param_options(kind, params)?.build().map_err(value_error)?;
    let bounds = curve_box(&p, from_, omega, mu_o).map_err(value_error)?;
    let at = MapBase::new(p).at(from_.0, from_.1);
    let opts = ContinuationOptions {
        ds,
        ds_max,
        max_points,
    };
    let eq_kind = match kind {
        "hopf-curve" => Some(CurveKind::Hopf),
        "fold-curve" => Some(CurveKind::Fold),
        "lift-off-curve" => Some(CurveKind::LiftOff),
        _ => None,
    };
    if let Some(k) = eq_kind {
        let settings = opts.settings().map_err(value_error)?;
        let model = eq_model(model)?;
        let c = py
            .detach(|| run_curve(at, model, k, from_, bounds, &settings))
            .map_err(|e| PyRuntimeError::new_err(format!("continue {kind}: {e}")))?;
        return json(&c);
    }
    let k = match kind {
        "grazing-curve" => CycleCurveKind::Grazing,
        "pd-curve" => CycleCurveKind::PeriodDoubling,
        "ns-curve" => CycleCurveKind::NeimarkSacker,
        "lpc-curve" => CycleCurveKind::Fold,
        _ => return Err(value_error(format!("unknown curve kind '{kind}'"))),
    };
    if eq_model(model)? == EqModel::Full {
        return Err(value_error(
            "invalid --model full: cycle curves are computed for the rigid model only",
        ));
    }
    if from_.1 <= 0.0 {
        return Err(value_error(format!(
            "invalid --from {},{}: mu_o must be positive",
            from_.0, from_.1
        )));
    }
    let settings = opts.cycle_settings().map_err(value_error)?;
    let c = py
        .detach(|| run_cycle_curve(at, k, from_, bounds, &settings))
        .map_err(|e| PyRuntimeError::new_err(format!("continue {kind}: {e}")))?;
    json(&c)
}

/// Where a cycle branch starts: the Hopf point of the forward whirl nearest a value, or a
/// special point of an earlier branch.
enum Origin {
    Hopf(f64),
    Pd { u: Vec<f64>, p: f64 },
}

/// The cycle branch whose branch.json text is `text` (named `where_` in messages).
fn read_branch(
    text: &str,
    where_: &str,
) -> Result<jeffcott::continuation::periodic::branch::CycleBranchFile, String> {
    serde_json::from_str(text)
        .map_err(|e| format!("--from-branch: {where_} is not a cycle branch.json: {e}"))
}

/// A branch of periodic orbits of the rigid model (`jeffcott continue cycles`), from a
/// Hopf point of the forward whirl (`from_hopf`) or by switching at a period doubling of
/// an earlier branch (`from_branch`: the text of its branch.json, named `branch_name`;
/// `at="PD"` or `"PD:N"`): the rows of branch.csv and the special points, and `branch_json`, the text
/// of its branch.json (so that it can be switched from in turn), as JSON.
#[pyfunction]
#[pyo3(signature = (*, range, from_hopf=None, from_branch=None, branch_name="the branch",
    at=None, param="omega", model=None, ds=None, ds_max=None, max_points=None, **params))]
#[allow(clippy::too_many_arguments)]
fn continue_cycles<'py>(
    py: Python<'py>,
    range: (f64, f64),
    from_hopf: Option<f64>,
    from_branch: Option<&str>,
    branch_name: &str,
    at: Option<&str>,
    param: &str,
    model: Option<&str>,
    ds: Option<f64>,
    ds_max: Option<f64>,
    max_points: Option<usize>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<String> {
    let range = check_range("--range", range)?;
    let mut settings = ContinuationOptions {
        ds,
        ds_max,
        max_points,
    }
    .cycle_settings()
    .map_err(value_error)?;
    settings.p_min = range.0.min(range.1);
    settings.p_max = range.0.max(range.1);
    settings.direction = if range.1 >= range.0 { 1.0 } else { -1.0 };
    let model_name = model
        .map(|_| eq_model(model))
        .transpose()?
        .map(|m| match m {
            EqModel::Full => "full",
            EqModel::Rigid => "rigid",
        });
    let mut full = None;
    let (sys, origin) = match (from_hopf, from_branch) {
        (Some(v), None) => {
            if at.is_some() {
                return Err(value_error("--at applies to --from-branch only"));
            }
            let p = param_options("continue_cycles", params)?
                .build()
                .map_err(value_error)?;
            if !v.is_finite() {
                return Err(value_error(format!(
                    "invalid --from-hopf {v}: must be finite"
                )));
            }
            let sys = RigidCycles {
                base: p,
                param: match convert::eq_param(param)? {
                    EqParam::Omega => CycleParam::Omega,
                    EqParam::MuO => CycleParam::MuO,
                },
                opts: OrbitOptions::default(),
            };
            full = (model_name == Some("full")).then(|| FullCycles::new(sys.base, sys.param));
            (sys, Origin::Hopf(v))
        }
        (None, Some(text)) => {
            let at = at.ok_or_else(|| value_error("--from-branch needs --at (PD or PD:N)"))?;
            let n = jeffcott::continuation::periodic::branch::parse_at(at).map_err(value_error)?;
            let (sys, f, u, p) = read_branch(text, branch_name)
                .and_then(|b| b.switch_point(n, branch_name, model_name))
                .map_err(value_error)?;
            full = f;
            (sys, Origin::Pd { u, p })
        }
        (Some(_), Some(_)) => {
            return Err(value_error(
                "give either --from-hopf or --from-branch, not both",
            ))
        }
        (None, None) => {
            return Err(value_error(
                "continue cycles needs --from-hopf V or --from-branch D --at PD",
            ))
        }
    };
    let out = py.detach(|| -> Result<_, String> {
        if let Some(f) = &full {
            return match &origin {
                Origin::Hopf(v) => full_branch_from_hopf(f, *v, &settings),
                Origin::Pd { u, p } => full_branch_from_pd(f, u, *p, &settings),
            };
        }
        let start = match &origin {
            Origin::Hopf(v) => {
                let h = nearest_hopf(&sys, *v, 0.5, 0.01, 1e-12).ok_or_else(|| {
                    format!(
                        "invalid --from-hopf {v}: the forward whirl has no Hopf point in {} \
                         within 0.5 of {v}",
                        sys.param.name()
                    )
                })?;
                start_at_hopf(&sys, &h, 0.05).map_err(|e| {
                    format!("continue cycles: no cycle near the Hopf point {}: {e}", h.p)
                })?
            }
            Origin::Pd { u, p } => start_at_pd(&sys, u, *p, 0.02).map_err(|e| {
                format!("continue cycles: no doubled orbit at the PD point {p}: {e}")
            })?,
        };
        let b = cycles_branch(&sys, &start, &settings)
            .map_err(|e| format!("continue cycles: cannot start at {}: {e}", start.p))?;
        Ok(b)
    });
    let b = out.map_err(PyRuntimeError::new_err)?;
    let rows = cycle_rows(&sys, &b);
    let specials = cycle_specials(&sys, &b);
    // branch.json's special points (as the command line writes them): the state `u` and
    // parameter value `p` of each, what a switch from this branch starts from.
    let points: Vec<serde_json::Value> = specials
        .iter()
        .zip(rows.iter().filter(|r| !r.kind.is_empty()))
        .map(|(s, r)| {
            let q = &b.points[r.pt];
            serde_json::json!({
                "type": s.kind, "pt": r.pt, "omega": s.omega, "mu_o": s.mu_o,
                "period": s.period, "critical_multipliers": s.critical_multipliers,
                "located": s.located,
                "multipliers": q.info.floquet.multipliers, "p": q.p, "u": q.u,
            })
        })
        .collect();
    let branch_json = json(&serde_json::json!({
        "kind": "cycles", "model": if full.is_some() { "full" } else { "rigid" },
        "param": sys.param.name(),
        "range": [range.0, range.1],
        "parameters": jeffcott::records::ParamsRecord::from(&sys.base),
        "params_exact": sys.base, "settings": settings, "end": b.end, "kinks": b.kinks,
        "fixed_amplitude_points": b.fixed_amplitude,
        "points": b.points.len(), "special_points": points,
    }))?;
    json(&serde_json::json!({
        "rows": rows, "specials": specials, "end": b.end, "kinks": b.kinks,
        "fixed_amplitude_points": b.fixed_amplitude,
        "parameters": jeffcott::records::ParamsRecord::from(&sys.base), "settings": settings,
        "branch_json": branch_json,
    }))
}

/// A one-parameter bifurcation diagram by direct integration (`jeffcott bifurcation`),
/// one direction, from the library's sweep ([`jeffcott::dynamics::bifurcation::bifurcation`]:
/// value by value, each from the previous attractor): the branch points and the located
/// transitions as JSON.
#[pyfunction]
#[pyo3(signature = (*, range, param="omega", direction="up", model=None, state=None,
    perturbation=1e-4, max_steps=None, section=None, method=None, rtol=None, atol=None,
    cycle_tol=None, transient=None, t_max=None, max_period=None, no_shooting=false,
    **params))]
#[allow(clippy::too_many_arguments)]
fn bifurcation<'py>(
    py: Python<'py>,
    range: (f64, f64, usize),
    param: &str,
    direction: &str,
    model: Option<&str>,
    state: Option<Vec<f64>>,
    perturbation: f64,
    max_steps: Option<u64>,
    section: Option<&str>,
    method: Option<&str>,
    rtol: Option<f64>,
    atol: Option<f64>,
    cycle_tol: Option<f64>,
    transient: Option<f64>,
    t_max: Option<f64>,
    max_period: Option<usize>,
    no_shooting: bool,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<String> {
    use jeffcott::dynamics::bifurcation::{transitions, BifurcationSpec, BranchPoint};
    use jeffcott::dynamics::diagram::{check_request, BifurcationSweep, Direction, Pass};
    use jeffcott::dynamics::SteadySettings;
    let axis = jeffcott::maps::GridAxis::new(range.0, range.1, range.2)
        .map_err(|e| value_error(format!("invalid --range: {e}")))?;
    let opts = param_options("bifurcation", params)?;
    let model = pick(model, "model", convert::model)?.unwrap_or(ModelKind::Rigid);
    if model == ModelKind::Full
        && opts.friction_mode == Some(jeffcott::options::FrictionMode::Exact)
    {
        return Err(value_error(
            "invalid --friction-mode exact with --model full: the full model's sweep has no \
             stick-slip integration; use --friction-mode regularised [--delta-f D] (its \
             default) or --model rigid",
        ));
    }
    let mut base = opts.build().map_err(value_error)?;
    if model == ModelKind::Full {
        base = jeffcott::dynamics::frame::regularised(base);
    }
    // The command line's checks of the request (its messages), from the library.
    check_request(
        model,
        &base,
        param,
        [axis.start, axis.stop],
        perturbation,
        state.as_deref(),
    )
    .map_err(value_error)?;
    let mut steady = SteadyOptions {
        section: pick(section, "section", convert::section)?,
        method: pick(method, "method", convert::method)?,
        rtol,
        atol,
        cycle_tol,
        transient,
        t_max,
        max_period,
        no_shooting,
    }
    .apply(SteadySettings::default())
    .map_err(value_error)?;
    if let Some(n) = max_steps {
        if n == 0 {
            return Err(value_error("invalid --max-steps 0: must be >= 1"));
        }
        steady.max_steps = n;
    }
    let direction = match direction {
        "up" => Direction::Up,
        "down" => Direction::Down,
        "both" => Direction::Both,
        _ => {
            return Err(value_error(format!(
                "invalid value '{direction}' for '--direction': one of up, down, both"
            )))
        }
    };
    let spec = BifurcationSpec {
        model,
        base,
        param: param.replace('-', "_"),
        values: axis.values(),
        initial: state,
        steady,
        perturbation,
    };
    // The library's sweep, pass by pass (both: up, then down from the way up's end), as
    // the command line runs it; a failed value ends the call with its error.
    let mut run = BifurcationSweep::new(spec.clone(), direction);
    let points = py
        .detach(|| {
            let mut out: Vec<(Pass, BranchPoint)> = Vec::new();
            while let Some((pass, _)) = run.next_value() {
                match run.advance_point() {
                    Some(Ok(b)) => out.push((pass, b)),
                    Some(Err(e)) => return Err(e),
                    None => break,
                }
            }
            Ok(out)
        })
        .map_err(|e| PyRuntimeError::new_err(format!("bifurcation: {e}")))?;
    let mut branch = Vec::with_capacity(points.len());
    let mut tr = Vec::new();
    for pass in [Pass::Up, Pass::Down] {
        let of: Vec<BranchPoint> = points
            .iter()
            .filter(|(p, _)| *p == pass)
            .map(|(_, b)| b.clone())
            .collect();
        for t in transitions(&of) {
            let mut v = serde_json::to_value(&t).map_err(|e| value_error(e.to_string()))?;
            v["direction"] = pass.name().into();
            tr.push(v);
        }
        for b in of {
            let mut v = serde_json::to_value(&b).map_err(|e| value_error(e.to_string()))?;
            v["direction"] = pass.name().into();
            branch.push(v);
        }
    }
    json(&serde_json::json!({
        "param": spec.param, "direction": direction.name(), "branch": branch,
        "transitions": tr, "parameters": jeffcott::records::ParamsRecord::from(&base),
        "settings": steady,
    }))
}

/// Fig. 2's friction curves (`jeffcott friction`): `(columns, sign)`, the columns `v` (m/s)
/// and one per law (`coulomb`, `cubic`) as friction.csv's, `sign` as the library
/// serialises it (`{"mode": "exact"}` or `{"mode": "regularised", "delta_f": ...}`).
#[pyfunction]
#[pyo3(signature = (*, v=None, friction=None, mu_o=None, mu_m=None, v_m=None, delta_f=None))]
fn friction<'py>(
    py: Python<'py>,
    v: Option<Vec<f64>>,
    friction: Option<&str>,
    mu_o: Option<f64>,
    mu_m: Option<f64>,
    v_m: Option<f64>,
    delta_f: Option<f64>,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    let opts = jeffcott::options::FrictionCurveOptions {
        friction: pick(friction, "friction", convert::friction_kind)?,
        mu_o,
        mu_m,
        v_m,
        delta_f,
    };
    let v = v.unwrap_or_else(jeffcott::options::default_slip_speeds);
    let c = opts.curves(v).map_err(value_error)?;
    let mut cols = vec![("v", c.v)];
    cols.extend(c.laws.into_iter().map(|l| (l.name, l.mu)));
    Ok((arrays(py, cols)?, json(&c.sign)?))
}

/// The native module.
#[pymodule]
fn _jeffcott(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(friction, m)?)?;
    m.add_function(wrap_pyfunction!(cycle, m)?)?;
    m.add_function(wrap_pyfunction!(bifurcation, m)?)?;
    m.add_function(wrap_pyfunction!(continue_equilibria, m)?)?;
    m.add_function(wrap_pyfunction!(curve, m)?)?;
    m.add_function(wrap_pyfunction!(continue_cycles, m)?)?;
    maps::register(m)?;
    backward::register(m)?;
    basins::register(m)?;
    Ok(())
}
