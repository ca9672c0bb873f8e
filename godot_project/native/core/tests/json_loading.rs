//! The places in these documents were counted by hand, not taken from the parser.

use std::io::Write;

use muybridge_core::{load_json_file, parse_json, LoadError, VERSION};

#[test]
fn version_is_the_crate_version() {
    assert_eq!(VERSION, "0.1.0");
}

#[test]
fn parses_a_valid_document() {
    let v = parse_json(
        r#"{"gaits": ["walk", "trot"], "froude": [0.1, 0.5]}"#,
        "lib.json",
    )
    .unwrap();
    assert_eq!(v["gaits"][1], "trot");
    assert_eq!(v["froude"][0].as_f64(), Some(0.1));
}

#[test]
fn a_missing_comma_is_reported_on_its_line() {
    // line 3 lacks the comma after "walk"; the parser notices at the next token, on line 4.
    let text = "{\n  \"gaits\": [\n    \"walk\"\n    \"trot\"\n  ]\n}\n";
    let err = parse_json(text, "lib.json").unwrap_err();
    assert_eq!(err.line, Some(4));
    assert_eq!(err.column, Some(5));
    assert_eq!(err.file, "lib.json");
    let shown = err.to_string();
    assert!(
        shown.starts_with("lib.json:4: invalid JSON: expected `,` or `]`"),
        "{shown}"
    );
    assert!(
        !shown.contains("column"),
        "place is printed once, in front: {shown}"
    );
}

#[test]
fn a_truncated_document_hints_at_the_unclosed_bracket() {
    let err = parse_json("{\n  \"a\": [1, 2\n", "cut.json").unwrap_err();
    assert_eq!(err.line, Some(3));
    assert!(err.hint.as_deref().unwrap().contains("not closed"));
    assert!(err
        .to_string()
        .ends_with("(hint: the file ends early: a bracket or quote is not closed)"));
}

#[test]
fn a_missing_file_names_the_file_and_has_no_line() {
    let err = load_json_file(std::path::Path::new("/nonexistent/muybridge/lib.json")).unwrap_err();
    assert_eq!(err.line, None);
    let shown = err.to_string();
    assert!(
        shown.starts_with("/nonexistent/muybridge/lib.json: cannot read:"),
        "{shown}"
    );
    assert!(shown.contains("(hint: check the path"), "{shown}");
}

#[test]
fn loads_a_file_from_disk() {
    let dir = std::env::temp_dir().join(format!("muybridge-core-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("ok.json");
    std::fs::File::create(&path)
        .unwrap()
        .write_all(b"[1, 2, 3]")
        .unwrap();
    let v = load_json_file(&path).unwrap();
    assert_eq!(v.as_array().unwrap().len(), 3);
    let bad = dir.join("bad.json");
    std::fs::write(&bad, b"\xff\xfe").unwrap();
    let err = load_json_file(&bad).unwrap_err();
    assert!(err.to_string().contains("must be UTF-8"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn display_matches_the_python_error_format() {
    let e = LoadError::new("f.json", "bad").at(7, 2).with_hint("fix it");
    assert_eq!(e.to_string(), "f.json:7: bad (hint: fix it)");
    assert_eq!(LoadError::new("f.json", "bad").to_string(), "f.json: bad");
}
