use super::*;
use crate::scene::{Room, RoomType};

fn ob(id: &str, cat: Category, x: f32, z: f32, size: [f32; 3], yaw: f32) -> Object {
    Object { id: id.into(), category: cat, description: String::new(), asset: None, position: [x, size[1] / 2.0, z], size, yaw }
}

fn room(kind: RoomType) -> Scene {
    Scene::new(Room::rectangle(kind, 5.0, 2.8, 5.0))
}

/// The angle (degrees) between `o`'s front and the direction to `t`'s centre.
fn facing_error(o: &Object, t: &Object) -> f32 {
    let f = o.front_xz();
    let d = [t.position[0] - o.position[0], t.position[2] - o.position[2]];
    ((f[0] * d[0] + f[1] * d[1]) / d[0].hypot(d[1])).clamp(-1.0, 1.0).acos().to_degrees()
}

#[test]
fn a_seat_at_a_turned_desk_faces_it_pulled_in_on_its_own_front() {
    let s = room(RoomType::Bedroom);
    // The desk stands against the front wall (+z) facing into the room (yaw 180).
    let desk = ob("desk-1", Category::Desk, 0.5, 2.15, [1.2, 0.75, 0.6], 180.0);
    let chair = ob("chair-1", Category::Chair, 0.0, 0.0, [0.5, 0.9, 0.55], 0.0);
    let place = Place::Side(Side::Front);
    assert_eq!(rule_for(Category::Chair, &desk, place), Some(Rule::ServeTable));
    let spots = spots(&s, &chair, &desk, Rule::ServeTable, place);
    let first = &spots[0];
    assert!(first.position[2] < desk.position[2], "the desk's front is the room's back: {first:?}");
    assert!(facing_error(first, &desk) < 1.0);
    let gap = box_gap(first, &desk);
    assert!((SERVE_GAP.0..=SERVE_GAP.1).contains(&gap), "gap {gap}");
    assert_eq!(check(&s, first, &desk, Rule::ServeTable, place), None);
    for o in &spots {
        assert_eq!(check(&s, o, &desk, Rule::ServeTable, place), None, "every spot keeps the rule: {o:?}");
    }
    // Turned away, or pushed back 0.6 m, it no longer serves the desk.
    let mut away = first.clone();
    away.yaw += 180.0;
    assert!(check(&s, &away, &desk, Rule::ServeTable, place).unwrap().contains("faces"));
    let mut far = first.clone();
    far.position[2] -= 0.4;
    assert!(check(&s, &far, &desk, Rule::ServeTable, place).unwrap().contains("from desk-1"));
}

#[test]
fn a_chair_at_the_head_of_a_table_sits_on_its_long_axis() {
    let s = room(RoomType::DiningRoom);
    let table = ob("dining_table-1", Category::DiningTable, 0.0, 0.0, [1.8, 0.75, 0.9], 0.0);
    let chair = ob("dining_chair-1", Category::DiningChair, 0.0, 0.0, [0.45, 0.9, 0.5], 0.0);
    let place = Place::Side(Side::Right);
    for o in spots(&s, &chair, &table, Rule::ServeTable, place) {
        assert!(o.position[2].abs() <= END_AXIS_TOLERANCE + 1e-4, "on the axis: {o:?}");
        assert!(o.position[0] > 0.9 && facing_error(&o, &table) < 3.0);
    }
    let mut off = spots(&s, &chair, &table, Rule::ServeTable, place)[0].clone();
    off.position[2] = 0.2;
    assert!(check(&s, &off, &table, Rule::ServeTable, place).unwrap().contains("long axis"));
    // A long side seats along its length.
    let sides: Vec<Object> = spots(&s, &chair, &table, Rule::ServeTable, Place::Side(Side::Front));
    assert!(sides.iter().any(|o| o.position[0] > 0.5) && sides.iter().any(|o| o.position[0] < -0.5));
}

#[test]
fn a_nightstand_stands_beside_the_head_end_on_the_headboard_line() {
    let s = room(RoomType::Bedroom);
    let bed = ob("double_bed-1", Category::DoubleBed, 0.0, -1.45, [1.8, 1.0, 2.1], 0.0);
    let ns = ob("nightstand-1", Category::Nightstand, 0.0, 0.0, [0.5, 0.55, 0.4], 0.0);
    for side in [Side::Left, Side::Right] {
        let place = Place::Side(side);
        assert_eq!(rule_for(Category::Nightstand, &bed, place), Some(Rule::Bedside));
        let o = &spots(&s, &ns, &bed, Rule::Bedside, place)[0];
        let gap = box_gap(o, &bed);
        assert!((BEDSIDE_GAP.0..=BEDSIDE_GAP.1).contains(&gap), "{gap}");
        let back = o.position[2] - 0.2;
        assert!((back - (-2.49)).abs() < 1e-4, "its back on the headboard line: {back}");
        assert_eq!(o.yaw, bed.yaw);
        assert_eq!((o.position[0] > 0.0), side == Side::Right);
        assert_eq!(check(&s, o, &bed, Rule::Bedside, place), None);
    }
    // Halfway along the bed is not beside its head.
    let mid = ob("nightstand-1", Category::Nightstand, 1.18, -1.45, [0.5, 0.55, 0.4], 0.0);
    assert!(check(&s, &mid, &bed, Rule::Bedside, Place::Side(Side::Right)).unwrap().contains("headboard"));
}

#[test]
fn a_seat_opposite_a_sofa_faces_it_with_legroom_to_the_coffee_table() {
    let mut s = room(RoomType::LivingRoom);
    let sofa = ob("multi_seat_sofa-1", Category::MultiSeatSofa, 0.0, -2.0, [2.2, 0.85, 0.95], 0.0);
    s.objects.push(sofa.clone());
    s.objects.push(ob("coffee_table-1", Category::CoffeeTable, 0.0, -0.9, [1.1, 0.45, 0.6], 0.0));
    let chair = ob("lounge_chair-1", Category::LoungeChair, 0.0, 0.0, [0.8, 0.85, 0.85], 0.0);
    let place = Place::Side(Side::Front);
    assert_eq!(rule_for(Category::LoungeChair, &sofa, place), Some(Rule::FaceSofa));
    let o = &spots(&s, &chair, &sofa, Rule::FaceSofa, place)[0];
    assert!(facing_error(o, &sofa) < 1.0, "{o:?}");
    let legroom = (o.position[2] - 0.425) - (-0.6);
    assert!(legroom >= MIN_LEGROOM - 1e-4, "{legroom}");
    assert_eq!(check(&s, o, &sofa, Rule::FaceSofa, place), None);
    // Backed up to the coffee table, or facing away: not what opposite means.
    let mut tight = o.clone();
    tight.position[2] = -0.6 + 0.1 + 0.425;
    assert!(check(&s, &tight, &sofa, Rule::FaceSofa, place).unwrap().contains("legroom"));
    let mut away = o.clone();
    away.yaw = 0.0;
    assert!(check(&s, &away, &sofa, Rule::FaceSofa, place).is_some());
}

#[test]
fn a_hung_lamp_is_centred_and_keeps_headroom() {
    let s = room(RoomType::Bedroom);
    let bed = ob("double_bed-1", Category::DoubleBed, 0.3, -1.45, [1.8, 1.0, 2.1], 0.0);
    let tall = ob("pendant_lamp-1", Category::PendantLamp, 0.0, 0.0, [0.5, 1.33, 0.5], 0.0);
    assert_eq!(rule_for(Category::PendantLamp, &bed, Place::Above), Some(Rule::HungLamp));
    let o = &spots(&s, &tall, &bed, Rule::HungLamp, Place::Above)[0];
    assert_eq!((o.position[0], o.position[2]), (0.3, -1.45));
    assert!((o.top() - 2.8).abs() < 1e-4 && o.bottom() >= LAMP_HEADROOM - 1e-4, "{o:?}");
    assert_eq!(check(&s, o, &bed, Rule::HungLamp, Place::Above), None);
    // Over a dining table it may hang lower: 0.6 m over the top.
    let table = ob("dining_table-1", Category::DiningTable, 0.0, 0.0, [1.6, 0.75, 0.9], 0.0);
    let o = &spots(&s, &tall, &table, Rule::HungLamp, Place::Above)[0];
    assert!((o.size[1] - 1.33).abs() < 1e-4, "the real height fits over the table: {o:?}");
    let mut off = o.clone();
    off.position[0] += 0.34;
    assert!(check(&s, &off, &table, Rule::HungLamp, Place::Above).unwrap().contains("off the centre"));
}

#[test]
fn next_to_a_piece_with_a_front_joins_its_line() {
    let s = room(RoomType::Bedroom);
    let wardrobe = ob("wardrobe-1", Category::Wardrobe, -1.0, -2.2, [1.2, 2.0, 0.6], 0.0);
    let shelf = ob("shelf-1", Category::Shelf, 0.0, 0.0, [0.6, 1.2, 0.3], 0.0);
    let place = Place::Side(Side::Right);
    assert_eq!(rule_for(Category::Shelf, &wardrobe, place), Some(Rule::NextTo));
    let o = &spots(&s, &shelf, &wardrobe, Rule::NextTo, place)[0];
    let gap = box_gap(o, &wardrobe);
    assert!((NEXT_TO_GAP.0..=NEXT_TO_GAP.1).contains(&gap) && o.yaw == wardrobe.yaw);
    assert!(((o.position[2] - 0.15) - (-2.49)).abs() < 1e-4, "its back on the wardrobe's back line");
    // A stool has no front: no rule beside it.
    let stool = ob("stool-1", Category::Stool, 0.0, 0.0, [0.4, 0.45, 0.4], 0.0);
    assert_eq!(rule_for(Category::Shelf, &stool, place), None);
}

#[test]
fn sides_are_the_faces_a_point_stands_out_past() {
    let bed = ob("double_bed-1", Category::DoubleBed, 0.0, 0.0, [1.8, 1.0, 2.1], 90.0);
    // Turned 90°, the bed's front is the room's +x.
    assert_eq!(side_of(&bed, bed.world_to_local_xz([2.0, 0.0])), Side::Front);
    assert_eq!(side_of(&bed, bed.world_to_local_xz([0.0, 1.5])), Side::Left);
    assert_eq!(side_of(&bed, bed.world_to_local_xz([0.0, -1.5])), Side::Right);
    assert_eq!(side_of(&bed, bed.world_to_local_xz([-1.5, 0.0])), Side::Back);
}
