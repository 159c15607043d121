# Seeds for the fuzz targets (OUT/<target>/): the valid base files of the bad-input
# corpus, its bad cases, the presets, and a small valid rigged human (.gltf and .glb).
# scripts/fuzz.sh runs it:  python3 fuzz/make_seeds.py OUT
import json, os, shutil, struct, base64, glob, sys
here = os.path.dirname(os.path.abspath(__file__))
bad = os.path.join(here, "..", "tests", "bad_inputs")
out = sys.argv[1]
shutil.rmtree(out, ignore_errors=True)
kinds = {"scene_config": ["scene_config/*.json"], "gltf_human": ["gltf/*"],
         "detections": ["detections/*.jsonl", "valid/detections.jsonl"],
         "detection_ids": ["detection_ids/*.jsonl", "ids_cover/*.jsonl"],
         "predictions": ["predictions/*.json"], "frame_annotation": ["frame_annotation/*.json", "valid/frame_annotation.json"],
         "dataset_manifest": ["manifest/*.json"], "leaderboard": ["leaderboard/*.json"],
         "detections_import": ["detections_import/*.json"],
         "registration_params": ["registration_params/*.json", "valid/registration_params.json"],
         "loconet": ["loconet/*.bin", "valid/loconet.bin"],
         "baseline": ["baseline/*.json", "valid/baseline.json"]}
for target, patterns in kinds.items():
    os.makedirs(os.path.join(out, target))
    for pat in patterns:
        for f in sorted(glob.glob(os.path.join(bad, pat))):
            if os.path.getsize(f) > 65536: continue
            shutil.copy(f, os.path.join(out, target, os.path.basename(os.path.dirname(f)) + "_" + os.path.basename(f)))
# Valid files of each kind (the bad cases are each one edit away from these).
scenes = os.path.join(here, "..", "scenes")
for f in glob.glob(os.path.join(scenes, "*.json")):
    shutil.copy(f, os.path.join(out, "scene_config", "preset_" + os.path.basename(f)))
for kind, src in [("leaderboard", "eval/leaderboards/csrd2.json")]:
    p = os.path.join(here, "..", src)
    if os.path.exists(p) and os.path.getsize(p) <= 65536: shutil.copy(p, os.path.join(out, kind, "valid.json"))
# The committed baselines, cut below the length limit: two methods, their first metrics.
for src in sorted(glob.glob(os.path.join(here, "..", "baselines", "*.json"))):
    b = json.load(open(src))
    methods = sorted(b["metrics"])[:2]
    b["metrics"] = {m: dict(list(b["metrics"][m].items())[:6]) for m in methods}
    b["tolerances"] = {m: dict(list(b["tolerances"].get(m, {}).items())[:6]) for m in methods}
    b["benchmark"]["methods"] = methods
    b["history"] = b.get("history", [])[-1:]
    open(os.path.join(out, "baseline", os.path.basename(src)), "w").write(json.dumps(b, indent=1))
# A valid skinned human: a two-triangle body on the 23 Mixamo joints.
names = ["Hips", "Spine", "Spine1", "Spine2", "Neck", "Head", "HeadTop_End", "LeftShoulder", "LeftArm",
         "LeftForeArm", "LeftHand", "RightShoulder", "RightArm", "RightForeArm", "RightHand", "LeftUpLeg",
         "LeftLeg", "LeftFoot", "LeftToeBase", "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"]
pos = struct.pack("<18f", -0.2, 0, 0, 0.2, 0, 0, 0, 1.7, 0, 0.2, 0, 0, 0.2, 1.7, 0, 0, 1.7, 0)
jts = struct.pack("<24H", *([0, 1, 0, 0] * 6))
wts = struct.pack("<24f", *([0.5, 0.5, 0, 0] * 6))
data = pos + jts + wts
nodes = [{"name": "Body", "mesh": 0, "skin": 0}]
for i, n in enumerate(names):
    x = 0.2 if n.startswith("Left") else -0.2 if n.startswith("Right") else 0.0
    nodes.append({"name": "mixamorig:" + n, "translation": [x, 1.0 - 0.02 * i, 0]})
doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": list(range(len(nodes)))}], "nodes": nodes,
       "meshes": [{"name": "Body", "primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2}, "material": 0}]}],
       "materials": [{"name": "Skin", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.6, 0.5, 1]}}],
       "skins": [{"joints": list(range(1, len(nodes)))}],
       "buffers": [{"byteLength": len(data), "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
       "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 72}, {"buffer": 0, "byteOffset": 72, "byteLength": 48},
                       {"buffer": 0, "byteOffset": 120, "byteLength": 96}],
       "accessors": [{"bufferView": 0, "componentType": 5126, "count": 6, "type": "VEC3", "min": [-0.2, 0, 0], "max": [0.2, 1.7, 0]},
                     {"bufferView": 1, "componentType": 5123, "count": 6, "type": "VEC4"},
                     {"bufferView": 2, "componentType": 5126, "count": 6, "type": "VEC4"}]}
open(os.path.join(out, "gltf_human", "valid_tiny_human.gltf"), "w").write(json.dumps(doc))
# The same as GLB: header, JSON chunk, BIN chunk.
doc_glb = json.loads(json.dumps(doc)); del doc_glb["buffers"][0]["uri"]
js = json.dumps(doc_glb).encode(); js += b" " * ((4 - len(js) % 4) % 4)
bn = data + b"\0" * ((4 - len(data) % 4) % 4)
glb = b"glTF" + struct.pack("<II", 2, 12 + 8 + len(js) + 8 + len(bn)) + struct.pack("<I", len(js)) + b"JSON" + js + struct.pack("<I", len(bn)) + b"BIN\0" + bn
open(os.path.join(out, "gltf_human", "valid_tiny_human.glb"), "wb").write(glb)
print({k: len(os.listdir(os.path.join(out, k))) for k in kinds})
