//! Turning radiance into files and display pixels: exposure and the sRGB transfer curve,
//! PNG (8- or 16-bit sRGB, render parameters in a text chunk) and EXR (linear 32-bit float
//! with the Stokes channels), always written through [`crate::io::write_atomic`], so an
//! export that fails half-way never leaves half a file; and reading both back as linear
//! pixels ([`read_image`]).

use std::path::{Path, PathBuf};

pub use super::tone::Display;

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

/// Text chunks longer than this many bytes are written deflated.
pub const COMPRESS_TEXT_ABOVE: usize = 1024;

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
        let mut w = enc.write_header()?;
        for (key, value) in text {
            // The embedded scene of a mesh is megabytes of numbers: deflated, it is a
            // fraction of that, and every PNG reader inflates it (iTXt, ISO/IEC 15948 §11.3.4.5).
            let mut chunk = png::text_metadata::ITXtChunk::new(*key, value.clone());
            chunk.compressed = value.len() > COMPRESS_TEXT_ABOVE;
            w.write_text_chunk(&chunk)?;
        }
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
    metadata: &[(&str, String)],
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
    // The same text as a PNG's chunks, as text attributes of the layer header (the bytes are
    // UTF-8; OpenEXR's text attributes are byte strings).
    let mut attributes = LayerAttributes::default();
    for (key, value) in metadata {
        attributes.other.insert(
            Text::from_slice_unchecked(key.as_bytes()),
            AttributeValue::Text(Text::from_slice_unchecked(value.as_bytes())),
        );
    }
    let layer = Layer::new(
        (width as usize, height as usize),
        attributes,
        // Blocks in increasing order: the same image gives the same bytes (unordered, the
        // writer stores blocks as its threads finish them).
        Encoding {
            line_order: LineOrder::Increasing,
            ..Encoding::FAST_LOSSLESS
        },
        AnyChannels::sort(channels.into()),
    );
    let mut cursor = std::io::Cursor::new(Vec::new());
    Image::from_layer(layer).write().to_buffered(&mut cursor)?;
    Ok(cursor.into_inner())
}

pub use crate::scene::embedded::SCENE_KEY;

/// The text chunks an exported PNG carries: enough to render the same image again.
pub fn png_metadata(desc: &crate::scene::SceneDesc, spp: u32) -> Vec<(&'static str, String)> {
    vec![
        (
            "Software",
            format!("gemscope {}", env!("CARGO_PKG_VERSION")),
        ),
        ("gemscope:spp", spp.to_string()),
        (SCENE_KEY, toml::to_string(desc).unwrap_or_default()),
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
    display: Display,
    png_depth: PngDepth,
    metadata: &[(&str, String)],
) -> Result<(), OutputError> {
    let bytes = match extension(path).as_str() {
        "png" => match png_depth {
            PngDepth::Eight => encode_png(
                width,
                height,
                &to_srgb8(&display.map(linear), 0.0),
                metadata,
            )?,
            PngDepth::Sixteen => encode_png_depth(
                width,
                height,
                &to_srgb16(&display.map(linear), 0.0),
                PngDepth::Sixteen,
                metadata,
            )?,
        },
        "exr" => encode_exr(width, height, linear, stokes, metadata)?,
        other => return Err(OutputError::Format(other.to_string())),
    };
    Ok(crate::io::write_atomic(path, &bytes)?)
}

/// The extension of `path` in lower case (empty when it has none): what picks the format.
pub fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default()
}

/// Checks, before rendering, that [`save_image`] will take `path`: a `.png` or `.exr` in a
/// folder that exists and takes a new file.
pub fn check_image_path(path: &Path) -> Result<(), OutputError> {
    match extension(path).as_str() {
        "png" | "exr" => Ok(crate::io::check_writable(path)?),
        other => Err(OutputError::Format(other.to_string())),
    }
}

/// An image read back as linear pixels ([`read_image`]).
#[derive(Clone, Debug, PartialEq)]
pub struct LinearImage {
    pub width: u32,
    pub height: u32,
    /// Linear RGB, row by row from the top: an EXR's `R`, `G`, `B`; a PNG decoded from sRGB.
    pub linear: Vec<[f32; 3]>,
    /// An EXR's `S0.R` … `S3.B` (element `4k + j` is `S_j` of channel `k`), as
    /// [`encode_exr`] writes them; `None` for a PNG or an EXR without them.
    pub stokes: Option<Vec<[f32; 12]>>,
}

/// Why an image could not be read, naming the file.
#[derive(Debug, thiserror::Error)]
#[error("{}: {kind}", path.display())]
pub struct ReadError {
    pub path: PathBuf,
    pub kind: ReadErrorKind,
}

#[derive(Debug, thiserror::Error)]
pub enum ReadErrorKind {
    #[error("unsupported image format `{0}` (use .png or .exr)")]
    Format(String),
    #[error("{0}")]
    Io(std::io::Error),
    #[error("not a readable PNG: {0}")]
    Png(png::DecodingError),
    #[error("not a readable EXR: {0}")]
    Exr(exr::error::Error),
    #[error("{0}")]
    Content(String),
}

/// Reads a PNG (8- or 16-bit; grey or RGB, alpha ignored; decoded as sRGB with
/// [`crate::spectrum::srgb_decode`]) or an EXR with float `R`, `G`, `B` channels and, when all
/// twelve are there, the Stokes channels [`encode_exr`] writes, by the extension of `path`.
/// Non-finite EXR values are an error, naming the channel and pixel.
pub fn read_image(path: &Path) -> Result<LinearImage, ReadError> {
    let err = |kind| ReadError {
        path: path.to_path_buf(),
        kind,
    };
    let decode = match extension(path).as_str() {
        "png" => decode_png,
        "exr" => decode_exr,
        other => return Err(err(ReadErrorKind::Format(other.to_string()))),
    };
    let bytes = std::fs::read(path).map_err(|e| err(ReadErrorKind::Io(e)))?;
    decode(&bytes).map_err(err)
}

fn decode_png(bytes: &[u8]) -> Result<LinearImage, ReadErrorKind> {
    let content = |m: String| ReadErrorKind::Content(m);
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    // Palettes and bit depths below 8 expanded to 8-bit grey or RGB(A).
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(ReadErrorKind::Png)?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| content("image too large".into()))?;
    let mut buf = vec![0; size];
    let info = reader.next_frame(&mut buf).map_err(ReadErrorKind::Png)?;
    let channels = match info.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => return Err(content("unexpanded palette".into())),
    };
    let sixteen = match info.bit_depth {
        png::BitDepth::Eight => false,
        png::BitDepth::Sixteen => true,
        d => return Err(content(format!("unsupported bit depth {d:?}"))),
    };
    let n = info.width as usize * info.height as usize;
    let stride = channels * if sixteen { 2 } else { 1 };
    let data = buf
        .get(..n * stride)
        .ok_or_else(|| content("truncated pixel data".into()))?;
    let lut8: Vec<f32> = (0..=255u8)
        .map(|v| crate::spectrum::srgb_decode(f64::from(v) / 255.0) as f32)
        .collect();
    let value = |px: &[u8], k: usize| {
        if sixteen {
            let v = u16::from_be_bytes([px[2 * k], px[2 * k + 1]]);
            crate::spectrum::srgb_decode(f64::from(v) / 65535.0) as f32
        } else {
            lut8[usize::from(px[k])]
        }
    };
    let linear = data
        .chunks_exact(stride)
        .map(|px| {
            if channels < 3 {
                [value(px, 0); 3]
            } else {
                [0, 1, 2].map(|k| value(px, k))
            }
        })
        .collect();
    Ok(LinearImage {
        width: info.width,
        height: info.height,
        linear,
        stokes: None,
    })
}

fn decode_exr(bytes: &[u8]) -> Result<LinearImage, ReadErrorKind> {
    use exr::prelude::ReadChannels as _;
    use exr::prelude::ReadLayers as _;
    let content = |m: String| ReadErrorKind::Content(m);
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(bytes))
        .map_err(ReadErrorKind::Exr)?;
    let layer = image.layer_data;
    let (w, h) = (layer.size.width(), layer.size.height());
    let too_large = || content(format!("image size {w}×{h} is too large"));
    let (width, height) = (
        u32::try_from(w).map_err(|_| too_large())?,
        u32::try_from(h).map_err(|_| too_large())?,
    );
    let n = w * h;
    // A channel's samples, row by row, all finite; `None` when the layer has no such channel.
    let channel = |name: &str| -> Result<Option<Vec<f32>>, ReadErrorKind> {
        let Some(c) = layer.channel_data.list.iter().find(|c| c.name.eq(name)) else {
            return Ok(None);
        };
        let v: Vec<f32> = c.sample_data.values_as_f32().collect();
        if v.len() != n {
            return Err(content(format!(
                "channel `{name}` has {} samples for {w}×{h} pixels (subsampled?)",
                v.len()
            )));
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(content(format!(
                "non-finite value {} in channel `{name}` at pixel ({}, {})",
                v[i],
                i % w,
                i / w
            )));
        }
        Ok(Some(v))
    };
    let mut rgb = Vec::with_capacity(3);
    for name in ["R", "G", "B"] {
        rgb.push(channel(name)?.ok_or_else(|| {
            content(format!(
                "no `{name}` channel (expected R, G, B, as gemscope writes)"
            ))
        })?);
    }
    let linear = (0..n).map(|i| [rgb[0][i], rgb[1][i], rgb[2][i]]).collect();
    let mut stokes_channels = Vec::with_capacity(12);
    for c in ["R", "G", "B"] {
        for j in 0..4 {
            if let Some(v) = channel(&format!("S{j}.{c}"))? {
                stokes_channels.push(v);
            }
        }
    }
    let stokes = match stokes_channels.len() {
        0 => None,
        12 => Some(
            (0..n)
                .map(|i| std::array::from_fn(|e| stokes_channels[e][i]))
                .collect(),
        ),
        k => {
            return Err(content(format!(
                "{k} of the 12 Stokes channels S0.R … S3.B (all or none expected)"
            )));
        }
    };
    Ok(LinearImage {
        width,
        height,
        linear,
        stokes,
    })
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

    /// An EXR's blocks are compressed on several threads; the file must still be the same
    /// bytes every time (an export compared with `cmp` or hashed in a cache).
    #[test]
    fn the_same_image_gives_the_same_exr_bytes() {
        let (w, h) = (97, 211);
        let linear: Vec<[f32; 3]> = (0..w * h)
            .map(|i| [(i % 13) as f32, (i % 7) as f32 * 0.1, 0.5])
            .collect();
        let stokes: Vec<[f32; 12]> = linear.iter().map(|p| [p[0]; 12]).collect();
        let first = encode_exr(w, h, &linear, Some(&stokes), &[]).unwrap();
        for _ in 0..4 {
            assert!(encode_exr(w, h, &linear, Some(&stokes), &[]).unwrap() == first);
        }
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
            Display::clip(0.0),
            PngDepth::Eight,
            &[
                ("gemscope:scene", "n = 1.62".into()),
                ("gemscope:long", "vertices = [0.125, 0.25]\n".repeat(20_000)),
            ],
        )
        .expect("png");
        // 500 kB of text, deflated.
        let size = std::fs::metadata(&png_path).expect("size").len();
        assert!(size < 20_000, "{size} bytes");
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
        let long = text
            .iter()
            .find(|t| t.keyword == "gemscope:long")
            .expect("long");
        assert!(long.compressed);
        assert_eq!(long.get_text().expect("inflate").len(), 20_000 * 25);
        let exr_path = dir.path().join("a.exr");
        save_image(
            &exr_path,
            4,
            3,
            &px,
            None,
            Display::clip(0.0),
            PngDepth::Eight,
            &[],
        )
        .expect("exr");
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
                Display::clip(0.0),
                PngDepth::Eight,
                &[]
            ),
            Err(OutputError::Format(_))
        ));
    }

    #[test]
    fn read_image_gives_back_what_was_written() {
        let dir = tempfile::tempdir().expect("tmp");
        let px: Vec<[f32; 3]> = (0..12).map(|i| [i as f32 / 12.0, 0.25, 2.0]).collect();
        let st: Vec<[f32; 12]> = (0..12)
            .map(|i| std::array::from_fn(|e| i as f32 - e as f32 * 0.5))
            .collect();
        let exr_path = dir.path().join("a.EXR");
        save_image(
            &exr_path,
            4,
            3,
            &px,
            Some(&st),
            Display::clip(0.0),
            PngDepth::Eight,
            &[],
        )
        .expect("exr");
        let back = read_image(&exr_path).expect("read exr");
        assert_eq!((back.width, back.height), (4, 3));
        assert_eq!(back.linear, px);
        assert_eq!(back.stokes.as_deref(), Some(&st[..]));
        let plain = dir.path().join("plain.exr");
        save_image(
            &plain,
            4,
            3,
            &px,
            None,
            Display::clip(0.0),
            PngDepth::Eight,
            &[],
        )
        .expect("exr");
        assert_eq!(read_image(&plain).expect("read").stokes, None);
        // PNG: the displayed pixels come back (8-bit exactly; 16-bit within an 8-bit step).
        for depth in [PngDepth::Eight, PngDepth::Sixteen] {
            let png_path = dir.path().join("a.png");
            save_image(&png_path, 4, 3, &px, None, Display::clip(0.0), depth, &[]).expect("png");
            let back = read_image(&png_path).expect("read png");
            assert_eq!(
                (back.width, back.height, back.stokes.is_none()),
                (4, 3, true)
            );
            for (a, b) in to_srgb8(&back.linear, 0.0).iter().zip(to_srgb8(&px, 0.0)) {
                assert!(
                    a.abs_diff(b) <= u8::from(depth == PngDepth::Sixteen),
                    "{a} vs {b}"
                );
            }
        }
        // Errors name the file.
        let mut bad = px.clone();
        bad[5][1] = f32::NAN;
        let nan = dir.path().join("nan.exr");
        save_image(
            &nan,
            4,
            3,
            &bad,
            None,
            Display::clip(0.0),
            PngDepth::Eight,
            &[],
        )
        .expect("exr");
        let e = read_image(&nan).unwrap_err().to_string();
        assert!(
            e.contains("nan.exr") && e.contains("`G` at pixel (1, 1)"),
            "{e}"
        );
        let e = read_image(&dir.path().join("missing.png")).unwrap_err();
        assert!(matches!(e.kind, ReadErrorKind::Io(_)), "{e}");
        assert!(e.to_string().contains("missing.png"), "{e}");
        let junk = dir.path().join("junk.png");
        std::fs::write(&junk, b"not a png").expect("write");
        assert!(matches!(
            read_image(&junk).unwrap_err().kind,
            ReadErrorKind::Png(_)
        ));
        assert!(matches!(
            read_image(&dir.path().join("a.tif")).unwrap_err().kind,
            ReadErrorKind::Format(_)
        ));
    }
}
