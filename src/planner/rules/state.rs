//! The planner's state over one command (the scene as the ops so far leave it, the ops, the
//! notes, who "it" is), what each clause's verb does, and the grounding of its mentions. The ops
//! themselves are built in `translate`, `rotate`, `scale`, `replace` and `add`.

use super::defaults::Defaults;
use super::phrases::{Elem, Phrase, Post, RefTo, build_elems, group};
use super::wording::{EXAMPLE, allowed};
use crate::planner::grounding::{self, Context, Grounded, RelFilter};
use crate::planner::lexicon::{self, Head, RelKind, ScaleSense, VerbKind};
use crate::planner::numbers::Quantity;
use crate::planner::parser::{Clause, Item, Np, NpHead, Prep};
use crate::planner::{PlanError, approx_placement};
use crate::ops::{self, EditOp};
use crate::scene::{Object, Scene};

pub(super) struct State<'a> {
    pub(super) d: &'a Defaults,
    /// The scene as the ops so far leave it (grounding of later clauses sees their effect).
    pub(super) scene: Scene,
    pub(super) ops: Vec<EditOp>,
    pub(super) notes: Vec<String>,
    pub(super) ctx: Context,
    /// A verbless continuation ("… and then 30 cm forward") reuses the last clause's verb.
    pub(super) last_verb: Option<VerbKind>,
}

/// What a clause finally does.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Action {
    Move,
    Rotate { flip: bool },
    Scale(ScaleSense),
    Replace,
    Add,
    Remove,
}

/// What a verb of `kind` does with these items: "put a lamp …" adds, "put the lamp …" moves,
/// "turn the bed into a sofa" replaces, "make it bigger" scales.
fn action_of(kind: VerbKind, items: &[Item]) -> Result<Action, PlanError> {
    let instead = has_prep(items, &[Prep::InsteadOf, Prep::InPlaceOf]);
    Ok(match kind {
        VerbKind::Move => Action::Move,
        VerbKind::Put if instead => Action::Replace,
        VerbKind::Put if first_np(items).is_some_and(|n| n.is_indefinite()) => Action::Add,
        VerbKind::Put => Action::Move,
        VerbKind::Add if instead => Action::Replace,
        VerbKind::Add => Action::Add,
        VerbKind::Rotate
            if has_prep(items, &[Prep::Into]) && items.iter().any(|i| matches!(i, Item::Np(n) if n.is_indefinite())) =>
        {
            Action::Replace
        }
        VerbKind::Rotate | VerbKind::Face => Action::Rotate { flip: false },
        VerbKind::Flip => Action::Rotate { flip: true },
        VerbKind::Scale(s) => Action::Scale(s),
        VerbKind::Make if items.iter().any(|i| matches!(i, Item::Face { .. })) => Action::Rotate { flip: false },
        VerbKind::Make if items.iter().any(is_size_change) => Action::Scale(ScaleSense::Neutral),
        VerbKind::Make => {
            return Err(PlanError::NotUnderstood(
                "“make …” needs “bigger”, “smaller”, a factor (“twice as big”) or “face …”".into(),
            ));
        }
        VerbKind::Replace => Action::Replace,
        VerbKind::Remove => Action::Remove,
    })
}

/// A word that makes "make …" a scale: a comparative, "as big", a factor, a size adjective.
fn is_size_change(i: &Item) -> bool {
    match i {
        Item::Comp { .. } | Item::AsBig(_) => true,
        Item::Qty(q) => {
            matches!(q, Quantity::Factor(_) | Quantity::Percent(_) | Quantity::Fraction(_) | Quantity::Bare(_))
        }
        Item::Unknown(w) => lexicon::size_word(w).is_some(),
        _ => false,
    }
}

/// One verb phrase never becomes ops on objects it did not list: two noun phrases in a row
/// with nothing joining them ("move the bed the desk left") are a misreading, not two targets.
fn one_target_per_phrase(items: &[Item]) -> Result<(), PlanError> {
    for pair in items.windows(2) {
        let [Item::Np(a), Item::Np(b)] = pair else { continue };
        // "them both": an apposition, not a second mention.
        if matches!(b.head, NpHead::Pronoun { .. }) && b.text.starts_with("both") {
            continue;
        }
        return Err(PlanError::NotUnderstood(format!(
            "“{}” and “{}” follow each other with nothing joining them: say “{} and {}” for both, \
             or name one object",
            a.text, b.text, a.text, b.text
        )));
    }
    Ok(())
}

fn first_np(items: &[Item]) -> Option<&Np> {
    items.iter().find_map(|i| if let Item::Np(n) = i { Some(n) } else { None })
}

fn has_prep(items: &[Item], p: &[Prep]) -> bool {
    items.iter().any(|i| matches!(i, Item::Prep(x) if p.contains(x)))
}

impl State<'_> {
    pub(super) fn note(&mut self, s: impl Into<String>) {
        self.notes.push(s.into());
    }

    pub(super) fn push(&mut self, op: EditOp) -> Result<Option<String>, PlanError> {
        let placement = approx_placement(&self.scene, &op);
        match ops::apply(&self.scene, &op, Some(&placement)) {
            Ok(r) => {
                self.scene = r.scene;
                self.ops.push(op);
                Ok(r.changed)
            }
            Err(e) => Err(PlanError::Invalid(match e {
                ops::OpError::CategoryNotAllowed { category, room } => {
                    format!(
                        "a {} does not belong in a {} (allowed here: {})",
                        category.label(),
                        room.name().replace('_', " "),
                        allowed(room)
                    )
                }
                e => format!("the {} op does not fit the scene: {e}", op.kind()),
            })),
        }
    }

    fn action(&self, c: &Clause) -> Result<Action, PlanError> {
        let kind = match (&c.verb, self.last_verb) {
            (Some(v), _) => v.kind,
            (None, Some(k)) => k,
            (None, None) => {
                let words: Vec<String> = c
                    .items
                    .iter()
                    .filter_map(|i| match i {
                        Item::Np(n) => Some(n.text.clone()),
                        Item::Unknown(w) => Some(w.clone()),
                        _ => None,
                    })
                    .collect();
                return Err(PlanError::NotUnderstood(format!(
                    "no action word in “{}”: start with move, rotate, scale, replace, add or remove ({EXAMPLE})",
                    words.join(" ")
                )));
            }
        };
        action_of(kind, &c.items)
    }

    pub(super) fn clause(&mut self, c: &Clause) -> Result<(), PlanError> {
        let action = self.action(c)?;
        one_target_per_phrase(&c.items)?;
        if let Some(v) = &c.verb {
            self.last_verb = Some(v.kind);
        }
        for it in &c.items {
            if let Item::Vertical(w) = it
                && !matches!(action, Action::Scale(_))
            {
                return Err(PlanError::NotUnderstood(format!(
                    "objects stay on the floor: “{w}” is not a direction here; use left, right, front or back"
                )));
            }
        }
        let before = self.ops.len();
        let items: Vec<Item> = c.items.clone();
        let swap_word = c.verb.as_ref().is_some_and(|v| matches!(v.word.as_str(), "swap" | "switch" | "exchange" | "trade"));
        let swapped = if swap_word && matches!(action, Action::Replace) { self.swap(&items)? } else { None };
        let (targets_used, head) = match action {
            _ if swapped.is_some() => swapped.expect("checked"),
            Action::Add => self.add(&items)?,
            Action::Replace => self.replace(&items)?,
            _ => self.edit(action, &items)?,
        };
        if self.ops.len() == before && targets_used.is_empty() {
            let unknown: Vec<String> =
                items.iter().filter_map(|i| if let Item::Unknown(w) = i { Some(w.clone()) } else { None }).collect();
            if !unknown.is_empty() {
                return Err(PlanError::NotUnderstood(format!(
                    "could not read “{}” as part of an edit; {EXAMPLE}",
                    unknown.join(" ")
                )));
            }
        }
        if !targets_used.is_empty() {
            for id in &targets_used {
                if !self.ctx.referenced.contains(id) {
                    self.ctx.referenced.push(id.clone());
                }
            }
            self.ctx.last = targets_used;
            if head.is_some() {
                self.ctx.last_head = head;
            }
        }
        Ok(())
    }

    /// The objects a mention names as the object of an edit (a door or window is an error).
    pub(super) fn ground_phrase(&mut self, p: &Phrase) -> Result<Grounded, PlanError> {
        self.ground_mention(p, false)
    }

    /// A mention's ids. As a `reference` (a relation's, a move's goal, what to face) it may also
    /// name a door or window.
    fn ground_mention(&mut self, p: &Phrase, reference: bool) -> Result<Grounded, PlanError> {
        let opening = reference && grounding::names_opening(&self.scene, &p.np);
        let ground = |scene: &Scene, rels: &[RelFilter], positions: &[[f32; 2]], ctx: &Context| {
            if opening {
                grounding::ground_opening(scene, &p.np, rels, positions, ctx)
            } else {
                grounding::ground(scene, &p.np, rels, positions, ctx)
            }
        };
        let mut rels = Vec::new();
        let mut positions = Vec::new();
        for post in &p.posts {
            match post {
                Post::Pos(v) => positions.push(*v),
                Post::Rel { kind, text, reference } => {
                    let reference = match reference {
                        RefTo::Phrase(sub) => match self.ground_one(sub) {
                            Ok(id) => id,
                            // "the lamp above the table" with two tables: the table that has a
                            // lamp above it, if only one does. Checked against the filters so
                            // far only, so each relation costs one pass over the candidates.
                            Err(PlanError::Ambiguous { mention, candidates, hint }) => {
                                let fits: Vec<String> = candidates
                                    .iter()
                                    .filter(|c| {
                                        let mut trial = rels.clone();
                                        trial.push(RelFilter {
                                            kind: *kind,
                                            reference: (*c).clone(),
                                            text: text.clone(),
                                        });
                                        !matches!(
                                            ground(&self.scene, &trial, &positions, &self.ctx),
                                            Err(PlanError::NotFound { .. })
                                        )
                                    })
                                    .cloned()
                                    .collect();
                                if fits.len() == 1 {
                                    fits[0].clone()
                                } else {
                                    return Err(PlanError::Ambiguous { mention, candidates, hint });
                                }
                            }
                            Err(e) => return Err(e),
                        },
                        RefTo::Previous => match self.ctx.last.first() {
                            Some(id) => id.clone(),
                            None => continue,
                        },
                        RefTo::Missing => continue,
                    };
                    rels.push(RelFilter { kind: *kind, reference, text: text.clone() });
                }
            }
        }
        let g = ground(&self.scene, &rels, &positions, &self.ctx)?;
        self.notes.extend(g.notes.iter().cloned());
        Ok(g)
    }

    /// A mention that must name exactly one object, door or window (a reference).
    pub(super) fn ground_one(&mut self, p: &Phrase) -> Result<String, PlanError> {
        let g = self.ground_mention(p, true)?;
        match g.ids.len() {
            1 => Ok(g.ids[0].clone()),
            _ => Err(PlanError::Ambiguous {
                mention: p.np.text.clone(),
                candidates: g.ids,
                hint: "A reference must be one object; name one of them.".into(),
            }),
        }
    }

    /// "move the wardobe …": a word the parser did not know that is close to a furniture noun,
    /// as a did-you-mean with the room's objects of that noun.
    fn misspelt(&self, items: &[Item]) -> Option<PlanError> {
        items.iter().find_map(|i| {
            let Item::Unknown(w) = i else { return None };
            let (noun, head) = lexicon::misspelt_noun(w)?;
            let candidates = self.scene.objects.iter().filter(|o| head.matches(o.category)).map(|o| o.id.clone()).collect();
            Some(PlanError::Misspelt { word: w.clone(), suggestion: noun.to_string(), candidates })
        })
    }

    /// The previous clause's targets, for clauses that name none ("… then rotate 90°").
    pub(super) fn previous_targets(&self) -> Result<Vec<String>, PlanError> {
        let ids: Vec<String> = self.ctx.last.iter().filter(|id| self.scene.get(id).is_some()).cloned().collect();
        if ids.is_empty() {
            return Err(PlanError::NotUnderstood(format!("which object? Name it, {EXAMPLE}")));
        }
        Ok(ids)
    }

    // -- move / rotate / scale / remove ------------------------------------------------------

    fn edit(&mut self, action: Action, items: &[Item]) -> Result<(Vec<String>, Option<Head>), PlanError> {
        let elems = build_elems(items);
        let has_dir = elems.iter().any(|e| {
            matches!(
                e,
                Elem::Item(Item::Dir(_) | Item::Wall { .. } | Item::Center)
                    | Elem::Aim { .. }
                    | Elem::Between { .. }
                    | Elem::WallOf { .. }
            )
        });
        let attach = |e: &Elem| match action {
            Action::Move => has_dir,
            Action::Rotate { .. } => !matches!(e, Elem::Rel { kind: RelKind::Facing, .. }),
            _ => !matches!(e, Elem::Rel { kind: RelKind::BothSides, .. }),
        };
        let groups = group(elems, attach);
        let mut used = Vec::new();
        let mut head = None;
        for g in groups {
            let ids = if g.targets.is_empty() {
                if let Some(e) = self.misspelt(items) {
                    return Err(e);
                }
                self.previous_targets()?
            } else {
                let mut ids = Vec::new();
                for t in &g.targets {
                    let gr = self.ground_phrase(t)?;
                    if gr.head.is_some() {
                        head = gr.head;
                    }
                    for id in gr.ids {
                        if !ids.contains(&id) {
                            ids.push(id);
                        }
                    }
                }
                ids
            };
            match action {
                Action::Move => self.moves(&ids, &g.args)?,
                Action::Rotate { flip } => self.rotates(&ids, &g.args, flip)?,
                Action::Scale(sense) => self.scales(&ids, &g.args, sense)?,
                Action::Remove => {
                    for id in &ids {
                        self.push(EditOp::Remove { target: id.clone() })?;
                    }
                }
                Action::Add | Action::Replace => unreachable!("handled by add/replace"),
            }
            used.extend(ids);
        }
        if used.is_empty() {
            let what = match action {
                Action::Remove => "remove",
                Action::Move => "move",
                Action::Rotate { .. } => "rotate",
                _ => "scale",
            };
            return Err(PlanError::NotUnderstood(format!("{what} what? Name the object, {EXAMPLE}")));
        }
        Ok((used, head))
    }
    /// The object a relation phrase's reference names.
    pub(super) fn reference_of(&mut self, reference: &RefTo, text: &str) -> Result<String, PlanError> {
        match reference {
            RefTo::Phrase(p) => self.ground_one(p),
            RefTo::Previous => self
                .ctx
                .last
                .first()
                .cloned()
                .ok_or_else(|| PlanError::NotUnderstood(format!("“{text}” of what? Name the object"))),
            RefTo::Missing => Err(PlanError::NotUnderstood(format!("“{text}” what? Name the object"))),
        }
    }


    pub(super) fn obj(&self, id: &str) -> Result<Object, PlanError> {
        self.scene
            .get(id)
            .cloned()
            .ok_or_else(|| PlanError::NotFound { mention: id.to_string(), candidates: Vec::new() })
    }

    /// A reference's box: an object, or a door's or window's stand-in on its wall.
    pub(super) fn reference_obj(&self, id: &str) -> Result<Object, PlanError> {
        self.scene.reference(id).ok_or_else(|| PlanError::NotFound { mention: id.to_string(), candidates: Vec::new() })
    }

    /// The opening `id` names, if it is a door or window.
    pub(super) fn opening(&self, id: &str) -> Option<crate::scene::Opening> {
        self.scene.room.opening(id).cloned()
    }

    /// The two references of "between A and B", each one object, door or window.
    pub(super) fn between_ends(&mut self, text: &str, a: &Phrase, b: Option<&Phrase>) -> Result<(Object, Object), PlanError> {
        let Some(b) = b else {
            return Err(PlanError::NotUnderstood(format!(
                "“{text} {}” and what? Name both, e.g. “between the door and the bed”",
                a.np.text
            )));
        };
        let (ia, ib) = (self.ground_one(a)?, self.ground_one(b)?);
        if ia == ib {
            return Err(PlanError::NotUnderstood(format!(
                "“{text} {} and {}” names {ia} twice; name two different things",
                a.np.text, b.np.text
            )));
        }
        Ok((self.reference_obj(&ia)?, self.reference_obj(&ib)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::rules::fixtures::{plan_in, with_openings};

    #[test]
    fn doors_and_windows_are_never_targets() {
        let s = with_openings();
        for command in [
            "move the door",
            "move the door 30 cm left",
            "rotate the window 90 degrees",
            "remove window-1",
            "make the door bigger",
            "replace the door with a wardrobe",
        ] {
            match plan_in(&s, command) {
                Err(PlanError::NotUnderstood(m)) => {
                    assert!(m.contains("part of the room") && m.contains("Inspector"), "{command}: {m}")
                }
                other => panic!("{command}: {other:?}"),
            }
        }
    }
}
