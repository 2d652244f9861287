"""The live view: a recording's channels served over Foxglove's WebSocket protocol.

:class:`LiveView` has the writer interface of :class:`lfcs.io.recording.mcap_file.McapFile`
(schemas, channels, messages), so :class:`lfcs.io.recording.mcap_writer.McapRecorder`
feeds it the very messages it records (``lfcs ros2 localize --foxglove PORT``);
:class:`Tee` feeds a file and the view together.  The server (``foxglove-sdk``,
extra ``lfcs[ros2]``) listens on 127.0.0.1 unless told otherwise.  Messages sent
once (``/map``, ``/tf_static``, the paths) are sent again every
:data:`RESEND_S` seconds, so a client that connects late still sees the map.
"""

from __future__ import annotations

import time

import numpy as np

from lfcs.errors import ConfigError

__all__ = ["LiveView", "Tee", "RESEND_S", "MISSING_FOXGLOVE"]

RESEND_S = 2.0
MISSING_FOXGLOVE = "--foxglove needs foxglove-sdk: pip install 'lfcs[ros2]'"
_ONCE = ("/map", "/tf_static")


class LiveView:
    """A Foxglove WebSocket server with the McapFile writer interface.

    Parameters
    ----------
    port : int
        TCP port (0: any free port; :attr:`port` tells which).
    host : str
        Interface to listen on (default loopback only).
    """

    def __init__(self, port: int, host: str = "127.0.0.1", name: str = "lfcs"):
        try:
            import foxglove
        except ImportError:
            raise ConfigError(None, MISSING_FOXGLOVE) from None
        self._fg = foxglove
        self.context = foxglove.Context()
        try:
            self.server = foxglove.start_server(name=name, host=host, port=int(port),
                                                context=self.context)
        except Exception as exc:  # the SDK raises its own error types (port in use ...)
            raise ConfigError(None, f"--foxglove {port}: cannot serve on {host}:{port} "
                                    f"({' '.join(str(exc).split())})") from None
        self.port = self.server.port
        self.schemas, self.channels, self.counts = [], [], {}
        self._latched, self._sent = {}, time.monotonic()

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        self.schemas.append(self._fg.Schema(name=name, encoding=encoding, data=data))
        return len(self.schemas)

    def register_channel(self, topic: str, message_encoding: str, schema_id: int) -> int:
        self.channels.append(self._fg.Channel(topic, schema=self.schemas[schema_id - 1],
                                              message_encoding=message_encoding,
                                              context=self.context))
        return len(self.channels)

    def add(self, channel_id: int, log_time: int, data: bytes) -> None:
        channel = self.channels[channel_id - 1]
        channel.log(bytes(data), log_time=int(log_time))
        self.counts[channel_id] = self.counts.get(channel_id, 0) + 1
        if channel.topic in _ONCE:
            self._latched[channel_id] = bytes(data)

    def add_many(self, log_time: int, channel_ids, data, bounds, extra=None,
                 extra_channel: int = 0) -> None:
        buf = data.tobytes() if isinstance(data, np.ndarray) else bytes(data)
        for i, cid in enumerate(np.asarray(channel_ids).tolist()):
            lo, hi = int(bounds[i]), int(bounds[i + 1])
            if cid and hi > lo:
                self.add(cid, log_time, buf[lo:hi])
        if extra is not None:
            self.add(extra_channel, log_time, extra)
        self._resend(log_time)

    def _resend(self, log_time: int) -> None:
        now = time.monotonic()
        if now - self._sent < RESEND_S:
            return
        self._sent = now
        for cid, data in self._latched.items():
            self.channels[cid - 1].log(data, log_time=int(log_time))

    def message_counts(self) -> dict:
        return dict(self.counts)

    def finish(self) -> None:
        """Stop the server."""
        self.server.stop()


class Tee:
    """Two writers (a file, a live view) fed the same records; ids are the first's."""

    def __init__(self, first, second):
        self.first, self.second = first, second
        self._ids = {}

    def register_schema(self, name, encoding, data) -> int:
        a = self.first.register_schema(name, encoding, data)
        self._ids[("s", a)] = self.second.register_schema(name, encoding, data)
        return a

    def register_channel(self, topic, message_encoding, schema_id) -> int:
        a = self.first.register_channel(topic, message_encoding, schema_id)
        self._ids[("c", a)] = self.second.register_channel(topic, message_encoding,
                                                           self._ids[("s", schema_id)])
        return a

    def add(self, channel_id, log_time, data) -> None:
        self.first.add(channel_id, log_time, data)
        self.second.add(self._ids[("c", channel_id)], log_time, data)

    def add_many(self, log_time, channel_ids, data, bounds, extra=None, extra_channel=0):
        self.first.add_many(log_time, channel_ids, data, bounds, extra, extra_channel)
        ids = [self._ids[("c", int(c))] if c else 0 for c in np.asarray(channel_ids).tolist()]
        self.second.add_many(log_time, ids, data, bounds, extra,
                             self._ids.get(("c", extra_channel), 0))

    def message_counts(self) -> dict:
        return self.first.message_counts()
