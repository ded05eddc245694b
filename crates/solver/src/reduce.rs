//! Reductions whose result does not depend on the threads: the items are
//! cut into chunks of [`CHUNK`] consecutive indices, each chunk is folded
//! in index order (in parallel, one chunk per task), and the chunks'
//! results are combined in chunk order on one thread.
//!
//! A rayon `sum` or `reduce` of floating-point numbers adds in the order
//! its work stealing happened to split the range, so two runs of the same
//! scene differed in the last digits of their loads and energies. Here the
//! order of every addition is fixed by the item count alone: the same
//! inputs give the same bits on 1 thread or 16, run after run.
//!
//! The chunk size keeps the cost of the ordered tail negligible (one
//! partial per 1024 items, combined sequentially) while leaving enough
//! chunks for every thread on the smallest cases worth parallelising.

use rayon::prelude::*;

/// Items per chunk; fixed, so the grouping of additions never changes.
pub const CHUNK: usize = 1024;

/// Fold `items` with `op` from `zero` in a fixed order: within each chunk
/// of [`CHUNK`] items left to right, then the chunks left to right. `zero`
/// must be the identity of `op`.
pub fn ordered<I, T, F>(items: I, zero: T, op: F) -> T
where
    I: IndexedParallelIterator<Item = T>,
    T: Copy + Send + Sync,
    F: Fn(T, T) -> T + Send + Sync,
{
    let partial: Vec<T> = items.fold_chunks(CHUNK, || zero, &op).collect();
    partial.into_iter().fold(zero, op)
}

/// `sum_i f(i)` over `0..n` in the order of [`ordered`].
pub fn sum<F>(n: usize, f: F) -> f64
where
    F: Fn(usize) -> f64 + Send + Sync,
{
    ordered((0..n).into_par_iter().map(f), 0.0, |a, b| a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Terms whose sum depends strongly on the order of the additions.
    fn terms(n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let x = ((i as f64) * 0.618_033_988_749_895).fract();
                (x - 0.5) * 10f64.powi((i % 17) as i32 - 8)
            })
            .collect()
    }

    fn sequential_by_chunks(v: &[f64]) -> f64 {
        v.chunks(CHUNK)
            .map(|c| c.iter().fold(0.0, |a, b| a + b))
            .fold(0.0, |a, b| a + b)
    }

    #[test]
    fn same_bits_on_any_number_of_threads() {
        for n in [0, 1, CHUNK - 1, CHUNK, CHUNK + 1, 10 * CHUNK + 7, 100_003] {
            let v = terms(n);
            // The reference: the same grouping, computed on one thread
            // without rayon.
            let want = sequential_by_chunks(&v);
            for threads in [1, 2, 3, 8] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                for _ in 0..3 {
                    let got = pool.install(|| sum(n, |i| v[i]));
                    assert_eq!(got.to_bits(), want.to_bits(), "n = {n}, {threads} threads");
                }
            }
        }
    }

    #[test]
    fn ordered_combines_pairs_and_arrays() {
        let v = terms(5000);
        let got = ordered(
            (0..v.len())
                .into_par_iter()
                .map(|i| ([v[i], 1.0], [2.0 * v[i]; 3])),
            ([0.0; 2], [0.0; 3]),
            |a, b| {
                (
                    [a.0[0] + b.0[0], a.0[1] + b.0[1]],
                    [a.1[0] + b.1[0], a.1[1] + b.1[1], a.1[2] + b.1[2]],
                )
            },
        );
        let s = sequential_by_chunks(&v);
        assert_eq!(got.0, [s, 5000.0]);
        // 2 v_i is exact, so the doubled sum is exactly twice the sum.
        assert_eq!(got.1, [2.0 * s; 3]);
    }
}
