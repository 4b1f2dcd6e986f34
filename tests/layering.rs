//! The engine (`src/`) does not depend on the stock systems (`systems/`): they are plugins
//! on its public API, as a user's are, so that replacing one (a new wall treatment, a new
//! shifting, a new probe) never needs an engine change. Only the places that compose them
//! may name the systems (`systems::`, `crate::systems`): `Simulation::from_scene` (the stock
//! plugins a scene switches on), the scene blocks' registry (`scene/blocks.rs`: the stock
//! blocks a scene file may hold, registered before any scene is read), the validation suite
//! (which reads the stock probes' readings) and the studies (which vary the stock scheme's
//! blocks). `lib.rs` declares the module (`pub mod systems`), which neither pattern matches.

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

#[test]
fn engine_modules_do_not_name_the_stock_systems() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    assert!(files.len() > 20, "{} files under src/", files.len());
    let mut offenders = Vec::new();
    for file in files {
        let relative = file
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if MAY_NAME_THE_SYSTEMS
            .iter()
            .any(|allowed| relative.starts_with(allowed))
        {
            continue;
        }
        let text = std::fs::read_to_string(&file).unwrap();
        for (n, line) in text.lines().enumerate() {
            if line.contains("systems::") || line.contains("crate::systems") {
                offenders.push(format!("src/{relative}:{}: {}", n + 1, line.trim()));
            }
        }
    }
    assert!(offenders.is_empty(), "{}", offenders.join("\n"));
}
