// splatrig/pose/network.h — one dispatch point for running a TfliteModel on a backend.
//
// The BlazePose pipeline talks only to Network; create_network() is the single place that picks
// the engine (STYLE.md: one dispatch point for backends). Every backend plans its memory at
// creation; invoke() runs one inference without allocating.
//
//   auto net = create_network(std::make_shared<const TfliteModel>(std::move(*model)),
//                             {.backend = Backend::kXnnpack, .threads = 2});
//   std::ranges::copy(pixels, (*net)->input(0).begin());   // [1,256,256,3] floats
//   (*net)->invoke();
//   std::span<const float> landmarks = (*net)->output(0);  // [1,195]
#pragma once

#include <cstddef>
#include <memory>
#include <span>

#include "splatrig/core/status.h"
#include "splatrig/pose/tflite_model.h"

namespace splatrig::pose {

enum class Backend {
  kReference,  // plain loops (reference_ops.h): slow, the oracle
  kXnnpack,    // XNNPACK + pthreadpool: the fast CPU path
};
const char* backend_name(Backend backend);

struct NetworkOptions {
  Backend backend = Backend::kXnnpack;
  int threads = 0;  // worker threads for backends that use them; 0: hardware concurrency
};

class Network {
 public:
  virtual ~Network() = default;
  virtual Backend backend() const = 0;
  // Runs the graph once on whatever the caller wrote into input(i).
  virtual Status invoke() = 0;

  virtual std::size_t input_count() const = 0;
  virtual std::size_t output_count() const = 0;
  // Graph input i's buffer, [product(input_shape(i))] floats, owned by the network; valid for
  // the network's lifetime.
  virtual std::span<float> input(std::size_t i) = 0;
  // Graph output i after the last invoke(), [product(output_shape(i))] floats.
  virtual std::span<const float> output(std::size_t i) const = 0;
  virtual std::span<const int> input_shape(std::size_t i) const = 0;
  virtual std::span<const int> output_shape(std::size_t i) const = 0;
  virtual const TfliteModel& model() const = 0;
};

// model: required, kept alive by the network; validate()d first (kBadFormat if invalid).
// kBadFormat also when the backend cannot run an op of the model (the message names the op).
Result<std::unique_ptr<Network>> create_network(std::shared_ptr<const TfliteModel> model,
                                                const NetworkOptions& options = {});

}  // namespace splatrig::pose
