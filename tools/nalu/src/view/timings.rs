//! Moving averages of the per-pass GPU timings and the frame time for the viewer's timing
//! panel. A pass that was skipped in the latest frame keeps its history but is reported as
//! skipped, so a pass that only runs on changes (the lookup tables) does not vanish.

use std::collections::VecDeque;
use vk_core::profiler::PassTiming;

/// Mean of the last `window` samples.
#[derive(Debug, Clone)]
pub struct MovingAverage {
    window: usize,
    samples: VecDeque<f64>,
    sum: f64,
}

impl MovingAverage {
    /// An empty average over `window` samples (at least 1).
    pub fn new(window: usize) -> Self {
        Self {
            window: window.max(1),
            samples: VecDeque::new(),
            sum: 0.0,
        }
    }

    /// Adds a sample, dropping the oldest beyond the window.
    pub fn push(&mut self, x: f64) {
        self.samples.push_back(x);
        self.sum += x;
        if self.samples.len() > self.window {
            if let Some(old) = self.samples.pop_front() {
                self.sum -= old;
            }
        }
    }

    /// The mean, `None` before the first sample. Recomputed from the samples (not the running
    /// sum) so rounding does not drift over a long session.
    pub fn mean(&self) -> Option<f64> {
        if self.samples.is_empty() {
            None
        } else {
            Some(self.samples.iter().sum::<f64>() / self.samples.len() as f64)
        }
    }
}

/// One row of the timing panel.
#[derive(Debug, Clone, PartialEq)]
pub struct TimingRow {
    /// Pass (scope) name.
    pub name: String,
    /// Mean ms over the frames it ran in (within the window).
    pub mean_ms: f64,
    /// Whether it ran in the latest frame.
    pub ran_last_frame: bool,
}

/// Per-pass and per-frame averages.
#[derive(Debug, Clone)]
pub struct TimingAverages {
    window: usize,
    frame: u64,
    passes: Vec<(String, MovingAverage, u64)>,
    frame_ms: MovingAverage,
}

impl TimingAverages {
    /// Averages over `window` frames.
    pub fn new(window: usize) -> Self {
        Self {
            window,
            frame: 0,
            passes: Vec::new(),
            frame_ms: MovingAverage::new(window),
        }
    }

    /// Adds one frame: its pass timings (renderer and compositor together) and its wall time.
    pub fn push_frame(&mut self, passes: &[PassTiming], frame_ms: f64) {
        self.frame += 1;
        for t in passes {
            let idx = match self.passes.iter().position(|(n, _, _)| *n == t.name) {
                Some(i) => i,
                None => {
                    self.passes
                        .push((t.name.clone(), MovingAverage::new(self.window), 0));
                    self.passes.len() - 1
                }
            };
            let entry = &mut self.passes[idx];
            entry.1.push(t.ms);
            entry.2 = self.frame;
        }
        if frame_ms.is_finite() && frame_ms > 0.0 {
            self.frame_ms.push(frame_ms);
        }
    }

    /// Rows in first-seen order.
    pub fn rows(&self) -> Vec<TimingRow> {
        self.passes
            .iter()
            .filter_map(|(name, avg, last)| {
                Some(TimingRow {
                    name: name.clone(),
                    mean_ms: avg.mean()?,
                    ran_last_frame: *last == self.frame,
                })
            })
            .collect()
    }

    /// Sum of the means of the passes that ran in the latest frame (GPU ms per frame).
    pub fn gpu_total_ms(&self) -> f64 {
        self.rows()
            .iter()
            .filter(|r| r.ran_last_frame)
            .map(|r| r.mean_ms)
            .sum()
    }

    /// Mean wall time per frame (ms).
    pub fn frame_ms(&self) -> Option<f64> {
        self.frame_ms.mean()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(name: &str, ms: f64) -> PassTiming {
        PassTiming {
            name: name.into(),
            ms,
            start_ms: 0.0,
        }
    }

    #[test]
    fn moving_average_keeps_the_window() {
        let mut a = MovingAverage::new(3);
        assert_eq!(a.mean(), None);
        for x in [1.0, 2.0, 3.0, 10.0] {
            a.push(x);
        }
        // (2 + 3 + 10) / 3
        assert_eq!(a.mean(), Some(5.0));
        a.push(4.0);
        // (3 + 10 + 4) / 3: the oldest kept sample (2) left.
        assert!((a.mean().unwrap() - 17.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn skipped_passes_keep_history_and_are_flagged() {
        let mut avg = TimingAverages::new(4);
        avg.push_frame(&[t("sim", 2.0), t("luts", 8.0)], 20.0);
        avg.push_frame(&[t("sim", 4.0)], 30.0);
        let rows = avg.rows();
        assert_eq!(rows.len(), 2);
        assert_eq!((rows[0].name.as_str(), rows[0].mean_ms), ("sim", 3.0));
        assert!(rows[0].ran_last_frame);
        assert_eq!((rows[1].name.as_str(), rows[1].mean_ms), ("luts", 8.0));
        assert!(!rows[1].ran_last_frame);
        assert_eq!(avg.gpu_total_ms(), 3.0);
        assert_eq!(avg.frame_ms(), Some(25.0));
    }
}
