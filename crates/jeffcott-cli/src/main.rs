//! `jeffcott`: the command line. Each subcommand parses its options, calls the core library
//! and writes files.

use clap::{Parser, Subcommand};
use jeffcott_cli::{bifurcation_cmd, cycle_cmd, figures_cmd, friction_cmd, map_cmd, simulate_cmd};

#[derive(Parser)]
#[command(
    name = "jeffcott",
    version,
    about = "Nonlinear dynamics of a Jeffcott rotor with torsion and rotor-stator contact"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one motion of the full or the rigid-contact model
    Simulate(simulate_cmd::SimulateArgs),
    /// Steady-state maps over an (Omega, mu_o) grid (Figs. 3, 5, 6, 8)
    Map(map_cmd::MapArgs),
    /// Friction coefficient mu(v) of the friction laws (Fig. 2)
    Friction(friction_cmd::FrictionArgs),
    /// Every figure of the paper, with its data, and docs/REPRODUCTION.md's report
    Figures(figures_cmd::FiguresArgs),
    /// One-parameter bifurcation diagram by direct integration, Poincare sections (Fig. 7)
    Bifurcation(bifurcation_cmd::BifurcationArgs),
    /// The steady limit cycle of the rigid model at one point (Fig. 10)
    Cycle(cycle_cmd::CycleArgs),
}

/// Run one command.
fn execute(command: &Command) -> Result<(), String> {
    match command {
        Command::Simulate(a) => simulate_cmd::run(a),
        Command::Map(a) => map_cmd::run(a),
        Command::Friction(a) => friction_cmd::run(a),
        Command::Figures(a) => figures_cmd::run_figures(a, &dispatch),
        Command::Bifurcation(a) => bifurcation_cmd::run(a),
        Command::Cycle(a) => cycle_cmd::run(a),
    }
}

/// Run a command line given without the program name (what `figures` uses for each run).
fn dispatch(args: &[String]) -> Result<(), String> {
    let cli =
        Cli::try_parse_from(std::iter::once("jeffcott".to_string()).chain(args.iter().cloned()))
            .map_err(|e| e.to_string())?;
    execute(&cli.command)
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = execute(&cli.command) {
        eprintln!("jeffcott: error: {e}");
        std::process::exit(2);
    }
}
