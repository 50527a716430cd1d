//! Coexistence in the backward-whirl map (Fig. 9): where a row's cells show the signs of
//! period doubling (a stick-slip cycle of more than one section point per period, or no
//! steady state by the cap), the row's cascade of period doublings is continued
//! ([`crate::continuation::backward::cascade`]) and the cells whose `Omega` lies in one of
//! its coexistence intervals are marked: there two distinct stable cycles exist, and the
//! cell's one start found one of them.
//!
//! The row's branch starts at a cell above every such cell whose rolling start reached a
//! period-1 cycle in contact (pure stick or stick-slip, one section point), so the period-1
//! branch the cascade needs is the one the map saw: the lowest such cell, or up to
//! [`HEADROOM`] cells higher while they are period-1 cells too (every branch stays within
//! the row's range, and a doubled branch born subcritically below the start must reach its
//! fold inside it). It runs down to the cell below the lowest such cell (or the row's first
//! cell), the branches ending earlier where they lift off. A row without such cells, or without a period-1 cell above them, is not
//! continued (its cells are not marked: `false` means "not found", not "proved absent").

use super::digest::MapDigest;
use crate::continuation::backward::cascade::{backward_cascade, Coexistence};
use crate::continuation::periodic::rigid::CycleParam;
use crate::dynamics::backward::BackwardRegion;
use crate::maps::MapBase;
use rayon::prelude::*;
use serde::Serialize;

/// Doublings followed per row.
pub const ROW_DEPTH: usize = 2;

/// Branches per row at most.
pub const ROW_BRANCHES: usize = 16;

/// Period-1 cells above the first one over the signs of doubling where the row's branch
/// may start (module doc).
pub const HEADROOM: usize = 2;

/// Whether `--coexistence` applies to a map of `kind` with friction `sign`: the
/// backward-whirl map with exact friction (the cascade continues the set-valued law's
/// cycles). The errors name `--coexistence`.
pub fn check_applies(kind: super::MapKind, sign: crate::SignModel) -> Result<(), String> {
    if kind != super::MapKind::BackwardWhirl {
        return Err("--coexistence applies to map backward-whirl only".into());
    }
    if sign != crate::SignModel::Exact {
        return Err(
            "--coexistence needs exact friction (--friction-mode exact, the default): the \
             cascade continues the cycles of the set-valued law"
                .into(),
        );
    }
    Ok(())
}

/// One continued row.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RowCoexistence {
    /// The row's `mu_o`.
    pub mu_o: f64,
    /// The range continued, from the period-1 start down.
    pub range: (f64, f64),
    /// The coexistence intervals (`from`, `to`, `turns`, segment indices).
    pub intervals: Vec<Coexistence>,
    /// Branches computed.
    pub branches: usize,
    /// Why the row's cascade failed, or its PDs not switched at.
    pub failures: Vec<String>,
}

/// The range `(A, B)` continued along row `j` (module doc), or `None`.
pub fn row_range(d: &MapDigest, omega: &[f64], j: usize) -> Option<(f64, f64)> {
    let n = omega.len();
    let names = d.kind.regions();
    let region = |i: usize| names.get(d.region[j * n + i] as usize).copied();
    let period = |i: usize| d.period[j * n + i];
    let stick_slip = BackwardRegion::StickSlip.name();
    let signs: Vec<usize> = (0..n)
        .filter(|&i| {
            let r = region(i);
            (r == Some(stick_slip) && period(i) > 1)
                || r == Some(BackwardRegion::Unconverged.name())
        })
        .collect();
    let (&lo, &hi) = (signs.first()?, signs.last()?);
    let contact = [BackwardRegion::PureStick.name(), stick_slip];
    let one = |i: usize| region(i).is_some_and(|r| contact.contains(&r)) && period(i) == 1;
    let a = (hi + 1..n).find(|&i| one(i))?;
    // Headroom: up to HEADROOM more period-1 cells above, so that a doubled branch born
    // subcritically below the start can reach its fold inside the bounds.
    let top = (a..n.min(a + 1 + HEADROOM))
        .take_while(|&i| one(i))
        .last()
        .unwrap_or(a);
    let b = lo.saturating_sub(1);
    Some((omega[top], omega[b]))
}

/// Continue every row with signs of doubling (in parallel) and mark its cells in
/// coexistence intervals in `d.coexisting` (`d.coexisting_counts`: marked, and the other
/// cells of the continued rows). Returns the continued rows.
pub fn mark_coexistence(
    base: &MapBase,
    omega: &[f64],
    mu_o: &[f64],
    d: &mut MapDigest,
) -> Vec<RowCoexistence> {
    let set = crate::options::ContinuationOptions {
        max_points: Some(400),
        ..Default::default()
    }
    .cycle_settings()
    .expect("default settings");
    let n = omega.len();
    let rows: Vec<RowCoexistence> = (0..mu_o.len())
        .into_par_iter()
        .filter_map(|j| {
            let range = row_range(d, omega, j)?;
            let m = mu_o[j];
            let mut p = base.at(range.0, m);
            p.friction.sign = crate::SignModel::Exact;
            Some(
                match backward_cascade(&p, CycleParam::Omega, range, ROW_DEPTH, &set, ROW_BRANCHES)
                {
                    Ok(c) => RowCoexistence {
                        mu_o: m,
                        range,
                        intervals: c.coexistence.clone(),
                        branches: c.branches.len(),
                        failures: c
                            .failures
                            .iter()
                            .map(|f| format!("PD at {}: {}", f.at, f.reason))
                            .collect(),
                    },
                    Err(e) => RowCoexistence {
                        mu_o: m,
                        range,
                        intervals: Vec::new(),
                        branches: 0,
                        failures: vec![e],
                    },
                },
            )
        })
        .collect();
    d.coexisting = vec![false; d.region.len()];
    d.coexisting_counts = (0, 0);
    for r in &rows {
        let j = mu_o
            .iter()
            .position(|&m| m == r.mu_o)
            .expect("a row of the grid");
        for (i, &w) in omega.iter().enumerate() {
            let inside = r.intervals.iter().any(|x| w >= x.from && w <= x.to);
            d.coexisting[j * n + i] = inside;
            if inside {
                d.coexisting_counts.0 += 1;
            } else {
                d.coexisting_counts.1 += 1;
            }
        }
    }
    rows
}
