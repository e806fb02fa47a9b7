"""Cases: the configuration of a run, with the command line's schema, defaults and messages.

A case is parsed by the same C++ code as `ripples run case.toml`: an unknown key, a wrong type, a
value out of range or a contradiction raises `ripples.ConfigError` with the command line's
message, naming the key."""
import copy
import os
import tomllib

from . import _ripples
from ._ripples import ConfigError


def _nested(mapping, where="the case"):
    """A dict whose dotted keys ("wind.u_star") are expanded into nested dicts, merged with the
    nested ones ({"wind": {...}})."""
    if not isinstance(mapping, dict):
        raise ConfigError(f"{where}: a dict of keys is needed, not {type(mapping).__name__}")
    out = {}
    for key, value in mapping.items():
        if not isinstance(key, str):
            raise ConfigError(f"{where}: the keys of a case are strings, not {key!r}")
        if isinstance(value, dict):
            value = _nested(value, key)
        parts = key.split(".")
        node = out
        for i, part in enumerate(parts[:-1]):
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise ConfigError(f"{'.'.join(parts[:i + 1])} is a value, so {key} cannot be set inside it")
            node = child
        last = parts[-1]
        if isinstance(value, dict) and isinstance(node.get(last), dict):
            _merge(node[last], value)
        else:
            node[last] = value
    return out


def _merge(into, changes):
    for key, value in changes.items():
        if isinstance(value, dict) and isinstance(into.get(key), dict):
            _merge(into[key], value)
        else:
            into[key] = value


def toml_value(value):
    """The TOML text of one value (4, 0.5, "x", [1, 2], true), as sweep files hold them."""
    text = _ripples.dict_to_toml({"v": value})
    return text.split("=", 1)[1].strip()


class Case:
    """A case: Case() is the built-in default case; Case({"wind": {"u_star": 4}}) or
    Case({"wind.u_star": 4}) changes keys of it (docs/config.md lists them);
    Case.from_file(path) and Case.from_toml(text) read a case file's TOML.

    case.to_dict() and case.to_toml() give the full effective configuration (what
    `ripples config` prints); case["wind.u_star"] one value of it; case.replace(...) a new case
    with more keys changed."""

    def __init__(self, config=None, *, base_dir=".", origin="the case given as a dict"):
        self._source = _nested(config or {})
        self._base_dir = os.fspath(base_dir)
        self._origin = origin
        self._config = _ripples.parse_toml(_ripples.dict_to_toml(self._source), origin, self._base_dir)

    @classmethod
    def from_toml(cls, text, *, base_dir=".", origin="the case given as TOML text"):
        """A case from TOML text; relative paths in it (bed.file, bed.csv) are taken from base_dir."""
        config = _ripples.parse_toml(text, origin, os.fspath(base_dir))  # the command line's messages
        case = cls.__new__(cls)
        case._source = tomllib.loads(text)
        case._base_dir = os.fspath(base_dir)
        case._origin = origin
        case._config = config
        return case

    @classmethod
    def from_file(cls, path):
        """A case file, as `ripples run path` reads it."""
        path = os.fspath(path)
        config = _ripples.load_file(path)  # the command line's messages, a missing file included
        with open(path, "rb") as f:
            source = tomllib.load(f)
        case = cls.__new__(cls)
        case._source = source
        case._base_dir = os.path.dirname(path) or "."
        case._origin = path
        case._config = config
        return case

    def replace(self, changes=None, **keys):
        """A new case: this one's keys with `changes` (a dict, nested or dotted) applied on top;
        keyword arguments for keys without dots at the top (rarely useful) are merged too."""
        source = copy.deepcopy(self._source)
        _merge(source, _nested(dict(changes or {}, **keys)))
        return Case(source, base_dir=self._base_dir, origin=self._origin)

    def to_toml(self):
        """The full effective configuration as TOML text (`ripples config`)."""
        return self._config.to_toml()

    def to_dict(self):
        """The full effective configuration as a nested dict."""
        return tomllib.loads(self.to_toml())

    def validate(self):
        """Checks what `ripples run` checks across parameters (box and grains, say); raises
        ConfigError. run() and Run() call it."""
        self._config.validate()
        return self

    def __getitem__(self, key):
        node = self.to_dict()
        for part in key.split("."):
            if not isinstance(node, dict) or part not in node:
                raise KeyError(f"{key}: no such key in the configuration (docs/config.md lists them)")
            node = node[part]
        return node

    def __eq__(self, other):
        return isinstance(other, Case) and self.to_toml() == other.to_toml()

    def __repr__(self):
        d = self.to_dict()
        return (f"<ripples.Case from {self._origin}: lx = {d['domain']['lx']} d, {d['bed']['source']} bed, "
                f"wind {'u_* = ' + str(d['wind']['u_star']) if d['wind']['enabled'] else 'off'}, "
                f"duration {d['time']['duration']} sqrt(d/g)>")


def as_case(case):
    """A Case from a Case, a dict, a path to a case file, or None (the built-in case)."""
    if case is None:
        return Case()
    if isinstance(case, Case):
        return case
    if isinstance(case, dict):
        return Case(case)
    if isinstance(case, (str, os.PathLike)):
        return Case.from_file(case)
    raise TypeError(f"a case is a ripples.Case, a dict or a case file's path, not {type(case).__name__}")
