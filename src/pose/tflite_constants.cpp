// Constant tensors at load: float32 weights copied out of the file, int parameter tensors read,
// and DENSIFY / DEQUANTIZE of constants evaluated (fold_densify, fold_dequantize).
#include <cstring>
#include <string>

#include "splatrig/core/byte_codec.h"
#include "splatrig/pose/float16.h"
#include "splatrig/pose/sparse_tensor.h"
#include "splatrig/pose/tflite_model.h"
#include "tflite_reader_internal.h"

namespace splatrig::pose::detail {
namespace {

// Reads an index vector of the sparse format (uint8, uint16 or int32 entries) as int32.
bool read_index_vector(fb::SparseIndexVector type, const void* table,
                       std::vector<std::int32_t>& out) {
  out.clear();
  if (table == nullptr) return false;
  switch (type) {
    case fb::SparseIndexVector::Int32Vector: {
      const auto* v = static_cast<const fb::Int32Vector*>(table)->values();
      if (v) out.assign(v->begin(), v->end());
      return v != nullptr;
    }
    case fb::SparseIndexVector::Uint16Vector: {
      const auto* v = static_cast<const fb::Uint16Vector*>(table)->values();
      if (v) out.assign(v->begin(), v->end());
      return v != nullptr;
    }
    case fb::SparseIndexVector::Uint8Vector: {
      const auto* v = static_cast<const fb::Uint8Vector*>(table)->values();
      if (v) out.assign(v->begin(), v->end());
      return v != nullptr;
    }
    default:
      return false;
  }
}

}  // namespace

Status Reader::use_float_input(const std::string& where, int id) {
  Tensor& t = model_out_.tensors[static_cast<std::size_t>(id)];
  const RawTensor& raw = raw_[static_cast<std::size_t>(id)];
  if (!t.is_float) {
    return fail(where + ": input '" + t.name + "' is " + tensor_type_name(raw.type) +
                (t.is_constant ? " (only float32, float16 and sparse float16 weights are supported)"
                               : " (only float32 activations are supported)"));
  }
  if (!t.is_constant || !t.data.empty()) return Status::ok();
  if (raw.sparsity != nullptr) {
    return fail(where + ": input '" + t.name + "' is sparse but not densified by DENSIFY");
  }
  t.data.resize(static_cast<std::size_t>(t.element_count));
  if (!t.data.empty()) std::memcpy(t.data.data(), raw.bytes.data(), t.data.size() * sizeof(float));
  return Status::ok();
}

Status Reader::read_int_constant(const std::string& where, int id, std::vector<int>& values) {
  const Tensor& t = model_out_.tensors[static_cast<std::size_t>(id)];
  const RawTensor& raw = raw_[static_cast<std::size_t>(id)];
  if (!t.is_constant || raw.sparsity != nullptr ||
      (raw.type != kTypeInt32 && raw.type != kTypeInt64)) {
    return fail(where + ": parameter tensor '" + t.name +
                "' must be a dense constant int32 or int64 (dynamic parameters are unsupported)");
  }
  const std::size_t size = tensor_type_size(raw.type);
  values.clear();
  for (std::size_t i = 0; i < raw.bytes.size() / size; ++i) {
    const std::int64_t v =
        size == 4 ? std::int64_t{static_cast<std::int32_t>(load_u32_le(raw.bytes.data() + i * 4))}
                  : static_cast<std::int64_t>(load_u64_le(raw.bytes.data() + i * 8));
    if (v < -kMaxTensorElements || v > kMaxTensorElements) {
      return fail(where + ": parameter value " + std::to_string(v) + " out of range");
    }
    values.push_back(static_cast<int>(v));
  }
  return Status::ok();
}

Status Reader::fold_densify(const std::string& where, int input, int output) {
  const Tensor& in = model_out_.tensors[static_cast<std::size_t>(input)];
  Tensor& out = model_out_.tensors[static_cast<std::size_t>(output)];
  RawTensor& raw_in = raw_[static_cast<std::size_t>(input)];
  RawTensor& raw_out = raw_[static_cast<std::size_t>(output)];
  if (!in.is_constant || raw_in.sparsity == nullptr) {
    return fail(where + ": input '" + in.name + "' is not a constant sparse tensor");
  }
  if (out.is_constant || raw_out.written || out.shape != in.shape || raw_out.type != raw_in.type) {
    return fail(where + ": output '" + out.name + "' does not match its sparse input");
  }
  const fb::SparsityParameters& sp = *raw_in.sparsity;
  Sparsity s;
  if (sp.traversal_order())
    s.traversal_order.assign(sp.traversal_order()->begin(), sp.traversal_order()->end());
  if (sp.block_map()) s.block_map.assign(sp.block_map()->begin(), sp.block_map()->end());
  if (sp.dim_metadata()) {
    for (const fb::DimensionMetadata* dm : *sp.dim_metadata()) {
      SparseLevel level;
      if (dm->format() != 0 && dm->format() != 1) {
        return fail(where + ": unknown sparse dimension format " + std::to_string(dm->format()));
      }
      level.is_sparse = dm->format() == 1;
      level.dense_size = dm->dense_size();
      if (level.is_sparse &&
          (!read_index_vector(dm->array_segments_type(), dm->array_segments(), level.segments) ||
           !read_index_vector(dm->array_indices_type(), dm->array_indices(), level.indices))) {
        return fail(where + ": sparse dimension without segments or indices");
      }
      s.levels.push_back(std::move(level));
    }
  }
  const std::size_t size = tensor_type_size(raw_in.type);
  raw_out.owned.resize(static_cast<std::size_t>(in.element_count) * size);
  if (Status st = densify(in.shape, s, raw_in.bytes, size, raw_out.owned); !st) {
    return fail(where + ": tensor '" + in.name + "': " + st.message());
  }
  raw_out.bytes = raw_out.owned;
  out.is_constant = true;
  return Status::ok();
}

Status Reader::fold_dequantize(const std::string& where, int input, int output) {
  const Tensor& in = model_out_.tensors[static_cast<std::size_t>(input)];
  Tensor& out = model_out_.tensors[static_cast<std::size_t>(output)];
  const RawTensor& raw_in = raw_[static_cast<std::size_t>(input)];
  RawTensor& raw_out = raw_[static_cast<std::size_t>(output)];
  if (!in.is_constant) {
    return fail(where + ": dequantizing the non-constant tensor '" + in.name + "' is unsupported");
  }
  if (raw_in.type != kTypeFloat16 || raw_in.sparsity != nullptr) {
    return fail(where + ": input '" + in.name + "' is " + tensor_type_name(raw_in.type) +
                (raw_in.sparsity ? " sparse" : "") +
                " (only dense float16 weights are supported; int8 quantisation is not)");
  }
  if (out.is_constant || raw_out.written || raw_out.type != kTypeFloat32 ||
      out.element_count != in.element_count) {
    return fail(where + ": output '" + out.name + "' is not a float32 tensor of the input's size");
  }
  out.data.resize(static_cast<std::size_t>(in.element_count));
  for (std::size_t i = 0; i < out.data.size(); ++i) {
    out.data[i] = float16_to_float(load_u16_le(raw_in.bytes.data() + 2 * i));
  }
  out.is_constant = true;
  return Status::ok();
}

}  // namespace splatrig::pose::detail
