//! Poincare sections of the autonomous flows ([`super::frame`]).
//!
//! - [`PoincareSection::GammaHatMax`]: maxima of `gamma_hat = gamma - Omega tau - gamma_o`
//!   (the paper's Fig. 7), i.e. `gamma_hat' = gamma' - Omega` crossing zero downwards
//!   (`gamma_hat'' < 0`); the recorded value is `gamma_hat`, wrapped to `(-pi, pi]`.
//! - [`PoincareSection::ThetaMax`]: maxima of the twist, `theta'` crossing zero downwards;
//!   records `theta`.
//! - [`PoincareSection::DrivePhase`]: the imbalance phase `psi = Omega tau - gamma + theta`
//!   passing a multiple of `2 pi` upwards (the natural section of the backward whirl,
//!   whose `psi` rotates); records `theta`.

use super::frame::Flow;
use serde::{Deserialize, Serialize};

/// Where the flow is cut.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PoincareSection {
    /// Maxima of `gamma_hat` (Fig. 7).
    GammaHatMax,
    /// Maxima of `theta`.
    ThetaMax,
    /// `psi = 0 mod 2 pi`, rising.
    DrivePhase,
}

impl PoincareSection {
    /// Name on the command line and in files.
    pub fn name(&self) -> &'static str {
        match self {
            PoincareSection::GammaHatMax => "gamma-hat-max",
            PoincareSection::ThetaMax => "theta-max",
            PoincareSection::DrivePhase => "drive-phase",
        }
    }

    /// Name of the recorded quantity.
    pub fn quantity(&self) -> &'static str {
        match self {
            PoincareSection::GammaHatMax => "gamma_hat",
            PoincareSection::ThetaMax | PoincareSection::DrivePhase => "theta",
        }
    }

    /// The event function whose crossings (see [`PoincareSection::accepts`]) are the
    /// section.
    pub fn g<F: Flow>(&self, flow: &F, z: &[f64]) -> f64 {
        match self {
            PoincareSection::GammaHatMax => flow.gamma_dot(z) - flow.params().omega,
            PoincareSection::ThetaMax => flow.dtheta(z),
            PoincareSection::DrivePhase => flow.psi(z).sin(),
        }
    }

    /// Whether [`PoincareSection::g`] counts when it falls (else when it rises).
    pub fn falling(&self) -> bool {
        !matches!(self, PoincareSection::DrivePhase)
    }

    /// Whether a located crossing is on the section (the drive phase: `cos psi > 0`, not
    /// the `psi = pi` crossing of a decreasing `psi`).
    pub fn accepts<F: Flow>(&self, flow: &F, z: &[f64]) -> bool {
        match self {
            PoincareSection::DrivePhase => flow.psi(z).cos() > 0.0,
            _ => true,
        }
    }

    /// The recorded value at a section point; `gamma_o` is the reference phase of
    /// `gamma_hat`.
    pub fn value<F: Flow>(&self, flow: &F, z: &[f64], gamma_o: f64) -> f64 {
        match self {
            PoincareSection::GammaHatMax => wrap(flow.gamma_rot(z) - gamma_o),
            PoincareSection::ThetaMax | PoincareSection::DrivePhase => flow.theta(z),
        }
    }
}

/// `a` wrapped to `(-pi, pi]`.
pub fn wrap(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut w = a.rem_euclid(two_pi);
    if w > std::f64::consts::PI {
        w -= two_pi;
    }
    w
}
