// Power-on self-test of the whole detection pipeline as compiled for this board: a synthetic
// VLP-16 stream (two rotations, Ethernet frames as the GEM delivers them) goes through the real
// Pipeline (net -> sweep -> raster -> detect -> objects -> tracker -> alarm), and the alert of
// the frame with a target is encoded, authenticated and verified by the train-side receiver.
//
// The scene: fence posts at 12 m every 20 degrees across the field of view (frame 0, taken as
// the golden background) and, in the second rotation only, a person-sized target at 6 m just
// left of straight ahead. The checks: frame 0 becomes the background; frame 1 reports exactly
// one object whose pixel box holds every return of the target (told apart from the posts by
// its range), at least as many points as the target returned, a track id, the alarm raised;
// its alert verifies and carries the object.
//
// Besides proving the core works on the target, it runs the deepest call chains the node has,
// so the SVC stack high-water mark main prints afterwards is the pipeline's (`make bench`
// reports it). The Pipeline is the node's own (several MB, static): the check configures it from
// the defaults and leaves it to the node application, which configures it again.
#pragma once

namespace lxg {
class Pipeline;
}

namespace lxg::fw {

class SelfCheck;

void pipeline_self_checks(SelfCheck& checks, Pipeline& pipeline);

}  // namespace lxg::fw
