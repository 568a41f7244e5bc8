//! Project automation for famsim. Work in progress under the foundation issue.

fn main() {}
