//! Shared pieces of the benchmarks: the shipped model files read into core
//! models (by the core's own reader), so that the Rust benches time the
//! robots the Python package ships.

use std::path::Path;

use fastcable_core::{model_file, Manipulator};

/// The folder of the shipped model files.
pub const MODELS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../python/fastcable/data/models");

/// A shipped model file read as a core model.
///
/// # Errors
/// A message naming the file and what is missing or unreadable.
pub fn load_model(path: &Path) -> Result<Manipulator, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    model_file::from_toml(&text)
        .map(|f| f.model)
        .map_err(|e| format!("{}: {e}", path.display()))
}
