//! Where an image's error is: its mean square S-CIELAB ΔE2000 against a reference
//! ([`metrics::DeltaEField::per_pixel`]) split over the regions the pixels see
//! ([`guide::region`]): the stone, the floor behind it from a softbox (the caustic and the
//! shadow), the rest of the floor, and everything else. The shares add up to the whole
//! image's mean square, so they say which part of the picture a faster method must clean.

use serde::Serialize;

use super::metrics::{self, MetricError};
use crate::integrator::guide::{self, Region};
use crate::scene::Scene;

/// One region's part of an image's error.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RegionError {
    pub region: Region,
    /// Fraction of the image's pixels.
    pub pixels: f64,
    /// Fraction of the image's mean square ΔE.
    pub share: f64,
    /// RMS ΔE over the region's own pixels.
    pub rms_delta_e: f64,
}

pub const REGIONS: [Region; 4] = [
    Region::Stone,
    Region::FloorThroughStone,
    Region::Floor,
    Region::Other,
];

/// The error of `test` against `reference` (linear RGB, the scene's size, shown at
/// `2^exposure_ev`) split over the regions of `scene`.
pub fn split(
    scene: &Scene,
    test: &[[f32; 3]],
    reference: &[[f32; 3]],
    exposure_ev: f64,
) -> Result<Vec<RegionError>, MetricError> {
    let (w, h) = (scene.width as usize, scene.height as usize);
    let field = metrics::DeltaEField::new(
        reference,
        w,
        h,
        metrics::DISPLAY_SAMPLES_PER_DEGREE,
        exposure_ev,
    )?;
    let q = field.per_pixel(test, reference)?;
    let seen: Vec<Region> = (0..w * h)
        .map(|i| guide::region(scene, (i % w) as u32, (i / w) as u32))
        .collect();
    let total: f64 = q.iter().sum();
    Ok(REGIONS
        .iter()
        .map(|&region| {
            let (n, sum) = seen
                .iter()
                .zip(&q)
                .filter(|(r, _)| **r == region)
                .fold((0usize, 0.0), |(n, s), (_, v)| (n + 1, s + v));
            RegionError {
                region,
                pixels: n as f64 / q.len() as f64,
                share: if total > 0.0 { sum / total } else { 0.0 },
                rms_delta_e: if n > 0 { (sum / n as f64).sqrt() } else { 0.0 },
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::default_desc;

    /// On the default tourmaline the stone, the floor behind it and the rest of the floor are
    /// there (the floor fills the frame), and an error put on the stone's pixels alone is the
    /// stone's alone.
    #[test]
    fn an_error_on_the_stone_is_the_stones_share() {
        let mut desc = default_desc();
        desc.render.width = 48;
        desc.render.height = 48;
        let scene = Scene::build(&desc).expect("scene");
        let reference = vec![[0.3f32, 0.25, 0.2]; 48 * 48];
        let seen: Vec<Region> = (0..48 * 48)
            .map(|i| guide::region(&scene, i % 48, i / 48))
            .collect();
        for r in [Region::Stone, Region::FloorThroughStone, Region::Floor] {
            assert!(seen.contains(&r), "no pixel sees {r:?}");
        }
        let test: Vec<[f32; 3]> = seen
            .iter()
            .zip(&reference)
            .map(|(r, p)| match r {
                Region::Stone => [p[0] * 1.1, p[1], p[2]],
                _ => *p,
            })
            .collect();
        let split = split(&scene, &test, &reference, 0.0).expect("split");
        let share = |r: Region| split.iter().find(|e| e.region == r).expect("region").share;
        let total: f64 = split.iter().map(|e| e.share).sum();
        assert!((total - 1.0).abs() < 1e-9, "{total}");
        let pixels: f64 = split.iter().map(|e| e.pixels).sum();
        assert!((pixels - 1.0).abs() < 1e-12, "{pixels}");
        // The S-CIELAB filter spreads the stone's error a little into its neighbours.
        assert!(share(Region::Stone) > 0.8, "{split:?}");
    }
}
