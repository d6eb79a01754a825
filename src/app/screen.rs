//! The image renders at the size it is shown: the central panel's box in physical pixels
//! (points × the window's scale factor, so HiDPI screens get their own pixels), times the
//! render scale a slow machine can lower. The scene's own `width` and `height` keep their
//! meaning: they set the framing (the aspect ratio, so the viewer shows what an export gets)
//! and the size of an export at resolution.
//!
//! A window being dragged to a new size would restart the render on every frame; the new size
//! is taken once it has held for [`SETTLE_S`], and meanwhile the last image is drawn scaled.

use crate::scene::SceneDesc;
use crate::scene::description::Instrument;

/// The render scales offered (fraction of the shown pixels rendered per side).
pub const RENDER_SCALES: [(f32, &str); 3] = [(1.0, "1 (every pixel)"), (0.5, "½"), (0.25, "¼")];

/// The most pixels rendered on screen. A film needs about 400 bytes a pixel at its peak
/// (`render::film::PEAK_BYTES_PER_PIXEL`), so this is about 1.7 GB; a larger window shows the
/// image magnified.
pub const MAX_PIXELS: u32 = 2048 * 2048;
/// The smallest side rendered.
pub const MIN_SIDE: u32 = 16;
/// Seconds a new size must hold before the render restarts at it.
pub const SETTLE_S: f64 = 0.2;

/// The size in pixels at which `desc` fills `box_px` (the space for the image, in rendered
/// pixels) with its own aspect ratio; the dichroscope shows two copies side by side.
pub fn fitted(desc: &SceneDesc, box_px: [f32; 2]) -> [u32; 2] {
    let copies = if desc.instrument == Instrument::Dichroscope {
        2.0
    } else {
        1.0
    };
    let aspect = desc.render.width.max(1) as f32 / desc.render.height.max(1) as f32;
    let (bw, bh) = ((box_px[0] / copies).max(1.0), box_px[1].max(1.0));
    let (w, h) = if bw / bh > aspect {
        (bh * aspect, bh)
    } else {
        (bw, bw / aspect)
    };
    let shrink = (MAX_PIXELS as f32 / (w * h)).sqrt().min(1.0);
    let side = |v: f32| ((v * shrink).round() as u32).max(MIN_SIDE);
    [side(w), side(h)]
}

/// The description the viewer renders: `desc` at the fitted size of `box_px`, or as it is
/// without a box (tests, and the first frame) or with a crop window (whose pixels are fixed by
/// the full image it crops).
pub fn screen_desc(desc: &SceneDesc, box_px: Option<[f32; 2]>) -> SceneDesc {
    let mut d = desc.clone();
    if let Some(b) = box_px.filter(|_| desc.camera.crop.is_none()) {
        [d.render.width, d.render.height] = fitted(desc, b);
    }
    d
}

/// Follows the size of the space for the image and says when the render should restart at a
/// new one.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ScreenFit {
    /// The box the render was last sized for (None: the scene's own size).
    pub box_px: Option<[f32; 2]>,
    /// A different box seen since `since` (seconds of UI time), not yet taken.
    pending: Option<([f32; 2], f64)>,
}

impl ScreenFit {
    /// Notes the box seen this frame; true when the render should restart at it: at once the
    /// first time, else once a box that changes the fitted size has held for [`SETTLE_S`].
    pub fn observe(&mut self, desc: &SceneDesc, box_px: [f32; 2], now: f64) -> bool {
        let Some(current) = self.box_px else {
            self.box_px = Some(box_px);
            return true;
        };
        if fitted(desc, current) == fitted(desc, box_px) {
            self.pending = None;
            return false;
        }
        match self.pending {
            Some((b, since)) if fitted(desc, b) == fitted(desc, box_px) => {
                if now - since >= SETTLE_S {
                    self.box_px = Some(box_px);
                    self.pending = None;
                    return true;
                }
                false
            }
            _ => {
                self.pending = Some((box_px, now));
                false
            }
        }
    }

    /// A size change is waiting to settle (the UI keeps repainting until it does).
    pub fn settling(&self) -> bool {
        self.pending.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn desc(w: u32, h: u32) -> SceneDesc {
        let mut d = crate::scene::default_desc();
        d.render.width = w;
        d.render.height = h;
        d
    }

    #[test]
    fn the_fit_keeps_the_aspect_and_fills_the_box() {
        assert_eq!(fitted(&desc(800, 800), [1000.0, 600.0]), [600, 600]);
        assert_eq!(fitted(&desc(1600, 900), [800.0, 900.0]), [800, 450]);
        let mut d = desc(800, 800);
        d.instrument = Instrument::Dichroscope;
        assert_eq!(fitted(&d, [1000.0, 800.0]), [500, 500]);
    }

    #[test]
    fn the_fit_is_bounded() {
        let [w, h] = fitted(&desc(800, 800), [10_000.0, 10_000.0]);
        assert!(w * h <= MAX_PIXELS && w == h && w >= 2040, "{w}×{h}");
        assert_eq!(fitted(&desc(800, 800), [0.0, 3.0]), [MIN_SIDE, MIN_SIDE]);
    }

    #[test]
    fn a_new_size_is_taken_once_it_has_settled() {
        let d = desc(800, 800);
        let mut f = ScreenFit::default();
        assert!(f.observe(&d, [500.0, 500.0], 0.0));
        assert!(!f.observe(&d, [600.0, 600.0], 1.0));
        assert!(!f.observe(&d, [600.0, 600.0], 1.1));
        assert!(f.settling());
        assert!(f.observe(&d, [600.0, 600.0], 1.25));
        assert_eq!(f.box_px, Some([600.0, 600.0]));
        // A box that leaves the fitted size as it is changes nothing.
        assert!(!f.observe(&d, [900.0, 600.0], 2.0));
        assert!(!f.settling());
    }
}
