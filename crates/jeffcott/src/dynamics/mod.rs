//! Dynamics by direct integration: Poincare sections, steady states detected (not assumed
//! after a fixed transient), one-parameter bifurcation diagrams (Fig. 7), and the
//! self-excited backward whirl's limit cycles (Figs. 9, 10).
//!
//! - [`frame`]: the models as autonomous systems (the rigid model in the imbalance angle
//!   `psi`, the full model in the frame rotating with the drive);
//! - [`section`]: Poincare sections (maxima of `gamma_hat`, of `theta`, the drive phase);
//! - [`steady`]: integrate to the attractor and detect it: equilibrium, cycle of `p`
//!   section points (direct iteration, Newton shooting), lift-off, loss of contact;
//! - [`cycle`]: one period of a cycle sampled, its statistics;
//! - [`backward`]: the backward whirl with torsion (Eqs. 36-39) classified as pure stick,
//!   stick-slip, slip or lift-off;
//! - [`basins`]: basins of attraction, which motion each initial state of a plane reaches
//!   and when it settles (early termination by settling rules);
//! - [`bifurcation`]: parameter sweeps continuing the attractor, with Hopf, period-doubling,
//!   lift-off and loss-of-contact transitions;
//! - [`diagram`]: that sweep resumable, one typed record per value, restartable from the
//!   records of the completed values (the command line's checkpoint).

pub mod backward;
pub mod basins;
pub mod bifurcation;
pub mod cycle;
pub mod diagram;
pub mod frame;
pub mod section;
pub mod steady;
mod stepper;

pub use section::PoincareSection;
pub use steady::{find_steady, Steady, SteadyKind, SteadySettings};
