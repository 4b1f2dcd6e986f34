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

/// (file name, text) of every shipped scheme file, `scenes/schemes/`.
pub const SCHEMES: [(&str, &str); 2] = [
    ("paper.ron", include_str!("../../scenes/schemes/paper.ron")),
    (
        "low_dissipation.ron",
        include_str!("../../scenes/schemes/low_dissipation.ron"),
    ),
];

/// A shipped scheme file by file name. Panics on an unknown name (a programming error of
/// the caller; the shipped files themselves are tested).
pub fn shipped_scheme(name: &str) -> super::SchemeFile {
    let (_, text) = SCHEMES
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("no shipped scheme {name}"));
    super::SchemeFile::parse(text, &format!("scenes/schemes/{name}"))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The scheme file that [`bundled`] applies to every shipped scene (`validate --scheme`,
/// `study --scheme`): one per process, as the command line sets it.
static BUNDLED_SCHEME: std::sync::RwLock<Option<super::SchemeFile>> = std::sync::RwLock::new(None);

/// Makes [`bundled`] apply `scheme` to every shipped scene from now on (`None`: the scenes'
/// own schemes). Checks first that it applies to each of them: the error names the scheme
/// file, the field and the scene it does not fit.
pub fn use_scheme_for_bundled(scheme: Option<super::SchemeFile>) -> Result<(), super::SceneError> {
    if let Some(scheme) = &scheme {
        for (name, text) in BUNDLED {
            super::load_str_with_scheme(text, &format!("scenes/{name}"), Some(scheme), &[])
                .map_err(|mut e| {
                    e.message = format!("{} (in scenes/{name})", e.message);
                    e
                })?;
        }
    }
    *BUNDLED_SCHEME.write().unwrap_or_else(|e| e.into_inner()) = scheme;
    Ok(())
}

/// The `PATH=VALUE` overrides that [`bundled`] applies to every shipped scene after the
/// scheme file and before the caller's own (`validate --set`, `study --set`).
static BUNDLED_OVERRIDES: std::sync::RwLock<Vec<String>> = std::sync::RwLock::new(Vec::new());

/// Makes [`bundled`] apply `overrides` to every shipped scene from now on, after the scheme
/// file of [`use_scheme_for_bundled`] (call that first). Checks first that they apply to
/// each scene: the error names the override and the scene.
pub fn use_overrides_for_bundled(overrides: Vec<String>) -> Result<(), super::SceneError> {
    let scheme = BUNDLED_SCHEME.read().unwrap_or_else(|e| e.into_inner());
    for (name, text) in BUNDLED {
        super::load_str_with_scheme(text, &format!("scenes/{name}"), scheme.as_ref(), &overrides)
            .map_err(|mut e| {
            e.message = format!("{} (in scenes/{name})", e.message);
            e
        })?;
    }
    *BUNDLED_OVERRIDES.write().unwrap_or_else(|e| e.into_inner()) = overrides;
    Ok(())
}

/// The file of the scheme [`bundled`] applies, as named on the command line, if any.
pub fn bundled_scheme() -> Option<String> {
    BUNDLED_SCHEME
        .read()
        .unwrap_or_else(|e| e.into_inner())
        .as_ref()
        .map(|s| s.origin.clone())
}

/// ` --scheme FILE` and ` --set 'PATH=VALUE'` for the commands a report prints, or nothing
/// without a scheme file or overrides.
pub fn scheme_flag() -> String {
    let mut flags = bundled_scheme().map_or(String::new(), |f| format!(" --scheme {f}"));
    for o in BUNDLED_OVERRIDES
        .read()
        .unwrap_or_else(|e| e.into_inner())
        .iter()
    {
        flags.push_str(&format!(" --set '{o}'"));
    }
    flags
}

/// A shipped scene by file name, parsed and checked, with the scheme file of
/// [`use_scheme_for_bundled`], the overrides of [`use_overrides_for_bundled`] and then
/// `overrides` applied. Panics on an unknown
/// name or a bad override: both are programming errors of the caller (the shipped scenes
/// themselves are tested).
pub fn bundled(name: &str, overrides: &[String]) -> super::Scene {
    let (_, text) = BUNDLED
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("no shipped scene {name}"));
    let scheme = BUNDLED_SCHEME.read().unwrap_or_else(|e| e.into_inner());
    let mut all = BUNDLED_OVERRIDES
        .read()
        .unwrap_or_else(|e| e.into_inner())
        .clone();
    all.extend_from_slice(overrides);
    let user_overrides = all.len() > overrides.len();
    super::load_str_with_scheme(text, &format!("scenes/{name}"), scheme.as_ref(), &all)
        .unwrap_or_else(|e| {
            // The command line's overrides were checked against the scenes alone; one that
            // contradicts a case's own settings is the user's input, not a bug.
            if user_overrides {
                eprintln!("error: {e} (--set against this case's own settings)");
                std::process::exit(2);
            }
            panic!("{e}")
        })
        .scene
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_paper_scheme_file_leaves_every_shipped_scene_as_it_is() {
        let scheme = super::shipped_scheme("paper.ron");
        let diffusion = super::super::SchemeFile::parse(
            "(density_correction: None, density_diffusion: Some((delta: 0.1)))",
            "diffusion.ron",
        )
        .unwrap();
        for (name, text) in super::BUNDLED {
            let own = super::super::load_str(text, name, &[]).unwrap().scene;
            let paper = super::super::load_str_with_scheme(text, name, Some(&scheme), &[])
                .unwrap()
                .scene;
            assert_eq!(own, paper, "{name}");
            let changed = super::super::load_str_with_scheme(text, name, Some(&diffusion), &[])
                .unwrap()
                .scene;
            assert!(
                !changed.scheme.blocks.contains("density_correction"),
                "{name}"
            );
            assert!(
                changed.scheme.blocks.contains("density_diffusion"),
                "{name}"
            );
            assert_eq!(changed.scheme.time_step, own.scheme.time_step, "{name}");
        }
    }

    #[test]
    fn the_low_dissipation_scheme_file_fits_every_shipped_scene() {
        let scheme = super::shipped_scheme("low_dissipation.ron");
        for (name, text) in super::BUNDLED {
            let own = super::super::load_str(text, name, &[]).unwrap().scene;
            let low = super::super::load_str_with_scheme(text, name, Some(&scheme), &[])
                .unwrap_or_else(|e| panic!("{name}: {e}"))
                .scene;
            let blocks = &low.scheme.blocks;
            assert!(blocks.contains("riemann_solver"), "{name}");
            assert!(blocks.contains("viscosity"), "{name}");
            assert!(!blocks.contains("density_correction"), "{name}");
            assert!(!blocks.contains("vxsph"), "{name}");
            assert_eq!(low.scheme.time_step, own.scheme.time_step, "{name}");
            assert_eq!(low.scheme.sound_speed, own.scheme.sound_speed, "{name}");
        }
    }

    #[test]
    fn the_shipped_schemes_match_their_folder_and_apply_as_overrides_too() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/schemes");
        let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        on_disk.sort();
        let mut shipped: Vec<String> = super::SCHEMES.iter().map(|(n, _)| n.to_string()).collect();
        shipped.sort();
        assert_eq!(on_disk, shipped);
        let (name, text) = super::BUNDLED[0];
        for (scheme, _) in super::SCHEMES {
            let file = super::shipped_scheme(scheme);
            let applied = super::super::load_str_with_scheme(text, name, Some(&file), &[])
                .unwrap()
                .scene;
            let overridden = super::super::load_str(text, name, &file.overrides())
                .unwrap()
                .scene;
            assert_eq!(applied, overridden, "{scheme}");
        }
    }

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
