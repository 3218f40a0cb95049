//! Training loops for the VQ-VAE, the graph diffusion and the layout diffusion models: seeded
//! batches (a step's randomness depends only on the seed and the step, so a resumed run draws
//! what an uninterrupted one would), AdamW with saved moments, a CSV loss log, periodic
//! checkpoints (f32 weights + optimiser state + progress, written atomically) and an f16 copy
//! for shipping.

pub mod examples;
pub mod optim;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use candle_core::{DType, Device, Tensor};
use candle_nn::{VarBuilder, VarMap};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::data::dataset::{self, GenerateOptions};
use crate::data::pairs::EditPair;
use crate::model::command_encoder::CommandTokenizer;
use crate::model::config::{EditorConfig, VqVaeConfig};
use crate::model::graph_diffusion::{GraphDiffusion, GraphLossWeights, GraphNoise};
use crate::model::layout_diffusion::{BoxNormalizer, LayoutDiffusion, LayoutMeta, LayoutNoise, BOX_DIM};
use crate::model::object_codes::ObjectCodes;
use crate::model::vqvae::VqVae;
use crate::model::{bundle, checkpoint};
use crate::scene::RoomType;
use optim::{learning_rate, Adam, AdamParams};

/// Which model a run trains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    Vqvae,
    Graph,
    Layout,
}

impl Stage {
    pub fn name(self) -> &'static str {
        match self {
            Stage::Vqvae => "vqvae",
            Stage::Graph => "graph",
            Stage::Layout => "layout",
        }
    }
}

/// Model size presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum ModelSize {
    Tiny,
    Shipped,
    Reference,
}

#[derive(Debug, Clone)]
pub struct TrainOptions {
    pub stage: Stage,
    pub room: RoomType,
    /// Dataset folder (`data generate`); generated with `data_scenes` / `data_seed` if absent.
    pub data: PathBuf,
    pub data_scenes: usize,
    pub data_seed: u64,
    /// Checkpoint folder (weights, optimiser state, progress, loss log).
    pub out: PathBuf,
    /// Where an f16 copy goes at every checkpoint (e.g. `assets/models/bedroom`).
    pub ship: Option<PathBuf>,
    /// The VQ-VAE whose codes the diffusion models learn (a folder holding `vqvae.*`).
    pub vqvae: PathBuf,
    pub steps: usize,
    pub batch: usize,
    pub lr: f64,
    pub warmup: usize,
    pub seed: u64,
    pub checkpoint_every: usize,
    pub size: ModelSize,
    pub op_conditioning: bool,
    /// Stop (after a checkpoint) once this much wall time has passed.
    pub max_minutes: Option<f64>,
    /// Stop (after a checkpoint) at this step; the learning-rate schedule still runs to `steps`,
    /// so a shorter run is the same as the first part of the full one (ablations).
    pub stop_at: Option<usize>,
}

/// Progress saved beside a checkpoint.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrainState {
    pub stage: Stage,
    pub room: RoomType,
    pub step: usize,
    pub seed: u64,
    pub batch: usize,
    pub lr: f64,
    pub data_pairs: usize,
    /// Training wall time summed over all sessions, seconds.
    pub wall_s: f64,
    /// Mean loss of the last logged window.
    pub last_loss: f32,
}

/// One logged step.
#[derive(Debug, Clone)]
pub struct StepLog {
    pub step: usize,
    pub total: usize,
    pub loss: f32,
    /// Named loss parts (node/code/edge, pos/size/angle, recon/codebook/commit).
    pub parts: Vec<(&'static str, f32)>,
    pub lr: f64,
    pub grad_norm: f32,
}

pub struct TrainSummary {
    pub state: TrainState,
    pub checkpoint: PathBuf,
}

/// The model being trained, behind one interface.
enum Trainee {
    Vq(VqVae, Tensor),
    Graph(GraphDiffusion, Box<Batcher>),
    Layout(LayoutDiffusion, Box<Batcher>),
}

/// Pairs + everything needed to turn a random subset into a batch.
struct Batcher {
    pairs: Vec<EditPair>,
    cfg: EditorConfig,
    tok: CommandTokenizer,
    norm: BoxNormalizer,
    codes: ObjectCodes,
}

impl Batcher {
    fn examples(&self, rng: &mut ChaCha8Rng, batch: usize) -> Result<Vec<examples::Example>> {
        let mut out = Vec::with_capacity(batch);
        while out.len() < batch {
            let p = &self.pairs[rng.random_range(0..self.pairs.len())];
            let codes = |o: &crate::scene::Object| self.codes.codes(o);
            match examples::example(p, &self.cfg, &self.norm, &codes, Some(rng)) {
                Ok(e) => out.push(e),
                Err(e) => bail!("pair {}: {e}", p.id),
            }
        }
        Ok(out)
    }
}

/// Loads every pair of a dataset, generating it first when the folder has no manifest.
pub fn load_or_generate(opts: &TrainOptions) -> Result<Vec<EditPair>> {
    if dataset::read_manifest(&opts.data).is_err() {
        eprintln!("generating {} {} scenes (seed {}) into {}", opts.data_scenes, opts.room.name(), opts.data_seed, opts.data.display());
        let g = GenerateOptions::new(opts.room, opts.data_scenes, opts.data_seed);
        dataset::generate(g, &opts.data, &mut |_, _| {})?;
    }
    let m = dataset::read_manifest(&opts.data)?;
    if m.options.room_type != opts.room {
        bail!("{} holds {} scenes, not {}", opts.data.display(), m.options.room_type.name(), opts.room.name());
    }
    let pairs = dataset::read_pairs(&opts.data)?.collect::<Result<Vec<_>, _>>()?;
    if pairs.is_empty() {
        bail!("{} has no pairs", opts.data.display());
    }
    Ok(pairs)
}

/// The config of a new model: the size preset with a compact command vocabulary covering the
/// training commands and every known furniture description.
fn new_config(opts: &TrainOptions, pairs: &[EditPair]) -> Result<EditorConfig> {
    let base = match opts.size {
        ModelSize::Tiny => EditorConfig::tiny(opts.room),
        ModelSize::Shipped => EditorConfig::shipped(opts.room),
        ModelSize::Reference => EditorConfig::reference(opts.room),
    };
    let base = EditorConfig { layout_cfg_drop_prob: 0.15, ..base };
    let base = if opts.op_conditioning { base } else { base.without_op_conditioning() };
    let tok = CommandTokenizer::bundled(base.max_text_len)?;
    let db = crate::data::furniture::FurnitureDb::embedded()?;
    let descriptions: Vec<&str> = db.categories().flat_map(|c| db.get(c).iter().map(|i| i.description.as_str())).collect();
    let texts = pairs.iter().map(|p| p.command.as_str()).chain(descriptions);
    Ok(base.with_text_vocab(tok.collect_vocab(texts)?))
}

/// Box bounds of the training set, widened by 10% so edits a little past them still fit.
fn fit_normalizer(pairs: &[EditPair]) -> BoxNormalizer {
    let boxes: Vec<[f32; BOX_DIM]> =
        pairs.iter().flat_map(|p| p.source.objects.iter().chain(&p.target.objects)).map(BoxNormalizer::raw_box).collect();
    let mut n = BoxNormalizer::fit(boxes.iter());
    for i in 0..3 {
        let pad = 0.1 * (n.pos_max[i] - n.pos_min[i]).max(0.1);
        n.pos_min[i] -= pad;
        n.pos_max[i] += pad;
        let pad = 0.1 * (n.size_max[i] - n.size_min[i]).max(0.01);
        n.size_min[i] = (n.size_min[i] - pad).max(0.005);
        n.size_max[i] += pad;
    }
    n
}

/// The feature table on disk (`assets/features`), so a run uses the current files.
fn training_features() -> Result<crate::model::features::DescriptionFeatures> {
    Ok(bundle::features_from(&crate::catalog::paths::assets_dir().join("features"))?)
}

fn state_path(out: &Path, stage: Stage) -> PathBuf {
    out.join(format!("{}.state.json", stage.name()))
}
fn optim_path(out: &Path, stage: Stage) -> PathBuf {
    out.join(format!("{}.optim.safetensors", stage.name()))
}
fn log_path(out: &Path, stage: Stage) -> PathBuf {
    out.join(format!("{}.log.csv", stage.name()))
}

fn build(opts: &TrainOptions, vm: &VarMap, dev: &Device) -> Result<(Trainee, serde_json::Value, usize)> {
    let vb = VarBuilder::from_varmap(vm, DType::F32, dev);
    let ckpt = opts.out.join(format!("{}.json", opts.stage.name()));
    let resume = ckpt.exists();
    match opts.stage {
        Stage::Vqvae => {
            let cfg: VqVaeConfig = if resume { checkpoint::load_config(&ckpt)? } else { VqVaeConfig::shipped() };
            let known = bundle::known_objects(&training_features()?)?;
            let flat: Vec<f32> = known.iter().flat_map(|k| k.feature.iter().copied()).collect();
            let data = Tensor::from_vec(flat, (known.len(), cfg.in_dim), dev)?;
            let n = known.len();
            Ok((Trainee::Vq(VqVae::new(vb, &cfg)?, data), serde_json::to_value(&cfg)?, n))
        }
        Stage::Graph | Stage::Layout => {
            let pairs = load_or_generate(opts)?;
            let codes = bundle::object_codes_from(&opts.vqvae, &training_features()?)?;
            let (cfg, norm) = if resume {
                if opts.stage == Stage::Layout {
                    let m: LayoutMeta = checkpoint::load_config(&ckpt)?;
                    (m.config, m.normalizer)
                } else {
                    (checkpoint::load_config(&ckpt)?, fit_normalizer(&pairs))
                }
            } else {
                (new_config(opts, &pairs)?, fit_normalizer(&pairs))
            };
            if cfg.code_len != codes.code_len() {
                bail!("the VQ-VAE gives {} codes, the model takes {}", codes.code_len(), cfg.code_len);
            }
            let tok = CommandTokenizer::for_config(&cfg)?;
            let n = pairs.len();
            let meta = match opts.stage {
                Stage::Graph => serde_json::to_value(&cfg)?,
                _ => serde_json::to_value(LayoutMeta { config: cfg.clone(), normalizer: norm.clone() })?,
            };
            let batcher = Box::new(Batcher { pairs, cfg: cfg.clone(), tok, norm, codes });
            let t = match opts.stage {
                Stage::Graph => Trainee::Graph(GraphDiffusion::new(vb, &cfg)?, batcher),
                _ => Trainee::Layout(LayoutDiffusion::new(vb, &cfg)?, batcher),
            };
            Ok((t, meta, n))
        }
    }
}

/// One step's loss and its named parts, drawn from `rng`.
fn step_loss(t: &Trainee, rng: &mut ChaCha8Rng, batch: usize, dev: &Device) -> Result<(Tensor, Vec<(&'static str, f32)>)> {
    match t {
        Trainee::Vq(vq, data) => {
            let n = data.dim(0)?;
            let idx: Vec<u32> = (0..batch).map(|_| rng.random_range(0..n) as u32).collect();
            let x = data.index_select(&Tensor::from_vec(idx, batch, dev)?, 0)?;
            let o = vq.forward_train(&x)?;
            let parts = vec![
                ("recon", o.recon_loss.to_scalar::<f32>()?),
                ("codebook", o.codebook_loss.to_scalar::<f32>()?),
                ("commit", o.commitment_loss.to_scalar::<f32>()?),
            ];
            Ok((o.total, parts))
        }
        Trainee::Graph(m, b) => {
            let ex = b.examples(rng, batch)?;
            let refs: Vec<&examples::Example> = ex.iter().collect();
            let gb = examples::graph_batch(&refs, &b.cfg, &b.tok, dev)?;
            let noise = GraphNoise::draw(rng, &b.cfg, batch, gb.target.classes.dim(1)?);
            let l = m.loss(&gb, &noise, &GraphLossWeights::default())?;
            Ok((l.total, vec![("node", l.node), ("code", l.code), ("edge", l.edge)]))
        }
        Trainee::Layout(m, b) => {
            let ex = b.examples(rng, batch)?;
            let refs: Vec<&examples::Example> = ex.iter().collect();
            let lb = examples::layout_batch(&refs, &b.cfg, &b.tok, dev)?;
            let noise = LayoutNoise::draw(rng, &b.cfg, batch, lb.target.classes.dim(1)?);
            let l = m.loss(&lb, &noise)?;
            Ok((l.total, vec![("pos", l.pos), ("size", l.size), ("angle", l.angle)]))
        }
    }
}

/// Codebook entries no feature of `data` maps to get a random encoder output of the data
/// (dead-code restart: without it the codebook collapses onto a few entries, since the unit
/// MiniLM features encode to latents far from the randomly initialised codebook). Returns how
/// many entries were restarted.
fn restart_dead_codes(vq: &VqVae, data: &Tensor, vm: &VarMap, rng: &mut ChaCha8Rng) -> Result<usize> {
    let cfg = vq.config();
    let z = vq.encode(data)?.detach();
    let rows = z.dim(0)? * cfg.num_codes;
    let zf = z.reshape((rows, cfg.code_dim))?;
    let idx = vq.quantize(&z)?.flatten_all()?.to_vec1::<u32>()?;
    let mut used = vec![false; cfg.codebook_size];
    for &i in &idx {
        used[i as usize] = true;
    }
    let dead: Vec<usize> = (0..cfg.codebook_size).filter(|&i| !used[i]).collect();
    if dead.is_empty() {
        return Ok(0);
    }
    let var = vm.data().lock().expect("varmap lock").get("codebook.weight").cloned().context("the VQ-VAE has no codebook.weight")?;
    let mut table = var.as_tensor().to_vec2::<f32>()?;
    let zrows = zf.to_vec2::<f32>()?;
    for &d in &dead {
        table[d] = zrows[rng.random_range(0..rows)].clone();
    }
    let flat: Vec<f32> = table.into_iter().flatten().collect();
    var.set(&Tensor::from_vec(flat, (cfg.codebook_size, cfg.code_dim), data.device())?)?;
    Ok(dead.len())
}

fn save_checkpoint(opts: &TrainOptions, vm: &VarMap, meta: &serde_json::Value, opt: &Adam, state: &TrainState) -> Result<()> {
    let name = opts.stage.name();
    checkpoint::save(&opts.out, name, vm, meta, DType::F32)?;
    opt.save(&optim_path(&opts.out, opts.stage))?;
    crate::atomic_file::write_atomic(&state_path(&opts.out, opts.stage), serde_json::to_string_pretty(state)?.as_bytes())?;
    if let Some(ship) = &opts.ship {
        checkpoint::save(ship, name, vm, meta, DType::F16)?;
    }
    Ok(())
}

/// Trains (or resumes) one model up to `opts.steps` steps, calling `on_log` every few steps.
pub fn train(opts: &TrainOptions, on_log: &mut dyn FnMut(&StepLog)) -> Result<TrainSummary> {
    crate::model::tune_allocator();
    let dev = Device::Cpu;
    std::fs::create_dir_all(&opts.out).with_context(|| format!("creating {}", opts.out.display()))?;
    let vm = VarMap::new();
    let (trainee, meta, data_pairs) = build(opts, &vm, &dev)?;
    let name = opts.stage.name();
    let mut opt = Adam::new(&vm, AdamParams { weight_decay: if opts.stage == Stage::Vqvae { 0.0 } else { 0.01 }, ..Default::default() })?;
    let mut state = TrainState {
        stage: opts.stage,
        room: opts.room,
        step: 0,
        seed: opts.seed,
        batch: opts.batch,
        lr: opts.lr,
        data_pairs,
        wall_s: 0.0,
        last_loss: f32::NAN,
    };
    if state_path(&opts.out, opts.stage).exists() {
        let text = std::fs::read_to_string(state_path(&opts.out, opts.stage))?;
        let saved: TrainState = serde_json::from_str(&text).context("reading the training state")?;
        if saved.stage != opts.stage || saved.room != opts.room {
            bail!("{} holds a {} {} run", opts.out.display(), saved.room.name(), saved.stage.name());
        }
        checkpoint::load_varmap(&vm, &checkpoint::paths(&opts.out, name).0)?;
        opt.load(&optim_path(&opts.out, opts.stage))?;
        state = TrainState { seed: saved.seed, ..saved };
        eprintln!("resuming {name} at step {} ({:.0} s trained so far)", state.step, state.wall_s);
    }
    let mut log = std::fs::OpenOptions::new().create(true).append(true).open(log_path(&opts.out, opts.stage))?;
    if log.metadata()?.len() == 0 {
        writeln!(log, "step,loss,part1,part2,part3,lr,grad_norm,wall_s")?;
    }
    let start = Instant::now();
    let wall0 = state.wall_s;
    let (mut window, mut window_n) = (0f64, 0usize);
    let log_every = 10;
    while state.step < opts.steps {
        let step = state.step;
        let mut rng = ChaCha8Rng::seed_from_u64(state.seed ^ (step as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let lr = learning_rate(step, opts.lr, opts.warmup, opts.steps, 0.1);
        let (loss, parts) = step_loss(&trainee, &mut rng, opts.batch, &dev)?;
        let value = loss.to_scalar::<f32>()?;
        if !value.is_finite() {
            bail!("{name} loss became {value} at step {step}: stopping (last checkpoint is kept)");
        }
        let grad_norm = opt.step(&loss.backward()?, lr)?;
        if let Trainee::Vq(vq, data) = &trainee
            && step % 50 == 0
            && step + 50 < opts.steps
        {
            let n = restart_dead_codes(vq, data, &vm, &mut rng)?;
            if n > 0 && step % 500 == 0 {
                eprintln!("vqvae step {step}: restarted {n} unused codebook entries");
            }
        }
        state.step += 1;
        state.wall_s = wall0 + start.elapsed().as_secs_f64();
        window += f64::from(value);
        window_n += 1;
        if state.step % log_every == 0 || state.step == opts.steps {
            let p = |i: usize| parts.get(i).map_or(0.0, |x| x.1);
            writeln!(log, "{},{:.5},{:.5},{:.5},{:.5},{:.3e},{:.3},{:.1}", state.step, window / window_n as f64, p(0), p(1), p(2), lr, grad_norm, state.wall_s)?;
            state.last_loss = (window / window_n as f64) as f32;
            on_log(&StepLog { step: state.step, total: opts.steps, loss: state.last_loss, parts: parts.clone(), lr, grad_norm });
            (window, window_n) = (0.0, 0);
        }
        let out_of_time = opts.max_minutes.is_some_and(|m| start.elapsed().as_secs_f64() > m * 60.0)
            || opts.stop_at.is_some_and(|s| state.step >= s);
        if state.step % opts.checkpoint_every == 0 || state.step == opts.steps || out_of_time {
            log.flush()?;
            save_checkpoint(opts, &vm, &meta, &opt, &state)?;
        }
        if out_of_time {
            eprintln!("{name}: stopped at step {} (time or --stop-at limit)", state.step);
            break;
        }
    }
    if state.step >= opts.steps && !checkpoint::paths(&opts.out, name).0.exists() {
        save_checkpoint(opts, &vm, &meta, &opt, &state)?;
    } else if let (Some(ship), true) = (&opts.ship, state.step >= opts.steps) {
        // A finished run asked again with --ship: its f16 copy, once it has been evaluated.
        checkpoint::save(ship, name, &vm, &meta, DType::F16)?;
    }
    Ok(TrainSummary { checkpoint: checkpoint::paths(&opts.out, name).0, state })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::furniture::FurnitureDb;
    use crate::data::pairs::edit_pairs;
    use crate::data::room_gen::generate_rooms;
    use crate::ops::OpKind;

    /// Mean |x̂_0 − x_0| on the op target's slot (all 8 diffused values) and mean |x_0| there, for
    /// up to 32 pairs of `kind`, at noise level `t`.
    fn x0_error(m: &LayoutDiffusion, meta: &LayoutMeta, ex: &[examples::Example], t: usize) -> (f32, f32) {
        let (cfg, dev) = (&meta.config, Device::Cpu);
        let tok = CommandTokenizer::for_config(cfg).unwrap();
        let refs: Vec<&examples::Example> = ex.iter().collect();
        let b = examples::layout_batch(&refs, cfg, &tok, &dev).unwrap();
        let (bs, n, _) = b.target_boxes.dims3().unwrap();
        let real = b.target.classes.ne(cfg.node_empty()).unwrap().to_dtype(DType::F32).unwrap().unsqueeze(2).unwrap();
        let x0 = ((&b.target_boxes - b.anchors.broadcast_mul(&real).unwrap()).unwrap() * f64::from(cfg.layout_offset_scale)).unwrap();
        let enc = m.encode_condition(&b.cond).unwrap();
        let one = Tensor::ones(bs, DType::F32, &dev).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(t as u64);
        let eps = Tensor::from_vec(crate::model::layers::randn_vec(&mut rng, bs * n * BOX_DIM), (bs, n, BOX_DIM), &dev).unwrap();
        let ts = vec![t; bs];
        let noisy = m.schedule().q_sample(&x0, &eps, &ts).unwrap();
        let pred = m.forward(&noisy, &ts, &b.target, &b.source, &b.source_boxes, &b.anchors, &enc, &one, &one).unwrap();
        let x0h = m.schedule().predict_x0(&noisy, &pred, t, None).unwrap();
        let w: Vec<f32> = ex.iter().flat_map(|e| (0..n).map(move |s| if e.op_target == Some(s) { 1.0 } else { 0.0 })).collect();
        let w = Tensor::from_vec(w, (bs, n, 1), &dev).unwrap();
        let sum = |v: Tensor| v.abs().unwrap().broadcast_mul(&w).unwrap().sum_all().unwrap().to_scalar::<f32>().unwrap() / bs as f32;
        (sum((x0h - &x0).unwrap()), sum(x0))
    }

    /// The shipped bedroom layout model, on pairs of rooms it never saw (seed 99), predicts the
    /// edited object's clean offset well inside its size: the check that session 2's model
    /// failed (its error was larger than the offset). Measured on these pairs when shipped
    /// (t = 100, error / offset): translate 0.44, rotate 0.08, scale 0.23.
    #[test]
    fn shipped_bedroom_layout_predicts_the_stated_offsets() {
        let dir = bundle::models_dir().join("bedroom");
        let dev = Device::Cpu;
        let (m, meta): (LayoutDiffusion, LayoutMeta) = checkpoint::load(&dir, "layout", &dev, |vb, meta: &LayoutMeta| LayoutDiffusion::new(vb, &meta.config)).unwrap();
        assert!(meta.config.layout_anchored && meta.config.layout_predict_x0);
        let codes = bundle::object_codes_from(&bundle::models_dir(), &training_features().unwrap()).unwrap();
        let code_fn = |o: &crate::scene::Object| codes.codes(o);
        let db = FurnitureDb::embedded().unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        let pairs: Vec<EditPair> = generate_rooms(RoomType::Bedroom, 60, 99).unwrap().iter().flat_map(|s| edit_pairs(s, "held-out", 12, db, &mut rng)).collect();
        for (kind, bound) in [(OpKind::Translate, 0.6), (OpKind::Rotate, 0.3), (OpKind::Scale, 0.45)] {
            let ex: Vec<examples::Example> = pairs
                .iter()
                .filter(|p| p.op.kind() == kind)
                .take(32)
                .map(|p| examples::example(p, &meta.config, &meta.normalizer, &code_fn, None).unwrap())
                .collect();
            assert!(ex.len() >= 16, "{kind:?}: {} pairs", ex.len());
            let (err, size) = x0_error(&m, &meta, &ex, 100);
            println!("{kind:?}: |x̂0 − x0| {err:.3} vs |x0| {size:.3}");
            assert!(size > 0.1 && err < bound * size, "{kind:?}: error {err:.3} against an offset of {size:.3}");
        }
    }
}
