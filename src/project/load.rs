//! Reading a project file as a stream (docs/FORMATS.md, "The project file"), in one pass: the
//! root object key by key and `nodes` one node at a time, each node a small JSON value turned
//! into a [`Node`] and dropped, so loading needs about the text plus the tree in memory, never
//! a JSON value of the whole file. Unknown keys are refused where they are met, before their
//! value is read; every value kept is read under a size budget; a key twice in one object is a
//! syntax error, as `scene::io::unique_keys` reports it. The format is checked first (a scene
//! file is told it is one, even when its `room` or `objects` come before its `format`); the
//! other checks keep their order: unknown keys, the version, the nodes, the current node, the
//! view.

use std::cell::Cell;
use std::fmt;

use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};

use super::file::{self, MAX_NODES, MAX_PROJECT_BYTES, Project, ProjectError};
use crate::read_file::ReadError;
use super::tree::{HistoryTree, Node};

/// Memory a node's JSON may take while it is read (strings by their length, every other value
/// by 32 bytes): twice a scene file's limit (`scene::io::MAX_SCENE_BYTES`), far above any node
/// the app writes (a few kB), and what bounds a node full of unknown data deep in its scene.
pub const MAX_NODE_BYTES: usize = 2 * crate::scene::io::MAX_SCENE_BYTES as usize;
/// The same budget for each of the root's other values.
const MAX_VALUE_BYTES: usize = 1024 * 1024;

impl Project {
    /// Reads and validates a project file (a regular file of at most 128 MB).
    pub fn load(path: &std::path::Path) -> Result<Project, ProjectError> {
        let text = crate::read_file::read_text(path, MAX_PROJECT_BYTES).map_err(|e| match e {
            ReadError::Io { path, message } => ProjectError::Io { path: path.display().to_string(), message },
            ReadError::NotRegular { path, .. } => ProjectError::NotAFile { path: path.display().to_string() },
            ReadError::TooLarge { path, size, limit } => ProjectError::TooLarge { path: path.display().to_string(), size, limit },
        })?;
        Project::from_json_str(&text)
    }

    pub fn from_json_str(text: &str) -> Result<Project, ProjectError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        parse(text)
    }
}

/// Parses and checks project JSON text.
fn parse(text: &str) -> Result<Project, ProjectError> {
    let failure = Cell::new(None);
    let mut de = serde_json::Deserializer::from_str(text);
    let read = RootSeed(&failure).deserialize(&mut de);
    if let Some(e) = failure.take() {
        return Err(e);
    }
    let root = read.and_then(|r| de.end().map(|()| r)).map_err(|e| ProjectError::Syntax(e.to_string()))?;
    root?.finish()
}

/// Where a refusal that ends the reading is kept (serde's own error carries only text).
type Failure = Cell<Option<ProjectError>>;

fn refuse<E: de::Error>(failure: &Failure, e: ProjectError) -> E {
    failure.set(Some(e));
    E::custom("refused")
}

fn twice<E: de::Error>(key: &str) -> E {
    E::custom(format!("the key \"{}\" appears twice in one object", crate::scene::io::printable(key)))
}

fn skip_seq<'de, A: SeqAccess<'de>>(mut seq: A) -> Result<(), A::Error> {
    while seq.next_element::<IgnoredAny>()?.is_some() {}
    Ok(())
}

fn skip_map<'de, A: MapAccess<'de>>(mut map: A) -> Result<(), A::Error> {
    while map.next_entry::<IgnoredAny, IgnoredAny>()?.is_some() {}
    Ok(())
}

/// The visits of scalars, for a visitor that wants an object or an array: each gives
/// `self.wrong(kind)`, with the kind named as `scene::io::kind` names it.
macro_rules! scalars_are_wrong {
    () => {
        fn visit_bool<E: de::Error>(self, _: bool) -> Result<Self::Value, E> {
            Ok(self.wrong("a boolean"))
        }
        fn visit_i64<E: de::Error>(self, _: i64) -> Result<Self::Value, E> {
            Ok(self.wrong("a number"))
        }
        fn visit_u64<E: de::Error>(self, _: u64) -> Result<Self::Value, E> {
            Ok(self.wrong("a number"))
        }
        fn visit_f64<E: de::Error>(self, _: f64) -> Result<Self::Value, E> {
            Ok(self.wrong("a number"))
        }
        fn visit_str<E: de::Error>(self, _: &str) -> Result<Self::Value, E> {
            Ok(self.wrong("a string"))
        }
        fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
            Ok(self.wrong("null"))
        }
    };
}

/// A JSON value read whole, under a budget shared by the values of one node (or one root key).
#[derive(Clone, Copy)]
struct Bounded<'a> {
    left: &'a Cell<usize>,
    limit: usize,
    path: &'a str,
    failure: &'a Failure,
}

impl Bounded<'_> {
    fn charge<E: de::Error>(&self, bytes: usize) -> Result<(), E> {
        let cost = bytes.saturating_add(32);
        let Some(left) = self.left.get().checked_sub(cost) else {
            return Err(refuse(self.failure, file::invalid(self.path, format!("too large: more than {} MiB of data", self.limit >> 20))));
        };
        self.left.set(left);
        Ok(())
    }
}

impl<'de> DeserializeSeed<'de> for Bounded<'_> {
    type Value = Value;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Bounded<'_> {
    type Value = Value;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E: de::Error>(self, b: bool) -> Result<Value, E> {
        self.charge(0).map(|()| Value::Bool(b))
    }
    fn visit_i64<E: de::Error>(self, n: i64) -> Result<Value, E> {
        self.charge(0).map(|()| Value::from(n))
    }
    fn visit_u64<E: de::Error>(self, n: u64) -> Result<Value, E> {
        self.charge(0).map(|()| Value::from(n))
    }
    fn visit_f64<E: de::Error>(self, x: f64) -> Result<Value, E> {
        self.charge(0).map(|()| serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number))
    }
    fn visit_str<E: de::Error>(self, s: &str) -> Result<Value, E> {
        self.charge(s.len()).map(|()| Value::String(s.to_string()))
    }
    fn visit_unit<E: de::Error>(self) -> Result<Value, E> {
        self.charge(0).map(|()| Value::Null)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        self.charge(0)?;
        let mut items = Vec::new();
        while let Some(v) = seq.next_element_seed(self)? {
            items.push(v);
        }
        Ok(Value::Array(items))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        self.charge(0)?;
        let mut m = Map::new();
        while let Some(k) = map.next_key::<String>()? {
            self.charge(k.len())?;
            if m.contains_key(&k) {
                return Err(twice(&k));
            }
            let v = map.next_value_seed(self)?;
            m.insert(k, v);
        }
        Ok(Value::Object(m))
    }
}

/// An object whose keys must be among `allowed`, read into a map of bounded values. An unknown
/// key ends the reading before its value is read; `null` is `None` when `null_ok`.
struct Fields<'a> {
    path: &'a str,
    allowed: &'static [&'static str],
    null_ok: bool,
    budget: usize,
    failure: &'a Failure,
}

type Read<T> = Result<T, ProjectError>;

impl Fields<'_> {
    fn wrong(&self, kind: &str) -> Read<Option<Map<String, Value>>> {
        if kind == "null" && self.null_ok {
            return Ok(None);
        }
        Err(file::invalid(self.path, format!("expected an object, got {kind}")))
    }
}

impl<'de> DeserializeSeed<'de> for Fields<'_> {
    type Value = Read<Option<Map<String, Value>>>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Fields<'_> {
    type Value = Read<Option<Map<String, Value>>>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an object")
    }
    scalars_are_wrong!();
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
        skip_seq(seq)?;
        Ok(self.wrong("an array"))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let left = Cell::new(self.budget);
        let mut m = Map::new();
        while let Some(k) = map.next_key::<String>()? {
            if !self.allowed.contains(&k.as_str()) {
                return Err(refuse(self.failure, file::unknown_field(self.path, &k, self.allowed)));
            }
            if m.contains_key(&k) {
                return Err(twice(&k));
            }
            let path = format!("{}.{k}", self.path);
            let v = map.next_value_seed(Bounded { left: &left, limit: self.budget, path: &path, failure: self.failure })?;
            m.insert(k, v);
        }
        Ok(Ok(Some(m)))
    }
}

/// What `nodes` held: the nodes read, how many there were, and the first refused node (after
/// which the rest are only counted).
#[derive(Default)]
struct Nodes {
    nodes: Vec<Node>,
    count: usize,
    failure: Option<ProjectError>,
    not_an_array: Option<&'static str>,
}

struct NodesSeed<'a>(&'a Failure);

impl<'de> DeserializeSeed<'de> for NodesSeed<'_> {
    type Value = Nodes;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Nodes, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for NodesSeed<'_> {
    type Value = Nodes;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an array of nodes")
    }
    scalars_are_wrong!();
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Nodes, A::Error> {
        skip_map(map)?;
        Ok(self.wrong("an object"))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Nodes, A::Error> {
        let mut out = Nodes::default();
        loop {
            let i = out.count;
            if out.failure.is_none() && i < MAX_NODES {
                match self.node(&mut seq, i)? {
                    None => return Ok(out),
                    Some(Ok(node)) => out.nodes.push(node),
                    Some(Err(e)) => out.failure = Some(e),
                }
            } else if seq.next_element::<IgnoredAny>()?.is_none() {
                return Ok(out);
            } else if i >= MAX_NODES {
                // Over the limit: the nodes read so far are dropped (the file is refused).
                out.nodes = Vec::new();
            }
            out.count += 1;
        }
    }
}

impl NodesSeed<'_> {
    fn wrong(&self, kind: &'static str) -> Nodes {
        Nodes { not_an_array: Some(kind), ..Nodes::default() }
    }

    /// Node `i`, the next element; `None` after the last.
    fn node<'de, A: SeqAccess<'de>>(&self, seq: &mut A, i: usize) -> Result<Option<Read<Node>>, A::Error> {
        let path = format!("$.nodes[{i}]");
        let fields = Fields { path: &path, allowed: file::NODE_KEYS, null_ok: false, budget: MAX_NODE_BYTES, failure: self.0 };
        Ok(seq.next_element_seed(fields)?.map(|m| m.and_then(|m| file::node_from(m.unwrap_or_default(), i))))
    }
}

/// The root object's values as read.
#[derive(Default)]
struct Root {
    format: Option<Value>,
    version: Option<Value>,
    /// A scene file's key met before `format` (a scene file is told it is one, not this).
    unknown: Option<String>,
    nodes: Option<Nodes>,
    current: Option<Value>,
    view: Option<Read<Option<Map<String, Value>>>>,
    sh3d_home: Option<Value>,
}

impl Root {
    /// Whether `key` was read already.
    fn has(&self, key: &str) -> bool {
        match key {
            "format" => self.format.is_some(),
            "version" => self.version.is_some(),
            "nodes" => self.nodes.is_some(),
            "current" => self.current.is_some(),
            "view" => self.view.is_some(),
            "sh3d_home" => self.sh3d_home.is_some(),
            _ => false,
        }
    }

    /// The checks in their order (see the module comment), then the project.
    fn finish(self) -> Result<Project, ProjectError> {
        file::check_format(self.format.as_ref())?;
        if let Some(k) = &self.unknown {
            return Err(file::unknown_field("$", k, file::ROOT_KEYS));
        }
        file::check_version(self.version.as_ref())?;
        let nodes = finish_nodes(self.nodes)?;
        let current = file::node_index(self.current.as_ref(), "$.current", nodes.len())?.ok_or_else(|| file::invalid("$.current", "missing (the index of the checked-out node)"))?;
        let (selection, camera) = file::view_from(self.view.transpose()?.flatten())?;
        let sh3d_home = file::sh3d_home_from(self.sh3d_home.as_ref())?;
        Ok(Project { tree: HistoryTree::from_parts(nodes, current), selection, camera, sh3d_home })
    }
}

fn finish_nodes(read: Option<Nodes>) -> Result<Vec<Node>, ProjectError> {
    let read = read.ok_or_else(|| file::invalid("$.nodes", "missing"))?;
    if let Some(kind) = read.not_an_array {
        return Err(file::invalid("$.nodes", format!("expected an array, got {kind}")));
    }
    match read.count {
        0 => return Err(file::invalid("$.nodes", "a project has at least one node (the room as opened)")),
        n if n > MAX_NODES => return Err(file::invalid("$.nodes", format!("{n} nodes, more than the limit of {MAX_NODES}"))),
        _ => {}
    }
    file::redo_children_in_range(&read.nodes, read.count)?;
    if let Some(e) = read.failure {
        return Err(e);
    }
    file::redo_children_are_children(&read.nodes)?;
    Ok(read.nodes)
}

struct RootSeed<'a>(&'a Failure);

impl RootSeed<'_> {
    fn wrong(&self, kind: &str) -> Read<Root> {
        Err(file::invalid("$", format!("expected an object, got {kind}")))
    }

    fn bounded<'de, A: MapAccess<'de>>(&self, map: &mut A, path: &str) -> Result<Value, A::Error> {
        map.next_value_seed(Bounded { left: &Cell::new(MAX_VALUE_BYTES), limit: MAX_VALUE_BYTES, path, failure: self.0 })
    }

    /// Reads the value of `key` into `root`; an error that no later key can outrank ends the
    /// reading.
    fn entry<'de, A: MapAccess<'de>>(&self, map: &mut A, root: &mut Root, key: String) -> Result<(), A::Error> {
        if root.has(&key) {
            return Err(twice(&key));
        }
        match key.as_str() {
            "format" => {
                let v = self.bounded(map, "$.format")?;
                file::check_format(Some(&v)).map_err(|e| refuse(self.0, e))?;
                if let Some(k) = &root.unknown {
                    return Err(refuse(self.0, file::unknown_field("$", k, file::ROOT_KEYS)));
                }
                root.format = Some(v);
            }
            // Once a key is unknown the file is refused: only `format` may still change why.
            _ if root.unknown.is_some() => {
                map.next_value::<IgnoredAny>()?;
            }
            "version" => root.version = Some(self.bounded(map, "$.version")?),
            "current" => root.current = Some(self.bounded(map, "$.current")?),
            "sh3d_home" => root.sh3d_home = Some(self.bounded(map, "$.sh3d_home")?),
            "nodes" => root.nodes = Some(map.next_value_seed(NodesSeed(self.0))?),
            "view" => root.view = Some(map.next_value_seed(Fields { path: "$.view", allowed: file::VIEW_KEYS, null_ok: true, budget: MAX_VALUE_BYTES, failure: self.0 })?),
            // A scene file's keys: its `format` may follow, and says what the file is.
            "room" | "objects" if root.format.is_none() => {
                map.next_value::<IgnoredAny>()?;
                root.unknown = Some(key);
            }
            _ => return Err(refuse(self.0, file::unknown_field("$", &key, file::ROOT_KEYS))),
        }
        Ok(())
    }
}

impl<'de> DeserializeSeed<'de> for RootSeed<'_> {
    type Value = Read<Root>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for RootSeed<'_> {
    type Value = Read<Root>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a project object")
    }
    scalars_are_wrong!();
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
        skip_seq(seq)?;
        Ok(self.wrong("an array"))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut root = Root::default();
        while let Some(key) = map.next_key::<String>()? {
            self.entry(&mut map, &mut root, key)?;
        }
        Ok(Ok(root))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::{Value, json};

    use super::super::file::tests::project;

    /// Unknown data deep in a node's scene is read no further than a node may hold, and a
    /// root value no further than its own budget.
    #[test]
    fn values_are_read_under_a_budget() {
        let good: Value = serde_json::from_str(&project().to_json_string()).unwrap();
        let junk = json!(vec![0; MAX_NODE_BYTES / 32]);
        let mut v = good.clone();
        v["nodes"][1]["scene"]["objects"][0]["junk"] = junk.clone();
        let e = Project::from_json_str(&v.to_string()).unwrap_err().to_string();
        assert_eq!(e, "$.nodes[1].scene: too large: more than 16 MiB of data");
        let mut v = good.clone();
        v["nodes"][1]["chat"] = json!(vec!["a line"; MAX_NODE_BYTES / 32]);
        let e = Project::from_json_str(&v.to_string()).unwrap_err().to_string();
        assert_eq!(e, "$.nodes[1].chat: too large: more than 16 MiB of data");
        let mut v = good;
        v["sh3d_home"] = json!("x".repeat(2 << 20));
        let e = Project::from_json_str(&v.to_string()).unwrap_err().to_string();
        assert_eq!(e, "$.sh3d_home: too large: more than 1 MiB of data");
        // Just under the node budget is read (and refused for what it is).
        let mut v: Value = serde_json::from_str(&project().to_json_string()).unwrap();
        v["nodes"][1]["chat"] = json!(vec!["a line"; 201]);
        let e = Project::from_json_str(&v.to_string()).unwrap_err().to_string();
        assert_eq!(e, "$.nodes[1].chat: 201 lines, more than the limit of 200");
    }
}
