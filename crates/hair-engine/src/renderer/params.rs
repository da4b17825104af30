//! The scene's keys mapped to the passes' parameters: motion presets, simulation and material
//! parameters, table and plane variants, colliders.

use super::*;

pub(super) fn to_f32_quat(q: DQuat) -> Quat {
    Quat::from_xyzw(q.x as f32, q.y as f32, q.z as f32, q.w as f32)
}

/// The head's rigid pose as a matrix.
pub fn pose_matrix(pose: &HeadPose) -> Mat4 {
    Mat4::from_rotation_translation(to_f32_quat(pose.rotation), pose.translation_m.as_vec3())
}

/// The simulation's motion scene for a preset (`None`: the head stays still).
pub(super) fn motion_of(preset: MotionPreset) -> Option<SceneId> {
    match preset {
        MotionPreset::None => None,
        MotionPreset::Shake => Some(SceneId::Shake),
        MotionPreset::Nod => Some(SceneId::Nod),
        MotionPreset::Dash => Some(SceneId::Dash),
        MotionPreset::Spin => Some(SceneId::Spin),
        MotionPreset::Wind => Some(SceneId::Wind),
        MotionPreset::Drape => Some(SceneId::Drape),
    }
}

/// The simulation parameters a scene asks for.
pub fn sim_params_of(scene: &Scene) -> SimParams {
    let defaults = SimParams::default();
    SimParams {
        iterations: scene.sim.iterations,
        substeps: scene.sim.substeps,
        damping_per_s: scene.sim.damping_per_s,
        gravity_mps2: DVec3::from_array(scene.sim.gravity_mps2),
        wind: motion_of(scene.motion.preset).map_or(defaults.wind, |m| m.wind()),
        shape_stiffness_root_per_s2: scene.sim.shape_stiffness_root_per_s2,
        shape_stiffness_tip_per_s2: scene.sim.shape_stiffness_tip_per_s2,
        bend: hair_sim::BendParams {
            model: scene.sim.bend.into(),
            stiffness_root_per_s2: scene.sim.bend_stiffness_root_per_s2,
            stiffness_tip_per_s2: scene.sim.bend_stiffness_tip_per_s2,
            damping_ratio: scene.sim.bend_damping_ratio,
        },
        ..defaults
    }
}

/// Wind that moves the hair (drag on, and air that moves or gusts).
pub(super) fn wind_blows(params: &SimParams) -> bool {
    let w = &params.wind;
    w.drag_per_s > 0.0 && (w.velocity_mps != DVec3::ZERO || w.turbulence_mps != 0.0)
}

/// The Marschner parameters of a material, validated.
pub fn material_params(m: &MaterialSettings) -> anyhow::Result<MarschnerParams> {
    let mut material = MarschnerParams::from_r_lobe(
        m.shift_r_deg.to_radians(),
        m.width_r_deg.to_radians(),
        m.absorption,
    );
    material.eta = m.eta;
    material.strength.r = m.strength[0];
    material.strength.tt = m.strength[1];
    material.strength.trt = m.strength[2];
    material.validate().context("material")?;
    Ok(material)
}

pub(super) fn lut_variant_of(m: &MaterialSettings) -> LutVariant {
    match m.lut_axes {
        LutAxes::Sine => LutVariant::Sine,
        LutAxes::Angle => LutVariant::Angle,
    }
}

/// Where the scene's opacity-map planes sit.
pub(super) fn osm_method_of(s: &ShadowSettings) -> OsmMethod {
    match s.method {
        PlaneMethod::Uniform => OsmMethod::Uniform,
        PlaneMethod::Deep => OsmMethod::Deep { span01: s.deep_span },
        PlaneMethod::Volume => OsmMethod::Volume,
        PlaneMethod::DeepVolume => OsmMethod::DeepVolume { span01: s.deep_span },
    }
}

/// Opacity maps for the scene's planes (a density volume's slabs for `shadows.method =
/// "volume"`) whose images are already in the sampled layout (contents undefined), so the main
/// pass may bind them before the first build (shadows off) and every build starts from the same
/// state.
pub(super) fn new_opacity_maps(ctx: &Arc<Context>, s: &ShadowSettings) -> anyhow::Result<OpacityMaps> {
    let (r, n) = (s.map_size as usize, s.slices as usize);
    let maps = if s.method.is_volume() {
        OpacityMaps::with_volume_capacity(ctx, r, n).context("opacity volume")?
    } else {
        OpacityMaps::with_slice_capacity(ctx, r, n).context("opacity maps")?
    };
    Ok(maps)
}

/// Whether `maps` are what [`new_opacity_maps`] makes for `s`.
pub(super) fn opacity_maps_fit(maps: &OpacityMaps, s: &ShadowSettings) -> bool {
    if s.method.is_volume() {
        maps.is_allocated_for_volume(s.map_size, s.slices as usize)
    } else {
        maps.volume_capacity() == 0 && maps.is_allocated_for(s.map_size, s.slices as usize)
    }
}

/// The simulation's colliders. For the project's own head: the ellipsoids fitted to its mesh
/// (what T15 measures against the mesh in tests/tests/sim_head.rs: 0 % of vertex-frames inside,
/// where the inscribed spheres leave 4.3 % inside, up to 6 mm deep); fitted once per process,
/// since the head is fixed. For a loaded head: the spheres placed for it (the fit's vertex
/// weights assume the project's head frame).
pub fn sim_colliders(scene: &Scene, geometry: &SceneGeometry) -> anyhow::Result<Vec<EllipsoidCollider>> {
    use hair_geom::collider::{default_ellipsoid_weight, fit_collision_ellipsoids, EllipsoidFitParams};
    static OWN_HEAD: std::sync::OnceLock<Vec<EllipsoidCollider>> = std::sync::OnceLock::new();
    let spheres = || {
        geometry
            .colliders
            .iter()
            .map(|c| EllipsoidCollider::from(*c))
            .collect::<Vec<_>>()
    };
    if scene.head.obj.is_some() {
        return Ok(spheres());
    }
    if let Some(c) = OWN_HEAD.get() {
        return Ok(c.clone());
    }
    let colliders = fit_collision_ellipsoids(
        &geometry.head,
        &geometry.colliders,
        &EllipsoidFitParams::default(),
        default_ellipsoid_weight,
    )
    .context("fitting the collision ellipsoids to the head")?;
    // Not the drawn shoulders (hair_geom::head_parts::shoulder_colliders): hair resting on them
    // crept at 1.4e-4 m/s after 50 s, over the 1e-4 rest threshold, so it never slept. The rest
    // shape is kept off them instead (Scene::build_geometry).
    Ok(OWN_HEAD.get_or_init(|| colliders).clone())
}

pub(super) fn points_of(positions: &[[f32; 4]]) -> Vec<Vec3> {
    positions.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect()
}

/// The hair's ambient colour from its absorption: one pass through the fibre centre.
pub fn hair_ambient_colour(sigma_a: &[f64; 3]) -> Vec3 {
    Vec3::new(
        (-2.0 * sigma_a[0]).exp() as f32,
        (-2.0 * sigma_a[1]).exp() as f32,
        (-2.0 * sigma_a[2]).exp() as f32,
    )
}
