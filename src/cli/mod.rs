//! The command line: `slosh-ecs SCENE.ron [options]` runs a scene (`run`); the subcommands
//! `inspect`, `export`, `render`, `bench`, `validate`, `study` and `sweep` read or draw a run's file, time the step,
//! and run the validation suite and the studies (one module each; README.md lists the
//! options).

mod bench;
mod export;
mod inspect;
mod render;
mod run;
mod study;
mod sweep;
mod validate;

pub use bench::{BenchArgs, bench, peak_rss_bytes};
pub use export::export;
pub use inspect::inspect;
pub use run::{RunArgs, load_scene, run, thread_pool};
pub use study::{StudyArgs, StudyKind, study};
pub use validate::{ValidateArgs, validate};

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// Command-line interface.
#[derive(Parser, Debug)]
#[command(
    name = "slosh-ecs",
    version,
    about = "WCSPH sloshing in moving tanks: runs a RON scene and logs it to MCAP",
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
pub struct Cli {
    /// A subcommand; without one, runs the scene.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Run a scene.
    #[command(flatten)]
    pub run: RunArgs,
}

/// Subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Print the channels, message counts, time span and run metadata of an MCAP file.
    Inspect {
        /// The MCAP file.
        file: PathBuf,
    },
    /// Time a scene's full step without output; prints one line of JSON.
    Bench(BenchArgs),
    /// Run the validation suite against exact answers and measured data; writes a
    /// markdown report with plots. Exit 1 if a metric misses its tolerance.
    Validate(ValidateArgs),
    /// Run a study: `speed-accuracy` (error against cost, Pareto front) or `stability`
    /// (where the scheme's variants fail); writes CSV, PNG and markdown.
    Study(StudyArgs),
    /// Run a scene over a grid of settings (`--over PATH=START:STOP:N`), J cases at a time;
    /// writes each run, `sweep.csv` (metrics per case) and `response.png`.
    Sweep(sweep::SweepArgs),
    /// Draw a run's particles as PNG frames (and a GIF movie): coloured by a field, in the
    /// moving tank, with a colour bar and the time.
    Render(render::RenderArgs),
    /// Write one JSON topic (a probe, /stats) of an MCAP file as CSV.
    Export {
        /// The MCAP file.
        file: PathBuf,
        /// The topic, e.g. /probes/left.
        #[arg(long)]
        topic: String,
        /// CSV output. CSV is the only format, written with or without this flag; the flag
        /// keeps the documented form `export RUN.mcap --topic T --csv` explicit, and leaves
        /// room for other formats without changing what it means.
        #[arg(long)]
        csv: bool,
        /// Output file [default: standard output].
        #[arg(long)]
        output: Option<PathBuf>,
    },
}

/// Reads the `--scheme` file of `validate` or `study` and has every shipped scene use it and
/// then the `--set` overrides; the error is the one-line message for exit code 2.
fn use_for_bundled(path: Option<&std::path::Path>, overrides: &[String]) -> Result<(), String> {
    let scheme = path
        .map(crate::scene::SchemeFile::read)
        .transpose()
        .map_err(|e| e.to_string())?;
    crate::scene::use_scheme_for_bundled(scheme).map_err(|e| e.to_string())?;
    crate::scene::use_overrides_for_bundled(overrides.to_vec()).map_err(|e| e.to_string())
}

/// What `validate` and `study` share before they run: the output folder (created), the
/// worker pool and the level. An error is the one-line message for exit code 2.
fn batch_setup(
    out: &std::path::Path,
    threads: Option<usize>,
    quick: bool,
) -> Result<(rayon::ThreadPool, crate::validation::Level), String> {
    std::fs::create_dir_all(out)
        .map_err(|e| format!("--out {}: cannot create the folder: {e}", out.display()))?;
    let pool = thread_pool(threads)?;
    let level = if quick {
        crate::validation::Level::Quick
    } else {
        crate::validation::Level::Full
    };
    Ok((pool, level))
}

/// Why this build cannot read an MCAP file's records, where the cause is the build and not
/// damage to the file: chunks in a compression the `mcap` crate was built without (lz4:
/// this engine writes zstd, Cargo.toml). `None` for any other error.
fn unsupported_compression(path: &std::path::Path, e: &mcap::McapError) -> Option<String> {
    match e {
        mcap::McapError::UnsupportedCompression(format) => Some(format!(
            "{}: its chunks are compressed with `{format}`; slosh-ecs reads zstd-compressed and \
             uncompressed MCAP files, as it writes: recompress this one with zstd to read it here",
            path.display()
        )),
        _ => None,
    }
}

/// The checkpoint `--resume` names, read for the scene `scene_text` (none without
/// `--resume`). An error is the one-line message for exit code 2.
fn read_resume<'a>(
    path: Option<&'a std::path::Path>,
    scene_text: &str,
) -> Result<Option<(&'a std::path::Path, crate::checkpoint::Checkpoint)>, String> {
    path.map(|path| {
        crate::checkpoint::Checkpoint::read_for(path, scene_text)
            .map(|checkpoint| (path, checkpoint))
            .map_err(|e| format!("{}: {e}", path.display()))
    })
    .transpose()
}

/// Entry point of the binary; returns the process exit code (0 success, 1 run failed part
/// way, 2 bad input).
pub fn main() -> i32 {
    let cli = Cli::parse();
    match cli.command {
        None => run(&cli.run),
        Some(Command::Inspect { file }) => inspect(&file),
        Some(Command::Bench(args)) => bench(&args),
        Some(Command::Validate(args)) => validate(&args),
        Some(Command::Study(args)) => study(&args),
        Some(Command::Render(args)) => render::render(&args),
        Some(Command::Sweep(args)) => sweep::sweep(&args),
        Some(Command::Export {
            file,
            topic,
            output,
            ..
        }) => export(&file, &topic, output.as_deref()),
    }
}
