//! The `.fmu` archive: a zip of `modelDescription.xml`, `binaries/linux64/<identifier>.so` and
//! `resources/`, built in memory and written beside the target, then renamed into place (a
//! failed command leaves nothing). An existing file is replaced only if it is an FMU famsim
//! wrote (it holds `resources/famsim_fmu.json`), as output folders are (module `output`).

use std::io::{Cursor, Write as _};
use std::path::Path;

use zip::ZipWriter;
use zip::write::SimpleFileOptions;

use super::SPEC_FILE;
use crate::error::CliError;

/// The zip's bytes.
fn zip_bytes(
    identifier: &str,
    xml: &str,
    binary: &[u8],
    resources: &[(String, String)],
) -> zip::result::ZipResult<Vec<u8>> {
    let mut zip = ZipWriter::new(Cursor::new(Vec::new()));
    let options = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("modelDescription.xml", options)?;
    zip.write_all(xml.as_bytes())?;
    zip.start_file(format!("binaries/linux64/{identifier}.so"), options)?;
    zip.write_all(binary)?;
    for (name, text) in resources {
        zip.start_file(format!("resources/{name}"), options)?;
        zip.write_all(text.as_bytes())?;
    }
    Ok(zip.finish()?.into_inner())
}

/// Whether `path` is an FMU famsim wrote.
fn written_by_famsim(path: &Path) -> bool {
    let Ok(file) = std::fs::File::open(path) else {
        return false;
    };
    zip::ZipArchive::new(file)
        .is_ok_and(|mut zip| zip.by_name(&format!("resources/{SPEC_FILE}")).is_ok())
}

/// Writes the FMU to `out`.
///
/// # Errors
/// [`CliError::Input`] if `out` exists and is not an FMU famsim wrote; [`CliError::Io`] when
/// writing.
pub(super) fn write(
    out: &Path,
    identifier: &str,
    xml: &str,
    binary: &[u8],
    resources: &[(String, String)],
) -> Result<(), CliError> {
    if out.symlink_metadata().is_ok() && !(out.is_file() && written_by_famsim(out)) {
        return Err(CliError::input(
            out,
            "exists and is not an FMU famsim wrote; famsim does not overwrite it",
        ));
    }
    let bytes = zip_bytes(identifier, xml, binary, resources)
        .map_err(|e| CliError::io(out)(std::io::Error::other(e)))?;
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let partial = out.with_file_name(format!(".{name}.famsim-partial-{}", std::process::id()));
    let written = std::fs::write(&partial, bytes).and_then(|()| std::fs::rename(&partial, out));
    if written.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    written.map_err(CliError::io(out))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read as _;

    #[test]
    fn only_an_fmu_famsim_wrote_is_replaced() {
        let dir = std::env::temp_dir().join(format!("famsim-fmu-archive-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let resources = vec![(SPEC_FILE.to_owned(), "{}".to_owned())];
        let foreign = dir.join("foreign.fmu");
        std::fs::write(&foreign, "not famsim's").unwrap();
        let refused = write(&foreign, "m", "<x/>", b"ELF", &resources).unwrap_err();
        assert!(
            refused.to_string().contains("not an FMU famsim wrote"),
            "{refused}"
        );
        assert_eq!(std::fs::read_to_string(&foreign).unwrap(), "not famsim's");
        let ours = dir.join("ours.fmu");
        write(&ours, "m", "<x/>", b"ELF", &resources).unwrap();
        write(&ours, "m", "<y/>", b"ELF", &resources).unwrap();
        assert!(written_by_famsim(&ours));
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains("partial"))
            .collect();
        assert!(leftovers.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn archive_holds_description_binary_and_resources() {
        let resources = vec![("famsim_fmu.json".to_owned(), "{}".to_owned())];
        let bytes = zip_bytes("m", "<x/>", b"ELF", &resources).unwrap();
        let mut zip = zip::ZipArchive::new(Cursor::new(bytes)).unwrap();
        let mut names: Vec<String> = (0..zip.len())
            .map(|k| zip.by_index(k).unwrap().name().unwrap().into_owned())
            .collect();
        names.sort();
        assert_eq!(
            names,
            [
                "binaries/linux64/m.so",
                "modelDescription.xml",
                "resources/famsim_fmu.json"
            ]
        );
        let mut text = String::new();
        zip.by_name("modelDescription.xml")
            .unwrap()
            .read_to_string(&mut text)
            .unwrap();
        assert_eq!(text, "<x/>");
    }
}
