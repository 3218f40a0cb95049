//! Building blocks made only of differentiable candle ops (TRAINING.md, "The models", the gradient trap:
//! candle-nn's fused `layer_norm` / `softmax_last_dim` have no backward, so nothing here uses
//! them).

use candle_core::{DType, Device, Module, Result, Tensor};
use candle_nn::VarBuilder;

pub use super::functional::{exp, gelu, layer_norm, log_softmax, masked_cross_entropy, masked_softmax, softmax};

/// A linear layer that flattens every leading dimension into one matrix multiply (candle-nn's
/// `Linear` falls back to a broadcast batched matmul on rank-4 inputs). Var names `weight`
/// (`[out, in]`) and `bias` (`[out]`), as candle-nn.
#[derive(Debug, Clone)]
pub struct Lin {
    weight: Tensor,
    bias: Option<Tensor>,
}

impl Lin {
    pub fn new(in_dim: usize, out_dim: usize, bias: bool, vb: VarBuilder) -> Result<Lin> {
        let l = if bias { candle_nn::linear(in_dim, out_dim, vb)? } else { candle_nn::linear_no_bias(in_dim, out_dim, vb)? };
        Ok(Lin { weight: l.weight().clone(), bias: l.bias().cloned() })
    }

    pub fn out_dim(&self) -> usize {
        self.weight.dim(0).unwrap_or(0)
    }
}

impl Module for Lin {
    fn forward(&self, x: &Tensor) -> Result<Tensor> {
        if x.device().is_cpu() && x.dtype() == DType::F32 {
            return super::fused::linear(x, &self.weight, self.bias.as_ref());
        }
        self.forward_composite(x)
    }
}

impl Lin {
    /// The same by candle ops (reshape, matmul, bias add).
    pub fn forward_composite(&self, x: &Tensor) -> Result<Tensor> {
        let dims = x.dims().to_vec();
        let in_dim = *dims.last().expect("linear input has a feature dimension");
        let rows = x.elem_count() / in_dim.max(1);
        let y = x.reshape((rows, in_dim))?.matmul(&self.weight.t()?)?;
        // The bias by a fused op whose gradient is a column sum (candle's own broadcast-add
        // gradient is a reduction over the row dimension, an order of magnitude slower).
        let y = match &self.bias {
            Some(b) => super::fused::add_bias(&y, b)?,
            None => y,
        };
        let mut out = dims;
        *out.last_mut().unwrap() = self.out_dim();
        y.reshape(out)
    }
}

/// An embedding table (`weight`: `[n, dim]`) looked up with u32 ids of any shape.
#[derive(Debug, Clone)]
pub struct Embed {
    table: Tensor,
}

impl Embed {
    pub fn new(n: usize, dim: usize, vb: VarBuilder) -> Result<Embed> {
        Ok(Embed { table: candle_nn::embedding(n, dim, vb)?.embeddings().clone() })
    }

    pub fn table(&self) -> &Tensor {
        &self.table
    }

    pub fn forward(&self, ids: &Tensor) -> Result<Tensor> {
        let mut shape = ids.dims().to_vec();
        shape.push(self.table.dim(1)?);
        self.table.index_select(&ids.flatten_all()?, 0)?.reshape(shape)
    }
}

/// Sinusoidal encoding of (possibly fractional) positions `[B]` → `[B, dim]`: `cos ‖ sin` with
/// frequencies `10000^(-i / (dim/2))`, as the reference's `get_1d_sincos_encode`.
pub fn sinusoidal(steps: &[f32], dim: usize, dev: &Device) -> Result<Tensor> {
    let half = dim / 2;
    let mut out = vec![0f32; steps.len() * dim];
    for (b, &s) in steps.iter().enumerate() {
        for i in 0..half {
            let freq = (-(10000f64.ln()) * i as f64 / half as f64).exp();
            let a = s as f64 * freq;
            out[b * dim + i] = a.cos() as f32;
            out[b * dim + half + i] = a.sin() as f32;
        }
    }
    Tensor::from_vec(out, (steps.len(), dim), dev)
}

/// Timestep embedding: sinusoidal encoding, then Linear → GELU → Linear.
#[derive(Debug, Clone)]
pub struct TimestepEmbedding {
    dim: usize,
    l1: Lin,
    l2: Lin,
}

impl TimestepEmbedding {
    pub fn new(dim: usize, vb: VarBuilder) -> Result<TimestepEmbedding> {
        Ok(TimestepEmbedding { dim, l1: Lin::new(dim, dim, true, vb.pp("l1"))?, l2: Lin::new(dim, dim, true, vb.pp("l2"))? })
    }

    /// `t`: one timestep per batch element → `[B, dim]`.
    pub fn forward(&self, t: &[f32], dev: &Device) -> Result<Tensor> {
        let s = sinusoidal(t, self.dim, dev)?;
        self.l2.forward(&self.l1.forward(&s)?.gelu_erf()?)
    }
}

/// AdaLN: `LN(x) · (1 + scale) + shift` with `(scale, shift) = Linear(GELU(t_emb))`; LN without
/// affine parameters. `t_emb`: `[B, t_dim]`, `x`: `[B, ..., dim]`.
#[derive(Debug, Clone)]
pub struct AdaLayerNorm {
    lin: Lin,
}

impl AdaLayerNorm {
    pub fn new(dim: usize, t_dim: usize, vb: VarBuilder) -> Result<AdaLayerNorm> {
        Ok(AdaLayerNorm { lin: Lin::new(t_dim, 2 * dim, true, vb.pp("lin"))? })
    }

    pub fn forward(&self, x: &Tensor, t_emb: &Tensor) -> Result<Tensor> {
        if !x.device().is_cpu() {
            return self.forward_composite(x, t_emb);
        }
        let (scale1, shift) = self.modulation(t_emb)?;
        super::fused::ada_layer_norm(x, &scale1, &shift)
    }

    /// `(1 + scale, shift)`, each `[B, dim]`.
    fn modulation(&self, t_emb: &Tensor) -> Result<(Tensor, Tensor)> {
        let emb = self.lin.forward(&t_emb.gelu_erf()?)?;
        let d = emb.dim(1)? / 2;
        Ok(((emb.narrow(1, 0, d)? + 1.0)?, emb.narrow(1, d, d)?))
    }

    /// The same by composite ops (the reference the fused kernel is tested against).
    pub fn forward_composite(&self, x: &Tensor, t_emb: &Tensor) -> Result<Tensor> {
        let (scale1, shift) = self.modulation(t_emb)?;
        let (b, d) = scale1.dims2()?;
        let mut shape = vec![b];
        shape.extend(std::iter::repeat_n(1, x.rank() - 2));
        shape.push(d);
        layer_norm(x)?.broadcast_mul(&scale1.reshape(shape.clone())?)?.broadcast_add(&shift.reshape(shape)?)
    }
}

/// GEGLU feed-forward: `Linear(dim → 2h)`, `a · GELU(gate)`, `Linear(h → dim)`.
#[derive(Debug, Clone)]
pub struct GegluFeedForward {
    proj: Lin,
    out: Lin,
    hidden: usize,
}

impl GegluFeedForward {
    pub fn new(dim: usize, mult: usize, vb: VarBuilder) -> Result<GegluFeedForward> {
        let hidden = dim * mult;
        Ok(GegluFeedForward {
            proj: Lin::new(dim, 2 * hidden, true, vb.pp("proj"))?,
            out: Lin::new(hidden, dim, true, vb.pp("out"))?,
            hidden,
        })
    }
}

impl GegluFeedForward {
    /// The same by composite ops (the reference the fused activation is tested against).
    pub fn forward_composite(&self, x: &Tensor) -> Result<Tensor> {
        let h = self.proj.forward(x)?;
        let last = h.rank() - 1;
        let a = h.narrow(last, 0, self.hidden)?;
        let gate = h.narrow(last, self.hidden, self.hidden)?;
        self.out.forward(&(a * gelu(&gate)?)?)
    }
}

impl Module for GegluFeedForward {
    fn forward(&self, x: &Tensor) -> Result<Tensor> {
        if !x.device().is_cpu() {
            return self.forward_composite(x);
        }
        self.out.forward(&super::fused::geglu(&self.proj.forward(x)?)?)
    }
}

/// Multi-head attention of queries `x` (`[B, M, dim]`) over a context (`[B, L, ctx_dim]`) with a
/// key padding mask (`[B, L]`, 1 = real token) and an optional query mask (`[B, M]`, padded
/// queries output zero). Used as node → command cross-attention and as self-attention in the
/// command encoder.
#[derive(Debug, Clone)]
pub struct CrossAttention {
    heads: usize,
    head_dim: usize,
    q: Lin,
    k: Lin,
    v: Lin,
    out: Lin,
}

impl CrossAttention {
    pub fn new(dim: usize, ctx_dim: usize, heads: usize, vb: VarBuilder) -> Result<CrossAttention> {
        Ok(CrossAttention {
            heads,
            head_dim: dim / heads,
            q: Lin::new(dim, dim, false, vb.pp("q"))?,
            k: Lin::new(ctx_dim, dim, false, vb.pp("k"))?,
            v: Lin::new(ctx_dim, dim, false, vb.pp("v"))?,
            out: Lin::new(dim, dim, true, vb.pp("out"))?,
        })
    }

    pub fn forward(&self, x: &Tensor, ctx: &Tensor, ctx_mask: &Tensor, x_mask: Option<&Tensor>) -> Result<Tensor> {
        let (b, m, _) = x.dims3()?;
        let l = ctx.dim(1)?;
        let (h, dh) = (self.heads, self.head_dim);
        let q = self.q.forward(x)?.reshape((b, m, h, dh))?.transpose(1, 2)?.contiguous()?;
        let k = self.k.forward(ctx)?.reshape((b, l, h, dh))?.transpose(1, 2)?.contiguous()?;
        let v = self.v.forward(ctx)?.reshape((b, l, h, dh))?.transpose(1, 2)?.contiguous()?;
        let scores = (q.matmul(&k.t()?)? * (1.0 / (dh as f64).sqrt()))?; // [B, H, M, L]
        let mask = ctx_mask.reshape((b, 1, 1, l))?;
        let attn = masked_softmax(&scores, 3, &mask)?;
        let o = attn.matmul(&v)?.transpose(1, 2)?.reshape((b, m, h * dh))?;
        let o = self.out.forward(&o)?;
        match x_mask {
            Some(xm) => o.broadcast_mul(&xm.unsqueeze(2)?),
            None => Ok(o),
        }
    }
}

/// `[B]` f32 keep flags reshaped to broadcast over a rank-`rank` tensor with batch first.
pub fn batch_broadcast(keep: &Tensor, rank: usize) -> Result<Tensor> {
    let b = keep.dim(0)?;
    let mut shape = vec![b];
    shape.extend(std::iter::repeat_n(1, rank - 1));
    keep.reshape(shape)
}

/// Number of scalar parameters held by a VarMap.
pub fn parameter_count(varmap: &candle_nn::VarMap) -> usize {
    varmap.all_vars().iter().map(|v| v.elem_count()).sum()
}

/// f32 tensor from a slice with the given shape.
pub fn f32_tensor<S: Into<candle_core::Shape>>(data: &[f32], shape: S, dev: &Device) -> Result<Tensor> {
    Tensor::from_slice(data, shape, dev)
}

/// u32 tensor from a slice with the given shape.
pub fn u32_tensor<S: Into<candle_core::Shape>>(data: &[u32], shape: S, dev: &Device) -> Result<Tensor> {
    Tensor::from_slice(data, shape, dev)
}

/// Standard normal samples from a seeded RNG (Box–Muller), so sampling is reproducible.
pub fn randn_vec(rng: &mut dyn rand::RngCore, n: usize) -> Vec<f32> {
    use rand::Rng;
    let mut out = Vec::with_capacity(n + 1);
    while out.len() < n {
        let u1: f64 = rng.random::<f64>().max(1e-300);
        let u2: f64 = rng.random::<f64>();
        let r = (-2.0 * u1.ln()).sqrt();
        let th = std::f64::consts::TAU * u2;
        out.push((r * th.cos()) as f32);
        out.push((r * th.sin()) as f32);
    }
    out.truncate(n);
    out
}

/// Checks that a tensor is f32 (all model inputs except ids are).
pub fn expect_f32(t: &Tensor, what: &str) -> Result<()> {
    if t.dtype() != DType::F32 {
        candle_core::bail!("{what} must be f32, got {:?}", t.dtype());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::functional::LN_EPS;
    use candle_core::Var;

    fn max_abs_diff(a: &Tensor, b: &Tensor) -> f32 {
        (a - b).unwrap().abs().unwrap().flatten_all().unwrap().max(0).unwrap().to_scalar::<f32>().unwrap()
    }

    #[test]
    fn composite_layer_norm_and_softmax_match_candle_fused() {
        let dev = Device::Cpu;
        let x = (Tensor::randn(0f32, 3.0, (3, 5, 17), &dev).unwrap() + 2.0).unwrap();
        let ones = Tensor::ones(17, DType::F32, &dev).unwrap();
        let zeros = Tensor::zeros(17, DType::F32, &dev).unwrap();
        let fused = candle_nn::ops::layer_norm(&x, &ones, &zeros, LN_EPS as f32).unwrap();
        assert!(max_abs_diff(&layer_norm(&x).unwrap(), &fused) < 1e-5);

        let fused_sm = candle_nn::ops::softmax_last_dim(&x).unwrap();
        assert!(max_abs_diff(&softmax(&x, 2).unwrap(), &fused_sm) < 1e-6);
        // Along a middle dimension too.
        let xt = x.transpose(1, 2).unwrap().contiguous().unwrap();
        let sm_mid = softmax(&x, 1).unwrap().transpose(1, 2).unwrap();
        assert!(max_abs_diff(&sm_mid, &candle_nn::ops::softmax_last_dim(&xt).unwrap()) < 1e-6);
        let ls = log_softmax(&x, 2).unwrap().exp().unwrap();
        assert!(max_abs_diff(&ls, &fused_sm) < 1e-6);
    }

    #[test]
    fn fast_exp_and_gelu_match_candle() {
        let dev = Device::Cpu;
        let x = (Tensor::rand(-1f32, 1.0, 4000, &dev).unwrap() * 80.0).unwrap();
        let a = exp(&x).unwrap().to_vec1::<f32>().unwrap();
        let b = x.exp().unwrap().to_vec1::<f32>().unwrap();
        for (p, q) in a.iter().zip(&b) {
            assert!(((p - q) / q).abs() < 1e-6, "{p} vs {q}");
        }
        assert_eq!(exp(&Tensor::new(&[0f32], &dev).unwrap()).unwrap().to_vec1::<f32>().unwrap(), vec![1.0]);
        assert!(exp(&Tensor::new(&[-1e9f32], &dev).unwrap()).unwrap().to_vec1::<f32>().unwrap()[0] < 1e-37);
        let xs = Tensor::rand(-4f32, 4.0, 1000, &dev).unwrap();
        let g = gelu(&xs).unwrap().to_vec1::<f32>().unwrap();
        let e = xs.gelu_erf().unwrap().to_vec1::<f32>().unwrap();
        assert!(g.iter().zip(&e).all(|(p, q)| (p - q).abs() < 0.025), "σ(1.702x) approximates GELU");
    }

    #[test]
    fn masked_softmax_ignores_masked_entries_exactly() {
        let dev = Device::Cpu;
        let x = Tensor::new(&[[1f32, 2.0, 3.0, 4.0]], &dev).unwrap();
        let x2 = Tensor::new(&[[1f32, 2.0, 3.0, -400.0]], &dev).unwrap();
        let m = Tensor::new(&[[1f32, 1.0, 1.0, 0.0]], &dev).unwrap();
        let a = masked_softmax(&x, 1, &m).unwrap().to_vec2::<f32>().unwrap();
        let b = masked_softmax(&x2, 1, &m).unwrap().to_vec2::<f32>().unwrap();
        assert_eq!(a, b);
        assert_eq!(a[0][3], 0.0);
        let expect = softmax(&Tensor::new(&[[1f32, 2.0, 3.0]], &dev).unwrap(), 1).unwrap().to_vec2::<f32>().unwrap();
        for i in 0..3 {
            assert!((a[0][i] - expect[0][i]).abs() < 1e-7);
        }
        let none = Tensor::zeros((1, 4), DType::F32, &dev).unwrap();
        let z = masked_softmax(&x, 1, &none).unwrap().to_vec2::<f32>().unwrap();
        assert!(z[0].iter().all(|&v| v == 0.0));
    }

    #[test]
    fn composite_ops_have_gradients() {
        // The fused candle-nn ops would give no gradient here (the trap this module avoids).
        let dev = Device::Cpu;
        let v = Var::from_tensor(&Tensor::randn(0f32, 1.0, (2, 6), &dev).unwrap()).unwrap();
        let w = Tensor::randn(0f32, 1.0, (2, 6), &dev).unwrap();
        let y = (layer_norm(v.as_tensor()).unwrap() * &w).unwrap();
        let y = softmax(&y, 1).unwrap().sqr().unwrap().sum_all().unwrap();
        let g = y.backward().unwrap();
        let gv = g.get(v.as_tensor()).unwrap().abs().unwrap().sum_all().unwrap().to_scalar::<f32>().unwrap();
        assert!(gv > 0.0);
    }

    #[test]
    fn fused_adaln_and_ff_modules_match_composite() {
        let dev = Device::Cpu;
        let vm = candle_nn::VarMap::new();
        let vb = VarBuilder::from_varmap(&vm, DType::F32, &dev);
        let ada = AdaLayerNorm::new(8, 4, vb.pp("ada")).unwrap();
        let ff = GegluFeedForward::new(8, 2, vb.pp("ff")).unwrap();
        let x = Tensor::randn(0f32, 1.0, (2, 3, 5, 8), &dev).unwrap();
        let t = Tensor::randn(0f32, 1.0, (2, 4), &dev).unwrap();
        assert!(max_abs_diff(&ada.forward(&x, &t).unwrap(), &ada.forward_composite(&x, &t).unwrap()) < 1e-5);
        assert!(max_abs_diff(&ff.forward(&x).unwrap(), &ff.forward_composite(&x).unwrap()) < 1e-5);
    }

    #[test]
    fn sinusoidal_matches_formula() {
        let dev = Device::Cpu;
        let s = sinusoidal(&[0.0, 3.0], 8, &dev).unwrap().to_vec2::<f32>().unwrap();
        assert_eq!(&s[0][..4], &[1.0; 4]);
        assert_eq!(&s[0][4..], &[0.0; 4]);
        // i = 1 of 4: frequency 10000^(-1/4) = 0.1.
        assert!((s[1][1] - (0.3f32).cos()).abs() < 1e-6);
        assert!((s[1][5] - (0.3f32).sin()).abs() < 1e-6);
    }

    #[test]
    fn cross_attention_ignores_padded_tokens() {
        let dev = Device::Cpu;
        let vm = candle_nn::VarMap::new();
        let vb = VarBuilder::from_varmap(&vm, DType::F32, &dev);
        let ca = CrossAttention::new(8, 6, 2, vb).unwrap();
        let x = Tensor::randn(0f32, 1.0, (2, 3, 8), &dev).unwrap();
        let ctx = Tensor::randn(0f32, 1.0, (2, 4, 6), &dev).unwrap();
        let mask = Tensor::new(&[[1f32, 1.0, 0.0, 0.0], [1.0, 1.0, 1.0, 0.0]], &dev).unwrap();
        let a = ca.forward(&x, &ctx, &mask, None).unwrap();
        let noise = Tensor::randn(0f32, 5.0, (2, 4, 6), &dev).unwrap().broadcast_mul(&(1.0 - mask.unsqueeze(2).unwrap()).unwrap()).unwrap();
        let b = ca.forward(&x, &(&ctx + noise).unwrap(), &mask, None).unwrap();
        assert_eq!(a.to_vec3::<f32>().unwrap(), b.to_vec3::<f32>().unwrap());
        let ff = GegluFeedForward::new(8, 2, VarBuilder::from_varmap(&vm, DType::F32, &dev).pp("ff")).unwrap();
        assert_eq!(ff.forward(&x).unwrap().dims(), &[2, 3, 8]);
    }
}
