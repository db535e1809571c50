//! The 3D view: camera input, the GPU points, the brush and lasso outlines.

use std::sync::{Arc, Mutex};

use eframe::egui::{self, Color32, PointerButton, Pos2, Rect, Sense, Stroke, Vec2};

use crate::gui::view::camera::{Camera, Projector};
use crate::gui::view::legend::{ColorLegend, legend_ui};
use crate::gui::view::renderer::{FrameParams, GpuScene, callback};
use crate::gui::view::select::ScreenRegion;
use crate::gui::view::tools::{Tool, Tools};

pub struct Viewport {
    pub camera: Camera,
    pub point_size_px: f32,
    /// Where the view was drawn last frame (screen points).
    pub rect: Rect,
    /// `None` without a GL context (tests, or a backend we do not draw on).
    pub gpu: Option<Arc<Mutex<GpuScene>>>,
    /// The brush's index of what is on screen.
    pub screen: crate::gui::view::select::ScreenCache,
    lasso: Vec<Pos2>,
    last_brush_pos: Option<Pos2>,
    brushing: bool,
}

/// What the user did with a labelling tool this frame.
#[derive(Debug, Default)]
pub struct Gestures {
    /// Regions to paint now, in order.
    pub regions: Vec<ScreenRegion>,
    /// The button went up: the stroke is complete.
    pub stroke_ended: bool,
}

impl Viewport {
    pub fn new(has_gl: bool) -> Viewport {
        Viewport {
            camera: Camera::default(),
            point_size_px: 3.0,
            rect: Rect::from_min_size(Pos2::ZERO, Vec2::splat(1.0)),
            gpu: has_gl.then(|| Arc::new(Mutex::new(GpuScene::default()))),
            screen: Default::default(),
            lasso: Vec::new(),
            last_brush_pos: None,
            brushing: false,
        }
    }

    pub fn projector(&self) -> Projector {
        self.camera.projector(self.rect)
    }

    pub fn with_gpu(&self, f: impl FnOnce(&mut GpuScene)) {
        if let Some(gpu) = &self.gpu
            && let Ok(mut g) = gpu.lock()
        {
            f(&mut g);
        }
    }

    pub fn gpu_error(&self) -> Option<String> {
        let gpu = self.gpu.as_ref()?;
        gpu.lock().ok().and_then(|g| g.error.clone())
    }

    /// Draws the view into the rest of `ui` and handles its input.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        tools: &mut Tools,
        has_scene: bool,
        legend: Option<&ColorLegend>,
    ) -> Gestures {
        let (rect, response) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        self.rect = rect;
        let mut gestures = Gestures::default();
        let (pointer, primary_down, modifiers) = ui.input(|i| {
            (
                i.pointer.latest_pos(),
                i.pointer.primary_down(),
                i.modifiers,
            )
        });

        self.camera_input(ui, &response, tools);

        let painting = has_scene && tools.tool != Tool::Navigate && !modifiers.shift;
        let pressed_here = response.is_pointer_button_down_on() && primary_down;
        match tools.tool {
            Tool::Brush | Tool::Grow if painting && pressed_here => {
                if let Some(pos) = pointer {
                    // Dabs along the pointer's path, so a fast stroke has no gaps.
                    let from = self.last_brush_pos.unwrap_or(pos);
                    let step = (tools.radius_px * 0.5).max(1.0);
                    let dabs = ((pos - from).length() / step).ceil().max(1.0) as usize;
                    for k in 1..=dabs {
                        let center = from + (pos - from) * (k as f32 / dabs as f32);
                        gestures.regions.push(ScreenRegion::Circle {
                            center,
                            radius: tools.radius_px,
                        });
                    }
                    self.last_brush_pos = Some(pos);
                    self.brushing = true;
                }
            }
            Tool::Lasso if painting && pressed_here => {
                if let Some(pos) = pointer
                    && self
                        .lasso
                        .last()
                        .is_none_or(|last| (*last - pos).length() > 2.0)
                {
                    self.lasso.push(pos);
                }
                self.brushing = true;
            }
            _ => {}
        }
        if self.brushing && !pressed_here {
            if self.lasso.len() >= 3 {
                gestures
                    .regions
                    .push(ScreenRegion::Polygon(std::mem::take(&mut self.lasso)));
            }
            self.lasso.clear();
            self.last_brush_pos = None;
            self.brushing = false;
            gestures.stroke_ended = true;
        }

        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, Color32::from_rgb(22, 24, 28));
        if let Some(gpu) = &self.gpu
            && has_scene
        {
            let aspect = rect.width() / rect.height().max(1.0);
            let params = FrameParams {
                clip_from_local: self.camera.clip_from_local(aspect),
                point_size_px: self.point_size_px,
                height_band_m: tools.band().unwrap_or((f32::NEG_INFINITY, f32::INFINITY)),
            };
            painter.add(callback(rect, gpu, params));
        }
        let text = Color32::from_gray(200);
        if !has_scene {
            painter.text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "Open a scene: pick one on the left, Ctrl+O, or drop a .ply / .pcd / .las / .laz / .bin here",
                egui::FontId::proportional(16.0),
                text,
            );
        } else if self.gpu.is_none() {
            painter.text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "No OpenGL context: points are not drawn",
                egui::FontId::proportional(16.0),
                text,
            );
        } else if let Some(e) = self.gpu_error() {
            painter.text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                e,
                egui::FontId::proportional(14.0),
                Color32::LIGHT_RED,
            );
        }
        if let Some(legend) = legend {
            legend_ui(&painter, rect, legend);
        }
        let outline = Stroke::new(1.5, Color32::from_rgb(255, 220, 80));
        if self.lasso.len() >= 2 {
            let mut closed = self.lasso.clone();
            closed.push(self.lasso[0]);
            painter.add(egui::Shape::line(closed, outline));
        }
        if matches!(tools.tool, Tool::Brush | Tool::Grow)
            && has_scene
            && let Some(pos) = response.hover_pos()
        {
            painter.circle_stroke(pos, tools.radius_px, outline);
        }
        gestures
    }

    fn camera_input(&mut self, ui: &egui::Ui, response: &egui::Response, tools: &mut Tools) {
        let width = self.rect.width();
        let height = self.rect.height();
        let shift = ui.input(|i| i.modifiers.shift);
        let orbit = response.dragged_by(PointerButton::Secondary)
            || (response.dragged_by(PointerButton::Primary)
                && tools.tool == Tool::Navigate
                && !shift);
        let pan = response.dragged_by(PointerButton::Middle)
            || (response.dragged_by(PointerButton::Primary) && shift);
        if orbit {
            self.camera.orbit(response.drag_delta(), width);
        } else if pan {
            self.camera.pan(response.drag_delta(), height);
        }
        if !response.hovered() {
            return;
        }
        let (scroll, zoom, command, dt, secondary) = ui.input(|i| {
            (
                i.smooth_scroll_delta.y,
                i.zoom_delta(),
                i.modifiers.command,
                i.stable_dt.min(0.1),
                i.pointer.secondary_down(),
            )
        });
        if command && zoom != 1.0 {
            // egui turns Ctrl + wheel into zoom_delta.
            tools.set_radius(tools.radius_px * zoom);
        } else if scroll != 0.0 {
            self.camera.zoom((-scroll * 0.002).exp());
        }
        if secondary {
            let speed = self.camera.distance_m.max(2.0) * 0.8 * dt;
            let axis = |a: egui::Key, b: egui::Key| {
                ui.input(|i| i.key_down(a) as i32 - i.key_down(b) as i32) as f32
            };
            let forward = axis(egui::Key::W, egui::Key::S);
            let right = axis(egui::Key::D, egui::Key::A);
            let up = axis(egui::Key::E, egui::Key::Q);
            if forward != 0.0 || right != 0.0 || up != 0.0 {
                self.camera.fly(forward * speed, right * speed, up * speed);
                ui.ctx().request_repaint();
            }
        }
    }
}
