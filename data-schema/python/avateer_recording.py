"""A Python reader of avateer's channel recordings (`.avrec`) and of the assets they carry.

Written from data-schema/docs/recording.md alone, on avateer_wire.py (see there for what it needs).

    rec = read_recording("session.avrec")     # Recording: version, start_wall_clock_ns, patterns, messages
    for m in rec.messages:                    # RecordedMessage: subject, time_offset_ns, payload
        ...                                   # avateer_wire.parse_subject / decode_message
    assets = recorded_assets(rec)             # {(room, user, id): RecordedAsset}, checked against the announce

Errors are avateer_wire.WireError, naming the file and the field (`records[7].crc32`).
"""

import dataclasses
import struct
import zlib
from typing import Dict, List, Tuple

from avateer_wire import (MAX_MESSAGE_BYTES, AssetInfo, AssetJoiner, WireError, decode_channel_announce, identify,
                          parse_asset_reply, parse_subject)

# --- Recording (recording.md)

MAGIC = b"\x89AVR\r\n\x1a\n"
FORMAT_NAME = b"avateer.recording"


@dataclasses.dataclass
class RecordedMessage:
    subject: str
    time_offset_ns: int
    payload: bytes


@dataclasses.dataclass
class Recording:
    version: int
    start_wall_clock_ns: int
    patterns: List[str]
    messages: List[RecordedMessage]


def _pattern_matches(pattern: str, subject: str) -> bool:
    p, s = pattern.split("."), subject.split(".")
    for i, tok in enumerate(p):
        if tok == ">":
            return len(s) > i
        if i >= len(s) or (tok != "*" and tok != s[i]):
            return False
    return len(s) == len(p)


def _valid_subject(s: str, wildcards: bool) -> bool:
    if not 1 <= len(s) <= 1024 or any(ord(c) <= 0x20 or ord(c) == 0x7F for c in s):
        return False
    tokens = s.split(".")
    for i, t in enumerate(tokens):
        if not t or (not wildcards and t in ("*", ">")) or (t == ">" and i != len(tokens) - 1):
            return False
    return True


def decode_recording(data: bytes, source: str) -> Recording:
    def need(pos, n, where):
        if pos + n > len(data):
            raise WireError(source, where, "truncated: the file ends early")

    need(0, 10, "magic")
    if data[:8] != MAGIC:
        raise WireError(source, "magic", "not an avateer recording")
    name_len = struct.unpack_from("<H", data, 8)[0]
    need(10, name_len + 16, "format")
    if data[10:10 + name_len] != FORMAT_NAME:
        raise WireError(source, "format", "expected avateer.recording")
    pos = 10 + name_len
    version, start, count = struct.unpack_from("<IqI", data, pos)
    if version != 1:
        raise WireError(source, "version", f"this reader reads version 1, the file is version {version}")
    if not 1 <= count <= 256:
        raise WireError(source, "patterns", f"expected 1..256 patterns, found {count}")
    pos += 16
    patterns = []
    for i in range(count):
        need(pos, 2, f"patterns[{i}]")
        n = struct.unpack_from("<H", data, pos)[0]
        if not 1 <= n <= 1024:
            raise WireError(source, f"patterns[{i}]", f"length {n}, expected 1..1024")
        need(pos + 2, n, f"patterns[{i}]")
        patterns.append(data[pos + 2:pos + 2 + n].decode("ascii", "replace"))
        pos += 2 + n
    need(pos, 4, "header_crc32")
    if zlib.crc32(data[:pos]) != struct.unpack_from("<I", data, pos)[0]:
        raise WireError(source, "header_crc32", "checksum mismatch (the file is damaged)")
    pos += 4
    for i, p in enumerate(patterns):
        if not _valid_subject(p, wildcards=True):
            raise WireError(source, f"patterns[{i}]", f"{p!r} is not a subscription subject")
    if start < 0:
        raise WireError(source, "start_wall_clock_ns", "expected >= 0")
    messages, last = [], 0
    while True:
        i = len(messages)
        need(pos, 19, f"records[{i}]")
        kind, value, n, m, crc = struct.unpack_from("<BqHII", data, pos)
        if zlib.crc32(data[pos:pos + 15]) != crc:
            raise WireError(source, f"records[{i}].head_crc32", "checksum mismatch (the file is damaged)")
        pos += 19
        if kind == 0x45:  # 'E'
            if n != 0 or m != 0 or value != i:
                raise WireError(source, f"records[{i}].message_count", f"expected {i} messages and zero lengths")
            if pos != len(data):
                raise WireError(source, "end", "bytes after the end record")
            return Recording(version, start, patterns, messages)
        if kind != 0x4D:  # 'M'
            raise WireError(source, f"records[{i}].kind", f"unknown record kind {kind}")
        if not 1 <= n <= 1024:
            raise WireError(source, f"records[{i}].subject", f"length {n}, expected 1..1024")
        if m > MAX_MESSAGE_BYTES:
            raise WireError(source, f"records[{i}].payload", f"{m} bytes, above 8 MiB")
        need(pos, n + m + 4, f"records[{i}]")
        body = data[pos:pos + n + m]
        if zlib.crc32(body) != struct.unpack_from("<I", data, pos + n + m)[0]:
            raise WireError(source, f"records[{i}].crc32", "subject and payload checksum mismatch (the file is damaged)")
        subject = body[:n].decode("ascii", "replace")
        if not _valid_subject(subject, wildcards=False) or not any(_pattern_matches(p, subject) for p in patterns):
            raise WireError(source, f"records[{i}].subject", f"{subject!r} is not a literal subject of a header pattern")
        if value < last or value > 10**15:
            raise WireError(source, f"records[{i}].time_offset_ns", f"{value} is below the previous offset or above 1e15")
        last = value
        messages.append(RecordedMessage(subject, value, bytes(body[n:])))
        pos += n + m + 4


def read_recording(path) -> Recording:
    with open(path, "rb") as f:
        return decode_recording(f.read(), str(path))


# --- Assets carried in a recording (recording.md, "Assets in a recording")


@dataclasses.dataclass
class RecordedAsset:
    room: str
    user: str
    info: AssetInfo  # from the latest announce before its chunks that lists it
    data: bytes
    chunks: int


def recorded_assets(rec: Recording) -> Dict[Tuple[str, str, str], RecordedAsset]:
    """Every asset whose chunks the recording carries, joined and checked against its announce."""
    announced: Dict[Tuple[str, str, str], AssetInfo] = {}
    joiners: Dict[Tuple[str, str, str], AssetJoiner] = {}
    out: Dict[Tuple[str, str, str], RecordedAsset] = {}
    for m in rec.messages:
        s = parse_subject(m.subject)
        if s.kind == "channel" and s.stream == "announce" and identify(m.payload) == "ChannelAnnounce":
            a = decode_channel_announce(m.payload, m.subject)
            for info in a.assets:
                announced[(s.room, s.user, info.id)] = info
        if s.kind != "asset" or m.payload[:4] != b"AVR1":
            continue  # an overheard request (AVQ1) carries no bytes
        key = (s.room, s.user, s.asset_id)
        reply = parse_asset_reply(m.payload, m.subject)
        if reply.chunk == 0:
            joiners[key] = AssetJoiner(m.subject)
        if key not in joiners:
            raise WireError(m.subject, "chunk", f"chunk {reply.chunk} without chunk 0 before it")
        joiners[key].add(reply)
        if joiners[key].complete:
            j = joiners.pop(key)
            if key not in announced:
                raise WireError(m.subject, "id", "no announce before it lists this asset")
            out[key] = RecordedAsset(s.room, s.user, announced[key], j.finish(announced[key]), len(j.parts))
    if joiners:
        j = next(iter(joiners.values()))
        raise WireError(j.source, "chunk", f"the recording ends after {len(j.parts)} of {j.first.chunk_count} chunks")
    return out
