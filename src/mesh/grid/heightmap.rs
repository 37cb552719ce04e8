//! PNG heightmaps (a part of [`super`]'s height fields): 8- or 16-bit grayscale,
//! optionally with alpha (transparent pixels are holes), pixel (i, j) from the top left at
//! (i·dx, (H − 1 − j)·dy, z_scale · value / max); the declared size checked against
//! [`GridOptions::max_pixels`] before anything is decoded.

use std::path::Path;

use super::{check_extent, finish, grid_soup, not_grid, spacing, GridOptions};
use crate::mesh::{MeshError, PolygonSoup};

/// The default [`GridOptions::max_pixels`]: 4096 × 4096.
pub const MAX_PIXELS: usize = 1 << 24;

/// Memory a heightmap's pixel costs on its way through the pipeline (grid vertex and face,
/// topology, labelling, curvature), for the limit's message.
pub const BYTES_PER_PIXEL: usize = 400;

/// The widest or tallest heightmap accepted, in pixels.
pub const MAX_IMAGE_SIDE: u32 = 16_384;

/// Reads a grayscale PNG heightmap (8 or 16 bit; alpha 0 marks holes).
pub fn read_png(
    path: &Path,
    bytes: &[u8],
    options: &GridOptions,
) -> Result<PolygonSoup, MeshError> {
    let image_error = |message: String| MeshError::Image {
        path: path.to_path_buf(),
        message,
    };
    // The header's size first: a small file may declare a huge image.
    let mut header = image::ImageReader::new(std::io::Cursor::new(bytes));
    header.set_format(image::ImageFormat::Png);
    if let Ok((w, h)) = header.into_dimensions() {
        let pixels = w as u128 * h as u128;
        if pixels > options.max_pixels as u128 {
            return Err(image_error(format!(
                "the image declares {w} × {h} = {pixels} pixels, over the limit of {} \
                 (about {} MB to compute on); raise it with --max-pixels",
                options.max_pixels,
                pixels * BYTES_PER_PIXEL as u128 / 1_000_000
            )));
        }
    }
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes));
    reader.set_format(image::ImageFormat::Png);
    let mut limits = image::Limits::default();
    limits.max_alloc = Some((options.max_pixels as u64).saturating_mul(16).max(1 << 20));
    limits.max_image_width = Some(MAX_IMAGE_SIDE);
    limits.max_image_height = Some(MAX_IMAGE_SIDE);
    reader.limits(limits);
    let img = reader
        .decode()
        .map_err(|e| image_error(format!("cannot decode the PNG: {e}")))?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    let (values, max): (Vec<f64>, f64) = match &img {
        image::DynamicImage::ImageLuma8(b) => (b.pixels().map(|p| p.0[0] as f64).collect(), 255.0),
        image::DynamicImage::ImageLuma16(b) => {
            (b.pixels().map(|p| p.0[0] as f64).collect(), 65535.0)
        }
        image::DynamicImage::ImageLumaA8(b) => (
            b.pixels()
                .map(|p| if p.0[1] == 0 { f64::NAN } else { p.0[0] as f64 })
                .collect(),
            255.0,
        ),
        image::DynamicImage::ImageLumaA16(b) => (
            b.pixels()
                .map(|p| if p.0[1] == 0 { f64::NAN } else { p.0[0] as f64 })
                .collect(),
            65535.0,
        ),
        other => {
            return Err(image_error(format!(
                "the image is {:?}, expected a grayscale heightmap (8- or 16-bit luma, optionally with alpha); convert it to grayscale first",
                other.color()
            )))
        }
    };
    if w < 2 || h < 2 {
        return Err(not_grid(
            path,
            format!("the image is {w} × {h} pixels, expected at least 2 × 2"),
        ));
    }
    let dx = spacing(path, options.dx, 1.0 / (w.max(h) - 1) as f64)?;
    let dy = spacing(path, options.dy, dx)?;
    check_extent(path, w, h, dx, dy)?;
    if !(options.z_scale.is_finite()) {
        return Err(not_grid(path, "the height scale is not finite".into()));
    }
    // Flip rows so that the top row of the image is at the largest y.
    let mut z = vec![0.0; w * h];
    for j in 0..h {
        for i in 0..w {
            // value / max ≤ 1 first: any finite scale gives finite heights.
            z[(h - 1 - j) * w + i] = options.z_scale * (values[j * w + i] / max);
        }
    }
    finish(path, grid_soup(w, h, &z, dx, dy), w, h)
}
