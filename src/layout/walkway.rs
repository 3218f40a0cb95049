//! Walkways: can a person walk from a door to every piece? The floor is rasterised on a 5 cm
//! grid; each cell knows its clearance (the distance to the nearest wall or floor piece, up to
//! a cap) and the two nearest obstacles. A widest-path search from the door zones (Dijkstra
//! on the bottleneck clearance) then gives, for every cell, the widest walkway that reaches it,
//! and, where that is under 0.6 m, the narrow place and what closes it. (PhyScene, CVPR 2024,
//! grows footprints and counts connected free floor; it passes no door. We start from doors.)

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::scene::collision::{point_in_polygon, polygon_distance, segment_distance};
use crate::scene::{Category, Object, Scene};

/// Grid step (m).
pub const CELL: f32 = 0.05;
/// The narrowest walkway (m): 24 in, a major path in HUD's Manual of Acceptable Practices.
pub const WALKWAY: f32 = 0.6;
/// A person's half-width: cells with this much clearance are walkable.
const HALF: f32 = WALKWAY / 2.0;
/// Clearances are computed up to this distance (m); anything wider is wide enough.
const CAP: f32 = WALKWAY;
/// Pieces whose bottom is at least this high are walked under (pendant lamps, wall shelves).
pub const WALKED_UNDER: f32 = 1.0;
/// The most cells a grid may have (a 100 × 100 m room at 5 cm is 4 M; we coarsen instead).
const MAX_CELLS: usize = 400_000;

/// What a walkway can run into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Obstacle {
    /// An object, by index.
    Piece(usize),
    /// A stretch of the floor edge `wall` (doors leave gaps in it).
    Wall(usize),
}

/// A piece stands on the floor (it must be reachable) unless it hangs high enough to walk under.
pub fn on_floor(o: &Object) -> bool {
    !o.category.is_lamp() && o.bottom() < WALKED_UNDER
}

/// Chairs and stools are pulled out and pushed aside in use: walkways pass them, and a
/// person reaches them from any side.
pub fn is_light_seat(c: Category) -> bool {
    use Category::*;
    matches!(c, Chair | DiningChair | DressingChair | Stool | ChineseChair)
}

/// A floor piece walkways must go around (every floor piece but a light seat).
pub fn blocks_walkways(o: &Object) -> bool {
    on_floor(o) && !is_light_seat(o.category)
}

/// A piece this close to another (m) may serve it: who reaches a desk's chair reaches the
/// desk, who reaches the bed reaches its nightstand.
const SERVES: f32 = 0.35;

/// How near a piece of class `server` must stand to one of class `served` to give access to
/// it (m), if it can: a desk's chair, a nightstand's bed, and a sofa's or armchair's coffee
/// table (designers leave 0.35–0.45 m between them: one steps in sideways along the table).
fn serves(server: Category, served: Category) -> Option<f32> {
    use Category::*;
    let seat = matches!(served, Sofa | Armchair | LoungeChair | ChaiseLongueSofa | LShapedSofa | LazySofa | LoveseatSofa | MultiSeatSofa);
    match served {
        Nightstand if matches!(server, DoubleBed | SingleBed | KidsBed) => Some(SERVES),
        Desk | DressingTable | Table | DiningTable | CoffeeTable | ConsoleTable if is_light_seat(server) => Some(SERVES),
        _ if seat && matches!(server, CoffeeTable | Table | RoundEndTable) => Some(WALKWAY),
        _ => None,
    }
}

/// The sides a piece is used from, in its own frame: unit directions `[x, z]` (front is +z).
pub fn access_sides(c: Category) -> &'static [[f32; 2]] {
    use Category::*;
    const FRONT: &[[f32; 2]] = &[[0.0, 1.0]];
    const LONG_SIDES: &[[f32; 2]] = &[[1.0, 0.0], [-1.0, 0.0]];
    const ANY: &[[f32; 2]] = &[[0.0, 1.0], [0.0, -1.0], [1.0, 0.0], [-1.0, 0.0]];
    match c {
        DoubleBed | SingleBed | KidsBed => LONG_SIDES,
        Table | CoffeeTable | DiningTable | ConsoleTable | CornerSideTable | RoundEndTable => ANY,
        c if is_light_seat(c) => ANY,
        _ => FRONT,
    }
}

/// One segment that blocks walking: a piece's footprint edge or a wall stretch.
struct Segment {
    a: [f32; 2],
    b: [f32; 2],
    owner: Obstacle,
}

/// The grid and the widest walkways from the doors.
pub struct Walkways {
    origin: [f32; 2],
    step: f32,
    nx: usize,
    nz: usize,
    inside: Vec<bool>,
    /// Distance to the nearest obstacle (capped), and the nearest two obstacles.
    clearance: Vec<f32>,
    nearest: Vec<[Option<Obstacle>; 2]>,
    /// The distance to the second nearest.
    second: Vec<f32>,
    /// The widest walkway's clearance from a door to each cell (−1: not reached), and the cell
    /// it came from.
    best: Vec<f32>,
    from: Vec<u32>,
    pub doors: usize,
}

impl Walkways {
    /// Rasterises the room and runs the search from every door's zone.
    pub fn compute(scene: &Scene) -> Walkways {
        let floor = scene.room.floor_polygon();
        let (lo, hi) = bounds(&floor);
        let mut step = CELL;
        while (((hi[0] - lo[0]) / step).ceil() * ((hi[1] - lo[1]) / step).ceil()) as usize > MAX_CELLS {
            step *= 2.0;
        }
        let (nx, nz) = ((((hi[0] - lo[0]) / step).ceil() as usize).max(1), (((hi[1] - lo[1]) / step).ceil() as usize).max(1));
        let mut w = Walkways {
            origin: lo,
            step,
            nx,
            nz,
            inside: vec![false; nx * nz],
            clearance: vec![CAP; nx * nz],
            nearest: vec![[None, None]; nx * nz],
            second: vec![CAP; nx * nz],
            best: vec![-1.0; nx * nz],
            from: vec![u32::MAX; nx * nz],
            doors: scene.room.doors().count(),
        };
        for k in 0..nx * nz {
            w.inside[k] = point_in_polygon(w.centre(k), &floor);
        }
        for s in segments(scene, &floor) {
            w.rasterise(&s);
        }
        for (i, o) in scene.objects.iter().enumerate().filter(|(_, o)| blocks_walkways(o)) {
            w.rasterise_piece(i, o);
        }
        w.search(scene, &floor);
        w
    }

    fn centre(&self, k: usize) -> [f32; 2] {
        let (i, j) = (k % self.nx, k / self.nx);
        [self.origin[0] + (i as f32 + 0.5) * self.step, self.origin[1] + (j as f32 + 0.5) * self.step]
    }

    /// The cells whose centres fall in the axis-aligned box `lo..hi`.
    fn cells_in(&self, lo: [f32; 2], hi: [f32; 2]) -> impl Iterator<Item = usize> + '_ {
        let range = |l: f32, h: f32, o: f32, n: usize| {
            let a = (((l - o) / self.step - 0.5).ceil().max(0.0)) as usize;
            let b = (((h - o) / self.step - 0.5).floor().min(n as f32 - 1.0)).max(-1.0);
            a..(b + 1.0) as usize
        };
        let (xs, zs) = (range(lo[0], hi[0], self.origin[0], self.nx), range(lo[1], hi[1], self.origin[1], self.nz));
        zs.flat_map(move |j| xs.clone().map(move |i| j * self.nx + i))
    }

    /// Lowers the clearance of the cells near one segment (a footprint's inside has clearance 0).
    fn rasterise(&mut self, s: &Segment) {
        let lo = [s.a[0].min(s.b[0]) - CAP, s.a[1].min(s.b[1]) - CAP];
        let hi = [s.a[0].max(s.b[0]) + CAP, s.a[1].max(s.b[1]) + CAP];
        let cells: Vec<usize> = self.cells_in(lo, hi).filter(|&k| self.inside[k]).collect();
        for k in cells {
            let d = segment_distance(self.centre(k), s.a, s.b);
            self.note(k, d, s.owner);
        }
    }

    /// Lowers the clearance of the cells near a footprint (0 inside it).
    fn rasterise_piece(&mut self, i: usize, o: &Object) {
        let f = o.footprint();
        let (lo, hi) = bounds(&f);
        let cells: Vec<usize> = self.cells_in([lo[0] - CAP, lo[1] - CAP], [hi[0] + CAP, hi[1] + CAP]).filter(|&k| self.inside[k]).collect();
        let (hx, hz) = (o.size[0] / 2.0, o.size[2] / 2.0);
        for k in cells {
            // In the piece's frame the footprint is the box |x| ≤ hx, |z| ≤ hz.
            let l = o.world_to_local_xz(self.centre(k));
            let d = (l[0].abs() - hx).max(0.0).hypot((l[1].abs() - hz).max(0.0));
            self.note(k, d, Obstacle::Piece(i));
        }
    }

    /// Keeps the nearest two distinct obstacles of cell `k` (one obstacle may come in several
    /// segments: a wall split by a door).
    fn note(&mut self, k: usize, d: f32, owner: Obstacle) {
        if d >= CAP {
            return;
        }
        let (n, second) = (&mut self.nearest[k], &mut self.second[k]);
        if n[0] == Some(owner) {
            self.clearance[k] = self.clearance[k].min(d);
        } else if d < self.clearance[k] {
            (n[1], *second) = (n[0], self.clearance[k]);
            n[0] = Some(owner);
            self.clearance[k] = d;
        } else if n[1] == Some(owner) || d < *second {
            n[1] = Some(owner);
            *second = second.min(d);
        }
    }

    /// Widest paths from the door zones (a max-min Dijkstra over 4-neighbours).
    fn search(&mut self, scene: &Scene, floor: &[[f32; 2]]) {
        #[derive(PartialEq)]
        struct Item(f32, usize);
        impl Eq for Item {}
        impl PartialOrd for Item {
            fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
                Some(self.cmp(o))
            }
        }
        impl Ord for Item {
            fn cmp(&self, o: &Self) -> Ordering {
                self.0.total_cmp(&o.0).then(o.1.cmp(&self.1))
            }
        }
        let mut heap = BinaryHeap::new();
        for zone in scene.room.doors().filter_map(|d| d.door_zone(floor)) {
            let (lo, hi) = bounds(&zone);
            let seeds: Vec<usize> = self.cells_in(lo, hi).filter(|&k| self.inside[k] && point_in_polygon(self.centre(k), &zone)).collect();
            for k in seeds {
                if self.clearance[k] > self.best[k] {
                    self.best[k] = self.clearance[k];
                    heap.push(Item(self.clearance[k], k));
                }
            }
        }
        while let Some(Item(b, k)) = heap.pop() {
            if b < self.best[k] {
                continue;
            }
            let (i, j) = (k % self.nx, k / self.nx);
            let neighbours = [(i > 0).then(|| k - 1), (i + 1 < self.nx).then(|| k + 1), (j > 0).then(|| k - self.nx), (j + 1 < self.nz).then(|| k + self.nx)];
            for n in neighbours.into_iter().flatten() {
                let v = b.min(self.clearance[n]);
                if self.inside[n] && v > self.best[n] {
                    self.best[n] = v;
                    self.from[n] = k as u32;
                    heap.push(Item(v, n));
                }
            }
        }
    }

    /// Whether a person can stand on cell `k`: a walkway's half-width clear around it, reached
    /// from a door (when there is one).
    fn is_walkable(&self, k: usize) -> bool {
        self.inside[k] && self.clearance[k] >= HALF && (self.doors == 0 || self.best[k] >= HALF)
    }

    /// The share of the floor a person can stand on (reached from a door, when there is one).
    pub fn walkable(&self) -> f32 {
        let inside = self.inside.iter().filter(|&&x| x).count();
        let free = (0..self.inside.len()).filter(|&k| self.is_walkable(k)).count();
        if inside == 0 { 0.0 } else { free as f32 / inside as f32 }
    }

    /// The floor a person can stand on (the cells [`Walkways::walkable`] counts) as
    /// rectangles `[lo, hi]` on `(x, z)`: each a run of such cells along x in one grid row.
    pub fn walkable_rects(&self) -> impl Iterator<Item = [[f32; 2]; 2]> + '_ {
        (0..self.nz).flat_map(move |j| {
            let row = j * self.nx;
            let starts = (0..self.nx).filter(move |&i| self.is_walkable(row + i) && (i == 0 || !self.is_walkable(row + i - 1)));
            starts.map(move |i0| {
                let i1 = (i0..self.nx).find(|&i| !self.is_walkable(row + i)).unwrap_or(self.nx);
                let (x0, z0) = (self.origin[0] + i0 as f32 * self.step, self.origin[1] + j as f32 * self.step);
                [[x0, z0], [self.origin[0] + i1 as f32 * self.step, z0 + self.step]]
            })
        })
    }

    /// The cells from which object `i` is used: a band just over half a walkway out from each
    /// of its access sides, along the side's length.
    fn access_cells(&self, o: &Object) -> Vec<usize> {
        let (hx, hz) = (o.size[0] / 2.0, o.size[2] / 2.0);
        let reach = hx.max(hz) + HALF + 2.0 * self.step;
        let lo = [o.position[0] - reach, o.position[2] - reach];
        let hi = [o.position[0] + reach, o.position[2] + reach];
        let sides = access_sides(o.category);
        self.cells_in(lo, hi)
            .filter(|&k| self.inside[k])
            .filter(|&k| {
                let l = o.world_to_local_xz(self.centre(k));
                sides.iter().any(|s| {
                    let (out, across, half_out, half_across) = if s[0] == 0.0 { (l[1] * s[1], l[0], hz, hx) } else { (l[0] * s[0], l[1], hx, hz) };
                    let d = out - half_out;
                    d >= HALF - 1e-4 && d <= HALF + 1.5 * self.step && across.abs() <= half_across
                })
            })
            .collect()
    }

    /// How object `i` is reached: `Ok(width)` of the widest walkway to it (≥ 0.6 m), or why
    /// not. A desk or table is also reached through a seat that serves it.
    pub fn reach(&self, scene: &Scene, i: usize) -> Result<f32, Blocked> {
        let direct = self.reach_sides(scene, i);
        let c = scene.objects[i].category;
        if direct.is_ok() {
            return direct;
        }
        let near = |j: usize| serves(scene.objects[j].category, c).zip(gap(scene, Obstacle::Piece(i), Obstacle::Piece(j))).is_some_and(|(max, g)| g <= max);
        let served = (0..scene.objects.len()).filter(|&j| j != i && near(j)).find_map(|j| self.reach_sides(scene, j).ok());
        served.map_or(direct, Ok)
    }

    fn reach_sides(&self, scene: &Scene, i: usize) -> Result<f32, Blocked> {
        let o = &scene.objects[i];
        let cells = self.access_cells(o);
        let Some(&best) = cells.iter().max_by(|&&a, &&b| self.best[a].total_cmp(&self.best[b])) else {
            return Err(Blocked::NoAccessSide);
        };
        if self.best[best] >= HALF - 1e-4 {
            return Ok(2.0 * self.best[best].min(CAP));
        }
        if self.best[best] < 0.0 {
            return Err(Blocked::NotConnected);
        }
        let blocked = self.narrowest(scene, best);
        // Cell centres see a gap up to half a cell narrower than it is: within that, the exact
        // gap between the two obstacles decides.
        match blocked {
            Blocked::Narrow { width, .. } if self.best[best] >= HALF - self.step && width >= WALKWAY - 1e-3 => Ok(width),
            b => Err(b),
        }
    }

    /// The narrowest place on the widest way to cell `best`, and what stands on either side.
    fn narrowest(&self, scene: &Scene, best: usize) -> Blocked {
        // The narrowest cell on the widest path, and what stands on either side of it.
        let mut k = best;
        let mut narrow = best;
        while self.from[k] != u32::MAX {
            if self.clearance[k] < self.clearance[narrow] {
                narrow = k;
            }
            k = self.from[k] as usize;
        }
        if self.clearance[k] < self.clearance[narrow] {
            narrow = k;
        }
        let [a, b] = self.nearest[narrow];
        let width = match (a, b) {
            (Some(a), Some(b)) => gap(scene, a, b).unwrap_or(2.0 * self.clearance[narrow]),
            _ => 2.0 * self.clearance[narrow],
        };
        Blocked::Narrow { width, between: [a, b] }
    }
}

/// Why a piece cannot be reached.
#[derive(Debug, Clone, PartialEq)]
pub enum Blocked {
    /// No floor 0.6 m wide touches a side it is used from.
    NoAccessSide,
    /// Its side is on floor no door leads to.
    NotConnected,
    /// The widest way to it narrows to `width` between two obstacles (a piece across the way:
    /// width 0).
    Narrow { width: f32, between: [Option<Obstacle>; 2] },
}

/// The gap between two obstacles (m), when both are pieces or walls of this scene.
fn gap(scene: &Scene, a: Obstacle, b: Obstacle) -> Option<f32> {
    let floor = scene.room.floor_polygon();
    let outline = |o: Obstacle| -> Option<Vec<[f32; 2]>> {
        match o {
            Obstacle::Piece(i) => scene.objects.get(i).map(|o| o.footprint().to_vec()),
            Obstacle::Wall(w) => floor.get(w).map(|&p| vec![p, floor[(w + 1) % floor.len()]]),
        }
    };
    Some(polygon_distance(&outline(a)?, &outline(b)?))
}

/// The walls, minus the doors' gaps.
fn segments(scene: &Scene, floor: &[[f32; 2]]) -> Vec<Segment> {
    let mut out = Vec::new();
    let n = floor.len();
    for w in 0..n {
        let (a, b) = (floor[w], floor[(w + 1) % n]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let at = |t: f32| [a[0] + (b[0] - a[0]) * t / len, a[1] + (b[1] - a[1]) * t / len];
        for (from, to) in crate::scene::openings::wall_stretches(scene.room.doors().filter(|d| d.wall == w), len) {
            out.push(Segment { a: at(from), b: at(to), owner: Obstacle::Wall(w) });
        }
    }
    out
}

fn bounds(p: &[[f32; 2]]) -> ([f32; 2], [f32; 2]) {
    p.iter().fold(([f32::MAX; 2], [f32::MIN; 2]), |(lo, hi), q| ([lo[0].min(q[0]), lo[1].min(q[1])], [hi[0].max(q[0]), hi[1].max(q[1])]))
}
