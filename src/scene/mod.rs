//! Scenes: the file format people write ([`description`]), reading it with located errors
//! ([`load`]), and the immutable, world-space [`Scene`] the renderer reads.

mod coherence;
pub mod description;
pub mod embedded;
mod error;
mod floor;
pub mod formats;
pub mod instruments;
pub mod library;
pub mod load;
mod locate;
pub mod presets;
pub mod shipped;

use glam::{DQuat, DVec3, EulerRot};

use crate::geometry::{Ray, Shape};
use crate::materials::{AbsorptionModel, Coherence, CrystalModel, Material, Models};
pub use description::SceneDesc;
use description::{AbsorptionSwitch, ColourSwitch, CrystalSwitch, Switch};
pub use floor::{Floor, PrintedText};
pub use formats::load_desc;
pub use load::{SceneError, load_file, parse};

/// The built-in default scene, also shipped as `scenes/tourmaline.toml`.
pub const DEFAULT_SCENE_TOML: &str = include_str!("../../scenes/tourmaline.toml");

/// The default scene, parsed. It is compiled in and tested, so this cannot fail at run time.
pub fn default_desc() -> SceneDesc {
    match parse(DEFAULT_SCENE_TOML, "scenes/tourmaline.toml", &[]) {
        Ok(d) => d,
        Err(e) => panic!("the built-in scene is invalid (a test guards this): {e}"),
    }
}

#[derive(Clone, Debug)]
pub struct Camera {
    origin: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    /// Half extents of the image plane at unit distance (perspective) or in mm (orthographic).
    half_w: f64,
    half_h: f64,
    projection: description::Projection,
    /// Conoscopic: sin of the cone's half-angle, and the distance of the ray origins before
    /// the look-at point they all pass through.
    sin_cone: f64,
    field_distance: f64,
    /// The compensator's retardation, nm.
    compensator_nm: Option<f64>,
    /// The full image's size; with a crop window the rendered image is a magnified part of it.
    width: u32,
    height: u32,
    /// Crop window: rendered (x, y) is full-image (x0 + x·inv_zoom, y0 + y·inv_zoom).
    x0: f64,
    y0: f64,
    inv_zoom: f64,
}

impl Camera {
    pub fn new(desc: &description::CameraDesc, width: u32, height: u32) -> Self {
        let (width, height, x0, y0, inv_zoom) = match desc.crop {
            Some(c) => (c.full_width, c.full_height, c.x0, c.y0, 1.0 / c.zoom),
            None => (width, height, 0.0, 0.0, 1.0),
        };
        let origin = DVec3::from(desc.position_mm);
        let forward = (DVec3::from(desc.look_at_mm) - origin).normalize();
        let right = forward.cross(DVec3::from(desc.up)).normalize();
        let up = right.cross(forward);
        let aspect = width as f64 / height as f64;
        let (half_w, half_h) = match desc.projection {
            description::Projection::Perspective => {
                let h = (0.5 * desc.fov_deg.to_radians()).tan();
                (h * aspect, h)
            }
            description::Projection::Orthographic => {
                let w = 0.5 * desc.view_width_mm;
                (w, w / aspect)
            }
            // The unit disc fits the shorter side.
            description::Projection::Conoscopic => (aspect.max(1.0), (1.0 / aspect).max(1.0)),
        };
        Self {
            origin,
            forward,
            right,
            up,
            half_w,
            half_h,
            projection: desc.projection,
            sin_cone: desc.cone_deg.to_radians().sin(),
            field_distance: (DVec3::from(desc.look_at_mm) - origin).length(),
            compensator_nm: desc
                .compensator
                .map(description::Compensator::retardation_nm),
            width,
            height,
            x0,
            y0,
            inv_zoom,
        }
    }

    /// The ray through film position (x, y) in pixels, (0, 0) the top-left corner; `None`
    /// outside a conoscopic image's disc, where the camera sees nothing.
    pub fn ray(&self, x: f64, y: f64) -> Option<Ray> {
        let (x, y) = (self.x0 + x * self.inv_zoom, self.y0 + y * self.inv_zoom);
        let sx = (2.0 * x / self.width as f64 - 1.0) * self.half_w;
        let sy = (1.0 - 2.0 * y / self.height as f64) * self.half_h;
        Some(match self.projection {
            description::Projection::Orthographic => {
                Ray::new(self.origin + self.right * sx + self.up * sy, self.forward)
            }
            description::Projection::Perspective => Ray::new(
                self.origin,
                (self.forward + self.right * sx + self.up * sy).normalize(),
            ),
            description::Projection::Conoscopic => {
                let r2 = sx * sx + sy * sy;
                if r2 > 1.0 {
                    return None;
                }
                // The light arrives travelling along (sin θ · (sx, sy)/r, cos θ) in the
                // image's (right, up, towards the camera) axes; the camera ray goes against it.
                let (tx, ty) = (sx * self.sin_cone, sy * self.sin_cone);
                let cos = (1.0 - (tx * tx + ty * ty)).max(0.0).sqrt();
                let dir = (self.forward * cos - self.right * tx - self.up * ty).normalize();
                let field = self.origin + self.forward * self.field_distance;
                Ray::new(field - dir * self.field_distance, dir)
            }
        })
    }

    pub fn forward(&self) -> DVec3 {
        self.forward
    }

    /// Where a perspective camera sees world point `p`: the camera ray toward it, its length,
    /// the film position (rendered pixels, as [`Camera::ray`] takes them) and the pixel area
    /// per unit solid angle there, du/dω = W·H / (4·h_w·h_h·z⁻²·cos³θ) with θ the ray's
    /// angle from the view axis, h the image plane's half extents at unit distance and z the
    /// crop's zoom (the film's area element on a plane at unit distance is dω/cos³θ; Veach
    /// 1997, §10.2, and pbrt-v4 §5.2.3 for the same importance). `None` for the other
    /// projections, whose pixels see along one direction each (a light path cannot reach
    /// them), and behind the camera.
    pub fn look_at_point(&self, p: DVec3) -> Option<FilmPoint> {
        if self.projection != description::Projection::Perspective {
            return None;
        }
        let v = p - self.origin;
        let dist = v.length();
        let d = v / dist;
        let cos = d.dot(self.forward);
        if !(cos > 1e-6) {
            return None;
        }
        let (sx, sy) = (d.dot(self.right) / cos, d.dot(self.up) / cos);
        let full_x = (sx / self.half_w + 1.0) * 0.5 * self.width as f64;
        let full_y = (1.0 - sy / self.half_h) * 0.5 * self.height as f64;
        let zoom = 1.0 / self.inv_zoom;
        Some(FilmPoint {
            ray: Ray::new(self.origin, d),
            dist,
            x: (full_x - self.x0) * zoom,
            y: (full_y - self.y0) * zoom,
            pixels_per_sr: self.width as f64 * self.height as f64 * zoom * zoom
                / (4.0 * self.half_w * self.half_h * cos * cos * cos),
        })
    }

    /// A world direction in image coordinates: (towards the right, towards the top).
    pub fn project(&self, v: DVec3) -> (f64, f64) {
        (v.dot(self.right), v.dot(self.up))
    }

    /// The x axis of the camera's Stokes frame for light arriving against `dir`: the image's
    /// right, made perpendicular to the ray (y is then the image's up).
    pub fn frame_x(&self, dir: DVec3) -> DVec3 {
        (self.right - dir * self.right.dot(dir)).normalize()
    }

    /// The compensator seen by a camera ray along `dir`: its retardation (nm) and its fast
    /// axis, at 135° (the slow axis at 45°), made perpendicular to the ray.
    pub fn compensator(&self, dir: DVec3) -> Option<(f64, DVec3)> {
        let nm = self.compensator_nm?;
        let fast = self.up - self.right;
        let axis = (fast - dir * fast.dot(dir)).try_normalize()?;
        Some((nm, axis))
    }
}

/// A world point as a perspective camera sees it ([`Camera::look_at_point`]).
#[derive(Clone, Copy, Debug)]
pub struct FilmPoint {
    /// From the camera toward the point.
    pub ray: Ray,
    pub dist: f64,
    /// Film position in rendered pixels, (0, 0) the top-left corner.
    pub x: f64,
    pub y: f64,
    /// Rendered pixel area per steradian of camera rays there.
    pub pixels_per_sr: f64,
}

#[derive(Clone, Debug)]
pub struct Gem {
    pub solid: Shape,
    pub material: Material,
}

#[derive(Clone, Debug)]
pub struct RectLight {
    pub center: DVec3,
    /// Half edge vectors.
    pub half_u: DVec3,
    pub half_v: DVec3,
    pub normal: DVec3,
    pub radiance: DVec3,
    /// `radiance` prepared for spectral paths.
    pub emission: crate::spectrum::Emission,
    pub area: f64,
    /// Axis of a polarizing sheet over the light (unit, ⟂ normal), if any.
    pub polarizer: Option<DVec3>,
}

impl RectLight {
    /// Distance to the front face along the ray, if the ray hits it within `t_max`.
    pub fn hit(&self, ray: &Ray, t_max: f64) -> Option<f64> {
        self.hit_side(ray, t_max, true)
    }

    /// Distance along the ray to the face the ray meets from the side `front` names: a path
    /// traced from a light meets a softbox from behind exactly where the same path traced
    /// from the camera meets it from the front.
    pub fn hit_side(&self, ray: &Ray, t_max: f64, front: bool) -> Option<f64> {
        let denom = ray.dir.dot(self.normal);
        if (denom >= 0.0) == front || denom == 0.0 {
            return None;
        }
        let t = (self.center - ray.origin).dot(self.normal) / denom;
        if !(t > 0.0 && t < t_max) {
            return None;
        }
        let p = ray.at(t) - self.center;
        let u = p.dot(self.half_u) / self.half_u.length_squared();
        let v = p.dot(self.half_v) / self.half_v.length_squared();
        (u.abs() <= 1.0 && v.abs() <= 1.0).then_some(t)
    }

    /// A point on the light for uniform (u, v) in [0, 1)².
    pub fn sample(&self, u: f64, v: f64) -> DVec3 {
        self.center + self.half_u * (2.0 * u - 1.0) + self.half_v * (2.0 * v - 1.0)
    }
}

/// Radiance arriving from directions that hit nothing.
#[derive(Clone, Debug)]
pub struct Dome {
    pub model: description::DomeModel,
    pub zenith: DVec3,
    pub horizon: DVec3,
    pub ground: DVec3,
    /// Unit direction from the scene's centre to the observer, and cos of the shadow's
    /// half-angle (the shadow is where dir · towards_eye > cos).
    pub towards_eye: DVec3,
    pub head_shadow_cos: f64,
}

impl Dome {
    pub fn radiance(&self, dir: DVec3) -> DVec3 {
        if dir.dot(self.towards_eye) > self.head_shadow_cos {
            return DVec3::ZERO;
        }
        if dir.z < 0.0 {
            return self.ground;
        }
        match self.model {
            description::DomeModel::Gradient => self.horizon.lerp(self.zenith, dir.z),
            description::DomeModel::Iso => self.zenith,
            description::DomeModel::Cos => self.zenith * dir.z,
        }
    }
}

/// Everything the renderer reads, in world space (mm). Immutable; shared behind an `Arc`.
#[derive(Clone, Debug)]
pub struct Scene {
    pub desc: SceneDesc,
    pub camera: Camera,
    pub gems: Vec<Gem>,
    pub floor: Option<Floor>,
    pub lights: Vec<RectLight>,
    pub dome: Dome,
    /// What camera rays that escape see instead of the dome.
    pub background: Option<DVec3>,
    /// The polarizer in front of the lens once the instrument is applied (a polariscope adds a
    /// crossed analyzer); what a saved image is seen through.
    pub analyzer_deg: Option<f64>,
    pub width: u32,
    pub height: u32,
    pub max_depth: u32,
    pub seed: u64,
    /// Wavelength sub-paths past a dispersive refraction (`render.wavelength_paths`).
    pub wavelength_paths: u32,
    /// The camera's first facet follows its reflection too (`render.split_reflection`).
    pub split_reflection: bool,
    /// Per stone: a camera path inside it follows its ways out beside its internal
    /// reflections (`render.split_exits`, [`splits_exits`]).
    pub split_exits: Vec<bool>,
    /// Per softbox: its caustics are traced from it ([`description::Caustics::Light`]), and
    /// camera paths that see the floor leave to it what reaches it through a stone.
    pub traced_lights: Vec<bool>,
    /// The physical model this render uses, resolved from the switches.
    pub models: Models,
    /// Why each model was chosen (for the viewer's status).
    pub model_reasons: Vec<String>,
}

impl Scene {
    /// Builds the stones' exit lists now rather than beside the first samples
    /// ([`crate::geometry::convex::ConvexSolid::list_exits_now`]): an offline render's
    /// instructions are then the same from run to run, while the viewer shows its first pass
    /// without waiting for them.
    pub fn list_exits_now(&self) {
        for gem in &self.gems {
            if let Shape::Convex(solid) = &gem.solid {
                solid.list_exits_now();
            }
        }
    }

    /// Builds the world-space scene. The description must have passed validation
    /// ([`load::validate`]); a cut that fails to close is reported, not unwrapped.
    pub fn build(desc: &SceneDesc) -> Result<Self, String> {
        if let Some((key, msg)) = load::validate(desc).into_iter().next() {
            return Err(format!("{key}: {msg}"));
        }
        // The instrument rewrites the description; the scene keeps the user's own.
        let user = desc;
        let effective = desc.effective();
        let desc: &SceneDesc = &effective;
        let r = &desc.render;
        let mut gems = place_gems(desc)?;
        let floor = desc.floor.as_ref().map(Floor::new);
        let turn = desc.lighting.rotation_deg.to_radians();
        let lights: Vec<RectLight> = desc
            .lighting
            .softbox
            .iter()
            .map(|s| RectLight::softbox(s, turn))
            .collect();
        let camera = Camera::new(&desc.camera, r.width, r.height);
        let coherence_reasons = coherence::set_coherence(&mut gems, desc);
        let (models, mut model_reasons) = resolve_models(desc, &gems, &lights);
        model_reasons.extend(coherence_reasons);
        let traced_lights = traced_lights(desc, &camera, floor.is_some(), &lights, &gems);
        if traced_lights.contains(&true) {
            model_reasons.push("caustics: also traced from the softboxes".into());
        }
        let split_exits: Vec<bool> = gems
            .iter()
            .map(|g| splits_exits(r.split_exits, &g.material))
            .collect();
        if r.split_exits == Switch::Auto && split_exits.contains(&true) {
            model_reasons.push("ways out split: a stone of index 2 or more".into());
        }
        Ok(Self {
            models,
            model_reasons,
            desc: user.clone(),
            camera,
            gems,
            floor,
            lights,
            background: desc.lighting.background.map(DVec3::from),
            analyzer_deg: desc.camera.polarizer_deg,
            dome: Dome::new(&desc.lighting.dome, &desc.camera),
            width: r.width,
            height: r.height,
            max_depth: r.max_depth,
            seed: r.seed,
            wavelength_paths: r.wavelength_paths,
            split_reflection: r.split_reflection,
            split_exits,
            traced_lights,
        })
    }
}

/// Mean index (n_o + n_e)/2 from which `render.split_exits = "auto"` follows a stone's ways
/// out beside its internal reflections: on the diamond (2.42) at 400×400 the raw image's
/// seed-to-seed ΔE² fell ÷3.2 for 1.6× the time per sample; on the sapphire (1.76), the
/// calcite rhomb (1.57) and the tourmaline (1.63) by 6–13 % for up to 1.45× the time
/// (docs/performance.md, "The ways out of a stone split").
pub const EXIT_SPLIT_INDEX: f64 = 2.0;

/// Whether a stone of `material` has its ways out split under `switch` ([`EXIT_SPLIT_INDEX`]).
pub fn splits_exits(switch: Switch, material: &Material) -> bool {
    match switch {
        Switch::On => true,
        Switch::Off => false,
        Switch::Auto => material.isotropic_index(CrystalModel::IsotropicMean) >= EXIT_SPLIT_INDEX,
    }
}

/// Which softboxes trace their caustics ([`Scene::traced_lights`]): with
/// `render.caustics = "light"`, a floor, a stone and a perspective camera, every softbox
/// without a polarizing sheet. A polarized softbox's light needs the whole first
/// column of the reversed path's Mueller matrix, which the camera-side transport does not
/// keep: its caustics stay with the camera paths.
fn traced_lights(
    desc: &SceneDesc,
    camera: &Camera,
    floor: bool,
    lights: &[RectLight],
    gems: &[Gem],
) -> Vec<bool> {
    let on = desc.render.caustics == description::Caustics::Light
        && floor
        && !gems.is_empty()
        && camera.projection == description::Projection::Perspective;
    lights.iter().map(|l| on && l.polarizer.is_none()).collect()
}

/// The stones in world space: each cut at its size, turned by its rotation and the camera's
/// rock, at its position, with its optics turned the same way (not yet coherent: see
/// [`coherence::set_coherence`]).
fn place_gems(desc: &SceneDesc) -> Result<Vec<Gem>, String> {
    let mut gems = Vec::new();
    let c = &desc.camera;
    let forward =
        (DVec3::from(c.look_at_mm) - DVec3::from(c.position_mm)).normalize_or(DVec3::NEG_Z);
    let right = forward.cross(DVec3::from(c.up)).normalize_or(DVec3::X);
    let rock = DQuat::from_axis_angle(right, c.rock_deg.to_radians());
    for (i, g) in desc.gems.iter().enumerate() {
        let (unit, length) = g
            .cut
            .shape(g.material.lowest_index())
            .map_err(|e| format!("gem.{i}.cut: {e}"))?;
        let [rx, ry, rz] = g.rotation_deg.map(f64::to_radians);
        let rot = rock * DQuat::from_euler(EulerRot::XYZ, rx, ry, rz);
        let solid = unit
            .transformed(g.size_mm / length, rot, DVec3::from(g.position_mm))
            .map_err(|e| format!("gem.{i}: {e}"))?;
        let m = &g.material;
        gems.push(Gem {
            solid,
            material: Material {
                n_o: m.n_o,
                n_e: m.n_e,
                axis: (rot * m.axis()).normalize(),
                alpha_o: DVec3::from(m.alpha_o_per_mm).extend(0.0),
                alpha_e: DVec3::from(m.alpha_e_per_mm).extend(0.0),
                dispersion: m.dispersion_models(),
                coherence: Coherence::Split,
            },
        });
    }
    Ok(gems)
}

impl RectLight {
    /// A softbox, its azimuth turned by `turn` (radians): facing the scene's centre from its
    /// distance, its width horizontal.
    fn softbox(s: &description::SoftboxDesc, turn: f64) -> Self {
        let (az, el) = (
            s.azimuth_deg.to_radians() + turn,
            s.elevation_deg.to_radians(),
        );
        let center = DVec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin()) * s.distance_mm;
        let normal = -center.normalize();
        let horizontal = DVec3::Z.cross(normal);
        let u = if horizontal.length() > 1e-9 {
            horizontal.normalize()
        } else {
            DVec3::X
        };
        let v = normal.cross(u);
        let polarizer = s.polarizer_deg.map(|a| {
            let a = a.to_radians();
            u * a.cos() + v * a.sin()
        });
        RectLight {
            polarizer,
            center,
            half_u: u * (0.5 * s.width_mm),
            half_v: v * (0.5 * s.height_mm),
            normal,
            radiance: DVec3::from(s.radiance),
            emission: crate::spectrum::Emission::new(s.radiance),
            area: s.width_mm * s.height_mm,
        }
    }
}

impl Dome {
    /// The dome seen from `camera`, whose head casts the shadow.
    fn new(d: &description::DomeDesc, camera: &description::CameraDesc) -> Self {
        Dome {
            model: d.model,
            zenith: DVec3::from(d.zenith),
            horizon: DVec3::from(d.horizon),
            ground: DVec3::from(d.ground),
            towards_eye: (DVec3::from(camera.position_mm) - DVec3::from(camera.look_at_mm))
                .normalize_or(DVec3::Z),
            head_shadow_cos: if d.head_shadow_deg > 0.0 {
                d.head_shadow_deg.to_radians().cos()
            } else {
                f64::INFINITY
            },
        }
    }
}

/// The cheapest model that is exact for the scene, unless a switch forces one; with the reason
/// for each choice.
pub fn resolve_models(
    desc: &SceneDesc,
    gems: &[Gem],
    lights: &[RectLight],
) -> (Models, Vec<String>) {
    let r = &desc.render;
    let mut why = Vec::new();
    let birefringent = gems.iter().any(|g| g.material.birefringent());
    let pleochroic = gems.iter().any(|g| g.material.pleochroic());
    let crystal = match r.crystal {
        CrystalSwitch::Auto if birefringent => {
            why.push("crystal: full o/e (a stone is birefringent)".into());
            CrystalModel::Full
        }
        CrystalSwitch::Auto => {
            why.push("crystal: isotropic (no stone has n_o ≠ n_e)".into());
            CrystalModel::IsotropicMean
        }
        CrystalSwitch::IsotropicMean => CrystalModel::IsotropicMean,
        CrystalSwitch::OrdinaryOnly => CrystalModel::OrdinaryOnly,
        CrystalSwitch::Full => CrystalModel::Full,
    };
    let absorption = match r.absorption {
        AbsorptionSwitch::Auto if pleochroic => {
            why.push("absorption: pleochroic (α_o ≠ α_e)".into());
            AbsorptionModel::Pleochroic
        }
        AbsorptionSwitch::Auto => {
            why.push("absorption: isotropic (α_o = α_e)".into());
            AbsorptionModel::Isotropic
        }
        AbsorptionSwitch::Isotropic => AbsorptionModel::Isotropic,
        AbsorptionSwitch::Pleochroic => AbsorptionModel::Pleochroic,
    };
    let polarizer = desc.camera.polarizer_deg.is_some()
        || desc.camera.compensator.is_some()
        || lights.iter().any(|l| l.polarizer.is_some())
        || desc.instrument == description::Instrument::Dichroscope;
    let polarized = match r.polarization {
        Switch::Auto => {
            let reason = if polarizer {
                Some("a polarizer is in the scene")
            } else if birefringent && crystal == CrystalModel::Full {
                Some("a birefringent stone changes the polarization")
            } else if pleochroic && absorption == AbsorptionModel::Pleochroic {
                Some("a dichroic stone polarizes light")
            } else if !gems.is_empty() {
                Some(
                    "a stone: its facets that see a light or the bright sky after two or more reflections change by several per cent, docs/optics.md §6",
                )
            } else {
                None
            };
            match reason {
                Some(r) => why.push(format!("polarization: on ({r})")),
                None => why.push(
                    "polarization: off (no stone and no polarizer: nothing changes the polarization)".into(),
                ),
            }
            reason.is_some()
        }
        Switch::On => true,
        Switch::Off => false,
    };
    let dispersive = gems.iter().any(|g| g.material.dispersive());
    let thin_plate = gems
        .iter()
        .any(|g| g.material.coherence == Coherence::Retarder && g.material.birefringent());
    let spectral = match r.colour {
        ColourSwitch::Auto if dispersive => {
            why.push("colour: spectral (a stone disperses)".into());
            true
        }
        ColourSwitch::Auto
            if birefringent && desc.camera.projection == description::Projection::Conoscopic =>
        {
            why.push("colour: spectral (an optic figure's colour rings need the spectrum)".into());
            true
        }
        ColourSwitch::Auto if thin_plate => {
            why.push(
                "colour: spectral (a thin plate's interference colours need the spectrum)".into(),
            );
            true
        }
        ColourSwitch::Auto => {
            why.push("colour: RGB (no dispersion; absorption colours via the RGB basis)".into());
            false
        }
        ColourSwitch::Rgb => false,
        ColourSwitch::Spectral => true,
    };
    (
        Models {
            polarized,
            spectral,
            crystal,
            absorption,
        },
        why,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dome_models_and_head_shadow() {
        let mut d = default_desc();
        d.lighting.dome.zenith = [2.0; 3];
        d.lighting.dome.horizon = [0.5; 3];
        d.lighting.dome.head_shadow_deg = 10.0;
        let s = Scene::build(&d).expect("scene");
        let eye = s.dome.towards_eye;
        assert_eq!(
            s.dome.radiance(eye),
            DVec3::ZERO,
            "looking back at the observer: shadow"
        );
        let (a, b) = (9.9f64.to_radians(), 10.1f64.to_radians());
        let side = eye.cross(DVec3::Z).normalize();
        let rot = |t: f64| DQuat::from_axis_angle(side, t) * eye;
        assert_eq!(s.dome.radiance(rot(a)), DVec3::ZERO);
        assert!(s.dome.radiance(rot(b)).x > 0.0);
        // Gradient: horizon at z = 0, zenith overhead; ISO: zenith everywhere; COS: zenith·cos.
        assert_eq!(s.dome.radiance(DVec3::X).x, 0.5);
        assert_eq!(s.dome.radiance(DVec3::Z).x, 2.0);
        d.lighting.dome.model = description::DomeModel::Iso;
        let s = Scene::build(&d).expect("iso");
        assert_eq!(s.dome.radiance(DVec3::X).x, 2.0);
        d.lighting.dome.model = description::DomeModel::Cos;
        let s = Scene::build(&d).expect("cos");
        let dir = DVec3::new(0.6, 0.0, 0.8);
        assert!((s.dome.radiance(dir).x - 1.6).abs() < 1e-12);
    }

    #[test]
    fn rock_tilts_the_stone_about_the_camera_axis() {
        let mut d = default_desc();
        let flat = Scene::build(&d).expect("flat");
        d.camera.rock_deg = 20.0;
        let rocked = Scene::build(&d).expect("rocked");
        // The table normal turns by 20° and stays perpendicular to the camera's right axis.
        let table = |s: &Scene| {
            let solid = s.gems[0].solid.as_convex().expect("convex");
            (0..solid.facet_count())
                .find(|&i| solid.facet_name(i) == "table")
                .map(|i| solid.normal(i))
                .expect("table")
        };
        let angle = table(&flat).angle_between(table(&rocked)).to_degrees();
        assert!((angle - 20.0).abs() < 1e-9, "{angle}");
    }
}
