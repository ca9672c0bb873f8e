//! `KgtsHerd`: many horses advanced and posed in one call (API.md). Calls
//! `muybridge_core::herd`.

use godot::prelude::*;
use muybridge_core::herd::Herd;

use crate::last_error::{LastError, EMPTY_LIBRARY};
use crate::library::KgtsLibrary;
use crate::terrain::KgtsTerrain;

#[derive(GodotClass)]
#[class(base = RefCounted, init, tool)]
pub struct KgtsHerd {
    herd: Option<Herd>,
    errors: LastError,
}

impl KgtsHerd {
    fn result(&mut self, r: Result<(), String>) -> bool {
        self.errors.record(r)
    }

    fn with(&mut self, f: impl FnOnce(&mut Herd) -> Result<(), String>) -> bool {
        self.errors.with(self.herd.as_mut(), f)
    }

    /// `f(herd, index)` for one horse's index from GDScript (a negative one is an error).
    fn with_horse(
        &mut self,
        index: i64,
        f: impl FnOnce(&mut Herd, usize) -> Result<(), String>,
    ) -> bool {
        if index < 0 {
            return self.result(Err(format!("no horse {index}")));
        }
        self.with(|h| f(h, index as usize))
    }

    fn per_horse(&self, f: impl Fn(&muybridge_core::kgts::Frame) -> f64) -> PackedFloat64Array {
        match &self.herd {
            Some(h) => {
                PackedFloat64Array::from(h.frames().iter().map(f).collect::<Vec<_>>().as_slice())
            }
            None => PackedFloat64Array::new(),
        }
    }
}

#[godot_api]
impl KgtsHerd {
    #[func]
    fn load_library(&mut self, path: GString) -> bool {
        match KgtsLibrary::load_path(&path) {
            Ok(lib) => {
                self.herd = Some(Herd::new(lib));
                self.result(Ok(()))
            }
            Err(e) => self.result(Err(e)),
        }
    }

    #[func]
    fn set_library(&mut self, library: Option<Gd<KgtsLibrary>>) -> bool {
        match library.and_then(|l| l.bind().inner.clone()) {
            Some(lib) => {
                self.herd = Some(Herd::new(lib));
                self.result(Ok(()))
            }
            None => self.result(Err(EMPTY_LIBRARY.into())),
        }
    }

    #[func]
    fn last_error(&self) -> GString {
        self.errors.get()
    }

    #[func]
    fn spawn(
        &mut self,
        froudes: PackedFloat64Array,
        #[opt(default = &PackedFloat64Array::new())] time_offsets: PackedFloat64Array,
    ) -> bool {
        self.with(|h| h.spawn(froudes.as_slice(), time_offsets.as_slice()))
    }

    #[func]
    fn get_count(&self) -> i64 {
        self.herd.as_ref().map_or(0, |h| h.len() as i64)
    }

    #[func]
    fn set_froude(&mut self, index: i64, froude: f64) -> bool {
        self.with_horse(index, |h, i| h.set_froude(i, froude))
    }

    #[func]
    fn set_froudes(&mut self, froudes: PackedFloat64Array) -> bool {
        self.with(|h| {
            if froudes.len() != h.len() {
                return Err(format!(
                    "{} Froude numbers for {} horses",
                    froudes.len(),
                    h.len()
                ));
            }
            for (i, &f) in froudes.as_slice().iter().enumerate() {
                h.set_froude(i, f)?;
            }
            Ok(())
        })
    }

    #[func]
    fn advance(&mut self, dt: f64) -> bool {
        self.with(|h| h.advance(dt))
    }

    #[func]
    fn get_root_x(&self) -> PackedFloat64Array {
        self.per_horse(|f| f.root_x)
    }

    #[func]
    fn get_velocities(&self) -> PackedFloat64Array {
        self.per_horse(|f| f.velocity)
    }

    #[func]
    fn get_froudes(&self) -> PackedFloat64Array {
        self.per_horse(|f| f.froude)
    }

    #[func]
    fn get_gaits(&self) -> PackedStringArray {
        match &self.herd {
            Some(h) => crate::convert::strings(
                h.frames()
                    .iter()
                    .map(|f| h.library().gait(f.gait).name.as_str()),
            ),
            None => PackedStringArray::new(),
        }
    }

    #[func]
    fn get_contacts(&self) -> PackedByteArray {
        match &self.herd {
            Some(h) => {
                let v: Vec<u8> = h
                    .frames()
                    .iter()
                    .flat_map(|f| f.limbs.iter().map(|l| l.contact as u8))
                    .collect();
                PackedByteArray::from(v.as_slice())
            }
            None => PackedByteArray::new(),
        }
    }

    #[func]
    fn get_slot_angles(&self) -> PackedFloat64Array {
        match &self.herd {
            Some(h) => {
                let v: Vec<f64> = h.frames().iter().flat_map(|f| f.angles).collect();
                PackedFloat64Array::from(v.as_slice())
            }
            None => PackedFloat64Array::new(),
        }
    }

    #[func]
    fn get_bone_rotations(&mut self) -> PackedFloat32Array {
        let mut out = PackedFloat32Array::new();
        if let Some(h) = &mut self.herd {
            out.resize(h.len() * h.rig().bones() * 4);
            h.bone_rotations(out.as_mut_slice());
        }
        out
    }

    /// Every horse plants on this terrain from now on, each through its placement (`null`:
    /// the flat ground); kept across `spawn` and placements.
    #[func]
    fn set_terrain(&mut self, terrain: Option<Gd<KgtsTerrain>>) -> bool {
        let inner = match terrain {
            None => None,
            Some(t) => match t.bind().inner.clone() {
                Some(inner) => Some(inner),
                None => {
                    return self
                        .errors
                        .record(Err("the KgtsTerrain has no terrain loaded".into()))
                }
            },
        };
        self.with(|h| {
            h.set_terrain(inner);
            Ok(())
        })
    }

    /// The heading control of one horse (-1 full right .. 1 full left).
    #[func]
    fn set_steer(&mut self, index: i64, command: f64) -> bool {
        self.with_horse(index, |h, i| h.set_steer(i, command))
    }

    /// The same heading control for every horse: a formation keeps its shape (each path is
    /// the others' moved), so a herd steered this way never runs into itself.
    #[func]
    fn set_steer_all(&mut self, command: f64) -> bool {
        self.with(|h| (0..h.len()).try_for_each(|i| h.set_steer(i, command)))
    }

    /// Each horse's ground point under its trunk (world, through its placement).
    #[func]
    fn get_ground_positions(&self) -> PackedVector3Array {
        let poses = self
            .herd
            .as_ref()
            .map(|h| h.ground_poses())
            .unwrap_or_default();
        let v: Vec<Vector3> = poses
            .iter()
            .map(|(p, _)| Vector3::new(p[0] as f32, p[1] as f32, p[2] as f32))
            .collect();
        PackedVector3Array::from(v.as_slice())
    }

    /// Each horse's heading (radians about +Y, 0 facing -Z).
    #[func]
    fn get_headings(&self) -> PackedFloat64Array {
        let poses = self
            .herd
            .as_ref()
            .map(|h| h.ground_poses())
            .unwrap_or_default();
        let v: Vec<f64> = poses.iter().map(|&(_, yaw)| yaw).collect();
        PackedFloat64Array::from(v.as_slice())
    }

    #[func]
    fn set_placements(&mut self, origins: PackedVector3Array, yaws: PackedFloat64Array) -> bool {
        let o: Vec<[f64; 3]> = origins
            .as_slice()
            .iter()
            .map(|v| [v.x as f64, v.y as f64, v.z as f64])
            .collect();
        self.with(|h| h.set_placements(&o, yaws.as_slice()))
    }

    /// Every bone's world transform of every horse, horse-major: N x bones x 12 floats (the
    /// TRANSFORM_3D layout of `get_bone_world_buffer`), one skinning-texture row per horse.
    #[func]
    fn get_world_buffer(&mut self) -> PackedFloat32Array {
        let mut out = PackedFloat32Array::new();
        self.errors.with(self.herd.as_mut(), |h| {
            out.resize(h.len() * h.rig().bones() * 12);
            h.world_buffer(out.as_mut_slice());
            Ok(())
        });
        out
    }

    /// `get_world_buffer` as the bytes of its floats (native byte order): what
    /// `Image.set_data(bones * 3, N, false, Image.FORMAT_RGBAF, ...)` takes for a skinning
    /// texture, without `to_byte_array()`'s copy of the whole buffer every frame.
    #[func]
    fn get_world_bytes(&mut self) -> PackedByteArray {
        let mut out = PackedByteArray::new();
        self.errors.with(self.herd.as_mut(), |h| {
            let floats = h.len() * h.rig().bones() * 12;
            out.resize(floats * 4);
            // SAFETY: every bit pattern is a valid f32, and align_to_mut only hands out the
            // aligned middle (Godot's buffers are 16-byte aligned; else the copy below)
            let (head, middle, tail) = unsafe { out.as_mut_slice().align_to_mut::<f32>() };
            if head.is_empty() && tail.is_empty() {
                h.world_buffer(middle);
            } else {
                let mut v = vec![0f32; floats];
                h.world_buffer(&mut v);
                for (b, f) in out.as_mut_slice().chunks_exact_mut(4).zip(&v) {
                    b.copy_from_slice(&f.to_ne_bytes());
                }
            }
            Ok(())
        });
        out
    }

    #[func]
    fn get_bone_world_buffer(&mut self, bone: i64) -> PackedFloat32Array {
        let mut out = PackedFloat32Array::new();
        // on failure `out` stays empty and last_error() says why
        self.errors.with(self.herd.as_mut(), |h| {
            if bone < 0 || bone as usize >= h.rig().bones() {
                return Err(format!(
                    "no bone {bone} (the skeleton has {})",
                    h.rig().bones()
                ));
            }
            out.resize(h.len() * 12);
            h.bone_world_buffer(bone as usize, out.as_mut_slice());
            Ok(())
        });
        out
    }
}
