//! EditRoom-DB edit pairs (TRAINING.md, "Data"; the paper's appendix): for a room, edits of the six atomic
//! kinds, each collision-checked, each in both directions.
//!
//! * translate 0.1–1.5 m in 0.1 m steps along ±x/±z; the reverse moves back the other way;
//! * rotate 15–180° in 15° steps, either sign; the reverse turns back by the negative angle;
//! * scale by 0.5–0.8 or 1.2–1.5 (0.05 steps); the reverse scales by 1/f;
//! * replace by a real piece of the same class with another caption and size (footprint centre
//!   kept, floor pieces on the floor, lamps at the ceiling); the reverse replaces back;
//! * remove an object; the reverse adds it back, located by its relation to a neighbour it has
//!   a scene-graph edge with.
//!
//! Every target is exactly `ops::apply(source, op, placement)`: `None` for translate, rotate,
//! scale and remove; the new object's true box for add and replace. Every target is free of
//! collisions with every object inside the room; edits that break this are resampled.

use rand::Rng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde_json::{Map, Value};

use super::furniture::FurnitureDb;
use super::room_gen::size_window;
use crate::ops::{self, Direction, EditOp, OpKind, Placement};
use crate::scene::collision::{collisions, out_of_room};
use crate::scene::graph::relation;
use crate::scene::{Category, RoomType, Scene};

/// Pairs per scene when the options leave it open; defined with the options, named here too.
pub use super::manifest::DEFAULT_PAIRS_PER_SCENE;

/// The kinds of forward edit, in the order a scene's edits cycle through them.
const EDIT_CYCLE: [OpKind; 6] =
    [OpKind::Translate, OpKind::Rotate, OpKind::Scale, OpKind::Replace, OpKind::Remove, OpKind::Remove];

/// Parameter draws (direction and distance, angle, factor) per object before trying the next one.
const DRAWS_PER_OBJECT: usize = 12;

/// One training example: a command, the op it means, and the scenes before and after.
#[derive(Debug, Clone, PartialEq)]
pub struct EditPair {
    /// `{source_scene}-e{NN}-{fwd|rev}`: edit NN of the scene, forward or reverse direction.
    pub id: String,
    pub room_type: RoomType,
    /// The stem of the scene file the pair derives from (`scene-00042`).
    pub source_scene: String,
    pub kind: OpKind,
    pub op: EditOp,
    /// The paper's template command for `op` on `source`.
    pub command: String,
    /// The object the op changes: the edited or added object's id in `target`, or for remove
    /// the removed object's id in `source`.
    pub edited: Option<String>,
    pub source: Scene,
    pub target: Scene,
}

impl EditPair {
    /// The JSON object of one `pairs.jsonl` line.
    pub fn to_json(&self) -> Value {
        let mut m = Map::new();
        m.insert("id".into(), Value::from(self.id.clone()));
        m.insert("room_type".into(), serde_json::to_value(self.room_type).expect("serialises"));
        m.insert("source_scene".into(), Value::from(self.source_scene.clone()));
        m.insert("kind".into(), serde_json::to_value(self.kind).expect("serialises"));
        m.insert("op".into(), serde_json::to_value(&self.op).expect("serialises"));
        m.insert("command".into(), Value::from(self.command.clone()));
        m.insert("edited".into(), self.edited.clone().map_or(Value::Null, Value::from));
        m.insert("source".into(), crate::scene::io::to_value(&self.source));
        m.insert("target".into(), crate::scene::io::to_value(&self.target));
        Value::Object(m)
    }

    /// Reads a `pairs.jsonl` object back, validating both scenes like scene files.
    pub fn from_json(v: &Value) -> Result<EditPair, String> {
        let m = v.as_object().ok_or("expected a JSON object")?;
        let allowed = ["id", "room_type", "source_scene", "kind", "op", "command", "edited", "source", "target"];
        if let Some(k) = m.keys().find(|k| !allowed.contains(&k.as_str())) {
            return Err(format!("unknown field \"{k}\""));
        }
        let field = |k: &str| m.get(k).ok_or_else(|| format!("missing field \"{k}\""));
        let string = |k: &str| -> Result<String, String> {
            field(k)?.as_str().map(str::to_string).ok_or_else(|| format!("\"{k}\" must be a string"))
        };
        let room_type: RoomType = serde_json::from_value(field("room_type")?.clone()).map_err(|e| format!("room_type: {e}"))?;
        let kind: OpKind = serde_json::from_value(field("kind")?.clone()).map_err(|e| format!("kind: {e}"))?;
        let op: EditOp = serde_json::from_value(field("op")?.clone()).map_err(|e| format!("op: {e}"))?;
        if op.kind() != kind {
            return Err(format!("kind \"{kind}\" but the op is a {}", op.kind()));
        }
        let edited = match m.get("edited") {
            None | Some(Value::Null) => None,
            Some(Value::String(s)) => Some(s.clone()),
            Some(_) => return Err("\"edited\" must be a string or null".into()),
        };
        let source = crate::scene::io::from_value(field("source")?).map_err(|e| format!("source: {e}"))?;
        let target = crate::scene::io::from_value(field("target")?).map_err(|e| format!("target: {e}"))?;
        if source.room.room_type != room_type || target.room.room_type != room_type {
            return Err(format!("room_type \"{room_type}\" differs from the scenes' room type"));
        }
        Ok(EditPair {
            id: string("id")?,
            room_type,
            source_scene: string("source_scene")?,
            kind,
            op,
            command: string("command")?,
            edited,
            source,
            target,
        })
    }
}

/// One direction of an edit: the op, the box it needs, and what applying it gives.
struct Step {
    op: EditOp,
    edited: Option<String>,
    target: Scene,
}

/// Whether a scene is a fit target: no collision, nothing outside the room.
fn valid(scene: &Scene) -> bool {
    collisions(scene).is_empty() && out_of_room(scene).is_empty()
}

fn apply(source: &Scene, op: EditOp, placement: Option<&Placement>) -> Option<Step> {
    let r = ops::apply(source, &op, placement).ok()?;
    if !valid(&r.scene) {
        return None;
    }
    let edited = match &op {
        EditOp::Remove { target } => Some(target.clone()),
        _ => r.changed,
    };
    Some(Step { op, edited, target: r.scene })
}

/// Up to `n_pairs` edit pairs of `scene` (rounded down to an even count: every edit gives its
/// forward and reverse pair, adjacent). Fewer when the room offers too few valid edits.
pub fn edit_pairs(scene: &Scene, stem: &str, n_pairs: usize, db: &FurnitureDb, rng: &mut ChaCha8Rng) -> Vec<EditPair> {
    let edits = n_pairs / 2;
    let mut out = Vec::with_capacity(edits * 2);
    let mut used: Vec<(OpKind, String)> = Vec::new();
    let mut edits_of = vec![0usize; scene.objects.len()];
    let mut k = 0usize;
    let mut misses = 0usize;
    while out.len() / 2 < edits && misses < EDIT_CYCLE.len() {
        let kind = EDIT_CYCLE[k % EDIT_CYCLE.len()];
        k += 1;
        let Some((fwd, rev)) = edit(kind, scene, db, rng, &used, &edits_of) else {
            misses += 1;
            continue;
        };
        misses = 0;
        let key = fwd.op.target().map(str::to_string).unwrap_or_default();
        if let Some(i) = scene.index_of(&key) {
            edits_of[i] += 1;
        }
        used.push((kind, key));
        let e = out.len() / 2;
        let make = |step: Step, source: &Scene, dir: &str| EditPair {
            id: format!("{stem}-e{e:02}-{dir}"),
            room_type: scene.room.room_type,
            source_scene: stem.to_string(),
            kind: step.op.kind(),
            command: ops::template(&step.op, source),
            op: step.op,
            edited: step.edited,
            source: source.clone(),
            target: step.target,
        };
        let fwd_target = fwd.target.clone();
        out.push(make(fwd, scene, "fwd"));
        out.push(make(rev, &fwd_target, "rev"));
    }
    out
}

/// A forward edit of `kind` and its reverse, both valid, or `None` when none was found. Objects
/// are tried in random order, the least edited so far first, each with a few parameter draws,
/// so edits spread over the room instead of piling on the pieces that are easiest to move
/// (lamps hang free; a wardrobe against a wall can move only away from it).
fn edit(
    kind: OpKind,
    scene: &Scene,
    db: &FurnitureDb,
    rng: &mut ChaCha8Rng,
    used: &[(OpKind, String)],
    edits_of: &[usize],
) -> Option<(Step, Step)> {
    let mut order: Vec<usize> = (0..scene.objects.len()).collect();
    order.shuffle(rng);
    order.sort_by_key(|&i| edits_of[i]);
    let draws = match kind {
        OpKind::Remove | OpKind::Add => 1,
        OpKind::Replace => 6,
        _ => DRAWS_PER_OBJECT,
    };
    for i in order {
        let o = &scene.objects[i];
        if used.iter().any(|(k, id)| *k == kind && *id == o.id) {
            continue;
        }
        for _ in 0..draws {
            let target = o.id.clone();
            let found = match kind {
                OpKind::Translate => {
                    let direction = Direction::ALL[rng.random_range(0..4)];
                    let distance = rng.random_range(1..=15u32) as f32 / 10.0;
                    invertible(scene, EditOp::Translate { target, direction, distance })
                }
                OpKind::Rotate => {
                    let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                    let angle = sign * (15 * rng.random_range(1..=12u32)) as f32;
                    invertible(scene, EditOp::Rotate { target, angle })
                }
                OpKind::Scale => {
                    let steps: [u32; 14] = [10, 11, 12, 13, 14, 15, 16, 24, 25, 26, 27, 28, 29, 30];
                    let factor = steps[rng.random_range(0..steps.len())] as f32 / 20.0;
                    invertible(scene, EditOp::Scale { target, factor })
                }
                OpKind::Replace => replace(scene, i, db, rng),
                OpKind::Remove | OpKind::Add => remove(scene, i),
            };
            if found.is_some() {
                return found;
            }
        }
    }
    None
}

fn invertible(scene: &Scene, op: EditOp) -> Option<(Step, Step)> {
    let inverse = op.inverse()?;
    let fwd = apply(scene, op, None)?;
    let rev = apply(&fwd.target, inverse, None)?;
    Some((fwd, rev))
}

fn replace(scene: &Scene, i: usize, db: &FurnitureDb, rng: &mut ChaCha8Rng) -> Option<(Step, Step)> {
    let o = &scene.objects[i];
    let h = scene.room.height();
    let hung = o.category.is_lamp() || ((h - o.top()).abs() < 0.01 && o.bottom() > 0.01);
    let win = size_window(scene.room.room_type, o.category);
    // A lamp never comes to hang lower than the old one or the headroom.
    let lowest = o.bottom().min(1.9);
    let item = db.sample_where(o.category, rng, |c| {
        win.fits(c.size_m) && c.description != o.description && c.size_m != o.size && (!hung || h - c.size_m[1] >= lowest)
    })?;
    let s = item.size_m;
    let y = if hung { h - s[1] / 2.0 } else { o.bottom() + s[1] / 2.0 };
    let placement = Placement { position: [o.position[0], y, o.position[2]], size: s, yaw: o.yaw, asset: None };
    let op = EditOp::Replace { target: o.id.clone(), category: o.category, description: item.description.clone() };
    let fwd = apply(scene, op, Some(&placement))?;
    let back = EditOp::Replace {
        target: fwd.edited.clone().unwrap_or_else(|| o.id.clone()),
        category: o.category,
        description: o.description.clone(),
    };
    let rev = apply(&fwd.target, back, Some(&Placement::of(o)))?;
    Some((fwd, rev))
}

fn is_bed(c: Category) -> bool {
    matches!(c, Category::DoubleBed | Category::SingleBed | Category::KidsBed)
}

fn remove(scene: &Scene, i: usize) -> Option<(Step, Step)> {
    let o = &scene.objects[i];
    // Both scenes keep the room filters: at least three objects, and a bedroom keeps a bed.
    if scene.objects.len() < 4 {
        return None;
    }
    if scene.room.room_type == RoomType::Bedroom && is_bed(o.category) && scene.objects.iter().filter(|p| is_bed(p.category)).count() == 1 {
        return None;
    }
    let fwd = apply(scene, EditOp::Remove { target: o.id.clone() }, None)?;
    // The add direction locates the object by its nearest neighbour with an edge, preferring
    // furniture to lamps as the reference.
    let dist2 = |p: &crate::scene::Object| {
        let (dx, dz) = (p.position[0] - o.position[0], p.position[2] - o.position[2]);
        dx * dx + dz * dz
    };
    let (reference, rel) = fwd
        .target
        .objects
        .iter()
        .filter_map(|p| relation(o, p).map(|r| (p, r)))
        .min_by(|a, b| (a.0.category.is_lamp(), dist2(a.0)).partial_cmp(&(b.0.category.is_lamp(), dist2(b.0))).expect("finite"))?;
    let add = EditOp::Add {
            frame: Default::default(),
        category: o.category,
        description: o.description.clone(),
        relation: rel,
        reference: reference.id.clone(),
    };
    let rev = apply(&fwd.target, add, Some(&Placement::of(o)))?;
    Some((fwd, rev))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::room_gen::{generate_rooms, scene_rng};
    use crate::scene::Object;

    fn batch() -> Vec<(Scene, Vec<EditPair>)> {
        let db = FurnitureDb::embedded().unwrap();
        let mut out = Vec::new();
        for (rt, n) in [(RoomType::Bedroom, 40), (RoomType::LivingRoom, 15), (RoomType::DiningRoom, 15)] {
            for (i, s) in generate_rooms(rt, n, 77).unwrap().into_iter().enumerate() {
                let stem = format!("{rt}-{i:05}");
                let pairs = edit_pairs(&s, &stem, DEFAULT_PAIRS_PER_SCENE, db, &mut scene_rng(99, i));
                out.push((s, pairs));
            }
        }
        out
    }

    /// The box `apply` needs for add/replace: the edited object's true box in the target.
    fn placement_of(p: &EditPair) -> Option<Placement> {
        match p.op {
            EditOp::Add { .. } | EditOp::Replace { .. } => Some(Placement::of(p.target.get(p.edited.as_ref()?)?)),
            _ => None,
        }
    }

    fn same_objects_by_id(a: &Scene, b: &Scene) -> bool {
        let mut x: Vec<&Object> = a.objects.iter().collect();
        let mut y: Vec<&Object> = b.objects.iter().collect();
        x.sort_by(|p, q| p.id.cmp(&q.id));
        y.sort_by(|p, q| p.id.cmp(&q.id));
        x == y
    }

    fn close(a: &Scene, b: &Scene) -> bool {
        a.objects.len() == b.objects.len()
            && a.objects.iter().zip(&b.objects).all(|(p, q)| {
                p.id == q.id
                    && p.description == q.description
                    && (0..3).all(|k| (p.position[k] - q.position[k]).abs() < 1e-4 && (p.size[k] - q.size[k]).abs() < 1e-4)
                    && crate::data::wrap_degrees(p.yaw - q.yaw).abs() < 1e-3
            })
    }

    #[test]
    fn pairs_are_exact_valid_and_come_in_both_directions() {
        let batch = batch();
        let mut kinds = std::collections::BTreeMap::new();
        let mut total = 0;
        for (scene, pairs) in &batch {
            assert!(pairs.len() >= 8, "only {} pairs", pairs.len());
            assert_eq!(pairs.len() % 2, 0);
            for p in pairs {
                total += 1;
                *kinds.entry(p.kind).or_insert(0) += 1;
                assert_eq!(p.kind, p.op.kind());
                // Applying the op to the source reproduces the target bit for bit.
                let got = ops::apply(&p.source, &p.op, placement_of(p).as_ref()).unwrap();
                assert_eq!(got.scene, p.target, "{}", p.id);
                assert!(valid(&p.target), "{}: target collides or leaves the room", p.id);
                assert_eq!(p.command, ops::template(&p.op, &p.source));
                // Untouched objects are bit-identical.
                let edited = p.edited.as_deref().unwrap();
                for o in p.source.objects.iter().filter(|o| o.id != edited) {
                    assert_eq!(p.target.get(&o.id), Some(o), "{}: {} changed", p.id, o.id);
                }
                let changed = p.target.objects.iter().filter(|o| p.source.get(&o.id) != Some(*o)).count();
                assert_eq!(changed, usize::from(p.kind != OpKind::Remove), "{}", p.id);
            }
            for w in pairs.chunks(2) {
                let (f, r) = (&w[0], &w[1]);
                assert_eq!(&f.source, scene);
                assert!(f.id.ends_with("-fwd") && r.id.ends_with("-rev") && f.id[..f.id.len() - 4] == r.id[..r.id.len() - 4]);
                assert_eq!(r.source, f.target, "{}", r.id);
                match (&f.op, &r.op) {
                    (EditOp::Translate { target: a, direction: d, distance: x }, EditOp::Translate { target: b, direction: e, distance: y }) => {
                        assert!(a == b && *e == d.opposite() && x == y);
                        assert!((1..=15).any(|k| *x == k as f32 / 10.0));
                        assert!(close(&r.target, &f.source));
                    }
                    (EditOp::Rotate { target: a, angle: x }, EditOp::Rotate { target: b, angle: y }) => {
                        assert!(a == b && *y == -x && x.abs() <= 180.0 && *x % 15.0 == 0.0);
                        assert!(close(&r.target, &f.source));
                    }
                    (EditOp::Scale { target: a, factor: x }, EditOp::Scale { target: b, factor: y }) => {
                        assert!(a == b && *y == 1.0 / x);
                        assert!((0.5..=0.8).contains(x) || (1.2..=1.5).contains(x), "factor {x}");
                        assert!(close(&r.target, &f.source));
                    }
                    (EditOp::Replace { target: a, description: x, .. }, EditOp::Replace { target: b, description: y, .. }) => {
                        let old = f.source.get(a).unwrap();
                        assert!(a == b && *y == old.description && x != y);
                        assert_ne!(f.target.get(a).unwrap().size, old.size);
                        // Replace back restores the room exactly.
                        assert_eq!(r.target, f.source);
                    }
                    (EditOp::Remove { target: a }, EditOp::Add { category, relation: rel, reference, .. }) => {
                        let removed = f.source.get(a).unwrap();
                        assert_eq!(*category, removed.category);
                        let added = r.target.get(r.edited.as_deref().unwrap()).unwrap();
                        assert_eq!(added, removed);
                        let reference = r.target.get(reference).unwrap();
                        assert_eq!(relation(added, reference), Some(*rel));
                        assert!(same_objects_by_id(&r.target, &f.source));
                    }
                    (a, b) => panic!("unexpected pair of ops {a:?} / {b:?}"),
                }
            }
        }
        for k in OpKind::ALL {
            assert!(kinds.get(&k).copied().unwrap_or(0) * 12 > total / 2, "{k}: {kinds:?}");
        }
        // Edits spread over the room rather than piling on the easiest piece.
        for (scene, pairs) in batch.iter().filter(|(s, _)| s.objects.len() >= 6) {
            let mut ids: Vec<&str> = pairs.iter().step_by(2).filter_map(|p| p.op.target()).collect();
            ids.sort();
            ids.dedup();
            assert!(ids.len() >= 4, "{} edits touch only {ids:?}", scene.objects.len());
        }
    }

    #[test]
    fn lamps_stay_at_the_ceiling_and_floor_pieces_on_the_floor_after_replace() {
        for (_, pairs) in batch() {
            for p in pairs.iter().filter(|p| p.kind == OpKind::Replace) {
                let o = p.target.get(p.edited.as_deref().unwrap()).unwrap();
                if o.category.is_lamp() {
                    assert!((o.top() - p.target.room.height()).abs() < 1e-3);
                } else {
                    assert!(o.bottom().abs() < 1e-3, "{}: bottom {}", p.id, o.bottom());
                }
            }
        }
    }

    #[test]
    fn same_seed_same_pairs_and_json_round_trip() {
        let db = FurnitureDb::embedded().unwrap();
        let s = &generate_rooms(RoomType::Bedroom, 3, 1).unwrap()[2];
        let a = edit_pairs(s, "scene-00002", 12, db, &mut scene_rng(4, 2));
        let b = edit_pairs(s, "scene-00002", 12, db, &mut scene_rng(4, 2));
        assert_eq!(a, b);
        let c = edit_pairs(s, "scene-00002", 12, db, &mut scene_rng(5, 2));
        assert_ne!(a, c);
        for p in &a {
            let text = serde_json::to_string(&p.to_json()).unwrap();
            let back = EditPair::from_json(&serde_json::from_str(&text).unwrap()).unwrap();
            assert_eq!(&back, p);
        }
        let mut bad = a[0].to_json();
        bad["kind"] = Value::from("rotate");
        assert!(EditPair::from_json(&bad).is_err() || a[0].kind == OpKind::Rotate);
        let mut bad = a[0].to_json();
        bad["source"]["version"] = Value::from(9);
        assert!(EditPair::from_json(&bad).unwrap_err().contains("version"));
    }
}
