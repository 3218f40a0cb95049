//! Reading, validating and writing `*.room.json` (docs/FORMATS.md, "The scene file").
//!
//! Loading never trusts the file: it caps the size, rejects non-text, parses with serde_json's
//! recursion limit, then checks every field by hand so the first problem is reported with its
//! JSON path (`$.objects[2].size[1]: must be > 0, got -0.5`).

use serde_json::{Map, Value};
use std::path::Path;

use crate::read_file::ReadError;

use super::json_fields::{allow_only, as_object, as_str, finite, invalid, required};
pub(crate) use super::json_fields::{kind, short_number};
pub use super::json_fields::{SceneError, printable};
use super::{Category, FORMAT, Object, Room, RoomType, Scene, VERSION};
use crate::atomic_file::write_atomic;

/// Objects a scene file may hold: far above any real room (3D-FRONT rooms hold at most a few
/// dozen) and what the editor can handle in reasonable time and memory.
pub const MAX_OBJECTS: usize = 1000;
/// Physical bounds, in metres: a room or a piece of furniture at most `MAX_SIZE` along any
/// axis, every position within `MAX_COORD` of the origin.
pub const MAX_SIZE: f32 = 100.0;
pub const MAX_COORD: f32 = 1000.0;
/// The smallest room, in metres along the floor and in height (a room narrower than this has
/// no floor to draw or to stand furniture on).
pub const MIN_ROOM: f32 = 0.1;
/// The longest description (characters).
pub const MAX_DESCRIPTION: usize = 1000;

/// Scene files are a few kilobytes; anything far larger is not a scene.
pub const MAX_SCENE_BYTES: u64 = 8 * 1024 * 1024;

/// Loads and validates a scene file (a regular file; a byte-order mark is allowed).
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    let bytes = crate::read_file::read_regular(path, MAX_SCENE_BYTES).map_err(|e| match e {
        ReadError::Io { path, message } => SceneError::Io { path, message },
        ReadError::NotRegular { path, kind } => SceneError::NotRegular { path, kind },
        ReadError::TooLarge { path, size, limit } => SceneError::TooLarge { path, size, limit },
    })?;
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&bytes);
    let text = std::str::from_utf8(bytes).map_err(|e| SceneError::NotText(e.valid_up_to()))?;
    from_json_str(text)
}

/// Parses and validates scene JSON text.
pub fn from_json_str(text: &str) -> Result<Scene, SceneError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if let Some(i) = text.find('\0') {
        return Err(SceneError::NotText(i));
    }
    unique_keys(text).map_err(SceneError::Syntax)?;
    let value: Value = serde_json::from_str(text).map_err(|e| SceneError::Syntax(e.to_string()))?;
    from_value(&value)
}

/// Refuses JSON in which an object has the same key twice (a parser keeps the last one, so a
/// second `"objects": []` would silently empty the room). Scene, project, settings and op
/// files all go through it.
pub fn unique_keys(text: &str) -> Result<(), String> {
    use serde::de::{Deserialize, Deserializer, Error, MapAccess, SeqAccess, Visitor};
    struct Keys;
    struct KeysVisitor;
    impl<'de> Visitor<'de> for KeysVisitor {
        type Value = Keys;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("JSON")
        }
        fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Keys, A::Error> {
            let mut seen = std::collections::HashSet::new();
            while let Some(k) = map.next_key::<String>()? {
                if !seen.insert(k.clone()) {
                    return Err(A::Error::custom(format!("the key \"{}\" appears twice in one object", printable(&k))));
                }
                map.next_value::<Keys>()?;
            }
            Ok(Keys)
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Keys, A::Error> {
            while seq.next_element::<Keys>()?.is_some() {}
            Ok(Keys)
        }
        fn visit_bool<E>(self, _: bool) -> Result<Keys, E> { Ok(Keys) }
        fn visit_i64<E>(self, _: i64) -> Result<Keys, E> { Ok(Keys) }
        fn visit_u64<E>(self, _: u64) -> Result<Keys, E> { Ok(Keys) }
        fn visit_f64<E>(self, _: f64) -> Result<Keys, E> { Ok(Keys) }
        fn visit_str<E>(self, _: &str) -> Result<Keys, E> { Ok(Keys) }
        fn visit_unit<E>(self) -> Result<Keys, E> { Ok(Keys) }
    }
    impl<'de> Deserialize<'de> for Keys {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Keys, D::Error> {
            d.deserialize_any(KeysVisitor)
        }
    }
    serde_json::from_str::<Keys>(text).map(|_| ()).map_err(|e| e.to_string())
}

/// Validates a parsed JSON value and converts it to a scene.
pub fn from_value(v: &Value) -> Result<Scene, SceneError> {
    let root = as_object(v, "$")?;
    allow_only(root, "$", &["format", "version", "room", "objects"])?;
    match root.get("format") {
        Some(Value::String(s)) if s == FORMAT => {}
        Some(other) => return Err(invalid("$.format", format!("expected \"{FORMAT}\", got {}", short(other)))),
        None => return Err(invalid("$.format", format!("missing (expected \"{FORMAT}\")"))),
    }
    match root.get("version") {
        Some(Value::Number(n)) if n.as_u64() == Some(VERSION as u64) => {}
        Some(other) => {
            return Err(invalid("$.version", format!("unsupported version {} (this build reads version {VERSION})", short(other))));
        }
        None => return Err(invalid("$.version", "missing")),
    }
    let room = room_from(required(root, "$", "room")?, "$.room")?;
    let objects_v = required(root, "$", "objects")?;
    let Value::Array(items) = objects_v else {
        return Err(invalid("$.objects", format!("expected an array, got {}", kind(objects_v))));
    };
    if items.len() > MAX_OBJECTS {
        return Err(invalid("$.objects", format!("{} objects, more than the limit of {MAX_OBJECTS} per room", items.len())));
    }
    let mut objects: Vec<Object> = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let path = format!("$.objects[{i}]");
        let o = object_from(item, &path, room.room_type)?;
        if let Some(j) = objects.iter().position(|p| p.id == o.id) {
            return Err(invalid(format!("{path}.id"), format!("duplicate id \"{}\" (also $.objects[{j}])", o.id)));
        }
        if let Some(k) = room.openings.iter().position(|p| p.id == o.id) {
            return Err(invalid(format!("{path}.id"), format!("\"{}\" is the id of an opening too ($.room.openings[{k}])", o.id)));
        }
        objects.push(o);
    }
    Ok(Scene { room, objects })
}

/// Checks a scene built in memory (after an edit) with the same rules as loading.
pub fn validate(scene: &Scene) -> Result<(), SceneError> {
    from_value(&to_value(scene)).map(|_| ())
}

/// The scene in its file form (`format`, `version`, `room`, `objects`) as a JSON value.
pub fn to_value(scene: &Scene) -> Value {
    let mut root = Map::new();
    root.insert("format".into(), Value::from(FORMAT));
    root.insert("version".into(), Value::from(VERSION));
    root.insert("room".into(), serde_json::to_value(&scene.room).expect("room serialises"));
    root.insert("objects".into(), serde_json::to_value(&scene.objects).expect("objects serialise"));
    let mut v = Value::Object(root);
    shortest_f32(&mut v);
    v
}

/// Rewrites every float as the shortest decimal that reads back as the same f32 (`to_value`
/// widens f32 to f64, which would save 0.55 as 0.550000011920929).
pub(crate) fn shortest_f32(v: &mut Value) {
    match v {
        Value::Number(n) if n.is_f64() => {
            let f = n.as_f64().unwrap_or_default() as f32;
            if let Some(m) = f.to_string().parse::<f64>().ok().and_then(serde_json::Number::from_f64) {
                *n = m;
            }
        }
        Value::Array(a) => a.iter_mut().for_each(shortest_f32),
        Value::Object(m) => m.values_mut().for_each(shortest_f32),
        _ => {}
    }
}

/// The scene as pretty JSON text, with format and version.
pub fn to_json_string(scene: &Scene) -> String {
    serde_json::to_string_pretty(&to_value(scene)).expect("scene serialises") + "\n"
}

/// Validates, then writes the scene atomically.
pub fn save(path: &Path, scene: &Scene) -> Result<(), SceneError> {
    validate(scene)?;
    write_atomic(path, to_json_string(scene).as_bytes())
        .map_err(|e| SceneError::Io { path: path.to_path_buf(), message: e.to_string() })
}

fn room_from(v: &Value, path: &str) -> Result<Room, SceneError> {
    let m = as_object(v, path)?;
    allow_only(m, path, &["type", "size", "floor", "openings"])?;
    let type_v = required(m, path, "type")?;
    let room_type: RoomType = as_str(type_v, &format!("{path}.type"))?
        .parse()
        .map_err(|e: String| invalid(format!("{path}.type"), e))?;
    let size = positive_vec3(required(m, path, "size")?, &format!("{path}.size"))?;
    if let Some(i) = (0..3).find(|&i| size[i] < MIN_ROOM) {
        return Err(invalid(format!("{path}.size[{i}]"), format!("{} m is too small for a room (at least {MIN_ROOM} m)", short_number(size[i]))));
    }
    let floor = match m.get("floor") {
        None | Some(Value::Null) => None,
        Some(f) => Some(floor_from(f, &format!("{path}.floor"))?),
    };
    let mut room = Room { room_type, size, floor, openings: Vec::new() };
    if let Some(v) = m.get("openings").filter(|v| !v.is_null()) {
        room.openings = super::openings_io::openings_from(v, &format!("{path}.openings"), &room)?;
    }
    Ok(room)
}

fn floor_from(v: &Value, path: &str) -> Result<Vec<[f32; 2]>, SceneError> {
    let Value::Array(points) = v else {
        return Err(invalid(path, format!("expected an array of [x, z] points, got {}", kind(v))));
    };
    if points.len() < 3 {
        return Err(invalid(path, format!("a floor polygon needs at least 3 points, got {}", points.len())));
    }
    if points.len() > 1024 {
        return Err(invalid(path, format!("a floor polygon may have at most 1024 points, got {}", points.len())));
    }
    let pts = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let a = numbers::<2>(p, &format!("{path}[{i}]"))?;
            Ok([a[0], a[1]])
        })
        .collect::<Result<Vec<_>, SceneError>>()?;
    // A crossing first: a self-crossing outline has no meaningful orientation (a figure eight
    // has area 0).
    if let Some((i, j)) = super::collision::first_self_intersection(&pts) {
        return Err(invalid(path, format!("the floor polygon crosses itself: edge {i} crosses edge {j}")));
    }
    let area = super::collision::signed_area(&pts);
    if area <= 0.0 {
        return Err(invalid(path, format!(
            "the floor polygon must be counter-clockwise (positive shoelace area on x, z); its area is {area:.4}"
        )));
    }
    Ok(pts)
}

fn object_from(v: &Value, path: &str, room_type: RoomType) -> Result<Object, SceneError> {
    let m = as_object(v, path)?;
    allow_only(m, path, &["id", "category", "description", "asset", "position", "size", "yaw"])?;
    let id = as_str(required(m, path, "id")?, &format!("{path}.id"))?.to_string();
    if id.trim().is_empty() {
        return Err(invalid(format!("{path}.id"), "must not be empty"));
    }
    if id.len() > 200 {
        return Err(invalid(format!("{path}.id"), "longer than 200 characters"));
    }
    if let Some(c) = id.chars().find(|c| c.is_control()) {
        // Echoing it would let a file drive the terminal (ANSI escapes).
        return Err(invalid(format!("{path}.id"), format!("must be printable (it holds the control character U+{:04X})", c as u32)));
    }
    let cat_path = format!("{path}.category");
    let category: Category = as_str(required(m, path, "category")?, &cat_path)?
        .parse()
        .map_err(|e: String| invalid(&cat_path, e))?;
    if !room_type.allows(category) {
        return Err(invalid(&cat_path, format!("category \"{category}\" is not allowed in a {room_type}")));
    }
    let description = match m.get("description") {
        None | Some(Value::Null) => String::new(),
        Some(d) => description(as_str(d, &format!("{path}.description"))?, &format!("{path}.description"))?,
    };
    let asset = match m.get("asset") {
        None | Some(Value::Null) => None,
        Some(a) => Some(as_str(a, &format!("{path}.asset"))?.to_string()),
    };
    let position = numbers::<3>(required(m, path, "position")?, &format!("{path}.position"))?;
    for (i, x) in position.iter().enumerate() {
        if x.abs() > MAX_COORD {
            return Err(invalid(format!("{path}.position[{i}]"), format!("{} m is not a position in a room (at most {MAX_COORD} m from its centre)", short_number(*x))));
        }
    }
    let size = positive_vec3(required(m, path, "size")?, &format!("{path}.size"))?;
    let yaw = match m.get("yaw") {
        None => 0.0,
        Some(y) => finite(y, &format!("{path}.yaw"))?,
    };
    Ok(Object { id, category, description, asset, position, size, yaw })
}

/// A description holds printable text only: any character but the control characters
/// (U+0000–U+001F, U+007F–U+009F) and the non-characters U+FFFE and U+FFFF, which XML files
/// (Sweet Home 3D homes) cannot hold; at most [`MAX_DESCRIPTION`] characters.
fn description(d: &str, path: &str) -> Result<String, SceneError> {
    if let Some(c) = d.chars().find(|&c| c.is_control() || c == '\u{FFFE}' || c == '\u{FFFF}') {
        return Err(invalid(path, format!("holds the character U+{:04X}; a description may hold any printable character but no control characters (U+0000–U+001F, U+007F–U+009F) or U+FFFE/U+FFFF", c as u32)));
    }
    if d.chars().count() > MAX_DESCRIPTION {
        return Err(invalid(path, format!("longer than {MAX_DESCRIPTION} characters")));
    }
    Ok(d.to_string())
}

fn numbers<const N: usize>(v: &Value, path: &str) -> Result<[f32; N], SceneError> {
    let Value::Array(a) = v else {
        return Err(invalid(path, format!("expected an array of {N} numbers, got {}", kind(v))));
    };
    if a.len() != N {
        return Err(invalid(path, format!("expected {N} numbers, got {}", a.len())));
    }
    let mut out = [0.0; N];
    for (i, x) in a.iter().enumerate() {
        out[i] = finite(x, &format!("{path}[{i}]"))?;
    }
    Ok(out)
}

fn positive_vec3(v: &Value, path: &str) -> Result<[f32; 3], SceneError> {
    let s = numbers::<3>(v, path)?;
    for (i, x) in s.iter().enumerate() {
        if *x <= 0.0 {
            return Err(invalid(format!("{path}[{i}]"), format!("must be > 0, got {}", short_number(*x))));
        }
        if *x > MAX_SIZE {
            return Err(invalid(format!("{path}[{i}]"), format!("{} m is not a physical size (at most {MAX_SIZE} m)", short_number(*x))));
        }
    }
    Ok(s)
}

fn short(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 40 { format!("{}…", s.chars().take(40).collect::<String>()) } else { s }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_are_written_as_their_shortest_f32_form_and_read_back_exactly() {
        let text = include_str!("../../assets/scenes/bedroom.room.json");
        let scene = from_json_str(text).unwrap();
        let out = to_json_string(&scene);
        assert!(out.contains("0.55") && !out.contains("0.5500000"), "{out}");
        assert_eq!(from_json_str(&out).unwrap(), scene);
    }
}
