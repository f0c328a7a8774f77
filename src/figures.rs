//! `saac figures`: the paper's simulation figures (Liu & Li 2023, section 4) and its
//! experiment, regenerated from the shipped profiles and this code, as SVG files plus a
//! markdown table of the figures beside the paper's. `docs/figures/` holds the output of
//! `saac figures --out docs/figures`; a test checks that the command reproduces it.

pub mod cases;
pub mod draw;
pub mod paper;
pub mod simulate;
pub mod table;

use std::path::{Path, PathBuf};

use crate::cycle::ControllerKind;
use crate::plot::chart::Figure;
use cases::CASES;
use simulate::{SimError, SimRun};

/// The table's file in the output folder.
pub const TABLE_FILE: &str = "figures.md";

#[derive(Debug, thiserror::Error)]
pub enum FiguresError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error("cannot draw {file}: {reason}")]
    Draw { file: String, reason: String },
    #[error("cannot write {path}: {cause}")]
    Write { path: String, cause: std::io::Error },
}

/// Every case run with AAC and then SAAC.
pub fn run_cases(profiles_dir: &Path) -> Result<Vec<Vec<SimRun>>, FiguresError> {
    let mut all = Vec::new();
    for case in &CASES {
        let p = simulate::load(profiles_dir, case.profile)?;
        let mut runs = Vec::new();
        for c in [ControllerKind::Aac, ControllerKind::Saac] {
            runs.push(simulate::run(&p, c)?);
        }
        all.push(runs);
    }
    Ok(all)
}

/// The figures by file name, in the order the table lists them.
pub fn figures(runs: &[Vec<SimRun>]) -> Vec<(String, Figure)> {
    let mut out = Vec::new();
    for (case, runs) in CASES.iter().zip(runs) {
        out.push((format!("{}-force.svg", case.key), draw::force(case, runs)));
        if matches!(case.key, "s1" | "s4") {
            out.push((format!("{}-estimates.svg", case.key), draw::estimates(case, runs)));
        }
        if case.key == "s4" {
            out.push(("s4-error.svg".to_string(), draw::error(case, runs)));
        }
    }
    out
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), FiguresError> {
    std::fs::write(path, bytes).map_err(|cause| FiguresError::Write {
        path: path.display().to_string(),
        cause,
    })
}

/// Runs the cases, draws them into `out_dir` (made if missing) and writes the table
/// there: the files written, the table last.
pub fn write_all(profiles_dir: &Path, out_dir: &Path) -> Result<Vec<PathBuf>, FiguresError> {
    std::fs::create_dir_all(out_dir).map_err(|cause| FiguresError::Write {
        path: out_dir.display().to_string(),
        cause,
    })?;
    let runs = run_cases(profiles_dir)?;
    let mut written = Vec::new();
    let figs = figures(&runs);
    for (file, fig) in &figs {
        let svg = crate::plot::render::render_svg(fig).map_err(|e| FiguresError::Draw {
            file: file.clone(),
            reason: e.to_string(),
        })?;
        let path = out_dir.join(file);
        write(&path, svg.as_bytes())?;
        written.push(path);
    }
    let md = table::page(&CASES, &runs, &figs);
    let path = out_dir.join(TABLE_FILE);
    write(&path, md.as_bytes())?;
    written.push(path);
    Ok(written)
}
