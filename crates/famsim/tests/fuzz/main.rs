//! A fixed-seed run of the structured mutation fuzzer (module `harness`) over every example
//! input of `data/`: no panic, no hang, documented exit codes only, nothing touched outside
//! `--out`, nothing written on error, no NaN or infinity in any output; in a run of 1000
//! cases or more, every command (`run`, `system`, `sweep`, `merge`, `optimize`, `muscle`,
//! `fit`) runs and succeeds at least once.
//!
//! `FAMSIM_FUZZ_CASES` (default 2000) and `FAMSIM_FUZZ_SEED` (default 19) choose the run;
//! `cargo xtask fuzz --cases N` runs this test with them.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../common/mod.rs"]
mod common;
mod harness;

fn env_number(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
fn mutated_inputs_never_panic_hang_touch_other_files_or_write_nonsense() {
    let cases = env_number("FAMSIM_FUZZ_CASES", 2000) as usize;
    let seed = env_number("FAMSIM_FUZZ_SEED", 19);
    let dir = common::scratch("fuzz");
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get().min(4));
    let tally = harness::fuzz(seed, cases, &dir, threads);
    println!(
        "famsim fuzz: seed {seed}, {} cases, exit codes {:?}, panics {}, hangs {}, nonsense \
         outputs {}, failures {}, slowest case {:.2} s",
        tally.cases,
        tally.by_code,
        tally.panics,
        tally.hangs,
        tally.nonsense,
        tally.failures.len(),
        tally.slowest.as_secs_f64()
    );
    println!("mutations: {:?}", tally.by_mutation);
    for (command, c) in &tally.by_command {
        println!(
            "{command}: {} cases, {} exit 0, {:.1} s in all",
            c.cases,
            c.successes,
            c.time.as_secs_f64()
        );
    }
    for f in tally.failures.iter().take(10) {
        println!(
            "case {}: {}\n  args: {:?}\n  input: {}",
            f.case, f.what, f.args, f.input
        );
    }
    assert_eq!(tally.cases, cases);
    // Every case that ran had an exit code; the run exercised both successes and refusals.
    assert!(
        tally.by_code.get(&2).copied().unwrap_or(0) > 0,
        "{:?}",
        tally.by_code
    );
    // In a run long enough, every command ran and some of its cases succeeded: the caps
    // leave the inputs runnable.
    if cases >= 1000 {
        let commands = [
            "fit", "merge", "muscle", "optimize", "run", "sweep", "system",
        ];
        assert_eq!(
            tally
                .by_command
                .keys()
                .map(String::as_str)
                .collect::<Vec<_>>(),
            commands,
            "{:?}",
            tally.by_command
        );
        assert!(
            tally.by_command.values().all(|c| c.successes > 0),
            "{:?}",
            tally.by_command
        );
    }
    assert!(
        tally.failures.is_empty(),
        "{} failing cases (first above)",
        tally.failures.len()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
