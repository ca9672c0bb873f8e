//! The JSON gait library (format `muybridge-gait-library`, version 1): reading, validation and
//! the tables of docs/kgts-runtime.md §2.
//!
//! Validation follows `optimizer/muybridge/export/schema/gait-library.schema.json` structurally
//! (required and allowed fields, types, enums, bounds, lengths), then the semantic checks of
//! `export/library.py` (gait order, parents, DOF indices, slot order, ascending tables, curve
//! names, expression text = AST, GAIT curves without `Fr`), then checks that the curves are
//! finite over each gait's slider range. Errors name the path inside the document.

use std::path::Path;
use std::sync::Arc;

use serde_json::Value;

use crate::doc::{DocError, DocResult, Node};
use crate::expr::{to_series, Expr, Series};
use crate::json::{load_json_file, parse_json};
use crate::LoadError;

pub const FORMAT: &str = "muybridge-gait-library";
pub const FORMAT_VERSION: i64 = 2;
/// A gait's trunk channels (kgts/planting.py): heave (m), pitch, roll, tuck (degrees).
pub const TRUNK_CHANNELS: [&str; 4] = ["heave", "pitch", "roll", "tuck"];
pub const LIMBS: [&str; 4] = ["FL", "FR", "HL", "HR"];
pub const GAIT_NAMES: [&str; 4] = ["walk", "trot", "canter", "gallop"];
const HINT: &str = "regenerate it with `muybridge export godot`";

/// The 21 curve slots (ASYM order, `fitness.kinematic.SLOTS`).
pub const SLOTS: [&str; 21] = [
    "scapula_left",
    "humerus_left",
    "radius_left",
    "metacarpus_left",
    "fore_pastern_left",
    "scapula_right",
    "humerus_right",
    "radius_right",
    "metacarpus_right",
    "fore_pastern_right",
    "femur_left",
    "tibia_left",
    "metatarsus_left",
    "hind_pastern_left",
    "femur_right",
    "tibia_right",
    "metatarsus_right",
    "hind_pastern_right",
    "proximal_neck",
    "distal_neck",
    "head",
];
/// The 12 curves of a SYM block, in App. C.1.1 order.
pub const SYM_CURVES: [&str; 12] = [
    "scapula",
    "humerus",
    "radius",
    "metacarpus",
    "fore_pastern",
    "femur",
    "tibia",
    "metatarsus",
    "hind_pastern",
    "proximal_neck",
    "distal_neck",
    "head",
];
/// The SYM curve each slot takes in a SYM block.
pub const SLOT_SYM: [usize; 21] = [
    0, 1, 2, 3, 4, 0, 1, 2, 3, 4, 5, 6, 7, 8, 5, 6, 7, 8, 9, 10, 11,
];
/// Schedule whose phase drives each slot: 0..3 = FL FR HL HR; the neck (4) follows FL.
pub const SLOT_LIMB: [usize; 21] = [
    0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4,
];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Automatic,
    Manual,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AutoCheck {
    CycleStart,
    Button,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StrideRule {
    NoSlip,
    Eq44,
}

impl Mode {
    pub const NAMES: [&'static str; 2] = ["automatic", "manual"];
    pub fn parse(s: &str) -> Option<Mode> {
        match s {
            "automatic" => Some(Mode::Automatic),
            "manual" => Some(Mode::Manual),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Mode::Automatic => "automatic",
            Mode::Manual => "manual",
        }
    }
}

impl AutoCheck {
    pub const NAMES: [&'static str; 2] = ["cycle_start", "button"];
    pub fn parse(s: &str) -> Option<AutoCheck> {
        match s {
            "cycle_start" => Some(AutoCheck::CycleStart),
            "button" => Some(AutoCheck::Button),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            AutoCheck::CycleStart => "cycle_start",
            AutoCheck::Button => "button",
        }
    }
}

impl StrideRule {
    pub const NAMES: [&'static str; 2] = ["no_slip", "eq_4_4"];
    pub fn parse(s: &str) -> Option<StrideRule> {
        match s {
            "no_slip" => Some(StrideRule::NoSlip),
            "eq_4_4" => Some(StrideRule::Eq44),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            StrideRule::NoSlip => "no_slip",
            StrideRule::Eq44 => "eq_4_4",
        }
    }
}

/// The runtime settings (the library's `kgts` block).
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    pub mode: Mode,
    pub auto_check: AutoCheck,
    pub stride_frequency: StrideRule,
    pub stages_per_cycle: f64,
    pub transition_samples: usize,
    pub froude_min: f64,
    pub froude_max: f64,
    pub planting: PlantSettings,
    pub steering: SteerSettings,
}

/// How the runtime steers (kgts/path.py `SteerSettings`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteerSettings {
    /// smallest turning radius (m)
    pub min_radius: f64,
    /// the largest centripetal acceleration (m/s^2)
    pub lateral_accel: f64,
    /// seconds from straight to full lock
    pub ramp: f64,
    /// seconds between curvature breakpoints
    pub step: f64,
    /// metres ahead of the root at which curvature is committed
    pub lookahead: f64,
}

impl Default for SteerSettings {
    /// The reference's defaults (a library written before steering has none).
    fn default() -> Self {
        SteerSettings {
            min_radius: 3.0,
            lateral_accel: 2.5,
            ramp: 0.5,
            step: 0.1,
            lookahead: 2.5,
        }
    }
}

impl SteerSettings {
    fn from_json(node: &Node) -> DocResult<SteerSettings> {
        node.object(
            &["min_radius", "lateral_accel", "ramp", "step", "lookahead"],
            &[],
        )?;
        let step_node = node.at("step")?;
        let step = step_node.number_above(0.0)?;
        if step > 1.0 {
            return Err(step_node.error(format!("{step} must be at most 1 s")));
        }
        let look_node = node.at("lookahead")?;
        let lookahead = look_node.number_above(0.0)?;
        if lookahead > 20.0 {
            return Err(look_node.error(format!("{lookahead} must be at most 20 m")));
        }
        Ok(SteerSettings {
            min_radius: node.at("min_radius")?.number_above(0.0)?,
            lateral_accel: node.at("lateral_accel")?.number_above(0.0)?,
            ramp: node.at("ramp")?.number_above(0.0)?,
            step,
            lookahead,
        })
    }

    fn to_json(self) -> Value {
        serde_json::json!({
            "min_radius": self.min_radius, "lateral_accel": self.lateral_accel,
            "ramp": self.ramp, "step": self.step, "lookahead": self.lookahead,
        })
    }
}

/// How the runtime plants (kgts/planting.py `PlantSettings`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantSettings {
    pub enabled: bool,
    pub release: f64,
    pub descent: f64,
    pub iterations: usize,
    pub damping: f64,
    pub angle_scale: f64,
    /// the share of a straightened limb's length a planted limb may use (the reach guard)
    pub reach: f64,
    /// the lowest sole point's floor in swing (m), and the stages it rises and falls over
    pub clearance: f64,
    pub lift: f64,
    /// the peak (m) of a half-sine floor over the whole swing (optional: a library written
    /// before it reads as 0, the flat floor alone)
    pub arc: f64,
}

impl PlantSettings {
    fn from_json(node: &Node) -> DocResult<PlantSettings> {
        node.object(
            &[
                "enabled",
                "release",
                "descent",
                "iterations",
                "damping",
                "angle_scale",
                "reach",
                "clearance",
                "lift",
            ],
            &["arc"],
        )?;
        let release = node.at("release")?.number_above(0.0)?;
        let descent = node.at("descent")?.number_above(0.0)?;
        let lift = node.at("lift")?.number_above(0.0)?;
        for (key, v) in [("release", release), ("descent", descent), ("lift", lift)] {
            if v > 100.0 {
                return Err(node.at(key)?.error(format!("{v} must be at most 100")));
            }
        }
        let it = node.at("iterations")?;
        let iterations = it.integer(0)?;
        if iterations > 32 {
            return Err(it.error(format!("{iterations} must be at most 32")));
        }
        let reach_node = node.at("reach")?;
        let reach = reach_node.number_above(0.0)?;
        if reach > 1.0 {
            return Err(reach_node.error(format!("{reach} must be at most 1")));
        }
        let clearance_node = node.at("clearance")?;
        let clearance = clearance_node.number()?;
        if !(0.0..=0.5).contains(&clearance) {
            return Err(clearance_node.error(format!("{clearance} must be in [0, 0.5] m")));
        }
        let arc = match node.get("arc") {
            None => 0.0,
            Some(n) => {
                let v = n.number()?;
                if !(0.0..=0.5).contains(&v) {
                    return Err(n.error(format!("{v} must be in [0, 0.5] m")));
                }
                v
            }
        };
        Ok(PlantSettings {
            reach,
            clearance,
            lift,
            arc,
            enabled: node.at("enabled")?.boolean()?,
            release,
            descent,
            iterations: iterations as usize,
            damping: node.at("damping")?.number_above(0.0)?,
            angle_scale: node.at("angle_scale")?.number_above(0.0)?,
        })
    }

    fn to_json(self) -> Value {
        serde_json::json!({
            "enabled": self.enabled, "release": self.release, "descent": self.descent,
            "iterations": self.iterations, "damping": self.damping,
            "angle_scale": self.angle_scale, "reach": self.reach,
            "clearance": self.clearance, "lift": self.lift, "arc": self.arc,
        })
    }
}

impl Settings {
    /// Reads a `kgts` settings object (the schema's `settings`).
    pub fn from_json(node: &Node) -> DocResult<Settings> {
        node.object(
            &[
                "mode",
                "auto_check",
                "stride_frequency",
                "stages_per_cycle",
                "transition_samples",
                "froude_min",
                "froude_max",
                "planting",
            ],
            &["steering"],
        )?;
        let s = Settings {
            mode: Mode::parse(node.at("mode")?.one_of(&Mode::NAMES)?).expect("checked"),
            auto_check: AutoCheck::parse(node.at("auto_check")?.one_of(&AutoCheck::NAMES)?)
                .expect("checked"),
            stride_frequency: StrideRule::parse(
                node.at("stride_frequency")?.one_of(&StrideRule::NAMES)?,
            )
            .expect("checked"),
            stages_per_cycle: node.at("stages_per_cycle")?.number_above(0.0)?,
            transition_samples: node.at("transition_samples")?.integer(3)? as usize,
            froude_min: node.at("froude_min")?.number_above(0.0)?,
            froude_max: node.at("froude_max")?.number_above(0.0)?,
            planting: PlantSettings::from_json(&node.at("planting")?)?,
            // optional: a library written before steering reads as the defaults
            steering: match node.get("steering") {
                Some(n) => SteerSettings::from_json(&n)?,
                None => SteerSettings::default(),
            },
        };
        if s.froude_min >= s.froude_max {
            return Err(node.error(format!(
                "froude_min {} must be below froude_max {}",
                s.froude_min, s.froude_max
            )));
        }
        Ok(s)
    }

    pub fn to_json(&self) -> Value {
        serde_json::json!({
            "mode": self.mode.name(), "auto_check": self.auto_check.name(),
            "stride_frequency": self.stride_frequency.name(),
            "stages_per_cycle": self.stages_per_cycle,
            "transition_samples": self.transition_samples,
            "froude_min": self.froude_min, "froude_max": self.froude_max,
            "planting": self.planting.to_json(), "steering": self.steering.to_json(),
        })
    }
}

/// y = coefficient * Fr ^ exponent (Table 4.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Law {
    pub coefficient: f64,
    pub exponent: f64,
}

impl Law {
    pub fn at(&self, froude: f64) -> f64 {
        self.coefficient * froude.powf(self.exponent)
    }
}

/// A gait's curves per slot (a SYM block's left and right slots share one curve).
#[derive(Debug, Clone)]
pub struct Block {
    pub symmetry_sym: bool,
    /// the block's distinct curves (12 SYM or 21 ASYM), in file order
    pub curves: Vec<Expr>,
    /// index into `curves` per slot
    pub slot_curve: [usize; 21],
    pub names: Vec<String>,
    pub texts: Vec<String>,
}

impl Block {
    pub fn slot(&self, slot: usize) -> &Expr {
        &self.curves[self.slot_curve[slot]]
    }
}

/// Measured kinematics of one gait over Froude numbers (export-time CMA measurement).
#[derive(Debug, Clone)]
pub struct Kinematics {
    pub froude: Vec<f64>,
    pub stride_length: Vec<f64>,
    pub stride_length_source: Vec<String>,
    pub stride_frequency: Vec<f64>,
    pub stride_frequency_eq_4_4: Vec<f64>,
    pub duty_factor: [Vec<f64>; 4],
    pub extent: [Vec<f64>; 4],
}

/// Piecewise-linear y(x) through ascending xs, clamped to the end values (runtime doc §2).
pub fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if x <= xs[0] {
        return ys[0];
    }
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    for i in 0..n - 1 {
        if xs[i] <= x && x < xs[i + 1] {
            let w = (x - xs[i]) / (xs[i + 1] - xs[i]);
            return ys[i] + w * (ys[i + 1] - ys[i]);
        }
    }
    ys[n - 1] // unreachable for ascending xs and a finite x
}

#[derive(Debug, Clone)]
pub struct Gait {
    pub name: String,
    pub symmetry: String,
    pub froude_lower: f64,
    pub froude_upper: f64,
    pub slider: [f64; 2],
    /// Table B.3, percent of a cycle, FL FR HL HR
    pub offsets: [f64; 4],
    pub duty_fore: Law,
    pub duty_hind: Law,
    pub relative_stride_length: Law,
    pub motion: Block,
    pub motion_source: String,
    pub adjuster: Block,
    pub adjuster_source: Option<String>,
    pub kinematics: Kinematics,
    /// heave, pitch, roll, tuck (`TRUNK_CHANNELS`) of the fore-left cycle phase
    pub trunk: [Expr; 4],
    /// the trunk curves as sums of sinusoids where they are one and agree with the ASTs
    /// (`trunk_values` runs every frame: the compiled form is the fast one)
    trunk_series: [Option<Series>; 4],
    pub trunk_source: String,
}

impl Gait {
    pub fn contains(&self, froude: f64) -> bool {
        self.froude_lower < froude && froude <= self.froude_upper
    }

    /// Duty factor of limb `limb` (0..3; FL FR fore, HL HR hind).
    pub fn duty(&self, limb: usize, froude: f64) -> f64 {
        if limb < 2 {
            self.duty_fore.at(froude)
        } else {
            self.duty_hind.at(froude)
        }
    }

    pub fn stride_length_at(&self, froude: f64) -> f64 {
        interpolate(
            &self.kinematics.froude,
            &self.kinematics.stride_length,
            froude,
        )
    }

    /// Adjusted value of a slot (runtime doc §1), reference evaluation: gait + adjuster.
    pub fn adjusted(&self, slot: usize, t: f64, froude: f64) -> f64 {
        self.motion.slot(slot).eval(t, froude) + self.adjuster.slot(slot).eval(t, froude)
    }

    /// The trunk channels at cycle phase t.
    pub fn trunk_values(&self, t: f64) -> [f64; 4] {
        std::array::from_fn(|i| match &self.trunk_series[i] {
            Some(s) => s.eval(t),
            None => self.trunk[i].eval(t, 0.0),
        })
    }
}

#[derive(Debug, Clone)]
pub enum Geometry {
    Box {
        center: [f64; 3],
        size: [f64; 3],
    },
    Capsule {
        start: [f64; 3],
        end: [f64; 3],
        radius: f64,
    },
}

#[derive(Debug, Clone)]
pub struct Dof {
    pub name: String,
    pub index: usize,
    pub kind: String,
    pub lower_deg: f64,
    pub upper_deg: f64,
    pub locked: bool,
}

#[derive(Debug, Clone)]
pub struct Joint {
    pub name: String,
    pub articulation: String,
    /// in the parent bone's frame
    pub anchor: [f64; 3],
    pub lateral_sign: f64,
    pub dofs: Vec<Dof>,
}

#[derive(Debug, Clone)]
pub struct Bone {
    pub name: String,
    pub parent: Option<usize>,
    pub part: String,
    pub limb: Option<String>,
    pub role: String,
    pub file_name: String,
    pub mass: f64,
    pub length: f64,
    pub axis: [f64; 3],
    pub rest_angle_deg: f64,
    pub rest_origin: [f64; 3],
    pub geometry: Geometry,
    pub joint: Option<Joint>,
}

#[derive(Debug, Clone)]
pub struct CurveSlot {
    pub slot: String,
    pub limb: String,
    pub role: String,
    pub bone: usize,
    pub joint: String,
    pub dof: String,
    pub dof_index: usize,
    pub published_joint: String,
    pub sign: f64,
}

#[derive(Debug, Clone)]
pub struct Skeleton {
    pub name: String,
    pub frame: String,
    pub rest_root_position: [f64; 3],
    pub dof_order: Vec<String>,
    pub bones: Vec<Bone>,
    pub curve_slots: Vec<CurveSlot>,
}

impl Skeleton {
    pub fn bone_index(&self, name: &str) -> Option<usize> {
        self.bones.iter().position(|b| b.name == name)
    }

    /// The slot driving each bone, if any.
    pub fn bone_slot(&self, bone: usize) -> Option<usize> {
        self.curve_slots.iter().position(|s| s.bone == bone)
    }
}

/// A validated gait library: everything the KGTS runtime needs.
#[derive(Debug, Clone)]
pub struct Library {
    pub origin: String,
    pub gravity: f64,
    pub hip_height: f64,
    pub skeleton: Skeleton,
    /// in `gait_order`
    pub gaits: Vec<Gait>,
    pub settings: Settings,
    pub provenance: Value,
}

impl Library {
    /// Reads and validates a library file.
    pub fn load(path: &Path) -> Result<Library, LoadError> {
        let doc = load_json_file(path)?;
        Library::from_value(&doc, &path.display().to_string())
    }

    /// Parses and validates library text; `origin` names it in errors.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Library, LoadError> {
        let doc = parse_json(text, origin)?;
        Library::from_value(&doc, origin)
    }

    pub fn from_value(doc: &Value, origin: &str) -> Result<Library, LoadError> {
        read_library(doc, origin).map_err(|e| LoadError::new(origin, e.to_string()).with_hint(HINT))
    }

    pub fn shared(self) -> Arc<Library> {
        Arc::new(self)
    }

    pub fn gait_index(&self, name: &str) -> Option<usize> {
        self.gaits.iter().position(|g| g.name == name)
    }

    pub fn gait(&self, index: usize) -> &Gait {
        &self.gaits[index]
    }

    /// Table 4.1 as read (`KgtsData.gait_for_froude`): the first gait with lower < Fr <= upper;
    /// otherwise the first gait when Fr is at most the first gait's upper end, else the last.
    pub fn gait_for_froude(&self, froude: f64) -> usize {
        if let Some(i) = self.gaits.iter().position(|g| g.contains(froude)) {
            return i;
        }
        if froude <= self.gaits[0].froude_upper {
            0
        } else {
            self.gaits.len() - 1
        }
    }

    /// Eq 4.2: v = sqrt((Fr * g) * h).
    pub fn velocity(&self, froude: f64) -> f64 {
        (froude * self.gravity * self.hip_height).sqrt()
    }

    pub fn stride_frequency(&self, rule: StrideRule, gait: usize, froude: f64) -> f64 {
        let g = &self.gaits[gait];
        let v = self.velocity(froude);
        match rule {
            StrideRule::Eq44 => v / (g.relative_stride_length.at(froude) * self.hip_height),
            StrideRule::NoSlip => v / g.stride_length_at(froude),
        }
    }

    /// A slider value in range: a gait's slider (`Some(gait)`, manual mode) or the automatic
    /// slider [froude_min, froude_max] of `settings`. `froude` must be finite.
    pub fn clamp_slider(&self, settings: &Settings, gait: Option<usize>, froude: f64) -> f64 {
        let (lo, hi) = match gait {
            None => (settings.froude_min, settings.froude_max),
            Some(g) => (self.gaits[g].slider[0], self.gaits[g].slider[1]),
        };
        froude.max(lo).min(hi)
    }

    pub fn adjacent(&self, a: usize, b: usize) -> bool {
        a.abs_diff(b) == 1
    }
}

// ------------------------------------------------------------------------------- reading

fn read_library(doc: &Value, _origin: &str) -> DocResult<Library> {
    let root = Node::root(doc);
    // the version first, with its own message (as the Python reader)
    if let Some(map) = doc.as_object() {
        if map.get("format").and_then(Value::as_str) == Some(FORMAT) {
            match map.get("format_version") {
                Some(v) if v.as_i64() == Some(FORMAT_VERSION) => {}
                Some(v) => {
                    let old = if v.as_i64() == Some(1) {
                        "; version 1 has no trunk curves or planting settings"
                    } else {
                        ""
                    };
                    return Err(DocError::new(
                        "$.format_version",
                        format!(
                            "{v} is not {FORMAT_VERSION} (this reader understands version \
                             {FORMAT_VERSION}{old})"
                        ),
                    ));
                }
                None => {}
            }
        }
    }
    root.object(
        &[
            "format",
            "format_version",
            "provenance",
            "units",
            "gravity",
            "hip_height",
            "skeleton",
            "gait_order",
            "gaits",
            "kgts",
        ],
        &[],
    )?;
    root.at("format")?.one_of(&[FORMAT])?;
    let version = root.at("format_version")?;
    if version.value.as_i64() != Some(FORMAT_VERSION) {
        return Err(version.error(format!("must be {FORMAT_VERSION}")));
    }
    let provenance = root.at("provenance")?;
    read_provenance(&provenance)?;
    let units = root.at("units")?;
    units.open_object(&[])?;
    for (k, _) in units.value.as_object().expect("checked") {
        units.get(k).expect("present").string()?;
    }
    let gravity = root.at("gravity")?.number_above(0.0)?;
    let hip_height = root.at("hip_height")?.number_above(0.0)?;
    let skeleton = read_skeleton(&root.at("skeleton")?)?;

    let order_node = root.at("gait_order")?;
    let mut order = Vec::new();
    for item in order_node.items(1, None)? {
        let name = item.one_of(&GAIT_NAMES)?;
        if order.contains(&name) {
            return Err(order_node.error(format!("\"{name}\" is listed twice")));
        }
        order.push(name);
    }
    let gaits_node = root.at("gaits")?;
    let map = gaits_node.open_object(&[])?;
    if map.is_empty() {
        return Err(gaits_node.error("needs at least one gait"));
    }
    for key in map.keys() {
        if !GAIT_NAMES.contains(&key.as_str()) {
            return Err(gaits_node.error(format!(
                "\"{key}\" is not a gait (walk, trot, canter, gallop)"
            )));
        }
    }
    let settings = Settings::from_json(&root.at("kgts")?)?;
    // structure of every gait first (the schema), then the semantic checks
    let mut gaits = Vec::new();
    for key in map.keys() {
        gaits.push(read_gait(&gaits_node.at(key)?, key)?);
    }
    let listed: Vec<&str> = map.keys().map(String::as_str).collect();
    if listed != order {
        return Err(order_node.error(format!(
            "{order:?} does not list the gaits {listed:?} in their order"
        )));
    }
    let canonical: Vec<&str> = GAIT_NAMES
        .iter()
        .copied()
        .filter(|g| order.contains(g))
        .collect();
    if canonical != order {
        return Err(order_node.error(format!("{order:?} is not in walk-trot-canter-gallop order")));
    }
    for (g, gait) in gaits.iter().enumerate() {
        check_finite(gait, &format!("$.gaits.{}", order[g]))?;
    }
    Ok(Library {
        origin: String::new(),
        gravity,
        hip_height,
        skeleton,
        gaits,
        settings,
        provenance: provenance.value.clone(),
    })
}

fn read_provenance(node: &Node) -> DocResult<()> {
    node.open_object(&["generator", "thesis", "sources"])?;
    node.at("generator")?.string()?;
    node.at("thesis")?.string()?;
    for s in node.at("sources")?.items(0, None)? {
        s.open_object(&["gait", "role", "path", "sha256"])?;
        s.at("gait")?.string()?;
        s.at("role")?.one_of(&["motion", "adjuster", "trunk"])?;
        s.at("path")?.string()?;
        let sha = s.at("sha256")?;
        let text = sha.string()?;
        if text.len() != 64
            || !text
                .bytes()
                .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
        {
            return Err(sha.error("must be 64 lower-case hex digits"));
        }
    }
    Ok(())
}

fn law(node: &Node) -> DocResult<Law> {
    node.object(&["coefficient", "exponent"], &[])?;
    Ok(Law {
        coefficient: node.at("coefficient")?.number()?,
        exponent: node.at("exponent")?.number()?,
    })
}

fn limb_numbers(node: &Node) -> DocResult<[Vec<f64>; 4]> {
    node.object(&LIMBS, &[])?;
    Ok([
        node.at("FL")?.numbers(2)?,
        node.at("FR")?.numbers(2)?,
        node.at("HL")?.numbers(2)?,
        node.at("HR")?.numbers(2)?,
    ])
}

fn read_gait(node: &Node, name: &str) -> DocResult<Gait> {
    node.object(
        &[
            "symmetry",
            "froude",
            "slider",
            "phase_offsets_percent",
            "power_laws",
            "motion",
            "adjuster",
            "kinematics",
            "trunk",
        ],
        &[],
    )?;
    let symmetry = node
        .at("symmetry")?
        .one_of(&["symmetrical", "asymmetrical"])?;
    let fr = node.at("froude")?;
    fr.object(&["lower", "upper"], &[])?;
    let lower = fr.at("lower")?.number_at_least(0.0)?;
    let upper = fr.at("upper")?.number_above(0.0)?;
    let slider_node = node.at("slider")?;
    let slider_items = slider_node.items(2, Some(2))?;
    let slider = [
        slider_items[0].number_above(0.0)?,
        slider_items[1].number_above(0.0)?,
    ];
    let off = node.at("phase_offsets_percent")?;
    off.object(&LIMBS, &[])?;
    let mut offsets = [0.0; 4];
    for (i, limb) in LIMBS.iter().enumerate() {
        let n = off.at(limb)?;
        let x = n.number_at_least(0.0)?;
        if x >= 100.0 {
            return Err(n.error(format!("{x} must be below 100")));
        }
        offsets[i] = x;
    }
    let laws = node.at("power_laws")?;
    laws.object(
        &[
            "duty_factor_fore",
            "duty_factor_hind",
            "relative_stride_length",
        ],
        &[],
    )?;
    let motion_node = node.at("motion")?;
    motion_node.object(&["source", "block"], &[])?;
    let motion_source = motion_node.at("source")?.string()?.to_string();
    let motion = read_block(&motion_node.at("block")?, "GAIT")?;
    let adj_node = node.at("adjuster")?;
    adj_node.object(&["source", "block"], &[])?;
    let src = adj_node.at("source")?;
    let adjuster_source = if src.is_null() {
        None
    } else {
        Some(src.string()?.to_string())
    };
    let adjuster = read_block(&adj_node.at("block")?, "ADJUSTER")?;
    let kin = node.at("kinematics")?;
    let kinematics = read_kinematics(&kin)?;
    let (trunk, trunk_source) = read_trunk(&node.at("trunk")?)?;

    // semantic checks (export/library.py)
    if lower >= upper {
        return Err(fr.error("lower must be below upper"));
    }
    if slider[0] > slider[1] {
        return Err(slider_node.error("[low, high] with low <= high"));
    }
    let n = kinematics.froude.len();
    for (key, len) in [
        ("stride_length", kinematics.stride_length.len()),
        (
            "stride_length_source",
            kinematics.stride_length_source.len(),
        ),
        ("stride_frequency", kinematics.stride_frequency.len()),
        (
            "stride_frequency_eq_4_4",
            kinematics.stride_frequency_eq_4_4.len(),
        ),
    ] {
        if len != n {
            return Err(kin
                .at(key)?
                .error(format!("has {len} values for {n} Froude numbers")));
        }
    }
    for (key, table) in [
        ("duty_factor", &kinematics.duty_factor),
        ("extent", &kinematics.extent),
    ] {
        for (i, limb) in LIMBS.iter().enumerate() {
            if table[i].len() != n {
                return Err(kin.at(key)?.at(limb)?.error(format!(
                    "has {} values for {n} Froude numbers",
                    table[i].len()
                )));
            }
        }
    }
    let frs = &kinematics.froude;
    for i in 1..n {
        if frs[i] <= frs[i - 1] {
            // the element is the place, as the Python reader names it
            let at = kin.at("froude")?;
            return Err(DocError::new(
                format!("{}[{i}]", at.path),
                format!(
                    "{} is not above {}: the table must ascend",
                    frs[i],
                    frs[i - 1]
                ),
            ));
        }
    }
    Ok(Gait {
        name: name.to_string(),
        symmetry: symmetry.to_string(),
        froude_lower: lower,
        froude_upper: upper,
        slider,
        offsets,
        duty_fore: law(&laws.at("duty_factor_fore")?)?,
        duty_hind: law(&laws.at("duty_factor_hind")?)?,
        relative_stride_length: law(&laws.at("relative_stride_length")?)?,
        motion,
        motion_source,
        adjuster,
        adjuster_source,
        kinematics,
        trunk_series: std::array::from_fn(|i| compile_trunk(&trunk[i])),
        trunk,
        trunk_source,
    })
}

/// A trunk curve as a sum of sinusoids, kept only where it agrees with the AST within 1e-12
/// (`Series::agrees_with`, as `GaitCurves` keeps a slot's).
fn compile_trunk(e: &Expr) -> Option<Series> {
    to_series(e, 0.0).filter(|s| s.agrees_with(|t| e.eval(t, 0.0), 1e-12))
}

fn read_kinematics(kin: &Node) -> DocResult<Kinematics> {
    kin.object(
        &[
            "froude",
            "stride_length",
            "stride_length_source",
            "stride_frequency",
            "stride_frequency_eq_4_4",
            "duty_factor",
            "extent",
        ],
        &[],
    )?;
    let sl = kin.at("stride_length")?;
    let mut stride_length = Vec::new();
    for item in sl.items(2, None)? {
        stride_length.push(item.number_above(0.0)?);
    }
    let mut sources = Vec::new();
    for item in kin.at("stride_length_source")?.items(0, None)? {
        sources.push(
            item.one_of(&["kinematic", "eq_4_3", "clamped"])?
                .to_string(),
        );
    }
    Ok(Kinematics {
        froude: kin.at("froude")?.numbers(2)?,
        stride_length,
        stride_length_source: sources,
        stride_frequency: kin.at("stride_frequency")?.numbers(2)?,
        stride_frequency_eq_4_4: kin.at("stride_frequency_eq_4_4")?.numbers(2)?,
        duty_factor: limb_numbers(&kin.at("duty_factor")?)?,
        extent: limb_numbers(&kin.at("extent")?)?,
    })
}

/// A gait's trunk curves: four named expressions of t whose text and AST agree.
fn read_trunk(node: &Node) -> DocResult<([Expr; 4], String)> {
    node.object(&["source", "curves"], &[])?;
    let source = node.at("source")?.string()?.to_string();
    let items = node.at("curves")?.items(4, Some(4))?;
    let mut out: Vec<Expr> = Vec::new();
    for (item, want) in items.iter().zip(TRUNK_CHANNELS) {
        item.object(&["name", "expression", "ast"], &["sinusoids"])?;
        let name_node = item.at("name")?;
        if name_node.string()? != want {
            return Err(name_node.error(format!("expected the curve named \"{want}\"")));
        }
        let text = item.at("expression")?.string()?;
        let ast = Expr::from_json(&item.at("ast")?, false)?;
        if let Some(s) = item.get("sinusoids") {
            read_sinusoids(&s)?;
        }
        let parsed = Expr::parse(text, false).map_err(|e| {
            item.at("expression")
                .expect("present")
                .error(format!("({want}) {e}"))
        })?;
        if parsed != ast {
            return Err(item.error(format!("({want}): 'expression' and 'ast' disagree")));
        }
        out.push(ast);
    }
    let trunk: [Expr; 4] = out.try_into().expect("four curves");
    Ok((trunk, source))
}

fn read_block(node: &Node, kind: &str) -> DocResult<Block> {
    node.object(&["kind", "representation", "symmetry", "curves"], &[])?;
    node.at("kind")?.one_of(&[kind])?;
    node.at("representation")?.one_of(&["SIN"])?;
    let sym = node.at("symmetry")?.one_of(&["SYM", "ASYM"])? == "SYM";
    let names: Vec<&str> = if sym {
        SYM_CURVES.to_vec()
    } else {
        SLOTS.to_vec()
    };
    let curves_node = node.at("curves")?;
    let items = curves_node.items(names.len(), Some(names.len()))?;
    let allow_fr = kind == "ADJUSTER";
    let mut curves = Vec::new();
    let mut texts = Vec::new();
    for (item, want) in items.iter().zip(&names) {
        item.object(&["name", "expression", "ast"], &["sinusoids"])?;
        let name_node = item.at("name")?;
        let name = name_node.string()?;
        let text = item.at("expression")?.string()?;
        let ast = Expr::from_json(&item.at("ast")?, allow_fr)?;
        if let Some(s) = item.get("sinusoids") {
            read_sinusoids(&s)?;
        }
        if name != *want {
            return Err(name_node.error(format!("expected the curve named \"{want}\"")));
        }
        let parsed = Expr::parse(text, allow_fr).map_err(|e| {
            item.at("expression")
                .expect("present")
                .error(format!("({name}) {e}"))
        })?;
        if parsed != ast {
            return Err(item.error(format!("({name}): 'expression' and 'ast' disagree")));
        }
        curves.push(ast);
        texts.push(text.to_string());
    }
    let mut slot_curve = [0usize; 21];
    for (s, c) in slot_curve.iter_mut().enumerate() {
        *c = if sym { SLOT_SYM[s] } else { s };
    }
    Ok(Block {
        symmetry_sym: sym,
        curves,
        slot_curve,
        names: names.iter().map(|s| s.to_string()).collect(),
        texts,
    })
}

fn read_sinusoids(node: &Node) -> DocResult<()> {
    if node.is_null() {
        return Ok(());
    }
    node.object(&["offset", "terms"], &[])?;
    node.at("offset")?.number()?;
    for term in node.at("terms")?.items(0, None)? {
        term.object(&["amplitude", "harmonic", "phase"], &[])?;
        term.at("amplitude")?.number()?;
        term.at("harmonic")?.integer(1)?;
        term.at("phase")?.number()?;
    }
    Ok(())
}

fn read_skeleton(node: &Node) -> DocResult<Skeleton> {
    node.object(
        &[
            "name",
            "frame",
            "rest_root_position",
            "dof_order",
            "bones",
            "curve_slots",
        ],
        &[],
    )?;
    let name = node.at("name")?.string()?.to_string();
    let frame = node.at("frame")?.string()?.to_string();
    let rest_root_position = node.at("rest_root_position")?.vec3()?;
    let mut dof_order = Vec::new();
    for d in node.at("dof_order")?.items(1, None)? {
        dof_order.push(d.string()?.to_string());
    }
    let bones_node = node.at("bones")?;
    let bone_items = bones_node.items(1, None)?;
    let names: Vec<String> = bone_items
        .iter()
        .map(|b| {
            b.value
                .get("name")
                .and_then(Value::as_str)
                .unwrap_or("")
                .to_string()
        })
        .collect();
    let mut bones = Vec::new();
    for (i, b) in bone_items.iter().enumerate() {
        bones.push(read_bone(b, i, &names, &dof_order)?);
    }
    let slots_node = node.at("curve_slots")?;
    let mut curve_slots = Vec::new();
    for s in slots_node.items(21, Some(21))? {
        s.object(
            &[
                "slot",
                "limb",
                "role",
                "bone",
                "joint",
                "dof",
                "dof_index",
                "published_joint",
                "sign",
            ],
            &[],
        )?;
        let sign_node = s.at("sign")?;
        let sign = match sign_node.value.as_i64() {
            Some(1) => 1.0,
            Some(-1) => -1.0,
            _ => return Err(sign_node.error("must be 1 or -1")),
        };
        let bone_node = s.at("bone")?;
        let bone_name = bone_node.string()?;
        curve_slots.push((
            CurveSlot {
                slot: s.at("slot")?.string()?.to_string(),
                limb: s
                    .at("limb")?
                    .one_of(&["FL", "FR", "HL", "HR", "neck"])?
                    .to_string(),
                role: s.at("role")?.string()?.to_string(),
                bone: 0,
                joint: s.at("joint")?.string()?.to_string(),
                dof: s.at("dof")?.string()?.to_string(),
                dof_index: s.at("dof_index")?.integer(0)? as usize,
                published_joint: s.at("published_joint")?.string()?.to_string(),
                sign,
            },
            bone_name.to_string(),
            s.clone(),
        ));
    }
    let slot_names: Vec<&str> = curve_slots
        .iter()
        .map(|(c, _, _)| c.slot.as_str())
        .collect();
    if slot_names != SLOTS {
        return Err(slots_node.error(format!("slots must be {SLOTS:?} in that order")));
    }
    let mut out_slots = Vec::new();
    for (mut c, bone_name, s) in curve_slots {
        if c.dof_index >= dof_order.len() || dof_order[c.dof_index] != c.dof {
            return Err(s.error(format!("dof_index {} is not \"{}\"", c.dof_index, c.dof)));
        }
        let Some(b) = names.iter().position(|n| *n == bone_name) else {
            return Err(s.error(format!("bone \"{bone_name}\" is not in the skeleton")));
        };
        let moves = bones[b]
            .joint
            .as_ref()
            .is_some_and(|j| j.dofs.iter().any(|d| d.index == c.dof_index));
        if !moves {
            return Err(s.error(format!(
                "DOF \"{}\" is not a DOF of bone \"{bone_name}\"'s joint",
                c.dof
            )));
        }
        c.bone = b;
        out_slots.push(c);
    }
    Ok(Skeleton {
        name,
        frame,
        rest_root_position,
        dof_order,
        bones,
        curve_slots: out_slots,
    })
}

fn read_bone(b: &Node, i: usize, names: &[String], dof_order: &[String]) -> DocResult<Bone> {
    b.object(
        &[
            "name",
            "parent",
            "part",
            "limb",
            "role",
            "file_name",
            "mass",
            "length",
            "axis",
            "rest_angle_deg",
            "rest_origin",
            "geometry",
            "joint",
        ],
        &[],
    )?;
    let name = b.at("name")?.string()?.to_string();
    let parent_node = b.at("parent")?;
    let parent_name = if parent_node.is_null() {
        None
    } else {
        Some(parent_node.string()?)
    };
    let limb_node = b.at("limb")?;
    let limb = if limb_node.is_null() {
        None
    } else {
        Some(limb_node.one_of(&LIMBS)?.to_string())
    };
    let geometry = read_geometry(&b.at("geometry")?)?;
    let joint_node = b.at("joint")?;
    let joint = if joint_node.is_null() {
        None
    } else {
        Some(read_joint(&joint_node)?)
    };
    let bone = Bone {
        name: name.clone(),
        parent: None,
        part: b
            .at("part")?
            .one_of(&["trunk", "neck", "fore", "hind"])?
            .to_string(),
        limb,
        role: b.at("role")?.string()?.to_string(),
        file_name: b.at("file_name")?.string()?.to_string(),
        mass: b.at("mass")?.number_at_least(0.0)?,
        length: b.at("length")?.number_at_least(0.0)?,
        axis: b.at("axis")?.vec3()?,
        rest_angle_deg: b.at("rest_angle_deg")?.number()?,
        rest_origin: b.at("rest_origin")?.vec3()?,
        geometry,
        joint,
    };
    // semantic checks: the first bone is the root, every other names an earlier bone (forward
    // kinematics walks parents first) and has a joint; DOF indices agree with dof_order
    let parent = match parent_name {
        None if i == 0 => None,
        Some(p) if i > 0 => match names[..i].iter().position(|n| n == p) {
            Some(j) => Some(j),
            None => {
                return Err(parent_node.error(format!(
                    "parent \"{p}\" is not a bone listed before \"{name}\""
                )))
            }
        },
        other => {
            return Err(parent_node.error(format!(
                "parent {other:?}: only the first bone is the root, every other names an \
                 existing bone"
            )))
        }
    };
    if (i == 0) != bone.joint.is_none() {
        return Err(joint_node.error("the root bone has no joint, every other bone has one"));
    }
    if let Some(j) = &bone.joint {
        for (k, d) in j.dofs.iter().enumerate() {
            if d.index >= dof_order.len() || dof_order[d.index] != d.name {
                return Err(DocError::new(
                    format!("{}.joint.dofs[{k}]", b.path),
                    format!("index {} is not \"{}\" in dof_order", d.index, d.name),
                ));
            }
        }
        let flex = j.dofs.iter().filter(|d| d.kind == "flex").count();
        let abd = j.dofs.iter().filter(|d| d.kind == "abd").count();
        if flex > 1 || abd > 1 || (abd == 1 && (flex == 0 || j.dofs[0].kind != "flex")) {
            return Err(
                joint_node.error("a joint has at most one flex DOF, then at most one abd DOF")
            );
        }
    }
    Ok(Bone { parent, ..bone })
}

fn read_geometry(g: &Node) -> DocResult<Geometry> {
    let kind = g.open_object(&["type"])?;
    let _ = kind;
    match g.at("type")?.one_of(&["box", "capsule"])? {
        "box" => {
            g.object(&["type", "center", "size"], &[])?;
            Ok(Geometry::Box {
                center: g.at("center")?.vec3()?,
                size: g.at("size")?.vec3()?,
            })
        }
        _ => {
            g.object(&["type", "start", "end", "radius"], &[])?;
            Ok(Geometry::Capsule {
                start: g.at("start")?.vec3()?,
                end: g.at("end")?.vec3()?,
                radius: g.at("radius")?.number_above(0.0)?,
            })
        }
    }
}

fn read_joint(j: &Node) -> DocResult<Joint> {
    j.object(
        &["name", "articulation", "anchor", "lateral_sign", "dofs"],
        &[],
    )?;
    let sign_node = j.at("lateral_sign")?;
    let lateral_sign = match sign_node.value.as_i64() {
        Some(1) => 1.0,
        Some(-1) => -1.0,
        _ => return Err(sign_node.error("must be 1 or -1")),
    };
    let mut dofs = Vec::new();
    for d in j.at("dofs")?.items(0, None)? {
        d.object(
            &["name", "index", "kind", "lower_deg", "upper_deg", "locked"],
            &[],
        )?;
        dofs.push(Dof {
            name: d.at("name")?.string()?.to_string(),
            index: d.at("index")?.integer(0)? as usize,
            kind: d.at("kind")?.one_of(&["flex", "abd"])?.to_string(),
            lower_deg: d.at("lower_deg")?.number()?,
            upper_deg: d.at("upper_deg")?.number()?,
            locked: d.at("locked")?.boolean()?,
        });
    }
    Ok(Joint {
        name: j.at("name")?.string()?.to_string(),
        articulation: j
            .at("articulation")?
            .one_of(&["hinge", "universal"])?
            .to_string(),
        anchor: j.at("anchor")?.vec3()?,
        lateral_sign,
        dofs,
    })
}

/// A curve with a non-finite value is an invalid phenotype (docs/expression-json.md): every
/// slot's gait and adjuster curve is evaluated at the transition sample phases (and 1.0) over
/// the gait's slider range.
fn check_finite(g: &Gait, path: &str) -> DocResult<()> {
    const FROUDE_POINTS: usize = 11;
    let n = 100;
    for (part, block) in [("motion", &g.motion), ("adjuster", &g.adjuster)] {
        for (c, curve) in block.curves.iter().enumerate() {
            let frs: Vec<f64> = if curve.uses_fr() {
                (0..FROUDE_POINTS)
                    .map(|i| {
                        g.slider[0]
                            + (g.slider[1] - g.slider[0]) * i as f64 / (FROUDE_POINTS - 1) as f64
                    })
                    .collect()
            } else {
                vec![g.slider[0]]
            };
            for &fr in &frs {
                for j in 0..=n {
                    let t = j as f64 / n as f64;
                    let v = curve.eval(t, fr);
                    if !v.is_finite() {
                        return Err(DocError::new(
                            format!("{path}.{part}.block.curves[{c}]"),
                            format!(
                                "({}) is {v} at t = {t}, Fr = {fr}: a curve must be finite",
                                block.names[c]
                            ),
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}
