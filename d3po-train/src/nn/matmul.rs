//! The three products backpropagation through a dense layer needs, on
//! row-major slices (faer views them without copying).
//!
//! Each one ends with [`clear_upper_vector_state`]: see there why.

use super::simd::clear_upper_vector_state;
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

/// `y = x · w` with x `[rows × k]`, w `[k × n]` (input-major weights), y `[rows × n]`.
pub(crate) fn forward(x: &[f32], w: &[f32], y: &mut [f32], rows: usize, k: usize, n: usize) {
    let x = MatRef::from_row_major_slice(x, rows, k);
    let w = MatRef::from_row_major_slice(w, k, n);
    let y = MatMut::from_row_major_slice_mut(y, rows, n);
    matmul(y, Accum::Replace, x, w, 1.0f32, Par::Seq);
    clear_upper_vector_state();
}

/// `dw += xᵀ · dy`: the weight gradient, accumulated (several backward passes
/// may share one gradient buffer).
pub(crate) fn weight_grad(x: &[f32], dy: &[f32], dw: &mut [f32], rows: usize, k: usize, n: usize) {
    let x = MatRef::from_row_major_slice(x, rows, k);
    let dy = MatRef::from_row_major_slice(dy, rows, n);
    let dw = MatMut::from_row_major_slice_mut(dw, k, n);
    matmul(dw, Accum::Add, x.transpose(), dy, 1.0f32, Par::Seq);
    clear_upper_vector_state();
}

/// `dx = dy · wᵀ`: the gradient with respect to the layer's input.
pub(crate) fn input_grad(dy: &[f32], w: &[f32], dx: &mut [f32], rows: usize, k: usize, n: usize) {
    let dy = MatRef::from_row_major_slice(dy, rows, n);
    let w = MatRef::from_row_major_slice(w, k, n);
    let dx = MatMut::from_row_major_slice_mut(dx, rows, k);
    matmul(dx, Accum::Replace, dy, w.transpose(), 1.0f32, Par::Seq);
    clear_upper_vector_state();
}
