//! The `bondlab` command.

use bondlab::runner::{self, RunOptions};
use bondlab::scene::{DEFAULT_SCENE, Scene};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "bondlab",
    version,
    about = "Bonded particle models of rock, with verified bond and contact laws"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene and write its outputs.
    Run {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Output directory (created if needed).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
        /// Accept a fixed time step above the critical estimate.
        #[arg(long)]
        force_dt: bool,
    },
    /// Validate a scene without running it.
    Check {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Accept a fixed time step above the critical estimate.
        #[arg(long)]
        force_dt: bool,
    },
    /// Run the embedded default scene: a small bonded column pulled to failure.
    Demo {
        /// Output directory (created if needed).
        #[arg(long, default_value = "out/demo")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
        /// Print the embedded scene instead of running it.
        #[arg(long)]
        print_scene: bool,
    },
}

/// Prints a line on standard output; a closed pipe (`bondlab ... | head`) is
/// not an error worth a panic.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // The main thread works in rayon's pool, so a parallel loop of the
    // engine starts at once instead of waiting for a sleeping worker to wake
    // (which takes about half a millisecond on this kind of machine).
    let _ = rayon::ThreadPoolBuilder::new().use_current_thread().build_global();
    match cli.command {
        Command::Run {
            scene,
            out,
            quiet,
            force_dt,
        } => {
            let parsed = match Scene::read(&scene) {
                Ok(s) => s,
                Err(e) => return fail(&scene.display().to_string(), &e),
            };
            let opts = RunOptions {
                quiet,
                force_time_step: force_dt,
            };
            finish(
                runner::run(&parsed, &scene.display().to_string(), &out, &opts),
                &out,
                &scene.display().to_string(),
            )
        }
        Command::Check { scene, force_dt } => {
            let label = scene.display().to_string();
            match Scene::read(&scene).and_then(|s| s.build(force_dt)) {
                Ok(b) => {
                    say!(
                        "{label}: valid; {} particles, {} walls, {} bonds, dt = {:e} s (critical estimate {:e} s), {} steps",
                        b.sim.particles.len(),
                        b.sim.walls.len(),
                        b.sim.bonds.len(),
                        b.sim.settings.dt,
                        b.critical_dt,
                        b.steps
                    );
                    ExitCode::SUCCESS
                }
                Err(e) => fail(&label, &e),
            }
        }
        Command::Demo {
            out,
            quiet,
            print_scene,
        } => {
            if print_scene {
                say!("{}", DEFAULT_SCENE.trim_end());
                return ExitCode::SUCCESS;
            }
            let scene = Scene::parse(DEFAULT_SCENE).expect("the embedded scene parses");
            let opts = RunOptions {
                quiet,
                force_time_step: false,
            };
            finish(
                runner::run(&scene, "embedded default", &out, &opts),
                &out,
                "embedded default",
            )
        }
    }
}

fn fail(label: &str, e: &dyn std::fmt::Display) -> ExitCode {
    eprintln!("bondlab: {label}: {e}");
    ExitCode::from(2)
}

fn finish(r: Result<runner::RunReport, bondlab::error::RunError>, out: &std::path::Path, label: &str) -> ExitCode {
    match r {
        Ok(rep) => {
            say!(
                "{label}: {} steps of {:e} s, {} particles, {} bonds ({} broken), {:.2} s wall time ({:.3e} particle-steps/s)",
                rep.steps_done,
                rep.dt,
                rep.particles,
                rep.bonds,
                rep.bonds_broken,
                rep.wall_time_s,
                rep.particle_steps_per_second
            );
            say!("outputs in {}/ (run.json, units.csv and the CSV files)", out.display());
            ExitCode::SUCCESS
        }
        Err(bondlab::error::RunError::Scene(e)) => fail(label, &e),
        Err(e) => {
            eprintln!("bondlab: {label}: run failed: {e}");
            eprintln!(
                "bondlab: rows written before the failure are kept in {}/",
                out.display()
            );
            ExitCode::from(1)
        }
    }
}
