//! Periodic orbits of the rigid-contact model (and of the full model, [`full`]: in slip,
//! through grazing into partial rub) by shooting, with Floquet multipliers and
//! saltation at the friction's mode switches (issue 12, item 3).
//!
//! # Single shooting, and why
//!
//! The unknowns are a point `z0` of the orbit in the frame `z = [psi, theta, gamma',
//! theta']` ([`crate::dynamics::frame::PsiFrame`]) and the period `T`; the residual is
//! `phi_T(z0) - z0` and the phase condition `gamma'(0) = Omega` ([`shooting`], [`rigid`]).
//! Single shooting is enough here: the error of the Newton step is amplified by the
//! conditioning of `[M - I, f; grad s, 0]`, which is governed by the largest multiplier
//! `|mu_max|`; multiple shooting pays off when `|mu_max|` is huge (say > 1e6: strongly
//! unstable orbits, or periods of hundreds of decay times). The Hopf-born cycles of Fig. 7
//! have periods of a few tens, but the lateral damping `zeta_b = 0.1` and the slowly damped
//! torsion (`zeta_t <= 0.01`) keep every multiplier within a modest range near the branch
//! (the largest moduli met are reported by the tests and the branch output), so one
//! segment loses at most a few digits. It also keeps the event structure simple: a
//! friction switch falls inside one integration, never at a segment boundary.
//!
//! # Monodromy
//!
//! The variational equations are integrated alongside the flow (DOP853 on `n + n^2`
//! states, [`variational`]), with the Jacobian of each mode's field exact from dual
//! numbers ([`dual`], [`field`]). With exact friction the flow is piecewise smooth: at a
//! slip reversal or a stick entry the monodromy picks up a saltation matrix ([`orbit`]).
//! [`floquet`] gives the multipliers and identifies the trivial one.

pub mod branch;
pub mod dual;
pub mod field;
pub mod floquet;
pub mod full;
pub mod full_field;
pub mod full_grazing;
pub mod hopf;
pub mod memo;
pub mod orbit;
pub mod rigid;
pub mod shooting;
pub mod variational;

pub use floquet::{floquet, floquet_deflated, Floquet};
pub use orbit::{integrate_orbit, OrbitEnd, OrbitOptions};
pub use rigid::{cycle_info, cycle_info_of, CycleInfo, CycleParam, RigidCycles};
pub use shooting::{newton_fixed_p, FlowMap, PeriodicFlow, Shooting};
