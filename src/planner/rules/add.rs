//! Add clauses: what to add (category, count, description) and where (relations to an object,
//! a door or window, between two things, against an opening's wall, or next to the largest
//! object when no place is given).

use super::phrases::{Elem, Phrase, RefTo, build_elems};
use super::space::{front_relation, head_at, local_side_gaps, side_gaps, vec_dir, HeadAt};
use super::state::State;
use super::wording::{allowed, not_in_room, opening_not_furniture};
use crate::layout::arrange;
use crate::planner::aabb_half;
use crate::planner::lexicon::{self, Det, Head, RelKind};
use crate::planner::parser::{Item, Np, NpHead, Prep};
use crate::planner::PlanError;
use crate::ops::{Direction, EditOp, Frame};
use crate::scene::graph::{CLOSE_DISTANCE, Relation};
use crate::scene::{Category, Object};

/// New objects one add phrase may ask for ("add eight chairs"); more is refused, not read as one.
const MAX_ADD_COUNT: u32 = 8;

/// A new piece to add: its phrase and the first place said after it.
struct Spec {
    phrase: Phrase,
    loc: Option<Elem>,
}

/// Pairs each new piece's phrase with the first place said after it ("by the bed" is next to
/// it); a wall alone is no place for a new piece.
fn add_specs(items: &[Item]) -> Result<Vec<Spec>, PlanError> {
    let elems = build_elems(items);
    let mut specs: Vec<Spec> = Vec::new();
    for e in elems {
        match e {
            Elem::Np(p) => specs.push(Spec { phrase: p, loc: None }),
            e @ (Elem::Rel { .. } | Elem::Pos(_) | Elem::Between { .. } | Elem::WallOf { .. }) => {
                if let Some(s) = specs.last_mut()
                    && s.loc.is_none()
                {
                    s.loc = Some(e);
                }
            }
            Elem::PrepNp(Prep::To | Prep::By | Prep::With, p) => {
                if let Some(s) = specs.last_mut()
                    && s.loc.is_none()
                {
                    s.loc = Some(Elem::Rel {
                        kind: RelKind::Side,
                        closely: false,
                        text: format!("by {}", p.np.text),
                        reference: RefTo::Phrase(Box::new(p)),
                    });
                }
            }
            Elem::Item(Item::Wall { .. }) => {
                return Err(PlanError::NotUnderstood(
                    "a new object is placed relative to another object, not a wall; e.g. “add a shelf above the desk”".into(),
                ));
            }
            _ => {}
        }
    }
    if specs.is_empty() {
        return Err(PlanError::NotUnderstood("add what? e.g. “add a nightstand next to the bed”".into()));
    }
    Ok(specs)
}

impl State<'_> {
    pub(super) fn add(&mut self, items: &[Item]) -> Result<(Vec<String>, Option<Head>), PlanError> {
        let specs = add_specs(items)?;
        let mut used = Vec::new();
        let mut head_out = None;
        for spec in specs {
            let (head, category, count) = self.new_piece(&spec.phrase)?;
            let description = new_description(&spec.phrase.np, category);
            let (reference, relations, frame) = self.add_place(spec.loc.as_ref(), category, count)?;
            let mut added = Vec::new();
            for relation in relations {
                let op = EditOp::Add { frame, category, description: description.clone(), relation, reference: reference.clone() };
                if let Some(id) = self.push(op)? {
                    added.push(id);
                }
            }
            // "… and a lamp above it": "it" is the object just added.
            self.ctx.last = added.clone();
            self.ctx.last_head = Some(head);
            used.extend(added);
            head_out = Some(head);
        }
        Ok((used, head_out))
    }

    /// What one add phrase asks for: its head, the category to add in this room, and how many
    /// (refused past [`MAX_ADD_COUNT`], or when a definite phrase names an object already there).
    fn new_piece(&mut self, phrase: &Phrase) -> Result<(Head, Category, usize), PlanError> {
        let np = &phrase.np;
        let room = self.scene.room.room_type;
        let head = self.new_head(np)?;
        let noun = match &np.head {
            NpHead::Noun(_, n) => n.clone(),
            _ => "object".into(),
        };
        // "add a chair at the head of the table": "the table" is one the room has, never a
        // second one to add.
        if np.det == Some(Det::Definite)
            && let Ok(id) = self.ground_one(phrase)
        {
            return Err(PlanError::NotUnderstood(format!(
                "“{}” is already in the room ({id}); to add one more say “add another {noun}”, or say where the new piece goes relative to it",
                np.text
            )));
        }
        let category = head.new_category(room).ok_or_else(|| not_in_room(&noun, room))?;
        if category.is_lamp() && (noun.contains("lamp") || noun.contains("light")) && !noun.contains("pendant") && !noun.contains("ceiling") {
            self.note(format!(
                "EditRoom has no floor or table lamps: “{noun}” is a {} hung from the ceiling, its bottom at 2.0 m or higher over the floor",
                category.label()
            ));
        }
        let count = np.count.unwrap_or(1).max(1);
        if count > MAX_ADD_COUNT {
            return Err(PlanError::Invalid(format!(
                "“{}”: add at most {MAX_ADD_COUNT} objects in one command",
                np.text
            )));
        }
        Ok((head, category, count as usize))
    }

    /// The furniture head of an add phrase ("one" is the last one named); an id, a door or
    /// window, or a thing EditRoom has no category for is refused with what to say instead.
    fn new_head(&self, np: &Np) -> Result<Head, PlanError> {
        let room = self.scene.room.room_type;
        match &np.head {
            NpHead::Noun(h, _) => Ok(*h),
            NpHead::One => self.ctx.last_head.ok_or_else(|| {
                PlanError::NotUnderstood(format!("“{}”: one what? Name the kind of object", np.text))
            }),
            NpHead::NonFurniture(name) => Err(PlanError::NotUnderstood(format!(
                "EditRoom has no {name} category; it can add: {}",
                allowed(room)
            ))),
            NpHead::Opening(_) => Err(opening_not_furniture(&np.text)),
            NpHead::Id(id) => Err(PlanError::NotUnderstood(format!(
                "{id} is already in the room; to add a copy say “add another …”"
            ))),
            _ => Err(PlanError::NotUnderstood(format!(
                "add what? “{}” is not a kind of furniture",
                np.text
            ))),
        }
    }

    /// Where `count` new `category` pieces go: the reference (an object, door or window), one
    /// relation per piece, and their frame.
    fn add_place(&mut self, loc: Option<&Elem>, category: Category, count: usize) -> Result<(String, Vec<Relation>, Frame), PlanError> {
        Ok(match loc {
            Some(Elem::Rel { kind, closely, reference, text }) => {
                self.add_place_rel(*kind, *closely, reference, text, category, count)?
            }
            Some(Elem::Between { text, closely, a, b }) => {
                let (r, rel) = self.add_between(text, a, b.as_deref(), *closely)?;
                (r, vec![rel; count], Frame::Room)
            }
            Some(Elem::WallOf { of, .. }) => {
                let r = self.ground_one(of)?;
                let Some(opening) = self.opening(&r) else {
                    return Err(PlanError::NotUnderstood(format!(
                        "a new object is placed relative to another object, not a wall; e.g. “add a shelf next to {}”",
                        of.np.text
                    )));
                };
                let (rel, note) = crate::planner::openings::against_wall_of(&self.scene, &opening, category)?;
                self.note(note);
                (r, vec![rel; count], Frame::Room)
            }
            Some(Elem::Pos(v)) => {
                let anchor = self.anchor(category)?;
                let kind = match vec_dir(*v) {
                    Some(Direction::Left) => RelKind::Left,
                    Some(Direction::Right) => RelKind::Right,
                    Some(Direction::Front) => RelKind::Front,
                    Some(Direction::Back) => RelKind::Behind,
                    None => RelKind::Side,
                };
                self.note(format!(
                    "placed relative to {anchor}, the largest object (say “next to the …” to choose)"
                ));
                let o = self.obj(&anchor)?;
                let relations = self.room_relations(&o, category, kind, false, count)?;
                (anchor, relations, Frame::Room)
            }
            _ => {
                let anchor = self.anchor(category)?;
                let kind = if category.is_lamp() { RelKind::Above } else { RelKind::Side };
                self.note(format!(
                    "no place given: put the {} {} {anchor}, the largest object (say where, e.g. “next to the desk”)",
                    category.label(),
                    if category.is_lamp() { "above" } else { "next to" }
                ));
                let o = self.obj(&anchor)?;
                let (relations, frame) = self.add_relations(&o, category, kind, false, count)?;
                (anchor, relations, frame)
            }
        })
    }

    /// A relation phrase as the place of an add: to an object (its own frame where it has a
    /// front) or to a door or window (`openings::add_relations`).
    fn add_place_rel(
        &mut self,
        kind: RelKind,
        closely: bool,
        reference: &RefTo,
        text: &str,
        category: Category,
        count: usize,
    ) -> Result<(String, Vec<Relation>, Frame), PlanError> {
        let r = match reference {
            RefTo::Phrase(p) => self.ground_one(p)?,
            RefTo::Previous => self
                .ctx
                .last
                .first()
                .cloned()
                .ok_or_else(|| PlanError::NotUnderstood(format!("“{text}” of what? Name the object")))?,
            RefTo::Missing => {
                return Err(PlanError::NotUnderstood(format!("“{}” what? Name the object", text.trim())));
            }
        };
        let (relations, frame) = match self.opening(&r) {
            Some(opening) => {
                let said = match reference {
                    RefTo::Phrase(p) => format!("{text} {}", p.np.text),
                    _ => text.to_string(),
                };
                let (rels, note) =
                    crate::planner::openings::add_relations(&self.scene, &opening, kind, closely, count, &said)?;
                self.note(note);
                (rels, Frame::Room)
            }
            None => {
                let o = self.obj(&r)?;
                self.add_relations(&o, category, kind, closely, count)?
            }
        };
        Ok((r, relations, frame))
    }

    /// "add a chair between the door and the bed": next to the end that is furniture (the first
    /// if both are, or both are doors or windows), on its side toward the other end, "closely"
    /// when the ends are under twice the scene graph's close distance apart, so the new piece
    /// stands about halfway.
    fn add_between(
        &mut self,
        text: &str,
        a: &Phrase,
        b: Option<&Phrase>,
        closely: bool,
    ) -> Result<(String, Relation), PlanError> {
        let (ra, rb) = self.between_ends(text, a, b)?;
        let (base, other) =
            if self.opening(&ra.id).is_some() && self.opening(&rb.id).is_none() { (rb, ra) } else { (ra, rb) };
        let v = [other.position[0] - base.position[0], other.position[2] - base.position[2]];
        let dist = v[0].hypot(v[1]);
        if dist < 0.01 {
            return Err(PlanError::NotUnderstood(format!(
                "{} and {} are at the same spot; there is no room between them",
                base.id, other.id
            )));
        }
        let d = crate::planner::openings::direction_of(v);
        if let Some(opening) = self.opening(&base.id) {
            let span = crate::planner::openings::span(&self.scene, &opening)?;
            if d.vector()[0] * span.inward[0] + d.vector()[1] * span.inward[1] < -0.5 {
                return Err(PlanError::NotUnderstood(format!(
                    "“{text} {} and …”: the way from {} to {} leaves the room; name furniture as one end",
                    a.np.text, base.id, other.id
                )));
            }
        }
        let rel = crate::planner::openings::relation_toward(d, closely || dist < 2.0 * CLOSE_DISTANCE);
        self.note(format!("“{text}” {} and {}: {rel} {}, on its side toward {}", base.id, other.id, base.id, other.id));
        Ok((base.id.clone(), rel))
    }

    /// The largest non-lamp object: where an add with no place goes.
    fn anchor(&self, category: Category) -> Result<String, PlanError> {
        self.scene
            .objects
            .iter()
            .filter(|o| !o.category.is_lamp())
            .max_by(|a, b| (a.size[0] * a.size[2]).total_cmp(&(b.size[0] * b.size[2])))
            .map(|o| o.id.clone())
            .ok_or_else(|| {
                PlanError::NotUnderstood(format!(
                    "the room has nothing to place the new {} next to; add it by dragging it in the view",
                    category.label()
                ))
            })
    }

    /// The relations of `count` new pieces said to stand `kind` of `r`, and their frame: the
    /// reference's own front, sides and back where it has a front a designer speaks of
    /// ("in front of the desk", "beside the wardrobe"); room directions otherwise, and always
    /// for "left of" and "right of".
    fn add_relations(
        &mut self,
        r: &Object,
        category: Category,
        kind: RelKind,
        closely: bool,
        count: usize,
    ) -> Result<(Vec<Relation>, Frame), PlanError> {
        if arrange::has_front(r.category)
            && let Some(rels) = self.object_relations(r, category, kind, closely, count)
        {
            return Ok((rels, Frame::Object));
        }
        Ok((self.room_relations(r, category, kind, closely, count)?, Frame::Room))
    }

    /// Object-frame relations (see [`Self::add_relations`]); `None` for the kinds that stay in
    /// room directions.
    fn object_relations(&mut self, r: &Object, category: Category, kind: RelKind, closely: bool, count: usize) -> Option<Vec<Relation>> {
        let near = closely || beside_is_close(r, category);
        let pick = |rel: Relation| if near { closely_of(rel) } else { rel };
        let close = |rel: Relation| if closely { closely_of(rel) } else { rel };
        let (left, right) = local_side_gaps(&self.scene, r);
        let freer = if right > left + 0.01 { Relation::RightOf } else { Relation::LeftOf };
        let spread = |first: Relation| -> Vec<Relation> { (0..count).map(|k| pick(if k % 2 == 0 { first } else { reverse_side(first) })).collect() };
        let rels = match kind {
            RelKind::Front => vec![close(Relation::InFrontOf); count],
            RelKind::Behind => vec![close(Relation::Behind); count],
            RelKind::Facing => {
                self.note(format!("“facing” {}: in front of its own front, turned to it", r.id));
                vec![Relation::InFrontOf; count]
            }
            RelKind::Head => match head_at(r) {
                HeadAt::Front => vec![Relation::InFrontOf; count],
                HeadAt::FrontAndBack => {
                    self.note(format!("“at the head of” {}: at its front end, on its long axis", r.id));
                    vec![Relation::InFrontOf; count]
                }
                HeadAt::Sides => {
                    let side = if freer == Relation::RightOf { "right" } else { "left" };
                    let at = if r.category.is_bed() { format!("beside its head end, on its own {side}") } else { format!("at its own {side} end") };
                    self.note(format!("“at the head of” {}: {at}, the side with more free space", r.id));
                    spread(freer)
                }
            },
            RelKind::Side | RelKind::Nearest => {
                let rels = spread(freer);
                self.note(format!("“next to” {}: {} it (its own side), the side with more free space", r.id, freer.name()));
                rels
            }
            RelKind::BothSides => (0..count.max(2)).map(|k| pick(if k % 2 == 0 { Relation::LeftOf } else { Relation::RightOf })).collect(),
            _ => return None,
        };
        Some(rels)
    }

    /// Room-frame relations (see [`Self::add_relations`]).
    fn room_relations(
        &mut self,
        r: &Object,
        category: Category,
        kind: RelKind,
        closely: bool,
        count: usize,
    ) -> Result<Vec<Relation>, PlanError> {
        let close = |rel: Relation| if closely { closely_of(rel) } else { rel };
        Ok(match kind {
            RelKind::Left => vec![close(Relation::LeftOf); count],
            RelKind::Right => vec![close(Relation::RightOf); count],
            RelKind::Front | RelKind::Head => vec![close(Relation::InFrontOf); count],
            RelKind::Behind => vec![close(Relation::Behind); count],
            RelKind::Above => vec![Relation::Above; count],
            RelKind::Below => vec![Relation::Below; count],
            RelKind::Facing => {
                let rel = front_relation(r);
                self.note(format!("“facing” {}: {} it (its front side)", r.id, rel));
                vec![rel; count]
            }
            RelKind::Side | RelKind::Nearest => {
                let (left, right) = side_gaps(&self.scene, r);
                let first = if right > left + 0.01 { Relation::RightOf } else { Relation::LeftOf };
                let near = closely || beside_is_close(r, category);
                let pick = |rel: Relation| if near { closely_of(rel) } else { rel };
                let rels: Vec<Relation> =
                    (0..count).map(|k| pick(if k % 2 == 0 { first } else { reverse_side(first) })).collect();
                self.note(format!(
                    "“next to” {}: {} it, the side with more free space",
                    r.id,
                    rels.first().map(|r| r.name()).unwrap_or("left of")
                ));
                rels
            }
            RelKind::BothSides => {
                let near = closely || beside_is_close(r, category);
                let pick = |rel: Relation| if near { closely_of(rel) } else { rel };
                let n = count.max(2);
                (0..n).map(|k| pick(if k % 2 == 0 { Relation::LeftOf } else { Relation::RightOf })).collect()
            }
            RelKind::Between => {
                return Err(PlanError::NotUnderstood(format!("between {} and what? Name both ends", r.id)));
            }
        })
    }
}

fn closely_of(r: Relation) -> Relation {
    match r {
        Relation::LeftOf => Relation::CloselyLeftOf,
        Relation::RightOf => Relation::CloselyRightOf,
        Relation::InFrontOf => Relation::CloselyInFrontOf,
        Relation::Behind => Relation::CloselyBehind,
        r => r,
    }
}

fn reverse_side(r: Relation) -> Relation {
    match r {
        Relation::LeftOf => Relation::RightOf,
        _ => Relation::LeftOf,
    }
}

/// Whether a new `category` object placed beside `r` (a small gap between their boxes) ends up
/// with centres under the scene graph's 1 m "closely" threshold.
fn beside_is_close(r: &Object, category: Category) -> bool {
    let (rhx, _) = aabb_half(r);
    rhx + 0.05 + lexicon::typical_size(category)[0] / 2.0 < CLOSE_DISTANCE
}

/// "a small white nightstand" from the noun phrase; "one" becomes the category's name, plurals
/// become singular, "another"/"two" become "a".
pub(super) fn new_description(np: &Np, category: Category) -> String {
    let label = category.label();
    let mut body: Vec<String> = np.body.split(' ').filter(|w| !w.is_empty()).map(str::to_string).collect();
    for w in body.iter_mut() {
        if w == "one" || w == "ones" {
            *w = label.clone();
        }
    }
    if np.plural
        && let NpHead::Noun(_, noun) = &np.head
        && let Some(last) = noun.split(' ').next_back()
        && let Some(pos) = body.iter().rposition(|w| w == last)
    {
        body[pos] = lexicon::singular(last).into_owned();
    }
    // Drop leading "other"/"more"/"new" left from "another"/"one more".
    while body.first().is_some_and(|w| matches!(w.as_str(), "more" | "other" | "extra" | "additional" | "second")) {
        body.remove(0);
    }
    if body.is_empty() {
        body.push(label);
    }
    let text = body.join(" ");
    // "an armchair", "an l-shaped sofa" (a lone letter is read by its name).
    let first = text.split([' ', '-']).next().unwrap_or("");
    let vowel_sound = text.starts_with(['a', 'e', 'i', 'o', 'u'])
        || (first.chars().count() == 1 && first.starts_with(['f', 'h', 'l', 'm', 'n', 'r', 's', 'x']));
    let article = if vowel_sound { "an" } else { "a" };
    format!("{article} {text}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::rules::fixtures::{plan, plan_in, with_openings};

    fn add(category: Category, relation: Relation, reference: &str) -> EditOp {
        EditOp::Add { frame: Default::default(), category, description: format!("a {}", category.label()), relation, reference: reference.into() }
    }

    #[test]
    fn an_add_count_over_the_limit_is_refused_not_read_as_one() {
        let e = plan("add 9 nightstands next to the bed").unwrap_err();
        assert_eq!(e.to_string(), "“9 nightstands”: add at most 8 objects in one command");
        let e = plan("add twelve nightstands next to the bed").unwrap_err();
        assert_eq!(e.to_string(), "“twelve nightstands”: add at most 8 objects in one command");
        let ops = plan("add 2 nightstands next to the bed").unwrap().ops;
        assert_eq!(ops.len(), 2);
        assert!(ops.iter().all(|o| matches!(o, EditOp::Add { category: Category::Nightstand, .. })), "{ops:?}");
    }

    #[test]
    fn doors_and_windows_are_places_for_adds() {
        let s = with_openings();
        let ops = |c: &str| plan_in(&s, c).unwrap_or_else(|e| panic!("{c}: {e}")).ops;
        assert_eq!(ops("add a desk under the window"), [add(Category::Desk, Relation::CloselyInFrontOf, "window-1")]);
        assert_eq!(
            ops("add a desk in front of window-1"),
            [add(Category::Desk, Relation::CloselyInFrontOf, "window-1")]
        );
        // Along the door's wall, toward the back, where the wall is free up to the wardrobe.
        assert_eq!(ops("add a cabinet next to the door"), [add(Category::Cabinet, Relation::CloselyBehind, "door-1")]);
        // In front of a door is past its zone: not "closely".
        assert_eq!(ops("add a desk in front of the door"), [add(Category::Desk, Relation::RightOf, "door-1")]);
        assert_eq!(
            ops("add a wardrobe against the wall with the window"),
            [add(Category::Wardrobe, Relation::CloselyRightOf, "window-1")]
        );
        assert_eq!(
            ops("add a chair between the door and the bed"),
            [add(Category::Chair, Relation::LeftOf, "double_bed-1")]
        );
        // "… and a lamp above it": "it" is the new desk, not the window.
        let o = ops("add a desk under the window and a pendant lamp above it");
        assert_eq!(o[1], add(Category::PendantLamp, Relation::Above, "desk-1"));
        for (command, words) in [
            ("add a shelf above the window", "“above the window”"),
            ("add a desk behind the window", "outside the room"),
            ("add a cabinet left of the door", "outside the room"),
            ("add a cabinet under the door", "nothing stands under a door"),
            ("add a window next to the bed", "part of the room"),
            ("add a chair between the door and", "and what?"),
        ] {
            let e = plan_in(&s, command).unwrap_err().to_string();
            assert!(e.contains(words) && !e.contains('\n'), "{command}: {e}");
        }
    }
}
