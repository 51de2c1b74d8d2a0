"""The report of a leakage run: figures 8-16 of the paper and an erosion animation.

>>> from coupling.report import make_figures, make_animation, Figure
>>> Figure.__dataclass_fields__.keys()
dict_keys(['number', 'title', 'png', 'vector'])
"""
from coupling.report.animation import make_animation
from coupling.report.figures import make_figures
from coupling.report.style import Figure

__all__ = ["Figure", "make_animation", "make_figures"]
