//! The shipped models (`assets/models`): one VQ-VAE for every room type, and per room type a
//! graph and a layout diffusion model, each as `name.safetensors` (f16) + `name.json`.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use candle_core::{Device, Result};

use super::checkpoint;
use super::config::{EditorConfig, VqVaeConfig};
use super::editor::RoomEditor;
use super::features::DescriptionFeatures;
use super::graph_diffusion::GraphDiffusion;
use super::layout_diffusion::{LayoutDiffusion, LayoutMeta};
use super::object_codes::{KnownObject, ObjectCodes};
use super::vqvae::VqVae;
use crate::data::furniture::FurnitureDb;
use crate::scene::RoomType;

/// The shipped models folder (`assets/models`, found like the rest of the assets).
pub fn models_dir() -> PathBuf {
    crate::catalog::paths::assets_dir().join("models")
}

/// "; EditRoom's assets are missing: looked in …" when no assets folder was found.
fn assets_hint() -> String {
    crate::catalog::paths::missing_assets().map(|m| format!(" ({m})")).unwrap_or_default()
}

/// Every shipped model file (`vqvae`, each room's `graph` and `layout`) with its size and
/// the first 8 hex digits of its SHA-1, for `editroom --version`; missing files say so.
pub fn shipped_models(dir: &Path) -> Vec<String> {
    let mut names = vec!["vqvae".to_string()];
    for room in crate::scene::RoomType::ALL {
        names.push(format!("{}/graph", room.name()));
        names.push(format!("{}/layout", room.name()));
    }
    names
        .into_iter()
        .map(|n| match std::fs::read(dir.join(format!("{n}.safetensors"))) {
            Ok(bytes) => format!("{n} ({:.1} MB, sha1 {})", bytes.len() as f64 / 1e6, &sha1_smol::Sha1::from(&bytes).digest().to_string()[..8]),
            Err(e) => format!("{n} (missing: {e})"),
        })
        .collect()
}

/// The feature table in `dir` (`descriptions.safetensors` + `.json`), read at run time (the
/// training CLI uses this, so a run never depends on what was compiled in).
pub fn features_from(dir: &Path) -> Result<DescriptionFeatures> {
    let read = |name: &str| std::fs::read(dir.join(name)).map_err(|e| candle_core::Error::Msg(format!("{}: {e}", dir.join(name).display())));
    let json = String::from_utf8(read("descriptions.json")?).map_err(|e| candle_core::Error::Msg(e.to_string()))?;
    DescriptionFeatures::parse(&read("descriptions.safetensors")?, &json).map_err(|e| candle_core::Error::Msg(e.to_string()))
}

/// Every unique furniture description with its category, real size and MiniLM feature.
pub fn known_objects(feats: &DescriptionFeatures) -> Result<Vec<KnownObject>> {
    let db = FurnitureDb::embedded().map_err(|e| candle_core::Error::Msg(e.to_string()))?;
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::new();
    let mut missing = 0usize;
    for c in db.categories() {
        for item in db.get(c) {
            if !seen.insert((c, item.description.clone())) {
                continue;
            }
            match feats.get(&item.description) {
                Some(f) => out.push(KnownObject { description: item.description.clone(), category: c, size: item.size_m, feature: f.to_vec() }),
                None => missing += 1,
            }
        }
    }
    if out.is_empty() {
        candle_core::bail!("no furniture description has a feature ({missing} missing): run `editroom features`");
    }
    Ok(out)
}

pub fn load_vqvae(dir: &Path) -> Result<VqVae> {
    let (vq, _cfg): (VqVae, VqVaeConfig) = checkpoint::load(dir, "vqvae", &Device::Cpu, |vb, c| VqVae::new(vb, c))?;
    Ok(vq)
}

/// The object codes under the VQ-VAE saved in `dir`, over a feature table.
pub fn object_codes_from(dir: &Path, feats: &DescriptionFeatures) -> Result<ObjectCodes> {
    ObjectCodes::new(load_vqvae(dir)?, known_objects(feats)?)
}

/// The editor of `room` from `dir/{room}/{graph,layout}.*`.
pub fn load_room_editor(dir: &Path, room: RoomType, codes: Arc<ObjectCodes>) -> Result<RoomEditor> {
    let dev = Device::Cpu;
    let sub = dir.join(room.name());
    let (graph, _): (GraphDiffusion, EditorConfig) = checkpoint::load(&sub, "graph", &dev, |vb, c| GraphDiffusion::new(vb, c))?;
    let (layout, meta): (LayoutDiffusion, LayoutMeta) = checkpoint::load(&sub, "layout", &dev, |vb, m: &LayoutMeta| LayoutDiffusion::new(vb, &m.config))?;
    RoomEditor::new(graph, layout, meta, codes)
}

/// The shipped models of a folder: the object codes at once, each room's editor on first use.
pub struct Models {
    dir: PathBuf,
    /// The known descriptions' codes, made on first need (a third of a second: a free move,
    /// turn or scale never needs them).
    codes: Option<Arc<ObjectCodes>>,
    editors: std::collections::HashMap<RoomType, RoomEditor>,
}

/// One op of a multi-op edit finished (or reports a denoising step).
#[derive(Debug, Clone)]
pub struct OpProgress {
    /// 0-based op index and the number of ops.
    pub op: usize,
    pub ops: usize,
    pub step: super::editor::EditProgress,
}

impl Models {
    /// The models of folder `dir`; nothing is read until an op needs them, but a folder
    /// without the VQ-VAE is refused at once.
    pub fn load(dir: &Path) -> Result<Models> {
        let vq = dir.join("vqvae.safetensors");
        if !vq.is_file() {
            candle_core::bail!("loading the VQ-VAE from {}: {} is missing{}", dir.display(), vq.display(), assets_hint());
        }
        Ok(Models { dir: dir.to_path_buf(), codes: None, editors: Default::default() })
    }

    /// The known descriptions' codes (made on first use).
    pub fn object_codes(&mut self) -> Result<Arc<ObjectCodes>> {
        if self.codes.is_none() {
            let codes = object_codes_from(&self.dir, DescriptionFeatures::embedded()).map_err(|e| candle_core::Error::Msg(format!("loading the VQ-VAE from {}: {e}{}", self.dir.display(), assets_hint())))?;
            self.codes = Some(Arc::new(codes));
        }
        Ok(self.codes.clone().expect("made above"))
    }

    /// The editor of a room type, loaded on first use.
    pub fn editor(&mut self, room: RoomType) -> Result<&RoomEditor> {
        if !self.editors.contains_key(&room) {
            let codes = self.object_codes()?;
            let e = load_room_editor(&self.dir, room, codes)
                .map_err(|e| candle_core::Error::Msg(format!("loading the {} models from {}: {e}{}", room.name(), self.dir.display(), assets_hint())))?;
            self.editors.insert(room, e);
        }
        Ok(&self.editors[&room])
    }

    /// Runs `ops` one after another through the editor, each on the previous result (op `i`
    /// uses seed `opts.seed + i`). Returns every op's outcome; the last holds the final scene.
    pub fn edit_all(
        &mut self,
        scene: &crate::scene::Scene,
        ops: &[crate::ops::EditOp],
        opts: &super::editor::EditOptions,
        progress: &mut dyn FnMut(OpProgress),
    ) -> Result<Vec<super::editor::EditOutcome>> {
        if ops.len() > crate::ops::MAX_OPS {
            candle_core::bail!("{} ops, more than the limit of {} per command", ops.len(), crate::ops::MAX_OPS);
        }
        let mut current = scene.clone();
        let mut out = Vec::with_capacity(ops.len());
        let mut i = 0;
        while i < ops.len() {
            // Several objects moved, turned or scaled together are judged as one group.
            if let Some(run) = super::group::run_at(&current, ops, i)
                && let Some(done) = super::group::edit(&current, &ops[run.clone()])
            {
                current = done.last().map_or(current, |r| r.scene.clone());
                out.extend(done);
                i = run.end;
                continue;
            }
            let op = &ops[i];
            // Free exact results need no sampling, and no models (loaded on first need).
            if let Some(r) = super::group::exact(&current, op).filter(|_| opts.mode == super::editor::EditMode::Preserve) {
                current = r.scene.clone();
                out.push(r);
                i += 1;
                continue;
            }
            let o = super::editor::EditOptions { seed: opts.seed.wrapping_add(i as u64), ..opts.clone() };
            let r = self
                .editor(scene.room.room_type)?
                .edit(&current, op, &o, &mut |step| progress(OpProgress { op: i, ops: ops.len(), step }))
                .map_err(|e| candle_core::Error::Msg(format!("op {} ({}): {e}", i + 1, op.kind().name())))?;
            current = r.scene.clone();
            out.push(r);
            i += 1;
        }
        Ok(out)
    }
}

/// Writes an edit's trace: `dir/op{N}-{stage}-{step}.room.json`, one scene per denoising step
/// (unvalidated: noisy steps may hold odd boxes). Returns the number of files.
pub fn write_trace(dir: &Path, outcomes: &[super::editor::EditOutcome]) -> std::io::Result<usize> {
    std::fs::create_dir_all(dir)?;
    let mut n = 0;
    for (i, o) in outcomes.iter().enumerate() {
        for t in &o.trace {
            let path = dir.join(format!("op{}-{}-{:03}.room.json", i + 1, t.stage, t.step));
            let text = serde_json::to_string_pretty(&crate::scene::io::to_value(&t.scene)).map_err(std::io::Error::other)?;
            crate::atomic_file::write_atomic(&path, text.as_bytes())?;
            n += 1;
        }
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    /// The shipped VQ-VAE keeps descriptions apart: many distinct code tuples, and codes →
    /// retrieval (with the true size) finds the very description far above chance.
    #[test]
    fn shipped_vqvae_codes_separate_and_retrieve_descriptions() {
        let codes = object_codes_from(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models"), DescriptionFeatures::embedded()).unwrap();
        let known = codes.known();
        let object = |k: &KnownObject| crate::scene::Object {
            id: String::new(),
            category: k.category,
            description: k.description.clone(),
            asset: None,
            position: [0.0; 3],
            size: k.size,
            yaw: 0.0,
        };
        let tuples: HashSet<Vec<u32>> = known.iter().map(|k| codes.codes(&object(k))).collect();
        let (mut hits, mut chance) = (0usize, 0f64);
        for k in known.iter().step_by(7) {
            let got = codes.retrieve(k.category, &codes.codes(&object(k)), k.size).unwrap();
            hits += usize::from(got.description == k.description);
            chance += 1.0 / known.iter().filter(|x| x.category == k.category).count() as f64;
        }
        let n = known.len().div_ceil(7) as f64;
        let (rate, chance) = (hits as f64 / n, chance / n);
        eprintln!("{} descriptions → {} distinct code tuples; retrieval {rate:.3} vs chance {chance:.3}", known.len(), tuples.len());
        assert!(tuples.len() > known.len() / 4, "{} tuples", tuples.len());
        assert!(rate > 10.0 * chance && rate > 0.3, "retrieval {rate} vs chance {chance}");
    }
}
