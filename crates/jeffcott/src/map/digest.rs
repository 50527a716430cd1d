//! What a map's summary, boundary curves and picture need from its cells, gathered cell by
//! cell in cell order: the region of each cell as a byte, the few numbers of each cell the
//! curves need (torsion: the primary root's `max Re lambda` where `F_n > 0`, for the Hopf
//! bisection; whether the compliant stator is stable, for the hatching), counts, and the
//! first failures. A front end that streams a map's rows to a file keeps only this, never
//! the rows: for 2.56 M torsion cells it is about 50 MB.

use super::cells::{MapCell, MapKind};
use serde::Serialize;
use std::collections::BTreeMap;

/// A failed cell, as listed in a summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Failure {
    /// The cell's index (row-major, Omega fastest).
    pub index: usize,
    /// Drive speed.
    pub omega: f64,
    /// Friction coefficient.
    pub mu_o: f64,
    /// Why it failed.
    pub error: String,
}

/// The slowest backward-whirl cell (most accepted steps; the last such cell on ties).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Slowest {
    /// Its index.
    pub index: usize,
    /// Drive speed.
    pub omega: f64,
    /// Friction coefficient.
    pub mu_o: f64,
    /// Accepted steps.
    pub steps: u64,
    /// Section returns.
    pub returns: usize,
}

/// How many failures a digest lists (all are counted).
pub const FAILURES_LISTED: usize = 20;

/// The digest of a map's cells (see the module doc). Push the cells in index order.
#[derive(Clone, Debug, PartialEq)]
pub struct MapDigest {
    /// The kind.
    pub kind: MapKind,
    /// Region of each cell: its index in [`MapKind::regions`], or that list's length for
    /// `error`.
    pub region: Vec<u8>,
    /// Cells per region name (`error` included when any failed).
    pub counts: BTreeMap<&'static str, u64>,
    /// Number of failed cells.
    pub failure_count: usize,
    /// The first [`FAILURES_LISTED`] failed cells.
    pub failures: Vec<Failure>,
    /// forward-whirl-torsion: `max_re` of the primary root where its `F_n > 0`, per cell.
    pub hopf_re: Vec<Option<f64>>,
    /// forward-whirl-torsion: whether the compliant stator is stable, per cell.
    pub compliant_stable: Vec<bool>,
    /// forward-whirl-torsion: whether a stable cycle in contact coexists with the cell's
    /// lift-off (`coexisting_cycle` true), per cell.
    pub coexisting: Vec<bool>,
    /// forward-whirl-torsion: `coexisting_cycle` counts (`true`, `false`; empty not counted).
    pub coexisting_counts: (u64, u64),
    /// forward-whirl-torsion: `lc_status` counts (decisions made only).
    pub lc_status: BTreeMap<&'static str, u64>,
    /// forward-whirl-torsion: cells whose compliant whirl was found.
    pub compliant_computed: usize,
    /// forward-whirl-torsion: smallest and largest `compliant_max_re` of those
    /// (`(inf, -inf)` for none).
    pub compliant_max_re_range: (f64, f64),
    /// backward-whirl: steady-state status counts (good cells).
    pub steady_status: BTreeMap<&'static str, u64>,
    /// backward-whirl: the largest `mu_o` of a stick-slip cell (NaN for none).
    pub max_stick_slip_mu: f64,
    /// backward-whirl: the slowest good cell.
    pub slowest: Option<Slowest>,
    /// backward-whirl: section points per period of each cell's cycle (0 for a failed
    /// cell), for [`super::backward_coexistence`].
    pub period: Vec<u32>,
}

impl MapDigest {
    /// An empty digest for a map of `n_cells` cells (the capacity reserved).
    pub fn new(kind: MapKind, n_cells: usize) -> MapDigest {
        let torsion = kind == MapKind::ForwardWhirlTorsion;
        MapDigest {
            kind,
            region: Vec::with_capacity(n_cells),
            counts: BTreeMap::new(),
            failure_count: 0,
            failures: Vec::new(),
            hopf_re: Vec::with_capacity(if torsion { n_cells } else { 0 }),
            compliant_stable: Vec::with_capacity(if torsion { n_cells } else { 0 }),
            coexisting: Vec::with_capacity(if torsion { n_cells } else { 0 }),
            coexisting_counts: (0, 0),
            lc_status: BTreeMap::new(),
            compliant_computed: 0,
            compliant_max_re_range: (f64::INFINITY, f64::NEG_INFINITY),
            steady_status: BTreeMap::new(),
            max_stick_slip_mu: f64::NAN,
            slowest: None,
            period: Vec::new(),
        }
    }

    /// Number of cells pushed.
    pub fn len(&self) -> usize {
        self.region.len()
    }

    /// Whether no cell was pushed.
    pub fn is_empty(&self) -> bool {
        self.region.is_empty()
    }

    /// The region names, in the order of [`MapDigest::region`]'s indices (`error` last).
    pub fn region_names(&self) -> Vec<&'static str> {
        let mut v = self.kind.regions();
        v.push("error");
        v
    }

    /// Add the next cell (index [`MapDigest::len`]).
    pub fn push(&mut self, cell: &MapCell) {
        let k = self.len();
        let name = cell.region_name();
        let names = self.kind.regions();
        let ri = names.iter().position(|n| *n == name).unwrap_or(names.len());
        self.region.push(ri as u8);
        *self.counts.entry(name).or_default() += 1;
        if let MapCell::Error(e) = cell {
            self.failure_count += 1;
            if self.failures.len() < FAILURES_LISTED {
                self.failures.push(Failure {
                    index: k,
                    omega: e.omega,
                    mu_o: e.mu_o,
                    error: e.message.clone(),
                });
            }
        }
        match self.kind {
            MapKind::ForwardWhirlTorsion => self.push_torsion(cell),
            MapKind::BackwardWhirl => self.push_backward(k, cell),
            _ => {}
        }
    }

    fn push_torsion(&mut self, cell: &MapCell) {
        let MapCell::Torsion(r) = cell else {
            self.hopf_re.push(None);
            self.compliant_stable.push(false);
            self.coexisting.push(false);
            return;
        };
        self.hopf_re.push((r.f_n > 0.0).then_some(r.max_re));
        self.compliant_stable.push(r.stable_compliant);
        self.coexisting.push(r.coexisting_cycle == Some(true));
        match r.coexisting_cycle {
            Some(true) => self.coexisting_counts.0 += 1,
            Some(false) => self.coexisting_counts.1 += 1,
            None => {}
        }
        if r.lc_status != super::cells::LcStatus::None {
            *self.lc_status.entry(r.lc_status.name()).or_default() += 1;
        }
        if !r.compliant_f_n.is_nan() {
            self.compliant_computed += 1;
            let (lo, hi) = self.compliant_max_re_range;
            self.compliant_max_re_range = (lo.min(r.compliant_max_re), hi.max(r.compliant_max_re));
        }
    }

    fn push_backward(&mut self, k: usize, cell: &MapCell) {
        let MapCell::Backward(r) = cell else {
            self.period.push(0);
            return;
        };
        self.period.push(r.period.min(u32::MAX as usize) as u32);
        *self.steady_status.entry(r.status.name()).or_default() += 1;
        if r.region == crate::dynamics::backward::BackwardRegion::StickSlip {
            self.max_stick_slip_mu = self.max_stick_slip_mu.max(r.mu_o);
        }
        if self.slowest.is_none_or(|s| r.steps >= s.steps) {
            self.slowest = Some(Slowest {
                index: k,
                omega: r.omega,
                mu_o: r.mu_o,
                steps: r.steps,
                returns: r.returns,
            });
        }
    }
}
