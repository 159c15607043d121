#!/usr/bin/env python3
"""Trains csrd's person re-id network on crops written by `csrd crops`.

A small residual CNN (input 128x64 BGR, 128-d embedding) with identity cross-entropy
(label smoothing) plus batch-hard triplet loss on the normalised embedding, flips, shifts, colour jitter and random
erasing; with --teacher, also distilled from a trained network (a narrower, faster one learns
a wider one's embeddings); seeded, so the same crops and arguments give the same weights. Every tenth
identity is held out of training: the card reports re-id scores on those people and the
logistic calibration of the cosine similarity fitted on them. Writes the ONNX file that
csrd runs through OpenCV DNN (pipeline/reid_network.h), its JSON card, and optionally a
fixture (a few crops and the torch embeddings of them) that the C++ tests compare OpenCV
against.

Needs Debian's python3-torch, python3-numpy and python3-opencv (scripts/setup_reid.sh).
"""
import argparse
import hashlib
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

import crop_network  # noqa: E402  (the crop geometry and how csrd feeds OpenCV DNN)

CROP_H, CROP_W = crop_network.CROP_H, crop_network.CROP_W
# Per-channel statistics of csrd crops (BGR, 0-255): a frozen first layer in training; the
# exported graph leaves it out and the card gives them to csrd, which applies them while it
# fills the input blob.
MEAN_BGR = (112.0, 116.0, 119.0)
STD_BGR = (55.0, 55.0, 57.0)


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--crops", action="append", required=True,
                   help="folder written by csrd crops (repeatable)")
    p.add_argument("--out", required=True, help="ONNX file to write; the card goes beside as .json")
    p.add_argument("--fixture", help="folder to write the test fixture into")
    p.add_argument("--epochs", type=int, default=60)
    p.add_argument("--identities-per-batch", type=int, default=16)
    p.add_argument("--crops-per-identity", type=int, default=4)
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--seed", type=int, default=2024)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--widths", default="24,32,64,128",
                   help="channels of the stem and the three strided stages (the last stage's "
                        "block keeps its width); fewer channels embed faster")
    p.add_argument("--quick", action="store_true",
                   help="a few hundred crops and two epochs (tests)")
    p.add_argument("--teacher",
                   help="a trained re-id network (ONNX) to distil: the network also learns the "
                        "teacher's embeddings of the crops and their similarities in each batch")
    p.add_argument("--distill-weight", type=float, default=5.0,
                   help="weight of the distillation loss (with --teacher)")
    add_checkpoint_args(p)
    return p.parse_args()


def add_checkpoint_args(p):
    p.add_argument("--checkpoint",
                   help="file holding the training state after every epoch; a run finding it "
                        "continues from it (the same crops and settings), with the same bytes "
                        "as an uninterrupted run; removed once the network is written")
    p.add_argument("--stop-after-epoch", type=int,
                   help="stop (exit status 3) once this many epochs are done, leaving the "
                        "checkpoint for a later run")


class Checkpoint:
    """The state an interrupted training needs to continue exactly: weights, optimiser, the
    augmentation and torch generators, the step and the history so far."""

    def __init__(self, args, crop_count, tag):
        self.path, self.tag, self.stop_after = args.checkpoint, tag, args.stop_after_epoch
        if args.stop_after_epoch is not None and not self.path:
            sys.exit(f"{tag}: --stop-after-epoch needs --checkpoint")
        skip = ("out", "fixture", "checkpoint", "stop_after_epoch", "crops")
        self.config = {k: v for k, v in sorted(vars(args).items()) if k not in skip}
        self.config["crops"] = [os.path.realpath(c) for c in args.crops]
        self.config["crop_count"] = int(crop_count)

    def load(self, model, opt, rng):
        """Restores a saved state; returns (epochs done, step, history, seconds so far)."""
        if not self.path or not os.path.exists(self.path):
            return 0, 0, [], 0.0
        state = torch.load(self.path)
        if state.get("config") != self.config:
            sys.exit(f"{self.tag}: {self.path} is the checkpoint of another training (other crops "
                     f"or settings); delete it to start over")
        model.load_state_dict(state["model"])
        opt.load_state_dict(state["opt"])
        rng.bit_generator.state = state["rng"]
        torch.set_rng_state(state["torch_rng"])
        print(f"{self.tag}: continuing from {self.path} after epoch {state['epoch']}", flush=True)
        return state["epoch"], state["step"], state["history"], state["seconds"]

    def save(self, epoch, step, history, seconds, model, opt, rng):
        if not self.path:
            return
        os.makedirs(os.path.dirname(os.path.abspath(self.path)), exist_ok=True)
        tmp = self.path + ".tmp"
        torch.save({"config": self.config, "epoch": epoch, "step": step, "history": history,
                    "seconds": seconds, "model": model.state_dict(), "opt": opt.state_dict(),
                    "rng": rng.bit_generator.state, "torch_rng": torch.get_rng_state()}, tmp)
        os.replace(tmp, self.path)

    def end_of_epoch(self, done, epochs, step, history, seconds, model, opt, rng):
        """Saves the state after epoch `done`; exits with status 3 at --stop-after-epoch."""
        self.save(done, step, history, seconds, model, opt, rng)
        if self.stop_after is not None and self.stop_after <= done < epochs:
            print(f"{self.tag}: stopped after epoch {done}; {self.path} continues it", flush=True)
            sys.exit(3)

    def remove(self):
        if self.path and os.path.exists(self.path):
            os.remove(self.path)


# ---- data ------------------------------------------------------------------------------

def load_crops(folders, quick):
    images, identities, frames, views, sources = [], [], [], [], []
    for folder in folders:
        with open(os.path.join(folder, "crops.json")) as f:
            listing = json.load(f)
        if listing.get("format") != "csrd-reid-crops 1":
            sys.exit(f"{folder}/crops.json: format: expected \"csrd-reid-crops 1\"")
        entries = listing["crops"]
        if quick:
            entries = entries[:400]
        for e in entries:
            path = os.path.join(folder, e["file"])
            img = cv2.imread(path, cv2.IMREAD_COLOR)
            if img is None or img.shape != (CROP_H, CROP_W, 3):
                sys.exit(f"{path}: expected a {CROP_W}x{CROP_H} colour image")
            images.append(img)
            # Identities of different datasets are different people.
            identities.append((listing["dataset"], e["identity"]))
            frames.append((listing["dataset"], e["frame"]))
            views.append(e["view"])
        sources.append({"dataset": listing["dataset"], "detections": listing["detections"],
                        "split": listing["split"], "crops": len(entries)})
    keys = sorted(set(identities))
    index = {k: i for i, k in enumerate(keys)}
    frame_keys = sorted(set(frames))
    frame_index = {k: i for i, k in enumerate(frame_keys)}
    return (np.stack(images), np.array([index[k] for k in identities]),
            np.array([frame_index[k] for k in frames]), np.array(views), sources)


def augment(batch, rng, erase_share=0.5, erase_max_area=0.25):
    """Flips, shifts up to 8 px, mild colour jitter, random erasing (uint8 NHWC -> float NCHW,
    and which crops were flipped)."""
    n = batch.shape[0]
    out = np.empty((n, 3, CROP_H, CROP_W), np.float32)
    flipped = np.zeros(n, bool)
    for k in range(n):
        img = batch[k].astype(np.float32)
        if rng.random() < 0.5:
            img = img[:, ::-1]
            flipped[k] = True
        padded = np.pad(img, ((8, 8), (4, 4), (0, 0)), constant_values=128.0)
        dy, dx = rng.integers(0, 17), rng.integers(0, 9)
        img = padded[dy:dy + CROP_H, dx:dx + CROP_W]
        # Light differs between views (sun, shadow): brightness and contrast, little hue.
        img = (img - 128.0) * rng.uniform(0.8, 1.2) + 128.0 + rng.uniform(-20, 20)
        img = img * rng.uniform(0.95, 1.05, size=3)
        img = np.clip(img, 0, 255)
        if rng.random() < erase_share:
            area = rng.uniform(0.02, erase_max_area) * CROP_H * CROP_W
            aspect = math.exp(rng.uniform(math.log(0.3), math.log(3.3)))
            h = int(round(math.sqrt(area * aspect)))
            w = int(round(math.sqrt(area / aspect)))
            if h < CROP_H and w < CROP_W:
                y, x = rng.integers(0, CROP_H - h), rng.integers(0, CROP_W - w)
                img = img.copy()
                img[y:y + h, x:x + w] = rng.uniform(0, 255, size=(h, w, 3))
        out[k] = img.transpose(2, 0, 1)
    return torch.from_numpy(out), flipped


def to_tensor(batch):
    return torch.from_numpy(batch.astype(np.float32).transpose(0, 3, 1, 2).copy())


def teacher_embeddings(path, images, dims):
    """The teacher's L2-normalised embeddings of every crop and of its mirror image (the
    student sees flipped crops), computed once: the targets of the distillation loss."""
    net, normalisation = crop_network.load(path, "train_reid --teacher")
    out = []
    for crops in (images, images[:, :, ::-1]):
        emb = crop_network.forward(net, crops, normalisation)
        out.append(F.normalize(torch.from_numpy(emb).float(), dim=1))
    if out[0].shape[1] != dims:
        sys.exit(f"--teacher {path}: embeddings of {out[0].shape[1]} dimensions, expected {dims}")
    return out


def distillation_loss(student, teacher):
    """Cosine distance to the teacher's embeddings plus the squared difference of the
    batch's similarity matrices (the ranking the association uses)."""
    s = F.normalize(student, dim=1)
    cosine = (1 - (s * teacher).sum(dim=1)).mean()
    relation = ((s @ s.t() - teacher @ teacher.t()) ** 2).mean()
    return cosine + relation


# ---- model -----------------------------------------------------------------------------

class Block(nn.Module):
    def __init__(self, cin, cout, stride):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(cout)
        self.conv2 = nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(cout)
        self.short = None
        if stride != 1 or cin != cout:
            self.short = nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False),
                                       nn.BatchNorm2d(cout))

    def forward(self, x):
        y = F.relu(self.bn1(self.conv1(x)))
        y = self.bn2(self.conv2(y))
        return F.relu(y + (x if self.short is None else self.short(x)))


class ReidNet(nn.Module):
    def __init__(self, num_ids, dims=128, widths=(24, 32, 64, 128)):
        super().__init__()
        w0, w1, w2, w3 = widths
        # Input normalisation as a frozen depthwise 1x1 convolution (OpenCV 4.6 cannot run a
        # Sub/Div by a per-channel constant).
        self.norm = nn.Conv2d(3, 3, 1, groups=3, bias=True)
        with torch.no_grad():
            self.norm.weight.copy_(torch.tensor([1.0 / s for s in STD_BGR]).view(3, 1, 1, 1))
            self.norm.bias.copy_(torch.tensor([-m / s for m, s in zip(MEAN_BGR, STD_BGR)]))
        for p in self.norm.parameters():
            p.requires_grad_(False)
        self.stem = nn.Sequential(nn.Conv2d(3, w0, 3, 2, 1, bias=False), nn.BatchNorm2d(w0),
                                  nn.ReLU(inplace=True))
        self.stages = nn.Sequential(Block(w0, w1, 2), Block(w1, w2, 2), Block(w2, w3, 2),
                                    Block(w3, w3, 1))
        self.fc = nn.Linear(w3, dims)
        self.neck = nn.BatchNorm1d(dims)
        self.classifier = nn.Linear(dims, num_ids, bias=False)

    def features(self, x):
        x = self.stages(self.stem(self.norm(x)))
        return self.fc(torch.flatten(F.adaptive_avg_pool2d(x, 1), 1))

    def forward(self, x):
        f = self.features(x)
        e = self.neck(f)
        return f, e, self.classifier(e)


class Exported(nn.Module):
    """What csrd computes: BGR 0-255 crops (N x 3 x 128 x 64) -> embeddings (N x dims)."""

    def __init__(self, net):
        super().__init__()
        self.net = net

    def forward(self, x):
        return self.net.neck(self.net.features(x))


class ExportedGraph(nn.Module):
    """The ONNX graph: Exported without the input normalisation, which csrd applies while it
    fills the input blob (the card's input mean and std), cheaper there than as a first layer
    in OpenCV DNN."""

    def __init__(self, net):
        super().__init__()
        self.net = net

    def forward(self, x):
        n = self.net
        x = n.stages(n.stem(x))
        return n.neck(n.fc(torch.flatten(F.adaptive_avg_pool2d(x, 1), 1)))


def batch_hard_triplet(features, labels, margin):
    f = F.normalize(features, dim=1)
    d = torch.cdist(f, f)
    same = labels[:, None] == labels[None, :]
    hardest_pos = (d * same.float()).max(dim=1).values
    hardest_neg = (d + 1e3 * same.float()).min(dim=1).values
    return F.relu(hardest_pos - hardest_neg + margin).mean(), \
        (hardest_neg > hardest_pos).float().mean().item()


# ---- files -----------------------------------------------------------------------------

def export_onnx(model, images, path, output_name, tag, graph=None, card_input=None):
    """Writes the ONNX file (batch size dynamic) of `graph` (default `model`), which takes the
    crops normalised as `card_input` says; fails unless OpenCV DNN, fed as csrd feeds it,
    gives what `model` gives on 0-255 crops. Returns the file's SHA-256 and the largest
    difference."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    normalisation = crop_network.input_normalisation(card_input or {})
    example = to_tensor(images[:2])
    if normalisation is not None:
        example = (example * torch.from_numpy(normalisation[0]).view(1, 3, 1, 1) +
                   torch.from_numpy(normalisation[1]).view(1, 3, 1, 1))
    torch.onnx.export(graph or model, example, path, opset_version=11, input_names=["x"],
                      output_names=[output_name],
                      dynamic_axes={"x": {0: "n"}, output_name: {0: "n"}})
    net = cv2.dnn.readNetFromONNX(path)
    probe = images[:16]
    with torch.no_grad():
        want = model(to_tensor(probe)).numpy()
    diff = float(np.abs(crop_network.forward(net, probe, normalisation) - want).max())
    print(f"{tag}: OpenCV DNN vs torch, largest difference {diff:.2e}", flush=True)
    if diff > 1e-3:
        sys.exit(f"{path}: OpenCV DNN output differs from torch by {diff}")
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest(), diff


def write_card(onnx_path, card):
    card_path = os.path.splitext(onnx_path)[0] + ".json"
    with open(card_path, "w") as f:
        json.dump(card, f, indent=1)
        f.write("\n")
    return card_path


def write_fixture(folder, model, images, picks, file_name, fixture_format, key, onnx_sha):
    """A few crops and torch's outputs for them, which the C++ tests compare OpenCV against."""
    os.makedirs(folder, exist_ok=True)
    rows = []
    for n, k in enumerate(picks):
        name = f"crop{n}.png"
        cv2.imwrite(os.path.join(folder, name), images[k])
        rows.append(name)
    with torch.no_grad():
        want = model(to_tensor(images[picks])).numpy()
    with open(os.path.join(folder, file_name), "w") as f:
        json.dump({"format": fixture_format, "onnx_sha256": onnx_sha, "crops": rows,
                   key: [[float(v) for v in r] for r in want]}, f)
        f.write("\n")


# ---- evaluation ------------------------------------------------------------------------

def embed(model, images, batch=256):
    model.eval()
    out = []
    with torch.no_grad():
        for k in range(0, len(images), batch):
            out.append(Exported(model)(to_tensor(images[k:k + batch])))
    return F.normalize(torch.cat(out), dim=1).numpy().astype(np.float64)


def auc(pos, neg):
    """Probability that a random same-person pair scores above a random different one."""
    scores = np.concatenate([pos, neg])
    order = np.argsort(scores, kind="stable")
    ranks = np.empty(len(scores))
    ranks[order] = np.arange(1, len(scores) + 1)
    # Ties get their mean rank.
    s_sorted = scores[order]
    k = 0
    while k < len(s_sorted):
        j = k
        while j + 1 < len(s_sorted) and s_sorted[j + 1] == s_sorted[k]:
            j += 1
        ranks[order[k:j + 1]] = 0.5 * (k + j) + 1
        k = j + 1
    return (ranks[:len(pos)].sum() - len(pos) * (len(pos) + 1) / 2) / (len(pos) * len(neg))


def heldout_scores(emb, ids, frames, views, heldout):
    """Re-id scores on held-out identities.

    cross_view_rank1: a held-out person's crop against every crop of another view of its
    frame (the association task); standard mAP / rank-1: against every other crop of the
    held-out people from other frames; AUC and the calibration pairs: the cross-view pairs.
    """
    pos, neg, hits, queries = [], [], 0, 0
    for f in np.unique(frames[heldout]):
        in_frame = np.where(frames == f)[0]
        for q in in_frame:
            if not heldout[q]:
                continue
            cands = in_frame[views[in_frame] != views[q]]
            if len(cands) == 0:
                continue
            s = emb[cands] @ emb[q]
            same = ids[cands] == ids[q]
            pos.extend(s[same])
            neg.extend(s[~same])
            if same.any():
                queries += 1
                hits += int(same[np.argmax(s)])
    h = np.where(heldout)[0]
    aps, r1 = [], 0
    for q in h:
        g = h[frames[h] != frames[q]]
        s = emb[g] @ emb[q]
        same = ids[g] == ids[q]
        if not same.any():
            continue
        order = np.argsort(-s, kind="stable")
        rel = same[order]
        r1 += int(rel[0])
        prec = np.cumsum(rel) / np.arange(1, len(rel) + 1)
        aps.append((prec * rel).sum() / rel.sum())
    pos, neg = np.array(pos), np.array(neg)
    return {"cross_view_rank1": hits / max(queries, 1), "cross_view_queries": queries,
            "cross_view_auc": auc(pos, neg) if len(pos) and len(neg) else 0.0,
            "gallery_rank1": r1 / max(len(aps), 1), "gallery_map": float(np.mean(aps)) if aps else 0.0,
            "gallery_queries": len(aps)}, pos, neg


def fit_calibration(pos, neg):
    """Logistic p(same | cosine) = sigmoid(bias + scale * cosine), equal class weights."""
    x = np.concatenate([pos, neg])
    y = np.concatenate([np.ones(len(pos)), np.zeros(len(neg))])
    w = np.concatenate([np.full(len(pos), 0.5 / len(pos)), np.full(len(neg), 0.5 / len(neg))])
    a, b = 0.0, 1.0
    for _ in range(100):  # Newton's method on the weighted log-loss
        p = 1 / (1 + np.exp(-(a + b * x)))
        g = np.array([np.sum(w * (p - y)), np.sum(w * (p - y) * x)])
        h = np.sum(w * p * (1 - p))
        hx, hxx = np.sum(w * p * (1 - p) * x), np.sum(w * p * (1 - p) * x * x)
        H = np.array([[h, hx], [hx, hxx]]) + 1e-9 * np.eye(2)
        step = np.linalg.solve(H, g)
        a, b = a - step[0], b - step[1]
        if np.abs(step).max() < 1e-10:
            break
    return {"bias": float(a), "scale": float(b)}


# ---- main ------------------------------------------------------------------------------

def main():
    args = parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    torch.use_deterministic_algorithms(True)
    rng = np.random.default_rng(args.seed)
    started = time.time()

    images, ids, frames, views, sources = load_crops(args.crops, args.quick)
    heldout = ids % 10 == 9
    train_ids = np.unique(ids[~heldout])
    remap = {int(i): k for k, i in enumerate(train_ids)}
    train_idx = np.where(~heldout)[0]
    by_id = {}
    for k in train_idx:
        by_id.setdefault(remap[int(ids[k])], []).append(k)
    id_list = sorted(i for i, v in by_id.items() if len(v) >= 2)
    print(f"train_reid: {len(images)} crops of {len(np.unique(ids))} identities "
          f"({len(train_ids)} train, {len(np.unique(ids[heldout]))} held out)", flush=True)

    epochs = 2 if args.quick else args.epochs
    widths = tuple(int(w) for w in args.widths.split(","))
    if len(widths) != 4 or min(widths) < 1:
        sys.exit(f"train_reid: --widths {args.widths}: expected four positive channel counts")
    model = ReidNet(len(train_ids), widths=widths)
    teacher = None
    if args.teacher:
        teacher = teacher_embeddings(args.teacher, images, model.fc.out_features)
        print(f"train_reid: distilling {args.teacher} (weight {args.distill_weight})", flush=True)
    params = [p for p in model.parameters() if p.requires_grad]
    opt = torch.optim.AdamW(params, lr=args.lr, weight_decay=5e-4)
    P, K = args.identities_per_batch, args.crops_per_identity
    steps_per_epoch = max(1, len(train_idx) // (P * K))
    total_steps = epochs * steps_per_epoch
    checkpoint = Checkpoint(args, len(images), "train_reid")
    first_epoch, step, history, seconds_before = checkpoint.load(model, opt, rng)
    for epoch in range(first_epoch, epochs):
        model.train()
        order = rng.permutation(id_list)
        sums = {"loss": 0.0, "id": 0.0, "triplet": 0.0, "triplet_acc": 0.0}
        if teacher is not None:
            sums["distill"] = 0.0
        for s in range(steps_per_epoch):
            chosen = [order[(s * P + k) % len(order)] for k in range(P)]
            batch_idx, labels = [], []
            for i in chosen:
                pool = by_id[i]
                pick = rng.choice(len(pool), size=K, replace=len(pool) < K)
                batch_idx.extend(pool[j] for j in pick)
                labels.extend([i] * K)
            x, flipped = augment(images[batch_idx], rng)
            y = torch.tensor(labels)
            lr = args.lr * (min(1.0, (step + 1) / steps_per_epoch) *
                            0.5 * (1 + math.cos(math.pi * step / total_steps)))
            for g in opt.param_groups:
                g["lr"] = lr
            f, e, logits = model(x)
            l_id = F.cross_entropy(logits, y, label_smoothing=0.1)
            # On the neck's output, whose cosine is what csrd compares (the features before
            # the neck carry a common offset that normalising would turn into a collapse).
            l_tri, tri_acc = batch_hard_triplet(e, y, 0.3)
            loss = l_id + l_tri
            if teacher is not None:
                idx = torch.tensor(batch_idx)
                flip = torch.from_numpy(flipped)[:, None]
                target = torch.where(flip, teacher[1][idx], teacher[0][idx])
                l_kd = distillation_loss(e, target)
                loss = loss + args.distill_weight * l_kd
                sums["distill"] += l_kd.item()
            opt.zero_grad()
            loss.backward()
            opt.step()
            step += 1
            sums["loss"] += loss.item()
            sums["id"] += l_id.item()
            sums["triplet"] += l_tri.item()
            sums["triplet_acc"] += tri_acc
        row = {k: round(v / steps_per_epoch, 5) for k, v in sums.items()}
        row["epoch"] = epoch + 1
        if (epoch + 1) % 10 == 0 or epoch + 1 == epochs:
            scores, _, _ = heldout_scores(embed(model, images), ids, frames, views, heldout)
            row["heldout_cross_view_rank1"] = round(scores["cross_view_rank1"], 4)
        history.append(row)
        print(f"  epoch {epoch + 1}/{epochs}: {row} ({time.time() - started:.0f} s)", flush=True)
        checkpoint.end_of_epoch(epoch + 1, epochs, step, history,
                                seconds_before + time.time() - started, model, opt, rng)

    model.eval()
    emb = embed(model, images)
    scores, pos, neg = heldout_scores(emb, ids, frames, views, heldout)
    calibration = fit_calibration(pos, neg)
    print(f"train_reid: held out {scores}", flush=True)

    exported = Exported(model).eval()
    card_input = {"width": CROP_W, "height": CROP_H, "channels": "BGR",
                  "range": "0-255, then (x - mean) / std per channel",
                  "mean": list(MEAN_BGR), "std": list(STD_BGR),
                  "crop": "csrd crops (pipeline/reid_crops.h)"}
    onnx_sha, diff = export_onnx(exported, images, args.out, "embedding", "train_reid",
                                 graph=ExportedGraph(model).eval(), card_input=card_input)
    card = {
        "format": "csrd-reid-card 1",
        "onnx": os.path.basename(args.out),
        "onnx_sha256": onnx_sha,
        "input": card_input,
        "embedding_dims": int(model.fc.out_features),
        "widths": list(widths),
        "similarity": "sigmoid(bias + scale * cosine) of the L2-normalised embeddings",
        "calibration": calibration,
        "data": sources,
        "identities": {"train": int(len(train_ids)), "held_out": int(len(np.unique(ids[heldout]))),
                       "held_out_rule": "identity index % 10 == 9 (of the sorted identities)"},
        "training": {"epochs": epochs, "identities_per_batch": P, "crops_per_identity": K,
                     "lr": args.lr, "optimizer": "AdamW, weight decay 5e-4, cosine decay, "
                                                 "one epoch of warm-up",
                     "losses": "identity cross-entropy (label smoothing 0.1) + batch-hard "
                               "triplet (margin 0.3, normalised neck output)",
                     "augmentation": "flip, shift <= 8 px, brightness/contrast/colour jitter, "
                                     "random erasing",
                     "seed": args.seed, "threads": args.threads, "quick": args.quick,
                     "seconds": round(seconds_before + time.time() - started, 1),
                     "torch": torch.__version__,
                     "history": history},
        "held_out": {k: (round(v, 4) if isinstance(v, float) else v) for k, v in scores.items()},
        "opencv_vs_torch_max_abs_diff": diff,
    }
    if args.teacher:
        with open(args.teacher, "rb") as f:
            teacher_sha = hashlib.sha256(f.read()).hexdigest()
        card["training"]["losses"] += (" + distillation (weight " + str(args.distill_weight) +
                                       "): cosine distance to the teacher's embeddings of the "
                                       "clean crops + squared difference of the batch's "
                                       "similarity matrices")
        card["teacher"] = {"onnx": os.path.basename(args.teacher), "onnx_sha256": teacher_sha}
    card_path = write_card(args.out, card)
    if args.fixture:
        picks = np.where(heldout)[0][:4] if heldout.any() else np.arange(4)
        write_fixture(args.fixture, exported, images, picks, "torch_embeddings.json",
                      "csrd-reid-fixture 1", "embeddings", onnx_sha)
    checkpoint.remove()
    print(f"train_reid: {args.out} and {card_path} in {time.time() - started:.0f} s", flush=True)


if __name__ == "__main__":
    main()
