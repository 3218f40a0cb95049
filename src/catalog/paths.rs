//! Where the catalog's files live: the bundled assets, the system Sweet Home 3D libraries, the
//! user's furniture folder, and the app's config folder (recent files).

use std::path::PathBuf;

/// The Debian `sweethome3d-furniture` package installs its libraries here.
pub const SYSTEM_SH3F_DIR: &str = "/usr/share/sweethome3d/furniture";

/// The `assets/` folder: `$EDITROOM_ASSETS`, then beside the executable
/// (`../share/editroom/assets`, `assets`), then the source tree it was built from.
pub fn assets_dir() -> PathBuf {
    if let Some(p) = std::env::var_os("EDITROOM_ASSETS") {
        return PathBuf::from(p);
    }
    if let Ok(exe) = std::env::current_exe()
        && let Some(dir) = exe.parent()
    {
        for c in [dir.join("../share/editroom/assets"), dir.join("assets")] {
            if c.join("catalog/catalog.json").is_file() {
                return c;
            }
        }
    }
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets")
}

/// The user's own furniture folder (`$EDITROOM_FURNITURE_DIR`, else
/// `~/.local/share/editroom/furniture`): `.sh3f` libraries and `.obj`/`.gltf`/`.glb` models.
pub fn user_furniture_dir() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("EDITROOM_FURNITURE_DIR") {
        return Some(PathBuf::from(p));
    }
    directories::ProjectDirs::from("", "", "editroom").map(|d| d.data_dir().join("furniture"))
}

/// The app's config folder (`$EDITROOM_CONFIG_DIR`, else `~/.config/editroom`).
pub fn config_dir() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("EDITROOM_CONFIG_DIR") {
        return Some(PathBuf::from(p));
    }
    directories::ProjectDirs::from("", "", "editroom").map(|d| d.config_dir().to_path_buf())
}

/// The system libraries directory, unless `$EDITROOM_SYSTEM_FURNITURE` overrides it (an empty
/// value turns system libraries off).
pub fn system_sh3f_dir() -> Option<PathBuf> {
    match std::env::var_os("EDITROOM_SYSTEM_FURNITURE") {
        Some(v) if v.is_empty() => None,
        Some(v) => Some(PathBuf::from(v)),
        None => Some(PathBuf::from(SYSTEM_SH3F_DIR)),
    }
}
