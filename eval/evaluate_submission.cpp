#include "eval/evaluate_submission.h"

#include "eval/plots.h"

namespace csrd {

SubmissionReport evaluate_submission(const EvalRequest& request) {
  const EvalData data = load_eval_data(request.paths, request.options.split);
  return evaluate_submission(data, request);
}

SubmissionReport evaluate_submission(const EvalData& data, const EvalRequest& request) {
  SubmissionReport out;
  out.result = evaluate(data, request.options);
  out.metrics = metrics_json(out.result, request.report);
  out.files = write_metrics_report(request.out, out.result, request.report);
  if (request.curves) {
    const auto curves = write_accuracy_curves(out.result, request.out);
    out.files.insert(out.files.end(), curves.begin(), curves.end());
  }
  return out;
}

void swap_predictions(EvalData& data, const std::filesystem::path& predictions,
                      const Split& split) {
  data.predictions = read_predictions(predictions);
  data.predictions_file = predictions.string();
  validate_eval_data(data, split);
}

}  // namespace csrd
