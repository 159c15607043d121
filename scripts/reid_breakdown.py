#!/usr/bin/env python3
"""Cross-view re-id of a network on a dataset's crops, broken down by what makes it hard.

Every crop of `csrd crops --dataset D --split test --min-height 0 --out C` is a query
against every crop of the other views of its frame (false detections are not in the
crops); rank-1 counts the queries whose most similar crop is the same identity, over the
queries that have one. The breakdown reads the annotations (visible fraction, truncation,
positions) and the detections' boxes, so it is an evaluation tool, never a method's input.

  python3 scripts/reid_breakdown.py --onnx assets/models/reid_csrd2.onnx --dataset D --crops C [--detections F] [--flip]
          [--keypoint-pooling [--pool-share S] [--pool-min-confidence C] [--pool-dilation N]]

--flip also averages each embedding with that of the mirrored crop. --keypoint-pooling also
scores embeddings whose pooling leans on the cells of the last feature map that the
detection's own skeleton covers (keypoints above C and the limbs between them, dilated by N
cells), mixed with the global mean by share S: an occluder's pixels then weigh less. It reads
the network's layers through OpenCV (the map before the global pooling, the embedding layer and
the neck), and stops if recomputing the global pooling does not give the network's output. Needs
python3-numpy and python3-opencv (scripts/setup_reid.sh).
"""
import argparse
import json
import math
import os
import sys

import cv2
import numpy as np

import crop_network


def embed(net, images, layers=None):
    """The network's output for every crop as csrd computes it; `net` is crop_network.load's
    (network, normalisation)."""
    return crop_network.forward(net[0], images, net[1], layers)


# COCO-17 limbs whose cells count as the person's own (arms, legs, shoulders, hips, torso sides).
LIMBS = [(5, 7), (7, 9), (6, 8), (8, 10), (5, 6), (11, 12), (5, 11), (6, 12), (11, 13), (13, 15),
         (12, 14), (14, 16), (0, 5), (0, 6)]


def crop_box(bbox):
    """The crop's source rectangle (x0, y0, w, h): the box widened or heightened about its
    centre to 1:2, as pipeline/reid_crops.cpp cuts it."""
    x0, y0, x1, y1 = bbox[:4]
    w, h = x1 - x0, y1 - y0
    if h > 2 * w:
        w = h / 2
    else:
        h = 2 * w
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    return math.floor(cx - w / 2), math.floor(cy - h / 2), w, h


def skeleton_cells(det, rows, cols, min_confidence, dilation):
    """Boolean rows x cols mask of the feature-map cells the detection's skeleton covers."""
    m = np.zeros((rows, cols), bool)
    ox, oy, w, h = crop_box(det["bbox"])
    if w <= 0 or h <= 0:
        return m
    kp = np.array(det["keypoints"], float)
    ok = kp[:, 2] > min_confidence
    pts = [kp[i, :2] for i in range(len(kp)) if ok[i]]
    for a, b in LIMBS:
        if ok[a] and ok[b]:
            pts += [(1 - t) * kp[a, :2] + t * kp[b, :2] for t in np.linspace(0, 1, 8)]
    for x, y in pts:
        r = int(np.clip((y - oy) / h * rows, 0, rows - 1))
        c = int(np.clip((x - ox) / w * cols, 0, cols - 1))
        m[r, c] = True
    for _ in range(dilation):
        d = m.copy()
        d[1:, :] |= m[:-1, :]
        d[:-1, :] |= m[1:, :]
        d[:, 1:] |= m[:, :-1]
        d[:, :-1] |= m[:, 1:]
        m = d
    return m


def keypoint_pooled(net, images, dets, share, min_confidence, dilation):
    """Embeddings pooled as share x (mean over the skeleton's cells) + (1 - share) x (global
    mean), then the network's own embedding layer and neck."""
    names = list(net[0].getLayerNames())
    gap = [n for n in names if n.endswith("GlobalAveragePool")]
    fc = [n for n in names if n.endswith("/fc/Gemm")]
    bn = [n for n in names if "neck" in n and n.endswith("BatchNormalization")]
    if len(gap) != 1 or len(fc) != 1 or len(bn) != 1:
        sys.exit("--keypoint-pooling: the network has not the layers of scripts/train_reid.py "
                 "(global average pooling, fc, neck)")
    feature_layer = names[names.index(gap[0]) - 1]
    maps, outs = embed(net, images, [feature_layer, "embedding"])
    weight, bias = net[0].getParam(fc[0], 0), net[0].getParam(fc[0], 1).reshape(1, -1)
    mean, var, gamma, beta = [net[0].getParam(bn[0], i).reshape(1, -1) for i in range(4)]

    def head(pooled):
        return (pooled @ weight.T + bias - mean) / np.sqrt(var + 1e-5) * gamma + beta

    pooled = maps.mean(axis=(2, 3))
    if np.abs(head(pooled) - outs).max() > 1e-3 * max(1.0, np.abs(outs).max()):
        sys.exit("--keypoint-pooling: recomputing the global pooling does not give the "
                 "network's embedding")
    rows, cols = maps.shape[2], maps.shape[3]
    for n, det in enumerate(dets):
        m = skeleton_cells(det, rows, cols, min_confidence, dilation)
        if m.sum() >= 4:  # too few cells: keep the global mean
            pooled[n] = share * maps[n][:, m].mean(axis=1) + (1 - share) * pooled[n]
    return head(pooled)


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
    p.add_argument("--keypoint-pooling", action="store_true")
    p.add_argument("--pool-share", type=float, default=0.5)
    p.add_argument("--pool-min-confidence", type=float, default=0.3)
    p.add_argument("--pool-dilation", type=int, default=1)
    a = p.parse_args()

    listing_path = os.path.join(a.crops, "crops.json")
    with open(listing_path) as f:
        listing = json.load(f)
    if listing.get("format") != "csrd-reid-crops 1":
        sys.exit(f"{listing_path}: format: expected \"csrd-reid-crops 1\"")
    crops = listing["crops"]
    det_path = a.detections or os.path.join(a.dataset, listing["detections"])
    detections = {}
    with open(det_path) as f:
        for line in f:
            frame = json.loads(line)
            for v in frame["views"]:
                for i, d in enumerate(v["detections"]):
                    detections[(frame["frame"], v["view"], i)] = d
    heights = {k: d["bbox"][3] - d["bbox"][1] for k, d in detections.items()}

    net = crop_network.load(a.onnx, "reid_breakdown")
    images = [cv2.imread(os.path.join(a.crops, c["file"]), cv2.IMREAD_COLOR) for c in crops]
    if a.keypoint_pooling and a.flip:
        sys.exit("--keypoint-pooling and --flip: choose one")
    if a.keypoint_pooling:
        emb = keypoint_pooled(net, images,
                              [detections[(c["frame"], c["view"], c["detection"])] for c in crops],
                              a.pool_share, a.pool_min_confidence, a.pool_dilation)
    else:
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
          f"{' (flip averaged)' if a.flip else ''}"
          f"{' (keypoint pooling)' if a.keypoint_pooling else ''}: cross-view rank-1 {hits.mean():.3f} over "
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
