"""kerf from Python: configs, runs, studies and grains, on the same C++ core as the CLI.

    import kerf
    cfg = kerf.config(preset="tiny", **{"wire.pressure_MPa": 0.3})
    run = kerf.run(cfg, out="out/p03")       # = kerf run --preset tiny --set ... --out out/p03
    run.summary["kerf_width_um"], run.steps   # a dict, pandas DataFrames
    study = kerf.sweep("examples/wire_speed_reduced.toml", out="out/ws", jobs=2)
    study.means; study.plot("rate_per_wire_speed")
    grains = kerf.grains(grit="F800", count=100, seed=1)

docs/USER-GUIDE.md, section "Python", says more.
"""
from . import _core
from ._config import Config, config
from ._grains import Grains, grains
from ._run import Run, run
from ._study import Study, sweep

__version__ = _core.__version__

__all__ = ["Config", "Grains", "Run", "Study", "config", "grains", "presets", "run", "sweep",
           "__version__"]


def presets():
    """The built-in presets: {name: description}, as `kerf presets` lists them."""
    return dict(_core.presets())
