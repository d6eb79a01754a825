//! Crystal optics through the real renderer, measured on the film (docs/physics.md §1–§3).
//! Statistical checks state their sample counts; tolerances are a few σ of the render's own
//! noise or the stated model error, never loose enough to pass a wrong model.

mod common;

use common::{mean_and_sigma, render, render_view};
use gemscope::render::output::colour;
use gemscope::render::render_film;
use gemscope::scene::{Scene, parse};

/// Mean and standard error of the first channel through an optional polarizer.
fn stats(stokes: &[[f32; 12]], polarizer: Option<f64>) -> (f64, f64) {
    let v: Vec<f64> = colour(stokes, polarizer)
        .iter()
        .map(|p| p[0] as f64)
        .collect();
    mean_and_sigma(&v)
}

/// A black surround and one softbox below, facing up, 100 × 100 mm, radiance 1: an emitter
/// seen only through what lies on the camera's axis. A `polarizer_deg` line may follow.
const BACKLIGHT: &str = r#"[lighting.dome]
zenith = [0.0, 0.0, 0.0]
horizon = [0.0, 0.0, 0.0]
ground = [0.0, 0.0, 0.0]
[[lighting.softbox]]
elevation_deg = -90.0
distance_mm = 100.0
width_mm = 100.0
height_mm = 100.0
radiance = [1.0, 1.0, 1.0]"#;

const TOP_CAMERA: &str = r#"
[camera]
position_mm = [0.0, 0.0, 50.0]
look_at_mm = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
projection = "orthographic"
view_width_mm = 4.0
"#;

#[test]
fn malus_law_through_the_camera_polarizer() {
    // A softbox below, facing the camera, behind a polarizing sheet at 30°.
    let toml = format!(
        r#"
[render]
width = 8
height = 8
{TOP_CAMERA}
{BACKLIGHT}
polarizer_deg = 30.0
"#
    );
    let (scene, stokes) = render(&toml, 2);
    assert!(
        scene.models.polarized,
        "a polarizer in the scene switches polarization on"
    );
    for k in 0..12 {
        let theta = 15.0 * k as f64;
        let (i, _) = stats(&stokes, Some(theta));
        let want = 0.5 * (theta - 30.0).to_radians().cos().powi(2);
        assert!((i - want).abs() < 1e-6, "θ = {theta}: {i} vs {want}");
    }
    // Without the camera filter the sheet still passes half.
    assert!((stats(&stokes, None).0 - 0.5).abs() < 1e-6);
}

/// A 10 mm slab, n = 1.5, tilted so that the vertical camera rays meet it at Brewster's angle,
/// over an emitter below. p-light crosses both faces without loss; s-light keeps
/// (1 − R_s)/(1 + R_s) of it with all incoherent internal bounces (R_s = 0.147929).
#[test]
fn brewster_slab_passes_p_and_attenuates_s() {
    let toml = format!(
        r#"
[render]
width = 64
height = 64
max_depth = 64
seed = 3
{TOP_CAMERA}
[[gem]]
size_mm = 200.0
rotation_deg = [56.3099, 0.0, 0.0]
[gem.cut]
style = "slab"
thickness = 0.05
[gem.material]
n = 1.5
[lighting.dome]
zenith = [0.0, 0.0, 0.0]
horizon = [0.0, 0.0, 0.0]
ground = [0.0, 0.0, 0.0]
# The emitter sits below, where the transmitted rays go; the mirror direction misses it.
[[lighting.softbox]]
elevation_deg = -90.0
distance_mm = 100.0
width_mm = 100.0
height_mm = 100.0
radiance = [1.0, 1.0, 1.0]
"#
    );
    let toml = toml.replace("seed = 3", "seed = 3\npolarization = \"on\"");
    let (_, stokes) = render(&toml, 64);
    // Plane of incidence = the camera's y–z plane: p is the image's vertical (90°).
    let (p, sp) = stats(&stokes, Some(90.0));
    let (s, ss) = stats(&stokes, Some(0.0));
    assert!((p - 0.5).abs() < 1e-9 + 3.0 * sp, "p: {p} ± {sp}");
    let rs = 0.147929;
    let want_s = 0.5 * (1.0 - rs) / (1.0 + rs);
    assert!(
        (s - want_s).abs() < 3.0 * ss,
        "s: {s} ± {ss}, want {want_s}"
    );
    assert!(ss < 2e-3, "too noisy to test: {ss}");
    // Unpolarized transport cannot tell them apart.
    let (_, flat) = render(
        &toml.replace("polarization = \"on\"", "polarization = \"off\""),
        16,
    );
    assert_eq!(stats(&flat, Some(90.0)).0, stats(&flat, Some(0.0)).0);
}

fn tongs(axis2_azimuth_deg: f64, crystal: &str) -> String {
    format!(
        r#"
[render]
width = 16
height = 16
max_depth = 64
crystal = "{crystal}"
{TOP_CAMERA}
[lighting.dome]
zenith = [0.0, 0.0, 0.0]
horizon = [0.0, 0.0, 0.0]
ground = [1.0, 1.0, 1.0]
[[gem]]
size_mm = 50.0
position_mm = [0.0, 0.0, 0.0]
[gem.cut]
style = "slab"
thickness = 0.04
[gem.material]
n_o = 1.64
n_e = 1.62
alpha_o_per_mm = [2.0, 2.0, 2.0]
alpha_e_per_mm = [0.05, 0.05, 0.05]
axis_polar_deg = 90.0
axis_azimuth_deg = 0.0
[[gem]]
size_mm = 50.0
position_mm = [0.0, 0.0, -5.0]
[gem.cut]
style = "slab"
thickness = 0.04
[gem.material]
n_o = 1.64
n_e = 1.62
alpha_o_per_mm = [2.0, 2.0, 2.0]
alpha_e_per_mm = [0.05, 0.05, 0.05]
axis_polar_deg = 90.0
axis_azimuth_deg = {axis2_azimuth_deg}
"#
    )
}

/// Two dichroic plates cut parallel to c (2 mm, t_o = e^−4, t_e = e^−0.1) at normal incidence.
/// At normal incidence reflection keeps each polarization, so every polarization line is a
/// scalar problem with incoherent multiple reflections (Born & Wolf §1.6; docs/physics.md §2): a slab
/// transmits T = (1 − R)²t/(1 − R²t²) and reflects R_s = R + (1 − R)²R t²/(1 − R²t²); two slabs
/// pass T₁T₂/(1 − R_s1 R_s2). Parallel: ½[T_e²/(1 − R_se²) + T_o²/(1 − R_so²)]; crossed (e of one
/// plate is o of the other): T_e T_o/(1 − R_se R_so). The denoised view must measure the same.
#[test]
fn tourmaline_tongs_block_light_when_crossed() {
    for denoised in [false, true] {
        tongs_transmission(denoised);
    }
}

fn tongs_transmission(denoised: bool) {
    let slab = |n: f64, t: f64| {
        let r = ((n - 1.0) / (n + 1.0)).powi(2);
        let d = 1.0 - r * r * t * t;
        (
            (1.0 - r).powi(2) * t / d,
            r + (1.0 - r).powi(2) * r * t * t / d,
        )
    };
    let (to, te) = ((-4.0f64).exp(), (-0.1f64).exp());
    for crystal in ["full", "ordinary-only"] {
        // The ordinary-only model refracts (and reflects) both waves with n_o.
        let n_e = if crystal == "full" { 1.62 } else { 1.64 };
        let ((t_o, r_o), (t_e, r_e)) = (slab(1.64, to), slab(n_e, te));
        let parallel = 0.5 * (t_e * t_e / (1.0 - r_e * r_e) + t_o * t_o / (1.0 - r_o * r_o));
        let crossed = t_e * t_o / (1.0 - r_e * r_o);
        let (scene, par) = render_view(&tongs(0.0, crystal), 256, denoised);
        assert!(scene.models.polarized);
        let (_, cro) = render_view(&tongs(90.0, crystal), 256, denoised);
        let (p, sp) = stats(&par, None);
        let (c, sc) = stats(&cro, None);
        assert!(
            (p / parallel - 1.0).abs() < 0.003 + 3.0 * sp / parallel,
            "{crystal} parallel {p} ± {sp} vs {parallel} (denoised: {denoised})"
        );
        assert!(
            (c / crossed - 1.0).abs() < 0.003 + 3.0 * sc / crossed,
            "{crystal} crossed {c} ± {sc} vs {crossed} (denoised: {denoised})"
        );
        assert!(c < 0.05 * p, "crossed tongs must be dark");
    }
}

/// A 10 mm calcite plate whose optic axis is 44.62° from its normal (the cleavage rhomb's
/// geometry) over paper printed with one line: two images of the line 0.1094·t = 1.094 mm
/// apart, the o image (E ⊥ the principal plane: vertical here) and the e image (E in it), each
/// vanishing when the polarizer is turned across it. The denoised view must measure the same.
#[test]
fn calcite_plate_doubles_a_line_with_orthogonal_polarizations() {
    for denoised in [false, true] {
        calcite_double_image(denoised);
    }
}

fn calcite_double_image(denoised: bool) {
    let toml = r#"
[render]
width = 400
height = 8
max_depth = 24
seed = 5
[camera]
position_mm = [0.0, 20.0, 60.0]
look_at_mm = [0.0, 20.0, 0.0]
up = [0.0, 1.0, 0.0]
projection = "orthographic"
view_width_mm = 4.0
[[gem]]
size_mm = 60.0
position_mm = [0.0, 20.0, 6.0]
[gem.cut]
style = "slab"
thickness = 0.16666666666666666
[gem.material]
n_o = 1.65834
n_e = 1.48613
axis_polar_deg = 44.62
axis_azimuth_deg = 0.0
[floor]
albedo = [1.0, 1.0, 1.0]
grid_mm = 1000.0
line_width_mm = 0.12
line_albedo = [0.0, 0.0, 0.0]
[lighting.dome]
zenith = [1.0, 1.0, 1.0]
horizon = [1.0, 1.0, 1.0]
ground = [0.0, 0.0, 0.0]
head_shadow_deg = 0.0
"#;
    let (scene, stokes) = render_view(toml, 48, denoised);
    assert!(
        scene.models.polarized && scene.models.crystal == gemscope::materials::CrystalModel::Full
    );
    // Column profile (x from −2 to +2 mm) through the polarizer, averaged over rows.
    let profile = |pol: Option<f64>| -> Vec<f64> {
        let c = colour(&stokes, pol);
        (0..400)
            .map(|x| (0..8).map(|y| c[y * 400 + x][1] as f64).sum::<f64>() / 8.0)
            .collect()
    };
    let x_mm = |i: usize| -2.0 + 4.0 * (i as f64 + 0.5) / 400.0;
    // Darkness-weighted centroid of the line in a window.
    // The paper's level: the median column (robust to the noise that a maximum would pick).
    let median = |p: &[f64]| {
        let mut v = p.to_vec();
        v.sort_by(|a, b| a.total_cmp(b));
        v[v.len() / 2]
    };
    let centroid = |p: &[f64], lo: f64, hi: f64| -> (f64, f64) {
        let base = median(p);
        let (mut w, mut m) = (0.0, 0.0);
        for (i, v) in p.iter().enumerate() {
            let x = x_mm(i);
            if x > lo && x < hi {
                let d = (base - v).max(0.0);
                w += d;
                m += d * x;
            }
        }
        (m / w.max(1e-12), w)
    };
    let all = profile(None);
    let (xo, wo) = centroid(&all, -0.5, 0.5);
    // The e image walks off along −x or +x depending on the axis sign; find its side.
    let (xl, wl) = centroid(&all, -1.6, -0.6);
    let (xr, wr) = centroid(&all, 0.6, 1.6);
    let (xe, we) = if wl > wr { (xl, wl) } else { (xr, wr) };
    assert!(wo > 0.0 && we > 0.0);
    assert!(xo.abs() < 0.02, "o image at {xo}");
    assert!(
        ((xe - xo).abs() - 1.094).abs() < 0.03,
        "separation {} (want 1.094 mm)",
        (xe - xo).abs()
    );
    // Through a vertical polarizer only the o line remains; horizontal, only the e line.
    let vert = profile(Some(90.0));
    let horiz = profile(Some(0.0));
    // Relative darkening at x, averaged over ±0.03 mm.
    let depth = |p: &[f64], x: f64| {
        let base = median(p);
        let i = ((x + 2.0) / 4.0 * 400.0) as usize;
        let w = &p[i.saturating_sub(3)..(i + 4).min(400)];
        (base - w.iter().sum::<f64>() / w.len() as f64) / base
    };
    assert!(
        depth(&vert, xo) > 0.3 && depth(&vert, xe) < 0.08,
        "vertical: o {} e {}",
        depth(&vert, xo),
        depth(&vert, xe)
    );
    assert!(
        depth(&horiz, xe) > 0.3 && depth(&horiz, xo) < 0.08,
        "horizontal: o {} e {}",
        depth(&horiz, xo),
        depth(&horiz, xe)
    );
}

/// With n_o = n_e and α_o = α_e a crystal is an isotropic stone. A birefringence of 1e−7 forces
/// the full o/e code path (time-reversed solves, eigenwave frames); it must agree with the
/// isotropic path within noise on the default scene's stone.
#[test]
fn nearly_isotropic_crystal_renders_like_the_isotropic_stone() {
    let base = gemscope::scene::DEFAULT_SCENE_TOML;
    let set = |n_e: &str, crystal: &str| {
        vec![
            "render.width=48".to_string(),
            "render.height=48".to_string(),
            "render.polarization=\"on\"".to_string(),
            format!("render.crystal=\"{crystal}\""),
            "gem.0.material.n_o=1.64".to_string(),
            format!("gem.0.material.n_e={n_e}"),
            "gem.0.material.alpha_o_per_mm=[0.3, 0.1, 0.3]".to_string(),
            "gem.0.material.alpha_e_per_mm=[0.3, 0.1, 0.3]".to_string(),
        ]
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    let run = |overrides: Vec<String>| {
        let d = parse(base, "default", &overrides).expect("parse");
        let s = Scene::build(&d).expect("build");
        render_film(&s, 96, &pool).mean()
    };
    let iso = run(set("1.64", "isotropic-mean"));
    let xtal = run(set("1.6400001", "full"));
    // Compare the stone's region (centre of the frame) channel by channel, S0 and S1.
    let region: Vec<usize> = (16..32)
        .flat_map(|y| (12..36).map(move |x| y * 48 + x))
        .collect();
    for k in [0usize, 1, 4, 5, 8] {
        let a: Vec<f64> = region.iter().map(|&i| iso[i][k] as f64).collect();
        let b: Vec<f64> = region.iter().map(|&i| xtal[i][k] as f64).collect();
        let n = a.len() as f64;
        let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
        let var =
            |v: &[f64], m: f64| v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0) / n;
        let sigma = (var(&a, ma) + var(&b, mb)).sqrt();
        assert!(
            (ma - mb).abs() < 4.0 * sigma + 1e-4,
            "component {k}: {ma} vs {mb} (σ {sigma})"
        );
    }
}

/// A quartz plate (n_o 1.54421, n_e 1.55331, Δn constant), axis in the plate at 45° to a
/// polarizing sheet on the light below, seen through the camera polarizer. The auto model must
/// call it a thin plate (o/e separation far below a pixel) and render it as one retarder.
fn quartz_plate(thickness_mm: f64, colour: &str) -> String {
    format!(
        r#"
[render]
width = 32
height = 32
max_depth = 32
colour = "{colour}"
rgb_wavelengths_nm = [589.3, 589.3, 589.3]
{TOP_CAMERA}
{BACKLIGHT}
polarizer_deg = 0.0
[[gem]]
size_mm = 10.0
[gem.cut]
style = "slab"
thickness = {}
[gem.material]
n_o = 1.54421
n_e = 1.55331
axis_polar_deg = 90.0
axis_azimuth_deg = 45.0
"#,
        thickness_mm / 10.0
    )
}

/// docs/physics.md §4: 30 µm of quartz (retardation 273 nm) between crossed polarizers at 45°
/// transmits sin²(2φ)·sin²(π·d·Δn/λ) = 0.98674 at 589.3 nm. The plate's Fresnel losses are
/// the same for both analyzer settings, so the measured fraction is crossed / (crossed +
/// parallel).
#[test]
fn thin_quartz_plate_between_crossed_polarizers() {
    let (scene, stokes) = render(&quartz_plate(0.030, "rgb"), 16);
    assert_eq!(
        scene.gems[0].material.coherence,
        gemscope::materials::Coherence::Retarder,
        "{:?}",
        scene.model_reasons
    );
    assert!(scene.model_reasons.iter().any(|r| r.contains("thin plate")));
    let (crossed, sc) = stats(&stokes, Some(90.0));
    let (parallel, sp) = stats(&stokes, Some(0.0));
    let f = crossed / (crossed + parallel);
    let sigma = (sc + sp) / (crossed + parallel);
    assert!((f - 0.98674).abs() < 2e-4 + 3.0 * sigma, "{f} ± {sigma}");
    // Analyzer along the plate's axis (45°): both eigenwaves pass the same, f = 1/2.
    let (at45, _) = stats(&stokes, Some(45.0));
    assert!((at45 / (crossed + parallel) - 0.5).abs() < 2e-3 + 3.0 * sigma);
}

/// The first-order red-violet of the Michel-Lévy chart: retardation 550 nm, crossed
/// polarizers at 45°, rendered spectrally under D65: Y = 0.052 of the open transmission and
/// chromaticity xy = (0.221, 0.086) (docs/physics.md §4).
#[test]
fn michel_levy_first_order_red_violet() {
    let (scene, stokes) = render(&quartz_plate(550e-6 / 0.0091, "spectral"), 64);
    assert!(scene.models.spectral);
    assert_eq!(
        scene.gems[0].material.coherence,
        gemscope::materials::Coherence::Retarder
    );
    let mean = |pol: f64| {
        let c = colour(&stokes, Some(pol));
        let n = c.len() as f64;
        [0, 1, 2].map(|k| c.iter().map(|p| p[k] as f64).sum::<f64>() / n)
    };
    let crossed = gemscope::spectrum::linear_srgb_to_xyz(mean(90.0));
    let parallel = gemscope::spectrum::linear_srgb_to_xyz(mean(0.0));
    let y = crossed[1] / (crossed[1] + parallel[1]);
    let [x, yy] = gemscope::spectrum::xyz_to_xy(crossed);
    assert!((y - 0.052).abs() < 0.006, "Y {y}");
    assert!(
        (x - 0.221).abs() < 0.012 && (yy - 0.086).abs() < 0.012,
        "xy ({x}, {yy})"
    );
}

/// Spectral transport through a dispersive stone: a clear slab with diamond's dispersion, 30°
/// incidence, over an emitter below. Every refraction terminates the companion wavelengths
/// (the hero carries the estimate ×4), so the rendered luminance must equal the quadrature
/// Y = ∫ ȳ·D65·T(λ) dλ / ∫ ȳ·D65 with T(λ) = ½ Σ_{s,p} (1 − R)/(1 + R) at n(λ).
#[test]
fn dispersive_slab_luminance_matches_the_spectral_quadrature() {
    use gemscope::optics::dispersion::{LAMBDA_D_NM, diamond};
    use gemscope::optics::fresnel::reflectance;
    use gemscope::spectrum::{cmf, illuminant_d65_normalized, linear_srgb_to_xyz};
    let toml = format!(
        r#"
[render]
width = 48
height = 48
max_depth = 64
{TOP_CAMERA}
[[gem]]
size_mm = 100.0
rotation_deg = [30.0, 0.0, 0.0]
[gem.cut]
style = "slab"
thickness = 0.05
[gem.material]
n = 2.41726
dispersion = "diamond"
[lighting.dome]
zenith = [0.0, 0.0, 0.0]
horizon = [0.0, 0.0, 0.0]
ground = [1.0, 1.0, 1.0]
"#
    );
    let (scene, stokes) = render(&toml, 64);
    assert!(
        scene.models.spectral,
        "dispersion must select spectral rendering"
    );
    let c = colour(&stokes, None);
    let ys: Vec<f64> = c
        .iter()
        .map(|p| linear_srgb_to_xyz(p.map(|v| v as f64))[1])
        .collect();
    let n = ys.len() as f64;
    let y = ys.iter().sum::<f64>() / n;
    let sigma = (ys.iter().map(|v| (v - y).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
    let m = diamond();
    let (mut num, mut den) = (0.0, 0.0);
    for l in 360..=830 {
        let l = l as f64;
        let eta = 2.41726 + m.n(l) - m.n(LAMBDA_D_NM);
        let (rs, rp) = reflectance(30f64.to_radians().cos(), eta);
        let t = 0.5 * ((1.0 - rs) / (1.0 + rs) + (1.0 - rp) / (1.0 + rp));
        let w = cmf(l)[1] * illuminant_d65_normalized(l);
        num += w * t;
        den += w;
    }
    let want = num / den;
    assert!(sigma < 4e-3, "too noisy: {sigma}");
    assert!(
        (y - want).abs() < 3.0 * sigma + 2e-3,
        "Y {y} ± {sigma} vs {want}"
    );
}
