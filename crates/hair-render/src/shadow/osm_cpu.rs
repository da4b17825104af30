//! CPU model of the GPU opacity shadow maps: the build pass (`osm_build.vert/.frag`), the
//! occluder pass (`osm_occluder.vert/.frag`) and the look-up (`osm_common.glsl`), in f32 with the
//! numbers of [`OsmParams`] (which [`super::OsmUniforms`] packs for the GPU).
//!
//! Build. Each segment is a line (indexed line list). The vertex stage computes the clip
//! position (z forced to `0.5 w`, so only `w > 0` clips), the linear `depth01`, and the
//! fragment opacity `alpha = pi r^2 / (slope * texel_m * cos_ray)`, metres of chord: the chord-area
//! `pi r^2` per metre of strand, times the strand length one fragment stands for (`texel_m /
//! slope`, `slope` = texels of major-axis travel per texel of strand length, floored at
//! [`super::MIN_TANGENT_TEXELS`]), spread over the texel's cross-section perpendicular to the ray
//! (`texel_m^2 * cos_ray`). Lines rasterise by [`OsmParams::line_rule`]: [`LineRule::MajorAxis`],
//! one fragment per major-axis pixel centre, half-open at the end vertex, row of the line's
//! crossing point (Bresenham-style; non-strict parallelograms); or [`LineRule::Rectangular`],
//! every pixel centre inside the 1-pixel-wide rectangle around the segment (strictLines, as
//! lavapipe does), with `slope` measured along the projected segment instead of its major axis.
//! Attributes are perspective-correct at the fragment centre's projection onto the line (for
//! rectangles, what the two triangles' plane equations give). Each fragment adds
//! `alpha * step(depth01, plane_k)` to slice `k`: f32 additive blending.
//!
//! The model keeps every fragment per texel rather than a dense R x R x N array, so one
//! rasterisation serves every slice count and the deep-opacity variant; the slice value of a texel
//! is the f32 sum of its fragments in rasterisation order, which is what blending produces (up to
//! the GPU's order). [`OpacityFragments::dense_layer_targets`] gives the 4 RGBA32F images for comparing
//! against a GPU read-back.
//!
//! Look-up. `depth01` of the point minus the z-bias, clamped to the last plane; hat weights
//! `w_k = clamp(1 - |d - plane_k| / spacing, 0, 1)` (so the two planes around `d` share the
//! weight linearly, an implicit zero-opacity plane sits at depth 0); each slice is sampled
//! bilinearly (texel centres at `(i + 0.5) / R`, clamp-to-border with zero opacity); opacity =
//! `sum_k w_k * slice_k`; `tau = exp(-kappa * opacity)`, times the occluder test.

use glam::{Vec3, Vec4};

use super::{
    BoundingSphere, LightProjection, LineRule, OsmMethod, OsmParams, ShadowError, Strands, MIN_TANGENT_TEXELS,
};

/// Output of the vertex stage of `osm_build.vert` for one hair vertex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BuildVertex {
    /// Light clip position (x, y, w as projected; z is `0.5 w` on the GPU and unused here).
    pub clip: Vec4,
    /// Linear normalised light depth.
    pub depth01: f32,
    /// Opacity one fragment adds, metres of chord.
    pub opacity_m: f32,
}

/// The vertex stage: clip position, `depth01` and per-fragment opacity of a vertex at `position`
/// with unit `tangent`.
pub fn build_vertex(params: &OsmParams, position: Vec3, tangent: Vec3) -> BuildVertex {
    let frame = &params.frame;
    let clip = frame.view_proj * position.extend(1.0);
    let view = frame.view.transform_point3(position);
    let depth_m = -view.z;
    let depth01 = (depth_m - frame.near_m) * inv_depth_range(params);
    // As the shader: a zero tangent (degenerate hair) stays zero instead of NaN.
    let tangent = tangent.normalize_or_zero();
    let mut opacity_m = 0.0;
    if clip.w > 0.0 {
        let d_clip = frame.view_proj * tangent.extend(0.0);
        let d_ndc_x = (d_clip.x * clip.w - clip.x * d_clip.w) / (clip.w * clip.w);
        let d_ndc_y = (d_clip.y * clip.w - clip.y * d_clip.w) / (clip.w * clip.w);
        let ndc_per_m = match params.line_rule {
            LineRule::MajorAxis => d_ndc_x.abs().max(d_ndc_y.abs()),
            LineRule::Rectangular => (d_ndc_x * d_ndc_x + d_ndc_y * d_ndc_y).sqrt(),
        };
        let texels_per_m = ndc_per_m * 0.5 * params.map_size as f32;
        let texel_m = params.texel_m_at_zero_depth + params.texel_m_per_m_depth * depth_m;
        let cos_ray = match frame.projection {
            LightProjection::Orthographic => 1.0,
            LightProjection::Perspective => depth_m / view.length(),
        };
        let slope = (texels_per_m * texel_m).max(MIN_TANGENT_TEXELS);
        opacity_m = params.fragment_mass_m2 / (slope * texel_m * cos_ray);
    }
    BuildVertex {
        clip,
        depth01,
        opacity_m,
    }
}

/// Every fragment the build pass produced, grouped per texel (row-major, row 0 at the top).
#[derive(Debug, Clone)]
pub struct OpacityFragments {
    map_size: usize,
    offsets: Vec<u32>,
    depth01: Vec<f32>,
    opacity_m: Vec<f32>,
}

/// Smallest clip w kept: the GPU clips at `z = 0.5 w >= 0`; a hair of zero light depth would
/// project to infinity, so the model clips a hair's breadth in front of the light.
const MIN_CLIP_W: f32 = 1e-7;

impl OpacityFragments {
    /// Rasterises the groom (`tangents` one unit vector per vertex, as in the vertex buffer).
    pub fn rasterize(
        strands: &Strands<'_>,
        tangents: &[Vec3],
        params: &OsmParams,
    ) -> Result<Self, ShadowError> {
        let positions = strands.positions();
        if tangents.len() != positions.len() {
            return Err(ShadowError::LengthMismatch {
                what: "tangents",
                expected: positions.len(),
                got: tangents.len(),
            });
        }
        let r = params.map_size;
        let vertices: Vec<BuildVertex> = positions
            .iter()
            .zip(tangents)
            .map(|(&p, &t)| build_vertex(params, p, t))
            .collect();
        let mut raw: Vec<(u32, f32, f32)> = Vec::new();
        for s in 0..strands.segment_count() {
            let (a, b) = strands.segment_vertices(s);
            rasterize_line(
                vertices[a],
                vertices[b],
                r,
                params.line_rule,
                |texel, depth01, opacity_m| {
                    raw.push((texel, depth01, opacity_m));
                },
            );
        }
        // Group per texel, keeping rasterisation order inside a texel (stable counting sort).
        let mut offsets = vec![0_u32; r * r + 1];
        for &(t, _, _) in &raw {
            offsets[t as usize + 1] += 1;
        }
        for i in 0..r * r {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut depth01 = vec![0.0; raw.len()];
        let mut opacity_m = vec![0.0; raw.len()];
        for &(t, d, o) in &raw {
            let slot = fill[t as usize] as usize;
            depth01[slot] = d;
            opacity_m[slot] = o;
            fill[t as usize] += 1;
        }
        Ok(Self {
            map_size: r,
            offsets,
            depth01,
            opacity_m,
        })
    }

    /// Map side, texels.
    pub fn map_size(&self) -> usize {
        self.map_size
    }

    /// Number of fragments.
    pub fn fragment_count(&self) -> usize {
        self.depth01.len()
    }

    fn texel(&self, i: i64, j: i64) -> Option<std::ops::Range<usize>> {
        let r = self.map_size as i64;
        if i < 0 || j < 0 || i >= r || j >= r {
            return None;
        }
        let t = (j * r + i) as usize;
        Some(self.offsets[t] as usize..self.offsets[t + 1] as usize)
    }

    /// Value of the slice at `plane01` in texel `(i, j)`: the f32 sum of `alpha * step(z, plane)`
    /// over its fragments. Outside the map: 0 (the border colour).
    pub fn slice_value(&self, i: i64, j: i64, plane01: f32) -> f32 {
        self.texel(i, j).map_or(0.0, |range| {
            range
                .filter(|&f| self.depth01[f] <= plane01)
                .map(|f| self.opacity_m[f])
                .sum()
        })
    }

    /// First hair depth in texel `(i, j)` (the deep-opacity-map depth pre-pass); `None` if empty.
    pub fn first_depth01(&self, i: i64, j: i64) -> Option<f32> {
        self.texel(i, j)
            .and_then(|range| self.depth01[range].iter().copied().reduce(f32::min))
    }

    /// Total opacity of texel `(i, j)` (every fragment), metres of chord.
    pub fn total_opacity(&self, i: i64, j: i64) -> f32 {
        self.texel(i, j)
            .map_or(0.0, |range| self.opacity_m[range].iter().sum())
    }

    /// The 4 RGBA32F build targets of build layer `layer` as the GPU build writes them for
    /// `params` (uniform or deep planes, [`build_plane01`]), row-major, row 0 at the top.
    pub fn dense_layer_targets(&self, params: &OsmParams, layer: usize) -> [Vec<[f32; 4]>; 4] {
        let r = self.map_size as i64;
        std::array::from_fn(|target| {
            let mut image = Vec::with_capacity((r * r) as usize);
            for j in 0..r {
                for i in 0..r {
                    let z0 = self.first_depth01(i, j).unwrap_or(f32::INFINITY);
                    image.push(std::array::from_fn(|c| {
                        let k = super::GPU_SLICES_PER_PASS * layer + 4 * target + c;
                        self.slice_value(i, j, build_plane01(params, k, z0))
                    }));
                }
            }
            image
        })
    }

    /// The deep maps' first-depth pre-pass: the smallest fragment `depth01` per texel, +inf
    /// where there is none (its clear value), row-major, row 0 at the top.
    pub fn dense_first_depth(&self) -> Vec<f32> {
        let r = self.map_size as i64;
        (0..r)
            .flat_map(|j| (0..r).map(move |i| (i, j)))
            .map(|(i, j)| self.first_depth01(i, j).unwrap_or(f32::INFINITY))
            .collect()
    }
}

/// The plane the GPU build gives slot `k` in a texel whose first hair depth is `z0`
/// ([`super::uniforms::build_plane_offset01`], behind `z0` for deep planes).
pub fn build_plane01(params: &OsmParams, k: usize, z0: f32) -> f32 {
    let offset = super::uniforms::build_plane_offset01(
        params.planes.count(),
        params.planes.spacing01,
        params.deep_spacing01(),
        k,
    );
    match params.method {
        OsmMethod::Deep { .. } if offset != super::UNUSED_PLANE01 => z0 + offset,
        _ => offset,
    }
}

/// Rasterises one line the way the GPU does under `rule`; calls `emit(texel, depth01, opacity_m)`.
fn rasterize_line(
    a: BuildVertex,
    b: BuildVertex,
    map_size: usize,
    rule: LineRule,
    mut emit: impl FnMut(u32, f32, f32),
) {
    // Clip to w >= MIN_CLIP_W, interpolating attributes linearly in clip space.
    let (mut a, mut b) = (a, b);
    if a.clip.w < MIN_CLIP_W && b.clip.w < MIN_CLIP_W {
        return;
    }
    let clip_to = |inside: BuildVertex, outside: BuildVertex| {
        let t = (MIN_CLIP_W - inside.clip.w) / (outside.clip.w - inside.clip.w);
        BuildVertex {
            clip: inside.clip.lerp(outside.clip, t),
            depth01: inside.depth01 + (outside.depth01 - inside.depth01) * t,
            opacity_m: inside.opacity_m + (outside.opacity_m - inside.opacity_m) * t,
        }
    };
    if a.clip.w < MIN_CLIP_W {
        a = clip_to(b, a);
    } else if b.clip.w < MIN_CLIP_W {
        b = clip_to(a, b);
    }
    let size = map_size as f32;
    let screen = |v: &BuildVertex| {
        (
            (v.clip.x / v.clip.w * 0.5 + 0.5) * size,
            (v.clip.y / v.clip.w * 0.5 + 0.5) * size,
        )
    };
    let (x0, y0) = screen(&a);
    let (x1, y1) = screen(&b);
    let (dx, dy) = (x1 - x0, y1 - y0);
    let len2 = dx * dx + dy * dy;
    if len2.is_nan() || len2 <= 0.0 || !len2.is_finite() {
        return;
    }
    // Attribute parameter of a fragment centre: its projection onto the line, then
    // perspective-corrected with the endpoints' w.
    let attributes = |px: f32, py: f32| {
        let u = (((px + 0.5 - x0) * dx + (py + 0.5 - y0) * dy) / len2).clamp(0.0, 1.0);
        let t = (u / b.clip.w) / ((1.0 - u) / a.clip.w + u / b.clip.w);
        (
            a.depth01 + (b.depth01 - a.depth01) * t,
            a.opacity_m + (b.opacity_m - a.opacity_m) * t,
        )
    };
    if rule == LineRule::Rectangular {
        // Pixel centres inside the rectangle of half-width 0.5 around the segment, no end caps
        // (Vulkan's strictLines rule); along the line half-open, across it closed.
        let len = len2.sqrt();
        let (hx, hy) = (0.5 * dy.abs() / len, 0.5 * dx.abs() / len);
        let i0 = (x0.min(x1) - hx - 0.5).floor().max(0.0);
        let i1 = (x0.max(x1) + hx - 0.5).ceil().min(size - 1.0);
        let j0 = (y0.min(y1) - hy - 0.5).floor().max(0.0);
        let j1 = (y0.max(y1) + hy - 0.5).ceil().min(size - 1.0);
        let mut py = j0;
        while py <= j1 {
            let mut px = i0;
            while px <= i1 {
                let (cx, cy) = (px + 0.5 - x0, py + 0.5 - y0);
                let along = (cx * dx + cy * dy) / len2;
                let across = (cx * dy - cy * dx).abs() / len;
                if (0.0..1.0).contains(&along) && across <= 0.5 {
                    let (depth01, opacity_m) = attributes(px, py);
                    emit((py as usize * map_size + px as usize) as u32, depth01, opacity_m);
                }
                px += 1.0;
            }
            py += 1.0;
        }
        return;
    }
    let x_major = dx.abs() >= dy.abs();
    // Major-axis pixel centres c + 0.5 in [start, end) along the direction of travel.
    let (m0, m1, n0, dn_dm) = if x_major {
        (x0, x1, y0, dy / dx)
    } else {
        (y0, y1, x0, dx / dy)
    };
    let (first, last) = if m1 > m0 {
        ((m0 - 0.5).ceil(), (m1 - 0.5).ceil() - 1.0)
    } else {
        ((m1 - 0.5).floor() + 1.0, (m0 - 0.5).floor())
    };
    // Only pixels on the map: the rest are clipped by the viewport.
    let first = first.max(0.0);
    let last = last.min(size - 1.0);
    let mut m = first;
    while m <= last {
        let centre_m = m + 0.5;
        let n = n0 + (centre_m - m0) * dn_dm;
        let n_pixel = n.floor();
        if n_pixel >= 0.0 && n_pixel < size {
            let (px, py) = if x_major { (m, n_pixel) } else { (n_pixel, m) };
            let (depth01, opacity_m) = attributes(px, py);
            emit((py as usize * map_size + px as usize) as u32, depth01, opacity_m);
        }
        m += 1.0;
    }
}

/// The occluder pass: per texel the smallest `depth01` of opaque geometry (cleared to +inf).
#[derive(Debug, Clone)]
pub struct OccluderMap {
    map_size: usize,
    depth01: Vec<f32>,
}

impl OccluderMap {
    /// A map with no occluder.
    pub fn empty(map_size: usize) -> Self {
        Self {
            map_size,
            depth01: vec![f32::INFINITY; map_size * map_size],
        }
    }

    /// Model of drawing a finely tessellated opaque sphere (the head) into the occluder target:
    /// the first hit of each texel-centre ray from the light.
    pub fn from_sphere(sphere: &BoundingSphere, params: &OsmParams) -> Self {
        let frame = &params.frame;
        let r = params.map_size;
        let c = frame.view.transform_point3(sphere.center);
        let rad = sphere.radius_m;
        let mut map = Self::empty(r);
        for j in 0..r {
            for i in 0..r {
                let ndc_x = (i as f32 + 0.5) / r as f32 * 2.0 - 1.0;
                let ndc_y = (j as f32 + 0.5) / r as f32 * 2.0 - 1.0;
                // Vulkan y down: light-view y = -ndc_y * extent.
                let hit_depth_m = match frame.projection {
                    LightProjection::Orthographic => {
                        let (x, y) = (ndc_x * frame.half_extent, -ndc_y * frame.half_extent);
                        let rho2 = (x - c.x).powi(2) + (y - c.y).powi(2);
                        (rho2 < rad * rad).then(|| -c.z - (rad * rad - rho2).sqrt())
                    }
                    LightProjection::Perspective => {
                        // Points D * dir for light depth D.
                        let dir = Vec3::new(ndc_x * frame.half_extent, -ndc_y * frame.half_extent, -1.0);
                        let qa = dir.length_squared();
                        let half_b = -dir.dot(c);
                        let qc = c.length_squared() - rad * rad;
                        let disc = half_b * half_b - qa * qc;
                        (disc > 0.0).then(|| {
                            let near = (-half_b - disc.sqrt()) / qa;
                            let far = (-half_b + disc.sqrt()) / qa;
                            if near > 0.0 {
                                near
                            } else {
                                far
                            }
                        })
                    }
                };
                if let Some(d) =
                    hit_depth_m.filter(|d| *d > 0.0 || frame.projection == LightProjection::Orthographic)
                {
                    map.depth01[j * r + i] = (d - frame.near_m) / (frame.far_m - frame.near_m);
                }
            }
        }
        map
    }

    /// Texels per side.
    pub fn map_size(&self) -> usize {
        self.map_size
    }

    /// Whether a point at `depth01` (already z-biased) in texel `(i, j)` is behind the occluder.
    pub fn occludes(&self, i: i64, j: i64, depth01: f32) -> bool {
        let r = self.map_size as i64;
        if i < 0 || j < 0 || i >= r || j >= r {
            return false;
        }
        depth01 > self.depth01[(j * r + i) as usize]
    }
}

/// How the look-up turns the maps into opacity at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lookup {
    /// The seed's look-up: linear interpolation between the two planes around the point.
    Interpolated,
    /// Only the plane in front of the point (closer to the light); 0 before the first plane.
    FrontPlane,
    /// Only the plane behind the point.
    BackPlane,
    /// No slicing at all: every fragment in front of the point (the limit of infinite slices).
    Unsliced,
    /// Deep opacity maps (Yuksel & Keyser 2008): per texel the planes start at the first hair
    /// depth `z0` (depth pre-pass) and sit at `z0 + (k + 1) * span01 / N`; the last layer also
    /// takes everything behind it.
    Deep {
        /// Depth (`depth01` units) the layers cover behind `z0`.
        span01: f32,
    },
}

impl Lookup {
    /// The look-up that mirrors the GPU's for `params` (the seed's interpolation for uniform
    /// planes, deep for deep planes).
    pub fn mirroring(params: &OsmParams) -> Self {
        match params.method {
            OsmMethod::Uniform | OsmMethod::Volume => Self::Interpolated,
            OsmMethod::Deep { span01 } | OsmMethod::DeepVolume { span01 } => Self::Deep { span01 },
        }
    }
}

/// Where a world point falls in the maps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapCoords {
    /// Texture coordinates (0..1 across the map, v down).
    pub uv: [f32; 2],
    /// Linear normalised light depth, not yet biased.
    pub depth01: f32,
}

/// The look-up coordinates of `world`, `None` at or behind a point light (not covered).
pub fn map_coords(params: &OsmParams, world: Vec3) -> Option<MapCoords> {
    let frame = &params.frame;
    let clip = frame.view_proj * world.extend(1.0);
    if clip.w <= 0.0 {
        return None;
    }
    let depth_m = -frame.view.transform_point3(world).z;
    Some(MapCoords {
        uv: [clip.x / clip.w * 0.5 + 0.5, clip.y / clip.w * 0.5 + 0.5],
        depth01: (depth_m - frame.near_m) * inv_depth_range(params),
    })
}

/// `OsmUniforms::inv_depth_range_per_m`, computed the same way.
fn inv_depth_range(params: &OsmParams) -> f32 {
    1.0 / (params.frame.far_m - params.frame.near_m)
}

/// Hat weight of plane `plane01` at depth `d` for planes `spacing01` apart.
fn hat(d: f32, plane01: f32, inv_spacing01: f32) -> f32 {
    (1.0 - (d - plane01).abs() * inv_spacing01).clamp(0.0, 1.0)
}

/// Bilinear taps at `uv`: `((i, j), weight)` for the 4 texels around it.
pub(crate) fn bilinear_taps(uv: [f32; 2], map_size: usize) -> [((i64, i64), f32); 4] {
    let x = uv[0] * map_size as f32 - 0.5;
    let y = uv[1] * map_size as f32 - 0.5;
    let (i0, j0) = (x.floor(), y.floor());
    let (fx, fy) = (x - i0, y - j0);
    let (i0, j0) = (i0 as i64, j0 as i64);
    [
        ((i0, j0), (1.0 - fx) * (1.0 - fy)),
        ((i0 + 1, j0), fx * (1.0 - fy)),
        ((i0, j0 + 1), (1.0 - fx) * fy),
        ((i0 + 1, j0 + 1), fx * fy),
    ]
}

/// Opacity (metres of chord) the maps give at `coords`.
pub fn lookup_opacity(
    maps: &OpacityFragments,
    params: &OsmParams,
    coords: &MapCoords,
    lookup: Lookup,
) -> f32 {
    let planes = &params.planes.depths01;
    let last = *planes.last().unwrap_or(&1.0);
    let inv_spacing = 1.0 / params.planes.spacing01;
    let d = (coords.depth01 - params.z_bias01).min(last);
    let taps = bilinear_taps(coords.uv, maps.map_size());
    let filtered = |plane01: f32| -> f32 {
        taps.iter()
            .map(|&((i, j), w)| w * maps.slice_value(i, j, plane01))
            .sum()
    };
    match lookup {
        Lookup::Interpolated => planes
            .iter()
            .map(|&p| (hat(d, p, inv_spacing), p))
            .filter(|(w, _)| *w > 0.0)
            .map(|(w, p)| w * filtered(p))
            .sum(),
        Lookup::FrontPlane => planes
            .iter()
            .rev()
            .find(|&&p| p <= d)
            .map_or(0.0, |&p| filtered(p)),
        Lookup::BackPlane => filtered(*planes.iter().find(|&&p| p >= d).unwrap_or(&last)),
        Lookup::Unsliced => filtered(coords.depth01 - params.z_bias01),
        Lookup::Deep { span01 } => {
            let n = planes.len();
            let spacing = span01 / n as f32;
            let d = coords.depth01 - params.z_bias01;
            taps.iter()
                .map(|&((i, j), w)| {
                    let Some(z0) = maps.first_depth01(i, j) else {
                        return 0.0;
                    };
                    let dc = d.min(z0 + n as f32 * spacing);
                    let per_texel: f32 = (0..n)
                        .map(|k| {
                            let plane = z0 + (k + 1) as f32 * spacing;
                            let weight = hat(dc, plane, 1.0 / spacing);
                            if weight <= 0.0 {
                                0.0
                            } else if k + 1 == n {
                                weight * maps.total_opacity(i, j)
                            } else {
                                weight * maps.slice_value(i, j, plane)
                            }
                        })
                        .sum();
                    w * per_texel
                })
                .sum()
        }
    }
}

/// Transmittance at `world`: `exp(-kappa * opacity)`, 0 behind the occluder, 1 where the maps do
/// not reach (at or behind a point light).
pub fn transmittance(
    maps: &OpacityFragments,
    occluder: Option<&OccluderMap>,
    params: &OsmParams,
    world: Vec3,
    lookup: Lookup,
) -> f32 {
    let Some(coords) = map_coords(params, world) else {
        return 1.0;
    };
    if let Some(occ) = occluder {
        let r = occ.map_size as f32;
        let i = (coords.uv[0] * r).floor() as i64;
        let j = (coords.uv[1] * r).floor() as i64;
        if occ.occludes(i, j, coords.depth01 - params.z_bias01) {
            return 0.0;
        }
    }
    (-params.kappa_per_m * lookup_opacity(maps, params, &coords, lookup)).exp()
}
