//! Steady-state maps over the (Omega, mu_o) plane: where forward and backward whirl exist
//! and are stable (the paper's Figs. 3, 5, 6 and 8), as values.
//!
//! - [`grid`]: the parameter grid and the parallel sweep (rayon; the result is in grid
//!   order whatever the thread count, so output is identical with 1 or many threads);
//! - [`synchronous`]: forward synchronous whirl without torsion, Eqs. (22)-(24) (Fig. 3);
//! - [`boundaries`]: the lift-off lines `F_n = 0` and the fold curve `|A| = 1` of Eq. (24),
//!   solved directly rather than read off a grid;
//! - [`backward_whirl`]: Bartha's pure-stick bound, Eqs. (25)-(28) (Fig. 5);
//! - [`torsion`]: forward whirl with torsion, Eqs. (29)-(35) (Figs. 6, 8), classified with
//!   the rigid model's eigenvalues, the [`limit_cycle`] decision at Hopf-unstable points,
//!   and the compliant-stator stability of the same whirl;
//! - [`torsion_continuation`]: the same decision from continued cycle branches per `mu_o`
//!   row where that is rigorous, and the coexistence of stable cycles with lift-off;
//! - [`unstable_manifold`]: the growth of the perturbed equilibrium in closed form, on the
//!   equilibrium's second-order unstable manifold, where the decision's integration starts;
//! - [`steady_newton`]: an independent Newton solve of the rigid model's steady equations
//!   from several starts, to check the closed forms.

pub mod backward_whirl;
pub mod boundaries;
pub mod column_coexistence;
pub mod column_walk;
pub mod grid;
pub mod limit_cycle;
pub mod steady_newton;
pub mod synchronous;
pub mod torsion;
pub mod torsion_continuation;
pub mod unstable_manifold;

pub use grid::{sweep, Grid, GridAxis, GridError, Spacing, MAX_CELLS};

use crate::friction::FrictionLaw;
use crate::params::Params;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Why one cell of a sweep could not be evaluated: the stage that failed (`parameters`,
/// `rigid-model eigenvalues`, `limit-cycle decision`, ...) and the message (a solver's
/// step size underflow, NaN or step limit). Sweeps record it in the cell's row and go on.
#[derive(Clone, Debug, PartialEq)]
pub struct CellError {
    /// What was being computed.
    pub stage: &'static str,
    /// Why it failed.
    pub message: String,
}

impl CellError {
    /// An error of `stage`.
    pub fn new(stage: &'static str, message: impl Into<String>) -> Self {
        CellError {
            stage,
            message: message.into(),
        }
    }
}

impl fmt::Display for CellError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.stage, self.message)
    }
}

impl std::error::Error for CellError {}

/// How the cubic law's minimum `mu_m` follows `mu_o` across a map.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MuM {
    /// `mu_m = mu_o / ratio` (the paper's figures: ratio 1.5).
    Ratio(f64),
    /// The same `mu_m` in every cell (cells with `mu_o < mu_m` are invalid).
    Fixed(f64),
}

/// The friction law of a map as a family in `mu_o`, the map's ordinate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "kebab-case")]
pub enum LawFamily {
    /// Eq. (18) with the cell's `mu_o`.
    Coulomb,
    /// Eq. (19) with the cell's `mu_o`, a fixed `v_m` (m/s) and `mu_m` per [`MuM`].
    Cubic {
        /// Speed of the minimum, m/s.
        v_m: f64,
        /// The minimum coefficient.
        mu_m: MuM,
    },
}

impl LawFamily {
    /// The law at `mu_o`.
    pub fn law(&self, mu_o: f64) -> FrictionLaw {
        match *self {
            LawFamily::Coulomb => FrictionLaw::Coulomb { mu_o },
            LawFamily::Cubic { v_m, mu_m } => FrictionLaw::Cubic {
                mu_o,
                v_m,
                mu_m: match mu_m {
                    MuM::Ratio(r) => mu_o / r,
                    MuM::Fixed(m) => m,
                },
            },
        }
    }

    /// The family of the given law: Coulomb, or cubic with `mu_m` held in the same ratio
    /// to `mu_o` as in `law` (the paper's convention `mu_m = mu_o / 1.5`).
    pub fn of(law: &FrictionLaw) -> Self {
        match *law {
            FrictionLaw::Coulomb { .. } => LawFamily::Coulomb,
            FrictionLaw::Cubic { mu_o, mu_m, v_m } => LawFamily::Cubic {
                v_m,
                mu_m: if mu_o > 0.0 && mu_m > 0.0 {
                    MuM::Ratio(mu_o / mu_m)
                } else {
                    MuM::Fixed(mu_m)
                },
            },
        }
    }

    /// Short name, `coulomb` or `cubic`.
    pub fn name(&self) -> &'static str {
        match self {
            LawFamily::Coulomb => "coulomb",
            LawFamily::Cubic { .. } => "cubic",
        }
    }
}

/// A map's fixed parameters: everything but `(Omega, mu_o)`, which the grid sets.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapBase {
    /// The parameters (their `omega` and `mu_o` are replaced cell by cell).
    pub params: Params,
    /// How the law follows `mu_o`.
    pub family: LawFamily,
}

impl MapBase {
    /// The base with the friction family read off the parameters' own law.
    pub fn new(params: Params) -> Self {
        MapBase {
            family: LawFamily::of(&params.friction.law),
            params,
        }
    }

    /// The parameters of one cell (not validated: callers validate once per cell).
    pub fn at(&self, omega: f64, mu_o: f64) -> Params {
        let mut p = self.params;
        p.omega = omega;
        p.friction.law = self.family.law(mu_o);
        p
    }

    /// The parameters of the corner cells checked: the first error names the parameter.
    pub fn validate(&self, grid: &Grid) -> Result<(), crate::ParamError> {
        for &w in &[grid.omega.start, grid.omega.stop] {
            for &m in &[grid.mu_o.start, grid.mu_o.stop] {
                self.at(w, m).validate()?;
            }
        }
        Ok(())
    }
}
