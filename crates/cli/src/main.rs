//! `slosh`: mesh, seed and run liquid-sloshing cases.

mod cmd_bench;
mod cmd_mesh;
mod cmd_modes;
mod cmd_report;
mod cmd_run;
mod cmd_seed;
mod cmd_study;
mod shape_args;
mod sweep;
mod validate;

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
    /// Natural sloshing frequencies and mode shapes of a scene's tank at its fill.
    Modes(cmd_modes::ModesArgs),
    /// Plot a run folder: motion and moment, energies, guard counters (PNG and SVG).
    Report(cmd_report::ReportArgs),
    /// Measure the speed of the geometry, seeding and solver kernels.
    Bench(cmd_bench::BenchArgs),
    /// Studies over several runs: `slosh study convergence scene.toml`.
    Study(cmd_study::StudyArgs),
    /// Batch studies: plan, run (locally or on Slurm), follow and collect sweeps.
    Sweep(sweep::SweepArgs),
    /// Validation suites: `--stress`, small scenes that must hold or fail
    /// cleanly with a named guard.
    Validate(validate::ValidateArgs),
}

/// On a machine without a display session (a compute node, a container),
/// opening a Vulkan instance to look for adapters makes the Wayland client
/// library print `error: XDG_RUNTIME_DIR is invalid or not set in the
/// environment.` on stderr, once per probe, although nothing is wrong:
/// slosh opens no window. The library wants only an absolute path there
/// (it then finds no display socket and says nothing), so an unset variable
/// is set to the temporary directory. Done first in `main`, before any
/// thread exists, since changing the environment races with other threads.
fn quiet_headless_vulkan() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
}

fn main() {
    quiet_headless_vulkan();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Mesh(a) => cmd_mesh::run(a),
        Command::Seed(a) => cmd_seed::run(a),
        Command::Run(a) => cmd_run::run(a),
        Command::Bench(a) => cmd_bench::run(a),
        Command::Study(a) => cmd_study::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Modes(a) => cmd_modes::run(a),
        Command::Report(a) => cmd_report::run(a),
        Command::Validate(a) => validate::run(a),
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
