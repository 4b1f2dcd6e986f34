//! Scene blocks: the settings a plugin owns, read from the scene under the plugin's name.
//!
//! A block is one type, declared beside the plugin it configures. The scene reads it where
//! its name appears (a field of `scheme`, or of the scene itself: [`Section`]), checks it
//! with the block's own [`SceneBlock::check`], and builds the plugin it switches on with
//! [`SceneBlock::plugin`]. The scene holds the blocks by name ([`Blocks`]); the scene types
//! name no system. The stock systems' blocks are registered in `systems/mod.rs`
//! ([`crate::systems::stock_blocks`]), a user's with [`register_block`]: a new system with
//! its own settings is one file plus one registration line.

use super::Scene;
use super::check::{Finding, Severity};
use crate::simulation::Plugin;
use serde::de::{DeserializeOwned, DeserializeSeed, Deserializer, MapAccess};
use std::any::{Any, TypeId};
use std::fmt;
use std::panic::{RefUnwindSafe, UnwindSafe};
use std::sync::{OnceLock, RwLock};

/// Where a block's field sits in the scene file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Section {
    /// A field of the `scheme` block (`scheme.shifting`): the numerical method.
    Scheme,
    /// A field of the scene itself (`probes`, `sensors`, `loads`): what is measured.
    Scene,
}

impl Section {
    /// The field path of `name` in this section: `scheme.shifting` or `probes`.
    pub fn path(self, name: &str) -> String {
        match self {
            Self::Scheme => format!("scheme.{name}"),
            Self::Scene => name.to_string(),
        }
    }
}

/// How a block's value is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// `Some(...)` or `None`: a switch (the scheme's optional terms); `None` is no block.
    Optional,
    /// The value itself (`probes: [...]`, `loads: true`).
    Plain,
}

/// The settings of one plugin, read from the scene under [`SceneBlock::NAME`].
pub trait SceneBlock:
    Any + Clone + fmt::Debug + PartialEq + Send + Sync + UnwindSafe + RefUnwindSafe + DeserializeOwned
{
    /// The field name, e.g. `shifting` for `scheme.shifting`.
    const NAME: &'static str;
    /// The section it is a field of.
    const SECTION: Section;
    /// How it is written.
    const FORM: Form = Form::Optional;

    /// Adds the block's errors and warnings (field paths from [`SceneBlock::path`]); runs
    /// after the scene's own checks, with the rest of the scene at hand.
    fn check(&self, _scene: &Scene, _findings: &mut Findings) {}

    /// The plugin this block switches on, if any (a block read by an always-present plugin
    /// switches none). Plugins are built in registration order.
    fn plugin(&self, _scene: &Scene) -> Option<Box<dyn Plugin>> {
        None
    }

    /// The scene path of one of the block's fields: `path("beta")` is `scheme.shifting.beta`;
    /// `path("")` the block's own.
    fn path(field: &str) -> String {
        let own = Self::SECTION.path(Self::NAME);
        if field.is_empty() {
            own
        } else if field.starts_with('[') {
            format!("{own}{field}")
        } else {
            format!("{own}.{field}")
        }
    }
}

/// The findings of the checks, to which each block adds its own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Findings(pub Vec<Finding>);

impl Findings {
    /// An error: the scene cannot run.
    pub fn error(&mut self, field: impl Into<String>, message: impl Into<String>) {
        self.push(Severity::Error, field.into(), message.into());
    }

    /// A warning: the scene runs, but a number is doubtful.
    pub fn warn(&mut self, field: impl Into<String>, message: impl Into<String>) {
        self.push(Severity::Warning, field.into(), message.into());
    }

    fn push(&mut self, severity: Severity, field: String, message: String) {
        self.0.push(Finding {
            severity,
            field,
            message,
        });
    }
}

/// A block behind a type-erased box (see [`SceneBlock`]; implemented for every block).
pub trait AnyBlock: Any + fmt::Debug + Send + Sync + UnwindSafe + RefUnwindSafe {
    /// [`SceneBlock::NAME`].
    fn name(&self) -> &'static str;
    /// [`SceneBlock::SECTION`].
    fn section(&self) -> Section;
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn AnyBlock>;
    /// Equal to `other` (same type, equal values).
    fn eq_block(&self, other: &dyn AnyBlock) -> bool;
    /// As `Any`, for downcasts.
    fn as_any(&self) -> &dyn Any;
    /// As `Any`, for downcasts.
    fn as_any_mut(&mut self) -> &mut dyn Any;
    /// [`SceneBlock::check`].
    fn check(&self, scene: &Scene, findings: &mut Findings);
    /// [`SceneBlock::plugin`].
    fn plugin(&self, scene: &Scene) -> Option<Box<dyn Plugin>>;
}

impl<T: SceneBlock> AnyBlock for T {
    fn name(&self) -> &'static str {
        T::NAME
    }
    fn section(&self) -> Section {
        T::SECTION
    }
    fn clone_box(&self) -> Box<dyn AnyBlock> {
        Box::new(self.clone())
    }
    fn eq_block(&self, other: &dyn AnyBlock) -> bool {
        other.as_any().downcast_ref::<T>() == Some(self)
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
    fn check(&self, scene: &Scene, findings: &mut Findings) {
        SceneBlock::check(self, scene, findings);
    }
    fn plugin(&self, scene: &Scene) -> Option<Box<dyn Plugin>> {
        SceneBlock::plugin(self, scene)
    }
}

/// The blocks of one section, by name.
#[derive(Debug, Default)]
pub struct Blocks(Vec<Box<dyn AnyBlock>>);

impl Blocks {
    /// The block of type `T`, if the scene has it.
    pub fn get<T: SceneBlock>(&self) -> Option<&T> {
        self.0.iter().find_map(|b| b.as_any().downcast_ref::<T>())
    }

    /// The block of type `T`, to change in place.
    pub fn get_mut<T: SceneBlock>(&mut self) -> Option<&mut T> {
        self.0
            .iter_mut()
            .find_map(|b| b.as_any_mut().downcast_mut::<T>())
    }

    /// Sets (`Some`) or removes (`None`) the block of type `T`.
    pub fn set<T: SceneBlock>(&mut self, block: Option<T>) {
        self.0.retain(|b| b.name() != T::NAME);
        if let Some(block) = block {
            self.0.push(Box::new(block));
        }
    }

    /// True if a block of this name is present.
    pub fn contains(&self, name: &str) -> bool {
        self.0.iter().any(|b| b.name() == name)
    }

    /// Every block, in the order read.
    pub fn iter(&self) -> impl Iterator<Item = &dyn AnyBlock> {
        self.0.iter().map(|b| &**b)
    }

    fn by_name(&self, name: &str) -> Option<&dyn AnyBlock> {
        self.iter().find(|b| b.name() == name)
    }
}

impl Clone for Blocks {
    fn clone(&self) -> Self {
        Self(self.0.iter().map(|b| b.clone_box()).collect())
    }
}

impl PartialEq for Blocks {
    fn eq(&self, other: &Self) -> bool {
        self.0.len() == other.0.len()
            && self
                .iter()
                .all(|b| other.by_name(b.name()).is_some_and(|o| b.eq_block(o)))
    }
}

type ParseFn = fn(
    &mut dyn erased_serde::Deserializer<'_>,
) -> Result<Option<Box<dyn AnyBlock>>, erased_serde::Error>;

/// A registered block type: its name, section and how to read it.
#[derive(Clone, Copy)]
pub struct BlockEntry {
    /// [`SceneBlock::NAME`].
    pub name: &'static str,
    /// [`SceneBlock::SECTION`].
    pub section: Section,
    type_id: fn() -> TypeId,
    parse: ParseFn,
}

impl fmt::Debug for BlockEntry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.section.path(self.name))
    }
}

impl BlockEntry {
    /// The entry of block type `T`.
    pub fn of<T: SceneBlock>() -> Self {
        fn parse<T: SceneBlock>(
            d: &mut dyn erased_serde::Deserializer<'_>,
        ) -> Result<Option<Box<dyn AnyBlock>>, erased_serde::Error> {
            Ok(match T::FORM {
                Form::Optional => erased_serde::deserialize::<Option<T>>(d)?
                    .map(|b| Box::new(b) as Box<dyn AnyBlock>),
                Form::Plain => Some(Box::new(erased_serde::deserialize::<T>(d)?)),
            })
        }
        Self {
            name: T::NAME,
            section: T::SECTION,
            type_id: TypeId::of::<T>,
            parse: parse::<T>,
        }
    }
}

fn registry() -> &'static RwLock<Vec<BlockEntry>> {
    static REGISTRY: OnceLock<RwLock<Vec<BlockEntry>>> = OnceLock::new();
    REGISTRY.get_or_init(|| RwLock::new(crate::systems::stock_blocks()))
}

/// Every registered block, stock ones first, in registration (and plugin build) order.
pub fn registered_blocks() -> Vec<BlockEntry> {
    registry().read().unwrap_or_else(|e| e.into_inner()).clone()
}

/// Registers a user's block type, so that scenes read it under its name. Registering the
/// same type again does nothing.
///
/// # Panics
/// If another type has registered the same name in the same section: two plugins cannot
/// own one field.
pub fn register_block<T: SceneBlock>() {
    let mut entries = registry().write().unwrap_or_else(|e| e.into_inner());
    if let Some(taken) = entries
        .iter()
        .find(|e| e.name == T::NAME && e.section == T::SECTION)
    {
        assert!(
            (taken.type_id)() == TypeId::of::<T>(),
            "the scene field `{}` is already owned by another block type",
            T::SECTION.path(T::NAME)
        );
        return;
    }
    entries.push(BlockEntry::of::<T>());
}

/// The field names of a section: its own and its registered blocks'.
fn names(
    entries: &[BlockEntry],
    section: Section,
    core: &[&'static str],
) -> &'static [&'static str] {
    let mut all: Vec<&'static str> = core.to_vec();
    all.extend(
        entries
            .iter()
            .filter(|e| e.section == section)
            .map(|e| e.name),
    );
    // serde's "expected one of" takes a 'static list; one per registry state is kept.
    static LISTS: OnceLock<RwLock<Vec<&'static [&'static str]>>> = OnceLock::new();
    let lists = LISTS.get_or_init(Default::default);
    if let Some(&list) = lists
        .read()
        .unwrap_or_else(|e| e.into_inner())
        .iter()
        .find(|l| ***l == all[..])
    {
        return list;
    }
    let list: &'static [&'static str] = Box::leak(all.into_boxed_slice());
    lists.write().unwrap_or_else(|e| e.into_inner()).push(list);
    list
}

/// A field name of a section, refused as serde's derived structs refuse theirs when the
/// section has no such field (so that the error's path names the field).
struct KeySeed(&'static [&'static str]);

impl<'de> DeserializeSeed<'de> for KeySeed {
    type Value = String;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<String, D::Error> {
        struct V(&'static [&'static str]);
        impl serde::de::Visitor<'_> for V {
            type Value = String;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a field name")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<String, E> {
                if self.0.contains(&v) {
                    Ok(v.to_string())
                } else {
                    Err(E::unknown_field(v, self.0))
                }
            }
        }
        d.deserialize_identifier(V(self.0))
    }
}

struct BlockSeed(BlockEntry);

impl<'de> DeserializeSeed<'de> for BlockSeed {
    type Value = Option<Box<dyn AnyBlock>>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        let mut erased = <dyn erased_serde::Deserializer>::erase(d);
        (self.0.parse)(&mut erased).map_err(serde::de::Error::custom)
    }
}

/// Reads the fields of a section: `core` takes the fields the section's own type declares
/// (returning false for a name it does not know), the rest are registered blocks.
pub(super) fn read_section<'de, A: MapAccess<'de>>(
    mut map: A,
    section: Section,
    core_names: &[&'static str],
    mut core: impl FnMut(&str, &mut A) -> Result<bool, A::Error>,
) -> Result<Blocks, A::Error> {
    let entries = registered_blocks();
    let known = names(&entries, section, core_names);
    let mut blocks = Blocks::default();
    let mut seen: Vec<String> = Vec::new();
    while let Some(key) = map.next_key_seed(KeySeed(known))? {
        if seen.contains(&key) {
            return Err(serde::de::Error::custom(format!("duplicate field `{key}`")));
        }
        seen.push(key.clone());
        if core(&key, &mut map)? {
            continue;
        }
        let entry = entries
            .iter()
            .find(|e| e.section == section && e.name == key)
            .expect("a known field that is not the section's own is a registered block");
        if let Some(block) = map.next_value_seed(BlockSeed(*entry))? {
            blocks.0.push(block);
        }
    }
    Ok(blocks)
}

/// Every block of `scene`, both sections, in registration order.
pub fn scene_blocks(scene: &Scene) -> Vec<&dyn AnyBlock> {
    registered_blocks()
        .iter()
        .filter_map(|e| match e.section {
            Section::Scheme => scene.scheme.blocks.by_name(e.name),
            Section::Scene => scene.blocks.by_name(e.name),
        })
        .collect()
}
