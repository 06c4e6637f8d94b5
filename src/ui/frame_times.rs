//! Where a window frame's time goes: the stages of one frame, each timed and
//! averaged over the last second, for the status line's tooltip on "frames/s"
//! (and the debug log), so a user who asks why the window is slow can see it.

use std::time::{Duration, Instant};

/// The stages of a window frame, in the order they run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// The simulation's events and newest snapshot, into the panel, the
    /// history and the trails.
    Receive,
    /// egui's pass over the panel, the timeline and the status line.
    Panel,
    /// The snapshot into the frame's shapes and heat-map tables (`scene::extract`).
    Extract,
    /// Waiting for the window's next surface texture.
    Acquire,
    /// The scene's uploads and commands (the heat map and the shapes).
    Scene,
    /// egui's tessellation and its uploads and commands.
    Egui,
    /// Submitting the commands and presenting: on a CPU rasterizer (lavapipe)
    /// this is where the pixels are drawn and copied to the window.
    Present,
}

impl Stage {
    /// Every stage, in order.
    pub const ALL: [Self; 7] = [
        Self::Receive,
        Self::Panel,
        Self::Extract,
        Self::Acquire,
        Self::Scene,
        Self::Egui,
        Self::Present,
    ];

    /// Its name in the breakdown.
    pub fn name(self) -> &'static str {
        match self {
            Self::Receive => "receive",
            Self::Panel => "panel (egui)",
            Self::Extract => "extract",
            Self::Acquire => "acquire",
            Self::Scene => "scene commands",
            Self::Egui => "egui tessellate + commands",
            Self::Present => "submit + draw + present",
        }
    }
}

/// The mean time of each stage over a window of frames.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameBreakdown {
    /// Mean milliseconds a frame, by [`Stage::ALL`]'s order.
    pub mean_ms: [f64; 7],
    /// Frames averaged.
    pub frames: u32,
}

impl FrameBreakdown {
    /// The mean time of `stage` (ms).
    pub fn of(&self, stage: Stage) -> f64 {
        self.mean_ms[stage as usize]
    }

    /// The mean frame (ms): the stages together.
    pub fn total_ms(&self) -> f64 {
        self.mean_ms.iter().sum()
    }

    /// One line per stage, slowest marked: "panel (egui)  12.3 ms".
    pub fn describe(&self) -> String {
        let slowest = Stage::ALL
            .into_iter()
            .max_by(|a, b| self.of(*a).total_cmp(&self.of(*b)));
        let mut text = format!(
            "a frame takes {:.1} ms on average ({} frames in the last second):",
            self.total_ms(),
            self.frames
        );
        for stage in Stage::ALL {
            let mark = if Some(stage) == slowest {
                "  ← most"
            } else {
                ""
            };
            text.push_str(&format!(
                "\n{:<28}{:>7.2} ms{mark}",
                stage.name(),
                self.of(stage)
            ));
        }
        text
    }
}

/// Times the stages of frames: [`StageClock::lap`] after each stage, and
/// [`StageClock::take`] once a second for the means.
#[derive(Clone, Debug)]
pub struct StageClock {
    last: Instant,
    sums: [Duration; 7],
    frames: u32,
}

impl Default for StageClock {
    fn default() -> Self {
        Self {
            last: Instant::now(),
            sums: [Duration::ZERO; 7],
            frames: 0,
        }
    }
}

impl StageClock {
    /// A frame begins: the next lap counts from now.
    pub fn start_frame(&mut self) {
        self.last = Instant::now();
    }

    /// `stage` ended now: the time since the last lap is its.
    pub fn lap(&mut self, stage: Stage) {
        let now = Instant::now();
        self.sums[stage as usize] += now - self.last;
        self.last = now;
    }

    /// A frame ended.
    pub fn end_frame(&mut self) {
        self.frames += 1;
    }

    /// The means of the frames since the last take, and starts over.
    pub fn take(&mut self) -> FrameBreakdown {
        let frames = self.frames.max(1);
        let mut mean_ms = [0.0; 7];
        for (mean, sum) in mean_ms.iter_mut().zip(self.sums) {
            *mean = sum.as_secs_f64() * 1e3 / f64::from(frames);
        }
        let breakdown = FrameBreakdown {
            mean_ms,
            frames: self.frames,
        };
        *self = Self::default();
        breakdown
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_lap_is_charged_to_its_stage_and_the_means_are_per_frame() {
        let mut clock = StageClock::default();
        for _ in 0..2 {
            clock.start_frame();
            std::thread::sleep(Duration::from_millis(4));
            clock.lap(Stage::Panel);
            clock.lap(Stage::Extract);
            clock.end_frame();
        }
        let breakdown = clock.take();
        assert_eq!(breakdown.frames, 2);
        assert!(breakdown.of(Stage::Panel) >= 4.0, "{breakdown:?}");
        assert!(breakdown.of(Stage::Extract) < 1.0, "{breakdown:?}");
        assert_eq!(breakdown.of(Stage::Present), 0.0);
        let text = breakdown.describe();
        assert!(
            text.contains("panel (egui)") && text.contains("← most"),
            "{text}"
        );
        assert!(
            text.lines()
                .find(|line| line.contains("← most"))
                .is_some_and(|line| line.starts_with("panel")),
            "{text}"
        );
        assert_eq!(clock.take().frames, 0, "a take starts over");
    }
}
