//! The JSON gait library (format `muybridge-gait-library`, version 2): its types and the
//! tables of docs/kgts-runtime.md §2. Reading and validation: `library/read.rs`.

use std::path::Path;
use std::sync::Arc;

use serde::Deserialize;
use serde_json::Value;

use crate::expr::{Expr, Series};
use crate::json::{load_json_file, parse_json};
use crate::LoadError;

mod read;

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

read::string_enum!(pub Mode { Automatic = "automatic", Manual = "manual" });
read::string_enum!(pub AutoCheck { CycleStart = "cycle_start", Button = "button" });
read::string_enum!(pub StrideRule { NoSlip = "no_slip", Eq44 = "eq_4_4" });

/// The runtime settings (the library's `kgts` block).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    pub mode: Mode,
    pub auto_check: AutoCheck,
    pub stride_frequency: StrideRule,
    pub stages_per_cycle: f64,
    pub transition_samples: usize,
    pub froude_min: f64,
    pub froude_max: f64,
    pub planting: PlantSettings,
    /// optional: a library written before steering reads as the defaults
    #[serde(default)]
    pub steering: SteerSettings,
}

/// How the runtime steers (kgts/path.py `SteerSettings`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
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
    fn to_json(self) -> Value {
        serde_json::json!({
            "min_radius": self.min_radius, "lateral_accel": self.lateral_accel,
            "ramp": self.ramp, "step": self.step, "lookahead": self.lookahead,
        })
    }
}

/// How the runtime plants (kgts/planting.py `PlantSettings`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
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
    #[serde(default)]
    pub arc: f64,
}

impl PlantSettings {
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
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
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

#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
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
        read::read_library(doc).map_err(|e| LoadError::new(origin, e.to_string()).with_hint(HINT))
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
