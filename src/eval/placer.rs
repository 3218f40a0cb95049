//! The `placer` baseline: no model at all. Translate, rotate, scale and remove are applied
//! exactly; an add goes beside its reference on the side its relation names, at the class's
//! median size, on the first free spot (nearest the reference first); a replacement stands at
//! the old centre and yaw at the class's median size. The model editor must beat it on add and
//! replace and equal it on the numeric ops.

use super::Editor;
use crate::data::pairs::EditPair;
use crate::data::sizes::sizes_of;
use crate::ops::place::{place_for_add, standing_y};
use crate::ops::{apply, EditOp, Placement};
use crate::scene::{Category, Object, Scene};

#[derive(Debug, Clone, Default)]
pub struct Placer;

fn median_object(scene: &Scene, category: Category, description: &str) -> Object {
    let size = sizes_of(category).map(|s| s.median).unwrap_or([0.5; 3]);
    Object {
        id: scene.next_id(category),
        category,
        description: description.to_string(),
        asset: None,
        position: [0.0, standing_y(scene, category, size), 0.0],
        size,
        yaw: 0.0,
    }
}

/// The placer's result for `op` on `scene`.
pub fn place(scene: &Scene, op: &EditOp) -> Result<Scene, String> {
    let placement = match op {
        EditOp::Add { category, description, relation, reference, .. } => {
            let r = scene.reference(reference).ok_or_else(|| format!("no object \"{reference}\""))?;
            let proto = median_object(scene, *category, description);
            let spot = place_for_add(scene, &proto, op, &r).ok_or_else(|| format!("no free spot {} {reference}", relation.name()))?;
            Some(Placement::of(&spot))
        }
        EditOp::Replace { target, category, description } => {
            let old = scene.get(target).ok_or_else(|| format!("no object \"{target}\""))?;
            let mut o = median_object(scene, *category, description);
            o.position = [old.position[0], o.position[1], old.position[2]];
            o.yaw = old.yaw;
            Some(Placement::of(&o))
        }
        _ => None,
    };
    apply(scene, op, placement.as_ref()).map(|r| r.scene).map_err(|e| e.to_string())
}

impl Editor for Placer {
    fn name(&self) -> String {
        "placer".into()
    }

    fn edit(&mut self, pair: &EditPair) -> Result<Scene, String> {
        place(&pair.source, &pair.op)
    }
}
