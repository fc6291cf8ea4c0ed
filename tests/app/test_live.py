"""live: a WebSocket client speaking Foxglove's protocol subscribes to a running run's channels and
receives a camera image and a tree status (loopback only)."""

from __future__ import annotations

import asyncio
import json
import struct
import threading

import py_trees
import websockets
from foxglove import messages as fm

from behaviours.move import Move
from drivers.mock import cell_from_rig, make_rig
from drivers.replay import decode_fields
from vfgrasp_bt.app.runner import Runner, RunOptions
from vfgrasp_bt.core.limits import Limits

WANTED = ("/camera/color", "/tree")


class Client:
    """Connects, reads `advertise`, subscribes to WANTED and keeps the first message of each."""

    def __init__(self) -> None:
        self.port: int | None = None
        self.ready = threading.Event()
        self.subscribed = threading.Event()
        self.done = threading.Event()
        self.channels: dict[int, dict] = {}
        self.got: dict[str, bytes] = {}
        self.error: BaseException | None = None

    def run(self) -> None:
        try:
            asyncio.run(self._main())
        except BaseException as e:  # noqa: BLE001 - reported by the test
            self.error = e
        finally:
            self.subscribed.set()
            self.done.set()

    async def _main(self) -> None:
        assert self.ready.wait(30)
        async with websockets.connect(f"ws://127.0.0.1:{self.port}",
                                      subprotocols=["foxglove.sdk.v1", "foxglove.websocket.v1"]) as ws:
            by_sub: dict[int, str] = {}
            while len(self.got) < len(WANTED):
                msg = await asyncio.wait_for(ws.recv(), 30)
                if isinstance(msg, str):
                    op = json.loads(msg)
                    if op["op"] == "advertise":
                        subs = []
                        for c in op["channels"]:
                            self.channels[c["id"]] = c
                            if c["topic"] in WANTED:
                                by_sub[len(subs) + 1] = c["topic"]
                                subs.append({"id": len(subs) + 1, "channelId": c["id"]})
                        await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
                        self.subscribed.set()
                    continue
                opcode, sub = struct.unpack_from("<BI", msg)
                if opcode == 1:  # message data: opcode, subscription id, log time (ns), payload
                    self.got.setdefault(by_sub[sub], msg[13:])


def test_a_foxglove_client_receives_an_image_and_the_tree(tmp_path):
    client = Client()
    thread = threading.Thread(target=client.run, daemon=True)
    thread.start()
    runner: Runner | None = None

    def wait_for_client(_bt: py_trees.trees.BehaviourTree) -> None:
        if not client.ready.is_set():
            client.port = runner.live.port
            client.ready.set()
            client.subscribed.wait(30)
        if not client.done.is_set():
            client.done.wait(0.2)  # until a message got through: one published before the subscription is lost

    tree = py_trees.composites.Sequence("tree", memory=True, children=[
        Move(name="tree/move", to={"x_mm": 250, "y_mm": 0, "z_mm": 100}, speed_mm_s=20)])
    runner = Runner(tree, cell_from_rig(make_rig()), limits=Limits(), info={"recipe": "live"},
                    options=RunOptions(run_dir=tmp_path / "run", quiet=True, live_port=0, handle_signals=False),
                    pre_tick_handlers=[wait_for_client])
    result = runner.run()
    thread.join(30)
    assert client.error is None, repr(client.error)
    assert result.ok
    topics = {c["topic"]: c for c in client.channels.values()}
    assert topics["/camera/color"]["schemaName"] == "foxglove.CompressedImage"
    assert topics["/tree"]["schemaEncoding"] == "jsonschema" and topics["/tree"]["encoding"] == "json"
    assert set(client.got) == set(WANTED)
    s = fm.CompressedImage.get_schema()
    image = decode_fields(s.name, bytes(s.data), client.got["/camera/color"])
    assert image["format"] == "png" and image["data"].startswith(b"\x89PNG")
    status = json.loads(client.got["/tree"])
    assert {"tick", "cell_time_s", "status", "tip", "nodes"} <= set(status)
    assert any(n["path"] == "tree/move" for n in status["nodes"])


def test_the_layout_shows_channels_the_log_has():
    from vfgrasp_bt.app.channels import channel_specs
    from vfgrasp_bt.app.live import LAYOUT

    layout = json.loads(LAYOUT.read_text())
    topics = {s.topic for s in channel_specs()}
    text = json.dumps(layout["configById"])
    shown = {t for t in topics if f'"{t}' in text}
    assert {"/camera/color", "/camera/annotations", "/camera/calibration", "/grasp/ifg", "/force", "/tree",
            "/events", "/hand/closure"} <= shown
    panels = {k.split("!")[0] for k in layout["configById"]}
    assert {"Image", "Plot", "3D", "RawMessages"} <= panels
