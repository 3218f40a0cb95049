//! Scenes and ops in the models' slot form, shared by training and editing so both see the
//! same encoding.
//!
//! Slot rules (the models rely on them): source object `o` sits in slot `slots[o]` (a
//! permutation of `0..len`, identity when editing); a target object that keeps its id keeps its
//! slot; a replacement takes the replaced object's slot; an added object takes the first empty
//! slot (`len`), which is also flagged as the op's target so the models know where to put it.

use crate::model::config::EditorConfig;
use crate::model::graph_diffusion::SlotGraph;
use crate::model::layout_diffusion::{BoxNormalizer, BOX_DIM};
use crate::ops::EditOp;
use crate::scene::graph::SceneGraph;
use crate::scene::{Object, Scene};

/// Object → its feature codes (`code_len` indices), e.g. `ObjectCodes::codes`.
pub type CodeFn<'a> = &'a dyn Fn(&Object) -> Vec<u32>;

/// The slot graph of a scene with object `o` in slot `slots[o]`.
pub fn slot_graph(cfg: &EditorConfig, scene: &Scene, slots: &[usize], codes: CodeFn) -> Result<SlotGraph, String> {
    let room = scene.room.room_type;
    let n = cfg.max_nodes;
    if scene.objects.len() > n || slots.iter().any(|&s| s >= n) {
        return Err(format!("{} objects do not fit the model's {n} slots", scene.objects.len()));
    }
    let mut nodes = Vec::with_capacity(scene.objects.len());
    for o in &scene.objects {
        let class = room
            .class_index(o.category)
            .ok_or_else(|| format!("{} is not a {} category", o.category.name(), room.name()))?;
        nodes.push((class as u32, codes(o)));
    }
    Ok(SlotGraph::from_scene_graph(cfg, n, &nodes, &SceneGraph::build(scene), slots))
}

/// Normalised boxes per slot (`None` for empty slots).
pub fn slot_boxes(n: usize, scene: &Scene, slots: &[usize], norm: &BoxNormalizer) -> Vec<Option<[f32; BOX_DIM]>> {
    let mut rows = vec![None; n];
    for (o, &s) in scene.objects.iter().zip(slots) {
        rows[s] = Some(norm.normalize(&BoxNormalizer::raw_box(o)));
    }
    rows
}

/// What each target slot's box is generated relative to (anchored layouts): the source box in
/// the same slot; for the slot an add fills, the reference object's box (an added object is
/// placed relative to it); `None` (zeros) elsewhere.
pub fn slot_anchors(source_rows: &[Option<[f32; BOX_DIM]>], op: &EditOp, source: &Scene, source_slots: &[usize]) -> Vec<Option<[f32; BOX_DIM]>> {
    let mut anchors = source_rows.to_vec();
    if let (EditOp::Add { .. }, (Some(t), Some(r))) = (op, op_target_slots(op, source, source_slots)) {
        if t < anchors.len() {
            anchors[t] = source_rows[r];
        }
    }
    anchors
}

/// Where each target object goes, given the source slots (see the module rules).
pub fn target_slots(source: &Scene, source_slots: &[usize], target: &Scene, op: &EditOp, n: usize) -> Result<Vec<usize>, String> {
    let slot_of = |id: &str| source.index_of(id).map(|i| source_slots[i]);
    let mut used: Vec<bool> = vec![false; n];
    let mut out = vec![usize::MAX; target.objects.len()];
    for (t, o) in target.objects.iter().enumerate() {
        if let Some(s) = slot_of(&o.id) {
            out[t] = s;
            used[s] = true;
        }
    }
    for t in 0..target.objects.len() {
        if out[t] != usize::MAX {
            continue;
        }
        let s = match op {
            EditOp::Replace { target: old, .. } => slot_of(old).filter(|&s| !used[s]),
            _ => (0..n).find(|&s| !used[s] && !source_slots.contains(&s)),
        }
        .ok_or_else(|| format!("no slot for new object {}", target.objects[t].id))?;
        out[t] = s;
        used[s] = true;
    }
    Ok(out)
}

/// The op's target and reference slots: the edited object's, or for add the first empty slot.
pub fn op_target_slots(op: &EditOp, source: &Scene, source_slots: &[usize]) -> (Option<usize>, Option<usize>) {
    let slot_of = |id: &str| source.index_of(id).map(|i| source_slots[i]);
    let target = match op {
        EditOp::Add { .. } => Some(source.objects.len()),
        _ => op.target().and_then(slot_of),
    };
    (target, op.reference().and_then(slot_of))
}

/// Per slot: does the op leave it as it is? True for every source object but the op's target,
/// and for every empty slot but the one an add fills. (The preserve mask of both samplers:
/// nothing appears in or vanishes from a slot the op does not name.)
pub fn untouched_slots(n: usize, source: &Scene, source_slots: &[usize], op: &EditOp) -> Vec<bool> {
    let mut keep = vec![true; n];
    for (o, &s) in source.objects.iter().zip(source_slots) {
        keep[s] = op.target() != Some(o.id.as_str());
    }
    if let (EditOp::Add { .. }, (Some(t), _)) = (op, op_target_slots(op, source, source_slots)) {
        keep[t] = false;
    }
    keep
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ops::{apply, Placement};
    use crate::scene::{Category, RoomType};

    fn bedroom() -> Scene {
        crate::scene::io::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).unwrap()
    }

    #[test]
    fn slots_follow_ids_replacements_and_adds() {
        let s = bedroom();
        let n = 12;
        let slots: Vec<usize> = (0..s.objects.len()).rev().collect();
        let place = Placement { position: [0.0, 0.3, 0.0], size: [0.5, 0.6, 0.5], yaw: 0.0, asset: None };
        let add = EditOp::Add {
            frame: Default::default(),
            category: Category::Nightstand,
            description: String::new(),
            relation: crate::scene::graph::Relation::LeftOf,
            reference: "double_bed-1".into(),
        };
        let t = apply(&s, &add, Some(&place)).unwrap().scene;
        let ts = target_slots(&s, &slots, &t, &add, n).unwrap();
        assert_eq!(&ts[..s.objects.len()], &slots[..]);
        assert_eq!(ts[s.objects.len()], s.objects.len());
        assert_eq!(op_target_slots(&add, &s, &slots).0, Some(s.objects.len()));

        let rep = EditOp::Replace { target: "desk-1".into(), category: Category::Wardrobe, description: String::new() };
        let t = apply(&s, &rep, Some(&place)).unwrap().scene;
        let ts = target_slots(&s, &slots, &t, &rep, n).unwrap();
        let i = s.index_of("desk-1").unwrap();
        assert_eq!(ts[i], slots[i], "the replacement takes the desk's slot");

        let rm = EditOp::Remove { target: "desk-1".into() };
        let keep = untouched_slots(n, &s, &slots, &rm);
        assert!(!keep[slots[i]] && keep.iter().filter(|&&k| k).count() == n - 1);
        let keep = untouched_slots(n, &s, &slots, &add);
        assert_eq!(keep.iter().position(|&k| !k), Some(s.objects.len()), "only the add's slot is free");
    }

    #[test]
    fn graph_and_boxes_fill_the_given_slots() {
        let s = bedroom();
        let cfg = EditorConfig::tiny(RoomType::Bedroom);
        let slots: Vec<usize> = (0..s.objects.len()).collect();
        let g = slot_graph(&cfg, &s, &slots, &|_| vec![1, 2, 3, 4]).unwrap();
        assert!(g.is_consistent(&cfg));
        assert_eq!(g.classes[0], RoomType::Bedroom.class_index(s.objects[0].category).unwrap() as u32);
        assert_eq!(g.classes[s.objects.len()], cfg.node_empty());
        let b = slot_boxes(12, &s, &slots, &BoxNormalizer::for_room(RoomType::Bedroom));
        assert!(b[0].is_some() && b[s.objects.len()].is_none());
        assert!(b[0].unwrap().iter().all(|v| v.abs() <= 1.0 + 1e-4));
    }
}
