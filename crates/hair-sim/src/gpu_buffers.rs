//! Packing of the reference state into the GPU buffers of `step.comp` (see [`crate::layout`]).

use glam::DVec3;

use crate::{EllipsoidCollider, GpuCollider, GpuRootRest, HeadPose, Simulator64, StrandSet};

impl StrandSet {
    /// Binding 2: rest length to the previous vertex, m, per vertex (0 at roots).
    pub fn gpu_rest_lengths(&self) -> Vec<f32> {
        self.rest_lengths_m().iter().map(|&l| l as f32).collect()
    }

    /// Binding 7: rest position in head space, m, per vertex (w 0): the global shape targets.
    pub fn gpu_rest_positions(&self) -> Vec<[f32; 4]> {
        self.rest_positions_head_m()
            .iter()
            .map(|p| [p.x as f32, p.y as f32, p.z as f32, 0.0])
            .collect()
    }

    /// Binding 3: root rest position and direction in head space, per strand.
    pub fn gpu_root_rest(&self) -> Vec<GpuRootRest> {
        let vps = self.vertices_per_strand();
        (0..self.strand_count())
            .map(|s| {
                let p = self.rest_positions_head_m()[s * vps];
                let d = self.root_directions_head()[s];
                GpuRootRest {
                    position_head: [p.x as f32, p.y as f32, p.z as f32, 1.0],
                    direction_head: [d.x as f32, d.y as f32, d.z as f32, 0.0],
                }
            })
            .collect()
    }
}

impl StrandSet {
    /// Bindings 0 and 1 for a state given in world space (m): positions with w = inverse mass,
    /// previous positions with w = 0. The slices must hold one entry per vertex.
    pub fn gpu_state(&self, positions: &[DVec3], previous: &[DVec3]) -> (Vec<[f32; 4]>, Vec<[f32; 4]>) {
        let pos = positions
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let w = self.inverse_mass(i);
                [p.x as f32, p.y as f32, p.z as f32, w as f32]
            })
            .collect();
        let prev = previous
            .iter()
            .map(|p| [p.x as f32, p.y as f32, p.z as f32, 0.0])
            .collect();
        (pos, prev)
    }

    /// The rest shape carried by the head at `pose`, world space, m (what a reset starts from:
    /// the same f64 transform as [`Simulator64::reset`], so both start from the same state).
    pub fn rest_state_world_m(&self, pose: &HeadPose) -> Vec<DVec3> {
        self.rest_positions_head_m()
            .iter()
            .map(|r| pose.transform_point(*r))
            .collect()
    }
}

/// Binding 4: colliders as head-space centre (m, with the largest radius in w) and scaled axes
/// (1/m, with the radius in w).
pub fn gpu_colliders(colliders: &[EllipsoidCollider]) -> Vec<GpuCollider> {
    colliders
        .iter()
        .map(|c| {
            let w = c.scaled_axes_head();
            let r = c.radii_m.to_array();
            let p = c.centre_head_m;
            GpuCollider {
                centre_head: [p.x as f32, p.y as f32, p.z as f32, c.radii_m.max_element() as f32],
                scaled_axes: [0, 1, 2].map(|k| [w[k].x as f32, w[k].y as f32, w[k].z as f32, r[k] as f32]),
            }
        })
        .collect()
}

impl Simulator64 {
    /// Binding 0: positions (xyz m, w inverse mass: 0 at roots).
    pub fn gpu_positions(&self) -> Vec<[f32; 4]> {
        self.strands()
            .gpu_state(self.positions(), self.previous_positions())
            .0
    }

    /// Binding 1: previous positions (xyz m, w 0).
    pub fn gpu_previous_positions(&self) -> Vec<[f32; 4]> {
        self.strands()
            .gpu_state(self.positions(), self.previous_positions())
            .1
    }
}

#[cfg(test)]
mod tests {
    use crate::{HeadPose, SimParams, Simulator64, SyntheticGuides};

    #[test]
    fn packed_buffers_have_one_entry_per_vertex_or_strand() {
        let g = SyntheticGuides::with_strands(10);
        let sim = Simulator64::new(
            g.strand_set(),
            SimParams::default(),
            g.colliders(),
            HeadPose::IDENTITY,
        )
        .unwrap();
        let pos = sim.gpu_positions();
        assert_eq!(pos.len(), 70);
        assert_eq!(pos[0][3], 0.0);
        assert_eq!(pos[1][3], 1.0);
        assert_eq!(sim.strands().gpu_root_rest().len(), 10);
        assert_eq!(sim.strands().gpu_rest_lengths()[7], 0.0);
        assert!((sim.strands().gpu_rest_lengths()[8] - 0.05).abs() < 1e-7);
    }
}
