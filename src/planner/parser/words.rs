//! The cursor the parser reads a command's words with.

use crate::planner::lexicon;

/// A command's words with their glue (`Tokens`) and the scene's ids.
pub(super) struct Parser<'a> {
    pub(super) w: &'a [&'a str],
    pub(super) glue: &'a [bool],
    pub(super) ids: &'a [String],
}

impl<'a> Parser<'a> {
    /// The word at `i`, empty past the end.
    pub(super) fn at(&self, i: usize) -> &'a str {
        self.w.get(i).copied().unwrap_or("")
    }

    pub(super) fn is_wordy(&self, j: usize) -> bool {
        let w = self.at(j);
        !w.is_empty()
            && w.chars().all(|c| c.is_alphabetic())
            && !lexicon::is_phrase_break(w)
            && lexicon::det_at(self.w, j).is_none()
    }

    /// Joins words `a..b`, restoring hyphens between glued words.
    pub(super) fn join_glued(&self, a: usize, b: usize) -> String {
        let mut s = String::new();
        for k in a..b.min(self.w.len()) {
            if k > a {
                s.push(if self.glue.get(k).copied().unwrap_or(false) { '-' } else { ' ' });
            }
            s.push_str(self.w[k]);
        }
        // "kid ' s" style splits: "kid s bed" → "kid's bed".
        s.replace(" s ", "'s ")
    }
}
