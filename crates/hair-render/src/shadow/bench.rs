//! Shadow-map error benchmark: opacity-map variants against the exact reference on a test groom.

use glam::Vec3;

use super::osm_cpu::{transmittance, Lookup, OccluderMap, OpacityFragments};
use super::reference::{parallel_map, ray_line_profile, SegmentGrid};
use super::test_groom::{draped_sphere_groom, TestGroom};
use super::volume_cpu::DensityVolume;
use super::{
    error_stats, reference_grid, BoundingSphere, ErrorStats, Light, OsmMethod, OsmParams, OsmSettings,
    ReferenceSample, ShadowError, Strands,
};

/// Layer span of the deep-opacity-map rows, `depth01` units behind the first hair: half the
/// bounding sphere's depth, enough to hold the hair behind the first strand (on the default
/// groom a span of 0.25 lumps the hair below the crown into the last layer and loses to uniform
/// planes; 0.5 wins, see `nalu bench shadows`).
pub const DEEP_SPAN01: f32 = 0.5;

/// z-bias of the biased bench rows, metres: about 0.7 of a slice at 16 slices for the bench groom
/// (depth range 0.46 m), which keeps most of a strand's own mass out of its look-up.
pub const BENCH_Z_BIAS_M: f32 = 0.02;

/// One measured configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OsmErrorRow {
    /// `osm` (interpolated, the seed), `front`, `back` (single-plane look-ups), `deep` (deep
    /// opacity maps), `unsliced` (every fragment in front: infinite slices at this resolution).
    pub variant: &'static str,
    /// Slicing planes.
    pub slices: usize,
    /// Map side, texels; 0 for ideal resolution (the exact per-ray chords, sliced).
    pub map_size: usize,
    /// z-bias, metres.
    pub z_bias_m: f32,
    /// Error of tau against the reference.
    pub stats: ErrorStats,
}

/// A groom, a light, and the exact transmittance at every vertex, with kappa chosen so that
/// tau spans 0.1..1 (the 95th percentile of optical depth maps to tau = 0.1).
pub struct OsmErrorScene {
    /// The groom (the head is not drawn into these maps: the scene measures hair-on-hair error).
    pub groom: TestGroom,
    /// The light.
    pub light: Light,
    /// Bounding sphere of the groom.
    pub sphere: BoundingSphere,
    /// Exact reference per vertex.
    pub reference: Vec<ReferenceSample>,
    /// Extinction per metre.
    pub kappa_per_m: f32,
    tangents: Vec<Vec3>,
}

impl OsmErrorScene {
    /// The draped test groom of `hairs` x `vertices_per_hair` under `light`.
    pub fn draped(hairs: usize, vertices_per_hair: usize, light: Light) -> Result<Self, ShadowError> {
        Self::new(draped_sphere_groom(hairs, vertices_per_hair, 0x5eed), light)
    }

    /// Any groom (e.g. a scene's render hairs, whose vertices are SPEC section 3's sample points)
    /// under `light`, with kappa chosen as for [`Self::draped`].
    pub fn new(groom: TestGroom, light: Light) -> Result<Self, ShadowError> {
        let strands = Strands::new(&groom.positions, groom.vertices_per_hair, groom.radius_m)?;
        let reference = reference_grid(&strands, &light, None)?;
        let mut depths: Vec<f64> = reference.iter().map(|s| s.optical_depth_m).collect();
        depths.sort_by(f64::total_cmp);
        let p95 = depths
            .get((depths.len() as f64 * 0.95) as usize)
            .copied()
            .unwrap_or(0.0);
        let kappa_per_m = if p95 > 0.0 {
            (10.0_f64.ln() / p95) as f32
        } else {
            0.0
        };
        Ok(Self {
            sphere: BoundingSphere::of_strands(&strands),
            tangents: strands.polyline_tangents(),
            groom,
            light,
            reference,
            kappa_per_m,
        })
    }

    /// The groom as [`Strands`].
    pub fn strands(&self) -> Strands<'_> {
        // Built and validated in `draped`.
        Strands::new(
            &self.groom.positions,
            self.groom.vertices_per_hair,
            self.groom.radius_m,
        )
        .unwrap_or_else(|_| unreachable!("validated at construction"))
    }

    /// Exact tau per vertex.
    pub fn reference_tau(&self) -> Vec<f64> {
        let kappa = f64::from(self.kappa_per_m);
        self.reference.iter().map(|s| s.transmittance(kappa)).collect()
    }

    /// Map parameters for this scene.
    pub fn params(&self, slices: usize, map_size: usize, z_bias_m: f32) -> Result<OsmParams, ShadowError> {
        self.params_with(slices, map_size, z_bias_m, OsmMethod::Uniform)
    }

    /// As [`Self::params`], with the planes placed by `method`.
    pub fn params_with(
        &self,
        slices: usize,
        map_size: usize,
        z_bias_m: f32,
        method: OsmMethod,
    ) -> Result<OsmParams, ShadowError> {
        self.params_biased(slices, map_size, z_bias_m, 0.0, method)
    }

    /// Parameters with a bias in metres and in plane spacings, the planes placed by `method`.
    pub fn params_biased(
        &self,
        slices: usize,
        map_size: usize,
        z_bias_m: f32,
        z_bias_planes: f32,
        method: OsmMethod,
    ) -> Result<OsmParams, ShadowError> {
        OsmParams::new(
            &self.light,
            &self.sphere,
            &OsmSettings {
                slices,
                map_size,
                kappa_per_m: self.kappa_per_m,
                z_bias_m,
                z_bias_planes,
                strand_radius_m: self.groom.radius_m,
                method,
            },
        )
    }

    /// Tau per vertex from a CPU density volume built for `params` (method
    /// [`OsmMethod::Volume`]), no occluder.
    pub fn volume_tau(&self, params: &OsmParams) -> Result<Vec<f64>, ShadowError> {
        let volume = DensityVolume::build(&self.strands(), params)?;
        let positions = &self.groom.positions;
        Ok(parallel_map(positions.len(), |v| {
            f64::from(volume.transmittance(None, params, positions[v]))
        }))
    }

    /// Rasterised maps for `params`.
    pub fn rasterize(&self, params: &OsmParams) -> Result<OpacityFragments, ShadowError> {
        OpacityFragments::rasterize(&self.strands(), &self.tangents, params)
    }

    /// Tau per vertex from the CPU maps.
    pub fn map_tau(
        &self,
        maps: &OpacityFragments,
        occluder: Option<&OccluderMap>,
        params: &OsmParams,
        lookup: Lookup,
    ) -> Vec<f64> {
        let positions = &self.groom.positions;
        parallel_map(positions.len(), |v| {
            f64::from(transmittance(maps, occluder, params, positions[v], lookup))
        })
    }

    /// Rows for every slice count and map size: `osm`, `front`, `back`, `deep`, `unsliced`.
    pub fn rows(
        &self,
        slices: &[usize],
        map_sizes: &[usize],
        z_bias_m: f32,
    ) -> Result<Vec<OsmErrorRow>, ShadowError> {
        let reference = self.reference_tau();
        let mut rows = Vec::new();
        for &map_size in map_sizes {
            let maps = self.rasterize(&self.params(slices[0], map_size, z_bias_m)?)?;
            for &n in slices {
                let params = self.params(n, map_size, z_bias_m)?;
                let variants = [
                    ("osm", Lookup::Interpolated),
                    ("front", Lookup::FrontPlane),
                    ("back", Lookup::BackPlane),
                    ("deep", Lookup::Deep { span01: DEEP_SPAN01 }),
                ];
                for (variant, lookup) in variants {
                    let tau = self.map_tau(&maps, None, &params, lookup);
                    rows.push(OsmErrorRow {
                        variant,
                        slices: n,
                        map_size,
                        z_bias_m,
                        stats: error_stats(&reference, &tau)?,
                    });
                }
            }
            let params = self.params(slices[0], map_size, z_bias_m)?;
            let tau = self.map_tau(&maps, None, &params, Lookup::Unsliced);
            rows.push(OsmErrorRow {
                variant: "unsliced",
                slices: 0,
                map_size,
                z_bias_m,
                stats: error_stats(&reference, &tau)?,
            });
        }
        Ok(rows)
    }

    /// Ideal-resolution rows (`map_size` 0): the exact chords along each vertex's ray line (other
    /// segments only, in front of and behind the vertex) accumulated into the slices and looked
    /// up with `osm` interpolation, `front` or `back`: the slicing error alone.
    pub fn ideal_rows(&self, slices: &[usize], z_bias_m: f32) -> Result<Vec<OsmErrorRow>, ShadowError> {
        let strands = self.strands();
        let grid = SegmentGrid::new(&strands, &self.light)?;
        let frame = self.params(slices[0], 1, z_bias_m)?.frame;
        let profiles: Vec<Vec<(f32, f64)>> = parallel_map(strands.positions().len(), |v| {
            ray_line_profile(&strands, &self.light, &grid, v)
                .into_iter()
                .map(|(mid, chord)| (frame.depth01(mid.as_vec3()), chord))
                .collect()
        });
        let reference = self.reference_tau();
        let kappa = f64::from(self.kappa_per_m);
        let mut rows = Vec::new();
        for &n in slices {
            let params = self.params(n, 1, z_bias_m)?;
            let planes = &params.planes.depths01;
            let spacing = params.planes.spacing01;
            let slice = |profile: &[(f32, f64)], plane: f32| -> f64 {
                profile.iter().filter(|(z, _)| *z <= plane).map(|(_, c)| c).sum()
            };
            for variant in ["osm", "front", "back"] {
                let tau: Vec<f64> = (0..profiles.len())
                    .map(|v| {
                        let d = (frame.depth01(self.groom.positions[v]) - params.z_bias01).min(1.0);
                        let profile = &profiles[v];
                        let opacity = match variant {
                            "osm" => planes
                                .iter()
                                .map(|&p| {
                                    let w = (1.0 - (d - p).abs() / spacing).clamp(0.0, 1.0);
                                    if w > 0.0 {
                                        f64::from(w) * slice(profile, p)
                                    } else {
                                        0.0
                                    }
                                })
                                .sum(),
                            "front" => planes
                                .iter()
                                .rev()
                                .find(|&&p| p <= d)
                                .map_or(0.0, |&p| slice(profile, p)),
                            _ => slice(profile, *planes.iter().find(|&&p| p >= d).unwrap_or(&1.0)),
                        };
                        (-kappa * opacity).exp()
                    })
                    .collect();
                rows.push(OsmErrorRow {
                    variant,
                    slices: n,
                    map_size: 0,
                    z_bias_m,
                    stats: error_stats(&reference, &tau)?,
                });
            }
        }
        Ok(rows)
    }
}

/// Formats rows as a Markdown table.
pub fn format_rows(rows: &[OsmErrorRow]) -> String {
    let mut out = String::from(
        "| variant | slices | map | z-bias m | RMS | bias | worst 1 % (mean) | p99 | max |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let map = if r.map_size == 0 {
            "ideal".to_string()
        } else {
            r.map_size.to_string()
        };
        out.push_str(&format!(
            "| {} | {} | {} | {} | {:.4} | {:+.4} | {:.4} | {:.4} | {:.4} |\n",
            r.variant,
            r.slices,
            map,
            r.z_bias_m,
            r.stats.rms,
            r.stats.bias,
            r.stats.worst_1pct_mean_abs,
            r.stats.p99_abs,
            r.stats.max_abs
        ));
    }
    out
}

/// The benchmark `nalu bench` runs: 400 draped strands x 32 vertices, a directional light from
/// above-front, slices 4..64 at ideal resolution (no z-bias) and at map sizes 256..2048 with
/// z-bias 0 and [`BENCH_Z_BIAS_M`].
pub fn bench_osm_error() -> Result<Vec<OsmErrorRow>, ShadowError> {
    let scene = OsmErrorScene::draped(
        400,
        32,
        Light::Directional {
            toward_light: Vec3::new(0.3, 1.0, 0.5),
        },
    )?;
    let slices = [4, 8, 16, 32, 64];
    let mut rows = scene.ideal_rows(&slices, 0.0)?;
    for bias in [0.0, BENCH_Z_BIAS_M] {
        rows.extend(scene.rows(&slices, &[256, 512, 1024, 2048], bias)?);
    }
    Ok(rows)
}
