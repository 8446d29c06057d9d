//! Cell features for KCF and CSRT: HOG, grey and colour, channel-major.
//!
//! The sampled window is `cells × cell` pixels on each side; every channel is one
//! `cw × ch` plane of cells:
//!
//! * HOG: [`super::hog::HOG_BINS`] orientation channels (shape);
//! * grey: the cell's mean intensity, scaled to −0.5…0.5 (brightness);
//! * colour: the cell's mean opponent colours `(R − G)/√2` and `(R + G − 2B)/√6`,
//!   scaled by 1/255. These stand in for the *colour names* of the papers: the colour
//!   names table (van de Weijer et al. 2009) is learnt data that this project does not
//!   ship, and the two opponent channels carry the chromatic part of the same
//!   information (hue and saturation) at 2 channels instead of 10.

use footsteps_core::RgbImage;

use super::hog::{HOG_BINS, HogScratch, cell_means, hog};
use super::patch::{Region, Sampler, grey_from_planar};

/// Which feature channels to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FeatureSet {
    /// HOG orientation channels.
    pub hog: bool,
    /// The grey (mean intensity) channel.
    pub grey: bool,
    /// The two opponent-colour channels.
    pub colour: bool,
}

impl FeatureSet {
    /// Number of channels this set produces.
    pub fn channels(&self) -> usize {
        usize::from(self.hog) * HOG_BINS + usize::from(self.grey) + 2 * usize::from(self.colour)
    }
}

/// Computes feature planes from frame windows, reusing its buffers.
#[derive(Debug, Clone)]
pub struct FeatureExtractor {
    set: FeatureSet,
    cell: usize,
    sampler: Sampler,
    rgb: Vec<f32>,
    grey: Vec<f32>,
    hog: HogScratch,
    tmp: Vec<f32>,
}

impl FeatureExtractor {
    /// An extractor for `set` with cells of `cell × cell` pixels (≥ 1).
    pub fn new(set: FeatureSet, cell: usize) -> Self {
        Self {
            set,
            cell: cell.max(1),
            sampler: Sampler::default(),
            rgb: Vec::new(),
            grey: Vec::new(),
            hog: HogScratch::default(),
            tmp: Vec::new(),
        }
    }

    /// Channels per cell.
    pub fn channels(&self) -> usize {
        self.set.channels()
    }

    /// Cell size (px of the sampled window).
    pub fn cell(&self) -> usize {
        self.cell
    }

    /// The planar RGB window of the last [`Self::extract`] (empty without colour).
    pub fn last_rgb(&self) -> &[f32] {
        &self.rgb
    }

    /// Samples `region` to `cw·cell × ch·cell` pixels and writes the feature planes
    /// (`channels() · cw · ch` values) into `out`.
    pub fn extract(
        &mut self,
        frame: &RgbImage,
        region: Region,
        cw: usize,
        ch: usize,
        out: &mut Vec<f32>,
    ) {
        let (pw, ph) = (cw * self.cell, ch * self.cell);
        let n = cw * ch;
        out.resize(self.channels() * n, 0.0);
        if self.set.colour {
            self.sampler.rgb(frame, region, pw, ph, &mut self.rgb);
            grey_from_planar(&self.rgb, &mut self.grey);
        } else {
            self.rgb.clear();
            self.sampler.grey(frame, region, pw, ph, &mut self.grey);
        }
        let mut k = 0;
        if self.set.hog {
            hog(
                &self.grey,
                pw,
                ph,
                self.cell,
                &mut self.hog,
                &mut out[..HOG_BINS * n],
            );
            k += HOG_BINS;
        }
        if self.set.grey {
            cell_means(
                &self.grey,
                pw,
                ph,
                self.cell,
                1.0 / 255.0,
                -0.5,
                &mut out[k * n..(k + 1) * n],
            );
            k += 1;
        }
        if self.set.colour {
            let m = pw * ph;
            self.tmp.resize(m, 0.0);
            let (r, rest) = self.rgb.split_at(m);
            let (g, b) = rest.split_at(m);
            for i in 0..m {
                self.tmp[i] = (r[i] - g[i]) * std::f32::consts::FRAC_1_SQRT_2;
            }
            cell_means(
                &self.tmp,
                pw,
                ph,
                self.cell,
                1.0 / 255.0,
                0.0,
                &mut out[k * n..(k + 1) * n],
            );
            let inv6 = 1.0 / 6.0f32.sqrt();
            for i in 0..m {
                self.tmp[i] = (r[i] + g[i] - 2.0 * b[i]) * inv6;
            }
            cell_means(
                &self.tmp,
                pw,
                ph,
                self.cell,
                1.0 / 255.0,
                0.0,
                &mut out[(k + 1) * n..(k + 2) * n],
            );
        }
    }
}
