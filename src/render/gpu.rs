//! Headless adapter and device acquisition, and the renderer's error type.
//!
//! # How it works
//! 1. One [`Gpu`] = one wgpu `Instance` + `Adapter` + `Device` + `Queue`, created once and reused for
//!    every frame (device creation costs tens of milliseconds on lavapipe).
//! 2. Headless, no surface is involved: the adapter is requested without a window (the viewer
//!    passes its window's surface to [`Gpu::with_instance`] instead). A hardware adapter is
//!    preferred; if there is none, the fallback (software) adapter is accepted — on Linux that is
//!    Mesa's lavapipe from `mesa-vulkan-drivers`.
//! 3. With no adapter at all, [`RenderError::NoAdapter`] says what to install. `WGPU_BACKEND`,
//!    `WGPU_ADAPTER_NAME` and the other wgpu environment variables are honoured.

use std::path::PathBuf;

/// Everything that can go wrong while rendering or writing frames.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No GPU adapter, not even a software one.
    #[error(
        "no GPU adapter found ({0}). Install a Vulkan driver; with no GPU, the software rasterizer \
         lavapipe works: `apt-get install mesa-vulkan-drivers libvulkan1` (Debian/Ubuntu)"
    )]
    NoAdapter(String),
    /// The adapter refused to create a device.
    #[error("the GPU adapter `{adapter}` could not create a device: {reason}")]
    Device {
        /// Adapter name.
        adapter: String,
        /// wgpu's reason.
        reason: String,
    },
    /// Reading a frame back failed.
    #[error("reading the frame back from the GPU failed: {0}")]
    Readback(String),
    /// A frame size the renderer cannot make.
    #[error("invalid frame size {width}x{height} (each side 1..={max})")]
    Size {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Largest side the device allows.
        max: u32,
    },
    /// An output needs a Cargo feature this build lacks.
    #[error(
        "writing `{path}` needs the `{feature}` feature: rebuild with `--features {feature}` \
         (or write a PNG sequence: an output path without an extension)"
    )]
    FeatureMissing {
        /// Output path.
        path: PathBuf,
        /// Missing feature.
        feature: &'static str,
    },
    /// An output extension nothing writes.
    #[error(
        "unknown output extension `.{ext}` for `{path}`: use a directory (PNG sequence), `.gif` or `.mp4`"
    )]
    UnknownExtension {
        /// Output path.
        path: PathBuf,
        /// Its extension.
        ext: String,
    },
    /// A frame pushed into a sink does not have the sink's size.
    #[error("frame is {got_w}x{got_h} but the output was opened for {want_w}x{want_h}")]
    FrameSize {
        /// Frame width.
        got_w: u32,
        /// Frame height.
        got_h: u32,
        /// Sink width.
        want_w: u32,
        /// Sink height.
        want_h: u32,
    },
    /// A file-system error, with the path involved.
    #[error("{what} `{path}`: {source}")]
    Io {
        /// What was being done.
        what: &'static str,
        /// The path.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// An encoder failed.
    #[error("encoding `{path}` failed: {reason}")]
    Encode {
        /// Output path.
        path: PathBuf,
        /// The encoder's message.
        reason: String,
    },
    /// Nothing to draw or write.
    #[error("{0}")]
    Empty(String),
}

impl From<crate::fsio::WriteError> for RenderError {
    fn from(e: crate::fsio::WriteError) -> RenderError {
        RenderError::Io {
            what: e.what,
            path: e.path,
            source: e.source,
        }
    }
}

/// A device ready for headless rendering.
pub struct Gpu {
    /// The adapter's description (name, backend, device type: `Cpu` for lavapipe).
    pub info: wgpu::AdapterInfo,
    /// Kept alive with the device.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

impl Gpu {
    /// Acquires an adapter (hardware first, then the software fallback) and a device.
    pub fn new() -> Result<Gpu, RenderError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        Gpu::with_instance(&instance, None)
    }

    /// As [`Gpu::new`] on a given instance; with `surface`, only adapters that can present to it
    /// are accepted (the viewer's window).
    pub fn with_instance(
        instance: &wgpu::Instance,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Gpu, RenderError> {
        let request = |force_fallback_adapter| {
            pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter,
                compatible_surface: surface,
                ..Default::default()
            }))
        };
        let adapter = match request(false) {
            Ok(a) => a,
            Err(first) => request(true).map_err(|e| {
                RenderError::NoAdapter(format!("hardware: {first}; software fallback: {e}"))
            })?,
        };
        let info = adapter.get_info();
        let limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("halffield render device"),
            required_features: wgpu::Features::empty(),
            required_limits: limits,
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device {
            adapter: info.name.clone(),
            reason: e.to_string(),
        })?;
        Ok(Gpu {
            info,
            adapter,
            device,
            queue,
        })
    }

    /// "name (backend, device type)", for logs and golden-image provenance.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?})",
            self.info.name, self.info.backend, self.info.device_type
        )
    }
}
