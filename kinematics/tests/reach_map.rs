//! Reachability maps on coarse grids: the spatial 6-DOF test arm and the Panda.

mod common;

use std::path::PathBuf;

use common::spatial;
use kinematics::{
    Chain, IkStrategy, KinematicsError, MapFileError, ReachabilityMap, ReachabilityOptions,
};
use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn coarse() -> ReachabilityOptions {
    ReachabilityOptions {
        voxel_size: 0.4,
        directions: 3,
        rolls: 2,
        ik_attempts: 3,
        reach_samples: 300,
        rng_seed: 4,
        ..ReachabilityOptions::default()
    }
}

fn robot(file: &str, base: &str, tip: &str) -> Chain {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../assets/robots")
        .join(file);
    Chain::from_urdf_file(path, base, tip).expect("shipped robot")
}

fn panda() -> Chain {
    robot("panda.urdf", "panda_link0", "panda_hand_tcp")
}

fn panda_coarse() -> ReachabilityOptions {
    ReachabilityOptions {
        voxel_size: 0.25,
        directions: 4,
        rolls: 2,
        ik_attempts: 3,
        reach_samples: 300,
        rng_seed: 9,
        ..ReachabilityOptions::default()
    }
}

/// Every reachable voxel's witness reaches the voxel centre in its orientation (KDL's FK,
/// checked here); no point beyond the reach radius is reachable, inside or outside the grid.
fn check_map(c: &Chain, map: &ReachabilityMap) -> usize {
    assert_eq!(map.voxels().len(), map.dims().iter().product::<usize>());
    let half_diagonal = map.voxel_size() * 3f64.sqrt() / 2.0;
    let mut reachable = 0;
    for (i, voxel) in map.voxels().iter().enumerate() {
        let centre = map.centre_of(i);
        assert_eq!(map.index_of(&centre), Some(i));
        if voxel.reachable_orientations == 0 {
            assert!(voxel.witness.is_none());
            assert!(!map.reachable(&centre));
            assert_eq!(map.score(&centre), 0.0);
            continue;
        }
        reachable += 1;
        let w = voxel
            .witness
            .as_ref()
            .expect("a reachable voxel keeps its solution");
        let target = Isometry3::from_parts(
            Translation3::from(centre.coords),
            map.orientation(w.orientation),
        );
        let reached = c.fk(&w.q).unwrap();
        let (dp, dr) = common::pose_error(&reached, &target);
        assert!(dp <= 1e-5 && dr <= 1e-4, "voxel {i}: {dp} m, {dr} rad");
        assert!(c.within_limits(&w.q), "voxel {i}: {:?}", w.q);
        // The tool's z axis along the approach direction.
        let z = reached.rotation * Vector3::z();
        assert!((z - map.approach_direction(w.orientation)).norm() < 2e-4);
        assert!((c.manipulability(&w.q).unwrap() - voxel.manipulability).abs() < 1e-12);
        // A reached centre is no farther than the (estimated, so nearly exact) reach radius.
        assert!(
            centre.coords.norm() <= map.reach_radius() + 1e-4,
            "voxel {i}"
        );
        assert!(map.reachable(&centre));
        let score = map.score(&centre);
        assert!(score > 0.0 && score <= 1.0);
        assert_eq!(
            score,
            f64::from(voxel.reachable_orientations) / map.orientation_count() as f64
        );
    }
    // Points beyond the reach radius plus a voxel's half diagonal (a point shares its voxel's
    // answer), in every direction, inside the grid and beyond it: never reachable.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..2000 {
        let dir = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        if dir.norm() < 1e-3 {
            continue;
        }
        let r = map.reach_radius() + half_diagonal + 1e-9 + rng.random_range(0.0..1.5);
        let p = Point3::from(dir.normalize() * r);
        assert!(!map.reachable(&p), "{p} at {r} m");
        assert_eq!(map.score(&p), 0.0);
    }
    reachable
}

#[test]
fn reachable_voxels_have_verified_solutions_and_nothing_beyond_reach_is_reachable() {
    let c = spatial();
    let map = ReachabilityMap::build(&c, &coarse()).unwrap();
    let reachable = check_map(&c, &map);
    assert!(reachable > 5, "only {reachable} reachable voxels");
}

#[test]
fn panda_map_has_verified_solutions_and_nothing_beyond_reach_is_reachable() {
    let c = panda();
    let map = ReachabilityMap::build(&c, &panda_coarse()).unwrap();
    assert_eq!(map.orientation_count(), 8);
    let reachable = check_map(&c, &map);
    assert!(reachable > 50, "only {reachable} reachable voxels");
    // The Panda's reach is about 0.85 m to the flange plus the hand: some voxel near the
    // shoulder is reachable in most orientations, the far corners of the grid in none.
    let best = map
        .voxels()
        .iter()
        .map(|v| v.reachable_orientations)
        .max()
        .unwrap();
    assert!(best >= 6, "best voxel has {best} of 8 orientations");
    assert!(!map.reachable(&map.origin()));
}

/// A 6-DOF arm whose reach bound is its true reach: shoulder (z, then y) 0.3 m up, links of
/// 0.5 and 0.4 m, and a spherical wrist (x, y, x) with the tool at its centre, so the
/// stretched arm reaches its farthest points in every orientation.
fn wrist_arm() -> Chain {
    let joint = |name: &str, parent: &str, child: &str, xyz: &str, axis: &str| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
               <origin xyz="{xyz}"/><axis xyz="{axis}"/>
               <limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>"#
        )
    };
    let links: String = ["base", "l1", "l2", "l3", "l4", "l5", "tool"]
        .iter()
        .map(|l| format!(r#"<link name="{l}"/>"#))
        .collect();
    let urdf = format!(
        r#"<robot name="wrist_arm">{links}{}{}{}{}{}{}</robot>"#,
        joint("j1", "base", "l1", "0 0 0.3", "0 0 1"),
        joint("j2", "l1", "l2", "0 0 0", "0 1 0"),
        joint("j3", "l2", "l3", "0.5 0 0", "0 1 0"),
        joint("j4", "l3", "l4", "0.4 0 0", "1 0 0"),
        joint("j5", "l4", "l5", "0 0 0", "0 1 0"),
        joint("j6", "l5", "tool", "0 0 0", "1 0 0"),
    );
    Chain::from_urdf_str(&urdf, "base", "tool").unwrap()
}

#[test]
fn pruning_by_the_reach_bound_loses_no_reachable_voxel() {
    let wrist = wrist_arm();
    let bound = wrist.reach_bound().unwrap();
    assert_eq!(bound.centre, Point3::new(0.0, 0.0, 0.3));
    assert!((bound.radius - 0.9).abs() < 1e-12);
    for (c, options) in [
        (
            wrist,
            ReachabilityOptions {
                voxel_size: 0.15,
                directions: 3,
                rolls: 1,
                ..coarse()
            },
        ),
        (spatial(), coarse()),
        (
            panda(),
            ReachabilityOptions {
                voxel_size: 0.3,
                directions: 2,
                rolls: 1,
                ..panda_coarse()
            },
        ),
    ] {
        let pruned = ReachabilityMap::build(&c, &options).unwrap();
        let unpruned = ReachabilityMap::build(
            &c,
            &ReachabilityOptions {
                prune: false,
                ..options.clone()
            },
        )
        .unwrap();
        let skipped = (0..pruned.voxels().len())
            .filter(|&i| !pruned.meets_bound(i))
            .count();
        assert!(skipped > 0, "{}: the bound pruned nothing", c.tip());
        assert!(pruned.reachable_voxel_count() > 0);
        // Same seeds per voxel and orientation: the maps agree voxel for voxel, so every
        // skipped voxel is unreachable in the unpruned map too.
        for (i, (a, b)) in pruned.voxels().iter().zip(unpruned.voxels()).enumerate() {
            assert_eq!(
                a,
                b,
                "{}: voxel {i} (meets the bound: {})",
                c.tip(),
                pruned.meets_bound(i)
            );
        }
        assert!(pruned == unpruned);
        if c.tip() == "tool" {
            // The test has teeth: reachable voxel centres come within 5% of the bound, and a
            // reachable voxel's nearest point lies within a voxel edge of it, so pruning by a
            // bound one voxel edge too small would have lost that voxel (checked by hand
            // with a bound shrunk by 20%: this test then fails).
            let b = pruned.reach_bound();
            let reachable: Vec<usize> = (0..pruned.voxels().len())
                .filter(|&i| pruned.voxels()[i].reachable_orientations > 0)
                .collect();
            let outermost = reachable
                .iter()
                .map(|&i| nearest_distance(&pruned, i, &b.centre))
                .fold(0.0, f64::max);
            let farthest_centre = reachable
                .iter()
                .map(|&i| (pruned.centre_of(i) - b.centre).norm())
                .fold(0.0, f64::max);
            assert!(
                outermost > b.radius - options.voxel_size,
                "{outermost} of {}",
                b.radius
            );
            assert!(
                farthest_centre > 0.95 * b.radius,
                "{farthest_centre} of {}",
                b.radius
            );
        }
    }
}

/// Distance from `centre` to the nearest point of voxel `i`'s box.
fn nearest_distance(map: &ReachabilityMap, i: usize, centre: &Point3<f64>) -> f64 {
    let c = map.centre_of(i);
    let h = map.voxel_size() / 2.0;
    Vector3::from_fn(|a, _| centre[a].clamp(c[a] - h, c[a] + h) - centre[a]).norm()
}

#[test]
fn the_reach_bound_contains_the_tip_and_is_tight_for_a_planar_arm() {
    // Planar 3R: shoulder 0.1 above the base, links 1.0 + 0.8 + 0.5.
    let planar = common::planar();
    let b = planar.reach_bound().unwrap();
    assert_eq!(b.centre, Point3::new(0.0, 0.0, 0.1));
    assert!((b.radius - 2.3).abs() < 1e-12);
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for c in [
        planar,
        spatial(),
        common::lift(),
        panda(),
        robot(
            "jaco2_7dof.urdf",
            "j2s7s300_link_base",
            "j2s7s300_end_effector",
        ),
        robot("lrmate200ic.urdf", "base_link", "tool0"),
    ] {
        let b = c.reach_bound().unwrap();
        let reach = c.reach(300, 1).unwrap();
        let from_shoulder = (c.fk(&reach.q).unwrap().translation.vector - b.centre.coords).norm();
        assert!(from_shoulder <= b.radius + 1e-12, "{}", c.tip());
        for _ in 0..2000 {
            let q = c.random_joint_vector(&mut rng);
            let p = c.fk(&q).unwrap().translation.vector;
            assert!(
                (p - b.centre.coords).norm() <= b.radius + 1e-12,
                "{}: {q:?}",
                c.tip()
            );
        }
    }
}

#[test]
fn maps_are_deterministic_for_both_deterministic_solvers_whatever_the_thread_count() {
    let c = spatial();
    for (strategy, swept) in [
        (IkStrategy::Optimisation, true),
        (IkStrategy::Kdl, true),
        (IkStrategy::Optimisation, false),
        (IkStrategy::Kdl, false),
    ] {
        // `swept`: rows with warm starts and the position check (the default); else every
        // voxel alone.
        let options = ReachabilityOptions {
            voxel_size: 0.5,
            ik_strategy: strategy,
            warm_start: swept,
            position_check: swept,
            ..coarse()
        };
        // One worker thread and three (on two cores): the same map.
        let build_with = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| ReachabilityMap::build(&c, &options).unwrap())
        };
        let a = build_with(1);
        let b = build_with(3);
        assert!(
            a == b,
            "{strategy:?} {swept}: two builds with the same seed differ"
        );
        assert!(a.reachable_voxel_count() > 0, "{strategy:?} {swept}");
    }
    let race = ReachabilityOptions {
        ik_strategy: IkStrategy::Race,
        ..coarse()
    };
    assert!(matches!(
        ReachabilityMap::build(&c, &race),
        Err(KinematicsError::InvalidOptions {
            option: "ik_strategy",
            ..
        })
    ));
}

fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("kinematics-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn map_file_kind(err: KinematicsError, file: &str) -> MapFileError {
    assert!(err.to_string().contains(file), "{err}");
    match err {
        KinematicsError::MapFile { kind, .. } => kind,
        other => panic!("not a map-file error: {other}"),
    }
}

#[test]
fn maps_survive_binary_and_json_round_trips_and_bad_files_are_named() {
    let c = spatial();
    let map = ReachabilityMap::build(&c, &coarse()).unwrap();
    let dir = scratch_dir("map");
    let bin = dir.join("arm.map");
    let json = dir.join("arm.json");
    map.save(&bin).unwrap();
    map.save_json(&json).unwrap();
    assert!(ReachabilityMap::load(&bin).unwrap() == map);
    assert!(ReachabilityMap::load_json(&json).unwrap() == map);
    let bytes = std::fs::read(&bin).unwrap();
    assert!(bytes.len() < std::fs::metadata(&json).unwrap().len() as usize);
    // No temporary file left beside the saved ones.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);

    // Truncated anywhere, one flipped bit, trailing bytes, a JSON map given to `load`.
    let damaged = dir.join("damaged.map");
    for cut in [0, 5, 19, 20, bytes.len() / 2, bytes.len() - 1] {
        std::fs::write(&damaged, &bytes[..cut]).unwrap();
        let kind = map_file_kind(ReachabilityMap::load(&damaged).unwrap_err(), "damaged.map");
        assert!(
            matches!(kind, MapFileError::Truncated { .. }),
            "cut {cut}: {kind}"
        );
    }
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 0x04;
    std::fs::write(&damaged, &flipped).unwrap();
    let kind = map_file_kind(ReachabilityMap::load(&damaged).unwrap_err(), "damaged.map");
    assert!(matches!(kind, MapFileError::Checksum { .. }), "{kind}");
    let mut longer = bytes.clone();
    longer.extend_from_slice(b"junk");
    std::fs::write(&damaged, &longer).unwrap();
    let kind = map_file_kind(ReachabilityMap::load(&damaged).unwrap_err(), "damaged.map");
    assert!(matches!(kind, MapFileError::Length(_)), "{kind}");
    let kind = map_file_kind(ReachabilityMap::load(&json).unwrap_err(), "arm.json");
    assert!(matches!(kind, MapFileError::BadMagic { .. }), "{kind}");
    assert!(kind.to_string().contains("load_json"), "{kind}");
    let kind = map_file_kind(
        ReachabilityMap::load(dir.join("missing.map")).unwrap_err(),
        "missing.map",
    );
    assert!(matches!(kind, MapFileError::Io(_)), "{kind}");

    // JSON: garbage, and a well-formed map with a NaN (serde_json writes NaN as null, which a
    // number field rejects) or an impossible count.
    std::fs::write(&damaged, "{ not a map").unwrap();
    let kind = map_file_kind(
        ReachabilityMap::load_json(&damaged).unwrap_err(),
        "damaged.map",
    );
    assert!(matches!(kind, MapFileError::Json(_)), "{kind}");
    let text = std::fs::read_to_string(&json).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value["voxel_size"] = serde_json::json!(null);
    std::fs::write(&damaged, value.to_string()).unwrap();
    assert!(ReachabilityMap::load_json(&damaged).is_err());
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value["voxels"][0]["reachable_orientations"] = serde_json::json!(1000);
    std::fs::write(&damaged, value.to_string()).unwrap();
    let kind = map_file_kind(
        ReachabilityMap::load_json(&damaged).unwrap_err(),
        "damaged.map",
    );
    assert!(matches!(kind, MapFileError::Invalid { .. }), "{kind}");
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value["dims"][0] = serde_json::json!(1);
    std::fs::write(&damaged, value.to_string()).unwrap();
    let kind = map_file_kind(
        ReachabilityMap::load_json(&damaged).unwrap_err(),
        "damaged.map",
    );
    assert!(kind.to_string().contains("voxel count"), "{kind}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn points_outside_the_grid_or_not_finite_are_not_reachable() {
    let c = spatial();
    let map = ReachabilityMap::build(&c, &coarse()).unwrap();
    let lo = map.origin();
    let size = Vector3::from_fn(|axis, _| map.dims()[axis] as f64 * map.voxel_size());
    let hi = lo + size;
    let inside = Point3::from((lo.coords + hi.coords) / 2.0);
    assert!(map.index_of(&inside).is_some());
    for p in [
        lo - Vector3::repeat(1e-9),
        hi,
        Point3::new(lo.x - 0.01, inside.y, inside.z),
        Point3::new(inside.x, hi.y + 0.01, inside.z),
        Point3::new(inside.x, inside.y, -1e300),
        Point3::new(f64::NAN, inside.y, inside.z),
        Point3::new(inside.x, f64::INFINITY, inside.z),
        Point3::new(f64::NEG_INFINITY, f64::NAN, f64::INFINITY),
    ] {
        assert_eq!(map.index_of(&p), None, "{p}");
        assert!(map.voxel_at(&p).is_none());
        assert!(!map.reachable(&p), "{p}");
        assert_eq!(map.score(&p), 0.0);
    }
    // The grid's lowest corner belongs to voxel 0, the point just below its top corner to the
    // last voxel.
    assert_eq!(map.index_of(&lo), Some(0));
    assert_eq!(
        map.index_of(&(hi - Vector3::repeat(1e-9))),
        Some(map.voxels().len() - 1)
    );
    assert!(!map.meets_bound(map.voxels().len()));
}

#[test]
fn bad_options_are_rejected() {
    let c = spatial();
    for (options, name) in [
        (
            ReachabilityOptions {
                voxel_size: 0.0,
                ..coarse()
            },
            "voxel_size",
        ),
        (
            ReachabilityOptions {
                voxel_size: f64::NAN,
                ..coarse()
            },
            "voxel_size",
        ),
        (
            ReachabilityOptions {
                voxel_size: 1e-6,
                ..coarse()
            },
            "voxel_size",
        ),
        (
            ReachabilityOptions {
                directions: 0,
                ..coarse()
            },
            "directions",
        ),
        (
            ReachabilityOptions {
                rolls: 0,
                ..coarse()
            },
            "rolls",
        ),
        (
            ReachabilityOptions {
                ik_attempts: 0,
                ..coarse()
            },
            "ik_attempts",
        ),
        (
            ReachabilityOptions {
                position_attempts: 0,
                ..coarse()
            },
            "position_attempts",
        ),
    ] {
        match ReachabilityMap::build(&c, &options) {
            Err(KinematicsError::InvalidOptions { option, .. }) => assert_eq!(option, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}

/// The 6-neighbours of voxel `i` inside the grid.
fn neighbours(map: &ReachabilityMap, i: usize) -> Vec<usize> {
    let [nx, ny, nz] = map.dims();
    let (x, y, z) = (i % nx, (i / nx) % ny, i / (nx * ny));
    let mut out = Vec::new();
    for (dx, dy, dz) in [
        (-1, 0, 0),
        (1, 0, 0),
        (0, -1, 0),
        (0, 1, 0),
        (0, 0, -1),
        (0, 0, 1),
    ] {
        let (a, b, c) = (x as i64 + dx, y as i64 + dy, z as i64 + dz);
        if a >= 0 && b >= 0 && c >= 0 && a < nx as i64 && b < ny as i64 && c < nz as i64 {
            out.push(a as usize + nx * (b as usize + ny * c as usize));
        }
    }
    out
}

#[test]
fn the_position_check_skips_no_voxel_that_ik_reaches() {
    // Oracles: the map built without the check (every orientation tried at every voxel in
    // the bound), and KDL's position-only LMA with 64 restarts at each skipped centre.
    let mut boundary_total = 0;
    for (c, options) in [
        (spatial(), coarse()),
        (
            wrist_arm(),
            ReachabilityOptions {
                voxel_size: 0.15,
                directions: 3,
                rolls: 1,
                ..coarse()
            },
        ),
        (
            panda(),
            ReachabilityOptions {
                voxel_size: 0.2,
                directions: 3,
                rolls: 1,
                ..panda_coarse()
            },
        ),
    ] {
        let (checked, report) = ReachabilityMap::build_with_report(&c, &options).unwrap();
        let unchecked = ReachabilityMap::build(
            &c,
            &ReachabilityOptions {
                position_check: false,
                ..options.clone()
            },
        )
        .unwrap();
        let skipped = &report.position_skipped;
        let tried = (0..checked.voxels().len())
            .filter(|&i| checked.meets_bound(i))
            .count();
        assert_eq!(report.tried_voxels, tried);
        // The check does skip: at least a tenth of the tried voxels.
        assert!(
            skipped.len() * 10 >= tried,
            "{}: {} of {tried} skipped",
            c.tip(),
            skipped.len()
        );
        let oracle = kinematics::RobustIkOptions {
            timeout: None,
            max_attempts: 64,
            position_only: true,
            strategy: IkStrategy::Kdl,
            rng_seed: 3,
            ..kinematics::RobustIkOptions::default()
        };
        let seed: Vec<f64> = c
            .limits()
            .iter()
            .map(|l| 0.0f64.clamp(l.lower, l.upper))
            .collect();
        for &i in skipped {
            assert_eq!(checked.voxels()[i], kinematics::Voxel::default());
            assert_eq!(
                unchecked.voxels()[i].reachable_orientations,
                0,
                "{}: voxel {i} skipped, but the full search reaches it",
                c.tip()
            );
            let target = Isometry3::from_parts(
                Translation3::from(checked.centre_of(i).coords),
                Default::default(),
            );
            assert!(
                c.ik_robust(&target, &seed, &oracle).is_err(),
                "{}: voxel {i} skipped, but KDL reaches its centre",
                c.tip()
            );
        }
        // Teeth: skipped voxels right next to reachable ones (the boundary, where a wrong
        // check would lose voxels).
        let boundary = skipped
            .iter()
            .filter(|&&i| {
                neighbours(&unchecked, i)
                    .iter()
                    .any(|&j| unchecked.voxels()[j].reachable_orientations > 0)
            })
            .count();
        assert!(
            boundary >= 5,
            "{}: {boundary} skipped boundary voxels",
            c.tip()
        );
        boundary_total += boundary;
        // Elsewhere the two maps differ only where the IK's seeds do (the check's solution is
        // one): about as many reachable voxels.
        let (with, without) = (
            checked.reachable_voxel_count(),
            unchecked.reachable_voxel_count(),
        );
        assert!(
            with.abs_diff(without) * 20 <= without,
            "{with} vs {without}"
        );
    }
    assert!(boundary_total >= 40, "{boundary_total}");
}

#[test]
fn scores_agree_with_direct_ik_at_sampled_voxels() {
    // The oracle: KDL's LMA with 64 restarts, per orientation, at sampled voxel centres of the
    // Panda's map (built with the optimisation solver, warm starts and the position check).
    let c = panda();
    let options = ReachabilityOptions {
        voxel_size: 0.2,
        directions: 4,
        rolls: 2,
        reach_samples: 300,
        ..ReachabilityOptions::default()
    };
    let (map, _) = ReachabilityMap::build_with_report(&c, &options).unwrap();
    let n = map.orientation_count();
    let oracle = kinematics::RobustIkOptions {
        timeout: None,
        max_attempts: 64,
        strategy: IkStrategy::Kdl,
        rng_seed: 8,
        ..kinematics::RobustIkOptions::default()
    };
    let seed = vec![0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0];
    let tried: Vec<usize> = (0..map.voxels().len())
        .filter(|&i| map.meets_bound(i))
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let (mut map_total, mut oracle_total, mut partial, mut reachable) = (0, 0, 0, 0);
    for _ in 0..40 {
        let i = tried[rng.random_range(0..tried.len())];
        let centre = map.centre_of(i);
        let found = (0..n)
            .filter(|&k| {
                let target =
                    Isometry3::from_parts(Translation3::from(centre.coords), map.orientation(k));
                c.ik_robust(&target, &seed, &oracle).is_ok()
            })
            .count();
        let counted = map.voxels()[i].reachable_orientations as usize;
        assert_eq!(map.score(&centre), counted as f64 / n as f64);
        assert_eq!(
            counted > 0,
            found > 0,
            "voxel {i}: the map counts {counted}, direct IK finds {found} of {n}"
        );
        assert!(
            counted.abs_diff(found) <= 1,
            "voxel {i}: the map counts {counted}, direct IK finds {found} of {n}"
        );
        map_total += counted;
        oracle_total += found;
        partial += usize::from(found > 0 && found < n);
        reachable += usize::from(found > 0);
    }
    // Enough reachable voxels with partial scores for the comparison to mean something.
    assert!(
        reachable >= 10 && partial >= 5,
        "{reachable} reachable, {partial} partial"
    );
    assert!(
        map_total.abs_diff(oracle_total) * 20 <= oracle_total,
        "map {map_total}, direct IK {oracle_total}"
    );
}

#[test]
fn a_map_knows_its_chain() {
    let c = spatial();
    let map = ReachabilityMap::build(&c, &coarse()).unwrap();
    map.check_chain(&c).unwrap();
    // The same links and joints, one link 1 cm longer.
    let urdf = std::fs::read_to_string(common::test_robot_path()).unwrap();
    let longer = urdf.replace(
        r#"<origin xyz="0 0 0.45" rpy="0 0 0"/>"#,
        r#"<origin xyz="0 0 0.46" rpy="0 0 0"/>"#,
    );
    assert_ne!(urdf, longer);
    let longer = Chain::from_urdf_str(&longer, "base_link", "s_tip").unwrap();
    let shorter = common::chain("base_link", "s_link6");
    for (other, what) in [
        (panda(), "base link"),
        (common::planar(), "tip link"),
        (shorter, "tip link"),
        (longer, "reach bound"),
    ] {
        match map.check_chain(&other) {
            Err(e @ KinematicsError::MapMismatch { .. }) => {
                assert!(e.to_string().contains(what), "{e}");
            }
            other => panic!("{what}: {other:?}"),
        }
    }
}
