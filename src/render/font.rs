//! Bitmap fonts: a 3 × 5 one for frame labels (digits, `t`, `=`, `.`, `-` and space) and
//! the 8 × 8 one of `font8x8` for labels of any ASCII text.

use super::image::Image;

/// Rows of a glyph, top first; bit 2 is the left column.
fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b111, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b010, 0b010, 0b010],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        't' => [0b010, 0b111, 0b010, 0b010, 0b011],
        '=' => [0b000, 0b111, 0b000, 0b111, 0b000],
        '.' => [0b000, 0b000, 0b000, 0b000, 0b010],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        _ => [0; 5],
    }
}

/// Draws `text` with its top-left corner at `(x, y)`, each font pixel a `size` × `size`
/// square; characters outside the font are blank.
pub(crate) fn draw_text(image: &mut Image, text: &str, x: u32, y: u32, size: u32, color: [u8; 3]) {
    for (k, c) in text.chars().enumerate() {
        let x0 = x + k as u32 * 4 * size;
        for (row, bits) in glyph(c).iter().enumerate() {
            for col in 0..3u32 {
                if bits & (0b100 >> col) != 0 {
                    for dy in 0..size {
                        for dx in 0..size {
                            image.set(x0 + col * size + dx, y + row as u32 * size + dy, color);
                        }
                    }
                }
            }
        }
    }
}

/// Width in pixels of `text` drawn by [`draw_label`] at `scale`: 8 · scale per character.
pub fn label_width(text: &str, scale: u32) -> u32 {
    (text.chars().count() as u32).saturating_mul(8 * scale)
}

/// Draws `text` in the public-domain 8 × 8 bitmap font (crate `font8x8`, printable ASCII;
/// other characters show as `?`) with its top-left corner at `(x, y)`, each font pixel a
/// `scale` × `scale` square; pixels outside the image are dropped. For labels of any
/// text (row names of a glyph sheet), where the 3 × 5 digits of frame labels do not reach.
pub fn draw_label(image: &mut Image, text: &str, x: u32, y: u32, scale: u32, color: [u8; 3]) {
    for (k, c) in text.chars().enumerate() {
        let code = if c.is_ascii() && !c.is_ascii_control() {
            c as usize
        } else {
            '?' as usize
        };
        let rows = font8x8::legacy::BASIC_LEGACY[code];
        let x0 = x.saturating_add((k as u32).saturating_mul(8 * scale));
        for (row, bits) in rows.iter().enumerate() {
            for col in 0..8u32 {
                // Bit 0 is the leftmost pixel of a row.
                if bits & (1 << col) != 0 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            image.set(
                                x0.saturating_add(col * scale + dx),
                                y.saturating_add(row as u32 * scale + dy),
                                color,
                            );
                        }
                    }
                }
            }
        }
    }
}
