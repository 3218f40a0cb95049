//! Mention → object ids. A mention ("the big white wardrobe", "the chair left of the desk",
//! "the nightstand on the left", "it") is resolved by filtering the scene's objects on the
//! noun's categories, then description words, relations to other (already resolved) objects,
//! position words and size words. When more than one object is left for a singular mention,
//! or none at all, the answer is an error that lists the candidates: grounding never guesses.
//!
//! Doors and windows (docs/FORMATS.md, "Openings") are grounded the same way, on their
//! stand-in boxes ([`Scene::reference`]), by [`ground_opening`]: "the left window", "the window
//! on the left", "the second door", "door 2". They are places and references only: as the
//! object of an edit ([`ground`]) they are an error that says where they are edited.

use super::lexicon::{self, Det, Head, RelKind, SizeAxis};
use super::parser::{Np, NpHead};
use super::{PlanError, aabb_half};
use crate::scene::graph::{Relation, relation};
use crate::scene::{Object, OpeningKind, Scene};

/// A relation a candidate must have to an already resolved reference object.
#[derive(Debug, Clone, PartialEq)]
pub struct RelFilter {
    pub kind: RelKind,
    pub reference: String,
    /// The phrase as typed, for messages ("left of the desk").
    pub text: String,
}

/// What earlier parts of the command established: what "it" and "one" refer to, and which
/// objects were already named ("the other nightstand").
#[derive(Debug, Clone, Default)]
pub struct Context {
    pub last: Vec<String>,
    pub last_head: Option<Head>,
    pub referenced: Vec<String>,
}

/// The resolved ids and anything the designer should know about how.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Grounded {
    pub ids: Vec<String>,
    pub head: Option<Head>,
    pub notes: Vec<String>,
}

/// Position margins: a "left"/"back" word picks one object only if it is this much (metres)
/// further that way than the next one.
const POSITION_MARGIN: f32 = 0.15;
/// "nearest"/"next to": the nearest must be this much (metres) nearer than the next.
const NEAREST_MARGIN: f32 = 0.25;
/// Size words: the largest must exceed the next by this ratio.
const SIZE_RATIO: f32 = 1.08;

/// Resolves `np` (with the relation filters and position words that followed it) in `scene`.
pub fn ground(
    scene: &Scene,
    np: &Np,
    rels: &[RelFilter],
    positions: &[[f32; 2]],
    ctx: &Context,
) -> Result<Grounded, PlanError> {
    let head = match settle_head(scene, np, ctx)? {
        Settled::Head(head) => head,
        Settled::Ids(g) => return Ok(g),
    };
    let mut out = Grounded { head: Some(head), ..Grounded::default() };
    let mention = np.text.clone();
    // 1. Category: the exact category if any object has it, else the noun's family.
    let mut cands: Vec<&Object> = scene.objects.iter().filter(|o| head.exact == Some(o.category)).collect();
    if cands.is_empty() {
        cands = scene.objects.iter().filter(|o| head.matches(o.category)).collect();
    }
    if cands.is_empty() {
        return Err(PlanError::NotFound { mention, candidates: all_ids(scene) });
    }
    // 2. "chair 2" → chair-2. 3. "the other one".
    cands = by_suffix_and_other(np, cands, ctx, &mention)?;
    // 4. Description words.
    cands = by_description(np, cands, &mention, &mut out.notes)?;
    // 5.–7. Relations, position words, size words.
    cands = by_relations_position_size(scene, np, rels, positions, cands, &mention)?;
    out.ids = pick(np, &cands, mention)?;
    Ok(out)
}

/// What a mention's head settles before any filtering: the furniture head to filter on, or
/// (for an id or a pronoun) the answer itself.
enum Settled {
    Head(Head),
    Ids(Grounded),
}

/// The head of `np` as [`ground`] filters on it; ids and pronouns resolve at once, and doors,
/// windows, walls, the room and things the scene never holds are errors that say what to name.
fn settle_head(scene: &Scene, np: &Np, ctx: &Context) -> Result<Settled, PlanError> {
    Ok(Settled::Head(match &np.head {
        NpHead::Id(id) if opening_by_id(scene, id).is_some() => return Err(opening_target(scene, np)),
        NpHead::Opening(_) => return Err(opening_target(scene, np)),
        NpHead::Id(id) => {
            return match scene.objects.iter().find(|o| o.id.eq_ignore_ascii_case(id)) {
                Some(o) => Ok(Settled::Ids(Grounded { ids: vec![o.id.clone()], head: None, notes: Vec::new() })),
                None => Err(PlanError::NotFound { mention: id.clone(), candidates: all_ids(scene) }),
            };
        }
        NpHead::Pronoun { .. } => return pronoun_ids(scene, np, ctx).map(Settled::Ids),
        NpHead::Room => {
            return Err(PlanError::NotUnderstood("the room itself cannot be edited; name a piece of furniture".into()));
        }
        NpHead::Wall(_) => {
            return Err(PlanError::NotUnderstood(
                "walls are not objects that can be edited; name a piece of furniture".into(),
            ));
        }
        NpHead::NonFurniture(name) => {
            return Err(PlanError::NotUnderstood(format!(
                "this scene has no {name} (EditRoom's rooms hold furniture only); refer to furniture \
                 or to left/right/front/back instead"
            )));
        }
        NpHead::One => match ctx.last_head {
            Some(h) => h,
            None => {
                return Err(PlanError::NotUnderstood(format!(
                    "“{}”: one what? Name the kind of object, e.g. “the left nightstand”",
                    np.text
                )));
            }
        },
        NpHead::Noun(h, _) => *h,
    }))
}

/// "it", "them": the objects the previous part of the command acted on that are still there.
fn pronoun_ids(scene: &Scene, np: &Np, ctx: &Context) -> Result<Grounded, PlanError> {
    if ctx.last.is_empty() {
        return Err(PlanError::NotUnderstood(format!(
            "“{}” does not refer to anything yet: name the object, e.g. “the bed”",
            np.text
        )));
    }
    let ids: Vec<String> = ctx.last.iter().filter(|id| scene.get(id).is_some()).cloned().collect();
    if ids.is_empty() {
        return Err(PlanError::NotUnderstood(format!(
            "“{}” refers to an object an earlier part of the command removed",
            np.text
        )));
    }
    Ok(Grounded { ids, head: ctx.last_head, notes: Vec::new() })
}

/// Step 4 of [`ground`]: the candidates whose descriptions share the most words with the
/// mention's; a lone candidate that shares none is kept, with a note.
fn by_description<'a>(np: &Np, cands: Vec<&'a Object>, mention: &str, notes: &mut Vec<String>) -> Result<Vec<&'a Object>, PlanError> {
    let words = description_words(np);
    if words.is_empty() {
        return Ok(cands);
    }
    let scores: Vec<usize> = cands.iter().map(|o| description_score(o, &words)).collect();
    let best = scores.iter().copied().max().unwrap_or(0);
    if best > 0 {
        return Ok(cands.iter().zip(&scores).filter(|(_, s)| **s == best).map(|(o, _)| *o).collect());
    }
    if cands.len() == 1 {
        notes.push(format!("no {} is described as “{}”; used {}, the only one", cands[0].label(), words.join(" "), cands[0].id));
        return Ok(cands);
    }
    Err(PlanError::NotFound { mention: mention.to_string(), candidates: ids_of(&cands) })
}

/// The ids a mention names once filtered: all of them for a plural (as many as it counts), the
/// one left for a singular; more than one left is ambiguous, with a hint to tell them apart.
fn pick(np: &Np, cands: &[&Object], mention: String) -> Result<Vec<String>, PlanError> {
    let plural = np.plural || matches!(np.det, Some(Det::All | Det::Both));
    let ids = ids_of(cands);
    if plural {
        let want = match np.det {
            Some(Det::Both) => Some(2),
            _ => np.count.map(|c| c as usize),
        };
        if let Some(n) = want
            && n != ids.len()
        {
            return Err(PlanError::Ambiguous {
                hint: format!("{} match; name them one by one.", ids.len()),
                mention,
                candidates: ids,
            });
        }
        return Ok(ids);
    }
    if ids.len() > 1 {
        let label = cands.first().map(|o| o.label()).unwrap_or_default();
        let hint = disambiguation_hint(cands, &label);
        return Err(PlanError::Ambiguous { mention, candidates: ids, hint });
    }
    Ok(ids)
}

/// Steps 2 and 3 of [`ground`]: "chair 2" keeps the id ending in `-2`; "the other one" drops
/// the objects an earlier part of the command named.
fn by_suffix_and_other<'a>(
    np: &Np,
    mut cands: Vec<&'a Object>,
    ctx: &Context,
    mention: &str,
) -> Result<Vec<&'a Object>, PlanError> {
    if let Some(n) = np.suffix {
        let suffix = format!("-{n}");
        let hit: Vec<&Object> = cands.iter().copied().filter(|o| o.id.ends_with(&suffix)).collect();
        if hit.is_empty() {
            return Err(PlanError::NotFound { mention: mention.to_string(), candidates: ids_of(&cands) });
        }
        cands = hit;
    }
    if np.modifiers.iter().any(|m| m == "other") && !ctx.referenced.is_empty() {
        let rest: Vec<&Object> = cands.iter().copied().filter(|o| !ctx.referenced.contains(&o.id)).collect();
        if !rest.is_empty() {
            cands = rest;
        }
    }
    Ok(cands)
}

/// Steps 5 to 7 of [`ground`]: relations to other objects (or to doors and windows), then
/// position words ("the left nightstand", "the back left chair", "the chair at the back"),
/// each keeping the candidates furthest that way, then size words ("the big wardrobe").
fn by_relations_position_size<'a>(
    scene: &Scene,
    np: &Np,
    rels: &[RelFilter],
    positions: &[[f32; 2]],
    mut cands: Vec<&'a Object>,
    mention: &str,
) -> Result<Vec<&'a Object>, PlanError> {
    for f in rels {
        let Some(r) = scene.reference(&f.reference) else { continue };
        let r = &r;
        let before = cands.clone();
        cands = match f.kind {
            RelKind::Side | RelKind::Nearest => nearest(&cands, r),
            RelKind::BothSides | RelKind::Between => cands,
            RelKind::Facing => cands
                .iter()
                .copied()
                .filter(|o| {
                    let l = r.world_to_local_xz([o.position[0], o.position[2]]);
                    o.id != r.id && l[1] > 0.0 && l[0].abs() <= l[1]
                })
                .collect(),
            kind => {
                let want = match kind {
                    RelKind::Left => Relation::LeftOf,
                    RelKind::Right => Relation::RightOf,
                    RelKind::Front | RelKind::Head => Relation::InFrontOf,
                    RelKind::Behind => Relation::Behind,
                    RelKind::Above => Relation::Above,
                    _ => Relation::Below,
                };
                cands
                    .iter()
                    .copied()
                    .filter(|o| o.id != r.id && relation(o, r).map(Relation::loose) == Some(want))
                    .collect()
            }
        };
        cands.retain(|o| o.id != r.id);
        if cands.is_empty() {
            return Err(PlanError::NotFound { mention: format!("{mention} {}", f.text), candidates: ids_of(&before) });
        }
    }
    for v in np.modifiers.iter().filter_map(|m| lexicon::position_word(m)).chain(positions.iter().copied()) {
        if cands.len() > 1 {
            cands = by_position(&cands, v, v == [0.0, 0.0]);
        }
    }
    if cands.len() > 1
        && let Some((axis, sign)) = np.modifiers.iter().find_map(|m| lexicon::size_word(m))
    {
        cands = by_size(&cands, axis, sign);
    }
    Ok(cands)
}

/// The opening whose id is `id` (case-insensitive).
pub fn opening_by_id<'a>(scene: &'a Scene, id: &str) -> Option<&'a crate::scene::Opening> {
    scene.room.openings.iter().find(|o| o.id.eq_ignore_ascii_case(id))
}

/// Whether `np` names a door or window: a door/window noun, or an opening's id.
pub fn names_opening(scene: &Scene, np: &Np) -> bool {
    match &np.head {
        NpHead::Opening(_) => true,
        NpHead::Id(id) => opening_by_id(scene, id).is_some(),
        _ => false,
    }
}

/// "door-1 (door, 0.90 m wide, wall 3), window-1 (…)": the room's openings as messages name
/// them, or `None` when it has none.
fn openings_listed(scene: &Scene) -> Option<String> {
    let all: Vec<String> = scene.room.openings.iter().map(|o| o.describe()).collect();
    (!all.is_empty()).then(|| all.join(", "))
}

/// The error for a door or window the room does not have, naming what it has.
pub fn no_opening(scene: &Scene, kind: OpeningKind) -> PlanError {
    let what = kind.name();
    PlanError::NotUnderstood(match openings_listed(scene) {
        Some(list) => format!("this scene has no {what}; its room has {list}"),
        None => format!(
            "this scene has no {what} (its room has no doors or windows); refer to furniture or to \
             left/right/front/back instead"
        ),
    })
}

/// The error for a door or window named as the object of an edit ("move the door"): they are
/// part of the room (docs/FORMATS.md, "Openings"), and no op changes them.
pub fn opening_target(scene: &Scene, np: &Np) -> PlanError {
    let kind = match &np.head {
        NpHead::Opening(k) => Some(*k),
        NpHead::Id(id) => opening_by_id(scene, id).map(|o| o.kind),
        _ => None,
    };
    if let Some(k) = kind
        && !scene.room.openings.iter().any(|o| o.kind == k)
    {
        return no_opening(scene, k);
    }
    PlanError::NotUnderstood(format!(
        "“{}” is part of the room, not furniture: doors and windows are not moved, turned, resized or \
         removed by commands; edit them in the Inspector",
        np.text
    ))
}

/// Resolves a door or window mention ("the window", "the left window", "the window on the
/// left", "the second door", "door 2", "window-1") to one of the room's openings, as [`ground`]
/// resolves objects: on their stand-in boxes, by id suffix, relations, position words (room
/// frame, by the opening's centre), size words and ordinals (the order the room lists them).
/// Several left for a singular mention is the same "which one?" error as for objects.
pub fn ground_opening(
    scene: &Scene,
    np: &Np,
    rels: &[RelFilter],
    positions: &[[f32; 2]],
    ctx: &Context,
) -> Result<Grounded, PlanError> {
    let mention = np.text.clone();
    let kind = match &np.head {
        NpHead::Id(id) => {
            return match opening_by_id(scene, id) {
                Some(o) => Ok(Grounded { ids: vec![o.id.clone()], head: None, notes: Vec::new() }),
                None => Err(PlanError::NotFound { mention, candidates: all_ids(scene) }),
            };
        }
        NpHead::Opening(k) => *k,
        _ => return ground(scene, np, rels, positions, ctx),
    };
    let boxes: Vec<Object> =
        scene.room.openings.iter().filter(|o| o.kind == kind).filter_map(|o| scene.room.reference_box(&o.id)).collect();
    if boxes.is_empty() {
        return Err(no_opening(scene, kind));
    }
    let mut cands: Vec<&Object> = boxes.iter().collect();
    cands = by_suffix_and_other(np, cands, ctx, &mention)?;
    cands = by_relations_position_size(scene, np, rels, positions, cands, &mention)?;
    if let Some(k) = np.modifiers.iter().find_map(|m| lexicon::ordinal_word(m)) {
        let k = if k == usize::MAX { cands.len().saturating_sub(1) } else { k };
        match cands.get(k) {
            Some(o) => cands = vec![*o],
            None => return Err(PlanError::NotFound { mention, candidates: ids_of(&cands) }),
        }
    }
    let ids = ids_of(&cands);
    let plural = np.plural || matches!(np.det, Some(Det::All | Det::Both));
    if ids.len() > 1 && !plural {
        let hint = disambiguation_hint(&cands, kind.name());
        return Err(PlanError::Ambiguous { mention, candidates: ids, hint });
    }
    Ok(Grounded { ids, head: None, notes: Vec::new() })
}

fn all_ids(scene: &Scene) -> Vec<String> {
    scene.objects.iter().map(|o| o.id.clone()).collect()
}

fn ids_of(objs: &[&Object]) -> Vec<String> {
    objs.iter().map(|o| o.id.clone()).collect()
}

/// The words of a mention that should be found in an object's description: modifiers and
/// trailing words that are not size, position, noise or category words.
pub fn description_words(np: &Np) -> Vec<String> {
    let noun_words: Vec<String> = match &np.head {
        NpHead::Noun(_, text) => text.split(' ').map(lexicon::norm_word).collect(),
        _ => Vec::new(),
    };
    let mut out: Vec<String> = Vec::new();
    for w in np.modifiers.iter().chain(np.extra.iter()) {
        if lexicon::size_word(w).is_some()
            || lexicon::position_word(w).is_some()
            || lexicon::is_noise_modifier(w)
            || lexicon::is_stop_word(w)
            || lexicon::is_phrase_break(w)
            || w == "other"
            || w.chars().any(|c| !c.is_alphabetic())
            || w.len() < 2
        {
            continue;
        }
        let n = lexicon::norm_word(w);
        if !noun_words.contains(&n) && !out.contains(&n) {
            out.push(n);
        }
    }
    out
}

/// The objects among `ids` whose descriptions contain the most of the content words of `text`
/// (a whole description, say); all of the tied best ones.
pub fn best_described(scene: &Scene, ids: &[String], text: &str) -> Vec<String> {
    let mut words: Vec<String> = Vec::new();
    for w in text.to_lowercase().split(|c: char| !c.is_alphanumeric()) {
        if w.len() < 2 || lexicon::is_stop_word(w) || lexicon::is_noise_modifier(w) {
            continue;
        }
        let n = lexicon::norm_word(w);
        if !words.contains(&n) {
            words.push(n);
        }
    }
    let scored: Vec<(&Object, usize)> =
        ids.iter().filter_map(|id| scene.get(id)).map(|o| (o, description_score(o, &words))).collect();
    let best = scored.iter().map(|(_, s)| *s).max().unwrap_or(0);
    scored.into_iter().filter(|(_, s)| *s == best).map(|(o, _)| o.id.clone()).collect()
}

/// How many of `words` the object's description (or category name) contains.
fn description_score(o: &Object, words: &[String]) -> usize {
    let desc: Vec<String> = o
        .description
        .to_lowercase()
        .split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(lexicon::norm_word)
        .chain(o.category.name().split('_').map(lexicon::norm_word))
        .collect();
    words.iter().filter(|w| desc.iter().any(|d| same_word(d, w))).count()
}

/// Equal, or one a short extension of the other ("pattern"/"patterned", "velvet"/"velvety").
fn same_word(a: &str, b: &str) -> bool {
    if a == b {
        return true;
    }
    let (short, long) = if a.len() <= b.len() { (a, b) } else { (b, a) };
    short.len() >= 4 && long.len() - short.len() <= 3 && long.starts_with(short)
}

fn dist_xz(a: &Object, b: &Object) -> f32 {
    let (dx, dz) = (a.position[0] - b.position[0], a.position[2] - b.position[2]);
    (dx * dx + dz * dz).sqrt()
}

/// The candidate nearest to `r`, or the tied nearest ones when no one is clearly nearest.
fn nearest<'a>(cands: &[&'a Object], r: &Object) -> Vec<&'a Object> {
    let mut v: Vec<(&Object, f32)> =
        cands.iter().copied().filter(|o| o.id != r.id).map(|o| (o, dist_xz(o, r))).collect();
    v.sort_by(|a, b| a.1.total_cmp(&b.1));
    let Some(&(_, best)) = v.first() else { return Vec::new() };
    v.into_iter().filter(|(_, d)| *d < best + NEAREST_MARGIN).map(|(o, _)| o).collect()
}

fn by_position<'a>(cands: &[&'a Object], dir: [f32; 2], middle: bool) -> Vec<&'a Object> {
    let score: Vec<f32> = if dir == [0.0, 0.0] && middle {
        let n = cands.len() as f32;
        let cx = cands.iter().map(|o| o.position[0]).sum::<f32>() / n;
        let cz = cands.iter().map(|o| o.position[2]).sum::<f32>() / n;
        cands.iter().map(|o| -((o.position[0] - cx).powi(2) + (o.position[2] - cz).powi(2)).sqrt()).collect()
    } else {
        let len = (dir[0] * dir[0] + dir[1] * dir[1]).sqrt().max(1e-6);
        cands.iter().map(|o| (o.position[0] * dir[0] + o.position[2] * dir[1]) / len).collect()
    };
    let best = score.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    cands.iter().zip(&score).filter(|(_, s)| **s > best - POSITION_MARGIN).map(|(o, _)| *o).collect()
}

fn measure(o: &Object, axis: SizeAxis) -> f32 {
    let (hx, hz) = aabb_half(o);
    match axis {
        SizeAxis::Volume => o.size[0] * o.size[1] * o.size[2],
        SizeAxis::Height => o.size[1],
        SizeAxis::Width => 2.0 * hx.max(hz).min(o.size[0].max(o.size[2])),
        SizeAxis::Length => o.size[0].max(o.size[2]),
    }
}

fn by_size<'a>(cands: &[&'a Object], axis: SizeAxis, sign: i8) -> Vec<&'a Object> {
    let m: Vec<f32> = cands.iter().map(|o| measure(o, axis)).collect();
    if sign > 0 {
        let best = m.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        cands.iter().zip(&m).filter(|(_, v)| **v * SIZE_RATIO > best).map(|(o, _)| *o).collect()
    } else {
        let best = m.iter().copied().fold(f32::INFINITY, f32::min);
        cands.iter().zip(&m).filter(|(_, v)| **v < best * SIZE_RATIO).map(|(o, _)| *o).collect()
    }
}

/// A suggestion that would tell the candidates (each a `label`) apart.
fn disambiguation_hint(cands: &[&Object], label: &str) -> String {
    let xs: Vec<f32> = cands.iter().map(|o| o.position[0]).collect();
    let zs: Vec<f32> = cands.iter().map(|o| o.position[2]).collect();
    let spread = |v: &[f32]| {
        v.iter().copied().fold(f32::NEG_INFINITY, f32::max) - v.iter().copied().fold(f32::INFINITY, f32::min)
    };
    let ids = cands.iter().map(|o| o.id.as_str()).collect::<Vec<_>>().join(", ");
    let how = if spread(&xs) >= spread(&zs) && spread(&xs) > 2.0 * POSITION_MARGIN {
        format!("“the left {label}” or “the right {label}”")
    } else if spread(&zs) > 2.0 * POSITION_MARGIN {
        format!("“the front {label}” or “the back {label}”")
    } else {
        format!("its id ({ids})")
    };
    format!("Say which one, e.g. {how}.")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::parser::{self, Item};
    use crate::scene::{Category, Room, RoomType};

    fn obj(id: &str, c: Category, x: f32, z: f32, size: [f32; 3], desc: &str) -> Object {
        Object {
            id: id.into(),
            category: c,
            description: desc.into(),
            asset: None,
            position: [x, size[1] / 2.0, z],
            size,
            yaw: 0.0,
        }
    }

    fn scene() -> Scene {
        let mut s = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0));
        s.objects = vec![
            obj("double_bed-1", Category::DoubleBed, 0.0, -0.8, [1.8, 1.0, 2.1], "a wooden double bed"),
            obj("nightstand-1", Category::Nightstand, -1.3, -1.5, [0.5, 0.5, 0.4], "a white nightstand"),
            obj("nightstand-2", Category::Nightstand, 1.3, -1.5, [0.5, 0.5, 0.4], "a black nightstand"),
            obj("wardrobe-1", Category::Wardrobe, -1.5, 1.2, [1.0, 2.2, 0.6], "a tall wardrobe"),
            obj("wardrobe-2", Category::Wardrobe, 1.4, 1.2, [1.8, 2.2, 0.6], "a big oak wardrobe"),
        ];
        s
    }

    fn np(text: &str) -> Np {
        let ids: Vec<String> = scene().objects.iter().map(|o| o.id.clone()).collect();
        let c = parser::parse_with_ids(&parser::tokenize(&format!("remove {text}"), &ids), &ids);
        c[0].items.iter().find_map(|i| if let Item::Np(n) = i { Some(n.clone()) } else { None }).unwrap()
    }

    fn g(text: &str) -> Result<Vec<String>, PlanError> {
        ground(&scene(), &np(text), &[], &[], &Context::default()).map(|g| g.ids)
    }

    #[test]
    fn grounds_by_category_synonym_description_position_size() {
        assert_eq!(g("the bed").unwrap(), ["double_bed-1"]);
        assert_eq!(g("the white bedside table").unwrap(), ["nightstand-1"]);
        assert_eq!(g("the right nightstand").unwrap(), ["nightstand-2"]);
        assert_eq!(g("the big wardrobe").unwrap(), ["wardrobe-2"]);
        assert_eq!(g("the small wardrobe").unwrap(), ["wardrobe-1"]);
        assert_eq!(g("nightstand 2").unwrap(), ["nightstand-2"]);
        assert_eq!(g("both nightstands").unwrap().len(), 2);
    }

    #[test]
    fn ambiguity_and_absence_are_errors_with_candidates() {
        match g("the nightstand") {
            Err(PlanError::Ambiguous { candidates, hint, .. }) => {
                assert_eq!(candidates, ["nightstand-1", "nightstand-2"]);
                assert!(hint.contains("left"), "{hint}");
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(g("the sofa"), Err(PlanError::NotFound { .. })));
        assert!(matches!(g("the green nightstand"), Err(PlanError::NotFound { .. })));
        assert!(matches!(g("the window"), Err(PlanError::NotUnderstood(_))));
        assert!(matches!(g("it"), Err(PlanError::NotUnderstood(_))));
    }

    /// A 4 × 3.6 m bedroom with a door in the left wall and windows in the back wall (centre x
    /// = 0) and the right wall (centre z = 0).
    fn with_openings() -> Scene {
        let mut s = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.6, 3.6));
        let op = |id: &str, kind, wall, offset| crate::scene::Opening {
            id: String::from(id),
            kind,
            wall,
            offset,
            width: 1.0,
            height: 1.2,
            sill: if kind == OpeningKind::Door { 0.0 } else { 0.9 },
            swing: None,
            hinge: None,
        };
        s.room.openings = vec![
            op("door-1", OpeningKind::Door, 3, 0.8),
            op("window-1", OpeningKind::Window, 0, 2.0),
            op("window-2", OpeningKind::Window, 1, 1.8),
        ];
        s.objects = vec![obj("double_bed-1", Category::DoubleBed, 0.5, 0.3, [1.6, 0.6, 2.0], "")];
        s
    }

    fn opening(s: &Scene, text: &str, positions: &[[f32; 2]]) -> Result<Vec<String>, PlanError> {
        let ids: Vec<String> = s.room.openings.iter().map(|o| o.id.clone()).collect();
        let c = parser::parse_with_ids(&parser::tokenize(&format!("remove {text}"), &ids), &ids);
        let np = c[0].items.iter().find_map(|i| if let Item::Np(n) = i { Some(n.clone()) } else { None }).unwrap();
        ground_opening(s, &np, &[], positions, &Context::default()).map(|g| g.ids)
    }

    #[test]
    fn doors_and_windows_are_grounded_like_objects() {
        let s = with_openings();
        assert_eq!(opening(&s, "the door", &[]).unwrap(), ["door-1"]);
        assert_eq!(opening(&s, "the left window", &[]).unwrap(), ["window-1"]);
        assert_eq!(opening(&s, "the window", &[[1.0, 0.0]]).unwrap(), ["window-2"], "the window on the right");
        assert_eq!(opening(&s, "the front window", &[]).unwrap(), ["window-2"]);
        assert_eq!(opening(&s, "the second window", &[]).unwrap(), ["window-2"]);
        assert_eq!(opening(&s, "the last window", &[]).unwrap(), ["window-2"]);
        assert_eq!(opening(&s, "window 1", &[]).unwrap(), ["window-1"]);
        assert_eq!(opening(&s, "window-2", &[]).unwrap(), ["window-2"]);
        match opening(&s, "the window", &[]) {
            Err(PlanError::Ambiguous { candidates, hint, .. }) => {
                assert_eq!(candidates, ["window-1", "window-2"]);
                assert!(hint.contains("“the left window”"), "{hint}");
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(opening(&s, "the third window", &[]), Err(PlanError::NotFound { .. })));
        // A relation to furniture: the window behind the bed.
        let ids: Vec<String> = vec!["window-1".into()];
        let c = parser::parse_with_ids(&parser::tokenize("remove the window", &ids), &ids);
        let Item::Np(np) = &c[0].items[0] else { panic!() };
        let f = RelFilter { kind: RelKind::Behind, reference: "double_bed-1".into(), text: "behind the bed".into() };
        assert_eq!(ground_opening(&s, np, &[f], &[], &Context::default()).unwrap().ids, ["window-1"]);
        // As the object of an edit, a door or window is an error that says where they are edited.
        match ground(&s, np, &[], &[], &Context::default()) {
            Err(PlanError::NotUnderstood(m)) => {
                assert!(m.contains("part of the room") && m.contains("Inspector"), "{m}")
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_missing_door_names_what_the_room_has() {
        let mut s = with_openings();
        s.room.openings.remove(0);
        let e = opening(&s, "the door", &[]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "this scene has no door; its room has window-1 (window, 1.00 m wide, wall 0), window-2 (window, 1.00 m wide, wall 1)"
        );
        s.room.openings.clear();
        let e = opening(&s, "the door", &[]).unwrap_err();
        assert!(e.to_string().starts_with("this scene has no door (its room has no doors or windows)"), "{e}");
        // A chair near the door: the relation filter reads the door's stand-in box.
        let s = with_openings();
        let mut s2 = s.clone();
        s2.objects.push(obj("chair-1", Category::Chair, -1.5, 0.0, [0.5, 0.9, 0.5], ""));
        s2.objects.push(obj("chair-2", Category::Chair, 1.5, -1.2, [0.5, 0.9, 0.5], ""));
        let ids: Vec<String> = s2.objects.iter().map(|o| o.id.clone()).collect();
        let c = parser::parse_with_ids(&parser::tokenize("remove the chair", &ids), &ids);
        let Item::Np(np) = &c[0].items[0] else { panic!() };
        let f = RelFilter { kind: RelKind::Nearest, reference: "door-1".into(), text: "nearest the door".into() };
        assert_eq!(ground(&s2, np, &[f], &[], &Context::default()).unwrap().ids, ["chair-1"]);
    }

    #[test]
    fn relation_filters() {
        let s = scene();
        let f = RelFilter { kind: RelKind::Left, reference: "double_bed-1".into(), text: "left of the bed".into() };
        let r = ground(&s, &np("the nightstand"), &[f], &[], &Context::default()).unwrap();
        assert_eq!(r.ids, ["nightstand-1"]);
        let f = RelFilter { kind: RelKind::Nearest, reference: "wardrobe-2".into(), text: "near the wardrobe".into() };
        let r = ground(&s, &np("the nightstand"), &[f], &[], &Context::default()).unwrap();
        assert_eq!(r.ids, ["nightstand-2"]);
    }
}
