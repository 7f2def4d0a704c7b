//! `Renderer::render(&Scene) -> Frame`: draw into an off-screen MSAA texture and read it back.
//!
//! # How it works
//! 1. The scene is triangulated on the CPU (`tess.rs`) into one vertex buffer.
//! 2. A render pass clears an `Rgba8Unorm` texture to the background and draws the triangles
//!    (straight-alpha blending). Edges are anti-aliased by 4× MSAA (resolved by the pass) or, on
//!    CPU adapters where the resolve dominates, by 1-px alpha fringes added at triangulation
//!    ([`AntiAliasing`]).
//! 3. `copy_texture_to_buffer` copies the resolved texture into a `MAP_READ` staging buffer, with
//!    rows padded to 256 bytes as wgpu requires.
//! 4. [`Renderer::render_batch`] submits up to [`Renderer::batch_size`] frames (one command
//!    buffer each) that copy into one staging buffer, then maps it once, so that on a GPU long
//!    exports are not bound by a stall per frame (on CPU adapters the batch is 1: see `with_gpu`).
//! 5. Exactly one function, `read_back`, maps, polls, strips the row padding and unmaps.
//! 6. Steps 1–2 live in [`ScenePipeline`], which draws into any texture view of its format: the
//!    off-screen target here, the window's surface in the viewer (one drawing of the field for
//!    both).
//!
//! Colours are written unconverted (no sRGB target), so a solid fill reads back as the exact
//! [`crate::render::Rgba`] of the style, and blending happens on the stored sRGB values like most 2D
//! toolkits do.

use std::ops::Range;
use std::path::Path;

use crate::render::gpu::{Gpu, RenderError};
use crate::render::scene::Scene;
use crate::render::style::Rgba;
use crate::render::tess::{Vertex, tessellate_into};

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

const SHADER: &str = r#"
struct VsOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_main(@location(0) pos: vec2<f32>, @location(1) color: vec4<f32>) -> VsOut {
    var o: VsOut;
    o.pos = vec4<f32>(pos, 0.0, 1.0);
    o.color = color;
    return o;
}

@fragment
fn fs_main(i: VsOut) -> @location(0) vec4<f32> {
    return i.color;
}
"#;

/// An RGBA8 image read back from the GPU (rows top to bottom, no padding).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frame {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// `width * height * 4` bytes, sRGB, straight alpha.
    pub rgba: Vec<u8>,
}

impl Frame {
    /// The pixel at (x, y) (x right, y down).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * self.width + x) * 4) as usize;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }

    /// Encodes as PNG bytes (fast compression: export speed matters more than size).
    pub fn to_png(&self) -> Result<Vec<u8>, RenderError> {
        use image::ImageEncoder;
        use image::codecs::png::{CompressionType, FilterType, PngEncoder};
        let mut out = Vec::with_capacity(self.rgba.len() / 4);
        PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Sub)
            .write_image(
                &self.rgba,
                self.width,
                self.height,
                image::ExtendedColorType::Rgba8,
            )
            .map_err(|e| RenderError::Encode {
                path: "<png>".into(),
                reason: e.to_string(),
            })?;
        Ok(out)
    }

    /// Writes a PNG file (through a temporary name, renamed when complete).
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<(), RenderError> {
        let path = path.as_ref();
        let bytes = self.to_png()?;
        Ok(crate::fsio::write_atomic(path, &bytes)?)
    }
}

/// How edges are smoothed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AntiAliasing {
    /// [`AntiAliasing::Msaa4`] on hardware adapters, [`AntiAliasing::Feather`] on CPU adapters
    /// (lavapipe), where the MSAA resolve alone costs ~5 ms per 640×416 frame and caps exports
    /// near 150 frames/s against ~600 with feathering (`cargo bench --bench render`).
    #[default]
    Auto,
    /// 4× multisampling, resolved by the render pass.
    Msaa4,
    /// Single-sampled; every edge gets a 1-px alpha fringe on the CPU (epaint's feathering).
    Feather,
    /// Neither (aliased edges).
    None,
}

/// Bytes per row of a copy, padded to wgpu's 256-byte `COPY_BYTES_PER_ROW_ALIGNMENT`.
fn padded_row(width: u32) -> u32 {
    (width * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
}

struct Targets {
    width: u32,
    height: u32,
    msaa: Option<wgpu::TextureView>,
    resolve: wgpu::Texture,
    resolve_view: wgpu::TextureView,
}

/// Where [`ScenePipeline::encode_pass`] draws.
pub struct SceneTarget<'a> {
    /// The colour attachment (multisampled when the pipeline is).
    pub view: &'a wgpu::TextureView,
    /// The single-sampled texture an MSAA attachment resolves into.
    pub resolve: Option<&'a wgpu::TextureView>,
    /// The pixel rectangle `[x, y, width, height]` the scene maps onto (`None`: the whole
    /// attachment). Outside it the attachment is only cleared.
    pub viewport: Option<[f32; 4]>,
}

/// The scene's render pipeline for one colour format and sample count, with its vertex buffer:
/// the one drawing code of the headless [`Renderer`] and of the viewer's window.
pub struct ScenePipeline {
    pipeline: wgpu::RenderPipeline,
    feather: bool,
    vertices: Option<(wgpu::Buffer, u64)>,
    scratch: Vec<Vertex>,
}

impl ScenePipeline {
    /// A pipeline drawing into `format` targets with `samples` samples; `feather` adds the 1-px
    /// alpha fringes ([`AntiAliasing::Feather`]).
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        samples: u32,
        feather: bool,
    ) -> ScenePipeline {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("halffield scene shader"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("halffield scene pipeline layout"),
            bind_group_layouts: &[],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![0 => Float32x2, 1 => Unorm8x4];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("halffield scene pipeline"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState {
                count: samples,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        ScenePipeline {
            pipeline,
            feather,
            vertices: None,
            scratch: Vec::new(),
        }
    }

    /// Triangulates `scenes` into the vertex buffer (written through `queue`) and returns each
    /// scene's vertex range, for [`ScenePipeline::encode_pass`].
    pub fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scenes: &[Scene],
    ) -> Vec<Range<u32>> {
        self.scratch.clear();
        let mut ranges = Vec::with_capacity(scenes.len());
        for s in scenes {
            let start = self.scratch.len() as u32;
            tessellate_into(s, &mut self.scratch, self.feather);
            ranges.push(start..self.scratch.len() as u32);
        }
        let vbytes: &[u8] = bytemuck::cast_slice(&self.scratch);
        let vbuf = buffer(
            device,
            &mut self.vertices,
            (vbytes.len() as u64).max(4),
            "halffield vertex buffer",
            wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        );
        if !vbytes.is_empty() {
            queue.write_buffer(&vbuf, 0, vbytes);
        }
        ranges
    }

    /// Records one render pass that clears `target` to `background` and draws the uploaded
    /// vertices `range` (one scene) into its viewport.
    pub fn encode_pass(
        &self,
        enc: &mut wgpu::CommandEncoder,
        target: &SceneTarget<'_>,
        background: Rgba,
        range: Range<u32>,
    ) {
        let bg = background.to_f32();
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("halffield scene pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target.view,
                depth_slice: None,
                resolve_target: target.resolve,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: bg[0] as f64,
                        g: bg[1] as f64,
                        b: bg[2] as f64,
                        a: bg[3] as f64,
                    }),
                    // The MSAA samples are only needed until the resolve.
                    store: if target.resolve.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            ..Default::default()
        });
        if let (false, Some((vbuf, _))) = (range.is_empty(), &self.vertices) {
            if let Some([x, y, w, h]) = target.viewport {
                pass.set_viewport(x, y, w, h, 0.0, 1.0);
            }
            pass.set_pipeline(&self.pipeline);
            pass.set_vertex_buffer(0, vbuf.slice(..));
            pass.draw(range, 0..1);
        }
    }
}

/// A headless renderer: one device, one pipeline, reusable targets and buffers.
pub struct Renderer {
    gpu: Gpu,
    aa: AntiAliasing,
    batch: usize,
    pipeline: ScenePipeline,
    samples: u32,
    targets: Option<Targets>,
    staging: Option<(wgpu::Buffer, u64)>,
}

impl Renderer {
    /// Frames per readback in [`Renderer::render_batch`] on a hardware GPU.
    pub const BATCH: usize = 16;

    /// A renderer on a new device (see [`Gpu::new`]) with [`AntiAliasing::Auto`].
    pub fn new() -> Result<Renderer, RenderError> {
        Renderer::with_gpu(Gpu::new()?, AntiAliasing::Auto)
    }

    /// A renderer on a new device with the given anti-aliasing.
    pub fn with_antialiasing(aa: AntiAliasing) -> Result<Renderer, RenderError> {
        Renderer::with_gpu(Gpu::new()?, aa)
    }

    /// A renderer on an existing device.
    pub fn with_gpu(gpu: Gpu, aa: AntiAliasing) -> Result<Renderer, RenderError> {
        let flags = gpu.adapter.get_texture_format_features(FORMAT).flags;
        let aa = match aa {
            AntiAliasing::Auto if gpu.info.device_type == wgpu::DeviceType::Cpu => {
                AntiAliasing::Feather
            }
            AntiAliasing::Auto => AntiAliasing::Msaa4,
            AntiAliasing::Msaa4 if !flags.sample_count_supported(4) => AntiAliasing::Feather,
            other => other,
        };
        let samples = if aa == AntiAliasing::Msaa4 { 4 } else { 1 };
        let pipeline =
            ScenePipeline::new(&gpu.device, FORMAT, samples, aa == AntiAliasing::Feather);
        // On a CPU adapter the "GPU" writes into the same caches the readback reads from: one
        // frame (1 MB at 640×416) per readback stays in cache, 16 do not, and measured 838 vs
        // ~400 frames/s on lavapipe. A real GPU gains from fewer stalls instead.
        let batch = if gpu.info.device_type == wgpu::DeviceType::Cpu {
            1
        } else {
            Self::BATCH
        };
        Ok(Renderer {
            gpu,
            aa,
            batch,
            pipeline,
            samples,
            targets: None,
            staging: None,
        })
    }

    /// The device in use.
    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    /// MSAA sample count (4 with [`AntiAliasing::Msaa4`], else 1).
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// Frames per readback (1 on CPU adapters, [`Renderer::BATCH`] otherwise).
    pub fn batch_size(&self) -> usize {
        self.batch
    }

    /// The anti-aliasing in use (`Auto` resolved).
    pub fn antialiasing(&self) -> AntiAliasing {
        self.aa
    }

    /// Renders one scene.
    pub fn render(&mut self, scene: &Scene) -> Result<Frame, RenderError> {
        let mut v = self.render_batch(std::slice::from_ref(scene))?;
        v.pop()
            .ok_or_else(|| RenderError::Readback("no frame came back".into()))
    }

    /// Renders scenes of one size, [`Renderer::batch_size`] per readback.
    pub fn render_batch(&mut self, scenes: &[Scene]) -> Result<Vec<Frame>, RenderError> {
        let mut out = Vec::with_capacity(scenes.len());
        for chunk in scenes.chunks(self.batch) {
            self.render_chunk(chunk, &mut out)?;
        }
        Ok(out)
    }

    fn ensure_targets(&mut self, width: u32, height: u32) -> Result<(), RenderError> {
        let max = self.gpu.device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::Size { width, height, max });
        }
        if matches!(&self.targets, Some(t) if t.width == width && t.height == height) {
            return Ok(());
        }
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let desc = |label, samples, usage| wgpu::TextureDescriptor {
            label: Some(label),
            size,
            mip_level_count: 1,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage,
            view_formats: &[],
        };
        let msaa = (self.samples > 1).then(|| {
            self.gpu
                .device
                .create_texture(&desc(
                    "halffield msaa target",
                    self.samples,
                    wgpu::TextureUsages::RENDER_ATTACHMENT,
                ))
                .create_view(&Default::default())
        });
        let resolve = self.gpu.device.create_texture(&desc(
            "halffield resolve target",
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        ));
        let resolve_view = resolve.create_view(&Default::default());
        self.targets = Some(Targets {
            width,
            height,
            msaa,
            resolve,
            resolve_view,
        });
        Ok(())
    }

    fn render_chunk(&mut self, scenes: &[Scene], out: &mut Vec<Frame>) -> Result<(), RenderError> {
        let Some(first) = scenes.first() else {
            return Ok(());
        };
        let (width, height) = (first.width, first.height);
        if let Some(s) = scenes
            .iter()
            .find(|s| (s.width, s.height) != (width, height))
        {
            return Err(RenderError::FrameSize {
                got_w: s.width,
                got_h: s.height,
                want_w: width,
                want_h: height,
            });
        }
        self.ensure_targets(width, height)?;
        // 1. Triangulate every scene into one vertex buffer.
        let ranges = self
            .pipeline
            .upload(&self.gpu.device, &self.gpu.queue, scenes);
        let device = &self.gpu.device;
        let frame_bytes = padded_row(width) as u64 * height as u64;
        let staging = buffer(
            device,
            &mut self.staging,
            frame_bytes * scenes.len() as u64,
            "halffield readback buffer",
            wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        );
        let t = self.targets.as_ref().expect("targets were just ensured");
        // 2–3. One pass and one copy per frame, one submission per frame (lavapipe runs several
        // passes in one command buffer markedly slower than the same passes submitted apart),
        // and a single map and wait for the whole batch.
        for (k, (s, range)) in scenes.iter().zip(&ranges).enumerate() {
            let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("halffield frame encoder"),
            });
            let target = match &t.msaa {
                Some(m) => SceneTarget {
                    view: m,
                    resolve: Some(&t.resolve_view),
                    viewport: None,
                },
                None => SceneTarget {
                    view: &t.resolve_view,
                    resolve: None,
                    viewport: None,
                },
            };
            self.pipeline
                .encode_pass(&mut enc, &target, s.background, range.clone());
            enc.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture: &t.resolve,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &staging,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: k as u64 * frame_bytes,
                        bytes_per_row: Some(padded_row(width)),
                        rows_per_image: Some(height),
                    },
                },
                wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
            );
            self.gpu.queue.submit([enc.finish()]);
        }
        read_back(&self.gpu.device, &staging, scenes.len(), width, height, out)
    }
}

/// `slot`'s buffer if it holds `need` bytes, else a new one (power-of-two capacity, ≥ 64 KiB).
fn buffer(
    device: &wgpu::Device,
    slot: &mut Option<(wgpu::Buffer, u64)>,
    need: u64,
    label: &'static str,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    if let Some((b, cap)) = slot
        && *cap >= need
    {
        return b.clone();
    }
    let cap = need.next_power_of_two().max(1 << 16);
    let b = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: cap,
        usage,
        mapped_at_creation: false,
    });
    *slot = Some((b.clone(), cap));
    b
}

/// The one place that maps the staging buffer, waits, strips the 256-byte row padding and unmaps.
fn read_back(
    device: &wgpu::Device,
    staging: &wgpu::Buffer,
    frames: usize,
    width: u32,
    height: u32,
    out: &mut Vec<Frame>,
) -> Result<(), RenderError> {
    let padded = padded_row(width) as usize;
    let row = width as usize * 4;
    let total = (padded * height as usize * frames) as u64;
    let slice = staging.slice(..total);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    rx.recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    {
        let view = slice
            .get_mapped_range()
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        for k in 0..frames {
            let base = k * padded * height as usize;
            let mut rgba = Vec::with_capacity(row * height as usize);
            for y in 0..height as usize {
                let s = base + y * padded;
                rgba.extend_from_slice(&view[s..s + row]);
            }
            out.push(Frame {
                width,
                height,
                rgba,
            });
        }
    }
    staging.unmap();
    Ok(())
}

/// Reads a single-sampled 8-bit RGBA or BGRA texture made with `COPY_SRC` (e.g. a window's
/// surface texture before it is presented) back as an RGBA [`Frame`].
pub fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Result<Frame, RenderError> {
    use wgpu::TextureFormat as F;
    let bgra = match texture.format() {
        F::Rgba8Unorm | F::Rgba8UnormSrgb => false,
        F::Bgra8Unorm | F::Bgra8UnormSrgb => true,
        other => {
            return Err(RenderError::Readback(format!(
                "cannot read a {other:?} texture back (8-bit RGBA or BGRA only)"
            )));
        }
    };
    let (width, height) = (texture.width(), texture.height());
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("halffield capture buffer"),
        size: padded_row(width) as u64 * height as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("halffield capture encoder"),
    });
    enc.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &staging,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded_row(width)),
                rows_per_image: Some(height),
            },
        },
        texture.size(),
    );
    queue.submit([enc.finish()]);
    let mut out = Vec::with_capacity(1);
    read_back(device, &staging, 1, width, height, &mut out)?;
    let mut frame = out
        .pop()
        .ok_or_else(|| RenderError::Readback("no frame came back".into()))?;
    if bgra {
        frame.rgba.chunks_exact_mut(4).for_each(|px| px.swap(0, 2));
    }
    Ok(frame)
}

#[cfg(test)]
mod tests {
    use super::padded_row;

    #[test]
    fn rows_pad_to_256_bytes() {
        assert_eq!(padded_row(64), 256);
        assert_eq!(padded_row(65), 512);
        assert_eq!(padded_row(640), 2560);
        assert_eq!(padded_row(1), 256);
    }
}
