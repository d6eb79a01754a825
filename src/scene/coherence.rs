//! Whether each birefringent stone's o and e waves combine as one coherent wave, as two
//! rays, or per segment (`materials::Coherence`, docs/optics.md §7), from its shape and the
//! pixel footprint at it.

use glam::DVec3;

use super::{Gem, description};
use crate::materials::{Coherence, MAX_COHERENT_RETARDATION_MM};
use description::SceneDesc;

/// Decides for each stone whether its o and e waves recombine coherently ([`coherence`]), at
/// the pixel size of the rendered image; the reasons, one per stone the rule applied to.
pub(super) fn set_coherence(gems: &mut [Gem], desc: &SceneDesc) -> Vec<String> {
    let r = &desc.render;
    let mut coherence_reasons = Vec::new();
    for (i, (gem, g)) in gems.iter_mut().zip(&desc.gems).enumerate() {
        // A crop window's pixels are finer than the full image's by its zoom.
        let height = desc
            .camera
            .crop
            .map_or(r.height, |c| (c.full_height as f64 * c.zoom).round() as u32);
        let (coherence, why) = coherence(gem, g.coherence, &desc.camera, height.max(1));
        gem.material.coherence = coherence;
        if let Some(why) = why {
            coherence_reasons.push(format!("gem {i}: {why}"));
        }
    }
    coherence_reasons
}

/// How a birefringent stone's o and e waves combine ([`Coherence`]). Under `auto` a stone is
/// a thin plate, one retarder throughout, when its largest o/e exit separation, thickness ×
/// tan ρ_max (docs/physics.md §3), is below the pixel footprint at the stone and its
/// retardation below [`MAX_COHERENT_RETARDATION_MM`]; any other stone is decided per segment,
/// with that footprint.
fn coherence(
    gem: &Gem,
    switch: description::Coherence,
    camera: &description::CameraDesc,
    height: u32,
) -> (Coherence, Option<String>) {
    use description::Coherence as Set;
    let s = &gem.material;
    if !s.birefringent() {
        return (Coherence::Split, None);
    }
    match switch {
        Set::Thin => {
            return (
                Coherence::Retarder,
                Some("thin plate (set): coherent retarder".into()),
            );
        }
        Set::Thick => {
            return (
                Coherence::Split,
                Some("thick (set): separate o and e rays".into()),
            );
        }
        Set::Auto => {}
    }
    if camera.projection == description::Projection::Conoscopic {
        // Each pixel is one direction, where the o and e waves of that direction meet
        // wherever they left the stone; white light's high orders wash out in the spectrum.
        return (
            Coherence::Retarder,
            Some("conoscope: o and e of each direction interfere (coherent retarder)".into()),
        );
    }
    let verts = gem.solid.vertices();
    let thickness = gem
        .solid
        .face_normals()
        .into_iter()
        .map(|n| {
            let (lo, hi) = verts
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(n.dot(*v)), hi.max(n.dot(*v)))
                });
            hi - lo
        })
        .fold(f64::INFINITY, f64::min);
    let tan_rho = (s.n_o * s.n_o - s.n_e * s.n_e).abs() / (2.0 * s.n_o * s.n_e);
    let separation = thickness * tan_rho;
    let (centre, _) = gem.solid.bounding_sphere();
    let footprint = match camera.projection {
        description::Projection::Orthographic => camera.view_width_mm / height as f64,
        description::Projection::Perspective => {
            centre.distance(DVec3::from(camera.position_mm))
                * 2.0
                * (0.5 * camera.fov_deg.to_radians()).tan()
                / height as f64
        }
        description::Projection::Conoscopic => f64::INFINITY,
    };
    // Beyond a retardation of a few µm (past the 4th order of the Michel-Lévy chart) white
    // light's interference colours have washed out to "higher-order white": separate o and e
    // rays then give the same picture, and the double image once it is resolved.
    let retardation = thickness * (s.n_o - s.n_e).abs();
    let thin = separation < footprint && retardation < MAX_COHERENT_RETARDATION_MM;
    let (what, coherence) = if thin {
        ("thin plate: coherent retarder", Coherence::Retarder)
    } else {
        (
            "thick: separate o and e rays, one coherent wave near the optic axis (per segment)",
            Coherence::PerSegment {
                footprint_mm: footprint,
                min_cos_axis: s.coherence_cone(0.5 * thickness),
            },
        )
    };
    (
        coherence,
        Some(format!(
            "{what} (o/e separation {:.2} µm vs pixel {:.2} µm; retardation {:.0} nm)",
            separation * 1e3,
            footprint * 1e3,
            retardation * 1e6
        )),
    )
}
