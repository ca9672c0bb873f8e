//! Reading the gait library: a good one loads with the thesis tables; a broken one is refused
//! with a message naming the place inside the document (paths written by hand here).

use std::path::{Path, PathBuf};

use muybridge_core::library::{Library, Mode, StrideRule, LIMBS, SLOTS};
use serde_json::Value;

fn vectors_library() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../tests/vectors/gait-library.json")
}

fn doc() -> Value {
    muybridge_core::load_json_file(&vectors_library()).unwrap()
}

/// The error of a library edited by `edit`.
fn error_of(edit: impl FnOnce(&mut Value)) -> String {
    let mut d = doc();
    edit(&mut d);
    match Library::from_value(&d, "lib.json") {
        Ok(_) => panic!("the edited library loaded"),
        Err(e) => e.to_string(),
    }
}

fn starts(err: &str, prefix: &str) {
    assert!(
        err.starts_with(prefix),
        "{err}\n  does not start with\n{prefix}"
    );
    assert!(
        err.ends_with("(hint: regenerate it with `muybridge export godot`)"),
        "{err}"
    );
}

#[test]
fn the_vectors_library_loads_with_the_thesis_tables() {
    let lib = Library::load(&vectors_library()).unwrap();
    let names: Vec<&str> = lib.gaits.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, ["walk", "trot", "canter", "gallop"]);
    // Table B.3
    let offsets: Vec<[f64; 4]> = lib.gaits.iter().map(|g| g.offsets).collect();
    assert_eq!(
        offsets,
        [
            [0.0, 50.0, 75.0, 25.0],
            [0.0, 49.0, 55.0, 6.0],
            [0.0, 80.0, 80.0, 50.0],
            [0.0, 10.0, 50.0, 60.0]
        ]
    );
    // Table 4.1 as read: lower < Fr <= upper
    assert_eq!(lib.gait_for_froude(1.5), 0);
    assert_eq!(lib.gait_for_froude(1.505), 1);
    assert_eq!(lib.gait_for_froude(0.01), 0);
    assert_eq!(lib.gait_for_froude(9.0), 3);
    // eq 4.2 by hand: sqrt(2 * 9.81 * 1.2452447129066007)
    assert!((lib.velocity(2.0) - 4.942_843_439_481_723).abs() < 1e-12);
    assert_eq!(lib.settings.mode, Mode::Automatic);
    assert_eq!(lib.settings.stride_frequency, StrideRule::NoSlip);
    assert_eq!(lib.skeleton.bones.len(), 27);
    assert_eq!(lib.skeleton.curve_slots.len(), SLOTS.len());
    assert_eq!(LIMBS, ["FL", "FR", "HL", "HR"]);
    // the trot adjuster (tests/vectors/inputs/trot.adjuster.gait), scapula:
    // Fr*1.5*sin(1*2*PI*t)+0.25*sin(3*2*PI*t) at t = 0.25, Fr = 2: 3 - 0.25
    let trot = &lib.gaits[1];
    let a = trot.adjuster.slot(0).eval(0.25, 2.0);
    assert!((a - 2.75).abs() < 1e-12, "{a}");
}

#[test]
fn a_newer_format_version_is_named() {
    let e = error_of(|d| d["format_version"] = 3.into());
    starts(
        &e,
        "lib.json: $.format_version: 3 is not 2 (this reader understands version 2)",
    );
}

#[test]
fn a_version_1_library_is_refused_with_what_it_lacks() {
    let e = error_of(|d| d["format_version"] = 1.into());
    starts(
        &e,
        "lib.json: $.format_version: 1 is not 2 (this reader understands version 2; version \
         1 has no trunk curves or planting settings)",
    );
}

#[test]
fn not_a_library() {
    let e = error_of(|d| d["format"] = "muybridge-gait".into());
    starts(
        &e,
        "lib.json: $.format: \"muybridge-gait\" is not one of \"muybridge-gait-library\"",
    );
    let e = error_of(|d| *d = Value::Array(vec![]));
    starts(
        &e,
        "lib.json: $: invalid type: sequence, expected struct LibraryDoc",
    );
}

#[test]
fn wrong_types_and_missing_fields_name_their_path() {
    let e = error_of(|d| d["gaits"]["trot"]["kinematics"]["froude"][3] = "x".into());
    starts(
        &e,
        "lib.json: $.gaits.trot.kinematics.froude[3]: invalid type: string \"x\", expected f64",
    );
    let e = error_of(|d| {
        d["gaits"]["canter"]["power_laws"]
            .as_object_mut()
            .unwrap()
            .remove("duty_factor_hind");
    });
    starts(
        &e,
        "lib.json: $.gaits.canter.power_laws: missing field `duty_factor_hind`",
    );
    let e = error_of(|d| d["kgts"]["mode"] = "cruise".into());
    starts(
        &e,
        "lib.json: $.kgts.mode: \"cruise\" is not one of \"automatic\", \"manual\"",
    );
    let e = error_of(|d| d["gaits"]["walk"]["bogus"] = 1.into());
    starts(
        &e,
        "lib.json: $.gaits.walk: unknown field `bogus`, expected one of `symmetry`",
    );
    let e = error_of(|d| d["gaits"]["walk"]["phase_offsets_percent"]["HL"] = 100.0.into());
    starts(
        &e,
        "lib.json: $.gaits.walk.phase_offsets_percent.HL: 100 must be below 100",
    );
    let e = error_of(|d| d["hip_height"] = 0.0.into());
    starts(&e, "lib.json: $.hip_height: 0 must be above 0");
    let e = error_of(|d| d["kgts"]["transition_samples"] = 2.into());
    starts(
        &e,
        "lib.json: $.kgts.transition_samples: 2 must be at least 3",
    );
}

#[test]
fn expression_asts_are_checked_node_by_node() {
    let path = "/gaits/trot/adjuster/block/curves/0/ast";
    let e = error_of(|d| *d.pointer_mut(path).unwrap() = serde_json::json!({"type": "pow"}));
    starts(
        &e,
        "lib.json: $.gaits.trot.adjuster.block.curves[0].ast.type: \"pow\" is not one of",
    );
    let e = error_of(|d| {
        *d.pointer_mut(path).unwrap() = serde_json::json!({"type": "var", "name": "x"})
    });
    starts(
        &e,
        "lib.json: $.gaits.trot.adjuster.block.curves[0].ast.name: \"x\" is not one of \"t\", \"Fr\"",
    );
    // a GAIT curve may not use Fr
    let e = error_of(|d| {
        *d.pointer_mut("/gaits/walk/motion/block/curves/2/ast")
            .unwrap() = serde_json::json!({"type": "var", "name": "Fr"})
    });
    starts(
        &e,
        "lib.json: $.gaits.walk.motion.block.curves[2].ast.name: \"Fr\" is not one of \"t\"",
    );
    let e = error_of(|d| {
        *d.pointer_mut(path).unwrap() =
            serde_json::json!({"type": "add", "args": [{"type": "num", "value": 1}], "ops": []})
    });
    starts(
        &e,
        "lib.json: $.gaits.trot.adjuster.block.curves[0].ast.args: has 1 items, needs at least 2",
    );
}

#[test]
fn semantic_checks() {
    // expression text and AST must agree (export/library.py via gaitfile)
    let e = error_of(|d| {
        *d.pointer_mut("/gaits/trot/adjuster/block/curves/0/expression")
            .unwrap() = "Fr*1.5*sin(1*2*PI*t)+0.26*sin(3*2*PI*t)".into()
    });
    starts(
        &e,
        "lib.json: $.gaits.trot.adjuster.block.curves[0]: (scapula): 'expression' and 'ast' disagree",
    );
    let e = error_of(|d| {
        *d.pointer_mut("/gaits/trot/motion/block/curves/1/name")
            .unwrap() = "femur".into()
    });
    starts(
        &e,
        "lib.json: $.gaits.trot.motion.block.curves[1].name: expected the curve named \"humerus\"",
    );
    let e = error_of(|d| {
        let k = d.pointer_mut("/gaits/trot/kinematics/froude").unwrap();
        k[4] = k[3].clone();
    });
    starts(
        &e,
        "lib.json: $.gaits.trot.kinematics.froude[4]: 1.8 is not above 1.8: the table must ascend",
    );
    let e = error_of(|d| {
        d.pointer_mut("/gaits/trot/kinematics/stride_frequency")
            .unwrap()
            .as_array_mut()
            .unwrap()
            .pop();
    });
    starts(
        &e,
        "lib.json: $.gaits.trot.kinematics.stride_frequency: has 10 values for 11 Froude numbers",
    );
    let e = error_of(|d| d["gait_order"] = serde_json::json!(["trot", "walk", "canter", "gallop"]));
    starts(&e, "lib.json: $.gait_order: [\"trot\", \"walk\", \"canter\", \"gallop\"] does not list the gaits");
    let e = error_of(|d| *d.pointer_mut("/skeleton/curve_slots/3/dof_index").unwrap() = 12.into());
    starts(
        &e,
        "lib.json: $.skeleton.curve_slots[3]: dof_index 12 is not \"FL_carpus.flex\"",
    );
    let e = error_of(|d| *d.pointer_mut("/skeleton/bones/5/parent").unwrap() = "FL_hoof".into());
    starts(
        &e,
        "lib.json: $.skeleton.bones[5].parent: parent \"FL_hoof\" is not a bone listed before \"FL_scapula\"",
    );
    let e = error_of(|d| {
        *d.pointer_mut("/kgts/froude_min").unwrap() = 5.0.into();
    });
    starts(
        &e,
        "lib.json: $.kgts: froude_min 5 must be below froude_max 4.5",
    );
}

#[test]
fn a_curve_that_is_not_finite_is_refused() {
    // 1/(Fr-2) is infinite at Fr = 2, inside the trot slider [1.51, 2.5] only if sampled;
    // 1/(t-0.5) is infinite at t = 0.5, a transition sample phase
    let e = error_of(|d| {
        let c = d
            .pointer_mut("/gaits/trot/adjuster/block/curves/0")
            .unwrap();
        c["expression"] = "1/(t-0.5)".into();
        c["ast"] = serde_json::json!({"type": "mul", "ops": ["/"], "args": [
            {"type": "num", "value": 1.0},
            {"type": "add", "ops": ["-"], "args": [{"type": "var", "name": "t"},
                                                  {"type": "num", "value": 0.5}]}]});
        c["sinusoids"] = Value::Null;
    });
    starts(
        &e,
        "lib.json: $.gaits.trot.adjuster.block.curves[0]: (scapula) is inf at t = 0.5",
    );
}

#[test]
fn file_errors() {
    let e = Library::load(Path::new("/nonexistent/lib.json")).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("/nonexistent/lib.json: cannot read"),
        "{e}"
    );
    let e = Library::from_json_str("{\n\"format\": \"muybridge-gait-library\",\n", "cut.json")
        .unwrap_err();
    assert_eq!(e.line, Some(3));
    assert!(e.to_string().starts_with("cut.json:3: invalid JSON"), "{e}");
}

/// RFC 6902 add / remove / replace / copy, what tests/vectors/library-reject.json uses.
fn apply_patch(doc: &mut Value, patch: &[Value]) {
    for op in patch {
        let kind = op["op"].as_str().unwrap();
        let path = op["path"].as_str().unwrap();
        let value = if kind == "copy" {
            doc.pointer(op["from"].as_str().unwrap()).unwrap().clone()
        } else {
            op.get("value").cloned().unwrap_or(Value::Null)
        };
        if path.is_empty() {
            *doc = value;
            continue;
        }
        let (parent, key) = path.rsplit_once('/').unwrap();
        let key = key.replace("~1", "/").replace("~0", "~");
        match doc.pointer_mut(parent).unwrap() {
            Value::Array(items) => {
                let k = if key == "-" {
                    items.len()
                } else {
                    key.parse().unwrap()
                };
                match kind {
                    "remove" => {
                        items.remove(k);
                    }
                    "replace" => items[k] = value,
                    _ => items.insert(k, value),
                }
            }
            Value::Object(map) => {
                if kind == "remove" {
                    map.remove(&key);
                } else {
                    map.insert(key, value);
                }
            }
            other => panic!("{path}: cannot patch inside {other}"),
        }
    }
}

#[test]
fn the_shared_reject_vectors_are_refused_at_their_place() {
    let vectors = vectors_library().with_file_name("library-reject.json");
    let reject = muybridge_core::load_json_file(&vectors).unwrap();
    let cases = reject["cases"].as_array().unwrap();
    assert!(cases.len() >= 20);
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let mut d = doc();
        apply_patch(&mut d, case["patch"].as_array().unwrap());
        let err = match Library::from_value(&d, "lib.json") {
            Ok(_) => panic!("{name}: the library loaded"),
            Err(e) => e.to_string(),
        };
        let message = err.strip_prefix("lib.json: ").unwrap();
        let place: String = message
            .chars()
            .take_while(|c| *c != ':' && *c != ' ')
            .collect();
        assert_eq!(place, case["where"].as_str().unwrap(), "{name}: {message}");
        let phrases = reject["classes"][case["class"].as_str().unwrap()]["rust"]
            .as_array()
            .unwrap();
        assert!(
            phrases
                .iter()
                .any(|p| message.contains(p.as_str().unwrap())),
            "{name}: {message} has none of {phrases:?}"
        );
    }
}

#[test]
fn objects_are_objects_and_nullable_fields_are_still_required() {
    // serde's own value reader would take an object's fields as an array, in order
    let e = error_of(|d| d["gaits"]["walk"]["froude"] = serde_json::json!([0.0, 1.5]));
    starts(
        &e,
        "lib.json: $.gaits.walk.froude: invalid type: sequence, expected struct FroudeRange",
    );
    let e = error_of(|d| {
        d["skeleton"]["bones"][0]["geometry"] =
            serde_json::json!(["box", [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    });
    starts(
        &e,
        "lib.json: $.skeleton.bones[0].geometry: invalid type: sequence, expected an object",
    );
    let e = error_of(|d| d["skeleton"]["bones"][0]["geometry"]["extra"] = 1.into());
    starts(
        &e,
        "lib.json: $.skeleton.bones[0].geometry: unknown field `extra`",
    );
    // null where the schema allows it, but present
    let e = error_of(|d| {
        d["gaits"]["trot"]["adjuster"]
            .as_object_mut()
            .unwrap()
            .remove("source");
    });
    starts(
        &e,
        "lib.json: $.gaits.trot.adjuster: missing field `source`",
    );
    let mut d = doc();
    d["gaits"]["trot"]["adjuster"]["source"] = Value::Null;
    let lib = Library::from_value(&d, "lib.json").unwrap();
    assert_eq!(lib.gaits[1].adjuster_source, None);
    // the optional blocks read as their defaults
    let mut d = doc();
    let kgts = d["kgts"].as_object_mut().unwrap();
    kgts.remove("steering");
    kgts["planting"].as_object_mut().unwrap().remove("arc");
    let lib = Library::from_value(&d, "lib.json").unwrap();
    assert_eq!(lib.settings.steering, Default::default());
    assert_eq!(lib.settings.planting.arc, 0.0);
    // a count is a JSON integer
    let e = error_of(|d| d["kgts"]["planting"]["iterations"] = 4.5.into());
    starts(
        &e,
        "lib.json: $.kgts.planting.iterations: invalid type: floating point `4.5`, expected usize",
    );
}
