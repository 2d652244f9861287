"""DDS endpoints with ROS 2's names and QoS: one participant, its readers and writers.

A ROS 2 topic ``/scan`` is the DDS topic ``rt/scan`` (rmw_cyclonedds' prefix
``rt``); the domain is ``ROS_DOMAIN_ID`` (default 0) and the Cyclone DDS
configuration ``CYCLONEDDS_URI`` (read by Cyclone itself: network interface,
peers, multicast).  QoS profiles are ROS 2's: :data:`SENSOR_DATA` (best
effort, keep last 5), :data:`DEFAULT` (reliable, keep last 10),
:data:`LATCHED` (reliable, transient local, keep last 1: ``/map``,
``/tf_static``), :data:`TF` (reliable, keep last 100) and :data:`CLOCK`.  Every
reader is best effort (:func:`reader_qos`) -- a best-effort reader matches
both best-effort and reliable writers -- except the transient-local ones,
which must be reliable to receive the latched sample.
"""

from __future__ import annotations

import contextlib
import os
import re

from lfcs.errors import ConfigError

__all__ = ["ROS_PREFIX", "dds_topic", "domain_id", "Qos", "SENSOR_DATA", "DEFAULT", "LATCHED",
           "TF", "CLOCK", "reader_qos", "Participant"]

ROS_PREFIX = "rt"
_NAME = re.compile(r"^/?[A-Za-z_~][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$")


def dds_topic(name: str) -> str:
    """The DDS topic of ROS 2 topic ``name`` (``/scan`` -> ``rt/scan``); checks the name."""
    if not isinstance(name, str) or not _NAME.match(name) or "__" in name:
        raise ConfigError(None, f"{name!r} is not a ROS 2 topic name (letters, digits, _ "
                                "and / separators, e.g. /scan)")
    return f"{ROS_PREFIX}/{name.lstrip('/')}"


def domain_id(environ=None) -> int:
    """``ROS_DOMAIN_ID`` (0 when unset), an integer in [0, 232]."""
    text = (os.environ if environ is None else environ).get("ROS_DOMAIN_ID", "").strip()
    if not text:
        return 0
    if not text.isdigit() or int(text) > 232:
        raise ConfigError(None, f"ROS_DOMAIN_ID={text!r}: expected an integer 0..232")
    return int(text)


def _profiles():
    from cyclonedds.core import Policy, Qos
    from cyclonedds.util import duration

    reliable = Policy.Reliability.Reliable(duration(milliseconds=100))
    return {
        "sensor": Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(5),
                      Policy.Durability.Volatile),
        "default": Qos(reliable, Policy.History.KeepLast(10), Policy.Durability.Volatile),
        "latched": Qos(reliable, Policy.History.KeepLast(1), Policy.Durability.TransientLocal),
        "tf": Qos(reliable, Policy.History.KeepLast(100), Policy.Durability.Volatile),
        "clock": Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(1),
                     Policy.Durability.Volatile),
    }


SENSOR_DATA, DEFAULT, LATCHED, TF, CLOCK = "sensor", "default", "latched", "tf", "clock"


def Qos(profile: str, depth: int | None = None):
    """The Cyclone :class:`cyclonedds.qos.Qos` of a ROS 2 profile (``depth``: keep last N)."""
    from cyclonedds.core import Policy, Qos as _Qos

    qos = _profiles()[profile]
    if depth is None:
        return qos
    return _Qos(*[p for p in qos if not isinstance(p, Policy.History.KeepLast)],
                Policy.History.KeepLast(int(depth)))


def reader_qos(depth: int, latched: bool = False):
    """Reader QoS: best effort, keep last ``depth`` (``latched``: reliable, transient local)."""
    from cyclonedds.core import Policy, Qos as _Qos

    if latched:
        return Qos(LATCHED, depth)
    return _Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(int(depth)),
                Policy.Durability.Volatile)


@contextlib.contextmanager
def _stderr_held():
    """Hold what is written to file descriptor 2 in the block; yield a file to read it from
    (written out again after a success, so nothing Cyclone says is lost)."""
    import sys
    import tempfile

    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile("w+") as held:
        os.dup2(held.fileno(), 2)
        ok = False
        try:
            yield _Rewound(held)
            ok = True
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            if ok:
                held.seek(0)
                sys.stderr.write(held.read())


class _Rewound:
    def __init__(self, fh):
        self.fh = fh

    def read(self) -> str:
        self.fh.flush()
        self.fh.seek(0)
        return self.fh.read()


class Participant:
    """One DDS participant in the ROS 2 domain, with its topics, readers and writers.

    Parameters
    ----------
    domain : int, optional
        Default: :func:`domain_id` (``ROS_DOMAIN_ID``).
    """

    def __init__(self, domain: int | None = None):
        from cyclonedds.core import DDSException
        from cyclonedds.domain import DomainParticipant

        self.domain = domain_id() if domain is None else int(domain)
        with _stderr_held() as held:         # Cyclone logs a bad configuration to fd 2 itself
            try:
                self.dp = DomainParticipant(self.domain)
            except DDSException as exc:
                uri = os.environ.get("CYCLONEDDS_URI")
                where = f"CYCLONEDDS_URI={uri!r}" if uri else f"DDS domain {self.domain}"
                said = " ".join(held.read().split())[-300:]
                raise ConfigError(None, f"{where}: cannot start Cyclone DDS ("
                                        f"{said or exc})") from None
        self._topics = {}

    def topic(self, name: str, msgtype):
        """The DDS topic of ROS 2 topic ``name`` carrying ``msgtype`` (created once)."""
        from cyclonedds.topic import Topic

        key = dds_topic(name)
        if key not in self._topics:
            self._topics[key] = Topic(self.dp, key, msgtype)
        return self._topics[key]

    def writer(self, name: str, msgtype, profile: str = DEFAULT, depth: int | None = None):
        from cyclonedds.pub import DataWriter

        return DataWriter(self.dp, self.topic(name, msgtype), qos=Qos(profile, depth))

    def reader(self, name: str, msgtype, depth: int = 10, latched: bool = False):
        from cyclonedds.sub import DataReader

        return DataReader(self.dp, self.topic(name, msgtype), qos=reader_qos(depth, latched))

    def waitset(self, readers):
        """A :class:`cyclonedds.core.WaitSet` woken by data on any of ``readers``."""
        from cyclonedds.core import ReadCondition, SampleState, ViewState, InstanceState, WaitSet

        ws = WaitSet(self.dp)
        mask = SampleState.Any | ViewState.Any | InstanceState.Any
        ws.lfcs_conditions = [ReadCondition(reader, mask) for reader in readers]  # kept alive:
        for condition in ws.lfcs_conditions:              # a collected one detaches itself
            ws.attach(condition)
        return ws

    def close(self) -> None:
        """Delete the participant and everything it made (writers announce they leave)."""
        from cyclonedds.core import DDSException

        self._topics.clear()
        try:
            self.dp.__del__()      # dds_delete: the writers announce they leave
        except (DDSException, AttributeError):
            pass
