//! Fused CPU kernels, each with a hand-written backward, for the hot paths of the graph
//! transformer: the edge-modulated per-channel scores, the masked softmax-over-j aggregation,
//! the GEGLU activation, AdaLN and linear layers (candle records every reshape, matmul and
//! broadcast as a graph node whose backward allocates, zeroes and adds a full-size gradient). Composed of candle's generic ops these cost a dozen passes
//! (and, in backward, reductions over middle dimensions) over `B × M² × W` tensors; here each is
//! one or two passes. Every kernel is tested against its composite-op version, values and
//! gradients (`layers`/`graph_transformer` tests), so the gradient trap cannot reappear here.
//!
//! Inputs must be f32 and contiguous (the wrappers make them so).

#![allow(clippy::needless_range_loop)]

use candle_core::{CpuStorage, CustomOp1, CustomOp2, CustomOp3, Layout, Result, Shape, Tensor};

use super::functional::exp_f32;

const LN_EPS: f32 = 1e-5;
const GELU_K: f32 = 1.702;

fn slice<'a>(s: &'a CpuStorage, l: &Layout, what: &str) -> Result<&'a [f32]> {
    let v = match s {
        CpuStorage::F32(v) => v.as_slice(),
        _ => candle_core::bail!("{what}: f32 only"),
    };
    match l.contiguous_offsets() {
        Some((a, b)) => Ok(&v[a..b]),
        None => candle_core::bail!("{what}: input must be contiguous"),
    }
}

/// A read view of a contiguous CPU f32 tensor's data (no copy).
struct View<'a> {
    guard: candle_core::StorageRef<'a>,
    start: usize,
    end: usize,
}

impl<'a> View<'a> {
    fn new(t: &'a Tensor) -> Result<View<'a>> {
        let (guard, l) = t.storage_and_layout();
        let Some((start, end)) = l.contiguous_offsets() else {
            candle_core::bail!("fused backward: tensor must be contiguous");
        };
        if !matches!(&*guard, candle_core::Storage::Cpu(CpuStorage::F32(_))) {
            candle_core::bail!("fused backward: CPU f32 only");
        }
        Ok(View { guard, start, end })
    }

    fn s(&self) -> &[f32] {
        match &*self.guard {
            candle_core::Storage::Cpu(CpuStorage::F32(v)) => &v[self.start..self.end],
            _ => unreachable!("checked in View::new"),
        }
    }
}

/// A vector of `n` values produced by `fill`.
fn filled(n: usize, fill: impl FnOnce(&mut [f32])) -> Vec<f32> {
    let mut v = vec![0f32; n];
    fill(&mut v);
    v
}

fn check_cpu(ts: &[&Tensor], what: &str) -> Result<()> {
    for t in ts {
        if !t.device().is_cpu() || t.dtype() != candle_core::DType::F32 {
            candle_core::bail!("{what}: CPU f32 tensors only");
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Edge-modulated scores.

struct EdgeScores {
    b: usize,
    m: usize,
    w: usize,
    scale: f32,
}

/// `s[b,i,j,c] = q[b,i,c] · k[b,j,c] · scale · (1 + em[b,i,j,c]) + ea[b,i,j,c]` with
/// `emea = [em ‖ ea]` along the last dimension (`[B, M, M, 2W]`). Returns `[B, M, M, W]`.
pub fn edge_scores(q: &Tensor, k: &Tensor, emea: &Tensor, scale: f32) -> Result<Tensor> {
    check_cpu(&[q, k, emea], "edge_scores")?;
    let (b, m, w) = q.dims3()?;
    q.contiguous()?.apply_op3(&k.contiguous()?, &emea.contiguous()?, EdgeScores { b, m, w, scale })
}

impl CustomOp3 for EdgeScores {
    fn name(&self) -> &'static str {
        "edge-scores"
    }

    fn cpu_fwd(&self, s1: &CpuStorage, l1: &Layout, s2: &CpuStorage, l2: &Layout, s3: &CpuStorage, l3: &Layout) -> Result<(CpuStorage, Shape)> {
        let (q, k, em) = (slice(s1, l1, "q")?, slice(s2, l2, "k")?, slice(s3, l3, "emea")?);
        let (bn, m, w, sc) = (self.b, self.m, self.w, self.scale);
        let out = filled(bn * m * m * w, |out| {
            for b in 0..bn {
                for i in 0..m {
                    let qr = &q[(b * m + i) * w..][..w];
                    for j in 0..m {
                        let kr = &k[(b * m + j) * w..][..w];
                        let p = (b * m + i) * m + j;
                        let (emr, ear) = em[p * 2 * w..][..2 * w].split_at(w);
                        let o = &mut out[p * w..][..w];
                        for c in 0..w {
                            o[c] = qr[c] * kr[c] * sc * (1.0 + emr[c]) + ear[c];
                        }
                    }
                }
            }
        });
        Ok((CpuStorage::F32(out), Shape::from((bn, m, m, w))))
    }

    fn bwd(&self, q: &Tensor, k: &Tensor, emea: &Tensor, _res: &Tensor, g: &Tensor) -> Result<(Option<Tensor>, Option<Tensor>, Option<Tensor>)> {
        let (bn, m, w, sc) = (self.b, self.m, self.w, self.scale);
        let g = g.contiguous()?;
        let (qv, kv, ev, gv) = (View::new(q)?, View::new(k)?, View::new(emea)?, View::new(&g)?);
        let (q, k, em, g) = (qv.s(), kv.s(), ev.s(), gv.s());
        let mut gq = vec![0f32; bn * m * w];
        let mut gk = vec![0f32; bn * m * w];
        let mut gem = vec![0f32; bn * m * m * 2 * w];
        for b in 0..bn {
            for i in 0..m {
                let qi = (b * m + i) * w;
                for j in 0..m {
                    let kj = (b * m + j) * w;
                    let p = (b * m + i) * m + j;
                    let gr = &g[p * w..][..w];
                    let (emr, _) = em[p * 2 * w..][..2 * w].split_at(w);
                    let (gemr, gear) = gem[p * 2 * w..][..2 * w].split_at_mut(w);
                    for c in 0..w {
                        let gg = gr[c];
                        let f = sc * (1.0 + emr[c]);
                        gq[qi + c] += gg * k[kj + c] * f;
                        gk[kj + c] += gg * q[qi + c] * f;
                        gemr[c] = gg * q[qi + c] * k[kj + c] * sc;
                        gear[c] = gg;
                    }
                }
            }
        }
        let dev = g_device(emea);
        Ok((
            Some(Tensor::from_vec(gq, (bn, m, w), &dev)?),
            Some(Tensor::from_vec(gk, (bn, m, w), &dev)?),
            Some(Tensor::from_vec(gem, (bn, m, m, 2 * w), &dev)?),
        ))
    }
}

fn g_device(t: &Tensor) -> candle_core::Device {
    t.device().clone()
}

// ---------------------------------------------------------------------------------------------
// Masked softmax over j and aggregation.

struct SoftmaxAggregate {
    b: usize,
    m: usize,
    w: usize,
}

/// `out[b,i,c] = Σ_j a[b,i,j,c] v[b,j,c]` with `a = softmax_j(s[b,i,·,c])` over the nodes `j`
/// whose `mask[b,j]` is non-zero (no such node: zero). `s`: `[B, M, M, W]`, `v`: `[B, M, W]`,
/// `mask`: `[B, M]` (no gradient).
pub fn softmax_aggregate(s: &Tensor, v: &Tensor, mask: &Tensor) -> Result<Tensor> {
    check_cpu(&[s, v, mask], "softmax_aggregate")?;
    let (b, m, w) = v.dims3()?;
    s.contiguous()?.apply_op3(&v.contiguous()?, &mask.contiguous()?.detach(), SoftmaxAggregate { b, m, w })
}

impl SoftmaxAggregate {
    /// Exponentials `e[j][c] = exp(s_ij c − max_j)` (0 for masked j) and `z[c] = Σ_j e`.
    fn exps(&self, s: &[f32], mask: &[f32], b: usize, i: usize, e: &mut [f32], z: &mut [f32]) {
        let (m, w) = (self.m, self.w);
        let row = |j: usize| &s[((b * m + i) * m + j) * w..][..w];
        // z doubles as the running maximum before it becomes the sum.
        let mx = z;
        mx.iter_mut().for_each(|v| *v = f32::NEG_INFINITY);
        for j in 0..m {
            if mask[b * m + j] != 0.0 {
                for (x, &v) in mx.iter_mut().zip(row(j)) {
                    *x = x.max(v);
                }
            }
        }
        for j in 0..m {
            let ej = &mut e[j * w..][..w];
            if mask[b * m + j] != 0.0 {
                let r = row(j);
                for c in 0..w {
                    ej[c] = exp_f32(r[c] - mx[c]);
                }
            } else {
                ej.iter_mut().for_each(|v| *v = 0.0);
            }
        }
        let z = mx;
        z.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..m {
            for (zc, &ec) in z.iter_mut().zip(&e[j * w..][..w]) {
                *zc += ec;
            }
        }
    }
}

impl CustomOp3 for SoftmaxAggregate {
    fn name(&self) -> &'static str {
        "softmax-aggregate"
    }

    fn cpu_fwd(&self, s1: &CpuStorage, l1: &Layout, s2: &CpuStorage, l2: &Layout, s3: &CpuStorage, l3: &Layout) -> Result<(CpuStorage, Shape)> {
        let (s, v, mask) = (slice(s1, l1, "s")?, slice(s2, l2, "v")?, slice(s3, l3, "mask")?);
        let (bn, m, w) = (self.b, self.m, self.w);
        let mut out = vec![0f32; bn * m * w];
        let mut e = vec![0f32; m * w];
        let mut z = vec![0f32; w];
        for b in 0..bn {
            for i in 0..m {
                self.exps(s, mask, b, i, &mut e, &mut z);
                let o = &mut out[(b * m + i) * w..][..w];
                for j in 0..m {
                    if mask[b * m + j] == 0.0 {
                        continue;
                    }
                    let vj = &v[(b * m + j) * w..][..w];
                    let ej = &e[j * w..][..w];
                    for c in 0..w {
                        o[c] += ej[c] * vj[c];
                    }
                }
                for c in 0..w {
                    o[c] = if z[c] > 0.0 { o[c] / z[c] } else { 0.0 };
                }
            }
        }
        Ok((CpuStorage::F32(out), Shape::from((bn, m, w))))
    }

    fn bwd(&self, s: &Tensor, v: &Tensor, mask: &Tensor, res: &Tensor, g: &Tensor) -> Result<(Option<Tensor>, Option<Tensor>, Option<Tensor>)> {
        let (bn, m, w) = (self.b, self.m, self.w);
        let g = g.contiguous()?;
        let (s_, v_, m_, o_, g_) = (View::new(s)?, View::new(v)?, View::new(mask)?, View::new(res)?, View::new(&g)?);
        let (sv, vv, mv, out, g) = (s_.s(), v_.s(), m_.s(), o_.s(), g_.s());
        let mut gs = vec![0f32; bn * m * m * w];
        let mut gv = vec![0f32; bn * m * w];
        let mut e = vec![0f32; m * w];
        let mut z = vec![0f32; w];
        for b in 0..bn {
            for i in 0..m {
                self.exps(sv, mv, b, i, &mut e, &mut z);
                let gi = &g[(b * m + i) * w..][..w];
                let oi = &out[(b * m + i) * w..][..w];
                for j in 0..m {
                    if mv[b * m + j] == 0.0 {
                        continue;
                    }
                    let vj = (b * m + j) * w;
                    let p = ((b * m + i) * m + j) * w;
                    let ej = &e[j * w..][..w];
                    for c in 0..w {
                        let a = if z[c] > 0.0 { ej[c] / z[c] } else { 0.0 };
                        gs[p + c] = a * gi[c] * (vv[vj + c] - oi[c]);
                        gv[vj + c] += gi[c] * a;
                    }
                }
            }
        }
        let dev = g_device(s);
        Ok((Some(Tensor::from_vec(gs, (bn, m, m, w), &dev)?), Some(Tensor::from_vec(gv, (bn, m, w), &dev)?), None))
    }
}

// ---------------------------------------------------------------------------------------------
// Linear layer.

/// `dst[m×n] (+)= lhs · rhs` by the gemm crate (candle's own CPU matmul kernel), with explicit
/// row / column strides.
#[allow(clippy::too_many_arguments)]
fn gemm_f32(m: usize, n: usize, k: usize, dst: &mut [f32], accumulate: bool, lhs: &[f32], lhs_rs: isize, lhs_cs: isize, rhs: &[f32], rhs_rs: isize, rhs_cs: isize) {
    if m == 0 || n == 0 {
        return;
    }
    let threads = candle_core::utils::get_num_threads();
    let par = if threads > 1 { gemm::Parallelism::Rayon(threads) } else { gemm::Parallelism::None };
    // SAFETY: the callers pass slices large enough for the given sizes and strides.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            n as isize,
            accumulate,
            lhs.as_ptr(),
            lhs_cs,
            lhs_rs,
            rhs.as_ptr(),
            rhs_cs,
            rhs_rs,
            if accumulate { 1.0 } else { 0.0 },
            1.0,
            false,
            false,
            false,
            par,
        )
    }
}

struct Linear {
    rows: usize,
    inp: usize,
    out: usize,
    out_shape: Shape,
}

/// `x · Wᵀ + b` over the last dimension of `x` (any rank), `W`: `[out, in]`, `b`: `[out]`, as one
/// graph node: no reshapes, the bias inside the product, and a backward of two products and a
/// column sum.
pub fn linear(x: &Tensor, w: &Tensor, b: Option<&Tensor>) -> Result<Tensor> {
    check_cpu(&[x, w], "linear")?;
    let (out, inp) = w.dims2()?;
    let mut dims = x.dims().to_vec();
    let rows = x.elem_count() / inp.max(1);
    *dims.last_mut().expect("linear input has a feature dimension") = out;
    let op = Linear { rows, inp, out, out_shape: Shape::from(dims) };
    let bias = match b {
        Some(b) => b.contiguous()?,
        None => Tensor::zeros(out, candle_core::DType::F32, x.device())?,
    };
    x.contiguous()?.apply_op3(&w.contiguous()?, &bias, op)
}

impl CustomOp3 for Linear {
    fn name(&self) -> &'static str {
        "linear"
    }

    fn cpu_fwd(&self, s1: &CpuStorage, l1: &Layout, s2: &CpuStorage, l2: &Layout, s3: &CpuStorage, l3: &Layout) -> Result<(CpuStorage, Shape)> {
        let (x, w, b) = (slice(s1, l1, "x")?, slice(s2, l2, "weight")?, slice(s3, l3, "bias")?);
        let (rows, inp, out) = (self.rows, self.inp, self.out);
        let y = filled(rows * out, |y| {
            for r in y.chunks_exact_mut(out) {
                r.copy_from_slice(b);
            }
            // y = y + x · Wᵀ; Wᵀ[k][n] = W[n][k]: row stride 1, column stride inp.
            gemm_f32(rows, out, inp, y, true, x, inp as isize, 1, w, 1, inp as isize);
        });
        Ok((CpuStorage::F32(y), self.out_shape.clone()))
    }

    fn bwd(&self, x: &Tensor, w: &Tensor, b: &Tensor, _res: &Tensor, g: &Tensor) -> Result<(Option<Tensor>, Option<Tensor>, Option<Tensor>)> {
        let (rows, inp, out) = (self.rows, self.inp, self.out);
        let g = g.contiguous()?;
        let (xv, wv, gv) = (View::new(x)?, View::new(w)?, View::new(&g)?);
        let (xs, ws, gs) = (xv.s(), wv.s(), gv.s());
        // dx = g · W  [rows × out]·[out × inp]
        let gx = filled(rows * inp, |d| gemm_f32(rows, inp, out, d, false, gs, out as isize, 1, ws, inp as isize, 1));
        // dW = gᵀ · x  [out × rows]·[rows × inp]; gᵀ[o][r] = g[r][o]: row stride 1, column stride out.
        let gw = filled(out * inp, |d| gemm_f32(out, inp, rows, d, false, gs, 1, out as isize, xs, inp as isize, 1));
        let mut gb = vec![0f32; out];
        for r in gs.chunks_exact(out) {
            for (a, &v) in gb.iter_mut().zip(r) {
                *a += v;
            }
        }
        let dev = x.device();
        Ok((
            Some(Tensor::from_vec(gx, x.shape(), dev)?),
            Some(Tensor::from_vec(gw, (out, inp), dev)?),
            Some(Tensor::from_vec(gb, out, b.device())?),
        ))
    }
}

// ---------------------------------------------------------------------------------------------
// Bias.

struct AddBias {
    rows: usize,
    n: usize,
}

/// `y[r, c] + b[c]` for `y` `[rows, n]`; the gradient of `b` is the column sum.
pub fn add_bias(y: &Tensor, b: &Tensor) -> Result<Tensor> {
    if !y.device().is_cpu() || y.dtype() != candle_core::DType::F32 {
        return y.broadcast_add(b);
    }
    let (rows, n) = y.dims2()?;
    y.contiguous()?.apply_op2(&b.contiguous()?, AddBias { rows, n })
}

impl CustomOp2 for AddBias {
    fn name(&self) -> &'static str {
        "add-bias"
    }

    fn cpu_fwd(&self, s1: &CpuStorage, l1: &Layout, s2: &CpuStorage, l2: &Layout) -> Result<(CpuStorage, Shape)> {
        let (y, b) = (slice(s1, l1, "y")?, slice(s2, l2, "bias")?);
        let n = self.n;
        let out = filled(self.rows * n, |out| {
            for (o, yr) in out.chunks_exact_mut(n).zip(y.chunks_exact(n)) {
                for c in 0..n {
                    o[c] = yr[c] + b[c];
                }
            }
        });
        Ok((CpuStorage::F32(out), Shape::from((self.rows, n))))
    }

    fn bwd(&self, _y: &Tensor, b: &Tensor, _res: &Tensor, g: &Tensor) -> Result<(Option<Tensor>, Option<Tensor>)> {
        let gc = g.contiguous()?;
        let gv = View::new(&gc)?;
        let mut gb = vec![0f32; self.n];
        for r in gv.s().chunks_exact(self.n) {
            for (a, &v) in gb.iter_mut().zip(r) {
                *a += v;
            }
        }
        Ok((Some(g.clone()), Some(Tensor::from_vec(gb, self.n, b.device())?)))
    }
}

// ---------------------------------------------------------------------------------------------
// GEGLU activation.

struct Geglu {
    rows: usize,
    h: usize,
    out_shape: Shape,
}

#[inline(always)]
fn sigmoid_k(x: f32) -> f32 {
    1.0 / (1.0 + exp_f32(-GELU_K * x))
}

/// `a · gelu(gate)` for `h = [a ‖ gate]` along the last dimension (`[.., 2H]` → `[.., H]`), with
/// GELU by its sigmoid approximation `x · σ(1.702 x)` (see `layers::gelu`).
pub fn geglu(h: &Tensor) -> Result<Tensor> {
    check_cpu(&[h], "geglu")?;
    let dims = h.dims().to_vec();
    let two_h = *dims.last().unwrap_or(&0);
    let rows = h.elem_count() / two_h.max(1);
    let mut out = dims.clone();
    *out.last_mut().unwrap() = two_h / 2;
    h.contiguous()?.apply_op1(Geglu { rows, h: two_h / 2, out_shape: Shape::from(out) })
}

impl CustomOp1 for Geglu {
    fn name(&self) -> &'static str {
        "geglu"
    }

    fn cpu_fwd(&self, s: &CpuStorage, l: &Layout) -> Result<(CpuStorage, Shape)> {
        let x = slice(s, l, "geglu")?;
        let h = self.h;
        let out = filled(self.rows * h, |out| {
            for r in 0..self.rows {
                let (a, g) = x[r * 2 * h..][..2 * h].split_at(h);
                let o = &mut out[r * h..][..h];
                for c in 0..h {
                    o[c] = a[c] * g[c] * sigmoid_k(g[c]);
                }
            }
        });
        Ok((CpuStorage::F32(out), self.out_shape.clone()))
    }

    fn bwd(&self, arg: &Tensor, _res: &Tensor, grad: &Tensor) -> Result<Option<Tensor>> {
        let grad = grad.contiguous()?;
        let (xv, gv) = (View::new(arg)?, View::new(&grad)?);
        let (x, go) = (xv.s(), gv.s());
        let h = self.h;
        let mut gx = vec![0f32; self.rows * 2 * h];
        for r in 0..self.rows {
            let (a, g) = x[r * 2 * h..][..2 * h].split_at(h);
            let (ga, gg) = gx[r * 2 * h..][..2 * h].split_at_mut(h);
            let gor = &go[r * h..][..h];
            for c in 0..h {
                let sg = sigmoid_k(g[c]);
                ga[c] = gor[c] * g[c] * sg;
                gg[c] = gor[c] * a[c] * (sg + GELU_K * g[c] * sg * (1.0 - sg));
            }
        }
        Ok(Some(Tensor::from_vec(gx, arg.shape(), arg.device())?))
    }
}

// ---------------------------------------------------------------------------------------------
// AdaLN.

struct AdaLn {
    b: usize,
    p: usize,
    d: usize,
    shape: Shape,
}

/// `LN(x) · scale1 + shift` per batch element: `x` `[B, ..., d]` (LN over `d`, no affine),
/// `scale1` and `shift` `[B, d]` (`scale1` = 1 + scale). Output shaped as `x`.
pub fn ada_layer_norm(x: &Tensor, scale1: &Tensor, shift: &Tensor) -> Result<Tensor> {
    check_cpu(&[x, scale1, shift], "ada_layer_norm")?;
    let (b, d) = scale1.dims2()?;
    let p = x.elem_count() / (b * d).max(1);
    if x.dim(0)? != b || x.dim(x.rank() - 1)? != d {
        candle_core::bail!("ada_layer_norm: x {:?} does not match scale {:?}", x.dims(), scale1.dims());
    }
    x.contiguous()?.apply_op3(&scale1.contiguous()?, &shift.contiguous()?, AdaLn { b, p, d, shape: x.shape().clone() })
}

#[inline(always)]
fn row_stats(x: &[f32]) -> (f32, f32) {
    let d = x.len() as f32;
    let mean = x.iter().sum::<f32>() / d;
    let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f32>() / d;
    (mean, 1.0 / (var + LN_EPS).sqrt())
}

impl CustomOp3 for AdaLn {
    fn name(&self) -> &'static str {
        "ada-layer-norm"
    }

    fn cpu_fwd(&self, s1: &CpuStorage, l1: &Layout, s2: &CpuStorage, l2: &Layout, s3: &CpuStorage, l3: &Layout) -> Result<(CpuStorage, Shape)> {
        let (x, sc, sh) = (slice(s1, l1, "x")?, slice(s2, l2, "scale")?, slice(s3, l3, "shift")?);
        let (bn, p, d) = (self.b, self.p, self.d);
        let out = filled(bn * p * d, |out| {
            for b in 0..bn {
                let (scb, shb) = (&sc[b * d..][..d], &sh[b * d..][..d]);
                for r in 0..p {
                    let xr = &x[(b * p + r) * d..][..d];
                    let (mean, rstd) = row_stats(xr);
                    let o = &mut out[(b * p + r) * d..][..d];
                    for c in 0..d {
                        o[c] = (xr[c] - mean) * rstd * scb[c] + shb[c];
                    }
                }
            }
        });
        Ok((CpuStorage::F32(out), self.shape.clone()))
    }

    fn bwd(&self, x: &Tensor, scale1: &Tensor, _shift: &Tensor, _res: &Tensor, g: &Tensor) -> Result<(Option<Tensor>, Option<Tensor>, Option<Tensor>)> {
        let (bn, p, d) = (self.b, self.p, self.d);
        let g = g.contiguous()?;
        let (x_, s_, g_) = (View::new(x)?, View::new(scale1)?, View::new(&g)?);
        let (xv, sc, g) = (x_.s(), s_.s(), g_.s());
        let mut gx = vec![0f32; bn * p * d];
        let mut gsc = vec![0f32; bn * d];
        let mut gsh = vec![0f32; bn * d];
        let mut n = vec![0f32; d];
        let mut gn = vec![0f32; d];
        for b in 0..bn {
            for r in 0..p {
                let o = (b * p + r) * d;
                let xr = &xv[o..o + d];
                let (mean, rstd) = row_stats(xr);
                let gr = &g[o..o + d];
                let (mut s1, mut s2) = (0f32, 0f32);
                for c in 0..d {
                    n[c] = (xr[c] - mean) * rstd;
                    gsh[b * d + c] += gr[c];
                    gsc[b * d + c] += gr[c] * n[c];
                    gn[c] = gr[c] * sc[b * d + c];
                    s1 += gn[c];
                    s2 += gn[c] * n[c];
                }
                let (m1, m2) = (s1 / d as f32, s2 / d as f32);
                for c in 0..d {
                    gx[o + c] = rstd * (gn[c] - m1 - n[c] * m2);
                }
            }
        }
        let dev = g_device(x);
        Ok((
            Some(Tensor::from_vec(gx, self.shape.clone(), &dev)?),
            Some(Tensor::from_vec(gsc, (bn, d), &dev)?),
            Some(Tensor::from_vec(gsh, (bn, d), &dev)?),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::functional::{gelu, layer_norm, masked_softmax};
    use candle_core::{DType, Device, Var};

    fn close(a: &Tensor, b: &Tensor, tol: f32) {
        let d = (a - b).unwrap().abs().unwrap().flatten_all().unwrap().max(0).unwrap().to_scalar::<f32>().unwrap();
        let s = b.abs().unwrap().flatten_all().unwrap().max(0).unwrap().to_scalar::<f32>().unwrap().max(1.0);
        assert!(d <= tol * s, "max diff {d} (scale {s})");
    }

    /// Value and gradients of `f_fused` and `f_ref` agree for the same inputs and a random
    /// linear functional of the output.
    fn same_fn_and_grads(inputs: &[Tensor], f_fused: &dyn Fn(&[Tensor]) -> Tensor, f_ref: &dyn Fn(&[Tensor]) -> Tensor, with_grad: &[bool]) {
        let vars: Vec<Var> = inputs.iter().map(|t| Var::from_tensor(t).unwrap()).collect();
        let ts: Vec<Tensor> = vars.iter().map(|v| v.as_tensor().clone()).collect();
        let a = f_fused(&ts);
        let b = f_ref(&ts);
        close(&a, &b, 1e-5);
        let wgt = Tensor::randn(0f32, 1.0, a.shape(), &Device::Cpu).unwrap();
        let ga = (a * &wgt).unwrap().sum_all().unwrap().backward().unwrap();
        let gb = (b * &wgt).unwrap().sum_all().unwrap().backward().unwrap();
        for (i, t) in ts.iter().enumerate() {
            if with_grad[i] {
                close(ga.get(t).expect("fused grad"), gb.get(t).expect("reference grad"), 1e-4);
            }
        }
    }

    #[test]
    fn edge_scores_match_composite() {
        let dev = Device::Cpu;
        let (b, m, w) = (2, 3, 4);
        let inputs = [
            Tensor::randn(0f32, 1.0, (b, m, w), &dev).unwrap(),
            Tensor::randn(0f32, 1.0, (b, m, w), &dev).unwrap(),
            Tensor::randn(0f32, 1.0, (b, m, m, 2 * w), &dev).unwrap(),
        ];
        let reference = |t: &[Tensor]| {
            let s = (t[0].unsqueeze(2).unwrap().broadcast_mul(&t[1].unsqueeze(1).unwrap()).unwrap() * 0.5).unwrap();
            let em = t[2].narrow(3, 0, w).unwrap();
            let ea = t[2].narrow(3, w, w).unwrap();
            ((s * (em + 1.0).unwrap()).unwrap() + ea).unwrap()
        };
        same_fn_and_grads(&inputs, &|t| edge_scores(&t[0], &t[1], &t[2], 0.5).unwrap(), &reference, &[true, true, true]);
    }

    #[test]
    fn softmax_aggregate_matches_composite() {
        let dev = Device::Cpu;
        let (b, m, w) = (2, 4, 3);
        let mask = Tensor::new(&[[1f32, 1.0, 0.0, 1.0], [0.0, 1.0, 1.0, 1.0]], &dev).unwrap();
        let inputs = [Tensor::randn(0f32, 2.0, (b, m, m, w), &dev).unwrap(), Tensor::randn(0f32, 1.0, (b, m, w), &dev).unwrap(), mask];
        let reference = |t: &[Tensor]| {
            let a = masked_softmax(&t[0], 2, &t[2].unsqueeze(1).unwrap().unsqueeze(3).unwrap()).unwrap();
            a.broadcast_mul(&t[1].unsqueeze(1).unwrap()).unwrap().sum(2).unwrap()
        };
        same_fn_and_grads(&inputs, &|t| softmax_aggregate(&t[0], &t[1], &t[2]).unwrap(), &reference, &[true, true, false]);
        // All nodes masked: zero output.
        let none = Tensor::zeros((1, 2), DType::F32, &dev).unwrap();
        let s = Tensor::randn(0f32, 1.0, (1, 2, 2, 3), &dev).unwrap();
        let v = Tensor::randn(0f32, 1.0, (1, 2, 3), &dev).unwrap();
        let o = softmax_aggregate(&s, &v, &none).unwrap().flatten_all().unwrap().to_vec1::<f32>().unwrap();
        assert!(o.iter().all(|&x| x == 0.0));
    }

    #[test]
    fn linear_matches_matmul() {
        let dev = Device::Cpu;
        let inputs = [
            Tensor::randn(0f32, 1.0, (2, 3, 4, 5), &dev).unwrap(),
            Tensor::randn(0f32, 1.0, (6, 5), &dev).unwrap(),
            Tensor::randn(0f32, 1.0, 6, &dev).unwrap(),
        ];
        let reference = |t: &[Tensor]| {
            t[0].reshape((24, 5)).unwrap().matmul(&t[1].t().unwrap()).unwrap().broadcast_add(&t[2]).unwrap().reshape((2, 3, 4, 6)).unwrap()
        };
        same_fn_and_grads(&inputs, &|t| linear(&t[0], &t[1], Some(&t[2])).unwrap(), &reference, &[true, true, true]);
        let nb = linear(&inputs[0], &inputs[1], None).unwrap();
        let r = inputs[0].reshape((24, 5)).unwrap().matmul(&inputs[1].t().unwrap()).unwrap().reshape((2, 3, 4, 6)).unwrap();
        close(&nb, &r, 1e-5);
    }

    #[test]
    fn add_bias_matches_broadcast_add() {
        let dev = Device::Cpu;
        let inputs = [Tensor::randn(0f32, 1.0, (7, 5), &dev).unwrap(), Tensor::randn(0f32, 1.0, 5, &dev).unwrap()];
        same_fn_and_grads(&inputs, &|t| add_bias(&t[0], &t[1]).unwrap(), &|t| t[0].broadcast_add(&t[1]).unwrap(), &[true, true]);
    }

    #[test]
    fn geglu_matches_composite() {
        let dev = Device::Cpu;
        let inputs = [Tensor::randn(0f32, 2.0, (2, 5, 6), &dev).unwrap()];
        let reference = |t: &[Tensor]| (t[0].narrow(2, 0, 3).unwrap() * gelu(&t[0].narrow(2, 3, 3).unwrap()).unwrap()).unwrap();
        same_fn_and_grads(&inputs, &|t| geglu(&t[0]).unwrap(), &reference, &[true]);
    }

    #[test]
    fn ada_layer_norm_matches_composite() {
        let dev = Device::Cpu;
        let inputs = [
            (Tensor::randn(0f32, 2.0, (2, 5, 6), &dev).unwrap() + 1.0).unwrap(),
            Tensor::randn(1f32, 0.5, (2, 6), &dev).unwrap(),
            Tensor::randn(0f32, 0.5, (2, 6), &dev).unwrap(),
        ];
        let reference = |t: &[Tensor]| {
            layer_norm(&t[0]).unwrap().broadcast_mul(&t[1].unsqueeze(1).unwrap()).unwrap().broadcast_add(&t[2].unsqueeze(1).unwrap()).unwrap()
        };
        same_fn_and_grads(&inputs, &|t| ada_layer_norm(&t[0], &t[1], &t[2]).unwrap(), &reference, &[true, true, true]);
    }
}
