//! The module's global allocator: the standard one (dlmalloc on wasm32), counting the bytes it
//! holds for the program.
//!
//! The linear memory's size only tells the high-water mark: it grows when one plan happens to need
//! more at its peak (a budget that stops the optimisers at another iteration, two rayon threads
//! holding their workspaces at the same moment) and never shrinks, so it cannot tell a leak from a
//! larger peak. The bytes in use after a plan can: `heapInUseBytes` returns them, and the e2e
//! robustness test checks that plans in a row leave them where they were. One relaxed atomic add
//! per allocation and per free; nothing else changes.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// `System`, counting the bytes of live allocations (their requested sizes, not the allocator's
/// own headers and free lists).
pub struct CountingAllocator {
    in_use: AtomicUsize,
}

impl CountingAllocator {
    pub const fn new() -> Self {
        CountingAllocator {
            in_use: AtomicUsize::new(0),
        }
    }

    /// Bytes allocated and not yet freed, by every thread.
    pub fn in_use(&self) -> usize {
        self.in_use.load(Ordering::Relaxed)
    }
}

impl Default for CountingAllocator {
    fn default() -> Self {
        Self::new()
    }
}

// SAFETY: every call is forwarded to `System` with the caller's arguments; the counter only
// observes the sizes of calls that succeeded.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            self.in_use.fetch_add(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            self.in_use.fetch_add(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        self.in_use.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            self.in_use.fetch_add(new_size, Ordering::Relaxed);
            self.in_use.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_count_follows_allocations_reallocations_and_frees() {
        let a = CountingAllocator::new();
        unsafe {
            let l = Layout::from_size_align(100, 8).unwrap();
            let p = a.alloc(l);
            assert!(!p.is_null());
            assert_eq!(a.in_use(), 100);
            let z = a.alloc_zeroed(Layout::from_size_align(28, 4).unwrap());
            assert_eq!(a.in_use(), 128);
            assert!((0..28).all(|i| *z.add(i) == 0));
            let q = a.realloc(p, l, 300);
            assert!(!q.is_null());
            assert_eq!(a.in_use(), 328);
            a.dealloc(q, Layout::from_size_align(300, 8).unwrap());
            a.dealloc(z, Layout::from_size_align(28, 4).unwrap());
            assert_eq!(a.in_use(), 0);
        }
    }
}
