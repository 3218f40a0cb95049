//! Reading `room.openings` from a scene file (docs/FORMATS.md, "Openings"), with the same
//! path-naming, one-line errors as the rest of the scene: each opening lies wholly on its
//! wall, no two overlap, a door stands on the floor, the top stays under the ceiling.

use serde_json::Value;

use super::json_fields::{allow_only, as_object, as_str, finite, invalid, kind, printable, required, short_number};
use super::openings::{Hinge, Opening, OpeningKind, Swing};
use super::{Room, SceneError};

/// Most openings one room may have.
pub const MAX_OPENINGS: usize = 64;
/// Contact tolerance (m): an opening may end exactly at a corner or touch its neighbour.
const EPS: f32 = 1e-3;

pub(super) fn openings_from(v: &Value, path: &str, room: &Room) -> Result<Vec<Opening>, SceneError> {
    let Value::Array(items) = v else {
        return Err(invalid(path, format!("expected an array of doors and windows, got {}", kind(v))));
    };
    if items.len() > MAX_OPENINGS {
        return Err(invalid(path, format!("{} openings, more than the limit of {MAX_OPENINGS} per room", items.len())));
    }
    let floor = room.floor_polygon();
    let mut out: Vec<Opening> = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let p = format!("{path}[{i}]");
        let o = opening_from(item, &p)?;
        on_its_wall(&o, &p, &floor, room.height())?;
        if let Some(j) = out.iter().position(|q| q.id == o.id) {
            return Err(invalid(format!("{p}.id"), format!("duplicate id \"{}\" (also {path}[{j}])", o.id)));
        }
        if let Some(j) = out.iter().position(|q| q.wall == o.wall && overlap(q, &o) > EPS) {
            return Err(invalid(&p, format!("{} overlaps {} on wall {} by {:.2} m", o.id, out[j].id, o.wall, overlap(&out[j], &o))));
        }
        out.push(o);
    }
    Ok(out)
}

fn overlap(a: &Opening, b: &Opening) -> f32 {
    (a.offset + a.width / 2.0).min(b.offset + b.width / 2.0) - (a.offset - a.width / 2.0).max(b.offset - b.width / 2.0)
}

fn opening_from(v: &Value, path: &str) -> Result<Opening, SceneError> {
    let m = as_object(v, path)?;
    allow_only(m, path, &["id", "kind", "wall", "offset", "width", "height", "sill", "swing", "hinge"])?;
    let id = as_str(required(m, path, "id")?, &format!("{path}.id"))?.to_string();
    if id.trim().is_empty() || id.len() > 200 {
        return Err(invalid(format!("{path}.id"), "must be 1 to 200 bytes, not blank"));
    }
    if let Some(c) = id.chars().find(|c| c.is_control()) {
        return Err(invalid(format!("{path}.id"), format!("must be printable (it holds the control character U+{:04X})", c as u32)));
    }
    let kind: OpeningKind = word(m, path, "kind", &["door", "window"])?.ok_or_else(|| invalid(format!("{path}.kind"), "missing (door or window)"))?;
    let wall_v = required(m, path, "wall")?;
    let wall = wall_v.as_u64().filter(|&w| w < 1024).ok_or_else(|| invalid(format!("{path}.wall"), format!("expected the index of a floor edge, got {}", wall_v)))? as usize;
    let number = |key: &str, default: Option<f32>| -> Result<f32, SceneError> {
        match (m.get(key), default) {
            (None, Some(d)) => Ok(d),
            (None, None) => Err(invalid(format!("{path}.{key}"), "missing")),
            (Some(x), _) => finite(x, &format!("{path}.{key}")),
        }
    };
    let (offset, width, height, sill) = (number("offset", None)?, number("width", None)?, number("height", None)?, number("sill", Some(0.0))?);
    for (key, x) in [("width", width), ("height", height)] {
        if !(x > 0.0 && x <= 20.0) {
            return Err(invalid(format!("{path}.{key}"), format!("must be > 0 and at most 20 m, got {}", short_number(x))));
        }
    }
    if !(0.0..=20.0).contains(&sill) {
        return Err(invalid(format!("{path}.sill"), format!("must be 0 to 20 m above the floor, got {}", short_number(sill))));
    }
    let swing: Option<Swing> = word(m, path, "swing", &["in", "out", "sliding"])?;
    let hinge: Option<Hinge> = word(m, path, "hinge", &["start", "end"])?;
    if kind == OpeningKind::Window {
        if let Some(key) = [("swing", swing.is_some()), ("hinge", hinge.is_some())].iter().find(|(_, set)| *set).map(|(k, _)| k) {
            return Err(invalid(format!("{path}.{key}"), "is for doors only"));
        }
    } else if sill.abs() > EPS {
        return Err(invalid(format!("{path}.sill"), format!("a door stands on the floor (sill 0), got {}", short_number(sill))));
    }
    Ok(Opening { id, kind, wall, offset, width, height, sill, swing, hinge })
}

/// An optional lower-case word among `allowed`, read as `T`.
fn word<T: serde::de::DeserializeOwned>(m: &serde_json::Map<String, Value>, path: &str, key: &str, allowed: &[&str]) -> Result<Option<T>, SceneError> {
    let Some(v) = m.get(key) else { return Ok(None) };
    let s = as_str(v, &format!("{path}.{key}"))?;
    if !allowed.contains(&s) {
        return Err(invalid(format!("{path}.{key}"), format!("\"{}\" is not one of {}", printable(s), allowed.join(", "))));
    }
    serde_json::from_value(Value::String(s.to_string())).map(Some).map_err(|e| invalid(format!("{path}.{key}"), e.to_string()))
}

fn on_its_wall(o: &Opening, path: &str, floor: &[[f32; 2]], room_height: f32) -> Result<(), SceneError> {
    let n = floor.len();
    if o.wall >= n {
        return Err(invalid(format!("{path}.wall"), format!("the floor has walls 0 to {}, not {}", n - 1, o.wall)));
    }
    let (a, b) = (floor[o.wall], floor[(o.wall + 1) % n]);
    let len = (b[0] - a[0]).hypot(b[1] - a[1]);
    let (lo, hi) = (o.offset - o.width / 2.0, o.offset + o.width / 2.0);
    if lo < -EPS || hi > len + EPS {
        return Err(invalid(path, format!("{} runs from {lo:.2} m to {hi:.2} m along wall {}, which is {len:.2} m long: the whole width must be on its wall", o.id, o.wall)));
    }
    if o.top() > room_height + EPS {
        return Err(invalid(path, format!("{} reaches {:.2} m (sill + height), above the room's {:.2} m", o.id, o.top(), room_height)));
    }
    Ok(())
}
