// The XNNPACK backend: XNNPACK subgraphs built once from the TfliteModel, one runtime per
// segment of the plan (xnnpack_plan.cpp), host ops between them; invoke() allocates nothing.
#include "xnnpack_network.h"

#include <pthreadpool.h>
#include <xnnpack.h>

#include <algorithm>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <variant>

#include "splatrig/pose/reference_ops.h"

namespace splatrig::pose {
namespace {

const char* xnn_status_name(xnn_status s) {
  switch (s) {
    case xnn_status_success: return "success";
    case xnn_status_uninitialized: return "uninitialized";
    case xnn_status_invalid_parameter: return "invalid parameter";
    case xnn_status_invalid_state: return "invalid state";
    case xnn_status_unsupported_parameter: return "unsupported parameter";
    case xnn_status_unsupported_hardware: return "unsupported hardware";
    case xnn_status_out_of_memory: return "out of memory";
  }
  return "unknown status";
}

Status initialize_xnnpack() {
  static std::once_flag once;
  static xnn_status status = xnn_status_uninitialized;
  std::call_once(once, [] { status = xnn_initialize(nullptr); });
  if (status != xnn_status_success) {
    return format_error(std::string("XNNPACK failed to initialise: ") + xnn_status_name(status));
  }
  return Status::ok();
}

// XNN_EXTRA_BYTES in floats: what XNNPACK may read past the end of an input.
constexpr std::size_t kSlackFloats = (XNN_EXTRA_BYTES + sizeof(float) - 1) / sizeof(float);

struct ActivationRange {
  float min, max;
};
ActivationRange activation_range(Activation a) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  switch (a) {
    case Activation::kNone: return {-kInf, kInf};
    case Activation::kRelu: return {0.0f, kInf};
    case Activation::kReluN1To1: return {-1.0f, 1.0f};
    case Activation::kRelu6: return {0.0f, 6.0f};
  }
  return {-kInf, kInf};
}

std::string op_label(const Operator& op) {
  return std::string(op_kind_name(op.kind)) + " (operator " + std::to_string(op.source_index) +
         ")";
}

struct SubgraphDeleter {
  void operator()(xnn_subgraph* s) const { xnn_delete_subgraph(s); }
};
struct RuntimeDeleter {
  void operator()(xnn_runtime* r) const { xnn_delete_runtime(r); }
};
struct PoolDeleter {
  void operator()(pthreadpool* p) const { pthreadpool_destroy(p); }
};
using SubgraphPtr = std::unique_ptr<xnn_subgraph, SubgraphDeleter>;
using RuntimePtr = std::unique_ptr<xnn_runtime, RuntimeDeleter>;
using PoolPtr = std::shared_ptr<pthreadpool>;

// One pool per worker count for the whole process, shared by every network using that count:
// the detector and landmark networks then take turns on the same threads instead of two sets
// of spinning workers competing for the cores. pthreadpool serialises parallel jobs, so sharing
// is safe; a pool lives while some network holds it.
Result<PoolPtr> shared_pool(std::size_t workers) {
  static std::mutex mutex;
  static std::map<std::size_t, std::weak_ptr<pthreadpool>> pools;
  const std::lock_guard lock(mutex);
  if (PoolPtr pool = pools[workers].lock()) return pool;
  PoolPtr pool(pthreadpool_create(workers), PoolDeleter{});
  if (!pool || pthreadpool_get_threads_count(pool.get()) != workers) {
    return format_error("pthreadpool_create(" + std::to_string(workers) + ") failed");
  }
  pools[workers] = pool;
  return pool;
}

// A host op's operands, resolved to the network's buffers at creation.
struct HostOp {
  const Operator* op = nullptr;
  std::vector<ConstTensorView> inputs;
  TensorView output;
};

struct Step {
  RuntimePtr runtime;  // set for an XNNPACK segment
  HostOp host;         // else
};

class XnnpackNetwork final : public Network {
 public:
  Backend backend() const override { return Backend::kXnnpack; }
  Status invoke() override;
  std::size_t input_count() const override { return model_->inputs.size(); }
  std::size_t output_count() const override { return model_->outputs.size(); }
  std::span<float> input(std::size_t i) override { return buffer(model_->inputs.at(i)); }
  std::span<const float> output(std::size_t i) const override {
    return cbuffer(model_->outputs.at(i));
  }
  std::span<const int> input_shape(std::size_t i) const override {
    return model_->tensors[static_cast<std::size_t>(model_->inputs.at(i))].shape;
  }
  std::span<const int> output_shape(std::size_t i) const override {
    return model_->tensors[static_cast<std::size_t>(model_->outputs.at(i))].shape;
  }
  const TfliteModel& model() const override { return *model_; }

  static Result<std::unique_ptr<Network>> create(std::shared_ptr<const TfliteModel> model,
                                                 int threads);

 private:
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

  std::span<float> buffer(int id);
  std::span<const float> cbuffer(int id) const;
  // Builds the subgraph of `ops` and its runtime, set up on the network's buffers. diagnose:
  // every tensor is external and the runtime is not set up (building one op alone, to name the
  // op a failed runtime creation is about).
  Result<RuntimePtr> build_runtime(const std::vector<int>& ops, bool diagnose);
  Status define_op(xnn_subgraph_t subgraph, const Operator& op, std::vector<std::uint32_t>& ids,
                   const std::vector<bool>& external,
                   std::vector<xnn_external_value>& externals);
  Status run_host(HostOp& host);

  std::shared_ptr<const TfliteModel> model_;
  // Declaration order is destruction order reversed: steps (runtimes) go before the pool, and
  // the buffers and constants they point into outlive them.
  std::vector<float> arena_;
  std::vector<std::size_t> offset_;             // [tensors] into arena_, kNone if not external
  // Zero biases for convolutions without one, and padded copies of constants read in place;
  // a deque, so earlier ones never move.
  std::deque<std::vector<float>> owned_constants_;
  PoolPtr pool_;
  std::vector<Step> steps_;
};

std::span<float> XnnpackNetwork::buffer(int id) {
  const Tensor& t = model_->tensors.at(static_cast<std::size_t>(id));
  const std::size_t offset = offset_[static_cast<std::size_t>(id)];
  if (t.is_constant || offset == kNone) return {};
  return {arena_.data() + offset, static_cast<std::size_t>(t.element_count)};
}

std::span<const float> XnnpackNetwork::cbuffer(int id) const {
  const Tensor& t = model_->tensors.at(static_cast<std::size_t>(id));
  if (t.is_constant) return t.data;
  const std::size_t offset = offset_[static_cast<std::size_t>(id)];
  if (offset == kNone) return {};
  return {arena_.data() + offset, static_cast<std::size_t>(t.element_count)};
}

Status XnnpackNetwork::define_op(xnn_subgraph_t subgraph, const Operator& op,
                                 std::vector<std::uint32_t>& ids,
                                 const std::vector<bool>& external,
                                 std::vector<xnn_external_value>& externals) {
  const TfliteModel& m = *model_;
  const std::string label = op_label(op);
  auto fail = [&](const char* what, xnn_status s) {
    return format_error("XNNPACK cannot run " + label + ": " + what + " failed (" +
                        xnn_status_name(s) + ")")
        .with_file(m.path);
  };
  // Convolution weights and biases are packed (copied) when the runtime is created; any other
  // constant is read in place by the kernels, which may read XNN_EXTRA_BYTES past its end: those
  // get a padded copy.
  const bool packs_weights = op.kind == OpKind::kConv2d || op.kind == OpKind::kDepthwiseConv2d;
  // Defines tensor t in the subgraph: a static value for a constant (one per use), an external
  // value for tensors in our buffers, an internal one otherwise (activations once per subgraph).
  auto value = [&](int t, bool is_output, bool packed, std::uint32_t& id) -> xnn_status {
    const auto ti = static_cast<std::size_t>(t);
    if (ids[ti] != XNN_INVALID_VALUE_ID) {
      id = ids[ti];
      return xnn_status_success;
    }
    const Tensor& tensor = m.tensors[ti];
    std::vector<std::size_t> dims(tensor.shape.begin(), tensor.shape.end());
    std::uint32_t flags = 0;
    const void* data = nullptr;
    if (tensor.is_constant) {
      if (packed) {
        data = tensor.data.data();
      } else {
        auto& copy = owned_constants_.emplace_back(tensor.data);
        copy.resize(copy.size() + kSlackFloats, 0.0f);
        data = copy.data();
      }
      return xnn_define_tensor_value(subgraph, xnn_datatype_fp32, dims.size(), dims.data(), data,
                                     XNN_INVALID_VALUE_ID, 0, &id);
    }
    if (external[ti]) {
      flags = is_output ? XNN_VALUE_FLAG_EXTERNAL_OUTPUT : XNN_VALUE_FLAG_EXTERNAL_INPUT;
    }
    const xnn_status s = xnn_define_tensor_value(subgraph, xnn_datatype_fp32, dims.size(),
                                                 dims.data(), data, static_cast<std::uint32_t>(t),
                                                 flags, &id);
    if (s != xnn_status_success) return s;
    ids[ti] = id;
    if (flags != 0) externals.push_back({id, buffer(t).data()});
    return s;
  };

  std::vector<std::uint32_t> in(op.inputs.size(), XNN_INVALID_VALUE_ID);
  for (std::size_t k = 0; k < op.inputs.size(); ++k) {
    if (op.inputs[k] < 0) continue;
    if (xnn_status s = value(op.inputs[k], false, packs_weights && k > 0, in[k]);
        s != xnn_status_success) {
      return fail("xnn_define_tensor_value (input)", s);
    }
  }
  std::uint32_t out = XNN_INVALID_VALUE_ID;
  if (xnn_status s = value(op.output, true, false, out); s != xnn_status_success) {
    return fail("xnn_define_tensor_value (output)", s);
  }
  const auto& in_shape = m.tensors[static_cast<std::size_t>(op.inputs[0])].shape;
  const auto& out_shape = m.tensors[static_cast<std::size_t>(op.output)].shape;
  // A bias for convolutions that have none: zeros, owned by the network.
  auto bias_or_zeros = [&](std::size_t channels) -> xnn_status {
    if (in.size() > 2 && in[2] != XNN_INVALID_VALUE_ID) return xnn_status_success;
    const auto& zeros = owned_constants_.emplace_back(channels, 0.0f);
    const std::size_t dims[1] = {channels};
    in.resize(3);
    return xnn_define_tensor_value(subgraph, xnn_datatype_fp32, 1, dims, zeros.data(),
                                   XNN_INVALID_VALUE_ID, 0, &in[2]);
  };
  auto u32 = [](int v) { return static_cast<std::uint32_t>(v); };

  switch (op.kind) {
    case OpKind::kConv2d: {
      const auto& p = std::get<Conv2dParams>(op.params);
      const auto& f = m.tensors[static_cast<std::size_t>(op.inputs[1])].shape;  // [Co,KH,KW,Ci]
      const WindowDim wy = compute_window(in_shape[1], f[1], p.stride_h, p.dilation_h, p.padding);
      const WindowDim wx = compute_window(in_shape[2], f[2], p.stride_w, p.dilation_w, p.padding);
      const ActivationRange r = activation_range(p.activation);
      if (xnn_status s = bias_or_zeros(static_cast<std::size_t>(f[0])); s != xnn_status_success) {
        return fail("xnn_define_tensor_value (bias)", s);
      }
      const xnn_status s = xnn_define_convolution_2d(
          subgraph, u32(wy.pad_before), u32(wx.pad_after), u32(wy.pad_after), u32(wx.pad_before),
          u32(f[1]), u32(f[2]), u32(p.stride_h), u32(p.stride_w), u32(p.dilation_h),
          u32(p.dilation_w), 1, static_cast<std::size_t>(f[3]), static_cast<std::size_t>(f[0]),
          r.min, r.max, in[0], in[1], in[2], out, 0);
      if (s != xnn_status_success) return fail("xnn_define_convolution_2d", s);
      break;
    }
    case OpKind::kDepthwiseConv2d: {
      const auto& p = std::get<DepthwiseConv2dParams>(op.params);
      const auto& f = m.tensors[static_cast<std::size_t>(op.inputs[1])].shape;  // [1,KH,KW,C*M]
      const WindowDim wy = compute_window(in_shape[1], f[1], p.stride_h, p.dilation_h, p.padding);
      const WindowDim wx = compute_window(in_shape[2], f[2], p.stride_w, p.dilation_w, p.padding);
      const ActivationRange r = activation_range(p.activation);
      if (xnn_status s = bias_or_zeros(static_cast<std::size_t>(f[3])); s != xnn_status_success) {
        return fail("xnn_define_tensor_value (bias)", s);
      }
      const xnn_status s = xnn_define_depthwise_convolution_2d(
          subgraph, u32(wy.pad_before), u32(wx.pad_after), u32(wy.pad_after), u32(wx.pad_before),
          u32(f[1]), u32(f[2]), u32(p.stride_h), u32(p.stride_w), u32(p.dilation_h),
          u32(p.dilation_w), u32(f[3] / in_shape[3]), static_cast<std::size_t>(in_shape[3]),
          r.min, r.max, in[0], in[1], in[2], out, 0);
      if (s != xnn_status_success) return fail("xnn_define_depthwise_convolution_2d", s);
      break;
    }
    case OpKind::kMaxPool2d: {
      const auto& p = std::get<Pool2dParams>(op.params);
      const WindowDim wy = compute_window(in_shape[1], p.filter_h, p.stride_h, 1, p.padding);
      const WindowDim wx = compute_window(in_shape[2], p.filter_w, p.stride_w, 1, p.padding);
      const ActivationRange r = activation_range(p.activation);
      const xnn_status s = xnn_define_max_pooling_2d(
          subgraph, u32(wy.pad_before), u32(wx.pad_after), u32(wy.pad_after), u32(wx.pad_before),
          u32(p.filter_h), u32(p.filter_w), u32(p.stride_h), u32(p.stride_w), 1, 1, r.min, r.max,
          in[0], out, 0);
      if (s != xnn_status_success) return fail("xnn_define_max_pooling_2d", s);
      break;
    }
    case OpKind::kAdd: {
      const ActivationRange r = activation_range(std::get<AddParams>(op.params).activation);
      const xnn_status s = xnn_define_add2(subgraph, r.min, r.max, in[0], in[1], out, 0);
      if (s != xnn_status_success) return fail("xnn_define_add2", s);
      break;
    }
    case OpKind::kDepthToSpace: {
      const auto block = std::get<DepthToSpaceParams>(op.params).block_size;
      const xnn_status s = xnn_define_depth_to_space(subgraph, in[0], out, u32(block), 0);
      if (s != xnn_status_success) return fail("xnn_define_depth_to_space", s);
      break;
    }
    case OpKind::kLogistic: {
      const xnn_status s = xnn_define_sigmoid(subgraph, in[0], out, 0);
      if (s != xnn_status_success) return fail("xnn_define_sigmoid", s);
      break;
    }
    case OpKind::kPad: {
      const auto& p = std::get<PadParams>(op.params);
      std::vector<std::size_t> before, after;
      for (const auto& [b, a] : p.before_after) {
        before.push_back(static_cast<std::size_t>(b));
        after.push_back(static_cast<std::size_t>(a));
      }
      const xnn_status s = xnn_define_static_constant_pad(subgraph, before.data(), after.data(),
                                                          0.0f, in[0], out, 0);
      if (s != xnn_status_success) return fail("xnn_define_static_constant_pad", s);
      break;
    }
    case OpKind::kReshape: {
      const std::vector<std::size_t> shape(out_shape.begin(), out_shape.end());
      const xnn_status s =
          xnn_define_static_reshape(subgraph, shape.size(), shape.data(), in[0], out, 0);
      if (s != xnn_status_success) return fail("xnn_define_static_reshape", s);
      break;
    }
    case OpKind::kResizeBilinear: {
      const auto& p = std::get<ResizeBilinearParams>(op.params);
      // XNNPACK's default sampling is half-pixel centres; LEGACY is TensorFlow's old
      // (dst * scale) sampling.
      const std::uint32_t flags = p.align_corners        ? XNN_FLAG_ALIGN_CORNERS
                                  : p.half_pixel_centers ? 0u
                                                         : XNN_FLAG_TENSORFLOW_LEGACY_MODE;
      const xnn_status s = xnn_define_static_resize_bilinear_2d(
          subgraph, static_cast<std::size_t>(out_shape[1]), static_cast<std::size_t>(out_shape[2]),
          in[0], out, flags);
      if (s != xnn_status_success) return fail("xnn_define_static_resize_bilinear_2d", s);
      break;
    }
    case OpKind::kConcatenation:
      return format_error("XNNPACK cannot run " + label + ": no concatenate node")
          .with_file(m.path);
  }
  return Status::ok();
}

Result<RuntimePtr> XnnpackNetwork::build_runtime(const std::vector<int>& ops, bool diagnose) {
  const TfliteModel& m = *model_;
  std::vector<bool> is_external(offset_.size());
  for (std::size_t t = 0; t < offset_.size(); ++t) {
    is_external[t] = diagnose || offset_[t] != kNone;
  }
  xnn_subgraph_t raw = nullptr;
  if (xnn_status s = xnn_create_subgraph(static_cast<std::uint32_t>(m.tensors.size()), 0, &raw);
      s != xnn_status_success) {
    return format_error(std::string("xnn_create_subgraph failed: ") + xnn_status_name(s))
        .with_file(m.path);
  }
  const SubgraphPtr subgraph(raw);
  std::vector<std::uint32_t> ids(m.tensors.size(), XNN_INVALID_VALUE_ID);
  std::vector<xnn_external_value> externals;
  for (int i : ops) {
    if (Status st = define_op(raw, m.operators[static_cast<std::size_t>(i)], ids, is_external,
                              externals);
        !st) {
      return st;
    }
  }
  xnn_runtime_t runtime = nullptr;
  // YIELD_WORKERS: after the last op the workers sleep instead of spinning, leaving the cores
  // to the rest of the frame's work.
  if (xnn_status s = xnn_create_runtime_v2(raw, pool_.get(), XNN_FLAG_YIELD_WORKERS, &runtime);
      s != xnn_status_success) {
    const std::string what = ops.size() == 1
        ? "XNNPACK cannot run " + op_label(m.operators[static_cast<std::size_t>(ops[0])])
        : "XNNPACK cannot run a segment of " + std::to_string(ops.size()) + " operators";
    return format_error(what + ": xnn_create_runtime_v2 failed (" + xnn_status_name(s) + ")")
        .with_file(m.path);
  }
  RuntimePtr owned(runtime);
  if (diagnose) return owned;
  if (xnn_status s = xnn_setup_runtime(runtime, externals.size(), externals.data());
      s != xnn_status_success) {
    return format_error(std::string("xnn_setup_runtime failed (") + xnn_status_name(s) + ")")
        .with_file(m.path);
  }
  return owned;
}

Result<std::unique_ptr<Network>> XnnpackNetwork::create(std::shared_ptr<const TfliteModel> model,
                                                        int threads) {
  if (Status st = initialize_xnnpack(); !st) return st;
  auto net = std::unique_ptr<XnnpackNetwork>(new XnnpackNetwork());
  net->model_ = std::move(model);
  const TfliteModel& m = *net->model_;
  const XnnpackPlan plan = plan_xnnpack(m);

  // One arena for the external tensors, each followed by the slack XNNPACK may read past the
  // end of its inputs, and starting on a 64-byte boundary (relative to the arena).
  constexpr std::size_t kAlign = 64 / sizeof(float);
  constexpr std::size_t kSlack = kSlackFloats;
  net->offset_.assign(m.tensors.size(), kNone);
  std::size_t total = 0;
  for (std::size_t t = 0; t < m.tensors.size(); ++t) {
    if (!plan.external[t]) continue;
    net->offset_[t] = total;
    total += (static_cast<std::size_t>(m.tensors[t].element_count) + kSlack + kAlign - 1) /
             kAlign * kAlign;
  }
  net->arena_.assign(total, 0.0f);

  const std::size_t workers =
      threads > 0 ? static_cast<std::size_t>(threads)
                  : std::max<std::size_t>(1, std::thread::hardware_concurrency());
  // One thread: no pool, XNNPACK runs on the caller's thread.
  if (workers > 1) {
    auto pool = shared_pool(workers);
    if (!pool) return pool.status();
    net->pool_ = std::move(*pool);
  }

  for (const XnnpackStep& plan_step : plan.steps) {
    Step step;
    if (plan_step.on_xnnpack) {
      auto runtime = net->build_runtime(plan_step.ops, false);
      if (!runtime) {
        // Name the op: the first that cannot run alone.
        for (int i : plan_step.ops) {
          if (auto alone = net->build_runtime({i}, true); !alone) return alone.status();
        }
        return runtime.status();
      }
      step.runtime = std::move(*runtime);
    } else {
      const Operator& op = m.operators[static_cast<std::size_t>(plan_step.ops[0])];
      step.host.op = &op;
      for (int t : op.inputs) {
        step.host.inputs.push_back(
            {net->cbuffer(t), m.tensors[static_cast<std::size_t>(t)].shape});
      }
      step.host.output = {net->buffer(op.output),
                          m.tensors[static_cast<std::size_t>(op.output)].shape};
    }
    net->steps_.push_back(std::move(step));
  }
  return std::unique_ptr<Network>(std::move(net));
}

Status XnnpackNetwork::run_host(HostOp& host) {
  const Operator& op = *host.op;
  switch (op.kind) {
    case OpKind::kConcatenation:
      concatenation(std::get<ConcatenationParams>(op.params), host.inputs, host.output);
      return Status::ok();
    case OpKind::kMaxPool2d:
      max_pool2d(std::get<Pool2dParams>(op.params), host.inputs[0], host.output);
      return Status::ok();
    case OpKind::kResizeBilinear:
      resize_bilinear(std::get<ResizeBilinearParams>(op.params), host.inputs[0], host.output);
      return Status::ok();
    default:
      return format_error(std::string("no host kernel for ") + op_kind_name(op.kind))
          .with_file(model_->path);
  }
}

Status XnnpackNetwork::invoke() {
  for (Step& step : steps_) {
    if (step.runtime) {
      if (xnn_status s = xnn_invoke_runtime(step.runtime.get()); s != xnn_status_success) {
        return format_error(std::string("xnn_invoke_runtime failed (") + xnn_status_name(s) + ")")
            .with_file(model_->path);
      }
    } else if (Status st = run_host(step.host); !st) {
      return st;
    }
  }
  return Status::ok();
}

}  // namespace

Result<std::unique_ptr<Network>> create_xnnpack_network(std::shared_ptr<const TfliteModel> model,
                                                        int threads) {
  return XnnpackNetwork::create(std::move(model), threads);
}

}  // namespace splatrig::pose
