//! A map's cells as typed values: one struct per map kind with the fields of its
//! `map.csv` row (named as the columns), and [`MapCell`], the cell of any kind or a failed
//! cell.
//!
//! The rows are built from the per-cell analyses ([`crate::maps::synchronous::sync_cell`],
//! [`crate::maps::torsion::torsion_cell`], [`crate::maps::backward_whirl::backward_cell`],
//! [`crate::dynamics::backward::backward_cycle`]) without any arithmetic of their own, so
//! every number is the analysis's value bit for bit. [`MapCell::fields`] lists the values in
//! column order as [`Field`]s (a front end formats them: the command line writes numbers
//! as the shortest decimal that reads back as the same `f64`); [`MapCell::from_fields`]
//! reads such a row back (a checkpoint, a shard), exactly, since every number is written in
//! round-trip form.

use crate::dynamics::backward::{BackwardCycle, BackwardRegion};
use crate::dynamics::SteadyKind;
use crate::maps::backward_whirl::BackwardCell;
use crate::maps::limit_cycle::CycleOutcome;
use crate::maps::synchronous::{SyncCell, SyncRegion};
use crate::maps::torsion::{stable_compliant, TorsionCell, TorsionRegion};
use serde::{Deserialize, Serialize};

/// The kinds of map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MapKind {
    /// Forward synchronous whirl without torsion (Fig. 3, Eqs. 22-24).
    ForwardWhirl,
    /// Forward whirl with torsion: stability, Hopf, lift-off or limit cycle (Figs. 6, 8).
    ForwardWhirlTorsion,
    /// Bartha's pure-stick backward-whirl bound, Eq. (28) (Fig. 5).
    BackwardWhirlBound,
    /// Backward whirl with torsion by integration to the steady cycle (Fig. 9).
    BackwardWhirl,
}

/// Columns of map.csv for forward-whirl.
pub const SYNC_COLUMNS: &[&str] = &[
    "omega",
    "mu_o",
    "region",
    "mu",
    "arg24",
    "n_roots",
    "gamma_o_0",
    "f_n_0",
    "max_re_0",
    "gamma_o_1",
    "f_n_1",
    "max_re_1",
    "stable_root",
    "gamma_o_stable",
    "f_n_stable",
    "error",
];

/// Columns of map.csv for forward-whirl-torsion.
pub const TORSION_COLUMNS: &[&str] = &[
    "omega",
    "mu_o",
    "region",
    "mu",
    "arg24",
    "n_roots",
    "primary_root",
    "gamma_o",
    "theta_o",
    "f_n",
    "max_re",
    "leading_im",
    "gamma_o_other",
    "theta_o_other",
    "f_n_other",
    "max_re_other",
    "lc_status",
    "lc_t_end",
    "lc_f_n_min",
    "lc_amplitude",
    "lc_period",
    "coexisting_cycle",
    "stable_compliant",
    "compliant_f_n",
    "compliant_max_re",
    "compliant_leading_im",
    "error",
];

/// Columns of map.csv for backward-whirl-bound.
pub const BOUND_COLUMNS: &[&str] = &[
    "omega",
    "mu_o",
    "region",
    "omega_stick_rotor",
    "omega_stick_total",
    "stick_rotor",
    "stick_total",
    "error",
];

/// Columns of map.csv for backward-whirl.
pub const BACKWARD_COLUMNS: &[&str] = &[
    "omega",
    "mu_o",
    "region",
    "period",
    "cycle_time",
    "period_drive",
    "stick_fraction",
    "stick_intervals",
    "f_n_min",
    "v_rel_max",
    "theta_mean",
    "theta_amplitude",
    "whirl_ratio",
    "t_end",
    "returns",
    "steps",
    "newton",
    "status",
    "error",
];

/// The columns whose values are words, not numbers (every other column is a number, empty
/// in a failed cell).
pub const TEXT_COLUMNS: &[&str] = &["region", "lc_status", "coexisting_cycle", "status", "error"];

impl MapKind {
    /// Every kind.
    pub const ALL: [MapKind; 4] = [
        MapKind::ForwardWhirl,
        MapKind::ForwardWhirlTorsion,
        MapKind::BackwardWhirlBound,
        MapKind::BackwardWhirl,
    ];

    /// The name on the command line and in files.
    pub fn name(&self) -> &'static str {
        match self {
            MapKind::ForwardWhirl => "forward-whirl",
            MapKind::ForwardWhirlTorsion => "forward-whirl-torsion",
            MapKind::BackwardWhirlBound => "backward-whirl-bound",
            MapKind::BackwardWhirl => "backward-whirl",
        }
    }

    /// The kind of a name ([`MapKind::name`]).
    pub fn from_name(s: &str) -> Option<MapKind> {
        MapKind::ALL.into_iter().find(|k| k.name() == s)
    }

    /// The columns of its `map.csv` (the last is `error`).
    pub fn columns(&self) -> &'static [&'static str] {
        match self {
            MapKind::ForwardWhirl => SYNC_COLUMNS,
            MapKind::ForwardWhirlTorsion => TORSION_COLUMNS,
            MapKind::BackwardWhirlBound => BOUND_COLUMNS,
            MapKind::BackwardWhirl => BACKWARD_COLUMNS,
        }
    }

    /// The names of its regions, in index order, without `error` (which every kind has:
    /// a failed cell).
    pub fn regions(&self) -> Vec<&'static str> {
        match self {
            MapKind::ForwardWhirl => SyncRegion::ALL.iter().map(|r| r.name()).collect(),
            MapKind::ForwardWhirlTorsion => TorsionRegion::ALL.iter().map(|r| r.name()).collect(),
            MapKind::BackwardWhirlBound => vec!["no-stick", "stick"],
            MapKind::BackwardWhirl => BackwardRegion::ALL
                .iter()
                .filter(|r| **r != BackwardRegion::Error)
                .map(|r| r.name())
                .collect(),
        }
    }
}

/// One value of a row, in a column.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Field<'a> {
    /// A real number.
    Num(f64),
    /// A whole number (counts, indices, `0`/`1` flags, `-1` for "none").
    Int(i64),
    /// A word (region, status) or the error message.
    Text(&'a str),
    /// No value (the numeric fields of a failed cell; the `error` field of a good one).
    Empty,
}

impl Field<'_> {
    /// The value as a number: NaN for text and empty fields.
    pub fn as_f64(&self) -> f64 {
        match *self {
            Field::Num(v) => v,
            Field::Int(i) => i as f64,
            Field::Text(_) | Field::Empty => f64::NAN,
        }
    }
}

/// A row of forward-whirl (Fig. 3): Eq. (24) and both roots of Eq. (23).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SyncRow {
    /// Drive speed.
    pub omega: f64,
    /// Zero-speed friction coefficient.
    pub mu_o: f64,
    /// The region.
    pub region: SyncRegion,
    /// Friction coefficient at the forward slip speed.
    pub mu: f64,
    /// Eq. (24)'s argument.
    pub arg24: f64,
    /// Number of roots (0 or 2).
    pub n_roots: usize,
    /// `gamma_o` of root 0 (NaN without roots).
    pub gamma_o_0: f64,
    /// `F_n` of root 0, Eq. (22a).
    pub f_n_0: f64,
    /// Largest real part of root 0's eigenvalues.
    pub max_re_0: f64,
    /// `gamma_o` of root 1.
    pub gamma_o_1: f64,
    /// `F_n` of root 1.
    pub f_n_1: f64,
    /// Largest real part of root 1's eigenvalues.
    pub max_re_1: f64,
    /// The stable root's index.
    pub stable_root: Option<usize>,
    /// `gamma_o` of the stable root.
    pub gamma_o_stable: f64,
    /// `F_n` of the stable root.
    pub f_n_stable: f64,
}

/// The limit-cycle decision at a Hopf-unstable cell, as `lc_status` names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LcStatus {
    /// Not made (not Hopf-unstable, or switched off).
    None,
    /// `F_n` reached zero.
    LiftOff,
    /// A converged cycle in contact.
    Cycle,
    /// In contact up to the time cap, not converged.
    Cap,
    /// Decided by the continued cycle branch, without a transient: rule C of
    /// [`crate::maps::torsion_continuation`] (region `hopf-cycle`) or rule L
    /// (region `hopf-lift-off`); the `lc_*` numbers are empty.
    Continued,
}

impl LcStatus {
    /// Every status.
    pub const ALL: [LcStatus; 5] = [
        LcStatus::None,
        LcStatus::LiftOff,
        LcStatus::Cycle,
        LcStatus::Cap,
        LcStatus::Continued,
    ];

    /// The name in files.
    pub fn name(&self) -> &'static str {
        match self {
            LcStatus::None => "none",
            LcStatus::LiftOff => "lift-off",
            LcStatus::Cycle => "cycle",
            LcStatus::Cap => "cap",
            LcStatus::Continued => "continued",
        }
    }
}

/// A row of forward-whirl-torsion (Figs. 6, 8): the primary root (Eqs. 29-30), its
/// rigid-model eigenvalues (Eqs. 31-35), the other root, the limit-cycle decision and the
/// compliant-stator stability. Fields of an absent root or decision are NaN.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TorsionRow {
    /// Drive speed.
    pub omega: f64,
    /// Zero-speed friction coefficient.
    pub mu_o: f64,
    /// The region.
    pub region: TorsionRegion,
    /// Friction coefficient at the forward slip speed.
    pub mu: f64,
    /// Eq. (24)'s argument.
    pub arg24: f64,
    /// Number of roots (0 or 2).
    pub n_roots: usize,
    /// Index of the primary root.
    pub primary_root: Option<usize>,
    /// `gamma_o` of the primary root.
    pub gamma_o: f64,
    /// `theta_o` of the primary root.
    pub theta_o: f64,
    /// `F_n` of the primary root.
    pub f_n: f64,
    /// Largest real part of its eigenvalues.
    pub max_re: f64,
    /// Imaginary part of its leading eigenvalue.
    pub leading_im: f64,
    /// `gamma_o` of the other root.
    pub gamma_o_other: f64,
    /// `theta_o` of the other root.
    pub theta_o_other: f64,
    /// `F_n` of the other root.
    pub f_n_other: f64,
    /// Largest real part of the other root's eigenvalues.
    pub max_re_other: f64,
    /// The limit-cycle decision.
    pub lc_status: LcStatus,
    /// Time the decision's integration reached.
    pub lc_t_end: f64,
    /// Smallest `F_n` of its last chunk.
    pub lc_f_n_min: f64,
    /// Largest `|gamma_hat|` of its last chunk.
    pub lc_amplitude: f64,
    /// Period of the converged cycle in section points (0: none).
    pub lc_period: u8,
    /// In a `hopf-lift-off` cell of a continuation-decided map: whether a stable cycle in
    /// contact exists at the same parameters (`None`: not applicable).
    pub coexisting_cycle: Option<bool>,
    /// Whether the compliant-stator whirl is stable ([`stable_compliant`]).
    pub stable_compliant: bool,
    /// `F_n` of the compliant whirl.
    pub compliant_f_n: f64,
    /// Largest real part of its eigenvalues.
    pub compliant_max_re: f64,
    /// Imaginary part of its leading eigenvalue.
    pub compliant_leading_im: f64,
}

/// A row of backward-whirl-bound (Fig. 5): Eq. (28) in both mass conventions.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BoundRow {
    /// Drive speed.
    pub omega: f64,
    /// Friction coefficient.
    pub mu_o: f64,
    /// Region `stick` (above the chosen convention's bound) or `no-stick`.
    pub stick: bool,
    /// Eq. (28) with the rotor mass.
    pub omega_stick_rotor: f64,
    /// Eq. (28) with the total mass.
    pub omega_stick_total: f64,
    /// `omega > omega_stick_rotor`.
    pub stick_rotor: bool,
    /// `omega > omega_stick_total`.
    pub stick_total: bool,
}

/// A row of backward-whirl (Fig. 9): the steady cycle reached from rolling backward whirl
/// and its statistics (NaN where the cycle did not converge).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BackwardRow {
    /// Drive speed.
    pub omega: f64,
    /// Friction coefficient.
    pub mu_o: f64,
    /// The region (never `error`: a failed cell is [`MapCell::Error`]).
    pub region: BackwardRegion,
    /// Section points per period.
    pub period: usize,
    /// Period of the cycle (time).
    pub cycle_time: f64,
    /// Period in drive periods.
    pub period_drive: f64,
    /// Fraction of the cycle in stick.
    pub stick_fraction: f64,
    /// Stick intervals per cycle.
    pub stick_intervals: usize,
    /// Smallest `F_n` on the cycle.
    pub f_n_min: f64,
    /// Largest `|v_rel|` on the cycle.
    pub v_rel_max: f64,
    /// Mean torsion angle.
    pub theta_mean: f64,
    /// Torsion amplitude.
    pub theta_amplitude: f64,
    /// Whirl speed over drive speed.
    pub whirl_ratio: f64,
    /// Time reached.
    pub t_end: f64,
    /// Section returns.
    pub returns: usize,
    /// Accepted steps.
    pub steps: u64,
    /// Whether Newton polished the cycle.
    pub newton: bool,
    /// What the steady-state search settled on.
    pub status: SteadyKind,
}

/// A cell that could not be evaluated: its coordinates and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ErrorRow {
    /// Drive speed.
    pub omega: f64,
    /// Friction coefficient.
    pub mu_o: f64,
    /// The stage and the message (`limit-cycle decision: step size underflow at ...`).
    pub message: String,
}

/// One cell of a map of any kind.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum MapCell {
    /// forward-whirl.
    Sync(SyncRow),
    /// forward-whirl-torsion.
    Torsion(TorsionRow),
    /// backward-whirl-bound.
    Bound(BoundRow),
    /// backward-whirl.
    Backward(BackwardRow),
    /// A failed cell (region `error`).
    Error(ErrorRow),
}

fn idx(i: Option<usize>) -> i64 {
    i.map_or(-1, |k| k as i64)
}

impl SyncRow {
    /// The row of a cell (its numbers as computed).
    pub fn of(c: &SyncCell) -> SyncRow {
        let nan = f64::NAN;
        let root = |k: usize| {
            c.roots.get(k).map_or((nan, nan, nan), |r| {
                (r.whirl.gamma_o, r.whirl.f_n, r.max_re)
            })
        };
        let (g0, n0, x0) = root(0);
        let (g1, n1, x1) = root(1);
        let s = c.stable_root();
        SyncRow {
            omega: c.omega,
            mu_o: c.mu_o,
            region: c.region,
            mu: c.mu,
            arg24: c.arg,
            n_roots: c.roots.len(),
            gamma_o_0: g0,
            f_n_0: n0,
            max_re_0: x0,
            gamma_o_1: g1,
            f_n_1: n1,
            max_re_1: x1,
            stable_root: c.stable,
            gamma_o_stable: s.map_or(nan, |r| r.whirl.gamma_o),
            f_n_stable: s.map_or(nan, |r| r.whirl.f_n),
        }
    }

    fn fields(&self) -> Vec<Field<'static>> {
        use Field::*;
        vec![
            Num(self.omega),
            Num(self.mu_o),
            Text(self.region.name()),
            Num(self.mu),
            Num(self.arg24),
            Int(self.n_roots as i64),
            Num(self.gamma_o_0),
            Num(self.f_n_0),
            Num(self.max_re_0),
            Num(self.gamma_o_1),
            Num(self.f_n_1),
            Num(self.max_re_1),
            Int(idx(self.stable_root)),
            Num(self.gamma_o_stable),
            Num(self.f_n_stable),
        ]
    }

    fn read(r: &mut Reader) -> Result<SyncRow, String> {
        Ok(SyncRow {
            omega: r.num()?,
            mu_o: r.num()?,
            region: r.word(&SyncRegion::ALL, SyncRegion::name)?,
            mu: r.num()?,
            arg24: r.num()?,
            n_roots: r.whole()?,
            gamma_o_0: r.num()?,
            f_n_0: r.num()?,
            max_re_0: r.num()?,
            gamma_o_1: r.num()?,
            f_n_1: r.num()?,
            max_re_1: r.num()?,
            stable_root: r.index()?,
            gamma_o_stable: r.num()?,
            f_n_stable: r.num()?,
        })
    }
}

impl TorsionRow {
    /// The row of a cell (its numbers as computed).
    pub fn of(c: &TorsionCell) -> TorsionRow {
        let nan = f64::NAN;
        let p = c.primary_root();
        let other = c.primary.and_then(|k| c.roots.get(1 - k.min(1)));
        let lc_status = match &c.cycle {
            None if c.continued.is_some() => LcStatus::Continued,
            None => LcStatus::None,
            Some(r) => match (r.outcome, r.converged) {
                (CycleOutcome::LiftOff, _) => LcStatus::LiftOff,
                (_, true) => LcStatus::Cycle,
                (_, false) => LcStatus::Cap,
            },
        };
        let cy = c.cycle.as_ref();
        let cc = c.compliant.as_ref();
        TorsionRow {
            omega: c.omega,
            mu_o: c.mu_o,
            region: c.region,
            mu: c.mu,
            arg24: c.arg,
            n_roots: c.roots.len(),
            primary_root: c.primary,
            gamma_o: p.map_or(nan, |r| r.whirl.gamma_o),
            theta_o: p.map_or(nan, |r| r.whirl.theta_o),
            f_n: p.map_or(nan, |r| r.whirl.f_n),
            max_re: p.map_or(nan, |r| r.eig.max_re()),
            leading_im: p.map_or(nan, |r| r.eig.leading_im()),
            gamma_o_other: other.map_or(nan, |r| r.whirl.gamma_o),
            theta_o_other: other.map_or(nan, |r| r.whirl.theta_o),
            f_n_other: other.map_or(nan, |r| r.whirl.f_n),
            max_re_other: other.map_or(nan, |r| r.eig.max_re()),
            lc_status,
            lc_t_end: cy.map_or(nan, |r| r.t_end),
            lc_f_n_min: cy.map_or(nan, |r| r.f_n_min),
            lc_amplitude: cy.map_or(nan, |r| r.amplitude),
            lc_period: cy.map_or(0, |r| r.period),
            coexisting_cycle: c.coexisting_cycle,
            stable_compliant: stable_compliant(c),
            compliant_f_n: cc.map_or(nan, |r| r.f_n),
            compliant_max_re: cc.map_or(nan, |r| r.max_re),
            compliant_leading_im: cc.map_or(nan, |r| r.leading_im),
        }
    }

    fn fields(&self) -> Vec<Field<'static>> {
        use Field::*;
        vec![
            Num(self.omega),
            Num(self.mu_o),
            Text(self.region.name()),
            Num(self.mu),
            Num(self.arg24),
            Int(self.n_roots as i64),
            Int(idx(self.primary_root)),
            Num(self.gamma_o),
            Num(self.theta_o),
            Num(self.f_n),
            Num(self.max_re),
            Num(self.leading_im),
            Num(self.gamma_o_other),
            Num(self.theta_o_other),
            Num(self.f_n_other),
            Num(self.max_re_other),
            Text(self.lc_status.name()),
            Num(self.lc_t_end),
            Num(self.lc_f_n_min),
            Num(self.lc_amplitude),
            Int(self.lc_period as i64),
            match self.coexisting_cycle {
                Some(true) => Text("true"),
                Some(false) => Text("false"),
                None => Empty,
            },
            Int(self.stable_compliant as i64),
            Num(self.compliant_f_n),
            Num(self.compliant_max_re),
            Num(self.compliant_leading_im),
        ]
    }

    fn read(r: &mut Reader) -> Result<TorsionRow, String> {
        Ok(TorsionRow {
            omega: r.num()?,
            mu_o: r.num()?,
            region: r.word(&TorsionRegion::ALL, TorsionRegion::name)?,
            mu: r.num()?,
            arg24: r.num()?,
            n_roots: r.whole()?,
            primary_root: r.index()?,
            gamma_o: r.num()?,
            theta_o: r.num()?,
            f_n: r.num()?,
            max_re: r.num()?,
            leading_im: r.num()?,
            gamma_o_other: r.num()?,
            theta_o_other: r.num()?,
            f_n_other: r.num()?,
            max_re_other: r.num()?,
            lc_status: r.word(&LcStatus::ALL, LcStatus::name)?,
            lc_t_end: r.num()?,
            lc_f_n_min: r.num()?,
            lc_amplitude: r.num()?,
            lc_period: r.whole()?,
            coexisting_cycle: r.tristate()?,
            stable_compliant: r.flag()?,
            compliant_f_n: r.num()?,
            compliant_max_re: r.num()?,
            compliant_leading_im: r.num()?,
        })
    }
}

impl BoundRow {
    /// The row of a cell.
    pub fn of(c: &BackwardCell) -> BoundRow {
        BoundRow {
            omega: c.omega,
            mu_o: c.mu_o,
            stick: c.stick,
            omega_stick_rotor: c.omega_stick_rotor,
            omega_stick_total: c.omega_stick_total,
            stick_rotor: c.omega > c.omega_stick_rotor,
            stick_total: c.omega > c.omega_stick_total,
        }
    }

    /// The region's name, `stick` or `no-stick`.
    pub fn region_name(&self) -> &'static str {
        if self.stick {
            "stick"
        } else {
            "no-stick"
        }
    }

    fn fields(&self) -> Vec<Field<'static>> {
        use Field::*;
        vec![
            Num(self.omega),
            Num(self.mu_o),
            Text(self.region_name()),
            Num(self.omega_stick_rotor),
            Num(self.omega_stick_total),
            Int(self.stick_rotor as i64),
            Int(self.stick_total as i64),
        ]
    }

    fn read(r: &mut Reader) -> Result<BoundRow, String> {
        let (omega, mu_o) = (r.num()?, r.num()?);
        let stick = r.word(&[false, true], |s| if *s { "stick" } else { "no-stick" })?;
        Ok(BoundRow {
            omega,
            mu_o,
            stick,
            omega_stick_rotor: r.num()?,
            omega_stick_total: r.num()?,
            stick_rotor: r.flag()?,
            stick_total: r.flag()?,
        })
    }
}

const STEADY_KINDS: [SteadyKind; 5] = [
    SteadyKind::Equilibrium,
    SteadyKind::Cycle,
    SteadyKind::LiftOff,
    SteadyKind::ContactLoss,
    SteadyKind::Unconverged,
];

impl BackwardRow {
    /// The row of a computed cell at `(omega, mu_o)` (`c.region` must not be `Error`).
    pub fn of(omega: f64, mu_o: f64, c: &BackwardCycle) -> BackwardRow {
        let nan = f64::NAN;
        let st = c.stats.as_ref();
        let g = |h: fn(&crate::dynamics::cycle::CycleStats) -> f64| st.map_or(nan, h);
        BackwardRow {
            omega,
            mu_o,
            region: c.region,
            period: c.steady.period,
            cycle_time: g(|s| s.period),
            period_drive: g(|s| s.period_drive),
            stick_fraction: g(|s| s.stick_fraction),
            stick_intervals: st.map_or(0, |s| s.stick_intervals),
            f_n_min: g(|s| s.f_n_min),
            v_rel_max: g(|s| s.v_rel_max),
            theta_mean: g(|s| s.theta_mean),
            theta_amplitude: g(|s| s.theta_amplitude),
            whirl_ratio: g(|s| s.whirl_ratio),
            t_end: c.steady.t_end,
            returns: c.steady.returns,
            steps: c.steady.stats.steps,
            newton: c.steady.newton,
            status: c.steady.kind,
        }
    }

    fn fields(&self) -> Vec<Field<'static>> {
        use Field::*;
        vec![
            Num(self.omega),
            Num(self.mu_o),
            Text(self.region.name()),
            Int(self.period as i64),
            Num(self.cycle_time),
            Num(self.period_drive),
            Num(self.stick_fraction),
            Int(self.stick_intervals as i64),
            Num(self.f_n_min),
            Num(self.v_rel_max),
            Num(self.theta_mean),
            Num(self.theta_amplitude),
            Num(self.whirl_ratio),
            Num(self.t_end),
            Int(self.returns as i64),
            Int(self.steps as i64),
            Int(self.newton as i64),
            Text(self.status.name()),
        ]
    }

    fn read(r: &mut Reader) -> Result<BackwardRow, String> {
        Ok(BackwardRow {
            omega: r.num()?,
            mu_o: r.num()?,
            region: r.word(&BackwardRegion::ALL[..5], BackwardRegion::name)?,
            period: r.whole()?,
            cycle_time: r.num()?,
            period_drive: r.num()?,
            stick_fraction: r.num()?,
            stick_intervals: r.whole()?,
            f_n_min: r.num()?,
            v_rel_max: r.num()?,
            theta_mean: r.num()?,
            theta_amplitude: r.num()?,
            whirl_ratio: r.num()?,
            t_end: r.num()?,
            returns: r.whole()?,
            steps: r.whole()?,
            newton: r.flag()?,
            status: r.word(&STEADY_KINDS, SteadyKind::name)?,
        })
    }
}

impl MapCell {
    /// A failed cell at `(omega, mu_o)`.
    pub fn error(omega: f64, mu_o: f64, message: impl Into<String>) -> MapCell {
        MapCell::Error(ErrorRow {
            omega,
            mu_o,
            message: message.into(),
        })
    }

    /// Drive speed.
    pub fn omega(&self) -> f64 {
        match self {
            MapCell::Sync(r) => r.omega,
            MapCell::Torsion(r) => r.omega,
            MapCell::Bound(r) => r.omega,
            MapCell::Backward(r) => r.omega,
            MapCell::Error(r) => r.omega,
        }
    }

    /// Friction coefficient `mu_o`.
    pub fn mu_o(&self) -> f64 {
        match self {
            MapCell::Sync(r) => r.mu_o,
            MapCell::Torsion(r) => r.mu_o,
            MapCell::Bound(r) => r.mu_o,
            MapCell::Backward(r) => r.mu_o,
            MapCell::Error(r) => r.mu_o,
        }
    }

    /// The region's name (`error` for a failed cell).
    pub fn region_name(&self) -> &'static str {
        match self {
            MapCell::Sync(r) => r.region.name(),
            MapCell::Torsion(r) => r.region.name(),
            MapCell::Bound(r) => r.region_name(),
            MapCell::Backward(r) => r.region.name(),
            MapCell::Error(_) => "error",
        }
    }

    /// Whether the cell failed.
    pub fn is_error(&self) -> bool {
        matches!(self, MapCell::Error(_))
    }

    /// The values in the columns of `kind` ([`MapKind::columns`]), the last being
    /// `error` (empty for a good cell; for a failed cell the message, with its coordinates
    /// and region `error` first and every other field empty).
    pub fn fields(&self, kind: MapKind) -> Vec<Field<'_>> {
        let mut v = match self {
            MapCell::Sync(r) => r.fields(),
            MapCell::Torsion(r) => r.fields(),
            MapCell::Bound(r) => r.fields(),
            MapCell::Backward(r) => r.fields(),
            MapCell::Error(e) => {
                let n = kind.columns().len();
                let mut v = vec![
                    Field::Num(e.omega),
                    Field::Num(e.mu_o),
                    Field::Text("error"),
                ];
                v.resize(n - 1, Field::Empty);
                v.push(Field::Text(&e.message));
                return v;
            }
        };
        v.push(Field::Empty);
        v
    }

    /// Read a row written from [`MapCell::fields`] (numbers in round-trip form, empty
    /// fields where [`Field::Empty`]): the same cell, bit for bit. An error names the
    /// column that does not read.
    pub fn from_fields<S: AsRef<str>>(kind: MapKind, fields: &[S]) -> Result<MapCell, String> {
        let cols = kind.columns();
        if fields.len() != cols.len() {
            return Err(format!(
                "{} fields, expected {} ({})",
                fields.len(),
                cols.len(),
                kind.name()
            ));
        }
        let f: Vec<&str> = fields.iter().map(AsRef::as_ref).collect();
        let mut r = Reader { f: &f, cols, i: 0 };
        if f[2] == "error" {
            let (omega, mu_o) = (r.num()?, r.num()?);
            return Ok(MapCell::error(omega, mu_o, f[cols.len() - 1]));
        }
        let cell = match kind {
            MapKind::ForwardWhirl => MapCell::Sync(SyncRow::read(&mut r)?),
            MapKind::ForwardWhirlTorsion => MapCell::Torsion(TorsionRow::read(&mut r)?),
            MapKind::BackwardWhirlBound => MapCell::Bound(BoundRow::read(&mut r)?),
            MapKind::BackwardWhirl => MapCell::Backward(BackwardRow::read(&mut r)?),
        };
        if !f[cols.len() - 1].is_empty() {
            return Err(format!(
                "column 'error' of a good cell is not empty: '{}'",
                f[cols.len() - 1]
            ));
        }
        Ok(cell)
    }

    /// The value in column `name` as a number (NaN for words, empty fields and columns the
    /// kind does not have).
    pub fn num(&self, kind: MapKind, name: &str) -> f64 {
        kind.columns()
            .iter()
            .position(|c| *c == name)
            .map_or(f64::NAN, |i| self.fields(kind)[i].as_f64())
    }
}

/// Reads the fields of a row in column order.
struct Reader<'a> {
    f: &'a [&'a str],
    cols: &'static [&'static str],
    i: usize,
}

impl Reader<'_> {
    fn next(&mut self) -> (&str, &'static str) {
        let i = self.i;
        self.i += 1;
        (self.f[i], self.cols[i])
    }

    fn num(&mut self) -> Result<f64, String> {
        let (s, c) = self.next();
        s.parse()
            .map_err(|_| format!("column '{c}': '{s}' is not a number"))
    }

    fn whole<T: std::str::FromStr>(&mut self) -> Result<T, String> {
        let (s, c) = self.next();
        s.parse()
            .map_err(|_| format!("column '{c}': '{s}' is not a whole number in range"))
    }

    fn index(&mut self) -> Result<Option<usize>, String> {
        let (s, c) = self.next();
        if s == "-1" {
            return Ok(None);
        }
        s.parse()
            .map(Some)
            .map_err(|_| format!("column '{c}': '{s}' is not an index or -1"))
    }

    fn flag(&mut self) -> Result<bool, String> {
        match self.next() {
            ("0", _) => Ok(false),
            ("1", _) => Ok(true),
            (s, c) => Err(format!("column '{c}': '{s}' is not 0 or 1")),
        }
    }

    fn tristate(&mut self) -> Result<Option<bool>, String> {
        match self.next() {
            ("", _) => Ok(None),
            ("true", _) => Ok(Some(true)),
            ("false", _) => Ok(Some(false)),
            (s, c) => Err(format!("column '{c}': '{s}' is not true, false or empty")),
        }
    }

    fn word<T: Copy>(&mut self, all: &[T], name: fn(&T) -> &'static str) -> Result<T, String> {
        let (s, c) = self.next();
        all.iter()
            .find(|t| name(t) == s)
            .copied()
            .ok_or_else(|| format!("column '{c}': '{s}' is not one of its names"))
    }
}
