// Speed of scoring: 1,000 frames x 5 views x 25 subjects (every subject seen in every
// view, so 125 detections and 2,500 cross-view pairs per frame), predictions = truth
// plus noise. Built with `ninja eval_bench`, not run by ctest.
#include <benchmark/benchmark.h>

#include "core/rng.h"
#include "eval/evaluation.h"
#include "tests/eval/eval_fixtures.h"

namespace csrd {
namespace {

const EvalData& big_data() {
  static const EvalData data = [] {
    std::vector<testing::FixtureFrame> frames;
    std::vector<FramePrediction> preds;
    Rng rng(1234);
    for (int f = 0; f < 1000; ++f) {
      std::vector<testing::Cam> cams;
      for (int v = 1; v <= 5; ++v)
        cams.push_back({v, rng.uniform(-15, 15), rng.uniform(-15, 15), rng.uniform(-180, 180)});
      std::vector<testing::Sub> subs;
      std::map<int, std::vector<int>> visible;
      for (int i = 1; i <= 25; ++i) {
        subs.push_back({i, rng.uniform(-15, 15), rng.uniform(-15, 15), rng.uniform(-180, 180)});
        for (int v = 1; v <= 5; ++v) visible[v].push_back(i);
      }
      frames.push_back(testing::make_frame(f, cams, subs, visible));
      FramePrediction p = testing::perfect_prediction(frames.back());
      for (auto& c : p.cameras) c.x += rng.normal(0, 0.5);
      for (auto& s : p.subjects) s.y += rng.normal(0, 0.5);
      preds.push_back(p);
    }
    return testing::make_data(frames, testing::make_predictions(preds));
  }();
  return data;
}

void BM_Evaluate1000x5x25(benchmark::State& state) {
  const EvalData& d = big_data();
  for (auto _ : state) {
    EvalResult r = evaluate(d, EvalOptions{});
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_Evaluate1000x5x25)->Unit(benchmark::kMillisecond);

void BM_ValidateAndEvaluate1000x5x25(benchmark::State& state) {
  const EvalData& d = big_data();
  for (auto _ : state) {
    validate_eval_data(d, "test");
    EvalResult r = evaluate(d, EvalOptions{});
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_ValidateAndEvaluate1000x5x25)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace csrd

BENCHMARK_MAIN();
