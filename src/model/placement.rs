//! From the models' proposals to the object the editor writes (preserve mode), so that an edit
//! does what the designer said:
//!
//! * a translate, rotate or scale whose exact result is free is pinned there (the layout
//!   diffusion holds the target at the exact box while it denoises the rest); one whose exact
//!   result collides or leaves the room lets the model propose, beside the geometric
//!   alternatives (stop short, slide, shift clear, do less), and the free one closest to the
//!   request wins;
//! * an added or replacing object gets the real size of the piece of its class that matches the
//!   description; an add stands where the model proposes when the relation holds there and it
//!   is free, else at the nearest spot on the relation's side; a replacement stands at the old
//!   spot (or the nearest free one).
//!
//! Every op ends in an [`OpReport`](crate::ops::conflict::OpReport).

use crate::data::sizes::{best_piece, sizes_of};
use crate::ops::conflict::{self, alternatives, cost, exact_numeric, is_free, obstacles, CandidateReport, OpReport};
use crate::layout::arrange::{self, Place, Rule};
use crate::ops::place::{arrangement, first_free_spot, nearest_free_spot, nearest_spot, place_in_relation, relation_holds, replacement_spot, sensible_yaw, standing_y};
use crate::ops::{EditOp, OpKind};
use crate::scene::collision;
use crate::scene::{Category, Object, Scene};

/// The source of an add placed at the free spot nearest its reference because no free spot
/// meets its relation; and the cost that puts it behind every candidate that meets it.
const NEAREST_FREE: &str = "nearest-free";
const RELATION_MISSED: f32 = 10_000.0;

/// What the layout diffusion holds the op's target at.
#[derive(Debug, Clone, PartialEq)]
pub enum Pin {
    /// Nothing beyond what the op does not change (the op's own dimensions are sampled).
    Free,
    /// The whole box: a numeric op's free exact result, a replacement's spot.
    Whole(Object),
    /// A new object's real size and standing height; position and yaw are sampled.
    Size(Object),
}

/// Where the layout guidance pulls an add's sample ([`Plan::guide_toward`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pull {
    /// It stands as asked: no pull.
    Kept,
    /// Toward this spot (`[x, z]`).
    Toward([f32; 2]),
    /// No free spot near its reference keeps what was asked (none will at a later step
    /// either: the spots do not depend on the sample).
    Nowhere,
}

/// One candidate result of an op, with where it came from and how far from the request.
#[derive(Debug, Clone)]
pub struct Candidate {
    pub scene: Scene,
    pub changed: Option<String>,
    pub source: &'static str,
    pub cost: f32,
    /// Why it is not acceptable (collides, outside, relation not met); `None` when it is.
    pub rejected: Option<String>,
    /// The shift settling applied, if any.
    pub settled: Option<[f32; 2]>,
    /// An add's or replace's model sample before any fix (`OpReport::proposal`).
    pub proposal: Option<Object>,
}

/// What one op asks for, worked out on the source scene before any sampling.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The op in the room frame (the models' and the scene graph's form).
    pub op: EditOp,
    /// The op as asked: an add's relation in the frame it was said in.
    pub requested: EditOp,
    /// Index of the op's target in the source scene.
    pub target: Option<usize>,
    /// A numeric op's exact result.
    pub exact: Option<Object>,
    /// What is in the way of the exact result (objects, doors whose zone it enters, the wall).
    pub obstacles: Vec<String>,
    /// The pieces the exact result would cut off from every door, with why.
    pub cuts_off: Vec<String>,
    /// Which pieces of the source a person reaches (judged once for all the candidates; empty
    /// for a room without a door).
    reached: Vec<bool>,
}

impl Plan {
    pub fn new(scene: &Scene, requested: &EditOp) -> Plan {
        let op = &requested.in_room_frame(scene);
        let target = op.target().and_then(|t| scene.index_of(t));
        let exact = exact_numeric(scene, op);
        let obstacles = exact.as_ref().map(|e| obstacles(scene, e, target)).unwrap_or_default();
        let reached = if scene.room.doors().next().is_some() { crate::layout::reachable(scene) } else { Vec::new() };
        let mut plan = Plan { op: op.clone(), requested: requested.clone(), target, exact, obstacles, cuts_off: Vec::new(), reached };
        if let (Some(e), Some(t), true) = (&plan.exact, target, plan.obstacles.is_empty()) {
            let mut after = scene.clone();
            after.objects[t] = e.clone();
            plan.cuts_off = plan.cut_off(scene, &after);
        }
        plan
    }

    /// The pieces `after` cuts off that the source let a person reach, with why.
    fn cut_off(&self, source: &Scene, after: &Scene) -> Vec<String> {
        if self.reached.is_empty() { Vec::new() } else { conflict::cut_off_from(source, &self.reached, after) }
    }

    /// Whether an added piece at `o` leaves every piece reachable that the source let a person
    /// reach (what [`Self::rejection`] asks of it), for the spot finders.
    fn keeps_ways<'s>(&'s self, source: &'s Scene) -> impl Fn(&Object) -> bool + 's {
        move |o: &Object| conflict::adding_keeps_reach(source, &self.reached, o)
    }

    /// Whether the replacement standing at `o` leaves every piece reachable that the source let
    /// a person reach (what [`Self::rejection`] asks of it), for the replacement's spot.
    fn replacing_keeps_ways<'s>(&'s self, source: &'s Scene) -> impl Fn(&Object) -> bool + 's {
        move |o: &Object| {
            let Some(t) = self.target.filter(|_| !self.reached.is_empty()) else { return true };
            let mut after = source.clone();
            after.objects[t] = o.clone();
            self.cut_off(source, &after).is_empty()
        }
    }

    /// A numeric op whose exact result is taken by something, or closes someone's way.
    pub fn in_conflict(&self) -> bool {
        self.exact.is_some() && (!self.obstacles.is_empty() || !self.cuts_off.is_empty())
    }

    /// The new object an add or replace makes, sized as the real piece of its class that best
    /// matches the op's description (or, without one, `retrieved`: the description and size
    /// the graph model's codes retrieve), standing on the floor (lamps: hung).
    pub fn new_object(&self, scene: &Scene, retrieved: Option<(String, [f32; 3])>) -> Option<Object> {
        let (category, description) = match &self.op {
            EditOp::Add { category, description, .. } | EditOp::Replace { category, description, .. } => (*category, description.trim()),
            _ => return None,
        };
        let (desc, size) = match (description.is_empty(), retrieved) {
            (true, Some((d, s))) => (d, s),
            _ => {
                let piece = best_piece(category, description);
                let size = piece.map(|p| p.size_m).or_else(|| sizes_of(category).map(|s| s.median)).unwrap_or([0.5; 3]);
                let desc = if description.is_empty() { piece.map(|p| p.description.clone()).unwrap_or_default() } else { description.to_string() };
                (desc, size)
            }
        };
        let id = self.new_id(scene, category);
        Some(Object { id, category, description: desc, asset: None, position: [0.0, standing_y(scene, category, size), 0.0], size, yaw: 0.0 })
    }

    fn new_id(&self, scene: &Scene, category: Category) -> String {
        match (&self.op, self.target) {
            (EditOp::Replace { .. }, Some(i)) if scene.objects[i].category == category => scene.objects[i].id.clone(),
            _ => scene.next_id(category),
        }
    }

    /// What the layout holds the target at, given the new object (add, replace).
    pub fn pin(&self, scene: &Scene, new: Option<&Object>) -> Pin {
        match (&self.op, &self.exact, new) {
            (_, Some(e), _) if !self.in_conflict() => Pin::Whole(e.clone()),
            (EditOp::Replace { .. }, _, Some(n)) => match replacement_spot(scene, self.target.expect("validated"), n, &self.replacing_keeps_ways(scene)) {
                Some(spot) => Pin::Whole(spot),
                None => Pin::Size(n.clone()),
            },
            (EditOp::Add { .. }, _, Some(n)) => Pin::Size(n.clone()),
            _ => Pin::Free,
        }
    }

    /// The candidate a model sample gives: `out` is the assembled scene with the changed
    /// object `changed` as the layout model left it.
    ///
    /// `regenerated`: the untouched objects were denoised too (regenerate mode); those that
    /// poke out of the room or into the edited object are settled (the model moved them, we
    /// nudge them clear by at most `settle`).
    pub fn finish(&self, source: &Scene, mut out: Scene, changed: Option<String>, pin: &Pin, settle: Option<f32>, regenerated: bool) -> Candidate {
        let Some(i) = changed.as_deref().and_then(|id| out.index_of(id)) else {
            // A remove: nothing placed.
            if regenerated {
                settle_others(&mut out, None, settle.unwrap_or(0.0));
            }
            let outside = newly_outside(source, &out);
            let rejected = (outside > 0).then(|| format!("{outside} object(s) outside the room"));
            return Candidate { scene: out, changed, source: "model", cost: 0.0, rejected, settled: None, proposal: None };
        };
        let proposal = out.objects[i].clone();
        let (object, source_name, cost_pts) = self.placed(source, &proposal, pin);
        let mut settled = None;
        out.objects[i] = object;
        if let Some(max) = settle.filter(|_| source_name == "model") {
            if let Some(moved) = collision::settled(&out, i, max) {
                settled = Some([moved.position[0] - out.objects[i].position[0], moved.position[2] - out.objects[i].position[2]]);
                out.objects[i] = moved;
            }
        }
        if regenerated {
            settle_others(&mut out, Some(i), settle.unwrap_or(0.0));
        }
        let cost_pts = match (&self.exact, self.target) {
            (Some(want), Some(t)) if source_name == "model" => cost(&self.op, &source.objects[t], want, &out.objects[i]),
            _ => cost_pts,
        };
        let rejected = self.rejection(source, &out, i, source_name);
        let proposal = matches!(self.op, EditOp::Add { .. } | EditOp::Replace { .. }).then_some(proposal);
        Candidate { scene: out, changed, source: source_name, cost: cost_pts, rejected, settled, proposal }
    }

    /// Where the changed object goes for one sample: the pin's box, an add's proposal (or the
    /// nearest spot where its relation holds), a replacement's proposal at its real size, or
    /// the sample as it is; with where that came from and its cost.
    fn placed(&self, source: &Scene, proposal: &Object, pin: &Pin) -> (Object, &'static str, f32) {
        match (&self.op, pin) {
            (_, Pin::Whole(o)) => {
                let mut o = o.clone();
                o.id = proposal.id.clone();
                let moved = self.target.map_or(0.0, |t| xz_dist(&source.objects[t], &o));
                let name = if self.exact.is_some() { "exact" } else { "old-spot" };
                (o, name, if self.exact.is_some() { 0.0 } else { moved * 100.0 })
            }
            (EditOp::Add { reference, .. }, Pin::Size(n)) => match source.reference(reference) {
                Some(reference) => self.place_add(source, proposal, n, &reference),
                None => (n.clone(), "model", 0.0),
            },
            (EditOp::Replace { .. }, Pin::Size(n)) => {
                let mut o = n.clone();
                o.id = proposal.id.clone();
                o.position = [proposal.position[0], n.position[1], proposal.position[2]];
                o.yaw = proposal.yaw;
                (o, "model", 0.0)
            }
            _ => {
                let (want, src) = (self.exact.as_ref().unwrap_or(proposal), self.target.map(|t| &source.objects[t]).unwrap_or(proposal));
                (proposal.clone(), "model", cost(&self.op, src, want, proposal))
            }
        }
    }

    /// The rule the add keeps, if one applies to it (`layout::arrange`).
    fn arrangement(&self, reference: &Object) -> Option<(Rule, Place)> {
        arrangement(&self.requested, reference)
    }

    /// Where an add stands: the model's proposal when it keeps the add's rule (or, without one,
    /// its relation) and is free; else the rule's best free spot; else the nearest spot where
    /// the relation holds; else the free spot nearest the reference.
    fn place_add(&self, source: &Scene, proposal: &Object, n: &Object, reference: &Object) -> (Object, &'static str, f32) {
        let EditOp::Add { relation, .. } = &self.op else { unreachable!("place_add is called for adds") };
        let mut o = n.clone();
        o.id = proposal.id.clone();
        o.position = [proposal.position[0], n.position[1], proposal.position[2]];
        let arranged = self.arrangement(reference).map(|(rule, place)| (rule, place, arrange::spots(source, n, reference, rule, place)));
        let keeps = self.keeps_ways(source);
        if self.kept_as_proposed(source, &mut o, reference, arranged.as_ref()) && keeps(&o) {
            return (o, "model", 0.0);
        }
        if let Some((rule, _, spots)) = &arranged {
            if let Some(mut p) = first_free_spot(source, spots, &keeps) {
                p.id = o.id.clone();
                let d = xz_dist(&p, &o);
                return (p, rule.name(), d * 100.0);
            }
        }
        if let Some(p) = place_in_relation(source, &o, *relation, reference, Some([o.position[0], o.position[2]]), None, &keeps) {
            let d = xz_dist(&p, &o);
            (p, "relation", d * 100.0)
        } else if let Some(p) = crate::ops::place::nearest_usable_spot(source, &o, reference, &keeps) {
            // No free spot meets the relation: where a designer would put it instead,
            // the free spot nearest the reference, against nothing it would block.
            let d = xz_dist(&p, reference);
            (p, NEAREST_FREE, RELATION_MISSED + d * 100.0)
        } else {
            (o, "model", 0.0)
        }
    }

    /// Whether an add's proposal `o` (at the new piece's size) stands as asked: by its rule
    /// (`arranged`: the rule, place and spots), turned as the rule's spot nearest it, or without
    /// one in its relation, turned the sensible way; free, and not across a window. Sets `o`'s
    /// yaw (and by a rule its size and height) either way.
    fn kept_as_proposed(&self, source: &Scene, o: &mut Object, reference: &Object, arranged: Option<&(Rule, Place, Vec<Object>)>) -> bool {
        let EditOp::Add { relation, .. } = &self.op else { return false };
        let kept = match arranged {
            Some((rule, place, spots)) => {
                if let Some(s) = nearest_spot(spots, [o.position[0], o.position[2]]) {
                    (o.yaw, o.size, o.position[1]) = (s.yaw, s.size, s.position[1]);
                }
                arrange::check(source, o, reference, *rule, *place).is_none() && is_free(source, o, None)
            }
            None => {
                o.yaw = sensible_yaw(source, o.category, [o.position[0], o.position[2]], Some(reference));
                relation_holds(o, reference, *relation) && is_free(source, o, None)
            }
        };
        // A tall piece across a window only where the safety net finds no other spot either.
        kept && !crate::ops::place::covers_a_window(source, o)
    }

    /// Where the layout guidance pulls an add whose current estimate stands at `at` (`[x, z]`;
    /// `n`: the new piece at its size): nowhere when it already stands as asked
    /// ([`Self::kept_as_proposed`]); else the free spot of its rule nearest it, or the nearest
    /// spot in its relation's sector: the spots the safety net chooses from, nearest the model.
    /// `ways`: the spot must also keep every piece reachable.
    pub fn guide_toward(&self, source: &Scene, at: [f32; 2], n: &Object, ways: bool) -> Pull {
        let EditOp::Add { relation, reference, .. } = &self.op else { return Pull::Nowhere };
        let Some(reference) = source.reference(reference) else { return Pull::Nowhere };
        let mut o = n.clone();
        o.position = [at[0], n.position[1], at[1]];
        let arranged = self.arrangement(&reference).map(|(rule, place)| (rule, place, arrange::spots(source, n, &reference, rule, place)));
        let all_ways = self.keeps_ways(source);
        let keeps: &dyn Fn(&Object) -> bool = if ways { &all_ways } else { &|_| true };
        if self.kept_as_proposed(source, &mut o, &reference, arranged.as_ref()) && keeps(&o) {
            return Pull::Kept;
        }
        let spot = arranged.and_then(|(_, _, spots)| nearest_free_spot(source, &spots, at, keeps));
        // Within the relation's sector only: where only a spot across the room would do, the
        // safety net's search of the whole floor decides, not a pull across the room.
        match spot.or_else(|| crate::ops::place::place_in_relation_sector(source, &o, *relation, &reference, Some(at), keeps)) {
            Some(spot) => Pull::Toward([spot.position[0], spot.position[2]]),
            None => Pull::Nowhere,
        }
    }

    /// Why an add placed from `placed_by` does not stand where it was asked to: its rule when
    /// it was placed by (or kept for) the rule, else its relation; nothing for an add placed at
    /// the nearest free spot on purpose.
    fn add_miss(&self, source: &Scene, o: &Object, reference: &Object, placed_by: &str) -> Option<String> {
        let EditOp::Add { relation, .. } = &self.op else { return None };
        if placed_by == NEAREST_FREE {
            return None;
        }
        match self.arrangement(reference).filter(|(rule, _)| placed_by == "model" || placed_by == rule.name()) {
            Some((rule, place)) => arrange::check(source, o, reference, rule, place).map(|why| format!("the {} rule is not kept: {why}", rule.name())),
            None if !relation_holds(o, reference, *relation) => {
                let got = crate::scene::graph::relation(o, reference).map_or("no relation".to_string(), |g| g.name().to_string());
                Some(format!("relation not met ({got} instead of {})", relation.name()))
            }
            None => None,
        }
    }

    /// What an add did, in the words it was asked in ("in front of desk-1 (its front)").
    fn add_message(&self, source: &Scene, a: &Object, kept: &Candidate) -> String {
        let EditOp::Add { relation, reference, frame, .. } = &self.requested else { return format!("{} done", a.id) };
        let said = match frame {
            crate::ops::Frame::Object => format!("{} {reference} (its own {})", relation.name(), if relation.loose() == crate::scene::graph::Relation::InFrontOf { "front" } else { "sides" }),
            crate::ops::Frame::Room => format!("{} {reference}", relation.name()),
        };
        let moved = kept.cost / 100.0;
        let rule = source.reference(reference).and_then(|r| self.arrangement(&r));
        let said = if a.category.is_lamp() { format!("{said}, hung from the ceiling {:.2} m tall, its bottom {:.2} m over the floor", a.size[1], a.bottom()) } else { said };
        match (kept.source, rule) {
            (NEAREST_FREE, _) => format!("added {} near {reference}: no free spot is {said}, so it stands at the free spot nearest to it", a.id),
            ("relation", Some((rule, _))) => format!("added {} {said}: no free spot keeps the {} rule, so it stands where the relation holds", a.id, rule.name()),
            ("relation", None) => format!("added {} {said} (moved {moved:.2} m from the model's proposal to make it hold)", a.id),
            (_, Some((rule, _))) if kept.source == rule.name() => format!("added {} {said} by the {} rule (moved {moved:.2} m from the model's proposal)", a.id, rule.name()),
            (_, Some((rule, _))) => format!("added {} {said}, keeping the {} rule", a.id, rule.name()),
            _ => format!("added {} {said}", a.id),
        }
    }

    /// Why the changed object `i` of `out` is not acceptable (`placed_by`: where it came from).
    fn rejection(&self, source: &Scene, out: &Scene, i: usize, placed_by: &str) -> Option<String> {
        let o = &out.objects[i];
        if let (Some(t), Some(_)) = (self.target, &self.exact) {
            if !conflict::does_some_of(&self.op, &source.objects[t], o) {
                return Some("does not do any of the op".into());
            }
            // A sample that stops where a designer would not (legroom lost, mid-room) is no better
            // than the geometric stop there.
            if let Some(why) = conflict::unsensible_stop(source, t, &self.op, o) {
                return Some(why);
            }
        }
        if let Some(why) = self.op.reference().and_then(|r| out.reference(r)).and_then(|r| self.add_miss(source, o, &r, placed_by)) {
            return Some(why);
        }
        let mut others = out.clone();
        others.objects.remove(i);
        let skip = self.target.filter(|_| self.exact.is_some() || matches!(self.op, EditOp::Replace { .. }));
        let doors = conflict::doors_in_the_way(source, o, skip);
        (!doors.is_empty())
            .then(|| format!("blocks {}", doors.join(", ")))
            .or_else(|| conflict::collision_rejection(&others, o, None))
            .or_else(|| {
                // `o` itself is inside here (`rejection` said so), so these are the others.
                let outside = newly_outside(source, out);
                (outside > 0).then(|| format!("{outside} other object(s) outside the room"))
            })
            .or_else(|| newly_blocking(source, out, i))
            .or_else(|| self.cut_off(source, out).first().map(|why| format!("cuts off {why}")))
    }

    /// The geometric alternatives of a numeric op in conflict, as candidates.
    pub fn geometric(&self, source: &Scene) -> Vec<Candidate> {
        let (Some(exact), Some(i)) = (&self.exact, self.target) else { return Vec::new() };
        if !self.in_conflict() {
            return Vec::new();
        }
        alternatives(source, i, &self.op, exact)
            .into_iter()
            .map(|a| {
                let mut scene = source.clone();
                let c = cost(&self.op, &source.objects[i], exact, &a.object);
                scene.objects[i] = a.object;
                let rejected = a.rejected.or_else(|| self.cut_off(source, &scene).first().map(|why| format!("cuts off {why}")));
                Candidate { scene, changed: Some(source.objects[i].id.clone()), source: a.source, cost: c, rejected, settled: None, proposal: None }
            })
            .collect()
    }

    /// The report of the kept candidate among all tried ones.
    pub fn report(&self, source: &Scene, tried: &[Candidate], kept: usize) -> OpReport {
        let kept_c = &tried[kept];
        let achieved = kept_c.changed.as_deref().and_then(|id| kept_c.scene.get(id));
        let feasible = kept_c.rejected.is_none();
        let src = self.target.map(|t| &source.objects[t]);
        let shortfall = match (src, achieved, &self.op) {
            (Some(s), Some(a), EditOp::Translate { .. } | EditOp::Rotate { .. } | EditOp::Scale { .. }) => conflict::shortfall(&self.op, s, a),
            (Some(s), Some(a), EditOp::Replace { .. }) => xz_dist(s, a),
            _ => 0.0,
        };
        let candidates: Vec<CandidateReport> = tried
            .iter()
            .enumerate()
            .map(|(k, c)| CandidateReport {
                source: c.source.to_string(),
                accepted: k == kept,
                rejected: if k == kept { None } else { Some(c.rejected.clone().unwrap_or_else(|| "farther from the request".into())) },
                cost: Some(c.cost),
            })
            .collect();
        let message = self.message(source, kept_c, achieved, feasible);
        OpReport {
            requested: self.requested.clone(),
            achieved: achieved.map(conflict::BoxReport::of),
            shortfall,
            obstacles: self.obstacles.clone(),
            candidates,
            settled: kept_c.settled,
            proposal: kept_c.proposal.as_ref().map(conflict::Proposal::of),
            moved_from_proposal: kept_c.proposal.as_ref().zip(achieved).map(|(p, a)| xz_dist(p, a)),
            feasible,
            message,
        }
    }

    fn message(&self, source: &Scene, kept: &Candidate, achieved: Option<&Object>, feasible: bool) -> String {
        if !feasible {
            let why = kept.rejected.clone().unwrap_or_else(|| "objects outside the room".into());
            let who = match (self.obstacles.is_empty(), self.cuts_off.first()) {
                (false, _) => format!(" ({} in the way)", self.obstacles.join(", ")),
                (true, Some(why)) => format!(" (done as asked it cuts off {why})"),
                (true, None) => String::new(),
            };
            if let (EditOp::Replace { target, .. }, Some(new)) = (&self.op, kept.changed.as_deref().and_then(|id| kept.scene.get(id))) {
                let limit = crate::ops::place::MAX_REPLACE_SHIFT;
                return format!("no free result found: the new piece ({:.2} × {:.2} m) fits nowhere within {limit} m of {target}'s spot, clear of the furniture, the doors and every way (the best candidate {why})", new.size[0], new.size[2]);
            }
            return format!("no free result found{who}: the best candidate {why}");
        }
        match (self.target.map(|t| &source.objects[t]), achieved, &self.exact) {
            (Some(s), Some(a), Some(e)) => conflict::numeric_message(&self.op, s, e, a, &self.obstacles, if self.in_conflict() { kept.source } else { "exact" }),
            (_, Some(a), None) if self.op.kind() == OpKind::Add => self.add_message(source, a, kept),
            (_, Some(a), None) => match (&self.op, kept.source) {
                (EditOp::Replace { target, .. }, "old-spot") if kept.cost > 0.0 => {
                    format!("replaced {target} with {}, moved {:.2} m to fit its real size", a.id, kept.cost / 100.0)
                }
                (EditOp::Replace { target, .. }, _) => format!("replaced {target} with {}", a.id),
                _ => format!("{} done", a.id),
            },
            _ if self.op.kind() == OpKind::Remove => format!("removed {}", self.op.target().unwrap_or_default()),
            _ => "done".into(),
        }
    }
}

/// Every object but `edited` that is outside the room or in the edited object's way, moved
/// clear by the smallest shift of at most `max` (when one exists).
fn settle_others(out: &mut Scene, edited: Option<usize>, max: f32) {
    if max <= 0.0 {
        return;
    }
    for j in 0..out.objects.len() {
        if Some(j) == edited {
            continue;
        }
        let in_the_way = edited.is_some_and(|i| collision::collides(&out.objects[i], &out.objects[j]));
        if in_the_way || !collision::inside_room(&out.room, &out.objects[j]) {
            if let Some(moved) = collision::settled(out, j, max) {
                out.objects[j] = moved;
            }
        }
    }
}

fn xz_dist(a: &Object, b: &Object) -> f32 {
    ((a.position[0] - b.position[0]).powi(2) + (a.position[2] - b.position[2]).powi(2)).sqrt()
}

/// The best of `candidates`: the acceptable one closest to the request (first on ties), else
/// the first.
pub fn choose(candidates: &[Candidate]) -> Option<usize> {
    let ok = candidates.iter().enumerate().filter(|(_, c)| c.rejected.is_none()).min_by(|a, b| a.1.cost.total_cmp(&b.1.cost)).map(|(i, _)| i);
    ok.or(if candidates.is_empty() { None } else { Some(0) })
}

/// Objects of `out` outside the room that were inside it (or absent) in `source`: a room
/// drawn elsewhere may come with a piece through a wall, and an edit is not to blame for it.
/// The first piece of `out` other than index `i` that stands in a door's zone where it did not
/// in `source` (regenerate mode moves them all), with the doors.
fn newly_blocking(source: &Scene, out: &Scene, i: usize) -> Option<String> {
    out.objects.iter().enumerate().filter(|&(j, _)| j != i).find_map(|(_, o)| {
        let doors = conflict::doors_in_the_way(source, o, source.index_of(&o.id));
        (!doors.is_empty()).then(|| format!("{} blocks {}", o.id, doors.join(", ")))
    })
}

fn newly_outside(source: &Scene, out: &Scene) -> usize {
    collision::out_of_room(out).into_iter().filter(|&i| !outside_in(source, &out.objects[i].id)).count()
}

fn outside_in(scene: &Scene, id: &str) -> bool {
    scene.get(id).is_some_and(|o| !collision::inside_room(&scene.room, o))
}
