//! The evaluation report: per editor, per op kind and overall, the mean of every measure, as a
//! markdown table and as JSON.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::metrics::SceneScores;
use crate::ops::OpKind;

/// One editor's result on one pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairScore {
    pub pair: String,
    pub kind: OpKind,
    /// The editor returned an error; the pair was scored with the source scene as the output.
    pub failed: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Wall time of the edit call, in milliseconds.
    pub ms: f64,
    #[serde(flatten)]
    pub scores: SceneScores,
}

/// Means over the pairs of one op kind (or all of them) for one editor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// An op kind's name, or `overall`.
    pub kind: String,
    pub count: usize,
    pub failed: usize,
    pub iou: Option<f64>,
    /// `None` when any pair lacks it (no similarity supplied).
    pub s_iou: Option<f64>,
    pub symmetric_iou: Option<f64>,
    pub edited_iou: Option<f64>,
    pub untouched_iou: Option<f64>,
    /// Fraction of pairs whose output has a collision the target does not have.
    pub collision_rate: Option<f64>,
    /// Fraction of pairs whose output has an object outside the room the target does not have.
    pub out_of_room_rate: Option<f64>,
    /// Fraction of pairs whose output blocks a door or cuts a piece off where the target does not.
    #[serde(default)]
    pub unusable_rate: Option<f64>,
    /// Median wall time of one edit, in milliseconds.
    pub median_ms: Option<f64>,
    /// Shares of the pairs where the measure applies (see `SceneScores`).
    #[serde(default)]
    pub relation_accuracy: Option<f64>,
    #[serde(default)]
    pub size_plausibility: Option<f64>,
    #[serde(default)]
    pub feasible_accuracy: Option<f64>,
    /// Mean of the pairs' shortfall (translate m, rotate °, scale factor).
    #[serde(default)]
    pub mean_shortfall: Option<f64>,
    /// Shares of the pairs with a door newly blocked, a window newly covered, a piece newly cut
    /// off (`unusable_rate` is the first or the last).
    #[serde(default)]
    pub door_blocked_rate: Option<f64>,
    #[serde(default)]
    pub window_covered_rate: Option<f64>,
    #[serde(default)]
    pub unreachable_rate: Option<f64>,
    /// Adds whose relation holds for the model's own sample, before any fix; and the median
    /// distance (m) from that sample to the written object over adds and replaces.
    #[serde(default)]
    pub proposal_relation_accuracy: Option<f64>,
    #[serde(default)]
    pub median_moved_from_proposal: Option<f64>,
}

fn mean(v: impl Iterator<Item = f64>) -> Option<f64> {
    let (mut s, mut n) = (0.0, 0usize);
    for x in v {
        s += x;
        n += 1;
    }
    (n > 0).then(|| s / n as f64)
}

fn share(v: impl Iterator<Item = bool>) -> Option<f64> {
    mean(v.map(|b| if b { 1.0 } else { 0.0 }))
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 { v[n / 2] } else { (v[n / 2 - 1] + v[n / 2]) / 2.0 })
}

impl Row {
    /// The row of `scores` (already filtered to one kind, or all of them).
    pub fn of(kind: &str, scores: &[&PairScore]) -> Row {
        let rate = |f: fn(&SceneScores) -> bool| mean(scores.iter().map(|p| if f(&p.scores) { 1.0 } else { 0.0 }));
        let s_iou = if scores.iter().all(|p| p.scores.s_iou.is_some()) {
            mean(scores.iter().filter_map(|p| p.scores.s_iou))
        } else {
            None
        };
        Row {
            kind: kind.to_string(),
            count: scores.len(),
            failed: scores.iter().filter(|p| p.failed).count(),
            iou: mean(scores.iter().map(|p| p.scores.iou)),
            s_iou,
            symmetric_iou: mean(scores.iter().map(|p| p.scores.symmetric_iou)),
            edited_iou: mean(scores.iter().filter_map(|p| p.scores.edited_iou)),
            untouched_iou: mean(scores.iter().filter_map(|p| p.scores.untouched_iou)),
            collision_rate: rate(|s| s.collision),
            out_of_room_rate: rate(|s| s.out_of_room),
            unusable_rate: rate(|s| s.unusable),
            median_ms: median(scores.iter().map(|p| p.ms).collect()),
            relation_accuracy: share(scores.iter().filter_map(|p| p.scores.relation_ok)),
            size_plausibility: share(scores.iter().filter_map(|p| p.scores.size_ok)),
            feasible_accuracy: share(scores.iter().filter_map(|p| p.scores.within_tolerance)),
            mean_shortfall: mean(scores.iter().filter_map(|p| p.scores.shortfall)),
            door_blocked_rate: rate(|s| s.door_blocked),
            window_covered_rate: rate(|s| s.window_covered),
            unreachable_rate: rate(|s| s.unreachable),
            proposal_relation_accuracy: share(scores.iter().filter_map(|p| p.scores.proposal_relation_ok)),
            median_moved_from_proposal: median(scores.iter().filter_map(|p| p.scores.moved_from_proposal).collect()),
        }
    }
}

/// One editor's report: a row per op kind (in [`OpKind::ALL`] order, kinds with no pairs left
/// out), then `overall`, and every pair's scores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EditorReport {
    pub editor: String,
    pub rows: Vec<Row>,
    pub pairs: Vec<PairScore>,
}

impl EditorReport {
    pub fn from_scores(editor: String, pairs: Vec<PairScore>) -> EditorReport {
        let mut rows = Vec::new();
        for kind in OpKind::ALL {
            let of: Vec<&PairScore> = pairs.iter().filter(|p| p.kind == kind).collect();
            if !of.is_empty() {
                rows.push(Row::of(kind.name(), &of));
            }
        }
        rows.push(Row::of("overall", &pairs.iter().collect::<Vec<_>>()));
        EditorReport { editor, rows, pairs }
    }

    /// The row of one kind (`translate` …) or `overall`.
    pub fn row(&self, kind: &str) -> Option<&Row> {
        self.rows.iter().find(|r| r.kind == kind)
    }
}

/// The whole evaluation: what was measured on, notes, and one report per editor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    pub format: String,
    /// Settings the run was made with (room type, seed, mode, data folder …), name → value.
    pub settings: BTreeMap<String, String>,
    /// Number of edit pairs every editor ran on.
    pub pairs: usize,
    /// Lines printed above the table (e.g. where S-IOU is absent and why).
    pub notes: Vec<String>,
    pub editors: Vec<EditorReport>,
}

/// The `format` tag of the JSON report.
pub const REPORT_FORMAT: &str = "editroom-eval-1";

fn f3(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{v:.3}"))
}

fn pct(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{:.1}%", v * 100.0))
}

fn ms(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| if v < 10.0 { format!("{v:.3}") } else { format!("{v:.1}") })
}

impl EvalReport {
    pub fn new(pairs: usize, editors: Vec<EditorReport>) -> EvalReport {
        EvalReport { format: REPORT_FORMAT.into(), settings: BTreeMap::new(), pairs, notes: Vec::new(), editors }
    }

    pub fn editor(&self, name: &str) -> Option<&EditorReport> {
        self.editors.iter().find(|e| e.editor == name)
    }

    /// One markdown table, grouped by op kind with a row per editor, then the legend.
    pub fn to_markdown(&self) -> String {
        let mut s = String::from("## Edit evaluation\n\n");
        let names: Vec<&str> = self.editors.iter().map(|e| e.editor.as_str()).collect();
        s += &format!("{} edit pairs; editors: {}.", self.pairs, names.join(", "));
        for (k, v) in &self.settings {
            s += &format!(" {k}: {v};");
        }
        if s.ends_with(';') {
            s.pop();
            s.push('.');
        }
        s += "\n\n";
        for n in &self.notes {
            s += &format!("* {n}\n");
        }
        if !self.notes.is_empty() {
            s += "\n";
        }
        s += "| op | editor | n | failed | IOU | S-IOU | sym. IOU | edited IOU | untouched IOU | relation | proposal relation | moved from proposal | size ok | within tol. | shortfall | collisions | out of room | doors & ways | doors blocked | windows covered | unreachable | ms/edit |\n";
        s += "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
        let mut kinds: Vec<&str> = OpKind::ALL.iter().map(|k| k.name()).collect();
        kinds.push("overall");
        for kind in kinds {
            for e in &self.editors {
                let Some(r) = e.row(kind) else { continue };
                let k = if kind == "overall" { "**overall**".to_string() } else { kind.to_string() };
                s += &format!(
                    "| {k} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                    e.editor,
                    r.count,
                    r.failed,
                    f3(r.iou),
                    f3(r.s_iou),
                    f3(r.symmetric_iou),
                    f3(r.edited_iou),
                    f3(r.untouched_iou),
                    pct(r.relation_accuracy),
                    pct(r.proposal_relation_accuracy),
                    f3(r.median_moved_from_proposal),
                    pct(r.size_plausibility),
                    pct(r.feasible_accuracy),
                    f3(r.mean_shortfall),
                    pct(r.collision_rate),
                    pct(r.out_of_room_rate),
                    pct(r.unusable_rate),
                    pct(r.door_blocked_rate),
                    pct(r.window_covered_rate),
                    pct(r.unreachable_rate),
                    ms(r.median_ms),
                );
            }
        }
        s += "\nIOU, S-IOU: the paper's measures (greedy same-category matching by 3D IOU, mean over \
              target objects; S-IOU weights each match by the clamped cosine of the MiniLM embeddings \
              of the two descriptions). sym. IOU: the same matching over the larger object count. \
              edited IOU: the edited object alone (remove: 1 when it is gone and nothing new \
              appeared). untouched IOU: the objects the op does not name, by id. collisions / out of \
              room: pairs whose output has a collision or an object outside the room that the target \
              does not. doors & ways: pairs whose output blocks a door or leaves a piece no 0.6 m \
              walkway from a door reaches, where the target does not; doors blocked, windows covered, \
              unreachable: the three apart (a window covered by a tall piece). proposal relation: adds whose \
              relation holds for the model's own sample, before any geometric fix; moved from \
              proposal: the median distance (m) from that sample to the written object over adds and \
              replaces (the model only). relation: adds whose relation to the reference holds in the output's scene \
              graph, translates that moved the stated way (within 45°, at least half the distance). \
              size ok: added or replaced objects at a real piece's size or within their class's \
              5th–95th size percentiles. within tol.: translate, rotate and scale pairs whose exact \
              result is free, within 2 cm, 2° and 2 % of it. shortfall: what the output misses of a \
              numeric request (translate m, rotate °, scale factor). ms/edit: median wall time of one edit. \
              `identity` returns the source unchanged; `exact` applies the op geometrically with its \
              true parameters; `placer` applies numeric ops exactly and places adds and replacements \
              by a geometric rule at the class's median size.\n";
        s
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("the report serialises") + "\n"
    }
}
