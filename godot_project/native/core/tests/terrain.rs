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

/// A herd on a sloping plane: every horse, wherever it is placed and however it is turned,
/// plants each hoof on the ground under it in the world (the plane's height there, less the
/// horse's own origin height).
#[test]
fn a_placed_herd_plants_on_the_world_terrain() {
    use muybridge_core::herd::Herd;
    use muybridge_core::library::Library;
    use std::sync::Arc;
    // z = 0.1 x + 0.05 y + 0.2 over a 3 x 3 grid 100 m apart: a plane, exactly (the edges
    // continue flat beyond it, far from the horses)
    let (a, b, c) = (0.1, 0.05, 0.2);
    let mut h = Vec::new();
    for j in 0..3 {
        for i in 0..3 {
            h.push(a * (-100.0 + 100.0 * i as f64) + b * (-100.0 + 100.0 * j as f64) + c);
        }
    }
    let text = format!(
        r#"{{"format": "muybridge-terrain", "format_version": 1, "origin": [-100, -100],
            "cell": 100.0, "columns": 3, "rows": 3, "heights": {h:?}}}"#
    );
    let terrain = Arc::new(Terrain::from_json_str(&text, "plane.json").unwrap());
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../..");
    let lib = Arc::new(Library::load(&root.join("tests/vectors/gait-library.json")).unwrap());
    let mut herd = Herd::new(lib);
    herd.spawn(&[0.5, 2.0, 3.0, 4.0], &[0.0, 0.3, 0.6, 0.9])
        .unwrap();
    // Godot-frame origins (X, Y, Z) and yaws about +Y
    let origins = [
        [0.0, 0.0, 0.0],
        [5.0, 0.3, -2.0],
        [-4.0, 1.0, 6.0],
        [2.0, -0.5, 3.0],
    ];
    let yaws = [0.0, 0.7, -2.0, 3.0];
    herd.set_placements(&origins, &yaws).unwrap();
    herd.set_terrain(Some(terrain));
    for _ in 0..90 {
        herd.advance(1.0 / 60.0).unwrap();
    }
    let mut checked = 0;
    for (k, p) in herd.planted().iter().enumerate() {
        let (s, co) = yaws[k].sin_cos();
        let o = origins[k];
        for plant in p.plants {
            // the plant in the world: model (x, y) turned by the yaw, moved to the origin
            // (Godot (X, Y, Z) = model (-y, z, -x))
            let wx = co * plant[0] - s * plant[1] - o[2];
            let wy = s * plant[0] + co * plant[1] - o[0];
            let ground = a * wx + b * wy + c - o[1];
            // the plant (the sole centre at touchdown) is on the plane
            assert!(
                (plant[2] - ground).abs() < 1e-9,
                "horse {k}: plant {plant:?}, ground {ground}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 16);
}
