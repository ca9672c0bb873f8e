//! One horse's KGTS as the game drives it (the logic behind the Godot class `KgtsRuntime`,
//! godot_project/native/API.md): settings by name, start, inputs at the current time or timed,
//! plans, advancing time, and the current frame with its pose. Errors are one-line strings.

use std::sync::Arc;

use serde_json::Value;

use crate::curves::{new_cache, SharedCache};
use crate::kgts::{Event, Frame, Input, Kgts};
use crate::library::{AutoCheck, Library, Mode, Settings, StrideRule};
use crate::plan::Plan;
use crate::planting::{Planted, Planter};
use crate::pose::{mat_to_quat, quat_to_godot, to_godot, Quat, Rig, Vec3};
use crate::terrain::Ground;

pub struct Runtime {
    lib: Arc<Library>,
    settings: Settings,
    exact: bool,
    cache: SharedCache,
    rig: Rig,
    kgts: Option<Kgts>,
    plan: Option<Plan>,
    frame: Option<Frame>,
    q: Vec<f64>,
    planter: Planter,
    planted: Option<Planted>,
}

fn one_of<T>(
    value: &str,
    parse: fn(&str) -> Option<T>,
    names: &[&str],
    what: &str,
) -> Result<T, String> {
    parse(value).ok_or_else(|| format!("unknown {what} \"{value}\" (one of {})", names.join(", ")))
}

impl Runtime {
    /// A runtime on `lib` with the library's settings; not started.
    pub fn new(lib: Arc<Library>) -> Runtime {
        let rig = Rig::new(&lib.skeleton);
        Runtime {
            settings: lib.settings.clone(),
            exact: false,
            cache: new_cache(),
            q: vec![0.0; rig.n_dof],
            planter: Planter::new(&lib.skeleton),
            planted: None,
            rig,
            kgts: None,
            plan: None,
            frame: None,
            lib,
        }
    }

    pub fn library(&self) -> &Arc<Library> {
        &self.lib
    }

    pub fn rig(&self) -> &Rig {
        &self.rig
    }

    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    pub fn gait_index(&self, name: &str) -> Result<usize, String> {
        self.lib.gait_index(name).ok_or_else(|| {
            let names: Vec<&str> = self.lib.gaits.iter().map(|g| g.name.as_str()).collect();
            format!(
                "unknown gait \"{name}\" (the library has {})",
                names.join(", ")
            )
        })
    }

    pub fn set_mode(&mut self, mode: &str) -> Result<(), String> {
        self.settings.mode = one_of(mode, Mode::parse, &Mode::NAMES, "mode")?;
        self.sync_mode();
        Ok(())
    }

    pub fn set_auto_check(&mut self, check: &str) -> Result<(), String> {
        self.settings.auto_check = one_of(
            check,
            AutoCheck::parse,
            &AutoCheck::NAMES,
            "automatic check",
        )?;
        self.sync_mode();
        Ok(())
    }

    fn sync_mode(&mut self) {
        let (m, c) = (self.settings.mode, self.settings.auto_check);
        if let Some(k) = &mut self.kgts {
            k.set_mode(m, c);
        }
    }

    /// Used by `start()` and later runs (a running one keeps its rule).
    pub fn set_stride_frequency_rule(&mut self, rule: &str) -> Result<(), String> {
        self.settings.stride_frequency = one_of(
            rule,
            StrideRule::parse,
            &StrideRule::NAMES,
            "stride-frequency rule",
        )?;
        Ok(())
    }

    pub fn set_exact(&mut self, exact: bool) {
        self.exact = exact;
        if let Some(k) = &mut self.kgts {
            k.set_exact(exact);
        }
        self.refresh();
    }

    pub fn exact(&self) -> bool {
        self.exact
    }

    /// A new run at t = 0 (runtime doc §7's initial state).
    pub fn start(&mut self, froude: f64, gait: Option<&str>) -> Result<(), String> {
        let g = gait.map(|g| self.gait_index(g)).transpose()?;
        let k = Kgts::new(
            self.lib.clone(),
            self.settings.clone(),
            froude,
            g,
            self.cache.clone(),
        )?;
        self.begin(k);
        Ok(())
    }

    /// Makes `k` the current run, with this runtime's curve evaluation.
    fn begin(&mut self, mut k: Kgts) {
        k.set_exact(self.exact);
        self.kgts = Some(k);
        self.planter.forget();
        self.refresh();
    }

    pub fn is_started(&self) -> bool {
        self.kgts.is_some()
    }

    pub fn kgts(&self) -> Option<&Kgts> {
        self.kgts.as_ref()
    }

    fn running(&mut self) -> Result<&mut Kgts, String> {
        self.kgts
            .as_mut()
            .ok_or_else(|| "not started: call start() or start_plan() first".to_string())
    }

    pub fn advance(&mut self, dt: f64) -> Result<(), String> {
        if !dt.is_finite() || dt < 0.0 {
            return Err(format!("dt must be finite and >= 0, got {dt}"));
        }
        let k = self.running()?;
        let t = k.time() + dt;
        k.advance_to(t)?;
        self.refresh();
        Ok(())
    }

    pub fn advance_to(&mut self, t: f64) -> Result<(), String> {
        self.running()?.advance_to(t)?;
        self.refresh();
        Ok(())
    }

    fn refresh(&mut self) {
        self.frame = self.kgts.as_ref().map(Kgts::frame);
        self.planted = None;
        if let (Some(f), Some(k)) = (&self.frame, &self.kgts) {
            for (s, &(dof, sign)) in self.rig.slot_dof.iter().enumerate() {
                self.q[dof] = sign * f.angles[s].to_radians();
            }
            self.planted = Some(
                self.planter
                    .pose(k, f, &self.settings.planting, &mut self.q),
            );
        }
    }

    /// What the hooves stand on from now on (flat by default): the current frame is posed
    /// on it at once.
    pub fn set_ground(&mut self, ground: Ground) {
        self.planter.set_ground(ground);
        self.refresh();
    }

    /// The planted trunk and plants of the current frame (None before a start).
    pub fn planted(&self) -> Option<&Planted> {
        self.planted.as_ref()
    }

    /// An input at the current time.
    pub fn input(&mut self, input: Input) -> Result<(), String> {
        self.running()?.input(input)?;
        self.refresh();
        Ok(())
    }

    pub fn set_froude(&mut self, froude: f64) -> Result<(), String> {
        self.input(Input::Froude(froude))
    }

    pub fn select_gait(&mut self, gait: &str) -> Result<(), String> {
        let g = self.gait_index(gait)?;
        self.input(Input::Select(g))
    }

    pub fn set_gait_slider(&mut self, gait: &str, froude: f64) -> Result<(), String> {
        let g = self.gait_index(gait)?;
        self.input(Input::Slider(g, froude))
    }

    pub fn press_transition(&mut self) -> Result<(), String> {
        self.input(Input::Press)
    }

    /// The heading control: -1 full right .. 1 full left (kgts/path.py), from now on.
    pub fn set_steer(&mut self, steer: f64) -> Result<(), String> {
        self.input(Input::Steer(steer))
    }

    /// A timed input: `kind` froude | select | slider | press | steer (`froude` carries the
    /// steer command).
    pub fn push_event(
        &mut self,
        time: f64,
        kind: &str,
        froude: f64,
        gait: &str,
    ) -> Result<(), String> {
        let input = match kind {
            "froude" => Input::Froude(froude),
            "press" => Input::Press,
            "select" => Input::Select(self.gait_index(gait)?),
            "slider" => Input::Slider(self.gait_index(gait)?, froude),
            "steer" => Input::Steer(froude),
            other => {
                return Err(format!(
                    "unknown event type \"{other}\" (froude, select, slider, press, steer)"
                ))
            }
        };
        self.running()?.push(Event { time, input })?;
        self.refresh();
        Ok(())
    }

    pub fn load_plan(&mut self, path: &std::path::Path) -> Result<(), String> {
        self.plan = Some(Plan::load(path, &self.lib).map_err(|e| e.to_string())?);
        Ok(())
    }

    pub fn set_plan(&mut self, steps: &Value) -> Result<(), String> {
        self.plan =
            Some(Plan::from_value(steps, "<plan>", &self.lib, None).map_err(|e| e.to_string())?);
        Ok(())
    }

    pub fn plan(&self) -> Option<&Plan> {
        self.plan.as_ref()
    }

    pub fn start_plan(&mut self) -> Result<(), String> {
        let plan = self
            .plan
            .clone()
            .ok_or("no plan: call load_plan() or set_plan() first")?;
        let k = Kgts::with_plan(
            self.lib.clone(),
            self.settings.clone(),
            plan,
            self.cache.clone(),
        )?;
        self.begin(k);
        Ok(())
    }

    /// The frame at the current time.
    pub fn frame(&self) -> Option<&Frame> {
        self.frame.as_ref()
    }

    /// Joint offsets (radians, `dof_order`) of the current frame.
    pub fn joint_offsets(&self) -> &[f64] {
        &self.q
    }

    /// Every bone's local rotation in Godot's frame (the rest pose before a start); the
    /// root's is the planted trunk's rotation.
    pub fn bone_rotations_godot(&self) -> Vec<Quat> {
        (0..self.rig.bones())
            .map(|b| match (b, &self.planted) {
                (0, Some(p)) => quat_to_godot(mat_to_quat(&p.root_rot)),
                _ => quat_to_godot(self.rig.local_quat(b, &self.q)),
            })
            .collect()
    }

    /// Bone `b`'s joint anchor in its parent's frame (Godot frame).
    pub fn anchor_godot(&self, b: usize) -> Vec3 {
        to_godot(self.rig.anchor[b])
    }

    /// The root bone's world position (Godot frame): the planted trunk's (before a start the
    /// rest root).
    pub fn root_position_godot(&self) -> Vec3 {
        match &self.planted {
            Some(p) => to_godot(p.root_pos),
            None => to_godot(self.rig.rest_root),
        }
    }
}
