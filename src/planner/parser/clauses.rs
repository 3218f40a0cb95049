//! Clause boundaries ("and", "then", commas before a verb) and each clause's verb; the items
//! between are read by `items`.

use super::items::Item;
use super::tokens::Tokens;
use super::words::Parser;
use crate::planner::lexicon::{self, Det, VerbKind};

/// A verb with the word(s) that named it.
#[derive(Debug, Clone, PartialEq)]
pub struct Verb {
    pub kind: VerbKind,
    pub word: String,
}

/// One clause: "rotate it 90 degrees".
#[derive(Debug, Clone, PartialEq)]
pub struct Clause {
    pub verb: Option<Verb>,
    pub items: Vec<Item>,
}

/// Words at a clause start that carry no meaning.
const FILLERS: &[&str] = &[
    "please", "pls", "plz", "kindly", "could", "can", "would", "will", "you", "i", "we", "let", "s", "lets", "now",
    "also", "then", "and", "ok", "so", "just", "maybe", "perhaps", "try", "to", "go", "ahead", "next", "finally",
    "lastly", "first", "firstly", "afterwards", "after", "that", "d", "like", "want", "wanna", "need", "should",
    "must", "hey", "hi", "um", "uh", "well", "actually", "quickly", "gently", "carefully", "a", "an", "the", "me",
    "us", "help", "how", "about", "instead", "plus", "additionally", "moreover", "secondly", "thirdly", "second",
    "third", "do", "shall", "also,", "too", "there",
];

/// Whether `w` is one of the [`FILLERS`].
fn is_filler(w: &str) -> bool {
    FILLERS.contains(&w)
}

/// Words that always end a clause.
fn is_strong_break(words: &[&str], i: usize) -> usize {
    match words.get(i).copied() {
        Some(";" | ".") => 1,
        Some("then" | "afterwards" | "finally" | "lastly" | "subsequently") => 1,
        Some("after") if words.get(i + 1) == Some(&"that") => 2,
        Some("and") if matches!(words.get(i + 1).copied(), Some("then" | "finally" | "afterwards")) => 2,
        _ => 0,
    }
}

/// The parsed command.
pub fn parse(tokens: &Tokens) -> Vec<Clause> {
    parse_with_ids(tokens, &[])
}

/// [`parse`], knowing the scene's ids, so "chair 3" can mean `chair-3` even before a direction
/// ("move dining chair 3 forward").
pub fn parse_with_ids(tokens: &Tokens, ids: &[String]) -> Vec<Clause> {
    let words: Vec<&str> = tokens.words.iter().map(String::as_str).collect();
    Parser { w: &words, glue: &tokens.glue, ids }.run()
}

impl Parser<'_> {
    /// A verb that starts a clause at `i`, skipping fillers ("and please also move …"): returns
    /// (position of the verb, kind, length).
    pub(super) fn clause_verb(&self, i: usize) -> Option<(usize, VerbKind, usize)> {
        let mut j = i;
        let mut skipped = 0;
        while j < self.w.len() && skipped < 8 {
            if let Some((k, n)) = self.verb_here(j) {
                return Some((j, k, n));
            }
            if !is_filler(self.at(j)) && self.at(j) != "," {
                return None;
            }
            j += 1;
            skipped += 1;
        }
        None
    }

    /// The verb at `j`, unless the word is part of a noun ("double bed", "console table").
    pub(super) fn verb_here(&self, j: usize) -> Option<(VerbKind, usize)> {
        let (kind, n) = lexicon::verb_at(self.w, j)?;
        if n == 1 && lexicon::noun_at(self.w, j).is_some_and(|(_, len, _)| len > 1) {
            return None;
        }
        // "want/need/like a lamp" as add is handled by the fillers and an indefinite phrase.
        Some((kind, n))
    }

    /// "I want a lamp", "we need another chair": an add without an add verb.
    fn wish_add(&self, i: usize) -> Option<usize> {
        let mut j = i;
        let mut seen_wish = false;
        while j < self.w.len() && j < i + 6 {
            let w = self.at(j);
            if matches!(w, "want" | "need" | "like" | "wanna" | "needs") {
                seen_wish = true;
            } else if seen_wish && matches!(lexicon::det_at(self.w, j), Some((Det::Indefinite | Det::Another, _))) {
                return Some(j);
            } else if !is_filler(w) {
                return None;
            }
            j += 1;
        }
        None
    }

    /// The clauses of the command, in order.
    fn run(&self) -> Vec<Clause> {
        let mut clauses = Vec::new();
        let n = self.w.len();
        let mut i = 0;
        let mut clause = Clause { verb: None, items: Vec::new() };
        while i < n {
            // Clause boundaries.
            let strong = is_strong_break(self.w, i);
            if strong > 0 {
                finish(&mut clauses, &mut clause);
                i += strong;
                continue;
            }
            if clause.verb.is_none() && clause.items.is_empty() {
                if let Some((at, kind, len)) = self.clause_verb(i) {
                    let word = self.w[at..at + len].join(" ");
                    clause.verb = Some(Verb { kind, word });
                    i = at + len;
                    continue;
                }
                if let Some(at) = self.wish_add(i) {
                    clause.verb = Some(Verb { kind: VerbKind::Add, word: "add".into() });
                    i = at;
                    continue;
                }
                if is_filler(self.at(i)) && !matches!(self.at(i), "a" | "an" | "the" | "that" | "to" | "instead") {
                    i += 1;
                    continue;
                }
            }
            let w = self.at(i);
            if w == "," || w == "and" || w == "or" || w == "but" {
                if let Some((at, kind, len)) = self.clause_verb(i + 1) {
                    finish(&mut clauses, &mut clause);
                    let word = self.w[at..at + len].join(" ");
                    clause.verb = Some(Verb { kind, word });
                    i = at + len;
                    continue;
                }
                if let Some(at) = self.wish_add(i + 1) {
                    finish(&mut clauses, &mut clause);
                    clause.verb = Some(Verb { kind: VerbKind::Add, word: "add".into() });
                    i = at;
                    continue;
                }
                clause.items.push(Item::And);
                i += 1;
                continue;
            }
            let replace = matches!(clause.verb.as_ref().map(|v| v.kind), Some(VerbKind::Replace));
            let (item, len) = self.item_at(i, replace);
            if let Some(item) = item {
                clause.items.push(item);
            }
            i += len.max(1);
        }
        finish(&mut clauses, &mut clause);
        clauses
    }
}

/// Keeps a clause that has a verb or a meaningful item, and starts the next one.
fn finish(clauses: &mut Vec<Clause>, clause: &mut Clause) {
    let c = std::mem::replace(clause, Clause { verb: None, items: Vec::new() });
    let meaningful = c.items.iter().any(|it| !matches!(it, Item::And | Item::Unknown(_)));
    if c.verb.is_some() || meaningful {
        clauses.push(c);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::parser::clauses_of as clauses;

    #[test]
    fn splits_clauses_at_verbs_not_at_noun_lists() {
        let c = clauses("move the bed left and rotate it 90 degrees, then remove the chair and the stool");
        assert_eq!(c.len(), 3);
        assert_eq!(c[0].verb.as_ref().unwrap().kind, VerbKind::Move);
        assert_eq!(c[1].verb.as_ref().unwrap().kind, VerbKind::Rotate);
        assert_eq!(c[2].verb.as_ref().unwrap().kind, VerbKind::Remove);
        let nps = c[2].items.iter().filter(|i| matches!(i, Item::Np(_))).count();
        assert_eq!(nps, 2);
        let c = clauses("move the bed left and then 30 cm forward");
        assert_eq!(c.len(), 2);
        assert!(c[1].verb.is_none());
    }
}
