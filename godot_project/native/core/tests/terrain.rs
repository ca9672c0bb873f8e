//! The terrain heightmap (`muybridge_core::terrain`): the surface rule at known points, the
//! edges, the periodic wrap, and the one-line rejections (`kgts/terrain.py` holds the same).

use muybridge_core::terrain::Terrain;

/// 3 x 3 points, 1 m apart from (10, 20): heights 0..8 row by row.
fn grid(periodic: bool, heights: &[f64]) -> Terrain {
    let text = format!(
        r#"{{"format": "muybridge-terrain", "format_version": 1, "origin": [10, 20],
            "cell": 1.0, "columns": 3, "rows": 3, "periodic": {periodic},
            "heights": {heights:?}}}"#
    );
    Terrain::from_json_str(&text, "t.json").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn heights_follow_the_drawn_triangles() {
    let h: Vec<f64> = (0..9).map(|v| v as f64).collect();
    let t = grid(false, &h);
    // grid points
    assert_eq!(t.height(10.0, 20.0), 0.0);
    assert_eq!(t.height(12.0, 22.0), 8.0);
    assert_eq!(t.height(11.0, 21.0), 4.0);
    // the lower triangle (u >= v) of cell (0, 0): h00 + u (h10 - h00) + v (h11 - h10)
    assert!((t.height(10.75, 20.25) - (0.75 + 0.25 * 3.0)).abs() < 1e-12);
    // the upper one: h00 + v (h01 - h00) + u (h11 - h01)
    assert!((t.height(10.25, 20.75) - (0.75 * 3.0 + 0.25)).abs() < 1e-12);
    // outside: the edges continue
    assert_eq!(t.height(-5.0, 20.0), 0.0);
    assert_eq!(t.height(99.0, 99.0), 8.0);
}

#[test]
fn a_periodic_terrain_repeats() {
    let h = [0.0, 1.0, 0.0, 2.0, 5.0, 2.0, 0.0, 1.0, 0.0];
    let t = grid(true, &h);
    for (x, y) in [(10.3, 20.6), (11.5, 21.25), (10.9, 20.1)] {
        let a = t.height(x, y);
        assert!((t.height(x + 2.0, y) - a).abs() < 1e-12);
        assert!((t.height(x - 4.0, y + 2.0) - a).abs() < 1e-12);
        assert!((t.height(x, y - 6.0) - a).abs() < 1e-12);
    }
}

#[test]
fn bad_terrains_are_refused_in_one_line() {
    let ok = r#""format": "muybridge-terrain", "format_version": 1, "origin": [0, 0], "cell": 1"#;
    let cases = [
        (format!("{{{ok}, \"columns\": 2, \"rows\": 2, \"heights\": [0, 0, 0]}}"), "4 numbers, got 3"),
        (format!("{{{ok}, \"columns\": 2, \"rows\": 2, \"heights\": [0, 0, 0, 0], \"x\": 1}}"), "x"),
        (format!("{{{ok}, \"columns\": 1, \"rows\": 2, \"heights\": [0, 0]}}"), "at least 2"),
        (format!("{{{ok}, \"columns\": 2, \"rows\": 2, \"heights\": [0, 0, 0, 5000]}}"), "within"),
        (format!("{{{ok}, \"columns\": 2, \"rows\": 2, \"heights\": [0, 0, 0, \"a\"]}}"), "number"),
        (format!("{{{ok}, \"columns\": 2, \"rows\": 2, \"periodic\": true, \"heights\": [0, 1, 0, 0]}}"), "periodic"),
        (format!("{{{ok}, \"columns\": 2000, \"rows\": 2000, \"heights\": []}}"), "more than"),
        ("{\"format\": \"muybridge-gait-library\"}".to_string(), "format"),
        ("{\"format\": ".to_string(), "invalid JSON"),
    ];
    for (text, want) in cases {
        let e = Terrain::from_json_str(&text, "hills.terrain.json")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("hills.terrain.json"), "{e}");
        assert!(!e.contains('\n'), "{e}");
        assert!(e.contains(want), "{want:?} not in {e}");
    }
}
