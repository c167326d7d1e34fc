//! The `plan` command: a scene file in; the C-space, the planned paths, their trajectories, the
//! closed-loop runs, logs and figures out (SCENE.md fixes the names). Argument parsing, progress
//! and exit codes live here; everything else is the `twolink` library.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use clap::{Args, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use twolink::kin::name::serde_name;
use twolink::prm::Method;
use twolink::sim::PlantPreset;
use twolink::{Options, Overrides, Progress, QueryKind, Scene, Summary};

const AFTER_HELP: &str = "\
Examples:
  plan --out out                        run the built-in default scene (the thesis' lab arm
                                        around a taught bottle) and write everything into out/
  plan scenes/shapes.toml --out out     run a scene file
  plan --example > my.toml              start your own scene from the default one
  plan my.toml --out out --no-sim       plan and time the paths, skip the physics runs
  plan my.toml --out out --plant ideal --method random-walk --seed 7
  plan my.toml --out out2 --roadmap out/roadmap.json   reuse the roadmap of an earlier run
  plan serve my.toml --port 0           the interactive page for a scene (prints its URL)

Outputs in DIR: summary.json (C-space, roadmap, every query: found, waypoints, lengths, reason,
tracking errors, clearance; timing_ms), cspace.npy (uint8, 1 = free, row i = q1), roadmap.json
(reusable with --roadmap), per found query
trajectory_<k>.csv and run_<k>.mcap (open it in Foxglove), and the figures cspace.png,
workspace.png, tracking_<k>.png, torque_<k>.png (also .svg).

Exit codes: 0 the scene ran (an unsolvable query is reported in summary.json and on stderr, not an
error); 2 invalid input (file, syntax, field, value, output folder) with one line on stderr and no
outputs; 1 any other failure. The scene format: docs/scene.md.";

/// Plans collision-free motions for a two-link arm, times them into trajectories, follows them
/// in closed loop on a physics plant, and writes logs and figures.
#[derive(Debug, Parser)]
#[command(
    name = "plan",
    version,
    about,
    after_help = AFTER_HELP,
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
struct Cli {
    /// A command other than running a scene (which is the default).
    #[command(subcommand)]
    command: Option<Command>,

    /// The scene file (TOML; see docs/scene.md). Without it, the built-in default scene.
    scene: Option<PathBuf>,

    /// The output folder (created if needed).
    #[arg(short, long, value_name = "DIR", required_unless_present = "example")]
    out: Option<PathBuf>,

    /// Print the default scene as TOML and exit.
    #[arg(long, conflicts_with_all = ["scene", "out"])]
    example: bool,

    /// The roadmap's random seed (overrides [roadmap] seed).
    #[arg(long, value_name = "N")]
    seed: Option<u64>,

    /// The plant to run on (overrides [plant] preset): the rigid arm alone, or with the lab
    /// arm's friction, drive, encoders and noise.
    #[arg(long, value_enum, value_name = "PLANT")]
    plant: Option<PlantArg>,

    /// The search (overrides [search] method).
    #[arg(long, value_enum, value_name = "METHOD")]
    method: Option<MethodArg>,

    /// Use a roadmap saved by an earlier run of the same scene (DIR/roadmap.json) instead of
    /// building one.
    #[arg(long, value_name = "FILE")]
    roadmap: Option<PathBuf>,

    /// Do not run the paths on the plant (no run_<k>.mcap, no tracking figures).
    #[arg(long)]
    no_sim: bool,

    /// Do not draw the figures.
    #[arg(long)]
    no_figures: bool,

    /// Draw PNG figures only, no SVG copies.
    #[arg(long)]
    no_svg: bool,

    /// No progress display and no summary on stdout (errors and unsolved queries still go to
    /// stderr).
    #[arg(short, long)]
    quiet: bool,
}

/// The subcommands. Without one, `plan [SCENE] --out DIR` runs the scene.
#[derive(Debug, Subcommand)]
enum Command {
    /// Serve the interactive page for a scene on a local port: drag the start and goal, teach
    /// obstacles, watch the path change live, run and replay it, download the scene. Prints the
    /// URL as the first line on stdout and runs until Ctrl-C (SIGINT) or SIGTERM.
    Serve(ServeArgs),
    /// The control subcommands (issue 17): `identify`, `tune`.
    #[command(flatten)]
    Control(ControlCommand),
}

#[derive(Debug, Args)]
struct ServeArgs {
    /// The scene file (TOML; see docs/scene.md). Without it, the built-in default scene.
    scene: Option<PathBuf>,

    /// The port (0 picks a free one).
    #[arg(long, value_name = "N", default_value_t = 8765)]
    port: u16,

    /// The address to bind. Anything but a loopback address exposes the app, which has no
    /// authentication, to the network.
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1")]
    host: std::net::IpAddr,
}

/// The control subcommands (issue 17).
#[derive(Debug, clap::Subcommand)]
enum ControlCommand {
    /// Fit the drive gain, rotor inertia, viscous and Coulomb friction and breakaway torque of
    /// each joint to a logged run (a trajectory_<k>.csv with the measured angles and commands)
    /// and print a [plant] table `plan` accepts.
    Identify {
        /// The log: a trajectory_<k>.csv written by `plan`, or a CSV with the columns t_s,
        /// q1_meas_rad, q2_meas_rad, cmd1, cmd2.
        log: PathBuf,
        /// The arm's preset (its rigid mass model is taken as known).
        #[arg(long, value_enum, value_name = "PRESET", default_value = "lab")]
        arm: ArmArg,
        /// Also write the table to this file (atomically).
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
    },
    /// Tune each joint's 2-DOF PID on the scene's plant against step specs; writes
    /// DIR/control.toml (a [control] table), DIR/tune.json and DIR/step_<j>.png.
    Tune {
        /// The scene file (without it, the built-in default scene).
        scene: Option<PathBuf>,
        /// The output folder.
        #[arg(short, long, value_name = "DIR")]
        out: PathBuf,
        /// Largest overshoot of each joint's step, percent.
        #[arg(long, value_name = "PCT", default_value_t = 5.0)]
        overshoot: f64,
        /// 2 % settling goal of both joints, seconds (default 1.5 s for joint 1, 1.0 s for joint 2).
        #[arg(long, value_name = "S")]
        settling: Option<f64>,
        /// The plant to tune on (overrides [plant] preset).
        #[arg(long, value_enum, value_name = "PLANT")]
        plant: Option<PlantArg>,
        /// PNG figures only, no SVG copies.
        #[arg(long)]
        no_svg: bool,
        /// No summary on stdout.
        #[arg(short, long)]
        quiet: bool,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum ArmArg {
    /// The thesis' Simscape arm.
    Sim,
    /// The lab arm.
    Lab,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum PlantArg {
    /// The rigid arm, no imperfections.
    Ideal,
    /// With the lab arm's friction, stiction, drive, encoders and noise.
    Lab,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum MethodArg {
    /// A* on the roadmap (optimal on the roadmap).
    Astar,
    /// The thesis' goal-directed random walk on the roadmap.
    RandomWalk,
    /// A* on the C-space grid itself (resolution-complete; no roadmap needed).
    Grid,
    /// The cold single-query planner: RRT-Connect in the exact free space (no roadmap, no grid;
    /// the grid planner answers when it runs out of draws).
    Direct,
}

/// Errors that are the user's input (exit 2) as opposed to failures (exit 1).
#[derive(Debug)]
struct InputError;

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("invalid input")
    }
}

/// Shows each stage as a spinner on stderr.
struct Spinner {
    bar: Option<ProgressBar>,
}

impl Progress for Spinner {
    fn start(&mut self, stage: &str, total: Option<u64>) {
        let bar = match total {
            Some(n) if n > 0 => ProgressBar::new(n).with_style(
                ProgressStyle::with_template("{spinner} {msg:12} [{bar:30}] {pos}/{len} {elapsed}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> "),
            ),
            _ => ProgressBar::new_spinner().with_style(
                ProgressStyle::with_template("{spinner} {msg:12} {elapsed}")
                    .unwrap_or_else(|_| ProgressStyle::default_spinner()),
            ),
        };
        bar.set_message(stage.to_string());
        bar.enable_steady_tick(Duration::from_millis(100));
        self.bar = Some(bar);
    }

    fn step(&mut self, _what: &str) {
        if let Some(b) = &self.bar {
            b.inc(1);
        }
    }

    fn finish(&mut self, _stage: &str) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            if err.downcast_ref::<InputError>().is_some()
                || err
                    .chain()
                    .any(|e| e.downcast_ref::<twolink::Error>().is_some_and(twolink::Error::is_input))
            {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

fn run(cli: &Cli) -> anyhow::Result<()> {
    match &cli.command {
        Some(Command::Serve(args)) => return serve(args),
        Some(Command::Control(cmd)) => return run_control(cmd),
        None => {}
    }
    if cli.example {
        print!("{}", twolink::DEFAULT_SCENE_TOML);
        return Ok(());
    }
    let out = cli.out.as_ref().context(InputError)?;
    let scene = match &cli.scene {
        Some(path) => Scene::from_toml(path)?,
        None => Scene::default_scene(),
    };
    let overrides = Overrides {
        seed: cli.seed,
        plant: cli.plant.map(|p| match p {
            PlantArg::Ideal => PlantPreset::Ideal,
            PlantArg::Lab => PlantPreset::Lab,
        }),
        method: cli.method.map(|m| match m {
            MethodArg::Astar => Method::Astar,
            MethodArg::RandomWalk => Method::RandomWalk,
            MethodArg::Grid => Method::Grid,
            MethodArg::Direct => Method::Direct,
        }),
    };
    let scene = if overrides == Overrides::default() { scene } else { scene.with_overrides(&overrides)? };
    let options = Options {
        simulate: !cli.no_sim,
        figures: !cli.no_figures,
        svg: !cli.no_svg,
        roadmap: cli.roadmap.clone(),
    };
    let show_progress = !cli.quiet && std::io::stderr().is_terminal();
    let summary = if show_progress {
        twolink::plan(&scene, out, &options, &mut Spinner { bar: None })?
    } else {
        twolink::plan(&scene, out, &options, &mut ())?
    };
    for q in summary.queries.iter().filter(|q| !q.found) {
        let name = q.name.as_ref().map(|n| format!(" ({n:?})")).unwrap_or_default();
        eprintln!("query {}{name}: not found: {}", q.index, q.reason.as_deref().unwrap_or("no reason given"));
    }
    if !cli.quiet {
        print_summary(&summary, out);
    }
    Ok(())
}

fn serve(args: &ServeArgs) -> anyhow::Result<()> {
    let (scene_toml, scene_name, base_dir) = match &args.scene {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|error| twolink::Error::Read { path: path.clone(), error })?;
            let base = path.parent().map(std::path::Path::to_path_buf).unwrap_or_default();
            (text, path.display().to_string(), base)
        }
        None => {
            (twolink::DEFAULT_SCENE_TOML.to_string(), twolink::DEFAULT_SCENE_NAME.to_string(), ".".into())
        }
    };
    if !args.host.is_loopback() {
        eprintln!(
            "warning: serving on {}: the app has no authentication, anyone who can reach this address can use it",
            args.host
        );
    }
    let options =
        twolink::serve::ServeOptions { scene_toml, scene_name, base_dir, host: args.host, port: args.port };
    twolink::serve::serve(options, twolink::serve::print_url).map_err(|e| match e {
        twolink::serve::ServeError::Scene(e) => anyhow::Error::new(e),
        other => anyhow::Error::new(other),
    })
}

fn run_control(cmd: &ControlCommand) -> anyhow::Result<()> {
    match cmd {
        ControlCommand::Identify { log, arm, out } => {
            let arm = match arm {
                ArmArg::Sim => twolink::kin::Arm::sim(),
                ArmArg::Lab => twolink::kin::Arm::lab(),
            };
            let id = twolink::control::identify_file(log, &arm)?;
            let table = twolink::control::plant_toml(&id);
            if let Some(path) = out {
                twolink::control::write_atomic(path, &table)?;
            }
            print!("{table}");
            Ok(())
        }
        ControlCommand::Tune { scene, out, overshoot, settling, plant, no_svg, quiet } => {
            let scene = match scene {
                Some(path) => Scene::from_toml(path)?,
                None => Scene::default_scene(),
            };
            let scene = match plant {
                Some(p) => scene.with_overrides(&Overrides {
                    plant: Some(match p {
                        PlantArg::Ideal => PlantPreset::Ideal,
                        PlantArg::Lab => PlantPreset::Lab,
                    }),
                    ..Overrides::default()
                })?,
                None => scene,
            };
            let spec = twolink::control::tune_spec(*overshoot, *settling)
                .map_err(|e| anyhow::anyhow!(e).context(InputError))?;
            let r = twolink::control::tune_to_dir(&scene, &spec, out, !no_svg)?;
            if !quiet {
                for j in &r.joints {
                    println!(
                        "joint {}: P {:.4} I {:.4} D {:.4} N {:.1} b {:.3} c {:.3}: overshoot {:.2} %, 2 % settling {} (thesis gains: {:.2} %, {}); worst of ±{:.0} %: {:.2} % ({})",
                        j.joint,
                        j.gains.p,
                        j.gains.i,
                        j.gains.d,
                        j.gains.n,
                        j.gains.b,
                        j.gains.c,
                        j.tuned.overshoot_pct,
                        secs(j.tuned.settling_time_2pct_s),
                        j.thesis.overshoot_pct,
                        secs(j.thesis.settling_time_2pct_s),
                        100.0 * r.spec.variation,
                        j.worst_case.metrics.overshoot_pct,
                        j.worst_case.variant
                    );
                }
                if let Some(t) = &r.tracking {
                    let [a, b] = t.tuned_max_abs_error_rad;
                    let [c, d] = t.step_optimum_max_abs_error_rad;
                    let [e, f] = t.thesis_max_abs_error_rad;
                    println!(
                        "tracking the scene's path, largest error: {a:.4} / {b:.4} rad (step optimum {c:.4} / {d:.4}, thesis gains {e:.4} / {f:.4})"
                    );
                }
                println!(
                    "wrote control.toml, tune.json, step_1.png, step_2.png to {} in {:.1} s",
                    out.display(),
                    r.elapsed_s
                );
            }
            Ok(())
        }
    }
}

fn secs(v: Option<f64>) -> String {
    v.map_or_else(|| "not reached".into(), |s| format!("{s:.3} s"))
}

fn print_summary(s: &Summary, out: &std::path::Path) {
    let name = s.scene_name.as_deref().unwrap_or(&s.scene_path);
    println!("scene: {name} ({})", s.scene_path);
    let c = &s.cspace;
    println!(
        "C-space: {} × {} cells at {}°, {}, {:.1} % free ({:.0} ms)",
        c.shape[0],
        c.shape[1],
        c.resolution_deg,
        serde_name(&c.collision),
        100.0 * c.free_fraction,
        s.timing_ms.cspace
    );
    let r = &s.roadmap.stats;
    let loaded = s.roadmap.loaded_from.as_ref().map(|p| format!(", loaded from {p}")).unwrap_or_default();
    println!(
        "roadmap: {} nodes, {} edges, {} components, seed {}{loaded} ({:.0} ms)",
        r.counts.nodes, r.counts.edges, r.counts.components, r.seed, s.timing_ms.roadmap
    );
    for q in &s.queries {
        let name = q.name.as_ref().map(|n| format!(" ({n})")).unwrap_or_default();
        if !q.found {
            println!("query {}{name}: not found", q.index);
            continue;
        }
        let mut line = format!(
            "query {}{name}: {} with {} waypoints, {:.3} rad, tip {:.3} m",
            q.index,
            if q.kind == QueryKind::WaypointsRad {
                "given path is free".to_string()
            } else {
                format!("found by {}", q.source.map_or("?", |s| serde_name(&s)))
            },
            q.waypoints_rad.len(),
            q.joint_length_rad,
            q.tip_length_m
        );
        if let Some(run) = &q.run {
            line.push_str(&format!(
                "; {} plant tracked within {:.4}/{:.4} rad",
                serde_name(&run.plant),
                run.max_abs_error_rad[0],
                run.max_abs_error_rad[1]
            ));
            if let Some(c) = run.min_clearance_m {
                line.push_str(&format!(", min clearance {c:.4} m"));
            }
            if run.collided {
                line.push_str(" (CONTACT)");
            }
        }
        println!("{line}");
    }
    println!("wrote {} files to {} in {:.0} ms", s.files.len(), out.display(), s.timing_ms.total);
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    #[test]
    fn cli_is_well_formed() {
        super::Cli::command().debug_assert();
    }
}
