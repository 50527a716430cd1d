//! `jeffcott`: the command line. Each subcommand parses its options, calls the core library
//! and writes files.

use clap::{Parser, Subcommand};
use jeffcott_cli::simulate_cmd;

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
}

fn main() {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Simulate(a) => simulate_cmd::run(a),
    };
    if let Err(e) = result {
        eprintln!("jeffcott: error: {e}");
        std::process::exit(2);
    }
}
