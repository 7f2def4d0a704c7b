//! The window: winit event loop, wgpu surface, egui panels. All other viewer logic is in the
//! GUI-free modules (controller, session, panels, overlay).
//!
//! # How it works
//! 1. [`run`] checks for a display, makes the event loop and hands it an [`App`]; on `resumed`
//!    the window, surface, device ([`Gpu::with_instance`], compatible with the surface), the
//!    scene pipeline and the egui renderer are created for a non-sRGB view of the surface (so the
//!    style's sRGB bytes land unchanged, as in the headless frames).
//! 2. Each `RedrawRequested`: egui lays out the panels and reports the free central rectangle;
//!    buttons and shortcuts become controller inputs; the controller's [`Tick`] advances the
//!    session; the scene is built at the central rectangle's size in physical pixels; one pass
//!    clears the surface and draws the scene into that viewport, a second pass draws egui on top.
//! 3. Zero-sized (minimised) windows skip drawing; a lost or outdated surface is reconfigured.

use std::sync::Arc;
use std::time::Instant;

use winit::application::ApplicationHandler;
use winit::dpi::LogicalSize;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

use crate::hfo::PRESETS;
use crate::hfo::TaskConfig;
use crate::render::style::{Rgba, Style};
use crate::render::{Gpu, ScenePipeline, SceneTarget, read_texture};
use crate::viewer::controller::{Controller, Input, SPEEDS, Speed, Tick};
use crate::viewer::overlay::{Overlays, viewer_scene};
use crate::viewer::panels::{FrameStats, Panel};
use crate::viewer::session::{LiveSession, Session, TRAIL_CYCLES};
use crate::viewer::{POLICIES, ViewerError, ViewerOptions};

/// Keyboard shortcuts: key, its label in the help panel, what it does.
const SHORTCUTS: [(egui::Key, &str, Shortcut); 20] = [
    (
        egui::Key::Space,
        "Space",
        Shortcut::Control(Input::TogglePlay),
    ),
    (egui::Key::S, "S", Shortcut::Control(Input::Step)),
    (egui::Key::ArrowRight, "→", Shortcut::Control(Input::Step)),
    (
        egui::Key::ArrowLeft,
        "←",
        Shortcut::Control(Input::StepBack),
    ),
    (egui::Key::Plus, "+", Shortcut::Control(Input::Faster)),
    (egui::Key::Equals, "=", Shortcut::Control(Input::Faster)),
    (egui::Key::Minus, "-", Shortcut::Control(Input::Slower)),
    (
        egui::Key::Num1,
        "1",
        Shortcut::Control(Input::SetSpeed(crate::viewer::controller::REAL_TIME)),
    ),
    (
        egui::Key::M,
        "M",
        Shortcut::Control(Input::SetSpeed(SPEEDS.len() - 1)),
    ),
    (egui::Key::R, "R", Shortcut::Control(Input::Reset)),
    (
        egui::Key::PageDown,
        "PageDown",
        Shortcut::Control(Input::NextEpisode),
    ),
    (
        egui::Key::PageUp,
        "PageUp",
        Shortcut::Control(Input::PrevEpisode),
    ),
    (egui::Key::K, "K", Shortcut::Overlay(Layer::Kickable)),
    (egui::Key::C, "C", Shortcut::Overlay(Layer::Catchable)),
    (egui::Key::V, "V", Shortcut::Overlay(Layer::Velocity)),
    (egui::Key::T, "T", Shortcut::Overlay(Layer::Trails)),
    (egui::Key::G, "G", Shortcut::Overlay(Layer::Heatmap)),
    (egui::Key::Tab, "Tab", Shortcut::Panels),
    (egui::Key::H, "H / F1", Shortcut::Help),
    (egui::Key::Escape, "Esc / Q", Shortcut::Quit),
];

/// Extra keys with the same effect as a [`SHORTCUTS`] entry.
const ALIASES: [(egui::Key, Shortcut); 2] = [
    (egui::Key::F1, Shortcut::Help),
    (egui::Key::Q, Shortcut::Quit),
];

#[derive(Clone, Copy, Debug, PartialEq)]
enum Layer {
    Kickable,
    Catchable,
    Velocity,
    Trails,
    Heatmap,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Shortcut {
    Control(Input),
    Overlay(Layer),
    Panels,
    Help,
    Quit,
}

impl Shortcut {
    fn describe(self) -> &'static str {
        match self {
            Shortcut::Control(Input::TogglePlay) => "play / pause",
            Shortcut::Control(Input::Step) => "pause and step one cycle",
            Shortcut::Control(Input::StepBack) => "step back one cycle (replay)",
            Shortcut::Control(Input::Faster) => "faster",
            Shortcut::Control(Input::Slower) => "slower",
            Shortcut::Control(Input::SetSpeed(i)) if i == SPEEDS.len() - 1 => "maximum speed",
            Shortcut::Control(Input::SetSpeed(_)) => "real time (10 cycles/s)",
            Shortcut::Control(Input::Reset) => "reset: new seed (live) / first cycle (replay)",
            Shortcut::Control(Input::NextEpisode) => "next episode (replay)",
            Shortcut::Control(Input::PrevEpisode) => "previous episode (replay)",
            Shortcut::Control(Input::Seek(_)) => "seek",
            Shortcut::Overlay(Layer::Kickable) => "kickable areas",
            Shortcut::Overlay(Layer::Catchable) => "goalie catchable area",
            Shortcut::Overlay(Layer::Velocity) => "velocity vectors (to where each would stop)",
            Shortcut::Overlay(Layer::Trails) => "trails",
            Shortcut::Overlay(Layer::Heatmap) => "running position heatmap",
            Shortcut::Panels => "show / hide the panels",
            Shortcut::Help => "this help",
            Shortcut::Quit => "quit",
        }
    }
}

/// The live choices being edited in the top bar.
struct LiveChoice {
    task: String,
    offense: String,
    defense: String,
}

/// Everything the UI reads and changes.
struct Viewer {
    session: Session,
    controller: Controller,
    overlays: Overlays,
    agent: usize,
    help: bool,
    panels: bool,
    choice: Option<LiveChoice>,
    apply_choice: bool,
    quit: bool,
}

impl Viewer {
    fn new(session: Session, speed: usize) -> Viewer {
        let mut controller = session.controller();
        controller.handle(Input::SetSpeed(speed));
        let choice = match &session {
            Session::Live(l) => Some(LiveChoice {
                task: l.task().name.clone(),
                offense: l.offense().into(),
                defense: l.defense().into(),
            }),
            Session::Replay(_) => None,
        };
        Viewer {
            session,
            controller,
            overlays: Overlays::default(),
            agent: 0,
            help: false,
            panels: true,
            choice,
            apply_choice: false,
            quit: false,
        }
    }

    fn shortcut(&mut self, s: Shortcut) {
        match s {
            Shortcut::Control(i) => self.controller.handle(i),
            Shortcut::Overlay(l) => {
                let o = &mut self.overlays;
                let flag = match l {
                    Layer::Kickable => &mut o.kickable,
                    Layer::Catchable => &mut o.catchable,
                    Layer::Velocity => &mut o.velocity,
                    Layer::Trails => &mut o.trails,
                    Layer::Heatmap => &mut o.heatmap,
                };
                *flag = !*flag;
            }
            Shortcut::Panels => self.panels = !self.panels,
            Shortcut::Help => self.help = !self.help,
            Shortcut::Quit => self.quit = true,
        }
    }

    /// A new live match from the edited choices (same seed).
    fn apply_live_choice(&mut self) -> Result<(), ViewerError> {
        self.apply_choice = false;
        let (Some(c), Session::Live(l)) = (&self.choice, &self.session) else {
            return Ok(());
        };
        let task = if c.task == l.task().name {
            l.task().clone()
        } else {
            TaskConfig::preset(&c.task)
                .ok_or_else(|| ViewerError::Options(format!("unknown task `{}`", c.task)))?
        };
        let seed = self.controller.seed();
        self.session = Session::Live(Box::new(LiveSession::new(
            task, &c.offense, &c.defense, seed,
        )?));
        self.agent = 0;
        Ok(())
    }

    /// One frame of UI; returns the free central rectangle (points).
    fn ui(&mut self, ui: &mut egui::Ui, panel: &Panel, stats: &FrameStats) -> egui::Rect {
        if !ui.ctx().egui_wants_keyboard_input() {
            let pressed: Vec<Shortcut> = ui.ctx().input(|i| {
                SHORTCUTS
                    .iter()
                    .map(|(k, _, s)| (*k, *s))
                    .chain(ALIASES)
                    .filter(|(k, _)| i.key_pressed(*k))
                    .map(|(_, s)| s)
                    .collect()
            });
            for s in pressed {
                self.shortcut(s);
            }
        }
        // Transparent panels over a clear of the panel colour: egui then shades only text and
        // widgets, which on lavapipe cut a 1280×800 frame from ~220 ms to ~60 ms.
        let clear = egui::Frame::side_top_panel(ui.style()).fill(egui::Color32::TRANSPARENT);
        egui::Panel::top("controls")
            .frame(clear)
            .show(ui, |ui| self.controls(ui, stats));
        if let Some(t) = self.controller.timeline() {
            let (len, cursor, episodes) = (t.len(), t.cursor(), t.episodes());
            let (episode, cycle) = t.locate(cursor);
            egui::Panel::bottom("timeline").frame(clear).show(ui, |ui| {
                ui.horizontal(|ui| {
                    if ui.button("previous episode").clicked() {
                        self.controller.handle(Input::PrevEpisode);
                    }
                    if ui.button("next episode").clicked() {
                        self.controller.handle(Input::NextEpisode);
                    }
                    ui.label(format!("episode {}/{episodes}, cycle {cycle}", episode + 1));
                    let mut pos = cursor;
                    ui.spacing_mut().slider_width = (ui.available_width() - 80.0).max(100.0);
                    let r = ui
                        .add(egui::Slider::new(&mut pos, 0..=len.saturating_sub(1)).text("cycle"));
                    if r.changed() {
                        self.controller.handle(Input::Seek(pos));
                    }
                });
            });
        }
        if self.panels {
            egui::Panel::left("info")
                .frame(clear)
                .resizable(true)
                .default_size(240.0)
                .show(ui, |ui| self.info(ui, panel));
            egui::Panel::right("observation")
                .frame(clear)
                .resizable(true)
                .default_size(250.0)
                .show(ui, |ui| observation(ui, panel));
        }
        let mut help = self.help;
        egui::Window::new("Keyboard shortcuts")
            .open(&mut help)
            .resizable(false)
            .show(ui.ctx(), |ui| {
                egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
                    for (_, label, s) in SHORTCUTS {
                        ui.monospace(label);
                        ui.label(s.describe());
                        ui.end_row();
                    }
                });
            });
        self.help = help && self.help;
        egui::CentralPanel::no_frame()
            .show(ui, |ui| ui.max_rect())
            .inner
    }

    fn controls(&mut self, ui: &mut egui::Ui, stats: &FrameStats) {
        ui.horizontal_wrapped(|ui| {
            let play = if self.controller.playing() {
                "pause"
            } else {
                "play"
            };
            if ui.button(play).on_hover_text("Space").clicked() {
                self.controller.handle(Input::TogglePlay);
            }
            if ui.button("step").on_hover_text("S or →").clicked() {
                self.controller.handle(Input::Step);
            }
            if self.controller.timeline().is_some()
                && ui.button("back").on_hover_text("←").clicked()
            {
                self.controller.handle(Input::StepBack);
            }
            let mut speed = self.controller.speed_index();
            egui::ComboBox::from_id_salt("speed")
                .selected_text(format!("speed {}", SPEEDS[speed].label()))
                .show_ui(ui, |ui| {
                    for (i, s) in SPEEDS.iter().enumerate() {
                        ui.selectable_value(&mut speed, i, s.label());
                    }
                });
            if speed != self.controller.speed_index() {
                self.controller.handle(Input::SetSpeed(speed));
            }
            let reset = if self.controller.timeline().is_some() {
                "back to start"
            } else {
                "reset (new seed)"
            };
            if ui.button(reset).on_hover_text("R").clicked() {
                self.controller.handle(Input::Reset);
            }
            if let Some(c) = &mut self.choice {
                ui.separator();
                combo(ui, "task", &mut c.task, &PRESETS);
                combo(ui, "offense", &mut c.offense, &POLICIES);
                combo(ui, "defense", &mut c.defense, &POLICIES);
                if ui.button("apply").clicked() {
                    self.apply_choice = true;
                }
            }
            ui.separator();
            let o = &mut self.overlays;
            ui.checkbox(&mut o.kickable, "kickable");
            ui.checkbox(&mut o.catchable, "catchable");
            ui.checkbox(&mut o.velocity, "velocity");
            ui.checkbox(&mut o.trails, "trails");
            ui.checkbox(&mut o.heatmap, "heatmap");
            ui.separator();
            if ui.button("help (H)").clicked() {
                self.help = !self.help;
            }
            ui.label(format!("{:.1} ms/frame", stats.last_interval_ms()));
        });
    }

    fn info(&mut self, ui: &mut egui::Ui, p: &Panel) {
        egui::ScrollArea::vertical().show(ui, |ui| {
            ui.heading("Match");
            egui::Grid::new("match").show(ui, |ui| {
                let mut row = |k: &str, v: String| {
                    ui.label(k);
                    ui.monospace(v);
                    ui.end_row();
                };
                row("cycle", p.cycle.to_string());
                row("episode", (p.episode + 1).to_string());
                row("step", p.episode_step.to_string());
                row("status", p.status.hfo_name().to_string());
                if self.controller.timeline().is_none() {
                    row("seed", self.controller.seed().to_string());
                }
                let speed = match self.controller.speed() {
                    Speed::Max => "max".to_string(),
                    s => format!("{} ({} cycles/s)", s.label(), speed_cycles(s)),
                };
                row("speed", speed);
            });
            ui.separator();
            ui.heading("Score");
            let t = &p.tally;
            ui.label(format!(
                "{} / {} episodes succeeded ({:.1} %)",
                t.successes,
                t.episodes,
                100.0 * t.success_rate()
            ));
            for (name, n) in t.status_counts() {
                ui.monospace(format!("{name:<20} {n}"));
            }
            ui.separator();
            ui.heading("Agent");
            let agents = self.session.agents();
            if agents > 1 {
                let mut k = self.agent;
                egui::ComboBox::from_id_salt("agent")
                    .selected_text(format!("agent {k}"))
                    .show_ui(ui, |ui| {
                        for i in 0..agents {
                            ui.selectable_value(&mut k, i, format!("agent {i}"));
                        }
                    });
                self.agent = k;
            }
            match &p.agent {
                Some(a) => ui.label(a),
                None => ui.label("no controlled agent"),
            };
            if let Some(a) = &p.action {
                ui.label("last action");
                ui.monospace(a.name);
                for (n, v) in &a.params {
                    ui.monospace(format!("  {n:<10} {v:>9.3}"));
                }
            }
            if !p.rewards.is_empty() {
                ui.label("reward");
                for (n, v) in &p.rewards {
                    ui.monospace(format!("  {n:<15} {v:>9.4}"));
                }
            }
        });
    }
}

fn speed_cycles(s: Speed) -> f64 {
    match s {
        Speed::Times(x) => x * crate::viewer::controller::CYCLES_PER_SECOND,
        Speed::Max => f64::INFINITY,
    }
}

fn combo(ui: &mut egui::Ui, label: &str, value: &mut String, options: &[&str]) {
    egui::ComboBox::from_label(label)
        .selected_text(value.as_str())
        .show_ui(ui, |ui| {
            for o in options {
                ui.selectable_value(value, o.to_string(), *o);
            }
        });
}

fn observation(ui: &mut egui::Ui, p: &Panel) {
    ui.heading("Observation");
    ui.label(format!("{} features", p.features.len()));
    egui::ScrollArea::vertical().show(ui, |ui| {
        egui::Grid::new("features").show(ui, |ui| {
            for f in &p.features {
                ui.monospace(f.index.to_string());
                ui.label(&f.name);
                let v = egui::RichText::new(format!("{:>8.4}", f.value)).monospace();
                ui.label(if f.out_of_range {
                    v.color(egui::Color32::LIGHT_RED)
                } else {
                    v
                });
                ui.end_row();
            }
        });
    });
}

/// The window and what draws into it.
struct Screen {
    // Field order is drop order: the surface goes before the window it draws into.
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    view_format: wgpu::TextureFormat,
    gpu: Gpu,
    scene: ScenePipeline,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    window: Arc<Window>,
}

struct App {
    opts: ViewerOptions,
    viewer: Viewer,
    win: Option<Screen>,
    error: Option<ViewerError>,
    frames: u64,
    last_frame: Option<Instant>,
    stats: FrameStats,
    minimised: bool,
}

/// Runs the event loop until the window closes.
pub(super) fn run(opts: ViewerOptions, session: Session) -> Result<(), ViewerError> {
    check_display()?;
    let event_loop = EventLoop::new().map_err(|e| ViewerError::NoDisplay(e.to_string()))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let speed = opts.speed;
    let mut app = App {
        opts,
        viewer: Viewer::new(session, speed),
        win: None,
        error: None,
        frames: 0,
        last_frame: None,
        stats: FrameStats::default(),
        minimised: false,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| ViewerError::Window(e.to_string()))?;
    // Close the window (and the surface first) before reporting.
    app.win = None;
    if let Some(e) = app.error {
        return Err(e);
    }
    if app.opts.stats {
        println!("{}", app.stats.summary());
    }
    Ok(())
}

/// A clear error instead of winit's when there is plainly no window system.
fn check_display() -> Result<(), ViewerError> {
    if cfg!(all(unix, not(target_os = "macos"))) {
        let set = |v: &str| std::env::var_os(v).is_some_and(|s| !s.is_empty());
        if !set("DISPLAY") && !set("WAYLAND_DISPLAY") {
            return Err(ViewerError::NoDisplay(
                "neither DISPLAY nor WAYLAND_DISPLAY is set".into(),
            ));
        }
    }
    Ok(())
}

impl App {
    fn open(&mut self, el: &ActiveEventLoop) -> Result<Screen, ViewerError> {
        let (w, h) = self.opts.size;
        let attrs = Window::default_attributes()
            .with_title("halffield viewer")
            .with_inner_size(LogicalSize::new(w, h))
            .with_min_inner_size(LogicalSize::new(320, 240));
        let window = Arc::new(
            el.create_window(attrs)
                .map_err(|e| ViewerError::Window(e.to_string()))?,
        );
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
                Box::new(el.owned_display_handle()),
            ));
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| ViewerError::Surface(e.to_string()))?;
        let gpu = Gpu::with_instance(&instance, Some(&surface))?;
        let caps = surface.get_capabilities(&gpu.adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| {
                ViewerError::Surface(format!("the adapter {} cannot present", gpu.describe()))
            })?;
        // Draw through a non-sRGB view: colours are written as given, like the headless frames.
        let view_format = format.remove_srgb_suffix();
        let mut usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
        if self.opts.screenshot.is_some() {
            if !caps.usages.contains(wgpu::TextureUsages::COPY_SRC) {
                return Err(ViewerError::Surface(
                    "the window surface cannot be read back for --screenshot (no COPY_SRC)".into(),
                ));
            }
            usage |= wgpu::TextureUsages::COPY_SRC;
        }
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: if self.opts.vsync {
                wgpu::PresentMode::AutoVsync
            } else {
                wgpu::PresentMode::AutoNoVsync
            },
            desired_maximum_frame_latency: 2,
            color_space: wgpu::SurfaceColorSpace::Auto,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: if view_format == format {
                Vec::new()
            } else {
                vec![view_format]
            },
        };
        surface.configure(&gpu.device, &config);
        // Feathered edges on every adapter: one sample per pixel, shared with egui's pass.
        let scene = ScenePipeline::new(&gpu.device, view_format, 1, true);
        let egui_ctx = egui::Context::default();
        let egui_state = egui_winit::State::new(
            egui_ctx,
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.device.limits().max_texture_dimension_2d as usize),
        );
        let egui_renderer = egui_wgpu::Renderer::new(
            &gpu.device,
            view_format,
            egui_wgpu::RendererOptions {
                dithering: false,
                ..Default::default()
            },
        );
        Ok(Screen {
            surface,
            config,
            view_format,
            gpu,
            scene,
            egui_state,
            egui_renderer,
            window,
        })
    }

    fn fail(&mut self, el: &ActiveEventLoop, e: ViewerError) {
        self.error = Some(e);
        el.exit();
    }

    /// One frame. `Ok(false)`: nothing drawn (minimised, or the surface was rebuilt).
    fn redraw(&mut self) -> Result<bool, ViewerError> {
        let Some(win) = self.win.as_mut() else {
            return Ok(false);
        };
        if self.minimised {
            return Ok(false);
        }
        let start = Instant::now();
        let dt = self
            .last_frame
            .map(|t| start.duration_since(t).as_secs_f64());
        self.last_frame = Some(start);
        let v = &mut self.viewer;
        // 1. UI (from the state of the previous frame) and its inputs.
        let panel = v.session.panel(&v.controller, v.agent);
        let raw = win.egui_state.take_egui_input(&win.window);
        let ctx = win.egui_state.egui_ctx().clone();
        let stats = &self.stats;
        let mut central = egui::Rect::NOTHING;
        let out = ctx.run_ui(raw, |ui| central = v.ui(ui, &panel, stats));
        win.egui_state
            .handle_platform_output(&win.window, out.platform_output);
        if v.apply_choice {
            v.apply_live_choice()?;
            v.controller.restart(v.controller.seed());
        }
        // 2. Advance.
        let tick: Tick = v.controller.tick(dt.unwrap_or(0.0));
        v.session.advance(tick, &v.controller)?;
        // 3. Scene in the central rectangle, physical pixels.
        let ppp = out.pixels_per_point;
        let (sw, sh) = (win.config.width, win.config.height);
        let x0 = (central.min.x * ppp).round().clamp(0.0, sw as f32);
        let y0 = (central.min.y * ppp).round().clamp(0.0, sh as f32);
        let x1 = (central.max.x * ppp).round().clamp(x0, sw as f32);
        let y1 = (central.max.y * ppp).round().clamp(y0, sh as f32);
        let (w, h) = ((x1 - x0) as u32, (y1 - y0) as u32);
        let style = Style {
            width: w.max(1),
            height: h.max(1),
            labels: false,
            trail_len: TRAIL_CYCLES,
            line_px: 1.5 * ppp,
            ..Style::default()
        };
        let scene = viewer_scene(
            v.session.track().history(),
            Some(v.session.track().heatmap()),
            v.overlays,
            v.session.config(),
            &style,
        );
        // 4. Draw: scene pass, then egui.
        let frame = match win.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                return Ok(false);
            }
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                win.surface.configure(&win.gpu.device, &win.config);
                return Ok(false);
            }
            wgpu::CurrentSurfaceTexture::Validation => {
                return Err(ViewerError::Surface(
                    "the surface texture failed validation".into(),
                ));
            }
        };
        let view = frame.texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(win.view_format),
            ..Default::default()
        });
        let (device, queue) = (&win.gpu.device, &win.gpu.queue);
        let scenes: Vec<_> = scene.into_iter().filter(|_| w > 0 && h > 0).collect();
        // The panels' background comes from this clear, not from egui: on a CPU adapter egui's
        // textured fill costs ~30× the scene pipeline's per pixel (see `Viewer::ui`).
        let fill = ctx.global_style().visuals.panel_fill;
        let panel_fill = Rgba::rgb(fill.r(), fill.g(), fill.b());
        let ranges = win.scene.upload(device, queue, &scenes);
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("halffield viewer frame"),
        });
        win.scene.encode_pass(
            &mut enc,
            &SceneTarget {
                view: &view,
                resolve: None,
                viewport: Some([x0, y0, w as f32, h as f32]),
            },
            panel_fill,
            ranges.first().cloned().unwrap_or(0..0),
        );
        let jobs = ctx.tessellate(out.shapes, ppp);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [sw, sh],
            pixels_per_point: ppp,
        };
        for (id, deltas) in &out.textures_delta.set {
            for delta in deltas {
                win.egui_renderer.update_texture(device, queue, *id, delta);
            }
        }
        let extra = win
            .egui_renderer
            .update_buffers(device, queue, &mut enc, &jobs, &screen);
        {
            let pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("halffield egui pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
            win.egui_renderer
                .render(&mut pass.forget_lifetime(), &jobs, &screen);
        }
        queue.submit(extra.into_iter().chain([enc.finish()]));
        for id in &out.textures_delta.free {
            win.egui_renderer.free_texture(id);
        }
        self.frames += 1;
        let last = self
            .opts
            .exit_after_frames
            .is_some_and(|n| self.frames >= n);
        if let (true, Some(path)) = (last, &self.opts.screenshot) {
            read_texture(device, queue, &frame.texture)?.save_png(path)?;
        }
        win.window.pre_present_notify();
        queue.present(frame);
        let work = start.elapsed().as_secs_f64() * 1000.0;
        self.stats.push(dt.map(|d| d * 1000.0), work, tick.cycles);
        if last {
            self.viewer.quit = true;
        }
        Ok(true)
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.win.is_some() {
            return;
        }
        match self.open(el) {
            Ok(w) => {
                w.window.request_redraw();
                self.win = Some(w);
            }
            Err(e) => self.fail(el, e),
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(win) = self.win.as_mut() else {
            return;
        };
        let response = win.egui_state.on_window_event(&win.window, &event);
        if response.repaint {
            win.window.request_redraw();
        }
        match event {
            WindowEvent::CloseRequested | WindowEvent::Destroyed => el.exit(),
            WindowEvent::Resized(size) => {
                self.minimised = size.width == 0 || size.height == 0;
                if !self.minimised {
                    win.config.width = size.width;
                    win.config.height = size.height;
                    win.surface.configure(&win.gpu.device, &win.config);
                    win.window.request_redraw();
                }
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.redraw() {
                    self.fail(el, e);
                } else if self.viewer.quit {
                    el.exit();
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, el: &ActiveEventLoop) {
        let Some(win) = self.win.as_ref() else {
            return;
        };
        // Keep drawing while something moves (or frames are being counted); otherwise sleep
        // until an input event asks for a repaint.
        let busy = self.viewer.controller.playing() || self.opts.exit_after_frames.is_some();
        if busy && !self.minimised {
            el.set_control_flow(ControlFlow::Poll);
            win.window.request_redraw();
        } else {
            el.set_control_flow(ControlFlow::Wait);
        }
    }
}
