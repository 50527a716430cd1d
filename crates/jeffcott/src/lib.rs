//! jeffcott: nonlinear dynamics of a Jeffcott rotor with torsional deformation and
//! rotor-stator contact (Vlajic, Champneys, Balachandran), as a library.
//!
//! The library is pure: it takes values and returns values and typed errors; it never
//! prints and never touches files. The command line (`jeffcott-cli`) does that.

pub mod ode;
