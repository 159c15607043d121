// Visible boxes from a rendered id buffer: which annotated people a view shows, the box
// of their visible pixels and the share of their unoccluded silhouette that is visible.
#pragma once

#include "core/annotation.h"
#include "core/camera.h"
#include "generator/embree_scene.h"
#include "generator/renderer.h"

namespace csrd {

// For every annotation of `view`: bbox_visible = box of the subject's id pixels
// (x2/y2 exclusive pixel edges, clipped to bbox_full), visible_fraction = its id pixels /
// the pixels it covers when rendered alone (the pixel-centre rays over its bbox_full
// traced with only its mask bit). Annotations of subjects with no id pixel are removed.
void apply_id_buffer(ViewAnnotation& view, const FrameScene& scene, const PinholeCamera& camera,
                     const RenderedView& rendered);

}  // namespace csrd
