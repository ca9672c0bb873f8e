//! `KgtsLibrary`: a loaded, validated gait library (API.md).

use std::sync::Arc;

use godot::prelude::*;
use muybridge_core::library::{Geometry, Library, StrideRule, LIMBS, SLOTS};
use muybridge_core::pose::{quat_to_godot, size_to_godot, to_godot};
use muybridge_core::transition::stage_table;

use crate::convert::{dset, floats, fs_path, gs, quat, strings, vec3};

#[derive(GodotClass)]
#[class(base = RefCounted, init, tool)]
pub struct KgtsLibrary {
    pub(crate) inner: Option<Arc<Library>>,
    path: GString,
    last_error: GString,
}

impl KgtsLibrary {
    /// A wrapper sharing an already loaded library.
    pub fn wrap(inner: Arc<Library>, path: GString) -> Gd<KgtsLibrary> {
        Gd::from_object(KgtsLibrary {
            inner: Some(inner),
            path,
            last_error: GString::new(),
        })
    }

    /// Loads `path` (any Godot path); the error is the core's one-line message.
    pub fn load_path(path: &GString) -> Result<Arc<Library>, String> {
        Library::load(&fs_path(path))
            .map(Arc::new)
            .map_err(|e| e.to_string())
    }

    fn lib(&mut self) -> Option<Arc<Library>> {
        match &self.inner {
            Some(l) => Some(l.clone()),
            None => {
                self.last_error = "no library loaded".into();
                None
            }
        }
    }

    fn gait_of(&mut self, lib: &Library, name: &GString) -> Option<usize> {
        let found = lib.gait_index(&name.to_string());
        if found.is_none() {
            self.last_error = gs(format!(
                "unknown gait \"{name}\" (the library has {:?})",
                names(lib)
            ));
        }
        found
    }
}

pub fn names(lib: &Library) -> Vec<String> {
    lib.gaits.iter().map(|g| g.name.clone()).collect()
}

fn law_dict(l: &muybridge_core::library::Law) -> VarDictionary {
    let mut d = VarDictionary::new();
    dset(&mut d, "coefficient", l.coefficient);
    dset(&mut d, "exponent", l.exponent);
    d
}

#[godot_api]
impl KgtsLibrary {
    /// Reads and validates a library; `false` + `last_error()` on failure (the library held
    /// before stays).
    #[func]
    fn load(&mut self, path: GString) -> bool {
        match KgtsLibrary::load_path(&path) {
            Ok(lib) => {
                self.inner = Some(lib);
                self.path = path;
                self.last_error = GString::new();
                true
            }
            Err(e) => {
                self.last_error = gs(&e);
                false
            }
        }
    }

    #[func]
    fn last_error(&self) -> GString {
        self.last_error.clone()
    }

    #[func]
    fn is_loaded(&self) -> bool {
        self.inner.is_some()
    }

    #[func]
    fn get_path(&self) -> GString {
        self.path.clone()
    }

    #[func]
    fn get_gait_names(&self) -> PackedStringArray {
        self.inner
            .as_ref()
            .map(|l| strings(names(l)))
            .unwrap_or_default()
    }

    #[func]
    fn get_gait_info(&mut self, gait: GString) -> VarDictionary {
        let mut d = VarDictionary::new();
        let Some(lib) = self.lib() else { return d };
        let Some(g) = self.gait_of(&lib, &gait) else {
            return d;
        };
        let g = lib.gait(g);
        dset(&mut d, "symmetry", g.symmetry.as_str());
        dset(&mut d, "froude_lower", g.froude_lower);
        dset(&mut d, "froude_upper", g.froude_upper);
        dset(&mut d, "slider", floats(&g.slider));
        let mut off = VarDictionary::new();
        for (i, limb) in LIMBS.iter().enumerate() {
            dset(&mut off, limb, g.offsets[i]);
        }
        dset(&mut d, "phase_offsets_percent", off);
        dset(&mut d, "duty_factor_fore", law_dict(&g.duty_fore));
        dset(&mut d, "duty_factor_hind", law_dict(&g.duty_hind));
        dset(
            &mut d,
            "relative_stride_length",
            law_dict(&g.relative_stride_length),
        );
        self.last_error = GString::new();
        d
    }

    #[func]
    fn get_settings(&self) -> VarDictionary {
        match &self.inner {
            Some(l) => crate::convert::json_to_variant(&l.settings.to_json()).to(),
            None => VarDictionary::new(),
        }
    }

    #[func]
    fn get_hip_height(&self) -> f64 {
        self.inner.as_ref().map_or(0.0, |l| l.hip_height)
    }

    #[func]
    fn get_gravity(&self) -> f64 {
        self.inner.as_ref().map_or(0.0, |l| l.gravity)
    }

    #[func]
    fn gait_for_froude(&mut self, froude: f64) -> GString {
        match self.lib() {
            Some(l) if froude.is_finite() => l.gait(l.gait_for_froude(froude)).name.as_str().into(),
            _ => GString::new(),
        }
    }

    #[func]
    fn velocity(&mut self, froude: f64) -> f64 {
        self.lib().map_or(0.0, |l| l.velocity(froude))
    }

    #[func]
    fn duty_factor(&mut self, gait: GString, limb: GString, froude: f64) -> f64 {
        let Some(lib) = self.lib() else { return -1.0 };
        let Some(g) = self.gait_of(&lib, &gait) else {
            return -1.0;
        };
        let Some(l) = LIMBS.iter().position(|x| limb == *x) else {
            self.last_error = gs(format!("unknown limb \"{limb}\" (FL FR HL HR)"));
            return -1.0;
        };
        lib.gait(g).duty(l, froude)
    }

    #[func]
    fn stride_length(&mut self, gait: GString, froude: f64) -> f64 {
        let Some(lib) = self.lib() else { return 0.0 };
        let Some(g) = self.gait_of(&lib, &gait) else {
            return 0.0;
        };
        lib.gait(g).stride_length_at(froude)
    }

    #[func]
    fn stride_frequency(
        &mut self,
        gait: GString,
        froude: f64,
        #[opt(default = "")] rule: GString,
    ) -> f64 {
        let Some(lib) = self.lib() else { return 0.0 };
        let Some(g) = self.gait_of(&lib, &gait) else {
            return 0.0;
        };
        let rule = if rule.is_empty() {
            lib.settings.stride_frequency
        } else {
            match StrideRule::parse(&rule.to_string()) {
                Some(r) => r,
                None => {
                    self.last_error = gs(format!("unknown rule \"{rule}\" (no_slip, eq_4_4)"));
                    return 0.0;
                }
            }
        };
        lib.stride_frequency(rule, g, froude)
    }

    #[func]
    fn transition_stages(&mut self, from: GString, to: GString) -> PackedFloat64Array {
        let Some(lib) = self.lib() else {
            return PackedFloat64Array::new();
        };
        let (Some(a), Some(b)) = (self.gait_of(&lib, &from), self.gait_of(&lib, &to)) else {
            return PackedFloat64Array::new();
        };
        floats(&stage_table(
            &lib.gait(a).offsets,
            &lib.gait(b).offsets,
            lib.settings.stages_per_cycle,
        ))
    }

    #[func]
    fn evaluate_slots(&mut self, gait: GString, phase: f64, froude: f64) -> PackedFloat64Array {
        let Some(lib) = self.lib() else {
            return PackedFloat64Array::new();
        };
        let Some(g) = self.gait_of(&lib, &gait) else {
            return PackedFloat64Array::new();
        };
        let values: Vec<f64> = (0..21)
            .map(|s| lib.gait(g).adjusted(s, phase, froude))
            .collect();
        floats(&values)
    }

    #[func]
    fn get_slot_names(&self) -> PackedStringArray {
        strings(SLOTS)
    }

    #[func]
    fn get_dof_names(&self) -> PackedStringArray {
        self.inner
            .as_ref()
            .map(|l| strings(&l.skeleton.dof_order))
            .unwrap_or_default()
    }

    #[func]
    fn get_bone_count(&self) -> i64 {
        self.inner
            .as_ref()
            .map_or(0, |l| l.skeleton.bones.len() as i64)
    }

    #[func]
    fn get_bones(&self) -> Array<VarDictionary> {
        let mut out = Array::new();
        let Some(lib) = &self.inner else { return out };
        let sk = &lib.skeleton;
        for (i, b) in sk.bones.iter().enumerate() {
            let mut d = VarDictionary::new();
            dset(&mut d, "name", b.name.as_str());
            let parent = b.parent.map(|p| sk.bones[p].name.as_str()).unwrap_or("");
            dset(&mut d, "parent", parent);
            dset(&mut d, "parent_index", b.parent.map_or(-1, |p| p as i64));
            dset(&mut d, "part", b.part.as_str());
            dset(&mut d, "limb", b.limb.as_deref().unwrap_or(""));
            dset(&mut d, "role", b.role.as_str());
            dset(&mut d, "length", b.length);
            dset(&mut d, "axis", vec3(to_godot(b.axis)));
            dset(&mut d, "rest_position", vec3(to_godot(b.rest_origin)));
            let rest = match (b.parent, &b.joint) {
                (Some(p), Some(j)) => {
                    let theta = (b.rest_angle_deg - sk.bones[p].rest_angle_deg).to_radians();
                    let (s, c) = (0.5 * theta).sin_cos();
                    Transform3D::new(
                        Basis::from_quaternion(quat(quat_to_godot([0.0, -s, 0.0, c]))),
                        vec3(to_godot(j.anchor)),
                    )
                }
                _ => Transform3D::new(Basis::IDENTITY, vec3(to_godot(sk.rest_root_position))),
            };
            dset(&mut d, "rest_transform", rest);
            let mut g = VarDictionary::new();
            match &b.geometry {
                Geometry::Box { center, size } => {
                    dset(&mut g, "type", "box");
                    dset(&mut g, "center", vec3(to_godot(*center)));
                    dset(&mut g, "size", vec3(size_to_godot(*size)));
                }
                Geometry::Capsule { start, end, radius } => {
                    dset(&mut g, "type", "capsule");
                    dset(&mut g, "start", vec3(to_godot(*start)));
                    dset(&mut g, "end", vec3(to_godot(*end)));
                    dset(&mut g, "radius", *radius);
                }
            }
            dset(&mut d, "geometry", g);
            dset(&mut d, "mass", b.mass);
            dset(
                &mut d,
                "joint",
                b.joint.as_ref().map_or("", |j| j.name.as_str()),
            );
            let dofs: Vec<&str> = b
                .joint
                .as_ref()
                .map(|j| j.dofs.iter().map(|d| d.name.as_str()).collect())
                .unwrap_or_default();
            dset(&mut d, "dofs", strings(dofs));
            dset(&mut d, "slot", sk.bone_slot(i).map_or(-1, |s| s as i64));
            out.push(&d);
        }
        out
    }
}
