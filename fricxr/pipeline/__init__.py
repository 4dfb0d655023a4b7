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

import importlib

#: public name -> submodule that defines it (imported on first use, so ``fricxr.cli`` starts fast)
_NAMES = {
    "DEMO_STAGES": "demo", "DemoRun": "demo", "run_demo": "demo", "run_real": "demo", "run_real_demo": "demo",
    "demo_figures": "figures", "render": "figures",
    "OutputExistsError": "output", "WriteError": "output", "save_figure": "output",
    "write_archive": "output", "write_netcdf": "output", "write_text": "output",
    "Progress": "progress", "quiet": "progress",
    "flag_summary": "report", "summary_table": "report",
    "output_stems": "runners", "run_fit": "runners", "run_mastercurve": "runners", "run_roughness": "runners",
    "run_simulate": "runners", "run_persson": "runners",
    "STUDY_PRESSURE": "stages", "STUDY_TEMPERATURE": "stages", "dma_stage": "stages", "fit_stage": "stages",
    "friction_stage": "stages", "nearest_isotherm": "stages", "surface_stage": "stages",
    "persson_stage": "stages", "persson_section": "report",
}
#: what a user calls besides the command line (the whole demo chain); the stages, runners, writers and
#: progress lines are the CLI's machinery, reached through their modules and the names above
__all__ = ["run_demo", "run_real", "DEMO_STAGES"]


def __getattr__(name):
    if name in _NAMES:
        return getattr(importlib.import_module(f".{_NAMES[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_NAMES))
