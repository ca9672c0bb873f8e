//! Contact-true kinematics: hooves planted where the KGTS flags contact, the trunk moving with
//! the legs (docs/kgts-runtime.md "Planting"; the Python reference `kgts/planting.py`, which
//! these functions follow formula by formula: `tests/vectors/` hold both to 1e-9).
//!
//! Everything is a function of the global stage sigma (and of the clock through the trunk's
//! forward travel), so a pose does not depend on the frames before it; the caches below only
//! keep values that are constant over a limb's cycle (its plant, its offsets at lift-off and
//! at the cycle's end), keyed by the cycle's touchdown stage.

use std::sync::Arc;

use crate::kgts::{Frame, Kgts};
use crate::library::{Geometry, PlantSettings, Skeleton, LIMBS};
use crate::path::lean;
use crate::pose::{sin_cos, Mat3, Vec3};
use crate::terrain::Ground;

/// The path's frame under a trunk: origin x, y, heading, mean curvature (`Path::trunk_frame`).
type TrunkFrame = (f64, f64, f64, f64);
/// A chain's joint positions (one per bone, up to 8) and its end: the hoof's angle and the
/// sole centre (`chain_points`).
type Joints = [(f64, f64); 8];
type ChainEnd = (f64, (f64, f64));

/// Cost of changing a joint's angle by the role of the bone it moves (`ROLE_COST`).
fn role_cost(role: &str) -> f64 {
    match role {
        "metacarpus" => 4.0,
        "pastern" => 0.5,
        _ => 1.0,
    }
}

fn smoothstep(x: f64) -> f64 {
    let c = x.clamp(0.0, 1.0);
    c * c * (3.0 - 2.0 * c)
}

/// 0 below 0, 1 above 1, x (2 - x) between (`ease_out`).
fn ease_out(x: f64) -> f64 {
    let c = x.clamp(0.0, 1.0);
    c * (2.0 - c)
}

#[inline]
fn rot(a: f64, x: f64, z: f64) -> (f64, f64) {
    let (s, c) = sin_cos(a);
    (c * x - s * z, s * x + c * z)
}

/// One limb as a planar chain in its trunk segment's x-z plane (`LimbChain`).
#[derive(Debug, Clone)]
pub struct LimbChain {
    /// bone index of the trunk segment it hangs from
    pub segment: usize,
    pub root: Vec3,
    pub rest: Vec<f64>,
    /// bone k's joint in bone k-1's frame (x, z), k >= 1
    pub anchors: Vec<(f64, f64)>,
    pub dofs: Vec<Option<usize>>,
    pub cost: Vec<f64>,
    pub sole: (f64, f64),
    pub sole_x: (f64, f64),
    /// the abduction joint: (position in the chain, DOF index, lateral sign)
    pub abd: Option<(usize, usize, f64)>,
    /// half the sole's width
    pub half_width: f64,
    /// per bone, the slot (and sign) that drives its flexion DOF (the last one, as the
    /// reference's `slot_values_to_q` writes them in slot order)
    slots: Vec<Option<(usize, f64)>>,
    /// the bones with a free flexion DOF (`free[..n_free]`, proximal first) and each one's
    /// weight 1 / cost: what the solver loops over
    free: [usize; 8],
    weight: [f64; 8],
    n_free: usize,
}

/// The chain's points for flexion `q` (one per bone): joint positions, the hoof's angle and
/// the sole centre, in the frame `base` = (x, z, angle) of the first joint.
fn chain_points(
    c: &LimbChain,
    base: (f64, f64, f64),
    q: &[f64],
    joints: &mut [(f64, f64)],
) -> (f64, (f64, f64)) {
    let (mut x, mut z, mut a) = base;
    // zipped, not indexed: the loop runs without bounds checks (a herd frame makes ~20
    // of these calls a horse)
    let n = c.rest.len();
    let (rest, q, joints) = (&c.rest[..n], &q[..n], &mut joints[..n]);
    joints[0] = (x, z);
    a = a + rest[0] + q[0];
    let rest_q = rest[1..].iter().zip(&q[1..]);
    for ((joint, (r, qk)), &(ax, az)) in joints[1..].iter_mut().zip(rest_q).zip(&c.anchors) {
        let (dx, dz) = rot(a, ax, az);
        x += dx;
        z += dz;
        *joint = (x, z);
        a = a + r + qk;
    }
    let (sx, sz) = rot(a, c.sole.0, c.sole.1);
    (a, (x + sx, z + sz))
}

/// Residual (m; the sole angle's in `angle_scale` metres per radian) at which a limb counts
/// as solved (`SOLVED`: 0.1 mm; the reference says why).
const SOLVED: f64 = 1e-4;
/// Times a step that does not lower the residual is halved before the frame stops
/// (`HALVINGS`).
const HALVINGS: usize = 5;

/// `solve_limb`: damped least squares from `q` (in place) to the sole at `target` with the
/// hoof at `angle`, up to `iterations` steps, none once solved; a step is taken only where it
/// lowers the squared residual, else halved up to `HALVINGS` times, and a limb no step
/// improves stops there (the reference's module doc says why). `joints` and `end` are the
/// chain's points at `q` (`chain_points`), which the caller has already; returned as they are
/// at the solved `q`.
#[allow(clippy::too_many_arguments)]
fn solve_limb(
    c: &LimbChain,
    base: (f64, f64, f64),
    q: &mut [f64],
    target: (f64, f64),
    angle: f64,
    st: &PlantSettings,
    mut joints: Joints,
    mut end: ChainEnd,
) -> (Joints, ChainEnd) {
    let n = c.rest.len();
    let l = st.angle_scale;
    let lam = st.damping;
    let m = c.n_free;
    let (free, weight) = (&c.free[..m], &c.weight[..m]);
    // whole fixed-size arrays: copied inline, where a slice of length n calls memcpy
    let mut qa = [0.0; 8];
    qa[..n].copy_from_slice(q);
    for _ in 0..st.iterations {
        let (a, (ex, ez)) = end;
        let (rx, rz, ra) = (target.0 - ex, target.1 - ez, l * (angle - a));
        if rx.abs().max(rz.abs()).max(ra.abs()) <= SOLVED {
            break;
        }
        let err = rx * rx + rz * rz + ra * ra;
        let (mut a00, mut a01, mut a02, mut a11, mut a12, mut a22) = (lam, 0.0, 0.0, lam, 0.0, lam);
        // the Jacobian's columns and J W J^T, summed in the order of the free DOFs (as the
        // Python reference)
        let (mut jxs, mut jzs) = ([0.0; 8], [0.0; 8]);
        let mut s00 = 0.0;
        let mut s01 = 0.0;
        let mut s02 = 0.0;
        let mut s11 = 0.0;
        let mut s12 = 0.0;
        let mut s22 = 0.0;
        for i in 0..m {
            let (jxk, jzk) = joints[free[i]];
            let w = weight[i];
            let jx = -(ez - jzk);
            let jz = ex - jxk;
            jxs[i] = jx;
            jzs[i] = jz;
            s00 += w * jx * jx;
            s01 += w * jx * jz;
            s02 += w * jx * l;
            s11 += w * jz * jz;
            s12 += w * jz * l;
            s22 += w * l * l;
        }
        a00 += s00;
        a01 += s01;
        a02 += s02;
        a11 += s11;
        a12 += s12;
        a22 += s22;
        let c00 = a11 * a22 - a12 * a12;
        let c01 = a02 * a12 - a01 * a22;
        let c02 = a01 * a12 - a02 * a11;
        let c11 = a00 * a22 - a02 * a02;
        let c12 = a01 * a02 - a00 * a12;
        let c22 = a00 * a11 - a01 * a01;
        let det = a00 * c00 + a01 * c01 + a02 * c02;
        let y0 = (c00 * rx + c01 * rz + c02 * ra) / det;
        let y1 = (c01 * rx + c11 * rz + c12 * ra) / det;
        let y2 = (c02 * rx + c12 * rz + c22 * ra) / det;
        let mut step = [0.0; 8];
        for i in 0..m {
            step[i] = weight[i] * (jxs[i] * y0 + jzs[i] * y1 + l * y2);
        }
        // take the step where it lowers the residual, else halve it
        let mut scale = 1.0;
        let mut taken = false;
        let mut trial_joints = [(0.0, 0.0); 8];
        for _ in 0..=HALVINGS {
            let mut trial = qa;
            for i in 0..m {
                trial[free[i]] = qa[free[i]] + scale * step[i];
            }
            let trial_end = chain_points(c, base, &trial[..n], &mut trial_joints[..n]);
            let (at, (xt, zt)) = trial_end;
            let (ux, uz, ua) = (target.0 - xt, target.1 - zt, l * (angle - at));
            if ux * ux + uz * uz + ua * ua < err {
                qa = trial;
                joints = trial_joints;
                end = trial_end;
                taken = true;
                break;
            }
            scale *= 0.5;
        }
        if !taken {
            break; // no step lowers its residual: it stops here
        }
    }
    q.copy_from_slice(&qa[..n]);
    (joints, end)
}

/// How far (m) the sole may miss for the abduction its solve changed (`ABD_TOLERANCE`), and
/// the passes at most (`ABD_PASSES`).
const ABD_TOLERANCE: f64 = 1e-4;
const ABD_PASSES: usize = 3;
/// stages after lift-off over which the reach guard lets go of a lifted limb (`GUARD_RELEASE`)
const GUARD_RELEASE: f64 = 30.0;
/// Part 1: the stance's mean sole from this many midpoint samples, and the stages after
/// touchdown over which a limb's offset settles on it (`STANCE_SAMPLES`, `STANCE_SETTLE`).
const STANCE_SAMPLES: usize = 8;
const STANCE_SETTLE: f64 = 12.0;
/// The reach guard's passes (`GUARD_PASSES`).
const GUARD_PASSES: usize = 3;

/// A limb cycle's kinematic soles (`Cycle::soles`): (x, z) at touchdown, the stance's mean,
/// and at the cycle's end.
#[derive(Debug, Clone, Copy, Default)]
struct CycleSoles {
    touch: (f64, f64),
    mean: (f64, f64),
    end: (f64, f64),
}
/// The largest abduction either way (rad; `ABD_LIMIT`).
const ABD_LIMIT: f64 = 30.0 * std::f64::consts::PI / 180.0;

/// How far the sole's lowest corner lies below its centre, along `up` (`_sole_drop`).
fn sole_drop(c: &LimbChain, a: f64, theta: f64, angle: f64, up: Vec3) -> f64 {
    let d = angle - a;
    let (sd, cd) = sin_cos(d);
    let (st, ct) = sin_cos(theta);
    let (sa, ca) = sin_cos(a);
    let zx = up[0] * (ca * cd - sa * ct * sd) - up[1] * st * sd + up[2] * (sa * cd + ca * ct * sd);
    let zy = -up[0] * sa * st + up[1] * ct + up[2] * ca * st;
    let heel = c.sole_x.0 - c.sole.0;
    let toe = c.sole_x.1 - c.sole.0;
    -(heel * zx).min(toe * zx) + c.half_width * zy.abs()
}

/// `_abduct`: (abduction angle, the in-plane target, the target's distance from its joint)
/// for the sole centre at `target` (trunk frame), raised
/// by max(0, need + drop) along `up` (the drop measured along `ground_up`); `joints`: the
/// chain's joints at `q`.
#[allow(clippy::too_many_arguments)]
fn abduct(
    c: &LimbChain,
    base: (f64, f64, f64),
    q: &[f64],
    joints: &[(f64, f64)],
    target: Vec3,
    angle: f64,
    up: Vec3,
    need: f64,
    ground_up: Vec3,
) -> (f64, (f64, f64), f64) {
    let (m, a) = match c.abd {
        None => (0, 0.0),
        Some((m, _, _)) => {
            // summed in the reference's order
            let acc = c.rest[..=m]
                .iter()
                .zip(&q[..=m])
                .fold(0.0, |acc, (r, qj)| acc + (r + qj));
            (m, base.2 + acc)
        }
    };
    let (jx, jz) = joints[m];
    let (uz, ux) = sin_cos(a);
    let mut theta = 0.0;
    let (mut along, mut across, mut lat) = (0.0, 0.0, 0.0);
    for pass in 0..2 {
        let before = theta;
        let lift = (need + sole_drop(c, a, theta, angle, ground_up)).max(0.0);
        let (tx, ty, tz) = (
            target[0] + lift * up[0],
            target[1] + lift * up[1],
            target[2] + lift * up[2],
        );
        if c.abd.is_none() {
            return (0.0, (tx, tz), 0.0);
        }
        lat = ty - c.root[1];
        along = (tx - jx) * ux + (tz - jz) * uz;
        across = -(tx - jx) * uz + (tz - jz) * ux;
        theta = lat.atan2(-across).clamp(-ABD_LIMIT, ABD_LIMIT);
        if pass == 0 && theta == before {
            break; // the second pass would repeat the first (a target in the limb's plane)
        }
    }
    // where the abduction stops at its limit, keep the target's height below the joint
    // (r cos theta = -across), not its distance: the hoof falls short inwards, not low
    let held = theta.abs() >= ABD_LIMIT && across < 0.0;
    let r = if held {
        -across / theta.cos()
    } else {
        (across * across + lat * lat).sqrt()
    };
    (
        theta,
        (jx + along * ux + r * uz, jz + along * uz - r * ux),
        (along * along + r * r).sqrt(),
    )
}

/// `reach_limb`: the flexion (in place, from the kinematic `q`, whose chain points are
/// `joints` and `end`) and the abduction DOF value that put the sole centre at `target`
/// (trunk frame) with the hoof at `angle`.
#[allow(clippy::too_many_arguments)]
fn reach_limb(
    c: &LimbChain,
    base: (f64, f64, f64),
    q: &mut [f64],
    target: Vec3,
    angle: f64,
    st: &PlantSettings,
    (up, ground_up): (Vec3, Vec3),
    need: f64,
    mut joints: Joints,
    mut end: ChainEnd,
) -> f64 {
    let n = c.rest.len();
    let (mut theta, mut plane, arm) =
        abduct(c, base, q, &joints[..n], target, angle, up, need, ground_up);
    let Some((_, _, sign)) = c.abd else {
        solve_limb(c, base, q, plane, angle, st, joints, end);
        return theta;
    };
    for p in 0..ABD_PASSES {
        (joints, end) = solve_limb(c, base, q, plane, angle, st, joints, end);
        if p == ABD_PASSES - 1 {
            break;
        }
        let (theta2, plane2, _) =
            abduct(c, base, q, &joints[..n], target, angle, up, need, ground_up);
        if arm * (theta2 - theta).abs() <= ABD_TOLERANCE {
            break;
        }
        theta = theta2;
        plane = plane2;
    }
    theta * sign
}

/// The planted pose of one horse at one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Planted {
    /// the root (thoracic) frame: rotation (row-major) and origin, model frame
    pub root_rot: Mat3,
    pub root_pos: Vec3,
    pub heave: f64,
    /// degrees
    pub pitch: f64,
    pub roll: f64,
    pub tuck: f64,
    /// each limb's plant this cycle (model frame, on the path)
    pub plants: [Vec3; 4],
    /// the trunk's heading (degrees) and the path's mean curvature under it (1/m)
    pub heading: f64,
    pub curvature: f64,
}

impl Planted {
    /// The vectors' form (tests/vectors/README.md "planted"), with the joint offsets `q`.
    pub fn to_json(&self, q: &[f64]) -> serde_json::Value {
        let mut root: Vec<f64> = self
            .root_rot
            .iter()
            .flat_map(|r| r.iter().copied())
            .collect();
        root.extend(self.root_pos);
        serde_json::json!({
            "root": root, "q": q, "plants": self.plants.to_vec(), "heave": self.heave,
            "pitch": self.pitch, "roll": self.roll, "tuck": self.tuck,
        })
    }
}

#[derive(Debug, Clone, Copy, Default)]
struct Cycle {
    start: f64,
    plant: Vec3,
    lift: f64,
    end: f64,
    /// the limb's kinematic soles at touchdown, the stance's mean (`STANCE_SAMPLES`) and at
    /// the cycle's end, in the frame of its first joint with its trunk segment unturned
    /// (constant over the cycle)
    soles: CycleSoles,
    /// its first joint's ground-plane position at lift-off, the trunk unguarded (the reach
    /// guard's hold on a lifted limb), once the cycle has lifted
    hip_lift: Option<[f64; 2]>,
    /// whether `plant` was taken (planting on)
    planted: bool,
}

/// Plants one horse's frames (`Planter` in kgts/planting.py).
#[derive(Debug, Clone)]
pub struct Planter {
    /// the limbs' chains: the skeleton's, shared by every planter cloned from this one (a
    /// herd's planters read one copy, which stays in cache)
    pub chains: Arc<Vec<LimbChain>>,
    z_rest: f64,
    lumbosacral: Option<usize>,
    sacral: Option<((f64, f64), f64)>,
    x_fore: f64,
    x_hind: f64,
    /// each limb's length from its first joint to its hoof joint, straightened
    length: [f64; 4],
    n_dof: usize,
    cache: [Option<Cycle>; 4],
    /// each limb's cycle before its cached one, kept for its soles: a plant's trunk at a
    /// past touchdown or lift-off reads the other limbs' cycles then, some already ended
    previous: [Option<Cycle>; 4],
    /// what the hooves stand on (flat unless `set_ground`)
    ground: Ground,
    /// where each limb's share of the trunk's height reads the ground: under its first
    /// joint at rest (thoracic frame x, y), so the trunk follows a slope
    ground_points: [(f64, f64); 4],
}

impl Planter {
    pub fn new(sk: &Skeleton) -> Planter {
        let mut chains = Vec::new();
        for limb in LIMBS {
            let bones: Vec<usize> = (0..sk.bones.len())
                .filter(|&i| sk.bones[i].limb.as_deref() == Some(limb))
                .collect();
            let first = &sk.bones[bones[0]];
            let segment = first.parent.expect("a limb hangs from the trunk");
            let (mut rest, mut anchors, mut dofs, mut cost) = (vec![], vec![], vec![], vec![]);
            let mut abd = None;
            for (k, &i) in bones.iter().enumerate() {
                let b = &sk.bones[i];
                let parent = &sk.bones[b.parent.expect("a parent")];
                rest.push((b.rest_angle_deg - parent.rest_angle_deg).to_radians());
                let j = b.joint.as_ref().expect("a joint");
                if k > 0 {
                    anchors.push((j.anchor[0], j.anchor[2]));
                }
                let flex = &j.dofs[0];
                dofs.push(if flex.locked { None } else { Some(flex.index) });
                cost.push(role_cost(&b.role));
                if abd.is_none() && j.dofs.len() > 1 && j.dofs[1].kind == "abd" {
                    // locked for the physics; the kinematic runtime turns with it
                    abd = Some((k, j.dofs[1].index, j.lateral_sign));
                }
            }
            // the solver's free DOFs and their weights
            let (mut free, mut weight, mut n_free) = ([0; 8], [0.0; 8], 0);
            for (k, (d, w)) in dofs.iter().zip(&cost).enumerate() {
                if d.is_some() {
                    (free[n_free], weight[n_free]) = (k, 1.0 / w);
                    n_free += 1;
                }
            }
            let hoof = &sk.bones[*bones.last().expect("a hoof")];
            let (c, size) = match hoof.geometry {
                Geometry::Box { center, size } => (center, size),
                Geometry::Capsule { .. } => ([0.0; 3], [0.0; 3]),
            };
            let x0 = c[0] - size[0] / 2.0;
            let x1 = c[0] + size[0] / 2.0;
            let zs = c[2] - size[2] / 2.0;
            // the mean of the four corners' x, as the reference takes it
            let xc = ((x0 + x0) + (x1 + x1)) / 4.0;
            let root = first.joint.as_ref().expect("a joint").anchor;
            chains.push(LimbChain {
                segment,
                root,
                rest,
                anchors,
                dofs,
                cost,
                sole: (xc, zs),
                sole_x: (x0, x1),
                abd,
                // the corners' y extent, as the reference takes it
                half_width: ((c[1] + size[1] / 2.0) - (c[1] - size[1] / 2.0)) / 2.0,
                slots: Vec::new(),
                free,
                weight,
                n_free,
            });
        }
        let sacral = sk.bones.iter().position(|b| b.role == "sacral").map(|i| {
            let b = &sk.bones[i];
            let j = b.joint.as_ref().expect("a joint");
            (
                (j.anchor[0], j.anchor[2]),
                (b.rest_angle_deg - sk.bones[0].rest_angle_deg).to_radians(),
            )
        });
        let lumbosacral = sk
            .bones
            .iter()
            .filter_map(|b| b.joint.as_ref())
            .find(|j| j.name == "trunk_lumbosacral")
            .map(|j| j.dofs[0].index);
        let mut p = Planter {
            chains: Arc::new(Vec::new()),
            z_rest: sk.rest_root_position[2],
            lumbosacral,
            sacral,
            x_fore: 0.0,
            x_hind: 0.0,
            length: [0.0; 4],
            n_dof: sk.dof_order.len(),
            cache: [None; 4],
            previous: [None; 4],
            ground: Ground::Flat,
            ground_points: [(0.0, 0.0); 4],
        };
        for c in chains.iter_mut() {
            c.slots = c
                .dofs
                .iter()
                .map(|d| {
                    d.and_then(|dof| {
                        // the slot (and its sign) that drives this flexion DOF
                        sk.curve_slots
                            .iter()
                            .enumerate()
                            .filter(|(_, slot)| slot.dof_index == dof)
                            .map(|(s, slot)| (s, slot.sign))
                            .next_back()
                    })
                })
                .collect();
        }
        p.chains = Arc::new(chains);
        let r: Vec<f64> = (0..4).map(|k| p.root_in_thoracic(k, 0.0).0).collect();
        p.x_fore = (r[0] + r[1]) / 2.0;
        p.x_hind = (r[2] + r[3]) / 2.0;
        for (k, gp) in p.ground_points.iter_mut().enumerate() {
            *gp = (r[k], p.chains[k].root[1]);
        }
        for k in 0..4 {
            p.length[k] = p.chains[k]
                .anchors
                .iter()
                .map(|&(ax, az)| ax.hypot(az))
                .sum();
        }
        p
    }

    /// The ground the hooves stand on from now on (the plants cached so far are dropped).
    pub fn set_ground(&mut self, ground: Ground) {
        self.ground = ground;
        self.forget();
    }

    /// Drops the cached plants (a new run: its cycles may repeat an old run's stages).
    pub fn forget(&mut self) {
        self.cache = [None; 4];
        self.previous = [None; 4];
    }

    /// The ground's height under track point (x, y), queried where the path lays it.
    #[inline]
    fn ground_at(&self, kg: &Kgts, x: f64, y: f64) -> f64 {
        if self.ground.is_flat() {
            return 0.0;
        }
        let (wx, wy) = kg.path().bend(x, y);
        self.ground.height(wx, wy)
    }

    /// (height, slope, gradient) of the ground under limb k's sole centre at world (x, y)
    /// facing `heading` (`Planter.stand`): zeros on flat ground.
    fn stand(&self, k: usize, x: f64, y: f64, heading: f64) -> (f64, f64, (f64, f64)) {
        if self.ground.is_flat() {
            return (0.0, 0.0, (0.0, 0.0));
        }
        let g = &self.ground;
        let c = &self.chains[k];
        let e = 0.5 * (c.sole_x.1 - c.sole_x.0);
        let sx = (g.height(x + e, y) - g.height(x - e, y)) / (2.0 * e);
        let sy = (g.height(x, y + e) - g.height(x, y - e)) / (2.0 * e);
        let (sh, ch) = sin_cos(heading);
        let along = sx * ch + sy * sh;
        (g.height(x, y), along.atan(), (sx, sy))
    }

    /// (x, z, angle) of chain k's first joint and its segment's turn, thoracic frame.
    fn root_in_thoracic(&self, k: usize, tuck: f64) -> (f64, f64, f64) {
        let c = &self.chains[k];
        match self.sacral {
            Some(((sx, sz), rest)) if c.segment != 0 => {
                let a = rest + tuck;
                let (dx, dz) = rot(a, c.root[0], c.root[2]);
                (sx + dx, sz + dz, a)
            }
            _ => (c.root[0], c.root[2], 0.0),
        }
    }

    /// Chain k's flexion per bone from slot angles.
    fn limb_q(&self, k: usize, angles: &[f64; 21], out: &mut [f64]) {
        for (b, slot) in self.chains[k].slots.iter().enumerate() {
            out[b] = match slot {
                Some((s, sign)) => sign * angles[*s].to_radians(),
                None => 0.0,
            };
        }
    }

    /// (fore, hind) offsets of the shoulders and hips at stage `sigma` with the gait's trunk
    /// curves `tc` [heave, pitch, roll, tuck] (`offsets`: each limb's from its cycle's soles,
    /// the cached ones where the cache holds that cycle: a past stage's plant reads the
    /// other limbs' current cycles from it).
    fn offsets(&self, kg: &Kgts, sigma: f64, root_x: f64, tc: [f64; 4]) -> (f64, f64, [f64; 4]) {
        let tuck = tc[3].to_radians();
        let mut d = [0.0; 4];
        for (k, dk) in d.iter_mut().enumerate() {
            let (start, lift, end) = kg.limb_cycle(k, sigma);
            let same = |c: &Option<Cycle>| {
                c.filter(|c| c.start == start && c.lift == lift && c.end == end)
            };
            let soles = match same(&self.cache[k]).or_else(|| same(&self.previous[k])) {
                Some(c) => c.soles,
                None => self.cycle_soles(kg, k, (start, lift, end), sigma),
            };
            let (_, bz, a) = self.root_in_thoracic(k, tuck);
            let e = |(x, z): (f64, f64)| self.z_rest + (bz + rot(a, x, z).1);
            let e_mean = e(soles.mean);
            let h = if sigma >= lift {
                let e_end = e(soles.end);
                let s = smoothstep((sigma - lift) / (end - lift).max(1e-9));
                e_mean + (e_end - e_mean) * s
            } else {
                let e_touch = e(soles.touch);
                let settle =
                    smoothstep((sigma - start) / STANCE_SETTLE.min(lift - start).max(1e-9));
                e_touch + (e_mean - e_touch) * settle
            };
            let (gx, gy) = self.ground_points[k];
            *dk = self.ground_at(kg, root_x + gx, gy) - h;
        }
        let up = self.flight(kg, sigma);
        ((d[0] + d[1]) / 2.0 + up, (d[2] + d[3]) / 2.0 + up, tc)
    }

    /// Limb k's soles of the cycle (start, lift, end) running at `now` (`CycleSoles`).
    fn cycle_soles(
        &self,
        kg: &Kgts,
        k: usize,
        (start, lift, end): (f64, f64, f64),
        now: f64,
    ) -> CycleSoles {
        let span = lift - start;
        let (mut x, mut z) = (0.0, 0.0);
        for j in 0..STANCE_SAMPLES {
            let at = start + (j as f64 + 0.5) / STANCE_SAMPLES as f64 * span;
            let p = self.cycle_sole(kg, k, at, now, false);
            x += p.0;
            z += p.1;
        }
        let m = STANCE_SAMPLES as f64;
        CycleSoles {
            touch: self.cycle_sole(kg, k, start, now, false),
            mean: (x / m, z / m),
            end: self.cycle_sole(kg, k, end, now, true),
        }
    }

    /// Limb k's kinematic sole at stage `at` of the cycle running at `now` (`end`: at its
    /// end), in the frame of its first joint with the trunk segment unturned.
    fn cycle_sole(&self, kg: &Kgts, k: usize, at: f64, now: f64, end: bool) -> (f64, f64) {
        let mut angles = [0.0; 21];
        kg.limb_angles_at(k, at, now, end, &mut angles);
        let n = self.chains[k].rest.len();
        let mut q = [0.0; 8];
        self.limb_q(k, &angles, &mut q[..n]);
        let mut joints = [(0.0, 0.0); 8];
        chain_points(&self.chains[k], (0.0, 0.0, 0.0), &q[..n], &mut joints[..n]).1
    }

    /// The trunk's ballistic rise (m) at stage `sigma` (`flight`; 0 with a limb down).
    fn flight(&self, kg: &Kgts, sigma: f64) -> f64 {
        let mut last_lift = f64::NEG_INFINITY;
        let mut next_end = f64::INFINITY;
        for k in 0..4 {
            let (_, lift, end) = kg.limb_cycle(k, sigma);
            if sigma < lift {
                return 0.0;
            }
            last_lift = last_lift.max(lift);
            next_end = next_end.min(end);
        }
        let t = kg.time_of(sigma);
        let (ta, tb) = (kg.time_of(last_lift), kg.time_of(next_end));
        0.5 * kg.library().gravity * (t - ta) * (tb - t)
    }

    /// The trunk from the shoulders' and hips' offsets, the trunk curves and the forward
    /// travel `root_x`: (rotation, origin, heave, pitch, roll, tuck (radians)).
    fn trunk_from(
        &self,
        fore: f64,
        hind: f64,
        tc: &[f64; 4],
        root_x: f64,
        lean: f64,
    ) -> (Mat3, Vec3, f64, f64, f64, f64) {
        let tuck = tc[3].to_radians();
        let lever = self.x_fore - self.x_hind;
        let pitch = (fore - hind).atan2(lever) + tc[1].to_radians();
        let heave = hind + (fore - hind) * (0.0 - self.x_hind) / lever + tc[0];
        let roll = tc[2].to_radians() + lean;
        let z = self.z_rest + heave;
        let (sp, cp) = sin_cos(pitch);
        let (sr, cr) = sin_cos(roll);
        let r = [
            [cp, -sp * sr, -sp * cr],
            [0.0, cr, -sr],
            [sp, cp * sr, cp * cr],
        ];
        (r, [root_x, -z * sr, z * cr], heave, pitch, roll, tuck)
    }

    /// The trunk from the legs alone (no reach guard): where plants are taken from.
    fn trunk(
        &self,
        kg: &Kgts,
        sigma: f64,
        root_x: f64,
        lean: f64,
    ) -> (Mat3, Vec3, f64, f64, f64, f64) {
        let (fore, hind, tc) = self.offsets(kg, sigma, root_x, kg.trunk_at(sigma));
        self.trunk_from(fore, hind, &tc, root_x, lean)
    }

    /// The path's frame under a trunk at track x `root_x` (`Path::trunk_frame`).
    fn frame_at(&self, kg: &Kgts, root_x: f64) -> TrunkFrame {
        kg.path().trunk_frame(root_x, self.x_fore, self.x_hind)
    }

    /// The lean into the turn (rad) of a trunk on path frame `tf` moving at `v`.
    fn lean_at(&self, kg: &Kgts, tf: TrunkFrame, v: f64) -> f64 {
        lean(v, tf.3, kg.library().gravity)
    }

    /// A track trunk (r, p) whose path frame is `tf` (at its track x `root_x`) laid on the
    /// path (`_to_world`).
    fn to_world(&self, tf: TrunkFrame, r: &Mat3, p: Vec3, root_x: f64) -> (Mat3, Vec3) {
        let (ox, oy, heading, _) = tf;
        let (s, c) = sin_cos(heading);
        let mut w = *r;
        for j in 0..3 {
            w[0][j] = c * r[0][j] - s * r[1][j];
            w[1][j] = s * r[0][j] + c * r[1][j];
        }
        let l = [p[0] - root_x, p[1], p[2]];
        (
            w,
            [c * l[0] - s * l[1] + ox, s * l[0] + c * l[1] + oy, l[2]],
        )
    }

    /// Chain k's first joint in the world with the trunk at (r, p).
    fn limb_root_world(&self, k: usize, r: &Mat3, p: Vec3, tuck: f64) -> Vec3 {
        let (bx, bz, _) = self.root_in_thoracic(k, tuck);
        let l = [bx, self.chains[k].root[1], bz];
        [
            r[0][0] * l[0] + r[0][1] * l[1] + r[0][2] * l[2] + p[0],
            r[1][0] * l[0] + r[1][1] * l[1] + r[1][2] * l[2] + p[1],
            r[2][0] * l[0] + r[2][1] * l[1] + r[2][2] * l[2] + p[2],
        ]
    }

    /// (fore, hind) how far the shoulders and hips must come down so every planted limb
    /// reaches its plant (`reach_drops`), each limb weighted by `weight`.
    fn reach_drops(
        &self,
        r: &Mat3,
        p: Vec3,
        tuck: f64,
        plants: &[Vec3; 4],
        weight: &[f64; 4],
        share: f64,
    ) -> (f64, f64) {
        let mut drop = [0.0; 4];
        // the heading's sine and cosine: the trunk's forward axis on the ground plane
        let h = (r[0][0] * r[0][0] + r[1][0] * r[1][0]).sqrt();
        let (sh, ch) = (r[1][0] / h, r[0][0] / h);
        for (k, dk) in drop.iter_mut().enumerate() {
            let c = &self.chains[k];
            let w = self.limb_root_world(k, r, p, tuck);
            // the hoof joint over the plant, the sole flat, along the trunk's heading
            let jx = plants[k][0] - c.sole.0 * ch;
            let jy = plants[k][1] - c.sole.0 * sh;
            let jz = plants[k][2] - c.sole.1;
            let (dx, dy) = (jx - w[0], jy - w[1]);
            let dh2 = dx * dx + dy * dy;
            let reach = share * self.length[k];
            let allowed = (reach * reach - dh2).max(0.0).sqrt();
            *dk = weight[k] * (w[2] - (jz + allowed)).max(0.0);
        }
        (drop[0].max(drop[1]), drop[2].max(drop[3]))
    }

    /// World sole centre of chain k posed by `qc` with the trunk at (r, p).
    fn world_sole(&self, k: usize, r: &Mat3, p: Vec3, qc: &[f64], tuck: f64) -> Vec3 {
        let c = &self.chains[k];
        let n = c.rest.len();
        let mut joints = [(0.0, 0.0); 8];
        let (_, sole) = chain_points(c, self.root_in_thoracic(k, tuck), qc, &mut joints[..n]);
        self.sole_to_world(k, r, p, sole)
    }

    /// Chain k's sole centre (x, z in its trunk segment's plane) in the world, trunk at (r, p).
    fn sole_to_world(&self, k: usize, r: &Mat3, p: Vec3, (sx, sz): (f64, f64)) -> Vec3 {
        let l = [sx, self.chains[k].root[1], sz];
        [
            r[0][0] * l[0] + r[0][1] * l[1] + r[0][2] * l[2] + p[0],
            r[1][0] * l[0] + r[1][1] * l[1] + r[1][2] * l[2] + p[1],
            r[2][0] * l[0] + r[2][1] * l[1] + r[2][2] * l[2] + p[2],
        ]
    }

    /// The plant of limb k's cycle starting at stage `start` (the cycle running at `now`).
    fn plant(&mut self, kg: &Kgts, k: usize, start: f64, now: f64) -> Vec3 {
        let (r, p, tuck) = self.free_trunk_at(kg, start);
        let mut own = [0.0; 21];
        kg.limb_angles_at(k, start, now, false, &mut own);
        let mut q = [0.0; 8];
        let n = self.chains[k].rest.len();
        self.limb_q(k, &own, &mut q[..n]);
        let w = self.world_sole(k, &r, p, &q[..n], tuck);
        if self.ground.is_flat() {
            return [w[0], w[1], 0.0];
        }
        let (wx, wy) = kg.path().bend(w[0], w[1]);
        let heading = self.frame_at(kg, p[0]).2;
        [w[0], w[1], self.stand(k, wx, wy, heading).0]
    }

    /// The unguarded trunk (track frame: rotation, origin, tuck) at a past stage `sigma`.
    fn free_trunk_at(&self, kg: &Kgts, sigma: f64) -> (Mat3, Vec3, f64) {
        let t = kg.time_of(sigma);
        let x = kg.root_x_at(t);
        let lean = self.lean_at(kg, self.frame_at(kg, x), kg.velocity_at(t));
        let (r, p, _, _, _, tuck) = self.trunk(kg, sigma, x, lean);
        (r, p, tuck)
    }

    /// Limb k's first joint on the ground plane at stage `lift` with the unguarded trunk.
    fn hip_at(&self, kg: &Kgts, k: usize, lift: f64) -> [f64; 2] {
        let (r, p, tuck) = self.free_trunk_at(kg, lift);
        let (wr, wp) = self.to_world(self.frame_at(kg, p[0]), &r, p, p[0]); // p[0]: track x
        let w = self.limb_root_world(k, &wr, wp, tuck);
        [w[0], w[1]]
    }

    /// The planted pose at the KGTS's frame `f` (its current one): `q` (joint offsets from
    /// the frame's angles) is changed in place, the trunk and plants returned.
    pub fn pose(&mut self, kg: &Kgts, f: &Frame, st: &PlantSettings, q: &mut [f64]) -> Planted {
        let (sigma, angles, root_x, velocity) = (f.sigma, &f.angles, f.root_x, f.velocity);
        let mut cycles = [(0.0, 0.0, 0.0); 4];
        let mut plants = [[0.0; 3]; 4];
        let mut weight = [0.0; 4];
        // every limb's new cycle's soles first, in the cache: the plants' trunks read them
        let mut new = [false; 4];
        for k in 0..4 {
            let (start, lift, end) = kg.limb_cycle(k, sigma);
            cycles[k] = (start, lift, end);
            let cached = self.cache[k].filter(|c| {
                c.start == start && c.lift == lift && c.end == end && c.planted == st.enabled
            });
            if cached.is_none() {
                let soles = self.cycle_soles(kg, k, (start, lift, end), sigma);
                if self.cache[k].is_some_and(|c| c.start != start) {
                    self.previous[k] = self.cache[k];
                }
                self.cache[k] = Some(Cycle {
                    start,
                    planted: st.enabled,
                    plant: [0.0; 3],
                    lift,
                    end,
                    soles,
                    hip_lift: None,
                });
                new[k] = true;
            }
        }
        for k in 0..4 {
            if new[k] && st.enabled {
                let plant = self.plant(kg, k, cycles[k].0, sigma);
                if let Some(c) = self.cache[k].as_mut() {
                    c.plant = plant;
                }
            }
            plants[k] = self.cache[k].map_or([0.0; 3], |c| c.plant);
        }
        // every limb's kinematic chain once: the trunk's offsets and the solves start from it
        let tc = kg.trunk_at(sigma);
        let tuck = tc[3].to_radians();
        let mut kin = [([(0.0, 0.0); 8], (0.0, (0.0, 0.0))); 4];
        let mut qcs = [[0.0; 8]; 4];
        for k in 0..4 {
            let n = self.chains[k].rest.len();
            self.limb_q(k, angles, &mut qcs[k][..n]);
            let base = self.root_in_thoracic(k, tuck);
            kin[k].1 = chain_points(&self.chains[k], base, &qcs[k][..n], &mut kin[k].0[..n]);
        }
        let (fore, hind, tc) = self.offsets(kg, sigma, root_x, tc);
        let path = kg.path();
        // the path's frame under the trunk now: every step below lays the trunk on it
        let tf = self.frame_at(kg, root_x);
        let lean = self.lean_at(kg, tf, velocity);
        let free = self.trunk_from(fore, hind, &tc, root_x, lean);
        // the plants on the path
        let mut on_path = plants;
        for w in on_path.iter_mut() {
            let (x, y) = path.bend(w[0], w[1]);
            (w[0], w[1]) = (x, y);
        }
        let (r, p, heave, pitch, roll, tuck) = if st.enabled {
            // a lifted limb is held to its plant carried along with its shoulder or hip since
            // lift-off, its weight fading over GUARD_RELEASE stages
            let mut held = on_path;
            let (fwr, fwp) = self.to_world(tf, &free.0, free.1, root_x);
            for (k, wk) in weight.iter_mut().enumerate() {
                let (_, lift, _) = cycles[k];
                if sigma < lift {
                    *wk = 1.0;
                    continue;
                }
                let hip_lift = match self.cache[k].and_then(|c| c.hip_lift) {
                    Some(h) => h,
                    None => {
                        let h = self.hip_at(kg, k, lift);
                        if let Some(c) = self.cache[k].as_mut() {
                            c.hip_lift = Some(h);
                        }
                        h
                    }
                };
                let now = self.limb_root_world(k, &fwr, fwp, free.5);
                held[k][0] += now[0] - hip_lift[0];
                held[k][1] += now[1] - hip_lift[1];
                *wk = 1.0 - smoothstep((sigma - lift) / GUARD_RELEASE);
            }
            // GUARD_PASSES passes: each takes up what the one before's pitch change moved
            let (mut f, mut h) = (fore, hind);
            let mut t = free;
            for _ in 0..GUARD_PASSES {
                let (wr, wp) = self.to_world(tf, &t.0, t.1, root_x);
                let (down_f, down_h) = self.reach_drops(&wr, wp, t.5, &held, &weight, st.reach);
                f -= down_f;
                h -= down_h;
                t = self.trunk_from(f, h, &tc, root_x, lean);
            }
            t
        } else {
            free
        };
        let (wr, wp) = self.to_world(tf, &r, p, root_x);
        let (_, _, heading, curvature) = tf;
        if let Some(d) = self.lumbosacral {
            q[d] = tuck;
        }
        let out = Planted {
            root_rot: wr,
            root_pos: wp,
            heave,
            pitch: pitch.to_degrees(),
            roll: roll.to_degrees(),
            tuck: tuck.to_degrees(),
            plants: on_path,
            heading: heading.to_degrees(),
            curvature,
        };
        debug_assert_eq!(q.len(), self.n_dof);
        if !st.enabled {
            return out;
        }
        // the planted trunk's heading (world) and pitch (track): the same for every limb
        let heading_w = wr[1][0].atan2(wr[0][0]);
        let pitch_w = r[2][0].atan2(r[0][0]);
        for (k, &plant) in plants.iter().enumerate() {
            let (_, lift, end) = cycles[k];
            let n = self.chains[k].rest.len();
            let qc = qcs[k];
            // the kinematic sole with the planted trunk now; and with the trunk the plants
            // are taken from, where the coming touchdown's plant will be
            let base = self.root_in_thoracic(k, tuck);
            let (joints, first) = kin[k];
            let (a_kin, sole) = first;
            let kin = self.sole_to_world(k, &r, p, sole);
            let fk = self.sole_to_world(k, &free.0, free.1, sole);
            let stance = sigma < lift;
            let s_lo = if stance {
                0.0
            } else {
                smoothstep((sigma - lift) / st.release)
            };
            let s_td = if stance {
                0.0
            } else {
                smoothstep((sigma - (end - st.descent)) / st.descent)
            };
            let kx = kin[0] + (fk[0] - kin[0]) * s_td;
            let ky = kin[1] + (fk[1] - kin[1]) * s_td;
            let tx = plant[0] + (kx - plant[0]) * s_lo;
            let ty = plant[1] + (ky - plant[1]) * s_lo;
            let mut tz = plant[2] + (kin[2] - plant[2]) * s_lo;
            // where a hoof standing under the target would be, and its sole's tilt
            let (wx, wy) = path.bend(tx, ty);
            let (g, slope, (sx, sy)) = self.stand(k, wx, wy, heading_w);
            tz += (g - tz) * s_td;
            let aim = slope + (a_kin + pitch_w - slope) * s_lo * (1.0 - s_td);
            let c = &self.chains[k];
            // the sole's lowest corner stays on or above the ground (`need`: the floor's
            // height above the target centre; reach_limb raises the target by what it lacks)
            // (the larger of the flat floor and the swing's half-sine arc; both 0 in stance)
            let flat = st.clearance
                * ease_out((sigma - lift) / st.lift)
                * ease_out((end - sigma) / st.lift);
            let u = ((sigma - lift) / (end - lift).max(1e-9)).clamp(0.0, 1.0);
            let floor = flat.max(st.arc * (std::f64::consts::PI * u).sin());
            let need = g + floor - tz;
            // the target on the path, in the trunk's frame: R^T (target - p)
            let rel = [wx - wp[0], wy - wp[1], tz - wp[2]];
            let local = [
                wr[0][0] * rel[0] + wr[1][0] * rel[1] + wr[2][0] * rel[2],
                wr[0][1] * rel[0] + wr[1][1] * rel[1] + wr[2][1] * rel[2],
                wr[0][2] * rel[0] + wr[1][2] * rel[1] + wr[2][2] * rel[2],
            ];
            // the ground's upward normal (unnormalised) in the trunk's frame
            let ground_up = [
                wr[2][0] - sx * wr[0][0] - sy * wr[1][0],
                wr[2][1] - sx * wr[0][1] - sy * wr[1][1],
                wr[2][2] - sx * wr[0][2] - sy * wr[1][2],
            ];
            let mut qs = qc;
            let abd = reach_limb(
                c,
                base,
                &mut qs[..n],
                local,
                aim - pitch_w,
                st,
                (wr[2], ground_up),
                need,
                joints,
                first,
            );
            for (b, d) in c.dofs.iter().enumerate() {
                if let Some(dof) = d {
                    q[*dof] = qs[b];
                }
            }
            if let Some((_, dof, _)) = c.abd {
                q[dof] = abd;
            }
        }
        out
    }
}
