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
