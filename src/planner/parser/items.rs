//! The items of a clause other than noun phrases: directions and places ("to the left", "on
//! the right", "against the back wall", "to the middle of the room"), relation phrases, aims
//! ("toward", "to face"), quantities, senses, comparatives, degrees and prepositions.

use super::np::{Np, NpHead};
use super::words::Parser;
use crate::planner::lexicon::{self, Degree, RelKind};
use crate::planner::numbers::{self, Quantity};
use crate::ops::Direction;

/// Prepositions the replace op reads ("replace X with Y", "swap X for Y", "turn X into Y").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Prep {
    With,
    For,
    Into,
    By,
    To,
    InsteadOf,
    InPlaceOf,
    As,
}

/// How a wall is named in a move: "against"/"to" the wall (all the way) or "toward" it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WallMode {
    Against,
    Toward,
}

/// One meaningful piece of a clause, in the order typed.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    Np(Np),
    Rel {
        kind: RelKind,
        closely: bool,
        text: String,
    },
    /// "left", "to the left", "forward", "toward the back".
    Dir(Direction),
    /// "on the left", "at the back", "in the middle" (`[0, 0]`).
    Pos([f32; 2], String),
    Wall {
        side: Option<Direction>,
        mode: WallMode,
    },
    /// "to the middle of the room".
    Center,
    Vertical(String),
    Qty(Quantity),
    /// +1 counter-clockwise, −1 clockwise.
    Sense(i8),
    Around,
    /// "toward the desk", "closer to", "away from".
    Toward {
        away: bool,
    },
    /// "to face", "so it faces", "face away from".
    Face {
        away: bool,
    },
    /// bigger (+1) / smaller (−1), and which measure ("wider" → width).
    Comp {
        sign: i8,
        axis: lexicon::SizeAxis,
    },
    /// "as big" / "as small" in "twice as big", "half as big": the size word's sign.
    AsBig(i8),
    Degree(Degree),
    Prep(Prep),
    And,
    Unknown(String),
}

impl Parser<'_> {
    /// The item at `i` and how many words it spans (an `None` item for words that only carry
    /// grammar, like "of" or "degrees" already consumed).
    pub(super) fn item_at(&self, i: usize, replace_clause: bool) -> (Option<Item>, usize) {
        let w = self.at(i);
        if lexicon::vertical_word(w) && !(w == "up" && self.at(i + 1) == "against") {
            return (Some(Item::Vertical(w.to_string())), 1);
        }
        if w == "so"
            && let Some((item, n)) = self.toward_at(i)
        {
            return (Some(item), n);
        }
        if let Some(r) = lexicon::relation_at(self.w, i) {
            let text = self.w[i..(i + r.len).min(self.w.len())].join(" ");
            // "next to the wall", "in front of the window": relation words before a wall phrase.
            if let Some((wall, n)) = self.wall_at(i + r.len)
                && matches!(r.kind, RelKind::Side | RelKind::Nearest)
            {
                let _ = wall;
                return (Some(Item::Wall { side: wall, mode: WallMode::Against }), r.len + n);
            }
            if r.pronoun {
                // "on its left": the reference is the pronoun; emit it as the next phrase by
                // returning the relation now and letting the pronoun be implied.
                return (Some(Item::Rel { kind: r.kind, closely: r.closely, text: format!("{text}\u{1}") }), r.len);
            }
            return (Some(Item::Rel { kind: r.kind, closely: r.closely, text }), r.len);
        }
        if let Some((np, n)) = self.np_at(i, replace_clause) {
            return match np.head {
                NpHead::Wall(side) => (Some(Item::Wall { side, mode: WallMode::Against }), n),
                _ => (Some(Item::Np(np)), n),
            };
        }
        if let Some((item, n)) = self.place_at(i) {
            return (Some(item), n);
        }
        if let Some((item, n)) = self.toward_at(i) {
            return (Some(item), n);
        }
        if let Some((q, n)) = numbers::quantity_at(self.w, i) {
            return (Some(Item::Qty(q)), n);
        }
        if let Some((s, n)) = lexicon::sense_at(self.w, i) {
            return (Some(Item::Sense(s)), n);
        }
        if matches!(w, "around" | "round" | "about") && !matches!(self.at(i + 1), "the" | "a") {
            return (Some(Item::Around), 1);
        }
        if w == "as" && lexicon::size_word(self.at(i + 1)).is_some() {
            // "twice as big (as it is)".
            let mut n = 2;
            if self.at(i + 2) == "as" {
                n += 1;
                while n < 6 && matches!(self.at(i + n), "it" | "is" | "was" | "now" | "before" | "currently" | "s") {
                    n += 1;
                }
            }
            let sign = lexicon::size_word(self.at(i + 1)).map_or(1, |s| s.1);
            return (Some(Item::AsBig(sign)), n);
        }
        if let Some(sign) = lexicon::comparative(w) {
            let axis = lexicon::size_word(w).map_or(lexicon::SizeAxis::Volume, |s| s.0);
            return (Some(Item::Comp { sign, axis }), 1);
        }
        if let Some((d, n)) = lexicon::degree_at(self.w, i) {
            return (Some(Item::Degree(d)), n);
        }
        let prep = match w {
            "with" => Some((Prep::With, 1)),
            "for" => Some((Prep::For, 1)),
            "into" => Some((Prep::Into, 1)),
            "by" => Some((Prep::By, 1)),
            "to" => Some((Prep::To, 1)),
            "as" => Some((Prep::As, 1)),
            "instead" if self.at(i + 1) == "of" => Some((Prep::InsteadOf, 2)),
            "in" if self.at(i + 1) == "place" && self.at(i + 2) == "of" => Some((Prep::InPlaceOf, 3)),
            "in" if self.at(i + 1) == "its" && self.at(i + 2) == "place" => Some((Prep::InPlaceOf, 3)),
            _ => None,
        };
        if let Some((p, n)) = prep {
            return (Some(Item::Prep(p)), n);
        }
        if let Some((name, n)) = lexicon::non_furniture_at(self.w, i) {
            return (Some(Item::Unknown(name.to_string())), n);
        }
        (Some(Item::Unknown(w.to_string())), 1)
    }

    /// "the left wall", "the wall" at `i` (with optional "the"): the side and the length.
    fn wall_at(&self, i: usize) -> Option<(Option<Direction>, usize)> {
        let mut j = i;
        if matches!(self.at(j), "the" | "a" | "that") {
            j += 1;
        }
        let mut side = None;
        if let Some(d) = lexicon::direction_word(self.at(j)) {
            side = Some(d);
            j += 1;
            if self.at(j) == "hand" || self.at(j) == "side" {
                j += 1;
            }
        }
        if matches!(self.at(j), "wall" | "walls") { Some((side, j + 1 - i)) } else { None }
    }

    /// Direction and location phrases: "left", "to the left", "toward the back", "on the right",
    /// "to the left wall", "against the wall", "to the middle of the room".
    pub(super) fn place_at(&self, i: usize) -> Option<(Item, usize)> {
        let mut j = i;
        let prep = self.at(j);
        let has_prep = matches!(
            prep,
            "to" | "toward" | "into" | "in" | "on" | "at" | "against" | "up" | "over" | "along" | "near" | "onto"
        );
        if has_prep {
            j += 1;
            if prep == "up" {
                if self.at(j) != "against" {
                    return None;
                }
                j += 1;
            }
        }
        let positional = matches!(prep, "in" | "on" | "at");
        if let Some((side, n)) = self.wall_at(j) {
            let mode = if matches!(prep, "toward" | "near") { WallMode::Toward } else { WallMode::Against };
            return Some((Item::Wall { side, mode }, j - i + n));
        }
        if prep == "against" {
            return None;
        }
        if self.at(j) == "the" {
            j += 1;
        }
        if matches!(self.at(j), "middle" | "center" | "centre") && (has_prep || j > i) {
            j += 1;
            if self.at(j) == "of" && self.at(j + 1) == "the" && self.at(j + 2) == "room" {
                j += 3;
            } else if self.at(j) == "of" {
                return None;
            }
            if positional {
                return Some((Item::Pos([0.0, 0.0], self.w[i..j].join(" ")), j - i));
            }
            return Some((Item::Center, j - i));
        }
        let d = lexicon::direction_word(self.at(j))?;
        if !has_prep && j > i {
            // "the left" alone.
            return None;
        }
        j += 1;
        while matches!(self.at(j), "hand" | "side" | "end" | "part" | "corner") {
            j += 1;
        }
        if self.at(j) == "of" {
            if self.at(j + 1) == "the" && self.at(j + 2) == "room" {
                j += 3;
            } else {
                return None;
            }
        }
        if positional && !(prep == "in" && d == Direction::Front) {
            return Some((Item::Pos(dir_vec(d), self.w[i..j].join(" ")), j - i));
        }
        if prep == "in" && d == Direction::Front {
            return Some((Item::Pos(dir_vec(d), self.w[i..j].join(" ")), j - i));
        }
        Some((Item::Dir(d), j - i))
    }

    /// "toward", "closer to", "away from", "face", "to face".
    fn toward_at(&self, i: usize) -> Option<(Item, usize)> {
        let w = self.at(i);
        let next = self.at(i + 1);
        Some(match w {
            "toward" => (Item::Toward { away: false }, 1),
            "closer" | "nearer" => (Item::Toward { away: false }, if matches!(next, "to" | "toward") { 2 } else { 1 }),
            "in" if next == "the" && self.at(i + 2) == "direction" && self.at(i + 3) == "of" => {
                (Item::Toward { away: false }, 4)
            }
            "away" => (Item::Toward { away: true }, if next == "from" { 2 } else { 1 }),
            "further" | "farther" if next == "from" || next == "away" => {
                let n = if self.at(i + 2) == "from" { 3 } else { 2 };
                (Item::Toward { away: true }, n)
            }
            "face" | "faces" | "facing" | "look" | "looks" | "point" | "points" => {
                let mut n = 1;
                let mut away = false;
                if self.at(i + n) == "away" {
                    away = true;
                    n += 1;
                    if self.at(i + n) == "from" {
                        n += 1;
                    }
                } else if matches!(self.at(i + n), "at" | "toward" | "to") {
                    n += 1;
                }
                (Item::Face { away }, n)
            }
            "to" if matches!(next, "face" | "look" | "point") => {
                let (item, n) = self.toward_at(i + 1)?;
                (item, n + 1)
            }
            // "so it faces", "so that it faces", "so that they are facing", "so it's facing".
            "so" => {
                let mut n = 1 + usize::from(next == "that");
                if !matches!(self.at(i + n), "it" | "they") {
                    return None;
                }
                n += 1;
                n += usize::from(matches!(self.at(i + n), "is" | "are" | "s"));
                match self.toward_at(i + n)? {
                    (item @ Item::Face { .. }, m) => (item, n + m),
                    _ => return None,
                }
            }
            _ => return None,
        })
    }

}

/// The `[x, z]` unit vector of a direction.
pub fn dir_vec(d: Direction) -> [f32; 2] {
    d.vector()
}

/// True when the relation text came from a possessive ("on its left"): its reference is the
/// previous mention.
pub fn rel_is_possessive(text: &str) -> bool {
    text.ends_with('\u{1}')
}

/// The relation text without the possessive marker.
pub fn rel_text(text: &str) -> &str {
    text.trim_end_matches('\u{1}')
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::parser::clauses_of as clauses;

    #[test]
    fn directions_and_places() {
        let c = clauses("move the bed to the left");
        assert_eq!(c[0].items[1], Item::Dir(Direction::Left));
        let c = clauses("remove the nightstand on the left");
        assert!(matches!(c[0].items[1], Item::Pos(v, _) if v == [-1.0, 0.0]));
        let c = clauses("push the bed against the back wall");
        assert_eq!(c[0].items[1], Item::Wall { side: Some(Direction::Back), mode: WallMode::Against });
        let c = clauses("move the left nightstand back");
        let Item::Np(np) = &c[0].items[0] else { panic!() };
        assert_eq!(np.modifiers, ["left"]);
        assert_eq!(c[0].items[1], Item::Dir(Direction::Back));
    }
}
