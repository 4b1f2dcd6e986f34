//! The scenes shipped in `scenes/`, compiled in: the validation suite and the studies start
//! from them, so they run from any directory and always match the files.

/// (file name, text) of every shipped scene.
pub const BUNDLED: [(&str, &str); 10] = [
    ("case1.ron", include_str!("../../scenes/case1.ron")),
    ("case2.ron", include_str!("../../scenes/case2.ron")),
    ("dam_break.ron", include_str!("../../scenes/dam_break.ron")),
    ("lobovsky.ron", include_str!("../../scenes/lobovsky.ron")),
    (
        "hydrostatic.ron",
        include_str!("../../scenes/hydrostatic.ron"),
    ),
    (
        "free_decay.ron",
        include_str!("../../scenes/free_decay.ron"),
    ),
    (
        "linear_sway.ron",
        include_str!("../../scenes/linear_sway.ron"),
    ),
    ("bouscasse.ron", include_str!("../../scenes/bouscasse.ron")),
    (
        "linear_roll.ron",
        include_str!("../../scenes/linear_roll.ron"),
    ),
    (
        "spheric10_lateral.ron",
        include_str!("../../scenes/spheric10_lateral.ron"),
    ),
];

/// A shipped scene by file name, parsed and checked, with `PATH=VALUE` overrides applied.
/// Panics on an unknown name or a bad override: both are programming errors of the caller
/// (the shipped scenes themselves are tested).
pub fn bundled(name: &str, overrides: &[String]) -> super::Scene {
    let (_, text) = BUNDLED
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("no shipped scene {name}"));
    super::load_str(text, &format!("scenes/{name}"), overrides)
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_shipped_scene_loads_and_matches_its_file() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
        let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".ron"))
            .collect();
        on_disk.sort();
        let mut shipped: Vec<String> = super::BUNDLED.iter().map(|(n, _)| n.to_string()).collect();
        shipped.sort();
        assert_eq!(on_disk, shipped, "scenes/ and the compiled-in list differ");
        for (name, _) in super::BUNDLED {
            let scene = super::bundled(name, &[]);
            assert!(scene.end_time > 0.0, "{name}");
        }
    }
}
