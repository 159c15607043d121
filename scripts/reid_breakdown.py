#!/usr/bin/env python3
"""Cross-view re-id of a network on a dataset's crops, broken down by what makes it hard.

Every crop of `csrd crops --dataset D --split test --min-height 0 --out C` is a query
against every crop of the other views of its frame (false detections are not in the
crops); rank-1 counts the queries whose most similar crop is the same identity, over the
queries that have one. The breakdown reads the annotations (visible fraction, truncation,
positions) and the detections' boxes, so it is an evaluation tool, never a method's input.

  python3 scripts/reid_breakdown.py --onnx assets/models/reid_csrd2.onnx --dataset D --crops C [--detections F] [--flip]

--flip also averages each embedding with that of the mirrored crop. Needs python3-numpy and
python3-opencv (scripts/setup_reid.sh).
"""
import argparse
import json
import math
import os
import sys

import cv2
import numpy as np

CROP_W, CROP_H = 64, 128


def embed(net, images):
    out = []
    for k in range(0, len(images), 256):
        net.setInput(cv2.dnn.blobFromImages(images[k:k + 256], 1.0, (CROP_W, CROP_H), (0, 0, 0),
                                            False, False))
        out.append(net.forward().copy())
    return np.concatenate(out)


def auc(pos, neg):
    scores = np.concatenate([pos, neg])
    ranks = scores.argsort(kind="stable").argsort() + 1
    return (ranks[:len(pos)].sum() - len(pos) * (len(pos) + 1) / 2) / (len(pos) * len(neg))


def angle_deg(a):
    return abs((math.degrees(a) + 180.0) % 360.0 - 180.0)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--onnx", required=True)
    p.add_argument("--dataset", required=True, help="the dataset the crops were cut from")
    p.add_argument("--crops", required=True, help="folder written by csrd crops")
    p.add_argument("--detections",
                   help="the detections the crops were cut from (default: the dataset's file "
                        "named in crops.json)")
    p.add_argument("--flip", action="store_true")
    a = p.parse_args()

    listing_path = os.path.join(a.crops, "crops.json")
    with open(listing_path) as f:
        listing = json.load(f)
    if listing.get("format") != "csrd-reid-crops 1":
        sys.exit(f"{listing_path}: format: expected \"csrd-reid-crops 1\"")
    crops = listing["crops"]
    det_path = a.detections or os.path.join(a.dataset, listing["detections"])
    heights = {}
    with open(det_path) as f:
        for line in f:
            frame = json.loads(line)
            for v in frame["views"]:
                for i, d in enumerate(v["detections"]):
                    heights[(frame["frame"], v["view"], i)] = d["bbox"][3] - d["bbox"][1]

    net = cv2.dnn.readNetFromONNX(a.onnx)
    images = [cv2.imread(os.path.join(a.crops, c["file"]), cv2.IMREAD_COLOR) for c in crops]
    emb = embed(net, images)
    if a.flip:
        emb = emb + embed(net, [cv2.flip(i, 1) for i in images])
    emb /= np.linalg.norm(emb, axis=1, keepdims=True)

    ids = np.array([c["identity"] for c in crops])
    frames = np.array([c["frame"] for c in crops])
    views = np.array([c["view"] for c in crops])
    meta = {}
    for f in np.unique(frames):
        with open(os.path.join(a.dataset, "frames", f"{f:06d}.json")) as fh:
            ann = json.load(fh)
        cams = {c["view"]: c["position"] for c in ann["cameras"]}
        subjects = {s["identity"]: s for s in ann["subjects"]}
        boxes = {(v["view"], b["id"]): b for v in ann["views"] for b in v["annotations"]}
        meta[int(f)] = (cams, subjects, boxes)

    rows, pos, neg = [], [], []
    for f in np.unique(frames):
        idx = np.where(frames == f)[0]
        cams, subjects, boxes = meta[int(f)]
        for q in idx:
            cand = idx[views[idx] != views[q]]
            if len(cand) == 0:
                continue
            s = emb[cand] @ emb[q]
            same = ids[cand] == ids[q]
            later = cand > q
            pos.extend(s[same & later])
            neg.extend(s[~same & later])
            if not same.any():
                continue
            m = cand[same][0]
            subj = subjects[int(ids[q])]
            bq = boxes.get((int(views[q]), subj["id"]))
            bm = boxes.get((int(views[m]), subj["id"]))
            px, py = subj["position"]
            az = {v: math.atan2(cams[v][1] - py, cams[v][0] - px) for v in (views[q], views[m])}
            rows.append({
                "hit": bool(same[np.argmax(s)]),
                "height_px": heights[(int(f), int(views[q]), crops[q]["detection"])],
                "visible": bq["visible_fraction"] if bq else 0.0,
                "match_visible": bm["visible_fraction"] if bm else 0.0,
                "truncated": bool(bq and bq["truncated"]),
                "view_angle_deg": angle_deg(az[views[q]] - az[views[m]]),
                "facing_deg": angle_deg(az[views[q]] - math.radians(subj["yaw_deg"])),
            })

    hits = np.array([r["hit"] for r in rows], float)
    print(f"{a.onnx} on {len(crops)} crops of {len(np.unique(ids))} identities"
          f"{' (flip averaged)' if a.flip else ''}: cross-view rank-1 {hits.mean():.3f} over "
          f"{len(rows)} queries, AUC {auc(np.array(pos), np.array(neg)):.3f}")

    def breakdown(title, key, edges):
        values = np.array([float(r[key]) for r in rows])
        print(f"  by {title}:")
        for lo, hi in zip(edges[:-1], edges[1:]):
            sel = (values >= lo) & (values < hi)
            if sel.any():
                print(f"    [{lo:g}, {hi:g}): rank-1 {hits[sel].mean():.3f} ({int(sel.sum())} queries)")

    breakdown("query box height (px)", "height_px", [0, 40, 80, 120, 200, 1e9])
    breakdown("query visible fraction", "visible", [0, 0.5, 0.75, 0.9, 1.01])
    breakdown("match visible fraction", "match_visible", [0, 0.5, 0.75, 0.9, 1.01])
    breakdown("angle between the two lines of sight (deg)", "view_angle_deg", [0, 45, 90, 135, 181])
    breakdown("query facing (0 = towards the camera, deg)", "facing_deg", [0, 45, 135, 181])
    clean = np.array([r["visible"] >= 0.9 and r["match_visible"] >= 0.9 and not r["truncated"]
                      for r in rows])
    if clean.any():
        print(f"  both >= 90 % visible, query not truncated: rank-1 {hits[clean].mean():.3f} "
              f"({int(clean.sum())} queries)")


if __name__ == "__main__":
    main()
