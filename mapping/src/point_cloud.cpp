#include "vmcs/mapping/point_cloud.hpp"

#include "vmcs/mapping/input_file.hpp"
#include "vmcs/mapping/scan_set.hpp"

#include "octree_limits.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace vmcs::mapping {

namespace {

[[noreturn]] void fail(const std::string& name, const std::string& what) { throw InputError(name + ": " + what); }

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string extensionOf(const std::string& name) {
  const auto dot = name.find_last_of('.');
  const auto slash = name.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return lower(name.substr(dot + 1));
}

/// Reads lines one by one from a byte buffer, tracking the line number (1-based).
class Lines {
 public:
  explicit Lines(const std::string& b) : b_(b) {}
  bool next(std::string_view& line) {
    if (pos_ >= b_.size()) return false;
    const auto nl = b_.find('\n', pos_);
    const std::size_t end = nl == std::string::npos ? b_.size() : nl;
    line = std::string_view(b_).substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = nl == std::string::npos ? b_.size() : nl + 1;
    ++number_;
    return true;
  }
  [[nodiscard]] std::size_t offset() const { return pos_; }
  [[nodiscard]] int number() const { return number_; }

 private:
  const std::string& b_;
  std::size_t pos_ = 0;
  int number_ = 0;
};

std::vector<std::string_view> tokens(std::string_view line, bool commas = false) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  auto sep = [&](char c) { return c == ' ' || c == '\t' || (commas && c == ','); };
  while (i < line.size()) {
    while (i < line.size() && sep(line[i])) ++i;
    const std::size_t s = i;
    while (i < line.size() && !sep(line[i])) ++i;
    if (i > s) out.push_back(line.substr(s, i - s));
  }
  return out;
}

bool toDouble(std::string_view t, double& v) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}
bool toCount(std::string_view t, std::uint64_t& v) {
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

std::string clip(std::string_view t) { return t.size() <= 40 ? std::string(t) : std::string(t.substr(0, 40)) + "..."; }

void checkFinite(const std::string& name, const Vec3& p, std::size_t index, const std::string& where) {
  if (!p.allFinite())
    fail(name, "point " + std::to_string(index) + (where.empty() ? "" : " (" + where + ")") + " is [" +
                   formatNumber(p.x()) + ", " + formatNumber(p.y()) + ", " + formatNumber(p.z()) +
                   "]; expected finite coordinates (remove invalid points, e.g. a non-dense cloud's NaNs, first)");
}

/// Point @p index from its three coordinate words, written on line @p line. from_chars reads
/// "nan" and "inf" too, so those reach checkFinite and are refused as such.
Vec3 textPoint(const std::string& name, const std::array<std::string_view, 3>& words, std::size_t index, int line) {
  const std::string at = "line " + std::to_string(line);
  Vec3 p;
  for (int a = 0; a < 3; ++a) {
    const std::string_view w = words[static_cast<std::size_t>(a)];
    if (!toDouble(w, p[a])) fail(name, at + ": expected a number, got '" + clip(w) + "'");
  }
  checkFinite(name, p, index, at);
  return p;
}

/// Scalar types of PLY and PCD, as (size, kind) with kind 'i' signed, 'u' unsigned, 'f' float.
struct Scalar {
  int size = 0;
  char kind = 0;
};

double readScalar(const char* p, Scalar t, bool bigEndian) {
  unsigned char b[8];
  std::memcpy(b, p, static_cast<std::size_t>(t.size));
  if (bigEndian != (std::endian::native == std::endian::big)) std::reverse(b, b + t.size);
  switch (t.kind) {
    case 'f':
      if (t.size == 4) {
        float f;
        std::memcpy(&f, b, 4);
        return f;
      } else {
        double d;
        std::memcpy(&d, b, 8);
        return d;
      }
    case 'i': {
      if (t.size == 1) return static_cast<std::int8_t>(b[0]);
      if (t.size == 2) {
        std::int16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      std::int32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    default: {
      if (t.size == 1) return b[0];
      if (t.size == 2) {
        std::uint16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      std::uint32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
  }
}

std::optional<Scalar> plyType(std::string_view t) {
  static const std::pair<const char*, Scalar> kTypes[] = {
      {"char", {1, 'i'}},  {"int8", {1, 'i'}},    {"uchar", {1, 'u'}},  {"uint8", {1, 'u'}},
      {"short", {2, 'i'}}, {"int16", {2, 'i'}},   {"ushort", {2, 'u'}}, {"uint16", {2, 'u'}},
      {"int", {4, 'i'}},   {"int32", {4, 'i'}},   {"uint", {4, 'u'}},   {"uint32", {4, 'u'}},
      {"float", {4, 'f'}}, {"float32", {4, 'f'}}, {"double", {8, 'f'}}, {"float64", {8, 'f'}}};
  for (const auto& [word, s] : kTypes)
    if (t == word) return s;
  return std::nullopt;
}

/// Where one coordinate sits in a binary row, and as what.
struct Field {
  std::size_t offset = 0;
  Scalar type;
};

/// @p count fixed-size rows of @p stride bytes from @p pos: x, y, z read from @p axes (of what
/// the header calls @p noun: "vertices", "points"), each point checked finite.
std::vector<Vec3> binaryPoints(const std::string& b, const std::string& name, std::size_t pos, std::uint64_t count,
                               std::size_t stride, const std::array<Field, 3>& axes, bool bigEndian, const char* noun) {
  if (count > (b.size() - pos) / std::max<std::size_t>(stride, 1))
    fail(name, "declares " + std::to_string(count) + " " + noun + " of " + std::to_string(stride) +
                   " bytes but holds " + std::to_string(b.size() - pos) + " bytes of data (truncated?)");
  std::vector<Vec3> points(static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const char* row = b.data() + pos + i * stride;
    Vec3 p;
    for (int a = 0; a < 3; ++a) {
      const Field& f = axes[static_cast<std::size_t>(a)];
      p[a] = readScalar(row + f.offset, f.type, bigEndian);
    }
    checkFinite(name, p, i, "");
    points[i] = p;
  }
  return points;
}

struct PlyProperty {
  std::string name;
  Scalar type;
  bool list = false;
  Scalar countType;
};
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> props;
};

PointCloud parsePly(const std::string& b, const std::string& name) {
  Lines lines(b);
  std::string_view line;
  if (!lines.next(line) || line != "ply") fail(name, "line 1: expected 'ply' (the PLY magic word)");
  std::string format;
  std::vector<PlyElement> elements;
  bool ended = false;
  while (lines.next(line)) {
    const auto t = tokens(line);
    const std::string at = "line " + std::to_string(lines.number());
    if (t.empty() || t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "end_header") {
      ended = true;
      break;
    }
    if (t[0] == "format") {
      if (t.size() != 3 || (t[1] != "ascii" && t[1] != "binary_little_endian" && t[1] != "binary_big_endian"))
        fail(name,
             at + ": expected 'format ascii|binary_little_endian|binary_big_endian 1.0', got '" + clip(line) + "'");
      format = std::string(t[1]);
    } else if (t[0] == "element") {
      std::uint64_t n = 0;
      if (t.size() != 3 || !toCount(t[2], n))
        fail(name, at + ": expected 'element NAME COUNT', got '" + clip(line) + "'");
      elements.push_back({std::string(t[1]), n, {}});
    } else if (t[0] == "property") {
      if (elements.empty()) fail(name, at + ": a property before any element");
      PlyProperty p;
      if (t.size() == 5 && t[1] == "list") {
        const auto ct = plyType(t[2]), it = plyType(t[3]);
        if (!ct || !it || ct->kind == 'f') fail(name, at + ": expected 'property list COUNT_TYPE ITEM_TYPE NAME'");
        p = {std::string(t[4]), *it, true, *ct};
      } else if (t.size() == 3) {
        const auto ty = plyType(t[1]);
        if (!ty) fail(name, at + ": unknown property type '" + clip(t[1]) + "'");
        p = {std::string(t[2]), *ty, false, {}};
      } else {
        fail(name, at + ": expected 'property TYPE NAME', got '" + clip(line) + "'");
      }
      elements.back().props.push_back(p);
    } else {
      fail(name, at + ": unknown header keyword '" + clip(t[0]) + "'");
    }
  }
  if (!ended) fail(name, "no 'end_header' line: a truncated or not a PLY file");
  if (format.empty()) fail(name, "no 'format' line in the header");
  const auto vertex =
      std::find_if(elements.begin(), elements.end(), [](const PlyElement& e) { return e.name == "vertex"; });
  if (vertex == elements.end()) fail(name, "no 'element vertex' in the header");
  int ix[3] = {-1, -1, -1};
  for (std::size_t k = 0; k < vertex->props.size(); ++k) {
    const std::string& n = vertex->props[k].name;
    const int axis = n == "x" ? 0 : n == "y" ? 1 : n == "z" ? 2 : -1;
    if (axis >= 0) {
      if (vertex->props[k].list) fail(name, "vertex property " + n + " is a list; expected a scalar");
      ix[axis] = static_cast<int>(k);
    }
  }
  if (ix[0] < 0 || ix[1] < 0 || ix[2] < 0) fail(name, "expected vertex properties x, y and z");
  PointCloud c;
  c.format = "ply " + format;
  std::size_t pos = lines.offset();
  if (format == "ascii") {
    auto skipLines = [&](std::uint64_t n) {
      for (std::uint64_t i = 0; i < n; ++i)
        if (!lines.next(line)) fail(name, "ends before the data its header declares (truncated?)");
    };
    for (auto e = elements.begin(); e != vertex; ++e) skipLines(e->count);
    c.points.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(vertex->count, b.size() / 6 + 1)));
    for (std::uint64_t i = 0; i < vertex->count; ++i) {
      if (!lines.next(line))
        fail(name,
             "ends after " + std::to_string(i) + " of " + std::to_string(vertex->count) + " vertices (truncated?)");
      const auto t = tokens(line);
      if (t.size() < vertex->props.size())
        fail(name, "line " + std::to_string(lines.number()) + ": expected " + std::to_string(vertex->props.size()) +
                       " values, got " + std::to_string(t.size()));
      const auto word = [&](int a) { return t[static_cast<std::size_t>(ix[a])]; };
      c.points.push_back(textPoint(name, {word(0), word(1), word(2)}, i, lines.number()));
    }
    return c;
  }
  const bool big = format == "binary_big_endian";
  auto need = [&](std::size_t n) {
    if (b.size() - pos < n) fail(name, "ends before the data its header declares (truncated?)");
  };
  auto skipElement = [&](const PlyElement& e) {
    for (std::uint64_t i = 0; i < e.count; ++i)
      for (const PlyProperty& p : e.props) {
        if (p.list) {
          need(static_cast<std::size_t>(p.countType.size));
          const double n = readScalar(b.data() + pos, p.countType, big);
          pos += static_cast<std::size_t>(p.countType.size);
          if (!(n >= 0.0)) fail(name, "element " + e.name + ": a negative list length (corrupt?)");
          const auto bytes = static_cast<std::size_t>(n) * static_cast<std::size_t>(p.type.size);
          need(bytes);
          pos += bytes;
        } else {
          need(static_cast<std::size_t>(p.type.size));
          pos += static_cast<std::size_t>(p.type.size);
        }
      }
  };
  for (auto e = elements.begin(); e != vertex; ++e) skipElement(*e);
  for (const PlyProperty& p : vertex->props)
    if (p.list) fail(name, "vertex property " + p.name + " is a list; binary vertices with lists are not supported");
  std::size_t stride = 0;
  std::vector<std::size_t> offs;
  for (const PlyProperty& p : vertex->props) {
    offs.push_back(stride);
    stride += static_cast<std::size_t>(p.type.size);
  }
  std::array<Field, 3> axes;
  for (int a = 0; a < 3; ++a) {
    const auto k = static_cast<std::size_t>(ix[a]);
    axes[static_cast<std::size_t>(a)] = {offs[k], vertex->props[k].type};
  }
  c.points = binaryPoints(b, name, pos, vertex->count, stride, axes, big, "vertices");
  return c;
}

PointCloud parsePcd(const std::string& b, const std::string& name) {
  Lines lines(b);
  std::string_view line;
  std::vector<std::string> fields;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  std::uint64_t points = 0, width = 0, height = 1;
  bool havePoints = false;
  std::string data;
  std::optional<Vec3> viewpoint;
  while (lines.next(line)) {
    const auto t = tokens(line);
    if (t.empty() || t[0].front() == '#') continue;
    const std::string at = "line " + std::to_string(lines.number());
    const std::string key = lower(std::string(t[0]));
    if (key == "version") continue;
    if (key == "fields") {
      for (std::size_t k = 1; k < t.size(); ++k) fields.emplace_back(t[k]);
    } else if (key == "size" || key == "count") {
      auto& v = key == "size" ? sizes : counts;
      for (std::size_t k = 1; k < t.size(); ++k) {
        std::uint64_t n = 0;
        if (!toCount(t[k], n) || n == 0 || n > 1024) fail(name, at + ": expected positive integers after " + key);
        v.push_back(static_cast<int>(n));
      }
    } else if (key == "type") {
      for (std::size_t k = 1; k < t.size(); ++k) {
        if (t[k] != "F" && t[k] != "I" && t[k] != "U")
          fail(name, at + ": expected TYPE F, I or U, got '" + clip(t[k]) + "'");
        types.push_back(t[k][0]);
      }
    } else if (key == "width" || key == "height" || key == "points") {
      std::uint64_t n = 0;
      if (t.size() != 2 || !toCount(t[1], n)) fail(name, at + ": expected '" + key + " N'");
      (key == "width" ? width : key == "height" ? height : points) = n;
      if (key == "points") havePoints = true;
    } else if (key == "viewpoint") {
      double v[7];
      if (t.size() != 8) fail(name, at + ": expected 'VIEWPOINT tx ty tz qw qx qy qz'");
      for (int k = 0; k < 7; ++k)
        if (!toDouble(t[static_cast<std::size_t>(k) + 1], v[k])) fail(name, at + ": expected numbers after VIEWPOINT");
      const Vec3 tr(v[0], v[1], v[2]);
      if (!tr.isZero()) viewpoint = tr;
    } else if (key == "data") {
      if (t.size() != 2) fail(name, at + ": expected 'DATA ascii|binary'");
      data = lower(std::string(t[1]));
      break;
    } else {
      fail(name, at + ": unknown header keyword '" + clip(t[0]) + "'");
    }
  }
  if (data.empty()) fail(name, "no DATA line: a truncated or not a PCD file");
  if (data == "binary_compressed")
    fail(name,
         "DATA binary_compressed is not supported; expected ascii or binary (PCL's pcl_convert_pcd_ascii_binary "
         "converts it)");
  if (data != "ascii" && data != "binary") fail(name, "DATA " + data + ": expected ascii or binary");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (sizes.size() != fields.size() || types.size() != fields.size() || counts.size() != fields.size())
    fail(name, "FIELDS, SIZE, TYPE and COUNT must list the same number of entries (" + std::to_string(fields.size()) +
                   " fields)");
  if (!havePoints) points = width * height;
  int ix[3] = {-1, -1, -1};
  std::size_t stride = 0, tokensPerPoint = 0;
  std::vector<std::size_t> byteOff, tokOff;
  for (std::size_t k = 0; k < fields.size(); ++k) {
    byteOff.push_back(stride);
    tokOff.push_back(tokensPerPoint);
    stride += static_cast<std::size_t>(sizes[k]) * static_cast<std::size_t>(counts[k]);
    tokensPerPoint += static_cast<std::size_t>(counts[k]);
    const int axis = fields[k] == "x" ? 0 : fields[k] == "y" ? 1 : fields[k] == "z" ? 2 : -1;
    if (axis < 0) continue;
    if (types[k] != 'F' || (sizes[k] != 4 && sizes[k] != 8) || counts[k] != 1)
      fail(name, "field " + fields[k] + ": expected TYPE F, SIZE 4 or 8, COUNT 1");
    ix[axis] = static_cast<int>(k);
  }
  if (ix[0] < 0 || ix[1] < 0 || ix[2] < 0) fail(name, "expected FIELDS x, y and z");
  PointCloud c;
  c.format = "pcd " + data;
  c.viewpoint = viewpoint;
  if (data == "ascii") {
    c.points.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(points, b.size() / 6 + 1)));
    for (std::uint64_t i = 0; i < points; ++i) {
      if (!lines.next(line))
        fail(name, "ends after " + std::to_string(i) + " of " + std::to_string(points) + " points (truncated?)");
      const auto t = tokens(line);
      if (t.size() < tokensPerPoint)
        fail(name, "line " + std::to_string(lines.number()) + ": expected " + std::to_string(tokensPerPoint) +
                       " values, got " + std::to_string(t.size()));
      const auto word = [&](int a) { return t[tokOff[static_cast<std::size_t>(ix[a])]]; };
      c.points.push_back(textPoint(name, {word(0), word(1), word(2)}, i, lines.number()));
    }
    return c;
  }
  const std::size_t pos = lines.offset();
  std::array<Field, 3> axes;
  for (int a = 0; a < 3; ++a) {
    const auto k = static_cast<std::size_t>(ix[a]);
    axes[static_cast<std::size_t>(a)] = {byteOff[k], Scalar{sizes[k], 'f'}};
  }
  c.points = binaryPoints(b, name, pos, points, stride, axes, false, "points");
  return c;
}

PointCloud parseXyz(const std::string& b, const std::string& name) {
  Lines lines(b);
  std::string_view line;
  PointCloud c;
  c.format = "xyz";
  while (lines.next(line)) {
    const auto t = tokens(line, true);
    if (t.empty() || t[0].front() == '#') continue;
    if (t.size() < 3)
      fail(name, "line " + std::to_string(lines.number()) + ": expected 'x y z', got '" + clip(line) + "'");
    c.points.push_back(textPoint(name, {t[0], t[1], t[2]}, c.points.size(), lines.number()));
  }
  return c;
}

}  // namespace

PointCloud parsePointCloud(const std::string& bytes, const std::string& name) {
  const std::string ext = extensionOf(name);
  PointCloud c;
  if (ext == "ply")
    c = parsePly(bytes, name);
  else if (ext == "pcd")
    c = parsePcd(bytes, name);
  else if (ext == "xyz" || ext == "txt")
    c = parseXyz(bytes, name);
  else
    fail(name, "expected a point cloud file ending in .ply, .pcd or .xyz");
  if (c.points.empty()) fail(name, "holds no points; expected at least one");
  return c;
}

PointCloud readPointCloud(const std::string& path) {
  return parsePointCloud(readInputFile(path, kMaxPointCloudFileBytes, "a point cloud (.ply, .pcd or .xyz)"), path);
}

std::unique_ptr<octomap::OcTree> cloudToOctree(const PointCloud& cloud, const CloudInsertion& how) {
  octree_limits::checkResolution(how.resolution);
  if (cloud.points.empty()) throw std::invalid_argument("the point cloud holds no points");
  const double reach = octree_limits::reach(how.resolution);
  auto inReach = [&](const Vec3& p) { return p.cwiseAbs().maxCoeff() < reach; };
  for (std::size_t i = 0; i < cloud.points.size(); ++i)
    if (!inReach(cloud.points[i]))
      throw std::invalid_argument("point " + std::to_string(i) + " is " + formatPoint(cloud.points[i]) + ": beyond " +
                                  octree_limits::beyondReach(how.resolution));
  if (how.sensorOrigin && !(how.sensorOrigin->allFinite() && inReach(*how.sensorOrigin)))
    throw std::invalid_argument("--sensor-origin: expected a finite point within ±" + formatNumber(reach) + " m, got " +
                                formatPoint(*how.sensorOrigin));
  if (how.sensorOrigin) {
    // One scan in the map frame: the insertion of scan sets (graph2tree's), with its checks.
    ScanSet one;
    one.scans.emplace_back();
    one.scans.back().points = cloud.points;
    one.scans.back().position = *how.sensorOrigin;
    return scansToOctree(one, how.resolution, how.maxRange);
  }
  auto tree = std::make_unique<octomap::OcTree>(how.resolution);
  auto f = [](const Vec3& p) {
    return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  };
  for (const Vec3& p : cloud.points) tree->updateNode(f(p), true, true);
  tree->updateInnerOccupancy();
  return tree;
}

}  // namespace vmcs::mapping
