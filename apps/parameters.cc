#include "apps/parameters.hh"

#include <filesystem>
#include <sstream>

#include <fmt/format.h>

namespace cmg::apps {

ParameterSection::ParameterSection(const toml::value& table, std::string path, std::string file)
    : table_(&table), path_(std::move(path)), file_(std::move(file)) {}

std::string ParameterSection::where(const toml::value& v) const {
  const auto loc = v.location();
  if (loc.line() > 0 && loc.file_name() != "unknown file")
    return fmt::format("{}:{}", loc.file_name(), loc.line());
  return file_;
}

std::string ParameterSection::display(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void ParameterSection::fail(const std::string& key, const std::string& message) const {
  std::string place = file_;
  if (table_->is_table() && table_->as_table().count(key)) place = where(table_->as_table().at(key));
  else if (table_->is_table()) place = where(*table_);
  throw InputError(fmt::format("{}: '{}': {}", place, display(key), message));
}

bool ParameterSection::has(const std::string& key) const {
  return table_->is_table() && table_->as_table().count(key) > 0;
}

const toml::value& ParameterSection::get(const std::string& key) const {
  used_.insert(key);
  return table_->as_table().at(key);
}

std::vector<std::string> ParameterSection::keys() const {
  std::vector<std::string> k;
  if (table_->is_table())
    for (const auto& [name, v] : table_->as_table()) k.push_back(name);
  return k;
}

static const char* type_name(const toml::value& v) {
  switch (v.type()) {
    case toml::value_t::boolean: return "a boolean";
    case toml::value_t::integer: return "an integer";
    case toml::value_t::floating: return "a number";
    case toml::value_t::string: return "a string";
    case toml::value_t::array: return "an array";
    case toml::value_t::table: return "a table";
    default: return "a date or time";
  }
}

double ParameterSection::number(const std::string& key, std::optional<double> fallback) {
  if (!has(key)) {
    if (fallback) return *fallback;
    fail(key, "missing required number");
  }
  const auto& v = get(key);
  if (v.is_floating()) return v.as_floating();
  if (v.is_integer()) return static_cast<double>(v.as_integer());
  fail(key, fmt::format("expected a number, got {}", type_name(v)));
}

long ParameterSection::integer(const std::string& key, std::optional<long> fallback) {
  if (!has(key)) {
    if (fallback) return *fallback;
    fail(key, "missing required integer");
  }
  const auto& v = get(key);
  if (v.is_integer()) return static_cast<long>(v.as_integer());
  fail(key, fmt::format("expected an integer, got {}", type_name(v)));
}

bool ParameterSection::boolean(const std::string& key, std::optional<bool> fallback) {
  if (!has(key)) {
    if (fallback) return *fallback;
    fail(key, "missing required boolean");
  }
  const auto& v = get(key);
  if (v.is_boolean()) return v.as_boolean();
  fail(key, fmt::format("expected true or false, got {}", type_name(v)));
}

std::string ParameterSection::string(const std::string& key, std::optional<std::string> fallback,
                                     const std::vector<std::string>& allowed) {
  std::string s;
  if (!has(key)) {
    if (!fallback) fail(key, "missing required string");
    s = *fallback;
  } else {
    const auto& v = get(key);
    if (!v.is_string()) fail(key, fmt::format("expected a string, got {}", type_name(v)));
    s = v.as_string().str;
  }
  if (!allowed.empty()) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == s;
    if (!ok) fail(key, fmt::format("'{}' is not one of: {}", s, fmt::join(allowed, ", ")));
  }
  return s;
}

static std::optional<ScalarInput> to_scalar(const toml::value& v) {
  if (v.is_floating()) return v.as_floating();
  if (v.is_integer()) return static_cast<double>(v.as_integer());
  if (v.is_string()) return v.as_string().str;
  return std::nullopt;
}

ScalarInput ParameterSection::scalar(const std::string& key, std::optional<ScalarInput> fallback) {
  if (!has(key)) {
    if (fallback) return *fallback;
    fail(key, "missing required value (a number or an expression string)");
  }
  const auto& v = get(key);
  if (auto s = to_scalar(v)) return *s;
  fail(key, fmt::format("expected a number or an expression string, got {}", type_name(v)));
}

std::vector<ScalarInput> ParameterSection::scalar_array(const std::string& key, std::size_t max_length,
                                                       std::optional<std::vector<ScalarInput>> fallback) {
  if (!has(key)) {
    if (fallback) return *fallback;
    fail(key, "missing required array");
  }
  const auto& v = get(key);
  if (!v.is_array()) fail(key, fmt::format("expected an array, got {}", type_name(v)));
  const auto& a = v.as_array();
  if (a.empty() || a.size() > max_length)
    fail(key, fmt::format("expected 1 to {} entries, got {}", max_length, a.size()));
  std::vector<ScalarInput> out;
  for (const auto& e : a) {
    auto s = to_scalar(e);
    if (!s) fail(key, fmt::format("array entries must be numbers or expression strings, got {}", type_name(e)));
    out.push_back(*s);
  }
  return out;
}

ParameterSection ParameterSection::section(const std::string& key) {
  if (!has(key)) fail(key, "missing required section");
  const auto& v = get(key);
  if (!v.is_table()) fail(key, fmt::format("expected a section (table), got {}", type_name(v)));
  return ParameterSection(v, display(key), file_);
}

std::optional<ParameterSection> ParameterSection::optional_section(const std::string& key) {
  if (!has(key)) return std::nullopt;
  return section(key);
}

std::vector<ParameterSection> ParameterSection::table_array(const std::string& key) {
  std::vector<ParameterSection> out;
  if (!has(key)) return out;
  const auto& v = get(key);
  if (!v.is_array()) fail(key, fmt::format("expected an array of tables [[{}]], got {}", key, type_name(v)));
  int i = 0;
  for (const auto& e : v.as_array()) {
    if (!e.is_table()) fail(key, "every entry must be a table");
    out.emplace_back(e, fmt::format("{}[{}]", display(key), i++), file_);
  }
  return out;
}

void ParameterSection::check_all_used() const {
  if (!table_->is_table()) return;
  for (const auto& [key, v] : table_->as_table()) {
    if (used_.count(key)) continue;
    std::vector<std::string> known;
    for (const auto& k : used_) known.push_back(k);
    throw InputError(fmt::format("{}: unknown key '{}'{}", where(v), display(key),
                                 known.empty() ? std::string()
                                               : fmt::format(" (keys read here: {})", fmt::join(known, ", "))));
  }
}

toml::value parse_parameter_file(const std::string& file, const std::vector<std::string>& overrides) {
  if (!std::filesystem::exists(file)) throw InputError(fmt::format("{}: parameter file not found", file));
  toml::value root;
  try {
    root = toml::parse(file);
  } catch (const toml::syntax_error& e) {
    throw InputError(fmt::format("{}: TOML syntax error:\n{}", file, e.what()));
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: cannot read: {}", file, e.what()));
  }
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError(fmt::format("--set '{}': expected section.key=value", o));
    const std::string path = o.substr(0, eq);
    const std::string text = o.substr(eq + 1);
    toml::value value;
    try {
      std::istringstream in("v = " + text);
      value = toml::parse(in, "--set " + o).as_table().at("v");
    } catch (const std::exception&) {
      value = toml::value(text);  // a bare word: take it as a string
    }
    toml::value* node = &root;
    std::string rest = path, parent = "the file";
    for (;;) {
      const auto dot = rest.find('.');
      const std::string part = rest.substr(0, dot);
      if (part.empty()) throw InputError(fmt::format("--set '{}': empty key", o));
      if (node->is_array()) {
        // [[section]] entries are addressed by their index: contact.pair.0.key.
        auto& entries = node->as_array();
        const bool number = part.find_first_not_of("0123456789") == std::string::npos;
        if (!number)
          throw InputError(fmt::format("--set '{}': '{}' is a list of [[{}]] entries: address one by its index, "
                                       "e.g. {}.0.{}", o, parent, parent, path.substr(0, path.size() - rest.size() - 1),
                                       part));
        const std::size_t k = std::stoul(part);
        if (k >= entries.size())
          throw InputError(fmt::format("--set '{}': '{}' has {} entries (indices from 0)", o, parent, entries.size()));
        if (dot == std::string::npos) {
          entries[k] = value;
          break;
        }
        node = &entries[k];
        parent = part;
        rest = rest.substr(dot + 1);
        continue;
      }
      if (!node->is_table()) throw InputError(fmt::format("--set '{}': '{}' is not a section", o, parent));
      auto& table = node->as_table();
      if (dot == std::string::npos) {
        table[part] = value;
        break;
      }
      if (!table.count(part)) table[part] = toml::table{};
      node = &table[part];
      parent = part;
      rest = rest.substr(dot + 1);
    }
  }
  return root;
}

}  // namespace cmg::apps
