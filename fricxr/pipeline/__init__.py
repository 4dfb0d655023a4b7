"""The whole chain, stage by stage, as used by ``fricxr demo`` and the CLI.

* :mod:`~fricxr.pipeline.stages` — the analysis stages (DMA, surface,
  friction, fit): labelled data in, a dict of Datasets out.
* :mod:`~fricxr.pipeline.demo` — ``fricxr demo``: :data:`DEMO_STAGES` in
  order on the bundled data (``quick=True``: two compounds), then output.
* :mod:`~fricxr.pipeline.figures` — the figures of each stage, rendered to PNG.
* :mod:`~fricxr.pipeline.report` — the Markdown summary.
* :mod:`~fricxr.pipeline.runners` — the single-stage CLI commands.
* :mod:`~fricxr.pipeline.output` — safe writing (temp file + rename, no silent overwrite).
* :mod:`~fricxr.pipeline.progress` — progress lines.

Nothing here is physics: the stages only call :mod:`fricxr.dma`,
:mod:`fricxr.surface` and :mod:`fricxr.friction`.
"""

from __future__ import annotations

from .demo import DEMO_STAGES, DemoRun, run_demo, run_real, run_real_demo
from .figures import demo_figures, render
from .output import OutputExistsError, save_figure, write_archive, write_netcdf, write_text
from .progress import Progress, quiet
from .report import flag_summary, summary_table
from .runners import output_stems, run_fit, run_mastercurve, run_roughness, run_simulate
from .stages import (STUDY_PRESSURE, STUDY_TEMPERATURE, dma_stage, fit_stage, friction_stage, nearest_isotherm,
                     surface_stage)

__all__ = [
    "DEMO_STAGES", "DemoRun", "run_demo", "run_real", "run_real_demo", "demo_figures", "render",
    "OutputExistsError", "save_figure", "write_archive", "write_netcdf", "write_text", "Progress", "quiet",
    "flag_summary", "summary_table", "output_stems", "run_fit", "run_mastercurve", "run_roughness", "run_simulate",
    "STUDY_PRESSURE", "STUDY_TEMPERATURE", "dma_stage", "fit_stage", "friction_stage", "nearest_isotherm",
    "surface_stage",
]
