//! Bad tables give named errors.

use fam_model::{Fam, FamGeometry};
use muscle_fit::{DataError, Measurements};

fn geometry() -> FamGeometry {
    *Fam::new(crate::params_of(crate::TABLE3))
        .unwrap()
        .geometry()
}

fn read(text: &str) -> Result<Measurements, DataError> {
    Measurements::from_csv(text, &geometry())
}

#[test]
fn a_good_table_in_other_units_reads_as_si() {
    let m = read(
        "# a comment\ntime_s, Pressure_kPa, length_mm, force_n, volume_cm3\n\
         0, 689, 165, 109.2, 5.39\n1, 400, 150, 50, 6.0\n",
    )
    .unwrap();
    assert_eq!(m.rows().len(), 2);
    let r = m.rows()[1];
    assert!((r.gauge_pressure_pa - 400e3).abs() < 1e-9);
    assert!((r.strain - 15.0 / 165.0).abs() < 1e-15);
    assert!((r.volume_m3.unwrap() - 6.0e-6).abs() < 1e-18);
    assert_eq!(m.ignored_columns(), ["time_s"]);
    assert_eq!(m.lines(), [3, 4]);
    assert!(!m.has_rate());
}

#[test]
fn missing_column_is_named() {
    let e = read("pressure_pa,contraction\n1e5,0\n2e5,0.1\n").unwrap_err();
    assert!(
        matches!(
            e,
            DataError::MissingColumn {
                quantity: "force",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("`force_n`"), "{e}");
}

#[test]
fn units_not_stated_are_refused() {
    let e = read("pressure,contraction,force_n\n1e5,0,1\n2e5,0.1,1\n").unwrap_err();
    assert!(
        matches!(&e, DataError::UnitsNotStated { column, .. } if column == "pressure"),
        "{e}"
    );
    assert!(e.to_string().contains("`pressure_kpa`"), "{e}");
    let e = read("pressure_pa,length,force_n\n1e5,0.16,1\n2e5,0.15,1\n").unwrap_err();
    assert!(matches!(e, DataError::UnitsNotStated { .. }), "{e}");
    let e = read("pressure_bar,contraction,force_n\n1,0,1\n2,0.1,1\n").unwrap_err();
    assert!(matches!(e, DataError::UnknownUnit { .. }), "{e}");
}

#[test]
fn nan_and_non_numbers_are_named_with_line_and_column() {
    let e = read("pressure_pa,contraction,force_n\n1e5,0,1\n2e5,0.1,NaN\n").unwrap_err();
    assert!(
        matches!(&e, DataError::NonFinite { line: 3, column, value } if column == "force_n" && value.is_nan()),
        "{e}"
    );
    let e = read("pressure_pa,contraction,force_n\n1e5,zero,1\n2e5,0.1,2\n").unwrap_err();
    assert!(
        matches!(&e, DataError::NotANumber { line: 2, text, .. } if text == "zero"),
        "{e}"
    );
    let e = read("pressure_pa,contraction,force_n\n1e5,,1\n2e5,0.1,2\n").unwrap_err();
    assert!(matches!(e, DataError::NotANumber { line: 2, .. }), "{e}");
}

#[test]
fn a_single_row_is_too_few() {
    let e = read("pressure_pa,contraction,force_n\n1e5,0,1\n").unwrap_err();
    assert_eq!(e, DataError::TooFewRows { rows: 1, needed: 2 });
    let e = read("pressure_pa,contraction,force_n\n").unwrap_err();
    assert_eq!(e, DataError::TooFewRows { rows: 0, needed: 2 });
}

#[test]
fn duplicates_ragged_rows_and_out_of_range_values_are_named() {
    let e = read("pressure_pa,pressure_kpa,contraction,force_n\n1,1,0,1\n2,2,0.1,1\n").unwrap_err();
    assert!(matches!(e, DataError::DuplicateQuantity { .. }), "{e}");
    let e = read("pressure_pa,contraction,force_n\n1e5,0,1\n2e5,0.1\n").unwrap_err();
    assert!(matches!(e, DataError::Csv { .. }), "{e}");
    let e = read("pressure_pa,contraction,force_n\n-1e5,0,1\n2e5,0.1,1\n").unwrap_err();
    assert!(matches!(e, DataError::OutOfRange { line: 2, .. }), "{e}");
    // 35 (mm, by mistake) is not a strain.
    let e = read("pressure_pa,contraction,force_n\n1e5,0,1\n2e5,35,1\n").unwrap_err();
    assert!(e.to_string().contains("contraction_mm"), "{e}");
}

#[test]
fn values_print_with_their_errors_to_the_errors_digits() {
    use muscle_fit::with_error;
    assert_eq!(with_error(0.970_368, 0.000_902), "0.97037 ± 0.00090");
    assert_eq!(with_error(1.570_82, 0.0166), "1.571 ± 0.017");
    assert_eq!(with_error(1_501_234.0, 3_120.0), "1.5012e6 ± 3.1e3");
    assert_eq!(with_error(0.97, 0.0), "0.97 ± 0");
}

#[test]
fn a_byte_order_mark_before_the_header_is_not_part_of_a_column_name() {
    let m = read("\u{feff}pressure_pa,contraction,force_n\n1e5,0,1\n2e5,0.1,1\n").unwrap();
    assert_eq!(m.rows().len(), 2);
}
