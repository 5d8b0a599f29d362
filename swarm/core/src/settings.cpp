#include "vmcs/swarm/settings.hpp"
#include "vmcs/swarm/limits.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

namespace vmcs::swarm {

namespace {

/// Shortest text that parses back to exactly @p v (so a written file reproduces a run).
std::string exact(double v) {
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), r.ptr);
}

std::string join(const std::vector<std::string>& words, const char* sep) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : sep) + w;
  return out;
}

std::string pointText(const Vec3& p) {
  // Appended piece by piece: GCC 12 reports a false -Wrestrict on "[" + string (GCC bug 105329).
  std::string out(1, '[');
  out += exact(p.x());
  out += ", ";
  out += exact(p.y());
  out += ", ";
  out += exact(p.z());
  out += ']';
  return out;
}

/// A value as the file wrote it, cut to a readable length (a 300-digit number stays one line).
std::string clipped(const std::string& text) { return mapping::quoteValue(text); }

std::string describeNode(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + clipped(n.Scalar()) + "'";
  if (n.IsSequence()) {
    // A short list of scalars is shown as written: "[1e300, 1e300, 1e300]".
    std::string out;
    for (const auto& item : n) {
      if (!item.IsScalar() || n.size() > 8) return "a list";
      out += (out.empty() ? "" : ", ") + clipped(item.Scalar());
    }
    return "[" + out + "]";
  }
  return "a mapping";
}

}  // namespace

std::string settingTypeName(const Setting& s) {
  switch (s.kind) {
    case SettingKind::Real:
      return "number";
    case SettingKind::Integer:
      return "integer";
    case SettingKind::Boolean:
      return "boolean";
    case SettingKind::Text:
      return "text";
    case SettingKind::Choice:
      return "choice";
    case SettingKind::Point:
      return "[x, y, z]";
    case SettingKind::OptionalPoint:
      return "[x, y, z] or word";
    case SettingKind::OptionalBox:
      return "[[min], [max]] or word";
    case SettingKind::ChoiceList:
      return "list of choices";
    case SettingKind::TextMap:
      return "mapping";
  }
  return "?";
}

namespace {

/// What a value of @p s must be, for messages and the reference.
std::string expected(const Setting& s) {
  switch (s.kind) {
    case SettingKind::Real: {
      std::string e = s.range.expected(false);
      if (!s.word.empty()) e += " or '" + s.word + "'";
      return e;
    }
    case SettingKind::Integer:
      return s.range.expected(true);
    case SettingKind::Boolean:
      return "true or false";
    case SettingKind::Text:
      return s.nullable ? "a text (or ~ for none)" : "a non-empty text";
    case SettingKind::Choice:
      return "one of " + join(s.choices, " or ");
    case SettingKind::Point:
      return "a list of 3 numbers [x, y, z]";
    case SettingKind::OptionalPoint:
      return "'" + s.word + "' or a list of 3 numbers [x, y, z]";
    case SettingKind::OptionalBox:
      return "'" + s.word + "' or two corners [[xmin, ymin, zmin], [xmax, ymax, zmax]] with min < max";
    case SettingKind::ChoiceList:
      return "a list of names from [" + join(s.choices, ", ") + "]" + (s.word.empty() ? "" : " or '" + s.word + "'");
    case SettingKind::TextMap:
      return "a mapping of names to scalar values";
  }
  return "?";
}

/// "line N": where @p n starts in its file (1-based).
std::string lineOf(const YAML::Node& n) { return "line " + std::to_string(n.Mark().line + 1); }

[[noreturn]] void failRead(const std::string& origin, const std::string& key, const std::string& what,
                           const std::string& got) {
  throw mapping::InputError(origin + ": " + key + ": expected " + what + ", got " + got);
}

double readNumber(const YAML::Node& n, const std::string& origin, const std::string& key, const std::string& what) {
  if (!n.IsScalar()) failRead(origin, key, what, describeNode(n));
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    failRead(origin, key, what, describeNode(n));
  }
  if (!std::isfinite(v)) failRead(origin, key, what, describeNode(n));
  return v;
}

Vec3 readPoint(const YAML::Node& n, const Setting& s, const std::string& origin) {
  if (!n.IsSequence() || n.size() != 3) failRead(origin, s.key, expected(s), describeNode(n));
  Vec3 v;
  for (std::size_t k = 0; k < 3; ++k) {
    const std::string field = s.key + "[" + std::to_string(k) + "]";
    v[static_cast<Eigen::Index>(k)] = readNumber(n[k], origin, field, "a finite number");
  }
  return v;
}

void readOne(const YAML::Node& n, const Setting& s, const std::string& origin) {
  const std::string got = describeNode(n);
  std::visit(
      [&](auto&& t) {
        using T = std::decay_t<decltype(t)>;
        if constexpr (std::is_same_v<T, double*>) {
          if (!s.word.empty() && n.IsScalar() && n.Scalar() == s.word) {
            *t = std::numeric_limits<double>::infinity();
            return;
          }
          const double v = readNumber(n, origin, s.key, expected(s));
          if (!s.range.contains(v)) failRead(origin, s.key, expected(s), clipped(n.Scalar()));
          *t = v;
        } else if constexpr (std::is_same_v<T, int*> || std::is_same_v<T, std::uint64_t*>) {
          long long v = 0;
          if (!n.IsScalar() || !parseDecimal(n.Scalar(), v)) failRead(origin, s.key, expected(s), got);
          if (!s.range.contains(static_cast<double>(v))) failRead(origin, s.key, expected(s), clipped(n.Scalar()));
          *t = static_cast<std::remove_pointer_t<T>>(v);
        } else if constexpr (std::is_same_v<T, bool*>) {
          if (!n.IsScalar()) failRead(origin, s.key, expected(s), got);
          try {
            *t = n.as<bool>();
          } catch (const YAML::Exception&) {
            failRead(origin, s.key, expected(s), got);
          }
        } else if constexpr (std::is_same_v<T, std::string*>) {
          if (s.kind == SettingKind::Choice) {
            if (!n.IsScalar() || std::find(s.choices.begin(), s.choices.end(), n.Scalar()) == s.choices.end())
              failRead(origin, s.key, expected(s), got);
            *t = n.Scalar();
          } else if (s.nullable && n.IsNull()) {
            t->clear();
          } else {
            if (!n.IsScalar() || (!s.nullable && n.Scalar().empty())) failRead(origin, s.key, expected(s), got);
            *t = n.Scalar();
          }
        } else if constexpr (std::is_same_v<T, ChoiceBinding>) {
          if (!n.IsScalar() || std::find(s.choices.begin(), s.choices.end(), n.Scalar()) == s.choices.end())
            failRead(origin, s.key, expected(s), got);
          t.set(n.Scalar());
        } else if constexpr (std::is_same_v<T, Vec3*>) {
          const Vec3 v = readPoint(n, s, origin);
          for (int k = 0; k < 3; ++k) {
            if (!s.range.contains(v[k])) failRead(origin, s.key, "components " + s.range.expected(false), got);
          }
          *t = v;
        } else if constexpr (std::is_same_v<T, std::optional<Vec3>*>) {
          if (n.IsScalar() && n.Scalar() == s.word)
            t->reset();
          else if (n.IsSequence())
            *t = readPoint(n, s, origin);
          else
            failRead(origin, s.key, expected(s), got);
        } else if constexpr (std::is_same_v<T, std::optional<mapping::Aabb>*>) {
          if (n.IsScalar() && n.Scalar() == s.word) {
            t->reset();
            return;
          }
          if (!n.IsSequence() || n.size() != 2 || !n[0].IsSequence() || !n[1].IsSequence())
            failRead(origin, s.key, expected(s), got);
          mapping::Aabb b;
          b.min = readPoint(n[0], s, origin);
          b.max = readPoint(n[1], s, origin);
          if (!(b.min.array() < b.max.array()).all()) failRead(origin, s.key, expected(s), got);
          for (int k = 0; k < 3; ++k)
            if (std::abs(b.min[k]) > s.range.hi || std::abs(b.max[k]) > s.range.hi)
              failRead(origin, s.key,
                       "corners with components in [-" + exact(s.range.hi) + ", " + exact(s.range.hi) + "]", got);
          *t = b;
        } else if constexpr (std::is_same_v<T, std::vector<std::string>*>) {
          if (n.IsScalar() && !s.word.empty() && n.Scalar() == s.word) {
            t->clear();
            return;
          }
          if (n.IsScalar() && std::find(s.choices.begin(), s.choices.end(), n.Scalar()) != s.choices.end()) {
            *t = {n.Scalar()};
            return;
          }
          if (!n.IsSequence()) failRead(origin, s.key, expected(s), got);
          std::vector<std::string> out;
          for (std::size_t k = 0; k < n.size(); ++k) {
            const YAML::Node e = n[k];
            if (!e.IsScalar() || std::find(s.choices.begin(), s.choices.end(), e.Scalar()) == s.choices.end())
              failRead(origin, s.key + "[" + std::to_string(k) + "]", "one of " + join(s.choices, " or "),
                       describeNode(e));
            out.push_back(e.Scalar());
          }
          *t = out;
        } else if constexpr (std::is_same_v<T, std::map<std::string, std::string>*>) {
          if (n.IsNull()) {
            t->clear();
            return;
          }
          if (!n.IsMap()) failRead(origin, s.key, expected(s), got);
          std::set<std::string> seen;
          for (const auto& kv : n) {
            if (!kv.first.IsScalar())
              failRead(origin, s.key, "parameter names as keys", describeNode(kv.first) + " at " + lineOf(kv.first));
            const std::string name = kv.first.Scalar();
            if (!seen.insert(name).second)
              throw mapping::InputError(origin + ": " + s.key + "." + clipped(name) + ": given twice (again at " +
                                        lineOf(kv.first) + "); keep one");
            if (!kv.second.IsScalar()) failRead(origin, s.key + "." + name, "a scalar value", describeNode(kv.second));
            (*t)[name] = kv.second.Scalar();
          }
        }
      },
      s.target);
}

void readLevel(const YAML::Node& node, const std::string& path, const SettingList& list, const std::string& origin) {
  if (node.IsNull()) return;  // "section:" with every key commented out
  if (!node.IsMap())
    throw mapping::InputError(origin + ": " + (path.empty() ? "(top level)" : path) +
                              ": expected a mapping of keys, got " + describeNode(node));
  const std::string prefix = path.empty() ? "" : path + ".";
  std::set<std::string> seen;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar())
      throw mapping::InputError(origin + ": " + (path.empty() ? "(top level)" : path) + ": expected key names, got " +
                                describeNode(kv.first) + " as a key (" + lineOf(kv.first) + ")");
    const std::string key = prefix + kv.first.Scalar();
    if (!seen.insert(key).second)
      throw mapping::InputError(origin + ": " + key + ": given twice (again at " + lineOf(kv.first) + "); keep one");
    if (const Setting* s = list.find(key)) {
      readOne(kv.second, *s, origin);
      continue;
    }
    bool isSection = false;
    for (const Setting& s : list.rows()) isSection = isSection || s.key.rfind(key + ".", 0) == 0;
    if (isSection) {
      readLevel(kv.second, key, list, origin);
      continue;
    }
    std::set<std::string> allowed;  // sorted: the message lists them alphabetically
    for (const Setting& s : list.rows()) {
      if (s.key.rfind(prefix, 0) != 0) continue;
      const std::string rest = s.key.substr(prefix.size());
      allowed.insert(rest.substr(0, rest.find('.')));
    }
    std::string names;
    for (const auto& a : allowed) names += (names.empty() ? "" : ", ") + a;
    throw mapping::InputError(origin + ": " + key + ": unknown key (expected one of: " + names + ")");
  }
}

/// Nested sections in first-declared order, for writing.
struct Tree {
  std::vector<std::string> names;  // children, in first-declared order
  std::vector<Tree> children;      // children[k] is called names[k]
  const Setting* leaf = nullptr;
  Tree& child(const std::string& name) {
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k] == name) return children[k];
    names.push_back(name);
    children.emplace_back();
    return children.back();
  }
};

void emitValue(YAML::Emitter& e, const Setting& s) {
  std::visit(
      [&](auto&& t) {
        using T = std::decay_t<decltype(t)>;
        if constexpr (std::is_same_v<T, double*>) {
          if (std::isinf(*t) && *t > 0 && !s.word.empty())
            e << s.word;
          else
            e << exact(*t);
        } else if constexpr (std::is_same_v<T, int*> || std::is_same_v<T, std::uint64_t*> || std::is_same_v<T, bool*>) {
          e << *t;
        } else if constexpr (std::is_same_v<T, std::string*>) {
          if (s.nullable && t->empty())
            e << YAML::Null;
          else
            e << *t;
        } else if constexpr (std::is_same_v<T, ChoiceBinding>) {
          e << t.get();
        } else if constexpr (std::is_same_v<T, Vec3*>) {
          e << YAML::Flow << YAML::BeginSeq << exact(t->x()) << exact(t->y()) << exact(t->z()) << YAML::EndSeq;
        } else if constexpr (std::is_same_v<T, std::optional<Vec3>*>) {
          if (*t)
            e << YAML::Flow << YAML::BeginSeq << exact((*t)->x()) << exact((*t)->y()) << exact((*t)->z())
              << YAML::EndSeq;
          else
            e << s.word;
        } else if constexpr (std::is_same_v<T, std::optional<mapping::Aabb>*>) {
          if (*t) {
            e << YAML::Flow << YAML::BeginSeq;
            for (const Vec3* c : {&(*t)->min, &(*t)->max})
              e << YAML::Flow << YAML::BeginSeq << exact(c->x()) << exact(c->y()) << exact(c->z()) << YAML::EndSeq;
            e << YAML::EndSeq;
          } else {
            e << s.word;
          }
        } else if constexpr (std::is_same_v<T, std::vector<std::string>*>) {
          if (t->empty() && !s.word.empty()) {
            e << s.word;
            return;
          }
          e << YAML::Flow << YAML::BeginSeq;
          for (const auto& w : *t) e << w;
          e << YAML::EndSeq;
        } else if constexpr (std::is_same_v<T, std::map<std::string, std::string>*>) {
          if (t->empty()) e << YAML::Flow;
          e << YAML::BeginMap;
          for (const auto& [k, v] : *t) e << YAML::Key << k << YAML::Value << v;
          e << YAML::EndMap;
        }
      },
      s.target);
}

/// The doc line, with the unit unless the key's suffix already names it (_m, _s, ...).
std::string comment(const Setting& s) {
  static const std::array<const char*, 8> suffixes{"_m", "_s", "_mps", "_deg", "_hz", "_dbm", "_bps", "_bits"};
  for (const char* suf : suffixes) {
    const std::string x(suf);
    if (s.key.size() > x.size() && s.key.compare(s.key.size() - x.size(), x.size(), x) == 0) return s.doc;
  }
  return s.unit.empty() ? s.doc : s.doc + " [" + s.unit + "]";
}

void emitTree(YAML::Emitter& e, const Tree& t) {
  e << YAML::BeginMap;
  for (std::size_t k = 0; k < t.children.size(); ++k) {
    const Tree& child = t.children[k];
    e << YAML::Key << t.names[k] << YAML::Value;
    if (child.leaf != nullptr) {
      emitValue(e, *child.leaf);
      // A comment after a block mapping would land inside it: text maps carry none.
      if (child.leaf->kind != SettingKind::TextMap && !child.leaf->doc.empty())
        e << YAML::Comment(comment(*child.leaf));
    } else {
      emitTree(e, child);
    }
  }
  e << YAML::EndMap;
}

}  // namespace

// "010" is ten, not YAML 1.1's octal eight.
bool parseDecimal(const std::string& text, long long& out) {
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}

namespace {
/// Counts documents and where each starts; builds nothing.
class DocumentStarts final : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& m) override { starts.push_back(m); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& /*m*/, YAML::anchor_t /*a*/) override {}
  void OnAlias(const YAML::Mark& /*m*/, YAML::anchor_t /*a*/) override {}
  void OnScalar(const YAML::Mark& /*m*/, const std::string& /*tag*/, YAML::anchor_t /*a*/,
                const std::string& /*value*/) override {}
  void OnSequenceStart(const YAML::Mark& /*m*/, const std::string& /*tag*/, YAML::anchor_t /*a*/,
                       YAML::EmitterStyle::value /*style*/) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& /*m*/, const std::string& /*tag*/, YAML::anchor_t /*a*/,
                  YAML::EmitterStyle::value /*style*/) override {}
  void OnMapEnd() override {}
};
}  // namespace

YAML::Node loadOneYamlDocument(const std::string& text, const std::string& origin) {
  auto invalid = [&](const YAML::Mark& m, const std::string& msg) {
    return mapping::InputError(origin + ": not valid YAML (line " + std::to_string(m.line + 1) + "): " + msg);
  };
  try {
    // First count the documents, at most two, with a loop that stops where the parser
    // stops advancing (the case YAML::LoadAll never leaves).
    std::stringstream in(text);
    YAML::Parser parser(in);
    DocumentStarts docs;
    while (docs.starts.size() < 2 && parser.HandleNextDocument(docs)) {
      const std::size_t n = docs.starts.size();
      if (n >= 2 && docs.starts[n - 1].pos == docs.starts[n - 2].pos)
        throw invalid(docs.starts[n - 1],
                      "the parser cannot read past column " + std::to_string(docs.starts[n - 1].column + 1));
    }
    if (docs.starts.size() > 1)
      throw mapping::InputError(origin + ": expected one YAML document, got more (a second one starts at line " +
                                std::to_string(docs.starts[1].line + 1) + ")");
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw invalid(e.mark, e.msg);
  }
}

std::string SettingRange::expected(bool integer) const {
  std::string what = integer ? "an integer" : "a finite number";
  auto n = [&](double v) { return integer ? std::to_string(static_cast<long long>(v)) : exact(v); };
  const bool hasLo = std::isfinite(lo), hasHi = std::isfinite(hi);
  if (hasLo && hasHi)
    return std::string(integer ? "an integer" : "a number") + " in " + (loOpen ? "(" : "[") + n(lo) + ", " + n(hi) +
           (hiOpen ? ")" : "]");
  if (hasLo) return what + (loOpen ? " > " : " >= ") + n(lo);
  if (hasHi) return what + (hiOpen ? " < " : " <= ") + n(hi);
  return what;
}

SettingList SettingList::section(const std::string& name) const {
  SettingList sub = *this;
  sub.prefix_ = prefix_ + name + ".";
  return sub;
}

SettingList& SettingList::add(const std::string& key, SettingKind kind, std::string unit, SettingRange range,
                              std::string doc, std::vector<std::string> choices, std::string word,
                              SettingTarget target) {
  Setting s;
  s.key = prefix_ + key;
  if (find(s.key) != nullptr) throw std::logic_error("setting declared twice: " + s.key);
  s.kind = kind;
  s.unit = std::move(unit);
  s.doc = std::move(doc);
  s.range = range;
  s.choices = std::move(choices);
  s.word = std::move(word);
  s.target = std::move(target);
  rows_->push_back(std::move(s));
  return *this;
}

SettingList& SettingList::real(const std::string& key, double& v, std::string unit, SettingRange range, std::string doc,
                               std::string infinityWord) {
  return add(key, SettingKind::Real, std::move(unit), range, std::move(doc), {}, std::move(infinityWord), &v);
}
SettingList& SettingList::integer(const std::string& key, int& v, std::string unit, SettingRange range,
                                  std::string doc) {
  return add(key, SettingKind::Integer, std::move(unit), range, std::move(doc), {}, "", &v);
}
SettingList& SettingList::integer(const std::string& key, std::uint64_t& v, std::string unit, SettingRange range,
                                  std::string doc) {
  return add(key, SettingKind::Integer, std::move(unit), range, std::move(doc), {}, "", &v);
}
SettingList& SettingList::boolean(const std::string& key, bool& v, std::string doc) {
  return add(key, SettingKind::Boolean, "", SettingRange::any(), std::move(doc), {}, "", &v);
}
SettingList& SettingList::text(const std::string& key, std::string& v, std::string doc, bool nullable) {
  add(key, SettingKind::Text, "", SettingRange::any(), std::move(doc), {}, "", &v);
  rows_->back().nullable = nullable;
  return *this;
}
SettingList& SettingList::choice(const std::string& key, std::string& v, std::vector<std::string> choices,
                                 std::string doc) {
  return add(key, SettingKind::Choice, "", SettingRange::any(), std::move(doc), std::move(choices), "", &v);
}
SettingList& SettingList::point(const std::string& key, Vec3& v, std::string unit, SettingRange component,
                                std::string doc) {
  return add(key, SettingKind::Point, std::move(unit), component, std::move(doc), {}, "", &v);
}
SettingList& SettingList::optionalPoint(const std::string& key, std::optional<Vec3>& v, std::string unit,
                                        std::string unsetWord, std::string doc) {
  return add(key, SettingKind::OptionalPoint, std::move(unit), SettingRange::any(), std::move(doc), {},
             std::move(unsetWord), &v);
}
SettingList& SettingList::optionalBox(const std::string& key, std::optional<mapping::Aabb>& v, std::string unit,
                                      std::string unsetWord, std::string doc) {
  return add(key, SettingKind::OptionalBox, std::move(unit), SettingRange::closed(0.0, limits::kMaxLength),
             std::move(doc), {}, std::move(unsetWord), &v);
}
SettingList& SettingList::choiceList(const std::string& key, std::vector<std::string>& v,
                                     std::vector<std::string> choices, std::string doc, std::string emptyWord) {
  return add(key, SettingKind::ChoiceList, "", SettingRange::any(), std::move(doc), std::move(choices),
             std::move(emptyWord), &v);
}
SettingList& SettingList::textMap(const std::string& key, std::map<std::string, std::string>& v, std::string doc) {
  return add(key, SettingKind::TextMap, "", SettingRange::any(), std::move(doc), {}, "", &v);
}

const Setting* SettingList::find(const std::string& key) const {
  for (const Setting& s : *rows_)
    if (s.key == key) return &s;
  return nullptr;
}

std::string settingText(const Setting& s) {
  return std::visit(
      [&](auto&& t) -> std::string {
        using T = std::decay_t<decltype(t)>;
        if constexpr (std::is_same_v<T, double*>) {
          if (std::isinf(*t) && *t > 0 && !s.word.empty()) return s.word;
          return exact(*t);
        } else if constexpr (std::is_same_v<T, int*> || std::is_same_v<T, std::uint64_t*>) {
          return std::to_string(*t);
        } else if constexpr (std::is_same_v<T, bool*>) {
          return *t ? "true" : "false";
        } else if constexpr (std::is_same_v<T, std::string*>) {
          return t->empty() && s.nullable ? "~" : *t;
        } else if constexpr (std::is_same_v<T, ChoiceBinding>) {
          return t.get();
        } else if constexpr (std::is_same_v<T, Vec3*>) {
          return pointText(*t);
        } else if constexpr (std::is_same_v<T, std::optional<Vec3>*>) {
          return *t ? pointText(**t) : s.word;
        } else if constexpr (std::is_same_v<T, std::optional<mapping::Aabb>*>) {
          if (!*t) return s.word;
          std::string out(1, '[');
          out += pointText((*t)->min);
          out += ", ";
          out += pointText((*t)->max);
          out += ']';
          return out;
        } else if constexpr (std::is_same_v<T, std::vector<std::string>*>) {
          if (t->empty() && !s.word.empty()) return s.word;
          return "[" + join(*t, ", ") + "]";
        } else {
          std::string out;
          for (const auto& [k, v] : *t) out += (out.empty() ? "" : ", ") + k + ": " + v;
          return "{" + out + "}";
        }
      },
      s.target);
}

void checkSettings(const SettingList& list) {
  for (const Setting& s : list.rows()) {
    auto fail = [&](const std::string& what) {
      throw std::invalid_argument(s.key + ": expected " + what + ", got " + settingText(s));
    };
    std::visit(
        [&](auto&& t) {
          using T = std::decay_t<decltype(t)>;
          if constexpr (std::is_same_v<T, double*>) {
            const bool inf = !s.word.empty() && std::isinf(*t) && *t > 0;
            if (!inf && (!std::isfinite(*t) || !s.range.contains(*t))) fail(expected(s));
          } else if constexpr (std::is_same_v<T, int*> || std::is_same_v<T, std::uint64_t*>) {
            if (!s.range.contains(static_cast<double>(*t))) fail(expected(s));
          } else if constexpr (std::is_same_v<T, std::string*>) {
            if (s.kind == SettingKind::Choice && std::find(s.choices.begin(), s.choices.end(), *t) == s.choices.end())
              fail(expected(s));
            if (s.kind == SettingKind::Text && !s.nullable && t->empty()) fail(expected(s));
          } else if constexpr (std::is_same_v<T, Vec3*>) {
            for (int k = 0; k < 3; ++k)
              if (!std::isfinite((*t)[k]) || !s.range.contains((*t)[k])) fail("components " + s.range.expected(false));
          } else if constexpr (std::is_same_v<T, std::optional<Vec3>*>) {
            if (*t && !(*t)->allFinite()) fail(expected(s));
          } else if constexpr (std::is_same_v<T, std::optional<mapping::Aabb>*>) {
            if (*t &&
                (!(*t)->min.allFinite() || !(*t)->max.allFinite() || !((*t)->min.array() < (*t)->max.array()).all() ||
                 (*t)->min.cwiseAbs().maxCoeff() > s.range.hi || (*t)->max.cwiseAbs().maxCoeff() > s.range.hi))
              fail(expected(s));
          } else if constexpr (std::is_same_v<T, std::vector<std::string>*>) {
            for (const auto& w : *t)
              if (std::find(s.choices.begin(), s.choices.end(), w) == s.choices.end()) fail(expected(s));
          }
        },
        s.target);
  }
}

void readSetting(const YAML::Node& value, const Setting& s, const std::string& origin) { readOne(value, s, origin); }

void readSettings(const YAML::Node& root, const SettingList& list, const std::string& origin) {
  if (!root || root.IsNull()) return;  // an empty document keeps every value
  readLevel(root, "", list, origin);
}

std::string writeSettings(const SettingList& list, const std::string& headerComment) {
  Tree root;
  for (const Setting& s : list.rows()) {
    Tree* t = &root;
    std::stringstream parts(s.key);
    for (std::string p; std::getline(parts, p, '.');) t = &t->child(p);
    t->leaf = &s;
  }
  YAML::Emitter e;
  if (!headerComment.empty()) e << YAML::Comment(headerComment);
  emitTree(e, root);
  return std::string(e.c_str()) + "\n";
}

std::string settingsReference(const SettingList& list) {
  std::ostringstream os;
  os << "| key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n";
  auto cell = [](const std::string& t) {
    std::string out;
    for (char c : t) out += c == '|' ? std::string("\\|") : std::string(1, c);
    return out;
  };
  for (const Setting& s : list.rows()) {
    std::string allowed;
    switch (s.kind) {
      case SettingKind::Real:
      case SettingKind::Integer:
      case SettingKind::Point:
        allowed = s.range.expected(s.kind == SettingKind::Integer);
        break;
      default:
        allowed = expected(s);
        break;
    }
    if (s.kind == SettingKind::Real && !s.word.empty()) allowed += ", or `" + s.word + "` (unlimited)";
    os << "| `" << s.key << "` | " << settingTypeName(s) << " | " << cell(s.unit) << " | `" << cell(settingText(s))
       << "` | " << cell(allowed) << " | " << cell(s.doc) << " |\n";
  }
  return os.str();
}

}  // namespace vmcs::swarm
