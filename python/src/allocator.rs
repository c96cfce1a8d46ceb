//! The extension's allocator: jemalloc, configured for many large, short-lived
//! buffers (see the note in Cargo.toml).
//!
//! Each call returns new arrays of megabytes and works in buffers of tens of
//! megabytes. The system malloc serves blocks that size with fresh pages and
//! returns them to the kernel on free, so every call paid for its memory again
//! in page faults: a 512-sample PSF made ~8700 minor faults per call and took
//! 37–48 ms from Python against 3 ms in the warm Rust bench. Here freed pages
//! are kept for reuse: `oversize_threshold:0` keeps large blocks in the
//! ordinary arenas (instead of the huge arena, which purges at once), dirty
//! pages decay to "muzzy" over jemalloc's default 10 s (`MADV_FREE`: the
//! kernel may still reclaim them under memory pressure) and muzzy pages are
//! not purged further (`muzzy_decay_ms:-1`), so reusing them costs no fault;
//! and `thp:always` asks the kernel for transparent huge pages on jemalloc's
//! memory (`madvise(MADV_HUGEPAGE)`; on machines whose THP mode is
//! `madvise`, the default of many distributions, nothing else gets them), so
//! touching fresh memory costs one fault per 2 MiB instead of per 4 KiB.
//! Measured on 2 loaded cores (load 4.7), faults per call: W1 (512-sample PSF)
//! 8712 → 2562 with the first two settings → 0 with all three, 35 → 18 ms;
//! W2 (41-plane through focus, 86 MB stack returned) 29381 → 2.
//! `_RJEM_MALLOC_CONF` in the environment overrides these settings.

/// jemalloc as the global allocator of the extension's Rust code.
#[global_allocator]
static ALLOCATOR: tikv_jemallocator::Jemalloc = tikv_jemallocator::Jemalloc;

/// A C string pointer that jemalloc reads once at start-up.
#[repr(transparent)]
pub struct MallocConf(*const std::ffi::c_char);

// SAFETY: the pointer is to a 'static, immutable C string literal.
unsafe impl Sync for MallocConf {}

/// The configuration jemalloc reads at start-up (`malloc_conf`, with the
/// `_rjem_` prefix of the embedded build).
#[export_name = "_rjem_malloc_conf"]
pub static MALLOC_CONF: MallocConf =
    MallocConf(c"oversize_threshold:0,muzzy_decay_ms:-1,thp:always".as_ptr());
