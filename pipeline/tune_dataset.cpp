#include "pipeline/tune_dataset.h"

#include <tbb/parallel_for.h>

#include <memory>
#include <optional>
#include <set>

#include "core/annotation.h"
#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "core/error.h"
#include "core/geometry.h"
#include "pipeline/appearance_metric.h"
#include "pipeline/loconet.h"
#include "pipeline/methods.h"
#include "pipeline/pipeline.h"
#include "pipeline/reid_network.h"
#include "pipeline/self_supervision.h"
#include "pipeline/tuning.h"

namespace csrd {
namespace {

// Association F1 (from the sidecar) of a method on frames whose features are computed;
// models[f] supplies frame f's appearance models. Registrations go to `regs` when given.
double association_f1(const std::vector<FrameInputs>& frames,
                      const std::vector<std::vector<ViewFeatures>>& features,
                      const DetectionIdSet& ids, const MethodSpec& m,
                      const std::vector<const TunedParams*>& models,
                      std::vector<FrameRegistration>* regs) {
  Predictions p;
  for (size_t f = 0; f < frames.size(); ++f) {
    const auto obs = make_observation(frames[f].frame, features[f], m, *models[f], nullptr);
    FrameRegistration r = register_frame(obs, m.params);
    p.frames.push_back(to_frame_prediction(frames[f].frame, features[f], r));
    if (regs) regs->push_back(std::move(r));
  }
  return association_score(p, ids).f1;
}

// The self-supervised weights' epoch count is chosen on the train split like the gates:
// `train_and_score(epochs, &loss)` trains with that many epochs and returns the train F1;
// `keep(epochs)` is called whenever a count beats every earlier one.
struct EpochChoice {
  int epochs = 0;
  double f1 = -1, loss = 0;
};
constexpr int kSelfSupEpochChoices[] = {5, 10, 20, 50, 100, 200};

// "5, 10, ..., 200", for the provenance.
std::string epoch_choices_text() {
  std::string text;
  for (int e : kSelfSupEpochChoices) text += (text.empty() ? "" : ", ") + std::to_string(e);
  return text;
}

template <typename TrainAndScore, typename Keep>
EpochChoice choose_epochs(TrainAndScore train_and_score, Keep keep) {
  EpochChoice best;
  for (int epochs : kSelfSupEpochChoices) {
    double loss = 0;
    const double f1 = train_and_score(epochs, &loss);
    if (f1 > best.f1 + 1e-12) {
      best = {epochs, f1, loss};
      keep(epochs);
    }
  }
  return best;
}

// Cross-view labelled appearance of frames (ids from the sidecar): what the re-id metric is
// fitted and scored on.
std::vector<LabelledFrame> labelled_frames(const std::vector<FrameInputs>& frames,
                                           const std::vector<std::vector<ViewFeatures>>& features,
                                           const DetectionIdSet& ids,
                                           std::vector<size_t>* frame_index = nullptr) {
  std::vector<LabelledFrame> labelled;
  for (size_t f = 0; f < frames.size(); ++f) {
    const FrameDetectionIds* fid = ids.find_frame(frames[f].frame);
    if (!fid)
      throw InputError("id sidecar", "frame " + std::to_string(frames[f].frame), "frame missing");
    LabelledFrame lf;
    for (const ViewFeatures& v : features[f]) {
      if (v.appearance.empty()) continue;
      LabelledView lv;
      lv.features = v.appearance;
      for (size_t i = 0; i < v.appearance.size(); ++i)
        lv.ids.push_back(fid->id_of(v.view, static_cast<int>(i)));
      lf.push_back(std::move(lv));
    }
    if (lf.size() >= 2) {
      labelled.push_back(std::move(lf));
      if (frame_index) frame_index->push_back(f);
    }
  }
  return labelled;
}

// The appearance identities (annotations' `identity`) of a dataset's frames.
std::set<int> frame_identities(const std::filesystem::path& root,
                               const std::vector<FrameInputs>& frames) {
  std::set<int> out;
  for (const FrameInputs& f : frames)
    for (const SubjectAnnotation& s :
         read_frame_annotation(frame_annotation_path(root, f.frame)).subjects)
      out.insert(s.identity);
  return out;
}

// Frames of people the appearance models never saw: --heldout-dataset, else the tuning
// dataset's test-split frames (none when it has no test frames with detections).
struct HeldoutSet {
  std::optional<DatasetManifest> manifest;
  std::unique_ptr<DetectionSet> detections;
  std::unique_ptr<DetectionIdSet> ids;
  std::vector<FrameInputs> frames;  // point into *detections
  std::filesystem::path root;
};

std::unique_ptr<HeldoutSet> heldout_set(const TuneRequest& a, const DatasetManifest& manifest) {
  if (a.heldout_dataset.empty() && !a.heldout_detections.empty())
    throw InputError("command line", "--heldout-detections", "needs --heldout-dataset");
  auto h = std::make_unique<HeldoutSet>();
  h->root = a.heldout_dataset.empty() ? a.dataset : a.heldout_dataset;
  h->manifest = a.heldout_dataset.empty() ? manifest : read_dataset_manifest(h->root);
  const std::filesystem::path path =
      a.heldout_dataset.empty()
          ? std::filesystem::path(a.detections)
          : (a.heldout_detections.empty() ? h->root / "detections.jsonl"
                                          : std::filesystem::path(a.heldout_detections));
  h->detections = std::make_unique<DetectionSet>(read_detections(path));
  h->ids = std::make_unique<DetectionIdSet>(read_detection_ids(default_detection_ids_path(path)));
  h->frames = frame_inputs(h->root, *h->manifest, *h->detections,
                           a.heldout_dataset.empty() ? Split("test") : Split::all(), true);
  if (h->frames.empty() && !a.heldout_dataset.empty())
    throw InputError(a.heldout_dataset, "frames", "no frames with detections");
  return h;
}

// Features of frames, computed in parallel (each frame writes its own slot).
std::vector<std::vector<ViewFeatures>> frame_features(const std::vector<FrameInputs>& frames,
                                                      const LocoNet& loconet,
                                                      const ReidNetwork* reid) {
  std::vector<std::vector<ViewFeatures>> out(frames.size());
  tbb::parallel_for(size_t{0}, frames.size(),
                    [&](size_t f) { out[f] = extract_features(frames[f], loconet, reid); });
  return out;
}

// Labelled frames of the network's embeddings (labelled_frames holds the histograms).
std::vector<LabelledFrame> embedding_frames(std::vector<LabelledFrame> labelled_histograms,
                                            const std::vector<std::vector<ViewFeatures>>& features,
                                            const std::vector<size_t>& frame_index) {
  for (size_t k = 0; k < labelled_histograms.size(); ++k) {
    size_t view = 0;
    for (const ViewFeatures& v : features[frame_index[k]]) {
      if (v.appearance.empty()) continue;
      labelled_histograms[k][view++].features = v.reid;
    }
  }
  return labelled_histograms;
}

// The re-id network's part of the parameters: its gates, and per-dimension weights trained
// by self-supervision on the train frames (pseudo-labels from bevsee-cnn's own
// registrations). The network was trained on these frames' people, so their similarities
// are more confident than on unseen people: the gate is the calibrated equal-odds point,
// not a search on them.
Json tune_cnn(const TuneRequest& a, std::ostream& log, const DatasetManifest& manifest,
              const std::vector<FrameInputs>& frames,
              const std::vector<std::vector<ViewFeatures>>& features, const DetectionIdSet& ids,
              const LocoNet& loconet, const std::shared_ptr<const ReidNetwork>& network,
              TunedParams& tuned) {
  using FrameModels = std::vector<const TunedParams*>;
  tuned.reid_network = network;
  tuned.cnn_min_similarity = 0.5;
  tuned.cnn_max_angle_deg =
      tuned.reid_metric.empty() ? tuned.max_angle_deg : tuned.reid_max_angle_deg;
  tuned.cnn_selfsup_min_similarity = tuned.cnn_min_similarity;
  tuned.cnn_selfsup_max_angle_deg = tuned.cnn_max_angle_deg;
  std::vector<FrameRegistration> regs;
  const double cnn_f1 = association_f1(frames, features, ids, method_spec("bevsee-cnn", tuned),
                                       FrameModels(frames.size(), &tuned), &regs);
  log << "  re-id network " << network->path().filename().string() << ": bevsee-cnn train F1 "
      << cnn_f1 << "\n";
  std::vector<SelfSupervisionFrame> ss;
  for (size_t f = 0; f < frames.size(); ++f) ss.push_back({features[f], regs[f]});
  TunedParams t = tuned;
  const EpochChoice best = choose_epochs(
      [&](int epochs, double* loss) {
        SelfSupervisionOptions options;
        options.epochs = epochs;
        t = tuned;
        t.cnn_selfsup_weights =
            train_cnn_selfsup_weights(ss, network->dims(), network->calibration(), options, loss);
        const double f1 = association_f1(frames, features, ids, method_spec("bevsee", t),
                                         FrameModels(frames.size(), &t), nullptr);
        log << "  self-supervised network weights, " << epochs << " epochs: loss " << *loss
            << ", bevsee train F1 " << f1 << "\n";
        return f1;
      },
      [&](int) { tuned.cnn_selfsup_weights = t.cnn_selfsup_weights; });
  Json c;
  c["network"] = network->path().filename().string();
  c["network_sha256"] = network->card().value("onnx_sha256", "");
  if (network->card().contains("held_out")) c["network_held_out"] = network->card()["held_out"];
  c["gates"] =
      "min_similarity 0.5 (the similarity is calibrated on people held out of the network's "
      "training: equal odds); max_angle_deg the learned metric's, else the histogram's";
  c["train_f1"] = cnn_f1;
  c["selfsup_epochs"] = best.epochs;
  c["selfsup_epochs_selection"] = "bevsee train F1 over " + epoch_choices_text() + " epochs";
  c["selfsup_train_f1"] = best.f1;
  c["selfsup_loss"] = best.loss;
  // Re-id on people the network never saw: reported, never used to choose anything.
  const auto held = heldout_set(a, manifest);
  if (!held->frames.empty()) {
    const auto held_features = frame_features(held->frames, loconet, network.get());
    std::vector<size_t> index;
    const auto labelled = embedding_frames(
        labelled_frames(held->frames, held_features, *held->ids, &index), held_features, index);
    const RetrievalScore s = retrieval_score(
        labelled, [&](const VecX& x, const VecX& y) { return network->similarity(x, y); });
    const RetrievalScore w = retrieval_score(labelled, [&](const VecX& x, const VecX& y) {
      return network->similarity(x, y, tuned.cnn_selfsup_weights);
    });
    log << "  re-id network on unseen people (" << labelled.size() << " frames of "
        << held->manifest->dataset_id << "): rank-1 " << s.rank1 << ", AUC " << s.auc
        << "; self-supervised rank-1 " << w.rank1 << ", AUC " << w.auc << "\n";
    Json u;
    u["dataset"] = held->manifest->dataset_id;
    u["frames"] = static_cast<int>(labelled.size());
    u["queries"] = s.queries;
    u["rank1"] = round_to(s.rank1, 1e-4);
    u["auc"] = round_to(s.auc, 1e-4);
    u["selfsup_rank1"] = round_to(w.rank1, 1e-4);
    u["selfsup_auc"] = round_to(w.auc, 1e-4);
    c["unseen_people"] = u;
  }
  return c;
}

}  // namespace

TuneResult tune_dataset(const TuneRequest& req) {
  std::ostream null_log(nullptr);
  std::ostream& log = req.log ? *req.log : null_log;
  const DatasetManifest manifest = read_dataset_manifest(req.dataset);
  const std::string preset = manifest.preset.empty() ? "csrd2" : manifest.preset;
  std::optional<DatasetManifest> mv_manifest;
  if (!req.multiview_dataset.empty()) {
    if (!req.reid) throw InputError("command line", "--multiview-dataset", "needs --reid");
    mv_manifest = read_dataset_manifest(req.multiview_dataset);
    if (mv_manifest->num_views <= 2)
      throw InputError(req.multiview_dataset, "num_views", "expected more than two views");
  }
  const LocoNet loconet = LocoNet::load(req.loconet.empty() ? default_loconet_path(preset)
                                                            : std::filesystem::path(req.loconet));
  const DetectionSet dets = read_detections(req.detections);
  // Ground truth for scoring only: the methods below never see it.
  const DetectionIdSet ids = read_detection_ids(default_detection_ids_path(req.detections));
  const auto frames = frame_inputs(req.dataset, manifest, dets, "train", true);
  if (frames.empty()) throw InputError(req.dataset, "split", "no train frames with detections");
  std::shared_ptr<const ReidNetwork> network;
  if (req.cnn)
    network = std::make_shared<const ReidNetwork>(
        ReidNetwork::load(req.cnn_network.empty() ? default_reid_network_path(preset)
                                                  : std::filesystem::path(req.cnn_network)));
  const std::vector<std::vector<ViewFeatures>> features =
      frame_features(frames, loconet, network.get());
  // models[f]: the appearance models frame f is scored with (one per frame, so the
  // re-id metric can be cross-fitted: each frame sees a metric fitted without it).
  using FrameModels = std::vector<const TunedParams*>;
  auto same_for_all = [&](const TunedParams& t) { return FrameModels(frames.size(), &t); };
  auto score = [&](const MethodSpec& m, const FrameModels& models,
                   std::vector<FrameRegistration>* regs) {
    return association_f1(frames, features, ids, m, models, regs);
  };
  TunedParams tuned;
  Json prov;
  if (!req.from.empty()) {
    tuned = read_tuned_params(req.from);
    const Json from = read_json_file(req.from);
    if (from.contains("provenance")) prov = from["provenance"];
    prov["from"] = std::filesystem::path(req.from).filename().string();
  }
  auto grid = [&](AppearanceMode mode, const FrameModels& models) {
    double best = -1;
    TunedParams out = tuned;
    for (double angle : {30.0, 60.0, 90.0, 180.0})
      for (int k = 0; k <= 19; ++k) {
        TunedParams t = tuned;
        t.min_similarity = 0.05 * k;
        t.max_angle_deg = angle;
        MethodSpec m = method_spec("bevsee-noselfsup", t);
        m.appearance = mode;
        const double f1 = score(m, models, nullptr);
        if (f1 > best + 1e-12)
          best = f1, out.min_similarity = t.min_similarity, out.max_angle_deg = angle;
      }
    log << "  best train F1 " << best << " at min_similarity " << out.min_similarity
        << ", max_angle " << out.max_angle_deg << "\n";
    return std::make_pair(out, best);
  };
  log << "csrd tune: " << frames.size() << " train frames\n";
  if (req.from.empty()) {
    log << "  histogram similarity\n";
    const TunedParams no_models;
    auto [base, base_f1] = grid(AppearanceMode::kHistogram, same_for_all(no_models));
    tuned = base;
    prov["dataset"] = manifest.dataset_id;
    prov["detections"] = req.detections;
    prov["split"] = "train";
    prov["criterion"] = "association F1 (mean over frames), grid over min_similarity x max_angle";
    prov["histogram_train_f1"] = base_f1;
  }
  if (req.selfsup) {
    std::vector<FrameRegistration> regs;
    score(method_spec("bevsee-noselfsup", tuned), same_for_all(tuned), &regs);
    std::vector<SelfSupervisionFrame> ss;
    for (size_t f = 0; f < frames.size(); ++f) ss.push_back({features[f], regs[f]});
    // The number of epochs is a hyper-parameter chosen on the train split like the
    // gates: trained to convergence the per-bin weights collapse onto a few bins and
    // lose to the untrained histograms; stopped early they beat them.
    TunedParams models;
    std::pair<TunedParams, double> gates;
    const EpochChoice best = choose_epochs(
        [&](int epochs, double* loss) {
          SelfSupervisionOptions options;
          options.epochs = epochs;
          models = TunedParams();
          models.selfsup_weights = train_selfsup_weights(ss, options, loss);
          log << "  self-supervised weights, " << epochs << " epochs: pseudo-similarity L2 loss "
              << *loss << "\n";
          gates = grid(AppearanceMode::kSelfSupervised, same_for_all(models));
          return gates.second;
        },
        [&](int) {
          tuned.selfsup_min_similarity = gates.first.min_similarity;
          tuned.selfsup_max_angle_deg = gates.first.max_angle_deg;
          tuned.selfsup_weights = models.selfsup_weights;
        });
    log << "  self-supervised weights: " << best.epochs << " epochs chosen\n";
    prov["selfsup_epochs"] = best.epochs;
    prov["selfsup_epochs_selection"] = "train F1 over " + epoch_choices_text() + " epochs";
    prov["selfsup_train_f1"] = best.f1;
    prov["selfsup_loss"] = best.loss;
  }
  if (req.reid) {
    // Supervised by the sidecar's identities of the train split, as a re-id network is
    // by its training set's; the methods see only the fitted metric.
    std::vector<size_t> labelled_frame;  // index into frames
    const std::vector<LabelledFrame> labelled =
        labelled_frames(frames, features, ids, &labelled_frame);
    // Thresholds are chosen with out-of-fold similarities (5 folds by frame index), as
    // the metric fitted on all train frames would look better on them than on test.
    constexpr int kFolds = 5;
    std::vector<TunedParams> fold_models(kFolds);
    for (int k = 0; k < kFolds; ++k) {
      std::vector<LabelledFrame> others;
      for (size_t f = 0; f < labelled.size(); ++f)
        if (static_cast<int>(labelled_frame[f] % kFolds) != k) others.push_back(labelled[f]);
      fold_models[k].reid_metric = fit_appearance_metric(others, {});
    }
    FrameModels out_of_fold(frames.size());
    for (size_t f = 0; f < frames.size(); ++f) out_of_fold[f] = &fold_models[f % kFolds];
    AppearanceMetricReport rep;
    TunedParams models;
    models.reid_metric = fit_appearance_metric(labelled, {}, &rep);
    log << "  re-id metric (XQDA): " << rep.train_frames << " frames, " << rep.positive_pairs
        << " same / " << rep.negative_pairs << " different pairs; chose " << rep.chosen_dims
        << " dims, ridge " << rep.chosen_ridge << " on the last 20% of the frames: rank-1 "
        << rep.validation_rank1 << " (histogram " << rep.validation_rank1_histogram << "), AUC "
        << rep.validation_auc << " (histogram " << rep.validation_auc_histogram << ")\n";
    // A frame without two views with appearance needs no metric; any fold's will do.
    auto [rp, reid_f1] = grid(AppearanceMode::kLearnedMetric, out_of_fold);
    tuned.reid_min_similarity = rp.min_similarity;
    tuned.reid_max_angle_deg = rp.max_angle_deg;
    tuned.reid_metric = models.reid_metric;
    // csrd-reid's own gates, on the same out-of-fold similarities (the angle gate is
    // the one just chosen).
    double rigid_f1 = -1;
    {
      double& best = rigid_f1;
      for (double gate : {0.0, 0.05, 0.1, 0.2, 0.3})
        for (int k = 0; k <= 12; ++k) {
          TunedParams t = tuned;
          t.reid_rigid_min_similarity = 0.05 * k;
          t.reid_rigid_consensus_min_similarity = gate;
          const double f1 = score(method_spec("csrd-reid", t), out_of_fold, nullptr);
          if (f1 > best + 1e-12)
            best = f1, tuned.reid_rigid_min_similarity = t.reid_rigid_min_similarity,
            tuned.reid_rigid_consensus_min_similarity = gate;
        }
      // Then the matching order, with the gates fixed (the poses do not depend on it).
      for (double weight : {0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0}) {
        TunedParams t = tuned;
        t.reid_rigid_match_similarity_weight_m = weight;
        const double f1 = score(method_spec("csrd-reid", t), out_of_fold, nullptr);
        if (f1 > best + 1e-12) best = f1, tuned.reid_rigid_match_similarity_weight_m = weight;
      }
      log << "  csrd-reid: best train F1 " << best << " at min_similarity "
          << tuned.reid_rigid_min_similarity << ", consensus gate "
          << tuned.reid_rigid_consensus_min_similarity << ", matching weight "
          << tuned.reid_rigid_match_similarity_weight_m << " m\n";
    }
    Json r;
    r["method"] = "XQDA over the HSV part histograms, supervised by the train split's ids";
    r["train_frames"] = rep.train_frames;
    r["positive_pairs"] = rep.positive_pairs;
    r["negative_pairs"] = rep.negative_pairs;
    r["selection"] = "subspace dims x ridge by rank-1 on the last 20% of the train frames";
    r["chosen_dims"] = rep.chosen_dims;
    r["chosen_ridge"] = rep.chosen_ridge;
    r["validation_rank1"] = round_to(rep.validation_rank1, 1e-4);
    r["validation_rank1_histogram"] = round_to(rep.validation_rank1_histogram, 1e-4);
    r["validation_auc"] = round_to(rep.validation_auc, 1e-4);
    r["validation_auc_histogram"] = round_to(rep.validation_auc_histogram, 1e-4);
    r["threshold_selection"] = "out-of-fold similarities, 5 folds by frame index";
    r["train_f1_out_of_fold"] = reid_f1;
    r["rigid_train_f1_out_of_fold"] = rigid_f1;
    if (!req.multiview_dataset.empty()) {
      // csrd2's train split has two views only; the > 2-view gate needs its own frames.
      const DatasetManifest& mv = *mv_manifest;
      const std::filesystem::path mv_dets_path =
          req.multiview_detections.empty()
              ? std::filesystem::path(req.multiview_dataset) / "detections.jsonl"
              : std::filesystem::path(req.multiview_detections);
      const DetectionSet mv_dets = read_detections(mv_dets_path);
      const DetectionIdSet mv_ids = read_detection_ids(default_detection_ids_path(mv_dets_path));
      const auto mv_frames = frame_inputs(req.multiview_dataset, mv, mv_dets, Split::all(), true);
      if (mv_frames.empty())
        throw InputError(req.multiview_dataset, "frames", "no frames with detections");
      std::vector<std::vector<ViewFeatures>> mv_features;
      for (const auto& f : mv_frames) mv_features.push_back(extract_features(f, loconet));
      double best = -1;
      for (int k = 1; k <= 16; ++k) {
        TunedParams t = tuned;
        t.reid_rigid_multiview_min_similarity = 0.05 * k;
        const double f1 =
            association_f1(mv_frames, mv_features, mv_ids, method_spec("csrd-reid", t),
                           FrameModels(mv_frames.size(), &t), nullptr);
        if (f1 > best + 1e-12)
          best = f1,
          tuned.reid_rigid_multiview_min_similarity = t.reid_rigid_multiview_min_similarity;
      }
      log << "  csrd-reid, " << mv_frames.size() << " frames of " << mv.dataset_id << ": best F1 "
          << best << " at multi-view gate " << tuned.reid_rigid_multiview_min_similarity << "\n";
      r["multiview_dataset"] = mv.dataset_id;
      r["multiview_frames"] = static_cast<int>(mv_frames.size());
      r["multiview_f1"] = best;
    }
    // Re-id on people the metric never saw, as a re-id benchmark's test set: reported,
    // never used to choose anything.
    const auto held = heldout_set(req, manifest);
    const std::vector<FrameInputs>& heldout_frames = held->frames;
    const std::filesystem::path& heldout_root = held->root;
    const auto& heldout_manifest = held->manifest;
    const auto& heldout_ids = held->ids;
    if (heldout_frames.empty()) {
      if (!req.heldout_dataset.empty())
        throw InputError(req.heldout_dataset, "frames", "no frames with detections");
      log << "  re-id on unseen people: not measured (the dataset has no test-split "
             "frames with detections; see --heldout-dataset)\n";
    } else {
      const auto heldout_features = frame_features(heldout_frames, loconet, nullptr);
      const std::vector<LabelledFrame> heldout =
          labelled_frames(heldout_frames, heldout_features, *heldout_ids);
      const AppearanceMetric& metric = tuned.reid_metric;
      const RetrievalScore s = retrieval_score(heldout, [&](const VecX& x, const VecX& y) {
        return metric.similarity(metric.embed(x), metric.embed(y));
      });
      const RetrievalScore h = retrieval_score(heldout, appearance_similarity);
      // Identities are draws of the dataset seed: another seed's are other people.
      int shared = 0;
      if (heldout_manifest->seed == manifest.seed) {
        const std::set<int> seen = frame_identities(req.dataset, frames);
        for (int id : frame_identities(heldout_root, heldout_frames)) shared += seen.count(id);
      }
      log << "  re-id on unseen people (" << heldout.size() << " frames of "
          << heldout_manifest->dataset_id << ", " << shared
          << " identities also in the train frames): rank-1 " << s.rank1 << " (histogram "
          << h.rank1 << "), AUC " << s.auc << " (histogram " << h.auc << ")\n";
      Json u;
      u["dataset"] = heldout_manifest->dataset_id;
      u["frames"] = static_cast<int>(heldout.size());
      u["queries"] = s.queries;
      u["identities_in_train_frames"] = shared;
      u["rank1"] = round_to(s.rank1, 1e-4);
      u["rank1_histogram"] = round_to(h.rank1, 1e-4);
      u["auc"] = round_to(s.auc, 1e-4);
      u["auc_histogram"] = round_to(h.auc, 1e-4);
      r["unseen_people"] = u;
    }
    prov["reid"] = r;
  }
  if (req.cnn)
    prov["cnn"] = tune_cnn(req, log, manifest, frames, features, ids, loconet, network, tuned);
  // The -facing methods use their bases' gates: nothing here is chosen with the network.
  if (!req.facing_network.empty())
    tuned.facing_network =
        std::make_shared<const FacingNetwork>(FacingNetwork::load(req.facing_network));
  return {std::move(tuned), std::move(prov), preset};
}

}  // namespace csrd
