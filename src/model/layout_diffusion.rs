//! Target layout diffusion (TRAINING.md, "The models"): Gaussian DDPM over each target object's 8-d box
//! (position 3, size 3, cos/sin yaw, scaled to [−1, 1] by dataset bounds), ε-prediction,
//! conditioned on the target graph (classes, codes, edges), the source scene (context nodes
//! with clean boxes) and the command. Sampling by DDPM (100 respaced steps) or DDIM, in
//! `Regenerate` mode (every box sampled) or `Preserve` mode (boxes of untouched objects held at
//! their source values at every step, and exactly at the end — inpainting). Anchored configs
//! diffuse each box relative to an anchor (its source box, or an add's reference box): the
//! model then learns offsets, which the op's numbers state directly.

use candle_core::{DType, Device, Module, Result, Tensor};
use candle_nn::VarBuilder;
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::condition::{Condition, ConditionEncoder, EncodedCondition};
use super::config::EditorConfig;
use super::graph_diffusion::{block_edges, off_diagonal, role_ids, slot_encoding, GraphTensors};
use super::graph_transformer::{BlockInputs, GraphTransformer};
use super::layers::{batch_broadcast, layer_norm, randn_vec, Embed, Lin, TimestepEmbedding};
use super::schedule::{DdimSampler, DdpmSampler, GaussianSampler, GaussianSchedule};
use super::{StepReport, StepState};

pub use super::boxes::{BOX_DIM, BoxNormalizer};

/// What is saved beside the layout model's weights: its config and the box bounds it was
/// trained with (`checkpoint::save(dir, "bedroom/layout", &varmap, &meta, dtype)`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LayoutMeta {
    pub config: EditorConfig,
    pub normalizer: BoxNormalizer,
}

/// What a layout training step needs. Boxes are normalised; target classes/codes/edges come from
/// the target graph (no mask tokens); padded slots have the empty class.
#[derive(Debug, Clone)]
pub struct LayoutBatch {
    pub target: GraphTensors,
    /// `[B, N, 8]` f32.
    pub target_boxes: Tensor,
    pub source: GraphTensors,
    pub source_boxes: Tensor,
    /// `[B, N, 8]`: the anchor of each target slot (`model::encode::slot_anchors`; zeros where
    /// none). Used when the config is anchored.
    pub anchors: Tensor,
    /// `[B, N]` f32 loss weight per target slot (`layout_target_weight` on the op's target).
    pub weights: Tensor,
    pub cond: Condition,
}

/// The random parts of one layout training step (seeded, CPU): timesteps in `0..T`, ε, and the
/// CFG drops (`layout_cfg_drop_prob` each; a dropped source keeps its graph, loses its boxes).
#[derive(Debug, Clone)]
pub struct LayoutNoise {
    pub t: Vec<usize>,
    /// `[B, N, 8]`.
    pub eps: Vec<f32>,
    pub text_keep: Vec<f32>,
    pub source_keep: Vec<f32>,
}

impl LayoutNoise {
    pub fn draw(rng: &mut dyn rand::RngCore, cfg: &EditorConfig, batch: usize, n: usize) -> LayoutNoise {
        let t: Vec<usize> = (0..batch).map(|_| rng.random_range(0..cfg.layout_train_steps)).collect();
        Self::draw_at(rng, cfg, n, &t)
    }

    pub fn draw_at(rng: &mut dyn rand::RngCore, cfg: &EditorConfig, n: usize, t: &[usize]) -> LayoutNoise {
        let b = t.len();
        let eps = randn_vec(rng, b * n * BOX_DIM);
        let p = cfg.layout_cfg_drop_prob;
        let text_keep = (0..b).map(|_| if rng.random::<f32>() < p { 0.0 } else { 1.0 }).collect();
        let source_keep = (0..b).map(|_| if rng.random::<f32>() < p { 0.0 } else { 1.0 }).collect();
        LayoutNoise { t: t.to_vec(), eps, text_keep, source_keep }
    }
}

#[derive(Debug, Clone)]
pub struct LayoutLoss {
    /// Σ over the 8 box components of the squared ε error, averaged over real target boxes.
    pub total: Tensor,
    pub pos: f32,
    pub size: f32,
    pub angle: f32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LayoutSamplerKind {
    Ddpm,
    Ddim,
}

#[derive(Debug, Clone, Copy)]
pub struct LayoutSampleOptions {
    pub sampler: LayoutSamplerKind,
    pub steps: usize,
    /// CFG scale: `ε = ε_u + s (ε_c − ε_u)` (1 = conditional only).
    pub guidance: f32,
}

impl LayoutSampleOptions {
    pub fn from_config(cfg: &EditorConfig) -> LayoutSampleOptions {
        let sampler = if cfg.layout_ddim { LayoutSamplerKind::Ddim } else { LayoutSamplerKind::Ddpm };
        LayoutSampleOptions { sampler, steps: cfg.layout_sample_steps, guidance: cfg.layout_guidance }
    }
}

/// Which boxes the sampler generates.
#[derive(Debug, Clone, Copy)]
pub enum LayoutMode<'a> {
    /// Sample every real target box.
    Regenerate,
    /// `[B][N]`: slots the op does not touch (real objects present in both source and target at
    /// the same slot). Their boxes are held at the source box, noised to the current timestep,
    /// at every step, and set to it exactly at the end: they come out bit-identical.
    Preserve(&'a [Vec<bool>]),
    /// `[B][N]` per box dimension (position 3, size 3, cos/sin yaw): the same holding, one
    /// dimension at a time, so an op can regenerate only what it changes (a translate only the
    /// position, a rotate only the yaw).
    PreserveDims(&'a [Vec<[bool; BOX_DIM]>]),
    /// Like `PreserveDims`, but held at `values` (`[B, N, 8]`, normalised absolute boxes)
    /// instead of the source boxes: how the editor pins an edited object at the op's exact
    /// result, or a new one at its real size, while the rest is denoised around it.
    Inpaint { dims: &'a [Vec<[bool; BOX_DIM]>], values: &'a Tensor },
}

/// What pulls a layout sample toward what the room allows while it is denoised (the
/// constraint guidance of PhyScene): on the steps it guides, it moves each candidate's clean
/// estimate (normalised absolute boxes, one row per slot) out of collisions, walls and door
/// zones and toward the requested relation. See `model::guidance`.
pub trait LayoutGuide {
    /// Whether step `k` (0-based) of `total` is guided.
    fn guides(&self, k: usize, total: usize) -> bool;
    /// Corrects candidate `b`'s estimate at step `k` of `total` in place; true when it moved
    /// anything.
    fn correct(&self, step: (usize, usize), b: usize, rows: &mut [[f32; BOX_DIM]]) -> bool;
}

/// The target-layout denoiser.
#[derive(Debug, Clone)]
pub struct LayoutDiffusion {
    cfg: EditorConfig,
    cond: ConditionEncoder,
    class_emb: Embed,
    code_emb: Embed,
    node_in: Lin,
    /// Anchored configs: the anchor box, added to the target node embeddings.
    anchor_in: Option<Lin>,
    role: Embed,
    edge_emb: Embed,
    time: TimestepEmbedding,
    trunk: GraphTransformer,
    head: Lin,
    /// Doors and windows as context nodes (configs with `opening_nodes`).
    openings: Option<super::openings::OpeningNodes>,
    schedule: GaussianSchedule,
}

impl LayoutDiffusion {
    pub fn new(vb: VarBuilder, cfg: &EditorConfig) -> Result<LayoutDiffusion> {
        cfg.validate().map_err(candle_core::Error::Msg)?;
        let (w, e, k) = (cfg.width, cfg.edge_width, cfg.code_len);
        let dims = cfg.trunk_dims(false);
        Ok(LayoutDiffusion {
            cfg: cfg.clone(),
            cond: ConditionEncoder::new(cfg, vb.pp("cond"))?,
            class_emb: Embed::new(cfg.num_classes + 1, w, vb.pp("class_emb"))?,
            code_emb: Embed::new(cfg.codebook_size + 1, cfg.code_dim, vb.pp("code_emb"))?,
            node_in: Lin::new(w + k * cfg.code_dim + BOX_DIM, w, true, vb.pp("node_in"))?,
            anchor_in: if cfg.layout_anchored { Some(Lin::new(BOX_DIM, w, false, vb.pp("anchor_in"))?) } else { None },
            role: Embed::new(2, w, vb.pp("role"))?,
            edge_emb: Embed::new(cfg.num_relations + 1, e, vb.pp("edge_emb"))?,
            time: TimestepEmbedding::new(cfg.t_dim, vb.pp("time"))?,
            trunk: GraphTransformer::new(&dims, vb.pp("trunk"))?,
            head: Lin::new(w, BOX_DIM, true, vb.pp("head"))?,
            openings: if cfg.opening_nodes > 0 { Some(super::openings::OpeningNodes::new(w, vb.pp("openings"))?) } else { None },
            schedule: GaussianSchedule::linear(cfg.layout_train_steps, 1e-4, 0.02),
        })
    }

    pub fn config(&self) -> &EditorConfig {
        &self.cfg
    }

    pub fn schedule(&self) -> &GaussianSchedule {
        &self.schedule
    }

    pub fn encode_condition(&self, cond: &Condition) -> Result<EncodedCondition> {
        self.cond.encode(cond)
    }

    /// What the diffused value of each box is relative to: the anchors (masked to real target
    /// slots) in anchored configs, nothing otherwise.
    fn offset(&self, anchors: &Tensor, target: &GraphTensors) -> Result<Option<Tensor>> {
        if !self.cfg.layout_anchored {
            return Ok(None);
        }
        let mask = target.classes.ne(self.cfg.node_empty())?.to_dtype(DType::F32)?.unsqueeze(2)?;
        Ok(Some(anchors.broadcast_mul(&mask)?))
    }

    /// Normalised boxes → the diffused values: `(box − anchor) × layout_offset_scale` when
    /// anchored, the boxes themselves otherwise.
    fn to_diffused(&self, boxes: &Tensor, offset: Option<&Tensor>) -> Result<Tensor> {
        match offset {
            Some(a) => (boxes - a)? * f64::from(self.cfg.layout_offset_scale),
            None => Ok(boxes.clone()),
        }
    }

    /// The inverse of `to_diffused`.
    fn from_diffused(&self, x: &Tensor, offset: Option<&Tensor>) -> Result<Tensor> {
        match offset {
            Some(a) => (x / f64::from(self.cfg.layout_offset_scale))? + a,
            None => Ok(x.clone()),
        }
    }

    /// Predicted noise `[B, N, 8]` (zero on padded target slots) for noisy target boxes (relative
    /// to `anchors` when anchored) at timesteps `t` (`0..T`, one per example). An x0-predicting
    /// model's output is turned into noise: `ε = (x_t − √ᾱ_t x̂_0) / √(1 − ᾱ_t)`.
    #[allow(clippy::too_many_arguments)]
    pub fn forward(
        &self,
        noisy_boxes: &Tensor,
        t: &[usize],
        target: &GraphTensors,
        source: &GraphTensors,
        source_boxes: &Tensor,
        anchors: &Tensor,
        enc: &EncodedCondition,
        text_keep: &Tensor,
        source_keep: &Tensor,
    ) -> Result<Tensor> {
        let out = self.predict(noisy_boxes, t, target, source, source_boxes, anchors, enc, text_keep, source_keep)?;
        if !self.cfg.layout_predict_x0 {
            return Ok(out);
        }
        let dev = noisy_boxes.device();
        let b = t.len();
        let ab: Vec<f64> = t.iter().map(|&t| self.schedule.alphas_cumprod[t]).collect();
        let sa = Tensor::from_vec(ab.iter().map(|a| a.sqrt() as f32).collect::<Vec<_>>(), (b, 1, 1), dev)?;
        let s1 = Tensor::from_vec(ab.iter().map(|a| (1.0 - a).sqrt() as f32).collect::<Vec<_>>(), (b, 1, 1), dev)?;
        let mask = target.classes.ne(self.cfg.node_empty())?.to_dtype(DType::F32)?.unsqueeze(2)?;
        (noisy_boxes - out.broadcast_mul(&sa)?)?.broadcast_div(&s1)?.broadcast_mul(&mask)
    }

    /// The network's output `[B, N, 8]`: the noise, or x̂_0 for `layout_predict_x0` configs
    /// (zero on padded target slots).
    #[allow(clippy::too_many_arguments)]
    pub fn predict(
        &self,
        noisy_boxes: &Tensor,
        t: &[usize],
        target: &GraphTensors,
        source: &GraphTensors,
        source_boxes: &Tensor,
        anchors: &Tensor,
        enc: &EncodedCondition,
        text_keep: &Tensor,
        source_keep: &Tensor,
    ) -> Result<Tensor> {
        let cfg = &self.cfg;
        let (b, n) = target.classes.dims2()?;
        let dev = target.classes.device().clone();
        let k = cfg.code_len;
        let enc = enc.with_keep(text_keep)?;
        // Dropping the source (CFG) zeroes its boxes, as the reference; its graph stays.
        let src_boxes = source_boxes.broadcast_mul(&batch_broadcast(source_keep, 3)?)?;

        let classes = Tensor::cat(&[&target.classes, &source.classes], 1)?;
        let codes = Tensor::cat(&[&target.codes, &source.codes], 1)?;
        let boxes = Tensor::cat(&[noisy_boxes, &src_boxes], 1)?;
        let code_feat = self.code_emb.forward(&codes)?.reshape((b, 2 * n, k * cfg.code_dim))?;
        let x = self.node_in.forward(&Tensor::cat(&[&self.class_emb.forward(&classes)?, &code_feat, &boxes], 2)?)?;
        let mut x = x
            .broadcast_add(&slot_encoding(n, cfg.width, &dev)?)?
            .add(&self.role.forward(&role_ids(b, n, &dev)?)?)?;
        if let (Some(ft), Some(fs)) = (&enc.flags_target, &enc.flags_source) {
            x = (x + Tensor::cat(&[ft, fs], 1)?)?;
        }
        if let Some(a) = &self.anchor_in {
            let a = a.forward(anchors)?;
            x = (x + Tensor::cat(&[&a, &a.zeros_like()?], 1)?)?;
        }
        let mut edges = block_edges(&target.edges, &source.edges, cfg.edge_empty())?;
        let tgt_mask = target.classes.ne(cfg.node_empty())?.to_dtype(DType::F32)?;
        let src_mask = source.classes.ne(cfg.node_empty())?.to_dtype(DType::F32)?;
        let mut node_mask = Tensor::cat(&[&tgt_mask, &src_mask], 1)?;
        if let (Some(on), Some(o)) = (&self.openings, &source.openings) {
            let w = on.append(&x, &edges, &node_mask, o, cfg.edge_empty())?;
            (x, edges, node_mask) = (w.x, w.edges, w.node_mask);
        }
        let e = self.edge_emb.forward(&edges)?.broadcast_mul(&off_diagonal(x.dim(1)?, &dev)?)?;
        let tf: Vec<f32> = t.iter().map(|&t| t as f32).collect();
        let mut t_emb = self.time.forward(&tf, &dev)?;
        if let Some(op) = &enc.op_t {
            t_emb = (t_emb + op)?;
        }
        let io = BlockInputs { t_emb: &t_emb, ctx: &enc.ctx, ctx_mask: &enc.ctx_mask, node_mask: &node_mask };
        let (x, _) = self.trunk.forward(&x, &e, &io)?;
        let out = self.head.forward(&layer_norm(&x.narrow(1, 0, n)?)?)?;
        out.broadcast_mul(&tgt_mask.unsqueeze(2)?)
    }

    /// ε- (or x̂_0-) prediction loss on the real target boxes, weighted per slot
    /// (`LayoutBatch::weights`).
    pub fn loss(&self, batch: &LayoutBatch, noise: &LayoutNoise) -> Result<LayoutLoss> {
        let dev = batch.target_boxes.device();
        let (b, n, _) = batch.target_boxes.dims3()?;
        let eps = Tensor::from_slice(&noise.eps, (b, n, BOX_DIM), dev)?;
        let x0 = self.to_diffused(&batch.target_boxes, self.offset(&batch.anchors, &batch.target)?.as_ref())?;
        let noisy = self.schedule.q_sample(&x0, &eps, &noise.t)?;
        let enc = self.encode_condition(&batch.cond)?;
        let tk = Tensor::from_slice(&noise.text_keep, b, dev)?;
        let sk = Tensor::from_slice(&noise.source_keep, b, dev)?;
        let pred = self.predict(&noisy, &noise.t, &batch.target, &batch.source, &batch.source_boxes, &batch.anchors, &enc, &tk, &sk)?;
        let goal = if self.cfg.layout_predict_x0 { x0 } else { eps };
        let real = batch.target.classes.ne(self.cfg.node_empty())?.to_dtype(DType::F32)?;
        let mask = (real * &batch.weights)?.unsqueeze(2)?;
        let count = f64::from(mask.sum_all()?.to_scalar::<f32>()?.max(1.0));
        let sq = (pred - goal)?.sqr()?.broadcast_mul(&mask)?;
        let part = |a: usize, l: usize| -> Result<f32> { (sq.narrow(2, a, l)?.sum_all()? / count)?.to_scalar::<f32>() };
        Ok(LayoutLoss { pos: part(0, 3)?, size: part(3, 3)?, angle: part(6, 2)?, total: (sq.sum_all()? / count)? })
    }

    /// Guided noise `ε = ε_u + s (ε_c − ε_u)`, `ε_u` without text (+ op) and with the source boxes
    /// zeroed (the reference's unconditional branch); `s = 1` runs only the conditional pass.
    #[allow(clippy::too_many_arguments)]
    pub fn guided_eps(
        &self,
        noisy_boxes: &Tensor,
        t: &[usize],
        target: &GraphTensors,
        source: &GraphTensors,
        source_boxes: &Tensor,
        anchors: &Tensor,
        enc: &EncodedCondition,
        scale: f32,
    ) -> Result<Tensor> {
        let b = target.batch();
        let dev = noisy_boxes.device();
        if scale == 1.0 {
            let one = Tensor::ones(b, DType::F32, dev)?;
            return self.forward(noisy_boxes, t, target, source, source_boxes, anchors, enc, &one, &one);
        }
        if super::parallel::workers() > 1 {
            // The two passes side by side, one thread each.
            let (zero, one) = (Tensor::zeros(b, DType::F32, dev)?, Tensor::ones(b, DType::F32, dev)?);
            let (u, c) = super::parallel::join(
                || self.forward(noisy_boxes, t, target, source, source_boxes, anchors, enc, &zero, &zero),
                || self.forward(noisy_boxes, t, target, source, source_boxes, anchors, enc, &one, &one),
            );
            let u = u?;
            return &u + ((c? - &u)? * scale as f64)?;
        }
        let keep: Vec<f32> = (0..2 * b).map(|i| if i < b { 0.0 } else { 1.0 }).collect();
        let keep = Tensor::from_vec(keep, 2 * b, dev)?;
        let tt: Vec<usize> = t.iter().chain(t.iter()).copied().collect();
        let both = self.forward(
            &Tensor::cat(&[noisy_boxes, noisy_boxes], 0)?,
            &tt,
            &target.repeat(2)?,
            &source.repeat(2)?,
            &Tensor::cat(&[source_boxes, source_boxes], 0)?,
            &Tensor::cat(&[anchors, anchors], 0)?,
            &enc.repeat(2)?,
            &keep,
            &keep,
        )?;
        let (u, c) = (both.narrow(0, 0, b)?, both.narrow(0, b, b)?);
        &u + ((c - &u)? * scale as f64)?
    }

    /// Samples normalised target boxes `[B, N, 8]` (absolute, zero on padded slots), calling
    /// `report` after every step with the current boxes and the current clean estimate x̂_0
    /// (normalised, absolute; see `BoxNormalizer::denormalize`).
    #[allow(clippy::too_many_arguments)]
    pub fn sample(
        &self,
        target: &GraphTensors,
        source: &GraphTensors,
        source_boxes: &Tensor,
        anchors: &Tensor,
        cond: &Condition,
        mode: LayoutMode,
        opts: &LayoutSampleOptions,
        rng: &mut dyn rand::RngCore,
        report: &mut dyn FnMut(StepReport) -> Result<()>,
    ) -> Result<Tensor> {
        self.sample_guided(target, source, source_boxes, anchors, cond, mode, opts, None, rng, report)
    }

    /// [`Self::sample`] with `guide` correcting the clean estimate x̂_0 of the steps it guides:
    /// the step then continues from the corrected estimate (its noise re-derived from it,
    /// `ε = (x_t − √ᾱ_t x̂_0) / √(1 − ᾱ_t)`), so the network denoises on from a sample that
    /// already keeps clear of what the guide judges.
    #[allow(clippy::too_many_arguments)]
    pub fn sample_guided(
        &self,
        target: &GraphTensors,
        source: &GraphTensors,
        source_boxes: &Tensor,
        anchors: &Tensor,
        cond: &Condition,
        mode: LayoutMode,
        opts: &LayoutSampleOptions,
        guide: Option<&dyn LayoutGuide>,
        rng: &mut dyn rand::RngCore,
        report: &mut dyn FnMut(StepReport) -> Result<()>,
    ) -> Result<Tensor> {
        let (b, n) = target.classes.dims2()?;
        let dev = target.classes.device().clone();
        // x̂_0 is clipped to the range of the diffused values: boxes lie in [−1, 1], offsets
        // between two of them in [−2, 2] times the offset scale.
        let clip = Some(if self.cfg.layout_anchored { 2.0 * self.cfg.layout_offset_scale } else { 1.0 });
        let sampler: Box<dyn GaussianSampler> = match opts.sampler {
            LayoutSamplerKind::Ddpm => Box::new(DdpmSampler { clip, ..DdpmSampler::new(self.schedule.clone(), opts.steps) }),
            LayoutSamplerKind::Ddim => Box::new(DdimSampler { clip, ..DdimSampler::new(self.schedule.clone(), opts.steps) }),
        };
        let enc = self.encode_condition(cond)?;
        let mask = target.classes.ne(self.cfg.node_empty())?.to_dtype(DType::F32)?.unsqueeze(2)?;
        let shape = (b, n, BOX_DIM);
        // Per (example, slot, dimension): 1 = held at the source box.
        let flags: Option<Vec<u8>> = match mode {
            LayoutMode::Regenerate => None,
            LayoutMode::Preserve(p) => {
                check_mask(p, b, n)?;
                Some(p.iter().flat_map(|r| r.iter().flat_map(|&x| [u8::from(x); BOX_DIM])).collect())
            }
            LayoutMode::PreserveDims(p) | LayoutMode::Inpaint { dims: p, .. } => {
                check_mask(p, b, n)?;
                Some(p.iter().flat_map(|r| r.iter().flat_map(|d| d.map(u8::from))).collect())
            }
        };
        let held_values = match mode {
            LayoutMode::Inpaint { values, .. } => values,
            _ => source_boxes,
        };
        let preserve = flags.map(|v| Tensor::from_vec(v, shape, &dev)).transpose()?;
        let hold = |x: &Tensor, value: &Tensor| -> Result<Tensor> {
            match &preserve {
                Some(p) => p.where_cond(value, x),
                None => Ok(x.clone()),
            }
        };
        // Diffused values are relative to the offset; held boxes are the source boxes in that
        // space, and the output is put back in absolute terms with held values copied exactly.
        let offset = self.offset(anchors, target)?;
        let held = self.to_diffused(held_values, offset.as_ref())?;
        let absolute = |v: &Tensor| -> Result<Tensor> { hold(&self.from_diffused(v, offset.as_ref())?.broadcast_mul(&mask)?, held_values) };
        let randn = |rng: &mut dyn rand::RngCore| Tensor::from_vec(randn_vec(rng, b * n * BOX_DIM), shape, &dev);
        let mut x = randn(rng)?.broadcast_mul(&mask)?;
        let total = sampler.timesteps().len();
        for k in 0..total {
            let t = sampler.timesteps()[k];
            if preserve.is_some() {
                let noised = self.schedule.q_sample(&held, &randn(rng)?, &vec![t; b])?;
                x = hold(&x, &noised)?;
            }
            let to_rows = |v: &Tensor| -> Result<Vec<Vec<[f32; BOX_DIM]>>> {
                let v = absolute(v)?.flatten_all()?.to_vec1::<f32>()?;
                Ok(v.chunks(n * BOX_DIM).map(|r| r.chunks(BOX_DIM).map(|c| c.try_into().unwrap()).collect()).collect())
            };
            let mut eps = self.guided_eps(&x, &vec![t; b], target, source, source_boxes, anchors, &enc, opts.guidance)?;
            let noise = if sampler.needs_noise(k) { Some(randn(rng)?) } else { None };
            let mut x0 = self.schedule.predict_x0(&x, &eps, t, clip)?;
            let ab = self.schedule.alpha_bar(Some(t));
            let mut guided = false;
            if let Some(g) = guide.filter(|g| g.guides(k, total) && ab < 1.0) {
                let mut rows = to_rows(&x0)?;
                let moved = rows.iter_mut().enumerate().fold(false, |any, (bi, r)| g.correct((k, total), bi, r) | any);
                if moved {
                    let flat: Vec<f32> = rows.iter().flatten().flatten().copied().collect();
                    x0 = self.to_diffused(&Tensor::from_vec(flat, shape, &dev)?, offset.as_ref())?.broadcast_mul(&mask)?;
                    eps = ((&x - (&x0 * ab.sqrt())?)? / (1.0 - ab).sqrt())?;
                    guided = true;
                }
            }
            x = sampler.step(k, &eps, &x, noise.as_ref())?.broadcast_mul(&mask)?;
            let noise = (1.0 - ab).max(0.0).sqrt() as f32;
            report(StepReport { step: k + 1, total, noise, guided, state: StepState::Layout { boxes: to_rows(&x)?, predicted: to_rows(&x0)? } })?;
        }
        absolute(&x)
    }
}

/// A preserve mask must have one row of `n` slots per example.
fn check_mask<T>(p: &[Vec<T>], b: usize, n: usize) -> Result<()> {
    if p.len() != b || p.iter().any(|r| r.len() != n) {
        candle_core::bail!("preserve mask must be [{b}][{n}]");
    }
    Ok(())
}

/// A `[B, N, 8]` tensor from normalised boxes per slot (`None` = padded slot, zeros).
pub fn boxes_tensor(rows: &[Vec<Option<[f32; BOX_DIM]>>], dev: &Device) -> Result<Tensor> {
    let b = rows.len();
    let n = rows.first().map_or(0, |r| r.len());
    let v: Vec<f32> = rows.iter().flat_map(|r| r.iter().flat_map(|x| x.unwrap_or([0.0; BOX_DIM]))).collect();
    Tensor::from_vec(v, (b, n, BOX_DIM), dev)
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::model::graph_diffusion::tests::{assert_all_params_have_gradients, random_graph, tiny_cfg, toy_condition};
    use crate::model::graph_diffusion::SlotGraph;
    use crate::scene::RoomType;
    use candle_nn::{Optimizer, VarMap};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn toy_layout(cfg: &EditorConfig, b: usize, seed: u64, dev: &Device) -> LayoutBatch {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = cfg.max_nodes;
        let src: Vec<SlotGraph> = (0..b).map(|_| random_graph(&mut rng, cfg, n, n - 1)).collect();
        let boxes = |rng: &mut ChaCha8Rng, g: &SlotGraph| -> Vec<Option<[f32; 8]>> {
            (0..n)
                .map(|i| {
                    (g.classes[i] != cfg.node_empty()).then(|| {
                        let mut b = [0f32; 8];
                        for v in b.iter_mut().take(6) {
                            *v = rng.random_range(-0.9..0.9);
                        }
                        let a: f32 = rng.random_range(0.0..std::f32::consts::TAU);
                        (b[6], b[7]) = (a.cos(), a.sin());
                        b
                    })
                })
                .collect()
        };
        let sb: Vec<_> = src.iter().map(|g| boxes(&mut rng, g)).collect();
        let mut tb = sb.clone();
        for r in &mut tb {
            if let Some(b0) = r[0].as_mut() {
                b0[0] = (b0[0] + 0.3).min(1.0);
            }
        }
        LayoutBatch {
            target: GraphTensors::from_slots(&src, dev).unwrap(),
            target_boxes: boxes_tensor(&tb, dev).unwrap(),
            source: GraphTensors::from_slots(&src, dev)
                .unwrap()
                .with_openings(&crate::model::graph_diffusion::tests::toy_openings(&mut rng, b), 2.min(cfg.opening_nodes))
                .unwrap(),
            source_boxes: boxes_tensor(&sb, dev).unwrap(),
            anchors: boxes_tensor(&sb, dev).unwrap(),
            weights: Tensor::ones((b, n), DType::F32, dev).unwrap(),
            cond: toy_condition(cfg, b, n, dev),
        }
    }

    fn model(cfg: &EditorConfig) -> (VarMap, LayoutDiffusion) {
        let vm = VarMap::new();
        let m = LayoutDiffusion::new(VarBuilder::from_varmap(&vm, DType::F32, &Device::Cpu), cfg).unwrap();
        (vm, m)
    }

    #[test]
    fn normalizer_round_trips() {
        let n = BoxNormalizer::for_room(RoomType::Bedroom);
        let raw = [0.5f32, 0.55, -0.75, 1.9, 1.1, 2.15, 0.0, 1.0];
        let z = n.normalize(&raw);
        assert!(z.iter().all(|v| (-1.0..=1.0).contains(v)));
        let back = n.denormalize(&z);
        for i in 0..8 {
            assert!((back[i] - raw[i]).abs() < 1e-5);
        }
        assert!((BoxNormalizer::yaw_degrees(&raw) - 90.0).abs() < 1e-4);
        let f = BoxNormalizer::fit([&raw, &[0.0; 8]]);
        assert_eq!(f.normalize(&raw)[0], 1.0);
    }

    #[test]
    fn forward_shapes_and_padding() {
        let dev = Device::Cpu;
        let cfg = tiny_cfg();
        let (_vm, m) = model(&cfg);
        let batch = toy_layout(&cfg, 2, 1, &dev);
        let enc = m.encode_condition(&batch.cond).unwrap();
        let one = Tensor::ones(2, DType::F32, &dev).unwrap();
        let x = Tensor::randn(0f32, 1.0, (2, 4, 8), &dev).unwrap();
        let a = m.forward(&x, &[10, 500], &batch.target, &batch.source, &batch.source_boxes, &batch.anchors, &enc, &one, &one).unwrap();
        assert_eq!(a.dims(), &[2, 4, 8]);
        let av = a.to_vec3::<f32>().unwrap();
        assert!(av[0][3].iter().all(|&v| v == 0.0), "padded target slot predicts zero");
        // Change the padded slot 3's noisy box and source box: real outputs identical.
        let mut xv = x.to_vec3::<f32>().unwrap();
        let mut sv = batch.source_boxes.to_vec3::<f32>().unwrap();
        for bi in 0..2 {
            xv[bi][3] = vec![3.0; 8];
            sv[bi][3] = vec![-2.0; 8];
        }
        let x2 = Tensor::new(xv, &dev).unwrap();
        let s2 = Tensor::new(sv, &dev).unwrap();
        let b2 = m.forward(&x2, &[10, 500], &batch.target, &batch.source, &s2, &batch.anchors, &enc, &one, &one).unwrap();
        assert_eq!(av, b2.to_vec3::<f32>().unwrap());
        let c = m.forward(&x, &[11, 500], &batch.target, &batch.source, &batch.source_boxes, &batch.anchors, &enc, &one, &one).unwrap();
        assert_ne!(av, c.to_vec3::<f32>().unwrap());
        // The doors and windows are context the prediction reads: without them it differs, and
        // a padding row (all zeros) is no opening.
        let bare = GraphTensors { openings: None, ..batch.source.clone() };
        let d = m.forward(&x, &[10, 500], &batch.target, &bare, &batch.source_boxes, &batch.anchors, &enc, &one, &one).unwrap().to_vec3::<f32>().unwrap();
        assert_ne!(av, d);
        let o = batch.source.openings.clone().unwrap();
        let padded = GraphTensors { openings: Some(Tensor::cat(&[&o, &o.zeros_like().unwrap()], 1).unwrap()), ..batch.source.clone() };
        let e = m.forward(&x, &[10, 500], &batch.target, &padded, &batch.source_boxes, &batch.anchors, &enc, &one, &one).unwrap().to_vec3::<f32>().unwrap();
        let close = av.iter().flatten().flatten().zip(e.iter().flatten().flatten()).all(|(p, q)| (p - q).abs() < 1e-4);
        assert!(close, "zero rows are padding");
    }

    #[test]
    fn every_parameter_gets_a_gradient_and_loss_falls() {
        let dev = Device::Cpu;
        let cfg = tiny_cfg();
        let (vm, m) = model(&cfg);
        let batch = toy_layout(&cfg, 3, 2, &dev);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut noise = LayoutNoise::draw_at(&mut rng, &cfg, 4, &[100, 400, 900]);
        noise.text_keep = vec![1.0; 3];
        noise.source_keep = vec![1.0; 3];
        let l = m.loss(&batch, &noise).unwrap();
        assert!(l.pos > 0.0 && l.size > 0.0 && l.angle > 0.0);
        assert_all_params_have_gradients(&vm, &l.total);

        let mut opt = candle_nn::AdamW::new(vm.all_vars(), candle_nn::ParamsAdamW { lr: 3e-3, weight_decay: 0.0, ..Default::default() }).unwrap();
        let mut losses = Vec::new();
        for _ in 0..30 {
            let l = m.loss(&batch, &noise).unwrap();
            losses.push(l.total.to_scalar::<f32>().unwrap());
            opt.backward_step(&l.total).unwrap();
        }
        assert!(*losses.last().unwrap() < 0.5 * losses[0], "loss did not fall: {losses:?}");
    }

    #[test]
    fn guidance_scale_reduces_to_single_passes() {
        let dev = Device::Cpu;
        let cfg = tiny_cfg();
        let (_vm, m) = model(&cfg);
        let batch = toy_layout(&cfg, 2, 3, &dev);
        let enc = m.encode_condition(&batch.cond).unwrap();
        let x = Tensor::randn(0f32, 1.0, (2, 4, 8), &dev).unwrap();
        let t = [300, 300];
        let single = |k: f32| {
            let keep = Tensor::new(&[k, k], &dev).unwrap();
            m.forward(&x, &t, &batch.target, &batch.source, &batch.source_boxes, &batch.anchors, &enc, &keep, &keep).unwrap().flatten_all().unwrap().to_vec1::<f32>().unwrap()
        };
        let guided = |s: f32| {
            m.guided_eps(&x, &t, &batch.target, &batch.source, &batch.source_boxes, &batch.anchors, &enc, s).unwrap().flatten_all().unwrap().to_vec1::<f32>().unwrap()
        };
        let close = |a: &[f32], b: &[f32]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5);
        assert!(close(&guided(0.0), &single(0.0)));
        assert!(close(&guided(1.0), &single(1.0)));
        assert!(!close(&single(0.0), &single(1.0)));
        let (g, u, c) = (guided(1.2), single(0.0), single(1.0));
        for i in 0..g.len() {
            assert!((g[i] - (u[i] + 1.2 * (c[i] - u[i]))).abs() < 1e-4);
        }
    }

    #[test]
    fn two_workers_give_the_one_worker_guidance() {
        let dev = Device::Cpu;
        let cfg = tiny_cfg();
        let (_vm, m) = model(&cfg);
        let batch = toy_layout(&cfg, 2, 3, &dev);
        let enc = m.encode_condition(&batch.cond).unwrap();
        let x = Tensor::randn(0f32, 1.0, (2, 4, 8), &dev).unwrap();
        let eps = |w: usize| {
            crate::model::parallel::set_workers(w);
            let e = m.guided_eps(&x, &[300, 300], &batch.target, &batch.source, &batch.source_boxes, &batch.anchors, &enc, 1.5).unwrap();
            e.flatten_all().unwrap().to_vec1::<f32>().unwrap()
        };
        let (one, two) = (eps(1), eps(2));
        crate::model::parallel::set_workers(1);
        assert!(one.iter().zip(&two).all(|(a, b)| (a - b).abs() < 1e-5), "two workers differ from one");
    }


    #[test]
    fn anchored_loss_diffuses_offsets_from_the_anchor_with_slot_weights() {
        let dev = Device::Cpu;
        let cfg = tiny_cfg();
        assert!(cfg.layout_anchored);
        let (_vm, m) = model(&cfg);
        let mut batch = toy_layout(&cfg, 2, 6, &dev);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut noise = LayoutNoise::draw_at(&mut rng, &cfg, 4, &[50, 700]);
        noise.text_keep = vec![1.0; 2];
        noise.source_keep = vec![1.0; 2];
        let manual = |batch: &LayoutBatch| -> f32 {
            let eps = Tensor::from_slice(&noise.eps, (2, 4, 8), &dev).unwrap();
            let real = batch.target.classes.ne(cfg.node_empty()).unwrap().to_dtype(DType::F32).unwrap();
            let offset = (&batch.target_boxes - batch.anchors.broadcast_mul(&real.unsqueeze(2).unwrap()).unwrap()).unwrap();
            let offset = (offset * f64::from(cfg.layout_offset_scale)).unwrap();
            let noisy = m.schedule().q_sample(&offset, &eps, &noise.t).unwrap();
            let enc = m.encode_condition(&batch.cond).unwrap();
            let one = Tensor::ones(2, DType::F32, &dev).unwrap();
            let pred = m.predict(&noisy, &noise.t, &batch.target, &batch.source, &batch.source_boxes, &batch.anchors, &enc, &one, &one).unwrap();
            let w = (real * &batch.weights).unwrap();
            let goal = if cfg.layout_predict_x0 { offset } else { eps };
            let sq = (pred - goal).unwrap().sqr().unwrap().sum(2).unwrap();
            let total = (sq * &w).unwrap().sum_all().unwrap().to_scalar::<f32>().unwrap();
            total / w.sum_all().unwrap().to_scalar::<f32>().unwrap()
        };
        let l = m.loss(&batch, &noise).unwrap().total.to_scalar::<f32>().unwrap();
        assert!((l - manual(&batch)).abs() < 1e-5 * l.max(1.0), "{l} vs {}", manual(&batch));
        batch.weights = Tensor::new(&[[5f32, 1.0, 1.0, 1.0], [1.0, 5.0, 1.0, 1.0]], &dev).unwrap();
        let lw = m.loss(&batch, &noise).unwrap().total.to_scalar::<f32>().unwrap();
        assert!((lw - manual(&batch)).abs() < 1e-5 * lw.max(1.0));
        assert_ne!(l, lw, "slot weights change the loss");
    }

    #[test]
    fn preserve_mode_keeps_untouched_boxes_bit_identical() {
        for anchored in [true, false] {
            preserve_mode_case(EditorConfig { layout_anchored: anchored, ..tiny_cfg() });
        }
    }

    fn preserve_mode_case(cfg: EditorConfig) {
        let dev = Device::Cpu;
        let (_vm, m) = model(&cfg);
        let mut batch = toy_layout(&cfg, 2, 5, &dev);
        // Anchors that differ from the source boxes: held boxes still come out exact.
        batch.anchors = (&batch.anchors * 0.7).unwrap();
        let preserve = vec![vec![false, true, true, false], vec![true, false, true, false]];
        for sampler in [LayoutSamplerKind::Ddpm, LayoutSamplerKind::Ddim] {
            let opts = LayoutSampleOptions { sampler, steps: 8, guidance: 1.2 };
            let mut rng = ChaCha8Rng::seed_from_u64(7);
            let mut reports = Vec::new();
            let out = m
                .sample(&batch.target, &batch.source, &batch.source_boxes, &batch.anchors, &batch.cond, LayoutMode::Preserve(&preserve), &opts, &mut rng, &mut |r| {
                    reports.push(r);
                    Ok(())
                })
                .unwrap();
            assert_eq!(reports.len(), 8);
            let o = out.to_vec3::<f32>().unwrap();
            let s = batch.source_boxes.to_vec3::<f32>().unwrap();
            for bi in 0..2 {
                for i in 0..4 {
                    if preserve[bi][i] {
                        let (a, b): (Vec<u32>, Vec<u32>) =
                            (o[bi][i].iter().map(|v| v.to_bits()).collect(), s[bi][i].iter().map(|v| v.to_bits()).collect());
                        assert_eq!(a, b, "slot {bi}/{i} not bit-identical");
                    }
                }
                assert_ne!(o[bi][if bi == 0 { 0 } else { 1 }], s[bi][if bi == 0 { 0 } else { 1 }], "edited slot is sampled");
                assert!(o[bi][3].iter().all(|&v| v == 0.0), "padded slot is zero");
            }
            let StepState::Layout { boxes, predicted } = &reports[3].state else { panic!("layout report") };
            assert_eq!(boxes[0][1].to_vec(), s[0][1]);
            assert_eq!(predicted.len(), 2);
            // Regenerate mode samples everything.
            let mut rng = ChaCha8Rng::seed_from_u64(7);
            let r = m
                .sample(&batch.target, &batch.source, &batch.source_boxes, &batch.anchors, &batch.cond, LayoutMode::Regenerate, &opts, &mut rng, &mut |_| Ok(()))
                .unwrap()
                .to_vec3::<f32>()
                .unwrap();
            assert_ne!(r[0][1], s[0][1]);
        }
    }
}
