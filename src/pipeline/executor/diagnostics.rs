//! The diagnostic folder of a stage a guard stopped: its last good state in Parquet and the
//! diagnosis, at `diagnostics/<pipeline>/<stage>/` beside the store's objects, replacing what
//! an earlier failure left there. Never a cache entry.

use std::fs;
use std::io;
use std::path::Path;

use crate::tables::{Table, write_parquet};

/// Writes the diagnostic folder; returns the stage's message with where its state now is.
pub fn write_diagnostic(dir: &Path, message: &str, tables: &[Table]) -> String {
    match write(dir, message, tables) {
        Ok(()) => format!(
            "{message} Its last good state is in {} (the state tables in Parquet, with \
             diagnosis.txt); nothing was written to the cache.",
            dir.display()
        ),
        Err(io) => format!(
            "{message} (its last good state could not be written to {}: {io})",
            dir.display()
        ),
    }
}

fn write(dir: &Path, message: &str, tables: &[Table]) -> io::Result<()> {
    if dir.exists() {
        fs::remove_dir_all(dir)?;
    }
    fs::create_dir_all(dir)?;
    for table in tables {
        write_parquet(&dir.join(format!("{}.parquet", table.name)), table, &[])?;
    }
    fs::write(dir.join("diagnosis.txt"), format!("{message}\n"))
}
