//! Dense LU decomposition with partial pivoting for the small systems of the implicit
//! methods (n up to a few dozen: a 6-state model's Rodas stage matrix, Radau5's 2n x 2n
//! complex block). Written by hand: a dependency would add nothing at this size.

/// Factor the row-major `n x n` matrix `a` in place as `P a = L U` (unit lower `L`
/// below the diagonal, `U` on and above it), pivot rows in `piv`. Returns `false` if a
/// pivot is zero or not finite (singular matrix).
pub(crate) fn factor(a: &mut [f64], n: usize, piv: &mut [usize]) -> bool {
    // The models' sizes with `n` a constant, so the loops unroll and lose their bounds
    // checks (the same operations in the same order: the same factors to the bit).
    match n {
        4 => factor_n(&mut a[..16], 4, &mut piv[..4]),
        6 => factor_n(&mut a[..36], 6, &mut piv[..6]),
        _ => factor_n(a, n, piv),
    }
}

#[inline(always)]
fn factor_n(a: &mut [f64], n: usize, piv: &mut [usize]) -> bool {
    for k in 0..n {
        let mut p = k;
        let mut max = a[k * n + k].abs();
        for i in k + 1..n {
            let v = a[i * n + k].abs();
            if v > max {
                max = v;
                p = i;
            }
        }
        piv[k] = p;
        if max == 0.0 || !max.is_finite() {
            return false;
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
        }
        let inv = 1.0 / a[k * n + k];
        for i in k + 1..n {
            let l = a[i * n + k] * inv;
            a[i * n + k] = l;
            if l != 0.0 {
                for j in k + 1..n {
                    a[i * n + j] -= l * a[k * n + j];
                }
            }
        }
    }
    true
}

/// Solve `a x = b` in place with the factors from [`factor`].
pub(crate) fn solve(a: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    match n {
        4 => solve_n(&a[..16], 4, &piv[..4], &mut b[..4]),
        6 => solve_n(&a[..36], 6, &piv[..6], &mut b[..6]),
        _ => solve_n(a, n, piv, b),
    }
}

#[inline(always)]
fn solve_n(a: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    for (k, &p) in piv.iter().enumerate().take(n) {
        b.swap(k, p);
    }
    for i in 1..n {
        let mut s = b[i];
        for j in 0..i {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for j in i + 1..n {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s / a[i * n + i];
    }
}
