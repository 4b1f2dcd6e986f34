//! `slosh-ecs sweep --slurm` for real: a one-node Slurm cluster on this machine (installed
//! from Debian's packages where it is missing), a 3-case sweep submitted as a job array,
//! `sweep collect`, and the collected metrics bitwise equal to the same sweep run locally.
//! Slow tier (`cargo test --release -- --ignored`); skipped, with the reason, only where
//! the machine cannot run Slurm (not root, no apt, or the daemons do not start).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn have(program: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

fn sh(script: &str) -> bool {
    Command::new("sh")
        .args(["-c", script])
        .status()
        .is_ok_and(|s| s.success())
}

/// Installs Slurm where it is missing; `Err` says why this machine cannot.
fn install() -> Result<(), String> {
    if have("sbatch") && have("slurmctld") && have("slurmd") && have("munged") {
        return Ok(());
    }
    if !sh("[ \"$(id -u)\" = 0 ]") || !have("apt-get") {
        return Err(
            "Slurm is not installed and this user cannot install it (needs root and apt-get)"
                .into(),
        );
    }
    if !sh(
        "DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge > /dev/null 2>&1 \
            || (apt-get update -q > /dev/null 2>&1 && DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge > /dev/null 2>&1)",
    ) {
        return Err("apt-get could not install slurm-wlm and munge".into());
    }
    Ok(())
}

/// A one-node cluster with its own configuration, state and ports under `dir`; returns the
/// configuration's path.
fn start_cluster(dir: &Path) -> Result<PathBuf, String> {
    std::fs::create_dir_all(dir.join("state")).unwrap();
    std::fs::create_dir_all(dir.join("spool")).unwrap();
    if !sh(
        "pgrep -x munged > /dev/null || { mkdir -p /etc/munge /var/lib/munge /var/log/munge /run/munge; \
            [ -f /etc/munge/munge.key ] || dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null; \
            chmod 400 /etc/munge/munge.key; munged --force; }",
    ) {
        return Err("munged does not start".into());
    }
    let host = String::from_utf8(Command::new("hostname").arg("-s").output().unwrap().stdout)
        .unwrap()
        .trim()
        .to_string();
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    let port = 20000 + std::process::id() % 20000;
    let d = dir.display();
    let conf = format!(
        "ClusterName=slosh\nSlurmctldHost={host}\nSlurmUser=root\nSlurmdUser=root\nAuthType=auth/munge\n\
         SlurmctldPort={port}\nSlurmdPort={}\nStateSaveLocation={d}/state\nSlurmdSpoolDir={d}/spool\n\
         SlurmctldPidFile={d}/slurmctld.pid\nSlurmdPidFile={d}/slurmd.pid\n\
         SlurmctldLogFile={d}/slurmctld.log\nSlurmdLogFile={d}/slurmd.log\n\
         ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nSelectType=select/cons_tres\n\
         SelectTypeParameters=CR_Core\nReturnToService=2\nMpiDefault=none\n\
         NodeName={host} CPUs={cpus} RealMemory=1000 State=UNKNOWN\n\
         PartitionName=debug Nodes={host} Default=YES MaxTime=INFINITE State=UP\n",
        port + 1
    );
    let path = dir.join("slurm.conf");
    std::fs::write(&path, conf).unwrap();
    let p = path.display();
    if !sh(&format!("slurmctld -f {p} && slurmd -f {p}")) {
        return Err(format!("slurmctld or slurmd does not start (logs in {d})"));
    }
    let started = Instant::now();
    while started.elapsed() < Duration::from_secs(30) {
        if sh(&format!("SLURM_CONF={p} sinfo -h -o %t | grep -q idle")) {
            return Ok(path);
        }
        std::thread::sleep(Duration::from_millis(500));
    }
    Err(format!("the node did not come up in 30 s (logs in {d})"))
}

fn sweep_command(out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_slosh-ecs"));
    c.args(["sweep", "scenes/linear_sway.ron"])
        .args(["--over", "motion.frequency=0.9w1:1.1w1:3"])
        .args([
            "--set",
            "fluid.spacing=0.03",
            "--set",
            "scheme.time_step=4.5e-4",
        ])
        .args(["--duration", "0.5", "--threads", "1"])
        .arg("--out")
        .arg(out)
        .current_dir(common::root());
    c
}

/// The table without the wall times: the rest must be the same to the bit.
fn without_wall_times(csv: &str) -> Vec<String> {
    csv.lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split(',').collect();
            f.remove(3);
            f.join(",")
        })
        .collect()
}

#[test]
#[ignore = "slow tier: installs and starts Slurm"]
fn a_sweep_through_a_local_slurm_cluster_gives_the_local_table() {
    if let Err(why) = install() {
        eprintln!("skipped: this machine cannot run Slurm: {why}");
        return;
    }
    let dir = std::env::temp_dir().join(format!("slosh-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let conf = match start_cluster(&dir.join("cluster")) {
        Ok(c) => c,
        Err(why) => {
            eprintln!("skipped: this machine cannot run Slurm: {why}");
            return;
        }
    };
    let shutdown = || {
        sh(&format!(
            "SLURM_CONF={} scontrol shutdown > /dev/null 2>&1",
            conf.display()
        ))
    };
    let (slurm, local) = (dir.join("slurm"), dir.join("local"));

    // --dry-run writes the job script and submits nothing.
    common::succeed(
        sweep_command(&slurm)
            .args(["--slurm", "--dry-run", "--time", "00:10:00"])
            .env("SLURM_CONF", &conf),
    );
    let script = std::fs::read_to_string(slurm.join("sweep.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --array=0,1,2"), "{script}");
    assert!(script.contains("#SBATCH --time=00:10:00"));
    assert!(!slurm.join("runs/case_000.mcap").exists());

    let submitted = common::succeed(
        sweep_command(&slurm)
            .arg("--slurm")
            .env("SLURM_CONF", &conf),
    );
    assert!(String::from_utf8_lossy(&submitted.stdout).contains("Submitted batch job"));
    let started = Instant::now();
    while !(0..3).all(|k| slurm.join(format!("runs/case_00{k}.status")).exists()) {
        if started.elapsed() > Duration::from_secs(300) {
            shutdown();
            panic!(
                "the job array did not finish in 300 s (logs in {})",
                slurm.display()
            );
        }
        std::thread::sleep(Duration::from_millis(500));
    }
    let collected = Command::new(env!("CARGO_BIN_EXE_slosh-ecs"))
        .args(["sweep", "collect"])
        .arg(&slurm)
        .output()
        .unwrap();
    shutdown();
    assert!(
        collected.status.success(),
        "{}",
        String::from_utf8_lossy(&collected.stderr)
    );
    let ran_here = sweep_command(&local).output().unwrap();
    assert!(ran_here.status.success());
    let table = |d: &Path| std::fs::read_to_string(d.join("sweep.csv")).unwrap();
    let (from_slurm, from_here) = (table(&slurm), table(&local));
    assert_eq!(from_slurm.lines().count(), 4, "{from_slurm}");
    assert_eq!(
        without_wall_times(&from_slurm),
        without_wall_times(&from_here)
    );
    assert!(slurm.join("response.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
