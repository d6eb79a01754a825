//! The paper the stone lies on: its plane, the printed grid and text, and the albedo at a
//! point or over a pixel's footprint.

use glam::DVec3;

use super::description;
use crate::geometry::Ray;

/// The paper the stone lies on: a horizontal Lambertian plane with a printed grid and text.
#[derive(Clone, Debug)]
pub struct Floor {
    pub z: f64,
    pub albedo: DVec3,
    pub grid: f64,
    pub line_width: f64,
    pub line_albedo: DVec3,
    pub text: Option<PrintedText>,
}

/// Text set in the 8×8 public-domain bitmap font of the `font8x8` crate (one glyph per cell,
/// rows top to bottom, bit i = column i from the left), laid on the floor.
#[derive(Clone, Debug)]
pub struct PrintedText {
    lines: Vec<Vec<[u8; 8]>>,
    /// Size of one font dot, mm.
    dot: f64,
    /// Floor position of the block's top-left corner.
    top_left: [f64; 2],
}

/// Line pitch in dots: 8 for the glyph, 2 of leading.
const LINE_PITCH: usize = 10;

impl PrintedText {
    pub fn new(text: &str, height_mm: f64, center_mm: [f64; 2]) -> Option<Self> {
        use font8x8::UnicodeFonts;
        if text.trim().is_empty() {
            return None;
        }
        let lines: Vec<Vec<[u8; 8]>> = text
            .lines()
            .map(|l| {
                l.chars()
                    .map(|c| font8x8::BASIC_FONTS.get(c).unwrap_or([0; 8]))
                    .collect()
            })
            .collect();
        let dot = height_mm / 8.0;
        let cols = lines.iter().map(Vec::len).max().unwrap_or(0) as f64 * 8.0;
        let rows = (lines.len() * LINE_PITCH - (LINE_PITCH - 8)) as f64;
        Some(Self {
            lines,
            dot,
            top_left: [
                center_mm[0] - 0.5 * cols * dot,
                center_mm[1] + 0.5 * rows * dot,
            ],
        })
    }

    /// Whether the text block's rectangle meets the floor's box from `lo` to `hi`.
    fn overlaps(&self, lo: [f64; 2], hi: [f64; 2]) -> bool {
        let cols = self.lines.iter().map(Vec::len).max().unwrap_or(0) * 8;
        let rows = self.lines.len() * LINE_PITCH;
        let (x0, y1) = (self.top_left[0], self.top_left[1]);
        let (x1, y0) = (x0 + cols as f64 * self.dot, y1 - rows as f64 * self.dot);
        lo[0] <= x1 && hi[0] >= x0 && lo[1] <= y1 && hi[1] >= y0
    }

    /// Whether the floor point (x, y) is inked.
    pub fn inked(&self, x: f64, y: f64) -> bool {
        let col = (x - self.top_left[0]) / self.dot;
        let row = (self.top_left[1] - y) / self.dot;
        if !(col >= 0.0 && row >= 0.0) {
            return false;
        }
        let (col, row) = (col as usize, row as usize);
        let (line, dy) = (row / LINE_PITCH, row % LINE_PITCH);
        let (glyph, dx) = (col / 8, col % 8);
        dy < 8
            && self
                .lines
                .get(line)
                .and_then(|l| l.get(glyph))
                .is_some_and(|g| g[dy] >> dx & 1 == 1)
    }
}

/// ⌊w⌋, exactly, without the libm call that `f64::floor` is on the x86-64 baseline (it has no
/// SSE4.1 rounding instruction): truncation through i64, one step down for a negative
/// non-integer. From 2⁵² up every double is an integer; beyond that, and for NaN, `f64::floor`.
fn floor(w: f64) -> f64 {
    if !(w.abs() < 4_503_599_627_370_496.0) {
        return w.floor();
    }
    let t = w as i64 as f64;
    if t > w { t - 1.0 } else { t }
}

impl Floor {
    /// Where `ray` meets the floor's plane, whatever stands before it; `None` where it never
    /// does.
    pub fn point_along(&self, ray: &Ray) -> Option<DVec3> {
        (ray.dir.z < 0.0 && ray.origin.z > self.z)
            .then(|| ray.at((self.z - ray.origin.z) / ray.dir.z))
    }

    /// The albedo where `ray` meets the floor's plane ([`Self::point_along`]).
    pub fn albedo_along(&self, ray: &Ray) -> Option<DVec3> {
        self.point_along(ray).map(|p| self.albedo_at(p))
    }

    /// Whether the print (a grid line or the text) may lie in the floor's box from `lo` to
    /// `hi` (x and y, mm): false only where all of the box is plain paper. A grid line is the
    /// stripe |x − k·grid| < line_width/2 (and the same in y), so it meets [a, b] where some
    /// integer k lies in [(a − w/2)/grid, (b + w/2)/grid].
    pub fn print_within(&self, lo: [f64; 2], hi: [f64; 2]) -> bool {
        if self.text.as_ref().is_some_and(|t| t.overlaps(lo, hi)) {
            return true;
        }
        if !(self.grid > 0.0 && self.line_width > 0.0) {
            return false;
        }
        let half = 0.5 * self.line_width;
        let meets = |a: f64, b: f64| ((a - half) / self.grid).ceil() <= (b + half) / self.grid;
        meets(lo[0], hi[0]) || meets(lo[1], hi[1])
    }

    pub fn albedo_at(&self, p: DVec3) -> DVec3 {
        if self.text.as_ref().is_some_and(|t| t.inked(p.x, p.y)) {
            return self.line_albedo;
        }
        if self.grid > 0.0 && self.line_width > 0.0 {
            let near = |v: f64| {
                // The fraction as w − ⌊w⌋: `rem_euclid` is a software `fmod`.
                let w = v / self.grid;
                let f = (w - floor(w)) * self.grid;
                f.min(self.grid - f) < 0.5 * self.line_width
            };
            if near(p.x) || near(p.y) {
                return self.line_albedo;
            }
        }
        self.albedo
    }
}

/// A one-sided rectangle emitting uniform radiance towards `normal`.
impl Floor {
    pub(super) fn new(f: &description::FloorDesc) -> Self {
        Floor {
            z: f.z_mm,
            albedo: DVec3::from(f.albedo),
            grid: f.grid_mm,
            line_width: f.line_width_mm,
            line_albedo: DVec3::from(f.line_albedo),
            text: PrintedText::new(&f.text, f.text_height_mm, f.text_center_mm),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_without_libm_is_the_floor() {
        let mut rng = crate::sampling::Rng::new(3, 4);
        let big = 4_503_599_627_370_496.0;
        let mut cases = vec![0.0, -0.0, 1.0, -1.0, 0.5, -0.5, big, -big, 1e300, -1e300];
        cases.extend([big - 0.5, -big + 0.5, f64::INFINITY, f64::NEG_INFINITY]);
        for k in (-40..40).filter(|&k| k != 0) {
            let x = k as f64 * 0.25;
            cases.extend([
                x,
                f64::from_bits(x.to_bits() + 1),
                f64::from_bits(x.to_bits() - 1),
            ]);
        }
        for _ in 0..100_000 {
            cases.push((rng.next_f64() - 0.5) * 10f64.powi((rng.next_f64() * 40.0) as i32 - 10));
        }
        for w in cases {
            assert_eq!(floor(w), w.floor(), "{w}");
        }
        assert!(floor(f64::NAN).is_nan());
    }
}
