//! The paper's structured template commands (docs/FORMATS.md, "Template commands";
//! [`crate::ops::template`] writes them, and the models were trained on them), read back into
//! exactly the op they came from:
//!
//! * `Move object towards the {front|back|left|right} direction for {d} meters : {object}`
//! * `Rotate object {a} degrees : {object}`
//! * `{Shrink|Enlarge} object by {f} times : {object}` (the factor as written)
//! * `Replace source with target : {object} to {new description}`
//! * `Add object : {new description} ; location : {relation} {object}`
//! * `Remove object : {object}`
//!
//! `{object}` is how [`crate::ops::mention`] names an object: its description, followed by
//! ", {relation} the {label}" of a neighbour with a unique category when its own category is not
//! unique. A full description names exactly its object (the neighbour tells identical ones
//! apart); any other text is grounded as a mention (category, description words, position and
//! size words), and a tie is an ambiguity error, never a guess. A new object's category is the
//! furniture noun its description names; the description itself is kept as written.

use super::grounding::{self, Context, RelFilter};
use super::lexicon::{Head, RelKind};
use super::parser::{self, Item, Np, NpHead};
use super::{Plan, PlanError};
use crate::ops::{Direction, EditOp};
use crate::scene::graph::{Relation, relation};
use crate::scene::{Object, Scene};

/// The op a template names, before its objects are grounded.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Form {
    Move(Direction, f32),
    Rotate(f32),
    /// The factor and the verb's sense (+1 enlarge, −1 shrink).
    Scale(f32, i8),
    Replace,
    Add,
    Remove,
}

const FORMS: &str = "“Move object towards the left direction for 0.5 meters : …”, “Rotate object 90 degrees : …”, \
     “Enlarge object by 1.2 times : …”, “Replace source with target : … to …”, \
     “Add object : … ; location : left of …” or “Remove object : …”";

/// The plan for `text` when it is a template command, `None` when it is not one.
pub fn plan(scene: &Scene, text: &str) -> Option<Result<Plan, PlanError>> {
    let (head, body) = text.split_once(':')?;
    let words: Vec<String> = head.split_whitespace().map(str::to_ascii_lowercase).collect();
    let words: Vec<&str> = words.iter().map(String::as_str).collect();
    let form = read_form(&words)?;
    Some(form.and_then(|form| Reader { scene, notes: Vec::new() }.plan(form, body.trim())))
}

/// The template form its opening words name; `None` when they open no template.
fn read_form(w: &[&str]) -> Option<Result<Form, PlanError>> {
    let opens = matches!(
        w,
        ["move" | "rotate" | "shrink" | "enlarge" | "add" | "remove", "object", ..] | ["replace", "source", ..]
    );
    if !opens {
        return None;
    }
    let form = match w {
        ["move", "object", "towards" | "toward", "the", dir, "direction", "for", d, unit] if is_metres(unit) => {
            direction(dir).zip(number(d)).map(|(dir, d)| Form::Move(dir, d))
        }
        ["rotate", "object", a, "degrees" | "degree"] => number(a).map(Form::Rotate),
        [verb @ ("shrink" | "enlarge"), "object", "by", f, "times"] => {
            number(f).map(|f| Form::Scale(f, if *verb == "shrink" { -1 } else { 1 }))
        }
        ["replace", "source", "with", "target"] => Some(Form::Replace),
        ["add", "object"] => Some(Form::Add),
        ["remove", "object"] => Some(Form::Remove),
        _ => None,
    };
    Some(form.ok_or_else(|| {
        PlanError::NotUnderstood(format!("“{}” is not a template this planner reads; use {FORMS}", w.join(" ")))
    }))
}

fn is_metres(w: &str) -> bool {
    matches!(w, "meters" | "meter" | "metres" | "metre" | "m")
}

fn direction(w: &str) -> Option<Direction> {
    super::lexicon::direction_word(w)
}

fn number(w: &str) -> Option<f32> {
    super::numbers::digits(w).map(|v| v as f32)
}

/// Grounds a template's object texts in one scene and collects notes.
struct Reader<'a> {
    scene: &'a Scene,
    notes: Vec<String>,
}

impl Reader<'_> {
    fn plan(mut self, form: Form, body: &str) -> Result<Plan, PlanError> {
        let op = match form {
            Form::Move(direction, distance) => EditOp::Translate { target: self.object(body)?, direction, distance },
            Form::Rotate(angle) => EditOp::Rotate { target: self.object(body)?, angle },
            Form::Scale(f, sense) => EditOp::Scale { target: self.object(body)?, factor: self.factor(f, sense) },
            Form::Replace => self.replace(body)?,
            Form::Add => self.add(body)?,
            Form::Remove => EditOp::Remove { target: self.object(body)? },
        };
        Ok(Plan { ops: vec![op], notes: self.notes })
    }

    /// The factor as written; a factor that contradicts the verb ("Shrink … by 2 times") is
    /// read in the verb's sense, with a note.
    fn factor(&mut self, f: f32, sense: i8) -> f32 {
        if f > 0.0 && ((sense < 0 && f > 1.0) || (sense > 0 && f < 1.0)) {
            let inv = 1.0 / f;
            self.notes.push(format!(
                "“{} by {f} times” read as a factor of {}",
                if sense < 0 { "shrink" } else { "enlarge" },
                fmt(inv)
            ));
            return inv;
        }
        f
    }

    /// `{object} to {new description}`: the split where the left side is a full object
    /// description, else the first " to ".
    fn replace(&mut self, body: &str) -> Result<EditOp, PlanError> {
        let splits: Vec<usize> = body.to_ascii_lowercase().match_indices(" to ").map(|(i, _)| i).collect();
        let Some(&first) = splits.first() else {
            return Err(PlanError::NotUnderstood(format!(
                "“{body}”: write “Replace source with target : {{the object}} to {{the new object}}”"
            )));
        };
        let mut chosen = None;
        for &p in &splits {
            if let Some(id) = self.exact_object(&body[..p])? {
                chosen = Some((id, p));
                break;
            }
        }
        let (target, p) = match chosen {
            Some(c) => c,
            None => (self.object(&body[..first])?, first),
        };
        let description = body[p + 4..].trim().to_string();
        let o = self.get(&target)?;
        let (head, noun) = new_head(&description)?;
        let category = if head.matches(o.category) && head.exact.is_none_or(|c| c == o.category) {
            o.category
        } else {
            new_category(self.scene, head, &noun)?
        };
        Ok(EditOp::Replace { target, category, description })
    }

    /// `{new description} ; location : {relation} {object}`.
    fn add(&mut self, body: &str) -> Result<EditOp, PlanError> {
        let Some((description, place)) = split_location(body) else {
            return Err(PlanError::NotUnderstood(format!(
                "“{body}”: write “Add object : {{the new object}} ; location : {{relation}} {{an object}}”"
            )));
        };
        let (relation, reference) = read_relation(place).ok_or_else(|| {
            let names: Vec<&str> = Relation::ALL.iter().map(|r| r.name()).collect();
            PlanError::NotUnderstood(format!("“{place}” does not start with a relation ({})", names.join(", ")))
        })?;
        // A door or window is named by its id, as `ops::template` writes it.
        let reference = match grounding::opening_by_id(self.scene, reference.trim_end_matches('.')) {
            Some(o) => o.id.clone(),
            None => self.object(reference)?,
        };
        let (head, noun) = new_head(description)?;
        let category = new_category(self.scene, head, &noun)?;
        Ok(EditOp::Add { frame: Default::default(), category, description: description.to_string(), relation, reference })
    }

    fn get(&self, id: &str) -> Result<&Object, PlanError> {
        self.scene.get(id).ok_or_else(|| PlanError::NotFound { mention: id.to_string(), candidates: Vec::new() })
    }

    /// The one object `text` names.
    fn object(&mut self, text: &str) -> Result<String, PlanError> {
        if let Some(id) = self.exact_object(text)? {
            return Ok(id);
        }
        match split_anchor(self.scene, text) {
            Some((base, rel, anchor)) => self.mention(base, Some(rel_filter(rel, anchor, text))),
            None => self.mention(text, None),
        }
    }

    /// The object whose full description `text` is (with or without its neighbour), if any.
    fn exact_object(&self, text: &str) -> Result<Option<String>, PlanError> {
        if let Some((base, rel, anchor)) = split_anchor(self.scene, text)
            && let Some(id) = self.exact_match(base, Some((rel, anchor)))?
        {
            return Ok(Some(id));
        }
        self.exact_match(text, None)
    }

    fn exact_match(&self, text: &str, anchor: Option<(Relation, &Object)>) -> Result<Option<String>, PlanError> {
        let mut cands: Vec<&Object> =
            self.scene.objects.iter().filter(|o| same_text(&full_name(o), text)).collect();
        if let Some((rel, a)) = anchor {
            cands.retain(|o| o.id != a.id && relation(o, a).map(Relation::loose) == Some(rel.loose()));
        }
        match cands.len() {
            0 => Ok(None),
            1 => Ok(Some(cands[0].id.clone())),
            _ => Err(PlanError::Ambiguous {
                mention: text.trim().to_string(),
                candidates: cands.iter().map(|o| o.id.clone()).collect(),
                hint: "These objects have the same description and place; name one by its id.".into(),
            }),
        }
    }

    /// `text` grounded as a mention: its first noun phrase, then all its description words to
    /// break a tie.
    fn mention(&mut self, text: &str, filter: Option<RelFilter>) -> Result<String, PlanError> {
        let np = first_np(self.scene, text)?;
        let rels: Vec<RelFilter> = filter.into_iter().collect();
        let best = match grounding::ground(self.scene, &np, &rels, &[], &Context::default()) {
            Ok(g) => {
                self.notes.extend(g.notes);
                g.ids
            }
            Err(PlanError::Ambiguous { candidates, .. }) if !np.plural => {
                grounding::best_described(self.scene, &candidates, text)
            }
            Err(e) => return Err(e),
        };
        match best.len() {
            1 => Ok(best[0].clone()),
            _ => Err(PlanError::Ambiguous {
                mention: text.trim().to_string(),
                candidates: best,
                hint: "Give the object's full description, or add where it is (“…, left of the bed”).".into(),
            }),
        }
    }
}

/// At most two decimals, no trailing zeros.
fn fmt(x: f32) -> String {
    let s = format!("{x:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// How a template names an object: its description, or "the {label}" without one.
fn full_name(o: &Object) -> String {
    if o.description.trim().is_empty() { format!("the {}", o.label()) } else { o.description.clone() }
}

/// Equal up to case, spacing and a final full stop.
fn same_text(a: &str, b: &str) -> bool {
    let norm = |s: &str| {
        let s = s.split_whitespace().collect::<Vec<_>>().join(" ").to_lowercase();
        s.trim_end_matches(['.', ' ']).to_string()
    };
    norm(a) == norm(b)
}

/// "…, right of the double bed": the text before the comma, the relation and the neighbour,
/// when that names one object ("the {label}" of the only object of its category, as
/// [`crate::ops::mention`] writes it, or any mention of exactly one object: "left of the bed").
fn split_anchor<'a, 's>(scene: &'s Scene, text: &'a str) -> Option<(&'a str, Relation, &'s Object)> {
    let (base, tail) = text.rsplit_once(',')?;
    let (rel, rest) = read_relation(tail.trim())?;
    let rest = rest.trim().trim_end_matches(['.', ' ']);
    let lower = rest.to_lowercase();
    let label = lower.strip_prefix("the ").unwrap_or(&lower).trim();
    let by_label = scene.objects.iter().find(|p| p.label() == label && scene.count(p.category) == 1);
    let anchor = match by_label {
        Some(a) => a,
        None => {
            let np = first_np(scene, rest).ok()?;
            let g = grounding::ground(scene, &np, &[], &[], &Context::default()).ok()?;
            match g.ids.as_slice() {
                [id] => scene.get(id)?,
                _ => return None,
            }
        }
    };
    Some((base.trim(), rel, anchor))
}

fn rel_filter(rel: Relation, anchor: &Object, text: &str) -> RelFilter {
    let kind = match rel.loose() {
        Relation::LeftOf => RelKind::Left,
        Relation::RightOf => RelKind::Right,
        Relation::InFrontOf => RelKind::Front,
        Relation::Behind => RelKind::Behind,
        Relation::Above => RelKind::Above,
        _ => RelKind::Below,
    };
    let at = text.rfind(',').map_or("", |i| text[i + 1..].trim());
    RelFilter { kind, reference: anchor.id.clone(), text: at.to_string() }
}

/// A relation name ("closely left of", "above", …) at the start of `text`, and the rest.
fn read_relation(text: &str) -> Option<(Relation, &str)> {
    let lower = text.to_ascii_lowercase();
    Relation::ALL
        .iter()
        .filter(|r| lower.starts_with(r.name()) && lower[r.name().len()..].starts_with(char::is_whitespace))
        .max_by_key(|r| r.name().len())
        .map(|r| (*r, text[r.name().len()..].trim()))
}

/// `{description} ; location : {place}`.
fn split_location(body: &str) -> Option<(&str, &str)> {
    let lower = body.to_ascii_lowercase();
    lower.match_indices(';').rev().find_map(|(i, _)| {
        let after = lower[i + 1..].trim_start();
        let rest = after.strip_prefix("location")?.trim_start().strip_prefix(':')?;
        let place = &body[body.len() - rest.len()..];
        Some((body[..i].trim(), place.trim()))
    })
}

/// The first noun phrase of `text`, read as the object of a command.
fn first_np(scene: &Scene, text: &str) -> Result<Np, PlanError> {
    let ids: Vec<String> = scene.objects.iter().map(|o| o.id.to_lowercase()).collect();
    let tokens = parser::tokenize(&format!("remove {text}"), &ids);
    parser::parse_with_ids(&tokens, &ids)
        .into_iter()
        .flat_map(|c| c.items)
        .find_map(|i| if let Item::Np(np) = i { Some(np) } else { None })
        .ok_or_else(|| PlanError::NotUnderstood(format!("“{}” names no object", text.trim())))
}

/// The furniture noun a new object's description names.
fn new_head(description: &str) -> Result<(Head, String), PlanError> {
    let tokens = parser::tokenize(&format!("add {description}"), &[]);
    let np = parser::parse(&tokens)
        .into_iter()
        .flat_map(|c| c.items)
        .find_map(|i| if let Item::Np(np) = i { Some(np) } else { None });
    match np.map(|np| np.head) {
        Some(NpHead::Noun(h, noun)) => Ok((h, noun)),
        Some(NpHead::NonFurniture(name)) => {
            Err(PlanError::NotUnderstood(format!("EditRoom has no {name} category (“{description}”)")))
        }
        Some(NpHead::Opening(kind)) => Err(PlanError::NotUnderstood(format!(
            "“{description}”: a {} is part of the room, not furniture; add or change it in the Inspector",
            kind.name()
        ))),
        _ => Err(PlanError::NotUnderstood(format!("“{description}” names no kind of furniture"))),
    }
}

fn new_category(scene: &Scene, head: Head, noun: &str) -> Result<crate::scene::Category, PlanError> {
    let room = scene.room.room_type;
    head.new_category(room).ok_or_else(|| {
        let allowed: Vec<String> = room.categories().iter().map(|c| c.label()).collect();
        PlanError::Invalid(format!(
            "a {noun} does not belong in a {} (allowed here: {})",
            room.name().replace('_', " "),
            allowed.join(", ")
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ops::template;
    use crate::planner::{Planner, RulesPlanner};
    use crate::scene::{Category, Room, RoomType};

    fn bedroom() -> Scene {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json");
        crate::scene::load(&path).expect("the bundled bedroom")
    }

    /// Every op kind on every object of `scene`, with numbers a template writes exactly.
    fn every_op(scene: &Scene) -> Vec<EditOp> {
        let mut ops = Vec::new();
        let room = scene.room.room_type;
        for o in &scene.objects {
            let target = || o.id.clone();
            for direction in Direction::ALL {
                for distance in [0.35, 1.0, 2.25] {
                    ops.push(EditOp::Translate { target: target(), direction, distance });
                }
            }
            for angle in [90.0, -45.0, 12.5, 180.0, -270.0] {
                ops.push(EditOp::Rotate { target: target(), angle });
            }
            for factor in [1.2, 0.8, 2.0, 0.75, 1.05, 0.5] {
                ops.push(EditOp::Scale { target: target(), factor });
            }
            for &category in room.categories() {
                let description = format!("a modern {}", category.label());
                ops.push(EditOp::Replace { target: target(), category, description });
                for relation in Relation::ALL {
                    let description = format!("a small white {}", category.label());
                    ops.push(EditOp::Add { frame: Default::default(), category, description, relation, reference: target() });
                }
            }
            ops.push(EditOp::Remove { target: target() });
        }
        ops
    }

    #[test]
    fn every_template_of_the_bundled_bedroom_plans_back_to_its_op() {
        let scene = bedroom();
        let planner = RulesPlanner::new();
        let ops = every_op(&scene);
        let kinds: std::collections::BTreeSet<&str> = ops.iter().map(|op| op.kind().name()).collect();
        assert_eq!(kinds.len(), 6, "{kinds:?}");
        for op in &ops {
            let text = template(op, &scene);
            match planner.plan(&scene, &text) {
                Ok(plan) => assert_eq!(plan.ops, [op.clone()], "{text}"),
                Err(e) => panic!("{text}\n  wanted {op:?}\n  got {} {e}", e.kind()),
            }
        }
    }

    fn twin_nightstands() -> Scene {
        let mut s = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0));
        let mk = |id: &str, cat, x: f32, desc: &str| Object {
            id: id.into(),
            category: cat,
            description: desc.into(),
            asset: None,
            position: [x, 0.3, -1.5],
            size: [0.5, 0.6, 0.4],
            yaw: 0.0,
        };
        s.objects.push(mk("double_bed-1", Category::DoubleBed, 0.0, "a wooden double bed"));
        s.objects.push(mk("nightstand-1", Category::Nightstand, -1.3, "a white nightstand"));
        s.objects.push(mk("nightstand-2", Category::Nightstand, 1.3, "a white nightstand"));
        s
    }

    #[test]
    fn the_neighbour_tells_identical_descriptions_apart_and_nothing_is_guessed() {
        let s = twin_nightstands();
        let p = RulesPlanner::new();
        let plan = p.plan(&s, "Remove object : a white nightstand, right of the double bed").unwrap();
        assert_eq!(plan.ops, [EditOp::Remove { target: "nightstand-2".into() }]);
        let plan = p.plan(&s, "remove object: A White Nightstand , left of the double bed.").unwrap();
        assert_eq!(plan.ops, [EditOp::Remove { target: "nightstand-1".into() }]);
        let plan = p.plan(&s, "Rotate object 45 degrees : a white nightstand, left of the bed").unwrap();
        assert_eq!(plan.ops, [EditOp::Rotate { target: "nightstand-1".into(), angle: 45.0 }]);
        match p.plan(&s, "Remove object : a white nightstand") {
            Err(PlanError::Ambiguous { candidates, .. }) => assert_eq!(candidates, ["nightstand-1", "nightstand-2"]),
            other => panic!("{other:?}"),
        }
        // Neither nightstand is in front of the bed.
        let e = p.plan(&s, "Remove object : a white nightstand, in front of the double bed").unwrap_err();
        assert_eq!(e.kind(), "not_found", "{e}");
    }

    #[test]
    fn other_text_is_grounded_as_a_mention() {
        let s = bedroom();
        let p = RulesPlanner::new();
        let plan = p.plan(&s, "Rotate object 30 degrees : the light wood nightstand").unwrap();
        assert_eq!(plan.ops, [EditOp::Rotate { target: "nightstand-2".into(), angle: 30.0 }]);
        let plan = p.plan(&s, "Remove object : the nightstand with a gray and white color scheme").unwrap();
        assert_eq!(plan.ops, [EditOp::Remove { target: "nightstand-1".into() }]);
        let text = "Replace source with target : the bed to a king-size bed with a tufted headboard";
        let plan = p.plan(&s, text).unwrap();
        assert_eq!(
            plan.ops,
            [EditOp::Replace {
                target: "double_bed-1".into(),
                category: Category::DoubleBed,
                description: "a king-size bed with a tufted headboard".into()
            }]
        );
        assert_eq!(p.plan(&s, "Remove object : the nightstand").unwrap_err().kind(), "ambiguous");
        assert_eq!(p.plan(&s, "Remove object : the sofa").unwrap_err().kind(), "not_found");
    }

    #[test]
    fn malformed_templates_say_what_to_write() {
        let s = bedroom();
        let p = RulesPlanner::new();
        for text in [
            "Move object towards the up direction for 0.5 meters : the desk",
            "Rotate object ninety degrees : the desk",
            "Add object : a lamp",
            "Add object : a lamp ; location : beside the desk",
            "Replace source with target : the desk",
            "Add object : a window ; location : left of the desk",
        ] {
            let e = p.plan(&s, text).unwrap_err();
            assert_eq!(e.kind(), "not_understood", "{text}: {e}");
        }
        let e = p.plan(&s, "Add object : a dining table ; location : left of the desk").unwrap_err();
        assert_eq!(e.kind(), "invalid", "{e}");
        let plan = p.plan(&s, "Shrink object by 2 times : the desk").unwrap();
        assert_eq!(plan.ops, [EditOp::Scale { target: "desk-1".into(), factor: 0.5 }]);
        assert!(plan.notes.iter().any(|n| n.contains("0.5")), "{:?}", plan.notes);
        // Not a template: the ordinary planner reads it.
        assert!(plan_is_ordinary(&s, "move the desk 30 cm left"));
    }

    fn plan_is_ordinary(s: &Scene, text: &str) -> bool {
        super::plan(s, text).is_none() && RulesPlanner::new().plan(s, text).is_ok()
    }
}
