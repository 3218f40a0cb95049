//! The command planner (docs/ARCHITECTURE.md, "The edit pipeline"; docs/FORMATS.md, "The op JSON"):
//! turns what a designer types into grounded atomic ops.
//!
//! Two implementations behind one trait: [`RulesPlanner`], the offline default (a lexicon, a
//! clause parser and a grounding step over the scene), and [`LlmPlanner`], which asks an
//! OpenAI-compatible chat-completions server, validates every answer against the scene, retries
//! with the error, and falls back to the rules planner when the server is unreachable or keeps
//! answering badly. Both only ever return ops that validate against the scene they were given.

pub mod cli;
pub mod deixis;
pub mod grounding;
pub mod guard;
pub mod lexicon;
pub mod llm;
pub mod numbers;
pub mod openings;
pub mod parser;
pub mod rules;
pub mod templates;

pub use llm::{LlmPlanner, LlmSettings};
pub use rules::RulesPlanner;

use crate::ops::{self, EditOp, OpError, Placement};
use crate::scene::graph::Relation;
use crate::scene::{Object, Scene};

/// The planner's answer: the ops to run in order, and notes for the designer (defaults used,
/// assumptions made, the LLM falling back to the rules planner).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plan {
    pub ops: Vec<EditOp>,
    pub notes: Vec<String>,
}

/// Why a command could not be planned. Every message says what to type instead.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// A mention fits several objects; `candidates` are their ids.
    #[error("“{mention}” could mean {}. {hint}", list_ids(candidates))]
    Ambiguous { mention: String, candidates: Vec<String>, hint: String },
    /// A mention fits no object; `candidates` are the ids it might have meant (possibly all).
    #[error("nothing in the room matches “{mention}”{}", candidates_suffix(candidates))]
    NotFound { mention: String, candidates: Vec<String> },
    /// A word that is no object but close to a furniture noun ("wardobe"): `candidates` are
    /// the room's objects of the noun it suggests, for the designer to pick (a chat chip).
    #[error("nothing in the room is called “{word}”: did you mean the {suggestion}?{}", suggestion_ids(candidates))]
    Misspelt { word: String, suggestion: String, candidates: Vec<String> },
    /// The command could not be read as edits.
    #[error("{0}")]
    NotUnderstood(String),
    /// The command was understood but its ops do not fit the scene (category not allowed in
    /// this room type, room full, numbers out of range).
    #[error("{0}")]
    Invalid(String),
    /// The planner could not be set up (unknown planner name, LLM settings missing).
    #[error("{0}")]
    Config(String),
    /// An LLM plan destroys more than the command asks for (`guard`): it waits for the
    /// designer's yes (`--yes` on the command line, a button in the app).
    #[error("the LLM's plan {reason}; not applied without confirmation ({}; add --yes to apply it)", serde_json::to_string(ops).unwrap_or_default())]
    Unconfirmed { ops: Vec<EditOp>, reason: String },
}

fn list_ids(ids: &[String]) -> String {
    match ids.len() {
        0 => "several objects".into(),
        1 => ids[0].clone(),
        n => format!("{} or {}", ids[..n - 1].join(", "), ids[n - 1]),
    }
}

fn suggestion_ids(ids: &[String]) -> String {
    if ids.is_empty() { String::new() } else { format!(" ({})", list_ids(ids)) }
}

fn candidates_suffix(ids: &[String]) -> String {
    if ids.is_empty() { String::from(" (the room is empty)") } else { format!("; the room has {}", ids.join(", ")) }
}

impl PlanError {
    /// A short machine-readable kind: "ambiguous", "not_found", "not_understood", "invalid",
    /// "config".
    pub fn kind(&self) -> &'static str {
        match self {
            PlanError::Ambiguous { .. } => "ambiguous",
            PlanError::NotFound { .. } => "not_found",
            PlanError::Misspelt { .. } => "misspelt",
            PlanError::NotUnderstood(_) => "not_understood",
            PlanError::Invalid(_) => "invalid",
            PlanError::Config(_) => "config",
            PlanError::Unconfirmed { .. } => "unconfirmed",
        }
    }

    /// The CLI's exit status: 2 for an ambiguous or misspelt mention or a plan that waits for
    /// a yes (the designer has a choice to make), 1 for every other failure.
    pub fn exit_code(&self) -> i32 {
        match self {
            PlanError::Ambiguous { .. } | PlanError::Misspelt { .. } | PlanError::Unconfirmed { .. } => 2,
            _ => 1,
        }
    }

    /// With the designer's yes: the ops of a plan that waited for it.
    pub fn confirmed(self, yes: bool) -> Result<Vec<EditOp>, PlanError> {
        match self {
            PlanError::Unconfirmed { ops, .. } if yes => Ok(ops),
            e => Err(e),
        }
    }
}

/// Turns a command into ops for one scene.
pub trait Planner: Send + Sync {
    /// A short name for logs and the UI ("rules", "llm").
    fn name(&self) -> &'static str;
    fn plan(&self, scene: &Scene, command: &str) -> Result<Plan, PlanError>;
}

/// The planner named `kind` ("rules" or "llm"). For "llm", `settings` wins over the
/// environment (`EDITROOM_LLM_URL`, `EDITROOM_LLM_MODEL`, `EDITROOM_LLM_KEY` or
/// `OPENAI_API_KEY`); with neither it is a [`PlanError::Config`] error.
pub fn from_name(kind: &str, settings: Option<LlmSettings>) -> Result<Box<dyn Planner>, PlanError> {
    match kind.trim().to_ascii_lowercase().as_str() {
        "rules" | "rule" | "offline" | "default" => Ok(Box::new(RulesPlanner::new())),
        "llm" | "openai" | "chat" => {
            let settings = match settings {
                Some(s) => s,
                None => LlmSettings::from_env().ok_or_else(|| {
                    PlanError::Config(
                        "the LLM planner needs a server: set EDITROOM_LLM_URL (e.g. http://127.0.0.1:8080) \
                         and optionally EDITROOM_LLM_MODEL and EDITROOM_LLM_KEY, or use --planner rules"
                            .into(),
                    )
                })?,
            };
            Ok(Box::new(LlmPlanner::new(settings)?))
        }
        other => Err(PlanError::Config(format!("unknown planner \"{other}\" (expected rules or llm)"))),
    }
}

/// Refuses a plan of `n` ops when it is over [`ops::MAX_OPS`], in the words
/// [`ops::parse_ops`] and the editor use for a list that long (docs/FORMATS.md, "The op JSON").
pub fn check_op_count(n: usize) -> Result<(), PlanError> {
    if n > ops::MAX_OPS {
        return Err(PlanError::Invalid(format!("{n} ops, more than the limit of {} per command", ops::MAX_OPS)));
    }
    Ok(())
}

/// Checks `ops` in order against `scene`, each against the scene the previous ones produce (as
/// the editor runs them). New and replacing objects get a rough stand-in box next to their
/// reference, which is enough for later ops to refer to them by id.
pub fn check_ops(scene: &Scene, ops: &[EditOp]) -> Result<Scene, (usize, OpError)> {
    ops::apply_all(scene, ops, |s, op| Some(approx_placement(s, op)))
}

/// A plausible box for the object an add or replace op creates.
pub fn approx_placement(scene: &Scene, op: &EditOp) -> Placement {
    match op {
        EditOp::Replace { target, category, .. } => match scene.get(target) {
            Some(o) if o.category == *category => Placement::of(o),
            Some(o) => {
                let size = lexicon::typical_size(*category);
                let mut p = Placement::of(o);
                p.position[1] = if category.is_lamp() { scene.room.height() - size[1] / 2.0 } else { size[1] / 2.0 };
                p.size = size;
                p.asset = None;
                p
            }
            None => Placement { position: [0.0, 0.5, 0.0], size: [1.0; 3], yaw: 0.0, asset: None },
        },
        EditOp::Add { category, reference, .. } => {
            let size = lexicon::typical_size(*category);
            let mut position = [0.0, size[1] / 2.0, 0.0];
            // The reference may be a door or window: its stand-in box on the wall.
            if let Some(r) = scene.reference(reference) {
                let r = &r;
                let (hx, hz) = aabb_half(r);
                let relation = &op.room_relation(r.yaw).unwrap_or(Relation::Above);
                let v = relation_vector(*relation);
                position[0] = r.position[0] + v[0] * (hx + size[0] / 2.0 + 0.05);
                position[2] = r.position[2] + v[1] * (hz + size[2] / 2.0 + 0.05);
                if *relation == Relation::Above {
                    position[1] =
                        if category.is_lamp() { scene.room.height() - size[1] / 2.0 } else { r.top() + size[1] / 2.0 };
                }
            }
            if category.is_lamp() {
                position[1] = scene.room.height() - size[1] / 2.0;
            }
            Placement { position, size, yaw: 0.0, asset: None }
        }
        _ => Placement { position: [0.0, 0.5, 0.0], size: [1.0; 3], yaw: 0.0, asset: None },
    }
}

/// The room-frame `[x, z]` direction of a horizontal relation (zero for above/below).
pub fn relation_vector(r: Relation) -> [f32; 2] {
    match r.loose() {
        Relation::LeftOf => [-1.0, 0.0],
        Relation::RightOf => [1.0, 0.0],
        Relation::InFrontOf => [0.0, 1.0],
        Relation::Behind => [0.0, -1.0],
        _ => [0.0, 0.0],
    }
}

/// Half extents `(x, z)` of an object's footprint bounding box in the room frame.
pub fn aabb_half(o: &Object) -> (f32, f32) {
    let fp = o.footprint();
    let (mut x0, mut x1, mut z0, mut z1) = (f32::INFINITY, f32::NEG_INFINITY, f32::INFINITY, f32::NEG_INFINITY);
    for p in fp {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        z0 = z0.min(p[1]);
        z1 = z1.max(p[1]);
    }
    ((x1 - x0) / 2.0, (z1 - z0) / 2.0)
}

/// Sorts each run of consecutive translate/rotate/scale ops on the same target into the
/// reference order (scale, rotate, translate; docs/FORMATS.md, "The op JSON"); everything else keeps the order typed.
pub fn order_ops(ops: &mut [EditOp]) {
    let movable = |op: &EditOp| matches!(op, EditOp::Translate { .. } | EditOp::Rotate { .. } | EditOp::Scale { .. });
    let mut i = 0;
    while i < ops.len() {
        if !movable(&ops[i]) {
            i += 1;
            continue;
        }
        let target = ops[i].target().map(str::to_string);
        let mut j = i + 1;
        while j < ops.len() && movable(&ops[j]) && ops[j].target().map(str::to_string) == target {
            j += 1;
        }
        ops::canonical_order(&mut ops[i..j]);
        i = j;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ops::Direction;

    #[test]
    fn order_only_within_one_target() {
        let mut ops = vec![
            EditOp::Translate { target: "a".into(), direction: Direction::Left, distance: 0.5 },
            EditOp::Rotate { target: "a".into(), angle: 90.0 },
            EditOp::Translate { target: "b".into(), direction: Direction::Left, distance: 0.5 },
            EditOp::Scale { target: "b".into(), factor: 1.2 },
            EditOp::Remove { target: "c".into() },
            EditOp::Scale { target: "a".into(), factor: 1.2 },
        ];
        order_ops(&mut ops);
        let kinds: Vec<(String, &str)> =
            ops.iter().map(|o| (o.target().unwrap_or("").to_string(), o.kind().name())).collect();
        assert_eq!(
            kinds,
            [
                ("a".to_string(), "rotate"),
                ("a".to_string(), "translate"),
                ("b".to_string(), "scale"),
                ("b".to_string(), "translate"),
                ("c".to_string(), "remove"),
                ("a".to_string(), "scale"),
            ]
        );
    }

    #[test]
    fn error_messages_and_codes() {
        let e = PlanError::Ambiguous {
            mention: "the nightstand".into(),
            candidates: vec!["nightstand-1".into(), "nightstand-2".into()],
            hint: "Say “the left one” or “the right one”.".into(),
        };
        assert_eq!(e.exit_code(), 2);
        assert_eq!(e.kind(), "ambiguous");
        let s = e.to_string();
        assert!(s.contains("nightstand-1 or nightstand-2") && s.contains("left one"), "{s}");
        let e = PlanError::NotFound { mention: "the piano".into(), candidates: vec!["desk-1".into()] };
        assert_eq!(e.exit_code(), 1);
        assert!(e.to_string().contains("desk-1"));
        assert!(from_name("magic", None).is_err());
        assert_eq!(from_name("rules", None).unwrap().name(), "rules");
    }
}
