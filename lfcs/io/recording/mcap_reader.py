"""Reading an lfcs MCAP recording back (``lfcs run --mcap``): topics, counts, decoded messages.

With the ``mcap`` reader and the protobuf classes of
``foxglove-schemas-protobuf`` (extra ``lfcs[mcap]``, through
``mcap-protobuf-support``'s decoder); the JSON ``/stats`` become dicts.
"""

from __future__ import annotations

import json

from lfcs.errors import InputError

__all__ = ["recording_summary", "read_recording"]


def _reader(fh):
    from mcap.decoder import DecoderFactory
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoders

    class JsonDecoders(DecoderFactory):
        def decoder_for(self, message_encoding, schema):
            return json.loads if message_encoding == "json" else None

    return make_reader(fh, decoder_factories=[ProtobufDecoders(), JsonDecoders()])


def recording_summary(path) -> dict:
    """``{topic: (message count, schema name)}`` from the file's summary."""
    from lfcs.io.recording.mcap_writer import require_mcap

    require_mcap()
    try:
        with open(path, "rb") as fh:
            summary = _reader(fh).get_summary()
    except OSError as exc:
        raise InputError(path, f"cannot read: {exc.strerror or exc}") from None
    except Exception as exc:  # the mcap reader's own errors: not an MCAP, truncated
        raise InputError(path, f"not a readable MCAP file ({exc})") from None
    if summary is None or summary.statistics is None:
        raise InputError(path, "MCAP file without a summary (incomplete?)")
    counts = summary.statistics.channel_message_counts
    return {ch.topic: (counts.get(cid, 0), summary.schemas[ch.schema_id].name)
            for cid, ch in summary.channels.items()}


def read_recording(path, topics=None, start_time=None, end_time=None):
    """Yield ``(topic, log time in ns, decoded message)`` in log-time order.

    Parameters
    ----------
    topics : iterable of str, optional
        Only these topics.
    start_time, end_time : int, optional
        Log-time window, nanoseconds (end exclusive).
    """
    from lfcs.io.recording.mcap_writer import require_mcap

    import inspect

    require_mcap()
    with open(path, "rb") as fh:
        reader = _reader(fh)
        names = inspect.signature(reader.iter_decoded_messages).parameters
        window = ({"starting_at": start_time, "ending_before": end_time}
                  if "starting_at" in names else {"start_time": start_time, "end_time": end_time})
        for _, channel, message, decoded in reader.iter_decoded_messages(
                topics=None if topics is None else list(topics), log_time_order=True,
                **{k: v for k, v in window.items() if v is not None}):
            yield channel.topic, message.log_time, decoded
