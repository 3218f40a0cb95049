//! Fuzzing as part of the suite: a few thousand mutated inputs per parser (scene JSON, op JSON,
//! planner input, settings and project files, Sweet Home 3D `Home.xml` and whole `.sh3d`
//! homes, OBJ, glTF, PNG/JPEG textures, `.sh3f` archives), mutated by bytes and by what the
//! format is; none may panic, take over the time bound or answer with a multi-line error, and
//! what an accepted input gives must read back. Long campaigns:
//! `cargo run --release --example fuzz -- 100000`.

#[path = "common/fuzz.rs"]
mod fuzz;

use fuzz::{Target, campaign, failed, replay, targets};

#[test]
fn every_parser_survives_mutated_inputs() {
    let inputs: usize = std::env::var("EDITROOM_FUZZ_INPUTS").ok().and_then(|v| v.parse().ok()).unwrap_or(1500);
    let crashes = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-crashes");
    let mut failures = Vec::new();
    for t in targets() {
        let start = std::time::Instant::now();
        match campaign(&t, inputs, 20261217, &crashes) {
            Ok(r) => {
                println!("{}: {} inputs, {} accepted, {} refused, {} failed, slowest {:?} (input {}), {:.1} s {:?}", t.name, r.inputs, r.accepted, r.refused, r.failed, r.slowest, r.slowest_input, start.elapsed().as_secs_f64(), r.counts);
                assert!(r.refused > 0, "{}: mutations that are all accepted test nothing", t.name);
                assert!(r.accepted > 0, "{}: mutations that are all refused test only the first checks", t.name);
                failures.extend(r.found.iter().map(|f| f.describe(t.name)));
            }
            Err(e) => failures.push(e),
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Inputs the fuzzer found, kept as regression files (`tests/data/fuzz`): each must give a
/// one-line error.
#[test]
fn inputs_the_fuzzer_found_stay_fixed() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz");
    // A truncated JPEG whose decoder message ended in a newline.
    let bytes = std::fs::read(dir.join("texture-truncated-jpeg.bin")).unwrap();
    let e = editroom::catalog::texture::decode("t", "t", &bytes, &editroom::catalog::Limits::default()).unwrap_err().to_string();
    assert!(!e.contains('\n') && e.contains("Not enough bytes"), "{e:?}");
    // A command with a line break, quoted in the planner's message.
    use editroom::planner::Planner;
    let command = std::fs::read_to_string(dir.join("planner-newline.txt")).unwrap();
    let scene = editroom::scene::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json")).unwrap();
    let e = editroom::planner::RulesPlanner::new().plan(&scene, &command).unwrap_err().to_string();
    assert!(command.contains('\n') && !e.contains('\n'), "{e:?}");
    // JSON keys with a line break in them, echoed in the error's path or message.
    let read = |f: &str| String::from_utf8_lossy(&std::fs::read(dir.join(f)).unwrap()).into_owned();
    let errors = [
        editroom::scene::io::from_json_str(&read("scene-newline-in-key.json")).unwrap_err().to_string(),
        editroom::ops::parse_ops(&read("ops-newline-in-key.json")).unwrap_err(),
        editroom::project::Project::from_json_str(&read("project-newline-in-key.json")).unwrap_err().to_string(),
    ];
    for e in errors {
        assert!(!e.contains('\n') && e.contains("\\n"), "one line, the newline escaped: {e:?}");
    }
}

/// Every input under `tests/data/fuzz` named after its target (`home_xml-…`, `sh3d-…`) goes
/// through that target as the campaign runs it, read-back included: it must end in a result or
/// a one-line refusal, without a panic, within the time bound.
#[test]
fn saved_inputs_replay_without_failures() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz");
    let targets = targets();
    let mut failures = Vec::new();
    let mut replayed = 0;
    let mut files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    for path in files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let Some(t) = targets.iter().find(|t| name.split_once('-').is_some_and(|(prefix, _)| prefix == t.name)) else { continue };
        replayed += 1;
        if let Err(e) = replay(t, &std::fs::read(&path).unwrap()) {
            failures.push(format!("{name}: {e}"));
        }
    }
    assert!(replayed >= 5, "only {replayed} saved inputs found in {}", dir.display());
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The harness itself: a campaign goes on past failures, tells a read-back mismatch, a panic
/// and a multi-line error apart, shrinks each failing input and saves it; the format-aware
/// mutations make what they promise.
#[test]
fn failures_are_collected_minimized_and_saved() {
    const HOME: &str = "<home><room name='a'><point x='0' y='0'/></room><pieceOfFurniture name='b'/></home>";
    let t = Target::new(
        "toy",
        vec![HOME.as_bytes().to_vec()],
        true,
        Box::new(|b| {
            let s = String::from_utf8_lossy(b);
            if s.matches("<room").count() >= 2 {
                return Err(failed("two rooms"));
            }
            if s.contains("&") {
                panic!("an entity");
            }
            if s.contains("xmlns") {
                return Err("a namespace\non two lines".into());
            }
            if s.starts_with("<home") { Ok(()) } else { Err("not a home".into()) }
        }),
    )
    .aware(|rng| fuzz::xml::mutate_home(rng, &[HOME]).into_bytes());
    let dir = tempfile::tempdir().unwrap();
    let r = campaign(&t, 400, 7, dir.path()).unwrap();
    assert_eq!(r.inputs, 400, "the campaign ran every input past the failures");
    assert!(r.accepted > 0 && r.refused > 0 && r.failed > 0, "{r:?}");
    let found = |kind: &str| r.found.iter().find(|f| f.kind == kind).unwrap_or_else(|| panic!("no {kind} failure in {:#?}", r.found));
    let rooms = found("read-back");
    assert_eq!(rooms.message, "two rooms");
    let saved = std::fs::read(&rooms.saved).unwrap();
    assert_eq!(saved.len(), rooms.minimized);
    assert!(saved.len() <= 12 && String::from_utf8_lossy(&saved).matches("<room").count() == 2, "minimized to {:?}", String::from_utf8_lossy(&saved));
    assert!(found("panic").message.contains("an entity"));
    assert!(found("multi-line").message.contains("a namespace"));
    assert_eq!(r.failed, r.found.iter().map(|f| f.count).sum::<usize>());
}

/// The read-back checks fail when they should: a project that changed, an object 2 mm off.
#[test]
fn read_back_checks_see_a_difference() {
    let p = editroom::project::Project::from_json_str(&String::from_utf8(targets().into_iter().find(|t| t.name == "project").unwrap().seeds[1].clone()).unwrap()).unwrap();
    let mut q = p.clone();
    assert!(fuzz::tree::same(&p, &q).is_ok());
    q.tree.rename(1, Some("renamed".into()));
    assert_eq!(fuzz::tree::same(&p, &q).unwrap_err(), "node 1: its name reads back different");
    let scene = editroom::scene::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json")).unwrap();
    let mut near = scene.clone();
    near.objects[0].position[0] += 0.0005;
    assert!(fuzz::zip_home::same_objects(&scene, &near).is_ok(), "half a millimetre is the same place");
    let mut off = scene.clone();
    off.objects[0].position[0] += 0.002;
    assert!(fuzz::zip_home::same_objects(&scene, &off).unwrap_err().contains("reads back at"));
    off.objects.pop();
    assert!(fuzz::zip_home::same_objects(&scene, &off).unwrap_err().starts_with(&format!("exported {} objects, read back {}", scene.objects.len(), scene.objects.len() - 1)));
}

/// The mutations that know the formats make what they promise, in a few hundred inputs: an
/// element nested in a piece, entities (one holding an element), a prefixed duplicate of an
/// attribute, a flood of attributes, a multi-byte value, a level; a `.sh3d` whose Home.xml is
/// under an alias or twice; a project whose history is a long chain.
#[test]
fn format_aware_mutations_make_what_they_promise() {
    let targets = targets();
    let by = |name: &str| targets.iter().find(|t| t.name == name).unwrap();
    let mut rng = fuzz::Rng::new(3);
    let homes: Vec<String> = (0..600).map(|_| String::from_utf8(by("home_xml").input(&mut rng)).unwrap_or_default()).collect();
    let any = |f: &dyn Fn(&str) -> bool| homes.iter().any(|h| f(h));
    assert!(any(&|h| h.contains("<!ENTITY") && h.contains("'&z")), "an entity referenced in an attribute");
    assert!(any(&|h| h.contains("<!ENTITY z") && h.contains("\"<pieceOfFurniture")), "an entity holding an element");
    assert!(any(&|h| h.contains("xmlns:n='u' n:")), "a namespace and a prefixed attribute");
    assert!(any(&|h| h.contains(" a999='999'")), "an attribute flood");
    assert!(any(&|h| h.contains("'€€'")), "a multi-byte value");
    assert!(any(&|h| h.contains("<level id='L'")), "a level added");
    assert!(any(&|h| h.contains("/></pieceOfFurniture>") || h.contains("><pieceOfFurniture") && h.contains("</pieceOfFurniture>")), "a piece nested in a piece");
    assert!(any(&|h| !h.contains("</home>")), "no </home>");
    let names = |b: &[u8]| fuzz::zip_home::entries_of(b).unwrap_or_default().into_iter().map(|(n, _)| n).collect::<Vec<_>>();
    let zips: Vec<Vec<String>> = (0..600).map(|_| names(&by("sh3d").input(&mut rng))).collect();
    assert!(zips.iter().any(|z| z.iter().any(|n| n == "./Home.xml" || n == "x/../Home.xml" || n == "HOME.XML")), "Home.xml under an alias");
    assert!(zips.iter().any(|z| z.iter().filter(|n| *n == "Home.xml").count() == 2), "two entries named Home.xml");
    let deep = (0..300).any(|_| {
        let v: serde_json::Value = serde_json::from_slice(&by("project").input(&mut rng)).unwrap_or_default();
        v["nodes"].as_array().is_some_and(|n| n.len() >= 200 && (1..n.len()).all(|i| n[i]["parent"] == i - 1))
    });
    assert!(deep, "a chain of 200 nodes or more (up to 1,200 in a debug build, 20,001 in a release one)");
}
