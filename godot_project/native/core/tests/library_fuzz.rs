//! Seeded malformed libraries (the vectors library, mutated) never panic the reader: each one
//! loads or is refused with one line naming the file. Half the cases edit the text's bytes
//! (mostly invalid JSON), half the parsed document (a node replaced, removed or added: what
//! reaches the typed reader). `FUZZ_CASES=10000 cargo test --release --test library_fuzz`
//! runs more than the default.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use muybridge_core::library::Library;
use serde_json::{json, Map, Value};

/// xorshift64*: a fixed sequence for a seed, no dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// A value of a random kind, some of them what a schema forbids or a reader may choke on.
fn odd_value(rng: &mut Rng) -> Value {
    match rng.below(12) {
        0 => Value::Null,
        1 => json!(true),
        2 => json!(-1),
        3 => json!(0),
        4 => json!(4.5),
        5 => json!(1e308),
        6 => json!("x"),
        7 => json!([]),
        8 => json!({}),
        9 => json!([1.0, 2.0]),
        10 => json!({"type": "num", "value": 1}),
        _ => {
            // deep nesting
            let mut v = json!(1);
            for _ in 0..200 {
                v = json!([v]);
            }
            v
        }
    }
}

/// Edits a random container: walks down from the root (as a JSON pointer), then removes,
/// replaces or adds one entry there.
fn mutate_doc(doc: &mut Value, rng: &mut Rng) {
    let mut pointer = String::new();
    let mut node = &*doc;
    for _ in 0..1 + rng.below(8) {
        let (key, next) = match node {
            Value::Object(map) if !map.is_empty() => {
                let (k, v) = map.iter().nth(rng.below(map.len())).unwrap();
                (k.replace('~', "~0").replace('/', "~1"), v)
            }
            Value::Array(items) if !items.is_empty() => {
                let i = rng.below(items.len());
                (i.to_string(), &items[i])
            }
            _ => break,
        };
        if !(next.is_object() || next.is_array()) {
            break;
        }
        pointer = format!("{pointer}/{key}");
        node = next;
    }
    match doc.pointer_mut(&pointer).unwrap() {
        Value::Object(map) => edit_map(map, rng),
        Value::Array(items) => match rng.below(3) {
            0 if !items.is_empty() => {
                let i = rng.below(items.len());
                items.remove(i);
            }
            2 if !items.is_empty() => {
                let i = rng.below(items.len());
                items[i] = odd_value(rng);
            }
            _ => items.push(odd_value(rng)),
        },
        _ => {}
    }
}

fn edit_map(map: &mut Map<String, Value>, rng: &mut Rng) {
    let key = map.keys().nth(rng.below(map.len())).cloned();
    match (rng.below(3), key) {
        (0, Some(k)) => {
            map.remove(&k);
        }
        (1, _) | (_, None) => {
            map.insert("bogus".into(), odd_value(rng));
        }
        (_, Some(k)) => {
            map.insert(k, odd_value(rng));
        }
    }
}

fn mutate_text(text: &str, rng: &mut Rng) -> String {
    let mut b = text.as_bytes().to_vec();
    for _ in 0..1 + rng.below(4) {
        let i = rng.below(b.len());
        match rng.below(4) {
            0 => {
                let tokens = b"{}[],:\"0-e.9 \\";
                b[i] = tokens[rng.below(tokens.len())];
            }
            1 => {
                b.remove(i);
            }
            2 => {
                let j = (i + rng.below(64)).min(b.len());
                let span = b[i..j].to_vec();
                b.splice(i..i, span);
            }
            _ => b[i] = rng.next() as u8,
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

#[test]
fn malformed_libraries_are_refused_in_one_line_never_by_a_panic() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../tests/vectors/gait-library.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let doc: Value = serde_json::from_str(&text).unwrap();
    let cases: usize = std::env::var("FUZZ_CASES").map_or(200, |n| n.parse().unwrap());
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (mut refused, mut loaded) = (0, 0);
    for case in 0..cases {
        let result = if case % 2 == 0 {
            let t = mutate_text(&text, &mut rng);
            catch_unwind(|| Library::from_json_str(&t, "lib.json").map(|_| ()))
        } else {
            let mut d = doc.clone();
            for _ in 0..1 + rng.below(3) {
                mutate_doc(&mut d, &mut rng);
            }
            catch_unwind(AssertUnwindSafe(|| {
                Library::from_value(&d, "lib.json").map(|_| ())
            }))
        };
        match result {
            Err(_) => panic!("case {case}: the reader panicked"),
            Ok(Ok(())) => loaded += 1,
            Ok(Err(e)) => {
                let m = e.to_string();
                assert!(m.starts_with("lib.json"), "case {case}: {m}");
                assert!(!m.contains('\n'), "case {case}: more than one line: {m}");
                refused += 1;
            }
        }
    }
    eprintln!("{cases} mutated libraries: {refused} refused, {loaded} loaded");
    assert!(refused > cases / 2, "{refused} of {cases} refused");
}
