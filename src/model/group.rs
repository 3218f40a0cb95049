//! Several objects edited together in one command: "move the table and all the chairs 30 cm to
//! the right" (a rigid group: the same move, turn or scale for each) and "swap the two
//! armchairs" (an exchange of places). Done one op at a time, a member would be judged against
//! another member's old place ("stopped 0.15 m short" by a chair that was itself about to move);
//! here the members are judged together against the rest of the room, at their final places.
//! A rigid group that cannot be done whole stops short together (moves) or is refused whole.
//! Either way the result is exact geometry: no sampling is needed, so none is run.

use std::collections::BTreeSet;
use std::ops::Range;

use super::editor::{EditOutcome, TraceStep};
use crate::ops::conflict::{self, BoxReport, CandidateReport, OpReport};
use crate::ops::{self, Direction, EditOp};
use crate::scene::collision::{collides, inside_room};
use crate::scene::Scene;

/// How two members' places may differ and still count as exchanged (metres).
const EXCHANGE_TOLERANCE: f32 = 0.02;

/// The joint ops starting at `i`: the longest run from there that gives two or more objects
/// the same move, turn or scale (a rigid group), else the run of translates, turns and scales
/// of two objects that exchanges their places, else one object's run of them. `None` for
/// anything else (one op at a time).
pub fn run_at(scene: &Scene, ops: &[EditOp], i: usize) -> Option<Range<usize>> {
    let mut seen = BTreeSet::new();
    let rigid = ops[i..].iter().take_while(|op| same_amount(&ops[i], op) && op.target().is_some_and(|t| seen.insert(t))).count();
    if rigid >= 2 {
        return Some(i..i + rigid);
    }
    let numeric = |op: &EditOp| matches!(op, EditOp::Translate { .. } | EditOp::Rotate { .. } | EditOp::Scale { .. });
    let mut pair = BTreeSet::new();
    let len = ops[i..].iter().take_while(|op| numeric(op) && op.target().is_some_and(|t| pair.contains(t) || (pair.len() < 2 && pair.insert(t)))).count();
    let run = &ops[i..i + len];
    if pair.len() == 2 && is_exchange(scene, run) {
        return Some(i..i + len);
    }
    // One object's turn and moves in a row ("against the wall": turned, then moved there):
    // judged where it ends, not at each step on the way.
    let own = ops[i..].iter().take_while(|op| numeric(op) && op.target().is_some() && op.target() == ops[i].target()).count();
    (own >= 2).then_some(i..i + own)
}

/// The same move, turn or scale for each of two or more distinct objects.
fn is_rigid(run: &[EditOp]) -> bool {
    let targets: BTreeSet<&str> = run.iter().filter_map(EditOp::target).collect();
    targets.len() == run.len() && run.windows(2).all(|w| same_amount(&w[0], &w[1]))
}

fn same_amount(a: &EditOp, b: &EditOp) -> bool {
    match (a, b) {
        (EditOp::Translate { direction: d1, distance: x1, .. }, EditOp::Translate { direction: d2, distance: x2, .. }) => d1 == d2 && (x1 - x2).abs() < 1e-4,
        (EditOp::Rotate { angle: a1, .. }, EditOp::Rotate { angle: a2, .. }) => (a1 - a2).abs() < 1e-3,
        (EditOp::Scale { factor: f1, .. }, EditOp::Scale { factor: f2, .. }) => (f1 - f2).abs() < 1e-4,
        _ => false,
    }
}

/// Two objects that, done exactly, end each at the other's place.
fn is_exchange(scene: &Scene, run: &[EditOp]) -> bool {
    let targets: Vec<&str> = run.iter().filter_map(EditOp::target).collect::<BTreeSet<_>>().into_iter().collect();
    let (Ok(done), [a, b]) = (apply_exactly(scene, run), targets.as_slice()) else { return false };
    let at = |s: &Scene, id: &str| s.get(id).map(|o| [o.position[0], o.position[2]]);
    let near = |p: Option<[f32; 2]>, q: Option<[f32; 2]>| matches!((p, q), (Some(p), Some(q)) if (p[0] - q[0]).hypot(p[1] - q[1]) <= EXCHANGE_TOLERANCE);
    near(at(&done, a), at(scene, b)) && near(at(&done, b), at(scene, a))
}

fn apply_exactly(scene: &Scene, run: &[EditOp]) -> Result<Scene, ops::OpError> {
    run.iter().try_fold(scene.clone(), |s, op| Ok(ops::apply(&s, op, None)?.scene))
}

/// What stands in the way of the members (indices into `after`, the same in `before`) at their
/// places in `after`: per member in the way, the non-members it collides with, the door zones
/// it newly stands in (one it already stood in `before` is not this edit's doing), and walls.
fn blocked(before: &Scene, after: &Scene, members: &[usize]) -> Vec<(String, Vec<String>)> {
    let member_ids: BTreeSet<&str> = members.iter().map(|&m| after.objects[m].id.as_str()).collect();
    members
        .iter()
        .filter_map(|&m| {
            let o = &after.objects[m];
            let mut hit: Vec<String> = after.objects.iter().filter(|x| !member_ids.contains(x.id.as_str()) && collides(o, x)).map(|x| x.id.clone()).collect();
            hit.extend(conflict::doors_in_the_way(before, o, Some(m)));
            if !inside_room(&after.room, o) {
                hit.push(conflict::WALL.to_string());
            }
            (!hit.is_empty()).then(|| (o.id.clone(), hit))
        })
        .collect()
}

/// The members' indices in `scene`, in the order the run first names them.
fn members(scene: &Scene, run: &[EditOp]) -> Option<Vec<usize>> {
    let mut out = Vec::new();
    for id in run.iter().filter_map(EditOp::target) {
        let i = scene.objects.iter().position(|o| o.id == id)?;
        if !out.contains(&i) {
            out.push(i);
        }
    }
    Some(out)
}

/// The joint edit of `run` on `scene`: one outcome per op, or `None` when it is not a joint
/// case after all or an exchange meets something (then the ops run one at a time).
pub fn edit(scene: &Scene, run: &[EditOp]) -> Option<Vec<EditOutcome>> {
    let members = members(scene, run)?;
    let exact = apply_exactly(scene, run).ok()?;
    let names: Vec<String> = members.iter().map(|&m| scene.objects[m].id.clone()).collect();
    let in_way = blocked(scene, &exact, &members);
    if in_way.is_empty() {
        // Free, but closing a walkway is the editor's to weigh (one op at a time).
        return conflict::cut_off(scene, &exact).is_empty().then(|| outcomes(scene, run, &exact, &names, Verdict::Exact));
    }
    if !is_rigid(run) {
        return None;
    }
    if let EditOp::Translate { direction, distance, .. } = &run[0]
        && let Some((stopped, d)) = stop_together(scene, &members, *direction, *distance)
    {
        return Some(outcomes(scene, run, &stopped, &names, Verdict::Stopped { moved: d, in_way }));
    }
    Some(outcomes(scene, run, scene, &names, Verdict::Refused { in_way }))
}

/// A single move, turn or scale whose exact result is free (nothing in the way, nobody cut
/// off): the exact result, as the editor would pin it, without sampling. `None` for anything
/// else (the editor decides).
pub fn exact(scene: &Scene, op: &EditOp) -> Option<EditOutcome> {
    // Cheap first: a result in the way goes to the editor before any walkway is judged (the
    // editor's plan judges them once).
    let ex = conflict::exact_numeric(scene, op)?;
    if !conflict::obstacles(scene, &ex, op.target().and_then(|t| scene.index_of(t))).is_empty() {
        return None;
    }
    let plan = super::placement::Plan::new(scene, op);
    let (Some(exact), Some(i)) = (plan.exact.clone(), plan.target) else { return None };
    if plan.in_conflict() {
        return None;
    }
    let mut out = scene.clone();
    out.objects[i] = exact;
    let id = out.objects[i].id.clone();
    let c = super::placement::Candidate { scene: out.clone(), changed: Some(id.clone()), source: "exact", cost: 0.0, rejected: None, settled: None, proposal: None };
    let report = plan.report(scene, std::slice::from_ref(&c), 0);
    let trace = vec![TraceStep { stage: "exact", step: 0, total: 1, noise: 0.0, scene: out.clone(), predicted: None, masked: Vec::new(), guided: false }];
    Some(EditOutcome { scene: out, changed: Some(id), notes: Vec::new(), trace, candidate: 0, valid: true, report })
}

/// The longest part of a rigid group move, in 1 cm steps back from `distance`, at which no
/// member meets anything: the scene there, and the distance moved.
fn stop_together(scene: &Scene, members: &[usize], direction: Direction, distance: f32) -> Option<(Scene, f32)> {
    let v = direction.vector();
    let steps = (distance / 0.01).floor() as usize;
    (1..steps).find_map(|k| {
        let d = distance - k as f32 * 0.01;
        let mut s = scene.clone();
        for &m in members {
            s.objects[m].position[0] += v[0] * d;
            s.objects[m].position[2] += v[1] * d;
        }
        (blocked(scene, &s, members).is_empty() && conflict::cut_off(scene, &s).is_empty()).then_some((s, d))
    })
}

enum Verdict {
    Exact,
    /// A rigid move stopped after `moved` metres; `in_way` blocked the whole distance.
    Stopped { moved: f32, in_way: Vec<(String, Vec<String>)> },
    /// Not done: `in_way` blocks the group, and no part of it is free.
    Refused { in_way: Vec<(String, Vec<String>)> },
}

fn describe(in_way: &[(String, Vec<String>)]) -> String {
    in_way.iter().map(|(m, hit)| format!("{} in the way of {m}", hit.join(", "))).collect::<Vec<_>>().join("; ")
}

/// One outcome per op of the run: each op's target as it stands in `result` (the group's
/// result), the scene built up op by op so the last outcome's scene is `result`.
fn outcomes(scene: &Scene, run: &[EditOp], result: &Scene, names: &[String], verdict: Verdict) -> Vec<EditOutcome> {
    let feasible = !matches!(verdict, Verdict::Refused { .. });
    let mut current = scene.clone();
    let mut out = Vec::with_capacity(run.len());
    for (k, op) in run.iter().enumerate() {
        let id = op.target().unwrap_or_default().to_string();
        let last_of_target = !run[k + 1..].iter().any(|later| later.target() == Some(id.as_str()));
        // Intermediate ops of an exchanged member show its exact step; its last, its result.
        let got = match (last_of_target, ops::apply(&current, op, None)) {
            (true, _) | (false, Err(_)) => result.get(&id).cloned(),
            (false, Ok(r)) if feasible => r.scene.get(&id).cloned(),
            (false, Ok(_)) => current.get(&id).cloned(),
        };
        if let (Some(got), Some(slot)) = (got, current.objects.iter_mut().find(|o| o.id == id)) {
            *slot = got;
        }
        let source = scene.get(&id).expect("a member of the scene");
        let achieved = current.get(&id).expect("a member of the scene");
        let others: Vec<&str> = names.iter().map(String::as_str).filter(|n| *n != id).collect();
        let with = if others.is_empty() { String::new() } else { format!(", together with {}", others.join(", ")) };
        let (shortfall, obstacles, message) = match &verdict {
            Verdict::Exact => (0.0, Vec::new(), format!("done exactly{with}")),
            Verdict::Stopped { moved, in_way } => {
                let short = conflict::shortfall(op, source, achieved);
                let msg = format!("the group stopped {short:.2} m short after {moved:.2} m{with}: {}", describe(in_way));
                (short, in_way.iter().flat_map(|(_, h)| h.clone()).collect(), msg)
            }
            Verdict::Refused { in_way } => {
                let msg = format!("not done: moved as one group{with}, it meets something ({}), and no part of it is free", describe(in_way));
                (conflict::shortfall(op, source, source), in_way.iter().flat_map(|(_, h)| h.clone()).collect(), msg)
            }
        };
        let report = OpReport {
            requested: op.clone(),
            achieved: feasible.then(|| BoxReport::of(achieved)),
            shortfall,
            obstacles,
            candidates: vec![CandidateReport { source: "group".into(), accepted: true, rejected: None, cost: None }],
            settled: None,
            proposal: None,
            moved_from_proposal: None,
            feasible,
            message: message.clone(),
        };
        let trace = vec![TraceStep { stage: "exact", step: 0, total: 1, noise: 0.0, scene: current.clone(), predicted: None, masked: Vec::new(), guided: false }];
        out.push(EditOutcome { scene: current.clone(), changed: Some(id), notes: Vec::new(), trace, candidate: 0, valid: feasible, report });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Category, Object, Room, RoomType};

    fn piece(id: &str, category: Category, x: f32, z: f32, size: [f32; 3], yaw: f32) -> Object {
        Object { id: id.into(), category, description: String::new(), asset: None, position: [x, size[1] / 2.0, z], size, yaw }
    }

    /// A table with a chair at each end, 0.1 m off it, in a 4 m room.
    fn dining(wall_at: Option<f32>) -> Scene {
        let mut s = Scene::new(Room::rectangle(RoomType::DiningRoom, 4.0, 2.7, 4.0));
        s.objects.push(piece("dining_table-1", Category::DiningTable, 0.0, 0.0, [1.6, 0.75, 0.9], 0.0));
        s.objects.push(piece("dining_chair-1", Category::DiningChair, -1.1, 0.0, [0.45, 0.9, 0.45], 90.0));
        s.objects.push(piece("dining_chair-2", Category::DiningChair, 1.1, 0.0, [0.45, 0.9, 0.45], -90.0));
        if let Some(x) = wall_at {
            s.objects.push(piece("cabinet-1", Category::Cabinet, x + 0.2, 0.0, [0.4, 1.0, 1.2], 0.0));
        }
        s
    }

    fn right(id: &str, d: f32) -> EditOp {
        EditOp::Translate { target: id.into(), direction: Direction::Right, distance: d }
    }

    fn group(d: f32) -> Vec<EditOp> {
        vec![right("dining_table-1", d), right("dining_chair-1", d), right("dining_chair-2", d)]
    }

    #[test]
    fn a_group_move_is_not_blocked_by_its_own_members() {
        let s = dining(None);
        let run = group(0.3);
        assert_eq!(run_at(&s, &run, 0), Some(0..3));
        // One at a time the table would meet chair-2, 0.1 m off its end.
        assert!(!conflict::is_free(&s, &conflict::exact_numeric(&s, &run[0]).unwrap(), Some(0)));
        let out = edit(&s, &run).unwrap();
        let last = &out.last().unwrap().scene;
        for (k, o) in s.objects.iter().enumerate() {
            assert!((last.objects[k].position[0] - o.position[0] - 0.3).abs() < 1e-5, "{}", o.id);
        }
        assert!(out.iter().all(|o| o.valid && o.report.shortfall == 0.0));
    }

    #[test]
    fn a_blocked_group_stops_short_together_or_is_refused_whole() {
        // A cabinet whose near side is at x = 1.55: the chair (its right side at 1.325) has 0.225 m.
        let s = dining(Some(1.55));
        let out = edit(&s, &group(0.3)).unwrap();
        let last = &out.last().unwrap().scene;
        let moved: Vec<f32> = (0..3).map(|k| last.objects[k].position[0] - s.objects[k].position[0]).collect();
        assert!(moved.iter().all(|m| (m - moved[0]).abs() < 1e-5), "{moved:?}");
        assert!((0.21..0.226).contains(&moved[0]), "{moved:?}");
        for o in &out {
            assert!(o.valid && (o.report.shortfall - (0.3 - moved[0])).abs() < 1e-3, "{}", o.report.message);
            assert!(o.report.obstacles.contains(&"cabinet-1".to_string()));
        }
        // Flush against the cabinet: nothing of the move is free, so nothing moves.
        let s = dining(Some(1.325));
        let out = edit(&s, &group(0.3)).unwrap();
        assert!(out.iter().all(|o| !o.valid && !o.report.feasible && o.report.message.contains("cabinet-1 in the way of dining_chair-2")));
        assert_eq!(out.last().unwrap().scene, s);
    }

    #[test]
    fn two_objects_exchange_places_without_blocking_each_other() {
        let s = dining(None);
        let swap = vec![
            right("dining_chair-1", 2.2),
            EditOp::Rotate { target: "dining_chair-1".into(), angle: 180.0 },
            EditOp::Translate { target: "dining_chair-2".into(), direction: Direction::Left, distance: 2.2 },
            EditOp::Rotate { target: "dining_chair-2".into(), angle: 180.0 },
        ];
        assert_eq!(run_at(&s, &swap, 0), Some(0..4));
        let out = edit(&s, &swap).unwrap();
        let last = &out.last().unwrap().scene;
        assert!((last.objects[1].position[0] - 1.1).abs() < 1e-5 && (last.objects[2].position[0] + 1.1).abs() < 1e-5);
        assert!(out.iter().all(|o| o.valid));
        // Different moves of two objects that do not exchange places run one at a time.
        let apart = vec![right("dining_chair-1", 0.2), right("dining_chair-2", 0.3)];
        assert_eq!(run_at(&s, &apart, 0), None);
        // One object turned, then moved: judged where it ends. Turned where it stands, this long
        // cabinet would poke through the right wall; moved 1 m left as well, it stands free.
        let mut s2 = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.7, 4.0));
        s2.objects.push(piece("cabinet-1", Category::Cabinet, 1.7, 0.0, [0.4, 0.8, 2.0], 0.0));
        let turn_and_move = vec![
            EditOp::Rotate { target: "cabinet-1".into(), angle: 90.0 },
            EditOp::Translate { target: "cabinet-1".into(), direction: Direction::Left, distance: 1.0 },
        ];
        assert!(!conflict::is_free(&s2, &conflict::exact_numeric(&s2, &turn_and_move[0]).unwrap(), Some(0)));
        assert_eq!(run_at(&s2, &turn_and_move, 0), Some(0..2));
        let out = edit(&s2, &turn_and_move).unwrap();
        assert!(out.iter().all(|o| o.valid) && (out[1].scene.objects[0].position[0] - 0.7).abs() < 1e-5);
        // A group is the run of the same move; what follows it runs after, on its own.
        let then_turn = [group(0.3), vec![EditOp::Rotate { target: "dining_table-1".into(), angle: 90.0 }]].concat();
        assert_eq!(run_at(&s, &then_turn, 0), Some(0..3));
    }
}
