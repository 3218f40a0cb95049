//! The catalog browser: filter by text and category, thumbnails, and "add" into the room (at the
//! free spot nearest the camera's target). Also imports OBJ/glTF models.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use super::command::{Command, CommandSender};
use super::document::Document;
use super::edit::Edit;
use super::view::ViewState;
use crate::catalog::{Catalog, CatalogItem, Sidecar};
use crate::scene::Category;

/// The browser's filter.
#[derive(Debug, Clone)]
pub struct CatalogFilter {
    pub text: String,
    pub category: Option<Category>,
    pub with_mesh_only: bool,
}

impl Default for CatalogFilter {
    fn default() -> Self {
        CatalogFilter { text: String::new(), category: None, with_mesh_only: true }
    }
}

#[derive(Default)]
pub struct CatalogPanel {
    thumbs: HashMap<String, Option<egui::TextureHandle>>,
    import_category: Option<Category>,
    /// The browser's filter (the panel's own state).
    pub filter: CatalogFilter,
}

const THUMB: f32 = 44.0;

impl CatalogPanel {
    /// Shows the items of `category` (after an import of one).
    pub fn show_category(&mut self, category: Category) {
        self.filter.text.clear();
        self.filter.category = Some(category);
    }

    fn thumb(&mut self, ctx: &egui::Context, catalog: &Catalog, item: &CatalogItem) -> Option<egui::TextureHandle> {
        if let Some(t) = self.thumbs.get(&item.id) {
            return t.clone();
        }
        let t = catalog.icon(&item.id).map(|img| {
            let ci = egui::ColorImage::from_rgba_unmultiplied([img.width as usize, img.height as usize], &img.rgba);
            ctx.load_texture(format!("thumb:{}", item.id), ci, egui::TextureOptions::LINEAR)
        });
        self.thumbs.insert(item.id.clone(), t.clone());
        t
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, doc: &Document, view: &ViewState, catalog: &Arc<Catalog>, tx: &CommandSender) {
        ui.heading("Catalog");
        let room = doc.scene().room.room_type;
        ui.horizontal(|ui| {
            ui.add(egui::TextEdit::singleline(&mut self.filter.text).hint_text("search").desired_width(110.0));
            let label = self.filter.category.map(|c| c.label()).unwrap_or_else(|| "all".into());
            egui::ComboBox::new("cat-filter", "kind").selected_text(label).width(100.0).show_ui(ui, |ui| {
                ui.selectable_value(&mut self.filter.category, None, "all");
                for &c in room.categories() {
                    ui.selectable_value(&mut self.filter.category, Some(c), c.label());
                }
            });
        });
        ui.checkbox(&mut self.filter.with_mesh_only, "models only (hide the 3,417 descriptions)");

        let needle = self.filter.text.to_lowercase();
        let filter = self.filter.clone();
        let items: Vec<&CatalogItem> = catalog
            .items()
            .iter()
            .filter(|i| room.allows(i.category))
            .filter(|i| filter.category.is_none_or(|c| i.category == c))
            .filter(|i| !filter.with_mesh_only || i.has_own_mesh())
            .filter(|i| needle.is_empty() || i.name.to_lowercase().contains(&needle) || i.description.to_lowercase().contains(&needle) || i.category.name().contains(&needle))
            .collect();
        ui.label(egui::RichText::new(format!("{} items", items.len())).small().weak());
        let row_h = THUMB + 6.0;
        let mut add: Option<Edit> = None;
        egui::ScrollArea::vertical().max_height(ui.available_height() - 90.0).auto_shrink([false, false]).show_rows(ui, row_h, items.len(), |ui, range| {
            for item in &items[range] {
                ui.horizontal(|ui| {
                    ui.set_height(THUMB);
                    match self.thumb(ui.ctx(), catalog, item) {
                        Some(t) => {
                            ui.add(egui::Image::new(&t).fit_to_exact_size(egui::vec2(THUMB, THUMB)));
                        }
                        None => {
                            let (r, _) = ui.allocate_exact_size(egui::vec2(THUMB, THUMB), egui::Sense::hover());
                            let c = crate::render::category_color(item.category);
                            ui.painter().rect_filled(r.shrink(6.0), 4.0, egui::Color32::from_rgb((c[0] * 255.0) as u8, (c[1] * 255.0) as u8, (c[2] * 255.0) as u8));
                        }
                    }
                    ui.vertical(|ui| {
                        let r = ui.label(egui::RichText::new(&item.name).strong());
                        r.on_hover_text(format!("{}\n{}", item.description, item.attribution()));
                        ui.label(egui::RichText::new(format!("{} · {:.2}×{:.2}×{:.2} m", item.category.label(), item.size[0], item.size[1], item.size[2])).small().weak());
                    });
                    ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                        if ui.button("Add").on_hover_text("add to the room").clicked() {
                            let t = view.camera().target;
                            add = Some(Edit::Add { category: item.category, description: item.description.clone(), size: item.size, asset: Some(item.id.clone()), near: [t[0], t[2]] });
                        }
                    });
                });
            }
        });
        if let Some(e) = add {
            tx.send(Command::Edit(e));
        }

        ui.separator();
        ui.horizontal(|ui| {
            let label = self.import_category.map(|c| c.label()).unwrap_or_else(|| "category…".into());
            egui::ComboBox::new("import-cat", "as").selected_text(label).width(100.0).show_ui(ui, |ui| {
                for &c in room.categories() {
                    ui.selectable_value(&mut self.import_category, Some(c), c.label());
                }
            });
            let can = self.import_category.is_some();
            if ui.add_enabled(can, egui::Button::new("Import model…")).on_disabled_hover_text("choose its category first").clicked() {
                self.import(tx);
            }
        });
        // Attribution of the sources in use (CC-BY libraries must be credited).
        let libs: Vec<String> = catalog.libraries().iter().map(|l| format!("{} — {}", l.name, l.license)).collect();
        if !libs.is_empty() {
            egui::CollapsingHeader::new(egui::RichText::new(format!("{} furniture libraries (credits)", libs.len())).small()).show(ui, |ui| {
                ui.label(egui::RichText::new("Bundled starter set: Blend Swap CC-0 models (see assets/catalog/CREDITS.md)").small());
                for l in libs {
                    ui.label(egui::RichText::new(l).small());
                }
            });
        }
    }

    fn import(&mut self, tx: &CommandSender) {
        let Some(category) = self.import_category else { return };
        match rfd::FileDialog::new().add_filter("3D model", &["obj", "gltf", "glb"]).pick_file() {
            Some(path) => tx.send(Command::ImportModel { path, category }),
            None => tx.send(Command::Status("no file chosen (if no dialog appeared: install xdg-desktop-portal or zenity)".into())),
        }
    }
}

/// Imports a model file into `catalog` as an item of `category`; the new item's id. The
/// catalog is shared with the frame being drawn (and the browser's item list), so a shared one
/// is copied first (`Arc::make_mut`; the copy shares the loaded meshes) and the old one goes
/// when the last frame using it is done.
pub fn import_file(catalog: &mut Arc<Catalog>, path: &Path, category: Category) -> Result<String, String> {
    Arc::make_mut(catalog).import_model(path, category, &Sidecar::default()).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn importing_while_the_catalog_is_shared_copies_it() {
        let dir = tempfile::tempdir().unwrap();
        let obj = dir.path().join("crate_box.obj");
        std::fs::write(&obj, "v 0 0 0\nv 40 0 0\nv 40 30 0\nv 0 30 0\nv 0 0 20\nv 40 0 20\nf 1 2 3 4\nf 1 5 6 2\n").unwrap();
        let mut catalog = Arc::new(Catalog::bundled());
        // The frame being drawn holds the catalog.
        let held = catalog.clone();
        let id = import_file(&mut catalog, &obj, Category::Cabinet).unwrap();
        assert_eq!(id, "import/crate_box");
        let item = catalog.get(&id).expect("the imported item");
        assert_eq!(item.category, Category::Cabinet);
        assert!((item.size[0] - 0.4).abs() < 1e-4, "centimetres become metres: {:?}", item.size);
        assert!(catalog.mesh_of(&id).is_ok());
        assert_eq!(catalog.len(), held.len() + 1);
        assert!(held.get(&id).is_none(), "the frame's copy is left alone");
        // Unshared, the catalog is changed in place.
        drop(held);
        let before = Arc::as_ptr(&catalog);
        assert!(import_file(&mut catalog, &dir.path().join("missing.obj"), Category::Cabinet).is_err());
        assert_eq!(Arc::as_ptr(&catalog), before);
    }
}
