//! Every traversal agrees with a loop over all triangles: every primary ray of a small
//! image of each scene in scenes/ and of a generated terrain, and every shadow ray the
//! integrator's rules make from their hits, asked of whitted's 4-wide (the default) and
//! 8-wide trees (`BvhKind::Wide4`, `BvhKind::Wide8`) and of
//! `Accel::closest_hit_brute_force` / `is_occluded_brute_force` (the same watertight
//! test on every triangle). A closest hit must have the same `t` to the bit (another
//! triangle at the same `t`, a ray through a shared edge, is a tie and allowed); a
//! shadow ray the same answer. `whitted bench --check` runs the same on any scene.

use std::path::PathBuf;
use whitted::job::SceneSource;
use whitted_analysis::bench::check_traversal;
use whitted_geometry::BvhKind;

#[test]
fn the_default_tree_agrees_with_brute_force_on_every_ray() {
    let root = PathBuf::from(env!("WHITTED_ROOT"));
    let dir = root.join("target/test-output/traversal");
    std::fs::create_dir_all(&dir).unwrap();
    let terrain = dir.join("terrain.glb");
    std::fs::write(&terrain, whitted::scene::generate::terrain_glb(20_000)).unwrap();
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(root.join("scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "gltf"))
        .collect();
    scenes.sort();
    scenes.push(terrain);
    assert!(scenes.len() >= 8, "{scenes:?}");
    let mut shadow_rays = 0;
    for scene in &scenes {
        // whitted's own trees (the 4-wide one the default).
        for kind in [BvhKind::Wide4, BvhKind::Wide8] {
            let a = check_traversal(&SceneSource::File(scene.clone()), (64, 48), kind).unwrap();
            eprintln!("{} {kind:?}: {a:?}", scene.display());
            assert_eq!((a.primary_mismatches, a.shadow_mismatches), (0, 0), "{} {kind:?}: {a:?}", scene.display());
            assert_eq!(a.primary_rays, 64 * 48);
            shadow_rays += a.shadow_rays;
        }
    }
    assert!(shadow_rays > 10_000, "{shadow_rays} shadow rays: too few to say much");
}
