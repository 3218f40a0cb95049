//! `editroom history` on project files near the 128 MB limit keeps to a bounded peak memory:
//! parsed whole, a valid 115 MB project needed 2.1 GB and one with a large unknown array 2.2 GB
//! (about 15 times the text); they are now read as a stream (src/project/load.rs), the text,
//! the tree and one node at a time. The peak memory of each child is read with `wait4`; this
//! test has a binary of its own because a child's peak counts its parent's (a test beside it
//! holding a parsed graph would show as the child's).

use std::io::Write;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// How a child ran: its exit code, its peak resident memory and its time.
struct Run {
    code: Option<i32>,
    peak_mb: f64,
    secs: f64,
    stderr: String,
}

/// Runs editroom with its output to `out` (and its errors to `out.err`), and reads the child's
/// peak memory from `wait4`. That peak includes this process's own peak (the child runs in
/// this process's memory until it execs), so these tests never hold anything large.
fn editroom_measured(args: &[&str], out: &Path) -> Run {
    let err = out.with_extension("err");
    let start = Instant::now();
    let child = Command::new(env!("CARGO_BIN_EXE_editroom")).args(args).stdout(std::fs::File::create(out).unwrap()).stderr(std::fs::File::create(&err).unwrap()).spawn().unwrap();
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: wait4 writes the status and the usage into what we pass.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    assert_eq!(unsafe { libc::wait4(pid, &mut status, 0, &mut usage) }, pid);
    let secs = start.elapsed().as_secs_f64();
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    Run { code, peak_mb: usage.ru_maxrss as f64 / 1024.0, secs, stderr: std::fs::read_to_string(err).unwrap() }
}

/// A project of `nodes` living rooms in a chain, each node padded with a chat line to
/// `node_bytes`, written node by node. `junk` zeros in an unknown array go where its place
/// says: first in the root (`"root"`), first in node 0 (`"node"`), or in node 0's first object
/// (`"scene"`). Nothing large is held here (a child's peak counts this process's, see
/// `editroom_measured`).
fn write_project(path: &Path, nodes: usize, node_bytes: usize, junk: Option<(&str, usize)>) {
    let scene = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/living_room.room.json")).unwrap();
    let marker = "\"objects\": [\n    {";
    let (before, after) = scene.trim().split_at(scene.find(marker).unwrap() + marker.len());
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let junk_at = |f: &mut std::io::BufWriter<std::fs::File>, place: &str| match junk {
        Some((at, n)) if at == place => write_zeros(f, n),
        _ => {}
    };
    write!(f, "{{").unwrap();
    junk_at(&mut f, "root");
    write!(f, "\n\"current\": {},\n\"format\": \"editroom-project\",\n\"nodes\": [\n", nodes - 1).unwrap();
    for i in 0..nodes {
        let parent = if i == 0 { "null".to_string() } else { (i - 1).to_string() };
        let redo = if i + 1 == nodes { "null".to_string() } else { (i + 1).to_string() };
        let head = "\n  \"chat\": [\"> move the sofa 30 cm left\", \"";
        let tail = format!("\"],\n  \"command\": \"move the sofa 30 cm left\",\n  \"label\": \"chat: move the sofa ({i})\",\n  \"name\": null,\n  \"origin\": \"{}\",\n  \"parent\": {parent},\n  \"redo_child\": {redo},\n  \"scene\": ", if i == 0 { "open" } else { "chat" });
        let end = format!(",\n  \"seed\": 7,\n  \"starred\": false,\n  \"time\": 1765000000\n}}{}\n", if i + 1 == nodes { "" } else { "," });
        let pad = node_bytes.saturating_sub(head.len() + tail.len() + scene.len() + end.len() + 1);
        write!(f, "{{").unwrap();
        if i == 0 {
            junk_at(&mut f, "node");
        }
        write!(f, "{head}{}{tail}{before}", &"sofa-1 moved 0.30 m left. ".repeat(pad / 26 + 1)[..pad]).unwrap();
        if i == 0 {
            junk_at(&mut f, "scene");
        }
        write!(f, "{after}{end}").unwrap();
    }
    write!(f, "],\n\"version\": 1\n}}\n").unwrap();
    f.flush().unwrap();
}

/// `"junk": [0,0,…,0],` with `n` zeros (about 2n bytes), written a megabyte at a time.
fn write_zeros(f: &mut impl Write, n: usize) {
    let chunk = "0,".repeat(1 << 19);
    write!(f, "\"junk\": [").unwrap();
    for _ in 0..(n - 1) / (1 << 19) {
        f.write_all(chunk.as_bytes()).unwrap();
    }
    write!(f, "{}0],", &chunk[..2 * ((n - 1) % (1 << 19))]).unwrap();
}

/// `history` on project files near the 128 MB limit, valid and not, stays under 300 MB (the text,
/// the tree and one node at a time) instead of the 15 times the text a JSON value of the whole
/// file takes.
#[test]
fn history_of_projects_near_the_size_limit_streams() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.editroom");
    let out = dir.path().join("history.txt");
    let file = path.to_str().unwrap();
    write_project(&path, 20_000, 5_750, None);
    let size_mb = std::fs::metadata(&path).unwrap().len() as f64 / 1e6;
    assert!(size_mb > 110.0, "{size_mb} MB");
    let run = editroom_measured(&["history", file], &out);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("20000 nodes, 1 branch(es); current node 19999\n"), "{}", &text[..100]);
    drop(text);
    println!("history, valid {size_mb:.0} MB project: peak {:.0} MB, {:.1} s", run.peak_mb, run.secs);
    assert!(run.peak_mb < 300.0, "history peaked at {:.0} MB on a valid {size_mb:.0} MB project", run.peak_mb);
    let run = editroom_measured(&["history", file, "--json"], &out);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    {
        // Dropped before the next child starts (its peak would count this process's).
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        let nodes = v["nodes"].as_array().unwrap();
        assert_eq!((nodes.len(), &nodes[0]["children"], &nodes[19_999]["children"]), (20_000, &serde_json::json!([1]), &serde_json::json!([])));
    }
    println!("history --json, valid {size_mb:.0} MB project: peak {:.0} MB, {:.1} s", run.peak_mb, run.secs);
    assert!(run.peak_mb < 300.0, "history --json peaked at {:.0} MB on a valid {size_mb:.0} MB project", run.peak_mb);
    let cases = [
        ("root", "$.junk: unknown field (expected one of format,"),
        ("node", "$.nodes[0].junk: unknown field (expected one of origin,"),
        ("scene", "$.nodes[0].scene: too large: more than 16 MiB of data"),
    ];
    for (at, want) in cases {
        write_project(&path, 1, 5_750, Some((at, 60_000_000)));
        let size_mb = std::fs::metadata(&path).unwrap().len() as f64 / 1e6;
        assert!(size_mb > 120.0, "{size_mb} MB");
        let run = editroom_measured(&["history", file], &out);
        assert_eq!(run.code, Some(1), "{at}: {}", run.stderr);
        assert!(run.stderr.starts_with(&format!("error: {want}")), "{at}: {}", run.stderr);
        println!("history, {size_mb:.0} MB project with a large unknown array in the {at}: peak {:.0} MB, {:.1} s", run.peak_mb, run.secs);
        assert!(run.peak_mb < 300.0, "history peaked at {:.0} MB with junk in the {at}", run.peak_mb);
    }
}
