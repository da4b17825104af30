//! Temporary investigation (to be removed).
use hair_sim::metrics::{max_second_difference, measure};
use hair_sim::scenes::{SceneId, SceneRunner};
use hair_sim::{SimParams, SyntheticGuides};

#[test]
fn scratch_settle_motion() {
    for (kr, kt, kb, ds) in [(400.0, 40.0, 300.0, 4.0), (400.0, 40.0, 300.0, 10.0), (400.0, 40.0, 0.0, 4.0), (400.0, 200.0, 0.0, 4.0), (400.0, 40.0, 100.0, 4.0)] {
        let params = SimParams { shape_stiffness_root_per_s2: kr, shape_stiffness_tip_per_s2: kt, bend_stiffness_per_s2: kb, shape_damping_per_s: ds, ..SimParams::default() };
        let mut r = SceneRunner::new(SceneId::Settle, params, &SyntheticGuides::with_strands(96)).unwrap();
        r.run_until(10.0 - 3.0 / 60.0, 1.0 / 60.0).unwrap();
        let mut frames = vec![r.sim.positions().to_vec()];
        for _ in 0..2 {
            r.frame(1.0 / 60.0).unwrap();
            frames.push(r.sim.positions().to_vec());
        }
        let d2 = max_second_difference(&frames[0], &frames[1], &frames[2]);
        let rest = r.sim.strands().rest_positions_head_m();
        let p = r.sim.positions();
        let sag: f64 = (0..96).map(|s| (p[s * 7 + 6] - rest[s * 7 + 6]).length()).sum::<f64>() / 96.0;
        let p0 = SimParams { damping_per_s: 0.0, shape_damping_per_s: 0.0, ..params };
        let mut r0 = SceneRunner::new(SceneId::Settle, p0, &SyntheticGuides::with_strands(96)).unwrap();
        let e0 = measure(&r0.sim, 0.0).total_energy_j();
        let s = r0.run_until(5.0, 1.0 / 60.0).unwrap();
        let worst = s.iter().map(|x| x.total_energy_j()).fold(f64::MIN, f64::max);
        println!("k {kr}/{kt} bend {kb} sd {ds}: d2 {d2:.3e}, mean tip sag {:.1} mm; T11 E0 {e0:.2} max {worst:.2} end {:.2}", sag * 1e3, s.last().unwrap().total_energy_j());
    }
}
