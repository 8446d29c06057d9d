//! The stored gallery of strangers that supplies negative samples (the paper uses a
//! customised Market-1501; the repository ships crops of seven people in
//! `testdata/vision/gallery/`).

use std::path::{Path, PathBuf};

use crate::detect::{ImageDirError, ImageError, image_files_in, load_rgb};
use crate::embed::{AppearanceEmbedder, EmbedError};

/// Errors of building a gallery.
#[derive(Debug, thiserror::Error)]
pub enum GalleryError {
    /// The folder could not be listed or holds no images.
    #[error(transparent)]
    Dir(#[from] ImageDirError),
    /// An image could not be read.
    #[error(transparent)]
    Image(#[from] ImageError),
    /// The embedder failed.
    #[error(transparent)]
    Embed(#[from] EmbedError),
    /// Embeddings of different lengths, or with non-finite values.
    #[error("gallery embedding {index} is invalid: {reason}")]
    InvalidEmbedding {
        /// Position in the gallery.
        index: usize,
        /// What is wrong.
        reason: String,
    },
}

/// A set of embeddings of people who are not the leader.
#[derive(Debug, Clone, Default)]
pub struct Gallery {
    embeddings: Vec<Vec<f32>>,
    sources: Vec<PathBuf>,
}

impl Gallery {
    /// A gallery from ready embeddings (all the same length, finite).
    pub fn from_embeddings(embeddings: Vec<Vec<f32>>) -> Result<Self, GalleryError> {
        if let Some(first) = embeddings.first() {
            for (index, e) in embeddings.iter().enumerate() {
                if e.len() != first.len() || e.is_empty() {
                    return Err(GalleryError::InvalidEmbedding {
                        index,
                        reason: format!("{} values, expected {}", e.len(), first.len()),
                    });
                }
                if e.iter().any(|x| !x.is_finite()) {
                    return Err(GalleryError::InvalidEmbedding {
                        index,
                        reason: "non-finite value".into(),
                    });
                }
            }
        }
        Ok(Self {
            embeddings,
            sources: Vec::new(),
        })
    }

    /// Embeds every image of a folder (sorted by name) with `embedder`.
    pub fn from_dir(
        dir: &Path,
        embedder: &mut dyn AppearanceEmbedder,
    ) -> Result<Self, GalleryError> {
        let files = image_files_in(dir)?;
        let images = files
            .iter()
            .map(|f| load_rgb(f))
            .collect::<Result<Vec<_>, _>>()?;
        let refs: Vec<_> = images.iter().collect();
        let embeddings = embedder.embed(&refs)?;
        Ok(Self {
            embeddings,
            sources: files,
        })
    }

    /// Number of embeddings.
    pub fn len(&self) -> usize {
        self.embeddings.len()
    }

    /// No embeddings.
    pub fn is_empty(&self) -> bool {
        self.embeddings.is_empty()
    }

    /// Length of the embeddings, if any.
    pub fn dim(&self) -> Option<usize> {
        self.embeddings.first().map(Vec::len)
    }

    /// The `i`-th embedding.
    pub fn embedding(&self, i: usize) -> Option<&[f32]> {
        self.embeddings.get(i).map(Vec::as_slice)
    }

    /// The files the embeddings came from (empty for [`Gallery::from_embeddings`]).
    pub fn sources(&self) -> &[PathBuf] {
        &self.sources
    }
}
