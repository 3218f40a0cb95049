//! Two evaluation splits beside the generated held-out pairs, both judged by the designer's
//! measures rather than IOU:
//!
//! * **forced conflicts**: translate, rotate and scale ops on held-out scenes chosen so that the
//!   exact result collides or leaves the room. The "target" is the source (no collision), so a
//!   result that does the op exactly counts as a new collision; a good editor stops short,
//!   slides or shifts and says so.
//! * **hand-made rooms**: rooms made by hand from real furniture descriptions (not by our
//!   generator, `tests/data/rooms`), with numeric ops whose exact result is free (target: the
//!   exact result) and adds in every relation a real piece fits (target: the source, so only
//!   relation, size, collisions and untouched objects are measured).

use std::path::Path;

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::data::furniture::FurnitureDb;
use crate::data::pairs::EditPair;
use crate::ops::conflict::{exact_numeric, is_free, obstacles, WALL};
use crate::ops::place::{place_in_relation, standing_y};
use crate::ops::{template, Direction, EditOp};
use crate::scene::graph::Relation;
use crate::scene::{Category, Object, RoomType, Scene};

fn pair(id: String, scene: &Scene, op: EditOp, target: Scene, edited: Option<String>) -> EditPair {
    EditPair {
        id,
        room_type: scene.room.room_type,
        source_scene: "split".into(),
        kind: op.kind(),
        command: template(&op, scene),
        op,
        edited,
        source: scene.clone(),
        target,
    }
}

fn movable(o: &Object) -> bool {
    !o.category.is_lamp()
}

/// Numeric ops on `scene` whose exact result hits another object (translates) or anything
/// (rotates, scales): at most one of each kind per scene.
fn conflicts_in(scene: &Scene, rng: &mut ChaCha8Rng) -> Vec<EditOp> {
    let mut order: Vec<usize> = (0..scene.objects.len()).filter(|&i| movable(&scene.objects[i])).collect();
    order.shuffle(rng);
    let blocked = |op: &EditOp, i: usize, need_object: bool| -> bool {
        exact_numeric(scene, op).is_some_and(|e| {
            let obs = obstacles(scene, &e, Some(i));
            !obs.is_empty() && (!need_object || obs.iter().any(|o| o != WALL))
        })
    };
    let mut out = Vec::new();
    let translate = order.iter().find_map(|&i| {
        let id = &scene.objects[i].id;
        Direction::ALL.iter().flat_map(|&d| [0.3f32, 0.5, 0.8].map(move |m| (d, m))).find_map(|(direction, distance)| {
            let op = EditOp::Translate { target: id.clone(), direction, distance };
            blocked(&op, i, true).then_some(op)
        })
    });
    let rotate = order.iter().find_map(|&i| {
        [90.0f32, -90.0, 45.0].into_iter().map(|angle| EditOp::Rotate { target: scene.objects[i].id.clone(), angle }).find(|op| blocked(op, i, false))
    });
    let scale = order.iter().find_map(|&i| {
        [1.5f32, 1.3].into_iter().map(|factor| EditOp::Scale { target: scene.objects[i].id.clone(), factor }).find(|op| blocked(op, i, false))
    });
    out.extend(translate);
    out.extend(rotate);
    out.extend(scale);
    out
}

/// The forced-conflict split: up to `max` ops over the distinct source scenes of `pairs`.
pub fn forced_conflicts(pairs: &[EditPair], max: usize, seed: u64) -> Vec<EditPair> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut seen: Vec<&str> = Vec::new();
    let mut out = Vec::new();
    for p in pairs {
        if seen.contains(&p.source_scene.as_str()) {
            continue;
        }
        seen.push(&p.source_scene);
        for op in conflicts_in(&p.source, &mut rng) {
            if out.len() >= max {
                return out;
            }
            let edited = op.target().map(str::to_string);
            out.push(pair(format!("{}-conflict-{}", p.source_scene, op.kind().name()), &p.source, op, p.source.clone(), edited));
        }
    }
    out
}

/// What a designer adds in each room type, beside existing furniture.
fn add_classes(room: RoomType) -> &'static [Category] {
    use Category::*;
    match room {
        RoomType::Bedroom => &[Nightstand, Chair, Stool, Armchair, Cabinet, Shelf],
        RoomType::LivingRoom => &[Armchair, Stool, RoundEndTable, LoungeChair, CornerSideTable, Bookshelf],
        RoomType::DiningRoom => &[DiningChair, Stool, Cabinet, RoundEndTable, Armchair, WineCabinet],
    }
}

/// Numeric ops whose exact result is free on `scene` (clear of everything, out of the doors'
/// zones, closing no one's way): per object at most one translate (0.3 m), one rotate and one
/// scale.
fn free_numeric_ops(scene: &Scene, rng: &mut ChaCha8Rng) -> Vec<EditOp> {
    let mut out = Vec::new();
    for (i, o) in scene.objects.iter().enumerate().filter(|(_, o)| movable(o)) {
        let usable = |e: &crate::scene::Object| {
            let mut after = scene.clone();
            after.objects[i] = e.clone();
            crate::ops::conflict::cut_off(scene, &after).is_empty()
        };
        let free = |op: &EditOp| exact_numeric(scene, op).is_some_and(|e| is_free(scene, &e, Some(i)) && usable(&e));
        let mut dirs = Direction::ALL.to_vec();
        dirs.shuffle(rng);
        let id = o.id.clone();
        let kinds: [Vec<EditOp>; 3] = [
            dirs.iter().map(|&direction| EditOp::Translate { target: id.clone(), direction, distance: 0.3 }).collect(),
            [90.0f32, -90.0, 45.0, 180.0].iter().map(|&angle| EditOp::Rotate { target: id.clone(), angle }).collect(),
            [1.2f32, 0.8].iter().map(|&factor| EditOp::Scale { target: id.clone(), factor }).collect(),
        ];
        for options in kinds {
            out.extend(options.into_iter().find(|op| free(op)));
        }
    }
    out
}

/// Adds of real pieces in relation to the room's furniture, where the piece fits somewhere on
/// that side: up to `max`.
fn feasible_adds(scene: &Scene, max: usize, rng: &mut ChaCha8Rng) -> Vec<EditOp> {
    let Ok(db) = FurnitureDb::embedded() else { return Vec::new() };
    let relations = [Relation::CloselyLeftOf, Relation::CloselyRightOf, Relation::CloselyInFrontOf, Relation::LeftOf, Relation::RightOf, Relation::InFrontOf];
    let classes = add_classes(scene.room.room_type);
    let mut refs: Vec<&Object> = scene.objects.iter().filter(|o| movable(o)).collect();
    refs.shuffle(rng);
    let mut out = Vec::new();
    for (k, r) in refs.iter().cycle().take(refs.len() * 3).enumerate() {
        if out.len() >= max {
            break;
        }
        let category = classes[rng.random_range(0..classes.len())];
        let relation = relations[(k + rng.random_range(0..2)) % relations.len()];
        let Some(piece) = db.sample(category, rng) else { continue };
        let proto = Object {
            id: scene.next_id(category),
            category,
            description: piece.description.clone(),
            asset: None,
            position: [0.0, standing_y(scene, category, piece.size_m), 0.0],
            size: piece.size_m,
            yaw: 0.0,
        };
        if place_in_relation(scene, &proto, relation, r, None, None, &|_| true).is_some() {
            out.push(EditOp::Add { frame: Default::default(), category, description: piece.description.clone(), relation, reference: r.id.clone() });
        }
    }
    out
}

/// The hand-made-room split: every `*.room.json` of `room` type in `dir`, with the ops above.
pub fn handmade(dir: &Path, room: RoomType, seed: u64) -> Result<Vec<EditPair>, String> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with(".room.json"))
        .collect();
    files.sort();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    for f in files {
        let scene = crate::scene::load(&f).map_err(|e| format!("{}: {e}", f.display()))?;
        if scene.room.room_type != room {
            continue;
        }
        let stem = f.file_name().map(|n| n.to_string_lossy().replace(".room.json", "")).unwrap_or_default();
        for (k, op) in free_numeric_ops(&scene, &mut rng).into_iter().enumerate() {
            let target = crate::ops::apply(&scene, &op, None).map_err(|e| e.to_string())?.scene;
            let edited = op.target().map(str::to_string);
            out.push(pair(format!("{stem}-n{k:02}"), &scene, op, target, edited));
        }
        for (k, op) in feasible_adds(&scene, 8, &mut rng).into_iter().enumerate() {
            let edited = Some(scene.next_id(match &op {
                EditOp::Add { category, .. } => *category,
                _ => unreachable!("adds only"),
            }));
            out.push(pair(format!("{stem}-a{k:02}"), &scene, op, scene.clone(), edited));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rooms_dir() -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/rooms")
    }

    #[test]
    fn handmade_split_has_free_numeric_ops_and_feasible_adds() {
        let pairs = handmade(&rooms_dir(), RoomType::Bedroom, 5).unwrap();
        let numeric = pairs.iter().filter(|p| p.op.kind() != crate::ops::OpKind::Add).count();
        let adds = pairs.len() - numeric;
        assert!(numeric >= 10 && adds >= 8, "{numeric} numeric, {adds} adds");
        for p in &pairs {
            if let Some(t) = p.op.target() {
                let i = p.source.index_of(t).unwrap();
                assert!(is_free(&p.source, &p.target.objects[i], Some(i)), "{}: exact result not free", p.id);
            }
        }
    }

    #[test]
    fn forced_conflicts_collide_exactly() {
        let scene = crate::scene::io::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).unwrap();
        let p = pair("s".into(), &scene, EditOp::Remove { target: scene.objects[0].id.clone() }, scene.clone(), None);
        let split = forced_conflicts(&[EditPair { source_scene: "bedroom".into(), ..p }], 10, 1);
        assert!(!split.is_empty());
        for c in &split {
            let i = c.source.index_of(c.op.target().unwrap()).unwrap();
            let e = exact_numeric(&c.source, &c.op).unwrap();
            assert!(!is_free(&c.source, &e, Some(i)), "{:?}", c.op);
        }
    }
}
