//! A whole map in one call: [`compute_map`] evaluates every cell of an (Omega, mu_o) grid
//! for a [`MapKind`] in parallel (rayon), with an optional progress callback and a
//! cancellation flag, and returns the cells as typed values ([`MapCell`]), their
//! [`MapDigest`] (regions, counts, failures) and the boundary curves ([`MapCurves`]).
//!
//! ```no_run
//! use jeffcott::map::{compute_map, Control, MapKind, MapRequest};
//! use jeffcott::maps::{GridAxis, MapBase};
//! use jeffcott::Params;
//!
//! let omega = GridAxis::parse("0.5:4:141").unwrap().values();
//! let mu_o = GridAxis::parse("0:1:101").unwrap().values();
//! let req = MapRequest::new(MapKind::ForwardWhirl, MapBase::new(Params::default()), omega, mu_o)?;
//! let map = compute_map(&req, &Control::default())?;
//! println!("{:?}", map.digest.counts);
//! # Ok::<(), jeffcott::map::MapError>(())
//! ```
//!
//! - [`cells`]: one row struct per kind ([`SyncRow`], [`TorsionRow`], [`BoundRow`],
//!   [`BackwardRow`]) with the fields of its `map.csv` row, and their exact text round trip;
//! - [`digest`]: what the summary, the curves and the picture need, gathered cell by cell
//!   (a front end streaming rows to a file keeps only this);
//! - [`curves`]: the boundary curves from the parameters and the digest.
//!
//! # Design notes
//!
//! This module sits above [`crate::maps`], [`crate::dynamics`] and [`crate::continuation`]
//! (it calls all three: the per-cell analyses, the backward-whirl cycle, the continued Hopf
//! curves), so it is its own top-level module rather than a part of `maps`, which
//! `continuation` builds on. It is pure: no files, no printing; the sweep engine that
//! checkpoints, shards and merges long maps is the crate `jeffcott-sweep` (files, generic
//! over a typed row); the command line runs a map through it calling [`MapRequest::cell`]
//! per cell and keeps only a [`MapDigest`] of the cells while it streams `map.csv`.
//!
//! The cells' numbers are those of the per-cell analyses, bit for bit: [`MapRequest::cell`]
//! only calls them and copies fields.

pub mod backward_coexistence;
pub mod cells;
pub mod curves;
pub mod digest;
pub mod options;

pub use cells::{
    BackwardRow, BoundRow, ErrorRow, Field, LcStatus, MapCell, MapKind, SyncRow, TorsionRow,
};
pub use curves::{Curve, MapCurves};
pub use digest::MapDigest;
pub use options::{map_base, LcOptions};

use crate::dynamics::backward::{backward_cycle, BackwardRegion, BackwardSettings};
use crate::maps::backward_whirl::{backward_cell, BarthaMass};
use crate::maps::synchronous::sync_cell;
use crate::maps::torsion::{torsion_cell_planned, TorsionOptions};
use crate::maps::torsion_continuation::RowPlan;
use crate::maps::{Grid, MapBase, MAX_CELLS};
use rayon::prelude::*;
use std::fmt;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Everything that determines a map's cells.
#[derive(Clone, Debug, PartialEq)]
pub struct MapRequest {
    /// The kind.
    pub kind: MapKind,
    /// Fixed parameters and friction family (`omega`, `mu_o` set per cell).
    pub base: MapBase,
    /// Drive speeds, ascending (the map's abscissa).
    pub omega: Vec<f64>,
    /// Friction coefficients `mu_o`, ascending (the ordinate).
    pub mu_o: Vec<f64>,
    /// forward-whirl-torsion: what to compute per cell.
    pub torsion: TorsionOptions,
    /// backward-whirl-bound: the mass of Eq. (28) that decides the region.
    pub bartha_mass: BarthaMass,
    /// backward kinds: `M/(M+m)` in Eq. (28) (Table 1: 0.9).
    pub mass_ratio: f64,
    /// backward-whirl: the steady-cycle settings.
    pub backward: BackwardSettings,
    /// forward-whirl-torsion with [`crate::maps::torsion_continuation::LcMethod::Continuation`]:
    /// the continuation's plan of each mu_o row (index `j` for `mu_o[j]`;
    /// [`crate::maps::torsion_continuation::row_plans`]). Empty: every Hopf-unstable cell
    /// is simulated.
    pub plans: Vec<RowPlan>,
}

/// Why a map was not computed.
#[derive(Clone, Debug, PartialEq)]
pub enum MapError {
    /// A bad axis or grid (the message names `omega` or `mu_o` and the rule).
    Grid(String),
    /// Parameters that fail validation at a corner of the grid.
    Params(crate::ParamError),
    /// A bad option (the message names it and its valid range).
    Option(String),
    /// Stopped by the cancellation flag or the progress callback after `done` cells.
    Cancelled {
        /// Cells finished when it stopped.
        done: usize,
    },
}

impl fmt::Display for MapError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MapError::Grid(m) | MapError::Option(m) => f.write_str(m),
            MapError::Params(e) => write!(f, "{e}"),
            MapError::Cancelled { done } => write!(f, "map cancelled after {done} cells"),
        }
    }
}

impl std::error::Error for MapError {}

fn check_axis(v: &[f64], name: &str) -> Result<(), MapError> {
    if v.is_empty() {
        return Err(MapError::Grid(format!(
            "{name} must have at least one value"
        )));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(MapError::Grid(format!(
            "{name} values must be finite, got {x}"
        )));
    }
    if let Some(w) = v.windows(2).find(|w| w[1] <= w[0]) {
        return Err(MapError::Grid(format!(
            "{name} values must be strictly ascending, got {} then {}",
            w[0], w[1]
        )));
    }
    Ok(())
}

impl MapRequest {
    /// A checked request with the default options (torsion: limit cycles and compliant
    /// stator on; Eq. (28) with the rotor mass and `M/(M+m) = 0.9`; backward-whirl's
    /// default settings). The axes must be finite and strictly ascending, with at most
    /// [`MAX_CELLS`] cells; the parameters must validate at the grid's corners (except for
    /// backward-whirl-bound, which uses only `zeta_b` and `R/delta`).
    pub fn new(
        kind: MapKind,
        base: MapBase,
        omega: Vec<f64>,
        mu_o: Vec<f64>,
    ) -> Result<MapRequest, MapError> {
        check_axis(&omega, "omega")?;
        check_axis(&mu_o, "mu_o")?;
        if omega
            .len()
            .checked_mul(mu_o.len())
            .is_none_or(|n| n > MAX_CELLS)
        {
            return Err(MapError::Grid(format!(
                "{} x {} cells is more than the {MAX_CELLS} a map allows",
                omega.len(),
                mu_o.len()
            )));
        }
        if kind != MapKind::BackwardWhirlBound {
            for &w in &[omega[0], omega[omega.len() - 1]] {
                for &m in &[mu_o[0], mu_o[mu_o.len() - 1]] {
                    base.at(w, m).validate().map_err(MapError::Params)?;
                }
            }
        }
        Ok(MapRequest {
            kind,
            base,
            omega,
            mu_o,
            torsion: TorsionOptions::default(),
            bartha_mass: BarthaMass::Rotor,
            mass_ratio: 0.9,
            backward: BackwardSettings::default(),
            plans: Vec::new(),
        })
    }

    /// The request on a [`Grid`] (already checked) with the default options.
    pub fn on_grid(kind: MapKind, base: MapBase, grid: &Grid) -> MapRequest {
        MapRequest {
            kind,
            base,
            omega: grid.omega.values(),
            mu_o: grid.mu_o.values(),
            torsion: TorsionOptions::default(),
            bartha_mass: BarthaMass::Rotor,
            mass_ratio: 0.9,
            backward: BackwardSettings::default(),
            plans: Vec::new(),
        }
    }

    /// Fill [`MapRequest::plans`] where the request asks for the continuation's decision
    /// (forward-whirl-torsion with limit cycles and
    /// [`crate::maps::torsion_continuation::LcMethod::Continuation`]): one plan per mu_o row,
    /// in parallel. Otherwise the plans are left empty (every Hopf-unstable cell simulated).
    pub fn plan_rows(&mut self) {
        self.plan_rows_until(None);
    }

    /// [`MapRequest::plan_rows`], stopped between rows once `cancel` is set: false if it
    /// was (the plans are then left empty).
    pub fn plan_rows_until(&mut self, cancel: Option<&AtomicBool>) -> bool {
        use crate::maps::column_coexistence::column_coexistence_until;
        use crate::maps::column_walk::column_walks;
        use crate::maps::torsion_continuation::{row_plan, LcMethod};
        if self.kind != MapKind::ForwardWhirlTorsion
            || !self.torsion.limit_cycles
            || self.torsion.method != LcMethod::Continuation
        {
            return true;
        }
        let (base, omega) = (&self.base, &self.omega);
        let plans: Option<Vec<RowPlan>> = self
            .mu_o
            .par_iter()
            .map(|&m| {
                (!cancel.is_some_and(|c| c.load(Ordering::Relaxed)))
                    .then(|| row_plan(base, m, omega))
            })
            .collect();
        match plans {
            Some(mut p) => {
                if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                    return false;
                }
                column_walks(base, omega, &self.mu_o, &mut p);
                if !column_coexistence_until(base, omega, &self.mu_o, &mut p, cancel) {
                    return false;
                }
                self.plans = p;
                true
            }
            None => false,
        }
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.omega.len() * self.mu_o.len()
    }

    /// Whether there are no cells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `(Omega, mu_o)` of cell `k` (row-major, Omega fastest: `k = j n_omega + i`).
    pub fn coords(&self, k: usize) -> (f64, f64) {
        let n = self.omega.len();
        (self.omega[k % n], self.mu_o[k / n])
    }

    /// Evaluate cell `k`. A cell that cannot be evaluated is a [`MapCell::Error`] naming
    /// the stage and why (its message on one line); a panic in an analysis is caught and
    /// becomes one too (`panic: ...`).
    pub fn cell(&self, k: usize) -> MapCell {
        let (w, m) = self.coords(k);
        let plan = self.plans.get(k / self.omega.len());
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.cell_at(w, m, plan)))
            .unwrap_or_else(|p| Err(panic_message(p)));
        r.unwrap_or_else(|msg| MapCell::error(w, m, msg.replace(['\n', '\r'], " ")))
    }

    fn cell_at(&self, w: f64, m: f64, plan: Option<&RowPlan>) -> Result<MapCell, String> {
        let valid = || {
            self.base
                .at(w, m)
                .validate()
                .map_err(|e| format!("parameters: {e}"))
        };
        Ok(match self.kind {
            MapKind::ForwardWhirl => {
                valid()?;
                MapCell::Sync(SyncRow::of(&sync_cell(&self.base, w, m)))
            }
            MapKind::ForwardWhirlTorsion => {
                let c = torsion_cell_planned(&self.base, w, m, &self.torsion, plan)
                    .map_err(|e| e.to_string())?;
                MapCell::Torsion(TorsionRow::of(&c))
            }
            MapKind::BackwardWhirlBound => {
                let p = self.base.params;
                let c = backward_cell(
                    p.zeta_b,
                    p.r_over_delta,
                    self.mass_ratio,
                    self.bartha_mass,
                    w,
                    m,
                );
                MapCell::Bound(BoundRow::of(&c))
            }
            MapKind::BackwardWhirl => {
                valid()?;
                // Newton after a short transient, accepted by the capture test (issue 13).
                let bs = BackwardSettings {
                    capture: true,
                    ..self.backward
                };
                let c = backward_cycle(&self.base.at(w, m), &bs);
                if c.region == BackwardRegion::Error {
                    return Err(c.error.unwrap_or_else(|| "integration failed".to_string()));
                }
                MapCell::Backward(BackwardRow::of(w, m, &c))
            }
        })
    }
}

/// The message of a caught panic, `panic: ...`.
pub fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        format!("panic: {s}")
    } else if let Some(s) = p.downcast_ref::<String>() {
        format!("panic: {s}")
    } else {
        "panic".into()
    }
}

/// Progress and cancellation of [`compute_map`].
#[derive(Clone, Copy, Default)]
pub struct Control<'a> {
    /// Called after each finished cell with `(cells done, cells in all)`, from worker
    /// threads; returning `false` stops the map (as the flag does).
    pub progress: Option<&'a (dyn Fn(usize, usize) -> bool + Sync)>,
    /// Set (from any thread, e.g. a Ctrl-C handler) to stop the map: cells not yet started
    /// are skipped and [`compute_map`] returns [`MapError::Cancelled`].
    pub cancel: Option<&'a AtomicBool>,
}

/// A computed map.
#[derive(Clone, Debug, PartialEq)]
pub struct MapResult {
    /// The kind.
    pub kind: MapKind,
    /// The drive speeds.
    pub omega: Vec<f64>,
    /// The `mu_o` values.
    pub mu_o: Vec<f64>,
    /// The cells, row-major with Omega fastest (cell `j * omega.len() + i` is
    /// `(omega[i], mu_o[j])`).
    pub cells: Vec<MapCell>,
    /// Regions, counts (`digest.counts`) and failures.
    pub digest: MapDigest,
    /// The boundary curves.
    pub curves: MapCurves,
}

/// Compute a whole map (see the module doc). The result does not depend on the number of
/// threads: each cell is computed on its own.
pub fn compute_map(req: &MapRequest, control: &Control) -> Result<MapResult, MapError> {
    let n = req.len();
    let done = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let stopped = |flag: &AtomicBool| flag.load(Ordering::Relaxed);
    let cells: Option<Vec<MapCell>> = (0..n)
        .into_par_iter()
        .map(|k| {
            if stopped(&stop) || control.cancel.is_some_and(stopped) {
                stop.store(true, Ordering::Relaxed);
                return None;
            }
            let c = req.cell(k);
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(p) = control.progress {
                if !p(d, n) {
                    stop.store(true, Ordering::Relaxed);
                }
            }
            Some(c)
        })
        .collect();
    let cells = cells.ok_or(MapError::Cancelled {
        done: done.load(Ordering::Relaxed),
    })?;
    let mut digest = MapDigest::new(req.kind, n);
    for c in &cells {
        digest.push(c);
    }
    let curves = MapCurves::compute(req, &digest);
    Ok(MapResult {
        kind: req.kind,
        omega: req.omega.clone(),
        mu_o: req.mu_o.clone(),
        cells,
        digest,
        curves,
    })
}

#[cfg(test)]
mod tests;
