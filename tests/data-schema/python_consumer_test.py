#!/usr/bin/env python3
"""The Python consumer written from the documents (data-schema/python/avateer_wire.py and
avateer_recording.py) decodes a recording as the C++ decoders do: every message, field by field, and every asset the
recording carries. Usage:

  python_consumer_test.py --generated DIR --consumer DIR --net BIN --work DIR
                          (--sample BIN | --track BIN --body BIN --data DIR)

--generated is the folder of the classes `flatc --python` made from the .fbs files (the build's
data-schema/python/), --consumer the folder of avateer_wire.py and avateer_recording.py. With --sample the recording is
write_wire_sample's (every landmark coding, visibility, joints without orientation, an empty
asset); with --data it is made from real data: avateer-track --record on the FGNet video (its
FaceFrames, TextureFrames, announce and template assets) and avateer-body --record on a CMU clip,
joined by avateer-net merge. Missing real data: exit 77 (CTest's skip), naming the path.

The C++ side is `avateer-net dump` (apps/net/recording_tools.h gives its JSON); this script builds
the same JSON from the Python consumer and compares them field by field, exactly: every number
(landmarks included: wire.md gives their arithmetic), string, and asset size and SHA-256. Any
difference fails.
"""
import argparse
import copy
import hashlib
import json
import math
import pathlib
import subprocess
import sys

SKIP = 77
# wire.md gives the decoding arithmetic exactly (double precision, origin + q * step), so the two
# decoders agree to the last bit; any tolerance would hide a decoder that rounds differently.
LANDMARK_TOLERANCE_PX = 0.0


def args():
    p = argparse.ArgumentParser()
    for name in ("--generated", "--consumer", "--net", "--work"):
        p.add_argument(name, required=True)
    p.add_argument("--sample")
    p.add_argument("--track")
    p.add_argument("--body")
    p.add_argument("--data")
    return p.parse_args()


def run(cmd):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"FAILED: {' '.join(map(str, cmd))} exited with {r.returncode}\n{r.stderr}")
    return r.stdout


def make_recording(a, work):
    out = work / "session.avrec"
    if a.sample:
        run([a.sample, out])
        return out, []
    data = pathlib.Path(a.data)
    video = data / "video/fgnet_talking_face/franck.mp4"
    clip = data / "body/bvh/cmu_131/131_01.bvh"
    for need in (video, clip):
        if not need.is_file():
            print(f"SKIP: the real data {need} is missing")
            sys.exit(SKIP)
    face, body = work / "face.avrec", work / "body.avrec"
    run([a.track, "--video", video, "--offline", "--max-frames", "12", "--texture-hz", "10", "--user", "alice", "--room",
         "lab", "--record", face, "--quiet"])
    run([a.body, "--bvh", clip, "--offline", "--max-frames", "12", "--user", "bob", "--room", "lab", "--record", body,
         "--quiet"])
    run([a.net, "merge", face, body, "--out", out])
    return out, [face, body]


# --- The C++ dump's JSON, built from the Python consumer


def python_dump(w, r, path):
    rec = r.read_recording(path)
    messages = []
    for m in rec.messages:
        out = {"subject": m.subject, "time_offset_ns": m.time_offset_ns, "payload_bytes": len(m.payload)}
        s = w.parse_subject(m.subject)
        try:
            if s.kind == "asset" and m.payload[:4] == b"AVR1":
                out["type"] = "asset_reply"
                reply = w.parse_asset_reply(m.payload, m.subject)
                out.update(status=w.ASSET_STATUS[reply.status], total_bytes=reply.total_bytes, chunk=reply.chunk,
                           chunk_count=reply.chunk_count, chunk_bytes=reply.chunk_bytes, payload_bytes=len(reply.payload))
            elif s.kind == "asset":
                out["type"] = "asset_request"
                out["chunk"] = w.parse_asset_request(m.payload, m.subject)
            elif s.kind == "who":
                out["type"] = "who"
            elif s.kind != "channel" or w.identify(m.payload) is None:
                out["type"] = "other"
            else:
                out["type"] = w.identify(m.payload)
                out.update(message_json(w.decode_message(m.payload, m.subject)))
        except w.WireError as e:
            out["error"] = str(e)
        messages.append(out)
    assets = []
    for (room, user, asset_id), a in r.recorded_assets(rec).items():
        assets.append({"room": room, "user": user, "id": asset_id, "kind": a.info.kind,
                       "size": len(a.data), "sha256": hashlib.sha256(a.data).hexdigest(), "chunks": a.chunks})
    return {"file": str(path), "start_wall_clock_ns": rec.start_wall_clock_ns, "patterns": rec.patterns,
            "messages": messages, "assets": assets}


def message_json(f):
    name = type(f).__name__
    if name == "SkeletonFrame":
        return {"user": f.user, "sequence": f.sequence, "capture_time_ns": f.capture_time_ns,
                "media_time_ns": f.media_time_ns,
                "joints": [{"position": list(j.position), "orientation": list(j.orientation) if j.orientation else None,
                            "confidence": j.confidence} for j in f.joints]}
    if name == "FaceFrame":
        hp = None if f.head_pose is None else {"rotation": list(f.head_pose.rotation),
                                               "translation": list(f.head_pose.translation)}
        return {"user": f.user, "sequence": f.sequence, "capture_time_ns": f.capture_time_ns,
                "media_time_ns": f.media_time_ns, "image_width": f.image_width,
                "image_height": f.image_height, "template_id": f.template_id,
                "landmarks": [list(p) for p in f.landmarks], "visible": f.visible, "head_pose": hp,
                "weights": [list(x) for x in f.weights], "fit_quality": f.fit_quality}
    if name == "TextureFrame":
        return {"user": f.user, "face_sequence": f.face_sequence, "jpeg_bytes": len(f.jpeg),
                "jpeg_sha256": hashlib.sha256(f.jpeg).hexdigest()}
    return {"user": f.user, "room": f.room, "streams": f.streams, "template_id": f.template_id, "avatar_id": f.avatar_id,
            "assets": [{"id": x.id, "kind": x.kind, "sha256": x.sha256, "size": x.size} for x in f.assets],
            "wall_clock_offset_ns": f.wall_clock_offset_ns, "announce_period_ms": f.announce_period_ms,
            "sequence": f.sequence}


# --- Comparison


def compare(cpp, py, path="", diffs=None):
    """Every difference between the two dumps, as 'path: C++ ... Python ...' lines."""
    diffs = [] if diffs is None else diffs
    if isinstance(cpp, dict) and isinstance(py, dict):
        if list(cpp) != list(py):
            diffs.append(f"{path}: keys C++ {list(cpp)} Python {list(py)}")
        for k in cpp:
            if k in py and k not in ("file", "error"):
                compare(cpp[k], py[k], f"{path}.{k}", diffs)
        if ("error" in cpp) != ("error" in py):
            diffs.append(f"{path}: C++ error {cpp.get('error')!r}, Python error {py.get('error')!r}")
    elif isinstance(cpp, list) and isinstance(py, list):
        if len(cpp) != len(py):
            diffs.append(f"{path}: {len(cpp)} items in C++, {len(py)} in Python")
        for i, (c, p) in enumerate(zip(cpp, py)):
            compare(c, p, f"{path}[{i}]", diffs)
    elif isinstance(cpp, float) or isinstance(py, float):
        tol = LANDMARK_TOLERANCE_PX if ".landmarks[" in path else 0.0
        numbers = isinstance(cpp, (int, float)) and isinstance(py, (int, float))
        if not numbers or not math.isclose(cpp, py, rel_tol=0, abs_tol=tol):
            diffs.append(f"{path}: C++ {cpp!r} Python {py!r}")
    elif type(cpp) is not type(py) or cpp != py:
        diffs.append(f"{path}: C++ {cpp!r} Python {py!r}")
    return diffs


def main():
    a = args()
    sys.dont_write_bytecode = True  # no __pycache__ in the source tree
    sys.path[:0] = [a.generated, a.consumer]
    import avateer_recording as r
    import avateer_wire as w

    work = pathlib.Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    rec_path, parts = make_recording(a, work)
    cpp = json.loads(run([a.net, "dump", rec_path]))
    py = python_dump(w, r, rec_path)
    failures = []

    # What the recording must hold for the comparison to mean something.
    types = {m["type"] for m in cpp["messages"]}
    for need in ("SkeletonFrame", "FaceFrame", "TextureFrame", "ChannelAnnounce", "asset_reply"):
        if need not in types:
            failures.append(f"the recording holds no {need}")
    errors = [f"{m['subject']}: {m['error']}" for m in cpp["messages"] if "error" in m]
    failures += [f"C++ refused {e}" for e in errors]
    if not cpp["assets"] or any("error" in x for x in cpp["assets"]):
        failures.append(f"C++ joined no asset cleanly: {cpp['assets']}")
    faces = [m for m in cpp["messages"] if m["type"] == "FaceFrame" and m.get("landmarks")]
    if not faces:
        failures.append("no FaceFrame with landmarks")

    # Python against C++.
    diffs = compare(cpp, py)
    failures += diffs[:40] + ([f"... and {len(diffs) - 40} more differences"] if len(diffs) > 40 else [])

    # What the documents promise beyond the decoders: landmark i is template vertex i, so a frame
    # has exactly the template manifest's vertex_count; the 68 are at its ibug68 indices.
    rec = r.read_recording(rec_path)
    if parts:  # avateer-net merge kept every message of both recordings, each at its wall-clock time
        inputs = [r.read_recording(p) for p in parts]
        if len(rec.messages) != sum(len(x.messages) for x in inputs):
            failures.append(f"the merged recording holds {len(rec.messages)} messages, its inputs {[len(x.messages) for x in inputs]}")
        arrivals = sorted(x.start_wall_clock_ns + m.time_offset_ns for x in inputs for m in x.messages)
        if arrivals != [rec.start_wall_clock_ns + m.time_offset_ns for m in rec.messages]:
            failures.append("the merged recording moved a message in wall-clock time")
    for m in rec.messages:  # what a typed subscriber checks: the message's user is the subject's
        s = w.parse_subject(m.subject)
        if s.kind == "channel" and w.identify(m.payload) and not w.matches_subject(w.decode_message(m.payload, m.subject), s):
            failures.append(f"{m.subject}: the message's user (or room) is not the subject's")
    for (room, user, asset_id), asset in r.recorded_assets(rec).items():
        manifest = json.loads(asset.data) if asset.info.kind == "template-manifest" else {}
        if "mesh" not in manifest:
            continue  # the sample's stand-in manifest
        n = manifest["mesh"]["vertex_count"]
        for m in faces:
            if len(m["landmarks"]) != n:
                failures.append(f"{m['subject']}: {len(m['landmarks'])} landmarks, the template has {n} vertices")
        if len(manifest.get("ibug68", [])) != 68 or max(manifest["ibug68"]) >= n:
            failures.append(f"{asset_id}: ibug68 is not 68 vertex indices")

    # The comparison itself must see a difference: a landmark moved by 1e-9 px, an asset's hash.
    if not diffs and faces:
        moved = copy.deepcopy(py)
        i = next(k for k, m in enumerate(moved["messages"]) if m["type"] == "FaceFrame" and m.get("landmarks"))
        moved["messages"][i]["landmarks"][0][0] += LANDMARK_TOLERANCE_PX + 1e-9
        moved["assets"][0]["sha256"] = "0" * 64
        if len(compare(cpp, moved)) != 2:
            failures.append("the comparison did not notice a moved landmark and a wrong asset hash")

    codings = sorted({f.coding for m in rec.messages if w.identify(m.payload) == "FaceFrame"
                      for f in [w.decode_face_frame(m.payload, m.subject)] if f.coding is not None})
    print(f"{rec_path}: {len(cpp['messages'])} messages ({', '.join(sorted(types))}); landmark codings {codings}; "
          f"assets " + ", ".join(f"{x['id']} ({x.get('size')} bytes, {x.get('chunks')} chunks)" for x in cpp["assets"]))
    if a.sample and codings != [0, 1, 2]:
        failures.append(f"the sample recording should use every landmark coding, found {codings}")
    for f in failures:
        print("FAIL:", f)
    if failures:
        return 1
    print(f"the Python consumer matches the C++ decoder on all {len(cpp['messages'])} messages and {len(cpp['assets'])} assets")
    return 0


if __name__ == "__main__":
    sys.exit(main())
