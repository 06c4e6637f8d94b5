//! What the window does for each of the panel's actions ([`UiAction`]): send
//! a command, open, generate and save a scenario, take a screenshot, record a
//! video, write a report, run a sweep, save the pinned run. A child of
//! `app::window` (the frame loop calls [`WindowState::act`] once per action).

use super::*;

impl WindowState {
    pub(super) fn act(&mut self, action: UiAction) {
        match action {
            UiAction::Sim(command) => self.send(command),
            UiAction::Open(path) => self.open(&path),
            UiAction::Generate(spec) => {
                let scenario = crate::sim::swarm::swarm_scenario(spec);
                match scenario.validate() {
                    Ok(valid) => self.load_valid(valid),
                    Err(problems) => self.ui.message(
                        format!("the generated swarm is not valid: {}", problems.headline()),
                        Level::Error,
                    ),
                }
            }
            UiAction::Save(path) => self.save(&path),
            UiAction::Screenshot(path) => {
                let frame = self.frame_data();
                let area = if self.presentation {
                    ScreenRect::full(self.size())
                } else {
                    self.scene_rect
                };
                match screenshot(&self.gpu, &frame, self.surface.size(), area, &path) {
                    Ok([width, height]) => self.ui.message(
                        format!(
                            "rendered {} (the scene as the window shows it, {width}×{height})",
                            path.display()
                        ),
                        Level::Info,
                    ),
                    Err(error) => self.ui.message(error.to_string(), Level::Error),
                }
            }
            UiAction::FitCamera => self.fit_camera(),
            UiAction::SavePinned(path) => self.save_pinned(&path),
            UiAction::ClearAbandoned => self.trails.clear_abandoned(),
            UiAction::Presentation(on) => self.set_presentation(on),
            UiAction::StartSweep(request) => self.start_sweep(&request),
            UiAction::CancelSweep => {
                if let Some(job) = &self.ui.sweep.job {
                    job.cancel();
                }
            }
            UiAction::Record(path) => {
                match VideoRecording::start(
                    &self.snapshot,
                    &self.scene_in_force(),
                    &self.trails,
                    &path,
                ) {
                    Ok(recording) => {
                        self.ui.window.recording_since = Some(recording.start_secs);
                        self.recording = Some(recording);
                    }
                    Err(message) => self.ui.message(message, Level::Refusal),
                }
            }
            UiAction::Report(dir) => self.report(&dir),
            UiAction::Browse(purpose) => {
                self.dialogs.request(purpose, self.ui.path_field(purpose));
                self.ui.window.dialog_open = self.dialogs.open_now();
            }
            UiAction::StopRecording => self.stop_recording(),
        }
    }

    /// Writes the web report of the run from t = 0 with the values in force, in
    /// the background.
    fn report(&mut self, dir: &std::path::Path) {
        match self
            .current_scenario(dir)
            .and_then(|scenario| crate::app::job::report(&scenario, dir))
        {
            Ok(job) => {
                self.ui.message(
                    format!(
                        "writing {} … (the run from t = 0 with the values in force)",
                        job.what()
                    ),
                    Level::Info,
                );
                self.jobs.push(job);
            }
            Err(message) => self.ui.message(message, Level::Refusal),
        }
    }

    /// Ends the recording and encodes it in the background, in the window's
    /// colours and framing.
    fn stop_recording(&mut self) {
        self.ui.window.recording_since = None;
        if let Some(recording) = self.recording.take() {
            let size = [
                self.scene_rect.size().x.max(16.0) as u32,
                self.scene_rect.size().y.max(16.0) as u32,
            ];
            let camera = self.scene_camera();
            // The colours of the window: its range, fixed or followed.
            let view = scene::ViewSettings {
                field_log10_range: Some(self.ui.fixed_range.unwrap_or_else(|| self.range.target())),
                ..self.ui.view.clone()
            };
            match recording.finish(&view, size, self.snapshot.frame.sim_time_secs, Some(camera)) {
                Ok(job) => {
                    self.ui.message(format!("{} …", job.what()), Level::Info);
                    self.jobs.push(job);
                }
                Err(message) => self.ui.message(message, Level::Refusal),
            }
        }
    }

    /// Starts a sweep from the scenario's start with the values in force, on
    /// every core but one (the window and the simulation keep theirs).
    fn start_sweep(&mut self, request: &crate::ui::sweep_ui::SweepRequest) {
        let Some(params) = self.snapshot.values.params.as_deref() else {
            return;
        };
        let scenario = Scenario {
            scene: self.scene_in_force(),
            params: params.clone(),
            events: self.scenario_events(),
        };
        let result = scenario
            .validate()
            .map_err(|problems| {
                format!("the sweep's scenario is not valid: {}", problems.headline())
            })
            .and_then(|valid| {
                crate::sweep::Sweep::new(
                    valid,
                    &request.axes,
                    request.t_end_secs,
                    request.metric,
                    SWEEP_MAX_CELLS,
                )
                .map_err(|error| error.to_string())
            });
        let sweep = match result {
            Ok(sweep) => sweep,
            Err(message) => {
                self.ui.message(message, Level::Refusal);
                return;
            }
        };
        let jobs = std::thread::available_parallelism()
            .map_or(1, usize::from)
            .saturating_sub(1)
            .max(1);
        // Through the event loop, not `Window::request_redraw`: a redraw alone
        // shows egui's kept drawing while paused, the wake runs the panel.
        let proxy = self.proxy.clone();
        match crate::sweep::background::SweepJob::start(
            sweep,
            jobs,
            Box::new(move || {
                proxy.send_event(Wake).ok();
            }),
        ) {
            Ok(job) => {
                self.ui.sweep.job = Some(job);
                self.ui.sweep.applied = None;
            }
            Err(error) => self
                .ui
                .message(format!("cannot start the sweep: {error}"), Level::Error),
        }
    }

    /// Saves the pinned run (A) as a scenario: its start state and values.
    fn save_pinned(&mut self, path: &std::path::Path) {
        let Some(pinned) = self.ui.pinned.clone() else {
            self.ui.message(
                "nothing is pinned: pin a prediction as A first",
                Level::Error,
            );
            return;
        };
        let scenario = crate::ui::prediction_ui::pinned_scenario(&self.scene_in_force(), &pinned);
        match config::save_set(&scenario, path) {
            Ok(()) => self
                .ui
                .message(format!("saved A as {}", path.display()), Level::Info),
            Err(error) => self.ui.message(error.to_string(), Level::Error),
        }
    }

    /// The scenario's scheduled events, as its file wrote them.
    fn scenario_events(&self) -> Vec<crate::sim::EventSpec> {
        self.snapshot
            .values
            .schedule
            .as_ref()
            .map(|schedule| schedule.specs_after(0.0))
            .unwrap_or_default()
    }

    fn open(&mut self, path: &std::path::Path) {
        match config::load(path) {
            Ok(valid) => self.load_valid(valid),
            Err(error) => self.ui.message(error.to_string(), Level::Error),
        }
    }

    /// Runs a validated scenario in place of the current one.
    fn load_valid(&mut self, valid: crate::sim::ValidScenario) {
        // The camera fits the new flock when its first snapshot arrives.
        self.scene = valid.scenario.scene.clone();
        self.window
            .set_title(&format!("flockfield — {}", valid.scenario.scene.name));
        for note in &valid.defaults_taken {
            self.ui.message(note.clone(), Level::Note);
        }
        self.send(SimCommand::Load(Box::new(valid.scenario)));
    }

    /// Saves the scene with the parameters in force; refuses when the
    /// simulation has not published any yet (rather than saving defaults).
    /// The scenario as the panel has it now: the scene, the values in force
    /// and the events (what Save writes and a report runs).
    fn current_scenario(&self, path: &std::path::Path) -> Result<Scenario, String> {
        let Some(params) = self.snapshot.values.params.as_deref() else {
            return Err(format!(
                "the simulation has not reported its parameters yet; try {} again",
                path.display()
            ));
        };
        Ok(Scenario {
            scene: self.scene_in_force(),
            params: params.clone(),
            events: self.scenario_events(),
        })
    }

    fn save(&mut self, path: &std::path::Path) {
        let scenario = match self.current_scenario(path) {
            Ok(scenario) => scenario,
            Err(message) => {
                self.ui
                    .message(format!("not saved: {message}"), Level::Error);
                return;
            }
        };
        match config::save_set(&scenario, path) {
            Ok(()) => self
                .ui
                .message(format!("saved {}", path.display()), Level::Info),
            Err(error) => self.ui.message(error.to_string(), Level::Error),
        }
    }
}
