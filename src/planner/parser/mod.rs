//! From command text to clauses: tokenising, splitting into clauses ("and", "then", commas),
//! and reading each clause as a verb followed by items (noun phrases, directions, quantities,
//! relation phrases, …). Scene-independent except that the scene's object ids are recognised
//! as words ("move double_bed-1 left").
//!
//! The files: `tokens` splits the text into words, `clauses` finds the clause boundaries and
//! verbs, `items` reads directions, places, relations and the other items of a clause, `np`
//! reads noun phrases, and `words` is the cursor over the words they share.

mod clauses;
mod items;
mod np;
mod tokens;
mod words;

pub use clauses::{Clause, Verb, parse, parse_with_ids};
pub use items::{Item, Prep, WallMode, dir_vec, rel_is_possessive, rel_text};
pub use np::{Np, NpHead};
pub use tokens::{Tokens, tokenize};

/// Commands longer than this are refused (a designer's command is a sentence or two).
pub const MAX_COMMAND_CHARS: usize = 2000;

/// The clauses of `s` read without a scene (the parser's unit tests).
#[cfg(test)]
fn clauses_of(s: &str) -> Vec<Clause> {
    parse(&tokenize(s, &[]))
}
