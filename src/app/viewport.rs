//! The 3D view's state derived from the settings and results: the values shown, the
//! range and scale, the GPU inputs, the camera's fit, zoom and picking.

use crate::topology::FaceId;
use std::sync::Arc;

use glam::DVec3;

use crate::colour::{self, ColourScale, RangeMode};

use super::render::{self, face_flag, Uniforms};
use super::settings::{Quantity, RangeChoice, ScaleChoice};
use super::{learn, overlay, worker, App};

impl App {
    pub(super) fn update_derived(&mut self) {
        let Some(doc) = &self.doc else {
            return;
        };
        let key = (
            doc.generation,
            self.results_generation,
            self.settings.quantity,
            self.settings.method,
            self.settings.compare_with,
            self.settings.smooth_colours,
        );
        if self.derived.key == Some(key) {
            return;
        }
        let results = doc.results.as_ref();
        let sources = colour::Sources {
            curvature: results
                .and_then(|r| r.curvature.get(&self.settings.method).map(|c| c.as_ref())),
            compare: results.and_then(|r| {
                r.curvature
                    .get(&self.settings.compare_with)
                    .map(|c| c.as_ref())
            }),
            labelling: results.map(|r| r.labelling.as_ref()),
        };
        let quantity = self.settings.quantity;
        let values = quantity
            .face_values(&doc.loaded.topology, &sources)
            .into_vec();
        self.derived.corners_f32 = None;
        if self.settings.smooth_colours {
            if let Some(pv) =
                quantity.vertex_values(&sources, doc.loaded.exact.as_deref().map(|e| e.as_slice()))
            {
                let corners = doc
                    .loaded
                    .mesh
                    .faces
                    .iter()
                    .flat_map(|q| q.map(|v| pv[v as usize] as f32))
                    .collect();
                self.derived.corners_f32 = Some(Arc::new(corners));
            }
        }
        self.derived.values_f32 = Arc::new(values.iter().map(|&v| v as f32).collect());
        self.derived.symlog = ScaleChoice::SymLog.mode(quantity, &values);
        self.derived.equalised = ScaleChoice::Equalised.mode(quantity, &values);
        self.derived.values = Arc::new(values);
        self.derived.key = Some(key);
        self.derived.generation = self.generation();
        if !self.settings.lock_range {
            self.range = self.auto_range();
        }
    }

    /// How the settings colour the quantity shown (the range mode before a range is fixed).
    pub fn colouring(&self) -> colour::Colouring {
        colour::Colouring {
            colormap: self.settings.colormap,
            range: match self.settings.range {
                RangeChoice::Percentile => RangeMode::Percentile {
                    low: self.settings.percentile[0],
                    high: self.settings.percentile[1],
                },
                RangeChoice::MinMax => RangeMode::MinMax,
                RangeChoice::Manual => RangeMode::Manual {
                    min: self.settings.manual[0],
                    max: self.settings.manual[1],
                },
            },
            symmetric: self.settings.symmetric,
            scale: self.settings.scale,
        }
    }

    /// The range the settings ask for, from the current values.
    pub fn auto_range(&self) -> (f64, f64) {
        self.colouring()
            .range(self.settings.quantity, &self.derived.values)
    }

    /// Moves the camera (keeping its direction) so that the surface fills the 3D view.
    pub fn fit_view(&mut self) {
        self.level.refit = true;
        let Some(doc) = &self.doc else {
            return;
        };
        let aspect = self
            .viewport_rect
            .map_or(1.6, |r| r.width() as f64 / r.height().max(1.0) as f64);
        // A sample of the vertices (at most 200 000) is plenty to frame.
        let p = &doc.loaded.mesh.positions;
        let step = (p.len() / 200_000).max(1);
        let sample: Vec<DVec3> = p.iter().step_by(step).copied().collect();
        self.camera.frame_points(&sample, aspect);
    }

    /// The colour bar's ticks and their labels: "even"/"odd" for the checkerboard, integers
    /// for labels and BFS order, the scale's ticks otherwise.
    pub fn legend(&self) -> Vec<(f64, String)> {
        let scale = self.scale();
        if self.settings.quantity == Quantity::Checker {
            return vec![(scale.min, "even".into()), (scale.max, "odd".into())];
        }
        let mut ticks = scale.ticks(6);
        if self.settings.quantity.discrete() {
            ticks.retain(|x| x.fract() == 0.0);
            if ticks.is_empty() {
                ticks = vec![scale.min.round(), scale.max.round()];
            }
        }
        let labels = crate::colour::format_ticks(&ticks);
        ticks.into_iter().zip(labels).collect()
    }

    /// The colour scale in use (the shader mirrors it).
    pub fn scale(&self) -> ColourScale {
        // The modes are computed once per values (the library's ScaleChoice::mode, linear
        // for quantities that are not signed), not per frame.
        let mut s = ColourScale::new(self.settings.colormap, self.range.0, self.range.1).with_mode(
            match self.settings.scale {
                ScaleChoice::Linear => colour::ScaleMode::Linear,
                ScaleChoice::SymLog => self.derived.symlog,
                ScaleChoice::Equalised => self.derived.equalised,
            },
        );
        if self.settings.out_of_range_colours {
            s.below = Some([0, 0, 0]);
            s.above = Some([255, 0, 255]);
        }
        s
    }

    pub(super) fn update_gpu_inputs(&mut self) {
        let (map, g, _) = &self.colormap_table;
        if *map != self.settings.colormap || *g == 0 {
            let g = self.generation();
            self.colormap_table = (
                self.settings.colormap,
                g,
                Arc::new(self.settings.colormap.table(colour::TABLE_SIZE)),
            );
        }
        // Fresh generation numbers, taken before the document is borrowed.
        let (g_flags, g_lines) = (self.generation(), self.generation());
        let Some(doc) = &self.doc else {
            return;
        };
        let n = doc.loaded.mesh.faces.len();
        let labelling = doc.results.as_ref().map(|r| r.labelling.clone());
        let seed = labelling.as_ref().map_or(usize::MAX, |l| {
            l.seeds.first().copied().unwrap_or_default().index()
        });
        let fkey = (
            doc.generation,
            self.picked,
            seed,
            self.results_generation,
            self.settings.method,
            self.settings.show_reliability,
            self.settings.show_repaired,
            self.settings.show_from_non_quad,
        );
        if self.flags_key != Some(fkey) {
            let mut flags = vec![0u32; n];
            self.reliability = doc.results.as_ref().and_then(|r| {
                let c = r.curvature.get(&self.settings.method)?;
                Some(crate::gravity::reliability::reliability(
                    &doc.loaded.topology,
                    &doc.loaded.mesh.positions,
                    c,
                ))
            });
            if let (true, Some(rel)) = (self.settings.show_reliability, &self.reliability) {
                for (flag, &u) in flags.iter_mut().zip(&rel.unreliable) {
                    if u {
                        *flag |= face_flag::UNRELIABLE;
                    }
                }
            }
            for (flag, &m) in flags.iter_mut().zip(doc.loaded.marks.iter()) {
                if self.settings.show_repaired && m & worker::MARK_REPAIRED != 0 {
                    *flag |= face_flag::REPAIRED;
                }
                if self.settings.show_from_non_quad && m & worker::MARK_FROM_NON_QUAD != 0 {
                    *flag |= face_flag::FROM_NON_QUAD;
                }
            }
            if seed < n {
                flags[seed] |= face_flag::SEED;
            }
            if let (Some(p), Some(l)) = (self.picked, &labelling) {
                flags[p] |= face_flag::PICKED;
                for f in crate::gravity::labelling::stencil(&doc.loaded.topology, l, FaceId::new(p))
                    .into_iter()
                    .flatten()
                {
                    if f.index() != p {
                        flags[f.index()] |= face_flag::STENCIL;
                    }
                }
            }
            let g = g_flags;
            self.flags = (g, Arc::new(flags));
            // The BFS rank of every face, for the animation.
            let mut rank = vec![0u32; n];
            if let Some(l) = &labelling {
                for (i, &f) in l.bfs_order.iter().enumerate() {
                    rank[f.index()] = i as u32;
                }
            }
            self.rank = (g, Arc::new(rank));
            self.flags_key = Some(fkey);
        }
        let seconds = self.learn.clock.elapsed().as_secs_f64();
        let glyph_key = match (&doc.results, self.learn.cell) {
            (Some(_), Some(cell)) if self.learn.open => Some((
                self.learn.step,
                cell,
                if self.learn.step == learn::Step::Plaquette {
                    (seconds * 30.0) as u64
                } else {
                    0
                },
                self.learn.magnify.to_bits(),
            )),
            _ => None,
        };
        let lkey = (
            doc.generation,
            self.results_generation,
            self.settings.show_clashes,
            glyph_key,
        );
        if self.lines_key != Some(lkey) {
            let mut lines = match &labelling {
                Some(l) => overlay::overlay_lines(&doc.loaded, l, self.settings.show_clashes),
                None => Vec::new(),
            };
            self.glyph_labels.clear();
            if let (Some(results), Some(_)) = (&doc.results, glyph_key) {
                let story = self
                    .learn
                    .story(&doc.loaded, results, self.results_generation)
                    .cloned();
                let (glyphs, labels) = learn::glyphs(
                    &doc.loaded,
                    results,
                    story.as_ref(),
                    self.learn.step,
                    seconds,
                    self.learn.magnify,
                );
                lines.extend(glyphs);
                self.glyph_labels = labels;
            }
            self.lines = (g_lines, Arc::new(lines));
            self.lines_key = Some(lkey);
        }
    }

    /// Everything the 3D view draws this frame, for a target of `size` pixels.
    pub fn frame_data(&self, size: [u32; 2]) -> Option<render::Frame> {
        let doc = self.doc.as_ref()?;
        let aspect = size[0] as f64 / size[1].max(1) as f64;
        let centre = doc.loaded.centre;
        let vp = self.camera.view_projection(aspect) * glam::DMat4::from_translation(centre);
        // A light above-left of the eye, fixed to the camera, so shape always shows.
        let light = self
            .camera
            .view()
            .inverse()
            .transform_vector3(DVec3::new(-0.45, 0.6, 1.0).normalize());
        let scale = self.scale();
        let lin = |c: [u8; 3], on: bool| {
            let [r, g, b] = c.map(colour::srgb_to_linear);
            [r, g, b, if on { 1.0 } else { 0.0 }]
        };
        let step = self.bfs_step.map_or(f32::INFINITY, |s| s as f32);
        // Edges and overlay lines are pulled towards the eye by 0.05 % of the viewing
        // distance; in depth-buffer units that is near/distance of it, so the pull stays
        // the same in space when the camera comes close (and back faces stay hidden).
        let (near, _) = self.camera.clip_planes();
        let pull = (5e-4 * near / self.camera.distance.max(1e-300)) as f32;
        let uniforms = Uniforms {
            view_proj: vp.as_mat4().to_cols_array_2d(),
            light: [light.x as f32, light.y as f32, light.z as f32, 0.25],
            range: [scale.min as f32, scale.max as f32, step, pull],
            below: lin(scale.below.unwrap_or([0; 3]), scale.below.is_some()),
            above: lin(scale.above.unwrap_or([0; 3]), scale.above.is_some()),
            nan: lin(scale.nan, true),
            edge_colour: [0.02, 0.02, 0.02, 0.6],
            // y: 1 when `values` holds four corner values per face (smooth colours).
            // z: the scale (0 linear, 1 symmetric log, 2 equalised), w: the threshold.
            misc: [
                0.0,
                self.derived.corners_f32.is_some() as u8 as f32,
                match scale.mode {
                    colour::ScaleMode::Linear => 0.0,
                    colour::ScaleMode::SymLog { .. } => 1.0,
                    colour::ScaleMode::Equalised { .. } => 2.0,
                },
                match scale.mode {
                    colour::ScaleMode::SymLog { threshold } => threshold as f32,
                    _ => 1.0,
                },
            ],
            knots: match scale.mode {
                colour::ScaleMode::Equalised { knots } => {
                    std::array::from_fn(|i| std::array::from_fn(|k| knots[4 * i + k] as f32))
                }
                _ => [[0.0; 4]; colour::EQUALISE_KNOTS / 4],
            },
        };
        let values = match &self.derived.corners_f32 {
            Some(c) => c.clone(),
            None => self.derived.values_f32.clone(),
        };
        Some(render::Frame {
            uniforms,
            mesh: Some((doc.generation, doc.loaded.upload.clone())),
            values: Some((self.derived.generation, values)),
            flags: Some(self.flags.clone()),
            rank: Some(self.rank.clone()),
            lines: Some(self.lines.clone()),
            colormap: (self.colormap_table.1, self.colormap_table.2.clone()),
            show_edges: self.settings.show_edges,
            coarse: self.moving && self.coarse_while_moving,
            // Linear light: about sRGB (42, 44, 48).
            background: [0.023, 0.025, 0.03],
            size,
        })
    }

    /// Zooms by `factor` towards the surface point under `ndc` (the camera's target moves
    /// with it, so that point stays under the cursor), or about the target when the cursor
    /// is off the surface.
    pub fn zoom_at(&mut self, ndc: [f64; 2], aspect: f64, factor: f64) {
        let hit = self.doc.as_ref().and_then(|doc| {
            let (origin, dir) = self.camera.ray(ndc, aspect);
            doc.loaded.bvh.ray_cast(&doc.loaded.mesh, origin, dir)
        });
        let before = self.camera.distance;
        self.camera.zoom(factor);
        if let Some(h) = hit {
            let k = 1.0 - self.camera.distance / before;
            self.camera.target += (h.point - self.camera.target) * k;
        }
    }

    /// The face under normalised device coordinates in the 3D view.
    pub fn pick_at(&self, ndc: [f64; 2], aspect: f64) -> Option<usize> {
        let doc = self.doc.as_ref()?;
        let (origin, dir) = self.camera.ray(ndc, aspect);
        doc.loaded
            .bvh
            .ray_cast(&doc.loaded.mesh, origin, dir)
            .map(|h| h.face)
    }
}
