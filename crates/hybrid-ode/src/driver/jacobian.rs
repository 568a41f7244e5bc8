//! The Jacobian side of [`Shared`]: one cached analytic Jacobian (or finite-difference base
//! point) per `(t, x, mode)`, served as `J v` products (diffsol) or as a dense column-major
//! matrix (CVODE).

use super::shared::{Pending, Shared, first_non_finite};

/// The Jacobian (analytic) or the base point of the finite difference, for one `(t, x, mode)`.
pub(super) struct JacCache {
    valid: bool,
    t_s: f64,
    generation: u64,
    x: Vec<f64>,
    /// Row-major `∂f/∂x` (analytic) or unused.
    jac: Vec<f64>,
    /// `f(t, x)` at the base point (finite differences).
    f0: Vec<f64>,
    /// Scratch for the perturbed point and its derivative.
    x_pert: Vec<f64>,
    f_pert: Vec<f64>,
    /// Scratch unit vector for a dense finite-difference Jacobian (column by column).
    unit: Vec<f64>,
}

impl JacCache {
    /// An empty cache for `n_states` states of which `n_dynamic` are solved for by Newton.
    pub(super) fn new(n_states: usize, n_dynamic: usize) -> Self {
        JacCache {
            valid: false,
            t_s: f64::NAN,
            generation: 0,
            x: vec![0.0; n_states],
            jac: vec![0.0; n_states * n_states],
            f0: vec![0.0; n_states],
            x_pert: vec![0.0; n_states],
            f_pert: vec![0.0; n_states],
            unit: vec![0.0; n_dynamic],
        }
    }
}

impl Shared<'_> {
    /// Makes the cache hold the analytic Jacobian, or the finite difference's base point
    /// `f(t, x)`, at `(t, x)` in the current mode. Returns success (a failure is recorded).
    fn refresh_jacobian(&self, cache: &mut JacCache, t_s: f64, x: &[f64]) -> bool {
        let generation = self.generation.get();
        // A trial point's dynamic states (the quadratures are accepted values).
        if first_non_finite(&x[..self.n_dynamic]).is_some() {
            return false;
        }
        let hit = cache.valid
            && cache.t_s.to_bits() == t_s.to_bits()
            && cache.generation == generation
            // The quadratures (the padding) are not part of the key: nothing in the Jacobian's
            // dynamic rows or in f's depends on them (checked at the start), and comparing
            // them made every `J v` of a large ledger cost the ledger's length.
            && cache.x[..self.n_dynamic] == x[..self.n_dynamic];
        if hit {
            return true;
        }
        cache.valid = false;
        self.n_jacobian_evals.set(self.n_jacobian_evals.get() + 1);
        let ok = if self.analytic {
            // Only the dynamic rows are ever read (module docs of `HybridSystem::jacobian`), so
            // only they are cleared and checked: with a large ledger (thousands of quadratures
            // beside a hundred dynamic states) the whole square is a hundred times larger.
            let dynamic_rows = self.n_dynamic * self.n_states;
            cache.jac[..dynamic_rows].fill(0.0);
            let mode = self.mode.borrow();
            match self.system.jacobian(t_s, x, &mode, &mut cache.jac) {
                Ok(_) => match first_non_finite(&cache.jac[..dynamic_rows]) {
                    None => {
                        drop(mode);
                        self.decouple_frozen(cache, t_s, x)
                    }
                    Some((entry, value)) => {
                        // The row: the state whose derivative has the non-finite partial.
                        self.record(Pending::NonFinite {
                            t_s,
                            state: x.to_vec(),
                            component: entry / x.len(),
                            value,
                        });
                        false
                    }
                },
                Err(source) => {
                    self.record(Pending::Eval {
                        t_s,
                        state: x.to_vec(),
                        source,
                    });
                    false
                }
            }
        } else {
            self.eval_rhs(t_s, x, &mut cache.f0, false)
        };
        if ok {
            cache.valid = true;
            cache.t_s = t_s;
            cache.generation = generation;
            cache.x.copy_from_slice(x);
        }
        ok
    }

    /// Decouples the **frozen** states from the Newton matrix: a dynamic state whose derivative
    /// at `(t, x)` is exactly zero and whose Jacobian row is zero (a stuck mass's position and
    /// velocity). Its Newton correction is then exactly zero, but only if no other row's
    /// coupling to it reaches it through the LU's pivoting (the pressure's `∂ṗ/∂v` picked as
    /// the pivot of v's column leaves rounding of 1e-22 in v); so its column is zeroed in the
    /// other rows, which changes no Newton solution whose residual for it is zero (the frozen
    /// state's, which its predictor keeps exactly). Returns success (a failure is recorded).
    fn decouple_frozen(&self, cache: &mut JacCache, t_s: f64, x: &[f64]) -> bool {
        let (n, nd) = (self.n_states, self.n_dynamic);
        if !self.eval_rhs(t_s, x, &mut cache.f0, false) {
            return false;
        }
        for j in 0..nd {
            let frozen =
                cache.f0[j] == 0.0 && cache.jac[j * n..(j + 1) * n].iter().all(|&a| a == 0.0);
            if frozen {
                for row in cache.jac[..nd * n].chunks_exact_mut(n) {
                    row[j] = 0.0;
                }
            }
        }
        true
    }

    /// `J(t, x) v` on the dynamic states into `out`, with the cache already refreshed at the
    /// full state `(t, x)`: `v` and `out` have [`Shared::n_dynamic`] entries (the quadratures'
    /// columns are zero and their rows are not asked for).
    fn multiply(&self, cache: &mut JacCache, t_s: f64, x: &[f64], v: &[f64], out: &mut [f64]) {
        let n = self.n_states;
        if self.analytic {
            // Column by column, skipping zero entries of v: diffsol builds its dense Jacobian
            // from the n products J e_j, each of which then costs one column, not the matrix.
            out.fill(0.0);
            for (col, &v_col) in v.iter().enumerate().filter(|(_, v_col)| **v_col != 0.0) {
                for (row, out_row) in out.iter_mut().enumerate() {
                    *out_row += cache.jac[row * n + col] * v_col;
                }
            }
            return;
        }
        // Scale the step per component: no component moves by more than √ε_mach times its
        // typical size max(|x_j|, atol_j / rtol), so badly scaled states (Robertson's y2 ~ 1e-10
        // next to y1 ~ 1) are differenced accurately.
        let v_scaled = v
            .iter()
            .zip(x)
            .zip(&self.typical_scale)
            .fold(0.0_f64, |m, ((vj, xj), floor)| {
                m.max(vj.abs() / xj.abs().max(*floor))
            });
        if v_scaled == 0.0 {
            out.fill(0.0);
            return;
        }
        let eps = f64::EPSILON.sqrt() / v_scaled;
        cache.x_pert.copy_from_slice(x);
        for (xp, vi) in cache.x_pert.iter_mut().zip(v) {
            *xp += eps * vi;
        }
        if !self.eval_rhs(t_s, &cache.x_pert, &mut cache.f_pert, false) {
            out.fill(f64::NAN);
            return;
        }
        for ((o, fp), f0) in out.iter_mut().zip(&cache.f_pert).zip(&cache.f0) {
            *o = (fp - f0) / eps;
        }
    }

    /// `J(t, y) v` on the dynamic states `y` into `out`, from the cached analytic Jacobian or
    /// a directional difference (diffsol's matrix-free interface). NaN-filled on failure.
    ///
    /// On the sparse path ([`Shared::sparse`]) a `v` with NaN entries is diffsol's sparsity
    /// probe (a sparse matrix type finds its pattern as the entries a NaN in column j
    /// reaches): it is answered from the declared pattern ([`Shared::pattern`], or every row
    /// without one) without calling the model, NaN in the rows of each NaN column and 0
    /// elsewhere.
    pub(crate) fn jac_mul_dynamic(&self, t_s: f64, y: &[f64], v: &[f64], out: &mut [f64]) {
        if self.sparse.get() && v.iter().any(|vj| vj.is_nan()) {
            out.fill(0.0);
            for (col, _) in v.iter().enumerate().filter(|(_, vj)| vj.is_nan()) {
                match &self.pattern {
                    Some(columns) => columns[col].iter().for_each(|&row| out[row] = f64::NAN),
                    None => out.fill(f64::NAN),
                }
            }
            return;
        }
        self.with_padded(y, |x, _| {
            let mut cache = self.jac.borrow_mut();
            if !self.refresh_jacobian(&mut cache, t_s, x) {
                out.fill(f64::NAN);
                return;
            }
            self.multiply(&mut cache, t_s, x, v, out);
        });
    }

    /// The dense Jacobian of the dynamic states, `∂f_y/∂y` at `(t, y)`, into `out`,
    /// **column-major** (`out[col * n_dynamic + row]`, as CVODE's dense matrices store it): the
    /// analytic Jacobian's leading block transposed, or, without one, the directional
    /// difference of [`Shared::jac_mul_dynamic`] along each unit vector (the same step rule).
    /// Returns success; a failure is recorded.
    #[cfg_attr(not(feature = "cvode"), allow(dead_code))]
    pub(crate) fn dense_jacobian_col_major(&self, t_s: f64, y: &[f64], out: &mut [f64]) -> bool {
        self.with_padded(y, |x, _| {
            let mut cache = self.jac.borrow_mut();
            let cache = &mut *cache;
            if !self.refresh_jacobian(cache, t_s, x) {
                return false;
            }
            let (n, nd) = (self.n_states, self.n_dynamic);
            if self.analytic {
                for (col, out_col) in out.chunks_exact_mut(nd).enumerate() {
                    for (row, entry) in out_col.iter_mut().enumerate() {
                        *entry = cache.jac[row * n + col];
                    }
                }
                return true;
            }
            let mut unit = std::mem::take(&mut cache.unit);
            let mut ok = true;
            for (col, out_col) in out.chunks_exact_mut(nd).enumerate() {
                unit.fill(0.0);
                unit[col] = 1.0;
                self.multiply(cache, t_s, x, &unit, out_col);
                if first_non_finite(out_col).is_some() {
                    ok = false;
                    break;
                }
            }
            cache.unit = unit;
            ok
        })
    }
}
