//! A home's doors and windows as the imported room's openings, and a room's openings as
//! door-or-window pieces of a new home (docs/FORMATS.md, "Sweet Home 3D homes").
//!
//! A door or window becomes an opening of the room when it stands in one of the room's walls:
//! its centre within the wall's thickness of a floor edge, its width along that edge (within
//! 5°). A window is one raised more than 0.3 m or named so; a door's swing comes from its
//! sashes (a leaf that opens toward the piece's front; the front facing into the room: in).

use super::home_xml::{HomeXml, HomeRoom, Piece, PieceKind};
use crate::scene::{Hinge, Opening, OpeningKind, Swing};

/// Most a door or window's width axis may turn from its wall (5°, as a sine).
const PARALLEL: f32 = 0.0872;
/// A piece raised more than this above the floor is a window (m).
const WINDOW_SILL: f32 = 0.3;

/// The room's openings from the home's doors and windows on its level, and the doors and
/// windows on its floor that are not openings, with why.
pub(super) fn openings_of(home: &HomeXml, room: &HomeRoom, floor: &[[f32; 2]], origin_cm: [f32; 2], room_height: f32) -> (Vec<Opening>, Vec<(String, String)>) {
    let (mut out, mut skipped): (Vec<Opening>, Vec<(String, String)>) = (Vec::new(), Vec::new());
    for p in home.pieces.iter().filter(|p| p.kind == PieceKind::DoorOrWindow && p.level == room.level && !p.in_group) {
        let centre = [(p.x - origin_cm[0]) / 100.0, (p.y - origin_cm[1]) / 100.0];
        let reach = wall_thickness(home, room, [p.x, p.y]).unwrap_or(p.depth).max(5.0) / 100.0;
        let Some((wall, offset)) = edge_of(floor, centre, p.angle, reach) else {
            if crate::scene::collision::point_in_polygon([p.x, p.y], &room.points) {
                skipped.push((p.name.clone(), "a door or window not in one of the room's walls".into()));
            }
            continue;
        };
        match opening(p, floor, wall, offset, room_height, &out) {
            Ok(o) => out.push(o),
            Err(why) => skipped.push((p.name.clone(), why)),
        }
    }
    (out, skipped)
}

/// The thickness of the wall whose centre line passes through `at` (cm), if any.
fn wall_thickness(home: &HomeXml, room: &HomeRoom, at: [f32; 2]) -> Option<f32> {
    home.wall_lines
        .iter()
        .filter(|w| w.level == room.level && w.thickness > 0.0)
        .filter(|w| crate::scene::collision::segment_distance(at, w.start, w.end) <= w.thickness / 2.0 + 2.0)
        .map(|w| w.thickness)
        .next()
}

/// The floor edge a piece at `centre` (m) turned by `angle` stands in, and its offset along it.
fn edge_of(floor: &[[f32; 2]], centre: [f32; 2], angle: f32, reach: f32) -> Option<(usize, f32)> {
    let n = floor.len();
    let width_axis = [angle.cos(), angle.sin()];
    (0..n).find_map(|i| {
        let (a, b) = (floor[i], floor[(i + 1) % n]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let e = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
        let d = [centre[0] - a[0], centre[1] - a[1]];
        let (along, across) = (d[0] * e[0] + d[1] * e[1], (e[0] * d[1] - e[1] * d[0]).abs());
        let parallel = (width_axis[0] * e[1] - width_axis[1] * e[0]).abs() <= PARALLEL;
        (parallel && across <= reach && (0.0..=len).contains(&along)).then_some((i, along))
    })
}

/// The opening a piece makes on edge `wall` (fitted to the wall and under the ceiling), or why not.
fn opening(p: &Piece, floor: &[[f32; 2]], wall: usize, offset: f32, room_height: f32, taken: &[Opening]) -> Result<Opening, String> {
    let n = floor.len();
    let (a, b) = (floor[wall], floor[(wall + 1) % n]);
    let len = (b[0] - a[0]).hypot(b[1] - a[1]);
    let width = p.width / 100.0;
    if width <= 0.0 || width > len + 1e-3 {
        return Err(format!("{:.2} m wide, wider than its wall", width));
    }
    let named = |w: &str| p.name.to_lowercase().contains(w) || p.catalog_id.as_deref().is_some_and(|c| c.to_lowercase().contains(w));
    let window = p.elevation / 100.0 > WINDOW_SILL || (named("window") && !named("door"));
    let kind = if window { OpeningKind::Window } else { OpeningKind::Door };
    let sill = if window { (p.elevation / 100.0).max(0.0) } else { 0.0 };
    let height = (p.height / 100.0).min(room_height - sill);
    if height <= 0.0 {
        return Err("above the room's ceiling".into());
    }
    let offset = offset.clamp(width / 2.0, len - width / 2.0);
    let count = taken.iter().filter(|o| o.kind == kind).count() + 1;
    let (swing, hinge) = if window { (None, None) } else { swing_of(p, a, b) };
    let o = Opening { id: format!("{}-{count}", kind.name()), kind, wall, offset, width, height, sill, swing, hinge };
    if let Some(other) = taken.iter().find(|q| q.wall == wall && (q.offset - o.offset).abs() < (q.width + o.width) / 2.0 - 1e-3) {
        return Err(format!("overlaps {} in its wall", other.id));
    }
    Ok(o)
}

/// A door's swing and hinge from its first sash: in when its front (where the leaf opens)
/// faces into the room; the hinge at the end of the wall the sash's axis is nearer. No sash:
/// sliding (an opening without a leaf).
fn swing_of(p: &Piece, a: [f32; 2], b: [f32; 2]) -> (Option<Swing>, Option<Hinge>) {
    let Some(&[axis, _]) = p.sashes.first() else { return (Some(Swing::Sliding), None) };
    let len = (b[0] - a[0]).hypot(b[1] - a[1]);
    let e = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
    let inward = [-e[1], e[0]];
    let (c, s) = (p.angle.cos(), p.angle.sin());
    let front = [-s, c];
    let swing = if front[0] * inward[0] + front[1] * inward[1] > 0.0 { Swing::In } else { Swing::Out };
    let axis = if p.mirrored { p.width - axis } else { axis };
    // Along the piece's width axis (cos, sin), from its centre (m); then along the wall.
    let h = (axis - p.width / 2.0) / 100.0;
    let along = h * (c * e[0] + s * e[1]);
    (Some(swing), Some(if along < 0.0 { Hinge::Start } else { Hinge::End }))
}

/// An opening as a `<doorOrWindow>` of a new home whose walls are `wall_cm` thick, their centre
/// lines half that outside the floor (`floor` in metres, its model the entry `model`): centred
/// in the wall, its front (where an inward leaf opens) into the room, a sash at its hinge.
pub(super) fn door_or_window(o: &Opening, floor: &[[f32; 2]], model: &str, wall_cm: f32) -> Option<String> {
    let span = o.span(floor)?;
    let c = span.centre();
    let (x, y) = (c[0] * 100.0 - span.inward[0] * wall_cm / 2.0, c[1] * 100.0 - span.inward[1] * wall_cm / 2.0);
    // The piece's width axis: along the wall, reversed for an outward door (front outside).
    let out = o.swing() == Swing::Out && o.is_door();
    let dir = if out { [-span.along[0], -span.along[1]] } else { span.along };
    let angle = dir[1].atan2(dir[0]).rem_euclid(std::f32::consts::TAU);
    let (w, h) = (o.width * 100.0, o.height * 100.0);
    let sash = match (o.kind, o.swing()) {
        (OpeningKind::Door, Swing::In | Swing::Out) => {
            // Hinged at the wall's start: on the −along side, the piece's left unless reversed.
            let left = (o.hinge() == Hinge::Start) != out;
            let (axis, end) = if left { (0.0, -std::f32::consts::FRAC_PI_2) } else { (w, std::f32::consts::FRAC_PI_2) };
            format!("<sash xAxis='{}' yAxis='{}' width='{}' startAngle='0.0' endAngle='{}'/>", num(axis), num(wall_cm), num(w), num(end))
        }
        _ => String::new(),
    };
    let name = if o.is_door() { "Door" } else { "Window" };
    Some(format!(
        "  <doorOrWindow id='doorOrWindow-editroom-{}' name='{name}' description='{}' creator='EditRoom' model='{model}' x='{}' y='{}' elevation='{}' angle='{}' width='{}' depth='{}' height='{}' wallThickness='1.0' wallDistance='0.0' boundToWall='true'>{sash}</doorOrWindow>\n",
        super::sh3d_export::xml_id(&o.id),
        super::sh3d_export::escape(&o.id),
        num(x),
        num(y),
        num(o.sill * 100.0),
        num(angle),
        num(w),
        num(wall_cm),
        num(h)
    ))
}

fn num(x: f32) -> String {
    super::sh3d_export::num(x)
}
