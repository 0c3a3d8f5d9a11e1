// Checked access to YAML input, shared by the scene and the shear-config parsers: every
// error names the file, the line and the key path ("file:line: key.path: what").
#pragma once
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "crushbox/types.hpp"

namespace crushbox::yaml_checked {

// Reports errors as "file:line: key.path: what".
// `raise` throws the caller's error type (SceneError, ConfigError) with the message.
class Ctx {
 public:
  using Raise = void (*)(const std::string&);
  Ctx(std::string file, Raise raise) : file_(std::move(file)), raise_(raise) {}
  [[noreturn]] void fail(const YAML::Mark& at, const std::string& path, const std::string& what) const {
    std::string m = file_;
    if (!at.is_null() && at.line >= 0) m += ":" + std::to_string(at.line + 1);
    m += ": ";
    if (!path.empty()) m += path + ": ";
    raise_(m + what);
    throw std::logic_error("Ctx: raise returned");  // raise always throws
  }

 private:
  std::string file_;
  Raise raise_;
};

// The whole text of an input file (`what`: "run config", "scene file"); a directory or an
// unreadable file is an error naming the path.
inline std::string read_input_file(const std::string& path, const std::string& what, Ctx::Raise raise) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) raise(path + ": is a directory, not a " + what);
  std::ifstream in(path, std::ios::binary);
  if (!in) raise(path + ": cannot open the " + what);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) raise(path + ": cannot read the " + what);
  return text.str();
}

// The single YAML document of `text` (a null node if it is empty). A second document
// (after `---`) is refused: it would otherwise be ignored without a word.
inline YAML::Node load_one_document(const Ctx& c, const std::string& text) {
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::ParserException& e) {
    c.fail(e.mark, "", "YAML syntax error: " + e.msg);
  }
  if (docs.size() > 1)
    c.fail(docs[1].Mark(), "", "a second YAML document starts here (after ---): the file must hold exactly one");
  return docs.empty() ? YAML::Node() : docs[0];
}

inline std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "nothing";
    case YAML::NodeType::Scalar: return "'" + n.Scalar() + "'";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    default: return "an undefined value";
  }
}

inline std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
inline std::string index_path(const std::string& path, std::size_t k) {
  return path + "[" + std::to_string(k) + "]";
}

// A value with where it came from.
struct Value {
  YAML::Node node;
  YAML::Mark mark;  // of the value, or of its key when the value is null
  std::string path;
};

inline Value element(const Value& seq, std::size_t k) {
  YAML::Node n = seq.node[k];
  const YAML::Mark m = n.Mark().is_null() ? seq.mark : n.Mark();
  return {n, m, index_path(seq.path, k)};
}

inline double as_number(const Ctx& c, const Value& v, bool allow_inf = false) {
  double d = 0.0;
  if (!v.node.IsScalar() || !YAML::convert<double>::decode(v.node, d))
    c.fail(v.mark, v.path, "expected a number, got " + describe(v.node));
  if (std::isnan(d) || (!allow_inf && std::isinf(d))) c.fail(v.mark, v.path, "must be a finite number");
  return d;
}

inline std::int64_t as_integer(const Ctx& c, const Value& v) {
  long long i = 0;
  if (v.node.IsScalar() && YAML::convert<long long>::decode(v.node, i)) return i;
  // Also accept integral values written as floats (steps: 2e5).
  double d = 0.0;
  if (v.node.IsScalar() && YAML::convert<double>::decode(v.node, d) && std::isfinite(d) &&
      d == std::floor(d) && std::abs(d) <= 9.007199254740992e15)
    return static_cast<std::int64_t>(d);
  c.fail(v.mark, v.path, "expected an integer, got " + describe(v.node));
}

// Only true/false: YAML 1.1's yes/no/on/off/y/n are too easy to write by accident.
inline bool as_bool(const Ctx& c, const Value& v) {
  if (v.node.IsScalar()) {
    const std::string& s = v.node.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
  }
  c.fail(v.mark, v.path, "expected true or false, got " + describe(v.node));
}

inline std::string as_string(const Ctx& c, const Value& v) {
  if (!v.node.IsScalar()) c.fail(v.mark, v.path, "expected a string, got " + describe(v.node));
  return v.node.Scalar();
}

inline Vec3 as_vec3(const Ctx& c, const Value& v) {
  if (!v.node.IsSequence() || v.node.size() != 3)
    c.fail(v.mark, v.path,
           "expected a list of 3 numbers [x, y, z], got " +
               (v.node.IsSequence() ? "a list of " + std::to_string(v.node.size()) : describe(v.node)));
  Vec3 out;
  for (std::size_t k = 0; k < 3; ++k) out[k] = as_number(c, element(v, k));
  return out;
}

// A key that is no longer read, and what to write instead.
struct Retired {
  std::string key, hint;
};

// How a mapping treats missing and null input: scenes want every value written, run configs
// let an empty section or a null value stand for the defaults.
struct MapRules {
  bool null_is_defaults = false;  // a null mapping or a null value: the default
  std::vector<Retired> retired;   // refused with a pointer to the key that replaced them
};

// A mapping whose keys are checked against a fixed list at construction: an unknown or
// duplicate key is an error before any value is looked at.
class MapView {
 public:
  MapView(const Ctx& c, const Value& v, std::vector<std::string> allowed, MapRules rules = {})
      : c_(c), self_(v), allowed_(std::move(allowed)), null_is_defaults_(rules.null_is_defaults) {
    if (v.node.IsNull() && null_is_defaults_) return;
    if (!v.node.IsMap()) c.fail(v.mark, v.path, "expected a mapping (key: value lines), got " + describe(v.node));
    for (auto it = v.node.begin(); it != v.node.end(); ++it) {
      const YAML::Node key = it->first, val = it->second;
      if (!key.IsScalar()) c.fail(key.Mark(), v.path, "keys must be plain names");
      const std::string name = key.Scalar();
      if (std::find(allowed_.begin(), allowed_.end(), name) == allowed_.end()) {
        for (const Retired& r : rules.retired)
          if (r.key == name) c.fail(key.Mark(), join(v.path, name), "no longer a key: " + r.hint);
        std::string list;
        for (const auto& a : allowed_) list += (list.empty() ? "" : ", ") + a;
        c.fail(key.Mark(), join(v.path, name), "unknown key (allowed here: " + list + ")");
      }
      if (find(name)) c.fail(key.Mark(), join(v.path, name), "duplicate key");
      // A null value's mark points past it (to the next token): use the key's line.
      const bool use_key = val.IsNull() || val.Mark().is_null();
      entries_.push_back({val, use_key ? key.Mark() : val.Mark(), join(v.path, name)});
      names_.push_back(name);
    }
  }

  const Value* find(const std::string& key) const {
    for (std::size_t k = 0; k < names_.size(); ++k)
      if (names_[k] == key) return &entries_[k];
    return nullptr;
  }
  // The value written for `key`, or null if it is to be defaulted (absent, or null where
  // null_is_defaults).
  const Value* given(const std::string& key) const {
    const Value* v = find(key);
    return v && !(null_is_defaults_ && v->node.IsNull()) ? v : nullptr;
  }
  bool has(const std::string& key) const { return find(key) != nullptr; }
  const Value& require(const std::string& key) const {
    if (const Value* v = find(key)) return *v;
    c_.fail(self_.mark, join(self_.path, key), "required key is missing");
  }
  const Value& self() const { return self_; }
  const Ctx& ctx() const { return c_; }
  // A key's path, also for range errors on defaults that depend on other keys.
  std::string path(const std::string& key) const { return join(self_.path, key); }
  // The mark for an error about `key` (its value, or the mapping if it is defaulted).
  YAML::Mark mark(const std::string& key) const {
    const Value* v = find(key);
    return v ? v->mark : self_.mark;
  }
  // A range check that names the key (or the enclosing mapping, for a defaulted key).
  void check(const std::string& key, bool ok, const std::string& what) const {
    if (!ok) c_.fail(mark(key), path(key), what);
  }

  double number(const std::string& key, double def, bool allow_inf = false) const {
    const Value* v = given(key);
    return v ? as_number(c_, *v, allow_inf) : def;
  }
  std::int64_t integer(const std::string& key, std::int64_t def) const {
    const Value* v = given(key);
    return v ? as_integer(c_, *v) : def;
  }
  bool boolean(const std::string& key, bool def) const {
    const Value* v = given(key);
    return v ? as_bool(c_, *v) : def;
  }
  std::string text(const std::string& key, const std::string& def) const {
    const Value* v = given(key);
    return v ? as_string(c_, *v) : def;
  }
  Vec3 vec3(const std::string& key, const Vec3& def) const {
    const Value* v = given(key);
    return v ? as_vec3(c_, *v) : def;
  }

 private:
  const Ctx& c_;
  Value self_;
  std::vector<std::string> allowed_;
  bool null_is_defaults_;
  std::vector<std::string> names_;
  std::vector<Value> entries_;
};

// A range check that names the key (free form, as the parsers call it).
inline void check(const Ctx& c, const MapView& m, const std::string& key, bool ok, const std::string& what) {
  if (!ok) c.fail(m.mark(key), m.path(key), what);
}

}  // namespace crushbox::yaml_checked
