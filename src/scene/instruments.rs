//! Instruments as rewrites of a scene description: the polariscope, the dichroscope and the
//! loupe's crop window. Each returns a plain [`SceneDesc`] that the renderer builds like any
//! other, so what the viewer shows through an instrument the CLI renders too, and the
//! renderer itself knows nothing about instruments.

use std::borrow::Cow;

use glam::{DQuat, DVec3, EulerRot};

use super::description::{
    Compensator, Crop, GemDesc, Instrument, Projection, SceneDesc, SoftboxDesc,
};

/// The polariscope's analyzer angle when the camera has none: crossed with the light table's
/// polarizing sheet at 0°.
pub const CROSSED_ANALYZER_DEG: f64 = 90.0;

/// The analyzer the polariscope and the conoscope add, written into the description itself
/// (`camera.polarizer_deg`), so that a viewer that shows the camera's filter shows the one
/// the render uses.
pub fn explicit_analyzer(desc: &mut SceneDesc) {
    if matches!(
        desc.instrument,
        Instrument::Polariscope { .. } | Instrument::Conoscope { .. }
    ) {
        desc.camera
            .polarizer_deg
            .get_or_insert(CROSSED_ANALYZER_DEG);
    }
}

/// Gap between the lowest stone and the polariscope's light table (mm).
const TABLE_GAP_MM: f64 = 60.0;

impl SceneDesc {
    /// The description as the renderer sees it, the instrument applied.
    pub fn effective(&self) -> Cow<'_, SceneDesc> {
        match self.instrument {
            Instrument::Polariscope { turn_deg } => Cow::Owned(polariscope(self, turn_deg)),
            Instrument::Conoscope {
                cone_deg,
                compensator,
            } => Cow::Owned(conoscope(self, cone_deg, compensator)),
            Instrument::None | Instrument::Dichroscope => Cow::Borrowed(self),
        }
    }
}

/// A polariscope around the stones (see [`Instrument::Polariscope`]). The light table is a
/// softbox straight below with its polarizing sheet at 0°; the camera keeps its distance and
/// lens but looks down with the image's right along +x, so an analyzer at 90° is crossed
/// (the geometry of `scenes/polariscope.toml`, whose extinction the optics tests check).
fn polariscope(desc: &SceneDesc, turn_deg: f64) -> SceneDesc {
    let mut d = desc.clone();
    let n = d.gems.len().max(1) as f64;
    let centre = d
        .gems
        .iter()
        .fold(DVec3::ZERO, |a, g| a + DVec3::from(g.position_mm))
        / n;
    let largest = d.gems.iter().map(|g| g.size_mm).fold(1.0, f64::max);
    let cam = &mut d.camera;
    let dist = (DVec3::from(cam.position_mm) - DVec3::from(cam.look_at_mm))
        .length()
        .max(1.0);
    cam.position_mm = (centre + DVec3::Z * dist).to_array();
    cam.look_at_mm = centre.to_array();
    cam.up = [0.0, 1.0, 0.0];
    cam.rock_deg = 0.0;
    cam.polarizer_deg.get_or_insert(CROSSED_ANALYZER_DEG);
    turn_about_vertical(&mut d.gems, turn_deg.to_radians());
    d.floor = None;
    let l = &mut d.lighting;
    l.rotation_deg = 0.0;
    l.background = None;
    l.dome.zenith = [0.0; 3];
    l.dome.horizon = [0.0; 3];
    l.dome.ground = [0.0; 3];
    // Wide enough to fill the view at the table's depth, whatever the lens.
    let depth = dist + largest + TABLE_GAP_MM;
    let half_view = depth * (0.5 * d.camera.fov_deg.to_radians()).tan().max(0.05)
        + 0.5 * d.camera.view_width_mm;
    let side = 4.0 * half_view + 2.0 * largest;
    l.softbox = vec![SoftboxDesc {
        azimuth_deg: 0.0,
        elevation_deg: -90.0,
        distance_mm: (largest + TABLE_GAP_MM - centre.z).max(1.0),
        width_mm: side,
        height_mm: side,
        radiance: [4.0; 3],
        polarizer_deg: Some(0.0),
    }];
    d
}

/// A conoscope (see [`Instrument::Conoscope`]): the polariscope's stones, light table and
/// crossed analyzer, seen through a conoscopic lens. The lens is the camera's conoscopic
/// projection through the stones' centre; the light table grows to fill the cone at its
/// depth.
fn conoscope(desc: &SceneDesc, cone_deg: f64, compensator: Option<Compensator>) -> SceneDesc {
    let mut d = polariscope(desc, 0.0);
    let cam = &mut d.camera;
    cam.projection = Projection::Conoscopic;
    cam.cone_deg = cone_deg;
    cam.compensator = compensator;
    let largest = d.gems.iter().map(|g| g.size_mm).fold(1.0, f64::max);
    let table = &mut d.lighting.softbox[0];
    let depth = table.distance_mm + largest;
    let side = 2.0 * depth * cone_deg.clamp(1.0, 85.0).to_radians().tan() + 4.0 * largest;
    table.width_mm = table.width_mm.max(side);
    table.height_mm = table.height_mm.max(side);
    d
}

/// How a sequence moves the stones: a full turn about the vertical, or a cutter's rock
/// (±30° about the camera's horizontal axis, one period over the sequence).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    Turntable,
    Rock,
}

/// Frame `k` of `frames` of a sequence.
pub fn sequence_frame(desc: &SceneDesc, motion: Motion, k: u32, frames: u32) -> SceneDesc {
    let mut d = desc.clone();
    let phase = std::f64::consts::TAU * k as f64 / frames.max(1) as f64;
    match motion {
        Motion::Turntable => turn_about_vertical(&mut d.gems, phase),
        Motion::Rock => {
            d.camera.rock_deg = (desc.camera.rock_deg + 30.0 * phase.sin()).clamp(-90.0, 90.0)
        }
    }
    d
}

/// Turns every stone by `angle` (radians) about the vertical through its own centre
/// (rotations are intrinsic about the girdle centre), so none leaves the view.
fn turn_about_vertical(gems: &mut [GemDesc], angle: f64) {
    let turn = DQuat::from_rotation_z(angle);
    for g in gems {
        let [x, y, z] = g.rotation_deg.map(f64::to_radians);
        let q = (turn * DQuat::from_euler(EulerRot::XYZ, x, y, z)).normalize();
        let (a, b, c) = q.to_euler(EulerRot::XYZ);
        g.rotation_deg = [a.to_degrees(), b.to_degrees(), c.to_degrees()];
    }
}

/// The loupe: a `size`×`size` render, magnified `zoom` times, of the image of `desc` around
/// pixel position (`cx`, `cy`) of that image. Nests: a loupe of a cropped view stays exact.
pub fn loupe(desc: &SceneDesc, cx: f64, cy: f64, zoom: f64, size: u32) -> SceneDesc {
    let mut d = desc.clone();
    let (w, h) = (desc.render.width, desc.render.height);
    let half = 0.5 * size as f64 / zoom;
    let local = Crop {
        full_width: w,
        full_height: h,
        x0: cx - half,
        y0: cy - half,
        zoom,
    };
    d.camera.crop = Some(match desc.camera.crop {
        None => local,
        Some(outer) => Crop {
            x0: outer.x0 + local.x0 / outer.zoom,
            y0: outer.y0 + local.y0 / outer.zoom,
            zoom: outer.zoom * zoom,
            ..outer
        },
    });
    d.render.width = size;
    d.render.height = size;
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Scene, default_desc};

    /// A crop window sees exactly what the full image sees at the same place: the loupe's
    /// pixel centres are the full camera's rays at the magnified positions.
    #[test]
    fn loupe_rays_are_the_full_image_rays() {
        let mut desc = default_desc();
        desc.render.width = 200;
        desc.render.height = 120;
        for projection in [
            crate::scene::description::Projection::Perspective,
            crate::scene::description::Projection::Orthographic,
        ] {
            desc.camera.projection = projection;
            let full = Scene::build(&desc).expect("full");
            let l = loupe(&desc, 70.0, 40.0, 4.0, 32);
            let lens = Scene::build(&l).expect("loupe");
            assert_eq!((lens.width, lens.height), (32, 32));
            for (x, y) in [(0.0, 0.0), (16.0, 16.0), (31.5, 3.25)] {
                let a = lens.camera.ray(x, y).expect("ray");
                let b = full
                    .camera
                    .ray(66.0 + x / 4.0, 36.0 + y / 4.0)
                    .expect("ray");
                assert!((a.origin - b.origin).length() < 1e-12, "{projection:?}");
                assert!((a.dir - b.dir).length() < 1e-12, "{projection:?}");
            }
            // A loupe of the loupe: ×4 again around its own centre.
            let ll = Scene::build(&loupe(&l, 16.0, 16.0, 4.0, 32)).expect("nested");
            let a = ll.camera.ray(16.0, 16.0).expect("ray");
            let b = full.camera.ray(70.0, 40.0).expect("ray");
            assert!((a.dir - b.dir).length() < 1e-12);
        }
    }

    #[test]
    fn polariscope_crosses_the_polarizers_and_looks_down() {
        let mut desc = default_desc();
        desc.instrument = Instrument::Polariscope { turn_deg: 30.0 };
        let e = desc.effective();
        assert_eq!(e.camera.polarizer_deg, Some(90.0));
        assert!(e.floor.is_none());
        assert_eq!(e.lighting.softbox.len(), 1);
        assert_eq!(e.lighting.softbox[0].polarizer_deg, Some(0.0));
        let scene = Scene::build(&desc).expect("scene");
        assert!((scene.camera.forward() - DVec3::NEG_Z).length() < 1e-12);
        assert!(scene.models.polarized);
        // The turn is a rotation about the vertical: the optic axis keeps its elevation and
        // turns by 30° in azimuth.
        desc.instrument = Instrument::Polariscope { turn_deg: 0.0 };
        let a0 = Scene::build(&desc).expect("0°").gems[0].material.axis;
        let a1 = scene.gems[0].material.axis;
        assert!((a0.z - a1.z).abs() < 1e-12);
        let az = |a: DVec3| a.y.atan2(a.x).to_degrees();
        let turned = (az(a1) - az(a0)).rem_euclid(360.0);
        assert!(
            (turned - 30.0).abs() < 1e-9 || (turned - 210.0).abs() < 1e-9,
            "{turned}"
        );
        // The user's own analyzer angle is kept.
        desc.camera.polarizer_deg = Some(45.0);
        assert_eq!(desc.effective().camera.polarizer_deg, Some(45.0));
    }

    /// A viewer shows the camera's filter: an instrument's crossed analyzer is written into
    /// the description it opens, a filter of the user's own kept, none added without one.
    #[test]
    fn the_instruments_analyzer_is_made_explicit() {
        let mut desc = default_desc();
        explicit_analyzer(&mut desc);
        assert_eq!(desc.camera.polarizer_deg, None);
        desc.instrument = Instrument::Conoscope {
            cone_deg: 30.0,
            compensator: None,
        };
        explicit_analyzer(&mut desc);
        assert_eq!(desc.camera.polarizer_deg, Some(CROSSED_ANALYZER_DEG));
        assert_eq!(
            desc.effective().camera.polarizer_deg,
            Some(CROSSED_ANALYZER_DEG)
        );
        desc.camera.polarizer_deg = Some(45.0);
        explicit_analyzer(&mut desc);
        assert_eq!(desc.camera.polarizer_deg, Some(45.0));
    }

    #[test]
    fn dichroscope_needs_polarized_transport_only() {
        let mut desc = default_desc();
        desc.gems[0].material.n_e = desc.gems[0].material.n_o;
        desc.gems[0].material.alpha_e_per_mm = desc.gems[0].material.alpha_o_per_mm;
        let plain = Scene::build(&desc).expect("plain");
        assert!(!plain.model_reasons.iter().any(|r| r.contains("polarizer")));
        desc.instrument = Instrument::Dichroscope;
        assert_eq!(*desc.effective(), desc);
        let seen = Scene::build(&desc).expect("dichroscope");
        assert!(seen.models.polarized);
        assert!(
            seen.model_reasons
                .iter()
                .any(|r| r.contains("a polarizer is in the scene")),
            "{:?}",
            seen.model_reasons
        );
    }
}
