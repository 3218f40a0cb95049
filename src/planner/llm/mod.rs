//! The LLM planner: asks an OpenAI-compatible chat-completions server for the op JSON,
//! validates each answer against the scene, retries up to twice with the validation error,
//! and falls back to the offline [`RulesPlanner`] (with a note saying so) on a timeout, a
//! refused connection, or three bad answers.

pub mod client;
pub mod prompt;
pub mod settings;
pub mod validate;

pub use client::{ChatClient, ChatMessage, ClientError};
pub use settings::LlmSettings;
pub use validate::{Answer, check_answer};

use std::time::Duration;

use super::{Plan, PlanError, Planner, RulesPlanner};
use crate::scene::Scene;

/// How the note of a plan the rules planner made in the LLM's place begins.
pub const FALLBACK_NOTE: &str = "LLM planner unavailable";

/// Answers asked for in all: the first plus two retries.
pub const MAX_ATTEMPTS: usize = 3;

pub struct LlmPlanner {
    client: ChatClient,
    rules: RulesPlanner,
    /// Pause before asking again after a server error.
    pub retry_pause: Duration,
}

impl std::fmt::Debug for LlmPlanner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LlmPlanner").field("settings", self.client.settings()).finish()
    }
}

impl LlmPlanner {
    pub fn new(settings: LlmSettings) -> Result<LlmPlanner, PlanError> {
        if settings.base_url.trim().is_empty() {
            return Err(PlanError::Config("the LLM planner needs a server URL (EDITROOM_LLM_URL)".into()));
        }
        let client = ChatClient::new(settings).map_err(PlanError::Config)?;
        Ok(LlmPlanner { client, rules: RulesPlanner::new(), retry_pause: Duration::from_millis(200) })
    }

    pub fn settings(&self) -> &LlmSettings {
        self.client.settings()
    }

    fn fallback(&self, scene: &Scene, command: &str, why: String) -> Result<Plan, PlanError> {
        let why = self.client.settings().scrub(&why);
        tracing::warn!(reason = %why, "LLM planner falling back to the rules planner");
        let mut plan = self.rules.plan(scene, command)?;
        plan.notes.insert(0, format!("{FALLBACK_NOTE} ({why}); planned with the offline rules planner"));
        Ok(plan)
    }
}

impl Planner for LlmPlanner {
    fn name(&self) -> &'static str {
        "llm"
    }

    fn plan(&self, scene: &Scene, command: &str) -> Result<Plan, PlanError> {
        let command = command.trim();
        if command.is_empty() {
            return Err(PlanError::NotUnderstood("the command is empty".into()));
        }
        if command.chars().count() > super::parser::MAX_COMMAND_CHARS {
            return Err(PlanError::NotUnderstood(format!(
                "the command is too long; keep it under {} characters",
                super::parser::MAX_COMMAND_CHARS
            )));
        }
        let mut messages = prompt::messages(scene, command);
        let mut last_error = String::new();
        for attempt in 0..MAX_ATTEMPTS {
            if attempt > 0 {
                tracing::info!(attempt, error = %last_error, "asking the LLM again");
            }
            let text = match self.client.complete(&messages) {
                Ok(t) => t,
                Err(e) if e.retryable() => {
                    last_error = e.to_string();
                    if attempt + 1 < MAX_ATTEMPTS {
                        std::thread::sleep(self.retry_pause);
                    }
                    continue;
                }
                Err(e) => return self.fallback(scene, command, e.to_string()),
            };
            match check_answer(scene, &text) {
                Ok(Answer::Ops(ops)) => {
                    if let Some(reason) = super::guard::unasked_removals(scene, command, &ops) {
                        return Err(PlanError::Unconfirmed { ops, reason });
                    }
                    let mut notes = vec![format!("planned by the LLM ({})", self.client.settings().model)];
                    if attempt > 0 {
                        notes.push(format!("the LLM's first {attempt} answer(s) were invalid and it was asked again"));
                    }
                    return Ok(Plan { ops, notes });
                }
                Ok(Answer::Ambiguous { mention, candidates }) => {
                    return Err(PlanError::Ambiguous {
                        mention,
                        candidates,
                        hint: "Say which one (the LLM could not tell).".into(),
                    });
                }
                Err(e) => {
                    last_error = e.clone();
                    messages.push(ChatMessage::assistant(text.chars().take(4000).collect::<String>()));
                    messages.push(prompt::retry(&e));
                }
            }
        }
        self.fallback(scene, command, format!("{MAX_ATTEMPTS} unusable answers; last: {last_error}"))
    }
}
