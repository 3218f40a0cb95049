//! Tensor functions by differentiable composite ops (TRAINING.md, "The models", the gradient
//! trap): the fast `exp`, GELU, LayerNorm, the softmaxes and the masked cross-entropy. Below both
//! `layers` (which builds modules from them) and `fused` (whose kernels share the scalar `exp` and
//! are tested against these), so neither depends on the other's internals.

use candle_core::{CpuStorage, CustomOp1, D, Layout, Result, Shape, Tensor};

/// Large negative logit for masked attention entries; `exp` of it underflows to exactly 0.
const MASK_NEG: f64 = 1e9;
pub(crate) const LN_EPS: f64 = 1e-5;

/// `exp` as a custom op with a vectorisable polynomial (relative error < 1e-6 on f32; inputs
/// clamped to [−87, 88]) and its backward `grad · exp(x)`. candle's own `exp` is scalar libm
/// without MKL, and exp dominates the per-channel graph attention.
struct FastExp;

#[inline(always)]
#[allow(clippy::excessive_precision, clippy::manual_clamp)]
pub(crate) fn exp_f32(x: f32) -> f32 {
    // Cephes `expf`: x = n ln2 + r with a two-part ln2, exp(r) by a degree-7 polynomial.
    // max/min rather than clamp: a NaN input becomes −87 instead of reaching the int conversion.
    let x = x.max(-87.0).min(88.0);
    let n = (x * std::f32::consts::LOG2_E + 12_582_912.0) - 12_582_912.0; // round to nearest
    let r = x - n * 0.693_359_4 + n * 2.121_944_4e-4;
    let r2 = r * r;
    let p = ((((1.987_569_1e-4 * r + 1.398_199_9e-3) * r + 8.333_452e-3) * r + 4.166_579_6e-2) * r + 1.666_666_5e-1) * r
        + 5.000_000_1e-1;
    // SAFETY: n is finite and within [−126, 127] after the clamp, so the conversion is exact.
    let e = unsafe { n.to_int_unchecked::<i32>() };
    (p * r2 + r + 1.0) * f32::from_bits(((e + 127) as u32) << 23)
}

impl CustomOp1 for FastExp {
    fn name(&self) -> &'static str {
        "fast-exp"
    }

    fn cpu_fwd(&self, storage: &CpuStorage, layout: &Layout) -> Result<(CpuStorage, Shape)> {
        let out = match storage {
            CpuStorage::F32(v) => CpuStorage::F32(candle_core::cpu_backend::unary_map(v, layout, exp_f32)),
            CpuStorage::F64(v) => CpuStorage::F64(candle_core::cpu_backend::unary_map(v, layout, f64::exp)),
            _ => candle_core::bail!("fast-exp: f32 or f64 only"),
        };
        Ok((out, layout.shape().clone()))
    }

    fn bwd(&self, _arg: &Tensor, res: &Tensor, grad_res: &Tensor) -> Result<Option<Tensor>> {
        Ok(Some(grad_res.mul(res)?))
    }
}

/// Element-wise `exp` (fast polynomial on the CPU, with gradient).
pub fn exp(x: &Tensor) -> Result<Tensor> {
    if x.device().is_cpu() { x.apply_op1(FastExp) } else { x.exp() }
}

/// GELU by its sigmoid approximation `x · σ(1.702 x)` (composite ops, several times faster on
/// the CPU than candle's erf / tanh GELU).
pub fn gelu(x: &Tensor) -> Result<Tensor> {
    x / (exp(&(x * -1.702)?)? + 1.0)?
}

/// LayerNorm over the last dimension without affine parameters, by composite ops.
pub fn layer_norm(x: &Tensor) -> Result<Tensor> {
    let mean = x.mean_keepdim(D::Minus1)?;
    let xc = x.broadcast_sub(&mean)?;
    let var = xc.sqr()?.mean_keepdim(D::Minus1)?;
    xc.broadcast_div(&(var + LN_EPS)?.sqrt()?)
}

/// Softmax along `dim` by exp / sum, with the (detached) maximum subtracted first.
pub fn softmax(x: &Tensor, dim: usize) -> Result<Tensor> {
    let max = x.max_keepdim(dim)?.detach();
    let e = exp(&x.broadcast_sub(&max)?)?;
    e.broadcast_div(&e.sum_keepdim(dim)?)
}

/// `log_softmax` along `dim` by composite ops.
pub fn log_softmax(x: &Tensor, dim: usize) -> Result<Tensor> {
    let max = x.max_keepdim(dim)?.detach();
    let xs = x.broadcast_sub(&max)?;
    xs.broadcast_sub(&exp(&xs)?.sum_keepdim(dim)?.log()?)
}

/// Softmax along `dim` where `mask` (broadcastable to `x`, 1 = keep, 0 = drop) removes entries:
/// they get exactly zero weight, and the kept entries do not depend on their values. A slice with
/// nothing kept comes out all zero.
pub fn masked_softmax(x: &Tensor, dim: usize, mask: &Tensor) -> Result<Tensor> {
    let bias = ((mask - 1.0)? * MASK_NEG)?;
    let x = x.broadcast_add(&bias)?;
    let max = x.max_keepdim(dim)?.detach();
    let e = exp(&x.broadcast_sub(&max)?)?.broadcast_mul(mask)?;
    let den = (e.sum_keepdim(dim)? + 1e-30)?;
    e.broadcast_div(&den)
}

/// Mean cross-entropy of `logits` (`[.., classes]`) against u32 `targets` (`[..]`), over the
/// entries where `weight` (`[..]`, f32) is non-zero, weighted by it. Returns 0 when nothing counts.
pub fn masked_cross_entropy(logits: &Tensor, targets: &Tensor, weight: &Tensor) -> Result<Tensor> {
    let classes = logits.dim(D::Minus1)?;
    let lp = log_softmax(&logits.reshape(((), classes))?, 1)?;
    let nll = lp.gather(&targets.flatten_all()?.unsqueeze(1)?, 1)?.squeeze(1)?.neg()?;
    let w = weight.flatten_all()?;
    let total = (nll * &w)?.sum_all()?;
    let count = w.sum_all()?.to_scalar::<f32>()?;
    total / f64::from(count.max(1e-6))
}
