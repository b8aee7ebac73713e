// A small JSON value for the reports of `contactmg run` and of comparison
// studies: ordered objects (keys appear in insertion order, so reports read
// well), arrays, numbers, strings, booleans, null. Writing only.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace cmg::apps {

/// `s` as a double-quoted string literal with \" \\ \b \f \n \r \t and
/// \uXXXX escapes: valid in JSON and as a TOML basic string alike.
std::string quoted_string(const std::string& s);

class Json {
 public:
  using Object = std::vector<std::pair<std::string, Json>>;
  using Array = std::vector<Json>;

  Json() = default;  // null
  Json(bool v) : value_(v) {}
  Json(double v) : value_(v) {}
  Json(int v) : value_(static_cast<double>(v)) {}
  Json(long v) : value_(static_cast<double>(v)) {}
  Json(long long v) : value_(static_cast<double>(v)) {}
  Json(std::size_t v) : value_(static_cast<double>(v)) {}
  Json(const char* v) : value_(std::string(v)) {}
  Json(std::string v) : value_(std::move(v)) {}
  Json(Array v) : value_(std::move(v)) {}
  Json(const std::vector<double>& v);

  static Json object() {
    Json j;
    j.value_ = Object{};
    return j;
  }
  static Json array() {
    Json j;
    j.value_ = Array{};
    return j;
  }

  /// Object access: inserts the key if missing (the value becomes an object
  /// on first use if it was null).
  Json& operator[](const std::string& key);
  /// Array append (null becomes an array).
  void push_back(Json v);

  std::string dump(int indent = 2) const;
  /// Parse JSON text (the reports this program writes, and any standard
  /// JSON). Throws std::runtime_error with the offset of a syntax error.
  static Json parse(const std::string& text);
  bool is_null() const { return std::holds_alternative<std::monostate>(value_); }
  bool has(const std::string& key) const;

  // Reading back (tests and studies inspect reports without a parser).
  const Json& at(const std::string& key) const;  ///< throws if missing
  const Json& at(std::size_t index) const;
  std::size_t size() const;  ///< array or object size
  double number() const;
  bool boolean() const;
  const std::string& string() const;

 private:
  void dump_to(std::string& out, int indent, int depth) const;
  std::variant<std::monostate, bool, double, std::string, Array, Object> value_;
};

}  // namespace cmg::apps
