"""``gridbot export RUN --rosbag2 DIR``: a run as a ROS 2 bag (``ros2 bag play DIR``).

The topics of :mod:`gridbot.export.ros` written with ``rosbags`` as a rosbag2 folder,
format version 9, sqlite3 storage (``DIR/DIR.db3`` and ``metadata.yaml``: the storage every
rosbag2 release reads; the MCAP export is the other file format). ``/map`` and
``/recalled_borders`` are offered ``transient_local`` (latched): ``ros2 bag play``
republishes them to late subscribers (RViz, Nav2). Read it back with
``rosbags.rosbag2.Reader(DIR)`` and a type store's ``deserialize_cdr``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from gridbot.export import ros


def _qos(latched: bool):
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )

    never = QosTime(0, 0)  # 0: the default (infinite) deadline, lifespan and lease
    return Qos(
        QosHistory.KEEP_LAST,
        1 if latched else 10,
        QosReliability.RELIABLE,
        QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE,
        never,
        never,
        QosLiveliness.AUTOMATIC,
        never,
        False,
    )


def write(data: Any, path: Path) -> dict:
    """Write the bag as the folder ``path`` (which must not exist)."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    run = ros.RosRun.read(data, workdir=Path(path).parent)
    counts = {t.name: 0 for t in ros.TOPICS}
    ts = ros.typestore()
    with Writer(path, version=9, storage_plugin=StoragePlugin.SQLITE3) as w:
        for key, value in ros.metadata(data, run.frames).items():
            w.set_custom_data(f"gridbot.{key}", value)
        conns = {
            t.name: w.add_connection(
                t.name, t.msgtype, typestore=ts, offered_qos_profiles=[_qos(t.latched)]
            )
            for t in ros.TOPICS
        }
        for topic, stamp, raw in ros.messages(run):
            w.write(conns[topic], stamp, raw)
            counts[topic] += 1
    return {
        "messages": sum(counts.values()),
        "scan": run.frames.source,
        "storage": "sqlite3",
        "replay_s": run.frames.seconds,
        "per_topic": counts,
    }
