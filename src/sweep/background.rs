//! A sweep running behind the window: its own threads (named `sweep-N`),
//! cancellable, publishing each finished chunk's points for the panel's map.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::sweep::{Point, Row, Shard, Sweep, run_cells};

/// What the panel shows of a running or finished sweep.
#[derive(Clone, Debug, Default)]
pub struct JobView {
    /// The finished cells' points, by cell number.
    pub points: Vec<Option<Point>>,
    /// The finished cells' rows (for the hover text), by cell number.
    pub rows: Vec<Option<Row>>,
    /// Cells done.
    pub done: usize,
    /// Wall time so far (or in all, once finished).
    pub wall: Duration,
    /// Finished (all cells, or cancelled).
    pub finished: bool,
    /// Stopped by Cancel.
    pub cancelled: bool,
    /// Why it failed, if it did.
    pub error: Option<String>,
}

/// A sweep on its own threads, or one read from a directory.
pub struct SweepJob {
    /// The sweep (its axes, scenario and metric).
    pub sweep: Arc<Sweep>,
    /// The directory it was read from (a sweep running elsewhere: a cluster's).
    pub source: Option<std::path::PathBuf>,
    stop: Arc<AtomicBool>,
    view: Arc<Mutex<JobView>>,
}

impl std::fmt::Debug for SweepJob {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SweepJob")
            .field("cells", &self.sweep.cell_count())
            .finish_non_exhaustive()
    }
}

impl SweepJob {
    fn new(sweep: Sweep) -> Self {
        let cells = sweep.cell_count();
        Self {
            sweep: Arc::new(sweep),
            source: None,
            stop: Arc::new(AtomicBool::new(false)),
            view: Arc::new(Mutex::new(JobView {
                points: vec![None; cells],
                rows: vec![None; cells],
                ..JobView::default()
            })),
        }
    }

    /// Starts `sweep` on `jobs` worker threads; `waker` runs after each chunk
    /// (the window asks for a repaint).
    pub fn start(
        sweep: Sweep,
        jobs: usize,
        waker: Box<dyn Fn() + Send>,
    ) -> std::io::Result<Arc<Self>> {
        let job = Arc::new(Self::new(sweep));
        let worker = job.clone();
        std::thread::Builder::new()
            .name("sweep".to_owned())
            .spawn(move || {
                worker.run(jobs, &*waker);
            })?;
        Ok(job)
    }

    /// The sweep in `dir` (planned, sharded, a shard's or merged) with the
    /// cells its files hold so far; nothing runs.
    pub fn read_dir(dir: &std::path::Path) -> Result<Arc<Self>, crate::sweep::SweepError> {
        let sweep = crate::sweep::shard_dir::sweep_of(dir)?;
        if sweep.axes.len() > 2 {
            return Err(crate::sweep::SweepError::Options(format!(
                "{}: a sweep of {} axes; the map draws one or two",
                dir.display(),
                sweep.axes.len()
            )));
        }
        let points = crate::sweep::points_in(dir, &sweep)?;
        let mut job = Self::new(sweep);
        job.source = Some(dir.to_owned());
        if let Ok(mut view) = job.view.lock() {
            view.done = points.len();
            for point in points {
                if let Some(slot) = view.points.get_mut(point.cell) {
                    *slot = Some(point);
                }
            }
            view.finished = true;
            view.cancelled = view.done < job.sweep.cell_count();
        }
        job.stop.store(true, Ordering::Relaxed);
        Ok(Arc::new(job))
    }

    /// Runs `sweep` on this thread to its end (tests, and the panel's
    /// snapshots of a finished sweep).
    pub fn run_here(sweep: Sweep, jobs: usize) -> Arc<Self> {
        let job = Arc::new(Self::new(sweep));
        job.run(jobs, &|| {});
        job
    }

    fn run(&self, jobs: usize, waker: &dyn Fn()) {
        let started = Instant::now();
        let cells: Vec<usize> = self.sweep.cells_of(Shard::ALL).collect();
        let result = run_cells(
            &self.sweep,
            &cells,
            jobs,
            &self.stop,
            &|_, _| waker(),
            &|row| {
                if let Ok(mut view) = self.view.lock() {
                    if let Some(slot) = view.points.get_mut(row.cell) {
                        *slot = Some(Point::of(row));
                    }
                    if let Some(slot) = view.rows.get_mut(row.cell) {
                        *slot = Some(row.clone());
                    }
                    view.done += 1;
                    view.wall = started.elapsed();
                }
                Ok(())
            },
        );
        if let Ok(mut view) = self.view.lock() {
            view.finished = true;
            view.cancelled = self.stop.load(Ordering::Relaxed);
            view.wall = started.elapsed();
            if let Err(error) = result {
                view.error = Some(error.to_string());
            }
        }
        waker();
    }

    /// Stops: no further cell starts (those running finish).
    pub fn cancel(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    /// A copy of what the panel shows.
    pub fn view(&self) -> JobView {
        self.view
            .lock()
            .map(|view| view.clone())
            .unwrap_or_default()
    }

    /// Reads what the panel shows without copying it.
    pub fn with_view<R>(&self, read: impl FnOnce(&JobView) -> R) -> Option<R> {
        self.view.lock().ok().map(|view| read(&view))
    }
}
