"""MCAP recordings for Foxglove: protobuf wire bytes, the chunked file, the writer and the reader."""
