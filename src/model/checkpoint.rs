//! Saving and loading models: weights as safetensors (f32, or f16 to halve the shipped size;
//! always loaded back as f32), the configuration as JSON beside them (`<name>.safetensors` +
//! `<name>.json`). Files are written atomically.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use candle_core::{DType, Device, Result, Tensor};
use candle_nn::{VarBuilder, VarMap};
use serde::de::DeserializeOwned;
use serde::Serialize;

fn io_err(path: &Path, e: impl std::fmt::Display) -> candle_core::Error {
    candle_core::Error::Msg(format!("{}: {e}", path.display()))
}

/// Weights and config paths of a checkpoint `dir/name`.
pub fn paths(dir: &Path, name: &str) -> (PathBuf, PathBuf) {
    (dir.join(format!("{name}.safetensors")), dir.join(format!("{name}.json")))
}

/// Writes every variable of `varmap`, converted to `dtype`, to a safetensors file.
pub fn save_varmap(varmap: &VarMap, path: &Path, dtype: DType) -> Result<()> {
    let tensors: HashMap<String, Tensor> = {
        let data = varmap.data().lock().expect("varmap lock");
        data.iter().map(|(k, v)| Ok((k.clone(), v.as_tensor().to_dtype(dtype)?))).collect::<Result<_>>()?
    };
    let mut sorted: Vec<(&String, &Tensor)> = tensors.iter().collect();
    sorted.sort_by(|a, b| a.0.cmp(b.0));
    let bytes = safetensors::tensor::serialize(sorted, None).map_err(|e| io_err(path, e))?;
    crate::atomic_file::write_atomic(path, &bytes).map_err(|e| io_err(path, e))
}

/// Sets every variable of `varmap` from a safetensors file (any float dtype, converted to the
/// variable's). Fails if a variable is missing from the file or has another shape.
pub fn load_varmap(varmap: &VarMap, path: &Path) -> Result<()> {
    let bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
    let data = varmap.data().lock().expect("varmap lock");
    let dev = data.values().next().map(|v| v.device().clone()).unwrap_or(Device::Cpu);
    let file = candle_core::safetensors::load_buffer(&bytes, &dev)?;
    for (name, var) in data.iter() {
        let t = file.get(name).ok_or_else(|| io_err(path, format!("no tensor \"{name}\"")))?;
        var.set(&t.to_dtype(var.dtype())?).map_err(|e| io_err(path, format!("{name}: {e}")))?;
    }
    Ok(())
}

/// A read-only (inference) VarBuilder over a safetensors file, giving f32 tensors.
pub fn var_builder(path: &Path, dev: &Device) -> Result<VarBuilder<'static>> {
    let bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
    VarBuilder::from_buffered_safetensors(bytes, DType::F32, dev)
}

pub fn save_config<C: Serialize>(path: &Path, cfg: &C) -> Result<()> {
    let json = serde_json::to_string_pretty(cfg).map_err(|e| io_err(path, e))?;
    crate::atomic_file::write_atomic(path, json.as_bytes()).map_err(|e| io_err(path, e))
}

pub fn load_config<C: DeserializeOwned>(path: &Path) -> Result<C> {
    let text = std::fs::read_to_string(path).map_err(|e| io_err(path, e))?;
    serde_json::from_str(&text).map_err(|e| io_err(path, e))
}

/// Saves weights (as `dtype`) and config of a model to `dir/name.{safetensors,json}`.
pub fn save<C: Serialize>(dir: &Path, name: &str, varmap: &VarMap, cfg: &C, dtype: DType) -> Result<()> {
    let (w, c) = paths(dir, name);
    if let Some(parent) = w.parent() {
        std::fs::create_dir_all(parent).map_err(|e| io_err(parent, e))?;
    }
    save_varmap(varmap, &w, dtype)?;
    save_config(&c, cfg)
}

/// Loads a model for inference: reads the config, then builds the model from the weights.
/// `build` is the model's constructor, e.g. `|vb, cfg| GraphDiffusion::new(vb, cfg)`.
pub fn load<C: DeserializeOwned, M>(
    dir: &Path,
    name: &str,
    dev: &Device,
    build: impl FnOnce(VarBuilder<'static>, &C) -> Result<M>,
) -> Result<(M, C)> {
    let (w, c) = paths(dir, name);
    let cfg: C = load_config(&c)?;
    let m = build(var_builder(&w, dev)?, &cfg)?;
    Ok((m, cfg))
}

/// Loads a model for further training: builds it on a fresh VarMap (with `build`), then sets
/// the variables from the file.
pub fn load_trainable<C: DeserializeOwned, M>(
    dir: &Path,
    name: &str,
    dev: &Device,
    build: impl FnOnce(VarBuilder, &C) -> Result<M>,
) -> Result<(M, C, VarMap)> {
    let (w, c) = paths(dir, name);
    let cfg: C = load_config(&c)?;
    let vm = VarMap::new();
    let m = build(VarBuilder::from_varmap(&vm, DType::F32, dev), &cfg)?;
    load_varmap(&vm, &w)?;
    Ok((m, cfg, vm))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::config::{EditorConfig, VqVaeConfig};
    use crate::model::graph_diffusion::tests::{tiny_cfg, toy_batch};
    use crate::model::graph_diffusion::GraphDiffusion;
    use crate::model::layers::parameter_count;
    use crate::model::layout_diffusion::{BoxNormalizer, LayoutDiffusion, LayoutMeta};
    use crate::model::vqvae::VqVae;
    use crate::scene::RoomType;

    fn graph_out(m: &GraphDiffusion, cfg: &EditorConfig) -> Vec<f32> {
        let dev = Device::Cpu;
        let batch = toy_batch(cfg, 1, 8, &dev);
        let enc = m.encode_condition(&batch.cond).unwrap();
        let one = Tensor::ones(1, DType::F32, &dev).unwrap();
        let lg = m.forward(&batch.target, &[3], &batch.source, &enc, &one, &one).unwrap();
        let mut v = lg.classes.flatten_all().unwrap().to_vec1::<f32>().unwrap();
        v.extend(lg.edges.flatten_all().unwrap().to_vec1::<f32>().unwrap());
        v.extend(lg.codes.flatten_all().unwrap().to_vec1::<f32>().unwrap());
        v
    }

    #[test]
    fn round_trip_f32_is_exact_and_f16_is_close() {
        let dev = Device::Cpu;
        let dir = tempfile::tempdir().unwrap();
        let cfg = tiny_cfg();
        let vm = VarMap::new();
        let m = GraphDiffusion::new(VarBuilder::from_varmap(&vm, DType::F32, &dev), &cfg).unwrap();
        let want = graph_out(&m, &cfg);

        save(dir.path(), "g32", &vm, &cfg, DType::F32).unwrap();
        let (m2, cfg2) = load(dir.path(), "g32", &dev, |vb, c: &EditorConfig| GraphDiffusion::new(vb, c)).unwrap();
        assert_eq!(cfg2, cfg);
        assert_eq!(graph_out(&m2, &cfg), want, "f32 round trip is exact");
        let (m3, _, vm3) = load_trainable(dir.path(), "g32", &dev, |vb, c: &EditorConfig| GraphDiffusion::new(vb, c)).unwrap();
        assert_eq!(graph_out(&m3, &cfg), want);
        assert_eq!(parameter_count(&vm3), parameter_count(&vm));

        save(dir.path(), "g16", &vm, &cfg, DType::F16).unwrap();
        let (w32, _) = paths(dir.path(), "g32");
        let (w16, _) = paths(dir.path(), "g16");
        let (s32, s16) = (std::fs::metadata(w32).unwrap().len(), std::fs::metadata(w16).unwrap().len());
        assert!(s16 * 10 < s32 * 6, "f16 file is about half: {s16} vs {s32}");
        let (m4, _) = load(dir.path(), "g16", &dev, |vb, c: &EditorConfig| GraphDiffusion::new(vb, c)).unwrap();
        let got = graph_out(&m4, &cfg);
        // Relative to the outputs' scale: the weights are random, and so is the size of the logits.
        let max = want.iter().zip(&got).map(|(a, b)| (a - b).abs()).fold(0f32, f32::max);
        let scale = want.iter().map(|a| a.abs()).fold(1f32, f32::max);
        assert!(max < 0.01 * scale, "f16 round trip drifts by {max} (outputs up to {scale})");
        // f16 → f32 → f16 → f32 is exact: loading the f16 file again gives the same model.
        let (m5, _) = load(dir.path(), "g16", &dev, |vb, c: &EditorConfig| GraphDiffusion::new(vb, c)).unwrap();
        assert_eq!(graph_out(&m5, &cfg), got);

        // A missing file or a mismatched config is an error, not a panic.
        assert!(load(dir.path(), "nope", &dev, |vb, c: &EditorConfig| GraphDiffusion::new(vb, c)).is_err());
        let big = EditorConfig { width: 32, ..cfg.clone() };
        save_config(&paths(dir.path(), "g32").1, &big).unwrap();
        assert!(load(dir.path(), "g32", &dev, |vb, c: &EditorConfig| GraphDiffusion::new(vb, c)).is_err());

        // VQ-VAE too.
        let vq = VarMap::new();
        let q = VqVae::new(VarBuilder::from_varmap(&vq, DType::F32, &dev), &VqVaeConfig::tiny()).unwrap();
        let x = Tensor::randn(0f32, 1.0, (3, 24), &dev).unwrap();
        save(dir.path(), "vq", &vq, q.config(), DType::F32).unwrap();
        let (q2, _) = load(dir.path(), "vq", &dev, |vb, c: &VqVaeConfig| VqVae::new(vb, c)).unwrap();
        assert_eq!(
            q.forward_train(&x).unwrap().recon.to_vec2::<f32>().unwrap(),
            q2.forward_train(&x).unwrap().recon.to_vec2::<f32>().unwrap()
        );
    }

    #[test]
    fn reference_configuration_builds_saves_and_loads() {
        let dev = Device::Cpu;
        let dir = tempfile::tempdir().unwrap();
        let cfg = EditorConfig::reference(RoomType::Bedroom);
        let vm = VarMap::new();
        let m = GraphDiffusion::new(VarBuilder::from_varmap(&vm, DType::F32, &dev), &cfg).unwrap();
        let want = graph_out(&m, &cfg);
        save(dir.path(), "bedroom/graph", &vm, &cfg, DType::F16).unwrap();
        let (m2, cfg2) = load(dir.path(), "bedroom/graph", &dev, |vb, c: &EditorConfig| GraphDiffusion::new(vb, c)).unwrap();
        assert_eq!(cfg2, cfg);
        let got = graph_out(&m2, &cfg);
        assert_eq!(got.len(), want.len());
        let max = want.iter().zip(&got).map(|(a, b)| (a - b).abs()).fold(0f32, f32::max);
        assert!(max < 0.5, "reference f16 round trip drifts by {max}");
        let n = parameter_count(&vm);
        assert!(n > 20_000_000, "reference graph model has {n} parameters");

        let lv = VarMap::new();
        let _l = LayoutDiffusion::new(VarBuilder::from_varmap(&lv, DType::F32, &dev), &cfg).unwrap();
        let meta = LayoutMeta { config: cfg.clone(), normalizer: BoxNormalizer::for_room(RoomType::Bedroom) };
        save(dir.path(), "bedroom/layout", &lv, &meta, DType::F32).unwrap();
        let (_l2, meta2) = load(dir.path(), "bedroom/layout", &dev, |vb, m: &LayoutMeta| LayoutDiffusion::new(vb, &m.config)).unwrap();
        assert_eq!(meta2, meta);
    }
}
