"""`vfgrasp run --live [PORT]`: the run's channels served over Foxglove's WebSocket protocol
while it goes, from the same publishing point as the run log (channels.Publisher).

Foxglove (desktop or browser) connects with "Open connection" -> Foxglove WebSocket ->
ws://127.0.0.1:PORT; the layout shipped beside this module (foxglove/vfgrasp.json) arranges the
camera with its overlays, the IfG and force plots, the tree status and the 3D view of the frames.
The server listens on the loopback interface only.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import foxglove

from vfgrasp_bt.app.channels import ChannelSpec
from vfgrasp_bt.core.errors import VfgraspError

DEFAULT_PORT = 8765
LAYOUT = Path(__file__).parent / "foxglove" / "vfgrasp.json"


class LiveError(VfgraspError):
    """The live view's server could not start (e.g. the port is taken)."""


class LiveSink:
    """A Foxglove WebSocket server on 127.0.0.1:`port` (0: any free port; `port` then says which)."""

    def __init__(self, port: int = DEFAULT_PORT, host: str = "127.0.0.1"):
        self.context = foxglove.Context()
        try:
            self.server = foxglove.start_server(name="vfgrasp", host=host, port=port, context=self.context)
        except Exception as e:  # noqa: BLE001 - the SDK raises its own error types: say it in one line
            raise LiveError(f"cannot serve the live view on {host}:{port}: {e}") from None
        self.port = self.server.port
        self._channels: dict[str, foxglove.Channel] = {}

    @staticmethod
    def layout_path() -> Path:
        return LAYOUT

    def add_channel(self, spec: ChannelSpec) -> None:
        schema = foxglove.Schema(name=spec.schema_name, encoding=spec.schema_encoding, data=spec.schema_data)
        self._channels[spec.topic] = foxglove.Channel(spec.topic, schema=schema, message_encoding=spec.message_encoding,
                                                      context=self.context)

    def write(self, messages: Sequence[tuple[str, int, bytes]]) -> None:
        for topic, log_time_ns, data in messages:
            self._channels[topic].log(data, log_time=log_time_ns)

    def close(self) -> None:
        for c in self._channels.values():
            c.close()
        self.server.stop()
