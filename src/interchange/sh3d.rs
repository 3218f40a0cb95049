//! Sweet Home 3D homes (`.sh3d`): a zip holding `Home.xml` plus model and texture entries.
//! One room of the home becomes an EditRoom scene (docs/FORMATS.md, "Sweet Home 3D homes").
//!
//! Conversion, exact both ways: Sweet Home 3D's plan x is our x and its plan y (down the
//! page) our z, in centimetres; its elevation is the bottom of a piece, our y the centre; its
//! angle turns clockwise in the plan, our yaw counter-clockwise seen from above, so
//! `yaw = −angle`. The scene is centred on the room's bounding box; the export finds the room
//! again by its floor and undoes the shift.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::home_xml::{self, HomeRoom, HomeXml, Piece, PieceKind};
use crate::catalog::archive::{FileSource, ZipSource};
use crate::catalog::sh3f::{Library, LibraryEntry};
use crate::catalog::limits::{ImportError, Limits};
use crate::catalog::{Catalog, categories};
use crate::scene::{Category, Object, Room, RoomType, Scene};

/// Why a home could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum Sh3dError {
    /// Transparent: the archive's message once (a source would print it twice in a chain).
    #[error(transparent)]
    Archive(#[from] ImportError),
    #[error("{path}: Home.xml {message}")]
    Xml { path: PathBuf, message: String },
    #[error("{0}")]
    Invalid(String),
}

/// An opened home: its archive (every entry checked against zip bombs and traversal) and its
/// parsed `Home.xml`.
pub struct Sh3dFile {
    pub path: PathBuf,
    pub home: HomeXml,
    pub(super) zip: std::sync::Arc<ZipSource>,
}

/// Which room to take and what kind of room it is.
#[derive(Debug, Clone, Default)]
pub struct ImportOptions {
    /// A room's name or index (`--room`); needed when the home has several rooms.
    pub room: Option<String>,
    /// The room type; by default from the room's name, else from its furniture.
    pub room_type: Option<RoomType>,
}

/// A room of a home as a scene, with what was and was not taken.
#[derive(Debug, Clone)]
pub struct Imported {
    pub scene: Scene,
    pub room_index: usize,
    /// Scene object id → index of its piece in `HomeXml::pieces`.
    pub pieces: HashMap<String, usize>,
    /// The room's bounding-box centre in centimetres (the scene's origin).
    pub origin_cm: [f32; 2],
    /// Pieces on the room's floor that are not in the scene, with why (they stay in the home).
    pub not_imported: Vec<(String, String)>,
    /// Pieces whose model is not in the file. (EditRoom draws every piece with the catalog
    /// mesh of its class, or its Sweet Home 3D catalog id's; the home's own models stay in it.)
    pub without_model: Vec<String>,
}

impl Imported {
    /// The import in a few lines, for the CLI and the app.
    pub fn summary(&self, home: &HomeXml) -> String {
        let room = &home.rooms[self.room_index];
        let mut s = format!(
            "room {} ({}, {:.1} m²): {} pieces imported",
            room.label(self.room_index),
            self.scene.room.room_type,
            room.area_m2(),
            self.scene.objects.len()
        );
        let openings = &self.scene.room.openings;
        if !openings.is_empty() {
            s += &format!(", {} doors and windows ({})", openings.len(), bounded_list(openings.iter().map(|o| o.id.clone()), openings.len()));
        }
        if !self.not_imported.is_empty() {
            let list = self.not_imported.iter().map(|(n, why)| format!("{} ({why})", home_xml::printable_short(n)));
            s += &format!("\nnot imported, kept in the home: {}", bounded_list(list, self.not_imported.len()));
        }
        if !self.without_model.is_empty() {
            s += &format!("\nwithout a model in the file: {}", bounded_list(self.without_model.iter().cloned(), self.without_model.len()));
        }
        s
    }
}

/// Most items a listing in a message shows.
const LISTED: usize = 20;

/// The first [`LISTED`] items, comma-separated, and how many more there are.
pub(super) fn bounded_list(items: impl Iterator<Item = String>, count: usize) -> String {
    let shown: Vec<String> = items.take(LISTED).collect();
    if count > LISTED { format!("{} and {} more", shown.join(", "), count - LISTED) } else { shown.join(", ") }
}

/// Opens a `.sh3d` and parses its `Home.xml`.
pub fn open(path: &Path, limits: &Limits) -> Result<Sh3dFile, Sh3dError> {
    let zip = ZipSource::open(path, limits)?;
    let invalid = |m: String| Sh3dError::Invalid(format!("{}: {m}", path.display()));
    // Sweet Home 3D looks entries up by their exact stored names; EditRoom confines and
    // case-folds them. Where the two could disagree about which bytes an entry is, refuse.
    if let Some((a, b)) = zip.aliases().first() {
        return Err(invalid(format!("the entries \"{}\" and \"{}\" name one file (refused: Sweet Home 3D would read them as two)", home_xml::printable_short(a), home_xml::printable_short(b))));
    }
    match zip.stored_name("Home.xml") {
        Some("Home.xml") | None => {}
        Some(other) => return Err(invalid(format!("no entry named exactly Home.xml, only \"{}\", which Sweet Home 3D does not read as the home", home_xml::printable_short(other)))),
    }
    match zip.declared_size("Home.xml") {
        None if zip.exists("Home") => return Err(invalid("no Home.xml (a home saved by Sweet Home 3D before 5.3): open it in Sweet Home 3D and save it again".into())),
        None => return Err(invalid("not a Sweet Home 3D home (no Home.xml in the archive)".into())),
        Some(size) if size > home_xml::MAX_XML_BYTES => {
            return Err(ImportError::TooLarge { what: format!("{}!Home.xml", path.display()), size, limit: home_xml::MAX_XML_BYTES }.into());
        }
        Some(_) => {}
    }
    let bytes = zip.read("Home.xml")?;
    let text = String::from_utf8(bytes).map_err(|_| invalid("Home.xml is not UTF-8 text".into()))?;
    let home = home_xml::parse(text).map_err(|message| Sh3dError::Xml { path: path.to_path_buf(), message })?;
    Ok(Sh3dFile { path: path.to_path_buf(), home, zip: std::sync::Arc::new(zip) })
}

impl Sh3dFile {
    /// The room `choice` names (a name, case-insensitive, or an index), or the only room.
    pub fn choose_room(&self, choice: Option<&str>) -> Result<usize, Sh3dError> {
        let rooms = &self.home.rooms;
        let list = || bounded_list(rooms.iter().enumerate().map(|(i, r)| r.describe(i)), rooms.len());
        let invalid = |m: String| Sh3dError::Invalid(format!("{}: {m}", self.path.display()));
        match choice {
            _ if rooms.is_empty() => Err(invalid("the home has no rooms (draw one in Sweet Home 3D with Plan > Create rooms)".into())),
            None if rooms.len() == 1 => Ok(0),
            None => Err(invalid(format!("the home has {} rooms; choose one with --room NAME|INDEX: {}", rooms.len(), list()))),
            Some(c) => {
                if let Ok(i) = c.trim().parse::<usize>() {
                    return if i < rooms.len() { Ok(i) } else { Err(invalid(format!("no room {i}: the rooms are {}", list()))) };
                }
                let found: Vec<usize> = (0..rooms.len()).filter(|&i| rooms[i].name.as_deref().is_some_and(|n| n.trim().eq_ignore_ascii_case(c.trim()))).collect();
                match found[..] {
                    [i] => Ok(i),
                    [] => Err(invalid(format!("no room named \"{}\": the rooms are {}", home_xml::printable_short(c), list()))),
                    _ => Err(invalid(format!("{} rooms are named \"{}\": choose one by index: {}", found.len(), home_xml::printable_short(c), list()))),
                }
            }
        }
    }

    /// One room and the pieces standing on its floor (their centre inside its polygon, on its
    /// level) as a scene.
    pub fn import(&self, opts: &ImportOptions, catalog: &Catalog) -> Result<Imported, Sh3dError> {
        let room_index = self.choose_room(opts.room.as_deref())?;
        let room = &self.home.rooms[room_index];
        if room.points.len() < 3 {
            return Err(Sh3dError::Invalid(format!("{}: room {} has {} floor points, too few for a floor", self.path.display(), room.label(room_index), room.points.len())));
        }
        let on_floor: Vec<usize> = (0..self.home.pieces.len())
            .filter(|&i| {
                let p = &self.home.pieces[i];
                p.kind != PieceKind::DoorOrWindow && p.level == room.level && crate::scene::collision::point_in_polygon([p.x, p.y], &room.points)
            })
            .collect();
        let mapped: Vec<(usize, Result<Category, String>)> = on_floor.iter().map(|&i| (i, category_of(&self.home.pieces[i]))).collect();
        let room_type = opts.room_type.unwrap_or_else(|| room_type_of(room, mapped.iter().filter_map(|(_, c)| c.as_ref().ok().copied())));
        let (mut scene_room, origin_cm) = scene_room(room, room_type, self.home.wall_height_for(room));
        let (openings, mut not_imported) = super::sh3d_openings::openings_of(&self.home, room, &scene_room.floor_polygon(), origin_cm, scene_room.height());
        scene_room.openings = openings;
        let mut scene = Scene::new(scene_room);
        let (mut pieces, mut without_model) = (HashMap::new(), Vec::new());
        let mut counts: HashMap<Category, usize> = HashMap::new();
        for (i, category) in mapped {
            let p = &self.home.pieces[i];
            // A "sofa" is a multi-seat sofa in a living room, a "table" a dining table: the
            // same class under the room type's name for it.
            let category = category.map(|c| categories::mesh_family(c).iter().copied().find(|&f| room_type.allows(f)).unwrap_or(c));
            let category = match category {
                Ok(c) if room_type.allows(c) => c,
                Ok(c) => {
                    not_imported.push((p.name.clone(), format!("{} is not a {room_type} category", c.label())));
                    continue;
                }
                Err(why) => {
                    not_imported.push((p.name.clone(), why));
                    continue;
                }
            };
            let n = counts.entry(category).or_insert(0);
            *n += 1;
            let id = format!("{}-{n}", category.name());
            if !p.model.as_deref().is_some_and(|m| self.zip.exists(m)) {
                without_model.push(id.clone());
            }
            scene.objects.push(object(&id, category, p, origin_cm, catalog));
            pieces.insert(id, i);
        }
        crate::scene::io::validate(&scene).map_err(|e| Sh3dError::Invalid(format!("{}: room {} does not make a valid scene: {e}", self.path.display(), room.label(room_index))))?;
        Ok(Imported { scene, room_index, pieces, origin_cm, not_imported, without_model })
    }
}

impl Sh3dFile {
    /// The home's own models of the imported pieces, as a furniture library (read from the
    /// home's archive when drawn), with the object each entry belongs to: the app draws an
    /// imported room with its own furniture.
    pub fn library(&self, imported: &Imported) -> (Library, Vec<String>) {
        let name = self.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let (mut entries, mut objects) = (Vec::new(), Vec::new());
        for o in &imported.scene.objects {
            let p = &self.home.pieces[imported.pieces[&o.id]];
            let Some(model) = p.model.as_deref().filter(|m| self.zip.exists(m)) else { continue };
            entries.push(LibraryEntry {
                id: format!("{}#{}", self.path.display(), o.id),
                name: p.name.clone(),
                category: Some(o.category),
                library_category: String::new(),
                tags: String::new(),
                creator: p.creator.clone().unwrap_or_default(),
                size: o.size,
                model: model.to_string(),
                icon: None,
                model_rotation: p.model_rotation,
            });
            objects.push(o.id.clone());
        }
        let library = Library {
            id: format!("home:{}", self.path.display()),
            name,
            license: "as the home's author set it".into(),
            provider: String::new(),
            location: self.path.display().to_string(),
            entries,
            skipped: Vec::new(),
            source: self.zip.clone(),
        };
        (library, objects)
    }
}

/// A piece's category, or why it has none.
fn category_of(p: &Piece) -> Result<Category, String> {
    match p.kind {
        PieceKind::DoorOrWindow => return Err("door or window".into()),
        _ if p.in_group => return Err("in a furniture group".into()),
        _ if !p.visible => return Err("hidden".into()),
        _ => {}
    }
    let id_words = p.catalog_id.as_deref().map(split_catalog_id).unwrap_or_default();
    let c = categories::from_sh3d(&p.name, &id_words, "", p.width / 100.0);
    match (c, p.kind) {
        (Some(c), PieceKind::Light) if !c.is_lamp() => Err("a light that is not a ceiling or pendant lamp".into()),
        (Some(c), _) => Ok(c),
        (None, PieceKind::Light) => Err("a light that is not a ceiling or pendant lamp".into()),
        (None, _) => Err("no matching EditRoom category".into()),
    }
}

/// `eTeks#doubleBed140x190` → "double bed 140x190".
fn split_catalog_id(id: &str) -> String {
    let name = id.rsplit('#').next().unwrap_or(id);
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if i > 0 && c.is_uppercase() {
            out.push(' ');
        }
        out.extend(c.to_lowercase());
    }
    out.replace(['-', '_'], " ")
}

/// From the room's name, else from its furniture (a bed makes a bedroom, a dining table a
/// dining room).
fn room_type_of(room: &HomeRoom, categories: impl Iterator<Item = Category>) -> RoomType {
    let name = room.name.as_deref().unwrap_or("").to_lowercase();
    if ["bed", "chambre", "schlaf", "dormitorio", "camera"].iter().any(|w| name.contains(w)) {
        return RoomType::Bedroom;
    }
    if ["dining", "salle à manger", "ess", "comedor", "pranzo"].iter().any(|w| name.contains(w)) {
        return RoomType::DiningRoom;
    }
    if ["living", "lounge", "salon", "séjour", "wohn", "sala", "family"].iter().any(|w| name.contains(w)) {
        return RoomType::LivingRoom;
    }
    let cats: Vec<Category> = categories.collect();
    if cats.iter().any(|c| matches!(c, Category::DoubleBed | Category::SingleBed | Category::KidsBed)) {
        RoomType::Bedroom
    } else if cats.contains(&Category::DiningTable) {
        RoomType::DiningRoom
    } else {
        RoomType::LivingRoom
    }
}

/// The scene's room: the floor in metres about its bounding-box centre, counter-clockwise on
/// (x, z); and that centre in centimetres.
pub(super) fn scene_room(room: &HomeRoom, room_type: RoomType, wall_height_cm: f32) -> (Room, [f32; 2]) {
    let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
    for p in &room.points {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let c = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    let mut floor: Vec<[f32; 2]> = room.points.iter().map(|p| [(p[0] - c[0]) / 100.0, (p[1] - c[1]) / 100.0]).collect();
    if crate::scene::collision::signed_area(&floor) < 0.0 {
        floor.reverse();
    }
    let size = [(hi[0] - lo[0]) / 100.0, wall_height_cm / 100.0, (hi[1] - lo[1]) / 100.0];
    (Room { room_type, size, floor: Some(floor), openings: Vec::new() }, c)
}

/// A piece as an object: centre, extents and yaw converted (see the module doc).
fn object(id: &str, category: Category, p: &Piece, origin_cm: [f32; 2], catalog: &Catalog) -> Object {
    let asset = p.catalog_id.as_deref().and_then(|cid| catalog.items().iter().find(|it| it.id == cid || it.origin.as_deref() == Some(cid))).map(|it| it.id.clone());
    Object {
        id: id.to_string(),
        category,
        description: p.description.as_deref().unwrap_or(&p.name).trim().to_string(),
        asset,
        position: [(p.x - origin_cm[0]) / 100.0, (p.elevation + p.height / 2.0) / 100.0, (p.y - origin_cm[1]) / 100.0],
        size: [p.width / 100.0, p.height / 100.0, p.depth / 100.0],
        yaw: yaw_of(p.angle),
    }
}

/// Sweet Home 3D's angle (radians, clockwise in the plan) as our yaw (degrees in (−180, 180]).
pub fn yaw_of(angle: f32) -> f32 {
    let y = (-angle.to_degrees()).rem_euclid(360.0);
    // + 0.0 turns −0 into 0.
    if y > 180.0 { y - 360.0 } else { y + 0.0 }
}

/// Our yaw as Sweet Home 3D's angle (radians in [0, 2π), as it writes them).
pub fn angle_of(yaw: f32) -> f32 {
    (-yaw).to_radians().rem_euclid(std::f32::consts::TAU)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_convert_both_ways() {
        // A quarter turn clockwise in the plan turns the front (+y, down the page) toward −x:
        // our yaw −90 maps +z toward −x too.
        assert!((yaw_of(std::f32::consts::FRAC_PI_2) + 90.0).abs() < 1e-4);
        assert!((yaw_of(3.0 * std::f32::consts::FRAC_PI_2) - 90.0).abs() < 1e-3);
        for yaw in [-135.0f32, -90.0, 0.0, 30.0, 90.0, 180.0] {
            assert!((yaw_of(angle_of(yaw)) - yaw).abs() < 1e-3, "{yaw}");
        }
        assert_eq!(split_catalog_id("eTeks#doubleBed140x190"), "double bed140x190");
    }
}
