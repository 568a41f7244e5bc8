//! `famsim blocks [TYPE]`: the block library of `kind = "system"` files
//! ([`systems::BLOCK_TYPES`]) and its event components, one line per type with its signals
//! and units, or one type in full (equation, signals, power channels, parameters with ranges,
//! example parameters).

use std::path::Path;

use crate::error::CliError;

/// Prints the library, or the type `block_type`.
///
/// # Errors
/// [`CliError::Input`] (exit status 2) for a type the library does not have, listing those
/// it has.
pub(crate) fn main(block_type: Option<&str>) -> Result<(), CliError> {
    let Some(name) = block_type else {
        sayln!("block types ({}):", systems::BLOCK_TYPES.len());
        for t in systems::BLOCK_TYPES {
            sayln!(
                "  {:24} {}\n  {:24} {}",
                t.name,
                t.about,
                "",
                t.signal_summary()
            );
        }
        sayln!("\ncomponent types (event logic, [[component]]):");
        for c in systems::COMPONENT_TYPES {
            sayln!("  {:24} {}", c.name, c.about);
        }
        sayln!("\n`famsim blocks TYPE` describes one block type in full.");
        return Ok(());
    };
    match systems::registry::find(name) {
        Some(t) => {
            say!("{}", t.describe());
            Ok(())
        }
        None => {
            let known: Vec<&str> = systems::BLOCK_TYPES.iter().map(|t| t.name).collect();
            Err(CliError::input(
                Path::new(name),
                format!("not a block type; the library has: {}", known.join(", ")),
            ))
        }
    }
}
