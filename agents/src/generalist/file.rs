//! A trained learned index on disk: `index.json` in a policy folder (`ntnsim train-generalist`
//! writes it; `--policy FOLDER` and the shipped `generalist` read it). One JSON file: the
//! format's name and version, the network, and what it was trained on (for the reader; the
//! policy plays without it). A file is checked whole when read — format, version, the
//! weights' count for the width, every weight finite — so a truncated or edited file is an
//! error that names it, never a panic or a policy that plays NaN.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::net::IndexNet;
use crate::learned::checkpoint::CheckpointError;

/// The file a learned-index policy folder holds.
pub const FILE_NAME: &str = "index.json";
/// Its `format` field.
pub const FORMAT: &str = "ntnsim-learned-index";
/// The version this build reads and writes (1: the features of [`super::features`]).
pub const VERSION: u32 = 1;

/// `index.json`'s contents.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IndexFile {
    /// [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The network.
    pub net: IndexNet,
    /// How it was trained: the suite, its digest, generations, the command (free-form).
    #[serde(default)]
    pub trained: serde_json::Value,
}

impl IndexFile {
    /// The file of `net`, with its training's description.
    pub fn new(net: IndexNet, trained: serde_json::Value) -> IndexFile {
        IndexFile {
            format: FORMAT.to_owned(),
            version: VERSION,
            net,
            trained,
        }
    }

    /// Parses and checks `text`, read from `path`.
    pub fn parse(text: &str, path: &Path) -> Result<IndexFile, CheckpointError> {
        let corrupt = |reason: String| CheckpointError::Corrupt {
            path: path.to_owned(),
            reason,
        };
        let file: IndexFile = serde_json::from_str(text)
            .map_err(|e| corrupt(format!("line {} column {}: {e}", e.line(), e.column())))?;
        if file.format != FORMAT || file.version != VERSION {
            return Err(corrupt(format!(
                "format {:?} version {}: this build reads {FORMAT:?} version {VERSION}",
                file.format, file.version
            )));
        }
        if !file.net.is_consistent() {
            return Err(corrupt(format!(
                "net: {} weights for hidden {} (hidden must be 1 to {}; expected {} weights for it, every one finite)",
                file.net.weights.len(),
                file.net.hidden,
                IndexNet::MAX_HIDDEN,
                IndexNet::weight_count(file.net.hidden.min(IndexNet::MAX_HIDDEN))
            )));
        }
        Ok(file)
    }

    /// Reads the `index.json` of `folder`.
    pub fn load(folder: &Path) -> Result<IndexFile, CheckpointError> {
        let path = folder.join(FILE_NAME);
        let text = std::fs::read_to_string(&path).map_err(|e| CheckpointError::Io {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        IndexFile::parse(&text, &path)
    }

    /// The file as JSON text (`f64`s written to round-trip exactly).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}
