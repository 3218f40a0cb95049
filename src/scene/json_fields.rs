//! Reading one JSON field of a file the way every reader here does: its JSON path in the
//! message, control characters escaped, huge numbers short. Shared by the scene file
//! (`io`) and its doors and windows (`openings_io`).

use serde_json::{Map, Value};
use std::path::PathBuf;

pub use crate::read_file::printable;

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The I/O error as text (not a source: an error chain would print it twice).
    #[error("{path}: {message}")]
    Io { path: PathBuf, message: String },
    #[error("{path}: not a regular file ({kind}); give the path of a scene file")]
    NotRegular { path: PathBuf, kind: &'static str },
    #[error("{path}: file is {size} bytes, larger than the {limit}-byte limit for a scene file")]
    TooLarge { path: PathBuf, size: u64, limit: u64 },
    #[error("not a text file: invalid UTF-8 at byte {0}")]
    NotText(usize),
    #[error("not valid JSON: {0}")]
    Syntax(String),
    #[error("{path}: {message}")]
    Invalid { path: String, message: String },
}

pub(super) fn invalid(path: impl Into<String>, message: impl Into<String>) -> SceneError {
    SceneError::Invalid { path: printable(&path.into()), message: printable(&message.into()) }
}


pub(super) fn as_object<'a>(v: &'a Value, path: &str) -> Result<&'a Map<String, Value>, SceneError> {
    v.as_object().ok_or_else(|| invalid(path, format!("expected an object, got {}", kind(v))))
}

pub(super) fn as_str<'a>(v: &'a Value, path: &str) -> Result<&'a str, SceneError> {
    v.as_str().ok_or_else(|| invalid(path, format!("expected a string, got {}", kind(v))))
}

pub(super) fn required<'a>(m: &'a Map<String, Value>, path: &str, key: &str) -> Result<&'a Value, SceneError> {
    m.get(key).ok_or_else(|| invalid(format!("{path}.{key}"), "missing"))
}

pub(super) fn allow_only(m: &Map<String, Value>, path: &str, keys: &[&str]) -> Result<(), SceneError> {
    match m.keys().find(|k| !keys.contains(&k.as_str())) {
        Some(k) => Err(invalid(format!("{path}.{k}"), format!("unknown field (expected one of: {})", keys.join(", ")))),
        None => Ok(()),
    }
}

pub(super) fn finite(v: &Value, path: &str) -> Result<f32, SceneError> {
    let x = v.as_f64().ok_or_else(|| invalid(path, format!("expected a number, got {}", kind(v))))?;
    let f = x as f32;
    if !f.is_finite() {
        return Err(invalid(path, format!("{} is out of range", short_number(x))));
    }
    Ok(f)
}

/// A number for a message: plain when it is of a sensible size, else in scientific notation
/// (1e308 is not printed as 309 digits).
pub(crate) fn short_number<T: Copy + Into<f64> + std::fmt::Display + std::fmt::LowerExp>(x: T) -> String {
    let v: f64 = x.into();
    if v != 0.0 && (v.abs() >= 1e6 || v.abs() < 1e-4) { format!("{x:e}") } else { format!("{x}") }
}

/// "a number", "an array", …: what a JSON value is, for messages.
pub(crate) fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

