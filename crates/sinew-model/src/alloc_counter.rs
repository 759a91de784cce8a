//! A counting global allocator for the allocation-free tests.
//!
//! A test binary that checks a hot loop allocates nothing installs it with
//! `#[global_allocator] static GLOBAL: CountingAllocator = CountingAllocator;` and reads
//! [`allocations_on_this_thread`] before and after the loop. The count is per thread, so tests
//! the harness runs in parallel in the same binary do not disturb each other. Deallocations are
//! not counted: a loop that frees without allocating is allocation-free.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The system allocator, counting every `alloc`, `alloc_zeroed` and `realloc` per thread.
pub struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    // `try_with`: an allocation during thread teardown, after the counter is gone, is not counted.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: every call forwards to `System` with the same arguments; counting touches only a
// thread-local `Cell` initialized by a constant, which never allocates.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Allocations made so far on the calling thread while [`CountingAllocator`] is the global
/// allocator (always 0 when it is not installed).
pub fn allocations_on_this_thread() -> usize {
    ALLOCATIONS.with(|c| c.get())
}
