// The 3D view: flat-shaded faces coloured on the GPU from a per-face scalar buffer and a
// colormap texture, an edge overlay, overlay lines (seed arrows, clashes), and a blit of the
// offscreen colour target into egui's pass. The colour lookup mirrors
// `colour::ColourScale::colour` (256 bins, nearest).

struct Uniforms {
    view_proj: mat4x4<f32>,
    // xyz: direction towards the light (world), w: ambient.
    light: vec4<f32>,
    // x: min, y: max, z: BFS step (faces with rank >= step are hidden), w: edge z-offset.
    range: vec4<f32>,
    // rgb + a = 1 when used.
    below: vec4<f32>,
    above: vec4<f32>,
    nan: vec4<f32>,
    edge_colour: vec4<f32>,
    // x: 1 when the blit target wants sRGB encoding done by the shader; y: 1 when `values`
    // holds four corner values per face (smooth colours), else one per face; z: the scale
    // (0 linear, 1 symmetric log, 2 histogram-equalised), w: the symmetric log's threshold.
    misc: vec4<f32>,
    // The equalised scale's 32 quantiles (`colour::EQUALISE_KNOTS`), four to a vector.
    knots: array<vec4<f32>, 8>,
};

// The bits of `flags` (render.rs `face_flag`, checked equal by a test).
const FLAG_SEED: u32 = 1u;
const FLAG_PICKED: u32 = 2u;
const FLAG_STENCIL: u32 = 4u;
const FLAG_UNRELIABLE: u32 = 16u;
const FLAG_REPAIRED: u32 = 32u;
const FLAG_FROM_NON_QUAD: u32 = 64u;

@group(0) @binding(0) var<uniform> u: Uniforms;
@group(0) @binding(1) var<storage, read> values: array<f32>;
@group(0) @binding(2) var<storage, read> flags: array<u32>;
@group(0) @binding(3) var cmap: texture_2d<f32>;
@group(0) @binding(4) var<storage, read> rank: array<u32>;

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(flat) face: u32,
    // The value to colour by, interpolated across the face (constant when flat).
    @location(2) value: f32,
};

@vertex
fn vs_mesh(
    @builtin(vertex_index) vertex: u32,
    @location(0) pos: vec3<f32>,
    @location(1) face: u32,
) -> MeshOut {
    var out: MeshOut;
    out.clip = u.view_proj * vec4<f32>(pos, 1.0);
    out.world = pos;
    out.face = face;
    // Mesh vertices are unwelded, four per face in corner order: vertex 4f + k is corner k.
    if (u.misc.y > 0.5) {
        out.value = values[vertex];
    } else {
        out.value = values[face];
    }
    return out;
}

// NaN by its bits: compilers may assume `v != v` is false.
fn is_nan(v: f32) -> bool {
    return (bitcast<u32>(v) & 0x7fffffffu) > 0x7f800000u;
}

fn knot(i: u32) -> f32 {
    return u.knots[i / 4u][i % 4u];
}

// Mirrors `colour::equalise`: the position of v among the 32 quantiles.
fn equalise(v: f32) -> f32 {
    let n = 31.0;
    let first = knot(0u);
    let last = knot(31u);
    if (!(last > first)) {
        if (v == first) {
            return 0.5;
        }
        return select(0.0, 1.0, v > first);
    }
    var below = 0u;
    var above = 0u;
    for (var i = 0u; i < 32u; i++) {
        below += u32(knot(i) <= v);
        above += u32(knot(i) < v);
    }
    if (below == 0u) {
        return 0.0;
    }
    if (above == 32u) {
        return 1.0;
    }
    if (below > above) {
        return f32(above + below - 1u) / 2.0 / n;
    }
    let i = below - 1u;
    return (f32(i) + (v - knot(i)) / (knot(above) - knot(i))) / n;
}

// The scale's measure of a value: itself, sign(v) ln(1 + |v| / threshold), or its place
// among the quantiles (mirrors `colour::ScaleMode::apply`).
fn measure(v: f32) -> f32 {
    if (u.misc.z > 1.5) {
        return equalise(v);
    }
    if (u.misc.z > 0.5) {
        return sign(v) * log(1.0 + abs(v) / u.misc.w);
    }
    return v;
}

fn lookup(v: f32) -> vec3<f32> {
    if (is_nan(v)) {
        return u.nan.rgb;
    }
    let lo = measure(u.range.x);
    let span = measure(u.range.y) - lo;
    var t = 0.5;
    if (span > 0.0) {
        t = (measure(v) - lo) / span;
    }
    if (t < 0.0 && u.below.a > 0.5) {
        return u.below.rgb;
    }
    if (t > 1.0 && u.above.a > 0.5) {
        return u.above.rgb;
    }
    let i = min(u32(clamp(t, 0.0, 1.0) * 256.0), 255u);
    return textureLoad(cmap, vec2<u32>(i, 0u), 0).rgb;
}

@fragment
fn fs_mesh(in: MeshOut) -> @location(0) vec4<f32> {
    let n = normalize(cross(dpdx(in.world), dpdy(in.world)));
    var c = lookup(in.value);
    if (f32(rank[in.face]) >= u.range.z) {
        c = vec3<f32>(0.82, 0.82, 0.80);
    }
    let f = flags[in.face];
    if ((f & FLAG_STENCIL) != 0u) {
        c = mix(c, vec3<f32>(0.1, 0.9, 0.2), 0.55);
    }
    if ((f & FLAG_SEED) != 0u) {
        c = mix(c, vec3<f32>(1.0, 0.0, 1.0), 0.7);
    }
    if ((f & FLAG_PICKED) != 0u) {
        c = mix(c, vec3<f32>(1.0, 1.0, 0.0), 0.7);
    }
    // Unreliable estimate: dark diagonal hatching over the colour, in screen space.
    if ((f & FLAG_UNRELIABLE) != 0u) {
        let d = u32(in.clip.x + in.clip.y) % 8u;
        if (d < 2u) {
            c = mix(c, vec3<f32>(0.05, 0.05, 0.05), 0.65);
        }
    }
    // A repair touched the face: a cyan tint.
    if ((f & FLAG_REPAIRED) != 0u) {
        c = mix(c, vec3<f32>(0.0, 0.85, 0.95), 0.6);
    }
    // Made from an unpaired triangle or n-gon: dark dots, in screen space.
    if ((f & FLAG_FROM_NON_QUAD) != 0u) {
        if (u32(in.clip.x) % 6u < 2u && u32(in.clip.y) % 6u < 2u) {
            c = vec3<f32>(0.05, 0.05, 0.05);
        }
    }
    // Two-sided headlight-style shading: ambient plus diffuse, so shape always shows.
    let diffuse = abs(dot(n, normalize(u.light.xyz)));
    let shade = u.light.w + (1.0 - u.light.w) * diffuse;
    return vec4<f32>(c * shade, 1.0);
}

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec4<f32>,
};

@vertex
fn vs_edges(@location(0) pos: vec3<f32>, @location(1) face: u32) -> LineOut {
    var out: LineOut;
    var clip = u.view_proj * vec4<f32>(pos, 1.0);
    // Pull the edges slightly towards the eye so they win the depth test on their faces.
    clip.z = clip.z - u.range.w * clip.w;
    out.clip = clip;
    out.colour = u.edge_colour;
    return out;
}

@vertex
fn vs_lines(@location(0) pos: vec3<f32>, @location(1) colour: vec4<f32>) -> LineOut {
    var out: LineOut;
    var clip = u.view_proj * vec4<f32>(pos, 1.0);
    clip.z = clip.z - 2.0 * u.range.w * clip.w;
    out.clip = clip;
    out.colour = colour;
    return out;
}

@fragment
fn fs_lines(in: LineOut) -> @location(0) vec4<f32> {
    return in.colour;
}

// Blit: a full-viewport triangle sampling the offscreen colour target.
@group(0) @binding(0) var blit_src: texture_2d<f32>;
@group(0) @binding(1) var<uniform> blit_u: vec4<f32>;

struct BlitOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_blit(@builtin(vertex_index) i: u32) -> BlitOut {
    var out: BlitOut;
    let x = f32((i << 1u) & 2u);
    let y = f32(i & 2u);
    out.clip = vec4<f32>(x * 2.0 - 1.0, 1.0 - y * 2.0, 0.0, 1.0);
    out.uv = vec2<f32>(x, y);
    return out;
}

fn encode_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

@fragment
fn fs_blit(in: BlitOut) -> @location(0) vec4<f32> {
    let size = textureDimensions(blit_src);
    let p = vec2<u32>(min(vec2<f32>(size) - 1.0, in.uv * vec2<f32>(size)));
    let c = textureLoad(blit_src, p, 0);
    if (blit_u.x > 0.5) {
        return vec4<f32>(encode_srgb(c.rgb), 1.0);
    }
    return vec4<f32>(c.rgb, 1.0);
}
