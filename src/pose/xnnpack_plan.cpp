// The XNNPACK backend's execution plan: which ops run where, in which order, and which tensors
// cross a step boundary.
#include <cstddef>
#include <variant>

#include "xnnpack_network.h"

namespace splatrig::pose {

bool xnnpack_runs_on_host(const Operator& op) {
  switch (op.kind) {
    case OpKind::kConcatenation:
      return true;  // no concatenate node in this XNNPACK
    case OpKind::kMaxPool2d: {
      // XNNPACK rejects 1×1 pooling ("meaningless"): it is a strided copy with a clamp.
      const auto& p = std::get<Pool2dParams>(op.params);
      return p.filter_h == 1 && p.filter_w == 1;
    }
    case OpKind::kResizeBilinear: {
      // XNNPACK's flags are exclusive: half-pixel (default), align corners, or legacy (neither).
      const auto& p = std::get<ResizeBilinearParams>(op.params);
      return p.align_corners && p.half_pixel_centers;
    }
    default:
      return false;
  }
}

XnnpackPlan plan_xnnpack(const TfliteModel& model) {
  const std::size_t n_ops = model.operators.size();
  const std::size_t n_tensors = model.tensors.size();
  // producer[t]: the op writing tensor t, -1 for graph inputs and constants.
  std::vector<int> producer(n_tensors, -1);
  for (std::size_t i = 0; i < n_ops; ++i) {
    producer[static_cast<std::size_t>(model.operators[i].output)] = static_cast<int>(i);
  }
  // Dependencies: an op waits for the producers of its inputs (validate() guarantees they come
  // earlier in the file's order, so the graph is acyclic).
  std::vector<int> waiting(n_ops, 0);
  std::vector<std::vector<int>> dependents(n_ops);
  for (std::size_t i = 0; i < n_ops; ++i) {
    for (int t : model.operators[i].inputs) {
      if (t < 0) continue;
      const int p = producer[static_cast<std::size_t>(t)];
      if (p < 0) continue;
      ++waiting[i];
      dependents[static_cast<std::size_t>(p)].push_back(static_cast<int>(i));
    }
  }
  std::vector<bool> done(n_ops, false);
  auto lowest_ready = [&](bool host) {
    for (std::size_t i = 0; i < n_ops; ++i) {
      if (!done[i] && waiting[i] == 0 && xnnpack_runs_on_host(model.operators[i]) == host) {
        return static_cast<int>(i);
      }
    }
    return -1;
  };
  auto finish = [&](int op) {
    done[static_cast<std::size_t>(op)] = true;
    for (int d : dependents[static_cast<std::size_t>(op)]) --waiting[static_cast<std::size_t>(d)];
  };

  XnnpackPlan plan;
  std::vector<int> step_of(n_ops, -1);
  for (std::size_t scheduled = 0; scheduled < n_ops;) {
    if (int op = lowest_ready(false); op >= 0) {
      if (plan.steps.empty() || !plan.steps.back().on_xnnpack) plan.steps.push_back({true, {}});
      plan.steps.back().ops.push_back(op);
      step_of[static_cast<std::size_t>(op)] = static_cast<int>(plan.steps.size() - 1);
      finish(op);
      ++scheduled;
      continue;
    }
    const int op = lowest_ready(true);
    if (op < 0) break;  // unreachable for a validated model
    plan.steps.push_back({false, {op}});
    step_of[static_cast<std::size_t>(op)] = static_cast<int>(plan.steps.size() - 1);
    finish(op);
    ++scheduled;
  }

  // A tensor is external when the graph exchanges it with the caller, when a host op reads or
  // writes it, or when it is read in a step other than the one that wrote it.
  plan.external.assign(n_tensors, false);
  for (int t : model.inputs) plan.external[static_cast<std::size_t>(t)] = true;
  for (int t : model.outputs) plan.external[static_cast<std::size_t>(t)] = true;
  for (std::size_t i = 0; i < n_ops; ++i) {
    const Operator& op = model.operators[i];
    const bool host = xnnpack_runs_on_host(op);
    if (host) plan.external[static_cast<std::size_t>(op.output)] = true;
    for (int t : op.inputs) {
      if (t < 0 || model.tensors[static_cast<std::size_t>(t)].is_constant) continue;
      const int p = producer[static_cast<std::size_t>(t)];
      if (host || p < 0 || step_of[static_cast<std::size_t>(p)] != step_of[i]) {
        plan.external[static_cast<std::size_t>(t)] = true;
      }
    }
  }
  // An output nobody reads gets no memory from XNNPACK's planner (its setup then asserts):
  // it lives in our buffers too.
  std::vector<bool> read(n_tensors, false);
  for (const Operator& op : model.operators) {
    for (int t : op.inputs) {
      if (t >= 0) read[static_cast<std::size_t>(t)] = true;
    }
  }
  for (const Operator& op : model.operators) {
    if (!read[static_cast<std::size_t>(op.output)]) {
      plan.external[static_cast<std::size_t>(op.output)] = true;
    }
  }
  for (std::size_t t = 0; t < n_tensors; ++t) {
    if (model.tensors[t].is_constant) plan.external[t] = false;
  }
  return plan;
}

}  // namespace splatrig::pose
