//! Manual edits as data: the UI builds an [`Edit`], [`apply`] turns the current scene into the
//! next one (checked like a loaded file), and the app commits it to the history. Pure. Doors
//! and windows are edited by [`super::opening_edit`].

use super::opening_edit;
use crate::scene::collision::{collides, inside_room};
use crate::scene::{Category, Object, Opening, OpeningKind, Scene, io};

#[derive(Debug, Clone, PartialEq)]
pub enum Edit {
    /// Set an object's box.
    Place { id: String, position: [f32; 3], size: [f32; 3], yaw: f32 },
    Describe { id: String, description: String },
    Recategorize { id: String, category: Category },
    /// Delete an object, or a door or window.
    Delete { id: String },
    Duplicate { id: String },
    /// Add a catalog item near `near` (`[x, z]`), on a free spot when one exists.
    Add { category: Category, description: String, size: [f32; 3], asset: Option<String>, near: [f32; 2] },
    /// Set a door's or window's wall, offset, size, sill, swing and hinge (found by its id).
    SetOpening(Opening),
    /// Add a door or a window where one fits best.
    AddOpening(OpeningKind),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub scene: Scene,
    pub label: String,
    /// The object to select afterwards (`Some(None)` clears the selection).
    pub select: Option<Option<String>>,
}

fn find<'a>(scene: &'a Scene, id: &str) -> Result<(usize, &'a Object), String> {
    scene.index_of(id).map(|i| (i, &scene.objects[i])).ok_or_else(|| match scene.room.opening(id) {
        Some(o) => format!("{id} is a {}: its inspector moves and resizes it, and Add door / Add window add one", o.kind.name()),
        None => format!("no object \"{id}\""),
    })
}

/// Applies an edit; the result passes the same checks as a loaded scene file.
pub fn apply(scene: &Scene, edit: &Edit) -> Result<Outcome, String> {
    let mut next = scene.clone();
    let outcome = match edit {
        Edit::Delete { id } if scene.get(id).is_none() && scene.room.opening(id).is_some() => opening_edit::delete(scene, id)?,
        Edit::SetOpening(o) => opening_edit::set(scene, o)?,
        Edit::AddOpening(kind) => opening_edit::add(scene, *kind)?,
        Edit::Place { id, position, size, yaw } => {
            let (i, o) = find(scene, id)?;
            if !position.iter().chain(size.iter()).all(|v| v.is_finite()) || !yaw.is_finite() {
                return Err("numbers must be finite".into());
            }
            if size.iter().any(|&s| s <= 0.0) {
                return Err("sizes must be positive".into());
            }
            next.objects[i].position = *position;
            next.objects[i].size = *size;
            next.objects[i].yaw = wrap_degrees(*yaw);
            let what = if o.size != *size { "resize" } else if o.yaw != *yaw { "rotate" } else { "move" };
            Outcome { scene: next, label: format!("{what} {id}"), select: None }
        }
        Edit::Describe { id, description } => {
            let (i, _) = find(scene, id)?;
            next.objects[i].description = description.clone();
            Outcome { scene: next, label: format!("describe {id}"), select: None }
        }
        Edit::Recategorize { id, category } => {
            let (i, _) = find(scene, id)?;
            if !scene.room.room_type.allows(*category) {
                return Err(format!("a {} has no {}", scene.room.room_type, category.label()));
            }
            let new_id = next.next_id(*category);
            let o = &mut next.objects[i];
            o.category = *category;
            o.asset = None;
            o.id = new_id.clone();
            Outcome { scene: next, label: format!("make {id} a {}", category.label()), select: Some(Some(new_id)) }
        }
        Edit::Delete { id } => {
            let (i, _) = find(scene, id)?;
            next.objects.remove(i);
            Outcome { scene: next, label: format!("delete {id}"), select: Some(None) }
        }
        Edit::Duplicate { id } => {
            let (_, o) = find(scene, id)?;
            check_room_for_one_more(scene)?;
            let mut copy = o.clone();
            copy.id = scene.next_id(o.category);
            let offsets = [[o.size[0] + 0.1, 0.0], [-(o.size[0] + 0.1), 0.0], [0.0, o.size[2] + 0.1], [0.0, -(o.size[2] + 0.1)], [0.3, 0.3]];
            let placed = offsets.iter().map(|d| {
                let mut c = copy.clone();
                c.position[0] += d[0];
                c.position[2] += d[1];
                c
            });
            let mut chosen = None;
            for c in placed.clone() {
                if inside_room(&scene.room, &c) && !scene.objects.iter().any(|x| collides(x, &c)) {
                    chosen = Some(c);
                    break;
                }
            }
            let c = chosen.unwrap_or_else(|| placed.clone().next_back().expect("offsets"));
            let new_id = c.id.clone();
            next.objects.push(c);
            Outcome { scene: next, label: format!("duplicate {id}"), select: Some(Some(new_id)) }
        }
        Edit::Add { category, description, size, asset, near } => {
            if !scene.room.room_type.allows(*category) {
                return Err(format!("a {} has no {} (allowed: room type's categories)", scene.room.room_type, category.label()));
            }
            check_room_for_one_more(scene)?;
            let id = scene.next_id(*category);
            let y = if category.is_lamp() { scene.room.height() - size[1] / 2.0 - 0.02 } else { size[1] / 2.0 };
            let mut o = Object { id: id.clone(), category: *category, description: description.clone(), asset: asset.clone(), position: [near[0], y, near[1]], size: *size, yaw: 0.0 };
            o.position = free_spot(scene, &o, *near).unwrap_or(o.position);
            next.objects.push(o);
            Outcome { scene: next, label: format!("add {id}"), select: Some(Some(id)) }
        }
    };
    io::validate(&outcome.scene).map_err(|e| e.to_string())?;
    Ok(outcome)
}

pub use crate::scene::wrap_degrees;

fn check_room_for_one_more(scene: &Scene) -> Result<(), String> {
    let max = scene.room.room_type.max_objects();
    if scene.objects.len() >= max {
        return Err(format!("a {} holds at most {max} objects", scene.room.room_type));
    }
    Ok(())
}

/// The position nearest `near` (on a 10 cm grid) where `o` fits inside the room without
/// colliding; lamps only need to stay inside.
pub fn free_spot(scene: &Scene, o: &Object, near: [f32; 2]) -> Option<[f32; 3]> {
    let mut best: Option<(f32, [f32; 3])> = None;
    let (w, d) = (scene.room.size[0], scene.room.size[2]);
    let steps = 60;
    for i in -steps..=steps {
        for j in -steps..=steps {
            let (x, z) = (near[0] + i as f32 * 0.1, near[1] + j as f32 * 0.1);
            if x.abs() > w + 1.0 || z.abs() > d + 1.0 {
                continue;
            }
            let dist = (x - near[0]).powi(2) + (z - near[1]).powi(2);
            if best.is_some_and(|b| dist >= b.0) {
                continue;
            }
            let mut c = o.clone();
            c.position[0] = x;
            c.position[2] = z;
            if inside_room(&scene.room, &c) && (o.category.is_lamp() || !scene.objects.iter().any(|x| collides(x, &c))) {
                best = Some((dist, c.position));
            }
        }
    }
    best.map(|b| b.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bedroom() -> Scene {
        crate::scene::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json")).unwrap()
    }

    #[test]
    fn delete_duplicate_add_and_place() {
        let s = bedroom();
        let n = s.objects.len();
        let out = apply(&s, &Edit::Delete { id: "nightstand-1".into() }).unwrap();
        assert_eq!(out.scene.objects.len(), n - 1);
        assert_eq!(out.select, Some(None));
        let out = apply(&s, &Edit::Duplicate { id: "nightstand-1".into() }).unwrap();
        let new_id = out.select.clone().unwrap().unwrap();
        assert_eq!(new_id, "nightstand-3");
        let copy = out.scene.get(&new_id).unwrap();
        assert!(!out.scene.objects.iter().any(|o| o.id != copy.id && collides(o, copy)));
        let add = Edit::Add { category: Category::Armchair, description: "a chair".into(), size: [0.8, 0.9, 0.8], asset: None, near: [0.0, 0.0] };
        let out = apply(&s, &add).unwrap();
        let a = out.scene.get("armchair-1").unwrap();
        assert!(inside_room(&out.scene.room, a));
        assert!((a.position[1] - 0.45).abs() < 1e-5);
        let bad = Edit::Add { category: Category::DiningTable, description: String::new(), size: [1.0; 3], asset: None, near: [0.0, 0.0] };
        assert!(apply(&s, &bad).is_err());
        let o = s.get("desk-1").unwrap();
        let out = apply(&s, &Edit::Place { id: "desk-1".into(), position: o.position, size: o.size, yaw: 375.0 }).unwrap();
        assert!((out.scene.get("desk-1").unwrap().yaw - 15.0).abs() < 1e-4);
        assert!(apply(&s, &Edit::Place { id: "desk-1".into(), position: o.position, size: [0.0, 1.0, 1.0], yaw: 0.0 }).is_err());
    }
}
