//! The usability judge's speed (`cargo bench --bench layout`): the median time of one full
//! judgement (collisions, door zones, windows, the walkway grid and every piece's reach) of a
//! 6 × 5 m room with 20 pieces, two doors and a window. The edits ask it for every candidate,
//! so it must stay within 2 ms.

use std::hint::black_box;
use std::time::{Duration, Instant};

use editroom::scene::{Category, Object, Opening, OpeningKind, Room, RoomType, Scene};

fn room() -> Scene {
    let mut r = Room::rectangle(RoomType::LivingRoom, 6.0, 2.8, 5.0);
    let opening = |id: &str, kind, wall, offset, width, height, sill| Opening { id: id.into(), kind, wall, offset, width, height, sill, swing: None, hinge: None };
    r.openings = vec![
        opening("door-1", OpeningKind::Door, 2, 1.5, 0.9, 2.05, 0.0),
        opening("door-2", OpeningKind::Door, 2, 4.5, 0.8, 2.05, 0.0),
        opening("window-1", OpeningKind::Window, 0, 3.0, 1.6, 1.3, 0.9),
    ];
    let mut s = Scene::new(r);
    // Four rows of five pieces with 0.65 m walkways between them; the front strip (the doors'
    // zones) free.
    let kinds = [Category::Armchair, Category::CoffeeTable, Category::Cabinet, Category::Stool, Category::LoungeChair];
    for k in 0..20 {
        let (col, row) = ((k % 5) as f32, (k / 5) as f32);
        let c = kinds[k % 5];
        let yaw = if (k / 5) % 2 == 0 { 0.0 } else { 180.0 };
        s.objects.push(Object { id: format!("{}-{k}", c.name()), category: c, description: String::new(), asset: None, position: [-2.5 + col * 1.25, 0.4, -2.1 + row * 1.05], size: [0.6, 0.8, 0.4], yaw });
    }
    s
}

fn main() {
    let scene = room();
    let v = editroom::layout::judge(&scene);
    println!("layout: 6 × 5 m, {} pieces, {} openings: {} unreachable, walkable {:.0} %", scene.objects.len(), scene.room.openings.len(), v.unreachable.len(), v.walkable * 100.0);
    let runs = std::env::var("EDITROOM_BENCH_RUNS").ok().and_then(|v| v.parse().ok()).unwrap_or(200);
    let mut times: Vec<Duration> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            black_box(editroom::layout::judge(black_box(&scene)));
            t.elapsed()
        })
        .collect();
    times.sort();
    println!("layout judge: median {:.3} ms, p90 {:.3} ms over {runs} runs", times[runs / 2].as_secs_f64() * 1e3, times[runs * 9 / 10].as_secs_f64() * 1e3);
}
