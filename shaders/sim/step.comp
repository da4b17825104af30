#version 450
#extension GL_GOOGLE_include_directive : require
// nalu-rs hair dynamics: one internal step (f32 mirror of crates/hair-sim/src/kernel.rs::
// step_strand; keep the two in lockstep), in one of two layouts (hair_sim::SimLayout):
// - VERTEX_LANES = 1 (per strand): one invocation per strand walks its vertices;
// - VERTEX_LANES = L > 1 (vertex lanes): L invocations per strand (64 / L strands a workgroup):
//   the per-vertex work (prediction, contacts, velocity correction and clamp) runs on every lane,
//   vertices lane, lane + L, ...; the constraint chain, sequential by nature, runs on lane 0 from
//   the predicted positions, with workgroup barriers between the phases. Every vertex sees the
//   same operations in the same order as in the per-strand layout.
//
// Specialization constants: 0 VERTEX_LANES (1, 2, 4, ..., 64); 1 GROUP_VERTICES (strands per
// workgroup x vertices per strand, at least 1: the shared arrays of the follow-the-leader chain).
//
// Dispatch: vk_core::group_count(strand_count, 64 / VERTEX_LANES) groups (rounded UP: 762 -> 12
// per strand), spread over a 2D grid past 65,535 groups (vk_core::dispatch_grid, common/dispatch.glsl); invocations at or past strand_count do nothing (but meet the barriers). One dispatch per internal step of a frame; every step's
// SimStep sits in binding 6 and the push constant selects it. The host records a buffer barrier
// (ComputeShaderWrite -> ComputeShaderWrite) on bindings 0, 1 and 5 between consecutive steps.
//
// Bindings (set 0, std430, instance names as in hair_sim::SIM_BINDINGS), guide-major: vertex v of
// strand s is element s * vertices_per_strand + v.
//   0 SSBO rw  positions.data[]       vec4: xyz m (world), w inverse mass (0 pinned: every root,
//                                     and any other vertex the groom pins, carried by the head)
//   1 SSBO rw  prev_positions.data[]  vec4: xyz m, one step earlier; w 0
//   2 SSBO r   rest_lengths.data[]    float: m, to the previous vertex; 0 at roots
//   3 SSBO r   roots.data[]           RootRest per strand (32 bytes, = hair_sim::GpuRootRest)
//   4 SSBO r   colliders.data[]       Collider per ellipsoid (64 bytes, = hair_sim::GpuCollider):
//                                     head-space centre, and its axes over its radii (1/m) so that
//                                     u_k = dot(axis_k, x - c) puts the surface at |u| = 1
//   5 SSBO rw  xpbd_lambda.data[]     float: scratch per vertex (Gauss-Seidel / XPBD only)
//   6 SSBO r   steps.data[]           SimStep per internal step of the frame (416 bytes,
//                                     = hair_sim::SimStepUniforms, member offsets below)
//   7 SSBO r   rest_positions.data[]  vec4: xyz rest position in head space m (shape target), w 0
//   8 SSBO r   grid                   the collision broadphase (= hair_sim::broadphase::ColliderGrid
//                                     gpu_words): lo_cell (xyz lower corner m, w cell size m),
//                                     dims (xyz cells), data[]: per cell start, count; then the
//                                     collider indices of each cell, increasing
//
// Order within a step (as kernel.rs): pin the root (and the pinned vertices); head-motion transfer; Verlet prediction with
// damping, shape damping, gravity and wind drag, then the implicit global shape blend; the local
// bending sweep (bend_strand, sequential like the constraint chain); distance constraints; ellipsoid contacts (quick sphere reject first); the DFTL velocity correction
// (after the contacts); velocity clamp. The DFTL path fuses constraints and contacts one vertex
// apart (finalize_vertex) so no per-vertex correction array is needed; the order of operations on
// every vertex is the reference's.
// Push constants: SimPush { uint step_index; } (4 bytes, = hair_sim::SimPush).

#include "common/dispatch.glsl"
layout(local_size_x = 64) in;

layout(constant_id = 0) const uint VERTEX_LANES = 1u;
layout(constant_id = 1) const uint GROUP_VERTICES = 1u;

// Vertex lanes, follow the leader: each vertex's constrained position and the correction its
// child's constraint made (what finalize_vertex takes), from lane 0's chain.
shared vec3 ftl_target[GROUP_VERTICES];
shared vec3 ftl_child_correction[GROUP_VERTICES];

struct RootRest {
    vec4 position_head;  //  0 root rest position in head space, m (w 1)
    vec4 direction_head; // 16 unit rest direction of the first segment (w 0)
};

struct Collider {
    vec4 centre_head;    //  0 xyz centre in head space, m; w largest radius, m (quick reject)
    vec4 scaled_axes[3]; // 16 xyz: k-th axis in head space / k-th radius (1/m); w: radius (m)
};

struct SimStep {
    mat4 head_start;              //   0 world-from-head at step start
    mat4 head_end;                //  64 world-from-head at step end (roots pin to it)
    mat4 transfer;                // 128 rigid head-motion transfer (whole jump on teleport)
    mat4 collider_prev_from_end;  // 192 surface point at end -> start, prev-position frame
    vec4 gravity_mps2;            // 256
    vec4 wind_mps;                // 272 xyz mean air velocity, w gust amplitude
    uint strand_count;            // 288
    uint vertices_per_strand;     // 292
    uint collider_count;          // 296
    uint solver_kind;             // 300 0 Gauss-Seidel, 1 XPBD, 2 DFTL
    uint iterations;              // 304
    uint flags;                   // 308 bit 0: teleport
    uint gust_key;                // 312
    float gust_fraction;          // 316
    float step_s;                 // 320
    float inv_prev_step_per_s;    // 324
    float velocity_scale;         // 328 exp(-damping h) (* h / h_prev when time-corrected)
    float accel_scale_s2;         // 332 h (h + h_prev) / 2
    float wind_drag_per_s;        // 336
    float friction;               // 340
    float collision_margin_m;     // 344
    float xpbd_alpha_tilde;       // 348 compliance / h^2
    float ftl_velocity_correction;// 352
    float max_step_displacement_m;// 356
    float shape_stiffness_root_per_s2; // 360 global shape stiffness at the root, 1/s^2
    float shape_stiffness_tip_per_s2;  // 364 ... at the tip
    float shape_velocity_scale;        // 368 exp(-shape_damping h)
    float prev_over_this_step;         // 372 h_prev / h
    float contact_tangent_scale;       // 376 exp(-contact_damping h)
    float contact_shell_m;             // 380 smooth-union radius, friction fade
    uint bend_model;                   // 384 0 off, 1 XPBD, 2 TressFX (hair_sim::BendModel)
    float bend_stiffness_root_per_s2;  // 388 local bending stiffness at the root, 1/s^2
    float bend_stiffness_tip_per_s2;   // 392 ... at the tip
    float bend_step_s2;                // 396 squared step of the blend
    float bend_damping_ratio;          // 400 joint dashpot, c = 2 zeta sqrt(k) (XPBD)
    float pad0;                        // 404
    float pad1;                        // 408
    float pad2;                        // 412 (size 416)
};

// coherent: in the vertex-lane layout, lanes read what lane 0's chain wrote.
layout(std430, set = 0, binding = 0) coherent buffer Positions { vec4 data[]; } positions;
layout(std430, set = 0, binding = 1) coherent buffer PrevPositions { vec4 data[]; } prev_positions;
layout(std430, set = 0, binding = 2) readonly buffer RestLengths { float data[]; } rest_lengths;
layout(std430, set = 0, binding = 3) readonly buffer Roots { RootRest data[]; } roots;
layout(std430, set = 0, binding = 4) readonly buffer Colliders { Collider data[]; } colliders;
layout(std430, set = 0, binding = 5) coherent buffer XpbdLambda { float data[]; } xpbd_lambda;
layout(std430, set = 0, binding = 6) readonly buffer Steps { SimStep data[]; } steps;
layout(std430, set = 0, binding = 7) readonly buffer RestPositions { vec4 data[]; } rest_positions;
layout(std430, set = 0, binding = 8) readonly buffer ColliderGrid {
    vec4 lo_cell;
    uvec4 dims;
    uint data[];
} grid;

layout(push_constant) uniform SimPush {
    uint step_index;
} pc;

const uint SOLVER_GAUSS_SEIDEL = 0u;
const uint SOLVER_XPBD = 1u;
const uint SOLVER_DFTL = 2u;
const uint BEND_TRESSFX = 2u;
const uint FLAG_TELEPORT = 1u;
// Test every collider instead of the point's grid cell (the baseline the broadphase is timed
// against; the same result).
const uint FLAG_ALL_COLLIDERS = 2u;
const uint COLLISION_PASSES = 2u;
// Same threshold as DEGENERATE_LENGTH_M in f64; in f32 it only catches exact coincidences.
const float DEGENERATE_LENGTH_M = 1e-9;

uint pcg_hash(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

float hash_unit(uint strand, uint key, uint axis) {
    uint h = pcg_hash(strand ^ pcg_hash(key ^ pcg_hash(axis)));
    return float(h) * (2.0 / 4294967295.0) - 1.0;
}

vec3 air_velocity(SimStep u, uint strand) {
    if (u.wind_mps.w == 0.0) {
        return u.wind_mps.xyz;
    }
    float t = u.gust_fraction;
    float smooth_t = t * t * (3.0 - 2.0 * t);
    vec3 n;
    for (uint a = 0u; a < 3u; ++a) {
        float n0 = hash_unit(strand, u.gust_key, a);
        float n1 = hash_unit(strand, u.gust_key + 1u, a);
        n[a] = n0 + (n1 - n0) * smooth_t;
    }
    return u.wind_mps.xyz + n * u.wind_mps.w;
}

// A value running linearly from `root` at vertex 0 to `tip` at vertex vcount - 1 (kernel.rs
// root_to_tip: the stiffness profile of both shape terms).
float root_to_tip(float root, float tip, uint i, uint vcount) {
    return root + (tip - root) * (float(i) / float(vcount - 1u));
}

vec3 xform_point(mat4 m, vec3 p) {
    return (m * vec4(p, 1.0)).xyz;
}

// As UNION_CUTOFF_SHELLS in kernel.rs.
const float UNION_CUTOFF_SHELLS = 10.0;

// First-order signed distance to collider k placed by the head (x: distance, m; yzw: outward
// normal), or false when it is out of reach (`reach_m` beyond its bounding sphere).
bool ellipsoid_distance(SimStep u, uint k, vec3 x, float reach_m, vec3 root_world,
                        vec3 fallback_dir, out float dist, out vec3 n) {
    Collider c = colliders.data[k];
    vec3 centre = xform_point(u.head_end, c.centre_head.xyz);
    vec3 d = x - centre;
    float reach = c.centre_head.w + reach_m;
    if (dot(d, d) >= reach * reach) {
        return false;
    }
    mat3 rot = mat3(u.head_end);
    vec3 w0 = rot * c.scaled_axes[0].xyz;
    vec3 w1 = rot * c.scaled_axes[1].xyz;
    vec3 w2 = rot * c.scaled_axes[2].xyz;
    vec3 uc = vec3(dot(w0, d), dot(w1, d), dot(w2, d));
    float g = length(uc);
    // g times the gradient of g.
    vec3 grad = w0 * uc.x + w1 * uc.y + w2 * uc.z;
    float grad_len = length(grad);
    if (length(d) > DEGENERATE_LENGTH_M && grad_len > 0.0) {
        dist = (g - 1.0) * g / grad_len;
        n = grad / grad_len;
    } else {
        vec3 to_root = root_world - centre;
        float l = length(to_root);
        n = (l > DEGENERATE_LENGTH_M) ? to_root / l : fallback_dir;
        dist = -1.0 / length(vec3(dot(w0, n), dot(w1, n), dot(w2, n)));
    }
    return true;
}

// The colliders' smooth union (log-sum-exp with a running maximum) as in kernel.rs.
bool union_distance(SimStep u, vec3 x, vec3 root_world, vec3 fallback_dir, out float dist,
                    out vec3 n) {
    float m = u.collision_margin_m;
    float shell = u.contact_shell_m;
    float cutoff = m + UNION_CUTOFF_SHELLS * shell;
    bool hit = false;
    float top = 0.0;
    float sum = 0.0;
    vec3 sum_n = vec3(0.0);
    // The point's cell in head space (the head is rigid: the inverse rotation is the transpose).
    uint first = 0u;
    uint count = u.collider_count;
    bool listed = (u.flags & FLAG_ALL_COLLIDERS) == 0u;
    if (listed) {
        vec3 x_head = transpose(mat3(u.head_end)) * (x - u.head_end[3].xyz);
        vec3 f = (x_head - grid.lo_cell.xyz) / grid.lo_cell.w;
        if (any(lessThan(f, vec3(0.0))) || any(greaterThanEqual(f, vec3(grid.dims.xyz)))) {
            return false;
        }
        uvec3 c = uvec3(f);
        uint cell = (c.z * grid.dims.y + c.y) * grid.dims.x + c.x;
        first = grid.data[2u * cell];
        count = grid.data[2u * cell + 1u];
    }
    for (uint j = 0u; j < count; ++j) {
        uint k = listed ? grid.data[first + j] : j;
        float d;
        vec3 nk;
        if (!ellipsoid_distance(u, k, x, cutoff, root_world, fallback_dir, d, nk) || d >= cutoff) {
            continue;
        }
        if (shell <= 0.0) {
            if (!hit || d < top) {
                top = d;
                sum = 1.0;
                sum_n = nk;
            }
        } else {
            float e = -(d - m) / shell;
            if (!hit) {
                top = e;
                sum = 1.0;
                sum_n = nk;
            } else if (e > top) {
                float f = exp(top - e);
                top = e;
                sum = sum * f + 1.0;
                sum_n = sum_n * f + nk;
            } else {
                float f = exp(e - top);
                sum += f;
                sum_n += nk * f;
            }
        }
        hit = true;
    }
    if (!hit) {
        return false;
    }
    dist = (shell <= 0.0) ? top : m - shell * (top + log(sum));
    float len = length(sum_n);
    n = (len > DEGENERATE_LENGTH_M) ? sum_n / len : fallback_dir;
    return true;
}

// Contacts, the DFTL velocity correction from the child's constraint correction (zero for the
// other solvers and the tip) and the velocity clamp of free vertex `i`, whose constrained
// position is `x` and previous position `p`; writes both.
void finalize_vertex(SimStep u, uint base, uint i, vec3 x, vec3 p, vec3 child_correction,
                     vec3 root_world, vec3 fallback_dir) {
    float m = u.collision_margin_m;
    float shell = u.contact_shell_m;
    for (uint pass = 0u; pass < COLLISION_PASSES; ++pass) {
        float dist;
        vec3 n;
        if (!union_distance(u, x, root_world, fallback_dir, dist, n) || dist >= m + shell) {
            continue;
        }
        float depth = max(m - dist, 0.0);
        vec3 pushed = x + n * depth;
        vec3 surface_disp = pushed - xform_point(u.collider_prev_from_end, pushed);
        float approach_n = dot(x - p - surface_disp, n);
        vec3 rel = pushed - p - surface_disp;
        vec3 tangential = rel - n * dot(rel, n);
        float t_len = length(tangential);
        vec3 outp = pushed;
        if (t_len > DEGENERATE_LENGTH_M) {
            // Coulomb (bounded by the push depth) plus viscous, fading across the shell.
            float fade = (shell > 0.0) ? min((m + shell - dist) / shell, 1.0) : 1.0;
            float removed = min(u.friction * depth + t_len * (1.0 - u.contact_tangent_scale) * fade,
                                t_len);
            outp -= tangential * (removed / t_len);
        }
        if (dist < m) {
            float rel_out_n = dot(outp - p - surface_disp, n);
            p += n * (rel_out_n - max(approach_n, 0.0));
        }
        x = outp;
    }
    // v_i -= s d_(i+1) / h on the previous position, after the contacts (see kernel.rs).
    p += child_correction * u.ftl_velocity_correction;
    // Linear velocity clamp: keep the direction, cap the length.
    vec3 v = x - p;
    float vlen = length(v);
    if (vlen > u.max_step_displacement_m) {
        p = x - v * (u.max_step_displacement_m / vlen);
    }
    positions.data[base + i].xyz = x;
    prev_positions.data[base + i].xyz = p;
}

// Teleport: carries vertex i rigidly by the whole jump (the root lands on its pin).
void teleport_vertex(SimStep u, uint base, uint i, vec3 root_world) {
    positions.data[base + i].xyz = xform_point(u.transfer, positions.data[base + i].xyz);
    prev_positions.data[base + i].xyz = xform_point(u.transfer, prev_positions.data[base + i].xyz);
    if (i == 0u) {
        positions.data[base].xyz = root_world;
    }
}

// Pins and predicts vertex i: the root and pinned vertices are kinematic; a free vertex gets
// the head-motion transfer, Verlet with damping, shape damping, gravity and wind drag, and the
// implicit global shape blend.
void predict_vertex(SimStep u, uint base, uint i, uint vcount, vec3 root_world, vec3 air) {
    if (i == 0u) {
        // Root: kinematic, its previous position is where it was.
        prev_positions.data[base].xyz = positions.data[base].xyz;
        positions.data[base].xyz = root_world;
        return;
    }
    vec3 rest_i = rest_positions.data[base + i].xyz;
    if (positions.data[base + i].w == 0.0) {
        // A pinned vertex (inverse mass 0): kinematic like the root.
        prev_positions.data[base + i].xyz = positions.data[base + i].xyz;
        positions.data[base + i].xyz = xform_point(u.head_end, rest_i);
        return;
    }
    vec3 x = xform_point(u.transfer, positions.data[base + i].xyz);
    vec3 p = xform_point(u.transfer, prev_positions.data[base + i].xyz);
    vec3 disp = x - p;
    if (u.shape_velocity_scale < 1.0) {
        // Shape damping of the velocity relative to the head-carried rest point.
        vec3 rest_disp = (xform_point(u.head_end, rest_i)
            - xform_point(u.transfer, xform_point(u.head_start, rest_i))) * u.prev_over_this_step;
        disp = rest_disp + (disp - rest_disp) * u.shape_velocity_scale;
    }
    vec3 accel = u.gravity_mps2.xyz;
    if (u.wind_drag_per_s > 0.0) {
        accel += (air - disp * u.inv_prev_step_per_s) * u.wind_drag_per_s;
    }
    vec3 predicted = x + disp * u.velocity_scale + accel * u.accel_scale_s2;
    // Global shape force toward the head-carried rest position (stiffness linear root -> tip),
    // integrated implicitly: a blend toward the target by k a / (1 + k a).
    float k = root_to_tip(u.shape_stiffness_root_per_s2, u.shape_stiffness_tip_per_s2, i, vcount);
    if (k > 0.0) {
        float ka = k * u.accel_scale_s2;
        predicted += (xform_point(u.head_end, rest_i) - predicted) * (ka / (1.0 + ka));
    }
    positions.data[base + i].xyz = predicted;
    prev_positions.data[base + i].xyz = x;
}

// The minimal rotation taking unit a onto unit b (kernel.rs rotation_arc: Rodrigues, a half
// turn about a perpendicular axis for opposite vectors).
mat3 rotation_arc(vec3 a, vec3 b) {
    float c = dot(a, b);
    if (c < -1.0 + 1e-6) {
        vec3 helper = (abs(a.x) < 0.9) ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
        vec3 n = normalize(cross(a, helper));
        return mat3(n * (2.0 * n.x), n * (2.0 * n.y), n * (2.0 * n.z)) - mat3(1.0);
    }
    vec3 v = cross(a, b);
    float k = 1.0 / (1.0 + c);
    float vv = dot(v, v);
    return mat3(vec3(1.0, 0.0, 0.0) * (1.0 - k * vv) + vec3(0.0, v.z, -v.y) + v * (k * v.x),
                vec3(0.0, 1.0, 0.0) * (1.0 - k * vv) + vec3(-v.z, 0.0, v.x) + v * (k * v.y),
                vec3(0.0, 0.0, 1.0) * (1.0 - k * vv) + vec3(v.y, -v.x, 0.0) + v * (k * v.z));
}

// The local bending sweep root to tip over the predicted positions (kernel.rs bend_strand): each
// segment is pulled toward its rest offset carried by a frame parallel-transported from the head.
void bend_strand(SimStep u, uint base, uint vcount) {
    mat3 frame = mat3(u.head_end);
    for (uint j = 0u; j + 1u < vcount; ++j) {
        vec3 e = rest_positions.data[base + j + 1u].xyz - rest_positions.data[base + j].xyz;
        vec3 rest_dir = frame * e;
        vec4 a = positions.data[base + j];
        vec4 b = positions.data[base + j + 1u];
        float k = root_to_tip(u.bend_stiffness_root_per_s2, u.bend_stiffness_tip_per_s2, j + 1u, vcount);
        if (a.w + b.w > 0.0 && k > 0.0) {
            float ks = k * u.bend_step_s2;
            vec3 gap = a.xyz + rest_dir - b.xyz;
            if (u.bend_model == BEND_TRESSFX) {
                // TressFX: a fixed blend shared by inverse mass.
                vec3 pull = gap * (ks / (1.0 + ks) / (a.w + b.w));
                b.xyz += pull * b.w;
                a.xyz -= pull * a.w;
                positions.data[base + j].xyz = a.xyz;
            } else {
                // XPBD with the parent held: the implicit spring toward the target and dashpot
                // toward the parent's motion (q); a pinned parent's previous position is not yet
                // carried by the transfer, a free one's is.
                float hc = u.step_s * 2.0 * u.bend_damping_ratio * sqrt(k);
                vec3 parent_prev = prev_positions.data[base + j].xyz;
                if (a.w == 0.0) {
                    parent_prev = xform_point(u.transfer, parent_prev);
                }
                vec3 q = prev_positions.data[base + j + 1u].xyz + (a.xyz - parent_prev);
                b.xyz += (gap * ks + (q - b.xyz) * hc) * (b.w / (1.0 + b.w * (ks + hc)));
            }
            positions.data[base + j + 1u].xyz = b.xyz;
        }
        vec3 d = b.xyz - a.xyz;
        float d_len = length(d);
        float e_len = length(rest_dir);
        if (d_len > DEGENERATE_LENGTH_M && e_len > DEGENERATE_LENGTH_M) {
            frame = rotation_arc(rest_dir / e_len, d / d_len) * frame;
        }
    }
}

// Gauss-Seidel / XPBD distance constraints over the whole strand, in place.
void solve_chain_gauss_seidel(SimStep u, uint base, uint vcount, vec3 fallback_dir) {
    float alpha = (u.solver_kind == SOLVER_XPBD) ? u.xpbd_alpha_tilde : 0.0;
    for (uint i = 0u; i < vcount; ++i) {
        xpbd_lambda.data[base + i] = 0.0;
    }
    for (uint it = 0u; it < u.iterations; ++it) {
        for (uint i = 1u; i < vcount; ++i) {
            float w0 = positions.data[base + i - 1u].w;
            float w1 = positions.data[base + i].w;
            if (w0 + w1 == 0.0) {
                continue;  // two pins hold their segment
            }
            vec3 d = positions.data[base + i].xyz - positions.data[base + i - 1u].xyz;
            float len = length(d);
            vec3 n = (len > DEGENERATE_LENGTH_M) ? d / len : fallback_dir;
            float c = len - rest_lengths.data[base + i];
            float dl = (-c - alpha * xpbd_lambda.data[base + i]) / (w0 + w1 + alpha);
            xpbd_lambda.data[base + i] += dl;
            positions.data[base + i - 1u].xyz -= n * (w0 * dl);
            positions.data[base + i].xyz += n * (w1 * dl);
        }
    }
}

// Follow the leader's target for vertex i from its (constrained) parent: a pinned vertex keeps
// its place and the chain continues from it as from a root.
vec3 ftl_target_of(uint base, uint i, vec3 parent, vec3 fallback_dir) {
    vec3 xi = positions.data[base + i].xyz;
    if (positions.data[base + i].w == 0.0) {
        return xi;
    }
    vec3 d = xi - parent;
    float len = length(d);
    vec3 n = (len > DEGENERATE_LENGTH_M) ? d / len : fallback_dir;
    return parent + n * rest_lengths.data[base + i];
}

void main_per_strand(SimStep u) {
    uint s = linear_invocation_index();
    if (s >= u.strand_count) {
        return;
    }
    uint vcount = u.vertices_per_strand;
    uint base = s * vcount;
    vec3 root_world = xform_point(u.head_end, roots.data[s].position_head.xyz);
    vec3 fallback_dir = mat3(u.head_end) * roots.data[s].direction_head.xyz;

    if ((u.flags & FLAG_TELEPORT) != 0u) {
        for (uint i = 0u; i < vcount; ++i) {
            teleport_vertex(u, base, i, root_world);
        }
        return;
    }
    vec3 air = air_velocity(u, s);
    for (uint i = 0u; i < vcount; ++i) {
        predict_vertex(u, base, i, vcount, root_world, air);
    }
    if (u.bend_model != 0u) {
        bend_strand(u, base, vcount);
    }

    if (u.solver_kind == SOLVER_GAUSS_SEIDEL || u.solver_kind == SOLVER_XPBD) {
        solve_chain_gauss_seidel(u, base, vcount, fallback_dir);
        for (uint i = 1u; i < vcount; ++i) {
            if (positions.data[base + i].w != 0.0) {
                finalize_vertex(u, base, i, positions.data[base + i].xyz,
                                prev_positions.data[base + i].xyz, vec3(0.0), root_world,
                                fallback_dir);
            }
        }
    } else {
        // Follow the leader, finalizing each vertex once its child's correction is known. The
        // constraint chain runs on the constrained (not yet pushed out) positions, as in the
        // reference, where every contact comes after the whole chain.
        vec3 parent = positions.data[base].xyz;
        vec3 pending_x = parent;
        vec3 pending_p = parent;
        bool pending_free = false;  // vertex i - 1 is free and waits for its child's correction
        for (uint i = 1u; i < vcount; ++i) {
            vec3 xi = positions.data[base + i].xyz;
            vec3 target_pos = ftl_target_of(base, i, parent, fallback_dir);
            if (pending_free) {
                finalize_vertex(u, base, i - 1u, pending_x, pending_p, target_pos - xi, root_world,
                                fallback_dir);
            }
            pending_x = target_pos;
            pending_p = prev_positions.data[base + i].xyz;
            pending_free = positions.data[base + i].w != 0.0;
            parent = target_pos;
        }
        if (pending_free) {
            finalize_vertex(u, base, vcount - 1u, pending_x, pending_p, vec3(0.0), root_world,
                            fallback_dir);
        }
    }
}

// Workgroup barrier that also makes this invocation's buffer and shared writes visible to the
// others (every invocation of the workgroup reaches it: no early returns in main_vertex_lanes).
void lanes_barrier() {
    memoryBarrierBuffer();
    memoryBarrierShared();
    barrier();
}

void main_vertex_lanes(SimStep u) {
    uint strands_per_group = 64u / VERTEX_LANES;
    uint local_strand = gl_LocalInvocationID.x / VERTEX_LANES;
    uint lane = gl_LocalInvocationID.x % VERTEX_LANES;
    uint s = linear_workgroup_index() * strands_per_group + local_strand;
    bool in_range = s < u.strand_count;
    uint vcount = u.vertices_per_strand;
    uint base = s * vcount;
    uint shared_base = local_strand * vcount;
    vec3 root_world = vec3(0.0);
    vec3 fallback_dir = vec3(0.0, 0.0, 1.0);
    if (in_range) {
        root_world = xform_point(u.head_end, roots.data[s].position_head.xyz);
        fallback_dir = mat3(u.head_end) * roots.data[s].direction_head.xyz;
    }
    if ((u.flags & FLAG_TELEPORT) != 0u) {
        // The same for the whole dispatch: a uniform branch, no barrier inside.
        if (in_range) {
            for (uint i = lane; i < vcount; i += VERTEX_LANES) {
                teleport_vertex(u, base, i, root_world);
            }
        }
        return;
    }
    if (in_range) {
        vec3 air = air_velocity(u, s);
        for (uint i = lane; i < vcount; i += VERTEX_LANES) {
            predict_vertex(u, base, i, vcount, root_world, air);
        }
    }
    lanes_barrier();
    bool gauss_seidel = u.solver_kind == SOLVER_GAUSS_SEIDEL || u.solver_kind == SOLVER_XPBD;
    if (in_range && lane == 0u) {
        if (u.bend_model != 0u) {
            bend_strand(u, base, vcount);
        }
        if (gauss_seidel) {
            solve_chain_gauss_seidel(u, base, vcount, fallback_dir);
        } else {
            // The chain alone; positions stay predicted so that each child's correction
            // (target - predicted) is known before any vertex moves.
            vec3 parent = positions.data[base].xyz;
            ftl_child_correction[shared_base + vcount - 1u] = vec3(0.0);
            for (uint i = 1u; i < vcount; ++i) {
                vec3 target_pos = ftl_target_of(base, i, parent, fallback_dir);
                ftl_target[shared_base + i] = target_pos;
                ftl_child_correction[shared_base + i - 1u] = target_pos - positions.data[base + i].xyz;
                parent = target_pos;
            }
        }
    }
    lanes_barrier();
    if (in_range) {
        for (uint i = lane; i < vcount; i += VERTEX_LANES) {
            if (i == 0u || positions.data[base + i].w == 0.0) {
                continue;  // the root and the pins are placed
            }
            if (gauss_seidel) {
                finalize_vertex(u, base, i, positions.data[base + i].xyz,
                                prev_positions.data[base + i].xyz, vec3(0.0), root_world,
                                fallback_dir);
            } else {
                finalize_vertex(u, base, i, ftl_target[shared_base + i], prev_positions.data[base + i].xyz,
                                ftl_child_correction[shared_base + i], root_world, fallback_dir);
            }
        }
    }
}

void main() {
    // One copy of this step's data; the compiler keeps only the members it uses.
    SimStep u = steps.data[pc.step_index];
    if (VERTEX_LANES == 1u) {
        main_per_strand(u);
    } else {
        main_vertex_lanes(u);
    }
}
