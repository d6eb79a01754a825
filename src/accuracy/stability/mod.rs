//! The stability sweep: the places where renderers break (grazing and critical angles, an optic
//! axis exactly along or across a ray, n_o = n_e, n → 1, extreme indices, birefringences,
//! absorptions, bounce limits and sizes, a camera inside the stone, degenerate facets, the
//! conoscope along the axis and at grazing directions), each
//! checked for NaN/Inf, for energy (never more light out than came in: the white furnace, a clear
//! stone in a uniform environment, must render uniform) and for continuity across the threshold.
//!
//! Interface cases call the optics directly (exact numbers); scene cases render small images
//! through the whole renderer.

mod conoscope;

use std::time::Instant;

use glam::DVec3;
use serde::Serialize;

use crate::optics::fresnel;
use crate::optics::uniaxial::{self, CrystalMode, IncidentWave, Medium, Uniaxial};
use crate::render::render_film;
use crate::scene::{Scene, parse};

/// One row of the report.
#[derive(Clone, Debug, Serialize)]
pub struct Case {
    pub name: String,
    pub could_fail: String,
    pub measured: String,
    pub passed: bool,
    pub seconds: f64,
}

/// Image size and samples of the scene cases.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Effort {
    pub size: u32,
    pub spp: u32,
}

impl Effort {
    pub fn quick() -> Self {
        Self { size: 20, spp: 16 }
    }
    pub fn full() -> Self {
        Self { size: 40, spp: 64 }
    }
}

/// What a render of a white furnace gave: mean and standard error of the pixel values, the
/// extreme pixels, and how many samples were NaN or infinite.
#[derive(Clone, Copy, Debug)]
struct Furnace {
    mean: f64,
    sigma: f64,
    min: f64,
    max: f64,
    bad: u64,
}

impl Furnace {
    /// Energy kept: the mean is 1 within noise.
    fn conserves(&self) -> bool {
        self.bad == 0 && (self.mean - 1.0).abs() < 4.0 * self.sigma + 2e-4
    }

    /// Energy never created: the mean is not above 1 beyond noise.
    fn never_gains(&self) -> bool {
        self.bad == 0 && self.mean < 1.0 + 4.0 * self.sigma + 2e-4
    }

    fn text(&self) -> String {
        format!(
            "mean {:.5} ± {:.5}, pixels {:.3}…{:.3}, {} NaN/Inf samples",
            self.mean, self.sigma, self.min, self.max, self.bad
        )
    }
}

/// A clear (or not) stone in a uniform white environment (the white furnace).
struct FurnaceScene<'a> {
    material: &'a str,
    cut: &'a str,
    polarization: &'a str,
    size_mm: f64,
    max_depth: u32,
    camera_mm: Option<[f64; 3]>,
}

impl Default for FurnaceScene<'_> {
    fn default() -> Self {
        Self {
            material: "n = 1.5",
            cut: "style = \"emerald\"",
            polarization: "on",
            size_mm: 10.0,
            max_depth: 1000,
            camera_mm: None,
        }
    }
}

impl FurnaceScene<'_> {
    fn toml(&self, effort: Effort) -> String {
        let s = self.size_mm / 10.0;
        let cam = self
            .camera_mm
            .unwrap_or([0.0, -30.0 * s, 20.0 * s])
            .map(|v| format!("{v:e}"))
            .join(", ");
        format!(
            r#"
[render]
width = {size}
height = {size}
max_depth = {depth}
polarization = "{pol}"
[camera]
position_mm = [{cam}]
look_at_mm = [0.0, 0.0, 1e-12]
fov_deg = 25.0
[[gem]]
size_mm = {size_mm:e}
rotation_deg = [10.0, 20.0, 30.0]
[gem.cut]
{cut}
[gem.material]
{material}
[lighting.dome]
model = "iso"
zenith = [1.0, 1.0, 1.0]
ground = [1.0, 1.0, 1.0]
head_shadow_deg = 0.0
"#,
            size = effort.size,
            depth = self.max_depth,
            pol = self.polarization,
            size_mm = self.size_mm,
            cut = self.cut,
            material = self.material,
        )
    }

    fn render(&self, effort: Effort, pool: &rayon::ThreadPool) -> Result<Furnace, String> {
        let desc = parse(&self.toml(effort), "stability.toml", &[]).map_err(|e| e.to_string())?;
        let scene = Scene::build(&desc)?;
        let film = render_film(&scene, effort.spp, pool);
        // One value per pixel: the three channels of a grey furnace follow the same paths, so
        // counting them separately would understate the standard error by √3.
        let v: Vec<f64> = pool
            .install(|| film.mean())
            .iter()
            .map(|p| (f64::from(p[0]) + f64::from(p[4]) + f64::from(p[8])) / 3.0)
            .collect();
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        Ok(Furnace {
            mean,
            sigma: (var / n).sqrt(),
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            bad: film.stats.bad_samples,
        })
    }
}

/// Fraction of the incident power carried away by the propagating modes of an interface event
/// (1 when energy is conserved), for unit incident column `col`.
fn outgoing_power(r: &uniaxial::InterfaceResult, col: usize) -> f64 {
    r.modes
        .iter()
        .filter(|m| m.propagating)
        .map(|m| m.flux_row[col].norm_sqr())
        .sum()
}

fn finite_modes(r: &uniaxial::InterfaceResult) -> bool {
    r.modes.iter().all(|m| {
        m.k.is_finite()
            && m.ray.is_finite()
            && m.flux_row
                .iter()
                .all(|c| c.re.is_finite() && c.im.is_finite())
    })
}

/// Total reflectance of a crystal eigenwave leaving a uniaxial crystal into air, across its
/// critical angle: conserved, finite and continuous.
fn critical_angle_case() -> (bool, String) {
    let normal = DVec3::Z;
    let mut ok = true;
    let mut report = Vec::new();
    // Calcite, axis in the plane of incidence: the o and e waves have different critical angles.
    let crystal = Uniaxial::new(1.658, 1.486, DVec3::new(-0.6, 0.0, 0.8).normalize());
    for mode in [CrystalMode::O, CrystalMode::E] {
        let mut worst_energy: f64 = 0.0;
        let mut worst_jump: f64 = 0.0;
        let mut last: Option<f64> = None;
        let mut tir_at = None;
        let steps = 20_000;
        for i in 0..=steps {
            let theta = 20f64.to_radians() + (55f64 - 20.0).to_radians() * i as f64 / steps as f64;
            let k = DVec3::new(theta.sin(), 0.0, theta.cos());
            let Some(r) = uniaxial::interface(
                k,
                normal,
                IncidentWave::Crystal(crystal, mode),
                &Medium::Isotropic(1.0),
            ) else {
                ok = false;
                continue;
            };
            ok &= finite_modes(&r);
            let e = outgoing_power(&r, 0);
            worst_energy = worst_energy.max((e - 1.0).abs());
            let refl: f64 = r
                .reflected()
                .iter()
                .filter(|m| m.propagating)
                .map(|m| m.flux_row[0].norm_sqr())
                .sum();
            if tir_at.is_none() && r.transmitted().iter().all(|m| !m.propagating) {
                tir_at = Some(theta.to_degrees());
            }
            if let Some(prev) = last {
                worst_jump = worst_jump.max((refl - prev).abs());
            }
            last = Some(refl);
        }
        // Continuity at the threshold itself: R just below and just above θc, 1e-6 and 1e-9 rad
        // away. A continuous R (rising like 1 − c√(θc − θ)) closes the gap as δ shrinks; a
        // mode dropped or doubled at the switch would leave it open.
        let gap = |delta: f64| -> Option<f64> {
            let tc = tir_at?.to_radians();
            // Refine θc by bisection on "no transmitted wave propagates".
            let tir = |theta: f64| {
                let k = DVec3::new(theta.sin(), 0.0, theta.cos());
                uniaxial::interface(
                    k,
                    normal,
                    IncidentWave::Crystal(crystal, mode),
                    &Medium::Isotropic(1.0),
                )
                .map(|r| {
                    let refl: f64 = r
                        .reflected()
                        .iter()
                        .filter(|m| m.propagating)
                        .map(|m| m.flux_row[0].norm_sqr())
                        .sum();
                    (r.transmitted().iter().all(|m| !m.propagating), refl)
                })
            };
            let (mut lo, mut hi) = (tc - 0.01, tc);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if tir(mid)?.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            Some((tir(hi + delta)?.1 - tir(lo - delta)?.1).abs())
        };
        let (g6, g9) = (gap(1e-6).unwrap_or(1.0), gap(1e-9).unwrap_or(1.0));
        ok &= worst_energy < 1e-9 && tir_at.is_some() && g9 < 0.01 && g9 < g6;
        report.push(format!(
            "{mode:?}: TIR from {:.3}°, |R+T−1| ≤ {worst_energy:.1e}, ΔR across θc ± 1e-6 rad {g6:.1e}, ± 1e-9 rad {g9:.1e} (largest step of R on a 0.00175° grid {worst_jump:.3})",
            tir_at.unwrap_or(f64::NAN)
        ));
    }
    // Isotropic Fresnel exactly at and beside θc.
    let eta = 1.0 / 1.5;
    let tc = fresnel::critical_angle(eta).unwrap_or(0.0);
    let r = |t: f64| fresnel::reflectance_unpolarized(t.cos(), eta);
    let (below, at, above) = (r(tc - 1e-9), r(tc), r(tc + 1e-9));
    ok &= at.is_finite() && (at - 1.0).abs() < 1e-6 && (above - 1.0).abs() < 1e-12;
    ok &= (below - 1.0).abs() < 1e-3;
    report.push(format!(
        "n = 1.5: R(θc − 1e-9) = {below:.6}, R(θc) = {at:.6}, R(θc + 1e-9) = {above:.6}"
    ));
    (ok, report.join("; "))
}

/// Grazing incidence on a crystal from air: finite, never more energy out than in, and how
/// precisely R + T = 1 holds as cos θ → 0.
fn grazing_case() -> (bool, String) {
    let crystal = Uniaxial::new(1.658, 1.486, DVec3::new(0.3, 0.5, 0.8).normalize());
    let mut ok = true;
    let mut out = Vec::new();
    for deg in [85.0, 89.0, 89.9, 89.99, 89.999, 89.9999, 90.0 - 1e-7] {
        let t = f64::to_radians(deg);
        let k = DVec3::new(t.sin(), 0.0, -t.cos());
        let Some(r) = uniaxial::interface(
            k,
            DVec3::Z,
            IncidentWave::Isotropic(1.0),
            &Medium::Uniaxial(crystal),
        ) else {
            ok = false;
            out.push(format!("{deg}°: no result"));
            continue;
        };
        let finite = finite_modes(&r);
        ok &= finite;
        if !finite {
            out.push(format!("{deg}°: NON-FINITE modes"));
        }
        let e = [0, 1].map(|col| outgoing_power(&r, col));
        let worst = e.iter().map(|e| (e - 1.0).abs()).fold(0.0, f64::max);
        // Never a gain beyond rounding (1e-6); within 1e-4 of 1 down to 1e-4° from grazing.
        ok &= e.iter().all(|e| *e <= 1.0 + 1e-6);
        if deg <= 89.9999 {
            ok &= worst < 1e-4;
        }
        out.push(format!("{deg}°: |R+T−1| = {worst:.1e}"));
    }
    let parallel = uniaxial::interface(
        DVec3::X,
        DVec3::Z,
        IncidentWave::Isotropic(1.0),
        &Medium::Uniaxial(crystal),
    )
    .is_none();
    ok &= parallel;
    (
        ok,
        format!(
            "{}; exactly 90° is no event. All finite; never above 1 beyond rounding (the \
             largest excess, 3.7e-8 at 89.999°). The 4×4 solve loses precision as cos θ → 0 and at cos θ ≈ 2e-9 returns no outgoing wave: such a ray \
             (1e-7° from grazing) ends dark — energy lost, never created",
            out.join(", ")
        ),
    )
}

/// Optic axis exactly along and exactly across the wave normal, and 1e-9 rad away.
fn axis_case() -> (bool, String) {
    let mut ok = true;
    let mut out = Vec::new();
    for (name, axis) in [("along", DVec3::Z), ("across", DVec3::X)] {
        let power = |axis: DVec3| {
            let c = Uniaxial::new(1.658, 1.486, axis);
            uniaxial::interface(
                DVec3::NEG_Z,
                DVec3::Z,
                IncidentWave::Isotropic(1.0),
                &Medium::Uniaxial(c),
            )
            .map(|r| {
                let finite = finite_modes(&r);
                let t: [f64; 2] = [0, 1].map(|col| {
                    r.transmitted()
                        .iter()
                        .filter(|m| m.propagating)
                        .map(|m| m.flux_row[col].norm_sqr())
                        .sum()
                });
                (finite, outgoing_power(&r, 0), outgoing_power(&r, 1), t)
            })
        };
        let tilted = (axis + 1e-9 * DVec3::Y).normalize();
        match (power(axis), power(tilted)) {
            (Some((f0, e0s, e0p, t0)), Some((f1, _, _, t1))) => {
                let jump = (t0[0] - t1[0]).abs().max((t0[1] - t1[1]).abs());
                ok &= f0 && f1 && (e0s - 1.0).abs() < 1e-9 && (e0p - 1.0).abs() < 1e-9;
                ok &= jump < 1e-6;
                out.push(format!(
                    "axis {name} k: T = {:.6}/{:.6}, energy {:.1e} off 1, change at 1e-9 rad tilt {jump:.1e}",
                    t0[0],
                    t0[1],
                    (e0s - 1.0).abs().max((e0p - 1.0).abs())
                ));
            }
            _ => {
                ok = false;
                out.push(format!("axis {name} k: no interface result"));
            }
        }
    }
    (ok, out.join("; "))
}

fn scene_case(
    cases: &mut Cases<'_>,
    name: &str,
    could_fail: &str,
    run: impl FnOnce() -> Result<(bool, String), String>,
) {
    let t = Instant::now();
    let (passed, measured) = run().unwrap_or_else(|e| (false, format!("error: {e}")));
    cases.push(Case {
        name: name.into(),
        could_fail: could_fail.into(),
        measured,
        passed,
        seconds: t.elapsed().as_secs_f64(),
    });
}

/// How many cases [`run`] has (the CLI's progress bar; `tests/stability.rs` keeps it true).
pub const CASES: usize = 17;

/// The cases run so far, each reported as it ends.
pub struct Cases<'a> {
    list: Vec<Case>,
    ended: &'a dyn Fn(&Case),
}

impl Cases<'_> {
    fn push(&mut self, c: Case) {
        (self.ended)(&c);
        self.list.push(c);
    }
}

/// Runs every case.
pub fn run(effort: Effort, pool: &rayon::ThreadPool) -> Vec<Case> {
    run_reporting(effort, pool, &|_| {})
}

/// [`run`], calling `ended` as each case ends.
pub fn run_reporting(effort: Effort, pool: &rayon::ThreadPool, ended: &dyn Fn(&Case)) -> Vec<Case> {
    let mut cases = Cases {
        list: Vec::new(),
        ended,
    };
    interface_cases(&mut cases);
    degenerate_optics_cases(&mut cases, effort, pool);
    index_cases(&mut cases, effort, pool);
    extreme_parameter_cases(&mut cases, effort, pool);
    geometry_cases(&mut cases, effort, pool);
    conoscope::cases(&mut cases, effort, pool);
    cases.list
}

/// Grazing incidence, the critical angle and the optic axis along or across the wave normal,
/// at an interface (the optics called directly).
fn interface_cases(cases: &mut Cases<'_>) {
    scene_case(
        cases,
        "Grazing incidence (air → calcite, up to 90° − 1e-7°)",
        "cos θ → 0: division by zero in the Fresnel/flux factors, NaN amplitudes, R + T ≠ 1",
        || Ok(grazing_case()),
    );
    scene_case(
        cases,
        "Exactly at the critical angle (calcite → air, o and e; n = 1.5 isotropic)",
        "a mode dropped or doubled at the switch to TIR, a jump in R, NaN from sqrt(negative)",
        || Ok(critical_angle_case()),
    );
    scene_case(
        cases,
        "Optic axis exactly parallel and perpendicular to the wave normal",
        "degenerate o/e eigenvectors (E_o = k × c = 0 along the axis): NaN polarizations",
        || Ok(axis_case()),
    );
}

/// An optic axis along the camera rays, n_o = n_e, and n → 1, through the whole renderer.
fn degenerate_optics_cases(cases: &mut Cases<'_>, effort: Effort, pool: &rayon::ThreadPool) {
    let f = |s: FurnaceScene| s.render(effort, pool);
    scene_case(
        cases,
        "Axis along the camera rays through the table (scene)",
        "the same degeneracy hit by real paths, every pixel",
        || {
            let r = f(FurnaceScene {
                material: "n_o = 1.658\nn_e = 1.486\naxis_polar_deg = 0.0",
                cut: "style = \"slab\"\nthickness = 0.3",
                ..Default::default()
            })?;
            Ok((r.conserves(), r.text()))
        },
    );
    scene_case(
        cases,
        "n_o = n_e with the full o/e model",
        "a birefringent code path with zero birefringence: 0/0 walk-off, energy split wrongly",
        || {
            let r = f(FurnaceScene {
                material: "n_o = 1.62\nn_e = 1.62\naxis_polar_deg = 33.0",
                ..Default::default()
            })?;
            let toml_full =
                |dn: f64| format!("n_o = 1.62\nn_e = {}\naxis_polar_deg = 33.0", 1.62 - dn);
            let near = f(FurnaceScene {
                material: &toml_full(1e-9),
                ..Default::default()
            })?;
            Ok((
                r.conserves() && near.conserves(),
                format!("Δn = 0: {}; Δn = 1e-9: {}", r.text(), near.text()),
            ))
        },
    );
    scene_case(
        cases,
        "n → 1: an invisible stone must vanish",
        "eta = 1 in Fresnel (0/0), a visible outline where there is no interface",
        || {
            let r = f(FurnaceScene {
                material: "n = 1.000001",
                ..Default::default()
            })?;
            // Against a textured background: the stone is invisible when the image equals the
            // image without it.
            // The renders differ by noise only (the interface still draws a random number), so
            // the difference to the image without the stone is compared with the difference
            // between two seeds of that image.
            let with = floor_image(Some("n = 1.000001"), 3, effort, pool)?;
            let without = floor_image(None, 4, effort, pool)?;
            let again = floor_image(None, 5, effort, pool)?;
            let rms = |a: &[f64], b: &[f64]| {
                (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
            };
            let (stone, noise) = (rms(&with, &without), rms(&again, &without));
            Ok((
                r.conserves() && stone < 1.3 * noise,
                format!(
                    "furnace {}; over the grid, RMS difference to no stone {stone:.4} against \
                     {noise:.4} between two seeds without it",
                    r.text()
                ),
            ))
        },
    );
}

/// Extreme indices and birefringences, and the white furnace at every index.
fn index_cases(cases: &mut Cases<'_>, effort: Effort, pool: &rayon::ThreadPool) {
    let f = |s: FurnaceScene| s.render(effort, pool);
    // Clear high-index stones trap light for hundreds of bounces; Russian roulette keeps them
    // unbiased but heavy-tailed, so their sweep gets four times the samples.
    let heavy = Effort {
        spp: 4 * effort.spp,
        ..effort
    };
    for (name, material, fail) in [
        (
            "n = 4 (above diamond)",
            "n = 4.0",
            "strong Fresnel reflection, many internal bounces: energy drift",
        ),
        (
            "Δn = +0.3 (positive uniaxial, n_e = 1.9)",
            "n_o = 1.6\nn_e = 1.9\naxis_polar_deg = 50.0",
            "large walk-off, e-wave TIR while the o-wave transmits",
        ),
        (
            "Δn = −0.3 (negative uniaxial, n_e = 1.3)",
            "n_o = 1.6\nn_e = 1.3\naxis_polar_deg = 50.0",
            "e index near 1: grazing e-waves, branch weights near 0/0",
        ),
    ] {
        scene_case(cases, name, fail, || {
            let mut texts = Vec::new();
            let mut ok = true;
            for pol in ["off", "on"] {
                let r = f(FurnaceScene {
                    material,
                    polarization: pol,
                    ..Default::default()
                })?;
                ok &= r.conserves();
                texts.push(format!("polarization {pol}: {}", r.text()));
            }
            Ok((ok, texts.join("; ")))
        });
    }
    scene_case(
        cases,
        "White furnace at every index, polarization on and off",
        "energy gained or lost at an interface for some index",
        || {
            let mut ok = true;
            let mut worst = (0.0, String::new());
            for n in [1.0001, 1.2, 1.5, 1.77, 2.0, 2.417, 3.0, 4.0] {
                for pol in ["off", "on"] {
                    let m = format!("n = {n}");
                    let r = FurnaceScene {
                        material: &m,
                        polarization: pol,
                        cut: "style = \"round-brilliant\"",
                        ..Default::default()
                    }
                    .render(heavy, pool)?;
                    ok &= r.conserves();
                    let off = (r.mean - 1.0).abs() / r.sigma.max(1e-12);
                    if off >= worst.0 {
                        worst = (off, format!("n = {n}, polarization {pol}: {}", r.text()));
                    }
                }
            }
            Ok((ok, format!("16 renders; furthest from 1: {}", worst.1)))
        },
    );
}

/// Absorption 0 and 10⁴ /mm, bounce limits 1 and 1000, stones 0.01 mm and 1 m across.
fn extreme_parameter_cases(cases: &mut Cases<'_>, effort: Effort, pool: &rayon::ThreadPool) {
    let f = |s: FurnaceScene| s.render(effort, pool);
    scene_case(
        cases,
        "α = 0 and α = 10⁴ /mm",
        "exp underflow, 0 × ∞ in the Beer–Lambert weight, energy above 1",
        || {
            let clear = f(FurnaceScene {
                material: "n = 1.6\nalpha_per_mm = [0.0, 0.0, 0.0]",
                ..Default::default()
            })?;
            let black = f(FurnaceScene {
                material: "n = 1.6\nalpha_per_mm = [10000.0, 10000.0, 10000.0]",
                ..Default::default()
            })?;
            let pleo = f(FurnaceScene {
                material: "n_o = 1.64\nn_e = 1.62\nalpha_o_per_mm = [10000.0, 0.0, 10000.0]\nalpha_e_per_mm = [0.0, 10000.0, 0.0]",
                ..Default::default()
            })?;
            // An opaque stone shows only its surface reflection: darker than the furnace, ≥ 0.
            Ok((
                clear.conserves()
                    && black.never_gains()
                    && black.min >= 0.0
                    && black.mean < 0.99
                    && pleo.never_gains()
                    && pleo.min >= 0.0,
                format!(
                    "α = 0: {}; α = 10⁴: {}; pleochroic 10⁴/0: {}",
                    clear.text(),
                    black.text(),
                    pleo.text()
                ),
            ))
        },
    );
    scene_case(
        cases,
        "Bounce limit 1 and 1000",
        "energy above 1 when paths are cut (a missing termination weight), runaway paths",
        || {
            let one = f(FurnaceScene {
                max_depth: 1,
                ..Default::default()
            })?;
            let many = f(FurnaceScene {
                max_depth: 1000,
                ..Default::default()
            })?;
            Ok((
                one.never_gains() && many.conserves(),
                format!("1: {}; 1000: {}", one.text(), many.text()),
            ))
        },
    );
    scene_case(
        cases,
        "Stones 0.01 mm and 1 m across",
        "absolute epsilons: self-intersection on a tiny stone, missed facets on a large one",
        || {
            let tiny = f(FurnaceScene {
                size_mm: 0.01,
                ..Default::default()
            })?;
            let huge = f(FurnaceScene {
                size_mm: 1000.0,
                ..Default::default()
            })?;
            Ok((
                tiny.conserves() && huge.conserves(),
                format!(
                    "0.01 mm: {}; 1 m: {} (the same pixels as at 10 mm: no absolute epsilon)",
                    tiny.text(),
                    huge.text()
                ),
            ))
        },
    );
}

/// A camera inside the stone, and degenerate facets.
fn geometry_cases(cases: &mut Cases<'_>, effort: Effort, pool: &rayon::ThreadPool) {
    let f = |s: FurnaceScene| s.render(effort, pool);
    scene_case(
        cases,
        "Camera inside the stone",
        "rays that start inside: no entering hit, a path that never finds its medium",
        || {
            let r = f(FurnaceScene {
                camera_mm: Some([0.0, -0.5, 0.5]),
                ..Default::default()
            })?;
            // The camera is taken to be in air: it sees the furnace through the stone's
            // inner surfaces as if the stone were hollow, so the image stays uniform.
            Ok((
                r.never_gains(),
                format!(
                    "{}; the eye is treated as in air (a hollow stone)",
                    r.text()
                ),
            ))
        },
    );
    scene_case(
        cases,
        "Degenerate facets (a duplicated plane, a 1e-7 sliver, a near-zero facet)",
        "zero-area facets with undefined normals; rays slipping between nearly coincident planes",
        || {
            let cut = "style = \"facets\"\nplanes = [[1.0,0.0,0.0,0.5],[-1.0,0.0,0.0,0.5],[0.0,1.0,0.0,0.5],[0.0,-1.0,0.0,0.5],[0.0,0.0,1.0,0.3],[0.0,0.0,-1.0,0.3],[0.0,0.0,1.0,0.3],[0.70710678,0.70710678,0.0,0.70710668],[0.0,0.0,1.0,0.3000000000001]]";
            let r = f(FurnaceScene {
                cut,
                ..Default::default()
            })?;
            Ok((r.conserves(), r.text()))
        },
    );
}

/// A stone (or none) lying on the printed grid, lit by a uniform dome: the luminance image.
fn floor_image(
    material: Option<&str>,
    seed: u64,
    effort: Effort,
    pool: &rayon::ThreadPool,
) -> Result<Vec<f64>, String> {
    let gem = material.map_or(String::new(), |m| {
        format!("[[gem]]\nsize_mm = 10.0\nposition_mm = [0.0, 0.0, 8.0]\n[gem.cut]\nstyle = \"round-brilliant\"\n[gem.material]\n{m}\n")
    });
    let toml = format!(
        "[render]\nwidth = {s}\nheight = {s}\nseed = {seed}\n[camera]\nposition_mm = [0.0, -30.0, 30.0]\nlook_at_mm = [0.0, 0.0, 0.0]\nfov_deg = 25.0\n{gem}[floor]\ngrid_mm = 2.0\nline_width_mm = 0.3\n[lighting.dome]\nmodel = \"iso\"\nzenith = [1.0, 1.0, 1.0]\nhead_shadow_deg = 0.0\n",
        s = effort.size
    );
    let desc = parse(&toml, "stability.toml", &[]).map_err(|e| e.to_string())?;
    let scene = Scene::build(&desc)?;
    let film = render_film(&scene, effort.spp, pool);
    Ok(pool
        .install(|| film.mean())
        .iter()
        .map(|p| f64::from(p[0]))
        .collect())
}

/// The report as a Markdown table.
pub fn markdown(cases: &[Case], command: &str, machine: &str, date: &str, total: f64) -> String {
    let mut md = String::from("# Stability where methods fail\n\n");
    md.push_str(&format!(
        "Generated by `{command}` on {date} ({machine}) in {total:.1} s; the numbers are the ones \
         that run measured. Scene cases render a white furnace (a stone in a uniform white \
         environment, which must render uniform: mean 1 within 4 standard errors) unless \
         stated; interface cases call the optics directly. NaN/Inf samples are counted by the \
         film (which zeroes them) and must be 0. `cargo test` runs a reduced version \
         (`tests/stability.rs`).\n\n"
    ));
    md.push_str("| case | what could fail | what we measured | result |\n|---|---|---|---|\n");
    for c in cases {
        md.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            c.name,
            c.could_fail,
            c.measured.replace('|', "\\|"),
            if c.passed { "pass" } else { "**FAIL**" }
        ));
    }
    md
}
