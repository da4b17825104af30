//! Per-pass GPU timestamps. Each frame in flight owns a slice of one query pool; a pass is a
//! named scope that writes a timestamp before and after it (after all earlier work, so scopes
//! measure their own work) and opens a debug label of the same name. Results are read after
//! the frame's fence (or timeline wait) and converted with `timestampPeriod`.

use crate::error::{Result, VkError, VkResultExt};
use crate::Context;
use ash::vk;
use std::sync::Arc;

/// One measured pass.
#[derive(Debug, Clone, PartialEq)]
pub struct PassTiming {
    /// Scope name.
    pub name: String,
    /// GPU time in milliseconds.
    pub ms: f64,
    /// Start relative to the frame's first timestamp, in milliseconds.
    pub start_ms: f64,
}

#[derive(Debug, Clone)]
struct Scope {
    name: String,
    begin: u32,
    end: Option<u32>,
}

/// Handle of an open scope.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScopeToken(usize);

/// The timestamp profiler.
pub struct GpuProfiler {
    ctx: Arc<Context>,
    pool: vk::QueryPool,
    max_queries_per_frame: u32,
    frames: Vec<Vec<Scope>>,
    next_query: Vec<u32>,
    current: usize,
}

/// Converts raw ticks to milliseconds, masking to the valid bits (wrapping subtraction).
pub fn ticks_to_ms(begin: u64, end: u64, valid_bits: u32, period_ns: f32) -> f64 {
    let mask = if valid_bits >= 64 {
        u64::MAX
    } else {
        (1u64 << valid_bits) - 1
    };
    let ticks = (end & mask).wrapping_sub(begin & mask) & mask;
    ticks as f64 * period_ns as f64 * 1e-6
}

impl GpuProfiler {
    /// A profiler for `frames_in_flight` frames of at most `max_scopes` scopes each.
    pub fn new(ctx: &Arc<Context>, frames_in_flight: usize, max_scopes: u32) -> Result<Self> {
        if ctx.info().timestamp_valid_bits == 0 {
            return Err(VkError::Usage("the queue has no timestamp support".into()));
        }
        let per_frame = max_scopes * 2;
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(per_frame * frames_in_flight as u32);
        // SAFETY: valid create info.
        let pool = unsafe { ctx.device().create_query_pool(&info, None) }.ctx("vkCreateQueryPool")?;
        ctx.set_name(pool, "gpu profiler timestamps");
        Ok(Self {
            ctx: Arc::clone(ctx),
            pool,
            max_queries_per_frame: per_frame,
            frames: vec![Vec::new(); frames_in_flight],
            next_query: vec![0; frames_in_flight],
            current: 0,
        })
    }

    /// Starts recording frame slot `frame` (its previous results must have been resolved or
    /// abandoned): resets the slot's queries.
    pub fn begin_frame(&mut self, cmd: vk::CommandBuffer, frame: usize) {
        self.current = frame % self.frames.len();
        self.frames[self.current].clear();
        self.next_query[self.current] = 0;
        let first = self.current as u32 * self.max_queries_per_frame;
        // SAFETY: cmd is recording outside a render pass; the range is inside the pool.
        unsafe {
            self.ctx
                .device()
                .cmd_reset_query_pool(cmd, self.pool, first, self.max_queries_per_frame)
        };
    }

    fn write(&mut self, cmd: vk::CommandBuffer) -> Option<u32> {
        let slot = self.current;
        if self.next_query[slot] >= self.max_queries_per_frame {
            return None;
        }
        let q = slot as u32 * self.max_queries_per_frame + self.next_query[slot];
        self.next_query[slot] += 1;
        // SAFETY: the query was reset in begin_frame and is written once per frame.
        unsafe {
            self.ctx
                .device()
                .cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_COMMANDS, self.pool, q)
        };
        Some(q)
    }

    /// Opens a named scope (timestamp + debug label).
    pub fn begin_scope(&mut self, cmd: vk::CommandBuffer, name: &str) -> ScopeToken {
        self.ctx.cmd_begin_label(cmd, name);
        let begin = self.write(cmd).unwrap_or(u32::MAX);
        let scopes = &mut self.frames[self.current];
        scopes.push(Scope {
            name: name.to_string(),
            begin,
            end: None,
        });
        ScopeToken(scopes.len() - 1)
    }

    /// Closes a scope.
    pub fn end_scope(&mut self, cmd: vk::CommandBuffer, token: ScopeToken) {
        let end = self.write(cmd);
        if let Some(s) = self.frames[self.current].get_mut(token.0) {
            s.end = end;
        }
        self.ctx.cmd_end_label(cmd);
    }

    /// Records `f` inside a named scope.
    pub fn scope<R>(&mut self, cmd: vk::CommandBuffer, name: &str, f: impl FnOnce() -> R) -> R {
        let t = self.begin_scope(cmd, name);
        let r = f();
        self.end_scope(cmd, t);
        r
    }

    /// Reads frame slot `frame`'s timings. Call only after that frame's work completed.
    pub fn resolve(&self, frame: usize) -> Result<Vec<PassTiming>> {
        let slot = frame % self.frames.len();
        let count = self.next_query[slot];
        if count == 0 {
            return Ok(Vec::new());
        }
        let first = slot as u32 * self.max_queries_per_frame;
        let mut raw = vec![0u64; count as usize];
        // SAFETY: `count` queries starting at `first` were written in this slot's frame.
        unsafe {
            self.ctx.device().get_query_pool_results(
                self.pool,
                first,
                &mut raw,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .ctx("vkGetQueryPoolResults")?;
        let info = self.ctx.info();
        let origin = raw[0];
        let local = |q: u32| raw[(q - first) as usize];
        Ok(self.frames[slot]
            .iter()
            .filter_map(|s| {
                let end = s.end?;
                if s.begin == u32::MAX {
                    return None;
                }
                Some(PassTiming {
                    name: s.name.clone(),
                    ms: ticks_to_ms(
                        local(s.begin),
                        local(end),
                        info.timestamp_valid_bits,
                        info.timestamp_period_ns,
                    ),
                    start_ms: ticks_to_ms(
                        origin,
                        local(s.begin),
                        info.timestamp_valid_bits,
                        info.timestamp_period_ns,
                    ),
                })
            })
            .collect())
    }
}

impl Drop for GpuProfiler {
    fn drop(&mut self) {
        // SAFETY: owners drop the profiler after the frames using it completed.
        unsafe { self.ctx.device().destroy_query_pool(self.pool, None) };
    }
}

/// The median of `values` (the mean of the middle two for an even count; `None` when empty):
/// the one summary every timing table of the project uses, GPU or wall clock.
pub fn median(values: &[f64]) -> Option<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    match v.len() {
        0 => None,
        n if n % 2 == 1 => Some(v[m]),
        _ => Some(0.5 * (v[m - 1] + v[m])),
    }
}

/// The Pareto front of `points`, every coordinate to be minimised (time, errors): a point is on
/// it when it is finite and no other finite point is no worse in every coordinate and better
/// in one. Equal points do not dominate each other. The one front every sweep marks.
pub fn pareto_front<const N: usize>(points: &[[f64; N]]) -> Vec<bool> {
    let finite = |p: &[f64; N]| p.iter().all(|x| x.is_finite());
    points
        .iter()
        .map(|a| {
            finite(a)
                && !points
                    .iter()
                    .filter(|b| finite(b))
                    .any(|b| b.iter().zip(a).all(|(x, y)| x <= y) && b.iter().zip(a).any(|(x, y)| x < y))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::{median, pareto_front, ticks_to_ms};

    #[test]
    fn pareto_front_by_hand() {
        let pts = [
            [1.0, 10.0],     // fastest: front
            [2.0, 5.0],      // front
            [2.0, 6.0],      // dominated by (2, 5)
            [3.0, 5.0],      // dominated by (2, 5): slower, same error
            [4.0, 1.0],      // most accurate: front
            [f64::NAN, 0.1], // not finite: never on the front, dominates nothing
        ];
        assert_eq!(pareto_front(&pts), vec![true, true, false, false, true, false]);
        // Equal points do not dominate each other.
        assert_eq!(pareto_front(&[[1.0, 1.0], [1.0, 1.0]]), vec![true, true]);
        // In more dimensions: better in one coordinate keeps a point on the front.
        assert_eq!(
            pareto_front(&[[1.0, 1.0, 2.0], [1.0, 1.0, 1.0], [2.0, 0.5, 3.0]]),
            vec![false, true, true]
        );
    }

    #[test]
    fn median_of_odd_even_and_empty() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(median(&[]), None);
    }

    #[test]
    fn ticks_convert_with_period() {
        assert!((ticks_to_ms(1_000, 2_001_000, 64, 1.0) - 2.0).abs() < 1e-12);
        assert!((ticks_to_ms(0, 1_000_000, 64, 0.5) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn ticks_wrap_within_valid_bits() {
        // 36 valid bits: end wrapped past 2^36.
        let max = (1u64 << 36) - 1;
        assert!((ticks_to_ms(max - 499_999, 500_000, 36, 1.0) - 1.0).abs() < 1e-9);
    }
}
