//! Reading a model's answer: find the JSON (bare, or inside ``` fences, or amid prose), accept a
//! bare array, an object with an "ops" field, or a single op object, deserialise into
//! [`EditOp`]s, then check them in order against the scene ([`check_ops`]). An add's reference
//! may be a door or window id; an op whose target is one is refused with a reason the model can
//! act on (docs/FORMATS.md, "Openings": no op moves them).

use crate::ops::EditOp;
use crate::planner::check_ops;
use crate::scene::Scene;

/// A validated answer.
#[derive(Debug, Clone, PartialEq)]
pub enum Answer {
    Ops(Vec<EditOp>),
    /// The model said a mention is ambiguous (candidates are known ids).
    Ambiguous {
        mention: String,
        candidates: Vec<String>,
    },
}

/// The JSON value in `text`, wherever it is.
fn extract_json(text: &str) -> Result<serde_json::Value, String> {
    let t = text.trim().trim_start_matches('\u{feff}');
    if let Ok(v) = serde_json::from_str(t) {
        return Ok(v);
    }
    // ```json … ``` fences.
    if let Some(start) = t.find("```") {
        let after = &t[start + 3..];
        let after = after.trim_start_matches(|c: char| c.is_ascii_alphanumeric());
        let inner = after.find("```").map_or(after, |end| &after[..end]);
        if let Ok(v) = serde_json::from_str(inner.trim()) {
            return Ok(v);
        }
    }
    // The outermost [...] or {...} in prose.
    for (open, close) in [('{', '}'), ('[', ']')] {
        if let (Some(a), Some(b)) = (t.find(open), t.rfind(close))
            && a < b
            && let Ok(v) = serde_json::from_str(&t[a..=b])
        {
            return Ok(v);
        }
    }
    let head: String = t.chars().take(80).collect();
    Err(format!("the answer is not valid JSON (it starts with {head:?})"))
}

/// Parses and validates `text` against `scene`.
pub fn check_answer(scene: &Scene, text: &str) -> Result<Answer, String> {
    let v = extract_json(text)?;
    let items = match v {
        serde_json::Value::Array(a) => a,
        serde_json::Value::Object(mut o) => {
            if let Some(amb) = o.remove("ambiguous") {
                let mention = amb.get("mention").and_then(|m| m.as_str()).unwrap_or("").to_string();
                let candidates: Vec<String> = amb
                    .get("candidates")
                    .and_then(|c| c.as_array())
                    .map(|a| a.iter().filter_map(|x| x.as_str().map(str::to_string)).collect())
                    .unwrap_or_default();
                if candidates.len() < 2 {
                    return Err("an \"ambiguous\" answer must list at least two candidate ids".into());
                }
                if let Some(bad) = candidates.iter().find(|c| scene.reference(c).is_none()) {
                    return Err(format!("candidate \"{bad}\" is not an id in the scene"));
                }
                return Ok(Answer::Ambiguous { mention, candidates });
            }
            match o.remove("ops").or_else(|| o.remove("operations")).or_else(|| o.remove("edits")) {
                Some(serde_json::Value::Array(a)) => a,
                Some(_) => return Err("\"ops\" must be an array of operation objects".into()),
                None if o.contains_key("op") => vec![serde_json::Value::Object(o)],
                None => return Err("expected {\"ops\": [...]} with the operations".into()),
            }
        }
        _ => return Err("expected {\"ops\": [...]} with the operations".into()),
    };
    if items.is_empty() {
        return Err("the answer has no operations".into());
    }
    if items.len() > crate::ops::MAX_OPS {
        return Err(format!("{} operations is too many for one command (at most {})", items.len(), crate::ops::MAX_OPS));
    }
    let mut ops = Vec::with_capacity(items.len());
    for (i, item) in items.into_iter().enumerate() {
        let op: EditOp = serde_json::from_value(item).map_err(|e| format!("operation {}: {e}", i + 1))?;
        if let Some(o) = op.target().and_then(|t| scene.room.opening(t)) {
            return Err(format!(
                "operation {} ({}): {} is a {}, part of the room; no operation changes it (it may only be an add's reference)",
                i + 1,
                op.kind(),
                o.id,
                o.kind.name()
            ));
        }
        ops.push(op);
    }
    check_ops(scene, &ops).map_err(|(i, e)| format!("operation {} ({}): {e}", i + 1, ops[i].kind()))?;
    Ok(Answer::Ops(ops))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Category, Object, Room, RoomType};

    fn scene() -> Scene {
        let mut s = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0));
        s.objects.push(Object {
            id: "double_bed-1".into(),
            category: Category::DoubleBed,
            description: String::new(),
            asset: None,
            position: [0.0, 0.5, -1.0],
            size: [1.8, 1.0, 2.0],
            yaw: 0.0,
        });
        s
    }

    #[test]
    fn accepts_array_object_and_fences() {
        let s = scene();
        let op = r#"{"op":"rotate","target":"double_bed-1","angle":90}"#;
        assert!(matches!(check_answer(&s, &format!("[{op}]")), Ok(Answer::Ops(v)) if v.len() == 1));
        assert!(matches!(check_answer(&s, &format!("{{\"ops\":[{op}]}}")), Ok(Answer::Ops(_))));
        assert!(matches!(check_answer(&s, &format!("Sure!\n```json\n[{op}]\n```\n")), Ok(Answer::Ops(_))));
        assert!(matches!(check_answer(&s, &format!("Here: {{\"ops\":[{op}]}} done")), Ok(Answer::Ops(_))));
        assert!(matches!(check_answer(&s, op), Ok(Answer::Ops(_))));
    }

    #[test]
    fn rejects_bad_answers_with_reasons() {
        let s = scene();
        let e = check_answer(&s, r#"[{"op":"remove","target":"sofa-9"}]"#).unwrap_err();
        assert!(e.contains("sofa-9"), "{e}");
        let e = check_answer(&s, r#"[{"op":"rotate","target":"double_bed-1","angle":9000}]"#).unwrap_err();
        assert!(e.contains("angle"), "{e}");
        let e = check_answer(&s, r#"[{"op":"fly","target":"double_bed-1"}]"#).unwrap_err();
        assert!(e.contains("operation 1"), "{e}");
        assert!(check_answer(&s, "I think you should move the bed").is_err());
        assert!(check_answer(&s, "[]").is_err());
        let e = check_answer(&s, r#"[{"op":"add","category":"dining_table","description":"x","relation":"left of","reference":"double_bed-1"}]"#).unwrap_err();
        assert!(e.contains("not allowed"), "{e}");
    }

    #[test]
    fn a_window_may_be_a_reference_but_not_a_target() {
        let mut s = scene();
        s.room.openings.push(crate::scene::Opening {
            id: "window-1".into(),
            kind: crate::scene::OpeningKind::Window,
            wall: 0,
            offset: 2.0,
            width: 1.2,
            height: 1.2,
            sill: 0.9,
            swing: None,
            hinge: None,
        });
        let add = r#"[{"op":"add","category":"desk","description":"a desk","relation":"closely in front of","reference":"window-1"}]"#;
        assert!(matches!(check_answer(&s, add), Ok(Answer::Ops(v)) if v.len() == 1));
        let e = check_answer(&s, r#"[{"op":"remove","target":"window-1"}]"#).unwrap_err();
        assert_eq!(
            e,
            "operation 1 (remove): window-1 is a window, part of the room; no operation changes it (it may only be an add's reference)"
        );
        let amb = r#"{"ambiguous":{"mention":"the window","candidates":["window-1","double_bed-1"]}}"#;
        assert!(matches!(check_answer(&s, amb), Ok(Answer::Ambiguous { .. })));
        let amb = r#"{"ambiguous":{"mention":"the window","candidates":["window-1","window-9"]}}"#;
        assert!(check_answer(&s, amb).unwrap_err().contains("window-9"));
    }
}
