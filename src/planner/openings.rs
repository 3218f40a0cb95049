//! Doors and windows as places (docs/FORMATS.md, "Openings"): what "under the window", "in
//! front of the window", "next to the door", "on either side of the window" and "against the
//! wall with the window" mean around one opening, in the room frame the scene graph's
//! relations use (docs/FORMATS.md, "Relations": left −x, right +x, in front +z, behind −z).
//!
//! An opening is a span on a wall with a unit vector `along` the wall and a unit normal
//! `inward` into the room ([`WallSpan`]). Every phrase comes down to one of two places: into
//! the room from the span ([`Side::Into`]) or beside it along the wall ([`Side::Along`]).
//! Nothing is ever placed on the far side of the wall, above an opening, or (for a door)
//! under it; those phrases are errors that say what to write.

use super::PlanError;
use super::lexicon::{self, RelKind};
use crate::ops::Direction;
use crate::scene::graph::Relation;
use crate::scene::openings::WallSpan;
use crate::scene::{Category, Object, Opening, Scene};

/// Pieces whose footprint comes nearer than this to a wall (m) take up that wall's length
/// beside an opening.
const WALL_BAND: f32 = 0.6;
/// The free gap a move leaves between the moved piece and the opening (or a door's zone), m.
const GAP: f32 = 0.05;

/// Where a phrase puts something relative to an opening.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Side {
    /// Into the room from the opening ("under the window", "in front of the window").
    Into,
    /// Beside it along its wall: +1 toward the wall's end point (`along`), −1 toward its start.
    Along(f32),
}

/// The room direction nearest to the `[x, z]` vector `v`.
pub fn direction_of(v: [f32; 2]) -> Direction {
    if v[0].abs() >= v[1].abs() {
        if v[0] < 0.0 { Direction::Left } else { Direction::Right }
    } else if v[1] < 0.0 {
        Direction::Back
    } else {
        Direction::Front
    }
}

/// The relation "subject REL reference" for a subject in room direction `d` from it.
pub fn relation_toward(d: Direction, closely: bool) -> Relation {
    match (d, closely) {
        (Direction::Left, false) => Relation::LeftOf,
        (Direction::Left, true) => Relation::CloselyLeftOf,
        (Direction::Right, false) => Relation::RightOf,
        (Direction::Right, true) => Relation::CloselyRightOf,
        (Direction::Front, false) => Relation::InFrontOf,
        (Direction::Front, true) => Relation::CloselyInFrontOf,
        (Direction::Back, false) => Relation::Behind,
        (Direction::Back, true) => Relation::CloselyBehind,
    }
}

/// The opening's span, or an error naming it when its wall is not an edge of the floor (the
/// scene validator refuses such files, so only a hand-built scene gets here).
pub fn span(scene: &Scene, o: &Opening) -> Result<WallSpan, PlanError> {
    o.span(&scene.room.floor_polygon())
        .ok_or_else(|| PlanError::Invalid(format!("{}: wall {} is not an edge of the floor", o.id, o.wall)))
}

/// The unit vector of `side` in the room frame.
pub fn vector(span: &WallSpan, side: Side) -> [f32; 2] {
    match side {
        Side::Into => span.inward,
        Side::Along(s) => [span.along[0] * s, span.along[1] * s],
    }
}

/// The relation an add "… `side` of the opening" gets: the room direction of that side.
pub fn relation(span: &WallSpan, side: Side, closely: bool) -> Relation {
    relation_toward(direction_of(vector(span, side)), closely)
}

/// The room wall the opening is in, as the planner's walls are named (left, right, front,
/// back): the direction opposite its inward normal.
pub fn wall_direction(span: &WallSpan) -> Direction {
    direction_of([-span.inward[0], -span.inward[1]])
}

fn dot(a: [f32; 2], b: [f32; 2]) -> f32 {
    a[0] * b[0] + a[1] * b[1]
}

/// Free wall beside the opening on side `sign` (+1 along, −1 against `along`): from the end of
/// its span to the wall's corner, or to the first piece standing against that wall or the
/// next opening in it, whichever is nearer.
pub fn free_wall(scene: &Scene, o: &Opening, span: &WallSpan, sign: f32) -> f32 {
    let floor = scene.room.floor_polygon();
    let n = floor.len();
    if o.wall >= n {
        return 0.0;
    }
    let (a, b) = (floor[o.wall], floor[(o.wall + 1) % n]);
    let len = (b[0] - a[0]).hypot(b[1] - a[1]);
    let (s0, s1) = (o.offset - o.width / 2.0, o.offset + o.width / 2.0);
    let mut free = if sign > 0.0 { len - s1 } else { s0 };
    let coords = |p: [f32; 2]| {
        let d = [p[0] - a[0], p[1] - a[1]];
        (dot(d, span.along), dot(d, span.inward))
    };
    let mut block = |lo: f32, hi: f32| {
        if sign > 0.0 && hi > s1 {
            free = free.min((lo - s1).max(0.0));
        } else if sign < 0.0 && lo < s0 {
            free = free.min((s0 - hi).max(0.0));
        }
    };
    for obj in scene.objects.iter().filter(|x| !x.category.is_lamp()) {
        let pts = obj.footprint().map(coords);
        let t_min = pts.iter().map(|p| p.1).fold(f32::INFINITY, f32::min);
        let t_max = pts.iter().map(|p| p.1).fold(f32::NEG_INFINITY, f32::max);
        if t_min >= WALL_BAND || t_max <= 0.0 {
            continue;
        }
        let lo = pts.iter().map(|p| p.0).fold(f32::INFINITY, f32::min);
        let hi = pts.iter().map(|p| p.0).fold(f32::NEG_INFINITY, f32::max);
        block(lo, hi);
    }
    for other in scene.room.openings.iter().filter(|x| x.id != o.id && x.wall == o.wall) {
        block(other.offset - other.width / 2.0, other.offset + other.width / 2.0);
    }
    free.max(0.0)
}

/// The two sides along the wall, the one with more free wall first (a tie: `along` first).
pub fn beside_order(scene: &Scene, o: &Opening, span: &WallSpan) -> [f32; 2] {
    let (plus, minus) = (free_wall(scene, o, span, 1.0), free_wall(scene, o, span, -1.0));
    if minus > plus + 0.01 { [-1.0, 1.0] } else { [1.0, -1.0] }
}

/// The side of `o` a relation phrase (`kind`, typed as `said`) names. `near` is where the piece
/// being moved stands (a move keeps it on the side it is on); for an add it is `None` and
/// "next to" takes the side with more free wall.
pub fn side_of(
    scene: &Scene,
    o: &Opening,
    span: &WallSpan,
    kind: RelKind,
    said: &str,
    near: Option<[f32; 2]>,
) -> Result<Side, PlanError> {
    let what = o.kind.name();
    Ok(match kind {
        RelKind::Below if o.is_door() => {
            return Err(PlanError::NotUnderstood(format!(
                "“{said}”: nothing stands under a door; say “in front of the door” or “next to the door”"
            )));
        }
        RelKind::Front | RelKind::Head | RelKind::Below | RelKind::Facing => Side::Into,
        RelKind::Side | RelKind::Nearest => {
            let order = beside_order(scene, o, span);
            match near {
                Some(p) => {
                    let c = span.centre();
                    let s = dot([p[0] - c[0], p[1] - c[1]], span.along);
                    if s.abs() < 0.05 { Side::Along(order[0]) } else { Side::Along(s.signum()) }
                }
                None => Side::Along(order[0]),
            }
        }
        RelKind::Above => {
            return Err(PlanError::NotUnderstood(format!(
                "“{said}”: a {what} is in the wall, so nothing stands above it; say “under”, “in front of” \
                 or “next to” the {what}"
            )));
        }
        RelKind::Left | RelKind::Right | RelKind::Behind => {
            let d = match kind {
                RelKind::Left => Direction::Left,
                RelKind::Right => Direction::Right,
                _ => Direction::Back,
            };
            let v = d.vector();
            let (into, along) = (dot(v, span.inward), dot(v, span.along));
            if into < -0.5 {
                return Err(PlanError::NotUnderstood(format!(
                    "“{said}”: that side of {} is outside the room (it is in the {} wall); say “in front of” \
                     or “next to” the {what}",
                    o.id,
                    wall_direction(span).name()
                )));
            }
            if into >= along.abs() { Side::Into } else { Side::Along(along.signum()) }
        }
        RelKind::BothSides | RelKind::Between => {
            return Err(PlanError::NotUnderstood(format!("“{said}” names more than one place")));
        }
    })
}

/// The relations an add of `count` new `category` pieces "`kind` the opening" gets, and a
/// note saying how the phrase was read. Explicit left/right/behind keep "closely" as said;
/// "under", "in front of" a window and "next to" are always close ("closely …": centres
/// under 1 m apart), while "in front of" a door and "facing" a window reach past the door's
/// zone or across the room.
pub fn add_relations(
    scene: &Scene,
    o: &Opening,
    kind: RelKind,
    closely: bool,
    count: usize,
    said: &str,
) -> Result<(Vec<Relation>, String), PlanError> {
    let span = span(scene, o)?;
    let (rels, how): (Vec<Relation>, String) = match kind {
        RelKind::BothSides => {
            let order = beside_order(scene, o, &span);
            let rels = (0..count.max(2)).map(|k| relation(&span, Side::Along(order[k % 2]), true)).collect();
            (rels, "along its wall, one on each side".into())
        }
        RelKind::Side | RelKind::Nearest => {
            let order = beside_order(scene, o, &span);
            let rels = (0..count).map(|k| relation(&span, Side::Along(order[k % 2]), true)).collect();
            (rels, "along its wall, on the side with more free wall".into())
        }
        kind => {
            let side = side_of(scene, o, &span, kind, said, None)?;
            let close = match (kind, side) {
                (RelKind::Facing, _) => closely,
                (RelKind::Front, Side::Into) if o.is_door() => closely,
                (RelKind::Front | RelKind::Below, Side::Into) => true,
                _ => closely,
            };
            let how = match side {
                Side::Into if o.is_door() && !close => {
                    "into the room, past the door's zone, which stays free".to_string()
                }
                Side::Into => "the side facing into the room".to_string(),
                Side::Along(_) => "along its wall".to_string(),
            };
            (vec![relation(&span, side, close); count], how)
        }
    };
    let note = format!("“{said}”: {} {}, {how}", rels.first().map(|r| r.name()).unwrap_or("next to"), o.id);
    Ok((rels, note))
}

/// What an add "against the wall with the window" becomes: under the window for a piece lower
/// than its sill, else beside it along the wall (a tall piece would cover it); beside a door
/// (in front of it is its zone).
pub fn against_wall_of(scene: &Scene, o: &Opening, category: Category) -> Result<(Relation, String), PlanError> {
    let span = span(scene, o)?;
    let low = !o.is_door() && lexicon::typical_size(category)[1] <= o.sill;
    let side = if low { Side::Into } else { Side::Along(beside_order(scene, o, &span)[0]) };
    let rel = relation(&span, side, true);
    let how = if low {
        format!("{rel} {}, under it", o.id)
    } else if o.is_door() {
        format!("{rel} {}, beside it so the door stays free", o.id)
    } else {
        format!("{rel} {}, beside it so the window stays clear", o.id)
    };
    Ok((rel, format!("against the wall with {}: {how}", o.id)))
}

/// How far `obj`'s footprint reaches from its centre along the unit vector `v`.
fn reach(obj: &Object, v: [f32; 2]) -> f32 {
    let c = [obj.position[0], obj.position[2]];
    obj.footprint().iter().map(|p| dot([p[0] - c[0], p[1] - c[1]], v)).fold(0.0, f32::max)
}

/// `side`, or the other side along the wall when `obj` does not fit in the free wall of `side`
/// and does in the other's.
pub fn fitting_side(scene: &Scene, o: &Opening, span: &WallSpan, side: Side, obj: &Object) -> Side {
    let Side::Along(s) = side else { return side };
    let need = reach(obj, span.along) + reach(obj, [-span.along[0], -span.along[1]]) + GAP;
    if free_wall(scene, o, span, s) < need && free_wall(scene, o, span, -s) >= need { Side::Along(-s) } else { side }
}

/// How deep the floor in front of `o` is kept free (m): a door's zone, else nothing.
fn kept_free(scene: &Scene, o: &Opening) -> f32 {
    match o.door_zone(&scene.room.floor_polygon()) {
        Some(z) => (z[2][0] - z[1][0]).hypot(z[2][1] - z[1][1]),
        None => 0.0,
    }
}

/// Where a move puts `obj`'s centre `side` of `o`: centred in front of the span (past a
/// door's zone), or beside it against the wall.
pub fn spot(scene: &Scene, o: &Opening, span: &WallSpan, side: Side, obj: &Object) -> [f32; 2] {
    let c = span.centre();
    let back = [-span.inward[0], -span.inward[1]];
    match side {
        Side::Into => {
            let d = kept_free(scene, o) + GAP + reach(obj, back);
            [c[0] + span.inward[0] * d, c[1] + span.inward[1] * d]
        }
        Side::Along(s) => {
            let v = [span.along[0] * s, span.along[1] * s];
            let toward = [-v[0], -v[1]];
            let d = o.width / 2.0 + GAP + reach(obj, toward);
            let t = reach(obj, back) + 0.01;
            [c[0] + v[0] * d + span.inward[0] * t, c[1] + v[1] * d + span.inward[1] * t]
        }
    }
}

/// The box a move toward `o` stops before: a door's zone (kept free), else its stand-in box.
pub fn obstacle(scene: &Scene, o: &Opening) -> Option<Object> {
    let mut b = scene.room.reference_box(&o.id)?;
    let depth = kept_free(scene, o);
    if depth > 0.0 {
        let span = o.span(&scene.room.floor_polygon())?;
        let c = span.centre();
        b.position[0] = c[0] + span.inward[0] * depth / 2.0;
        b.position[2] = c[1] + span.inward[1] * depth / 2.0;
        b.size[2] = depth;
    }
    Some(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{OpeningKind, Room, RoomType};

    /// The 4 × 3.6 m bedroom of tests/planner_cli.rs: a door in the left wall (wall 3, centre z
    /// = 1.0), a window in the back wall (wall 0, centre x = 0), a wardrobe in the back-left
    /// corner.
    fn room() -> Scene {
        let mut s = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.6, 3.6));
        let op = |id: &str, kind, wall, offset, width, sill| Opening {
            id: String::from(id),
            kind,
            wall,
            offset,
            width,
            height: 1.2,
            sill,
            swing: None,
            hinge: None,
        };
        s.room.openings = vec![
            op("door-1", OpeningKind::Door, 3, 0.8, 0.9, 0.0),
            op("window-1", OpeningKind::Window, 0, 2.0, 1.2, 0.9),
        ];
        s.objects.push(Object {
            id: "wardrobe-1".into(),
            category: Category::Wardrobe,
            description: String::new(),
            asset: None,
            position: [-1.3, 1.0, -1.5],
            size: [1.0, 2.0, 0.6],
            yaw: 0.0,
        });
        s
    }

    #[test]
    fn into_the_room_is_the_inward_normal_in_room_terms() {
        let s = room();
        let (door, window) = (&s.room.openings[0], &s.room.openings[1]);
        let (ds, ws) = (span(&s, door).unwrap(), span(&s, window).unwrap());
        assert_eq!(relation(&ws, Side::Into, true), Relation::CloselyInFrontOf);
        assert_eq!(relation(&ds, Side::Into, true), Relation::CloselyRightOf);
        assert_eq!((wall_direction(&ws), wall_direction(&ds)), (Direction::Back, Direction::Left));
        let (rels, note) = add_relations(&s, window, RelKind::Below, false, 1, "under the window").unwrap();
        assert_eq!(rels, [Relation::CloselyInFrontOf]);
        assert!(note.contains("closely in front of window-1"), "{note}");
        // Behind the window, left of the door: the far side of the wall.
        assert!(side_of(&s, window, &ws, RelKind::Behind, "behind the window", None).is_err());
        assert!(side_of(&s, door, &ds, RelKind::Left, "left of the door", None).is_err());
        assert!(side_of(&s, door, &ds, RelKind::Below, "under the door", None).is_err());
        assert!(side_of(&s, window, &ws, RelKind::Above, "above the window", None).is_err());
        assert_eq!(side_of(&s, window, &ws, RelKind::Left, "left of the window", None).unwrap(), Side::Along(-1.0));
    }

    #[test]
    fn beside_takes_the_side_with_more_free_wall() {
        let s = room();
        let (door, window) = (&s.room.openings[0], &s.room.openings[1]);
        let ds = span(&s, door).unwrap();
        // The door's wall runs from the front (z 1.8) to the back (z −1.8); the door spans z 1.25
        // to 0.35 along it; the wardrobe's side stops the free wall at z −1.2.
        assert!((free_wall(&s, door, &ds, 1.0) - 1.75).abs() < 1e-4, "{}", free_wall(&s, door, &ds, 1.0));
        assert!((free_wall(&s, door, &ds, -1.0) - 0.35).abs() < 1e-4);
        let (rels, _) = add_relations(&s, door, RelKind::Side, false, 2, "next to the door").unwrap();
        assert_eq!(rels, [Relation::CloselyBehind, Relation::CloselyInFrontOf]);
        // The window's left is taken by the wardrobe up to x −0.8; its right is free to x = 2.
        let ws = span(&s, window).unwrap();
        assert!((free_wall(&s, window, &ws, -1.0) - 0.2).abs() < 1e-4);
        assert_eq!(beside_order(&s, window, &ws), [1.0, -1.0]);
        // A wardrobe against the window's wall goes beside it; a low cabinet under it.
        assert_eq!(against_wall_of(&s, window, Category::Wardrobe).unwrap().0, Relation::CloselyRightOf);
        assert_eq!(against_wall_of(&s, window, Category::Nightstand).unwrap().0, Relation::CloselyInFrontOf);
        assert_eq!(against_wall_of(&s, door, Category::Cabinet).unwrap().0, Relation::CloselyBehind);
    }

    #[test]
    fn a_move_in_front_of_a_door_stops_past_its_zone() {
        let s = room();
        let door = &s.room.openings[0];
        let ds = span(&s, door).unwrap();
        let chair = Object {
            id: "chair-1".into(),
            category: Category::Chair,
            description: String::new(),
            asset: None,
            position: [1.0, 0.45, 0.0],
            size: [0.5, 0.9, 0.5],
            yaw: 0.0,
        };
        let p = spot(&s, door, &ds, Side::Into, &chair);
        assert!((p[0] - (-2.0 + 0.9 + GAP + 0.25)).abs() < 1e-4 && (p[1] - 1.0).abs() < 1e-4, "{p:?}");
        // The chair does not fit in the 0.35 m of wall on the door's front side; the back has room.
        assert_eq!(fitting_side(&s, door, &ds, Side::Along(-1.0), &chair), Side::Along(1.0));
        assert_eq!(fitting_side(&s, door, &ds, Side::Along(1.0), &chair), Side::Along(1.0));
        let p = spot(&s, door, &ds, Side::Along(1.0), &chair);
        assert!((p[0] - (-2.0 + 0.26)).abs() < 1e-4 && (p[1] - (1.0 - 0.45 - GAP - 0.25)).abs() < 1e-4, "{p:?}");
        let zone = obstacle(&s, door).unwrap();
        assert!((zone.position[0] - (-1.55)).abs() < 1e-4 && (zone.size[2] - 0.9).abs() < 1e-4, "{zone:?}");
    }
}
