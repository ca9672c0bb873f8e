//! Posing: slot angles -> joint offsets -> each bone's local rotation, and forward kinematics,
//! following `model/kinematics.py` (a bone's frame sits at its proximal joint; its local
//! rotation relative to its parent is `sagittal(rest - parent rest) @ sagittal(q_flex) @
//! forward_axis(q_abd, lateral_sign)`; the sagittal rotation turns about the right-pointing
//! axis, model -y).
//!
//! Model frame: x forward, y left, z up. Godot frame (Y up, forward -Z): the proper rotation
//! `model (x, y, z) -> Godot (-y, z, -x)`; a quaternion's vector part maps the same way, so the
//! sagittal rotation becomes a rotation about Godot +X by the same angle.

use crate::library::Skeleton;

/// `[x, y, z, w]`
pub type Quat = [f64; 4];
pub type Vec3 = [f64; 3];
/// row-major 3x3
pub type Mat3 = [[f64; 3]; 3];

/// A model-frame vector in Godot's frame.
#[inline]
pub fn to_godot(v: Vec3) -> Vec3 {
    [-v[1], v[2], -v[0]]
}

/// A model-frame rotation (quaternion) in Godot's frame.
#[inline]
pub fn quat_to_godot(q: Quat) -> Quat {
    [-q[1], q[2], -q[0], q[3]]
}

/// Box sizes (extents along the axes) in Godot's frame.
pub fn size_to_godot(s: Vec3) -> Vec3 {
    [s[1], s[2], s[0]]
}

#[inline]
pub fn quat_mul(a: Quat, b: Quat) -> Quat {
    [
        a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
        a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
        a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
        a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
    ]
}

pub fn quat_to_mat(q: Quat) -> Mat3 {
    let [x, y, z, w] = q;
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

#[inline]
pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    m
}

#[inline]
pub fn mat_vec(a: &Mat3, v: Vec3) -> Vec3 {
    [
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    ]
}

pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// The unit quaternion `[x, y, z, w]` of a rotation matrix (Shepperd's method: the largest
/// of w, x, y, z first, so no division by a small number).
pub fn mat_to_quat(m: &Mat3) -> Quat {
    let tr = m[0][0] + m[1][1] + m[2][2];
    if tr > 0.0 {
        let s = (tr + 1.0).sqrt() * 2.0;
        [
            (m[2][1] - m[1][2]) / s,
            (m[0][2] - m[2][0]) / s,
            (m[1][0] - m[0][1]) / s,
            0.25 * s,
        ]
    } else if m[0][0] > m[1][1] && m[0][0] > m[2][2] {
        let s = (1.0 + m[0][0] - m[1][1] - m[2][2]).sqrt() * 2.0;
        [
            0.25 * s,
            (m[0][1] + m[1][0]) / s,
            (m[0][2] + m[2][0]) / s,
            (m[2][1] - m[1][2]) / s,
        ]
    } else if m[1][1] > m[2][2] {
        let s = (1.0 + m[1][1] - m[0][0] - m[2][2]).sqrt() * 2.0;
        [
            (m[0][1] + m[1][0]) / s,
            0.25 * s,
            (m[1][2] + m[2][1]) / s,
            (m[0][2] - m[2][0]) / s,
        ]
    } else {
        let s = (1.0 + m[2][2] - m[0][0] - m[1][1]).sqrt() * 2.0;
        [
            (m[0][2] + m[2][0]) / s,
            (m[1][2] + m[2][1]) / s,
            0.25 * s,
            (m[1][0] - m[0][1]) / s,
        ]
    }
}

/// sin and cos of `x` (|x| up to ~1e5), for bone rotations: Cody-Waite reduction by pi/2
/// (fdlibm's two-part constant) and Taylor polynomials on [-pi/4, pi/4], within ~1e-16 of the
/// exact values and about three times faster than libm's `sin_cos` (posing a herd needs 21 a
/// horse a frame).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
    // fdlibm's pio2_1 and pio2_1t, in the shortest spelling of the same f64 values
    const PIO2_HI: f64 = 1.570_796_326_734_125_6;
    const PIO2_LO: f64 = 6.077_100_506_506_192e-11;
    // round to nearest without a libm call (exact for |x * 2/pi| < 2^51)
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let n = (x * FRAC_2_PI + ROUND) - ROUND;
    let r = (x - n * PIO2_HI) - n * PIO2_LO;
    let r2 = r * r;
    let s = r + r
        * r2
        * (-1.0 / 6.0
            + r2 * (1.0 / 120.0
                + r2 * (-1.0 / 5040.0
                    + r2 * (1.0 / 362_880.0
                        + r2 * (-1.0 / 39_916_800.0
                            + r2 * (1.0 / 6_227_020_800.0 - r2 / 1_307_674_368_000.0))))));
    let c = 1.0 - 0.5 * r2
        + r2 * r2
            * (1.0 / 24.0
                + r2 * (-1.0 / 720.0
                    + r2 * (1.0 / 40_320.0
                        + r2 * (-1.0 / 3_628_800.0
                            + r2 * (1.0 / 479_001_600.0
                                + r2 * (-1.0 / 87_178_291_200.0 + r2 / 20_922_789_888_000.0))))));
    // the quadrant's (sin, cos) from a table, not a branch: the quadrants of a herd's angles
    // come in no order a branch predictor could learn
    let t = [s, c, -s, -c];
    let q = (n as i64 & 3) as usize;
    (t[q], t[(q + 1) & 3])
}

/// The skeleton's posing data, precomputed.
#[derive(Debug, Clone)]
pub struct Rig {
    pub parent: Vec<Option<usize>>,
    /// rest angle relative to the parent (radians; the root's 0)
    pub rest_rel: Vec<f64>,
    /// joint anchor in the parent's frame (model)
    pub anchor: Vec<Vec3>,
    pub flex_dof: Vec<Option<usize>>,
    pub abd_dof: Vec<Option<usize>>,
    pub lateral: Vec<f64>,
    /// (dof index, sign) per slot: q[dof] = sign * radians(value)
    pub slot_dof: Vec<(usize, f64)>,
    pub n_dof: usize,
    pub rest_root: Vec3,
}

impl Rig {
    pub fn new(sk: &Skeleton) -> Rig {
        let n = sk.bones.len();
        let mut rig = Rig {
            parent: Vec::with_capacity(n),
            rest_rel: Vec::with_capacity(n),
            anchor: Vec::with_capacity(n),
            flex_dof: Vec::with_capacity(n),
            abd_dof: Vec::with_capacity(n),
            lateral: Vec::with_capacity(n),
            slot_dof: sk
                .curve_slots
                .iter()
                .map(|s| (s.dof_index, s.sign))
                .collect(),
            n_dof: sk.dof_order.len(),
            rest_root: sk.rest_root_position,
        };
        for b in &sk.bones {
            rig.parent.push(b.parent);
            let parent_rest = b.parent.map_or(0.0, |p| sk.bones[p].rest_angle_deg);
            rig.rest_rel.push(match b.parent {
                Some(_) => (b.rest_angle_deg - parent_rest).to_radians(),
                None => 0.0,
            });
            let j = b.joint.as_ref();
            rig.anchor.push(j.map_or([0.0; 3], |j| j.anchor));
            rig.lateral.push(j.map_or(1.0, |j| j.lateral_sign));
            let dof = |kind: &str| {
                j.and_then(|j| j.dofs.iter().find(|d| d.kind == kind).map(|d| d.index))
            };
            rig.flex_dof.push(dof("flex"));
            rig.abd_dof.push(dof("abd"));
        }
        rig
    }

    pub fn bones(&self) -> usize {
        self.parent.len()
    }

    /// Joint offsets q (radians, `dof_order`) from the 21 slot values (degrees).
    pub fn joint_offsets(&self, angles: &[f64; 21]) -> Vec<f64> {
        let mut q = vec![0.0; self.n_dof];
        for (s, &(dof, sign)) in self.slot_dof.iter().enumerate() {
            q[dof] = sign * angles[s].to_radians();
        }
        q
    }

    /// Bone `i`'s sagittal angle relative to its parent (rest + flex offset), radians.
    #[inline]
    pub fn theta(&self, i: usize, q: &[f64]) -> f64 {
        self.rest_rel[i] + self.flex_dof[i].map_or(0.0, |d| q[d])
    }

    /// Local rotation of bone `i` relative to its parent for joint offsets `q` (model frame).
    pub fn local_quat(&self, i: usize, q: &[f64]) -> Quat {
        if self.parent[i].is_none() {
            return [0.0, 0.0, 0.0, 1.0];
        }
        let (s, c) = sin_cos(0.5 * self.theta(i, q));
        // about -y by theta
        let sag = [0.0, -s, 0.0, c];
        match self.abd_dof[i].map(|d| q[d]) {
            Some(a) if a != 0.0 => {
                let (s, c) = sin_cos(0.5 * a);
                quat_mul(sag, [self.lateral[i] * s, 0.0, 0.0, c])
            }
            _ => sag,
        }
    }

    /// Every bone's local rotation (model frame).
    pub fn local_quats(&self, q: &[f64]) -> Vec<Quat> {
        (0..self.bones()).map(|i| self.local_quat(i, q)).collect()
    }

    /// World rotations and origins of every bone frame (model frame), the root at
    /// `rest_root + (root_x, 0, 0)` with no rotation.
    pub fn forward(&self, q: &[f64], root_x: f64) -> Vec<(Mat3, Vec3)> {
        let mut out: Vec<(Mat3, Vec3)> = Vec::with_capacity(self.bones());
        for i in 0..self.bones() {
            match self.parent[i] {
                None => out.push((
                    IDENTITY,
                    [
                        self.rest_root[0] + root_x,
                        self.rest_root[1],
                        self.rest_root[2],
                    ],
                )),
                Some(p) => {
                    let (rp, op) = out[p];
                    let local = quat_to_mat(self.local_quat(i, q));
                    let a = mat_vec(&rp, self.anchor[i]);
                    out.push((
                        mat_mul(&rp, &local),
                        [op[0] + a[0], op[1] + a[1], op[2] + a[2]],
                    ));
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn sagittal_quaternion_matches_the_python_matrix() {
        // sagittal_rotation(q) = [[c, 0, -s], [0, 1, 0], [s, 0, c]] (model/skeleton.py)
        let q: f64 = 0.3;
        let (s, c) = q.sin_cos();
        let m = quat_to_mat([0.0, -(0.5 * q).sin(), 0.0, (0.5 * q).cos()]);
        let want = [[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]];
        for i in 0..3 {
            assert!(close(&m[i], &want[i], 1e-15), "{m:?}");
        }
        // a hanging bone (axis down) swings its distal end forward (+x) for q > 0
        let tip = mat_vec(&m, [0.0, 0.0, -1.0]);
        assert!(tip[0] > 0.0);
    }

    #[test]
    fn forward_axis_quaternion_matches_the_python_matrix() {
        // forward_axis_rotation(q, sign): about sign * x
        let (q, sign) = (0.4_f64, -1.0);
        let a = q * sign;
        let m = quat_to_mat([sign * (0.5 * q).sin(), 0.0, 0.0, (0.5 * q).cos()]);
        let want = [
            [1.0, 0.0, 0.0],
            [0.0, a.cos(), -a.sin()],
            [0.0, a.sin(), a.cos()],
        ];
        for i in 0..3 {
            assert!(close(&m[i], &want[i], 1e-15), "{m:?}");
        }
    }

    #[test]
    fn fast_sin_cos_matches_libm() {
        let mut worst = 0.0f64;
        for i in -200_000..=200_000 {
            let x = i as f64 * 1e-4 + 1e-9 * (i % 7) as f64;
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 5e-16, "{worst}");
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }

    #[test]
    fn godot_mapping_is_a_proper_rotation() {
        // forward (x) -> -Z, left (y) -> -X, up (z) -> +Y; right-handed stays right-handed
        assert_eq!(to_godot([1.0, 0.0, 0.0]), [-0.0, 0.0, -1.0]);
        assert_eq!(to_godot([0.0, 1.0, 0.0]), [-1.0, 0.0, -0.0]);
        assert_eq!(to_godot([0.0, 0.0, 1.0]), [-0.0, 1.0, -0.0]);
        // the sagittal rotation (about model -y) is about Godot +X
        let g = quat_to_godot([0.0, -(0.25f64).sin(), 0.0, (0.25f64).cos()]);
        assert!(close(
            &g,
            &[(0.25f64).sin(), 0.0, 0.0, (0.25f64).cos()],
            1e-16
        ));
        // rotating then mapping = mapping then rotating with the mapped quaternion
        let q = quat_mul(
            [0.0, -(0.2f64).sin(), 0.0, (0.2f64).cos()],
            [(0.1f64).sin(), 0.0, 0.0, (0.1f64).cos()],
        );
        let v = [0.3, -0.7, 1.1];
        let a = to_godot(mat_vec(&quat_to_mat(q), v));
        let b = mat_vec(&quat_to_mat(quat_to_godot(q)), to_godot(v));
        assert!(close(&a, &b, 1e-15), "{a:?} {b:?}");
    }
}
