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

pub use crate::scene::wrap_degrees;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ops::Direction;
    use crate::scene::{Category, Room, RoomType};

    fn scene() -> Scene {
        let mut s = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0));
        let mk = |id: &str, cat, pos, size, yaw| Object {
            id: String::from(id),
            category: cat,
            description: format!("a {id}"),
            asset: None,
            position: pos,
            size,
            yaw,
        };
        s.objects.push(mk("double_bed-1", Category::DoubleBed, [0.0, 0.55, -0.9], [1.9, 1.1, 2.1], 0.0));
        s.objects.push(mk("wardrobe-1", Category::Wardrobe, [-1.7, 1.1, 0.5], [1.5, 2.2, 0.6], 90.0));
        s.objects.push(mk("pendant_lamp-1", Category::PendantLamp, [0.0, 2.55, -0.9], [0.6, 0.5, 0.6], 0.0));
        s
    }

    fn untouched_identical(a: &Scene, b: &Scene, except: &str) {
        for o in &a.objects {
            if o.id != except {
                assert_eq!(Some(o), b.get(&o.id), "{} changed", o.id);
            }
        }
    }

    #[test]
    fn translate_rotate_scale_are_exact_and_touch_only_the_target() {
        let s = scene();
        let t = EditOp::Translate { target: "double_bed-1".into(), direction: Direction::Left, distance: 0.5 };
        let r = apply(&s, &t, None).unwrap();
        assert_eq!(r.scene.get("double_bed-1").unwrap().position, [-0.5, 0.55, -0.9]);
        assert_eq!(r.changed.as_deref(), Some("double_bed-1"));
        untouched_identical(&s, &r.scene, "double_bed-1");
        let t = EditOp::Translate { target: "double_bed-1".into(), direction: Direction::Front, distance: 0.25 };
        assert_eq!(apply(&s, &t, None).unwrap().scene.objects[0].position, [0.0, 0.55, -0.65]);

        let rot = EditOp::Rotate { target: "wardrobe-1".into(), angle: 120.0 };
        let r = apply(&s, &rot, None).unwrap();
        assert_eq!(r.scene.get("wardrobe-1").unwrap().yaw, -150.0);
        untouched_identical(&s, &r.scene, "wardrobe-1");

        let sc = EditOp::Scale { target: "double_bed-1".into(), factor: 1.2 };
        let b = apply(&s, &sc, None).unwrap().scene.objects[0].clone();
        assert!((b.size[0] - 2.28).abs() < 1e-6 && (b.size[1] - 1.32).abs() < 1e-6);
        assert!(b.bottom().abs() < 1e-6, "a floor object stays on the floor");
        let lamp = apply(&s, &EditOp::Scale { target: "pendant_lamp-1".into(), factor: 0.5 }, None)
            .unwrap()
            .scene
            .objects[2]
            .clone();
        assert!((lamp.top() - 2.8).abs() < 1e-5, "a hung lamp stays at the ceiling");
    }

    #[test]
    fn inverse_ops_restore_the_source() {
        let s = scene();
        for op in [
            EditOp::Translate { target: "wardrobe-1".into(), direction: Direction::Back, distance: 0.3 },
            EditOp::Rotate { target: "wardrobe-1".into(), angle: -45.0 },
            EditOp::Scale { target: "wardrobe-1".into(), factor: 0.8 },
        ] {
            let there = apply(&s, &op, None).unwrap().scene;
            let back = apply(&there, &op.inverse().unwrap(), None).unwrap().scene;
            let (a, b) = (s.get("wardrobe-1").unwrap(), back.get("wardrobe-1").unwrap());
            for k in 0..3 {
                assert!((a.position[k] - b.position[k]).abs() < 1e-5 && (a.size[k] - b.size[k]).abs() < 1e-5);
            }
            assert!((a.yaw - b.yaw).abs() < 1e-4);
        }
    }

    #[test]
    fn add_replace_remove() {
        let s = scene();
        let p = Placement { position: [1.3, 0.25, -1.7], size: [0.5, 0.5, 0.4], yaw: 370.0, asset: Some("x".into()) };
        let add = EditOp::Add {
            frame: Default::default(),
            category: Category::Nightstand,
            description: "a small white nightstand".into(),
            relation: crate::scene::graph::Relation::RightOf,
            reference: "double_bed-1".into(),
        };
        assert_eq!(apply(&s, &add, None), Err(OpError::NeedsPlacement(OpKind::Add)));
        let r = apply(&s, &add, Some(&p)).unwrap();
        assert_eq!(r.changed.as_deref(), Some("nightstand-1"));
        let n = r.scene.get("nightstand-1").unwrap();
        assert_eq!((n.yaw, n.asset.as_deref(), n.description.as_str()), (10.0, Some("x"), "a small white nightstand"));
        assert_eq!(r.scene.objects[..3], s.objects[..]);

        let same = EditOp::Replace { target: "double_bed-1".into(), category: Category::DoubleBed, description: "a king bed".into() };
        let r = apply(&s, &same, Some(&p)).unwrap();
        assert_eq!(r.changed.as_deref(), Some("double_bed-1"));
        assert_eq!(r.scene.objects[0].description, "a king bed");
        let other = EditOp::Replace { target: "double_bed-1".into(), category: Category::SingleBed, description: "a single bed".into() };
        let r = apply(&s, &other, Some(&p)).unwrap();
        assert_eq!(r.changed.as_deref(), Some("single_bed-1"));
        assert_eq!(r.scene.objects[0].category, Category::SingleBed);
        untouched_identical(&s, &r.scene, "double_bed-1");

        let r = apply(&s, &EditOp::Remove { target: "wardrobe-1".into() }, None).unwrap();
        assert_eq!(r.scene.objects.len(), 2);
        assert!(r.scene.get("wardrobe-1").is_none() && r.changed.is_none());
    }

    #[test]
    fn invalid_ops_are_refused() {
        let s = scene();
        let bad = [
            EditOp::Remove { target: "sofa-9".into() },
            EditOp::Translate { target: "double_bed-1".into(), direction: Direction::Left, distance: f32::NAN },
            EditOp::Translate { target: "double_bed-1".into(), direction: Direction::Left, distance: -1.0 },
            EditOp::Rotate { target: "double_bed-1".into(), angle: f32::INFINITY },
            EditOp::Scale { target: "double_bed-1".into(), factor: 0.0 },
            EditOp::Scale { target: "double_bed-1".into(), factor: 1000.0 },
            EditOp::Replace { target: "double_bed-1".into(), category: Category::DiningTable, description: String::new() },
        ];
        for op in bad {
            assert!(apply(&s, &op, None).is_err(), "{op:?}");
        }
        let err = apply(&s, &EditOp::Remove { target: "sofa-9".into() }, None).unwrap_err();
        assert_eq!(err.to_string(), "no object with id \"sofa-9\" in the scene");
    }

    #[test]
    fn apply_all_chains_and_reports_the_failing_op() {
        let s = scene();
        let ops = [
            EditOp::Rotate { target: "double_bed-1".into(), angle: 90.0 },
            EditOp::Translate { target: "double_bed-1".into(), direction: Direction::Right, distance: 1.0 },
            EditOp::Remove { target: "double_bed-1".into() },
            EditOp::Remove { target: "double_bed-1".into() },
        ];
        let out = apply_all(&s, &ops[..2], |_, _| None).unwrap();
        assert_eq!(out.objects[0].position[0], 1.0);
        assert_eq!(out.objects[0].yaw, 90.0);
        let err = apply_all(&s, &ops, |_, _| None).unwrap_err();
        assert_eq!(err.0, 3);
    }
}
