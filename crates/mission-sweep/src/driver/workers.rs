//! The worker loop: a queue of chunks shared by the pool's threads, each
//! worker running its chunks' samples in index order and writing each chunk
//! atomically; the first error stops every worker.

use std::ops::ControlFlow;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

use super::{Progress, SweepSettings};
use crate::design::Sampler;
use crate::error::SweepError;
use crate::store::{SampleRow, chunk_file_name, chunk_range, write_chunk_atomic};
use crate::{RunnerFactory, SampleRunner, SampleSpec};

/// Most samples a worker hands its runner at once
/// ([`SampleRunner::run_batch`]; a chunk of the default 1,024 goes whole):
/// the more, the smaller the share of a batch's end, where the
/// simulator's lanes empty. An interrupt or another worker's failure
/// stops a batch as its next sample ends.
const BATCH_SAMPLES: usize = 4096;

/// What this session's workers did.
pub(super) struct Tally {
    /// Chunk files written.
    pub(super) written: u64,
    /// Samples run (in the chunks written).
    pub(super) samples_run: u64,
}

/// The chunks left to run, shared by the workers: a cursor into `todo`, the
/// stop flag, the tallies and the first error.
pub(super) struct WorkQueue<'a> {
    /// The chunks to run, in order.
    todo: &'a [u64],
    /// Index in `todo` of the next chunk to hand out.
    next: AtomicUsize,
    /// Set on the first error: workers stop at the next sample.
    stop: AtomicBool,
    /// Chunk files written.
    written: AtomicU64,
    /// Samples in the chunk files written.
    samples_run: AtomicU64,
    /// The first error a worker met.
    first_error: Mutex<Option<SweepError>>,
}

impl<'a> WorkQueue<'a> {
    /// A queue handing out `todo` in order.
    pub(super) fn new(todo: &'a [u64]) -> Self {
        Self {
            todo,
            next: AtomicUsize::new(0),
            stop: AtomicBool::new(false),
            written: AtomicU64::new(0),
            samples_run: AtomicU64::new(0),
            first_error: Mutex::new(None),
        }
    }

    /// Whether a worker has failed and every worker should stop.
    fn stopped(&self, order: Ordering) -> bool {
        self.stop.load(order)
    }

    /// The next chunk to run, or `None` when every chunk has been handed out.
    fn take(&self) -> Option<u64> {
        let k = self.next.fetch_add(1, Ordering::SeqCst);
        self.todo.get(k).copied()
    }

    /// Records that a chunk of `samples` samples was written.
    fn record_written(&self, samples: u64) {
        self.written.fetch_add(1, Ordering::SeqCst);
        self.samples_run.fetch_add(samples, Ordering::SeqCst);
    }

    /// Stops every worker and keeps `e` if it is the first error.
    fn fail(&self, e: SweepError) {
        self.stop.store(true, Ordering::SeqCst);
        if let Ok(mut slot) = self.first_error.lock()
            && slot.is_none()
        {
            *slot = Some(e);
        }
    }

    /// The tallies and the first error, once every worker has returned.
    pub(super) fn finish(self) -> (Tally, Option<SweepError>) {
        let tally = Tally {
            written: self.written.load(Ordering::SeqCst),
            samples_run: self.samples_run.load(Ordering::SeqCst),
        };
        (tally, self.first_error.into_inner().ok().flatten())
    }
}

/// How a worker's run of one chunk ended.
enum ChunkEnd {
    /// Every sample of the chunk ran: the chunk is ready to write.
    Complete,
    /// Another worker failed: the chunk is abandoned.
    Stopped,
}

/// What every worker needs to run and write chunks of the sweep.
pub(super) struct SweepJob<'a, F> {
    /// The sweep's settings.
    pub(super) settings: &'a SweepSettings,
    /// The checked design that draws `(P_A, eps)`.
    pub(super) sampler: &'a Sampler,
    /// Builds each worker's runner.
    pub(super) factory: &'a F,
    /// Where chunk files go.
    pub(super) chunks_dir: &'a Path,
    /// The sweep's id, written into each chunk file.
    pub(super) sweep_id: &'a str,
    /// Told of every sample run.
    pub(super) progress: &'a dyn Progress,
}

impl<F: RunnerFactory> SweepJob<'_, F> {
    /// One worker: builds a runner, then runs and writes chunks from `queue`
    /// until it is empty or a worker fails (its error goes to `queue`).
    pub(super) fn run_worker(&self, queue: &WorkQueue<'_>) {
        let mut runner = match self.factory.build() {
            Ok(r) => r,
            Err(source) => {
                return queue.fail(SweepError::Runner {
                    sample: None,
                    source,
                });
            }
        };
        let chunk_capacity = usize::try_from(self.settings.chunk_size)
            .unwrap_or(0)
            .min(1 << 20);
        let mut rows: Vec<SampleRow> = Vec::with_capacity(chunk_capacity);
        while !queue.stopped(Ordering::SeqCst) {
            let Some(chunk) = queue.take() else { break };
            match self.run_chunk(&mut runner, chunk, &mut rows, queue) {
                Ok(ChunkEnd::Complete) => {}
                Ok(ChunkEnd::Stopped) => return,
                Err(e) => return queue.fail(e),
            }
            let path = self.chunks_dir.join(chunk_file_name(chunk));
            if let Err(e) = write_chunk_atomic(&path, &rows, self.sweep_id, chunk) {
                return queue.fail(e);
            }
            queue.record_written(rows.len() as u64);
        }
    }

    /// Runs the samples of `chunk` into `rows` (cleared first) in index
    /// order, [`BATCH_SAMPLES`] at a time through
    /// [`SampleRunner::run_batch`], telling the progress of each; stops
    /// early when `queue` says another worker failed.
    fn run_chunk(
        &self,
        runner: &mut F::Runner,
        chunk: u64,
        rows: &mut Vec<SampleRow>,
        queue: &WorkQueue<'_>,
    ) -> Result<ChunkEnd, SweepError> {
        let settings = self.settings;
        rows.clear();
        let specs: Vec<SampleSpec> = chunk_range(chunk, settings.chunk_size, settings.samples)
            .map(|index| {
                let (p_a, eps_s) = self.sampler.draw(settings.master_seed, index);
                SampleSpec {
                    index,
                    p_a,
                    eps_s,
                    master_seed: settings.master_seed,
                }
            })
            .collect();
        let mut results = Vec::with_capacity(specs.len().min(BATCH_SAMPLES));
        for batch in specs.chunks(BATCH_SAMPLES) {
            results.clear();
            let mut ended = || {
                self.progress.advance(1);
                if self.progress.cancelled() || queue.stopped(Ordering::Relaxed) {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            };
            runner
                .run_batch(batch, &mut results, &mut ended)
                .map_err(|(k, source)| SweepError::Runner {
                    sample: Some(batch[k].index),
                    source,
                })?;
            if self.progress.cancelled() {
                queue.fail(SweepError::Interrupted);
                return Ok(ChunkEnd::Stopped);
            }
            if queue.stopped(Ordering::Relaxed) {
                return Ok(ChunkEnd::Stopped);
            }
            if let Some(missing) = batch.get(results.len()) {
                return Err(SweepError::Runner {
                    sample: Some(missing.index),
                    source: "the runner gave no outcome for this sample".into(),
                });
            }
            let flown = batch.iter().zip(&results);
            rows.extend(flown.map(|(&spec, &result)| SampleRow { spec, result }));
        }
        Ok(ChunkEnd::Complete)
    }
}
