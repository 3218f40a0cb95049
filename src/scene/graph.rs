//! The scene graph (DESIGN §5): the reference code's `compute_loc_rel`, ten spatial predicates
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
