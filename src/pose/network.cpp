// One dispatch point: the backend is chosen here and nowhere else.
#include "splatrig/pose/network.h"

#include <utility>

#include "splatrig/pose/reference_interpreter.h"
#include "xnnpack_network.h"

namespace splatrig::pose {
namespace {

class ReferenceNetwork final : public Network {
 public:
  explicit ReferenceNetwork(ReferenceInterpreter interpreter)
      : interpreter_(std::move(interpreter)) {}
  Backend backend() const override { return Backend::kReference; }
  Status invoke() override { return interpreter_.invoke(); }
  std::size_t input_count() const override { return interpreter_.input_count(); }
  std::size_t output_count() const override { return interpreter_.output_count(); }
  std::span<float> input(std::size_t i) override { return interpreter_.input(i); }
  std::span<const float> output(std::size_t i) const override { return interpreter_.output(i); }
  std::span<const int> input_shape(std::size_t i) const override {
    return interpreter_.input_shape(i);
  }
  std::span<const int> output_shape(std::size_t i) const override {
    return interpreter_.output_shape(i);
  }
  const TfliteModel& model() const override { return interpreter_.model(); }

 private:
  ReferenceInterpreter interpreter_;
};

}  // namespace

const char* backend_name(Backend backend) {
  switch (backend) {
    case Backend::kReference: return "reference";
    case Backend::kXnnpack: return "xnnpack";
  }
  return "unknown";
}

Result<std::unique_ptr<Network>> create_network(std::shared_ptr<const TfliteModel> model,
                                                const NetworkOptions& options) {
  switch (options.backend) {
    case Backend::kReference: {
      auto interpreter = ReferenceInterpreter::create(std::move(model));
      if (!interpreter) return interpreter.status();
      return std::unique_ptr<Network>(new ReferenceNetwork(std::move(*interpreter)));
    }
    case Backend::kXnnpack: {
      if (!model) return usage_error("create_network: no model");
      if (Status st = validate(*model); !st) return st;
      return create_xnnpack_network(std::move(model), options.threads);
    }
  }
  return usage_error("unknown backend");
}

}  // namespace splatrig::pose
