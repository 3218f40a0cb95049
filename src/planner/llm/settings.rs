//! Where the LLM planner's server is: base URL, model, API key and timeout, given explicitly
//! (the app's settings) or read from the environment. The key is never printed: `Debug`
//! redacts it, and there is deliberately no `Serialize`, so it cannot end up in a project file.

use std::fmt;
use std::time::Duration;

/// The default time to wait for one answer. Local models on a laptop CPU are slow.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(60);
/// The OpenAI API, used when only `OPENAI_API_KEY` is set.
pub const OPENAI_BASE: &str = "https://api.openai.com";
pub const OPENAI_DEFAULT_MODEL: &str = "gpt-4o-mini";
/// llama.cpp and most local servers ignore the model name.
pub const LOCAL_DEFAULT_MODEL: &str = "local-model";

#[derive(Clone, PartialEq, Eq)]
pub struct LlmSettings {
    /// Server root, e.g. `http://127.0.0.1:8080` (a trailing `/v1` is accepted too).
    pub base_url: String,
    pub model: String,
    pub api_key: Option<String>,
    pub timeout: Duration,
}

impl LlmSettings {
    pub fn new(base_url: impl Into<String>, model: impl Into<String>) -> LlmSettings {
        LlmSettings { base_url: base_url.into(), model: model.into(), api_key: None, timeout: DEFAULT_TIMEOUT }
    }

    pub fn with_key(mut self, key: impl Into<String>) -> LlmSettings {
        let k: String = key.into();
        self.api_key = if k.trim().is_empty() { None } else { Some(k.trim().to_string()) };
        self
    }

    pub fn with_timeout(mut self, timeout: Duration) -> LlmSettings {
        self.timeout = timeout;
        self
    }

    /// From `EDITROOM_LLM_URL`, `EDITROOM_LLM_MODEL`, `EDITROOM_LLM_KEY` (or `OPENAI_API_KEY`) and
    /// `EDITROOM_LLM_TIMEOUT` (seconds). `None` when neither a URL nor an OpenAI key is set.
    pub fn from_env() -> Option<LlmSettings> {
        LlmSettings::from_lookup(|k| std::env::var(k).ok())
    }

    /// [`from_env`](Self::from_env) over any variable source (for tests).
    pub fn from_lookup(get: impl Fn(&str) -> Option<String>) -> Option<LlmSettings> {
        let val = |k: &str| get(k).map(|v| v.trim().to_string()).filter(|v| !v.is_empty());
        let openai_key = val("OPENAI_API_KEY");
        let key = val("EDITROOM_LLM_KEY").or_else(|| openai_key.clone());
        let (base, default_model) = match val("EDITROOM_LLM_URL") {
            Some(u) => {
                let model = if u.contains("api.openai.com") { OPENAI_DEFAULT_MODEL } else { LOCAL_DEFAULT_MODEL };
                (u, model)
            }
            None if openai_key.is_some() => (OPENAI_BASE.to_string(), OPENAI_DEFAULT_MODEL),
            None => return None,
        };
        let model = val("EDITROOM_LLM_MODEL").unwrap_or_else(|| default_model.to_string());
        let timeout = val("EDITROOM_LLM_TIMEOUT")
            .and_then(|t| t.parse::<f64>().ok())
            .filter(|t| t.is_finite() && *t > 0.0 && *t <= 3600.0)
            .map(Duration::from_secs_f64)
            .unwrap_or(DEFAULT_TIMEOUT);
        let mut s = LlmSettings::new(base, model).with_timeout(timeout);
        if let Some(k) = key {
            s = s.with_key(k);
        }
        Some(s)
    }

    /// Fills what these settings leave empty from the environment (the app's settings win).
    pub fn or_env(self) -> LlmSettings {
        let env = LlmSettings::from_env();
        let mut s = self;
        if let Some(env) = env {
            if s.base_url.trim().is_empty() {
                s.base_url = env.base_url;
            }
            if s.model.trim().is_empty() {
                s.model = env.model;
            }
            if s.api_key.is_none() {
                s.api_key = env.api_key;
            }
        }
        s
    }

    /// `{base}/v1/chat/completions`, whether or not the base already ends in `/v1`.
    pub fn endpoint(&self) -> String {
        let b = self.base_url.trim().trim_end_matches('/');
        let b = b.strip_suffix("/chat/completions").unwrap_or(b);
        let b = b.strip_suffix("/v1").unwrap_or(b);
        format!("{b}/v1/chat/completions")
    }

    /// The base URL without any `user:password@` part, for messages.
    pub fn display_url(&self) -> String {
        redact_userinfo(&self.endpoint())
    }

    /// Removes any occurrence of the key from `text` (defence in depth for error messages that
    /// echo a server's reply).
    pub fn scrub(&self, text: &str) -> String {
        match &self.api_key {
            Some(k) if k.len() >= 4 => text.replace(k.as_str(), "<redacted>"),
            _ => text.to_string(),
        }
    }
}

fn redact_userinfo(url: &str) -> String {
    if let Some((scheme, rest)) = url.split_once("://") {
        let host_end = rest.find('/').unwrap_or(rest.len());
        if let Some(at) = rest[..host_end].rfind('@') {
            return format!("{scheme}://<redacted>@{}", &rest[at + 1..]);
        }
    }
    url.to_string()
}

impl fmt::Debug for LlmSettings {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("LlmSettings")
            .field("base_url", &redact_userinfo(&self.base_url))
            .field("model", &self.model)
            .field("api_key", &self.api_key.as_ref().map(|_| "<redacted>"))
            .field("timeout", &self.timeout)
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let m: HashMap<String, String> = pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        move |k| m.get(k).cloned()
    }

    #[test]
    fn reads_environment_and_redacts_key() {
        assert!(LlmSettings::from_lookup(env(&[])).is_none());
        let s = LlmSettings::from_lookup(env(&[
            ("EDITROOM_LLM_URL", "http://127.0.0.1:8080/v1/"),
            ("EDITROOM_LLM_KEY", "sk-secret-123"),
            ("EDITROOM_LLM_TIMEOUT", "5"),
        ]))
        .unwrap();
        assert_eq!(s.endpoint(), "http://127.0.0.1:8080/v1/chat/completions");
        assert_eq!(s.model, LOCAL_DEFAULT_MODEL);
        assert_eq!(s.timeout, Duration::from_secs(5));
        let dbg = format!("{s:?}");
        assert!(!dbg.contains("sk-secret-123") && dbg.contains("<redacted>"), "{dbg}");
        assert_eq!(s.scrub("key sk-secret-123 leaked"), "key <redacted> leaked");
        let s = LlmSettings::from_lookup(env(&[("OPENAI_API_KEY", "sk-x")])).unwrap();
        assert_eq!(s.endpoint(), "https://api.openai.com/v1/chat/completions");
        assert_eq!(s.model, OPENAI_DEFAULT_MODEL);
        assert_eq!(s.api_key.as_deref(), Some("sk-x"));
        let s = LlmSettings::new("http://user:pw@host:1", "m");
        assert!(!format!("{s:?}").contains("pw"));
        assert!(!s.display_url().contains("pw"));
    }
}
