//! Scene keys read and set by name: how `Scene.replace(h0=2e-3, n=500)`, `scene.h0` and
//! `shear(packing, out, tau=0.3, **protocol)` reach a [`Scene`].
//!
//! A bare name (`h0`) is looked up among the scene's tables; a dotted path (`material.h0`,
//! `material.size_distribution.half_width`) names the key directly. A key that the command
//! line can override goes through [`Overrides::apply`], the command line's own path (so the
//! numerics preset, the protocol kind a key implies, and the errors are the CLI's); any other
//! key is set in the scene written as TOML ([`Scene::to_toml_string`]), which is read back by
//! [`Scene::from_toml_str`]. So every key the scene format knows, now or later, can be set
//! without this crate knowing it, and a key it does not know is refused by the scene crate
//! itself, by name.
//!
//! The table route follows the same preset rule as [`Overrides::apply`]: setting `preset` sets
//! the four values it prescribes (the keys not set alongside it), and a preset-controlled key
//! set to a value other than the preset's switches the scene to `preset = "custom"`.

use serde::de::DeserializeOwned;
use softdyn_scene::PRESET_KEYS;
use softdyn_scene::{NumericsPreset, Overrides, Preset, Scene, SceneError};
use std::fmt;
use toml::{Table, Value};

/// The tables of a scene, in the order a bare key name is searched for.
pub const SECTIONS: [&str; 6] = [
    "material", "modes", "system", "numerics", "protocol", "prepare",
];

/// Why a key could not be read or set: the dotted key path involved (empty when none) and a
/// message that names it.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyError {
    /// Dotted path of the key (`material.h0`), or the name as given when it is unknown.
    pub key: String,
    /// What is wrong, naming the key.
    pub message: String,
}

impl fmt::Display for KeyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for KeyError {}

/// Which keys a caller may set: every key, or those of some tables only, with the reason
/// given for the others.
#[derive(Clone, Copy, Debug)]
pub struct Scope<'a> {
    /// The tables whose keys may be set (`None`: every key, top-level ones included).
    pub sections: Option<&'a [&'a str]>,
    /// Why a key of another table is refused (follows "`material.h0` cannot be set here: ").
    pub refusal: &'a str,
}

impl Scope<'_> {
    /// Every key of the scene.
    pub const ALL: Scope<'static> = Scope {
        sections: None,
        refusal: "",
    };
}

/// The scene as a TOML table, every key present.
pub fn scene_table(scene: &Scene) -> Result<Table, KeyError> {
    let text = scene.to_toml_string().map_err(|e| scene_error(&e))?;
    text.parse::<Table>().map_err(|e| KeyError {
        key: String::new(),
        message: format!("the scene's TOML does not read back: {e}"),
    })
}

/// The value of the key `name` (a bare key name or a dotted path; a table name gives the whole
/// table). `None`: a key the scene format knows but the scene leaves unset (an optional key of
/// another protocol); `protocol.kind` is given even where the written scene leaves it out.
pub fn get(scene: &Scene, name: &str) -> Result<Option<Value>, KeyError> {
    let table = scene_table(scene)?;
    if let Some(v) = table.get(name) {
        return Ok(Some(v.clone()));
    }
    let path = match lookup(&table, name)? {
        Some(path) => path,
        None => resolve(&table, name, &Value::Boolean(false), Scope::ALL)?,
    };
    if path == ["protocol", "kind"] {
        return Ok(Some(Value::String(scene.protocol.kind.name().to_owned())));
    }
    let mut here = &table;
    for (i, seg) in path.iter().enumerate() {
        let Some(v) = here.get(seg) else {
            // Known to the scene format (a dotted path is checked by trying it), but unset.
            return if i + 1 == path.len() && known(&table, &path) {
                Ok(None)
            } else {
                Err(unknown(name, &table))
            };
        };
        if i + 1 == path.len() {
            return Ok(Some(v.clone()));
        }
        here = v.as_table().ok_or_else(|| unknown(name, &table))?;
    }
    Err(unknown(name, &table))
}

/// Whether the scene format knows the key at `path` (setting it is not refused as unknown).
fn known(table: &Table, path: &[String]) -> bool {
    let mut trial = table.clone();
    for probe in [
        Value::Float(1.0),
        Value::Boolean(true),
        Value::String(String::new()),
    ] {
        if insert(&mut trial, path, probe).is_err() {
            return false;
        }
        match parse(&trial) {
            Err(e) if e.key == path.join(".") && e.message.contains("is not a known key") => {
                return false;
            }
            _ => {}
        }
    }
    true
}

/// The top-level entries of a scene table in the order of a scene file: the tables in
/// [`SECTIONS`] order, then any other (keys within a table are sorted).
pub fn ordered(table: &Table) -> Vec<(&String, &Value)> {
    let rank = |k: &str| {
        SECTIONS
            .iter()
            .position(|s| *s == k)
            .unwrap_or(SECTIONS.len())
    };
    let mut entries: Vec<(&String, &Value)> = table.iter().collect();
    entries.sort_by_key(|(k, _)| rank(k));
    entries
}

/// Every key of the scene as a dotted path, table by table ([`ordered`]; arrays are one key).
pub fn key_paths(scene: &Scene) -> Result<Vec<String>, KeyError> {
    fn walk(t: &Table, prefix: &str, out: &mut Vec<String>) {
        for (k, v) in t {
            let path = format!("{prefix}.{k}");
            match v {
                Value::Table(sub) => walk(sub, &path, out),
                _ => out.push(path),
            }
        }
    }
    let table = scene_table(scene)?;
    let mut out = Vec::new();
    for (k, v) in ordered(&table) {
        match v {
            Value::Table(sub) => walk(sub, k, &mut out),
            _ => out.push(k.clone()),
        }
    }
    Ok(out)
}

/// A copy of `scene` with `keys` (name or dotted path, value) set, validated by the scene crate.
/// `scope` limits which tables may change. The keys of the command line's overrides are applied
/// by [`Overrides::apply`], after the others. Errors name the key.
pub fn set(scene: &Scene, keys: &[(String, Value)], scope: Scope<'_>) -> Result<Scene, KeyError> {
    let mut table = scene_table(scene)?;
    let mut overrides = Overrides::default();
    let mut paths: Vec<String> = Vec::new();
    for (name, value) in keys {
        let path = resolve(&table, name, value, scope)?;
        let dotted = path.join(".");
        let allowed = match scope.sections {
            None => true,
            Some(sections) => path.len() > 1 && sections.contains(&path[0].as_str()),
        };
        if !allowed {
            return Err(KeyError {
                message: format!("`{dotted}` cannot be set here: {}", scope.refusal),
                key: dotted,
            });
        }
        if !set_override(&mut overrides, &dotted, value)? {
            insert(&mut table, &path, value.clone()).map_err(|_| unknown(name, &table))?;
            paths.push(dotted);
        }
    }
    let scene = if paths.is_empty() {
        scene.clone()
    } else {
        finish(table, &paths)?
    };
    if overrides.is_empty() {
        return Ok(scene);
    }
    overrides.apply(&scene).map_err(|e| scene_error(&e))
}

/// Sets the field of `o` that overrides the key `path` to `value`; `false` when the command
/// line has no override of that key.
fn set_override(o: &mut Overrides, path: &str, value: &Value) -> Result<bool, KeyError> {
    fn typed<T: DeserializeOwned>(path: &str, value: &Value) -> Result<Option<T>, KeyError> {
        value
            .clone()
            .try_into::<T>()
            .map(Some)
            .map_err(|e| KeyError {
                key: path.to_owned(),
                message: format!("{path} is not valid: {}", e.to_string().trim_end()),
            })
    }
    match path {
        "system.n" => o.n = typed(path, value)?,
        "system.seed" => o.seed = typed(path, value)?,
        "system.aspect" => o.aspect = typed(path, value)?,
        "material.h0" => o.h0 = typed(path, value)?,
        "material.kappa" => o.kappa = typed(path, value)?,
        "material.alpha" => o.alpha = typed(path, value)?,
        "material.ti" => o.ti = typed(path, value)?,
        "modes.sliding" => o.sliding = typed(path, value)?,
        "modes.rotation" => o.rotation = typed(path, value)?,
        "numerics.preset" => o.preset = typed(path, value)?,
        "numerics.particle_scheme" => o.particle_scheme = typed(path, value)?,
        "numerics.contact_scheme" => o.contact_scheme = typed(path, value)?,
        "numerics.dt_over_tm" => o.dt_over_tm = typed(path, value)?,
        "numerics.cutoff" => o.cutoff = typed(path, value)?,
        "numerics.skin" => o.skin = typed(path, value)?,
        "numerics.tolerance" => o.tolerance = typed(path, value)?,
        "numerics.dt_max_over_tm" => o.dt_max_over_tm = typed(path, value)?,
        "numerics.order" => o.order = typed(path, value)?,
        "protocol.tau" => o.tau = typed(path, value)?,
        "protocol.beta" => o.beta = typed(path, value)?,
        "protocol.t_max" => o.t_max = typed(path, value)?,
        "protocol.sample_every" => o.sample_every = typed(path, value)?,
        "protocol.stop_strain" => o.stop_strain = typed(path, value)?,
        "protocol.checkpoint_every" => o.checkpoint_every = typed(path, value)?,
        "protocol.kind" => o.kind = typed(path, value)?,
        "protocol.shear_rate" => o.shear_rate = typed(path, value)?,
        "protocol.constant_volume" => o.constant_volume = typed(path, value)?,
        "protocol.tau_min" => o.tau_min = typed(path, value)?,
        "protocol.tau_max" => o.tau_max = typed(path, value)?,
        "protocol.ramp_time" => o.ramp_time = typed(path, value)?,
        "protocol.amplitude" => o.amplitude = typed(path, value)?,
        "protocol.omega" => o.omega = typed(path, value)?,
        _ => return Ok(false),
    }
    Ok(true)
}

/// The path of the key `name`: its own segments when dotted, else the one table of the scene
/// that has it (`None`: no table has it).
fn lookup(table: &Table, name: &str) -> Result<Option<Vec<String>>, KeyError> {
    if name.contains('.') {
        return Ok(Some(name.split('.').map(str::to_owned).collect()));
    }
    let found: Vec<&str> = SECTIONS
        .iter()
        .copied()
        .filter(|s| {
            table
                .get(*s)
                .and_then(Value::as_table)
                .is_some_and(|t| t.contains_key(name))
        })
        .collect();
    match found.as_slice() {
        [] => Ok(None),
        [one] => Ok(Some(vec![(*one).to_owned(), name.to_owned()])),
        many => Err(KeyError {
            key: name.to_owned(),
            message: format!(
                "`{name}` is a key of several tables ({}): give its path, e.g. **{{\"{}.{name}\": ...}}",
                many.iter()
                    .map(|s| format!("{s}.{name}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                many[0]
            ),
        }),
    }
}

/// The path the key `name` is set at: [`lookup`], else a top-level key, else the first table
/// (of the scope, in [`SECTIONS`] order) that accepts it: a key that the scene format knows
/// but leaves out of the written scene when unset (an optional key) is found so too.
fn resolve(
    table: &Table,
    name: &str,
    value: &Value,
    scope: Scope<'_>,
) -> Result<Vec<String>, KeyError> {
    if let Some(path) = lookup(table, name)? {
        return Ok(path);
    }
    if table.contains_key(name) {
        return Ok(vec![name.to_owned()]);
    }
    let order: Vec<&str> = SECTIONS
        .iter()
        .copied()
        .filter(|s| scope.sections.is_none_or(|allowed| allowed.contains(s)))
        .collect();
    for section in order {
        let path = vec![section.to_owned(), name.to_owned()];
        let mut trial = table.clone();
        if insert(&mut trial, &path, value.clone()).is_err() {
            continue;
        }
        match parse(&trial) {
            Err(e) if e.key == path.join(".") && e.message.contains("is not a known key") => {}
            _ => return Ok(path),
        }
    }
    Err(unknown(name, table))
}

/// The error for a key no table has, with the keys there are.
fn unknown(name: &str, table: &Table) -> KeyError {
    let mut known: Vec<String> = Vec::new();
    for s in SECTIONS {
        if let Some(t) = table.get(s).and_then(Value::as_table) {
            known.push(format!(
                "[{s}] {}",
                t.keys().cloned().collect::<Vec<_>>().join(", ")
            ));
        }
    }
    KeyError {
        key: name.to_owned(),
        message: format!(
            "`{name}` is not a known scene key (the keys: {})",
            known.join("; ")
        ),
    }
}

/// Sets `value` at `path` in `table`; every segment but the last must be an existing table.
fn insert(table: &mut Table, path: &[String], value: Value) -> Result<(), ()> {
    let (last, parents) = path.split_last().ok_or(())?;
    let mut here = table;
    for seg in parents {
        here = here.get_mut(seg).and_then(Value::as_table_mut).ok_or(())?;
    }
    here.insert(last.clone(), value);
    Ok(())
}

/// Reads `table` back as a scene, with the preset rule of [`softdyn_scene::Overrides::apply`]
/// (`set`: the dotted paths of the keys set).
fn finish(mut table: Table, set: &[String]) -> Result<Scene, KeyError> {
    let is_set = |key: &str| set.iter().any(|p| p == &format!("numerics.{key}"));
    let Some(numerics) = table.get_mut("numerics").and_then(Value::as_table_mut) else {
        return parse(&table);
    };
    let preset = numerics
        .get("preset")
        .and_then(|v| v.clone().try_into::<Preset>().ok());
    let Some((preset, values)) = preset.and_then(|p| p.values().map(|v| (p, v))) else {
        // `custom`, or a preset name the scene crate will refuse by name.
        return parse(&table);
    };
    if is_set("preset") {
        for key in PRESET_KEYS {
            if !is_set(key) {
                match preset_value(&values, key) {
                    Some(v) => numerics.insert(key.to_owned(), v),
                    None => numerics.remove(key),
                };
            }
        }
    }
    // Read as `custom` (so that a preset-controlled key set to another value is not a
    // conflict), then labelled with the preset when the numerics follow it.
    numerics.insert("preset".to_owned(), Value::String("custom".to_owned()));
    let mut scene = parse(&table)?;
    scene.numerics.preset = preset;
    if !scene.numerics.preset_mismatches().is_empty() {
        scene.numerics.preset = Preset::Custom;
    }
    scene.validate().map_err(|v| KeyError {
        message: v.to_string(),
        key: v.key,
    })?;
    Ok(scene)
}

/// The value a preset prescribes for one of [`PRESET_KEYS`], as a TOML value (`None`: the
/// key absent, a fixed step's `tolerance`).
fn preset_value(p: &NumericsPreset, key: &str) -> Option<Value> {
    Some(match key {
        "particle_scheme" => Value::String(p.particle_scheme.name().to_owned()),
        "contact_scheme" => Value::String(p.contact_scheme.name().to_owned()),
        "dt_over_tm" => Value::Float(p.dt_over_tm),
        "tolerance" => Value::Float(p.tolerance?),
        _ => Value::Float(p.skin),
    })
}

/// The scene of a TOML table, validated; the error names the key.
fn parse(table: &Table) -> Result<Scene, KeyError> {
    let text = toml::to_string(table).map_err(|e| KeyError {
        key: String::new(),
        message: format!("the keys cannot be written as TOML: {e}"),
    })?;
    Scene::from_toml_str("scene", &text).map_err(|e| scene_error(&e))
}

/// A scene error as a key error: key and reason, without the place in the (generated) text.
pub fn scene_error(e: &SceneError) -> KeyError {
    match e {
        SceneError::Invalid { key, reason, .. } => KeyError {
            key: key.clone(),
            message: format!("{key} {reason}"),
        },
        SceneError::Syntax { message, .. } => KeyError {
            key: String::new(),
            message: format!("not valid TOML: {message}"),
        },
        SceneError::Io { file, message } => KeyError {
            key: String::new(),
            message: format!("{file}: {message}"),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use softdyn_scene::Overrides;

    fn f(name: &str, x: f64) -> (String, Value) {
        (name.to_owned(), Value::Float(x))
    }

    #[test]
    fn bare_and_dotted_names_set_the_same_key_as_the_overrides_do() {
        let base = Scene::demo();
        let ours = set(
            &base,
            &[
                f("h0", 2e-3),
                ("n".to_owned(), Value::Integer(500)),
                f("protocol.tau", 0.25),
            ],
            Scope::ALL,
        )
        .unwrap();
        let theirs = Overrides {
            h0: Some(2e-3),
            n: Some(500),
            tau: Some(0.25),
            ..Overrides::default()
        }
        .apply(&base)
        .unwrap();
        assert_eq!(ours, theirs);
    }

    #[test]
    fn presets_follow_the_command_line_rule() {
        let base = Scene::demo(); // preset fast
        let cases: Vec<(Vec<(String, Value)>, Overrides)> = vec![
            (
                vec![("preset".to_owned(), Value::String("faithful".to_owned()))],
                Overrides {
                    preset: Some(Preset::Faithful),
                    ..Overrides::default()
                },
            ),
            (
                vec![f("dt_over_tm", 20.0)],
                Overrides {
                    dt_over_tm: Some(20.0),
                    ..Overrides::default()
                },
            ),
            (
                vec![f("dt_over_tm", 40.0)],
                Overrides {
                    dt_over_tm: Some(40.0),
                    ..Overrides::default()
                },
            ),
            (
                vec![
                    ("preset".to_owned(), Value::String("faithful".to_owned())),
                    f("skin", 0.3),
                ],
                Overrides {
                    preset: Some(Preset::Faithful),
                    skin: Some(0.3),
                    ..Overrides::default()
                },
            ),
            (
                vec![("preset".to_owned(), Value::String("custom".to_owned()))],
                Overrides {
                    preset: Some(Preset::Custom),
                    ..Overrides::default()
                },
            ),
        ];
        for (keys, o) in cases {
            let ours = set(&base, &keys, Scope::ALL).unwrap();
            let theirs = o.apply(&base).unwrap();
            assert_eq!(ours, theirs, "{keys:?}");
        }
        // The adaptive preset (massless particles) sets the tolerance too; a fixed-step preset
        // named after it takes it away again; a tolerance of its own makes the numerics custom.
        let massless = Overrides {
            ti: Some(0.0),
            preset: Some(Preset::Overdamped),
            ..Overrides::default()
        }
        .apply(&base)
        .unwrap();
        let preset = |name: &str| ("preset".to_owned(), Value::String(name.to_owned()));
        let cases: Vec<(Vec<(String, Value)>, Overrides)> = vec![
            (
                vec![preset("adaptive")],
                Overrides {
                    preset: Some(Preset::Adaptive),
                    ..Overrides::default()
                },
            ),
            (
                vec![preset("adaptive"), f("tolerance", 1e-3)],
                Overrides {
                    preset: Some(Preset::Adaptive),
                    tolerance: Some(1e-3),
                    ..Overrides::default()
                },
            ),
        ];
        for (keys, o) in cases {
            let ours = set(&massless, &keys, Scope::ALL).unwrap();
            let theirs = o.apply(&massless).unwrap();
            assert_eq!(ours, theirs, "{keys:?}");
        }
        let adaptive = set(&massless, &[preset("adaptive")], Scope::ALL).unwrap();
        assert_eq!(adaptive.numerics.tolerance, Some(1e-4));
        assert_eq!(adaptive.numerics.preset, Preset::Adaptive);
        let fixed = set(&adaptive, &[preset("overdamped")], Scope::ALL).unwrap();
        assert_eq!(fixed.numerics.tolerance, None);
        assert_eq!(fixed.numerics.preset, Preset::Overdamped);
    }

    #[test]
    fn a_key_of_another_protocol_implies_its_kind_as_on_the_command_line() {
        let base = Scene::demo();
        let ours = set(&base, &[f("shear_rate", 0.1)], Scope::ALL).unwrap();
        let theirs = Overrides {
            shear_rate: Some(0.1),
            ..Overrides::default()
        }
        .apply(&base)
        .unwrap();
        assert_eq!(ours, theirs);
        assert_eq!(ours.protocol.kind.name(), "rate");
    }

    #[test]
    fn a_key_the_command_line_has_no_option_for_goes_through_the_scene_file() {
        let s = set(
            &Scene::demo(),
            &[f("arrest_window", 7.5), f("max_time", 100.0)],
            Scope::ALL,
        )
        .unwrap();
        assert_eq!((s.protocol.arrest_window, s.prepare.max_time), (7.5, 100.0));
        let e = set(&Scene::demo(), &[f("arrest_window", -1.0)], Scope::ALL).unwrap_err();
        assert_eq!(e.key, "protocol.arrest_window");
    }

    #[test]
    fn an_unknown_key_is_refused_by_name() {
        let e = set(&Scene::demo(), &[f("h00", 1.0)], Scope::ALL).unwrap_err();
        assert_eq!(e.key, "h00");
        assert!(e.message.contains("`h00` is not a known scene key"), "{e}");
        let e = set(&Scene::demo(), &[f("material.h00", 1.0)], Scope::ALL).unwrap_err();
        assert_eq!(e.key, "material.h00");
        assert!(e.message.contains("is not a known key"), "{e}");
    }

    #[test]
    fn a_bad_value_is_refused_with_its_key_and_reason() {
        let e = set(&Scene::demo(), &[f("h0", -1.0)], Scope::ALL).unwrap_err();
        assert_eq!(e.key, "material.h0");
        assert_eq!(e.message, "material.h0 must be positive, got -1");
        let e = set(&Scene::demo(), &[f("n", 500.5)], Scope::ALL).unwrap_err();
        assert_eq!(e.key, "system.n");
    }

    #[test]
    fn a_scope_refuses_the_keys_of_other_tables() {
        let scope = Scope {
            sections: Some(&["numerics", "protocol"]),
            refusal: "it belongs to the packing",
        };
        let e = set(&Scene::demo(), &[f("h0", 1e-2)], scope).unwrap_err();
        assert_eq!(e.key, "material.h0");
        assert!(e.message.contains("belongs to the packing"), "{e}");
        let s = set(&Scene::demo(), &[f("tau", 0.3), f("t_max", 5.0)], scope).unwrap();
        assert_eq!((s.protocol.tau, s.protocol.t_max), (0.3, 5.0));
        let e = set(&Scene::demo(), &[f("omegaa", 1.0)], scope).unwrap_err();
        assert_eq!(e.key, "omegaa");
    }

    #[test]
    fn keys_read_back_by_name_and_path() {
        let s = Scene::demo();
        let float = |x: f64| Some(Value::Float(x));
        assert_eq!(get(&s, "h0").unwrap(), float(s.material.h0));
        assert_eq!(get(&s, "material.h0").unwrap(), float(s.material.h0));
        assert!(
            get(&s, "size_distribution.kind").is_err(),
            "a dotted path starts at the top"
        );
        assert_eq!(
            get(&s, "material.size_distribution.kind").unwrap(),
            Some(Value::String("uniform".to_owned()))
        );
        assert!(get(&s, "protocol").unwrap().is_some_and(|v| v.is_table()));
        // The creep kind, which the written scene leaves out, and an unset optional key.
        assert_eq!(
            get(&s, "kind").unwrap(),
            Some(Value::String("creep".to_owned()))
        );
        assert_eq!(get(&s, "shear_rate").unwrap(), None);
        assert_eq!(get(&s, "protocol.omega").unwrap(), None);
        assert!(get(&s, "protocol.omegaa").is_err());
        assert!(get(&s, "nope").is_err());
        let paths = key_paths(&s).unwrap();
        assert!(paths.contains(&"material.size_distribution.half_width".to_owned()));
        assert!(paths.contains(&"protocol.tau".to_owned()));
        assert!(paths[0].starts_with("material."), "{paths:?}");
    }
}
