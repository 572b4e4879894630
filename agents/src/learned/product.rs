//! Matrix products into buffers the caller owns, for the hand-written MLP passes of
//! [`super::dense`].
//!
//! candle's `matmul` allocates its result and its backward materialises every gradient (and
//! adds it to a zeroed accumulator); the update of the paper's MLPs spent a quarter of its time
//! in those passes. Here a product is written (or added) straight into a preallocated buffer by
//! the same `gemm` kernel candle calls, with the same thread setting, so a product's rounding
//! does not depend on the thread count (the kernel splits rows and columns among threads, never
//! the inner sum). This is the crate's one `unsafe` block: every view is bounds-checked first.

use candle_core::{Result, bail};

/// A strided matrix over a slice: element `(r, c)` is `values[r·row_stride + c·col_stride]`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct View<'a> {
    values: &'a [f32],
    rows: usize,
    cols: usize,
    row_stride: usize,
    col_stride: usize,
}

impl<'a> View<'a> {
    /// A row-major `[rows, cols]` matrix.
    pub fn rows(values: &'a [f32], rows: usize, cols: usize) -> View<'a> {
        View {
            values,
            rows,
            cols,
            row_stride: cols,
            col_stride: 1,
        }
    }

    /// Columns `start..start + width` of a row-major matrix whose rows are `stride` wide.
    pub fn columns(
        values: &'a [f32],
        rows: usize,
        stride: usize,
        start: usize,
        width: usize,
    ) -> View<'a> {
        View {
            values: values.get(start..).unwrap_or(&[]),
            rows,
            cols: width,
            row_stride: stride,
            col_stride: 1,
        }
    }

    /// The transpose (no copy).
    pub fn t(self) -> View<'a> {
        View {
            rows: self.cols,
            cols: self.rows,
            row_stride: self.col_stride,
            col_stride: self.row_stride,
            ..self
        }
    }

    /// Whether every element lies inside the slice.
    fn fits(&self) -> bool {
        if self.rows == 0 || self.cols == 0 {
            return true;
        }
        let last = (self.rows - 1) * self.row_stride + (self.cols - 1) * self.col_stride;
        last < self.values.len()
    }
}

/// `dst ← a·b` (or `dst ← dst + a·b` when `accumulate`), `dst` row-major `[a.rows, b.cols]`,
/// on candle's threads.
pub(crate) fn product_into(
    dst: &mut [f32],
    a: View<'_>,
    b: View<'_>,
    accumulate: bool,
) -> Result<()> {
    let parallelism = match candle_core::utils::get_num_threads() {
        0 | 1 => gemm::Parallelism::None,
        n => gemm::Parallelism::Rayon(n),
    };
    product_into_with(dst, a, b, accumulate, parallelism)
}

/// [`product_into`] on the calling thread alone (where the callers already keep every core
/// busy: gemm's own threads would only wait for them), the same rounding.
pub(crate) fn product_into_here(dst: &mut [f32], a: View<'_>, b: View<'_>) -> Result<()> {
    product_into_with(dst, a, b, false, gemm::Parallelism::None)
}

fn product_into_with(
    dst: &mut [f32],
    a: View<'_>,
    b: View<'_>,
    accumulate: bool,
    parallelism: gemm::Parallelism,
) -> Result<()> {
    let (m, k, n) = (a.rows, a.cols, b.cols);
    if b.rows != k {
        bail!("product: [{m}, {k}] by [{}, {n}]", b.rows);
    }
    if dst.len() != m * n {
        bail!("product: {} values for a [{m}, {n}] result", dst.len());
    }
    if !a.fits() || !b.fits() {
        bail!("product: a view reaches beyond its values");
    }
    if m == 0 || n == 0 {
        return Ok(());
    }
    if k == 0 {
        if !accumulate {
            dst.fill(0.0);
        }
        return Ok(());
    }
    let stride = |s: usize| s as isize;
    // SAFETY: `dst` holds exactly m·n values written with strides (n, 1); `fits` checked that
    // every element of `a` ([m, k]) and `b` ([k, n]) at its strides lies inside its slice; the
    // three do not alias (one is `&mut`).
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            stride(n),
            accumulate,
            a.values.as_ptr(),
            stride(a.col_stride),
            stride(a.row_stride),
            b.values.as_ptr(),
            stride(b.col_stride),
            stride(b.row_stride),
            1.0,
            1.0,
            false,
            false,
            false,
            parallelism,
        );
    }
    Ok(())
}
