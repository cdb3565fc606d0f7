//! One file per MPC constraint. Each appends its rows of `A x + s = b` (Clarabel's form) for one
//! foot at one node to a `Triplets` list and knows how to check a solution against itself.

pub mod ankle_torque;
pub mod cop;
pub mod friction_cone;
pub mod zero_wrench;

/// Sparse matrix entries in triplet form (row, column, value). Explicit zeros are kept, so a
/// matrix assembled twice from the same code has the same sparsity pattern.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Triplets {
    /// Row indices.
    pub rows: Vec<usize>,
    /// Column indices.
    pub cols: Vec<usize>,
    /// Values.
    pub vals: Vec<f64>,
}

impl Triplets {
    /// Appends one entry.
    pub fn push(&mut self, row: usize, col: usize, val: f64) {
        self.rows.push(row);
        self.cols.push(col);
        self.vals.push(val);
    }
}
