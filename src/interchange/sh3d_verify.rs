//! The read-back check of an exported home. Before an export replaces any file, the new
//! archive is opened with EditRoom's own reader (the same limits as any home) and compared
//! with what was meant: the edited room holds the scene's objects, and every other piece,
//! room and wall of the home is as it was. A mismatch is an error and nothing is written.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use super::home_xml::{HomeXml, Piece};
use super::sh3d::{self, Imported, Sh3dError, Sh3dFile};
use crate::catalog::Catalog;
use crate::catalog::limits::Limits;
use crate::scene::{Object, Scene};

/// Positions and sizes must come back within a tenth of a millimetre, yaws within 0.01°.
const METRES: f32 = 1e-4;
const DEGREES: f32 = 0.01;

/// Checks `bytes`, the new home: `base` is the home it was written into and the room as it
/// was imported from it (`None` for a new home, whose room is room 0).
pub(super) fn exported_home(bytes: &[u8], base: Option<(&Sh3dFile, &Imported)>, room_index: usize, scene: &Scene, catalog: &Catalog, limits: &Limits) -> Result<(), Sh3dError> {
    let tmp = TempFile::write(bytes)?;
    let fail = |m: String| Sh3dError::Invalid(format!("the exported home does not read back as it should, so nothing was written: {m}"));
    let written = sh3d::open(&tmp.0, limits).map_err(|e| fail(e.to_string().replace(&tmp.0.display().to_string(), "the new home")))?;
    let again = written.import(&super::sh3d_export::import_options(room_index, scene), catalog).map_err(|e| fail(e.to_string().replace(&tmp.0.display().to_string(), "the new home")))?;
    same_scene(scene, &again.scene).map_err(fail)?;
    if let Some((file, imported)) = base {
        rest_unchanged(&file.home, imported, &written.home, &again).map_err(fail)?;
    }
    Ok(())
}

/// Every object of `want` is in `got` (same class, box within tolerance), and no more.
fn same_scene(want: &Scene, got: &Scene) -> Result<(), String> {
    let close = |a: &[f32], b: &[f32]| a.iter().zip(b).all(|(x, y)| (x - y).abs() <= METRES);
    let turn = |a: f32, b: f32| ((a - b + 180.0).rem_euclid(360.0) - 180.0).abs() <= DEGREES;
    if want.room.floor_polygon().len() != got.room.floor_polygon().len() || !close(&want.room.size, &got.room.size) {
        return Err(format!("the room reads back {:?} m instead of {:?} m", got.room.size, want.room.size));
    }
    let (a, b) = (&want.room.openings, &got.room.openings);
    if a.len() != b.len() {
        return Err(format!("the room reads back with {} doors and windows instead of {}", b.len(), a.len()));
    }
    let (fa, fb) = (want.room.floor_polygon(), got.room.floor_polygon());
    for (o, g) in a.iter().zip(b) {
        let (ca, cb) = (o.span(&fa).map(|s| s.centre()), g.span(&fb).map(|s| s.centre()));
        let near = matches!((ca, cb), (Some(p), Some(q)) if (p[0] - q[0]).hypot(p[1] - q[1]) <= 0.01);
        if o.kind != g.kind || !near || (o.width - g.width).abs() > 0.01 {
            return Err(format!("{} reads back as {} ({:?} m instead of {:?} m)", o.describe(), g.describe(), cb, ca));
        }
    }
    let mut unused: Vec<&Object> = got.objects.iter().collect();
    for o in &want.objects {
        let found = unused.iter().position(|g| g.category == o.category && close(&g.position, &o.position) && close(&g.size, &o.size) && turn(g.yaw, o.yaw));
        match found {
            Some(k) => {
                unused.swap_remove(k);
            }
            None => return Err(format!("{} ({} at {:?} m) does not read back", o.id, o.category.label(), o.position)),
        }
    }
    match unused.first() {
        Some(extra) => Err(format!("the room reads back with {} objects instead of {} ({} is extra)", got.objects.len(), want.objects.len(), extra.id)),
        None => Ok(()),
    }
}

/// What identifies a piece for Sweet Home 3D, file offsets aside.
fn signature(p: &Piece) -> String {
    format!("{:?}|{}|{:?}|{:?}|{:?}|{}|{}|{}|{}|{}|{}|{}|{}|{}", p.kind, p.name, p.level, p.model, p.catalog_id, p.visible, p.in_group, p.x, p.y, p.elevation, p.width, p.depth, p.height, p.angle)
}

/// The pieces outside the edited room (and those in it that were not imported), the rooms,
/// levels and walls, in the same order as in the base.
fn rest_unchanged(before: &HomeXml, imported: &Imported, after: &HomeXml, again: &Imported) -> Result<(), String> {
    let others = |home: &HomeXml, im: &Imported| -> Vec<String> {
        let edited: std::collections::HashSet<usize> = im.pieces.values().copied().collect();
        home.pieces.iter().enumerate().filter(|(i, _)| !edited.contains(i)).map(|(_, p)| signature(p)).collect()
    };
    let (a, b) = (others(before, imported), others(after, again));
    if a.len() != b.len() {
        return Err(format!("the home had {} pieces outside the edited room and now has {}", a.len(), b.len()));
    }
    if let Some(k) = (0..a.len()).find(|&k| a[k] != b[k]) {
        return Err(format!("a piece outside the edited room changed ({})", super::home_xml::printable_short(&a[k])));
    }
    if before.rooms != after.rooms || before.walls != after.walls || before.level_heights != after.level_heights {
        return Err("the home's rooms, walls or levels changed".into());
    }
    Ok(())
}

/// A file in the temporary folder, removed when dropped.
struct TempFile(PathBuf);

impl TempFile {
    fn write(bytes: &[u8]) -> Result<TempFile, Sh3dError> {
        static COUNT: AtomicU64 = AtomicU64::new(0);
        let name = format!("editroom-verify-{}-{}.sh3d", std::process::id(), COUNT.fetch_add(1, Ordering::Relaxed));
        let path = std::env::temp_dir().join(name);
        write_new(&path, bytes).map_err(|e| Sh3dError::Invalid(format!("{}: {e} (the exported home is checked there before it is written)", path.display())))?;
        Ok(TempFile(path))
    }
}

fn write_new(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let mut f = std::fs::OpenOptions::new().write(true).create_new(true).open(path)?;
    f.write_all(bytes)
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}
