//! The branching edit history: every applied edit is a node holding its scene and where it
//! came from; a new edit from an older node starts a branch and keeps the old one. Undo goes to
//! the parent, redo to the child visited last. Nodes are never deleted, so a node's index is its
//! id for the life of the project. Pure data: the app draws it, the project file stores it.

use std::sync::atomic::{AtomicU64, Ordering};

use serde::{Deserialize, Serialize};

use crate::ops::EditOp;
use crate::scene::Scene;

/// Revision ids are unique in the process, across projects: a job started on one node or
/// project is never mistaken for current in another.
static NEXT_REVISION: AtomicU64 = AtomicU64::new(1);

/// Chat lines kept per node: the history drops older ones and a project file holds no more.
pub const MAX_CHAT_LINES: usize = 200;

fn next_revision() -> u64 {
    NEXT_REVISION.fetch_add(1, Ordering::Relaxed)
}

/// Where a node came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    /// The scene as opened or imported (the root).
    Open,
    /// A chat command carried out by the models.
    Chat,
    /// A manual edit (drag, inspector, Delete, catalog add).
    Manual,
}

/// What a node records besides its scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NodeInfo {
    pub origin: Origin,
    /// A short description ("move desk-1", "chat: move the bed 30 cm left").
    pub label: String,
    /// The chat command, for chat nodes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command: Option<String>,
    /// The planned ops, for chat nodes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub plan: Vec<EditOp>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// The editor settings the result was made with (mode, steps, candidates), as given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settings: Option<String>,
    /// Seconds since the Unix epoch.
    pub time: u64,
}

impl NodeInfo {
    pub fn new(origin: Origin, label: impl Into<String>) -> NodeInfo {
        NodeInfo { origin, label: label.into(), command: None, plan: Vec::new(), seed: None, settings: None, time: now() }
    }
}

/// Seconds since the Unix epoch (0 if the clock is before it).
pub fn now() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0)
}

#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub parent: Option<usize>,
    pub scene: Scene,
    pub info: NodeInfo,
    /// A name the designer gave it.
    pub name: Option<String>,
    pub starred: bool,
    /// The child redo goes to (the one visited last).
    pub redo_child: Option<usize>,
    /// The chat messages that led to this node (as text), shown while its branch is checked out.
    pub chat: Vec<String>,
    revision: u64,
}

impl Node {
    /// The designer's name, else the label.
    pub fn title(&self) -> &str {
        self.name.as_deref().unwrap_or(&self.info.label)
    }

    /// A process-unique id of this node (jobs carry the one they started from).
    pub fn revision(&self) -> u64 {
        self.revision
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct HistoryTree {
    nodes: Vec<Node>,
    current: usize,
}

impl HistoryTree {
    /// A tree of one node, the scene as opened.
    pub fn new(initial: Scene) -> HistoryTree {
        let root = Node { parent: None, scene: initial, info: NodeInfo::new(Origin::Open, "open"), name: None, starred: false, redo_child: None, chat: Vec::new(), revision: next_revision() };
        HistoryTree { nodes: vec![root], current: 0 }
    }

    /// Sets when the root was made (tests that compare bytes across processes).
    pub fn root_time(&mut self, t: u64) {
        self.nodes[0].info.time = t;
    }

    /// A tree from stored nodes (the project file checks the shape first).
    pub(crate) fn from_parts(mut nodes: Vec<Node>, current: usize) -> HistoryTree {
        for n in &mut nodes {
            n.revision = next_revision();
        }
        HistoryTree { nodes, current }
    }

    pub(crate) fn node_from_parts(parent: Option<usize>, scene: Scene, info: NodeInfo, name: Option<String>, starred: bool, redo_child: Option<usize>, chat: Vec<String>) -> Node {
        Node { parent, scene, info, name, starred, redo_child, chat, revision: 0 }
    }

    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    pub fn node(&self, id: usize) -> Option<&Node> {
        self.nodes.get(id)
    }

    /// The checked-out node's index.
    pub fn current_id(&self) -> usize {
        self.current
    }

    pub fn current_node(&self) -> &Node {
        &self.nodes[self.current]
    }

    pub fn current(&self) -> &Scene {
        &self.nodes[self.current].scene
    }

    pub fn revision(&self) -> u64 {
        self.nodes[self.current].revision
    }

    /// Nodes in all (the status file's `entries`).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        false
    }

    /// Nodes without children: one per branch (the status file's `branches`).
    pub fn branches(&self) -> usize {
        let mut has_child = vec![false; self.nodes.len()];
        for p in self.nodes.iter().filter_map(|n| n.parent) {
            has_child[p] = true;
        }
        has_child.iter().filter(|&&c| !c).count()
    }

    /// The children of `id`, oldest first.
    pub fn children(&self, id: usize) -> Vec<usize> {
        (0..self.nodes.len()).filter(|&i| self.nodes[i].parent == Some(id)).collect()
    }

    /// The nodes from the root to `id`.
    pub fn path_to(&self, id: usize) -> Vec<usize> {
        let mut path = Vec::new();
        let mut at = Some(id.min(self.nodes.len() - 1));
        while let Some(i) = at {
            path.push(i);
            at = self.nodes[i].parent;
        }
        path.reverse();
        path
    }

    /// Every node's children, oldest first, in one pass over the nodes.
    pub fn child_lists(&self) -> Vec<Vec<usize>> {
        let mut children = vec![Vec::new(); self.nodes.len()];
        for (i, n) in self.nodes.iter().enumerate() {
            if let Some(p) = n.parent {
                children[p].push(i);
            }
        }
        children
    }

    /// Every node in depth-first order (children oldest first) with its depth: a branch is
    /// listed under the node it branched from.
    pub fn depth_first(&self) -> Vec<(usize, usize)> {
        // The child lists in one pass (the history panel asks every frame).
        let children = self.child_lists();
        let mut out = Vec::with_capacity(self.nodes.len());
        let mut stack = vec![(0usize, 0usize)];
        while let Some((id, depth)) = stack.pop() {
            out.push((id, depth));
            for &c in children[id].iter().rev() {
                stack.push((c, depth + 1));
            }
        }
        out
    }

    /// Records `scene` as a new child of the current node and checks it out (a branch when the
    /// current node already has children). A scene equal to the current one is not recorded.
    pub fn commit(&mut self, scene: Scene, info: NodeInfo) -> bool {
        if &scene == self.current() {
            return false;
        }
        let parent = self.current;
        self.nodes.push(Node { parent: Some(parent), scene, info, name: None, starred: false, redo_child: None, chat: Vec::new(), revision: next_revision() });
        self.current = self.nodes.len() - 1;
        self.nodes[parent].redo_child = Some(self.current);
        true
    }

    /// Makes `id` the current node; its parent remembers the way back down for redo.
    pub fn checkout(&mut self, id: usize) -> bool {
        if id >= self.nodes.len() {
            return false;
        }
        for w in self.path_to(id).windows(2) {
            self.nodes[w[0]].redo_child = Some(w[1]);
        }
        self.current = id;
        true
    }

    pub fn can_undo(&self) -> bool {
        self.nodes[self.current].parent.is_some()
    }

    pub fn can_redo(&self) -> bool {
        self.redo_target().is_some()
    }

    fn redo_target(&self) -> Option<usize> {
        self.nodes[self.current].redo_child.or_else(|| self.children(self.current).last().copied())
    }

    /// The label of the step undo would revert.
    pub fn undo_label(&self) -> Option<&str> {
        self.can_undo().then(|| self.nodes[self.current].info.label.as_str())
    }

    pub fn redo_label(&self) -> Option<&str> {
        self.redo_target().map(|c| self.nodes[c].info.label.as_str())
    }

    /// Goes to the parent; the scene there.
    pub fn undo(&mut self) -> Option<&Scene> {
        let parent = self.nodes[self.current].parent?;
        self.nodes[parent].redo_child = Some(self.current);
        self.current = parent;
        Some(self.current())
    }

    /// Goes to the child visited last (or the newest).
    pub fn redo(&mut self) -> Option<&Scene> {
        self.current = self.redo_target()?;
        Some(self.current())
    }

    pub fn rename(&mut self, id: usize, name: Option<String>) -> bool {
        let Some(n) = self.nodes.get_mut(id) else { return false };
        n.name = name.map(|s| s.trim().to_string()).filter(|s| !s.is_empty());
        true
    }

    pub fn star(&mut self, id: usize, starred: bool) -> bool {
        let Some(n) = self.nodes.get_mut(id) else { return false };
        n.starred = starred;
        true
    }

    /// Appends a chat message to the current node, keeping its last `MAX_CHAT_LINES` (what a
    /// project file may hold per node, so that every project written can be opened again).
    pub fn note_chat(&mut self, text: String) {
        let chat = &mut self.nodes[self.current].chat;
        chat.push(text);
        if chat.len() > MAX_CHAT_LINES {
            chat.drain(..chat.len() - MAX_CHAT_LINES);
        }
    }

    /// The chat of the checked-out branch: every message from the root to the current node.
    pub fn branch_chat(&self) -> Vec<String> {
        self.path_to(self.current).into_iter().flat_map(|i| self.nodes[i].chat.iter().cloned()).collect()
    }
}

/// The tree for scripts: every node's id, parent, label, name, star, command, seed, object
/// count and children, and the current node.
pub fn summary_json(t: &HistoryTree) -> serde_json::Value {
    // The child lists in one pass: asking each node's children is quadratic (20 s for 20,000).
    let children = t.child_lists();
    let nodes: Vec<serde_json::Value> = t
        .nodes()
        .iter()
        .enumerate()
        .map(|(i, n)| {
            serde_json::json!({
                "id": i, "parent": n.parent, "origin": n.info.origin, "label": n.info.label, "name": n.name, "starred": n.starred,
                "command": n.info.command, "seed": n.info.seed, "time": n.info.time, "objects": n.scene.objects.len(), "children": children[i],
            })
        })
        .collect();
    serde_json::json!({ "current": t.current_id(), "branches": t.branches(), "nodes": nodes })
}

/// Characters of a label, name or command printed by [`summary_text`] (the rest is `…`).
pub const MAX_PRINTED_CHARS: usize = 200;
/// Levels of indentation [`summary_text`] prints; a deeper node prints its depth as a number.
pub const MAX_PRINTED_DEPTH: usize = 32;

/// Text from the file for one line of a listing: control characters escaped, at most
/// `MAX_PRINTED_CHARS` characters.
fn printed(s: &str) -> String {
    let s = crate::scene::io::printable(s);
    match s.char_indices().nth(MAX_PRINTED_CHARS) {
        Some((cut, _)) => format!("{}…", &s[..cut]),
        None => s,
    }
}

/// The indentation of a node `depth` levels down: two spaces a level, at most
/// `MAX_PRINTED_DEPTH` levels, then `[depth N] `.
fn indent(depth: usize) -> String {
    if depth <= MAX_PRINTED_DEPTH { "  ".repeat(depth) } else { format!("{}[depth {depth}] ", "  ".repeat(MAX_PRINTED_DEPTH)) }
}

/// The tree as indented text, one node per line, the current one marked with `>`. What the
/// file says is printed escaped and cut (as `--json` escapes it), so a label cannot add lines
/// or drive the terminal, and a deep chain cannot print megabytes of indentation.
pub fn summary_text(t: &HistoryTree) -> String {
    let mut out = format!("{} nodes, {} branch(es); current node {}\n", t.len(), t.branches(), t.current_id());
    for (id, depth) in t.depth_first() {
        let n = &t.nodes()[id];
        let mark = if id == t.current_id() { ">" } else { " " };
        let star = if n.starred { " *" } else { "" };
        let command = n.info.command.as_deref().map(|c| format!("  \"{}\"", printed(c))).unwrap_or_default();
        out.push_str(&format!("{mark} {}{id} {}{star}{command}\n", indent(depth), printed(n.title())));
    }
    out
}

/// How one object differs between two versions of a room.
#[derive(Debug, Clone, PartialEq)]
pub enum Difference {
    Added(String),
    Removed(String),
    /// Moved on the floor (m), turned (degrees, signed, in (−180, 180]), scaled (the linear factor a scale op
    /// would give: the cube root of the volume ratio),
    /// and whether its class or description changed.
    Changed { id: String, moved: f32, turned: f32, scaled: f32, replaced: bool },
}

impl Difference {
    pub fn id(&self) -> &str {
        match self {
            Difference::Added(id) | Difference::Removed(id) | Difference::Changed { id, .. } => id,
        }
    }

    /// "desk-1 moved 0.40 m, rotated 90°".
    pub fn describe(&self) -> String {
        match self {
            Difference::Added(id) => format!("{id} added"),
            Difference::Removed(id) => format!("{id} removed"),
            Difference::Changed { id, moved, turned, scaled, replaced } => {
                let mut parts = Vec::new();
                if *replaced {
                    parts.push("replaced".to_string());
                }
                if *moved >= 0.005 {
                    parts.push(format!("moved {moved:.2} m"));
                }
                if turned.abs() >= 0.5 {
                    parts.push(format!("rotated {turned:.0}°"));
                }
                if (scaled - 1.0).abs() >= 0.005 {
                    parts.push(format!("scaled ×{scaled:.2}"));
                }
                if parts.is_empty() {
                    parts.push("raised or lowered".into());
                }
                format!("{id} {}", parts.join(", "))
            }
        }
    }
}

/// What differs from `a` to `b`, by object id (a's order, then objects only `b` has).
pub fn compare(a: &Scene, b: &Scene) -> Vec<Difference> {
    let mut out = Vec::new();
    for o in &a.objects {
        match b.get(&o.id) {
            None => out.push(Difference::Removed(o.id.clone())),
            Some(p) if p != o => {
                let moved = ((p.position[0] - o.position[0]).powi(2) + (p.position[2] - o.position[2]).powi(2)).sqrt();
                let turned = crate::ops::wrap_degrees(p.yaw - o.yaw);
                let vol = |s: [f32; 3]| s[0] * s[1] * s[2];
                let scaled = (vol(p.size) / vol(o.size).max(1e-9)).cbrt();
                let replaced = p.category != o.category || p.description != o.description || p.asset != o.asset;
                out.push(Difference::Changed { id: o.id.clone(), moved, turned, scaled, replaced });
            }
            Some(_) => {}
        }
    }
    for p in &b.objects {
        if a.get(&p.id).is_none() {
            out.push(Difference::Added(p.id.clone()));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bedroom() -> Scene {
        crate::scene::io::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).unwrap()
    }

    fn moved(s: &Scene, id: &str, dx: f32) -> Scene {
        let mut s = s.clone();
        s.get_mut(id).unwrap().position[0] += dx;
        s
    }

    fn info(label: &str) -> NodeInfo {
        NodeInfo::new(Origin::Manual, label)
    }

    #[test]
    fn a_commit_from_an_older_node_is_a_branch_and_redo_follows_the_last_visited_child() {
        let s0 = bedroom();
        let mut t = HistoryTree::new(s0.clone());
        let s1 = moved(&s0, "desk-1", 0.1);
        let s2 = moved(&s1, "desk-1", 0.1);
        assert!(t.commit(s1.clone(), info("a")));
        assert!(t.commit(s2.clone(), info("b")));
        assert!(!t.commit(s2.clone(), info("same")), "an unchanged scene is no node");
        assert_eq!(t.undo(), Some(&s1));
        assert_eq!(t.undo(), Some(&s0));
        assert!(t.undo().is_none());
        // A new edit from the root: a second branch; the first is kept.
        let s3 = moved(&s0, "stool-1", -0.2);
        assert!(t.commit(s3.clone(), info("c")));
        assert_eq!((t.len(), t.branches()), (4, 2));
        assert_eq!(t.children(0), vec![1, 3]);
        assert_eq!(t.node(3).unwrap().parent, Some(0));
        // Redo from the root follows the branch visited last (c), not the first one.
        t.undo();
        assert_eq!(t.redo_label(), Some("c"));
        assert_eq!(t.redo(), Some(&s3));
        // Checking out b makes redo from the root go down to a, then b.
        assert!(t.checkout(2));
        assert_eq!(t.current(), &s2);
        t.undo();
        t.undo();
        assert_eq!(t.redo(), Some(&s1));
        assert_eq!(t.redo(), Some(&s2));
        assert!(!t.can_redo());
        assert!(!t.checkout(9));
        assert_eq!(t.path_to(2), vec![0, 1, 2]);
        assert_eq!(t.depth_first(), vec![(0, 0), (1, 1), (2, 2), (3, 1)], "a branch is listed under the node it left");
        let text = summary_text(&t);
        assert!(text.starts_with("4 nodes, 2 branch(es); current node 2\n") && text.contains(">     2 b\n"), "{text}");
        let revisions: std::collections::HashSet<u64> = t.nodes().iter().map(|n| n.revision()).collect();
        assert_eq!(revisions.len(), 4, "every node its own revision");
    }

    #[test]
    fn rename_star_chat_and_compare() {
        let s0 = bedroom();
        let mut t = HistoryTree::new(s0.clone());
        t.note_chat("> move the desk".into());
        let mut s1 = moved(&s0, "desk-1", 0.4);
        s1.get_mut("chair-1").unwrap().yaw += 90.0;
        let wardrobe = s1.objects.iter_mut().find(|o| o.id != "desk-1" && o.id != "chair-1" && o.id != "stool-1").unwrap();
        let scaled_id = wardrobe.id.clone();
        wardrobe.size = wardrobe.size.map(|v| v * 0.9);
        s1.objects.retain(|o| o.id != "stool-1");
        let mut extra = s1.objects[0].clone();
        extra.id = "nightstand-3".into();
        s1.objects.push(extra);
        t.commit(s1.clone(), info("edit"));
        t.note_chat("desk-1 moved".into());
        assert!(t.rename(1, Some("  desk by the window ".into())));
        assert_eq!(t.node(1).unwrap().title(), "desk by the window");
        assert!(t.rename(1, Some("   ".into())));
        assert_eq!(t.node(1).unwrap().title(), "edit", "an empty name falls back to the label");
        assert!(t.star(1, true) && t.node(1).unwrap().starred);
        assert_eq!(t.branch_chat(), vec!["> move the desk".to_string(), "desk-1 moved".to_string()]);
        t.undo();
        assert_eq!(t.branch_chat(), vec!["> move the desk".to_string()], "the chat follows the branch");
        let d = compare(&s0, &s1);
        let text: Vec<String> = d.iter().map(Difference::describe).collect();
        assert_eq!(text.len(), 5, "{text:?}");
        assert!(text.contains(&format!("{scaled_id} scaled ×0.90")), "the linear factor, as a scale op gives it: {text:?}");
        assert!(text.contains(&"desk-1 moved 0.40 m".to_string()), "{text:?}");
        assert!(text.iter().any(|t| t.starts_with("chair-1 rotated 90°")), "{text:?}");
        assert!(text.contains(&"stool-1 removed".to_string()) && text.contains(&"nightstand-3 added".to_string()), "{text:?}");
        assert!(compare(&s0, &s0).is_empty());
    }

    /// A label, a name or a command from the file cannot add lines, drive the terminal or print
    /// megabytes; a deep chain prints at most `MAX_PRINTED_DEPTH` levels of indentation.
    #[test]
    fn the_text_listing_escapes_cuts_and_bounds_what_the_file_says() {
        let room = Scene::new(crate::scene::Room::rectangle(crate::scene::RoomType::Bedroom, 3.0, 2.5, 3.0));
        let node = |parent: Option<usize>, label: &str| HistoryTree::node_from_parts(parent, room.clone(), info(label), None, false, None, Vec::new());
        let mut nodes = vec![node(None, "open\n> 7 FAKE NODE *")];
        nodes.extend((1..5000).map(|i| node(Some(i - 1), "step")));
        let mut t = HistoryTree::from_parts(nodes, 4999);
        t.nodes[1].info.label = "\u{1b}[2J".into();
        t.nodes[2].info.command = Some("x".repeat(10_000));
        t.rename(3, Some("a\rb".into()));
        let text = summary_text(&t);
        assert_eq!(text.lines().count(), 5001, "one line a node");
        assert!(!text.contains('\u{1b}') && !text.contains('\r'), "no control character");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[1], "  0 open\\n> 7 FAKE NODE *");
        assert_eq!(lines[2], "    1 \\u{1b}[2J");
        assert_eq!(lines[3], format!("      2 step  \"{}…\"", "x".repeat(MAX_PRINTED_CHARS)));
        assert_eq!(lines[4], "        3 a\\rb");
        assert_eq!(lines[33], format!("  {}32 step", "  ".repeat(32)));
        assert_eq!(lines[34], format!("  {}[depth 33] 33 step", "  ".repeat(32)));
        assert_eq!(lines[5000], format!("> {}[depth 4999] 4999 step", "  ".repeat(32)));
        assert!(text.len() < 500_000, "{} bytes for 5,000 nodes", text.len());
    }
}
