//! The six atomic edit ops (docs/FORMATS.md, "The op JSON"): their JSON form, validation against a scene, exact
//! geometric application, the paper's template commands, what to do when an exact result is
//! not free ([`conflict`]) and where new objects may stand ([`place`]).

mod apply;
pub mod conflict;
pub mod place;
mod template;

pub use apply::{apply, apply_all, wrap_degrees, ApplyResult, Placement};
pub use template::{mention, template};

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

use crate::scene::graph::Relation;
use crate::scene::{Category, Scene};
use crate::scene::io::short_number;

/// A room-frame direction for `translate`: left = −x, right = +x, front = +z, back = −z.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    Left,
    Right,
    Front,
    Back,
}

impl Direction {
    pub const ALL: [Direction; 4] = [Direction::Left, Direction::Right, Direction::Front, Direction::Back];

    /// The unit `[x, z]` vector.
    pub fn vector(self) -> [f32; 2] {
        match self {
            Direction::Left => [-1.0, 0.0],
            Direction::Right => [1.0, 0.0],
            Direction::Front => [0.0, 1.0],
            Direction::Back => [0.0, -1.0],
        }
    }

    pub fn opposite(self) -> Direction {
        match self {
            Direction::Left => Direction::Right,
            Direction::Right => Direction::Left,
            Direction::Front => Direction::Back,
            Direction::Back => Direction::Front,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Direction::Left => "left",
            Direction::Right => "right",
            Direction::Front => "front",
            Direction::Back => "back",
        }
    }
}

impl fmt::Display for Direction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Direction {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Direction::ALL.iter().copied().find(|d| d.name() == s).ok_or_else(|| format!("unknown direction \"{s}\""))
    }
}

/// The frame an add's relation is read in (docs/FORMATS.md, "The op JSON").
///
/// * `room` (the default, and the scene graph's): left = −x, in front of = +z.
/// * `object`: the reference's own axes, the room's turned with it (its yaw snapped to a
///   quarter turn): "in front of" is the side it faces, "behind" its back, "left of" the side
///   that is the room's left when it stands unturned. A designer's "in front of the desk" is
///   where the chair goes whichever way the desk is turned.
///
/// The models' graph is in the room frame; [`EditOp::room_relation`] converts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Frame {
    #[default]
    Room,
    Object,
}

impl Frame {
    pub fn is_room(&self) -> bool {
        *self == Frame::Room
    }
}

/// The room-frame relation of "subject REL reference" said in the reference's own frame: the
/// horizontal relations turned by its yaw (snapped to a quarter turn); above/below unchanged.
pub fn object_to_room(rel: Relation, reference_yaw: f32) -> Relation {
    use Relation::*;
    let quarter = (wrap_degrees(reference_yaw) / 90.0).round().rem_euclid(4.0) as usize;
    // The four sides counter-clockwise seen from above (+yaw turns front (+z) toward right (+x)).
    let ring = |r: Relation| match r.loose() {
        InFrontOf => Some(0),
        RightOf => Some(1),
        Behind => Some(2),
        LeftOf => Some(3),
        _ => None,
    };
    let Some(k) = ring(rel) else { return rel };
    let turned = [InFrontOf, RightOf, Behind, LeftOf][(k + quarter) % 4];
    if rel.is_close() { turned.closely() } else { turned }
}

/// One atomic edit, grounded to object ids. Serialised as the op JSON of docs/FORMATS.md, "The op JSON".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "op", rename_all = "snake_case", deny_unknown_fields)]
pub enum EditOp {
    Translate { target: String, direction: Direction, distance: f32 },
    Rotate { target: String, angle: f32 },
    Scale { target: String, factor: f32 },
    Replace { target: String, category: Category, description: String },
    Add {
        category: Category,
        description: String,
        relation: Relation,
        reference: String,
        /// Which way the relation's words point: the room's axes, or the reference's own.
        #[serde(default, skip_serializing_if = "Frame::is_room")]
        frame: Frame,
    },
    Remove { target: String },
}

/// The op kinds, for per-kind reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OpKind {
    Translate,
    Rotate,
    Scale,
    Replace,
    Add,
    Remove,
}

impl OpKind {
    pub const ALL: [OpKind; 6] =
        [OpKind::Translate, OpKind::Rotate, OpKind::Scale, OpKind::Replace, OpKind::Add, OpKind::Remove];

    pub fn name(self) -> &'static str {
        match self {
            OpKind::Translate => "translate",
            OpKind::Rotate => "rotate",
            OpKind::Scale => "scale",
            OpKind::Replace => "replace",
            OpKind::Add => "add",
            OpKind::Remove => "remove",
        }
    }
}

impl fmt::Display for OpKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Largest distance (m) and scale factor range an op may carry; beyond them it is a typo.
pub const MAX_DISTANCE: f32 = 20.0;
pub const MIN_FACTOR: f32 = 0.05;
pub const MAX_FACTOR: f32 = 20.0;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OpError {
    #[error("no object with id \"{0}\" in the scene")]
    UnknownId(String),
    #[error("category \"{category}\" is not allowed in a {room}")]
    CategoryNotAllowed { category: Category, room: crate::scene::RoomType },
    #[error("{0}")]
    BadNumber(String),
    #[error("the {0} op needs a box for the new object (position, size, yaw)")]
    NeedsPlacement(OpKind),
    #[error("the room already holds {0} objects, the most this room type allows")]
    RoomFull(usize),
}

impl EditOp {
    pub fn kind(&self) -> OpKind {
        match self {
            EditOp::Translate { .. } => OpKind::Translate,
            EditOp::Rotate { .. } => OpKind::Rotate,
            EditOp::Scale { .. } => OpKind::Scale,
            EditOp::Replace { .. } => OpKind::Replace,
            EditOp::Add { .. } => OpKind::Add,
            EditOp::Remove { .. } => OpKind::Remove,
        }
    }

    /// The id of the object the op changes (`None` for add, whose object does not exist yet).
    pub fn target(&self) -> Option<&str> {
        match self {
            EditOp::Translate { target, .. }
            | EditOp::Rotate { target, .. }
            | EditOp::Scale { target, .. }
            | EditOp::Replace { target, .. }
            | EditOp::Remove { target } => Some(target),
            EditOp::Add { .. } => None,
        }
    }

    /// An add's relation in the room frame (the models' and the scene graph's): as given when
    /// its frame is the room's, else turned with the reference (`reference_yaw`).
    pub fn room_relation(&self, reference_yaw: f32) -> Option<Relation> {
        match self {
            EditOp::Add { relation, frame: Frame::Room, .. } => Some(*relation),
            EditOp::Add { relation, frame: Frame::Object, .. } => Some(object_to_room(*relation, reference_yaw)),
            _ => None,
        }
    }

    /// The op with an object-frame relation turned into the room frame (the form the models
    /// and the graph read); every other op as it is.
    pub fn in_room_frame(&self, scene: &Scene) -> EditOp {
        match self {
            EditOp::Add { reference, frame: Frame::Object, .. } => {
                let yaw = scene.get(reference).map_or(0.0, |r| r.yaw);
                let mut op = self.clone();
                if let EditOp::Add { relation, frame, .. } = &mut op {
                    *relation = object_to_room(*relation, yaw);
                    *frame = Frame::Room;
                }
                op
            }
            _ => self.clone(),
        }
    }

    /// The id the op's location is relative to (add only).
    pub fn reference(&self) -> Option<&str> {
        match self {
            EditOp::Add { reference, .. } => Some(reference),
            _ => None,
        }
    }

    /// Checks the op against a scene: ids exist, categories fit the room, numbers are sane.
    pub fn validate(&self, scene: &Scene) -> Result<(), OpError> {
        if let Some(id) = self.target().filter(|id| scene.get(id).is_none()) {
            return Err(OpError::UnknownId(id.to_string()));
        }
        // A relation's reference may be a door or window as well as an object.
        if let Some(id) = self.reference().filter(|id| scene.reference(id).is_none()) {
            return Err(OpError::UnknownId(id.to_string()));
        }
        let room = scene.room.room_type;
        match self {
            EditOp::Translate { distance, .. } => {
                if !distance.is_finite() || *distance <= 0.0 || *distance > MAX_DISTANCE {
                    return Err(OpError::BadNumber(format!(
                        "translate distance must be in (0, {MAX_DISTANCE}] m, got {}",
                        short_number(*distance)
                    )));
                }
            }
            EditOp::Rotate { angle, .. } => {
                if !angle.is_finite() || angle.abs() > 360.0 || *angle == 0.0 {
                    return Err(OpError::BadNumber(format!("rotate angle must be non-zero within ±360°, got {}", short_number(*angle))));
                }
            }
            EditOp::Scale { factor, .. } => {
                if !factor.is_finite() || *factor < MIN_FACTOR || *factor > MAX_FACTOR || *factor == 1.0 {
                    return Err(OpError::BadNumber(format!(
                        "scale factor must be in [{MIN_FACTOR}, {MAX_FACTOR}] and not 1, got {}",
                        short_number(*factor)
                    )));
                }
            }
            EditOp::Replace { category, .. } | EditOp::Add { category, .. } => {
                if !room.allows(*category) {
                    return Err(OpError::CategoryNotAllowed { category: *category, room });
                }
                if matches!(self, EditOp::Add { .. }) && scene.objects.len() >= room.max_objects() {
                    return Err(OpError::RoomFull(scene.objects.len()));
                }
            }
            EditOp::Remove { .. } => {}
        }
        Ok(())
    }

    /// The op that undoes this one on the edited scene, where it is defined by the op alone
    /// (translate, rotate, scale). The dataset uses it for the reverse direction of a pair.
    pub fn inverse(&self) -> Option<EditOp> {
        match self {
            EditOp::Translate { target, direction, distance } => {
                Some(EditOp::Translate { target: target.clone(), direction: direction.opposite(), distance: *distance })
            }
            EditOp::Rotate { target, angle } => Some(EditOp::Rotate { target: target.clone(), angle: -angle }),
            EditOp::Scale { target, factor } => Some(EditOp::Scale { target: target.clone(), factor: 1.0 / factor }),
            _ => None,
        }
    }
}

/// Ops one command may hold: a designer's command is a handful; each op is a pair of diffusions
/// (about a third of a second), so a long list would run for minutes.
pub const MAX_OPS: usize = 32;

/// Parses an op JSON array (or a single op object) of at most [`MAX_OPS`] ops.
pub fn parse_ops(text: &str) -> Result<Vec<EditOp>, String> {
    crate::scene::io::unique_keys(text).map_err(|e| format!("not valid op JSON: {e}"))?;
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| format!("not valid JSON: {e}"))?;
    let items = match v {
        serde_json::Value::Array(a) => a,
        o @ serde_json::Value::Object(_) => vec![o],
        _ => return Err("expected an array of op objects".into()),
    };
    if items.len() > MAX_OPS {
        return Err(format!("{} ops, more than the limit of {MAX_OPS} per command", items.len()));
    }
    items
        .into_iter()
        .enumerate()
        .map(|(i, item)| serde_json::from_value(item).map_err(|e| format!("[{i}]: {}", crate::scene::io::printable(&e.to_string()))))
        .collect()
}

/// Sorts the ops of one command into the reference order: scale, rotate, translate, then the
/// others in their given order (docs/FORMATS.md, "The op JSON").
pub fn canonical_order(ops: &mut [EditOp]) {
    ops.sort_by_key(|op| match op.kind() {
        OpKind::Scale => 0,
        OpKind::Rotate => 1,
        OpKind::Translate => 2,
        _ => 3,
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn op_json_matches_design_examples() {
        let text = r#"[{"op":"translate","target":"double_bed-1","direction":"left","distance":0.5},
 {"op":"rotate","target":"armchair-2","angle":90},
 {"op":"scale","target":"wardrobe-1","factor":1.2},
 {"op":"replace","target":"double_bed-1","category":"double_bed","description":"a king-size bed with a tufted headboard"},
 {"op":"add","category":"nightstand","description":"a small white nightstand","relation":"left of","reference":"double_bed-1"},
 {"op":"remove","target":"ceiling_lamp-1"}]"#;
        let ops = parse_ops(text).unwrap();
        assert_eq!(ops.len(), 6);
        assert_eq!(
            ops[0],
            EditOp::Translate { target: "double_bed-1".into(), direction: Direction::Left, distance: 0.5 }
        );
        assert_eq!(ops[4].reference(), Some("double_bed-1"));
        let back: Vec<EditOp> = serde_json::from_str(&serde_json::to_string(&ops).unwrap()).unwrap();
        assert_eq!(back, ops);
        let json = serde_json::to_value(&ops[4]).unwrap();
        assert_eq!(json["relation"], "left of");
        assert_eq!(json["op"], "add");
    }

    #[test]
    fn bad_op_json_is_an_error() {
        assert!(parse_ops(r#"[{"op":"fly","target":"a"}]"#).is_err());
        assert!(parse_ops(r#"[{"op":"translate","target":"a","direction":"up","distance":1}]"#).is_err());
        assert!(parse_ops(r#"[{"op":"rotate","target":"a"}]"#).is_err());
        assert!(parse_ops(r#"[{"op":"remove","target":"a","extra":1}]"#).is_err());
        assert!(parse_ops("7").is_err());
    }

    #[test]
    fn object_frame_relations_turn_with_the_reference() {
        use Relation::*;
        // Unturned, the frames agree; a desk facing −z (yaw 180) has its front at room "behind".
        assert_eq!(object_to_room(InFrontOf, 0.0), InFrontOf);
        assert_eq!(object_to_room(InFrontOf, 180.0), Behind);
        assert_eq!(object_to_room(CloselyInFrontOf, -180.0), CloselyBehind);
        // Facing +x (yaw 90): front is right, back is left, its left is the room's front.
        assert_eq!(object_to_room(InFrontOf, 90.0), RightOf);
        assert_eq!(object_to_room(Behind, 90.0), LeftOf);
        assert_eq!(object_to_room(CloselyLeftOf, 90.0), CloselyInFrontOf);
        assert_eq!(object_to_room(RightOf, -90.0), InFrontOf);
        assert_eq!(object_to_room(InFrontOf, 80.0), RightOf, "snapped to the nearest quarter turn");
        assert_eq!(object_to_room(Above, 90.0), Above);
        let op: EditOp = serde_json::from_str(r#"{"op":"add","category":"chair","description":"","relation":"in front of","reference":"desk-1","frame":"object"}"#).unwrap();
        assert_eq!(op.room_relation(180.0), Some(Behind));
        let json = serde_json::to_value(&op).unwrap();
        assert_eq!(json["frame"], "object");
        let room: EditOp = serde_json::from_str(r#"{"op":"add","category":"chair","description":"","relation":"in front of","reference":"desk-1"}"#).unwrap();
        assert_eq!(room.room_relation(180.0), Some(InFrontOf));
        assert!(serde_json::to_value(&room).unwrap().get("frame").is_none(), "the room frame is not written");
    }

    #[test]
    fn canonical_order_is_scale_rotate_translate() {
        let mut ops = vec![
            EditOp::Translate { target: "a".into(), direction: Direction::Left, distance: 1.0 },
            EditOp::Remove { target: "b".into() },
            EditOp::Rotate { target: "a".into(), angle: 90.0 },
            EditOp::Scale { target: "a".into(), factor: 2.0 },
        ];
        canonical_order(&mut ops);
        let kinds: Vec<_> = ops.iter().map(|o| o.kind()).collect();
        assert_eq!(kinds, [OpKind::Scale, OpKind::Rotate, OpKind::Translate, OpKind::Remove]);
    }
}
