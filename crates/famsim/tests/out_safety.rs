//! `--out` never removes or overwrites what famsim did not write (issue 19, item 1): a folder
//! of user files (even one holding a `summary.json` or `sweep.json`), `.`, `..`, a file, a
//! link and a read-only folder are refused with exit 2, a message naming the path as given
//! (never the hidden staging folder) and everything left exactly as it was; an earlier famsim
//! output is replaced.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::Path;

use common::{famsim, famsim_in, path, scenarios, scratch, snapshot, stderr};

/// The muscle command: the cheapest one that writes an output folder.
fn muscle_args(out: &str) -> Vec<String> {
    let params = common::root().join("data/params/table3_fam.json");
    vec![
        "muscle".into(),
        path(&params).into(),
        "--out".into(),
        out.into(),
    ]
}

/// Runs `args` in `cwd`; expects exit 2, a one-line message containing every `needle` and
/// no `famsim-` staging name, and `watched` unchanged.
fn refused(cwd: &Path, args: &[String], watched: &Path, needles: &[&str]) {
    let before = snapshot(watched);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let r = famsim_in(cwd, &args);
    let message = stderr(&r);
    assert_eq!(r.status.code(), Some(2), "{args:?}: {message}");
    assert_eq!(message.trim().lines().count(), 1, "{message}");
    for needle in needles {
        assert!(message.contains(needle), "`{needle}` not in: {message}");
    }
    assert!(!message.contains("famsim-staging"), "{message}");
    assert_eq!(
        snapshot(watched),
        before,
        "{args:?} changed {}",
        watched.display()
    );
}

#[test]
fn user_folders_dot_dotdot_files_and_links_are_refused_and_left_alone() {
    let dir = scratch("out-refused");
    let user = dir.join("user");
    std::fs::create_dir_all(user.join("sub")).unwrap();
    // What the old replace-by-rename took for famsim's markers, plus the user's own files.
    std::fs::write(user.join("summary.json"), "{\"mine\": true}").unwrap();
    std::fs::write(user.join("sweep.json"), "{}").unwrap();
    std::fs::write(user.join("muscle.json"), "{}").unwrap();
    std::fs::write(user.join("notes.txt"), "keep").unwrap();
    let sub = user.join("sub");
    for dot in [".", "./", ".."] {
        let cwd = if dot == ".." { &sub } else { &user };
        refused(cwd, &muscle_args(dot), &dir, &["refusing --out", "`.`"]);
    }
    // The current folder by another name, and a folder above it.
    refused(&sub, &muscle_args("../sub"), &dir, &["current folder"]);
    refused(&sub, &muscle_args(path(&dir)), &dir, &["current folder"]);
    let spec = scenarios().join("sweep_supply_displacement.toml");
    let sweep: Vec<String> = ["sweep", path(&spec), "--out", "./"]
        .map(String::from)
        .to_vec();
    refused(&user, &sweep, &dir, &["refusing --out"]);
    // A folder of user files, by its full path.
    refused(
        &dir,
        &muscle_args(path(&user)),
        &dir,
        &[path(&user), "famsim did not write it"],
    );
    refused(
        &dir,
        &muscle_args("user/notes.txt"),
        &dir,
        &["user/notes.txt", "is a file"],
    );
    // Below a file: the system refuses; the message names the path as given.
    refused(
        &dir,
        &muscle_args("user/notes.txt/sub"),
        &dir,
        &["user/notes.txt/sub", "cannot be written"],
    );
    std::os::unix::fs::symlink(&user, dir.join("link")).unwrap();
    refused(&dir, &muscle_args("link"), &dir, &["link", "symbolic link"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_earlier_famsim_output_is_replaced_but_not_one_holding_a_users_file() {
    let dir = scratch("out-replace");
    let out = dir.join("out");
    for _ in 0..2 {
        let r = famsim(
            &muscle_args(path(&out))
                .iter()
                .map(String::as_str)
                .collect::<Vec<_>>(),
        );
        assert!(r.status.success(), "{}", stderr(&r));
        assert!(out.join(".famsim-output").is_file());
        assert!(out.join("muscle.json").is_file());
    }
    // Nothing is left beside the output: no staging or old folder.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["out"]);
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    refused(
        &dir,
        &muscle_args("out"),
        &dir,
        &["`notes.txt`", "not written by famsim"],
    );
    std::fs::remove_file(out.join("notes.txt")).unwrap();
    std::fs::create_dir(out.join("extra")).unwrap();
    refused(&dir, &muscle_args("out"), &dir, &["`extra`"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn read_only_folders_are_refused_naming_the_users_path() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("out-readonly");
    let ro = dir.join("ro");
    std::fs::create_dir(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    // An existing read-only folder: refused by its permission bits, for every user.
    refused(&dir, &muscle_args("ro"), &dir, &["ro", "read-only"]);
    // A new folder inside a read-only one: the system refuses, except to root.
    let probe = ro.join("probe");
    if std::fs::write(&probe, "").is_ok() {
        std::fs::remove_file(&probe).unwrap();
        println!(
            "skipped the read-only parent case: this test runs as root (or with a capability) \
             for which read-only permissions do not stop writes"
        );
    } else {
        refused(
            &dir,
            &muscle_args("ro/new"),
            &dir,
            &["ro/new", "cannot be written"],
        );
    }
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}
