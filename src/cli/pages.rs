//! The binary's allocator: the system's, asking Linux for transparent huge pages on large
//! blocks (`madvise(MADV_HUGEPAGE)`; most distributions enable them only where asked).
//!
//! A million-face mesh's arrays are hundreds of megabytes written once each: in 4 KiB
//! pages every stage spent part of its time in page faults and TLB misses. With 2 MiB
//! pages the pipeline took 5–12 % less (`zweibein bench`, alternating runs; the same
//! effect as running with `GLIBC_TUNABLES=glibc.malloc.hugetlb=1`). Where the kernel has
//! them off, the advice is ignored; the memory is the same.

use std::alloc::{GlobalAlloc, Layout, System};

/// Blocks of at least this many bytes are advised (smaller ones come from the heap, where
/// pages are shared with other blocks).
const LARGE: usize = 4 << 20;
/// The huge page size of x86-64 and arm64 Linux.
const HUGE_PAGE: usize = 2 << 20;

pub(crate) struct HugePages;

/// Advises the whole huge pages inside `[p, p + size)`; nothing for a small block.
fn advise(p: *mut u8, size: usize) {
    if p.is_null() || size < LARGE {
        return;
    }
    let start = (p as usize).next_multiple_of(HUGE_PAGE);
    let end = (p as usize + size) & !(HUGE_PAGE - 1);
    if end > start {
        // SAFETY: the range lies inside the block just allocated; MADV_HUGEPAGE changes
        // how the kernel backs it, never its contents. A failure (no THP support) is
        // harmless and ignored.
        unsafe {
            libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
        }
    }
}

// SAFETY: every call is the system allocator's, with the same arguments; `advise` only
// adds a hint on the memory returned.
unsafe impl GlobalAlloc for HugePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        advise(p, layout.size());
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        advise(p, layout.size());
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        unsafe { System.dealloc(p, layout) }
    }
    unsafe fn realloc(&self, p: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let q = unsafe { System.realloc(p, layout, new_size) };
        advise(q, new_size);
        q
    }
}
