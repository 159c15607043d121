"""A csrd crop network (re-id or facing) run by OpenCV DNN as csrd runs it
(pipeline/crop_network): uint8 BGR crops of 128x64, fed 0-255 or, when the network's card
gives an input mean and std, as x * (1 / std) + (-mean / std) per channel in float32.
What train_reid.py, train_facing.py, reid_breakdown.py and association_gates.py share."""

import json
import os
import sys

import cv2
import numpy as np

CROP_W, CROP_H = 64, 128


def input_normalisation(card_input):
    """The per-channel float32 (scale, offset) of a card's input mean and std, or None for a
    network fed 0-255 crops."""
    if "mean" not in card_input:
        return None
    mean, std = np.array(card_input["mean"]), np.array(card_input["std"])
    return (1.0 / std).astype(np.float32), (-mean / std).astype(np.float32)


def load(onnx_path, who):
    """The network and its card's input normalisation; exits naming the file when the card
    is missing."""
    card_path = os.path.splitext(onnx_path)[0] + ".json"
    if not os.path.exists(card_path):
        sys.exit(f"{who}: {onnx_path}: its card {card_path} is missing")
    with open(card_path) as f:
        card = json.load(f)
    return cv2.dnn.readNetFromONNX(onnx_path), input_normalisation(card["input"])


def forward(net, images, normalisation=None, layers=None, batch=256):
    """The network's output for every crop (uint8 HWC BGR), in batches; with `layers`, the
    outputs of those layers instead, one array each."""
    out = []
    for k in range(0, len(images), batch):
        chunk = [np.ascontiguousarray(im) for im in images[k:k + batch]]
        blob = cv2.dnn.blobFromImages(chunk, 1.0, (CROP_W, CROP_H), (0, 0, 0), False, False)
        if normalisation is not None:
            scale, offset = normalisation
            blob = blob * scale.reshape(1, 3, 1, 1) + offset.reshape(1, 3, 1, 1)
        net.setInput(blob)
        out.append([b.copy() for b in net.forward(layers)] if layers else net.forward().copy())
    if layers:
        return [np.concatenate([o[i] for o in out]) for i in range(len(layers))]
    return np.concatenate(out)
