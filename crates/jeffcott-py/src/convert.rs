//! Keywords to the library's options, the library's columns to numpy arrays.

use jeffcott::continuation::equilibria::EqParam;
use jeffcott::dynamics::PoincareSection;
use jeffcott::maps::torsion_continuation::LcMethod;
use jeffcott::options::{FrictionKind, FrictionMode, ParamOptions};
use jeffcott::params::Dimensional;
use jeffcott::{MethodChoice, ModelKind};
use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A `ValueError` with the library's (the command line's) message.
pub fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

fn choose<T: Copy>(option: &str, v: &str, table: &[(&str, T)]) -> PyResult<T> {
    table
        .iter()
        .find(|(n, _)| *n == v)
        .map(|(_, t)| *t)
        .ok_or_else(|| {
            let names: Vec<&str> = table.iter().map(|(n, _)| *n).collect();
            value_error(format!(
                "invalid value '{v}' for '--{option}': one of {}",
                names.join(", ")
            ))
        })
}

/// An optional keyword through `f`.
pub fn pick<T>(
    v: Option<&str>,
    option: &str,
    f: fn(&str, &str) -> PyResult<T>,
) -> PyResult<Option<T>> {
    v.map(|s| f(option, s)).transpose()
}

pub fn friction_kind(option: &str, v: &str) -> PyResult<FrictionKind> {
    choose(
        option,
        v,
        &[
            ("coulomb", FrictionKind::Coulomb),
            ("cubic", FrictionKind::Cubic),
        ],
    )
}

pub fn model(option: &str, v: &str) -> PyResult<ModelKind> {
    choose(
        option,
        v,
        &[("full", ModelKind::Full), ("rigid", ModelKind::Rigid)],
    )
}

pub fn method(option: &str, v: &str) -> PyResult<MethodChoice> {
    choose(
        option,
        v,
        &[
            ("auto", MethodChoice::Auto),
            ("dop853", MethodChoice::Dop853),
            ("rodas", MethodChoice::Rodas),
            ("radau5", MethodChoice::Radau5),
            ("bdf", MethodChoice::Bdf),
            ("taylor", MethodChoice::Taylor),
        ],
    )
}

/// `taylor_order` as the library's (a negative one is refused with the library's range).
pub fn taylor_order(p: i64) -> PyResult<usize> {
    use jeffcott::ode::taylor::{MAX_ORDER, MIN_ORDER};
    usize::try_from(p).map_err(|_| {
        value_error(format!(
            "invalid taylor_order: must be a whole number in {MIN_ORDER}..={MAX_ORDER}, got {p}"
        ))
    })
}

pub fn section(option: &str, v: &str) -> PyResult<PoincareSection> {
    choose(
        option,
        v,
        &[
            ("gamma-hat-max", PoincareSection::GammaHatMax),
            ("theta-max", PoincareSection::ThetaMax),
            ("drive-phase", PoincareSection::DrivePhase),
        ],
    )
}

pub fn lc_method(option: &str, v: &str) -> PyResult<LcMethod> {
    choose(
        option,
        v,
        &[
            ("continuation", LcMethod::Continuation),
            ("simulate", LcMethod::Simulate),
        ],
    )
}

/// The `[dimensional]` table of a config file (Table 1's SI set; keys as the config
/// file's: `M, m, e, J, k_b, c_b, k, c, k_s, R, delta, Omega`), every key required.
fn dimensional(v: &Bound<'_, PyAny>) -> PyResult<Dimensional> {
    let d = v
        .cast::<PyDict>()
        .map_err(|_| value_error("invalid dimensional: expected a dict of Table 1's SI values"))?;
    const KEYS: [&str; 12] = [
        "M", "m", "e", "J", "k_b", "c_b", "k", "c", "k_s", "R", "delta", "Omega",
    ];
    for (k, _) in d.iter() {
        let k: String = k.extract()?;
        if !KEYS.contains(&k.as_str()) {
            return Err(value_error(format!(
                "invalid dimensional: unknown key '{k}' (one of {})",
                KEYS.join(", ")
            )));
        }
    }
    let get = |k: &str| -> PyResult<f64> {
        d.get_item(k)?
            .ok_or_else(|| value_error(format!("invalid dimensional: missing key '{k}'")))?
            .extract()
    };
    Ok(Dimensional {
        big_m: get("M")?,
        m: get("m")?,
        e: get("e")?,
        j: get("J")?,
        k_b: get("k_b")?,
        c_b: get("c_b")?,
        k: get("k")?,
        c: get("c")?,
        k_s: get("k_s")?,
        big_r: get("R")?,
        delta: get("delta")?,
        omega: get("Omega")?,
    })
}

pub fn eq_param(v: &str) -> PyResult<EqParam> {
    choose(
        "param",
        v,
        &[
            ("omega", EqParam::Omega),
            ("mu_o", EqParam::MuO),
            ("mu-o", EqParam::MuO),
        ],
    )
}

/// The keywords naming parameters (the command line's parameter options with
/// underscores) as the library's [`ParamOptions`]; any other keyword is a `TypeError`
/// naming `func`, as Python's own.
pub fn param_options(func: &str, kw: Option<&Bound<'_, PyDict>>) -> PyResult<ParamOptions> {
    let mut o = ParamOptions::default();
    let Some(kw) = kw else { return Ok(o) };
    for (k, v) in kw.iter() {
        let key: String = k.extract()?;
        let f = || v.extract::<f64>();
        match key.as_str() {
            "omega" => o.omega = Some(f()?),
            "mu_o" => o.mu_o = Some(f()?),
            "mu_m" => o.mu_m = Some(f()?),
            "v_m" => o.v_m = Some(f()?),
            "delta_f" => o.delta_f = Some(f()?),
            "zeta_b" => o.zeta_b = Some(f()?),
            "zeta_t" => o.zeta_t = Some(f()?),
            "r" => o.r = Some(f()?),
            "m_b" => o.m_b = Some(f()?),
            "m_t" => o.m_t = Some(f()?),
            "m_f" => o.m_f = Some(f()?),
            "r_over_delta" => o.r_over_delta = Some(f()?),
            "kappa" => o.kappa = Some(f()?),
            "v_scale" => o.v_scale = Some(f()?),
            "dimensional" => o.dimensional = Some(dimensional(&v)?),
            "friction" => {
                let s: String = v.extract()?;
                o.friction = Some(friction_kind("friction", &s)?)
            }
            "friction_mode" => {
                let s: String = v.extract()?;
                o.friction_mode = Some(choose(
                    "friction-mode",
                    &s,
                    &[
                        ("exact", FrictionMode::Exact),
                        ("regularised", FrictionMode::Regularised),
                    ],
                )?)
            }
            _ => {
                return Err(PyTypeError::new_err(format!(
                    "{func}() got an unexpected keyword argument '{key}'"
                )))
            }
        }
    }
    Ok(o)
}

/// Named columns as a dict of 1-D float64 arrays (the vectors move, no copy).
pub fn arrays<'py>(
    py: Python<'py>,
    cols: Vec<(&'static str, Vec<f64>)>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, v) in cols {
        d.set_item(name, PyArray1::from_vec(py, v))?;
    }
    Ok(d)
}
