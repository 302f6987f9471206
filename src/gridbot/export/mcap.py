"""``gridbot export RUN --mcap FILE``: a run as an MCAP file of ROS 2 messages (Foxglove).

The topics, frames and rates of :mod:`gridbot.export.ros` (docs/formats.md, "ROS 2"),
each message CDR-encoded with its ``ros2msg`` schema, in zstd-compressed chunks, the
``ros2`` profile; a ``gridbot`` metadata record names the run. Read it back with
``mcap.reader.make_reader(f, decoder_factories=[mcap_ros2.decoder.DecoderFactory()])``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from gridbot.export import ros


def write(data: Any, path: Path) -> dict:
    from mcap.well_known import MessageEncoding, SchemaEncoding
    from mcap.writer import CompressionType, Writer

    run = ros.RosRun.read(data, workdir=Path(path).parent)
    counts = {t.name: 0 for t in ros.TOPICS}
    with open(path, "wb") as f:
        w = Writer(f, compression=CompressionType.ZSTD)
        w.start(profile="ros2", library="gridbot export (mcap)")
        channels = {}
        for t in ros.TOPICS:
            sid = w.register_schema(t.msgtype, SchemaEncoding.ROS2, ros.msgdef(t.msgtype).encode())
            channels[t.name] = w.register_channel(
                t.name, MessageEncoding.CDR, sid, metadata={"rate": t.rate}
            )
        seq = dict.fromkeys(channels, 0)
        for topic, stamp, raw in ros.messages(run):
            w.add_message(
                channels[topic], log_time=stamp, data=raw, publish_time=stamp, sequence=seq[topic]
            )
            seq[topic] += 1
            counts[topic] += 1
        w.add_metadata("gridbot", ros.metadata(data, run.frames))
        w.finish()
    return {
        "messages": sum(counts.values()),
        "scan": run.frames.source,
        "replay_s": run.frames.seconds,
        "per_topic": counts,
    }
