use super::*;

/// [`denoise`] of a test image, in fresh buffers, with the young image's luminance term.
fn filter(
    size: (u32, u32),
    stokes: &[PixelStokes],
    variance: &[f32],
    guides: &[Guide],
    sample_albedo: &[[f32; 3]],
    spp: u32,
) -> Vec<PixelStokes> {
    let mut buffers = Buffers::default();
    denoise(
        &mut buffers,
        size,
        stokes,
        variance,
        guides,
        sample_albedo,
        (spp, FADE_SPP),
    )
}

fn guide(signature: u64) -> Guide {
    Guide {
        signature,
        normal: [0.0, 0.0, 1.0],
        albedo: [0.5; 3],
        radiance: [0.0; 3],
        floor_only: false,
    }
}

/// Noise on a flat field falls; an edge between two signatures stays exact.
#[test]
fn flat_noise_falls_and_signature_edges_stay() {
    let (w, h) = (64u32, 32u32);
    let mut rng = crate::sampling::Rng::for_sample(1, 2, 3);
    let n = (w * h) as usize;
    let truth = |x: u32| if x < w / 2 { 0.2f32 } else { 0.8 };
    let stokes: Vec<PixelStokes> = (0..n)
        .map(|i| {
            let v = truth(i as u32 % w) * (0.5 + rng.next_f64() as f32);
            let mut p = [0.0; 12];
            for c in 0..3 {
                p[c * 4] = v;
            }
            p
        })
        .collect();
    // Uniform noise of half width 0.5·truth: variance truth²/12.
    let variance: Vec<f32> = (0..n).map(|i| truth(i as u32 % w).powi(2) / 12.0).collect();
    let guides: Vec<Guide> = (0..n)
        .map(|i| guide(u64::from(i as u32 % w < w / 2)))
        .collect();
    let ones = vec![[1.0f32; 3]; n];
    let after = |spp: u32| filter((w, h), &stokes, &variance, &guides, &ones, spp);
    let out = after(1);
    let rms = |img: &[PixelStokes]| {
        (img.iter()
            .enumerate()
            .map(|(i, p)| (f64::from(p[0]) - f64::from(truth(i as u32 % w))).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt()
    };
    assert!(
        rms(&out) < 0.25 * rms(&stokes),
        "{} vs {}",
        rms(&out),
        rms(&stokes)
    );
    // No light crosses the edge: each side's mean stays its own.
    for side in 0..2 {
        let xs = if side == 0 { 0..w / 2 } else { w / 2..w };
        let mean_in = |img: &[PixelStokes]| {
            let mut s = 0.0;
            for y in 0..h {
                for x in xs.clone() {
                    s += f64::from(img[(y * w + x) as usize][0]);
                }
            }
            s / f64::from(h * w / 2)
        };
        assert!((mean_in(&out) - mean_in(&stokes)).abs() < 0.01 * mean_in(&stokes));
    }
    // Fully faded: the raw image.
    assert_eq!(after(u32::MAX), stokes);
    assert!(
        blend_weight(FADE_SPP, FADE_SPP) == 1.0 && blend_weight(4 * FADE_SPP, FADE_SPP) == 0.25
    );
    assert!(blend_weight(2 * FIRE_FADE_SPP, FIRE_FADE_SPP) == 0.5);
}

/// A printed floor under even light, two samples per pixel: each sample lands on a line
/// (albedo 0.1) or on the paper (0.8) by the pixel's coverage, so the raw pixels along the
/// lines are as ragged as two samples make them. Filtered demodulated, the image is
/// several times closer to the truth than the same filter with the albedo as a guide
/// only, and the paper and the lines keep their brightness.
#[test]
fn a_floor_pixel_is_filtered_with_its_print_divided_out() {
    let (w, h) = (64u32, 64u32);
    let n = (w * h) as usize;
    let light = 1.0f32;
    // A vertical line 2.5 pixels wide every 16 pixels: coverage per pixel column.
    let coverage = |x: u32| {
        let x0 = f64::from(x % 16);
        ((x0 + 1.0).min(6.75) - x0.max(4.25)).clamp(0.0, 1.0) as f32
    };
    let albedo = |c: f32| 0.8 - 0.7 * c;
    let mut rng = crate::sampling::Rng::for_sample(5, 6, 7);
    let (mut stokes, mut sample_albedo) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for i in 0..n {
        let c = coverage(i as u32 % w);
        let a: f32 = (0..2)
            .map(|_| {
                if (rng.next_f64() as f32) < c {
                    0.1
                } else {
                    0.8
                }
            })
            .sum::<f32>()
            / 2.0;
        let v = a * light * (0.9 + 0.2 * rng.next_f64() as f32);
        let mut p = [0.0; 12];
        for ch in 0..3 {
            p[ch * 4] = v;
        }
        stokes.push(p);
        sample_albedo.push([a; 3]);
    }
    let variance: Vec<f32> = stokes.iter().map(|p| 0.05 * p[0] * p[0]).collect();
    let floor = |only: bool| -> Vec<Guide> {
        (0..n)
            .map(|i| Guide {
                albedo: [albedo(coverage(i as u32 % w)); 3],
                radiance: [0.0; 3],
                floor_only: only,
                ..guide(1)
            })
            .collect()
    };
    let rms = |img: &[PixelStokes]| {
        let se: f64 = img
            .iter()
            .enumerate()
            .map(|(i, p)| f64::from(p[0] - albedo(coverage(i as u32 % w)) * light).powi(2))
            .sum();
        (se / n as f64).sqrt()
    };
    let filtered = |floor_only: bool| {
        let guides = floor(floor_only);
        filter((w, h), &stokes, &variance, &guides, &sample_albedo, 2)
    };
    let (demodulated, guided) = (filtered(true), filtered(false));
    let (raw, d, g) = (rms(&stokes), rms(&demodulated), rms(&guided));
    assert!(
        d < 0.25 * g && d < 0.1 * raw,
        "raw {raw:.4}, guided {g:.4}, demodulated {d:.4}"
    );
    // The paper (coverage 0) keeps its brightness.
    let paper: Vec<f64> = (0..n)
        .filter(|&i| coverage(i as u32 % w) == 0.0)
        .map(|i| f64::from(demodulated[i][0]))
        .collect();
    let mean = paper.iter().sum::<f64>() / paper.len() as f64;
    assert!((mean - 0.8).abs() < 0.01, "paper {mean:.4}");
}
