//! The scene graph (docs/FORMATS.md, "Relations"): the reference code's `compute_loc_rel`, ten spatial predicates
//! between object pairs, stored for both directions.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

use super::{Object, Scene};

/// A spatial predicate "subject REL object". The order is the model's edge class index; index
/// `k` and `k + 5` are each other's reverse.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Relation {
    #[serde(rename = "above")]
    Above,
    #[serde(rename = "left of")]
    LeftOf,
    #[serde(rename = "in front of")]
    InFrontOf,
    #[serde(rename = "closely left of")]
    CloselyLeftOf,
    #[serde(rename = "closely in front of")]
    CloselyInFrontOf,
    #[serde(rename = "below")]
    Below,
    #[serde(rename = "right of")]
    RightOf,
    #[serde(rename = "behind")]
    Behind,
    #[serde(rename = "closely right of")]
    CloselyRightOf,
    #[serde(rename = "closely behind")]
    CloselyBehind,
}

/// Edge class indices after the ten predicates: no relation, and the diffusion mask token.
pub const EDGE_EMPTY: usize = 10;
pub const EDGE_MASK: usize = 11;

impl Relation {
    pub const ALL: [Relation; 10] = [
        Relation::Above,
        Relation::LeftOf,
        Relation::InFrontOf,
        Relation::CloselyLeftOf,
        Relation::CloselyInFrontOf,
        Relation::Below,
        Relation::RightOf,
        Relation::Behind,
        Relation::CloselyRightOf,
        Relation::CloselyBehind,
    ];

    pub fn index(self) -> usize {
        Relation::ALL.iter().position(|&r| r == self).expect("every relation is in ALL")
    }

    pub fn from_index(i: usize) -> Option<Relation> {
        Relation::ALL.get(i).copied()
    }

    /// "A left of B" ⇔ "B right of A".
    pub fn reverse(self) -> Relation {
        Relation::ALL[(self.index() + 5) % 10]
    }

    pub fn name(self) -> &'static str {
        match self {
            Relation::Above => "above",
            Relation::LeftOf => "left of",
            Relation::InFrontOf => "in front of",
            Relation::CloselyLeftOf => "closely left of",
            Relation::CloselyInFrontOf => "closely in front of",
            Relation::Below => "below",
            Relation::RightOf => "right of",
            Relation::Behind => "behind",
            Relation::CloselyRightOf => "closely right of",
            Relation::CloselyBehind => "closely behind",
        }
    }

    /// The same direction without "closely".
    pub fn loose(self) -> Relation {
        match self {
            Relation::CloselyLeftOf => Relation::LeftOf,
            Relation::CloselyInFrontOf => Relation::InFrontOf,
            Relation::CloselyRightOf => Relation::RightOf,
            Relation::CloselyBehind => Relation::Behind,
            r => r,
        }
    }

    pub fn is_close(self) -> bool {
        self.loose() != self
    }

    /// The same direction with "closely" (above/below as they are).
    pub fn closely(self) -> Relation {
        close(self)
    }
}

impl fmt::Display for Relation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Relation {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Relation::ALL
            .iter()
            .copied()
            .find(|r| r.name() == s)
            .ok_or_else(|| format!("unknown relation \"{s}\""))
    }
}

/// Objects farther apart than this (metres, on the floor) have no edge.
pub const MAX_EDGE_DISTANCE: f32 = 3.0;
/// Closer than this, horizontal relations get the "closely" prefix.
pub const CLOSE_DISTANCE: f32 = 1.0;

/// The relation "a REL b", or `None` when they are too far apart.
pub fn relation(a: &Object, b: &Object) -> Option<Relation> {
    let (ca, cb) = (a.position, b.position);
    let overlapping = b.footprint_contains([ca[0], ca[2]]) || a.footprint_contains([cb[0], cb[2]]);
    if overlapping {
        let delta = ca[1] - cb[1];
        let h = (a.size[1] + b.size[1]) / 2.0;
        if delta >= h || a.category.is_lamp() {
            return Some(Relation::Above);
        }
        if -delta >= h || b.category.is_lamp() {
            return Some(Relation::Below);
        }
    }
    let (dx, dz) = (ca[0] - cb[0], ca[2] - cb[2]);
    let dist = (dx * dx + dz * dz).sqrt();
    if dist > MAX_EDGE_DISTANCE {
        return None;
    }
    let theta = dz.atan2(dx);
    let q = std::f32::consts::FRAC_PI_4;
    let far = if (-q..q).contains(&theta) {
        Relation::RightOf
    } else if (q..3.0 * q).contains(&theta) {
        Relation::InFrontOf
    } else if (-3.0 * q..-q).contains(&theta) {
        Relation::Behind
    } else {
        Relation::LeftOf
    };
    Some(if dist < CLOSE_DISTANCE { close(far) } else { far })
}

fn close(r: Relation) -> Relation {
    match r {
        Relation::LeftOf => Relation::CloselyLeftOf,
        Relation::InFrontOf => Relation::CloselyInFrontOf,
        Relation::RightOf => Relation::CloselyRightOf,
        Relation::Behind => Relation::CloselyBehind,
        r => r,
    }
}

/// Where `o` stands in the numbers a designer reads when choosing between variants:
/// "0.42 m left of desk-1, facing it" (the gap between the footprints to the nearest other
/// piece, the room-frame relation to it, and whether `o`'s front points at it within 30°; a
/// lamp is a reference only for another lamp). `None` when `o` has no other piece within
/// [`MAX_EDGE_DISTANCE`].
pub fn placement_line(scene: &Scene, o: &Object) -> Option<String> {
    let outline = o.footprint();
    let gap = |b: &Object| super::collision::polygon_distance(&outline, &b.footprint());
    let candidates = scene.objects.iter().filter(|b| b.id != o.id && (o.category.is_lamp() || !b.category.is_lamp()));
    let near = candidates.min_by(|a, b| gap(a).total_cmp(&gap(b)))?;
    let rel = relation(o, near)?;
    if matches!(rel, Relation::Above | Relation::Below) {
        let h = (o.position[1] - near.position[1]).abs() - (o.size[1] + near.size[1]) / 2.0;
        return Some(format!("{:.2} m {} {}", h.max(0.0), rel.name(), near.id));
    }
    let (dx, dz) = (near.position[0] - o.position[0], near.position[2] - o.position[2]);
    let d = dx.hypot(dz).max(1e-6);
    let f = o.front_xz();
    let facing = match (f[0] * dx + f[1] * dz) / d {
        c if c >= 30f32.to_radians().cos() => ", facing it",
        c if c <= -(30f32.to_radians().cos()) => ", its back to it",
        _ => "",
    };
    Some(format!("{:.2} m {} {}{facing}", gap(near), rel.loose().name(), near.id))
}

/// One directed edge between object indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Edge {
    pub subject: usize,
    pub relation: Relation,
    pub object: usize,
}

/// The relations of a scene: for `i < j` the computed `relation(i, j)`, and for `j > i` its
/// reverse, so both directions always agree (as the model's mirrored edge matrix does).
#[derive(Debug, Clone, PartialEq)]
pub struct SceneGraph {
    n: usize,
    rel: Vec<Option<Relation>>,
}

impl SceneGraph {
    pub fn build(scene: &Scene) -> SceneGraph {
        let o = &scene.objects;
        let n = o.len();
        let mut rel = vec![None; n * n];
        for i in 0..n {
            for j in i + 1..n {
                if let Some(r) = relation(&o[i], &o[j]) {
                    rel[i * n + j] = Some(r);
                    rel[j * n + i] = Some(r.reverse());
                }
            }
        }
        SceneGraph { n, rel }
    }

    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// "object i REL object j".
    pub fn get(&self, i: usize, j: usize) -> Option<Relation> {
        if i == j { None } else { self.rel[i * self.n + j] }
    }

    /// Every directed edge (both directions), in row order.
    pub fn edges(&self) -> impl Iterator<Item = Edge> + '_ {
        (0..self.n).flat_map(move |i| {
            (0..self.n).filter_map(move |j| self.get(i, j).map(|relation| Edge { subject: i, relation, object: j }))
        })
    }
}

/// The JSON form `{"subject", "relation", "object"}` with object ids (the CLI's `graph --json`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct NamedEdge {
    pub subject: String,
    pub relation: Relation,
    pub object: String,
}

pub fn named_edges(scene: &Scene) -> Vec<NamedEdge> {
    SceneGraph::build(scene)
        .edges()
        .map(|e| NamedEdge {
            subject: scene.objects[e.subject].id.clone(),
            relation: e.relation,
            object: scene.objects[e.object].id.clone(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_placement_line_names_distance_side_and_facing() {
        use crate::scene::{Category, Object, Room, RoomType, Scene};
        let piece = |id: &str, category, x: f32, z: f32, yaw: f32| Object { id: id.into(), category, description: String::new(), asset: None, position: [x, 0.4, z], size: [0.5, 0.8, 0.5], yaw };
        let mut scene = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0));
        scene.objects.push(piece("desk-1", Category::Desk, 0.0, 0.0, 0.0));
        // A chair 0.42 m left (-x) of the desk, edge to edge (both 0.5 m wide), turned to face
        // +x (yaw 90°: front [1, 0]); a pendant lamp nearer to it is no reference.
        let chair = piece("chair-1", Category::DiningChair, -0.92, 0.0, 90.0);
        scene.objects.push(Object { position: [-0.92, 2.4, 0.3], ..piece("pendant_lamp-1", Category::PendantLamp, 0.0, 0.0, 0.0) });
        scene.objects.push(chair.clone());
        assert_eq!(super::placement_line(&scene, &chair).as_deref(), Some("0.42 m left of desk-1, facing it"));
        let turned = Object { yaw: -90.0, ..chair.clone() };
        assert_eq!(super::placement_line(&scene, &turned).as_deref(), Some("0.42 m left of desk-1, its back to it"));
        let far = Object { position: [0.0, 0.4, 3.5], ..chair };
        assert_eq!(super::placement_line(&scene, &far).as_deref(), None, "nothing within 3 m");
    }


    use super::*;
    use crate::scene::{Category, Object, Room, RoomType};

    fn obj(cat: Category, pos: [f32; 3], size: [f32; 3], yaw: f32) -> Object {
        Object { id: cat.name().into(), category: cat, description: String::new(), asset: None, position: pos, size, yaw }
    }

    fn at(x: f32, z: f32) -> Object {
        obj(Category::Cabinet, [x, 0.4, z], [0.4, 0.8, 0.4], 0.0)
    }

    #[test]
    fn horizontal_relations_by_angle_and_distance() {
        let b = at(0.0, 0.0);
        assert_eq!(relation(&at(2.0, 0.0), &b), Some(Relation::RightOf));
        assert_eq!(relation(&at(-2.0, 0.0), &b), Some(Relation::LeftOf));
        assert_eq!(relation(&at(0.0, 2.0), &b), Some(Relation::InFrontOf));
        assert_eq!(relation(&at(0.0, -2.0), &b), Some(Relation::Behind));
        assert_eq!(relation(&at(0.6, 0.0), &b), Some(Relation::CloselyRightOf));
        assert_eq!(relation(&at(-0.6, 0.0), &b), Some(Relation::CloselyLeftOf));
        assert_eq!(relation(&at(0.0, 0.6), &b), Some(Relation::CloselyInFrontOf));
        assert_eq!(relation(&at(0.0, -0.6), &b), Some(Relation::CloselyBehind));
        // Distance thresholds: > 3 m no edge; exactly 1 m is not "closely".
        assert_eq!(relation(&at(3.01, 0.0), &b), None);
        assert_eq!(relation(&at(3.0, 0.0), &b), Some(Relation::RightOf));
        assert_eq!(relation(&at(1.0, 0.0), &b), Some(Relation::RightOf));
        assert_eq!(relation(&at(2.2, 2.2), &b), None); // 3.11 m on the diagonal
    }

    #[test]
    fn sector_boundaries_are_half_open() {
        let b = at(0.0, 0.0);
        // θ = π/4 starts "in front of"; θ = −π/4 starts "right of"; θ = −3π/4 starts "behind";
        // θ = 3π/4 and θ = π are "left of".
        assert_eq!(relation(&at(1.5, 1.5), &b), Some(Relation::InFrontOf));
        assert_eq!(relation(&at(1.5, -1.5), &b), Some(Relation::RightOf));
        assert_eq!(relation(&at(-1.5, -1.5), &b), Some(Relation::Behind));
        assert_eq!(relation(&at(-1.5, 1.5), &b), Some(Relation::LeftOf));
        assert_eq!(relation(&at(-1.5, 0.0), &b), Some(Relation::LeftOf));
        assert_eq!(relation(&at(1.5, 1.4), &b), Some(Relation::RightOf));
        assert_eq!(relation(&at(1.4, 1.5), &b), Some(Relation::InFrontOf));
    }

    #[test]
    fn vertical_relations_need_footprint_overlap() {
        let bed = obj(Category::DoubleBed, [0.0, 0.55, 0.0], [1.9, 1.1, 2.1], 0.0);
        let lamp = obj(Category::PendantLamp, [0.3, 2.5, 0.2], [0.6, 0.5, 0.6], 0.0);
        assert_eq!(relation(&lamp, &bed), Some(Relation::Above));
        assert_eq!(relation(&bed, &lamp), Some(Relation::Below));
        // Stacked exactly: Δ = H counts as above.
        let stand = obj(Category::Nightstand, [2.0, 0.25, 0.0], [0.5, 0.5, 0.4], 0.0);
        let top = obj(Category::Shelf, [2.0, 0.6, 0.0], [0.3, 0.2, 0.3], 0.0);
        assert_eq!(relation(&top, &stand), Some(Relation::Above));
        assert_eq!(relation(&stand, &top), Some(Relation::Below));
        // A lamp is "above" whatever it overlaps, even at the same height.
        let floor_lamp = obj(Category::CeilingLamp, [0.0, 0.55, 0.1], [0.3, 0.3, 0.3], 0.0);
        assert_eq!(relation(&floor_lamp, &bed), Some(Relation::Above));
        assert_eq!(relation(&bed, &floor_lamp), Some(Relation::Below));
        // Overlapping footprints at the same height without lamps fall through to horizontal.
        let table = obj(Category::Table, [0.0, 0.375, 0.0], [1.6, 0.75, 0.9], 0.0);
        let chair = obj(Category::Chair, [0.0, 0.45, 0.3], [0.45, 0.9, 0.5], 180.0);
        assert_eq!(relation(&chair, &table), Some(Relation::CloselyInFrontOf));
        // High above but beside (no footprint overlap): horizontal.
        let lamp_far = obj(Category::PendantLamp, [2.0, 2.5, 0.0], [0.4, 0.4, 0.4], 0.0);
        assert_eq!(relation(&lamp_far, &bed), Some(Relation::RightOf));
    }

    #[test]
    fn footprint_overlap_respects_yaw() {
        // A long object turned 90° covers a point that its unturned footprint misses.
        let long = obj(Category::Wardrobe, [0.0, 1.0, 0.0], [2.0, 2.0, 0.4], 90.0);
        let lamp = obj(Category::Cabinet, [0.0, 2.3, 0.8], [0.2, 0.2, 0.2], 0.0);
        assert_eq!(relation(&lamp, &long), Some(Relation::Above));
        let unturned = obj(Category::Wardrobe, [0.0, 1.0, 0.0], [2.0, 2.0, 0.4], 0.0);
        assert_eq!(relation(&lamp, &unturned), Some(Relation::CloselyInFrontOf));
    }

    #[test]
    fn reverse_pairs_and_graph_mirror() {
        for r in Relation::ALL {
            assert_eq!(r.reverse().reverse(), r);
            assert_ne!(r.reverse(), r);
            assert_eq!(r.name().parse::<Relation>().unwrap(), r);
            assert_eq!(Relation::from_index(r.index()), Some(r));
        }
        assert_eq!(Relation::LeftOf.reverse(), Relation::RightOf);
        assert_eq!(Relation::Above.reverse(), Relation::Below);
        assert_eq!(Relation::CloselyInFrontOf.reverse(), Relation::CloselyBehind);
        let mut scene = crate::scene::Scene::new(Room::rectangle(RoomType::Bedroom, 6.0, 2.8, 6.0));
        for (i, (x, z)) in [(0.0, 0.0), (1.5, 0.2), (-0.5, 1.0), (2.9, 2.9)].into_iter().enumerate() {
            let mut o = at(x, z);
            o.id = format!("cabinet-{}", i + 1);
            scene.objects.push(o);
        }
        let g = SceneGraph::build(&scene);
        for i in 0..4 {
            assert_eq!(g.get(i, i), None);
            for j in 0..4 {
                if i != j {
                    assert_eq!(g.get(i, j).map(Relation::reverse), g.get(j, i));
                }
            }
        }
        assert_eq!(g.get(1, 0), Some(Relation::RightOf));
        assert_eq!(g.get(3, 0), None);
        let named = named_edges(&scene);
        assert_eq!(named.len(), g.edges().count());
        assert!(named.contains(&NamedEdge {
            subject: "cabinet-2".into(),
            relation: Relation::RightOf,
            object: "cabinet-1".into()
        }));
        let json = serde_json::to_value(&named[0]).unwrap();
        assert!(json.get("subject").is_some() && json.get("relation").unwrap().is_string());
    }
}
