"""A lean MCAP file writer: chunked, zstd-compressed, indexed, messages added at C speed.

``mcap.writer.Writer`` builds a record object and makes a dozen calls per
message -- more than the whole encoding of a Foxglove message here -- so
the recordings of :mod:`lfcs.io.mcap_writer` use this writer: a message is
one ``struct.pack`` of its header appended to the open chunk, and each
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

__all__ = ["McapFile", "CHUNK_SIZE"]

#: Uncompressed bytes of messages per chunk.
CHUNK_SIZE = 1 << 20
_MESSAGE = struct.Struct("<BQHIQQ")    # opcode, record length, channel, sequence, times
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

        self.stream, self.chunk_size = stream, chunk_size
        self._records = RecordBuilder
        self._compress = zstandard.ZstdCompressor(level=-3).compress
        self.schemas, self.channels, self.chunk_indexes = [], [], []
        self.counts = defaultdict(int)
        self.start_time = self.end_time = None
        self._reset()
        stream.write(_MAGIC)
        self._write(Header(profile="", library=library))

    def _reset(self) -> None:
        self._parts, self._size, self._index = [], 0, defaultdict(list)
        self._lo = self._hi = None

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
        self._index[channel_id].append((log_time, self._size))
        self._parts.append(_MESSAGE.pack(0x05, 22 + len(data), channel_id, 0, log_time,
                                         log_time))
        self._parts.append(data)
        self._size += 31 + len(data)
        self.counts[channel_id] += 1
        if self._lo is None or log_time < self._lo:
            self._lo = log_time
        if self._hi is None or log_time > self._hi:
            self._hi = log_time
        if self._size >= self.chunk_size:
            self._flush_chunk()

    def add_many(self, log_time: int, channel_ids, data: bytes, bounds) -> None:
        """Messages at one ``log_time``: message ``i`` on ``channel_ids[i]`` is
        ``data[bounds[i]:bounds[i + 1]]`` (one scan's messages, from one buffer)."""
        parts, index, counts = self._parts, self._index, self.counts
        size = self._size
        for i, cid in enumerate(channel_ids):
            a, b = bounds[i], bounds[i + 1]
            if b <= a:
                continue
            index[cid].append((log_time, size))
            parts.append(_MESSAGE.pack(0x05, 22 + b - a, cid, 0, log_time, log_time))
            parts.append(data[a:b])
            size += 31 + b - a
            counts[cid] += 1
        self._size = size
        if self._lo is None or log_time < self._lo:
            self._lo = log_time
        if self._hi is None or log_time > self._hi:
            self._hi = log_time
        if size >= self.chunk_size:
            self._flush_chunk()

    def _flush_chunk(self) -> None:
        from mcap.records import Chunk, ChunkIndex

        if not self._parts:
            return
        raw = b"".join(self._parts)
        packed = self._compress(raw)
        chunk = Chunk(message_start_time=self._lo, message_end_time=self._hi,
                      uncompressed_size=len(raw), uncompressed_crc=zlib.crc32(raw),
                      compression="zstd", data=packed)
        start = self._write(chunk)
        index_start = self.stream.tell()
        offsets, blobs, at = {}, [], index_start
        for cid, entries in self._index.items():
            body = struct.pack(f"<{2 * len(entries)}Q", *(v for e in entries for v in e))
            blob = _INDEX.pack(0x07, 6 + len(body), cid, len(body)) + body
            offsets[cid], at = at, at + len(blob)
            blobs.append(blob)
        self.stream.write(b"".join(blobs))
        self.chunk_indexes.append(ChunkIndex(
            message_start_time=self._lo, message_end_time=self._hi, chunk_start_offset=start,
            chunk_length=index_start - start, message_index_offsets=offsets,
            message_index_length=at - index_start, compression="zstd",
            compressed_size=len(packed), uncompressed_size=len(raw)))
        self.start_time = self._lo if self.start_time is None else min(self.start_time, self._lo)
        self.end_time = self._hi if self.end_time is None else max(self.end_time, self._hi)
        self._reset()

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
