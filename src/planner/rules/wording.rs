//! How the rules planner words numbers and messages.

use crate::planner::PlanError;

/// The examples every "could not read" message ends with.
pub(super) const EXAMPLE: &str = "e.g. “move the bed 30 cm left”, “rotate the chair 90°”, “add a nightstand next to the bed”";

/// "add a window", "replace the bed with a door": doors and windows are part of the room
/// (docs/FORMATS.md, "Openings"), not pieces an op adds.
pub(super) fn opening_not_furniture(text: &str) -> PlanError {
    PlanError::NotUnderstood(format!(
        "“{text}”: doors and windows are part of the room, not furniture; add or change them in the Inspector"
    ))
}

pub(super) fn allowed(room: crate::scene::RoomType) -> String {
    room.categories().iter().map(|c| c.label()).collect::<Vec<_>>().join(", ")
}

pub(super) fn not_in_room(noun: &str, room: crate::scene::RoomType) -> PlanError {
    PlanError::Invalid(format!(
        "a {noun} does not belong in a {} (allowed here: {})",
        room.name().replace('_', " "),
        allowed(room)
    ))
}

pub(super) fn round(x: f32, places: i32) -> f32 {
    let k = 10f32.powi(places);
    (x * k).round() / k
}

/// At most two decimals, no trailing zeros.
pub(super) fn fmt(x: f32) -> String {
    let s = format!("{x:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}
