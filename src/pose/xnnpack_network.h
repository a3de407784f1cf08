// Internal: the XNNPACK backend behind create_network() (network.h), and its execution plan.
//
// Debian's XNNPACK (2022) has no concatenate/copy/slice subgraph nodes and rejects some
// degenerate parameters (1×1 pooling, resize with both align_corners and half_pixel_centers).
// Such ops run in our own code ("host ops", with the reference kernels: they only move data).
// The graph is cut into steps: runs of XNNPACK ops, each one XNNPACK subgraph and runtime, and
// host ops between them. Tensors crossing a step boundary (and the graph's inputs and outputs)
// live in buffers the network owns, passed to XNNPACK as external values; everything else is
// XNNPACK's own memory.
#pragma once

#include <memory>
#include <vector>

#include "splatrig/core/status.h"
#include "splatrig/pose/network.h"
#include "splatrig/pose/tflite_model.h"

namespace splatrig::pose {

// True when the op runs in our code rather than in XNNPACK.
bool xnnpack_runs_on_host(const Operator& op);

struct XnnpackStep {
  bool on_xnnpack = true;  // false: a single host op
  std::vector<int> ops;    // indices into TfliteModel::operators, in run order
};

struct XnnpackPlan {
  std::vector<XnnpackStep> steps;
  std::vector<bool> external;  // [tensors] kept in the network's own buffers
};

// A topological order of the ops that keeps XNNPACK ops together: a host op runs only when no
// XNNPACK op is ready (so host ops that feed only outputs, like the detector's concatenations,
// run last and the graph stays one segment). Deterministic for a given model; the model must
// have passed validate().
XnnpackPlan plan_xnnpack(const TfliteModel& model);

// The backend. model: validated by the caller (create_network). threads as NetworkOptions
// (<= 0: hardware concurrency; 1: no pool, XNNPACK runs on the calling thread). One invoke() at
// a time per network; separate networks may run concurrently.
Result<std::unique_ptr<Network>> create_xnnpack_network(std::shared_ptr<const TfliteModel> model,
                                                        int threads);

}  // namespace splatrig::pose
