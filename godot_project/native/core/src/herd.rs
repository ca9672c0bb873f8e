//! Many horses advanced and posed together (crowds, the benchmark): each an independent KGTS
//! in automatic mode checking at cycle starts, sharing the library and its compiled curves.

use std::sync::Arc;

use rayon::prelude::*;

use crate::curves::{new_cache, SharedCache};
use crate::kgts::{Frame, Input, Kgts};
use crate::library::{AutoCheck, Library, Mode, PlantSettings};
use crate::planting::{Planted, Planter};
use crate::pose::{
    mat_mul, mat_to_quat, mat_vec, quat_to_godot, quat_to_mat, sin_cos, to_godot, Mat3, Quat, Rig,
    Vec3,
};
use crate::terrain::{Ground, Placed, Terrain};

pub struct Herd {
    lib: Arc<Library>,
    cache: SharedCache,
    rig: Rig,
    horses: Vec<Kgts>,
    frames: Vec<Frame>,
    /// per horse: its planter (a cache of its plants), planted trunk and joint offsets
    planters: Vec<Planter>,
    planted: Vec<Planted>,
    qs: Vec<f64>,
    /// Godot-frame ground position and yaw (about +Y) per horse
    placements: Vec<(Vec3, f64)>,
    /// local rotations (Godot frame) per horse and bone, when computed
    local: Vec<Quat>,
    local_valid: bool,
    /// world transforms (MultiMesh layout, 12 floats) per horse and bone (horse-major, so
    /// that the horses can be split over the cores), when computed
    world: Vec<[f32; 12]>,
    world_valid: bool,
    /// the terrain every horse plants on (each through its placement), if any
    terrain: Option<Arc<Terrain>>,
    /// bones whose rotation the slots change; the others keep their rest rotation
    driven: Vec<usize>,
    rest: Vec<Quat>,
    /// no slot drives a second (abd) DOF: every local rotation is about Godot's X axis, so a
    /// bone's world rotation is the yaw times one X rotation by the sum along its chain
    planar: bool,
}

impl Herd {
    pub fn new(lib: Arc<Library>) -> Herd {
        let rig = Rig::new(&lib.skeleton);
        let q = vec![0.0; rig.n_dof]; // the rest pose
        let slot_dofs: Vec<usize> = rig.slot_dof.iter().map(|d| d.0).collect();
        let moves = |d: Option<usize>| d.is_some_and(|d| slot_dofs.contains(&d));
        // the bones the slots drive, and the sacrum the lumbosacral flexion turns (planting)
        let lumbosacral = lib.skeleton.bones.iter().position(|b| {
            b.joint
                .as_ref()
                .is_some_and(|j| j.name == "trunk_lumbosacral")
        });
        let driven = (0..rig.bones())
            .filter(|&b| moves(rig.flex_dof[b]) || moves(rig.abd_dof[b]) || Some(b) == lumbosacral)
            .collect();
        let planar = rig.abd_dof.iter().all(|&d| !moves(d));
        let rest = (0..rig.bones())
            .map(|b| quat_to_godot(rig.local_quat(b, &q)))
            .collect();
        Herd {
            lib,
            cache: new_cache(),
            rig,
            horses: Vec::new(),
            frames: Vec::new(),
            planters: Vec::new(),
            planted: Vec::new(),
            qs: Vec::new(),
            placements: Vec::new(),
            terrain: None,
            local: Vec::new(),
            local_valid: false,
            world: Vec::new(),
            world_valid: false,
            driven,
            rest,
            planar,
        }
    }

    pub fn library(&self) -> &Arc<Library> {
        &self.lib
    }

    pub fn rig(&self) -> &Rig {
        &self.rig
    }

    pub fn len(&self) -> usize {
        self.horses.len()
    }

    pub fn is_empty(&self) -> bool {
        self.horses.is_empty()
    }

    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// Replaces the herd: one horse per Froude number, started at t = 0 and advanced by its
    /// time offset (s; none: 0).
    pub fn spawn(&mut self, froudes: &[f64], offsets: &[f64]) -> Result<(), String> {
        if !offsets.is_empty() && offsets.len() != froudes.len() {
            return Err(format!(
                "{} time offsets for {} horses",
                offsets.len(),
                froudes.len()
            ));
        }
        let mut settings = self.lib.settings.clone();
        settings.mode = Mode::Automatic;
        settings.auto_check = AutoCheck::CycleStart;
        let mut horses = Vec::with_capacity(froudes.len());
        let mut frames = Vec::with_capacity(froudes.len());
        for (i, &fr) in froudes.iter().enumerate() {
            let mut k = Kgts::new(
                self.lib.clone(),
                settings.clone(),
                fr,
                None,
                self.cache.clone(),
            )
            .map_err(|e| format!("horse {i}: {e}"))?;
            if let Some(&dt) = offsets.get(i) {
                k.advance_to(dt).map_err(|e| format!("horse {i}: {e}"))?;
            }
            frames.push(k.frame());
            horses.push(k);
        }
        self.horses = horses;
        self.frames = frames;
        let planter = Planter::new(&self.lib.skeleton);
        self.planters = vec![planter; froudes.len()];
        self.qs = vec![0.0; froudes.len() * self.rig.n_dof];
        self.planted.clear();
        for h in 0..self.horses.len() {
            let p = self.plant(h);
            self.planted.push(p);
        }
        self.placements = vec![([0.0; 3], 0.0); froudes.len()];
        self.place_on_terrain();
        self.world_valid = false;
        self.local_valid = false;
        Ok(())
    }

    /// The terrain every horse plants on from now on, through its placement (None: flat).
    pub fn set_terrain(&mut self, terrain: Option<Arc<Terrain>>) {
        self.terrain = terrain;
        self.place_on_terrain();
    }

    /// Each planter's ground from the terrain and its placement, and the current poses
    /// planted on it.
    fn place_on_terrain(&mut self) {
        for (planter, &(origin, yaw)) in self.planters.iter_mut().zip(&self.placements) {
            planter.set_ground(match &self.terrain {
                None => Ground::Flat,
                Some(t) => Ground::Placed(Arc::new(Placed::from_godot(t.clone(), origin, yaw))),
            });
        }
        for h in 0..self.planters.len().min(self.planted.len()) {
            self.planted[h] = self.plant(h);
        }
        self.world_valid = false;
        self.local_valid = false;
    }

    fn horse_mut(&mut self, i: usize) -> Result<&mut Kgts, String> {
        let n = self.horses.len();
        self.horses
            .get_mut(i)
            .ok_or_else(|| format!("no horse {i} (the herd has {n})"))
    }

    pub fn set_froude(&mut self, i: usize, froude: f64) -> Result<(), String> {
        self.horse_mut(i)?.input(Input::Froude(froude))
    }

    /// Horse i's heading control (-1 full right .. 1 full left, `Input::Steer`).
    pub fn set_steer(&mut self, i: usize, command: f64) -> Result<(), String> {
        self.horse_mut(i)?.input(Input::Steer(command))
    }

    /// Every horse's ground point under its trunk's origin and its heading, in the world
    /// (Godot frame: position, yaw about +Y, 0 facing -Z), through its placement.
    pub fn ground_poses(&self) -> Vec<(Vec3, f64)> {
        self.planted
            .iter()
            .zip(&self.placements)
            .map(|(p, &(origin, yaw))| {
                let v = to_godot([p.root_pos[0], p.root_pos[1], 0.0]);
                let (s, c) = yaw.sin_cos();
                let pos = [
                    origin[0] + c * v[0] + s * v[2],
                    origin[1] + v[1],
                    origin[2] - s * v[0] + c * v[2],
                ];
                (pos, yaw + p.heading.to_radians())
            })
            .collect()
    }

    pub fn set_placements(&mut self, origins: &[Vec3], yaws: &[f64]) -> Result<(), String> {
        let n = self.horses.len();
        if origins.len() != n || yaws.len() != n {
            return Err(format!(
                "{} origins and {} yaws for {n} horses",
                origins.len(),
                yaws.len()
            ));
        }
        for (p, (o, y)) in self.placements.iter_mut().zip(origins.iter().zip(yaws)) {
            *p = (*o, *y);
        }
        if self.terrain.is_some() {
            self.place_on_terrain();
        }
        self.world_valid = false;
        self.local_valid = false;
        Ok(())
    }

    pub fn advance(&mut self, dt: f64) -> Result<(), String> {
        if !dt.is_finite() || dt < 0.0 {
            return Err(format!("dt must be finite and >= 0, got {dt}"));
        }
        // horses are independent: split them over the cores (the same result with any split)
        let n = self.horses.len();
        let nd = self.rig.n_dof;
        let chunk = n.div_ceil(thread_count(n)).max(1);
        let (rig, settings) = (&self.rig, &self.lib.settings.planting);
        self.horses
            .par_chunks_mut(chunk)
            .zip(self.frames.par_chunks_mut(chunk))
            .zip(self.planters.par_chunks_mut(chunk))
            .zip(self.planted.par_chunks_mut(chunk))
            .zip(self.qs.par_chunks_mut(chunk * nd))
            .try_for_each(|((((horses, frames), planters), planted), qs)| {
                for (i, h) in horses.iter_mut().enumerate() {
                    let t = h.time() + dt;
                    h.advance_to(t)?;
                    frames[i] = h.frame();
                    let q = &mut qs[i * nd..(i + 1) * nd];
                    planted[i] = plant_one(rig, settings, h, &frames[i], &mut planters[i], q);
                }
                Ok::<(), String>(())
            })?;
        self.world_valid = false;
        self.local_valid = false;
        Ok(())
    }

    /// Horse h's planted pose: its joint offsets into `qs`, its trunk returned.
    fn plant(&mut self, h: usize) -> Planted {
        let nd = self.rig.n_dof;
        plant_one(
            &self.rig,
            &self.lib.settings.planting,
            &self.horses[h],
            &self.frames[h],
            &mut self.planters[h],
            &mut self.qs[h * nd..(h + 1) * nd],
        )
    }

    /// The planted trunks (one per horse).
    pub fn planted(&self) -> &[Planted] {
        &self.planted
    }

    fn compute_local(&mut self) {
        let nb = self.rig.bones();
        let nd = self.rig.n_dof;
        self.local.resize(self.frames.len() * nb, [0.0; 4]);
        let (rig, rest, driven) = (&self.rig, &self.rest, &self.driven);
        let (planted, qs) = (&self.planted, &self.qs);
        for_horses(&mut self.local, nb, |h0, rows| {
            for (i, local) in rows.chunks_exact_mut(nb).enumerate() {
                let h = h0 + i;
                let q = &qs[h * nd..(h + 1) * nd];
                local.copy_from_slice(rest);
                for &b in driven {
                    local[b] = quat_to_godot(rig.local_quat(b, q));
                }
                local[0] = quat_to_godot(mat_to_quat(&planted[h].root_rot));
            }
        });
        self.local_valid = true;
    }

    /// Local bone rotations (Godot frame, quaternions x y z w) of every horse: N x bones x 4.
    pub fn bone_rotations(&mut self, out: &mut [f32]) {
        if !self.local_valid {
            self.compute_local();
        }
        for (o, q) in out.chunks_exact_mut(4).zip(&self.local) {
            for k in 0..4 {
                o[k] = q[k] as f32;
            }
        }
    }

    /// Bone `bone`'s world transform for every horse (MultiMesh TRANSFORM_3D layout).
    pub fn bone_world_buffer(&mut self, bone: usize, out: &mut [f32]) {
        if !self.world_valid {
            self.compute_world();
        }
        let nb = self.rig.bones();
        for (o, w) in out
            .chunks_exact_mut(12)
            .zip(self.world.iter().skip(bone).step_by(nb))
        {
            o.copy_from_slice(w);
        }
    }

    /// Every bone's world transform of every horse, horse-major (horse h's bone b at row
    /// h * bones + b, 12 floats each in the MultiMesh TRANSFORM_3D layout): the rows of a
    /// skinning texture (the herd's skinned bodies, scenes/herd_body.gd). `out` holds
    /// exactly N x bones x 12 floats. Written straight into `out` when nothing is cached: a
    /// herd frame's skinning data is 1.3 MB for 1000 horses, and each copy costs ~0.1 ms.
    pub fn world_buffer(&mut self, out: &mut [f32]) {
        let rows = self.frames.len() * self.rig.bones();
        let (dst, rest) = out.as_chunks_mut::<12>();
        assert!(
            dst.len() == rows && rest.is_empty(),
            "world_buffer: {} floats for {rows} bones",
            out.len()
        );
        if self.world_valid {
            dst.copy_from_slice(&self.world);
        } else {
            self.world_into(dst);
        }
    }

    /// Fills the cache the per-bone buffers read.
    fn compute_world(&mut self) {
        let mut world = std::mem::take(&mut self.world);
        world.resize(self.frames.len() * self.rig.bones(), [0.0; 12]);
        self.world_into(&mut world);
        self.world = world;
        self.world_valid = true;
    }

    /// Every horse's bone world transforms into `dst` (horses x bones rows).
    fn world_into(&mut self, dst: &mut [[f32; 12]]) {
        if self.planar && self.planted.iter().all(|p| p.roll == 0.0) {
            return self.world_planar_into(dst);
        }
        if !self.local_valid {
            self.compute_local();
        }
        let nb = self.rig.bones();
        let (rig, local, placements, planted) =
            (&self.rig, &self.local, &self.placements, &self.planted);
        for_horses(dst, nb, |h0, rows| {
            let mut rot: Vec<Mat3> = vec![[[0.0; 3]; 3]; nb];
            let mut pos: Vec<Vec3> = vec![[0.0; 3]; nb];
            for (i, world) in rows.chunks_exact_mut(nb).enumerate() {
                let h = h0 + i;
                let (origin, yaw) = placements[h];
                let (s, c) = yaw.sin_cos();
                let base: Mat3 = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]];
                for b in 0..nb {
                    match rig.parent[b] {
                        None => {
                            let p = mat_vec(&base, to_godot(planted[h].root_pos));
                            rot[b] = mat_mul(&base, &quat_to_mat(local[h * nb + b]));
                            pos[b] = [origin[0] + p[0], origin[1] + p[1], origin[2] + p[2]];
                        }
                        Some(p) => {
                            let l = quat_to_mat(local[h * nb + b]);
                            let a = mat_vec(&rot[p], to_godot(rig.anchor[b]));
                            pos[b] = [pos[p][0] + a[0], pos[p][1] + a[1], pos[p][2] + a[2]];
                            rot[b] = mat_mul(&rot[p], &l);
                        }
                    }
                    let (r, o) = (&rot[b], pos[b]);
                    world[b] = [
                        r[0][0] as f32,
                        r[0][1] as f32,
                        r[0][2] as f32,
                        o[0] as f32,
                        r[1][0] as f32,
                        r[1][1] as f32,
                        r[1][2] as f32,
                        o[1] as f32,
                        r[2][0] as f32,
                        r[2][1] as f32,
                        r[2][2] as f32,
                        o[2] as f32,
                    ];
                }
            }
        });
    }
}

impl Herd {
    /// `world_into` for a planar rig (see `planar`): R = Ry(yaw) Rx(phi), phi summed along
    /// the chain; positions by the same rotations.
    fn world_planar_into(&self, dst: &mut [[f32; 12]]) {
        let nb = self.rig.bones();
        let anchors: Vec<Vec3> = self.rig.anchor.iter().map(|a| to_godot(*a)).collect();
        let nd = self.rig.n_dof;
        let (rig, qs, placements, planted) = (&self.rig, &self.qs, &self.placements, &self.planted);
        for_horses(dst, nb, |h0, rows| {
            let mut phi = vec![0.0f64; nb];
            let mut sc = vec![(0.0f64, 1.0f64); nb];
            let mut pos: Vec<Vec3> = vec![[0.0; 3]; nb];
            for (i, world) in rows.chunks_exact_mut(nb).enumerate() {
                let h = h0 + i;
                let q = &qs[h * nd..(h + 1) * nd];
                let (origin, yaw) = placements[h];
                let (sy, cy) = yaw.sin_cos();
                let pl = &planted[h];
                // the chain sums first, so that the sines are independent of each other; the
                // trunk's pitch turns about Godot's X like every bone here (no roll)
                let pitch = pl.pitch.to_radians();
                for b in 0..nb {
                    phi[b] = match rig.parent[b] {
                        None => pitch,
                        Some(p) => phi[p] + rig.theta(b, q),
                    };
                }
                for b in 0..nb {
                    sc[b] = sin_cos(phi[b]);
                }
                for b in 0..nb {
                    match rig.parent[b] {
                        None => {
                            let v = to_godot(pl.root_pos);
                            pos[b] = [
                                origin[0] + cy * v[0] + sy * v[2],
                                origin[1] + v[1],
                                origin[2] - sy * v[0] + cy * v[2],
                            ];
                        }
                        Some(p) => {
                            let (sp, cp) = sc[p];
                            let a = anchors[b];
                            // Rx(phi_p) a, then Ry(yaw)
                            let v = [a[0], cp * a[1] - sp * a[2], sp * a[1] + cp * a[2]];
                            pos[b] = [
                                pos[p][0] + cy * v[0] + sy * v[2],
                                pos[p][1] + v[1],
                                pos[p][2] - sy * v[0] + cy * v[2],
                            ];
                        }
                    }
                    let (s, c) = sc[b];
                    let o = pos[b];
                    world[b] = [
                        cy as f32,
                        (sy * s) as f32,
                        (sy * c) as f32,
                        o[0] as f32,
                        0.0,
                        c as f32,
                        -s as f32,
                        o[1] as f32,
                        -sy as f32,
                        (cy * s) as f32,
                        (cy * c) as f32,
                        o[2] as f32,
                    ];
                }
            }
        });
    }

    /// The general path, for tests (the planar one must agree with it).
    pub fn bone_world_buffer_general(&mut self, bone: usize, out: &mut [f32]) {
        let planar = std::mem::replace(&mut self.planar, false);
        self.world_valid = false;
        self.bone_world_buffer(bone, out);
        self.planar = planar;
        self.world_valid = false;
    }
}

/// Herds smaller than this are worked on one thread (a thread costs more than a few horses).
const PARALLEL_MIN: usize = 64;
const MAX_THREADS: usize = 8;

/// Threads to split `n` horses over.
fn thread_count(n: usize) -> usize {
    if n < PARALLEL_MIN {
        1
    } else {
        rayon::current_num_threads().min(MAX_THREADS)
    }
}

/// `f(first horse, its rows)` over `data` (`per` items a horse, horse-major), the horses split
/// over the cores; every horse's rows are written by exactly one call.
fn for_horses<T: Send>(data: &mut [T], per: usize, f: impl Fn(usize, &mut [T]) + Sync) {
    let n = data.len() / per.max(1);
    let threads = thread_count(n);
    if threads <= 1 {
        return f(0, data);
    }
    let chunk = n.div_ceil(threads).max(1);
    data.par_chunks_mut(chunk * per)
        .enumerate()
        .for_each(|(i, rows)| f(i * chunk, rows));
}

/// One horse's planted pose at its frame `f`: joint offsets into `q`, the trunk returned.
fn plant_one(
    rig: &Rig,
    settings: &PlantSettings,
    kg: &Kgts,
    f: &Frame,
    planter: &mut Planter,
    q: &mut [f64],
) -> Planted {
    fill_q(rig, &f.angles, q);
    planter.pose(kg, f, settings, q)
}

fn fill_q(rig: &Rig, angles: &[f64; 21], q: &mut [f64]) {
    for (s, &(dof, sign)) in rig.slot_dof.iter().enumerate() {
        q[dof] = sign * angles[s].to_radians();
    }
}
