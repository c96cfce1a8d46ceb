//! The process-wide pools of large complex work buffers of the real FFT
//! pipelines ([`super::real2`]'s module doc says how they are used): one
//! pool per precision, buffers handed out as [`WorkBuf`] and returned on
//! drop, new ones advised for huge pages before their first write.

use super::Real;
use num_complex::Complex;
use std::sync::{Mutex, OnceLock};

/// Most bytes the buffer pool keeps between calls (256 MiB).
pub const POOL_LIMIT_BYTES: usize = 256 << 20;

/// Smallest buffer the pool keeps (1 MiB); smaller ones are left to the allocator.
pub const POOL_MIN_BYTES: usize = 1 << 20;

/// A precision of the real pipelines: [`Real`] with a buffer pool of its own.
pub trait Pooled: Real {
    /// The process-wide pool of complex work buffers of this precision.
    fn pool() -> &'static Mutex<Vec<Vec<Complex<Self>>>>;
}

impl Pooled for f64 {
    fn pool() -> &'static Mutex<Vec<Vec<Complex<f64>>>> {
        static POOL: OnceLock<Mutex<Vec<Vec<Complex<f64>>>>> = OnceLock::new();
        POOL.get_or_init(|| Mutex::new(Vec::new()))
    }
}

impl Pooled for f32 {
    fn pool() -> &'static Mutex<Vec<Vec<Complex<f32>>>> {
        static POOL: OnceLock<Mutex<Vec<Vec<Complex<f32>>>>> = OnceLock::new();
        POOL.get_or_init(|| Mutex::new(Vec::new()))
    }
}

fn pool<T: Pooled>() -> &'static Mutex<Vec<Vec<Complex<T>>>> {
    T::pool()
}

fn bytes_of<T>(v: &Vec<Complex<T>>) -> usize {
    v.capacity() * std::mem::size_of::<Complex<T>>()
}

/// Frees the work buffers kept by the pools (see the module doc).
pub fn release_buffers() {
    pool::<f64>()
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .clear();
    pool::<f32>()
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .clear();
}

/// A complex work buffer of `len` elements whose contents are unspecified
/// (the caller overwrites them): the smallest pooled buffer that fits, or
/// a new one.
fn take_buffer<T: Pooled>(len: usize) -> Vec<Complex<T>> {
    let found = {
        let mut pool = pool::<T>().lock().unwrap_or_else(|e| e.into_inner());
        let best = pool
            .iter()
            .enumerate()
            .filter(|(_, b)| b.capacity() >= len)
            .min_by_key(|(_, b)| b.capacity())
            .map(|(i, _)| i);
        best.map(|i| pool.swap_remove(i))
    };
    match found {
        Some(mut b) => {
            b.resize(len, Complex::default());
            b
        }
        None => {
            // fresh memory: huge pages before the first write (see `pages`)
            let mut b = Vec::with_capacity(len);
            super::pages::advise_huge_pages(&b);
            b.resize(len, Complex::default());
            b
        }
    }
}

/// Gives a buffer back to the pool (or drops it: small, or over the limit).
fn return_buffer<T: Pooled>(buf: Vec<Complex<T>>) {
    if bytes_of(&buf) < POOL_MIN_BYTES {
        return;
    }
    let mut pool = pool::<T>().lock().unwrap_or_else(|e| e.into_inner());
    let mut total: usize = pool.iter().map(bytes_of).sum::<usize>() + bytes_of(&buf);
    // make room by dropping the smallest buffers first
    while total > POOL_LIMIT_BYTES && !pool.is_empty() {
        let i = (0..pool.len())
            .min_by_key(|&i| pool[i].capacity())
            .unwrap_or(0);
        total -= bytes_of(&pool[i]);
        pool.swap_remove(i);
    }
    if total <= POOL_LIMIT_BYTES {
        pool.push(buf);
    }
}

/// A pooled complex work buffer (see the module doc); derefs to a slice.
pub struct WorkBuf<T: Pooled = f64>(pub(crate) Vec<Complex<T>>);

impl<T: Pooled> WorkBuf<T> {
    /// `len` elements of unspecified contents.
    pub(crate) fn uninit(len: usize) -> Self {
        WorkBuf(take_buffer(len))
    }

    /// `len` zeros.
    pub(crate) fn zeroed(len: usize) -> Self {
        let mut b = take_buffer(len);
        b.fill(Complex::default());
        WorkBuf(b)
    }

    /// The buffer as an owned vector, taken out of the pool for good (for
    /// spectra an operator keeps for its lifetime).
    pub fn into_vec(mut self) -> Vec<Complex<T>> {
        std::mem::take(&mut self.0)
    }
}

impl<T: Pooled> std::ops::Deref for WorkBuf<T> {
    type Target = [Complex<T>];
    fn deref(&self) -> &[Complex<T>] {
        &self.0
    }
}

impl<T: Pooled> std::ops::DerefMut for WorkBuf<T> {
    fn deref_mut(&mut self) -> &mut [Complex<T>] {
        &mut self.0
    }
}

impl<T: Pooled> Drop for WorkBuf<T> {
    fn drop(&mut self) {
        return_buffer(std::mem::take(&mut self.0));
    }
}
