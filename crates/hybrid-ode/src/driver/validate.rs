//! The checks before any step: the settings ([`validate`]) and the quadratures' claim
//! ([`check_quadratures`]).

use super::shared::first_non_finite;
use crate::InitialState;
use crate::config::IntegratorConfig;
use crate::error::IntegrationError;
use crate::system::HybridSystem;

fn invalid(
    name: &'static str,
    index: Option<usize>,
    value: f64,
    requirement: &'static str,
) -> IntegrationError {
    IntegrationError::InvalidSetting {
        name,
        index,
        value,
        requirement,
    }
}

pub(super) fn validate(
    n_states: usize,
    start: &InitialState,
    t_end_s: f64,
    output_times_s: &[f64],
    config: &IntegratorConfig,
) -> Result<(), IntegrationError> {
    if start.x.len() != n_states {
        return Err(IntegrationError::WrongLength {
            name: "x0",
            expected: n_states,
            found: start.x.len(),
        });
    }
    if config.atol.len() != n_states {
        return Err(IntegrationError::WrongLength {
            name: "atol",
            expected: n_states,
            found: config.atol.len(),
        });
    }
    if n_states == 0 {
        return Err(invalid("n_states", None, 0.0, "at least 1"));
    }
    if let Some((idx, value)) = first_non_finite(&start.x) {
        return Err(invalid("x0", Some(idx), value, "finite"));
    }
    if !(config.rtol.is_finite() && config.rtol > 0.0 && config.rtol < 1.0) {
        return Err(invalid("rtol", None, config.rtol, "finite and in (0, 1)"));
    }
    for (idx, &atol) in config.atol.iter().enumerate() {
        if !(atol.is_finite() && atol > 0.0) {
            return Err(invalid("atol", Some(idx), atol, "finite and positive"));
        }
    }
    if !(config.min_step_s.is_finite() && config.min_step_s > 0.0) {
        return Err(invalid(
            "min_step_s",
            None,
            config.min_step_s,
            "finite and positive",
        ));
    }
    if let Some(h) = config.initial_step_s
        && !(h.is_finite() && h > 0.0)
    {
        return Err(invalid("initial_step_s", None, h, "finite and positive"));
    }
    if !(config.redetection_window_s.is_finite() && config.redetection_window_s >= 0.0) {
        return Err(invalid(
            "redetection_window_s",
            None,
            config.redetection_window_s,
            "finite and non-negative",
        ));
    }
    if !(config.zeno.window_s.is_finite() && config.zeno.window_s >= 0.0) {
        return Err(invalid(
            "zeno.window_s",
            None,
            config.zeno.window_s,
            "finite and non-negative",
        ));
    }
    if !start.t_s.is_finite() {
        return Err(invalid("t0_s", None, start.t_s, "finite"));
    }
    if !(t_end_s.is_finite() && t_end_s > start.t_s) {
        return Err(invalid("t_end_s", None, t_end_s, "finite and after t0_s"));
    }
    let mut previous = start.t_s;
    for (idx, &t) in output_times_s.iter().enumerate() {
        if !(t.is_finite() && t >= previous && t <= t_end_s) {
            return Err(invalid(
                "output_times_s",
                Some(idx),
                t,
                "non-decreasing and within [t0_s, t_end_s]",
            ));
        }
        previous = t;
    }
    Ok(())
}

/// Checks [`HybridSystem::n_quadratures`]'s claim at the start: moving every quadrature by
/// `1 + |q|` changes no other state's derivative, no guard, and the analytic Jacobian
/// `jacobian` (row-major, if given) has zero quadrature columns in the dynamic rows.
pub(super) fn check_quadratures(
    system: &dyn HybridSystem,
    start: &InitialState,
    jacobian: Option<&[f64]>,
) -> Result<(), IntegrationError> {
    let n = system.n_states();
    let n_quadratures = system.n_quadratures();
    if n_quadratures == 0 {
        return Ok(());
    }
    let violation = |index: usize, requirement: &'static str| {
        invalid(
            "n_quadratures",
            Some(index),
            n_quadratures as f64,
            requirement,
        )
    };
    if n_quadratures >= n {
        return Err(invalid(
            "n_quadratures",
            None,
            n_quadratures as f64,
            "less than n_states (at least one state is not a quadrature)",
        ));
    }
    let nd = n - n_quadratures;
    let rhs_error = |state: &[f64], source| IntegrationError::Rhs {
        t_s: start.t_s,
        state: state.to_vec(),
        source,
    };
    let moved: Vec<f64> = start
        .x
        .iter()
        .enumerate()
        .map(|(j, &x)| if j < nd { x } else { x + 1.0 + x.abs() })
        .collect();
    let (mut f0, mut f1) = (vec![0.0; n], vec![0.0; n]);
    system
        .rhs(start.t_s, &start.x, &start.mode, &mut f0)
        .map_err(|e| rhs_error(&start.x, e))?;
    system
        .rhs(start.t_s, &moved, &start.mode, &mut f1)
        .map_err(|e| rhs_error(&moved, e))?;
    if let Some(row) = (0..nd).find(|&i| f0[i].to_bits() != f1[i].to_bits()) {
        return Err(violation(
            row,
            "a count of last states that no other state's derivative depends on (index: the \
             first state whose derivative moved with the quadratures)",
        ));
    }
    let n_guards = system.n_guards();
    if n_guards > 0 {
        let (mut g0, mut g1) = (vec![0.0; n_guards], vec![0.0; n_guards]);
        let guard_error = |state: &[f64], source| IntegrationError::Guard {
            t_s: start.t_s,
            state: state.to_vec(),
            source,
        };
        system
            .guards(start.t_s, &start.x, &start.mode, &mut g0)
            .map_err(|e| guard_error(&start.x, e))?;
        system
            .guards(start.t_s, &moved, &start.mode, &mut g1)
            .map_err(|e| guard_error(&moved, e))?;
        if let Some(k) = (0..n_guards).find(|&k| g0[k].to_bits() != g1[k].to_bits()) {
            return Err(violation(
                k,
                "a count of last states that no guard depends on (index: the first guard that \
                 moved with the quadratures)",
            ));
        }
    }
    if let Some(jac) = jacobian
        && let Some(row) = (0..nd).find(|&r| jac[r * n + nd..(r + 1) * n].iter().any(|&a| a != 0.0))
    {
        return Err(violation(
            row,
            "a count of last states whose Jacobian columns are zero in the other states' rows \
             (index: the first row that is not)",
        ));
    }
    Ok(())
}

/// [`HybridSystem::guard_tolerance`] of every guard, each checked: finite and non-negative.
pub(super) fn guard_tolerances(
    system: &dyn HybridSystem,
) -> Result<Vec<Option<f64>>, IntegrationError> {
    (0..system.n_guards())
        .map(|k| match system.guard_tolerance(k) {
            Some(tol) if !(tol.is_finite() && tol >= 0.0) => Err(invalid(
                "guard_tolerance",
                Some(k),
                tol,
                "finite and non-negative",
            )),
            tol => Ok(tol),
        })
        .collect()
}

/// [`HybridSystem::jacobian_pattern`] by column (each column's rows, sorted, the diagonal
/// included, since the Newton matrix `I − hγJ` has it), or `None` without one; checked: every
/// entry within the `nd` states that are not quadratures, and every non-zero of the analytic
/// Jacobian at the start (`jacobian`, row-major over all `n` states, if given) among them.
pub(super) fn check_pattern(
    system: &dyn HybridSystem,
    nd: usize,
    jacobian: Option<&[f64]>,
) -> Result<Option<Vec<Vec<usize>>>, IntegrationError> {
    let Some(entries) = system.jacobian_pattern() else {
        return Ok(None);
    };
    let mut columns: Vec<Vec<usize>> = (0..nd).map(|j| vec![j]).collect();
    for (k, &(row, col)) in entries.iter().enumerate() {
        if row >= nd || col >= nd {
            return Err(invalid(
                "jacobian_pattern",
                Some(k),
                row.max(col) as f64,
                "entries (row, col) among the states that are not quadratures (index: the entry)",
            ));
        }
        columns[col].push(row);
    }
    for rows in &mut columns {
        rows.sort_unstable();
        rows.dedup();
    }
    if let Some(jac) = jacobian {
        let n = system.n_states();
        for (col, rows) in columns.iter().enumerate() {
            let outside = (0..nd).find(|&row| jac[row * n + col] != 0.0 && !rows.contains(&row));
            if let Some(row) = outside {
                return Err(invalid(
                    "jacobian_pattern",
                    Some(row * nd + col),
                    jac[row * n + col],
                    "every non-zero of the Jacobian at the start (index: row * n_dynamic + col \
                     of the first one outside the pattern; value: the entry)",
                ));
            }
        }
    }
    Ok(Some(columns))
}
