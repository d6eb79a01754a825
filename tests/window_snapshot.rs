//! The whole window drawn by wgpu on a software adapter (Mesa's lavapipe, or llvmpipe through
//! GL; `.ci/run` installs them) and compared with `tests/snapshots/viewer.png`, so the layout
//! cannot silently break. The image area shows a synthetic snapshot (a smooth ramp), not a
//! render: the renderer's own tests judge its pixels, and a change in its rounding must not
//! fail a layout test. After a deliberate change of the layout, regenerate the snapshot with
//! `UPDATE_SNAPSHOTS=1 cargo test --release --test window_snapshot` and look at it before
//! committing.
#![cfg(feature = "gui")]

use eframe::egui;
use egui_kittest::{Harness, SnapshotOptions};
use gemscope::app::{GemscopeApp, Renderer};
use gemscope::render::Snapshot;
use gemscope::scene::default_desc;
use std::sync::Arc;

#[test]
fn the_whole_window_matches_its_snapshot() {
    let mut desc = default_desc();
    desc.render.width = 160;
    desc.render.height = 160;
    let mut app = GemscopeApp::new_inline(desc).expect("app");
    // The scene list depends on the checkout, not on the layout.
    app.state.scene_files.clear();
    let scene = Arc::clone(app.scene());
    let (w, h) = (scene.width, scene.height);
    let stokes: Vec<[f32; 12]> = (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
            let mut p = [0.0; 12];
            for (c, v) in [0.2 + 0.6 * x, 0.3 + 0.5 * y, 0.5].into_iter().enumerate() {
                p[4 * c] = v;
            }
            p
        })
        .collect();
    app.renderer = Renderer::Inline {
        latest: Some(Arc::new(Snapshot {
            generation: 1,
            scene,
            width: w,
            height: h,
            spp: 1,
            block: 1,
            path_stats: Arc::new(vec![[1.0, 0.0, 0.0]; stokes.len()]),
            stokes: Arc::new(stokes),
            denoised: None,
            elapsed: std::time::Duration::ZERO,
            paths: 0,
            segments: 0,
            bad_samples: 0,
        })),
    };
    let mut h = Harness::builder()
        .with_size(egui::vec2(1130.0, 860.0))
        .wgpu()
        .build_ui_state(|ui, app: &mut GemscopeApp| app.frame(ui), app);
    h.run();
    // Font rasterisation may differ by a level here and there between drivers; a moved or
    // missing panel changes tens of thousands of pixels.
    let options = SnapshotOptions::new()
        .threshold(0.6)
        .max_failed_pixels(2000);
    h.snapshot_options("viewer", &options);
}
