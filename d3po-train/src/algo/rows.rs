//! [`Rows`]: a batch of equal-width `f32` rows, stored row-major. Every
//! per-sample quantity of a rollout or a minibatch has this shape (network
//! inputs, actions, ω, reward vectors, values, advantages), so the learner
//! can say "the advantages of these rows" instead of computing offsets.

use std::ops::Range;

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rows {
    data: Vec<f32>,
    width: usize,
}

impl Rows {
    /// `rows` rows of `width` zeros.
    pub fn zeros(rows: usize, width: usize) -> Self {
        Self {
            data: vec![0.0; rows * width],
            width,
        }
    }

    /// Rows of `width` read from a row-major buffer (its length must be a
    /// multiple of `width`).
    pub fn from_flat(data: Vec<f32>, width: usize) -> Self {
        assert!(
            width > 0 && data.len().is_multiple_of(width),
            "{} values do not make rows of width {width}",
            data.len()
        );
        Self { data, width }
    }

    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.data.len().checked_div(self.width).unwrap_or(0)
    }

    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    pub fn row(&self, i: usize) -> &[f32] {
        &self.data[i * self.width..(i + 1) * self.width]
    }

    pub fn row_mut(&mut self, i: usize) -> &mut [f32] {
        &mut self.data[i * self.width..(i + 1) * self.width]
    }

    /// The consecutive rows `range`, as one row-major slice.
    pub fn block(&self, range: Range<usize>) -> &[f32] {
        &self.data[range.start * self.width..range.end * self.width]
    }

    pub fn block_mut(&mut self, range: Range<usize>) -> &mut [f32] {
        &mut self.data[range.start * self.width..range.end * self.width]
    }

    /// All rows, row-major.
    pub fn as_slice(&self) -> &[f32] {
        &self.data
    }

    pub fn as_mut_slice(&mut self) -> &mut [f32] {
        &mut self.data
    }

    pub fn iter(&self) -> std::slice::ChunksExact<'_, f32> {
        self.data.chunks_exact(self.width.max(1))
    }

    pub fn iter_mut(&mut self) -> std::slice::ChunksExactMut<'_, f32> {
        self.data.chunks_exact_mut(self.width.max(1))
    }

    /// Entry `j` of every row.
    pub fn column(&self, j: usize) -> impl Iterator<Item = f32> + '_ {
        self.iter().map(move |r| r[j])
    }

    /// Makes `self` the rows `idx` of `src`, in that order (reusing the buffer).
    pub fn gather(&mut self, src: &Rows, idx: &[usize]) {
        self.width = src.width;
        self.data.clear();
        for &k in idx {
            self.data.extend_from_slice(src.row(k));
        }
    }

    /// Appends one row (its length must be the width).
    pub fn push(&mut self, row: &[f32]) {
        assert_eq!(row.len(), self.width, "row of the wrong width");
        self.data.extend_from_slice(row);
    }

    /// Appends all rows of `other` (same width).
    pub fn extend(&mut self, other: &Rows) {
        assert_eq!(other.width, self.width, "rows of another width");
        self.data.extend_from_slice(&other.data);
    }

    /// Removes every row, keeping the width and the allocation.
    pub fn clear(&mut self) {
        self.data.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_blocks_columns_and_gathers_address_the_right_values() {
        let m = Rows::from_flat((0..12).map(|v| v as f32).collect(), 3);
        assert_eq!((m.len(), m.width()), (4, 3));
        assert_eq!(m.row(2), &[6.0, 7.0, 8.0]);
        assert_eq!(m.block(1..3), &[3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
        assert_eq!(m.column(1).collect::<Vec<_>>(), vec![1.0, 4.0, 7.0, 10.0]);
        let mut g = Rows::default();
        g.gather(&m, &[3, 0, 3]);
        assert_eq!(
            g.as_slice(),
            &[9.0, 10.0, 11.0, 0.0, 1.0, 2.0, 9.0, 10.0, 11.0]
        );
        assert_eq!(Rows::zeros(0, 5).len(), 0);
        assert_eq!(Rows::default().len(), 0);
    }
}
