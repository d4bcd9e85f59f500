//! `turbida`: render a scene (native JSON or Mitsuba 3 XML) to EXR/PNG/PFM.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Duration;

use anyhow::{Context, bail};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use turbida::integrator::{Progress, RenderOptions};

/// A physically based spectral renderer for participating media.
#[derive(Parser, Debug)]
#[command(name = "turbida", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene to an image (the built-in default scene when no SCENE is given).
    Render(RenderArgs),
    /// Print what a scene file loads to.
    Info {
        /// Scene file: `.json` (native) or `.xml` (Mitsuba 3).
        scene: PathBuf,
        /// Define or override a Mitsuba `<default>` parameter.
        #[arg(short = 'D', value_name = "NAME=VALUE")]
        define: Vec<String>,
    },
}

#[derive(clap::Args, Debug)]
struct RenderArgs {
    /// Scene file: `.json` (native) or `.xml` (Mitsuba 3).
    scene: Option<PathBuf>,
    /// Output image; the extension picks the format (.exr, .png, .pfm). Default: turbida.exr
    /// plus turbida.png beside it.
    #[arg(short, long, value_name = "OUT")]
    output: Option<PathBuf>,
    /// Samples per pixel (overrides the scene's sampler).
    #[arg(long, value_name = "N")]
    spp: Option<u32>,
    /// Random seed (overrides the scene's sampler).
    #[arg(long, value_name = "N")]
    seed: Option<u32>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Stop after the pass during which this many seconds have elapsed.
    #[arg(long, value_name = "SECONDS")]
    time_limit: Option<f64>,
    /// Exposure in stops applied to the PNG.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    exposure: f32,
    /// Define or override a Mitsuba `<default>` parameter.
    #[arg(short = 'D', value_name = "NAME=VALUE")]
    define: Vec<String>,
}

fn parse_defines(defs: &[String]) -> anyhow::Result<Vec<(String, String)>> {
    defs.iter()
        .map(|d| match d.split_once('=') {
            Some((k, v)) if !k.is_empty() => Ok((k.to_string(), v.to_string())),
            _ => bail!("-D expects NAME=VALUE, got \"{d}\""),
        })
        .collect()
}

/// More worker threads than this is a mistake, not a machine.
const MAX_THREADS: usize = 1024;

/// Refuse an output path we cannot write *before* spending minutes rendering.
fn check_output_path(p: &Path) -> anyhow::Result<()> {
    let ext = p
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("exr" | "png" | "pfm") => {}
        _ => bail!(
            "{}: unsupported output format; expected a .exr, .png or .pfm file name",
            p.display()
        ),
    }
    if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            bail!(
                "{}: the folder {} does not exist",
                p.display(),
                dir.display()
            );
        }
    }
    Ok(())
}

fn load(scene: Option<&Path>, defines: &[String]) -> anyhow::Result<turbida::scene::Scene> {
    let defines = parse_defines(defines)?;
    Ok(match scene {
        Some(p) => turbida::load_file(p, &defines)?,
        None => turbida::default_scene()?,
    })
}

fn render(args: &RenderArgs) -> anyhow::Result<()> {
    let scene = load(args.scene.as_deref(), &args.define)?;
    let outputs: Vec<PathBuf> = match &args.output {
        Some(p) => vec![p.clone()],
        None => vec![PathBuf::from("turbida.exr"), PathBuf::from("turbida.png")],
    };
    for o in &outputs {
        check_output_path(o)?;
    }
    if let Some(t) = args.time_limit {
        if !(t.is_finite() && t > 0.0) {
            bail!("--time-limit expects a positive number of seconds, got {t}");
        }
    }
    if args.threads == Some(0) {
        bail!("--threads expects at least 1");
    }
    if args.threads.is_some_and(|t| t > MAX_THREADS) {
        bail!("--threads expects at most {MAX_THREADS}");
    }
    if args.spp == Some(0) {
        bail!("--spp expects at least 1 sample per pixel");
    }
    let opts = RenderOptions {
        spp: args.spp,
        seed: args.seed,
        threads: args.threads,
        time_limit: args.time_limit.map(Duration::from_secs_f64),
    };
    let progress = Arc::new(Progress::default());
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(1)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {percent}% {msg} ETA {eta}",
        )
        .expect("static template")
        .progress_chars("=> "),
    );
    let (bar2, prog2) = (bar.clone(), progress.clone());
    let ticker = std::thread::spawn(move || {
        let start = std::time::Instant::now();
        loop {
            let total = prog2.samples_total.load(Ordering::Relaxed).max(1);
            let done = prog2.samples_done.load(Ordering::Relaxed);
            bar2.set_length(total);
            bar2.set_position(done);
            let rate = done as f64 / start.elapsed().as_secs_f64().max(1e-3);
            bar2.set_message(format!("{:.2} M samples/s", rate / 1e6));
            if done >= total || bar2.is_finished() {
                break;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    });
    let out = turbida::integrator::render(&scene, &opts, &progress);
    bar.finish_and_clear();
    let _ = ticker.join();
    let out = out?;
    for o in &outputs {
        out.image
            .write(o, args.exposure)
            .map_err(anyhow::Error::msg)?;
    }
    let px = u64::from(scene.film.width) * u64::from(scene.film.height) * u64::from(out.spp);
    eprintln!(
        "rendered {}x{} at {} spp in {:.2} s ({:.2} M samples/s) -> {}",
        scene.film.width,
        scene.film.height,
        out.spp,
        out.elapsed.as_secs_f64(),
        px as f64 / out.elapsed.as_secs_f64().max(1e-9) / 1e6,
        outputs
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    if out.nonfinite_samples > 0 {
        eprintln!(
            "warning: {} samples had NaN or infinite radiance and were dropped",
            out.nonfinite_samples
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    // A bug must still end in a one-paragraph message, never a backtrace.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("error: internal error in turbida (please report it): {info}");
    }));
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Render(args) => render(args),
        Command::Info { scene, define } => load(Some(scene), define)
            .with_context(|| format!("cannot load {}", scene.display()))
            .map(|s| print!("{}", turbida::scene::describe(&s))),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
