"""kerf.config: the resolved config, as `kerf config` prints it."""
import json
import os
import tomllib
from collections.abc import Mapping

from . import _core


def toml_value(value, key="value"):
    """`value` as TOML text (a --set value): bool, int, float, str or a list of them."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)  # the shortest text that reads back as the same double
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v, key) for v in value) + "]"
    raise TypeError(f"{key}: {value!r} is not a bool, int, float, str or list of them")


def _flatten(table, prefix=""):
    out = {}
    for k, v in table.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[prefix + k] = v
    return out


class Config(Mapping):
    """A resolved config: a mapping of every key ("wire.pressure_MPa") to its value.

    str(config) is the TOML of `kerf config` (each key with its unit, meaning and allowed
    values); config.table has them as columns; config.set(**{"key": value}) is a new
    config with more overrides.
    """

    def __init__(self, file=None, preset=None, sets=()):
        self.file = os.fspath(file) if file is not None else None
        self.preset = preset
        self.sets = list(sets)  # "key=value", as --set
        text, keys, source = _core.resolved_config(self.file or "", preset or "", self.sets)
        self.toml = text
        self.source = source  # what it was built from, e.g. "preset 'tiny' + --set"
        self._values = _flatten(tomllib.loads(text))
        self._info = {k: (unit, meaning, allowed) for k, unit, meaning, allowed in keys}

    def __getitem__(self, key):
        return self._values[key]

    def __iter__(self):
        return iter(self._values)

    def __len__(self):
        return len(self._values)

    def __str__(self):
        return self.toml

    def __repr__(self):
        return f"<kerf.Config {self['name']!r} from {self.source}>"

    def set(self, **overrides):
        """This config with more --set overrides (checked as the CLI checks them)."""
        return Config(self.file, self.preset,
                      self.sets + [f"{k}={toml_value(v, k)}" for k, v in overrides.items()])

    def unit(self, key):
        return self._info[key][0]

    def meaning(self, key):
        return self._info[key][1]

    @property
    def table(self):
        """Every key with its value, unit, meaning and allowed values (a DataFrame)."""
        import pandas as pd

        rows = [(k, self._values.get(k), *self._info[k]) for k in self._info]
        return pd.DataFrame(rows, columns=["key", "value", "unit", "meaning", "allowed"])


def config(file=None, *, preset=None, **sets):
    """The resolved config of `kerf config [FILE] [--preset P] [--set KEY=VALUE]...`.

    Keys go as keyword arguments, dotted names through a dict:
    kerf.config(preset="quick", **{"wire.pressure_MPa": 0.3}). A bad key or value raises
    ValueError with the CLI's message (the key, the nearest known key, what is allowed).
    """
    return Config(file, preset, [f"{k}={toml_value(v, k)}" for k, v in sets.items()])
