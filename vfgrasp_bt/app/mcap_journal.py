"""An MCAP file that the standard reader opens at every moment of a run, SIGKILL included.

A normal MCAP writer puts the footer (and the summary it points to) at the end only when the file
is closed: a process killed before that leaves a file whose last bytes are not a footer, and
`mcap.reader.make_reader(f).iter_messages()` then fails. This writer keeps the file valid after
every system call:

    magic header | records ... | pad | footer(summary_start=0) magic

- New records are first written inside the payload of the trailing `pad` record (a private
  opcode: readers skip it), followed by a new pad header covering the rest of the free space.
- One 8-byte write of the old pad's length (set to 0) then makes them visible.
- When the free space runs out, a new footer is written further on (the old footer still ends
  what a linear reader sees), then one 8-byte write stretches the pad over the old footer.

A footer with `summary_start = 0` makes the standard reader read the file linearly. Writes that
must be indivisible are at most 37 bytes and never cross a page (the kernel may cut a longer
write short when a fatal signal arrives between two pages). On `close()` the file is rewritten as
an ordinary indexed, chunked MCAP (into a temporary file, then renamed over it), so a finished run
seeks fast in Foxglove; if that fails (a full disk), the journal, valid as it is, stays.

The space the next records go to is allocated (`posix_fallocate`) when the free space is
reserved, so a full disk shows as an `OSError` (ENOSPC) from the call that reserves it, before
anything is made visible: the file stays valid, and the caller decides what to do. A short write
(which the kernel reports instead of an error) is raised as ENOSPC too.

Power loss is not covered (the page cache is not synced after every write).
"""

from __future__ import annotations

import errno
import os
import struct
from pathlib import Path

from mcap.data_stream import RecordBuilder
from mcap.records import Attachment, Channel, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

MAGIC = b"\x89MCAP0\r\n"
PAD_OPCODE = 0xF0
"""A private record type (0x80-0xFF): MCAP readers skip records they do not know."""

PAGE = 4096
HEADER_LEN = 9  # opcode (1) + length (8)
TAIL_LEN = HEADER_LEN + 20 + len(MAGIC)  # footer record + magic
GROW = 1 << 20
"""Free space reserved at a time (bytes): one extension per ~1 MiB of records."""


def _pad_header(length: int) -> bytes:
    return struct.pack("<BQ", PAD_OPCODE, length)


def _tail() -> bytes:
    b = RecordBuilder()
    Footer(summary_start=0, summary_offset_start=0, summary_crc=0).write(b)
    return b.end() + MAGIC


def _pwrite(fd: int, data: bytes, offset: int) -> None:
    """Write all of `data` at `offset`; a short write (the disk filled up) is raised as ENOSPC."""
    written = os.pwrite(fd, data, offset)
    if written != len(data):
        raise OSError(errno.ENOSPC, f"{os.strerror(errno.ENOSPC)} ({written} of {len(data)} bytes written)")


def _safe(offset: int, size: int) -> bool:
    """True when `size` bytes at `offset` lie within one page."""
    return offset // PAGE == (offset + size - 1) // PAGE


class McapJournal:
    """Write MCAP records to `path` so the file stays readable after every call (see module doc).

    Register schemas and channels, add messages, metadata and attachments; `close()` compacts the
    file into an indexed MCAP. Ids are assigned here (schemas and channels from 1)."""

    def __init__(self, path: str | os.PathLike[str], profile: str = "", library: str = "vfgrasp-bt"):
        self.path = Path(path)
        self.profile = profile
        self.library = library
        self._schemas: dict[int, Schema] = {}
        self._channels: dict[int, Channel] = {}
        self.messages = 0
        b = RecordBuilder()
        Header(profile=profile, library=library).write(b)
        head = MAGIC + b.end()
        if len(head) + HEADER_LEN + TAIL_LEN > PAGE:
            raise ValueError("MCAP profile and library names too long for the journal's first page")
        # the first page is complete before the file has its name: header, a pad, the footer
        self._pad = len(head)
        self._footer = PAGE - TAIL_LEN
        first = head + _pad_header(self._footer - self._pad - HEADER_LEN)
        first += bytes(self._footer - len(first)) + _tail()
        tmp = self.path.with_name(f".{self.path.name}.new")
        fd = os.open(tmp, os.O_RDWR | os.O_CREAT | os.O_TRUNC, 0o644)
        try:
            _pwrite(fd, first, 0)
            os.link(tmp, self.path)  # refuses an existing file: one run, one log
        except BaseException:
            os.close(fd)
            raise
        finally:
            tmp.unlink(missing_ok=True)
        self._fd: int | None = fd

    @staticmethod
    def _footer_at(at_least: int) -> int:
        """The first offset >= `at_least` where the footer and magic fit in one page."""
        off = at_least
        while not _safe(off, TAIL_LEN):
            off = (off // PAGE + 1) * PAGE
        return off

    # records -----------------------------------------------------------------------------------
    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        sid = len(self._schemas) + 1
        self._schemas[sid] = Schema(id=sid, name=name, encoding=encoding, data=data)
        self._append(self._schemas[sid])
        return sid

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: dict[str, str] | None = None) -> int:
        cid = len(self._channels) + 1
        self._channels[cid] = Channel(id=cid, topic=topic, message_encoding=message_encoding,
                                      schema_id=schema_id, metadata=dict(metadata or {}))
        self._append(self._channels[cid])
        return cid

    def add_message(self, channel_id: int, log_time_ns: int, data: bytes, publish_time_ns: int | None = None,
                    sequence: int = 0) -> None:
        self.add_messages([(channel_id, log_time_ns, data, publish_time_ns, sequence)])

    def add_messages(self, messages: list[tuple[int, int, bytes, int | None, int]]) -> None:
        """Several messages (channel id, log time ns, data, publish time ns or None, sequence) made
        visible together: one write of the records and one of the length that shows them."""
        records = []
        for channel_id, log_time_ns, data, publish_time_ns, sequence in messages:
            if channel_id not in self._channels:
                raise KeyError(f"unknown channel id {channel_id}")
            records.append(Message(channel_id=channel_id, sequence=sequence, log_time=log_time_ns,
                                   publish_time=log_time_ns if publish_time_ns is None else publish_time_ns,
                                   data=data))
        self._append(*records)
        self.messages += len(records)

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self._append(Metadata(name=name, metadata=dict(data)))

    def add_attachment(self, name: str, media_type: str, data: bytes, log_time_ns: int = 0) -> None:
        self._append(Attachment(log_time=log_time_ns, create_time=log_time_ns, name=name,
                                media_type=media_type, data=data))

    def _append(self, *records: Schema | Channel | Message | Metadata | Attachment) -> None:
        if self._fd is None:
            raise ValueError(f"{self.path}: the MCAP journal is closed")
        b = RecordBuilder()
        for record in records:
            record.write(b)
        data = b.end()
        # where the next pad header goes: its length field must not cross a page
        start = self._pad + HEADER_LEN
        nxt = start + len(data)
        filler = b""
        if not _safe(nxt + 1, 8):  # a filler pad moves the next pad header to a page start
            size = (PAGE - nxt % PAGE) % PAGE
            size += PAGE if size < HEADER_LEN else 0
            filler = _pad_header(size - HEADER_LEN) + bytes(size - HEADER_LEN)
            nxt += size
        if nxt + HEADER_LEN > self._footer:
            self._grow(nxt + HEADER_LEN + GROW)
        # 1. invisible: the records and a new pad header inside the current pad's payload
        _pwrite(self._fd, data + filler + _pad_header(self._footer - nxt - HEADER_LEN), start)
        # 2. one small write shows them: the old pad now covers nothing
        _pwrite(self._fd, struct.pack("<Q", 0), self._pad + 1)
        self._pad = nxt

    def _grow(self, at_least: int) -> None:
        footer = self._footer_at(at_least)
        # the space first (ENOSPC here changes nothing), then the new footer: a linear reader still
        # stops at the old one, which the pad ends at
        os.posix_fallocate(self._fd, self._footer, footer + TAIL_LEN - self._footer)
        _pwrite(self._fd, _tail(), footer)
        _pwrite(self._fd, struct.pack("<Q", footer - self._pad - HEADER_LEN), self._pad + 1)
        self._footer = footer

    # closing -----------------------------------------------------------------------------------
    def close(self, compact: bool = True) -> str | None:
        """Close the journal; with `compact`, rewrite it as an indexed MCAP. Returns why the
        compaction did not happen (the journal is kept, readable), or None."""
        if self._fd is None:
            return None
        os.close(self._fd)
        self._fd = None
        if not compact:
            return None
        tmp = self.path.with_name(self.path.name + ".compact")
        try:
            compact_mcap(self.path, tmp, self.profile, self.library)
            os.replace(tmp, self.path)
        except OSError as e:
            tmp.unlink(missing_ok=True)
            return f"{self.path.name} kept unindexed: {e}"
        return None

    def __enter__(self) -> McapJournal:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()


def compact_mcap(src: Path, dst: Path, profile: str = "", library: str = "vfgrasp-bt") -> int:
    """Copy every record of a readable MCAP (`src`, read linearly) into an indexed, chunked one
    at `dst`; returns the number of messages."""
    count = 0
    with open(src, "rb") as f, open(dst, "wb") as out:
        w = Writer(out, compression=CompressionType.ZSTD)
        w.start(profile=profile, library=library)
        schema_ids: dict[int, int] = {}
        channel_ids: dict[int, int] = {}
        for record in StreamReader(f, record_size_limit=None).records:
            if isinstance(record, Schema):
                schema_ids[record.id] = w.register_schema(record.name, record.encoding, record.data)
            elif isinstance(record, Channel):
                channel_ids[record.id] = w.register_channel(record.topic, record.message_encoding,
                                                            schema_ids.get(record.schema_id, 0), record.metadata)
            elif isinstance(record, Message):
                w.add_message(channel_ids[record.channel_id], record.log_time, record.data, record.publish_time,
                              record.sequence)
                count += 1
            elif isinstance(record, Metadata):
                w.add_metadata(record.name, record.metadata)
            elif isinstance(record, Attachment):
                w.add_attachment(record.create_time, record.log_time, record.name, record.media_type, record.data)
        w.finish()
        out.flush()
        os.fsync(out.fileno())
    return count


__all__ = ["McapJournal", "compact_mcap"]
