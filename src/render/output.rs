//! Turning radiance into files and display pixels: exposure and the sRGB transfer curve,
//! PNG (8- or 16-bit sRGB, render parameters in a text chunk) and EXR (linear 32-bit float
//! with the Stokes channels), always written through [`crate::io::write_atomic`], so an
//! export that fails half-way never leaves half a file.

use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("unsupported output format `{0}` (use .png or .exr)")]
    Format(String),
    #[error(transparent)]
    Write(#[from] crate::io::WriteError),
    #[error("PNG encoding failed: {0}")]
    Png(#[from] png::EncodingError),
    #[error("EXR encoding failed: {0}")]
    Exr(#[from] exr::error::Error),
    #[error("image size {0}×{1} does not match {2} pixels")]
    Size(u32, u32, usize),
}

/// sRGB transfer function clipped to the display: linear [0, 1] → encoded [0, 1]
/// ([`crate::spectrum::srgb_encode`], IEC 61966-2-1, on the clipped value).
pub fn srgb_encode_clipped(linear: f32) -> f32 {
    crate::spectrum::srgb_encode(f64::from(linear.clamp(0.0, 1.0))) as f32
}

/// Linear colour seen through an optional ideal linear polarizer at `polarizer_deg` (from the
/// image's right towards its top): I = ½(S0 + S1 cos 2θ + S2 sin 2θ) (Malus; Collett, "Linear
/// polarizer" Mueller matrix, first row). Without a filter, I = S0.
pub fn colour(stokes: &[[f32; 12]], polarizer_deg: Option<f64>) -> Vec<[f32; 3]> {
    match polarizer_deg {
        None => stokes.iter().map(|s| [s[0], s[4], s[8]]).collect(),
        Some(deg) => {
            let t = 2.0 * deg.to_radians();
            let (c, sn) = (t.cos() as f32, t.sin() as f32);
            stokes
                .iter()
                .map(|s| [0, 1, 2].map(|k| 0.5 * (s[4 * k] + c * s[4 * k + 1] + sn * s[4 * k + 2])))
                .collect()
        }
    }
}

/// Display pixels: linear radiance × 2^exposure, clipped, sRGB-encoded, 8 bits per channel.
/// NaN shows as black rather than poisoning the image.
pub fn to_srgb8(pixels: &[[f32; 3]], exposure_ev: f64) -> Vec<u8> {
    let scale = 2f32.powf(exposure_ev as f32);
    let lut: Vec<u8> = (0..4096)
        .map(|i| (srgb_encode_clipped(i as f32 / 4095.0) * 255.0 + 0.5) as u8)
        .collect();
    pixels
        .iter()
        .flat_map(|p| {
            p.map(|c| {
                let v = c * scale;
                if v.is_nan() || v <= 0.0 {
                    0
                } else {
                    lut[((v.min(1.0) * 4095.0) + 0.5) as usize]
                }
            })
        })
        .collect()
}

/// Display pixels at 16 bits per channel (big-endian, as PNG stores them): the same mapping as
/// [`to_srgb8`] without the 8-bit rounding, for gradings and gentle gradients that 256 levels
/// would band.
pub fn to_srgb16(pixels: &[[f32; 3]], exposure_ev: f64) -> Vec<u8> {
    let scale = 2f32.powf(exposure_ev as f32);
    pixels
        .iter()
        .flat_map(|p| p.map(|c| c * scale))
        .flat_map(|v| {
            let q = if v.is_nan() || v <= 0.0 {
                0
            } else {
                (srgb_encode_clipped(v.min(1.0)) * 65535.0 + 0.5) as u16
            };
            q.to_be_bytes()
        })
        .collect()
}

/// Bits per channel of an exported PNG.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PngDepth {
    #[default]
    Eight,
    Sixteen,
}

pub fn encode_png(
    width: u32,
    height: u32,
    rgb8: &[u8],
    text: &[(&str, String)],
) -> Result<Vec<u8>, OutputError> {
    encode_png_depth(width, height, rgb8, PngDepth::Eight, text)
}

/// A PNG of 8-bit (`rgb`: 3 bytes a pixel) or 16-bit (6 bytes, big-endian) sRGB pixels.
pub fn encode_png_depth(
    width: u32,
    height: u32,
    rgb: &[u8],
    depth: PngDepth,
    text: &[(&str, String)],
) -> Result<Vec<u8>, OutputError> {
    let bytes_per_pixel = match depth {
        PngDepth::Eight => 3,
        PngDepth::Sixteen => 6,
    };
    if rgb.len() != width as usize * height as usize * bytes_per_pixel {
        return Err(OutputError::Size(
            width,
            height,
            rgb.len() / bytes_per_pixel,
        ));
    }
    let rgb8 = rgb;
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(match depth {
            PngDepth::Eight => png::BitDepth::Eight,
            PngDepth::Sixteen => png::BitDepth::Sixteen,
        });
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        for (key, value) in text {
            enc.add_itxt_chunk(key.to_string(), value.clone())?;
        }
        let mut w = enc.write_header()?;
        w.write_image_data(rgb8)?;
        w.finish()?;
    }
    Ok(bytes)
}

/// Linear colour as R, G, B plus, when `stokes` is given, the Stokes components of each
/// channel as `S0.R` … `S3.B` (camera frame: x = image right, y = image up; see
/// docs/scene-format.md).
pub fn encode_exr(
    width: u32,
    height: u32,
    linear: &[[f32; 3]],
    stokes: Option<&[[f32; 12]]>,
) -> Result<Vec<u8>, OutputError> {
    use exr::prelude::*;
    let n = width as usize * height as usize;
    if linear.len() != n || stokes.is_some_and(|s| s.len() != n) {
        return Err(OutputError::Size(width, height, linear.len()));
    }
    let mut channels: Vec<AnyChannel<FlatSamples>> = ["R", "G", "B"]
        .iter()
        .enumerate()
        .map(|(c, name)| {
            AnyChannel::new(
                *name,
                FlatSamples::F32(linear.iter().map(|p| p[c]).collect()),
            )
        })
        .collect();
    if let Some(st) = stokes {
        for (c, cn) in ["R", "G", "B"].iter().enumerate() {
            for i in 0..4 {
                channels.push(AnyChannel::new(
                    format!("S{i}.{cn}").as_str(),
                    FlatSamples::F32(st.iter().map(|p| p[4 * c + i]).collect()),
                ));
            }
        }
    }
    let layer = Layer::new(
        (width as usize, height as usize),
        LayerAttributes::default(),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels.into()),
    );
    let mut cursor = std::io::Cursor::new(Vec::new());
    Image::from_layer(layer).write().to_buffered(&mut cursor)?;
    Ok(cursor.into_inner())
}

/// The text chunks an exported PNG carries: enough to render the same image again.
pub fn png_metadata(desc: &crate::scene::SceneDesc, spp: u32) -> Vec<(&'static str, String)> {
    vec![
        (
            "Software",
            format!("gemscope {}", env!("CARGO_PKG_VERSION")),
        ),
        ("gemscope:spp", spp.to_string()),
        ("gemscope:scene", toml::to_string(desc).unwrap_or_default()),
    ]
}

/// Saves an image by the extension of `path`: `.png` (display-referred, with `exposure_ev`
/// applied, `png_depth` bits per channel and `metadata` stored as text) or `.exr`
/// (scene-referred linear radiance).
pub fn save_image(
    path: &Path,
    width: u32,
    height: u32,
    linear: &[[f32; 3]],
    stokes: Option<&[[f32; 12]]>,
    exposure_ev: f64,
    png_depth: PngDepth,
    metadata: &[(&str, String)],
) -> Result<(), OutputError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let bytes = match ext.as_str() {
        "png" => match png_depth {
            PngDepth::Eight => encode_png(width, height, &to_srgb8(linear, exposure_ev), metadata)?,
            PngDepth::Sixteen => encode_png_depth(
                width,
                height,
                &to_srgb16(linear, exposure_ev),
                PngDepth::Sixteen,
                metadata,
            )?,
        },
        "exr" => encode_exr(width, height, linear, stokes)?,
        other => return Err(OutputError::Format(other.to_string())),
    };
    Ok(crate::io::write_atomic(path, &bytes)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixteen_bit_png_keeps_the_levels_eight_bits_round_away() {
        // A gentle ramp: 256 levels across 1000 pixels band at 8 bits, not at 16.
        let ramp: Vec<[f32; 3]> = (0..1000)
            .map(|i| [0.2 + 0.01 * i as f32 / 1000.0; 3])
            .collect();
        let p16 = to_srgb16(&ramp, 0.0);
        let p8 = to_srgb8(&ramp, 0.0);
        let levels16: std::collections::BTreeSet<u16> = p16
            .chunks_exact(6)
            .map(|c| u16::from_be_bytes([c[0], c[1]]))
            .collect();
        let levels8: std::collections::BTreeSet<u8> = p8.chunks_exact(3).map(|c| c[0]).collect();
        assert!(
            levels16.len() > 100 && levels8.len() < 5,
            "{} vs {}",
            levels16.len(),
            levels8.len()
        );
        // The same curve: the 16-bit value over 257 is the 8-bit one within rounding.
        for (a, b) in p16.chunks_exact(2).zip(&p8) {
            let v = f64::from(u16::from_be_bytes([a[0], a[1]])) / 257.0;
            assert!((v - f64::from(*b)).abs() <= 1.0, "{v} vs {b}");
        }
        // Written as a 16-bit RGB PNG (IHDR bit depth at byte 24, colour type 2 at byte 25).
        let png = encode_png_depth(1000, 1, &p16, PngDepth::Sixteen, &[]).unwrap();
        assert_eq!((png[24], png[25]), (16, 2));
        assert!(encode_png_depth(999, 1, &p16, PngDepth::Sixteen, &[]).is_err());
    }

    #[test]
    fn srgb_curve_matches_the_standard() {
        assert_eq!(srgb_encode_clipped(0.0), 0.0);
        assert!((srgb_encode_clipped(1.0) - 1.0).abs() < 1e-6);
        // 0.5 linear is 0.735357 encoded (IEC 61966-2-1).
        assert!((srgb_encode_clipped(0.5) - 0.735357).abs() < 1e-5);
        assert!((srgb_encode_clipped(0.002) - 0.02584).abs() < 1e-6);
        let px = to_srgb8(&[[0.5, f32::NAN, 4.0]], 0.0);
        assert_eq!(px, vec![188, 0, 255]);
        assert_eq!(to_srgb8(&[[0.25, 0.0, 0.0]], 1.0)[0], 188);
    }

    #[test]
    fn png_and_exr_round_trip_through_decoders() {
        let dir = tempfile::tempdir().expect("tmp");
        let px: Vec<[f32; 3]> = (0..12).map(|i| [i as f32 / 12.0, 0.25, 2.0]).collect();
        let png_path = dir.path().join("a.png");
        save_image(
            &png_path,
            4,
            3,
            &px,
            None,
            0.0,
            PngDepth::Eight,
            &[("gemscope:scene", "n = 1.62".into())],
        )
        .expect("png");
        let img = image::open(&png_path).expect("decode png").to_rgb8();
        assert_eq!(img.dimensions(), (4, 3));
        assert_eq!(img.get_pixel(0, 0).0, [0, 137, 255]);
        let decoder = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(&png_path).expect("open"),
        ));
        let reader = decoder.read_info().expect("info");
        let text = &reader.info().utf8_text;
        assert!(
            text.iter().any(|t| t.keyword == "gemscope:scene"
                && t.get_text().ok().as_deref() == Some("n = 1.62"))
        );
        let exr_path = dir.path().join("a.exr");
        save_image(&exr_path, 4, 3, &px, None, 0.0, PngDepth::Eight, &[]).expect("exr");
        let read = exr::prelude::read_first_rgba_layer_from_file(
            &exr_path,
            |res, _| vec![[0f32; 3]; res.width() * res.height()],
            |buf, pos, (r, g, b, _a): (f32, f32, f32, f32)| buf[pos.y() * 4 + pos.x()] = [r, g, b],
        )
        .expect("decode exr");
        assert_eq!(read.layer_data.size.width(), 4);
        assert_eq!(read.layer_data.channel_data.pixels, px);
        // No temporary files are left behind.
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .expect("ls")
            .map(|e| e.expect("e").file_name())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
        assert!(matches!(
            save_image(
                &dir.path().join("a.tif"),
                4,
                3,
                &px,
                None,
                0.0,
                PngDepth::Eight,
                &[]
            ),
            Err(OutputError::Format(_))
        ));
    }
}
