//! Exact geometric application of an op. Only the edited object changes; every other object is
//! copied bit for bit.

use super::{EditOp, OpError, OpKind};
use crate::scene::{Object, Scene};

/// The box (and optionally the asset) chosen for a new or replacing object, by a model, the
/// dataset or the user.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    pub position: [f32; 3],
    pub size: [f32; 3],
    pub yaw: f32,
    pub asset: Option<String>,
}

impl Placement {
    pub fn of(o: &Object) -> Placement {
        Placement { position: o.position, size: o.size, yaw: o.yaw, asset: o.asset.clone() }
    }
}

/// The edited scene and the id of the object the op created or changed (`None` for remove).
#[derive(Debug, Clone, PartialEq)]
pub struct ApplyResult {
    pub scene: Scene,
    pub changed: Option<String>,
}

/// Wraps degrees into (−180, 180].
pub fn wrap_degrees(a: f32) -> f32 {
    let mut r = a.rem_euclid(360.0);
    if r > 180.0 {
        r -= 360.0;
    }
    r
}

/// Applies one op. `placement` is required for add and replace and ignored otherwise.
pub fn apply(scene: &Scene, op: &EditOp, placement: Option<&Placement>) -> Result<ApplyResult, OpError> {
    op.validate(scene)?;
    let mut out = scene.clone();
    let ceiling = scene.room.height();
    let changed = match op {
        EditOp::Translate { target, direction, distance } => {
            let o = out.get_mut(target).expect("validated");
            let v = direction.vector();
            o.position[0] += v[0] * distance;
            o.position[2] += v[1] * distance;
            Some(target.clone())
        }
        EditOp::Rotate { target, angle } => {
            let o = out.get_mut(target).expect("validated");
            o.yaw = wrap_degrees(o.yaw + angle);
            Some(target.clone())
        }
        EditOp::Scale { target, factor } => {
            let o = out.get_mut(target).expect("validated");
            // Things hung from the ceiling stay hung; everything else keeps its bottom in place.
            let hung = (ceiling - o.top()).abs() < 0.01 && o.bottom() > 0.01;
            let (bottom, top) = (o.bottom(), o.top());
            o.size = o.size.map(|s| s * factor);
            o.position[1] = if hung { top - o.size[1] / 2.0 } else { bottom + o.size[1] / 2.0 };
            Some(target.clone())
        }
        EditOp::Replace { target, category, description } => {
            let p = placement.ok_or(OpError::NeedsPlacement(OpKind::Replace))?;
            let i = out.index_of(target).expect("validated");
            let id = if out.objects[i].category == *category { target.clone() } else { out.next_id(*category) };
            out.objects[i] = new_object(id.clone(), *category, description, p);
            Some(id)
        }
        EditOp::Add { category, description, .. } => {
            let p = placement.ok_or(OpError::NeedsPlacement(OpKind::Add))?;
            let id = out.next_id(*category);
            out.objects.push(new_object(id.clone(), *category, description, p));
            Some(id)
        }
        EditOp::Remove { target } => {
            let i = out.index_of(target).expect("validated");
            out.objects.remove(i);
            None
        }
    };
    Ok(ApplyResult { scene: out, changed })
}

fn new_object(id: String, category: crate::scene::Category, description: &str, p: &Placement) -> Object {
    Object {
        id,
        category,
        description: description.to_string(),
        asset: p.asset.clone(),
        position: p.position,
        size: p.size,
        yaw: wrap_degrees(p.yaw),
    }
}

/// Applies ops in order, each to the previous result; `place` supplies boxes for add/replace.
/// On failure returns the index of the failing op and its error.
pub fn apply_all(
    scene: &Scene,
    ops: &[EditOp],
    mut place: impl FnMut(&Scene, &EditOp) -> Option<Placement>,
) -> Result<Scene, (usize, OpError)> {
    let mut cur = scene.clone();
    for (i, op) in ops.iter().enumerate() {
        let p = place(&cur, op);
        cur = apply(&cur, op, p.as_ref()).map_err(|e| (i, e))?.scene;
    }
    Ok(cur)
}
