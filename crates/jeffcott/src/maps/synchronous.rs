//! Forward synchronous whirl without torsion (Section 3.1, Fig. 3): for one
//! `(Omega, mu_o)`, Eq. (24), both roots of Eq. (23), which root is stable (from the
//! eigenvalues of the linearised rigid-contact model, not assumed) and its normal force
//! (Eq. 22a).

use super::MapBase;
use crate::forward_whirl::{existence_argument, forward_mu, forward_whirl_states};
use crate::forward_whirl::{rigid_stability_no_torsion, ForwardWhirl};
use serde::Serialize;

/// The regions of the forward-whirl map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SyncRegion {
    /// Eq. (24) fails: no synchronous whirl in contact (or invalid parameters).
    NoSolution,
    /// Eq. (24) holds but the stable root has `F_n <= 0`: the rotor would lift off.
    LiftOff,
    /// A stable root with `F_n > 0`: forward synchronous whirl in contact.
    ForwardWhirl,
    /// Eq. (24) holds but neither root is stable (does not occur for Table 1's groups).
    Unstable,
}

impl SyncRegion {
    /// Every region, in index order.
    pub const ALL: [SyncRegion; 4] = [
        SyncRegion::NoSolution,
        SyncRegion::LiftOff,
        SyncRegion::ForwardWhirl,
        SyncRegion::Unstable,
    ];

    /// The name used in files.
    pub fn name(&self) -> &'static str {
        match self {
            SyncRegion::NoSolution => "no-solution",
            SyncRegion::LiftOff => "lift-off",
            SyncRegion::ForwardWhirl => "forward-whirl",
            SyncRegion::Unstable => "unstable",
        }
    }
}

/// One root of Eq. (23) with its linear stability.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SyncRoot {
    /// The steady state.
    pub whirl: ForwardWhirl,
    /// Largest real part of the 2x2 rigid-model eigenvalues (stable when negative).
    pub max_re: f64,
}

/// One cell of the forward-whirl map.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SyncCell {
    /// Drive speed.
    pub omega: f64,
    /// Zero-speed friction coefficient.
    pub mu_o: f64,
    /// Friction coefficient at the forward slip speed `v = v_scale Omega (R/delta + 1)`.
    pub mu: f64,
    /// Eq. (24)'s argument `A`; the whirl exists where `|A| < 1`.
    pub arg: f64,
    /// The roots (0 or 2), in branch order (`psi = phi + asin A`, then `phi + pi - asin A`).
    pub roots: Vec<SyncRoot>,
    /// Index into `roots` of the stable root, if any.
    pub stable: Option<usize>,
    /// The region.
    pub region: SyncRegion,
}

impl SyncCell {
    /// The stable root, if any.
    pub fn stable_root(&self) -> Option<&SyncRoot> {
        self.stable.map(|i| &self.roots[i])
    }
}

/// Evaluate one cell. Invalid parameters give `no-solution` with NaN quantities.
pub fn sync_cell(base: &MapBase, omega: f64, mu_o: f64) -> SyncCell {
    let p = base.at(omega, mu_o);
    if p.validate().is_err() {
        return SyncCell {
            omega,
            mu_o,
            mu: f64::NAN,
            arg: f64::NAN,
            roots: Vec::new(),
            stable: None,
            region: SyncRegion::NoSolution,
        };
    }
    let mu = forward_mu(&p);
    let arg = existence_argument(&p);
    let roots: Vec<SyncRoot> = forward_whirl_states(&p, false)
        .into_iter()
        .map(|w| SyncRoot {
            max_re: rigid_stability_no_torsion(&p, &w).max_re(),
            whirl: w,
        })
        .collect();
    // The stable root: negative spectral abscissa; of two (never seen), the more stable.
    let stable = roots
        .iter()
        .enumerate()
        .filter(|(_, r)| r.max_re < 0.0)
        .min_by(|a, b| a.1.max_re.total_cmp(&b.1.max_re))
        .map(|(i, _)| i);
    let region = if roots.is_empty() {
        SyncRegion::NoSolution
    } else {
        match stable {
            None => SyncRegion::Unstable,
            Some(i) if roots[i].whirl.f_n > 0.0 => SyncRegion::ForwardWhirl,
            Some(_) => SyncRegion::LiftOff,
        }
    };
    SyncCell {
        omega,
        mu_o,
        mu,
        arg,
        roots,
        stable,
        region,
    }
}
