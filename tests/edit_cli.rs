//! Training and editing end to end through the binary, on tiny models trained here (so the
//! test does not depend on the shipped weights): `train graph|layout --size tiny` with a
//! resume, then `edit` with op JSON and with a command, traces, seeds and preserve mode.

use std::path::Path;
use std::process::Command;

fn editroom(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_editroom")).args(args).output().unwrap()
}

fn ok(o: &std::process::Output) -> String {
    assert!(o.status.success(), "stderr: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn train(stage: &str, steps: &str, data: &Path, ckpt: &Path, ship: &Path, extra: &[&str]) -> std::process::Output {
    let vq = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/models");
    let mut args = vec![
        "train", stage, "--room", "bedroom", "--size", "tiny", "--steps", steps, "--batch", "4", "--warmup", "5",
        "--checkpoint-every", "10", "--scenes", "20", "--data", data.to_str().unwrap(), "--out", ckpt.to_str().unwrap(),
        "--ship", ship.to_str().unwrap(), "--vqvae", vq, "--lr", "3e-3",
    ];
    args.extend_from_slice(extra);
    editroom(&args)
}

#[test]
fn train_resume_then_edit() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let ckpt = dir.path().join("ckpt");
    let models = dir.path().join("models");
    let ship = models.join("bedroom");

    // Graph: 20 steps, then resume to 40; the log continues and the loss falls.
    ok(&train("graph", "20", &data, &ckpt, &ship, &[]));
    assert_eq!(read_json(&ckpt.join("graph.state.json"))["step"], 20);
    let resumed = train("graph", "40", &data, &ckpt, &ship, &[]);
    assert!(String::from_utf8_lossy(&resumed.stderr).contains("resuming graph at step 20"), "{}", String::from_utf8_lossy(&resumed.stderr));
    ok(&resumed);
    let log = std::fs::read_to_string(ckpt.join("graph.log.csv")).unwrap();
    let losses: Vec<f64> = log.lines().skip(1).map(|l| l.split(',').nth(1).unwrap().parse().unwrap()).collect();
    assert_eq!(losses.len(), 4, "{log}");
    assert!(losses[3] < losses[0], "graph loss should fall: {losses:?}");
    // Layout: --stop-at 10 of a 20-step schedule, then the rest; the learning rate at step 10
    // is the full schedule's (not annealed to the end), so the two runs are one.
    ok(&train("layout", "20", &data, &ckpt, &ship, &["--stop-at", "10"]));
    assert_eq!(read_json(&ckpt.join("layout.state.json"))["step"], 10);
    ok(&train("layout", "20", &data, &ckpt, &ship, &[]));
    assert_eq!(read_json(&ckpt.join("layout.state.json"))["step"], 20);
    let log = std::fs::read_to_string(ckpt.join("layout.log.csv")).unwrap();
    let lr = |step: &str| -> f64 { log.lines().find(|l| l.starts_with(&format!("{step},"))).unwrap().split(',').nth(5).unwrap().parse().unwrap() };
    assert!(lr("10") > lr("20"), "the schedule runs on past --stop-at: {log}");
    for f in ["graph.safetensors", "graph.json", "layout.safetensors", "layout.json"] {
        assert!(ship.join(f).exists(), "{f} shipped");
    }
    for f in ["vqvae.safetensors", "vqvae.json"] {
        std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models").join(f), models.join(f)).unwrap();
    }

    // Edit with op JSON: untouched objects come out identical, the trace has every step.
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/bedroom.room.json");
    let ops = dir.path().join("ops.json");
    std::fs::write(&ops, r#"[{"op":"translate","target":"desk-1","direction":"left","distance":0.5}]"#).unwrap();
    let out1 = dir.path().join("a.room.json");
    let trace = dir.path().join("trace");
    let m = models.to_str().unwrap();
    let args = |out: &Path| -> Vec<String> {
        ["edit", "--scene", scene, "--ops", ops.to_str().unwrap(), "--out", out.to_str().unwrap(), "--models", m, "--seed", "5", "--steps", "5"]
            .map(String::from)
            .to_vec()
    };
    let mut a1 = args(&out1);
    a1.extend(["--trace".to_string(), trace.to_str().unwrap().to_string()]);
    ok(&editroom(&a1.iter().map(String::as_str).collect::<Vec<_>>()));
    let src = read_json(Path::new(scene));
    let edited = read_json(&out1);
    let by_id = |v: &serde_json::Value, id: &str| v["objects"].as_array().unwrap().iter().find(|o| o["id"] == id).cloned();
    for o in src["objects"].as_array().unwrap() {
        let id = o["id"].as_str().unwrap();
        let e = by_id(&edited, id).unwrap_or_else(|| panic!("{id} lost"));
        if id == "desk-1" {
            assert_eq!((&e["size"], &e["yaw"]), (&o["size"], &o["yaw"]), "a translate keeps size and yaw");
            // Which way and how far: 0.5 m left (−x), or stopped short of an obstacle, never
            // further and never off its line.
            let (x0, z0) = (o["position"][0].as_f64().unwrap(), o["position"][2].as_f64().unwrap());
            let (x1, z1) = (e["position"][0].as_f64().unwrap(), e["position"][2].as_f64().unwrap());
            assert!(x1 - x0 <= -0.05 && x1 - x0 >= -0.52, "moved left by up to 0.5 m: {x0} -> {x1}");
            assert!((z1 - z0).abs() < 1e-4, "and only left: {z0} -> {z1}");
            // The chair stands left of the desk: it stops short of it. Both are turned a
            // quarter (yaw ±90°), so their x extents are their depths: the desk's left edge
            // (x1 − 0.30) stays right of the chair's right edge (1.002 + 0.2475).
            assert!(x1 - 0.30 >= 1.002 + 0.2475 - 1e-3, "the desk at x {x1} runs into the chair");
        } else {
            assert_eq!(&e, o, "{id} must be untouched");
        }
    }
    let steps = std::fs::read_dir(&trace).unwrap().count();
    assert_eq!(steps, 10, "5 graph + 5 layout steps traced");

    // The same seed gives the same scene.
    let out2 = dir.path().join("b.room.json");
    ok(&editroom(&args(&out2).iter().map(String::as_str).collect::<Vec<_>>()));
    assert_eq!(std::fs::read(&out1).unwrap(), std::fs::read(&out2).unwrap());

    // A free move is exact: 30 cm to the front (+z), with nothing in the way, puts the desk at
    // z 0.85 + 0.30 = 1.15 to the centimetre, x, y, size and yaw as they were.
    let free = dir.path().join("free.room.json");
    ok(&editroom(&["edit", "--scene", scene, "--command", "move the desk 30 cm to the front", "--out", free.to_str().unwrap(), "--models", m]));
    let desk = by_id(&read_json(&free), "desk-1").unwrap();
    let p: Vec<f64> = desk["position"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert!((p[0] - 1.9).abs() <= 0.01 && (p[1] - 0.376).abs() <= 0.01 && (p[2] - 1.15).abs() <= 0.01, "desk at {p:?}, not [1.9, 0.376, 1.15]");
    assert_eq!((&desk["size"], desk["yaw"].as_f64()), (&serde_json::json!([1.2, 0.752, 0.6]), Some(-90.0)));

    // A command goes through the planner; remove takes exactly the named object away.
    let out3 = dir.path().join("c.room.json");
    ok(&editroom(&["edit", "--scene", scene, "--command", "remove the stool", "--out", out3.to_str().unwrap(), "--models", m, "--steps", "5"]));
    let removed = read_json(&out3);
    assert_eq!(removed["objects"].as_array().unwrap().len(), src["objects"].as_array().unwrap().len() - 1);
    assert!(by_id(&removed, "stool-1").is_none());

    // A models folder whose config asks for a million nodes is refused, not an abort.
    let huge = dir.path().join("huge-models");
    std::fs::create_dir_all(huge.join("bedroom")).unwrap();
    for f in ["vqvae.safetensors", "vqvae.json"] {
        std::fs::copy(models.join(f), huge.join(f)).unwrap();
    }
    for f in ["graph.safetensors", "layout.json", "layout.safetensors"] {
        std::fs::copy(ship.join(f), huge.join("bedroom").join(f)).unwrap();
    }
    let mut g = read_json(&ship.join("graph.json"));
    g["max_nodes"] = serde_json::json!(1_000_000);
    std::fs::write(huge.join("bedroom/graph.json"), g.to_string()).unwrap();
    let out = editroom(&["edit", "--scene", scene, "--ops", ops.to_str().unwrap(), "--out", dir.path().join("h.room.json").to_str().unwrap(), "--models", huge.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("max_nodes = 1000000 is beyond what this build loads"), "{err}");
    assert_eq!(err.lines().count(), 2, "the ops line, then one error line: {err}");

    // Bad input: an op on a missing object fails cleanly and writes nothing.
    std::fs::write(&ops, r#"[{"op":"remove","target":"piano-9"}]"#).unwrap();
    let out4 = dir.path().join("d.room.json");
    let o = editroom(&args(&out4).iter().map(String::as_str).collect::<Vec<_>>());
    assert!(!o.status.success() && !out4.exists());
    assert!(String::from_utf8_lossy(&o.stderr).contains("piano-9"), "{}", String::from_utf8_lossy(&o.stderr));
}
