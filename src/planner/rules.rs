//! The offline rules planner: parse the command into clauses (`parser`), resolve every mention
//! against the scene (`grounding`), and turn each clause into atomic ops with its numbers,
//! directions and relations. No network, no model; well under a millisecond per command.
//!
//! Choices a designer should know (also written into the plan's notes when they apply):
//! * "left"/"right"/"front"/"back" are room directions (left = −x, front = +z), also in
//!   relations ("left of the bed" is the bed's room-left side, as in the scene graph).
//! * No distance → 0.5 m ("a bit" 0.2 m, "a lot" 1 m); no angle → 90° counter-clockwise
//!   ("slightly" 15°); "bigger"/"smaller" with no number → ×1.2 / ×0.8 ("slightly" ×1.1 / ×0.9,
//!   "much" ×1.5 / ×0.6). A bare number is metres for moves up to 5, centimetres above.
//! * A fraction with a sense changes the size by that part: "a quarter larger" ×1.25, "a third
//!   smaller" ×2/3, "enlarge by a quarter" ×1.25, "half again as big" ×1.5; without one, or
//!   with "as big", it is the factor itself: "half as big", "half the size" ×0.5.
//! * A furniture word before another furniture noun is a modifier ("the light wood nightstand"
//!   is a nightstand, "a bedside lamp" a lamp). One verb phrase acts on the objects it lists:
//!   two mentions in a row with nothing joining them ("move the bed the desk left") are an
//!   error, not two targets.
//! * The paper's template commands ("Move object towards the left direction for 0.5 meters :
//!   {description}", …) are read back exactly into the op they describe (`templates`).
//! * Turning "left" is counter-clockwise seen from above (positive yaw), "right" clockwise.
//! * "next to"/"beside" for add is "left of" or "right of" the reference, on the side with more
//!   free floor (ties go left), and "closely …" when the two centres would end up under 1 m
//!   apart (the scene graph's own threshold), judged from the reference's width and the new
//!   category's typical width. Explicit "left of"/"right of" stay as said; "right next to",
//!   "just left of", "close to the left of" make them "closely".
//! * "on top of"/"on"/"above"/"over" → "above"; "under"/"below" → "below".
//! * "opposite"/"facing"/"across from" X → the relation on X's own front side (room frame).
//! * An add with no place goes next to the largest object (lamps: above it), with a note.
//! * Doors and windows (docs/FORMATS.md, "Openings") are places and references, never targets
//!   ("move the door" is an error): "under"/"in front of" a window is the relation pointing into
//!   the room from its wall, "closely"; "next to"/"beside" a door or window is along its wall,
//!   "closely", on the side with more free wall; "toward"/"away from" and "to face" them work
//!   as for objects; "against the wall with the window" is that opening's wall (`openings`).
//! * "between A and B": a move goes halfway between their centres; an add goes next to the one
//!   that is furniture (the first if both are), on the side toward the other, "closely" when
//!   the two are under 2 m apart.

use super::grounding::{self, Context, Grounded, RelFilter};
use super::lexicon::{self, Degree, Det, Head, RelKind, ScaleSense, VerbKind};
use super::numbers::Quantity;
use super::parser::{self, Clause, Item, Np, NpHead, Prep, WallMode};
use super::{Plan, PlanError, Planner, aabb_half, approx_placement, check_ops, order_ops, templates};
use crate::layout::arrange;
use crate::ops::{self, Direction, EditOp, Frame};
use crate::scene::graph::{CLOSE_DISTANCE, Relation};
use crate::scene::{wrap_degrees, Category, Object, Scene};

/// The numbers a command gets when it gives none.
#[derive(Debug, Clone, PartialEq)]
pub struct Defaults {
    pub step: f32,
    pub small_step: f32,
    pub big_step: f32,
    pub angle: f32,
    pub small_angle: f32,
    pub bigger: f32,
    pub smaller: f32,
    pub slightly_bigger: f32,
    pub slightly_smaller: f32,
    pub much_bigger: f32,
    pub much_smaller: f32,
}

impl Default for Defaults {
    fn default() -> Self {
        Defaults {
            step: 0.5,
            small_step: 0.2,
            big_step: 1.0,
            angle: 90.0,
            small_angle: 15.0,
            bigger: 1.2,
            smaller: 0.8,
            slightly_bigger: 1.1,
            slightly_smaller: 0.9,
            much_bigger: 1.5,
            much_smaller: 0.6,
        }
    }
}

/// New objects one add phrase may ask for ("add eight chairs"); more is refused, not read as one.
const MAX_ADD_COUNT: u32 = 8;

/// The offline planner.
#[derive(Debug, Clone, Default)]
pub struct RulesPlanner {
    pub defaults: Defaults,
}

impl RulesPlanner {
    pub fn new() -> RulesPlanner {
        RulesPlanner::default()
    }
}

const EXAMPLE: &str = "e.g. “move the bed 30 cm left”, “rotate the chair 90°”, “add a nightstand next to the bed”";

impl Planner for RulesPlanner {
    fn name(&self) -> &'static str {
        "rules"
    }

    fn plan(&self, scene: &Scene, command: &str) -> Result<Plan, PlanError> {
        // A command typed over several lines (Shift+Enter) is one command; messages that quote
        // it stay on one line.
        let one_line = command.split_whitespace().collect::<Vec<_>>().join(" ");
        let trimmed = checked_command(&one_line)?;
        if let Some(plan) = templates::plan(scene, trimmed) {
            return finish(scene, plan?);
        }
        // Object ids and door and window ids are words of their own ("under window-2").
        let ids: Vec<String> = scene
            .objects
            .iter()
            .map(|o| o.id.to_lowercase())
            .chain(scene.room.openings.iter().map(|o| o.id.to_lowercase()))
            .collect();
        let tokens = parser::tokenize(trimmed, &ids);
        let clauses = parser::parse_with_ids(&tokens, &ids);
        if clauses.is_empty() {
            return Err(PlanError::NotUnderstood(format!("“{trimmed}” has no edit in it; {EXAMPLE}")));
        }
        let mut st = State {
            d: &self.defaults,
            scene: scene.clone(),
            ops: Vec::new(),
            notes: Vec::new(),
            ctx: Context::default(),
            last_verb: None,
        };
        for c in &clauses {
            st.clause(c)?;
        }
        if st.ops.is_empty() {
            if st.notes.is_empty() {
                return Err(PlanError::NotUnderstood(format!("“{trimmed}” did not give any edit; {EXAMPLE}")));
            }
            return Ok(Plan { ops: Vec::new(), notes: st.notes });
        }
        finish(scene, Plan { ops: st.ops, notes: st.notes })
    }
}

/// The command without surrounding space, unless it is empty or far too long.
fn checked_command(command: &str) -> Result<&str, PlanError> {
    let trimmed = command.trim();
    if trimmed.is_empty() {
        return Err(PlanError::NotUnderstood(format!("the command is empty; type an edit, {EXAMPLE}")));
    }
    let n = trimmed.chars().count();
    if n > parser::MAX_COMMAND_CHARS {
        return Err(PlanError::NotUnderstood(format!(
            "the command is {n} characters long; keep it under {} (one or a few edits at a time)",
            parser::MAX_COMMAND_CHARS
        )));
    }
    super::numbers::unreadable(trimmed).map_or(Ok(trimmed), |e| Err(PlanError::NotUnderstood(e)))
}

/// Puts the ops in the reference order, checks them against the scene in turn and drops
/// repeated notes. A plan over [`ops::MAX_OPS`] ops is refused here, with the words `editroom
/// edit` uses for an op file that long, so `plan`, `edit` and the app agree.
fn finish(scene: &Scene, plan: Plan) -> Result<Plan, PlanError> {
    super::check_op_count(plan.ops.len())?;
    let mut ops = plan.ops;
    order_ops(&mut ops);
    if let Err((i, e)) = check_ops(scene, &ops) {
        return Err(PlanError::Invalid(format!("op {} ({}) does not fit the scene: {e}", i + 1, ops[i].kind())));
    }
    let mut notes = Vec::new();
    for n in plan.notes {
        if !notes.contains(&n) {
            notes.push(n);
        }
    }
    Ok(Plan { ops, notes })
}

// ---------------------------------------------------------------------------------------------
// Clause structure: items regrouped into phrases with their attached relation/position words.

#[derive(Debug, Clone)]
struct Phrase {
    np: Np,
    posts: Vec<Post>,
}

#[derive(Debug, Clone)]
enum Post {
    Rel { kind: RelKind, text: String, reference: RefTo },
    Pos([f32; 2]),
}

#[derive(Debug, Clone)]
enum RefTo {
    Phrase(Box<Phrase>),
    /// "on its left": the previous mention.
    Previous,
    Missing,
}

#[derive(Debug, Clone)]
enum AimTo {
    Phrase(Box<Phrase>),
    Wall(Option<Direction>),
    /// "the wall with the window": the wall that mention is on.
    WallOf(Box<Phrase>),
    Dir(Direction),
    Center,
    Missing,
}

#[derive(Debug, Clone)]
enum Elem {
    Np(Phrase),
    Rel {
        kind: RelKind,
        closely: bool,
        text: String,
        reference: RefTo,
    },
    Pos([f32; 2]),
    /// "toward X", "away from X", "to face X".
    Aim {
        face: bool,
        away: bool,
        to: AimTo,
    },
    PrepNp(Prep, Phrase),
    /// "between A and B" (`b` is `None` when the second mention is missing).
    Between {
        text: String,
        closely: bool,
        a: Box<Phrase>,
        b: Option<Box<Phrase>>,
    },
    /// "against the wall with the window".
    WallOf {
        mode: WallMode,
        of: Box<Phrase>,
    },
    Item(Item),
}

/// Mentions nest at most this deep ("the lamp above the chair left of the desk" is 2): deeper
/// relation phrases are left to the clause, which keeps pathological input cheap.
const MAX_NESTING: usize = 3;

fn ref_phrase(items: &[Item], j: usize) -> Option<(Phrase, usize)> {
    ref_phrase_at(items, j, 1)
}

fn ref_phrase_at(items: &[Item], j: usize, depth: usize) -> Option<(Phrase, usize)> {
    let Some(Item::Np(np)) = items.get(j) else { return None };
    let mut p = Phrase { np: np.clone(), posts: Vec::new() };
    let mut k = j + 1;
    if depth >= MAX_NESTING {
        // Too deep: the bare noun phrase, without relation phrases after it.
        return Some((p, k - j));
    }
    loop {
        match items.get(k) {
            Some(Item::Pos(v, _)) => {
                p.posts.push(Post::Pos(*v));
                k += 1;
            }
            Some(Item::Rel { kind, text, .. })
                if !parser::rel_is_possessive(text) && !matches!(kind, RelKind::BothSides | RelKind::Between) =>
            {
                match ref_phrase_at(items, k + 1, depth + 1) {
                    Some((sub, used)) => {
                        p.posts.push(Post::Rel {
                            kind: *kind,
                            text: text.clone(),
                            reference: RefTo::Phrase(Box::new(sub)),
                        });
                        k += 1 + used;
                    }
                    None => break,
                }
            }
            _ => break,
        }
    }
    Some((p, k - j))
}

fn build_elems(items: &[Item]) -> Vec<Elem> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < items.len() {
        match &items[i] {
            Item::Np(np) => {
                out.push(Elem::Np(Phrase { np: np.clone(), posts: Vec::new() }));
                i += 1;
            }
            Item::Rel { kind: RelKind::Between, closely, text } if !parser::rel_is_possessive(text) => {
                match ref_phrase(items, i + 1) {
                    Some((a, used)) => {
                        let mut k = i + 1 + used;
                        let b = match (items.get(k), ref_phrase(items, k + 1)) {
                            (Some(Item::And), Some((b, used_b))) => {
                                k += 1 + used_b;
                                Some(Box::new(b))
                            }
                            _ => None,
                        };
                        out.push(Elem::Between { text: text.clone(), closely: *closely, a: Box::new(a), b });
                        i = k;
                    }
                    None => {
                        out.push(Elem::Rel {
                            kind: RelKind::Between,
                            closely: false,
                            text: text.clone(),
                            reference: RefTo::Missing,
                        });
                        i += 1;
                    }
                }
            }
            Item::Wall { side: None, mode }
                if matches!(items.get(i + 1), Some(Item::Prep(Prep::With))) && ref_phrase(items, i + 2).is_some() =>
            {
                let (of, used) = ref_phrase(items, i + 2).expect("checked above");
                out.push(Elem::WallOf { mode: *mode, of: Box::new(of) });
                i += 2 + used;
            }
            Item::Rel { kind, closely, text } => {
                if parser::rel_is_possessive(text) {
                    out.push(Elem::Rel {
                        kind: *kind,
                        closely: *closely,
                        text: parser::rel_text(text).to_string(),
                        reference: RefTo::Previous,
                    });
                    i += 1;
                } else if let Some((p, used)) = ref_phrase(items, i + 1) {
                    out.push(Elem::Rel {
                        kind: *kind,
                        closely: *closely,
                        text: text.clone(),
                        reference: RefTo::Phrase(Box::new(p)),
                    });
                    i += 1 + used;
                } else {
                    out.push(Elem::Rel {
                        kind: *kind,
                        closely: *closely,
                        text: text.clone(),
                        reference: RefTo::Missing,
                    });
                    i += 1;
                }
            }
            Item::Pos(v, _) => {
                out.push(Elem::Pos(*v));
                i += 1;
            }
            Item::Toward { away } | Item::Face { away } => {
                let face = matches!(items[i], Item::Face { .. });
                let (to, used) = match items.get(i + 1) {
                    Some(Item::Np(np)) if matches!(np.head, NpHead::Room) => (AimTo::Center, 1),
                    Some(Item::Np(_)) => match ref_phrase(items, i + 1) {
                        Some((p, used)) => (AimTo::Phrase(Box::new(p)), used),
                        None => (AimTo::Missing, 0),
                    },
                    Some(Item::Wall { side: None, .. })
                        if matches!(items.get(i + 2), Some(Item::Prep(Prep::With)))
                            && ref_phrase(items, i + 3).is_some() =>
                    {
                        let (of, used) = ref_phrase(items, i + 3).expect("checked above");
                        (AimTo::WallOf(Box::new(of)), 2 + used)
                    }
                    Some(Item::Wall { side, .. }) => (AimTo::Wall(*side), 1),
                    Some(Item::Dir(d)) => (AimTo::Dir(*d), 1),
                    Some(Item::Pos(v, _)) if *v == [0.0, 0.0] => (AimTo::Center, 1),
                    Some(Item::Center) => (AimTo::Center, 1),
                    _ => (AimTo::Missing, 0),
                };
                out.push(Elem::Aim { face, away: *away, to });
                i += 1 + used;
            }
            Item::Prep(p) => match ref_phrase(items, i + 1) {
                Some((ph, used)) => {
                    out.push(Elem::PrepNp(*p, ph));
                    i += 1 + used;
                }
                None => {
                    out.push(Elem::Item(Item::Prep(*p)));
                    i += 1;
                }
            },
            other => {
                out.push(Elem::Item(other.clone()));
                i += 1;
            }
        }
    }
    out
}

/// A clause's targets with the arguments that follow them.
#[derive(Debug, Clone, Default)]
struct Group {
    targets: Vec<Phrase>,
    args: Vec<Elem>,
}

fn is_op_arg(e: &Elem) -> bool {
    !matches!(e, Elem::Item(Item::And | Item::Unknown(_)))
}

/// Splits elements into groups "targets + arguments". Relation and position words right after a
/// target describe it when `attach` says so (otherwise they are arguments: a move's
/// destination).
fn group(elems: Vec<Elem>, attach: impl Fn(&Elem) -> bool) -> Vec<Group> {
    let mut groups: Vec<Group> = Vec::new();
    let mut cur = Group::default();
    let mut after_target = false;
    for e in elems {
        match e {
            Elem::Np(p) => {
                if !cur.targets.is_empty() && cur.args.iter().any(is_op_arg) {
                    groups.push(std::mem::take(&mut cur));
                }
                cur.targets.push(p);
                after_target = true;
            }
            e @ (Elem::Rel { .. } | Elem::Pos(_)) if after_target && attach(&e) => {
                let t = cur.targets.last_mut().expect("after_target implies a target");
                match e {
                    Elem::Rel { kind, text, reference, .. } => t.posts.push(Post::Rel { kind, text, reference }),
                    Elem::Pos(v) => t.posts.push(Post::Pos(v)),
                    _ => {}
                }
            }
            Elem::Item(Item::And) => {}
            e => {
                after_target = false;
                cur.args.push(e);
            }
        }
    }
    if !cur.targets.is_empty() || !cur.args.is_empty() {
        groups.push(cur);
    }
    // Targets with no arguments share the next group's ("the bed and, left of the desk, the chair 1 m left").
    for k in (0..groups.len()).rev() {
        if !groups[k].args.iter().any(is_op_arg) && k + 1 < groups.len() {
            groups[k].args = groups[k + 1].args.clone();
        }
    }
    groups
}

// ---------------------------------------------------------------------------------------------

struct State<'a> {
    d: &'a Defaults,
    /// The scene as the ops so far leave it (grounding of later clauses sees their effect).
    scene: Scene,
    ops: Vec<EditOp>,
    notes: Vec<String>,
    ctx: Context,
    /// A verbless continuation ("… and then 30 cm forward") reuses the last clause's verb.
    last_verb: Option<VerbKind>,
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
    fn note(&mut self, s: impl Into<String>) {
        self.notes.push(s.into());
    }

    fn push(&mut self, op: EditOp) -> Result<Option<String>, PlanError> {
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

    fn clause(&mut self, c: &Clause) -> Result<(), PlanError> {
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
    fn ground_phrase(&mut self, p: &Phrase) -> Result<Grounded, PlanError> {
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
    fn ground_one(&mut self, p: &Phrase) -> Result<String, PlanError> {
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
    fn previous_targets(&self) -> Result<Vec<String>, PlanError> {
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

    fn degree(args: &[Elem]) -> Option<Degree> {
        args.iter().find_map(|e| if let Elem::Item(Item::Degree(d)) = e { Some(*d) } else { None })
    }

    fn moves(&mut self, ids: &[String], args: &[Elem]) -> Result<(), PlanError> {
        let mut m = MoveArgs::read(args)?;
        m.pair_lengths();
        if m.motions.is_empty() {
            let lengths = m.evs.iter().any(|e| matches!(e, Ev::Len(_)));
            let hint = if lengths { " (a distance alone is not enough)" } else { "" };
            return Err(PlanError::NotUnderstood(format!(
                "which way? Say left, right, front or back{hint}, e.g. “move the bed 30 cm to the left”"
            )));
        }
        if let Some(n) = m.unit_note.take() {
            self.note(n);
        }
        let default_step = match Self::degree(args) {
            Some(Degree::Slight) => self.d.small_step,
            Some(Degree::Much) => self.d.big_step,
            None => self.d.step,
        };
        for id in ids {
            for motion in &m.motions {
                self.run_motion(id, motion, default_step)?;
            }
        }
        Ok(())
    }

    fn run_motion(&mut self, id: &str, motion: &Motion, default_step: f32) -> Result<(), PlanError> {
        match motion {
            Motion::Step(d, dist) => self.step_or_default(id, *d, *dist, default_step),
            Motion::Dest { kind, reference, text } => {
                let said = match reference {
                    RefTo::Phrase(p) => format!("{text} {}", p.np.text),
                    _ => text.clone(),
                };
                let r = self.reference_of(reference, text)?;
                self.move_to(id, *kind, &r, text, &said)
            }
            Motion::Between { text, a, b } => self.move_between(id, text, a, b.as_deref()),
            Motion::WallOf { of, mode, away, dist } => {
                let side = self.wall_of(of)?;
                if *away {
                    self.step_or_default(id, side.opposite(), *dist, default_step)
                } else {
                    self.move_wall(id, Some(side), *mode, *dist, default_step)
                }
            }
            Motion::Aim { away, to, dist } => {
                let point = self.aim_point(id, to)?;
                self.move_toward(id, point, *away, *dist, default_step)
            }
            Motion::Wall { side, mode, dist } => self.move_wall(id, *side, *mode, *dist, default_step),
            Motion::Center => self.move_center(id),
        }
    }

    /// A step of `dist` (a negative one goes the other way), or the default step with a note.
    fn step_or_default(&mut self, id: &str, d: Direction, dist: Option<f32>, default: f32) -> Result<(), PlanError> {
        match dist {
            Some(v) if v < 0.0 => self.step(id, d.opposite(), -v),
            Some(v) => self.step(id, d, v),
            None => {
                self.note(format!("no distance given: moved {} m {} (the default step)", fmt(default), d.name()));
                self.step(id, d, default)
            }
        }
    }

    /// The object a relation phrase's reference names.
    fn reference_of(&mut self, reference: &RefTo, text: &str) -> Result<String, PlanError> {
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

    /// Where "toward …"/"away from …" points for a move of `id`.
    fn aim_point(&mut self, id: &str, to: &AimTo) -> Result<Target, PlanError> {
        match to {
            AimTo::Phrase(p) => {
                let r = self.ground_one(p)?;
                if r == id {
                    return Err(PlanError::NotUnderstood("an object cannot move toward itself".into()));
                }
                Ok(Target::Object(r))
            }
            AimTo::Center => Ok(Target::Center),
            AimTo::Missing => {
                Err(PlanError::NotUnderstood("closer to what? e.g. “move the chair closer to the desk”".into()))
            }
            AimTo::Wall(_) | AimTo::WallOf(_) | AimTo::Dir(_) => unreachable!("read as steps and walls by MoveArgs"),
        }
    }

    fn step(&mut self, id: &str, d: Direction, dist: f32) -> Result<(), PlanError> {
        let dist = round(dist, 4);
        if dist <= 0.0 {
            return Err(PlanError::NotUnderstood("the distance must be more than zero".into()));
        }
        self.push(EditOp::Translate { target: id.to_string(), direction: d, distance: dist })?;
        Ok(())
    }

    /// Moves `id` by `dx`, `dz` as up to two translate ops: x first, unless the halfway point
    /// that leaves is taken and the other one is free (each op is judged where it ends).
    fn move_by(&mut self, id: &str, dx: f32, dz: f32) -> Result<bool, PlanError> {
        let (dx, dz) = (round(dx, 2), round(dz, 2));
        let x = (dx.abs() >= 0.01).then(|| (if dx < 0.0 { Direction::Left } else { Direction::Right }, dx.abs()));
        let z = (dz.abs() >= 0.01).then(|| (if dz < 0.0 { Direction::Back } else { Direction::Front }, dz.abs()));
        let z_first = x.is_some() && z.is_some() && !self.free_after(id, dx, 0.0) && self.free_after(id, 0.0, dz);
        let steps = if z_first { [z, x] } else { [x, z] };
        for (d, dist) in steps.into_iter().flatten() {
            self.step(id, d, dist)?;
        }
        Ok(x.is_some() || z.is_some())
    }

    /// Whether `id` moved by `dx`, `dz` stands free of the rest of the room.
    fn free_after(&self, id: &str, dx: f32, dz: f32) -> bool {
        let Some(i) = self.scene.objects.iter().position(|o| o.id == id) else { return true };
        let mut o = self.scene.objects[i].clone();
        o.position[0] += dx;
        o.position[2] += dz;
        ops::conflict::is_free(&self.scene, &o, Some(i))
    }

    fn obj(&self, id: &str) -> Result<Object, PlanError> {
        self.scene
            .get(id)
            .cloned()
            .ok_or_else(|| PlanError::NotFound { mention: id.to_string(), candidates: Vec::new() })
    }

    /// A reference's box: an object, or a door's or window's stand-in on its wall.
    fn reference_obj(&self, id: &str) -> Result<Object, PlanError> {
        self.scene.reference(id).ok_or_else(|| PlanError::NotFound { mention: id.to_string(), candidates: Vec::new() })
    }

    /// The opening `id` names, if it is a door or window.
    fn opening(&self, id: &str) -> Option<crate::scene::Opening> {
        self.scene.room.opening(id).cloned()
    }

    fn move_to(&mut self, id: &str, kind: RelKind, reference: &str, text: &str, said: &str) -> Result<(), PlanError> {
        if id == reference {
            return Err(PlanError::NotUnderstood(format!("an object cannot be moved {text} itself")));
        }
        let o = self.obj(id)?;
        if let Some(opening) = self.opening(reference) {
            return self.move_to_opening(&o, &opening, kind, text, said);
        }
        let r = self.obj(reference)?;
        if self.move_arranged(&o, &r, kind, text)? {
            return Ok(());
        }
        let (ohx, ohz) = aabb_half(&o);
        let (rhx, rhz) = aabb_half(&r);
        let gap = 0.05;
        let (ox, oz) = (o.position[0], o.position[2]);
        let (rx, rz) = (r.position[0], r.position[2]);
        let keep_z = if (oz - rz).abs() <= rhz { oz } else { rz };
        let keep_x = if (ox - rx).abs() <= rhx { ox } else { rx };
        let kind = match kind {
            RelKind::Side | RelKind::Nearest => {
                if ox < rx {
                    RelKind::Left
                } else {
                    RelKind::Right
                }
            }
            RelKind::Facing => match front_relation(&r) {
                Relation::LeftOf => RelKind::Left,
                Relation::RightOf => RelKind::Right,
                Relation::Behind => RelKind::Behind,
                _ => RelKind::Front,
            },
            RelKind::Head => RelKind::Front,
            k => k,
        };
        let (tx, tz) = match kind {
            RelKind::Left => (rx - rhx - gap - ohx, keep_z),
            RelKind::Right => (rx + rhx + gap + ohx, keep_z),
            RelKind::Front => (keep_x, rz + rhz + gap + ohz),
            RelKind::Behind => (keep_x, rz - rhz - gap - ohz),
            RelKind::Above | RelKind::Below => (rx, rz),
            _ => {
                return Err(PlanError::NotUnderstood(format!(
                    "cannot move one object {text}; move it left of or right of instead"
                )));
            }
        };
        if !self.move_by(id, tx - ox, tz - oz)? {
            self.note(format!("{id} is already {text} {reference}; nothing to move"));
        } else {
            self.note(format!("moved {id} {} {reference}", rel_kind_name(kind)));
        }
        Ok(())
    }

    /// "move the chair in front of the desk", "put the stool next to the wardrobe": where the
    /// reference has a front and a placement rule applies (`layout::arrange`), the rule's first
    /// free spot, with the rule's turn. `false` when none applies (then room directions).
    fn move_arranged(&mut self, o: &Object, r: &Object, kind: RelKind, text: &str) -> Result<bool, PlanError> {
        use arrange::{Place, Side};
        if !arrange::has_front(r.category) {
            return Ok(false);
        }
        let local = r.world_to_local_xz([o.position[0], o.position[2]]);
        let (near, far) = if local[0] < 0.0 { (Side::Left, Side::Right) } else { (Side::Right, Side::Left) };
        // "next to": the nearer side, else the other one.
        let sides = match (kind, head_at(r)) {
            (RelKind::Front | RelKind::Facing, _) | (RelKind::Head, HeadAt::Front) => vec![Side::Front],
            (RelKind::Behind, _) => vec![Side::Back],
            (RelKind::Head, HeadAt::FrontAndBack) => vec![Side::Front, Side::Back],
            (RelKind::Side | RelKind::Nearest | RelKind::Head, _) => vec![near, far],
            _ => return Ok(false),
        };
        let mut rest = self.scene.clone();
        rest.objects.retain(|x| x.id != o.id);
        let found = sides.iter().copied().find_map(|side| {
            let place = Place::Side(side);
            let rule = arrange::rule_for(o.category, r, place)?;
            ops::place::place_arranged(&rest, o, r, rule, place, &|_| true).map(|spot| (side, rule, spot))
        });
        let Some((side, rule, spot)) = found else {
            // No rule, or no free spot keeps it: still the reference's own side, straight out
            // from its middle (the editor stops short of what is in the way and says so).
            let side = sides[0];
            let n = side.normal();
            let reach = if matches!(side, Side::Left | Side::Right) { r.size[0] } else { r.size[2] } / 2.0 + 0.05 + o.size[0].max(o.size[2]) / 2.0;
            let p = r.local_to_world_xz([n[0] * reach, n[1] * reach]);
            self.move_by(&o.id, p[0] - o.position[0], p[1] - o.position[2])?;
            self.note(format!("moved {} {text} {} (its {} side); no free spot there keeps a placement rule", o.id, r.id, side.name()));
            return Ok(true);
        };
        self.move_by(&o.id, spot.position[0] - o.position[0], spot.position[2] - o.position[2])?;
        if wrap_degrees(spot.yaw - o.yaw).abs() >= 0.5 {
            self.rotate_one(&o.id, spot.yaw, true)?;
        }
        self.note(format!("moved {} {text} {} (its {} side), placed by the {} rule", o.id, r.id, side.name(), rule.name()));
        Ok(true)
    }

    /// "move the desk under the window", "put the chair next to the door": centred in front of
    /// the opening (past a door's zone) or beside it against its wall (`openings::spot`).
    fn move_to_opening(
        &mut self,
        o: &Object,
        opening: &crate::scene::Opening,
        kind: RelKind,
        text: &str,
        said: &str,
    ) -> Result<(), PlanError> {
        let span = super::openings::span(&self.scene, opening)?;
        let side =
            super::openings::side_of(&self.scene, opening, &span, kind, said, Some([o.position[0], o.position[2]]))?;
        let side = super::openings::fitting_side(&self.scene, opening, &span, side, o);
        let p = super::openings::spot(&self.scene, opening, &span, side, o);
        let rel = super::openings::relation(&span, side, false).name();
        let how = match side {
            super::openings::Side::Into if opening.is_door() => "into the room, past its zone",
            super::openings::Side::Into => "into the room from it",
            super::openings::Side::Along(_) => "beside it along its wall",
        };
        if !self.move_by(&o.id, p[0] - o.position[0], p[1] - o.position[2])? {
            self.note(format!("{} is already {text} {}; nothing to move", o.id, opening.id));
        } else {
            self.note(format!("“{said}”: moved {} {rel} {}, {how}", o.id, opening.id));
        }
        Ok(())
    }

    /// "move the chair between the door and the bed": halfway between their centres.
    fn move_between(&mut self, id: &str, text: &str, a: &Phrase, b: Option<&Phrase>) -> Result<(), PlanError> {
        let (ra, rb) = self.between_ends(text, a, b)?;
        if ra.id == id || rb.id == id {
            return Err(PlanError::NotUnderstood(format!("an object cannot be moved {text} itself and another")));
        }
        let o = self.obj(id)?;
        let mid = [(ra.position[0] + rb.position[0]) / 2.0, (ra.position[2] + rb.position[2]) / 2.0];
        if !self.move_by(id, mid[0] - o.position[0], mid[1] - o.position[2])? {
            self.note(format!("{id} is already halfway between {} and {}; nothing to move", ra.id, rb.id));
        } else {
            self.note(format!("moved {id} halfway between {} and {}", ra.id, rb.id));
        }
        Ok(())
    }

    /// The two references of "between A and B", each one object, door or window.
    fn between_ends(&mut self, text: &str, a: &Phrase, b: Option<&Phrase>) -> Result<(Object, Object), PlanError> {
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

    fn move_toward(
        &mut self,
        id: &str,
        to: Target,
        away: bool,
        dist: Option<f32>,
        default: f32,
    ) -> Result<(), PlanError> {
        let o = self.obj(id)?;
        let (tx, tz, gap_fn): (f32, f32, Option<Object>) = match &to {
            Target::Object(r) => {
                // A door or window: toward its centre on the wall, stopping before a door's zone.
                let stop = match self.opening(r) {
                    Some(op) => super::openings::obstacle(&self.scene, &op),
                    None => None,
                };
                let r = self.reference_obj(r)?;
                (r.position[0], r.position[2], Some(stop.unwrap_or(r)))
            }
            Target::Center => {
                let c = floor_center(&self.scene);
                (c[0], c[1], None)
            }
        };
        let (dx, dz) = (tx - o.position[0], tz - o.position[2]);
        if dx.abs() < 1e-4 && dz.abs() < 1e-4 {
            return Err(PlanError::NotUnderstood(format!("{id} is already there")));
        }
        let mut d = if dx.abs() >= dz.abs() {
            if dx < 0.0 { Direction::Left } else { Direction::Right }
        } else if dz < 0.0 {
            Direction::Back
        } else {
            Direction::Front
        };
        if away {
            d = d.opposite();
        }
        let Some(want) = dist else { return self.default_step_toward(id, &o, &to, gap_fn.as_ref(), d, away, [dx, dz], default) };
        // A distance the designer gave is never rewritten: where it cannot be done, the editor
        // stops short and reports the shortfall.
        self.step(id, d, want)
    }

    /// "move the chair toward the bed" with no distance: the default step, cut to the free gap
    /// (5 cm short of touching, or of a door's zone) or to the wall, said in a note.
    #[allow(clippy::too_many_arguments)]
    fn default_step_toward(&mut self, id: &str, o: &Object, to: &Target, gap_to: Option<&Object>, d: Direction, away: bool, delta: [f32; 2], default: f32) -> Result<(), PlanError> {
        let mut want = default;
        if !away {
            let free = match gap_to {
                Some(r) => axis_gap(o, r, d) - 0.05,
                None => if d.vector()[0] != 0.0 { delta[0].abs() } else { delta[1].abs() },
            };
            if free <= 0.01 {
                self.note(format!("{id} is already as close as it can get; nothing to move"));
                return Ok(());
            }
            if want > free {
                let before = match to {
                    Target::Object(r) if self.opening(r).is_some_and(|o| o.is_door()) => format!("{r}'s zone"),
                    _ => "touching".to_string(),
                };
                want = round(free, 2);
                self.note(format!("no distance given: moved {} m {} so {id} stops before {before}", fmt(want), d.name()));
                return self.step(id, d, want);
            }
        } else {
            let wall = wall_gap(&self.scene, o, d);
            if want > wall && wall > 0.01 {
                want = wall;
                self.note(format!("no distance given: moved {} m {} so {id} stays in the room", fmt(want), d.name()));
                return self.step(id, d, want);
            }
        }
        self.note(format!("no distance given: moved {} m {} (the default step)", fmt(want), d.name()));
        self.step(id, d, want)
    }

    /// The wall "the wall with the window" names: the opening's wall, or for furniture the wall
    /// nearest it.
    fn wall_of(&mut self, of: &Phrase) -> Result<Direction, PlanError> {
        let id = self.ground_one(of)?;
        if let Some(opening) = self.opening(&id) {
            let span = super::openings::span(&self.scene, &opening)?;
            let side = super::openings::wall_direction(&span);
            self.note(format!("the wall with {} is the {} wall", opening.id, side.name()));
            return Ok(side);
        }
        let o = self.obj(&id)?;
        Ok(Direction::ALL
            .into_iter()
            .min_by(|a, b| wall_gap(&self.scene, &o, *a).total_cmp(&wall_gap(&self.scene, &o, *b)))
            .unwrap_or(Direction::Back))
    }

    fn move_wall(
        &mut self,
        id: &str,
        side: Option<Direction>,
        mode: WallMode,
        dist: Option<f32>,
        default: f32,
    ) -> Result<(), PlanError> {
        let o = self.obj(id)?;
        let side = match side {
            Some(s) => s,
            None => {
                let best = Direction::ALL
                    .into_iter()
                    .min_by(|a, b| wall_gap(&self.scene, &o, *a).total_cmp(&wall_gap(&self.scene, &o, *b)))
                    .unwrap_or(Direction::Back);
                self.note(format!("the nearest wall to {id} is the {} wall", best.name()));
                best
            }
        };
        if mode == WallMode::Against {
            return self.move_flush(id, side);
        }
        let gap = wall_gap(&self.scene, &o, side);
        let dist = match mode {
            WallMode::Against => gap,
            // A distance given is kept (the editor stops short at the wall and says so); the
            // default step stops at the wall.
            WallMode::Toward => match dist {
                Some(v) => v,
                None => {
                    self.note(format!("no distance given: moved {} m {} (the default step)", fmt(default.min(gap)), side.name()));
                    default.min(gap)
                }
            },
        };
        if dist < 0.01 {
            self.note(format!("{id} is already against the {} wall; nothing to move", side.name()));
            return Ok(());
        }
        self.step(id, side, round(dist, 2))
    }

    /// "put the stool against the left wall": its back to that wall and flush with it (under
    /// 1 cm), at the free spot along the wall nearest its way straight there; straight there
    /// when no spot is free (the editor then says what is in the way). Turned first, in place,
    /// so the move is judged with the footprint it ends with.
    fn move_flush(&mut self, id: &str, side: Direction) -> Result<(), PlanError> {
        let yaw = dir_yaw(side.opposite());
        let o = self.obj(id)?;
        if wrap_degrees(yaw - o.yaw).abs() >= 0.5 {
            self.rotate_one(id, yaw, true)?;
        }
        let o = self.obj(id)?;
        let n = side.vector();
        let gap = (wall_gap(&self.scene, &o, side) * 100.0).floor() / 100.0;
        let along = [n[1].abs(), n[0].abs()];
        let mut rest = self.scene.clone();
        rest.objects.retain(|x| x.id != id);
        let (x0, x1, z0, z1) = floor_bounds(&self.scene);
        let reach = (x1 - x0).max(z1 - z0);
        let at = |off: f32| {
            let mut c = o.clone();
            c.position[0] += n[0] * gap + along[0] * off;
            c.position[2] += n[1] * gap + along[1] * off;
            c
        };
        let off = arrange::offsets(reach, 0.05).into_iter().find(|&off| ops::conflict::is_free(&rest, &at(off), None));
        if gap < 0.01 && off.is_none_or(|f| f == 0.0) {
            self.note(format!("{id} is already against the {} wall; nothing to move", side.name()));
            return Ok(());
        }
        let off = off.unwrap_or_else(|| {
            self.notes.push(format!("no free spot along the {} wall for {id}; moved straight to it", side.name()));
            0.0
        });
        if off != 0.0 {
            self.note(format!("{id} goes to the free stretch of the {} wall, {} m along it from straight ahead", side.name(), fmt(off)));
        }
        let (da, dn) = (round(off, 2), gap);
        let along_dir = if along[0] > 0.0 { if da < 0.0 { Direction::Left } else { Direction::Right } } else if da < 0.0 { Direction::Back } else { Direction::Front };
        // Two moves, in the order whose halfway point is free (each is judged where it ends).
        let mut halfway = o.clone();
        halfway.position[0] += along[0] * da;
        halfway.position[2] += along[1] * da;
        let along_first = ops::conflict::is_free(&rest, &halfway, None);
        let steps = [(along_dir, da.abs()), (side, dn)];
        for (d, dist) in if along_first { steps } else { [steps[1], steps[0]] } {
            if dist >= 0.01 {
                self.step(id, d, dist)?;
            }
        }
        Ok(())
    }

    fn move_center(&mut self, id: &str) -> Result<(), PlanError> {
        let o = self.obj(id)?;
        let c = floor_center(&self.scene);
        if !self.move_by(id, c[0] - o.position[0], c[1] - o.position[2])? {
            self.note(format!("{id} is already in the middle of the room"));
        }
        Ok(())
    }

    fn rotates(&mut self, ids: &[String], args: &[Elem], flip: bool) -> Result<(), PlanError> {
        let r = RotateArgs::read(args)?;
        if let Some((away, to)) = &r.aim
            && r.angle.is_none()
        {
            for id in ids {
                self.face(id, *away, to)?;
            }
            return Ok(());
        }
        let a = self.rotation_angle(&r, flip, Self::degree(args));
        for id in ids {
            self.rotate_one(id, a, r.absolute)?;
        }
        Ok(())
    }

    /// The angle a rotate clause asks for: as given (clockwise made negative), a half turn for
    /// "around"/"flip", else the default with a note.
    fn rotation_angle(&mut self, r: &RotateArgs, flip: bool, degree: Option<Degree>) -> f32 {
        match r.angle {
            Some(a) if r.sense == Some(-1) && a > 0.0 => -a,
            Some(a) => a,
            None if r.around || flip => 180.0,
            None => {
                let base = if degree == Some(Degree::Slight) { self.d.small_angle } else { self.d.angle };
                let a = if r.sense == Some(-1) { -base } else { base };
                self.note(format!(
                    "no angle given: rotated {}° {} (the default)",
                    fmt(base),
                    if a > 0.0 { "counter-clockwise" } else { "clockwise" }
                ));
                a
            }
        }
    }

    /// Rotates `id` by `a`, or to a yaw of `a` when `absolute` ("rotate it to 90°").
    fn rotate_one(&mut self, id: &str, a: f32, absolute: bool) -> Result<(), PlanError> {
        let a = if absolute {
            let o = self.obj(id)?;
            let d = wrap_degrees(a - o.yaw);
            self.note(format!("rotated {id} by {}° to reach a yaw of {}°", fmt(d), fmt(a)));
            d
        } else {
            a
        };
        let a = round(a, 3);
        if a == 0.0 {
            self.note(format!("{id} already has that orientation; nothing to rotate"));
            return Ok(());
        }
        if a.abs() > 360.0 {
            return Err(PlanError::Invalid(format!("rotate angle must be within ±360°, got {}°", fmt(a))));
        }
        self.push(EditOp::Rotate { target: id.to_string(), angle: a })?;
        Ok(())
    }

    fn face(&mut self, id: &str, away: bool, to: &AimTo) -> Result<(), PlanError> {
        let o = self.obj(id)?;
        let desired = match to {
            AimTo::Phrase(p) => {
                if matches!(p.np.head, NpHead::Room) {
                    let c = floor_center(&self.scene);
                    yaw_to(&o, c)
                } else {
                    let r = self.ground_one(p)?;
                    if r == id {
                        return Err(PlanError::NotUnderstood("an object cannot face itself".into()));
                    }
                    // A door or window: its centre on the wall.
                    let r = self.reference_obj(&r)?;
                    yaw_to(&o, [r.position[0], r.position[2]])
                }
            }
            AimTo::Center => yaw_to(&o, floor_center(&self.scene)),
            AimTo::Wall(Some(d)) | AimTo::Dir(d) => Some(dir_yaw(*d)),
            AimTo::WallOf(of) => Some(dir_yaw(self.wall_of(of)?)),
            AimTo::Wall(None) => {
                return Err(PlanError::NotUnderstood("face which wall? Say left, right, front or back wall".into()));
            }
            AimTo::Missing => {
                return Err(PlanError::NotUnderstood("face what? e.g. “turn the chair to face the desk”".into()));
            }
        };
        let Some(mut desired) = desired else {
            return Err(PlanError::NotUnderstood(format!("{id} is at that very spot; cannot face it")));
        };
        if away {
            desired += 180.0;
        }
        let delta = round(wrap_degrees(desired - o.yaw), 1);
        if delta.abs() < 0.5 {
            self.note(format!("{id} already faces that way; nothing to rotate"));
            return Ok(());
        }
        self.note(format!("rotated {id} by {}° so it faces {}", fmt(delta), if away { "away" } else { "that way" }));
        self.push(EditOp::Rotate { target: id.to_string(), angle: delta })?;
        Ok(())
    }

    fn scales(&mut self, ids: &[String], args: &[Elem], sense: ScaleSense) -> Result<(), PlanError> {
        let s = ScaleArgs::read(args, sense);
        for id in ids {
            let f = round(self.scale_factor(id, &s)?, 4);
            if f.is_nan() || f <= 0.0 || f == 1.0 {
                return Err(PlanError::Invalid(format!("a scale factor of {} changes nothing", fmt(f))));
            }
            self.push(EditOp::Scale { target: id.clone(), factor: f })?;
        }
        Ok(())
    }

    /// The factor a scale clause gives `id`.
    fn scale_factor(&mut self, id: &str, s: &ScaleArgs) -> Result<f32, PlanError> {
        if let Some(f) = s.fixed {
            return Ok(f);
        }
        let Some((q, to)) = s.qty else {
            let f = self.default_factor(s)?;
            return self.within_real_sizes(id, f);
        };
        Ok(match q {
            Quantity::Factor(f) => {
                if s.as_big && s.sign >= 0 {
                    f
                } else {
                    orient(f, s.sign)
                }
            }
            Quantity::Percent(p) => s.percent(p, to),
            // "half as big" is ×0.5; "a quarter larger", "shrink by a third" change the size by
            // that part: ×1.25, ×2/3.
            Quantity::Fraction(f) if s.as_big => f,
            Quantity::Fraction(f) => s.percent(f * 100.0, to),
            Quantity::Bare(v) => self.bare_factor(v, to, s)?,
            Quantity::Length(l) => self.length_factor(id, l, s)?,
            Quantity::Angle(_) => {
                return Err(PlanError::NotUnderstood("a scale takes a factor (e.g. 1.5 times), not an angle".into()));
            }
        })
    }

    /// A number with no unit: a factor up to 10, a percentage above.
    fn bare_factor(&mut self, v: f32, to: bool, s: &ScaleArgs) -> Result<f32, PlanError> {
        if v > 0.0 && v <= 10.0 {
            Ok(if s.as_big && s.sign >= 0 { v } else { orient(v, s.sign) })
        } else if v > 10.0 && v < 1000.0 {
            self.note(format!("no unit given: read {} as {}%", fmt(v), fmt(v)));
            Ok(s.percent(v, to))
        } else {
            Err(PlanError::NotUnderstood(format!("{} is not a scale factor; say e.g. “1.5 times bigger”", fmt(v))))
        }
    }

    /// "20 cm wider": the uniform factor that adds 20 cm to that dimension.
    fn length_factor(&mut self, id: &str, l: f32, s: &ScaleArgs) -> Result<f32, PlanError> {
        if s.sign == 0 {
            return Err(PlanError::NotUnderstood("bigger or smaller? e.g. “make the desk 20 cm wider”".into()));
        }
        let o = self.obj(id)?;
        let dim = match s.axis {
            lexicon::SizeAxis::Height => o.size[1],
            lexicon::SizeAxis::Width => o.size[0],
            _ => o.size[0].max(o.size[2]),
        };
        let delta = l * s.sign as f32;
        let f = (dim + delta) / dim;
        self.note(format!(
            "scaling is uniform: ×{} changes {id}'s {} m dimension by {} m",
            fmt(round(f, 4)),
            fmt(dim),
            fmt(delta)
        ));
        Ok(f)
    }

    /// "bigger"/"smaller" with no number: the defaults, by degree.
    fn default_factor(&mut self, s: &ScaleArgs) -> Result<f32, PlanError> {
        Ok(match (s.sign, s.degree) {
            (1, Some(Degree::Slight)) => self.default_scale(self.d.slightly_bigger, "slightly bigger"),
            (1, Some(Degree::Much)) => self.default_scale(self.d.much_bigger, "much bigger"),
            (1, None) => self.default_scale(self.d.bigger, "bigger"),
            (-1, Some(Degree::Slight)) => self.default_scale(self.d.slightly_smaller, "slightly smaller"),
            (-1, Some(Degree::Much)) => self.default_scale(self.d.much_smaller, "much smaller"),
            (-1, None) => self.default_scale(self.d.smaller, "smaller"),
            _ => {
                return Err(PlanError::NotUnderstood(
                    "bigger or smaller? e.g. “scale the bed by 1.2” or “make the bed 10% smaller”".into(),
                ));
            }
        })
    }

    /// A default growth ("make the bed bigger") kept within the real sizes of the piece's class
    /// (every extent at most its 95th percentile, `data::sizes`): cut to the largest real size,
    /// said in a note; refused when the piece is already that big. A number the designer gave
    /// is never cut, and a default shrink is not (a smaller piece is what was asked).
    fn within_real_sizes(&mut self, id: &str, f: f32) -> Result<f32, PlanError> {
        let o = self.obj(id)?;
        let Some(real) = crate::data::sizes::sizes_of(o.category).filter(|_| f > 1.0) else { return Ok(f) };
        let cap = (0..3).map(|k| real.p95[k] / o.size[k].max(1e-4)).fold(f32::INFINITY, f32::min);
        if f <= cap {
            return Ok(f);
        }
        let cut = (cap * 100.0).floor() / 100.0;
        if cut < 1.02 {
            return Err(PlanError::Invalid(format!(
                "{id} is already about as big as a real {} comes ({} m); give a factor to scale it anyway, e.g. “make it 10% bigger”",
                o.category.label(),
                o.size.map(fmt).join(" × ")
            )));
        }
        self.note(format!("×{} instead of ×{}: that is the largest real {} (its class's 95th percentile)", fmt(cut), fmt(f), o.category.label()));
        Ok(cut)
    }

    fn default_scale(&mut self, f: f32, what: &str) -> f32 {
        self.note(format!("no factor given: scaled by {} (the default for “{what}”)", fmt(f)));
        f
    }

    // -- replace -----------------------------------------------------------------------------

    fn replace(&mut self, items: &[Item]) -> Result<(Vec<String>, Option<Head>), PlanError> {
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

    // -- add ---------------------------------------------------------------------------------

    fn add(&mut self, items: &[Item]) -> Result<(Vec<String>, Option<Head>), PlanError> {
        struct Spec {
            phrase: Phrase,
            loc: Option<Elem>,
        }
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
        let room = self.scene.room.room_type;
        let mut used = Vec::new();
        let mut head_out = None;
        for spec in specs {
            let np = &spec.phrase.np;
            let head = match &np.head {
                NpHead::Noun(h, _) => *h,
                NpHead::One => self.ctx.last_head.ok_or_else(|| {
                    PlanError::NotUnderstood(format!("“{}”: one what? Name the kind of object", np.text))
                })?,
                NpHead::NonFurniture(name) => {
                    return Err(PlanError::NotUnderstood(format!(
                        "EditRoom has no {name} category; it can add: {}",
                        allowed(room)
                    )));
                }
                NpHead::Opening(_) => return Err(opening_not_furniture(&np.text)),
                NpHead::Id(id) => {
                    return Err(PlanError::NotUnderstood(format!(
                        "{id} is already in the room; to add a copy say “add another …”"
                    )));
                }
                _ => {
                    return Err(PlanError::NotUnderstood(format!(
                        "add what? “{}” is not a kind of furniture",
                        np.text
                    )));
                }
            };
            let noun = match &np.head {
                NpHead::Noun(_, n) => n.clone(),
                _ => "object".into(),
            };
            // "add a chair at the head of the table": "the table" is one the room has, never a
            // second one to add.
            if np.det == Some(Det::Definite)
                && let Ok(id) = self.ground_one(&spec.phrase)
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
            let count = count as usize;
            let description = new_description(np, category);
            // Where: a reference (an object, door or window) and relation(s).
            let (reference, relations, frame) = match &spec.loc {
                Some(Elem::Rel { kind, closely, reference, text }) => {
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
                                _ => text.clone(),
                            };
                            let (rels, note) =
                                super::openings::add_relations(&self.scene, &opening, *kind, *closely, count, &said)?;
                            self.note(note);
                            (rels, Frame::Room)
                        }
                        None => {
                            let o = self.obj(&r)?;
                            self.add_relations(&o, category, *kind, *closely, count)?
                        }
                    };
                    (r, relations, frame)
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
                    let (rel, note) = super::openings::against_wall_of(&self.scene, &opening, category)?;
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
            };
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

    /// "swap the two armchairs", "switch the armchair with the sofa": each takes the other's
    /// place and turn (so a pair turned to a table between them still faces it). `None` when
    /// the clause names something new ("swap the bed for a sofa" is a replace).
    fn swap(&mut self, items: &[Item]) -> Result<Option<(Vec<String>, Option<Head>)>, PlanError> {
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
        let d = super::openings::direction_of(v);
        if let Some(opening) = self.opening(&base.id) {
            let span = super::openings::span(&self.scene, &opening)?;
            if d.vector()[0] * span.inward[0] + d.vector()[1] * span.inward[1] < -0.5 {
                return Err(PlanError::NotUnderstood(format!(
                    "“{text} {} and …”: the way from {} to {} leaves the room; name furniture as one end",
                    a.np.text, base.id, other.id
                )));
            }
        }
        let rel = super::openings::relation_toward(d, closely || dist < 2.0 * CLOSE_DISTANCE);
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

enum Target {
    Object(String),
    Center,
}

// ---------------------------------------------------------------------------------------------
// Rotate and scale clauses' arguments.

#[derive(Debug, Default)]
struct RotateArgs {
    angle: Option<f32>,
    /// "rotate it to 90°": a yaw to reach, not an angle to turn by.
    absolute: bool,
    /// +1 counter-clockwise, −1 clockwise.
    sense: Option<i8>,
    around: bool,
    /// What to face ("toward the desk"), and whether away from it.
    aim: Option<(bool, AimTo)>,
}

impl RotateArgs {
    fn read(args: &[Elem]) -> Result<RotateArgs, PlanError> {
        let mut r = RotateArgs::default();
        let mut prev_to = false;
        for e in args {
            match e {
                Elem::Item(Item::Qty(q)) => r.quantity(*q, prev_to)?,
                Elem::Item(Item::Sense(s)) => r.sense = Some(*s),
                Elem::Item(Item::Dir(Direction::Left)) => r.sense = Some(1),
                Elem::Item(Item::Dir(Direction::Right)) => r.sense = Some(-1),
                Elem::Item(Item::Dir(d)) => r.aim = Some((false, AimTo::Dir(*d))),
                Elem::Item(Item::Around) => r.around = true,
                Elem::Aim { away, to, .. } => r.aim = Some((*away, to.clone())),
                Elem::Rel { kind: RelKind::Facing, reference: RefTo::Phrase(p), .. } => {
                    r.aim = Some((false, AimTo::Phrase(p.clone())));
                }
                Elem::PrepNp(Prep::To, p) if r.aim.is_none() => {
                    r.aim = Some((false, AimTo::Phrase(Box::new(p.clone()))));
                }
                Elem::Item(Item::Wall { side, .. }) if r.aim.is_none() => r.aim = Some((false, AimTo::Wall(*side))),
                Elem::WallOf { of, .. } if r.aim.is_none() => r.aim = Some((false, AimTo::WallOf(of.clone()))),
                _ => {}
            }
            prev_to = matches!(e, Elem::Item(Item::Prep(Prep::To)));
        }
        Ok(r)
    }

    fn quantity(&mut self, q: Quantity, after_to: bool) -> Result<(), PlanError> {
        match q {
            Quantity::Angle(a) | Quantity::Bare(a) | Quantity::Fraction(a) => {
                if self.angle.is_none() {
                    self.angle = Some(a);
                    self.absolute = after_to;
                }
                Ok(())
            }
            Quantity::Length(_) => Err(PlanError::NotUnderstood(
                "a rotation takes an angle (e.g. 90 degrees); to move the object, say “move … 30 cm left”".into(),
            )),
            Quantity::Factor(_) | Quantity::Percent(_) => Err(PlanError::NotUnderstood(
                "a rotation takes an angle, e.g. “rotate the chair 45 degrees”".into(),
            )),
        }
    }
}

#[derive(Debug)]
struct ScaleArgs {
    /// +1 bigger, −1 smaller, 0 not said.
    sign: i8,
    /// "double", "halve": the verb's own factor.
    fixed: Option<f32>,
    /// The first quantity, and whether "to" came right before it ("scale it to 50%").
    qty: Option<(Quantity, bool)>,
    axis: lexicon::SizeAxis,
    /// "twice as big", "half as big".
    as_big: bool,
    degree: Option<Degree>,
}

impl ScaleArgs {
    fn read(args: &[Elem], sense: ScaleSense) -> ScaleArgs {
        let mut s = ScaleArgs {
            sign: match sense {
                ScaleSense::Bigger => 1,
                ScaleSense::Smaller => -1,
                _ => 0,
            },
            fixed: if let ScaleSense::Fixed(f) = sense { Some(f) } else { None },
            qty: None,
            axis: lexicon::SizeAxis::Volume,
            as_big: args.iter().any(|e| matches!(e, Elem::Item(Item::AsBig(_)))),
            degree: State::degree(args),
        };
        let mut prev_to = false;
        for e in args {
            s.read_one(e, prev_to);
            prev_to = matches!(e, Elem::Item(Item::Prep(Prep::To)));
        }
        s
    }

    fn read_one(&mut self, e: &Elem, prev_to: bool) {
        match e {
            Elem::Item(Item::Comp { sign, axis }) => {
                self.sign = *sign;
                self.axis = *axis;
            }
            Elem::Item(Item::AsBig(s)) if *s < 0 => self.sign = -1,
            Elem::Item(Item::Vertical(w)) => {
                let up = matches!(w.as_str(), "up" | "upward" | "upwards" | "higher" | "raise" | "lift");
                self.sign = if up { 1 } else { -1 };
            }
            Elem::Item(Item::Qty(q)) if self.qty.is_none() => self.qty = Some((*q, prev_to)),
            Elem::Item(Item::Unknown(w)) => {
                if let Some((a, s)) = lexicon::size_word(w) {
                    self.sign = s;
                    self.axis = a;
                }
            }
            _ => {}
        }
    }

    /// `p` percent: of the size after "to" or with no sense, else added or taken away.
    fn percent(&self, p: f32, to: bool) -> f32 {
        if to || self.sign == 0 { p / 100.0 } else { 1.0 + self.sign as f32 * p / 100.0 }
    }
}

// ---------------------------------------------------------------------------------------------
// A move clause's arguments: motions in the order typed, and the lengths that go with them.

#[derive(Debug, Clone)]
enum Motion {
    Step(Direction, Option<f32>),
    Dest { kind: RelKind, reference: RefTo, text: String },
    Aim { away: bool, to: AimTo, dist: Option<f32> },
    Wall { side: Option<Direction>, mode: WallMode, dist: Option<f32> },
    /// "between the door and the bed".
    Between { text: String, a: Box<Phrase>, b: Option<Box<Phrase>> },
    /// "against the wall with the window" (`away`: "away from the wall with the window").
    WallOf { of: Box<Phrase>, mode: WallMode, away: bool, dist: Option<f32> },
    Center,
}

/// A direction (the index of its step in the motions) or a length, in the order typed.
#[derive(Debug, Clone, Copy)]
enum Ev {
    Dir(usize),
    Len(f32),
}

#[derive(Debug, Default)]
struct MoveArgs {
    motions: Vec<Motion>,
    evs: Vec<Ev>,
    /// "no unit given: read 40 as centimetres".
    unit_note: Option<String>,
}

impl MoveArgs {
    fn read(args: &[Elem]) -> Result<MoveArgs, PlanError> {
        let has_explicit_dir = args.iter().any(|e| matches!(e, Elem::Item(Item::Dir(_))));
        let mut m = MoveArgs::default();
        for e in args {
            m.read_one(e, has_explicit_dir)?;
        }
        Ok(m)
    }

    fn step(&mut self, d: Direction) {
        self.motions.push(Motion::Step(d, None));
        self.evs.push(Ev::Dir(self.motions.len() - 1));
    }

    fn has_dest(&self) -> bool {
        self.motions.iter().any(|m| matches!(m, Motion::Dest { .. } | Motion::Between { .. }))
    }

    fn read_one(&mut self, e: &Elem, has_explicit_dir: bool) -> Result<(), PlanError> {
        match e {
            Elem::Item(Item::Dir(d)) => self.step(*d),
            Elem::Pos(v) if !has_explicit_dir => {
                if *v == [0.0, 0.0] {
                    self.motions.push(Motion::Center);
                } else if let Some(d) = vec_dir(*v) {
                    self.step(d);
                }
            }
            Elem::Item(Item::Qty(q)) => self.quantity(*q)?,
            Elem::Rel { kind, reference, text, .. } if !self.has_dest() => {
                self.motions.push(Motion::Dest { kind: *kind, reference: reference.clone(), text: text.clone() });
            }
            Elem::PrepNp(Prep::To, p) if !matches!(p.np.head, NpHead::Room) => self.motions.push(Motion::Dest {
                kind: RelKind::Side,
                reference: RefTo::Phrase(Box::new(p.clone())),
                text: format!("to {}", p.np.text),
            }),
            Elem::Aim { face: false, away, to } => self.aim(*away, to),
            Elem::Aim { face: true, .. } => {
                return Err(PlanError::NotUnderstood("to make it face something, say “rotate … to face …”".into()));
            }
            Elem::Item(Item::Wall { side, mode }) => {
                self.motions.push(Motion::Wall { side: *side, mode: *mode, dist: None })
            }
            Elem::WallOf { mode, of } => {
                self.motions.push(Motion::WallOf { of: of.clone(), mode: *mode, away: false, dist: None })
            }
            Elem::Between { text, a, b, .. } if !self.has_dest() => {
                self.motions.push(Motion::Between { text: text.clone(), a: a.clone(), b: b.clone() })
            }
            Elem::Item(Item::Center) => self.motions.push(Motion::Center),
            _ => {}
        }
        Ok(())
    }

    fn quantity(&mut self, q: Quantity) -> Result<(), PlanError> {
        match q {
            Quantity::Length(m) => self.evs.push(Ev::Len(m)),
            Quantity::Bare(v) | Quantity::Fraction(v) => {
                let (m, note) = bare_length(v)?;
                self.unit_note = Some(note);
                self.evs.push(Ev::Len(m));
            }
            Quantity::Angle(_) => {
                return Err(PlanError::NotUnderstood(
                    "a move takes a distance (e.g. 30 cm); to turn the object, say “rotate … 90 degrees”".into(),
                ));
            }
            Quantity::Factor(_) | Quantity::Percent(_) => {
                return Err(PlanError::NotUnderstood(
                    "a move takes a distance (e.g. 30 cm); to resize, say “make … bigger”".into(),
                ));
            }
        }
        Ok(())
    }

    fn aim(&mut self, away: bool, to: &AimTo) {
        match to {
            AimTo::Dir(d) => self.step(if away { d.opposite() } else { *d }),
            AimTo::Wall(side) => self.motions.push(Motion::Wall {
                side: *side,
                mode: if away { WallMode::Against } else { WallMode::Toward },
                dist: None,
            }),
            AimTo::WallOf(of) => {
                self.motions.push(Motion::WallOf { of: of.clone(), mode: WallMode::Toward, away, dist: None })
            }
            to => self.motions.push(Motion::Aim { away, to: to.clone(), dist: None }),
        }
    }

    /// Gives each step its length in the style the command uses ("30 cm left" or "left 30
    /// cm"), and aims and walls the first length no step took.
    fn pair_lengths(&mut self) {
        let dirs: Vec<usize> = (0..self.evs.len()).filter(|&k| matches!(self.evs[k], Ev::Dir(_))).collect();
        let lens: Vec<usize> = (0..self.evs.len()).filter(|&k| matches!(self.evs[k], Ev::Len(_))).collect();
        let mut dist_of: Vec<Option<f32>> = vec![None; self.motions.len()];
        let mut used = vec![false; self.evs.len()];
        if !dirs.is_empty() && !lens.is_empty() {
            if lens[0] < dirs[0] {
                self.pair_prefix(&dirs, &lens, &mut dist_of, &mut used);
            } else {
                self.pair_suffix(&dirs, &lens, &mut dist_of, &mut used);
            }
            self.share_trailing(&dirs, &lens, &mut dist_of);
        }
        let leftover = lens.iter().filter(|&&l| !used[l]).find_map(|&l| len_at(&self.evs, l));
        for (m, motion) in self.motions.iter_mut().enumerate() {
            match motion {
                Motion::Step(_, dist) => *dist = dist_of[m],
                Motion::Aim { dist, .. } | Motion::Wall { dist, .. } | Motion::WallOf { dist, .. } => *dist = leftover,
                _ => {}
            }
        }
    }

    /// "30 cm left and 10 cm back": each length goes to the direction right after it.
    fn pair_prefix(&self, dirs: &[usize], lens: &[usize], dist_of: &mut [Option<f32>], used: &mut [bool]) {
        for &l in lens {
            if let Some(&d) = dirs.iter().find(|&&d| d > l && !dirs.iter().any(|&x| x < d && x > l))
                && let (Ev::Dir(m), Ev::Len(v)) = (self.evs[d], self.evs[l])
                && dist_of[m].is_none()
            {
                dist_of[m] = Some(v);
                used[l] = true;
            }
        }
    }

    /// "left 30 cm and back 10 cm": each direction takes the first length before the next one.
    fn pair_suffix(&self, dirs: &[usize], lens: &[usize], dist_of: &mut [Option<f32>], used: &mut [bool]) {
        for (k, &d) in dirs.iter().enumerate() {
            let next_dir = dirs.get(k + 1).copied().unwrap_or(usize::MAX);
            if let Some(&l) = lens.iter().find(|&&l| l > d && l < next_dir && !used[l])
                && let (Ev::Dir(m), Ev::Len(v)) = (self.evs[d], self.evs[l])
            {
                dist_of[m] = Some(v);
                used[l] = true;
            }
        }
    }

    /// "left and forward by 1 m": one trailing length for every direction.
    fn share_trailing(&self, dirs: &[usize], lens: &[usize], dist_of: &mut [Option<f32>]) {
        if lens.len() != 1 || dirs.len() < 2 || lens[0] <= *dirs.last().unwrap_or(&0) {
            return;
        }
        let Some(v) = len_at(&self.evs, lens[0]) else { return };
        for &d in dirs {
            if let Ev::Dir(m) = self.evs[d] {
                dist_of[m] = Some(v);
            }
        }
    }
}

fn len_at(evs: &[Ev], k: usize) -> Option<f32> {
    if let Ev::Len(v) = evs[k] { Some(v) } else { None }
}

fn orient(f: f32, sign: i8) -> f32 {
    if (sign < 0 && f > 1.0) || (sign > 0 && f < 1.0 && f > 0.0) { 1.0 / f } else { f }
}

fn bare_length(v: f32) -> Result<(f32, String), PlanError> {
    let a = v.abs();
    if a > 0.0 && a <= 5.0 {
        Ok((v, format!("no unit given: read {} as metres", fmt(v))))
    } else if a > 5.0 && a <= 500.0 {
        Ok((v / 100.0, format!("no unit given: read {} as centimetres", fmt(v))))
    } else {
        Err(PlanError::NotUnderstood(format!("{} is not a distance a room allows; say e.g. “30 cm”", fmt(v))))
    }
}

fn vec_dir(v: [f32; 2]) -> Option<Direction> {
    if v == [0.0, 0.0] {
        return None;
    }
    Some(if v[0].abs() >= v[1].abs() {
        if v[0] < 0.0 { Direction::Left } else { Direction::Right }
    } else if v[1] < 0.0 {
        Direction::Back
    } else {
        Direction::Front
    })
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

/// The relation on `r`'s own front side, in the room frame.
fn front_relation(r: &Object) -> Relation {
    let f = r.front_xz();
    if f[0].abs() > f[1].abs() {
        if f[0] > 0.0 { Relation::RightOf } else { Relation::LeftOf }
    } else if f[1] < 0.0 {
        Relation::Behind
    } else {
        Relation::InFrontOf
    }
}

fn rel_kind_name(k: RelKind) -> &'static str {
    match k {
        RelKind::Left => "left of",
        RelKind::Right => "right of",
        RelKind::Front => "in front of",
        RelKind::Behind => "behind",
        RelKind::Above => "above",
        RelKind::Below => "below",
        _ => "next to",
    }
}

/// The floor's bounding box `(min x, max x, min z, max z)`.
fn floor_bounds(scene: &Scene) -> (f32, f32, f32, f32) {
    let poly = scene.room.floor_polygon();
    let mut b = (f32::INFINITY, f32::NEG_INFINITY, f32::INFINITY, f32::NEG_INFINITY);
    for p in poly {
        b.0 = b.0.min(p[0]);
        b.1 = b.1.max(p[0]);
        b.2 = b.2.min(p[1]);
        b.3 = b.3.max(p[1]);
    }
    if !b.0.is_finite() {
        let (hx, hz) = (scene.room.size[0] / 2.0, scene.room.size[2] / 2.0);
        return (-hx, hx, -hz, hz);
    }
    b
}

fn floor_center(scene: &Scene) -> [f32; 2] {
    let b = floor_bounds(scene);
    [(b.0 + b.1) / 2.0, (b.2 + b.3) / 2.0]
}

/// Free floor between `o`'s box and the wall in direction `d`.
fn wall_gap(scene: &Scene, o: &Object, d: Direction) -> f32 {
    let (x0, x1, z0, z1) = floor_bounds(scene);
    let (hx, hz) = aabb_half(o);
    let (x, z) = (o.position[0], o.position[2]);
    let g = match d {
        Direction::Left => (x - hx) - x0,
        Direction::Right => x1 - (x + hx),
        Direction::Back => (z - hz) - z0,
        Direction::Front => z1 - (z + hz),
    };
    g.max(0.0)
}

/// Free space between the boxes of `o` and `r` along direction `d` (0 when they overlap).
fn axis_gap(o: &Object, r: &Object, d: Direction) -> f32 {
    let (ohx, ohz) = aabb_half(o);
    let (rhx, rhz) = aabb_half(r);
    let g = match d {
        Direction::Left => (o.position[0] - ohx) - (r.position[0] + rhx),
        Direction::Right => (r.position[0] - rhx) - (o.position[0] + ohx),
        Direction::Back => (o.position[2] - ohz) - (r.position[2] + rhz),
        Direction::Front => (r.position[2] - rhz) - (o.position[2] + ohz),
    };
    g.max(0.0)
}

/// Free floor to the left and right of `r` (room directions): to the nearest object beside it
/// or the wall.
fn side_gaps(scene: &Scene, r: &Object) -> (f32, f32) {
    (free_toward(scene, r, Direction::Left), free_toward(scene, r, Direction::Right))
}

/// What "at the head of" (or "at") `r` names, in its own frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum HeadAt {
    /// Its front: a desk or dressing table (used from the front), and anything but a table or bed.
    Front,
    /// A table longer front to back: its two ends are its front and back.
    FrontAndBack,
    /// A table longer side to side (its ends are its sides), or beside a bed's head.
    Sides,
}

fn head_at(r: &Object) -> HeadAt {
    let desk_like = matches!(r.category, Category::Desk | Category::DressingTable);
    let table = arrange::is_served_table(r.category) && !desk_like;
    match (table, r.category.is_bed()) {
        (true, _) if r.size[2] > r.size[0] => HeadAt::FrontAndBack,
        (true, _) | (_, true) => HeadAt::Sides,
        _ => HeadAt::Front,
    }
}

/// Free floor beside `r`'s own left and right sides (its local −x and +x): to the nearest
/// object beside it or the wall, in the room direction each side faces.
fn local_side_gaps(scene: &Scene, r: &Object) -> (f32, f32) {
    let toward = |rel: Relation| relation_direction(ops::object_to_room(rel, r.yaw));
    (free_toward(scene, r, toward(Relation::LeftOf)), free_toward(scene, r, toward(Relation::RightOf)))
}

/// The room direction of a horizontal room-frame relation.
fn relation_direction(rel: Relation) -> Direction {
    match rel.loose() {
        Relation::LeftOf => Direction::Left,
        Relation::RightOf => Direction::Right,
        Relation::Behind => Direction::Back,
        _ => Direction::Front,
    }
}

/// Free floor from `r`'s box in room direction `d`: to the wall or the nearest object in the
/// way (one whose box overlaps `r`'s across `d` and starts past `r`'s side, 1 cm slack; lamps
/// hang out of the way).
fn free_toward(scene: &Scene, r: &Object, d: Direction) -> f32 {
    let (hx, hz) = aabb_half(r);
    let across_x = matches!(d, Direction::Left | Direction::Right);
    let beyond = |o: &Object| {
        let (ohx, ohz) = aabb_half(o);
        let overlaps = if across_x { (o.position[2] - r.position[2]).abs() < ohz + hz } else { (o.position[0] - r.position[0]).abs() < ohx + hx };
        let v = d.vector();
        let (gap_x, gap_z) = ((o.position[0] - r.position[0]) * v[0] - ohx - hx, (o.position[2] - r.position[2]) * v[1] - ohz - hz);
        overlaps && if across_x { gap_x } else { gap_z } >= -0.01
    };
    scene
        .objects
        .iter()
        .filter(|o| o.id != r.id && !o.category.is_lamp() && beyond(o))
        .map(|o| axis_gap(r, o, d))
        .fold(wall_gap(scene, r, d), f32::min)
}

/// The yaw (degrees) at which `o` faces the point `p`, or `None` when it is at `p`.
fn yaw_to(o: &Object, p: [f32; 2]) -> Option<f32> {
    let (dx, dz) = (p[0] - o.position[0], p[1] - o.position[2]);
    if dx.abs() < 1e-4 && dz.abs() < 1e-4 {
        return None;
    }
    Some(dx.atan2(dz).to_degrees())
}

/// The yaw at which an object faces room direction `d` (front faces +z at yaw 0).
fn dir_yaw(d: Direction) -> f32 {
    match d {
        Direction::Front => 0.0,
        Direction::Right => 90.0,
        Direction::Back => 180.0,
        Direction::Left => -90.0,
    }
}

/// "add a window", "replace the bed with a door": doors and windows are part of the room
/// (docs/FORMATS.md, "Openings"), not pieces an op adds.
fn opening_not_furniture(text: &str) -> PlanError {
    PlanError::NotUnderstood(format!(
        "“{text}”: doors and windows are part of the room, not furniture; add or change them in the Inspector"
    ))
}

fn allowed(room: crate::scene::RoomType) -> String {
    room.categories().iter().map(|c| c.label()).collect::<Vec<_>>().join(", ")
}

fn not_in_room(noun: &str, room: crate::scene::RoomType) -> PlanError {
    PlanError::Invalid(format!(
        "a {noun} does not belong in a {} (allowed here: {})",
        room.name().replace('_', " "),
        allowed(room)
    ))
}

/// "a small white nightstand" from the noun phrase; "one" becomes the category's name, plurals
/// become singular, "another"/"two" become "a".
fn new_description(np: &Np, category: Category) -> String {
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

fn round(x: f32, places: i32) -> f32 {
    let k = 10f32.powi(places);
    (x * k).round() / k
}

/// At most two decimals, no trailing zeros.
fn fmt(x: f32) -> String {
    let s = format!("{x:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

/// Degrees wrapped into (−180, 180].
#[cfg(test)]
mod tests {
    use super::*;

    fn bedroom() -> Scene {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json");
        crate::scene::load(&path).expect("the demo bedroom")
    }

    fn plan(command: &str) -> Result<Plan, PlanError> {
        RulesPlanner::new().plan(&bedroom(), command)
    }

    #[test]
    fn numerals_past_f32_are_refused_not_defaulted() {
        let big = format!("1{}", "0".repeat(40));
        for (command, quoted) in [
            (format!("move the bed {big} cm left"), format!("“{big} cm”")),
            (format!("rotate the bed {big} degrees"), format!("“{big} degrees”")),
            (format!("scale the bed by {big}"), format!("“{big}”")),
            (format!("make the bed {big} % bigger"), format!("“{big}”")),
            (format!("add {big} nightstands next to the bed"), format!("“{big}”")),
        ] {
            match plan(&command) {
                Err(PlanError::NotUnderstood(m)) => assert_eq!(m, format!("{quoted} is out of range for a room"), "{command}"),
                other => panic!("{command}: {other:?}"),
            }
        }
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
    fn a_plan_over_the_op_limit_is_refused_with_the_editors_words() {
        let command = |n: usize| vec!["rotate the bed 10 degrees"; n].join(" and ");
        let ops = plan(&command(ops::MAX_OPS)).expect("the limit itself is fine").ops;
        assert_eq!(ops.len(), ops::MAX_OPS);
        let e = plan(&command(40)).unwrap_err();
        assert_eq!(e.exit_code(), 1);
        assert_eq!(e.to_string(), "40 ops, more than the limit of 32 per command");
        // The same words as an op file of that length.
        let file = serde_json::to_string(&vec![ops[0].clone(); 40]).unwrap();
        assert_eq!(ops::parse_ops(&file).unwrap_err(), e.to_string());
    }

    /// The bedroom of tests/planner_cli.rs: 4 × 3.6 m, a door in the left wall (wall 3, centre
    /// z = 1.0), a window in the back wall (wall 0, centre x = 0), a bed on the right, a wardrobe
    /// in the back-left corner and a chair.
    fn with_openings() -> Scene {
        crate::scene::io::from_json_str(
            r#"{"format": "editroom-scene", "version": 1,
            "room": {"type": "bedroom", "size": [4.0, 2.6, 3.6], "openings": [
              {"id": "door-1", "kind": "door", "wall": 3, "offset": 0.8, "width": 0.9, "height": 2.05},
              {"id": "window-1", "kind": "window", "wall": 0, "offset": 2.0, "width": 1.2, "height": 1.2, "sill": 0.9}]},
            "objects": [
              {"id": "double_bed-1", "category": "double_bed", "position": [1.0, 0.3, 0.3], "size": [1.6, 0.6, 2.0], "yaw": -90.0},
              {"id": "wardrobe-1", "category": "wardrobe", "position": [-1.3, 1.0, -1.5], "size": [1.0, 2.0, 0.6], "yaw": 0.0},
              {"id": "chair-1", "category": "chair", "position": [-0.5, 0.45, 1.3], "size": [0.5, 0.9, 0.5], "yaw": 0.0}]}"#,
        )
        .expect("the bedroom with openings")
    }

    fn plan_in(s: &Scene, command: &str) -> Result<Plan, PlanError> {
        RulesPlanner::new().plan(s, command)
    }

    fn add(category: Category, relation: Relation, reference: &str) -> EditOp {
        EditOp::Add { frame: Default::default(), category, description: format!("a {}", category.label()), relation, reference: reference.into() }
    }

    fn translate(target: &str, direction: Direction, distance: f32) -> EditOp {
        EditOp::Translate { target: target.into(), direction, distance }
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

    #[test]
    fn moves_and_turns_relative_to_doors_and_windows() {
        let s = with_openings();
        let ops = |c: &str| plan_in(&s, c).unwrap_or_else(|e| panic!("{c}: {e}")).ops;
        // The chair (x −0.5, z 1.3) is away from the door (x −2, z 1.0) to its right.
        assert_eq!(ops("move the chair away from the door"), [translate("chair-1", Direction::Right, 0.5)]);
        assert_eq!(ops("move the wardrobe toward the door"), [translate("wardrobe-1", Direction::Front, 0.5)]);
        // 3 m would reach into the door's zone (z 0.55 to 1.45): the number asked is kept (the
        // editor stops short before the zone and reports the shortfall); with no number, the
        // default step stops before it.
        let p = plan_in(&s, "move the wardrobe 3 m toward the door").unwrap();
        assert_eq!(p.ops, [translate("wardrobe-1", Direction::Front, 3.0)]);
        // Centred under the window, against the back wall (z −1.8 + 0.05 gap + 0.25).
        assert_eq!(
            ops("move the chair under the window"),
            [translate("chair-1", Direction::Back, 2.8), translate("chair-1", Direction::Right, 0.5)]
        );
        // Beside the door: its front side has 0.35 m of wall, too little for the chair, so behind
        // it; back first, as left first would stop halfway in the door's zone.
        assert_eq!(
            ops("move the chair next to the door"),
            [translate("chair-1", Direction::Back, 1.05), translate("chair-1", Direction::Left, 1.24)]
        );
        assert_eq!(ops("move the chair between the door and the bed"), [translate("chair-1", Direction::Back, 0.65)]);
        assert_eq!(
            ops("push the chair against the wall with the window"),
            [translate("chair-1", Direction::Back, 2.85)]
        );
        // Facing the window: the chair's front (sin yaw, cos yaw) turns to the window's centre.
        let o = ops("turn the chair to face the window");
        let [EditOp::Rotate { target, angle }] = o.as_slice() else { panic!("{o:?}") };
        assert_eq!(target, "chair-1");
        let yaw = angle.to_radians();
        let (front, to) = ([yaw.sin(), yaw.cos()], [0.5f32, -1.79 - 1.3]);
        let cos = (front[0] * to[0] + front[1] * to[1]) / to[0].hypot(to[1]);
        assert!(cos > 0.9999, "{angle}° leaves the chair facing {front:?}, not the window");
    }
}
