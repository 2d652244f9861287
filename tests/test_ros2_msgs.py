"""The ROS 2 wire types of :mod:`lfcs.io.ros2.msgs` against the ROS 2 message definitions.

No ROS 2 install is here to catch a mismatch, so three independent checks:
the field names, order, types, bounds and defaults against the ``.msg`` text
of ros2/common_interfaces (tests/data/ros2_msgs.txt, sources cited there);
that text against the ROS 2 Humble type store of the ``rosbags`` library (a
second transcription); and the bytes: every message serialized by Cyclone
DDS decodes with rosbags' own ROS 2 CDR codec to the same values, and back.
"""

import dataclasses
import typing
from pathlib import Path

import pytest

pytest.importorskip("cyclonedds", reason="cyclonedds is in lfcs's ros2 and test extras")

from cyclonedds.idl import IdlStruct  # noqa: E402
from cyclonedds.idl import types as idl_types  # noqa: E402
from cyclonedds.idl._type_normalize import get_extended_type_hints  # noqa: E402

from lfcs.io.ros2 import msgs  # noqa: E402

DEFINITIONS = Path(__file__).parent / "data" / "ros2_msgs.txt"


def _definitions():
    """``{"pkg/msg/Name": [(type, field, default or None), ...]}`` of the .msg text."""
    defs, current = {}, None
    for line in DEFINITIONS.read_text().splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("=== "):
            current = defs.setdefault(line[4:], [])
            continue
        parts = line.split()
        current.append((parts[0], parts[1], parts[2] if len(parts) > 2 else None))
    return defs


DEFS = _definitions()


def _qualified(ros_type: str, package: str) -> str:
    """``Pose`` in geometry_msgs -> ``geometry_msgs/msg/Pose``; primitives unchanged."""
    base, bracket, rest = ros_type.partition("[")
    if "/" in base:
        pkg, name = base.split("/")
        base = f"{pkg}/msg/{name}"
    elif base[0].isupper():
        base = f"{package}/msg/{base}"
    return base + bracket + rest


def _ros_type(hint) -> str:
    """The .msg type of a Cyclone IDL annotation (``float32``, ``float64[36]``, ``string``...)."""
    if hint is str:
        return "string"
    if isinstance(hint, type) and issubclass(hint, IdlStruct):
        return msgs.ros_name(hint)
    if isinstance(hint, idl_types.sequence):
        assert hint.max_length is None, "ROS 2 T[] is unbounded"
        return _ros_type(hint.subtype) + "[]"
    if isinstance(hint, idl_types.array):
        return f"{_ros_type(hint.subtype)}[{hint.length}]"
    if typing.get_origin(hint) is typing.Annotated:
        return typing.get_args(hint)[1]
    raise AssertionError(f"unexpected annotation {hint!r}")


def test_every_message_is_defined_and_named_as_rmw_does():
    assert sorted(msgs.MESSAGES) == sorted(DEFS)
    for name, cls in msgs.MESSAGES.items():
        pkg, _, short = name.split("/")
        assert cls.__idl_typename__ == f"{pkg}::msg::dds_::{short}_"


@pytest.mark.parametrize("name", sorted(DEFS))
def test_fields_match_the_msg_definition(name):
    cls = msgs.MESSAGES[name]
    package = name.split("/")[0]
    want = [(_qualified(t, package), f) for t, f, _ in DEFS[name]]
    got = [(_ros_type(hint), f) for f, hint in get_extended_type_hints(cls).items()]
    assert got == want
    assert [f.name for f in dataclasses.fields(cls)] == [f for _, f in want]   # the order
    default = cls()
    for t, f, value in DEFS[name]:
        if value is not None:
            assert getattr(default, f) == float(value), (name, f)


def _rosbags():
    typesys = pytest.importorskip("rosbags.typesys")
    return typesys.get_typestore(typesys.Stores.ROS2_HUMBLE)


def _fielddef(node) -> str:
    """rosbags' field definition as a .msg type."""
    from rosbags.interfaces import Nodetype

    kind, detail = node
    if kind == Nodetype.BASE:
        return detail[0]
    if kind == Nodetype.NAME:
        return detail
    inner = _fielddef(detail[0])
    return f"{inner}[{detail[1]}]" if kind == Nodetype.ARRAY else f"{inner}[]"


@pytest.mark.parametrize("name", sorted(DEFS))
def test_the_transcription_agrees_with_rosbags_humble_store(name):
    store = _rosbags()
    _, fields = store.fielddefs[name]
    package = name.split("/")[0]
    assert [(_fielddef(node), f) for f, node in fields] == \
        [(_qualified(t, package), f) for t, f, _ in DEFS[name]]


def _sample(cls, salt=1):
    """An instance with a distinct non-default value in every field."""
    values = {}
    for i, (f, hint) in enumerate(get_extended_type_hints(cls).items()):
        values[f] = _value(hint, salt + i)
    return cls(**values)


def _value(hint, k):
    t = _ros_type(hint)
    if t == "string":
        return f"frame_{k}"
    if isinstance(hint, type) and issubclass(hint, IdlStruct):
        return _sample(hint, k)
    if isinstance(hint, (idl_types.sequence, idl_types.array)):
        n = hint.length if isinstance(hint, idl_types.array) else 3
        return [_value(hint.subtype, k + j) for j in range(n)]
    if t.startswith(("int", "uint")):
        return (k * 37) % 100
    return k + 0.25       # exact in float32 and float64


@pytest.mark.parametrize("name", sorted(DEFS))
def test_bytes_decode_with_the_ros2_cdr_codec_and_back(name):
    store = _rosbags()
    cls = msgs.MESSAGES[name]
    original = _sample(cls)
    decoded = store.deserialize_cdr(original.serialize(), name)
    again = cls.deserialize(bytes(store.serialize_cdr(decoded, name)))
    assert again == original
    assert _plain(decoded) == _plain(original)


def _plain(msg):
    """Nested lists/dicts of a message of either library (arrays as lists)."""
    if hasattr(msg, "__dataclass_fields__"):
        return {f: _plain(getattr(msg, f)) for f in msg.__dataclass_fields__
                if f != "__msgtype__"}
    if hasattr(msg, "tolist"):
        return msg.tolist()
    if isinstance(msg, (list, tuple)):
        return [_plain(v) for v in msg]
    return msg
