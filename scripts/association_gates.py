#!/usr/bin/env python3
"""Which matching gate turns away the true cross-view pairs when the cameras are perfect.

Runs `csrd register --method oracle-cameras` (the annotated camera poses; --method
oracle-cameras-facing for the face yaws fused with the facing network's) with its similarity
gate closed, so that every detection comes back unmatched as its own point in the reference
view's ego frame. Then, for every pair of detections of the same person in two views (the id
sidecar) and for every other pair, it checks the three gates the paper's matching applies:
the LocoNet positions within --max-distance-m, the LocoNet face yaws within the facing gate,
and the re-id network's calibrated similarity at least the similarity gate (both gates from
the tuned parameters file, as bevsee-cnn uses them). The share of true pairs each gate
turns away says which stage bounds the association's recall with perfect cameras: LocoNet's
distance, LocoNet's yaw, or the re-id network; LocoNet's own position and yaw errors (against
the annotations) follow. An evaluation tool over the id sidecar and the annotations, never a
method's input.

  python3 scripts/association_gates.py --dataset D --detections D/detections.jsonl --crops C
      [--onnx assets/models/reid_csrd2.onnx] [--params assets/models/registration_csrd2.json]
      [--method oracle-cameras-facing] [--split train]

C is `csrd crops --dataset D --split test --min-height 0 --out C` (a crop per detection of a
person). Needs python3-numpy and python3-opencv (scripts/setup_reid.sh).
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

import cv2
import numpy as np

import crop_network  # noqa: E402
from reid_breakdown import embed  # the same ONNX batches as the breakdown

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dataset", required=True)
    p.add_argument("--detections", required=True)
    p.add_argument("--crops", required=True, help="folder written by csrd crops (crops.json)")
    p.add_argument("--onnx", default=os.path.join(ROOT, "assets/models/reid_csrd2.onnx"))
    p.add_argument("--params", default=os.path.join(ROOT, "assets/models/registration_csrd2.json"))
    p.add_argument("--method", default="oracle-cameras",
                   choices=["oracle-cameras", "oracle-cameras-facing"],
                   help="oracle-cameras-facing: the face yaws fused with the facing network's")
    p.add_argument("--split", default="test", help="the split csrd register runs on")
    p.add_argument("--max-distance-m", type=float, default=2.0,
                   help="the distance gate (bevsee's matching/max_distance_m)")
    p.add_argument("--csrd", default=os.path.join(
        os.environ.get("CSRD_BUILD_DIR", os.path.join(ROOT, "build")), "csrd"))
    return p.parse_args()


def fail(msg):
    sys.exit(f"association_gates: {msg}")


def unmatched_points(args, work):
    """Every detection's point in the reference frame, by (frame, view, detection)."""
    params = json.load(open(args.params))
    if "cnn" not in params:
        fail(f"{args.params}: field 'cnn' missing (the re-id network's gates)")
    gates = dict(params["cnn"])
    params["cnn"]["min_similarity"] = 1.0  # a calibrated probability never reaches 1
    params["cnn"]["network"] = os.path.basename(args.onnx)
    shutil.copy(args.onnx, work)
    shutil.copy(os.path.splitext(args.onnx)[0] + ".json", work)
    if "facing" in params:  # the facing network, named beside the parameters
        facing = os.path.join(os.path.dirname(os.path.abspath(args.params)),
                              params["facing"]["network"])
        shutil.copy(facing, work)
        shutil.copy(os.path.splitext(facing)[0] + ".json", work)
    with open(os.path.join(work, "params.json"), "w") as f:
        json.dump(params, f)
    pred_file = os.path.join(work, "predictions.json")
    run = subprocess.run([args.csrd, "register", "--dataset", args.dataset, "--detections",
                          args.detections, "--method", args.method, "--split", args.split,
                          "--params", os.path.join(work, "params.json"), "--out", pred_file],
                         capture_output=True, text=True)
    if run.returncode != 0:
        fail(f"csrd register failed:\n{run.stderr}")
    points = {}
    for fr in json.load(open(pred_file))["frames"]:
        for s in fr["subjects"]:
            if len(s["detections"]) != 1:
                fail(f"{pred_file}: frame {fr['frame']} has a matched subject with the gate closed")
            view, det = s["detections"][0]
            points[(fr["frame"], view, det)] = (s["x"], s["y"], s["yaw_deg"])
    return points, gates


def embeddings(args):
    card = json.load(open(os.path.splitext(args.onnx)[0] + ".json"))
    crops = json.load(open(os.path.join(args.crops, "crops.json")))["crops"]
    emb = embed(crop_network.load(args.onnx, "association_gates"),
                [cv2.imread(os.path.join(args.crops, c["file"])) for c in crops])
    emb = emb.reshape(len(crops), -1)
    emb /= np.linalg.norm(emb, axis=1, keepdims=True)
    index = {(c["frame"], c["view"], c["detection"]): i for i, c in enumerate(crops)}
    cal = card["calibration"]
    return emb, index, cal["bias"], cal["scale"]


def main():
    args = parse_args()
    with tempfile.TemporaryDirectory() as work:
        points, gates = unmatched_points(args, work)
    emb, index, bias, scale = embeddings(args)
    ids_file = os.path.splitext(args.detections)[0] + "_gt.jsonl"
    ids = {}
    for line in open(ids_file):
        r = json.loads(line)
        ids[r["frame"]] = {v["view"]: v["ids"] for v in r["views"]}
    min_sim, max_angle = gates["min_similarity"], gates["max_angle_deg"]
    names = ("distance", "facing", "similarity")
    true_fail = dict.fromkeys(names, 0)
    true_only = dict.fromkeys(names, 0)
    true_pairs = true_inside = other_pairs = other_inside = 0
    frames = sorted({f for f, _, _ in points})
    for frame in frames:
        views = sorted(ids.get(frame, {}))
        for a in range(len(views)):
            for b in range(a + 1, len(views)):
                va, vb = views[a], views[b]
                for i, ia in enumerate(ids[frame][va]):
                    for j, ib in enumerate(ids[frame][vb]):
                        ka, kb = index.get((frame, va, i)), index.get((frame, vb, j))
                        if ka is None or kb is None:
                            continue  # a false detection or a crop csrd crops left out
                        p, q = points[(frame, va, i)], points[(frame, vb, j)]
                        sim = 1 / (1 + math.exp(-(bias + scale * float(emb[ka] @ emb[kb]))))
                        out = (math.hypot(p[0] - q[0], p[1] - q[1]) > args.max_distance_m,
                               abs((p[2] - q[2] + 180) % 360 - 180) > max_angle,
                               sim < min_sim)
                        if ia is not None and ia == ib:
                            true_pairs += 1
                            true_inside += not any(out)
                            for name, o in zip(names, out):
                                true_fail[name] += o
                                true_only[name] += o and sum(out) == 1
                        else:
                            other_pairs += 1
                            other_inside += not any(out)
    # LocoNet's own errors behind the distance and facing gates: each detection of a person
    # against its subject in the annotations, in the reference view's ego frame.
    yaw_err, pos_err = [], []
    for frame in frames:
        ann = json.load(open(os.path.join(args.dataset, "frames", f"{frame:06d}.json")))
        ref_view = min(v for f, v, _ in points if f == frame)
        ref = next(c for c in ann["cameras"] if c["view"] == ref_view)
        c, s = math.cos(math.radians(ref["yaw_deg"])), math.sin(math.radians(ref["yaw_deg"]))
        subjects = {sub["id"]: sub for sub in ann["subjects"]}
        for view, view_ids in ids.get(frame, {}).items():
            for det, sid in enumerate(view_ids):
                if sid is None or (frame, view, det) not in points:
                    continue
                p, sub = points[(frame, view, det)], subjects[sid]
                dx, dy = sub["position"][0] - ref["position"][0], sub["position"][1] - ref["position"][1]
                pos_err.append(math.hypot(p[0] - (c * dx + s * dy), p[1] - (-s * dx + c * dy)))
                yaw_err.append(abs((p[2] - (sub["yaw_deg"] - ref["yaw_deg"]) + 180) % 360 - 180))
    if not true_pairs:
        fail("no detection of a person is in two views (is the id sidecar beside the detections?)")
    print(f"{len(frames)} frames, {true_pairs} true cross-view pairs, gates: distance "
          f"{args.max_distance_m} m, facing {max_angle} deg, similarity {min_sim}")
    print("| gate | true pairs it turns away | ... and no other gate does |")
    print("|---|---:|---:|")
    for name in names:
        print(f"| {name} | {true_fail[name] / true_pairs:.3f} | {true_only[name] / true_pairs:.3f} |")
    print(f"true pairs inside all three gates: {true_inside / true_pairs:.3f}; other pairs inside "
          f"them: {other_inside} ({other_inside / len(frames):.2f} per frame, of {other_pairs})")
    yaw, pos = np.array(yaw_err), np.array(pos_err)
    source = "LocoNet" if args.method == "oracle-cameras" else "LocoNet + crop facing"
    print(f"{source} per detection ({len(yaw)}): position error median {np.median(pos):.2f} m, mean "
          f"{pos.mean():.2f} m; face yaw error median {np.median(yaw):.1f} deg, mean {yaw.mean():.1f} "
          f"deg, beyond 90 deg {np.mean(yaw > 90):.3f}, beyond 150 deg {np.mean(yaw > 150):.3f}")


if __name__ == "__main__":
    main()
