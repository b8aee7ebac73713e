#include "apps/parameters.hh"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string_view>

#include "apps/json.hh"
#include "contact/expression.hh"

namespace cmg::apps {

// ---- declarations ----------------------------------------------------------

bool Limits::contains(double v) const {
  if (min && (min_open ? !(v > *min) : !(v >= *min))) return false;
  if (max && (max_open ? !(v < *max) : !(v <= *max))) return false;
  return true;
}

std::string Limits::text() const {
  if (min && max) return fmt::format("{}{}, {}{}", min_open ? '(' : '[', *min, *max, max_open ? ')' : ']');
  if (min) return fmt::format("{} {}", min_open ? ">" : ">=", *min);
  if (max) return fmt::format("{} {}", max_open ? "<" : "<=", *max);
  return "";
}

Limits at_least(double min) { return {min, std::nullopt, false, false}; }
Limits above(double min) { return {min, std::nullopt, true, false}; }
Limits closed_interval(double min, double max) { return {min, max, false, false}; }
Limits open_interval(double min, double max) { return {min, max, true, true}; }

namespace {

KeyDecl make_key(std::string path, KeyType type, std::optional<KeyValue> fallback, std::string help) {
  KeyDecl d;
  d.path = std::move(path);
  d.type = type;
  d.fallback = std::move(fallback);
  d.help = std::move(help);
  return d;
}

template <class T>
std::optional<KeyValue> as_key_value(const std::optional<T>& v) {
  if (!v) return std::nullopt;
  return KeyValue(std::in_place_type<T>, *v);
}

}  // namespace

KeyDecl boolean_key(std::string path, bool fallback, std::string help) {
  return make_key(std::move(path), KeyType::boolean, KeyValue(std::in_place_type<bool>, fallback), std::move(help));
}

KeyDecl integer_key(std::string path, std::optional<long> fallback, std::string help, Limits limits) {
  KeyDecl d = make_key(std::move(path), KeyType::integer, as_key_value(fallback), std::move(help));
  d.limits = limits;
  return d;
}

KeyDecl number_key(std::string path, std::optional<double> fallback, std::string help, Limits limits) {
  KeyDecl d = make_key(std::move(path), KeyType::number, as_key_value(fallback), std::move(help));
  d.limits = limits;
  return d;
}

KeyDecl string_key(std::string path, std::optional<std::string> fallback, std::string help,
                   std::vector<std::string> choices) {
  KeyDecl d = make_key(std::move(path), KeyType::string, as_key_value(fallback), std::move(help));
  d.choices = std::move(choices);
  return d;
}

KeyDecl scalar_key(std::string path, std::optional<ScalarInput> fallback, std::string help) {
  std::optional<KeyValue> v;
  if (fallback) v = std::visit([](const auto& x) { return KeyValue(x); }, *fallback);
  return make_key(std::move(path), KeyType::scalar, v, std::move(help));
}

KeyDecl array_key(std::string path, std::size_t max_entries, std::optional<std::vector<ScalarInput>> fallback,
                  std::string help) {
  KeyDecl d = make_key(std::move(path), KeyType::scalar_array, as_key_value(fallback), std::move(help));
  d.max_entries = max_entries;
  return d;
}

KeyDecl file_key(std::string path, std::string help) {
  return make_key(std::move(path), KeyType::file, std::nullopt, std::move(help));
}

namespace {

std::vector<std::string> split_dotted(const std::string& path) {
  std::vector<std::string> parts;
  if (path.empty()) return parts;
  std::size_t begin = 0;
  for (;;) {
    const auto dot = path.find('.', begin);
    parts.push_back(path.substr(begin, dot - begin));
    if (dot == std::string::npos) return parts;
    begin = dot + 1;
  }
}

bool is_index(const std::string& s) { return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos; }

/// `name` against one component of a declared path ("N": an index, "NAME": any name).
bool part_matches(const std::string& pattern, const std::string& name) {
  return pattern == name || (pattern == "N" && is_index(name)) || (pattern == "NAME" && !name.empty());
}

bool path_matches(const std::vector<std::string>& pattern, const std::vector<std::string>& query, bool prefix) {
  if (query.size() > pattern.size() || (!prefix && query.size() != pattern.size())) return false;
  for (std::size_t i = 0; i < query.size(); ++i)
    if (!part_matches(pattern[i], query[i])) return false;
  return true;
}

// ---- TOML text ---------------------------------------------------------------

/// TOML basic strings take the escapes of JSON strings (apps/json.hh).
std::string toml_string(const std::string& s) { return quoted_string(s); }

/// fmt's shortest form reads back to the same double; ".0" keeps an
/// integral value a TOML float.
std::string toml_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string toml_scalar(const ScalarInput& v) {
  if (const auto* d = std::get_if<double>(&v)) return toml_number(*d);
  return toml_string(std::get<std::string>(v));
}

std::string toml_value(const KeyValue& v) {
  struct Text {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(long i) const { return fmt::format("{}", i); }
    std::string operator()(double d) const { return toml_number(d); }
    std::string operator()(const std::string& s) const { return toml_string(s); }
    std::string operator()(const std::vector<ScalarInput>& a) const {
      std::vector<std::string> parts;
      for (const auto& e : a) parts.push_back(toml_scalar(e));
      return fmt::format("[{}]", fmt::join(parts, ", "));
    }
  };
  return std::visit(Text{}, v);
}

std::string toml_key(const std::string& name) {
  const bool bare = !name.empty() && name.find_first_not_of(
                                         "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                         "0123456789_-") == std::string::npos;
  return bare ? name : toml_string(name);
}

std::string source_text(const ConfigEntry& e) {
  switch (e.source) {
    case KeySource::default_value:
      return "default";
    case KeySource::file:
      return fmt::format("file:{}", e.line);
    case KeySource::override:
      return "--set";
  }
  return "";
}

/// The record as TOML's nesting: tables, [[...]] lists (children: their entries) and keys.
struct TomlNode {
  std::string name;
  const ConfigEntry* entry = nullptr;
  bool list = false;
  std::vector<TomlNode> children;
};

void insert(TomlNode& node, const ConfigEntry& e, std::size_t i) {
  const PathPart& part = e.path[i];
  TomlNode* child = nullptr;
  for (auto& c : node.children)
    if (c.name == part.name && !c.entry) child = &c;
  if (i + 1 == e.path.size()) {
    node.children.push_back(TomlNode{part.name, &e, false, {}});
    return;
  }
  if (!child) child = &node.children.emplace_back(TomlNode{part.name, nullptr, false, {}});
  child->list = e.path[i + 1].index;
  insert(*child, e, i + 1);
}

void emit(const TomlNode& table, const std::string& path, std::string& out) {
  for (const auto& c : table.children) {
    if (!c.entry) continue;
    const std::string line = fmt::format("{} = {}", toml_key(c.name), toml_value(c.entry->value));
    out += fmt::format("{:<40}  # {}\n", line, source_text(*c.entry));
  }
  for (const auto& c : table.children) {
    if (c.entry) continue;
    const std::string sub = path.empty() ? toml_key(c.name) : path + "." + toml_key(c.name);
    if (c.list) {
      for (const auto& element : c.children) {
        out += fmt::format("\n[[{}]]\n", sub);
        emit(element, sub, out);
      }
    } else {
      // A table holding only sub-tables needs no header of its own.
      bool leaves = c.children.empty();
      for (const auto& g : c.children) leaves = leaves || g.entry;
      if (leaves) out += fmt::format("\n[{}]\n", sub);
      emit(c, sub, out);
    }
  }
}

const char* type_text(KeyType t) {
  switch (t) {
    case KeyType::boolean:
      return "boolean";
    case KeyType::integer:
      return "integer";
    case KeyType::number:
      return "number";
    case KeyType::string:
      return "string";
    case KeyType::scalar:
      return "number or expression";
    case KeyType::scalar_array:
      return "array";
    case KeyType::file:
      return "file name";
  }
  return "";
}

}  // namespace

namespace {

/// The name in `names` closest to `word` by edit distance, if it is close
/// (at most 2 edits, and fewer than a third of the word's letters); else "".
std::string nearest_name(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const std::string& n : names) {
    std::vector<std::size_t> row(n.size() + 1);
    for (std::size_t j = 0; j <= n.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= word.size(); ++i) {
      std::size_t diag = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= n.size(); ++j) {
        const std::size_t up = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (word[i - 1] == n[j - 1] ? 0 : 1)});
        diag = up;
      }
    }
    if (row[n.size()] < best_d) {
      best_d = row[n.size()];
      best = n;
    }
  }
  return best_d <= 2 && 3 * best_d < word.size() ? best : std::string();
}

}  // namespace

std::vector<const KeyDecl*> matching_keys(const std::vector<KeyDecl>& keys, const std::string& query) {
  const auto q = split_dotted(query);
  std::vector<const KeyDecl*> out;
  for (const auto& k : keys)
    if (path_matches(split_dotted(k.path), q, true)) out.push_back(&k);
  return out;
}

std::string describe_keys(const std::vector<KeyDecl>& keys, const std::string& query) {
  const auto found = matching_keys(keys, query);
  if (found.empty()) {
    const auto q = split_dotted(query);
    const auto near = q.empty() ? found : matching_keys(keys, q.front());
    std::vector<std::string> names;
    for (const KeyDecl* k : near) names.push_back(k->path);
    const std::string hint =
        names.empty() ? std::string() : fmt::format(" (keys under '{}': {})", q.front(), fmt::join(names, ", "));
    throw InputError(fmt::format("unknown parameter key '{}'{}; `contactmg help` lists all keys", query, hint));
  }
  std::string out;
  for (const KeyDecl* k : found) {
    std::string type = type_text(k->type);
    if (k->type == KeyType::scalar_array) type += fmt::format(" (1 to {})", k->max_entries);
    std::vector<std::string> facts{type};
    if (k->fallback) facts.push_back("default " + toml_value(*k->fallback));
    if (!k->default_note.empty()) facts.push_back(k->default_note);
    if (!k->fallback && k->default_note.empty()) facts.push_back("required");
    if (!k->limits.text().empty()) facts.push_back("range " + k->limits.text());
    if (!k->choices.empty())
      facts.push_back(
          fmt::format("{}one of: {}", k->type == KeyType::number ? "or " : "", fmt::join(k->choices, ", ")));
    out += fmt::format("{}  ({})\n    {}\n", k->path, fmt::join(facts, "; "), k->help);
  }
  return out;
}

// ---- the record ----------------------------------------------------------------

std::string ConfigEntry::dotted() const {
  std::string s;
  for (const auto& p : path) s += (s.empty() ? "" : ".") + p.name;
  return s;
}

bool ConfigRecord::is_overridden(const std::vector<PathPart>& path) const {
  std::vector<std::string> prefix;
  for (const auto& p : path) {
    prefix.push_back(p.name);
    if (overridden.count(prefix)) return true;
  }
  return false;
}

const ConfigEntry* ConfigRecord::find(const std::string& dotted) const {
  for (const auto& e : entries)
    if (e.dotted() == dotted) return &e;
  return nullptr;
}

std::string config_as_toml(const ConfigRecord& record, const std::string& header) {
  TomlNode root;
  for (const auto& e : record.entries) insert(root, e, 0);
  std::string out;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) out += "# " + line + "\n";
  emit(root, "", out);
  return out;
}

// ---- reading ---------------------------------------------------------------------

ParameterSection::ParameterSection(const toml::value& table, std::string path, std::string file)
    : table_(&table), path_(std::move(path)), file_(std::move(file)) {}

ParameterSection::ParameterSection(const ParameterFile& parsed, const std::vector<KeyDecl>& keys)
    : table_(&parsed.root), file_(parsed.file), declarations_(&keys), record_(std::make_shared<ConfigRecord>()) {
  record_->overridden = parsed.overridden;
}

ParameterSection::ParameterSection(const toml::value& table, std::string path, const ParameterSection& parent,
                                   std::vector<PathPart> record_path)
    : table_(&table),
      path_(std::move(path)),
      file_(parent.file_),
      declarations_(parent.declarations_),
      record_(parent.record_),
      record_path_(std::move(record_path)) {}

const ConfigRecord& ParameterSection::record() const {
  static const ConfigRecord none;
  return record_ ? *record_ : none;
}

std::string ParameterSection::where(const toml::value& v) const {
  const auto loc = v.location();
  if (loc.line() > 0 && loc.file_name() != "unknown file") {
    // An override is parsed as a one-line document named "--set key=value":
    // its line number says nothing.
    if (loc.file_name().rfind("--set ", 0) == 0) return loc.file_name();
    return fmt::format("{}:{}", loc.file_name(), loc.line());
  }
  return file_;
}

std::string ParameterSection::display(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void ParameterSection::fail(const std::string& key, const std::string& message) const {
  std::string place = file_;
  if (table_->is_table() && table_->as_table().count(key))
    place = where(table_->as_table().at(key));
  else if (table_->is_table())
    place = where(*table_);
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
  std::sort(k.begin(), k.end());  // toml11's tables are hashed: read (and print) in a fixed order
  return k;
}

/// A key read without a declaration is a programming error: its default and
/// help would exist nowhere else.
const KeyDecl* ParameterSection::declared(const std::string& key, KeyType type) const {
  if (!declarations_) return nullptr;
  std::vector<std::string> path;
  for (const auto& p : record_path_) path.push_back(p.name);
  path.push_back(key);
  for (const auto& d : *declarations_) {
    if (!path_matches(split_dotted(d.path), path, false)) continue;
    if (d.type != type)
      throw std::logic_error(
          fmt::format("parameter '{}' is declared as {} but read as {}", d.path, type_text(d.type), type_text(type)));
    return &d;
  }
  throw std::logic_error(fmt::format("parameter '{}' is read but not declared", display(key)));
}

template <class T>
std::optional<T> ParameterSection::fallback_of(const KeyDecl* decl, const std::string& key,
                                               std::optional<T> given) const {
  if (!decl) return given;
  if (given) {
    // The reader's own default is allowed only where the declaration says in
    // words what it is (it depends on other keys); else help would show another.
    if (decl->fallback || decl->default_note.empty())
      throw std::logic_error(fmt::format("parameter '{}': a default beside the declared one", display(key)));
    return given;
  }
  if (!decl->fallback) return std::nullopt;
  if constexpr (std::is_same_v<T, ScalarInput>) {
    if (const auto* d = std::get_if<double>(&*decl->fallback)) return ScalarInput(*d);
    return ScalarInput(std::get<std::string>(*decl->fallback));
  } else {
    return std::get<T>(*decl->fallback);
  }
}

void ParameterSection::check_limits(const KeyDecl* decl, const std::string& key, double value) const {
  // inf only where the key's own default is infinite (e.g. a flat counter-body's
  // radius): elsewhere it is a runaway (mesh size, moduli) or a typo.
  if (decl && std::isinf(value)) {
    const double* d = decl->fallback ? std::get_if<double>(&*decl->fallback) : nullptr;
    if (!d || !std::isinf(*d)) fail(key, fmt::format("must be finite, got {}", value));
  }
  if (!decl || decl->limits.contains(value)) return;
  const Limits& l = decl->limits;
  fail(key, fmt::format("must {} {}, got {}", l.min && l.max ? "lie in" : "be", l.text(), value));
}

void ParameterSection::record(const std::string& key, KeyValue value, bool from_table) {
  if (!record_) return;
  ConfigEntry e;
  e.path = record_path_;
  e.path.push_back({key, false});
  e.value = std::move(value);
  if (from_table) {
    e.source = record_->is_overridden(e.path) ? KeySource::override : KeySource::file;
    if (e.source == KeySource::file) e.line = static_cast<int>(table_->as_table().at(key).location().line());
  }
  const std::string dotted = e.dotted();
  for (auto& old : record_->entries)
    if (old.dotted() == dotted) {
      old = std::move(e);  // read twice: one key of the file
      return;
    }
  record_->entries.push_back(std::move(e));
}

static const char* type_name(const toml::value& v) {
  switch (v.type()) {
    case toml::value_t::boolean:
      return "a boolean";
    case toml::value_t::integer:
      return "an integer";
    case toml::value_t::floating:
      return "a number";
    case toml::value_t::string:
      return "a string";
    case toml::value_t::array:
      return "an array";
    case toml::value_t::table:
      return "a table";
    default:
      return "a date or time";
  }
}

double ParameterSection::number(const std::string& key, std::optional<double> fallback) {
  const KeyDecl* decl = declared(key, KeyType::number);
  fallback = fallback_of(decl, key, fallback);
  double x = 0.0;
  if (!has(key)) {
    if (!fallback) fail(key, "missing required number");
    x = *fallback;
  } else {
    const auto& v = get(key);
    if (v.is_floating())
      x = v.as_floating();
    else if (v.is_integer())
      x = static_cast<double>(v.as_integer());
    else
      fail(key, fmt::format("expected a number, got {}", type_name(v)));
  }
  check_limits(decl, key, x);
  record(key, KeyValue(std::in_place_type<double>, x), has(key));
  return x;
}

std::variant<double, std::string> ParameterSection::number_or_choice(const std::string& key) {
  const KeyDecl* decl = declared(key, KeyType::number);
  if (!has(key) || !get(key).is_string()) return number(key);
  const std::string s = get(key).as_string().str;
  const std::vector<std::string> none;
  const auto& choices = decl ? decl->choices : none;
  if (std::find(choices.begin(), choices.end(), s) == choices.end())
    fail(key,
         fmt::format("expected a number{}, got '{}'",
                     choices.empty() ? std::string() : fmt::format(" or one of: {}", fmt::join(choices, ", ")), s));
  record(key, s, true);
  return s;
}

long ParameterSection::integer(const std::string& key, std::optional<long> fallback) {
  const KeyDecl* decl = declared(key, KeyType::integer);
  fallback = fallback_of(decl, key, fallback);
  long i = 0;
  if (!has(key)) {
    if (!fallback) fail(key, "missing required integer");
    i = *fallback;
  } else {
    const auto& v = get(key);
    if (!v.is_integer()) fail(key, fmt::format("expected an integer, got {}", type_name(v)));
    i = static_cast<long>(v.as_integer());
  }
  check_limits(decl, key, static_cast<double>(i));
  record(key, KeyValue(std::in_place_type<long>, i), has(key));
  return i;
}

bool ParameterSection::boolean(const std::string& key, std::optional<bool> fallback) {
  fallback = fallback_of(declared(key, KeyType::boolean), key, fallback);
  bool b = false;
  if (!has(key)) {
    if (!fallback) fail(key, "missing required boolean");
    b = *fallback;
  } else {
    const auto& v = get(key);
    if (!v.is_boolean()) fail(key, fmt::format("expected true or false, got {}", type_name(v)));
    b = v.as_boolean();
  }
  record(key, KeyValue(std::in_place_type<bool>, b), has(key));
  return b;
}

std::string ParameterSection::string(const std::string& key, std::optional<std::string> fallback,
                                     const std::vector<std::string>& allowed) {
  const KeyDecl* decl = declared(key, KeyType::string);
  fallback = fallback_of(decl, key, fallback);
  std::string s;
  if (!has(key)) {
    if (!fallback) fail(key, "missing required string");
    s = *fallback;
  } else {
    const auto& v = get(key);
    if (!v.is_string()) fail(key, fmt::format("expected a string, got {}", type_name(v)));
    s = v.as_string().str;
  }
  // The caller narrows the declared choices where they depend on other keys.
  const auto& choices = !allowed.empty() || !decl ? allowed : decl->choices;
  if (!choices.empty() && std::find(choices.begin(), choices.end(), s) == choices.end())
    fail(key, fmt::format("'{}' is not one of: {}", s, fmt::join(choices, ", ")));
  record(key, s, has(key));
  return s;
}

static std::optional<ScalarInput> to_scalar(const toml::value& v) {
  if (v.is_floating()) return v.as_floating();
  if (v.is_integer()) return static_cast<double>(v.as_integer());
  if (v.is_string()) return v.as_string().str;
  return std::nullopt;
}

static KeyValue scalar_value(const ScalarInput& s) {
  return std::visit([](const auto& x) { return KeyValue(x); }, s);
}

ScalarInput ParameterSection::scalar(const std::string& key, std::optional<ScalarInput> fallback) {
  fallback = fallback_of(declared(key, KeyType::scalar), key, fallback);
  if (!has(key)) {
    if (!fallback) fail(key, "missing required value (a number or an expression string)");
    record(key, scalar_value(*fallback), false);
    return *fallback;
  }
  const auto& v = get(key);
  const auto s = to_scalar(v);
  if (!s) fail(key, fmt::format("expected a number or an expression string, got {}", type_name(v)));
  check_expression(key, *s);
  record(key, scalar_value(*s), true);
  return *s;
}

std::vector<ScalarInput> ParameterSection::scalar_array(const std::string& key, std::size_t max_length,
                                                        std::optional<std::vector<ScalarInput>> fallback) {
  const KeyDecl* decl = declared(key, KeyType::scalar_array);
  if (decl) max_length = decl->max_entries;
  fallback = fallback_of(decl, key, fallback);
  if (!has(key)) {
    if (!fallback) fail(key, "missing required array");
    record(key, *fallback, false);
    return *fallback;
  }
  const auto& v = get(key);
  if (!v.is_array()) fail(key, fmt::format("expected an array, got {}", type_name(v)));
  const auto& a = v.as_array();
  // An empty array where the default is empty: what an absent key means, so
  // that a printed configuration reads back.
  const bool empty_ok = a.empty() && fallback && fallback->empty();
  if (!empty_ok && (a.empty() || a.size() > max_length))
    fail(key, fmt::format("expected 1 to {} entries, got {}", max_length, a.size()));
  std::vector<ScalarInput> out;
  for (const auto& e : a) {
    auto s = to_scalar(e);
    if (!s) fail(key, fmt::format("array entries must be numbers or expression strings, got {}", type_name(e)));
    if (!decl || !decl->names) check_expression(key, *s);
    out.push_back(*s);
  }
  record(key, out, true);
  return out;
}

// An expression is parsed where it is read, so that its error names the
// file and line (or the --set) of the key, not only the section.
void ParameterSection::check_expression(const std::string& key, const ScalarInput& value) const {
  const auto* text = std::get_if<std::string>(&value);
  if (!text) return;
  try {
    contact::Expression e(*text);
  } catch (const std::exception& err) {
    fail(key, err.what());
  }
}

std::string ParameterSection::file_path(const std::string& key) {
  namespace fs = std::filesystem;
  declared(key, KeyType::file);
  if (!has(key)) fail(key, "missing required string (a file name)");
  const auto& v = get(key);
  if (!v.is_string()) fail(key, fmt::format("expected a string (a file name), got {}", type_name(v)));
  fs::path p(v.as_string().str);
  if (p.is_relative()) p = fs::path(file_).parent_path() / p;
  record(key, fs::absolute(p).lexically_normal().string(), true);
  return p.lexically_normal().string();
}

ParameterSection ParameterSection::section(const std::string& key) {
  if (!has(key)) fail(key, "missing required section");
  const auto& v = get(key);
  if (!v.is_table()) fail(key, fmt::format("expected a section (table), got {}", type_name(v)));
  auto path = record_path_;
  path.push_back({key, false});
  return ParameterSection(v, display(key), *this, std::move(path));
}

std::optional<ParameterSection> ParameterSection::optional_section(const std::string& key) {
  if (!has(key)) return std::nullopt;
  return section(key);
}

ParameterSection ParameterSection::section_or_empty(const std::string& key) {
  static const toml::value empty{toml::table{}};
  if (has(key)) return section(key);
  auto path = record_path_;
  path.push_back({key, false});
  return ParameterSection(empty, display(key), *this, std::move(path));
}

std::vector<ParameterSection> ParameterSection::table_array(const std::string& key) {
  std::vector<ParameterSection> out;
  if (!has(key)) return out;
  const auto& v = get(key);
  if (!v.is_array()) fail(key, fmt::format("expected an array of tables [[{}]], got {}", key, type_name(v)));
  int i = 0;
  for (const auto& e : v.as_array()) {
    if (!e.is_table()) fail(key, "every entry must be a table");
    auto path = record_path_;
    path.push_back({key, false});
    path.push_back({std::to_string(i), true});
    out.push_back(ParameterSection(e, fmt::format("{}[{}]", display(key), i++), *this, std::move(path)));
  }
  return out;
}

void ParameterSection::check_all_used() const {
  if (!table_->is_table()) return;
  for (const auto& [key, v] : table_->as_table()) {
    if (used_.count(key)) continue;
    const std::vector<std::string> valid = declared_keys_here();
    if (std::find(valid.begin(), valid.end(), key) != valid.end())  // declared, but not read for these settings
      throw InputError(
          fmt::format("{}: key '{}' is not used with these settings (e.g. a key of another {}type); "
                      "remove it",
                      where(v), display(key), table_->as_table().count("type") ? "" : "problem or "));
    std::string hint;
    if (const std::string near = nearest_name(key, valid); !near.empty())
      hint = fmt::format("; did you mean '{}'?", near);
    if (!valid.empty())
      hint +=
          fmt::format(" (the keys of {}: {})", path_.empty() ? std::string("the file's top level") : "[" + path_ + "]",
                      fmt::join(valid, ", "));
    throw InputError(fmt::format("{}: unknown key '{}'{}", where(v), display(key), hint));
  }
}

// The names declared one level below this table ("solver" -> tolerance,
// type, ...; "boundary.0" -> name, type, x, ...), sorted; without
// declarations, the keys read here.
std::vector<std::string> ParameterSection::declared_keys_here() const {
  std::set<std::string> names;
  if (declarations_) {
    std::string query;
    for (const auto& part : record_path_) query += (query.empty() ? "" : ".") + part.name;
    const std::size_t depth = record_path_.size();
    for (const KeyDecl* k : matching_keys(*declarations_, query)) {
      const auto parts = split_dotted(k->path);
      if (parts.size() > depth && parts[depth] != "N" && parts[depth] != "NAME") names.insert(parts[depth]);
    }
  }
  if (names.empty()) names.insert(used_.begin(), used_.end());
  return {names.begin(), names.end()};
}

// ---- parsing -----------------------------------------------------------------------

namespace {

/// Merges one "a.b=value" into the tree; returns its path with list indices
/// normalised, the key of the record's "--set" source.
// The offset of the first byte of `text` that is not part of well-formed
// UTF-8 (RFC 3629: no overlong forms, no surrogates, at most U+10FFFF), or npos.
// Checked before toml11 sees a text: toml11 3.7 (Debian 12) reads out of its
// buffer when it reports an invalid sequence inside a string (its
// parse_*_string reset a location by an iterator of another buffer).
std::size_t invalid_utf8_at(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
    const unsigned char c = byte(i);
    if (c < 0x80) {
      ++i;
      continue;
    }
    int n = 0;                              // continuation bytes
    unsigned char low = 0x80, high = 0xBF;  // allowed range of the first of them
    if (c >= 0xC2 && c <= 0xDF) {
      n = 1;
    } else if (c >= 0xE0 && c <= 0xEF) {
      n = 2;
      if (c == 0xE0) low = 0xA0;   // overlong
      if (c == 0xED) high = 0x9F;  // surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      n = 3;
      if (c == 0xF0) low = 0x90;   // overlong
      if (c == 0xF4) high = 0x8F;  // beyond U+10FFFF
    } else {
      return i;
    }
    for (int k = 1; k <= n; ++k) {
      if (i + k >= text.size()) return i;
      const unsigned char b = byte(i + k);
      if (b < (k == 1 ? low : 0x80) || b > (k == 1 ? high : 0xBF)) return i;
    }
    i += n + 1;
  }
  return std::string_view::npos;
}

std::vector<std::string> apply_override(toml::value& root, const std::string& o) {
  if (const std::size_t bad = invalid_utf8_at(o); bad != std::string_view::npos)
    throw InputError(fmt::format("--set: the argument is not UTF-8 (byte 0x{:02X} at offset {})",
                                 static_cast<unsigned char>(o[bad]), bad));
  const auto eq = o.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError(fmt::format("--set '{}': expected section.key=value", o));
  const std::string path = o.substr(0, eq);
  const std::string text = o.substr(eq + 1);
  toml::value value;
  try {
    std::istringstream in("v = " + text);
    value = toml::parse(in, "--set " + o).as_table().at("v");
  } catch (const std::exception&) {
    value = toml::value(text);  // a bare word: take it as a string
  }
  std::vector<std::string> normalised;
  toml::value* node = &root;
  std::string rest = path, parent = "the file";
  for (;;) {
    const auto dot = rest.find('.');
    const std::string part = rest.substr(0, dot);
    if (part.empty()) throw InputError(fmt::format("--set '{}': empty key", o));
    toml::value* next = nullptr;
    if (node->is_array()) {
      // [[section]] entries are addressed by their index: contact.pair.0.key.
      auto& entries = node->as_array();
      if (!is_index(part))
        throw InputError(
            fmt::format("--set '{}': '{}' is a list of [[{}]] entries: address one by its index, "
                        "e.g. {}.0.{}",
                        o, parent, parent, path.substr(0, path.size() - rest.size() - 1), part));
      std::size_t k = 0;  // from_chars: an index beyond size_t is out of range too, not std::stoul's throw
      const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), k);
      if (error != std::errc() || k >= entries.size())
        throw InputError(fmt::format("--set '{}': '{}' has {} entries (indices from 0)", o, parent, entries.size()));
      normalised.push_back(std::to_string(k));
      next = &entries[k];
    } else {
      if (!node->is_table()) throw InputError(fmt::format("--set '{}': '{}' is not a section", o, parent));
      auto& table = node->as_table();
      normalised.push_back(part);
      if (dot != std::string::npos && !table.count(part)) table[part] = toml::table{};
      next = &table[part];
    }
    if (dot == std::string::npos) {
      *next = value;
      return normalised;
    }
    node = next;
    parent = part;
    rest = rest.substr(dot + 1);
  }
}

}  // namespace

ParameterFile parse_parameter_file(const std::string& file, const std::vector<std::string>& overrides) {
  if (!std::filesystem::exists(file)) throw InputError(fmt::format("{}: parameter file not found", file));
  if (!std::filesystem::is_regular_file(file))
    throw InputError(fmt::format("{}: not a parameter file (a directory or a special file)", file));
  ParameterFile parsed;
  parsed.file = file;
  std::string text;
  {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    if (!in) throw InputError(fmt::format("{}: cannot read the parameter file", file));
    text = ss.str();
  }
  if (const std::size_t bad = invalid_utf8_at(text); bad != std::string_view::npos) {
    const std::size_t line = 1 + std::count(text.begin(), text.begin() + bad, '\n');
    const std::size_t line_begin =
        text.find_last_of('\n', bad) == std::string::npos ? 0 : text.find_last_of('\n', bad) + 1;
    const std::size_t column = bad - line_begin + 1;
    throw InputError(fmt::format("{}:{}: not UTF-8 (byte 0x{:02X} at column {}): a TOML file must be UTF-8", file, line,
                                 static_cast<unsigned char>(text[bad]), column));
  }
  try {
    std::istringstream in(text);
    parsed.root = toml::parse(in, file);
  } catch (const toml::syntax_error& e) {
    throw InputError(fmt::format("{}: TOML syntax error:\n{}", file, e.what()));
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: cannot read: {}", file, e.what()));
  }
  for (const std::string& o : overrides) parsed.overridden.insert(apply_override(parsed.root, o));
  return parsed;
}

}  // namespace cmg::apps
