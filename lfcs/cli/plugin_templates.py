"""The files ``lfcs plugin new`` writes: a ready distribution per kind of component.

Each kind gives the component (typed parameters, the hook that registers it)
and a test that runs the conformance kit and, through the pytest fixtures of
:mod:`lfcs.testing.pytest_plugin`, the component by name — without installing
the plugin.  ``{name}`` (the component and entry-point name), ``{module}``
(the package) and ``{cls}`` (the class prefix) are filled in.
"""

from __future__ import annotations

__all__ = ["KINDS", "files"]

PYPROJECT = '''[build-system]
requires = ["setuptools>=61", "wheel"]
build-backend = "setuptools.build_meta"

[project]
name = "lfcs-{name}"
version = "0.1.0"
description = "An lfcs {kind} plugin: {name}."
readme = "README.md"
requires-python = ">=3.10"
dependencies = ["lfcs>={version}", "numpy", "pydantic>=2"]

[project.optional-dependencies]
test = ["pytest>=7.4"]

# lfcs finds the plugin through this entry point: name -> the module with the hooks.
[project.entry-points.lfcs]
{name} = "{module}"

[tool.setuptools]
packages = ["{module}"]
'''

README = '''# lfcs-{name}

An lfcs {kind} plugin (made with `lfcs plugin new {name} --kind {kind}`).

```bash
pip install -e ".[test]"     # installs it where lfcs is installed
python -m pytest             # the conformance kit and a run by name
lfcs plugins                 # lists "{name}"
```

{usage}
'''

HEADER = '''"""lfcs plugin ``{name}``: a {kind} (see the lfcs plugin guide, docs/plugins.md)."""

from __future__ import annotations

{imports}
from lfcs.plugins.hookspecs import hookimpl

#: The lfcs plugin API this plugin is written for (lfcs.plugins.hookspecs.PLUGIN_API).
lfcs_plugin_api = 1


'''

PARAMS = '''class {cls}Params(BaseModel):
    """Parameters of ``{name}`` (validated from the pipeline config's ``params``)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

'''

#: kind -> (params fields, component class, register hook, test body, README usage)
KINDS = {
    "filter": (
        '''    max_range: float = Field(8.0, gt=0, description="longest kept range, metres")
''',
        '''class {cls}:
    """Sets invalid beams and those beyond ``max_range`` to NaN (replace with your rule)."""

    def __init__(self, params: {cls}Params):
        self.params = params

    def apply(self, scan, motion=None):
        import numpy as np

        keep = scan.valid() & (scan.ranges <= self.params.max_range)
        ranges = np.where(keep, scan.ranges, np.nan)
        return scan.with_ranges(ranges)
''',
        ("lfcs_register_scan_filters", 'registry.register("{name}", {cls}, params={cls}Params)'),
        '''def test_conforms_to_the_scan_filter_contract():
    check_scan_filter({cls}({cls}Params()))


CONFIG = {{"filters": [{{"name": "{name}", "params": {{"max_range": 20.0}}}}]}}
''',
        'In a pipeline config: `[[filters]]` `name = "{name}"`.'),
    "extractor": (
        '''    min_points: int = Field(6, ge=3, description="fewest points per line")
''',
        '''class {cls}:
    """Lines of a scan: here the built-in split-and-merge (replace with your algorithm)."""

    def __init__(self, params: {cls}Params):
        from lfcs.scans.extract import SplitMergeExtractor, SplitMergeParams

        self.params = params
        self._inner = SplitMergeExtractor(SplitMergeParams(min_points=params.min_points))

    def extract(self, scan):
        return self._inner.extract(scan)
''',
        ("lfcs_register_extractors", 'registry.register("{name}", {cls}, params={cls}Params)'),
        '''def test_conforms_to_the_extractor_contract():
    check_line_extractor({cls}({cls}Params()))


CONFIG = {{"filters": [], "extractor": {{"name": "{name}"}}}}
''',
        'In a pipeline config: `[extractor]` `name = "{name}"`.'),
    "matcher": (
        '''    probability: float = Field(0.99, gt=0, lt=1, description="chi-square gate probability")
''',
        '''class {cls}:
    """Associates observed lines with map lines: here the built-in Mahalanobis nearest
    neighbour (replace with your own).  ``pose`` is the predicted *sensor* pose."""

    def __init__(self, params: {cls}Params):
        from lfcs.localization.matching.nearest import MahalanobisMatcher, MatcherParams

        self.params = params
        self._inner = MahalanobisMatcher(MatcherParams(probability=params.probability))

    def prepare(self, linemap):
        return self._inner.prepare(linemap)

    def match(self, prepared, observed, pose, pose_cov):
        return self._inner.match(prepared, observed, pose, pose_cov)
''',
        ("lfcs_register_matchers", 'registry.register("{name}", {cls}, params={cls}Params)'),
        '''def test_conforms_to_the_matcher_contract():
    check_matcher({cls}({cls}Params()))


CONFIG = {{"filters": [], "matcher": {{"name": "{name}"}}}}
''',
        'In a pipeline config: `[matcher]` `name = "{name}"`.'),
    "gate": (
        '''    probability: float = Field(0.99, gt=0, lt=1, description="probability a correct line passes")
''',
        '''class {cls}:
    """Accepts an innovation whose squared Mahalanobis distance is under a chi-square bound."""

    def __init__(self, params: {cls}Params):
        from lfcs.gating import chi2_quantile

        self.params = params
        self.bound = chi2_quantile(params.probability, 2)

    def accept(self, innovation, innovation_cov):
        from lfcs.gating import mahalanobis2

        return bool(mahalanobis2(innovation, innovation_cov) <= self.bound)
''',
        ("lfcs_register_gates", 'registry.register("{name}", {cls}, params={cls}Params)'),
        '''def test_conforms_to_the_gate_contract():
    check_gate({cls}({cls}Params()))


CONFIG = {{"filters": [], "gate": {{"name": "{name}"}}}}
''',
        'In a pipeline config: `[gate]` `name = "{name}"`.'),
    "motion": (
        '''    alpha1: float = Field(0.02, ge=0, description="rotation noise from rotation")
    alpha2: float = Field(0.002, ge=0, description="rotation noise from translation")
    alpha3: float = Field(0.01, ge=0, description="translation noise from translation")
    alpha4: float = Field(0.0005, ge=0, description="translation noise from rotation")
''',
        '''class {cls}:
    """Propagates pose and covariance between odometry poses: here the built-in
    differential-drive model (replace with your own)."""

    def __init__(self, params: {cls}Params):
        from lfcs.localization.motion.diffdrive import DiffDriveModel, DiffDriveParams

        self.params = params
        self._inner = DiffDriveModel(DiffDriveParams(**params.model_dump()))

    def predict(self, pose, cov, odom_from, odom_to):
        return self._inner.predict(pose, cov, odom_from, odom_to)
''',
        ("lfcs_register_motion_models", 'registry.register("{name}", {cls}, params={cls}Params)'),
        '''def test_conforms_to_the_motion_model_contract():
    check_motion_model({cls}({cls}Params()))


CONFIG = {{"filters": [], "motion": {{"name": "{name}"}}}}
''',
        'In a pipeline config: `[motion]` `name = "{name}"`.'),
}

KINDS["reader"] = (
    '''    angle_min_deg: float = Field(-90.0, ge=-360, le=360, description="bearing of beam 0, degrees")
    angle_increment_deg: float = Field(1.0, gt=0, le=360, description="bearing step, degrees")
    range_max: float = Field(30.0, gt=0, description="longest valid range, metres")
''',
    '''class {cls}:
    """Scans of a text log, one a line: ``t r_0 r_1 ... r_n-1`` (seconds, metres).

    Streams the file (plain or gzipped) through lfcs' text helper, which turns a missing
    file, bytes that are not UTF-8, a damaged gzip stream or an endless line into a
    one-line InputError naming the file and the line; so does bad content below.
    """

    def __init__(self, params: {cls}Params):
        self.params = params

    def read(self, path):
        import math

        from lfcs.errors import InputError
        from lfcs.io.files.textfile import open_text
        from lfcs.scans.scan import LaserScan, ScanEvent

        p = self.params
        with open_text(path) as text:
            last = -math.inf
            for line in text:
                number = text.line
                fields = line.split()
                if not fields:
                    continue
                try:
                    t, *ranges = (float(v) for v in fields)
                except ValueError:
                    raise InputError(path, f"line {{number}}: not numbers") from None
                if not (math.isfinite(t) and t >= last and ranges):
                    raise InputError(path, f"line {{number}}: bad or backwards time, or no range")
                last = t
                scan = LaserScan(ranges, math.radians(p.angle_min_deg),
                                 math.radians(p.angle_increment_deg), 0.0, p.range_max, t)
                yield ScanEvent(t, scan)
''',
    ("lfcs_register_log_readers",
     'registry.register("{name}", {cls}, params={cls}Params, suffixes=(".{name}",))'),
    '''def test_conforms_to_the_log_reader_contract(tmp_path):
    log = tmp_path / "scans.{name}"
    log.write_text("".join(f"{{0.1 * k:.1f}} " + " ".join(["2.0"] * 181) + "\\n"
                           for k in range(5)))
    assert check_log_reader({cls}({cls}Params()), log)["scans"] == 5


def test_bad_bytes_name_the_file_and_line(tmp_path):
    import pytest

    from lfcs.errors import InputError

    log = tmp_path / "bad.{name}"
    log.write_bytes(b"0.0 " + b"2.0 " * 181 + b"\\n0.1 2.0 \\xff 2.0\\n")
    with pytest.raises(InputError, match="line 2: not UTF-8 text"):
        list({cls}({cls}Params()).read(log))


def test_found_by_suffix(lfcs_registries, tmp_path):
    regs = lfcs_registries({module})
    assert regs.log_readers.for_file(tmp_path / "a.{name}").name == "{name}"
''',
    'Logs whose names end `.{name}` are read by it (`lfcs extract LOG.{name} ...`).')

KINDS["command"] = (
    '',
    '''@click.command("{name}")
@click.argument("map_path", metavar="MAP", type=click.Path(exists=True, dir_okay=False))
def {cls}Command(map_path):
    """Print how many lines MAP has (replace with your command)."""
    from lfcs.io.maps.mapjson import read_map

    click.echo(f"{{map_path}}: {{len(read_map(map_path))}} lines")
''',
    ("lfcs_register_commands", 'cli.add_command({cls}Command)'),
    '''def test_the_command_counts_the_lines(tmp_path):
    from click.testing import CliRunner

    from lfcs.io.maps.mapjson import write_map
    from lfcs.simulation.simple import room_map

    write_map(room_map(), tmp_path / "room.json")
    result = CliRunner().invoke({cls}Command, [str(tmp_path / "room.json")])
    assert result.exit_code == 0 and result.output.endswith(f": {{len(room_map())}} lines\\n")
''',
    'Run it as `lfcs {name} MAP`.')

RUN_TEST = '''

def test_localizes_a_simulated_walk_by_name(lfcs_registries, lfcs_run):
    regs = lfcs_registries({module})
    room = sm.room_map()
    path = sm.waypoint_trajectory([(2, 2), (8, 2), (8, 6)], step=0.05)
    rng = np.random.default_rng(1)
    events, truth = sm.simulate_log(room, path, sm.drifting_odometry(path, rng=rng), rng=rng)
    estimates, stats = lfcs_run(room, events, CONFIG, registries=regs)
    error = np.hypot([e.x for e in estimates] - truth[:, 0], [e.y for e in estimates] - truth[:, 1])
    assert stats.lost_scans == 0 and float(np.mean(error)) < 0.05
'''

CHECKS = {"filter": "check_scan_filter", "extractor": "check_line_extractor",
          "matcher": "check_matcher", "gate": "check_gate", "motion": "check_motion_model",
          "reader": "check_log_reader"}


def _component(kind: str) -> str:
    fields, component, (hook, call), _, _ = KINDS[kind]
    if kind == "command":
        head = HEADER.replace("{imports}", "import click\n")
        return head + component + f"\n\n@hookimpl\ndef {hook}(cli):\n    {call}\n"
    head = HEADER.replace("{imports}", "from pydantic import BaseModel, ConfigDict, Field\n")
    return (head + PARAMS + fields + "\n\n" + component +
            f"\n\n@hookimpl\ndef {hook}(registry):\n    {call}\n")


def _test(kind: str) -> str:
    _, _, _, body, _ = KINDS[kind]
    pipeline = kind not in ("reader", "command")
    imports = (["import numpy as np", ""] if pipeline else [])
    imports += ["import {module}" if kind != "command" else "",
                "from {module} import " + ("{cls}Command" if kind == "command"
                                           else "{cls}, {cls}Params")]
    if kind in CHECKS:
        imports += ["from lfcs.testing import " + CHECKS[kind]]
    if pipeline:
        imports += ["from lfcs.simulation import simple as sm"]
    doc = ('"""Tests of {name}: the lfcs conformance kit, and the component used by name\n'
           '(the lfcs_registries / lfcs_run fixtures come with lfcs; no install needed)."""\n\n')
    code = "\n".join(line for line in imports if line or pipeline)
    return doc + code + "\n\n\n" + body + (RUN_TEST if pipeline else "")


def files(name: str, kind: str, version: str) -> dict[str, str]:
    """Relative path -> text of every file of the distribution ``lfcs-<name>``."""
    module = "lfcs_" + name.replace("-", "_")
    cls = "".join(part.capitalize() for part in name.split("-"))
    values = {"name": name, "module": module, "cls": cls, "kind": kind, "version": version}
    usage = KINDS[kind][4].format(**values)
    return {"pyproject.toml": PYPROJECT.format(**values),
            "README.md": README.format(usage=usage, **values),
            f"{module}/__init__.py": _component(kind).format(**values),
            f"tests/test_{module}.py": _test(kind).format(**values)}
