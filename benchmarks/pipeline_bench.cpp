// The registration pipeline on the speed frames, module by module (LocoNet, image
// decoding, appearance features, re-id and facing network outputs, similarity matrices, SAM
// candidates, registration, self-supervised appearance training) and whole (`run_method` of bevsee
// and bevsee-facing per frame, images read from disk as `csrd register` does).
#include <benchmark/benchmark.h>

#include "benchmarks/speed_data.h"
#include "pipeline/reid_crops.h"

namespace csrd::speed {
namespace {

void frame_rates(benchmark::State& state, size_t frames, size_t detections) {
  state.SetItemsProcessed(static_cast<int64_t>(frames));
  state.counters["frames/s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  if (detections)
    state.counters["detections/s"] = benchmark::Counter(detections, benchmark::Counter::kIsRate);
}

size_t detection_count(const FrameInputs& in) {
  size_t n = 0;
  for (const auto& v : in.detections->views) n += v.detections.size();
  return n;
}

// LocoNet on every detection of a frame (all views).
void BM_LocoNet(benchmark::State& state) {
  const SpeedData& d = speed_data();
  size_t k = 0, dets = 0;
  for (auto _ : state) {
    const FrameInputs& in = d.inputs[k++ % d.inputs.size()];
    const AssumedPinhole pinhole = AssumedPinhole::for_image(in.width, in.height);
    for (const auto& v : in.detections->views) {
      const std::vector<BevPoint> points = d.loconet.predict(v.detections, pinhole);
      benchmark::DoNotOptimize(points.data());
    }
    dets += detection_count(in);
  }
  frame_rates(state, k, dets);
}
BENCHMARK(BM_LocoNet)->Name("pipeline/loconet")->Unit(benchmark::kMicrosecond)->UseRealTime();

// Reading and decoding one view's image (what the appearance features start from).
void BM_ReadImage(benchmark::State& state) {
  const SpeedData& d = speed_data();
  std::vector<std::filesystem::path> paths;
  for (const FrameInputs& in : d.inputs)
    paths.insert(paths.end(), in.images.begin(), in.images.end());
  size_t k = 0;
  for (auto _ : state) {
    const BgrImage img = read_bgr_image(paths[k++ % paths.size()]);
    benchmark::DoNotOptimize(img.bgr.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(k));
  state.counters["images/s"] = benchmark::Counter(k, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReadImage)->Name("pipeline/read_image")->Unit(benchmark::kMillisecond)->UseRealTime();

// Appearance features of every detection of a frame from its decoded images.
void BM_Appearance(benchmark::State& state) {
  const SpeedData& d = speed_data();
  size_t k = 0, dets = 0;
  for (auto _ : state) {
    const size_t f = k++ % d.inputs.size();
    const FrameInputs& in = d.inputs[f];
    for (size_t v = 0; v < in.detections->views.size(); ++v) {
      const std::vector<VecX> feats =
          appearance_features(d.images[f][v], in.detections->views[v].detections);
      benchmark::DoNotOptimize(feats.data());
    }
    dets += detection_count(in);
  }
  frame_rates(state, k, dets);
}
BENCHMARK(BM_Appearance)->Name("pipeline/appearance")->Unit(benchmark::kMillisecond)->UseRealTime();

// The re-id network on every detection of a frame: crops cut from the decoded images and
// embedded, one batch per view (OpenCV DNN, its own threads), as extract_features does.
void BM_ReidEmbed(benchmark::State& state) {
  const SpeedData& d = speed_data();
  if (!d.tuned.reid_network) {
    state.SkipWithError("the shipped registration parameters name no re-id network");
    return;
  }
  size_t k = 0, dets = 0;
  for (auto _ : state) {
    const size_t f = k++ % d.inputs.size();
    const FrameInputs& in = d.inputs[f];
    for (size_t v = 0; v < in.detections->views.size(); ++v) {
      const std::vector<VecX> e =
          d.tuned.reid_network->embed(d.images[f][v], in.detections->views[v].detections);
      benchmark::DoNotOptimize(e.data());
    }
    dets += detection_count(in);
  }
  frame_rates(state, k, 0);
  state.counters["crops/s"] = benchmark::Counter(dets, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReidEmbed)->Name("pipeline/reid_embed")->Unit(benchmark::kMillisecond)->UseRealTime();

// The facing network on the same crops, as extract_features runs it for the -facing methods.
void BM_FacingCrops(benchmark::State& state) {
  const SpeedData& d = speed_data();
  if (!d.tuned.facing_network) {
    state.SkipWithError("the shipped registration parameters name no facing network");
    return;
  }
  std::vector<std::vector<std::vector<BgrImage>>> crops(d.inputs.size());
  for (size_t f = 0; f < d.inputs.size(); ++f)
    for (size_t v = 0; v < d.inputs[f].detections->views.size(); ++v) {
      crops[f].emplace_back();
      for (const Detection& det : d.inputs[f].detections->views[v].detections)
        crops[f].back().push_back(reid_crop(d.images[f][v], det));
    }
  size_t k = 0, dets = 0;
  for (auto _ : state) {
    const size_t f = k++ % d.inputs.size();
    for (const auto& view_crops : crops[f]) {
      const std::vector<Vec2> facing = d.tuned.facing_network->facing_of_crops(view_crops);
      benchmark::DoNotOptimize(facing.data());
    }
    dets += detection_count(d.inputs[f]);
  }
  frame_rates(state, k, 0);
  state.counters["crops/s"] = benchmark::Counter(dets, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FacingCrops)
    ->Name("pipeline/facing_crops")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The cross-view similarity matrices of a frame (self-supervised weighted metric).
void BM_Similarity(benchmark::State& state) {
  const SpeedData& d = speed_data();
  size_t k = 0;
  for (auto _ : state) {
    const size_t f = k++ % d.inputs.size();
    const FrameObservation obs =
        make_observation(d.inputs[f].frame, d.features[f], d.bevsee, d.tuned, nullptr);
    benchmark::DoNotOptimize(obs.similarity.size());
  }
  frame_rates(state, k, 0);
}
BENCHMARK(BM_Similarity)->Name("pipeline/similarity")->Unit(benchmark::kMicrosecond)->UseRealTime();

// The same matrices with the learned re-id metric (embedding every detection, then the
// diagonal distance and the logistic map per pair).
void BM_ReidSimilarity(benchmark::State& state) {
  const SpeedData& d = speed_data();
  if (d.tuned.reid_metric.empty()) {
    state.SkipWithError("the shipped registration parameters have no re-id metric");
    return;
  }
  MethodSpec learned = d.bevsee;
  learned.appearance = AppearanceMode::kLearnedMetric;
  size_t k = 0;
  for (auto _ : state) {
    const size_t f = k++ % d.inputs.size();
    const FrameObservation obs =
        make_observation(d.inputs[f].frame, d.features[f], learned, d.tuned, nullptr);
    benchmark::DoNotOptimize(obs.similarity.size());
  }
  frame_rates(state, k, 0);
}
BENCHMARK(BM_ReidSimilarity)
    ->Name("pipeline/reid_similarity")
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

// SAM: top-k pairs, one pose candidate per pair and the centroid selection, for every
// non-reference view of a frame against the reference view.
void BM_Sam(benchmark::State& state) {
  const SpeedData& d = speed_data();
  Rng rng(d.bevsee.params.pose.seed);
  size_t k = 0;
  for (auto _ : state) {
    const FrameObservation& obs = d.observations[k++ % d.observations.size()];
    for (size_t b = 1; b < obs.views.size(); ++b) {
      const std::vector<CandidatePair> pairs =
          top_k_pairs(obs.sim(0, b), d.bevsee.params.pose.top_k);
      std::vector<RelativePose> candidates;
      for (const CandidatePair& p : pairs)
        candidates.push_back(
            pose_from_pair(obs.views[0].points[p.ref], obs.views[b].points[p.unr]));
      if (!candidates.empty())
        benchmark::DoNotOptimize(select_candidate(candidates, d.bevsee.params.pose.selection, rng));
    }
  }
  frame_rates(state, k, 0);
}
BENCHMARK(BM_Sam)->Name("pipeline/sam")->Unit(benchmark::kMicrosecond)->UseRealTime();

// Registration of a frame from its observation: SAM, subject matching (constrained
// multi-view), fusion.
void BM_RegisterFrame(benchmark::State& state) {
  const SpeedData& d = speed_data();
  size_t k = 0;
  for (auto _ : state) {
    const FrameRegistration r =
        register_frame(d.observations[k++ % d.observations.size()], d.bevsee.params);
    benchmark::DoNotOptimize(r.subjects.data());
  }
  frame_rates(state, k, 0);
}
BENCHMARK(BM_RegisterFrame)
    ->Name("pipeline/register_frame")
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

// Self-supervised appearance weights trained on the frames' own registrations
// (default options, as `csrd tune --selfsup`); frames/s counts training frames.
void BM_SelfSupervision(benchmark::State& state) {
  const SpeedData& d = speed_data();
  size_t frames = 0;
  for (auto _ : state) {
    const VecX w = train_selfsup_weights(d.selfsup_frames, SelfSupervisionOptions{});
    benchmark::DoNotOptimize(w.data());
    frames += d.selfsup_frames.size();
  }
  frame_rates(state, frames, 0);
}
BENCHMARK(BM_SelfSupervision)
    ->Name("pipeline/selfsup_train")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// A whole method on one frame: images read from disk, LocoNet, appearance, similarity,
// registration, prediction record.
void whole_method_frames(benchmark::State& state, const MethodSpec& method) {
  const SpeedData& d = speed_data();
  size_t k = 0, dets = 0;
  for (auto _ : state) {
    const FrameInputs& in = d.inputs[k++ % d.inputs.size()];
    const Predictions p =
        run_method(method, {in}, d.loconet, d.manifest.dataset_id, d.tuned, nullptr);
    benchmark::DoNotOptimize(p.frames.data());
    dets += detection_count(in);
  }
  frame_rates(state, k, dets);
}

void BM_BevseeFrame(benchmark::State& state) { whole_method_frames(state, speed_data().bevsee); }
BENCHMARK(BM_BevseeFrame)
    ->Name("pipeline/bevsee_frame")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_BevseeFacingFrame(benchmark::State& state) {
  if (!speed_data().tuned.facing_network) {
    state.SkipWithError("the shipped registration parameters name no facing network");
    return;
  }
  whole_method_frames(state, method_spec("bevsee-facing", speed_data().tuned));
}
BENCHMARK(BM_BevseeFacingFrame)
    ->Name("pipeline/bevsee_facing_frame")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// bevsee on two-view frames, every frame of a batch in parallel as `csrd register` runs them
// (all TBB threads), images read from disk: the paper's setting (CSRD-II) and the rate its
// association is compared at. The two-view frames are consecutive view pairs of the speed
// frames (views 1-2, 2-3, ..., last-1), so each keeps the crowd and detections of a real frame.
struct TwoViewFrames {
  std::vector<FrameDetections> detections;
  std::vector<FrameInputs> inputs;
};

const TwoViewFrames& two_view_frames() {
  static const TwoViewFrames frames = [] {
    const SpeedData& d = speed_data();
    TwoViewFrames t;
    size_t pairs = 0;
    for (const FrameInputs& in : d.inputs)
      if (in.detections->views.size() >= 2) pairs += in.detections->views.size();
    t.detections.reserve(pairs);  // the inputs point into it
    for (const FrameInputs& in : d.inputs) {
      const size_t n = in.detections->views.size();
      if (n < 2) continue;
      for (size_t a = 0; a < n; ++a) {
        const size_t b = (a + 1) % n;
        t.detections.push_back({in.frame, {in.detections->views[a], in.detections->views[b]}});
        FrameInputs two = in;
        two.detections = &t.detections.back();
        if (in.images.size() == n) two.images = {in.images[a], in.images[b]};
        t.inputs.push_back(std::move(two));
      }
    }
    return t;
  }();
  return frames;
}

void BM_BevseeTwoViewFrames(benchmark::State& state) {
  const SpeedData& d = speed_data();
  const TwoViewFrames& t = two_view_frames();
  if (t.inputs.empty()) {
    state.SkipWithError("the speed frames have fewer than two views");
    return;
  }
  size_t frames = 0, dets = 0;
  for (auto _ : state) {
    const Predictions p =
        run_method(d.bevsee, t.inputs, d.loconet, d.manifest.dataset_id, d.tuned, nullptr);
    benchmark::DoNotOptimize(p.frames.data());
    frames += t.inputs.size();
    for (const FrameInputs& in : t.inputs) dets += detection_count(in);
  }
  frame_rates(state, frames, dets);
}
BENCHMARK(BM_BevseeTwoViewFrames)
    ->Name("pipeline/bevsee_two_view_frames")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// csrd's methods: csrd-reid, csrd-joint (more views: greedy merging and the joint
// refinement on top of csrd-reid), csrd-wearer (camera-wearer cues on top of that) and
// csrd-ray (ray-aware noise on top of that).
void BM_CsrdMethodFrame(benchmark::State& state, const char* name) {
  if (speed_data().tuned.reid_metric.empty()) {
    state.SkipWithError("the shipped registration parameters have no re-id metric");
    return;
  }
  whole_method_frames(state, method_spec(name, speed_data().tuned));
}
BENCHMARK_CAPTURE(BM_CsrdMethodFrame, reid, "csrd-reid")
    ->Name("pipeline/csrd_reid_frame")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_CsrdMethodFrame, joint, "csrd-joint")
    ->Name("pipeline/csrd_joint_frame")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_CsrdMethodFrame, wearer, "csrd-wearer")
    ->Name("pipeline/csrd_wearer_frame")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_CsrdMethodFrame, ray, "csrd-ray")
    ->Name("pipeline/csrd_ray_frame")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace csrd::speed
