//! The status line's messages: confirmations and refusals go away, errors stay
//! until dismissed.
//!
//! How it works: each message has a [`Level`]. An `Info` message (saved,
//! rendered) lasts [`INFO_SECS`]; a `Refusal` (a refused or clamped edit)
//! lasts [`REFUSAL_SECS`] or until the next accepted edit; an `Error` (a file
//! that does not load, a simulation error) stays until its close button is
//! clicked. Times are egui's input time, taken when a message is first shown,
//! so the panel code needs no clock.

use std::collections::VecDeque;

/// How long a confirmation shows (s).
pub const INFO_SECS: f64 = 4.0;
/// How long a refusal shows unless an edit is accepted first (s).
pub const REFUSAL_SECS: f64 = 10.0;
/// How long a note about the file shows (s): long enough to read a sentence.
pub const NOTE_SECS: f64 = 12.0;
/// Messages kept at most; the oldest goes first.
const CAPACITY: usize = 8;

/// What kind of message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// A confirmation: "saved scenario.toml".
    Info,
    /// A refused or adjusted edit.
    Refusal,
    /// Something the user may not expect, about the file they opened (a value
    /// it left out, taken from Table 1): shows [`NOTE_SECS`].
    Note,
    /// Something that failed and needs the user: stays until dismissed.
    Error,
}

/// One message of the status line.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    /// The text (may have several lines).
    pub text: String,
    /// Its kind.
    pub level: Level,
    /// egui time when it was first shown (s).
    shown_at: Option<f64>,
    /// A long message shows in full.
    pub expanded: bool,
    /// It is about the run itself (its stop, its crash): a new run (another
    /// scenario, a reset) takes it away ([`Messages::run_replaced`]).
    pub of_run: bool,
}

/// The messages in the status line, oldest first.
#[derive(Clone, Debug, Default)]
pub struct Messages {
    items: VecDeque<Message>,
}

impl Messages {
    /// Adds a message.
    pub fn push(&mut self, text: impl Into<String>, level: Level) {
        self.push_message(text.into(), level, false);
    }

    /// Adds a message about the run itself (its stop or crash), which stays
    /// until dismissed or until another run replaces this one.
    pub fn push_of_run(&mut self, text: impl Into<String>, level: Level) {
        self.push_message(text.into(), level, true);
    }

    fn push_message(&mut self, text: String, level: Level, of_run: bool) {
        if self.items.len() == CAPACITY {
            self.items.pop_front();
        }
        self.items.push_back(Message {
            text,
            level,
            shown_at: None,
            expanded: false,
            of_run,
        });
    }

    /// Another run replaced the one shown (a scenario loaded, a reset): what
    /// was said about the old run's stop no longer holds.
    pub fn run_replaced(&mut self) {
        self.items.retain(|message| !message.of_run);
    }

    /// An edit was accepted: its refusals and confirmations are old news.
    pub fn edit_accepted(&mut self) {
        self.items
            .retain(|message| matches!(message.level, Level::Error | Level::Note));
    }

    /// Drops what has expired by egui time `now` and stamps new messages.
    pub fn tick(&mut self, now: f64) {
        for message in &mut self.items {
            message.shown_at.get_or_insert(now);
        }
        self.items.retain(|message| {
            let age = now - message.shown_at.unwrap_or(now);
            match message.level {
                Level::Info => age < INFO_SECS,
                Level::Refusal => age < REFUSAL_SECS,
                Level::Note => age < NOTE_SECS,
                Level::Error => true,
            }
        });
    }

    /// Seconds from egui time `now` until the next message expires (errors
    /// never do), so a window at rest can draw once more to take it away.
    pub fn next_expiry(&self, now: f64) -> Option<f64> {
        self.items
            .iter()
            .filter_map(|message| {
                let lasts = match message.level {
                    Level::Info => INFO_SECS,
                    Level::Refusal => REFUSAL_SECS,
                    Level::Note => NOTE_SECS,
                    Level::Error => return None,
                };
                Some((message.shown_at.unwrap_or(now) + lasts - now).max(0.0))
            })
            .min_by(f64::total_cmp)
    }

    /// Removes the message at `index` (its close button).
    pub fn dismiss(&mut self, index: usize) {
        self.items.remove(index);
    }

    /// The messages, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = &Message> {
        self.items.iter()
    }

    /// The messages, to expand or collapse one.
    pub fn iter_mut(&mut self) -> impl Iterator<Item = &mut Message> {
        self.items.iter_mut()
    }

    /// The newest message.
    pub fn newest(&self) -> Option<&Message> {
        self.items.back()
    }

    /// How many.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_new_run_takes_away_what_was_said_of_the_old_runs_stop_but_not_a_file_error() {
        use super::*;
        let mut messages = Messages::default();
        messages.push("bad.toml: the scenario is not valid", Level::Error);
        messages.push_of_run("simulation error: at t = 622 s no step …", Level::Error);
        messages.tick(0.0);
        messages.tick(1e6);
        assert_eq!(messages.len(), 2, "errors stay until dismissed");
        messages.run_replaced();
        let texts: Vec<&str> = messages.iter().map(|m| m.text.as_str()).collect();
        assert_eq!(texts, ["bad.toml: the scenario is not valid"]);
    }

    use super::*;

    #[test]
    fn confirmations_expire_refusals_clear_on_an_edit_and_errors_stay() {
        let mut messages = Messages::default();
        messages.push("saved scenario.toml", Level::Info);
        messages.push("α: 0 is not allowed", Level::Refusal);
        messages.push("bad.toml: the scenario is not valid", Level::Error);
        messages.tick(100.0);
        assert_eq!(messages.len(), 3);
        messages.tick(100.0 + INFO_SECS + 0.1);
        let texts: Vec<&str> = messages.iter().map(|m| m.text.as_str()).collect();
        assert_eq!(texts.len(), 2, "{texts:?}");
        messages.edit_accepted();
        assert_eq!(messages.len(), 1);
        messages.tick(1e6);
        assert_eq!(messages.len(), 1, "an error stays until dismissed");
        messages.dismiss(0);
        assert!(messages.is_empty());
    }

    #[test]
    fn the_next_expiry_is_the_soonest_message_to_go_and_errors_never_go() {
        let mut messages = Messages::default();
        assert_eq!(messages.next_expiry(0.0), None);
        messages.push("broken", Level::Error);
        messages.tick(1.0);
        assert_eq!(messages.next_expiry(1.0), None, "an error stays");
        messages.push("refused", Level::Refusal);
        messages.push("saved", Level::Info);
        messages.tick(2.0);
        assert_eq!(messages.next_expiry(3.0), Some(INFO_SECS - 1.0));
        messages.tick(2.0 + INFO_SECS);
        assert_eq!(
            messages.next_expiry(2.0 + INFO_SECS),
            Some(REFUSAL_SECS - INFO_SECS)
        );
    }

    #[test]
    fn a_refusal_expires_by_itself_too() {
        let mut messages = Messages::default();
        messages.push("refused", Level::Refusal);
        messages.tick(0.0);
        messages.tick(REFUSAL_SECS - 0.1);
        assert_eq!(messages.len(), 1);
        messages.tick(REFUSAL_SECS + 0.1);
        assert!(messages.is_empty());
    }
}
