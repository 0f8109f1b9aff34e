//! Precise errors for a state file serde_json refuses: truncation, a NaN or infinity, a wrong
//! header, or the path of the malformed field.

use serde::de::DeserializeOwned;
use serde_json::Value;

use super::{
    CellRecord, MultistepRecord, PairRecord, ParticleRecord, ProgressRecord, STATE_FORMAT,
    STATE_FORMAT_VERSION, StateKind,
};
use crate::error::StateError;
use crate::scene::{Modes, Numerics, Prepare, Protocol, Scene, System};

/// Turn a serde_json failure into a precise error: truncation, syntax, header, or the path of
/// the malformed field (found by probing the parts of the document one by one).
pub(super) fn diagnose(file: &str, bytes: &[u8], e: &serde_json::Error) -> StateError {
    use serde_json::error::Category;
    let file_s = file.to_string();
    let malformed = |field: String, message: String| StateError::Malformed {
        file: file_s.clone(),
        field,
        line: e.line(),
        column: e.column(),
        message,
    };
    match e.classify() {
        Category::Eof => StateError::Truncated {
            file: file_s.clone(),
            line: e.line(),
            column: e.column(),
        },
        Category::Io => StateError::Io {
            file: file_s.clone(),
            message: e.to_string(),
        },
        Category::Syntax => match non_finite_token(bytes, e.line(), e.column()) {
            // JSON has no NaN or infinity: name the value and, from a copy with `null` in its
            // place, the field.
            Some((token, patched)) => {
                let field = serde_json::from_slice::<Value>(&patched)
                    .ok()
                    .and_then(|v| locate(&v))
                    .map(|(f, _)| f)
                    .unwrap_or_default();
                malformed(
                    field,
                    format!(
                        "`{token}` is not a number a state file can hold (NaN or infinite): the \
                         state was written by a run that had blown up, or the file was edited; \
                         every value must be a finite number"
                    ),
                )
            }
            None => malformed(String::new(), strip_location(e)),
        },
        Category::Data => {
            let Ok(v) = serde_json::from_slice::<Value>(bytes) else {
                return malformed(String::new(), strip_location(e));
            };
            let Some(obj) = v.as_object() else {
                return malformed(String::new(), "the top level must be a JSON object".into());
            };
            match obj.get("format") {
                Some(Value::String(s)) if s == STATE_FORMAT => {}
                Some(other) => {
                    return StateError::Format {
                        file: file_s.clone(),
                        found: other.to_string(),
                    };
                }
                None => {
                    return StateError::Format {
                        file: file_s.clone(),
                        found: "missing".to_string(),
                    };
                }
            }
            match obj.get("format_version").and_then(Value::as_u64) {
                Some(ver) if ver == u64::from(STATE_FORMAT_VERSION) => {}
                Some(ver) => {
                    return StateError::Version {
                        file: file_s.clone(),
                        found: ver,
                        supported: STATE_FORMAT_VERSION,
                    };
                }
                None => {
                    return malformed(
                        "format_version".into(),
                        "must be a non-negative integer".into(),
                    );
                }
            }
            match locate(&v) {
                Some((field, message)) => malformed(field, message),
                None => malformed(String::new(), strip_location(e)),
            }
        }
    }
}

/// The NaN or infinity (`NaN`, `-Infinity`, `inf`, ...) at or just before the 1-based `line` and
/// `column` of a syntax error, with a copy of `bytes` that has `null` in its place.
fn non_finite_token(bytes: &[u8], line: usize, column: usize) -> Option<(String, Vec<u8>)> {
    let start = bytes
        .split_inclusive(|&b| b == b'\n')
        .take(line.saturating_sub(1))
        .map(<[u8]>::len)
        .sum::<usize>();
    let line_end = bytes[start..]
        .iter()
        .position(|&b| b == b'\n')
        .map_or(bytes.len(), |p| start + p);
    let at = (start + column.saturating_sub(1)).min(line_end.saturating_sub(1));
    let word = |b: u8| b.is_ascii_alphanumeric() || b == b'-' || b == b'+' || b == b'.';
    if at < start || !word(*bytes.get(at)?) {
        return None;
    }
    let mut lo = at;
    while lo > start && word(bytes[lo - 1]) {
        lo -= 1;
    }
    let mut hi = at;
    while hi < line_end && word(bytes[hi]) {
        hi += 1;
    }
    let token = std::str::from_utf8(&bytes[lo..hi]).ok()?;
    let bare = token.trim_start_matches(['-', '+']).to_ascii_lowercase();
    if !matches!(bare.as_str(), "nan" | "inf" | "infinity") {
        return None;
    }
    let mut patched = bytes[..lo].to_vec();
    patched.extend_from_slice(b"null");
    patched.extend_from_slice(&bytes[hi..]);
    Some((token.to_owned(), patched))
}

/// serde_json's message without its " at line L column C" suffix (reported separately).
fn strip_location(e: &serde_json::Error) -> String {
    let s = e.to_string();
    match s.rfind(" at line ") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

type Probe = fn(&Value) -> Result<(), String>;

fn probe<T: DeserializeOwned>(v: &Value) -> Result<(), String> {
    T::deserialize(v).map(|_| ()).map_err(|e| e.to_string())
}

/// Probe the known fields of a record object first, then the whole record (which reports
/// missing and unknown fields). Returns the failing field's suffix (`.radius`, or empty) and
/// message.
fn locate_record(v: &Value, fields: &[(&str, Probe)], whole: Probe) -> Option<(String, String)> {
    if let Some(obj) = v.as_object() {
        for (name, p) in fields {
            if let Some(x) = obj.get(*name)
                && let Err(m) = p(x)
            {
                return Some((format!(".{name}"), m));
            }
        }
    }
    whole(v).err().map(|m| (String::new(), m))
}

/// Probe every element of an array of records; the first failure gives `NAME[k].field`.
fn locate_array(
    name: &str,
    v: &Value,
    fields: &[(&str, Probe)],
    whole: Probe,
) -> Option<(String, String)> {
    let Some(items) = v.as_array() else {
        return Some((name.to_string(), "must be an array".to_string()));
    };
    items.iter().enumerate().find_map(|(k, item)| {
        locate_record(item, fields, whole).map(|(f, m)| (format!("{name}[{k}]{f}"), m))
    })
}

/// The scene's tables have serde defaults for every key, so a table can be probed one key at a
/// time: `{key: value}` alone fails exactly when that key's value is malformed.
fn locate_scene(v: &Value) -> Option<(String, String)> {
    let tables: [(&str, Probe); 6] = [
        ("material", probe::<crate::scene::Material>),
        ("modes", probe::<Modes>),
        ("system", probe::<System>),
        ("numerics", probe::<Numerics>),
        ("protocol", probe::<Protocol>),
        ("prepare", probe::<Prepare>),
    ];
    if let Some(obj) = v.as_object() {
        for (name, p) in tables {
            let Some(t) = obj.get(name) else { continue };
            if p(t).is_ok() {
                continue;
            }
            if let Some(fields) = t.as_object() {
                for (key, x) in fields {
                    let single = Value::Object([(key.clone(), x.clone())].into_iter().collect());
                    if let Err(m) = p(&single) {
                        return Some((format!("scene.{name}.{key}"), m));
                    }
                }
            }
            return Some((format!("scene.{name}"), p(t).err().unwrap_or_default()));
        }
    }
    probe::<Scene>(v).err().map(|m| ("scene".to_string(), m))
}

/// The path and message of the first malformed part of a state document.
fn locate(v: &Value) -> Option<(String, String)> {
    let obj = v.as_object()?;
    let f3: Probe = probe::<[f64; 3]>;
    let particle_fields: [(&str, Probe); 5] = [
        ("position", f3),
        ("velocity", f3),
        ("spin", f3),
        ("radius", probe::<f64>),
        ("higher_derivatives", probe::<Vec<[f64; 3]>>),
    ];
    let pair_fields: [(&str, Probe); 8] = [
        ("i", probe::<usize>),
        ("j", probe::<usize>),
        ("gap", probe::<f64>),
        ("delta_t", f3),
        ("theta", f3),
        ("branch", f3),
        ("gap_rate", probe::<f64>),
        ("gap_secant", probe::<Option<f64>>),
    ];
    let cell_fields: [(&str, Probe); 8] = [
        ("lx", probe::<f64>),
        ("lz", probe::<f64>),
        ("height", probe::<f64>),
        ("offset", probe::<f64>),
        ("strain", probe::<f64>),
        ("gamma_dot", probe::<f64>),
        ("height_rate", probe::<f64>),
        ("extra", probe::<Vec<f64>>),
    ];
    let progress_fields: [(&str, Probe); 5] = [
        ("next_sample_time", probe::<f64>),
        ("rows_written", probe::<u64>),
        ("series_bytes", probe::<u64>),
        ("next_checkpoint_time", probe::<f64>),
        ("extra", probe::<Vec<f64>>),
    ];
    let multistep_fields: [(&str, Probe); 3] = [
        ("dt", probe::<f64>),
        ("secant", probe::<Vec<[f64; 3]>>),
        ("cell_secant", probe::<[f64; 2]>),
    ];
    let scalars: [(&str, Probe); 6] = [
        ("softdyn_version", probe::<String>),
        ("kind", probe::<StateKind>),
        ("seed", probe::<u64>),
        ("time", probe::<f64>),
        ("step", probe::<u64>),
        ("format_version", probe::<u32>),
    ];
    for (name, p) in scalars {
        if let Some(x) = obj.get(name)
            && let Err(m) = p(x)
        {
            return Some((name.to_string(), m));
        }
    }
    if let Some(s) = obj.get("scene")
        && let Some(found) = locate_scene(s)
    {
        return Some(found);
    }
    if let Some(c) = obj.get("cell")
        && let Some((f, m)) = locate_record(c, &cell_fields, probe::<CellRecord>)
    {
        return Some((format!("cell{f}"), m));
    }
    if let Some(p) = obj.get("particles")
        && let Some(found) = locate_array("particles", p, &particle_fields, probe::<ParticleRecord>)
    {
        return Some(found);
    }
    if let Some(p) = obj.get("pairs")
        && let Some(found) = locate_array("pairs", p, &pair_fields, probe::<PairRecord>)
    {
        return Some(found);
    }
    if let Some(p) = obj.get("progress")
        && !p.is_null()
        && let Some((f, m)) = locate_record(p, &progress_fields, probe::<ProgressRecord>)
    {
        return Some((format!("progress{f}"), m));
    }
    if let Some(m) = obj.get("multistep")
        && !m.is_null()
        && let Some((f, msg)) = locate_record(m, &multistep_fields, probe::<MultistepRecord>)
    {
        return Some((format!("multistep{f}"), msg));
    }
    None
}
