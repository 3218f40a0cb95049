//! AdamW whose moments can be saved and loaded, so a resumed run continues exactly where the
//! checkpoint left it (candle-nn's AdamW keeps its state private).

use std::collections::HashMap;
use std::path::Path;

use candle_core::backprop::GradStore;
use candle_core::{DType, Result, Tensor, Var};
use candle_nn::VarMap;

#[derive(Debug, Clone, Copy)]
pub struct AdamParams {
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
    pub weight_decay: f64,
    /// Gradients are scaled down when their global norm exceeds this.
    pub clip_norm: f64,
}

impl Default for AdamParams {
    fn default() -> Self {
        AdamParams { beta1: 0.9, beta2: 0.999, eps: 1e-8, weight_decay: 0.01, clip_norm: 1.0 }
    }
}

pub struct Adam {
    vars: Vec<(String, Var)>,
    m: Vec<Tensor>,
    v: Vec<Tensor>,
    /// Updates taken so far (for bias correction).
    pub t: usize,
    pub params: AdamParams,
}

impl Adam {
    /// Over every variable of `varmap`, in name order.
    pub fn new(varmap: &VarMap, params: AdamParams) -> Result<Adam> {
        let mut vars: Vec<(String, Var)> = varmap.data().lock().expect("varmap lock").iter().map(|(k, v)| (k.clone(), v.clone())).collect();
        vars.sort_by(|a, b| a.0.cmp(&b.0));
        let zeros = |v: &Var| v.as_tensor().zeros_like();
        let m = vars.iter().map(|(_, v)| zeros(v)).collect::<Result<Vec<_>>>()?;
        let v = vars.iter().map(|(_, v)| zeros(v)).collect::<Result<Vec<_>>>()?;
        Ok(Adam { vars, m, v, t: 0, params })
    }

    /// One update at learning rate `lr`; returns the gradient norm before clipping.
    pub fn step(&mut self, grads: &GradStore, lr: f64) -> Result<f32> {
        let mut sq = 0f32;
        for (_, var) in &self.vars {
            if let Some(g) = grads.get(var.as_tensor()) {
                sq += g.sqr()?.sum_all()?.to_scalar::<f32>()?;
            }
        }
        let norm = sq.sqrt();
        if !norm.is_finite() {
            candle_core::bail!("gradient norm is {norm}: the step is skipped");
        }
        let scale = if f64::from(norm) > self.params.clip_norm { self.params.clip_norm / f64::from(norm) } else { 1.0 };
        self.t += 1;
        let AdamParams { beta1: b1, beta2: b2, eps, weight_decay: wd, .. } = self.params;
        let c1 = 1.0 - b1.powi(self.t as i32);
        let c2 = 1.0 - b2.powi(self.t as i32);
        for (i, (_, var)) in self.vars.iter().enumerate() {
            let Some(g) = grads.get(var.as_tensor()) else { continue };
            let g = (g * scale)?;
            self.m[i] = ((&self.m[i] * b1)? + (&g * (1.0 - b1))?)?;
            self.v[i] = ((&self.v[i] * b2)? + (g.sqr()? * (1.0 - b2))?)?;
            let mhat = (&self.m[i] / c1)?;
            let vhat = (&self.v[i] / c2)?;
            let update = (mhat / (vhat.sqrt()? + eps)?)?;
            let w = var.as_tensor();
            let decayed = (w * (1.0 - lr * wd))?;
            var.set(&(decayed - (update * lr)?)?)?;
        }
        Ok(norm)
    }

    /// Saves the moments (f32) and the step count.
    pub fn save(&self, path: &Path) -> Result<()> {
        let mut map: HashMap<String, Tensor> = HashMap::new();
        for (i, (name, _)) in self.vars.iter().enumerate() {
            map.insert(format!("m.{name}"), self.m[i].clone());
            map.insert(format!("v.{name}"), self.v[i].clone());
        }
        map.insert("t".into(), Tensor::new(&[self.t as u32], &candle_core::Device::Cpu)?);
        let tmp = path.with_extension("safetensors.tmp");
        candle_core::safetensors::save(&map, &tmp)?;
        std::fs::rename(&tmp, path).map_err(|e| candle_core::Error::Msg(format!("{}: {e}", path.display())))
    }

    /// Loads moments saved by `save`; variables missing from the file keep zero moments.
    pub fn load(&mut self, path: &Path) -> Result<()> {
        let map = candle_core::safetensors::load(path, &candle_core::Device::Cpu)?;
        for (i, (name, var)) in self.vars.iter().enumerate() {
            for (prefix, slot) in [("m", &mut self.m[i]), ("v", &mut self.v[i])] {
                if let Some(t) = map.get(&format!("{prefix}.{name}")) {
                    if t.dims() != var.dims() {
                        candle_core::bail!("optimiser state {prefix}.{name} has shape {:?}, the model {:?}", t.dims(), var.dims());
                    }
                    *slot = t.to_dtype(DType::F32)?;
                }
            }
        }
        if let Some(t) = map.get("t") {
            self.t = t.to_vec1::<u32>()?.first().copied().unwrap_or(0) as usize;
        }
        Ok(())
    }
}

/// Linear warm-up to `peak`, then cosine decay to `peak * floor` at `total` steps (constant
/// after).
pub fn learning_rate(step: usize, peak: f64, warmup: usize, total: usize, floor: f64) -> f64 {
    if step < warmup {
        return peak * (step + 1) as f64 / warmup as f64;
    }
    let span = total.saturating_sub(warmup).max(1) as f64;
    let p = ((step - warmup) as f64 / span).min(1.0);
    peak * (floor + (1.0 - floor) * 0.5 * (1.0 + (std::f64::consts::PI * p).cos()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::Device;
    use candle_nn::{Init, VarBuilder};

    #[test]
    fn minimises_a_quadratic_and_resumes_bit_identically() {
        let dev = Device::Cpu;
        let target = Tensor::new(&[1.0f32, -2.0, 0.5], &dev).unwrap();
        let run = |steps: usize, resume: Option<&Path>, save: Option<&Path>, vm: &VarMap| -> Vec<f32> {
            let w = vm.data().lock().unwrap()["w"].clone();
            let mut opt = Adam::new(vm, AdamParams { weight_decay: 0.0, ..Default::default() }).unwrap();
            if let Some(p) = resume {
                opt.load(p).unwrap();
            }
            for _ in 0..steps {
                let loss = (w.as_tensor() - &target).unwrap().sqr().unwrap().sum_all().unwrap();
                opt.step(&loss.backward().unwrap(), 0.05).unwrap();
            }
            if let Some(p) = save {
                opt.save(p).unwrap();
            }
            w.as_tensor().to_vec1::<f32>().unwrap()
        };
        let make = || {
            let vm = VarMap::new();
            VarBuilder::from_varmap(&vm, DType::F32, &dev).get_with_hints(3, "w", Init::Const(0.0)).unwrap();
            vm
        };
        let dir = tempfile::tempdir().unwrap();
        let state = dir.path().join("opt.safetensors");
        let straight = run(200, None, None, &make());
        assert!(straight.iter().zip([1.0, -2.0, 0.5]).all(|(a, b)| (a - b).abs() < 0.05), "{straight:?}");
        let vm = make();
        run(120, None, Some(&state), &vm);
        let resumed = run(80, Some(&state), None, &vm);
        assert_eq!(resumed, straight, "save/load of the moments continues the same trajectory");
    }

    #[test]
    fn schedule_warms_up_then_decays_to_the_floor() {
        assert!((learning_rate(0, 1.0, 10, 110, 0.1) - 0.1).abs() < 1e-12);
        assert!((learning_rate(9, 1.0, 10, 110, 0.1) - 1.0).abs() < 1e-12);
        assert!((learning_rate(60, 1.0, 10, 110, 0.1) - 0.55).abs() < 1e-9);
        assert!((learning_rate(500, 1.0, 10, 110, 0.1) - 0.1).abs() < 1e-12);
    }
}
