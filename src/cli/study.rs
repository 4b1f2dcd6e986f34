//! `slosh-ecs study speed-accuracy|stability [--quick] [--out DIR] [--threads N]`: the
//! studies of `crate::studies`, written as CSV, PNG and markdown into DIR.

use crate::studies::{speed_accuracy, stability};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// Which study.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum StudyKind {
    /// Error against cost over spacings and scheme variants, with the Pareto front.
    SpeedAccuracy,
    /// The variants that break, when and how.
    Stability,
}

/// Arguments of `study`.
#[derive(Args, Debug, Clone)]
pub struct StudyArgs {
    /// The study.
    pub kind: StudyKind,
    /// Coarse and short (what the tests run).
    #[arg(long)]
    pub quick: bool,
    /// Output folder.
    #[arg(long, default_value = "out/studies")]
    pub out: PathBuf,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// A scheme file whose fields replace those of every case's scene (e.g.
    /// scenes/schemes/paper.ron); the report's commands name it.
    #[arg(long, value_name = "FILE")]
    pub scheme: Option<PathBuf>,
    /// Override a field of every case's scene, after the scheme file (e.g. `--set
    /// scheme.pair_kernels=Lanes`, `--set fluid.perturbation=1e-12`); the cases' own
    /// settings (spacing, duration, motion) apply after it. Repeatable.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
}

/// Runs a study; returns the exit code (0 done, 2 bad arguments or unwritable output).
pub fn study(args: &StudyArgs) -> i32 {
    if let Err(e) = super::use_for_bundled(args.scheme.as_deref(), &args.set) {
        eprintln!("error: {e}");
        return 2;
    }
    let (pool, level) = match super::batch_setup(&args.out, args.threads, args.quick) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    let written = pool.install(|| match args.kind {
        StudyKind::SpeedAccuracy => speed_accuracy::run(level, &args.out).map(|p| {
            format!(
                "{} configurations, {} on the Pareto front",
                p.len(),
                p.iter().filter(|p| p.pareto).count()
            )
        }),
        StudyKind::Stability => stability::run(level, &args.out).map(|s| {
            let failed = s.outcomes.iter().filter(|o| o.failed_at.is_some()).count();
            format!("{} variants, {failed} failed", s.outcomes.len())
        }),
    });
    match written {
        Ok(line) => {
            println!("{line}; results in {}", args.out.display());
            0
        }
        Err(e) => {
            eprintln!("error: writing into {}: {e}", args.out.display());
            2
        }
    }
}
