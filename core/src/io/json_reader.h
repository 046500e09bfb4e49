// Internal: typed, range-checked reading of JSON documents. Every failure
// names the file, the dotted field path, what was expected and what was found.
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "limbus/common/errors.h"
#include "limbus/io/limits.h"

namespace limbus::internal {

// What a number must satisfy, and how to say so ("a number > 0").
struct NumberRule {
  std::function<bool(double)> ok;
  std::string text;
};
inline NumberRule AnyFinite() {
  return {[](double) { return true; }, "a finite number"};
}
inline NumberRule Positive() {
  return {[](double v) { return v > 0.0; }, "a finite number > 0"};
}
inline NumberRule NonZero() {
  return {[](double v) { return v != 0.0; }, "a non-zero finite number"};
}
inline NumberRule NonNegative() {
  return {[](double v) { return v >= 0.0; }, "a finite number >= 0"};
}
inline NumberRule InRange(double lo, double hi) {
  std::ostringstream s;
  s << "a finite number in [" << lo << ", " << hi << "]";
  return {[lo, hi](double v) { return v >= lo && v <= hi; }, s.str()};
}

// The whole file as text, bounded (limbus/io/limits.h); the error is re-thrown as Error.
template <typename Error>
std::string ReadTextFile(const std::filesystem::path& path, const std::string& what) {
  try {
    return limbus::ReadTextFile(path, what);
  } catch (const InputError& e) {
    throw Error(e.what());
  }
}

template <typename Error>
class JsonReader {
 public:
  JsonReader(const nlohmann::json& node, std::string source, std::string path = "")
      : node_(&node), source_(std::move(source)), path_(std::move(path)) {
    if (!node_->is_object()) Fail("", "a JSON object", *node_);
  }

  static nlohmann::json ParseText(const std::string& text, const std::string& source) {
    try {
      return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {  // parse errors and number overflow
      throw Error(source + ": not valid JSON: " + e.what());
    }
  }

  bool Has(const std::string& key) const { return node_->contains(key) && !(*node_)[key].is_null(); }
  std::string Path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& source() const { return source_; }

  JsonReader Child(const std::string& key) const {
    const nlohmann::json& v = Get(key, "an object");
    if (!v.is_object()) Fail(key, "an object", v);
    return JsonReader(v, source_, Path(key));
  }
  std::optional<JsonReader> OptionalChild(const std::string& key) const {
    if (!Has(key)) return std::nullopt;
    return Child(key);
  }

  double Number(const std::string& key, const NumberRule& rule) const {
    return CheckNumber(key, Get(key, rule.text), rule);
  }
  double NumberOr(const std::string& key, double fallback, const NumberRule& rule) const {
    return Has(key) ? Number(key, rule) : fallback;
  }
  int Integer(const std::string& key, int lo, int hi) const {
    const std::string text = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    const nlohmann::json& v = Get(key, text);
    if (!v.is_number_integer() && !(v.is_number_float() && std::floor(v.get<double>()) == v.get<double>()))
      Fail(key, text, v);
    const double d = v.get<double>();
    if (!(d >= lo && d <= hi)) Fail(key, text, v);
    return static_cast<int>(d);
  }
  int IntegerOr(const std::string& key, int fallback, int lo, int hi) const {
    return Has(key) ? Integer(key, lo, hi) : fallback;
  }
  std::string String(const std::string& key, std::initializer_list<const char*> allowed = {}) const {
    std::string text = "a string";
    if (allowed.size() > 0) {
      text = "one of";
      for (const char* a : allowed) text += std::string(" \"") + a + "\"";
    }
    const nlohmann::json& v = Get(key, text);
    if (!v.is_string()) Fail(key, text, v);
    const std::string s = v.get<std::string>();
    if (allowed.size() > 0) {
      bool found = false;
      for (const char* a : allowed) found = found || s == a;
      if (!found) Fail(key, text, v);
    }
    return s;
  }
  std::string StringOr(const std::string& key, const std::string& fallback,
                       std::initializer_list<const char*> allowed = {}) const {
    return Has(key) ? String(key, allowed) : fallback;
  }
  Eigen::Vector3d Vector3(const std::string& key, const NumberRule& rule) const {
    const std::string text = "an array of 3 numbers, each " + rule.text;
    const nlohmann::json& v = Get(key, text);
    if (!v.is_array() || v.size() != 3) Fail(key, text, v);
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) out[i] = CheckNumber(key + "[" + std::to_string(i) + "]", v[i], rule);
    return out;
  }
  Eigen::Vector2d Vector2(const std::string& key, const NumberRule& rule) const {
    const std::string text = "an array of 2 numbers, each " + rule.text;
    const nlohmann::json& v = Get(key, text);
    if (!v.is_array() || v.size() != 2) Fail(key, text, v);
    return {CheckNumber(key + "[0]", v[0], rule), CheckNumber(key + "[1]", v[1], rule)};
  }

  // A 3x3 matrix as an array of 3 rows of 3 numbers.
  Eigen::Matrix3d Matrix3(const std::string& key) const {
    const std::string text = "an array of 3 rows, each an array of 3 finite numbers";
    const nlohmann::json& v = Get(key, text);
    if (!v.is_array() || v.size() != 3) Fail(key, text, v);
    Eigen::Matrix3d out;
    for (int r = 0; r < 3; ++r) {
      if (!v[r].is_array() || v[r].size() != 3)
        Fail(key + "[" + std::to_string(r) + "]", "an array of 3 numbers", v[r]);
      for (int c = 0; c < 3; ++c)
        out(r, c) = CheckNumber(key + "[" + std::to_string(r) + "][" + std::to_string(c) + "]", v[r][c], AnyFinite());
    }
    return out;
  }

  bool BoolOr(const std::string& key, bool fallback) const {
    if (!Has(key)) return fallback;
    const nlohmann::json& v = Get(key, "true or false");
    if (!v.is_boolean()) Fail(key, "true or false", v);
    return v.template get<bool>();
  }
  // The elements of an array field, each with its own path ("key[i]").
  std::vector<std::pair<std::string, const nlohmann::json*>> Array(const std::string& key, size_t max_size) const {
    const std::string text = "an array of at most " + std::to_string(max_size) + " elements";
    const nlohmann::json& v = Get(key, text);
    if (!v.is_array() || v.size() > max_size) Fail(key, text, v);
    std::vector<std::pair<std::string, const nlohmann::json*>> out;
    for (size_t i = 0; i < v.size(); ++i) out.emplace_back(Path(key) + "[" + std::to_string(i) + "]", &v[i]);
    return out;
  }
  // A reader for one element returned by Array().
  JsonReader Element(const std::pair<std::string, const nlohmann::json*>& element) const {
    return JsonReader(*element.second, source_, element.first);
  }
  // Two numbers [a, b] at an element path.
  Eigen::Vector2d PairAt(const std::pair<std::string, const nlohmann::json*>& element, const NumberRule& rule) const {
    const nlohmann::json& v = *element.second;
    const std::string text = "an array of 2 numbers, each " + rule.text;
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      throw Error(source_ + ": field '" + element.first + "': expected " + text + ", got " + v.dump());
    Eigen::Vector2d out(v[0].template get<double>(), v[1].template get<double>());
    if (!out.allFinite() || !rule.ok(out.x()) || !rule.ok(out.y()))
      throw Error(source_ + ": field '" + element.first + "': expected " + text + ", got " + v.dump());
    return out;
  }
  const nlohmann::json& Raw(const std::string& key) const { return Get(key, "a value"); }

  // Fails on a field the reader does not know, so a typo is not silently ignored.
  void RejectUnknown(std::initializer_list<const char*> known) const {
    for (auto it = node_->begin(); it != node_->end(); ++it) {
      bool ok = false;
      for (const char* k : known) ok = ok || it.key() == k;
      if (!ok) {
        std::string list;
        for (const char* k : known) list += std::string(list.empty() ? "" : ", ") + k;
        throw Error(source_ + ": field '" + Path(it.key()) + "' is not part of the schema (known here: " + list + ")");
      }
    }
  }

  [[noreturn]] void Fail(const std::string& key, const std::string& expected, const nlohmann::json& got) const {
    throw Error(source_ + ": field '" + (key.empty() ? (path_.empty() ? "<root>" : path_) : Path(key)) +
                "': expected " + expected + ", got " + got.dump());
  }
  [[noreturn]] void FailMessage(const std::string& key, const std::string& message) const {
    throw Error(source_ + ": field '" + Path(key) + "': " + message);
  }

 private:
  const nlohmann::json& Get(const std::string& key, const std::string& expected) const {
    if (!node_->contains(key) || (*node_)[key].is_null())
      throw Error(source_ + ": field '" + Path(key) + "' is missing (expected " + expected + ")");
    return (*node_)[key];
  }
  double CheckNumber(const std::string& key, const nlohmann::json& v, const NumberRule& rule) const {
    if (!v.is_number()) Fail(key, rule.text, v);
    const double d = v.get<double>();
    if (!std::isfinite(d)) FailMessage(key, "expected " + rule.text + ", got a non-finite number");
    if (!rule.ok(d)) Fail(key, rule.text, v);
    return d;
  }

  const nlohmann::json* node_;
  std::string source_;
  std::string path_;
};

}  // namespace limbus::internal
