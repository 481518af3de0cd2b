"""Matplotlib frames for the ship-env tasks: a side view and the motion with its forecast.

Headless-safe: 'rgb_array' draws on a bare Agg canvas (no pyplot, no display needed);
'human' opens a pyplot window only when a display and an interactive backend exist, and
otherwise warns once and draws off-screen.
"""

from __future__ import annotations

import os
import sys
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ship_env.vessels import DD963

if TYPE_CHECKING:
    from ship_env.envs.task import BatchedTask

#: Backends that cannot show a window (matplotlib's non-interactive ones).
_NON_INTERACTIVE = {"agg", "pdf", "ps", "svg", "cairo", "template", "pgf", "module://matplotlib_inline.backend_inline"}
_SIZE = (6.4, 4.8)  # in; at 100 dpi a 640 x 480 frame
_DPI = 100
_VIEW = 25.0  # m of deck shown either side of the task point
_warned_headless = False


def display_available() -> bool:
    """True when a window can be shown: a display (or macOS/Windows) and an interactive backend."""
    import matplotlib

    has_display = bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) or sys.platform in ("darwin", "win32")
    return has_display and matplotlib.get_backend().lower() not in _NON_INTERACTIVE


class Renderer:
    """Draws env i of a BatchedTask; one figure reused across frames."""

    def __init__(self, task: "BatchedTask", mode: str, fps: int) -> None:
        self.task = task
        self.mode = mode
        self.fps = fps
        self._window = mode == "human" and display_available()
        global _warned_headless
        if mode == "human" and not self._window and not _warned_headless:
            import gymnasium as gym

            _warned_headless = True  # once per process: a training loop must not flood the log
            gym.logger.warn("render_mode='human': no display or a non-interactive matplotlib backend; "
                            "drawing off-screen (use render_mode='rgb_array' to get frames)")
        if self._window:
            import matplotlib.pyplot as plt

            self.fig = plt.figure(figsize=_SIZE, dpi=_DPI)
        else:
            self.fig = Figure(figsize=_SIZE, dpi=_DPI)
            FigureCanvasAgg(self.fig)
        self.ax_side, self.ax_time = self.fig.subplots(2, 1, gridspec_kw={"height_ratios": [1.1, 1.0]})
        self.fig.subplots_adjust(left=0.1, right=0.97, top=0.93, bottom=0.1, hspace=0.35)

    def render(self, i: int) -> np.ndarray | None:
        self._draw_side(i)
        self._draw_time(i)
        self.fig.canvas.draw()
        if self._window:
            import matplotlib.pyplot as plt

            plt.show(block=False)
            plt.pause(1.0 / self.fps)
            return None
        if self.mode == "human":
            return None
        rgba = np.asarray(self.fig.canvas.buffer_rgba())
        return np.ascontiguousarray(rgba[..., :3])

    def close(self) -> None:
        if self._window:
            import matplotlib.pyplot as plt

            plt.close(self.fig)
        self.fig = None

    # ------------------------------------------------------------------ panels
    def _title(self, i: int) -> str:
        t = self.task
        hs, tp, heading, speed = t.motion.sea_params[i]
        return (f"{t.env_id}   t = {t.elapsed[i]:.1f} s   Hs {hs:.2f} m, Tp {tp:.1f} s, "
                f"heading {heading:.0f} deg, {speed:.1f} m/s   predictor: {t.config.predictor}")

    def _draw_side(self, i: int) -> None:
        """Landing: a side view (pitch shows). Crane: looking forward from astern (roll shows,
        the platform stands off the starboard side)."""
        t, ax = self.task, self.ax_side
        ax.clear()
        x_p, y_p = t.point
        z, _, roll, pitch = t.motion.true_now[i]
        h = t.height[i]
        crane = t.env_id.startswith("Crane")
        if crane:
            # Horizontal axis u = -y (starboard to the right); z = z_p + (y - y_p) roll.
            half = 0.5 * DD963.beam
            u_p = -y_p
            u = np.array([-half, half])
            deck = z - (u - u_p) * roll
            lim = (-half - 4.0, half + 14.0)
            xlabel = "m to starboard of the centreline (looking forward)"
        else:
            u_p = x_p
            u = np.array([x_p - _VIEW, x_p + _VIEW])
            deck = z - (u - u_p) * pitch  # pitch + bow down: the deck line through the spot
            lim = (u[0], u[1])
            xlabel = "x from CG (m, + forward)"
        ax.axhspan(-8.0, -4.0, color="tab:cyan", alpha=0.25, zorder=0)  # sea, schematic
        ax.fill_between(u, deck, -8.0, color="0.55", zorder=1)
        ax.plot(u, deck, color="0.2", lw=2, zorder=2)
        ax.axhline(0.0, color="0.6", lw=0.8, ls=":", zorder=0)
        if crane:
            self._draw_crane(ax, u_p, h, lim[1])
        else:
            self._draw_aircraft(ax, u_p, h)
        ax.plot([u_p], [z], marker="v", color="tab:red", ms=8, zorder=4)
        ax.set_xlim(*lim)
        ax.set_ylim(-8.0, 16.0)
        ax.set_xlabel(xlabel, fontsize=8)
        ax.set_ylabel("z (m)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_title(self._title(i), fontsize=7)
        state = "committed" if t.committed[i] else "waiting"
        ax.text(0.01, 0.95, f"{state}, waited {t.time_waited[i]:.1f} s", transform=ax.transAxes,
                fontsize=8, va="top")

    @staticmethod
    def _draw_aircraft(ax: Any, x: float, h: float) -> None:
        # A schematic helicopter: skids at height h, body above, tail boom, rotor disc.
        ax.plot([x - 4, x + 4], [h, h], color="k", lw=2, zorder=3)
        ax.add_patch(_rect(x - 3.5, h + 0.6, 7.0, 2.2, "tab:blue"))
        ax.plot([x + 3.5, x + 9], [h + 1.8, h + 2.2], color="tab:blue", lw=2.5, zorder=3)
        ax.plot([x - 7, x + 7], [h + 3.3, h + 3.3], color="k", lw=1, zorder=3)

    @staticmethod
    def _draw_crane(ax: Any, u: float, h: float, right: float) -> None:
        # The fixed platform off the starboard side, its boom over the cargo point, the
        # wire down to the load.
        base = (right - 4.0, 8.0)
        tip = (u, 14.0)
        ax.add_patch(_rect(base[0] - 2.0, -8.0, 4.0, base[1] + 8.0, "tab:olive"))
        ax.plot([base[0], tip[0]], [base[1], tip[1]], color="tab:orange", lw=3, zorder=3)
        ax.plot([u, u], [tip[1], h + 2.0], color="k", lw=1, zorder=3)
        ax.add_patch(_rect(u - 1.5, h, 3.0, 2.0, "tab:brown"))

    def _draw_time(self, i: int) -> None:
        t, ax = self.task, self.ax_time
        ax.clear()
        hist = t.recent(i) if t.record_history else None
        now = t.elapsed[i]
        if hist is not None:
            tt = hist["t"] - now
            ax.plot(tt, hist["deck_z"], color="0.3", lw=1, label="deck z (true)")
            ax.plot(tt, hist["measured_z"], ".", color="tab:green", ms=2, label="deck z (measured)")
            ax.plot(tt, hist["height"], color="tab:blue", lw=1.2, label="load" if t.env_id.startswith("Crane") else "aircraft")
        if t.config.predictor != "none":
            hz = np.asarray(t.config.horizons)
            mean, std = t.motion.forecast_mean[i, :, 0], t.motion.forecast_std[i, :, 0]
            ax.fill_between(hz, mean - 2 * std, mean + 2 * std, color="tab:orange", alpha=0.3,
                            label="forecast +-2 sd")
            ax.plot(hz, mean, color="tab:orange", marker="o", ms=3, lw=1.2, label=f"forecast ({t.config.predictor})")
        if t.committed[i]:  # where the committed aircraft / load will be (fixed-rate motion)
            ahead = np.linspace(0.0, max(t.config.horizons), 50)
            ax.plot(ahead, t.height[i] + t.velocity[i] * ahead, color="tab:blue", lw=1, ls="--")
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlim(-t.HISTORY, max(t.config.horizons))
        ax.set_xlabel("time from now (s)", fontsize=8)
        ax.set_ylabel("z at the point (m)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=6, loc="upper left", ncol=3)
        ax.grid(alpha=0.3)


def _rect(x: float, y: float, w: float, h: float, color: str) -> Any:
    from matplotlib.patches import Rectangle

    return Rectangle((x, y), w, h, color=color, zorder=3)
