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

//!
//! The files: `phrases` regroups a clause's items into mentions and arguments, `state` holds
//! the command's state and dispatches each clause by its verb, `translate`, `rotate`, `scale`,
//! `replace` and `add` build the ops of each kind, `space` is the room geometry they share,
//! `defaults` the numbers used when a command gives none and `wording` how numbers and
//! messages are written.

mod add;
mod defaults;
mod phrases;
mod replace;
mod rotate;
mod scale;
mod space;
mod state;
mod translate;
mod wording;

pub use defaults::Defaults;

use super::grounding::Context;
use super::parser;
use super::{Plan, PlanError, Planner, check_ops, order_ops, templates};
use crate::scene::Scene;
use state::State;
use wording::EXAMPLE;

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

/// Scenes and shorthands the tests of every rules file share.
#[cfg(test)]
mod fixtures {
    use super::*;

    fn bedroom() -> Scene {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json");
        crate::scene::load(&path).expect("the demo bedroom")
    }

    pub(super) fn plan(command: &str) -> Result<Plan, PlanError> {
        RulesPlanner::new().plan(&bedroom(), command)
    }

    /// The bedroom of tests/planner_cli.rs: 4 × 3.6 m, a door in the left wall (wall 3, centre
    /// z = 1.0), a window in the back wall (wall 0, centre x = 0), a bed on the right, a wardrobe
    /// in the back-left corner and a chair.
    pub(super) fn with_openings() -> Scene {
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

    pub(super) fn plan_in(s: &Scene, command: &str) -> Result<Plan, PlanError> {
        RulesPlanner::new().plan(s, command)
    }
}

#[cfg(test)]
mod tests {
    use super::fixtures::plan;
    use super::*;
    use crate::ops;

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
}
