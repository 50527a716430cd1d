//! `jeffcott.basins`: basins of attraction over a plane of initial states (`jeffcott
//! basins`), from the library's request ([`basin_request`]: the command line's checks and
//! messages) and its plane settled on every core ([`settle_plane`]), interruptible
//! ([`crate::interrupt`]). The cells' columns are basins.csv's ([`columns`],
//! [`row_fields`]), the counts basins.json's ([`BasinTally`]).

use crate::convert::{self, param_options, pick, value_error};
use crate::interrupt::run_interruptible;
use crate::maps::Words;
use jeffcott::dynamics::basins::{
    attractor_trace, basin_request, columns, row_fields, settle_plane, window_length, AxisOption,
    BasinPlane, BasinProblem, BasinTally, CellOutcome, PlaneOptions,
};
use jeffcott::map::Field;
use jeffcott::options::BasinOptions;
use jeffcott::ModelKind;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A grid keyword: the command line's `"A:B:N"`, or `(A, B, N)`.
#[derive(FromPyObject)]
enum GridArg {
    Text(String),
    Values(f64, f64, i64),
}

impl From<GridArg> for AxisOption {
    fn from(g: GridArg) -> Self {
        match g {
            GridArg::Text(s) => AxisOption::Text(s),
            GridArg::Values(a, b, n) => AxisOption::Values(a, b, n),
        }
    }
}

/// A whole-number keyword (`window_periods`, `confirm`): a negative one is refused with
/// the range, as the library refuses one below `min`.
fn whole(option: &str, v: Option<i64>, min: i64) -> PyResult<Option<usize>> {
    v.map(|n| {
        usize::try_from(n)
            .map_err(|_| value_error(format!("invalid --{option} {n}: must be at least {min}")))
    })
    .transpose()
}

/// The problem of a computed plane, kept for drawing its attractors ([`BasinsPlane::trace`]).
#[pyclass(frozen, module = "jeffcott._jeffcott")]
pub struct BasinsPlane {
    problem: BasinProblem,
    plane: BasinPlane,
}

#[pymethods]
impl BasinsPlane {
    /// One window of the attractor reached from `state` (a cell's end state, at a whole
    /// window), sampled every window / 2000 as the command line's picture draws it:
    /// `(u, v)`, the states projected on the plane's two components.
    fn trace<'py>(
        &self,
        py: Python<'py>,
        state: Vec<f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
        let w = window_length(
            self.problem.params.omega,
            self.problem.settings.window_periods,
        );
        let states = py
            .detach(|| attractor_trace(&self.problem, &state, w / 2000.0))
            .map_err(|e| PyRuntimeError::new_err(format!("basins trace: {e}")))?;
        let [i, j] = self.plane.components;
        let u: Vec<f64> = states.iter().map(|s| s[i]).collect();
        let v: Vec<f64> = states.iter().map(|s| s[j]).collect();
        Ok((PyArray1::from_vec(py, u), PyArray1::from_vec(py, v)))
    }
}

/// The basins of a plane of initial states (`jeffcott basins`): a dict of `axes` (the two
/// components' names), `names` (basins.csv's columns), `a`, `b` (their values), `columns` (basins.csv's numeric columns as
/// 2-D float arrays, shape `(len(b), len(a))`, NaN where a cell has no value), `words`
/// (`attractor`, `rule`, `error` as (codes, labels)), `summary` (basins.json's keys but
/// `sweep` and `attractor_cells`, as JSON text) and `plane` (a [`BasinsPlane`]).
#[pyfunction]
#[pyo3(signature = (*, plane, model=None, state=None, x=None, y=None, theta=None, dx=None,
    dy=None, dtheta=None, gamma=None, dgamma=None, t_max=None, window_periods=None,
    confirm=None, sig_tol=None, strobe_tol=None, rtol=None, atol=None, method=None,
    stick_tol=None, max_steps=None, **params))]
#[allow(clippy::too_many_arguments)]
fn basins<'py>(
    py: Python<'py>,
    plane: String,
    model: Option<&str>,
    state: Option<Vec<f64>>,
    x: Option<GridArg>,
    y: Option<GridArg>,
    theta: Option<GridArg>,
    dx: Option<GridArg>,
    dy: Option<GridArg>,
    dtheta: Option<GridArg>,
    gamma: Option<GridArg>,
    dgamma: Option<GridArg>,
    t_max: Option<f64>,
    window_periods: Option<i64>,
    confirm: Option<i64>,
    sig_tol: Option<f64>,
    strobe_tol: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: Option<&str>,
    stick_tol: Option<f64>,
    max_steps: Option<i64>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    // The command line's order: the parameters, then the model, the plane, the settings.
    let p = param_options("basins", params)?
        .build()
        .map_err(value_error)?;
    let model = pick(model, "model", convert::model)?.unwrap_or(ModelKind::Full);
    let grids = [x, y, theta, dx, dy, dtheta, gamma, dgamma].map(|g| g.map(AxisOption::from));
    let plane_opts = PlaneOptions {
        plane,
        state,
        grids,
    };
    let max_steps = max_steps
        .map(|n| {
            u64::try_from(n)
                .map_err(|_| value_error(format!("invalid --max-steps {n}: must be >= 1")))
        })
        .transpose()?;
    let settings = BasinOptions {
        t_max,
        window_periods: whole("window-periods", window_periods, 1)?,
        confirm: whole("confirm", confirm, 2)?,
        sig_tol,
        strobe_tol,
        rtol,
        atol,
        stick_tol,
        max_steps,
        method: pick(method, "method", convert::method)?,
    };
    let (problem, plane) = basin_request(model, p, &plane_opts, &settings).map_err(value_error)?;
    let out = run_interruptible(py, |cancel| settle_plane(&problem, &plane, Some(cancel)))?;
    let (cells, wall) = match out {
        Some((Some(cells), wall)) => (cells, wall),
        Some((None, _)) => return Err(PyRuntimeError::new_err("basins cancelled")),
        None => return Err(PyRuntimeError::new_err("basins: the computation panicked")),
    };
    let d = result_dict(py, &problem, &plane, &cells, wall)?;
    d.set_item("plane", Bound::new(py, BasinsPlane { problem, plane })?)?;
    Ok(d)
}

/// The cells' columns (basins.csv's: numbers as 2-D float arrays, words as codes), the
/// axes and the summary.
fn result_dict<'py>(
    py: Python<'py>,
    problem: &BasinProblem,
    plane: &BasinPlane,
    cells: &[CellOutcome],
    wall: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let names = columns(problem, plane);
    let (na, nb) = (plane.a.n, plane.b.n);
    let mut nums: Vec<Vec<f64>> = names
        .iter()
        .map(|_| Vec::with_capacity(cells.len()))
        .collect();
    let word_columns = ["attractor", "rule", "error"];
    let mut words: Vec<Words<'_>> = word_columns.iter().map(|_| Words::default()).collect();
    for (k, c) in cells.iter().enumerate() {
        for (j, f) in row_fields(plane, k, c).into_iter().enumerate() {
            match word_columns.iter().position(|w| *w == names[j]) {
                Some(i) => words[i].push(match f {
                    Field::Text(s) => s,
                    _ => "",
                }),
                None => nums[j].push(f.as_f64()),
            }
        }
    }
    let cols = PyDict::new(py);
    for (name, v) in names.iter().zip(nums) {
        if !word_columns.contains(&name.as_str()) {
            cols.set_item(name, PyArray1::from_vec(py, v).reshape([nb, na])?)?;
        }
    }
    let w = PyDict::new(py);
    for (name, v) in word_columns.iter().zip(&words) {
        w.set_item(*name, v.to_py(py)?)?;
    }
    let out = PyDict::new(py);
    let [ca, cb] = [&names[0], &names[1]];
    out.set_item("axes", (ca.as_str(), cb.as_str()))?;
    out.set_item("names", &names)?;
    out.set_item("a", PyArray1::from_vec(py, plane.a.values()))?;
    out.set_item("b", PyArray1::from_vec(py, plane.b.values()))?;
    out.set_item("columns", cols)?;
    out.set_item("words", w)?;
    out.set_item("summary", summary(problem, plane, cells, wall)?)?;
    Ok(out)
}

/// basins.json's keys as the command line writes them, but `sweep` (the command line's
/// checkpoint) and `attractor_cells` (its picture's).
fn summary(
    problem: &BasinProblem,
    plane: &BasinPlane,
    cells: &[CellOutcome],
    wall: f64,
) -> PyResult<String> {
    let tally = BasinTally::of(cells);
    let names = columns(problem, plane);
    let (na, nb) = (names[0].as_str(), names[1].as_str());
    let failures: Vec<usize> = tally.failures.iter().take(20).copied().collect();
    let s = serde_json::json!({
        "model": match problem.model { ModelKind::Full => "full", ModelKind::Rigid => "rigid" },
        "parameters": jeffcott::records::ParamsRecord::from(&problem.params),
        "plane": {
            "components": [na, nb],
            "base_state": plane.base,
            na: plane.a, nb: plane.b,
            "cells": plane.len(),
            "order": format!("row-major, {na} fastest"),
        },
        "settings": problem.settings,
        "window_length": window_length(problem.params.omega, problem.settings.window_periods),
        "counts": tally.counts,
        "fractions": tally.fractions,
        "t_settle": tally.t_settle,
        "failures": {"count": tally.failures.len(), "first": failures},
        "threads": rayon::current_num_threads(),
        "wall_time_s": wall,
    });
    serde_json::to_string(&s).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// Register `basins`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(basins, m)?)?;
    m.add_class::<BasinsPlane>()?;
    Ok(())
}
