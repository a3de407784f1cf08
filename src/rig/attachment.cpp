// Attachments: parsing, the bone a joint's Gaussians follow, applying them (attachment.h).
#include "splatrig/rig/attachment.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "splatrig/rig/contact_binding.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::rig {

namespace {

// Built by appending: GCC 12 warns (-Wrestrict, a false positive) on "'" + std::string(s).
std::string quoted(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out.push_back('\'');
  out.append(s);
  out.push_back('\'');
  return out;
}

bool parse_double(std::string_view t, double& v) {
  while (!t.empty() && t.front() == ' ') t.remove_prefix(1);
  while (!t.empty() && t.back() == ' ') t.remove_suffix(1);
  if (t.empty()) return false;
  const std::string s(t);
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

Result<int> parse_joint(std::string_view t, std::string_view spec) {
  int id = -1;
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), id);
  if (ec == std::errc() && p == t.data() + t.size()) {
    if (id < 0 || id >= kRigJointCount)
      return usage_error("--attach " + quoted(spec) + ": joint " + std::string(t) +
                         " is outside 0..40");
    return id;
  }
  if (const std::optional<int> j = joint_from_name(t)) return *j;
  return usage_error("--attach " + quoted(spec) + ": unknown joint " + quoted(t) +
                     " (an id 0..40 or a name such as right_wrist)");
}

bool selects(const Attachment& a, const float* p) {
  switch (a.kind) {
    case Attachment::Kind::kSphere: {
      double d2 = 0;
      for (std::size_t c = 0; c < 3; ++c) d2 += (p[c] - a.sphere[c]) * (p[c] - a.sphere[c]);
      return d2 <= a.sphere[3] * a.sphere[3];
    }
    case Attachment::Kind::kBox:
      for (std::size_t c = 0; c < 3; ++c)
        if (p[c] < a.box[c] || p[c] > a.box[c + 3]) return false;
      return true;
    default:
      return false;
  }
}

}  // namespace

Result<std::vector<std::uint32_t>> parse_attachment_indices(std::string_view text,
                                                            const std::string& source_name) {
  std::vector<std::uint32_t> out;
  int line_no = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos)
      line = line.substr(0, hash);
    std::size_t p = 0;
    while (p < line.size()) {
      const char c = line[p];
      if (c == ' ' || c == '\t' || c == ',' || c == '\r') {
        ++p;
        continue;
      }
      std::size_t q = p;
      while (q < line.size() && line[q] != ' ' && line[q] != '\t' && line[q] != ',' &&
             line[q] != '\r')
        ++q;
      const std::string_view w = line.substr(p, q - p);
      p = q;
      unsigned long long v = 0;
      const auto [at, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
      if (ec != std::errc() || at != w.data() + w.size() || v > 0xFFFFFFFEull)
        return format_error("line " + std::to_string(line_no) + ": " +
                            quoted(w.substr(0, std::min<std::size_t>(w.size(), 40))) +
                            " is not a Gaussian index")
            .with_file(source_name);
      out.push_back(static_cast<std::uint32_t>(v));
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Result<Attachment> parse_attachment(std::string_view spec) {
  const std::size_t colon = spec.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 == spec.size())
    return usage_error("--attach " + quoted(spec) +
                       ": expected SELECTION:JOINT (x,y,z,r or x0,y0,z0,x1,y1,z1 or FILE)");
  Result<int> joint = parse_joint(spec.substr(colon + 1), spec);
  if (!joint) return joint.status();
  const std::string_view sel = spec.substr(0, colon);
  Attachment a;
  a.joint = *joint;
  std::vector<double> v;
  bool numbers = true;
  for (std::size_t start = 0; start <= sel.size();) {
    const std::size_t comma = std::min(sel.find(',', start), sel.size());
    double x = 0;
    if (!parse_double(sel.substr(start, comma - start), x)) {
      numbers = false;
      break;
    }
    v.push_back(x);
    start = comma + 1;
  }
  if (!numbers) {
    a.kind = Attachment::Kind::kIndices;
    a.source = std::string(sel);
    std::ifstream in(a.source, std::ios::binary);
    if (!in) return unreadable_error("cannot open the index file").with_file(a.source);
    std::ostringstream text;
    text << in.rdbuf();
    Result<std::vector<std::uint32_t>> idx = parse_attachment_indices(text.str(), a.source);
    if (!idx) return idx.status();
    a.indices = std::move(*idx);
    return a;
  }
  for (double x : v)
    if (!std::isfinite(x)) return usage_error("--attach " + quoted(spec) + ": not a finite number");
  if (v.size() == 4) {
    if (!(v[3] > 0)) return usage_error("--attach " + quoted(spec) + ": the radius must be > 0");
    a.kind = Attachment::Kind::kSphere;
    std::copy(v.begin(), v.end(), a.sphere.begin());
    return a;
  }
  if (v.size() == 6) {
    a.kind = Attachment::Kind::kBox;
    for (std::size_t c = 0; c < 3; ++c) {
      a.box[c] = std::min(v[c], v[c + 3]);
      a.box[c + 3] = std::max(v[c], v[c + 3]);
      if (!(a.box[c + 3] > a.box[c]))
        return usage_error("--attach " + quoted(spec) + ": the box has no volume");
    }
    return a;
  }
  return usage_error("--attach " + quoted(spec) + ": " + std::to_string(v.size()) +
                     " numbers; a sphere takes 4 (x,y,z,r), a box 6 (x0,y0,z0,x1,y1,z1)");
}

std::string attachment_spec(const Attachment& a, const std::string& index_file) {
  std::string out;
  char buf[64];
  const auto num = [&](double x) {  // the shortest text that reads back as the same double
    const auto end = std::to_chars(buf, buf + sizeof buf, x).ptr;
    if (!out.empty()) out += ",";
    out.append(buf, end);
  };
  switch (a.kind) {
    case Attachment::Kind::kSphere:
      for (double x : a.sphere) num(x);
      break;
    case Attachment::Kind::kBox:
      for (double x : a.box) num(x);
      break;
    default:
      out = index_file.empty() ? a.source : index_file;
      break;
  }
  return out + ":" + joint_name(a.joint);
}

std::vector<std::uint32_t> selected_gaussians(const Attachment& a, const GaussianCloud& cloud) {
  std::vector<std::uint32_t> out;
  if (a.kind == Attachment::Kind::kIndices || a.kind == Attachment::Kind::kDetected) {
    for (const std::uint32_t i : a.indices)
      if (i < cloud.size()) out.push_back(i);
    return out;
  }
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (selects(a, &cloud.pos[3 * i])) out.push_back(static_cast<std::uint32_t>(i));
  return out;
}

int attachment_bone(int joint, BoneSet set) {
  const std::span<const JointPair> bones = bones_of(set);
  const JointTree& tree = joint_tree();
  for (int j = joint; j >= 0; j = tree.parent[static_cast<std::size_t>(j)])
    for (std::size_t k = 0; k < bones.size(); ++k)
      if (bone_carrier(bones[k]) == j) return static_cast<int>(k);
  return -1;
}

Status apply_attachments(std::vector<Attachment>& attachments, const GaussianCloud& cloud,
                         Binding& binding, std::vector<std::uint8_t>& ruled_out) {
  const std::size_t n = cloud.size();
  if (binding.size() != n) return usage_error("attachments: the binding and the cloud differ");
  if (ruled_out.empty()) ruled_out.assign(n, 0);
  if (ruled_out.size() != n) return usage_error("attachments: the ruled-out mask is not [N]");
  std::vector<std::int32_t> owner(n, -1);
  for (std::size_t k = 0; k < attachments.size(); ++k) {
    Attachment& a = attachments[k];
    const int bone = attachment_bone(a.joint, binding.bone_set);
    if (bone < 0)
      return usage_error("--attach: joint " + std::string(joint_name(a.joint)) +
                         " has no bone to follow");
    const std::string label = "--attach " + quoted(attachment_spec(a));
    std::size_t count = 0;
    const auto take = [&](std::size_t i) -> Status {
      if (owner[i] >= 0)
        return usage_error(label + ": overlaps attachment " + std::to_string(owner[i] + 1) +
                           " (both select Gaussian " + std::to_string(i) + ")");
      owner[i] = static_cast<std::int32_t>(k);
      binding.bone[i] = static_cast<std::uint16_t>(bone);
      ruled_out[i] = kRigidBit;
      ++count;
      return Status::ok();
    };
    // An index list as given (an index past N is an error, which selected_gaussians() drops).
    const bool listed =
        a.kind == Attachment::Kind::kIndices || a.kind == Attachment::Kind::kDetected;
    for (const std::uint32_t i : listed ? a.indices : selected_gaussians(a, cloud)) {
      if (i >= n)
        return usage_error(label + ": Gaussian index " + std::to_string(i) +
                           " is not below the avatar's " + std::to_string(n));
      if (Status s = take(i); !s) return s;
    }
    if (count == 0) return usage_error(label + ": selects no Gaussian");
    a.gaussians = count;
  }
  return Status::ok();
}

}  // namespace splatrig::rig
