//! The chat prompt: conventions, the op schema (docs/FORMATS.md, "The op JSON"), the relation
//! predicates (docs/FORMATS.md, "Relations"), the room's allowed categories, the scene's
//! objects with id, category, position, size, yaw and description, and its doors and windows
//! (docs/FORMATS.md, "Openings") with id, kind, wall, centre, width and the relation that
//! points into the room from them, so an add may name one as its reference.

use crate::planner::openings;
use crate::scene::Scene;
use crate::scene::graph::Relation;

use super::client::ChatMessage;

fn num(x: f32) -> String {
    let s = format!("{x:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

/// The system message for `scene`.
pub fn system(scene: &Scene) -> String {
    let room = scene.room.room_type;
    let cats: Vec<&str> = room.categories().iter().map(|c| c.name()).collect();
    let rels: Vec<&str> = Relation::ALL.iter().map(|r| r.name()).collect();
    let mut objects = String::new();
    for o in &scene.objects {
        objects.push_str(&format!(
            "- id={} category={} position=[{}, {}, {}] size=[{}, {}, {}] yaw={} description={:?}\n",
            o.id,
            o.category.name(),
            num(o.position[0]),
            num(o.position[1]),
            num(o.position[2]),
            num(o.size[0]),
            num(o.size[1]),
            num(o.size[2]),
            num(o.yaw),
            o.description
        ));
    }
    if objects.is_empty() {
        objects.push_str("(no objects)\n");
    }
    let floor = scene.room.floor_polygon();
    let mut doors = String::new();
    for o in &scene.room.openings {
        let Some(s) = o.span(&floor) else { continue };
        let c = s.centre();
        let side = |v: [f32; 2]| openings::relation_toward(openings::direction_of(v), true).name();
        doors.push_str(&format!(
            "- id={} kind={} wall={} ({} wall) centre=[{}, {}] width={} into the room: {}; along its wall: {} or {}\n",
            o.id,
            o.kind.name(),
            o.wall,
            openings::wall_direction(&s).name(),
            num(c[0]),
            num(c[1]),
            num(o.width),
            side(s.inward),
            side(s.along),
            side([-s.along[0], -s.along[1]]),
        ));
    }
    if doors.is_empty() {
        doors.push_str("(none)\n");
    }
    format!(
        r#"You turn a room designer's command into atomic edit operations on a 3D room layout.

Conventions: metres and degrees; y is up; +x is the room's right, -x its left, +z its front, -z its back. Yaw is a rotation about +y, positive = counter-clockwise seen from above (turning left); yaw 0 faces +z, yaw 90 faces +x. "left"/"right"/"front"/"back" in moves always mean room directions.

Operations (JSON objects; use object ids exactly as listed):
{{"op":"translate","target":ID,"direction":"left"|"right"|"front"|"back","distance":METRES}}   (distance > 0, at most 20)
{{"op":"rotate","target":ID,"angle":DEGREES}}   (non-zero, within ±360, counter-clockwise positive)
{{"op":"scale","target":ID,"factor":F}}   (uniform; between 0.05 and 20, not 1; bigger > 1, smaller < 1)
{{"op":"replace","target":ID,"category":CATEGORY,"description":TEXT}}
{{"op":"add","category":CATEGORY,"description":TEXT,"relation":RELATION,"reference":ID,"frame":"room"|"object"}}   (the new object is RELATION the reference; "frame":"object" reads the relation in the reference's own frame: "in front of" is the side it faces, "behind" its back, "left of"/"right of" its sides. Use "object" for in front of / behind / facing / opposite / beside / next to / on each side of a piece with a front (desk, bed, sofa, tv stand, wardrobe, table); leave frame out for room directions)
{{"op":"remove","target":ID}}

CATEGORY is one of: {cats}
RELATION is one of: {rels}
Defaults when the command gives no number: move 0.5 m, rotate 90, bigger 1.2, smaller 0.8.
Several edits in one command become several operations in the order given.

Room: {room_type}, size {sx} x {sz} m, height {sy} m.
Objects:
{objects}
Doors and windows (part of the room: never the target of an operation; an add's reference may be one of these ids):
{doors}
"under the window" or "in front of the window" is the add relation listed as into the room for it; "next to the door" is one of the two along its wall.

Answer with JSON only, no prose: {{"ops":[ ...operations... ]}}.
If a mention fits more than one object, or none, do not guess: answer {{"ambiguous":{{"mention":TEXT,"candidates":[IDS]}}}}."#,
        cats = cats.join(", "),
        rels = rels.join(", "),
        room_type = room.name(),
        sx = num(scene.room.size[0]),
        sy = num(scene.room.size[1]),
        sz = num(scene.room.size[2]),
    )
}

/// The first two messages of a planning conversation.
pub fn messages(scene: &Scene, command: &str) -> Vec<ChatMessage> {
    vec![ChatMessage::system(system(scene)), ChatMessage::user(format!("Command: {command}"))]
}

/// The follow-up after a rejected answer.
pub fn retry(error: &str) -> ChatMessage {
    ChatMessage::user(format!(
        "That answer was rejected: {error}. Answer again with only the JSON object {{\"ops\":[...]}}, using only the listed ids, categories and relations."
    ))
}
