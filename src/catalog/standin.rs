//! Procedural stand-in meshes, one per category, for objects with no mesh anywhere: a bed has a
//! frame, mattress, blanket, headboard and pillows; a chair has legs, a seat and a back. All are
//! built in the unit box (y from −0.5 at the floor to 0.5, front toward +z).

use crate::scene::Category;

use super::mesh::{Material, Mesh, MeshBuilder};

/// Fractions of the box `[0, 1]³` (x left→right, y floor→top, z back→front) to unit-box coords.
struct Kit {
    b: MeshBuilder,
}

impl Kit {
    fn mat(&mut self, name: &str, rgb: [f32; 3]) -> usize {
        self.b.material(Material::color(name, rgb))
    }
    fn shiny(&mut self, name: &str, rgb: [f32; 3]) -> usize {
        self.b.material(Material::color(name, rgb).glossy(0.35, 64.0))
    }
    /// A box between fractions `lo` and `hi`.
    fn bx(&mut self, m: usize, lo: [f32; 3], hi: [f32; 3]) {
        self.b.cuboid(m, lo.map(|v| v - 0.5), hi.map(|v| v - 0.5));
    }
    /// Four square legs of side `t` inset by `inset`, from `y0` to `y1`.
    fn legs(&mut self, m: usize, t: f32, inset: f32, y0: f32, y1: f32) {
        for (x, z) in [(inset, inset), (1.0 - inset - t, inset), (inset, 1.0 - inset - t), (1.0 - inset - t, 1.0 - inset - t)] {
            self.bx(m, [x, y0, z], [x + t, y1, z + t]);
        }
    }
    /// A vertical cylinder/frustum centred at fractions `(cx, cz)`.
    #[allow(clippy::too_many_arguments)]
    fn cyl(&mut self, m: usize, cx: f32, cz: f32, y0: f32, y1: f32, r0: f32, r1: f32) {
        self.b.frustum(m, cx - 0.5, cz - 0.5, y0 - 0.5, y1 - 0.5, [r0, r0], [r1, r1], 24);
    }
    fn blob(&mut self, m: usize, c: [f32; 3], r: [f32; 3]) {
        self.b.ellipsoid(m, c.map(|v| v - 0.5), r, 12, 20);
    }
}

const WOOD: [f32; 3] = [0.55, 0.38, 0.24];
const DARK_WOOD: [f32; 3] = [0.33, 0.22, 0.15];
const LIGHT_WOOD: [f32; 3] = [0.78, 0.64, 0.46];
const WHITE: [f32; 3] = [0.92, 0.91, 0.88];
const METAL: [f32; 3] = [0.35, 0.36, 0.38];
const FABRIC: [f32; 3] = [0.52, 0.56, 0.62];
const LINEN: [f32; 3] = [0.86, 0.83, 0.76];

/// The stand-in mesh for a category (unit box, front +z).
pub fn standin(category: Category) -> Mesh {
    use Category::*;
    let mut k = Kit { b: MeshBuilder::new() };
    match category {
        DoubleBed | SingleBed | KidsBed => bed(&mut k, category),
        Nightstand => {
            let w = k.mat("wood", WOOD);
            let f = k.mat("front", LIGHT_WOOD);
            k.legs(w, 0.08, 0.02, 0.0, 0.1);
            k.bx(w, [0.0, 0.1, 0.0], [1.0, 1.0, 0.96]);
            k.bx(f, [0.05, 0.14, 0.96], [0.95, 0.53, 1.0]);
            k.bx(f, [0.05, 0.57, 0.96], [0.95, 0.95, 1.0]);
        }
        Wardrobe => {
            let w = k.mat("wood", LIGHT_WOOD);
            let d = k.mat("doors", WHITE);
            let h = k.shiny("handles", METAL);
            k.bx(w, [0.0, 0.0, 0.0], [1.0, 1.0, 0.95]);
            k.bx(d, [0.01, 0.03, 0.95], [0.495, 0.98, 0.985]);
            k.bx(d, [0.505, 0.03, 0.95], [0.99, 0.98, 0.985]);
            k.bx(h, [0.45, 0.45, 0.985], [0.47, 0.6, 1.0]);
            k.bx(h, [0.53, 0.45, 0.985], [0.55, 0.6, 1.0]);
        }
        Cabinet | ChildrenCabinet | WineCabinet | TvStand => cabinet(&mut k, category),
        Bookshelf | Shelf => shelves(&mut k, category == Bookshelf),
        Chair | DiningChair | ChineseChair | DressingChair => chair(&mut k, category),
        Stool => {
            let m = k.mat("metal", METAL);
            let s = k.mat("seat", DARK_WOOD);
            for (x, z) in [(0.2, 0.2), (0.8, 0.2), (0.2, 0.8), (0.8, 0.8)] {
                k.cyl(m, x, z, 0.0, 0.92, 0.035, 0.025);
            }
            k.cyl(m, 0.5, 0.5, 0.3, 0.33, 0.33, 0.33);
            k.cyl(s, 0.5, 0.5, 0.9, 1.0, 0.48, 0.5);
        }
        Armchair | LoungeChair => armchair(&mut k, category == LoungeChair),
        Sofa | MultiSeatSofa | LoveseatSofa => sofa(&mut k, if category == LoveseatSofa { 2 } else { 3 }),
        LShapedSofa => {
            let f = k.mat("fabric", FABRIC);
            let c = k.mat("cushions", [0.62, 0.66, 0.72]);
            let l = k.mat("feet", DARK_WOOD);
            k.legs(l, 0.04, 0.02, 0.0, 0.1);
            k.bx(f, [0.0, 0.1, 0.0], [1.0, 0.45, 0.5]);
            k.bx(f, [0.62, 0.1, 0.5], [1.0, 0.45, 1.0]);
            k.bx(f, [0.0, 0.45, 0.0], [1.0, 1.0, 0.18]);
            k.bx(f, [0.0, 0.45, 0.18], [0.07, 0.7, 0.5]);
            for i in 0..3 {
                let x0 = 0.08 + i as f32 * 0.18;
                k.bx(c, [x0, 0.45, 0.19], [x0 + 0.17, 0.56, 0.49]);
            }
            k.bx(c, [0.63, 0.45, 0.19], [0.99, 0.56, 0.99]);
        }
        ChaiseLongueSofa => {
            let f = k.mat("fabric", [0.70, 0.62, 0.52]);
            let l = k.mat("feet", DARK_WOOD);
            k.legs(l, 0.05, 0.02, 0.0, 0.12);
            k.bx(f, [0.0, 0.12, 0.0], [1.0, 0.5, 1.0]);
            k.bx(f, [0.0, 0.5, 0.0], [0.22, 1.0, 1.0]);
            k.bx(f, [0.0, 0.5, 0.0], [1.0, 0.72, 0.15]);
        }
        LazySofa => {
            let f = k.mat("fabric", [0.80, 0.45, 0.30]);
            k.blob(f, [0.5, 0.3, 0.55], [0.5, 0.3, 0.45]);
            k.blob(f, [0.5, 0.62, 0.22], [0.42, 0.38, 0.22]);
        }
        Table | DiningTable | CoffeeTable | ConsoleTable => table(&mut k, category),
        Desk => {
            let w = k.mat("top", LIGHT_WOOD);
            let d = k.mat("drawers", WHITE);
            let m = k.shiny("legs", METAL);
            k.bx(w, [0.0, 0.95, 0.0], [1.0, 1.0, 1.0]);
            k.bx(d, [0.0, 0.0, 0.05], [0.35, 0.95, 1.0]);
            for y in [0.08, 0.38, 0.66] {
                k.bx(w, [0.03, y, 1.0 - 0.02], [0.32, y + 0.25, 1.0]);
            }
            k.bx(m, [0.93, 0.0, 0.05], [0.97, 0.95, 0.09]);
            k.bx(m, [0.93, 0.0, 0.91], [0.97, 0.95, 0.95]);
            k.bx(m, [0.35, 0.6, 0.03], [0.97, 0.95, 0.06]);
        }
        DressingTable => {
            let w = k.mat("wood", WHITE);
            let g = k.shiny("mirror", [0.70, 0.78, 0.84]);
            k.legs(w, 0.05, 0.02, 0.0, 0.5);
            k.bx(w, [0.0, 0.5, 0.0], [1.0, 0.56, 1.0]);
            k.bx(w, [0.15, 0.56, 0.02], [0.85, 1.0, 0.1]);
            k.bx(g, [0.2, 0.6, 0.1], [0.8, 0.96, 0.14]);
        }
        CornerSideTable => {
            let w = k.mat("wood", WOOD);
            k.legs(w, 0.07, 0.02, 0.0, 0.92);
            k.bx(w, [0.0, 0.92, 0.0], [1.0, 1.0, 1.0]);
            k.bx(w, [0.04, 0.25, 0.04], [0.96, 0.3, 0.96]);
        }
        RoundEndTable => {
            let w = k.mat("wood", LIGHT_WOOD);
            let m = k.shiny("stem", METAL);
            k.cyl(m, 0.5, 0.5, 0.0, 0.05, 0.32, 0.3);
            k.cyl(m, 0.5, 0.5, 0.05, 0.93, 0.05, 0.05);
            k.cyl(w, 0.5, 0.5, 0.93, 1.0, 0.5, 0.5);
        }
        CeilingLamp => {
            let p = k.mat("plate", WHITE);
            let s = k.b.material(Material::color("diffuser", [1.0, 0.97, 0.88]).glossy(0.5, 80.0));
            k.cyl(p, 0.5, 0.5, 0.85, 1.0, 0.5, 0.5);
            k.cyl(s, 0.5, 0.5, 0.0, 0.85, 0.32, 0.46);
        }
        PendantLamp => {
            let m = k.mat("cord", [0.12, 0.12, 0.12]);
            let s = k.b.material(Material::color("shade", [0.95, 0.88, 0.70]).glossy(0.3, 40.0));
            k.cyl(m, 0.5, 0.5, 0.96, 1.0, 0.12, 0.12);
            k.cyl(m, 0.5, 0.5, 0.4, 0.96, 0.02, 0.02);
            k.cyl(s, 0.5, 0.5, 0.0, 0.42, 0.5, 0.18);
        }
    }
    let mut mesh = k.b.build();
    mesh.normalize_to_unit_box();
    mesh
}

fn bed(k: &mut Kit, c: Category) {
    let frame = k.mat("frame", WOOD);
    let mattress = k.mat("mattress", WHITE);
    let blanket = k.mat("blanket", if c == Category::KidsBed { [0.45, 0.65, 0.85] } else { [0.42, 0.52, 0.66] });
    let pillow = k.mat("pillows", LINEN);
    k.legs(frame, 0.05, 0.0, 0.0, 0.1);
    k.bx(frame, [0.0, 0.08, 0.04], [1.0, 0.3, 1.0]);
    k.bx(frame, [0.0, 0.0, 0.0], [1.0, 1.0, 0.05]);
    k.bx(mattress, [0.03, 0.3, 0.05], [0.97, 0.46, 0.99]);
    k.bx(blanket, [0.02, 0.3, 0.38], [0.98, 0.49, 1.0]);
    if c == Category::DoubleBed {
        k.bx(pillow, [0.08, 0.46, 0.08], [0.47, 0.57, 0.3]);
        k.bx(pillow, [0.53, 0.46, 0.08], [0.92, 0.57, 0.3]);
    } else {
        k.bx(pillow, [0.15, 0.46, 0.08], [0.85, 0.57, 0.3]);
    }
    if c == Category::KidsBed {
        // Side rails.
        k.bx(frame, [0.0, 0.3, 0.05], [0.04, 0.7, 0.6]);
        k.bx(frame, [0.96, 0.3, 0.05], [1.0, 0.7, 0.6]);
    }
}

fn cabinet(k: &mut Kit, c: Category) {
    use Category::*;
    let body_c = match c {
        ChildrenCabinet => [0.95, 0.92, 0.85],
        WineCabinet => DARK_WOOD,
        TvStand => DARK_WOOD,
        _ => WOOD,
    };
    let body = k.mat("body", body_c);
    let h = k.shiny("handles", METAL);
    match c {
        TvStand => {
            k.legs(body, 0.04, 0.02, 0.0, 0.15);
            k.bx(body, [0.0, 0.15, 0.0], [1.0, 0.22, 1.0]);
            k.bx(body, [0.0, 0.92, 0.0], [1.0, 1.0, 1.0]);
            k.bx(body, [0.0, 0.22, 0.0], [0.03, 0.92, 1.0]);
            k.bx(body, [0.97, 0.22, 0.0], [1.0, 0.92, 1.0]);
            k.bx(body, [0.0, 0.22, 0.0], [1.0, 0.92, 0.05]);
            let f = k.mat("drawers", LIGHT_WOOD);
            k.bx(f, [0.04, 0.24, 0.3], [0.48, 0.56, 0.98]);
            k.bx(f, [0.52, 0.24, 0.3], [0.96, 0.56, 0.98]);
            k.bx(body, [0.03, 0.56, 0.05], [0.97, 0.6, 1.0]);
        }
        WineCabinet => {
            k.bx(body, [0.0, 0.0, 0.0], [1.0, 1.0, 0.94]);
            let glass = k.b.material(Material { diffuse: [0.55, 0.65, 0.70, 1.0], ..Material::color("glass", [0.55, 0.65, 0.7]).glossy(0.7, 120.0) });
            let wine = k.mat("bottles", [0.35, 0.05, 0.08]);
            k.bx(glass, [0.06, 0.06, 0.94], [0.94, 0.94, 0.97]);
            for row in 0..4 {
                let y = 0.12 + row as f32 * 0.2;
                for col in 0..4 {
                    let x = 0.15 + col as f32 * 0.2;
                    k.bx(wine, [x, y, 0.97], [x + 0.1, y + 0.1, 1.0]);
                }
            }
        }
        _ => {
            k.legs(body, 0.05, 0.03, 0.0, 0.08);
            k.bx(body, [0.0, 0.08, 0.0], [1.0, 1.0, 0.95]);
            let colors: [[f32; 3]; 2] = if c == ChildrenCabinet { [[0.95, 0.55, 0.35], [0.40, 0.70, 0.90]] } else { [LIGHT_WOOD, LIGHT_WOOD] };
            let d0 = k.mat("door", colors[0]);
            let d1 = k.mat("door2", colors[1]);
            k.bx(d0, [0.02, 0.1, 0.95], [0.495, 0.97, 0.98]);
            k.bx(d1, [0.505, 0.1, 0.95], [0.98, 0.97, 0.98]);
            k.bx(h, [0.42, 0.5, 0.98], [0.46, 0.6, 1.0]);
            k.bx(h, [0.54, 0.5, 0.98], [0.58, 0.6, 1.0]);
        }
    }
}

fn shelves(k: &mut Kit, books: bool) {
    let w = k.mat("wood", if books { WOOD } else { LIGHT_WOOD });
    k.bx(w, [0.0, 0.0, 0.0], [0.04, 1.0, 1.0]);
    k.bx(w, [0.96, 0.0, 0.0], [1.0, 1.0, 1.0]);
    k.bx(w, [0.04, 0.0, 0.0], [0.96, 1.0, 0.05]);
    let n = if books { 5 } else { 3 };
    let palette = [[0.70, 0.20, 0.18], [0.20, 0.40, 0.65], [0.85, 0.75, 0.35], [0.25, 0.55, 0.35], [0.55, 0.35, 0.60]];
    let book_mats: Vec<usize> = palette.iter().enumerate().map(|(i, c)| k.mat(&format!("book{i}"), *c)).collect();
    for i in 0..=n {
        let y = i as f32 / n as f32 * 0.96;
        k.bx(w, [0.04, y, 0.05], [0.96, y + 0.04, 1.0]);
        if books && i < n {
            let mut x = 0.07;
            let mut j = 0usize;
            while x < 0.85 - (i as f32 * 0.07) {
                let bw = 0.04 + ((i * 7 + j * 3) % 4) as f32 * 0.01;
                let bh = 0.6 + ((i + j * 5) % 4) as f32 * 0.08;
                k.bx(book_mats[(i + j) % book_mats.len()], [x, y + 0.04, 0.15], [x + bw, y + 0.04 + bh * (0.96 / n as f32 - 0.04), 0.9]);
                x += bw + 0.005;
                j += 1;
            }
        }
    }
}

fn chair(k: &mut Kit, c: Category) {
    use Category::*;
    let (wood_c, seat_c) = match c {
        DiningChair => (DARK_WOOD, [0.75, 0.68, 0.58]),
        ChineseChair => ([0.40, 0.16, 0.10], [0.40, 0.16, 0.10]),
        DressingChair => (WHITE, [0.85, 0.70, 0.75]),
        _ => (WOOD, FABRIC),
    };
    let w = k.mat("frame", wood_c);
    let s = k.mat("seat", seat_c);
    k.legs(w, 0.08, 0.04, 0.0, 0.45);
    k.bx(s, [0.0, 0.45, 0.0], [1.0, 0.53, 1.0]);
    if c == DressingChair {
        k.bx(s, [0.08, 0.53, 0.0], [0.92, 0.8, 0.1]);
        return;
    }
    k.bx(w, [0.04, 0.53, 0.02], [0.12, 1.0, 0.1]);
    k.bx(w, [0.88, 0.53, 0.02], [0.96, 1.0, 0.1]);
    if c == ChineseChair {
        k.bx(w, [0.0, 0.92, 0.0], [1.0, 1.0, 0.1]);
        k.bx(w, [0.42, 0.53, 0.03], [0.58, 0.92, 0.09]);
        k.bx(w, [0.0, 0.66, 0.1], [0.06, 0.71, 0.95]);
        k.bx(w, [0.94, 0.66, 0.1], [1.0, 0.71, 0.95]);
    } else {
        k.bx(s, [0.04, 0.68, 0.02], [0.96, 0.98, 0.1]);
    }
}

fn armchair(k: &mut Kit, lounge: bool) {
    let f = k.mat("fabric", if lounge { [0.58, 0.46, 0.36] } else { FABRIC });
    let c = k.mat("cushion", if lounge { [0.66, 0.55, 0.45] } else { [0.62, 0.66, 0.72] });
    let l = k.mat("feet", DARK_WOOD);
    k.legs(l, 0.07, 0.04, 0.0, 0.12);
    k.bx(f, [0.0, 0.12, 0.0], [1.0, 0.45, 1.0]);
    k.bx(f, [0.0, 0.45, 0.0], [1.0, 1.0, if lounge { 0.3 } else { 0.22 }]);
    let arm_h = if lounge { 0.62 } else { 0.7 };
    k.bx(f, [0.0, 0.45, 0.1], [0.17, arm_h, 1.0]);
    k.bx(f, [0.83, 0.45, 0.1], [1.0, arm_h, 1.0]);
    k.bx(c, [0.17, 0.45, 0.22], [0.83, 0.56, 0.99]);
}

fn sofa(k: &mut Kit, seats: usize) {
    let f = k.mat("fabric", FABRIC);
    let c = k.mat("cushions", [0.62, 0.66, 0.72]);
    let l = k.mat("feet", DARK_WOOD);
    k.legs(l, 0.03, 0.03, 0.0, 0.12);
    k.bx(f, [0.0, 0.12, 0.0], [1.0, 0.45, 1.0]);
    k.bx(f, [0.0, 0.45, 0.0], [1.0, 0.92, 0.22]);
    k.bx(f, [0.0, 0.45, 0.1], [0.08, 0.7, 1.0]);
    k.bx(f, [0.92, 0.45, 0.1], [1.0, 0.7, 1.0]);
    let span = 0.84 / seats as f32;
    for i in 0..seats {
        let x0 = 0.08 + i as f32 * span;
        k.bx(c, [x0 + 0.005, 0.45, 0.22], [x0 + span - 0.005, 0.57, 0.99]);
        k.bx(c, [x0 + 0.01, 0.57, 0.2], [x0 + span - 0.01, 1.0, 0.36]);
    }
}

fn table(k: &mut Kit, c: Category) {
    use Category::*;
    let (top_c, leg_c) = match c {
        CoffeeTable => (LIGHT_WOOD, DARK_WOOD),
        ConsoleTable => (DARK_WOOD, DARK_WOOD),
        DiningTable => (WOOD, WOOD),
        _ => (LIGHT_WOOD, WOOD),
    };
    let t = k.mat("top", top_c);
    let l = k.mat("legs", leg_c);
    let top = if c == CoffeeTable { 0.85 } else { 0.93 };
    k.bx(t, [0.0, top, 0.0], [1.0, 1.0, 1.0]);
    let leg = if c == ConsoleTable { 0.04 } else { 0.06 };
    k.legs(l, leg, 0.03, 0.0, top);
    match c {
        CoffeeTable => k.bx(l, [0.03, 0.2, 0.03], [0.97, 0.26, 0.97]),
        ConsoleTable => k.bx(t, [0.05, top - 0.12, 0.05], [0.95, top, 0.95]),
        _ => {
            k.bx(l, [0.03, top - 0.08, 0.06], [0.97, top, 0.09]);
            k.bx(l, [0.03, top - 0.08, 0.91], [0.97, top, 0.94]);
        }
    }
}

/// A door or window in the unit box (x along the wall, y floor→top, z through the wall): a
/// door is a frame with a leaf and a handle, a window a frame with a glazing bar and a pane of
/// glass (translucent). Ours, drawn here: free to ship and to write into homes.
pub fn opening_mesh(kind: crate::scene::OpeningKind) -> Mesh {
    let mut k = Kit { b: MeshBuilder::new() };
    let frame = k.mat("frame", WHITE);
    let (t, z0, z1) = (0.06, 0.3, 0.7);
    // Jambs and head over the whole depth of the wall.
    k.bx(frame, [0.0, 0.0, 0.0], [t, 1.0, 1.0]);
    k.bx(frame, [1.0 - t, 0.0, 0.0], [1.0, 1.0, 1.0]);
    k.bx(frame, [t, 1.0 - t, 0.0], [1.0 - t, 1.0, 1.0]);
    match kind {
        crate::scene::OpeningKind::Door => {
            let (leaf, handle) = (k.mat("leaf", LIGHT_WOOD), k.shiny("handle", METAL));
            k.bx(leaf, [t, 0.0, 0.45], [1.0 - t, 1.0 - t, 0.55]);
            k.bx(handle, [0.8, 0.47, 0.38], [0.88, 0.5, 0.62]);
        }
        crate::scene::OpeningKind::Window => {
            let glass = k.b.material(Material { diffuse: [0.62, 0.78, 0.86, 0.35], ..Material::color("glass", [0.62, 0.78, 0.86]).glossy(0.6, 96.0) });
            k.bx(frame, [t, 0.0, 0.0], [1.0 - t, t, 1.0]);
            k.bx(frame, [0.48, t, z0], [0.52, 1.0 - t, z1]);
            k.bx(glass, [t, t, 0.49], [1.0 - t, 1.0 - t, 0.51]);
        }
    }
    k.b.build()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog::limits::Limits;
    use crate::scene::shell::{WALL_THICKNESS, opening_placement};
    use crate::scene::{Hinge, Opening, Room, RoomType};
    use glam::Vec3;

    #[test]
    fn doors_and_windows_fill_their_unit_box() {
        for kind in [crate::scene::OpeningKind::Door, crate::scene::OpeningKind::Window] {
            let m = opening_mesh(kind);
            m.check(&Limits::default(), kind.name()).unwrap();
            let (lo, hi) = m.bounds().unwrap();
            assert!((0..3).all(|k| (lo[k] + 0.5).abs() < 1e-4 && (hi[k] - 0.5).abs() < 1e-4), "{kind:?}: {lo:?} {hi:?}");
        }
        let glass = opening_mesh(crate::scene::OpeningKind::Window).parts.iter().any(|p| p.material.diffuse[3] < 0.5);
        assert!(glass, "a window has a translucent pane");
    }

    #[test]
    fn every_category_has_a_valid_distinct_standin() {
        let mut seen = Vec::new();
        for &c in Category::ALL {
            let m = standin(c);
            m.check(&Limits::default(), c.name()).unwrap();
            let (lo, hi) = m.bounds().unwrap();
            for k in 0..3 {
                assert!((lo[k] + 0.5).abs() < 1e-4 && (hi[k] - 0.5).abs() < 1e-4, "{c}: {lo:?} {hi:?}");
            }
            assert!(m.triangle_count() > 12, "{c} is just a box");
            seen.push((c, m.triangle_count(), m.parts.len()));
        }
        // A bed is not a wardrobe: the shapes differ.
        let tri = |c| seen.iter().find(|s| s.0 == c).unwrap().1;
        assert_ne!(tri(Category::DoubleBed), tri(Category::Wardrobe));
    }

    /// A 4 × 4 m room with `openings`; wall 0 runs along z = −2 from x = −2 to x = 2.
    fn room_with(openings: Vec<Opening>) -> Room {
        Room { openings, ..Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0) }
    }

    fn opening(kind: crate::scene::OpeningKind, offset: f32, width: f32, height: f32, sill: f32) -> Opening {
        Opening { id: kind.name().into(), kind, wall: 0, offset, width, height, sill, swing: None, hinge: None }
    }

    // With the opening meshes (moved from `scene::shell`, which knows nothing of the catalog):
    // the mesh stands where the shell's `opening_placement` puts it.
    #[test]
    fn an_openings_mesh_fills_its_hole_with_the_handle_away_from_the_hinge() {
        let door = Opening { wall: 1, ..opening(crate::scene::OpeningKind::Door, 1.0, 0.8, 2.0, 0.0) };
        let floor = room_with(Vec::new()).floor_polygon();
        // Wall 1 runs along x = 2 from z = −2 to z = 2: the door spans z = −1.4 … −0.6.
        let m = opening_placement(&door, &floor).unwrap().matrix();
        let mesh = opening_mesh(door.kind);
        let world: Vec<Vec3> = mesh.vertices.iter().map(|v| m.transform_point3(Vec3::from(v.position))).collect();
        let (lo, hi) = world.iter().fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
        let want = (Vec3::new(2.0, 0.0, -1.4), Vec3::new(2.0 + WALL_THICKNESS, 2.0, -0.6));
        assert!(lo.abs_diff_eq(want.0, 1e-4) && hi.abs_diff_eq(want.1, 1e-4), "{lo} {hi}");
        // The handle (the metal part) is toward the end (+z) when hinged at the start.
        let handle_z = |o: &Opening| {
            let m = opening_placement(o, &floor).unwrap().matrix();
            let p = mesh.parts.iter().find(|p| p.material.name == "handle").unwrap();
            let k = mesh.indices[p.first as usize] as usize;
            m.transform_point3(Vec3::from(mesh.vertices[k].position)).z
        };
        assert!(handle_z(&door) > -1.0);
        assert!(handle_z(&Opening { hinge: Some(Hinge::End), ..door.clone() }) < -1.0);
    }
}
