"""Rendering: rgb_array frames from the wgpu renderer (lavapipe on CI), human mode's errors."""

import os

import numpy as np
import pytest

import halffield


def test_rgb_array_frame_shape_and_dtype():
    env = halffield.make("against-keeper", render_mode="rgb_array", width=320, height=208)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (208, 320, 3) and frame.dtype == np.uint8
    # Not a blank image: the pitch, the players and the ball give many colours.
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 10
    for _ in range(20):
        env.step(env.action_space.sample())
    assert env.render().shape == (208, 320, 3)


def test_rgb_array_is_deterministic_and_follows_the_state():
    def frame(seed, steps):
        env = halffield.make("empty-goal", render_mode="rgb_array", width=160, height=104, action_space="flat")
        env.reset(seed=seed)
        for _ in range(steps):
            env.step(np.array([0, 100, 0, 0, 0, 0], np.float32))
        return env.render()

    assert frame(1, 30).tobytes() == frame(1, 30).tobytes()
    assert frame(1, 30).tobytes() != frame(1, 0).tobytes()


def test_parallel_env_renders_too():
    env = halffield.parallel_env("2v2", offense_agents=2, render_mode="rgb_array", width=160, height=104)
    env.reset(seed=0)
    assert env.render().shape == (104, 160, 3)


def test_render_before_reset_is_an_error():
    env = halffield.make("empty-goal", render_mode="rgb_array")
    with pytest.raises(halffield.HalffieldError, match="before the first reset"):
        env.render()


def test_human_mode_without_a_display_is_a_clear_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    if os.name != "posix":
        pytest.skip("display detection is for X11/Wayland")
    with pytest.raises(halffield.HalffieldError, match="needs a display"):
        halffield.make("empty-goal", render_mode="human")


def test_human_mode_shows_the_rgb_array_frame_in_a_window(monkeypatch):
    """Under Xvfb (installed by .ci/run) with pygame: the window holds exactly the rgb_array frame."""
    import shutil
    import subprocess
    import time

    pygame = pytest.importorskip("pygame")
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        if os.environ.get("CI"):
            pytest.fail("Xvfb is missing on CI (.ci/run installs it)")
        pytest.skip("no Xvfb")
    display = ":%d" % (90 + os.getpid() % 9)
    proc = subprocess.Popen([xvfb, display, "-screen", "0", "800x600x24"], stderr=subprocess.DEVNULL)
    try:
        time.sleep(1.0)
        monkeypatch.setenv("DISPLAY", display)
        monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
        env = halffield.make("against-keeper", render_mode="human", width=320, height=208)
        env.reset(seed=0)
        for _ in range(5):
            env.step(env.action_space.sample())
        shown = np.transpose(pygame.surfarray.array3d(pygame.display.get_surface()), (1, 0, 2))
        frame = env.unwrapped._native.render(320, 208)
        assert shown.shape == (208, 320, 3)
        assert shown.tobytes() == frame.tobytes()
        env.close()
    finally:
        proc.terminate()
        proc.wait(timeout=10)
