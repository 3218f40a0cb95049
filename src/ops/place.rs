//! Where a new or replacing object may stand: spots on the side of the reference that the add's
//! relation names (so the relation holds in the result's scene graph), a facing a designer
//! would give it, and a replacement's spot (the old centre and yaw, else the nearest free one).
//! The model editor moves its proposals here when they miss; the `placer` baseline uses these
//! rules alone.

use super::conflict::{is_free, nearest_accepted};
use super::{EditOp, Frame};
use crate::layout::arrange::{self, Place, Rule, Side};
use crate::scene::graph::{relation, Relation, CLOSE_DISTANCE, MAX_EDGE_DISTANCE};
use crate::scene::{Category, Object, Scene};

/// A replacement that collides at the old spot is moved at most this far (metres).
pub const MAX_REPLACE_SHIFT: f32 = 1.5;
/// Spots are this far apart (metres) along and across the relation's direction; when none of
/// them is free, the search runs again at the finer step (tight spots between furniture).
const SPOT_STEP: f32 = 0.05;
const FINE_SPOT_STEP: f32 = 0.02;
/// An object whose centre is nearer a wall than this faces away from it.
const WALL_FACING_DISTANCE: f32 = 0.8;

/// The functional rule an add keeps (`layout::arrange`) and where it goes: an object-frame
/// relation names a side of the reference; a hung lamp above anything is centred over it.
pub fn arrangement(op: &EditOp, reference: &Object) -> Option<(Rule, Place)> {
    let EditOp::Add { category, relation, frame, .. } = op else { return None };
    let place = match (frame, relation.loose()) {
        (_, Relation::Above) => Place::Above,
        (Frame::Object, Relation::InFrontOf) => Place::Side(Side::Front),
        (Frame::Object, Relation::Behind) => Place::Side(Side::Back),
        (Frame::Object, Relation::LeftOf) => Place::Side(Side::Left),
        (Frame::Object, Relation::RightOf) => Place::Side(Side::Right),
        _ => return None,
    };
    arrange::rule_for(*category, reference, place).map(|rule| (rule, place))
}

/// `proto` placed by `rule`: the rule's first spot that is inside the room, clear of
/// everything and of the doors, covering no window when another spot serves.
pub fn place_arranged(scene: &Scene, proto: &Object, reference: &Object, rule: Rule, place: Place, accept: Accept) -> Option<Object> {
    first_free_spot(scene, &arrange::spots(scene, proto, reference, rule, place), accept)
}

/// What a spot must also pass beyond being free (see [`keeps_ways`]; `&|_| true`: nothing).
pub type Accept<'a> = &'a dyn Fn(&Object) -> bool;

/// Whether a new piece at `o` leaves every piece a person reaches in `scene` reachable (always
/// in a room without a door): what the spot finders take as `accept` for an add, so that the
/// spot they pick is one the edit's judge keeps.
pub fn keeps_ways(scene: &Scene) -> impl Fn(&Object) -> bool + '_ {
    let reached = if scene.room.doors().next().is_some() { crate::layout::reachable(scene) } else { Vec::new() };
    move |o: &Object| super::conflict::adding_keeps_reach(scene, &reached, o)
}

/// The first of `spots` (best first) that is free, covering no window when another one serves.
pub fn first_free_spot(scene: &Scene, spots: &[Object], accept: Accept) -> Option<Object> {
    [true, false].into_iter().find_map(|spare| spots.iter().find(|o| is_free(scene, o, None) && !(spare && covers_a_window(scene, o)) && accept(o)).cloned())
}

/// The free one of `spots` nearest `at` (`[x, z]`), covering no window when another one serves:
/// where the layout guidance pulls a sample (the model's choice of spot kept).
pub fn nearest_free_spot(scene: &Scene, spots: &[Object], at: [f32; 2], accept: Accept) -> Option<Object> {
    let d = |o: &Object| dist2([o.position[0], o.position[2]], at);
    let mut by_distance: Vec<&Object> = spots.iter().collect();
    by_distance.sort_by(|a, b| d(a).total_cmp(&d(b)));
    [true, false].into_iter().find_map(|spare| by_distance.iter().find(|o| is_free(scene, o, None) && !(spare && covers_a_window(scene, o)) && accept(o)).map(|o| (*o).clone()))
}

/// The one of `spots` nearest `at` (`[x, z]`), free or not.
pub fn nearest_spot(spots: &[Object], at: [f32; 2]) -> Option<&Object> {
    spots.iter().min_by(|a, b| dist2([a.position[0], a.position[2]], at).total_cmp(&dist2([b.position[0], b.position[2]], at)))
}

/// The yaw (degrees) that makes an object face the room-frame direction `[x, z]`.
fn yaw_facing(d: [f32; 2]) -> f32 {
    d[0].atan2(d[1]).to_degrees()
}

fn snap_90(yaw: f32) -> f32 {
    super::wrap_degrees((yaw / 90.0).round() * 90.0)
}

/// The inward direction from the nearest wall, when the point is within `max` of one.
fn away_from_nearest_wall(scene: &Scene, p: [f32; 2], max: f32) -> Option<[f32; 2]> {
    let poly = scene.room.floor_polygon();
    let n = poly.len();
    let mut best: Option<(f32, [f32; 2])> = None;
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        let ab = [b[0] - a[0], b[1] - a[1]];
        let len2 = ab[0] * ab[0] + ab[1] * ab[1];
        if len2 <= 0.0 {
            continue;
        }
        let t = (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0);
        let q = [a[0] + t * ab[0], a[1] + t * ab[1]];
        let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
        // The inward normal of a counter-clockwise polygon's edge (positive shoelace area on x, z).
        let len = len2.sqrt();
        let inward = [-ab[1] / len, ab[0] / len];
        if d < max && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, inward));
        }
    }
    best.map(|(_, n)| n)
}

/// A facing a designer would give a new `category` object standing at `at`: a seat at a table
/// or desk faces it, a nightstand takes its bed's yaw, anything near a wall faces away from
/// it, and anything else faces the middle of the room (snapped to a quarter turn).
pub fn sensible_yaw(scene: &Scene, category: Category, at: [f32; 2], reference: Option<&Object>) -> f32 {
    if let Some(r) = reference {
        if category.is_seat() && r.category.is_table() {
            return snap_90(yaw_facing([r.position[0] - at[0], r.position[2] - at[1]]));
        }
        if category == Category::Nightstand && r.category.is_bed() {
            return r.yaw;
        }
    }
    if let Some(n) = away_from_nearest_wall(scene, at, WALL_FACING_DISTANCE) {
        return snap_90(yaw_facing(n));
    }
    let poly = scene.room.floor_polygon();
    let c = poly.iter().fold([0.0, 0.0], |s, p| [s[0] + p[0] / poly.len() as f32, s[1] + p[1] / poly.len() as f32]);
    let d = [c[0] - at[0], c[1] - at[1]];
    if d[0].abs() + d[1].abs() < 1e-3 { 0.0 } else { snap_90(yaw_facing(d)) }
}

/// The height of the centre of an object of `size` standing as `category` stands: lamps hang
/// from the ceiling, everything else is on the floor.
pub fn standing_y(scene: &Scene, category: Category, size: [f32; 3]) -> f32 {
    if category.is_lamp() { scene.room.height() - size[1] / 2.0 } else { size[1] / 2.0 }
}

/// The room-frame direction "subject REL reference" puts the subject in, and the band of
/// centre distances it allows; `None` for above / below.
fn side_of(rel: Relation) -> Option<([f32; 2], f32, f32)> {
    let close = (FINE_SPOT_STEP, CLOSE_DISTANCE - 0.005);
    let far = (CLOSE_DISTANCE, MAX_EDGE_DISTANCE);
    let (v, (lo, hi)) = match rel {
        Relation::LeftOf => ([-1.0, 0.0], far),
        Relation::RightOf => ([1.0, 0.0], far),
        Relation::InFrontOf => ([0.0, 1.0], far),
        Relation::Behind => ([0.0, -1.0], far),
        Relation::CloselyLeftOf => ([-1.0, 0.0], close),
        Relation::CloselyRightOf => ([1.0, 0.0], close),
        Relation::CloselyInFrontOf => ([0.0, 1.0], close),
        Relation::CloselyBehind => ([0.0, -1.0], close),
        Relation::Above | Relation::Below => return None,
    };
    Some((v, lo, hi))
}

/// Whether "new REL reference" holds in the scene graph's terms.
pub fn relation_holds(new: &Object, reference: &Object, rel: Relation) -> bool {
    relation(new, reference) == Some(rel)
}

/// Candidate centres `[x, z]` for "new REL reference": on the relation's side, within its band
/// of distances, across it within the 45° sector; nearest to `near` first when given, else
/// nearest the reference first (then straight across first).
fn relation_centres(rel: Relation, reference: &Object, near: Option<[f32; 2]>, step: f32) -> Vec<[f32; 2]> {
    let c = [reference.position[0], reference.position[2]];
    let Some((v, lo, hi)) = side_of(rel) else {
        return over_footprint(reference, step);
    };
    let perp = [v[1], -v[0]];
    let mut spots = Vec::new();
    let mut along = lo;
    while along <= hi + 1e-4 {
        let n_lat = (along * 0.95 / step).floor() as i32;
        for k in -n_lat..=n_lat {
            let lat = k as f32 * step;
            spots.push(([c[0] + v[0] * along + perp[0] * lat, c[1] + v[1] * along + perp[1] * lat], along, lat.abs()));
        }
        along += step;
    }
    match near {
        Some(p) => spots.sort_by(|a, b| dist2(a.0, p).total_cmp(&dist2(b.0, p))),
        None => spots.sort_by(|a, b| (a.1, a.2).partial_cmp(&(b.1, b.2)).unwrap_or(std::cmp::Ordering::Equal)),
    }
    spots.into_iter().map(|s| s.0).collect()
}

/// Points over the reference's footprint (above / below it), its centre first, then outward.
fn over_footprint(reference: &Object, step: f32) -> Vec<[f32; 2]> {
    let (hx, hz) = (reference.size[0] / 2.0, reference.size[2] / 2.0);
    let (nx, nz) = ((hx / step).floor() as i32, (hz / step).floor() as i32);
    let mut local: Vec<[f32; 2]> = (-nx..=nx).flat_map(|i| (-nz..=nz).map(move |k| [i as f32 * step, k as f32 * step])).collect();
    local.sort_by(|a, b| dist2(*a, [0.0, 0.0]).total_cmp(&dist2(*b, [0.0, 0.0])));
    local.into_iter().map(|l| reference.local_to_world_xz(l)).collect()
}

fn dist2(a: [f32; 2], b: [f32; 2]) -> f32 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

/// `proto` (category, size, description and id of the new object) placed so that "new REL
/// reference" holds, it is inside the room and clear of everything: the first such spot,
/// nearest `near` when given. Its yaw is `yaw` when given, else [`sensible_yaw`] at the spot.
/// For above (a lamp over a table, say) the spots lie over the reference, its centre first.
pub fn place_in_relation(scene: &Scene, proto: &Object, rel: Relation, reference: &Object, near: Option<[f32; 2]>, yaw: Option<f32>, accept: Accept) -> Option<Object> {
    relation_spot(scene, proto, (rel, reference), near, yaw, accept, true)
}

/// [`place_in_relation`] within the relation's sector only, without the search of the whole
/// floor behind it (the layout guidance's cheap step; the safety net searches it all).
pub fn place_in_relation_sector(scene: &Scene, proto: &Object, rel: Relation, reference: &Object, near: Option<[f32; 2]>, accept: Accept) -> Option<Object> {
    relation_spot(scene, proto, (rel, reference), near, None, accept, false)
}

fn relation_spot(scene: &Scene, proto: &Object, (rel, reference): (Relation, &Object), near: Option<[f32; 2]>, yaw: Option<f32>, accept: Accept, whole_floor: bool) -> Option<Object> {
    let y = match rel {
        Relation::Above if !proto.category.is_lamp() => reference.top() + proto.size[1] / 2.0,
        _ => standing_y(scene, proto.category, proto.size),
    };
    // The sensible facing first, then a quarter turn from it (a long table that fits only the
    // other way round between chairs).
    // A spot that covers a window only when no other serves (tall pieces against a window).
    let at = |p: [f32; 2], turn: f32, spare_windows: bool| {
        let mut o = proto.clone();
        o.position = [p[0], y, p[1]];
        o.yaw = yaw.unwrap_or_else(|| super::wrap_degrees(sensible_yaw(scene, proto.category, p, Some(reference)) + turn));
        (relation_holds(&o, reference, rel) && is_free(scene, &o, None) && !(spare_windows && covers_a_window(scene, &o)) && accept(&o)).then_some(o)
    };
    let turns: &[f32] = if yaw.is_some() { &[0.0] } else { &[0.0, 90.0] };
    let sector = |spare: bool| {
        [SPOT_STEP, FINE_SPOT_STEP]
            .into_iter()
            .find_map(|step| turns.iter().find_map(|&turn| relation_centres(rel, reference, near, step).into_iter().find_map(|p| at(p, turn, spare))))
    };
    // Then the whole floor: a relation's region ends at its 45° lines, which the sector's
    // spots stop just short of.
    let floor = |spare: bool| turns.iter().find_map(|&turn| floor_spots(scene, near.unwrap_or([reference.position[0], reference.position[2]])).into_iter().find_map(|p| at(p, turn, spare)));
    [true, false].into_iter().find_map(|spare| sector(spare).or_else(|| if whole_floor { floor(spare) } else { None }))
}

/// Where the placer (rules alone, no model) puts an add's `proto`: by its rule when one
/// applies and a spot is free, else on its relation's side (in the room frame).
pub fn place_for_add(scene: &Scene, proto: &Object, op: &EditOp, reference: &Object) -> Option<Object> {
    let accept = keeps_ways(scene);
    let by_rule = arrangement(op, reference).and_then(|(rule, place)| place_arranged(scene, proto, reference, rule, place, &accept));
    let relation = op.room_relation(reference.yaw)?;
    by_rule.or_else(|| place_in_relation(scene, proto, relation, reference, None, None, &accept))
}

/// Where `proto` goes when no free spot meets its relation to `reference`: the free floor spot
/// nearest the reference (sensibly turned; covering no window when another spot serves).
pub fn nearest_usable_spot(scene: &Scene, proto: &Object, reference: &Object, accept: Accept) -> Option<Object> {
    let y = standing_y(scene, proto.category, proto.size);
    let spots = floor_spots(scene, [reference.position[0], reference.position[2]]);
    [true, false].into_iter().find_map(|spare| {
        spots.iter().find_map(|&p| {
            let mut o = proto.clone();
            o.position = [p[0], y, p[1]];
            o.yaw = sensible_yaw(scene, proto.category, p, Some(reference));
            (is_free(scene, &o, None) && !(spare && covers_a_window(scene, &o)) && accept(&o)).then_some(o)
        })
    })
}

/// Whether `o` stands against a window of the room, taller than its sill.
pub fn covers_a_window(scene: &Scene, o: &Object) -> bool {
    let floor = scene.room.floor_polygon();
    scene.room.openings.iter().any(|w| crate::layout::covers_window(&floor, w, o))
}

/// Every point of the floor on a [`SPOT_STEP`] grid, nearest `to` first.
fn floor_spots(scene: &Scene, to: [f32; 2]) -> Vec<[f32; 2]> {
    let poly = scene.room.floor_polygon();
    let (lo, hi) = poly.iter().fold(([f32::MAX; 2], [f32::MIN; 2]), |(lo, hi), p| ([lo[0].min(p[0]), lo[1].min(p[1])], [hi[0].max(p[0]), hi[1].max(p[1])]));
    let (nx, nz) = (((hi[0] - lo[0]) / SPOT_STEP) as usize, ((hi[1] - lo[1]) / SPOT_STEP) as usize);
    let mut spots: Vec<[f32; 2]> = (0..=nz)
        .flat_map(|j| (0..=nx).map(move |i| [lo[0] + i as f32 * SPOT_STEP, lo[1] + j as f32 * SPOT_STEP]))
        .filter(|&p| crate::scene::collision::point_in_polygon(p, &poly))
        .collect();
    spots.sort_by(|a, b| dist2(*a, to).total_cmp(&dist2(*b, to)));
    spots
}

/// `new` (with its real size) at the spot of object `i`: the old centre and yaw, standing as
/// its category stands; if it collides there (or `accept` refuses it: it would cut someone
/// off), the nearest free spot within [`MAX_REPLACE_SHIFT`] that `accept` takes; `None` when
/// there is none.
pub fn replacement_spot(scene: &Scene, i: usize, new: &Object, accept: Accept) -> Option<Object> {
    let old = &scene.objects[i];
    let mut o = new.clone();
    o.yaw = old.yaw;
    let on_floor = old.bottom().abs() < 0.02;
    let hung = (scene.room.height() - old.top()).abs() < 0.02;
    let y = if hung { scene.room.height() - o.size[1] / 2.0 } else if on_floor { o.size[1] / 2.0 } else { old.bottom() + o.size[1] / 2.0 };
    o.position = [old.position[0], y, old.position[2]];
    nearest_accepted(scene, &o, Some(i), MAX_REPLACE_SHIFT, accept)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Room, RoomType};

    fn ob(id: &str, cat: Category, x: f32, z: f32, size: [f32; 3], yaw: f32) -> Object {
        Object { id: id.into(), category: cat, description: String::new(), asset: None, position: [x, size[1] / 2.0, z], size, yaw }
    }

    fn bedroom() -> Scene {
        let mut s = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0));
        s.objects.push(ob("double_bed-1", Category::DoubleBed, 0.0, -0.9, [1.8, 1.0, 2.1], 0.0));
        s.objects.push(ob("desk-1", Category::Desk, 1.4, 1.6, [1.2, 0.75, 0.6], 180.0));
        s
    }

    /// A stool "closely left of" a cabinet whose left side is 0.16 m from the wall: it fits only
    /// in front of that gap, on the relation's 45° line, beyond the sector's spots. The whole
    /// floor is searched.
    #[test]
    fn an_add_on_the_edge_of_its_relation_is_found_on_the_whole_floor() {
        let mut s = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 3.6));
        s.objects.push(ob("cabinet-1", Category::Cabinet, -1.34, -1.55, [1.0, 1.8, 0.5], 0.0));
        let stool = ob("stool-1", Category::Stool, 0.0, 0.0, [0.4, 0.45, 0.4], 0.0);
        let o = place_in_relation(&s, &stool, Relation::CloselyLeftOf, &s.objects[0], None, Some(0.0), &|_| true).expect("a free spot exists");
        assert!(relation_holds(&o, &s.objects[0], Relation::CloselyLeftOf) && is_free(&s, &o, None), "{o:?}");
        let (along, lateral) = (s.objects[0].position[0] - o.position[0], o.position[2] - s.objects[0].position[2]);
        assert!(lateral > 0.95 * along, "the spot lies on the 45° line ({along}, {lateral}), where only the floor search looks");
    }

    #[test]
    fn every_relation_can_be_placed_and_holds() {
        let s = bedroom();
        let (bed, desk) = (s.objects[0].clone(), s.objects[1].clone());
        let proto = ob("nightstand-1", Category::Nightstand, 0.0, 0.0, [0.5, 0.55, 0.45], 0.0);
        // Centres under 1 m apart ("closely") fit beside the desk, not beside a 1.8 m bed.
        for (rel, r) in [
            (Relation::CloselyLeftOf, &desk),
            (Relation::CloselyBehind, &desk),
            (Relation::LeftOf, &bed),
            (Relation::RightOf, &bed),
            (Relation::InFrontOf, &bed),
        ] {
            let o = place_in_relation(&s, &proto, rel, r, None, None, &|_| true).unwrap_or_else(|| panic!("{rel:?}"));
            assert!(relation_holds(&o, r, rel), "{rel:?}: {:?}", o.position);
            assert!(is_free(&s, &o, None), "{rel:?}");
            assert_eq!(o.size, proto.size);
        }
        assert!(place_in_relation(&s, &proto, Relation::CloselyLeftOf, &bed, None, None, &|_| true).is_none());
        // The bed is against the back wall: nothing fits behind it.
        assert!(place_in_relation(&s, &proto, Relation::Behind, &bed, None, None, &|_| true).is_none());
        // Nearest the model's proposal first.
        let near = place_in_relation(&s, &proto, Relation::InFrontOf, &bed, Some([1.0, 1.0]), None, &|_| true).unwrap();
        assert!((near.position[0] - 1.0).abs() < 0.06 && (near.position[2] - 1.0).abs() < 0.06, "{:?}", near.position);
    }

    /// "add a chair in front of the desk" said in the desk's own frame: the desk faces −z, so
    /// the chair goes on the room's −z side, facing it, pulled in; in the room frame the same
    /// words would put it behind the desk, against the wall, where nothing fits.
    #[test]
    fn an_object_frame_add_keeps_its_rule_where_the_reference_faces() {
        let s = bedroom();
        let desk = s.objects[1].clone();
        let proto = ob("chair-1", Category::Chair, 0.0, 0.0, [0.5, 0.9, 0.55], 0.0);
        let op = |frame| EditOp::Add { category: Category::Chair, description: String::new(), relation: Relation::CloselyInFrontOf, reference: "desk-1".into(), frame };
        assert_eq!(arrangement(&op(Frame::Object), &desk), Some((Rule::ServeTable, Place::Side(Side::Front))));
        assert_eq!(arrangement(&op(Frame::Room), &desk), None, "the room frame keeps the graph's relation alone");
        let o = place_for_add(&s, &proto, &op(Frame::Object), &desk).expect("the desk's front is free");
        assert!(o.position[2] < desk.position[2] - 0.3 && is_free(&s, &o, None), "{o:?}");
        assert_eq!(arrange::check(&s, &o, &desk, Rule::ServeTable, Place::Side(Side::Front)), None);
        assert_eq!(relation(&o, &desk), Some(Relation::CloselyBehind), "the graph's (room-frame) relation");
        assert!(place_for_add(&s, &proto, &op(Frame::Room), &desk).is_none(), "nothing fits between the desk and the front wall");
    }

    #[test]
    fn facings_a_designer_expects() {
        let s = bedroom();
        let (bed, desk) = (&s.objects[0], &s.objects[1]);
        assert_eq!(sensible_yaw(&s, Category::Nightstand, [-1.3, -1.7], Some(bed)), bed.yaw);
        // A chair behind the desk (toward −z from it, at z = 1.6) faces +z, the desk.
        assert_eq!(sensible_yaw(&s, Category::Chair, [1.4, 0.9], Some(desk)), 0.0);
        // Against the left wall: faces +x (yaw 90); against the front wall: faces −z (180).
        assert_eq!(sensible_yaw(&s, Category::Wardrobe, [-1.7, 0.5], None), 90.0);
        assert_eq!(sensible_yaw(&s, Category::Wardrobe, [0.3, 1.7], None).abs(), 180.0);
        assert_eq!(sensible_yaw(&s, Category::Wardrobe, [1.7, 0.0], None), -90.0);
    }

    #[test]
    fn a_replacement_keeps_the_spot_or_moves_to_the_nearest_free_one() {
        let s = bedroom();
        let small = ob("desk-1", Category::Desk, 0.0, 0.0, [1.0, 0.7, 0.5], 0.0);
        let o = replacement_spot(&s, 1, &small, &|_| true).unwrap();
        assert_eq!((o.position[0], o.position[2], o.yaw), (1.4, 1.6, 180.0));
        assert_eq!(o.position[1], 0.35);
        // Too deep for the spot against the wall: moved clear, inside the room.
        let deep = ob("desk-1", Category::Desk, 0.0, 0.0, [1.2, 0.75, 1.0], 0.0);
        let o = replacement_spot(&s, 1, &deep, &|_| true).unwrap();
        assert!(is_free(&s, &o, Some(1)) && o.position[2] < 1.6);
        // A free spot that `accept` refuses (one that would cut someone off) is passed over
        // for the nearest one it takes.
        let o = replacement_spot(&s, 1, &small, &|o: &Object| o.position[0] <= 1.25).unwrap();
        assert!(is_free(&s, &o, Some(1)) && o.position[0] <= 1.25 && o.position[0] > 1.15, "{o:?}");
    }
}
