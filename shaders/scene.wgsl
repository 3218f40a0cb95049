// EditRoom scene shaders: furniture meshes, floor with grid and contact shadows, walls that
// fade, translucent category boxes, lines, and the shadow-map pass. Colours are linear; the
// render target is sRGB.

struct Frame {
    view_proj: mat4x4<f32>,
    light_view_proj: mat4x4<f32>,
    camera_pos: vec4<f32>,
    // xyz: unit vector toward the sun; w: 1 when shadows are on.
    light_dir: vec4<f32>,
    // x: style (0 shaded, 1 flat category colours); y: grid on; z: number of AO footprints.
    style: vec4<f32>,
    // Per floor-standing object, two vec4: (cx, cz, hx, hz), (cos yaw, sin yaw, 0, 0).
    ao: array<vec4<f32>, 96>,
};

struct Obj {
    model: mat4x4<f32>,
    normal_m: mat4x4<f32>,
    // rgb tint colour, a: tint strength (collisions).
    tint: vec4<f32>,
    // Category colour, linear (flat style, boxes); a: alpha for translucent draws.
    flat_color: vec4<f32>,
    // x: selected highlight; y: floor kind (1 room floor, 2 outside ground); z: wall alpha.
    params: vec4<f32>,
};

struct Mat {
    // Linear rgb, alpha.
    diffuse: vec4<f32>,
    // rgb specular colour, w shininess.
    specular: vec4<f32>,
    // x: 1 when textured.
    flags: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(1) @binding(0) var<uniform> obj: Obj;
@group(2) @binding(0) var<uniform> mat: Mat;
@group(2) @binding(1) var tex: texture_2d<f32>;
@group(2) @binding(2) var tex_sampler: sampler;
@group(3) @binding(0) var shadow_map: texture_depth_2d;
@group(3) @binding(1) var shadow_sampler: sampler_comparison;

struct VIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
};

struct VOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
};

@vertex
fn vs_main(v: VIn) -> VOut {
    var o: VOut;
    let w = obj.model * vec4<f32>(v.position, 1.0);
    o.world = w.xyz;
    o.clip = frame.view_proj * w;
    o.normal = normalize((obj.normal_m * vec4<f32>(v.normal, 0.0)).xyz);
    o.uv = v.uv;
    return o;
}

@vertex
fn vs_shadow(v: VIn) -> @builtin(position) vec4<f32> {
    return frame.light_view_proj * obj.model * vec4<f32>(v.position, 1.0);
}

fn shadow_factor(world: vec3<f32>, n: vec3<f32>) -> f32 {
    if (frame.light_dir.w < 0.5) {
        return 1.0;
    }
    // Normal offset against acne.
    let p = frame.light_view_proj * vec4<f32>(world + n * 0.015, 1.0);
    let ndc = p.xyz / p.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if (uv.x < 0.0 || uv.x > 1.0 || uv.y < 0.0 || uv.y > 1.0 || ndc.z > 1.0) {
        return 1.0;
    }
    // Four bilinear comparison taps (a 2×2 PCF each): soft enough, cheap on software rasterizers.
    let texel = 1.0 / vec2<f32>(textureDimensions(shadow_map));
    let z = ndc.z - 0.002;
    var sum = textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(-0.75, -0.75) * texel, z);
    sum = sum + textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(0.75, -0.75) * texel, z);
    sum = sum + textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(-0.75, 0.75) * texel, z);
    sum = sum + textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(0.75, 0.75) * texel, z);
    return sum * 0.25;
}

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    return pow(max(c, vec3<f32>(0.0)), vec3<f32>(2.2));
}

fn light(albedo: vec3<f32>, n_in: vec3<f32>, world: vec3<f32>, spec: vec3<f32>, shininess: f32, front: bool) -> vec3<f32> {
    var n = normalize(n_in);
    let v = normalize(frame.camera_pos.xyz - world);
    // Two-sided: library meshes are not consistently wound.
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    let l = normalize(frame.light_dir.xyz);
    let sh = shadow_factor(world, n);
    let ndl = max(dot(n, l), 0.0);
    let hemi = mix(vec3<f32>(0.18, 0.17, 0.16), vec3<f32>(0.42, 0.44, 0.48), n.y * 0.5 + 0.5);
    // A soft fill from the viewer so faces away from the sun still read.
    let fill = 0.22 * max(dot(n, v), 0.0);
    let h = normalize(l + v);
    let s = pow(max(dot(n, h), 0.0), max(shininess, 1.0)) * ndl * sh;
    return albedo * (hemi + vec3<f32>(fill) + vec3<f32>(1.0, 0.96, 0.9) * 0.95 * ndl * sh) + spec * s;
}

fn apply_object_effects(c: vec3<f32>, n: vec3<f32>, world: vec3<f32>) -> vec3<f32> {
    var col = mix(c, obj.tint.rgb, obj.tint.a);
    if (obj.params.x > 0.5) {
        let v = normalize(frame.camera_pos.xyz - world);
        let rim = pow(1.0 - abs(dot(normalize(n), v)), 2.0);
        col = col + vec3<f32>(1.0, 0.62, 0.12) * (0.18 + 0.9 * rim);
    }
    return col;
}

@fragment
fn fs_mesh(in: VOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    if (frame.style.x > 0.5) {
        // Alpha 1 but for a door or window faded with its cut-away wall.
        return vec4<f32>(obj.flat_color.rgb, obj.flat_color.a);
    }
    var albedo = mat.diffuse.rgb;
    var alpha = mat.diffuse.a;
    if (mat.flags.x > 0.5) {
        let t = textureSample(tex, tex_sampler, in.uv);
        albedo = albedo * t.rgb;
        alpha = alpha * t.a;
    }
    var c = light(albedo, in.normal, in.world, mat.specular.rgb, mat.specular.w, front);
    c = apply_object_effects(c, in.normal, in.world);
    return vec4<f32>(c, alpha * obj.flat_color.a);
}

fn grid_line(coord: vec2<f32>, spacing: f32) -> f32 {
    let g = coord / spacing;
    let d = abs(fract(g - 0.5) - 0.5) / max(fwidth(g), vec2<f32>(1e-4));
    return 1.0 - clamp(min(d.x, d.y), 0.0, 1.0);
}

fn rect_distance(p: vec2<f32>, i: i32) -> f32 {
    let a = frame.ao[2 * i];
    let b = frame.ao[2 * i + 1];
    let d = p - a.xy;
    // Into the object's frame (yaw turns local +z toward +x).
    let lx = b.x * d.x - b.y * d.y;
    let lz = b.y * d.x + b.x * d.y;
    let q = abs(vec2<f32>(lx, lz)) - a.zw;
    return length(max(q, vec2<f32>(0.0))) + min(max(q.x, q.y), 0.0);
}

@fragment
fn fs_floor(in: VOut) -> @location(0) vec4<f32> {
    let p = in.world.xz;
    if (frame.style.x > 0.5) {
        return vec4<f32>(0.5, 0.5, 0.5, 1.0);
    }
    // The floor's normal is +y: the lighting terms are constants but for the shadow.
    let base = vec3<f32>(0.604, 0.497, 0.386);
    let l = normalize(frame.light_dir.xyz);
    let v = normalize(frame.camera_pos.xyz - in.world);
    let sh = shadow_factor(in.world, vec3<f32>(0.0, 1.0, 0.0));
    var c = base * (vec3<f32>(0.42, 0.44, 0.48) + vec3<f32>(0.22 * max(v.y, 0.0)) + vec3<f32>(1.0, 0.96, 0.9) * 0.95 * max(l.y, 0.0) * sh);
    // Contact shadows: darken near the footprints of floor-standing objects.
    var occ = 1.0;
    let n = i32(frame.style.z);
    for (var i = 0; i < n; i = i + 1) {
        let d = rect_distance(p, i);
        occ = occ * (1.0 - 0.5 * (1.0 - smoothstep(0.0, 0.28, max(d, 0.0))));
    }
    c = c * occ;
    if (frame.style.y > 0.5) {
        let strength = 0.10 * grid_line(p, 0.5) + 0.22 * grid_line(p, 1.0);
        c = mix(c, vec3<f32>(0.05, 0.05, 0.06), strength);
    }
    return vec4<f32>(c, 1.0);
}

// The ground around the room: unlit, a faint grid.
@fragment
fn fs_ground(in: VOut) -> @location(0) vec4<f32> {
    if (frame.style.x > 0.5) {
        return vec4<f32>(0.16, 0.16, 0.17, 1.0);
    }
    var c = vec3<f32>(0.075, 0.08, 0.09);
    if (frame.style.y > 0.5) {
        c = mix(c, vec3<f32>(0.16, 0.17, 0.19), 0.5 * grid_line(in.world.xz, 1.0));
    }
    return vec4<f32>(c, 1.0);
}

@fragment
fn fs_wall(in: VOut) -> @location(0) vec4<f32> {
    if (frame.style.x > 0.5) {
        return vec4<f32>(0.85, 0.85, 0.85, 1.0);
    }
    let base = srgb_to_linear(vec3<f32>(0.93, 0.91, 0.87));
    let c = light(base, in.normal, in.world, vec3<f32>(0.02), 8.0, true);
    return vec4<f32>(c, obj.params.z);
}

@fragment
fn fs_ghost(in: VOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    let l = normalize(frame.light_dir.xyz);
    let k = 0.65 + 0.35 * max(dot(n, l), 0.0);
    return vec4<f32>(obj.flat_color.rgb * k, obj.flat_color.a);
}

struct LIn {
    @location(0) position: vec3<f32>,
    @location(1) color: vec4<f32>,
};

struct LOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_line(v: LIn) -> LOut {
    var o: LOut;
    o.clip = frame.view_proj * vec4<f32>(v.position, 1.0);
    // Pull lines slightly toward the camera so they win against the faces they outline.
    o.clip.z = o.clip.z - 0.0005 * o.clip.w;
    o.color = v.color;
    return o;
}

@fragment
fn fs_line(in: LOut) -> @location(0) vec4<f32> {
    return in.color;
}
