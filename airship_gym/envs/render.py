"""Rendering: side and top views of the deformed hull, the control positions, and the
bending moment along the hull against the wrinkling moment (matplotlib, imported here only).

The elastic deflection u(eps) = sum_i q_i psi_i(eps) (lateral q_1..q_N in the top view,
vertical q_{N+1}..q_2N in the side view; z down, drawn with down at the bottom) is exaggerated
by one fixed factor per model, stated in the frame: the factor that draws the deflection of
mode 1 at the wrinkling limit as 5 % of the hull length.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["Renderer", "require_matplotlib", "RENDER_HINT"]

WIDTH, HEIGHT, DPI = 640, 480, 100
RENDER_HINT = ('rendering needs matplotlib: pip install "airship_gym[render]" (matplotlib; '
               "moviepy too, for gymnasium's RecordVideo)")


def require_matplotlib() -> None:
    """Raise Gymnasium's ``DependencyNotInstalled`` with the install hint when matplotlib
    cannot be imported (the environments render through it)."""
    try:
        import matplotlib  # noqa: F401
    except ImportError as exc:
        from gymnasium.error import DependencyNotInstalled

        raise DependencyNotInstalled(f"{RENDER_HINT} ({exc})") from exc


class Renderer:
    def __init__(self, core, human: bool = False):
        from matplotlib.figure import Figure

        self.core = core
        self.human = human
        d = core.drawing
        self.d = d
        L = d.eps[-1]
        # q_1 at which mode 1 alone reaches M_w somewhere -> its largest deflection there
        q1 = core.q_ref[0]
        u1 = np.max(np.abs(q1 * d.psi[0])) if d.psi.size else 0.0
        self.scale = float(0.05 * L / u1) if u1 > 0 else 1.0
        if human:
            import matplotlib.pyplot as plt

            self.plt = plt
            self.fig = plt.figure(figsize=(WIDTH / DPI, HEIGHT / DPI), dpi=DPI)
        else:
            self.plt = None
            self.fig = Figure(figsize=(WIDTH / DPI, HEIGHT / DPI), dpi=DPI)
            from matplotlib.backends.backend_agg import FigureCanvasAgg

            FigureCanvasAgg(self.fig)
        gs = self.fig.add_gridspec(2, 2, height_ratios=[1.3, 1], hspace=0.35, wspace=0.18,
                                   left=0.08, right=0.98, top=0.86, bottom=0.09)
        self.ax_side = self.fig.add_subplot(gs[0, 0])
        self.ax_top = self.fig.add_subplot(gs[0, 1])
        self.ax_load = self.fig.add_subplot(gs[1, :])
        x = d.eps_cv - d.eps         # body x, positive to the nose
        self.x = x
        R = d.R
        ext = 1.2 * max(R.max(), d.fin_span)
        self.lines = {}
        for ax, name in ((self.ax_side, "side view (up = -z)"), (self.ax_top, "top view")):
            ax.plot(x, R, color="0.75", lw=0.8, ls="--")
            ax.plot(x, -R, color="0.75", lw=0.8, ls="--")
            up, = ax.plot(x, R, color="tab:blue", lw=1.5)
            lo, = ax.plot(x, -R, color="tab:blue", lw=1.5)
            axis, = ax.plot(x, 0 * x, color="tab:red", lw=0.8)
            flap, = ax.plot([], [], color="tab:orange", lw=3)
            fins = [ax.plot([], [], color="tab:blue", lw=1)[0] for _ in (1, -1)]
            self.lines[name] = (up, lo, axis, flap, fins)
            ax.set_xlim(x.min() - 2, x.max() + 2)
            ax.set_ylim(-ext, ext)
            ax.set_aspect("equal", adjustable="box")
            ax.set_title(f"{name}, deflection x{self.scale:.0f}", fontsize=8)
            ax.set_xlabel("body x [m] (nose right)", fontsize=7)
            ax.tick_params(labelsize=7)
        le = core.loads
        self.ax_load.plot(d.eps_cv - le.eps, le.M_w / 1e3, color="tab:red", lw=1,
                          label="wrinkling M_w")
        self.mline, = self.ax_load.plot(d.eps_cv - le.eps, 0 * le.eps, color="tab:blue",
                                        lw=1.5, label="|M_b|")
        self.ax_load.set_xlim(x.min() - 2, x.max() + 2)
        self.ax_load.set_ylim(0, 1.1 * le.M_w.max() / 1e3)
        self.ax_load.set_xlabel("body x [m] (nose right)", fontsize=7)
        self.ax_load.set_ylabel("kN m", fontsize=7)
        self.ax_load.tick_params(labelsize=7)
        self.ax_load.legend(fontsize=7, loc="upper left")
        self.title = self.fig.suptitle("", fontsize=8)

    def _outline(self, name, u, flap_angle):
        up, lo, axis, flap, fins = self.lines[name]
        d = self.d
        c = self.scale * u
        up.set_ydata(c + d.R)
        lo.set_ydata(c - d.R)
        axis.set_ydata(c)
        # the X-tail fins, projected (45 deg): root LE, tip LE, tip TE, root TE
        e_rl, e_rt, e_tl, e_tt = d.fin_eps
        span = d.fin_span * math.cos(math.pi / 4)
        ci = float(np.interp(0.5 * (e_rl + e_rt), d.eps, c))
        for sgn, ln in zip((1, -1), fins, strict=True):
            xs = [d.eps_cv - e for e in (e_rl, e_tl, e_tt, e_rt)]
            ys = [ci + sgn * float(np.interp(e_rl, d.eps, d.R)), ci + sgn * span,
                  ci + sgn * span, ci + sgn * float(np.interp(e_rt, d.eps, d.R))]
            ln.set_data(xs, ys)
        # the control surfaces at the fins' trailing edge, turned by their deflection
        xt = d.eps_cv - e_rt
        flap.set_data([xt, xt - 3.0 * math.cos(flap_angle)], [ci, ci + 3.0 * math.sin(flap_angle)])

    def draw(self, b: int):
        core, d = self.core, self.d
        N = core.N
        q = core.elastic_q(b)
        u_lat = q[:N] @ d.psi
        u_vert = q[N:] @ d.psi
        # side view: up on the page is -z, so the drawn deflection is -u_z
        self._outline("side view (up = -z)", -u_vert, core.act[b, 0])
        self._outline("top view", u_lat, -core.act[b, 1])
        M = np.hypot(core.last_moments[b, 0], core.last_moments[b, 1])
        self.mline.set_ydata(M / 1e3)
        fl = core.flight[b]
        self.title.set_text(
            f"t = {core.k[b] * core.T:5.1f} s   V = {fl[0]:4.1f} m/s   h = {fl[1]:5.1f} m   "
            f"psi = {math.degrees(fl[4]):6.1f} deg   dE = {math.degrees(core.act[b, 0]):5.1f}"
            f"   dR = {math.degrees(core.act[b, 1]):5.1f} deg   T = {core.act[b, 2]:5.0f} N\n"
            f"peak M_b / M_w = {core.last_ratio[b]:.2f} at {core.last_station[b]:.1f} m "
            f"from the nose")
        if self.human:
            self.fig.canvas.draw_idle()
            self.plt.pause(1e-3)
            return None
        self.fig.canvas.draw()
        return np.asarray(self.fig.canvas.buffer_rgba())[..., :3].copy()

    def close(self):
        if self.human and self.plt is not None:
            self.plt.close(self.fig)
