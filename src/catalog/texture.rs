//! Texture decoding with limits: PNG and JPEG only, dimensions checked from the header before
//! any pixel is decoded, large images downscaled.

use std::io::Cursor;

use super::limits::{ImportError, Limits};
use super::mesh::TextureImage;

/// Decodes an image file's bytes into RGBA8, refusing oversized images and downscaling large ones.
pub fn decode(name: &str, key: &str, bytes: &[u8], limits: &Limits) -> Result<TextureImage, ImportError> {
    // Decoders' messages can end in a newline or span lines: errors are one line.
    let err = |message: String| ImportError::Texture { name: name.to_string(), message: message.split_whitespace().collect::<Vec<_>>().join(" ") };
    let mut reader = image::ImageReader::new(Cursor::new(bytes)).with_guessed_format().map_err(|e| err(e.to_string()))?;
    match reader.format() {
        Some(image::ImageFormat::Png) | Some(image::ImageFormat::Jpeg) => {}
        Some(other) => return Err(err(format!("unsupported image format {other:?} (PNG and JPEG only)"))),
        None => return Err(err("not a PNG or JPEG image".into())),
    }
    let (w, h) = reader.into_dimensions().map_err(|e| err(e.to_string()))?;
    if w == 0 || h == 0 || w > limits.max_texture_side || h > limits.max_texture_side {
        return Err(err(format!("{w}×{h} pixels is over the {0}×{0} limit", limits.max_texture_side)));
    }
    reader = image::ImageReader::new(Cursor::new(bytes)).with_guessed_format().map_err(|e| err(e.to_string()))?;
    let mut il = image::Limits::default();
    il.max_image_width = Some(limits.max_texture_side);
    il.max_image_height = Some(limits.max_texture_side);
    il.max_alloc = Some(limits.max_texture_side as u64 * limits.max_texture_side as u64 * 4 + 1024);
    reader.limits(il);
    let img = reader.decode().map_err(|e| err(e.to_string()))?;
    let mut rgba = img.to_rgba8();
    let side = limits.texture_downscale_side.max(1);
    if rgba.width() > side || rgba.height() > side {
        let s = side as f32 / rgba.width().max(rgba.height()) as f32;
        let (nw, nh) = (((rgba.width() as f32 * s).round() as u32).max(1), ((rgba.height() as f32 * s).round() as u32).max(1));
        rgba = image::imageops::resize(&rgba, nw, nh, image::imageops::FilterType::Triangle);
    }
    Ok(TextureImage { key: key.to_string(), width: rgba.width(), height: rgba.height(), rgba: rgba.into_raw() })
}
