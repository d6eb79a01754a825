//! The progressive session: restarts drop stale work, and stop joins every thread.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use gemscope::render::{RenderSession, SessionOptions, Snapshot};
use gemscope::scene::{Scene, default_desc};

fn scene(n: f64) -> Arc<Scene> {
    let mut d = default_desc();
    d.render.width = 160;
    d.render.height = 160;
    d.render.spp = 100_000;
    d.gems[0].material.n_o = n;
    d.gems[0].material.n_e = n;
    // Keep the session test quick: the isotropic model.
    d.render.crystal = gemscope::scene::description::CrystalSwitch::IsotropicMean;
    Arc::new(Scene::build(&d).expect("scene"))
}

fn wait_for(session: &RenderSession, what: impl Fn(&Snapshot) -> bool) -> Arc<Snapshot> {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        if let Some(s) = session.latest()
            && what(&s)
        {
            return s;
        }
        assert!(
            Instant::now() < deadline,
            "no matching snapshot within 60 s"
        );
        std::thread::sleep(Duration::from_micros(200));
    }
}

#[test]
fn restart_discards_the_running_wave_and_stop_joins_all_threads() {
    let notified = Arc::new(AtomicUsize::new(0));
    let n2 = Arc::clone(&notified);
    let options = SessionOptions {
        threads: 2,
        wave_cap: 4,
        ladder: vec![8, 4],
        denoise: true,
    };
    let session = RenderSession::new(
        scene(1.62),
        options,
        Box::new(move || {
            n2.fetch_add(1, Ordering::SeqCst);
        }),
    );
    let first = wait_for(&session, |s| s.spp >= 16);
    assert_eq!(first.generation, 1);
    assert!(
        notified.load(Ordering::SeqCst) >= 3,
        "every snapshot must notify"
    );
    assert_eq!(session.live_workers(), 2);

    let g2 = session.restart(scene(2.4));
    assert_eq!(g2, 2);
    let next = wait_for(&session, |s| s.generation != 1);
    assert_eq!(
        next.generation, g2,
        "a stale generation was published after the restart"
    );
    assert!(
        next.spp < 16,
        "accumulation did not restart: {} spp",
        next.spp
    );
    assert_eq!(next.scene.gems[0].material.n_o, 2.4);
    // Later snapshots keep refining the new scene only.
    let later = wait_for(&session, |s| s.spp >= 8);
    assert_eq!(later.generation, g2);

    assert_eq!(session.stop(), 0, "render threads still alive after stop");
}

#[test]
fn dropping_a_session_mid_wave_does_not_hang() {
    let session = RenderSession::new(scene(1.62), SessionOptions::default(), Box::new(|| {}));
    wait_for(&session, |s| s.spp >= 1);
    let t = Instant::now();
    drop(session);
    // Not a timing assertion on speed: only that drop returns (a hang would fail by timeout).
    assert!(t.elapsed() < Duration::from_secs(30));
}
