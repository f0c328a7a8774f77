//! The runs the review holds in memory, each with its loader while it loads.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::review::loader::{self, Loader, Status};
use crate::review::run::RunData;

struct Slot {
    data: RunData,
    loader: Option<Loader>,
}

#[derive(Default)]
pub struct Runs {
    slots: HashMap<PathBuf, Slot>,
}

impl Runs {
    /// Starts loading `path` unless it is held already.
    pub fn ensure(&mut self, path: &Path, expected_s: Option<f64>) {
        self.slots.entry(path.to_path_buf()).or_insert_with(|| Slot {
            data: RunData::new(path, expected_s),
            loader: Some(loader::spawn(path)),
        });
    }

    pub fn get(&self, path: &Path) -> Option<&RunData> {
        self.slots.get(path).map(|s| &s.data)
    }

    pub fn is_loading(&self) -> bool {
        self.slots.values().any(|s| s.loader.is_some())
    }

    /// Takes in what the loaders have read. Returns the runs that failed (dropped here),
    /// each with its one-line reason.
    pub fn tick(&mut self) -> Vec<(PathBuf, String)> {
        self.step(false)
    }

    /// Waits until every load has ended.
    pub fn wait(&mut self) -> Vec<(PathBuf, String)> {
        self.step(true)
    }

    fn step(&mut self, block: bool) -> Vec<(PathBuf, String)> {
        let mut failed = Vec::new();
        for (path, slot) in &mut self.slots {
            let Some(l) = &slot.loader else {
                continue;
            };
            let status = if block {
                l.wait(&mut slot.data)
            } else {
                l.poll(&mut slot.data)
            };
            match status {
                Status::Loading => {}
                Status::Loaded => slot.loader = None,
                Status::Failed(why) => failed.push((path.clone(), why)),
            }
        }
        for (p, _) in &failed {
            self.slots.remove(p);
        }
        failed
    }

    /// Drops the runs no screen or mark needs any more.
    pub fn retain(&mut self, keep: impl Fn(&Path) -> bool) {
        self.slots.retain(|p, _| keep(p));
    }
}
