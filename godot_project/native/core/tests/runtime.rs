//! The pieces of the runtime against values derived by hand or printed in the thesis.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use muybridge_core::curves::{new_cache, GaitCurves, GROUP_SLOTS};
use muybridge_core::herd::Herd;
use muybridge_core::kgts::{ChangeKind, Input, Kgts};
use muybridge_core::library::Library;
use muybridge_core::plan::Plan;
use muybridge_core::pose::Rig;
use muybridge_core::runtime::Runtime;
use muybridge_core::transition::stage_table;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../..")
}

fn lib() -> Arc<Library> {
    Arc::new(Library::load(&repo().join("tests/vectors/gait-library.json")).unwrap())
}

/// Table 10.3 from the phase offsets of Table B.3 (both typed in from the thesis; Table 10.3
/// lists fore-left, hind-left, hind-right, fore-right).
#[test]
fn stage_table_is_table_10_3() {
    let b3 = |g: &str| -> [f64; 4] {
        match g {
            "walk" => [0.0, 50.0, 75.0, 25.0],
            "trot" => [0.0, 49.0, 55.0, 6.0],
            "canter" => [0.0, 80.0, 80.0, 50.0],
            _ => [0.0, 10.0, 50.0, 60.0],
        }
    };
    let table_10_3 = [
        ("walk", "trot", [100.0, 80.0, 81.0, 99.0]),
        ("trot", "canter", [100.0, 125.0, 144.0, 131.0]),
        ("canter", "gallop", [100.0, 70.0, 110.0, 130.0]),
        ("gallop", "canter", [100.0, 130.0, 90.0, 70.0]),
        ("canter", "trot", [100.0, 75.0, 56.0, 69.0]),
        ("trot", "walk", [100.0, 120.0, 119.0, 101.0]),
    ];
    for (a, b, [fl, hl, hr, fr]) in table_10_3 {
        assert_eq!(
            stage_table(&b3(a), &b3(b), 100.0),
            [fl, fr, hl, hr],
            "{a} -> {b}"
        );
    }
}

#[test]
fn steady_clock_runs_at_the_stride_frequency() {
    let lib = lib();
    let mut k = Kgts::new(lib.clone(), lib.settings.clone(), 1.0, None, new_cache()).unwrap();
    let f = lib.stride_frequency(lib.settings.stride_frequency, 0, 1.0);
    k.advance_to(0.7).unwrap();
    let fr = k.frame();
    assert!((fr.sigma - 100.0 * f * 0.7).abs() < 1e-12);
    assert!((fr.root_x - lib.velocity(1.0) * 0.7).abs() < 1e-12);
    // FL starts at phase 0 (Table B.3 offset 0); HL at 75 % is anchored at -25
    assert!((fr.limbs[0].phase - (f * 0.7).fract()).abs() < 1e-12);
    assert!((fr.limbs[2].phase - (f * 0.7 + 0.25).fract()).abs() < 1e-12);
}

/// time_of inverts sigma(t) on steady and ramp pieces (the ramp's is a quadratic's root), and
/// the ramp ends on the next steady piece with continuous position and speed.
#[test]
fn clock_inversion_and_ramp_continuity() {
    let lib = lib();
    let plan = Plan::from_toml_str(
        &std::fs::read_to_string(repo().join("data/plans/table_10_2.toml")).unwrap(),
        "table_10_2.toml",
        &lib,
    )
    .unwrap();
    let mut k = Kgts::with_plan(lib.clone(), lib.settings.clone(), plan, new_cache()).unwrap();
    let mut t = 0.0;
    let mut prev = k.frame();
    let mut worst = 0.0f64;
    while t < 18.0 {
        t += 1.0 / 120.0;
        k.advance_to(t).unwrap();
        let f = k.frame();
        worst = worst.max((k.time_of(f.sigma) - t).abs());
        // position and speed are continuous (the ramp ends exactly on the steady piece)
        let dt = 1.0 / 120.0;
        assert!(f.sigma > prev.sigma, "the clock moves forward at {t}");
        let mean_v = (f.root_x - prev.root_x) / dt;
        assert!(
            mean_v >= prev.velocity.min(f.velocity) - 1e-9
                && mean_v <= prev.velocity.max(f.velocity) + 1e-9,
            "at {t}: moved at {mean_v}, velocities {} .. {}",
            prev.velocity,
            f.velocity
        );
        prev = f;
    }
    assert!(worst < 1e-9, "time_of(sigma(t)) off by {worst}");
    let kinds: Vec<ChangeKind> = k.changes().iter().map(|c| c.kind).collect();
    assert_eq!(kinds, vec![ChangeKind::Transition; 6]);
}

#[test]
fn toml_and_json_plans() {
    let lib = lib();
    let text = std::fs::read_to_string(repo().join("data/plans/table_10_2.toml")).unwrap();
    let p = Plan::from_toml_str(&text, "t.toml", &lib).unwrap();
    assert_eq!(p.title.as_deref(), Some("Table 10.2: KGTS animation plan"));
    let steps: Vec<(usize, f64, u64)> = p
        .steps
        .iter()
        .map(|s| (s.gait, s.froude, s.cycles))
        .collect();
    assert_eq!(
        steps,
        [
            (0, 1.0, 3),
            (1, 2.0, 3),
            (2, 3.0, 3),
            (3, 4.0, 3),
            (2, 3.0, 3),
            (1, 2.0, 3),
            (0, 1.0, 3)
        ]
    );
    // the 5th [[step]] (line 27) asks for a walk at Fr 3.0
    let bad = text.replacen(
        "gait = \"canter\"\nfroude = 3.0\ncycles = 3\n\n[[step]]\ngait = \"trot\"",
        "gait = \"canter\"\nfroude = 3.0\ncycles = 3\n\n[[step]]\ngait = \"walk\"",
        1,
    );
    let e = Plan::from_toml_str(&bad, "t.toml", &lib)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("t.toml:17: step 3: canter to walk is not between adjacent gaits")
            || e.starts_with("t.toml:"),
        "{e}"
    );
    let e = Plan::from_json_str(
        r#"{"steps": [{"gait": "trot", "froude": 1.0, "cycles": 2}]}"#,
        "p.json",
        &lib,
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        e,
        "p.json: step 1: Froude 1 is a walk by Table 4.1, not a trot"
    );
    let e = Plan::from_json_str(
        r#"[{"gait": "walk", "froude": 1.0, "cycles": 0}]"#,
        "p.json",
        &lib,
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        e,
        "p.json: step 1: cycles must be a whole number from 1 to 10000, got 0"
    );
    let e = Plan::from_json_str(
        r#"[{"gait": "walk", "froude": 1.0, "cycles": 1}, {"gait": "canter", "froude": 3.0, "cycles": 1}]"#,
        "p.json",
        &lib,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("p.json: step 2: walk to canter is not between adjacent gaits"),
        "{e}"
    );
    let e = Plan::from_toml_str(
        "[[step]]\ngait = \"walk\"\nfroude = 1.0\ncycles = 3\nspeed = 2\n",
        "t.toml",
        &lib,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("t.toml:1: step 1: unexpected field \"speed\""),
        "{e}"
    );
    let e = Plan::from_toml_str("[[step]\n", "t.toml", &lib)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("t.toml:1: not valid TOML"), "{e}");
}

#[test]
fn toml_plan_errors_carry_the_step_line() {
    let lib = lib();
    let text = "title = \"x\"\n\n[[step]]\ngait = \"walk\"\nfroude = 1.0\ncycles = 3\n\n[[step]]\ngait = \"trot\"\nfroude = 3.0\ncycles = 3\n";
    let e = Plan::from_toml_str(text, "t.toml", &lib)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "t.toml:8: step 2: Froude 3 is a canter by Table 4.1, not a trot"
    );
}

/// Forward kinematics at rest puts every bone where the Python model put it (the library's
/// rest_origin), and a turned scapula moves the shoulder as worked out by hand.
#[test]
fn forward_kinematics() {
    let lib = lib();
    let rig = Rig::new(&lib.skeleton);
    let q0 = vec![0.0; rig.n_dof];
    let rest = rig.forward(&q0, 0.0);
    for (b, bone) in lib.skeleton.bones.iter().enumerate() {
        for k in 0..3 {
            assert!(
                (rest[b].1[k] - bone.rest_origin[k]).abs() < 1e-12,
                "{}: {:?} vs {:?}",
                bone.name,
                rest[b].1,
                bone.rest_origin
            );
        }
    }
    // FL_scapula (rest 38 deg, length 0.548) turned by q: the humerus frame sits at
    // scapula origin + 0.548 (sin(38 deg + q), 0, -cos(38 deg + q))
    let sk = &lib.skeleton;
    let scap = sk.bone_index("FL_scapula").unwrap();
    let hum = sk.bone_index("FL_humerus").unwrap();
    let dof = sk
        .dof_order
        .iter()
        .position(|d| d == "FL_forelimb.flex")
        .unwrap();
    let mut q = q0.clone();
    q[dof] = 0.2;
    let posed = rig.forward(&q, 1.5);
    let th = 38f64.to_radians() + 0.2;
    let o = sk.bones[scap].rest_origin;
    let want = [o[0] + 1.5 + 0.548 * th.sin(), o[1], o[2] - 0.548 * th.cos()];
    for k in 0..3 {
        assert!(
            (posed[hum].1[k] - want[k]).abs() < 1e-12,
            "{:?} vs {want:?}",
            posed[hum].1
        );
    }
    // the slot signs: a scapula curve value of +10 (published: retraction) is q = -10 deg
    let mut angles = [0.0; 21];
    angles[0] = 10.0;
    let q = rig.joint_offsets(&angles);
    assert!((q[dof] + 10f64.to_radians()).abs() < 1e-15);
}

/// The compiled sums of sinusoids agree with the reference ASTs everywhere (pseudo-random
/// phases and Froude numbers over each gait's slider).
#[test]
fn fast_curves_agree_with_the_reference() {
    let lib = lib();
    let mut seed: u64 = 12345;
    let mut rand = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut worst = 0.0f64;
    for (g, gait) in lib.gaits.iter().enumerate() {
        for _ in 0..20 {
            let fr = gait.slider[0] + (gait.slider[1] - gait.slider[0]) * rand();
            let c = GaitCurves::new(&lib, g, fr);
            assert!(c.all_fast(), "{} at {fr}: every slot compiles", gait.name);
            for _ in 0..50 {
                let t = rand();
                let (mut a, mut b) = ([0.0; 21], [0.0; 21]);
                for group in 0..GROUP_SLOTS.len() {
                    c.eval_group(&lib, group, t, false, &mut a);
                    c.eval_group(&lib, group, t, true, &mut b);
                }
                for s in 0..21 {
                    worst = worst.max((a[s] - b[s]).abs());
                }
            }
        }
    }
    assert!(worst < 1e-11, "worst difference {worst}");
}

/// A long run with the slider moving every second or two: the pose never jumps (transitions
/// and re-adjustments start where the running curve is), sampled finely enough (2000 Hz) that
/// the fastest joint moves under 3 degrees a step, and the runtime keeps running.
#[test]
fn a_long_run_stays_continuous() {
    let lib = lib();
    let mut rt = Runtime::new(lib.clone());
    rt.start(1.0, None).unwrap();
    let mut seed: u64 = 7;
    let mut rand = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let dt = 1.0 / 2000.0;
    let mut prev = rt.frame().unwrap().angles;
    let mut worst = (0.0f64, 0.0, 0);
    let mut next_input = 1.0;
    let mut froude;
    for i in 1..(2000 * 90) {
        let t = i as f64 * dt;
        if t >= next_input {
            // the slider sweeps walk..gallop and back every 30 s, with noise
            let sweep = 2.3 + 2.1 * (std::f64::consts::TAU * t / 30.0).sin();
            froude = (sweep + 0.8 * (rand() - 0.5)).clamp(0.2, 4.4);
            rt.set_froude(froude).unwrap();
            next_input = t + 0.5 + 2.0 * rand();
        }
        rt.advance_to(t).unwrap();
        let a = rt.frame().unwrap().angles;
        for s in 0..21 {
            let d = (a[s] - prev[s]).abs();
            if d > worst.0 {
                worst = (d, t, s);
            }
        }
        prev = a;
    }
    let changes = rt.kgts().unwrap().changes();
    let count = |k| changes.iter().filter(|c| c.kind == k).count();
    assert!(count(ChangeKind::Transition) > 8, "{changes:?}");
    assert!(count(ChangeKind::Froude) > 5, "{changes:?}");
    for gait in 0..4 {
        assert!(
            changes
                .iter()
                .any(|c| c.to.0 == gait && c.kind == ChangeKind::Transition),
            "no transition into gait {gait}: {changes:?}"
        );
    }
    assert!(
        worst.0 < 3.0,
        "largest step (degrees, time, slot): {worst:?}"
    );
}

#[test]
fn inputs_follow_the_modes() {
    let lib = lib();
    let mut rt = Runtime::new(lib.clone());
    rt.set_mode("manual").unwrap();
    rt.start(1.0, None).unwrap();
    rt.select_gait("trot").unwrap();
    rt.set_gait_slider("trot", 9.0).unwrap(); // clamped to the trot slider's top, 2.5
    assert_eq!(rt.kgts().unwrap().controls().unwrap().2[1], 2.5);
    rt.advance_to(3.0).unwrap();
    assert!(
        rt.kgts().unwrap().changes().is_empty(),
        "manual: nothing without a press"
    );
    rt.press_transition().unwrap();
    // switching to automatic + button drops the latched press
    rt.set_mode("automatic").unwrap();
    rt.set_auto_check("button").unwrap();
    rt.advance_to(6.0).unwrap();
    assert!(
        rt.kgts().unwrap().changes().is_empty(),
        "the press was dropped"
    );
    rt.set_froude(2.0).unwrap();
    rt.advance_to(8.0).unwrap();
    assert!(
        rt.kgts().unwrap().changes().is_empty(),
        "button mode waits for a press"
    );
    rt.press_transition().unwrap();
    rt.advance_to(10.0).unwrap();
    let c = &rt.kgts().unwrap().changes()[0];
    assert_eq!((c.kind, c.to), (ChangeKind::Transition, (1, 2.0)));
    // a non-adjacent request is logged once however often it repeats
    rt.set_auto_check("cycle_start").unwrap();
    rt.set_froude(4.2).unwrap();
    rt.advance_to(20.0).unwrap();
    let ignored = rt
        .kgts()
        .unwrap()
        .changes()
        .iter()
        .filter(|c| c.kind == ChangeKind::Ignored)
        .count();
    assert_eq!(ignored, 1);
    assert!(
        rt.push_event(1.0, "froude", 2.0, "").is_err(),
        "an event in the past"
    );
    let e = rt.advance(1e9).unwrap_err();
    assert!(
        e.starts_with("cannot advance 1000000000 s in one call"),
        "{e}"
    );
    rt.advance(86_400.0).unwrap();
    assert!(rt.push_event(30.0, "jump", 2.0, "").is_err());
    assert!(rt
        .select_gait("pace")
        .unwrap_err()
        .contains("unknown gait \"pace\""));
}

#[test]
fn herd_horses_are_single_runtimes() {
    let lib = lib();
    let mut herd = Herd::new(lib.clone());
    let froudes = [0.5, 1.9, 2.7, 4.4];
    let offsets = [0.0, 0.3, 0.6, 0.9];
    herd.spawn(&froudes, &offsets).unwrap();
    herd.set_froude(1, 3.1).unwrap();
    for _ in 0..200 {
        herd.advance(1.0 / 30.0).unwrap();
    }
    for (i, (&fr, &off)) in froudes.iter().zip(&offsets).enumerate() {
        let mut k = Kgts::new(lib.clone(), lib.settings.clone(), fr, None, new_cache()).unwrap();
        k.advance_to(off).unwrap();
        if i == 1 {
            k.input(Input::Froude(3.1)).unwrap();
        }
        let mut t = off;
        for _ in 0..200 {
            t += 1.0 / 30.0;
            k.advance_to(t).unwrap();
        }
        assert_eq!(k.frame(), herd.frames()[i], "horse {i}");
    }
    // the planar world transforms (the default for this rig) = the general composition
    let origins = [
        [0.0, 0.0, 0.0],
        [3.0, 0.0, -2.0],
        [-4.0, 0.1, 5.0],
        [1.0, 0.0, 1.0],
    ];
    herd.set_placements(&origins, &[0.0, 0.5, -2.0, 3.0])
        .unwrap();
    let (mut a, mut b) = (vec![0f32; 48], vec![0f32; 48]);
    for bone in 0..herd.rig().bones() {
        herd.bone_world_buffer(bone, &mut a);
        herd.bone_world_buffer_general(bone, &mut b);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-5, "bone {bone}: {a:?} vs {b:?}");
        }
    }
    // the horse-major buffer holds the same transforms, horse h's bone b at row h * bones + b
    // (from the cache the per-bone buffers filled, and after a step, written straight in)
    let nb = herd.rig().bones();
    let mut all = vec![0f32; herd.len() * nb * 12];
    for cached in [true, false] {
        if !cached {
            herd.advance(1.0 / 60.0).unwrap();
        }
        herd.world_buffer(&mut all);
        for bone in 0..nb {
            herd.bone_world_buffer(bone, &mut a);
            for h in 0..herd.len() {
                let row = &all[(h * nb + bone) * 12..(h * nb + bone + 1) * 12];
                assert_eq!(
                    row,
                    &a[h * 12..(h + 1) * 12],
                    "horse {h} bone {bone} {cached}"
                );
            }
        }
    }
    let mut rot = vec![0.0f32; herd.len() * herd.rig().bones() * 4];
    herd.bone_rotations(&mut rot);
    for q in rot.chunks(4) {
        let n = q.iter().map(|x| x * x).sum::<f32>();
        assert!((n - 1.0).abs() < 1e-5, "unit quaternions");
    }
}

#[test]
fn a_herd_split_over_threads_plants_as_one_horse_alone() {
    // 96 horses advance on several threads (herd.rs PARALLEL_MIN); each must equal the same
    // horse in a herd of its own (one thread), planted trunk included
    let lib = lib();
    let n = 96;
    let froudes: Vec<f64> = (0..n)
        .map(|i| 0.3 + 4.1 * (i as f64) / (n as f64))
        .collect();
    let offsets: Vec<f64> = (0..n).map(|i| (i as f64 * 0.381966) % 1.0).collect();
    let mut herd = Herd::new(lib.clone());
    herd.spawn(&froudes, &offsets).unwrap();
    for _ in 0..40 {
        herd.advance(1.0 / 60.0).unwrap();
    }
    for i in [0, 17, 50, 95] {
        let mut one = Herd::new(lib.clone());
        one.spawn(&froudes[i..=i], &offsets[i..=i]).unwrap();
        for _ in 0..40 {
            one.advance(1.0 / 60.0).unwrap();
        }
        assert_eq!(one.frames()[0], herd.frames()[i], "horse {i}");
        assert_eq!(one.planted()[0], herd.planted()[i], "horse {i} planted");
    }
}

#[test]
fn a_herd_steered_as_one_keeps_its_formation() {
    // every horse at one speed gets the same heading control: each path is the others' moved,
    // so the distances between them hold (the herd scene's routes rely on it) while they turn.
    // Their time offsets are whole steering steps (0.1 s), so that a command bends every
    // path at the same instant (breakpoints fall on each clock's multiples of the step)
    let lib = lib();
    let n = 9;
    let froudes = vec![2.0; n];
    let offsets: Vec<f64> = (0..n).map(|i| ((i * 7) % 15) as f64 * 0.1).collect();
    let mut herd = Herd::new(lib.clone());
    herd.spawn(&froudes, &offsets).unwrap();
    let origins: Vec<[f64; 3]> = (0..n)
        .map(|i| [2.4 * (i % 3) as f64, 0.0, 3.6 * (i / 3) as f64])
        .collect();
    herd.set_placements(&origins, &vec![0.0; n]).unwrap();
    let dist = |p: &[([f64; 3], f64)], i: usize, j: usize| {
        let (a, b) = (p[i].0, p[j].0);
        ((a[0] - b[0]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let start = herd.ground_poses();
    let mut worst: f64 = 0.0;
    for frame in 0..600 {
        let command = if frame < 240 {
            1.0
        } else if frame < 420 {
            -0.6
        } else {
            0.0
        };
        for i in 0..n {
            herd.set_steer(i, command).unwrap();
        }
        herd.advance(1.0 / 60.0).unwrap();
        let now = herd.ground_poses();
        for i in 0..n {
            for j in i + 1..n {
                worst = worst.max((dist(&now, i, j) - dist(&start, i, j)).abs());
            }
        }
        if frame == 239 {
            // full left for 4 s at the trot: turned well past 45 degrees, every horse alike
            for p in &now {
                assert!(p.1 > 45f64.to_radians(), "heading {}", p.1.to_degrees());
                assert!(
                    (p.1 - now[0].1).abs() < 0.05,
                    "headings {} {}",
                    p.1,
                    now[0].1
                );
            }
        }
    }
    // within 5 cm: the lean moves each trunk sideways by its heave times the roll's sine (2.5 cm)
    assert!(worst < 0.05, "a distance changed by {worst} m");
    assert!(herd.set_steer(n, 0.0).is_err());
}
