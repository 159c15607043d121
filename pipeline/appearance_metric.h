// A learned re-identification metric over the weight-free appearance features: XQDA
// (Liao et al., CVPR 2015, the metric paired with LOMO features). It stands in for the
// paper's ResNet-50 re-id network, which is supervised on a re-id training set
// (Market-1501): ours is supervised on the train split's cross-view pairs, whose identities
// come from the id sidecar (csrd tune). At test time it sees features only.
//
// A subspace W maximises the ratio of between-identity to within-identity variance of
// feature differences (the generalised eigenproblem S_E w = lambda S_I w); in it the
// distance is the log-likelihood ratio of the two Gaussian difference models, which is
// diagonal there: d = sum_k (1/s_I,k - 1/s_E,k) z_k^2 with z = W^T (f_a - f_b). A
// logistic map fitted on the same pairs turns d into a similarity in [0, 1] (0.5 = as
// likely the same person as not, with equal priors).
#pragma once

#include <functional>
#include <vector>

#include "core/json_io.h"
#include "pipeline/mlp.h"

namespace csrd {

struct AppearanceMetric {
  VecX part_mean;              // kAppearanceDims, train means of each part's histogram
  MatX projection;             // kAppearanceDims x k
  VecX weights;                // k, the diagonal metric in the subspace
  double bias = 0, scale = 1;  // similarity = sigmoid(bias - scale * distance)

  bool empty() const { return projection.size() == 0; }
  int dims() const { return static_cast<int>(projection.cols()); }

  // W^T f, with each missing body part (all-zero histogram) replaced by its train mean,
  // so a part one detection lacks adds no evidence either way.
  VecX embed(const VecX& feature) const;
  double distance(const VecX& embedding_a, const VecX& embedding_b) const;
  double similarity(const VecX& embedding_a, const VecX& embedding_b) const;

  Json to_json() const;
  // InputError naming `file` and the field on a malformed or mis-sized metric.
  static AppearanceMetric from_json(const JsonView& v);
};

// One view's detections of a train frame: features and sidecar ids (0 = no subject).
struct LabelledView {
  std::vector<VecX> features;
  std::vector<int> ids;
};
using LabelledFrame = std::vector<LabelledView>;

struct AppearanceMetricOptions {
  std::vector<int> subspace_dims = {16, 24, 32, 48};
  // Ridge added to S_I, as a fraction of its mean eigenvalue.
  std::vector<double> ridges = {0.03, 0.1, 0.3, 1.0};
  // The last share of the frames validates (dims, ridge); the chosen pair is refitted on all.
  double validation_share = 0.2;
};

struct AppearanceMetricReport {
  int train_frames = 0, positive_pairs = 0, negative_pairs = 0;
  int chosen_dims = 0;
  double chosen_ridge = 0;
  double validation_rank1 = 0;            // chosen metric, validation frames
  double validation_rank1_histogram = 0;  // the untrained cosine, same frames
  double validation_auc = 0, validation_auc_histogram = 0;
};

// Cross-view rank-1 (a detection's most similar detection in each other view is its
// true match, over detections that have one) and same/different ROC AUC of a similarity.
struct RetrievalScore {
  double rank1 = 0, auc = 0;
  int queries = 0;
};
RetrievalScore retrieval_score(const std::vector<LabelledFrame>& frames,
                               const std::function<double(const VecX&, const VecX&)>& similarity);

// Deterministic: the same frames give the same metric bit for bit.
AppearanceMetric fit_appearance_metric(const std::vector<LabelledFrame>& frames,
                                       const AppearanceMetricOptions& options,
                                       AppearanceMetricReport* report = nullptr);

}  // namespace csrd
