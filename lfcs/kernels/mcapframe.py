"""Compiled framing of MCAP message records into an open chunk (:mod:`lfcs.io.recording.mcap_file`).

``frame_messages`` appends, in one call, the records of one time's messages
(MCAP ``Message``: opcode ``0x05``, record length, channel id, sequence 0,
log and publish time, the data; little-endian) to the chunk buffer, and
their ``(channel, log time, offset in the chunk)`` to the message index
arrays.  What :meth:`lfcs.io.recording.mcap_file.McapFile.add_many` did as a Python
loop of ``struct.pack`` and slices, message by message.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["frame_messages", "RECORD_HEADER"]

#: Bytes of a Message record before its data.
RECORD_HEADER = 31


@njit(cache=True)
def _u64(chunk, p, v):
    for i in range(8):
        chunk[p + i] = (v >> (8 * i)) & 0xFF


@njit(cache=True)
def _put(chunk, size, cid, log_time, data, a, b, index, n):
    chunk[size] = 0x05
    _u64(chunk, size + 1, 22 + b - a)
    chunk[size + 9] = cid & 0xFF
    chunk[size + 10] = (cid >> 8) & 0xFF
    chunk[size + 11:size + 15] = 0
    _u64(chunk, size + 15, log_time)
    _u64(chunk, size + 23, log_time)
    chunk[size + 31:size + 31 + b - a] = data[a:b]
    index[n, 0], index[n, 1], index[n, 2] = cid, log_time, size
    return size + 31 + b - a


@njit(cache=True)
def frame_messages(chunk, size, index, n, log_time, channel_ids, data, bounds, keep_empty,
                   extra, extra_channel):
    """Append message records to ``chunk`` from ``size``; returns ``(size, n)`` after them.

    Message ``i`` (channel ``channel_ids[i]``) is ``data[bounds[i]:bounds[i + 1]]``
    (``uint8``), skipped when empty unless ``keep_empty``; then ``extra`` on
    ``extra_channel`` when ``extra_channel > 0``.  Row ``n`` on of ``index``
    (``(N, 3)`` int64) gets ``(channel, log_time, record offset)`` per message.
    The caller makes room: ``chunk`` holds ``size + len(data) + len(extra) +
    31 (len(channel_ids) + 1)`` bytes, ``index`` ``n + len(channel_ids) + 1`` rows.
    """
    for i in range(channel_ids.shape[0]):
        a, b = bounds[i], bounds[i + 1]
        if b > a or keep_empty:
            size = _put(chunk, size, channel_ids[i], log_time, data, a, b, index, n)
            n += 1
    if extra_channel > 0:
        size = _put(chunk, size, extra_channel, log_time, extra, 0, extra.shape[0], index, n)
        n += 1
    return size, n
