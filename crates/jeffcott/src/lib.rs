//! jeffcott: nonlinear dynamics of a Jeffcott rotor with torsional deformation and
//! rotor-stator contact (N. Vlajic, A. R. Champneys, B. Balachandran, "Nonlinear Dynamics
//! of a Jeffcott Rotor with Torsional Deformations and Rotor-Stator Contact"), as a
//! library. The equations, Table 1 and the corrections to the paper's text are in the
//! repository's `docs/MODEL.md`.
//!
//! The library is pure: it takes values and returns values and typed errors; it never
//! prints and never touches files. The command line (`jeffcott-cli`) does that, with the
//! same defaults: [`Params::default`] (the paper's groups, Coulomb friction `mu_o = 0.6`
//! with the exact set-valued sign, `Omega = 2`) and [`SimulationSpec::new`] (`t_end = 200`,
//! rtol 1e-8, atol 1e-10, automatic method) are what `jeffcott simulate` runs.
//!
//! # Quickstart
//!
//! Simulate the paper's Fig. 4 case from a rolling start and read the motion:
//!
//! ```
//! use jeffcott::{simulate, ModelKind, Motion, Params, SimulationSpec};
//!
//! // Coulomb friction mu_o = 0.6 at drive speed Omega = 2, exact set-valued friction.
//! let p = Params::default();
//! assert_eq!((p.mu_o(), p.omega), (0.6, 2.0));
//! // The full model, started rolling on the stator (x = 1.001, y' = -20: v_rel = 0).
//! let mut spec = SimulationSpec::new(ModelKind::Full, p, vec![1.001, 0.0, 0.0, 0.0, -20.0, 0.0]);
//! spec.t_end = 20.0;
//! spec.transient = 10.0; // statistics and output over tau in [10, 20]
//! let sim = simulate(&spec)?;
//!
//! // The self-excited backward whirl: continuous contact, rolling without slip, so
//! // gamma' = -(R/delta)(Omega + theta')/rho and the whirl ratio gamma'/Omega is near -10.
//! assert_eq!(sim.motion, Motion::BackwardWhirl);
//! let stats = &sim.statistics;
//! assert_eq!(stats.contact_fraction, 1.0);
//! let ratio = stats.whirl_ratio.unwrap();
//! assert!(ratio > -10.5 && ratio < -9.0, "{ratio}");
//!
//! // The trajectory: times, states [x, y, theta, x', y', theta'] and observables.
//! let (t, y, obs) = (&sim.t, &sim.states, &sim.observables);
//! assert_eq!(t.len(), y.len());
//! assert!(obs.iter().all(|o| o.rho > 1.0 && o.f_n > 0.0 && o.v_rel.abs() < 1e-9));
//! println!("{} samples, {} solver steps", t.len(), sim.solver.steps);
//! # Ok::<(), jeffcott::SimError>(())
//! ```
//!
//! Maps are functions of one cell (and [`maps::sweep`] runs them over a [`Grid`] in
//! parallel); closed forms are plain functions:
//!
//! ```
//! use jeffcott::{omega_stick, sync_cell, BarthaMass, MapBase, Params, SyncRegion};
//!
//! // Fig. 3: forward synchronous whirl with contact exists at mu = 0.6, Omega = 2.
//! let cell = sync_cell(&MapBase::new(Params::default()), 2.0, 0.6);
//! assert_eq!(cell.region, SyncRegion::ForwardWhirl);
//! // Fig. 5: Eq. (28), the lowest drive speed of pure-stick backward whirl at mu_o = 0.1.
//! let p = Params::default();
//! let w = omega_stick(p.zeta_b, p.r_over_delta, 0.9, BarthaMass::Rotor, 0.1);
//! assert!(w > 0.26 && w < 0.27);
//! ```
//!
//! `examples/quickstart.rs` is the same as a program
//! (`cargo run --release -p jeffcott --example quickstart`).
//!
//! # Layers
//!
//! [`params`] (the non-dimensional groups and their validation) and [`friction`]
//! (Eqs. 18-20) feed the [`model`]s (the full compliant-stator model, Eqs. 9-16, and the
//! rigid-contact reduced model, Eqs. 12-14 with `rho = 1`); [`ode`] integrates them with
//! dense output and events; [`stick_slip`] integrates either model with the exact
//! set-valued friction law, event-driven mode by mode; the analyses build on both:
//! [`mod@simulate`] (one run, classified: [`simulate()`]), [`forward_whirl`] and
//! [`stability`] (steady whirls, eigenvalues), [`maps`] (Figs. 3, 5, 6, 8; per cell) and [`mod@map`] (a whole map in one call, in
//! parallel, cells as typed values: [`map::compute_map`]), [`dynamics`]
//! (sections, steady cycles, bifurcation sweeps, backward-whirl cycles: Figs. 7, 9, 10),
//! [`reproduction`] (the paper's claims against the computations).
//!
//! The entry points a user needs are re-exported here.

pub mod continuation;
pub mod dynamics;
pub mod forward_whirl;
pub mod friction;
pub mod map;
pub mod maps;
pub mod model;
pub mod motion;
pub mod ode;
pub mod options;
pub mod params;
pub mod records;
pub mod reproduction;
pub mod simulate;
pub mod stability;
pub mod stick_slip;

pub use friction::{Friction, FrictionLaw, SignModel};
pub use model::{ContactModel, FullModel, Observables, Regularised, RigidContactModel};
pub use params::{Dimensional, ParamError, Params, PAPER_DELTA_F};

// One simulation and its classified motion.
pub use motion::{Motion, MotionStats};
pub use simulate::{simulate, MethodChoice, ModelKind, SimError, Simulation, SimulationSpec};

// Exact set-valued friction.
pub use stick_slip::{ExactOptions, StickSlipError, StickSlipSolution};

// Steady forward whirl and its stability (Figs. 3, 4, 6).
pub use forward_whirl::{
    compliant_stability, compliant_whirl, forward_whirl_states, rigid_stability, CompliantWhirl,
    ForwardWhirl,
};
pub use stability::Eigen;

// Maps: one cell at a time, over a grid (Figs. 3, 5, 6, 8).
pub use maps::backward_whirl::{backward_cell, omega_stick, BackwardCell, BarthaMass};
pub use maps::synchronous::{sync_cell, SyncCell, SyncRegion};
pub use maps::torsion::{torsion_cell, TorsionCell, TorsionOptions, TorsionRegion};
pub use maps::{Grid, GridAxis, GridError, LawFamily, MapBase, MuM, Spacing};

// Dynamics: steady states, bifurcation sweeps, backward-whirl cycles (Figs. 7, 9, 10).
pub use dynamics::backward::{backward_cycle, BackwardCycle, BackwardRegion, BackwardSettings};
pub use dynamics::bifurcation::{
    bifurcation, eigenvalue_hopf_omega, transitions, BifurcationSpec, BranchPoint, Transition,
    TransitionPoint,
};
pub use dynamics::{find_steady, Steady, SteadyKind, SteadySettings};
