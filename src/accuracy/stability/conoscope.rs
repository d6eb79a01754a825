//! The conoscope's stability cases: directions at and next to the optic axis, where the
//! retardation and the o direction k × c vanish, and at the grazing edge of the widest cone.

use glam::DVec3;

use super::{Cases, Effort, scene_case};
use crate::materials::{Coherence, Inside, Material, Models};
use crate::render::output::colour;
use crate::render::render_film;
use crate::scene::{Scene, parse};

/// A 1 mm c-cut calcite plate in the conoscope out to `cone_deg`, at 589.3 nm.
fn plate_toml(cone_deg: f64, effort: Effort) -> String {
    format!(
        "[render]\nwidth = {s}\nheight = {s}\ncolour = \"rgb\"\nrgb_wavelengths_nm = [589.3, 589.3, 589.3]\n[camera]\nposition_mm = [0.0, 0.0, 50.0]\nup = [0.0, 1.0, 0.0]\n[[gem]]\nsize_mm = 10.0\n[gem.cut]\nstyle = \"slab\"\nthickness = 0.1\n[gem.material]\nn_o = 1.65836\nn_e = 1.48641\naxis_polar_deg = 0.0\n[instrument]\nkind = \"conoscope\"\ncone_deg = {cone_deg}\n",
        s = effort.size | 1
    )
}

/// The figure through the crossed analyzer (first channel), its NaN/Inf sample count and the
/// open (parallel-analyzer) mean.
fn figure(
    cone_deg: f64,
    effort: Effort,
    pool: &rayon::ThreadPool,
) -> Result<(Vec<f64>, u64, f64, u32), String> {
    let desc =
        parse(&plate_toml(cone_deg, effort), "stability.toml", &[]).map_err(|e| e.to_string())?;
    let scene = Scene::build(&desc)?;
    let film = render_film(&scene, effort.spp, pool);
    let mean = pool.install(|| film.mean());
    let crossed: Vec<f64> = colour(&mean, Some(90.0))
        .iter()
        .map(|p| f64::from(p[0]))
        .collect();
    let open: Vec<f64> = colour(&mean, Some(0.0))
        .iter()
        .map(|p| f64::from(p[0]))
        .collect();
    let open = open.iter().sum::<f64>() / open.len() as f64;
    Ok((crossed, film.stats.bad_samples, open, scene.width))
}

pub(super) fn cases(cases: &mut Cases<'_>, effort: Effort, pool: &rayon::ThreadPool) {
    scene_case(
        cases,
        "Conoscope along and next to the optic axis (c-cut calcite)",
        "the o vibration k × c and the retardation vanish: NaN frames, a jump in δ, light at the melatope",
        || {
            let m = Material {
                n_o: 1.65836,
                n_e: 1.48641,
                axis: DVec3::Z,
                coherence: Coherence::Retarder,
                ..Material::isotropic(1.0, DVec3::ZERO)
            };
            let mut out = Vec::new();
            let mut ok = true;
            let mut last = -1.0;
            for rad in [0.0, 1e-12, 1e-9, 1e-6, 1e-3] {
                let s = f64::sin(rad) / m.n_o;
                let d = DVec3::new(s, 0.0, -(1.0 - s * s).sqrt());
                let opd = m.plate_path_difference(d, 1.0 / d.z.abs(), DVec3::Z).abs();
                let a = m.absorb(&Models::FULL, Inside::Iso, d, 1.0, DVec3::Z, &[589.3; 4]);
                let finite = (0..4).all(|c| a.mueller(c).0.iter().flatten().all(|v| v.is_finite()));
                ok &= finite && opd.is_finite() && opd >= last;
                last = opd;
                out.push(format!("{rad:.0e} rad: OPD {opd:.2e} mm"));
            }
            let (crossed, bad, open, w) = figure(12.0, effort, pool)?;
            let centre = crossed[(w / 2 * w + w / 2) as usize];
            ok &= bad == 0 && centre.is_finite() && centre < 1e-2 * open;
            Ok((
                ok,
                format!(
                    "{}, growing from 0 and finite; Mueller matrices finite; rendered: the melatope pixel {centre:.1e} of the open {open:.3}, {bad} NaN/Inf samples",
                    out.join(", ")
                ),
            ))
        },
    );
    scene_case(
        cases,
        "Conoscope at grazing directions (cone 85°)",
        "near-grazing refraction into the plate: NaN, energy above the open light",
        || {
            let (crossed, bad, open, _) = figure(85.0, effort, pool)?;
            let finite = crossed.iter().all(|v| v.is_finite());
            let mean = crossed.iter().sum::<f64>() / crossed.len() as f64;
            let brightest = crossed.iter().copied().fold(0.0, f64::max);
            // Through crossed polarizers at most what the parallel analyzer passes at the
            // table: half the light table's radiance (4) behind its sheet.
            let ok = bad == 0 && finite && mean <= open && brightest <= 2.0 * 1.05;
            Ok((
                ok,
                format!(
                    "crossed mean {mean:.4} ≤ open {open:.4}, brightest pixel {brightest:.3} (table behind its sheet: 2), all finite, {bad} NaN/Inf samples"
                ),
            ))
        },
    );
}
