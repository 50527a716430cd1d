//! The self-excited backward whirl of the rigid model with torsion (Section 4.2, Eqs.
//! 36-39, Figs. 9-10) by Newton shooting with exact friction (issue 13).
//!
//! The cycle is a periodic orbit of the Filippov system of [`crate::stick_slip`] in the
//! frame `z = [psi, theta, gamma', theta']`, closing after `psi` advanced `2 pi q` (`q`
//! turns of the drive phase, the section of [`crate::dynamics::backward`]).
//!
//! - **Mode sequence.** It is never given by hand: the guess comes from direct iteration
//!   of the section map (simulation), and every flow evaluation finds its own switches by
//!   events ([`crate::continuation::periodic::orbit`]): slip to stick, stick to slip, and
//!   sign changes of `v_rel`. The sequence of the converged cycle is reported.
//! - **Monodromy.** Each segment's variational matrix (exact dual-number Jacobians) times
//!   a saltation matrix at every switch ([`saltation`]): at a slip reversal and at stick
//!   entry `S = I + (f+ - f-) grad h^T / (grad h . f-)` with `h = v_rel`; at stick exit
//!   (`h = mu_o - |mu_needed|`) the two fields agree at the switch, so `S = I` (checked on
//!   the rotor by [`saltation::stick_exit_saltation`]). The rigid model's only contact
//!   event is lift-off (`F_n = 0`): the reduced model stops holding there, so it ends the
//!   orbit (the `LO` point of a branch) and needs no saltation matrix; `F_n` jumps at stick
//!   entry and both sides are checked.
//! - **Section point in stick.** A stick-slip cycle whose section point sticks, and every
//!   pure-stick cycle, starts on the surface `v_rel = 0`: `gamma'(0)` is the rolling
//!   velocity and the monodromy is `Phi P`, `P` the projection onto the surface (sliding
//!   removes the off-surface direction: that multiplier is 0).
//!
//! [`shooting`] holds the flow and Newton; [`branch`] the one-parameter continuation;
//! [`curves`] Fig. 9's boundary curves, [`walk`] their steps across runs of kinks.

pub mod branch;
pub mod cascade;
pub mod curves;
pub mod doubling;
pub mod grazing;
pub mod grazing_branch;
pub mod grazing_curve;
pub mod saltation;
pub mod shooting;
pub mod stick_cycle;
pub mod walk;

pub use shooting::{solve_cycle, BackwardFlow, BackwardInfo, Motion};
