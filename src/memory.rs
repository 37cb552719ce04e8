//! How the binary keeps freed memory: for the next blocks to reuse, not given back to the
//! kernel at once.
//!
//! Reading and preparing a mesh allocates many arrays that live for one step each (sorted
//! sides, candidate pairs, the matching's records, buckets) beside the few hundred
//! megabytes the mesh keeps: `compute` of a GLB of 2M triangles faulted in 0.95 GB of fresh
//! pages (232 408 page faults), where its peak RSS is 470 MB. glibc gives every block of
//! 32 MiB or more back to the kernel when it is freed and asks for fresh pages for the
//! next, and a fresh page costs a fault and a page of zeroes — on a VM whose host takes
//! freed memory back (free page reporting) a fault on the host too: 128 MiB of fresh pages
//! cost 30–55 ms on this project's 2-core VM, against 5 ms to write them again, and in
//! 2 MiB pages after a few seconds idle 130–300 ms (which is why large blocks are no longer
//! advised to be huge pages). With freed blocks kept, each step writes into the pages the
//! one before it let go: the same `compute` faults 0.52 GB in.
//!
//! On glibc: no block from `mmap` (every one comes from the heap, whose freed space is
//! reused) and no trimming of the heap's top while work runs; [`release_freed`] gives the
//! free pages back when the work is done (the viewer, after its jobs). Elsewhere, and in the
//! library's own use (tests), the allocator is left as it is.

/// Keeps freed memory for reuse (see the module's notes). The binary calls it first thing,
/// before any thread starts.
pub fn keep_freed() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt sets two of the allocator's parameters and nothing else.
    unsafe {
        libc::mallopt(libc::M_MMAP_MAX, 0);
        libc::mallopt(libc::M_TRIM_THRESHOLD, i32::MAX);
    }
}

/// Gives the free pages kept for reuse back to the system: the viewer calls it when its
/// jobs are done, so that a large mesh's temporaries are not held while it sits idle.
pub fn release_freed() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only hands free pages back to the kernel.
    unsafe {
        libc::malloc_trim(0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With freed memory kept, large blocks still hold what is written to them, are zeroed
    /// when asked, and grow and shrink with their contents; giving the free pages back
    /// leaves live blocks as they were.
    #[test]
    fn blocks_keep_their_contents_with_freed_memory_kept_and_released() {
        keep_freed();
        let pattern = |i: usize| (i % 251) as u8;
        let mut kept: Vec<Vec<u8>> = Vec::new();
        for round in 0..3 {
            let big = vec![0u8; (40 << 20) + round];
            assert!(big.iter().all(|&b| b == 0));
            drop(big);
            let mut block: Vec<u8> = (0..(12 << 20) + round).map(pattern).collect();
            block.resize(48 << 20, 7);
            assert!(block[..12 << 20]
                .iter()
                .enumerate()
                .all(|(i, &b)| b == pattern(i)));
            assert!(block[(12 << 20) + round..].iter().all(|&b| b == 7));
            block.truncate(1000);
            block.shrink_to_fit();
            kept.push(block);
            release_freed();
        }
        for block in &kept {
            assert!(block.iter().enumerate().all(|(i, &b)| b == pattern(i)));
        }
    }
}
