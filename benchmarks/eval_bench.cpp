// Evaluation of bevsee's predictions on the speed frames: every metric (cameras,
// subjects under both protocols, association, geometric similarity), with and without
// the up-front validation `csrd eval` does.
#include <benchmark/benchmark.h>

#include "benchmarks/speed_data.h"
#include "eval/evaluation.h"

namespace csrd::speed {
namespace {

const EvalData& eval_data() {
  static const EvalData data = [] {
    const SpeedData& d = speed_data();
    EvalData e;
    e.manifest = d.manifest;
    for (const FrameAnnotation& a : d.annotations) e.annotations.emplace(a.frame, a);
    e.detections = d.detections;
    e.ids = d.detection_ids;
    e.predictions = d.predictions;
    validate_eval_data(e, "all");
    return e;
  }();
  return data;
}

EvalOptions eval_options() {
  EvalOptions o;
  o.split = "all";
  return o;
}

void BM_Evaluate(benchmark::State& state) {
  const EvalData& e = eval_data();
  size_t frames = 0;
  for (auto _ : state) {
    const EvalResult r = evaluate(e, eval_options());
    benchmark::DoNotOptimize(r.frames.data());
    frames += r.frames.size();
  }
  state.SetItemsProcessed(static_cast<int64_t>(frames));
  state.counters["frames/s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Evaluate)->Name("eval/evaluate")->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_ValidateAndEvaluate(benchmark::State& state) {
  const EvalData& e = eval_data();
  size_t frames = 0;
  for (auto _ : state) {
    validate_eval_data(e, "all");
    const EvalResult r = evaluate(e, eval_options());
    benchmark::DoNotOptimize(r.frames.data());
    frames += r.frames.size();
  }
  state.SetItemsProcessed(static_cast<int64_t>(frames));
  state.counters["frames/s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ValidateAndEvaluate)
    ->Name("eval/validate_and_evaluate")
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

}  // namespace
}  // namespace csrd::speed
