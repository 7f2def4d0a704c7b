//! Frame sinks: PNG sequences, animated GIF and H.264 MP4, chosen by the output path.
//!
//! # How it works
//! 1. [`open_sink`] looks at the path: no extension → a directory of `frame_00000.png`…; `.gif` →
//!    [`GifSink`]; `.mp4` → [`Mp4Sink`]. GIF and MP4 need the `video` feature; without it (or for an
//!    unknown extension) the error names what to do.
//! 2. Nothing is written under the final name until [`FrameSink::finish`]: files go to a hidden
//!    `.NAME.partial` sibling that is renamed at the end, and a sink dropped without `finish` (an
//!    error, a panic, Ctrl-C unwinding) removes its partial output.
//! 3. MP4: openh264 (built from source by the `openh264` crate; BSD-2, and building H.264 from
//!    source carries no patent licence — Cisco's covers only its own binaries) encodes each frame
//!    to Annex-B NAL units; SPS/PPS go into the `avcC` box, the rest become length-prefixed samples,
//!    IDR frames are sync samples. The bitrate defaults to 2 Mbit/s: openh264's 120 kbit/s default
//!    leaves ghost trails behind moving players.

use std::path::{Path, PathBuf};

use crate::render::frame::Frame;
use crate::render::gpu::RenderError;

/// Something that consumes frames in order.
pub trait FrameSink {
    /// Appends a frame (its size must be the sink's size).
    fn push(&mut self, frame: &Frame) -> Result<(), RenderError>;
    /// Completes the output and moves it to its final name. Returns the final path.
    fn finish(self: Box<Self>) -> Result<PathBuf, RenderError>;
    /// Frames pushed so far.
    fn frames(&self) -> u64;
}

/// Output settings shared by all sinks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VideoConfig {
    /// Frame width, px.
    pub width: u32,
    /// Frame height, px.
    pub height: u32,
    /// Frames per second (HFO's server runs 10 cycles per second).
    pub fps: f64,
    /// H.264 target bitrate, bit/s.
    pub bitrate: u32,
}

impl Default for VideoConfig {
    fn default() -> Self {
        VideoConfig {
            width: 640,
            height: 416,
            fps: 10.0,
            bitrate: 2_000_000,
        }
    }
}

fn io<'a>(what: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> RenderError + 'a {
    move |source| RenderError::Io {
        what,
        path: path.to_path_buf(),
        source,
    }
}

pub use crate::fsio::partial_path;

/// Opens the sink the path's extension asks for.
pub fn open_sink(path: &Path, config: VideoConfig) -> Result<Box<dyn FrameSink>, RenderError> {
    if config.width == 0 || config.height == 0 {
        return Err(RenderError::Size {
            width: config.width,
            height: config.height,
            max: u32::MAX,
        });
    }
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        None => Ok(Box::new(PngSequence::create(path, config)?)),
        #[cfg(feature = "video")]
        Some("gif") => Ok(Box::new(GifSink::create(path, config)?)),
        #[cfg(feature = "video")]
        Some("mp4") => Ok(Box::new(Mp4Sink::create(path, config)?)),
        #[cfg(not(feature = "video"))]
        Some("gif" | "mp4") => Err(RenderError::FeatureMissing {
            path: path.to_path_buf(),
            feature: "video",
        }),
        Some(other) => Err(RenderError::UnknownExtension {
            path: path.to_path_buf(),
            ext: other.to_string(),
        }),
    }
}

fn check_size(frame: &Frame, c: &VideoConfig) -> Result<(), RenderError> {
    if frame.width != c.width || frame.height != c.height {
        return Err(RenderError::FrameSize {
            got_w: frame.width,
            got_h: frame.height,
            want_w: c.width,
            want_h: c.height,
        });
    }
    Ok(())
}

/// A directory of `frame_00000.png`, `frame_00001.png`, … (renamed into place by `finish`).
pub struct PngSequence {
    dir: PathBuf,
    tmp: PathBuf,
    config: VideoConfig,
    n: u64,
    done: bool,
}

impl PngSequence {
    /// Creates the temporary directory next to `dir`.
    pub fn create(dir: &Path, config: VideoConfig) -> Result<PngSequence, RenderError> {
        if dir.is_file() {
            return Err(RenderError::Io {
                what: "the PNG-sequence output is an existing file, not a directory:",
                path: dir.to_path_buf(),
                source: std::io::Error::from(std::io::ErrorKind::AlreadyExists),
            });
        }
        let tmp = partial_path(dir);
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).map_err(io("cannot remove stale", &tmp))?;
        }
        std::fs::create_dir_all(&tmp).map_err(io("cannot create directory", dir))?;
        Ok(PngSequence {
            dir: dir.to_path_buf(),
            tmp,
            config,
            n: 0,
            done: false,
        })
    }
}

impl FrameSink for PngSequence {
    fn push(&mut self, frame: &Frame) -> Result<(), RenderError> {
        check_size(frame, &self.config)?;
        let p = self.tmp.join(format!("frame_{:05}.png", self.n));
        std::fs::write(&p, frame.to_png()?).map_err(io("cannot write", &p))?;
        self.n += 1;
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<PathBuf, RenderError> {
        if self.dir.exists() {
            // Replace an earlier sequence, but never a directory holding anything else.
            let foreign = std::fs::read_dir(&self.dir)
                .map_err(io("cannot read", &self.dir))?
                .filter_map(Result::ok)
                .any(|e| {
                    let n = e.file_name().to_string_lossy().into_owned();
                    !(n.starts_with("frame_") && n.ends_with(".png"))
                });
            if foreign {
                return Err(RenderError::Io {
                    what: "refusing to replace a directory that holds more than frames:",
                    path: self.dir.clone(),
                    source: std::io::Error::from(std::io::ErrorKind::AlreadyExists),
                });
            }
            std::fs::remove_dir_all(&self.dir).map_err(io("cannot replace", &self.dir))?;
        }
        std::fs::rename(&self.tmp, &self.dir).map_err(io("cannot rename into", &self.dir))?;
        self.done = true;
        Ok(self.dir.clone())
    }

    fn frames(&self) -> u64 {
        self.n
    }
}

impl Drop for PngSequence {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}

/// A temporary output file that disappears unless committed.
#[cfg(feature = "video")]
struct PartialFile {
    path: PathBuf,
    tmp: PathBuf,
    done: bool,
}

#[cfg(feature = "video")]
impl PartialFile {
    fn create(path: &Path) -> Result<(PartialFile, std::fs::File), RenderError> {
        let tmp = partial_path(path);
        let f = std::fs::File::create(&tmp).map_err(io("cannot create", path))?;
        Ok((
            PartialFile {
                path: path.to_path_buf(),
                tmp,
                done: false,
            },
            f,
        ))
    }

    /// Flushes the encoder's buffered writer, syncs the temporary file and renames it into place.
    fn commit_buffered(
        &mut self,
        w: std::io::BufWriter<std::fs::File>,
    ) -> Result<PathBuf, RenderError> {
        let path = self.path.clone();
        w.into_inner()
            .map_err(|e| io("cannot write", &path)(e.into_error()))?
            .sync_all()
            .map_err(io("cannot write", &path))?;
        self.commit()
    }

    fn commit(&mut self) -> Result<PathBuf, RenderError> {
        std::fs::rename(&self.tmp, &self.path).map_err(io("cannot rename into", &self.path))?;
        self.done = true;
        Ok(self.path.clone())
    }
}

#[cfg(feature = "video")]
impl Drop for PartialFile {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// An animated GIF (per-frame NeuQuant palette, looping).
#[cfg(feature = "video")]
pub struct GifSink {
    file: PartialFile,
    enc: Option<gif::Encoder<std::io::BufWriter<std::fs::File>>>,
    config: VideoConfig,
    n: u64,
    buf: Vec<u8>,
}

#[cfg(feature = "video")]
impl GifSink {
    /// Opens `path` (through its partial name).
    pub fn create(path: &Path, config: VideoConfig) -> Result<GifSink, RenderError> {
        let (w, h) = (
            u16::try_from(config.width).ok(),
            u16::try_from(config.height).ok(),
        );
        let (Some(w), Some(h)) = (w, h) else {
            return Err(RenderError::Size {
                width: config.width,
                height: config.height,
                max: u16::MAX as u32,
            });
        };
        let (file, f) = PartialFile::create(path)?;
        let enc_err = |e: gif::EncodingError| RenderError::Encode {
            path: path.to_path_buf(),
            reason: e.to_string(),
        };
        let mut enc = gif::Encoder::new(std::io::BufWriter::new(f), w, h, &[]).map_err(enc_err)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(enc_err)?;
        Ok(GifSink {
            file,
            enc: Some(enc),
            config,
            n: 0,
            buf: Vec::new(),
        })
    }
}

#[cfg(feature = "video")]
impl FrameSink for GifSink {
    fn push(&mut self, frame: &Frame) -> Result<(), RenderError> {
        check_size(frame, &self.config)?;
        self.buf.clear();
        self.buf.extend_from_slice(&frame.rgba);
        let mut f = gif::Frame::from_rgba_speed(
            self.config.width as u16,
            self.config.height as u16,
            &mut self.buf,
            10,
        );
        f.delay = (100.0 / self.config.fps.max(0.01))
            .round()
            .clamp(1.0, 65535.0) as u16;
        self.enc
            .as_mut()
            .expect("encoder present until finish")
            .write_frame(&f)
            .map_err(|e| RenderError::Encode {
                path: self.file.path.clone(),
                reason: e.to_string(),
            })?;
        self.n += 1;
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<PathBuf, RenderError> {
        if self.n == 0 {
            return Err(RenderError::Empty("no frames to write".into()));
        }
        let path = self.file.path.clone();
        let enc = self.enc.take().expect("encoder present until finish");
        let w = enc.into_inner().map_err(|e| RenderError::Encode {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        self.file.commit_buffered(w)
    }

    fn frames(&self) -> u64 {
        self.n
    }
}

/// H.264 in an MP4 container (openh264 encoder, `mp4` muxer).
#[cfg(feature = "video")]
pub struct Mp4Sink {
    file: PartialFile,
    writer: Option<mp4::Mp4Writer<std::io::BufWriter<std::fs::File>>>,
    enc: openh264::encoder::Encoder,
    yuv: openh264::formats::YUVBuffer,
    config: VideoConfig,
    n: u64,
    track_added: bool,
    timescale: u32,
    sample_dur: u32,
}

#[cfg(feature = "video")]
fn nal_type(nal: &[u8]) -> u8 {
    nal.first().map(|b| b & 0x1F).unwrap_or(0)
}

#[cfg(feature = "video")]
fn strip_start_code(nal: &[u8]) -> &[u8] {
    if nal.starts_with(&[0, 0, 0, 1]) {
        &nal[4..]
    } else if nal.starts_with(&[0, 0, 1]) {
        &nal[3..]
    } else {
        nal
    }
}

#[cfg(feature = "video")]
impl Mp4Sink {
    /// Opens `path` (through its partial name). Width and height must be even (4:2:0 chroma).
    pub fn create(path: &Path, config: VideoConfig) -> Result<Mp4Sink, RenderError> {
        if !config.width.is_multiple_of(2)
            || !config.height.is_multiple_of(2)
            || config.width > u16::MAX as u32
        {
            return Err(RenderError::Encode {
                path: path.to_path_buf(),
                reason: format!(
                    "H.264 needs even frame sides, got {}x{}",
                    config.width, config.height
                ),
            });
        }
        let enc_err = |e: openh264::Error| RenderError::Encode {
            path: path.to_path_buf(),
            reason: e.to_string(),
        };
        let cfg = openh264::encoder::EncoderConfig::new()
            .bitrate(openh264::encoder::BitRate::from_bps(config.bitrate))
            .max_frame_rate(openh264::encoder::FrameRate::from_hz(config.fps as f32))
            // Bitrate mode with a QP cap, frame skipping off (every frame pushed is a sample).
            // Measured here: HFO scenes are so easy to code that the encoder stays under the
            // target at 120 kbit/s and 2 Mbit/s alike (~45 kbit/s); a decoded frame is within a
            // mean 2.4/255 of its source (tests/render_gpu.rs).
            .rate_control_mode(openh264::encoder::RateControlMode::Bitrate)
            .qp(openh264::encoder::QpRange::new(0, 30))
            .skip_frames(false);
        let enc =
            openh264::encoder::Encoder::with_api_config(openh264::OpenH264API::from_source(), cfg)
                .map_err(enc_err)?;
        let (file, f) = PartialFile::create(path)?;
        let mp4cfg = mp4::Mp4Config {
            major_brand: str::parse("isom").expect("fourcc"),
            minor_version: 512,
            compatible_brands: ["isom", "iso2", "avc1", "mp41"]
                .iter()
                .map(|s| str::parse(s).expect("fourcc"))
                .collect(),
            timescale: 1000,
        };
        let writer =
            mp4::Mp4Writer::write_start(std::io::BufWriter::new(f), &mp4cfg).map_err(|e| {
                RenderError::Encode {
                    path: path.to_path_buf(),
                    reason: e.to_string(),
                }
            })?;
        // Integral sample durations: timescale = fps × 1000 (e.g. 10 fps → 10000, 100 per frame).
        let timescale = ((config.fps * 1000.0).round() as u32).max(1);
        Ok(Mp4Sink {
            file,
            writer: Some(writer),
            enc,
            yuv: openh264::formats::YUVBuffer::new(config.width as usize, config.height as usize),
            config,
            n: 0,
            track_added: false,
            timescale,
            sample_dur: 1000,
        })
    }

    fn mp4_err(&self, e: impl std::fmt::Display) -> RenderError {
        RenderError::Encode {
            path: self.file.path.clone(),
            reason: e.to_string(),
        }
    }
}

#[cfg(feature = "video")]
impl FrameSink for Mp4Sink {
    fn push(&mut self, frame: &Frame) -> Result<(), RenderError> {
        check_size(frame, &self.config)?;
        let (w, h) = (self.config.width as usize, self.config.height as usize);
        self.yuv
            .read_rgba8(openh264::formats::RgbaSliceU8::new(&frame.rgba, (w, h)));
        let bs = self
            .enc
            .encode(&self.yuv)
            .map_err(|e| RenderError::Encode {
                path: self.file.path.clone(),
                reason: e.to_string(),
            })?;
        let (mut sps, mut pps) = (None, None);
        let mut sample = Vec::new();
        let mut sync = false;
        for l in 0..bs.num_layers() {
            let layer = bs.layer(l).expect("layer index in range");
            for i in 0..layer.nal_count() {
                let nal = strip_start_code(layer.nal_unit(i).expect("nal index in range"));
                match nal_type(nal) {
                    7 => sps = Some(nal.to_vec()),
                    8 => pps = Some(nal.to_vec()),
                    t => {
                        sync |= t == 5;
                        sample.extend_from_slice(&(nal.len() as u32).to_be_bytes());
                        sample.extend_from_slice(nal);
                    }
                }
            }
        }
        if !self.track_added {
            let (Some(sps), Some(pps)) = (sps, pps) else {
                return Err(self.mp4_err("the first H.264 frame carried no SPS/PPS"));
            };
            let track = mp4::TrackConfig {
                track_type: mp4::TrackType::Video,
                timescale: self.timescale,
                language: "und".into(),
                media_conf: mp4::MediaConfig::AvcConfig(mp4::AvcConfig {
                    width: w as u16,
                    height: h as u16,
                    seq_param_set: sps,
                    pic_param_set: pps,
                }),
            };
            let r = self
                .writer
                .as_mut()
                .expect("writer present until finish")
                .add_track(&track);
            r.map_err(|e| self.mp4_err(e))?;
            self.track_added = true;
        }
        if sample.is_empty() {
            return Err(self.mp4_err("the encoder skipped a frame"));
        }
        let (bytes, is_sync) = (sample, sync);
        let s = mp4::Mp4Sample {
            start_time: self.n * self.sample_dur as u64,
            duration: self.sample_dur,
            rendering_offset: 0,
            is_sync,
            bytes: mp4::Bytes::from(bytes),
        };
        let r = self
            .writer
            .as_mut()
            .expect("writer present until finish")
            .write_sample(1, &s);
        r.map_err(|e| self.mp4_err(e))?;
        self.n += 1;
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<PathBuf, RenderError> {
        if self.n == 0 {
            return Err(RenderError::Empty("no frames to write".into()));
        }
        let mut w = self.writer.take().expect("writer present until finish");
        w.write_end().map_err(|e| self.mp4_err(e))?;
        self.file.commit_buffered(w.into_writer())
    }

    fn frames(&self) -> u64 {
        self.n
    }
}
