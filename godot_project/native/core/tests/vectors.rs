//! Replays every file of `tests/vectors/` (written by the Python reference) and compares the
//! whole expected document with what this runtime computes: the same keys and lengths, every
//! number within 1e-9, integers, strings and booleans exactly (numbers inside strings, the
//! piecewise curves, within 1e-9). A vector file of an unknown kind, or one this test does not
//! replay, fails — so a change to the vectors that the port does not follow fails here.
//! Runtime scenarios run twice: with the compiled (fast) curves and with the reference ASTs.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use muybridge_core::curves::{new_cache, GaitCurves, GROUP_SLOTS};
use muybridge_core::kgts::{Event, Input, Kgts};
use muybridge_core::library::{Library, Settings, LIMBS, SLOTS};
use muybridge_core::plan::Plan;
use muybridge_core::planting::Planter;
use muybridge_core::pose::Rig;
use muybridge_core::terrain::{Ground, Terrain};
use muybridge_core::transition::{transition_curves, transition_stages};
use serde_json::{json, Value};

const TOL: f64 = 1e-9;

fn vectors_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../tests/vectors")
}

fn read(path: &Path) -> Value {
    muybridge_core::load_json_file(path).unwrap_or_else(|e| panic!("{e}"))
}

fn is_number_token(s: &str) -> Option<f64> {
    s.parse::<f64>().ok().filter(|x| x.is_finite())
}

/// Compares `actual` with `expected`; returns the mismatches (path: what).
fn compare(actual: &Value, expected: &Value, path: &str, out: &mut Vec<String>) {
    if out.len() > 20 {
        return;
    }
    match (actual, expected) {
        (Value::Object(a), Value::Object(e)) => {
            let mut ak: Vec<&String> = a.keys().collect();
            let mut ek: Vec<&String> = e.keys().collect();
            ak.sort();
            ek.sort();
            if ak != ek {
                out.push(format!("{path}: keys {ak:?}, expected {ek:?}"));
                return;
            }
            for (k, ev) in e {
                compare(&a[k], ev, &format!("{path}.{k}"), out);
            }
        }
        (Value::Array(a), Value::Array(e)) => {
            if a.len() != e.len() {
                out.push(format!("{path}: {} items, expected {}", a.len(), e.len()));
                return;
            }
            for (i, (av, ev)) in a.iter().zip(e).enumerate() {
                compare(av, ev, &format!("{path}[{i}]"), out);
            }
        }
        (Value::Number(a), Value::Number(e)) => {
            if e.is_i64() || e.is_u64() {
                // a count: exactly, and written as a whole number
                let same = (a.is_i64() || a.is_u64()) && a.as_f64() == e.as_f64();
                if !same {
                    out.push(format!("{path}: {a}, expected the integer {e}"));
                }
            } else {
                let (x, y) = (a.as_f64().unwrap(), e.as_f64().unwrap());
                // NaN must fail too, so ask for "within" rather than "beyond"
                let within = (x - y).abs() <= TOL;
                if !within {
                    out.push(format!("{path}: {x}, expected {y} (diff {:e})", x - y));
                }
            }
        }
        (Value::String(a), Value::String(e)) => {
            let at: Vec<&str> = a.split_whitespace().collect();
            let et: Vec<&str> = e.split_whitespace().collect();
            let same = at.len() == et.len()
                && at.iter().zip(&et).all(|(x, y)| {
                    match (is_number_token(x), is_number_token(y)) {
                        (Some(u), Some(v)) => (u - v).abs() <= TOL,
                        _ => x == y,
                    }
                });
            if !same {
                out.push(format!("{path}: {a:?}, expected {e:?}"));
            }
        }
        (a, e) => {
            if a != e {
                out.push(format!("{path}: {a}, expected {e}"));
            }
        }
    }
}

fn assert_same(actual: &Value, expected: &Value, what: &str) {
    let mut out = Vec::new();
    compare(actual, expected, "$", &mut out);
    assert!(
        out.is_empty(),
        "{what}: mismatches:\n  {}",
        out.join("\n  ")
    );
}

struct Vector {
    name: String,
    doc: Value,
    lib: Arc<Library>,
}

fn vector(name: &str) -> Vector {
    let dir = vectors_dir();
    let doc = read(&dir.join(name));
    assert_eq!(doc["format"], "muybridge-kgts-vectors", "{name}");
    assert_eq!(doc["format_version"], 1, "{name}");
    let lib_name = doc["input"]["library"].as_str().expect("input.library");
    let lib = Library::load(&dir.join(lib_name)).unwrap_or_else(|e| panic!("{e}"));
    Vector {
        name: name.to_string(),
        doc,
        lib: Arc::new(lib),
    }
}

fn expected_keys(doc: &Value) -> Vec<String> {
    doc["expected"]
        .as_object()
        .map(|m| m.keys().cloned().collect())
        .unwrap_or_default()
}

fn gait_name(lib: &Library, g: usize) -> String {
    lib.gait(g).name.clone()
}

fn limbs_json(v: [f64; 4]) -> Value {
    let mut m = serde_json::Map::new();
    for (i, l) in LIMBS.iter().enumerate() {
        m.insert(l.to_string(), v[i].into());
    }
    Value::Object(m)
}

// ---------------------------------------------------------------------------- kinds

fn replay_tables(v: &Vector) {
    let lib = &v.lib;
    let e = &v.doc["expected"];
    let per = lib.settings.stages_per_cycle;
    let stages: Vec<Value> = e["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|row| {
            let (c, t) = (&row["current"], &row["target"]);
            let s = transition_stages(c.as_f64().unwrap(), t.as_f64().unwrap(), per);
            json!({"current": c, "target": t, "stages": s})
        })
        .collect();
    let mut eq = lib.settings.clone();
    eq.stride_frequency = muybridge_core::library::StrideRule::Eq44;
    let rows: Vec<Value> = e["froude"]
        .as_array()
        .unwrap()
        .iter()
        .map(|row| {
            let fr = row["froude"].as_f64().unwrap();
            let g = lib.gait_for_froude(fr);
            let gait = lib.gait(g);
            let mut duty = [0.0; 4];
            for (i, d) in duty.iter_mut().enumerate() {
                *d = gait.duty(i, fr);
            }
            let mut sliders = serde_json::Map::new();
            for (gi, other) in lib.gaits.iter().enumerate() {
                sliders.insert(
                    other.name.clone(),
                    lib.clamp_slider(&lib.settings, Some(gi), fr).into(),
                );
            }
            json!({
                "froude": row["froude"], "gait": gait.name, "velocity": lib.velocity(fr),
                "stride_length": gait.stride_length_at(fr),
                "stride_frequency_no_slip": lib.stride_frequency(
                    muybridge_core::library::StrideRule::NoSlip, g, fr),
                "stride_frequency_eq_4_4": lib.stride_frequency(eq.stride_frequency, g, fr),
                "duty": limbs_json(duty),
                "slider_automatic": lib.clamp_slider(&lib.settings, None, fr),
                "slider_gait": sliders,
            })
        })
        .collect();
    assert_same(&json!({"stages": stages, "froude": rows}), e, &v.name);
}

fn replay_curves(v: &Vector) {
    let lib = &v.lib;
    let input = &v.doc["input"];
    let ts: Vec<f64> = input["t"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let frs: Vec<f64> = input["froude"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let slots: Vec<&str> = input["slots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert_eq!(slots, SLOTS, "{}: input.slots", v.name);
    for exact in [true, false] {
        let gaits: Vec<Value> = lib
            .gaits
            .iter()
            .enumerate()
            .map(|(gi, g)| {
                let adjuster: Vec<Value> = if g.adjuster_source.is_none() {
                    vec![]
                } else {
                    frs.iter()
                        .map(|&fr| {
                            json!(ts
                                .iter()
                                .map(|&t| (0..21)
                                    .map(|s| g.adjuster.slot(s).eval(t, fr))
                                    .collect::<Vec<_>>())
                                .collect::<Vec<_>>())
                        })
                        .collect()
                };
                let adjusted: Vec<Value> = frs
                    .iter()
                    .map(|&fr| {
                        let c = GaitCurves::new(lib, gi, fr);
                        json!(ts
                            .iter()
                            .map(|&t| {
                                let mut out = [0.0; 21];
                                for group in 0..GROUP_SLOTS.len() {
                                    c.eval_group(lib, group, t, exact, &mut out);
                                }
                                out.to_vec()
                            })
                            .collect::<Vec<_>>())
                    })
                    .collect();
                json!({"gait": g.name, "adjuster": adjuster, "adjusted": adjusted})
            })
            .collect();
        assert_same(
            &json!({"gaits": gaits}),
            &v.doc["expected"],
            &format!("{} (exact {exact})", v.name),
        );
    }
}

fn replay_transition_curves(v: &Vector) {
    let lib = &v.lib;
    let input = &v.doc["input"];
    let samples = input["samples"].as_u64().unwrap() as usize;
    let us: Vec<f64> = input["u"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let cases: Vec<Value> = v.doc["expected"]["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|case| {
            let a = lib
                .gait_index(case["from"]["gait"].as_str().unwrap())
                .unwrap();
            let b = lib
                .gait_index(case["to"]["gait"].as_str().unwrap())
                .unwrap();
            let fa = case["from"]["froude"].as_f64().unwrap();
            let fb = case["to"]["froude"].as_f64().unwrap();
            let curves = transition_curves(lib.gait(a), fa, lib.gait(b), fb, samples);
            let out: Vec<Value> = curves
                .iter()
                .zip(SLOTS)
                .map(|(c, slot)| {
                    json!({"slot": slot, "piecewise": c.to_text(),
                           "values": us.iter().map(|&u| c.eval(u)).collect::<Vec<_>>()})
                })
                .collect();
            json!({"from": case["from"], "to": case["to"], "curves": out})
        })
        .collect();
    assert_same(&json!({"cases": cases}), &v.doc["expected"], &v.name);
}

fn sample_times(v: &Vector) -> Vec<f64> {
    let times: Vec<f64> = v.doc["input"]["sample_times"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        times.windows(2).all(|w| w[0] <= w[1]),
        "{}: sample times ascend",
        v.name
    );
    times
}

/// Frames at `times`, each with its planted pose (vectors README "planted").
fn sample(k: &mut Kgts, times: &[f64], ground: Ground) -> Vec<Value> {
    let lib = k.library().clone();
    let rig = Rig::new(&lib.skeleton);
    let mut planter = Planter::new(&lib.skeleton);
    planter.set_ground(ground);
    times
        .iter()
        .map(|&t| {
            k.advance_to(t).unwrap();
            let f = k.frame();
            let mut q = rig.joint_offsets(&f.angles);
            let p = planter.pose(k, &f, &lib.settings.planting, &mut q);
            let mut doc = f.to_json(&lib);
            doc["planted"] = p.to_json(&q);
            doc
        })
        .collect()
}

fn replay_plan(v: &Vector) {
    let lib = &v.lib;
    let plan = Plan::from_value(&v.doc, &v.name, lib, None).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        plan.steps.len(),
        v.doc["input"]["plan"].as_array().unwrap().len()
    );
    let times = sample_times(v);
    for exact in [false, true] {
        let mut k =
            Kgts::with_plan(lib.clone(), lib.settings.clone(), plan.clone(), new_cache()).unwrap();
        k.set_exact(exact);
        let frames = sample(&mut k, &times, Ground::Flat);
        // run on to the plan's end
        let mut t = k.time();
        while k.plan_progress().unwrap().1.is_none() {
            t += 0.05;
            k.advance_to(t).unwrap();
            assert!(t < 1e4, "the plan never ends");
        }
        let end_cycle = k.plan_progress().unwrap().1.unwrap();
        let end_sigma = lib.settings.stages_per_cycle * end_cycle as f64;
        let transitions: Vec<Value> = k
            .changes()
            .iter()
            .filter(|c| c.kind == muybridge_core::kgts::ChangeKind::Transition)
            .map(|c| {
                json!({"from": gait_name(lib, c.from.0), "to": gait_name(lib, c.to.0),
                       "cycle": c.cycle, "stages": limbs_json(c.stages)})
            })
            .collect();
        let actual = json!({
            "end_sigma": end_sigma, "end_time": k.time_of(end_sigma),
            "transitions": transitions,
            "changes": k.changes().iter().map(|c| c.to_json(lib)).collect::<Vec<_>>(),
            "frames": frames,
        });
        assert_same(
            &actual,
            &v.doc["expected"],
            &format!("{} (exact {exact})", v.name),
        );
    }
}

fn replay_events(v: &Vector) {
    let lib = &v.lib;
    let input = &v.doc["input"];
    let settings = Settings::from_value(&input["settings"], "$.input.settings")
        .unwrap_or_else(|e| panic!("{}: input.settings: {e}", v.name));
    let froude = input["froude"].as_f64().unwrap();
    let times = sample_times(v);
    // the open-ground vector names its terrain (tests/vectors/inputs/)
    let ground = match input.get("terrain") {
        Some(name) => {
            let path = vectors_dir().join(name.as_str().unwrap());
            Ground::Terrain(Arc::new(
                Terrain::load(&path).unwrap_or_else(|e| panic!("{e}")),
            ))
        }
        None => Ground::Flat,
    };
    for exact in [false, true] {
        let mut k = Kgts::new(lib.clone(), settings.clone(), froude, None, new_cache()).unwrap();
        k.set_exact(exact);
        for e in input["events"].as_array().unwrap() {
            let gait = e
                .get("gait")
                .map(|g| lib.gait_index(g.as_str().unwrap()).expect("a library gait"));
            let fr = e.get("froude").map(|f| f.as_f64().unwrap());
            let input = match e["type"].as_str().unwrap() {
                "froude" => Input::Froude(fr.unwrap()),
                "press" => Input::Press,
                "select" => Input::Select(gait.unwrap()),
                "slider" => Input::Slider(gait.unwrap(), fr.unwrap()),
                "steer" => Input::Steer(e["steer"].as_f64().unwrap()),
                other => panic!("{}: unknown event type {other}", v.name),
            };
            k.push(Event {
                time: e["time"].as_f64().unwrap(),
                input,
            })
            .unwrap();
        }
        let frames = sample(&mut k, &times, ground.clone());
        let actual = json!({
            "changes": k.changes().iter().map(|c| c.to_json(lib)).collect::<Vec<_>>(),
            "frames": frames,
        });
        assert_same(
            &actual,
            &v.doc["expected"],
            &format!("{} (exact {exact})", v.name),
        );
    }
}

/// Every vector file, dispatched by its kind.
#[test]
fn every_vector_file_is_replayed() {
    let dir = vectors_dir();
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".json"))
        .collect();
    names.sort();
    let mut kinds = Vec::new();
    for name in &names {
        let doc = read(&dir.join(name));
        if doc["format"] == "muybridge-gait-library" {
            Library::load(&dir.join(name)).unwrap_or_else(|e| panic!("{e}"));
            continue;
        }
        if doc["format"] == "muybridge-reject-vectors" {
            continue; // hand-written malformed inputs: tests/library.rs replays them
        }
        let kind = doc["kind"].as_str().unwrap_or("<none>").to_string();
        let v = vector(name);
        let keys = expected_keys(&v.doc);
        match kind.as_str() {
            "tables" => replay_tables(&v),
            "curves" => replay_curves(&v),
            "transition_curves" => replay_transition_curves(&v),
            "plan" => replay_plan(&v),
            "events" => replay_events(&v),
            other => panic!("{name}: vector kind {other:?} is not replayed by the Rust tests"),
        }
        kinds.push((name.clone(), kind, keys.len()));
    }
    // the README's table: five kinds, seven vector files
    let mut seen: Vec<&str> = kinds.iter().map(|(_, k, _)| k.as_str()).collect();
    seen.sort();
    seen.dedup();
    assert_eq!(
        seen,
        ["curves", "events", "plan", "tables", "transition_curves"],
        "{kinds:?}"
    );
    assert!(kinds.len() >= 8, "{kinds:?}");
    assert!(
        kinds.iter().any(|(n, _, _)| n == "kgts-terrain.json"),
        "the open-ground vector is replayed: {kinds:?}"
    );
}
