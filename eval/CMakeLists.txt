# csrd_eval: the benchmark's metrics (cameras, subjects, association, CSRD-R similarity),
# the evaluation of a submission, reports, leaderboards and plots.
add_library(csrd_eval
  accuracy_curves.cpp
  bootstrap.cpp
  camera_metrics.cpp
  dataset_statistics.cpp
  detection_statistics.cpp
  ego_truth.cpp
  error_stats.cpp
  evaluate_submission.cpp
  evaluation.cpp
  geometric_similarity.cpp
  leaderboard.cpp
  metric_catalog.cpp
  metrics_report.cpp
  plots.cpp
  subject_metrics.cpp
)
target_link_libraries(csrd_eval PUBLIC csrd_core PRIVATE ${OpenCV_LIBS})
target_include_directories(csrd_eval PRIVATE ${OpenCV_INCLUDE_DIRS})
# Where `csrd leaderboard --board csrd2` finds the committed boards.
target_compile_definitions(csrd_eval PRIVATE
  CSRD_LEADERBOARD_DIR="${CMAKE_CURRENT_SOURCE_DIR}/leaderboards")

