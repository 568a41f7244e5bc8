//! Mangled tables never panic: every mutation of the example table either reads or is a
//! named [`DataError`], and every table that reads either fits or is a named [`FitError`],
//! with finite numbers in every fit.

use fam_model::Fam;
use muscle_fit::{FitOptions, FitParam, Measurements, fit};
use proptest::prelude::*;

const EXAMPLE: &str = include_str!("../../../../data/measurements/table3_fam_synthetic.csv");

/// Cells a mutation writes: numbers of every kind, special values, text, nothing.
fn cell() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|x| x.to_string()),
        (0.0..1e6f64).prop_map(|x| x.to_string()),
        Just("NaN".to_owned()),
        Just("inf".to_owned()),
        Just("-0".to_owned()),
        Just(String::new()),
        "[a-z_ ]{0,8}",
        Just("\"1,5\"".to_owned()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn mutated_tables_read_or_fail_by_name_and_fits_stay_finite(
        edits in proptest::collection::vec((0usize..80, 0usize..4, cell()), 0..6),
        keep in 2usize..80,
    ) {
        let start = crate::params_of(crate::TABLE3);
        let geometry = *Fam::new(start.clone()).unwrap().geometry();
        let mut lines: Vec<Vec<String>> = EXAMPLE
            .lines()
            .filter(|l| !l.starts_with('#'))
            .take(keep)
            .map(|l| l.split(',').map(str::to_owned).collect())
            .collect();
        for (row, column, text) in edits {
            let n = lines.len();
            if let Some(cells) = lines.get_mut(row % n) {
                let c = column % (cells.len() + 1);
                if c == cells.len() {
                    cells.push(text);
                } else {
                    cells[c] = text;
                }
            }
        }
        let text: String = lines.iter().map(|l| l.join(",") + "\n").collect();
        let Ok(data) = Measurements::from_csv(&text, &geometry) else {
            return Ok(());
        };
        let options = FitOptions {
            parameters: FitParam::parse_list("gamma_f,k_eps").unwrap(),
            contact_surface: None,
        };
        if let Ok(result) = fit(&start, &data, &options) {
            for e in &result.estimates {
                prop_assert!(e.value.is_finite() && e.standard_error.is_finite(), "{e:?}");
                prop_assert!(e.value >= e.lower_bound && e.value <= e.upper_bound, "{e:?}");
            }
            prop_assert!(result.residual_n.iter().all(|r| r.is_finite()));
        }
    }
}
