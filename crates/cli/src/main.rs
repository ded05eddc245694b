//! `slosh`: mesh, seed and run liquid-sloshing cases.

mod cmd_bench;
mod cmd_mesh;
mod cmd_run;
mod cmd_seed;
mod cmd_validate;
mod shape_args;

use clap::{Parser, Subcommand};

/// SPH simulation of liquid sloshing in tanks.
#[derive(Parser, Debug)]
#[command(name = "slosh", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Read or build a tank, check it, and write its boundary elements.
    Mesh(cmd_mesh::MeshArgs),
    /// Seed a scene into a packed case file (fluid particles + boundary elements).
    Seed(cmd_seed::SeedArgs),
    /// Run a scene or a case file on the CPU backend.
    Run(cmd_run::RunArgs),
    /// Measure the speed of the geometry, seeding and solver kernels.
    Bench(cmd_bench::BenchArgs),
    /// Validation suites: `--stress`, small scenes that must hold or fail
    /// cleanly with a named guard.
    Validate(cmd_validate::ValidateArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Mesh(a) => cmd_mesh::run(a),
        Command::Seed(a) => cmd_seed::run(a),
        Command::Run(a) => cmd_run::run(a),
        Command::Bench(a) => cmd_bench::run(a),
        Command::Validate(a) => cmd_validate::run(a),
    };
    if let Err(e) = result {
        // One line: the cause chain joined, as the conventions ask.
        let mut msg = format!("{e}");
        for cause in e.chain().skip(1) {
            let c = cause.to_string();
            if !msg.contains(&c) {
                msg.push_str(": ");
                msg.push_str(&c);
            }
        }
        eprintln!("error: {msg}");
        std::process::exit(1);
    }
}
