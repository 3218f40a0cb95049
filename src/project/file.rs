//! The project file (`*.editroom`): the whole history tree, the current node, the selection and
//! the camera, as one versioned JSON document (`docs/FORMATS.md`). Loading validates it like a
//! scene file: size limits, the tree's shape, every node's scene, and errors that name the JSON
//! path of the first problem. Nothing in it is executed. Saving is atomic, and a loaded project
//! saves back byte for byte.

use std::path::Path;

use serde_json::{Map, Value, json};

use super::tree::{HistoryTree, Node, NodeInfo};
use crate::render::OrbitCamera;
use crate::scene::io::{self as scene_io, SceneError, kind};

pub const FORMAT: &str = "editroom-project";
pub const VERSION: u64 = 1;
/// Far above any real project (a scene is a few kB) and small enough to read at once.
pub const MAX_PROJECT_BYTES: u64 = 128 * 1024 * 1024;
pub const MAX_NODES: usize = 20_000;
/// Chat lines kept per node (the history keeps no more, so every tree can be saved).
pub use super::tree::MAX_CHAT_LINES;

/// A project as stored: the tree and the view it was left in.
#[derive(Debug, Clone, PartialEq)]
pub struct Project {
    pub tree: HistoryTree,
    pub selection: Option<String>,
    pub camera: Option<OrbitCamera>,
    /// The Sweet Home 3D home the room was imported from (export writes back into it).
    pub sh3d_home: Option<std::path::PathBuf>,
}

#[derive(Debug, thiserror::Error)]
pub enum ProjectError {
    /// The I/O error as text (not a source: an error chain would print it twice).
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("{path}: not a regular file; give the path of a project file")]
    NotAFile { path: String },
    #[error("{path}: file is {size} bytes, larger than the {limit}-byte limit for a project file")]
    TooLarge { path: String, size: u64, limit: u64 },
    #[error("{path}: not saved: the project would be {size} bytes, more than the {limit}-byte limit for a project file (nothing was written)")]
    TooLargeToSave { path: String, size: u64, limit: u64 },
    #[error("not valid JSON: {0}")]
    Syntax(String),
    #[error("{path}: {message}")]
    Invalid { path: String, message: String },
}

pub(super) fn invalid(path: impl Into<String>, message: impl Into<String>) -> ProjectError {
    ProjectError::Invalid { path: scene_io::printable(&path.into()), message: scene_io::printable(&message.into()) }
}

impl Project {
    pub fn new(tree: HistoryTree) -> Project {
        Project { tree, selection: None, camera: None, sh3d_home: None }
    }

    // Reading (`load`, `from_json_str`) is in `load.rs`, the streaming reader.

    /// The project as its file text (pretty JSON, keys in a fixed order).
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(&root_out(self)).expect("a project serialises") + "\n"
    }

    /// Writes the project atomically: a refused or interrupted save leaves the old file. A
    /// project larger than a project file may be is refused (it could not be opened again).
    pub fn save(&self, path: &Path) -> Result<(), ProjectError> {
        write_within(path, &self.to_json_string(), MAX_PROJECT_BYTES)
    }
}

fn write_within(path: &Path, text: &str, limit: u64) -> Result<(), ProjectError> {
    let shown = || scene_io::printable(&path.display().to_string());
    if text.len() as u64 > limit {
        return Err(ProjectError::TooLargeToSave { path: shown(), size: text.len() as u64, limit });
    }
    crate::atomic_file::write_atomic(path, text.as_bytes()).map_err(|e| ProjectError::Io { path: shown(), message: e.to_string() })
}

/// The file's root, serialised in the order of its keys (a JSON object's keys are sorted) with
/// the nodes written one at a time, so saving needs the text and one node's JSON value, not a
/// JSON value of the whole project.
#[derive(serde::Serialize)]
struct RootOut<'a> {
    current: usize,
    format: &'static str,
    nodes: NodesOut<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    sh3d_home: Option<String>,
    version: u64,
    view: Value,
}

struct NodesOut<'a>(&'a [Node]);

impl serde::Serialize for NodesOut<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = s.serialize_seq(Some(self.0.len()))?;
        for n in self.0 {
            seq.serialize_element(&node_value(n))?;
        }
        seq.end()
    }
}

fn root_out(p: &Project) -> RootOut<'_> {
    RootOut {
        current: p.tree.current_id(),
        format: FORMAT,
        nodes: NodesOut(p.tree.nodes()),
        sh3d_home: p.sh3d_home.as_ref().map(|h| h.to_string_lossy().into_owned()),
        version: VERSION,
        view: view_value(p),
    }
}

fn node_value(n: &Node) -> Value {
    let mut m = match serde_json::to_value(&n.info) {
        Ok(Value::Object(m)) => m,
        _ => Map::new(),
    };
    m.insert("parent".into(), json!(n.parent));
    m.insert("name".into(), json!(n.name));
    m.insert("starred".into(), json!(n.starred));
    m.insert("redo_child".into(), json!(n.redo_child));
    m.insert("chat".into(), json!(n.chat));
    m.insert("scene".into(), scene_io::to_value(&n.scene));
    Value::Object(m)
}

fn view_value(p: &Project) -> Value {
    let camera = p.camera.map(|c| {
        let mut v = serde_json::to_value(c).unwrap_or(Value::Null);
        scene_io::shortest_f32(&mut v);
        v
    });
    json!({ "selection": p.selection, "camera": camera })
}

/// The keys each object of the file may have.
pub(super) const ROOT_KEYS: &[&str] = &["format", "version", "current", "view", "nodes", "sh3d_home"];
pub(super) const NODE_KEYS: &[&str] = &["origin", "label", "command", "plan", "seed", "settings", "time", "parent", "name", "starred", "redo_child", "chat", "scene"];
pub(super) const VIEW_KEYS: &[&str] = &["selection", "camera"];

pub(super) fn unknown_field(path: &str, key: &str, allowed: &[&str]) -> ProjectError {
    invalid(format!("{path}.{key}"), format!("unknown field (expected one of {})", allowed.join(", ")))
}

/// A value for a message, cut to 40 characters (a format key may hold anything).
fn short(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 40 { format!("{}…", s.chars().take(40).collect::<String>()) } else { s }
}

/// An optional index field at `path`: null, or a whole number below `below`.
pub(super) fn node_index(v: Option<&Value>, path: &str, below: usize) -> Result<Option<usize>, ProjectError> {
    match v {
        None | Some(Value::Null) => Ok(None),
        Some(Value::Number(n)) => match n.as_u64().and_then(|i| usize::try_from(i).ok()) {
            Some(i) if i < below => Ok(Some(i)),
            _ => Err(invalid(path, format!("expected a node index below {below}, got {n}"))),
        },
        Some(other) => Err(invalid(path, format!("expected a node index or null, got {}", kind(other)))),
    }
}

/// `format`: checked before anything else, so a scene file is told it is one.
pub(super) fn check_format(v: Option<&Value>) -> Result<(), ProjectError> {
    match v {
        Some(Value::String(s)) if s == FORMAT => Ok(()),
        Some(Value::String(s)) if s == "editroom-scene" => Err(invalid("$.format", "this is a scene file (*.room.json): open it as a scene")),
        Some(other) => Err(invalid("$.format", format!("expected \"{FORMAT}\", got {}", short(other)))),
        None => Err(invalid("$.format", format!("missing (expected \"{FORMAT}\")"))),
    }
}

pub(super) fn check_version(v: Option<&Value>) -> Result<(), ProjectError> {
    match v.and_then(Value::as_u64) {
        Some(VERSION) => Ok(()),
        Some(v) => Err(invalid("$.version", format!("unsupported version {v} (this build reads version {VERSION})"))),
        None => Err(invalid("$.version", "missing or not a whole number")),
    }
}

/// Every redo child is an index below `count` (checked once the nodes are counted).
pub(super) fn redo_children_in_range(nodes: &[Node], count: usize) -> Result<(), ProjectError> {
    match nodes.iter().position(|n| n.redo_child.is_some_and(|c| c >= count)) {
        Some(i) => Err(invalid(format!("$.nodes[{i}].redo_child"), format!("expected a node index below {count}, got {}", nodes[i].redo_child.unwrap_or_default()))),
        None => Ok(()),
    }
}

/// Every redo child is a child of its node (the indices are in range).
pub(super) fn redo_children_are_children(nodes: &[Node]) -> Result<(), ProjectError> {
    for (i, n) in nodes.iter().enumerate() {
        if let Some(c) = n.redo_child
            && nodes.get(c).is_none_or(|child| child.parent != Some(i))
        {
            return Err(invalid(format!("$.nodes[{i}].redo_child"), format!("node {c} is not a child of node {i}")));
        }
    }
    Ok(())
}

/// Node `i` from its fields (keys already checked against `NODE_KEYS`); its redo child is
/// checked against the node count later.
pub(super) fn node_from(mut m: Map<String, Value>, i: usize) -> Result<Node, ProjectError> {
    let path = format!("$.nodes[{i}]");
    // Parents come before their children, so the nodes form one tree rooted at node 0.
    let parent = node_index(m.get("parent"), &format!("{path}.parent"), i.max(1))?;
    match (i, parent) {
        (0, Some(_)) => return Err(invalid(format!("{path}.parent"), "the first node is the root and has no parent")),
        (i, None) if i > 0 => return Err(invalid(format!("{path}.parent"), "missing (every node but the first has a parent before it)")),
        _ => {}
    }
    let [name, starred, redo_child, chat, scene, _] = ["name", "starred", "redo_child", "chat", "scene", "parent"].map(|k| m.remove(k));
    let info: NodeInfo = serde_json::from_value(Value::Object(m)).map_err(|e| invalid(path.clone(), e.to_string()))?;
    let name = name_from(name, &path)?;
    let starred = match starred {
        None => false,
        Some(Value::Bool(b)) => b,
        Some(other) => return Err(invalid(format!("{path}.starred"), format!("expected true or false, got {}", kind(&other)))),
    };
    let chat = chat_from(chat, &path)?;
    let scene = scene_from(scene, &path)?;
    let redo_child = node_index(redo_child.as_ref(), &format!("{path}.redo_child"), usize::MAX)?;
    Ok(HistoryTree::node_from_parts(parent, scene, info, name, starred, redo_child, chat))
}

fn name_from(v: Option<Value>, path: &str) -> Result<Option<String>, ProjectError> {
    match v {
        None | Some(Value::Null) => Ok(None),
        Some(Value::String(s)) => Ok(Some(s)),
        Some(other) => Err(invalid(format!("{path}.name"), format!("expected a string or null, got {}", kind(&other)))),
    }
}

fn chat_from(v: Option<Value>, path: &str) -> Result<Vec<String>, ProjectError> {
    match v {
        None => Ok(Vec::new()),
        Some(Value::Array(a)) if a.len() <= MAX_CHAT_LINES => a
            .into_iter()
            .enumerate()
            .map(|(k, l)| match l {
                Value::String(s) => Ok(s),
                _ => Err(invalid(format!("{path}.chat[{k}]"), "expected a string")),
            })
            .collect(),
        Some(Value::Array(a)) => Err(invalid(format!("{path}.chat"), format!("{} lines, more than the limit of {MAX_CHAT_LINES}", a.len()))),
        Some(other) => Err(invalid(format!("{path}.chat"), format!("expected an array of strings, got {}", kind(&other)))),
    }
}

fn scene_from(v: Option<Value>, path: &str) -> Result<crate::scene::Scene, ProjectError> {
    let v = v.ok_or_else(|| invalid(format!("{path}.scene"), "missing"))?;
    scene_io::from_value(&v).map_err(|e| match e {
        SceneError::Invalid { path: p, message } => invalid(format!("{path}.scene{}", p.trim_start_matches('$')), message),
        other => invalid(format!("{path}.scene"), other.to_string()),
    })
}

pub(super) fn sh3d_home_from(v: Option<&Value>) -> Result<Option<std::path::PathBuf>, ProjectError> {
    match v {
        None | Some(Value::Null) => Ok(None),
        Some(Value::String(s)) if !s.is_empty() => Ok(Some(std::path::PathBuf::from(s))),
        Some(other) => Err(invalid("$.sh3d_home", format!("expected the path of a Sweet Home 3D home, got {}", kind(other)))),
    }
}

/// The view's fields (keys already checked against `VIEW_KEYS`), or none.
pub(super) fn view_from(m: Option<Map<String, Value>>) -> Result<(Option<String>, Option<OrbitCamera>), ProjectError> {
    let Some(mut m) = m else { return Ok((None, None)) };
    let selection = match m.remove("selection") {
        None | Some(Value::Null) => None,
        Some(Value::String(s)) => Some(s),
        Some(other) => return Err(invalid("$.view.selection", format!("expected an object id or null, got {}", kind(&other)))),
    };
    let camera = match m.remove("camera") {
        None | Some(Value::Null) => None,
        Some(c) => Some(camera_from(c)?),
    };
    Ok((selection, camera))
}

fn camera_from(c: Value) -> Result<OrbitCamera, ProjectError> {
    let cam: OrbitCamera = serde_json::from_value(c).map_err(|e| invalid("$.view.camera", e.to_string()))?;
    let finite = cam.target.iter().chain([&cam.yaw, &cam.pitch, &cam.distance, &cam.fov_y]).all(|x| x.is_finite());
    if !finite || cam.distance <= 0.0 || cam.fov_y <= 0.0 || cam.fov_y >= std::f32::consts::PI {
        return Err(invalid("$.view.camera", "numbers must be finite, the distance positive and the field of view between 0 and π"));
    }
    Ok(cam)
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::project::tree::Origin;
    use crate::scene::Scene;

    /// A project of three nodes with a chat, a plan, a seed and a name (the loader's tests
    /// read it too).
    pub(in crate::project) fn project() -> Project {
        let s0 = crate::scene::io::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).unwrap();
        let mut t = HistoryTree::new(s0.clone());
        let mut s1 = s0.clone();
        s1.get_mut("desk-1").unwrap().position[2] -= 0.2;
        let mut info = NodeInfo::new(Origin::Chat, "chat: move the desk 20 cm back");
        info.command = Some("move the desk 20 cm back".into());
        info.plan = crate::ops::parse_ops(r#"[{"op":"translate","target":"desk-1","direction":"back","distance":0.2}]"#).unwrap();
        info.seed = Some(7);
        t.commit(s1, info);
        t.note_chat("> move the desk 20 cm back".into());
        t.undo();
        let mut s2 = s0.clone();
        s2.objects.retain(|o| o.id != "stool-1");
        t.commit(s2, NodeInfo::new(Origin::Manual, "delete stool-1"));
        t.rename(2, Some("no stool".into()));
        t.star(1, true);
        Project { tree: t, selection: Some("desk-1".into()), camera: Some(OrbitCamera::default()), sh3d_home: Some("/home/designer/flat.sh3d".into()) }
    }

    #[test]
    fn a_project_saves_loads_and_saves_again_byte_for_byte() {
        let p = project();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("room.editroom");
        p.save(&path).unwrap();
        let first = std::fs::read(&path).unwrap();
        let q = Project::load(&path).unwrap();
        assert_eq!(q.tree.len(), 3);
        assert_eq!(q.tree.current_id(), 2);
        assert_eq!(q.tree.nodes()[1].info, p.tree.nodes()[1].info);
        assert_eq!(q.tree.nodes()[2].title(), "no stool");
        assert!(q.tree.nodes()[1].starred);
        assert_eq!(q.tree.nodes()[1].chat, vec!["> move the desk 20 cm back".to_string()]);
        assert_eq!(q.selection.as_deref(), Some("desk-1"));
        assert_eq!(q.camera, p.camera);
        for (a, b) in p.tree.nodes().iter().zip(q.tree.nodes()) {
            assert_eq!(a.scene, b.scene);
            assert_eq!(a.parent, b.parent);
        }
        q.save(&path).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), first, "byte-identical re-save");
    }

    #[test]
    fn broken_project_files_are_refused_with_the_path_of_the_problem() {
        let good: Value = serde_json::from_str(&project().to_json_string()).unwrap();
        let broken = |f: &dyn Fn(&mut Value)| {
            let mut v = good.clone();
            f(&mut v);
            Project::from_json_str(&v.to_string()).unwrap_err().to_string()
        };
        let cases: Vec<(String, &str)> = vec![
            (broken(&|v| v["format"] = json!("editroom-scene")), "$.format: this is a scene file"),
            (broken(&|v| v["version"] = json!(2)), "$.version: unsupported version 2"),
            (broken(&|v| v["nodes"] = json!([])), "$.nodes: a project has at least one node"),
            (broken(&|v| v["current"] = json!(3)), "$.current: expected a node index below 3"),
            (broken(&|v| v["nodes"][1]["parent"] = json!(1)), "$.nodes[1].parent: expected a node index below 1"),
            (broken(&|v| v["nodes"][0]["parent"] = json!(0)), "$.nodes[0].parent: the first node is the root"),
            (broken(&|v| v["nodes"][2]["parent"] = Value::Null), "$.nodes[2].parent: missing"),
            (broken(&|v| v["nodes"][0]["redo_child"] = json!(0)), "$.nodes[0].redo_child: node 0 is not a child of node 0"),
            (broken(&|v| v["nodes"][1]["scene"]["objects"][2]["size"][0] = json!(-1.0)), "$.nodes[1].scene.objects[2].size"),
            (broken(&|v| v["nodes"][1]["origin"] = json!("magic")), "$.nodes[1]: unknown variant `magic`"),
            (broken(&|v| v["nodes"][1]["plan"][0]["op"] = json!("explode")), "$.nodes[1]:"),
            (broken(&|v| v["nodes"][1]["chat"] = json!([1])), "$.nodes[1].chat[0]: expected a string"),
            (broken(&|v| v["nodes"][1]["surprise"] = json!(1)), "$.nodes[1].surprise: unknown field"),
            (broken(&|v| v["view"]["camera"]["distance"] = json!(-1.0)), "$.view.camera: numbers must be finite"),
            (broken(&|v| v["nodes"] = json!(vec![json!({}); MAX_NODES + 1])), "$.nodes: 20001 nodes, more than the limit"),
        ];
        for (got, want) in &cases {
            assert!(got.starts_with(want), "got {got:?}, want {want:?}");
        }
        assert!(Project::from_json_str("{").unwrap_err().to_string().starts_with("not valid JSON"));
        let dir = tempfile::tempdir().unwrap();
        assert!(matches!(Project::load(dir.path()), Err(ProjectError::NotAFile { .. })));
        // A refused save leaves the old file as it was.
        let path = dir.path().join("p.editroom");
        project().save(&path).unwrap();
        let before = std::fs::read(&path).unwrap();
        assert!(project().save(&dir.path().join("missing-dir/p.editroom")).is_err());
        assert_eq!(std::fs::read(&path).unwrap(), before);
    }

    /// What the file held before saving streamed: one JSON value of the whole project, printed.
    fn whole_value_text(p: &Project) -> String {
        let nodes: Vec<Value> = p.tree.nodes().iter().map(node_value).collect();
        let mut root = json!({ "format": FORMAT, "version": VERSION, "current": p.tree.current_id(), "view": view_value(p), "nodes": nodes });
        if let Some(home) = &p.sh3d_home {
            root["sh3d_home"] = json!(home.to_string_lossy());
        }
        serde_json::to_string_pretty(&root).unwrap() + "\n"
    }

    #[test]
    fn the_streamed_text_is_the_whole_projects_json_value_printed() {
        let mut p = project();
        assert_eq!(p.to_json_string(), whole_value_text(&p));
        p.sh3d_home = None;
        p.camera = None;
        assert_eq!(p.to_json_string(), whole_value_text(&p));
    }

    #[test]
    fn the_format_comes_first_then_unknown_and_repeated_keys_are_refused_where_they_are() {
        let scene = include_str!("../../assets/scenes/bedroom.room.json");
        let v: Value = serde_json::from_str(scene).unwrap();
        let format_last = format!(r#"{{"room": {}, "objects": {}, "version": 1, "format": "editroom-scene"}}"#, v["room"], v["objects"]);
        for text in [scene, format_last.as_str()] {
            let e = Project::from_json_str(text).unwrap_err().to_string();
            assert_eq!(e, "$.format: this is a scene file (*.room.json): open it as a scene");
        }
        let e = Project::from_json_str(r#"{"objects": [], "version": 1}"#).unwrap_err().to_string();
        assert!(e.starts_with("$.format: missing"), "{e}");
        let e = Project::from_json_str(r#"{"objects": [], "version": 1, "format": "editroom-project"}"#).unwrap_err().to_string();
        assert!(e.starts_with("$.objects: unknown field (expected one of format,"), "{e}");
        let text = project().to_json_string();
        let cases = [
            (text.replacen('{', r#"{"junk": [0, 0, 0],"#, 1), "$.junk: unknown field (expected one of format,"),
            (text.replacen("\"selection\"", r#""junk": {}, "selection""#, 1), "$.view.junk: unknown field (expected one of selection, camera)"),
            (text.replacen("\"format\"", r#""version": 1, "format""#, 1), "not valid JSON: the key \"version\" appears twice in one object at line"),
            (text.replacen("\"label\"", r#""label": "x", "label""#, 1), "not valid JSON: the key \"label\" appears twice in one object at line"),
            (text.replacen("\"yaw\"", r#""yaw": 0, "yaw""#, 1), "not valid JSON: the key \"yaw\" appears twice in one object at line"),
            (text.replacen("\"format\": \"editroom-project\"", r#""format": ["x", "y"]"#, 1), "$.format: expected \"editroom-project\", got [\"x\",\"y\"]"),
            (text.clone() + "x", "not valid JSON: trailing characters at line"),
        ];
        for (text, want) in &cases {
            let e = Project::from_json_str(text).unwrap_err().to_string();
            assert!(e.starts_with(want), "got {e:?}, want {want:?}");
        }
    }

    #[test]
    fn a_project_larger_than_a_project_file_may_be_is_not_written() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.editroom");
        project().save(&path).unwrap();
        let before = std::fs::read(&path).unwrap();
        let mut p = project();
        p.selection = Some("stool-1".into());
        let text = p.to_json_string();
        let e = write_within(&path, &text, text.len() as u64 - 1).unwrap_err().to_string();
        let want = format!("{}: not saved: the project would be {} bytes, more than the {}-byte limit for a project file (nothing was written)", path.display(), text.len(), text.len() - 1);
        assert_eq!(e, want);
        assert_eq!(std::fs::read(&path).unwrap(), before, "the old file stays");
        write_within(&path, &text, text.len() as u64).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), text.as_bytes(), "a project at the limit is written");
    }

    // The history caps a node's chat (moved from `tree`, which knows nothing of the file): at
    // what a project file may hold, so the tree saves and opens again.
    #[test]
    fn a_nodes_chat_keeps_what_a_project_file_may_hold() {
        let mut t = HistoryTree::new(Scene::new(crate::scene::Room::rectangle(crate::scene::RoomType::Bedroom, 3.0, 2.5, 3.0)));
        for i in 0..250 {
            t.note_chat(format!("line {i}"));
        }
        let chat = &t.node(0).unwrap().chat;
        assert_eq!((chat.len(), chat[0].as_str(), chat[199].as_str()), (super::super::file::MAX_CHAT_LINES, "line 50", "line 249"));
        let p = crate::project::Project::new(t);
        assert!(crate::project::Project::from_json_str(&p.to_json_string()).is_ok(), "it saves and opens again");
    }
}
