//! A minimal OpenAI-compatible chat-completions client (`POST {base}/v1/chat/completions`)
//! with reqwest's blocking API, meant for the worker thread. Asks for a JSON object answer
//! (`response_format`) and drops that request field for servers that reject it.

use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};

use super::settings::LlmSettings;

/// Answers larger than this are not op lists.
const MAX_BODY_BYTES: usize = 1 << 20;

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ChatMessage {
    pub role: String,
    pub content: String,
}

impl ChatMessage {
    pub fn system(c: impl Into<String>) -> ChatMessage {
        ChatMessage { role: "system".into(), content: c.into() }
    }
    pub fn user(c: impl Into<String>) -> ChatMessage {
        ChatMessage { role: "user".into(), content: c.into() }
    }
    pub fn assistant(c: impl Into<String>) -> ChatMessage {
        ChatMessage { role: "assistant".into(), content: c.into() }
    }
}

/// Why a request produced no answer text.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ClientError {
    #[error("the LLM server did not answer within {0:.0?}")]
    Timeout(std::time::Duration),
    #[error("could not reach the LLM server at {url}: {detail}")]
    Connect { url: String, detail: String },
    #[error("the LLM server answered HTTP {status}: {body}")]
    Http { status: u16, body: String },
    #[error("the LLM server's reply is not a chat completion: {0}")]
    Protocol(String),
}

impl ClientError {
    /// Worth asking again (server error, rate limit, bad reply); timeouts and refused
    /// connections are not: the planner falls back at once.
    pub fn retryable(&self) -> bool {
        match self {
            ClientError::Http { status, .. } => *status >= 500 || *status == 429,
            ClientError::Protocol(_) => true,
            _ => false,
        }
    }
}

#[derive(Serialize)]
struct Request<'a> {
    model: &'a str,
    messages: &'a [ChatMessage],
    temperature: f32,
    stream: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    response_format: Option<serde_json::Value>,
}

#[derive(Deserialize)]
struct Response {
    choices: Vec<Choice>,
}

#[derive(Deserialize)]
struct Choice {
    message: AnswerMessage,
}

#[derive(Deserialize)]
struct AnswerMessage {
    #[serde(default)]
    content: Option<String>,
}

/// The HTTP client. Cheap to share between threads.
pub struct ChatClient {
    http: reqwest::blocking::Client,
    settings: LlmSettings,
    json_mode: AtomicBool,
}

impl std::fmt::Debug for ChatClient {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ChatClient").field("settings", &self.settings).finish()
    }
}

fn is_loopback(url: &str) -> bool {
    let rest = url.split_once("://").map_or(url, |(_, r)| r);
    let host = rest.split(['/', '?']).next().unwrap_or("");
    let host = host.rsplit_once('@').map_or(host, |(_, h)| h);
    host.starts_with("127.") || host.starts_with("localhost") || host.starts_with("[::1]")
}

impl ChatClient {
    pub fn new(settings: LlmSettings) -> Result<ChatClient, String> {
        let mut b = reqwest::blocking::Client::builder()
            .timeout(settings.timeout)
            .connect_timeout(settings.timeout.min(std::time::Duration::from_secs(10)))
            .user_agent(concat!("editroom/", env!("CARGO_PKG_VERSION")));
        if is_loopback(&settings.base_url) {
            // A proxy from the environment must not intercept a local model server.
            b = b.no_proxy();
        }
        let http = b.build().map_err(|e| format!("could not set up the HTTP client: {}", e.without_url()))?;
        Ok(ChatClient { http, settings, json_mode: AtomicBool::new(true) })
    }

    pub fn settings(&self) -> &LlmSettings {
        &self.settings
    }

    /// Sends the conversation and returns the first choice's text.
    pub fn complete(&self, messages: &[ChatMessage]) -> Result<String, ClientError> {
        let json = self.json_mode.load(Ordering::Relaxed);
        match self.send(messages, json) {
            // Some servers reject `response_format`; ask once more without it and remember.
            Err(ClientError::Http { status: 400 | 404 | 422, body })
                if json && body.to_lowercase().contains("response_format") =>
            {
                self.json_mode.store(false, Ordering::Relaxed);
                self.send(messages, false)
            }
            Err(ClientError::Http { status: 400 | 422, .. }) if json => {
                self.json_mode.store(false, Ordering::Relaxed);
                self.send(messages, false)
            }
            other => other,
        }
    }

    fn send(&self, messages: &[ChatMessage], json: bool) -> Result<String, ClientError> {
        let url = self.settings.endpoint();
        let body = Request {
            model: &self.settings.model,
            messages,
            temperature: 0.0,
            stream: false,
            response_format: json.then(|| serde_json::json!({"type": "json_object"})),
        };
        let mut req = self.http.post(&url).json(&body);
        if let Some(k) = &self.settings.api_key {
            req = req.bearer_auth(k);
        }
        let resp = req.send().map_err(|e| self.transport_error(e))?;
        let status = resp.status().as_u16();
        let bytes = resp.bytes().map_err(|e| self.transport_error(e))?;
        let text = String::from_utf8_lossy(&bytes[..bytes.len().min(MAX_BODY_BYTES)]).into_owned();
        if !(200..300).contains(&status) {
            let mut short: String = text.chars().take(300).collect();
            short = self.settings.scrub(&short);
            return Err(ClientError::Http { status, body: short });
        }
        let parsed: Response = serde_json::from_str(&text).map_err(|e| {
            ClientError::Protocol(
                self.settings.scrub(&format!("{e} (reply starts: {:?})", text.chars().take(120).collect::<String>())),
            )
        })?;
        parsed
            .choices
            .into_iter()
            .next()
            .and_then(|c| c.message.content)
            .ok_or_else(|| ClientError::Protocol("no choices[0].message.content".into()))
    }

    fn transport_error(&self, e: reqwest::Error) -> ClientError {
        if e.is_timeout() {
            return ClientError::Timeout(self.settings.timeout);
        }
        let e = e.without_url();
        let mut detail = e.to_string();
        let mut src = std::error::Error::source(&e);
        let mut depth = 0;
        while let Some(s) = src {
            detail.push_str(": ");
            detail.push_str(&s.to_string());
            src = s.source();
            depth += 1;
            if depth > 4 {
                break;
            }
        }
        if detail.to_lowercase().contains("timed out") {
            return ClientError::Timeout(self.settings.timeout);
        }
        ClientError::Connect { url: self.settings.display_url(), detail: self.settings.scrub(&detail) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loopback_detection() {
        assert!(is_loopback("http://127.0.0.1:8080"));
        assert!(is_loopback("http://localhost:11434/v1"));
        assert!(!is_loopback("https://api.openai.com"));
        assert!(!is_loopback("http://127.0.0.1.evil.example@10.0.0.1/"));
    }
}
