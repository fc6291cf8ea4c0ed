"""mcap_journal: the file is a readable MCAP after every write the process can be killed between,
including writes the kernel cuts short at a page boundary; close() compacts it into an indexed one."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from mcap.reader import make_reader

from vfgrasp_bt.app import mcap_journal as J


def read_all(path: Path) -> tuple[list[tuple[str, int, bytes]], list[str], list[str]]:
    with open(path, "rb") as f:
        reader = make_reader(f)
        msgs = [(ch.topic, m.log_time, m.data) for _s, ch, m in reader.iter_messages(log_time_order=False)]
    with open(path, "rb") as f:
        meta = [m.name for m in make_reader(f).iter_metadata()]
    with open(path, "rb") as f:
        atts = [a.name for a in make_reader(f).iter_attachments()]
    return msgs, meta, atts


def payload(i: int) -> bytes:
    # sizes that cross pages and the growth step now and then
    return bytes([i % 251]) * (50 + (i * 977) % 9000 + (J.GROW + 10 if i == 7 else 0))


def test_messages_metadata_and_attachments_round_trip(tmp_path):
    path = tmp_path / "log.mcap"
    with J.McapJournal(path, profile="vfgrasp") as j:
        sid = j.register_schema("demo.Thing", "jsonschema", b'{"type": "object"}')
        cid = j.register_channel("/thing", "json", sid, {"unit": "N"})
        j.add_metadata("run", {"recipe": "sausage"})
        j.add_attachment("recipe.yaml", "text/yaml", b"recipe: sausage\n")
        for i in range(12):
            j.add_message(cid, 1_000 + i, payload(i))
        # readable while open, linearly (no summary yet)
        msgs, meta, atts = read_all(path)
        assert [m[1] for m in msgs] == [1_000 + i for i in range(12)]
        assert meta == ["run"] and atts == ["recipe.yaml"]
    # compacted: indexed, same content
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.chunk_indexes and summary.statistics.message_count == 12
    msgs, meta, atts = read_all(path)
    assert [m[2] for m in msgs] == [payload(i) for i in range(12)]
    assert meta == ["run"] and atts == ["recipe.yaml"]


def test_an_existing_log_is_never_overwritten(tmp_path):
    path = tmp_path / "log.mcap"
    path.write_bytes(b"somebody's file")
    with pytest.raises(FileExistsError):
        J.McapJournal(path)
    assert path.read_bytes() == b"somebody's file"
    assert list(tmp_path.iterdir()) == [path]


def test_readable_after_every_write_and_every_page_cut(tmp_path, monkeypatch):
    """Replay every pwrite into a shadow file; after each one, and after each way the kernel may
    cut a multi-page write short, the shadow must be a readable MCAP holding a prefix of the
    messages."""
    shadow = bytearray()
    checked = 0
    real_pwrite = os.pwrite

    def apply(buf: bytearray, data: bytes, offset: int) -> None:
        if len(buf) < offset + len(data):
            buf.extend(bytes(offset + len(data) - len(buf)))
        buf[offset:offset + len(data)] = data

    def check(buf: bytearray, written_so_far: int) -> None:
        nonlocal checked
        p = tmp_path / "shadow.mcap"
        p.write_bytes(bytes(buf))
        msgs, _meta, _atts = read_all(p)
        assert len(msgs) <= written_so_far + 1
        assert [m[2] for m in msgs] == [payload(i) for i in range(len(msgs))]
        checked += 1

    state = {"n": 0}

    def spy(fd: int, data: bytes, offset: int) -> int:
        if shadow or (offset == 0 and data.startswith(J.MAGIC)):
            # every cut at a page boundary inside this write
            cut = (offset // J.PAGE + 1) * J.PAGE
            while cut < offset + len(data):
                trial = bytearray(shadow)
                apply(trial, data[:cut - offset], offset)
                check(trial, state["n"])
                cut += J.PAGE
            apply(shadow, data, offset)
            check(shadow, state["n"])
        return real_pwrite(fd, data, offset)

    monkeypatch.setattr(J.os, "pwrite", spy)
    j = J.McapJournal(tmp_path / "log.mcap")
    cid = j.register_channel("/x", "octets", j.register_schema("x", "", b""))
    for i in range(10):
        state["n"] = i
        j.add_message(cid, i, payload(i))
    j.close(compact=False)
    assert checked > 100
    msgs, _m, _a = read_all(tmp_path / "log.mcap")
    assert len(msgs) == 10


CHILD = textwrap.dedent("""
    import sys
    from vfgrasp_bt.app.mcap_journal import McapJournal
    j = McapJournal(sys.argv[1])
    cid = j.register_channel("/x", "octets", j.register_schema("x", "", b""))
    i = 0
    while True:
        j.add_message(cid, i, bytes([i % 251]) * (100 + (i * 7919) % 20000))
        i += 1
        if i % 50 == 0:
            print(i, flush=True)
""")


@pytest.mark.parametrize("after_lines", [1, 3, 8])
def test_a_process_killed_while_writing_leaves_a_readable_log(tmp_path, after_lines):
    path = tmp_path / "log.mcap"
    proc = subprocess.Popen([sys.executable, "-c", CHILD, str(path)], stdout=subprocess.PIPE, text=True,
                            cwd=Path(__file__).resolve().parents[2])
    assert proc.stdout is not None
    for _ in range(after_lines):
        assert proc.stdout.readline()
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    msgs, _meta, _atts = read_all(path)
    assert len(msgs) >= after_lines * 50
    assert all(m[1] == i for i, m in enumerate(msgs))


def test_a_batch_shows_at_once_and_a_full_disk_leaves_the_file_valid(tmp_path, monkeypatch):
    import errno

    path = tmp_path / "log.mcap"
    j = J.McapJournal(path)
    cid = j.register_channel("/x", "octets", j.register_schema("x", "", b""))
    j.add_messages([(cid, i, payload(i), None, i) for i in range(5)])
    assert [m[2] for m in read_all(path)[0]] == [payload(i) for i in range(5)] and j.messages == 5

    def full(fd, offset, length):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(J.os, "posix_fallocate", full)
    with pytest.raises(OSError, match="No space left"):
        j.add_message(cid, 99, bytes(J.GROW + 1))
    assert len(read_all(path)[0]) == 5, "nothing of the refused message is visible"
    monkeypatch.undo()
    real = os.pwrite
    monkeypatch.setattr(J.os, "pwrite", lambda fd, data, offset: real(fd, data[: len(data) // 2], offset))
    with pytest.raises(OSError, match=r"No space left on device \(\d+ of \d+ bytes written\)"):
        j.add_message(cid, 100, b"x" * 100)
    monkeypatch.undo()
    assert len(read_all(path)[0]) == 5
    j.close(compact=False)
