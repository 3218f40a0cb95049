//! The paper's template commands (docs/FORMATS.md, "Template commands"), the text the scene editor is trained on.

use super::EditOp;
use crate::scene::graph::relation;
use crate::scene::Scene;

/// How a template names an object: its description, plus a unique neighbour when its category
/// is not unique in the scene ("…, left of the double bed").
pub fn mention(scene: &Scene, id: &str) -> String {
    let Some(o) = scene.get(id) else { return id.to_string() };
    let base = if o.description.trim().is_empty() { format!("the {}", o.label()) } else { o.description.clone() };
    if scene.count(o.category) <= 1 {
        return base;
    }
    let dist2 = |p: &crate::scene::Object| {
        let (dx, dz) = (p.position[0] - o.position[0], p.position[2] - o.position[2]);
        dx * dx + dz * dz
    };
    let anchor = scene
        .objects
        .iter()
        .filter(|p| p.id != o.id && scene.count(p.category) == 1)
        .filter_map(|p| relation(o, p).map(|r| (p, r)))
        .min_by(|a, b| dist2(a.0).total_cmp(&dist2(b.0)));
    match anchor {
        Some((p, r)) => format!("{base}, {} the {}", r.loose(), p.label()),
        None => base,
    }
}

/// Formats a number with at most two decimals and no trailing zeros.
pub fn fmt_num(x: f32) -> String {
    let s = format!("{:.2}", x);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

/// The template command for `op` applied to `scene` (the op's source scene).
pub fn template(op: &EditOp, scene: &Scene) -> String {
    match op {
        EditOp::Translate { target, direction, distance } => format!(
            "Move object towards the {direction} direction for {} meters : {}",
            fmt_num(*distance),
            mention(scene, target)
        ),
        EditOp::Rotate { target, angle } => {
            format!("Rotate object {} degrees : {}", fmt_num(*angle), mention(scene, target))
        }
        EditOp::Scale { target, factor } => format!(
            "{} object by {} times : {}",
            if *factor < 1.0 { "Shrink" } else { "Enlarge" },
            fmt_num(*factor),
            mention(scene, target)
        ),
        EditOp::Replace { target, description, .. } => {
            format!("Replace source with target : {} to {description}", mention(scene, target))
        }
        EditOp::Add { description, relation, reference, .. } => {
            format!("Add object : {description} ; location : {relation} {}", mention(scene, reference))
        }
        EditOp::Remove { target } => format!("Remove object : {}", mention(scene, target)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ops::Direction;
    use crate::scene::graph::Relation;
    use crate::scene::{Category, Object, Room, RoomType};

    fn scene() -> Scene {
        let mut s = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0));
        let mk = |id: &str, cat, x: f32, desc: &str| Object {
            id: id.into(),
            category: cat,
            description: desc.into(),
            asset: None,
            position: [x, 0.3, -1.5],
            size: [0.5, 0.6, 0.4],
            yaw: 0.0,
        };
        s.objects.push(mk("double_bed-1", Category::DoubleBed, 0.0, "a wooden double bed"));
        s.objects.push(mk("nightstand-1", Category::Nightstand, -1.3, "a white nightstand"));
        s.objects.push(mk("nightstand-2", Category::Nightstand, 1.3, "a white nightstand"));
        s
    }

    #[test]
    fn templates_follow_the_paper() {
        let s = scene();
        let t = |op: EditOp| template(&op, &s);
        assert_eq!(
            t(EditOp::Translate { target: "double_bed-1".into(), direction: Direction::Left, distance: 0.5 }),
            "Move object towards the left direction for 0.5 meters : a wooden double bed"
        );
        assert_eq!(t(EditOp::Rotate { target: "double_bed-1".into(), angle: 90.0 }), "Rotate object 90 degrees : a wooden double bed");
        assert_eq!(
            t(EditOp::Scale { target: "double_bed-1".into(), factor: 0.75 }),
            "Shrink object by 0.75 times : a wooden double bed"
        );
        assert_eq!(
            t(EditOp::Scale { target: "double_bed-1".into(), factor: 1.2 }),
            "Enlarge object by 1.2 times : a wooden double bed"
        );
        assert_eq!(
            t(EditOp::Replace { target: "double_bed-1".into(), category: Category::DoubleBed, description: "a king bed".into() }),
            "Replace source with target : a wooden double bed to a king bed"
        );
        assert_eq!(
            t(EditOp::Add {
            frame: Default::default(),
                category: Category::Wardrobe,
                description: "a tall wardrobe".into(),
                relation: Relation::RightOf,
                reference: "double_bed-1".into()
            }),
            "Add object : a tall wardrobe ; location : right of a wooden double bed"
        );
        assert_eq!(t(EditOp::Remove { target: "double_bed-1".into() }), "Remove object : a wooden double bed");
    }

    #[test]
    fn non_unique_objects_are_named_by_a_unique_neighbour() {
        let s = scene();
        assert_eq!(mention(&s, "nightstand-1"), "a white nightstand, left of the double bed");
        assert_eq!(mention(&s, "nightstand-2"), "a white nightstand, right of the double bed");
        assert_eq!(fmt_num(1.0), "1");
        assert_eq!(fmt_num(0.1 + 0.2), "0.3");
        assert_eq!(fmt_num(-0.001), "0");
    }
}
