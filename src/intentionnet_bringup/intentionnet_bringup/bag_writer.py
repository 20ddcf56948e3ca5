"""MCAP bag writing with rosbags, fed raw CDR bytes, so a run can be replayed and evaluated later."""

from __future__ import annotations

from pathlib import Path

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore


class RawBagWriter:
    """Adds a connection per topic on first use and writes serialized messages as they come."""

    def __init__(self, path: Path, custom_data: dict[str, str] | None = None):
        path = Path(path)
        if path.exists():
            raise FileExistsError(f'{path}: a bag already exists there; choose a new output folder')
        self.path = path
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        self.writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        for key, value in (custom_data or {}).items():   # metadata.yaml custom_data: how the bag was made
            self.writer.set_custom_data(key, value)
        self.connections: dict[str, object] = {}
        self.counts: dict[str, int] = {}

    def write(self, topic: str, type_name: str, stamp_ns: int, data: bytes) -> None:
        """Write one message; the first message of a topic declares its connection."""
        if topic not in self.connections:
            self.connections[topic] = self.writer.add_connection(topic, type_name, typestore=self.typestore)
            self.counts[topic] = 0
        self.writer.write(self.connections[topic], stamp_ns, data)
        self.counts[topic] += 1

    def close(self) -> None:
        """Finish the file (index and metadata); a bag is only readable after this."""
        self.writer.close()
