//! The grey photographs walls, floors and obstacles are drawn with, tiled over the world.
//!
//! The images are compiled into the crate (`textures/`, CC0, see its LICENSE.md), so a
//! rendered run needs no file at run time and every machine draws the same pixels.

use crate::error::SimError;

/// A square grey texture whose side is a power of two, so that tiling is a bit mask.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Texture {
    side_px: usize,
    texels: Vec<u8>,
}

impl Texture {
    /// Decodes a PNG or JPEG into its grey texels (the first channel).
    pub(crate) fn decode(name: &str, bytes: &[u8]) -> Result<Self, SimError> {
        let bad = |reason: String| SimError::Parse {
            file: format!("<footsteps-sim textures/{name}>").into(),
            message: reason,
        };
        let img =
            footsteps_core::image_decode::decode_rgb(bytes).map_err(|e| bad(e.to_string()))?;
        let (w, h) = img.dimensions();
        if w != h || !w.is_power_of_two() {
            return Err(bad(format!(
                "a texture must be square with a power-of-two side, not {w}x{h}"
            )));
        }
        Ok(Self {
            side_px: w as usize,
            texels: img.pixels().map(|p| p.0[0]).collect(),
        })
    }

    /// The texture with its contrast about its mean scaled by `contrast` (1 keeps it).
    pub(crate) fn with_contrast(mut self, contrast: f64) -> Self {
        let n = self.texels.len().max(1) as f64;
        let mean = self.texels.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
        for t in &mut self.texels {
            *t = (mean + contrast * (f64::from(*t) - mean))
                .round()
                .clamp(0.0, 255.0) as u8;
        }
        self
    }

    /// The texel at surface coordinates (`s_m`, `t_m`), the image covering `tile_m` × `tile_m`
    /// metres and repeating beyond.
    #[inline]
    pub(crate) fn at(&self, s_m: f64, t_m: f64, tile_m: f64) -> u8 {
        let n = self.side_px;
        let scale = n as f64 / tile_m;
        let mask = n as i64 - 1;
        let x = ((s_m * scale).floor() as i64 & mask) as usize;
        // Image rows run downwards, surface heights upwards.
        let y = (mask - ((t_m * scale).floor() as i64 & mask)) as usize;
        self.texels[y * n + x]
    }
}

/// The three photographs the renderer uses.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Textures {
    /// Brick: the walls.
    pub(crate) wall: Texture,
    /// Gravel: the floor.
    pub(crate) floor: Texture,
    /// Grass: obstacles (doors, tables, boxes).
    pub(crate) obstacle: Texture,
}

impl Textures {
    /// The textures compiled into the crate.
    pub(crate) fn builtin() -> Result<Self, SimError> {
        Ok(Self {
            wall: Texture::decode("brick.png", include_bytes!("../../../textures/brick.png"))?,
            floor: Texture::decode("gravel.png", include_bytes!("../../../textures/gravel.png"))?,
            obstacle: Texture::decode("grass.png", include_bytes!("../../../textures/grass.png"))?,
        })
    }

    /// Every texture with its contrast scaled by `contrast`.
    pub(crate) fn with_contrast(self, contrast: f64) -> Self {
        Self {
            wall: self.wall.with_contrast(contrast),
            floor: self.floor.with_contrast(contrast),
            obstacle: self.obstacle.with_contrast(contrast),
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_photographs_decode_and_are_not_flat() {
        let t = Textures::builtin().unwrap();
        for tex in [&t.wall, &t.floor, &t.obstacle] {
            assert_eq!(tex.side_px, 256);
            let mean = tex.texels.iter().map(|&v| v as f64).sum::<f64>() / tex.texels.len() as f64;
            let var = tex
                .texels
                .iter()
                .map(|&v| (v as f64 - mean).powi(2))
                .sum::<f64>()
                / tex.texels.len() as f64;
            assert!(
                var.sqrt() > 10.0,
                "a photograph has contrast: σ = {}",
                var.sqrt()
            );
        }
    }

    #[test]
    fn tiling_repeats_every_tile_and_handles_negative_coordinates() {
        let t = Textures::builtin().unwrap().wall;
        for (s, z) in [(0.3, 0.7), (-2.1, 1.3), (17.25, -0.4)] {
            assert_eq!(t.at(s, z, 1.5), t.at(s + 1.5, z, 1.5));
            assert_eq!(t.at(s, z, 1.5), t.at(s, z - 3.0, 1.5));
        }
    }

    #[test]
    fn a_texture_that_is_not_a_square_power_of_two_is_refused() {
        let img = image::RgbImage::new(30, 20);
        let mut png = Vec::new();
        image::DynamicImage::ImageRgb8(img)
            .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .unwrap();
        let err = Texture::decode("odd.png", &png).unwrap_err().to_string();
        assert!(err.contains("odd.png") && err.contains("30x20"), "{err}");
        let err = Texture::decode("junk.png", b"not an image")
            .unwrap_err()
            .to_string();
        assert!(err.contains("junk.png"), "{err}");
    }
}
