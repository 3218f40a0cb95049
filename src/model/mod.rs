//! The scene editor's models (docs/ARCHITECTURE.md, "The edit pipeline"; TRAINING.md,
//! "The models"), in candle on the CPU:
//!
//! * [`graph_diffusion::GraphDiffusion`]: target graph diffusion (absorbing discrete diffusion over
//!   classes, object-feature codes and edges, x0-parameterised, three-way CFG);
//! * [`layout_diffusion::LayoutDiffusion`]: target layout diffusion (DDPM/DDIM over normalised
//!   8-d boxes, ε-prediction, CFG, preserve/regenerate modes);
//! * [`vqvae::VqVae`]: 384-d object feature ↔ 4 codes of a 64-entry codebook;
//! * [`command_encoder`]: the bundled MiniLM WordPiece tokenizer and the trained command encoder;
//! * [`graph_transformer`], [`layers`]: the shared blocks, all composite ops (no fused candle-nn
//!   ops without backward);
//! * [`functional`]: the tensor functions by composite ops (fast `exp`, GELU, LayerNorm, softmaxes),
//!   below both [`layers`] and [`fused`];
//! * [`fused`]: fused CPU kernels with hand-written backward for the hot paths (tested against
//!   the composite versions);
//! * [`boxes`]: the 8-d object box and its normaliser (shared by the layout model and the
//!   opening nodes);
//! * [`schedule`]: DDPM / DDIM samplers and the absorbing schedule;
//! * [`checkpoint`]: safetensors + JSON save/load; [`config`]: the sizes.
//! * [`features`]: the precomputed all-MiniLM-L6-v2 features of every known description
//!   (embedded from `assets/features/`, written by `editroom features`); [`minilm`]: the optional
//!   run-time MiniLM encoder (S-IOU in evaluation, `editroom features`).
//!
//! Both diffusion models take the source scene as context nodes (`2N` nodes, `2N × 2N` edges,
//! cross-block edges empty) with target slot `i` aligned to source slot `i`.

pub mod bench;
pub mod boxes;
pub mod bundle;
pub mod checkpoint;
pub mod command_encoder;
pub mod condition;
pub mod config;
pub mod editor;
pub mod encode;
pub mod features;
pub mod functional;
pub mod fused;
pub mod graph_diffusion;
pub mod graph_transformer;
pub mod group;
pub mod guidance;
pub mod layers;
pub mod layout_diffusion;
pub mod object_codes;
pub mod openings;
pub mod parallel;
pub mod placement;
pub mod minilm;
pub mod schedule;
pub mod vqvae;

pub use command_encoder::{CommandEncoder, CommandTokenizer, TokenBatch};
pub use condition::{Condition, EncodedCondition, OpTensors};
pub use config::{EditorConfig, VqVaeConfig};
pub use graph_diffusion::{GraphBatch, GraphDiffusion, GraphMode, GraphNoise, GraphSampleOptions, GraphTensors, SlotGraph};
pub use layout_diffusion::{BoxNormalizer, LayoutBatch, LayoutDiffusion, LayoutMeta, LayoutMode, LayoutNoise, LayoutSampleOptions, LayoutSamplerKind};
pub use vqvae::VqVae;

/// Keeps freed tensor memory in the process instead of returning it to the OS after every op
/// (glibc `malloc` serves large blocks by `mmap` and unmaps them on free, so every large tensor
/// costs page faults): raises the mmap and trim thresholds. Call once at startup of a training
/// run or of the app; it speeds up candle on the CPU markedly. A no-op off Linux/glibc.
pub fn tune_allocator() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets allocator parameters; it is safe to call at any time.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 1 << 30);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 1 << 30);
        libc::mallopt(libc::M_TOP_PAD, 64 << 20);
    }
}

/// Progress of one denoising step, for a live view.
#[derive(Debug, Clone, PartialEq)]
pub struct StepReport {
    /// 1-based step index and the number of steps.
    pub step: usize,
    pub total: usize,
    /// The noise level of the step: the share of the schedule still masked (graph), or
    /// √(1 − ᾱ_t) (layout); 1 is pure noise, 0 clean.
    pub noise: f32,
    /// A layout step whose clean estimate the constraint guidance corrected.
    pub guided: bool,
    pub state: StepState,
}

#[derive(Debug, Clone, PartialEq)]
pub enum StepState {
    /// Graph diffusion: per batch element and slot, the current class (`None` = still masked;
    /// `Some(num_classes)` = empty slot; else the room type's category index).
    Graph { classes: Vec<Vec<Option<u32>>> },
    /// Layout diffusion: per batch element and slot, the current normalised box and the current
    /// clean estimate x̂_0 (preserved slots show their source box; padded slots are zero).
    Layout { boxes: Vec<Vec<[f32; 8]>>, predicted: Vec<Vec<[f32; 8]>> },
}

#[cfg(test)]
mod tests {
    use super::graph_diffusion::tests::{random_graph, toy_condition};
    use super::layers::parameter_count;
    use super::*;
    use candle_core::{DType, Device, Tensor};
    use candle_nn::{Optimizer, VarBuilder, VarMap};
    use rand::SeedableRng;
    use std::time::Instant;

    /// (min, median) milliseconds of `reps` runs after one warm-up (the minimum is the figure to
    /// trust on a shared machine).
    fn best_ms(reps: usize, mut f: impl FnMut()) -> (f64, f64) {
        f();
        let mut v: Vec<f64> = (0..reps)
            .map(|_| {
                let t0 = Instant::now();
                f();
                t0.elapsed().as_secs_f64() * 1000.0
            })
            .collect();
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        (v[0], v[v.len() / 2])
    }

    /// CPU time of the calling thread in ms (unaffected by other processes waiting for the CPU).
    fn thread_cpu_ms() -> f64 {
        let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: clock_gettime writes into the provided timespec.
        unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
        ts.tv_sec as f64 * 1000.0 + ts.tv_nsec as f64 / 1e6
    }

    /// Parameter counts and forward time per denoising step at bedroom size (12 source + 12
    /// target slots). Run in release: `cargo test --release --lib model::tests::measure --
    /// --ignored --nocapture` (set RAYON_NUM_THREADS to compare thread counts).
    #[test]
    #[ignore]
    fn measure_parameters_and_step_time() {
        tune_allocator();
        let dev = Device::Cpu;
        let room = crate::scene::RoomType::Bedroom;
        for (label, cfg) in [("shipped", EditorConfig::shipped(room)), ("reference", EditorConfig::reference(room))] {
            let (gv, lv) = (VarMap::new(), VarMap::new());
            let g = GraphDiffusion::new(VarBuilder::from_varmap(&gv, DType::F32, &dev), &cfg).unwrap();
            let l = LayoutDiffusion::new(VarBuilder::from_varmap(&lv, DType::F32, &dev), &cfg).unwrap();
            let tv = VarMap::new();
            let _t = condition::ConditionEncoder::new(&cfg, VarBuilder::from_varmap(&tv, DType::F32, &dev)).unwrap();
            let text = parameter_count(&tv);
            println!(
                "{label}: graph {} params ({} without the command encoder), layout {} ({}), command encoder {}",
                parameter_count(&gv),
                parameter_count(&gv) - text,
                parameter_count(&lv),
                parameter_count(&lv) - text,
                text
            );
            let n = cfg.max_nodes;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
            for b in [1usize, 2, 3] {
                let src: Vec<SlotGraph> = (0..b).map(|_| random_graph(&mut rng, &cfg, n, 9)).collect();
                let st = GraphTensors::from_slots(&src, &dev).unwrap();
                let cond = toy_condition(&cfg, b, n, &dev);
                let enc = g.encode_condition(&cond).unwrap();
                let one = Tensor::ones(b, DType::F32, &dev).unwrap();
                let t = vec![50; b];
                let boxes = Tensor::randn(0f32, 1.0, (b, n, 8), &dev).unwrap();
                let reps = if label == "shipped" { 30 } else { 5 };
                let (gmin, gmed) = best_ms(reps, || {
                    g.forward(&st, &t, &st, &enc, &one, &one).unwrap();
                });
                let (lmin, lmed) = best_ms(reps, || {
                    l.forward(&boxes, &t, &st, &st, &boxes, &boxes, &enc, &one, &one).unwrap();
                });
                let c0 = thread_cpu_ms();
                for _ in 0..reps {
                    g.forward(&st, &t, &st, &enc, &one, &one).unwrap();
                }
                let gcpu = (thread_cpu_ms() - c0) / reps as f64;
                println!("{label} bedroom batch {b}: graph forward thread CPU time {gcpu:.2} ms");
                println!(
                    "{label} bedroom batch {b}: graph forward {gmin:.2} ms (median {gmed:.2}), layout forward {lmin:.2} ms (median {lmed:.2})"
                );
            }
            if label != "shipped" {
                continue;
            }
            // Whole edits: graph sampling (3-way CFG, batch 3) then layout sampling (CFG, batch 2),
            // with the reference's step counts and with the shipped defaults.
            let src = vec![random_graph(&mut rng, &cfg, n, 9)];
            let st = GraphTensors::from_slots(&src, &dev).unwrap();
            let cond = toy_condition(&cfg, 1, n, &dev);
            let boxes = Tensor::randn(0f32, 0.5, (1, n, 8), &dev).unwrap();
            let preserve = vec![(0..n).map(|i| i != 0).collect::<Vec<_>>()];
            for (name, gsteps, lopts) in [
                ("reference steps: graph 100, layout DDPM-100", 100, LayoutSampleOptions { sampler: LayoutSamplerKind::Ddpm, steps: 100, guidance: 1.2 }),
                ("shipped defaults: graph 25, layout DDIM-25", cfg.graph_sample_steps, LayoutSampleOptions::from_config(&cfg)),
            ] {
                let gopts = GraphSampleOptions { steps: gsteps, ..GraphSampleOptions::from_config(&cfg) };
                let t0 = Instant::now();
                let out = g.sample(&st, &cond, GraphMode::Preserve(&preserve), &gopts, &mut rng, &mut |_| Ok(())).unwrap();
                let gs = t0.elapsed().as_secs_f64();
                let tt = GraphTensors::from_slots(&out, &dev).unwrap();
                let t0 = Instant::now();
                l.sample(&tt, &st, &boxes, &boxes, &cond, LayoutMode::Preserve(&preserve), &lopts, &mut rng, &mut |_| Ok(())).unwrap();
                let ls = t0.elapsed().as_secs_f64();
                println!("shipped bedroom edit, {name}: graph {gs:.3} s + layout {ls:.3} s = {:.3} s", gs + ls);
            }

            // Training steps (loss + backward + AdamW), batch from TRAIN_BATCH (default 64).
            let bsz: usize = std::env::var("TRAIN_BATCH").ok().and_then(|v| v.parse().ok()).unwrap_or(64);
            let srcs: Vec<SlotGraph> = (0..bsz).map(|_| random_graph(&mut rng, &cfg, n, 9)).collect();
            let st = GraphTensors::from_slots(&srcs, &dev).unwrap();
            let cond = toy_condition(&cfg, bsz, n, &dev);
            let gb = GraphBatch { target: st.clone(), source: st.clone(), cond: cond.clone() };
            let mut opt = candle_nn::AdamW::new(gv.all_vars(), candle_nn::ParamsAdamW::default()).unwrap();
            let w = graph_diffusion::GraphLossWeights::default();
            let mut times = Vec::new();
            for _ in 0..3 {
                let noise = GraphNoise::draw(&mut rng, &cfg, bsz, n);
                let t0 = Instant::now();
                let loss = g.loss(&gb, &noise, &w).unwrap();
                let t1 = Instant::now();
                let grads = loss.total.backward().unwrap();
                let t2 = Instant::now();
                opt.step(&grads).unwrap();
                times.push((t1 - t0, t2 - t1, t2.elapsed()));
            }
            println!("shipped graph training step, batch {bsz} (forward, backward, AdamW): {:?}", times);
            let boxes = Tensor::randn(0f32, 0.5, (bsz, n, 8), &dev).unwrap();
            let weights = Tensor::ones((bsz, n), candle_core::DType::F32, &dev).unwrap();
            let lb = LayoutBatch { target: st.clone(), target_boxes: boxes.clone(), source: st, source_boxes: boxes.clone(), anchors: boxes, weights, cond };
            let mut opt = candle_nn::AdamW::new(lv.all_vars(), candle_nn::ParamsAdamW::default()).unwrap();
            let mut times = Vec::new();
            for _ in 0..3 {
                let noise = LayoutNoise::draw(&mut rng, &cfg, bsz, n);
                let t0 = Instant::now();
                let loss = l.loss(&lb, &noise).unwrap();
                let t1 = Instant::now();
                let grads = loss.total.backward().unwrap();
                let t2 = Instant::now();
                opt.step(&grads).unwrap();
                times.push((t1 - t0, t2 - t1, t2.elapsed()));
            }
            println!("shipped layout training step, batch {bsz} (forward, backward, AdamW): {:?}", times);
        }
    }
}
