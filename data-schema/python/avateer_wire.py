"""A Python reader of avateer's wire messages and of the asset request/reply protocol.

Written from data-schema/docs/wire.md and the comments of data-schema/schemas/wire/*.fbs, to show
that those documents are enough for a new consumer: where the C++ decoder turned out to do what
they did not say (the arithmetic of a landmark, the padding rule, the limits), the documents were
fixed and this module follows them, not the C++. avateer_recording.py reads recordings
(docs/recording.md) with it; tests/data-schema/python_consumer_test.py checks that both decode
what the C++ decoders decode.
It needs Debian's python3-flatbuffers and the classes that `flatc --python` generates from the
.fbs files (package avateer.wire; the build writes them to build/data-schema/python/, which must
be on sys.path).

    s = parse_subject(subject)                       # Subject: kind "channel", "who", "asset", "other"
    if s.kind == "channel":
        m = decode_message(payload, subject)         # SkeletonFrame, FaceFrame, TextureFrame, ChannelAnnounce
        ok = matches_subject(m, s)                   # its user (an announce's room) is the subject's
    elif s.kind == "asset" and payload[:4] == b"AVR1":
        reply = parse_asset_reply(payload, subject)  # AssetJoiner joins the chunks of one asset

Every reader raises WireError, naming the source (the subject) and the field, on input the
documents say a reader must refuse. Units and axes are as the documents give them: landmarks in
image pixels (x right, y down, 0-based), positions in metres. python3-flatbuffers has no
verifier: decode_message turns the errors of a damaged buffer into WireError.
"""

import dataclasses
import hashlib
import struct
from typing import List, Optional, Tuple

from avateer.wire.ChannelAnnounce import ChannelAnnounce as FbChannelAnnounce
from avateer.wire.FaceFrame import FaceFrame as FbFaceFrame
from avateer.wire.Mat3 import Mat3 as FbMat3
from avateer.wire.Quat import Quat as FbQuat
from avateer.wire.SkeletonFrame import SkeletonFrame as FbSkeletonFrame
from avateer.wire.TextureFrame import TextureFrame as FbTextureFrame
from avateer.wire.Vec3 import Vec3 as FbVec3


class WireError(ValueError):
    def __init__(self, source, field, what):
        super().__init__(f"{source}: {field}: {what}" if field else f"{source}: {what}")
        self.source, self.field, self.what = source, field, what


# --- wire.md: limits and names

MAX_MESSAGE_BYTES = 8 << 20
JOINT_COUNT = 17
JOINT_NAMES = ("torso", "neck", "head", "left_collar", "left_shoulder", "left_elbow", "left_wrist", "right_collar",
               "right_shoulder", "right_elbow", "right_wrist", "left_hip", "left_knee", "left_foot", "right_hip",
               "right_knee", "right_foot")
STREAMS = ("body", "face", "texture")  # the Stream enum's values 0, 1, 2
RICE_ESCAPE = 24


@dataclasses.dataclass
class Joint:
    position: Tuple[float, float, float]
    orientation: Optional[Tuple[float, ...]]  # 9 floats, column-major (columns = the joint's axes)
    confidence: float


@dataclasses.dataclass
class SkeletonFrame:
    schema_version: int
    user: str
    sequence: int
    capture_time_ns: int
    joints: List[Joint]
    media_time_ns: Optional[int] = None  # a file source's own time (wire.md, "Time"); None: live


@dataclasses.dataclass
class HeadPose:
    rotation: Tuple[float, float, float, float]  # w, x, y, z
    translation: Tuple[float, float, float]


@dataclasses.dataclass
class FaceFrame:
    schema_version: int
    user: str
    sequence: int
    capture_time_ns: int
    image_width: int
    image_height: int
    template_id: str
    landmarks: List[Tuple[float, float]]  # empty: no face in this frame
    visible: Optional[List[bool]]  # None: every landmark visible
    head_pose: Optional[HeadPose]
    weights: List[Tuple[str, float]]
    fit_quality: Optional[float]
    coding: int  # 0 fixed width, 1 delta-Rice, 2 second-order delta-Rice (None without landmarks)
    media_time_ns: Optional[int] = None  # a file source's own time (wire.md, "Time"); None: live


@dataclasses.dataclass
class TextureFrame:
    schema_version: int
    user: str
    face_sequence: int
    jpeg: bytes


@dataclasses.dataclass
class AssetInfo:
    id: str
    kind: str
    sha256: str
    size: int


@dataclasses.dataclass
class ChannelAnnounce:
    schema_version: int
    user: str
    room: str
    streams: List[str]
    template_id: Optional[str]
    avatar_id: Optional[str]
    assets: List[AssetInfo]
    wall_clock_offset_ns: int
    announce_period_ms: int
    sequence: int


# --- Subjects (wire.md: "Subjects a room subscriber also sees")


@dataclasses.dataclass
class Subject:
    kind: str  # "channel", "who", "asset" or "other"
    room: Optional[str] = None
    user: Optional[str] = None
    stream: Optional[str] = None  # channel: body, face, texture, announce
    asset_id: Optional[str] = None


def parse_subject(subject: str) -> Subject:
    t = subject.split(".")
    if len(t) < 3 or t[0] != "avateer":
        return Subject("other")
    if len(t) == 3 and t[2] == "_who":
        return Subject("who", room=t[1])
    if len(t) >= 5 and t[3] == "_asset":
        return Subject("asset", room=t[1], user=t[2], asset_id=".".join(t[4:]))
    if len(t) == 4 and not t[2].startswith("_") and not t[3].startswith("_"):
        return Subject("channel", room=t[1], user=t[2], stream=t[3])
    return Subject("other")


# --- FlatBuffers messages


def _check_buffer(payload: bytes, source: str, identifier: bytes) -> None:
    if len(payload) > MAX_MESSAGE_BYTES:
        raise WireError(source, "", f"{len(payload)} bytes, above the 8 MiB limit")
    if len(payload) < 8 or payload[4:8] != identifier:
        raise WireError(source, "file_identifier", f"expected {identifier.decode()}")


def _version(v: int, source: str, known=(1,)) -> int:
    if v not in known:
        raise WireError(source, "schema_version", f"version {v} is not one this reader knows {known}")
    return v


def _text(b: Optional[bytes]) -> Optional[str]:
    return None if b is None else b.decode("utf-8")


def _ubytes(length: int, item) -> bytes:
    """A [ubyte] vector, through the generated accessors (their *AsNumpy forms need numpy)."""
    return bytes(item(j) for j in range(length))


def identify(payload: bytes) -> Optional[str]:
    """The message type named by a buffer's file identifier (bytes 4..8), or None."""
    return {b"AVSK": "SkeletonFrame", b"AVFF": "FaceFrame", b"AVTX": "TextureFrame",
            b"AVCA": "ChannelAnnounce"}.get(bytes(payload[4:8])) if len(payload) >= 8 else None


def decode_skeleton_frame(payload: bytes, source: str) -> SkeletonFrame:
    _check_buffer(payload, source, b"AVSK")
    f = FbSkeletonFrame.GetRootAs(bytearray(payload), 0)
    version = _version(f.SchemaVersion(), source)
    if f.JointsLength() != JOINT_COUNT:
        raise WireError(source, "joints", f"expected exactly 17 joints, found {f.JointsLength()}")
    joints = []
    for i in range(JOINT_COUNT):
        j = f.Joints(i)
        p = j.Position(FbVec3())
        m = j.Orientation(FbMat3()).M()
        joints.append(Joint((p.X(), p.Y(), p.Z()), tuple(m) if j.HasOrientation() else None, j.Confidence()))
    return SkeletonFrame(version, _text(f.User()), f.Sequence(), f.CaptureTimeNs(), joints, _media_time(f.MediaTimeNs(), source))


class _Bits:
    """Reads a bit stream LSB-first: bit n is bit (n % 8) of byte n // 8."""

    def __init__(self, data: bytes):
        self.data, self.pos = data, 0

    def bit(self) -> int:
        if self.pos >= 8 * len(self.data):
            raise EOFError
        b = (self.data[self.pos >> 3] >> (self.pos & 7)) & 1
        self.pos += 1
        return b

    def bits(self, n: int) -> int:
        v = 0
        for i in range(n):
            v |= self.bit() << i
        return v


def _rice(r: _Bits, k: int, bits: int) -> int:
    """One Rice-coded zigzagged residual: z >> k ones, a zero, the low k bits; or the escape."""
    ones = 0
    while ones < RICE_ESCAPE and r.bit() == 1:
        ones += 1
    if ones == RICE_ESCAPE:  # 24 one-bits end the unary part; z follows in bits + 2 bits
        z = r.bits(bits + 2)
    else:
        z = (ones << k) | r.bits(k)
    return z >> 1 if z % 2 == 0 else -((z + 1) >> 1)


def unpack_landmarks(p, source: str, coding_allowed: bool) -> List[Tuple[float, float]]:
    """PackedLandmarks -> N (x, y) pixels. wire.md, "FaceFrame"; face_frame.fbs."""
    n, bits = p.Count(), (p.BitsX(), p.BitsY())
    origin, extent = (p.OriginX(), p.OriginY()), (p.ExtentX(), p.ExtentY())
    field = "landmarks"
    if not 1 <= n <= 100000:
        raise WireError(source, field + ".count", f"expected 1..100000, found {n}")
    for a in range(2):
        if bits[a] > 32:
            raise WireError(source, field + ".bits_" + "xy"[a], f"expected 0..32, found {bits[a]}")
        if not abs(origin[a]) <= 1e6:  # NaN fails too
            raise WireError(source, field + ".origin_" + "xy"[a], "expected a finite value within 1e6 px")
        if not 0 <= extent[a] <= 2e6 or origin[a] + extent[a] > 1e6:
            raise WireError(source, field + ".extent_" + "xy"[a], "expected 0..2e6, the box within 1e6 px")
    data = _ubytes(p.DataLength(), p.Data)
    coding = p.Coding()
    if coding != 0 and not coding_allowed:
        raise WireError(source, field + ".coding", f"coding {coding} needs schema_version 2")
    q = [[0] * n, [0] * n]
    if coding == 0:
        want = (n * (bits[0] + bits[1]) + 7) // 8
        if len(data) != want:
            raise WireError(source, field + ".data", f"expected {want} bytes, found {len(data)}")
        r = _Bits(data)
        for i in range(n):
            q[0][i], q[1][i] = r.bits(bits[0]), r.bits(bits[1])
    elif coding in (1, 2):
        ks = (p.RiceKX(), p.RiceKY())
        for a in range(2):
            if ks[a] > bits[a]:
                raise WireError(source, field + ".rice_k_" + "xy"[a], f"k = {ks[a]} is above bits = {bits[a]}")
        r = _Bits(data)
        try:
            for i in range(n):
                for a in range(2):
                    if coding == 1 or i == 0:
                        pred = q[a][i - 1] if i > 0 else 0
                    elif i == 1:
                        pred = q[a][0]
                    else:
                        pred = 2 * q[a][i - 1] - q[a][i - 2]
                    v = pred + _rice(r, ks[a], bits[a])
                    if v < 0 or v >= 1 << bits[a]:
                        raise WireError(source, field + ".data", f"landmark {i} decodes outside its box")
                    q[a][i] = v
        except EOFError:
            raise WireError(source, field + ".data", "the code ends early") from None
        if len(data) != (r.pos + 7) // 8:
            raise WireError(source, field + ".data", f"{len(data) - (r.pos + 7) // 8} bytes left over after the code")
        if r.pos % 8 and data[-1] >> (r.pos % 8):
            raise WireError(source, field + ".data", "a padding bit after the code is not zero")
    else:
        raise WireError(source, field + ".coding", f"unknown coding {coding}")
    # Double precision, the step first (wire.md): value = origin + q * (extent / (2^bits - 1)).
    step = [extent[a] / ((1 << bits[a]) - 1) if bits[a] else 0.0 for a in range(2)]
    return [(origin[0] + q[0][i] * step[0], origin[1] + q[1][i] * step[1]) for i in range(n)]


def decode_face_frame(payload: bytes, source: str) -> FaceFrame:
    _check_buffer(payload, source, b"AVFF")
    f = FbFaceFrame.GetRootAs(bytearray(payload), 0)
    version = _version(f.SchemaVersion(), source, (1, 2))
    if f.TemplateId() is None:
        raise WireError(source, "template_id", "missing")
    p = f.Landmarks()
    landmarks, visible, coding = [], None, None
    if p is not None:
        landmarks = unpack_landmarks(p, source, coding_allowed=version == 2)
        coding = p.Coding()
        if not p.VisibleIsNone():
            v = _ubytes(p.VisibleLength(), p.Visible)
            if len(v) != (len(landmarks) + 7) // 8:
                raise WireError(source, "landmarks.visible", f"expected {(len(landmarks) + 7) // 8} bytes, found {len(v)}")
            visible = [bool((v[i >> 3] >> (i & 7)) & 1) for i in range(len(landmarks))]
    hp = f.HeadPose()
    head_pose = None
    if hp is not None:
        q, t = hp.Rotation(FbQuat()), hp.Translation(FbVec3())
        head_pose = HeadPose((q.W(), q.X(), q.Y(), q.Z()), (t.X(), t.Y(), t.Z()))
    weights = [(_text(f.Weights(i).Name()), f.Weights(i).Value()) for i in range(f.WeightsLength())]
    fit = f.FitQuality()
    if not landmarks and (head_pose is not None or weights or (fit or 0) != 0):
        raise WireError(source, "landmarks", "a frame without a face carries no head pose, weights or fit quality")
    if not landmarks:
        fit = 0.0 if fit is None else fit  # wire.md: absent or 0, decoded as 0
    return FaceFrame(version, _text(f.User()), f.Sequence(), f.CaptureTimeNs(), f.ImageWidth(), f.ImageHeight(),
                     _text(f.TemplateId()), landmarks, visible, head_pose, weights, fit, coding,
                     _media_time(f.MediaTimeNs(), source))


def _media_time(value, source):
    """The optional media_time_ns (absent: None); a negative one is refused (wire.md, "Time")."""
    if value is not None and value < 0:
        raise WireError(source, "media_time_ns", f"expected >= 0, found {value}")
    return value


def decode_texture_frame(payload: bytes, source: str) -> TextureFrame:
    _check_buffer(payload, source, b"AVTX")
    f = FbTextureFrame.GetRootAs(bytearray(payload), 0)
    version = _version(f.SchemaVersion(), source)
    jpeg = _ubytes(f.JpegLength(), f.Jpeg)
    if jpeg[:2] != b"\xff\xd8":
        raise WireError(source, "jpeg", "expected a JPEG (starting FF D8)")
    return TextureFrame(version, _text(f.User()), f.FaceSequence(), jpeg)


def decode_channel_announce(payload: bytes, source: str) -> ChannelAnnounce:
    _check_buffer(payload, source, b"AVCA")
    f = FbChannelAnnounce.GetRootAs(bytearray(payload), 0)
    version = _version(f.SchemaVersion(), source)
    streams = []
    for i in range(f.StreamsLength()):
        s = f.Streams(i)
        if s >= len(STREAMS) or STREAMS[s] in streams:
            raise WireError(source, f"streams[{i}]", f"unknown or repeated stream {s}")
        streams.append(STREAMS[s])
    assets = []
    for i in range(f.AssetsLength()):
        a = f.Assets(i)
        info = AssetInfo(_text(a.Id()), _text(a.Kind()), _text(a.Sha256()), a.Size())
        if info.sha256 is None or len(info.sha256) != 64 or any(c not in "0123456789abcdef" for c in info.sha256):
            raise WireError(source, f"assets[{i}].sha256", "expected 64 lowercase hex digits")
        assets.append(info)
    if not 1 <= f.AnnouncePeriodMs() <= 3600000:
        raise WireError(source, "announce_period_ms", f"expected 1..3600000, found {f.AnnouncePeriodMs()}")
    return ChannelAnnounce(version, _text(f.User()), _text(f.Room()), streams, _text(f.TemplateId()) or None,
                           _text(f.AvatarId()) or None, assets, f.WallClockOffsetNs(), f.AnnouncePeriodMs(), f.Sequence())


_DECODERS = {"SkeletonFrame": decode_skeleton_frame, "FaceFrame": decode_face_frame,
             "TextureFrame": decode_texture_frame, "ChannelAnnounce": decode_channel_announce}


def matches_subject(message, subject: Subject) -> bool:
    """What a typed subscriber checks before using a message: its user (and an announce's room)
    is the subject's."""
    return message.user == subject.user and (not isinstance(message, ChannelAnnounce) or message.room == subject.room)


def decode_message(payload: bytes, source: str):
    """Any of the four messages, by its file identifier."""
    kind = identify(payload)
    if kind is None:
        raise WireError(source, "file_identifier", "not a known avateer message")
    try:
        return _DECODERS[kind](payload, source)
    except WireError:
        raise
    except (IndexError, struct.error, UnicodeDecodeError, TypeError, ValueError) as e:
        # python3-flatbuffers has no verifier: a damaged buffer shows as a read out of range.
        raise WireError(source, "", f"not a valid {kind} buffer ({e})") from None


# --- Assets: request and reply (wire.md, "Assets")

ASSET_REPLY_HEADER = 32
ASSET_STATUS = {0: "ok", 1: "unknown asset", 2: "bad request", 3: "no such chunk"}


@dataclasses.dataclass
class AssetReply:
    status: int
    total_bytes: int
    chunk: int
    chunk_count: int
    chunk_bytes: int
    payload: bytes


def parse_asset_request(payload: bytes, source: str) -> int:
    """The chunk index of an asset request."""
    if len(payload) != 8 or payload[:4] != b"AVQ1":
        raise WireError(source, "", "expected an asset request: exactly \"AVQ1\" and a u32 chunk")
    return struct.unpack_from("<I", payload, 4)[0]


def parse_asset_reply(payload: bytes, source: str) -> AssetReply:
    if len(payload) < ASSET_REPLY_HEADER or payload[:4] != b"AVR1":
        raise WireError(source, "magic", "expected an asset reply: \"AVR1\" and a 32-byte header")
    status, z0, z1, z2, total, chunk, count, chunk_bytes, n = struct.unpack_from("<4BQIIII", payload, 4)
    if status not in ASSET_STATUS:
        raise WireError(source, "status", f"unknown status {status}")
    if (z0, z1, z2) != (0, 0, 0):
        raise WireError(source, "reserved", "expected 3 zero bytes")
    if n != len(payload) - ASSET_REPLY_HEADER:
        raise WireError(source, "payload_bytes", f"the header says {n}, the message holds {len(payload) - 32}")
    body = bytes(payload[ASSET_REPLY_HEADER:])
    if status != 0:
        if (total, chunk, count, chunk_bytes) != (0, 0, 0, 0) or n > 256:
            raise WireError(source, "status", "a refusal has zero numbers and a reason of at most 256 bytes")
        return AssetReply(status, 0, 0, 0, 0, body)
    if total > 256 << 20:
        raise WireError(source, "total_bytes", f"{total} bytes, above 256 MiB")
    if not 1024 <= chunk_bytes <= 4 << 20:
        raise WireError(source, "chunk_bytes", f"expected 1 KiB..4 MiB, found {chunk_bytes}")
    want_count = max(1, -(-total // chunk_bytes))
    if count != want_count:
        raise WireError(source, "chunk_count", f"expected {want_count} for {total} bytes, found {count}")
    if chunk >= count:
        raise WireError(source, "chunk", f"{chunk} is not below chunk_count {count}")
    want = min(chunk_bytes, total - chunk * chunk_bytes)
    if n != want:
        raise WireError(source, "payload_bytes", f"chunk {chunk} should hold {want} bytes, found {n}")
    return AssetReply(status, total, chunk, count, chunk_bytes, body)


class AssetJoiner:
    """Joins the ok replies of one asset, chunk 0 first, as a fetcher does."""

    def __init__(self, source: str):
        self.source, self.first, self.parts = source, None, []

    @property
    def complete(self) -> bool:
        return self.first is not None and len(self.parts) == self.first.chunk_count

    def add(self, reply: AssetReply) -> None:
        if reply.status != 0:
            raise WireError(self.source, "status", f"the server answered \"{ASSET_STATUS[reply.status]}\"")
        if reply.chunk != len(self.parts):
            raise WireError(self.source, "chunk", f"expected chunk {len(self.parts)}, found {reply.chunk}")
        if self.first is None:
            self.first = reply
        elif (reply.total_bytes, reply.chunk_bytes) != (self.first.total_bytes, self.first.chunk_bytes):
            raise WireError(self.source, "total_bytes", f"chunk {reply.chunk} contradicts chunk 0")
        self.parts.append(reply.payload)

    def finish(self, expected: AssetInfo) -> bytes:
        if not self.complete:
            have = len(self.parts)
            raise WireError(self.source, "chunk", f"{have} of {self.first.chunk_count if self.first else '?'} chunks")
        data = b"".join(self.parts)
        if len(data) != expected.size:
            raise WireError(self.source, "size", f"the announce says {expected.size} bytes, the chunks hold {len(data)}")
        digest = hashlib.sha256(data).hexdigest()
        if digest != expected.sha256:
            raise WireError(self.source, "sha256", f"expected {expected.sha256}, computed {digest}")
        return data
