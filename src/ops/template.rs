//! The paper's template commands (DESIGN §4), the text the scene editor is trained on.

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
