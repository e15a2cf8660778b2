//! The thread split: the batch is cut into contiguous ranges of whole blocks ([`Chunk`]s), one
//! per worker, by halving (`rayon::join`), so each worker's data is one `split_at_mut` away and
//! no two workers touch the same block, stream or output row.

use super::dispatch::step_chunk;
use super::kernel::Kernel;
use super::output::{Dims, StepBuffers};
use crate::layout::{blocks_for, BLOCK, BLOCK_LEN};
use crate::model::Dynamics;
use crate::rng::Stream;

/// The slices of a contiguous range of environments (whole blocks, the last possibly partly
/// used): everything one worker needs besides the shared [`Kernel`]. Indices inside a chunk are
/// local (environment 0 is the chunk's first).
pub(crate) struct Chunk<'a> {
    /// The blocks' fields (`blocks * BLOCK_LEN` values).
    pub data: &'a mut [f64],
    /// One random stream per lane.
    pub rngs: &'a mut [Stream],
    /// Pump commands, `envs x tanks`.
    pub actions: &'a [f64],
    /// Which environments advance (`None`: all).
    pub active: Option<&'a [bool]>,
    /// Which environments start a new episode instead of stepping (`None`: none).
    pub reset: Option<&'a [bool]>,
    pub out: StepBuffers<'a>,
    /// Environments in the chunk.
    pub envs: usize,
}

impl<'a> Chunk<'a> {
    /// The first `blocks` blocks and the rest.
    fn split_at_block(self, blocks: usize, dims: Dims) -> (Chunk<'a>, Chunk<'a>) {
        let envs = blocks * BLOCK;
        let (d0, d1) = self.data.split_at_mut(blocks * BLOCK_LEN);
        let (r0, r1) = self.rngs.split_at_mut(envs);
        let (a0, a1) = self.actions.split_at(envs * dims.tanks);
        let (o0, o1) = self.out.split_at(envs, dims);
        let split_mask = |mask: Option<&'a [bool]>| match mask {
            Some(m) => {
                let (m0, m1) = m.split_at(envs);
                (Some(m0), Some(m1))
            }
            None => (None, None),
        };
        let (m0, m1) = split_mask(self.active);
        let (z0, z1) = split_mask(self.reset);
        (
            Chunk {
                data: d0,
                rngs: r0,
                actions: a0,
                active: m0,
                reset: z0,
                out: o0,
                envs,
            },
            Chunk {
                data: d1,
                rngs: r1,
                actions: a1,
                active: m1,
                reset: z1,
                out: o1,
                envs: self.envs - envs,
            },
        )
    }
}

/// Parts per thread: more parts than threads let rayon's work stealing even out a worker that
/// runs slower (a core shared with other jobs, a frequency step), where equal halves would wait
/// for it. Each part is still whole blocks, and the results do not depend on the split.
const PARTS_PER_THREAD: usize = 8;

/// Step a whole batch: on the calling thread, or split over the pool's threads.
pub(crate) fn run<D: Dynamics>(k: &Kernel<'_, D>, pool: Option<&rayon::ThreadPool>, threads: usize, chunk: Chunk<'_>) {
    match pool {
        Some(pool) if blocks_for(chunk.envs) > 1 => pool.install(|| split(k, threads * PARTS_PER_THREAD, chunk)),
        _ => step_chunk(k, chunk),
    }
}

/// Halve the chunk (in whole blocks, in proportion to the parts) until one part is left.
fn split<D: Dynamics>(k: &Kernel<'_, D>, parts: usize, chunk: Chunk<'_>) {
    let blocks = blocks_for(chunk.envs);
    if parts <= 1 || blocks <= 1 {
        return step_chunk(k, chunk);
    }
    let left_parts = parts / 2;
    let left_blocks = (blocks * left_parts / parts).max(1);
    let (left, right) = chunk.split_at_block(left_blocks, k.dims);
    rayon::join(|| split(k, left_parts, left), || split(k, parts - left_parts, right));
}
