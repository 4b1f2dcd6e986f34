//! The Slurm form of a sweep: the job array script (`--slurm`) and `sweep collect`.

use super::table::Row;
use super::{Case, Plan, SweepArgs, case_command, forcing_frequency, metrics};
use std::path::Path;

/// The manifest `collect` rebuilds a Slurm sweep from.
const MANIFEST: &str = "sweep.json";

/// Writes `DIR/sweep.sbatch` (a job array, one task per case not yet done, each running
/// this binary on its case and leaving its exit status and wall time in
/// `runs/case_NNN.status`) and `DIR/sweep.json`, then submits it unless `--dry-run`.
pub(super) fn submit(args: &SweepArgs) -> Result<(), String> {
    let plan = Plan::new(args)?;
    let done = plan.finished_rows();
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this program: {e}"))?;
    let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    // The tasks run wherever Slurm starts them: every path in their commands is absolute.
    let mut args = args.clone();
    args.scene = args.scene.as_deref().map(absolute);
    args.scheme = args.scheme.as_deref().map(absolute);
    args.out = absolute(&args.out);
    let plan = Plan {
        runs: absolute(&plan.runs),
        csv_path: absolute(&plan.csv_path),
        ..plan
    };
    let todo: Vec<&Case> = plan
        .all
        .iter()
        .filter(|c| !done.contains_key(&c.index))
        .collect();
    if todo.is_empty() {
        eprintln!("sweep: every case has run; nothing to submit");
        return Ok(());
    }
    let threads = args.threads.unwrap_or(1).max(1);
    let mut script = String::from("#!/bin/bash\n");
    script += &format!("#SBATCH --job-name=slosh-sweep\n#SBATCH --cpus-per-task={threads}\n");
    let list: Vec<String> = todo.iter().map(|c| c.index.to_string()).collect();
    script += &format!("#SBATCH --array={}\n", list.join(","));
    script += &format!("#SBATCH --output={}/case_%a.log\n", plan.runs.display());
    if let Some(p) = &args.partition {
        script += &format!("#SBATCH --partition={p}\n");
    }
    if let Some(t) = &args.time {
        script += &format!("#SBATCH --time={t}\n");
    }
    script += "\n# One task per case: this binary on the case's scene values (slosh-ecs sweep --slurm).\n";
    script += "case \"$SLURM_ARRAY_TASK_ID\" in\n";
    for case in &todo {
        let words: Vec<String> = case_command(&args, &exe, &plan, case)
            .into_iter()
            .chain([
                "--threads".to_string(),
                "${SLURM_CPUS_PER_TASK:-1}".to_string(),
            ])
            .map(|w| shell_word(&w))
            .collect();
        script += &format!(
            "  {})\n    CASE={}\n    set -- {}\n    ;;\n",
            case.index,
            case.name(),
            words.join(" ")
        );
    }
    script += "  *) echo \"no case $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\nesac\n";
    script += &format!(
        "STARTED=$(date +%s.%N)\n\"$@\" 2> {runs}/$CASE.err\nSTATUS=$?\nENDED=$(date +%s.%N)\n\
         echo \"$STATUS $(awk \"BEGIN {{ print $ENDED - $STARTED }}\")\" > {runs}/$CASE.status\nexit $STATUS\n",
        runs = plan.runs.display()
    );
    for case in &todo {
        let _ = std::fs::remove_file(plan.runs.join(format!("{}.status", case.name())));
    }
    let script_path = args.out.join("sweep.sbatch");
    std::fs::write(&script_path, script).map_err(|e| format!("{}: {e}", script_path.display()))?;
    let manifest = serde_json::to_string_pretty(&args).map_err(|e| e.to_string())?;
    std::fs::write(args.out.join(MANIFEST), manifest)
        .map_err(|e| format!("{}: {e}", args.out.display()))?;
    eprintln!(
        "sweep: {} of {} cases in {}",
        todo.len(),
        plan.all.len(),
        script_path.display()
    );
    if args.dry_run {
        return Ok(());
    }
    let out = std::process::Command::new("sbatch")
        .arg(&script_path)
        .output()
        .map_err(|e| format!("sbatch: cannot run it ({e}): is Slurm installed here? --dry-run writes the script only"))?;
    if !out.status.success() {
        return Err(format!(
            "sbatch refused {}: {}",
            script_path.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    print!("{}", String::from_utf8_lossy(&out.stdout));
    eprintln!(
        "sweep: when the job has ended, `slosh-ecs sweep collect {}` builds the table",
        args.out.display()
    );
    Ok(())
}

/// `word` quoted for bash where it must be; `${...}` left to expand.
fn shell_word(word: &str) -> String {
    if word.starts_with("${") {
        return format!("\"{word}\"");
    }
    if word
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || "-_./=:+,".contains(c))
    {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

/// `sweep collect DIR`: the rows of a Slurm sweep's cases from their status files, error
/// logs and run files, then the table and the plot as a local sweep writes them.
pub(super) fn collect(dir: &Path) -> Result<usize, String> {
    let manifest = dir.join(MANIFEST);
    let text = std::fs::read_to_string(&manifest).map_err(|e| {
        format!(
            "{}: cannot read ({e}): not a `sweep --slurm` folder?",
            manifest.display()
        )
    })?;
    let args: SweepArgs =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", manifest.display()))?;
    let plan = Plan::new(&args)?;
    let mut rows = plan.finished_rows();
    let mut missing = 0;
    for case in &plan.all {
        if rows.contains_key(&case.index) {
            continue;
        }
        let status_path = plan.runs.join(format!("{}.status", case.name()));
        let Ok(status) = std::fs::read_to_string(&status_path) else {
            missing += 1;
            continue;
        };
        let mut words = status.split_whitespace();
        let code = words.next().and_then(|w| w.parse().ok()).unwrap_or(-1);
        let wall_s = words
            .next()
            .and_then(|w| w.parse().ok())
            .unwrap_or(f64::NAN);
        let stderr = std::fs::read_to_string(plan.runs.join(format!("{}.err", case.name())))
            .unwrap_or_default();
        let diagnosis = stderr
            .lines()
            .rev()
            .find(|l| l.starts_with("error"))
            .unwrap_or("")
            .to_string();
        let file = plan.run_file(case);
        let metrics = metrics::measure(&file, forcing_frequency(&plan.scenes[case.index]))
            .unwrap_or_default();
        rows.insert(
            case.index,
            Row {
                status: code,
                wall_s,
                diagnosis,
                metrics,
            },
        );
    }
    if missing > 0 {
        eprintln!(
            "sweep: {missing} cases have not finished (no status file yet); collect again later"
        );
    }
    plan.finish(&args, &rows).map(|failed| failed.max(missing))
}
