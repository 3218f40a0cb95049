use super::*;
use crate::scene::{Category, Object, Opening, OpeningKind, Room, RoomType, Scene};

fn piece(id: &str, category: Category, position: [f32; 3], size: [f32; 3], yaw: f32) -> Object {
    Object { id: id.into(), category, description: String::new(), asset: None, position, size, yaw }
}

fn door(id: &str, wall: usize, offset: f32, width: f32) -> Opening {
    Opening { id: id.into(), kind: OpeningKind::Door, wall, offset, width, height: 2.05, sill: 0.0, swing: None, hinge: None }
}

/// A 6 × 4 m room, a door in the middle of the left wall (wall 3 runs from (−3, 2) to
/// (−3, −2)), two cabinets across the room at x = 0 facing the door with a gap of `gap`
/// between them, and a desk behind them facing +z.
fn partition(gap: f32) -> Scene {
    let mut room = Room::rectangle(RoomType::Bedroom, 6.0, 2.6, 4.0);
    room.openings.push(door("door-1", 3, 2.0, 0.9));
    let mut s = Scene::new(room);
    let len = 2.0 - gap / 2.0;
    s.objects.push(piece("cabinet-1", Category::Cabinet, [0.0, 1.0, -2.0 + len / 2.0], [len, 2.0, 0.5], -90.0));
    s.objects.push(piece("cabinet-2", Category::Cabinet, [0.0, 1.0, 2.0 - len / 2.0], [len, 2.0, 0.5], -90.0));
    s.objects.push(piece("desk-1", Category::Desk, [2.0, 0.37, -1.0], [1.2, 0.74, 0.6], 0.0));
    s
}

#[test]
fn a_gap_of_0_55_m_closes_the_way_and_0_65_m_does_not() {
    let v = judge(&partition(0.55));
    assert!(v.has_door && v.collisions.is_empty() && v.blocked.is_empty(), "{v:?}");
    let ids: Vec<&str> = v.unreachable.iter().map(|u| partition(0.55).objects[u.object].id.clone()).map(|s| if s == "desk-1" { "desk-1" } else { "other" }).collect();
    assert_eq!(ids, ["desk-1"], "{v:?}");
    let reason = unreachable_reason(&partition(0.55), &v.unreachable[0]);
    assert!(reason.starts_with("desk-1: the way between cabinet-") && reason.ends_with("is 0.55 m wide"), "{reason}");
    let v = judge(&partition(0.65));
    assert!(v.unreachable.is_empty() && v.is_usable(), "{v:?}");
    assert!(v.walkable > 0.5 && v.walkable < 1.0, "{}", v.walkable);
}

#[test]
fn a_piece_in_a_doors_zone_blocks_it_and_one_hung_above_does_not() {
    let mut s = partition(1.0);
    // A wardrobe 0.5 m in front of the door: in its zone (0.9 m into the room).
    s.objects.push(piece("wardrobe-1", Category::Wardrobe, [-2.5, 1.0, 0.0], [1.0, 2.0, 0.6], 90.0));
    let v = judge(&s);
    assert_eq!(v.blocked, vec![(0, vec![3])]);
    assert_eq!(doors_blocked_by(&s, &s.objects[3]), ["door-1"]);
    assert!(!v.is_usable());
    // With the way in closed, everything else is cut off, and the reason names the wardrobe.
    assert!(v.unreachable.iter().any(|u| unreachable_reason(&s, u).contains("wardrobe-1")), "{v:?}");
    // A shelf hung above the door's top is no obstacle.
    s.objects[3] = piece("shelf-1", Category::Shelf, [-2.8, 2.3, 0.0], [0.8, 0.3, 0.3], 90.0);
    assert!(judge(&s).blocked.is_empty());
}

#[test]
fn tall_furniture_against_a_window_covers_it() {
    let mut room = Room::rectangle(RoomType::Bedroom, 4.0, 2.6, 3.0);
    room.openings.push(Opening { id: "window-1".into(), kind: OpeningKind::Window, wall: 2, offset: 2.0, width: 1.2, height: 1.2, sill: 0.9, swing: None, hinge: None });
    let mut s = Scene::new(room);
    // Wall 2 runs along z = 1.5 from x = 2 to x = −2: a wardrobe against it, a low desk beside.
    s.objects.push(piece("wardrobe-1", Category::Wardrobe, [0.0, 1.0, 1.2], [1.0, 2.0, 0.6], 180.0));
    s.objects.push(piece("desk-1", Category::Desk, [1.4, 0.37, 1.2], [1.0, 0.74, 0.6], 180.0));
    let v = judge(&s);
    assert_eq!(v.covered, vec![(0, vec![0])], "the wardrobe, not the desk under the sill");
    assert!(!v.has_door && v.unreachable.is_empty() && v.is_usable(), "no door: reachability is not judged, a covered window only warns");
}

#[test]
fn a_bed_is_reached_from_a_long_side_and_a_table_from_any() {
    let mut room = Room::rectangle(RoomType::Bedroom, 4.0, 2.6, 4.0);
    room.openings.push(door("door-1", 0, 0.8, 0.9));
    let mut s = Scene::new(room);
    // A bed with its head against the far wall and its left side against the right wall:
    // its other long side is free.
    s.objects.push(piece("double_bed-1", Category::DoubleBed, [1.2, 0.3, 1.0], [1.6, 0.6, 2.0], 180.0));
    s.objects.push(piece("table-1", Category::Table, [-1.5, 0.37, 1.5], [0.8, 0.74, 0.8], 0.0));
    let v = judge(&s);
    assert!(v.unreachable.is_empty(), "{:?}", v.unreachable.iter().map(|u| unreachable_reason(&s, u)).collect::<Vec<_>>());
    // Against both side walls (a 1.6 m bed in a 1.7 m alcove) it is not.
    s.objects[0].position[0] = 2.0 - 0.85;
    s.objects.push(piece("wardrobe-1", Category::Wardrobe, [-0.05, 1.0, 1.0], [2.0, 2.0, 0.6], 90.0));
    let v = judge(&s);
    let bed = v.unreachable.iter().find(|u| u.object == 0).map(|u| unreachable_reason(&s, u));
    assert!(bed.as_deref().is_some_and(|r| r.starts_with("double_bed-1: ")), "{bed:?} {v:?}");
}
