//! `KgtsRuntime`: one horse's KGTS (API.md). Converts and calls `muybridge_core::runtime`.

use godot::classes::{Node3D, Skeleton3D};
use godot::prelude::*;
use muybridge_core::library::LIMBS;
use muybridge_core::pose::to_godot;
use muybridge_core::runtime::Runtime;
use serde_json::Value;

use crate::convert::{floats, fs_path, json_to_variant, quat, strings, vec3};
use crate::last_error::{LastError, EMPTY_LIBRARY, NO_LIBRARY};
use crate::library::KgtsLibrary;
use crate::terrain::KgtsTerrain;
use muybridge_core::terrain::Ground;

#[derive(GodotClass)]
#[class(base = RefCounted, init, tool)]
pub struct KgtsRuntime {
    rt: Option<Runtime>,
    library: Option<Gd<KgtsLibrary>>,
    ground: Ground,
    errors: LastError,
}

impl KgtsRuntime {
    /// A runtime on `lib` standing on this object's ground.
    fn new_runtime(&self, lib: std::sync::Arc<muybridge_core::library::Library>) -> Runtime {
        let mut rt = Runtime::new(lib);
        rt.set_ground(self.ground.clone());
        rt
    }

    fn result(&mut self, r: Result<(), String>) -> bool {
        self.errors.record(r)
    }

    /// Runs `f` on the runtime, or fails with "no library".
    fn with(&mut self, f: impl FnOnce(&mut Runtime) -> Result<(), String>) -> bool {
        self.errors.with(self.rt.as_mut(), f)
    }

    fn frame_f64(&self, f: impl Fn(&muybridge_core::kgts::Frame) -> f64) -> f64 {
        self.rt.as_ref().and_then(Runtime::frame).map_or(0.0, f)
    }

    fn gait_name(&self, g: usize) -> GString {
        self.rt.as_ref().map_or(GString::new(), |rt| {
            rt.library().gait(g).name.as_str().into()
        })
    }

    fn limb_strings(
        &self,
        f: impl Fn(&muybridge_core::kgts::LimbFrame) -> String,
    ) -> PackedStringArray {
        match self.rt.as_ref().and_then(Runtime::frame) {
            Some(fr) => strings(fr.limbs.iter().map(f)),
            None => PackedStringArray::new(),
        }
    }

    fn limb_floats(
        &self,
        f: impl Fn(&muybridge_core::kgts::LimbFrame) -> f64,
    ) -> PackedFloat64Array {
        match self.rt.as_ref().and_then(Runtime::frame) {
            Some(fr) => floats(&fr.limbs.iter().map(f).collect::<Vec<_>>()),
            None => PackedFloat64Array::new(),
        }
    }

    fn changes_from(&self, from: usize) -> Array<VarDictionary> {
        let mut out = Array::new();
        if let Some(k) = self.rt.as_ref().and_then(Runtime::kgts) {
            for c in k.changes().iter().skip(from) {
                out.push(&json_to_variant(&c.to_json(k.library())).to::<VarDictionary>());
            }
        }
        out
    }
}

#[godot_api]
impl KgtsRuntime {
    // ---- library and settings

    #[func]
    fn load_library(&mut self, path: GString) -> bool {
        match KgtsLibrary::load_path(&path) {
            Ok(lib) => {
                self.library = Some(KgtsLibrary::wrap(lib.clone(), path));
                self.rt = Some(self.new_runtime(lib));
                self.result(Ok(()))
            }
            Err(e) => self.result(Err(e)),
        }
    }

    #[func]
    fn set_library(&mut self, library: Option<Gd<KgtsLibrary>>) -> bool {
        let inner = library.as_ref().and_then(|l| l.bind().inner.clone());
        match inner {
            Some(lib) => {
                self.library = library;
                self.rt = Some(self.new_runtime(lib));
                self.result(Ok(()))
            }
            None => self.result(Err(EMPTY_LIBRARY.into())),
        }
    }

    #[func]
    fn get_library(&self) -> Option<Gd<KgtsLibrary>> {
        self.library.clone()
    }

    #[func]
    fn last_error(&self) -> GString {
        self.errors.get()
    }

    /// The ground the hooves plant on from now on: a loaded `KgtsTerrain`, or null for the
    /// flat ground (a library set later keeps it).
    #[func]
    fn set_terrain(&mut self, terrain: Option<Gd<KgtsTerrain>>) -> bool {
        let ground = match terrain {
            None => Ground::Flat,
            Some(t) => match t.bind().inner.clone() {
                Some(inner) => Ground::Terrain(inner),
                None => return self.result(Err("the KgtsTerrain has no terrain loaded".into())),
            },
        };
        self.ground = ground.clone();
        self.with(|rt| {
            rt.set_ground(ground);
            Ok(())
        })
    }

    #[func]
    fn set_mode(&mut self, mode: GString) -> bool {
        self.with(|rt| rt.set_mode(&mode.to_string()))
    }

    #[func]
    fn get_mode(&self) -> GString {
        self.rt
            .as_ref()
            .map_or(GString::new(), |rt| rt.settings().mode.name().into())
    }

    #[func]
    fn set_auto_check(&mut self, check: GString) -> bool {
        self.with(|rt| rt.set_auto_check(&check.to_string()))
    }

    #[func]
    fn get_auto_check(&self) -> GString {
        self.rt
            .as_ref()
            .map_or(GString::new(), |rt| rt.settings().auto_check.name().into())
    }

    #[func]
    fn set_stride_frequency_rule(&mut self, rule: GString) -> bool {
        self.with(|rt| rt.set_stride_frequency_rule(&rule.to_string()))
    }

    #[func]
    fn get_stride_frequency_rule(&self) -> GString {
        self.rt.as_ref().map_or(GString::new(), |rt| {
            rt.settings().stride_frequency.name().into()
        })
    }

    #[func]
    fn set_exact_curves(&mut self, exact: bool) {
        if let Some(rt) = &mut self.rt {
            rt.set_exact(exact);
        }
    }

    #[func]
    fn get_exact_curves(&self) -> bool {
        self.rt.as_ref().is_some_and(Runtime::exact)
    }

    // ---- running

    #[func]
    fn start(&mut self, froude: f64, #[opt(default = "")] gait: GString) -> bool {
        let g = gait.to_string();
        self.with(|rt| rt.start(froude, (!g.is_empty()).then_some(g.as_str())))
    }

    #[func]
    fn is_started(&self) -> bool {
        self.rt.as_ref().is_some_and(Runtime::is_started)
    }

    #[func]
    fn advance(&mut self, dt: f64) -> bool {
        self.with(|rt| rt.advance(dt))
    }

    #[func]
    fn advance_to(&mut self, time: f64) -> bool {
        self.with(|rt| rt.advance_to(time))
    }

    #[func]
    fn get_time(&self) -> f64 {
        self.frame_f64(|f| f.time)
    }

    // ---- inputs

    #[func]
    fn set_froude(&mut self, froude: f64) -> bool {
        self.with(|rt| rt.set_froude(froude))
    }

    #[func]
    fn select_gait(&mut self, gait: GString) -> bool {
        self.with(|rt| rt.select_gait(&gait.to_string()))
    }

    #[func]
    fn set_gait_slider(&mut self, gait: GString, froude: f64) -> bool {
        self.with(|rt| rt.set_gait_slider(&gait.to_string(), froude))
    }

    #[func]
    fn press_transition(&mut self) -> bool {
        self.with(|rt| rt.press_transition())
    }

    /// The heading control from now on: -1 full right .. 0 straight .. 1 full left (a share
    /// of the tightest turn at the speed; API.md "Steering").
    #[func]
    fn set_steer(&mut self, steer: f64) -> bool {
        self.with(|rt| rt.set_steer(steer))
    }

    /// [the steering command in force, the path's curvature at the last breakpoint, the
    /// curvature the command asks for at the current speed] (1/m, left +); zeros before a
    /// start.
    #[func]
    fn get_steering(&self) -> PackedFloat64Array {
        let (c, k, kc) = self
            .rt
            .as_ref()
            .and_then(Runtime::kgts)
            .map_or((0.0, 0.0, 0.0), |k| k.steering());
        PackedFloat64Array::from(&[c, k, kc][..])
    }

    #[func]
    fn push_event(
        &mut self,
        time: f64,
        r#type: GString,
        #[opt(default = 0.0)] froude: f64,
        #[opt(default = "")] gait: GString,
    ) -> bool {
        self.with(|rt| rt.push_event(time, &r#type.to_string(), froude, &gait.to_string()))
    }

    #[func]
    fn get_slider(&self) -> f64 {
        self.rt
            .as_ref()
            .and_then(Runtime::kgts)
            .and_then(|k| k.controls())
            .map_or(0.0, |c| c.0)
    }

    #[func]
    fn get_selected_gait(&self) -> GString {
        match self
            .rt
            .as_ref()
            .and_then(Runtime::kgts)
            .and_then(|k| k.controls())
        {
            Some(c) => self.gait_name(c.1),
            None => GString::new(),
        }
    }

    #[func]
    fn get_gait_slider(&mut self, gait: GString) -> f64 {
        let Some(rt) = &self.rt else { return 0.0 };
        let g = match rt.gait_index(&gait.to_string()) {
            Ok(g) => g,
            Err(e) => {
                self.errors.record(Err(e));
                return 0.0;
            }
        };
        rt.kgts().and_then(|k| k.controls()).map_or(0.0, |c| c.2[g])
    }

    // ---- plans

    #[func]
    fn load_plan(&mut self, path: GString) -> bool {
        let p = fs_path(&path);
        self.with(|rt| rt.load_plan(&p))
    }

    #[func]
    fn set_plan(&mut self, steps: VarArray) -> bool {
        let mut rows = Vec::new();
        for (i, v) in steps.iter_shared().enumerate() {
            let Ok(d) = v.try_to::<VarDictionary>() else {
                return self.result(Err(format!("step {}: expected a Dictionary", i + 1)));
            };
            let mut m = serde_json::Map::new();
            for (k, val) in d.iter_shared() {
                let key = k.to_string();
                let jv = match val.get_type() {
                    VariantType::INT => Value::from(val.to::<i64>()),
                    VariantType::FLOAT => serde_json::Number::from_f64(val.to::<f64>())
                        .map_or(Value::Null, Value::Number),
                    VariantType::STRING | VariantType::STRING_NAME => {
                        Value::String(val.to_string())
                    }
                    _ => Value::Null,
                };
                m.insert(key, jv);
            }
            rows.push(Value::Object(m));
        }
        let doc = Value::Array(rows);
        self.with(|rt| rt.set_plan(&doc))
    }

    #[func]
    fn get_plan(&self) -> VarArray {
        let mut out = VarArray::new();
        if let Some(rt) = &self.rt {
            if let Some(p) = rt.plan() {
                for s in &p.steps {
                    let mut d = VarDictionary::new();
                    crate::convert::dset(&mut d, "gait", rt.library().gait(s.gait).name.as_str());
                    crate::convert::dset(&mut d, "froude", s.froude);
                    crate::convert::dset(&mut d, "cycles", s.cycles as i64);
                    out.push(&d.to_variant());
                }
            }
        }
        out
    }

    #[func]
    fn start_plan(&mut self) -> bool {
        self.with(|rt| rt.start_plan())
    }

    #[func]
    fn is_plan_running(&self) -> bool {
        self.rt
            .as_ref()
            .and_then(Runtime::kgts)
            .is_some_and(|k| k.is_plan())
    }

    #[func]
    fn is_plan_finished(&self) -> bool {
        self.rt
            .as_ref()
            .and_then(Runtime::kgts)
            .and_then(|k| k.plan_progress())
            .is_some_and(|p| p.1.is_some())
    }

    #[func]
    fn get_plan_step(&self) -> i64 {
        self.rt
            .as_ref()
            .and_then(Runtime::kgts)
            .and_then(|k| k.plan_progress())
            .map_or(-1, |p| p.0 as i64)
    }

    #[func]
    fn get_plan_end_time(&self) -> f64 {
        let Some(k) = self.rt.as_ref().and_then(Runtime::kgts) else {
            return -1.0;
        };
        match k.plan_progress() {
            Some((_, Some(end))) => k.time_of(k.settings().stages_per_cycle * end as f64),
            _ => -1.0,
        }
    }

    // ---- the current frame

    #[func]
    fn get_sigma(&self) -> f64 {
        self.frame_f64(|f| f.sigma)
    }

    #[func]
    fn get_cycle(&self) -> f64 {
        let s = self
            .rt
            .as_ref()
            .map_or(100.0, |rt| rt.settings().stages_per_cycle);
        self.frame_f64(|f| f.sigma / s)
    }

    #[func]
    fn get_gait(&self) -> GString {
        match self.rt.as_ref().and_then(Runtime::frame) {
            Some(f) => self.gait_name(f.gait),
            None => GString::new(),
        }
    }

    #[func]
    fn get_froude(&self) -> f64 {
        self.frame_f64(|f| f.froude)
    }

    #[func]
    fn get_velocity(&self) -> f64 {
        self.frame_f64(|f| f.velocity)
    }

    #[func]
    fn get_stride_frequency(&self) -> f64 {
        self.frame_f64(|f| f.stride_frequency)
    }

    #[func]
    fn get_root_x(&self) -> f64 {
        self.frame_f64(|f| f.root_x)
    }

    #[func]
    fn get_transition(&self) -> PackedStringArray {
        match self
            .rt
            .as_ref()
            .and_then(Runtime::frame)
            .and_then(|f| f.transition)
        {
            Some((a, b)) => {
                let v = [self.gait_name(a), self.gait_name(b)];
                PackedStringArray::from(&v[..])
            }
            None => PackedStringArray::new(),
        }
    }

    #[func]
    fn get_limb_modes(&self) -> PackedStringArray {
        self.limb_strings(|l| if l.transition { "transition" } else { "gait" }.to_string())
    }

    #[func]
    fn get_limb_gaits(&self) -> PackedStringArray {
        let names: Vec<String> = self
            .rt
            .as_ref()
            .map(|rt| rt.library().gaits.iter().map(|g| g.name.clone()).collect())
            .unwrap_or_default();
        self.limb_strings(|l| names[l.gait].clone())
    }

    #[func]
    fn get_limb_froudes(&self) -> PackedFloat64Array {
        self.limb_floats(|l| l.froude)
    }

    #[func]
    fn get_limb_phases(&self) -> PackedFloat64Array {
        self.limb_floats(|l| l.phase)
    }

    #[func]
    fn get_limb_stages(&self) -> PackedFloat64Array {
        self.limb_floats(|l| l.stage)
    }

    #[func]
    fn get_limb_stage_counts(&self) -> PackedFloat64Array {
        self.limb_floats(|l| l.stages)
    }

    #[func]
    fn get_contacts(&self) -> Array<bool> {
        let mut out = Array::new();
        if let Some(f) = self.rt.as_ref().and_then(Runtime::frame) {
            for l in &f.limbs {
                out.push(l.contact);
            }
        }
        out
    }

    #[func]
    fn get_slot_angles(&self) -> PackedFloat64Array {
        match self.rt.as_ref().and_then(Runtime::frame) {
            Some(f) => floats(&f.angles),
            None => PackedFloat64Array::new(),
        }
    }

    #[func]
    fn get_joint_offsets(&self) -> PackedFloat64Array {
        self.rt
            .as_ref()
            .map_or(PackedFloat64Array::new(), |rt| floats(rt.joint_offsets()))
    }

    #[func]
    fn get_frame(&self) -> VarDictionary {
        let Some(rt) = &self.rt else {
            return VarDictionary::new();
        };
        let Some(f) = rt.frame() else {
            return VarDictionary::new();
        };
        let mut doc = f.to_json(rt.library());
        if let Some(p) = rt.planted() {
            doc["planted"] = p.to_json(rt.joint_offsets());
        }
        let mut d: VarDictionary = json_to_variant(&doc).to();
        crate::convert::dset(&mut d, "angles", floats(&f.angles));
        d
    }

    // ---- posing

    #[func]
    fn get_bone_rotations(&self) -> Array<Quaternion> {
        let mut out = Array::new();
        if let Some(rt) = &self.rt {
            for q in rt.bone_rotations_godot() {
                out.push(quat(q));
            }
        }
        out
    }

    #[func]
    fn get_root_transform(&self) -> Transform3D {
        match &self.rt {
            Some(rt) => {
                let r = rt.bone_rotations_godot()[0];
                Transform3D::new(
                    Basis::from_quaternion(quat(r)),
                    vec3(rt.root_position_godot()),
                )
            }
            None => Transform3D::IDENTITY,
        }
    }

    /// The planted trunk and plants of the current frame (docs: API.md "Planting"):
    /// {heave (m), pitch, roll, tuck, heading (degrees; model frame, x towards y),
    /// curvature (1/m), plants [FL FR HL HR] (Godot frame)}; empty
    /// before a start.
    #[func]
    fn get_planted(&self) -> VarDictionary {
        let mut d = VarDictionary::new();
        let Some(p) = self.rt.as_ref().and_then(Runtime::planted) else {
            return d;
        };
        d.set("heave", p.heave);
        d.set("pitch", p.pitch);
        d.set("roll", p.roll);
        d.set("tuck", p.tuck);
        d.set("heading", p.heading);
        d.set("curvature", p.curvature);
        let mut plants = Array::<Vector3>::new();
        for pl in p.plants {
            plants.push(vec3(to_godot(pl)));
        }
        d.set("plants", &plants);
        d
    }

    #[func]
    fn get_bone_transforms(&self) -> Array<Transform3D> {
        let mut out = Array::new();
        let Some(rt) = &self.rt else { return out };
        for (b, q) in rt.bone_rotations_godot().into_iter().enumerate() {
            if rt.rig().parent[b].is_none() {
                out.push(self.get_root_transform());
            } else {
                out.push(Transform3D::new(
                    Basis::from_quaternion(quat(q)),
                    vec3(rt.anchor_godot(b)),
                ));
            }
        }
        out
    }

    #[func]
    fn apply_to_skeleton(&mut self, skeleton: Option<Gd<Skeleton3D>>) -> bool {
        let Some(mut sk) = skeleton else {
            return self.result(Err("skeleton is null".into()));
        };
        let Some(rt) = &self.rt else {
            return self.result(Err(NO_LIBRARY.into()));
        };
        let rotations = rt.bone_rotations_godot();
        let root = vec3(rt.root_position_godot());
        let mut matched = 0;
        for (b, bone) in rt.library().skeleton.bones.iter().enumerate() {
            let i = sk.find_bone(bone.name.as_str());
            if i < 0 {
                continue;
            }
            matched += 1;
            sk.set_bone_pose_rotation(i, quat(rotations[b]));
            if rt.rig().parent[b].is_none() {
                sk.set_bone_pose_position(i, root);
            }
        }
        if matched == 0 {
            return self.result(Err(
                "no Skeleton3D bone is named like a library bone (e.g. trunk_thoracic)".into(),
            ));
        }
        self.result(Ok(()))
    }

    #[func]
    fn apply_to_nodes(&mut self, nodes: VarArray) -> bool {
        let transforms = self.get_bone_transforms();
        if transforms.is_empty() {
            return self.result(Err(NO_LIBRARY.into()));
        }
        if nodes.len() > transforms.len() {
            return self.result(Err(format!(
                "{} nodes for {} bones",
                nodes.len(),
                transforms.len()
            )));
        }
        for (i, v) in nodes.iter_shared().enumerate() {
            if v.is_nil() {
                continue;
            }
            match v.try_to::<Gd<Node3D>>() {
                Ok(mut n) => n.set_transform(transforms.at(i)),
                Err(_) => return self.result(Err(format!("nodes[{i}] is not a Node3D"))),
            }
        }
        self.result(Ok(()))
    }

    // ---- change log

    #[func]
    fn get_changes(&self) -> Array<VarDictionary> {
        self.changes_from(0)
    }

    #[func]
    fn get_change_count(&self) -> i64 {
        self.rt
            .as_ref()
            .and_then(Runtime::kgts)
            .map_or(0, |k| k.changes().len() as i64)
    }

    #[func]
    fn get_changes_since(&self, index: i64) -> Array<VarDictionary> {
        self.changes_from(index.max(0) as usize)
    }

    /// The limbs, in the order every per-limb array uses.
    #[func]
    fn get_limb_names() -> PackedStringArray {
        strings(LIMBS)
    }
}
