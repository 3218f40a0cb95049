//! Sweet Home 3D's `Home.xml` (the format its `SweetHome3D.dtd` documents): the parts EditRoom
//! reads (rooms, levels, wall height, pieces of furniture) in Sweet Home 3D's own units
//! (centimetres, radians clockwise in the plan), with the byte ranges the export patches so
//! that everything else stays as written.

use std::collections::HashMap;
use std::ops::Range;

/// Largest `Home.xml` read (a home with thousands of pieces is a few megabytes).
pub const MAX_XML_BYTES: u64 = 64 * 1024 * 1024;
/// Most XML nodes (elements, attributes' text, entity expansions) one file may hold.
pub const MAX_XML_NODES: u32 = 2_000_000;
/// Coordinates and sizes beyond this many centimetres (10 km) are refused.
const MAX_CM: f32 = 1.0e6;
/// Most attributes one element may have (Sweet Home 3D writes at most about 60 on a piece).
pub const MAX_ATTRIBUTES_PER_ELEMENT: usize = 128;
/// Most attributes in the whole file (a home of 20,000 pieces has about a million).
pub const MAX_ATTRIBUTES: usize = 2_000_000;
/// Longest text of one field printed in a message.
const MAX_PRINTED: usize = 80;

/// Which element a piece is: Sweet Home 3D's furniture, door-or-window or light.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PieceKind {
    Furniture,
    DoorOrWindow,
    Light,
}

/// One piece of furniture as the file states it.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    pub kind: PieceKind,
    pub name: String,
    /// Sweet Home 3D's optional description (EditRoom writes its own there).
    pub description: Option<String>,
    pub catalog_id: Option<String>,
    /// The zip entry of its model, when it has one, and the rotation applied to it.
    pub model: Option<String>,
    pub model_rotation: Option<[[f32; 3]; 3]>,
    pub creator: Option<String>,
    pub level: Option<String>,
    /// Inside a `furnitureGroup` (such pieces are kept, not edited).
    pub in_group: bool,
    pub visible: bool,
    /// Centre in the plan, bottom elevation and extents, in centimetres.
    pub x: f32,
    pub y: f32,
    pub elevation: f32,
    pub width: f32,
    pub depth: f32,
    pub height: f32,
    /// Radians, clockwise in the plan (Sweet Home 3D's y axis points down the page).
    pub angle: f32,
    /// A door's or window's sashes: each one's hinge axis (cm from the piece's left side) and
    /// width, as `<sash xAxis width>` gives them; whether the model is mirrored (hinges swap).
    pub sashes: Vec<[f32; 2]>,
    pub mirrored: bool,
    /// The element's bytes in the file (for removal).
    pub element: Range<usize>,
    /// Each attribute's value bytes (for rewriting one number and nothing else).
    pub values: HashMap<String, Range<usize>>,
    /// Where a missing attribute is inserted: just after the last one.
    pub insert_at: usize,
}

/// A room: its name, its level and its floor polygon in centimetres.
#[derive(Debug, Clone, PartialEq)]
pub struct HomeRoom {
    pub name: Option<String>,
    /// The id of its level (homes with several floors), as the file states it.
    pub level: Option<String>,
    /// That level's name, for messages ("Upstairs"), or its id when it has none.
    pub level_name: Option<String>,
    pub points: Vec<[f32; 2]>,
}

impl HomeRoom {
    /// Floor area in square metres.
    pub fn area_m2(&self) -> f32 {
        crate::scene::collision::signed_area(&self.points).abs() / 10_000.0
    }

    /// "0 \"Living room\" (28.6 m²)": how rooms are listed to choose from.
    pub fn describe(&self, index: usize) -> String {
        format!("{} ({:.1} m²)", self.label(index), self.area_m2())
    }

    /// "2 \"Bedroom\"", "2 (unnamed)" or "2 \"Bedroom\" on level \"Upstairs\"" for messages.
    pub fn label(&self, index: usize) -> String {
        let name = match &self.name {
            Some(n) => format!("{index} \"{}\"", printable_short(n)),
            None => format!("{index} (unnamed)"),
        };
        match &self.level_name {
            Some(l) => format!("{name} on level \"{}\"", printable_short(l)),
            None => name,
        }
    }
}

/// A wall as the plan draws it: its centre line, thickness and level.
#[derive(Debug, Clone, PartialEq)]
pub struct WallLine {
    pub start: [f32; 2],
    pub end: [f32; 2],
    pub thickness: f32,
    pub level: Option<String>,
}

/// What EditRoom reads from a `Home.xml`, with the text it came from.
#[derive(Debug, Clone)]
pub struct HomeXml {
    pub text: String,
    /// The home's default wall height (cm).
    pub wall_height: Option<f32>,
    /// Level id → height (cm).
    pub level_heights: HashMap<String, f32>,
    /// The highest wall, for homes that set heights per wall (cm).
    pub tallest_wall: Option<f32>,
    pub walls: usize,
    /// Each wall's centre line and thickness (cm), and its level.
    pub wall_lines: Vec<WallLine>,
    pub rooms: Vec<HomeRoom>,
    pub pieces: Vec<Piece>,
    /// Byte offset of `</home>` (new pieces go just before it).
    pub home_end: usize,
}

impl HomeXml {
    /// The wall height for a room (cm): its level's, else the home's, else the tallest wall,
    /// else Sweet Home 3D's default of 250 cm.
    pub fn wall_height_for(&self, room: &HomeRoom) -> f32 {
        room.level.as_ref().and_then(|l| self.level_heights.get(l).copied()).or(self.wall_height).or(self.tallest_wall).unwrap_or(250.0)
    }
}

/// A field of the file for a message: control characters escaped, at most 80 characters.
pub fn printable_short(s: &str) -> String {
    match s.char_indices().nth(MAX_PRINTED) {
        Some((i, _)) => format!("{}…", crate::scene::io::printable(&s[..i])),
        None => crate::scene::io::printable(s),
    }
}

/// Parses `Home.xml`. A DOCTYPE is allowed, entity declarations are not (Sweet Home 3D never
/// writes them, and an entity can make one element appear twice or expand a small file into
/// gigabytes); external entities are never fetched. The work is bounded before parsing: at
/// most [`MAX_ATTRIBUTES_PER_ELEMENT`] attributes an element and [`MAX_ATTRIBUTES`] in all.
pub fn parse(text: String) -> Result<HomeXml, String> {
    prescan(&text)?;
    let mut home = read(&text)?;
    home.text = text;
    Ok(home)
}

/// The checks that need no parser: no entity declarations, and attribute counts within the
/// limits (a parser checks each new attribute against the element's others, so a flood of
/// them costs quadratic time). Quotes are tracked so that values cannot hide markup.
fn prescan(text: &str) -> Result<(), String> {
    let line = |i: usize| text[..i].bytes().filter(|&b| b == b'\n').count() + 1;
    if let Some(i) = text.find("<!ENTITY") {
        return Err(format!("line {}: declares an XML entity; Sweet Home 3D never writes entities, so this file was not saved by it (refused: an entity can repeat an element or expand into gigabytes)", line(i)));
    }
    let (bytes, mut total) = (text.as_bytes(), 0usize);
    let mut i = 0;
    while let Some(off) = memchr_lt(&bytes[i..]) {
        let start = i + off;
        i = start + 1;
        if matches!(bytes.get(i), Some(b'!' | b'?' | b'/')) {
            continue;
        }
        let (mut quote, mut count) = (None, 0usize);
        while let Some(&b) = bytes.get(i) {
            i += 1;
            match (quote, b) {
                (Some(q), _) if b == q => quote = None,
                (Some(_), _) => {}
                (None, b'\'' | b'"') => quote = Some(b),
                (None, b'=') => count += 1,
                (None, b'>') => break,
                _ => {}
            }
        }
        if count > MAX_ATTRIBUTES_PER_ELEMENT {
            return Err(format!("line {}: an element with {count} attributes, more than the limit of {MAX_ATTRIBUTES_PER_ELEMENT}", line(start)));
        }
        total += count;
        if total > MAX_ATTRIBUTES {
            return Err(format!("more than {MAX_ATTRIBUTES} attributes in all, the limit"));
        }
    }
    Ok(())
}

fn memchr_lt(b: &[u8]) -> Option<usize> {
    b.iter().position(|&c| c == b'<')
}

fn read(text: &str) -> Result<HomeXml, String> {
    let opts = roxmltree::ParsingOptions { allow_dtd: true, nodes_limit: MAX_XML_NODES, ..Default::default() };
    let doc = roxmltree::Document::parse_with_options(text, opts).map_err(|e| match e {
        roxmltree::Error::NodesLimitReached => format!("more than {MAX_XML_NODES} XML nodes (elements, text and entity expansions), the limit"),
        e => crate::scene::io::printable(&e.to_string()),
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "home" {
        return Err(format!("the root element is <{}>, expected <home>", printable_short(root.tag_name().name())));
    }
    let at = |n: &roxmltree::Node| {
        let p = doc.text_pos_at(n.range().start);
        format!("line {}", p.row)
    };
    let wall_height = optional_cm(&root, "wallHeight").map_err(|e| format!("{}: <home> {e}", at(&root)))?;
    let (mut level_heights, mut tallest_wall, mut walls, mut rooms, mut pieces) = (HashMap::new(), None::<f32>, 0, Vec::new(), Vec::new());
    let mut level_names: HashMap<String, String> = HashMap::new();
    let mut wall_lines = Vec::new();
    for n in root.descendants().filter(|n| n.is_element()) {
        let fail = |e: String| format!("{}: <{}> {e}", at(&n), n.tag_name().name());
        match n.tag_name().name() {
            "level" => {
                let Some(id) = attr(&n, "id") else { continue };
                if level_names.insert(id.to_string(), attr(&n, "name").unwrap_or(id).to_string()).is_some() {
                    return Err(fail(format!("id=\"{}\" is the id of another level too", printable_short(id))));
                }
                if let Some(h) = optional_cm(&n, "height").map_err(fail)? {
                    level_heights.insert(id.to_string(), h);
                }
            }
            "wall" => {
                walls += 1;
                if let Some(h) = optional_cm(&n, "height").map_err(fail)? {
                    tallest_wall = Some(tallest_wall.map_or(h, |t| t.max(h)));
                }
                wall_lines.push(wall_line(&n).map_err(fail)?);
            }
            "room" => rooms.push(room(&n).map_err(fail)?),
            "pieceOfFurniture" | "doorOrWindow" | "light" => pieces.push(piece(&n).map_err(fail)?),
            _ => {}
        }
    }
    // `get`: the byte 7 before the end may fall inside a multi-byte character (`<home name='€€'/>`).
    let home_end = root.range().end.checked_sub("</home>".len()).filter(|&i| text.get(i..).is_some_and(|t| t.starts_with("</home>"))).unwrap_or(root.range().end);
    for r in &mut rooms {
        r.level_name = r.level.as_ref().map(|l| level_names.get(l).cloned().unwrap_or_else(|| l.clone()));
    }
    check_pieces_apart(text, &pieces)?;
    Ok(HomeXml { wall_height, level_heights, tallest_wall, walls, wall_lines, rooms, pieces, home_end, text: String::new() })
}

/// Each piece is its own run of bytes: one piece nested in another (Sweet Home 3D nests pieces
/// only in a `furnitureGroup`) would make the export's patches overlap.
fn check_pieces_apart(text: &str, pieces: &[Piece]) -> Result<(), String> {
    let line = |i: usize| text[..i].bytes().filter(|&b| b == b'\n').count() + 1;
    let mut ranges: Vec<&Range<usize>> = pieces.iter().map(|p| &p.element).collect();
    ranges.sort_by_key(|r| (r.start, std::cmp::Reverse(r.end)));
    for w in ranges.windows(2) {
        if w[1].start < w[0].end {
            return Err(format!("line {}: a piece inside another piece (line {}); Sweet Home 3D nests pieces only in a furnitureGroup", line(w[1].start), line(w[0].start)));
        }
    }
    Ok(())
}

/// An attribute as Sweet Home 3D's parser reads it: by its written name, without a prefix
/// (`n:x` is not `x`, whatever namespace `n` is bound to).
fn attr<'a>(n: &roxmltree::Node<'a, '_>, name: &str) -> Option<&'a str> {
    n.attributes().find(|a| a.name() == name && a.namespace().is_none() && !text_of(n, a.range_qname()).contains(':')).map(|a| a.value())
}

/// The document text in `r` (empty if it is not there).
fn text_of<'a>(n: &roxmltree::Node<'a, '_>, r: Range<usize>) -> &'a str {
    n.document().input_text().get(r).unwrap_or("")
}

fn number(n: &roxmltree::Node, name: &str) -> Result<Option<f32>, String> {
    let Some(v) = attr(&n, name) else { return Ok(None) };
    match v.trim().parse::<f32>() {
        Ok(x) if x.is_finite() => Ok(Some(x)),
        _ => Err(format!("{name}=\"{}\" is not a number", printable_short(v))),
    }
}

/// A length in centimetres, within ±10 km.
fn optional_cm(n: &roxmltree::Node, name: &str) -> Result<Option<f32>, String> {
    match number(n, name)? {
        Some(x) if x.abs() > MAX_CM => Err(format!("{name}={x} cm is beyond 10 km")),
        x => Ok(x),
    }
}

fn required_cm(n: &roxmltree::Node, name: &str) -> Result<f32, String> {
    optional_cm(n, name)?.ok_or_else(|| format!("has no {name}"))
}

fn wall_line(n: &roxmltree::Node) -> Result<WallLine, String> {
    Ok(WallLine {
        start: [required_cm(n, "xStart")?, required_cm(n, "yStart")?],
        end: [required_cm(n, "xEnd")?, required_cm(n, "yEnd")?],
        thickness: optional_cm(n, "thickness")?.unwrap_or(0.0).abs(),
        level: attr(&n, "level").map(str::to_string),
    })
}

fn room(n: &roxmltree::Node) -> Result<HomeRoom, String> {
    let mut points = Vec::new();
    for p in n.children().filter(|c| c.has_tag_name("point")) {
        points.push([required_cm(&p, "x")?, required_cm(&p, "y")?]);
    }
    Ok(HomeRoom { name: attr(&n, "name").map(str::to_string), level: attr(&n, "level").map(str::to_string), level_name: None, points })
}

fn piece(n: &roxmltree::Node) -> Result<Piece, String> {
    let kind = match n.tag_name().name() {
        "doorOrWindow" => PieceKind::DoorOrWindow,
        "light" => PieceKind::Light,
        _ => PieceKind::Furniture,
    };
    let (width, depth, height) = (required_cm(n, "width")?, required_cm(n, "depth")?, required_cm(n, "height")?);
    if width < 0.0 || depth < 0.0 || height < 0.0 {
        return Err(format!("has a negative size ({width} × {depth} × {height} cm)"));
    }
    let angle = number(n, "angle")?.unwrap_or(0.0);
    if angle.abs() > 1000.0 {
        return Err(format!("angle={angle} is not an angle in radians"));
    }
    // Only attributes without a namespace: `n:x='999'` is not Sweet Home 3D's `x`, and must not
    // be the one the export rewrites.
    // (`xmlns:n=''` gives a prefix no namespace: the written name decides.)
    let values: HashMap<String, Range<usize>> = n.attributes().filter(|a| a.namespace().is_none() && !text_of(n, a.range_qname()).contains(':')).map(|a| (a.name().to_string(), a.range_value())).collect();
    // After the last attribute's closing quote, or after the tag name when there is none.
    let insert_at = n.attributes().map(|a| a.range_value().end + 1).max().unwrap_or(n.range().start + 1 + n.tag_name().name().len());
    Ok(Piece {
        kind,
        name: attr(&n, "name").unwrap_or("").to_string(),
        description: attr(&n, "description").map(str::to_string),
        catalog_id: attr(&n, "catalogId").map(str::to_string),
        model: attr(&n, "model").map(str::to_string),
        model_rotation: attr(&n, "modelRotation").and_then(crate::catalog::sh3f::model_rotation),
        creator: attr(&n, "creator").map(str::to_string),
        level: attr(&n, "level").map(str::to_string),
        in_group: n.ancestors().skip(1).any(|a| a.has_tag_name("furnitureGroup")),
        visible: attr(&n, "visible") != Some("false"),
        // Sweet Home 3D's own defaults: the piece's corner at the origin.
        x: optional_cm(n, "x")?.unwrap_or(width / 2.0),
        y: optional_cm(n, "y")?.unwrap_or(depth / 2.0),
        elevation: optional_cm(n, "elevation")?.unwrap_or(0.0),
        width,
        depth,
        height,
        angle,
        sashes: n.children().filter(|c| c.has_tag_name("sash")).map(|c| Ok([required_cm(&c, "xAxis")?, required_cm(&c, "width")?])).collect::<Result<_, String>>()?,
        mirrored: attr(&n, "modelMirrored") == Some("true"),
        element: n.range(),
        values,
        insert_at,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const HOME: &str = r#"<?xml version='1.0'?>
<home version='7000' wallHeight='260.0'>
  <level id='level0' elevation='0' height='250'/>
  <pieceOfFurniture level='level0' catalogId='eTeks#bed140x190' name='Double bed' model='0' width='163' depth='208' height='88' x='300' y='150.5' angle='1.5707964'/>
  <doorOrWindow name='Door' model='1' width='91.5' depth='68' height='208.5' x='10' y='20'/>
  <furnitureGroup name='Group' x='0' y='0' width='10' depth='10' height='10'>
    <pieceOfFurniture name='Chair' model='2' width='40' depth='40' height='90' x='5' y='5'/>
  </furnitureGroup>
  <wall id='w1' xStart='0' yStart='0' xEnd='400' yEnd='0' height='270' thickness='10'/>
  <room level='level0' name='Bedroom'><point x='0' y='0'/><point x='400' y='0'/><point x='400' y='300'/><point x='0' y='300'/></room>
</home>
"#;

    #[test]
    fn reads_rooms_pieces_and_heights() {
        let h = parse(HOME.to_string()).unwrap();
        assert_eq!((h.wall_height, h.tallest_wall, h.walls), (Some(260.0), Some(270.0), 1));
        assert_eq!(h.rooms.len(), 1);
        assert_eq!(h.wall_height_for(&h.rooms[0]), 250.0, "the level's height wins");
        assert!((h.rooms[0].area_m2() - 12.0).abs() < 1e-4);
        assert_eq!(h.pieces.len(), 3);
        let bed = &h.pieces[0];
        assert_eq!((bed.kind, bed.name.as_str(), bed.catalog_id.as_deref()), (PieceKind::Furniture, "Double bed", Some("eTeks#bed140x190")));
        assert_eq!((bed.x, bed.y, bed.elevation, bed.width, bed.depth, bed.height), (300.0, 150.5, 0.0, 163.0, 208.0, 88.0));
        assert_eq!(&h.text[bed.values["y"].clone()], "150.5");
        assert_eq!(&h.text[bed.insert_at - 1..bed.insert_at + 2], "'/>");
        assert!(h.text[bed.element.clone()].starts_with("<pieceOfFurniture") && h.text[bed.element.clone()].ends_with("/>"));
        assert_eq!(h.pieces[1].kind, PieceKind::DoorOrWindow);
        assert!(h.pieces[2].in_group && !bed.in_group);
        assert!(h.text[h.home_end..].starts_with("</home>"));
    }

    #[test]
    fn refuses_what_it_cannot_read_with_the_line() {
        let bad = HOME.replace("y='150.5'", "y='far'");
        assert_eq!(parse(bad).unwrap_err(), "line 4: <pieceOfFurniture> y=\"far\" is not a number");
        let huge = HOME.replace("x='300'", "x='1e30'");
        assert!(parse(huge).unwrap_err().contains("beyond 10 km"));
        assert!(parse("<house/>".into()).unwrap_err().contains("expected <home>"));
        assert!(parse("<home><room>".into()).is_err());
        let laughs = format!(
            "<?xml version='1.0'?><!DOCTYPE home [<!ENTITY a 'aaaaaaaaaa'>{}]><home name='&a9;'/>",
            (1..10).map(|i| format!("<!ENTITY a{i} '{}'>", format!("&a{};", if i == 1 { String::new() } else { (i - 1).to_string() }).repeat(10))).collect::<String>()
        );
        assert!(parse(laughs).is_err(), "entity expansion bomb refused");
    }
}
