//! The committed example table is what its documented generator makes.

#[path = "../../examples/table3_synthetic.rs"]
mod generator;

#[test]
fn committed_example_table_is_what_its_generator_makes() {
    let committed = include_str!("../../../../data/measurements/table3_fam_synthetic.csv");
    let made = generator::table().unwrap();
    assert!(
        committed == made,
        "data/measurements/table3_fam_synthetic.csv is stale: regenerate it with \
         `cargo run -p muscle-fit --example table3_synthetic`"
    );
    assert!(committed.starts_with("# SYNTHETIC"));
}
