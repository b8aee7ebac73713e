#include "apps/json.hh"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace cmg::apps {

Json::Json(const std::vector<double>& v) {
  Array a;
  a.reserve(v.size());
  for (double x : v) a.emplace_back(x);
  value_ = std::move(a);
}

Json& Json::operator[](const std::string& key) {
  if (std::holds_alternative<std::monostate>(value_)) value_ = Object{};
  auto* obj = std::get_if<Object>(&value_);
  if (!obj) throw std::logic_error("Json: operator[] on a non-object");
  for (auto& [k, v] : *obj)
    if (k == key) return v;
  obj->emplace_back(key, Json());
  return obj->back().second;
}

void Json::push_back(Json v) {
  if (std::holds_alternative<std::monostate>(value_)) value_ = Array{};
  auto* arr = std::get_if<Array>(&value_);
  if (!arr) throw std::logic_error("Json: push_back on a non-array");
  arr->push_back(std::move(v));
}

std::string quoted_string(const std::string& s) {
  std::string out = "\"";
  for (const unsigned char ch : s) {
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      default:
        if (ch < 0x20 || ch == 0x7f)
          out += fmt::format("\\u{:04X}", static_cast<unsigned>(ch));
        else
          out += static_cast<char>(ch);
    }
  }
  return out + "\"";
}

static void escape_to(std::string& out, const std::string& s) { out += quoted_string(s); }

void Json::dump_to(std::string& out, int indent, int depth) const {
  auto newline = [&](int d) {
    if (indent <= 0) return;
    out += '\n';
    out.append(static_cast<std::size_t>(indent * d), ' ');
  };
  if (std::holds_alternative<std::monostate>(value_)) {
    out += "null";
  } else if (auto* b = std::get_if<bool>(&value_)) {
    out += *b ? "true" : "false";
  } else if (auto* d = std::get_if<double>(&value_)) {
    if (!std::isfinite(*d)) {
      out += "null";  // JSON has no inf/nan
    } else if (*d == std::floor(*d) && std::fabs(*d) < 1e15) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.0f", *d);
      out += buf;
    } else {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.17g", *d);
      out += buf;
    }
  } else if (auto* s = std::get_if<std::string>(&value_)) {
    escape_to(out, *s);
  } else if (auto* a = std::get_if<Array>(&value_)) {
    // Arrays of numbers stay on one line: histories are long.
    bool flat = true;
    for (auto& v : *a)
      if (!std::holds_alternative<double>(v.value_)) flat = false;
    out += '[';
    for (std::size_t i = 0; i < a->size(); ++i) {
      if (i) out += flat ? ", " : ",";
      if (!flat) newline(depth + 1);
      (*a)[i].dump_to(out, indent, depth + 1);
    }
    if (!flat && !a->empty()) newline(depth);
    out += ']';
  } else if (auto* o = std::get_if<Object>(&value_)) {
    out += '{';
    for (std::size_t i = 0; i < o->size(); ++i) {
      if (i) out += ',';
      newline(depth + 1);
      escape_to(out, (*o)[i].first);
      out += indent > 0 ? ": " : ":";
      (*o)[i].second.dump_to(out, indent, depth + 1);
    }
    if (!o->empty()) newline(depth);
    out += '}';
  }
}

const Json& Json::at(const std::string& key) const {
  if (auto* obj = std::get_if<Object>(&value_))
    for (auto& [k, v] : *obj)
      if (k == key) return v;
  throw std::out_of_range("Json: no key '" + key + "'");
}

const Json& Json::at(std::size_t index) const {
  auto* arr = std::get_if<Array>(&value_);
  if (!arr || index >= arr->size()) throw std::out_of_range("Json: index out of range");
  return (*arr)[index];
}

std::size_t Json::size() const {
  if (auto* arr = std::get_if<Array>(&value_)) return arr->size();
  if (auto* obj = std::get_if<Object>(&value_)) return obj->size();
  return 0;
}

double Json::number() const {
  if (auto* d = std::get_if<double>(&value_)) return *d;
  throw std::logic_error("Json: not a number");
}

bool Json::boolean() const {
  if (auto* b = std::get_if<bool>(&value_)) return *b;
  throw std::logic_error("Json: not a boolean");
}

const std::string& Json::string() const {
  if (auto* s = std::get_if<std::string>(&value_)) return *s;
  throw std::logic_error("Json: not a string");
}

bool Json::has(const std::string& key) const {
  if (auto* obj = std::get_if<Object>(&value_))
    for (auto& [k, v] : *obj)
      if (k == key) return true;
  return false;
}

namespace {

class Parser {
 public:
  explicit Parser(const std::string& t) : t_(t) {}
  Json value() {
    skip();
    if (i_ >= t_.size()) fail("unexpected end");
    const char c = t_[i_];
    if (c == '{') return object();
    if (c == '[') return array();
    if (c == '"') return Json(string());
    if (t_.compare(i_, 4, "true") == 0) return i_ += 4, Json(true);
    if (t_.compare(i_, 5, "false") == 0) return i_ += 5, Json(false);
    if (t_.compare(i_, 4, "null") == 0) return i_ += 4, Json();
    return number();
  }
  void finish() {
    skip();
    if (i_ != t_.size()) fail("trailing characters");
  }

 private:
  [[noreturn]] void fail(const char* what) const {
    throw std::runtime_error(std::string("JSON: ") + what + " at offset " + std::to_string(i_));
  }
  void skip() {
    while (i_ < t_.size() && (t_[i_] == ' ' || t_[i_] == '\n' || t_[i_] == '\t' || t_[i_] == '\r')) ++i_;
  }
  void expect(char c) {
    skip();
    if (i_ >= t_.size() || t_[i_] != c) fail("unexpected character");
    ++i_;
  }
  Json object() {
    expect('{');
    Json j = Json::object();
    skip();
    if (i_ < t_.size() && t_[i_] == '}') return ++i_, j;
    for (;;) {
      skip();
      const std::string key = string();
      expect(':');
      j[key] = value();
      skip();
      if (i_ < t_.size() && t_[i_] == ',') {
        ++i_;
        continue;
      }
      expect('}');
      return j;
    }
  }
  Json array() {
    expect('[');
    Json j = Json::array();
    skip();
    if (i_ < t_.size() && t_[i_] == ']') return ++i_, j;
    for (;;) {
      j.push_back(value());
      skip();
      if (i_ < t_.size() && t_[i_] == ',') {
        ++i_;
        continue;
      }
      expect(']');
      return j;
    }
  }
  std::string string() {
    if (i_ >= t_.size() || t_[i_] != '"') fail("expected a string");
    ++i_;
    std::string s;
    while (i_ < t_.size() && t_[i_] != '"') {
      char c = t_[i_++];
      if (c == '\\' && i_ < t_.size()) {
        const char e = t_[i_++];
        switch (e) {
          case 'n':
            c = '\n';
            break;
          case 't':
            c = '\t';
            break;
          case 'u':
            c = '?', i_ += 4;
            break;
          default:
            c = e;
        }
      }
      s += c;
    }
    if (i_ >= t_.size()) fail("unterminated string");
    ++i_;
    return s;
  }
  Json number() {
    const char* begin = t_.c_str() + i_;
    char* end = nullptr;
    const double v = std::strtod(begin, &end);
    if (end == begin) fail("unexpected character");
    i_ += static_cast<std::size_t>(end - begin);
    return Json(v);
  }
  const std::string& t_;
  std::size_t i_ = 0;
};

}  // namespace

Json Json::parse(const std::string& text) {
  Parser p(text);
  Json j = p.value();
  p.finish();
  return j;
}

std::string Json::dump(int indent) const {
  std::string out;
  dump_to(out, indent, 0);
  out += '\n';
  return out;
}

}  // namespace cmg::apps
