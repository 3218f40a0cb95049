//! Suggests a door and a window for a furnished room file that has none, where a designer
//! would put them (`editroom::layout::fit`): how the bundled and hand-made rooms got theirs.
//!
//!     cargo run --example fit_openings -- ROOM.room.json [--write]
//!
//! Prints the room's `openings` as JSON; `--write` adds them to the file (atomically).

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1).map(std::path::PathBuf::from) else {
        eprintln!("usage: fit_openings ROOM.room.json [--write]");
        std::process::exit(2);
    };
    let mut scene = match editroom::scene::load(&path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let width = if scene.room.room_type == editroom::scene::RoomType::Bedroom { 0.8 } else { 0.9 };
    if scene.room.doors().next().is_none() {
        match editroom::layout::fit::best_door(&scene, "door-1", width) {
            Some(d) => scene.room.openings.push(d),
            None => eprintln!("{}: no place for a door keeps every piece reachable", path.display()),
        }
    }
    if let Some(w) = editroom::layout::fit::best_window(&scene, "window-1", 1.2, 1.3, 0.9) {
        scene.room.openings.push(w);
    }
    println!("{}", serde_json::to_string_pretty(&scene.room.openings).unwrap());
    let v = editroom::layout::judge(&scene);
    eprintln!("{}: blocked {}, covered {}, unreachable {}, walkable {:.0} %", path.display(), v.blocked.len(), v.covered.len(), v.unreachable.len(), v.walkable * 100.0);
    if args.iter().any(|a| a == "--write") {
        if let Err(e) = editroom::scene::save(&path, &scene) {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
