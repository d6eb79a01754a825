//! The reduced speed-against-accuracy chart (`gemscope chart --quick`), run on every test:
//! every chart scene renders with its model choices, the report and charts are written, and the
//! auto mode's choice never costs a visible bias beyond the full model's.

use gemscope::accuracy::chart::{CHART_SCENES, ChartConfig, run};

#[test]
fn the_quick_chart_runs_and_auto_never_sits_on_a_visible_bias() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    let dir = tempfile::tempdir().expect("tmp");
    let cfg = ChartConfig::quick();
    let report = run(
        "scenes".as_ref(),
        dir.path(),
        &cfg,
        "gemscope chart --quick",
        &pool,
        |_, _| {},
    )
    .expect("chart");
    assert_eq!(report.scenes.len(), CHART_SCENES.len());
    for s in &report.scenes {
        let svg =
            std::fs::read_to_string(dir.path().join("charts").join(format!("{}.svg", s.name)))
                .expect("svg written");
        assert!(
            svg.starts_with("<svg") || svg.contains("<svg"),
            "{}",
            s.name
        );
        let auto = s
            .auto()
            .unwrap_or_else(|| panic!("{}: no auto curve", s.name));
        assert!(svg.contains("(auto)"), "{}: auto not marked", s.name);
        // At 40×40 px and 64 spp a bias of ΔE 1 cannot be told from noise where fireflies are
        // (the unbiased full model's own floor estimate reads about 2.9 on the diamond and
        // above 1 on the calcite rhomb), so a bias counts as visible here only beyond that
        // resolution too; the full chart (docs/speed-vs-accuracy.md, 96×96 px, 128 spp)
        // checks ΔE 1 at its finer resolution.
        assert!(
            auto.excess_delta_e < 1.0f64.max(s.resolution_delta_e),
            "{}: auto ({}) costs ΔE {:.2} beyond the full model (resolution {:.2})",
            s.name,
            auto.label,
            auto.excess_delta_e,
            s.resolution_delta_e
        );
        for c in &s.curves {
            assert_eq!(c.points.len(), 6, "{} {}: 2 … 64 spp", s.name, c.label);
            assert!(
                c.points
                    .iter()
                    .all(|p| p.rms_delta_e.is_finite() && p.seconds > 0.0)
            );
        }
    }
    // The simplifications that must show: no polarization in the polariscope (crossed
    // polarizers need it) and no pleochroism in the tongs are visible biases.
    let floor = |scene: &str, pred: &dyn Fn(&str) -> bool| {
        report
            .scenes
            .iter()
            .find(|s| s.name == scene)
            .and_then(|s| s.curves.iter().find(|c| pred(&c.label)))
            .map(|c| c.excess_delta_e)
            .expect("curve")
    };
    assert!(floor("polariscope", &|l| l.contains("unpol")) > 10.0);
    assert!(floor("tourmaline-tongs", &|l| l.contains("iso-abs")) > 3.0);
    let md = std::fs::read_to_string(dir.path().join("speed-vs-accuracy.md")).expect("md");
    assert!(md.contains("Ordinary-only against birefringence"));
    assert_eq!(report.delta_n.len(), cfg.delta_n.len());
}
