//! What a run reports: returns, grabs, drops, collisions, distance and localization counts
//! (the paper's Tables 1 and 2), and whether every target is home.

use super::{TargetState, World};
use serde::Serialize;

/// What `mindartc run` reports (the paper's Tables 1 and 2 and more).
#[derive(Clone, Debug, PartialEq, Default, Serialize)]
pub struct Metrics {
    /// Per target: when it was returned home, if it was.
    pub return_times_ms: Vec<Option<u32>>,
    /// Per target: which robot returned it.
    pub returned_by: Vec<Option<usize>>,
    pub grabs: u32,
    pub drops: u32,
    /// Robot-robot contact episodes.
    pub collisions: u32,
    /// Contacts with walls or obstacles (episodes per robot).
    pub wall_contacts: u32,
    /// Metres driven, per robot.
    pub distance_m: Vec<f64>,
    pub localizations_attempted: u32,
    pub localizations_succeeded: u32,
    /// Every interval from a robot's return of a target to its next grab (Table 2).
    pub drop_to_grab_ms: Vec<u32>,
}

impl Metrics {
    /// Time of the last return, when every target is home (Table 1); `None` otherwise.
    pub fn last_return_ms(&self) -> Option<u32> {
        if self.return_times_ms.iter().all(|t| t.is_some()) {
            self.return_times_ms.iter().flatten().copied().max()
        } else {
            None
        }
    }
    /// Time of the latest return so far.
    pub fn latest_return_ms(&self) -> Option<u32> {
        self.return_times_ms.iter().flatten().copied().max()
    }
    pub fn returned(&self) -> usize {
        self.return_times_ms.iter().filter(|t| t.is_some()).count()
    }
    /// Mean time from a return to the same robot's next grab, in seconds (Table 2).
    pub fn mean_drop_to_grab_s(&self) -> Option<f64> {
        if self.drop_to_grab_ms.is_empty() {
            None
        } else {
            let sum: f64 = self.drop_to_grab_ms.iter().map(|&m| m as f64).sum();
            Some(sum / self.drop_to_grab_ms.len() as f64 / 1000.0)
        }
    }
}

impl World {
    pub fn metrics(&self) -> &Metrics {
        &self.metrics
    }

    pub fn all_returned(&self) -> bool {
        // A scenario without targets (a patrol, a coverage run) is never "all home": it runs
        // to the cap, not zero seconds.
        !self.targets.is_empty()
            && self
                .targets
                .iter()
                .all(|t| matches!(t.state, TargetState::Returned(_)))
    }
}
