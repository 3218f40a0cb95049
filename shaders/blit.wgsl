// Draws the renderer's resolved image into egui's render pass (the callback's viewport).

@group(0) @binding(0) var src: texture_2d<f32>;
@group(0) @binding(1) var src_sampler: sampler;

struct VOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> VOut {
    // One triangle that covers the viewport.
    let x = f32((i << 1u) & 2u);
    let y = f32(i & 2u);
    var o: VOut;
    o.clip = vec4<f32>(x * 2.0 - 1.0, 1.0 - y * 2.0, 0.0, 1.0);
    o.uv = vec2<f32>(x, y);
    return o;
}

@fragment
fn fs_main(in: VOut) -> @location(0) vec4<f32> {
    return textureSample(src, src_sampler, in.uv);
}

// For a target that is not sRGB, when `src` is the renderer's image seen without its sRGB
// decode (its encoded bytes) and has the viewport's size: each pixel copied 1:1, with no
// filtering and no transfer function (a per-pixel sRGB encode cost a software rasterizer about
// a third of the frame).
@fragment
fn fs_copy(in: VOut) -> @location(0) vec4<f32> {
    let size = textureDimensions(src);
    let p = min(vec2<u32>(in.uv * vec2<f32>(size)), size - vec2<u32>(1u, 1u));
    return textureLoad(src, p, 0);
}
