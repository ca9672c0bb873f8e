//! Reading a gait library: the document's structure (types, required and unknown fields,
//! enums) is the derived `Deserialize` of the types below (`deny_unknown_fields`, failures
//! named by their path through `serde_path_to_error`); then the checks a schema states as
//! bounds, lengths and patterns, and the semantic ones of `export/library.py` (gait order,
//! parents, DOF indices, slot order, ascending tables, curve names, expression text = AST,
//! GAIT curves without `Fr`, curves finite over each gait's slider range). Every error names
//! its path inside the document, as the Python reader (jsonschema) does.

use std::collections::BTreeMap;

use serde::Deserialize;
use serde_json::Value;

use super::{
    Block, Bone, CurveSlot, Dof, Gait, Geometry, Joint, Kinematics, Law, Library, PlantSettings,
    Settings, Skeleton, SteerSettings, FORMAT, FORMAT_VERSION, GAIT_NAMES, LIMBS, SLOTS, SLOT_SYM,
    SYM_CURVES, TRUNK_CHANNELS,
};
use crate::doc::{not_one_of, DocError, DocResult, Node};
use crate::expr::{to_series, Expr, Series};
use crate::typed::{object_only, typed};

/// A fieldless enum read from (and named by) fixed strings; anything else is "not one of".
macro_rules! string_enum {
    ($(#[$m:meta])* $vis:vis $name:ident { $($variant:ident = $text:literal),+ $(,)? }) => {
        $(#[$m])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        $vis enum $name { $($variant),+ }

        impl $name {
            pub const NAMES: [&'static str; [$($text),+].len()] = [$($text),+];
            pub fn parse(s: &str) -> Option<$name> {
                match s {
                    $($text => Some($name::$variant),)+
                    _ => None,
                }
            }
            #[allow(dead_code)] // some are only read (checked), never named
            pub fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $text,)+
                }
            }
        }

        impl<'de> serde::Deserialize<'de> for $name {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let v = Value::deserialize(d)?;
                v.as_str()
                    .and_then($name::parse)
                    .ok_or_else(|| serde::de::Error::custom($crate::doc::not_one_of(&v, &$name::NAMES)))
            }
        }
    };
}
pub(crate) use string_enum;

string_enum!(FormatName { Library = "muybridge-gait-library" });
string_enum!(GaitName { Walk = "walk", Trot = "trot", Canter = "canter", Gallop = "gallop" });
string_enum!(SourceRole { Motion = "motion", Adjuster = "adjuster", Trunk = "trunk" });
string_enum!(Symmetry { Symmetrical = "symmetrical", Asymmetrical = "asymmetrical" });
string_enum!(BlockKind { Gait = "GAIT", Adjuster = "ADJUSTER" });
string_enum!(Representation { Sin = "SIN" });
string_enum!(BlockSymmetry { Sym = "SYM", Asym = "ASYM" });
string_enum!(StrideSource { Kinematic = "kinematic", Eq43 = "eq_4_3", Clamped = "clamped" });
string_enum!(Part { Trunk = "trunk", Neck = "neck", Fore = "fore", Hind = "hind" });
string_enum!(LimbName { Fl = "FL", Fr = "FR", Hl = "HL", Hr = "HR" });
string_enum!(SlotLimb { Fl = "FL", Fr = "FR", Hl = "HL", Hr = "HR", Neck = "neck" });
string_enum!(Articulation { Hinge = "hinge", Universal = "universal" });
string_enum!(DofKind { Flex = "flex", Abd = "abd" });

// ------------------------------------------------------------------- the document's shape

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LibraryDoc {
    #[allow(dead_code)]
    format: FormatName,
    format_version: i64,
    provenance: ProvenanceDoc,
    #[allow(dead_code)]
    units: BTreeMap<String, String>,
    gravity: f64,
    hip_height: f64,
    skeleton: SkeletonDoc,
    gait_order: Vec<GaitName>,
    /// read gait by gait (each at its own path): the document's order is checked
    gaits: serde_json::Map<String, Value>,
    kgts: Settings,
}

/// Open objects (the schema allows more fields here).
#[derive(Deserialize)]
struct ProvenanceDoc {
    #[allow(dead_code)]
    generator: String,
    #[allow(dead_code)]
    thesis: String,
    sources: Vec<SourceDoc>,
}

#[derive(Deserialize)]
#[allow(dead_code)]
struct SourceDoc {
    gait: String,
    role: SourceRole,
    path: String,
    sha256: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Limbs<T> {
    #[serde(rename = "FL")]
    fl: T,
    #[serde(rename = "FR")]
    fr: T,
    #[serde(rename = "HL")]
    hl: T,
    #[serde(rename = "HR")]
    hr: T,
}

impl<T> Limbs<T> {
    fn into_array(self) -> [T; 4] {
        [self.fl, self.fr, self.hl, self.hr]
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GaitDoc {
    symmetry: Symmetry,
    froude: FroudeRange,
    slider: Vec<f64>,
    phase_offsets_percent: Limbs<f64>,
    power_laws: PowerLaws,
    motion: MotionDoc,
    adjuster: AdjusterDoc,
    kinematics: KinematicsDoc,
    trunk: TrunkDoc,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FroudeRange {
    lower: f64,
    upper: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PowerLaws {
    duty_factor_fore: Law,
    duty_factor_hind: Law,
    relative_stride_length: Law,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MotionDoc {
    source: String,
    block: BlockDoc,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AdjusterDoc {
    /// required, and null where the gait has no adjuster file
    #[serde(deserialize_with = "Option::deserialize")]
    source: Option<String>,
    block: BlockDoc,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BlockDoc {
    kind: BlockKind,
    #[allow(dead_code)]
    representation: Representation,
    symmetry: BlockSymmetry,
    curves: Vec<CurveDoc>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CurveDoc {
    name: String,
    expression: String,
    /// the AST has its own reader (`Expr::from_json`, docs/expression-json.md)
    ast: Value,
    #[serde(default)]
    sinusoids: Option<SinusoidsDoc>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SinusoidsDoc {
    #[allow(dead_code)]
    offset: f64,
    terms: Vec<TermDoc>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
struct TermDoc {
    amplitude: f64,
    harmonic: u64,
    phase: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct KinematicsDoc {
    froude: Vec<f64>,
    stride_length: Vec<f64>,
    stride_length_source: Vec<StrideSource>,
    stride_frequency: Vec<f64>,
    stride_frequency_eq_4_4: Vec<f64>,
    duty_factor: Limbs<Vec<f64>>,
    extent: Limbs<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TrunkDoc {
    source: String,
    curves: Vec<CurveDoc>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SkeletonDoc {
    name: String,
    frame: String,
    rest_root_position: [f64; 3],
    dof_order: Vec<String>,
    bones: Vec<BoneDoc>,
    curve_slots: Vec<CurveSlotDoc>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BoneDoc {
    name: String,
    #[serde(deserialize_with = "Option::deserialize")]
    parent: Option<String>,
    part: Part,
    #[serde(deserialize_with = "Option::deserialize")]
    limb: Option<LimbName>,
    role: String,
    file_name: String,
    mass: f64,
    length: f64,
    axis: [f64; 3],
    rest_angle_deg: f64,
    rest_origin: [f64; 3],
    #[serde(deserialize_with = "object_only")]
    geometry: Geometry,
    #[serde(deserialize_with = "Option::deserialize")]
    joint: Option<JointDoc>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JointDoc {
    name: String,
    articulation: Articulation,
    anchor: [f64; 3],
    lateral_sign: i64,
    dofs: Vec<DofDoc>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DofDoc {
    name: String,
    index: usize,
    kind: DofKind,
    lower_deg: f64,
    upper_deg: f64,
    locked: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CurveSlotDoc {
    slot: String,
    limb: SlotLimb,
    role: String,
    bone: String,
    joint: String,
    dof: String,
    dof_index: usize,
    published_joint: String,
    sign: i64,
}

// ------------------------------------------------------------ bounds the schema states

fn above(path: &str, x: f64, bound: f64) -> DocResult<f64> {
    if x > bound {
        Ok(x)
    } else {
        Err(DocError::new(path, format!("{x} must be above {bound}")))
    }
}

fn at_least(path: &str, x: f64, bound: f64) -> DocResult<f64> {
    if x >= bound {
        Ok(x)
    } else {
        Err(DocError::new(path, format!("{x} must be at least {bound}")))
    }
}

fn at_most(path: &str, x: f64, bound: f64, unit: &str) -> DocResult<f64> {
    if x <= bound {
        Ok(x)
    } else {
        Err(DocError::new(
            path,
            format!("{x} must be at most {bound}{unit}"),
        ))
    }
}

fn items<T>(path: &str, v: &[T], min: usize, max: Option<usize>) -> DocResult<()> {
    if v.len() < min {
        return Err(DocError::new(
            path,
            format!("has {} items, needs at least {min}", v.len()),
        ));
    }
    match max {
        Some(max) if v.len() > max => Err(DocError::new(
            path,
            format!("has {} items, allows at most {max}", v.len()),
        )),
        _ => Ok(()),
    }
}

fn sign(path: &str, s: i64) -> DocResult<f64> {
    match s {
        1 => Ok(1.0),
        -1 => Ok(-1.0),
        _ => Err(DocError::new(path, "must be 1 or -1")),
    }
}

// -------------------------------------------------------------------------- the settings

impl Settings {
    /// Reads a `kgts` settings object (the schema's `settings`) found at `path`.
    pub fn from_value(v: &Value, path: &str) -> DocResult<Settings> {
        let s: Settings = typed(v, path)?;
        s.check(path)?;
        Ok(s)
    }

    fn check(&self, path: &str) -> DocResult<()> {
        above(
            &format!("{path}.stages_per_cycle"),
            self.stages_per_cycle,
            0.0,
        )?;
        let samples = self.transition_samples as f64;
        at_least(&format!("{path}.transition_samples"), samples, 3.0)?;
        above(&format!("{path}.froude_min"), self.froude_min, 0.0)?;
        above(&format!("{path}.froude_max"), self.froude_max, 0.0)?;
        self.planting.check(&format!("{path}.planting"))?;
        self.steering.check(&format!("{path}.steering"))?;
        if self.froude_min >= self.froude_max {
            return Err(DocError::new(
                path,
                format!(
                    "froude_min {} must be below froude_max {}",
                    self.froude_min, self.froude_max
                ),
            ));
        }
        Ok(())
    }
}

impl PlantSettings {
    fn check(&self, path: &str) -> DocResult<()> {
        let at = |key: &str| format!("{path}.{key}");
        for (key, v) in [
            ("release", self.release),
            ("descent", self.descent),
            ("lift", self.lift),
        ] {
            at_most(&at(key), above(&at(key), v, 0.0)?, 100.0, "")?;
        }
        at_most(&at("iterations"), self.iterations as f64, 32.0, "")?;
        above(&at("damping"), self.damping, 0.0)?;
        above(&at("angle_scale"), self.angle_scale, 0.0)?;
        at_most(&at("reach"), above(&at("reach"), self.reach, 0.0)?, 1.0, "")?;
        for (key, v) in [("clearance", self.clearance), ("arc", self.arc)] {
            if !(0.0..=0.5).contains(&v) {
                return Err(DocError::new(at(key), format!("{v} must be in [0, 0.5] m")));
            }
        }
        Ok(())
    }
}

impl SteerSettings {
    fn check(&self, path: &str) -> DocResult<()> {
        let at = |key: &str| format!("{path}.{key}");
        above(&at("min_radius"), self.min_radius, 0.0)?;
        above(&at("lateral_accel"), self.lateral_accel, 0.0)?;
        above(&at("ramp"), self.ramp, 0.0)?;
        at_most(&at("step"), above(&at("step"), self.step, 0.0)?, 1.0, " s")?;
        at_most(
            &at("lookahead"),
            above(&at("lookahead"), self.lookahead, 0.0)?,
            20.0,
            " m",
        )?;
        Ok(())
    }
}

// --------------------------------------------------------------------------- the library

pub(super) fn read_library(doc: &Value) -> DocResult<Library> {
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
    let d: LibraryDoc = typed(doc, "$")?;
    if d.format_version != FORMAT_VERSION {
        return Err(DocError::new(
            "$.format_version",
            format!("must be {FORMAT_VERSION}"),
        ));
    }
    for (i, s) in d.provenance.sources.iter().enumerate() {
        let hex = |b: u8| b.is_ascii_digit() || (b'a'..=b'f').contains(&b);
        if s.sha256.len() != 64 || !s.sha256.bytes().all(hex) {
            return Err(DocError::new(
                format!("$.provenance.sources[{i}].sha256"),
                "must be 64 lower-case hex digits",
            ));
        }
    }
    let gravity = above("$.gravity", d.gravity, 0.0)?;
    let hip_height = above("$.hip_height", d.hip_height, 0.0)?;
    let skeleton = read_skeleton(d.skeleton)?;
    items("$.gait_order", &d.gait_order, 1, None)?;
    let mut order: Vec<&str> = Vec::new();
    for g in &d.gait_order {
        if order.contains(&g.name()) {
            return Err(DocError::new(
                "$.gait_order",
                format!("\"{}\" is listed twice", g.name()),
            ));
        }
        order.push(g.name());
    }
    if d.gaits.is_empty() {
        return Err(DocError::new("$.gaits", "needs at least one gait"));
    }
    for key in d.gaits.keys() {
        if GaitName::parse(key).is_none() {
            return Err(DocError::new(
                "$.gaits",
                format!("\"{key}\" is not a gait (walk, trot, canter, gallop)"),
            ));
        }
    }
    d.kgts.check("$.kgts")?;
    // every gait's structure first (the schema), then the semantic checks
    let mut docs = Vec::new();
    for (key, value) in &d.gaits {
        docs.push((
            key.as_str(),
            typed::<GaitDoc>(value, &format!("$.gaits.{key}"))?,
        ));
    }
    let mut gaits = Vec::new();
    for (key, g) in docs {
        gaits.push(read_gait(g, key, &format!("$.gaits.{key}"))?);
    }
    let listed: Vec<&str> = d.gaits.keys().map(String::as_str).collect();
    if listed != order {
        return Err(DocError::new(
            "$.gait_order",
            format!("{order:?} does not list the gaits {listed:?} in their order"),
        ));
    }
    let canonical: Vec<&str> = GAIT_NAMES
        .iter()
        .copied()
        .filter(|g| order.contains(g))
        .collect();
    if canonical != order {
        return Err(DocError::new(
            "$.gait_order",
            format!("{order:?} is not in walk-trot-canter-gallop order"),
        ));
    }
    for (gait, name) in gaits.iter().zip(&order) {
        check_finite(gait, &format!("$.gaits.{name}"))?;
    }
    Ok(Library {
        origin: String::new(),
        gravity,
        hip_height,
        skeleton,
        gaits,
        settings: d.kgts,
        provenance: doc["provenance"].clone(),
    })
}

fn read_gait(g: GaitDoc, name: &str, path: &str) -> DocResult<Gait> {
    let at = |key: &str| format!("{path}.{key}");
    let lower = at_least(&at("froude.lower"), g.froude.lower, 0.0)?;
    let upper = above(&at("froude.upper"), g.froude.upper, 0.0)?;
    items(&at("slider"), &g.slider, 2, Some(2))?;
    for (i, &x) in g.slider.iter().enumerate() {
        above(&format!("{path}.slider[{i}]"), x, 0.0)?;
    }
    let slider = [g.slider[0], g.slider[1]];
    let offsets = g.phase_offsets_percent.into_array();
    for (x, limb) in offsets.iter().zip(LIMBS) {
        let p = at(&format!("phase_offsets_percent.{limb}"));
        at_least(&p, *x, 0.0)?;
        if *x >= 100.0 {
            return Err(DocError::new(p, format!("{x} must be below 100")));
        }
    }
    let motion = read_block(g.motion.block, BlockKind::Gait, &at("motion.block"))?;
    let adjuster = read_block(g.adjuster.block, BlockKind::Adjuster, &at("adjuster.block"))?;
    let kinematics = read_kinematics(g.kinematics, &at("kinematics"))?;
    let trunk = read_trunk(&g.trunk.curves, &at("trunk"))?;
    if lower >= upper {
        return Err(DocError::new(at("froude"), "lower must be below upper"));
    }
    if slider[0] > slider[1] {
        return Err(DocError::new(at("slider"), "[low, high] with low <= high"));
    }
    Ok(Gait {
        name: name.to_string(),
        symmetry: g.symmetry.name().to_string(),
        froude_lower: lower,
        froude_upper: upper,
        slider,
        offsets,
        duty_fore: g.power_laws.duty_factor_fore,
        duty_hind: g.power_laws.duty_factor_hind,
        relative_stride_length: g.power_laws.relative_stride_length,
        motion,
        motion_source: g.motion.source,
        adjuster,
        adjuster_source: g.adjuster.source,
        kinematics,
        trunk_series: std::array::from_fn(|i| compile_trunk(&trunk[i])),
        trunk,
        trunk_source: g.trunk.source,
    })
}

/// A trunk curve as a sum of sinusoids, kept only where it agrees with the AST within 1e-12
/// (`Series::agrees_with`, as `GaitCurves` keeps a slot's).
fn compile_trunk(e: &Expr) -> Option<Series> {
    to_series(e, 0.0).filter(|s| s.agrees_with(|t| e.eval(t, 0.0), 1e-12))
}

fn read_kinematics(k: KinematicsDoc, path: &str) -> DocResult<Kinematics> {
    let at = |key: &str| format!("{path}.{key}");
    for (key, v) in [
        ("froude", &k.froude),
        ("stride_frequency", &k.stride_frequency),
        ("stride_frequency_eq_4_4", &k.stride_frequency_eq_4_4),
    ] {
        items(&at(key), v, 2, None)?;
    }
    items(&at("stride_length"), &k.stride_length, 2, None)?;
    for (i, &x) in k.stride_length.iter().enumerate() {
        above(&format!("{path}.stride_length[{i}]"), x, 0.0)?;
    }
    let duty_factor = k.duty_factor.into_array();
    let extent = k.extent.into_array();
    for (key, table) in [("duty_factor", &duty_factor), ("extent", &extent)] {
        for (v, limb) in table.iter().zip(LIMBS) {
            items(&at(&format!("{key}.{limb}")), v, 2, None)?;
        }
    }
    // semantic checks: every table as long as the Froude numbers, which ascend
    let n = k.froude.len();
    let lengths = [
        ("stride_length", k.stride_length.len()),
        ("stride_length_source", k.stride_length_source.len()),
        ("stride_frequency", k.stride_frequency.len()),
        ("stride_frequency_eq_4_4", k.stride_frequency_eq_4_4.len()),
    ];
    for (key, len) in lengths {
        if len != n {
            return Err(DocError::new(
                at(key),
                format!("has {len} values for {n} Froude numbers"),
            ));
        }
    }
    for (key, table) in [("duty_factor", &duty_factor), ("extent", &extent)] {
        for (v, limb) in table.iter().zip(LIMBS) {
            if v.len() != n {
                return Err(DocError::new(
                    at(&format!("{key}.{limb}")),
                    format!("has {} values for {n} Froude numbers", v.len()),
                ));
            }
        }
    }
    for i in 1..n {
        let (a, b) = (k.froude[i - 1], k.froude[i]);
        if b <= a {
            // the element is the place, as the Python reader names it
            return Err(DocError::new(
                format!("{path}.froude[{i}]"),
                format!("{b} is not above {a}: the table must ascend"),
            ));
        }
    }
    Ok(Kinematics {
        froude: k.froude,
        stride_length: k.stride_length,
        stride_length_source: k
            .stride_length_source
            .iter()
            .map(|s| s.name().to_string())
            .collect(),
        stride_frequency: k.stride_frequency,
        stride_frequency_eq_4_4: k.stride_frequency_eq_4_4,
        duty_factor,
        extent,
    })
}

/// One named curve of a block or the trunk: its AST read, its text parsed to the same tree.
fn read_curve(c: &CurveDoc, want: &str, allow_fr: bool, path: &str) -> DocResult<Expr> {
    let node = Node {
        value: &c.ast,
        path: format!("{path}.ast"),
    };
    let ast = Expr::from_json(&node, allow_fr)?;
    if let Some(s) = &c.sinusoids {
        for (i, term) in s.terms.iter().enumerate() {
            let p = format!("{path}.sinusoids.terms[{i}].harmonic");
            at_least(&p, term.harmonic as f64, 1.0)?;
        }
    }
    if c.name != want {
        return Err(DocError::new(
            format!("{path}.name"),
            format!("expected the curve named \"{want}\""),
        ));
    }
    let parsed = Expr::parse(&c.expression, allow_fr)
        .map_err(|e| DocError::new(format!("{path}.expression"), format!("({want}) {e}")))?;
    if parsed != ast {
        return Err(DocError::new(
            path,
            format!("({want}): 'expression' and 'ast' disagree"),
        ));
    }
    Ok(ast)
}

/// A gait's trunk curves: the four channels, named in order.
fn read_trunk(curves: &[CurveDoc], path: &str) -> DocResult<[Expr; 4]> {
    items(&format!("{path}.curves"), curves, 4, Some(4))?;
    let mut out = Vec::new();
    for (i, (c, want)) in curves.iter().zip(TRUNK_CHANNELS).enumerate() {
        out.push(read_curve(c, want, false, &format!("{path}.curves[{i}]"))?);
    }
    Ok(out.try_into().expect("four curves"))
}

fn read_block(b: BlockDoc, kind: BlockKind, path: &str) -> DocResult<Block> {
    if b.kind != kind {
        return Err(DocError::new(
            format!("{path}.kind"),
            not_one_of(&Value::from(b.kind.name()), &[kind.name()]),
        ));
    }
    let sym = b.symmetry == BlockSymmetry::Sym;
    let names: &[&str] = if sym { &SYM_CURVES } else { &SLOTS };
    let curves_path = format!("{path}.curves");
    items(&curves_path, &b.curves, names.len(), Some(names.len()))?;
    let allow_fr = kind == BlockKind::Adjuster;
    let mut curves = Vec::new();
    for (i, (c, want)) in b.curves.iter().zip(names).enumerate() {
        curves.push(read_curve(
            c,
            want,
            allow_fr,
            &format!("{curves_path}[{i}]"),
        )?);
    }
    Ok(Block {
        symmetry_sym: sym,
        curves,
        slot_curve: std::array::from_fn(|s| if sym { SLOT_SYM[s] } else { s }),
        names: names.iter().map(|s| s.to_string()).collect(),
        texts: b.curves.into_iter().map(|c| c.expression).collect(),
    })
}

fn read_skeleton(s: SkeletonDoc) -> DocResult<Skeleton> {
    items("$.skeleton.dof_order", &s.dof_order, 1, None)?;
    items("$.skeleton.bones", &s.bones, 1, None)?;
    let names: Vec<&str> = s.bones.iter().map(|b| b.name.as_str()).collect();
    let mut bones = Vec::new();
    for (i, b) in s.bones.iter().enumerate() {
        bones.push(read_bone(b, i, &names, &s.dof_order)?);
    }
    items("$.skeleton.curve_slots", &s.curve_slots, 21, Some(21))?;
    let slot_names: Vec<&str> = s.curve_slots.iter().map(|c| c.slot.as_str()).collect();
    if slot_names != SLOTS {
        return Err(DocError::new(
            "$.skeleton.curve_slots",
            format!("slots must be {SLOTS:?} in that order"),
        ));
    }
    let mut curve_slots = Vec::new();
    for (i, c) in s.curve_slots.into_iter().enumerate() {
        let path = format!("$.skeleton.curve_slots[{i}]");
        let sign = sign(&format!("{path}.sign"), c.sign)?;
        if s.dof_order.get(c.dof_index) != Some(&c.dof) {
            return Err(DocError::new(
                path,
                format!("dof_index {} is not \"{}\"", c.dof_index, c.dof),
            ));
        }
        let Some(b) = names.iter().position(|n| *n == c.bone) else {
            return Err(DocError::new(
                path,
                format!("bone \"{}\" is not in the skeleton", c.bone),
            ));
        };
        let moves = bones[b]
            .joint
            .as_ref()
            .is_some_and(|j: &Joint| j.dofs.iter().any(|d| d.index == c.dof_index));
        if !moves {
            return Err(DocError::new(
                path,
                format!(
                    "DOF \"{}\" is not a DOF of bone \"{}\"'s joint",
                    c.dof, c.bone
                ),
            ));
        }
        curve_slots.push(CurveSlot {
            slot: c.slot,
            limb: c.limb.name().to_string(),
            role: c.role,
            bone: b,
            joint: c.joint,
            dof: c.dof,
            dof_index: c.dof_index,
            published_joint: c.published_joint,
            sign,
        });
    }
    Ok(Skeleton {
        name: s.name,
        frame: s.frame,
        rest_root_position: s.rest_root_position,
        dof_order: s.dof_order,
        bones,
        curve_slots,
    })
}

fn read_bone(b: &BoneDoc, i: usize, names: &[&str], dof_order: &[String]) -> DocResult<Bone> {
    let path = format!("$.skeleton.bones[{i}]");
    let at = |key: &str| format!("{path}.{key}");
    let mass = at_least(&at("mass"), b.mass, 0.0)?;
    let length = at_least(&at("length"), b.length, 0.0)?;
    if let Geometry::Capsule { radius, .. } = b.geometry {
        above(&at("geometry.radius"), radius, 0.0)?;
    }
    let joint = match &b.joint {
        None => None,
        Some(j) => Some(Joint {
            name: j.name.clone(),
            articulation: j.articulation.name().to_string(),
            anchor: j.anchor,
            lateral_sign: sign(&at("joint.lateral_sign"), j.lateral_sign)?,
            dofs: j
                .dofs
                .iter()
                .map(|d| Dof {
                    name: d.name.clone(),
                    index: d.index,
                    kind: d.kind.name().to_string(),
                    lower_deg: d.lower_deg,
                    upper_deg: d.upper_deg,
                    locked: d.locked,
                })
                .collect(),
        }),
    };
    // semantic checks: the first bone is the root, every other names an earlier bone (forward
    // kinematics walks parents first) and has a joint; DOF indices agree with dof_order
    let parent = match b.parent.as_deref() {
        None if i == 0 => None,
        Some(p) if i > 0 => match names[..i].iter().position(|n| *n == p) {
            Some(j) => Some(j),
            None => {
                return Err(DocError::new(
                    at("parent"),
                    format!("parent \"{p}\" is not a bone listed before \"{}\"", b.name),
                ))
            }
        },
        other => {
            return Err(DocError::new(
                at("parent"),
                format!(
                    "parent {other:?}: only the first bone is the root, every other names an \
                     existing bone"
                ),
            ))
        }
    };
    if (i == 0) != joint.is_none() {
        return Err(DocError::new(
            at("joint"),
            "the root bone has no joint, every other bone has one",
        ));
    }
    if let Some(j) = &joint {
        for (k, d) in j.dofs.iter().enumerate() {
            if dof_order.get(d.index) != Some(&d.name) {
                return Err(DocError::new(
                    format!("{path}.joint.dofs[{k}]"),
                    format!("index {} is not \"{}\" in dof_order", d.index, d.name),
                ));
            }
        }
        let flex = j.dofs.iter().filter(|d| d.kind == "flex").count();
        let abd = j.dofs.iter().filter(|d| d.kind == "abd").count();
        if flex > 1 || abd > 1 || (abd == 1 && (flex == 0 || j.dofs[0].kind != "flex")) {
            return Err(DocError::new(
                at("joint"),
                "a joint has at most one flex DOF, then at most one abd DOF",
            ));
        }
    }
    Ok(Bone {
        name: b.name.clone(),
        parent,
        part: b.part.name().to_string(),
        limb: b.limb.map(|l| l.name().to_string()),
        role: b.role.clone(),
        file_name: b.file_name.clone(),
        mass,
        length,
        axis: b.axis,
        rest_angle_deg: b.rest_angle_deg,
        rest_origin: b.rest_origin,
        geometry: b.geometry.clone(),
        joint,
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
