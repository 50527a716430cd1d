//! Bartha's approximate bound for pure-stick backward whirl without torsion, imbalance or
//! eccentricity (Section 3.2, Eqs. 25-28, Fig. 5):
//!
//! ```text
//! Omega > (delta/R) (omega_n/omega_b) (zeta/mu_o + sqrt(1 + (zeta/mu_o)^2))      (28)
//! ```
//!
//! The paper takes `omega_n = sqrt(k_b/M)` and `zeta = c_b/(2 sqrt(k_b M))` (the rotor
//! mass `M` alone); the model's own no-imbalance limit moves the whole mass `M + m`, which
//! gives `omega_n/omega_b = 1` and `zeta = zeta_b`. With the mass ratio
//! `M/(M + m)` (0.9 for Table 1; the non-dimensional groups do not carry it) the paper's
//! convention is `omega_n/omega_b = 1/sqrt(ratio)`, `zeta = zeta_b/sqrt(ratio)`.

use serde::{Deserialize, Serialize};

/// Which mass Eq. (28) uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BarthaMass {
    /// The paper's: rotor mass `M` only.
    Rotor,
    /// The model's no-imbalance limit: `M + m`.
    Total,
}

/// The drive speed above which pure-stick backward whirl exists, Eq. (28); infinite for
/// `mu_o <= 0`.
pub fn omega_stick(
    zeta_b: f64,
    r_over_delta: f64,
    mass_ratio: f64,
    mass: BarthaMass,
    mu_o: f64,
) -> f64 {
    if mu_o.is_nan() || mu_o <= 0.0 {
        return f64::INFINITY;
    }
    let (wn, zeta) = match mass {
        BarthaMass::Rotor => (1.0 / mass_ratio.sqrt(), zeta_b / mass_ratio.sqrt()),
        BarthaMass::Total => (1.0, zeta_b),
    };
    let q = zeta / mu_o;
    wn * (q + (1.0 + q * q).sqrt()) / r_over_delta
}

/// The inverse of [`omega_stick`]: the `mu_o` above which pure stick exists at `Omega`
/// (from Eq. 26 at `omega_stick = Omega R/delta`: `mu_o = 2 zeta w wn/(w^2 - wn^2)` with
/// `w = Omega R/delta`); infinite where `Omega R/delta <= omega_n/omega_b`.
pub fn mu_stick(
    zeta_b: f64,
    r_over_delta: f64,
    mass_ratio: f64,
    mass: BarthaMass,
    omega: f64,
) -> f64 {
    let (wn, zeta) = match mass {
        BarthaMass::Rotor => (1.0 / mass_ratio.sqrt(), zeta_b / mass_ratio.sqrt()),
        BarthaMass::Total => (1.0, zeta_b),
    };
    let w = omega * r_over_delta;
    if w <= wn {
        return f64::INFINITY;
    }
    2.0 * zeta * w * wn / (w * w - wn * wn)
}

/// One cell of the backward-whirl map: both conventions.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BackwardCell {
    /// Drive speed.
    pub omega: f64,
    /// Friction coefficient.
    pub mu_o: f64,
    /// Eq. (28) with the rotor mass `M` (the paper).
    pub omega_stick_rotor: f64,
    /// Eq. (28) with `M + m` (the model's limit).
    pub omega_stick_total: f64,
    /// Whether `Omega` exceeds the bound of the chosen convention.
    pub stick: bool,
}

/// Evaluate one cell, classified with convention `mass`.
pub fn backward_cell(
    zeta_b: f64,
    r_over_delta: f64,
    mass_ratio: f64,
    mass: BarthaMass,
    omega: f64,
    mu_o: f64,
) -> BackwardCell {
    let r = omega_stick(zeta_b, r_over_delta, mass_ratio, BarthaMass::Rotor, mu_o);
    let t = omega_stick(zeta_b, r_over_delta, mass_ratio, BarthaMass::Total, mu_o);
    let bound = match mass {
        BarthaMass::Rotor => r,
        BarthaMass::Total => t,
    };
    BackwardCell {
        omega,
        mu_o,
        omega_stick_rotor: r,
        omega_stick_total: t,
        stick: omega > bound,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bound_solves_eqs_25() {
        // On the bound, Eqs. (25a)-(25b) hold with F_n = mu-consistent values:
        // M w^2 - k_b = F_n and c_b w = mu_o F_n (per unit delta), dimensional form with
        // k_b = 1, M = ratio (M + m = 1), c_b = 2 zeta_b.
        for &ratio in &[0.9, 1.0, 0.7] {
            for &mu in &[0.05, 0.2, 0.8] {
                let w = omega_stick(0.1, 10.0, ratio, BarthaMass::Rotor, mu) * 10.0;
                let f_n = ratio * w * w - 1.0;
                assert!((2.0 * 0.1 * w - mu * f_n).abs() < 1e-12, "{ratio} {mu}");
                let back = mu_stick(0.1, 10.0, ratio, BarthaMass::Rotor, w / 10.0);
                assert!((back - mu).abs() < 1e-12 * mu);
            }
        }
        // With ratio 1 the two conventions coincide.
        let a = omega_stick(0.1, 10.0, 1.0, BarthaMass::Rotor, 0.3);
        let b = omega_stick(0.1, 10.0, 0.9, BarthaMass::Total, 0.3);
        assert!((a - b).abs() < 1e-15);
        assert!(omega_stick(0.1, 10.0, 0.9, BarthaMass::Rotor, 0.0).is_infinite());
    }
}
