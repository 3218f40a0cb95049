//! The measures of docs/FORMATS.md, "Measures", per edit pair.
//!
//! * [`iou_3d`]: exact 3D IOU of two boxes turned about y: the area of the intersection of the
//!   two convex x/z footprints (Sutherland–Hodgman clipping) times the overlap of the height
//!   intervals, over the union volume. Computed in f64; degenerate or non-finite boxes score 0.
//! * [`greedy_match`]: the paper's one-to-one matching of generated to target objects, same
//!   category only: the highest-IOU pair overall is taken, both objects leave, repeat.
//! * [`score_pair`]: the per-scene measures of one editor output against the pair's target:
//!   paper IOU and S-IOU, symmetric IOU, edited-object IOU, untouched-object IOU, and whether
//!   the output has collisions or objects outside the room that the target does not.

use std::collections::HashSet;

use serde::{Deserialize, Serialize};

use crate::data::pairs::EditPair;
use crate::ops::{EditOp, OpKind};
use crate::scene::collision::{collisions, out_of_room};
use crate::scene::{Object, Scene};

/// A description similarity (cosine of sentence embeddings), `None` when it cannot be computed.
pub type Similarity<'a> = &'a dyn Fn(&str, &str) -> Option<f32>;

/// An owned [`Similarity`] (e.g. a loaded sentence encoder with its cache).
pub type BoxedSimilarity = Box<dyn Fn(&str, &str) -> Option<f32>>;

type P2 = [f64; 2];

fn cross(o: P2, a: P2, b: P2) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Shoelace signed area of an `[x, z]` polygon.
fn signed_area(p: &[P2]) -> f64 {
    let n = p.len();
    (0..n).map(|i| p[i][0] * p[(i + 1) % n][1] - p[(i + 1) % n][0] * p[i][1]).sum::<f64>() / 2.0
}

/// Whether every number of the box is finite and every extent positive.
fn usable(o: &Object) -> bool {
    o.position.iter().chain(&o.size).all(|v| v.is_finite()) && o.yaw.is_finite() && o.size.iter().all(|&s| s > 0.0)
}

/// The footprint corners in f64, with the conventions of [`Object::local_to_world_xz`]
/// (counter-clockwise: positive shoelace area on `(x, z)`).
fn footprint(o: &Object) -> [P2; 4] {
    let r = (o.yaw as f64).to_radians();
    let (c, s) = (r.cos(), r.sin());
    let (px, pz) = (o.position[0] as f64, o.position[2] as f64);
    let (hx, hz) = (o.size[0] as f64 / 2.0, o.size[2] as f64 / 2.0);
    [[-hx, -hz], [hx, -hz], [hx, hz], [-hx, hz]].map(|[lx, lz]| [px + c * lx + s * lz, pz - s * lx + c * lz])
}

/// The intersection of two convex polygons (both counter-clockwise): `subject` clipped by every
/// edge of `clip` (Sutherland–Hodgman).
pub fn clip_convex(subject: &[[f64; 2]], clip: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut out: Vec<P2> = subject.to_vec();
    let n = clip.len();
    for i in 0..n {
        if out.is_empty() {
            break;
        }
        let (a, b) = (clip[i], clip[(i + 1) % n]);
        let input = std::mem::take(&mut out);
        let m = input.len();
        for j in 0..m {
            let (p, q) = (input[j], input[(j + 1) % m]);
            let (dp, dq) = (cross(a, b, p), cross(a, b, q));
            if dp >= 0.0 {
                out.push(p);
            }
            if (dp >= 0.0) != (dq >= 0.0) {
                // The signs differ, so dp − dq is non-zero.
                let t = dp / (dp - dq);
                out.push([p[0] + (q[0] - p[0]) * t, p[1] + (q[1] - p[1]) * t]);
            }
        }
    }
    out
}

/// The area of the intersection of the x/z footprints of two objects (m²).
pub fn footprint_intersection_area(a: &Object, b: &Object) -> f64 {
    if !usable(a) || !usable(b) {
        return 0.0;
    }
    let (fa, mut fb) = (footprint(a), footprint(b));
    if signed_area(&fb) < 0.0 {
        fb.reverse();
    }
    let area = signed_area(&clip_convex(&fa, &fb)).abs();
    if area.is_finite() { area } else { 0.0 }
}

/// Exact 3D IOU of two boxes turned about y, in [0, 1]; 0 for degenerate or non-finite boxes.
pub fn iou_3d(a: &Object, b: &Object) -> f64 {
    if !usable(a) || !usable(b) {
        return 0.0;
    }
    if a.position == b.position && a.size == b.size && a.yaw == b.yaw {
        return 1.0;
    }
    let bottom = (a.bottom() as f64).max(b.bottom() as f64);
    let top = (a.top() as f64).min(b.top() as f64);
    let dy = top - bottom;
    if dy <= 0.0 {
        return 0.0;
    }
    let inter = footprint_intersection_area(a, b) * dy;
    let vol = |o: &Object| o.size.iter().map(|&s| s as f64).product::<f64>();
    let union = vol(a) + vol(b) - inter;
    if union.is_nan() || union <= 0.0 || !inter.is_finite() {
        return 0.0;
    }
    (inter / union).clamp(0.0, 1.0)
}

/// One matched pair: indices into the generated and target object lists, and their IOU.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Match {
    pub generated: usize,
    pub target: usize,
    pub iou: f64,
}

/// Greedy one-to-one matching of generated to target objects, same category only, by 3D IOU
/// (docs/FORMATS.md, "Measures"): the highest-IOU pair overall is taken, both leave, repeat. Pairs with IOU 0 are
/// never matched (an unmatched object counts 0 anyway). Ties go to the lower target index,
/// then the lower generated index, so the result is deterministic.
pub fn greedy_match(generated: &[Object], target: &[Object]) -> Vec<Match> {
    let mut cand: Vec<Match> = Vec::new();
    for (t, to) in target.iter().enumerate() {
        for (g, go) in generated.iter().enumerate() {
            if go.category != to.category {
                continue;
            }
            let iou = iou_3d(go, to);
            if iou > 0.0 {
                cand.push(Match { generated: g, target: t, iou });
            }
        }
    }
    cand.sort_by(|x, y| y.iou.total_cmp(&x.iou).then(x.target.cmp(&y.target)).then(x.generated.cmp(&y.generated)));
    let (mut used_g, mut used_t) = (vec![false; generated.len()], vec![false; target.len()]);
    let mut out = Vec::new();
    for m in cand {
        if !used_g[m.generated] && !used_t[m.target] {
            used_g[m.generated] = true;
            used_t[m.target] = true;
            out.push(m);
        }
    }
    out
}

/// The paper's IOU of a generated scene: matched IOU summed, over the number of target objects
/// (1 when both are empty, 0 when only the target is).
pub fn scene_iou(generated: &Scene, target: &Scene) -> f64 {
    let m = greedy_match(&generated.objects, &target.objects);
    ratio(m.iter().map(|m| m.iou).sum(), target.objects.len(), generated.objects.is_empty())
}

/// The symmetric IOU: the same matching, over the larger of the two object counts.
pub fn symmetric_iou(generated: &Scene, target: &Scene) -> f64 {
    let m = greedy_match(&generated.objects, &target.objects);
    let n = generated.objects.len().max(target.objects.len());
    ratio(m.iter().map(|m| m.iou).sum(), n, true)
}

fn ratio(sum: f64, n: usize, empty_ok: bool) -> f64 {
    if n == 0 {
        return if empty_ok { 1.0 } else { 0.0 };
    }
    sum / n as f64
}

/// The measures of one editor output for one pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneScores {
    /// Paper IOU: greedy same-category matching, mean over target objects.
    pub iou: f64,
    /// Paper S-IOU: matched IOU × clamp(description cosine, 0, 1), mean over target objects;
    /// `None` when no similarity was supplied or it could not be computed for a matched pair.
    pub s_iou: Option<f64>,
    /// The same matching, over max(#generated, #target).
    pub symmetric_iou: f64,
    /// IOU of the edited object (for remove: 1 when it is gone and nothing new appeared);
    /// `None` when the pair names no edited object.
    pub edited_iou: Option<f64>,
    /// Mean IOU over the source objects the op does not touch, each against the target's object
    /// with the same id (missing from the output = 0); `None` when there are none.
    pub untouched_iou: Option<f64>,
    /// The output has a colliding pair the target does not have.
    pub collision: bool,
    /// The output has an object outside the room that the target does not have there.
    pub out_of_room: bool,
    /// The output blocks a door or cuts a piece off from every door where the target does
    /// not (the usability judge, `crate::layout`).
    #[serde(default)]
    pub unusable: bool,
    /// The three parts of usability apart: a door newly blocked, a window newly covered by a
    /// tall piece, a piece newly cut off from every door (each against the target).
    #[serde(default)]
    pub door_blocked: bool,
    #[serde(default)]
    pub window_covered: bool,
    #[serde(default)]
    pub unreachable: bool,
    /// Add: the relation holds for the model's own sample, before any geometric fix (`None`
    /// for editors without one: the placer, the references).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub proposal_relation_ok: Option<bool>,
    /// Add, replace: how far (m) the written object stands from the model's sample.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moved_from_proposal: Option<f64>,
    /// Add: the op's relation holds between the new object and its reference in the output's
    /// scene graph. Translate: the object moved the stated way (within 45° of the direction,
    /// at least half the distance). `None` for other ops.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relation_ok: Option<bool>,
    /// Add, replace: the new object's size is a real piece's of its class or within the
    /// class's 5th–95th percentiles per extent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size_ok: Option<bool>,
    /// Translate, rotate, scale whose exact result is free: the edited object within 2 cm,
    /// 2° and 2 % of it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub within_tolerance: Option<bool>,
    /// Translate, rotate, scale: what the output misses of the request (metres, degrees,
    /// factor; see `ops::conflict::shortfall`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shortfall: Option<f64>,
}

/// The tolerances a numeric op is held to: metres, degrees, relative size.
pub const TOLERANCE: (f32, f32, f32) = (0.02, 2.0, 0.02);

/// The object of `output` the op made or changed: the target by id, else the one object whose
/// id the source does not have.
pub fn changed_object<'a>(source: &Scene, op: &EditOp, output: &'a Scene) -> Option<&'a Object> {
    if let Some(t) = op.target().and_then(|t| output.get(t)) {
        if !matches!(op, EditOp::Replace { .. }) || t.category == op_category(op).unwrap_or(t.category) {
            return Some(t);
        }
    }
    let mut new = output.objects.iter().filter(|o| source.get(&o.id).is_none());
    match (new.next(), new.next()) {
        (Some(o), None) => Some(o),
        _ => None,
    }
}

fn op_category(op: &EditOp) -> Option<crate::scene::Category> {
    match op {
        EditOp::Add { category, .. } | EditOp::Replace { category, .. } => Some(*category),
        _ => None,
    }
}

/// Whether `got` is within [`TOLERANCE`] of `want`.
pub fn within_tolerance(got: &Object, want: &Object) -> bool {
    let (dm, dd, ds) = TOLERANCE;
    let shift = ((got.position[0] - want.position[0]).powi(2) + (got.position[1] - want.position[1]).powi(2) + (got.position[2] - want.position[2]).powi(2)).sqrt();
    let yaw = crate::ops::wrap_degrees(got.yaw - want.yaw).abs();
    let size = (0..3).all(|k| (got.size[k] / want.size[k].max(1e-6) - 1.0).abs() <= ds + 1e-4);
    shift <= dm + 1e-4 && yaw <= dd + 1e-3 && size
}

/// The designer's measures of `output` for `op` on `source` (see [`SceneScores`]); `exact` is
/// the op's exact result for numeric ops (`ops::conflict::exact_numeric`).
pub fn designer_scores(source: &Scene, op: &EditOp, output: &Scene, exact: Option<&Object>) -> (Option<bool>, Option<bool>, Option<bool>) {
    let op = &op.in_room_frame(source);
    let got = changed_object(source, op, output);
    let relation_ok = match op {
        EditOp::Add { relation, reference, .. } => Some(match (got, output.get(reference)) {
            (Some(o), Some(r)) => crate::ops::place::relation_holds(o, r, *relation),
            _ => false,
        }),
        EditOp::Translate { target, direction, distance } => Some(match (got, source.get(target)) {
            (Some(o), Some(s)) => {
                let v = direction.vector();
                let (dx, dz) = (o.position[0] - s.position[0], o.position[2] - s.position[2]);
                let along = dx * v[0] + dz * v[1];
                let perp = (dx * v[1] - dz * v[0]).abs();
                along >= 0.5 * distance && perp <= along
            }
            _ => false,
        }),
        _ => None,
    };
    let size_ok = match op {
        EditOp::Add { category, .. } | EditOp::Replace { category, .. } => {
            Some(got.is_some_and(|o| o.category == *category && crate::data::sizes::plausible_size(o.category, o.size)))
        }
        _ => None,
    };
    let within = match (op, exact) {
        (EditOp::Translate { .. } | EditOp::Rotate { .. } | EditOp::Scale { .. }, Some(want)) => {
            let skip = source.index_of(&want.id);
            let free = crate::ops::conflict::is_free(source, want, skip);
            free.then(|| got.is_some_and(|o| within_tolerance(o, want)))
        }
        _ => None,
    };
    (relation_ok, size_ok, within)
}

fn identical_box(a: &Object, b: &Object) -> bool {
    a.category == b.category && a.position == b.position && a.size == b.size && a.yaw == b.yaw
}

/// IOU of the edited object, as [`SceneScores::edited_iou`] defines it.
pub fn edited_iou(pair: &EditPair, output: &Scene) -> Option<f64> {
    let id = pair.edited.as_deref()?;
    if pair.kind == OpKind::Remove {
        let gone = output.get(id).is_none();
        let nothing_new = output.objects.iter().all(|o| pair.source.get(&o.id).is_some());
        return Some(if gone && nothing_new { 1.0 } else { 0.0 });
    }
    let Some(want) = pair.target.get(id) else { return Some(0.0) };
    if let Some(o) = output.get(id).filter(|o| o.category == want.category) {
        return Some(iou_3d(o, want));
    }
    let best = output
        .objects
        .iter()
        .filter(|o| o.category == want.category && !pair.source.objects.iter().any(|s| identical_box(s, o)))
        .map(|o| iou_3d(o, want))
        .fold(0.0, f64::max);
    Some(best)
}

/// Mean IOU of the untouched objects, as [`SceneScores::untouched_iou`] defines it.
pub fn untouched_iou(pair: &EditPair, output: &Scene) -> Option<f64> {
    let touched: Vec<&str> = pair.edited.as_deref().into_iter().chain(pair.op.target()).collect();
    let mut sum = 0.0;
    let mut n = 0usize;
    for s in &pair.source.objects {
        if touched.contains(&s.id.as_str()) {
            continue;
        }
        let Some(t) = pair.target.get(&s.id) else { continue };
        n += 1;
        if let Some(o) = output.get(&s.id) {
            sum += iou_3d(o, t);
        }
    }
    (n > 0).then(|| sum / n as f64)
}

fn collision_ids(scene: &Scene) -> HashSet<(String, String)> {
    collisions(scene)
        .into_iter()
        .map(|(i, j)| {
            let (a, b) = (scene.objects[i].id.clone(), scene.objects[j].id.clone());
            if a <= b { (a, b) } else { (b, a) }
        })
        .collect()
}

/// Whether `output` has a colliding pair (by ids) that `target` does not have.
pub fn new_collision(output: &Scene, target: &Scene) -> bool {
    let had = collision_ids(target);
    collision_ids(output).iter().any(|p| !had.contains(p))
}

/// Whether `output` has an object outside the room that `target` does not have outside.
pub fn new_out_of_room(output: &Scene, target: &Scene) -> bool {
    let had: HashSet<&str> = out_of_room(target).into_iter().map(|i| target.objects[i].id.as_str()).collect();
    out_of_room(output).into_iter().any(|i| !had.contains(output.objects[i].id.as_str()))
}

/// The usability problems `output` has that `target` does not: (a door blocked, a window
/// covered, a piece cut off), each by ids.
pub fn new_problems(output: &Scene, target: &Scene) -> (bool, bool, bool) {
    let problems = |s: &Scene| {
        let v = crate::layout::judge(s);
        let pairs = |list: &[(usize, Vec<usize>)]| -> HashSet<String> { list.iter().flat_map(|(d, by)| by.iter().map(move |&i| format!("{}|{}", s.room.openings[*d].id, s.objects[i].id))).collect() };
        (pairs(&v.blocked), pairs(&v.covered), v.unreachable.iter().map(|u| s.objects[u.object].id.clone()).collect::<HashSet<String>>())
    };
    let (had, got) = (problems(target), problems(output));
    let new = |a: &HashSet<String>, b: &HashSet<String>| a.iter().any(|p| !b.contains(p));
    (new(&got.0, &had.0), new(&got.1, &had.1), output.room.doors().next().is_some() && new(&got.2, &had.2))
}

/// An editor's own sample of an add or replace before any fix, and how far the written object
/// stands from it (`ops::conflict::OpReport::proposal`).
#[derive(Debug, Clone, PartialEq)]
pub struct ProposalScore {
    pub proposal: Object,
    pub moved: f32,
}

/// The proposal measures of `pair` (see `SceneScores`): whether an add's relation holds for the
/// sample itself, and the distance moved from it.
pub fn proposal_scores(pair: &EditPair, p: &ProposalScore) -> (Option<bool>, Option<f64>) {
    let holds = match &pair.op {
        EditOp::Add { reference, .. } => pair.source.reference(reference).and_then(|r| {
            let want = pair.op.room_relation(r.yaw)?;
            Some(crate::ops::place::relation_holds(&p.proposal, &r, want))
        }),
        _ => None,
    };
    (holds, Some(p.moved as f64))
}

/// All measures of `output` for `pair`.
pub fn score_pair(pair: &EditPair, output: &Scene, similarity: Option<Similarity<'_>>) -> SceneScores {
    let (gen_objs, tgt_objs) = (&output.objects, &pair.target.objects);
    let matches = greedy_match(gen_objs, tgt_objs);
    let sum: f64 = matches.iter().map(|m| m.iou).sum();
    let s_iou = similarity.and_then(|sim| {
        let mut s = 0.0;
        for m in &matches {
            let c = sim(&gen_objs[m.generated].description, &tgt_objs[m.target].description)?;
            let c = if c.is_finite() { c.clamp(0.0, 1.0) as f64 } else { 0.0 };
            s += m.iou * c;
        }
        Some(ratio(s, tgt_objs.len(), gen_objs.is_empty()))
    });
    let (door_blocked, window_covered, unreachable) = new_problems(output, &pair.target);
    let exact = crate::ops::conflict::exact_numeric(&pair.source, &pair.op);
    let (relation_ok, size_ok, within_tolerance) = designer_scores(&pair.source, &pair.op, output, exact.as_ref());
    let shortfall = match (&pair.op, pair.op.target().and_then(|t| pair.source.get(t))) {
        (EditOp::Translate { .. } | EditOp::Rotate { .. } | EditOp::Scale { .. }, Some(src)) => {
            Some(changed_object(&pair.source, &pair.op, output).map_or(f64::NAN, |o| crate::ops::conflict::shortfall(&pair.op, src, o) as f64))
        }
        _ => None,
    };
    SceneScores {
        shortfall: shortfall.filter(|v| v.is_finite()),
        relation_ok,
        size_ok,
        within_tolerance,
        iou: ratio(sum, tgt_objs.len(), gen_objs.is_empty()),
        s_iou,
        symmetric_iou: ratio(sum, gen_objs.len().max(tgt_objs.len()), true),
        edited_iou: edited_iou(pair, output),
        untouched_iou: untouched_iou(pair, output),
        collision: new_collision(output, &pair.target),
        out_of_room: new_out_of_room(output, &pair.target),
        unusable: door_blocked || unreachable,
        door_blocked,
        window_covered,
        unreachable,
        proposal_relation_ok: None,
        moved_from_proposal: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ops::{Direction, EditOp};
    use crate::scene::{Category, Room, RoomType};

    fn ob(id: &str, cat: Category, pos: [f32; 3], size: [f32; 3], yaw: f32) -> Object {
        Object { id: id.into(), category: cat, description: format!("a {id}"), asset: None, position: pos, size, yaw }
    }

    fn unit(x: f32, z: f32, yaw: f32) -> Object {
        ob("u", Category::Cabinet, [x, 0.5, z], [1.0, 1.0, 1.0], yaw)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-6
    }

    #[test]
    fn footprint_matches_the_scene_convention() {
        let o = ob("a", Category::Desk, [1.0, 0.4, -1.0], [1.2, 0.8, 0.6], 30.0);
        let (mine, theirs) = (footprint(&o), o.footprint());
        for (m, t) in mine.iter().zip(theirs) {
            assert!((m[0] - t[0] as f64).abs() < 1e-5 && (m[1] - t[1] as f64).abs() < 1e-5);
        }
        assert!(close(signed_area(&mine), 1.2 * 0.6));
    }

    #[test]
    fn iou_hand_computed_values() {
        let a = unit(0.0, 0.0, 0.0);
        assert_eq!(iou_3d(&a, &a), 1.0);
        // A half turn gives the same box; a quarter turn of a square too.
        assert!(close(iou_3d(&a, &unit(0.0, 0.0, 180.0)), 1.0));
        assert!(close(iou_3d(&a, &unit(0.0, 0.0, 90.0)), 1.0));
        // Half overlap along x: 0.5 / (1 + 1 − 0.5) = 1/3.
        assert!(close(iou_3d(&a, &unit(0.5, 0.0, 0.0)), 1.0 / 3.0));
        assert!(close(iou_3d(&unit(0.0, 0.5, 0.0), &a), 1.0 / 3.0));
        // Quarter overlap diagonally: 0.25 / 1.75 = 1/7.
        assert!(close(iou_3d(&a, &unit(0.5, 0.5, 0.0)), 1.0 / 7.0));
        // 45°: the intersection is a regular octagon of area 1 − 4·(1 − √2/2)²/2 = 2(√2 − 1);
        // IOU = 2(√2 − 1) / (2 − 2(√2 − 1)) = 1/√2.
        let r = unit(0.0, 0.0, 45.0);
        let area = footprint_intersection_area(&a, &r);
        assert!(close(area, 2.0 * (2f64.sqrt() - 1.0)), "{area}");
        assert!(close(iou_3d(&a, &r), std::f64::consts::FRAC_1_SQRT_2));
        assert!(close(iou_3d(&r, &a), std::f64::consts::FRAC_1_SQRT_2));
        // Disjoint in x/z, touching, and stacked (disjoint in y).
        assert_eq!(iou_3d(&a, &unit(2.0, 0.0, 0.0)), 0.0);
        assert!(close(iou_3d(&a, &unit(1.0, 0.0, 0.0)), 0.0));
        assert_eq!(iou_3d(&a, &ob("u", Category::Cabinet, [0.0, 1.5, 0.0], [1.0, 1.0, 1.0], 0.0)), 0.0);
        // Half the height: 0.5 / 1.
        assert!(close(iou_3d(&a, &ob("u", Category::Cabinet, [0.0, 0.25, 0.0], [1.0, 0.5, 1.0], 0.0)), 0.5));
        // Nested: the small box's volume over the big one's.
        let big = ob("b", Category::Cabinet, [0.0, 1.0, 0.0], [2.0, 2.0, 2.0], 30.0);
        assert!(close(iou_3d(&big, &a), 1.0 / 8.0));
        // A scaled copy 1.2×: 1 / 1.728.
        let s = ob("u", Category::Cabinet, [0.0, 0.6, 0.0], [1.2, 1.2, 1.2], 0.0);
        let a_floor = a.clone();
        assert!(close(iou_3d(&a_floor, &s), 1.0 / 1.728));
    }

    #[test]
    fn iou_of_degenerate_boxes_is_zero_without_panicking() {
        let a = unit(0.0, 0.0, 0.0);
        for bad in [
            ob("x", Category::Cabinet, [f32::NAN, 0.5, 0.0], [1.0; 3], 0.0),
            ob("x", Category::Cabinet, [0.0, 0.5, 0.0], [1.0, 0.0, 1.0], 0.0),
            ob("x", Category::Cabinet, [0.0, 0.5, 0.0], [-1.0, 1.0, 1.0], 0.0),
            ob("x", Category::Cabinet, [0.0, 0.5, 0.0], [f32::INFINITY, 1.0, 1.0], 0.0),
            ob("x", Category::Cabinet, [0.0, 0.5, 0.0], [1.0; 3], f32::NAN),
            ob("x", Category::Cabinet, [0.0, 0.5, 0.0], [1e-30, 1e-30, 1e-30], 0.0),
        ] {
            let v = iou_3d(&a, &bad);
            assert!((0.0..=1.0).contains(&v), "{v}");
            assert!(iou_3d(&bad, &a) < 1e-9 && iou_3d(&bad, &bad) <= 1.0);
        }
        assert!(clip_convex(&[], &[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).is_empty());
    }

    #[test]
    fn matching_is_greedy_one_to_one_and_same_category() {
        let t = vec![unit(0.0, 0.0, 0.0), unit(3.0, 0.0, 0.0)];
        // g0 overlaps t0 by 1/3 and t1 a little; g1 equals t0.
        let g = vec![unit(0.5, 0.0, 0.0), unit(0.0, 0.0, 0.0)];
        let m = greedy_match(&g, &t);
        assert_eq!(m.len(), 1);
        assert_eq!((m[0].generated, m[0].target), (1, 0));
        assert!(close(m[0].iou, 1.0));
        // The highest-IOU pair is taken first even where another assignment would sum higher:
        // g0–t0 0.905 first, then g1–t1 0.379 (the optimum would be g0–t1 0.818 + g1–t0 0.538).
        let t = vec![unit(0.05, 0.0, 0.0), unit(-0.1, 0.0, 0.0)];
        let g = vec![unit(0.0, 0.0, 0.0), unit(0.35, 0.0, 0.0)];
        let m = greedy_match(&g, &t);
        let pairs: Vec<(usize, usize)> = m.iter().map(|m| (m.generated, m.target)).collect();
        assert_eq!(pairs, [(0, 0), (1, 1)]);
        assert!(close(m[0].iou, 0.95 / 1.05) && close(m[1].iou, 0.55 / 1.45));
        // Different categories never match, however well they overlap.
        let mut chair = unit(0.0, 0.0, 0.0);
        chair.category = Category::Chair;
        assert!(greedy_match(&[chair.clone()], &[unit(0.0, 0.0, 0.0)]).is_empty());
        let room = Room::rectangle(RoomType::Bedroom, 8.0, 2.8, 8.0);
        let sc = |objects: Vec<Object>| Scene { room: room.clone(), objects };
        assert_eq!(scene_iou(&sc(vec![chair]), &sc(vec![unit(0.0, 0.0, 0.0)])), 0.0);
    }

    #[test]
    fn symmetric_iou_penalises_an_extra_object() {
        let room = Room::rectangle(RoomType::Bedroom, 8.0, 2.8, 8.0);
        let sc = |objects: Vec<Object>| Scene { room: room.clone(), objects };
        let target = sc(vec![unit(0.0, 0.0, 0.0), unit(2.0, 0.0, 0.0)]);
        let mut extra = target.clone();
        extra.objects.push(unit(-2.0, 0.0, 0.0));
        assert!(close(scene_iou(&extra, &target), 1.0));
        assert!(close(symmetric_iou(&extra, &target), 2.0 / 3.0));
        // A missing object costs both.
        let missing = sc(vec![unit(0.0, 0.0, 0.0)]);
        assert!(close(scene_iou(&missing, &target), 0.5));
        assert!(close(symmetric_iou(&missing, &target), 0.5));
        assert!(close(symmetric_iou(&sc(vec![]), &sc(vec![])), 1.0));
        assert_eq!(scene_iou(&sc(vec![]), &target), 0.0);
    }

    fn pair_scene() -> Scene {
        let mut s = Scene::new(Room::rectangle(RoomType::Bedroom, 5.0, 2.8, 5.0));
        s.objects.push(ob("double_bed-1", Category::DoubleBed, [0.0, 0.55, -1.0], [1.9, 1.1, 2.1], 0.0));
        s.objects.push(ob("wardrobe-1", Category::Wardrobe, [-2.0, 1.1, 1.0], [1.0, 2.2, 0.6], 90.0));
        s.objects.push(ob("nightstand-1", Category::Nightstand, [1.4, 0.3, -1.8], [0.5, 0.6, 0.4], 0.0));
        s
    }

    fn make_pair(op: EditOp, target: Scene, edited: &str) -> EditPair {
        EditPair {
            id: "p".into(),
            room_type: RoomType::Bedroom,
            source_scene: "scene-00000".into(),
            kind: op.kind(),
            command: String::new(),
            op,
            edited: Some(edited.into()),
            source: pair_scene(),
            target,
        }
    }

    #[test]
    fn pair_scores_of_identity_and_exact() {
        let src = pair_scene();
        let op = EditOp::Translate { target: "nightstand-1".into(), direction: Direction::Right, distance: 0.25 };
        let tgt = crate::ops::apply(&src, &op, None).unwrap().scene;
        let p = make_pair(op, tgt.clone(), "nightstand-1");
        let exact = score_pair(&p, &tgt, None);
        assert_eq!((exact.iou, exact.symmetric_iou, exact.edited_iou, exact.untouched_iou), (1.0, 1.0, Some(1.0), Some(1.0)));
        assert_eq!(exact.s_iou, None);
        assert!(!exact.collision && !exact.out_of_room);
        let id = score_pair(&p, &src, Some(&|a: &str, b: &str| Some(if a == b { 1.0 } else { 0.5 })));
        // Nightstand 0.5 wide moved 0.25: IOU 1/3; the other two are exact.
        assert!(close(id.edited_iou.unwrap(), 1.0 / 3.0));
        assert!(close(id.iou, (2.0 + 1.0 / 3.0) / 3.0));
        assert!(close(id.s_iou.unwrap(), id.iou));
        assert_eq!(id.untouched_iou, Some(1.0));

        // Remove: identity keeps it (0), the exact output drops it (1); an extra object is not a removal.
        let op = EditOp::Remove { target: "wardrobe-1".into() };
        let tgt = crate::ops::apply(&src, &op, None).unwrap().scene;
        let p = make_pair(op, tgt.clone(), "wardrobe-1");
        assert_eq!(score_pair(&p, &src, None).edited_iou, Some(0.0));
        assert_eq!(score_pair(&p, &tgt, None).edited_iou, Some(1.0));
        let mut swapped = tgt.clone();
        swapped.objects.push(ob("stool-1", Category::Stool, [1.0, 0.2, 1.0], [0.4; 3], 0.0));
        let s = score_pair(&p, &swapped, None);
        assert_eq!(s.edited_iou, Some(0.0));
        assert!(close(s.symmetric_iou, 2.0 / 3.0) && close(s.iou, 1.0));
        assert!(close(score_pair(&p, &src, None).symmetric_iou, 2.0 / 3.0));

        // Add: identity has no such object (0); an output with a renamed but well-placed object counts.
        let mut tgt = src.clone();
        tgt.objects.push(ob("nightstand-2", Category::Nightstand, [-1.4, 0.3, -1.8], [0.5, 0.6, 0.4], 0.0));
        let op = EditOp::Add {
            frame: Default::default(),
            category: Category::Nightstand,
            description: "a nightstand".into(),
            relation: crate::scene::graph::Relation::LeftOf,
            reference: "double_bed-1".into(),
        };
        let p = make_pair(op, tgt.clone(), "nightstand-2");
        assert_eq!(score_pair(&p, &src, None).edited_iou, Some(0.0));
        let mut renamed = tgt.clone();
        renamed.objects[3].id = "nightstand-9".into();
        renamed.objects[3].position[0] += 0.25;
        assert!(close(score_pair(&p, &renamed, None).edited_iou.unwrap(), 1.0 / 3.0));
        // Untouched objects moved or missing cost; a new collision and an object through the wall count.
        let mut bad = tgt.clone();
        bad.objects[2].position[0] = -1.2; // nightstand-1 into nightstand-2
        bad.objects.retain(|o| o.id != "wardrobe-1");
        bad.objects[0].position[2] = -2.0; // bed through the back wall
        let s = score_pair(&p, &bad, None);
        assert!(s.collision && s.out_of_room);
        assert!(s.untouched_iou.unwrap() < 0.34, "{:?}", s.untouched_iou);
    }

    /// Doors blocked, windows covered and pieces cut off are told apart, each only when new.
    #[test]
    fn usability_problems_are_told_apart_and_counted_only_when_new() {
        use crate::scene::{Opening, OpeningKind};
        let mut room = Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0);
        let opening = |id: &str, kind, wall, sill, height| Opening { id: id.into(), kind, wall, offset: 2.0, width: 1.0, height, sill, swing: None, hinge: None };
        room.openings.push(opening("door-1", OpeningKind::Door, 2, 0.0, 2.05));
        room.openings.push(opening("window-1", OpeningKind::Window, 0, 0.9, 1.3));
        let mut target = Scene::new(room);
        target.objects.push(ob("stool-1", Category::Stool, [0.0, 0.225, 0.0], [0.4, 0.45, 0.4], 0.0));
        assert_eq!(new_problems(&target, &target), (false, false, false));
        // A wardrobe against each wall with an opening: in the door's zone, then before the window.
        let floor = target.room.floor_polygon();
        for (k, want) in [(0, (true, false)), (1, (false, true))] {
            let c = target.room.openings[k].span(&floor).unwrap().centre();
            let inward = target.room.openings[k].span(&floor).unwrap().inward;
            let mut out = target.clone();
            out.objects.push(ob("wardrobe-1", Category::Wardrobe, [c[0] + inward[0] * 0.35, 1.0, c[1] + inward[1] * 0.35], [1.2, 2.0, 0.6], 0.0));
            let (blocked, covered, _) = new_problems(&out, &target);
            assert_eq!((blocked, covered), want, "opening {k}");
            // What the target already has is not new.
            assert_eq!(new_problems(&out, &out), (false, false, false));
        }
    }
}
