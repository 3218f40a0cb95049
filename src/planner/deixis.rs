//! "it", "this", "that one", "the selected chair": words that point at what the designer has
//! selected in the app. They are replaced by the selection's id before planning, so the
//! planners never guess what "this" is.

use super::PlanError;

/// Pointing phrases, longest first (matched on word boundaries, case-insensitive). "the
/// selected …" takes the next word with it ("the selected chair").
const PHRASES: &[&str] = &["the selected one", "the selection", "this one", "that one", "the selected"];
/// Pronouns that point at the selection when they follow the command's first verb ("move it
/// …", "rotate this …"); elsewhere "it" is left to the planner (an earlier object of the same
/// command).
const PRONOUNS: &[&str] = &["it", "this", "that"];

fn words(s: &str) -> Vec<&str> {
    s.split_whitespace().collect()
}

fn is(w: &str, p: &str) -> bool {
    w.trim_matches(|c: char| !c.is_alphanumeric()).eq_ignore_ascii_case(p)
}

/// `command` with its pointing words replaced by `selected`; the command unchanged when it has
/// none. With pointing words and nothing selected, an error that says so.
pub fn with_selection(command: &str, selected: Option<&str>) -> Result<String, PlanError> {
    let w = words(command);
    let mut out: Vec<String> = Vec::with_capacity(w.len());
    let mut pointed = false;
    let mut i = 0;
    while i < w.len() {
        let phrase = PHRASES.iter().find(|p| {
            let pw = words(p);
            i + pw.len() <= w.len() && pw.iter().enumerate().all(|(k, x)| is(w[i + k], x))
        });
        if let Some(p) = phrase {
            let mut n = words(p).len();
            // "the selected chair": the noun goes too.
            if *p == "the selected" && i + n < w.len() {
                n += 1;
            }
            out.push(format!("@sel{}", trailing_punct(w[i + n - 1])));
            pointed = true;
            i += n;
            continue;
        }
        if i == 1 && PRONOUNS.iter().any(|p| is(w[i], p)) {
            out.push(format!("@sel{}", trailing_punct(w[i])));
            pointed = true;
            i += 1;
            continue;
        }
        out.push(w[i].to_string());
        i += 1;
    }
    if !pointed {
        return Ok(command.to_string());
    }
    let id = selected.ok_or_else(|| PlanError::NotUnderstood("nothing is selected: click an object first, or name it (e.g. “the bed”)".into()))?;
    Ok(out.join(" ").replace("@sel", id))
}

/// The punctuation a word ends with ("it," → ",").
fn trailing_punct(w: &str) -> &str {
    &w[w.trim_end_matches(|c: char| !c.is_alphanumeric()).len()..]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pointing_words_become_the_selection() {
        let sel = Some("nightstand-2");
        assert_eq!(with_selection("move it 30 cm left", sel).unwrap(), "move nightstand-2 30 cm left");
        assert_eq!(with_selection("rotate this 90 degrees", sel).unwrap(), "rotate nightstand-2 90 degrees");
        assert_eq!(with_selection("remove that one", sel).unwrap(), "remove nightstand-2");
        assert_eq!(with_selection("make the selected nightstand bigger", sel).unwrap(), "make nightstand-2 bigger");
        assert_eq!(with_selection("Delete the selection.", sel).unwrap(), "Delete nightstand-2.");
        // "it" after another object is that object's: left to the planner.
        assert_eq!(with_selection("move the bed left and rotate it", sel).unwrap(), "move the bed left and rotate it");
        assert_eq!(with_selection("move the bed 20 cm left", None).unwrap(), "move the bed 20 cm left");
    }

    #[test]
    fn pointing_with_nothing_selected_says_so() {
        let e = with_selection("move it 30 cm left", None).unwrap_err();
        assert!(e.to_string().contains("nothing is selected"), "{e}");
    }
}
