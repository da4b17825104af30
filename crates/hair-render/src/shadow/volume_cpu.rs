//! CPU model of the density-volume shadows ([`super::OsmMethod::Volume`]): the compute splat
//! (`osm_volume_splat.comp`), the front-to-back sum (`osm_volume_prefix.comp`) and the look-up
//! (`osm_lookup.glsl`'s `osm_volume_opacity`), in the same f32 operations.
//!
//! Why a volume. The seed's build rasterises every segment as a 1-texel line into every plane
//! behind it (16 planes a pass, one pass per 16): the cost grows with fragments times planes,
//! the deposit is nearest-texel and nearest-plane, and a plane spacing that holds many strands
//! (a dense groom under opaque-fibre extinction) turns the slab structure into bands. The volume
//! instead walks each segment in steps of at most one texel and one slab, and adds each step's
//! chord mass to its texel and the two slabs around it with linear weights (a box one slab deep
//! centred on the step): the deposit no longer depends on where a strand sits inside its slab,
//! which is what draws bands, and the cost follows the segments. Across the light the deposit is
//! the texel, as a fragment's: a bilinear (2 x 2 texel) footprint measured the same per-vertex
//! error on the draped grooms (RMS 0.1213 against 0.1212 at 64 slabs, 256 texels) at 4x the
//! atomics, 78 against 44 ms of frame wall time on Sintel at 256 x 32 on lavapipe.
//!
//! Splat. Segment `a..b` (the line-list pairs of [`super::Strands`]) is cut into `steps =
//! ceil(max |delta| in texels, texels, slabs)` (1..=[`MAX_SPLAT_STEPS`]) equal pieces; the
//! piece's midpoint `p` is projected (`x = u R`, `y = v R`, `z = depth01 N - 1/2`) and its chord
//! mass `pi r^2 (L / steps) / (texel_m^2 cos_ray)` (metres of chord, as a fragment of the seed's
//! build carries) goes to texel `(floor(x), floor(y))` (dropped outside the map: zero opacity
//! outside, as the maps' border) and slabs `floor(z) + {0, 1}` with weights `1 - fract(z)`,
//! `fract(z)` (clamped to `0..N`: in front of the sphere counts as its first slab, behind as its
//! last).
//! Masses are added as fixed-point integers ([`VOLUME_UNITS_PER_M`] per metre, rounded per
//! deposit), so the GPU's atomic sums are exact and independent of order.
//!
//! Sum and look-up. Layer `k` holds, per texel, the mass of slabs `0..=k` in f32 (each slab's
//! integer converted, scaled and added in order): the opacity in front of the plane at
//! `depth01 = (k + 1) / N`, exactly what the seed's uniform plane `k` holds. The look-up is the
//! seed's for uniform planes: bilinear in each layer, linear between the two planes around the
//! biased depth, an implicit zero plane at 0, clamped at the last.

use glam::Vec3;

use super::osm_cpu::{bilinear_taps, map_coords, MapCoords, OccluderMap};
use super::{LightProjection, OsmMethod, OsmParams, ShadowError, Strands};

/// Fixed-point units per metre of chord in the splat's integer sums: 1 nm, so a deposit rounds
/// by at most `0.5e-9 m` (an optical depth of `1e-6` at 2122 /m) and a u32 voxel holds 4.29 m.
pub const VOLUME_UNITS_PER_M: f32 = 1.0e9;

/// Most pieces one segment is cut into (a segment longer than this many texels or slabs
/// deposits in longer steps; render-hair segments are a few texels).
pub const MAX_SPLAT_STEPS: u32 = 64;

/// A light-space density volume: per texel the cumulative layers of the splatted chord mass that
/// the look-up reads.
#[derive(Debug, Clone)]
pub struct DensityVolume {
    map_size: usize,
    slabs: usize,
    /// Opacity (metres of chord) in front of plane `k` per texel, slab-major (`[k][j][i]`, row 0
    /// at the top).
    layers: Vec<f32>,
    /// A deep volume's first hair depth per texel (+inf where none).
    first: Option<Vec<f32>>,
}

/// One deposit of the splat: the voxel (slab-major index) and its fixed-point mass.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Deposit {
    /// `k R^2 + j R + i`.
    pub voxel: usize,
    /// Mass in [`VOLUME_UNITS_PER_M`] units.
    pub units: u32,
}

/// Where a world point falls in the volume: `u R`, `v R` (the texel is their floor, as a
/// fragment's) and `depth01`, with the texel side and the ray's cosine there; `None` at or
/// behind a point light.
fn voxel_coords(params: &OsmParams, world: Vec3) -> Option<(Vec3, f32, f32)> {
    let frame = &params.frame;
    let clip = frame.view_proj * world.extend(1.0);
    if clip.w <= 0.0 {
        return None;
    }
    let view = frame.view.transform_point3(world);
    let depth_m = -view.z;
    let r = params.map_size as f32;
    let u = clip.x / clip.w * 0.5 + 0.5;
    let v = clip.y / clip.w * 0.5 + 0.5;
    let depth01 = (depth_m - frame.near_m) * (1.0 / (frame.far_m - frame.near_m));
    let texel_m = params.texel_m_at_zero_depth + params.texel_m_per_m_depth * depth_m;
    let cos_ray = match frame.projection {
        LightProjection::Orthographic => 1.0,
        LightProjection::Perspective => depth_m / view.length(),
    };
    Some((Vec3::new(u * r, v * r, depth01), texel_m, cos_ray))
}

/// One piece of a segment's walk: its texel (inside the map), `depth01` and chord mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplatStep {
    /// Texel column.
    pub i: usize,
    /// Texel row (0 at the top).
    pub j: usize,
    /// Light depth, `depth01`.
    pub depth01: f32,
    /// Chord mass, metres (as a seed fragment carries).
    pub mass_m: f32,
}

/// The walk of segment `a..b` (see the module docs): `ceil(max |delta|)` texels or slabs
/// equal pieces, each midpoint's texel, depth and mass; pieces outside the map are left out.
/// `slabs_per_depth01` is how many slabs one unit of `depth01` spans (`N`, or `N / span01` for
/// deep slabs), which sets the steps along the light.
fn walk_segment(
    params: &OsmParams,
    a: Vec3,
    b: Vec3,
    slabs_per_depth01: f32,
    mut step: impl FnMut(SplatStep),
) {
    let (Some((ca, _, _)), Some((cb, _, _))) = (voxel_coords(params, a), voxel_coords(params, b)) else {
        // A segment reaching to or behind a point light: the seed's lines clip there; the
        // volume drops it (no hair sits at the light).
        return;
    };
    let delta = (cb - ca).abs();
    let reach = delta.x.max(delta.y).max(delta.z * slabs_per_depth01);
    let steps = (reach.ceil() as u32).clamp(1, MAX_SPLAT_STEPS);
    let piece_m = (b - a).length() / steps as f32;
    let r = params.map_size as f32;
    for s in 0..steps {
        let t = (s as f32 + 0.5) / steps as f32;
        let Some((c, texel_m, cos_ray)) = voxel_coords(params, a + (b - a) * t) else {
            continue;
        };
        let (x, y) = (c.x.floor(), c.y.floor());
        if x < 0.0 || y < 0.0 || x >= r || y >= r {
            continue;
        }
        step(SplatStep {
            i: x as usize,
            j: y as usize,
            depth01: c.z,
            mass_m: params.fragment_mass_m2 * piece_m / (texel_m * texel_m * cos_ray),
        });
    }
}

/// `(slabs per depth01, deep)` of a volume method.
fn slab_scale(params: &OsmParams) -> (f32, bool) {
    let n = params.planes.count() as f32;
    match params.method {
        OsmMethod::DeepVolume { .. } => (1.0 / params.deep_spacing01(), true),
        _ => (n, false),
    }
}

/// The deep volume's first hair depth per texel (row-major): the smallest `depth01` (floored
/// at 0) of any piece of the walk in it, +inf where none.
pub fn first_depths(strands: &Strands<'_>, params: &OsmParams) -> Vec<f32> {
    let r = params.map_size;
    let (per01, _) = slab_scale(params);
    let mut first = vec![f32::INFINITY; r * r];
    let positions = strands.positions();
    for s in 0..strands.segment_count() {
        let (a, b) = strands.segment_vertices(s);
        walk_segment(params, positions[a], positions[b], per01, |p| {
            let t = &mut first[p.j * r + p.i];
            *t = t.min(p.depth01.max(0.0));
        });
    }
    first
}

/// The deposits of segment `a..b` (see the module docs), in the order the shader makes them;
/// `first` the per-texel first depths of a deep volume ([`first_depths`]), `None` for uniform
/// slabs.
pub fn splat_segment(
    params: &OsmParams,
    a: Vec3,
    b: Vec3,
    first: Option<&[f32]>,
    mut deposit: impl FnMut(Deposit),
) {
    let r = params.map_size;
    let n = params.planes.count() as i64;
    let (per01, _) = slab_scale(params);
    walk_segment(params, a, b, per01, |p| {
        let z = match first {
            Some(f) => (p.depth01 - f[p.j * r + p.i]) * per01 - 0.5,
            None => p.depth01 * per01 - 0.5,
        };
        let base = z.floor();
        let fz = z - base;
        for dk in 0..2_i64 {
            let k = (base as i64 + dk).clamp(0, n - 1) as usize;
            let wz = if dk == 1 { fz } else { 1.0 - fz };
            let units = (p.mass_m * wz * VOLUME_UNITS_PER_M + 0.5) as u32;
            if units > 0 {
                deposit(Deposit {
                    voxel: (k * r + p.j) * r + p.i,
                    units,
                });
            }
        }
    });
}

impl DensityVolume {
    /// Splats every segment of `strands` and sums the layers. `params.method` must be
    /// [`OsmMethod::Volume`] or [`OsmMethod::DeepVolume`].
    pub fn build(strands: &Strands<'_>, params: &OsmParams) -> Result<Self, ShadowError> {
        if !params.method.is_volume() {
            return Err(ShadowError::BadParameter {
                name: "method",
                value: 0.0,
                reason: "a density volume needs OsmMethod::Volume parameters",
            });
        }
        let r = params.map_size;
        let n = params.planes.count();
        let mut units = vec![0_u32; r * r * n];
        let positions = strands.positions();
        let first = slab_scale(params).1.then(|| first_depths(strands, params));
        for s in 0..strands.segment_count() {
            let (a, b) = strands.segment_vertices(s);
            splat_segment(params, positions[a], positions[b], first.as_deref(), |d| {
                units[d.voxel] = units[d.voxel].wrapping_add(d.units);
            });
        }
        let layers = prefix_layers(&units, r, n);
        Ok(Self {
            map_size: r,
            slabs: n,
            layers,
            first,
        })
    }

    /// Texels per side.
    pub fn map_size(&self) -> usize {
        self.map_size
    }

    /// Slabs (and layers).
    pub fn slabs(&self) -> usize {
        self.slabs
    }

    /// The cumulative layers, slab-major: what the GPU's volume image holds (layer `k`, row-major,
    /// row 0 at the top).
    pub fn layers(&self) -> &[f32] {
        &self.layers
    }

    /// Layer `k` at texel `(i, j)`; 0 outside the map.
    pub fn layer_value(&self, i: i64, j: i64, k: usize) -> f32 {
        let r = self.map_size as i64;
        if i < 0 || j < 0 || i >= r || j >= r {
            return 0.0;
        }
        self.layers[(k * self.map_size + j as usize) * self.map_size + i as usize]
    }

    /// A deep volume's first hair depths (row-major, +inf where no hair): what the GPU copies
    /// into the first-depth map; `None` for uniform slabs.
    pub fn first_depths(&self) -> Option<&[f32]> {
        self.first.as_deref()
    }

    /// Opacity (metres of chord) at `coords`, as `osm_volume_opacity` (uniform slabs: the
    /// biased depth in plane units, the two planes around it bilinearly filtered and mixed) or
    /// `osm_deep_volume_opacity` (deep slabs: per bilinear tap, the depth behind that texel's
    /// first hair in slab units, its two layers mixed; a tap without hair adds nothing).
    pub fn lookup_opacity(&self, params: &OsmParams, coords: &MapCoords) -> f32 {
        let n = self.slabs as f32;
        let d = coords.depth01 - params.z_bias01;
        let taps = bilinear_taps(coords.uv, self.map_size);
        // Plane b (b >= 1) is layer b - 1; plane 0 holds nothing.
        let mix = |v: f32, value: &dyn Fn(usize) -> f32| -> f32 {
            let v = v.clamp(0.0, n);
            let b0 = v.floor();
            let f = v - b0;
            let b0 = b0 as usize;
            let c0 = if b0 >= 1 { value(b0 - 1) } else { 0.0 };
            let c1 = if b0 < self.slabs { value(b0) } else { c0 };
            c0 + (c1 - c0) * f
        };
        match &self.first {
            None => mix(d * n, &|k| {
                taps.iter()
                    .map(|&((i, j), w)| w * self.layer_value(i, j, k))
                    .sum()
            }),
            Some(first) => {
                let inv = 1.0 / params.deep_spacing01();
                let r = self.map_size as i64;
                taps.iter()
                    .map(|&((i, j), w)| {
                        if i < 0 || j < 0 || i >= r || j >= r {
                            return 0.0;
                        }
                        let z0 = first[(j * r + i) as usize];
                        if z0.is_infinite() {
                            return 0.0;
                        }
                        w * mix((d - z0) * inv, &|k| self.layer_value(i, j, k))
                    })
                    .sum()
            }
        }
    }

    /// Transmittance at `world`: `exp(-kappa * opacity)`, 0 behind the occluder, 1 where the
    /// volume does not reach (at or behind a point light).
    pub fn transmittance(&self, occluder: Option<&OccluderMap>, params: &OsmParams, world: Vec3) -> f32 {
        let Some(coords) = map_coords(params, world) else {
            return 1.0;
        };
        if let Some(occ) = occluder {
            let r = occ.map_size() as f32;
            let i = (coords.uv[0] * r).floor() as i64;
            let j = (coords.uv[1] * r).floor() as i64;
            if occ.occludes(i, j, coords.depth01 - params.z_bias01) {
                return 0.0;
            }
        }
        (-params.kappa_per_m * self.lookup_opacity(params, &coords)).exp()
    }
}

/// The front-to-back sums of `osm_volume_prefix.comp`: per texel, layer `k` = the f32 sum over
/// slabs `0..=k` of `float(units) * (1 / VOLUME_UNITS_PER_M)`, added in slab order.
pub fn prefix_layers(units: &[u32], map_size: usize, slabs: usize) -> Vec<f32> {
    let texels = map_size * map_size;
    let scale = 1.0 / VOLUME_UNITS_PER_M;
    let mut layers = vec![0.0_f32; texels * slabs];
    for t in 0..texels {
        let mut sum = 0.0_f32;
        for k in 0..slabs {
            sum += units[k * texels + t] as f32 * scale;
            layers[k * texels + t] = sum;
        }
    }
    layers
}
