//! The `project` target's mutations that know the project file (docs/FORMATS.md, "The project
//! file"): its history tree made deep (chains of thousands of nodes, up to and past the
//! 20,000-node limit) and wide, parents pointing forward, at themselves, back or out of range,
//! redo children that are not children, duplicate object ids within a node's scene, unknown
//! keys holding big values, a node's scene replaced by another format, chat and labels with
//! odd text. An accepted project is read back: saved (`Project::to_json_string`) and parsed
//! again, it must be the same project.

use serde_json::{Value, json};

use editroom::project::{HistoryTree, NodeInfo, Origin, Project};
use editroom::scene::Scene;

use super::targets::text_of;
use super::{Rng, Target, Verdict, failed};

/// Trees in a release build (the long campaign) go to the node limit and past it; the suite's
/// debug build, 10 to 20 times slower at reading a project, keeps to 1,200 nodes. Either way
/// big trees come from 3 mutations in 100 (each costs as much as thousands of small inputs).
const RELEASE: bool = !cfg!(debug_assertions);

/// The seeds: one step, and a branched tree with a chat node (command, plan, seed, settings),
/// a name, a star, chat lines, a selection, a camera and the home it came from.
pub fn seeds(scene: &Scene) -> Vec<Vec<u8>> {
    let mut t = HistoryTree::new(scene.clone());
    let mut s = scene.clone();
    s.objects.pop();
    t.commit(s, NodeInfo::new(Origin::Manual, "delete"));
    let simple = Project::new(t).to_json_string().into_bytes();

    let mut t = HistoryTree::new(scene.clone());
    t.root_time(1_700_000_000);
    let mut s1 = scene.clone();
    s1.objects[0].position[0] += 0.3;
    let mut info = NodeInfo::new(Origin::Chat, "chat: move the bed 30 cm right");
    info.command = Some("move the bed 30 cm right".into());
    info.plan = editroom::ops::parse_ops(r#"[{"op":"translate","target":"double_bed-1","direction":"right","distance":0.3}]"#).unwrap_or_default();
    info.seed = Some(7);
    info.settings = Some("mode=edit steps=50 candidates=4".into());
    t.commit(s1, info);
    t.note_chat("move the bed 30 cm right".into());
    t.note_chat("Moved double_bed-1 0.30 m right.".into());
    t.undo();
    let mut s2 = scene.clone();
    s2.objects.truncate(2);
    t.commit(s2, NodeInfo::new(Origin::Manual, "delete 3 objects"));
    t.rename(2, Some("two pieces — €".into()));
    t.star(1, true);
    let mut p = Project::new(t);
    p.selection = scene.objects.first().map(|o| o.id.clone());
    p.camera = Some(editroom::render::OrbitCamera { target: [0.0, 1.0, 0.0], yaw: 0.5, pitch: 0.6, distance: 6.0, fov_y: 0.8 });
    p.sh3d_home = Some("/home/designer/flat.sh3d".into());
    vec![simple, p.to_json_string().into_bytes()]
}

fn tiny_scene(scene: &Scene) -> Value {
    let mut s = scene.clone();
    s.objects.truncate(1);
    editroom::scene::io::to_value(&s)
}

fn big_value(rng: &mut Rng) -> Value {
    match rng.below(5) {
        0 => Value::String("x".repeat(1000 + rng.below(200_000))),
        1 => Value::Array((0..1000 + rng.below(20_000)).map(|i| json!(i)).collect()),
        2 => {
            let mut v = json!(1);
            for _ in 0..rng.below(200) {
                v = json!({ "a": v });
            }
            v
        }
        3 => Value::String("\u{1b}[31m\n€\u{0}".repeat(1 + rng.below(1000))),
        _ => json!({ "nodes": [], "format": "editroom-project" }),
    }
}

fn odd_index(rng: &mut Rng, len: usize, i: usize) -> Value {
    match rng.below(11) {
        0 => json!(i + 1),
        1 => json!(i),
        2 => json!(len),
        3 => json!(len + rng.below(1000)),
        4 => json!(-1),
        5 => json!(0.5),
        6 => json!("0"),
        7 => Value::Null,
        8 => json!(true),
        9 => json!(18446744073709551615u64),
        _ => json!(rng.below(len.max(1))),
    }
}

const TEXTS: &[&str] = &["", "a\nb", "\u{1}", "\u{1b}[31mred", "€€", "𝄞", "\r\n", "\u{2028}", "x\u{0}y", " ", "\u{feff}"];

/// One project: one to three tree mutations of a seed, written pretty or compact.
pub fn mutate_project(rng: &mut Rng, seeds: &[Value], scene: &Scene) -> Vec<u8> {
    let mut v = rng.pick(seeds).clone();
    for _ in 0..1 + rng.below(3) {
        mutate_tree(rng, &mut v, scene);
    }
    let big = v["nodes"].as_array().is_some_and(|n| n.len() > 100);
    if big || rng.one_in(2) { serde_json::to_vec(&v).unwrap_or_default() } else { serde_json::to_vec_pretty(&v).unwrap_or_default() }
}

/// A step of a path into a JSON value.
#[derive(Clone, Copy)]
enum Step<'s> {
    K(&'s str),
    I(usize),
}
use Step::{I, K};

/// The value at `path`, when every step exists and is of the right kind (earlier mutations
/// may have made a scene an array or a string).
fn at<'a>(v: &'a mut Value, path: &[Step]) -> Option<&'a mut Value> {
    path.iter().try_fold(v, |v, s| match s {
        K(k) => v.as_object_mut()?.get_mut(*k),
        I(i) => v.as_array_mut()?.get_mut(*i),
    })
}

/// Sets `key` in the object at `path`, when there is one.
fn put(v: &mut Value, path: &[Step], key: &str, value: Value) {
    if let Some(Value::Object(m)) = at(v, path) {
        m.insert(key.to_string(), value);
    }
}

fn mutate_tree(rng: &mut Rng, v: &mut Value, scene: &Scene) {
    let len = v["nodes"].as_array().map_or(0, Vec::len);
    let k = rng.below(len.max(1));
    let node_keys = ["origin", "label", "command", "plan", "seed", "settings", "time", "parent", "name", "starred", "redo_child", "chat", "scene"];
    let mut choice = rng.below(20);
    if choice < 3 && !rng.one_in(5) {
        choice = 3 + rng.below(17);
    }
    match choice {
        // A deep chain, at times right at the node limit or past it.
        0 | 1 => {
            let n = match rng.below(10) {
                0 if RELEASE => *rng.pick(&[19_999, 20_000, 20_001]),
                _ if RELEASE => 1000 + rng.below(4000),
                _ => 200 + rng.below(1000),
            };
            let s = tiny_scene(scene);
            let nodes: Vec<Value> = (0..n)
                .map(|i| {
                    json!({ "origin": if i == 0 { "open" } else { "manual" }, "label": format!("step {i}"), "time": i, "parent": if i == 0 { Value::Null } else { json!(i - 1) },
                            "name": null, "starred": false, "redo_child": if i + 1 < n { json!(i + 1) } else { Value::Null }, "chat": [], "scene": s })
                })
                .collect();
            put(v, &[], "nodes", Value::Array(nodes));
            put(v, &[], "current", json!(if rng.one_in(2) { n - 1 } else { rng.below(n) }));
        }
        // A wide tree: every node a child of the root.
        2 => {
            let n = if RELEASE { 100 + rng.below(3000) } else { 50 + rng.below(500) };
            let s = tiny_scene(scene);
            let mut nodes = vec![json!({ "origin": "open", "label": "open", "time": 0, "parent": null, "scene": s })];
            nodes.extend((1..n).map(|i| json!({ "origin": "chat", "label": format!("variant {i}"), "time": i, "parent": 0, "scene": s, "chat": ["€"] })));
            put(v, &[], "nodes", Value::Array(nodes));
            put(v, &[], "current", json!(rng.below(n)));
        }
        // Duplicate object ids within a node's scene.
        3 => {
            let Some(objects) = at(v, &[K("nodes"), I(k), K("scene"), K("objects")]).and_then(Value::as_array_mut) else { return };
            if objects.is_empty() {
                return;
            }
            let i = rng.below(objects.len());
            if rng.one_in(2) || objects.len() < 2 {
                let copy = objects[i].clone();
                objects.push(copy);
            } else {
                let other = objects[(i + 1) % objects.len()]["id"].clone();
                objects[i]["id"] = other;
            }
        }
        // Parents forward, at themselves, back, out of range, of the wrong type.
        4 | 5 => put(v, &[K("nodes"), I(k)], "parent", odd_index(rng, len, k)),
        // Redo children that are not children.
        6 => put(v, &[K("nodes"), I(k)], "redo_child", odd_index(rng, len, k)),
        7 => put(v, &[], "current", odd_index(rng, len, k)),
        // Unknown keys holding big values, anywhere.
        8 => {
            let key = *rng.pick(&["x", "extra", "__proto__", "", "scene ", "Parent", "\u{1}"]);
            let value = big_value(rng);
            let path: &[Step] = match rng.below(5) {
                0 => &[],
                1 => &[K("nodes"), I(k)],
                2 => &[K("view")],
                3 => &[K("nodes"), I(k), K("scene")],
                _ => &[K("nodes"), I(k), K("scene"), K("room")],
            };
            put(v, path, key, value);
        }
        // A node's scene replaced by another format.
        9 => {
            let whole = v.clone();
            let s = editroom::scene::io::to_json_string(scene);
            let replaced = match rng.below(7) {
                0 => whole,
                1 => Value::String(s),
                2 => json!([{ "op": "remove", "target": "stool-1" }]),
                3 => Value::String(super::xml::LEVELS_HOME_XML.to_string()),
                4 => Value::Null,
                5 => {
                    let mut t = tiny_scene(scene);
                    t["format"] = json!("editroom-project");
                    t
                }
                _ => json!({}),
            };
            put(v, &[K("nodes"), I(k)], "scene", replaced);
        }
        // Chat at the line limit and past it; long and odd lines.
        10 => {
            let n = *rng.pick(&[200, 201, 1, 0, 5000]);
            // Long lines, but not thousands of them (the input stays a few megabytes).
            let line = if rng.one_in(2) || n > 201 { rng.pick(TEXTS).to_string() } else { "x".repeat(1 + rng.below(20_000)) };
            put(v, &[K("nodes"), I(k)], "chat", if rng.one_in(8) { json!([1, null]) } else { Value::Array(vec![Value::String(line); n]) });
        }
        // Labels, names, commands, settings with line breaks, control and multi-byte text.
        11 => {
            let key = *rng.pick(&["label", "name", "command", "settings"]);
            let t = rng.pick(TEXTS).to_string();
            put(v, &[K("nodes"), I(k)], key, if rng.one_in(6) { json!(7) } else { Value::String(format!("{t}move{t}")) });
        }
        12 => put(v, &[K("nodes"), I(k)], "time", rng.pick(&[json!(-1), json!(1e20), json!(1.5), json!("now"), json!(u64::MAX), json!(null)]).clone()),
        // Plans: an unknown op, fields missing, too many ops.
        13 => {
            let plan = match rng.below(3) {
                0 => json!([{ "op": "teleport", "target": "desk-1" }]),
                1 => json!([{ "op": "translate" }]),
                _ => Value::Array(vec![json!({ "op": "remove", "target": "stool-1" }); 33 + rng.below(100)]),
            };
            put(v, &[K("nodes"), I(k)], "plan", plan);
        }
        // The view: odd cameras and selections.
        14 => {
            if rng.one_in(2) {
                let x = rng.pick(&[json!(1e39), json!(-1.0), json!(0), json!("1"), json!(null), json!(3.2)]).clone();
                let field = *rng.pick(&["yaw", "pitch", "distance", "fov_y", "target"]);
                if !v["view"].is_object() {
                    put(v, &[], "view", json!({}));
                }
                if !v["view"]["camera"].is_object() {
                    put(v, &[K("view")], "camera", json!({ "target": [0, 1, 0], "yaw": 0.5, "pitch": 0.6, "distance": 6, "fov_y": 0.8 }));
                }
                put(v, &[K("view"), K("camera")], field, x);
            } else {
                if !v["view"].is_object() {
                    put(v, &[], "view", json!({}));
                }
                put(v, &[K("view")], "selection", rng.pick(&[json!("no-such-object"), json!(3), json!(""), json!("a\nb")]).clone());
            }
        }
        15 => put(v, &[], "sh3d_home", rng.pick(&[json!(""), json!("a\nb.sh3d"), json!("x".repeat(5000)), json!(1), json!([])]).clone()),
        16 => put(v, &[K("nodes"), I(k)], "origin", rng.pick(&[json!("open"), json!("chat"), json!("unknown"), json!(null), json!(0)]).clone()),
        // A key removed.
        17 => {
            if let Some(Value::Object(m)) = at(v, &[K("nodes"), I(k)]) {
                m.remove(*rng.pick(&node_keys));
            }
        }
        // Nodes swapped, reversed or copied.
        18 => {
            let Some(nodes) = at(v, &[K("nodes")]).and_then(Value::as_array_mut) else { return };
            match rng.below(3) {
                0 if nodes.len() > 1 => {
                    let (j, last) = (rng.below(nodes.len()), nodes.len() - 1);
                    nodes.swap(k.min(last), j);
                }
                1 => nodes.reverse(),
                _ => {
                    if let Some(n) = nodes.get(k).cloned() {
                        nodes.push(n);
                    }
                }
            }
        }
        _ => {
            let key = *rng.pick(&["version", "format"]);
            put(v, &[], key, rng.pick(&[json!(2), json!(0), json!("1"), json!("editroom-scene"), json!(null)]).clone());
        }
    }
}

/// Two projects are the same: every node's parent, scene, record, name, star, redo child and
/// chat, the current node and the view (not the process-unique revisions).
pub fn same(a: &Project, b: &Project) -> Result<(), String> {
    let (na, nb) = (a.tree.nodes(), b.tree.nodes());
    if na.len() != nb.len() {
        return Err(format!("{} nodes, read back {}", na.len(), nb.len()));
    }
    for (i, (x, y)) in na.iter().zip(nb).enumerate() {
        let fields = [
            ("parent", x.parent == y.parent),
            ("scene", x.scene == y.scene),
            ("info", x.info == y.info),
            ("name", x.name == y.name),
            ("starred", x.starred == y.starred),
            ("redo_child", x.redo_child == y.redo_child),
            ("chat", x.chat == y.chat),
        ];
        if let Some((f, _)) = fields.iter().find(|(_, same)| !same) {
            return Err(format!("node {i}: its {f} reads back different"));
        }
    }
    if a.tree.current_id() != b.tree.current_id() || a.selection != b.selection || a.camera != b.camera || a.sh3d_home != b.sh3d_home {
        return Err("the current node or the view reads back different".into());
    }
    Ok(())
}

pub fn target(scene: &Scene) -> Target {
    let seeds = seeds(scene);
    let values: Vec<Value> = seeds.iter().map(|s| serde_json::from_slice(s).expect("a project seed is JSON")).collect();
    let scene = scene.clone();
    Target::new(
        "project",
        seeds,
        true,
        Box::new(|b| {
            let p = Project::from_json_str(text_of(b)?).map_err(|e| e.to_string())?;
            super::parsed();
            let saved = p.to_json_string();
            let again = Project::from_json_str(&saved).map_err(|e| failed(format!("an accepted project, saved, does not open again: {e}")))?;
            same(&p, &again).map_err(|e| Verdict::Failed(format!("an accepted project, saved and opened again: {e}")))?;
            if again.to_json_string() != saved {
                return Err(failed("an accepted project saved twice gives two texts"));
            }
            Ok(())
        }),
    )
    .aware(move |rng| mutate_project(rng, &values, &scene))
}
