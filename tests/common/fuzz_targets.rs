//! The targets: every parser of user input with its seed corpus, how an accepted input is
//! read back, and the small files the seeds are made of.

use std::io::Write;
use std::path::Path;

use editroom::catalog::archive::FileSource;
use editroom::catalog::{Catalog, ImportError, Limits};

use super::{Target, Verdict, failed, note, parsed, tree, xml, zip_home};

/// Files in memory, for the model importers.
pub struct MemSource(pub Vec<(String, Vec<u8>)>);

impl FileSource for MemSource {
    fn read(&self, path: &str) -> Result<Vec<u8>, ImportError> {
        self.0.iter().find(|(p, _)| p == path).map(|(_, b)| b.clone()).ok_or_else(|| ImportError::Missing(path.to_string()))
    }
    fn exists(&self, path: &str) -> bool {
        self.0.iter().any(|(p, _)| p == path)
    }
    fn describe(&self) -> String {
        "memory".into()
    }
}

pub fn repo(rel: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

pub fn text_of(b: &[u8]) -> Result<&str, String> {
    std::str::from_utf8(b).map_err(|e| e.to_string())
}

pub fn bedroom() -> editroom::scene::Scene {
    editroom::scene::io::from_json_str(&String::from_utf8(repo("assets/scenes/bedroom.room.json")).unwrap()).unwrap()
}

fn png(w: u32, h: u32) -> Vec<u8> {
    let img = image::RgbaImage::from_fn(w, h, |x, y| image::Rgba([(x * 40) as u8, (y * 40) as u8, 90, 255]));
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

fn jpeg(w: u32, h: u32) -> Vec<u8> {
    let img = image::RgbImage::from_fn(w, h, |x, y| image::Rgb([(x * 30) as u8, 120, (y * 30) as u8]));
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Jpeg).unwrap();
    out.into_inner()
}

const CUBE_OBJ: &str = "mtllib cube.mtl\nv 0 0 0\nv 40 0 0\nv 40 80 0\nv 0 80 0\nv 0 0 20\nv 40 0 20\nv 40 80 20\nv 0 80 20\nvt 0 0\nvt 1 0\nvt 1 1\nusemtl wood\nf 1/1 2/2 3/3 4/1\nf 5/1 6/2 7/3 8/1\nf 1/1 5/2 6/3 2/1\n";
const CUBE_MTL: &str = "newmtl wood\nKd 0.6 0.4 0.2\nmap_Kd wood.png\n";

fn triangle_gltf() -> Vec<u8> {
    let mut buf = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0, 0.5] {
        buf.extend_from_slice(&v.to_le_bytes());
    }
    for i in [0u16, 1, 2, 0] {
        buf.extend_from_slice(&i.to_le_bytes());
    }
    use base64::Engine;
    let uri = format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&buf));
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
        "buffers":[{{"byteLength":{},"uri":"{uri}"}}],
        "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":6}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,2,0.5]}},
                     {{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}}]}}"#,
        buf.len()
    )
    .into_bytes()
}

fn sh3f() -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    let mut z = zip::ZipWriter::new(&mut out);
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let props = "id=Fuzz#Lib\nname=Fuzz\nlicense=CC0\n\nid#1=Fuzz#box\nname#1=Box\ncategory#1=Bedroom\nmodel#1=/lib/cube.obj\nicon#1=/lib/icon.png\nwidth#1=40\ndepth#1=20\nheight#1=80\n";
    for (name, bytes) in [("PluginFurnitureCatalog.properties", props.as_bytes().to_vec()), ("lib/cube.obj", CUBE_OBJ.as_bytes().to_vec()), ("lib/cube.mtl", CUBE_MTL.as_bytes().to_vec()), ("lib/wood.png", png(4, 4)), ("lib/icon.png", png(8, 8))] {
        z.start_file(name, opts).unwrap();
        z.write_all(&bytes).unwrap();
    }
    z.finish().unwrap();
    out.into_inner()
}

/// A scene read back: saved and parsed again it is the same; exported as glTF, the file reads
/// as glTF and holds the same object boxes (1 input in `GLB_EVERY`).
fn scene_read_back(s: &editroom::scene::Scene, catalog: &Catalog, input: &[u8]) -> Result<(), Verdict> {
    let text = editroom::scene::io::to_json_string(s);
    let again = editroom::scene::io::from_json_str(&text).map_err(|e| failed(format!("an accepted scene, saved, does not open again: {e}")))?;
    if &again != s {
        return Err(failed("an accepted scene, saved and opened again, is not the same scene"));
    }
    if !(input.len() + input.first().copied().unwrap_or(0) as usize).is_multiple_of(GLB_EVERY) {
        return Ok(());
    }
    note("scene: glb read back");
    let (glb, _) = editroom::interchange::glb::to_glb(s, catalog).map_err(|e| failed(format!("an accepted scene does not export as glTF: {e}")))?;
    let src = MemSource(vec![("a.glb".into(), glb.clone())]);
    editroom::catalog::gltf_import::load(&src, "a.glb", &Limits::default()).map_err(|e| failed(format!("the glTF export of an accepted scene does not read as glTF: {e}")))?;
    let boxes = editroom::interchange::glb::read_boxes(&glb).map_err(|e| failed(format!("the glTF export's boxes do not read: {e}")))?;
    if boxes.len() != s.objects.len() {
        return Err(failed(format!("{} objects exported as glTF, {} read back", s.objects.len(), boxes.len())));
    }
    let close = |a: f32, b: f32| (a - b).abs() <= 1e-3 + 1e-5 * a.abs().max(b.abs());
    for (o, b) in s.objects.iter().zip(&boxes) {
        if b.id != o.id || (0..3).any(|k| !close(b.position[k], o.position[k])) {
            return Err(failed(format!("{} exported as glTF at {:?} reads back as {} at {:?}", o.id, o.position, b.id, b.position)));
        }
    }
    Ok(())
}

/// One accepted scene in this many is exported as glTF and read back: every one in a release
/// build (about 25 ms each), one in 10 in the suite's debug build (about 170 ms each).
const GLB_EVERY: usize = if cfg!(debug_assertions) { 10 } else { 1 };

/// `Home.xml` read back: every byte range the export patches lies on character boundaries of
/// the text, and a plain number's range holds the number the piece was read with.
fn home_xml_read_back(h: &editroom::interchange::home_xml::HomeXml) -> Result<(), Verdict> {
    let t = &h.text;
    if !t.is_char_boundary(h.home_end) {
        return Err(failed(format!("the end of <home> ({}) is not on a character boundary", h.home_end)));
    }
    for (i, p) in h.pieces.iter().enumerate() {
        let Some(element) = t.get(p.element.clone()) else {
            return Err(failed(format!("piece {i}: its element's range {:?} is not text of the file", p.element)));
        };
        if !element.starts_with('<') || !t.is_char_boundary(p.insert_at) {
            return Err(failed(format!("piece {i}: its element or insertion point is not where it is")));
        }
        for (name, r) in &p.values {
            let Some(v) = t.get(r.clone()) else {
                return Err(failed(format!("piece {i}: the range {r:?} of {name} is not text of the file")));
            };
            let read = match name.as_str() {
                "x" => p.x,
                "y" => p.y,
                "width" => p.width,
                "depth" => p.depth,
                "height" => p.height,
                "elevation" => p.elevation,
                "angle" => p.angle,
                _ => continue,
            };
            if let Ok(x) = v.trim().parse::<f32>()
                && !v.contains('&')
                && x != read
            {
                return Err(failed(format!("piece {i}: {name} reads {read} but its range holds {v:?}")));
            }
        }
    }
    Ok(())
}

/// Every parser of user input, with its seed corpus.
pub fn targets() -> Vec<Target> {
    let limits = Limits::default();
    let catalog = std::rc::Rc::new(Catalog::bundled());
    let scene = bedroom();
    let scene2 = scene.clone();
    let scenes: Vec<Vec<u8>> = ["assets/scenes/bedroom.room.json", "assets/scenes/living_room.room.json", "tests/data/rooms/bedroom_attic.room.json"].iter().map(|p| repo(p)).collect();
    let tmp = zip_home::scratch("sh3f");
    let flat = repo("tests/data/homes/flat.Home.xml");
    let homes: Vec<String> = vec![String::from_utf8(flat.clone()).unwrap(), xml::LEVELS_HOME_XML.to_string()];
    let scene_catalog = catalog.clone();
    vec![
        Target::new(
            "scene",
            scenes,
            true,
            Box::new(move |b| {
                let s = editroom::scene::io::from_json_str(text_of(b)?).map_err(|e| e.to_string())?;
                let _ = editroom::report::SceneSummary::of(&s);
                parsed();
                scene_read_back(&s, &scene_catalog, b)
            }),
        ),
        Target::new(
            "ops",
            [r#"[{"op":"translate","target":"desk-1","direction":"left","distance":0.5}]"#, r#"[{"op":"rotate","target":"chair-1","angle":90},{"op":"scale","target":"wardrobe-1","factor":0.9}]"#, r#"{"op":"add","category":"nightstand","description":"a small nightstand","relation":"right of","reference":"double_bed-1"}"#, r#"[{"op":"remove","target":"stool-1"},{"op":"replace","target":"desk-1","category":"desk","description":"a glass desk"}]"#]
                .iter()
                .map(|s| s.as_bytes().to_vec())
                .collect(),
            true,
            Box::new(move |b| {
                let ops = editroom::ops::parse_ops(text_of(b)?)?;
                editroom::planner::check_ops(&scene, &ops).map_err(|(i, e)| format!("op {i}: {e}"))?;
                parsed();
                // Read back: the ops as JSON parse to the same ops.
                let text = serde_json::to_string(&ops).map_err(|e| failed(format!("accepted ops do not serialise: {e}")))?;
                match editroom::ops::parse_ops(&text) {
                    Ok(again) if again == ops => Ok(()),
                    Ok(_) => Err(failed(format!("accepted ops written as {text} read back different"))),
                    Err(e) => Err(failed(format!("accepted ops written as {text} do not parse: {e}"))),
                }
            }),
        ),
        Target::new(
            "planner",
            ["move the bed 30 cm left", "rotate the desk 90 degrees and add a nightstand closely right of the wardrobe", "make the wardrobe 10% smaller", "remove the stool", "move the desk a quarter metre back", "put a stool in front of the desk, then turn the chair to face the bed"].iter().map(|s| s.as_bytes().to_vec()).collect(),
            true,
            Box::new(move |b| {
                use editroom::planner::Planner;
                editroom::planner::RulesPlanner::new().plan(&scene2, text_of(b)?).map(|_| ()).map_err(|e| e.to_string().into())
            }),
        ),
        #[cfg(feature = "gui")]
        Target::new("settings", vec![serde_json::to_vec_pretty(&editroom::app::settings::Settings::default()).unwrap()], true, Box::new(|b| editroom::app::settings::Settings::from_json_str(text_of(b)?).map(|_| ()).map_err(Verdict::from))),
        Target::new(
            "home_xml",
            homes.iter().map(|h| h.as_bytes().to_vec()).collect(),
            true,
            Box::new(|b| {
                let h = editroom::interchange::home_xml::parse(text_of(b)?.to_string())?;
                parsed();
                home_xml_read_back(&h)
            }),
        )
        .aware(move |rng| {
            let seeds: Vec<&str> = homes.iter().map(String::as_str).collect();
            xml::mutate_home(rng, &seeds).into_bytes()
        }),
        zip_home::target(catalog.clone(), &flat),
        tree::target(&bedroom()),
        Target::new(
            "obj",
            vec![CUBE_OBJ.as_bytes().to_vec()],
            true,
            Box::new(move |b| {
                let src = MemSource(vec![("a.obj".into(), b.to_vec()), ("cube.mtl".into(), CUBE_MTL.as_bytes().to_vec()), ("wood.png".into(), png(4, 4))]);
                editroom::catalog::obj::load(&src, "a.obj", &limits).map(|_| ()).map_err(|e| e.to_string().into())
            }),
        ),
        Target::new(
            "gltf",
            vec![triangle_gltf()],
            true,
            Box::new(move |b| {
                let src = MemSource(vec![("a.gltf".into(), b.to_vec())]);
                editroom::catalog::gltf_import::load(&src, "a.gltf", &limits).map(|_| ()).map_err(|e| e.to_string().into())
            }),
        ),
        Target::new("texture", vec![png(8, 8), jpeg(8, 8)], false, Box::new(move |b| editroom::catalog::texture::decode("fuzz", "fuzz", b, &limits).map(|_| ()).map_err(|e| e.to_string().into()))),
        Target::new(
            "sh3f",
            vec![sh3f()],
            false,
            Box::new(move |b| {
                let path = tmp.join("fuzz.sh3f");
                std::fs::write(&path, b).map_err(|e| e.to_string())?;
                let lib = editroom::catalog::Library::open(&path, &limits).map_err(|e| e.to_string())?;
                for entry in lib.entries.iter().take(4) {
                    let _ = lib.load_model(entry, &limits);
                }
                Ok(())
            }),
        ),
    ]
}
