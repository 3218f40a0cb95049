//! What `editroom plan --scene S --command "…" [--planner rules|llm]` does, as a function the
//! CLI calls and prints: the op JSON array for stdout, messages for stderr, the exit status
//! (0 ok, 2 ambiguous mention or a plan that waits for --yes, 1 any other failure).

use std::path::Path;

use super::{PlanError, from_name};
use crate::scene;

/// The outcome of one `plan` invocation.
#[derive(Debug, Clone, PartialEq)]
pub struct CliOutput {
    /// The op JSON array (one line), when planning succeeded.
    pub stdout: Option<String>,
    /// Notes ("note: …") and errors ("error: …"), one per line.
    pub stderr: Vec<String>,
    pub code: i32,
}

/// Loads the scene at `scene_path`, plans `command` with the planner named `planner`
/// ("rules" or "llm"; the LLM's server comes from `EDITROOM_LLM_URL` etc.).
/// `yes`: apply a plan that destroys more than the command names (see `guard`).
pub fn plan_file(scene_path: &Path, command: &str, planner: &str, yes: bool) -> CliOutput {
    let scene = match scene::load(scene_path) {
        Ok(s) => s,
        Err(e) => return failure(format!("error: {e}"), 1),
    };
    let planner = match from_name(planner, None) {
        Ok(p) => p,
        Err(e) => return failure(format!("error: {e}"), e.exit_code()),
    };
    let planned = planner.plan(&scene, command).or_else(|e| e.confirmed(yes).map(|ops| super::Plan { ops, notes: vec!["applied with --yes although it removes or replaces objects the command does not name".into()] }));
    match planned {
        Ok(plan) => CliOutput {
            stdout: Some(serde_json::to_string(&plan.ops).unwrap_or_else(|_| "[]".into())),
            stderr: plan.notes.iter().map(|n| format!("note: {n}")).collect(),
            code: 0,
        },
        Err(e) => {
            let mut lines = vec![format!("error: {e}")];
            if let PlanError::Ambiguous { candidates, .. } | PlanError::NotFound { candidates, .. } | PlanError::Misspelt { candidates, .. } = &e {
                for id in candidates {
                    if let Some(o) = scene.get(id) {
                        let p = o.position;
                        lines.push(format!(
                            "  candidate {id} at x={} z={}: {}",
                            coord(p[0]),
                            coord(p[2]),
                            if o.description.is_empty() { o.label() } else { o.description.clone() }
                        ));
                    } else if let (Some(o), Some(s)) = (
                        scene.room.opening(id),
                        scene.room.opening(id).and_then(|o| o.span(&scene.room.floor_polygon())),
                    ) {
                        // A door or window: its centre on the wall.
                        let c = s.centre();
                        lines.push(format!(
                            "  candidate {id} at x={} z={}: {}, {:.2} m wide, wall {}",
                            coord(c[0]),
                            coord(c[1]),
                            o.kind.name(),
                            o.width,
                            o.wall
                        ));
                    }
                }
            }
            CliOutput { stdout: None, stderr: lines, code: e.exit_code() }
        }
    }
}

/// A coordinate with two decimals, never "-0.00".
fn coord(x: f32) -> String {
    let s = format!("{x:.2}");
    if s == "-0.00" { "0.00".into() } else { s }
}

fn failure(line: String, code: i32) -> CliOutput {
    CliOutput { stdout: None, stderr: vec![line], code }
}
