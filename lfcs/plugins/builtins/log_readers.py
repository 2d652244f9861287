"""Built-in plugin ``lfcs-log-readers``: the text logs ``carmen``, ``scans-text`` and ``jsonl``."""

from __future__ import annotations

from lfcs.plugins.hookspecs import hookimpl


@hookimpl
def lfcs_register_log_readers(registry):
    from lfcs.io.logs.carmen import CarmenParams, CarmenReader
    from lfcs.io.logs.jsonl_log import JsonlReader, JsonlReaderParams
    from lfcs.io.logs.scantext import SUFFIXES, ScanTextReader

    registry.register("carmen", CarmenReader.from_params, params=CarmenParams,
                      suffixes=(".clf", ".clf.gz", ".log", ".log.gz"),
                      description="CARMEN logs (FLASER, ROBOTLASER1, ODOM), plain or gzipped, "
                                  "streamed")
    registry.register("scans-text", lambda params: ScanTextReader(), suffixes=SUFFIXES,
                      description="one scan a line: stamp angle_min angle_increment range_min "
                                  "range_max n r...")
    registry.register("jsonl", JsonlReader, params=JsonlReaderParams,
                      suffixes=(".jsonl", ".jsonl.gz"),
                      description="lfcs JSON-lines logs (odom and scan records)")
