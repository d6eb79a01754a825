//! What a path carries from the camera: a per-channel scalar throughput (unpolarized
//! transport) or a per-channel Mueller matrix with its reference frame (polarized transport).
//! The path loop is written once over [`Transport`]; a render picks one with a `match`.

use glam::{DVec3, DVec4};

use crate::materials::{Absorption, Frame, Importance, Interaction};
use crate::optics::polarization::{Mueller, stokes_basis_rotation};

/// Per-channel (linear sRGB) Stokes vectors S0…S3 arriving at the camera, in the camera frame.
pub type StokesRgb = [[f64; 4]; 3];

/// Number of channels a path carries: the three linear-sRGB channels (the fourth unused), or
/// four hero wavelengths.
pub const CHANNELS: usize = 4;

/// Per-channel values along a path.
pub type Channels4 = DVec4;

/// Stokes vectors per path channel, before the conversion to linear sRGB.
pub type StokesCh = [[f64; 4]; CHANNELS];

pub trait Transport: Clone {
    /// At the camera; `frame_x` is the camera frame's x axis for this ray (⟂ the ray).
    /// `channels`: how many channels carry light (3 in RGB, whose fourth is unused, 4 with
    /// wavelengths); the others start at zero, so that they neither cost work nor keep a
    /// path alive in Russian roulette (an unused channel that never absorbs would).
    fn start(frame_x: DVec3, channels: usize) -> Self;
    /// One interface event, with the Mueller matrix of each channel (they differ only for
    /// dispersive stones); `light_dir` is the direction the light travels on the segment
    /// between this event and the camera side (−camera ray).
    /// `m` holds one matrix shared by all channels, or one per channel.
    fn interact(&mut self, it: &Interaction, m: &[Mueller], light_dir: DVec3);
    /// Keeps channel `c` alone, times `weight`, as channel 0 (the hero), the others zero: at
    /// a dispersive refraction the wavelengths' paths part (pbrt-v4's
    /// `SampledWavelengths::TerminateSecondary` is `keep_channel(0, 4)`; a wavelength
    /// sub-path of [`super`] keeps its own channel).
    fn keep_channel(&mut self, c: usize, weight: f64);
    fn absorb(&mut self, a: &Absorption, light_dir: DVec3);
    /// A Lambertian bounce with albedo (per channel), already divided by its pdf.
    fn diffuse(&mut self, albedo: DVec4);
    /// Multiplies every channel (Russian roulette survival).
    fn scale(&mut self, s: f64);
    /// Per-channel weight for unpolarized light (Russian roulette, statistics).
    fn throughput(&self) -> DVec4;
    /// The hero channel's polarization sensitivity, for choosing crystal branches.
    fn importance(&self) -> Option<Importance>;
    /// Adds unpolarized radiance `l` (per channel) arriving along the current segment.
    fn add_unpolarized(&self, out: &mut StokesCh, l: DVec4);
    /// Adds radiance `l` fully linearly polarised along `axis` (⟂ `light_dir`).
    fn add_linear(&self, out: &mut StokesCh, l: DVec4, axis: DVec3, light_dir: DVec3);
}

#[derive(Clone, Debug)]
pub struct Scalar {
    beta: DVec4,
}

impl Transport for Scalar {
    fn start(_: DVec3, channels: usize) -> Self {
        Self {
            beta: DVec4::from(std::array::from_fn(
                |c| if c < channels { 1.0 } else { 0.0 },
            )),
        }
    }

    fn interact(&mut self, it: &Interaction, m: &[Mueller], _: DVec3) {
        // A crystal eigenwave is the pure state (1, 1, 0, 0) of its own frame.
        for c in 0..CHANNELS {
            let m = &m[c.min(m.len() - 1)].0;
            let k = match it.in_frame {
                Frame::Mode => m[0][0] + m[0][1],
                Frame::Basis(_) => m[0][0],
            };
            self.beta[c] *= k * it.weight;
        }
    }

    fn keep_channel(&mut self, c: usize, weight: f64) {
        self.beta = DVec4::new(weight * self.beta[c], 0.0, 0.0, 0.0);
    }

    fn absorb(&mut self, a: &Absorption, _: DVec3) {
        self.beta *= a.unpolarized();
    }

    fn diffuse(&mut self, albedo: DVec4) {
        self.beta *= albedo;
    }

    fn scale(&mut self, s: f64) {
        self.beta *= s;
    }

    fn throughput(&self) -> DVec4 {
        self.beta
    }

    fn importance(&self) -> Option<Importance> {
        None
    }

    fn add_unpolarized(&self, out: &mut StokesCh, l: DVec4) {
        for c in 0..CHANNELS {
            out[c][0] += self.beta[c] * l[c];
        }
    }

    fn add_linear(&self, out: &mut StokesCh, l: DVec4, _: DVec3, _: DVec3) {
        self.add_unpolarized(out, l);
    }
}

/// A polarized path's Mueller matrices (camera side first), one per channel.
///
/// While every event and absorption of the path has treated the channels alike up to a
/// scalar (a stone without dispersion, absorption along eigenwaves, a Lambertian floor),
/// the channels' matrices are one matrix times a per-channel factor, and the path keeps
/// them so: a quarter of the 4×4 products. A per-channel event (a dispersive mirror
/// reflection, a diattenuating or retarding segment) expands them once and for all.
// The state lives on one path's stack; boxing the large variant would allocate per path.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
enum Matrices {
    /// Channel c carries `scale[c] · m`.
    Shared {
        m: Mueller,
        scale: DVec4,
    },
    PerChannel([Mueller; CHANNELS]),
}

#[derive(Clone, Debug)]
pub struct Polarized {
    m: Matrices,
    frame: Frame,
    /// Every column of the matrices but the first is zero: after a Lambertian bounce, until
    /// the next event. The polarization of the light arriving then does not matter, so a
    /// change of frame leaves the matrices as they are (a rotation's first row is
    /// (1, 0, 0, 0)), `frame` is not kept up (it was a square root and two divisions per
    /// floor bounce), and branch choices need no importance.
    depolarized: bool,
    /// Channels that carry light (the others stay zero and are skipped).
    n: usize,
}

impl Polarized {
    /// M ← M · R, R taking Stokes vectors in basis `from` to the current basis.
    fn rotate_from(&mut self, from: Frame, light_dir: DVec3) {
        if self.depolarized {
            return;
        }
        if let (Frame::Basis(from), Frame::Basis(cur)) = (from, self.frame)
            && from.dot(cur) < 1.0 - 1e-12
        {
            let (c, s) = stokes_basis_rotation(light_dir, from, cur);
            match &mut self.m {
                Matrices::Shared { m, .. } => m.rotate_columns(c, s),
                Matrices::PerChannel(ms) => {
                    for m in &mut ms[..self.n] {
                        m.rotate_columns(c, s);
                    }
                }
            }
        }
    }

    /// The channels' own matrices, from here on.
    fn per_channel(&mut self) -> &mut [Mueller; CHANNELS] {
        if let Matrices::Shared { m, scale } = self.m {
            self.m = Matrices::PerChannel(std::array::from_fn(|c| m.scaled(scale[c])));
        }
        match &mut self.m {
            Matrices::PerChannel(ms) => ms,
            Matrices::Shared { .. } => unreachable!("expanded above"),
        }
    }

    /// Column `col` of channel `c`'s matrix.
    fn column(&self, c: usize, col: usize) -> [f64; 4] {
        match &self.m {
            Matrices::Shared { m, scale } => std::array::from_fn(|i| m.0[i][col] * scale[c]),
            Matrices::PerChannel(ms) => std::array::from_fn(|i| ms[c].0[i][col]),
        }
    }
}

impl Transport for Polarized {
    fn start(frame_x: DVec3, channels: usize) -> Self {
        let n = channels.min(CHANNELS);
        Self {
            m: Matrices::Shared {
                m: Mueller::IDENTITY,
                scale: DVec4::from(std::array::from_fn(|c| if c < n { 1.0 } else { 0.0 })),
            },
            frame: Frame::Basis(frame_x),
            depolarized: false,
            n,
        }
    }

    fn interact(&mut self, it: &Interaction, m: &[Mueller], light_dir: DVec3) {
        self.rotate_from(it.out_frame, light_dir);
        match (&mut self.m, m) {
            (Matrices::Shared { m, scale }, [shared]) => {
                // After a Lambertian bounce only the first column is non-zero.
                *m = if self.depolarized {
                    m.first_column_times(shared)
                } else {
                    *m * *shared
                };
                *scale *= it.weight;
            }
            (Matrices::PerChannel(ms), [shared]) => {
                let e = shared.scaled(it.weight);
                for mc in &mut ms[..self.n] {
                    *mc = *mc * e;
                }
            }
            _ => {
                let n = self.n;
                let ms = self.per_channel();
                for c in 0..n {
                    ms[c] = ms[c] * m[c].scaled(it.weight);
                }
            }
        }
        self.frame = it.in_frame;
        self.depolarized = false;
    }

    fn keep_channel(&mut self, c: usize, weight: f64) {
        match &mut self.m {
            Matrices::Shared { scale, .. } => {
                *scale = DVec4::new(weight * scale[c], 0.0, 0.0, 0.0);
            }
            Matrices::PerChannel(ms) => {
                ms[0] = ms[c].scaled(weight);
                for m in &mut ms[1..] {
                    *m = Mueller([[0.0; 4]; 4]);
                }
            }
        }
    }

    fn absorb(&mut self, a: &Absorption, light_dir: DVec3) {
        match (a, &mut self.m) {
            (Absorption::Scalar(t), Matrices::Shared { scale, .. }) => *scale *= *t,
            (Absorption::Scalar(t), Matrices::PerChannel(ms)) => {
                for c in 0..self.n {
                    ms[c] = ms[c].scaled(t[c]);
                }
            }
            (
                Absorption::Diattenuator { frame_x, .. }
                | Absorption::Retarder { frame_x, .. }
                | Absorption::Dephased { frame_x, .. },
                _,
            ) => {
                self.rotate_from(Frame::Basis(*frame_x), light_dir);
                let n = self.n;
                let ms = self.per_channel();
                for c in 0..n {
                    ms[c] = ms[c] * a.mueller(c);
                }
                self.frame = Frame::Basis(*frame_x);
                self.depolarized = false;
            }
        }
    }

    fn diffuse(&mut self, albedo: DVec4) {
        // A Lambertian surface depolarizes: only the first column survives.
        let depolarize = |m: &mut Mueller, a: f64| {
            for row in &mut m.0 {
                row[0] *= a;
                row[1] = 0.0;
                row[2] = 0.0;
                row[3] = 0.0;
            }
        };
        match &mut self.m {
            Matrices::Shared { m, scale } => {
                depolarize(m, 1.0);
                *scale *= albedo;
            }
            Matrices::PerChannel(ms) => {
                for c in 0..self.n {
                    depolarize(&mut ms[c], albedo[c]);
                }
            }
        }
        self.depolarized = true;
    }

    fn scale(&mut self, s: f64) {
        match &mut self.m {
            Matrices::Shared { scale, .. } => *scale *= s,
            Matrices::PerChannel(ms) => {
                for m in &mut ms[..self.n] {
                    *m = m.scaled(s);
                }
            }
        }
    }

    fn throughput(&self) -> DVec4 {
        match &self.m {
            Matrices::Shared { m, scale } => *scale * m.0[0][0],
            Matrices::PerChannel(ms) => DVec4::from(std::array::from_fn(|c| ms[c].0[0][0])),
        }
    }

    fn importance(&self) -> Option<Importance> {
        if self.depolarized {
            return None;
        }
        match self.frame {
            Frame::Basis(frame_x) => Some(Importance {
                stokes: match &self.m {
                    Matrices::Shared { m, scale } => m.0[0].map(|v| v * scale.x),
                    Matrices::PerChannel(ms) => ms[0].0[0],
                },
                frame_x,
            }),
            Frame::Mode => None,
        }
    }

    fn add_unpolarized(&self, out: &mut StokesCh, l: DVec4) {
        // One match for all channels (not one per channel through `column`): this runs at
        // every light and sky a path reaches.
        match &self.m {
            Matrices::Shared { m, scale } => {
                for (c, o) in out.iter_mut().enumerate().take(self.n) {
                    let k = scale[c] * l[c];
                    for i in 0..4 {
                        o[i] += m.0[i][0] * k;
                    }
                }
            }
            Matrices::PerChannel(ms) => {
                for (c, o) in out.iter_mut().enumerate().take(self.n) {
                    for i in 0..4 {
                        o[i] += ms[c].0[i][0] * l[c];
                    }
                }
            }
        }
    }

    fn add_linear(&self, out: &mut StokesCh, l: DVec4, axis: DVec3, light_dir: DVec3) {
        let mut t = self.clone();
        t.rotate_from(Frame::Basis(axis), light_dir);
        for (c, o) in out.iter_mut().enumerate().take(self.n) {
            let (c0, c1) = (t.column(c, 0), t.column(c, 1));
            for i in 0..4 {
                o[i] += 0.5 * l[c] * (c0[i] + c1[i]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::polarization::{diattenuator, linear_retarder};

    fn event(m: Mueller, out_x: DVec3, in_frame: Frame, weight: f64) -> Interaction {
        Interaction {
            dir: DVec3::Z,
            inside: None,
            mueller: m,
            in_frame,
            out_frame: Frame::Basis(out_x),
            weight,
        }
    }

    /// Two frame axes ⟂ z and two elements that both retard and diattenuate.
    fn elements() -> (DVec3, DVec3, [Mueller; 2]) {
        let m1 = linear_retarder(0.3, 1.1) * diattenuator(0.9, 0.4);
        let m2 = diattenuator(0.7, 0.2) * linear_retarder(-0.8, 0.5);
        (DVec3::X, DVec3::new(0.8, 0.6, 0.0), [m1, m2])
    }

    /// A dichroic segment (weak-absorption diattenuator) with its o-axis along `frame_x`.
    fn dichroic(frame_x: DVec3) -> Absorption {
        Absorption::Diattenuator {
            t_o: DVec4::splat(0.9),
            t_e: DVec4::new(0.2, 0.3, 0.4, 0.5),
            frame_x,
        }
    }

    fn outputs(t: &Polarized) -> (StokesCh, DVec4, Option<[f64; 4]>) {
        let mut out = [[0.0; 4]; CHANNELS];
        t.add_unpolarized(&mut out, DVec4::new(1.0, 0.7, 0.3, 0.2));
        t.add_linear(
            &mut out,
            DVec4::new(0.5, 0.4, 0.9, 1.1),
            DVec3::new(0.6, 0.8, 0.0),
            DVec3::Z,
        );
        (out, t.throughput(), t.importance().map(|i| i.stokes))
    }

    fn close(a: &Polarized, b: &Polarized) {
        let ((oa, ta, ia), (ob, tb, ib)) = (outputs(a), outputs(b));
        for c in 0..CHANNELS {
            for i in 0..4 {
                assert!((oa[c][i] - ob[c][i]).abs() < 1e-12, "{oa:?} vs {ob:?}");
            }
        }
        assert!((ta - tb).abs().max_element() < 1e-12, "{ta} vs {tb}");
        match (ia, ib) {
            (Some(x), Some(y)) => (0..4).for_each(|i| assert!((x[i] - y[i]).abs() < 1e-12)),
            (None, None) => {}
            _ => panic!("importance {ia:?} vs {ib:?}"),
        }
    }

    /// After a Lambertian bounce the path skips frame changes (a rotation leaves a matrix
    /// whose columns but the first are zero as it is) and asks for no importance; it goes on
    /// exactly as a path that kept a frame and rotated, through the next event, an absorption
    /// and polarized light.
    #[test]
    fn depolarized_paths_equal_paths_that_rotate() {
        let (x, tilted, [m1, m2]) = elements();
        let mut fast = Polarized::start(x, 4);
        fast.interact(&event(m1, tilted, Frame::Basis(x), 2.0), &[m1], DVec3::Z);
        fast.diffuse(DVec4::new(0.8, 0.6, 0.4, 0.2));
        assert!(fast.depolarized && fast.importance().is_none());
        // The reference keeps a frame ⟂ the next segment and rotates out of it.
        let mut reference = fast.clone();
        reference.depolarized = false;
        reference.frame = Frame::Basis(DVec3::new(0.6, -0.8, 0.0));
        let linear = reference.importance().map(|i| i.stokes);
        assert!(linear.is_some_and(|s| s[1] == 0.0 && s[2] == 0.0 && s[3] == 0.0));
        let mut out = [[[0.0; 4]; CHANNELS]; 2];
        for (t, o) in [&mut fast, &mut reference].into_iter().zip(&mut out) {
            t.add_linear(o, DVec4::new(0.5, 0.4, 0.9, 1.1), tilted, DVec3::Z);
        }
        assert_eq!(out[0], out[1]);
        for t in [&mut fast, &mut reference] {
            t.interact(&event(m2, tilted, Frame::Basis(x), 1.5), &[m2], DVec3::Z);
            t.absorb(&dichroic(tilted), DVec3::Z);
        }
        assert!(!fast.depolarized);
        close(&fast, &reference);
    }

    /// The shared form (one matrix, per-channel factors) gives what per-channel matrices give,
    /// through every operation a path meets, before and after the expansion that a
    /// per-channel event forces.
    #[test]
    fn shared_matrices_equal_per_channel_ones() {
        let (x, tilted, [m1, m2]) = elements();
        for channels in [3, 4] {
            let mut shared = Polarized::start(x, channels);
            let mut expanded = shared.clone();
            expanded.per_channel();
            let steps: [&dyn Fn(&mut Polarized); 7] = [
                &|t| t.interact(&event(m1, tilted, Frame::Basis(x), 2.0), &[m1], DVec3::Z),
                &|t| {
                    t.absorb(
                        &Absorption::Scalar(DVec4::new(0.9, 0.5, 0.25, 0.8)),
                        DVec3::Z,
                    )
                },
                &|t| t.interact(&event(m2, x, Frame::Basis(tilted), 1.5), &[m2], DVec3::Z),
                &|t| t.scale(3.0),
                &|t| t.diffuse(DVec4::new(0.8, 0.6, 0.4, 0.2)),
                &|t| t.interact(&event(m1, x, Frame::Mode, 1.2), &[m1], DVec3::Z),
                &|t| t.keep_channel(2, 4.0),
            ];
            for step in steps {
                step(&mut shared);
                step(&mut expanded);
                assert!(matches!(shared.m, Matrices::Shared { .. }));
                close(&shared, &expanded);
            }
            // A per-channel event expands the shared form; both go on alike.
            let mut shared = Polarized::start(x, channels);
            let mut expanded = shared.clone();
            expanded.per_channel();
            let per = [m1, m2, m1 * m2, m2 * m1];
            for t in [&mut shared, &mut expanded] {
                t.interact(&event(m1, tilted, Frame::Basis(x), 2.0), &[m1], DVec3::Z);
                t.interact(&event(m1, x, Frame::Basis(tilted), 1.0), &per, DVec3::Z);
                t.absorb(&dichroic(tilted), DVec3::Z);
            }
            assert!(matches!(shared.m, Matrices::PerChannel(_)));
            close(&shared, &expanded);
        }
    }
}
