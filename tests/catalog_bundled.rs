//! The bundled CC0 starter catalog: it loads, stays small, covers the common categories with
//! real meshes, credits its authors, and every demo-room object resolves to a mesh.

use std::path::Path;

use editroom::catalog::{Catalog, Limits, MeshSource, paths};
use editroom::scene::{self, Category};

fn dir_size(p: &Path) -> u64 {
    std::fs::read_dir(p).unwrap().flatten().map(|e| if e.path().is_dir() { dir_size(&e.path()) } else { e.metadata().unwrap().len() }).sum()
}

#[test]
fn bundled_catalog_is_small_complete_and_credited() {
    let dir = paths::assets_dir().join("catalog");
    let bytes = dir_size(&dir);
    assert!(bytes < 12 * 1024 * 1024, "assets/catalog is {bytes} bytes");
    let credits = std::fs::read_to_string(dir.join("CREDITS.md")).unwrap();
    assert!(credits.contains("CC0") || credits.contains("Creative Commons Zero"));

    let cat = Catalog::bundled();
    assert!(cat.warnings.is_empty(), "{:?}", cat.warnings);
    assert!(cat.len() >= 40, "{} items", cat.len());
    use Category::*;
    let common = [
        Armchair, Bookshelf, Cabinet, Chair, CoffeeTable, Desk, DoubleBed, Nightstand, PendantLamp, Shelf, SingleBed, Sofa, Stool, Table, TvStand, Wardrobe,
        DiningChair, DiningTable, LShapedSofa, LoungeChair, LoveseatSofa, MultiSeatSofa, WineCabinet, ConsoleTable, CornerSideTable,
    ];
    for c in common {
        let items: Vec<_> = cat.of_category(c).filter(|i| i.has_own_mesh()).collect();
        assert!(!items.is_empty(), "no bundled mesh for {c}");
    }
    for item in cat.items() {
        assert!(matches!(item.mesh, MeshSource::Bundled { .. }));
        assert!(!item.creator.is_empty() && item.license.contains("CC0"), "{}", item.id);
        assert!(credits.contains(&item.creator), "CREDITS.md does not name {}", item.creator);
        let m = cat.mesh_of(&item.id).unwrap();
        m.check(&Limits::default(), &item.id).unwrap();
        assert!(cat.icon(&item.id).is_some(), "{} has no icon", item.id);
        assert!(item.size.iter().all(|&s| s > 0.01 && s < 4.0), "{}: {:?}", item.id, item.size);
    }
}

#[test]
fn demo_objects_resolve_to_meshes_and_descriptions_borrow_them() {
    let mut cat = Catalog::bundled();
    let n = cat.add_descriptions(&paths::assets_dir().join("data/furniture_descriptions.json")).unwrap();
    assert_eq!(n, 3417);
    for room in ["bedroom", "living_room", "dining_room"] {
        let s = scene::load(&paths::assets_dir().join(format!("scenes/{room}.room.json"))).unwrap();
        for o in &s.objects {
            let r = cat.resolve_object(o);
            assert!(r.mesh.triangle_count() > 0);
            if o.category != Category::CeilingLamp {
                assert!(r.item.is_some(), "{room}: {} has no mesh", o.id);
            }
        }
    }
    // A description item borrows the closest mesh of its category.
    let d = cat.of_category(Category::Nightstand).find(|i| !i.has_own_mesh()).unwrap().clone();
    let r = cat.resolve(d.category, Some(&d.id), d.size, &d.description);
    assert_eq!(cat.get(r.item.as_deref().unwrap()).unwrap().category, Category::Nightstand);
    assert!(cat.icon(&d.id).is_some(), "description items show the icon of the mesh they borrow");
}
