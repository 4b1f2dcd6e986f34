//! The engine (`src/`) does not depend on the stock systems (`systems/`): they are plugins
//! on its public API, as a user's are, so that replacing one (a new wall treatment, a new
//! shifting, a new probe) never needs an engine change. Only the places that compose them
//! may name the systems (`systems::`, `crate::systems`): `Simulation::from_scene` (the stock
//! plugins a scene switches on), the scene blocks' registry (`scene/blocks.rs`: the stock
//! blocks a scene file may hold, registered before any scene is read), the validation suite
//! (which reads the stock probes' readings) and the studies (which vary the stock scheme's
//! blocks). `lib.rs` declares the module (`pub mod systems`), which neither pattern matches.
//!
//! And the engine does not depend on its front ends: the modules that hold the data model,
//! the schedule, the scene and the simulation name neither the output nor the command
//! line, the validation suite, the studies, the sweeps, the pictures, the profiler or the
//! checkpoints, which are built on them (so that each front end can change, or be left
//! out, without touching the engine).

use std::path::Path;

const MAY_NAME_THE_SYSTEMS: [&str; 4] = [
    "simulation.rs",
    "scene/blocks.rs",
    "validation/",
    "studies/",
];

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Every Rust file under `src/`: its path relative to `src/` (with `/`) and its text.
fn source_files() -> Vec<(String, String)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    assert!(files.len() > 20, "{} files under src/", files.len());
    files
        .into_iter()
        .map(|file| {
            let relative = file
                .strip_prefix(&src)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            (relative, std::fs::read_to_string(&file).unwrap())
        })
        .collect()
}

/// The lines of the files `select` picks for which `offends` holds, as `src/file:line: text`.
fn offending_lines(select: impl Fn(&str) -> bool, offends: impl Fn(&str) -> bool) -> Vec<String> {
    let mut offenders = Vec::new();
    for (relative, text) in source_files().iter().filter(|(r, _)| select(r)) {
        for (n, line) in text.lines().enumerate() {
            if offends(line) {
                offenders.push(format!("src/{relative}:{}: {}", n + 1, line.trim()));
            }
        }
    }
    offenders
}

#[test]
fn engine_modules_do_not_name_the_stock_systems() {
    let offenders = offending_lines(
        |file| {
            !MAY_NAME_THE_SYSTEMS
                .iter()
                .any(|allowed| file.starts_with(allowed))
        },
        |line| line.contains("systems::") || line.contains("crate::systems"),
    );
    assert!(offenders.is_empty(), "{}", offenders.join("\n"));
}

/// The engine's modules (files and folders under `src/`).
const ENGINE: [&str; 15] = [
    "clock.rs",
    "diagnostics.rs",
    "fluid.rs",
    "kernel.rs",
    "math.rs",
    "motion.rs",
    "neighbours/",
    "particles/",
    "probe_topics.rs",
    "run_stats.rs",
    "scene/",
    "schedule.rs",
    "simulation.rs",
    "tank.rs",
    "workers.rs",
];

/// The modules built on the engine.
const FRONT_ENDS: [&str; 9] = [
    "output",
    "cli",
    "validation",
    "studies",
    "sweep",
    "render",
    "plot",
    "profile",
    "checkpoint",
];

/// Whether `line` names `module` of the crate: `crate::module` or `module` inside a
/// `crate::{...}` list.
fn names_module(line: &str, module: &str) -> bool {
    let is_path_end = |rest: &str| !rest.starts_with(|c: char| c.is_alphanumeric() || c == '_');
    if let Some(at) = line.find(&format!("crate::{module}")) {
        return is_path_end(&line[at + "crate::".len() + module.len()..]);
    }
    line.find("crate::{").is_some_and(|at| {
        line[at..]
            .split(|c: char| !(c.is_alphanumeric() || c == '_'))
            .any(|word| word == module)
    })
}

#[test]
fn the_engine_does_not_name_its_front_ends() {
    let is_engine = |file: &str| ENGINE.iter().any(|engine| file.starts_with(engine));
    let engine_files = source_files().iter().filter(|(r, _)| is_engine(r)).count();
    assert!(engine_files > 20, "{engine_files} engine files");
    let offenders = offending_lines(is_engine, |line| {
        FRONT_ENDS.iter().any(|module| names_module(line, module))
    });
    assert!(offenders.is_empty(), "{}", offenders.join("\n"));
}

#[test]
fn a_front_end_path_is_recognised_and_a_longer_name_is_not() {
    assert!(names_module("use crate::output::ProbeTopics;", "output"));
    assert!(names_module("use crate::{clock, output};", "output"));
    assert!(!names_module("use crate::outputs::X;", "output"));
    assert!(!names_module(
        "use crate::probe_topics::ProbeTopics;",
        "output"
    ));
}

#[test]
fn the_readmes_module_map_names_every_module() {
    // Every file and folder of `src/` and `systems/` (lib.rs and main.rs, which every crate
    // has, and systems/mod.rs, the folder's own, aside) is in the README's module map.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let start = readme
        .find("## Architecture")
        .expect("an Architecture section");
    let map = &readme[start..];
    let map = &map[..map.find("```\n\n").expect("the map's code block")];
    let mut missing = Vec::new();
    for dir in ["src", "systems"] {
        for entry in std::fs::read_dir(root.join(dir)).unwrap() {
            let name = entry.unwrap().file_name().into_string().unwrap();
            if ["lib.rs", "main.rs", "mod.rs"].contains(&name.as_str()) {
                continue;
            }
            let named = map
                .split(|c: char| c.is_whitespace() || ",:()".contains(c))
                .any(|word| word == name || word == format!("{name}/"));
            if !named {
                missing.push(format!("{dir}/{name}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "not in the README's module map: {missing:?}"
    );
}
