//! The command line's modules, a library so that tests can reach them: figure output,
//! option parsing, file writers, the sweep engine and one module per subcommand.

pub mod backward_map;
pub mod basins_cmd;
pub mod bifurcation_cmd;
pub mod bifurcation_overlay;
pub mod cli;
pub mod continue_backward;
pub mod continue_backward_cascade;
pub mod continue_backward_curves;
pub mod continue_cmd;
pub mod continue_cycle_curves;
pub mod continue_cycles;
pub mod cycle_cmd;
pub mod dynamics_args;
pub mod fig3_composite;
pub mod fig9_composite;
pub mod figures_cmd;
pub mod friction_cmd;
pub mod grid_args;
pub mod map_cmd;
pub mod map_outputs;
pub mod map_rows;
pub mod merge_cmd;
pub mod out_dir;
pub mod output;
pub mod params_args;
pub mod plot;
pub mod simulate_cmd;
pub mod sweep;
