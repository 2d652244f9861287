"""ROS 2 over Cyclone DDS, with no ROS install: the wire layer of ``lfcs ros2``.

Why here, in :mod:`lfcs.io`: a DDS topic is input and output like a file --
bytes in a fixed layout that readers turn into the core's values (scans,
odometry events) and writers make from them (poses, transforms, grids) -- so
it lives with the other readers and writers, and the numeric core never
imports it.  The commands (:mod:`lfcs.cli.ros2`, :mod:`lfcs.cli.ros2_localize`)
tie it to :func:`lfcs.localize`.

* :mod:`~lfcs.io.ros2.msgs`: the ROS 2 messages as Cyclone IDL types;
* :mod:`~lfcs.io.ros2.convert`: lfcs values <-> messages;
* :mod:`~lfcs.io.ros2.dds`: participant, ``rt/`` topic names, ROS 2 QoS;
* :mod:`~lfcs.io.ros2.live`: the node's input (ordering, drops, restarts);
* :mod:`~lfcs.io.ros2.output`: what the node publishes;
* :mod:`~lfcs.io.ros2.player`: a log published as topics.

Needs the extra ``lfcs[ros2]`` (``cyclonedds``; ``foxglove-sdk`` for the
live view): :func:`require_ros2`.
"""

from __future__ import annotations

from lfcs.errors import ConfigError

__all__ = ["MISSING", "require_ros2", "DEFAULT_NAMES", "remapped"]

MISSING = "lfcs ros2 needs the optional extra: pip install 'lfcs[ros2]'"

#: The topics (leading ``/``) and frames the node and the player use, by default.
DEFAULT_NAMES = {
    "/scan": "/scan", "/odom": "/odom", "/tf": "/tf", "/tf_static": "/tf_static",
    "/initialpose": "/initialpose", "/lfcs/pose": "/lfcs/pose", "/map": "/map",
    "/lfcs/status": "/lfcs/status", "/clock": "/clock",
    "map": "map", "odom": "odom", "base_link": "base_link", "laser": "laser",
}


def require_ros2() -> None:
    """Nothing, or a one-line :class:`ConfigError` naming the extra when it is missing."""
    try:
        import cyclonedds.idl  # noqa: F401
        import cyclonedds.domain  # noqa: F401
    except ImportError:
        raise ConfigError(None, MISSING) from None


def remapped(remaps) -> dict:
    """:data:`DEFAULT_NAMES` with ``FROM:=TO`` remappings (``/scan:=/front/scan``,
    ``base_link:=base_footprint``); an unknown ``FROM`` or an empty ``TO`` is an error."""
    from lfcs.io.ros2.dds import dds_topic

    names = dict(DEFAULT_NAMES)
    for rule in remaps:
        old, sep, new = rule.partition(":=")
        if not sep or old not in names or not new:
            raise ConfigError(None, f"--remap {rule!r}: expected FROM:=TO with FROM one of "
                                    f"{', '.join(DEFAULT_NAMES)}")
        if old.startswith("/"):
            dds_topic(new)                         # a valid topic name, or an error
        elif not new.replace("_", "a").replace("/", "a").isalnum():
            raise ConfigError(None, f"--remap {rule!r}: {new!r} is not a frame name")
        names[old] = new
    return names
