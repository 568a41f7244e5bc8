//! Output folders: built in memory, written into a fresh staging folder beside the target and
//! moved into place only when the whole command has succeeded. famsim never removes or
//! overwrites anything it did not write.
//!
//! Every famsim output folder holds [`MARKER`] (`.famsim-output`), a small JSON file listing
//! the files famsim wrote there. `--out DIR` may be:
//!
//! - a path that does not exist (its missing parent folders are created);
//! - an empty folder;
//! - an earlier famsim output folder: it has a marker and every entry in it is a regular file
//!   the marker lists (a file the user added, a sub-folder or a link makes it refused).
//!
//! Everything else is refused before anything is written (exit 2, the message names DIR as
//! the user wrote it): `.`, `..`, `/` or any folder holding the current folder, a file, a
//! symbolic link, a folder famsim did not write, a read-only folder, a parent folder that
//! cannot be written.
//!
//! Commit: the files go into a new staging folder `.<name>.famsim-staging-<pid>-<n>` beside
//! DIR (created with `mkdir`, so never an existing one). An earlier output is then renamed
//! aside, the staging folder renamed to DIR (`rename` never replaces a non-empty folder), and
//! the earlier output's listed files removed one by one, then its then-empty folder (never a
//! recursive delete). On any failure the staging folder's own files are removed the same way.
//!
//! CSV: header cells `name[unit]` (or a plain name for a sweep's parameter paths), numbers
//! in Rust's `{:e}` format (the shortest that parses back exactly), `\n` line ends; the same
//! convention as `data/figures/`.

use std::io::ErrorKind;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::CliError;
use crate::read;

/// The marker file of every famsim output folder.
pub(crate) const MARKER: &str = ".famsim-output";
/// Largest marker file read \[bytes\] (a list of a few file names).
const MAX_MARKER_BYTES: u64 = 64 * 1024;

/// One column of a numeric table: name and ASCII unit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Column {
    /// Snake-case name (or a parameter path in a sweep table).
    pub name: String,
    /// ASCII unit, `-` if dimensionless; empty for a parameter path (no brackets written).
    pub unit: String,
}

impl Column {
    /// A column `name[unit]`.
    pub fn new(name: impl Into<String>, unit: impl Into<String>) -> Column {
        Column {
            name: name.into(),
            unit: unit.into(),
        }
    }

    /// The CSV header cell.
    pub fn header(&self) -> String {
        if self.unit.is_empty() {
            self.name.clone()
        } else {
            format!("{}[{}]", self.name, self.unit)
        }
    }
}

/// A numeric table as CSV text. A NaN is written as an empty cell: it is a value the run does
/// not define (an undefined metric of a sweep point, issue 18); every other non-finite number
/// is refused before a table is built ([`non_finite`]).
pub(crate) fn csv(columns: &[Column], rows: &[Vec<f64>]) -> String {
    let mut text = columns
        .iter()
        .map(Column::header)
        .collect::<Vec<_>>()
        .join(",");
    text.push('\n');
    for row in rows {
        let cells: Vec<String> = row
            .iter()
            .map(|x| {
                if x.is_nan() {
                    String::new()
                } else {
                    format!("{x:e}")
                }
            })
            .collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    text
}

/// Where `rows` first hold a NaN or an infinity (`None` if nowhere): a number that means
/// nothing is never written.
pub(crate) fn non_finite(columns: &[Column], rows: &[Vec<f64>]) -> Option<String> {
    rows.iter().enumerate().find_map(|(i, row)| {
        let j = row.iter().position(|x| !x.is_finite())?;
        let column = columns
            .get(j)
            .map_or_else(|| format!("{j}"), Column::header);
        Some(format!(
            "the result holds {} in column `{column}`, row {i}",
            row[j]
        ))
    })
}

/// The contents of [`MARKER`].
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Marker {
    /// Always `"famsim output folder"`: says what the file is to a person who finds it.
    what: String,
    /// The famsim version that wrote the folder.
    version: String,
    /// The files famsim wrote there (the marker itself not included).
    files: Vec<String>,
}

/// What is at the output path before the commit.
#[derive(Debug)]
enum Target {
    /// Nothing, or an empty folder (which `rename` replaces).
    Free,
    /// An earlier famsim output folder with these files (the marker included).
    Earlier(Vec<String>),
}

/// Files to write into one output folder, held in memory until [`Outputs::commit`].
#[derive(Debug, Default)]
pub(crate) struct Outputs {
    files: Vec<(String, String)>,
}

impl Outputs {
    /// Adds file `name` (a plain file name, no folders) with `contents`.
    pub(crate) fn add(&mut self, name: &str, contents: String) {
        self.files.push((name.to_owned(), contents));
    }

    /// The files, by name, without writing them (for `famsim::api`).
    pub(crate) fn into_files(self) -> Vec<(String, String)> {
        self.files
    }

    /// Writes every file (and the marker) into the folder `out`, as the module docs say.
    ///
    /// # Errors
    /// [`CliError::Input`] naming `out` for every refused target (module docs), before
    /// anything is written; [`CliError::Io`] naming `out` if writing or moving fails (nothing
    /// of the new output is then left behind, and an earlier output is left in place).
    pub(crate) fn commit(mut self, out: &Path) -> Result<(), CliError> {
        let target = check_target(out)?;
        let marker = Marker {
            what: "famsim output folder".to_owned(),
            version: env!("CARGO_PKG_VERSION").to_owned(),
            files: self.files.iter().map(|(name, _)| name.clone()).collect(),
        };
        self.files.push((MARKER.to_owned(), json(&marker)));
        make_parent(out)?;
        let staging = make_sibling(out, "staging")?;
        let written = self.write_into(&staging, out);
        let moved = written.and_then(|()| move_into_place(&staging, out, &target));
        if moved.is_err() {
            remove_listed(&staging, self.files.iter().map(|(name, _)| name.as_str()));
        }
        moved
    }

    fn write_into(&self, staging: &Path, out: &Path) -> Result<(), CliError> {
        for (name, contents) in &self.files {
            std::fs::write(staging.join(name), contents).map_err(CliError::io(out))?;
        }
        Ok(())
    }
}

/// Creates the folder `out` goes in if it does not exist (as `mkdir -p`).
///
/// # Errors
/// As [`Outputs::commit`]: a parent that cannot be made here is refused input, any other
/// failure an I/O error, both naming `out`.
pub(crate) fn make_parent(out: &Path) -> Result<(), CliError> {
    let parent = parent_of(out);
    if !parent.exists() {
        std::fs::create_dir_all(&parent).map_err(|e| refused_or_io(out, e))?;
    }
    Ok(())
}

/// Writes a report line (or part of one) to standard output; the `say!`/`sayln!` macros call
/// it. A closed pipe (`famsim blocks | head`, a reader that went away) is not an error of the
/// command, whose outputs are already written when it reports: the rest of the report is
/// dropped, as a shell tool's is, instead of `println!`'s panic. Any other write failure is
/// noted on standard error.
pub(crate) fn say(text: std::fmt::Arguments) {
    use std::io::Write;
    match std::io::stdout().lock().write_fmt(text) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            eprintln!("warning: cannot write to standard output: {e}");
        }
        _ => {}
    }
}

/// Checks that `out` may be written (module docs), before a command does its work, so that
/// a refused `--out` costs no run; [`Outputs::commit`] checks again.
///
/// # Errors
/// As [`Outputs::commit`] for a refused target.
pub(crate) fn check_out(out: &Path) -> Result<(), CliError> {
    check_target(out).map(|_| ())
}

/// Checks that `out` may be written (module docs) and says what is there now.
fn check_target(out: &Path) -> Result<Target, CliError> {
    let refuse = |why: &str| CliError::input(out, format!("refusing --out: {why}"));
    if names_no_folder_of_its_own(out) {
        return Err(refuse(
            "`.`, `..` and `/` are not output folders; name a new folder, e.g. `--out \
             famsim-out/run1`",
        ));
    }
    let meta = match std::fs::symlink_metadata(out) {
        Ok(meta) => meta,
        Err(e) if e.kind() == ErrorKind::NotFound => return Ok(Target::Free),
        Err(e) => return Err(refused_or_io(out, e)),
    };
    if meta.file_type().is_symlink() {
        return Err(refuse("it is a symbolic link; name a folder"));
    }
    if !meta.is_dir() {
        return Err(refuse("it is a file, not a folder"));
    }
    let here = std::env::current_dir().and_then(std::fs::canonicalize);
    if let (Ok(here), Ok(there)) = (here, std::fs::canonicalize(out))
        && here.starts_with(&there)
    {
        return Err(refuse(
            "it is the current folder or holds it; name a new folder",
        ));
    }
    if meta.permissions().readonly() {
        return Err(refuse("the folder is read-only"));
    }
    let entries = list(out)?;
    if entries.is_empty() {
        return Ok(Target::Free);
    }
    let marker_path = out.join(MARKER);
    if !entries.iter().any(|name| name == MARKER) {
        return Err(refuse(&format!(
            "the folder is not empty and famsim did not write it (no {MARKER} in it); choose \
             another --out"
        )));
    }
    let text = read::bounded_text(&marker_path, MAX_MARKER_BYTES)?;
    let marker: Marker = serde_json::from_str(&text).map_err(|e| {
        CliError::input(
            &marker_path,
            format!("not a famsim marker ({e}); refusing to replace the folder"),
        )
    })?;
    for name in &entries {
        let listed = name == MARKER || marker.files.contains(name);
        let regular = std::fs::symlink_metadata(out.join(name)).is_ok_and(|m| m.is_file());
        if !(listed && regular) {
            return Err(refuse(&format!(
                "`{name}` in it was not written by famsim (its {MARKER} does not list it); \
                 move it away or choose another --out"
            )));
        }
    }
    Ok(Target::Earlier(entries))
}

/// Whether the last component of `out` is `.`, `..` or nothing (the root, an empty path).
fn names_no_folder_of_its_own(out: &Path) -> bool {
    let text = out.as_os_str().as_encoded_bytes();
    let trimmed = text.strip_suffix(b"/").unwrap_or(text);
    let trimmed = trimmed
        .iter()
        .rposition(|&b| b != b'/')
        .map_or(&b""[..], |end| &trimmed[..=end]);
    let last = trimmed
        .iter()
        .rposition(|&b| b == b'/')
        .map_or(trimmed, |i| &trimmed[i + 1..]);
    matches!(last, b"" | b"." | b"..")
}

/// The names in folder `dir`.
fn list(dir: &Path) -> Result<Vec<String>, CliError> {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| refused_or_io(dir, e))? {
        let entry = entry.map_err(CliError::io(dir))?;
        names.push(entry.file_name().to_string_lossy().into_owned());
    }
    Ok(names)
}

/// The folder `out` is in (`.` for a bare name).
fn parent_of(out: &Path) -> PathBuf {
    match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A new, empty sibling folder of `out`: `.<name>.famsim-<what>-<pid>-<n>`.
fn make_sibling(out: &Path, what: &str) -> Result<PathBuf, CliError> {
    let name = out
        .file_name()
        .map_or_else(|| "out".to_owned(), |n| n.to_string_lossy().into_owned());
    let parent = parent_of(out);
    for n in 0..1000 {
        let path = parent.join(format!(".{name}.famsim-{what}-{}-{n}", std::process::id()));
        match std::fs::create_dir(&path) {
            Ok(()) => return Ok(path),
            Err(e) if e.kind() == ErrorKind::AlreadyExists => {}
            Err(e) => return Err(refused_or_io(out, e)),
        }
    }
    Err(CliError::Io {
        path: out.to_path_buf(),
        source: std::io::Error::other("no free name for a staging folder beside it"),
    })
}

/// Renames `staging` to `out`, moving an earlier output aside first and removing its files
/// afterwards.
fn move_into_place(staging: &Path, out: &Path, target: &Target) -> Result<(), CliError> {
    let Target::Earlier(files) = target else {
        return std::fs::rename(staging, out).map_err(|e| refused_or_io(out, e));
    };
    let aside = make_sibling(out, "old")?;
    // `aside` is an empty folder, which `rename` replaces with the earlier output.
    std::fs::rename(out, &aside).map_err(|e| {
        let _ = std::fs::remove_dir(&aside);
        refused_or_io(out, e)
    })?;
    if let Err(e) = std::fs::rename(staging, out) {
        // Put the earlier output back; `out` is free again unless someone made it meanwhile.
        let _ = std::fs::rename(&aside, out);
        return Err(refused_or_io(out, e));
    }
    if !remove_listed(&aside, files.iter().map(String::as_str)) {
        eprintln!(
            "warning: the earlier output of {} could not be removed completely; it is in {}",
            out.display(),
            aside.display()
        );
    }
    Ok(())
}

/// Removes the named files of `dir`, then `dir` if it is then empty; whether all went.
fn remove_listed<'a>(dir: &Path, names: impl Iterator<Item = &'a str>) -> bool {
    let mut all = true;
    for name in names {
        match std::fs::remove_file(dir.join(name)) {
            Ok(()) => {}
            Err(e) if e.kind() == ErrorKind::NotFound => {}
            Err(_) => all = false,
        }
    }
    std::fs::remove_dir(dir).is_ok() && all
}

/// A permission problem, a parent that is a file or a name the system refuses (the user fixes
/// each by choosing another `--out`) is refused input, exit 2; anything else is an I/O
/// failure, exit 1. Both name the user's path.
fn refused_or_io(out: &Path, e: std::io::Error) -> CliError {
    match e.kind() {
        ErrorKind::PermissionDenied
        | ErrorKind::ReadOnlyFilesystem
        | ErrorKind::NotADirectory
        | ErrorKind::InvalidFilename => CliError::input(
            out,
            format!("refusing --out: it cannot be written here ({e}); choose another --out"),
        ),
        _ => CliError::Io {
            path: out.to_path_buf(),
            source: e,
        },
    }
}

/// `famsim-out/<file stem>`: the default output directory for an input file.
pub(crate) fn default_out(input: &Path) -> PathBuf {
    let stem = input
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".to_owned());
    Path::new("famsim-out").join(stem)
}

/// Pretty JSON with a trailing newline.
pub(crate) fn json(value: &impl serde::Serialize) -> String {
    let mut text = serde_json::to_string_pretty(value).unwrap_or_else(|e| format!("\"{e}\""));
    text.push('\n');
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dot_dotdot_and_root_name_no_folder_of_their_own() {
        for p in [".", "..", "./", "../", "/", "a/..", "a/.", "a/./", "", "//"] {
            assert!(names_no_folder_of_its_own(Path::new(p)), "{p}");
        }
        for p in ["a", "a/b", "./a", "../a/", ".a", "a..", "..a"] {
            assert!(!names_no_folder_of_its_own(Path::new(p)), "{p}");
        }
    }
}
