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

/// The whole huge pages inside the block `[p, p + size)`, as (start, end); None for a small
/// block or one holding no whole huge page.
fn huge_pages_in(p: usize, size: usize) -> Option<(usize, usize)> {
    if p == 0 || size < LARGE {
        return None;
    }
    let start = p.checked_next_multiple_of(HUGE_PAGE)?;
    let end = p.checked_add(size)? & !(HUGE_PAGE - 1);
    (end > start).then_some((start, end))
}

/// Advises the whole huge pages inside `[p, p + size)`; nothing for a small block.
fn advise(p: *mut u8, size: usize) {
    if let Some((start, end)) = huge_pages_in(p as usize, size) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The advised range lies inside the block, on huge-page boundaries, and only large
    /// blocks have one.
    #[test]
    fn only_whole_huge_pages_inside_a_large_block_are_advised() {
        for p in [
            HUGE_PAGE,
            HUGE_PAGE + 64,
            7 * HUGE_PAGE - 4096,
            0x7f00_0000_1010,
        ] {
            for size in [LARGE, LARGE + 1, 3 * LARGE + 12_345] {
                let (start, end) = huge_pages_in(p, size).unwrap();
                assert!(
                    p <= start && end <= p + size && start < end,
                    "{p:#x} {size}"
                );
                assert_eq!((start % HUGE_PAGE, end % HUGE_PAGE), (0, 0));
                // No whole huge page is left out at either end.
                assert!(start - p < HUGE_PAGE && p + size - end < HUGE_PAGE);
            }
        }
        assert_eq!(huge_pages_in(HUGE_PAGE, LARGE - 1), None);
        assert_eq!(huge_pages_in(0, 2 * LARGE), None);
        assert_eq!(huge_pages_in(usize::MAX - LARGE, 2 * LARGE), None);
    }

    /// A large block from the allocator is zeroed when asked, and keeps its contents when it
    /// grows and shrinks.
    #[test]
    fn large_blocks_keep_their_contents() {
        let small = Layout::from_size_align(LARGE + 12_345, 64).unwrap();
        let pattern = |i: usize| (i % 251) as u8;
        // SAFETY: each block is used within its layout's size and freed once, with the
        // layout it has at that moment.
        unsafe {
            let p = HugePages.alloc_zeroed(small);
            assert!(!p.is_null());
            let block = std::slice::from_raw_parts_mut(p, small.size());
            assert!(block.iter().all(|&b| b == 0));
            block
                .iter_mut()
                .enumerate()
                .for_each(|(i, b)| *b = pattern(i));
            let q = HugePages.realloc(p, small, 3 * LARGE);
            assert!(!q.is_null());
            let grown = std::slice::from_raw_parts(q, small.size());
            assert!(grown.iter().enumerate().all(|(i, &b)| b == pattern(i)));
            let large = Layout::from_size_align(3 * LARGE, 64).unwrap();
            let r = HugePages.realloc(q, large, 1000);
            assert!(!r.is_null());
            let shrunk = std::slice::from_raw_parts(r, 1000);
            assert!(shrunk.iter().enumerate().all(|(i, &b)| b == pattern(i)));
            HugePages.dealloc(r, Layout::from_size_align(1000, 64).unwrap());
        }
    }
}
