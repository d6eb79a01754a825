//! The scene a gemscope image carries: PNG text chunk or EXR header attribute `gemscope:scene`
//! (written by `render::output`), read back so that an image opens as its scene.

use std::path::Path;

/// The key of the scene an image carries.
pub const SCENE_KEY: &str = "gemscope:scene";

/// The scene a gemscope image carries ([`SCENE_KEY`]): a PNG's text chunk or an EXR's header
/// attribute. An error says what is wrong: not readable, or made by something else.
pub fn read_embedded_scene(path: &Path) -> Result<String, String> {
    let missing =
        || format!("carries no gemscope scene (`{SCENE_KEY}`): an image made by another program?");
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    match ext.as_str() {
        "png" => {
            let file =
                std::fs::File::open(path).map_err(|e| format!("cannot read the file: {e}"))?;
            let reader = png::Decoder::new(std::io::BufReader::new(file))
                .read_info()
                .map_err(|e| format!("not a readable PNG: {e}"))?;
            let info = reader.info();
            if let Some(t) = info.utf8_text.iter().find(|t| t.keyword == SCENE_KEY) {
                return t
                    .get_text()
                    .map_err(|e| format!("its scene chunk is damaged: {e}"));
            }
            info.uncompressed_latin1_text
                .iter()
                .find(|t| t.keyword == SCENE_KEY)
                .map(|t| t.text.clone())
                .ok_or_else(missing)
        }
        "exr" => {
            let meta = exr::meta::MetaData::read_from_file(path, false)
                .map_err(|e| format!("not a readable EXR: {e}"))?;
            let value =
                meta.headers
                    .iter()
                    .find_map(|h| {
                        h.own_attributes.other.get(
                            &exr::meta::attribute::Text::from_slice_unchecked(SCENE_KEY.as_bytes()),
                        )
                    })
                    .ok_or_else(missing)?;
            match value {
                exr::meta::attribute::AttributeValue::Text(t) => {
                    String::from_utf8(t.bytes().to_vec())
                        .map_err(|_| "its scene attribute is not UTF-8".to_string())
                }
                _ => Err(missing()),
            }
        }
        other => Err(format!("`.{other}` is not an image gemscope writes")),
    }
}
