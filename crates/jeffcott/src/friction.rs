//! Friction laws at the rotor-stator contact (Eqs. 18-20).
//!
//! A law gives the friction coefficient `mu` as a function of the *dimensional* slip speed
//! `v` in m/s (MODEL.md: `v = delta * omega_b * v_rel`, the scale being
//! [`crate::Params::v_scale`]). The set-valued sign at `v = 0` is either regularised
//! (Eq. 20, `sgn v ~ (2/pi) atan(delta_f v)`) or kept exact; the models never evaluate a law
//! themselves: they take `mu` as an input, so that the regularised path and the exact
//! stick-slip path share one right-hand side.

use serde::{Deserialize, Serialize};

/// The dependence of the friction coefficient on the slip speed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "kebab-case")]
pub enum FrictionLaw {
    /// Eq. (18): `mu = mu_o sgn(v)`.
    Coulomb {
        /// Friction coefficient `mu_o`.
        mu_o: f64,
    },
    /// Eq. (19): `mu = mu_o sgn(v) - mu_1 v + mu_3 v^3`, velocity weakening down to the
    /// minimum `mu_m` at `|v| = v_m`, then strengthening.
    Cubic {
        /// Static (zero-speed) coefficient `mu_o`.
        mu_o: f64,
        /// Minimum coefficient `mu_m` (reached at `|v| = v_m`).
        mu_m: f64,
        /// Speed of the minimum, m/s.
        v_m: f64,
    },
}

impl FrictionLaw {
    /// The zero-speed coefficient `mu_o`, the bound of the set-valued law at `v = 0`.
    pub fn mu_o(&self) -> f64 {
        match *self {
            FrictionLaw::Coulomb { mu_o } | FrictionLaw::Cubic { mu_o, .. } => mu_o,
        }
    }

    /// Eq. (19): the coefficients `(mu_1, mu_3)` of the cubic law; `(0, 0)` for Coulomb.
    pub fn cubic_coefficients(&self) -> (f64, f64) {
        match *self {
            FrictionLaw::Coulomb { .. } => (0.0, 0.0),
            FrictionLaw::Cubic { mu_o, mu_m, v_m } => (
                1.5 * (mu_o - mu_m) / v_m,
                0.5 * (mu_o - mu_m) / (v_m * v_m * v_m),
            ),
        }
    }

    /// The law with `sgn v` replaced by a given value `s` (in `[-1, 1]`):
    /// `mu = mu_o s - mu_1 v + mu_3 v^3`.
    #[inline]
    pub fn with_sign(&self, s: f64, v: f64) -> f64 {
        let (mu_1, mu_3) = self.cubic_coefficients();
        self.mu_o() * s - mu_1 * v + mu_3 * v * v * v
    }

    /// Eqs. (18)-(19) in slip, `v != 0`, with the exact sign (for `v = 0` this returns the
    /// smooth part only, `mu = 0`; the set-valued part is the caller's business).
    #[inline]
    pub fn mu_slip(&self, v: f64) -> f64 {
        let s = if v > 0.0 {
            1.0
        } else if v < 0.0 {
            -1.0
        } else {
            0.0
        };
        self.with_sign(s, v)
    }

    /// `d mu / d v` of the smooth part, `-mu_1 + 3 mu_3 v^2` (zero for Coulomb).
    #[inline]
    pub fn dmu_dv_slip(&self, v: f64) -> f64 {
        let (mu_1, mu_3) = self.cubic_coefficients();
        -mu_1 + 3.0 * mu_3 * v * v
    }
}

/// Eq. (20): the regularised sign `(2/pi) atan(delta_f v)`.
#[inline]
pub fn regularised_sign(delta_f: f64, v: f64) -> f64 {
    std::f64::consts::FRAC_2_PI * (delta_f * v).atan()
}

/// Derivative of [`regularised_sign`] with respect to `v`.
#[inline]
pub fn regularised_sign_slope(delta_f: f64, v: f64) -> f64 {
    let z = delta_f * v;
    std::f64::consts::FRAC_2_PI * delta_f / (1.0 + z * z)
}

/// How the set-valued sign at `v = 0` is treated.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "kebab-case")]
pub enum SignModel {
    /// Eq. (20) with smoothing parameter `delta_f` (1/(m/s)); stiff for large `delta_f`.
    Regularised {
        /// Smoothing parameter `delta_f`, applied to the dimensional speed.
        delta_f: f64,
    },
    /// The exact set-valued sign (Filippov): stick is a constraint, handled by the
    /// event-driven stick-slip integration.
    Exact,
}

/// A friction law together with the treatment of its sign: what the models' callers need.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Friction {
    /// The law.
    pub law: FrictionLaw,
    /// The treatment of `sgn v` at `v = 0`.
    pub sign: SignModel,
}

impl Friction {
    /// The coefficient at dimensional slip speed `v` with the regularised sign (Eq. 20);
    /// with [`SignModel::Exact`] this is the slip value (Eqs. 18-19) for `v != 0`.
    #[inline]
    pub fn mu(&self, v: f64) -> f64 {
        match self.sign {
            SignModel::Regularised { delta_f } => {
                self.law.with_sign(regularised_sign(delta_f, v), v)
            }
            SignModel::Exact => self.law.mu_slip(v),
        }
    }

    /// `d mu / d v` at dimensional slip speed `v` (regularised: includes the steep slope of
    /// Eq. 20 near `v = 0`).
    #[inline]
    pub fn dmu_dv(&self, v: f64) -> f64 {
        let smooth = self.law.dmu_dv_slip(v);
        match self.sign {
            SignModel::Regularised { delta_f } => {
                self.law.mu_o() * regularised_sign_slope(delta_f, v) + smooth
            }
            SignModel::Exact => smooth,
        }
    }
}

/// One law's coefficient over the slip speeds of a [`FrictionCurves`].
#[derive(Clone, Debug, PartialEq)]
pub struct FrictionCurve {
    /// `coulomb` (Eq. 18) or `cubic` (Eq. 19): the column name of `friction.csv`.
    pub name: &'static str,
    /// The law.
    pub law: FrictionLaw,
    /// `mu(v)` at each slip speed ([`Friction::mu`]).
    pub mu: Vec<f64>,
}

/// Fig. 2's data: the friction coefficient of one or both laws over the slip speeds `v`
/// (m/s), with one treatment of the sign (`jeffcott friction`, Python `friction`).
#[derive(Clone, Debug, PartialEq)]
pub struct FrictionCurves {
    /// Slip speeds, m/s.
    pub v: Vec<f64>,
    /// Exact (the middle of the set-valued interval, 0, at `v = 0`) or regularised (Eq. 20).
    pub sign: SignModel,
    /// Coulomb first, then cubic (each only if asked for).
    pub laws: Vec<FrictionCurve>,
}

impl FrictionCurves {
    /// The laws evaluated at `v` (checked by the caller:
    /// [`crate::options::FrictionCurveOptions::curves`]).
    pub fn new(v: Vec<f64>, laws: &[(&'static str, FrictionLaw)], sign: SignModel) -> Self {
        let laws = laws
            .iter()
            .map(|&(name, law)| {
                let fr = Friction { law, sign };
                FrictionCurve {
                    name,
                    law,
                    mu: v.iter().map(|&s| fr.mu(s)).collect(),
                }
            })
            .collect();
        FrictionCurves { v, sign, laws }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cubic_minimum_is_mu_m_at_v_m() {
        let law = FrictionLaw::Cubic {
            mu_o: 0.1,
            mu_m: 0.05,
            v_m: 0.1,
        };
        // Analytic minimum: d mu/dv = 0 at v = v_m and mu(v_m) = mu_m.
        assert!(law.dmu_dv_slip(0.1).abs() < 1e-14);
        assert!((law.mu_slip(0.1) - 0.05).abs() < 1e-15);
        assert!((law.mu_slip(-0.1) + 0.05).abs() < 1e-15);
        // It is a minimum: larger on both sides.
        assert!(law.mu_slip(0.09) > 0.05 && law.mu_slip(0.11) > 0.05);
        // Limit v -> 0+: mu -> mu_o; odd function.
        assert!((law.mu_slip(1e-12) - 0.1).abs() < 1e-12);
        assert_eq!(law.mu_slip(0.37), -law.mu_slip(-0.37));
        // Back to mu_o at v = sqrt(3) v_m (the cubic's second crossing of mu_o).
        let v = 3f64.sqrt() * 0.1;
        assert!((law.mu_slip(v) - 0.1).abs() < 1e-15);
    }

    #[test]
    fn regularised_sign_limits() {
        for &d in &[1e2, 1e4, 1e8] {
            assert!((regularised_sign(d, 1.0) - 1.0).abs() < 2.0 / (std::f64::consts::PI * d));
            assert_eq!(regularised_sign(d, 0.0), 0.0);
            assert!((regularised_sign(d, -1.0) + 1.0).abs() < 2.0 / (std::f64::consts::PI * d));
        }
        // Slope at zero is 2 delta_f / pi; a central difference agrees.
        let d = 1e3;
        let h = 1e-7;
        let fd = (regularised_sign(d, h) - regularised_sign(d, -h)) / (2.0 * h);
        assert!((fd - regularised_sign_slope(d, 0.0)).abs() < 1e-6 * fd);
    }

    #[test]
    fn regularised_law_approaches_exact_in_slip() {
        let law = FrictionLaw::Cubic {
            mu_o: 0.3,
            mu_m: 0.2,
            v_m: 0.5,
        };
        let v = 0.2;
        let mut last = f64::INFINITY;
        for &d in &[1e2, 1e4, 1e6, 1e8] {
            let f = Friction {
                law,
                sign: SignModel::Regularised { delta_f: d },
            };
            let err = (f.mu(v) - law.mu_slip(v)).abs();
            assert!(err < last);
            last = err;
        }
        assert!(last < 1e-7);
    }

    #[test]
    fn derivative_matches_difference_quotient() {
        let law = FrictionLaw::Cubic {
            mu_o: 0.3,
            mu_m: 0.2,
            v_m: 0.5,
        };
        let f = Friction {
            law,
            sign: SignModel::Regularised { delta_f: 50.0 },
        };
        for &v in &[-0.7, -0.01, 0.0, 0.003, 0.4] {
            let h = 1e-6;
            let fd = (f.mu(v + h) - f.mu(v - h)) / (2.0 * h);
            assert!(
                (fd - f.dmu_dv(v)).abs() < 1e-6 * fd.abs().max(1.0),
                "v = {v}"
            );
        }
    }
}
