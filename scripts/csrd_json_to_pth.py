#!/usr/bin/env python3
"""Convert the JSON dicts of `csrd export --format csrd` into the .pth files the BEVSee
authors' loaders read with torch.load (docs/exports.md).

    python3 scripts/csrd_json_to_pth.py <export>/annotation

Writes fp.pth, fps.pth, fv.pth, fv_sk_box.pth, f_top_bbox_pid.pth beside the JSON files.
JSON keys are strings; the loaders index fps with ints (fps[int(frame)][int(pid)]), so
those keys are converted. fv_sk_box values become tuples (keypoints[n][3][17], boxes[n][5])
of nested lists, as the loaders call torch.tensor() on them.
"""
import json
import os
import sys


def convert(annotation_dir):
    import torch  # imported here so --help works without torch

    def load(name):
        with open(os.path.join(annotation_dir, name + ".json")) as f:
            return json.load(f)

    dicts = {
        "fp": load("fp"),  # fp["<frame>_<pid>"] = [x, y, r]
        "fps": {int(f): {int(p): v for p, v in pids.items()} for f, pids in load("fps").items()},
        "fv": load("fv"),  # fv["<frame>_<view>"] = [[pid, [x1, y1, x2, y2]], ...]
        "fv_sk_box": {k: (v[0], v[1]) for k, v in load("fv_sk_box").items()},
        "f_top_bbox_pid": load("f_top_bbox_pid"),  # [str(frame)] = [[[x1, y1, x2, y2], pid], ...]
    }
    for name, d in dicts.items():
        path = os.path.join(annotation_dir, name + ".pth")
        torch.save(d, path + ".tmp")
        os.replace(path + ".tmp", path)
        print(f"{path}: {len(d)} entries")


if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0 if len(sys.argv) == 2 else 2)
    convert(sys.argv[1])
