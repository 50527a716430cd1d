//! A bounded memo of orbit integrations, for the per-thread memos of the cycle branches
//! ([`super::rigid::memo`], [`super::full::memo`]): a branch asks for the same variational
//! orbit several times at each accepted point (the tangent's Jacobian, the test functions,
//! the point's row), and the memo returns the stored result for identical inputs, so the
//! answers are those of a fresh integration, bit for bit. Written here because it is a
//! dozen lines: a ring of the last `capacity` entries, searched newest first.

use super::orbit::OrbitOptions;
use super::rigid::CycleParam;
use crate::params::Params;

/// The last `capacity` pairs `(key, value)`; the oldest goes when it is full.
#[derive(Debug)]
pub struct Memo<K, V> {
    entries: Vec<(K, V)>,
    next: usize,
    capacity: usize,
}

impl<K: PartialEq, V: Clone> Memo<K, V> {
    /// An empty memo of `capacity` entries.
    pub const fn new(capacity: usize) -> Self {
        Memo {
            entries: Vec::new(),
            next: 0,
            capacity,
        }
    }

    /// The value stored under `key`, the newest if several.
    pub fn get(&self, key: &K) -> Option<V> {
        self.entries
            .iter()
            .rev()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.clone())
    }

    /// Store `value` under `key`.
    pub fn put(&mut self, key: K, value: &V) {
        if self.entries.len() < self.capacity {
            self.entries.push((key, value.clone()));
        } else {
            self.entries[self.next] = (key, value.clone());
            self.next = (self.next + 1) % self.capacity;
        }
    }
}

/// The inputs of one orbit integration of a cycle family, compared bit for bit (the bits
/// first: a miss is found there): the parameter value, the start (`N - 10` values), the
/// time and every integration setting as bits, then the family's other parameters and
/// which one varies.
#[derive(Clone, Debug, PartialEq)]
pub struct OrbitKey<const N: usize> {
    bits: [u64; N],
    base: Params,
    param: CycleParam,
    variant: u64,
}

impl<const N: usize> OrbitKey<N> {
    /// The key of the orbit from `z0` over `t` at the value `p` of `param` (the others
    /// `base`), integrated with `o`. `N` must be `z0.len() + 10`.
    pub fn new(
        base: Params,
        param: CycleParam,
        p: f64,
        z0: &[f64],
        t: f64,
        o: &OrbitOptions,
    ) -> Self {
        assert_eq!(
            N,
            z0.len() + 10,
            "OrbitKey: N must be the start's length + 10"
        );
        let mut bits = [0u64; N];
        let n = z0.len();
        bits[0] = p.to_bits();
        for (b, z) in bits[1..=n].iter_mut().zip(z0) {
            *b = z.to_bits();
        }
        bits[n + 1..].copy_from_slice(&[
            t.to_bits(),
            o.ode.rtol.to_bits(),
            o.ode.atol.to_bits(),
            o.ode.h0.map_or(u64::MAX, f64::to_bits),
            o.ode.h_max.to_bits(),
            o.ode.max_steps,
            o.max_switches as u64,
            o.max_time.to_bits(),
            o.max_total_steps,
        ]);
        OrbitKey {
            bits,
            base,
            param,
            variant: 0,
        }
    }

    /// The key of the same inputs integrated by another variant of the family's flow
    /// (`0`, the default, the physical one; the full model's contact-only orbits are `1`).
    pub fn with_variant(mut self, variant: u64) -> Self {
        self.variant = variant;
        self
    }
}
