//! Replace clauses ("replace the bed with a sofa", "put a sofa instead of the bed", "turn the
//! stool into a chair") and swaps ("swap the two armchairs").

use super::add::new_description;
use super::phrases::{Elem, Phrase, Post, build_elems};
use super::state::State;
use super::wording::{allowed, not_in_room, opening_not_furniture};
use crate::planner::lexicon::{Det, Head};
use crate::planner::parser::{Item, NpHead, Prep};
use crate::planner::PlanError;
use crate::ops::EditOp;
use crate::scene::wrap_degrees;

impl State<'_> {
    pub(super) fn replace(&mut self, items: &[Item]) -> Result<(Vec<String>, Option<Head>), PlanError> {
        let elems = build_elems(items);
        let mut target: Option<Phrase> = None;
        let mut new: Option<Phrase> = None;
        let mut last_target_idx = None;
        // "replace the stool with a chair in front of the desk": where the new piece goes.
        let (mut last_new_idx, mut place) = (None, None);
        for (k, e) in elems.iter().enumerate() {
            match e {
                Elem::Np(p) => {
                    if p.np.is_indefinite() && new.is_none() {
                        new = Some(p.clone());
                        last_new_idx = Some(k);
                    } else if target.is_none() {
                        target = Some(p.clone());
                        last_target_idx = Some(k);
                    }
                }
                Elem::PrepNp(prep, p) => {
                    let into = matches!(prep, Prep::With | Prep::For | Prep::Into | Prep::To | Prep::By | Prep::As);
                    let instead = matches!(prep, Prep::InsteadOf | Prep::InPlaceOf);
                    let definite = matches!(p.np.det, Some(Det::Definite | Det::All | Det::Both))
                        || matches!(p.np.head, NpHead::Pronoun { .. } | NpHead::Id(_));
                    if instead || (into && definite && new.is_some() && target.is_none()) {
                        // "put a sofa instead of the bed", "substitute a sofa for the bed".
                        if target.is_none() {
                            target = Some(p.clone());
                        }
                    } else if into && definite && !p.np.is_indefinite() && !matches!(p.np.head, NpHead::One) {
                        return Err(PlanError::NotUnderstood(format!(
                            "“{}” is already in the room: swapping two objects is not one edit; move each of them, \
                             or replace with a new one (“replace … with a sofa”)",
                            p.np.text
                        )));
                    } else if into && new.is_none() {
                        new = Some(p.clone());
                        last_new_idx = Some(k);
                    }
                }
                Elem::Rel { kind, text, reference, .. } if last_new_idx.is_some_and(|t| t + 1 == k) => {
                    place = Some((*kind, text.clone(), reference.clone()));
                }
                Elem::Rel { kind, text, reference, .. } if last_target_idx.is_some_and(|t| t + 1 == k) => {
                    if let Some(t) = target.as_mut() {
                        t.posts.push(Post::Rel { kind: *kind, text: text.clone(), reference: reference.clone() });
                    }
                    last_target_idx = Some(k);
                }
                Elem::Pos(v) if last_target_idx.is_some_and(|t| t + 1 == k) => {
                    if let Some(t) = target.as_mut() {
                        t.posts.push(Post::Pos(*v));
                    }
                    last_target_idx = Some(k);
                }
                _ => {}
            }
        }
        let Some(target) = target else {
            let ids = self.previous_targets().map_err(|_| {
                PlanError::NotUnderstood("replace what? e.g. “replace the bed with a bigger one”".into())
            })?;
            let Some(new) = new else {
                return Err(PlanError::NotUnderstood(
                    "replace it with what? e.g. “replace the bed with a bigger one”".into(),
                ));
            };
            return self.replace_ids(&ids, &new, None);
        };
        let Some(new) = new else {
            return Err(PlanError::NotUnderstood(format!(
                "replace “{}” with what? e.g. “replace {} with a bigger one”",
                target.np.text, target.np.text
            )));
        };
        let g = self.ground_phrase(&target)?;
        // The place may come parsed onto the new piece's phrase ("a chair in front of the desk").
        let place = place.or_else(|| {
            new.posts.iter().find_map(|p| match p {
                Post::Rel { kind, text, reference } => Some((*kind, text.clone(), reference.clone())),
                Post::Pos(_) => None,
            })
        });
        let (used, head) = self.replace_ids(&g.ids, &new, g.head)?;
        if let Some((kind, text, reference)) = place {
            let r = self.reference_of(&reference, &text)?;
            for id in &used {
                self.move_to(id, kind, &r, &text, &text)?;
            }
        }
        Ok((used, head))
    }

    fn replace_ids(
        &mut self,
        ids: &[String],
        new: &Phrase,
        head: Option<Head>,
    ) -> Result<(Vec<String>, Option<Head>), PlanError> {
        let room = self.scene.room.room_type;
        let mut used = Vec::new();
        for id in ids {
            let o = self.obj(id)?;
            let category = match &new.np.head {
                NpHead::One => o.category,
                NpHead::Noun(h, noun) => {
                    if h.matches(o.category) && h.exact.is_none_or(|c| c == o.category) {
                        o.category
                    } else {
                        h.new_category(room).ok_or_else(|| not_in_room(noun, room))?
                    }
                }
                NpHead::NonFurniture(name) => {
                    return Err(PlanError::NotUnderstood(format!(
                        "EditRoom has no {name} category; allowed here: {}",
                        allowed(room)
                    )));
                }
                NpHead::Opening(_) => return Err(opening_not_furniture(&new.np.text)),
                _ => {
                    return Err(PlanError::NotUnderstood(format!(
                        "replace {id} with what kind of object? e.g. “with a bigger one” or “with a sofa”"
                    )));
                }
            };
            let description = new_description(&new.np, category);
            let changed = self.push(EditOp::Replace { target: id.clone(), category, description })?;
            used.push(changed.unwrap_or_else(|| id.clone()));
        }
        let head = match &new.np.head {
            NpHead::Noun(h, _) => Some(*h),
            _ => head,
        };
        Ok((used, head))
    }

    /// "swap the two armchairs", "switch the armchair with the sofa": each takes the other's
    /// place and turn (so a pair turned to a table between them still faces it). `None` when
    /// the clause names something new ("swap the bed for a sofa" is a replace).
    pub(super) fn swap(&mut self, items: &[Item]) -> Result<Option<(Vec<String>, Option<Head>)>, PlanError> {
        let mut phrases = Vec::new();
        for e in build_elems(items) {
            match e {
                Elem::Np(p) | Elem::PrepNp(Prep::With, p) => phrases.push(p),
                Elem::PrepNp(..) => return Ok(None),
                _ => {}
            }
        }
        if phrases.is_empty() || phrases.iter().any(|p| !matches!(p.np.det, Some(Det::Definite | Det::Both | Det::All) | None)) {
            return Ok(None);
        }
        let mut ids: Vec<String> = Vec::new();
        let mut head = None;
        for p in &phrases {
            let g = self.ground_phrase(p)?;
            head = g.head.or(head);
            ids.extend(g.ids.into_iter().filter(|id| !ids.contains(id)).collect::<Vec<_>>());
        }
        let [a, b] = ids.as_slice() else {
            return Err(PlanError::NotUnderstood(format!("a swap exchanges the places of two objects; that names {}: name two", ids.len())));
        };
        let (oa, ob) = (self.obj(a)?, self.obj(b)?);
        for (id, from, to) in [(a, &oa, &ob), (b, &ob, &oa)] {
            self.move_by(id, to.position[0] - from.position[0], to.position[2] - from.position[2])?;
            if wrap_degrees(to.yaw - from.yaw).abs() >= 0.5 {
                self.rotate_one(id, to.yaw, true)?;
            }
        }
        self.note(format!("swapped {a} and {b}: each takes the other's place and turn"));
        Ok(Some((vec![a.clone(), b.clone()], head)))
    }
}
