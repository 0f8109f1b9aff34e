//! Reading a scene from TOML text, with errors that name the file, the line and column, the key
//! path and the reason.
//!
//! The text is parsed once into toml's spanned table ([`DeTable`]); serde then deserialises
//! [`Scene`] from it, and the byte span of any error is mapped back to the key path it falls in.

use std::ops::Range;
use std::path::Path;

use serde::Deserialize;
use toml::de::{DeTable, DeValue};

use crate::error::{Position, SceneError, ValidationError};
use crate::preset::{NumericsPreset, Preset};
use crate::scene::{Numerics, ProtocolKind, Scene, num};

/// Every key of a parsed document with its dotted path and the byte spans of key and value.
struct KeyIndex {
    entries: Vec<(String, Range<usize>, Range<usize>)>,
}

impl KeyIndex {
    fn build(root: &DeTable<'_>) -> Self {
        let mut entries = Vec::new();
        walk_table(root, "", &mut entries);
        KeyIndex { entries }
    }

    fn get(&self, path: &str) -> Option<&(String, Range<usize>, Range<usize>)> {
        self.entries.iter().find(|(p, _, _)| p == path)
    }

    fn contains(&self, path: &str) -> bool {
        self.get(path).is_some()
    }

    /// The key path an error span falls in: an entry whose key or value span equals the error's
    /// (deepest first), else the smallest span containing its start.
    fn path_at(&self, span: &Range<usize>) -> Option<&str> {
        let exact = self
            .entries
            .iter()
            .filter(|(_, k, v)| k == span || v == span)
            .max_by_key(|(p, _, _)| p.len());
        if let Some((p, _, _)) = exact {
            return Some(p);
        }
        self.entries
            .iter()
            .flat_map(|(p, k, v)| [(p, k), (p, v)])
            .filter(|(_, r)| r.start <= span.start && span.start < r.end.max(r.start + 1))
            .min_by_key(|(_, r)| r.end - r.start)
            .map(|(p, _)| p.as_str())
    }
}

fn walk_table(
    table: &DeTable<'_>,
    prefix: &str,
    out: &mut Vec<(String, Range<usize>, Range<usize>)>,
) {
    for (k, v) in table.iter() {
        let path = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        out.push((path.clone(), k.span(), v.span()));
        walk_value(v.get_ref(), &path, out);
    }
}

fn walk_value(v: &DeValue<'_>, path: &str, out: &mut Vec<(String, Range<usize>, Range<usize>)>) {
    match v {
        DeValue::Table(t) => walk_table(t, path, out),
        DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                let p = format!("{path}[{i}]");
                out.push((p.clone(), e.span(), e.span()));
                walk_value(e.get_ref(), &p, out);
            }
        }
        _ => {}
    }
}

/// 1-based line and column (in characters) of byte offset `pos` of `text`.
fn position(text: &str, pos: usize) -> Position {
    let mut pos = pos.min(text.len());
    while !text.is_char_boundary(pos) {
        pos -= 1;
    }
    let before = &text[..pos];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = text[line_start..pos].chars().count() + 1;
    Position { line, column }
}

/// The numerics keys a preset controls (below `numerics.`).
pub const PRESET_KEYS: [&str; 5] = [
    "particle_scheme",
    "contact_scheme",
    "dt_over_tm",
    "skin",
    "tolerance",
];

/// `(scene's value, preset's value)` of one preset-controlled key, as written in a scene file.
fn preset_key_values(n: &Numerics, p: &NumericsPreset, key: &str) -> (String, String) {
    let lower = |x: String| x.to_lowercase();
    match key {
        "particle_scheme" => (
            lower(format!("\"{:?}\"", n.particle_scheme)),
            lower(format!("\"{:?}\"", p.particle_scheme)),
        ),
        "contact_scheme" => (
            lower(format!("\"{:?}\"", n.contact_scheme)),
            lower(format!("\"{:?}\"", p.contact_scheme)),
        ),
        "dt_over_tm" => (num(n.dt_over_tm), num(p.dt_over_tm)),
        "tolerance" => {
            let t = |x: Option<f64>| x.map_or("no tolerance (a fixed step)".to_string(), num);
            (t(n.tolerance), t(p.tolerance))
        }
        _ => (num(n.skin), num(p.skin)),
    }
}

impl Scene {
    /// Read and validate a scene file (TOML). Keys left out take their defaults (the paper's
    /// Table II); a `numerics.preset` other than `custom` fills the numerics keys it controls.
    /// Errors name the file, the line and column, the key path and the reason.
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Io {
            file: file.clone(),
            message: e.to_string(),
        })?;
        Scene::from_toml_str(&file, &text)
    }

    /// Parse and validate scene text; `name` is the file name used in error messages.
    pub fn from_toml_str(name: &str, text: &str) -> Result<Scene, SceneError> {
        let root = DeTable::parse(text).map_err(|e| SceneError::Syntax {
            file: name.to_string(),
            position: e.span().map(|s| position(text, s.start)),
            message: e.message().to_string(),
        })?;
        let index = KeyIndex::build(root.get_ref());
        let mut scene = Scene::deserialize(toml::de::Deserializer::from(root))
            .map_err(|e| serde_error(name, text, &index, &e))?;
        resolve_preset(&mut scene, name, text, &index)?;
        refuse_foreign_protocol_keys(&scene, name, text, &index)?;
        scene
            .validate()
            .map_err(|v| located(name, text, &index, v))?;
        Ok(scene)
    }

    /// The scene as TOML text (every key, no comments); [`Scene::from_toml_str`] reads it back
    /// to an equal scene, f64 bits included.
    pub fn to_toml_string(&self) -> Result<String, SceneError> {
        toml::to_string(self).map_err(|e| SceneError::Invalid {
            file: "scene".to_string(),
            position: None,
            key: String::new(),
            reason: format!("cannot be written as TOML: {e}"),
        })
    }
}

/// With `preset = "faithful"` or `"fast"`, fill the keys the preset controls that the file
/// leaves out, and refuse the ones it sets to something else.
fn resolve_preset(
    scene: &mut Scene,
    name: &str,
    text: &str,
    index: &KeyIndex,
) -> Result<(), SceneError> {
    let Some(p) = scene.numerics.preset.values() else {
        return Ok(());
    };
    let mismatches = scene.numerics.preset_mismatches();
    for key in PRESET_KEYS {
        let path = format!("numerics.{key}");
        if index.contains(&path) {
            if mismatches.contains(&key) {
                let (ours, theirs) = preset_key_values(&scene.numerics, &p, key);
                let default = if index.contains("numerics.preset") {
                    ""
                } else {
                    " (the default)"
                };
                // A scene written for the paper's numerics without naming them: say which
                // preset its value belongs to.
                let named = [
                    Preset::Faithful,
                    Preset::Fast,
                    Preset::Overdamped,
                    Preset::Adaptive,
                ]
                .into_iter()
                .filter(|q| *q != scene.numerics.preset)
                .find(|q| {
                    q.values()
                        .is_some_and(|v| preset_key_values(&scene.numerics, &v, key).1 == ours)
                })
                .map_or(String::new(), |q| {
                    format!(" (numerics.preset = \"{}\" sets {ours})", q.name())
                });
                let reason = format!(
                    "= {ours} conflicts with numerics.preset = \"{}\"{default}, which sets \
                     {theirs}: remove the key, name the preset it belongs to{named}, or set \
                     numerics.preset = \"custom\" to choose your own numerics",
                    scene.numerics.preset.name()
                );
                return Err(located(
                    name,
                    text,
                    index,
                    ValidationError::new(path, reason),
                ));
            }
        } else {
            match key {
                "particle_scheme" => scene.numerics.particle_scheme = p.particle_scheme,
                "contact_scheme" => scene.numerics.contact_scheme = p.contact_scheme,
                "dt_over_tm" => scene.numerics.dt_over_tm = p.dt_over_tm,
                "tolerance" => scene.numerics.tolerance = p.tolerance,
                _ => scene.numerics.skin = p.skin,
            }
        }
    }
    Ok(())
}

/// A `[protocol]` key of another kind than the file's `protocol.kind` (a `tau` in a `rate`
/// scene), refused at its place in the file.
fn refuse_foreign_protocol_keys(
    scene: &Scene,
    name: &str,
    text: &str,
    index: &KeyIndex,
) -> Result<(), SceneError> {
    let kind = scene.protocol.kind;
    for owner in ProtocolKind::ALL.into_iter().filter(|k| *k != kind) {
        for key in owner.own_keys() {
            let path = format!("protocol.{key}");
            if index.contains(&path) {
                let reason = format!(
                    "belongs to the {owner} protocol, but protocol.kind = \"{kind}\" (whose own \
                     keys are {}): remove it, or set protocol.kind = \"{owner}\"",
                    kind.own_keys().join(", ")
                );
                return Err(located(
                    name,
                    text,
                    index,
                    ValidationError::new(path, reason),
                ));
            }
        }
    }
    Ok(())
}

/// A semantic error, placed at its key's value in the file when the key is there.
fn located(name: &str, text: &str, index: &KeyIndex, v: ValidationError) -> SceneError {
    let position = index
        .get(&v.key)
        .map(|(_, _, val)| position(text, val.start));
    SceneError::Invalid {
        file: name.to_string(),
        position,
        key: v.key,
        reason: v.reason,
    }
}

/// A serde error (unknown key, wrong type, unknown variant, ...) mapped to its key path.
fn serde_error(name: &str, text: &str, index: &KeyIndex, e: &toml::de::Error) -> SceneError {
    let message = e.message().trim_end().to_string();
    let span = e.span();
    let mut key = span
        .as_ref()
        .and_then(|s| index.path_at(s))
        .unwrap_or("")
        .to_string();
    let mut pos = span.as_ref().map(|s| position(text, s.start));
    // Inside a tagged enum (the size distribution) toml reports the table's span: name the
    // unknown key itself when the message says which.
    if let Some(rest) = message.strip_prefix("unknown field `")
        && let Some(field) = rest.split('`').next()
    {
        let deeper = if key.is_empty() {
            field.to_string()
        } else {
            format!("{key}.{field}")
        };
        if !key.ends_with(&format!(".{field}"))
            && key != field
            && let Some((_, k, _)) = index.get(&deeper)
        {
            pos = Some(position(text, k.start));
            key = deeper;
        }
        return SceneError::Invalid {
            file: name.to_string(),
            position: pos,
            key,
            reason: format!("is not a known key ({message})"),
        };
    }
    if key.is_empty() {
        key = "(scene)".to_string();
    }
    SceneError::Invalid {
        file: name.to_string(),
        position: pos,
        key,
        reason: format!("is not valid: {message}"),
    }
}
