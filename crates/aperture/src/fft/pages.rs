//! Transparent huge pages for the large buffers of the FFT pipelines.
//!
//! A 2048² grid in `f64` is 32 MiB. Fresh memory of that size comes from
//! the kernel untouched, and its first write faults it in one page at a
//! time: with 4 KiB pages that is 8,192 faults (each zeroing its page) per
//! buffer, and the strided passes of the real 2D FFT (one column of the
//! transposed half spectrum gathered from every row) touch a new 4 KiB page
//! on almost every read, more pages than the TLB holds. Linux backs memory
//! with 2 MiB pages on request (`madvise(MADV_HUGEPAGE)`, "transparent huge
//! pages", kernel documentation `admin-guide/mm/transhuge`); on hosts whose
//! THP mode is `madvise` (the default of many distributions) nothing else
//! gets them. NumPy's data allocator asks for them on every array of 4 MiB
//! or more, so the Python peers of our benchmarks have them too.
//!
//! [`advise_huge_pages`] asks for them on the 2 MiB-aligned interior of a
//! vector's allocation. It changes no value: the advice only chooses the
//! page size the kernel backs the memory with. Elsewhere than Linux it does
//! nothing.

/// Smallest allocation worth advising (4 MiB, NumPy's threshold): below it
/// the aligned interior is at most one huge page.
pub(crate) const HUGE_MIN_BYTES: usize = 4 << 20;

/// The huge page size on x86-64 and most aarch64 kernels (2 MiB).
const HUGE_PAGE_BYTES: usize = 2 << 20;

#[cfg(target_os = "linux")]
mod sys {
    use std::ffi::{c_int, c_void};

    /// `MADV_HUGEPAGE` of `<asm-generic/mman-common.h>` (14 on every Linux
    /// architecture).
    pub(super) const MADV_HUGEPAGE: c_int = 14;

    extern "C" {
        /// The C library's `madvise(2)`.
        pub(super) fn madvise(addr: *mut c_void, len: usize, advice: c_int) -> c_int;
    }
}

/// The 2 MiB-aligned byte range `[start, end)` inside `[addr, addr + bytes)`,
/// or `None` when it holds no whole huge page.
fn aligned_interior(addr: usize, bytes: usize) -> Option<(usize, usize)> {
    let start = addr.checked_add(HUGE_PAGE_BYTES - 1)? / HUGE_PAGE_BYTES * HUGE_PAGE_BYTES;
    let end = addr.checked_add(bytes)? / HUGE_PAGE_BYTES * HUGE_PAGE_BYTES;
    (end > start).then_some((start, end))
}

/// Asks the kernel to back the allocation of `v` (its whole capacity) with
/// transparent huge pages, when it is at least [`HUGE_MIN_BYTES`]. Call it
/// before the memory is first written (right after `Vec::with_capacity`,
/// or after `vec![0.0; n]`, whose zeroed allocation is not written by the
/// allocator): pages already faulted in keep their size. A refusal by the
/// kernel (THP disabled, an old kernel) is ignored: the memory is then
/// ordinary, as before.
pub(crate) fn advise_huge_pages<T>(v: &Vec<T>) {
    let bytes = v.capacity() * std::mem::size_of::<T>();
    if bytes < HUGE_MIN_BYTES {
        return;
    }
    let Some((start, end)) = aligned_interior(v.as_ptr() as usize, bytes) else {
        return;
    };
    #[cfg(target_os = "linux")]
    // SAFETY: `[start, end)` lies inside the live allocation of `v` (which
    // the borrow keeps alive) and is page-aligned; MADV_HUGEPAGE only sets
    // a flag on the mapping and changes no byte of it.
    unsafe {
        sys::madvise(
            start as *mut std::ffi::c_void,
            end - start,
            sys::MADV_HUGEPAGE,
        );
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (start, end);
}

/// `len` zeros in an allocation advised for huge pages (see
/// [`advise_huge_pages`]); the same vector as `vec![0.0; len]`.
pub(crate) fn zeros_huge(len: usize) -> Vec<f64> {
    let v = vec![0.0; len];
    advise_huge_pages(&v);
    v
}

/// glibc's largest dynamic mmap threshold (`DEFAULT_MMAP_THRESHOLD_MAX`,
/// 32 MiB on 64-bit, `mallopt(3)`): allocations this large always come
/// fresh from the kernel, so every call faults their pages in again; smaller
/// ones are served from the heap's recycled memory after the first free.
pub(crate) const FRESH_MAP_BYTES: usize = 32 << 20;

/// `len` zeros for a large result made on every call (a through-focus
/// stack): advised for huge pages when at least [`FRESH_MAP_BYTES`], plain
/// `vec![0.0; len]` below it, where the recycled heap memory has no faults
/// to save (advising a 1024² PSF measured slower, session 18).
pub(crate) fn zeros_fresh(len: usize) -> Vec<f64> {
    if len.saturating_mul(std::mem::size_of::<f64>()) >= FRESH_MAP_BYTES {
        zeros_huge(len)
    } else {
        vec![0.0; len]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aligned_interior_holds_only_whole_huge_pages() {
        let h = HUGE_PAGE_BYTES;
        assert_eq!(aligned_interior(0, 2 * h), Some((0, 2 * h)));
        assert_eq!(aligned_interior(16, 2 * h), Some((h, 2 * h)));
        assert_eq!(aligned_interior(16, 2 * h + 16), Some((h, 2 * h)));
        assert_eq!(aligned_interior(16, h), None);
        assert_eq!(aligned_interior(usize::MAX - 8, 4 * h), None);
    }

    #[test]
    fn advised_buffers_keep_their_values() {
        // large enough to be advised, and a small one that is not
        for len in [(HUGE_MIN_BYTES / 8) * 3 + 5, 100] {
            let z = zeros_huge(len);
            assert_eq!(z.len(), len);
            assert!(z.iter().all(|v| v.to_bits() == 0));
            // below and above the fresh-mapping size
            for want in [len, FRESH_MAP_BYTES / 8 + len] {
                let fresh = zeros_fresh(want);
                assert_eq!(fresh.len(), want);
                assert!(fresh.iter().all(|v| v.to_bits() == 0));
            }
            let mut w: Vec<u64> = Vec::with_capacity(len);
            advise_huge_pages(&w);
            w.extend((0..len as u64).map(|k| k.wrapping_mul(0x9E37_79B9_7F4A_7C15)));
            assert!(w
                .iter()
                .enumerate()
                .all(|(k, v)| *v == (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)));
        }
    }
}
