#!/usr/bin/env python3
"""Renders a 2 s video of a model standing still and checks it with ffprobe.

Usage: check_video.py RENDER_TOOL MODEL.xml WORKDIR    (exit 77 = skipped: no EGL/ffmpeg)
"""
import json
import os
import shutil
import subprocess
import sys

SKIPPED = 77
SECONDS, FPS, WIDTH, HEIGHT = 2.0, 25, 640, 480  # the tool's defaults (VideoOptions)


def main():
    tool, model, workdir = sys.argv[1:4]
    if shutil.which("ffmpeg") is None or shutil.which("ffprobe") is None:
        print("skipped: ffmpeg/ffprobe not installed (Debian package ffmpeg)")
        return SKIPPED
    os.makedirs(workdir, exist_ok=True)
    out = os.path.join(workdir, "standing.mp4")
    if os.path.exists(out):
        os.remove(out)
    run = subprocess.run([tool, "video", model, out, str(SECONDS)])
    if run.returncode == SKIPPED:
        return SKIPPED
    assert run.returncode == 0, f"render tool failed ({run.returncode})"
    probe = subprocess.run(
        ["ffprobe", "-v", "error", "-select_streams", "v:0", "-count_frames",
         "-show_entries", "stream=codec_name,width,height,nb_read_frames",
         "-show_entries", "format=duration", "-of", "json", out],
        check=True, capture_output=True, text=True)
    info = json.loads(probe.stdout)
    stream, duration = info["streams"][0], float(info["format"]["duration"])
    print(f"{out}: {stream}, duration {duration:.3f} s")
    assert stream["codec_name"] in ("h264", "mpeg4"), stream["codec_name"]
    assert (stream["width"], stream["height"]) == (WIDTH, HEIGHT), stream
    assert abs(duration - SECONDS) <= 1.5 / FPS, duration
    assert int(stream["nb_read_frames"]) == round(SECONDS * FPS), stream["nb_read_frames"]
    return 0


if __name__ == "__main__":
    sys.exit(main())
