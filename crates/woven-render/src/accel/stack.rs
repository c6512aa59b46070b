//! The fixed-capacity traversal stack of the wide BVHs.

use std::mem::MaybeUninit;

/// A fixed-capacity traversal stack over storage left uninitialised (zeroing a 64-entry array
/// per ray costs about as much as traversing a small scene). The storage is a separate local
/// array borrowed by the stack, so that the length stays in a register: with the array inside
/// the same struct, the compiler reloaded and stored the length in memory around every push
/// (measured).
pub(super) struct Stack<'a, T: Copy, const N: usize> {
    items: &'a mut [MaybeUninit<T>; N],
    len: usize,
}

/// Storage for a [`Stack`].
pub(super) type StackItems<T, const N: usize> = [MaybeUninit<T>; N];

/// Uninitialised [`Stack`] storage.
#[inline(always)]
pub(super) const fn stack_items<T: Copy, const N: usize>() -> StackItems<T, N> {
    [const { MaybeUninit::uninit() }; N]
}

impl<'a, T: Copy, const N: usize> Stack<'a, T, N> {
    #[inline(always)]
    pub(super) fn new(items: &'a mut StackItems<T, N>) -> Self {
        Stack { items, len: 0 }
    }

    /// Pushes `v` (the build bounds the need by `STACK`; beyond it this panics, it cannot
    /// read uninitialised memory).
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

impl<T: Copy, const N: usize> Stack<'_, T, N> {
    /// Pushes `v` and keeps the nearer (smaller `key`) of it and the old top entry on top: the
    /// order of popping the top, comparing and pushing both back, without the pop.
    #[inline(always)]
    fn push_nearer_on_top_by(&mut self, v: T, key: impl Fn(&T) -> f32) {
        let len = self.len;
        let slot = &mut self.items[len];
        if len > 0 {
            // SAFETY: entry `len − 1` was written by `push` (or here).
            let top = unsafe { self.items[len - 1].assume_init() };
            if key(&v) > key(&top) {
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

impl<const N: usize> Stack<'_, (u32, f32), N> {
    /// [`Stack::push_nearer_on_top_by`] for `(reference, entry distance)` pairs.
    #[inline(always)]
    pub(super) fn push_nearer_on_top(&mut self, v: (u32, f32)) {
        self.push_nearer_on_top_by(v, |e| e.1);
    }
}
