//! Soak: 200 edits in a row through the app's worker (commands, some with two variants), each
//! result committed to a history tree and every tenth undone, on the real shipped models.
//! Memory growth stays bounded, the last edits are no slower than the first, and nothing is
//! lost: every job ends in one result, the tree holds every node, and the desk, moved left
//! and right in turn, ends where it started.
#![cfg(all(target_os = "linux", feature = "gui"))]

use std::sync::Arc;
use std::time::{Duration, Instant};

use editroom::app::worker::{Event, Job, JobInput, ModelRunner, Worker};
use editroom::model::editor::EditOptions;
use editroom::project::{HistoryTree, NodeInfo, Origin};

/// Resident memory of this process, in MB.
fn rss_mb() -> f64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: f64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096.0 / 1e6
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn two_hundred_edits_in_a_row() {
    let scene = editroom::scene::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json")).unwrap();
    let mut w = Worker::spawn(Box::new(ModelRunner::new(editroom::model::bundle::models_dir())), Arc::new(|| {}));
    let mut tree = HistoryTree::new(scene.clone());
    // Few steps and candidates keep the debug-build suite quick; the work per edit is the same kind.
    let edit = EditOptions { graph_steps: Some(3), layout_steps: Some(3), candidates: 1, ..EditOptions::default() };
    let (mut times, mut rss) = (Vec::new(), Vec::new());
    let mut undone = 0;
    for n in 0..200u64 {
        let text = if n % 2 == 0 { "move the desk 10 cm left" } else { "move the desk 10 cm right" };
        let job = Job { id: 0, revision: tree.revision(), scene: tree.current().clone(), input: JobInput::Command { text: text.into(), selection: None }, seed: n, variants: if n % 25 == 0 { 2 } else { 1 }, edit: edit.clone() };
        let start = Instant::now();
        let id = w.submit(job).unwrap();
        let deadline = Instant::now() + Duration::from_secs(120);
        let done = loop {
            assert!(Instant::now() < deadline, "edit {n} did not end");
            let finals: Vec<Event> = w.poll().into_iter().filter(Event::is_final).collect();
            if let Some(e) = finals.into_iter().next() {
                break e;
            }
            std::thread::sleep(Duration::from_millis(2));
        };
        times.push(start.elapsed().as_secs_f64());
        let Event::Done { job, variants, .. } = done else { panic!("edit {n}: {done:?}") };
        assert_eq!(job, id);
        // Two asked every 25th edit: an exact move has one result whatever the seed, so one comes.
        assert_eq!(variants.len(), 1, "edit {n}");
        assert!(tree.commit(variants[0].scene.clone(), NodeInfo::new(Origin::Chat, text)), "edit {n} changed nothing");
        if n % 10 == 9 {
            // Undo and redo: the tree walks back and forth, losing nothing.
            let here = tree.current().clone();
            let back = tree.undo().cloned();
            assert!(back.is_some_and(|b| b != here), "edit {n}: undo goes back a step");
            assert_eq!(tree.redo(), Some(&here), "edit {n}: redo returns to it");
            undone += 1;
        }
        if n == 19 || n == 199 {
            rss.push(rss_mb());
        }
    }
    assert_eq!(tree.len(), 201, "every edit is a node");
    assert_eq!(undone, 20);
    let (start, end) = (scene.get("desk-1").unwrap().position, tree.current().get("desk-1").unwrap().position);
    assert!((start[0] - end[0]).abs() < 1e-3 && (start[2] - end[2]).abs() < 1e-3, "the desk went back and forth: {start:?} -> {end:?}");
    let (early, late) = (median(times[10..40].to_vec()), median(times[170..200].to_vec()));
    println!("soak: median {:.0} ms per edit early, {:.0} ms late; memory {:.0} MB after 20 edits, {:.0} MB after 200", early * 1e3, late * 1e3, rss[0], rss[1]);
    assert!(late < early * 1.5 + 0.05, "no slowdown: {early:.3} s early, {late:.3} s late");
    assert!(rss[1] - rss[0] < 150.0, "memory growth bounded: {:.0} MB after 20 edits, {:.0} MB after 200", rss[0], rss[1]);
}
