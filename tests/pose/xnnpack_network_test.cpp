// The XNNPACK backend against the reference interpreter (the oracle): hand-built one-op graphs
// over the parameters that matter (strides, dilations, SAME/VALID with odd sizes, depth
// multipliers, broadcasts, activations, resize modes, pad, depth-to-space, concatenation on each
// axis, host ops between XNNPACK segments), and MediaPipe's four pose models end to end.
//
// Metric: rel_error(a, ref) = max_i |a_i - ref_i| / max(1, max_i |ref_i|), the largest
// difference relative to the output's scale with an absolute floor of 1 (so near-zero outputs
// are held to 1e-4 absolute, large ones to 1e-4 of their magnitude). Bound: 1e-4.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "pose_test_models.h"
#include "splatrig/pose/network.h"
#include "splatrig/pose/reference_interpreter.h"
#include "splatrig/pose/tflite_model.h"
#include "test_support.h"

namespace splatrig::pose {
namespace {

constexpr double kTolerance = 1e-4;

double rel_error(std::span<const float> a, std::span<const float> ref) {
  if (a.size() != ref.size()) return INFINITY;
  double diff = 0, scale = 1;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i])) return INFINITY;
    diff = std::max(diff, std::abs(double{a[i]} - double{ref[i]}));
    scale = std::max(scale, std::abs(double{ref[i]}));
  }
  return diff / scale;
}

// Builds a TfliteModel in memory (no file): tensors, ops with typed params.
class GraphBuilder {
 public:
  explicit GraphBuilder(std::uint64_t seed = 1) : rng_{seed} {}

  int tensor(std::vector<int> shape) {
    Tensor t;
    t.name = "t" + std::to_string(m_.tensors.size());
    t.element_count = 1;
    for (int d : shape) t.element_count *= d;
    t.shape = std::move(shape);
    m_.tensors.push_back(std::move(t));
    return static_cast<int>(m_.tensors.size() - 1);
  }
  int input(std::vector<int> shape) {
    const int id = tensor(std::move(shape));
    m_.inputs.push_back(id);
    return id;
  }
  // A constant with values uniform in [-scale, scale).
  int constant(std::vector<int> shape, double scale = 1.0) {
    const int id = tensor(std::move(shape));
    Tensor& t = m_.tensors.back();
    t.is_constant = true;
    t.data.resize(static_cast<std::size_t>(t.element_count));
    for (float& v : t.data) v = rng_.f(-scale, scale);
    return id;
  }
  int op(OpKind kind, OpParams params, std::vector<int> inputs, std::vector<int> out_shape) {
    const int out = tensor(std::move(out_shape));
    Operator o;
    o.kind = kind;
    o.params = std::move(params);
    o.inputs = std::move(inputs);
    o.output = out;
    o.source_index = static_cast<int>(m_.operators.size());
    m_.operators.push_back(std::move(o));
    return out;
  }
  std::shared_ptr<const TfliteModel> finish(std::vector<int> outputs) {
    m_.path = "hand-built";
    m_.outputs = std::move(outputs);
    return std::make_shared<const TfliteModel>(m_);
  }

 private:
  TfliteModel m_;
  testing::TestRng rng_;
};

std::vector<int> window_out(std::vector<int> in, int kh, int kw, int sh, int sw, int dh, int dw,
                            Padding padding, int channels) {
  const WindowDim h = compute_window(in[1], kh, sh, dh, padding);
  const WindowDim w = compute_window(in[2], kw, sw, dw, padding);
  return {in[0], h.out, w.out, channels};
}

// Runs the model on both backends with the same random inputs in [lo, hi); returns the worst
// rel_error over the outputs. threads: XNNPACK's.
double compare(const std::shared_ptr<const TfliteModel>& model, int threads = 1, double lo = -2,
               double hi = 2) {
  auto ref = create_network(model, {.backend = Backend::kReference});
  auto xnn = create_network(model, {.backend = Backend::kXnnpack, .threads = threads});
  EXPECT_TRUE(ref) << ref.status().to_string();
  EXPECT_TRUE(xnn) << xnn.status().to_string();
  if (!ref || !xnn) return INFINITY;
  EXPECT_EQ((*xnn)->backend(), Backend::kXnnpack);
  testing::TestRng rng{7};
  for (std::size_t i = 0; i < (*ref)->input_count(); ++i) {
    for (float& v : (*ref)->input(i)) v = rng.f(lo, hi);
    std::ranges::copy((*ref)->input(i), (*xnn)->input(i).begin());
  }
  EXPECT_TRUE((*ref)->invoke());
  EXPECT_TRUE((*xnn)->invoke());
  double worst = 0;
  for (std::size_t i = 0; i < (*ref)->output_count(); ++i) {
    worst = std::max(worst, rel_error((*xnn)->output(i), (*ref)->output(i)));
  }
  return worst;
}

const Activation kActivations[] = {Activation::kNone, Activation::kRelu, Activation::kReluN1To1,
                                   Activation::kRelu6};

TEST(XnnpackNetwork, Conv2dMatchesReference) {
  struct Case {
    std::vector<int> in;
    int co, kh, kw, stride, dilation;
    Padding padding;
    bool bias;
  };
  const Case cases[] = {
      {{1, 7, 9, 3}, 5, 3, 3, 1, 1, Padding::kSame, true},
      {{1, 7, 9, 3}, 5, 3, 3, 2, 1, Padding::kSame, true},   // odd size, stride 2: pad after
      {{1, 8, 8, 4}, 6, 3, 3, 2, 1, Padding::kSame, false},  // even size, stride 2
      {{1, 7, 9, 3}, 4, 3, 3, 2, 1, Padding::kValid, true},
      {{1, 9, 11, 2}, 3, 3, 3, 1, 2, Padding::kSame, true},  // dilated
      {{1, 9, 11, 2}, 3, 3, 3, 1, 2, Padding::kValid, false},
      {{2, 6, 5, 8}, 16, 1, 1, 1, 1, Padding::kValid, true},  // pointwise, batch 2
      {{1, 11, 7, 3}, 4, 5, 3, 2, 1, Padding::kSame, true},   // rectangular kernel
      {{1, 10, 10, 3}, 8, 4, 4, 3, 1, Padding::kSame, true},  // even kernel: odd total padding
  };
  for (const Case& c : cases) {
    for (Activation act : kActivations) {
      GraphBuilder g;
      const int x = g.input(c.in);
      const int w = g.constant({c.co, c.kh, c.kw, c.in[3]});
      const int b = c.bias ? g.constant({c.co}) : -1;
      const Conv2dParams p{c.padding, c.stride, c.stride, c.dilation, c.dilation, act};
      const int y = g.op(OpKind::kConv2d, p, {x, w, b},
                         window_out(c.in, c.kh, c.kw, c.stride, c.stride, c.dilation, c.dilation,
                                    c.padding, c.co));
      EXPECT_LE(compare(g.finish({y})), kTolerance)
          << "in " << shape_string(c.in) << " k " << c.kh << "x" << c.kw << " s" << c.stride
          << " d" << c.dilation << (c.padding == Padding::kSame ? " SAME " : " VALID ")
          << activation_name(act);
    }
  }
}

TEST(XnnpackNetwork, DepthwiseConv2dMatchesReference) {
  struct Case {
    std::vector<int> in;
    int multiplier, kh, kw, stride, dilation;
    Padding padding;
    bool bias;
  };
  const Case cases[] = {
      {{1, 7, 9, 4}, 1, 3, 3, 1, 1, Padding::kSame, true},
      {{1, 7, 9, 4}, 1, 3, 3, 2, 1, Padding::kSame, true},
      {{1, 8, 8, 6}, 1, 5, 5, 2, 1, Padding::kSame, false},
      {{1, 7, 9, 3}, 2, 3, 3, 1, 1, Padding::kSame, true},  // depth multiplier 2
      {{1, 7, 9, 1}, 4, 3, 3, 2, 1, Padding::kValid, true},
      {{1, 9, 11, 5}, 1, 3, 3, 1, 2, Padding::kSame, true},  // dilated
      {{2, 6, 7, 8}, 1, 3, 3, 1, 1, Padding::kValid, true},
  };
  for (const Case& c : cases) {
    for (Activation act : kActivations) {
      GraphBuilder g;
      const int x = g.input(c.in);
      const int channels = c.in[3] * c.multiplier;
      const int w = g.constant({1, c.kh, c.kw, channels});
      const int b = c.bias ? g.constant({channels}) : -1;
      const DepthwiseConv2dParams p{c.padding,  c.stride,     c.stride, c.dilation,
                                    c.dilation, c.multiplier, act};
      const int y = g.op(OpKind::kDepthwiseConv2d, p, {x, w, b},
                         window_out(c.in, c.kh, c.kw, c.stride, c.stride, c.dilation, c.dilation,
                                    c.padding, channels));
      EXPECT_LE(compare(g.finish({y})), kTolerance)
          << "in " << shape_string(c.in) << " m" << c.multiplier << " k" << c.kh << " s"
          << c.stride << " d" << c.dilation << " " << activation_name(act);
    }
  }
}

TEST(XnnpackNetwork, MaxPool2dMatchesReference) {
  struct Case {
    std::vector<int> in;
    int filter, stride;
    Padding padding;
    Activation act;
  };
  const Case cases[] = {
      {{1, 8, 8, 4}, 2, 2, Padding::kValid, Activation::kNone},
      {{1, 7, 9, 4}, 2, 2, Padding::kSame, Activation::kNone},  // odd: a padded last window
      {{1, 7, 9, 3}, 3, 2, Padding::kSame, Activation::kRelu6},
      {{1, 7, 9, 3}, 3, 1, Padding::kSame, Activation::kRelu},
      {{2, 9, 7, 5}, 3, 2, Padding::kValid, Activation::kReluN1To1},
      {{1, 5, 6, 3}, 1, 1, Padding::kValid, Activation::kRelu6},  // 1×1: a host op
      {{1, 5, 6, 3}, 1, 2, Padding::kSame, Activation::kNone},    // 1×1 strided: host op
      {{1, 9, 9, 2}, 2, 3, Padding::kValid, Activation::kNone},   // stride past the window
  };
  for (const Case& c : cases) {
    GraphBuilder g;
    const int x = g.input(c.in);
    const Pool2dParams p{c.padding, c.stride, c.stride, c.filter, c.filter, c.act};
    const int y = g.op(OpKind::kMaxPool2d, p, {x},
                       window_out(c.in, c.filter, c.filter, c.stride, c.stride, 1, 1, c.padding,
                                  c.in[3]));
    EXPECT_LE(compare(g.finish({y})), kTolerance)
        << "in " << shape_string(c.in) << " f" << c.filter << " s" << c.stride;
  }
}

TEST(XnnpackNetwork, AddMatchesReferenceWithBroadcasts) {
  struct Case {
    std::vector<int> a, b;
    bool b_constant;
  };
  const Case cases[] = {
      {{1, 5, 6, 4}, {1, 5, 6, 4}, false}, {{1, 5, 6, 4}, {4}, true},
      {{1, 5, 6, 4}, {1, 1, 6, 1}, false}, {{1, 1, 1, 4}, {1, 5, 6, 1}, false},
      {{2, 3, 4}, {3, 1}, true},           {{1, 195}, {1, 195}, false},
  };
  for (const Case& c : cases) {
    for (Activation act : kActivations) {
      GraphBuilder g;
      const int a = g.input(c.a);
      const int b = c.b_constant ? g.constant(c.b) : g.input(c.b);
      std::vector<int> out(std::max(c.a.size(), c.b.size()), 1);
      for (std::size_t i = 0; i < out.size(); ++i) {
        const int da = i < c.a.size() ? c.a[c.a.size() - 1 - i] : 1;
        const int db = i < c.b.size() ? c.b[c.b.size() - 1 - i] : 1;
        out[out.size() - 1 - i] = std::max(da, db);
      }
      const int y = g.op(OpKind::kAdd, AddParams{act}, {a, b}, out);
      EXPECT_LE(compare(g.finish({y})), kTolerance)
          << shape_string(c.a) << " + " << shape_string(c.b) << " " << activation_name(act);
    }
  }
}

TEST(XnnpackNetwork, LogisticMatchesReferenceOverAWideRange) {
  GraphBuilder g;
  const int x = g.input({1, 16, 16, 8});
  const int y = g.op(OpKind::kLogistic, LogisticParams{}, {x}, {1, 16, 16, 8});
  EXPECT_LE(compare(g.finish({y}), 1, -30, 30), kTolerance);
}

TEST(XnnpackNetwork, DepthToSpaceMatchesReference) {
  for (int block : {2, 3}) {
    GraphBuilder g;
    const int x = g.input({1, 3, 5, 2 * block * block});
    const int y = g.op(OpKind::kDepthToSpace, DepthToSpaceParams{block}, {x},
                       {1, 3 * block, 5 * block, 2});
    EXPECT_EQ(compare(g.finish({y})), 0.0) << "block " << block;  // a permutation: exact
  }
}

TEST(XnnpackNetwork, PadMatchesReference) {
  struct Case {
    std::vector<int> in;
    std::vector<std::array<int, 2>> pads;
  };
  const Case cases[] = {
      {{1, 5, 7, 3}, {{{0, 0}, {1, 2}, {0, 1}, {0, 0}}}},
      {{1, 5, 7, 3}, {{{0, 0}, {0, 0}, {0, 0}, {2, 5}}}},  // channel padding
      {{2, 3, 4}, {{{1, 0}, {0, 2}, {3, 1}}}},
  };
  for (const Case& c : cases) {
    GraphBuilder g;
    const int x = g.input(c.in);
    std::vector<int> out = c.in;
    for (std::size_t d = 0; d < out.size(); ++d) out[d] += c.pads[d][0] + c.pads[d][1];
    const int y = g.op(OpKind::kPad, PadParams{c.pads}, {x}, out);
    EXPECT_EQ(compare(g.finish({y})), 0.0) << shape_string(c.in);
  }
}

TEST(XnnpackNetwork, ReshapeMatchesReference) {
  GraphBuilder g;
  const int x = g.input({1, 4, 6, 2});
  const int w = g.constant({3, 1, 1, 2});
  const int c = g.op(OpKind::kConv2d, Conv2dParams{}, {x, w, -1}, {1, 4, 6, 3});
  const int y = g.op(OpKind::kReshape, ReshapeParams{}, {c}, {1, 72});
  const int z = g.op(OpKind::kReshape, ReshapeParams{}, {x}, {2, 24});  // straight from input
  EXPECT_LE(compare(g.finish({y, z})), kTolerance);
}

TEST(XnnpackNetwork, ResizeBilinearMatchesReferenceInEveryMode) {
  struct Case {
    std::vector<int> in;
    int oh, ow;
  };
  const Case cases[] = {
      {{1, 4, 4, 3}, 8, 8}, {{1, 5, 7, 2}, 11, 13}, {{1, 9, 8, 2}, 4, 5}, {{2, 3, 3, 1}, 3, 6}};
  for (const Case& c : cases) {
    for (const auto& [align, half] : {std::pair{false, true}, std::pair{true, false},
                                     std::pair{false, false}, std::pair{true, true}}) {
      GraphBuilder g;
      const int x = g.input(c.in);
      const int y = g.op(OpKind::kResizeBilinear, ResizeBilinearParams{align, half}, {x},
                         {c.in[0], c.oh, c.ow, c.in[3]});
      EXPECT_LE(compare(g.finish({y})), kTolerance)
          << shape_string(c.in) << " -> " << c.oh << "x" << c.ow << " align_corners " << align
          << " half_pixel " << half;
    }
  }
}

TEST(XnnpackNetwork, ConcatenationOnEachAxis) {
  for (int axis = 0; axis < 4; ++axis) {
    GraphBuilder g;
    std::vector<int> ids, out = {2, 3, 4, 5};
    out[static_cast<std::size_t>(axis)] = 0;
    for (int k = 0; k < 3; ++k) {
      std::vector<int> shape = {2, 3, 4, 5};
      shape[static_cast<std::size_t>(axis)] = k + 1;
      out[static_cast<std::size_t>(axis)] += k + 1;
      ids.push_back(k == 1 ? g.constant(shape) : g.input(shape));  // one constant operand
    }
    const int y = g.op(OpKind::kConcatenation, ConcatenationParams{axis, Activation::kRelu6},
                       ids, out);
    EXPECT_EQ(compare(g.finish({y})), 0.0) << "axis " << axis;
  }
}

// conv → concat(conv, input) → conv → concat → outputs: XNNPACK segments with host ops
// between them, tensors crossing the cuts, and an intermediate that is also a graph output.
std::shared_ptr<const TfliteModel> segmented_graph() {
  GraphBuilder g(3);
  const int x = g.input({1, 12, 10, 4});
  const int a = g.op(OpKind::kConv2d, Conv2dParams{Padding::kSame, 1, 1, 1, 1, Activation::kRelu6},
                     {x, g.constant({6, 3, 3, 4}), g.constant({6})}, {1, 12, 10, 6});
  const int cat = g.op(OpKind::kConcatenation, ConcatenationParams{3, Activation::kNone}, {a, x},
                       {1, 12, 10, 10});
  const int d = g.op(OpKind::kDepthwiseConv2d,
                     DepthwiseConv2dParams{Padding::kSame, 2, 2, 1, 1, 1, Activation::kNone},
                     {cat, g.constant({1, 3, 3, 10}), g.constant({10})}, {1, 6, 5, 10});
  const int pooled = g.op(OpKind::kMaxPool2d,
                          Pool2dParams{Padding::kSame, 2, 2, 2, 2, Activation::kNone}, {a},
                          {1, 6, 5, 6});
  const int sum = g.op(OpKind::kAdd, AddParams{Activation::kRelu}, {d, g.constant({10})},
                       {1, 6, 5, 10});
  const int up = g.op(OpKind::kResizeBilinear, ResizeBilinearParams{false, true}, {sum},
                      {1, 12, 10, 10});
  const int sig = g.op(OpKind::kLogistic, LogisticParams{}, {up}, {1, 12, 10, 10});
  const int flat1 = g.op(OpKind::kReshape, ReshapeParams{}, {sig}, {1, 1200});
  const int flat2 = g.op(OpKind::kReshape, ReshapeParams{}, {pooled}, {1, 180});
  const int out = g.op(OpKind::kConcatenation, ConcatenationParams{1, Activation::kNone},
                       {flat1, flat2}, {1, 1380});
  return g.finish({out, a, sum});
}

TEST(XnnpackNetwork, HostOpsBetweenSegmentsMatchReference) {
  EXPECT_LE(compare(segmented_graph()), kTolerance);
  EXPECT_LE(compare(segmented_graph(), 2), kTolerance);
}

std::vector<float> run_once(Network& net, std::uint64_t seed) {
  testing::TestRng rng{seed};
  for (std::size_t i = 0; i < net.input_count(); ++i) {
    for (float& v : net.input(i)) v = rng.f(-1, 1);
  }
  EXPECT_TRUE(net.invoke());
  std::vector<float> all;
  for (std::size_t i = 0; i < net.output_count(); ++i) {
    all.insert(all.end(), net.output(i).begin(), net.output(i).end());
  }
  return all;
}

bool bytes_equal(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(XnnpackNetwork, RepeatedInvokeAndThreadCountsGiveIdenticalBytes) {
  const auto model = segmented_graph();
  auto one = create_network(model, {.backend = Backend::kXnnpack, .threads = 1});
  auto two = create_network(model, {.backend = Backend::kXnnpack, .threads = 2});
  ASSERT_TRUE(one && two);
  const auto first = run_once(**one, 11);
  const auto other = run_once(**one, 12);  // different input in between
  EXPECT_FALSE(bytes_equal(first, other));
  EXPECT_TRUE(bytes_equal(run_once(**one, 11), first));
  EXPECT_TRUE(bytes_equal(run_once(**two, 11), first));
  EXPECT_TRUE(bytes_equal(run_once(**two, 11), first));
}

TEST(XnnpackNetwork, BuffersAreStableAndInputsUntouched) {
  const auto model = segmented_graph();
  auto net = create_network(model, {.backend = Backend::kXnnpack, .threads = 2});
  ASSERT_TRUE(net);
  const float* out0 = (*net)->output(0).data();
  const auto in = (*net)->input(0);
  std::ranges::fill(in, 0.25f);
  ASSERT_TRUE((*net)->invoke());
  ASSERT_TRUE((*net)->invoke());
  EXPECT_EQ((*net)->output(0).data(), out0);
  EXPECT_TRUE(std::ranges::all_of(in, [](float v) { return v == 0.25f; }));
  EXPECT_EQ((*net)->output(0).size(), 1380u);
  EXPECT_EQ((*net)->output_shape(1)[3], 6);
}

TEST(XnnpackNetwork, AnOpXnnpackCannotRunIsNamed) {
  // DEPTH_TO_SPACE with block size 1 is valid TFLite (an identity) but XNNPACK rejects it.
  GraphBuilder g;
  const int x = g.input({1, 5, 5, 2});
  const int w = g.constant({2, 1, 1, 2});
  const int c = g.op(OpKind::kConv2d, Conv2dParams{}, {x, w, -1}, {1, 5, 5, 2});
  const int y = g.op(OpKind::kDepthToSpace, DepthToSpaceParams{1}, {c}, {1, 5, 5, 2});
  const auto model = g.finish({y});
  ASSERT_TRUE(create_network(model, {.backend = Backend::kReference}));
  auto net = create_network(model, {.backend = Backend::kXnnpack});
  ASSERT_FALSE(net);
  EXPECT_EQ(net.status().code(), ErrorCode::kBadFormat);
  EXPECT_NE(net.status().message().find("DEPTH_TO_SPACE (operator 1)"), std::string::npos)
      << net.status().to_string();
  EXPECT_EQ(net.status().file(), "hand-built");
}

TEST(XnnpackNetwork, AnOutputNobodyReadsStillRuns) {
  // XNNPACK plans no memory for a value with no consumer that is not external.
  GraphBuilder g;
  const int x = g.input({1, 4, 4, 3});
  g.op(OpKind::kLogistic, LogisticParams{}, {x}, {1, 4, 4, 3});  // read by nobody
  const int y = g.op(OpKind::kReshape, ReshapeParams{}, {x}, {48});
  EXPECT_EQ(compare(g.finish({y})), 0.0);
}

TEST(XnnpackNetwork, RejectsAnInvalidModel) {
  GraphBuilder g;
  const int x = g.input({1, 4, 4, 2});
  const int y = g.op(OpKind::kLogistic, LogisticParams{}, {x}, {1, 4, 4, 3});  // wrong shape
  auto net = create_network(g.finish({y}), {.backend = Backend::kXnnpack});
  ASSERT_FALSE(net);
  EXPECT_EQ(net.status().code(), ErrorCode::kBadFormat);
  EXPECT_FALSE(create_network(nullptr, {.backend = Backend::kXnnpack}));
}

// --- MediaPipe's models ------------------------------------------------------------------

// A fixed smooth image with some texture, in the model's input range ([-1,1] for the detector,
// [0,1] for the landmark models).
void fill_test_image(std::span<float> input, std::span<const int> shape, bool detector) {
  for (int y = 0; y < shape[1]; ++y) {
    for (int x = 0; x < shape[2]; ++x) {
      for (int c = 0; c < 3; ++c) {
        const double v = 0.5 + 0.3 * std::sin(0.07 * x + 0.11 * y + 2.0 * c) +
                         0.2 * std::cos(0.23 * x * (c + 1) - 0.05 * y);
        input[(static_cast<std::size_t>(y) * shape[2] + x) * 3 + c] =
            static_cast<float>(detector ? 2 * v - 1 : v);
      }
    }
  }
}

// Every op of the model alone on XNNPACK, fed the reference's own inputs for it: the worst
// rel_error over the ops (each op's error, without what earlier ops passed on).
double worst_isolated_op_error(const std::shared_ptr<const TfliteModel>& model,
                               const ReferenceInterpreter& ref) {
  double worst = 0;
  // One copy of the tensors, re-pointed at each op (the previous op's network is gone by then).
  const auto one = std::make_shared<TfliteModel>(*model);
  for (const Operator& op : model->operators) {
    one->operators = {op};
    one->inputs.clear();
    for (int t : op.inputs) {
      if (t >= 0 && !one->tensors[static_cast<std::size_t>(t)].is_constant &&
          std::ranges::find(one->inputs, t) == one->inputs.end()) {
        one->inputs.push_back(t);
      }
    }
    one->outputs = {op.output};
    auto net = create_network(one, {.backend = Backend::kXnnpack, .threads = 1});
    EXPECT_TRUE(net) << net.status().to_string();
    if (!net) return INFINITY;
    for (std::size_t k = 0; k < (*net)->input_count(); ++k) {
      const auto src = ref.tensor((*net)->model().inputs[k]);
      std::ranges::copy(src, (*net)->input(k).begin());
    }
    EXPECT_TRUE((*net)->invoke());
    const double err = rel_error((*net)->output(0), ref.tensor(op.output));
    EXPECT_LE(err, 2e-5) << op_kind_name(op.kind) << " (operator " << op.source_index << ")";
    worst = std::max(worst, err);
  }
  return worst;
}

// Bounds for whole models (rel_error): 1e-4 for every output but the landmark models'
// segmentation logits ([1,256,256,1], output 2). Those come out of the deepest chain (the
// 256×256 decoder) with a large gain (|logit| up to ~500) and are ill-conditioned at float32
// precision: the reference itself moves by 2.1e-4 (lite) and 2.8e-4 (full) of the logit scale
// when every input value moves by 1 ulp. Each op stays within ~1e-5 of the reference (checked op
// by op for the detector and lite), but rounding differences (XNNPACK's FMA and summation order)
// compound to ~5e-4 there (measured 4.3e-4 to 5.1e-4), so that output is held to 1e-3.
void expect_model_matches_reference(ModelKind kind, const std::string& path, bool per_op) {
  auto loaded = load_tflite_model(path);
  ASSERT_TRUE(loaded) << loaded.status().to_string();
  const auto model = std::make_shared<const TfliteModel>(std::move(*loaded));
  auto ref = ReferenceInterpreter::create(model, {.keep_intermediates = per_op});
  auto xnn1 = create_network(model, {.backend = Backend::kXnnpack, .threads = 1});
  auto xnn2 = create_network(model, {.backend = Backend::kXnnpack, .threads = 2});
  ASSERT_TRUE(ref) << ref.status().to_string();
  ASSERT_TRUE(xnn1) << xnn1.status().to_string();
  ASSERT_TRUE(xnn2) << xnn2.status().to_string();
  const bool detector = kind == ModelKind::kPoseDetection;
  fill_test_image(ref->input(0), ref->input_shape(0), detector);
  std::ranges::copy(ref->input(0), (*xnn1)->input(0).begin());
  std::ranges::copy(ref->input(0), (*xnn2)->input(0).begin());
  ASSERT_TRUE(ref->invoke());
  ASSERT_TRUE((*xnn1)->invoke());
  ASSERT_TRUE((*xnn2)->invoke());
  for (std::size_t i = 0; i < ref->output_count(); ++i) {
    const double err = rel_error((*xnn1)->output(i), ref->output(i));
    const double bound = !detector && i == 2 ? 1e-3 : kTolerance;
    std::printf("%s output %zu %s: rel error %.3g (bound %.0e)\n", model_file_name(kind), i,
                shape_string(ref->output_shape(i)).c_str(), err, bound);
    EXPECT_LE(err, bound) << model_file_name(kind) << " output " << i;
    const auto a = (*xnn1)->output(i), b = (*xnn2)->output(i);
    EXPECT_TRUE(a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size_bytes()) == 0)
        << model_file_name(kind) << " output " << i << " differs between 1 and 2 threads";
  }
  if (per_op) {
    const double worst = worst_isolated_op_error(model, *ref);
    std::printf("%s: worst single-op rel error %.3g over %zu ops\n", model_file_name(kind),
                worst, model->operators.size());
  }
}

TEST(XnnpackNetwork, DetectorMatchesReference) {
  SPLATRIG_SKIP_IF_UNOPTIMISED();
  SPLATRIG_REQUIRE_MODEL(path, ModelKind::kPoseDetection);
  expect_model_matches_reference(ModelKind::kPoseDetection, path, true);
}
TEST(XnnpackNetwork, LandmarkLiteMatchesReference) {
  SPLATRIG_SKIP_IF_UNOPTIMISED();
  SPLATRIG_REQUIRE_MODEL(path, ModelKind::kPoseLandmarkLite);
  expect_model_matches_reference(ModelKind::kPoseLandmarkLite, path, true);
}
TEST(XnnpackNetwork, LandmarkFullMatchesReference) {
  SPLATRIG_SKIP_IF_UNOPTIMISED();
  SPLATRIG_REQUIRE_MODEL(path, ModelKind::kPoseLandmarkFull);
  expect_model_matches_reference(ModelKind::kPoseLandmarkFull, path, false);
}
TEST(XnnpackNetwork, LandmarkHeavyMatchesReference) {
  SPLATRIG_SKIP_IF_UNOPTIMISED();
  if (tiny::sanitized_build()) {
    GTEST_SKIP() << "the heavy model's reference run is too slow under sanitizers (lite and full "
                    "cover the same ops)";
  }
  SPLATRIG_REQUIRE_MODEL(path, ModelKind::kPoseLandmarkHeavy);
  expect_model_matches_reference(ModelKind::kPoseLandmarkHeavy, path, false);
}

}  // namespace
}  // namespace splatrig::pose
