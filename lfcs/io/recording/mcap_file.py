"""A lean MCAP file writer: chunked, zstd-compressed, indexed, messages added at C speed.

``mcap.writer.Writer`` builds a record object and makes a dozen calls per
message -- more than the whole encoding of a Foxglove message here -- so
the recordings of :mod:`lfcs.io.recording.mcap_writer` use this writer: the records of
one scan's messages are framed into the open chunk (a preallocated buffer,
with the message index rows) by one compiled call
(:func:`lfcs.kernels.recording.frame_messages`), and each
full chunk (:data:`CHUNK_SIZE` bytes) is compressed and written with its
message indexes.  The file layout is the one ``mcap.writer.Writer`` writes
(MCAP v0: header; schemas and channels; chunks each followed by their
message indexes; data end; summary with the schemas, channels, statistics and
chunk indexes, summary offsets; footer), built from ``mcap.records`` for
everything but the messages; any MCAP reader reads it (the tests read it
with ``mcap.reader`` both seeking through the indexes and streaming).
"""

from __future__ import annotations

import struct
import zlib
from collections import defaultdict

import numpy as np

from lfcs.geometry import frozen_array

__all__ = ["McapFile", "CHUNK_SIZE"]

#: Uncompressed bytes of messages per chunk.
CHUNK_SIZE = 1 << 20
_HEADER = 31                           # opcode, record length, channel, sequence, times
_EMPTY = np.zeros(0, np.uint8)
_INDEX = struct.Struct("<BQHI")        # opcode, record length, channel, array bytes
_MAGIC = b"\x89MCAP0\r\n"


class McapFile:
    """Writes an MCAP file to a binary ``stream`` (which the caller closes).

    Use :meth:`register_schema` and :meth:`register_channel` first, then
    :meth:`add` for every message and :meth:`finish` once.
    """

    def __init__(self, stream, *, chunk_size: int = CHUNK_SIZE, library: str = "lfcs"):
        import zstandard
        from mcap.data_stream import RecordBuilder
        from mcap.records import Header

        from lfcs.kernels.recording import frame_messages

        self.stream, self.chunk_size = stream, chunk_size
        self._frame = frame_messages
        self._chunk = np.empty(chunk_size + (1 << 16), np.uint8)
        self._rows = np.empty((1 << 14, 3), np.int64)     # channel, log time, offset
        self._records = RecordBuilder
        self._compress = zstandard.ZstdCompressor(level=-3).compress
        self.schemas, self.channels, self.chunk_indexes = [], [], []
        self.counts = defaultdict(int)
        self.start_time = self.end_time = None
        self._reset()
        stream.write(_MAGIC)
        self._write(Header(profile="", library=library))

    def _reset(self) -> None:
        self._size, self._n = 0, 0

    def _room(self, nbytes: int, messages: int) -> None:
        """Grow the chunk buffer and the index rows to take ``nbytes``, ``messages`` more."""
        need = self._size + nbytes + _HEADER * messages
        if need > self._chunk.shape[0]:
            grown = np.empty(max(need, 2 * self._chunk.shape[0]), np.uint8)
            grown[:self._size] = self._chunk[:self._size]
            self._chunk = grown
        if self._n + messages > self._rows.shape[0]:
            rows = np.empty((2 * (self._n + messages), 3), np.int64)
            rows[:self._n] = self._rows[:self._n]
            self._rows = rows

    def _write(self, *records) -> int:
        """Write records at the top level; returns the offset of the first."""
        builder = self._records()
        for rec in records:
            rec.write(builder)
        offset = self.stream.tell()
        self.stream.write(builder.end())
        return offset

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """A schema record (id from 1)."""
        from mcap.records import Schema

        schema = Schema(id=len(self.schemas) + 1, name=name, encoding=encoding, data=data)
        self.schemas.append(schema)
        self._write(schema)
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int) -> int:
        """A channel record (id from 1)."""
        from mcap.records import Channel

        channel = Channel(id=len(self.channels) + 1, topic=topic,
                          message_encoding=message_encoding, schema_id=schema_id, metadata={})
        self.channels.append(channel)
        self._write(channel)
        return channel.id

    def add(self, channel_id: int, log_time: int, data: bytes) -> None:
        """One message (``log_time`` = publish time, nanoseconds)."""
        payload = np.frombuffer(data, np.uint8)
        self._append(log_time, np.array([channel_id], np.int64), payload,
                     np.array([0, payload.shape[0]], np.int64), True, _EMPTY, 0)

    def add_many(self, log_time: int, channel_ids, data, bounds, extra=None,
                 extra_channel: int = 0) -> None:
        """Messages at one ``log_time``: message ``i`` on ``channel_ids[i]`` is
        ``data[bounds[i]:bounds[i + 1]]`` (one scan's messages, from one buffer;
        empty ones skipped), then ``extra`` (bytes) on ``extra_channel`` when given."""
        ids = np.asarray(channel_ids, np.int64)
        payload = data if isinstance(data, np.ndarray) else np.frombuffer(data, np.uint8)
        tail = _EMPTY if extra is None else np.frombuffer(extra, np.uint8)
        self._append(log_time, ids, payload, np.asarray(bounds, np.int64), False, tail,
                     extra_channel if extra is not None else 0)

    def _append(self, log_time, ids, payload, bounds, keep_empty, tail, tail_channel) -> None:
        self._room(payload.shape[0] + tail.shape[0], ids.shape[0] + 1)
        # payloads read-only whether bytes or arrays: one compiled signature
        self._size, self._n = self._frame(self._chunk, self._size, self._rows, self._n,
                                          log_time, ids, frozen_array(payload, np.uint8), bounds,
                                          keep_empty, frozen_array(tail, np.uint8), tail_channel)
        if self._size >= self.chunk_size:
            self._flush_chunk()

    def _flush_chunk(self) -> None:
        from mcap.records import Chunk, ChunkIndex

        if not self._n:
            return
        raw = self._chunk[:self._size]
        rows = self._rows[:self._n]
        lo, hi = int(rows[:, 1].min()), int(rows[:, 1].max())
        packed = self._compress(raw)
        chunk = Chunk(message_start_time=lo, message_end_time=hi,
                      uncompressed_size=self._size, uncompressed_crc=zlib.crc32(raw),
                      compression="zstd", data=packed)
        start = self._write(chunk)
        index_start = self.stream.tell()
        offsets, blobs, at = {}, [], index_start
        ids, first = np.unique(rows[:, 0], return_index=True)
        for cid in ids[np.argsort(first)].tolist():     # channels in order of first message
            body = rows[rows[:, 0] == cid, 1:].astype("<u8").tobytes()
            blob = _INDEX.pack(0x07, 6 + len(body), cid, len(body)) + body
            offsets[cid], at = at, at + len(blob)
            blobs.append(blob)
            self.counts[cid] += len(body) // 16
        self.stream.write(b"".join(blobs))
        self.chunk_indexes.append(ChunkIndex(
            message_start_time=lo, message_end_time=hi, chunk_start_offset=start,
            chunk_length=index_start - start, message_index_offsets=offsets,
            message_index_length=at - index_start, compression="zstd",
            compressed_size=len(packed), uncompressed_size=self._size))
        self.start_time = lo if self.start_time is None else min(self.start_time, lo)
        self.end_time = hi if self.end_time is None else max(self.end_time, hi)
        self._reset()

    def message_counts(self) -> dict:
        """Messages added so far per channel id (those of the open chunk too)."""
        counts = defaultdict(int, self.counts)
        ids, n = np.unique(self._rows[:self._n, 0], return_counts=True)
        for cid, k in zip(ids.tolist(), n.tolist()):
            counts[cid] += k
        return dict(counts)

    def finish(self) -> None:
        """Write the last chunk, the summary and the footer."""
        from mcap.records import DataEnd, Footer, Statistics

        self._flush_chunk()
        self._write(DataEnd(data_section_crc=0))
        stats = Statistics(
            message_count=sum(self.counts.values()), schema_count=len(self.schemas),
            channel_count=len(self.channels), attachment_count=0, metadata_count=0,
            chunk_count=len(self.chunk_indexes), message_start_time=self.start_time or 0,
            message_end_time=self.end_time or 0, channel_message_counts=dict(self.counts))
        summary_start = self.stream.tell()
        builder, offsets = self._records(), []
        for opcode, group in ((0x03, self.schemas), (0x04, self.channels), (0x0B, [stats]),
                              (0x08, self.chunk_indexes)):
            begin = builder.count
            for rec in group:
                rec.write(builder)
            offsets.append((opcode, summary_start + begin, builder.count - begin))
        offset_start = summary_start + builder.count
        from mcap.records import SummaryOffset

        for opcode, begin, length in offsets:
            SummaryOffset(group_opcode=opcode, group_start=begin,
                          group_length=length).write(builder)
        summary = builder.end()
        crc = zlib.crc32(struct.pack("<BQQQ", 0x02, 20, summary_start, offset_start),
                         zlib.crc32(summary))
        self.stream.write(summary)
        self._write(Footer(summary_start=summary_start, summary_offset_start=offset_start,
                           summary_crc=crc))
        self.stream.write(_MAGIC)
