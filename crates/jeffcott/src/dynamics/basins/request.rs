//! A basins request from its options (`jeffcott basins`'s `--plane`, `--state`, the grid
//! options `--x`, `--dy`, ... and the settings; `jeffcott.basins(...)`'s keywords): the
//! checks and their messages, in one place for both front ends.

use super::{state_names, validate, BasinPlane, BasinProblem};
use crate::maps::{GridAxis, GridError};
use crate::options::BasinOptions;
use crate::simulate::ModelKind;
use crate::Params;

/// The grid options, one per state component of either model, in the order they are
/// checked (the full model's, then the rigid model's own).
pub const GRID_OPTIONS: [&str; 8] = ["x", "y", "theta", "dx", "dy", "dtheta", "gamma", "dgamma"];

/// The default grid `A:B:N` of a component (docs/basins.md).
pub fn default_axis(name: &str) -> &'static str {
    match name {
        "x" | "y" => "-1.5:1.5:51",
        "theta" => "-0.5:0.5:51",
        "dx" | "dy" => "-25:25:51",
        "dtheta" => "-5:5:51",
        "gamma" => "-3.1416:3.1416:51",
        _ => "-30:30:51",
    }
}

/// One grid option as given: the command line's text `A:B:N`, or its three values.
#[derive(Clone, Debug, PartialEq)]
pub enum AxisOption {
    /// `A:B:N`, parsed by [`GridAxis::parse`].
    Text(String),
    /// `(A, B, N)`; `N` signed so that a negative one is refused with the range.
    Values(f64, f64, i64),
}

impl AxisOption {
    /// The checked axis ([`GridAxis::new`]'s rules and messages; linear only).
    pub fn axis(&self) -> Result<GridAxis, GridError> {
        match self {
            AxisOption::Text(s) => GridAxis::parse(s)?.linear_only("a plane axis of basins"),
            AxisOption::Values(a, b, n) => match usize::try_from(*n) {
                Ok(n) => GridAxis::new(*a, *b, n),
                Err(_) => Err(GridError(format!("N must be at least 1, got {n}"))),
            },
        }
    }
}

/// The plane of initial states as options: `plane` the two components `A,B`, `state` the
/// whole base state (default the model's default start), `grids[i]` the grid option
/// [`GRID_OPTIONS`]`[i]` if given (a component of the plane without one takes
/// [`default_axis`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlaneOptions {
    pub plane: String,
    pub state: Option<Vec<f64>>,
    pub grids: [Option<AxisOption>; 8],
}

impl PlaneOptions {
    /// The checked plane of `model`; the message names the option (`--plane`, `--x`, ...,
    /// `--state`) and what it accepts.
    pub fn plane(&self, model: ModelKind) -> Result<BasinPlane, String> {
        let valid = state_names(model);
        let names: Vec<&str> = self.plane.split(',').map(str::trim).collect();
        let [n0, n1] = names[..] else {
            return Err(format!(
                "invalid --plane '{}': give two state components separated by a comma, e.g. \
                 x,dy ({})",
                self.plane,
                valid.join(", ")
            ));
        };
        for (name, opt) in GRID_OPTIONS.iter().zip(&self.grids) {
            if opt.is_some() && !(*name == n0 || *name == n1) {
                let why = if valid.contains(name) {
                    format!("it is not in the plane {n0},{n1}")
                } else {
                    "it is not a state component of this model".to_string()
                };
                return Err(format!(
                    "--{name} gives a grid, but {why} (--plane {n0},{n1})"
                ));
            }
        }
        let axis = |name: &str| -> Result<GridAxis, String> {
            if !valid.contains(&name) {
                return Err(format!(
                    "invalid --plane: unknown state component '{name}': must be one of {}",
                    valid.join(", ")
                ));
            }
            let given = GRID_OPTIONS
                .iter()
                .position(|n| *n == name)
                .and_then(|i| self.grids[i].clone());
            let opt = given.unwrap_or_else(|| AxisOption::Text(default_axis(name).into()));
            opt.axis().map_err(|e| format!("invalid --{name}: {e}"))
        };
        let base = self.state.clone().unwrap_or_else(|| model.default_state());
        if let Some(v) = base.iter().find(|v| !v.is_finite()) {
            return Err(format!("invalid --state: values must be finite, got {v}"));
        }
        let (a, b) = (axis(n0)?, axis(n1)?);
        BasinPlane::new(model, base, [n0, n1], a, b)
            .map_err(|e| format!("invalid --plane / --state: {e}"))
    }
}

/// A whole basins request: `params` (built and validated by the caller from the parameter
/// options and the config file), the plane from `plane`, the settings from `settings`,
/// then [`validate`] (a window within `t_max`, the method with this model and friction).
/// The checks run in the command line's order, so both front ends report the same first
/// problem.
pub fn basin_request(
    model: ModelKind,
    params: Params,
    plane: &PlaneOptions,
    settings: &BasinOptions,
) -> Result<(BasinProblem, BasinPlane), String> {
    let plane = plane.plane(model)?;
    let problem = BasinProblem {
        model,
        params,
        settings: settings.settings()?,
    };
    validate(&problem).map_err(|e| e.to_string())?;
    Ok((problem, plane))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(plane: &str, grids: &[(&str, AxisOption)]) -> PlaneOptions {
        let mut o = PlaneOptions {
            plane: plane.into(),
            ..PlaneOptions::default()
        };
        for (name, g) in grids {
            let i = GRID_OPTIONS.iter().position(|n| n == name).unwrap();
            o.grids[i] = Some(g.clone());
        }
        o
    }

    #[test]
    fn text_and_values_give_the_same_plane_and_the_same_errors() {
        let t = opts("x, dy", &[("x", AxisOption::Text("-0.6:0.9:4".into()))]);
        let v = opts("x,dy", &[("x", AxisOption::Values(-0.6, 0.9, 4))]);
        let (pt, pv) = (t.plane(ModelKind::Full), v.plane(ModelKind::Full));
        assert_eq!(pt, pv);
        let p = pt.unwrap();
        assert_eq!(p.components, [0, 4]);
        // y' takes its default grid, the other components the default start.
        assert_eq!(p.b, GridAxis::parse(default_axis("dy")).unwrap());
        assert_eq!(p.base, ModelKind::Full.default_state());
        for (text, n) in [("-1:1:0", 0), ("1:2:1", 1)] {
            let t = opts("x,dy", &[("x", AxisOption::Text(text.into()))]);
            let (a, b) = text.split_once(':').unwrap();
            let b: f64 = b.split(':').next().unwrap().parse().unwrap();
            let v = opts(
                "x,dy",
                &[("x", AxisOption::Values(a.parse().unwrap(), b, n))],
            );
            let e = t.plane(ModelKind::Full).unwrap_err();
            assert!(e.starts_with("invalid --x: N "), "{e}");
            assert_eq!(v.plane(ModelKind::Full).unwrap_err(), e);
        }
        let neg = opts("x,dy", &[("x", AxisOption::Values(-1.0, 1.0, -2))]);
        assert_eq!(
            neg.plane(ModelKind::Full).unwrap_err(),
            "invalid --x: N must be at least 1, got -2"
        );
    }
}
