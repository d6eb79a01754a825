//! What a path carries from the camera: a per-channel scalar throughput (unpolarized
//! transport) or a per-channel Mueller matrix with its reference frame (polarized transport).
//! The path loop is written once over [`Transport`]; a render picks one with a `match`.

use glam::{DVec3, DVec4};

use crate::materials::{Absorption, Frame, Importance, Interaction};
use crate::optics::polarization::{Mueller, frame_basis, rotate_stokes_basis};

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
    /// Drops the secondary wavelengths after a dispersive refraction (pbrt-v4,
    /// `SampledWavelengths::TerminateSecondary`): the hero carries the estimate alone, ×4.
    fn terminate_secondary(&mut self);
    fn absorb(&mut self, a: &Absorption, light_dir: DVec3);
    /// A Lambertian bounce with albedo (per channel), already divided by its pdf; the next
    /// segment runs along `next_dir` (camera ray direction).
    fn diffuse(&mut self, albedo: DVec4, next_dir: DVec3);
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

    fn terminate_secondary(&mut self) {
        self.beta = DVec4::new(CHANNELS as f64 * self.beta.x, 0.0, 0.0, 0.0);
    }

    fn absorb(&mut self, a: &Absorption, _: DVec3) {
        self.beta *= a.unpolarized();
    }

    fn diffuse(&mut self, albedo: DVec4, _: DVec3) {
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

#[derive(Clone, Debug)]
pub struct Polarized {
    m: [Mueller; CHANNELS],
    frame: Frame,
    /// Channels that carry light (the others stay zero and are skipped).
    n: usize,
}

impl Polarized {
    /// M ← M · R, R taking Stokes vectors in basis `from` to the current basis.
    fn rotate_from(&mut self, from: Frame, light_dir: DVec3) {
        if let (Frame::Basis(from), Frame::Basis(cur)) = (from, self.frame)
            && from.dot(cur) < 1.0 - 1e-12
        {
            let r = rotate_stokes_basis(light_dir, from, cur);
            for m in &mut self.m[..self.n] {
                *m = *m * r;
            }
        }
    }
}

impl Transport for Polarized {
    fn start(frame_x: DVec3, channels: usize) -> Self {
        let n = channels.min(CHANNELS);
        Self {
            m: std::array::from_fn(|c| {
                if c < n {
                    Mueller::IDENTITY
                } else {
                    Mueller([[0.0; 4]; 4])
                }
            }),
            frame: Frame::Basis(frame_x),
            n,
        }
    }

    fn interact(&mut self, it: &Interaction, m: &[Mueller], light_dir: DVec3) {
        self.rotate_from(it.out_frame, light_dir);
        if let [shared] = m {
            let e = shared.scaled(it.weight);
            for mc in &mut self.m[..self.n] {
                *mc = *mc * e;
            }
        } else {
            for c in 0..self.n {
                self.m[c] = self.m[c] * m[c].scaled(it.weight);
            }
        }
        self.frame = it.in_frame;
    }

    fn terminate_secondary(&mut self) {
        self.m[0] = self.m[0].scaled(CHANNELS as f64);
        for m in &mut self.m[1..] {
            *m = Mueller([[0.0; 4]; 4]);
        }
    }

    fn absorb(&mut self, a: &Absorption, light_dir: DVec3) {
        match a {
            Absorption::Scalar(t) => {
                for c in 0..self.n {
                    self.m[c] = self.m[c].scaled(t[c]);
                }
            }
            Absorption::Diattenuator { frame_x, .. } | Absorption::Retarder { frame_x, .. } => {
                self.rotate_from(Frame::Basis(*frame_x), light_dir);
                for c in 0..self.n {
                    self.m[c] = self.m[c] * a.mueller(c);
                }
                self.frame = Frame::Basis(*frame_x);
            }
        }
    }

    fn diffuse(&mut self, albedo: DVec4, next_dir: DVec3) {
        // A Lambertian surface depolarizes: only the first column survives.
        for c in 0..self.n {
            for row in &mut self.m[c].0 {
                row[0] *= albedo[c];
                row[1] = 0.0;
                row[2] = 0.0;
                row[3] = 0.0;
            }
        }
        self.frame = Frame::Basis(frame_basis(-next_dir));
    }

    fn scale(&mut self, s: f64) {
        for m in &mut self.m[..self.n] {
            *m = m.scaled(s);
        }
    }

    fn throughput(&self) -> DVec4 {
        DVec4::from(std::array::from_fn::<f64, 4, _>(|c| self.m[c].0[0][0]))
    }

    fn importance(&self) -> Option<Importance> {
        match self.frame {
            Frame::Basis(frame_x) => Some(Importance {
                stokes: self.m[0].0[0],
                frame_x,
            }),
            Frame::Mode => None,
        }
    }

    fn add_unpolarized(&self, out: &mut StokesCh, l: DVec4) {
        for c in 0..CHANNELS {
            for i in 0..4 {
                out[c][i] += self.m[c].0[i][0] * l[c];
            }
        }
    }

    fn add_linear(&self, out: &mut StokesCh, l: DVec4, axis: DVec3, light_dir: DVec3) {
        let mut t = self.clone();
        t.rotate_from(Frame::Basis(axis), light_dir);
        for c in 0..CHANNELS {
            for i in 0..4 {
                out[c][i] += 0.5 * l[c] * (t.m[c].0[i][0] + t.m[c].0[i][1]);
            }
        }
    }
}
