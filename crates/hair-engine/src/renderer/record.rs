//! Recording a planned frame: the passes of [`passes::FRAME`] in order, each either skipped
//! (with the plan's reason) or recorded through the frame graph with the reads and writes it
//! declares, so the graph places every barrier and wraps each pass in a label and a timestamp.

use super::passes::{self, FrameInputs};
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
        for pass in passes::FRAME {
            match plan.need(pass.name()) {
                None => {
                    result = Err(anyhow::anyhow!("pass {} was not planned", pass.name()));
                }
                Some(Need::Skip(why)) => graph.skip(pass.name(), why),
                Some(Need::Run(why)) => {
                    let uses = pass.uses(self, &inputs);
                    let mut recorded = Ok(());
                    let timer = pass.timed().then_some(&mut profiler);
                    graph.pass(&ctx, cmd, timer, pass.name(), &uses, |cmd| {
                        recorded = pass.record(self, cmd, &inputs);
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
}
