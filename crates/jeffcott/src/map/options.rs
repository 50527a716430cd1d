//! The options of a map that both front ends take (the command line's `jeffcott map`, the
//! Python package's `jeffcott.map`), checked here once: how the cubic law's `mu_m`
//! follows the grid ([`map_base`]) and the forward-whirl-torsion limit-cycle decision
//! ([`LcOptions`]). Messages name the command line's option and its valid range.

use crate::maps::limit_cycle::CycleSettings;
use crate::maps::torsion::TorsionOptions;
use crate::maps::torsion_continuation::LcMethod;
use crate::maps::{LawFamily, MapBase, MuM};
use crate::Params;

/// The base of a map from its parameters. With the cubic law (Eq. 19) `mu_m` given
/// explicitly (`fixed_mu_m`, from `--mu-m` or a config file) is the same in every cell;
/// otherwise it follows the cell's `mu_o` as `mu_m = mu_o / 1.5`, the ratio of the paper's
/// figures (Table 1: `mu_o = 0.15`, `mu_m = 0.1`). The Coulomb law (Eq. 18) has no `mu_m`.
pub fn map_base(params: Params, fixed_mu_m: Option<f64>) -> MapBase {
    let mut base = MapBase::new(params);
    if let LawFamily::Cubic { v_m, .. } = base.family {
        base.family = LawFamily::Cubic {
            v_m,
            mu_m: fixed_mu_m.map_or(MuM::Ratio(1.5), MuM::Fixed),
        };
    }
    base
}

/// forward-whirl-torsion's options as given (`None`: the default), the command line's
/// `--no-limit-cycles`, `--no-compliant`, `--lc-method`, `--lc-perturbation`,
/// `--lc-growth-lengths`, `--lc-t-max`, `--lc-rtol`, `--lc-literal-start`, `--max-steps`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LcOptions {
    /// Skip the lift-off / limit-cycle decision at Hopf points.
    pub no_limit_cycles: bool,
    /// Skip the compliant-stator stability.
    pub no_compliant: bool,
    /// How Hopf-unstable cells are decided [default continuation].
    pub method: Option<LcMethod>,
    /// Perturbation of gamma and theta, in (0, 1) [default 1e-4].
    pub perturbation: Option<f64>,
    /// Time cap in units of `1/Re(lambda)`, finite and > 0.
    pub growth_lengths: Option<f64>,
    /// Largest time cap, finite and >= the smallest (200).
    pub t_max: Option<f64>,
    /// Relative tolerance in [1e-13, 1e-3] (absolute: 1e-3 of it).
    pub rtol: Option<f64>,
    /// Step limit per chunk, >= 1.
    pub max_steps: Option<u64>,
    /// Integrate the growth from the perturbed equilibrium instead of skipping it on the
    /// unstable manifold ([`CycleSettings::manifold_start`] off).
    pub literal_start: bool,
}

impl LcOptions {
    /// The library's options, each value checked (the message names the option).
    pub fn torsion(&self) -> Result<TorsionOptions, String> {
        let mut c = CycleSettings::default();
        if let Some(v) = self.perturbation {
            if !(v > 0.0 && v < 1.0) {
                return Err(format!("invalid --lc-perturbation {v}: must be in (0, 1)"));
            }
            c.perturbation = v;
        }
        if let Some(v) = self.growth_lengths {
            if !(v > 0.0 && v.is_finite()) {
                return Err(format!(
                    "invalid --lc-growth-lengths {v}: must be finite and > 0"
                ));
            }
            c.growth_lengths = Some(v);
        }
        if let Some(v) = self.t_max {
            if !(v >= c.t_min && v.is_finite()) {
                return Err(format!(
                    "invalid --lc-t-max {v}: must be finite and >= {}",
                    c.t_min
                ));
            }
            c.t_max = v;
        }
        if let Some(v) = self.rtol {
            if !(1e-13..=1e-3).contains(&v) {
                return Err(format!("invalid --lc-rtol {v}: must be in [1e-13, 1e-3]"));
            }
            c.rtol = v;
            c.atol = 1e-3 * v;
        }
        if let Some(v) = self.max_steps {
            if v == 0 {
                return Err("invalid --max-steps 0: must be >= 1".into());
            }
            c.max_steps = v;
        }
        c.manifold_start = !self.literal_start;
        Ok(TorsionOptions {
            limit_cycles: !self.no_limit_cycles,
            cycle: c,
            compliant: !self.no_compliant,
            method: self.method.unwrap_or_default(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::FrictionLaw;

    fn cubic() -> Params {
        let mut p = Params::default();
        p.friction.law = FrictionLaw::Cubic {
            mu_o: 0.15,
            mu_m: 0.1,
            v_m: 0.5,
        };
        p
    }

    #[test]
    fn mu_m_follows_mu_o_unless_given() {
        // mu_m = mu_o / 1.5 in every cell without --mu-m; exactly the given value with it.
        let ratio = map_base(cubic(), None);
        let fixed = map_base(cubic(), Some(0.07));
        for m in [0.15, 0.3, 0.9] {
            match (ratio.at(1.0, m).friction.law, fixed.at(1.0, m).friction.law) {
                (FrictionLaw::Cubic { mu_m: a, .. }, FrictionLaw::Cubic { mu_m: b, .. }) => {
                    assert_eq!(a, m / 1.5);
                    assert_eq!(b, 0.07);
                }
                other => panic!("not cubic: {other:?}"),
            }
        }
        // Coulomb: no mu_m, the family is unchanged.
        let c = map_base(Params::default(), Some(0.07));
        assert_eq!(c.family, LawFamily::Coulomb);
    }

    #[test]
    fn lc_options_name_the_option_and_range() {
        let d = LcOptions::default().torsion().unwrap();
        assert_eq!(d, TorsionOptions::default());
        let bad = |o: LcOptions| o.torsion().unwrap_err();
        assert!(bad(LcOptions {
            perturbation: Some(1.0),
            ..Default::default()
        })
        .contains("--lc-perturbation 1: must be in (0, 1)"));
        assert!(bad(LcOptions {
            rtol: Some(1e-2),
            ..Default::default()
        })
        .contains("--lc-rtol"));
        assert!(bad(LcOptions {
            t_max: Some(10.0),
            ..Default::default()
        })
        .contains("--lc-t-max 10: must be finite and >= 200"));
        assert!(bad(LcOptions {
            max_steps: Some(0),
            ..Default::default()
        })
        .contains("--max-steps 0"));
        let o = LcOptions {
            rtol: Some(1e-8),
            method: Some(LcMethod::Simulate),
            no_compliant: true,
            ..Default::default()
        }
        .torsion()
        .unwrap();
        // atol is 1e-3 of rtol, computed as such (1e-3 * 1e-8 is not the literal 1e-11).
        assert_eq!((o.cycle.rtol, o.cycle.atol), (1e-8, 1e-3 * 1e-8));
        assert_eq!(o.method, LcMethod::Simulate);
        assert!(!o.compliant && o.limit_cycles);
    }
}
