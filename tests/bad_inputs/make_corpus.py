# Regenerates the bad-input corpus and expected.json (python3 tests/bad_inputs/make_corpus.py).
# Each case is a valid base file with one thing broken; expected.json maps the case to
# its parser, the file and JSON path the error must name, and fragments of the message.
import json, os, copy, struct, base64
root = os.path.dirname(os.path.abspath(__file__))
expected = {}
def w(rel, text, parser, expect, field=None, file=None, exit=None, cli=None, **extra):
    p = os.path.join(root, rel)
    os.makedirs(os.path.dirname(p), exist_ok=True)
    mode = "wb" if isinstance(text, bytes) else "w"
    with open(p, mode) as f: f.write(text)
    e = {"parser": parser, "expect": expect if isinstance(expect, list) else [expect]}
    if field is not None: e["field"] = field
    if file is not None: e["file"] = file
    if cli is not None: e["cli"] = cli; e["exit"] = exit if exit is not None else 2
    e.update(extra)
    expected[rel] = e
def j(o): return json.dumps(o, indent=1) + "\n"
def edited(base, fn):
    """A deep copy of `base` with `fn` applied: a valid file with one thing broken."""
    b = copy.deepcopy(base); fn(b); return b
def line(o): return json.dumps(o, separators=(",", ":"))

# ---- scene configs --------------------------------------------------------------
sc = "scene_config/"
w(sc+"unknown_key.json", j({"people": {"walker_max": 10}}), "scene_config", "unknown field", "/people/walker_max",
  cli=["generate", "--scene", "{case}", "--frames", "1", "--no-images", "--out", "{tmp}/out"])
w(sc+"unknown_group.json", j({"lighting": {"sun": 1}}), "scene_config", "unknown field", "/lighting")
w(sc+"wrong_type_string.json", j({"people": {"walkers_max": "twenty"}}), "scene_config", "expected an integer", "/people/walkers_max")
w(sc+"wrong_type_fraction.json", j({"views": 2.5}), "scene_config", "expected an integer", "/views")
w(sc+"wrong_type_bool.json", j({"image": {"focal_mm": True}}), "scene_config", "expected a number", "/image/focal_mm")
w(sc+"group_not_object.json", j({"image": 5}), "scene_config", "expected an object", "/image")
w(sc+"root_not_object.json", j([1, 2]), "scene_config", "expected a JSON object", "/")
w(sc+"out_of_range.json", j({"image": {"width": 8}}), "scene_config", ["out of range", "[16, 8192]"], "/image/width")
w(sc+"negative_share.json", j({"people": {"walking_share": -0.1}}), "scene_config", "out of range", "/people/walking_share")
w(sc+"bad_choice.json", j({"image": {"format": "bmp"}}), "scene_config", "not one of: jpg, png", "/image/format")
w(sc+"empty_humans.json", j({"appearance": {"humans": []}}), "scene_config", "at least one entry", "/appearance/humans")
w(sc+"humans_not_strings.json", j({"appearance": {"humans": [3]}}), "scene_config", "expected a string", "/appearance/humans/0")
w(sc+"walkers_min_gt_max.json", j({"people": {"walkers_min": 12, "walkers_max": 3}}), "scene_config", "larger than walkers_max", "/people/walkers_min")
w(sc+"views_gt_wearers.json", j({"views": 6, "people": {"camera_wearers": 3}}), "scene_config", "exceed camera_wearers", "/views")
w(sc+"too_dense.json", j({"area": {"size_x_m": 2, "size_y_m": 2}, "people": {"walkers_max": 400}}), "scene_config", "impossible request", "/people/walkers_max")
w(sc+"no_frames.json", j({"splits": {"train": 0, "test": 0}}), "scene_config", "at least one frame", "/splits/test")
w(sc+"pitch_range_inverted.json", j({"camera": {"pitch_deg_min": 5, "pitch_deg_max": 1}}), "scene_config", "pitch_deg_min > pitch_deg_max", "/camera/pitch_deg_min")
w(sc+"sun_inverted.json", j({"environment": {"sun_elevation_deg_min": 80, "sun_elevation_deg_max": 30}}), "scene_config", "sun_elevation_deg_min > sun_elevation_deg_max", "/environment/sun_elevation_deg_min")
w(sc+"preset_not_string.json", j({"preset": 2}), "scene_config", "expected a string", "/preset")
w(sc+"unknown_preset.json", j({"preset": "csrd9"}), "scene_config", "unknown preset 'csrd9'", file="--preset")
w(sc+"truncated.json", '{"people": {"walkers_max": 1', "scene_config", "invalid JSON")
w(sc+"trailing_garbage.json", '{"views": 2} x', "scene_config", "invalid JSON")
w(sc+"too_many_pixels.json", j({"views": 5, "people": {"camera_wearers": 5}, "image": {"width": 8192, "height": 8192}}), "scene_config", "pixels per frame; at most 134217728", "/image/width")
w(sc+"human_path_empty.json", j({"appearance": {"humans": [""]}}), "scene_config", "empty path", "/appearance/humans/0")
w(sc+"humans_too_many.json", j({"appearance": {"humans": ["assets/humans/human_slim_short.gltf"] * 20000}}), "scene_config", "20000 entries; at most 64", "/appearance/humans")
w(sc+"trailing_nul_bytes.json", b'{"views": 2}\n' + b'\0' * 64, "scene_config", "NUL byte at offset 13")
w(sc+"splits_negative_with_frames.json", j({"splits": {"test": -5}}), "scene_config_frames", "must not be negative", "/splits/test")
w(sc+"overflow_number.json", '{"image": {"focal_mm": 1e999}}', "scene_config", "invalid JSON")
w(sc+"huge_integer.json", j({"seed": 18446744073709551615}), "scene_config", "out of range", "/seed")
w(sc+"splits_wrong_type_with_frames.json", j({"splits": {"train": "many"}}), "scene_config_frames", "expected an integer", "/splits/train")
w(sc+"deep_nesting.json", '{"people": ' + '[' * 5000 + ']' * 5000 + '}', "scene_config", "nests deeper than 64")
# --set overrides: one assignment per line
w(sc+"set_unknown.txt", "people.walker_max=3\n", "scene_set", "unknown field", "/people/walker_max", file="--set",
  cli=["generate", "--preset", "csrd2", "--set", "people.walker_max=3", "--frames", "1", "--no-images", "--out", "{tmp}/out"])
w(sc+"set_no_equals.txt", "views\n", "scene_set", "expected key=value", "views", file="--set")
w(sc+"set_wrong_type.txt", "views=two\n", "scene_set", "expected an integer", "/views", file="--set")
w(sc+"set_overflow.txt", "image.focal_mm=1e999\n", "scene_set", "expected a number", "/image/focal_mm", file="--set")
w(sc+"set_out_of_range.txt", "views=40\n", "scene_set", "out of range", "/views", file="--set")

# ---- detections ----------------------------------------------------------------
kp = [[10.0, 20.0, 0.9]] * 17
det = {"bbox": [1, 2, 30, 80, 0.9], "keypoints": kp}
good_frame = {"frame": 0, "views": [{"view": 1, "detections": [det]}, {"view": 2, "detections": [det, det]}]}
good_frame1 = copy.deepcopy(good_frame); good_frame1["frame"] = 1
valid_dets = line(good_frame) + "\n" + line(good_frame1) + "\n"
os.makedirs(root + "/valid", exist_ok=True)
open(root + "/valid/detections.jsonl", "w").write(valid_dets)
def dets_case(name, frame_obj_or_text, expect, field=None, file_suffix=" line 1"):
    text = frame_obj_or_text if isinstance(frame_obj_or_text, str) else line(frame_obj_or_text) + "\n"
    w("detections/" + name + ".jsonl", text, "detections", expect, field, file="{case}" + file_suffix)
def mod(fn): return edited(good_frame, fn)
dets_case("truncated", line(good_frame)[:-20] + "\n", "invalid JSON")
dets_case("not_object", "[1, 2]\n", "expected an object", "/")
dets_case("missing_views", {"frame": 0}, "required field is missing", "/views")
dets_case("negative_frame", mod(lambda f: f.update(frame=-3)), "non-negative", "/frame")
dets_case("frame_fraction", mod(lambda f: f.update(frame=1.5)), "expected an integer", "/frame")
dets_case("view_zero", mod(lambda f: f["views"][0].update(view=0)), "numbered from 1", "/views/0/view")
dets_case("view_twice", mod(lambda f: f["views"][1].update(view=1)), "listed twice", "/views/1/view")
dets_case("bbox_short", mod(lambda f: f["views"][0]["detections"][0].update(bbox=[1, 2, 3, 4])), "array of 5 elements", "/views/0/detections/0/bbox")
dets_case("bbox_negative_size", mod(lambda f: f["views"][0]["detections"][0].update(bbox=[50, 2, 30, 80, 0.5])), "x1 <= x2", "/views/0/detections/0/bbox")
dets_case("score_above_one", mod(lambda f: f["views"][0]["detections"][0].update(bbox=[1, 2, 30, 80, 1.5])), "score must be in [0, 1]", "/views/0/detections/0/bbox/4")
dets_case("keypoints_16", mod(lambda f: f["views"][0]["detections"][0].update(keypoints=kp[:16])), "array of 17 elements", "/views/0/detections/0/keypoints")
dets_case("keypoint_pair", mod(lambda f: f["views"][0]["detections"][0].update(keypoints=[[1, 2]] + kp[1:])), "array of 3 elements", "/views/0/detections/0/keypoints/0")
dets_case("keypoint_conf", mod(lambda f: f["views"][0]["detections"][0].update(keypoints=[[1, 2, -0.5]] + kp[1:])), "confidence must be in [0, 1]", "/views/0/detections/0/keypoints/0/2")
dets_case("nan_literal", line(good_frame).replace("0.9]", "NaN]", 1) + "\n", "invalid JSON")
dets_case("overflow_number", line(good_frame).replace("[1,2,30", "[1e999,2,30", 1) + "\n", "invalid JSON")
dets_case("string_number", mod(lambda f: f["views"][0]["detections"][0].update(bbox=["1", 2, 30, 80, 0.5])), "expected a number", "/views/0/detections/0/bbox/0")
dets_case("too_many_in_a_view", mod(lambda f: f["views"][0].update(detections=[det] * 1001)), "1001 detections in one view; at most 1000", "/views/0/detections")
w("detections/frame_twice.jsonl", line(good_frame) + "\n" + line(good_frame) + "\n", "detections", "frame 0 listed twice", "/frame", file="{case} line 2")
w("detections/bad_second_line.jsonl", line(good_frame) + "\n\n" + '{"frame": 1, "views": [}' + "\n", "detections", "invalid JSON", file="{case} line 3")
w("detections/deep_nesting.jsonl", '{"frame": 0, "views": ' + '[' * 1000 + ']' * 1000 + '}\n', "detections", "nests deeper than 64", file="{case} line 1")
w("detections/binary_garbage.jsonl", bytes(range(256)) * 4, "detections", "invalid JSON", file="{case} line 1")

# ---- detection id sidecar ------------------------------------------------------
good_ids = {"frame": 0, "views": [{"view": 1, "ids": [5]}, {"view": 2, "ids": [3, None]}]}
def ids_case(name, obj, expect, field=None):
    text = obj if isinstance(obj, str) else line(obj) + "\n"
    w("detection_ids/" + name + ".jsonl", text, "detection_ids", expect, field, file="{case} line 1")
def imod(fn): return edited(good_ids, fn)
ids_case("truncated", line(good_ids)[:-5] + "\n", "invalid JSON")
ids_case("id_zero", imod(lambda f: f["views"][0].update(ids=[0])), "positive integers", "/views/0/ids/0")
ids_case("id_negative", imod(lambda f: f["views"][0].update(ids=[-4])), "positive integers", "/views/0/ids/0")
ids_case("id_string", imod(lambda f: f["views"][0].update(ids=["5"])), "expected an integer", "/views/0/ids/0")
ids_case("id_huge", imod(lambda f: f["views"][0].update(ids=[1 << 40])), "integer out of range", "/views/0/ids/0")
ids_case("ids_not_array", imod(lambda f: f["views"][0].update(ids=5)), "expected an array", "/views/0/ids")
ids_case("view_twice", imod(lambda f: f["views"][1].update(view=1)), "listed twice", "/views/1/view")
ids_case("negative_frame", imod(lambda f: f.update(frame=-1)), "non-negative", "/frame")
# sidecar vs detections (valid/detections.jsonl)
def cover(name, frames, expect, field):
    w("ids_cover/" + name + ".jsonl", "".join(line(f) + "\n" for f in frames), "ids_cover", expect, field)
g1 = copy.deepcopy(good_ids); g1["frame"] = 1
cover("missing_frame", [good_ids], "no entry for this frame", "frame 1")
short = copy.deepcopy(good_ids); short["views"][1]["ids"] = [3]
cover("too_few_ids", [short, g1], "lists 1 ids but the detections file 2", "frame 0 view 2")
extra_view = copy.deepcopy(good_ids); extra_view["views"].append({"view": 7, "ids": [2]})
cover("view_without_detections", [extra_view, g1], "view without detections", "frame 0 view 7")
g9 = copy.deepcopy(good_ids); g9["frame"] = 9
cover("extra_frame", [good_ids, g1, g9], "does not have", "frame 9")

# ---- predictions ---------------------------------------------------------------
good_pred = {"method": "m", "dataset": "tiny-000000000000", "frames": [
    {"frame": 0, "reference_view": 1, "cameras": [{"view": 2, "x": 1.0, "y": 2.0, "yaw_deg": 30.0}],
     "subjects": [{"x": 3.0, "y": 0.5, "yaw_deg": 10.0, "detections": [[1, 0], [2, 1]]}]}]}
def pmod(fn): return edited(good_pred, fn)
def pred(name, obj, expect, field=None, parser="predictions", **kw):
    text = obj if isinstance(obj, str) else j(obj)
    w("predictions/" + name + ".json", text, parser, expect, field, **kw)
pred("truncated", j(good_pred)[:-30], "invalid JSON")
pred("nul_padded", j(good_pred) + "\0" * 16, "NUL byte")
pred("nan_literal", j(good_pred).replace("30.0", "NaN"), ["'NaN' is not a number", "finite"], "frame 0, line 13")
pred("infinity_literal", j(good_pred).replace("2.0", "-Infinity", 1), "'-Infinity' is not a number")
pred("overflow", j(good_pred).replace("3.0", "1e999", 1), "'1e999' is not a number")
pred("missing_method", pmod(lambda p: p.pop("method")), "required field is missing", "/method")
pred("empty_method", pmod(lambda p: p.update(method="")), "must not be empty", "/method")
pred("frames_not_array", pmod(lambda p: p.update(frames={})), "expected an array", "/frames")
pred("yaw_out_of_range", pmod(lambda p: p["frames"][0]["cameras"][0].update(yaw_deg=720)), "outside [-360, 360]", "/frames/0/cameras/0/yaw_deg", file="{case} (frame 0)")
pred("camera_twice", pmod(lambda p: p["frames"][0]["cameras"].append(dict(p["frames"][0]["cameras"][0]))), "camera view listed twice", "/frames/0/cameras/1/view", file="{case} (frame 0)")
pred("frame_twice", pmod(lambda p: p["frames"].append(copy.deepcopy(p["frames"][0]))), "frame listed twice", "frame 0: /frames/1/frame")
pred("detection_ref_shape", pmod(lambda p: p["frames"][0]["subjects"][0].update(detections=[[1, 0, 2]])), "array of 2 elements", "/frames/0/subjects/0/detections/0", file="{case} (frame 0)")
pred("x_string", pmod(lambda p: p["frames"][0]["subjects"][0].update(x="3")), "expected a number", "/frames/0/subjects/0/x", file="{case} (frame 0)")
pred("deep_nesting", '{"method": "m", "frames": ' + '[' * 3000 + ']' * 3000 + '}', "nests deeper than 64")
# against the dataset (frames 0 and 1, views 1 and 2) and valid/detections.jsonl
pred("subject_far_away", pmod(lambda p: p["frames"][0]["subjects"][0].update(x=1e308)), "farther than 1e5 m", "frame 0: /frames/0/subjects/0/x", parser="predictions_validate")
pred("unknown_dataset", pmod(lambda p: p.update(dataset="other-123")), "but the dataset is 'tiny-000000000000'", "/dataset", parser="predictions_validate")
pred("unknown_frame", pmod(lambda p: p["frames"][0].update(frame=5)), "unknown frame", "frame 5: /frames/0/frame", parser="predictions_validate")
pred("unknown_view", pmod(lambda p: p["frames"][0]["cameras"][0].update(view=9)), "unknown view 9", "frame 0: /frames/0/cameras/0/view", parser="predictions_validate")
pred("reference_listed", pmod(lambda p: p["frames"][0]["cameras"][0].update(view=1)), "reference view is at the origin", "frame 0: /frames/0/cameras/0/view", parser="predictions_validate")
pred("detection_index_out_of_range", pmod(lambda p: p["frames"][0]["subjects"][0].update(detections=[[2, 7]])), "unknown detection index 7 in view 2", "frame 0: /frames/0/subjects/0/detections/0/1", parser="predictions_validate")
pred("detection_negative_index", pmod(lambda p: p["frames"][0]["subjects"][0].update(detections=[[1, -1]])), "unknown detection index -1", "frame 0: /frames/0/subjects/0/detections/0/1", parser="predictions_validate")
pred("detection_used_twice", pmod(lambda p: p["frames"][0]["subjects"].append(copy.deepcopy(p["frames"][0]["subjects"][0]))), "already used by", "frame 0: /frames/0/subjects/1/detections/0", parser="predictions_validate")

# ---- frame annotations ---------------------------------------------------------
K = [[100.0, 0.0, 32.0], [0.0, 100.0, 24.0], [0.0, 0.0, 1.0]]
I4 = [[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 1.5], [0, 0, 0, 1.0]]
cam = {"view": 1, "wearer_id": 1, "width": 64, "height": 48, "K": K, "cam_from_world": I4,
       "position": [0, -1.5, 0], "yaw_deg": 90.0, "pitch_deg": 0.0, "roll_deg": 0.0}
cam2 = dict(cam); cam2["view"] = 2
subj = lambda i: {"id": i, "identity": i, "position": [float(i), 5.0], "yaw_deg": 0.0, "height_m": 1.7,
        "is_camera_wearer": i == 1, "walking": False, "gait_phase": 0.0,
        "joints_world": [[float(i), 5.0, 1.0]] * 17}
ann = lambda i: {"id": i, "bbox_full": [1, 2, 30, 40], "bbox_visible": [1, 2, 30, 40], "visible_fraction": 1.0,
       "truncated": False, "keypoints": [[10, 20, 2]] * 17}
top = {"width": 64, "height": 64, "K": K, "cam_from_world": [[1.0, 0, 0, 0], [0, -1.0, 0, 0], [0, 0, -1.0, 30], [0, 0, 0, 1.0]],
       "annotations": [{"id": 3, "bbox": [1, 1, 5, 5]}]}
good_ann = {"frame": 0, "split": "test", "environment": {"sun_azimuth_deg": 0.0, "sun_elevation_deg": 45.0, "layout_seed": 7, "layout_index": 0},
            "cameras": [cam, cam2], "subjects": [subj(1), subj(2), subj(3)],
            "views": [{"view": 1, "annotations": [ann(3)]}, {"view": 2, "annotations": [ann(3), ann(2)]}], "top": top}
open(root + "/valid/frame_annotation.json", "w").write(j(good_ann))
def amod(fn): return edited(good_ann, fn)
def fa(name, obj, expect, field=None):
    text = obj if isinstance(obj, str) else j(obj)
    w("frame_annotation/" + name + ".json", text, "frame_annotation", expect, field)
fa("truncated", j(good_ann)[:300], "invalid JSON")
fa("bad_split", amod(lambda a: a.update(split="val")), "expected train or test", "/split")
fa("layout_seed_string", amod(lambda a: a["environment"].update(layout_seed="7")), "non-negative integer", "/environment/layout_seed")
fa("layout_seed_negative", amod(lambda a: a["environment"].update(layout_seed=-7)), "non-negative integer", "/environment/layout_seed")
fa("image_size_zero", amod(lambda a: a["cameras"][0].update(width=0)), "image size must be positive", "/cameras/0/width")
fa("K_shape", amod(lambda a: a["cameras"][0].update(K=K[:2])), "array of 3 elements", "/cameras/0/K")
fa("K_not_pinhole", amod(lambda a: a["cameras"][0].update(K=[[100.0, 0, 32], [0, -100.0, 24], [0, 0, 1]])), "pinhole matrix", "/cameras/0/K")
fa("rotation_not_orthonormal", amod(lambda a: a["cameras"][0].update(cam_from_world=[[2.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]])), "not orthonormal", "/cameras/0/cam_from_world")
fa("transform_last_row", amod(lambda a: a["cameras"][0].update(cam_from_world=I4[:3] + [[0, 0, 1.0, 1.0]])), "[0, 0, 0, 1]", "/cameras/0/cam_from_world")
fa("camera_view_twice", amod(lambda a: a["cameras"][1].update(view=1)), "listed twice", "/cameras/1/view")
fa("view_without_camera", amod(lambda a: a["views"][1].update(view=5)), "no camera with view 5", "/views/1/view")
fa("unknown_subject", amod(lambda a: a["views"][0]["annotations"][0].update(id=42)), "no subject with this id", "/views/0/annotations/0/id")
fa("duplicate_subject", amod(lambda a: a["subjects"][1].update(id=1)), "duplicate subject id 1", "/subjects/1/id")
fa("joints_16", amod(lambda a: a["subjects"][0].update(joints_world=[[0, 0, 0]] * 16)), "array of 17 elements", "/subjects/0/joints_world")
fa("visibility_3", amod(lambda a: a["views"][0]["annotations"][0].update(keypoints=[[1, 2, 3]] * 17)), "visibility must be 0, 1 or 2", "/views/0/annotations/0/keypoints/0/2")
fa("box_inverted", amod(lambda a: a["views"][0]["annotations"][0].update(bbox_full=[30, 2, 1, 40])), "x1 <= x2", "/views/0/annotations/0/bbox_full")
fa("top_unknown_subject", amod(lambda a: a["top"]["annotations"][0].update(id=99)), "no subject with this id", "/top/annotations/0/id")
fa("missing_top", amod(lambda a: a.pop("top")), "required field is missing", "/top")

# ---- dataset manifest ----------------------------------------------------------
good_man = {"format_version": 1, "dataset_id": "tiny-000000000000", "generator": "csrd", "generator_version": "0.1.0",
            "preset": "csrd2", "seed": 1, "num_views": 2, "has_images": False, "config": {},
            "total_frames": 4, "complete": False,
            "frames": [{"frame": 0, "split": "test", "files": {"frames/000000.json": "00"}}]}
def mmod(fn): return edited(good_man, fn)
def man(name, obj, expect, field=None):
    text = obj if isinstance(obj, str) else j(obj)
    w("manifest/" + name + ".json", text, "manifest", expect, field)
man("truncated", j(good_man)[:100], "invalid JSON")
man("format_version_2", mmod(lambda m: m.update(format_version=2)), "unsupported dataset format version 2", "/format_version")
man("negative_seed", mmod(lambda m: m.update(seed=-1)), "non-negative integer", "/seed")
man("frames_unordered", mmod(lambda m: m["frames"].insert(0, {"frame": 3, "split": "test", "files": {}})), "increasing order", "/frames/1/frame")
man("files_not_object", mmod(lambda m: m["frames"][0].update(files=["a"])), "expected an object", "/frames/0/files")
man("sha_not_string", mmod(lambda m: m["frames"][0]["files"].update({"x": 5})), "expected a string", "/frames/0/files/x")
man("deep_config", '{"format_version": 1, "config": ' + '{"a":' * 2000 + '0' + '}' * 2000 + '}', "nests deeper than 64")

# ---- leaderboards --------------------------------------------------------------
good_lb = {"format": "csrd-leaderboard", "format_version": 1, "board": "csrd2", "title": "t", "note": "",
           "columns": ["Cam.Pos.Avg"], "rows": [{"kind": "measured", "method": "m", "source": "s", "dataset": "d",
           "metrics": {"Cam.Pos.Avg": 1.0}}]}
def lmod(fn): return edited(good_lb, fn)
def lb(name, obj, expect, field=None, **kw):
    text = obj if isinstance(obj, str) else j(obj)
    w("leaderboard/" + name + ".json", text, "leaderboard", expect, field, **kw)
lb("truncated", j(good_lb)[:50], "invalid JSON",
   cli=["leaderboard", "--board", "{case}"])
lb("wrong_format", lmod(lambda b: b.update(format="something")), "not a csrd leaderboard file", "/format")
lb("bad_kind", lmod(lambda b: b["rows"][0].update(kind="guess")), "expected paper or measured", "/rows/0/kind")
lb("metric_string", lmod(lambda b: b["rows"][0]["metrics"].update({"Cam.Pos.Avg": "1.0"})), "expected a number", "/rows/0/metrics/Cam.Pos.Avg")
lb("unknown_column", lmod(lambda b: b.update(columns=["cam_pos_err_m"])), ["unknown metric", "csrd metrics"], "/columns/0")
lb("unknown_metric", lmod(lambda b: b["rows"][0]["metrics"].update(CamPosAvg=2.0)), ["unknown metric", "csrd metrics"], "/rows/0/metrics/CamPosAvg")
lb("columns_not_strings", lmod(lambda b: b.update(columns=[1])), "expected a string", "/columns/0")

# ---- detections import (csrd detect --from), against valid/frame_annotation.json --
pp = {"keypoints": [10.0, 20.0, 0.8] * 17, "bbox": [1, 2, 29, 38], "score": 0.8}
good_imp = {"images": [{"frame": 0, "view": 1, "predictions": [pp]}]}
def dmod(fn): return edited(good_imp, fn)
def imp(name, obj, expect, field=None, **kw):
    text = obj if isinstance(obj, str) else j(obj)
    w("detections_import/" + name + ".json", text, "detections_import", expect, field, **kw)
imp("truncated", j(good_imp)[:40], "invalid JSON")
imp("unknown_frame", dmod(lambda d: d["images"][0].update(frame=4)), "frame 4 is not in the dataset", "/images/0/frame")
imp("unknown_view", dmod(lambda d: d["images"][0].update(view=3)), "view 3 is not in the dataset", "/images/0/view")
imp("listed_twice", dmod(lambda d: d["images"].append(copy.deepcopy(d["images"][0]))), "listed twice", "/images/1")
imp("both_sources", dmod(lambda d: d["images"][0].update(file="x.json")), "exactly one of", "/images/0")
imp("missing_file", dmod(lambda d: (d["images"][0].pop("predictions"), d["images"][0].update(file="no_such.json"))), "cannot open file", file="{dir}/no_such.json")
imp("keypoints_50", dmod(lambda d: d["images"][0]["predictions"][0].update(keypoints=[1.0] * 50)), "array of 51 elements", "/images/0/predictions/0/keypoints")
imp("negative_size", dmod(lambda d: d["images"][0]["predictions"][0].update(bbox=[1, 2, -5, 30])), "w, h >= 0", "/images/0/predictions/0/bbox")
imp("overflow_box", dmod(lambda d: d["images"][0]["predictions"][0].update(bbox=[1e308, 2, 1e308, 30])), "overflow", "/images/0/predictions/0/bbox")
imp("score_2", dmod(lambda d: d["images"][0]["predictions"][0].update(score=2)), "score must be in [0, 1]", "/images/0/predictions/0/score")
imp("no_keypoint_no_box", dmod(lambda d: d["images"][0]["predictions"][0].update(keypoints=[0.0] * 51) or d["images"][0]["predictions"][0].pop("bbox")), "at least one keypoint", "/images/0/predictions/0")

# ---- glTF humans ---------------------------------------------------------------
def gltf(doc):
    return j(doc)
def buf_uri(data): return "data:application/octet-stream;base64," + base64.b64encode(data).decode()
# one triangle, skinned to a skin of named joints
tri = struct.pack("<9f", 0, 0, 0, 0.3, 0, 0, 0, 1.7, 0)
joints_u16 = struct.pack("<12H", *([0, 0, 0, 0] * 3))
weights = struct.pack("<12f", *([1, 0, 0, 0] * 3))
data = tri + joints_u16 + weights
def model(names, with_skin=True, uri=None, buffer_len=None):
    nodes = [{"name": "Body", "mesh": 0}]
    if with_skin: nodes[0]["skin"] = 0
    for i, n in enumerate(names): nodes.append({"name": n, "translation": [0.1 * i, 0.1 * i, 0]})
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": list(range(len(nodes)))}],
           "nodes": nodes,
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2}}]}],
           "buffers": [{"byteLength": buffer_len or len(data), "uri": uri or buf_uri(data)}],
           "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                           {"buffer": 0, "byteOffset": 36, "byteLength": 24},
                           {"buffer": 0, "byteOffset": 60, "byteLength": 48}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [0.3, 1.7, 0]},
                         {"bufferView": 1, "componentType": 5123, "count": 3, "type": "VEC4"},
                         {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4"}]}
    if with_skin: doc["skins"] = [{"joints": list(range(1, len(names) + 1))}]
    else: del doc["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"]
    return doc
g = "gltf/"
w(g+"missing_buffer.gltf", gltf(model(["Hips"], uri="missing.bin")), "gltf", "missing or unreadable buffer", "buffers")
w(g+"buffer_is_a_device.gltf", gltf(model(["Hips"], uri="../" * 40 + "dev/zero")), "gltf", ["missing or unreadable buffer", "is a character device"], "buffers")
w(g+"no_skin.gltf", gltf(model(["Hips"], with_skin=False)), "gltf", "no skin", "skins")
w(g+"wrong_joint_names.gltf", gltf(model(["Root", "Spine_1", "Head_1"])), "gltf", ["missing required joints", "Hips", "Mixamo names"], "skins/0/joints")
w(g+"truncated.gltf", gltf(model(["Hips"]))[:500], "gltf", "invalid glTF")
w(g+"empty.gltf", "", "gltf", "empty file")
w(g+"not_json.gltf", "solid cube\nfacet normal 0 0 1\n", "gltf", "invalid glTF")
w(g+"short_buffer.gltf", gltf(model(["Hips"], buffer_len=20)), "gltf", "invalid glTF")
mixamo = ["Hips", "Spine", "Spine1", "Spine2", "Neck", "Head", "HeadTop_End", "LeftShoulder", "LeftArm",
          "LeftForeArm", "LeftHand", "RightShoulder", "RightArm", "RightForeArm", "RightHand", "LeftUpLeg",
          "LeftLeg", "LeftFoot", "LeftToeBase", "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"]
acc_big = model(mixamo); acc_big["accessors"][0]["count"] = 4000000000
w(g+"huge_accessor_count.gltf", gltf(acc_big), "gltf", "accessor count 4000000000 is implausibly large", "meshes/0/primitives/0/attributes/POSITION")
w(g+"deep_extras.gltf", '{"asset": {"version": "2.0", "extras": ' + '[' * 20000 + ']' * 20000 + '}}', "gltf", "nests deeper than 64")
ubyte = model(mixamo); ubyte["accessors"][0]["componentType"] = 5121; ubyte["accessors"][0]["normalized"] = True
w(g+"ubyte_positions.gltf", gltf(ubyte), "gltf", "positions must be FLOAT", "meshes/0/primitives/0/attributes/POSITION")
cyc = model(["Hips"]); cyc["nodes"][1]["children"] = [1]
w(g+"node_cycle.gltf", gltf(cyc), "gltf", "node hierarchy has a cycle", "nodes")
w(g+"truncated.glb", b"glTF\x02\x00\x00\x00\x40\x00\x00\x00\x20\x00\x00\x00JSON{\"asset\":", "gltf", "invalid glTF")

# ---- images (register: the pipeline reads the views' images) --------------------
import zlib
def png(wd, ht):
    raw = b"".join(b"\x00" + bytes([v for x in range(wd) for v in ((x * 4) % 256, (y * 5) % 256, 128)]) for y in range(ht))
    def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", wd, ht, 8, 2, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
open(root + "/valid/image_64x48.png", "wb").write(png(64, 48))
w("image/wrong_size_32x32.png", png(32, 32), "image", ["image is 32x32 px", "views are 64x48 px"], "")
w("image/transposed_48x64.png", png(48, 64), "image", "image is 48x64 px", "")
w("image/truncated.png", png(64, 48)[:60], "image", "cannot read image", "")
w("image/not_an_image.png", "hello\n", "image", "cannot read image", "")

# ---- registration parameters (csrd register --params, written by csrd tune) -------
D = 4 * (12 * 3 + 6)  # kAppearanceDims
good_rp = {"format": "csrd-registration-params 1", "min_similarity": 0.6, "max_angle_deg": 60.0,
           "selfsup_min_similarity": 0.05, "selfsup_max_angle_deg": 60.0, "consensus_min_similarity": 0.0,
           "selfsup_weights": [1.0] * D,
           "reid": {"min_similarity": 0.3, "max_angle_deg": 60.0, "rigid_min_similarity": 0.05,
                    "rigid_consensus_min_similarity": 0.1, "rigid_match_similarity_weight_m": 8.0,
                    "metric": {"method": "xqda", "feature_dims": D, "subspace_dims": 2, "bias": 2.0, "scale": 0.1,
                               "part_mean": [0.1] * D, "weights": [1.0, 0.5],
                               "projection": [[0.01, -0.02]] * D}}}
open(root + "/valid/registration_params.json", "w").write(j(good_rp))
def rmod(fn): return edited(good_rp, fn)
def rp(name, obj, expect, field=None, **kw):
    text = obj if isinstance(obj, str) else j(obj)
    w("registration_params/" + name + ".json", text, "registration_params", expect, field, **kw)
rp("wrong_format", rmod(lambda b: b.update(format="csrd-registration-params 9")), "expected \"csrd-registration-params 1\"", "/format")
rp("truncated", j(good_rp)[:80], "invalid JSON")
rp("selfsup_weights_short", rmod(lambda b: b.update(selfsup_weights=[1.0] * 10)), "expected %d weights" % D, "/selfsup_weights")
rp("selfsup_weight_negative", rmod(lambda b: b["selfsup_weights"].__setitem__(3, -1.0)), "weights must be >= 0", "/selfsup_weights/3")
rp("reid_missing_gate", rmod(lambda b: b["reid"].pop("min_similarity")), "required field is missing", "/reid/min_similarity")
rp("metric_other_features", rmod(lambda b: b["reid"]["metric"].update(feature_dims=100)), "expected %d" % D, "/reid/metric/feature_dims")
rp("metric_unknown_method", rmod(lambda b: b["reid"]["metric"].update(method="kissme")), "expected \"xqda\"", "/reid/metric/method")
rp("metric_weight_negative", rmod(lambda b: b["reid"]["metric"]["weights"].__setitem__(1, -0.5)), "weights must be >= 0", "/reid/metric/weights")
rp("metric_projection_row_short", rmod(lambda b: b["reid"]["metric"]["projection"].__setitem__(7, [0.1])), "expected an array of 2 elements", "/reid/metric/projection/7")
rp("metric_subspace_too_big", rmod(lambda b: b["reid"]["metric"].update(subspace_dims=1000)), "expected 1 ... feature_dims", "/reid/metric/subspace_dims")
rp("gate_angle_out_of_range", rmod(lambda b: b.update(max_angle_deg=270.0)), "is outside [0, 180]", "/max_angle_deg")
rp("reid_gate_similarity_out_of_range", rmod(lambda b: b["reid"].update(rigid_min_similarity=1.5)), "is outside [-1, 1]", "/reid/rigid_min_similarity")
good_cnn = {"network": "reid_csrd2.onnx", "min_similarity": 0.5, "max_angle_deg": 60.0,
            "selfsup_min_similarity": 0.5, "selfsup_max_angle_deg": 60.0, "selfsup_weights": [1.0] * 128}
def with_cnn(fn): return rmod(lambda b: (b.update(cnn=json.loads(json.dumps(good_cnn))), fn(b["cnn"])))
rp("cnn_network_in_other_folder", with_cnn(lambda c: c.update(network="../models/reid.onnx")), "expected a file name beside the parameters file", "/cnn/network")
rp("cnn_network_missing", with_cnn(lambda c: c.update(network="absent.onnx")), "re-id network not found", file="{dir}/absent.onnx")
rp("cnn_selfsup_weight_negative", with_cnn(lambda c: c["selfsup_weights"].__setitem__(5, -2.0)), "weights must be >= 0", "/cnn/selfsup_weights/5")
rp("cnn_missing_gate", with_cnn(lambda c: c.pop("max_angle_deg")), "required field is missing", "/cnn/max_angle_deg")

# ---- regression baselines (csrd regress --baseline) -----------------------------------
good_bl = {"format": "csrd-regression-baseline", "format_version": 2, "name": "tiny",
           "description": "a hand-written baseline",
           "benchmark": {"preset": "csrd2", "set": ["splits.test=4"], "seed": 7, "detector": "pifpaf",
                         "methods": ["bevsee"], "split": "test"},
           "tolerance_rule": {"kind": "bootstrap", "k": 3.0, "resamples": 200, "seed": 1,
                              "floor": {"m": 0.01, "deg": 0.1, "points": 0.5}},
           "tolerances": {"bevsee": {"Cam.Pos.Avg": 0.2, "F1": 2.0}},
           "dataset_id": "0123456789abcdef",
           "metrics": {"bevsee": {"Cam.Pos.Avg": 1.5, "F1": 80.0, "Sub.Pos.Avg": None}},
           "history": [{"date": "2026-01-01", "reason": "first"}]}
open(root + "/valid/baseline.json", "w").write(j(good_bl))
def bmod(fn): return edited(good_bl, fn)
def bl(name, obj, expect, field=None, **kw):
    text = obj if isinstance(obj, str) else j(obj)
    w("baseline/" + name + ".json", text, "baseline", expect, field, **kw)
bl("wrong_format", bmod(lambda b: b.update(format="csrd-leaderboard")), "not a csrd regression baseline", "/")
bl("unknown_metric", bmod(lambda b: b["metrics"]["bevsee"].update({"Cam.Pos.Mean": 1.0})), ["unknown metric", "csrd metrics"], "/metrics/bevsee/Cam.Pos.Mean")
bl("unknown_tolerance_metric", bmod(lambda b: b["tolerances"]["bevsee"].update({"F1@1": 1.0})), "unknown metric", "/tolerances/bevsee/F1@1")
bl("future_version", bmod(lambda b: b.update(format_version=3)), "unsupported version", "/format_version")
bl("unknown_bench_field", bmod(lambda b: b["benchmark"].update(frames=10)), "unknown field", "/benchmark/frames")
bl("no_methods", bmod(lambda b: b["benchmark"].pop("methods")), "at least one of", "/benchmark")
bl("negative_tolerance", bmod(lambda b: b["tolerances"]["bevsee"].update(F1=-1)), "tolerance must be a number >= 0", "/tolerances/bevsee/F1")
bl("resamples_huge", bmod(lambda b: b["tolerance_rule"].update(resamples=10**9)), "out of range [2, 100000]", "/tolerance_rule/resamples")
bl("rule_unknown_kind", bmod(lambda b: b["tolerance_rule"].update(kind="quantile")), "unknown tolerance rule", "/tolerance_rule/kind")
bl("metric_not_number", bmod(lambda b: b["metrics"]["bevsee"].update(F1="80")), "expected a number", "/metrics/bevsee/F1")
bl("history_not_array", bmod(lambda b: b.update(history={"date": "x"})), "expected an array", "/history")
bl("truncated", j(good_bl)[:120], "invalid JSON")

# ---- LocoNet weight files (csrd register --loconet, written by csrd train) ----------
def loconet_bytes(hidden=4, stages=1, cfg=None, frame="ray", header=None, data=None):
    c = {"input": 51, "hidden": hidden, "output": 4, "stages": stages, "dropout": 0.2}
    c.update(cfg or {})
    shapes = []
    def block(name, n_in, n_out):
        shapes.extend([(name + ".linear.weight", n_out, n_in), (name + ".linear.bias", n_out, 1)] +
                      [(name + ".bn." + t, n_out, 1) for t in ("weight", "bias", "running_mean", "running_var")])
    block("input", 51, hidden)
    for st in range(stages):
        for k in range(2): block("stage%d.block%d" % (st, k), hidden, hidden)
    shapes.extend([("output.weight", 4, hidden), ("output.bias", 4, 1)])
    h = {"kind": "loconet", "config": c, "output_frame": frame,
         "tensors": [{"name": n, "shape": [r, cc]} for n, r, cc in shapes]}
    if header: header(h)
    if data is None:
        data = b"".join(struct.pack("<%df" % (r * cc), *([1.0] * (r * cc))) for _, r, cc in shapes)
    return b"csrd-mlp 1\n" + json.dumps(h).encode() + b"\n" + data
good_ln = loconet_bytes()
open(root + "/valid/loconet.bin", "wb").write(good_ln)
def ln(name, data, expect, field=None, **kw):
    w("loconet/" + name + ".bin", data, "loconet", expect, field, **kw)
ln("wrong_magic", b"csrd-mlp 2" + good_ln[10:], "not a csrd weight file", "")
ln("no_header_end", good_ln[:40], "truncated header", "header")
ln("wrong_kind", loconet_bytes(header=lambda h: h.update(kind="reid")), "expected \"loconet\"", "/kind")
ln("hidden_huge", loconet_bytes(cfg={"hidden": 100000000}), "out of range [1, 8192]", "/config/hidden")
ln("stages_negative", loconet_bytes(cfg={"stages": -3}), "out of range [0, 64]", "/config/stages")
ln("dropout_one", loconet_bytes(cfg={"dropout": 1.0}), "expected a number in [0, 1)", "/config/dropout")
ln("wrong_inputs", loconet_bytes(cfg={"input": 50}), "do not match this LocoNet encoding", "/config")
ln("header_claims_wider", loconet_bytes(cfg={"hidden": 64}), ["bytes of tensors", "this config needs"], "/config")
ln("trailing_bytes", good_ln + b"\0\0\0\0", "bytes of tensors", "/config")
ln("truncated_data", good_ln[:-8], "bytes of tensors", "/config")
ln("tensor_renamed", loconet_bytes(header=lambda h: h["tensors"][1].update(name="input.linear.b")), "tensor name or shape differs from input.linear.bias", "/tensors/1")
ln("nan_weight", good_ln[:-4] + struct.pack("<f", float("nan")), "non-finite weight", "/tensors/19")
var_at = good_ln.index(b"\n", 11) + 1 + 4 * (4 * 51 + 4 * 4)  # the input block's first running variance
ln("negative_variance", good_ln[:var_at] + struct.pack("<f", -1.0) + good_ln[var_at + 4:], "negative running variance", "/tensors/5")

# ---- detector calibration files (csrd calibrate-detector; csrd detect --model FILE.json) ----
good_dc = {"format": "csrd-detector-calibration 1",
           "params": json.load(open(os.path.join(root, "..", "..", "assets", "models", "detector_movenet.json")))["params"]}
open(root + "/valid/detector_calibration.json", "w").write(j(good_dc))
def dcmod(fn): return edited(good_dc, fn)
def dc(name, obj, expect, field=None, **kw):
    text = obj if isinstance(obj, str) else j(obj)
    w("detector_calibration/" + name + ".json", text, "detector_calibration", expect, field, **kw)
dc("unknown_param", dcmod(lambda b: b["params"].update(sigma_scale_face=0.8)), "unknown detector parameter", "/params/sigma_scale_face")
dc("missing_param", dcmod(lambda b: b["params"].pop("swap_prob_side")), "missing", "/params/swap_prob_side")
dc("not_a_number", dcmod(lambda b: b["params"].update(recall_bias="high")), "expected a number", "/params/recall_bias")
dc("no_model_name", dcmod(lambda b: b["params"].pop("model")), "expected the model's name", "/params/model")
dc("integer_with_fraction", dcmod(lambda b: b["params"].update(min_visible_joints=2.5)), "expected an integer", "/params/min_visible_joints")
dc("probability_over_one", dcmod(lambda b: b["params"].update(duplicate_prob=1.5)), "must be in [0, 1]", "duplicate_prob")
dc("negative_scale", dcmod(lambda b: b["params"].update(occluded_scale_wrists=-1.0)), "must not be negative", "occluded_scale_wrists")
dc("recall_model_two", dcmod(lambda b: b["params"].update(recall_model=2)), "must be 0 or 1", "recall_model")
dc("params_not_object", dcmod(lambda b: b.update(params=[1, 2])), "expected an object", "/params")
dc("truncated", j(good_dc)[:120], "invalid JSON")

with open(os.path.join(root, "expected.json"), "w") as f:
    f.write(json.dumps(expected, indent=1, sort_keys=True) + "\n")
print(len(expected), "cases")
