//! Reading a scene: RON parsing, `--set` overrides, and the sanity checks.

use super::{Finding, MotionSignal, Scene, SceneError, SchemeFile, check, set_value};
use std::path::Path;

/// A scene read from its file, with the overrides applied.
#[derive(Clone, Debug)]
pub struct LoadedScene {
    /// The scene.
    pub scene: Scene,
    /// The full scene text after the `--set` overrides (logged as run metadata).
    pub text: String,
    /// Warnings from the sanity checks: doubtful but runnable settings.
    pub warnings: Vec<Finding>,
}

/// Reads `path`, applies each `PATH=VALUE` override in order, parses and checks the scene.
/// The first problem found is the error: file (or the override), line, column, field.
pub fn load(path: &Path, overrides: &[String]) -> Result<LoadedScene, SceneError> {
    load_with_scheme(path, None, overrides)
}

/// As [`load`], with the fields of a scheme file (`--scheme FILE`) replacing the scene's
/// before the overrides apply. An error in a field the scheme file set names that file.
pub fn load_with_scheme(
    path: &Path,
    scheme: Option<&SchemeFile>,
    overrides: &[String],
) -> Result<LoadedScene, SceneError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| SceneError::new(&origin, format!("cannot read the scene: {e}")))?;
    load_from(&text, &origin, scheme, overrides, path.parent())
}

/// As [`load`], for scene text already in memory; `origin` names it in errors, and a
/// relative motion file is taken from the current folder (or is a shipped one).
pub fn load_str(text: &str, origin: &str, overrides: &[String]) -> Result<LoadedScene, SceneError> {
    load_from(text, origin, None, overrides, None)
}

/// As [`load_str`], with a scheme file as [`load_with_scheme`].
pub fn load_str_with_scheme(
    text: &str,
    origin: &str,
    scheme: Option<&SchemeFile>,
    overrides: &[String],
) -> Result<LoadedScene, SceneError> {
    load_from(text, origin, scheme, overrides, None)
}

/// Checks every motion table of `scene`: readable, well formed, and covering the run from
/// t = 0 to `end_time`. The error names the table's file and line.
pub fn check_motion_tables(scene: &Scene) -> Result<(), SceneError> {
    let Some(motion) = &scene.motion else {
        return Ok(());
    };
    let mut motion = motion.clone();
    for (path, signal) in motion.signals_mut() {
        let MotionSignal::Table {
            file,
            interpolation,
            scale,
        } = signal
        else {
            continue;
        };
        let table = crate::motion::MotionTable::read(Path::new(file), *scale, *interpolation)
            .map_err(|e| {
                let mut err = SceneError::new(file.as_str(), e.message).field(path);
                err.line = e.line;
                err
            })?;
        let (start, end) = table.span();
        if start > 0.0 || end < scene.end_time {
            return Err(SceneError::new(
                file.as_str(),
                format!(
                    "covers t = {start} to {end} s, the run needs 0 to {} s",
                    scene.end_time
                ),
            )
            .field(path));
        }
    }
    Ok(())
}

fn load_from(
    text: &str,
    origin: &str,
    scheme: Option<&SchemeFile>,
    overrides: &[String],
    folder: Option<&Path>,
) -> Result<LoadedScene, SceneError> {
    parse(text, origin)?;
    let mut text = text.to_string();
    if let Some(scheme) = scheme {
        text = scheme.apply(&text)?;
        parse(&text, origin).map_err(|e| {
            match e.field.as_deref().and_then(|f| scheme.sets(f)) {
                Some(name) => scheme.error_at(name, e.message),
                None => e,
            }
        })?;
    }
    for arg in overrides {
        let set_origin = format!("--set {arg}");
        let (path, value) = arg.split_once('=').ok_or_else(|| {
            SceneError::new(
                &set_origin,
                "expected PATH=VALUE, e.g. --set fluid.spacing=0.02",
            )
        })?;
        let (path, value) = (path.trim(), value.trim());
        if value.is_empty() {
            return Err(SceneError::new(&set_origin, "the value is empty").field(path));
        }
        let (new_text, _) = set_value(&text, path, value)
            .map_err(|m| SceneError::new(&set_origin, m).field(path))?;
        parse(&new_text, &set_origin).map_err(|mut e| {
            // Positions refer to the overridden text, which the user never saw.
            e.line = None;
            e.column = None;
            e.field.get_or_insert_with(|| path.to_string());
            e
        })?;
        text = new_text;
    }
    let mut scene = parse(&text, origin)?;
    let findings = check(&scene);
    if let Some(error) = findings.iter().find(|f| f.is_error()) {
        let overridden = overrides.iter().any(|a| {
            a.split_once('=')
                .is_some_and(|(p, _)| super::check::field_within(&error.field, p.trim()))
        });
        if let Some(name) = scheme.and_then(|s| s.sets(&error.field))
            && !overridden
        {
            return Err(scheme
                .expect("the scheme that sets the field")
                .error_at(name, &error.message)
                .field(&error.field));
        }
        return Err(error.to_error(origin, &text, overrides));
    }
    if let (Some(folder), Some(motion)) = (folder, scene.motion.as_mut()) {
        for (_, signal) in motion.signals_mut() {
            if let MotionSignal::Table { file, .. } = signal
                && Path::new(file).is_relative()
            {
                *file = folder.join(&*file).display().to_string();
            }
        }
    }
    check_motion_tables(&scene)?;
    Ok(LoadedScene {
        scene,
        text,
        warnings: findings,
    })
}

/// Parses scene text; errors carry the position and the field path.
fn parse(text: &str, origin: &str) -> Result<Scene, SceneError> {
    let spanned = |e: ron::error::SpannedError| {
        SceneError::new(origin, e.code.to_string()).at(e.span.start.line, e.span.start.col)
    };
    let mut de = ron::Deserializer::from_str(text).map_err(spanned)?;
    let scene: Scene = match serde_path_to_error::deserialize(&mut de) {
        Ok(scene) => scene,
        Err(e) => {
            let field = e.path().to_string();
            let located = de.span_error(e.into_inner());
            return Err(spanned(located).field(clean_path(&field)));
        }
    };
    de.end().map_err(|e| spanned(de.span_error(e)))?;
    Ok(scene)
}

/// serde_path_to_error writes `?` for the inside of an `Option` and the variant names of
/// enums; field paths for users name fields only.
fn clean_path(path: &str) -> String {
    if path == "." {
        return String::new();
    }
    path.split('.')
        .filter(|p| *p != "?" && !p.is_empty())
        .collect::<Vec<_>>()
        .join(".")
}
