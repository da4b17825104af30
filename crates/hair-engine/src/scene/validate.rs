//! The scene check on the CPU: every key in its range, named with its unit as the file spells
//! it, before any device work ([`Scene::validate`]).

use super::GroomSourceKind;
use super::{limits, HeadSettings, RasterKey, RenderPath, Scene};
use crate::error::{EngineError, EngineResult};

impl Scene {
    /// Rejects values the engine cannot use, naming the key and its unit as the file spells
    /// them. Runs on the CPU alone, before any Vulkan device exists, so a bad scene costs no
    /// device setup; every count and duration has a ceiling (see [`limits`]) so no value can
    /// start an endless loop or an allocation the machine cannot hold.
    pub fn validate(&self) -> EngineResult<()> {
        self.check_keys().map_err(EngineError::scene)
    }

    fn check_keys(&self) -> anyhow::Result<()> {
        let c = &self.camera;
        for x in c.target_m {
            // Beyond a kilometre the hair (a metre across at most) projects to nothing.
            in_range(
                "camera.target_m",
                x.into(),
                -limits::SCENE_EXTENT_M,
                limits::SCENE_EXTENT_M,
                "m",
            )?;
        }
        in_range("camera.distance_m", c.distance_m.into(), 1e-3, 1e3, "m")?;
        in_range("camera.yaw_deg", c.yaw_deg.into(), -1e4, 1e4, "deg")?;
        in_range("camera.pitch_deg", c.pitch_deg.into(), -89.0, 89.0, "deg")?;
        in_open_range("camera.fov_y_deg", c.fov_y_deg.into(), 1.0, 170.0, "deg")?;

        let l = &self.light;
        all_finite("light.toward", &l.toward.map(f64::from))?;
        // The direction is normalised in f32: its length must neither vanish nor overflow there.
        // The file's numbers are f32s: [1e-6, 0, 0] is 9.99999997e-7 long in f64, so the bounds
        // are the f32 nearest to them, and the message prints what was measured in full.
        let len = l.toward.iter().map(|&x| f64::from(x).powi(2)).sum::<f64>().sqrt();
        let (min, max) = (f64::from(1e-6_f32), f64::from(1e6_f32));
        anyhow::ensure!(
            len >= min * (1.0 - 1e-6) && len <= max * (1.0 + 1e-6),
            "light.toward must be a direction of length 1e-6..=1e6 (it is normalised), got {:?} (length {len:e})",
            l.toward
        );
        for (key, v) in [("light.radiance", l.radiance), ("light.ambient", l.ambient)] {
            for x in v {
                in_range(key, x.into(), 0.0, 1e6, "(linear RGB)")?;
            }
        }
        in_open_range("light.exposure", l.exposure.into(), 0.0, 1e3, "(film exposure)")?;

        let m = &self.material;
        in_range(
            "material.eta",
            m.eta,
            limits::ETA.0,
            limits::ETA.1,
            "(index of refraction)",
        )?;
        for &x in &m.absorption {
            in_range(
                "material.absorption",
                x,
                0.0,
                limits::ABSORPTION_MAX,
                "(per fibre radius)",
            )?;
        }
        in_range(
            "material.shift_r_deg",
            m.shift_r_deg,
            -limits::SHIFT_R_MAX_DEG,
            limits::SHIFT_R_MAX_DEG,
            "deg",
        )?;
        in_range(
            "material.width_r_deg",
            m.width_r_deg,
            limits::WIDTH_R_DEG.0,
            limits::WIDTH_R_DEG.1,
            "deg",
        )?;
        for &x in &m.strength {
            in_range("material.strength", x, 0.0, limits::STRENGTH_MAX, "")?;
        }
        anyhow::ensure!(
            (8..=1024).contains(&m.lut_size),
            "material.lut_size must be in 8..=1024 (texels per side), got {}",
            m.lut_size
        );
        in_open_range("material.strand_width_m", m.strand_width_m.into(), 0.0, 0.01, "m")?;
        in_range(
            "material.multiple_scattering",
            m.multiple_scattering.into(),
            0.0,
            100.0,
            "",
        )?;
        // Whatever the key ranges above let through must also make a valid Marschner model.
        crate::renderer::material_params(m)?;

        let s = &self.shadows;
        if s.method.is_volume() {
            anyhow::ensure!(
                (4..=hair_render::shadow::MAX_VOLUME_SLABS as u32).contains(&s.slices),
                "shadows.slices must be in 4..={} for shadows.method = \"{}\", got {}",
                hair_render::shadow::MAX_VOLUME_SLABS,
                s.method,
                s.slices
            );
        } else {
            anyhow::ensure!(
                matches!(s.slices, 4 | 8 | 16 | 32 | 64),
                "shadows.slices must be 4, 8, 16, 32 or 64 (up to 256 with shadows.method = \"volume\"), got {}",
                s.slices
            );
        }
        anyhow::ensure!(
            s.deep_span.is_finite() && s.deep_span > 0.0 && s.deep_span <= 1.0,
            "shadows.deep_span must be in (0, 1], got {}",
            s.deep_span
        );
        anyhow::ensure!(
            (16..=limits::MAP_SIZE_MAX).contains(&s.map_size),
            "shadows.map_size must be in 16..={} (texels per side), got {}",
            limits::MAP_SIZE_MAX,
            s.map_size
        );
        in_range("shadows.kappa_per_m", s.kappa_per_m.into(), 0.0, 1e7, "per m")?;
        in_range("shadows.z_bias_m", s.z_bias_m.into(), -1.0, 1.0, "m")?;
        in_range(
            "shadows.z_bias_planes",
            s.z_bias_planes().into(),
            -4.0,
            4.0,
            "plane spacings",
        )?;

        let g = &self.groom;
        anyhow::ensure!(
            (3..=limits::GENERATED_GUIDES_MAX).contains(&g.guide_count),
            "groom.guide_count must be in 3..={} (generated guides), got {}",
            limits::GENERATED_GUIDES_MAX,
            g.guide_count
        );
        anyhow::ensure!(
            (1..=limits::RENDER_HAIRS_MAX).contains(&g.hair_count),
            "groom.hair_count must be in 1..={} (render hairs), got {}",
            limits::RENDER_HAIRS_MAX,
            g.hair_count
        );
        in_open_range("groom.length_m", g.length_m, 0.0, 3.0, "m")?;

        let sim = &self.sim;
        in_range("sim.damping_per_s", sim.damping_per_s, 0.0, 1e3, "per s")?;
        all_finite("sim.gravity_mps2", &sim.gravity_mps2)?;
        let g_len = sim.gravity_mps2.iter().map(|x| x * x).sum::<f64>().sqrt();
        in_range("sim.gravity_mps2 (length)", g_len, 0.0, 1e3, "m/s^2")?;
        in_range("sim.settle_s", sim.settle_s, 0.0, limits::SETTLE_S_MAX, "s")?;
        for (key, v) in [
            ("sim.shape_stiffness_root_per_s2", sim.shape_stiffness_root_per_s2),
            ("sim.shape_stiffness_tip_per_s2", sim.shape_stiffness_tip_per_s2),
            ("sim.bend_stiffness_root_per_s2", sim.bend_stiffness_root_per_s2),
            ("sim.bend_stiffness_tip_per_s2", sim.bend_stiffness_tip_per_s2),
        ] {
            in_range(key, v, 0.0, limits::STIFFNESS_PER_S2_MAX, "per s^2")?;
        }
        in_range(
            "sim.bend_damping_ratio",
            sim.bend_damping_ratio,
            0.0,
            100.0,
            "(1 is critical)",
        )?;
        anyhow::ensure!(
            (1..=64).contains(&sim.iterations),
            "sim.iterations must be in 1..=64, got {}",
            sim.iterations
        );
        anyhow::ensure!(
            (1..=16).contains(&sim.substeps),
            "sim.substeps must be in 1..=16, got {}",
            sim.substeps
        );
        in_range("motion.dt_s", self.motion.dt_s, 0.0, limits::DT_S_MAX, "s")?;
        let r = &self.render;
        let k_max = hair_render::resolve::MAX_RESOLVE_K;
        in_range(
            "render.resolve_k",
            r.resolve_k.into(),
            1.0,
            k_max.into(),
            "fragments",
        )?;
        let kbuffer = matches!(r.path, RenderPath::KBuffer | RenderPath::Auto);
        anyhow::ensure!(
            r.raster == RasterKey::Hardware || kbuffer,
            "render.raster = \"{}\" needs render.path = \"kbuffer\" or \"auto\" (got \"{}\")",
            r.raster,
            r.path
        );
        if kbuffer {
            let kb_max = hair_render::kbuffer::MAX_K;
            anyhow::ensure!(
                r.resolve_k <= kb_max,
                "render.resolve_k must be in 1..={kb_max} for render.path = \"{}\" (got {})",
                r.path,
                r.resolve_k
            );
        }
        in_range(
            "render.fragments_per_pixel",
            r.fragments_per_pixel.into(),
            1.0,
            limits::FRAGMENTS_PER_PIXEL_MAX.into(),
            "fragments",
        )?;
        in_range(
            "render.lod_coverage",
            r.lod_coverage.into(),
            0.05,
            1.0,
            "of a pixel",
        )?;
        in_range(
            "render.lod_fade",
            r.lod_fade.into(),
            0.0,
            1.0,
            "of the hairs kept",
        )?;
        self.validate_groom_source()
    }

    fn validate_groom_source(&self) -> anyhow::Result<()> {
        let (g, h) = (&self.groom, &self.head);
        let loaded = match g.source {
            GroomSourceKind::Generated => false,
            GroomSourceKind::Tfx => {
                anyhow::ensure!(
                    g.tfx.is_some(),
                    "groom.source = \"tfx\" needs groom.tfx = \"path\""
                );
                true
            }
            GroomSourceKind::Hair => {
                anyhow::ensure!(
                    g.hair.is_some(),
                    "groom.source = \"hair\" needs groom.hair = \"path\""
                );
                true
            }
        };
        anyhow::ensure!(
            loaded == h.obj.is_some(),
            "head.obj is needed by, and only by, a loaded groom (groom.source \"tfx\" or \"hair\")"
        );
        anyhow::ensure!(
            g.points_per_segment <= 64,
            "groom.points_per_segment must be in 0..=64"
        );
        let guides = self.sim.guide_count;
        anyhow::ensure!(
            guides == 0 || loaded,
            "sim.guide_count chooses the simulated guides among a loaded groom's strands; the \
             generated groom's guides are groom.guide_count"
        );
        anyhow::ensure!(
            guides == 0 || (3..=limits::RENDER_HAIRS_MAX).contains(&guides),
            "sim.guide_count must be 0 (automatic) or in 3..={}, got {guides}",
            limits::RENDER_HAIRS_MAX
        );
        // The asset transform applies to a loaded head and its guides; the generated groom has
        // neither, so a transform given for it would be silently ignored.
        let d = HeadSettings::default();
        anyhow::ensure!(
            loaded
                || (h.scale == d.scale
                    && h.up == d.up
                    && h.offset_m == d.offset_m
                    && h.rotation_deg == d.rotation_deg
                    && !g.has_own_transform()),
            "head.scale, head.up, head.rotation_deg and head.offset_m (and groom.scale, groom.up, \
             groom.rotation_deg, groom.offset_m) transform a loaded groom's head mesh and guides; \
             the generated groom (groom.source = \"generated\") has no head mesh to apply them to: \
             remove them, or load a groom"
        );
        let scale = |key: &str, v: f64| {
            anyhow::ensure!(
                v.is_finite() && (limits::HEAD_SCALE.0..=limits::HEAD_SCALE.1).contains(&v),
                "{key} must be a finite number in {:e}..={} (metres per asset unit), got {}",
                limits::HEAD_SCALE.0,
                limits::HEAD_SCALE.1,
                shown(v)
            );
            Ok(())
        };
        let place = |prefix: &str, rotation_deg: &[f64; 3], offset_m: &[f64; 3]| -> anyhow::Result<()> {
            for &x in rotation_deg {
                in_range(&format!("{prefix}.rotation_deg"), x, -360.0, 360.0, "deg")?;
            }
            for &x in offset_m {
                let e = limits::SCENE_EXTENT_M;
                in_range(&format!("{prefix}.offset_m"), x, -e, e, "m")?;
            }
            Ok(())
        };
        scale("head.scale", h.scale)?;
        place("head", &h.rotation_deg, &h.offset_m)?;
        if let Some(s) = g.scale {
            scale("groom.scale", s)?;
        }
        place(
            "groom",
            &g.rotation_deg.unwrap_or(h.rotation_deg),
            &g.offset_m.unwrap_or(h.offset_m),
        )?;
        Ok(())
    }
}

/// `message` with every line cut to [`limits::ERROR_LINE_BYTES`] (at a character boundary),
/// saying how much was cut.
pub(super) fn shorten_lines(message: &str) -> String {
    let max = limits::ERROR_LINE_BYTES;
    message
        .lines()
        .map(|line| {
            if line.len() <= max {
                return line.to_string();
            }
            let cut = (0..=max).rev().find(|&i| line.is_char_boundary(i)).unwrap_or(0);
            format!("{} ... ({} more bytes)", &line[..cut], line.len() - cut)
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// `key` must hold only finite numbers.
fn all_finite(key: &str, v: &[f64]) -> anyhow::Result<()> {
    anyhow::ensure!(v.iter().all(|x| x.is_finite()), "{key} must be finite, got {v:?}");
    Ok(())
}

/// `v` as a reader wants it: 1e300, not three hundred digits.
fn shown(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// `key` must be a finite number in `[min, max]` (`unit` as the file spells it).
fn in_range(key: &str, v: f64, min: f64, max: f64, unit: &str) -> anyhow::Result<()> {
    anyhow::ensure!(
        v.is_finite() && (min..=max).contains(&v),
        "{key} must be a finite number in {min}..={max} {unit}, got {}",
        shown(v)
    );
    Ok(())
}

/// `key` must be a finite number in `(min, max)`.
fn in_open_range(key: &str, v: f64, min: f64, max: f64, unit: &str) -> anyhow::Result<()> {
    anyhow::ensure!(
        v.is_finite() && v > min && v < max,
        "{key} must be a finite number strictly between {min} and {max} {unit}, got {v}"
    );
    Ok(())
}
