//! An 8-bit RGB image and its PNG encoder (the `png` feature, on by default), which every
//! PNG the crate writes goes through.

#[cfg(feature = "png")]
use std::io;
#[cfg(feature = "png")]
use std::path::Path;

#[cfg(feature = "png")]
use super::error::RenderError;
#[cfg(feature = "png")]
use crate::mesh::io::write::atomically;

/// An 8-bit RGB image, rows top to bottom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width · height` pixels, row-major.
    pub pixels: Vec<[u8; 3]>,
}

impl Image {
    /// An image filled with `color`.
    pub fn filled(width: u32, height: u32, color: [u8; 3]) -> Image {
        Image {
            width,
            height,
            pixels: vec![color; width as usize * height as usize],
        }
    }

    /// The pixel at column `x`, row `y` (`None` outside).
    pub fn get(&self, x: u32, y: u32) -> Option<[u8; 3]> {
        (x < self.width && y < self.height)
            .then(|| self.pixels[y as usize * self.width as usize + x as usize])
    }

    /// Sets the pixel at column `x`, row `y`; outside the image it does nothing.
    pub fn set(&mut self, x: u32, y: u32, color: [u8; 3]) {
        if x < self.width && y < self.height {
            self.pixels[y as usize * self.width as usize + x as usize] = color;
        }
    }

    /// The images side by side, top-aligned, separated by `gap` columns of `fill`.
    pub fn hstack(images: &[Image], gap: u32, fill: [u8; 3]) -> Image {
        let height = images.iter().map(|i| i.height).max().unwrap_or(0);
        let width = images.iter().map(|i| i.width).sum::<u32>() + gap * (images.len().max(1) as u32 - 1);
        let mut out = Image::filled(width, height, fill);
        let mut x0 = 0;
        for image in images {
            for y in 0..image.height {
                for x in 0..image.width {
                    let i = y as usize * image.width as usize + x as usize;
                    out.set(x0 + x, y, image.pixels[i]);
                }
            }
            x0 += image.width + gap;
        }
        out
    }

    /// Copies `src` into this image with its top-left corner at `(x, y)`; what falls
    /// outside is dropped (for assembling grids of frames, such as glyph sheets).
    pub fn blit(&mut self, src: &Image, x: u32, y: u32) {
        for sy in 0..src.height {
            let Some(ty) = y.checked_add(sy).filter(|&t| t < self.height) else {
                break;
            };
            for sx in 0..src.width {
                let Some(tx) = x.checked_add(sx).filter(|&t| t < self.width) else {
                    break;
                };
                self.pixels[ty as usize * self.width as usize + tx as usize] =
                    src.pixels[sy as usize * src.width as usize + sx as usize];
            }
        }
    }

    /// An image of `width · height` pixels from their bytes, three per pixel, row-major
    /// (`None` when the length does not fit).
    pub fn from_rgb(width: u32, height: u32, rgb: &[u8]) -> Option<Image> {
        (rgb.len() == 3 * width as usize * height as usize).then(|| Image {
            width,
            height,
            pixels: rgb.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        })
    }

    /// Writes the image as an 8-bit RGB PNG, atomically (a temporary file beside `path`,
    /// renamed over it), so a reader never sees a partial file.
    ///
    /// # Errors
    /// [`RenderError::BadSize`] for an empty image; [`RenderError::Write`] when the file
    /// cannot be written (the target is then unchanged).
    #[cfg(feature = "png")]
    pub fn write_png(&self, path: impl AsRef<Path>) -> Result<(), RenderError> {
        self.check_size()?;
        atomically(path.as_ref(), |w| self.encode(w))?;
        Ok(())
    }

    /// The image as the bytes of an 8-bit RGB PNG.
    ///
    /// # Errors
    /// [`RenderError::BadSize`] for an empty image, [`RenderError::Encode`] if the encoder
    /// fails (not expected in memory).
    #[cfg(feature = "png")]
    pub fn png_bytes(&self) -> Result<Vec<u8>, RenderError> {
        self.check_size()?;
        let mut bytes = Vec::new();
        self.encode(&mut bytes).map_err(RenderError::Encode)?;
        Ok(bytes)
    }

    #[cfg(feature = "png")]
    fn check_size(&self) -> Result<(), RenderError> {
        if self.width == 0 || self.height == 0 {
            return Err(RenderError::BadSize {
                message: format!("{} × {} pixels", self.width, self.height),
            });
        }
        Ok(())
    }

    #[cfg(feature = "png")]
    fn encode(&self, w: impl io::Write) -> io::Result<()> {
        let bytes: Vec<u8> = self.pixels.iter().flatten().copied().collect();
        let mut encoder = png::Encoder::new(w, self.width, self.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(io::Error::other)?;
        writer.write_image_data(&bytes).map_err(io::Error::other)?;
        writer.finish().map_err(io::Error::other)
    }
}
