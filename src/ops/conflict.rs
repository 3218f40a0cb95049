//! When an op's exact result collides or leaves the room: what is in the way, the geometric
//! alternatives closest to the request (stop short, slide along the obstacle, shift a turned or
//! scaled object clear, or turn / scale less), how far each falls short, and the per-op conflict
//! report that `editroom edit --report` writes and the app's chat reads (docs/FORMATS.md).

use serde::{Deserialize, Serialize};

use super::{wrap_degrees, EditOp};
use crate::layout;
use crate::scene::collision::{collides, inside_room};
use crate::scene::{Object, Scene};

/// The obstacle name used for the room's walls, floor or ceiling.
pub const WALL: &str = "wall";

/// Ids of the objects `o` collides with (every object but index `skip`), then the doors whose
/// zone it would stand in, then [`WALL`] when it is not inside the room. A door the object
/// `skip` already blocks is not counted against it (a room drawn elsewhere may come that way;
/// the edit is not to blame, and moving the piece out is always allowed).
pub fn obstacles(scene: &Scene, o: &Object, skip: Option<usize>) -> Vec<String> {
    let mut out: Vec<String> = scene
        .objects
        .iter()
        .enumerate()
        .filter(|&(j, other)| Some(j) != skip && collides(o, other))
        .map(|(_, other)| other.id.clone())
        .collect();
    out.extend(doors_in_the_way(scene, o, skip));
    if !inside_room(&scene.room, o) {
        out.push(WALL.to_string());
    }
    out
}

/// The doors whose zone `o` would newly stand in (see [`obstacles`]).
pub fn doors_in_the_way(scene: &Scene, o: &Object, skip: Option<usize>) -> Vec<String> {
    if !scene.room.doors().any(|_| true) {
        return Vec::new();
    }
    let floor = scene.room.floor_polygon();
    let already = |d: &crate::scene::Opening| skip.and_then(|j| scene.objects.get(j)).is_some_and(|s| layout::in_door_zone(&floor, d, s));
    scene.room.doors().filter(|d| layout::in_door_zone(&floor, d, o) && !already(d)).map(|d| d.id.clone()).collect()
}

/// Whether `o` stands inside the room, clear of every object but index `skip` and out of
/// every door's zone.
pub fn is_free(scene: &Scene, o: &Object, skip: Option<usize>) -> bool {
    inside_room(&scene.room, o) && scene.objects.iter().enumerate().all(|(j, other)| Some(j) == skip || !collides(o, other)) && doors_in_the_way(scene, o, skip).is_empty()
}

/// The pieces `after` cuts off that `before` let a person reach, with why ("bed-1: the way
/// between desk-1 and wardrobe-1 is 0.42 m wide"). Empty for a room without a door.
pub fn cut_off(before: &Scene, after: &Scene) -> Vec<String> {
    if after.room.doors().next().is_none() {
        return Vec::new();
    }
    cut_off_from(before, &layout::reachable(before), after)
}

/// [`cut_off`] with `before`'s reachable pieces already known (`layout::reachable`), for
/// judging many candidates of one edit.
pub fn cut_off_from(before: &Scene, was: &[bool], after: &Scene) -> Vec<String> {
    if after.room.doors().next().is_none() {
        return Vec::new();
    }
    let reached_before = |id: &str| before.index_of(id).is_none_or(|i| was[i]);
    let w = layout::Walkways::compute(after);
    (0..after.objects.len())
        .filter(|&i| layout::walkway::on_floor(&after.objects[i]) && reached_before(&after.objects[i].id))
        .filter_map(|i| w.reach(after, i).err().map(|why| layout::unreachable_reason(after, &layout::Unreachable { object: i, why })))
        .collect()
}

/// Whether adding `o` to `scene` leaves reachable every piece that `reached` (from
/// [`layout::reachable`] on `scene`) says a person could reach; an empty `reached` (a room
/// without doors) judges nothing. The one check behind both spot finders' walkway test.
pub fn adding_keeps_reach(scene: &Scene, reached: &[bool], o: &Object) -> bool {
    reached.is_empty() || {
        let mut after = scene.clone();
        after.objects.push(o.clone());
        cut_off_from(scene, reached, &after).is_empty()
    }
}

/// The edited object's box as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoxReport {
    pub id: String,
    pub position: [f32; 3],
    pub size: [f32; 3],
    pub yaw: f32,
}

impl BoxReport {
    pub fn of(o: &Object) -> BoxReport {
        BoxReport { id: o.id.clone(), position: o.position, size: o.size, yaw: o.yaw }
    }
}

/// One candidate the editor tried for an op.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CandidateReport {
    /// Where it came from: `exact`, `model`, `stop-short`, `slide`, `shift`, `turn-less`,
    /// `scale-less`, `relation` (placed on the relation's side), `nearest-free`.
    pub source: String,
    pub accepted: bool,
    /// Why it was not kept (`collides with …`, `outside the room`, `relation not met`, `farther
    /// from the request`), `None` for the kept one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rejected: Option<String>,
    /// Its distance from the request in the op's cost units (see [`cost`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost: Option<f32>,
}

/// What happened to one op (docs/FORMATS.md, "conflict report").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OpReport {
    pub requested: EditOp,
    /// The edited or added object as written (`None` for a remove, or when nothing was written).
    pub achieved: Option<BoxReport>,
    /// What is missing from the request: metres (translate), degrees (rotate), factor (scale);
    /// for add and replace the distance in metres from where the exact placement would stand.
    pub shortfall: f32,
    /// What stood in the way of the exact result (object ids, or `wall`).
    pub obstacles: Vec<String>,
    pub candidates: Vec<CandidateReport>,
    /// The horizontal shift `[dx, dz]` that moved the kept candidate clear, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settled: Option<[f32; 2]>,
    /// An add's or replace's model sample before any fix (its box as the layout model chose it),
    /// and how far (m, on the floor) the written object stands from it: 0 when it was kept. How
    /// much of the placement is the model's own work.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub proposal: Option<Proposal>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moved_from_proposal: Option<f32>,
    /// The result is inside the room and collides with nothing.
    pub feasible: bool,
    /// One line for a person: "stopped 0.32 m short: nightstand-1 is in the way".
    pub message: String,
}

/// A model's proposed box: centre, full extents, yaw (degrees).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Proposal {
    pub position: [f32; 3],
    pub size: [f32; 3],
    pub yaw: f32,
}

impl Proposal {
    pub fn of(o: &Object) -> Proposal {
        Proposal { position: o.position, size: o.size, yaw: o.yaw }
    }
}

/// The file `editroom edit --report` writes: every op's report, and whether all were feasible.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportFile {
    pub format: String,
    pub version: u32,
    pub feasible: bool,
    pub ops: Vec<OpReport>,
}

/// The `format` of a [`ReportFile`].
pub const REPORT_FORMAT: &str = "editroom-edit-report";

impl ReportFile {
    pub fn new(ops: Vec<OpReport>) -> ReportFile {
        ReportFile { format: REPORT_FORMAT.into(), version: 1, feasible: ops.iter().all(|o| o.feasible), ops }
    }
}

/// The exact result of a numeric op (translate, rotate, scale): its target as `ops::apply` leaves it.
pub fn exact_numeric(scene: &Scene, op: &EditOp) -> Option<Object> {
    match op {
        EditOp::Translate { target, .. } | EditOp::Rotate { target, .. } | EditOp::Scale { target, .. } => {
            super::apply(scene, op, None).ok()?.scene.get(target).cloned()
        }
        _ => None,
    }
}

fn xz_shift(a: &Object, b: &Object) -> f32 {
    ((a.position[0] - b.position[0]).powi(2) + (a.position[2] - b.position[2]).powi(2)).sqrt()
}

fn size_change_pct(a: &Object, b: &Object) -> f32 {
    (0..3).map(|k| (a.size[k] / b.size[k].max(1e-6) - 1.0).abs()).fold(0.0, f32::max) * 100.0
}

/// How far `got` is from the exact result `want` of `op` on `source`, in points: a centimetre
/// along the requested move is 1, a centimetre sideways or of any other shift 2 for a translate
/// (stopping short is what a designer expects first) and 1 otherwise, a degree of yaw 2, a
/// percent of size 2.
pub fn cost(op: &EditOp, source: &Object, want: &Object, got: &Object) -> f32 {
    let yaw = wrap_degrees(got.yaw - want.yaw).abs();
    let size = size_change_pct(got, want);
    let shift = match op {
        EditOp::Translate { direction, distance, .. } => {
            let v = direction.vector();
            let (dx, dz) = (got.position[0] - source.position[0], got.position[2] - source.position[2]);
            let along = dx * v[0] + dz * v[1];
            let perp = (dx * v[1] - dz * v[0]).abs();
            (distance - along).abs() * 100.0 + 2.0 * perp * 100.0
        }
        _ => xz_shift(got, want) * 100.0,
    };
    shift + 2.0 * yaw + 2.0 * size
}

/// The shortfall of `got` against `op`, in the op's unit (metres, degrees, factor).
pub fn shortfall(op: &EditOp, source: &Object, got: &Object) -> f32 {
    match op {
        EditOp::Translate { direction, distance, .. } => {
            let v = direction.vector();
            let along = (got.position[0] - source.position[0]) * v[0] + (got.position[2] - source.position[2]) * v[1];
            (distance - along).max(0.0)
        }
        EditOp::Rotate { angle, .. } => (wrap_degrees(angle - wrap_degrees(got.yaw - source.yaw))).abs(),
        EditOp::Scale { factor, .. } => {
            let got_f = got.size[0] / source.size[0].max(1e-6);
            (factor - got_f).abs()
        }
        _ => 0.0,
    }
}

/// Whether `got` does at least a little of `op` on `source` (1 cm, 1°, 1 %): a result that
/// stays where it was is no result.
pub fn does_some_of(op: &EditOp, source: &Object, got: &Object) -> bool {
    let short = shortfall(op, source, got);
    match op {
        EditOp::Translate { distance, .. } => short <= distance - 0.01,
        EditOp::Rotate { angle, .. } => short <= angle.abs() - 1.0,
        EditOp::Scale { factor, .. } => short <= (factor - 1.0).abs() - 0.01,
        _ => true,
    }
}

/// A geometric alternative for a numeric op whose exact result is not free.
#[derive(Debug, Clone)]
pub struct Alternative {
    pub source: &'static str,
    pub object: Object,
    /// Why it is free but no stop a designer would keep ([`unsensible_stop`]); `None` when fine.
    pub rejected: Option<String>,
}

impl Alternative {
    fn new(source: &'static str, object: Object) -> Alternative {
        Alternative { source, object, rejected: None }
    }
}

/// The largest part of a translate that is free: positions from the exact result back toward
/// the source in 1 cm steps, the first free one (never the source itself).
pub fn stop_short(scene: &Scene, i: usize, exact: &Object) -> Option<Object> {
    stops_back(scene, i, exact).next()
}

/// The free positions from the exact result back toward the source, in 1 cm steps.
fn stops_back<'a>(scene: &'a Scene, i: usize, exact: &'a Object) -> impl Iterator<Item = Object> + 'a {
    let src = &scene.objects[i];
    let d = xz_shift(src, exact);
    let steps = (d / 0.01).floor() as usize;
    (1..steps).filter_map(move |k| {
        let t = 1.0 - k as f32 * 0.01 / d;
        let mut o = exact.clone();
        o.position[0] = src.position[0] + (exact.position[0] - src.position[0]) * t;
        o.position[2] = src.position[2] + (exact.position[2] - src.position[2]) * t;
        is_free(scene, &o, Some(i)).then_some(o)
    })
}

/// The stop-short alternative: the farthest free stop a designer would keep (legroom kept, a
/// long move not left against a piece mid-room); else the farthest free one, rejected with why.
pub fn sensible_stop_short(scene: &Scene, i: usize, op: &EditOp, exact: &Object) -> Option<Alternative> {
    let mut first: Option<Alternative> = None;
    for o in stops_back(scene, i, exact) {
        match unsensible_stop(scene, i, op, &o) {
            None => return Some(Alternative::new("stop-short", o)),
            Some(why) if first.is_none() => first = Some(Alternative { source: "stop-short", object: o, rejected: Some(why) }),
            Some(_) => {}
        }
    }
    first
}

/// The free position nearest to `o` within `max_shift` metres (2 cm rings, 16 directions),
/// keeping its size and yaw; `None` when there is none. `skip` is the index of the object it
/// replaces or moves.
pub fn nearest_free(scene: &Scene, o: &Object, skip: Option<usize>, max_shift: f32) -> Option<Object> {
    nearest_accepted(scene, o, skip, max_shift, &|_| true)
}

/// [`nearest_free`] among the positions `accept` also takes (a replacement's: one that cuts
/// nobody off); `accept` is asked only of free positions, nearest first.
pub fn nearest_accepted(scene: &Scene, o: &Object, skip: Option<usize>, max_shift: f32, accept: &dyn Fn(&Object) -> bool) -> Option<Object> {
    if is_free(scene, o, skip) && accept(o) {
        return Some(o.clone());
    }
    const STEP: f32 = 0.02;
    let rings = (max_shift / STEP).floor() as usize;
    (1..=rings).find_map(|k| {
        let r = k as f32 * STEP;
        (0..16).find_map(|d| {
            let a = d as f32 * std::f32::consts::PI / 8.0;
            let mut c = o.clone();
            c.position[0] += r * a.cos();
            c.position[2] += r * a.sin();
            (is_free(scene, &c, skip) && accept(&c)).then_some(c)
        })
    })
}

/// A rotate or scale done partly: the op's angle or factor reduced toward none in 1° / 1 %
/// steps, the first free one.
fn partial(scene: &Scene, i: usize, op: &EditOp) -> Option<Alternative> {
    let src = &scene.objects[i];
    match op {
        EditOp::Rotate { angle, .. } => {
            let n = angle.abs().floor() as usize;
            (1..n).find_map(|k| {
                let a = angle - angle.signum() * k as f32;
                let mut o = src.clone();
                o.yaw = wrap_degrees(src.yaw + a);
                is_free(scene, &o, Some(i)).then_some(Alternative::new("turn-less", o))
            })
        }
        EditOp::Scale { factor, .. } => {
            let n = ((factor - 1.0).abs() / 0.01).floor() as usize;
            (1..n).find_map(|k| {
                let f = factor - (factor - 1.0).signum() * k as f32 * 0.01;
                let o = exact_numeric(scene, &EditOp::Scale { target: src.id.clone(), factor: f })?;
                is_free(scene, &o, Some(i)).then_some(Alternative::new("scale-less", o))
            })
        }
        _ => None,
    }
}

/// The largest shift a conflict resolution may make to keep a rotate's angle or a scale's
/// factor (metres), and a translate's slide along an obstacle.
pub const MAX_CONFLICT_SHIFT: f32 = 0.5;

/// The geometric alternatives to a numeric op's exact result on object `i`: stop short and
/// slide for a translate; shift clear and do less for a rotate or scale.
pub fn alternatives(scene: &Scene, i: usize, op: &EditOp, exact: &Object) -> Vec<Alternative> {
    let mut out = Vec::new();
    if matches!(op, EditOp::Translate { .. }) {
        out.extend(sensible_stop_short(scene, i, op, exact));
        if let Some(o) = nearest_free(scene, exact, Some(i), MAX_CONFLICT_SHIFT) {
            let rejected = unsensible_stop(scene, i, op, &o);
            out.push(Alternative { source: "slide", object: o, rejected });
        }
    } else {
        if let Some(o) = nearest_free(scene, exact, Some(i), MAX_CONFLICT_SHIFT) {
            out.push(Alternative::new("shift", o));
        }
        out.extend(partial(scene, i, op));
    }
    out
}

/// The least legroom (m) a stop may leave between a seat's front and a table in front of it:
/// a sofa pushed flush against the coffee table is no place to sit.
pub const MIN_LEGROOM: f32 = 0.3;

/// A translate at least this long (m) is going somewhere (a wall, a far spot): stopped short,
/// it must not end mid-room up against a piece it ran into.
pub const LONG_MOVE: f32 = 1.0;

/// The clearance (m) a long move's stop keeps from what it approaches mid-room (a walkway's
/// width, roughly); and the gap to a wall under which a piece stands against it.
pub const CLEAR_GAP: f32 = 0.3;
const AGAINST_WALL: f32 = 0.05;

/// The convex outline `poly` (in a seat's local frame) cut to the strip `|x| <= half`.
fn clip_to_strip(poly: &[[f32; 2]], half: f32) -> Vec<[f32; 2]> {
    let clip = |pts: Vec<[f32; 2]>, sign: f32| -> Vec<[f32; 2]> {
        let inside = |p: [f32; 2]| sign * p[0] <= half;
        let mut out = Vec::new();
        for k in 0..pts.len() {
            let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
            if inside(a) {
                out.push(a);
            }
            if inside(a) != inside(b) {
                let t = (sign * half - a[0]) / (b[0] - a[0]);
                out.push([sign * half, a[1] + t * (b[1] - a[1])]);
            }
        }
        out
    };
    clip(clip(poly.to_vec(), 1.0), -1.0)
}

/// The legroom between `seat`'s front (its local +z side) and `table` when the table stands
/// before it (within its width, at most a metre ahead): the gap in metres, 0 when they touch.
pub fn legroom(seat: &Object, table: &Object) -> Option<f32> {
    let local: Vec<[f32; 2]> = table.footprint().iter().map(|&p| seat.world_to_local_xz(p)).collect();
    let ahead = clip_to_strip(&local, seat.size[0] / 2.0);
    let front = seat.size[2] / 2.0;
    let (near, far) = ahead.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(n, f), p| (n.min(p[1]), f.max(p[1])));
    (!ahead.is_empty() && far > front - 1e-4 && near < front + 1.0).then(|| (near - front).max(0.0))
}

/// Every seat–table pair with object `i` in it (a seat: the tables before it; a table: the
/// seats facing it), as (the other's id, legroom).
fn legrooms(scene: &Scene, i: usize) -> Vec<(String, f32)> {
    let o = &scene.objects[i];
    let pair = |other: &Object| match (o.category.is_seat(), o.category.is_table()) {
        (true, _) if other.category.is_table() => legroom(o, other),
        (_, true) if other.category.is_seat() => legroom(other, o),
        _ => None,
    };
    scene.objects.iter().enumerate().filter(|&(j, _)| j != i).filter_map(|(_, other)| pair(other).map(|g| (other.id.clone(), g))).collect()
}

/// Legroom that moving object `i` to `got` takes away: the first pair left under
/// [`MIN_LEGROOM`] with less than it had, as "would leave 0.02 m legroom to coffee_table-1".
pub fn legroom_lost(scene: &Scene, i: usize, got: &Object) -> Option<String> {
    let before = legrooms(scene, i);
    let mut after = scene.clone();
    after.objects[i] = got.clone();
    legrooms(&after, i).into_iter().find_map(|(id, gap)| {
        let had = before.iter().find(|(b, _)| *b == id).map_or(f32::INFINITY, |(_, g)| *g);
        (gap < MIN_LEGROOM && gap < had - 0.005).then(|| format!("would leave {gap:.2} m legroom to {id}"))
    })
}

/// The gap between `o`'s footprint and the room's walls.
fn wall_gap(scene: &Scene, o: &Object) -> f32 {
    let poly = scene.room.floor_polygon();
    let fp = o.footprint();
    (0..poly.len()).map(|k| crate::scene::collision::polygon_distance(&fp, &[poly[k], poly[(k + 1) % poly.len()]])).fold(f32::INFINITY, f32::min)
}

/// For a long move stopped at `got` away from every wall: the piece it came up to within
/// [`CLEAR_GAP`] (closer than it was), as "would end mid-room touching tv_stand-1".
pub fn stuck_mid_room(scene: &Scene, i: usize, got: &Object) -> Option<String> {
    let src = &scene.objects[i];
    if wall_gap(scene, got) < AGAINST_WALL {
        return None;
    }
    let gap = |a: &Object, b: &Object| crate::scene::collision::polygon_distance(&a.footprint(), &b.footprint());
    scene.objects.iter().enumerate().filter(|&(j, o)| j != i && crate::scene::collision::heights_overlap(got, o)).find_map(|(_, o)| {
        let (now, was) = (gap(got, o), gap(src, o));
        (now < CLEAR_GAP && now < was - 0.005).then(|| match now < 0.02 {
            true => format!("would end mid-room touching {}", o.id),
            false => format!("would end mid-room {now:.2} m from {}", o.id),
        })
    })
}

/// Why `got`, a translate of object `i` done partly (stopped short, slid), is not a stop a
/// designer would keep: legroom taken away, or a long move left mid-room against a piece.
/// `None` for anything else (rotations, scales, and what was asked are never second-guessed).
pub fn unsensible_stop(scene: &Scene, i: usize, op: &EditOp, got: &Object) -> Option<String> {
    let EditOp::Translate { distance, .. } = op else { return None };
    let src = &scene.objects[i];
    if shortfall(op, src, got) < 0.005 && xz_shift(src, got) <= distance + 0.005 {
        return None;
    }
    legroom_lost(scene, i, got).or_else(|| (*distance >= LONG_MOVE).then(|| stuck_mid_room(scene, i, got)).flatten())
}

/// Why a candidate for object `i` (or a new object, `skip = None`) is not free, for the report.
pub fn rejection(scene: &Scene, o: &Object, skip: Option<usize>) -> Option<String> {
    describe(scene, obstacles(scene, o, skip))
}

/// [`rejection`] for collisions and the walls only (the caller judges the doors).
pub fn collision_rejection(scene: &Scene, o: &Object, skip: Option<usize>) -> Option<String> {
    describe(scene, obstacles(scene, o, skip).into_iter().filter(|id| scene.room.opening(id).is_none()).collect())
}

fn describe(scene: &Scene, obs: Vec<String>) -> Option<String> {
    if obs.is_empty() {
        return None;
    }
    let (walls, objects): (Vec<&String>, Vec<&String>) = obs.iter().partition(|s| s.as_str() == WALL);
    let (doors, objects): (Vec<&String>, Vec<&String>) = objects.into_iter().partition(|s| scene.room.opening(s).is_some());
    let mut parts = Vec::new();
    if !objects.is_empty() {
        parts.push(format!("collides with {}", objects.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")));
    }
    if !doors.is_empty() {
        parts.push(format!("blocks {}", doors.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")));
    }
    if !walls.is_empty() {
        parts.push("outside the room".to_string());
    }
    Some(parts.join("; "))
}

/// The person's line for a numeric op's kept result.
pub fn numeric_message(op: &EditOp, source: &Object, exact: &Object, got: &Object, obstacles: &[String], kept: &str) -> String {
    let who = if obstacles.is_empty() { String::new() } else { format!(": {} in the way", obstacles.join(", ")) };
    let moved = xz_shift(got, source);
    match (op, kept) {
        (EditOp::Translate { direction, distance, .. }, "exact") => format!("{} moved {distance:.2} m {}", source.id, direction.name()),
        (EditOp::Rotate { angle, .. }, "exact") => format!("{} turned {angle:.0}°", source.id),
        (EditOp::Scale { factor, .. }, "exact") => format!("{} scaled ×{factor:.2}", source.id),
        (_, "exact") => format!("{} done as asked", source.id),
        (EditOp::Translate { .. }, "stop-short") => format!("stopped {:.2} m short{who}", shortfall(op, source, got)),
        (EditOp::Translate { .. }, _) => {
            format!("moved {:.2} m instead (slid along the obstacle, {:.2} m short){who}", moved, shortfall(op, source, got))
        }
        (EditOp::Rotate { .. }, "turn-less") => format!("turned {:.0}° short{who}", shortfall(op, source, got)),
        (EditOp::Scale { .. }, "scale-less") => format!("scaled by {:.2} instead{who}", got.size[0] / source.size[0].max(1e-6)),
        _ => format!("shifted {:.2} m to make room{who}", xz_shift(got, exact)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ops::Direction;
    use crate::scene::{Category, Room, RoomType};

    fn ob(id: &str, x: f32, z: f32, size: [f32; 3], yaw: f32) -> Object {
        Object { id: id.into(), category: Category::Cabinet, description: String::new(), asset: None, position: [x, size[1] / 2.0, z], size, yaw }
    }

    fn room() -> Scene {
        let mut s = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0));
        s.objects.push(ob("a", 0.0, 0.0, [1.0, 1.0, 1.0], 0.0));
        s.objects.push(ob("b", -1.3, 0.0, [0.4, 1.0, 0.4], 0.0));
        s
    }

    #[test]
    fn a_blocked_move_stops_short_and_names_the_obstacle() {
        let s = room();
        let op = EditOp::Translate { target: "a".into(), direction: Direction::Left, distance: 0.8 };
        let exact = exact_numeric(&s, &op).unwrap();
        assert_eq!(obstacles(&s, &exact, Some(0)), vec!["b".to_string()]);
        let alts = alternatives(&s, 0, &op, &exact);
        let stop = alts.iter().find(|a| a.source == "stop-short").unwrap();
        // b's right side is at −1.1, a is 1.0 wide: a's centre can reach −0.6 at most.
        assert!(stop.object.position[0] >= -0.6 - 1e-4 && stop.object.position[0] <= -0.58, "{:?}", stop.object.position);
        assert!(is_free(&s, &stop.object, Some(0)));
        let short = shortfall(&op, &s.objects[0], &stop.object);
        assert!((short - 0.2).abs() < 0.021, "{short}");
        assert!(does_some_of(&op, &s.objects[0], &stop.object) && !does_some_of(&op, &s.objects[0], &s.objects[0]));
        // Stopping short costs less than sliding sideways past the obstacle.
        let slide = alts.iter().find(|a| a.source == "slide").unwrap();
        assert!(cost(&op, &s.objects[0], &exact, &stop.object) <= cost(&op, &s.objects[0], &exact, &slide.object));
        assert!(numeric_message(&op, &s.objects[0], &exact, &stop.object, &["b".into()], "stop-short").contains("short: b in the way"));
    }

    #[test]
    fn a_turn_against_the_wall_is_shifted_clear_or_done_partly() {
        let mut s = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0));
        // 5 cm from the left wall; turned a quarter, its 1.4 m width pokes 0.35 m out.
        s.objects.push(ob("w", -1.65, 0.0, [1.4, 2.0, 0.6], 90.0));
        let op = EditOp::Rotate { target: "w".into(), angle: 90.0 };
        let exact = exact_numeric(&s, &op).unwrap();
        assert_eq!(obstacles(&s, &exact, Some(0)), vec![WALL.to_string()]);
        let alts = alternatives(&s, 0, &op, &exact);
        let shift = alts.iter().find(|a| a.source == "shift").unwrap();
        assert!(is_free(&s, &shift.object, Some(0)));
        assert_eq!(shift.object.yaw, exact.yaw);
        assert!(xz_shift(&shift.object, &exact) <= MAX_CONFLICT_SHIFT);
        let less = alts.iter().find(|a| a.source == "turn-less").unwrap();
        let short = shortfall(&op, &s.objects[0], &less.object);
        assert!(is_free(&s, &less.object, Some(0)) && short > 80.0 && short < 89.5, "{short}");
    }

    #[test]
    fn a_scale_into_a_neighbour_scales_less() {
        let mut s = room();
        s.objects[1].position[0] = -0.75;
        let op = EditOp::Scale { target: "a".into(), factor: 1.5 };
        let exact = exact_numeric(&s, &op).unwrap();
        assert!(!is_free(&s, &exact, Some(0)));
        let less = partial(&s, 0, &op).unwrap();
        let f = less.object.size[0] / s.objects[0].size[0];
        assert!(f > 1.0 && f < 1.5 && is_free(&s, &less.object, Some(0)), "{f}");
        assert_eq!(less.object.bottom(), 0.0);
    }

    fn piece(id: &str, category: Category, x: f32, z: f32, size: [f32; 3], yaw: f32) -> Object {
        Object { category, ..ob(id, x, z, size, yaw) }
    }

    /// A sofa 0.45 m behind a coffee table, pushed half a metre toward it.
    fn sofa_and_table(gap: f32) -> (Scene, EditOp) {
        let mut s = Scene::new(Room::rectangle(RoomType::LivingRoom, 4.0, 2.8, 4.0));
        s.objects.push(piece("sofa-1", Category::Sofa, 0.0, -1.0, [2.0, 0.8, 0.9], 0.0));
        // The sofa's front is at z = −0.55; the table's back edge at z = −0.55 + gap.
        s.objects.push(piece("coffee_table-1", Category::CoffeeTable, 0.0, -0.55 + gap + 0.3, [1.2, 0.45, 0.6], 0.0));
        (s, EditOp::Translate { target: "sofa-1".into(), direction: Direction::Front, distance: 0.5 })
    }

    #[test]
    fn legroom_is_measured_before_a_seat_only() {
        let (s, _) = sofa_and_table(0.45);
        assert!((legroom(&s.objects[0], &s.objects[1]).unwrap() - 0.45).abs() < 1e-4);
        // Turned away from the table, the sofa has nothing before it.
        let turned = Object { yaw: 180.0, ..s.objects[0].clone() };
        assert_eq!(legroom(&turned, &s.objects[1]), None);
    }

    #[test]
    fn a_stop_short_keeps_legroom_or_says_it_cannot() {
        let (s, op) = sofa_and_table(0.45);
        let exact = exact_numeric(&s, &op).unwrap();
        assert_eq!(obstacles(&s, &exact, Some(0)), vec!["coffee_table-1".to_string()]);
        // The first free stop is flush against the table: no place to sit.
        let flush = stop_short(&s, 0, &exact).unwrap();
        assert_eq!(unsensible_stop(&s, 0, &op, &flush).as_deref(), Some("would leave 0.00 m legroom to coffee_table-1"));
        let alts = alternatives(&s, 0, &op, &exact);
        let stop = alts.iter().find(|a| a.source == "stop-short").unwrap();
        assert_eq!(stop.rejected, None);
        let kept = legroom(&stop.object, &s.objects[1]).unwrap();
        assert!((MIN_LEGROOM..MIN_LEGROOM + 0.011).contains(&kept), "{kept}");
        assert!((shortfall(&op, &s.objects[0], &stop.object) - 0.35).abs() < 0.011);
        // With 0.25 m to start with, every step forward takes legroom away: all refused, with why.
        let (s, op) = sofa_and_table(0.25);
        let exact = exact_numeric(&s, &op).unwrap();
        let alts = alternatives(&s, 0, &op, &exact);
        assert!(!alts.is_empty());
        for a in &alts {
            assert!(a.rejected.as_deref().is_some_and(|r| r.contains("legroom to coffee_table-1")), "{}: {:?}", a.source, a.rejected);
        }
        // What was asked is never second-guessed.
        let (s, _) = sofa_and_table(0.45);
        let asked = EditOp::Translate { target: "sofa-1".into(), direction: Direction::Front, distance: 0.3 };
        assert_eq!(unsensible_stop(&s, 0, &asked, &exact_numeric(&s, &asked).unwrap()), None);
    }

    #[test]
    fn a_long_move_does_not_stop_mid_room_against_a_piece() {
        let mut s = Scene::new(Room::rectangle(RoomType::LivingRoom, 6.0, 2.8, 6.0));
        s.objects.push(piece("tv_stand-1", Category::TvStand, 0.0, 2.0, [1.5, 0.5, 0.4], 180.0));
        s.objects.push(piece("coffee_table-1", Category::CoffeeTable, 0.0, 0.0, [1.2, 0.45, 0.6], 0.0));
        let op = EditOp::Translate { target: "tv_stand-1".into(), direction: Direction::Back, distance: 2.0 };
        let exact = exact_numeric(&s, &op).unwrap();
        let touching = stop_short(&s, 0, &exact).unwrap();
        assert!(unsensible_stop(&s, 0, &op, &touching).unwrap().contains("mid-room touching coffee_table-1"));
        let stop = sensible_stop_short(&s, 0, &op, &exact).unwrap();
        assert_eq!(stop.rejected, None);
        // The table's far edge is at z = 0.3; the stand's near edge stops 0.3 m from it.
        assert!((stop.object.position[2] - 0.8).abs() < 0.011, "{:?}", stop.object.position);
        // A short move may stop right against it.
        s.objects[1].position[2] = 0.9;
        let short = EditOp::Translate { target: "tv_stand-1".into(), direction: Direction::Back, distance: 0.9 };
        let exact = exact_numeric(&s, &short).unwrap();
        let flush = sensible_stop_short(&s, 0, &short, &exact).unwrap();
        assert_eq!(flush.rejected, None);
        assert!((flush.object.position[2] - 1.4).abs() < 0.011, "{:?}", flush.object.position);
    }
}
