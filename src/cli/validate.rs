//! `slosh-ecs validate [--quick] [--only NAME]... [--out DIR] [--threads N] [--jobs J]`: runs
//! the validation cases, writes `DIR/validation.md`, `DIR/results.json` and one PNG per
//! case, and exits 1 if a metric misses its tolerance (2 on bad arguments).
//!
//! With `--jobs J` the cases run J at a time, each on its share of the threads: the results
//! do not depend on the thread count (the pair loops' fixed order), and on two cores two
//! cases on one worker each finish the quick suite sooner than one case at a time on both
//! (a case's own two-thread speed-up is about 1.6, docs/notes/performance-journal.md). The cases then
//! start longest first, by the time each took when it last ran into the same folder.

use crate::validation::{self, cases, report};
use clap::Args;
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Arguments of `validate`.
#[derive(Args, Debug, Clone)]
pub struct ValidateArgs {
    /// Coarse spacings and short times (a few minutes on 2 cores; what the tests run).
    #[arg(long)]
    pub quick: bool,
    /// Run only this case (or the cases it is a prefix of); repeatable. Results of cases
    /// not rerun stay in the report.
    #[arg(long, value_name = "NAME")]
    pub only: Vec<String>,
    /// Output folder.
    #[arg(long, default_value = "out/validation")]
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
    /// Cases run at once, each on `threads / jobs` workers (at least one).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// List the cases and exit.
    #[arg(long)]
    pub list: bool,
}

/// Runs the suite; returns the exit code.
pub fn validate(args: &ValidateArgs) -> i32 {
    let selected = match cases::select(&args.only) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    if args.list {
        for c in cases::all() {
            println!("{:<20} {}", c.name, c.title);
        }
        return 0;
    }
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
    // The kept results must be readable before an hour of runs, not after.
    let kept = match report::load_results(&args.out) {
        Ok(kept) => kept,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    if args.jobs == 0 {
        eprintln!("error: --jobs 0: must be at least 1");
        return 2;
    }
    let jobs = args.jobs.min(selected.len()).max(1);
    let mut selected = selected;
    if jobs > 1 {
        // Longest first, by the CPU time each case took when it last ran at this level
        // (cases without one first, in the order selected): a long case started last would
        // run alone at the end on its share of the threads.
        let cost = |case: &validation::Case| {
            kept.get(case.name)
                .filter(|r| r.level == level)
                .map_or(f64::INFINITY, |r| r.wall_s * r.threads as f64)
        };
        selected.sort_by(|a, b| cost(b).total_cmp(&cost(a)));
    }
    let workers = (pool.current_num_threads() / jobs).max(1);
    let pools = if jobs == 1 {
        vec![pool]
    } else {
        match (0..jobs)
            .map(|_| super::thread_pool(Some(workers)))
            .collect::<Result<Vec<_>, _>>()
        {
            Ok(p) => p,
            Err(e) => {
                eprintln!("error: {e}");
                return 2;
            }
        }
    };
    let order: Vec<&str> = cases::all().iter().map(|c| c.name).collect();
    let next = AtomicUsize::new(0);
    // Cases finished, cases missed, and the first error writing the report.
    let progress = Mutex::new((0, 0, None::<String>));
    std::thread::scope(|scope| {
        for pool in &pools {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(case) = selected.get(k) else { break };
                    if progress.lock().expect("progress").2.is_some() {
                        break;
                    }
                    eprintln!("[{}/{}] {} ...", k + 1, selected.len(), case.name);
                    let result = pool.install(|| validation::run_case(case, level, &args.out));
                    let mut done = progress.lock().expect("progress");
                    done.0 += 1;
                    if jobs > 1 {
                        // Another case may have started since this one did.
                        eprintln!("  {} ({} of {} done):", case.name, done.0, selected.len());
                    }
                    print_result(&result);
                    if !result.passed() {
                        done.1 += 1;
                    }
                    // The report is rewritten after every case: an interrupted suite keeps
                    // what it did.
                    if let Err(e) = report::update(&args.out, &[result], &order) {
                        done.2.get_or_insert(format!("writing the report: {e}"));
                    }
                }
            });
        }
    });
    let (_, missed, error) = progress.into_inner().expect("progress");
    if let Some(e) = error {
        eprintln!("error: {e}");
        return 2;
    }
    println!(
        "{} of {} cases pass; report: {}",
        selected.len() - missed,
        selected.len(),
        args.out.join(report::REPORT_FILE).display()
    );
    i32::from(missed > 0)
}

/// A finished case's metrics, failure and verdict, on stderr.
fn print_result(result: &validation::CaseResult) {
    for m in &result.metrics {
        eprintln!(
            "    {}: {} {} (tolerance {}) {}",
            m.name,
            validation::number(m.value),
            m.unit,
            m.tolerance.describe(),
            if m.passed() { "pass" } else { "MISS" }
        );
    }
    if let Some(f) = &result.failure {
        eprintln!("    the run failed: {f}");
    }
    eprintln!(
        "    {} in {:.1} s",
        if result.passed() { "pass" } else { "MISS" },
        result.wall_s
    );
}
