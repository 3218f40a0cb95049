//! A clause's items regrouped into phrases: noun phrases with the relation and position words
//! that describe them, relation phrases with their reference, "between A and B", and the groups
//! "targets + arguments" that one verb acts on.

use crate::planner::lexicon::{Degree, RelKind};
use crate::planner::parser::{self, Item, Np, NpHead, Prep, WallMode};
use crate::ops::Direction;

#[derive(Debug, Clone)]
pub(super) struct Phrase {
    pub(super) np: Np,
    pub(super) posts: Vec<Post>,
}

#[derive(Debug, Clone)]
pub(super) enum Post {
    Rel { kind: RelKind, text: String, reference: RefTo },
    Pos([f32; 2]),
}

#[derive(Debug, Clone)]
pub(super) enum RefTo {
    Phrase(Box<Phrase>),
    /// "on its left": the previous mention.
    Previous,
    Missing,
}

#[derive(Debug, Clone)]
pub(super) enum AimTo {
    Phrase(Box<Phrase>),
    Wall(Option<Direction>),
    /// "the wall with the window": the wall that mention is on.
    WallOf(Box<Phrase>),
    Dir(Direction),
    Center,
    Missing,
}

#[derive(Debug, Clone)]
pub(super) enum Elem {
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

/// The mention at `j` with the relation and position phrases that describe it, and the items
/// it spans.
fn ref_phrase(items: &[Item], j: usize) -> Option<(Phrase, usize)> {
    ref_phrase_at(items, j, 1)
}

/// [`ref_phrase`] at nesting `depth`.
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

/// A clause's items as elements: mentions with the relation phrases that describe them, and
/// relation, aim, "between" and "wall with" phrases with their references.
pub(super) fn build_elems(items: &[Item]) -> Vec<Elem> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < items.len() {
        let (elem, used) = match &items[i] {
            Item::Np(np) => (Elem::Np(Phrase { np: np.clone(), posts: Vec::new() }), 1),
            Item::Rel { kind: RelKind::Between, closely, text } if !parser::rel_is_possessive(text) => {
                between_elem(items, i, *closely, text)
            }
            Item::Wall { side: None, mode } if wall_of_at(items, i).is_some() => {
                let (of, used) = wall_of_at(items, i).expect("checked above");
                (Elem::WallOf { mode: *mode, of: Box::new(of) }, used)
            }
            Item::Rel { kind, closely, text } => rel_elem(items, i, *kind, *closely, text),
            Item::Pos(v, _) => (Elem::Pos(*v), 1),
            Item::Toward { away } | Item::Face { away } => {
                let face = matches!(items[i], Item::Face { .. });
                let (to, used) = aim_to(items, i + 1);
                (Elem::Aim { face, away: *away, to }, 1 + used)
            }
            Item::Prep(p) => match ref_phrase(items, i + 1) {
                Some((ph, used)) => (Elem::PrepNp(*p, ph), 1 + used),
                None => (Elem::Item(Item::Prep(*p)), 1),
            },
            other => (Elem::Item(other.clone()), 1),
        };
        out.push(elem);
        i += used;
    }
    out
}

/// "wall with the window" at `i` (a wall with no side, "with", a mention): the mention and the
/// items it spans from `i`.
fn wall_of_at(items: &[Item], i: usize) -> Option<(Phrase, usize)> {
    if !matches!(items.get(i), Some(Item::Wall { side: None, .. })) || !matches!(items.get(i + 1), Some(Item::Prep(Prep::With))) {
        return None;
    }
    ref_phrase(items, i + 2).map(|(of, used)| (of, 2 + used))
}

/// "between A and B" at `i`; with no first mention it is a relation missing its reference.
fn between_elem(items: &[Item], i: usize, closely: bool, text: &str) -> (Elem, usize) {
    let Some((a, used)) = ref_phrase(items, i + 1) else {
        return (Elem::Rel { kind: RelKind::Between, closely: false, text: text.to_string(), reference: RefTo::Missing }, 1);
    };
    let mut k = i + 1 + used;
    let b = match (items.get(k), ref_phrase(items, k + 1)) {
        (Some(Item::And), Some((b, used_b))) => {
            k += 1 + used_b;
            Some(Box::new(b))
        }
        _ => None,
    };
    (Elem::Between { text: text.to_string(), closely, a: Box::new(a), b }, k - i)
}

/// A relation phrase at `i` with its reference: the previous mention after a possessive ("on
/// its left"), else the mention that follows, if any.
fn rel_elem(items: &[Item], i: usize, kind: RelKind, closely: bool, text: &str) -> (Elem, usize) {
    if parser::rel_is_possessive(text) {
        return (Elem::Rel { kind, closely, text: parser::rel_text(text).to_string(), reference: RefTo::Previous }, 1);
    }
    match ref_phrase(items, i + 1) {
        Some((p, used)) => (Elem::Rel { kind, closely, text: text.to_string(), reference: RefTo::Phrase(Box::new(p)) }, 1 + used),
        None => (Elem::Rel { kind, closely, text: text.to_string(), reference: RefTo::Missing }, 1),
    }
}

/// What "toward"/"away from"/"to face" at `j - 1` aims at, and how many items from `j` say it.
fn aim_to(items: &[Item], j: usize) -> (AimTo, usize) {
    match items.get(j) {
        Some(Item::Np(np)) if matches!(np.head, NpHead::Room) => (AimTo::Center, 1),
        Some(Item::Np(_)) => match ref_phrase(items, j) {
            Some((p, used)) => (AimTo::Phrase(Box::new(p)), used),
            None => (AimTo::Missing, 0),
        },
        Some(Item::Wall { side: None, .. }) if wall_of_at(items, j).is_some() => {
            let (of, used) = wall_of_at(items, j).expect("checked above");
            (AimTo::WallOf(Box::new(of)), used)
        }
        Some(Item::Wall { side, .. }) => (AimTo::Wall(*side), 1),
        Some(Item::Dir(d)) => (AimTo::Dir(*d), 1),
        Some(Item::Pos(v, _)) if *v == [0.0, 0.0] => (AimTo::Center, 1),
        Some(Item::Center) => (AimTo::Center, 1),
        _ => (AimTo::Missing, 0),
    }
}

/// A clause's targets with the arguments that follow them.
#[derive(Debug, Clone, Default)]
pub(super) struct Group {
    pub(super) targets: Vec<Phrase>,
    pub(super) args: Vec<Elem>,
}

fn is_op_arg(e: &Elem) -> bool {
    !matches!(e, Elem::Item(Item::And | Item::Unknown(_)))
}

/// Splits elements into groups "targets + arguments". Relation and position words right after a
/// target describe it when `attach` says so (otherwise they are arguments: a move's
/// destination).
pub(super) fn group(elems: Vec<Elem>, attach: impl Fn(&Elem) -> bool) -> Vec<Group> {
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

/// The degree word of a clause ("slightly", "a lot"), which picks the default step, angle or factor.
pub(super) fn degree(args: &[Elem]) -> Option<Degree> {
    args.iter().find_map(|e| if let Elem::Item(Item::Degree(d)) = e { Some(*d) } else { None })
}
