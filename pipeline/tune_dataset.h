// `csrd tune` as a library call: on a dataset's train split, the registration gates
// (grid searches of association F1 against the id sidecar), the self-supervised
// appearance weights (epochs chosen on train F1), the re-id metric with out-of-fold gates
// and csrd-reid's gates, optionally csrd-reid's multi-view gate on a separate tuning
// dataset, and the re-id network's gates and self-supervised weights; re-id on people the
// models never saw is reported, never used to choose. Tuning is where the pipeline may
// read ground truth (the sidecar); the methods it scores see only their features.
#pragma once

#include <ostream>
#include <string>

#include "core/json_io.h"
#include "pipeline/pipeline.h"

namespace csrd {

struct TuneRequest {
  std::string dataset, detections;  // detections' id sidecar beside them
  std::string loconet;              // empty: the preset's shipped weights
  std::string from;                 // start from this parameters file instead of the gate search
  bool selfsup = true;              // train the self-supervised histogram weights
  bool reid = true;                 // fit the re-id metric and csrd-reid's gates
  bool cnn = true;                  // the re-id network's gates and self-supervised weights
  std::string cnn_network;          // empty: the preset's shipped network
  std::string facing_network;       // named in the parameters (the -facing methods); empty: none
  std::string multiview_dataset, multiview_detections;  // csrd-reid's > 2-view gate
  std::string heldout_dataset, heldout_detections;      // unseen people to report re-id on
  std::ostream* log = nullptr;                          // progress lines; none when null
};

struct TuneResult {
  TunedParams tuned;
  Json provenance;  // what each value was chosen on and how, for the parameters file
  std::string preset;
};

// InputErrors name the file or flag at fault (no train frames with detections, a
// multi-view dataset of two views, --multiview-dataset without --reid, ...).
TuneResult tune_dataset(const TuneRequest& request);

}  // namespace csrd
