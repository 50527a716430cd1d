//! The (Omega, mu_o) grid of a map and the parallel sweep over its cells.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;

/// A bad grid axis.
#[derive(Clone, Debug, PartialEq)]
pub struct GridError(pub String);

impl fmt::Display for GridError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for GridError {}

/// How the values of a [`GridAxis`] are spaced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Spacing {
    /// Equal steps (`A:B:N`).
    #[default]
    Linear,
    /// Equal ratios (`A:B:N:log`, `0 < A`): equal steps of `log10` of the value, for a
    /// picture on a logarithmic axis (Fig. 9's `Omega` from 0.1 to 10, where the linear
    /// `0.1:10:200` puts 19 of its columns in the first decade and 181 in the second).
    Log,
}

impl Spacing {
    fn is_linear(&self) -> bool {
        *self == Spacing::Linear
    }
}

/// `n` values from `start` to `stop` inclusive, equally spaced or (with [`Spacing::Log`])
/// in equal ratios (`n = 1`: the single value `start`, which must equal `stop`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridAxis {
    /// First value.
    pub start: f64,
    /// Last value.
    pub stop: f64,
    /// Number of values.
    pub n: usize,
    /// The spacing; not written when linear, so a linear axis serialises as before it
    /// existed (checkpoints of earlier runs resume).
    #[serde(default, skip_serializing_if = "Spacing::is_linear")]
    pub spacing: Spacing,
}

impl GridAxis {
    /// A checked axis: finite ends, `start <= stop`, `n >= 1`, `n = 1` only for
    /// `start == stop`, `n >= 2` for `start < stop`.
    pub fn new(start: f64, stop: f64, n: usize) -> Result<Self, GridError> {
        if !start.is_finite() || !stop.is_finite() {
            return Err(GridError(format!(
                "the ends must be finite numbers, got {start}:{stop}"
            )));
        }
        if n == 0 {
            return Err(GridError("N must be at least 1, got 0".into()));
        }
        if start > stop {
            return Err(GridError(format!(
                "A must not exceed B, got A = {start} > B = {stop}"
            )));
        }
        if n == 1 && start != stop {
            return Err(GridError(format!(
                "N = 1 needs A = B (a single value), got {start}:{stop}:1"
            )));
        }
        if n > 1 && start == stop {
            return Err(GridError(format!(
                "A = B = {start} gives one value; use N = 1, got N = {n}"
            )));
        }
        Ok(GridAxis {
            start,
            stop,
            n,
            spacing: Spacing::Linear,
        })
    }

    /// A checked axis in equal ratios: [`GridAxis::new`]'s rules and `start > 0`.
    pub fn log(start: f64, stop: f64, n: usize) -> Result<Self, GridError> {
        let a = GridAxis::new(start, stop, n)?;
        if start <= 0.0 {
            return Err(GridError(format!(
                "log spacing needs A > 0, got A = {start}"
            )));
        }
        Ok(GridAxis {
            spacing: Spacing::Log,
            ..a
        })
    }

    /// This axis if it is linear; otherwise an error for the options whose values must be
    /// equally spaced (`what`, e.g. `--range`).
    pub fn linear_only(self, what: &str) -> Result<Self, GridError> {
        match self.spacing {
            Spacing::Linear => Ok(self),
            Spacing::Log => Err(GridError(format!(
                "log spacing (A:B:N:log) is for the axes of `jeffcott map`; {what} takes A:B:N"
            ))),
        }
    }

    /// Parse `A:B:N` (for example `0.5:4:351`) or `A:B:N:log` (equal ratios, `A > 0`).
    pub fn parse(s: &str) -> Result<Self, GridError> {
        let mut parts: Vec<&str> = s.split(':').collect();
        let log = match parts.len() {
            3 => false,
            4 if parts[3].trim() == "log" => true,
            4 => {
                return Err(GridError(format!(
                    "the fourth field must be 'log' (A:B:N:log), got '{}' in '{s}'",
                    parts[3]
                )))
            }
            _ => {
                return Err(GridError(format!(
                    "expected A:B:N (N points from A to B inclusive) or A:B:N:log, got '{s}'"
                )))
            }
        };
        parts.truncate(3);
        let num = |t: &str, what: &str| {
            t.trim()
                .parse::<f64>()
                .map_err(|_| GridError(format!("{what} = '{t}' is not a number (in '{s}')")))
        };
        let a = num(parts[0], "A")?;
        let b = num(parts[1], "B")?;
        let n = parts[2].trim().parse::<usize>().map_err(|_| {
            GridError(format!(
                "N = '{}' is not a whole number >= 1 (in '{s}')",
                parts[2]
            ))
        })?;
        if log {
            GridAxis::log(a, b, n)
        } else {
            GridAxis::new(a, b, n)
        }
    }

    /// The `k`-th value, `start + (stop - start) k / (n - 1)` (the first is `start` and the
    /// last `stop` exactly).
    ///
    /// Typed decimals come out as typed: when the ends are short decimals (as `0.5` and `4`
    /// in `0.5:4:351`) and the step is a whole number of some decimal unit (`0.01` here),
    /// the value is the decimal node itself, correctly rounded (`2.31`, where the float
    /// formula gives `2.3099999999999996`). It is used only when it lies within 8 ulps of
    /// `max(|start|, |stop|)` of the float formula (always, for such axes: the formula is
    /// within 3.5 of them of the exact node, the decimal within 1); otherwise the formula's
    /// value is returned.
    pub fn value(&self, k: usize) -> f64 {
        if self.n == 1 || k == 0 {
            return self.start;
        }
        if k + 1 == self.n {
            return self.stop;
        }
        if self.spacing == Spacing::Log {
            return self.log_value(k);
        }
        let float = self.start + (self.stop - self.start) * (k as f64 / (self.n - 1) as f64);
        let tol = 8.0 * f64::EPSILON * self.start.abs().max(self.stop.abs());
        match self.decimal_value(k) {
            Some(d) if (d - float).abs() <= tol => d,
            _ => float,
        }
    }

    /// The `k`-th value of a log axis, `10^(l_a + (l_b - l_a) k / (n - 1))` with `l = log10`
    /// of the ends; a whole decade (the exponent within `1e-12` of an integer `e`) is the
    /// decimal `1e{e}` itself, correctly rounded (`1` in `0.1:10:201:log`, not `10^(1e-17)`).
    fn log_value(&self, k: usize) -> f64 {
        let (la, lb) = (self.start.log10(), self.stop.log10());
        let l = la + (lb - la) * (k as f64 / (self.n - 1) as f64);
        let e = l.round();
        if (l - e).abs() <= 1e-12 {
            if let Ok(v) = format!("1e{e}").parse::<f64>() {
                return v;
            }
        }
        10f64.powf(l)
    }

    /// The `k`-th node computed in decimal: the ends as the exact decimals of their
    /// shortest representations, `m 10^e`, over a common unit `10^e` refined (at most 20
    /// more digits) until the step is a whole number of units; `None` when no such unit
    /// exists (`0:1:4`) or the integers would overflow.
    fn decimal_value(&self, k: usize) -> Option<f64> {
        let (ma, ea) = shortest_decimal(self.start)?;
        let (mb, eb) = shortest_decimal(self.stop)?;
        let steps = i128::try_from(self.n - 1).ok()?;
        let mut e = ea.min(eb);
        let rescale = |m: i128, from: i32| -> Option<i128> {
            m.checked_mul(10i128.checked_pow(u32::try_from(from - e).ok()?)?)
        };
        let (mut a, mut b) = (rescale(ma, ea)?, rescale(mb, eb)?);
        for _ in 0..=20 {
            let d = b.checked_sub(a)?;
            if d % steps == 0 {
                let node = a.checked_add((d / steps).checked_mul(i128::try_from(k).ok()?)?)?;
                return format!("{node}e{e}").parse().ok();
            }
            a = a.checked_mul(10)?;
            b = b.checked_mul(10)?;
            e -= 1;
        }
        None
    }

    /// All values.
    pub fn values(&self) -> Vec<f64> {
        (0..self.n).map(|k| self.value(k)).collect()
    }
}

/// `x` as the exact decimal `m 10^e` of its shortest round-trip representation
/// (`2.31 = 231 10^-2`); `None` for non-finite `x`.
fn shortest_decimal(x: f64) -> Option<(i128, i32)> {
    if !x.is_finite() {
        return None;
    }
    let s = format!("{x:e}");
    let (mant, exp) = s.split_once('e')?;
    let exp: i32 = exp.parse().ok()?;
    let (neg, mant) = match mant.strip_prefix('-') {
        Some(m) => (true, m),
        None => (false, mant),
    };
    let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
    let digits: i128 = format!("{int}{frac}").parse().ok()?;
    let e = exp.checked_sub(i32::try_from(frac.len()).ok()?)?;
    Some((if neg { -digits } else { digits }, e))
}

/// A rectangular grid over `(Omega, mu_o)`; cells are ordered row-major with `Omega`
/// fastest: cell `j * n_omega + i` is `(omega[i], mu_o[j])`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// Drive speeds.
    pub omega: GridAxis,
    /// Friction coefficients `mu_o`.
    pub mu_o: GridAxis,
}

/// The largest number of cells a [`Grid::new`] accepts (10^8: beyond that the rows alone
/// would not fit in memory on an ordinary machine).
pub const MAX_CELLS: usize = 100_000_000;

impl Grid {
    /// A checked grid: at most [`MAX_CELLS`] cells (the axes are checked by
    /// [`GridAxis::new`]).
    pub fn new(omega: GridAxis, mu_o: GridAxis) -> Result<Self, GridError> {
        match omega.n.checked_mul(mu_o.n) {
            Some(n) if n <= MAX_CELLS => Ok(Grid { omega, mu_o }),
            _ => Err(GridError(format!(
                "{} x {} cells is more than the {MAX_CELLS} a map allows",
                omega.n, mu_o.n
            ))),
        }
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.omega.n * self.mu_o.n
    }

    /// Whether there are no cells (never, for checked axes).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `(Omega, mu_o)` of cell `k` (the stable cell index of sweeps: row-major, Omega
    /// fastest).
    pub fn cell(&self, k: usize) -> (f64, f64) {
        (
            self.omega.value(k % self.omega.n),
            self.mu_o.value(k / self.omega.n),
        )
    }
}

/// Evaluate `f(Omega, mu_o)` on every cell in parallel (rayon), in grid order; `progress`
/// is called once per finished cell (from worker threads). Each cell is computed on its
/// own, so the result does not depend on the number of threads.
pub fn sweep<T, F, P>(grid: &Grid, f: F, progress: P) -> Vec<T>
where
    T: Send,
    F: Fn(f64, f64) -> T + Sync,
    P: Fn() + Sync,
{
    (0..grid.len())
        .into_par_iter()
        .map(|k| {
            let (w, m) = grid.cell(k);
            let out = f(w, m);
            progress();
            out
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_values_and_errors() {
        let a = GridAxis::parse("0.5:4:351").unwrap();
        assert_eq!(a.value(0), 0.5);
        assert_eq!(a.value(350), 4.0);
        assert!((a.value(1) - 0.51).abs() < 1e-15);
        assert_eq!(GridAxis::parse("2:2:1").unwrap().values(), vec![2.0]);
        for (s, want) in [
            ("0:1:0", "at least 1"),
            ("1:0:5", "must not exceed"),
            ("a:1:5", "'a' is not a number"),
            ("0:1", "expected A:B:N"),
            ("0:1:2.5", "whole number"),
            ("0:1:1", "N = 1 needs A = B"),
            ("0:inf:3", "finite"),
        ] {
            let e = GridAxis::parse(s).unwrap_err().to_string();
            assert!(e.contains(want), "{s}: {e}");
        }
    }

    #[test]
    fn typed_decimals_come_out_as_typed() {
        // The float formula gives 0.5 + 3.5 * (181/350) = 2.3099999999999996.
        let a = GridAxis::parse("0.5:4:351").unwrap();
        assert_eq!(a.value(181), 2.31);
        for (k, v) in a.values().iter().enumerate() {
            // Each node is the decimal 0.5 + k/100, correctly rounded.
            let want: f64 = format!("{}e-2", 50 + k).parse().unwrap();
            assert_eq!(*v, want, "node {k}");
        }
        let b = GridAxis::parse("0.1:10:100").unwrap();
        assert_eq!(b.value(2), 0.3);
        let c = GridAxis::parse("-0.25:0.25:501").unwrap();
        assert_eq!(c.value(251), 0.001);
        assert_eq!(c.value(250), 0.0);
        // Step 1/3: no decimal unit, the float formula.
        let d = GridAxis::parse("0:1:4").unwrap();
        assert_eq!(d.value(1), 1.0 / 3.0);
        // Ends of very different magnitude: the integers would overflow; the formula.
        let e = GridAxis::new(1e-300, 1.0, 3).unwrap();
        assert_eq!(e.value(1), 1e-300 + (1.0 - 1e-300) * 0.5);
        assert_eq!(shortest_decimal(-2.31), Some((-231, -2)));
        assert_eq!(shortest_decimal(1e-12), Some((1, -12)));
        assert_eq!(shortest_decimal(350.0), Some((35, 1)));
    }

    #[test]
    fn log_axes_are_in_equal_ratios() {
        let a = GridAxis::parse("0.1:10:201:log").unwrap();
        assert_eq!(a.spacing, Spacing::Log);
        let v = a.values();
        assert_eq!((v[0], v[100], v[200]), (0.1, 1.0, 10.0));
        // Equal ratios: 100 steps per factor 100, each 10^(1/100), to rounding.
        let r = 10f64.powf(0.01);
        for w in v.windows(2) {
            assert!((w[1] / w[0] / r - 1.0).abs() < 1e-14, "{w:?}");
        }
        // The closed form at an inner node, independently: 0.1 * 100^(37/200).
        assert!((v[37] / (0.1 * 100f64.powf(0.185)) - 1.0).abs() < 1e-15);
        let b = GridAxis::parse("0.001:1000:7:log").unwrap().values();
        assert_eq!(b, vec![0.001, 0.01, 0.1, 1.0, 10.0, 100.0, 1000.0]);
        assert_eq!(GridAxis::parse("2:2:1:log").unwrap().values(), vec![2.0]);
        for (s, want) in [
            ("0:1:5:log", "log spacing needs A > 0, got A = 0"),
            ("-1:1:5:log", "log spacing needs A > 0"),
            ("0.1:1:5:lin", "the fourth field must be 'log'"),
            ("0.1:1:5:log:x", "expected A:B:N"),
            ("1:0.1:5:log", "must not exceed"),
        ] {
            let e = GridAxis::parse(s).unwrap_err().to_string();
            assert!(e.contains(want), "{s}: {e}");
        }
        let e = a.linear_only("--range").unwrap_err().to_string();
        assert!(e.contains("--range takes A:B:N"), "{e}");
        assert!(GridAxis::parse("0:1:3")
            .unwrap()
            .linear_only("--range")
            .is_ok());
    }

    #[test]
    fn sweep_is_in_grid_order() {
        let g = Grid {
            omega: GridAxis::new(0.0, 1.0, 3).unwrap(),
            mu_o: GridAxis::new(10.0, 20.0, 2).unwrap(),
        };
        let v = sweep(&g, |w, m| (w, m), || {});
        assert_eq!(
            v,
            vec![
                (0.0, 10.0),
                (0.5, 10.0),
                (1.0, 10.0),
                (0.0, 20.0),
                (0.5, 20.0),
                (1.0, 20.0)
            ]
        );
    }
}
