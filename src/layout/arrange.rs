//! Functional placement: where a designer puts a piece that is said to stand at another one,
//! as named rules with the figures designers use (docs/USER_GUIDE.md, "Where new pieces go").
//!
//! * [`Rule::ServeTable`]: a seat at a desk or table faces it, its box 0.10–0.35 m from the
//!   table's (pulled in); at a table's end it sits on the long axis (±5 cm).
//! * [`Rule::Bedside`]: a nightstand beside the bed's head end, 0–0.10 m from its side, its
//!   back on the headboard's line, turned as the bed.
//! * [`Rule::FaceSofa`]: a seat opposite a sofa faces it, with ≥ 0.40 m of legroom to a
//!   coffee table between them (or a conversation distance without one).
//! * [`Rule::NextTo`]: beside a piece with a front, 0–0.15 m from it, turned as it and its back
//!   on the same line (so a piece against a wall joins it against the wall).
//! * [`Rule::HungLamp`]: a ceiling or pendant lamp centred over what it lights (±5 cm), hung
//!   from the ceiling, its bottom ≥ 2.0 m over the floor (over a table, ≥ 0.6 m over its top).
//!
//! A rule gives the spots it allows, best first ([`spots`]), and judges a proposed box
//! ([`check`]); whether a spot is free is the caller's business (`ops::place`).

use crate::scene::collision::polygon_distance;
use crate::scene::{wrap_degrees, Category, Object, Scene};

/// A side of the reference in its own frame: front is the side it faces (local +z), left is
/// local −x (the room's left when it stands unturned).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    Front,
    Back,
    Left,
    Right,
}

impl Side {
    /// The outward normal in the reference's local `[x, z]`.
    pub fn normal(self) -> [f32; 2] {
        match self {
            Side::Front => [0.0, 1.0],
            Side::Back => [0.0, -1.0],
            Side::Left => [-1.0, 0.0],
            Side::Right => [1.0, 0.0],
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Side::Front => "front",
            Side::Back => "back",
            Side::Left => "left",
            Side::Right => "right",
        }
    }

    fn along_x(self) -> bool {
        matches!(self, Side::Left | Side::Right)
    }
}

/// Where the new piece is said to go relative to the reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    Side(Side),
    Above,
}

/// A named rule of functional placement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Rule {
    ServeTable,
    Bedside,
    FaceSofa,
    NextTo,
    HungLamp,
}

impl Rule {
    pub fn name(self) -> &'static str {
        match self {
            Rule::ServeTable => "serve-table",
            Rule::Bedside => "bedside",
            Rule::FaceSofa => "face-sofa",
            Rule::NextTo => "next-to",
            Rule::HungLamp => "hung-lamp",
        }
    }
}

/// Box-to-box gap a seat keeps from the table it serves (metres).
pub const SERVE_GAP: (f32, f32) = (0.10, 0.35);
/// How far off a table's long axis a seat at its end may sit.
pub const END_AXIS_TOLERANCE: f32 = 0.05;
/// A nightstand's gap to the bed's side, and how far its back may be off the headboard line.
pub const BEDSIDE_GAP: (f32, f32) = (0.0, 0.10);
pub const HEADBOARD_TOLERANCE: f32 = 0.05;
/// Legroom from a seat's front to the coffee table before it.
pub const MIN_LEGROOM: f32 = 0.40;
/// "Next to": the gap between the two boxes.
pub const NEXT_TO_GAP: (f32, f32) = (0.0, 0.15);
/// A hung lamp's lowest bottom over floor a person walks on, over a table's top, and how far
/// off the centre of what it lights it may hang.
pub const LAMP_HEADROOM: f32 = 2.0;
pub const LAMP_OVER_TABLE: f32 = 0.6;
pub const LAMP_CENTRE_TOLERANCE: f32 = 0.05;
/// How far a seat may look away from what it faces (degrees).
const FACING_TOLERANCE: f32 = 20.0;

/// Pieces a seat pulls up to: desks and tables (a coffee table is the sofa's, not a seat's).
pub fn is_served_table(c: Category) -> bool {
    use Category::*;
    matches!(c, DiningTable | Table | Desk | DressingTable)
}

/// Whether a piece has a front a designer speaks of ("in front of the desk").
pub fn has_front(c: Category) -> bool {
    use Category::*;
    (c.is_seat() && c != Category::Stool) || c.is_bed() || is_served_table(c) || matches!(c, TvStand | Wardrobe | Bookshelf | Cabinet | ChildrenCabinet | Shelf | Nightstand | WineCabinet | ConsoleTable)
}

/// Lamps that hang from the ceiling.
fn is_hung(c: Category) -> bool {
    c.is_lamp()
}

/// The rule for a `new` piece said to stand at `place` of `reference`, if one applies.
pub fn rule_for(new: Category, reference: &Object, place: Place) -> Option<Rule> {
    let r = reference.category;
    match place {
        Place::Above if is_hung(new) => Some(Rule::HungLamp),
        Place::Above => None,
        // No floor lamps here: a lamp beside something hangs beside it, over the floor.
        Place::Side(_) if is_hung(new) => Some(Rule::HungLamp),
        Place::Side(side) => {
            // A desk is used from its front only; a table from every side.
            let desk_like = matches!(r, Category::Desk | Category::DressingTable);
            if new.is_seat() && is_served_table(r) && (side == Side::Front || !desk_like) {
                Some(Rule::ServeTable)
            } else if new == Category::Nightstand && r.is_bed() && side.along_x() {
                Some(Rule::Bedside)
            } else if new.is_seat() && r.is_sofa() && side == Side::Front {
                Some(Rule::FaceSofa)
            } else if side.along_x() && has_front(r) {
                Some(Rule::NextTo)
            } else {
                None
            }
        }
    }
}

/// The reference's half extents across and along a side: (along its normal, along its face).
fn half_extents(r: &Object, side: Side) -> (f32, f32) {
    let (hx, hz) = (r.size[0] / 2.0, r.size[2] / 2.0);
    if side.along_x() { (hx, hz) } else { (hz, hx) }
}

/// `proto` at the reference-local point `local`, turned `rel_yaw` from the reference.
fn at_local(proto: &Object, r: &Object, local: [f32; 2], rel_yaw: f32, y: f32) -> Object {
    let p = r.local_to_world_xz(local);
    let mut o = proto.clone();
    o.position = [p[0], y, p[1]];
    o.yaw = wrap_degrees(r.yaw + rel_yaw);
    o
}

/// The yaw (relative to the reference's) that faces the local direction `d`.
fn rel_yaw_facing(d: [f32; 2]) -> f32 {
    d[0].atan2(d[1]).to_degrees()
}

/// Offsets from 0 outward in `step`s, up to `max` on both sides.
pub fn offsets(max: f32, step: f32) -> Vec<f32> {
    let n = (max.max(0.0) / step + 1e-4).floor() as i32;
    let mut v = vec![0.0];
    for k in 1..=n {
        v.extend([k as f32 * step, -(k as f32) * step]);
    }
    v
}

/// The spots `rule` allows for `proto` at `place` of `reference`, best first. Each is a whole
/// box: position, yaw, and (for a lamp whose real height would hang too low) height.
pub fn spots(scene: &Scene, proto: &Object, reference: &Object, rule: Rule, place: Place) -> Vec<Object> {
    match (rule, place) {
        (Rule::HungLamp, _) => hung_lamp(scene, proto, reference, place).into_iter().collect(),
        (Rule::ServeTable, Place::Side(side)) => serve_table(proto, reference, side),
        (Rule::Bedside, Place::Side(side)) => beside(proto, reference, side, BEDSIDE_GAP.1, false),
        (Rule::NextTo, Place::Side(side)) => beside(proto, reference, side, NEXT_TO_GAP.1, true),
        (Rule::FaceSofa, _) => face_sofa(scene, proto, reference),
        _ => Vec::new(),
    }
}

/// A seat pulled up to `side` of a table, facing it.
fn serve_table(proto: &Object, r: &Object, side: Side) -> Vec<Object> {
    let n = side.normal();
    let t = [n[1], -n[0]];
    let (h_n, h_t) = half_extents(r, side);
    let rel = rel_yaw_facing([-n[0], -n[1]]);
    let (depth, width) = (proto.size[2] / 2.0, proto.size[0] / 2.0);
    // A table's end (its short side) seats one, on the long axis; a long side seats along it.
    let end = h_t < h_n - 1e-3;
    let lateral = if end { offsets(END_AXIS_TOLERANCE - 0.01, 0.02) } else { offsets((h_t - width * 0.5).max(0.0), 0.05) };
    let gaps = [0.20, 0.15, 0.25, 0.12, 0.30, 0.34];
    let y = proto.size[1] / 2.0;
    lateral
        .iter()
        .flat_map(|&l| gaps.iter().map(move |&g| (l, g)))
        .map(|(l, g)| {
            let along = h_n + g + depth;
            at_local(proto, r, [n[0] * along + t[0] * l, n[1] * along + t[1] * l], rel, y)
        })
        .collect()
}

/// Beside `side` (left or right) of the reference, turned as it, its back on the reference's
/// back line; `slide`: further spots step forward along the reference's side.
fn beside(proto: &Object, r: &Object, side: Side, max_gap: f32, slide: bool) -> Vec<Object> {
    let sign = if side == Side::Right { 1.0 } else { -1.0 };
    let (hx, hz) = (r.size[0] / 2.0, r.size[2] / 2.0);
    let (w, d) = (proto.size[0] / 2.0, proto.size[2] / 2.0);
    // 1 cm in from the back line, so a reference flush with a wall leaves a spot that is inside.
    let back = -hz + d + 0.01;
    let forward: Vec<f32> = if slide {
        let n = ((2.0 * hz - 2.0 * d).max(0.0) / 0.05).floor() as i32;
        (0..=n).map(|k| k as f32 * 0.05).collect()
    } else {
        vec![0.0, 0.02, 0.04]
    };
    let gaps: Vec<f32> = [0.03, 0.05, 0.01, 0.08, 0.10, 0.12, 0.15].into_iter().filter(|g| *g <= max_gap + 1e-4).collect();
    let y = proto.size[1] / 2.0;
    forward
        .iter()
        .flat_map(|&f| gaps.iter().map(move |&g| (f, g)))
        .map(|(f, g)| at_local(proto, r, [sign * (hx + g + w), back + f], 0.0, y))
        .collect()
}

/// The coffee table standing in front of a sofa, if any: its far edge in the sofa's frame.
fn coffee_table_far_edge(scene: &Scene, sofa: &Object) -> Option<f32> {
    let hx = sofa.size[0] / 2.0;
    scene
        .objects
        .iter()
        .filter(|o| o.category == Category::CoffeeTable)
        .filter_map(|o| {
            let c = sofa.world_to_local_xz([o.position[0], o.position[2]]);
            let far = o.footprint().iter().map(|p| sofa.world_to_local_xz(*p)[1]).fold(f32::MIN, f32::max);
            (c[1] > sofa.size[2] / 2.0 && c[1] < 3.0 && c[0].abs() < hx).then_some((c[1], far))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, far)| far)
}

/// A seat opposite a sofa, facing it: beyond its coffee table with legroom, else at a
/// conversation distance from the sofa's front.
fn face_sofa(scene: &Scene, proto: &Object, sofa: &Object) -> Vec<Object> {
    let d = proto.size[2] / 2.0;
    let fronts: Vec<f32> = match coffee_table_far_edge(scene, sofa) {
        Some(far) => [0.45, 0.50, 0.40, 0.55, 0.60, 0.70].iter().map(|l| far + l).collect(),
        None => [1.2, 1.0, 1.4, 0.9, 1.6, 1.8].iter().map(|g| sofa.size[2] / 2.0 + g).collect(),
    };
    let y = proto.size[1] / 2.0;
    let lateral = offsets(sofa.size[0] / 2.0, 0.05);
    lateral
        .iter()
        .flat_map(|&l| fronts.iter().map(move |&f| (l, f)))
        .map(|(l, f)| at_local(proto, sofa, [l, f + d], 180.0, y))
        .collect()
}

/// The lowest a hung lamp's bottom may be over `reference`.
fn lamp_floor(reference: &Object, place: Place) -> f32 {
    let over_table = is_served_table(reference.category) || reference.category == Category::CoffeeTable;
    if place == Place::Above && over_table {
        (reference.top() + LAMP_OVER_TABLE).min(LAMP_HEADROOM)
    } else {
        LAMP_HEADROOM
    }
}

/// Where a hung lamp's centre goes in the reference's frame: over its centre, or beside it
/// on a side (a lamp's half width and 5 cm past the side).
fn lamp_local(proto: &Object, r: &Object, place: Place) -> [f32; 2] {
    match place {
        Place::Above => [0.0, 0.0],
        Place::Side(side) => {
            let (h_n, _) = half_extents(r, side);
            let n = side.normal();
            let out = h_n + proto.size[0].max(proto.size[2]) / 2.0 + 0.05;
            [n[0] * out, n[1] * out]
        }
    }
}

/// A lamp hung from the ceiling over the reference or beside it; shortened (its drop cut)
/// when its real height would bring its bottom below [`lamp_floor`].
fn hung_lamp(scene: &Scene, proto: &Object, r: &Object, place: Place) -> Option<Object> {
    let ceiling = scene.room.height();
    let mut o = proto.clone();
    let room_for = ceiling - lamp_floor(r, place);
    if room_for < 0.05 {
        return None;
    }
    o.size[1] = o.size[1].min(room_for);
    let p = r.local_to_world_xz(lamp_local(proto, r, place));
    o.position = [p[0], ceiling - o.size[1] / 2.0, p[1]];
    o.yaw = r.yaw;
    Some(o)
}

/// Why `o` does not keep `rule` at `place` of `reference` (`None`: it does). The measures a
/// designer would take: gaps between boxes, facing, alignment, height.
pub fn check(scene: &Scene, o: &Object, reference: &Object, rule: Rule, place: Place) -> Option<String> {
    let gap = box_gap(o, reference);
    let local = reference.world_to_local_xz([o.position[0], o.position[2]]);
    if let Place::Side(side) = place {
        if rule != Rule::HungLamp && side_of(reference, local) != side {
            return Some(format!("not on the {} side of {}", side.name(), reference.id));
        }
    }
    match (rule, place) {
        (Rule::ServeTable, Place::Side(side)) => {
            let (h_n, h_t) = half_extents(reference, side);
            let end = h_t < h_n - 1e-3;
            let off_axis = if side.along_x() { local[1] } else { local[0] };
            faces(o, reference)
                .or_else(|| within(gap, SERVE_GAP, "from", reference))
                .or_else(|| (end && off_axis.abs() > END_AXIS_TOLERANCE + 1e-3).then(|| format!("{off_axis:.2} m off the long axis of {}", reference.id)))
        }
        (Rule::Bedside | Rule::NextTo, Place::Side(_)) => {
            let band = if rule == Rule::Bedside { BEDSIDE_GAP } else { NEXT_TO_GAP };
            within(gap, band, "from", reference).or_else(|| {
                let back_off = (local[1] - o.size[2] / 2.0) - (-reference.size[2] / 2.0);
                (rule == Rule::Bedside && back_off.abs() > HEADBOARD_TOLERANCE + 1e-3).then(|| format!("its back is {back_off:.2} m off the headboard of {}", reference.id))
            })
        }
        (Rule::FaceSofa, _) => faces(o, reference).or_else(|| {
            let far = coffee_table_far_edge(scene, reference)?;
            let legroom = (local[1] - o.size[2] / 2.0) - far;
            (legroom < MIN_LEGROOM - 1e-3).then(|| format!("{legroom:.2} m legroom to the coffee table"))
        }),
        (Rule::HungLamp, _) => {
            let ceiling = scene.room.height();
            let beside = match place {
                Place::Side(side) if side_of(reference, local) != side => Some(format!("not on the {} side of {}", side.name(), reference.id)),
                _ => None,
            };
            let off = local[0].hypot(local[1]);
            if beside.is_some() {
                beside
            } else if place == Place::Above && off > LAMP_CENTRE_TOLERANCE + 1e-3 {
                Some(format!("{off:.2} m off the centre of {}", reference.id))
            } else if (o.top() - ceiling).abs() > 0.02 {
                Some(format!("not hung from the ceiling (top {:.2} m, ceiling {ceiling:.2} m)", o.top()))
            } else if o.bottom() < lamp_floor(reference, place) - 1e-3 {
                Some(format!("its bottom hangs at {:.2} m", o.bottom()))
            } else {
                None
            }
        }
        _ => None,
    }
}

/// The side of the reference a local point lies on: the face it stands out past the most.
pub fn side_of(reference: &Object, local: [f32; 2]) -> Side {
    let ex = local[0].abs() - reference.size[0] / 2.0;
    let ez = local[1].abs() - reference.size[2] / 2.0;
    match (ex > ez, local[0] >= 0.0, local[1] >= 0.0) {
        (true, true, _) => Side::Right,
        (true, false, _) => Side::Left,
        (false, _, true) => Side::Front,
        (false, _, false) => Side::Back,
    }
}

/// The horizontal gap between two footprints (0 when they touch or overlap).
pub fn box_gap(a: &Object, b: &Object) -> f32 {
    polygon_distance(&a.footprint(), &b.footprint())
}

fn within(gap: f32, (lo, hi): (f32, f32), word: &str, r: &Object) -> Option<String> {
    (gap < lo - 1e-3 || gap > hi + 1e-3).then(|| format!("{gap:.2} m {word} {} (wants {lo:.2}–{hi:.2} m)", r.id))
}

/// Why `o` does not face `target`: its front pointing at the target's centre, or squarely at
/// the face of the target it stands before (a chair at a long table's side), ±20°.
fn faces(o: &Object, target: &Object) -> Option<String> {
    let angle = |f: [f32; 2], d: [f32; 2]| ((f[0] * d[0] + f[1] * d[1]) / d[0].hypot(d[1]).max(1e-6)).clamp(-1.0, 1.0).acos().to_degrees();
    let f = o.front_xz();
    let d = [target.position[0] - o.position[0], target.position[2] - o.position[2]];
    if d[0].hypot(d[1]) < 1e-4 {
        return None;
    }
    let off = angle(f, d);
    // Squarely at a face: the front against the face's inward normal, the seat within its span.
    let local = target.world_to_local_xz([o.position[0], o.position[2]]);
    let side = side_of(target, local);
    let n = side.normal();
    let inward = target.local_to_world_xz([-n[0], -n[1]]);
    let inward = [inward[0] - target.position[0], inward[1] - target.position[2]];
    let (_, h_t) = half_extents(target, side);
    let lateral = if side.along_x() { local[1] } else { local[0] };
    let square = angle(f, inward) <= FACING_TOLERANCE && lateral.abs() <= h_t;
    (off > FACING_TOLERANCE && !square).then(|| format!("faces {off:.0}° away from {}", target.id))
}

#[cfg(test)]
mod tests;
