//! The traversal stack: a fixed-capacity stack over storage left uninitialised.

use std::mem::MaybeUninit;

/// Capacity of the traversal stack kept on the call stack; a tree that could need more gets its
/// stack from the heap.
pub(super) const STACK: usize = 160;

/// A stack over storage left uninitialised (zeroing it per ray would cost about as much as
/// traversing a small scene). The storage is borrowed from a separate local, so that the length
/// stays in a register: with the storage inside the same struct, the compiler reloads and
/// stores the length around every push.
pub(super) struct Stack<'a, T: Copy> {
    items: &'a mut [MaybeUninit<T>],
    len: usize,
}

impl<'a, T: Copy> Stack<'a, T> {
    /// An empty stack over `items`.
    #[inline(always)]
    pub(super) fn new(items: &'a mut [MaybeUninit<T>]) -> Self {
        Stack { items, len: 0 }
    }

    /// Pushes `v` (the build sizes the storage for the worst case; beyond it this panics, it
    /// cannot read uninitialised memory).
    #[inline(always)]
    pub(super) fn push(&mut self, v: T) {
        self.items[self.len].write(v);
        self.len += 1;
    }

    #[inline(always)]
    pub(super) fn pop(&mut self) -> Option<T> {
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        // SAFETY: every entry below `len` was written by `push`, and `len` only grows there.
        Some(unsafe { self.items[self.len].assume_init() })
    }
}

impl Stack<'_, (u32, f32)> {
    /// Pushes a `(reference, entry distance)` pair and keeps the nearer of it and the old top
    /// entry on top: the order of popping the top, comparing and pushing both back, without the
    /// pop.
    #[inline(always)]
    pub(super) fn push_nearer_on_top(&mut self, v: (u32, f32)) {
        let len = self.len;
        let slot = &mut self.items[len];
        if len > 0 {
            // SAFETY: entry `len − 1` was written by `push` (or here).
            let top = unsafe { self.items[len - 1].assume_init() };
            if v.1 > top.1 {
                self.items[len - 1].write(v);
                self.items[len].write(top);
            } else {
                self.items[len].write(v);
            }
        } else {
            slot.write(v);
        }
        self.len = len + 1;
    }
}
