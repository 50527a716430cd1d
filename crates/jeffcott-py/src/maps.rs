//! `jeffcott.map`: the library's whole-map entry point ([`jeffcott::map::compute_map`]) on
//! every core, the GIL released, interruptible ([`crate::interrupt`]: the computation runs
//! as a job of rayon's pool while the calling thread checks Python's signals every 20 ms
//! and raises the flag that stops it, `KeyboardInterrupt` on Ctrl-C).

use crate::convert::{self, param_options, pick, value_error};
use crate::interrupt::run_interruptible;
use jeffcott::map::{
    compute_map, map_base, Control, Field, LcOptions, MapError, MapKind, MapRequest, MapResult,
};
use jeffcott::maps::backward_whirl::BarthaMass;
use jeffcott::options::SteadyOptions;
use jeffcott::SignModel;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

/// Run `req` as a job of rayon's pool, interruptible ([`run_interruptible`]).
fn run_map(py: Python<'_>, req: &MapRequest) -> PyResult<(MapResult, f64)> {
    let out = run_interruptible(py, |cancel| {
        // The continuation's row plans (as the command line's default
        // `--lc-method continuation`), interruptible between rows like the cells.
        let mut req = req.clone();
        if req.plan_rows_until(Some(cancel)) {
            compute_map(
                &req,
                &Control {
                    progress: None,
                    cancel: Some(cancel),
                },
            )
        } else {
            Err(MapError::Cancelled { done: 0 })
        }
    })?;
    match out {
        Some((Ok(m), wall)) => Ok((m, wall)),
        Some((Err(MapError::Cancelled { done }), _)) => Err(PyRuntimeError::new_err(format!(
            "map cancelled after {done} cells"
        ))),
        Some((Err(e), _)) => Err(value_error(e.to_string())),
        None => Err(PyRuntimeError::new_err("map: the computation panicked")),
    }
}

/// A whole map (`jeffcott map KIND`) over the given `omega` and `mu_o` values: a dict of
/// `region` (cell codes into `region_labels`; the Python layer makes the 2-D str array,
/// shape (len(mu_o), len(omega))), `columns` (map.csv's numeric columns, 2-D float),
/// `text_columns` and `error` (codes and labels as `region`), `curves` (name to (n, 2)
/// arrays), `counts`, `failure_count`.
#[pyfunction]
#[pyo3(signature = (kind, *, omega, mu_o, stick_tol=None, section=None, method=None,
    rtol=None, atol=None, cycle_tol=None, transient=None, t_max=None, max_period=None,
    no_shooting=false, no_limit_cycles=false, no_compliant=false, lc_method=None,
    lc_perturbation=None, lc_growth_lengths=None, lc_t_max=None, lc_rtol=None,
    lc_literal_start=false, max_steps=None, bartha_mass=None, mass_ratio=0.9,
    coexistence=false, **params))]
#[allow(clippy::too_many_arguments)]
fn map<'py>(
    py: Python<'py>,
    kind: &str,
    omega: Vec<f64>,
    mu_o: Vec<f64>,
    stick_tol: Option<f64>,
    section: Option<&str>,
    method: Option<&str>,
    rtol: Option<f64>,
    atol: Option<f64>,
    cycle_tol: Option<f64>,
    transient: Option<f64>,
    t_max: Option<f64>,
    max_period: Option<usize>,
    no_shooting: bool,
    no_limit_cycles: bool,
    no_compliant: bool,
    lc_method: Option<&str>,
    lc_perturbation: Option<f64>,
    lc_growth_lengths: Option<f64>,
    lc_t_max: Option<f64>,
    lc_rtol: Option<f64>,
    lc_literal_start: bool,
    max_steps: Option<u64>,
    bartha_mass: Option<&str>,
    mass_ratio: f64,
    coexistence: bool,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let k = MapKind::from_name(kind).ok_or_else(|| {
        let names: Vec<&str> = MapKind::ALL.iter().map(|k| k.name()).collect();
        value_error(format!(
            "invalid map kind '{kind}': one of {}",
            names.join(", ")
        ))
    })?;
    let mut opts = param_options("map", params)?;
    // The grid replaces the scalar options (as on the command line): the parameters are
    // validated with values of the grid, then at its corners by MapRequest::new.
    let (w0, m_hi) = (
        omega.first().copied().unwrap_or(f64::NAN),
        mu_o.iter().copied().fold(f64::NAN, f64::max),
    );
    opts.omega = Some(w0);
    opts.mu_o = Some(m_hi);
    let fixed_mu_m = opts.mu_m;
    let p = opts.build().map_err(value_error)?;
    let base = map_base(p, fixed_mu_m);
    let mut req = MapRequest::new(k, base, omega, mu_o).map_err(|e| value_error(e.to_string()))?;
    if !(mass_ratio > 0.0 && mass_ratio <= 1.0) {
        return Err(value_error(format!(
            "invalid --mass-ratio {mass_ratio}: must be in (0, 1] (M/(M+m))"
        )));
    }
    let lc = LcOptions {
        no_limit_cycles,
        no_compliant,
        method: pick(lc_method, "lc-method", convert::lc_method)?,
        perturbation: lc_perturbation,
        growth_lengths: lc_growth_lengths,
        t_max: lc_t_max,
        rtol: lc_rtol,
        max_steps,
        literal_start: lc_literal_start,
    };
    req.torsion = lc.torsion().map_err(value_error)?;
    req.mass_ratio = mass_ratio;
    req.bartha_mass = match bartha_mass {
        None | Some("rotor") => BarthaMass::Rotor,
        Some("total") => BarthaMass::Total,
        Some(v) => {
            return Err(value_error(format!(
                "invalid value '{v}' for '--bartha-mass': one of rotor, total"
            )))
        }
    };
    if k == MapKind::BackwardWhirl {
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
        let exact = req.base.params.friction.sign == SignModel::Exact;
        req.backward = steady
            .backward(stick_tol, None, exact)
            .map_err(value_error)?;
    }
    if coexistence {
        jeffcott::map::backward_coexistence::check_applies(k, req.base.params.friction.sign)
            .map_err(value_error)?;
    }
    let (mut m, wall) = run_map(py, &req)?;
    // `coexistence`: the rows' cascades after the cells (the command line's post-pass).
    let rows = coexistence.then(|| {
        let (omega, mu_o) = (m.omega.clone(), m.mu_o.clone());
        let base = req.base;
        let digest = &mut m.digest;
        py.detach(|| {
            jeffcott::map::backward_coexistence::mark_coexistence(&base, &omega, &mu_o, digest)
        })
    });
    let coexisting = m.digest.coexisting.clone();
    let d = result_dict(py, m)?;
    d.set_item("wall_time_s", wall)?;
    if let Some(rows) = rows {
        let text =
            serde_json::to_string(&rows).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        d.set_item("coexistence", text)?;
        d.set_item("coexisting", coexisting)?;
    }
    Ok(d)
}

/// A column of words as small integer codes into the distinct words, in order of first
/// appearance: no Python object per cell (the Python layer indexes an array of the
/// labels with the codes).
#[derive(Default)]
pub(crate) struct Words<'a> {
    pub(crate) codes: Vec<u32>,
    pub(crate) labels: Vec<&'a str>,
}

impl<'a> Words<'a> {
    pub(crate) fn push(&mut self, w: &'a str) {
        // A column has a handful of distinct words: a linear search beats hashing.
        let c = match self.labels.iter().position(|l| *l == w) {
            Some(c) => c,
            None => {
                self.labels.push(w);
                self.labels.len() - 1
            }
        };
        self.codes.push(c as u32);
    }

    pub(crate) fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let codes = PyArray1::from_slice(py, &self.codes);
        let labels = PyList::new(py, self.labels.iter().copied())?;
        (codes, labels).into_pyobject(py)
    }
}

/// The cells' columns, in one pass over the typed cells: the numbers straight into one
/// contiguous `Vec<f64>` per column (NaN where a cell has no number), the words of a
/// column that has any as [`Words`] (`None` for a column of numbers only), and whether a
/// column has any number.
type Gathered<'a> = (Vec<Vec<f64>>, Vec<Option<Words<'a>>>, Vec<bool>);

fn gather(m: &MapResult) -> Gathered<'_> {
    let n = m.kind.columns().len();
    let len = m.cells.len();
    let mut nums: Vec<Vec<f64>> = (0..n).map(|_| Vec::with_capacity(len)).collect();
    let mut words: Vec<Option<Words<'_>>> = (0..n).map(|_| None).collect();
    let mut numeric = vec![false; n];
    for (k, c) in m.cells.iter().enumerate() {
        for (j, f) in c.fields(m.kind).into_iter().enumerate() {
            match f {
                Field::Num(v) => {
                    nums[j].push(v);
                    numeric[j] = true;
                }
                Field::Int(i) => {
                    nums[j].push(i as f64);
                    numeric[j] = true;
                }
                Field::Empty => nums[j].push(f64::NAN),
                Field::Text(s) => {
                    nums[j].push(f64::NAN);
                    // The cells before the first word of this column had none ("").
                    let w = words[j].get_or_insert_with(|| Words {
                        codes: vec![0; k],
                        labels: vec![""],
                    });
                    w.push(s);
                }
            }
            if let Some(w) = words[j].as_mut() {
                if w.codes.len() < k + 1 {
                    w.push("");
                }
            }
        }
    }
    (nums, words, numeric)
}

/// A computed map's cells, kept typed on the Rust side: its columns are built when first
/// asked for ([`MapCells::columns`]), so that the call itself costs only the region codes,
/// the curves and the counts beside the library's computation.
#[pyclass(frozen, module = "jeffcott._jeffcott")]
pub struct MapCells {
    map: MapResult,
}

#[pymethods]
impl MapCells {
    /// map.csv's columns: `(columns, text_columns, error)`, the numeric columns as 2-D float
    /// arrays (NaN where a cell has no value), the word columns and the error messages as
    /// (codes, labels) pairs.
    fn columns<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>, Bound<'py, PyTuple>)> {
        let m = &self.map;
        let (nw, nm) = (m.omega.len(), m.mu_o.len());
        let (nums, words, numeric) = gather(m);
        let empty = Words {
            codes: vec![0; m.cells.len()],
            labels: vec![""],
        };
        let word = |j: usize| words[j].as_ref().unwrap_or(&empty);
        let cols = PyDict::new(py);
        let text = PyDict::new(py);
        let mut error = None;
        for (j, (name, v)) in m.kind.columns().iter().zip(nums).enumerate() {
            match *name {
                "error" => error = Some(word(j).to_py(py)?),
                "omega" | "mu_o" | "region" => {}
                _ if numeric[j] => {
                    let a = PyArray1::from_vec(py, v).reshape([nm, nw])?;
                    cols.set_item(*name, a)?;
                }
                _ => text.set_item(*name, word(j).to_py(py)?)?,
            }
        }
        let error = error.map_or_else(|| empty.to_py(py), Ok)?;
        Ok((cols, text, error))
    }
}

fn result_dict<'py>(py: Python<'py>, m: MapResult) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("omega", PyArray1::from_slice(py, &m.omega))?;
    out.set_item("mu_o", PyArray1::from_slice(py, &m.mu_o))?;
    // The regions now (a code per cell into the few names), the other columns on demand.
    let mut region = Words::default();
    region.codes.reserve(m.cells.len());
    for c in &m.cells {
        region.push(c.region_name());
    }
    out.set_item("region", region.to_py(py)?)?;
    let curves = PyDict::new(py);
    for c in &m.curves.named {
        let mut key = c.name.to_string();
        let mut n = 2;
        while curves.contains(&key)? {
            key = format!("{}#{n}", c.name);
            n += 1;
        }
        let flat: Vec<f64> = c.points.iter().flat_map(|&(a, b)| [a, b]).collect();
        let arr: Bound<'py, PyArray2<f64>> =
            PyArray1::from_vec(py, flat).reshape([c.points.len(), 2])?;
        curves.set_item(key, arr)?;
    }
    out.set_item("curves", curves)?;
    let counts = PyDict::new(py);
    for (k, v) in &m.digest.counts {
        counts.set_item(*k, *v)?;
    }
    out.set_item("counts", counts)?;
    out.set_item("failure_count", m.digest.failure_count)?;
    out.set_item("cells", Bound::new(py, MapCells { map: m })?)?;
    Ok(out)
}

/// Register `map`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(map, m)?)?;
    m.add_class::<MapCells>()?;
    Ok(())
}
