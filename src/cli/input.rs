//! From the input arguments to a loaded and prepared surface.

use std::path::PathBuf;

use anyhow::{Context, Result};

use zweibein::generate::Surface;
use zweibein::mesh::prepare::Prepared;
use zweibein::mesh::{self, PolygonSoup};
use zweibein::progress::{Progress, Silent};

use super::args::Input;
use super::{builtin_resolution, Usage};

/// What an [`Input`] resolved to.
pub struct Loaded {
    pub name: String,
    pub path: Option<PathBuf>,
    pub soup: PolygonSoup,
    pub surface: Option<Surface>,
    /// `--strict` and `--weld-tolerance`.
    pub repair: mesh::repair::Options,
}

impl Input {
    pub fn grid_options(&self) -> mesh::grid::GridOptions {
        mesh::grid::GridOptions {
            dx: self.spacing.map(|s| s.0),
            dy: self.spacing.and_then(|s| s.1),
            z_scale: self.z_scale,
            max_pixels: self.max_pixels,
        }
    }

    pub fn repair_options(&self) -> mesh::repair::Options {
        mesh::repair::Options {
            strict: self.strict,
            weld_tolerance: self.weld_tolerance,
        }
    }

    /// The input read (or generated); a big file's reading shows a progress bar on a
    /// terminal.
    pub fn load(&self) -> Result<Loaded> {
        // A generated surface: its quads, and its exact curvature for `--method exact`.
        let generated = |surface: Surface| Loaded {
            name: surface.name.clone(),
            path: None,
            soup: surface.mesh.to_soup(),
            surface: Some(surface),
            repair: self.repair_options(),
        };
        if let Some(kind) = self.builtin.map(zweibein::generate::BuiltIn::from) {
            return Ok(generated(
                kind.generate(builtin_resolution(kind, self.resolution)?),
            ));
        }
        if let Some(surface) = self.formula.surface(self.resolution).map_err(Usage)? {
            return Ok(generated(surface));
        }
        let path = self.file.clone().context("no input file")?;
        if let Some(r) = self.resolution {
            return Err(Usage(format!(
                "--resolution {r} is for built-in surfaces (--builtin) and formulas, not for a \
                 file"
            ))
            .into());
        }
        // A progress bar on a terminal while a big file is read.
        let size = std::fs::metadata(&path).map_or(0, |m| m.len());
        let bar = super::compute::Bar::for_bytes(size);
        let progress: &dyn Progress = bar.as_ref().map_or(&Silent, |b| b);
        let soup = mesh::read_reporting(&path, &self.grid_options(), progress)?;
        if let Some(b) = &bar {
            b.0.finish_and_clear();
        }
        Ok(Loaded {
            name: path.display().to_string(),
            path: Some(path),
            soup,
            surface: None,
            repair: self.repair_options(),
        })
    }
}

impl Loaded {
    /// What preparing would repair — its first step, run alone on a copy, without the
    /// conversion behind it — and the counts of the repaired surface.
    pub fn repaired(&self) -> (mesh::repair::Repairs, mesh::stats::SoupStats) {
        let mut soup = self.soup.clone();
        let repairs = mesh::repair::repair(&mut soup, &self.repair);
        (repairs, mesh::stats::stats(&soup))
    }

    /// The file's path, or the built-in's name, for messages.
    pub(crate) fn path_or_name(&self) -> PathBuf {
        self.path
            .clone()
            .unwrap_or_else(|| PathBuf::from(&self.name))
    }

    /// The quad mesh the method runs on (converted when the input is not all quads).
    ///
    /// The soup moves into the preparation, and `soup` is left empty (no faces; read nothing
    /// from it afterwards): `compute` would otherwise hold the file's polygons twice beside
    /// the quads (44 bytes a quad).
    pub fn prepare(&mut self, progress: &dyn Progress) -> Result<Prepared> {
        let soup = std::mem::replace(&mut self.soup, PolygonSoup::new());
        Ok(mesh::prepare::prepare_reporting(
            soup,
            &self.path_or_name(),
            &self.repair,
            progress,
        )?)
    }
}
