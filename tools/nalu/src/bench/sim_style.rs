//! `nalu bench sim`'s style-keeping table: a synthetic mohawk, synthetic curls and the default
//! groom on the project's head, settled then shaken, for each bending model, stiffness and
//! substep count ([`hair_sim::bench::style::style_keeping`]).

use anyhow::Context as _;
use hair_sim::bench::style::{style_keeping, StyleRow};
use hair_sim::{BendModel, BendParams, EllipsoidCollider, SimParams, StrandSet, SyntheticGuides};

use super::output::{Cell, Table};
use super::BenchEnv;

/// The stiffness (root, tip; 1/s^2) the mohawk check is made at.
const STYLE_STIFFNESS: (f64, f64) = (1.0e6, 1.0e5);

/// One groom of the table.
struct Groom {
    label: &'static str,
    strands: StrandSet,
    colliders: Vec<EllipsoidCollider>,
}

fn synthetic(label: &'static str, g: SyntheticGuides) -> Groom {
    Groom {
        label,
        strands: g.strand_set(),
        colliders: g.colliders().into_iter().map(Into::into).collect(),
    }
}

/// The default scene's guides on the project's head with the colliders the renderer gives them.
fn own_head() -> anyhow::Result<Groom> {
    let scene = hair_engine::scene::Scene::default();
    let geometry = scene
        .build_geometry()
        .context("the default scene's head and groom")?;
    let colliders = hair_engine::renderer::sim_colliders(&scene, &geometry)?;
    let positions: Vec<[f32; 3]> = geometry.guides.positions.iter().map(|p| p.to_array()).collect();
    let strands = StrandSet::from_positions_f32(&positions, geometry.guides.vertices_per_guide)
        .context("the default guides as simulation rest data")?;
    Ok(Groom {
        label: "default groom (own head)",
        strands,
        colliders,
    })
}

fn bend(model: BendModel, (root, tip): (f64, f64)) -> BendParams {
    BendParams {
        model,
        stiffness_root_per_s2: root,
        stiffness_tip_per_s2: tip,
        damping_ratio: hair_sim::BEND_DAMPING_RATIO,
    }
}

/// The (bending, substeps) cases of the table.
fn cases(quick: bool) -> Vec<(BendParams, u32)> {
    let s = STYLE_STIFFNESS;
    if quick {
        return vec![
            (BendParams::OFF, 4),
            (bend(BendModel::Xpbd, s), 4),
            (bend(BendModel::TressFx, s), 4),
        ];
    }
    vec![
        (BendParams::OFF, 4),
        (bend(BendModel::Xpbd, (1.0e4, 1.0e3)), 4),
        (bend(BendModel::Xpbd, (1.0e5, 1.0e4)), 4),
        (bend(BendModel::Xpbd, s), 2),
        (bend(BendModel::Xpbd, s), 4),
        (bend(BendModel::Xpbd, s), 8),
        (bend(BendModel::TressFx, s), 2),
        (bend(BendModel::TressFx, s), 4),
        (bend(BendModel::TressFx, s), 8),
    ]
}

/// Runs every groom under every case and tabulates them; the checks go to `notes`.
pub fn style_table(env: &BenchEnv, notes: &mut Vec<String>) -> anyhow::Result<Table> {
    let (settle_s, shake_s) = if env.quick { (1.0, 0.5) } else { (2.0, 2.0) };
    let grooms = vec![
        synthetic(
            "mohawk (synthetic, 7 cm)",
            SyntheticGuides::mohawk(if env.quick { 100 } else { 400 }),
        ),
        synthetic(
            "curls (synthetic, 1 cm radius)",
            SyntheticGuides::curly(if env.quick { 64 } else { 256 }),
        ),
        own_head()?,
    ];
    let cases = cases(env.quick);
    let pb = env.bar((grooms.len() * cases.len()) as u64, "style");
    let mut t = Table::new(
        format!("style keeping: {settle_s} s settle on the still head, then {shake_s} s of B2's shake (GPU)"),
        "sim_style",
        &[
            ("groom", "groom"),
            ("bending", "bending"),
            ("stiffness root / tip 1/s^2", "stiffness"),
            ("substeps", "substeps"),
            ("settled tip height / rest", "settled_height_ratio"),
            ("shake min tip height / rest", "shake_height_ratio"),
            ("settled angle dev deg", "settled_angle_dev_deg"),
            ("shake max angle dev deg", "shake_angle_dev_deg"),
            ("settled turning / rest", "turning_ratio"),
            ("max strain %", "strain_max_pct"),
            ("tip travel mm", "tip_travel_mm"),
            ("wall ms / frame", "wall_ms"),
        ],
    );
    for g in &grooms {
        let mut rows: Vec<(BendParams, u32, StyleRow)> = Vec::new();
        for &(b, substeps) in &cases {
            pb.set_message(format!("{}: {} x {substeps}", g.label, b.model.name()));
            let params = SimParams {
                bend: b,
                substeps,
                ..SimParams::default()
            };
            let row = style_keeping(&env.ctx, &g.strands, &g.colliders, params, settle_s, shake_s)
                .with_context(|| format!("style keeping, {}", g.label))?;
            t.push(vec![
                Cell::text(g.label),
                Cell::text(b.model.name()),
                Cell::text(if b.is_active() {
                    format!("{:.0e} / {:.0e}", b.stiffness_root_per_s2, b.stiffness_tip_per_s2)
                } else {
                    "-".into()
                }),
                Cell::count(substeps as usize),
                Cell::Fixed(row.settled_height_ratio(), 3),
                Cell::Fixed(row.shake_height_ratio(), 3),
                Cell::Fixed(row.settled_angle_dev_rad.to_degrees(), 2),
                Cell::Fixed(row.shake_max_angle_dev_rad.to_degrees(), 2),
                Cell::opt(Some(row.settled_turning_ratio).filter(|r| r.is_finite()), 3),
                Cell::Fixed(100.0 * row.strain_max, 3),
                Cell::Fixed(1e3 * row.tip_travel_m, 1),
                Cell::Fixed(row.wall_ms, 2),
            ]);
            rows.push((b, substeps, row));
            pb.inc(1);
        }
        notes.push(style_note(g.label, &rows));
    }
    pb.finish_and_clear();
    notes.push(format!(
        "style keeping: the checks are a mohawk keeping >= 80 % of its rest tip height after the \
         settle and through the shake, curls their rest turning angle within 15 %, and the default \
         groom's tip travel within 20 % of bending off, at {:.0e} / {:.0e} 1/s^2 (root / tip)",
        STYLE_STIFFNESS.0, STYLE_STIFFNESS.1
    ));
    Ok(t)
}

/// One groom's summary: each model at the check stiffness against bending off, and the spread
/// of its settled height over the substep counts (a step-independent model has none).
fn style_note(label: &str, rows: &[(BendParams, u32, StyleRow)]) -> String {
    let off = rows.iter().find(|(b, _, _)| !b.is_active()).map(|r| &r.2);
    let mut parts = Vec::new();
    if let Some(off) = off {
        parts.push(format!(
            "off: settled height {:.2}, shake min {:.2}, tip travel {:.1} mm",
            off.settled_height_ratio(),
            off.shake_height_ratio(),
            1e3 * off.tip_travel_m
        ));
    }
    for model in [BendModel::Xpbd, BendModel::TressFx] {
        let at: Vec<&(BendParams, u32, StyleRow)> = rows
            .iter()
            .filter(|(b, _, _)| {
                b.model == model && (b.stiffness_root_per_s2, b.stiffness_tip_per_s2) == STYLE_STIFFNESS
            })
            .collect();
        let Some(four) = at.iter().find(|r| r.1 == 4) else {
            continue;
        };
        let heights: Vec<f64> = at.iter().map(|r| r.2.settled_height_ratio()).collect();
        let spread = heights.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - heights.iter().cloned().fold(f64::INFINITY, f64::min);
        let travel = off.map_or(String::new(), |o| {
            format!(", tip travel {:.2}x off", four.2.tip_travel_m / o.tip_travel_m)
        });
        parts.push(format!(
            "{}: settled height {:.2}, shake min {:.2}, turning {:.2}{travel}, max strain {:.2} %, \
             settled height spread over {} substep counts {:.3}",
            model.name(),
            four.2.settled_height_ratio(),
            four.2.shake_height_ratio(),
            four.2.settled_turning_ratio,
            100.0 * four.2.strain_max,
            at.len(),
            spread
        ));
    }
    format!("{label}: {}", parts.join("; "))
}
