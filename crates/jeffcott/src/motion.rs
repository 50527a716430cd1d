//! Classification of a simulated motion after its transient, and the statistics that
//! decide it.
//!
//! | motion | rule (over the window after the transient) |
//! |---|---|
//! | `free-whirl` | no contact at all (`contact_fraction = 0`) |
//! | `forward-whirl` | continuous contact (`contact_fraction >= 0.999`) and mean whirl ratio `gamma'/Omega` within 5 % of 1 |
//! | `backward-whirl` | continuous contact and `gamma'/Omega <= -R/(2 delta)`: the rotor rolls backwards on the stator (pure rolling gives `-(R/delta)(1 + theta'/Omega)/rho`); `stick_fraction` says how much of it is stick |
//! | `rub` | intermittent contact, `0 < contact_fraction < 0.999` |
//! | `lift-off` | rigid-contact model only: `F_n` fell to 0, so the reduced model no longer holds |
//! | `unclassified` | anything else (continuous contact at another whirl ratio, `Omega = 0`, ...) |

use serde::Serialize;

/// The kinds of motion jeffcott tells apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Motion {
    /// Whirl without touching the stator.
    FreeWhirl,
    /// Synchronous forward whirl in continuous contact (slipping).
    ForwardWhirl,
    /// Self-excited backward whirl in continuous contact (rolling, little or no slip).
    BackwardWhirl,
    /// Intermittent contact.
    Rub,
    /// The rigid-contact model's normal force reached zero.
    LiftOff,
    /// None of the above.
    Unclassified,
}

impl Motion {
    /// The name used in files and on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            Motion::FreeWhirl => "free-whirl",
            Motion::ForwardWhirl => "forward-whirl",
            Motion::BackwardWhirl => "backward-whirl",
            Motion::Rub => "rub",
            Motion::LiftOff => "lift-off",
            Motion::Unclassified => "unclassified",
        }
    }
}

/// Statistics of a motion over the window `[t_start, t_end]` after the transient.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MotionStats {
    /// Start of the window.
    pub t_start: f64,
    /// End of the window.
    pub t_end: f64,
    /// Fraction of the window in contact (`rho > 1`), from the located contact events.
    pub contact_fraction: f64,
    /// Fraction of the window in contact and sticking (`|v_rel| < stick_tol`).
    pub stick_fraction: f64,
    /// Mean whirl speed `<gamma'>` (from the unwrapped polar angle).
    pub mean_gamma_dot: f64,
    /// Mean whirl ratio `<gamma'> / Omega` (`None` when `Omega = 0`).
    pub whirl_ratio: Option<f64>,
    /// Smallest and largest `rho` seen.
    pub rho_min: f64,
    /// Largest `rho`.
    pub rho_max: f64,
    /// Smallest normal force seen.
    pub f_n_min: f64,
    /// Largest normal force seen.
    pub f_n_max: f64,
    /// Contact onsets in the window.
    pub contact_onsets: u64,
    /// Stick entries in the window.
    pub stick_entries: u64,
}

/// Contact fraction at or above which contact counts as continuous.
pub const CONTINUOUS_CONTACT: f64 = 0.999;

/// Classify from the statistics (the table in the module doc). `lifted_off` is set when the
/// rigid model stopped at a lift-off event.
pub fn classify(s: &MotionStats, r_over_delta: f64, lifted_off: bool) -> Motion {
    if lifted_off {
        return Motion::LiftOff;
    }
    if s.contact_fraction == 0.0 {
        return Motion::FreeWhirl;
    }
    if s.contact_fraction < CONTINUOUS_CONTACT {
        return Motion::Rub;
    }
    match s.whirl_ratio {
        Some(w) if (w - 1.0).abs() <= 0.05 => Motion::ForwardWhirl,
        Some(w) if w <= -0.5 * r_over_delta => Motion::BackwardWhirl,
        _ => Motion::Unclassified,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(contact: f64, ratio: Option<f64>) -> MotionStats {
        MotionStats {
            t_start: 0.0,
            t_end: 1.0,
            contact_fraction: contact,
            stick_fraction: 0.0,
            mean_gamma_dot: 0.0,
            whirl_ratio: ratio,
            rho_min: 0.0,
            rho_max: 0.0,
            f_n_min: 0.0,
            f_n_max: 0.0,
            contact_onsets: 0,
            stick_entries: 0,
        }
    }

    #[test]
    fn rules() {
        assert_eq!(
            classify(&stats(0.0, Some(1.0)), 10.0, false),
            Motion::FreeWhirl
        );
        assert_eq!(
            classify(&stats(1.0, Some(1.01)), 10.0, false),
            Motion::ForwardWhirl
        );
        assert_eq!(
            classify(&stats(1.0, Some(-9.6)), 10.0, false),
            Motion::BackwardWhirl
        );
        assert_eq!(classify(&stats(0.5, Some(-9.6)), 10.0, false), Motion::Rub);
        assert_eq!(
            classify(&stats(1.0, Some(0.5)), 10.0, false),
            Motion::Unclassified
        );
        assert_eq!(
            classify(&stats(1.0, None), 10.0, false),
            Motion::Unclassified
        );
        assert_eq!(
            classify(&stats(1.0, Some(1.0)), 10.0, true),
            Motion::LiftOff
        );
    }
}
