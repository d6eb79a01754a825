use super::*;
use crate::scene::default_desc;

fn small() -> crate::scene::SceneDesc {
    let mut desc = default_desc();
    desc.render.width = 40;
    desc.render.height = 30;
    desc
}

fn key(desc: &crate::scene::SceneDesc) -> GuideKey {
    GuideKey::of(&Scene::build(desc).expect("scene"))
}

/// What the guides never read leaves the key alone, and then the guides a restart keeps
/// are exactly the new scene's; what they read changes it.
#[test]
fn guides_are_kept_only_while_they_are_the_same() {
    let base = small();
    let mut tuned = base.clone();
    let m = &mut tuned.gems[0].material;
    m.alpha_o_per_mm = [0.9, 0.1, 0.8];
    tuned.camera.polarizer_deg = Some(45.0);
    tuned.render.spp += 7;
    tuned.render.seed += 1;
    assert_eq!(key(&base), key(&tuned));
    let tuned_scene = Scene::build(&tuned).expect("scene");
    let base_scene = Scene::build(&base).expect("scene");
    assert_eq!(guides(&base_scene), guides(&tuned_scene));

    let mut index = base.clone();
    index.gems[0].material.n_o += 0.05;
    let mut turned = base.clone();
    turned.gems[0].rotation_deg[2] += 10.0;
    let mut size = base.clone();
    size.render.width += 1;
    // The guides follow the o and the e wave of this birefringent stone.
    let mut axis = base.clone();
    axis.gems[0].material.axis_polar_deg += 30.0;
    for other in [index, turned, size, axis] {
        assert_ne!(key(&base), key(&other));
    }
    // An isotropic stone's axis is nothing to them.
    let mut glass = base.clone();
    glass.gems[0].material.n_e = glass.gems[0].material.n_o;
    let mut glass_turned = glass.clone();
    glass_turned.gems[0].material.axis_polar_deg += 30.0;
    assert_eq!(key(&glass), key(&glass_turned));
}

/// A stone with fire has a predicted radiance in its guides, which sees its absorption and
/// whether the camera's polarizer is in: those change the key; the polarizer's angle, once
/// in (and the prediction off), and an isotropic stone's optic axis do not.
#[test]
fn a_predicted_stone_keys_its_absorption_and_the_polarizer() {
    let mut base = small();
    let m = &mut base.gems[0].material;
    (m.n_o, m.n_e) = (2.41726, 2.41726);
    m.dispersion = crate::scene::description::Dispersion::Diamond;
    let mut tinted = base.clone();
    tinted.gems[0].material.alpha_o_per_mm = [0.9, 0.1, 0.8];
    let mut polarized = base.clone();
    polarized.camera.polarizer_deg = Some(45.0);
    assert_ne!(key(&base), key(&tinted));
    assert_ne!(key(&base), key(&polarized));
    let mut turned = polarized.clone();
    turned.camera.polarizer_deg = Some(10.0);
    assert_eq!(key(&polarized), key(&turned));
    // An isotropic stone's optic axis is nothing to its prediction either.
    let mut axis = base.clone();
    axis.gems[0].material.axis_polar_deg += 30.0;
    assert_eq!(key(&base), key(&axis));
}

/// A restart does not wait for the guides of the scene it replaces: told to stop, the trace
/// gives them up; not told, it gives every pixel's guide in row-major order.
#[test]
fn guides_are_given_up_when_told_to_stop() {
    let scene = Scene::build(&small()).expect("scene");
    assert!(guides_unless(&scene, &|| true).is_none());
    let rows = std::sync::atomic::AtomicU32::new(0);
    let after_three_rows = || rows.fetch_add(1, std::sync::atomic::Ordering::SeqCst) >= 3;
    assert!(guides_unless(&scene, &after_three_rows).is_none());
    let all = guides_unless(&scene, &|| false).expect("not stopped");
    let (x, y) = (17, 11);
    let c = |dx, dy| guide::corner_floor_point(&scene, x + dx, y + dy);
    let prediction = prediction::Prediction::of(&scene);
    let corners = [c(0, 0), c(1, 0), c(0, 1), c(1, 1)];
    let one = guide::guide(&scene, prediction.as_ref(), x, y, &corners);
    assert_eq!(all[(y * scene.width + x) as usize], one);
}
