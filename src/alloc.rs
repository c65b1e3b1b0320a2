//! [`HugePages`]: the system allocator, with every block of 2 MiB or more advised for
//! transparent huge pages. The `shapespace` command and the benchmarks install it; a
//! program using the library may do the same:
//!
//! ```
//! #[global_allocator]
//! static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;
//! ```
//!
//! Why: the big arrays of an overlay or a factorization are written once, soon after
//! they are allocated, and then read in an order the 4 KiB pages do not follow. A
//! 1M-vertex sphere overlay touches about 2.7 GB: in 4 KiB pages that is about 840,000
//! page faults (1.5 s of kernel time, measured), and nearly every access in a crossing
//! walk misses the TLB. In 2 MiB pages it is about 55,000 faults. On Linux with
//! transparent huge pages in `madvise` mode (Debian's default) this takes one
//! `madvise(MADV_HUGEPAGE)` per large block; elsewhere, or when the kernel declines, the
//! allocator is exactly the system's.

use std::alloc::{GlobalAlloc, Layout, System};

/// Blocks at least this large are advised (one huge page on x86-64 and most arm64).
const HUGE_PAGE: usize = 2 << 20;

/// The system allocator, with large blocks advised for transparent huge pages (see the
/// module doc).
#[derive(Clone, Copy, Debug, Default)]
pub struct HugePages;

// SAFETY: every method forwards to `System` with the caller's arguments unchanged, so the
// `GlobalAlloc` contract holds exactly as for `System`; `advise` only passes an advice
// for pages inside the block just returned and changes no byte of memory.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for HugePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged (see above).
        let p = unsafe { System.alloc(layout) };
        advise(p, layout.size());
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged (see above).
        let p = unsafe { System.alloc_zeroed(layout) };
        advise(p, layout.size());
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged (see above).
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded unchanged (see above).
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if new_size > layout.size() {
            advise(p, new_size);
        }
        p
    }
}

/// Advises the whole pages inside `[p, p + len)` for huge pages, if `len` is large.
#[inline]
fn advise(p: *mut u8, len: usize) {
    if len < HUGE_PAGE || p.is_null() {
        return;
    }
    #[cfg(target_os = "linux")]
    {
        const PAGE: usize = 4096;
        let start = (p as usize).div_ceil(PAGE) * PAGE;
        let end = (p as usize + len) / PAGE * PAGE;
        if end > start {
            // SAFETY: `[start, end)` lies inside the block the system allocator just
            // returned, and `MADV_HUGEPAGE` is only advice: it changes no contents and
            // fails harmlessly (ignored) where huge pages are unavailable.
            #[allow(unsafe_code)]
            unsafe {
                libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_of_every_size_hold_their_bytes() {
        let a = HugePages;
        for size in [1, 4095, HUGE_PAGE - 1, HUGE_PAGE, 3 * HUGE_PAGE + 17] {
            let layout = Layout::from_size_align(size, 64).expect("layout");
            // SAFETY: nonzero sizes; every pointer is checked, used within its size and
            // freed once with its layout.
            #[allow(unsafe_code)]
            unsafe {
                let z = a.alloc_zeroed(layout);
                assert!(!z.is_null());
                assert!(std::slice::from_raw_parts(z, size).iter().all(|&b| b == 0));
                let p = a.alloc(layout);
                assert!(!p.is_null());
                std::ptr::write_bytes(p, 0xa5, size);
                let q = a.realloc(p, layout, 2 * size);
                assert!(!q.is_null());
                assert!(std::slice::from_raw_parts(q, size).iter().all(|&b| b == 0xa5));
                a.dealloc(q, Layout::from_size_align(2 * size, 64).expect("layout"));
                a.dealloc(z, layout);
            }
        }
    }
}
