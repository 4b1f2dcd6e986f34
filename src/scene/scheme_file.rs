//! Scheme files (`--scheme FILE`): a RON struct of fields of a scene's `scheme` block, e.g.
//! `scenes/schemes/paper.ron`, that replace the scene's own. A field the file
//! does not name keeps the scene's value, so one file serves scenes whose time step, sound
//! speed or free-surface pressure differ; `--set scheme....` overrides still apply after it.

use super::SceneError;
use super::text::{set_value, top_level_fields};
use std::ops::Range;
use std::path::Path;

/// A scheme file, read and split into its fields.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SchemeFile {
    /// The file, as named in errors and the run metadata.
    pub origin: String,
    text: String,
    fields: Vec<(String, Range<usize>)>,
}

impl SchemeFile {
    /// Reads and splits `path`.
    pub fn read(path: &Path) -> Result<Self, SceneError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| SceneError::new(&origin, format!("cannot read the scheme file: {e}")))?;
        Self::parse(&text, &origin)
    }

    /// Splits scheme text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self, SceneError> {
        let fields = top_level_fields(text).map_err(|m| SceneError::new(origin, m))?;
        Ok(Self {
            origin: origin.to_string(),
            text: text.to_string(),
            fields,
        })
    }

    /// The names of the scheme fields the file sets.
    pub fn field_names(&self) -> impl Iterator<Item = &str> {
        self.fields.iter().map(|(n, _)| n.as_str())
    }

    /// The file's fields as `scheme.<field>=<value>` overrides (`--set`'s form), for code
    /// that builds scenes from the shipped ones with overrides (the studies' variants).
    pub fn overrides(&self) -> Vec<String> {
        self.fields
            .iter()
            .map(|(name, range)| format!("scheme.{name}={}", self.text[range.clone()].trim()))
            .collect()
    }

    /// `scene_text` with each of the file's fields set as `scheme.<field>`.
    pub fn apply(&self, scene_text: &str) -> Result<String, SceneError> {
        let mut out = scene_text.to_string();
        for (name, range) in &self.fields {
            let path = format!("scheme.{name}");
            out = set_value(&out, &path, &self.text[range.clone()])
                .map_err(|m| self.error_at(name, m))?
                .0;
        }
        Ok(out)
    }

    /// The scheme field that `field` (a scene path such as `scheme.viscosity.alpha`) lies
    /// in, if the file sets it.
    pub fn sets(&self, field: &str) -> Option<&str> {
        self.field_names().find(|name| {
            let path = format!("scheme.{name}");
            field == path || field.starts_with(&format!("{path}."))
        })
    }

    /// An error located at the value of the file's field `name`.
    pub fn error_at(&self, name: &str, message: impl Into<String>) -> SceneError {
        let mut error = SceneError::new(&self.origin, message).field(format!("scheme.{name}"));
        if let Some((_, range)) = self.fields.iter().find(|(n, _)| n == name) {
            error = error.at_offset(&self.text, range.start);
        }
        error
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = "Scene(tank: (length: 1.0, height: 0.5), scheme: (time_step: 1e-4, \
                         viscosity: Some((alpha: 0.06, theta: 0.05))), end_time: 1.0)";

    #[test]
    fn a_scheme_file_replaces_the_fields_it_names_and_keeps_the_others() {
        let file = SchemeFile::parse(
            "(\n  viscosity: Some((alpha: 0.01, theta: 0.05)),\n  vxsph: None,\n)",
            "low.ron",
        )
        .unwrap();
        let text = file.apply(SCENE).unwrap();
        assert!(
            text.contains("viscosity: Some((alpha: 0.01, theta: 0.05))"),
            "{text}"
        );
        assert!(text.contains("vxsph: None"), "{text}");
        assert!(text.contains("time_step: 1e-4"), "{text}");
        assert_eq!(file.sets("scheme.viscosity.alpha"), Some("viscosity"));
        assert_eq!(file.sets("scheme.viscosity"), Some("viscosity"));
        assert_eq!(file.sets("scheme.time_step"), None);
        let e = file.error_at("vxsph", "bad");
        assert_eq!((e.origin.as_str(), e.line), ("low.ron", Some(3)));
    }

    #[test]
    fn a_file_that_is_no_struct_is_refused_with_its_name() {
        let e = SchemeFile::parse("[1, 2]", "bad.ron").unwrap_err();
        assert_eq!(e.origin, "bad.ron");
        assert!(e.message.contains("expected a struct"));
    }
}
