//! Recording a planned frame: the passes of the render path's frame ([`passes::frame`]) in order, each either skipped
//! (with the plan's reason) or recorded through the frame graph with the reads and writes it
//! declares, so the graph places every barrier and wraps each pass in a label and a timestamp.

use super::passes::FrameInputs;
use super::plan::Need;
use super::*;

impl Renderer {
    /// Records the planned frame into `cmd`; the main pass draws into `targets` when given, else
    /// into the renderer's own colour and depth images.
    pub(super) fn record(
        &mut self,
        cmd: vk::CommandBuffer,
        dt_s: f64,
        plan: &Plan,
        targets: Option<&FrameTargets>,
    ) -> anyhow::Result<()> {
        let ctx = Arc::clone(&self.ctx);
        // The graph and the profiler are taken out while the passes borrow the renderer.
        let mut graph = std::mem::take(&mut self.graph);
        let mut profiler = self.profiler.take().context("the profiler is in use")?;
        graph.begin_frame();
        profiler.begin_frame(cmd, 0);
        let inputs = FrameInputs { dt_s, targets };
        let mut result = Ok(());
        for (pass, need) in plan.passes() {
            match need {
                Need::Follows(_) => {
                    result = Err(anyhow::anyhow!("pass {} was not resolved", pass.name()));
                }
                Need::Skip(why) => graph.skip(pass.name(), why),
                Need::Run(why) => {
                    let uses = pass.uses(self, &inputs);
                    let mut recorded = Ok(());
                    let timer = pass.timed().then_some(&mut profiler);
                    graph.pass(&ctx, cmd, timer, pass.name(), &uses, |scope| {
                        recorded = pass.record(self, scope, &inputs);
                    });
                    graph.explain(why);
                    result = recorded;
                }
            }
            if result.is_err() {
                break;
            }
        }
        self.graph = graph;
        self.profiler = Some(profiler);
        result
    }

    /// Records and runs the planned frame one pass at a time, each in its own submission waited
    /// on by a fence, into the renderer's own targets: the wall-clock time of each submission
    /// and its GPU timestamps. The graph's barriers are recorded as in one command buffer (a
    /// barrier orders against everything submitted before it on the queue), so the frame is the
    /// same frame; what differs is that no pass overlaps another.
    pub(super) fn record_isolated(&mut self, dt_s: f64, plan: &Plan) -> anyhow::Result<Vec<IsolatedPass>> {
        let ctx = Arc::clone(&self.ctx);
        let mut graph = std::mem::take(&mut self.graph);
        let mut profiler = self.profiler.take().context("the profiler is in use")?;
        graph.begin_frame();
        let inputs = FrameInputs { dt_s, targets: None };
        // In a closure so that the graph and the profiler go back whatever happens.
        let mut run = || -> anyhow::Result<Vec<IsolatedPass>> {
            let mut timed = Vec::new();
            for (pass, need) in plan.passes() {
                let why = match need {
                    Need::Follows(_) => anyhow::bail!("pass {} was not resolved", pass.name()),
                    Need::Skip(why) => {
                        graph.skip(pass.name(), why);
                        continue;
                    }
                    Need::Run(why) => why,
                };
                let uses = pass.uses(self, &inputs);
                let mut recorded = Ok(());
                let started = std::time::Instant::now();
                ctx.submit_and_wait(|cmd| {
                    profiler.begin_frame(cmd, 0);
                    let timer = pass.timed().then_some(&mut profiler);
                    graph.pass(&ctx, cmd, timer, pass.name(), &uses, |scope| {
                        recorded = pass.record(self, scope, &inputs);
                    });
                    Ok(())
                })?;
                let wall_ms = started.elapsed().as_secs_f64() * 1e3;
                graph.explain(why);
                recorded?;
                let gpu_ms = profiler.resolve(0)?.iter().map(|t| t.ms).reduce(|a, b| a + b);
                timed.push(IsolatedPass {
                    name: pass.name().to_string(),
                    wall_ms,
                    gpu_ms,
                });
            }
            Ok(timed)
        };
        let result = run();
        self.graph = graph;
        self.profiler = Some(profiler);
        result
    }
}
