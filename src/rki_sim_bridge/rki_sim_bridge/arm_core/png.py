"""The PNG writer and line plot, kept under this name for the arm code; see :mod:`rki_sim_bridge.png`."""

from rki_sim_bridge.png import line_plot, write_png

__all__ = ['write_png', 'line_plot']
