//! `slosh-ecs validate [--quick] [--only NAME]... [--out DIR] [--threads N]`: runs the
//! validation cases, writes `DIR/validation.md`, `DIR/results.json` and one PNG per case,
//! and exits 1 if a metric misses its tolerance (2 on bad arguments).

use crate::validation::{self, cases, report};
use clap::Args;
use std::path::PathBuf;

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
    let (pool, level) = match super::batch_setup(&args.out, args.threads, args.quick) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    // The kept results must be readable before an hour of runs, not after.
    if let Err(e) = report::load_results(&args.out) {
        eprintln!("error: {e}");
        return 2;
    }
    let order: Vec<&str> = cases::all().iter().map(|c| c.name).collect();
    let mut missed = 0;
    for (k, case) in selected.iter().enumerate() {
        eprintln!("[{}/{}] {} ...", k + 1, selected.len(), case.name);
        let result = pool.install(|| validation::run_case(case, level, &args.out));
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
        if !result.passed() {
            missed += 1;
        }
        // The report is rewritten after every case: an interrupted suite keeps what it did.
        if let Err(e) = report::update(&args.out, &[result], &order) {
            eprintln!("error: writing the report: {e}");
            return 2;
        }
    }
    println!(
        "{} of {} cases pass; report: {}",
        selected.len() - missed,
        selected.len(),
        args.out.join(report::REPORT_FILE).display()
    );
    i32::from(missed > 0)
}
