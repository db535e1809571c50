//! Points on the GPU, through an egui paint callback (glow: OpenGL 3 on the
//! desktop, WebGL2 in the browser).
//!
//! Positions are uploaded once per scene; colours live in their own buffer
//! and are rewritten in place, only the span a stroke touched, so brushing a
//! 4M-point scene does not re-send 64 MB a frame.

use std::sync::{Arc, Mutex};

use eframe::egui;
use eframe::egui_glow;
use eframe::glow::{self, HasContext as _};

use crate::gui::view::camera::Mat4;

/// What the UI hands the GPU side; the paint callback drains it.
#[derive(Default)]
pub struct GpuScene {
    renderer: Option<PointRenderer>,
    /// Positions of a newly shown scene.
    pending_positions: Option<Vec<[f32; 3]>>,
    /// Colour spans to write: first point, colours.
    pending_colors: Vec<(usize, Vec<[u8; 4]>)>,
    /// Why nothing can be drawn, once that is known.
    pub error: Option<String>,
}

/// Per-frame values moved into the callback.
#[derive(Clone, Copy, Debug)]
pub struct FrameParams {
    pub clip_from_local: Mat4,
    pub point_size_px: f32,
    pub height_band_m: (f32, f32),
}

impl GpuScene {
    /// Shows a new scene: all positions, all colours.
    pub fn set_scene(&mut self, positions: &[[f32; 3]], colors: Vec<[u8; 4]>) {
        self.pending_positions = Some(positions.to_vec());
        self.pending_colors = vec![(0, colors)];
    }

    /// Rewrites every colour.
    pub fn set_colors(&mut self, colors: Vec<[u8; 4]>) {
        self.pending_colors = vec![(0, colors)];
    }

    /// Rewrites the colours of `first..first + colors.len()`.
    pub fn update_colors(&mut self, first: usize, colors: Vec<[u8; 4]>) {
        self.pending_colors.push((first, colors));
    }

    fn paint(&mut self, gl: &glow::Context, params: &FrameParams, pixels_per_point: f32) {
        if self.error.is_some() {
            return;
        }
        if self.renderer.is_none() {
            match PointRenderer::new(gl) {
                Ok(r) => self.renderer = Some(r),
                Err(e) => {
                    self.error = Some(e);
                    return;
                }
            }
        }
        let Some(renderer) = self.renderer.as_mut() else {
            return;
        };
        if let Some(positions) = self.pending_positions.take() {
            renderer.upload_positions(gl, &positions);
        }
        for (first, colors) in self.pending_colors.drain(..) {
            renderer.upload_colors(gl, first, &colors);
        }
        renderer.draw(gl, params, pixels_per_point);
    }

    pub fn destroy(&mut self, gl: &glow::Context) {
        if let Some(r) = self.renderer.take() {
            r.destroy(gl);
        }
    }
}

/// The paint callback that draws `gpu` into `rect`.
pub fn callback(
    rect: egui::Rect,
    gpu: &Arc<Mutex<GpuScene>>,
    params: FrameParams,
) -> egui::PaintCallback {
    let gpu = Arc::clone(gpu);
    egui::PaintCallback {
        rect,
        callback: Arc::new(egui_glow::CallbackFn::new(move |info, painter| {
            if let Ok(mut gpu) = gpu.lock() {
                gpu.paint(painter.gl(), &params, info.pixels_per_point);
            }
        })),
    }
}

struct PointRenderer {
    program: glow::Program,
    vao: glow::VertexArray,
    positions: glow::Buffer,
    colors: glow::Buffer,
    count: usize,
    color_count: usize,
    desktop_gl: bool,
    u_clip_from_local: Option<glow::UniformLocation>,
    u_point_size: Option<glow::UniformLocation>,
    u_band: Option<glow::UniformLocation>,
}

// SAFETY: a wasm built with atomics (only wasm32 has the feature: the
// worker's threaded module) marks WebGL's handles, JS objects, as not
// Send; that module never draws, and the page's module, where a renderer
// lives on the page's one thread, is built without atomics.
#[cfg(target_feature = "atomics")]
#[allow(unsafe_code)]
unsafe impl Send for PointRenderer {}
#[cfg(target_feature = "atomics")]
#[allow(unsafe_code)]
unsafe impl Sync for PointRenderer {}

const VERTEX: &str = r#"
uniform mat4 u_clip_from_local;
uniform float u_point_size;
uniform vec2 u_band;
in vec3 a_pos;
in vec4 a_color;
out vec4 v_color;
void main() {
    v_color = a_color;
    if (a_pos.z < u_band.x || a_pos.z > u_band.y) {
        // Outside the height band: clipped away.
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
        gl_PointSize = 1.0;
        return;
    }
    gl_Position = u_clip_from_local * vec4(a_pos, 1.0);
    gl_PointSize = u_point_size;
}
"#;

const FRAGMENT: &str = r#"
in vec4 v_color;
out vec4 out_color;
void main() {
    vec2 d = gl_PointCoord - vec2(0.5);
    if (dot(d, d) > 0.25) {
        discard;
    }
    out_color = v_color;
}
"#;

impl PointRenderer {
    fn new(gl: &glow::Context) -> Result<PointRenderer, String> {
        let version = egui_glow::ShaderVersion::get(gl);
        if !version.is_new_shader_interface() {
            return Err(format!(
                "the point viewer needs OpenGL 3 or WebGL2; this context offers {version:?}"
            ));
        }
        let desktop_gl = !matches!(version, egui_glow::ShaderVersion::Es300);
        let header = format!(
            "{}{}",
            version.version_declaration(),
            if desktop_gl {
                ""
            } else {
                "precision highp float;\n"
            }
        );
        // SAFETY: egui calls us on the thread whose GL context is current;
        // every object used is created here, in that context.
        #[allow(unsafe_code)]
        unsafe {
            let program = gl.create_program()?;
            let mut shaders = Vec::new();
            for (kind, body) in [
                (glow::VERTEX_SHADER, VERTEX),
                (glow::FRAGMENT_SHADER, FRAGMENT),
            ] {
                let shader = gl.create_shader(kind)?;
                gl.shader_source(shader, &format!("{header}{body}"));
                gl.compile_shader(shader);
                if !gl.get_shader_compile_status(shader) {
                    return Err(format!("point shader: {}", gl.get_shader_info_log(shader)));
                }
                gl.attach_shader(program, shader);
                shaders.push(shader);
            }
            gl.bind_attrib_location(program, 0, "a_pos");
            gl.bind_attrib_location(program, 1, "a_color");
            gl.link_program(program);
            if !gl.get_program_link_status(program) {
                return Err(format!(
                    "point shader: {}",
                    gl.get_program_info_log(program)
                ));
            }
            for s in shaders {
                gl.detach_shader(program, s);
                gl.delete_shader(s);
            }
            let vao = gl.create_vertex_array()?;
            let positions = gl.create_buffer()?;
            let colors = gl.create_buffer()?;
            gl.bind_vertex_array(Some(vao));
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(positions));
            gl.enable_vertex_attrib_array(0);
            gl.vertex_attrib_pointer_f32(0, 3, glow::FLOAT, false, 12, 0);
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(colors));
            gl.enable_vertex_attrib_array(1);
            gl.vertex_attrib_pointer_f32(1, 4, glow::UNSIGNED_BYTE, true, 4, 0);
            gl.bind_vertex_array(None);
            gl.bind_buffer(glow::ARRAY_BUFFER, None);
            Ok(PointRenderer {
                u_clip_from_local: gl.get_uniform_location(program, "u_clip_from_local"),
                u_point_size: gl.get_uniform_location(program, "u_point_size"),
                u_band: gl.get_uniform_location(program, "u_band"),
                program,
                vao,
                positions,
                colors,
                count: 0,
                color_count: 0,
                desktop_gl,
            })
        }
    }

    fn upload_positions(&mut self, gl: &glow::Context, positions: &[[f32; 3]]) {
        // SAFETY: the context is current (egui's paint callback) and
        // `self.positions` is this renderer's buffer in it.
        #[allow(unsafe_code)]
        unsafe {
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(self.positions));
            gl.buffer_data_u8_slice(
                glow::ARRAY_BUFFER,
                bytemuck::cast_slice(positions),
                glow::STATIC_DRAW,
            );
            gl.bind_buffer(glow::ARRAY_BUFFER, None);
        }
        self.count = positions.len();
    }

    fn upload_colors(&mut self, gl: &glow::Context, first: usize, colors: &[[u8; 4]]) {
        // SAFETY: the context is current, `self.colors` is this renderer's
        // buffer in it, and a partial write stays inside its `color_count`
        // colours (checked).
        #[allow(unsafe_code)]
        unsafe {
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(self.colors));
            if first == 0 && colors.len() != self.color_count {
                // A new size: allocate.
                gl.buffer_data_u8_slice(
                    glow::ARRAY_BUFFER,
                    bytemuck::cast_slice(colors),
                    glow::DYNAMIC_DRAW,
                );
                self.color_count = colors.len();
            } else if first + colors.len() <= self.color_count {
                gl.buffer_sub_data_u8_slice(
                    glow::ARRAY_BUFFER,
                    (first * 4) as i32,
                    bytemuck::cast_slice(colors),
                );
            }
            gl.bind_buffer(glow::ARRAY_BUFFER, None);
        }
    }

    fn draw(&self, gl: &glow::Context, params: &FrameParams, pixels_per_point: f32) {
        let count = self.count.min(self.color_count);
        if count == 0 {
            return;
        }
        // SAFETY: the context is current; the draw reads `count` vertices,
        // no more than either buffer holds.
        #[allow(unsafe_code)]
        unsafe {
            gl.enable(glow::DEPTH_TEST);
            gl.depth_func(glow::LESS);
            gl.depth_mask(true);
            gl.clear_depth_f32(1.0);
            // The scissor is the callback's clip rect: only our rect is cleared.
            gl.clear(glow::DEPTH_BUFFER_BIT);
            gl.disable(glow::BLEND);
            if self.desktop_gl {
                gl.enable(glow::PROGRAM_POINT_SIZE);
            }
            gl.use_program(Some(self.program));
            let m: Vec<f32> = params.clip_from_local.iter().flatten().copied().collect();
            gl.uniform_matrix_4_f32_slice(self.u_clip_from_local.as_ref(), false, &m);
            gl.uniform_1_f32(
                self.u_point_size.as_ref(),
                (params.point_size_px * pixels_per_point).max(1.0),
            );
            gl.uniform_2_f32(
                self.u_band.as_ref(),
                params.height_band_m.0,
                params.height_band_m.1,
            );
            gl.bind_vertex_array(Some(self.vao));
            gl.draw_arrays(glow::POINTS, 0, count as i32);
            gl.bind_vertex_array(None);
            gl.use_program(None);
            gl.disable(glow::DEPTH_TEST);
            gl.enable(glow::BLEND);
        }
    }

    fn destroy(self, gl: &glow::Context) {
        // SAFETY: the context is current and the objects are this
        // renderer's, deleted once (`self` is consumed).
        #[allow(unsafe_code)]
        unsafe {
            gl.delete_program(self.program);
            gl.delete_vertex_array(self.vao);
            gl.delete_buffer(self.positions);
            gl.delete_buffer(self.colors);
        }
    }
}
