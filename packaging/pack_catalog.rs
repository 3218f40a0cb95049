//! Builds the bundled CC0 starter catalog (`assets/catalog/`) from Debian's Blend Swap CC-0
//! Sweet Home 3D library:
//!
//! ```sh
//! cargo run --release --example pack_catalog -- /usr/share/sweethome3d/furniture/BlendSwap-CC-0.sh3f assets/catalog
//! ```
//!
//! Each chosen model is loaded through the same hardened importer the app uses, normalised to
//! the unit box, written as a compact `.erm` mesh, its textures downscaled to 256 px (JPEG when
//! opaque, PNG otherwise), its icon copied; then `catalog.json` and `CREDITS.md` are written.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use editroom::catalog::{BUNDLED_FORMAT, BundledCatalog, BundledItem, Library, Limits, TextureImage, binmesh};
use editroom::scene::Category;

/// (model folder in the library, our category, our description). A model may appear under
/// several categories; its mesh is stored once.
const CHOICES: &[(&str, Category, &str)] = &[
    ("bed2", Category::DoubleBed, "a wooden double bed with turned posts and a blue bedspread"),
    ("bedWithTexture", Category::DoubleBed, "a low double bed with a checked duvet and a wooden frame"),
    ("bed3", Category::DoubleBed, "a double bed with a white tufted headboard and a turquoise cover"),
    ("bed1", Category::SingleBed, "a metal-framed bed with a green cover"),
    ("babyRockingBed", Category::KidsBed, "a white wooden rocking crib"),
    ("bedsideTable2", Category::Nightstand, "a light wood nightstand with two drawers"),
    ("wardrobeWithSlidingDoors", Category::Wardrobe, "a tall black and white wardrobe with sliding doors"),
    ("cupboard", Category::ChildrenCabinet, "a white children's cupboard with colourful drawers"),
    ("cupboard", Category::Wardrobe, "a white cupboard with colourful drawers"),
    ("drawersCabinet", Category::Cabinet, "a light oak drawer cabinet with a marble top"),
    ("glassDoorCabinet", Category::Cabinet, "a light oak cabinet with a glass door"),
    ("glassDoorCabinet", Category::WineCabinet, "a light oak cabinet with a glass door"),
    ("highCabinet", Category::WineCabinet, "a tall oak cabinet with glass and drawers"),
    ("televisionCabinet", Category::TvStand, "a wooden TV cabinet with open shelves"),
    ("bookcase", Category::Bookshelf, "a wooden bookcase with glass doors"),
    ("verticalShelves", Category::Bookshelf, "a tall narrow white shelving unit"),
    ("shelves", Category::Shelf, "a white cube shelf with doors"),
    ("plasticChair", Category::Chair, "a lime green plastic chair with chrome legs"),
    ("chair", Category::Chair, "a dark brown upholstered chair"),
    ("chair2", Category::DiningChair, "a red upholstered banquet chair"),
    ("osakaChair", Category::Chair, "a light plywood chair"),
    ("designChair", Category::Chair, "a white tulip chair with a blue cushion"),
    ("sillaBlanca", Category::Chair, "a white shell chair with a green seat"),
    ("oakChair", Category::DiningChair, "a carved oak dining chair"),
    ("chairWithCushion", Category::DiningChair, "a light wood cross-back chair with a denim cushion"),
    ("thonet", Category::DiningChair, "a black bentwood Thonet chair"),
    ("thonet", Category::ChineseChair, "a black bentwood chair"),
    ("antiqueChair", Category::DressingChair, "an antique chair with an oval cane back"),
    ("silla2", Category::Stool, "a wooden bar stool with a chrome base"),
    ("stool", Category::Stool, "a black metal bar stool"),
    ("stool2", Category::Stool, "a tall oak stool"),
    ("armchair2", Category::Armchair, "a white leather armchair"),
    ("winchesterArmchair", Category::Armchair, "a red leather chesterfield armchair"),
    ("modernArmchair", Category::LoungeChair, "a black leather cantilever lounge chair"),
    ("couch", Category::Sofa, "a beige three-seat couch on chrome legs"),
    ("couch", Category::MultiSeatSofa, "a beige three-seat couch on chrome legs"),
    ("winchesterSofa", Category::MultiSeatSofa, "a red leather chesterfield sofa"),
    ("winchesterSofa", Category::Sofa, "a red leather chesterfield sofa"),
    ("sofa2", Category::LoveseatSofa, "a beige two-seat sofa"),
    ("L_shaped_sofa", Category::LShapedSofa, "a white L-shaped leather sofa"),
    ("sofa", Category::LShapedSofa, "a black leather corner sofa"),
    ("couch2", Category::LShapedSofa, "a dark grey corner couch with a chaise"),
    ("relaxChair", Category::ChaiseLongueSofa, "a white chaise longue on a black steel frame"),
    ("table", Category::Table, "a long rustic wooden table"),
    ("table", Category::CoffeeTable, "a rustic wooden coffee table"),
    ("table", Category::ConsoleTable, "a rustic wooden console table"),
    ("tableWithTablecloth", Category::RoundEndTable, "a round table with a red checked tablecloth"),
    ("tableWithTablecloth", Category::CornerSideTable, "a round side table with a red checked tablecloth"),
    ("oakTable", Category::DiningTable, "a round oak pedestal dining table"),
    ("oakTable", Category::Table, "a round oak pedestal table"),
    ("desk", Category::Desk, "an orange wooden computer desk with shelves"),
    ("lbDesk", Category::Desk, "a grey desk on a white metal frame"),
    ("lbDesk", Category::DressingTable, "a simple grey table on a white frame"),
    ("lamp2", Category::PendantLamp, "a black chandelier with candle bulbs"),
    ("lamp2", Category::CeilingLamp, "a black chandelier with candle bulbs"),
];

/// Models with more triangles than this are simplified on a grid of this many cells a side.
const SIMPLIFY_ABOVE: usize = 8000;
const SIMPLIFY_CELLS: u32 = 110;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    anyhow::ensure!(args.len() == 3, "usage: pack_catalog LIBRARY.sh3f OUT_DIR");
    let lib_path = PathBuf::from(&args[1]);
    let out = PathBuf::from(&args[2]);
    let mut limits = Limits::default();
    limits.texture_downscale_side = 256;
    let lib = Library::open(&lib_path, &limits)?;
    for d in ["meshes", "textures", "icons"] {
        std::fs::create_dir_all(out.join(d))?;
    }
    let folder_of = |model: &str| model.split('/').nth(1).unwrap_or("").to_string();
    let mut packed: HashMap<String, (String, Option<String>)> = HashMap::new();
    let mut items = Vec::new();
    let mut credits: Vec<(String, String, String)> = Vec::new();
    let mut tex_names: HashMap<String, String> = HashMap::new();
    for (folder, category, description) in CHOICES {
        let entry = lib.entries.iter().find(|e| folder_of(&e.model) == *folder).ok_or_else(|| anyhow::anyhow!("{folder}: not in the library"))?;
        if !packed.contains_key(*folder) {
            let mut mesh = lib.load_model(entry, &limits)?;
            // Software rasterizers pay per triangle: cluster dense models down.
            let before = mesh.triangle_count();
            if before > SIMPLIFY_ABOVE {
                mesh.simplify(SIMPLIFY_CELLS);
                println!("{folder}: simplified {before} → {} triangles", mesh.triangle_count());
            }
            // Write textures once per image.
            let mut written: Vec<(Arc<TextureImage>, String)> = Vec::new();
            for p in &mesh.parts {
                if let Some(t) = &p.material.texture {
                    if tex_names.contains_key(&t.key) {
                        continue;
                    }
                    let opaque = t.rgba.chunks_exact(4).all(|px| px[3] == 255);
                    let name = format!("textures/{folder}_{}.{}", tex_names.len(), if opaque { "jpg" } else { "png" });
                    let img = image::RgbaImage::from_raw(t.width, t.height, t.rgba.clone()).unwrap();
                    if opaque {
                        let rgb = image::DynamicImage::ImageRgba8(img).to_rgb8();
                        let mut f = std::io::BufWriter::new(std::fs::File::create(out.join(&name))?);
                        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut f, 82).encode_image(&rgb)?;
                    } else {
                        img.save(out.join(&name))?;
                    }
                    tex_names.insert(t.key.clone(), name.clone());
                    written.push((t.clone(), name));
                }
            }
            // Texture names are relative to the catalog folder.
            let bytes = binmesh::encode(&mesh, &|t: &TextureImage| tex_names[&t.key].clone());
            let mesh_name = format!("meshes/{folder}.erm");
            std::fs::write(out.join(&mesh_name), bytes)?;
            let icon = lib.icon_bytes(entry).map(|b| -> anyhow::Result<String> {
                let name = format!("icons/{folder}.png");
                std::fs::write(out.join(&name), b)?;
                Ok(name)
            }).transpose()?;
            println!("{folder}: {} vertices, {} triangles, {} parts, {} textures", mesh.vertices.len(), mesh.triangle_count(), mesh.parts.len(), written.len());
            packed.insert(folder.to_string(), (mesh_name, icon));
            credits.push((entry.name.clone(), entry.creator.clone(), folder.to_string()));
        }
        let (mesh_name, icon) = packed[*folder].clone();
        items.push(BundledItem {
            id: format!("cc0/{folder}-{}", category.name()),
            name: entry.name.clone(),
            category: *category,
            description: description.to_string(),
            size: entry.size,
            mesh: mesh_name,
            icon,
            creator: entry.creator.clone(),
            license: "CC0-1.0 (public domain)".into(),
            source: lib.name.clone(),
            origin: Some(entry.id.clone()),
        });
    }
    let cat = BundledCatalog { format: BUNDLED_FORMAT.into(), version: 1, items };
    std::fs::write(out.join("catalog.json"), serde_json::to_string_pretty(&cat)? + "\n")?;
    write_credits(&out, &lib, &credits)?;
    println!("{} items, {} models → {}", cat.items.len(), packed.len(), out.display());
    Ok(())
}

fn write_credits(out: &Path, lib: &Library, credits: &[(String, String, String)]) -> anyhow::Result<()> {
    let mut s = String::new();
    s.push_str("# Credits: the bundled starter catalog\n\n");
    s.push_str("Every model in `assets/catalog/` comes from the **Blend Swap CC-0** furniture library of\n");
    s.push_str("Sweet Home 3D (Debian package `sweethome3d-furniture`, file `BlendSwap-CC-0.sh3f`,\n");
    s.push_str(&format!("library \"{}\", licence: {}). The models were made by the Blend Swap\n", lib.name, lib.license));
    s.push_str("authors listed below, published on <https://www.blendswap.com> under the Creative Commons Zero\n");
    s.push_str("licence (public domain, <https://creativecommons.org/publicdomain/zero/1.0/>), and cleaned and\n");
    s.push_str("converted to OBJ by Emmanuel Puybaret / eTeks for Sweet Home 3D. CC0 asks for no attribution;\n");
    s.push_str("we give it anyway.\n\n");
    s.push_str("EditRoom converted them with `packaging/pack_catalog.rs`: meshes normalised to a unit box and\n");
    s.push_str("stored as `.erm` (see `src/catalog/binmesh.rs`), textures downscaled to 256 px, icons kept.\n\n");
    s.push_str("| Model | Author | Folder in the library |\n|---|---|---|\n");
    for (name, creator, folder) in credits {
        s.push_str(&format!("| {name} | {creator} | `blendswap-cc-0/{folder}` |\n"));
    }
    s.push_str("\nThe other Sweet Home 3D libraries (Blend Swap CC-BY, Kator Legaz, Reallusion, Scopia) are\n");
    s.push_str("CC-BY 3.0: EditRoom never bundles them; it reads them at run time when they are installed\n");
    s.push_str("(`/usr/share/sweethome3d/furniture/`) and shows their attribution in the catalog panel.\n");
    std::fs::write(out.join("CREDITS.md"), s)?;
    Ok(())
}
