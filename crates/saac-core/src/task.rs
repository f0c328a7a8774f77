//! Polishing tasks: what a task file says, its path as strokes, the motion along them
//! and the force schedule. Pure: the engine drives them one period at a time.

pub mod error_map;
pub mod motion;
pub mod path;
pub mod plan;
pub mod route;
pub mod schedule;
pub mod spec;

pub use spec::Task;

use crate::validate;

/// Read and validate a task file; errors are one line naming the file and the key.
pub fn load(path: &std::path::Path) -> Result<Task, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let task: Task = toml::from_str(&text).map_err(|e| {
        let at = e
            .span()
            .map_or_else(String::new, |s| format!(":{}", validate::line_of(&text, s.start)));
        format!("{}{at}: {}", path.display(), validate::one_line(e.message()))
    })?;
    task.validate()
        .map_err(|i| format!("{}: {} = {}: {}", path.display(), i.key, i.value, i.reason))?;
    Ok(task)
}
