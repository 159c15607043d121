#!/usr/bin/env python3
"""Trains csrd's facing network: which way a person faces, from the person's crop.

The label is each crop's facing_deg from `csrd crops` (the person's heading relative to the
ground direction from the person to the camera: 0 towards the camera, positive with the
right side towards it). The crop shows what 2D keypoints cannot: the face, the hair, the
front of the clothes. The network is the re-id network's backbone (scripts/train_reid.py)
with a two-unit head trained by squared error against (cos, sin) of the label, so its
output estimates the mean of that unit vector given the crop: its direction is the facing,
its length (0 to 1) how sure the crop is (short when front and back look alike). Flips
negate the label. Every tenth identity is held out of training; the card reports the
facing errors on those people. Seeded: the same crops and arguments give the same weights.

Writes the ONNX file csrd runs through OpenCV DNN (pipeline/facing_network.h), its JSON
card, and optionally a fixture (a few crops and torch's outputs for them) that the C++ tests
compare OpenCV against. Needs Debian's python3-torch, python3-numpy and python3-opencv
(scripts/setup_reid.sh).
"""
import argparse
import json
import math
import os
import sys
import time

import cv2
import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import train_reid  # noqa: E402  (the shared backbone and crop geometry)

CROP_H, CROP_W = train_reid.CROP_H, train_reid.CROP_W


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--crops", action="append", required=True,
                   help="folder written by csrd crops (repeatable)")
    p.add_argument("--out", required=True, help="ONNX file to write; the card goes beside as .json")
    p.add_argument("--fixture", help="folder to write the test fixture into")
    p.add_argument("--epochs", type=int, default=20)
    p.add_argument("--batch", type=int, default=64)
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--seed", type=int, default=2024)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--quick", action="store_true",
                   help="a few hundred crops and two epochs (tests)")
    train_reid.add_checkpoint_args(p)
    return p.parse_args()


def load_crops(folders, quick):
    images, facing, identities, sources = [], [], [], []
    for folder in folders:
        path = os.path.join(folder, "crops.json")
        with open(path) as f:
            listing = json.load(f)
        if listing.get("format") != "csrd-reid-crops 1":
            sys.exit(f"{path}: format: expected \"csrd-reid-crops 1\"")
        entries = listing["crops"][:400] if quick else listing["crops"]
        for n, e in enumerate(entries):
            if not isinstance(e.get("facing_deg"), (int, float)):
                sys.exit(f"{path}: /crops/{n}/facing_deg: missing (written by csrd crops since "
                         "csrd 0.5.0; make the crops again)")
            img = cv2.imread(os.path.join(folder, e["file"]), cv2.IMREAD_COLOR)
            if img is None or img.shape != (CROP_H, CROP_W, 3):
                sys.exit(f"{folder}/{e['file']}: expected a {CROP_W}x{CROP_H} colour image")
            images.append(img)
            facing.append(math.radians(e["facing_deg"]))
            identities.append((listing["dataset"], e["identity"]))
        sources.append({"dataset": listing["dataset"], "detections": listing["detections"],
                        "split": listing["split"], "crops": len(entries)})
    keys = sorted(set(identities))
    index = {k: i for i, k in enumerate(keys)}
    return (np.stack(images), np.array(facing, np.float64),
            np.array([index[k] for k in identities]), sources)


def augment(batch, facing, rng):
    """The re-id augmentation with lighter erasing; flips negate the facing."""
    x, flipped = train_reid.augment(batch, rng, erase_share=0.3, erase_max_area=0.15)
    label = np.where(flipped, -facing, facing)
    target = np.stack([np.cos(label), np.sin(label)], 1).astype(np.float32)
    return x, torch.from_numpy(target)


class FacingNet(nn.Module):
    """BGR 0-255 crops (N x 3 x 128 x 64) -> (N x 2): the expected (cos, sin) of the facing."""

    def __init__(self):
        super().__init__()
        backbone = train_reid.ReidNet(1)
        self.norm, self.stem, self.stages = backbone.norm, backbone.stem, backbone.stages
        self.head = nn.Linear(128, 2)

    def forward(self, x):
        x = self.stages(self.stem(self.norm(x)))
        return self.head(torch.flatten(F.adaptive_avg_pool2d(x, 1), 1))


def predict(model, images, batch=256):
    model.eval()
    out = []
    with torch.no_grad():
        for k in range(0, len(images), batch):
            out.append(model(train_reid.to_tensor(images[k:k + batch])).numpy())
    return np.concatenate(out).astype(np.float64)


def scores(pred, facing):
    err = np.degrees(np.abs((np.arctan2(pred[:, 1], pred[:, 0]) - facing + np.pi) %
                            (2 * np.pi) - np.pi))
    length = np.hypot(pred[:, 0], pred[:, 1])
    return {"crops": int(len(err)), "median_error_deg": float(np.median(err)),
            "mean_error_deg": float(err.mean()), "share_over_90_deg": float(np.mean(err > 90)),
            "share_over_150_deg": float(np.mean(err > 150)),
            "mean_length": float(length.mean())}


def main():
    args = parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    torch.use_deterministic_algorithms(True)
    rng = np.random.default_rng(args.seed)
    started = time.time()

    images, facing, ids, sources = load_crops(args.crops, args.quick)
    heldout = ids % 10 == 9
    train_idx = np.where(~heldout)[0]
    print(f"train_facing: {len(images)} crops, {len(train_idx)} of them for training "
          f"({len(np.unique(ids[heldout]))} identities held out)", flush=True)
    epochs = 2 if args.quick else args.epochs
    model = FacingNet()
    opt = torch.optim.AdamW([p for p in model.parameters() if p.requires_grad], lr=args.lr,
                            weight_decay=5e-4)
    steps_per_epoch = max(1, len(train_idx) // args.batch)
    total_steps = epochs * steps_per_epoch
    checkpoint = train_reid.Checkpoint(args, len(images), "train_facing")
    first_epoch, step, history, seconds_before = checkpoint.load(model, opt, rng)
    for epoch in range(first_epoch, epochs):
        model.train()
        order = rng.permutation(train_idx)
        total = 0.0
        for s in range(steps_per_epoch):
            idx = order[s * args.batch:(s + 1) * args.batch]
            x, y = augment(images[idx], facing[idx], rng)
            lr = args.lr * (min(1.0, (step + 1) / steps_per_epoch) *
                            0.5 * (1 + math.cos(math.pi * step / total_steps)))
            for g in opt.param_groups:
                g["lr"] = lr
            loss = ((model(x) - y) ** 2).sum(1).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
            step += 1
            total += loss.item()
        row = {"epoch": epoch + 1, "loss": round(total / steps_per_epoch, 5)}
        if heldout.any() and ((epoch + 1) % 5 == 0 or epoch + 1 == epochs):
            row["heldout_median_error_deg"] = round(
                scores(predict(model, images[heldout]), facing[heldout])["median_error_deg"], 2)
        history.append(row)
        print(f"  epoch {epoch + 1}/{epochs}: {row} ({time.time() - started:.0f} s)", flush=True)
        checkpoint.end_of_epoch(epoch + 1, epochs, step, history,
                                seconds_before + time.time() - started, model, opt, rng)

    model.eval()
    held = scores(predict(model, images[heldout]), facing[heldout]) if heldout.any() else {}
    print(f"train_facing: held out {held}", flush=True)

    onnx_sha, diff = train_reid.export_onnx(model, images, args.out, "facing", "train_facing")
    card = {
        "format": "csrd-facing-card 1",
        "onnx": os.path.basename(args.out),
        "onnx_sha256": onnx_sha,
        "input": {"width": CROP_W, "height": CROP_H, "channels": "BGR", "range": "0-255",
                  "crop": "csrd crops (pipeline/reid_crops.h)"},
        "output": "(cos, sin) of the facing relative to the person->camera direction, "
                  "expected value: its length is the confidence",
        "data": sources,
        "identities": {"held_out": int(len(np.unique(ids[heldout]))),
                       "held_out_rule": "identity index % 10 == 9 (of the sorted identities)"},
        "training": {"epochs": epochs, "batch": args.batch, "lr": args.lr,
                     "optimizer": "AdamW, weight decay 5e-4, cosine decay, one epoch of warm-up",
                     "loss": "squared error of the output against (cos, sin) of facing_deg",
                     "augmentation": "flip (negates the label), shift <= 8 px, brightness/"
                                     "contrast/colour jitter, random erasing",
                     "seed": args.seed, "threads": args.threads, "quick": args.quick,
                     "seconds": round(seconds_before + time.time() - started, 1),
                     "torch": torch.__version__,
                     "history": history},
        "held_out": {k: (round(v, 4) if isinstance(v, float) else v) for k, v in held.items()},
        "opencv_vs_torch_max_abs_diff": diff,
    }
    card_path = train_reid.write_card(args.out, card)
    if args.fixture:
        picks = np.where(heldout)[0][:4] if heldout.any() else np.arange(4)
        train_reid.write_fixture(args.fixture, model, images, picks, "torch_facing.json",
                                 "csrd-facing-fixture 1", "facing", onnx_sha)
    checkpoint.remove()
    print(f"train_facing: {args.out} and {card_path} in {time.time() - started:.0f} s", flush=True)


if __name__ == "__main__":
    main()
