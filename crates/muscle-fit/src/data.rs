//! Quasi-static measurements of one muscle, read from CSV text whose header states every unit.
//!
//! Accepted columns (header cells are matched without regard to case and surrounding spaces;
//! every value is converted to SI with `sim_core::units`):
//!
//! | quantity | columns | required |
//! |---|---|---|
//! | gauge pressure | `pressure_pa`, `pressure_kpa`, `pressure_mpa`, `pressure_psi` | yes |
//! | contraction | `contraction` or `strain` (the strain `x/l0` [-]), `contraction_m`, `contraction_mm` (the shortening `x`), `length_m`, `length_mm` (the current length `L`, so `x = l0 − L`) | yes, one |
//! | force | `force_n` (contraction force, positive when the muscle pulls) | yes |
//! | contraction rate | `contraction_rate_m_per_s`, `contraction_rate_mm_per_s` (`ẋ`, positive while the muscle shortens) | for friction |
//! | volume | `volume_m3`, `volume_cm3`, `volume_ml` (enclosed fluid volume) | no |
//!
//! A bare quantity name (`pressure`, `force`, `length`, `volume`, `contraction_rate`) is
//! refused as [`DataError::UnitsNotStated`], a known quantity with another unit
//! (`pressure_bar`) as [`DataError::UnknownUnit`]; any other column (a time stamp, a
//! temperature) is ignored and listed in [`Measurements::ignored_columns`]. Lines starting
//! with `#` are comments. Every value must be a finite number; pressures are gauge and not
//! negative, and the strain must lie in the geometry's domain `(1 − 1/cos α0, 1)`.

use csv::{ReaderBuilder, StringRecord, Trim};
use fam_model::FamGeometry;
use sim_core::limits;
use sim_core::units::{CM3, KPA, MM, MPA, PSI};

use crate::error::DataError;

/// Data rows a fit needs at the very least (one row fixes nothing about a curve).
pub const MIN_ROWS: usize = 2;

/// One measured point, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Gauge pressure \[Pa\].
    pub gauge_pressure_pa: f64,
    /// Contraction strain `ε = x / l0` [-].
    pub strain: f64,
    /// Measured contraction force \[N\].
    pub force_n: f64,
    /// Contraction rate `ẋ` \[m/s\], when the table has one.
    pub contraction_rate_m_per_s: Option<f64>,
    /// Enclosed volume \[m³\], when the table has one.
    pub volume_m3: Option<f64>,
}

/// A validated table of measurements of one muscle.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurements {
    rows: Vec<Measurement>,
    lines: Vec<u64>,
    columns: Vec<String>,
    ignored: Vec<String>,
}

/// How a column's values become the SI quantity.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Role {
    Pressure(f64),
    Strain,
    Contraction(f64),
    Length(f64),
    Force,
    Rate(f64),
    Volume(f64),
}

/// One measured quantity: its name in messages, the columns that give it, and the bare
/// names (and prefixes) that mean "this quantity, unit not stated or unknown".
struct Quantity {
    name: &'static str,
    columns: &'static [(&'static str, Role)],
    prefixes: &'static [&'static str],
    required: bool,
}

const QUANTITIES: [Quantity; 5] = [
    Quantity {
        name: "contraction rate",
        columns: &[
            ("contraction_rate_m_per_s", Role::Rate(1.0)),
            ("contraction_rate_mm_per_s", Role::Rate(MM)),
        ],
        prefixes: &["contraction_rate"],
        required: false,
    },
    Quantity {
        name: "gauge pressure",
        columns: &[
            ("pressure_pa", Role::Pressure(1.0)),
            ("pressure_kpa", Role::Pressure(KPA)),
            ("pressure_mpa", Role::Pressure(MPA)),
            ("pressure_psi", Role::Pressure(PSI)),
        ],
        prefixes: &["pressure", "gauge_pressure"],
        required: true,
    },
    Quantity {
        name: "contraction or length",
        columns: &[
            ("contraction", Role::Strain),
            ("strain", Role::Strain),
            ("contraction_m", Role::Contraction(1.0)),
            ("contraction_mm", Role::Contraction(MM)),
            ("length_m", Role::Length(1.0)),
            ("length_mm", Role::Length(MM)),
        ],
        prefixes: &["contraction", "length", "strain"],
        required: true,
    },
    Quantity {
        name: "force",
        columns: &[("force_n", Role::Force)],
        prefixes: &["force"],
        required: true,
    },
    Quantity {
        name: "volume",
        columns: &[
            ("volume_m3", Role::Volume(1.0)),
            ("volume_cm3", Role::Volume(CM3)),
            ("volume_ml", Role::Volume(CM3)),
        ],
        prefixes: &["volume"],
        required: false,
    },
];

impl Quantity {
    fn accepted(&self) -> String {
        let names: Vec<String> = self.columns.iter().map(|(c, _)| format!("`{c}`")).collect();
        names.join(", ")
    }

    /// `Some(Ok(role))` for an accepted column, `Some(Err)` for this quantity with a missing
    /// or unknown unit, `None` for another quantity's column.
    fn classify(&self, header: &str) -> Option<Result<Role, DataError>> {
        let key = header.trim().to_ascii_lowercase();
        if let Some((_, role)) = self.columns.iter().find(|(c, _)| *c == key) {
            return Some(Ok(*role));
        }
        for prefix in self.prefixes {
            if key == *prefix {
                return Some(Err(DataError::UnitsNotStated {
                    column: header.to_owned(),
                    accepted: self.accepted(),
                }));
            }
            if key.starts_with(&format!("{prefix}_")) {
                return Some(Err(DataError::UnknownUnit {
                    column: header.to_owned(),
                    accepted: self.accepted(),
                }));
            }
        }
        None
    }
}

impl Measurements {
    /// Reads and checks CSV text against the muscle's geometry (which turns contractions and
    /// lengths into strains and bounds them).
    ///
    /// # Errors
    /// The [`DataError`] of the first problem: a malformed CSV, a column without or with an
    /// unknown unit, a missing or repeated quantity, a cell that is not a finite number, a
    /// value out of range, fewer than [`MIN_ROWS`] rows.
    pub fn from_csv(text: &str, geometry: &FamGeometry) -> Result<Measurements, DataError> {
        let csv_error = |e: csv::Error| DataError::Csv {
            message: e.to_string(),
        };
        let mut reader = ReaderBuilder::new()
            .trim(Trim::All)
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let header = reader.headers().map_err(csv_error)?.clone();
        let layout = Layout::of(&header)?;
        let mut rows = Vec::new();
        let mut lines = Vec::new();
        for record in reader.records() {
            let record = record.map_err(csv_error)?;
            let line = record.position().map_or(0, csv::Position::line);
            rows.push(layout.row(&record, &header, line, geometry)?);
            lines.push(line);
        }
        if rows.len() < MIN_ROWS {
            return Err(DataError::TooFewRows {
                rows: rows.len(),
                needed: MIN_ROWS,
            });
        }
        Ok(Measurements {
            rows,
            lines,
            columns: layout.used.iter().map(|&i| header[i].to_owned()).collect(),
            ignored: layout.ignored,
        })
    }

    /// Measurements given in SI (for synthetic data); checked like [`Measurements::from_csv`].
    ///
    /// # Errors
    /// As [`Measurements::from_csv`], with line numbers counting the header as line 1.
    pub fn from_rows(
        rows: Vec<Measurement>,
        geometry: &FamGeometry,
    ) -> Result<Measurements, DataError> {
        let text = Measurements::unchecked(rows).to_csv();
        Measurements::from_csv(&text, geometry)
    }

    fn unchecked(rows: Vec<Measurement>) -> Measurements {
        Measurements {
            lines: (2..).take(rows.len()).collect(),
            rows,
            columns: Vec::new(),
            ignored: Vec::new(),
        }
    }

    /// The table as CSV in SI units (`pressure_pa`, `contraction`, `force_n`, then the rate
    /// and volume columns if the rows have them), numbers in Rust's shortest round-trip form.
    pub fn to_csv(&self) -> String {
        let rate = self.has_rate();
        let volume = self.rows.iter().all(|r| r.volume_m3.is_some()) && !self.rows.is_empty();
        let mut s = String::from("pressure_pa,contraction,force_n");
        if rate {
            s.push_str(",contraction_rate_m_per_s");
        }
        if volume {
            s.push_str(",volume_m3");
        }
        s.push('\n');
        for r in &self.rows {
            s.push_str(&format!(
                "{},{},{}",
                r.gauge_pressure_pa, r.strain, r.force_n
            ));
            if let (true, Some(v)) = (rate, r.contraction_rate_m_per_s) {
                s.push_str(&format!(",{v}"));
            }
            if let (true, Some(v)) = (volume, r.volume_m3) {
                s.push_str(&format!(",{v}"));
            }
            s.push('\n');
        }
        s
    }

    /// The rows, in file order.
    pub fn rows(&self) -> &[Measurement] {
        &self.rows
    }

    /// The CSV line of each row (for residual reports).
    pub fn lines(&self) -> &[u64] {
        &self.lines
    }

    /// The columns that were read, as written in the header.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Columns that were not recognised and therefore ignored.
    pub fn ignored_columns(&self) -> &[String] {
        &self.ignored
    }

    /// Whether the table has a contraction-rate column.
    pub fn has_rate(&self) -> bool {
        self.rows
            .first()
            .is_some_and(|r| r.contraction_rate_m_per_s.is_some())
    }
}

/// Which header column gives which quantity.
struct Layout {
    /// `(column index, role)` of each recognised column.
    roles: Vec<(usize, Role)>,
    used: Vec<usize>,
    ignored: Vec<String>,
}

impl Layout {
    fn of(header: &StringRecord) -> Result<Layout, DataError> {
        let mut found: [Option<usize>; QUANTITIES.len()] = [None; QUANTITIES.len()];
        let mut roles = Vec::new();
        let mut ignored = Vec::new();
        'columns: for (i, cell) in header.iter().enumerate() {
            for (q, quantity) in QUANTITIES.iter().enumerate() {
                if let Some(role) = quantity.classify(cell) {
                    let role = role?;
                    if let Some(first) = found[q] {
                        return Err(DataError::DuplicateQuantity {
                            quantity: quantity.name,
                            first: header[first].to_owned(),
                            second: cell.to_owned(),
                        });
                    }
                    found[q] = Some(i);
                    roles.push((i, role));
                    continue 'columns;
                }
            }
            ignored.push(cell.to_owned());
        }
        for (q, quantity) in QUANTITIES.iter().enumerate() {
            if quantity.required && found[q].is_none() {
                return Err(DataError::MissingColumn {
                    quantity: quantity.name,
                    accepted: quantity.accepted(),
                });
            }
        }
        Ok(Layout {
            used: roles.iter().map(|(i, _)| *i).collect(),
            roles,
            ignored,
        })
    }

    fn row(
        &self,
        record: &StringRecord,
        header: &StringRecord,
        line: u64,
        geometry: &FamGeometry,
    ) -> Result<Measurement, DataError> {
        let mut m = Measurement {
            gauge_pressure_pa: 0.0,
            strain: 0.0,
            force_n: 0.0,
            contraction_rate_m_per_s: None,
            volume_m3: None,
        };
        let l0 = geometry.initial_length_m();
        for &(i, role) in &self.roles {
            let column = &header[i];
            let text = record.get(i).unwrap_or("");
            let value = number(text, line, column)?;
            let out_of_range = |reason: String| DataError::OutOfRange {
                line,
                column: column.to_owned(),
                value,
                reason,
            };
            match role {
                Role::Pressure(unit) => {
                    if value < 0.0 {
                        return Err(out_of_range(
                            "a gauge pressure is not negative (a braided muscle cannot push)"
                                .into(),
                        ));
                    }
                    if value * unit > limits::GAUGE_PRESSURE_PA.max {
                        return Err(out_of_range(format!(
                            "above the {} Pa of sim_core::limits::GAUGE_PRESSURE_PA",
                            limits::GAUGE_PRESSURE_PA.max
                        )));
                    }
                    m.gauge_pressure_pa = value * unit;
                }
                Role::Strain | Role::Contraction(_) | Role::Length(_) => {
                    let strain = match role {
                        Role::Contraction(unit) => value * unit / l0,
                        Role::Length(unit) => 1.0 - value * unit / l0,
                        _ => value,
                    };
                    let (lo, hi) = geometry.strain_domain();
                    if geometry.check_strain(strain).is_err() {
                        return Err(out_of_range(format!(
                            "the strain {strain} is outside the muscle's domain ({lo}, {hi}) for \
                             l0 = {l0} m (`contraction` is the strain x/l0; name a column in mm \
                             `contraction_mm` or `length_mm`)"
                        )));
                    }
                    m.strain = strain;
                }
                Role::Force => {
                    if value.abs() > limits::FORCE_N.max {
                        return Err(out_of_range(format!(
                            "larger than the {} N of sim_core::limits::FORCE_N",
                            limits::FORCE_N.max
                        )));
                    }
                    m.force_n = value;
                }
                Role::Rate(unit) => {
                    if (value * unit).abs() > limits::SPEED_M_PER_S.max {
                        return Err(out_of_range(format!(
                            "faster than the {} m/s of sim_core::limits::SPEED_M_PER_S",
                            limits::SPEED_M_PER_S.max
                        )));
                    }
                    m.contraction_rate_m_per_s = Some(value * unit);
                }
                Role::Volume(unit) => {
                    if value <= 0.0 || value * unit > limits::VOLUME_M3.max {
                        return Err(out_of_range(format!(
                            "a volume is positive and at most the {} m^3 of \
                             sim_core::limits::VOLUME_M3",
                            limits::VOLUME_M3.max
                        )));
                    }
                    m.volume_m3 = Some(value * unit);
                }
            }
        }
        Ok(m)
    }
}

/// A cell as a finite number.
fn number(text: &str, line: u64, column: &str) -> Result<f64, DataError> {
    let value: f64 = text.parse().map_err(|_| DataError::NotANumber {
        line,
        column: column.to_owned(),
        text: text.chars().take(40).collect(),
    })?;
    if !value.is_finite() {
        return Err(DataError::NonFinite {
            line,
            column: column.to_owned(),
            value,
        });
    }
    Ok(value)
}
