"""The report of a study: figures 8-16 of the paper, an erosion animation, the page that shows
them (:mod:`cavein.coupling.report.page`), and the comparison figure of a sweep
(:mod:`cavein.coupling.report.sweep_figure`).

>>> from cavein.coupling.report import make_figures, make_animation, Figure
>>> Figure.__dataclass_fields__.keys()
dict_keys(['number', 'title', 'png', 'vector'])
"""
from cavein.coupling.report.animation import make_animation
from cavein.coupling.report.figures import make_figures, ring_figures
from cavein.coupling.report.style import Figure

__all__ = ["Figure", "make_animation", "make_figures", "ring_figures"]
