//! A plane's cells as a table, for both front ends: basins.csv's columns and each cell's
//! fields ([`columns`], [`row_fields`]), the whole plane settled on every core
//! ([`settle_plane`]), and the counts per attractor of basins.json ([`BasinTally`]).

use super::{settle, state_names, Attractor, BasinCell, BasinPlane, BasinProblem};
use crate::map::{panic_message, Field};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};

/// A cell as computed: what it reached, or the one-line message of its failure (an
/// integration error, or a caught panic `panic: ...`).
pub type CellOutcome = Result<BasinCell, String>;

/// The word of a failed cell in the `attractor` column.
pub const ERROR: &str = "error";

/// The index of the first `end_<component>` column in [`columns`].
pub const FIRST_END_COLUMN: usize = 13;

/// basins.csv's columns: the plane's two components (named by `plane`), `attractor`,
/// `t_settle`, `t_end`, `rule`, `whirl_ratio`, `contact_fraction`, `stick_fraction`,
/// `rho_min`, `rho_max`, `windows`, `steps`, `end_<component>` for every component of the
/// state, `error`.
pub fn columns(p: &BasinProblem, plane: &BasinPlane) -> Vec<String> {
    let names = state_names(p.model);
    let mut c: Vec<String> = plane.components.map(|i| names[i].to_string()).into();
    c.extend(
        [
            "attractor",
            "t_settle",
            "t_end",
            "rule",
            "whirl_ratio",
            "contact_fraction",
            "stick_fraction",
            "rho_min",
            "rho_max",
            "windows",
            "steps",
        ]
        .map(String::from),
    );
    c.extend(names.iter().map(|n| format!("end_{n}")));
    c.push("error".into());
    c
}

/// The fields of cell `k` in [`columns`]' order. A settled cell has no `error`, and no
/// `t_settle` (unsettled), `whirl_ratio` (`Omega = 0`) or non-finite fraction or `rho`;
/// a failed cell has its coordinates, `error` in `attractor`, and its message last.
pub fn row_fields<'a>(plane: &BasinPlane, k: usize, cell: &'a CellOutcome) -> Vec<Field<'a>> {
    let (u, v) = plane.coords(k);
    let mut r = vec![Field::Num(u), Field::Num(v)];
    let opt = |x: Option<f64>| x.map_or(Field::Empty, Field::Num);
    let finite = |x: f64| {
        if x.is_finite() {
            Field::Num(x)
        } else {
            Field::Empty
        }
    };
    match cell {
        Ok(c) => {
            r.extend([
                Field::Text(c.attractor.name()),
                opt(c.t_settle),
                Field::Num(c.t_end),
                Field::Text(c.rule.name()),
                opt(c.whirl_ratio),
                finite(c.contact_fraction),
                finite(c.stick_fraction),
                finite(c.rho_min),
                finite(c.rho_max),
                Field::Int(c.windows as i64),
                Field::Int(c.steps as i64),
            ]);
            r.extend(c.state_end.iter().map(|x| Field::Num(*x)));
            r.push(Field::Empty);
        }
        Err(m) => {
            r.push(Field::Text(ERROR));
            r.resize(FIRST_END_COLUMN + plane.base.len(), Field::Empty);
            r.push(Field::Text(m));
        }
    }
    r
}

/// One cell, a failure or a panic becoming its one-line message (as a failure row).
pub fn settle_cell(p: &BasinProblem, plane: &BasinPlane, k: usize) -> CellOutcome {
    let y0 = plane.state(k);
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        settle(p, &y0).map_err(|e| e.to_string())
    }))
    .unwrap_or_else(|e| Err(panic_message(e)))
    .map_err(|m| m.replace(['\n', '\r'], " "))
}

/// Every cell of `plane`, in cell order (the first component fastest), on rayon's pool.
/// The result does not depend on the number of threads: each cell is settled on its own.
/// `None` when `cancel` was set (cells not yet started are skipped).
pub fn settle_plane(
    p: &BasinProblem,
    plane: &BasinPlane,
    cancel: Option<&AtomicBool>,
) -> Option<Vec<CellOutcome>> {
    (0..plane.len())
        .into_par_iter()
        .map(|k| {
            if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                return None;
            }
            Some(settle_cell(p, plane, k))
        })
        .collect()
}

/// The median and the largest `t_settle` of an attractor's cells.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SettleTimes {
    /// The middle value (the upper one of an even count).
    pub median: f64,
    /// The largest.
    pub max: f64,
}

/// The cells per attractor (basins.json's `counts`, `fractions`, `t_settle`, `failures`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BasinTally {
    /// Cells per attractor: every attractor and `error`, zero included.
    pub counts: BTreeMap<String, u64>,
    /// The counts over all cells.
    pub fractions: BTreeMap<String, f64>,
    /// Per attractor with a settled cell, its cells' `t_settle`.
    pub t_settle: BTreeMap<String, SettleTimes>,
    /// The indices of the failed cells, in order.
    pub failures: Vec<usize>,
}

impl BasinTally {
    /// The tally of the cells' `(attractor, t_settle)`, in cell order: the attractor's name
    /// or [`ERROR`], `t_settle` NaN when the cell has none.
    pub fn new<'a>(cells: impl IntoIterator<Item = (&'a str, f64)>) -> Self {
        let mut counts: BTreeMap<String, u64> = Attractor::ALL
            .iter()
            .map(|a| (a.name().to_string(), 0))
            .collect();
        counts.insert(ERROR.into(), 0);
        let mut times: BTreeMap<String, Vec<f64>> = BTreeMap::new();
        let mut failures = Vec::new();
        let mut n = 0usize;
        for (k, (a, t)) in cells.into_iter().enumerate() {
            n += 1;
            *counts.entry(a.to_string()).or_default() += 1;
            if a == ERROR {
                failures.push(k);
            }
            if t.is_finite() {
                times.entry(a.to_string()).or_default().push(t);
            }
        }
        let all = n.max(1) as f64;
        let fractions = counts
            .iter()
            .map(|(k, v)| (k.clone(), *v as f64 / all))
            .collect();
        let t_settle = times
            .into_iter()
            .map(|(k, mut v)| {
                v.sort_by(f64::total_cmp);
                let median = v[v.len() / 2];
                let max = v[v.len() - 1];
                (k, SettleTimes { median, max })
            })
            .collect();
        BasinTally {
            counts,
            fractions,
            t_settle,
            failures,
        }
    }

    /// The tally of computed cells.
    pub fn of(cells: &[CellOutcome]) -> Self {
        BasinTally::new(cells.iter().map(|c| match c {
            Ok(c) => (c.attractor.name(), c.t_settle.unwrap_or(f64::NAN)),
            Err(_) => (ERROR, f64::NAN),
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tally_counts_every_attractor_and_the_upper_median() {
        let t = BasinTally::new([
            ("rub", 3.0),
            (ERROR, f64::NAN),
            ("rub", 1.0),
            ("unsettled", f64::NAN),
            ("rub", 2.0),
            ("rub", 4.0),
        ]);
        assert_eq!(t.counts.len(), Attractor::ALL.len() + 1);
        assert_eq!(
            (t.counts["rub"], t.counts[ERROR], t.counts["cycle"]),
            (4, 1, 0)
        );
        assert_eq!(t.fractions["rub"], 4.0 / 6.0);
        assert_eq!(t.failures, vec![1]);
        // Sorted 1, 2, 3, 4: the median is v[2] = 3; no times for unsettled or error.
        assert_eq!(
            t.t_settle["rub"],
            SettleTimes {
                median: 3.0,
                max: 4.0
            }
        );
        assert_eq!(t.t_settle.len(), 1);
    }
}
