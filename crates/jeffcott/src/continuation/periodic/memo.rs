//! A bounded memo of orbit integrations, for the per-thread memos of the cycle branches
//! ([`super::rigid::memo`], [`super::full::memo`]): a branch asks for the same variational
//! orbit several times at each accepted point (the tangent's Jacobian, the test functions,
//! the point's row), and the memo returns the stored result for identical inputs, so the
//! answers are those of a fresh integration, bit for bit. Written here because it is a
//! dozen lines: a ring of the last `capacity` entries, searched newest first.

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
