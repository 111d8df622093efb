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
    /// Replay the cross-check cases through bondlab and compare them with
    /// the peers' references; write a report (table and histories).
    Crosscheck {
        /// Case names (file stems in the cases directory); all when none.
        cases: Vec<String>,
        /// Only this peer (yade, liggghts, lammps).
        #[arg(long)]
        peer: Option<String>,
        /// Directory of the case files.
        #[arg(long, default_value = "fixtures/cases")]
        cases_dir: PathBuf,
        /// Directory of the references (`<peer>/<case>.*`): the committed
        /// ones by default, or fresh ones from `scripts/crosscheck/live.sh`.
        #[arg(long, default_value = "reference")]
        reference: PathBuf,
        /// Where the report goes.
        #[arg(long, default_value = "out/crosscheck")]
        out: PathBuf,
        /// Fail on cases whose law bondlab does not mirror yet (by default
        /// they are listed as skipped).
        #[arg(long)]
        strict: bool,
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
        Command::Crosscheck {
            cases,
            peer,
            cases_dir,
            reference,
            out,
            strict,
        } => crosscheck(&cases, peer.as_deref(), &cases_dir, &reference, &out, strict),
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

fn crosscheck(
    names: &[String],
    only_peer: Option<&str>,
    cases_dir: &std::path::Path,
    reference: &std::path::Path,
    out: &std::path::Path,
    strict: bool,
) -> ExitCode {
    use bondlab::crosscheck::{self, Case};
    let cases = if names.is_empty() {
        let mut paths: Vec<PathBuf> = match std::fs::read_dir(cases_dir) {
            Ok(d) => d
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect(),
            Err(e) => return fail(&cases_dir.display().to_string(), &e),
        };
        paths.sort();
        paths.iter().map(|p| Case::load(p)).collect::<Result<Vec<_>, _>>()
    } else {
        names
            .iter()
            .map(|n| Case::load(&cases_dir.join(format!("{n}.toml"))))
            .collect()
    };
    let cases = match cases {
        Ok(c) => c,
        Err(e) => return fail("crosscheck", &e),
    };
    let (mut outcomes, mut failures, mut skipped) = (Vec::new(), Vec::new(), Vec::new());
    for case in &cases {
        for peer in case.peers.iter().filter(|p| only_peer.is_none_or(|o| o == p.as_str())) {
            if !crosscheck::is_mirrored(peer, &case.law) {
                skipped.push((case.name.clone(), peer.clone()));
                if strict {
                    failures.push((
                        case.name.clone(),
                        peer.clone(),
                        "law not mirrored by bondlab".to_string(),
                    ));
                }
                continue;
            }
            match crosscheck::replay(case, peer, reference) {
                Ok(o) => {
                    say!(
                        "{:<44} {:<9} {} steps, max rel {:.2e} (tolerance {:.0e}){}",
                        o.case,
                        o.peer,
                        o.steps_compared,
                        o.max_rel(),
                        o.tolerance.relative,
                        if o.passed() { "" } else { "  FAIL" }
                    );
                    outcomes.push(o);
                }
                Err(e) => {
                    say!("{:<44} {:<9} FAIL: {e}", case.name, peer);
                    failures.push((case.name.clone(), peer.clone(), e));
                }
            }
        }
    }
    if let Err(e) = crosscheck::report::write(out, &outcomes, &failures, &skipped) {
        return fail(&out.display().to_string(), &e);
    }
    let passed = outcomes.iter().filter(|o| o.passed()).count();
    say!(
        "{passed} of {} comparisons pass, {} could not be compared, {} skipped (law not mirrored); report in {}/report.md",
        outcomes.len() + failures.len(),
        failures.len(),
        skipped.len(),
        out.display()
    );
    if passed == outcomes.len() && failures.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
