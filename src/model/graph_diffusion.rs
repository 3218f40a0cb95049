//! Target graph diffusion (TRAINING.md, "The models"): absorbing discrete diffusion over the target scene graph —
//! per slot a class (room categories + empty + mask) and `K` object-feature codes
//! (codebook + empty + mask), per slot pair an edge (10 predicates + empty + mask; the upper
//! triangle is the variable, the lower its mirror with the reversed predicate). The network
//! predicts x0 (logits without the mask class); the source graph is appended as context nodes.
//!
//! Slot alignment: target slot `i` and source slot `i` are meant to be the same object (both get
//! the same slot encoding); an added object takes a slot that is empty in the source, a removed
//! one leaves its target slot empty. The data pipeline must build pairs that way.

use candle_core::{DType, Device, Module, Result, Tensor};
use candle_nn::VarBuilder;
use rand::Rng;

use super::condition::{Condition, ConditionEncoder, EncodedCondition};
use super::config::EditorConfig;
use super::graph_transformer::{BlockInputs, GraphTransformer};
use super::layers::{layer_norm, log_softmax, masked_cross_entropy, softmax, Embed, Lin, TimestepEmbedding};
use super::openings::{openings_tensor, OpeningNodes, OPENING_DIM};
use super::schedule::AbsorbingSchedule;
use super::{StepReport, StepState};
use crate::scene::graph::{Relation, SceneGraph};

/// Edge class → its reverse (`k ↔ k + R/2` for predicates, empty and mask map to themselves).
pub fn reverse_edge_table(num_relations: usize) -> Vec<u32> {
    let h = num_relations / 2;
    (0..num_relations + 2).map(|k| if k < num_relations { ((k + h) % num_relations) as u32 } else { k as u32 }).collect()
}

/// One scene graph in slot form (CPU): `N` classes, `N × K` codes, `N × N` edges (row-major;
/// `edges[i*N + j]` = "slot i REL slot j", mirrored, diagonal empty).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SlotGraph {
    pub n: usize,
    pub k: usize,
    pub classes: Vec<u32>,
    pub codes: Vec<u32>,
    pub edges: Vec<u32>,
}

impl SlotGraph {
    /// All slots empty (no objects).
    pub fn empty(cfg: &EditorConfig, n: usize) -> SlotGraph {
        SlotGraph {
            n,
            k: cfg.code_len,
            classes: vec![cfg.node_empty(); n],
            codes: vec![cfg.code_empty(); n * cfg.code_len],
            edges: vec![cfg.edge_empty(); n * n],
        }
    }

    /// Everything masked (the start of sampling); the diagonal stays empty.
    pub fn masked(cfg: &EditorConfig, n: usize) -> SlotGraph {
        let mut g = SlotGraph {
            n,
            k: cfg.code_len,
            classes: vec![cfg.node_mask(); n],
            codes: vec![cfg.code_mask(); n * cfg.code_len],
            edges: vec![cfg.edge_mask(); n * n],
        };
        for i in 0..n {
            g.edges[i * n + i] = cfg.edge_empty();
        }
        g
    }

    pub fn set_node(&mut self, slot: usize, class: u32, codes: &[u32]) {
        self.classes[slot] = class;
        self.codes[slot * self.k..(slot + 1) * self.k].copy_from_slice(&codes[..self.k]);
    }

    /// Sets "i REL j" and its mirror "j REV(REL) i"; `None` = no relation (empty).
    pub fn set_relation(&mut self, i: usize, j: usize, rel: Option<Relation>, cfg: &EditorConfig) {
        let e = rel.map_or(cfg.edge_empty(), |r| r.index() as u32);
        self.set_edge(i, j, e, cfg);
    }

    /// Sets edge class `e` on (i, j) and its reverse on (j, i).
    pub fn set_edge(&mut self, i: usize, j: usize, e: u32, cfg: &EditorConfig) {
        if i == j {
            return;
        }
        let rev = reverse_edge_table(cfg.num_relations);
        self.edges[i * self.n + j] = e;
        self.edges[j * self.n + i] = rev[e as usize];
    }

    pub fn edge(&self, i: usize, j: usize) -> u32 {
        self.edges[i * self.n + j]
    }

    pub fn relation(&self, i: usize, j: usize) -> Option<Relation> {
        Relation::from_index(self.edge(i, j) as usize)
    }

    /// Builds a slot graph from a scene's objects: object `o` has class/codes `nodes[o]` and goes
    /// to slot `slots[o]`; edges from the scene graph.
    pub fn from_scene_graph(cfg: &EditorConfig, n: usize, nodes: &[(u32, Vec<u32>)], graph: &SceneGraph, slots: &[usize]) -> SlotGraph {
        let mut g = SlotGraph::empty(cfg, n);
        for (o, (c, codes)) in nodes.iter().enumerate() {
            g.set_node(slots[o], *c, codes);
        }
        for a in 0..graph.len() {
            for b in a + 1..graph.len() {
                g.set_relation(slots[a], slots[b], graph.get(a, b), cfg);
            }
        }
        g
    }

    /// The first `m` slots (`m ≤ n`): what a batch keeps when the slots after `m` are empty.
    pub fn truncated(&self, m: usize) -> SlotGraph {
        let m = m.min(self.n);
        SlotGraph {
            n: m,
            k: self.k,
            classes: self.classes[..m].to_vec(),
            codes: self.codes[..m * self.k].to_vec(),
            edges: (0..m).flat_map(|i| self.edges[i * self.n..i * self.n + m].iter().copied()).collect(),
        }
    }

    /// Mirrored edges and an empty diagonal.
    pub fn is_consistent(&self, cfg: &EditorConfig) -> bool {
        let rev = reverse_edge_table(cfg.num_relations);
        (0..self.n).all(|i| {
            self.edge(i, i) == cfg.edge_empty()
                && (0..self.n).all(|j| i == j || self.edge(j, i) == rev[self.edge(i, j) as usize])
        })
    }

    /// An empty slot has empty codes and no relations.
    pub fn clear_empty_nodes(&mut self, cfg: &EditorConfig) {
        for i in 0..self.n {
            if self.classes[i] == cfg.node_empty() {
                for c in &mut self.codes[i * self.k..(i + 1) * self.k] {
                    *c = cfg.code_empty();
                }
                for j in 0..self.n {
                    if j != i {
                        self.set_edge(i, j, cfg.edge_empty(), cfg);
                    }
                }
            }
        }
    }
}

/// A batch of slot graphs as tensors: classes `[B, N]`, codes `[B, N, K]`, edges `[B, N, N]`,
/// all u32.
#[derive(Debug, Clone)]
pub struct GraphTensors {
    pub classes: Tensor,
    pub codes: Tensor,
    pub edges: Tensor,
    /// A source graph's doors and windows `[B, K, OPENING_DIM]` f32 (`model::openings`), read
    /// by models with opening nodes; `None` for target graphs and rooms read without them.
    pub openings: Option<Tensor>,
}

impl GraphTensors {
    pub fn from_slots(graphs: &[SlotGraph], dev: &Device) -> Result<GraphTensors> {
        let b = graphs.len();
        let (n, k) = graphs.first().map_or((0, 0), |g| (g.n, g.k));
        let cat = |f: &dyn Fn(&SlotGraph) -> &Vec<u32>| -> Vec<u32> { graphs.iter().flat_map(|g| f(g).iter().copied()).collect() };
        Ok(GraphTensors {
            classes: Tensor::from_vec(cat(&|g| &g.classes), (b, n), dev)?,
            codes: Tensor::from_vec(cat(&|g| &g.codes), (b, n, k), dev)?,
            edges: Tensor::from_vec(cat(&|g| &g.edges), (b, n, n), dev)?,
            openings: None,
        })
    }

    /// With the rooms' doors and windows (one row list per example; see `model::openings`).
    pub fn with_openings(mut self, rows: &[Vec<[f32; OPENING_DIM]>], k: usize) -> Result<GraphTensors> {
        if k > 0 {
            self.openings = Some(openings_tensor(rows, k, self.classes.device())?);
        }
        Ok(self)
    }

    pub fn batch(&self) -> usize {
        self.classes.dim(0).unwrap_or(0)
    }

    pub fn nodes(&self) -> usize {
        self.classes.dim(1).unwrap_or(0)
    }

    pub fn repeat(&self, times: usize) -> Result<GraphTensors> {
        let r = |t: &Tensor| Tensor::cat(&vec![t; times], 0);
        Ok(GraphTensors { classes: r(&self.classes)?, codes: r(&self.codes)?, edges: r(&self.edges)?, openings: self.openings.as_ref().map(r).transpose()? })
    }
}

/// What a graph training step needs: the target graph (x0), the source graph and the condition.
#[derive(Debug, Clone)]
pub struct GraphBatch {
    pub target: GraphTensors,
    pub source: GraphTensors,
    pub cond: Condition,
}

/// The random parts of one training step, drawn on the CPU from a seeded RNG (so a step is
/// reproducible): a timestep per example, which tokens are masked (each with `1 − ᾱ_t`; edge
/// masks symmetric), and the classifier-free-guidance drops.
#[derive(Debug, Clone)]
pub struct GraphNoise {
    pub t: Vec<usize>,
    /// `[B, N]`, `[B, N, K]`, `[B, N, N]` (1 = masked).
    pub node_masked: Vec<u8>,
    pub code_masked: Vec<u8>,
    pub edge_masked: Vec<u8>,
    /// `[B]`: 1 keeps the text (+ op) condition / the source graph's edges and codes.
    pub text_keep: Vec<f32>,
    pub source_keep: Vec<f32>,
}

impl GraphNoise {
    pub fn draw(rng: &mut dyn rand::RngCore, cfg: &EditorConfig, batch: usize, n: usize) -> GraphNoise {
        let sched = AbsorbingSchedule::new(cfg.graph_steps);
        let t: Vec<usize> = (0..batch).map(|_| sched.sample_t(rng)).collect();
        Self::draw_at(rng, cfg, n, &t)
    }

    /// Noise at given timesteps (one per example).
    pub fn draw_at(rng: &mut dyn rand::RngCore, cfg: &EditorConfig, n: usize, t: &[usize]) -> GraphNoise {
        let sched = AbsorbingSchedule::new(cfg.graph_steps);
        let (b, k) = (t.len(), cfg.code_len);
        let mut node_masked = vec![0u8; b * n];
        let mut code_masked = vec![0u8; b * n * k];
        let mut edge_masked = vec![0u8; b * n * n];
        let mut text_keep = vec![1f32; b];
        let mut source_keep = vec![1f32; b];
        for bi in 0..b {
            let p = sched.mask_prob(t[bi]);
            for v in &mut node_masked[bi * n..(bi + 1) * n] {
                *v = u8::from(rng.random::<f64>() < p);
            }
            for v in &mut code_masked[bi * n * k..(bi + 1) * n * k] {
                *v = u8::from(rng.random::<f64>() < p);
            }
            for i in 0..n {
                for j in i + 1..n {
                    let m = u8::from(rng.random::<f64>() < p);
                    edge_masked[bi * n * n + i * n + j] = m;
                    edge_masked[bi * n * n + j * n + i] = m;
                }
            }
            if rng.random::<f32>() < cfg.cfg_drop_prob {
                text_keep[bi] = 0.0;
            }
            if rng.random::<f32>() < cfg.cfg_drop_prob {
                source_keep[bi] = 0.0;
            }
        }
        GraphNoise { t: t.to_vec(), node_masked, code_masked, edge_masked, text_keep, source_keep }
    }

    /// The target graph with the masked tokens replaced by the mask ids.
    pub fn apply(&self, target: &GraphTensors, cfg: &EditorConfig) -> Result<GraphTensors> {
        let dev = target.classes.device();
        let put = |x: &Tensor, m: &[u8], id: u32| -> Result<Tensor> {
            let m = Tensor::from_slice(m, x.shape(), dev)?;
            m.where_cond(&Tensor::full(id, x.shape(), dev)?, x)
        };
        Ok(GraphTensors {
            classes: put(&target.classes, &self.node_masked, cfg.node_mask())?,
            codes: put(&target.codes, &self.code_masked, cfg.code_mask())?,
            edges: put(&target.edges, &self.edge_masked, cfg.edge_mask())?,
            openings: target.openings.clone(),
        })
    }
}

/// x0 logits: classes `[B, N, C+1]`, codes `[B, N, K, V+1]`, edges `[B, N, N, R+1]` (mirrored:
/// `edges[i, j, k] = edges[j, i, rev(k)]`).
#[derive(Debug, Clone)]
pub struct GraphLogits {
    pub classes: Tensor,
    pub codes: Tensor,
    pub edges: Tensor,
}

/// x0 probabilities after guidance, same shapes as `GraphLogits`.
pub type GraphProbs = GraphLogits;

/// Loss weights per variable type (each term is the mean cross-entropy over masked tokens).
#[derive(Debug, Clone, Copy)]
pub struct GraphLossWeights {
    pub node: f64,
    pub code: f64,
    pub edge: f64,
}

impl Default for GraphLossWeights {
    fn default() -> Self {
        GraphLossWeights { node: 1.0, code: 1.0, edge: 1.0 }
    }
}

#[derive(Debug, Clone)]
pub struct GraphLoss {
    pub total: Tensor,
    pub node: f32,
    pub code: f32,
    pub edge: f32,
}

/// Which parts of the target graph the sampler generates.
#[derive(Debug, Clone, Copy)]
pub enum GraphMode<'a> {
    /// Generate every slot and edge.
    Regenerate,
    /// `[B][N]`: slots the op does not touch. Their class and codes, and every edge between two
    /// of them, are fixed to the source graph's from the first step (absorbing-diffusion
    /// inpainting: known tokens simply start unmasked); only the rest is denoised.
    Preserve(&'a [Vec<bool>]),
}

/// Sampling options (defaults from the config: `graph_sample_steps`, text 1.5, source 2.0).
#[derive(Debug, Clone, Copy)]
pub struct GraphSampleOptions {
    pub steps: usize,
    pub text_guidance: f32,
    pub source_guidance: f32,
    /// Unmask to the most probable class instead of sampling it.
    pub greedy: bool,
}

impl GraphSampleOptions {
    pub fn from_config(cfg: &EditorConfig) -> GraphSampleOptions {
        GraphSampleOptions { steps: cfg.graph_sample_steps, text_guidance: cfg.text_guidance, source_guidance: cfg.source_guidance, greedy: false }
    }
}

/// The target-graph denoiser.
#[derive(Debug, Clone)]
pub struct GraphDiffusion {
    cfg: EditorConfig,
    cond: ConditionEncoder,
    class_emb: Embed,
    code_emb: Embed,
    node_in: Lin,
    role: Embed,
    edge_emb: Embed,
    time: TimestepEmbedding,
    trunk: GraphTransformer,
    head_class: Lin,
    head_code1: Lin,
    head_code2: Lin,
    head_edge: Lin,
    /// Doors and windows as context nodes (configs with `opening_nodes`).
    openings: Option<OpeningNodes>,
    schedule: AbsorbingSchedule,
}

/// Sinusoidal slot encoding `[1, 2N, W]`: target slot i and source slot i get the same vector.
pub(crate) fn slot_encoding(n: usize, width: usize, dev: &Device) -> Result<Tensor> {
    let pos: Vec<f32> = (0..2 * n).map(|i| (i % n) as f32).collect();
    super::layers::sinusoidal(&pos, width, dev)?.unsqueeze(0)
}

/// Role ids `[B, 2N]`: 0 for target slots, 1 for source slots (one row per example, so the
/// embedding's gradient is an index-add rather than a reduction over the batch).
pub(crate) fn role_ids(b: usize, n: usize, dev: &Device) -> Result<Tensor> {
    let r: Vec<u32> = (0..b * 2 * n).map(|i| u32::from(i % (2 * n) >= n)).collect();
    Tensor::from_vec(r, (b, 2 * n), dev)
}

/// The `2N × 2N` edge matrix `[[target, empty], [empty, source]]` (u32).
pub(crate) fn block_edges(target: &Tensor, source: &Tensor, empty: u32) -> Result<Tensor> {
    let (b, n, _) = target.dims3()?;
    let fill = Tensor::full(empty, (b, n, n), target.device())?;
    let top = Tensor::cat(&[target, &fill], 2)?;
    let bottom = Tensor::cat(&[&fill, source], 2)?;
    Tensor::cat(&[top, bottom], 1)
}

/// `[1, M, M, 1]` f32: 0 on the diagonal, 1 elsewhere.
pub(crate) fn off_diagonal(m: usize, dev: &Device) -> Result<Tensor> {
    let v: Vec<f32> = (0..m * m).map(|i| if i / m == i % m { 0.0 } else { 1.0 }).collect();
    Tensor::from_vec(v, (1, m, m, 1), dev)
}

/// Replaces ids by `empty` where `keep` (`[B]` f32) is 0: `x·keep + empty·(1 − keep)`.
pub(crate) fn drop_ids(x: &Tensor, keep: &Tensor, empty: u32) -> Result<Tensor> {
    let k = super::layers::batch_broadcast(keep, x.rank())?;
    let xf = x.to_dtype(DType::F32)?;
    let dropped = ((k.ones_like()? - &k)? * empty as f64)?;
    xf.broadcast_mul(&k)?.broadcast_add(&dropped)?.to_dtype(DType::U32)
}

impl GraphDiffusion {
    pub fn new(vb: VarBuilder, cfg: &EditorConfig) -> Result<GraphDiffusion> {
        cfg.validate().map_err(candle_core::Error::Msg)?;
        let (w, e, k) = (cfg.width, cfg.edge_width, cfg.code_len);
        let dims = cfg.trunk_dims(true);
        Ok(GraphDiffusion {
            cfg: cfg.clone(),
            cond: ConditionEncoder::new(cfg, vb.pp("cond"))?,
            class_emb: Embed::new(cfg.num_classes + 2, w, vb.pp("class_emb"))?,
            code_emb: Embed::new(cfg.codebook_size + 2, cfg.code_dim, vb.pp("code_emb"))?,
            node_in: Lin::new(w + k * cfg.code_dim, w, true, vb.pp("node_in"))?,
            role: Embed::new(2, w, vb.pp("role"))?,
            edge_emb: Embed::new(cfg.num_relations + 2, e, vb.pp("edge_emb"))?,
            time: TimestepEmbedding::new(cfg.t_dim, vb.pp("time"))?,
            trunk: GraphTransformer::new(&dims, vb.pp("trunk"))?,
            head_class: Lin::new(w, cfg.num_classes + 1, true, vb.pp("head_class"))?,
            head_code1: Lin::new(w, w, true, vb.pp("head_code1"))?,
            head_code2: Lin::new(w, k * (cfg.codebook_size + 1), true, vb.pp("head_code2"))?,
            head_edge: Lin::new(e, cfg.num_relations + 1, true, vb.pp("head_edge"))?,
            openings: if cfg.opening_nodes > 0 { Some(OpeningNodes::new(w, vb.pp("openings"))?) } else { None },
            schedule: AbsorbingSchedule::new(cfg.graph_steps),
        })
    }

    pub fn config(&self) -> &EditorConfig {
        &self.cfg
    }

    pub fn schedule(&self) -> &AbsorbingSchedule {
        &self.schedule
    }

    /// Encodes the command and op (once per edit; constant over the denoising steps).
    pub fn encode_condition(&self, cond: &Condition) -> Result<EncodedCondition> {
        self.cond.encode(cond)
    }

    /// x0 logits for a noisy target graph at timesteps `t` (one per example, `0..=T`).
    /// `text_keep` / `source_keep`: `[B]` f32 (0 drops that condition, as in CFG training).
    pub fn forward(
        &self,
        noisy: &GraphTensors,
        t: &[usize],
        source: &GraphTensors,
        enc: &EncodedCondition,
        text_keep: &Tensor,
        source_keep: &Tensor,
    ) -> Result<GraphLogits> {
        let cfg = &self.cfg;
        let (b, n) = noisy.classes.dims2()?;
        let dev = noisy.classes.device().clone();
        let k = cfg.code_len;
        let enc = enc.with_keep(text_keep)?;

        let src_codes = drop_ids(&source.codes, source_keep, cfg.code_empty())?;
        let src_edges = drop_ids(&source.edges, source_keep, cfg.edge_empty())?;
        let classes = Tensor::cat(&[&noisy.classes, &source.classes], 1)?;
        let codes = Tensor::cat(&[&noisy.codes, &src_codes], 1)?;
        let code_feat = self.code_emb.forward(&codes)?.reshape((b, 2 * n, k * cfg.code_dim))?;
        let x = self.node_in.forward(&Tensor::cat(&[&self.class_emb.forward(&classes)?, &code_feat], 2)?)?;
        let mut x = x
            .broadcast_add(&slot_encoding(n, cfg.width, &dev)?)?
            .add(&self.role.forward(&role_ids(b, n, &dev)?)?)?;
        if let (Some(ft), Some(fs)) = (&enc.flags_target, &enc.flags_source) {
            x = (x + Tensor::cat(&[ft, fs], 1)?)?;
        }
        let mut edges = block_edges(&noisy.edges, &src_edges, cfg.edge_empty())?;
        let src_mask = source.classes.ne(cfg.node_empty())?.to_dtype(DType::F32)?;
        let mut node_mask = Tensor::cat(&[&Tensor::ones((b, n), DType::F32, &dev)?, &src_mask], 1)?;
        if let (Some(on), Some(o)) = (&self.openings, &source.openings) {
            let w = on.append(&x, &edges, &node_mask, o, cfg.edge_empty())?;
            (x, edges, node_mask) = (w.x, w.edges, w.node_mask);
        }
        let m = x.dim(1)?;
        let e = self.edge_emb.forward(&edges)?.broadcast_mul(&off_diagonal(m, &dev)?)?;
        let tf: Vec<f32> = t.iter().map(|&t| t as f32).collect();
        let mut t_emb = self.time.forward(&tf, &dev)?;
        if let Some(op) = &enc.op_t {
            t_emb = (t_emb + op)?;
        }
        let io = BlockInputs { t_emb: &t_emb, ctx: &enc.ctx, ctx_mask: &enc.ctx_mask, node_mask: &node_mask };
        let (x, e) = self.trunk.forward(&x, &e, &io)?;

        let xt = layer_norm(&x.narrow(1, 0, n)?)?;
        let classes = self.head_class.forward(&xt)?;
        let codes = self
            .head_code2
            .forward(&self.head_code1.forward(&xt)?.gelu_erf()?)?
            .reshape((b, n, k, cfg.codebook_size + 1))?;
        let et = layer_norm(&e.narrow(1, 0, n)?.narrow(2, 0, n)?)?;
        let edges = self.head_edge.forward(&et)?;
        let rev = Tensor::from_vec(reverse_edge_table(cfg.num_relations)[..cfg.num_relations + 1].to_vec(), cfg.num_relations + 1, &dev)?;
        let mirrored = edges.index_select(&rev, 3)?.transpose(1, 2)?;
        let edges = ((edges + mirrored)? * 0.5)?;
        Ok(GraphLogits { classes, codes, edges })
    }

    /// Training loss: cross-entropy of the x0 prediction on the masked tokens.
    pub fn loss(&self, batch: &GraphBatch, noise: &GraphNoise, w: &GraphLossWeights) -> Result<GraphLoss> {
        let dev = batch.target.classes.device();
        let noisy = noise.apply(&batch.target, &self.cfg)?;
        let enc = self.encode_condition(&batch.cond)?;
        let bsz = noise.t.len();
        let tk = Tensor::from_slice(&noise.text_keep, bsz, dev)?;
        let sk = Tensor::from_slice(&noise.source_keep, bsz, dev)?;
        let lg = self.forward(&noisy, &noise.t, &batch.source, &enc, &tk, &sk)?;
        let weight = |m: &[u8], shape: &[usize]| -> Result<Tensor> {
            Tensor::from_slice(m, shape, dev)?.to_dtype(DType::F32)
        };
        let ln = masked_cross_entropy(&lg.classes, &batch.target.classes, &weight(&noise.node_masked, batch.target.classes.dims())?)?;
        let lc = masked_cross_entropy(&lg.codes, &batch.target.codes, &weight(&noise.code_masked, batch.target.codes.dims())?)?;
        let le = masked_cross_entropy(&lg.edges, &batch.target.edges, &weight(&noise.edge_masked, batch.target.edges.dims())?)?;
        let total = (((&ln * w.node)? + (&lc * w.code)?)? + (&le * w.edge)?)?;
        Ok(GraphLoss { node: ln.to_scalar()?, code: lc.to_scalar()?, edge: le.to_scalar()?, total })
    }

    /// Guided x0 probabilities (three-way classifier-free guidance, on log-probabilities ℓ):
    ///
    /// `ℓ = ℓ_u + s_src (ℓ_s − ℓ_u) + s_txt (ℓ_f − ℓ_s)`, then `p = softmax(ℓ)`, where
    /// `ℓ_u` has neither text nor source edges/codes (source classes kept, as the reference),
    /// `ℓ_s` the full source but no text, `ℓ_f` both. `s_txt = s_src = 1` gives `ℓ_f`;
    /// `0, 0` gives `ℓ_u`; `s_txt = 0, s_src = 1` gives `ℓ_s`. Passes with weight 0 are skipped.
    pub fn guided_probs(
        &self,
        noisy: &GraphTensors,
        t: &[usize],
        source: &GraphTensors,
        enc: &EncodedCondition,
        text_scale: f32,
        source_scale: f32,
    ) -> Result<GraphProbs> {
        let (ts, ss) = (text_scale as f64, source_scale as f64);
        // ℓ = (1 − s_src) ℓ_u + (s_src − s_txt) ℓ_s + s_txt ℓ_f
        let passes: Vec<(f64, f32, f32)> =
            [(1.0 - ss, 0.0, 0.0), (ss - ts, 0.0, 1.0), (ts, 1.0, 1.0)].into_iter().filter(|p| p.0 != 0.0).collect();
        let b = noisy.batch();
        let dev = noisy.classes.device();
        // The passes in one batch, or (two workers) the first on a thread of its own.
        let run = |group: &[(f64, f32, f32)]| -> Result<GraphLogits> {
            let p = group.len();
            let tk: Vec<f32> = group.iter().flat_map(|q| std::iter::repeat_n(q.1, b)).collect();
            let sk: Vec<f32> = group.iter().flat_map(|q| std::iter::repeat_n(q.2, b)).collect();
            let tt: Vec<usize> = (0..p).flat_map(|_| t.iter().copied()).collect();
            self.forward(&noisy.repeat(p)?, &tt, &source.repeat(p)?, &enc.repeat(p)?, &Tensor::from_vec(tk, p * b, dev)?, &Tensor::from_vec(sk, p * b, dev)?)
        };
        let groups: Vec<(&[(f64, f32, f32)], GraphLogits)> = if super::parallel::workers() > 1 && passes.len() > 1 {
            let (first, rest) = passes.split_at(1);
            let (a, r) = super::parallel::join(|| run(first), || run(rest));
            vec![(first, a?), (rest, r?)]
        } else {
            vec![(&passes[..], run(&passes)?)]
        };
        let combine = |pick: fn(&GraphLogits) -> &Tensor| -> Result<Tensor> {
            let mut acc: Option<Tensor> = None;
            for (group, lg) in &groups {
                let x = pick(lg);
                let last = x.rank() - 1;
                for (i, q) in group.iter().enumerate() {
                    let lp = (log_softmax(&x.narrow(0, i * b, b)?, last)? * q.0)?;
                    acc = Some(match acc {
                        Some(a) => (a + lp)?,
                        None => lp,
                    });
                }
            }
            let acc = acc.expect("guidance weights sum to 1, so one pass is non-zero");
            let last = acc.rank() - 1;
            softmax(&acc, last)
        };
        Ok(GraphProbs { classes: combine(|l| &l.classes)?, codes: combine(|l| &l.codes)?, edges: combine(|l| &l.edges)? })
    }

    /// Samples target graphs for a batch of edits, from all-masked through `opts.steps` reverse
    /// steps (x0-parameterised absorbing posterior), calling `report` after every step.
    pub fn sample(
        &self,
        source: &GraphTensors,
        cond: &Condition,
        mode: GraphMode,
        opts: &GraphSampleOptions,
        rng: &mut dyn rand::RngCore,
        report: &mut dyn FnMut(StepReport) -> Result<()>,
    ) -> Result<Vec<SlotGraph>> {
        let cfg = &self.cfg;
        let (b, n) = source.classes.dims2()?;
        let dev = source.classes.device().clone();
        let enc = self.encode_condition(cond)?;
        let mut state: Vec<SlotGraph> = (0..b).map(|_| SlotGraph::masked(cfg, n)).collect();
        if let GraphMode::Preserve(keep) = mode {
            if keep.len() != b || keep.iter().any(|r| r.len() != n) {
                candle_core::bail!("preserve mask must be [{b}][{n}]");
            }
            let sc = source.classes.flatten_all()?.to_vec1::<u32>()?;
            let so = source.codes.flatten_all()?.to_vec1::<u32>()?;
            let se = source.edges.flatten_all()?.to_vec1::<u32>()?;
            let k = cfg.code_len;
            for (bi, g) in state.iter_mut().enumerate() {
                for i in (0..n).filter(|&i| keep[bi][i]) {
                    g.classes[i] = sc[bi * n + i];
                    g.codes[i * k..(i + 1) * k].copy_from_slice(&so[(bi * n + i) * k..(bi * n + i + 1) * k]);
                    for j in (0..n).filter(|&j| j != i && keep[bi][j]) {
                        g.edges[i * n + j] = se[(bi * n + i) * n + j];
                    }
                }
            }
        }
        let times = self.schedule.sampling_timesteps(opts.steps);
        let total = times.len() - 1;
        let (kc, kk, ke) = (cfg.num_classes + 1, cfg.codebook_size + 1, cfg.num_relations + 1);
        let k = cfg.code_len;
        let rev = reverse_edge_table(cfg.num_relations);
        for (step, w) in times.windows(2).enumerate() {
            let (t, s) = (w[0], w[1]);
            let noisy = GraphTensors::from_slots(&state, &dev)?;
            let probs = self.guided_probs(&noisy, &vec![t; b], source, &enc, opts.text_guidance, opts.source_guidance)?;
            let pc = probs.classes.flatten_all()?.to_vec1::<f32>()?;
            let po = probs.codes.flatten_all()?.to_vec1::<f32>()?;
            let pe = probs.edges.flatten_all()?.to_vec1::<f32>()?;
            for (bi, g) in state.iter_mut().enumerate() {
                for i in 0..n {
                    let o = (bi * n + i) * kc;
                    g.classes[i] = self.schedule.step_token(rng, g.classes[i], &pc[o..o + kc], t, s, opts.greedy);
                    for c in 0..k {
                        let o = ((bi * n + i) * k + c) * kk;
                        let idx = i * k + c;
                        g.codes[idx] = self.schedule.step_token(rng, g.codes[idx], &po[o..o + kk], t, s, opts.greedy);
                    }
                    for j in i + 1..n {
                        let o = ((bi * n + i) * n + j) * ke;
                        let v = self.schedule.step_token(rng, g.edges[i * n + j], &pe[o..o + ke], t, s, opts.greedy);
                        g.edges[i * n + j] = v;
                        g.edges[j * n + i] = rev[v as usize];
                    }
                }
            }
            let classes = state
                .iter()
                .map(|g| g.classes.iter().map(|&c| if c == cfg.node_mask() { None } else { Some(c) }).collect())
                .collect();
            let noise = s as f32 / cfg.graph_steps.max(1) as f32;
            report(StepReport { step: step + 1, total, noise, guided: false, state: StepState::Graph { classes } })?;
        }
        for g in &mut state {
            g.clear_empty_nodes(cfg);
        }
        Ok(state)
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
pub(crate) mod tests {
    use super::*;
    use crate::model::condition::OpTensors;
    use crate::model::layers::parameter_count;
    use crate::scene::RoomType;
    use candle_nn::{Optimizer, VarMap};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    pub(crate) fn tiny_cfg() -> EditorConfig {
        let mut c = EditorConfig::tiny(RoomType::Bedroom);
        c.max_nodes = 4;
        c.graph_steps = 10;
        c.graph_sample_steps = 10;
        c
    }

    /// A random but valid slot graph with `objects` filled slots out of `n`.
    pub(crate) fn random_graph(rng: &mut ChaCha8Rng, cfg: &EditorConfig, n: usize, objects: usize) -> SlotGraph {
        let mut g = SlotGraph::empty(cfg, n);
        for i in 0..objects {
            let codes: Vec<u32> = (0..cfg.code_len).map(|_| rng.random_range(0..cfg.codebook_size as u32)).collect();
            g.set_node(i, rng.random_range(0..cfg.num_classes as u32), &codes);
        }
        for i in 0..objects {
            for j in i + 1..objects {
                let r = rng.random_range(0..=cfg.num_relations);
                g.set_edge(i, j, r as u32, cfg);
            }
        }
        g
    }

    pub(crate) fn toy_condition(cfg: &EditorConfig, b: usize, n: usize, dev: &Device) -> Condition {
        let l = 6;
        let ids: Vec<u32> = (0..b * l).map(|i| 1000 + (i as u32 * 37) % 500).collect();
        let mut mask = vec![1f32; b * l];
        if b > 1 {
            mask[l - 2] = 0.0;
            mask[l - 1] = 0.0;
        }
        let op = cfg.op_conditioning.then(|| {
            let mut v = vec![0f32; b * cfg.op_dim()];
            for bi in 0..b {
                v[bi * cfg.op_dim() + bi % 6] = 1.0;
                v[bi * cfg.op_dim() + 10] = 0.5;
            }
            let mut f = vec![0f32; b * n * 2];
            for bi in 0..b {
                f[(bi * n) * 2] = 1.0;
                f[(bi * n + 1) * 2 + 1] = 1.0;
            }
            OpTensors {
                vector: Tensor::from_vec(v, (b, cfg.op_dim()), dev).unwrap(),
                flags: Tensor::from_vec(f, (b, n, 2), dev).unwrap(),
                desc: None,
            }
        });
        Condition {
            tokens: Tensor::from_vec(ids, (b, l), dev).unwrap(),
            token_mask: Tensor::from_vec(mask, (b, l), dev).unwrap(),
            op,
        }
    }

    pub(crate) fn toy_batch(cfg: &EditorConfig, b: usize, seed: u64, dev: &Device) -> GraphBatch {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = cfg.max_nodes;
        let src: Vec<SlotGraph> = (0..b).map(|_| random_graph(&mut rng, cfg, n, n - 1)).collect();
        let tgt: Vec<SlotGraph> = src
            .iter()
            .map(|s| {
                let mut t = s.clone();
                t.set_node(0, (s.classes[0] + 1) % cfg.num_classes as u32, &[1, 2, 3, 4]);
                t
            })
            .collect();
        GraphBatch {
            target: GraphTensors::from_slots(&tgt, dev).unwrap(),
            source: GraphTensors::from_slots(&src, dev).unwrap().with_openings(&toy_openings(&mut rng, b), 2.min(cfg.opening_nodes)).unwrap(),
            cond: toy_condition(cfg, b, n, dev),
        }
    }

    /// A door and a window per example (random boxes), and for the first example only a door.
    pub(crate) fn toy_openings(rng: &mut ChaCha8Rng, b: usize) -> Vec<Vec<[f32; OPENING_DIM]>> {
        (0..b)
            .map(|k| {
                (0..if k == 0 { 1 } else { 2 })
                    .map(|j| {
                        let mut row = [0.0; OPENING_DIM];
                        for v in row.iter_mut().take(OPENING_DIM - 2) {
                            *v = rng.random_range(-0.9..0.9);
                        }
                        row[OPENING_DIM - 2 + j] = 1.0;
                        row
                    })
                    .collect()
            })
            .collect()
    }

    fn ones(b: usize, dev: &Device) -> Tensor {
        Tensor::ones(b, DType::F32, dev).unwrap()
    }

    #[test]
    fn reverse_table_matches_relation_reverse() {
        let t = reverse_edge_table(10);
        for r in Relation::ALL {
            assert_eq!(t[r.index()] as usize, r.reverse().index());
        }
        assert_eq!((t[10], t[11]), (10, 11));
        let cfg = tiny_cfg();
        let mut g = SlotGraph::empty(&cfg, 3);
        g.set_relation(0, 2, Some(Relation::LeftOf), &cfg);
        assert_eq!(g.relation(2, 0), Some(Relation::RightOf));
        assert!(g.is_consistent(&cfg));
        g.edges[1] = 3;
        assert!(!g.is_consistent(&cfg));
    }

    #[test]
    fn forward_shapes_symmetry_and_padding() {
        let dev = Device::Cpu;
        let cfg = tiny_cfg();
        let vm = VarMap::new();
        let m = GraphDiffusion::new(VarBuilder::from_varmap(&vm, DType::F32, &dev), &cfg).unwrap();
        let batch = toy_batch(&cfg, 2, 3, &dev);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let noise = GraphNoise::draw_at(&mut rng, &cfg, 4, &[5, 7]);
        let noisy = noise.apply(&batch.target, &cfg).unwrap();
        let enc = m.encode_condition(&batch.cond).unwrap();
        let lg = m.forward(&noisy, &[5, 7], &batch.source, &enc, &ones(2, &dev), &ones(2, &dev)).unwrap();
        assert_eq!(lg.classes.dims(), &[2, 4, 22]);
        assert_eq!(lg.codes.dims(), &[2, 4, 4, 65]);
        assert_eq!(lg.edges.dims(), &[2, 4, 4, 11]);
        // Mirrored edge logits.
        let e = lg.edges.to_dtype(DType::F32).unwrap();
        let rev = reverse_edge_table(10);
        let v = e.flatten_all().unwrap().to_vec1::<f32>().unwrap();
        let at = |b: usize, i: usize, j: usize, k: usize| v[((b * 4 + i) * 4 + j) * 11 + k];
        for k in 0..11 {
            assert!((at(1, 0, 2, k) - at(1, 2, 0, rev[k] as usize)).abs() < 1e-6);
        }

        // Source slot 3 is empty (padding): changing its codes and edges changes nothing real.
        let mut src_slots: Vec<SlotGraph> = Vec::new();
        let classes = batch.source.classes.to_vec2::<u32>().unwrap();
        let codes = batch.source.codes.flatten_all().unwrap().to_vec1::<u32>().unwrap();
        let edges = batch.source.edges.flatten_all().unwrap().to_vec1::<u32>().unwrap();
        for bi in 0..2 {
            let mut g = SlotGraph {
                n: 4,
                k: 4,
                classes: classes[bi].clone(),
                codes: codes[bi * 16..(bi + 1) * 16].to_vec(),
                edges: edges[bi * 16..(bi + 1) * 16].to_vec(),
            };
            assert_eq!(g.classes[3], cfg.node_empty());
            g.codes[12..16].copy_from_slice(&[7, 8, 9, 10]);
            g.set_edge(3, 0, 2, &cfg);
            src_slots.push(g);
        }
        let src2 = GraphTensors { openings: batch.source.openings.clone(), ..GraphTensors::from_slots(&src_slots, &dev).unwrap() };
        let lg2 = m.forward(&noisy, &[5, 7], &src2, &enc, &ones(2, &dev), &ones(2, &dev)).unwrap();
        assert_eq!(lg.classes.to_vec3::<f32>().unwrap(), lg2.classes.to_vec3::<f32>().unwrap());
        assert_eq!(
            lg.edges.flatten_all().unwrap().to_vec1::<f32>().unwrap(),
            lg2.edges.flatten_all().unwrap().to_vec1::<f32>().unwrap()
        );
        // And padded command tokens (row 0's last two) do not matter either.
        let mut cond2 = batch.cond.clone();
        let mut ids = cond2.tokens.to_vec2::<u32>().unwrap();
        ids[0][4] = 7;
        ids[0][5] = 9;
        cond2.tokens = Tensor::new(ids, &dev).unwrap();
        let enc2 = m.encode_condition(&cond2).unwrap();
        let lg3 = m.forward(&noisy, &[5, 7], &batch.source, &enc2, &ones(2, &dev), &ones(2, &dev)).unwrap();
        assert_eq!(lg.classes.to_vec3::<f32>().unwrap(), lg3.classes.to_vec3::<f32>().unwrap());
        // Real inputs do matter.
        let lg4 = m.forward(&noisy, &[6, 7], &batch.source, &enc, &ones(2, &dev), &ones(2, &dev)).unwrap();
        assert_ne!(lg.classes.to_vec3::<f32>().unwrap(), lg4.classes.to_vec3::<f32>().unwrap());
    }

    pub(crate) fn assert_all_params_have_gradients(vm: &VarMap, loss: &Tensor) {
        let grads = loss.backward().unwrap();
        let data = vm.data().lock().unwrap();
        let mut missing = Vec::new();
        for (name, var) in data.iter() {
            match grads.get(var.as_tensor()) {
                Some(g) => {
                    let s = g.abs().unwrap().sum_all().unwrap().to_scalar::<f32>().unwrap();
                    if s.is_nan() || s <= 0.0 {
                        missing.push(format!("{name} (zero)"));
                    }
                }
                None => missing.push(format!("{name} (none)")),
            }
        }
        missing.sort();
        assert!(missing.is_empty(), "parameters without gradient: {missing:?}");
    }

    #[test]
    fn every_parameter_gets_a_gradient() {
        let dev = Device::Cpu;
        for cfg in [tiny_cfg(), tiny_cfg().without_op_conditioning()] {
            let vm = VarMap::new();
            let m = GraphDiffusion::new(VarBuilder::from_varmap(&vm, DType::F32, &dev), &cfg).unwrap();
            let batch = toy_batch(&cfg, 3, 11, &dev);
            let mut rng = ChaCha8Rng::seed_from_u64(2);
            let mut noise = GraphNoise::draw_at(&mut rng, &cfg, 4, &[9, 8, 10]);
            noise.text_keep = vec![1.0; 3];
            let loss = m.loss(&batch, &noise, &GraphLossWeights::default()).unwrap();
            assert!(loss.node > 0.0 && loss.code > 0.0 && loss.edge > 0.0);
            assert_all_params_have_gradients(&vm, &loss.total);
            assert!(parameter_count(&vm) > 0);
        }
    }

    #[test]
    fn loss_falls_on_a_fixed_toy_batch() {
        let dev = Device::Cpu;
        let cfg = tiny_cfg();
        let vm = VarMap::new();
        let m = GraphDiffusion::new(VarBuilder::from_varmap(&vm, DType::F32, &dev), &cfg).unwrap();
        let batch = toy_batch(&cfg, 4, 21, &dev);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let noise = GraphNoise::draw_at(&mut rng, &cfg, 4, &[6, 8, 10, 7]);
        let mut opt = candle_nn::AdamW::new(
            vm.all_vars(),
            candle_nn::ParamsAdamW { lr: 3e-3, weight_decay: 0.0, ..Default::default() },
        )
        .unwrap();
        let mut losses = Vec::new();
        for _ in 0..30 {
            let l = m.loss(&batch, &noise, &GraphLossWeights::default()).unwrap();
            losses.push(l.total.to_scalar::<f32>().unwrap());
            opt.backward_step(&l.total).unwrap();
        }
        let first = losses[0];
        let last = *losses.last().unwrap();
        assert!(last < 0.5 * first, "loss did not fall: {losses:?}");
    }

    #[test]
    fn guidance_scales_reduce_to_single_passes() {
        let dev = Device::Cpu;
        let cfg = tiny_cfg();
        let vm = VarMap::new();
        let m = GraphDiffusion::new(VarBuilder::from_varmap(&vm, DType::F32, &dev), &cfg).unwrap();
        let batch = toy_batch(&cfg, 2, 4, &dev);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let noisy = GraphNoise::draw_at(&mut rng, &cfg, 4, &[6, 6]).apply(&batch.target, &cfg).unwrap();
        let enc = m.encode_condition(&batch.cond).unwrap();
        let single = |tk: f32, sk: f32| {
            let lg = m
                .forward(&noisy, &[6, 6], &batch.source, &enc, &Tensor::new(&[tk, tk], &dev).unwrap(), &Tensor::new(&[sk, sk], &dev).unwrap())
                .unwrap();
            softmax(&lg.classes, 2).unwrap().flatten_all().unwrap().to_vec1::<f32>().unwrap()
        };
        let guided = |ts: f32, ss: f32| {
            m.guided_probs(&noisy, &[6, 6], &batch.source, &enc, ts, ss).unwrap().classes.flatten_all().unwrap().to_vec1::<f32>().unwrap()
        };
        let close = |a: &[f32], b: &[f32]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5);
        assert!(close(&guided(1.0, 1.0), &single(1.0, 1.0)), "conditional");
        assert!(close(&guided(0.0, 0.0), &single(0.0, 0.0)), "unconditional");
        assert!(close(&guided(0.0, 1.0), &single(0.0, 1.0)), "source only");
        assert!(!close(&single(1.0, 1.0), &single(0.0, 0.0)), "the condition matters");
        // Two workers (the first pass on a thread of its own) give the same probabilities.
        crate::model::parallel::set_workers(2);
        let (two, two_src) = (guided(1.5, 2.0), guided(0.0, 1.0));
        crate::model::parallel::set_workers(1);
        assert!(close(&two, &guided(1.5, 2.0)) && close(&two_src, &single(0.0, 1.0)), "two workers");
        let g = guided(1.5, 2.0);
        let sums: Vec<f32> = g.chunks(22).map(|c| c.iter().sum()).collect();
        assert!(sums.iter().all(|s| (s - 1.0).abs() < 1e-5));
    }

    #[test]
    fn sampling_unmasks_everything_and_reports_each_step() {
        let dev = Device::Cpu;
        let cfg = tiny_cfg();
        let vm = VarMap::new();
        let m = GraphDiffusion::new(VarBuilder::from_varmap(&vm, DType::F32, &dev), &cfg).unwrap();
        let batch = toy_batch(&cfg, 2, 4, &dev);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut reports = Vec::new();
        let opts = GraphSampleOptions { steps: 5, ..GraphSampleOptions::from_config(&cfg) };
        let out = m.sample(&batch.source, &batch.cond, GraphMode::Regenerate, &opts, &mut rng, &mut |r| {
            reports.push(r);
            Ok(())
        })
        .unwrap();
        assert_eq!(reports.len(), 5);
        assert_eq!((reports[0].step, reports[0].total), (1, 5));
        let StepState::Graph { classes } = &reports[4].state else { panic!("graph report") };
        assert!(classes.iter().flatten().all(|c| c.is_some()), "all unmasked at the end");
        for g in &out {
            assert!(g.classes.iter().all(|&c| c <= cfg.node_empty()));
            assert!(g.codes.iter().all(|&c| c <= cfg.code_empty()));
            assert!(g.is_consistent(&cfg));
        }

        // Preserve mode: untouched slots and the edges among them come out as in the source.
        let keep = vec![vec![false, true, true, true], vec![true, true, false, true]];
        let src = [0, 1].map(|bi| {
            let c = batch.source.classes.to_vec2::<u32>().unwrap()[bi].clone();
            let o = batch.source.codes.flatten_all().unwrap().to_vec1::<u32>().unwrap()[bi * 16..(bi + 1) * 16].to_vec();
            let e = batch.source.edges.flatten_all().unwrap().to_vec1::<u32>().unwrap()[bi * 16..(bi + 1) * 16].to_vec();
            SlotGraph { n: 4, k: 4, classes: c, codes: o, edges: e }
        });
        let mut reports = Vec::new();
        let out = m.sample(&batch.source, &batch.cond, GraphMode::Preserve(&keep), &opts, &mut rng, &mut |r| {
            reports.push(r);
            Ok(())
        })
        .unwrap();
        let StepState::Graph { classes } = &reports[0].state else { panic!("graph report") };
        for bi in 0..2 {
            for i in 0..4 {
                if keep[bi][i] {
                    assert_eq!(classes[bi][i], Some(src[bi].classes[i]), "known from the first step");
                    assert_eq!(out[bi].classes[i], src[bi].classes[i]);
                    if src[bi].classes[i] != cfg.node_empty() {
                        assert_eq!(out[bi].codes[i * 4..i * 4 + 4], src[bi].codes[i * 4..i * 4 + 4]);
                    }
                    for j in 0..4 {
                        if keep[bi][j] && src[bi].classes[i] != cfg.node_empty() && src[bi].classes[j] != cfg.node_empty() {
                            assert_eq!(out[bi].edge(i, j), src[bi].edge(i, j));
                        }
                    }
                }
            }
            assert!(out[bi].is_consistent(&cfg));
        }
    }
}
