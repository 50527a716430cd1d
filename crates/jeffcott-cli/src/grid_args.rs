//! The parameter options of `map`: every option of [`ParamArgs`], except that `--omega` and
//! `--mu-o` take grids `A:B:N` instead of single values.

use crate::params_args::ParamArgs;
use clap::{ArgMatches, Args, Command, FromArgMatches};

/// [`ParamArgs`] with `--omega` and `--mu-o` as grids.
#[derive(Clone, Debug, Default)]
pub struct GridParamArgs {
    /// `--omega A:B:N`, unparsed.
    pub omega: Option<String>,
    /// `--mu-o A:B:N`, unparsed.
    pub mu_o: Option<String>,
    /// The other parameter options (`omega` and `mu_o` always unset).
    pub params: ParamArgs,
}

impl FromArgMatches for GridParamArgs {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        Self::from_arg_matches_mut(&mut m.clone())
    }

    fn from_arg_matches_mut(m: &mut ArgMatches) -> Result<Self, clap::Error> {
        let omega = m.remove_one::<String>("omega");
        let mu_o = m.remove_one::<String>("mu_o");
        let params = ParamArgs::from_arg_matches_mut(m)?;
        Ok(GridParamArgs {
            omega,
            mu_o,
            params,
        })
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

/// The default grids of every map kind, for the help of `axis` (0: `--omega`, 1: `--mu-o`).
fn default_grids(axis: usize) -> String {
    use crate::map_cmd::{default_grid, MapKind};
    use clap::ValueEnum;
    let each: Vec<String> = MapKind::value_variants()
        .iter()
        .map(|k| {
            let g = default_grid(*k);
            format!("{} {}", k.name(), if axis == 0 { g.0 } else { g.1 })
        })
        .collect();
    format!(" [default: {}]", each.join(", "))
}

/// `ParamArgs`' options with `--omega` and `--mu-o` turned into unparsed strings named
/// `value_name`, with the given helps.
fn with_string_omega_mu_o(cmd: Command, value_name: &'static str, help: [String; 2]) -> Command {
    let [h_omega, h_mu_o] = help;
    let as_string = move |a: clap::Arg, help: String| {
        a.value_parser(clap::builder::NonEmptyStringValueParser::new())
            .allow_hyphen_values(true)
            .value_name(value_name)
            .help(help)
    };
    ParamArgs::augment_args(cmd)
        .mut_arg("omega", |a| as_string(a, h_omega))
        .mut_arg("mu_o", |a| as_string(a, h_mu_o))
}

impl Args for GridParamArgs {
    fn augment_args(cmd: Command) -> Command {
        with_string_omega_mu_o(
            cmd,
            "A:B:N",
            [
                format!("Grid of drive speeds: N points from A to B inclusive (A:A:1 is the single value A; A:B:N:log in equal ratios, A > 0, drawn on a log axis){}", default_grids(0)),
                format!("Grid of zero-speed friction coefficients mu_o: N points from A to B inclusive (A:B:N:log in equal ratios, A > 0){}", default_grids(1)),
            ],
        )
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}

/// [`ParamArgs`] with `--omega` and `--mu-o` as a box `A:B` (the curve commands of
/// `continue`), both required.
#[derive(Clone, Debug, Default)]
pub struct BoxParamArgs {
    /// `--omega A:B`, unparsed.
    pub omega: String,
    /// `--mu-o A:B`, unparsed.
    pub mu_o: String,
    /// The other parameter options (`omega` and `mu_o` always unset).
    pub params: ParamArgs,
}

impl FromArgMatches for BoxParamArgs {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        Self::from_arg_matches_mut(&mut m.clone())
    }

    fn from_arg_matches_mut(m: &mut ArgMatches) -> Result<Self, clap::Error> {
        let g = GridParamArgs::from_arg_matches_mut(m)?;
        Ok(BoxParamArgs {
            omega: g.omega.unwrap_or_default(),
            mu_o: g.mu_o.unwrap_or_default(),
            params: g.params,
        })
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

impl Args for BoxParamArgs {
    fn augment_args(cmd: Command) -> Command {
        with_string_omega_mu_o(
            cmd,
            "A:B",
            [
                "The box in Omega, A:B".into(),
                "The box in mu_o, A:B".into(),
            ],
        )
        .mut_arg("omega", |a| a.required(true))
        .mut_arg("mu_o", |a| a.required(true))
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}
