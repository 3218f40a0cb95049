//! Mutations of Sweet Home 3D's `Home.xml` that know its shape (docs/FORMATS.md, "Sweet Home
//! 3D homes"): elements duplicated, nested, swapped, renamed and wrapped in furniture groups;
//! entities declared in a DOCTYPE and referenced in attribute values, entities holding whole
//! elements referenced twice, entity bombs kept small on disk; namespace declarations with
//! prefixed duplicates of attributes; floods of attributes; multi-byte names and values at the
//! ends of strings; control characters; levels added, renamed and pointed at; rooms with too
//! few, repeated or thousands of points; a missing `</home>`. The scanner is deliberately
//! lenient: it runs on inputs earlier mutations already broke.

use super::Rng;

/// A second seed beside `tests/data/homes/flat.Home.xml`: two levels, a furniture group, a
/// light, a window, hidden and described pieces, and rooms of different floors on each level.
pub const LEVELS_HOME_XML: &str = "<?xml version='1.0'?>
<home version='7000' wallHeight='250'>
  <level id='level0' name='Ground' elevation='0' floorThickness='12' height='250'/>
  <level id='level1' name='Upstairs' elevation='262' floorThickness='12' height='240'/>
  <pieceOfFurniture level='level0' catalogId='eTeks#bed140x190' name='Double bed' model='bed.obj' x='200' y='150' angle='1.5707964' width='163' depth='208' height='88'/>
  <pieceOfFurniture level='level0' name='Wardrobe' description='an oak wardrobe' x='50' y='40' width='100' depth='60' height='200'/>
  <light level='level0' name='Ceiling lamp' x='200' y='150' elevation='220' width='30' depth='30' height='20' power='0.5'/>
  <doorOrWindow level='level0' name='Window' x='300' y='0' width='90' depth='10' height='120' elevation='90'/>
  <furnitureGroup level='level1' name='Desk set' x='150' y='100' width='120' depth='80' height='90'>
    <pieceOfFurniture level='level1' name='Desk' x='150' y='90' width='120' depth='60' height='75'/>
    <pieceOfFurniture level='level1' name='Chair' x='150' y='130' width='45' depth='45' height='90'/>
  </furnitureGroup>
  <pieceOfFurniture level='level1' name='Bookcase' model='bed.obj' x='30' y='200' width='80' depth='30' height='180'/>
  <pieceOfFurniture level='level1' name='Armchair' x='250' y='200' angle='0.7853982' width='80' depth='80' height='90'/>
  <pieceOfFurniture level='level1' name='Nightstand' visible='false' x='100' y='250' width='40' depth='40' height='50'/>
  <wall level='level0' id='w1' xStart='0' yStart='0' xEnd='400' yEnd='0' height='250' thickness='10'/>
  <room level='level0' id='r0' name='Bedroom'><point x='0' y='0'/><point x='400' y='0'/><point x='400' y='300'/><point x='0' y='300'/></room>
  <room level='level1' id='r1' name='Study' areaVisible='true'><point x='0' y='0'/><point x='320' y='0'/><point x='320' y='280'/><point x='0' y='280'/></room>
</home>
";

/// An element as the scanner found it (byte offsets).
#[derive(Debug, Clone)]
pub struct El {
    pub start: usize,
    /// Just after the `>` of the start tag.
    pub head_end: usize,
    /// Just after the element (its end tag, or the start tag when it closes itself).
    pub end: usize,
    pub name: String,
    pub self_closing: bool,
    pub depth: usize,
}

/// The elements of `t`, in document order, as far as they can be found.
pub fn elements(t: &str) -> Vec<El> {
    let b = t.as_bytes();
    let (mut out, mut stack): (Vec<El>, Vec<usize>) = (Vec::new(), Vec::new());
    let mut i = 0;
    while let Some(off) = t[i..].find('<') {
        let s = i + off;
        let rest = &t[s..];
        if rest.starts_with("<!--") {
            i = rest.find("-->").map_or(t.len(), |e| s + e + 3);
        } else if rest.starts_with("<![CDATA[") {
            i = rest.find("]]>").map_or(t.len(), |e| s + e + 3);
        } else if rest.starts_with("<!") || rest.starts_with("<?") {
            // A DOCTYPE's internal subset ends at "]>".
            let end = if rest.starts_with("<!DOCTYPE") && rest.find('[').is_some_and(|k| rest.find('>').is_none_or(|g| k < g)) { rest.find("]>").map(|e| e + 2) } else { rest.find('>').map(|e| e + 1) };
            i = end.map_or(t.len(), |e| s + e);
        } else if let Some(close) = rest.strip_prefix("</") {
            let name: String = close.chars().take_while(|c| !c.is_whitespace() && *c != '>').collect();
            let end = rest.find('>').map_or(t.len(), |e| s + e + 1);
            if let Some(k) = stack.iter().rposition(|&k| out[k].name == name) {
                for &open in &stack[k..] {
                    out[open].end = end;
                }
                stack.truncate(k);
            }
            i = end;
        } else {
            let name: String = rest[1..].chars().take_while(|c| !c.is_whitespace() && *c != '>' && *c != '/').collect();
            if name.is_empty() {
                i = s + 1;
                continue;
            }
            // The tag's end, quotes respected.
            let (mut k, mut quote) = (s + 1, None);
            while k < b.len() {
                match (quote, b[k]) {
                    (None, b'"' | b'\'') => quote = Some(b[k]),
                    (Some(q), c) if c == q => quote = None,
                    (None, b'>') => break,
                    _ => {}
                }
                k += 1;
            }
            let head_end = (k + 1).min(t.len());
            let self_closing = k < b.len() && k > s && b[k - 1] == b'/';
            out.push(El { start: s, head_end, end: if self_closing { head_end } else { t.len() }, name, self_closing, depth: stack.len() });
            if !self_closing {
                stack.push(out.len() - 1);
            }
            i = head_end;
        }
    }
    out
}

/// The attributes of a start tag: (name, value range), value without its quotes.
pub fn attributes(t: &str, el: &El) -> Vec<(String, std::ops::Range<usize>)> {
    let head = &t[el.start..el.head_end];
    let b = head.as_bytes();
    let mut out = Vec::new();
    let mut i = 1 + el.name.len();
    while i < b.len() {
        while i < b.len() && (b[i] as char).is_ascii_whitespace() {
            i += 1;
        }
        let ns = i;
        while i < b.len() && b[i] != b'=' && !(b[i] as char).is_ascii_whitespace() && b[i] != b'>' && b[i] != b'/' {
            i += 1;
        }
        let name = &head[ns..i];
        while i < b.len() && (b[i] == b'=' || (b[i] as char).is_ascii_whitespace()) {
            i += 1;
        }
        if i >= b.len() || !(b[i] == b'\'' || b[i] == b'"') {
            if name.is_empty() {
                i += 1;
            }
            continue;
        }
        let q = b[i];
        let vs = i + 1;
        let Some(len) = b[vs..].iter().position(|&c| c == q) else { break };
        if !name.is_empty() && head.is_char_boundary(vs) && head.is_char_boundary(vs + len) {
            out.push((name.to_string(), el.start + vs..el.start + vs + len));
        }
        i = vs + len + 1;
    }
    out
}

const PIECES: &[&str] = &["pieceOfFurniture", "doorOrWindow", "light", "furnitureGroup"];
const TAGS: &[&str] = &["pieceOfFurniture", "doorOrWindow", "light", "furnitureGroup", "room", "level", "wall", "point", "home", "camera", "label", "polyline", "dimensionLine"];
const NUMBERS: &[&str] = &["0", "-0", "1e6", "-1e6", "1000000.1", "999999.94", "NaN", "inf", "-inf", " 5 ", "+5", "5.", ".5", "1e-45", "3.4028235e38", "1e39", "", "0x10", "1,5", "-1", "1e-7", "6.2831855", "-1000.5", "1001", "12345678901234567890"];
const WIDE: &[&str] = &["€€", "€", "a€", "€a", "𝄞", "é", "\u{200b}", "名前", "\u{feff}x", "e\u{301}", "ÿ", "\u{10ffff}"];
const CONTROL: &[&str] = &["\u{1}", "&#1;", "&#x1b;[31m", "a&#10;b", "&#10;", "a&#13;b", "&#9;x", "\u{7f}", "\u{85}", "\u{2028}", "&#0;", "&#xD800;", "\t", "a\nb"];
const NAMES: &[&str] = &["Double bed", "Single bed", "Wardrobe", "Desk", "Chair", "Armchair", "Sofa", "Bookcase", "Nightstand", "TV stand", "Dining table", "Ceiling lamp", "Pendant lamp", "Coffee table", "Stool", "Plant", "Bed 140x190"];
const CATALOG_IDS: &[&str] = &["eTeks#bed140x190", "eTeks#sofa2", "eTeks#coffeeTable", "eTeks#doubleBed", "eTeks#wardrobe", "eTeks#desk", "eTeks#chair", "#", "", "a#b#c", "eTeks#"];
const MODELS: &[&str] = &["bed.obj", "sofa.obj", "./sofa.obj", "SOFA.OBJ", "../sofa.obj", "/etc/passwd", "x/../sofa.obj", "", "Home.xml", "Home", "missing.obj", "sofa.obj/", "C:\\sofa.obj"];
const LEVEL_IDS: &[&str] = &["level0", "level1", "L", "", " level0", "LEVEL0", "€", "&#10;"];

fn id(rng: &mut Rng) -> String {
    format!("z{}", rng.next() % 100_000)
}

fn pick_el<'a>(rng: &mut Rng, els: &'a [El], f: impl Fn(&El) -> bool) -> Option<&'a El> {
    let c: Vec<&El> = els.iter().filter(|e| f(e)).collect();
    (!c.is_empty()).then(|| c[rng.below(c.len())])
}

/// Where a DOCTYPE's declarations go: inside an existing internal subset, or a new DOCTYPE
/// before the root element.
fn declare(t: &mut String, decl: &str) {
    if let Some(d) = t.find("<!DOCTYPE") {
        let rest = &t[d..];
        match (rest.find('['), rest.find('>')) {
            (Some(k), Some(g)) if k < g => t.insert_str(d + k + 1, decl),
            (_, Some(g)) => t.insert_str(d + g, &format!(" [{decl}]")),
            _ => {}
        }
        return;
    }
    let root = elements(t).first().map_or(0, |e| e.start);
    t.insert_str(root, &format!("<!DOCTYPE home [{decl}]>\n"));
}

/// Sets attribute `name` of `el` to `value` (replacing it, or inserting it after the tag name).
fn set_attr(t: &mut String, el: &El, name: &str, value: &str) {
    let q = if value.contains('\'') { '"' } else { '\'' };
    match attributes(t, el).into_iter().find(|(n, _)| n == name) {
        Some((_, r)) => t.replace_range(r, value),
        None => t.insert_str(el.start + 1 + el.name.len(), &format!(" {name}={q}{value}{q}")),
    }
}

/// A body position between elements: just after an element inside `<home>`, or before `</home>`.
fn body_point(rng: &mut Rng, t: &str, els: &[El]) -> usize {
    match pick_el(rng, els, |e| e.depth == 1) {
        Some(e) => e.end.min(t.len()),
        None => t.rfind("</home>").unwrap_or(t.len()),
    }
}

/// One to four mutations of one of `seeds`.
pub fn mutate_home(rng: &mut Rng, seeds: &[&str]) -> String {
    let mut t = rng.pick(seeds).to_string();
    for _ in 0..1 + rng.below(4) {
        mutate_once(rng, &mut t);
    }
    t
}

/// One mutation; does nothing when it finds nothing to work on.
pub fn mutate_once(rng: &mut Rng, t: &mut String) {
    let els = elements(t);
    let any = |e: &El| e.depth >= 1;
    let piece = |e: &El| PIECES.contains(&e.name.as_str());
    match rng.below(22) {
        // A duplicated element, right after itself or elsewhere in the body.
        0 => {
            if let Some(e) = pick_el(rng, &els, any) {
                let copy = t[e.start..e.end.min(t.len())].to_string();
                let at = if rng.one_in(2) { e.end.min(t.len()) } else { body_point(rng, t, &els) };
                t.insert_str(at, &format!("\n  {copy}"));
            }
        }
        // An element nested inside a piece (or a group, a room, a point).
        1 => {
            let (Some(outer), Some(inner)) = (pick_el(rng, &els, |e| piece(e) || e.name == "room" || e.name == "point"), pick_el(rng, &els, any)) else { return };
            let copy = t[inner.start..inner.end.min(t.len())].to_string();
            if outer.self_closing {
                let slash = outer.head_end - 2;
                t.replace_range(slash..outer.head_end, &format!(">{copy}</{}>", outer.name));
            } else {
                t.insert_str(outer.head_end, &copy);
            }
        }
        // Pieces wrapped in a furniture group, or an unknown element, or a second <home>.
        2 => {
            let Some(e) = pick_el(rng, &els, |e| piece(e) || e.name == "room") else { return };
            let (open, close) = match rng.below(3) {
                0 => ("<furnitureGroup name='Group' x='100' y='100' width='50' depth='50' height='50'>", "</furnitureGroup>"),
                1 => ("<x:wrap xmlns:x='urn:x'>", "</x:wrap>"),
                _ => ("<home>", "</home>"),
            };
            let end = e.end.min(t.len());
            t.insert_str(end, close);
            t.insert_str(e.start, open);
        }
        // An entity in an attribute value: the value itself, a number, a multi-byte or
        // control-character text; whole or as part of the value.
        3 => {
            let Some(e) = pick_el(rng, &els, any) else { return };
            let attrs = attributes(t, e);
            if attrs.is_empty() {
                return;
            }
            let (_, r) = rng.pick(&attrs).clone();
            let name = id(rng);
            let value = match rng.below(4) {
                0 => t[r.clone()].to_string(),
                1 => rng.pick(NUMBERS).to_string(),
                2 => rng.pick(WIDE).to_string(),
                _ => rng.pick(CONTROL).to_string(),
            };
            let reference = match rng.below(3) {
                0 => format!("&{name};"),
                1 => format!("{}&{name};", &t[r.clone()]),
                _ => format!("&{name};&{name};"),
            };
            t.replace_range(r, &reference);
            declare(t, &format!("<!ENTITY {name} '{}'>", value.replace('\'', "&#39;")));
        }
        // An entity holding a whole element, referenced twice or more (and the original kept
        // or not).
        4 => {
            let Some(e) = pick_el(rng, &els, |e| e.depth >= 1 && (piece(e) || e.name == "room" || e.name == "level")) else { return };
            let copy = t[e.start..e.end.min(t.len())].replace('"', "&#34;").replace('%', "&#37;");
            let name = id(rng);
            let refs = format!("&{name};").repeat(2 + rng.below(3));
            if rng.one_in(2) {
                t.replace_range(e.start..e.end.min(t.len()), &refs);
            } else {
                let at = body_point(rng, t, &els);
                t.insert_str(at, &refs);
            }
            declare(t, &format!("<!ENTITY {name} \"{copy}\">"));
        }
        // Entity bombs: a big entity referenced many times, nested expansions, recursion,
        // external and parameter entities (none may be fetched or hang the reader).
        5 => {
            let Some(e) = pick_el(rng, &els, any) else { return };
            let (a, b) = (id(rng), id(rng));
            let (decl, reference) = match rng.below(5) {
                0 => (format!("<!ENTITY {a} '{}'>", "x".repeat(100 + rng.below(2000))), format!("&{a};").repeat(10 + rng.below(2000))),
                1 => (format!("<!ENTITY {a} '{}'><!ENTITY {b} '{}'>", "lol".repeat(10 + rng.below(100)), format!("&{a};").repeat(10 + rng.below(100))), format!("&{b};").repeat(1 + rng.below(100))),
                2 => {
                    let mut d = format!("<!ENTITY {a}0 'ha'>");
                    let levels = 3 + rng.below(8);
                    for k in 1..=levels {
                        d += &format!("<!ENTITY {a}{k} '{}'>", format!("&{a}{};", k - 1).repeat(10));
                    }
                    (d, format!("&{a}{levels};"))
                }
                3 => (format!("<!ENTITY {a} '&{b};'><!ENTITY {b} '&{a};'>"), format!("&{a};")),
                _ => (format!("<!ENTITY % {a} 'x'><!ENTITY {b} SYSTEM 'file:///etc/passwd'>%{a};"), format!("&{b};")),
            };
            declare(t, &decl);
            let els = elements(t);
            let Some(e) = els.iter().find(|x| x.name == e.name && x.depth == e.depth) else { return };
            if rng.one_in(2) && !e.self_closing {
                t.insert_str(e.head_end, &reference);
            } else {
                let attr = rng.text(&["description", "name", "x", "level", "id"]);
                let e = e.clone();
                set_attr(t, &e, attr, &reference);
            }
        }
        // A namespace declaration and a prefixed duplicate of an attribute; a default
        // namespace; a prefixed element; an undeclared prefix.
        6 => {
            let Some(e) = pick_el(rng, &els, |_| true) else { return };
            let attrs = attributes(t, e);
            let attr = attrs.get(rng.below(attrs.len().max(1))).map_or("x".to_string(), |a| a.0.clone());
            let value = rng.text(&["999", "", "level1", "€", "-1e6"]);
            let add = match rng.below(5) {
                0 => format!(" xmlns:n='u' n:{attr}='{value}'"),
                1 => " xmlns='http://www.eteks.com/sweethome3d'".to_string(),
                2 => format!(" n:{attr}='{value}'"),
                3 => format!(" xmlns:n='' n:{attr}='1'"),
                _ => format!(" xmlns:xml='urn:x' xml:{attr}='{value}'"),
            };
            if rng.one_in(4) && e.depth >= 1 {
                // The element itself under a prefix.
                let (start, name) = (e.start, e.name.clone());
                if !e.self_closing && let Some(c) = t[start..].find(&format!("</{name}>")) {
                    t.replace_range(start + c..start + c + name.len() + 3, &format!("</n:{name}>"));
                }
                t.replace_range(start + 1..start + 1 + name.len(), &format!("n:{name} xmlns:n='urn:n'"));
            } else {
                t.insert_str(e.start + 1 + e.name.len(), &add);
            }
        }
        // An attribute flood: hundreds or thousands of attributes on one element, the same
        // name twice, many namespace declarations.
        7 => {
            let Some(e) = pick_el(rng, &els, |_| true) else { return };
            let n = 100 + rng.below(4000);
            let flood: String = match rng.below(4) {
                0 => (0..n).map(|i| format!(" a{i}='{i}'")).collect(),
                1 => (0..n).map(|i| format!(" xmlns:p{i}='u{i}'")).collect(),
                2 => (0..n.min(500)).map(|i| format!(" xmlns:p{i}='u' p{i}:x='{i}'")).collect(),
                _ => format!(" x='1' x='{}'", rng.pick(NUMBERS)),
            };
            t.insert_str(e.start + 1 + e.name.len(), &flood);
        }
        // Multi-byte names and values, at the ends of strings.
        8 => {
            let Some(e) = pick_el(rng, &els, any) else { return };
            let w = rng.text(WIDE);
            match rng.below(4) {
                0 => {
                    let attr = rng.text(&["name", "description", "id", "level", "catalogId", "model", "creator"]);
                    let e = e.clone();
                    set_attr(t, &e, attr, &w.repeat(1 + rng.below(3)));
                }
                1 => {
                    let attrs = attributes(t, e);
                    if let Some((_, r)) = attrs.get(rng.below(attrs.len().max(1))).cloned() {
                        if rng.one_in(2) { t.insert_str(r.end, w) } else { t.insert_str(r.start, w) }
                    }
                }
                2 => t.insert_str(e.start + 1 + e.name.len(), &format!(" n{w}='{w}'")),
                _ => {
                    // A multi-byte element name.
                    t.insert_str(e.start + 1 + e.name.len(), w);
                }
            }
        }
        // Control characters (raw and as references) in names and descriptions.
        9 => {
            let Some(e) = pick_el(rng, &els, |e| piece(e) || e.name == "room" || e.name == "level").cloned() else { return };
            let attr = rng.text(&["description", "name", "level", "id"]);
            let c = rng.pick(CONTROL);
            let v = match rng.below(3) {
                0 => c.to_string(),
                1 => format!("Double bed{c}"),
                _ => format!("{c}Wardrobe{c}"),
            };
            set_attr(t, &e, attr, &v);
        }
        // Levels: added (heights and elevations odd), renamed, twice the same id; rooms and
        // pieces put on one.
        10 => {
            let level = rng.text(LEVEL_IDS);
            match rng.below(4) {
                0 => {
                    let h = if rng.one_in(2) { "250" } else { rng.pick(NUMBERS) };
                    let at = t.find("<home").and_then(|h| t[h..].find('>').map(|g| h + g + 1)).unwrap_or(0);
                    t.insert_str(at, &format!("\n  <level id='{level}' name='Level €' elevation='{}' height='{h}' elevationIndex='{}'/>", rng.pick(NUMBERS), rng.below(3)));
                }
                1 => {
                    if let Some(e) = pick_el(rng, &els, |e| e.name == "level").cloned() {
                        set_attr(t, &e, "id", level);
                    }
                }
                _ => {
                    for _ in 0..1 + rng.below(3) {
                        let els = elements(t);
                        if let Some(e) = pick_el(rng, &els, |e| piece(e) || e.name == "room").cloned() {
                            set_attr(t, &e, "level", level);
                        }
                    }
                }
            }
        }
        // A room copied onto another level (the same floor twice), with or without its pieces.
        11 => {
            let Some(room) = pick_el(rng, &els, |e| e.name == "room") else { return };
            let copy = t[room.start..room.end.min(t.len())].to_string();
            let mut copies = vec![copy];
            if rng.one_in(2) {
                copies.extend(els.iter().filter(|e| e.depth == 1 && piece(e)).map(|e| t[e.start..e.end.min(t.len())].to_string()));
            }
            let level = rng.pick(LEVEL_IDS).to_string();
            let mut add = String::new();
            for c in copies {
                let mut c = c;
                let e = elements(&c).into_iter().next();
                if let Some(e) = e {
                    set_attr(&mut c, &e, "level", &level);
                }
                add += &format!("\n  {c}");
            }
            let at = t.rfind("</home>").unwrap_or(t.len());
            t.insert_str(at, &add);
        }
        // Two elements swapped (rooms before pieces, a level after what stands on it).
        12 => {
            let tops: Vec<&El> = els.iter().filter(|e| e.depth == 1 && e.end <= t.len()).collect();
            if tops.len() < 2 {
                return;
            }
            let (a, b) = (tops[rng.below(tops.len())].clone(), tops[rng.below(tops.len())].clone());
            let (a, b) = if a.start < b.start { (a, b) } else { (b, a) };
            if a.end > b.start {
                return;
            }
            let (ta, tb) = (t[a.start..a.end].to_string(), t[b.start..b.end].to_string());
            t.replace_range(b.start..b.end, &ta);
            t.replace_range(a.start..a.end, &tb);
        }
        // The end of the document: no </home>, cut after an element, something after it.
        13 => match rng.below(4) {
            0 => {
                if let Some(i) = t.rfind("</home>") {
                    t.replace_range(i..i + 7, "");
                }
            }
            1 => {
                if let Some(e) = pick_el(rng, &els, any) {
                    t.truncate(e.end.min(t.len()));
                }
            }
            2 => t.push_str(rng.text(&["<home/>", "text", "<!-- c -->", "&amp;", "]]>", "<?pi x?>"])),
            _ => t.push_str("</home>"),
        },
        // Odd numbers in numeric attributes.
        14 => {
            let Some(e) = pick_el(rng, &els, any) else { return };
            let attrs: Vec<_> = attributes(t, e).into_iter().filter(|(_, r)| t[r.clone()].parse::<f64>().is_ok()).collect();
            if let Some((_, r)) = attrs.get(rng.below(attrs.len().max(1))).cloned() {
                t.replace_range(r, rng.text(NUMBERS));
            }
        }
        // Floors: points removed (too few), repeated, thousands, collinear, reversed.
        15 => {
            let Some(room) = pick_el(rng, &els, |e| e.name == "room" && !e.self_closing).cloned() else { return };
            let points: Vec<El> = els.iter().filter(|p| p.name == "point" && p.start > room.start && p.end <= room.end).cloned().collect();
            let (Some(first), Some(last)) = (points.first(), points.last()) else { return };
            let span = first.start..last.end;
            let texts: Vec<String> = points.iter().map(|p| t[p.start..p.end].to_string()).collect();
            let new: String = match rng.below(5) {
                0 => texts.iter().take(rng.below(3)).cloned().collect(),
                1 => texts.iter().flat_map(|p| std::iter::repeat_n(p.clone(), 1 + rng.below(3))).collect(),
                2 => {
                    let n = 100 + rng.below(3000);
                    (0..n).map(|k| {
                        let a = k as f32 / n as f32 * std::f32::consts::TAU;
                        format!("<point x='{}' y='{}'/>", 200.0 + 150.0 * a.cos(), 150.0 + 100.0 * a.sin())
                    }).collect()
                }
                3 => (0..4).map(|k| format!("<point x='{}' y='0'/>", k * 10)).collect(),
                _ => texts.iter().rev().cloned().collect(),
            };
            t.replace_range(span, &new);
        }
        // An attribute removed, or written twice.
        16 => {
            let Some(e) = pick_el(rng, &els, any) else { return };
            let attrs = attributes(t, e);
            let Some((name, r)) = attrs.get(rng.below(attrs.len().max(1))).cloned() else { return };
            let Some(at) = t[e.start..r.start].rfind(name.as_str()) else { return };
            let whole = e.start + at..r.end + 1;
            if rng.one_in(2) {
                t.replace_range(whole, "");
            } else {
                let copy = t[whole.clone()].to_string();
                t.insert_str(whole.end, &format!(" {copy}"));
            }
        }
        // Comments, CDATA, processing instructions and text between or inside elements.
        17 => {
            let at = body_point(rng, t, &els);
            t.insert_str(at, rng.text(&["<!-- <room/> -->", "<![CDATA[<pieceOfFurniture/>]]>", "<?editroom x?>", "text &amp; more", "&#x20AC;", "&lt;room/&gt;", "<!---->"]));
        }
        // A tag renamed to another of the format's.
        18 => {
            let Some(e) = pick_el(rng, &els, any).cloned() else { return };
            let to = rng.text(TAGS);
            if !e.self_closing && let Some(c) = t[e.start..].find(&format!("</{}>", e.name)) {
                let c = e.start + c;
                t.replace_range(c + 2..c + 2 + e.name.len(), to);
            }
            t.replace_range(e.start + 1..e.start + 1 + e.name.len(), to);
        }
        // The prolog: a byte-order mark, XML 1.1, another encoding, an external DTD.
        19 => {
            let (from, to) = match rng.below(5) {
                0 => ("", "\u{feff}"),
                1 => ("<?xml version='1.0'?>", "<?xml version='1.1'?>"),
                2 => ("<?xml version='1.0'?>", "<?xml version='1.0' encoding='UTF-16'?>"),
                3 => ("<?xml version='1.0'?>", "<?xml version='1.0'?><!DOCTYPE home SYSTEM 'http://www.sweethome3d.com/SweetHome3D.dtd'>"),
                _ => ("<?xml version='1.0'?>", ""),
            };
            if from.is_empty() { t.insert_str(0, to) } else { *t = t.replacen(from, to, 1) }
        }
        // What a piece is: names and catalog ids that map to categories, hidden or not,
        // models named in other ways.
        20 => {
            let Some(e) = pick_el(rng, &els, piece).cloned() else { return };
            match rng.below(4) {
                0 => set_attr(t, &e, "name", rng.text(NAMES)),
                1 => set_attr(t, &e, "catalogId", rng.text(CATALOG_IDS)),
                2 => set_attr(t, &e, "visible", rng.text(&["false", "true", "FALSE", ""])),
                _ => set_attr(t, &e, "model", rng.text(MODELS)),
            }
        }
        // Many copies of one piece (wide homes).
        _ => {
            let Some(e) = pick_el(rng, &els, |e| e.depth == 1 && piece(e)) else { return };
            let copy = format!("\n  {}", &t[e.start..e.end.min(t.len())]);
            let at = e.end.min(t.len());
            t.insert_str(at, &copy.repeat(10 + rng.below(500)));
        }
    }
}
